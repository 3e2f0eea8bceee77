"""Trapezoidal profiles: optimal timing, limits never exceeded, axes synchronized, next command."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from smallsize.navigation import next_angular_velocity, next_velocity, profile_1d, profile_2d

V, A = 2.5, 5.0


def test_rest_to_rest_triangle_and_trapezoid_times():
    # Short move: accelerate half way, brake half way: t = 2 sqrt(x / a).
    p = profile_1d(0.0, 0.0, 0.5, V, A)
    assert p.duration == pytest.approx(2 * math.sqrt(0.5 / A))
    # Long move: cruise at v_max: t = x / v + v / a.
    p = profile_1d(0.0, 0.0, 4.0, V, A)
    assert p.duration == pytest.approx(4.0 / V + V / A)
    assert p.state(p.duration / 2)[1] == pytest.approx(V)


def test_moving_away_first_stops_then_comes_back():
    p = profile_1d(0.0, -1.0, 1.0, V, A)
    # 0.2 s to stop 0.1 m behind, then rest to rest over 1.1 m.
    assert p.duration == pytest.approx(0.2 + 2 * math.sqrt(1.1 / A))


def test_too_fast_to_stop_overshoots_and_returns():
    p = profile_1d(0.0, 2.0, 0.1, V, A)  # needs 0.4 m to stop
    x_end, v_end = p.state(p.duration)
    assert x_end == pytest.approx(0.1) and v_end == pytest.approx(0.0, abs=1e-9)
    assert max(p.state(t)[0] for t in np.linspace(0, p.duration, 200)) == pytest.approx(
        0.4, abs=1e-3
    )


def test_faster_than_a_new_limit_brakes_down_to_it():
    p = profile_1d(0.0, 2.4, 5.0, 1.25, A)  # STOP's limit arrives while driving fast
    assert p.phases[0][1] == -A
    assert p.state(p.phases[0][0])[1] == pytest.approx(1.25)


@settings(max_examples=200, deadline=None)
@given(st.floats(-4, 4), st.floats(-3, 3), st.floats(0.2, 3.0), st.floats(0.5, 8.0))
def test_1d_profile_ends_at_rest_on_target_within_limits(x, v0, vmax, a):
    p = profile_1d(0.0, v0, x, vmax, a)
    xe, ve = p.state(p.duration + 1.0)
    assert xe == pytest.approx(x, abs=1e-6) and ve == pytest.approx(0.0, abs=1e-6)
    for dur, acc in p.phases:
        assert abs(acc) <= a + 1e-9 and dur >= 0.0
    speeds = [abs(p.state(t)[1]) for t in np.linspace(0, p.duration, 50)]
    assert max(speeds) <= max(vmax, abs(v0)) + 1e-9


@settings(max_examples=150, deadline=None)
@given(
    st.tuples(st.floats(-3, 3), st.floats(-3, 3)),
    st.tuples(st.floats(-1.7, 1.7), st.floats(-1.7, 1.7)),
)
def test_2d_profile_synchronizes_the_axes_within_the_limits(target, vel):
    p = profile_2d((0.0, 0.0), vel, target, V, A)
    (xe, ye), (vxe, vye) = p.state(p.duration + 1.0)
    assert (xe, ye) == pytest.approx(target, abs=1e-6)
    assert (vxe, vye) == pytest.approx((0.0, 0.0), abs=1e-6)
    # Both axes get cos/sin shares of the limits, so the combined acceleration stays within A.
    c, s = math.cos(p.alpha), math.sin(p.alpha)
    assert all(abs(acc) <= A * c + 1e-9 for _, acc in p.x.phases)
    assert all(abs(acc) <= A * s + 1e-9 for _, acc in p.y.phases)


def test_2d_profile_from_rest_arrives_on_both_axes_together():
    p = profile_2d((0.0, 0.0), (0.0, 0.0), (3.0, 1.0), V, A)
    assert p.x.duration == pytest.approx(p.y.duration, rel=1e-4)
    # Rest to rest with synchronized axes is a straight line.
    for t in np.linspace(0, p.duration, 20):
        (x, y), _ = p.state(t)
        assert y == pytest.approx(x / 3.0, abs=1e-6)


def test_next_velocity_is_the_profile_after_one_frame_and_respects_the_cap():
    dt = 1 / 60
    v = next_velocity((0.0, 0.0), (0.0, 0.0), (3.0, 0.0), V, A, dt)
    assert v == pytest.approx((A * dt, 0.0))
    # Cruising at the limit stays there; a lower limit (STOP) brakes at A down to it.
    assert next_velocity((0.0, 0.0), (2.5, 0.0), (6.0, 0.0), V, A, dt)[0] == pytest.approx(2.5)
    assert next_velocity((0.0, 0.0), (2.5, 0.0), (6.0, 0.0), 1.25, A, dt)[0] == pytest.approx(
        2.5 - A * dt
    )
    # Turning: never faster than the cap even while one axis brakes and the other speeds up.
    rng = np.random.default_rng(0)
    for _ in range(300):
        vel = tuple(rng.uniform(-0.9, 0.9, 2))
        cmd = next_velocity((0.0, 0.0), vel, tuple(rng.uniform(-3, 3, 2)), 1.25, A, dt)
        assert math.hypot(*cmd) <= 1.25 + 1e-9
    # At the target: rest.
    assert next_velocity((1.0, 1.0), (0.0, 0.0), (1.0, 1.0), V, A, dt) == (0.0, 0.0)


def test_heading_turns_the_short_way_round():
    dt = 1 / 60
    w = next_angular_velocity(3.0, 0.0, -3.0, 6.0, 30.0, dt)  # -3 is 0.28 rad ahead of +3
    assert w > 0.0
    assert next_angular_velocity(1.0, 0.0, 1.0, 6.0, 30.0, dt) == 0.0


def test_following_commands_reaches_the_target_and_heading():
    """Integrate the commands as a perfect robot would: it arrives, at rest, facing the goal."""
    dt = 1 / 60
    pos, vel, h, w = np.zeros(2), np.zeros(2), 0.0, 0.0
    for _ in range(240):
        cmd = np.array(next_velocity(tuple(pos), tuple(vel), (2.0, -1.0), V, A, dt))
        assert np.hypot(*(cmd - vel)) <= A * dt + 1e-9  # within one frame's acceleration
        pos, vel = pos + 0.5 * (vel + cmd) * dt, cmd
        w_new = next_angular_velocity(h, w, 2.0, 6.0, 30.0, dt)
        h, w = h + 0.5 * (w + w_new) * dt, w_new
    assert pos == pytest.approx((2.0, -1.0), abs=1e-3)
    assert np.hypot(*vel) < 1e-3
    assert h == pytest.approx(2.0, abs=1e-3)
