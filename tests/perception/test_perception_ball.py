"""Ball tracking on synthetic streams: the rolling model, candidates, occlusion, dribbling."""

from __future__ import annotations

import math

import numpy as np
import pytest
from perception_packets import FRAME, geometry_packet, packet

from smallsize.geom import FieldGeometry
from smallsize.perception import BLUE, Perception

FIELD = FieldGeometry.division_a()  # acc_roll -0.35
R = FIELD.ball_radius


def rolling(t: float, v0: float = 2.0, a: float = 0.35) -> tuple[float, float]:
    """Distance and speed of a ball rolling from 0 at v0 (m/s)."""
    t_stop = v0 / a
    t = min(max(t, 0.0), t_stop)
    return v0 * t - 0.5 * a * t * t, v0 - a * t


def test_a_rolling_ball_is_tracked_with_the_declared_rolling_deceleration():
    per = Perception(BLUE)
    per.process(geometry_packet(FIELD))
    rng = np.random.default_rng(2)
    u = np.array([0.6, 0.8])
    verr, perr, raw = [], [], []
    for k in range(300):
        t = k * FRAME
        s, v = rolling(t)
        p = np.array([-2.0, -2.0]) + u * s
        z = p + rng.normal(0, 0.0014, 2)
        per.process(packet(0, t, balls=[tuple(z)]))
        if k > 30:
            b = per.world_at_capture().ball
            verr.append(np.linalg.norm(b.vel[:2] - u * v))
            perr.append(np.linalg.norm(b.pos[:2] - p))
            raw.append(np.linalg.norm(z - p))
            assert b.visible and not b.chipped
            assert b.pos[2] == pytest.approx(R)
    assert float(np.sqrt(np.mean(np.square(verr)))) < 0.03
    assert float(np.sqrt(np.mean(np.square(perr)))) < float(np.sqrt(np.mean(np.square(raw))))
    # the trajectory knows where it stops
    traj = per.world_at_capture().ball_trajectory
    s_stop, _ = rolling(100.0)
    assert np.allclose(traj.stop_position, np.array([-2.0, -2.0]) + u * s_stop, atol=0.03)


def test_false_detections_do_not_move_the_ball_and_are_not_reported():
    per = Perception(BLUE)
    rng = np.random.default_rng(0)
    for k in range(120):
        balls = [(1.0, 0.5)]
        if k % 7 == 3:  # a one-frame false ball somewhere else (an orange shirt)
            balls.append((rng.uniform(-5, 5), rng.uniform(-4, 4)))
        if k % 11 == 5:
            balls = balls[::-1]
        per.process(packet(0, k * FRAME, balls=balls))
        if k > 5:
            assert np.allclose(per.world_at_capture().ball.pos[:2], (1.0, 0.5), atol=1e-3)
    assert per.ball.candidates() == []
    assert len(per.tracker_packet().tracked_frame.balls) == 1


def test_with_two_balls_the_primary_stays_and_the_other_is_a_candidate():
    per = Perception(BLUE)
    for k in range(60):
        balls = [(1.0, 0.5)] if k < 20 else [(-2.0, 1.0), (1.0, 0.5)]
        per.process(packet(0, k * FRAME, balls=balls))
    assert np.allclose(per.world_at_capture().ball.pos[:2], (1.0, 0.5), atol=1e-3)
    frame = per.tracker_packet().tracked_frame
    assert len(frame.balls) == 2
    assert (frame.balls[1].pos.x, frame.balls[1].pos.y) == pytest.approx((-2.0, 1.0), abs=1e-3)
    # the primary disappears for good: after a while the other one is the ball
    for k in range(60, 90):
        per.process(packet(0, k * FRAME, balls=[(-2.0, 1.0)]))
    assert np.allclose(per.world_at_capture().ball.pos[:2], (-2.0, 1.0), atol=1e-3)
    assert per.counters["ball_switch"] == 1


