"""Perception parameters: every number the trackers use, with its unit and why.

A team config file can override any of them by name (`PerceptionConfig.from_dict`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, is_dataclass, replace
from typing import Any


@dataclass(frozen=True)
class InputConfig:
    """What counts as a usable packet and detection."""

    # Accepted SSL_WrapperPacket.source values (SSL_Source numbers); None accepts any.
    # grSim leaves the field unset (0); SSL-Vision sends 2; our simulator sends 1.
    sources: frozenset[int] | None = None
    # Accepted sender hosts for `process(..., sender=)`; None accepts any.
    hosts: frozenset[str] | None = None
    # SSL robot ids are 0..15 (one pattern set); anything else is a misread or a foreign source.
    max_robot_id: int = 15
    # A detection this far (m) outside the walls is absurd (a misread, a wrong calibration).
    field_margin: float = 1.0
    # Detections below this confidence are dropped (SSL-Vision reports 0..1).
    min_confidence: float = 0.05
    # A packet captured this long (s) before the newest capture time is too late to use.
    max_packet_age: float = 0.2
    # A capture time this far (s) away from the stream's newest is another clock (another
    # vision source, or a restart); such packets are dropped unless they keep coming.
    max_clock_jump: float = 2.0
    # This many consecutive packets on one new, consistent clock mean the source restarted:
    # everything is reset onto the new clock.
    clock_reset_packets: int = 40
    # A camera that sent nothing for this long (s) while others did is reported lost.
    camera_timeout: float = 0.25


@dataclass(frozen=True)
class RobotFilterConfig:
    """Kalman filter per robot: constant velocity, plus our commands when known."""

    # Measurement noise per detection at start. grSim's noise is 3 mm / 2 deg, ER-Force's
    # realistic preset 1.3 mm / 0.01 rad; real SSL-Vision a few mm. It is then estimated online
    # from the innovations of quiet tracks (see noise_*), so the filter fits the source.
    pos_sigma: float = 0.002  # m
    angle_sigma: float = 0.02  # rad
    estimate_noise: bool = True
    noise_rate: float = 0.02  # weight of each packet's sample in the running estimate
    noise_pos_range: tuple[float, float] = (0.0005, 0.01)  # m, bounds of the estimate
    noise_angle_range: tuple[float, float] = (0.002, 0.1)  # rad
    # Position: IMM of a quiet constant-velocity model and a constant-acceleration model.
    # Quiet: white-noise acceleration, (m/s^2)^2/Hz; low keeps a standing robot's velocity
    # within a few cm/s even at 3 mm noise. Our robots with their commands in the model need
    # only what the commands do not explain (slip, battery).
    accel_psd: float = 0.003
    accel_psd_commanded: float = 0.01
    # Maneuvering: white-noise jerk, (m/s^3)^2/Hz: accelerations of several m/s^2 that change
    # within a fraction of a second.
    jerk_psd: float = 15.0
    # Mode switching rates (1/s): rarely into a maneuver, quickly out of one.
    imm_to_maneuver: float = 0.03
    imm_to_quiet: float = 6.0
    # The estimated acceleration is used for predictions up to this far ahead (s).
    accel_horizon: float = 0.1
    # Heading: white-noise angular acceleration, (rad/s^2)^2/Hz, quiet and while turning.
    alpha_psd: float = 0.3
    alpha_psd_maneuver: float = 300.0
    # Turn detection: an exponential average of the heading innovations (weight maneuver_rate
    # per update) is white noise while the model fits; its normalised square above maneuver_on
    # (maneuver_confirm updates in a row) starts a turn, below maneuver_off (after
    # maneuver_hold seconds) ends it.
    maneuver_rate: float = 0.3
    maneuver_on: float = 18.0
    maneuver_off: float = 4.0
    maneuver_hold: float = 0.05  # s
    maneuver_confirm: int = 2
    # Gate: a detection farther than max(gate_min, gate_sigmas * sigma) from the prediction is an
    # outlier (id flicker, reflection). 0.1 m is less than a robot diameter.
    gate_min: float = 0.1  # m
    gate_sigmas: float = 6.0
    # That many outliers at one consistent place (within reinit_radius, distinct frames) mean
    # the robot really is there (picked up and put down): the track restarts there.
    reinit_hits: int = 3
    reinit_radius: float = 0.05  # m
    # A new track is confirmed (reported) after this many detections in distinct frames.
    confirm_hits: int = 2
    # Reported as not visible after this long (s) without a detection; coasting.
    visible_timeout: float = 0.05
    # Dropped after this long (s) without a detection.
    drop_after: float = 1.0
    # While coasting longer than this (s), the velocity decays with coast_decay time constant:
    # an unseen robot is more likely to have stopped than to keep going for a second.
    coast_decay_after: float = 0.1  # s
    coast_decay: float = 0.2  # s
    # Visibility in the tracker output: exponential average of "seen in this frame".
    visibility_time: float = 0.1  # s


@dataclass(frozen=True)
class RobotModelConfig:
    """How our robots follow commands (for the filter input and the latency replay).

    Defaults are the simulator's robot (ER-Force 2020 drive limits)."""

    max_speed: float = 2.5  # m/s
    max_omega: float = 6.0  # rad/s
    max_acc: float = 6.5  # m/s^2, between the 6 sideways and 7 forward of the spec
    max_alpha: float = 60.0  # rad/s^2
    # Firmware stops a robot that heard nothing for this long (s).
    command_timeout: float = 0.1
    # Commands older than this (s) are forgotten.
    history: float = 1.0
    # Replay sub-step (s): fine enough for the ramp, coarse enough to be cheap.
    replay_step: float = 0.005
    # Using our commands inside the filter (not only for the latency replay): the filter then
    # knows when the robot accelerates. Turn off for robots that do not follow commands well.
    commands_in_filter: bool = True


