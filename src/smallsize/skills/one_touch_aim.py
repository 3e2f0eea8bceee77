"""One-touch aiming (seed paper V-B): which heading redirects a moving ball at a target.

The ball model: the ball arriving with velocity v0 at a robot with heading a leaves with

    v1 = beta (Rp . v0) Rp + gamma (v0 - 2 (v0 . Rh) Rh) + k Rh,
    Rh = (cos a, sin a),  Rp = (-sin a, cos a),

the incoming ball damped along the face (beta), reflected off it (gamma), and the kicker's push k
along the heading (the kicker speed plus the robot's own speed along Rh). beta = 0.1 and
gamma = 0.5 fit the paper's robots; calibration can set others (`OneTouchParams`). Headers use
pure reflection (beta = 0, gamma = 1, k = 0).

The model is inverted by bisection between the incoming ball's angle (the angle of -v0, where
the residual component vanishes) and the target's angle. The paper prints the error as
e(a) = v1(a) . g; for its root to mean "v1 points along g" the error must be the component of
v1 *across* g, the 2D cross product e(a) = v1(a) x g (reference/seed-notes.md), whose sign says
on which side of g the ball goes. Bisection stops when |e| < eps: O(log 1/eps) steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

__all__ = [
    "AimSolution",
    "OneTouchParams",
    "SHARED_KEY",
    "aim_error",
    "calibrated",
    "header_params",
    "redirect_velocity",
    "solve_heading",
]


# The ball must come at the face within 80 deg of its normal for the face to meet it.
MIN_INCIDENCE_COS = math.cos(math.radians(80.0))


@dataclass(frozen=True)
class OneTouchParams:
    """The redirect model's coefficients (calibration writes these)."""

    beta: float = 0.1  # damping of the ball's velocity along the face (paper: 0.1)
    gamma: float = 0.5  # share of the ball's velocity reflected by the face (paper: 0.5)
    # Bisection stops when the ball's predicted velocity across the target direction is below
    # this (m/s): 1 mm/s at 5 m/s is 0.01 deg, far below the robot's aiming accuracy.
    eps: float = 1e-3
    max_iter: int = 50  # bisection steps at most (the interval halves each time: 1e-15 rad)


# Where the team puts calibrated coefficients (`smallsize calibrate one-touch`) for the tactics
# to use: ctx.shared[SHARED_KEY] = OneTouchParams(beta=..., gamma=...).
SHARED_KEY = "one_touch_params"


def calibrated(shared, default: OneTouchParams) -> OneTouchParams:
    """The team's calibrated coefficients when it provides them, else `default`."""
    p = shared.get(SHARED_KEY) if shared is not None else None
    return p if isinstance(p, OneTouchParams) else default


def header_params() -> OneTouchParams:
    """Headers: the kicker is not used; the model is pure reflection (paper V-B)."""
    return OneTouchParams(beta=0.0, gamma=1.0)


@numba.njit(cache=True)
def _v1(v0x, v0y, a, k, beta, gamma):
    c, s = math.cos(a), math.sin(a)
    vp = -s * v0x + c * v0y  # Rp . v0
    vh = c * v0x + s * v0y  # Rh . v0
    x = beta * vp * -s + gamma * (v0x - 2.0 * vh * c) + k * c
    y = beta * vp * c + gamma * (v0y - 2.0 * vh * s) + k * s
    return x, y


@numba.njit(cache=True)
def _solve(v0x, v0y, gx, gy, k, beta, gamma, eps, max_iter):
    """(heading, error, iterations, bracketed) for the redirect of v0 toward g."""
    gn = math.hypot(gx, gy)
    ux, uy = gx / gn, gy / gn
    a_g = math.atan2(gy, gx)
    a_in = math.atan2(-v0y, -v0x)
    span = (a_g - a_in + math.pi) % (2.0 * math.pi) - math.pi
    x, y = _v1(v0x, v0y, a_in, k, beta, gamma)
    e_lo = x * uy - y * ux
    along_lo = x * ux + y * uy
    x, y = _v1(v0x, v0y, a_g, k, beta, gamma)
    e_hi = x * uy - y * ux
    along_hi = x * ux + y * uy
    # A zero cross product counts only with the ball going toward g, not away from it.
    if abs(e_lo) < eps and along_lo > 0.0:
        return a_in, e_lo, 0, True
    if abs(e_hi) < eps and along_hi > 0.0:
        return a_g, e_hi, 0, True
    if e_lo * e_hi > 0.0:
        # No sign change between the bounds: the model cannot send the ball there
        # (pass-to-shot angle far outside 30-90 deg, or no kick). Take the better end.
        if abs(e_lo) < abs(e_hi):
            return a_in, e_lo, 0, False
        return a_g, e_hi, 0, False
    lo, hi = 0.0, 1.0
    mid = 0.5
    e = e_hi
    it = 0
    while it < max_iter:
        it += 1
        mid = 0.5 * (lo + hi)
        x, y = _v1(v0x, v0y, a_in + mid * span, k, beta, gamma)
        e = x * uy - y * ux
        if abs(e) < eps:
            break
        if (e > 0.0) == (e_lo > 0.0):
            lo = mid
        else:
            hi = mid
    a = a_in + mid * span
    a = (a + math.pi) % (2.0 * math.pi) - math.pi
    return a, e, it, True


