import math

import numpy as np
import pytest

from smallsize.evaluation.free_angle import aim_point, free_angle, free_angle_widths

GOAL = ((6.0, -0.9), (6.0, 0.9))


def test_open_goal_gives_the_whole_mouth_centred_on_the_goal():
    fa = free_angle((3.0, 0.0), *GOAL, np.zeros((0, 2)))
    assert fa.width == pytest.approx(2 * math.atan(0.9 / 3.0))
    assert fa.center == pytest.approx(0.0, abs=1e-12)


def test_goalie_in_the_middle_leaves_the_wider_side():
    fa = free_angle((3.0, 0.0), *GOAL, [(5.8, 0.2)])
    # The goalie sits left of centre: the right part (negative y) is the widest gap.
    target = aim_point((3.0, 0.0), fa.center, *GOAL)
    assert target[0] == pytest.approx(6.0) and target[1] < 0
    assert 0 < fa.width < 2 * math.atan(0.9 / 3.0) / 2 + 0.1


def test_blocked_goal_and_points_behind_the_goal_line():
    wall = [(5.5, y) for y in np.arange(-1.0, 1.01, 0.15)]  # overlapping robots
    assert free_angle((3.0, 0.0), *GOAL, wall).width == 0.0
    assert free_angle((6.5, 0.0), *GOAL, [], facing=(-1, 0)).width == 0.0
    assert free_angle((5.5, 0.0), *GOAL, [], facing=(-1, 0)).width > 2.0


def test_obstacles_behind_the_shooter_do_not_block():
    a = free_angle((3.0, 0.0), *GOAL, [(2.5, 0.0)])
    b = free_angle((3.0, 0.0), *GOAL, [])
    assert a.width == pytest.approx(b.width)


def test_vectorized_matches_single_calls():
    rng = np.random.default_rng(0)
    pts = rng.uniform((-5, -4), (5.5, 4), (200, 2))
    obs = rng.uniform((-5, -4), (6, 4), (10, 2))
    many = free_angle_widths(pts, *GOAL, obs)
    for p, (lo, hi) in zip(pts, many, strict=True):
        fa = free_angle(p, *GOAL, obs)
        assert (fa.lo, fa.hi) == pytest.approx((lo, hi))
