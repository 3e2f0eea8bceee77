"""The ball trajectory: the declared two-phase and fixed-loss chip models, and its questions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from smallsize.geom.field import BallModel, ChipModel
from smallsize.perception.trajectory import GRAVITY, BallTrajectory

MODEL = BallModel(acc_slide=-3.4335, acc_roll=-0.35, k_switch=5 / 7)
CHIP = ChipModel(damping_xy_first_hop=0.715, damping_xy_other_hops=0.85, damping_z=0.566)
R = 0.0215


def test_flat_kick_slides_to_k_switch_then_rolls_to_rest():
    v0 = 5.0
    traj = BallTrajectory.flat(1.0, np.zeros(2), np.array([v0, 0.0]), MODEL, sliding=True)
    v_sw = MODEL.k_switch * v0
    t_sw = (v0 - v_sw) / 3.4335
    t_stop = t_sw + v_sw / 0.35
    assert traj.stop_time == pytest.approx(1.0 + t_stop)
    d_sw = v0 * t_sw - 0.5 * 3.4335 * t_sw**2
    assert traj.stop_position[0] == pytest.approx(d_sw + v_sw**2 / (2 * 0.35))
    # speed right at the switch, and the deceleration either side of it
    assert np.linalg.norm(traj.velocity(1.0 + t_sw)) == pytest.approx(v_sw, abs=1e-6)
    a_slide = (traj.velocity(1.0 + t_sw - 0.01) - traj.velocity(1.0 + t_sw - 0.02))[0] / 0.01
    a_roll = (traj.velocity(1.0 + t_sw + 0.02) - traj.velocity(1.0 + t_sw + 0.01))[0] / 0.01
    assert a_slide == pytest.approx(-3.4335, rel=1e-6)
    assert a_roll == pytest.approx(-0.35, rel=1e-6)
    # at rest after the stop, and never past the stop point
    assert np.allclose(traj.velocity(1.0 + t_stop + 5.0), 0.0)
    assert traj.position(1e6)[0] == pytest.approx(traj.stop_position[0])
    assert traj.position(1.0)[2] == pytest.approx(R)


def test_rolling_ball_direction_and_vectorized_evaluation():
    vel = np.array([-0.6, 0.8])  # 1 m/s, rolling
    traj = BallTrajectory.flat(0.0, np.array([1.0, 2.0]), vel, MODEL)
    ts = np.linspace(0.0, 4.0, 9)
    pos = traj.position(ts)
    assert pos.shape == (9, 3)
    s = ts - 0.5 * 0.35 * ts**2
    s = np.where(ts < 1 / 0.35, s, 1 / (2 * 0.35))
    assert np.allclose(pos[:, :2], np.array([1.0, 2.0]) + np.outer(s, vel))
    assert traj.total_distance == pytest.approx(1 / 0.7)


def test_ball_at_rest_stays_put():
    traj = BallTrajectory.flat(2.0, np.array([0.3, -0.2]), np.zeros(2), MODEL)
    assert traj.stop_time == 2.0
    assert np.allclose(traj.position(9.0)[:2], (0.3, -0.2))
    assert traj.time_at_point((0.3, -0.2), radius=0.05) == 2.0
    assert traj.time_at_point((1.0, 0.0), radius=0.05) is None


def test_time_at_point_line_and_distance_agree_with_position():
    traj = BallTrajectory.flat(0.0, np.zeros(2), np.array([3.0, 0.0]), MODEL, sliding=True)
    t = traj.time_at_point((2.0, 0.02), radius=0.05)
    assert t is not None
    p = traj.position(t)
    assert math.hypot(p[0] - 2.0, p[1] - 0.02) == pytest.approx(0.05, abs=1e-6)
    # closest passage with radius 0 is where it crosses x = 2
    t0 = traj.time_at_point((2.0, 0.0))
    assert traj.position(t0)[0] == pytest.approx(2.0, abs=1e-6)
    t_line = traj.time_at_line((2.5, -1.0), (2.5, 1.0))
    assert traj.position(t_line)[0] == pytest.approx(2.5, abs=1e-6)
    assert traj.time_at_line((2.5, 0.5), (2.5, 1.0)) is None  # misses the segment
    assert traj.time_at_line((2.5, 0.5), (2.5, 1.0), segment=False) == pytest.approx(t_line)
    assert traj.time_at_line((50.0, -1.0), (50.0, 1.0)) is None  # stops before
    assert traj.time_at_distance(1.0) == pytest.approx(traj.time_at_point((1.0, 0.0)))
    assert traj.time_at_point((-1.0, 0.0), radius=0.1) is None  # behind it


def test_chip_flies_lands_and_hops_with_the_fixed_loss_model():
    v = np.array([2.0, 0.0, 2.0])
    traj = BallTrajectory.chip(0.0, np.array([0.0, 0.0, R]), v, MODEL, CHIP, 0.01, R)
    downs = traj.touchdowns()
    t1 = 2 * 2.0 / GRAVITY
    assert downs[0][0] == pytest.approx(t1)
    assert downs[0][1][0] == pytest.approx(2.0 * t1)
    # second flight: vz damped, ground speed damped by the first-hop factor
    vz2 = CHIP.damping_z * 2.0
    t2 = 2 * vz2 / GRAVITY
    assert downs[1][0] == pytest.approx(t1 + t2)
    assert downs[1][1][0] == pytest.approx(2.0 * t1 + 2.0 * CHIP.damping_xy_first_hop * t2)
    # apex of the first flight
    apex = traj.position(t1 / 2)
    assert apex[2] == pytest.approx(R + 2.0**2 / (2 * GRAVITY))
    assert traj.in_flight(t1 / 2) and traj.chipped
    # the hops end once lower than min_hop_height; then it rolls with acc_roll to rest
    end = traj.flight_end()
    assert not traj.in_flight(end + 0.01)
    last_vz = 2.0 * CHIP.damping_z ** len(downs)
    assert last_vz**2 / (2 * GRAVITY) < 0.01
    assert traj.position(end + 0.1)[2] == pytest.approx(R)
    assert np.linalg.norm(traj.velocity(traj.stop_time + 1)) == 0.0


def test_chip_can_be_asked_when_it_is_low_enough_to_receive():
    v = np.array([2.0, 0.0, 2.5])
    traj = BallTrajectory.chip(0.0, np.array([0.0, 0.0, R]), v, MODEL, CHIP, 0.01, R)
    t_first = traj.touchdowns()[0][0]
    x_mid = 2.0 * t_first / 2
    # it enters this circle while climbing above 0.15 m; low enough only on the way down
    t_any = traj.time_at_point((0.6, 0.0), radius=0.4)
    t_low = traj.time_at_point((0.6, 0.0), radius=0.4, max_height=0.15)
    assert t_any == pytest.approx(0.1)
    assert t_low is not None and t_low > t_first / 2
    assert traj.position(t_low)[2] == pytest.approx(0.15, abs=1e-6)
    # over the apex it never is
    assert traj.time_at_point((x_mid, 0.0), radius=0.05, max_height=0.15) is None


def test_rotated_trajectory_is_the_same_motion_turned_by_pi():
    traj = BallTrajectory.flat(0.0, np.array([1.0, -0.5]), np.array([1.0, 2.0]), MODEL, True)
    rot = traj.rotated()
    for t in (0.0, 0.3, 1.0, 10.0):
        a, b = traj.position(t), rot.position(t)
        assert np.allclose(b[:2], -a[:2]) and b[2] == pytest.approx(a[2])
    assert np.allclose(rot.stop_position, -traj.stop_position)
