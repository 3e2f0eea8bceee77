"""ERRT: finds paths around obstacles, respects them, reuses its cache, handles bad starts/goals."""

from __future__ import annotations

import numpy as np
import pytest

from smallsize.geom import Circle
from smallsize.navigation import ERRTParams, ObstacleSet, Planner, WaypointCache, box_from_rect
from smallsize.navigation.errt import plain_rrt_params

FIELD = np.array([[1, 0, 6.0], [-1, 0, 6.0], [0, 1, 4.5], [0, -1, 4.5]], float)
BOUNDS = (-6.0, 6.0, -4.5, 4.5)


def _wall():
    """A wall of discs across x = 0 from y = -3 to 3, leaving gaps only at the ends."""
    ys = np.linspace(-3.0, 3.0, 21)
    return ObstacleSet(np.column_stack([np.zeros(21), ys, np.full(21, 0.25)]), None, FIELD, BOUNDS)


def _independently_free(path, circles, samples=400):
    """Every point of the path is outside every disc (checked with geom, not the planner)."""
    discs = [Circle((x, y), r) for x, y, r in circles]
    for a, b in zip(path[:-1], path[1:], strict=True):
        for s in np.linspace(0, 1, samples):
            p = a + s * (b - a)
            if any(c.distance(p) <= 0.0 and np.hypot(*(p - c.pc)) < c.radius - 1e-9 for c in discs):
                return False
    return True


@pytest.mark.parametrize("params", [ERRTParams(), plain_rrt_params()], ids=["errt", "plain"])
def test_finds_a_free_path_around_a_wall(params):
    obs = _wall()
    planner = Planner(params)
    res = planner.plan(np.array([-3.0, 0.0]), np.array([3.0, 0.0]), obs, np.random.default_rng(1))
    assert res.reached and not res.direct
    assert np.allclose(res.path[0], [-3, 0]) and np.allclose(res.path[-1], [3, 0])
    assert obs.segments_free(res.path[:-1], res.path[1:]).all()
    assert _independently_free(res.path, obs.circles)
    assert np.abs(res.path[:, 1]).max() > 3.0, "the way round is past the end of the wall"


def test_straight_line_when_free():
    obs = ObstacleSet(circles=[[0.0, 3.0, 0.3]], halfplanes=FIELD, bounds=BOUNDS)
    res = Planner().plan(np.array([-2.0, 0]), np.array([2.0, 0]), obs, np.random.default_rng(0))
    assert res.direct and len(res.path) == 2 and res.rounds == 0


def test_same_seed_same_plan():
    obs = _wall()
    plans = [
        Planner().plan(np.array([-3.0, 0.0]), np.array([3.0, 0.5]), obs, np.random.default_rng(7))
        for _ in range(2)
    ]
    np.testing.assert_array_equal(plans[0].path, plans[1].path)


def test_the_waypoint_cache_makes_replanning_quick_and_tightens_the_path():
    obs = _wall()
    planner = Planner()
    cache = WaypointCache(64)
    rng = np.random.default_rng(3)
    start, goal = np.array([-3.0, 0.0]), np.array([3.0, 0.0])
    first = planner.plan(start, goal, obs, rng, cache)
    assert cache.count > 0 and len(cache.recent) > 0
    lengths, rounds = [first.length], []
    for _ in range(15):
        res = planner.plan(start, goal, obs, rng, cache)
        lengths.append(res.length)
        rounds.append(res.rounds)
    assert max(rounds) == 1, "the last solution is found again in the first round"
    assert all(b <= a + 1e-9 for a, b in zip(lengths, lengths[1:], strict=False))
    # Round the wall's end disc the path cannot be shorter than 2 * hypot(3, 3.25) = 8.85 m;
    # the first plan is far from that, replanning converges close to it.
    assert lengths[-1] < min(9.1, lengths[0] - 0.2)


def test_errt_paths_are_shorter_than_plain_rrt_on_average():
    obs = _wall()
    rng = np.random.default_rng(5)
    errt, plain = Planner(), Planner(plain_rrt_params())
    cache = WaypointCache(64)
    e, q = [], []
    for _ in range(20):
        s, g = np.array([-3.0, 0.2]), np.array([3.0, -0.2])
        e.append(errt.plan(s, g, obs, rng, cache).length)
        q.append(plain.plan(s, g, obs, rng, None).length)
    assert np.mean(e) < np.mean(q)


def test_goal_inside_an_obstacle_moves_to_the_nearest_free_point():
    obs = ObstacleSet(circles=[[2.0, 0.0, 0.5]], halfplanes=FIELD, bounds=BOUNDS)
    res = Planner().plan(np.array([-2.0, 0.3]), np.array([2.1, 0.0]), obs, np.random.default_rng(0))
    assert res.goal_moved and res.reached
    assert np.hypot(*(res.goal - [2.0, 0.0])) == pytest.approx(0.5 + ERRTParams().goal_clearance)
    assert np.allclose(res.path[-1], res.goal)


def test_a_start_inside_an_obstacle_leaves_it():
    # The robot is inside a zone that also lies between it and the goal: it must leave outward
    # (the way in is blocked) and go around.
    obs = ObstacleSet(circles=[[0.0, 0.0, 1.0]], halfplanes=FIELD, bounds=BOUNDS)
    start, goal = np.array([-0.5, 0.0]), np.array([3.0, 0.0])
    res = Planner().plan(start, goal, obs, np.random.default_rng(2))
    assert res.reached
    first_leg = res.path[1] - res.path[0]
    assert first_leg @ (start - [0.0, 0.0]) > 0.0, "first leg heads out of the zone"
    # After leaving, the path never re-enters the zone.
    for a, b in zip(res.path[1:-1], res.path[2:], strict=True):
        assert obs.segments_free(a[None], b[None])[0]


def test_an_enclosed_goal_gives_a_partial_path_toward_it():
    ang = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    ring = np.column_stack([2 + 0.8 * np.cos(ang), 0.8 * np.sin(ang), np.full(16, 0.25)])
    obs = ObstacleSet(ring, None, FIELD, BOUNDS)
    res = Planner().plan(np.array([-3.0, 0]), np.array([2.0, 0.0]), obs, np.random.default_rng(0))
    assert not res.reached
    assert obs.segments_free(res.path[:-1], res.path[1:]).all()
    assert np.hypot(*(res.path[-1] - [2.0, 0.0])) < 1.6, "it gets as close as the ring allows"


def test_plan_many_plans_each_robot_in_its_own_world():
    # Two robots, one obstacle set: robot 0 must avoid the box, robot 1 is allowed through it.
    obs = ObstacleSet(boxes=[box_from_rect(-0.5, 0.5, -2.0, 2.0)], halfplanes=FIELD, bounds=BOUNDS)
    masks = np.array([[True, True, True, True, True], [False, True, True, True, True]])
    starts = np.array([[-2.0, 0.0], [-2.0, 1.0]])
    goals = np.array([[2.0, 0.0], [2.0, 1.0]])
    res = Planner().plan_many(starts, goals, obs, np.random.default_rng(0), [None, None], masks)
    assert res[0].reached and not res[0].direct
    assert obs.segments_free(res[0].path[:-1], res[0].path[1:]).all()
    assert res[1].direct
