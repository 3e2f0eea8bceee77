"""Perception: SSL_WrapperPacket stream in, WorldState out.

    perception = Perception(our_color=BLUE)
    perception.set_side_from_referee(referee.blue_team_on_positive_half)
    for packet in packets:                       # simulator, UDP or log file: one interface
        perception.process(packet)
    world = perception.world(now)                # predicted to when our next command acts
    perception.record_commands(commands, now)    # what we told our robots (latency replay)

Frame assembly: every camera packet is applied on arrival, as measurements at its own capture
time. Packets whose capture times lie within half a frame of each other form one vision frame
(cycle); the cycle closes when every active camera has reported, or when a later frame starts.
Overlapping cameras update the same filters: a robot seen twice is fused, not duplicated.

Times are the vision system's clock (t_capture); `now` defaults to the newest capture time plus
the vision latency. The world is predicted to now + radio latency, with our robots following the
commands already sent (CMDragons' latency compensation).

Bad input never raises out of `process`: packets of the wrong type or source, from another clock,
late, duplicated or damaged are counted in `counters` and logged (first time per reason as a
warning, then rate-limited debug lines).
"""

from __future__ import annotations

import logging
import math
import time
import uuid
from collections import Counter, deque
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace

import numpy as np
from google.protobuf.message import DecodeError, Message

from smallsize.geom import FieldGeometry
from smallsize.perception.ball import BallTracker
from smallsize.perception.config import PerceptionConfig
from smallsize.perception.detections import BLUE, YELLOW, decode_detection
from smallsize.perception.kick import KickEvent
from smallsize.perception.robots import RobotBank
from smallsize.perception.trajectory import BallTrajectory
from smallsize.proto import ssl_vision_wrapper_pb2 as wrapper_pb2
from smallsize.world.command import RobotCommand
from smallsize.world.state import BallState, RobotState, WorldState

log = logging.getLogger(__name__)

_LOG_INTERVAL = 1.0  # s between debug lines of one kind
# The latency estimate: the median of this many recent packets (4 cameras at 60 Hz: 1.25 s),
# once it has at least LATENCY_MIN_SAMPLES (a late packet or a scheduler hiccup moves a median
# little, a mean much).
LATENCY_SAMPLES = 300
LATENCY_MIN_SAMPLES = 10


@dataclass
class CameraStatus:
    """What is known about one camera's stream (mutable book-keeping)."""

    camera_id: int
    last_capture: float = -math.inf
    last_frame_number: int = -1
    packets: int = 0
    lost: bool = False
    period: float = 0.0  # s, smoothed interval between its frames


