"""Robot tracking: one filter per (team, id), all of them stacked in arrays.

State per robot: (x, y, theta, vx, vy, omega) in the vision frame, plus what the filters need
inside. Position is an interacting-multiple-model (IMM) filter of two Kalman filters per axis:
a quiet constant-velocity model (a robot standing or cruising: low noise keeps a standing
robot's velocity within a few cm/s even at 3 mm detection noise) and a constant-acceleration
model (a robot speeding up or braking at several m/s^2). The mode probabilities follow the
innovations, so the estimate is the quiet one while the robot cruises and the accelerating one
while it maneuvers, without a fixed compromise between noise and lag. Heading is a
constant-turn-rate Kalman filter whose noise opens up while its innovations show a turn.

For our own robots the commands already sent are the control input (`_kernels.replay`: the
firmware's acceleration-limited ramp toward the commanded velocity, turned by the heading): the
mean prediction is non-linear and covariances use the model Jacobians without the input's
dependence on the state (the usual EKF simplification for a known input). The same replay
predicts them past the newest frame, to when the next command takes effect.

Robustness:
- angle wrap: innovations and headings are normalised to [-pi, pi);
- id flicker and single outliers: a detection outside the gate does not update the track; the
  same outlier place seen `reinit_hits` times (and not where another robot is) restarts it;
- a robot that vanishes coasts (velocity decaying after a while), is reported not visible, and
  is dropped after `drop_after`;
- late packets: a measurement older than the track is compared with the state extrapolated
  back to its capture time and applied as a correction (approximate out-of-sequence update);
- the detection noise is estimated online from the innovations of quiet tracks.

The per-robot arithmetic of a camera packet runs in one compiled loop (`_kernels`, numba):
about a microsecond per robot, where the same IMM in NumPy array operations cost 0.6 ms per
packet in overhead alone.
"""

from __future__ import annotations

import math
from collections import Counter

import numpy as np

from smallsize.perception import _kernels as kn
from smallsize.perception.config import RobotFilterConfig, RobotModelConfig

TWO_PI = 2.0 * math.pi
_CV, _CA = 0, 1  # model indices


def wrap(a: np.ndarray) -> np.ndarray:
    """Angles into [-pi, pi)."""
    return (a + math.pi) % TWO_PI - math.pi


