"""Obstacle queries: exact ray casts, point tests, leaving an obstacle, nearest free points."""

from __future__ import annotations

import numpy as np
import pytest

from smallsize.navigation import ObstacleSet, box_from_rect, stadium


def _random_world(rng):
    circles = np.column_stack(
        [rng.uniform(-3, 3, 6), rng.uniform(-3, 3, 6), rng.uniform(0.1, 0.6, 6)]
    )
    ang = rng.uniform(0, 2 * np.pi, 3)
    boxes = np.column_stack(
        [
            rng.uniform(-3, 3, 3),
            rng.uniform(-3, 3, 3),
            np.cos(ang),
            np.sin(ang),
            rng.uniform(0.1, 1, 3),
            rng.uniform(0.1, 1, 3),
        ]
    )
    planes = np.array([[1, 0, 3.5], [-1, 0, 3.5], [0, 1, 3.5], [0, -1, 3.5]], float)
    return ObstacleSet(circles, boxes, planes)


@pytest.mark.parametrize("seed", range(6))
def test_ray_cast_agrees_with_dense_point_sampling(seed):
    rng = np.random.default_rng(seed)
    obs = _random_world(rng)
    a = rng.uniform(-4, 4, (80, 2))
    a = a[obs.points_free(a)]
    b = rng.uniform(-4, 4, (len(a), 2))
    t = obs.ray_cast(a, b)
    s = np.linspace(0.0, 1.0, 1001)
    for i in range(len(a)):
        pts = a[i] + s[:, None] * (b[i] - a[i])
        free = obs.points_free(pts)
        if t[i] >= 1.0:
            assert free.all(), "a free segment has a blocked point"
        else:
            # Free up to the contact, and just past it inside something (grazes included).
            assert free[s < t[i] - 1e-6].all()
            length = np.hypot(*(b[i] - a[i]))
            just_in = a[i] + (t[i] + 1e-7 / length) * (b[i] - a[i])
            assert not obs.points_free(just_in[None])[0]


def test_segments_and_points_on_simple_shapes():
    obs = ObstacleSet(circles=[[0.0, 0.0, 1.0]], boxes=[box_from_rect(3, 4, -1, 1)])
    a = np.array([[-3.0, 0.0], [-3.0, 2.0], [2.0, 0.0]])
    b = np.array([[3.0, 0.0], [3.0, 2.0], [5.0, 0.0]])
    t = obs.ray_cast(a, b)
    assert t[0] == pytest.approx(2.0 / 6.0)  # meets the circle at x = -1
    assert t[1] >= 1.0
    assert t[2] == pytest.approx(1.0 / 3.0)  # meets the box at x = 3
    np.testing.assert_array_equal(obs.points_free([[0, 0], [0, 1.5], [3.5, 0]]), [0, 1, 0])
    assert obs.points_free([[1.0, 0.0]])[0], "the boundary counts as free"


def test_a_segment_may_leave_the_obstacle_it_starts_in():
    inside = np.array([[0.5, 0.0]])
    for obs in (
        ObstacleSet(circles=[[0, 0, 1.0]]),
        ObstacleSet(boxes=[box_from_rect(-1, 1, -1, 1)]),
    ):
        assert obs.ray_cast(inside, np.array([[3.0, 0.0]]))[0] >= 1.0  # straight out
        assert obs.ray_cast(inside, np.array([[3.0, 1.5]]))[0] >= 1.0  # out at 27 degrees
        assert obs.ray_cast(inside, np.array([[-3.0, 0.0]]))[0] == 0.0  # deeper in
        assert obs.ray_cast(inside, np.array([[0.5, 3.0]]))[0] == 0.0  # sideways: 90 degrees
    outside = ObstacleSet(halfplanes=[[1.0, 0.0, 1.0]])  # keep x <= 1
    assert outside.ray_cast(np.array([[2.0, 0]]), np.array([[-2.0, 0]]))[0] >= 1.0  # back in
    assert outside.ray_cast(np.array([[2.0, 0]]), np.array([[3.0, 0]]))[0] == 0.0
    assert outside.ray_cast(np.array([[0.0, 0]]), np.array([[3.0, 0]]))[0] == pytest.approx(1 / 3)


def test_leaving_one_obstacle_still_respects_the_others():
    obs = ObstacleSet(circles=[[0, 0, 1.0], [2.5, 0, 0.5]])
    t = obs.ray_cast(np.array([[0.5, 0.0]]), np.array([[4.0, 0.0]]))[0]
    assert t == pytest.approx((2.0 - 0.5) / 3.5)


