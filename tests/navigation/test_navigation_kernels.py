"""The compiled navigation kernels against the NumPy implementations they replaced.

The references below are the vectorized NumPy code the planner and the safety search ran before
the hot loops were compiled with numba; the kernels must give the same answers on random cases
(up to rounding, and with the same decisions at exact ties on a grid of exact binary fractions).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from nav_reference import (
    PlannerRef,
    nearest_free_ref,
    next_angular_velocity_ref,
    next_velocity_ref,
    points_free_ref,
    ray_cast_ref,
    safety_search_ref,
)
from nav_reference import _duration as ref_duration
from nav_reference import _phases as ref_phases

from smallsize.navigation import (
    ERRTParams,
    ObstacleSet,
    Planner,
    SafetyParams,
    StaticObstacles,
    WaypointCache,
    motion,
    next_angular_velocity,
    next_velocity,
    safety_search,
)
from smallsize.navigation.errt import plain_rrt_params


def _world(rng, grid: bool):
    """Random discs, boxes (axis-aligned on a grid of quarters: exact ties) and half-planes."""
    nc, nb, nh = rng.integers(0, 7), rng.integers(0, 4), rng.integers(0, 5)
    if grid:
        q = lambda n, lo, hi: rng.integers(lo * 4, hi * 4 + 1, n) / 4.0  # noqa: E731
        circles = np.column_stack([q(nc, -2, 2), q(nc, -2, 2), q(nc, 0.25, 1)])
        ang = rng.integers(0, 4, nb) * (np.pi / 2)
        u = np.column_stack([np.round(np.cos(ang)), np.round(np.sin(ang))])
        boxes = np.column_stack([q(nb, -2, 2), q(nb, -2, 2), u, q(nb, 0.25, 1), q(nb, 0.25, 1)])
        n = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])[rng.integers(0, 4, nh)]
        planes = np.column_stack([n, q(nh, 1, 3)])
    else:
        circles = np.column_stack(
            [rng.uniform(-2, 2, nc), rng.uniform(-2, 2, nc), rng.uniform(0.05, 1, nc)]
        )
        ang = rng.uniform(0, 2 * np.pi, nb)
        boxes = np.column_stack(
            [
                rng.uniform(-2, 2, nb),
                rng.uniform(-2, 2, nb),
                np.cos(ang),
                np.sin(ang),
                rng.uniform(0.05, 1, nb),
                rng.uniform(0.05, 1, nb),
            ]
        )
        ang = rng.uniform(0, 2 * np.pi, nh)
        planes = np.column_stack([np.cos(ang), np.sin(ang), rng.uniform(0.5, 3, nh)])
    return ObstacleSet(circles, boxes, planes, escape_cos=float(rng.choice([0.0, 0.4, 0.9])))


def _segments(rng, n, grid: bool):
    if grid:
        a = rng.integers(-12, 13, (n, 2)) / 4.0
        b = rng.integers(-12, 13, (n, 2)) / 4.0
        b[: n // 8] = a[: n // 8]  # zero-length rays (the navigator's "is the goal free")
    else:
        a = rng.uniform(-3, 3, (n, 2))
        b = a + rng.normal(0, 1.5, (n, 2)) * rng.choice([1e-6, 0.1, 1.0], (n, 1))
    return a, b


def _same(t, ref):
    # Free (>= 1) is one answer, however large; below that, the contact fraction.
    t, ref = np.minimum(t, 2.0), np.minimum(ref, 2.0)
    np.testing.assert_allclose(t, ref, rtol=1e-9, atol=1e-9)


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), grid=st.booleans())
def test_compiled_ray_cast_matches_the_numpy_reference(seed, grid):
    rng = np.random.default_rng(seed)
    obs = _world(rng, grid)
    a, b = _segments(rng, 64, grid)
    _same(obs.ray_cast(a, b), ray_cast_ref(obs, a, b))
    mask = rng.random((64, len(obs))) < 0.7
    _same(obs.ray_cast(a, b, mask), ray_cast_ref(obs, a, b, mask))
    # Rows of shared per-robot masks: the same as each segment's own mask row.
    robots = rng.random((3, len(obs))) < 0.7
    rows = rng.integers(0, 3, 64)
    _same(obs.ray_cast_rows(a, b, robots, rows), ray_cast_ref(obs, a, b, robots[rows]))


# ----- the safety search ---------------------------------------------------------------------


def _safety_case(seed):
    """Robots crowded into a small room (so the sequential search runs), with or without walls."""
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(1, 12)), int(rng.integers(0, 12))
    side = rng.uniform(1.0, 4.0)
    pos = rng.uniform(-side, side, (n, 2))
    vel = rng.uniform(-2.0, 2.0, (n, 2))
    desired = vel + rng.uniform(-0.1, 0.1, (n, 2))
    static = None
    if rng.random() < 0.7:
        boxes = np.array([[-0.3, 0.3, -0.3, 0.3], [side - 0.5, side + 0.2, -0.5, 0.5]])
        static = StaticObstacles((-side, side, -side, side), boxes[: rng.integers(0, 3)])
    args = (
        pos,
        vel,
        desired,
        np.full(n, 6.0),
        np.full(n, 6.0) * rng.uniform(0.5, 1.0),
        np.full(n, 2.5),
        np.full(n, 0.09),
        rng.permutation(n),
        rng.uniform(-side, side, (m, 2)),
        rng.uniform(-2.0, 2.0, (m, 2)),
        np.full(m, 0.09),
        static,
        1.0 / 60.0,
    )
    return args, SafetyParams(candidates=int(rng.integers(4, 64)))


def _run_both(seed):
    args, prm = _safety_case(seed)
    new = safety_search(*args, np.random.default_rng(seed), prm)
    ref = safety_search_ref(*args, np.random.default_rng(seed), prm)
    return new, ref


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_compiled_safety_search_matches_the_numpy_reference(seed):
    new, ref = _run_both(seed)
    np.testing.assert_array_equal(new.changed, ref.changed)
    np.testing.assert_array_equal(new.unsafe, ref.unsafe)
    np.testing.assert_allclose(new.commands, ref.commands, rtol=0, atol=1e-12)
    np.testing.assert_allclose(new.clearance, ref.clearance, rtol=1e-9, atol=1e-12)


def test_the_safety_cases_exercise_the_sequential_search():
    # Not a vacuous comparison: many of these cases replace commands, and some find none safe.
    runs = [_run_both(seed)[1] for seed in range(60)]
    assert sum(r.changed.any() for r in runs) >= 15
    assert sum(r.unsafe.any() for r in runs) >= 3


# ----- the ERRT planner ----------------------------------------------------------------------


def _planning_case(rng):
    """A field with random discs and boxes, a few robots (each with its own mask) and goals."""
    nc, nb = int(rng.integers(10, 30)), int(rng.integers(0, 4))
    circles = np.column_stack(
        [rng.uniform(-5, 5, nc), rng.uniform(-4, 4, nc), rng.uniform(0.2, 0.7, nc)]
    )
    ang = rng.uniform(0, 2 * np.pi, nb)
    boxes = np.column_stack(
        [
            rng.uniform(-5, 5, nb),
            rng.uniform(-4, 4, nb),
            np.cos(ang),
            np.sin(ang),
            rng.uniform(0.1, 1.0, nb),
            rng.uniform(0.1, 1.0, nb),
        ]
    )
    planes = np.array([[1, 0, 6.0], [-1, 0, 6.0], [0, 1, 4.5], [0, -1, 4.5]])
    obs = ObstacleSet(circles, boxes, planes, bounds=(-6.0, 6.0, -4.5, 4.5))
    n = int(rng.integers(1, 7))
    starts = rng.uniform([-5.5, -4], [5.5, 4], (n, 2))
    goals = rng.uniform([-5.5, -4], [5.5, 4], (n, 2))
    masks = rng.random((n, len(obs))) < 0.85
    return obs, starts, goals, masks


def _same_plans(new, ref):
    for a, b in zip(new, ref, strict=True):
        np.testing.assert_allclose(a.path, b.path, rtol=0, atol=1e-12)
        np.testing.assert_allclose(a.goal, b.goal, rtol=0, atol=1e-12)
        assert (a.reached, a.direct, a.goal_moved) == (b.reached, b.direct, b.goal_moved)
        assert (a.nodes, a.rounds) == (b.nodes, b.rounds)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), plain=st.booleans())
def test_compiled_planner_matches_the_numpy_reference_over_replanning(seed, plain):
    # Replanning frame after frame exercises the waypoint cache, the last solution's points and
    # its chain variants, as in a match.
    rng = np.random.default_rng(seed)
    obs, starts, goals, masks = _planning_case(rng)
    params = plain_rrt_params() if plain else ERRTParams()
    new, ref = Planner(params), PlannerRef(params)
    rng_n, rng_r = np.random.default_rng(seed), np.random.default_rng(seed)
    caches_n = [WaypointCache(params.cache_size) for _ in starts]
    caches_r = [WaypointCache(params.cache_size) for _ in starts]
    for _ in range(8):
        res_n = new.plan_many(starts, goals, obs, rng_n, caches_n, masks)
        res_r = ref.plan_many(starts, goals, obs, rng_r, caches_r, masks)
        _same_plans(res_n, res_r)
        for cn, cr in zip(caches_n, caches_r, strict=True):
            assert cn.count == cr.count
            np.testing.assert_array_equal(cn.points, cr.points)
            np.testing.assert_array_equal(cn.recent, cr.recent)
        assert rng_n.random() == rng_r.random()  # the same random numbers were drawn
        # Drive 0.15 m along each plan.
        for i, res in enumerate(res_n):
            if len(res.path) > 1:
                d = res.path[1] - starts[i]
                starts[i] = starts[i] + d * min(1.0, 0.15 / max(np.hypot(*d), 1e-9))


def test_the_planning_cases_grow_trees_and_reuse_last_solutions():
    # Not a vacuous comparison: the cases plan around obstacles, and later frames take the
    # last solution's chain or points.
    grown = reused = 0
    for seed in range(20):
        rng = np.random.default_rng(seed)
        obs, starts, goals, masks = _planning_case(rng)
        planner, caches = Planner(), [WaypointCache(64) for _ in starts]
        for frame in range(3):
            res = planner.plan_many(starts, goals, obs, rng, caches, masks)
            grown += sum(not r.direct and r.nodes > 1 for r in res)
            reused += frame > 0 and sum(not r.direct and r.nodes == 1 for r in res)
    assert grown >= 20 and reused >= 40


# ----- motion profiles -----------------------------------------------------------------------

_coord = st.floats(-6.0, 6.0, allow_nan=False)
_speed = st.floats(-3.0, 3.0, allow_nan=False)


@settings(max_examples=500, deadline=None)
@given(
    pos=st.tuples(_coord, _coord),
    vel=st.tuples(_speed, _speed),
    target=st.tuples(_coord, _coord),
    v_max=st.floats(0.05, 3.0),
    a_max=st.floats(0.5, 8.0),
)
def test_compiled_next_velocity_matches_the_python_reference(pos, vel, target, v_max, a_max):
    dt = 1.0 / 60.0
    new = next_velocity(pos, vel, target, v_max, a_max, dt)
    ref = next_velocity_ref(pos, vel, target, v_max, a_max, dt)
    np.testing.assert_allclose(new, ref, rtol=1e-12, atol=1e-12)


@settings(max_examples=500, deadline=None)
@given(
    x=st.floats(-6.0, 6.0) | st.just(0.0),
    v0=_speed | st.just(0.0),
    v_max=st.floats(0.05, 3.0),
    a=st.floats(0.5, 8.0),
)
def test_compiled_phases_match_the_python_reference(x, v0, v_max, a):
    x, v0 = (x, v0) if x > 0.0 or (x == 0.0 and v0 >= 0.0) else (-x, -v0)
    np.testing.assert_allclose(
        motion._phases(x, v0, v_max, a), ref_phases(x, v0, v_max, a), rtol=1e-12, atol=1e-12
    )
    assert motion._duration(x, v0, v_max, a) == pytest.approx(
        ref_duration(x, v0, v_max, a), rel=1e-12, abs=1e-12
    )


@settings(max_examples=500, deadline=None)
@given(
    heading=st.floats(-10.0, 10.0),
    omega=st.floats(-8.0, 8.0) | st.just(0.0),
    target=st.floats(-10.0, 10.0),
    w_max=st.floats(0.5, 8.0),
    alpha_max=st.floats(1.0, 60.0),
)
def test_compiled_angular_velocity_matches_the_python_reference(
    heading, omega, target, w_max, alpha_max
):
    args = (heading, omega, target, w_max, alpha_max, 1.0 / 60.0)
    new, ref = next_angular_velocity(*args), next_angular_velocity_ref(*args)
    assert new == pytest.approx(ref, rel=1e-12, abs=1e-12)


# ----- point queries -------------------------------------------------------------------------


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), grid=st.booleans())
def test_compiled_point_queries_match_the_numpy_reference(seed, grid):
    rng = np.random.default_rng(seed)
    obs = _world(rng, grid)
    p = rng.uniform(-3.5, 3.5, (32, 2))
    if grid:
        p = np.round(p * 4.0) / 4.0
    mask = rng.random((32, len(obs))) < 0.8
    np.testing.assert_array_equal(obs.points_free(p), points_free_ref(obs, p))
    np.testing.assert_array_equal(obs.points_free(p, mask), points_free_ref(obs, p, mask))
    for i in range(8):
        for m in (None, mask[i]):
            np.testing.assert_allclose(
                obs.nearest_free(p[i], m, 0.02),
                nearest_free_ref(obs, p[i], m, 0.02),
                rtol=0,
                atol=1e-9,
            )
