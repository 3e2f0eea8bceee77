"""Load navigation's compiled kernels before the first frame needs them.

The planner, the safety search, the motion profiles and the obstacle queries run numba kernels
(cache=True). The first call of each in a process loads it from the cache (a few to tens of ms
each, about 1 s for all of them) or, without a cache, compiles it (about 20 s in all). `warm_up()`
makes those first calls on a tiny scene with the argument types the navigator uses, so that a
match (or a benchmark) pays this before kick-off instead of in the middle of a frame.
"""

from __future__ import annotations

import time

import numpy as np

from smallsize.navigation.errt import Planner, WaypointCache
from smallsize.navigation.motion import next_angular_velocity, next_velocity, profile_2d
from smallsize.navigation.obstacles import ObstacleSet, box_from_rect
from smallsize.navigation.safety import StaticObstacles, safety_search

__all__ = ["warm_up"]

_done = False  # warm_up(once=True) has run in this process


def warm_up(once: bool = False) -> float:
    """Call every compiled navigation kernel once; returns the seconds it took.

    once: do nothing (and return 0) if it has already run in this process (what `Navigator`
    does when it is built).
    """
    global _done
    if once and _done:
        return 0.0
    _done = True
    t0 = time.perf_counter()
    rng = np.random.default_rng(0)
    # A wall of discs with gaps at the ends, a box and the field's half-planes.
    ys = np.linspace(-1.5, 1.5, 9)
    obs = ObstacleSet(
        np.column_stack([np.zeros(9), ys, np.full(9, 0.25)]),
        np.array([box_from_rect(2.0, 2.5, -0.5, 0.5)]),
        np.array([[1.0, 0.0, 4.0], [-1.0, 0.0, 4.0], [0.0, 1.0, 3.0], [0.0, -1.0, 3.0]]),
        bounds=(-4.0, 4.0, -3.0, 3.0),
    )
    pts = np.array([[0.0, 0.0], [2.2, 0.1], [5.0, 0.0], [-2.0, 0.0]])
    mask = np.ones((len(pts), len(obs)), dtype=bool)
    obs.ray_cast(pts, pts[::-1].copy(), mask)
    obs.points_free(pts, mask)
    for p in pts:
        obs.nearest_free(p, mask[0], 0.02)
        obs.nearest_free(p)
    # Blocked straight lines: tree rounds, smoothing, the cache and the next frame's reuse.
    planner = Planner()
    caches = [WaypointCache(planner.params.cache_size) for _ in range(2)]
    starts, goals = np.array([[-2.0, 0.3], [-2.0, -0.2]]), np.array([[3.0, 0.2], [3.0, -0.3]])
    for _ in range(3):
        planner.plan_many(starts, goals, obs, rng, caches, mask[:2])
    # Two robots driving at each other: the sequential search and its candidates.
    safety_search(
        np.array([[0.0, 0.0], [0.4, 0.0]]),
        np.array([[1.5, 0.0], [-1.5, 0.0]]),
        np.array([[1.6, 0.0], [-1.6, 0.0]]),
        np.full(2, 6.0),
        np.full(2, 6.0),
        np.full(2, 2.5),
        np.full(2, 0.09),
        np.array([0, 1]),
        np.array([[0.2, 0.3]]),
        np.array([[0.0, -1.0]]),
        np.full(1, 0.09),
        StaticObstacles((-4.0, 4.0, -3.0, 3.0), np.array([[2.0, 2.5, -0.5, 0.5]])),
        1.0 / 60.0,
        rng,
    )
    next_velocity((0.0, 0.0), (0.5, 0.2), (1.0, 2.0), 2.5, 5.0, 1.0 / 60.0)
    next_angular_velocity(0.0, 1.0, 2.0, 6.0, 30.0, 1.0 / 60.0)
    profile_2d((0.0, 0.0), (0.5, 0.2), (1.0, 2.0), 2.5, 5.0)
    return time.perf_counter() - t0
