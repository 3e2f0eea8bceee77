"""Segments, circles and rectangles."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from smallsize.geom import Circle, Rect, Segment, normalize_angle

coord = st.floats(min_value=-10, max_value=10, allow_nan=False)
point = st.tuples(coord, coord)


# ----- Segment -----


def test_segment_length_and_closest_point():
    s = Segment((0.0, 0.0), (2.0, 0.0))
    assert s.length == 2.0
    np.testing.assert_allclose(s.closest_point([1.0, 3.0]), [1.0, 0.0])
    np.testing.assert_allclose(s.closest_point([-1.0, 1.0]), [0.0, 0.0])  # clamped to an end
    np.testing.assert_allclose(s.closest_point([5.0, -1.0]), [2.0, 0.0])
    assert s.distance([1.0, -3.0]) == 3.0
    assert math.isclose(s.distance([3.0, 1.0]), math.sqrt(2))
    np.testing.assert_allclose(s.distance(np.array([[1.0, 1.0], [1.0, -2.0]])), [1.0, 2.0])


def test_segment_accepts_arrays_and_compares_by_value():
    assert Segment(np.array([0.0, 1.0]), [2, 3]) == Segment((0.0, 1.0), (2.0, 3.0))
    assert hash(Segment((0, 0), (1, 1))) == hash(Segment((0.0, 0.0), (1.0, 1.0)))
    with pytest.raises(ValueError):
        Segment((0.0, 0.0, 0.0), (1.0, 1.0))


def test_degenerate_segment_is_a_point():
    s = Segment((1.0, 1.0), (1.0, 1.0))
    assert s.length == 0.0
    assert s.distance([4.0, 5.0]) == 5.0
    assert s.intersects(Segment((0.0, 0.0), (2.0, 2.0)))
    assert not s.intersects(Segment((0.0, 0.0), (2.0, 0.0)))


def test_crossing_segments():
    a = Segment((0.0, 0.0), (2.0, 2.0))
    b = Segment((0.0, 2.0), (2.0, 0.0))
    assert a.intersects(b)
    np.testing.assert_allclose(a.intersection(b), [1.0, 1.0])


def test_touching_at_an_end_counts():
    a = Segment((0.0, 0.0), (1.0, 0.0))
    b = Segment((1.0, 0.0), (1.0, 5.0))
    np.testing.assert_allclose(a.intersection(b), [1.0, 0.0])


def test_disjoint_and_parallel_segments():
    a = Segment((0.0, 0.0), (1.0, 0.0))
    assert not a.intersects(Segment((2.0, -1.0), (2.0, 1.0)))  # would cross if longer
    assert not a.intersects(Segment((0.0, 1.0), (1.0, 1.0)))  # parallel, apart
    assert a.intersection(Segment((0.0, 1.0), (1.0, 1.0))) is None


def test_collinear_overlap():
    a = Segment((0.0, 0.0), (4.0, 0.0))
    np.testing.assert_allclose(a.intersection(Segment((6.0, 0.0), (2.0, 0.0))), [2.0, 0.0])
    assert not a.intersects(Segment((5.0, 0.0), (6.0, 0.0)))


@given(point, point, point, point)
def test_intersection_point_lies_on_both(p1, p2, q1, q2):
    a, b = Segment(p1, p2), Segment(q1, q2)
    x = a.intersection(b)
    assert a.intersects(b) == (x is not None) == b.intersects(a)
    if x is not None:
        assert a.distance(x) < 1e-5
        assert b.distance(x) < 1e-5


@given(point, point, point)
def test_closest_point_is_no_farther_than_the_ends(p1, p2, q):
    s = Segment(p1, p2)
    d = s.distance(q)
    assert d <= math.dist(q, p1) + 1e-9 and d <= math.dist(q, p2) + 1e-9


# ----- Circle -----


def test_circle_contains_and_distance():
    c = Circle((1.0, 0.0), 0.5)
    assert c.contains([1.0, 0.5])  # boundary included
    assert not c.contains([2.0, 0.0])
    assert c.contains([2.0, 0.0], margin=0.5)
    np.testing.assert_array_equal(c.contains(np.array([[1.0, 0.0], [3.0, 0.0]])), [True, False])
    assert c.distance([1.2, 0.0]) == 0.0
    assert math.isclose(c.distance([3.0, 0.0]), 1.5)
    with pytest.raises(ValueError):
        Circle((0.0, 0.0), -1.0)


def test_circle_segment_intersections():
    c = Circle((0.0, 0.0), 1.0)
    s = Segment((-2.0, 0.0), (2.0, 0.0))
    pts = c.segment_intersections(s)
    assert len(pts) == 2
    np.testing.assert_allclose(pts[0], [-1.0, 0.0])  # ordered from s.a
    np.testing.assert_allclose(pts[1], [1.0, 0.0])
    assert c.intersects_segment(s)
    inner = Segment((0.0, 0.0), (2.0, 0.0))
    assert len(c.segment_intersections(inner)) == 1
    inside = Segment((-0.1, 0.0), (0.1, 0.0))
    assert c.segment_intersections(inside) == [] and c.intersects_segment(inside)
    miss = Segment((-2.0, 1.5), (2.0, 1.5))
    assert c.segment_intersections(miss) == [] and not c.intersects_segment(miss)


def test_tangent_angles_from_a_point():
    c = Circle((2.0, 0.0), 1.0)
    lo, hi = c.tangent_angles([0.0, 0.0])
    assert math.isclose(lo, -math.pi / 6) and math.isclose(hi, math.pi / 6)
    assert math.isclose(c.subtended_half_angle([0.0, 0.0]), math.pi / 6)
    assert c.tangent_angles([2.0, 0.5]) is None  # inside
    assert c.subtended_half_angle([2.0, 0.5]) == math.pi
    # Behind the point the interval wraps through pi.
    lo, hi = Circle((-2.0, 0.0), 1.0).tangent_angles([0.0, 0.0])
    assert math.isclose(lo, 5 * math.pi / 6) and math.isclose(hi, -5 * math.pi / 6)


@given(point, st.floats(min_value=0.01, max_value=3), point)
def test_tangent_rays_touch_the_circle(center, r, p):
    c = Circle(center, r)
    angles = c.tangent_angles(p)
    if angles is None:
        assert c.contains(p)
        return
    for a in angles:
        far = np.asarray(p) + 50.0 * np.array([math.cos(a), math.sin(a)])
        assert math.isclose(Segment(p, far).distance(center), r, rel_tol=1e-6, abs_tol=1e-6)
    toward = math.atan2(center[1] - p[1], center[0] - p[0])
    assert math.isclose(
        normalize_angle(angles[1] - toward), c.subtended_half_angle(p), abs_tol=1e-9
    )


# ----- Rect -----


def test_rect_basics():
    r = Rect(-1.0, 3.0, -2.0, 2.0)
    assert r.width == 4.0 and r.height == 4.0
    np.testing.assert_allclose(r.center, [1.0, 0.0])
    assert r.corners.shape == (4, 2)
    assert r.expanded(0.5) == Rect(-1.5, 3.5, -2.5, 2.5)
    with pytest.raises(ValueError):
        Rect(1.0, 0.0, 0.0, 1.0)
    with pytest.raises(ValueError):
        r.expanded(-3.0)


def test_rect_contains_vectorized_with_margin():
    r = Rect(0.0, 1.0, 0.0, 1.0)
    pts = np.array([[0.5, 0.5], [1.0, 1.0], [1.05, 0.5], [-0.2, 0.5]])
    np.testing.assert_array_equal(r.contains(pts), [True, True, False, False])
    np.testing.assert_array_equal(r.contains(pts, margin=0.1), [True, True, True, False])
    np.testing.assert_array_equal(r.contains(pts, margin=-0.1), [True, False, False, False])
    assert r.contains(np.zeros((5, 7, 2))).shape == (5, 7)


def test_rect_distance():
    r = Rect(0.0, 1.0, 0.0, 1.0)
    assert r.distance([0.5, 0.5]) == 0.0
    assert r.distance([2.0, 0.5]) == 1.0
    assert math.isclose(r.distance([2.0, 2.0]), math.sqrt(2))
    np.testing.assert_allclose(r.distance(np.array([[0.5, -3.0], [0.2, 0.2]])), [3.0, 0.0])


def test_project_outside_moves_inside_points_to_the_nearest_side():
    r = Rect(0.0, 4.0, 0.0, 2.0)
    np.testing.assert_allclose(r.project_outside([0.5, 1.0]), [0.0, 1.0])
    np.testing.assert_allclose(r.project_outside([3.0, 1.8]), [3.0, 2.0])
    np.testing.assert_allclose(r.project_outside([5.0, 1.0]), [5.0, 1.0])  # outside: unchanged
    np.testing.assert_allclose(r.project_outside([3.0, 1.8], margin=0.1), [3.0, 2.1])
    # 4.05 is outside r but inside r grown by 0.1: pushed out to the grown boundary.
    pts = np.array([[4.05, 1.0], [2.0, 1.5]])
    np.testing.assert_allclose(r.project_outside(pts, margin=0.1), [[4.1, 1.0], [2.0, 2.1]])


@given(point, st.floats(min_value=0.0, max_value=1.0))
def test_projected_points_are_never_strictly_inside(p, margin):
    r = Rect(-1.0, 2.0, -0.5, 1.5)
    q = r.project_outside(p, margin)
    grown = r.expanded(margin)
    assert not (grown.x_min < q[0] < grown.x_max and grown.y_min < q[1] < grown.y_max)
    # It moves no farther than to the nearest side.
    gaps = [p[0] - grown.x_min, grown.x_max - p[0], p[1] - grown.y_min, grown.y_max - p[1]]
    if min(gaps) > 0:
        assert math.isclose(math.dist(p, q), min(gaps), abs_tol=1e-12)
    else:
        assert tuple(q) == p


def test_rect_segment_intersection():
    r = Rect(0.0, 1.0, 0.0, 1.0)
    assert r.intersects_segment(Segment((-1.0, 0.5), (2.0, 0.5)))
    assert r.intersects_segment(Segment((0.2, 0.2), (0.3, 0.3)))  # fully inside
    assert not r.intersects_segment(Segment((-1.0, 2.0), (2.0, 2.0)))
    assert not r.intersects_segment(Segment((1.5, -1.0), (3.0, 0.5)))
    assert r.intersects_segment(Segment((1.0, -1.0), (1.0, 3.0)))  # along a side
