"""Robot filters on synthetic camera streams: accuracy, angle wrap, overlap, outliers, coasting,
latency compensation with our commands, and team normalization."""

from __future__ import annotations

import math

import numpy as np
import pytest
from perception_packets import FRAME, packet

from smallsize.perception import BLUE, YELLOW, Perception
from smallsize.world.command import RobotCommand

SIGMA = 0.002


def run(per, n, path, cams=(0,), rng=None, team="blue", rid=1, t0=0.0, drop=None):
    """Feed n frames of a robot following path(t) -> (x, y, theta); returns the truths."""
    rng = rng or np.random.default_rng(0)
    truths = []
    for k in range(n):
        t = t0 + k * FRAME
        x, y, th = path(t)
        truths.append((t, x, y, th))
        for c in cams:
            if drop is not None and drop(k, c):
                continue
            r = (rid, x + rng.normal(0, SIGMA), y + rng.normal(0, SIGMA), th + rng.normal(0, 0.01))
            per.process(packet(c, t, **{team: [r]}))
    return truths


def test_a_moving_robot_is_tracked_better_than_its_detections():
    per = Perception(BLUE)
    errs, verrs, raw, omegas = [], [], [], []
    rng = np.random.default_rng(1)

    def path(t):
        return 0.8 * t - 1.0, 0.3 * math.sin(t), 0.4 * t

    for k in range(240):
        t = k * FRAME
        x, y, th = path(t)
        zx, zy = x + rng.normal(0, SIGMA), y + rng.normal(0, SIGMA)
        per.process(packet(0, t, blue=[(1, zx, zy, th + rng.normal(0, 0.01))]))
        if k > 60:
            r = per.world_at_capture().our_robot(1)
            errs.append(math.hypot(r.pos[0] - x, r.pos[1] - y))
            verrs.append(math.hypot(r.vel[0] - 0.8, r.vel[1] - 0.3 * math.cos(t)))
            raw.append(math.hypot(zx - x, zy - y))
            omegas.append(r.omega)
    assert np.mean(omegas) == pytest.approx(0.4, abs=0.03)
    assert np.max(np.abs(np.array(omegas) - 0.4)) < 0.3
    rms = float(np.sqrt(np.mean(np.square(errs))))
    assert rms < 0.7 * float(np.sqrt(np.mean(np.square(raw))))
    assert float(np.sqrt(np.mean(np.square(verrs)))) < 0.05


def test_heading_wraps_around_pi_without_a_jump():
    per = Perception(BLUE)

    def path(t):
        th = (2.6 + 2.0 * t + math.pi) % (2 * math.pi) - math.pi  # crosses +pi at t ~ 0.27
        return 0.0, 0.0, th

    truths = run(per, 60, path)
    r = per.world_at_capture().our_robot(1)
    th_true = truths[-1][3]
    assert abs((r.heading - th_true + math.pi) % (2 * math.pi) - math.pi) < 0.03
    assert r.omega == pytest.approx(2.0, abs=0.2)
    assert -math.pi <= r.heading < math.pi


def test_overlapping_cameras_are_fused_into_one_robot():
    one = Perception(BLUE)
    two = Perception(BLUE)
    rng1, rng2 = np.random.default_rng(5), np.random.default_rng(5)
    run(one, 120, lambda t: (0.5, 0.5, 0.0), cams=(0,), rng=rng1)
    run(two, 120, lambda t: (0.5, 0.5, 0.0), cams=(0, 3), rng=rng2)
    w = two.world_at_capture()
    assert [r.robot_id for r in w.ours] == [1]  # one robot, not one per camera
    assert two.frame_number == one.frame_number == 120  # frames, not packets
    e1 = np.linalg.norm(one.world_at_capture().our_robot(1).pos - (0.5, 0.5))
    e2 = np.linalg.norm(w.our_robot(1).pos - (0.5, 0.5))
    assert e2 < 2 * SIGMA and e1 < 3 * SIGMA


def test_id_flicker_and_single_outliers_do_not_move_a_robot():
    per = Perception(BLUE)
    t = 0.0
    for k in range(60):
        t = k * FRAME
        blue = [(3, 1.0, 0.0, 0.0), (5, -1.0, 0.5, 1.0)]
        if k in (30, 45):
            blue = [(3, -1.0, 0.5, 1.0), (5, -1.0, 0.5, 1.0)]  # 3 misread where 5 is
        if k == 50:
            blue = [(3, 2.5, -2.0, 0.0), (5, -1.0, 0.5, 1.0)]  # a reflection far away
        per.process(packet(0, t, blue=blue))
        r3 = per.world_at_capture().our_robot(3)
        if r3 is not None:
            assert np.allclose(r3.pos, (1.0, 0.0), atol=1e-3)
    assert per.counters["robot_outlier"] == 3
    assert per.counters["robot_reinit"] == 0
    # a flicker onto another robot's place never takes the track there, however long
    for k in range(60, 70):
        per.process(packet(0, k * FRAME, blue=[(3, -1.0, 0.5, 1.0), (5, -1.0, 0.5, 1.0)]))
    assert np.allclose(per.world_at_capture().our_robot(3).pos, (1.0, 0.0), atol=1e-3)


