"""Kick events and the analysis of a kicked ball: flat or chip, and where a chip comes down.

SSL-Vision (and grSim, and our simulator) report a ball in the air where the camera's ray
through it meets the ground. From a camera at C (known from the geometry's calibration) a ball
at p is reported at g with

    (g - C_xy) (C_z - p_z) = (p_xy - C_xy) (C_z - r)          (r: ball radius, the ground plane)

For a ballistic flight from the kick, p(tau) = p0 + v tau - g/2 tau^2 e_z with p0_z = r, this
is *linear* in the unknowns (x0, y0, vx, vy, vz) for a given kick time, so the 3D parabola is a
small weighted least-squares fit per candidate kick time (a few candidates between the last
frame before the kick and the first after). A flat kick is fitted with the two-phase model.
The chip wins when its fit is much better than the flat one's (both over the same candidate
kick times) and its vertical speed is real. Sources that report the ball's height (`z`) give
direct rows for the same fit. Soft priors (`ChipPrior`: the kicker's heading, its chip
elevation, our ordered speed) hold the fit where one camera cannot tell speed from elevation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numba
import numpy as np

from smallsize.geom.field import BallModel, ChipModel
from smallsize.perception.config import KickConfig
from smallsize.perception.trajectory import GRAVITY, BallTrajectory


@dataclass(frozen=True)
class KickEvent:
    """A detected kick (vision frame; see Perception for the team-normalized copy)."""

    t: float  # s, estimated moment of the kick (vision clock)
    pos: np.ndarray  # (2,) where the ball was kicked, m
    vel: np.ndarray  # (3,) initial velocity, m/s (vz > 0 for a chip)
    robot: tuple[int, int] | None  # (team, id) of the kicker; None for a deflection
    chip: bool
    t_detected: float  # capture time of the frame in which the kick was recognised
    frames_to_detect: int  # frames with the kicked ball up to the recognition
    trajectory: BallTrajectory | None = None
    t_chip_detected: float | None = None  # capture time at which it was recognised as a chip
    # 1-sigma uncertainty (m) of the first touchdown point along its worst direction, from the
    # fit's covariance and the spread over the possible kick times
    touchdown_sigma: float | None = None

    @property
    def speed(self) -> float:
        return float(np.linalg.norm(self.vel))

    @property
    def direction(self) -> float:
        """Direction of the kick on the ground (rad)."""
        return math.atan2(float(self.vel[1]), float(self.vel[0]))

    @property
    def touchdown(self) -> tuple[float, np.ndarray] | None:
        """(time, (x, y)) of a chip's first touchdown; None for a flat kick."""
        if not self.chip or self.trajectory is None:
            return None
        downs = self.trajectory.touchdowns()
        return downs[0] if downs else None

    def rotated(self) -> KickEvent:
        """The event in the frame turned by 180 degrees (team normalization)."""
        v = self.vel.copy()
        v[:2] = -v[:2]
        traj = self.trajectory.rotated() if self.trajectory is not None else None
        return replace(self, pos=-self.pos, vel=v, trajectory=traj)


# ----- fits ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ChipPrior:
    """What is known of a chip before its flight is seen: soft Gaussian rows of the fit.

    The kick adds to the kicker's velocity `base` (m/s, 2D): the ball leaves along the kicker's
    `heading` (unit vector) at the elevation `angle`, and at `speed` (m/s, relative to the
    kicker) when our own command says so. An infinite sigma leaves that one out.
    """

    heading: np.ndarray | None = None
    heading_sigma: float = math.inf  # rad
    base: tuple[float, float] = (0.0, 0.0)
    angle: float = 0.785  # rad
    angle_sigma: float = math.inf  # rad
    speed: float | None = None
    speed_sigma: float = math.inf  # m/s

    def rows(self, params: np.ndarray) -> list[tuple[np.ndarray, float, float]]:
        """(row, value, sigma) with row @ params ~ value, linearised around params."""
        out = []
        bx, by = self.base
        wx, wy = params[2] - bx, params[3] - by  # the kick's own ground velocity
        if self.heading is not None:
            hx, hy = float(self.heading[0]), float(self.heading[1])
            # the fit's own direction only while it is still unsure of it
            if math.hypot(wx, wy) < 0.1 or wx * hx + wy * hy <= 0.0:
                wx, wy = hx * 0.1, hy * 0.1
        w = math.hypot(wx, wy)
        if w < 0.1:
            return out
        ux, uy = wx / w, wy / w
        if self.heading is not None and math.isfinite(self.heading_sigma):
            hx, hy = float(self.heading[0]), float(self.heading[1])
            s_lat = max(self.heading_sigma * w, 0.02)
            out.append((np.array([0.0, 0.0, -hy, hx, 0.0]), -hy * bx + hx * by, s_lat))
        if math.isfinite(self.angle_sigma):
            # vz = tan(angle) |w|, with |w| ~ u . w
            k = math.tan(self.angle)
            s_vz = self.angle_sigma * w / math.cos(self.angle) ** 2
            out.append(
                (np.array([0.0, 0.0, -k * ux, -k * uy, 1.0]), -k * (ux * bx + uy * by), s_vz)
            )
        if self.speed is not None and math.isfinite(self.speed_sigma):
            n = math.hypot(w, params[4])
            e = np.array([0.0, 0.0, wx / n, wy / n, params[4] / n])
            out.append((e, self.speed + e[2] * bx + e[3] * by, self.speed_sigma))
        return out


