"""The kick fits on exact data: the projected 3D parabola, a 3D source, the two-phase roll."""

from __future__ import annotations

import math

import numpy as np
import pytest

from smallsize.geom.field import BallModel
from smallsize.perception.kick import KickEvent, fit_chip, fit_flat, project
from smallsize.perception.trajectory import GRAVITY, BallTrajectory

R = 0.0215
CAMS = np.array([[3.0, 2.25, 4.0], [3.0, -2.25, 4.0]])


def flight(p0, v, tau):
    return np.array([p0[0] + v[0] * tau, p0[1] + v[1] * tau, R + v[2] * tau - GRAVITY * tau**2 / 2])


def test_a_chip_is_recovered_from_the_ground_projections_of_two_cameras():
    p0, v = np.array([1.5, 0.2]), np.array([-1.2, 1.0, 2.2])
    tau = np.repeat(np.arange(1, 8) / 60.0, 2)
    cam = np.array([CAMS[i % 2] for i in range(len(tau))])
    g = np.array([project(c, flight(p0, v, t), R) for c, t in zip(cam, tau, strict=True)])
    params, chi = fit_chip(tau, g, cam, np.full(len(tau), np.nan), p0, 0.02, 0.0014, R)
    assert np.allclose(params, [*p0, *v], atol=1e-6)
    assert chi < 1e-6
    # the image of a ball in the air is not where the ball is
    assert np.linalg.norm(g[-1] - flight(p0, v, tau[-1])[:2]) > 0.05


def test_a_source_that_reports_height_gives_the_chip_directly():
    p0, v = np.array([0.0, 0.0]), np.array([2.0, 0.0, 1.5])
    tau = np.arange(1, 6) / 60.0
    pts = np.array([flight(p0, v, t) for t in tau])
    cam = np.tile(CAMS[0], (len(tau), 1))
    params, _ = fit_chip(tau, pts[:, :2], cam, pts[:, 2], p0, 0.02, 0.0014, R)
    assert np.allclose(params, [*p0, *v], atol=1e-6)


def test_a_flat_kick_fit_follows_the_two_phase_model():
    model = BallModel(acc_slide=-3.4335, acc_roll=-0.35, k_switch=5 / 7)
    traj = BallTrajectory.flat(0.0, np.array([1.0, -1.0]), np.array([3.0, 4.0]), model, True)
    tau = np.arange(1, 25) / 60.0  # through the switch to rolling
    g = traj.position(tau)[:, :2]
    params, chi = fit_flat(tau, g, np.array([1.0, -1.0]), 0.02, 0.0014, model)
    assert np.allclose(params, [1.0, -1.0, 3.0, 4.0], atol=1e-3)
    assert chi < 1.0
    # a chip's images do not fit the roll
    v = np.array([3.0, 0.0, 2.0])
    gc = np.array([project(CAMS[0], flight((0.0, 0.0), v, t), R) for t in tau[:9]])
    _, chi_flat = fit_flat(tau[:9], gc, np.zeros(2), 0.02, 0.0014, model)
    assert chi_flat > 100.0


def test_kick_event_in_the_normalized_frame():
    traj = BallTrajectory.flat(0.0, np.array([1.0, 2.0]), np.array([2.0, 0.0]), BallModel(), True)
    ev = KickEvent(
        0.0, np.array([1.0, 2.0]), np.array([2.0, 0.0, 0.5]), (2, 3), True, 0.03, 2, traj
    )
    rot = ev.rotated()
    assert np.allclose(rot.pos, (-1.0, -2.0)) and np.allclose(rot.vel, (-2.0, 0.0, 0.5))
    assert abs(rot.direction) == pytest.approx(math.pi)
    assert np.allclose(rot.trajectory.stop_position, -traj.stop_position)
    assert rot.speed == pytest.approx(math.sqrt(4.25))
