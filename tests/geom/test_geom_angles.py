"""Angle normalization: every heading the team compares lives in (-pi, pi]."""

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from smallsize.geom import angle_diff, angle_of, normalize_angle
from smallsize.geom.angles import wrap_angle

finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False)


@given(finite)
def test_result_is_in_half_open_range(a):
    r = normalize_angle(a)
    assert isinstance(r, float)
    assert -math.pi < r <= math.pi


@given(finite)
def test_idempotent(a):
    r = normalize_angle(a)
    assert normalize_angle(r) == r


@given(st.floats(min_value=-100, max_value=100, allow_nan=False))
def test_same_direction_as_input(a):
    r = normalize_angle(a)
    assert math.isclose(math.cos(r), math.cos(a), abs_tol=1e-9)
    assert math.isclose(math.sin(r), math.sin(a), abs_tol=1e-9)


def test_pi_and_minus_pi_both_map_to_pi():
    assert normalize_angle(math.pi) == math.pi
    assert normalize_angle(-math.pi) == math.pi
    assert normalize_angle(3 * math.pi) == math.pi
    assert normalize_angle(-3 * math.pi) == math.pi
    assert normalize_angle(0.0) == 0.0
    # A tiny negative angle must not wrap to -pi through np.mod rounding.
    assert normalize_angle(-1e-300) == -1e-300


def test_arrays_elementwise():
    a = np.array([0.0, math.pi, -math.pi, 2 * math.pi + 0.5, -2 * math.pi - 0.5, 7.0])
    r = normalize_angle(a)
    assert isinstance(r, np.ndarray) and r.shape == a.shape
    np.testing.assert_allclose(r, [0.0, math.pi, math.pi, 0.5, -0.5, 7.0 - 2 * math.pi])
    assert normalize_angle(np.zeros((2, 3))).shape == (2, 3)


def test_nan_stays_nan():
    assert math.isnan(normalize_angle(float("nan")))


@given(
    st.floats(min_value=-100, max_value=100, allow_nan=False),
    st.floats(min_value=-100, max_value=100, allow_nan=False),
)
def test_angle_diff_is_the_short_way_round(a, b):
    d = angle_diff(a, b)
    assert -math.pi < d <= math.pi
    assert math.isclose(math.cos(d), math.cos(a - b), abs_tol=1e-9)
    assert math.isclose(math.sin(d), math.sin(a - b), abs_tol=1e-9)


def test_angle_diff_examples():
    assert math.isclose(angle_diff(math.radians(170), math.radians(-170)), math.radians(-20))
    assert math.isclose(angle_diff(math.radians(-170), math.radians(170)), math.radians(20))
    np.testing.assert_allclose(
        angle_diff(np.array([0.1, 3.0]), np.array([-0.1, -3.0])), [0.2, 6.0 - 2 * math.pi]
    )


def test_angle_of():
    assert angle_of([1.0, 0.0]) == 0.0
    assert math.isclose(angle_of([0.0, 2.0]), math.pi / 2)
    assert angle_of([-1.0, 0.0]) == math.pi
    assert angle_of([-1.0, -0.0]) == math.pi  # atan2 says -pi here; the convention says pi
    np.testing.assert_allclose(
        angle_of(np.array([[1.0, 1.0], [0.0, -1.0]])), [math.pi / 4, -math.pi / 2]
    )


def test_wrap_angle_is_normalize_angle_bit_for_bit():
    rng = np.random.default_rng(0)
    values = list(rng.uniform(-50.0, 50.0, 2000)) + [
        math.pi,
        -math.pi,
        math.nextafter(math.pi, 4.0),
        math.nextafter(-math.pi, -4.0),
        3 * math.pi,
        -3 * math.pi,
        -1e-20,
        0.0,
        1e9,
    ]
    for v in values:
        assert wrap_angle(float(v)) == float(normalize_angle(float(v))), v
    assert math.isnan(wrap_angle(math.nan)) and math.isnan(wrap_angle(math.inf))