@dataclass(frozen=True)
class ChipFit:
    """A ballistic flight from (x0, y0, r) at tau = 0: params (x0, y0, vx, vy, vz)."""

    params: np.ndarray
    chi2: float  # of the measurements alone (units of the ball noise)
    cost: float  # chi2 plus the priors' share: the (negative log) posterior
    cov: np.ndarray  # (5, 5) of params

    def touchdown(self) -> tuple[float, np.ndarray, np.ndarray]:
        """(time after tau = 0, (x, y), 2x2 covariance) of the first touchdown."""
        x0, y0, vx, vy, vz = self.params
        dur = max(2.0 * vz / GRAVITY, 0.0)
        jac = np.array(
            [[1.0, 0.0, dur, 0.0, 2.0 * vx / GRAVITY], [0.0, 1.0, 0.0, dur, 2.0 * vy / GRAVITY]]
        )
        return dur, np.array([x0 + vx * dur, y0 + vy * dur]), jac @ self.cov @ jac.T


def fit_chip(
    tau: np.ndarray,
    g: np.ndarray,
    cam: np.ndarray,
    mz: np.ndarray,
    origin: np.ndarray,
    origin_sigma: float,
    sigma: float,
    radius: float,
    prior: ChipPrior | None = None,
) -> ChipFit:
    """The ballistic flight from (x0, y0, r) at tau = 0 that best explains what was seen.

    tau: (n,) time since the kick; g: (n, 2) reported ground positions; cam: (n, 3) camera
    positions; mz: (n,) reported height of the ball centre, nan where the source gives none.
    origin: where the kick started (origin_sigma, m); prior: the kick's soft priors.
    """
    # The linear form has the noisy measurement in its design matrix (a biased estimate):
    # it only starts Gauss-Newton on the exact projection model.
    params = _fit_chip(tau, g, cam, mz, origin, origin_sigma, sigma, radius)
    return _refine_chip(params, tau, g, cam, mz, origin, origin_sigma, sigma, radius, prior)


