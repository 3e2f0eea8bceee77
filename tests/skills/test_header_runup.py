"""A header with a run-up (skills/redirect.py): it waits behind the pose that meets the chipped
ball and, in the last part of the flight, drives through that pose at the speed that gets its
face there when the ball comes; it never kicks."""

import math

import numpy as np
import pytest
from skill_world import FIELD, ctx, robot, world

from smallsize.perception.trajectory import BallTrajectory
from smallsize.skills.ball import ball_view, heading_vec
from smallsize.skills.redirect import Redirect, RedirectParams, RedirectState, header_push
from smallsize.tactics.header import AIRBORNE_FACE

PARAMS = RedirectParams(header_model=AIRBORNE_FACE, header_runup=0.2)
TRAJ = BallTrajectory.chip(
    0.0, np.array([0.0, 0.0, 0.0215]), np.array([3.0, 0.0, 3.0]), FIELD.ball_model, FIELD.chip_model
)


def _step(s: Redirect, t: float, rob):
    p, v = TRAJ.position(t), TRAJ.velocity(t)
    w = world(ball=p[:2], ball_vel=v[:2], z=float(p[2]), vz=float(v[2]), ours=[rob], t=t)
    return s.step(ctx(w), rob, ball_view(w), TRAJ, lambda q: np.array([4.5, 0.5]))


def test_the_header_waits_behind_its_contact_pose_then_drives_through_it():
    s = Redirect(PARAMS, header=True)
    rob = robot(0, (1.9, 0.0), math.pi)
    out = _step(s, 0.05, rob)
    assert s.state == RedirectState.POSITION and s.plan is not None
    plan = s.plan
    rh = heading_vec(plan.heading)
    assert np.allclose(out.pos, plan.robot_point - 0.2 * rh, atol=1e-6)
    assert out.max_speed is None and out.kick_speed == 0.0
    # The last PARAMS.header_run_time before the ball: through the pose, at what is left of
    # the way over what is left of the time (minus the robot's lag).
    t = plan.t_ball - 0.2
    back = robot(0, tuple(plan.robot_point - 0.2 * rh), plan.heading)
    out = _step(s, t, back)
    assert s.running and out.kick_speed == 0.0
    assert np.allclose(out.pos, plan.robot_point + PARAMS.header_overshoot * rh, atol=1e-6)
    assert out.max_speed == pytest.approx(0.2 / (0.2 - PARAMS.header_latency), rel=0.05)


def test_the_model_counts_the_face_speed_into_the_ball():
    assert header_push(PARAMS) == pytest.approx((1 + AIRBORNE_FACE.gamma) * 1.2)
    assert header_push(RedirectParams()) == 0.0  # the paper's header: the face stands still
