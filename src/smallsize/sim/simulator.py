"""The embedded simulator: physics, emulated vision and radio, and the auto-referee in one object.

    sim = Simulator(FieldGeometry.division_b(), blue=6, yellow=6, seed=1, realism="realistic")
    out = sim.step({BLUE: [RobotCommand(0, forward=1.0)]})
    out.vision     # SSL_WrapperPacket list due this frame (detections, sometimes geometry)
    out.referee    # the Referee message of this frame (None without an auto-referee)
    sim.truth()    # exact state, for tests and benchmarks only

Deterministic: the same seed and the same commands give the same run.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace
from operator import attrgetter

import numpy as np

from smallsize.geom import FieldGeometry
from smallsize.geom.field import BallModel, ChipModel
from smallsize.proto import ssl_gc_referee_message_pb2 as referee_pb2
from smallsize.proto import ssl_vision_wrapper_pb2 as wrapper_pb2
from smallsize.sim import ball_ground as bg
from smallsize.sim.drive import limits_row, robot_inputs
from smallsize.sim.frame_kernel import sim_frame
from smallsize.sim.physics import Physics
from smallsize.sim.radio import COMMAND_TIMEOUT, RadioLink
from smallsize.sim.realism import Realism, realism_preset
from smallsize.sim.referee import AutoReferee, RefereeConfig
from smallsize.sim.robot_spec import RobotSpec
from smallsize.sim.truth import BLUE, YELLOW, SimTruth, TouchKind, frozen_record
from smallsize.sim.vision import VisionEmulator
from smallsize.sim.world import BALL_MASS, BALL_RADIUS, compile_world, team_slots
from smallsize.world.command import RobotCommand

log = logging.getLogger(__name__)
_NO_SLOTS = np.zeros(0, np.int64)
_NO_ROWS = np.zeros((0, 6))
_NO_DRAWS = np.zeros(0)
for _a in (_NO_SLOTS, _NO_ROWS, _NO_DRAWS):
    _a.flags.writeable = False

TeamSetup = int | RobotSpec | list[RobotSpec]
# A command's row for the radio, in COMMAND_FIELDS order.
_COMMAND_ROW = attrgetter(
    "forward", "left", "angular", "kick_speed", "kick_angle_deg", "dribbler_rpm"
)


@dataclass(frozen=True)
class StepResult:
    t: float
    vision: list[wrapper_pb2.SSL_WrapperPacket]
    referee: referee_pb2.Referee | None
    events: list
    truth: SimTruth


def _specs(setup: TeamSetup) -> list[RobotSpec]:
    if isinstance(setup, RobotSpec):
        return [setup] * 11
    if isinstance(setup, int):
        if not 0 <= setup <= 16:
            raise ValueError(f"a team has 0..16 robots, not {setup}")
        return [RobotSpec()] * setup
    return list(setup)


def declared_field(field: FieldGeometry, ground: bg.BallGroundParams) -> FieldGeometry:
    """The field with the ball models this simulator's physics actually follows."""
    # A solid sphere (I = 2/5 m r^2) stops slipping at v0 / (1 + 2/5) = 5/7 v0.
    k_switch = 1.0 / (1.0 + 0.4)
    return replace(
        field,
        ball_model=BallModel(
            acc_slide=-ground.acc_slide, acc_roll=-ground.acc_roll, k_switch=k_switch
        ),
        chip_model=ChipModel(
            damping_xy_first_hop=ground.damping_xy_first_hop,
            damping_xy_other_hops=ground.damping_xy_other_hops,
            damping_z=ground.damping_z,
        ),
    )