def _refine_chip(params, tau, g, cam, mz, origin, origin_sigma, sigma, radius, prior, steps=6):
    """Gauss-Newton on the ground projection of the ballistic flight."""
    # The same arithmetic, operation for operation, as the plain array form (the residuals
    # and Jacobian built per iteration, stacked with the origin and prior rows): the
    # loop-invariant parts (camera columns, heights, the constant rows) are made once, the
    # measurement rows come from one compiled loop (`_chip_rows`) and the stacked system is
    # filled in place; a kick analysis costs about half as much, with bit-identical results.
    n = len(tau)
    has_z = ~np.isnan(mz)
    any_z = bool(has_z.any())
    half_g = 0.5 * GRAVITY * tau * tau
    c0 = np.ascontiguousarray(cam[:, 0])
    c1 = np.ascontiguousarray(cam[:, 1])
    c2 = np.ascontiguousarray(cam[:, 2])
    h = c2 - radius
    g0 = np.ascontiguousarray(g[:, 0])
    g1 = np.ascontiguousarray(g[:, 1])
    idx = np.flatnonzero(has_z) if any_z else None
    n_meas = 2 * n + (len(idx) if any_z else 0)
    w = sigma / origin_sigma
    systems: dict[int, tuple[np.ndarray, np.ndarray]] = {}  # rows -> (j, r), constant rows set
    done = False
    pz = np.empty(n)
    for it in range(steps + 1):
        prior_rows = prior.rows(params) if prior is not None else ()
        n_rows = n_meas + 2 + len(prior_rows)
        system = systems.get(n_rows)
        if system is None:
            j = np.zeros((n_rows, 5))
            if any_z:
                j[2 * n : n_meas, 4] = tau[idx]
            j[n_meas, 0] = j[n_meas + 1, 1] = w
            system = systems[n_rows] = (j, np.empty(n_rows))
        j, r = system
        _chip_rows(
            float(params[0]),
            float(params[1]),
            float(params[2]),
            float(params[3]),
            float(params[4]),
            tau,
            half_g,
            c0,
            c1,
            c2,
            h,
            g0,
            g1,
            has_z,
            float(radius),
            j,
            r,
            pz,
        )
        if any_z:
            r[2 * n : n_meas] = mz[idx] - pz[idx]
        r[n_meas : n_meas + 2] = w * (origin - params[:2])
        for m, (row, value, sd) in enumerate(prior_rows, start=n_meas + 2):
            k = sigma / sd
            j[m] = k * row
            r[m] = k * (value - row @ params)
        if done or it == steps:
            break  # the residuals and the covariance at the final params
        step = _solve(j, r)
        params = params + step
        done = float(np.abs(step).max()) < 1e-6
    meas = r[:n_meas]
    info = j.T @ j / (sigma * sigma)
    try:
        cov = _lin_inv(info + _RIDGE5)
    except np.linalg.LinAlgError:
        cov = np.full((5, 5), np.inf)
    return ChipFit(params, float(meas @ meas) / sigma**2, float(r @ r) / sigma**2, cov)


@numba.njit(cache=True)
def _chip_rows(p0, p1, p2, p3, p4, tau, half_g, c0, c1, c2, h, g0, g1, has_z, radius, j, r, pz):
    """The measurement rows of one Gauss-Newton step of `_refine_chip`: j[:2n] (its zero
    entries already set), r[:2n] and pz, element for element the same arithmetic as
    the array form (px = x0 + vx tau, depth = max(C_z - pz, 0.05), ...)."""
    for i in range(tau.shape[0]):
        t = tau[i]
        px = p0 + p2 * t
        py = p1 + p3 * t
        z = radius + p4 * t - half_g[i]
        pz[i] = z
        d = c2[i] - z
        depth = d if (d >= 0.05 or d != d) else 0.05  # np.maximum (NaN stays NaN)
        s = h[i] / depth
        dxs = (px - c0[i]) * s
        dys = (py - c1[i]) * s
        qx = c0[i] + dxs
        qy = c1[i] + dys
        dz_x = dxs / depth
        dz_y = dys / depth
        if has_z[i]:  # a source that reports 3D: the point itself
            qx = px
            qy = py
            s = 1.0
            dz_x = 0.0
            dz_y = 0.0
        st = s * t
        j[2 * i, 0] = s
        j[2 * i, 2] = st
        j[2 * i, 4] = dz_x * t
        j[2 * i + 1, 1] = s
        j[2 * i + 1, 3] = st
        j[2 * i + 1, 4] = dz_y * t
        r[2 * i] = g0[i] - qx
        r[2 * i + 1] = g1[i] - qy


_RIDGE5 = 1e-12 * np.eye(5)
_RIDGE5.flags.writeable = False
_RIDGES = {5: _RIDGE5, 4: 1e-12 * np.eye(4)}


