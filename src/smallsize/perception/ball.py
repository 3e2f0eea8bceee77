"""Ball tracking: candidate tracks, the primary ball, occlusion, dribbling, kicks and chips.

Every ball detection either continues a track (nearest prediction inside its gate) or starts a
candidate. A candidate is confirmed after a few frames; false detections never are. The primary
ball is the one reported; it stays until it has been unseen for a while and a confirmed
candidate is seen instead.

Each track is a Kalman filter on (x, y, vx, vy) whose prediction follows the geometry's
two-phase model (sliding after a kick, then rolling), so a rolling ball's velocity is not pulled
toward zero between frames and its deceleration is not mistaken for noise.

Kicks: when a candidate that started near the primary ball has its second frame and moves fast
away from where the primary ball was, the ball was kicked (or deflected). The kicker is the
robot whose dribbler was at that place facing the direction of motion. The new track becomes
the primary ball, and a `KickAnalyzer` watches the next frames to tell a chip from a flat kick.
A ball that leaves a kicker's face too slowly to call a kick (a chip straight at a far camera
creeps in its image) is watched the same way, and counts as a kick only once it proves a chip.

What a chip fit cannot see in 0.15 s from one camera (a faster, higher flight looks like a
slower, lower one) its kicker tells: our own kick order, or for the other team what its earlier
kicks showed. Per team, the elevations measured from its chips seen through most of their flight
refine the chip-elevation prior (a chip plate has one elevation), and the kicks' directions off
their kickers' headings (flat kicks too) say how straight it kicks.

Occlusion and dribbling: a ball held in a robot's dribbler moves with the robot; a ball that
vanishes next to a robot is assumed hidden by it and moves with it (marked not visible) until it
is seen again.
"""

from __future__ import annotations

import math
from collections import Counter, deque
from dataclasses import dataclass, replace

import numpy as np

from smallsize.geom.field import BallModel, FieldGeometry
from smallsize.perception.config import BallFilterConfig, KickConfig
from smallsize.perception.detections import CameraFrame
from smallsize.perception.kick import ChipPrior, KickAnalyzer, KickEvent
from smallsize.perception.robots import RobotBank
from smallsize.perception.trajectory import BallTrajectory

DRIBBLER_OFFSET = 0.09  # m, robot centre to the dribbler's contact point (rules: max radius)
# A measurement this far from its track's prediction (chi^2, 2 dof; 3 sigma) is a surprise: a
# few in a row mean the ball no longer follows the track's model (a kick it took unnoticed).
SURPRISE_CHI2 = 11.8


def roll(
    x: float,
    y: float,
    vx: float,
    vy: float,
    dt: float,
    sliding: bool,
    v_switch: float,
    model: BallModel,
) -> tuple[float, float, float, float, bool]:
    """The two-phase model over dt: (x, y, vx, vy, still sliding)."""
    speed = math.hypot(vx, vy)
    if speed < 1e-9 or dt <= 0.0:
        return x, y, vx, vy, sliding
    ux, uy = vx / speed, vy / speed
    s = 0.0
    left = dt
    if sliding and speed > v_switch:
        a = -model.acc_slide
        t_sw = (speed - v_switch) / a if a > 0 else math.inf
        if left < t_sw:
            s = speed * left - 0.5 * a * left * left
            speed -= a * left
            return x + ux * s, y + uy * s, ux * speed, uy * speed, True
        s = speed * t_sw - 0.5 * a * t_sw * t_sw
        speed = v_switch
        left -= t_sw
    a = -model.acc_roll
    t_stop = speed / a if a > 0 else math.inf
    if left >= t_stop:
        s += 0.5 * speed * t_stop
        speed = 0.0
    else:
        s += speed * left - 0.5 * a * left * left
        speed -= a * left
    return x + ux * s, y + uy * s, ux * speed, uy * speed, False


class BallTrack:
    """One ball hypothesis. x and y share one covariance (pp, pv, vv): isotropic noise."""

    __slots__ = (
        "uid",
        "x",
        "y",
        "vx",
        "vy",
        "pp",
        "pv",
        "vv",
        "t",
        "first_seen",
        "last_seen",
        "hits",
        "sliding",
        "v_switch",
        "z",
        "history",
        "surprise",
    )

    def __init__(self, uid: int, x: float, y: float, t: float, r2: float) -> None:
        self.uid = uid
        self.x, self.y, self.vx, self.vy = x, y, 0.0, 0.0
        self.pp, self.pv, self.vv = r2, 0.0, 36.0  # velocity unknown: 6 m/s std
        self.t = t
        self.first_seen = t
        self.last_seen = t
        self.hits = 1
        self.sliding = False
        self.v_switch = 0.0
        self.z = math.nan  # height when a source reports it
        # raw measurements (t, x, y, camera position, z), for the kick analysis
        self.history: deque[tuple] = deque(maxlen=24)
        self.surprise = 0  # frames in a row whose measurement fell far from the prediction

    def predicted(self, t: float, model: BallModel) -> tuple[float, float, float, float]:
        dt = t - self.t
        if dt <= 0.0:
            return self.x + self.vx * dt, self.y + self.vy * dt, self.vx, self.vy
        x, y, vx, vy, _ = roll(
            self.x, self.y, self.vx, self.vy, dt, self.sliding, self.v_switch, model
        )
        return x, y, vx, vy

    def pos_var(self, t: float, q: float) -> float:
        dt = max(t - self.t, 0.0)
        return self.pp + 2.0 * dt * self.pv + dt * dt * self.vv + q * dt**3 / 3.0

    def advance(self, t: float, model: BallModel, q: float) -> None:
        dt = t - self.t
        if dt <= 0.0:
            return
        self.x, self.y, self.vx, self.vy, self.sliding = roll(
            self.x, self.y, self.vx, self.vy, dt, self.sliding, self.v_switch, model
        )
        pp, pv, vv = self.pp, self.pv, self.vv
        self.pp = pp + 2.0 * dt * pv + dt * dt * vv + q * dt**3 / 3.0
        self.pv = pv + dt * vv + q * dt * dt / 2.0
        self.vv = vv + q * dt
        self.t = t

    def correct(
        self, zx: float, zy: float, t: float, r2: float, model: BallModel, q: float
    ) -> None:
        back = min(t - self.t, 0.0)
        self.advance(t, model, q)
        ix = zx - (self.x + self.vx * back)
        iy = zy - (self.y + self.vy * back)
        s = self.pp + r2
        far = (ix * ix + iy * iy) / s > SURPRISE_CHI2
        if t > self.last_seen + 1e-4:
            self.surprise = self.surprise + 1 if far else 0
        kp, kv = self.pp / s, self.pv / s
        self.x += kp * ix
        self.y += kp * iy
        self.vx += kv * ix
        self.vy += kv * iy
        pp, pv, vv = self.pp, self.pv, self.vv
        self.pp = pp * (1.0 - kp)
        self.pv = pv * (1.0 - kp)
        self.vv = vv - kv * pv
        if t > self.last_seen + 1e-4:
            self.hits += 1
        self.last_seen = max(self.last_seen, t)

    def reset_velocity(self, vx: float, vy: float, var: float) -> None:
        self.vx, self.vy = vx, vy
        self.pv = 0.0
        self.vv = var


