"""The kick fits on exact data: the projected 3D parabola, a 3D source, the two-phase roll."""

from __future__ import annotations

import math
from collections import deque

import numpy as np
import pytest

from smallsize.geom.field import BallModel
from smallsize.perception.ball import BallTracker
from smallsize.perception.config import BallFilterConfig, KickConfig
from smallsize.perception.kick import ChipPrior, KickEvent, fit_chip, fit_flat, project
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
    fit = fit_chip(tau, g, cam, np.full(len(tau), np.nan), p0, 0.02, 0.0014, R)
    assert np.allclose(fit.params, [*p0, *v], atol=1e-6)
    assert fit.chi2 < 1e-6
    # the image of a ball in the air is not where the ball is
    assert np.linalg.norm(g[-1] - flight(p0, v, tau[-1])[:2]) > 0.05


def test_a_source_that_reports_height_gives_the_chip_directly():
    p0, v = np.array([0.0, 0.0]), np.array([2.0, 0.0, 1.5])
    tau = np.arange(1, 6) / 60.0
    pts = np.array([flight(p0, v, t) for t in tau])
    cam = np.tile(CAMS[0], (len(tau), 1))
    fit = fit_chip(tau, pts[:, :2], cam, pts[:, 2], p0, 0.02, 0.0014, R)
    assert np.allclose(fit.params, [*p0, *v], atol=1e-6)


def test_a_chip_straight_at_a_far_camera_needs_the_kick_order_or_what_its_team_showed():
    # One camera 2.5 m away, the ball flying straight at it: a faster, higher flight has nearly
    # the same image for 0.15 s as a slower, lower one, and vision alone picks the wrong one.
    # With the kicker's order (speed, elevation) the fit is sure, and right.
    rng = np.random.default_rng(3)
    cam0 = np.array([-3.0, 2.25, 4.0])
    p0 = np.array([-0.6, 1.5])
    heading = (cam0[:2] - p0) / np.linalg.norm(cam0[:2] - p0)
    speed, angle = 2.4, math.radians(48.0)
    v = np.array([*(speed * math.cos(angle) * heading), speed * math.sin(angle)])
    tau = np.arange(1, 10) / 60.0
    cam = np.tile(cam0, (len(tau), 1))
    g = np.array([project(cam0, flight(p0, v, t), R) for t in tau])
    g += rng.normal(0.0, 0.0014, g.shape)
    nan = np.full(len(tau), np.nan)
    true_down = p0 + v[:2] * 2.0 * v[2] / GRAVITY
    vague = ChipPrior(heading, 0.15, (0.0, 0.0), 0.785, 0.26)
    ordered = ChipPrior(heading, 0.15, (0.0, 0.0), angle, 0.05, speed, 0.1 * speed)
    errs, sds = [], []
    for prior in (vague, ordered):
        fit = fit_chip(tau, g, cam, nan, p0, 0.005, 0.0014, R, prior)
        _, down, cov = fit.touchdown()
        errs.append(float(np.linalg.norm(down - true_down)))
        sds.append(math.sqrt(float(np.linalg.eigvalsh(cov)[-1])))
    assert errs[0] > 0.3
    assert errs[1] < 0.1 and sds[1] < 0.1 and errs[1] < 3.0 * sds[1]
    # The opponent's chip: no order, but what its earlier kicks showed (its chip plate's
    # elevation, within 2 degrees, and that it kicks straight, within 1 degree) does it too.
    learned = ChipPrior(heading, 0.02, (0.0, 0.0), angle + math.radians(1.5), 0.035)
    fit = fit_chip(tau, g, cam, nan, p0, 0.005, 0.0014, R, learned)
    _, down, cov = fit.touchdown()
    err = float(np.linalg.norm(down - true_down))
    assert err < 0.1 and err < 3.0 * math.sqrt(float(np.linalg.eigvalsh(cov)[-1]))


def test_a_team_chip_elevation_is_learned_from_its_chips_and_outliers_do_not_count():
    tracker = BallTracker(BallFilterConfig(), KickConfig())
    kc = tracker.kick_cfg
    # nothing seen: the configured prior
    assert tracker.chip_angle(1) == pytest.approx(
        (kc.chip_angle_prior, math.hypot(kc.chip_angle_prior_sigma, kc.chip_angle_spread))
    )
    plate = math.radians(55.0)
    tracker.chip_angles[1] = deque([(plate + e, 0.01) for e in (0.01, -0.02, 0.015)])
    mean, sd = tracker.chip_angle(1)
    assert mean == pytest.approx(plate, abs=0.01)
    assert kc.chip_angle_spread <= sd < 0.05
    # a chip that was deflected in the air: left out
    tracker.chip_angles[1].append((math.radians(30.0), 0.01))
    assert tracker.chip_angle(1)[0] == pytest.approx(plate, abs=0.01)
    # the other team is another team
    assert tracker.chip_angle(2)[0] == kc.chip_angle_prior


def test_how_straight_a_team_kicks_is_learned_with_a_margin():
    tracker = BallTracker(BallFilterConfig(), KickConfig())
    kc = tracker.kick_cfg
    assert tracker.kick_direction_sigma(1) == kc.heading_prior_sigma
    tracker.kick_offsets[1] = deque([0.01, -0.01])  # too few to tell
    assert tracker.kick_direction_sigma(1) == kc.heading_prior_sigma
    rng = np.random.default_rng(1)
    tracker.kick_offsets[1] = deque(rng.normal(0.0, 0.03, 5))
    few = tracker.kick_direction_sigma(1)
    tracker.kick_offsets[1] = deque(rng.normal(0.0, 0.03, 30))
    many = tracker.kick_direction_sigma(1)
    # an upper bound of the scatter: wider after 5 kicks than after 30, and covering it
    assert kc.heading_prior_sigma >= few > many >= 0.03
    # exact kicks (a simulator) are not taken for better than real kickers can be
    tracker.kick_offsets[1] = deque([0.0] * 10)
    assert tracker.kick_direction_sigma(1) == kc.heading_sigma_min
    # a deflected kick is left out
    tracker.kick_offsets[1].append(1.0)
    assert tracker.kick_direction_sigma(1) == kc.heading_sigma_min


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
