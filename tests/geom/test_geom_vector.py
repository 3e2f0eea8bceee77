"""The 2D vector helpers, single vectors and (..., 2) arrays alike."""

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from smallsize.geom import cross, dist, dot, norm, perp, rotate, unit, vec

coord = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False)


def test_basics():
    v = vec(3.0, 4.0)
    assert v.dtype == np.float64 and v.shape == (2,)
    assert norm(v) == 5.0
    np.testing.assert_allclose(unit(v), [0.6, 0.8])
    np.testing.assert_allclose(perp(v), [-4.0, 3.0])
    assert dot(v, vec(1.0, 0.0)) == 3.0
    assert cross(vec(1.0, 0.0), vec(0.0, 1.0)) == 1.0  # counter-clockwise is positive
    assert dist(vec(1.0, 1.0), vec(4.0, 5.0)) == 5.0


def test_unit_of_zero_is_zero():
    np.testing.assert_array_equal(unit(vec(0.0, 0.0)), [0.0, 0.0])
    np.testing.assert_array_equal(unit(np.array([[0.0, 0.0], [0.0, 2.0]])), [[0, 0], [0, 1]])


def test_rotate_quarter_turn():
    np.testing.assert_allclose(rotate(vec(1.0, 0.0), math.pi / 2), [0.0, 1.0], atol=1e-15)


def test_vectorized_shapes():
    pts = np.arange(24, dtype=float).reshape(3, 4, 2)
    assert norm(pts).shape == (3, 4)
    assert unit(pts).shape == (3, 4, 2)
    assert rotate(pts, 0.3).shape == (3, 4, 2)
    assert rotate(vec(1.0, 0.0), np.array([0.0, math.pi])).shape == (2, 2)
    assert dot(pts, vec(1.0, 0.0)).shape == (3, 4)
    assert dist(pts, vec(0.0, 0.0)).shape == (3, 4)


@given(coord, coord, st.floats(min_value=-10, max_value=10))
def test_rotation_keeps_length_and_turns_by_angle(x, y, a):
    v = vec(x, y)
    r = rotate(v, a)
    assert math.isclose(norm(r), norm(v), rel_tol=1e-9, abs_tol=1e-9)
    # cross(v, r) = |v|^2 sin(a), dot(v, r) = |v|^2 cos(a)
    n2 = float(dot(v, v))
    assert math.isclose(cross(v, r), n2 * math.sin(a), abs_tol=1e-6 * max(n2, 1.0))
    assert math.isclose(dot(v, r), n2 * math.cos(a), abs_tol=1e-6 * max(n2, 1.0))


@given(coord, coord)
def test_perp_is_orthogonal(x, y):
    v = vec(x, y)
    assert dot(v, perp(v)) == 0.0
    assert math.isclose(norm(perp(v)), norm(v))
