"""Dynamic safety search: every robot can always brake to a stop without touching another."""

from __future__ import annotations

import math

import numpy as np
import pytest

from smallsize.navigation import SafetyParams, StaticObstacles, safety_search

DT = 1 / 60
R = 0.09


def _search(pos, vel, desired, others=((), ()), static=None, order=None, rng=0, keep_out=None):
    n = len(pos)
    opos, ovel = (np.asarray(o, float).reshape(-1, 2) for o in others)
    return safety_search(
        np.asarray(pos, float),
        np.asarray(vel, float),
        np.asarray(desired, float),
        np.full(n, 6.0),
        np.full(n, 6.0),
        np.full(n, 2.5),
        np.full(n, R),
        np.arange(n) if order is None else np.asarray(order),
        opos,
        ovel,
        np.full(len(opos), R),
        static,
        DT,
        np.random.default_rng(rng),
        None,
        keep_out,
    )


def _brake_path(p, v, c, b, horizon=1.0, h=1e-3):
    """Dense positions of the command-then-brake trajectory (independent of the module)."""
    p, v, c = (np.asarray(x, float) for x in (p, v, c))
    sp = np.hypot(*c)
    u = c / max(sp, 1e-12)
    out = []
    for t in np.arange(0.0, horizon, h):
        t1, tau = min(t, DT), min(max(t - DT, 0.0), sp / b)
        out.append(p + v * t1 + 0.5 * (c - v) / DT * t1 * t1 + c * tau - 0.5 * b * u * tau * tau)
    return np.array(out)


def test_safe_commands_pass_unchanged():
    res = _search([[0, 0], [3, 0]], [[1, 0], [-1, 0]], [[1.1, 0], [-1.1, 0]])
    assert not res.changed.any()
    np.testing.assert_allclose(res.commands, [[1.1, 0], [-1.1, 0]])


def test_head_on_robots_get_commands_that_let_them_stop_apart():
    # Both braking at once need 2 * 0.37 m plus 0.21 m; going on they would need 0.99 m.
    pos, vel = [[0.0, 0.0], [0.98, 0.0]], [[2.0, 0.0], [-2.0, 0.0]]
    res = _search(pos, vel, [[2.1, 0.0], [-2.1, 0.0]])
    assert res.changed.all() and not res.unsafe.any()
    b = 6.0 * SafetyParams().brake_fraction
    a = _brake_path(pos[0], vel[0], res.commands[0], b)
    c = _brake_path(pos[1], vel[1], res.commands[1], b)
    assert np.hypot(*(a - c).T).min() >= 2 * R + SafetyParams().margin - 2e-3


def test_the_higher_priority_robot_keeps_its_command():
    # Robot 1 crosses robot 0's way: whichever goes first keeps its command, the other yields.
    pos = [[0.0, 0.0], [0.6, -0.5]]
    vel = [[2.0, 0.0], [0.0, 2.0]]
    desired = [[2.1, 0.0], [0.0, 2.1]]
    res = _search(pos, vel, desired, order=[1, 0])
    np.testing.assert_allclose(res.commands[1], desired[1])
    assert res.changed[0] and not res.unsafe.any()
    res = _search(pos, vel, desired, order=[0, 1])
    assert res.changed[1] and not res.unsafe.any()


def test_an_opponent_at_constant_velocity_is_avoided_until_we_stop():
    # An opponent crossing just ahead: our robot must not run into where it is going.
    res = _search([[0.0, 0.0]], [[2.0, 0.0]], [[2.1, 0.0]], others=([[0.6, -0.6]], [[0.0, 2.0]]))
    assert res.changed[0] and not res.unsafe[0]
    # An opponent driving away is no reason to change anything.
    res = _search([[0.0, 0.0]], [[2.0, 0.0]], [[2.1, 0.0]], others=([[1.0, 0.0]], [[2.5, 0.0]]))
    assert not res.changed[0]


def test_walls_must_not_be_reached_before_stopping():
    static = StaticObstacles((-1.0, 1.0, -1.0, 1.0))
    # Going on, the robot would stop at 1.04 m, past the wall; braking now it stops at 0.97 m.
    res = _search([[0.6, 0.0]], [[2.0, 0.0]], [[2.1, 0.0]], static=static)
    assert res.changed[0] and not res.unsafe[0]
    path = _brake_path([0.6, 0.0], [2.0, 0.0], res.commands[0], 6.0 * 0.9)
    assert path[:, 0].max() <= 1.0 + 2e-3


@pytest.mark.parametrize("seed", range(3))
def test_robots_following_the_search_never_touch(seed):
    """Eight robots driven toward random points through each other, following the commands
    exactly (ramp within the frame, as the search assumes): no two ever touch."""
    rng = np.random.default_rng(seed)
    n = 8
    ang = np.linspace(0, 2 * np.pi, n, endpoint=False)
    pos = np.column_stack([1.6 * np.cos(ang), 1.6 * np.sin(ang)])
    vel = np.zeros((n, 2))
    goals = -pos + rng.normal(0, 0.2, (n, 2))
    closest = np.inf
    for k in range(240):
        d = goals - pos
        dist = np.hypot(*d.T)[:, None]
        want = np.where(dist > 0.05, d / np.maximum(dist, 1e-9) * 2.5, 0.0)
        step = want - vel
        norm = np.hypot(*step.T)[:, None]
        desired = vel + step * np.minimum(1.0, 5.0 * DT / np.maximum(norm, 1e-9))
        res = _search(pos, vel, desired, rng=k)
        pos, vel = pos + 0.5 * (vel + res.commands) * DT, res.commands
        gaps = np.hypot(*(pos[:, None] - pos[None]).transpose(2, 0, 1))
        np.fill_diagonal(gaps, np.inf)
        closest = min(closest, gaps.min() - 2 * R)
    assert closest > 0.0, f"robots touched (gap {closest:.4f} m)"
    assert math.isfinite(closest)


@pytest.mark.parametrize("seed", range(5))
def test_an_evasion_does_not_run_to_the_ball_in_the_keep_out(seed):
    # An opponent drives at our robot (no safe command left); the ball lies 0.7 m ahead, inside
    # the rules' keep-out plus its approach zone. Without the keep-out the largest clearance
    # speeds up toward the ball; with it the robot does not gain speed toward it.
    pos, vel, desired = [[0.0, 0.0]], [[0.3, 0.0]], [[0.0, 0.0]]
    others = ([[-0.21, 0.0]], [[1.0, 0.0]])
    plain = _search(pos, vel, desired, others, rng=seed)
    kept = _search(pos, vel, desired, others, rng=seed, keep_out=(0.7, 0.0, 0.64, np.array([True])))
    assert plain.unsafe[0] and kept.unsafe[0]
    assert plain.commands[0, 0] > 0.3  # the plain search runs toward the ball
    assert kept.commands[0, 0] <= 0.3 + 1e-9
    # The keep-out costs at most KEEP_OUT_PENALTY of clearance.
    assert kept.clearance[0] >= plain.clearance[0] - 0.03 - 1e-9