@dataclass(frozen=True)
class BallFilterConfig:
    """Ball tracks: two-phase rolling model, candidates, occlusion, dribbling."""

    # m, per detection at start (ER-Force realistic 1.4 mm, grSim 3 mm); then estimated online
    # from a resting ball's innovations, within noise_range.
    pos_sigma: float = 0.002
    estimate_noise: bool = True
    noise_rate: float = 0.02
    noise_range: tuple[float, float] = (0.0005, 0.01)  # m
    # Model error of the two-phase model (spin, carpet, bumps), as acceleration noise.
    accel_psd: float = 0.05  # (m/s^2)^2 / Hz
    # Gate around the prediction: a standing ball's kick must fall outside it within a frame
    # (a slow chip toward a camera moves its image by only 2-3 cm in the first frame).
    gate_min: float = 0.012  # m
    gate_sigmas: float = 6.0
    # A new track that starts this close (m) to where the primary ball was expected, while the
    # primary is seen no more, is the primary ball after a velocity change (kick, deflection).
    jump_radius: float = 0.3
    # Gate for an unseen ball grows at this speed (m/s) up to gate_max (m).
    gate_growth: float = 2.0
    gate_max: float = 1.0
    # A candidate ball becomes confirmed after this many detections in distinct frames.
    confirm_hits: int = 3
    # The primary ball is "not visible" after this long (s) without a detection.
    visible_timeout: float = 0.05
    # A confirmed candidate replaces an unseen primary after the primary was unseen this long.
    switch_after: float = 0.1  # s
    # Candidate tracks (not primary) are dropped after this long (s) unseen.
    candidate_drop_after: float = 0.3
    # The ball counts as touching a robot within this distance (m) of its centre: robot
    # radius + ball radius + a margin; an unseen ball near a robot moves with it (occlusion).
    attach_distance: float = 0.14
    # Dribbler zone in the robot frame: ball centre this far in front of the centre (m)...
    dribbler_forward: tuple[float, float] = (0.085, 0.135)
    # ...and at most this far to the side (m).
    dribbler_lateral: float = 0.05
    # Relative speed (m/s) below which a ball in the zone counts as held by that robot.
    dribble_speed: float = 0.6
    # After this long (s) unseen an attached ball is released (kept where it was last put).
    attach_timeout: float = 3.0
    # The last hop of a chip: below this apex (m) the ball rolls (TIGERs: 10 mm).
    min_hop_height: float = 0.01