def _fit_chip(tau, g, cam, mz, origin, origin_sigma, sigma, radius):
    """The linear least-squares start (the projection multiplied out)."""
    n = len(tau)
    a = np.zeros((2 * n + 2, 5))
    b = np.zeros(2 * n + 2)
    w_prior = sigma / origin_sigma
    half_g = 0.5 * GRAVITY * tau * tau
    has_z = ~np.isnan(mz)
    h = cam[:, 2] - radius
    # projected rows: h x0 + h tau vx + (g - C) tau vz = (g - C)(h + g tau^2 / 2) + h C,
    # divided by h so the residual is in metres on the ground
    for k in (0, 1):
        rows = slice(k, 2 * n, 2)
        dg = g[:, k] - cam[:, k]
        a[rows, k] = 1.0
        a[rows, 2 + k] = tau
        a[rows, 4] = dg * tau / h
        b[rows] = dg * (h + half_g) / h + cam[:, k]
    if has_z.any():
        # a source that reports 3D: x = x0 + vx tau, and one extra row for z below
        idx = np.flatnonzero(has_z)
        for k in (0, 1):
            rows = 2 * idx + k
            a[rows, :] = 0.0
            a[rows, k] = 1.0
            a[rows, 2 + k] = tau[idx]
            b[rows] = g[idx, k]
        az = np.zeros((len(idx), 5))
        az[:, 4] = tau[idx]
        bz = mz[idx] - radius + half_g[idx]
        a = np.vstack([a, az])
        b = np.concatenate([b, bz])
    a[2 * n, 0] = w_prior
    b[2 * n] = w_prior * origin[0]
    a[2 * n + 1, 1] = w_prior
    b[2 * n + 1] = w_prior * origin[1]
    return _solve(a, b)


def fit_flat(
    tau: np.ndarray,
    g: np.ndarray,
    prior: np.ndarray,
    prior_sigma: float,
    sigma: float,
    model: BallModel,
    sliding: bool = True,
) -> tuple[np.ndarray, float]:
    """Two-phase ground roll from (x0, y0) at tau = 0: ((x0, y0, vx, vy), chi^2).

    The deceleration depends on the speed, so the fit is linearised around the current speed
    estimate and repeated twice.
    """
    n = len(tau)
    a = np.zeros((2 * n + 2, 4))
    a[0 : 2 * n : 2, 0] = 1.0
    a[1 : 2 * n : 2, 1] = 1.0
    a[0 : 2 * n : 2, 2] = tau
    a[1 : 2 * n : 2, 3] = tau
    w_prior = sigma / prior_sigma
    a[2 * n, 0] = w_prior
    a[2 * n + 1, 1] = w_prior
    base = np.zeros(2 * n + 2)
    base[0 : 2 * n : 2] = g[:, 0]
    base[1 : 2 * n : 2] = g[:, 1]
    base[2 * n] = w_prior * prior[0]
    base[2 * n + 1] = w_prior * prior[1]
    params = _solve(a, base)
    for _ in range(2):
        v = params[2:4]
        speed = float(math.hypot(v[0], v[1]))
        if speed < 1e-3:
            break
        corr = _decel_offset(tau, speed, model, sliding)  # s(tau) - speed * tau (<= 0)
        b = base.copy()
        b[0 : 2 * n : 2] -= corr * v[0] / speed
        b[1 : 2 * n : 2] -= corr * v[1] / speed
        params = _solve(a, b)
    v = params[2:4]
    speed = float(math.hypot(v[0], v[1]))
    b = base.copy()
    if speed >= 1e-3:
        corr = _decel_offset(tau, speed, model, sliding)
        b[0 : 2 * n : 2] -= corr * v[0] / speed
        b[1 : 2 * n : 2] -= corr * v[1] / speed
    res = a @ params - b
    return params, float(res @ res) / (sigma * sigma)


def _decel_offset(tau: np.ndarray, v0: float, model: BallModel, sliding: bool) -> np.ndarray:
    """Distance lost to friction by tau, for a ball started at v0 (two-phase model)."""
    a_s = -model.acc_slide if sliding else -model.acc_roll
    a_r = -model.acc_roll
    vs = model.k_switch * v0 if sliding else v0
    t_sw = (v0 - vs) / a_s if a_s > 0 else math.inf
    t_stop = t_sw + (vs / a_r if a_r > 0 else math.inf)
    t1 = np.minimum(tau, t_sw)
    s = v0 * t1 - 0.5 * a_s * t1 * t1
    t2 = np.clip(np.minimum(tau, t_stop) - t_sw, 0.0, None)
    s = s + vs * t2 - 0.5 * a_r * t2 * t2
    return s - v0 * tau


def _solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ata = a.T @ a
    atb = a.T @ b
    ridge = _RIDGES.get(len(ata))
    if ridge is None:
        ridge = 1e-12 * np.eye(len(ata))
    try:
        return _lin_solve(ata + ridge, atb)
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(a, b, rcond=None)[0]


