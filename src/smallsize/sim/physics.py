"""One vision frame of physics: drive servos, ball on the carpet, dribblers, kickers, contacts.

The frame is split into runs of MuJoCo sub-steps during which the applied forces stay constant
(a ball rolling freely needs one run, or two when it stops sliding). Near robots or walls, or in
flight, the ball is handled sub-step by sub-step so contacts, touchdowns and kicks happen at the
right moment. The per-sub-step work is in ball_kernels.py (numba).

Where MuJoCo's library can be found (mj_native.py), the whole loop runs compiled
(ball_kernels.frame_substeps, called by the Simulator through frame_kernel.sim_frame), and for
each frame the robots' hulls and the ball that cannot reach a wall within it skip MuJoCo's
wall tests (ball_kernels.set_wall_filters), those that can touch nothing at all leave MuJoCo's
broad phase for the frame (ball_kernels.isolate_bodies), and MuJoCo's profiling timer is off
during the sub-steps: the same contacts, found in the same order, so the same run as the Python
loop (`_python_substeps`, kept for when the library is not found).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from smallsize.sim import ball_kernels as bk
from smallsize.sim.ball_ground import BallGroundParams, rolling_spin
from smallsize.sim.mj_native import MJ_STEP, MJCB_TIME
from smallsize.sim.truth import BallTouch, RobotCrash, TouchKind
from smallsize.sim.world import (
    BALL_FAR_FILTER,
    BALL_FILTER,
    BALL_MASS,
    BALL_RADIUS,
    FACE_FILTER,
    HULL_FAR_FILTER,
    HULL_FILTER,
    WALL_FILTER,
    RobotSlot,
)

# The ball counts as near something (sub-step handling) within this distance of a robot or wall.
_NEAR = 0.3
# The kicker zone reaches this far in front of the face (ball centre beyond touching).
_KICK_REACH = 0.012
_TOUCH_KINDS = (
    (bk.TOUCH_KICK, TouchKind.KICK),
    (bk.TOUCH_CHIP, TouchKind.CHIP),
    (bk.TOUCH_DRIBBLE, TouchKind.DRIBBLE),
    (bk.TOUCH_CONTACT, TouchKind.CONTACT),
)


class Physics:
    """MuJoCo world plus the models MuJoCo does not cover. Owns MjModel and MjData."""

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        slots: list[RobotSlot],
        frame_dt: float,
        ground: BallGroundParams,
        wall_box: tuple[float, float],
    ) -> None:
        self.m, self.d, self.slots = model, data, slots
        # Views of MjData's arrays (fixed for its lifetime), to skip the binding's lookups.
        self._qpos, self._qvel = data.qpos, data.qvel
        self._ctrl, self._xfrc = data.ctrl, data.xfrc_applied
        self.n = len(slots)
        self.substeps = max(1, round(frame_dt / model.opt.timestep))
        self.h = model.opt.timestep
        self.frame_dt = self.substeps * self.h

        def ident(kind, name: str) -> int:
            return mujoco.mj_name2id(model, kind, name)

        geom, joint = mujoco.mjtObj.mjOBJ_GEOM, mujoco.mjtObj.mjOBJ_JOINT
        self.ball_body = ident(mujoco.mjtObj.mjOBJ_BODY, "ball")
        self.ball_q = int(model.jnt_qposadr[ident(joint, "ball")])
        self.ball_v = int(model.jnt_dofadr[ident(joint, "ball")])
        inertia = float(model.body_inertia[self.ball_body][0])
        face_geoms = [ident(geom, f"robot{i}") for i in range(self.n)]
        hull_geoms = [ident(geom, f"hull{i}") for i in range(self.n)]
        # Robot-robot contacts name the hulls; map them back to slots.
        self.geom_to_robot = np.full(model.ngeom, -1)
        self.geom_to_robot[np.array(face_geoms, dtype=int)] = np.arange(self.n)
        self.geom_to_robot[np.array(hull_geoms, dtype=int)] = np.arange(self.n)
        self._geom_robot = self.geom_to_robot.tolist()  # for the few contacts of a frame
        joints = [ident(joint, f"r{i}x") for i in range(self.n)]
        # Each robot's joints are laid out x, y, yaw consecutively.
        self.robot_q = np.array([model.jnt_qposadr[j] for j in joints], dtype=np.int64)
        self.robot_v = np.array([model.jnt_dofadr[j] for j in joints], dtype=np.int64)
        self._q_rows = self.robot_q[:, None] + np.arange(3)
        self._v_rows = self.robot_v[:, None] + np.arange(3)
        specs = [s.spec for s in slots]
        self.face = np.array([s.center_to_dribbler for s in specs], float)
        self.face_half = np.array([s.front_half_width for s in specs], float)
        self.drib_force = np.array([s.dribbler_max_force for s in specs], float)
        radius = max((s.radius for s in specs), default=0.09)
        height = max((s.height for s in specs), default=0.15)
        self.params = bk.pack_params(
            ground,
            BALL_MASS,
            inertia,
            BALL_RADIUS,
            _NEAR,
            wall_box[0],
            wall_box[1],
            _KICK_REACH,
            radius,
            height,
        )
        self.state = np.zeros(2)  # airborne flag, hop count
        self.present = np.zeros(self.n, bool)
        self._contact_pairs: set[int] = set()  # a * 1024 + b for robot slots a < b
        self.t = 0.0
        self._setup_native(model, data, hull_geoms)

    def _setup_native(self, model, data, hull_geoms: list[int]) -> None:
        """The tables of the compiled frame loop (ball_kernels.frame_substeps)."""
        bodies = [
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"robot{i}") for i in range(self.n)
        ]
        hull_radius = [float(model.geom_size[g][0]) for g in hull_geoms]
        self._ri = np.array(
            [self.robot_q, self.robot_v, hull_geoms, bodies], dtype=np.int64
        ).reshape(bk.ROBOT_INT_ROWS, self.n)
        self._rf = np.array(
            [self.face, self.face_half, self.drib_force, hull_radius], dtype=float
        ).reshape(bk.ROBOT_FLOAT_ROWS, self.n)
        rows = []
        for g in range(model.ngeom):
            if (
                model.geom_bodyid[g] != 0
                or (
                    int(model.geom_contype[g]),
                    int(model.geom_conaffinity[g]),
                )
                != WALL_FILTER
            ):
                continue
            if model.geom_type[g] != mujoco.mjtGeom.mjGEOM_BOX or not np.array_equal(
                model.geom_quat[g], (1.0, 0.0, 0.0, 0.0)
            ):
                raise ValueError("walls must be axis-aligned boxes")
            (x, y, _), (sx, sy, _) = model.geom_pos[g], model.geom_size[g]
            rows.append((x - sx, x + sx, y - sy, y + sy))
        self._walls = np.array(rows, float).reshape(-1, 4)
        ball_geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "ball")
        compiled = [
            (int(model.geom_contype[g]), int(model.geom_conaffinity[g])) for g in hull_geoms
        ]
        if (
            any(c != HULL_FILTER for c in compiled)
            or (
                int(model.geom_contype[ball_geom]),
                int(model.geom_conaffinity[ball_geom]),
            )
            != BALL_FILTER
        ):
            raise ValueError("the model's collision groups are not world.py's")
        idx = np.zeros(bk.N_INDEX, np.int64)
        idx[bk.IX_STEP_FN] = MJ_STEP
        idx[bk.IX_MODEL], idx[bk.IX_DATA] = model._address, data._address
        idx[bk.IX_BALL_Q], idx[bk.IX_BALL_V] = self.ball_q, self.ball_v
        idx[bk.IX_BALL_BODY], idx[bk.IX_BALL_GEOM] = self.ball_body, ball_geom
        idx[bk.IX_HULL_NEAR_TYPE], idx[bk.IX_HULL_NEAR_AFF] = HULL_FILTER
        idx[bk.IX_HULL_FAR_TYPE], idx[bk.IX_HULL_FAR_AFF] = HULL_FAR_FILTER
        idx[bk.IX_BALL_NEAR_TYPE], idx[bk.IX_BALL_NEAR_AFF] = BALL_FILTER
        idx[bk.IX_BALL_FAR_TYPE], idx[bk.IX_BALL_FAR_AFF] = BALL_FAR_FILTER
        idx[bk.IX_FACE_TYPE], idx[bk.IX_FACE_AFF] = FACE_FILTER
        idx[bk.IX_TIME_CB] = MJCB_TIME
        self._idx = idx
        # MjModel's filter arrays (views, fixed for its lifetime), switched within each frame.
        self._filters = (
            model.geom_contype,
            model.geom_conaffinity,
            model.body_contype,
            model.body_conaffinity,
        )
        # Without the library's address (not found), the same loop runs in Python.
        self.native = MJ_STEP != 0

    # --- state access -------------------------------------------------------------------
    def robot_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Positions (N,2), headings (N,), velocities (N,2), angular velocities (N,)."""
        q = self._qpos[self._q_rows]
        v = self._qvel[self._v_rows]
        return q[:, :2], q[:, 2], v[:, :2], v[:, 2]

    def ball_state(self) -> tuple[np.ndarray, np.ndarray]:
        q, v = self.ball_q, self.ball_v
        return self._qpos[q : q + 3].copy(), self._qvel[v : v + 3].copy()

    @property
    def airborne(self) -> bool:
        return bool(self.state[bk.AIRBORNE])

    def set_ball(self, pos, vel=(0.0, 0.0, 0.0), spin_rolling: bool = True) -> None:
        pos = np.asarray(pos, float)
        z = float(pos[2]) if pos.size > 2 else BALL_RADIUS
        vel = np.concatenate([np.asarray(vel, float), [0.0, 0.0, 0.0]])[:3]
        self.d.qpos[self.ball_q : self.ball_q + 3] = (pos[0], pos[1], max(z, BALL_RADIUS))
        self.d.qvel[self.ball_v : self.ball_v + 3] = vel
        wx, wy = rolling_spin(vel[0], vel[1], BALL_RADIUS) if spin_rolling else (0.0, 0.0)
        bk.set_omega_world(self.d.qpos, self.d.qvel, self.ball_q, self.ball_v, wx, wy, 0.0)
        self.state[bk.AIRBORNE] = 1.0 if (z > BALL_RADIUS + 1e-4 or vel[2] > 0) else 0.0
        self.state[bk.HOP] = 0.0
        mujoco.mj_forward(self.m, self.d)

    def set_robot(
        self,
        index: int,
        pos,
        heading: float,
        vel=(0.0, 0.0),
        omega: float = 0.0,
        present: bool = True,
    ) -> None:
        q, v = self.robot_q[index], self.robot_v[index]
        self.d.qpos[q : q + 3] = (pos[0], pos[1], heading)
        self.d.qvel[v : v + 3] = (vel[0], vel[1], omega)
        self.d.ctrl[3 * index : 3 * index + 3] = (vel[0], vel[1], omega)
        self.present[index] = present
        mujoco.mj_forward(self.m, self.d)

    # --- the frame ----------------------------------------------------------------------
    def step_frame(
        self,
        vel_targets: np.ndarray,
        dribbler_on: np.ndarray,
        kick_speed: np.ndarray,
        kick_angle: np.ndarray,
    ) -> tuple[list[BallTouch], list[RobotCrash], np.ndarray]:
        """Advance one frame. vel_targets (N,3) world vx, vy, omega for the servos.

        kick_speed (N,) > 0 arms a kicker for this frame: it fires when the ball is in its zone,
        adding that 3D speed along the kick direction, kick_angle (N,) rad above the ground (0
        for a flat kick). Both arrays are consumed (a fired kicker is cleared).
        Returns the touches, the new robot-robot crashes, and which robots dribble the ball.
        """
        qpos, qvel, xfrc = self._qpos, self._qvel, self._xfrc
        self._ctrl[:] = vel_targets.reshape(-1)
        q0, v0 = qpos.copy(), qvel.copy()
        drib = np.ascontiguousarray(dribbler_on, dtype=np.bool_)
        t0 = self.t
        if self.native:
            touch, touch_speed, self.t = bk.frame_substeps(
                qpos,
                qvel,
                xfrc,
                self._idx,
                self._ri,
                self._rf,
                self.present,
                drib,
                kick_speed,
                kick_angle,
                self.state,
                self.params,
                self._walls,
                *self._filters,
                self.h,
                self.substeps,
                t0,
            )
        else:
            touch, touch_speed = self._python_substeps(
                qpos, qvel, xfrc, drib, kick_speed, kick_angle
            )
        touches, crashes = self.finish_frame(touch, touch_speed, t0, q0, v0)
        return touches, crashes, (touch & bk.TOUCH_DRIBBLE) > 0

    def finish_frame(
        self,
        touch: np.ndarray,
        touch_speed: np.ndarray,
        t0: float,
        q0: np.ndarray,
        v0: np.ndarray,
    ) -> tuple[list[BallTouch], list[RobotCrash]]:
        """The frame's touches (from the kernels' touch bits and kick speeds) and new crashes;
        t0 is the time and q0, v0 copies of qpos and qvel at the start of the frame."""
        touches = []
        for i in touch.nonzero()[0] if np.count_nonzero(touch) else ():
            slot = self.slots[i]
            for bit, kind in _TOUCH_KINDS:
                if touch[i] & bit:
                    speed = float(touch_speed[i]) if kind in (TouchKind.KICK, TouchKind.CHIP) else 0
                    touches.append(BallTouch(slot.team, slot.robot_id, kind, t0, speed))
        return touches, self._crashes(q0, v0)

    def _python_substeps(self, qpos, qvel, xfrc, drib, kick_speed, kick_angle):
        """frame_substeps' loop with the binding's mj_step (and every wall test kept)."""
        touch = np.zeros(self.n, np.int64)
        touch_speed = np.zeros(self.n)
        left = self.substeps
        while left > 0:
            n = bk.before_substeps(
                qpos,
                qvel,
                xfrc,
                self.ball_q,
                self.ball_v,
                self.ball_body,
                self.robot_q,
                self.robot_v,
                self.present,
                self.face,
                self.face_half,
                self.drib_force,
                drib,
                kick_speed,
                kick_angle,
                self.state,
                self.params,
                self.h,
                left,
                touch,
                touch_speed,
            )
            mujoco.mj_step(self.m, self.d, nstep=n)
            bk.after_substeps(
                qpos,
                qvel,
                self.ball_q,
                self.ball_v,
                self.robot_q,
                self.present,
                self.face,
                self.face_half,
                self.state,
                self.params,
                self.h,
                touch,
            )
            left -= n
            self.t += n * self.h
        xfrc[self.ball_body] = 0.0
        return touch, touch_speed

    def _crashes(self, q0: np.ndarray, v0: np.ndarray) -> list[RobotCrash]:
        """Robot pairs in contact now that were not at the end of the last frame, with the
        speeds of the frame's start (q0, v0: qpos and qvel then)."""
        d = self.d
        nc = d.ncon
        pairs: set[int] = set()
        if not nc and not self._contact_pairs:
            return []
        robot = self._geom_robot
        for g1, g2 in d.contact.geom[:nc].tolist():
            a, b = robot[g1], robot[g2]
            if a >= 0 and b >= 0 and a != b:
                pairs.add(a * 1024 + b if a < b else b * 1024 + a)
        crashes = []
        new = pairs - self._contact_pairs
        if new:
            pos0 = q0[self._q_rows][:, :2]
            vel0 = v0[self._v_rows][:, :2]
        for key in new:
            a, b = divmod(key, 1024)
            line = pos0[b] - pos0[a]
            dist = math.hypot(line[0], line[1])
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
                    float(math.hypot(*vel0[a])),
                    float(math.hypot(*vel0[b])),
                    (float(mid[0]), float(mid[1])),
                )
            )
        self._contact_pairs = pairs
        return crashes