def test_a_robot_picked_up_and_put_down_elsewhere_is_followed():
    per = Perception(YELLOW)
    for k in range(30):
        per.process(packet(0, k * FRAME, yellow=[(7, 0.0, 0.0, 0.0)]))
    for k in range(30, 40):
        per.process(packet(0, k * FRAME, yellow=[(7, 2.0, -1.0, 1.0)]))
    r = per.world_at_capture().our_robot(7)
    assert np.allclose(r.pos, (2.0, -1.0), atol=2e-3)
    assert per.counters["robot_reinit"] == 1
    assert np.linalg.norm(r.vel) < 0.1


def test_a_vanished_robot_coasts_then_is_dropped():
    per = Perception(BLUE)
    for k in range(60):
        per.process(packet(0, k * FRAME, blue=[(2, 0.02 * k, 0.0, 0.0)], yellow=[(1, 3.0, 0.0)]))
    t_last = 59 * FRAME
    seen_coasting = False
    for k in range(60, 140):
        t = k * FRAME
        per.process(packet(0, t, yellow=[(1, 3.0, 0.0)]))
        r = per.world_at_capture().our_robot(2)
        if t - t_last < 0.05 - 1e-6:
            assert r is not None and r.visible
        elif 0.05 + 1e-6 < t - t_last < 1.0 - FRAME:
            assert r is not None and not r.visible
            seen_coasting = True
            # it keeps going for a while, then slows down (not a second at 1.2 m/s)
            assert r.pos[0] < 1.18 + 1.2 * 0.1 + 1.2 * 0.2 + 0.02
            assert r.last_seen == pytest.approx(t_last)
        elif t - t_last > 1.0 + FRAME:
            assert r is None
    assert seen_coasting
    assert per.counters["robot_dropped"] == 1


def test_latency_compensation_replays_our_commands():
    """Commands already sent but not yet visible move our robot in the world we decide on."""
    per = Perception(BLUE, vision_latency=0.05, radio_latency=0.01)
    for k in range(30):
        per.process(packet(0, k * FRAME, blue=[(1, 0.0, 0.0, 0.0)], yellow=[(1, 1.0, 0.0, 0.0)]))
    t_cap = 29 * FRAME
    now = t_cap + 0.05
    # robot 1 was told to drive forward at 1 m/s 40 ms ago (still invisible to the cameras)
    per.record_command(RobotCommand(1, forward=1.0), t_sent=now - 0.04)
    w = per.world(now)
    assert w.t == pytest.approx(now + 0.01)
    assert w.t_capture == pytest.approx(t_cap)
    ours = w.our_robot(1)
    # effective from now - 0.03, ramping at max_acc (6.5 m/s^2) for 0.04 s
    acc = per.config.robot_model.max_acc
    assert ours.vel[0] == pytest.approx(acc * 0.04, abs=0.02)
    assert ours.pos[0] == pytest.approx(0.5 * acc * 0.04**2, abs=2e-3)
    # the opponent without commands stays where it was
    assert np.allclose(w.their_robot(1).pos, (1.0, 0.0), atol=1e-3)
    # turned robot: the command is in its own frame
    per2 = Perception(BLUE)
    for k in range(30):
        per2.process(packet(0, k * FRAME, blue=[(1, 0.0, 0.0, math.pi / 2)]))
    for k in range(4):  # sent every frame; a robot stops when it hears nothing for 0.1 s
        per2.record_command(RobotCommand(1, forward=0.5, left=0.0), t_sent=t_cap + k * FRAME)
    w2 = per2.world(t_cap + 0.1)
    assert w2.our_robot(1).vel[1] > 0.3 and abs(w2.our_robot(1).vel[0]) < 0.05


