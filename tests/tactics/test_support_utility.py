"""position_for_start, position_for_penalty, stand, stop, success/complete, the registry."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tactic_helpers import FIELD_B, R, build, call, ctx, game, legal_for_field_robot, world

from smallsize.tactics import registry
from smallsize.tactics._geometry import rule_zones
from smallsize.tactics.base import Status
from smallsize.world.game_state import Phase

HL, HW = FIELD_B.half_length, FIELD_B.half_width
MINE = [
    "goalie",
    "defend_point",
    "defend_line",
    "defend_lane",
    "block",
    "mark",
    "stand",
    "stop",
    "success",
    "complete",
    "position_for_start",
    "position_for_pass",
    "position_for_deflection",
    "position_for_rebound",
    "position_for_loose_ball",
    "position_for_penalty",
]


def test_every_tactic_of_this_part_is_registered_and_builds():
    assert registry.check_all(MINE) == []


# ----- position_for_start ---------------------------------------------------------------------


@pytest.mark.parametrize("target", ["{F -0.15 0.5}", "{0 0}", "{0.3 0.2}", "{2 -1}", "{-0.1 0}"])
@pytest.mark.parametrize("ours", [True, False])
def test_kickoff_spots_are_in_our_half_outside_the_circle(target, ours):
    w = world(ball=(0.0, 0.0), ours=[(1, -2.0, 0.0)])
    for phase in (Phase.KICKOFF_PREPARE, Phase.KICKOFF):
        p = np.array(
            build(f"position_for_start {target}")
            .step(ctx(w, game(phase, ours=ours)), w.our_robot(1))
            .pos
        )
        assert p[0] <= -R  # robot edge in our half
        assert np.linalg.norm(p) >= FIELD_B.center_circle_radius + R
        assert legal_for_field_robot(p)


def test_a_legal_target_is_kept_and_an_illegal_one_moved_the_least():
    w = world(ball=(0.0, 0.0), ours=[(1, -2.0, 0.0)])
    c = ctx(w, game(Phase.KICKOFF_PREPARE, ours=True))
    assert build("position_for_start {F -0.15 0.5}").step(c, w.our_robot(1)).pos == (
        pytest.approx(-0.675),
        pytest.approx(1.5),
    )
    p = np.array(build("position_for_start {0.5 1.5}").step(c, w.our_robot(1)).pos)
    assert p[1] == pytest.approx(1.5, abs=0.02) and -0.2 < p[0] <= -R


def test_stop_keeps_half_a_metre_from_the_ball_and_prepositions_for_the_next_restart():
    w = world(ball=(0.5, 0.3), ours=[(1, -2.0, 0.0)])
    p = np.array(
        build("position_for_start {B 0.2 0}").step(ctx(w, game(Phase.STOP)), w.our_robot(1)).pos
    )
    assert np.linalg.norm(p - [0.5, 0.3]) >= 0.5 + R
    # STOP before a kick-off: already in our half.
    g = game(Phase.STOP, next_phase=Phase.KICKOFF_PREPARE, next_ours=False)
    p = np.array(build("position_for_start {1 1}").step(ctx(w, g), w.our_robot(1)).pos)
    assert p[0] <= -R and np.linalg.norm(p) >= FIELD_B.center_circle_radius + R


def test_penalty_spots_are_a_metre_behind_the_ball():
    mark_ours = FIELD_B.penalty_mark(False)  # our kick, at their goal
    w = world(ball=mark_ours, ours=[(1, -2.0, 0.0)])
    p = (
        build("position_for_start {B -0.5 0.4}")
        .step(ctx(w, game(Phase.PENALTY_PREPARE, ours=True)), w.our_robot(1))
        .pos
    )
    assert p[0] <= mark_ours[0] - 1.0 - R
    mark_theirs = FIELD_B.penalty_mark(True)
    w = world(ball=mark_theirs, ours=[(1, -2.0, 0.0)])
    for target in ("{B 1.3 0.4}", "{B 0 0}", "{-3 0}"):
        p = (
            build(f"position_for_start {target}")
            .step(ctx(w, game(Phase.PENALTY, ours=False)), w.our_robot(1))
            .pos
        )
        assert p[0] >= mark_theirs[0] + 1.0 + R
        assert legal_for_field_robot(p)


def test_their_placement_keeps_off_the_ball_to_target_stadium():
    ball, tgt = np.array([1.0, 1.0]), np.array([-1.0, 1.0])
    w = world(ball=ball, ours=[(1, -2.0, 0.0)])
    g = game(Phase.BALL_PLACEMENT, ours=False, placement=tgt)
    p = np.array(build("position_for_start {0 1.2}").step(ctx(w, g), w.our_robot(1)).pos)
    d = (
        abs(p[1] - 1.0)
        if -1.0 <= p[0] <= 1.0
        else min(np.linalg.norm(p - ball), np.linalg.norm(p - tgt))
    )
    assert d >= 0.5 + R


def test_rule_zones_exempt_the_kicker_and_the_goalie():
    w = world(ball=(0.0, 0.0))
    c = ctx(w, game(Phase.KICKOFF_PREPARE, ours=True))
    assert len(rule_zones(c, kicker=True)) < len(rule_zones(c))
    assert len(rule_zones(c, goalie=True)) < len(rule_zones(c))


# ----- position_for_penalty -------------------------------------------------------------------


def test_our_penalty_kicker_lines_up_without_touching_and_succeeds_at_normal_start():
    mark = FIELD_B.penalty_mark(False)
    w = world(ball=mark, ours=[(1, 0.0, 1.0)])
    t = build("position_for_penalty")
    assert t.is_active
    it = t.step(ctx(w, game(Phase.PENALTY_PREPARE, ours=True)), w.our_robot(1))
    p = np.array(it.pos)
    assert p[0] < mark[0]  # behind the ball, facing their goal
    assert R + FIELD_B.ball_radius < np.linalg.norm(p - mark) < R + FIELD_B.ball_radius + 0.15
    assert abs(it.heading) < 0.05
    assert t.status is Status.IN_PROGRESS
    t.step(ctx(w, game(Phase.PENALTY, ours=True)), w.our_robot(1))
    assert t.status is Status.SUCCEEDED


def test_their_penalty_rebounder_waits_legally_behind_the_ball():
    mark = FIELD_B.penalty_mark(True)
    w = world(ball=mark, ours=[(1, -2.0, 0.0)])
    t = build("position_for_penalty")
    for phase in (Phase.PENALTY_PREPARE, Phase.PENALTY):
        p = t.step(ctx(w, game(phase, ours=False)), w.our_robot(1)).pos
        assert p[0] >= mark[0] + 1.0 + R
        assert abs(p[1] - mark[1]) < 0.5  # near the mark: first to the rebound
    assert t.status is Status.IN_PROGRESS


def test_their_penalty_rebound_side_stays_put_under_vision_noise():
    # The ball on the mark lies on y = 0: noise must not flip the rebound spot across the
    # kicker's line every frame. The side is the one the robot comes from, and is kept.
    mark = np.asarray(FIELD_B.penalty_mark(True))
    t = build("position_for_penalty")
    g = game(Phase.PENALTY_PREPARE, ours=False)
    sides = set()
    for k, noise in enumerate([0.002, -0.002, 0.003, -0.001, 0.0]):
        robot_y = 1.0 if k == 0 else -1.0  # later frames: the robot has moved across
        w = world(ball=(mark[0], mark[1] + noise), ours=[(1, -2.0, robot_y)])
        p = t.step(ctx(w, g), w.our_robot(1)).pos
        sides.add(np.sign(p[1] - mark[1]))
    assert sides == {1.0}
    # A ball put elsewhere (off the middle) chooses again, toward the middle of the field.
    w = world(ball=(mark[0], 1.0), ours=[(1, -2.0, 1.5)])
    assert t.step(ctx(w, g), w.our_robot(1)).pos[1] < 1.0


# ----- stand, stop, success, complete ---------------------------------------------------------


def test_stand_holds_where_it_started_facing_the_ball():
    t = build("stand")
    w = world(ball=(1.0, 1.0), ours=[(1, -1.0, 0.0)])
    assert t.step(ctx(w), w.our_robot(1)).pos == (-1.0, 0.0)
    w2 = world(ball=(1.0, 1.0), ours=[(1, -0.5, 0.3)])  # pushed away
    it = t.step(ctx(w2), w2.our_robot(1))
    assert it.pos == (-1.0, 0.0)
    assert it.heading == pytest.approx(math.atan2(1.0, 2.0))
    assert t.estimated_time(ctx(w2), w2.our_robot(1)) == 0.0
    # A spot inside our defense area is not held (non-goalie).
    t = build("stand")
    w3 = world(ball=(1.0, 1.0), ours=[(1, -4.2, 0.0)])
    assert legal_for_field_robot(t.step(ctx(w3), w3.our_robot(1)).pos)


def test_stop_targets_the_robot_itself():
    w = world(ball=(1.0, 1.0), ours=[(1, -1.0, 0.5, 1.0, 0.0)])
    t = build("stop")
    it = t.step(ctx(w), w.our_robot(1))
    assert it.pos == (-1.0, 0.5) and it.heading == 0.0 and it.kick_speed == 0.0
    w = world(ball=(1.0, 1.0), ours=[(1, -6.0, 4.0)])  # off the field: held on its edge
    assert legal_for_field_robot(t.step(ctx(w), w.our_robot(1)).pos)


@pytest.mark.parametrize(
    "name,status", [("success", Status.SUCCEEDED), ("complete", Status.COMPLETED)]
)
def test_outcomes_report_at_once(name, status):
    t = registry.build(call(name))
    assert t.is_active and t.status is status and t.name == name
    w = world(ours=[(1, 0.5, 0.5)])
    assert t.step(ctx(w), w.our_robot(1)).pos == (0.5, 0.5)
    assert t.status is status


def test_in_stop_even_our_penalty_kicker_keeps_the_ball_distance():
    mark = FIELD_B.penalty_mark(False)
    w = world(ball=mark, ours=[(1, 0.0, 1.0)])
    g = game(Phase.STOP, next_phase=Phase.PENALTY_PREPARE, next_ours=True)
    p = np.array(build("position_for_penalty").step(ctx(w, g), w.our_robot(1)).pos)
    assert np.linalg.norm(p - mark) >= 0.5 + R


def test_an_illegal_target_moves_to_the_robots_side_of_the_zone():
    ball = np.array([0.0, 0.0])
    w = world(ball=ball, ours=[(1, 0.0, 1.5), (2, 0.0, -1.5)])
    c = ctx(w, game(Phase.STOP))
    spots = [
        np.array(build("position_for_start {B 0.05 0}").step(c, w.our_robot(rid)).pos)
        for rid in (1, 2)
    ]
    for p in spots:
        assert np.linalg.norm(p - ball) >= 0.5 + R
    assert spots[0][1] > 0.0 > spots[1][1]  # each stays on its own side of the ball


def test_our_own_placement_keeps_our_other_robots_off_the_ball():
    w = world(ball=(1.0, 1.0), ours=[(1, 1.2, 1.1)])
    g = game(Phase.BALL_PLACEMENT, ours=True, placement=(0.0, 0.0))
    p = np.array(build("mark 1 ball").step(ctx(w, g), w.our_robot(1)).pos)
    assert np.linalg.norm(p - [1.0, 1.0]) >= 0.5 + R