class Perception:
    """The tracker. See the module docstring."""

    def __init__(
        self,
        our_color: int = BLUE,
        field: FieldGeometry | None = None,
        config: PerceptionConfig | None = None,
        *,
        vision_latency: float | None = None,
        radio_latency: float | None = None,
        defend_positive_x: bool = False,
        name: str = "smallsize",
        latency_source: str | None = None,
    ) -> None:
        if our_color not in (YELLOW, BLUE):
            raise ValueError(f"our_color must be YELLOW (1) or BLUE (2), not {our_color!r}")
        cfg = config or PerceptionConfig()
        if vision_latency is not None:
            cfg = replace(cfg, vision_latency=float(vision_latency))
        if radio_latency is not None:
            cfg = replace(cfg, radio_latency=float(radio_latency))
        if latency_source is not None:
            cfg = replace(cfg, latency_source=latency_source)
        if cfg.latency_source not in ("configured", "observed"):
            raise ValueError(
                f"latency_source must be 'configured' or 'observed', not {cfg.latency_source!r}"
            )
        self.config = cfg
        self.our_color = our_color
        self.field = field or FieldGeometry.division_a()
        self.geometry_received = False
        self.defend_positive_x = defend_positive_x
        self.counters: Counter[str] = Counter()
        self.cameras: dict[int, CameraStatus] = {}
        self.robots = RobotBank(cfg.robot, cfg.robot_model, cfg.input.max_robot_id + 1)
        self.ball = BallTracker(cfg.ball, cfg.kick)
        self.uuid = str(uuid.uuid4())
        self.name = name
        self.t_capture = -math.inf  # newest capture time processed
        self.frame_number = 0  # closed vision frames (cycles)
        self._cycle_t = -math.inf
        self._cycle_cams: set[int] = set()
        self._cycle_open = False
        self._alien_t = math.nan
        self._alien_count = 0
        self._geometry_keys: set[bytes] = set()
        self._last_log: dict[str, float] = {}
        self._last_now = -math.inf
        # recent receive - capture and sent - capture times (s), for the latency estimate
        self._latency_samples: deque[float] = deque(maxlen=LATENCY_SAMPLES)
        self._processing_samples: deque[float] = deque(maxlen=LATENCY_SAMPLES)
        self._latency_cache: tuple[int, float | None, float | None] | None = None
        self._latency_count = 0
        self._set_bounds()

    # ----- side and colour --------------------------------------------------------------------

    def set_side(self, defend_positive_x: bool) -> None:
        """Which half we defend in the vision frame (the output puts our goal at -x)."""
        self.defend_positive_x = bool(defend_positive_x)

    def set_side_from_referee(self, blue_team_on_positive_half: bool) -> None:
        """From Referee.blue_team_on_positive_half (the blue team defends the +x half)."""
        self.set_side((self.our_color == BLUE) == bool(blue_team_on_positive_half))

    def update_referee(self, referee: Message) -> None:
        """Take the side assignment from a Referee message when it carries one."""
        try:
            if referee.HasField("blue_team_on_positive_half"):
                self.set_side_from_referee(referee.blue_team_on_positive_half)
        except (AttributeError, ValueError):
            self._skip("referee_not_usable", "not a Referee message")

    # ----- input ------------------------------------------------------------------------------

    def process(
        self,
        packet: wrapper_pb2.SSL_WrapperPacket | bytes,
        recv_time: float | None = None,
        sender: tuple[str, int] | None = None,
    ) -> bool:
        """Apply one vision packet. True when it completed a vision frame. Never raises.

        recv_time: when it arrived (our clock; for `observed_latency`); sender: (host, port),
        checked against `InputConfig.hosts`.
        """
        try:
            return self._process(packet, sender, recv_time)
        except Exception:  # the control loop must survive whatever a packet does to us
            self.counters["internal_error"] += 1
            if self._should_log("internal_error"):
                log.exception("perception: error while processing a packet (skipped)")
            return False

    def process_many(self, packets: Iterable, sender: tuple[str, int] | None = None) -> bool:
        """Apply several packets; True when any of them completed a frame."""
        done = False
        for p in packets:
            done |= self.process(p, sender=sender)
        return done

    def step(
        self, packets: Iterable, now: float | None = None, lookahead: float | None = None
    ) -> WorldState:
        """Apply a batch of packets and return the world (the simulator loop's one call)."""
        self.process_many(packets)
        return self.world(now, lookahead)

    @property
    def observed_latency(self) -> float | None:
        """Capture to receive (s): the median of the recent receive time minus capture time,
        when the receive times passed to `process` are on the vision clock (same host, or
        synchronized clocks); None otherwise or before enough packets."""
        return self._latency_medians()[0]

    @property
    def processing_latency(self) -> float | None:
        """Capture to send (s) inside the vision system: the median of t_sent - t_capture;
        None when the source does not fill t_sent."""
        return self._latency_medians()[1]

    @property
    def vision_latency(self) -> float:
        """The capture-to-us latency the world is predicted by (s). `latency_source`
        "configured": `config.vision_latency`. "observed": `observed_latency` when known, else
        `processing_latency` plus `config.network_latency` (clocks not synchronized), else
        the configured figure."""
        cfg = self.config
        if cfg.latency_source == "observed":
            observed, processing = self._latency_medians()
            if observed is not None:
                return observed
            if processing is not None:
                return processing + cfg.network_latency
        return cfg.vision_latency

    def _latency_medians(self) -> tuple[float | None, float | None]:
        # the medians only when asked, and once per new packet (a median over a few hundred)
        cache = self._latency_cache
        if cache is not None and cache[0] == self._latency_count:
            return cache[1], cache[2]
        out = []
        for samples in (self._latency_samples, self._processing_samples):
            out.append(float(np.median(samples)) if len(samples) >= LATENCY_MIN_SAMPLES else None)
        observed, processing = out
        if observed is not None and not 0.0 <= observed <= self.config.input.max_packet_age:
            observed = None  # another clock, a few hundred ms away: not a latency
        self._latency_cache = (self._latency_count, observed, processing)
        return observed, processing

    def _note_latency(self, recv_time: float | None, det) -> None:
        t_capture = float(det.t_capture)
        processing = float(det.t_sent) - t_capture
        if 0.0 <= processing < self.config.input.max_packet_age and det.t_sent != 0.0:
            self._processing_samples.append(processing)
            self._latency_count += 1
        if recv_time is None:
            return
        d = float(recv_time) - t_capture
        if not -0.5 < d < 1.0:  # another clock: nothing to learn
            return
        self._latency_samples.append(d)
        self._latency_count += 1

    def _process(self, packet, sender, recv_time=None) -> bool:
        cfg = self.config.input
        self.counters["packets"] += 1
        if isinstance(packet, bytes | bytearray | memoryview):
            try:
                packet = wrapper_pb2.SSL_WrapperPacket.FromString(bytes(packet))
            except DecodeError:
                self._skip("undecodable", "bytes that are not an SSL_WrapperPacket")
                return False
        if not isinstance(packet, wrapper_pb2.SSL_WrapperPacket):
            self._skip("wrong_type", f"a {type(packet).__name__}, not an SSL_WrapperPacket")
            return False
        if cfg.hosts is not None and (sender is None or sender[0] not in cfg.hosts):
            self._skip("wrong_host", f"packet from {sender}")
            return False
        if cfg.sources is not None and packet.source not in cfg.sources:
            self._skip("wrong_source", f"SSL_WrapperPacket.source = {packet.source}")
            return False
        done = False
        if packet.HasField("geometry"):
            self._geometry(packet.geometry)
        if packet.HasField("detection"):
            done = self._detection(packet.detection)
            self._note_latency(recv_time, packet.detection)
        elif not packet.HasField("geometry"):
            self._skip("empty_packet", "packet with neither detection nor geometry")
        return done

    def _geometry(self, geo) -> None:
        key = geo.SerializeToString(deterministic=True)
        if key in self._geometry_keys:
            return
        try:
            g = FieldGeometry.from_ssl(geo, name="vision")
        except ValueError as e:
            self._skip("bad_geometry", str(e))
            return
        self.counters["geometry_updates"] += 1
        if len(self._geometry_keys) > 64:  # a source that changes it every packet
            self._geometry_keys.clear()
        self._geometry_keys.add(key)
        self.field = self.field.merge(g) if self.geometry_received else g
        self.geometry_received = True
        self._set_bounds()

    def _set_bounds(self) -> None:
        w = self.field.wall_rect
        m = self.config.input.field_margin
        self._bounds = (float(w.x_max) + m, float(w.y_max) + m)
        self._cam_pos = {c.camera_id: c.position for c in self.field.cameras}

    def _detection(self, det) -> bool:
        cfg = self.config.input
        t = float(det.t_capture)
        if not math.isfinite(t):
            self._skip("bad_timestamp", f"t_capture = {t}")
            return False
        if math.isfinite(self.t_capture) and abs(t - self.t_capture) > cfg.max_clock_jump:
            if not self._alien_clock(t):
                return False
        elif self._alien_count:
            self._alien_count = 0
        if t < self.t_capture - cfg.max_packet_age:
            self._skip("late_packet", f"captured {self.t_capture - t:.3f} s before the newest")
            return False
        cam_id = int(det.camera_id)
        cam = self.cameras.get(cam_id)
        if cam is None:
            cam = self.cameras[cam_id] = CameraStatus(cam_id)
            if self.geometry_received and cam_id not in self._cam_pos:
                self._skip("unknown_camera", f"camera {cam_id} is not in the geometry")
        if abs(t - cam.last_capture) < 1e-6 and det.frame_number == cam.last_frame_number:
            self._skip("duplicate_packet", f"camera {cam_id} frame {det.frame_number} again")
            return False
        if t < cam.last_capture:
            self.counters["out_of_order"] += 1
        elif math.isfinite(cam.last_capture):
            dt = t - cam.last_capture
            cam.period = dt if cam.period == 0.0 else 0.9 * cam.period + 0.1 * min(dt, 0.1)
        if cam.lost:
            cam.lost = False
            self.counters["camera_recovered"] += 1
            log.info("perception: camera %d is sending again", cam_id)
        cam.last_capture = max(cam.last_capture, t)
        cam.last_frame_number = int(det.frame_number)
        cam.packets += 1
        # a new frame: close the one before
        done = False
        half = 0.5 * self.config.frame_period
        if t > self._cycle_t + half:
            if self._cycle_open:
                self._end_cycle()
                done = True
            self._cycle_t = t
            self._cycle_cams = set()
            self._cycle_open = True
        self.t_capture = max(self.t_capture, t)
        self.counters["detection_frames"] += 1
        frame = decode_detection(det, cfg, self._bounds, self.counters)
        self.robots.update(
            frame.robot_team, frame.robot_id, frame.robot_xy, frame.robot_theta, t, self.counters
        )
        self.ball.update(frame, self.robots, self.field, self._cam_pos.get(cam_id), self.counters)
        if abs(t - self._cycle_t) <= half:
            self._cycle_cams.add(cam_id)
        if self._cycle_open and self._active_cameras() <= self._cycle_cams:
            self._end_cycle()
            done = True
        return done

    def _alien_clock(self, t: float) -> bool:
        """A capture time far from the stream's: drop it, unless a new clock persists."""
        cfg = self.config.input
        if self._alien_count and abs(t - self._alien_t) < 1.0:
            self._alien_count += 1
        else:
            self._alien_count = 1
        self._alien_t = t
        if self._alien_count < cfg.clock_reset_packets:
            self._skip("clock_jump", f"t_capture {t:.3f} s vs the stream's {self.t_capture:.3f} s")
            return False
        log.warning("perception: vision clock moved to %.3f s; tracking restarts", t)
        self.counters["clock_reset"] += 1
        self.reset_tracking()
        return True

    def reset_tracking(self) -> None:
        """Forget every track and camera timing (the field geometry is kept)."""
        self.robots.reset()
        self.ball.reset()
        self.cameras.clear()
        self.t_capture = -math.inf
        self._cycle_t = -math.inf
        self._cycle_cams = set()
        self._cycle_open = False
        self._alien_count = 0

    def _active_cameras(self) -> set[int]:
        timeout = self.config.input.camera_timeout
        newest = self.t_capture
        return {c.camera_id for c in self.cameras.values() if newest - c.last_capture <= timeout}

    def _end_cycle(self) -> None:
        self._cycle_open = False
        t = self._cycle_t
        self.frame_number += 1
        newest = self.t_capture
        timeout = self.config.input.camera_timeout
        for cam in self.cameras.values():
            if not cam.lost and newest - cam.last_capture > timeout:
                cam.lost = True
                self.counters["camera_lost"] += 1
                log.warning(
                    "perception: camera %d sent nothing for %.2f s",
                    cam.camera_id,
                    newest - cam.last_capture,
                )
        self.robots.end_cycle(t, t, self.counters)
        self.ball.end_cycle(t, self.robots, self.field, self.counters)

    def flush(self) -> bool:
        """Close the open frame now (end of a log, or a camera known to be missing)."""
        if self._cycle_open:
            self._end_cycle()
            return True
        return False

    # ----- commands ---------------------------------------------------------------------------

    def record_command(self, command: RobotCommand, t_sent: float | None = None) -> None:
        """Remember a command sent to one of our robots (for the latency replay).

        t_sent is in the vision clock; default: the `now` of the last `world()` call (or the
        newest capture time plus the vision latency).
        """
        try:
            rid = int(command.robot_id)
            if not 0 <= rid <= self.config.input.max_robot_id or not command.is_finite():
                self.counters["bad_command"] += 1
                return
            t = self._now() if t_sent is None else float(t_sent)
            if not math.isfinite(t):
                self.counters["bad_command"] += 1
                return
            row = self.robots.row(self.our_color, rid)
            t_on = t + self.config.radio_latency
            self.robots.add_command(
                row, t_on, float(command.forward), float(command.left), float(command.angular)
            )
            self.ball.note_kick_order(
                row, t_on, float(command.kick_speed), math.radians(float(command.kick_angle_deg))
            )
        except (AttributeError, TypeError, ValueError):
            self.counters["bad_command"] += 1

    def record_commands(
        self, commands: Iterable[RobotCommand] | Mapping[int, Iterable[RobotCommand]], t_sent=None
    ) -> None:
        """record_command for each; also takes the simulator's {team: [commands]} mapping."""
        if isinstance(commands, Mapping):
            commands = commands.get(self.our_color, ())
        for c in commands:
            self.record_command(c, t_sent)

    # ----- output -----------------------------------------------------------------------------

    def _now(self) -> float:
        if math.isfinite(self._last_now) and self._last_now >= self.t_capture:
            return self._last_now
        return self.t_capture + self.vision_latency

    def world(self, now: float | None = None, lookahead: float | None = None) -> WorldState:
        """The world at now + lookahead (defaults: newest capture + vision latency, and the
        radio latency), team-normalized: our goal at -x."""
        if now is None:
            now = self.t_capture + self.vision_latency
        else:
            self._last_now = float(now)
        if not math.isfinite(now):
            now = 0.0
        la = self.config.radio_latency if lookahead is None else lookahead
        t = now + la
        return self._world_at(t)

    def world_at_capture(self) -> WorldState:
        """The filtered world at the newest capture time (no latency prediction)."""
        t = self.t_capture if math.isfinite(self.t_capture) else 0.0
        return self._world_at(t)

    def _world_at(self, t: float) -> WorldState:
        bank = self.robots
        rows = bank.reported()
        flip = self.defend_positive_x
        sign = -1.0 if flip else 1.0
        ours: list[RobotState] = []
        theirs: list[RobotState] = []
        if len(rows):
            pos, th, vel, om = bank.predict(rows, t)
            if flip:
                pos, vel = -pos, -vel
                th = (th + 2.0 * math.pi) % (2.0 * math.pi) - math.pi
            newest = self.t_capture
            vis_t = self.config.robot.visible_timeout
            teams = rows // bank.n_ids + 1
            ids = rows % bank.n_ids
            last = bank.last_seen[rows]
            for j in range(len(rows)):
                rs = RobotState(
                    robot_id=int(ids[j]),
                    pos=pos[j],
                    heading=float(th[j]),
                    vel=vel[j],
                    omega=float(om[j]),
                    visible=bool(newest - last[j] <= vis_t),
                    last_seen=float(last[j]),
                )
                (ours if teams[j] == self.our_color else theirs).append(rs)
        est = self.ball.estimate(t, bank, self.field)
        if est is None:
            r = self.field.ball_radius
            ball = BallState(np.array([0.0, 0.0, r]), np.zeros(3), visible=False, last_seen=0.0)
            traj = None
        else:
            p, v = est.pos.copy(), est.vel.copy()
            p[:2] *= sign
            v[:2] *= sign
            carrier = None
            if est.carrier is not None:
                team, rid = bank.team_id(est.carrier)
                carrier = (team == self.our_color, rid)
            ball = BallState(
                p,
                v,
                visible=est.visible,
                chipped=est.chipped,
                last_seen=est.last_seen,
                carrier=carrier,
                visibility=est.visibility,
            )
            traj = est.trajectory.rotated() if flip else est.trajectory
        kick = self.ball.last_kick
        if kick is not None and flip:
            kick = kick.rotated()
        return WorldState(
            t=t,
            field=self.field,
            ball=ball,
            ours=tuple(sorted(ours, key=lambda r: r.robot_id)),
            theirs=tuple(sorted(theirs, key=lambda r: r.robot_id)),
            ball_trajectory=traj,
            t_capture=self.t_capture if math.isfinite(self.t_capture) else 0.0,
            frame_number=self.frame_number,
            kick=kick,
        )

    @property
    def kicks(self) -> list[KickEvent]:
        """Every kick detected so far (vision frame, most recent last; the last 32)."""
        return list(self.ball.kicks)

    @property
    def last_kick(self) -> KickEvent | None:
        """The kick whose ball is still moving (vision frame), else None."""
        return self.ball.last_kick

    def tracker_packet(self, t: float | None = None):
        """The state at t (default: newest capture) as a TrackerWrapperPacket (vision frame)."""
        from smallsize.perception.tracker import tracker_packet

        return tracker_packet(self, t)

    def ball_trajectory(self, t: float | None = None) -> BallTrajectory | None:
        """The primary ball's trajectory from t (vision frame; default: newest capture)."""
        t = self.t_capture if t is None else t
        est = self.ball.estimate(t, self.robots, self.field)
        return None if est is None else est.trajectory

    # ----- logging ----------------------------------------------------------------------------

    def _skip(self, reason: str, detail: str) -> None:
        self.counters[reason] += 1
        if self.counters[reason] == 1:
            log.warning("perception: skipped %s (%s)", reason.replace("_", " "), detail)
        elif self._should_log(reason):
            log.debug(
                "perception: skipped %s x%d (latest: %s)", reason, self.counters[reason], detail
            )

    def _should_log(self, reason: str) -> bool:
        now = time.monotonic()
        if now - self._last_log.get(reason, -math.inf) >= _LOG_INTERVAL:
            self._last_log[reason] = now
            return True
        return False