try:  # np.linalg.solve / inv on float64 without their argument checks (~5 us of ~10 a call)
    from numpy.linalg import _umath_linalg
    from numpy.linalg._linalg import _raise_linalgerror_singular

    # np.linalg's own error state: a singular matrix raises LinAlgError.
    _LINALG_ERRORS = dict(
        call=_raise_linalgerror_singular,
        invalid="call",
        over="ignore",
        divide="ignore",
        under="ignore",
    )

    def _lin_solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """np.linalg.solve(a, b) for a float64 (n, n) a and (n,) b: the same LAPACK call
        under the same error state (a singular a raises LinAlgError)."""
        with np.errstate(**_LINALG_ERRORS):
            return _umath_linalg.solve1(a, b, signature="dd->d")

    def _lin_inv(a: np.ndarray) -> np.ndarray:
        """np.linalg.inv(a) for a float64 (n, n) a (the same LAPACK call and error state)."""
        with np.errstate(**_LINALG_ERRORS):
            return _umath_linalg.inv(a, signature="d->d")

except ImportError:  # another numpy layout: the public functions
    _lin_solve = np.linalg.solve
    _lin_inv = np.linalg.inv


def _heading_offset(wx: float, wy: float, heading: np.ndarray | None) -> float | None:
    """Angle (rad) from the kicker's heading to the kick's own direction (wx, wy)."""
    if heading is None:
        return None
    hx, hy = float(heading[0]), float(heading[1])
    return math.atan2(hx * wy - hy * wx, hx * wx + hy * wy)


def project(cam: np.ndarray, p: np.ndarray, radius: float) -> np.ndarray:
    """Where camera `cam` reports a ball centred at p (3D): its ray meets z = radius."""
    h = cam[2] - p[2]
    if h <= 1e-6:
        return p[:2].copy()
    return cam[:2] + (p[:2] - cam[:2]) * ((cam[2] - radius) / h)


# ----- the analysis of one kick --------------------------------------------------------------