def test_masks_switch_obstacles_off_per_segment():
    obs = ObstacleSet(circles=[[0, 0, 1.0], [5, 0, 1.0]])
    a = np.array([[-3.0, 0.0], [-3.0, 0.0]])
    b = np.array([[3.0, 0.0], [3.0, 0.0]])
    mask = np.array([[True, True], [False, True]])
    t = obs.ray_cast(a, b, mask)
    assert t[0] < 1.0 and t[1] >= 1.0
    assert obs.points_free(np.zeros((2, 2)), mask).tolist() == [False, True]


def test_stadium_covers_points_near_its_segment():
    discs, box = stadium((0.0, 0.0), (2.0, 1.0), 0.5)
    obs = ObstacleSet(discs, box)
    rng = np.random.default_rng(0)
    pts = rng.uniform(-1, 3, (2000, 2))
    d = np.array(
        [np.hypot(*(p - np.clip(p @ [2, 1] / 5, 0, 1) * np.array([2.0, 1.0]))) for p in pts]
    )
    free = obs.points_free(pts)
    assert not free[d < 0.499].any()
    assert free[d > 0.501].all()


def test_nearest_free_point():
    disc = ObstacleSet(circles=[[0.0, 0.0, 1.0]])
    np.testing.assert_allclose(disc.nearest_free([0.5, 0.0]), [1.0, 0.0], atol=1e-3)
    np.testing.assert_allclose(disc.nearest_free([2.0, 0.0]), [2.0, 0.0])  # already free
    p = disc.nearest_free([0.5, 0.0], clearance=0.02)
    assert np.hypot(*p) == pytest.approx(1.02)
    # Inside two overlapping discs: the projection on one is inside the other.
    pair = ObstacleSet(circles=[[0, 0, 1.0], [1.5, 0, 1.0]])
    q = pair.nearest_free([0.75, 0.05])
    assert pair.points_free(q[None])[0]
    assert np.hypot(*(q - [0.75, 0.05])) < 0.75
    # Outside a corner of the keep-in region: back inside both half-planes.
    corner = ObstacleSet(halfplanes=[[1, 0, 1.0], [0, 1, 1.0]])
    assert corner.points_free(corner.nearest_free([2.0, 3.0])[None])[0]
    # A box: out through the nearest face.
    box = ObstacleSet(boxes=[box_from_rect(-1, 1, -1, 1)])
    np.testing.assert_allclose(box.nearest_free([0.9, 0.2]), [1.0, 0.2], atol=1e-3)


def test_nearest_free_crosses_a_half_plane_far_away():
    # Keep x >= 3 (a penalty line): the point is 5 m on the wrong side, past the 3 m rings.
    line = [[-1.0, 0.0, -3.0]]
    plane = ObstacleSet(halfplanes=line)
    q = plane.nearest_free([-2.0, 0.5], clearance=0.02)
    assert plane.point_free(q)
    np.testing.assert_allclose(q, [3.0, 0.5], atol=0.03)
    # A robot stands right across: the way out slides along the line, just past its disc.
    blocked = ObstacleSet(circles=[[3.1, 0.5, 0.3]], halfplanes=line)
    q = blocked.nearest_free([-2.0, 0.5], clearance=0.02)
    assert blocked.point_free(q)
    assert q[0] == pytest.approx(3.02)
    assert abs(q[1] - 0.5) == pytest.approx(np.sqrt(0.32**2 - 0.08**2))
    # Discs in a row covering the whole line: the way out is past the row's end.
    wall = ObstacleSet(circles=[[3.0, y, 0.3] for y in np.arange(-1.0, 2.01, 0.4)], halfplanes=line)
    q = wall.nearest_free([-2.0, 0.5])
    assert wall.point_free(q) and q[0] >= 3.0 and abs(q[1] - 0.5) > 1.5


def test_nearest_free_rings_reach_beyond_3_m():
    # Inside two overlapping discs, every projection inside the other and the 3 m rings too.
    pair = ObstacleSet(circles=[[-1.0, 0.0, 4.0], [1.0, 0.0, 4.0]])
    p = np.array([0.0, 0.1])
    q = pair.nearest_free(p)
    assert pair.point_free(q)
    assert np.hypot(*(q - p)) < 4.5  # the nearest free point is (0, 3.87), 3.77 m away


def test_subset_and_labels():
    obs = ObstacleSet(
        circles=[[0, 0, 1.0], [3, 0, 1.0]],
        halfplanes=[[1, 0, 5.0]],
        labels=("robot 1", "robot 2", "field"),
    )
    assert obs.containing([0.2, 0.0]) == ["robot 1"]
    sub = obs.subset(np.array([False, True, True]))
    assert len(sub) == 2 and sub.labels == ("robot 2", "field")
    assert sub.points_free([[0.0, 0.0]])[0]
