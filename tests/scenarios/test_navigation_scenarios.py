"""Navigation in the simulator: crowds, moving opponents, robots swapping, rule zones.

Perception is not written yet, so each frame's WorldState is built from the simulator's exact
state (`_world`). We play yellow: in the simulator's default layout (blue_team_on_positive_half)
yellow's goal is at -x, so the vision frame already is yellow's team-normalized frame. Contact is
read from `truth.crashes` (robot-robot contacts in the frame) and from centre distances.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from smallsize.geom import FieldGeometry
from smallsize.navigation import NavigationRules, Navigator, NavTarget
from smallsize.sim.simulator import Simulator
from smallsize.sim.truth import BLUE, YELLOW
from smallsize.world.command import RobotCommand
from smallsize.world.state import BallState, RobotState, WorldState

R = 0.09  # robot radius
DT = 1.0 / 60.0


def _world(sim: Simulator, truth) -> WorldState:
    """Yellow's WorldState from the simulator's truth (yellow's frame is the vision frame)."""

    def robots(team):
        return tuple(
            RobotState(
                int(truth.robot_id[k]),
                truth.robot_pos[k].copy(),
                float(truth.robot_heading[k]),
                truth.robot_vel[k].copy(),
                float(truth.robot_omega[k]),
            )
            for k in truth.team_rows(team)
        )

    ball = BallState(truth.ball_pos.copy(), truth.ball_vel.copy())
    return WorldState(truth.t, sim.field, ball, robots(YELLOW), robots(BLUE))


def _sim(field, yellow, blue, ball=(0.0, 4.0)):
    sim = Simulator(field, blue=blue, yellow=yellow, auto_referee=False, seed=7)
    sim.teleport_ball((*ball, 0.0215))
    return sim


def _run(sim, nav, targets, frames, rules=None, blue_commands=None, on_frame=None):
    """Drive yellow with the navigator for `frames` frames; return the last truth."""
    out = sim.step({})
    for k in range(frames):
        tg = targets(k) if callable(targets) else targets
        res = nav.step(_world(sim, out.truth), tg, rules)
        cmds = {YELLOW: list(res.commands)}
        if blue_commands is not None:
            cmds[BLUE] = blue_commands(k, out.truth)
        out = sim.step(cmds)
        if on_frame is not None and on_frame(k, out.truth, res) is False:
            break
    return out.truth


def _pos(truth, team, rid):
    return truth.robot_pos[truth.robot_index(team, rid)]


def _crashes_of(truth, team, rid):
    i = truth.robot_index(team, rid)
    return [c for c in truth.crashes if i in (c.index_a, c.index_b)]


def _min_gap_to_others(truth, team, rid):
    i = truth.robot_index(team, rid)
    d = np.hypot(*(truth.robot_pos - truth.robot_pos[i]).T)
    d[i] = np.inf
    d[~truth.robot_present] = np.inf
    return float(d.min()) - 2 * R


def _scatter(rng, n, lo, hi, min_dist, avoid=()):
    pts = list(avoid)
    out = []
    while len(out) < n:
        p = rng.uniform(lo, hi)
        if all(math.dist(p, q) >= min_dist for q in pts):
            pts.append(p)
            out.append(p)
    return out


def test_crosses_the_field_through_a_crowd_of_standing_robots():
    field = FieldGeometry.division_a()
    sim = _sim(field, yellow=4, blue=12)
    rng = np.random.default_rng(3)
    crowd = _scatter(rng, 15, (-3.0, -1.6), (3.0, 1.6), 0.55)
    for k, p in enumerate(crowd[:12]):
        sim.teleport_robot(BLUE, k, p, math.pi)
    for k, p in enumerate(crowd[12:], start=1):
        sim.teleport_robot(YELLOW, k, p, 0.0)
    start, goal = (-4.5, 0.0), (3.8, 0.3)
    sim.teleport_robot(YELLOW, 0, start, 0.0)
    nav = Navigator(sim.field, rng=np.random.default_rng(0))
    gaps, crashes = [], []

    def watch(k, truth, res):
        gaps.append(_min_gap_to_others(truth, YELLOW, 0))
        crashes.extend(_crashes_of(truth, YELLOW, 0))
        return math.dist(_pos(truth, YELLOW, 0), goal) > 0.02

    targets = [NavTarget(0, goal, heading=0.0)] + [NavTarget(k, crowd[11 + k]) for k in (1, 2, 3)]
    _run(sim, nav, targets, 8 * 60, on_frame=watch)
    assert crashes == []
    assert min(gaps) > 0.02, f"came within {min(gaps):.3f} m of another robot's edge"
    assert len(gaps) < 8 * 60, "did not arrive within 8 s"


def _patrol(speeds, ys=1.6):
    """Blue robots facing +y drive back and forth between y = -ys and +ys."""
    direction = {k: 1.0 for k in range(len(speeds))}

    def commands(k, truth):
        cmds = []
        for rid, v in enumerate(speeds):
            y = _pos(truth, BLUE, rid)[1]
            if y > ys:
                direction[rid] = -1.0
            elif y < -ys:
                direction[rid] = 1.0
            cmds.append(RobotCommand(rid, forward=direction[rid] * v))
        return cmds

    return commands


def test_crosses_the_field_through_moving_opponents():
    field = FieldGeometry.division_a()
    speeds = [1.0, 1.4, 0.8, 1.2, 1.0, 1.5]
    sim = _sim(field, yellow=1, blue=len(speeds))
    for k in range(len(speeds)):
        sim.teleport_robot(BLUE, k, (-2.5 + k, -1.5 + 0.55 * k), math.pi / 2)
    start, goal = (-4.5, 0.2), (4.0, -0.2)
    sim.teleport_robot(YELLOW, 0, start, 0.0)
    nav = Navigator(sim.field, rng=np.random.default_rng(1))
    crashes, gaps = [], []

    def watch(k, truth, res):
        crashes.extend(_crashes_of(truth, YELLOW, 0))
        gaps.append(_min_gap_to_others(truth, YELLOW, 0))
        return math.dist(_pos(truth, YELLOW, 0), goal) > 0.02

    _run(sim, nav, [NavTarget(0, goal)], 10 * 60, blue_commands=_patrol(speeds), on_frame=watch)
    assert crashes == []
    assert min(gaps) > 0.0
    assert len(gaps) < 10 * 60, "did not arrive within 10 s"


def test_six_robots_swap_places_through_the_centre_without_contact():
    field = FieldGeometry.division_b()
    sim = _sim(field, yellow=6, blue=0, ball=(0.0, 2.8))
    starts, goals = [], []
    for k in range(6):
        a = k * math.pi / 3
        starts.append((1.5 * math.cos(a), 1.5 * math.sin(a)))
        goals.append((-1.5 * math.cos(a), -1.5 * math.sin(a)))
        sim.teleport_robot(YELLOW, k, starts[k], a + math.pi)
    nav = Navigator(sim.field, rng=np.random.default_rng(2))
    targets = [NavTarget(k, goals[k]) for k in range(6)]
    crashes, gaps, done = [], [], []

    def watch(k, truth, res):
        crashes.extend(truth.crashes)
        gaps.append(min(_min_gap_to_others(truth, YELLOW, j) for j in range(6)))
        arrived = all(math.dist(_pos(truth, YELLOW, j), goals[j]) < 0.03 for j in range(6))
        if arrived:
            done.append(k)
        return not arrived

    _run(sim, nav, targets, 8 * 60, on_frame=watch)
    assert crashes == []
    assert min(gaps) > 0.0
    assert done, "not every robot arrived within 8 s"


def _outside(rect, p, margin):
    """The robot (centre p, radius R) keeps `margin` from the rectangle."""
    return float(rect.distance(p)) >= R + margin - 1e-3


def test_robot_goes_around_our_defense_area_and_the_goalie_goes_through():
    field = FieldGeometry.division_a()
    da = field.our_defense_area
    a, b = (-5.4, -2.4), (-5.4, 2.4)  # the straight line crosses the defense area
    sim = _sim(field, yellow=2, blue=0)
    sim.teleport_robot(YELLOW, 0, a, 0.0)
    sim.teleport_robot(YELLOW, 1, (-5.9, -2.4), 0.0)
    nav = Navigator(sim.field, rng=np.random.default_rng(3))
    inside_goalie = []
    worst = [np.inf]

    def watch(k, truth, res):
        worst[0] = min(worst[0], float(da.distance(_pos(truth, YELLOW, 0))) - R)
        inside_goalie.append(bool(da.contains(_pos(truth, YELLOW, 1))))
        return True

    targets = [NavTarget(0, b), NavTarget(1, (-5.9, 2.4), is_goalie=True)]
    truth = _run(sim, nav, targets, 7 * 60, on_frame=watch)
    assert worst[0] >= -1e-3, f"the robot's edge entered the defense area by {-worst[0]:.3f} m"
    assert math.dist(_pos(truth, YELLOW, 0), b) < 0.03
    assert any(inside_goalie), "the goalie may drive through its own defense area"
    assert math.dist(_pos(truth, YELLOW, 1), (-5.9, 2.4)) < 0.03


def test_target_inside_the_defense_area_stops_at_its_edge_and_start_inside_leaves():
    field = FieldGeometry.division_a()
    da = field.our_defense_area
    sim = _sim(field, yellow=2, blue=0)
    sim.teleport_robot(YELLOW, 0, (-3.0, 0.5), math.pi)
    sim.teleport_robot(YELLOW, 1, (-5.0, -1.0), 0.0)  # starts inside, not the goalie
    nav = Navigator(sim.field, rng=np.random.default_rng(4))
    re_entered = []
    left = []

    def watch(k, truth, res):
        p1 = _pos(truth, YELLOW, 1)
        if _outside(da, p1, 0.0):
            left.append(k)
        elif left:
            re_entered.append(k)
        return True

    targets = [NavTarget(0, (-5.0, 0.5)), NavTarget(1, (-3.5, -1.0))]
    truth = _run(sim, nav, targets, 4 * 60, on_frame=watch)
    p0 = _pos(truth, YELLOW, 0)
    assert _outside(da, p0, 0.0)
    assert float(da.distance(p0)) < R + 0.1, "stopped at the edge, as near the target as allowed"
    assert left and left[0] < 60, "the robot that started inside left within 1 s"
    assert re_entered == []
    assert math.dist(_pos(truth, YELLOW, 1), (-3.5, -1.0)) < 0.03


def test_stop_keeps_speed_ball_distance_and_their_defense_area_distance():
    field = FieldGeometry.division_b()
    ball = (0.5, 0.2)
    sim = _sim(field, yellow=6, blue=0, ball=ball)
    starts = [(-3.5, -2.0), (-3.5, 2.0), (-1.0, 0.3), (1.8, 1.8), (2.0, -2.0), (0.0, -1.5)]
    goals = [
        (3.0, 2.0),  # across the whole field, past the ball
        (3.0, -2.0),
        (2.5, 0.2),  # straight through the ball
        ball,  # the ball itself: must stop 0.5 m away
        (4.2, 0.0),  # inside their defense area: must keep 0.2 m from it
        (0.5, 1.5),
    ]
    for k, p in enumerate(starts):
        sim.teleport_robot(YELLOW, k, p, 0.0)
    nav = Navigator(sim.field, rng=np.random.default_rng(5))
    rules = NavigationRules.stop()
    their_da = field.their_defense_area
    worst_speed, worst_ball, worst_da = [0.0], [np.inf], [np.inf]

    def watch(k, truth, res):
        rows = truth.team_rows(YELLOW)
        speed = np.hypot(*truth.robot_vel[rows].T)
        worst_speed[0] = max(worst_speed[0], float(speed.max()))
        d_ball = np.hypot(*(truth.robot_pos[rows] - truth.ball_pos[:2]).T) - R
        worst_ball[0] = min(worst_ball[0], float(d_ball.min()))
        d_da = np.array([float(their_da.distance(p)) for p in truth.robot_pos[rows]]) - R
        worst_da[0] = min(worst_da[0], float(d_da.min()))
        return True

    targets = [NavTarget(k, goals[k]) for k in range(6)]
    truth = _run(sim, nav, targets, 8 * 60, rules=rules, on_frame=watch)
    assert worst_speed[0] <= 1.5, f"a robot reached {worst_speed[0]:.3f} m/s in STOP"
    assert worst_ball[0] >= 0.5, f"a robot came within {worst_ball[0]:.3f} m of the ball"
    assert worst_da[0] >= 0.2, f"a robot came within {worst_da[0]:.3f} m of their defense area"
    assert truth.crashes == ()
    assert math.dist(_pos(truth, YELLOW, 0), goals[0]) < 0.03  # arrived, the long way round
    d3 = math.dist(_pos(truth, YELLOW, 3), ball) - R
    assert 0.5 <= d3 < 0.7, "the robot sent to the ball waits just outside 0.5 m"


def test_stop_robot_that_starts_near_the_ball_leaves_within_a_second():
    field = FieldGeometry.division_b()
    ball = (0.0, 0.0)
    sim = _sim(field, yellow=1, blue=2, ball=ball)
    sim.teleport_robot(YELLOW, 0, (0.25, 0.05), math.pi)  # well inside 0.5 m
    sim.teleport_robot(BLUE, 0, (0.8, 0.0), math.pi)  # the obvious way out is blocked
    sim.teleport_robot(BLUE, 1, (-2.0, 1.0), 0.0)
    nav = Navigator(sim.field, rng=np.random.default_rng(6))
    dist = []

    def watch(k, truth, res):
        dist.append(math.dist(_pos(truth, YELLOW, 0), ball) - R)
        crashes = _crashes_of(truth, YELLOW, 0)
        assert crashes == []
        return True

    _run(sim, nav, [NavTarget(0, (0.3, 0.0))], 3 * 60, rules=NavigationRules.stop(), on_frame=watch)
    out_at = next(k for k, d in enumerate(dist) if d >= 0.5)
    assert out_at < 60
    assert min(dist[out_at:]) >= 0.5
    # It ends near its target, just outside the zone (with the 0.15 m keep-out margin the
    # nearest free point lies past the blocking robot, and the way there is a detour of ~1.5 m).
    assert max(dist[-30:]) < 0.9, "it waits near its target, just outside the zone"
    assert max(dist) < 1.8


def test_target_on_another_robot_stops_beside_it_without_contact():
    field = FieldGeometry.division_b()
    sim = _sim(field, yellow=1, blue=1)
    sim.teleport_robot(BLUE, 0, (1.0, 0.5), 0.0)
    sim.teleport_robot(YELLOW, 0, (-2.0, -1.0), 0.0)
    nav = Navigator(sim.field, rng=np.random.default_rng(8))
    crashes = []

    def watch(k, truth, res):
        crashes.extend(truth.crashes)
        return True

    truth = _run(sim, nav, [NavTarget(0, (1.0, 0.5))], 4 * 60, on_frame=watch)
    gap = _min_gap_to_others(truth, YELLOW, 0)
    assert crashes == []
    assert 0.0 < gap < 0.12
    assert np.hypot(*truth.robot_vel[truth.robot_index(YELLOW, 0)]) < 0.02


@pytest.mark.parametrize("ours", [True, False])
def test_kickoff_keeps_our_half_and_the_centre_circle(ours):
    field = FieldGeometry.division_b()
    sim = _sim(field, yellow=3, blue=0, ball=(0.0, 0.0))
    starts = [(-2.0, -1.0), (-2.0, 1.0), (-1.0, 0.0)]
    for k, p in enumerate(starts):
        sim.teleport_robot(YELLOW, k, p, 0.0)
    nav = Navigator(sim.field, rng=np.random.default_rng(9))
    rules = NavigationRules.kickoff(ours=ours, kicker=2)
    goals = [(1.5, -1.0), (0.2, 0.6), (-0.25, 0.0)]  # into their half; into the circle
    worst = []

    def watch(k, truth, res):
        for rid in (0, 1):
            p = _pos(truth, YELLOW, rid)
            worst.append((float(p[0]) + R, 0.5 - (math.hypot(*p) - R)))
        return True

    truth = _run(sim, nav, [NavTarget(k, goals[k]) for k in range(3)], 3 * 60, rules, None, watch)
    assert max(w[0] for w in worst) <= 0.0, "a robot crossed the halfway line"
    assert max(w[1] for w in worst) <= 0.0, "a robot entered the centre circle"
    kicker = _pos(truth, YELLOW, 2)
    if ours:
        assert math.dist(kicker, goals[2]) < 0.03, "our kicker may enter the circle"
    else:
        assert math.hypot(*kicker) - R >= 0.5