class KickAnalyzer:
    """Gathers the measurements of a kicked ball and decides flat or chip.

    status: "undecided" -> "flat" (final) or "chip" (in flight until its first touchdown),
    "aborted" when a flight's measurements stop matching it (the ball was intercepted).
    """

    def __init__(
        self,
        event: KickEvent,
        t_before: float,
        t_after: float,
        origin_vel: np.ndarray,
        cfg: KickConfig,
        sigma: float,
        model: BallModel,
        chip_model: ChipModel,
        min_hop_height: float,
        radius: float,
        prior: ChipPrior | None = None,
        frame_period: float = 1.0 / 60.0,
        tentative: bool = False,
    ) -> None:
        self.event = event
        self.prior = prior  # what the kicker tells of the chip before its flight is seen
        # a ball that left a kicker too slowly to call it a kick (a chip straight at a far
        # camera creeps in its image): a kick only once it proves to be a chip
        self.tentative = tentative
        self.frame_period = frame_period
        self.cfg = cfg
        self.sigma = sigma
        self.model = model
        self.chip_model = chip_model
        self.min_hop_height = min_hop_height
        self.radius = radius
        self.t_before = t_before  # last frame with the ball before the kick
        self.t_after = t_after  # first frame with the kicked ball
        self.origin = event.pos.copy()
        self.origin_vel = origin_vel
        self.status = "undecided"
        self.flat_p0 = event.pos.copy()
        self.flat_v = event.vel[:2].copy()
        self.chip_params: np.ndarray | None = None
        self.chip_t0 = event.t
        self.trajectory: BallTrajectory | None = None
        self._t: list[float] = []
        self._g: list[tuple[float, float]] = []
        self._cam: list[tuple[float, float, float]] = []
        self._mz: list[float] = []
        self._frames: set[float] = set()
        self._dirty = False
        self._bad_frames = 0
        self._last_frame_bad: float | None = None

    @property
    def active(self) -> bool:
        return self.status in ("undecided", "chip")

    def add(self, t: float, g: np.ndarray, cam: tuple[float, float, float], mz: float) -> None:
        self._t.append(t)
        self._g.append((float(g[0]), float(g[1])))
        self._cam.append(cam)
        self._mz.append(mz)
        self._frames.add(round(t, 4))
        self._dirty = True

    def predicted_ground(self, t: float, cam: tuple[float, float, float]) -> np.ndarray:
        """Where this camera should see the kicked ball at t under the current hypothesis."""
        tau = t - self.event.t
        if self.status == "chip" and self.trajectory is not None:
            return project(np.asarray(cam), self.trajectory.position(t), self.radius)
        speed = float(math.hypot(*self.flat_v))
        if speed < 1e-6:
            return self.flat_p0.copy()
        corr = float(_decel_offset(np.array([max(tau, 0.0)]), speed, self.model, True)[0])
        return self.flat_p0 + self.flat_v * tau + self.flat_v / speed * corr

    def gate(self, t: float) -> float:
        tau = max(t - self.event.t, 0.0)
        if self.status == "chip":
            return 0.06 + 0.4 * tau
        return self.cfg.analysis_gate + self.cfg.analysis_gate_growth * tau

    def offer(
        self, t: float, cam: tuple[float, float, float] | None, xy: np.ndarray, z: np.ndarray
    ) -> np.ndarray:
        """Take the detections of one camera that belong to the kicked ball; mask of those."""
        taken = np.zeros(len(xy), bool)
        if not self.active or cam is None or len(xy) == 0:
            return taken
        if t - self.event.t > self.cfg.analysis_time and self.status == "undecided":
            return taken
        pred = self.predicted_ground(t, cam)
        d = np.hypot(xy[:, 0] - pred[0], xy[:, 1] - pred[1])
        j = int(np.argmin(d))
        if d[j] <= self.gate(t):
            taken[j] = True
            self.add(t, xy[j], cam, float(z[j]))
            if self.status == "chip":
                if d[j] > self.cfg.flight_abort_error:
                    if self._last_frame_bad != t:
                        self._bad_frames += 1
                        self._last_frame_bad = t
                else:
                    self._bad_frames = 0
        elif self.status == "chip" and self._last_frame_bad != t:
            self._bad_frames += 1
            self._last_frame_bad = t
        if self.status == "chip" and self._bad_frames >= self.cfg.flight_abort_frames:
            self.status = "aborted"
        return taken

    def refit(self, t_now: float) -> None:
        """Fit flat and chip to what was gathered; decide when the evidence is there."""
        if not self._dirty or not self._t:
            if self.status == "undecided" and t_now - self.event.t > self.cfg.analysis_time:
                self.status = "flat"
            return
        self._dirty = False
        tt = np.array(self._t)
        g = np.array(self._g)
        cam = np.array(self._cam)
        mz = np.array(self._mz)
        prior_sigma = 0.02
        if self.status == "undecided":
            self._fit_flat(tt, g, prior_sigma)
        best = self._fit_chip(tt, g, cam, mz, prior_sigma)
        if best is None:
            return
        fit, t0, td_sigma = best
        params, chi_chip = fit.params, fit.chi2
        n_frames = len(self._frames)
        span = float(tt.max() - t0)
        if self.status == "undecided":
            _, chi_flat = fit_flat(
                tt - self.event.t, g, self.origin, prior_sigma, self.sigma, self.model
            )
            enough = n_frames >= self.cfg.chip_min_frames and span >= self.cfg.chip_min_time
            # our own chip order makes a chip likely from the start: less evidence needed; so
            # does what the kicker's team showed of its chips
            pr = self.prior
            gain = self.cfg.chip_chi2_gain
            if pr is not None and pr.speed is not None:
                gain = self.cfg.chip_chi2_gain_ordered
            elif pr is not None and pr.heading is not None:
                s_angle, s_heading = self.cfg.learned_gain_sigmas
                if pr.angle_sigma <= s_angle and pr.heading_sigma <= s_heading:
                    gain = self.cfg.chip_chi2_gain_learned
            is_chip = enough and params[4] >= self.cfg.chip_min_vz and chi_flat - chi_chip >= gain
            if is_chip:
                # before calling it: the flat kick at its own best kick time (costlier, so
                # only when the chip would win)
                chi_flat = min(chi_flat, self._flat_chi2(tt, g, prior_sigma))
                is_chip = chi_flat - chi_chip >= gain
            if is_chip:
                self.status = "chip"
                self.event = replace(self.event, chip=True, t_chip_detected=float(tt.max()))
            elif span > self.cfg.analysis_time:
                self.status = "flat"
        if self.status == "chip":
            self.chip_params = params
            self.chip_t0 = t0
            pos = np.array([params[0], params[1], self.radius])
            vel = np.array([params[2], params[3], params[4]])
            self.trajectory = BallTrajectory.chip(
                t0, pos, vel, self.model, self.chip_model, self.min_hop_height, self.radius
            )
            self.event = replace(
                self.event,
                t=t0,
                pos=pos[:2].copy(),
                vel=vel,
                trajectory=self.trajectory,
                touchdown_sigma=td_sigma,
            )

    def measured_chip(self, min_cover: float = 0.6) -> tuple[float, float, float, float] | None:
        """The chip's elevation above the kicker's own motion and its direction off the
        kicker's heading, from the measurements alone (no elevation or heading prior):
        (elevation, its 1-sigma, direction offset, its 1-sigma), rad. None unless the flight
        was seen for most of its time and fits a free flight (not deflected, not caught)."""
        if self.status != "chip" or self.chip_params is None or len(self._frames) < 8:
            return None
        t0 = self.chip_t0
        tt = np.array(self._t)
        after = tt > t0 + 1e-4
        if after.sum() < 8:
            return None
        flight = 2.0 * max(float(self.chip_params[4]), 0.0) / GRAVITY
        if flight <= 0.0 or float(tt.max()) - t0 < min_cover * flight:
            return None
        prior = self.prior or ChipPrior()
        free = replace(
            prior, heading_sigma=math.inf, angle_sigma=math.inf, speed=None, speed_sigma=math.inf
        )
        origin = self.origin + self.origin_vel * (t0 - self.t_before)
        fit = _refine_chip(
            self.chip_params,
            tt[after] - t0,
            np.array(self._g)[after],
            np.array(self._cam)[after],
            np.array(self._mz)[after],
            origin,
            0.02,
            self.sigma,
            self.radius,
            free,
        )
        dof = max(2 * int(after.sum()) - 5, 1)
        if fit.chi2 / dof > self.cfg.learn_max_chi2:
            return None
        bx, by = prior.base
        wx, wy, vz = fit.params[2] - bx, fit.params[3] - by, fit.params[4]
        w = math.hypot(wx, wy)
        if w < 0.1 or vz <= 0.0:
            return None
        n2 = w * w + vz * vz
        j_el = np.array([0.0, 0.0, -vz * wx / (w * n2), -vz * wy / (w * n2), w / n2])
        j_dir = np.array([0.0, 0.0, -wy / (w * w), wx / (w * w), 0.0])
        var_el = float(j_el @ fit.cov @ j_el)
        var_dir = float(j_dir @ fit.cov @ j_dir)
        if not (math.isfinite(var_el) and math.isfinite(var_dir)) or min(var_el, var_dir) < 0:
            return None
        off = _heading_offset(wx, wy, prior.heading)
        if off is None:
            return None
        return math.atan2(vz, w), math.sqrt(var_el), off, math.sqrt(var_dir)

    def measured_flat(self) -> tuple[float, float] | None:
        """A flat kick's direction off the kicker's heading from its first frames: (rad,
        1-sigma rad); None for a slow or briefly seen one."""
        prior = self.prior
        if self.status != "flat" or prior is None or prior.heading is None:
            return None
        tt = np.array(self._t)
        early = tt - self.event.t <= self.cfg.flat_fit_time
        span = float(tt[early].max() - self.event.t) if early.any() else 0.0
        bx, by = prior.base
        wx, wy = float(self.flat_v[0]) - bx, float(self.flat_v[1]) - by
        w = math.hypot(wx, wy)
        if int(early.sum()) < 4 or span < 0.05 or w < 1.0:
            return None
        off = _heading_offset(wx, wy, prior.heading)
        if off is None:
            return None
        # a straight line's slope over the span: sigma sqrt(12 / n) / span, across |w|
        return off, self.sigma * math.sqrt(12.0 / int(early.sum())) / (span * w)

    def _fit_flat(self, tt: np.ndarray, g: np.ndarray, prior_sigma: float) -> None:
        """The kick velocity from the first frames (the model may not hold for long: spin,
        bumps, a simulator's own kick model); fewer frames when those do not fit either."""
        tau = tt - self.event.t
        early = tau <= self.cfg.flat_fit_time
        params, chi = fit_flat(
            tau[early], g[early], self.origin, prior_sigma, self.sigma, self.model
        )
        dof = max(2 * int(early.sum()) - 4, 1)
        if chi / dof > 9.0:
            first = sorted(self._frames)[:2]
            few = tt <= first[-1] + 1e-6
            params, _ = fit_flat(tau[few], g[few], self.origin, prior_sigma, self.sigma, self.model)
        self.flat_p0 = params[:2].copy()
        self.flat_v = params[2:4].copy()
        speed = float(math.hypot(*self.flat_v))
        if speed > 1e-3:
            vel = np.array([self.flat_v[0], self.flat_v[1], 0.0])
            traj = BallTrajectory.flat(
                self.event.t, self.flat_p0, self.flat_v, self.model, True, None, self.radius
            )
            self.event = replace(self.event, pos=self.flat_p0.copy(), vel=vel, trajectory=traj)

    def _kick_times(self, tt: np.ndarray) -> np.ndarray:
        """Candidate kick times: between the last frame of the ball on its old path and the
        first off it; one frame earlier too, as that last frame may already hold the kicked
        ball, its image hardly moved yet (a chip toward the camera)."""
        lo = self.t_before - self.frame_period
        hi = min(self.t_after, float(tt.min()))
        if hi <= lo:
            lo = hi - self.frame_period
        return np.linspace(lo, hi, 7)

    def _old_path_chi2(self, tt: np.ndarray, g: np.ndarray) -> float:
        """A kick time after these frames says they still saw the ball on its old path."""
        old = self.origin + np.outer(tt - self.t_before, self.origin_vel)
        return float(np.sum((g - old) ** 2)) / self.sigma**2

    def _flat_chi2(self, tt: np.ndarray, g: np.ndarray, prior_sigma: float) -> float:
        """chi^2 of the best flat kick over the same kick times as the chip's (a flat kick
        whose moment is unsure must not lose to a chip that may pick its own)."""
        best = math.inf
        for t0 in self._kick_times(tt):
            after = tt > t0 + 1e-4
            if after.sum() < 1:
                continue
            origin = self.origin + self.origin_vel * (t0 - self.t_before)
            _, chi = fit_flat(tt[after] - t0, g[after], origin, prior_sigma, self.sigma, self.model)
            if not after.all():
                chi += self._old_path_chi2(tt[~after], g[~after])
            best = min(best, chi)
        return best

    def _fit_chip(self, tt, g, cam, mz, prior_sigma):
        """The best chip fit over candidate kick times, with the touchdown's uncertainty:
        (fit, kick time, touchdown sigma in m)."""
        times = self._kick_times(tt)
        warm = self.chip_params if self.status == "chip" else None
        if warm is not None:
            # in flight: around the kick time found before, from the flight found before
            # (a step or two of Gauss-Newton; the analysis runs every frame)
            k = int(np.argmin(np.abs(times - self.chip_t0)))
            times = times[max(k - 1, 0) : k + 2]
        fits = []
        for t0 in times:
            origin = self.origin + self.origin_vel * (t0 - self.t_before)
            after = tt > t0 + 1e-4
            if after.sum() < 2:
                continue
            args = (
                tt[after] - t0,
                g[after],
                cam[after],
                mz[after],
                origin,
                prior_sigma,
                self.sigma,
                self.radius,
                self.prior,
            )
            fit = fit_chip(*args) if warm is None else _refine_chip(warm, *args, steps=3)
            if not after.all():
                extra = self._old_path_chi2(tt[~after], g[~after])
                fit = replace(fit, chi2=fit.chi2 + extra, cost=fit.cost + extra)
            fits.append((fit, float(t0)))
        if not fits:
            return None
        best = min(fits, key=lambda f: f[0].cost)
        # the posterior over the kick times: each candidate's touchdown, weighted
        c0 = best[0].cost
        w = np.array([math.exp(-0.5 * min(f.cost - c0, 50.0)) for f, _ in fits])
        w /= w.sum()
        downs = [f.touchdown() for f, _ in fits]
        pts = np.array([d[1] for d in downs])
        mean = w @ pts
        cov = sum(
            wi * (d[2] + np.outer(p - mean, p - mean))
            for wi, d, p in zip(w, downs, pts, strict=True)
        )
        sd = math.sqrt(max(float(np.linalg.eigvalsh(cov)[-1]), 0.0))
        return best[0], best[1], sd
