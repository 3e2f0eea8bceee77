"""Camera emulation: coverage, occlusion, airborne-ball projection, noise, latency."""

from __future__ import annotations

import numpy as np
import pytest

from smallsize.geom import FieldGeometry
from smallsize.sim.realism import realism_preset
from smallsize.sim.truth import BLUE
from smallsize.sim.vision import VisionEmulator, ground_projection

BALL_R = 0.0215


def _balls_by_camera(packets):
    out = {}
    for p in packets:
        if p.HasField("detection"):
            det = p.detection
            out[det.camera_id] = [(b.x / 1000, b.y / 1000) for b in det.balls]
    return out


def test_every_camera_sends_a_frame_and_geometry_comes_with_the_declared_models(physics_sim):
    sim = physics_sim()
    out = sim.step()
    cams = {p.detection.camera_id for p in out.vision if p.HasField("detection")}
    assert cams == {c.camera_id for c in sim.field.cameras}
    geo = [p.geometry for p in out.vision if p.HasField("geometry")]
    assert geo, "the first frame carries the geometry"
    model = geo[0].models.straight_two_phase
    assert model.acc_slide == pytest.approx(sim.field.ball_model.acc_slide)
    assert model.k_switch == pytest.approx(5 / 7)
    assert len(geo[0].calib) == len(sim.field.cameras)


def test_occluded_ball_is_missing_from_that_camera_only(physics_sim):
    sim = physics_sim()
    ball = np.array([0.1, 0.1, BALL_R])
    cams = {c.camera_id: np.array(c.position) for c in sim.field.cameras}
    # Camera nearest to (+x, +y): put a robot on its line of sight, 0.125 m before the ball.
    cid = max(cams, key=lambda k: cams[k][0] + cams[k][1])
    ray = cams[cid][:2] - ball[:2]
    blocker = ball[:2] + ray / np.linalg.norm(ray) * 0.125
    sim.teleport_robot(BLUE, 0, blocker, 0.0)
    sim.teleport_ball(ball)
    seen = _balls_by_camera(sim.step().vision)
    assert seen[cid] == []
    others = [k for k in seen if k != cid]
    assert others and all(len(seen[k]) == 1 for k in others)
    # Without the robot, that camera sees it again.
    sim.teleport_robot(BLUE, 0, (-4.0, -3.0), 0.0)
    assert len(_balls_by_camera(sim.step().vision)[cid]) == 1


def test_ball_in_flight_is_reported_at_its_ground_projection_per_camera(physics_sim):
    sim = physics_sim(blue=0)
    sim.teleport_ball((0.05, -0.05, 0.6), (0.0, 0.0, 0.0))
    out = sim.step()
    truth = out.truth.ball_pos
    seen = _balls_by_camera(out.vision)
    assert len(seen) == 4
    positions = []
    for c in sim.field.cameras:
        expect = ground_projection(np.array(c.position), truth, BALL_R)
        (got,) = seen[c.camera_id]
        assert got == pytest.approx(tuple(expect), abs=1e-3)
        positions.append(got)
    # Cameras at different places see the airborne ball at different places.
    assert np.ptp(np.array(positions)[:, 0]) > 0.1
    # On the ground all cameras agree.
    sim.teleport_ball((0.05, -0.05, BALL_R))
    seen = _balls_by_camera(sim.step().vision)
    for ((x, y),) in seen.values():
        assert (x, y) == pytest.approx((0.05, -0.05), abs=1e-4)


def test_realistic_noise_losses_and_latency_match_the_preset(physics_sim):
    sim = physics_sim(blue=1, realism="realistic", seed=11)
    preset = sim.realism
    sim.teleport_robot(BLUE, 0, (1.0, 1.0), 0.5)
    sim.teleport_ball((2.0, 1.5, BALL_R))
    xs, angles, balls, ball_frames, lags = [], [], [], 0, []
    for _ in range(600):
        out = sim.step()
        for p in out.vision:
            if not p.HasField("detection"):
                continue
            det = p.detection
            lags.append(out.t - det.t_capture)
            for r in det.robots_blue:
                xs.append((r.x / 1000 - 1.0, r.y / 1000 - 1.0))
                angles.append(r.orientation - 0.5)
            balls += [(b.x / 1000 - 2.0, b.y / 1000 - 1.5) for b in det.balls]
        ball_frames += 1
    xs, balls = np.array(xs), np.array(balls)
    assert np.std(xs[:, 0]) == pytest.approx(preset.robot_pos_sigma, rel=0.15)
    assert np.std(xs[:, 1]) == pytest.approx(preset.robot_pos_sigma, rel=0.15)
    assert np.std(angles) == pytest.approx(preset.robot_angle_sigma, rel=0.15)
    assert np.std(balls[:, 0]) == pytest.approx(preset.ball_pos_sigma, rel=0.15)
    # The ball at (2, 1.5) is seen by one camera; about 5 % of its frames miss it.
    missing = 1.0 - len(balls) / ball_frames
    assert missing == pytest.approx(preset.ball_missing_prob, abs=0.03)
    assert np.median(lags) == pytest.approx(preset.vision_latency, abs=sim.frame_dt)


def test_vision_draws_what_rng_normal_would_and_nothing_when_perfect():
    field = FieldGeometry.division_b()
    xy, heading = np.array([[0.5, 0.5], [-1.0, 0.2]]), np.array([0.1, 2.0])
    team, rid = np.array([BLUE, BLUE]), np.array([0, 1])
    ball = np.array([0.0, 0.0, BALL_R])
    n_cam = len(field.cameras)
    for name in ("perfect", "realistic"):
        rng, twin = np.random.default_rng(5), np.random.default_rng(5)
        preset = realism_preset(name)
        vision = VisionEmulator(field, preset, rng, 1 / 60)
        for k in range(10):
            vision.frame(k / 60, ball, True, team, rid, xy, heading)
            if name == "realistic":  # the draws, one array after the other, as rng.normal
                twin.normal(0.0, preset.robot_pos_sigma, (n_cam, 2, 2))
                twin.normal(0.0, preset.robot_angle_sigma, (n_cam, 2))
                twin.random(n_cam)
                twin.normal(0.0, preset.ball_pos_sigma, (n_cam, 2))
        assert rng.bit_generator.state == twin.bit_generator.state