def test_commands_in_the_filter_track_our_accelerating_robot_without_lag():
    """A robot that follows its commands: the filter knows when it accelerates."""
    acc = 6.5

    def speed(t):
        return min(max(t - 1.0, 0.0) * acc, 2.0)

    def pos(t):
        t1 = 1.0 + 2.0 / acc
        if t < 1.0:
            return 0.0
        if t < t1:
            return 0.5 * acc * (t - 1.0) ** 2
        return 0.5 * acc * (t1 - 1.0) ** 2 + 2.0 * (t - t1)

    results = {}
    for name, color in (("with", BLUE), ("without", YELLOW)):
        per = Perception(BLUE, vision_latency=0.0, radio_latency=0.0)
        rng = np.random.default_rng(3)
        errs = []
        for k in range(100):
            t = k * FRAME
            if color == BLUE:
                per.record_command(RobotCommand(4, forward=2.0 if t >= 1.0 else 0.0), t_sent=t)
            x = pos(t) - 2.0
            r = (4, x + rng.normal(0, 0.0013), rng.normal(0, 0.0013), 0.0)
            per.process(packet(0, t, **{"blue" if color == BLUE else "yellow": [r]}))
            w = per.world_at_capture()
            robots = w.ours if color == BLUE else w.theirs
            if 1.0 <= t <= 1.4:
                robot = robots[0]
                errs.append(abs(robot.vel[0] - speed(t)))  # noqa: B023
        results[name] = max(errs)
    assert results["with"] < 0.1
    assert results["with"] < 0.5 * results["without"]


def test_commands_in_the_filter_track_our_turning_robot_heading():
    """A robot swinging its heading back and forth (as when it aims with the ball): the
    heading filter follows the commanded turn instead of lagging behind it."""
    alpha, dt = 60.0, 0.001

    def omega_cmd(t):
        return 3.0 if int(t / 0.25) % 2 == 0 else -3.0

    results = {}
    for name, color in (("with", BLUE), ("without", YELLOW)):
        per = Perception(BLUE, vision_latency=0.0, radio_latency=0.0)
        rng = np.random.default_rng(5)
        th, w, t_sim, errs = 0.0, 0.0, 0.0, []
        for k in range(120):
            t = k * FRAME
            while t_sim < t - 1e-12:  # the robot: omega ramps toward the command
                target = omega_cmd(t_sim)
                w += max(-alpha * dt, min(alpha * dt, target - w))
                th += w * dt
                t_sim += dt
            if color == BLUE:
                per.record_command(RobotCommand(2, angular=omega_cmd(t)), t_sent=t)
            r = (2, 0.5 + rng.normal(0, 0.0013), rng.normal(0, 0.0013), th + rng.normal(0, 0.01))
            per.process(packet(0, t, **{"blue" if color == BLUE else "yellow": [r]}))
            world = per.world_at_capture()
            robots = world.ours if color == BLUE else world.theirs
            if k >= 30:
                errs.append(abs(math.remainder(robots[0].heading - th, 2 * math.pi)))
        results[name] = float(np.mean(errs))
    assert results["with"] < 0.01
    assert results["with"] < 0.5 * results["without"]


def test_team_normalization_puts_our_goal_at_minus_x():
    per = Perception(BLUE)
    for k in range(10):
        per.process(packet(0, k * FRAME, blue=[(0, 4.0, 1.0, 0.0)], yellow=[(0, -4.0, -1.0, 1.0)]))
    per.set_side_from_referee(blue_team_on_positive_half=True)  # we (blue) defend +x
    assert per.defend_positive_x
    w = per.world_at_capture()
    assert np.allclose(w.our_robot(0).pos, (-4.0, -1.0), atol=1e-3)
    assert w.our_robot(0).heading == pytest.approx(-math.pi, abs=1e-3)
    assert np.allclose(w.their_robot(0).pos, (4.0, 1.0), atol=1e-3)
    assert w.their_robot(0).heading == pytest.approx(1.0 - math.pi, abs=1e-3)
    per.set_side_from_referee(blue_team_on_positive_half=False)
    assert np.allclose(per.world_at_capture().our_robot(0).pos, (4.0, 1.0), atol=1e-3)
    yellow = Perception(YELLOW)
    yellow.set_side_from_referee(blue_team_on_positive_half=True)
    assert not yellow.defend_positive_x


def test_first_detection_is_confirmed_by_a_second_frame():
    per = Perception(BLUE)
    per.process(packet(0, 0.0, blue=[(9, 1.0, 1.0)]))
    per.process(packet(1, 0.0, blue=[(9, 1.0, 1.0)]))  # same frame, other camera
    assert per.world_at_capture().our_robot(9) is None
    per.process(packet(0, FRAME, blue=[(9, 1.0, 1.0)]))
    assert per.world_at_capture().our_robot(9) is not None