def redirect_velocity(v0, heading: float, k: float, params: OneTouchParams | None = None):
    """The model's outgoing ball velocity v1 (2,) for incoming v0 at this heading and push k."""
    p = params or OneTouchParams()
    x, y = _v1(float(v0[0]), float(v0[1]), float(heading), float(k), p.beta, p.gamma)
    return np.array([x, y])


def aim_error(v0, heading: float, k: float, g, params: OneTouchParams | None = None) -> float:
    """e = v1 x g_hat: the predicted ball velocity across the target direction (m/s); > 0 when
    the target lies counter-clockwise of v1."""
    v1 = redirect_velocity(v0, heading, k, params)
    g = np.asarray(g, float)
    gn = float(math.hypot(g[0], g[1]))
    return float((v1[0] * g[1] - v1[1] * g[0]) / gn)


@dataclass(frozen=True)
class AimSolution:
    heading: float  # rad
    error: float  # m/s, |v1 x g_hat| left at the end
    iterations: int
    bracketed: bool  # False: no root between the bounds, the better bound was taken
    v1: np.ndarray  # predicted outgoing velocity

    @property
    def speed(self) -> float:
        return float(math.hypot(self.v1[0], self.v1[1]))


def solve_heading(v0, g, k: float, params: OneTouchParams | None = None) -> AimSolution:
    """The heading that sends a ball arriving with velocity v0 along direction g, with the
    kicker's push k (kicker speed + robot speed along the heading)."""
    p = params or OneTouchParams()
    v0x, v0y = float(v0[0]), float(v0[1])
    gx, gy = float(g[0]), float(g[1])
    if not all(math.isfinite(v) for v in (v0x, v0y, gx, gy, k)) or math.hypot(gx, gy) < 1e-9:
        raise ValueError("solve_heading needs finite v0, k and a non-zero target direction")
    if math.hypot(v0x, v0y) < 1e-6:
        a = math.atan2(gy, gx)  # a ball at rest goes where the robot faces
        return AimSolution(a, 0.0, 0, True, redirect_velocity((0.0, 0.0), a, k, p))
    a, e, it, ok = _solve(v0x, v0y, gx, gy, float(k), p.beta, p.gamma, p.eps, p.max_iter)
    v1 = redirect_velocity(v0, a, k, p)
    # Usable only when the ball goes toward the target (not away) and the face meets the
    # ball (it comes at the face, not along it).
    speed = math.hypot(v0x, v0y)
    meets = (math.cos(a) * v0x + math.sin(a) * v0y) / speed < -MIN_INCIDENCE_COS
    ok = bool(ok) and float(v1[0] * gx + v1[1] * gy) > 0.0 and meets
    return AimSolution(float(a), float(abs(e)), int(it), ok, v1)


def kick_for_speed(
    v0, g, target_speed: float, params: OneTouchParams | None = None, max_kick: float = 6.0
) -> tuple[float, AimSolution]:
    """A kicker speed (and its heading) whose predicted outgoing ball speed is about
    `target_speed` (a few fixed-point steps; the speed grows with k almost one for one)."""
    k = max(0.5, target_speed - 0.5 * float(np.hypot(*np.asarray(v0, float)[:2])))
    sol = solve_heading(v0, g, k, params)
    for _ in range(3):
        k = min(max(k + (target_speed - sol.speed), 0.5), max_kick)
        sol = solve_heading(v0, g, k, params)
    return k, sol