class RobotBank:
    """All robot filters. Row of (team, id) is (team - 1) * n_ids + id (YELLOW 1, BLUE 2)."""

    def __init__(self, cfg: RobotFilterConfig, model: RobotModelConfig, n_ids: int = 16) -> None:
        self.cfg = cfg
        self.model = model
        self.n_ids = n_ids
        n = 2 * n_ids
        self.n = n
        # IMM: state (pos, vel, acc) per model and axis, its covariance, mode probabilities
        self.xm = np.zeros((n, 2, 2, 3))
        self.pm = np.zeros((n, 2, 2, 3, 3))
        self.mu = np.zeros((n, 2))
        # combined estimate (what everything else reads)
        self.pos = np.zeros((n, 2))
        self.vel = np.zeros((n, 2))
        self.acc = np.zeros((n, 2))
        self.pos_var = np.zeros(n)
        self.th = np.zeros(n)
        self.om = np.zeros(n)
        self.pa = np.zeros((n, 3))  # heading covariance: var theta, cov, var omega
        self.t = np.full(n, -np.inf)  # time of the state
        self.alive = np.zeros(n, bool)
        self.confirmed = np.zeros(n, bool)
        self.first_seen = np.full(n, -np.inf)
        self.last_seen = np.full(n, -np.inf)
        self.hits = np.zeros(n, np.int64)
        self.visibility = np.zeros(n)
        self.alt_pos = np.zeros((n, 2))
        self.alt_count = np.zeros(n, np.int64)
        self.alt_t = np.full(n, -np.inf)
        # turn detection for the heading filter
        self.bias_a = np.zeros(n)
        self.man_a = np.zeros(n, bool)
        self.man_a_since = np.full(n, -np.inf)
        self.man_a_votes = np.zeros(n, np.int64)
        # our robots' commands by the time they take effect: (row, k) sorted by time
        self.cmd_t = np.zeros((n, self.CMD_SLOTS))
        self.cmd_v = np.zeros((n, self.CMD_SLOTS, 3))
        self.cmd_n = np.zeros(n, np.int64)
        self._noise = np.array([cfg.pos_sigma**2, cfg.angle_sigma**2])
        self._noise_acc = np.zeros(4)
        self._last_cycle_t = -np.inf
        self.params = _params(cfg, model)

    CMD_SLOTS = 128  # commands kept per robot (two seconds at 60 Hz)

    # ----- addressing -------------------------------------------------------------------------

    def row(self, team: int, robot_id: int) -> int:
        return (team - 1) * self.n_ids + robot_id

    def team_id(self, row: int) -> tuple[int, int]:
        return int(row // self.n_ids + 1), int(row % self.n_ids)

    def reset(self) -> None:
        self.alive[:] = False
        self.confirmed[:] = False
        self.hits[:] = 0
        self.alt_count[:] = 0
        self.t[:] = -np.inf
        self.last_seen[:] = -np.inf
        self.cmd_n[:] = 0

    @property
    def _r_pos(self) -> float:
        return float(self._noise[0])

    @property
    def noise(self) -> tuple[float, float]:
        """Current estimates of the detection noise: (position m, heading rad) std."""
        return math.sqrt(self._noise[0]), math.sqrt(self._noise[1])

    # ----- commands ---------------------------------------------------------------------------

    def add_command(self, row: int, t: float, forward: float, left: float, angular: float) -> None:
        """A command of our robot `row` that takes effect at t (vision clock)."""
        n = int(self.cmd_n[row])
        times = self.cmd_t[row]
        i = int(np.searchsorted(times[:n], t, side="right")) if n and times[n - 1] > t else n
        # forget what is older than the history (keep the one in effect then), or the oldest
        keep_from = int(np.searchsorted(times[:n], t - self.model.history, side="left")) - 1
        drop = max(keep_from, 0, n + 1 - self.CMD_SLOTS)
        if drop:
            times[: n - drop] = times[drop:n]
            self.cmd_v[row, : n - drop] = self.cmd_v[row, drop:n]
            n -= drop
            i = max(i - drop, 0)
        if i < n:
            times[i + 1 : n + 1] = times[i:n].copy()
            self.cmd_v[row, i + 1 : n + 1] = self.cmd_v[row, i:n].copy()
        times[i] = t
        self.cmd_v[row, i] = (forward, left, angular)
        self.cmd_n[row] = n + 1

    def has_commands(self, row: int) -> bool:
        return bool(self.cmd_n[row] > 0)

    # ----- measurement update -----------------------------------------------------------------

    def update(
        self,
        team: np.ndarray,
        ids: np.ndarray,
        xy: np.ndarray,
        theta: np.ndarray,
        t: float,
        counters: Counter[str],
    ) -> None:
        """Apply one camera's robot detections, all captured at time t."""
        if len(ids) == 0:
            return
        rows = (team - 1) * self.n_ids + ids
        if len(rows) > 1 and len(np.unique(rows)) != len(rows):
            rows, xy, theta = self._resolve_duplicates(rows, xy, theta, counters)
        alive = self.alive[rows]
        if not alive.all():
            self._start(rows[~alive], xy[~alive], theta[~alive], t)
        if alive.any():
            self._correct(rows[alive], xy[alive], theta[alive], t, counters)

    def _resolve_duplicates(self, rows, xy, theta, counters):
        """Two detections with one id in one camera: keep the one nearer the track."""
        keep = np.ones(len(rows), bool)
        uniq, inverse, counts = np.unique(rows, return_inverse=True, return_counts=True)
        for k in np.flatnonzero(counts > 1):
            idx = np.flatnonzero(inverse == k)
            r = uniq[k]
            if self.alive[r]:
                d = np.linalg.norm(xy[idx] - self.pos[r], axis=1)
                best = idx[np.argmin(d)]
            else:
                best = idx[0]
            keep[idx] = False
            keep[best] = True
            counters["robot_duplicate_id"] += len(idx) - 1
        return rows[keep], xy[keep], theta[keep]

    def _start(self, rows: np.ndarray, xy: np.ndarray, theta: np.ndarray, t: float) -> None:
        r = self._r_pos
        self.xm[rows] = 0.0
        self.xm[rows, :, :, 0] = xy[:, None, :]
        p0 = np.diag([r, 1.0, 4.0])  # velocity unknown (1 m/s std), acceleration 2 m/s^2
        self.pm[rows] = p0
        self.pm[rows, _CV, :, 2, 2] = 0.0
        self.mu[rows] = (0.5, 0.5)
        self._combine(rows)
        self.th[rows] = np.where(np.isnan(theta), 0.0, theta)
        self.om[rows] = 0.0
        self.pa[rows, 0] = np.where(np.isnan(theta), 10.0, self._noise[1])
        self.pa[rows, 1] = 0.0
        self.pa[rows, 2] = 25.0  # 5 rad/s std
        self.t[rows] = t
        self.alive[rows] = True
        self.confirmed[rows] = self.cfg.confirm_hits <= 1
        self.first_seen[rows] = t
        self.last_seen[rows] = t
        self.hits[rows] = 1
        self.alt_count[rows] = 0
        self.visibility[rows] = 1.0
        self.bias_a[rows] = 0.0
        self.man_a[rows] = False
        self.man_a_votes[rows] = 0

    def _combine(self, rows: np.ndarray) -> None:
        """The combined estimate of the IMM for `rows` (mixture mean, x-axis variance)."""
        mu = self.mu[rows]
        xm = self.xm[rows]
        x = np.einsum("km,kmad->kad", mu, xm)
        self.pos[rows] = x[:, :, 0]
        self.vel[rows] = x[:, :, 1]
        self.acc[rows] = x[:, :, 2]
        spread = xm[:, :, 0, 0] - x[:, None, 0, 0]
        self.pos_var[rows] = np.einsum("km,km->k", mu, self.pm[rows, :, 0, 0, 0] + spread**2)

    def _correct(
        self,
        rows: np.ndarray,
        xy: np.ndarray,
        theta: np.ndarray,
        t: float,
        counters: Counter[str],
    ) -> None:
        acc = self._noise_acc
        acc[:] = 0.0
        ok = kn.correct(
            rows.astype(np.int64),
            np.ascontiguousarray(xy, dtype=np.float64),
            np.ascontiguousarray(theta, dtype=np.float64),
            float(t),
            self.xm,
            self.pm,
            self.mu,
            self.pos,
            self.vel,
            self.acc,
            self.pos_var,
            self.th,
            self.om,
            self.pa,
            self.t,
            self.last_seen,
            self.hits,
            self.confirmed,
            self.alt_count,
            self.bias_a,
            self.man_a,
            self.man_a_since,
            self.man_a_votes,
            self.cmd_t,
            self.cmd_v,
            self.cmd_n,
            self._noise,
            self.params,
            acc,
        )
        if not ok.all():
            self._outliers(rows[~ok], xy[~ok], theta[~ok], t, counters)
        cfg = self.cfg
        if cfg.estimate_noise:
            if acc[kn.N_POS_N] > 0:
                w = min(1.0, cfg.noise_rate * acc[kn.N_POS_N])
                lo, hi = cfg.noise_pos_range
                r = self._noise[0]
                r += w * (acc[kn.N_POS_SUM] / acc[kn.N_POS_N] - r)
                self._noise[0] = min(max(r, lo * lo), hi * hi)
            if acc[kn.N_TH_N] > 0:
                w = min(1.0, cfg.noise_rate * acc[kn.N_TH_N])
                lo, hi = cfg.noise_angle_range
                r = self._noise[1]
                r += w * (acc[kn.N_TH_SUM] / acc[kn.N_TH_N] - r)
                self._noise[1] = min(max(r, lo * lo), hi * hi)

    def _outliers(self, rows, xy, theta, t, counters: Counter[str]) -> None:
        cfg = self.cfg
        counters["robot_outlier"] += len(rows)
        same = (np.linalg.norm(xy - self.alt_pos[rows], axis=1) <= cfg.reinit_radius) & (
            self.alt_count[rows] > 0
        )
        fresh = t > self.alt_t[rows] + 1e-4
        self.alt_count[rows] = np.where(same, self.alt_count[rows] + fresh, 1)
        self.alt_pos[rows] = xy
        self.alt_t[rows] = t
        again = self.alt_count[rows] >= cfg.reinit_hits
        if not again.any():
            return
        for j in np.flatnonzero(again):
            row = int(rows[j])
            # An id misread as another robot's: that place is taken; do not jump there.
            others = self.alive & self.confirmed
            others[row] = False
            if others.any():
                d = np.linalg.norm(self.pos[others] - xy[j], axis=1)
                if d.min() < 0.12:
                    continue
            counters["robot_reinit"] += 1
            keep_hits = self.hits[row]
            self._start(np.array([row]), xy[j : j + 1], theta[j : j + 1], t)
            self.hits[row] = keep_hits
            self.confirmed[row] = True

    # ----- per frame ----------------------------------------------------------------------------

    def end_cycle(self, t: float, cycle_start: float, counters: Counter[str]) -> None:
        """Visibility averages and dropping of lost tracks, once per vision frame."""
        cfg = self.cfg
        if not self.alive.any():
            return
        seen = self.last_seen >= cycle_start - 1e-6
        a = min(1.0, max(t - self._last_cycle_t, 1e-3) / cfg.visibility_time)
        self._last_cycle_t = t
        self.visibility = np.where(self.alive, self.visibility * (1.0 - a) + a * seen, 0.0)
        lost = self.alive & (t - self.last_seen > cfg.drop_after)
        # an unconfirmed track that got no second look in time was a misread
        lost |= self.alive & ~self.confirmed & (t - self.first_seen > 0.3)
        if lost.any():
            counters["robot_dropped"] += int(lost.sum())
            self.alive[lost] = False
            self.confirmed[lost] = False

    # ----- output ---------------------------------------------------------------------------

    def reported(self) -> np.ndarray:
        """Rows of tracks that are confirmed and alive."""
        return np.flatnonzero(self.alive & self.confirmed)

    def predict(self, rows: np.ndarray, t: float) -> tuple[np.ndarray, ...]:
        """(pos, theta, vel, omega) of `rows` at time t, without changing the filters.

        Our robots follow their commands (replay); the others keep their velocity (and for a
        short while their estimated acceleration), decaying while they are unseen.
        """
        return kn.predict(
            np.asarray(rows, np.int64),
            float(t),
            self.pos,
            self.vel,
            self.acc,
            self.th,
            self.om,
            self.t,
            self.last_seen,
            self.cmd_t,
            self.cmd_v,
            self.cmd_n,
            self.params,
        )

    def pos_std(self, rows: np.ndarray) -> np.ndarray:
        return np.sqrt(self.pos_var[rows])


def _params(cfg: RobotFilterConfig, model: RobotModelConfig) -> np.ndarray:
    p = np.zeros(kn.N_PARAMS)
    p[kn.P_ACCEL_PSD] = cfg.accel_psd
    p[kn.P_ACCEL_PSD_CMD] = cfg.accel_psd_commanded
    p[kn.P_JERK_PSD] = cfg.jerk_psd
    p[kn.P_TO_MAN] = cfg.imm_to_maneuver
    p[kn.P_TO_QUIET] = cfg.imm_to_quiet
    p[kn.P_ALPHA_PSD] = cfg.alpha_psd
    p[kn.P_ALPHA_PSD_MAN] = cfg.alpha_psd_maneuver
    p[kn.P_GATE_MIN] = cfg.gate_min
    p[kn.P_GATE_SIGMAS] = cfg.gate_sigmas
    p[kn.P_VISIBLE_TIMEOUT] = cfg.visible_timeout
    p[kn.P_MAX_SPEED] = model.max_speed
    p[kn.P_COAST_AFTER] = cfg.coast_decay_after
    p[kn.P_COAST_DECAY] = cfg.coast_decay
    p[kn.P_MAN_RATE] = cfg.maneuver_rate
    p[kn.P_MAN_ON] = cfg.maneuver_on
    p[kn.P_MAN_OFF] = cfg.maneuver_off
    p[kn.P_MAN_HOLD] = cfg.maneuver_hold
    p[kn.P_MAN_CONFIRM] = cfg.maneuver_confirm
    p[kn.P_CONFIRM_HITS] = cfg.confirm_hits
    p[kn.P_CMD_IN_FILTER] = 1.0 if model.commands_in_filter else 0.0
    p[kn.P_REPLAY_STEP] = model.replay_step
    p[kn.P_CMD_TIMEOUT] = model.command_timeout
    p[kn.P_MODEL_MAX_SPEED] = model.max_speed
    p[kn.P_MODEL_MAX_OMEGA] = model.max_omega
    p[kn.P_MODEL_ACC] = model.max_acc
    p[kn.P_MODEL_ALPHA] = model.max_alpha
    p[kn.P_ACCEL_HORIZON] = cfg.accel_horizon
    return p