@dataclass(frozen=True)
class KickConfig:
    """Kick and chip detection."""

    # A new ball track moving at least this fast (m/s), and this much faster than the ball was,
    # away from where the ball was, is a kick (or a deflection when no robot kicked it).
    min_speed: float = 0.8
    min_speed_change: float = 0.7
    # The fastest a kicked ball's image can run (m/s): rules cap kicks at 6.5 m/s, and a chip's
    # projection runs faster than the ball.
    max_speed: float = 10.0
    # The kicker's dribbler point must be this close (m) to where the ball was...
    kicker_distance: float = 0.13
    # ...and the kick direction within this angle (rad) of its heading (a chip's image moves
    # off the heading in a camera that sees it from the side).
    kicker_angle: float = 1.3
    # Chip analysis: measurements of the kicked ball are gathered for this long (s) ...
    analysis_time: float = 0.4
    # ... within this gate (m) around the flat prediction, growing with time of flight.
    analysis_gate: float = 0.15
    analysis_gate_growth: float = 2.5  # m/s
    # A chip toward a camera can make its image creep away from the kicker at well under
    # min_speed: a ball that leaves a kicker's dribbler this much faster (m/s) than both the
    # ball and the kicker moved is kicked (below min_speed only after our own kick order).
    creep_speed_change: float = 0.4
    # The ball's old track may have taken the kicked ball's first frames (its image hardly
    # moves at first), up to this long (s) before the new track started.
    max_absorbed: float = 0.1
    # The kick velocity is fitted to the frames within this long (s) after the kick.
    flat_fit_time: float = 0.1
    # A chip needs at least this many frames and this much time since the kick.
    chip_min_frames: int = 4
    chip_min_time: float = 0.05  # s
    # Vertical speed (m/s) below which a "chip" fit is a flat kick (1 m/s: 5 cm apex).
    chip_min_vz: float = 1.0
    # The chip fit must beat the flat fit by this much (chi^2 units of the ball noise); less
    # after our own chip order (the chip fit then also holds the ordered speed and angle, so a
    # flat ball does not fit it).
    chip_chi2_gain: float = 16.0
    chip_chi2_gain_ordered: float = 0.0
    # ...and less once the kicker's team showed its chip elevation and how straight it kicks
    # (priors within learned_gain_sigmas, rad, elevation and direction): a flat ball fits such
    # a held chip no better than an unheld one.
    chip_chi2_gain_learned: float = 8.0
    learned_gain_sigmas: tuple[float, float] = (0.06, 0.05)
    # Priors of the chip fit, for the ill-posed cases (one camera nearly above the ball): chip
    # kickers launch at a fixed elevation of about 45 degrees (SSL robots: 40-60), and along
    # the kicker's heading. Weak: well-observed chips are not pulled.
    chip_angle_prior: float = 0.785  # rad
    chip_angle_prior_sigma: float = 0.26  # rad
    # A team's chip kickers share one elevation (the chip plate's), so the elevations measured
    # from its chips seen through most of their flight refine this prior for that team: its
    # chips scatter about the team's mean by chip_angle_spread (rad; robots and kicks differ
    # by a degree or two). A chip teaches only when its flight fits free flight (chi^2 per
    # degree of freedom) and its own elevation is known to learn_max_sigma (rad); the last
    # learn_samples chips count.
    chip_angle_spread: float = 0.035
    learn_max_chi2: float = 4.0
    learn_max_sigma: float = 0.05
    learn_samples: int = 20
    # A ball that leaves a kicker's front face slower than min_speed and without our order
    # (a chip straight at a far camera creeps in its image) is watched as a kick that counts
    # only once it proves to be a chip.
    slow_chip_watch: bool = True
    # The kick adds to the kicker's own velocity along its heading (rad, sigma), until a few
    # kicks of that team (learn_min_kicks; flat ones too) show how straight its kickers shoot:
    # then the upper bound of their scatter, at least heading_sigma_min (real kickers stray by
    # a degree or more; a kick measured less precisely than that does not teach). A kick more
    # than heading_outlier off was deflected or misattributed; the last learn_kicks count.
    heading_prior_sigma: float = 0.15  # rad
    heading_sigma_min: float = 0.02  # rad
    heading_outlier: float = 0.3  # rad
    learn_min_kicks: int = 3
    learn_kicks: int = 30
    # Our own chips: the order we sent (speed and elevation) is a prior too. Kickers miss the
    # ordered speed by some 10 %; the elevation is the chip plate's, a few degrees.
    order_speed_sigma: float = 0.1  # fraction of the ordered speed
    order_angle_sigma: float = 0.05  # rad
    # An order counts for a kick up to this long (s) after it was last repeated (firmware keeps
    # the kicker armed a while), and this long before it took effect (latency estimates).
    order_window: float = 0.2
    order_slack: float = 0.05
    # A flight whose measurements leave the fitted projection by this much (m) for
    # flight_abort_frames frames was intercepted: back to flat tracking.
    flight_abort_error: float = 0.12
    flight_abort_frames: int = 3
    # The kick stays reported (KickedBall) until the ball stops or this long (s) passed.
    report_time: float = 5.0