class Simulator:
    """A match world. Teams are YELLOW (1) and BLUE (2); robots are addressed by (team, id)."""

    def __init__(
        self,
        field: FieldGeometry | None = None,
        blue: TeamSetup = 11,
        yellow: TeamSetup = 11,
        seed: int = 0,
        realism: str | Realism = "perfect",
        *,
        referee: RefereeConfig | None = None,
        auto_referee: bool = True,
        frame_rate: float = 60.0,
        timestep: float = 1.0 / 360.0,
        ground: bg.BallGroundParams | None = None,
    ) -> None:
        if frame_rate not in (60.0, 75.0):
            raise ValueError("SSL-Vision runs at 60 Hz or 75 Hz")
        self.ground = ground or bg.BallGroundParams()
        self.field = declared_field(field or FieldGeometry.division_a(), self.ground)
        self.realism = realism if isinstance(realism, Realism) else realism_preset(realism)
        self.rng = np.random.default_rng(seed)
        yellow_specs, blue_specs = _specs(yellow), _specs(blue)
        self.slots = team_slots(yellow_specs, blue_specs)
        model, data = compile_world(self.field, self.slots, timestep)
        wall = (
            self.field.half_length + self.field.boundary_width_goal_line,
            self.field.half_width + self.field.boundary_width,
        )
        self.physics = Physics(model, data, self.slots, 1.0 / frame_rate, self.ground, wall)
        self.frame_dt = self.physics.frame_dt
        self.vision = VisionEmulator(self.field, self.realism, self.rng, self.frame_dt)
        self.radio = RadioLink(
            len(self.slots), self.realism.radio_latency, self.realism.radio_loss_prob, self.rng
        )
        self._index = {(s.team, s.robot_id): i for i, s in enumerate(self.slots)}
        self._slot_by_team: dict[int, dict[int, int]] = {}  # team -> robot id -> slot
        for (team, rid), i in self._index.items():
            self._slot_by_team.setdefault(team, {})[rid] = i
        self._limits = np.array([limits_row(s.spec) for s in self.slots]).reshape(-1, 7)
        self.present = self.physics.present  # owned by the physics; read-only here
        self._setpoint = np.zeros((len(self.slots), 3))  # servo ramps, world vx, vy, omega
        self._slot_team = np.array([s.team for s in self.slots], int)
        self._slot_id = np.array([s.robot_id for s in self.slots], int)
        self._slot_team.flags.writeable = False
        self._slot_id.flags.writeable = False
        self._drib_min_rpm = np.array([s.spec.dribbler_min_rpm for s in self.slots])
        self._max_kick = np.array([s.spec.max_kick_speed for s in self.slots], float)
        self._max_chip = np.array([s.spec.max_chip_speed for s in self.slots], float)
        self._kick_recharge = np.array([s.spec.kick_recharge_s for s in self.slots], float)
        self._kick_ready_t = np.zeros(len(self.slots))  # a kicker fires again from this time
        self.frame = 0
        self.t = 0.0
        self.rejected_commands = 0
        if auto_referee:
            cfg = referee or RefereeConfig(division="B" if self.field.field_length < 10 else "A")
            self.referee: AutoReferee | None = AutoReferee(self.field, cfg, rng=self.rng)
            blue_positive = cfg.blue_team_on_positive_half
        else:
            self.referee = None
            blue_positive = True
        self._place_start_formation(blue_positive)
        self._last_truth = self._make_truth((), (), np.zeros(len(self.slots), bool))

    # --- setup --------------------------------------------------------------------------
    def _place_start_formation(self, blue_on_positive: bool) -> None:
        """Each team spread over its own half, facing the other goal."""
        for team in (YELLOW, BLUE):
            rows = [i for i, s in enumerate(self.slots) if s.team == team]
            side = 1.0 if (team == BLUE) == blue_on_positive else -1.0
            for k, i in enumerate(rows):
                col, row = divmod(k, 4)
                x = side * (0.8 + 0.9 * col)
                y = (row - 1.5) * min(0.9, self.field.field_width / 5)
                self.teleport_robot(
                    self.slots[i].team, self.slots[i].robot_id, (x, y), math.pi if side > 0 else 0.0
                )

    def robot_slot(self, team: int, robot_id: int) -> int:
        try:
            return self._index[(team, robot_id)]
        except KeyError:
            raise KeyError(f"no robot {robot_id} in team {team}") from None

    def teleport_ball(self, pos, vel=(0.0, 0.0, 0.0)) -> None:
        self.physics.set_ball(pos, vel, spin_rolling=True)

    def teleport_robot(
        self,
        team: int,
        robot_id: int,
        pos,
        heading: float = 0.0,
        vel=(0.0, 0.0),
        omega: float = 0.0,
        present: bool = True,
    ) -> None:
        i = self.robot_slot(team, robot_id)
        if not present:
            wall_y = self.field.half_width + self.field.boundary_width
            pos = (-self.field.half_length + 0.3 * i, wall_y + 0.6)
            vel, omega = (0.0, 0.0), 0.0
        self.physics.set_robot(i, pos, heading, vel, omega, present)

    def set_radio(
        self, team: int, robot_id: int, latency: float | None = None, loss_prob: float | None = None
    ) -> None:
        """Give one robot its own command latency (s) and loss probability."""
        i = self.robot_slot(team, robot_id)
        if latency is not None:
            if latency < 0:
                raise ValueError("radio latency must be >= 0")
            self.radio.latency[i] = latency
        if loss_prob is not None:
            if not 0.0 <= loss_prob <= 1.0:
                raise ValueError("loss probability must be within [0, 1]")
            self.radio.loss_prob[i] = loss_prob

    def kick_ball(self, speed: float, direction: float, angle_deg: float = 0.0) -> None:
        """Give the resting ball a kick's velocity directly (tests of the ball model)."""
        pos, _ = self.physics.ball_state()
        a = math.radians(angle_deg)
        vel = (
            speed * math.cos(a) * math.cos(direction),
            speed * math.cos(a) * math.sin(direction),
            speed * math.sin(a),
        )
        self.physics.set_ball(pos, vel, spin_rolling=False)

    def geometry(self):
        """The SSL_GeometryData this simulator sends (field, cameras, declared ball models)."""
        return self.vision._geometry

    # --- the frame ----------------------------------------------------------------------
    def step(self, commands: Mapping[int, Iterable[RobotCommand]] | None = None) -> StepResult:
        """Advance one vision frame with these commands; return what the frame produced."""
        slots, rows = self._pack_commands(commands)
        max_kick, max_chip = self._kick_limits()
        state = None  # the state after the frame, where the compiled frame gives it
        if self.physics.native:
            touches, crashes, dribbling, state = self._compiled_frame(
                slots, rows, max_kick, max_chip
            )
        else:
            self.radio.send(self.t, slots, rows)
            active, _ = self.radio.deliver(self.t)
            _, heading, vel, omega = self.physics.robot_state()
            targets, dribbler, kick_speed, kick_angle = robot_inputs(
                active,
                self.present,
                self._drib_min_rpm,
                max_kick,
                max_chip,
                heading,
                vel,
                omega,
                self._setpoint,
                self._limits,
                self.frame_dt,
            )
            self._setpoint = targets
            touches, crashes, dribbling = self.physics.step_frame(
                targets, dribbler, kick_speed, kick_angle
            )
        self._note_kicks(touches)
        self.frame += 1
        self.t = self.frame * self.frame_dt
        truth = self._make_truth(touches, crashes, dribbling, state)
        ref_msg, events = None, []
        if self.referee is not None:
            update = self.referee.update(truth, trusted=True)
            ref_msg, events = update.message, update.new_events  # a fresh list each frame
            if update.ball_teleport is not None:
                self.teleport_ball((*update.ball_teleport, BALL_RADIUS))
                truth = self._make_truth(touches, crashes, dribbling)
        self._last_truth = truth
        # count_nonzero: a C call, where ndarray.all() goes through numpy's Python wrappers.
        if np.count_nonzero(self.present) == self.present.size:
            team, rid, xy, heading = (
                truth.robot_team,
                truth.robot_id,
                truth.robot_pos,
                truth.robot_heading,
            )
        else:
            rows = np.flatnonzero(self.present)
            team, rid = truth.robot_team[rows], truth.robot_id[rows]
            xy, heading = truth.robot_pos[rows], truth.robot_heading[rows]
        packets = self.vision.frame(self.t, truth.ball_pos, True, team, rid, xy, heading)
        return frozen_record(StepResult, self.t, packets, ref_msg, events, truth)

    def _kick_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """The flat and chip speed limits this frame: 0 for a kicker still recharging (a kick
        order then does nothing)."""
        recharging = self._kick_ready_t > self.t
        if not recharging.any():
            return self._max_kick, self._max_chip
        return np.where(recharging, 0.0, self._max_kick), np.where(recharging, 0.0, self._max_chip)

    def _note_kicks(self, touches) -> None:
        for touch in touches:
            if touch.kind in (TouchKind.KICK, TouchKind.CHIP):
                i = self._index[(touch.team, touch.robot_id)]
                self._kick_ready_t[i] = self.t + self._kick_recharge[i]

    def _compiled_frame(self, slots: np.ndarray, rows: np.ndarray, max_kick, max_chip):
        """The radio, the firmware and the physics of one frame in one compiled call
        (frame_kernel.sim_frame): the same kernels, in the same order, as the Python path."""
        radio, ph = self.radio, self.physics
        k = len(slots)
        draws = radio.prepare_send(k) if k else _NO_DRAWS
        n0, t0 = radio._in_flight, ph.t
        q0, v0 = ph._qpos.copy(), ph._qvel.copy()
        sent, radio._in_flight, touch, touch_speed, dribbling, ph.t, state = sim_frame(
            self.t,
            slots,
            rows,
            draws,
            radio.loss_prob,
            radio.latency,
            radio._due,
            radio._slot,
            radio._cmd,
            n0,
            radio.current,
            radio._heard,
            COMMAND_TIMEOUT,
            self._drib_min_rpm,
            max_kick,
            max_chip,
            self._setpoint,
            self._limits,
            ph._ctrl,
            ph._qpos,
            ph._qvel,
            ph._xfrc,
            ph._idx,
            ph._ri,
            ph._rf,
            self.present,
            ph.state,
            ph.params,
            ph._walls,
            *ph._filters,
            ph.h,
            ph.substeps,
            t0,
        )
        radio.lost += k - (sent - n0)
        touches, crashes = ph.finish_frame(touch, touch_speed, t0, q0, v0)
        return touches, crashes, dribbling, state

    def _pack_commands(self, commands) -> tuple[np.ndarray, np.ndarray]:
        """Slots and command rows for this frame; bad commands are counted and dropped."""
        slots, rows = [], []
        by_team, isfinite = self._slot_by_team, math.isfinite
        for team, cmds in (commands or {}).items():
            ids = by_team.get(team)
            for cmd in cmds:
                if type(cmd) is RobotCommand:
                    # A RobotCommand's fields straight from its __dict__: faster than getattr.
                    d = cmd.__dict__
                    slot = ids.get(d["robot_id"]) if ids is not None else None
                    row = f, lf, a, k, ka, dr = (
                        d["forward"],
                        d["left"],
                        d["angular"],
                        d["kick_speed"],
                        d["kick_angle_deg"],
                        d["dribbler_rpm"],
                    )
                    finite = isfinite(f + lf + a + k + ka + dr)
                else:
                    slot = ids.get(cmd.robot_id) if ids is not None else None
                    finite = slot is not None and isfinite(sum(row := _COMMAND_ROW(cmd)))
                # RobotCommand.is_finite's test: any NaN or infinity makes the sum non-finite.
                if slot is None or not finite:
                    # A command for a robot that does not exist, or with NaN: never applied.
                    self.rejected_commands += 1
                    log.debug("rejected command %r for team %s", cmd, team)
                    continue
                slots.append(slot)
                rows.extend(row)  # flat: numpy converts a flat list faster
        if not slots:
            return _NO_SLOTS, _NO_ROWS
        return np.array(slots, np.int64), np.array(rows, float).reshape(-1, 6)

    def truth(self) -> SimTruth:
        return self._last_truth

    def _make_truth(self, touches, crashes, dribbling, state=None) -> SimTruth:
        """The truth now; state: the compiled frame's copy of the state (read here if None)."""
        if state is None:
            pos, heading, vel, omega = self.physics.robot_state()
            bpos, bvel = self.physics.ball_state()
        else:
            pos, heading, vel, omega, bpos, bvel = state
        return frozen_record(
            SimTruth,
            self.t,
            self.frame,
            bpos,
            bvel,
            self._slot_team,
            self._slot_id,
            self.present.copy(),
            pos,
            heading,
            vel,
            omega,
            np.asarray(dribbling, bool),
            tuple(touches),
            tuple(crashes),
        )


__all__ = ["BALL_MASS", "BLUE", "YELLOW", "Simulator", "StepResult", "declared_field"]
