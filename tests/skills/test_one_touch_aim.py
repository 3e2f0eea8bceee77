"""One-touch aiming: the paper's redirect model and its inversion by bisection."""

import math
from dataclasses import replace

import numpy as np
import pytest

from smallsize.skills.one_touch_aim import (
    OneTouchParams,
    aim_error,
    header_params,
    kick_for_speed,
    redirect_velocity,
    solve_heading,
)


def test_model_matches_a_hand_computed_redirect():
    # Heading 0: Rh = (1, 0), Rp = (0, 1); v0 = (-2, 1), k = 3.
    # beta (Rp.v0) Rp = (0, 0.1); gamma (v0 - 2 (v0.Rh) Rh) = 0.5 (2, 1); k Rh = (3, 0).
    v1 = redirect_velocity((-2.0, 1.0), 0.0, 3.0, OneTouchParams(beta=0.1, gamma=0.5))
    assert v1 == pytest.approx([4.0, 0.6])


def test_error_is_the_cross_product_with_the_target_not_the_dot_product():
    # v1 = (4, 0.6) points slightly left of +x: a target along +x lies clockwise of it.
    e = aim_error((-2.0, 1.0), 0.0, 3.0, (1.0, 0.0))
    assert e == pytest.approx(-0.6)
    # A target along v1 itself gives zero error although v1 . g is large.
    assert aim_error((-2.0, 1.0), 0.0, 3.0, (4.0, 0.6)) == pytest.approx(0.0, abs=1e-12)


def _brute_force(v0, g, k, p: OneTouchParams) -> float:
    a = np.linspace(-math.pi, math.pi, 200_001)
    c, s = np.cos(a), np.sin(a)
    vp = -s * v0[0] + c * v0[1]
    vh = c * v0[0] + s * v0[1]
    x = p.beta * vp * -s + p.gamma * (v0[0] - 2 * vh * c) + k * c
    y = p.beta * vp * c + p.gamma * (v0[1] - 2 * vh * s) + k * s
    err = np.abs(np.angle(np.exp(1j * (np.arctan2(y, x) - math.atan2(g[1], g[0])))))
    err[vh >= 0] = np.inf  # the face must meet the ball
    return float(a[np.argmin(err)])


@pytest.mark.parametrize("seed", range(6))
def test_bisection_agrees_with_a_brute_force_search(seed):
    rng = np.random.default_rng(seed)
    p = OneTouchParams()
    for _ in range(15):
        incoming = rng.uniform(-math.pi, math.pi)
        v0 = rng.uniform(1.5, 4.5) * np.array([math.cos(incoming), math.sin(incoming)])
        # Pass-to-shot angle c between the way back to the passer and the shot: 20-90 deg.
        c = math.radians(rng.uniform(20, 90)) * rng.choice([-1, 1])
        shot = incoming + math.pi + c
        g = np.array([math.cos(shot), math.sin(shot)])
        k = rng.uniform(2.0, 6.0)
        sol = solve_heading(v0, g, k, p)
        assert sol.bracketed
        assert abs(math.remainder(sol.heading - _brute_force(v0, g, k, p), 2 * math.pi)) < 2e-3
        # The predicted ball goes along the target.
        assert abs(math.remainder(math.atan2(sol.v1[1], sol.v1[0]) - shot, 2 * math.pi)) < 1e-3


def test_heading_lies_between_the_incoming_ball_and_the_target():
    v0 = np.array([-3.0, 0.0])  # ball comes from +x
    g = np.array([0.0, 1.0])  # shoot along +y: 90 deg pass-to-shot
    sol = solve_heading(v0, g, 5.0)
    assert 0.0 < sol.heading < math.pi / 2


def test_header_is_pure_reflection_the_bisector():
    v0 = np.array([-2.0, 0.0])
    g = np.array([0.0, 1.0])
    sol = solve_heading(v0, g, 0.0, header_params())
    assert sol.heading == pytest.approx(math.pi / 4, abs=1e-3)
    assert header_params().beta == 0.0 and header_params().gamma == 1.0


def test_ball_at_rest_goes_where_the_robot_faces():
    assert solve_heading((0.0, 0.0), (0.0, 2.0), 4.0).heading == pytest.approx(math.pi / 2)


def test_an_impossible_redirect_is_reported_not_a_nan():
    # Straight on through the robot (pass-to-shot 180 deg) with no kick cannot work.
    sol = solve_heading((3.0, 0.0), (1.0, 0.0), 0.0)
    assert math.isfinite(sol.heading)
    assert not sol.bracketed


def test_bad_input_raises():
    with pytest.raises(ValueError):
        solve_heading((1.0, 0.0), (0.0, 0.0), 3.0)
    with pytest.raises(ValueError):
        solve_heading((math.nan, 0.0), (1.0, 0.0), 3.0)


def test_calibration_can_replace_the_coefficients():
    p = replace(OneTouchParams(), beta=0.2, gamma=0.6)
    v1 = redirect_velocity((-2.0, 1.0), 0.0, 3.0, p)
    assert v1 == pytest.approx([0.6 * 2 + 3.0, 0.2 + 0.6])


def test_kick_for_speed_reaches_the_wanted_outgoing_speed():
    k, sol = kick_for_speed((-2.5, 1.0), (1.0, 1.0), 5.0)
    assert sol.speed == pytest.approx(5.0, abs=0.05)
    assert 0.5 <= k <= 6.0
