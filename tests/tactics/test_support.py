"""Support positioning: position_for_pass / deflection (the pass fields through SupportPlanner),
position_for_rebound (the sampled search of evaluation/support.py, tested here too) and
position_for_loose_ball."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tactic_helpers import FIELD_A, FIELD_B, R, build, ctx, game, legal_for_field_robot, world

from smallsize.evaluation.pass_fields import KINDS as PASS_KINDS
from smallsize.evaluation.pass_fields import kind_indices
from smallsize.evaluation.support import SupportParams, SupportSearch, support_scores
from smallsize.evaluation.supporters import SupportPlanner
from smallsize.tactics._geometry import segment_distances
from smallsize.tactics.position_for_pass import CLAIMS, PositionForPass
from smallsize.world.game_state import Phase

HL, HW = FIELD_B.half_length, FIELD_B.half_width


# ----- the evaluation -------------------------------------------------------------------------


def test_scores_zero_for_blocked_lanes_and_forbidden_places():
    ball = np.array([0.0, 0.0])
    opp = np.array([[1.0, 0.0]])
    pts = np.array(
        [
            [2.0, 0.0],  # straight behind the opponent: lane blocked
            [2.0, 1.5],  # open lane
            [4.0, 0.0],  # inside their defense area
            [-4.0, 0.5],  # inside ours
            [2.0, HW + 0.1],  # off the field
        ]
    )
    s = support_scores(pts, ball, opp, np.zeros((0, 2)), FIELD_B)
    assert s[0] == 0.0 and s[1] > 0.0
    assert s[2] == 0.0 and s[3] == 0.0 and s[4] == 0.0


def test_scores_prefer_a_free_shot_and_room():
    ball = np.array([0.0, 0.0])
    goal_blockers = np.array([[3.35, 0.5], [3.35, 0.3]])
    pts = np.array([[2.2, -1.0], [2.2, 1.0]])  # the second one's shot is covered
    s = support_scores(pts, ball, goal_blockers, np.zeros((0, 2)), FIELD_B)
    assert s[0] > s[1]
    crowd = np.array([[2.3, -1.1]])  # a teammate right there
    s2 = support_scores(pts[:1], ball, goal_blockers, crowd, FIELD_B)
    assert s2[0] < s[0]


def test_one_touch_score_needs_a_pass_to_shot_angle_under_90_degrees():
    ball = np.array([2.5, 2.5])  # a wing
    behind = np.array([[4.0, 2.0]])  # the ball comes from behind: a 120 deg redirect
    ahead = np.array([[1.5, 0.0]])  # a 68 deg redirect
    k_behind = support_scores(
        behind, ball, np.zeros((0, 2)), np.zeros((0, 2)), FIELD_B, kind="one_touch"
    )
    k_ahead = support_scores(
        ahead, ball, np.zeros((0, 2)), np.zeros((0, 2)), FIELD_B, kind="one_touch"
    )
    assert k_ahead[0] > 0.0
    assert k_behind[0] == 0.0


def test_search_keeps_its_point_unless_clearly_beaten():
    s = SupportSearch(SupportParams(hysteresis=0.2))
    score = {(0.0, 0.0): 1.0, (1.0, 0.0): 1.1, (2.0, 0.0): 1.5}

    def f(pts):
        return np.array([score[(float(p[0]), float(p[1]))] for p in pts])

    assert tuple(s.step(np.array([[0.0, 0.0]]), f)) == (0.0, 0.0)
    assert tuple(s.step(np.array([[1.0, 0.0]]), f)) == (0.0, 0.0)  # only 10 % better
    assert tuple(s.step(np.array([[2.0, 0.0]]), f)) == (2.0, 0.0)  # 50 % better


# ----- position_for_pass ----------------------------------------------------------------------

PASS = "position_for_pass {F rect 0 -0.9 0.7 0.9}"


def _open_play():
    return world(
        ball=(-1.0, 0.5),
        ours=[(0, -4.2, 0.0), (1, -1.1, 0.5), (2, 0.5, -1.0), (3, 0.5, 1.5)],
        theirs=[(5, 0.8, 0.5), (6, 1.8, -1.0), (7, 2.5, 1.2), (8, 4.2, 0.0)],
    )


def test_position_for_pass_finds_an_open_spot_in_its_region_and_holds_it():
    w = _open_play()
    t = build(PASS)
    c = ctx(w)
    pts = [np.array(t.step(c, w.our_robot(2)).pos) for _ in range(30)]
    p = pts[-1]
    assert 0.0 - 1e-6 <= p[0] <= 0.7 * HL + 1e-6 and abs(p[1]) <= 0.9 * HW + 1e-6
    assert legal_for_field_robot(p, margin=0.2)
    opp = w.positions(False)
    assert segment_distances(opp, (-1.0, 0.5), p).min() > R + FIELD_B.ball_radius  # open lane
    # The same world for 30 frames: the choice settles (hysteresis), no jitter at the end.
    assert max(np.linalg.norm(q - p) for q in pts[-10:]) < 1e-9


def test_two_supporters_take_different_spots():
    w = _open_play()
    shared: dict = {}
    a, b = PositionForPass(), PositionForPass()
    for _ in range(20):
        c = ctx(w, shared=shared)
        pa = np.array(a.step(c, w.our_robot(2)).pos)
        pb = np.array(b.step(c, w.our_robot(3)).pos)
        w = type(w)(**{**w.__dict__, "t": w.t + 1 / 60})
    assert np.linalg.norm(pa - pb) > 0.8


def test_supporters_share_the_teams_planner_and_claim_their_spots():
    w = _open_play()
    shared: dict = {}
    a, b = build(PASS), build("position_for_pass {F rect 0 -0.9 0.7 0.9} one_touch")
    for _ in range(3):
        c = ctx(w, shared=shared)
        pa = np.array(a.step(c, w.our_robot(2)).pos)
        pb = np.array(b.step(c, w.our_robot(3)).pos)
        w = type(w)(**{**w.__dict__, "t": w.t + 1 / 60})
    planner = SupportPlanner.in_shared(shared)
    assert set(planner.last_views) == {2, 3}  # one plan for both
    assert a.choice.score > 0.0 and a.choice.kind in PASS_KINDS
    assert b.choice.kind == "one_touch"
    # The sampled rebound search keeps off the spots the supporters claim.
    assert shared[CLAIMS]["points"] == {2: tuple(pa), 3: tuple(pb)}


@pytest.mark.parametrize(
    ("word", "kinds"),
    [("chip", "chip"), ("turn", "turn"), ("one_touch", "one_touch")],
)
def test_the_plays_kind_word_picks_the_pass_field(word, kinds):
    # The ball in our half, their robots spread out: every kind has some open spot.
    w = world(
        ball=(-1.5, 0.0),
        ours=[(0, -4.2, 0.0), (1, -1.6, 0.0), (2, 0.5, -1.0)],
        theirs=[(5, -0.5, 0.3), (6, 1.0, 1.5), (7, 2.0, -1.5), (8, 4.2, 0.0)],
    )
    t = build(f"position_for_pass {{F rect -0.3 -0.9 0.6 0.9}} {word}")
    p = np.array(t.step(ctx(w), w.our_robot(2)).pos)
    assert t.choice.score > 0.0
    assert PASS_KINDS.index(t.choice.kind) in kind_indices(kinds)
    assert np.allclose(p, t.choice.point)


def test_the_header_field_lies_within_a_chips_reach_of_the_ball():
    # A chip passes over a point at half the robot's height only a short way from the kick
    # (the simulated kicker's chip limit): a header supporter looks only there.
    w = world(ball=(3.0, 2.0), ours=[(0, -4.2, 0.0), (1, 3.1, 2.1), (2, 2.4, 1.2)])
    t = build("position_for_pass {F rect 0.4 0.2 0.7 0.9} header")
    c = ctx(w)
    p = np.array(t.step(c, w.our_robot(2)).pos)
    planner = SupportPlanner.in_shared(c.shared)
    view, pts = planner.last_views[2], planner.last_field.points
    assert view.max() > 0.0
    assert np.hypot(*(pts[view > 0.0] - (3.0, 2.0)).T).max() < 0.9
    assert t.choice.kind in ("header", "")  # "": the band is too thin for a robust spot
    assert legal_for_field_robot(p)


def test_a_supporter_far_from_its_region_heads_into_it():
    # Division A: from its own corner the robot reaches no cell of the region before a pass.
    w = world(
        ball=(-1.0, 0.5), ours=[(0, -5.8, 0.0), (1, -1.1, 0.5), (2, -5.0, -4.0)], field=FIELD_A
    )
    t = build("position_for_pass {F rect 0.55 -0.9 0.7 0.9}")
    p = np.array(t.step(ctx(w), w.our_robot(2)).pos)
    hl = FIELD_A.half_length
    assert 0.55 * hl - 1e-6 <= p[0] <= 0.7 * hl + 1e-6
    assert t.choice.score > 0.0 and not t.choice.reachable


def test_a_supporter_keeps_off_the_lane_of_a_pass_announced_to_another_robot():
    from smallsize.tactics.signals import PassBoard, PassPlan

    w = _open_play()
    t = build(PASS)
    free = np.array(t.step(ctx(w), w.our_robot(2)).pos)
    board = PassBoard()
    ball = np.array([-1.0, 0.5])
    target = ball + 1.6 * (free - ball)  # a pass to robot 3 straight over the free spot
    board.announce(PassPlan(1, 3, tuple(target), "flat", 3.0, w.t + 1.0, w.t))
    t = build(PASS)
    p = np.array(t.step(ctx(w, shared={"passes": board}), w.our_robot(2)).pos)
    assert segment_distances(p[None], ball, target)[0] >= 0.25


def test_position_for_pass_in_stop_keeps_clear_of_the_ball():
    w = world(ball=(1.5, 0.0), ours=[(1, 1.6, 0.2)], theirs=[(5, 3.0, 0.0)])
    t = build("position_for_pass {B rect -0.3 -0.3 0.3 0.3}")  # a region all round the ball
    p = np.array(t.step(ctx(w, game(Phase.STOP)), w.our_robot(1)).pos)
    assert np.linalg.norm(p - [1.5, 0.0]) >= 0.5 + R
    assert legal_for_field_robot(p)


def test_position_for_deflection_is_a_one_touch_spot_near_their_goal():
    w = world(ball=(3.0, 2.5), ours=[(1, 0.0, 0.0), (2, 3.0, 2.3)], theirs=[(8, 4.3, 0.0)])
    t = build("position_for_deflection")
    p = np.array(t.step(ctx(w), w.our_robot(1)).pos)
    assert t.choice.kind == "one_touch" and t.choice.score > 0.0
    assert p[0] > HL - FIELD_B.penalty_area_depth - 1.3
    assert legal_for_field_robot(p, margin=0.2)
    pass_dir = np.array([3.0, 2.5]) - p
    shot_dir = FIELD_B.their_goal_center - p
    c = math.degrees(
        math.acos(pass_dir @ shot_dir / np.linalg.norm(pass_dir) / np.linalg.norm(shot_dir))
    )
    assert c < 90.0


def test_position_for_rebound_waits_off_the_shot_line_in_front_of_their_area():
    ball = np.array([1.5, 0.0])
    w = world(ball=ball, ours=[(1, 0.0, 1.0)], theirs=[(8, 4.3, 0.0)])
    t = build("position_for_rebound")
    p = np.array(t.step(ctx(w), w.our_robot(1)).pos)
    assert legal_for_field_robot(p, margin=0.2)
    assert p[0] > HL - FIELD_B.penalty_area_depth - 1.0
    posts = FIELD_B.goal_posts(False)
    # Not inside the triangle ball-posts (it would block our own shot).
    assert abs(p[1]) > abs(posts[1][1]) * (p[0] - ball[0]) / (posts[1][0] - ball[0]) + R - 0.02


def test_position_for_loose_ball_waits_near_where_the_ball_goes_on_the_goal_side():
    w = world(ball=(0.0, 0.0), ball_vel=(1.0, 0.5), ours=[(1, -1.0, 0.0)])
    t = build("position_for_loose_ball")
    p = np.array(t.step(ctx(w), w.our_robot(1)).pos)
    future = np.array([1.0, 0.5]) / math.hypot(1.0, 0.5)
    future = future * (1.0 - 0.5 * 0.35)  # 1 s of rolling at 0.35 m/s^2 from 1.118 m/s
    ahead = future * math.hypot(1.0, 0.5)
    assert np.linalg.norm(p - ahead) == pytest.approx(0.8, abs=0.05)
    assert np.linalg.norm(p - FIELD_B.our_goal_center) < np.linalg.norm(
        ahead - FIELD_B.our_goal_center
    )
    # With a region the spot stays inside it.
    t = build("position_for_loose_ball {rect -2 -2 -1.5 2}")
    p = t.step(ctx(w), w.our_robot(1)).pos
    assert -2.0 <= p[0] <= -1.5


SUPPORT = [
    PASS,
    "position_for_pass {F rect 0 -0.9 0.7 0.9} one_touch",
    "position_for_pass",
    "position_for_deflection {FS rect 0.55 -0.4 0.8 0.1}",
    "position_for_rebound",
    "position_for_rebound {FS rect 0.4 -0.6 0.7 0}",
    "position_for_loose_ball",
]


@pytest.mark.parametrize("line", SUPPORT)
@pytest.mark.parametrize(
    "ball",
    [(-4.6, 0.0), (4.7, 0.2), (6.0, -4.0), (float("nan"), 1.0), (4.0, 0.0), (-1.0, -2.9)],
)
def test_support_targets_are_legal_and_finite_for_odd_balls(line, ball):
    w = world(ball=ball, ours=[(0, -4.2, 0.0), (1, 0.0, 0.0)], theirs=[(8, 4.2, 0.0)])
    for g in (game(), game(Phase.STOP), game(Phase.KICKOFF_PREPARE, ours=False)):
        t = build(line)
        c = ctx(w, g)
        it = t.step(c, w.our_robot(1))
        assert legal_for_field_robot(it.pos), (line, ball, it.pos)
        assert math.isfinite(it.heading)
        assert math.isfinite(t.estimated_time(c, w.our_robot(1)))
        assert np.all(np.isfinite(t.target(c)))
