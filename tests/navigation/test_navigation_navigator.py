"""The team call and the rule zones: obstacles per robot, commands, limits, annotations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from smallsize.geom import FieldGeometry
from smallsize.navigation import NavigationParams, NavigationRules, Navigator, NavTarget
from smallsize.world.state import BallState, RobotState, WorldState

R = 0.09
FIELD = FieldGeometry.division_b()


def _robot(rid, pos, heading=0.0, vel=(0.0, 0.0)):
    return RobotState(rid, np.array(pos, float), heading, np.array(vel, float), 0.0)


def _world(ours, theirs=(), ball=(0.0, 0.0), t=1.0):
    ball_state = BallState(np.array([*ball, 0.0215]), np.zeros(3))
    return WorldState(t, FIELD, ball_state, tuple(ours), tuple(theirs))


def _free(nav, world, target, rules, points):
    obs = nav.obstacles_for(world, target, rules)
    return obs.points_free(np.asarray(points, float))


# ----- rule zones ---------------------------------------------------------------------------


def test_stop_keeps_robots_half_a_metre_from_the_ball_and_off_their_defense_area():
    nav = Navigator(FIELD)
    world = _world([_robot(0, (-2.0, 0.0))], ball=(1.0, 0.5))
    tg = NavTarget(0, (0.0, 0.0))
    m = NavigationParams().ball_keepout_margin
    # Centre distance to the ball: 0.5 m + robot radius + margin is the edge of the zone.
    edge = 0.5 + R + m
    pts = [(1.0 + edge - 0.01, 0.5), (1.0 + edge + 0.01, 0.5)]
    assert _free(nav, world, tg, NavigationRules.stop(), pts).tolist() == [False, True]
    assert _free(nav, world, tg, NavigationRules(), pts).tolist() == [True, True]
    # Their defense area (x >= 3.5 in Division B) plus 0.2 m during STOP, with the zone margin
    # twice (the STOP line is judged at once after its grace).
    x_da = FIELD.their_defense_area.x_min
    m = 2 * NavigationParams().zone_margin
    pts = [(x_da - 0.2 - R - m + 0.01, 0.0), (x_da - 0.2 - R - m - 0.01, 0.0)]
    assert _free(nav, world, tg, NavigationRules.stop(), pts).tolist() == [False, True]
    assert _free(nav, world, tg, NavigationRules(), pts).tolist() == [True, True]


def test_our_defense_area_is_closed_to_all_but_the_goalie():
    nav = Navigator(FIELD)
    world = _world([_robot(0, (-2.0, 0.0))])
    inside = [(-4.0, 0.0)]
    assert not _free(nav, world, NavTarget(0, (0, 0)), None, inside)[0]
    assert _free(nav, world, NavTarget(0, (0, 0), is_goalie=True), None, inside)[0]
    assert _free(nav, world, NavTarget(0, (0, 0), allow_own_defense_area=True), None, inside)[0]
    assert not _free(nav, world, NavTarget(0, (0, 0)), None, [(4.0, 0.0)])[0]
    assert _free(nav, world, NavTarget(0, (0, 0), allow_their_defense_area=True), None, [(4.0, 0)])[
        0
    ]


def test_goals_and_the_field_boundary_are_obstacles():
    nav = Navigator(FIELD)
    world = _world([_robot(0, (-2.0, 0.0))])
    obs = nav.obstacles_for(world, NavTarget(0, (0, 0), is_goalie=True))
    hl, hw = FIELD.half_length, FIELD.half_width
    assert not obs.points_free([(-hl - 0.09, 0.0)])[0], "inside our goal"
    assert not obs.points_free([(0.0, hw + 0.25)])[0], "beyond the boundary"
    assert obs.points_free([(0.0, hw + 0.05)])[0], "just past the touch line is allowed"


def test_other_robots_block_and_moving_opponents_block_where_they_are_going():
    nav = Navigator(FIELD)
    world = _world(
        [_robot(0, (-2.0, 0.0)), _robot(1, (0.0, 1.0))],
        [_robot(5, (1.0, -1.0), vel=(0.0, 2.0))],
    )
    obs = nav.obstacles_for(world, NavTarget(0, (0, 0)))
    assert obs.points_free([(-2.0, 0.0)])[0], "a robot is no obstacle to itself"
    assert not obs.points_free([(0.0, 1.0)])[0], "a teammate is"
    ahead = -1.0 + 2.0 * NavigationParams().sweep_time_theirs  # where it will be
    assert not obs.points_free([(1.0, ahead - 0.05), (1.0, -0.7)]).any(), "its sweep blocks"
    assert obs.points_free([(1.0, ahead + 0.3)])[0]


def test_placement_kickoff_and_penalty_zones():
    nav = Navigator(FIELD)
    world = _world([_robot(0, (-2.0, 0.0)), _robot(1, (-1.0, 1.0))], ball=(1.0, 1.0))
    place = NavigationRules.their_placement((1.0, 1.0), (-1.0, -1.0))
    tg = NavTarget(0, (0, 0))
    assert not _free(nav, world, tg, place, [(0.0, 0.3)])[0], "near the ball-to-target segment"
    assert _free(nav, world, tg, place, [(0.0, -1.0)])[0]
    kick = NavigationRules.kickoff(ours=True, kicker=1)
    assert not _free(nav, world, tg, kick, [(0.5, 2.0)])[0], "their half"
    assert not _free(nav, world, tg, kick, [(-0.3, 0.0)])[0], "the centre circle"
    assert _free(nav, world, NavTarget(1, (0, 0)), kick, [(-0.3, 0.0)])[0], "our kicker may"
    pen = NavigationRules.penalty(FIELD, ours=True, kicker=1)
    mark_x = FIELD.penalty_mark(ours=False)[0]
    assert pen.penalty_line_x == pytest.approx(mark_x - 1.0)
    assert not _free(nav, world, tg, pen, [(mark_x - 0.95, 2.0)])[0]
    assert _free(nav, world, tg, pen, [(mark_x - 1.2, 2.0)])[0]
    theirs = NavigationRules.penalty(FIELD, ours=False)
    assert theirs.penalty_side == 1 and theirs.ball_keepout == 0.5
    keeper = NavTarget(0, (0, 0), is_goalie=True)
    assert _free(nav, world, keeper, theirs, [(-4.4, 0.0)])[0], "the keeper stays on its line"


def test_rules_reject_nonsense():
    with pytest.raises(ValueError):
        NavigationRules(speed_limit=0.0)
    with pytest.raises(ValueError):
        NavigationRules(penalty_side=0)
    with pytest.raises(ValueError):
        NavigationRules(placement=((0.0, 0.0), (float("nan"), 1.0)))
    with pytest.raises(ValueError):
        NavTarget(0, (float("nan"), 0.0))


# ----- the call -----------------------------------------------------------------------------


def test_commands_are_in_the_robot_frame():
    nav = Navigator(FIELD)
    # Facing +y, going to +x: the robot must drive to its right (negative "left").
    world = _world([_robot(0, (0.0, 0.0), heading=math.pi / 2)], ball=(0.0, 2.5))
    out = nav.step(world, [NavTarget(0, (1.0, 0.0))])
    (cmd,) = out.commands
    assert cmd.left < 0.0 and abs(cmd.forward) < 1e-9
    assert cmd.kick_speed == 0.0 and cmd.dribbler_rpm == 0.0


def test_speed_limit_heading_halt_and_missing_robots():
    nav = Navigator(FIELD)
    world = _world([_robot(0, (-2.0, 0.0), vel=(1.3, 0.0))], ball=(0.0, 2.5))
    out = nav.step(
        world, [NavTarget(0, (3.0, 0.0), heading=1.0), NavTarget(7, (0, 0))], NavigationRules.stop()
    )
    (cmd,) = out.commands
    assert math.hypot(cmd.forward, cmd.left) <= 1.5 - NavigationParams().speed_limit_margin + 1e-9
    assert cmd.angular > 0.0
    assert out.debug["skipped"] == [7]
    out = nav.step(world, [NavTarget(0, (3.0, 0.0))], NavigationRules.halted())
    assert (out.commands[0].forward, out.commands[0].left, out.commands[0].angular) == (0, 0, 0)


def test_paths_are_annotated_and_the_same_seed_gives_the_same_commands():
    def run(seed):
        nav = Navigator(FIELD, rng=np.random.default_rng(seed))
        world = _world(
            [_robot(0, (-3.0, 0.0)), _robot(1, (-3.0, 1.0))],
            [_robot(k, (0.0, -1.0 + 0.25 * k)) for k in range(9)],
            ball=(0.0, 2.5),
        )
        return nav.step(world, [NavTarget(0, (3.0, 0.0)), NavTarget(1, (-1.0, 1.0))])

    a, b = run(3), run(3)
    assert a.commands == b.commands
    assert len(a.paths[0]) >= 3, "the wall of opponents forces a detour"
    assert a.debug["planned"] == [0]
    entry = next(p for p in a.debug["paths"] if p["robot_id"] == 0)
    assert entry["points"][0] == [-3.0, 0.0] and entry["points"][-1] == [3.0, 0.0]


def test_a_robot_deep_behind_the_penalty_line_drives_out_around_the_ball():
    # Their penalty: everyone stays 1 m behind the ball on their kicker's side (+x). Our robot
    # starts 4 m on the wrong side, the ball's keep-out circle in its straight way out and an
    # opponent standing right across the line from it: it must still go, around the ball.
    rules = NavigationRules.penalty(FIELD, ours=False)
    ball = FIELD.penalty_mark(ours=True)
    line = rules.penalty_line_x + R
    nav = Navigator(FIELD, rng=np.random.default_rng(1))
    pos, vel = np.array([line - 4.0, 0.0]), np.zeros(2)
    opponent = _robot(5, (line + 0.15, 0.0), heading=math.pi)
    closest = math.inf
    for k in range(240):
        world = _world([_robot(1, pos, vel=vel)], [opponent], ball=ball, t=1.0 + k / 60.0)
        out = nav.step(world, [NavTarget(1, (line + 0.4, 0.5))], rules)
        (cmd,) = out.commands
        vel = np.array([cmd.forward, cmd.left])  # heading 0: the robot frame is the world's
        if k == 0:
            assert np.hypot(*vel) > 0.0 and math.dist(*out.paths[1][:2]) > 1.0
        pos = pos + vel / 60.0
        closest = min(closest, math.dist(pos, ball))
    assert pos[0] >= line, "behind the penalty line"
    assert closest >= rules.ball_keepout + R, "kept the ball's keep-out distance"


def test_a_target_inside_an_obstacle_is_reported_moved():
    nav = Navigator(FIELD)
    world = _world([_robot(0, (-2.0, 0.0))], [_robot(3, (1.0, 0.0))], ball=(0.0, 2.5))
    out = nav.step(world, [NavTarget(0, (1.05, 0.0))])
    goal = out.goals[0]
    assert 0 in out.debug["goals_moved"]
    assert math.dist(goal, (1.0, 0.0)) >= 2 * R + NavigationParams().robot_margin