@dataclass(frozen=True)
class BallEstimate:
    """The primary ball at some time (vision frame)."""

    pos: np.ndarray  # (3,)
    vel: np.ndarray  # (3,)
    visible: bool
    chipped: bool
    last_seen: float
    trajectory: BallTrajectory
    carrier: int | None  # robot row holding the ball in its dribbler
    visibility: float


class BallTracker:
    """All ball tracks and the primary ball; kick and chip detection."""

    MAX_TRACKS = 10

    def __init__(self, cfg: BallFilterConfig, kick_cfg: KickConfig) -> None:
        self.cfg = cfg
        self.kick_cfg = kick_cfg
        self.tracks: list[BallTrack] = []
        self.primary: BallTrack | None = None
        self.carrier: int | None = None  # robot row whose dribbler holds the (visible) ball
        # (robot row, forward, lateral offset): the unseen ball moves with that robot
        self.attach: tuple[int, float, float] | None = None
        self._hold_offset: tuple[float, float] = (0.0, 0.0)
        self.analyzer: KickAnalyzer | None = None
        self.kicks: deque[KickEvent] = deque(maxlen=32)
        self.last_kick: KickEvent | None = None
        self.hops_until = -math.inf  # the ball is in a chip's hops until then
        # the last velocity jump that was not (yet) called a kick: (new primary, t_before,
        # origin, old velocity x, y, the measurements since)
        self._jump: tuple | None = None
        self._hop_traj: BallTrajectory | None = None
        self._uid = 0
        self._r2 = cfg.pos_sigma**2
        self._visibility = 0.0
        self._last_cycle_t = -math.inf
        self.frame_times: deque[float] = deque(maxlen=8)  # recent capture times
        # our robots' recent kick orders: row -> (first and last time it took effect, speed
        # m/s, elevation rad)
        self.kick_orders: dict[int, deque[tuple[float, float, float, float]]] = {}
        # per team (YELLOW, BLUE): the elevations (rad, 1-sigma) measured from its chips seen
        # through most of their flight, the newest last
        self.chip_angles: dict[int, deque[tuple[float, float]]] = {}
        # per team: how far its kicks (flat and chip) left off the kicker's heading (rad)
        self.kick_offsets: dict[int, deque[float]] = {}

    def reset(self) -> None:
        self.__init__(self.cfg, self.kick_cfg)

    def note_kick_order(self, row: int, t: float, speed: float, angle: float) -> None:
        """Our robot `row` was told to kick at `speed` (m/s) and elevation `angle` (rad; 0 is
        flat) from t on (vision clock): the chip fit's prior when it kicks."""
        if not speed > 0.0:
            return
        orders = self.kick_orders.setdefault(row, deque(maxlen=8))
        if orders and orders[-1][2:] == (speed, angle) and t - orders[-1][1] < 0.2:
            orders[-1] = (orders[-1][0], t, speed, angle)  # repeated until the kick
        else:
            orders.append((t, t, speed, angle))

    def _kick_order(self, row: int, t: float) -> tuple[float, float] | None:
        """(speed, angle) of the order that explains a kick by `row` at t, if any."""
        kc = self.kick_cfg
        for first, last, speed, angle in reversed(self.kick_orders.get(row, ())):
            if first - kc.order_slack <= t <= last + kc.order_window:
                return speed, angle
        return None

    # ----- measurement update -----------------------------------------------------------------

    def update(
        self,
        frame: CameraFrame,
        robots: RobotBank,
        field: FieldGeometry,
        cam_pos: tuple[float, float, float] | None,
        counters: Counter[str],
    ) -> None:
        t = frame.t_capture
        if not self.frame_times or t > self.frame_times[-1] + 1e-4:
            self.frame_times.append(t)
        xy, z = frame.ball_xy, frame.ball_z
        if len(xy) == 0:
            return
        model = field.ball_model
        q = self.cfg.accel_psd
        free = np.ones(len(xy), bool)
        in_flight = False
        spawn_block = None
        an = self.analyzer
        if an is not None and an.active:
            taken = an.offer(t, cam_pos, xy, z)
            in_flight = an.status == "chip"
            if in_flight:
                free &= ~taken  # the flight owns these; the ground tracks do not see them
            else:
                spawn_block = taken  # may update the kicked ball's track, never spawn
        hops = t < self.hops_until
        r2 = self._r2 if not hops else max(self._r2, 0.03**2)
        # association: each track takes at most one detection of this camera
        assigned = np.full(len(xy), -1)
        if self.tracks and free.any():
            cands = []
            for k, tr in enumerate(self.tracks):
                if in_flight and tr is self.primary:
                    continue
                # a young track stays with its cameras: a ball in the air is projected
                # elsewhere by each camera, and mixing them makes up a velocity
                if (
                    tr.hits < self.cfg.confirm_hits
                    and tr is not self.primary
                    and tr.history
                    and cam_pos not in {h[3] for h in tr.history}
                ):
                    continue
                px, py, _, _ = tr.predicted(t, model)
                s = tr.pos_var(t, q) + r2
                gate = max(self.cfg.gate_min, self.cfg.gate_sigmas * math.sqrt(s))
                if hops and tr is self.primary:
                    gate = max(gate, 0.25)
                unseen = t - tr.last_seen - self.cfg.visible_timeout
                if unseen > 0:
                    gate = min(gate + self.cfg.gate_growth * unseen, self.cfg.gate_max)
                if tr is self.primary and self.attach is not None:
                    ax, ay = self._attached_xy(robots, t)
                    d_att = np.hypot(xy[:, 0] - ax, xy[:, 1] - ay)
                else:
                    d_att = None
                d = np.hypot(xy[:, 0] - px, xy[:, 1] - py)
                if d_att is not None:
                    d = np.minimum(d, d_att)
                for j in np.flatnonzero(free & (d <= gate)):
                    cands.append((float(d[j]) / gate, k, int(j)))
            cands.sort()
            used: set[int] = set()
            for _, k, j in cands:
                if assigned[j] >= 0 or k in used:
                    continue
                assigned[j] = k
                used.add(k)
        new_second_hits: list[BallTrack] = []
        for j in np.flatnonzero(assigned >= 0):
            tr = self.tracks[int(assigned[j])]
            before = tr.hits
            if tr is self.primary and self.attach is not None:
                # seen again after hiding next to a robot: restart from where it is
                tr.x, tr.y = float(xy[j, 0]), float(xy[j, 1])
                tr.t = max(tr.t, t)
                tr.reset_velocity(0.0, 0.0, 4.0)
                tr.pp = r2
                self.attach = None
            if tr is self.primary and self.cfg.estimate_noise and not hops:
                self._learn_noise(tr, float(xy[j, 0]), float(xy[j, 1]), t, model, q)
            tr.correct(float(xy[j, 0]), float(xy[j, 1]), t, r2, model, q)
            tr.history.append((t, float(xy[j, 0]), float(xy[j, 1]), cam_pos, float(z[j])))
            if not math.isnan(z[j]):
                tr.z = float(z[j])
            if tr.hits == 2 and before == 1:
                new_second_hits.append(tr)
        # the rest start candidates (unless they belong to a kicked ball being analysed)
        for j in np.flatnonzero((assigned < 0) & free):
            if spawn_block is not None and spawn_block[j]:
                continue
            tr = self._spawn(float(xy[j, 0]), float(xy[j, 1]), t, z[j])
            tr.history.append((t, float(xy[j, 0]), float(xy[j, 1]), cam_pos, float(z[j])))
        for tr in new_second_hits:
            if tr is not self.primary and tr in self.tracks:
                self._check_kick(tr, robots, field, counters)
        p = self.primary
        if (
            p is not None
            and p.surprise >= 2
            and p.last_seen == t
            and not in_flight
            and self.attach is None
            and (self.analyzer is None or not self.analyzer.active)
        ):
            self._check_creep(robots, field, counters)
        if self.primary is not None and self.primary.last_seen == t and not in_flight:
            self._update_carrier(robots, t)

    def _learn_noise(
        self, tr: BallTrack, zx: float, zy: float, t: float, model: BallModel, q: float
    ) -> None:
        """Running estimate of the detection noise from a resting ball's innovations."""
        if tr.hits < 20 or math.hypot(tr.vx, tr.vy) > 0.05:
            return
        px, py, _, _ = tr.predicted(t, model)
        r = self._r2
        sample = 0.5 * ((zx - px) ** 2 + (zy - py) ** 2) - tr.pos_var(t, q)
        sample = min(max(sample, 0.0), 9.0 * r)
        lo, hi = self.cfg.noise_range
        r += self.cfg.noise_rate * (sample - r)
        self._r2 = min(max(r, lo * lo), hi * hi)

    @property
    def noise(self) -> float:
        """Current estimate of the ball detection noise (m, std)."""
        return math.sqrt(self._r2)

    def _spawn(self, x: float, y: float, t: float, z: float) -> BallTrack:
        self._uid += 1
        tr = BallTrack(self._uid, x, y, t, self._r2)
        if not math.isnan(z):
            tr.z = float(z)
        if len(self.tracks) >= self.MAX_TRACKS:
            # forget the weakest candidate (fewest hits, oldest sighting)
            cands = [c for c in self.tracks if c is not self.primary]
            worst = min(cands, key=lambda c: (c.hits, c.last_seen))
            self.tracks.remove(worst)
        self.tracks.append(tr)
        return tr

    # ----- kicks ------------------------------------------------------------------------------

    def _check_kick(
        self, tr: BallTrack, robots: RobotBank, field: FieldGeometry, counters: Counter[str]
    ) -> None:
        """tr just had its second frame: is it the primary ball after a velocity change (a
        kick when a robot's kicker was there, a deflection otherwise)?"""
        kc = self.kick_cfg
        p = self.primary
        t1, x1, y1 = tr.history[0][:3]
        speed = math.hypot(tr.vx, tr.vy)
        if speed < 1e-6:
            return
        ux, uy = tr.vx / speed, tr.vy / speed
        if p is None or (t1 - p.last_seen > 0.3 and self.attach is None):
            # no ball known before (hidden behind the kicker, or just placed): a kick only if
            # the track comes out of a robot's dribbler
            self._kick_from_nowhere(tr, robots, field, counters, speed, ux, uy, t1, x1, y1)
            return
        if p.last_seen >= t1 - 1e-6:
            # The primary is still seen. By other cameras only, at a place that now differs
            # from this track's, it is one ball in the air: each camera projects it elsewhere.
            mine = {h[3] for h in tr.history}
            theirs = {h[3] for h in p.history if h[0] >= t1 - 1e-6}
            if not theirs or mine & theirs or None in mine:
                return  # another ball
            split = True
        else:
            split = False
        # where the ball was: held by a robot, or the primary's estimate
        if self.attach is not None:
            ox, oy = self._attached_xy(robots, t1)
            ovx = ovy = 0.0
        else:
            ox, oy, ovx, ovy = p.predicted(p.last_seen, field.ball_model)
        # The first frames of a kick may still have fallen in the primary's gate (a slow chip
        # toward a camera hardly moves in its image at first): find where it left its path.
        t_before, origin, extra, v_path = self._departure(p, t1)
        if origin is not None and self.attach is None:
            # (its velocity on that path: the frames it took of the kicked ball bent its own)
            ox, oy = origin
            ovx, ovy = float(v_path[0]), float(v_path[1])
        jump = self._jump
        if jump is not None and jump[0] is p and t1 - jump[1] <= kc.max_absorbed + 0.05:
            # p is itself the kicked ball, taken on a moment ago when its image still moved
            # too slowly to call a kick (a chip toward a camera): it left from where the ball
            # was before that
            t_before, (ox, oy), ovx, ovy = jump[1], jump[2], jump[3], jump[4]
            extra = [*jump[5], *p.history]
        if self.attach is None:
            # near where the primary was expected, or within a kick's reach of where it left
            ex, ey, _, _ = p.predicted(t1, field.ball_model)
            reach = self.cfg.jump_radius + self.kick_cfg.max_speed * max(t1 - t_before, 0.0)
            if (
                math.hypot(x1 - ex, y1 - ey) > self.cfg.jump_radius
                and math.hypot(x1 - ox, y1 - oy) > reach
            ):
                return
        if split:
            ovx = ovy = 0.0
            extra += [h for h in p.history if h[0] >= t1 - 1e-6]
        self._jump = (tr, t_before, (ox, oy), ovx, ovy, tuple(extra))
        # Other new tracks that left the same place at the same time are the same ball seen by
        # other cameras (each projects a ball in the air elsewhere): one ball, merged.
        siblings = [
            c
            for c in self.tracks
            if c is not tr
            and c is not p
            and c.history
            and abs(c.history[0][0] - t1) < 1.5 / 60.0
            and math.hypot(c.history[0][1] - ox, c.history[0][2] - oy) < self.cfg.jump_radius
        ]
        # the primary ball, changed: adopt the track
        for c in (p, *siblings):
            if c in self.tracks:
                self.tracks.remove(c)
        for c in siblings:
            extra += list(c.history)
        self.primary = tr
        self.attach = None
        self.carrier = None
        self.hops_until = -math.inf
        counters["ball_velocity_jumps"] += 1
        # a kick: fast, away from where the ball was, out of a robot's dribbler
        for cand in (tr, *siblings):
            v = math.hypot(cand.vx, cand.vy)
            dv = math.hypot(cand.vx - ovx, cand.vy - ovy)
            # slower: a push, or a chip toward a far camera (its image creeps at first)
            slow = v < kc.min_speed or dv < kc.min_speed_change
            if v < 1e-6 or (slow and not (kc.slow_chip_watch and dv >= kc.creep_speed_change)):
                continue
            cx, cy = cand.vx / v, cand.vy / v
            c1, cx1, cy1 = cand.history[0][:3]
            rx, ry = cx1 - ox, cy1 - oy
            along = rx * cx + ry * cy
            lat = abs(rx * cy - ry * cx)
            # (the old track may have taken a frame or two of the kicked ball unnoticed)
            travel = v * (max(c1 - t_before, 0.0) + 2.0 / 60.0) + 0.05
            if along < -0.05 or along > travel or lat > 0.06 + 0.2 * max(along, 0.0):
                continue
            t_kick = min(max(c1 - max(along, 0.0) / v, t_before - 2.0 / 60.0), c1)
            t_before = min(t_before, t_kick)
            kicker = self._find_kicker(robots, ox, oy, cx, cy, t_kick)
            if kicker is None:
                continue
            tentative = False
            if slow:
                _, _, v_kicker, _ = robots.predict(np.array([kicker]), t_kick)
                if math.hypot(cand.vx - v_kicker[0, 0], cand.vy - v_kicker[0, 1]) < (
                    kc.creep_speed_change
                ):
                    continue  # it moves with the robot: dribbled, not kicked
                tentative = self._kick_order(kicker, t_kick) is None
            self._start_kick(
                tr,
                robots,
                field,
                counters,
                kicker,
                t_kick,
                t_before,
                t1,
                ox,
                oy,
                ovx,
                ovy,
                extra,
                tentative=tentative,
            )
            return

    def _departure(self, p: BallTrack, t1: float):
        """(t_before, origin, absorbed, old velocity): the last measurement of the old ball on
        its path (constant velocity fitted to its older measurements), where it was, the
        measurements after it that the old track took although the ball had left, and the
        velocity on that path."""
        hist = [h for h in p.history if h[0] < t1 - 1e-6]
        if len(hist) < 3:
            return p.last_seen, None, [], np.zeros(2)
        newest = hist[-1][0]
        # its path: constant velocity over the recent past (not a stale sighting before a gap)
        old = [h for h in hist if newest - 0.3 <= h[0] <= newest - 0.08] or hist[-3:-1]
        tt = np.array([h[0] for h in old])
        xy = np.array([(h[1], h[2]) for h in old])
        if len(old) >= 3 and np.ptp(tt) > 1e-3:
            a = np.vstack([np.ones_like(tt), tt - tt[-1]]).T
            coef = np.linalg.lstsq(a, xy, rcond=None)[0]
            p0, v0 = coef[0], coef[1]
        else:
            p0, v0 = xy.mean(axis=0), np.zeros(2)
        thresh = max(4.0 * math.sqrt(2.0 * self._r2), 0.004)
        t_ref = tt[-1]
        cut = len(hist)
        for i in range(len(hist) - 1, -1, -1):
            t, x, y = hist[i][:3]
            ex, ey = p0 + v0 * (t - t_ref)
            if math.hypot(x - ex, y - ey) > thresh:
                cut = i
            else:
                break
        # the old track takes a frame or two of a kicked ball, not more: a longer run off its
        # path is its own model failing (a ball that was still settling), not the kick
        while cut < len(hist) and hist[cut][0] < t1 - self.kick_cfg.max_absorbed:
            cut += 1
        if 0 < cut < len(hist):
            # ...and of what is left, only the frames away from where the ball just was (a
            # ball jiggling at a robot's face bends its path fit, not a kick)
            rx, ry = np.median(np.array([(h[1], h[2]) for h in hist[max(cut - 3, 0) : cut]]), 0)
            while cut < len(hist) and math.hypot(hist[cut][1] - rx, hist[cut][2] - ry) <= thresh:
                cut += 1
        if cut == len(hist):
            return p.last_seen, None, [], v0
        t_before = hist[cut - 1][0] if cut > 0 else hist[0][0] - 1.0 / 60.0
        origin = tuple(p0 + v0 * (t_before - t_ref))
        return t_before, origin, list(hist[cut:]), v0

    def _check_creep(self, robots: RobotBank, field: FieldGeometry, counters) -> None:
        """The primary itself followed a kicked ball (a chip toward a camera: its image creeps
        away, inside the gate, and no new track starts): a kick when its last frames left the
        old path out of a robot's dribbler."""
        kc = self.kick_cfg
        p = self.primary
        assert p is not None
        t_before, origin, absorbed, v_old = self._departure(p, p.last_seen + 1e-3)
        frames = sorted({round(h[0], 4) for h in absorbed})
        if origin is None or not 2 <= len(frames) <= 4:
            return  # (a longer run off the path is the track's model failing, not a kick)
        tt = np.array([h[0] for h in absorbed])
        xy = np.array([(h[1], h[2]) for h in absorbed])
        if np.ptp(tt) < 1e-3:
            return
        a = np.vstack([np.ones_like(tt), tt - tt[0]]).T
        v = np.linalg.lstsq(a, xy, rcond=None)[0][1]
        speed = float(math.hypot(v[0], v[1]))
        if speed < 1e-6 or math.hypot(*(v - v_old)) < kc.creep_speed_change:
            return
        ox, oy = origin
        ux, uy = v / speed
        kicker = self._find_kicker(robots, ox, oy, ux, uy, t_before)
        if kicker is None:
            return
        _, _, v_kicker, _ = robots.predict(np.array([kicker]), t_before)
        if math.hypot(*(v - v_kicker[0])) < kc.creep_speed_change:
            return  # it moves with the robot: dribbled, not kicked
        tentative = speed < kc.min_speed and self._kick_order(kicker, t_before) is None
        if tentative and not kc.slow_chip_watch:
            return  # slow: a push, unless we ordered this robot to kick
        p.reset_velocity(float(v[0]), float(v[1]), 0.25)
        self.carrier = None
        counters["ball_velocity_jumps"] += 1
        # slow without our order: a push, or a chip straight at a far camera; a kick only
        # once its flight shows
        self._start_kick(
            p,
            robots,
            field,
            counters,
            kicker,
            t_before,
            t_before,
            float(tt.min()),
            ox,
            oy,
            float(v_old[0]),
            float(v_old[1]),
            history=absorbed,
            tentative=tentative,
        )

    def _kick_from_nowhere(self, tr, robots, field, counters, speed, ux, uy, t1, x1, y1) -> None:
        kc = self.kick_cfg
        if speed < kc.min_speed:
            return
        rows = robots.reported()
        if len(rows) == 0:
            return
        # the frame before this track's first: the kick happened after it, or at most shortly
        # before (the ball was hidden)
        earlier = [ft for ft in self.frame_times if ft < t1 - 1e-4]
        t_before = earlier[-1] if earlier else t1 - 1.0 / 60.0
        pos, th, _, _ = robots.predict(rows, t_before)
        c, s = np.cos(th), np.sin(th)
        reach = 0.08 + field.ball_radius
        ox = pos[:, 0] + reach * c
        oy = pos[:, 1] + reach * s
        rx, ry = x1 - ox, y1 - oy
        along = rx * ux + ry * uy
        lat = np.abs(rx * uy - ry * ux)
        travel = speed * (t1 - t_before + 1.0 / 60.0) + 0.05
        ok = (along > -0.03) & (along < travel) & (lat < 0.05 + 0.1 * np.maximum(along, 0.0))
        ok &= c * ux + s * uy >= math.cos(kc.kicker_angle)
        if not ok.any():
            return
        j = int(np.flatnonzero(ok)[np.argmin(lat[ok])])
        p = self.primary
        if p is not None and p in self.tracks:
            self.tracks.remove(p)
        self.primary = tr
        self.attach = None
        self.carrier = None
        self.hops_until = -math.inf
        counters["ball_velocity_jumps"] += 1
        t_kick = min(max(t1 - max(float(along[j]), 0.0) / speed, t_before), t1)
        self._start_kick(
            tr,
            robots,
            field,
            counters,
            int(rows[j]),
            t_kick,
            t_before,
            t1,
            float(ox[j]),
            float(oy[j]),
            0.0,
            0.0,
        )

    def _start_kick(
        self,
        tr,
        robots,
        field,
        counters,
        kicker,
        t_kick,
        t_before,
        t1,
        ox,
        oy,
        ovx,
        ovy,
        extra=(),
        history=None,
        tentative=False,
    ) -> None:
        speed = math.hypot(tr.vx, tr.vy)
        tr.sliding = True
        tr.v_switch = field.ball_model.k_switch * speed
        frames = sum(1 for ft in self.frame_times if t_kick < ft <= tr.last_seen + 1e-6)
        event = KickEvent(
            t=t_kick,
            pos=np.array([ox, oy]),
            vel=np.array([tr.vx, tr.vy, 0.0]),
            robot=robots.team_id(kicker),
            chip=False,
            t_detected=tr.last_seen,
            frames_to_detect=max(frames, 1),
            trajectory=None,
        )
        self.analyzer = KickAnalyzer(
            event,
            t_before,
            t1,
            np.array([ovx, ovy]),
            self.kick_cfg,
            math.sqrt(self._r2),
            field.ball_model,
            field.chip_model,
            self.cfg.min_hop_height,
            field.ball_radius,
            prior=self._chip_prior(robots, kicker, t_kick),
            frame_period=self._frame_period(),
            tentative=tentative,
        )
        seen = set()
        for tt, gx, gy, cam, mz in (*(tr.history if history is None else history), *extra):
            key = (round(tt, 4), cam)
            if cam is not None and key not in seen:  # each camera's frame once
                seen.add(key)
                self.analyzer.add(tt, np.array([gx, gy]), cam, mz)
        self._jump = None
        if tentative:
            counters["slow_departures"] += 1
        else:
            self._report_kick(self.analyzer.event, counters)

    def _report_kick(self, event: KickEvent, counters: Counter[str]) -> None:
        counters["kicks_detected"] += 1
        self.last_kick = event
        self.kicks.append(event)

    def _chip_prior(self, robots: RobotBank, row: int, t: float) -> ChipPrior:
        """What the kicker says of a chip: its heading and velocity, and our own order."""
        kc = self.kick_cfg
        _, th, vel, _ = robots.predict(np.array([row]), t)
        heading = np.array([math.cos(th[0]), math.sin(th[0])])
        base = (float(vel[0, 0]), float(vel[0, 1]))
        order = self._kick_order(row, t)
        if order is not None and order[1] > 0.0:
            speed, angle = order
            return ChipPrior(
                heading,
                kc.heading_prior_sigma,
                base,
                angle,
                kc.order_angle_sigma,
                speed,
                kc.order_speed_sigma * speed,
            )
        team = robots.team_id(row)[0]
        angle, angle_sigma = self.chip_angle(team)
        return ChipPrior(heading, self.kick_direction_sigma(team), base, angle, angle_sigma)

    def kick_direction_sigma(self, team: int) -> float:
        """How far (rad, 1-sigma) a kick by `team` may leave off its kicker's heading: the
        configured default until a few of its kicks were measured, then their scatter (an
        upper 95 % bound of it, so that a few lucky kicks do not make it overconfident), at
        least heading_sigma_min."""
        kc = self.kick_cfg
        seen = self.kick_offsets.get(team)
        if not seen or len(seen) < kc.learn_min_kicks:
            return kc.heading_prior_sigma
        r = np.array(seen)
        r = r[np.abs(r) <= kc.heading_outlier]  # (a deflection, a misread kicker)
        n = len(r)
        if n < kc.learn_min_kicks:
            return kc.heading_prior_sigma
        # chi^2 with n dof, lower 5 % point (Wilson-Hilferty)
        k = 2.0 / (9.0 * n)
        chi2_lo = n * max(1.0 - k - 1.645 * math.sqrt(k), 0.05) ** 3
        upper = math.sqrt(float(r @ r) / chi2_lo)
        return min(max(upper, kc.heading_sigma_min), kc.heading_prior_sigma)

    def chip_angle(self, team: int) -> tuple[float, float]:
        """(elevation, 1-sigma) expected of the next chip by `team` (rad): the configured prior
        refined by the elevations measured from that team's chips (a Gaussian on the team's
        elevation; each chip scatters about it by chip_angle_spread). Measurements far from
        the others (a misfit, a deflection) count for nothing."""
        kc = self.kick_cfg
        spread2 = kc.chip_angle_spread**2
        seen = self.chip_angles.get(team)
        mean, var = kc.chip_angle_prior, kc.chip_angle_prior_sigma**2
        if seen:
            ys = np.array([y for y, _ in seen])
            vs = np.array([sd * sd for _, sd in seen]) + spread2
            keep = np.ones(len(ys), bool)
            for _ in range(2):  # the weighted mean, then again without the outliers
                w = keep / vs
                m = (mean / var + float(w @ ys)) / (1.0 / var + float(w.sum()))
                keep = np.abs(ys - m) <= 3.5 * np.sqrt(vs)
                if len(ys) < 3:
                    break
            w = keep / vs
            var_post = 1.0 / (1.0 / var + float(w.sum()))
            mean = var_post * (mean / var + float(w @ ys))
            var = var_post
        return mean, math.sqrt(var + spread2)

    def _learn_chip(self, an: KickAnalyzer, counters: Counter[str]) -> None:
        """A chip seen through most of its flight tells its team's chip elevation and how
        straight its kicks leave."""
        kc = self.kick_cfg
        robot = an.event.robot
        if robot is None:
            return
        got = an.measured_chip()
        if got is None:
            return
        angle, angle_sd, off, off_sd = got
        if angle_sd <= kc.learn_max_sigma:
            seen = self.chip_angles.setdefault(robot[0], deque(maxlen=kc.learn_samples))
            seen.append((angle, angle_sd))
            counters["chip_angles_learned"] += 1
        self._learn_offset(robot[0], off, off_sd)

    def _learn_offset(self, team: int, off: float, sd: float) -> None:
        kc = self.kick_cfg
        if sd <= kc.heading_sigma_min:
            seen = self.kick_offsets.setdefault(team, deque(maxlen=kc.learn_kicks))
            seen.append(off)

    def _frame_period(self) -> float:
        ft = self.frame_times
        if len(ft) < 3:
            return 1.0 / 60.0
        return float(min(max(np.median(np.diff(np.asarray(ft))), 1.0 / 120.0), 1.0 / 30.0))

    def _find_kicker(
        self, robots: RobotBank, ox: float, oy: float, ux: float, uy: float, t: float
    ) -> int | None:
        rows = robots.reported()
        if len(rows) == 0:
            return None
        pos, th, _, _ = robots.predict(rows, t)
        c, s = np.cos(th), np.sin(th)
        dx = pos[:, 0] + DRIBBLER_OFFSET * c - ox
        dy = pos[:, 1] + DRIBBLER_OFFSET * s - oy
        dist = np.hypot(dx, dy)
        facing = c * ux + s * uy
        ok = (dist <= self.kick_cfg.kicker_distance) & (
            facing >= math.cos(self.kick_cfg.kicker_angle)
        )
        if not ok.any():
            return None
        j = np.flatnonzero(ok)[np.argmin(dist[ok])]
        return int(rows[j])

    # ----- dribbling and occlusion --------------------------------------------------------------

    def _update_carrier(self, robots: RobotBank, t: float) -> None:
        p = self.primary
        assert p is not None
        rows = robots.reported()
        self.carrier = None
        if len(rows) == 0:
            return
        d = robots.pos[rows] - (p.x, p.y)
        near = np.einsum("ij,ij->i", d, d) < 0.04
        if not near.any():
            return
        cfg = self.cfg
        rows = rows[near]
        th = robots.th[rows]
        c, s = np.cos(th), np.sin(th)
        rx = p.x - robots.pos[rows, 0]
        ry = p.y - robots.pos[rows, 1]
        fwd = c * rx + s * ry
        lat = -s * rx + c * ry
        rel = np.hypot(p.vx - robots.vel[rows, 0], p.vy - robots.vel[rows, 1])
        lo, hi = cfg.dribbler_forward
        held = (fwd >= lo) & (fwd <= hi) & (np.abs(lat) <= cfg.dribbler_lateral)
        held &= rel <= cfg.dribble_speed
        if held.any():
            j = int(np.argmin(np.where(held, np.abs(lat), np.inf)))
            self.carrier = int(rows[j])
            self._hold_offset = (float(fwd[j]), float(lat[j]))

    def _attached_xy(self, robots: RobotBank, t: float) -> tuple[float, float]:
        assert self.attach is not None
        row, f, lat = self.attach
        pos, th, _, _ = robots.predict(np.array([row]), t)
        c, s = math.cos(th[0]), math.sin(th[0])
        return float(pos[0, 0] + c * f - s * lat), float(pos[0, 1] + s * f + c * lat)

    # ----- per frame --------------------------------------------------------------------------

    def end_cycle(
        self, t: float, robots: RobotBank, field: FieldGeometry, counters: Counter[str]
    ) -> None:
        """Once per vision frame: kick analysis, flights, candidates, primary, occlusion."""
        cfg = self.cfg
        an = self.analyzer
        if an is not None:
            if an.active:
                an.refit(t)
                if an.tentative:
                    if an.status == "chip":
                        # the slow departure was a chip: a kick, recognised now
                        an.tentative = False
                        an.event = replace(an.event, t_detected=an.event.t_chip_detected or t)
                        self._report_kick(an.event, counters)
                    elif not an.active:
                        an.status = "dropped"  # a push, not a kick
                elif self.last_kick is not None and an.event is not self.last_kick:
                    self._replace_kick(an.event)
            if an.status == "chip" and an.trajectory is not None:
                downs = an.trajectory.touchdowns()
                if downs and t >= downs[0][0]:
                    self._land(an, t, field, counters)
            elif an.status == "aborted":
                counters["chip_flight_aborted"] += 1
                self.analyzer = None
            elif an.status in ("flat", "dropped"):
                if an.status == "flat" and an.event.robot is not None:
                    got = an.measured_flat()
                    if got is not None:
                        self._learn_offset(an.event.robot[0], *got)
                self.analyzer = None
        # candidates
        keep = []
        p = self.primary
        # A confirmed candidate where the primary ball is, moving as it does, is the same ball
        # (two cameras each started a track of a placed ball): it would starve the primary of
        # that camera's frames. Not while a kick is analysed or a chip hops (each camera sees
        # a ball in the air elsewhere; those tracks are kept apart on purpose).
        merge = (
            p is not None
            and (self.analyzer is None or not self.analyzer.active)
            and t >= self.hops_until
            and self.attach is None
        )
        for tr in self.tracks:
            if tr is p:
                keep.append(tr)
                continue
            if t - tr.last_seen > cfg.candidate_drop_after:
                continue
            if tr.hits < cfg.confirm_hits and t - tr.first_seen > 0.3:
                continue
            if merge and tr.hits >= cfg.confirm_hits and self._same_ball(tr, p, t, field):
                counters["ball_duplicate"] += 1
                continue
            keep.append(tr)
        self.tracks = keep
        p = self.primary
        flying = self._flying()
        # An unseen primary gives way to a confirmed ball seen now, also when it is thought hidden
        # by a robot (attached): a ball seen elsewhere says it was moved (a referee placing it),
        # not hidden; the attach guess would carry a ghost away with that robot.
        if p is None or (t - p.last_seen > cfg.switch_after and not flying):
            best = None
            for tr in self.tracks:
                if tr is p or tr.hits < cfg.confirm_hits or t - tr.last_seen > cfg.visible_timeout:
                    continue
                if best is None or (tr.hits, tr.last_seen) > (best.hits, best.last_seen):
                    best = tr
            if best is not None:
                if p is not None:
                    counters["ball_switch"] += 1
                    if p in self.tracks:
                        self.tracks.remove(p)
                self.primary = best
                self.attach = None
                self.carrier = None
                self.hops_until = -math.inf
                self.analyzer = None
                p = best
        if p is not None and not flying:
            unseen = t - p.last_seen
            if unseen > cfg.visible_timeout and self.attach is None and unseen < 0.5:
                self._maybe_attach(robots, p)
            if self.attach is not None and unseen > cfg.attach_timeout:
                # released: leave it where it was last put
                x, y = self._attached_xy(robots, p.last_seen + cfg.attach_timeout)
                p.x, p.y, p.vx, p.vy = x, y, 0.0, 0.0
                p.t = max(p.t, p.last_seen + cfg.attach_timeout)
                self.attach = None
        dt = t - self._last_cycle_t if math.isfinite(self._last_cycle_t) else 1.0 / 60.0
        self._last_cycle_t = t
        a = min(1.0, max(dt, 1e-3) / 0.1)
        seen = p is not None and t - p.last_seen <= 1e-4 + 0.5 * dt
        self._visibility = self._visibility * (1.0 - a) + a * float(seen)
        if self.last_kick is not None:
            traj = self.last_kick.trajectory
            stop = traj.stop_time if traj is not None else self.last_kick.t + 1.0
            if t > min(stop, self.last_kick.t + self.kick_cfg.report_time) or (
                self.carrier is not None and t - self.last_kick.t > 0.2
            ):
                self.last_kick = None

    def _same_ball(self, a: BallTrack, b: BallTrack, t: float, field: FieldGeometry) -> bool:
        """Two tracks, both seen just now, at one place with one velocity."""
        if min(a.last_seen, b.last_seen) < t - self.cfg.visible_timeout:
            return False
        ax, ay, avx, avy = a.predicted(t, field.ball_model)
        bx, by, bvx, bvy = b.predicted(t, field.ball_model)
        near = max(self.cfg.gate_min, 3.0 * math.sqrt(a.pp + b.pp + 2.0 * self._r2))
        return math.hypot(ax - bx, ay - by) <= near and math.hypot(avx - bvx, avy - bvy) <= 0.3

    def _replace_kick(self, event: KickEvent) -> None:
        self.last_kick = event
        if self.kicks:
            self.kicks[-1] = event

    def _land(self, an: KickAnalyzer, t: float, field: FieldGeometry, counters) -> None:
        """The chip's first touchdown has passed: back to the ground filter, hops marked."""
        traj = an.trajectory
        assert traj is not None
        pos = traj.position(t)
        vel = traj.velocity(t)
        p = self.primary
        if p is None:
            p = self._spawn(float(pos[0]), float(pos[1]), t, math.nan)
            p.hits = self.cfg.confirm_hits
            self.primary = p
        p.x, p.y = float(pos[0]), float(pos[1])
        p.t = t
        p.reset_velocity(float(vel[0]), float(vel[1]), 0.09)
        p.pp = 0.02**2
        p.last_seen = max(p.last_seen, t)
        p.sliding = False
        self.hops_until = traj.flight_end()
        self._hop_traj = traj
        self.analyzer = None
        counters["chips_landed"] += 1
        self._learn_chip(an, counters)

    def _flying(self) -> bool:
        an = self.analyzer
        return an is not None and an.status == "chip" and an.trajectory is not None

    def _maybe_attach(self, robots: RobotBank, p: BallTrack) -> None:
        rows = robots.reported()
        if len(rows) == 0:
            return
        rpos, _, _, _ = robots.predict(rows, p.last_seen)
        d = np.hypot(rpos[:, 0] - p.x, rpos[:, 1] - p.y)
        j = int(np.argmin(d))
        if d[j] > self.cfg.attach_distance:
            return
        row = int(rows[j])
        if self.carrier == row:
            f, lat = self._hold_offset
        else:
            # the offset where both were when the ball was last seen
            rpos, rth, _, _ = robots.predict(np.array([row]), p.last_seen)
            c, s = math.cos(rth[0]), math.sin(rth[0])
            bx, by, _, _ = p.predicted(p.last_seen, BallModel())
            rx, ry = bx - rpos[0, 0], by - rpos[0, 1]
            f, lat = c * rx + s * ry, -s * rx + c * ry
        self.attach = (row, float(f), float(lat))

    # ----- output -----------------------------------------------------------------------------

    def estimate(self, t: float, robots: RobotBank, field: FieldGeometry) -> BallEstimate | None:
        """The primary ball predicted to time t (vision frame)."""
        p = self.primary
        if p is None:
            return None
        cfg = self.cfg
        model = field.ball_model
        r = field.ball_radius
        visible = (self._newest_frame() - p.last_seen) <= cfg.visible_timeout
        an = self.analyzer
        if an is not None and an.status == "chip" and an.trajectory is not None:
            traj = an.trajectory
            pos = traj.position(t)
            vel = traj.velocity(t)
            return BallEstimate(
                pos, vel, True, True, max(p.last_seen, an._t[-1]), traj, None, self._visibility
            )
        held_by = self.attach[0] if self.attach is not None else self.carrier
        if held_by is not None and robots.alive[held_by]:
            if self.attach is not None:
                x, y = self._attached_xy(robots, t)
            else:
                f, lat = self._hold_offset
                pos_r, th, _, _ = robots.predict(np.array([held_by]), t)
                c, s = math.cos(th[0]), math.sin(th[0])
                x = float(pos_r[0, 0] + c * f - s * lat)
                y = float(pos_r[0, 1] + s * f + c * lat)
            _, _, vel_r, om = robots.predict(np.array([held_by]), t)
            vx, vy = float(vel_r[0, 0]), float(vel_r[0, 1])
            pos = np.array([x, y, r])
            vel = np.array([vx, vy, 0.0])
            traj = BallTrajectory.flat(t, pos[:2], vel[:2], model, False, None, r)
            return BallEstimate(
                pos, vel, visible, False, p.last_seen, traj, self.carrier, self._visibility
            )
        x, y, vx, vy = p.predicted(t, model)
        sliding = p.sliding
        if sliding and math.hypot(vx, vy) <= p.v_switch + 1e-9:
            sliding = False
        chipped = t < self.hops_until
        z = r
        if chipped and self._hop_traj is not None:
            z = float(self._hop_traj.position(t)[2])
        elif not math.isnan(p.z):
            z = max(p.z, r)
            chipped = z > r + 0.03
        pos = np.array([x, y, z])
        vel = np.array([vx, vy, 0.0])
        traj = BallTrajectory.flat(t, pos[:2], vel[:2], model, sliding, p.v_switch, r)
        return BallEstimate(pos, vel, visible, chipped, p.last_seen, traj, None, self._visibility)

    def _newest_frame(self) -> float:
        return self.frame_times[-1] if self.frame_times else -math.inf

    def candidates(self) -> list[BallTrack]:
        """Confirmed balls other than the primary (several balls on the field)."""
        return [
            tr for tr in self.tracks if tr is not self.primary and tr.hits >= self.cfg.confirm_hits
        ]
