"""One vision frame of physics: drive servos, ball on the carpet, dribblers, kickers, contacts.

The frame is split into runs of MuJoCo sub-steps during which the applied forces stay constant
(the ball rolling freely needs one run, or two when it stops sliding). Near robots or walls, in
flight, or while dribbled, the ball is handled sub-step by sub-step so contacts, touchdowns and
kicks happen at the right moment.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from smallsize.sim import ball_ground as bg
from smallsize.sim.truth import BallTouch, RobotCrash, TouchKind
from smallsize.sim.world import BALL_MASS, BALL_RADIUS, RobotSlot

# The ball counts as near something (sub-step handling) within this distance of a robot or wall.
_NEAR = 0.35
# The kicker zone reaches this far in front of the face (ball centre beyond touching).
_KICK_REACH = 0.012


@dataclass
class KickOrder:
    """A kicker armed for this frame: it fires when the ball is in its zone."""

    speed: float  # m/s, 3D ball speed added along the kick direction
    angle: float  # rad above the ground; 0 for a flat kick


class Physics:
    """MuJoCo world plus the models MuJoCo does not cover. Owns MjModel and MjData."""

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        slots: list[RobotSlot],
        frame_dt: float,
        ground: bg.BallGroundParams,
        wall_box: tuple[float, float],
    ) -> None:
        self.m, self.d, self.slots = model, data, slots
        self.ground = ground
        self.n = len(slots)
        self.substeps = max(1, round(frame_dt / model.opt.timestep))
        self.h = model.opt.timestep
        self.frame_dt = self.substeps * self.h
        self.wall_x, self.wall_y = wall_box
        self.ball_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "ball")
        self.ball_geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "ball")
        self.ball_q = model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "ball")]
        self.ball_v = model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "ball")]
        self.ball_inertia = float(model.body_inertia[self.ball_body][0])

        def geom(name: str) -> int:
            return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)

        self.robot_geoms = np.array([geom(f"robot{i}") for i in range(self.n)], dtype=int)
        hull_geoms = np.array([geom(f"hull{i}") for i in range(self.n)], dtype=int)
        # Ball contacts name the face mesh, robot-robot contacts the hull: both map to the slot.
        self.geom_to_robot = np.full(model.ngeom, -1)
        self.geom_to_robot[self.robot_geoms] = np.arange(self.n)
        self.geom_to_robot[hull_geoms] = np.arange(self.n)
        joints = [
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"r{i}x") for i in range(self.n)
        ]
        # Each robot's joints are laid out x, y, yaw consecutively.
        self.robot_q = np.array([model.jnt_qposadr[j] for j in joints], dtype=int)
        self.robot_v = np.array([model.jnt_dofadr[j] for j in joints], dtype=int)
        self.face = np.array([s.spec.center_to_dribbler for s in slots])
        self.face_half = np.array([s.spec.front_half_width for s in slots])
        self.drib_force = np.array([s.spec.dribbler_max_force for s in slots])
        self.airborne = False
        self.hop = 0
        self._contact_pairs: set[int] = set()  # a * 1024 + b for robot slots a < b
        self.t = 0.0

    # --- state access -------------------------------------------------------------------
    def robot_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Positions (N,2), headings (N,), velocities (N,2), angular velocities (N,)."""
        q = self.d.qpos[self.robot_q[:, None] + np.arange(3)]
        v = self.d.qvel[self.robot_v[:, None] + np.arange(3)]
        return q[:, :2].copy(), q[:, 2].copy(), v[:, :2].copy(), v[:, 2].copy()

    def ball_state(self) -> tuple[np.ndarray, np.ndarray]:
        q, v = self.ball_q, self.ball_v
        return self.d.qpos[q : q + 3].copy(), self.d.qvel[v : v + 3].copy()

    def _ball_omega_world(self) -> np.ndarray:
        mat = np.empty(9)
        mujoco.mju_quat2Mat(mat, self.d.qpos[self.ball_q + 3 : self.ball_q + 7])
        return mat.reshape(3, 3) @ self.d.qvel[self.ball_v + 3 : self.ball_v + 6]

    def _set_ball_omega_world(self, w) -> None:
        # Resetting the (invisible) orientation keeps the local and world frames equal.
        self.d.qpos[self.ball_q + 3 : self.ball_q + 7] = (1.0, 0.0, 0.0, 0.0)
        self.d.qvel[self.ball_v + 3 : self.ball_v + 6] = w

    def set_ball(self, pos, vel=(0.0, 0.0, 0.0), spin_rolling: bool = True) -> None:
        pos = np.asarray(pos, float)
        z = pos[2] if pos.size > 2 else BALL_RADIUS
        vel = np.asarray(vel, float)
        vel = np.concatenate([vel, [0.0] * (3 - vel.size)])
        self.d.qpos[self.ball_q : self.ball_q + 3] = (pos[0], pos[1], max(z, BALL_RADIUS))
        self.d.qvel[self.ball_v : self.ball_v + 3] = vel
        w = (*bg.rolling_spin(vel[0], vel[1], BALL_RADIUS), 0.0) if spin_rolling else (0, 0, 0)
        self._set_ball_omega_world(w)
        self.airborne = z > BALL_RADIUS + 1e-4 or vel[2] > 0
        self.hop = 0
        mujoco.mj_forward(self.m, self.d)

    def set_robot(self, index: int, pos, heading: float, vel=(0.0, 0.0), omega: float = 0.0):
        q, v = self.robot_q[index], self.robot_v[index]
        self.d.qpos[q : q + 3] = (pos[0], pos[1], heading)
        self.d.qvel[v : v + 3] = (vel[0], vel[1], omega)
        self.d.ctrl[3 * index : 3 * index + 3] = (vel[0], vel[1], omega)
        mujoco.mj_forward(self.m, self.d)

    # --- the frame ----------------------------------------------------------------------
    def step_frame(
        self,
        vel_targets: np.ndarray,
        dribbler_on: np.ndarray,
        kicks: dict[int, KickOrder],
    ) -> tuple[list[BallTouch], list[RobotCrash], np.ndarray]:
        """Advance one frame. vel_targets (N,3) world vx, vy, omega for the servos.

        Returns the touches, the new robot-robot crashes, and which robots dribble the ball.
        """
        d = self.d
        d.ctrl[:] = vel_targets.reshape(-1)
        pos0, _, vel0, _ = self.robot_state()
        touches: dict[tuple[int, str], BallTouch] = {}
        dribbling = np.zeros(self.n, bool)
        kicks = dict(kicks)
        left = self.substeps
        while left > 0:
            near = self._ball_near_something()
            careful = near or self.airborne
            n = 1 if careful else left
            if not self.airborne:
                n = self._apply_ground(n)
            else:
                d.xfrc_applied[self.ball_body] = 0.0
                t_down = bg.time_to_touchdown(
                    d.qpos[self.ball_q + 2], d.qvel[self.ball_v + 2], BALL_RADIUS
                )
                n = max(1, min(n, int(t_down / self.h)))
            if careful:
                self._dribble_and_kick(dribbler_on, kicks, touches, dribbling)
            mujoco.mj_step(self.m, d, nstep=n)
            left -= n
            self.t += n * self.h
            if self.airborne:
                self._maybe_touch_down()
            else:
                self._pin_to_carpet()
            if careful:
                self._ball_contacts(touches)
        d.xfrc_applied[self.ball_body] = 0.0
        crashes = self._crashes(pos0, vel0)
        return list(touches.values()), crashes, dribbling

    # --- pieces -------------------------------------------------------------------------
    def _ball_near_something(self) -> bool:
        bx, by = self.d.qpos[self.ball_q], self.d.qpos[self.ball_q + 1]
        if abs(bx) > self.wall_x - _NEAR or abs(by) > self.wall_y - _NEAR:
            return True
        q = self.d.qpos[self.robot_q]
        qy = self.d.qpos[self.robot_q + 1]
        return bool(np.any((q - bx) ** 2 + (qy - by) ** 2 < (_NEAR + 0.09) ** 2))

    def _apply_ground(self, n_max: int) -> int:
        d = self.d
        v = d.qvel[self.ball_v : self.ball_v + 2]
        w = self._ball_omega_world()
        act = bg.ground_action(
            (v[0], v[1]), (w[0], w[1]), BALL_MASS, self.ball_inertia, BALL_RADIUS, self.ground
        )
        self._set_ball_omega_world(w)
        d.xfrc_applied[self.ball_body, :3] = act.force
        d.xfrc_applied[self.ball_body, 3:] = act.torque
        # Stop the run where the regime changes; the remainder goes in the next run.
        steps_to_change = act.duration / self.h
        if steps_to_change < 1.0:
            self._settle(act)
            return n_max
        return n_max if steps_to_change >= n_max else max(1, int(steps_to_change))

    def _settle(self, act: bg.GroundAction) -> None:
        """The regime ends within one sub-step: snap to rolling, or to rest."""
        d = self.d
        vx, vy = d.qvel[self.ball_v], d.qvel[self.ball_v + 1]
        speed = math.hypot(vx, vy)
        w = self._ball_omega_world()
        ux, uy = bg.slip_velocity(vx, vy, w[0], w[1], BALL_RADIUS)
        if math.hypot(ux, uy) > 1e-6:
            # Slipping ends now: rolling spin for the current velocity.
            self._set_ball_omega_world((*bg.rolling_spin(vx, vy, BALL_RADIUS), w[2]))
        elif speed < self.ground.acc_roll * self.h * 2:
            d.qvel[self.ball_v : self.ball_v + 2] = 0.0
            self._set_ball_omega_world((0.0, 0.0, 0.0))
        act2 = bg.ground_action(
            (d.qvel[self.ball_v], d.qvel[self.ball_v + 1]),
            tuple(self._ball_omega_world()[:2]),
            BALL_MASS,
            self.ball_inertia,
            BALL_RADIUS,
            self.ground,
        )
        d.xfrc_applied[self.ball_body, :3] = act2.force
        d.xfrc_applied[self.ball_body, 3:] = act2.torque

    def _pin_to_carpet(self) -> None:
        d = self.d
        vz = d.qvel[self.ball_v + 2]
        if vz > 0.05:  # something (a chip, a robot's edge) threw the ball up
            self.airborne = True
            self.hop = 0
            return
        d.qpos[self.ball_q + 2] = BALL_RADIUS
        d.qvel[self.ball_v + 2] = 0.0

    def _maybe_touch_down(self) -> None:
        d = self.d
        z, vz = d.qpos[self.ball_q + 2], d.qvel[self.ball_v + 2]
        if vz >= 0 or z > BALL_RADIUS + abs(vz) * self.h * 0.5 + 1e-5:
            return
        vel = tuple(d.qvel[self.ball_v : self.ball_v + 3])
        new, flying = bg.bounce(vel, self.hop, self.ground)
        self.hop += 1
        d.qpos[self.ball_q + 2] = BALL_RADIUS
        d.qvel[self.ball_v : self.ball_v + 3] = new
        # After a hop the ball leaves rolling (the fixed-loss model folds the spin-up in).
        self._set_ball_omega_world((*bg.rolling_spin(new[0], new[1], BALL_RADIUS), 0.0))
        if not flying:
            self.airborne = False

    def _ball_local(self) -> tuple[np.ndarray, np.ndarray]:
        """Ball centre in every robot's frame: (forward, left)."""
        bx, by = self.d.qpos[self.ball_q], self.d.qpos[self.ball_q + 1]
        q = self.d.qpos[self.robot_q[:, None] + np.arange(3)]
        dx, dy = bx - q[:, 0], by - q[:, 1]
        c, s = np.cos(q[:, 2]), np.sin(q[:, 2])
        return c * dx + s * dy, -s * dx + c * dy

    def _in_front_zone(self) -> np.ndarray:
        fwd, left = self._ball_local()
        z = self.d.qpos[self.ball_q + 2]
        touching = self.face + BALL_RADIUS
        return (
            (fwd > touching - 0.01)
            & (fwd < touching + _KICK_REACH)
            & (np.abs(left) < self.face_half)
            & (z < 0.1)
        )

    def _dribble_and_kick(self, dribbler_on, kicks, touches, dribbling) -> None:
        d = self.d
        zone = self._in_front_zone()
        if not zone.any():
            return
        q = self.d.qpos[self.robot_q[:, None] + np.arange(3)]
        for i in np.flatnonzero(zone):
            slot = self.slots[i]
            c, s = math.cos(q[i, 2]), math.sin(q[i, 2])
            if i in kicks and self._ball_not_approaching(i, c, s):
                order = kicks.pop(i)
                ca, sa = math.cos(order.angle), math.sin(order.angle)
                # The kicker adds its impulse to whatever the contact already did to the ball.
                d.qvel[self.ball_v : self.ball_v + 3] += (
                    order.speed * ca * c,
                    order.speed * ca * s,
                    order.speed * sa,
                )
                d.xfrc_applied[self.ball_body, :3] = (0.0, 0.0, 0.0)
                if order.angle > 0:
                    self.airborne = True
                self.hop = 0
                speed = float(np.linalg.norm(d.qvel[self.ball_v : self.ball_v + 3]))
                kind = TouchKind.CHIP if order.angle > 0 else TouchKind.KICK
                touches[(i, kind.value)] = BallTouch(slot.team, slot.robot_id, kind, self.t, speed)
                continue
            # The dribbler also catches a ball hopping just off the carpet.
            if dribbler_on[i] and d.qpos[self.ball_q + 2] < BALL_RADIUS + 0.01:
                self._pull_ball(i, q[i])
                dribbling[i] = True
                touches.setdefault(
                    (i, "dribble"), BallTouch(slot.team, slot.robot_id, TouchKind.DRIBBLE, self.t)
                )

    def _ball_not_approaching(self, i: int, c: float, s: float) -> bool:
        """True once the face contact has done its part: the kicker's impulse comes on top."""
        rv = self.d.qvel[self.robot_v[i] : self.robot_v[i] + 2]
        bv = self.d.qvel[self.ball_v : self.ball_v + 2]
        return (bv[0] - rv[0]) * c + (bv[1] - rv[1]) * s > -0.05

    def _pull_ball(self, i: int, qi: np.ndarray) -> None:
        """Dribbler: a capped spring-damper toward the face centre; past the cap it slips away."""
        d = self.d
        c, s = math.cos(qi[2]), math.sin(qi[2])
        hold = self.face[i] + BALL_RADIUS - 0.002
        target = np.array([qi[0] + hold * c, qi[1] + hold * s])
        rv = d.qvel[self.robot_v[i] : self.robot_v[i] + 3]
        # Velocity of the hold point on the robot (translation plus rotation).
        v_point = np.array([rv[0] - rv[2] * hold * s, rv[1] + rv[2] * hold * c])
        p = d.qpos[self.ball_q : self.ball_q + 2]
        v = d.qvel[self.ball_v : self.ball_v + 2]
        f = BALL_MASS * (400.0 * (target - p) + 40.0 * (v_point - v))
        mag = float(np.hypot(*f))
        if mag > self.drib_force[i]:
            f *= self.drib_force[i] / mag
        d.xfrc_applied[self.ball_body, 0:2] += f
        # A dribbled ball rolls with the robot: no sliding spin left over.
        self._set_ball_omega_world((*bg.rolling_spin(v[0], v[1], BALL_RADIUS), 0.0))

    def _ball_contacts(self, touches) -> None:
        d = self.d
        nc = d.ncon
        if nc == 0:
            return
        g1 = d.contact.geom1[:nc]
        g2 = d.contact.geom2[:nc]
        other = np.where(g1 == self.ball_geom, g2, np.where(g2 == self.ball_geom, g1, -1))
        for g in other[other >= 0]:
            i = self.geom_to_robot[g]
            if i >= 0:
                slot = self.slots[i]
                touches.setdefault(
                    (int(i), "contact"),
                    BallTouch(slot.team, slot.robot_id, TouchKind.CONTACT, self.t),
                )

    def _crashes(self, pos0: np.ndarray, vel0: np.ndarray) -> list[RobotCrash]:
        d = self.d
        nc = d.ncon
        pairs = set()
        if nc:
            r1 = self.geom_to_robot[d.contact.geom1[:nc]]
            r2 = self.geom_to_robot[d.contact.geom2[:nc]]
            both = (r1 >= 0) & (r2 >= 0)
            lo, hi = np.minimum(r1[both], r2[both]), np.maximum(r1[both], r2[both])
            pairs = set((lo * 1024 + hi).tolist())
        crashes = []
        for key in pairs - self._contact_pairs:
            a, b = divmod(key, 1024)
            line = pos0[b] - pos0[a]
            dist = float(np.hypot(*line))
            if dist < 1e-9:
                continue
            u = line / dist
            closing = float(np.dot(vel0[a] - vel0[b], u))
            mid = (pos0[a] + pos0[b]) / 2
            crashes.append(
                RobotCrash(
                    int(a),
                    int(b),
                    max(closing, 0.0),
                    float(np.hypot(*vel0[a])),
                    float(np.hypot(*vel0[b])),
                    (float(mid[0]), float(mid[1])),
                )
            )
        self._contact_pairs = pairs
        return crashes
