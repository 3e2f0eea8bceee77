"""defend_point, defend_line, defend_lane, block and mark on constructed worlds."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tactic_helpers import FIELD_B, R, build, ctx, game, legal_for_field_robot, world

from smallsize.tactics._geometry import segment_distances, shot_target
from smallsize.tactics.block import Block, open_intervals
from smallsize.tactics.mark import Mark
from smallsize.world.game_state import Phase

HL, HW = FIELD_B.half_length, FIELD_B.half_width
GOAL = FIELD_B.our_goal_center


def on_shot_line(p, ball, tol=0.03) -> bool:
    return segment_distances(np.asarray(p)[None], ball, shot_target(FIELD_B, ball))[0] < tol


# ----- defend_point ---------------------------------------------------------------------------


@pytest.mark.parametrize("ball", [(1.0, 0.5), (-1.5, -2.0), (2.5, 2.5), (-2.0, 0.0)])
def test_defend_point_on_the_ball_stands_dmin_in_front_of_it(ball):
    w = world(ball=ball, ours=[(1, 0.0, 0.0)])
    t = build("defend_point {B 0 0} 0.65 0.9")
    for g in (game(), game(Phase.STOP)):
        p = np.array(t.step(ctx(w, g), w.our_robot(1)).pos)
        d = np.linalg.norm(p - ball)
        assert 0.64 <= d <= 0.9
        assert d >= 0.5 + R  # legal in STOP
        assert on_shot_line(p, ball)
        assert np.linalg.norm(p - GOAL) < np.linalg.norm(np.array(ball) - GOAL)


def test_defend_point_on_a_fixed_point_stays_on_its_goal_side_within_dmax():
    center = np.array([-0.5 * HL, 0.0])
    for ball in [(2.0, 1.0), (0.0, -2.5), (-1.0, 2.8), (3.5, 0.0)]:
        w = world(ball=ball, ours=[(1, 0.0, 0.0)])
        p = np.array(build("defend_point {F -0.5 0} 0 1.0").step(ctx(w), w.our_robot(1)).pos)
        assert np.linalg.norm(p - center) <= 1.0 + 1e-6
        assert np.linalg.norm(p - GOAL) <= np.linalg.norm(center - GOAL) + 1e-6
        assert legal_for_field_robot(p)
        if abs(ball[1]) < 1.5:
            assert on_shot_line(p, ball, tol=0.06)


def test_defend_point_never_enters_the_defense_area():
    for ball in [(-4.0, 0.2), (-3.6, -0.9), (-4.4, 1.4)]:
        w = world(ball=ball, ours=[(1, -3.0, 0.0)])
        for line in ("defend_point {B 0 0} 0.3 0.5", "defend_point {F -0.9 0} 0 1.0"):
            p = build(line).step(ctx(w), w.our_robot(1)).pos
            assert legal_for_field_robot(p), (ball, line, p)


# ----- defend_line ----------------------------------------------------------------------------


def test_defend_line_blocks_where_the_shot_line_crosses_it():
    line = "defend_line {F -0.55 -0.5} {F -0.55 0.5} 0.5 3.0"
    x = -0.55 * HL
    for ball in [(0.0, 0.0), (-0.5, 1.0), (-1.0, -1.2)]:  # all within dmax of the line
        w = world(ball=ball, ours=[(1, 0.0, 0.0)])
        p = build(line).step(ctx(w), w.our_robot(1)).pos
        assert p[0] == pytest.approx(x)
        assert abs(p[1]) <= 0.5 * HW + 1e-9
        assert on_shot_line(p, ball, tol=0.05)


def test_defend_line_keeps_the_ball_distance_band():
    line = "defend_line {F -0.55 -0.5} {F -0.55 0.5} 0.5 3.0"
    x = -0.55 * HL
    w = world(ball=(x + 0.2, 0.0), ours=[(1, 0.0, 0.0)])  # ball right in front of the line
    p = np.array(build(line).step(ctx(w), w.our_robot(1)).pos)
    assert np.linalg.norm(p - [x + 0.2, 0.0]) >= 0.5 - 1e-6
    w = world(ball=(4.0, 0.0), ours=[(1, 0.0, 0.0)])  # far away: the line's nearest point
    p = np.array(build(line).step(ctx(w), w.our_robot(1)).pos)
    assert p[0] == pytest.approx(x) and abs(p[1]) < 0.05


# ----- defend_lane ----------------------------------------------------------------------------


def test_defend_lane_meets_a_ball_crossing_it():
    w = world(ball=(0.0, 1.0), ball_vel=(-1.0, -2.0), ours=[(1, -1.0, 0.0)])
    p = build("defend_lane {-2 0} {2 0}").step(ctx(w), w.our_robot(1)).pos
    assert p[1] == pytest.approx(0.0, abs=1e-6)
    assert p[0] == pytest.approx(-0.5, abs=0.02)  # where the track crosses y = 0


def test_defend_lane_stands_on_the_lane_off_the_ball():
    w = world(ball=(1.0, 0.5), ours=[(1, -1.0, 0.0)])
    p = np.array(build("defend_lane {B 0 -0.2} {B 1.175 -0.2}").step(ctx(w), w.our_robot(1)).pos)
    assert p[1] == pytest.approx(0.3)
    assert 1.0 <= p[0] <= 2.175
    assert np.linalg.norm(p - [1.0, 0.5]) >= 0.35 - 1e-6


# ----- block ----------------------------------------------------------------------------------


def _shadow(ball, p, r=R + FIELD_B.ball_radius):
    d = np.asarray(p) - ball
    c = math.atan2(d[1], d[0])
    h = math.asin(r / np.linalg.norm(d))
    return c - h, c + h


def _unwrap(iv, ref):
    return tuple(ref + math.remainder(a - ref, 2 * math.pi) for a in iv)


@pytest.mark.parametrize("ball", [(-1.0, 0.0), (-2.0, 1.5), (0.0, -2.0), (-3.0, 2.5)])
def test_block_stands_just_outside_the_area_covering_what_the_goalie_does_not(ball):
    ball = np.array(ball)
    keeper = np.array([-HL + 0.4, 0.05])
    w = world(ball=ball, ours=[(0, *keeper), (1, 0.0, 0.0)])
    p = np.array(build("block").step(ctx(w), w.our_robot(1)).pos)
    area = FIELD_B.our_defense_area
    gap = max(p[0] - area.x_max, abs(p[1]) - area.y_max)
    assert R < gap < R + 0.15  # just outside
    assert legal_for_field_robot(p)
    ref = math.atan2(*(GOAL - ball)[::-1])
    s_b = _unwrap(_shadow(ball, p), ref)
    s_g = _unwrap(_shadow(ball, keeper), ref)
    overlap = max(0.0, min(s_b[1], s_g[1]) - max(s_b[0], s_g[0]))
    assert overlap < 0.3 * (s_b[1] - s_b[0])  # beside the goalie, not behind it
    posts = [
        _unwrap((math.atan2(*(q - ball)[::-1]),) * 2, ref)[0] for q in FIELD_B.goal_posts(True)
    ]
    lo, hi = min(posts), max(posts)
    assert lo - 0.02 < 0.5 * (s_b[0] + s_b[1]) < hi + 0.02  # and in front of the goal


def test_block_without_goalie_covers_the_middle_and_two_blockers_split():
    ball = np.array([-1.5, 0.5])
    w = world(ball=ball, ours=[(1, 0.0, 0.0), (2, 0.0, 1.0)])
    c = ctx(w, game(goalie=None))
    p = build("block").step(c, w.our_robot(1)).pos
    assert on_shot_line(p, ball, tol=0.08)
    shared: dict = {}
    c = ctx(w, game(goalie=None), shared=shared)
    b1, b2 = Block(), Block()
    p1 = np.array(b1.step(c, w.our_robot(1)).pos)
    p2 = np.array(b2.step(c, w.our_robot(2)).pos)
    assert np.linalg.norm(p1 - p2) > 2 * R  # not on the same spot
    ref = math.atan2(*(GOAL - ball)[::-1])
    s1, s2 = _unwrap(_shadow(ball, p1), ref), _unwrap(_shadow(ball, p2), ref)
    assert min(s1[1], s2[1]) - max(s1[0], s2[0]) < 0.02  # shadows side by side


def test_block_keeps_its_side_when_both_gaps_are_equal():
    ball = np.array([-1.0, 0.0])
    b = Block()
    ys = []
    for dy in (0.0, 0.01, -0.01, 0.005, -0.005):  # the goalie wobbles around the middle
        w = world(ball=ball, ours=[(0, -HL + 0.3, dy), (1, 0.0, 0.0)])
        ys.append(b.step(ctx(w), w.our_robot(1)).pos[1])
    assert all(np.sign(y) == np.sign(ys[0]) for y in ys)


def test_open_intervals():
    assert open_intervals(0.0, 1.0, [(0.4, 0.6)]) == [(0.0, 0.4), (0.6, 1.0)]
    assert open_intervals(0.0, 1.0, [(-1.0, 2.0)]) == []
    assert open_intervals(0.0, 1.0, [(0.8, 2.0), (-1.0, 0.1)])[0] == (0.1, 0.8)


# ----- mark -----------------------------------------------------------------------------------


def test_mark_ball_side_stands_between_opponent_and_ball():
    ball = np.array([1.0, 1.0])
    opp = np.array([-1.0, -0.5])
    w = world(ball=ball, ours=[(1, 0.0, 0.0)], theirs=[(7, *opp)])
    p = np.array(build("mark 1 ball").step(ctx(w, oroles={1: 7}), w.our_robot(1)).pos)
    assert segment_distances(p[None], opp, ball)[0] < 1e-6
    assert np.linalg.norm(p - opp) == pytest.approx(0.35)


@pytest.mark.parametrize("side", ["our_goal", "their_goal", "shot"])
def test_mark_other_sides(side):
    opp = np.array([-1.5, 1.0])
    w = world(ball=(2.0, -1.0), ours=[(1, 0.0, 0.0)], theirs=[(7, *opp)])
    p = np.array(build(f"mark 1 {side}").step(ctx(w, oroles={1: 7}), w.our_robot(1)).pos)
    anchor = {
        "our_goal": GOAL,
        "their_goal": FIELD_B.their_goal_center,
        "shot": shot_target(FIELD_B, opp),
    }[side]
    assert segment_distances(p[None], opp, anchor)[0] < 1e-6
    assert np.linalg.norm(p - opp) == pytest.approx(0.35)


def test_mark_leads_a_moving_opponent_and_blocks_the_shot_of_one_with_the_ball():
    w = world(ball=(0.0, 0.0), ours=[(1, 2.0, 0.0)], theirs=[(7, -1.0, 1.0, 0.0, -2.0)])
    p = np.array(Mark(1, "our_goal").step(ctx(w, oroles={1: 7}), w.our_robot(1)).pos)
    led = np.array([-1.0, 1.0 - 0.2])  # 0.1 s ahead at 2 m/s
    assert np.linalg.norm(p - led) == pytest.approx(0.35, abs=1e-6)
    # The opponent has the ball: no room to stand between, so block its shot instead.
    w = world(ball=(-1.0, 0.12), ours=[(1, 2.0, 0.0)], theirs=[(7, -0.9, 0.12)])
    p = np.array(build("mark 1 ball").step(ctx(w, oroles={1: 7}), w.our_robot(1)).pos)
    assert p[0] < -0.9  # goal side of it, not behind it
    assert segment_distances(p[None], [-0.9, 0.12], shot_target(FIELD_B, [-0.9, 0.12]))[0] < 1e-6


def test_mark_with_a_missing_opponent_falls_back_to_cover_the_goal():
    w = world(ball=(1.0, 1.0), ours=[(1, 0.0, 0.0)], theirs=[(7, -1.0, 0.0)])
    for oroles in ({}, {1: 99}):  # the role names nobody / a robot that is not on the field
        t = build("mark 1 shot")
        p = np.array(t.step(ctx(w, oroles=oroles), w.our_robot(1)).pos)
        assert legal_for_field_robot(p)
        assert np.linalg.norm(p - GOAL) == pytest.approx(1.6, abs=0.2)
        assert t.debug["opponent"] is None
        assert math.isfinite(t.estimated_time(ctx(w, oroles=oroles), w.our_robot(1)))


def test_mark_an_opponent_inside_our_area_stays_outside():
    w = world(ball=(-2.0, 1.0), ours=[(1, 0.0, 0.0)], theirs=[(7, -4.2, 0.2)])
    for side in ("ball", "our_goal", "shot"):
        p = build(f"mark 1 {side}").step(ctx(w, oroles={1: 7}), w.our_robot(1)).pos
        assert legal_for_field_robot(p), (side, p)


# ----- all of them: odd inputs and the rules ------------------------------------------------

DEFENDERS = [
    "defend_point {B 0 0} 0.65 0.9",
    "defend_point {F -0.5 0} 0 1.0",
    "defend_line {F -0.55 -0.6} {F -0.55 0.6} 0.5 2.0",
    "defend_lane {B 0 -0.2} {B 1.175 -0.2}",
    "block",
    "mark 1 shot",
    "mark 2 ball",
]
ODD_BALLS = [
    ((-4.6, 0.1), (0.0, 0.0)),  # in our goal
    ((4.7, -0.2), (1.0, 0.0)),  # in their goal
    ((-4.5, 0.0), (0.0, 0.0)),  # on our goal line
    ((6.0, 4.5), (0.0, 0.0)),  # off the field
    ((float("nan"), float("nan")), (float("nan"), 0.0)),  # lost
    ((-4.0, -0.2), (0.0, 0.0)),  # deep in our area
]


@pytest.mark.parametrize("line", DEFENDERS)
@pytest.mark.parametrize("ball,vel", ODD_BALLS)
def test_defenders_give_legal_finite_targets_for_odd_balls(line, ball, vel):
    w = world(
        ball=ball,
        ball_vel=vel,
        ours=[(0, -4.2, 0.0), (1, 0.0, 0.0)],
        theirs=[(7, -4.1, 0.5), (8, 6.0, 4.0)],
    )
    for g in (game(), game(Phase.STOP), game(Phase.FREE_KICK, ours=False)):
        c = ctx(w, g, oroles={1: 7, 2: 8})
        t = build(line)
        it = t.step(c, w.our_robot(1))
        assert legal_for_field_robot(it.pos), (line, ball, it.pos)
        assert it.heading is not None and math.isfinite(it.heading)
        assert math.isfinite(t.estimated_time(c, w.our_robot(1)))
        assert np.all(np.isfinite(t.target(c)))


@pytest.mark.parametrize("line", DEFENDERS)
def test_defenders_keep_the_ball_distance_in_stop(line):
    ball = np.array([-1.0, 0.4])
    w = world(ball=ball, ours=[(0, -4.2, 0.0), (1, -0.9, 0.5)], theirs=[(7, -1.2, 0.3)])
    c = ctx(w, game(Phase.STOP), oroles={1: 7, 2: 7})
    p = build(line).step(c, w.our_robot(1)).pos
    assert np.linalg.norm(np.array(p) - ball) >= 0.5 + R


def test_estimated_time_prefers_the_nearer_robot():
    w = world(ball=(1.0, 0.0), ours=[(1, -1.0, 0.0), (2, 4.0, 2.8)], theirs=[(7, -1.0, 0.5)])
    for line in DEFENDERS:
        t = build(line)
        c = ctx(w, oroles={1: 7, 2: 7})
        near = t.estimated_time(c, w.our_robot(1))
        far = t.estimated_time(c, w.our_robot(2))
        assert near < far, line