@dataclass(frozen=True)
class PerceptionConfig:
    """All perception parameters."""

    # Latencies (s). Vision: capture until the packet is processed here; radio: command sent
    # until it takes effect on the robot. The world is predicted by both.
    vision_latency: float = 0.045
    radio_latency: float = 0.010
    # Which vision latency predicts the world: "configured" (vision_latency above; the embedded
    # simulator knows it exactly) or "observed" (measured from the packets' capture, send and
    # receive times; a real field or another simulator).
    latency_source: str = "configured"
    # s, vision host to us, added to t_sent - t_capture when the receive times are on another
    # clock than the vision system's (a switched LAN: about a millisecond).
    network_latency: float = 0.001
    # Nominal vision frame period (s), used before the cameras' own rate is known.
    frame_period: float = 1.0 / 60.0
    input: InputConfig = field(default_factory=InputConfig)
    robot: RobotFilterConfig = field(default_factory=RobotFilterConfig)
    robot_model: RobotModelConfig = field(default_factory=RobotModelConfig)
    ball: BallFilterConfig = field(default_factory=BallFilterConfig)
    kick: KickConfig = field(default_factory=KickConfig)

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> PerceptionConfig:
        """A config with the given overrides: {"vision_latency": 0.05, "robot": {...}}."""
        return _override(cls(), values, "perception")


def _override(obj: Any, values: dict[str, Any], where: str) -> Any:
    known = {f.name: f for f in fields(obj)}
    changes: dict[str, Any] = {}
    for key, value in values.items():
        if key not in known:
            raise ValueError(f"{where}: unknown parameter {key!r}; known: {sorted(known)}")
        current = getattr(obj, key)
        if is_dataclass(current) and isinstance(value, dict):
            changes[key] = _override(current, value, f"{where}.{key}")
        elif isinstance(current, frozenset) or (current is None and isinstance(value, list)):
            changes[key] = None if value is None else frozenset(value)
        elif isinstance(current, tuple):
            changes[key] = tuple(value)
        else:
            changes[key] = type(current)(value) if current is not None else value
    return replace(obj, **changes)