def test_a_ball_hidden_next_to_a_robot_moves_with_it_marked_not_visible():
    per = Perception(BLUE)
    # robot 3 stands with the ball touching its side, then drives away with it, unseen
    for k in range(30):
        per.process(packet(0, k * FRAME, balls=[(0.0, 0.11)], blue=[(3, 0.0, 0.0, 0.0)]))
    b = per.world_at_capture().ball
    assert b.visible
    for k in range(30, 90):
        t = k * FRAME
        x = 0.8 * (t - 30 * FRAME)
        per.process(packet(0, t, blue=[(3, x, 0.0, 0.0)]))
    w = per.world_at_capture()
    b = w.ball
    assert not b.visible
    assert b.pos[0] == pytest.approx(w.our_robot(3).pos[0], abs=0.01)
    assert b.pos[1] == pytest.approx(0.11, abs=0.01)
    assert np.allclose(b.vel[:2], (0.8, 0.0), atol=0.1)
    # seen again: visible, where it is seen
    t = 90 * FRAME
    x = 0.8 * (t - 30 * FRAME)
    for k in range(90, 95):
        t = k * FRAME
        x = 0.8 * (t - 30 * FRAME)
        per.process(packet(0, t, balls=[(x, 0.11)], blue=[(3, x, 0.0, 0.0)]))
    b = per.world_at_capture().ball
    assert b.visible and b.pos[0] == pytest.approx(x, abs=0.01)


def test_an_attached_ball_seen_elsewhere_is_the_ball_there():
    """The referee moves the ball (a teleport, a human placing it) from beside a robot: the
    attach hypothesis (hidden by the robot, moving with it) must yield to the ball seen at its
    new place. A ghost carried away by a robot was our ball for 3 s at their kick-off, and our
    team went for it while the real ball still lay at the centre."""
    per = Perception(BLUE)
    for k in range(30):
        per.process(packet(0, k * FRAME, balls=[(0.66, 0.11)], blue=[(3, 0.66, 0.0, 0.0)]))
    for k in range(30, 90):  # the ball is now at the centre; robot 3 drives off at 0.5 m/s
        t = k * FRAME
        x = 0.66 - 0.5 * (t - 30 * FRAME)
        per.process(packet(0, t, balls=[(0.0, 0.0)], blue=[(3, x, 0.0, 0.0)]))
        if k >= 45:  # a quarter of a second later
            b = per.world_at_capture().ball
            assert b.visible and np.allclose(b.pos[:2], (0.0, 0.0), atol=0.01), (k, b.pos)


def test_a_ball_lost_in_the_open_keeps_rolling_then_rests_not_visible():
    per = Perception(BLUE)
    for k in range(40):
        s, _ = rolling(k * FRAME, v0=1.0)
        per.process(packet(0, k * FRAME, balls=[(s, 0.0)], yellow=[(0, -3.0, 0.0)]))
    for k in range(40, 400):
        per.process(packet(0, k * FRAME, yellow=[(0, -3.0, 0.0)]))
    b = per.world_at_capture().ball
    assert not b.visible
    assert b.pos[0] == pytest.approx(rolling(100.0, v0=1.0)[0], abs=0.05)
    assert np.linalg.norm(b.vel) == pytest.approx(0.0, abs=1e-6)


def test_a_dribbled_ball_moves_with_its_robot_and_names_it():
    per = Perception(BLUE)
    rng = np.random.default_rng(4)
    errs = []
    for k in range(120):
        t = k * FRAME
        th = 0.5 * t
        rx, ry = 0.5 * t, 0.2 * t
        bx, by = rx + 0.11 * math.cos(th), ry + 0.11 * math.sin(th)
        per.process(
            packet(
                0,
                t,
                balls=[(bx + rng.normal(0, 1e-3), by + rng.normal(0, 1e-3))],
                blue=[(6, rx, ry, th)],
            )
        )
        if k > 30:
            b = per.world_at_capture().ball
            errs.append(math.hypot(b.pos[0] - bx, b.pos[1] - by))
    b = per.world_at_capture().ball
    assert b.carrier == (True, 6)
    assert max(errs) < 0.01
    # the latency-compensated world moves it on with the robot (turning)
    now = per.t_capture + 0.05
    w = per.world(now)
    t = now + per.config.radio_latency
    th = 0.5 * t
    expect = (0.5 * t + 0.11 * math.cos(th), 0.2 * t + 0.11 * math.sin(th))
    assert np.allclose(w.ball.pos[:2], expect, atol=0.01)


def test_a_source_that_reports_height_is_used_directly():
    per = Perception(BLUE)
    for k in range(10):
        per.process(packet(0, k * FRAME, balls=[(0.5, 0.5)], ball_z=0.3))
    b = per.world_at_capture().ball
    assert b.pos[2] == pytest.approx(0.3)
    assert b.chipped
