"""Perception accuracy and speed against the simulator's ground truth.

    python bench/perception.py [--seed N] [--seconds S] [--kicks K] [--profile]
    smallsize bench perception

Division A, 11 v 11, `realistic` preset (1.3 mm / 0.01 rad / 1.4 mm noise, 45 ms vision and
10 ms radio latency, 5 % missing ball detections, 3 % lost commands). We play blue; both teams
drive to random waypoints as an SSL path follower does (trapezoidal profile, up to 2 m/s and
3 m/s^2, turning to random headings; four robots per team stand still), and our commands are
recorded for the latency replay. Ground truth is the simulator's exact state.

Two comparisons, both reported:
- `*_rmse_*`: the filter's estimate at each frame's capture time against the truth at that
  time (what the filter knows, without the latency);
- `*_predicted_*`: the latency-compensated world (`Perception.world(now)`, predicted to
  now + radio latency with our commands replayed) against the truth at that moment.
`raw_*` is the same error for the raw detections (what the filters must beat).

Then: a ball rolling freely (ball figures, rolling phase only), flat kicks by a robot
(`kick_detect_frames`: frames with the kicked ball until the kick is reported, counting the first
frame captured after the kick as 1; `flat_kicks_called_chip`: ones taken for a chip at any time),
chips (`chip_touchdown_err_m`: first touchdown predicted from the data of the first 0.15 s of
flight against the simulator's, where the ball in free flight met the ground; our chips, whose
orders perception knows, each at a random elevation; `their_chip_*`: the opponent's, from vision
alone; `*_sigma_m`: the uncertainty the prediction reports; `*_misses`: which chips, in order,
missed 0.15 m or were not recognised in time), and the update time per camera packet
(`update_ms_per_packet`: `Perception.process`, one core; `world_ms_per_frame` is the per-frame
`world()` call on top).

The opponent plays as a real one does: its kickers are robots, not random draws. Its chip
plate gives each robot one elevation (`ChipKickers`: the team's drawn once, 35-60 degrees, each
robot within 1.5 degrees of it, each chip scattered by 0.5 degrees; `their_chip_angle_deg`),
and it kicks flat (passes) before it chips (`their_kick_*`, 12 flat kicks; `--no-their-kicks`
leaves them out). Perception is told none of it: it learns, per team, the chip elevation from
the chips it saw land and how straight the team kicks from its flat kicks and chips. Their flat
kicks are run again after their chips (`their_flat_kicks_called_chip_after_chips`), when
perception expects their chips. The simulator kicks exactly along the robot's heading; real
kickers stray by a degree or more, which is why the learned direction prior never goes below
`KickConfig.heading_sigma_min`.

Targets: robot position error below the measurement noise, robot velocity <= 0.05 m/s, ball
velocity <= 0.1 m/s, update <= 0.3 ms per camera packet.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import math
import pstats
import sys
import time
from typing import Any

import _common
import numpy as np

from smallsize.geom import FieldGeometry
from smallsize.perception import Perception
from smallsize.sim.simulator import Simulator
from smallsize.sim.truth import BLUE, YELLOW, TouchKind
from smallsize.world.command import RobotCommand

BALL_R = 0.0215
TARGETS = {
    "robot_vel_rmse_mps": 0.05,
    "ball_vel_rmse_mps": 0.1,
    "update_ms_per_packet": 0.3,
}


class Timed(Perception):
    """Perception that times process()."""

    def __init__(self, *a, **kw) -> None:
        super().__init__(*a, **kw)
        self.process_s = 0.0
        self.process_n = 0
        self.world_s = 0.0
        self.world_n = 0

    def process(self, packet, recv_time=None, sender=None) -> bool:
        t0 = time.perf_counter()
        done = super().process(packet, recv_time, sender)
        self.process_s += time.perf_counter() - t0
        if packet.HasField("detection"):
            self.process_n += 1
        return done

    def world(self, now=None, lookahead=None):
        t0 = time.perf_counter()
        w = super().world(now, lookahead)
        self.world_s += time.perf_counter() - t0
        self.world_n += 1
        return w


class Driver:
    """Every robot drives to random waypoints with a trapezoidal profile (an SSL path follower:
    up to 2 m/s, 3 m/s^2, turning to random headings), pausing at each; some stand still."""

    ACC = 3.0  # m/s^2
    ALPHA = 12.0  # rad/s^2

    def __init__(self, sim: Simulator, rng: np.random.Generator, still_per_team: int = 4) -> None:
        self.sim = sim
        self.rng = rng
        self.still = set()
        for team in (BLUE, YELLOW):
            ids = [s.robot_id for s in sim.slots if s.team == team]
            for rid in ids[:still_per_team]:
                self.still.add((team, rid))
        n = len(sim.slots)
        self.goal = np.zeros((n, 2))
        self.goal_heading = np.zeros(n)
        self.vmax = np.ones(n)
        self.wait_until = np.zeros(n)
        self.cmd_v = np.zeros((n, 2))  # world-frame velocity commanded last frame
        self.cmd_w = np.zeros(n)
        self._new = np.ones(n, bool)

    def _pick(self, i: int, t: float) -> None:
        f = self.sim.field
        others = np.delete(self.sim.truth().robot_pos, i, axis=0)
        for _ in range(20):  # not onto another robot
            g = np.array(
                (
                    self.rng.uniform(-f.half_length + 0.6, f.half_length - 0.6),
                    self.rng.uniform(-f.half_width + 0.6, f.half_width - 0.6),
                )
            )
            if np.min(np.hypot(*(others - g).T)) > 0.6:
                break
        self.goal[i] = g
        self.goal_heading[i] = self.rng.uniform(-math.pi, math.pi)
        self.vmax[i] = self.rng.uniform(0.5, 2.0)
        self.wait_until[i] = t + self.rng.uniform(0.0, 0.4)

    def commands(self, t: float) -> dict[int, list[RobotCommand]]:
        truth = self.sim.truth()
        dt = self.sim.frame_dt
        out: dict[int, list[RobotCommand]] = {BLUE: [], YELLOW: []}
        for i, slot in enumerate(self.sim.slots):
            if (slot.team, slot.robot_id) in self.still:
                out[slot.team].append(RobotCommand(slot.robot_id))
                continue
            p = truth.robot_pos[i]
            if self._new[i]:
                self._pick(i, t)
                self._new[i] = False
            d = self.goal[i] - p
            dist = float(np.hypot(*d))
            if dist < 0.05:
                self._pick(i, t)
                d = self.goal[i] - p
                dist = float(np.hypot(*d))
            want = np.zeros(2)
            if t >= self.wait_until[i] and dist > 1e-6:
                speed = min(self.vmax[i], math.sqrt(2.0 * self.ACC * 0.8 * dist))
                want = d / dist * speed
                # keep clear of the others (a navigator would plan around them)
                rel = p - truth.robot_pos
                gap = np.hypot(rel[:, 0], rel[:, 1])
                near = (gap > 1e-6) & (gap < 0.7)
                if near.any():
                    push = (rel[near] / gap[near, None] * (0.7 - gap[near, None])).sum(axis=0)
                    want = want + 10.0 * push
                    n = float(np.hypot(*want))
                    if n > self.vmax[i]:
                        want *= self.vmax[i] / n
            dv = want - self.cmd_v[i]
            n = float(np.hypot(*dv))
            if n > self.ACC * dt:
                dv *= self.ACC * dt / n
            self.cmd_v[i] += dv
            h = truth.robot_heading[i]
            e = (self.goal_heading[i] - h + math.pi) % (2 * math.pi) - math.pi
            w_want = float(np.clip(3.0 * e, -3.0, 3.0))
            self.cmd_w[i] += float(
                np.clip(w_want - self.cmd_w[i], -self.ALPHA * dt, self.ALPHA * dt)
            )
            c, s = math.cos(h), math.sin(h)
            v = self.cmd_v[i]
            out[slot.team].append(
                RobotCommand(
                    slot.robot_id,
                    forward=c * v[0] + s * v[1],
                    left=-s * v[0] + c * v[1],
                    angular=self.cmd_w[i],
                )
            )
        return out


def to_norm(p: np.ndarray) -> np.ndarray:
    """Vision frame -> our normalized frame (we play blue, which defends +x here)."""
    return -np.asarray(p, float)


def _interp(times: np.ndarray, values: np.ndarray, t: float) -> np.ndarray:
    i = int(np.searchsorted(times, t))
    if i <= 0:
        return values[0]
    if i >= len(times):
        return values[-1]
    a = (t - times[i - 1]) / (times[i] - times[i - 1])
    return values[i - 1] * (1 - a) + values[i] * a


def tracking_phase(sim: Simulator, per: Timed, seconds: float, rng) -> dict[str, Any]:
    driver = Driver(sim, rng)
    frames = int(seconds / sim.frame_dt)
    # the ball out of the way, resting
    sim.teleport_ball((0.0, 4.2, BALL_R))
    truth_t: list[float] = []
    truth_pos: list[np.ndarray] = []
    truth_vel: list[np.ndarray] = []
    truth_head: list[np.ndarray] = []
    est_err: list[float] = []
    est_verr: list[float] = []
    raw_err: list[float] = []
    pred: list[tuple[float, int, np.ndarray, np.ndarray]] = []
    head_err: list[float] = []
    slot_of = {(s.team, s.robot_id): i for i, s in enumerate(sim.slots)}
    warm = 0.5
    for _ in range(frames):
        cmds = driver.commands(sim.t)
        per.record_commands(cmds, t_sent=sim.t)
        out = sim.step(cmds)
        tr = out.truth
        truth_t.append(tr.t)
        truth_pos.append(tr.robot_pos.copy())
        truth_vel.append(tr.robot_vel.copy())
        truth_head.append(tr.robot_heading.copy())
        tt = np.array(truth_t)
        for pkt in out.vision:
            per.process(pkt)
            if not pkt.HasField("detection") or pkt.detection.t_capture < warm:
                continue
            det = pkt.detection
            k = int(np.argmin(np.abs(tt - det.t_capture)))
            for team, robots in ((YELLOW, det.robots_yellow), (BLUE, det.robots_blue)):
                for r in robots:
                    i = slot_of[(team, r.robot_id)]
                    e = np.hypot(r.x / 1000 - truth_pos[k][i, 0], r.y / 1000 - truth_pos[k][i, 1])
                    raw_err.append(e)
        if not math.isfinite(per.t_capture) or per.t_capture < warm:
            per.world(now=out.t)
            continue
        # the estimate at the newest capture time, against the truth then
        cap = per.world_at_capture()
        k = int(np.argmin(np.abs(tt - cap.t_capture)))
        for ours, robots in ((True, cap.ours), (False, cap.theirs)):
            for r in robots:
                i = slot_of[(BLUE if ours else YELLOW, r.robot_id)]
                tp = to_norm(truth_pos[k][i])
                tv = to_norm(truth_vel[k][i])
                est_err.append(float(np.hypot(*(r.pos - tp))))
                est_verr.append(float(np.hypot(*(r.vel - tv))))
                th = truth_head[k][i] + math.pi
                head_err.append(abs((r.heading - th + math.pi) % (2 * math.pi) - math.pi))
        w = per.world(now=out.t)
        for ours, robots in ((True, w.ours), (False, w.theirs)):
            for r in robots:
                i = slot_of[(BLUE if ours else YELLOW, r.robot_id)]
                pred.append((w.t, i * 2 + int(ours), r.pos.copy(), r.vel.copy()))
    tt = np.array(truth_t)
    tp = np.array(truth_pos)
    tv = np.array(truth_vel)
    perr = {True: [], False: []}
    pverr = {True: [], False: []}
    for t, code, pos, vel in pred:
        if t > tt[-1]:
            continue
        i, ours = divmod(code, 2)
        perr[bool(ours)].append(np.hypot(*(pos - to_norm(_interp(tt, tp[:, i], t)))))
        pverr[bool(ours)].append(np.hypot(*(vel - to_norm(_interp(tt, tv[:, i], t)))))

    def rms(v) -> float:
        v = np.asarray(v, float)
        return float(np.sqrt(np.mean(v * v))) if len(v) else float("nan")

    return {
        "robot_pos_rmse_mm": round(rms(est_err) * 1000, 3),
        "robot_vel_rmse_mps": round(rms(est_verr), 4),
        "robot_heading_rmse_rad": round(rms(head_err), 4),
        "raw_robot_pos_rmse_mm": round(rms(raw_err) * 1000, 3),
        "robot_pos_predicted_rmse_mm": {
            "ours": round(rms(perr[True]) * 1000, 2),
            "theirs": round(rms(perr[False]) * 1000, 2),
        },
        "robot_vel_predicted_rmse_mps": {
            "ours": round(rms(pverr[True]), 4),
            "theirs": round(rms(pverr[False]), 4),
        },
    }


def park_robots(sim: Simulator, keep: set[tuple[int, int]] = frozenset()) -> None:
    """Robots in rows along the touch lines, out of the ball's way."""
    n = 0
    for s in sim.slots:
        if (s.team, s.robot_id) in keep:
            continue
        x = -5.0 + 0.45 * (n % 22)
        y = 4.1 if n % 2 == 0 else -4.1
        sim.teleport_robot(s.team, s.robot_id, (x, y), 0.0)
        n += 1


def idle(sim: Simulator, per: Timed, frames: int, cmds=None) -> None:
    """Step with every robot told to stand (a robot keeps its last command, an armed kicker
    included, for 0.1 s: overwrite it)."""
    if cmds is None:
        cmds = {
            team: [RobotCommand(s.robot_id) for s in sim.slots if s.team == team]
            for team in (BLUE, YELLOW)
        }
    for _ in range(frames):
        per.record_commands(cmds, t_sent=sim.t)
        out = sim.step(cmds)
        per.step(out.vision, now=out.t)


def rolling_phase(sim: Simulator, per: Timed) -> dict[str, Any]:
    park_robots(sim)
    idle(sim, per, 10)
    perr, verr, raw = [], [], []
    starts = [((-3.0, -1.5), (2.2, 0.9)), ((2.5, 2.0), (-1.6, -1.2)), ((0.5, -2.5), (0.4, 2.0))]
    for pos, vel in starts:
        sim.teleport_ball((*pos, BALL_R), (*vel, 0.0))
        hist: list[tuple[float, np.ndarray, np.ndarray]] = []
        for _ in range(int(2.5 / sim.frame_dt)):
            out = sim.step()
            hist.append((out.t, out.truth.ball_pos.copy(), out.truth.ball_vel.copy()))
            tt = np.array([h[0] for h in hist])
            for pkt in out.vision:
                per.process(pkt)
                if pkt.HasField("detection"):
                    det = pkt.detection
                    k = int(np.argmin(np.abs(tt - det.t_capture)))
                    if abs(tt[k] - det.t_capture) > 1e-4:
                        continue  # captured before this roll began
                    for b in det.balls:
                        raw.append(np.hypot(b.x / 1000 - hist[k][1][0], b.y / 1000 - hist[k][1][1]))
            per.world(now=out.t)
            cap = per.world_at_capture()
            k = int(np.argmin(np.abs(tt - cap.t_capture)))
            t_k, bp, bv = hist[k]
            if np.hypot(*bv[:2]) < 0.05 or t_k - hist[0][0] < 0.2:
                continue  # at rest, or still converging on the teleported ball
            perr.append(np.hypot(*(cap.ball.pos[:2] - to_norm(bp[:2]))))
            verr.append(np.hypot(*(cap.ball.vel[:2] - to_norm(bv[:2]))))
    perr, verr, raw = (np.asarray(v) for v in (perr, verr, raw))
    return {
        "ball_pos_rmse_mm": round(float(np.sqrt(np.mean(perr**2))) * 1000, 3),
        "ball_vel_rmse_mps": round(float(np.sqrt(np.mean(verr**2))), 4),
        "raw_ball_pos_rmse_mm": round(float(np.sqrt(np.mean(raw**2))) * 1000, 3),
    }


def place_visible(sim: Simulator, per: Timed, rid: int, pos, rng, team: int = BLUE) -> float:
    """Put robot (team, rid) at pos with the ball at its front, at a random heading whose ball a
    camera sees (a camera behind the robot looks at it through the robot's body); settle."""
    heading = 0.0
    stand = {team: [RobotCommand(s.robot_id) for s in sim.slots if s.team == team]}
    for _ in range(20):
        heading = rng.uniform(-math.pi, math.pi)
        _place_for_kick(sim, team, rid, pos, heading)
        seen = 0
        for _ in range(8):
            out = sim.step(stand)
            per.step(out.vision, now=out.t)
            ball = out.truth.ball_pos
            for p in out.vision:
                if p.HasField("detection"):
                    for b in p.detection.balls:
                        seen += math.hypot(b.x / 1000 - ball[0], b.y / 1000 - ball[1]) < 0.05
        if seen >= 3:
            break
    idle(sim, per, 15)
    return heading


def _place_for_kick(sim: Simulator, team: int, rid: int, pos, heading: float) -> None:
    park_robots(sim, keep={(team, rid)})
    sim.teleport_robot(team, rid, pos, heading)
    d = np.array([math.cos(heading), math.sin(heading)])
    ball = np.asarray(pos) + d * (0.08 + BALL_R + 0.002)
    sim.teleport_ball((*ball, BALL_R))


def kicks_since(per: Timed, n0: int) -> list:
    """The kicks detected since the kick counter read n0 (`per.kicks` keeps only the last 32,
    so its length stops growing in a long run)."""
    new = min(per.counters["kicks_detected"] - n0, 32)
    return per.kicks[-new:] if new > 0 else []


def kick_phase(sim: Simulator, per: Timed, n: int, rng, team: int = BLUE) -> dict[str, Any]:
    """n flat kicks by `team` (ours: the order known to perception; theirs: vision only)."""
    frames_list, speed_err, dir_err, kicker_ok, called_chip = [], [], [], [], 0
    detail: list[dict[str, Any]] = []
    for k in range(n):
        rid = k % 11
        pos = (rng.uniform(-3, 3), rng.uniform(-2, 2))
        speed = rng.uniform(2.0, 6.5)
        place_visible(sim, per, rid, pos, rng, team)
        n_kicks = per.counters["kicks_detected"]
        kick_cmd = {team: [RobotCommand(rid, kick_speed=speed)]}
        first_after = None
        true_speed = None
        detected_at = None
        for _ in range(60):
            cmd = kick_cmd if first_after is None else {}
            per.record_commands(cmd, t_sent=sim.t)
            out = sim.step(cmd)
            for touch in out.truth.touches:
                if touch.kind is TouchKind.KICK and first_after is None:
                    first_after = out.t  # the first frame captured after the kick
                    true_speed = touch.speed
                    true_dir = math.atan2(out.truth.ball_vel[1], out.truth.ball_vel[0])
            per.step(out.vision, now=out.t)
            if first_after is not None and kicks_since(per, n_kicks):
                if detected_at is None:
                    detected_at = out.t
                    ev = per.kicks[-1]
                # a flat kick must stay flat through its chip analysis
                if per.kicks[-1].chip or out.t - detected_at > 0.45:
                    break
        if first_after is None:
            continue
        detail.append({"k": k, "pos": [round(v, 2) for v in pos], "speed": round(speed, 2)})
        if not kicks_since(per, n_kicks):
            frames_list.append(None)
            detail[-1]["t_kick"] = round(first_after, 4)
            continue
        called_chip += any(e.chip for e in kicks_since(per, n_kicks))
        frames_list.append(int(round((ev.t_detected - first_after) / sim.frame_dt)) + 1)
        detail[-1]["frames"] = frames_list[-1]
        speed_err.append(abs(ev.speed - true_speed))
        dir_err.append(abs((ev.direction - true_dir + math.pi) % (2 * math.pi) - math.pi))
        kicker_ok.append(ev.robot == (team, rid))
    detected = [f for f in frames_list if f is not None]
    pre = "" if team == BLUE else "their_"
    return {
        f"{pre}kick_detect_frames": max(detected) if detected else None,
        f"{pre}kick_detect_frames_mean": round(float(np.mean(detected)), 2) if detected else None,
        f"{pre}kicks_detected": f"{len(detected)}/{len(frames_list)}",
        f"{pre}kick_speed_err_mps": round(float(np.mean(speed_err)), 3) if speed_err else None,
        f"{pre}kick_dir_err_rad": round(float(np.mean(dir_err)), 4) if dir_err else None,
        f"{pre}kicker_identified": f"{sum(kicker_ok)}/{len(kicker_ok)}",
        f"{pre}flat_kicks_called_chip": f"{called_chip}/{len(frames_list)}",
        f"_{pre}kick_detail": detail,
    }


def first_touchdown(prev_pos: np.ndarray, prev_vel: np.ndarray) -> np.ndarray:
    """Where the ball, in free flight at the last frame before it landed, met the ground: a
    frame sampling misses the landing, and the ball may be up again on its first hop."""
    a, b, c = 0.5 * 9.81, -prev_vel[2], BALL_R - prev_pos[2]
    t = (-b + math.sqrt(max(b * b - 4.0 * a * c, 0.0))) / (2.0 * a)
    return prev_pos[:2] + prev_vel[:2] * t


class ChipKickers:
    """The opponent's chip kickers, as real ones are: a chip plate gives each robot one
    elevation. The team's elevation is drawn once (35-60 degrees; SSL robots chip at 40-60),
    each robot's plate is off it by up to 1.5 degrees, and each chip scatters by 0.5 degrees
    (contact, spin). Perception is never told any of it: it learns from the chips it sees."""

    def __init__(self, rng: np.random.Generator, n_robots: int = 16) -> None:
        self.rng = rng
        self.team_deg = float(rng.uniform(35.0, 60.0))
        self.robot_deg = self.team_deg + rng.uniform(-1.5, 1.5, n_robots)

    def angle(self, rid: int) -> float:
        return float(self.robot_deg[rid] + self.rng.normal(0.0, 0.5))


def chip_phase(
    sim: Simulator, per: Timed, n: int, rng, team: int = BLUE, kickers: ChipKickers | None = None
) -> dict[str, Any]:
    """n chips by `team`: ours (BLUE) with our orders known to perception (each at a random
    elevation, 30-60 degrees), or theirs (vision only; elevations from `kickers`). The
    touchdown predicted at the first frame 0.15 s after the kick, against the simulator's."""
    errs, sigmas, recognised, t_rec = [], [], 0, []
    detail: list[dict[str, Any]] = []
    misses: list[int] = []
    for k in range(n):
        rid = (k + 3) % 11
        pos = (rng.uniform(-3.5, 3.5), rng.uniform(-2.5, 2.5))
        speed = rng.uniform(2.0, 3.0)
        angle = rng.uniform(30.0, 60.0)
        if kickers is not None:
            angle = kickers.angle(rid)
        heading = place_visible(sim, per, rid, pos, rng, team)
        n_kicks = per.counters["kicks_detected"]
        cmd = {team: [RobotCommand(rid, kick_speed=speed, kick_angle_deg=angle)]}
        cams: set[int] = set()
        t_kick = None
        prev = None
        touchdown = None
        predicted = None
        for _ in range(90):
            c = cmd if t_kick is None else {}
            per.record_commands(c, t_sent=sim.t)
            out = sim.step(c)
            tr = out.truth
            for touch in tr.touches:
                if touch.kind is TouchKind.CHIP and t_kick is None:
                    t_kick = touch.t
            if t_kick is not None and touchdown is None:
                # landed (or bounced) since the last frame in flight
                if prev is not None and (tr.ball_vel[2] > prev[1][2] or tr.ball_pos[2] <= BALL_R):
                    touchdown = first_touchdown(*prev)
                flying = tr.ball_pos[2] > BALL_R + 1e-4
                prev = (tr.ball_pos.copy(), tr.ball_vel.copy()) if flying else None
            if t_kick is not None:
                for p in out.vision:
                    d = p.detection
                    if p.HasField("detection") and len(d.balls) and d.t_capture <= t_kick + 0.15:
                        cams.add(d.camera_id)
            per.step(out.vision, now=out.t)
            # the estimate made from the data of the first 0.15 s of flight
            if (
                t_kick is not None
                and predicted is None
                and per.t_capture >= t_kick + 0.15 - 1e-6
                and kicks_since(per, n_kicks)
            ):
                ev = per.kicks[-1]
                if ev.chip and ev.touchdown is not None:
                    predicted = ev.touchdown[1]
                    t_rec.append(ev.t_chip_detected - t_kick)
                    sd = getattr(ev, "touchdown_sigma", None)
                    sigmas.append(math.nan if sd is None else sd)
                else:
                    predicted = False
            if touchdown is not None and predicted is not None:
                break
        if touchdown is None:
            continue
        row = {"pos": [round(v, 2) for v in pos], "heading": round(heading, 2)}
        row.update(speed=round(speed, 2), angle=round(angle, 1), cams=sorted(cams))
        row["kick"] = bool(kicks_since(per, n_kicks))
        if predicted is not None and predicted is not False:
            recognised += 1
            errs.append(float(np.hypot(*(predicted - touchdown))))
            if errs[-1] >= 0.15:
                misses.append(k)
            row.update(err=round(errs[-1], 3), sigma=round(sigmas[-1], 3))
            row["fit_angle"] = round(math.degrees(math.atan2(ev.vel[2], np.hypot(*ev.vel[:2]))), 1)
        else:
            misses.append(k)
        detail.append(row)
    e = np.asarray(errs)
    sd = np.asarray(sigmas)
    pre = "" if team == BLUE else "their_"
    return {
        # median over the chips recognised within 0.15 s; the spread follows the geometry
        # (one camera nearly above the ball, or the ball flying straight at it, sees little
        # of its height in 0.15 s)
        f"{pre}chip_touchdown_err_m": round(float(np.median(e)), 4) if errs else None,
        f"{pre}chip_touchdown_err_mean_m": round(float(np.mean(e)), 4) if errs else None,
        f"{pre}chip_touchdown_err_max_m": round(float(np.max(e)), 4) if errs else None,
        f"{pre}chips_within_0.15_m": f"{int((e < 0.15).sum())}/{n}" if errs else f"0/{n}",
        f"{pre}chips_recognised": f"{recognised}/{n}",
        f"{pre}chip_recognised_after_s": round(float(np.mean(t_rec)), 3) if t_rec else None,
        # the uncertainty the prediction reports (1 sigma, worst direction), and how often
        # the error stays within twice it
        f"{pre}chip_touchdown_sigma_m": (
            round(float(np.nanmedian(sd)), 4) if np.isfinite(sd).any() else None
        ),
        f"{pre}chip_err_within_2_sigma": (
            f"{int((e <= 2.0 * sd).sum())}/{len(e)}" if np.isfinite(sd).any() else None
        ),
        # which chips (in order, from 0) missed 0.15 m or were not recognised in time: a
        # learned elevation helps from the second chip of a team on
        f"{pre}chip_misses": misses,
        f"_{pre}chip_detail": detail,
    }


def warm_up() -> None:
    """Run every compiled path of Perception once on a throwaway instance."""
    sim = Simulator(
        FieldGeometry.division_a(),
        blue=2,
        yellow=1,
        seed=0,
        realism="realistic",
        auto_referee=False,
    )
    per = Perception(BLUE)
    for _ in range(10):
        cmds = {BLUE: [RobotCommand(0, forward=0.5)]}
        per.record_commands(cmds, t_sent=sim.t)
        per.step(sim.step(cmds).vision, now=sim.t)


def main(argv: list[str]) -> dict[str, Any]:
    parser = argparse.ArgumentParser(prog="bench/perception.py", description=__doc__)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--seconds", type=float, default=6.0, help="robot tracking phase")
    parser.add_argument("--kicks", type=int, default=12, help="flat kicks and chips, each")
    parser.add_argument("--profile", action="store_true", help="print the top of cProfile")
    parser.add_argument("--detail", action="store_true", help="each chip, to stderr")
    parser.add_argument(
        "--no-their-kicks",
        dest="their_kicks",
        action="store_false",
        help="the opponent chips without kicking flat first (nothing learned of its kickers)",
    )
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    sim = Simulator(
        FieldGeometry.division_a(),
        blue=11,
        yellow=11,
        seed=args.seed,
        realism="realistic",
        auto_referee=False,
    )
    real = sim.realism
    per = Timed(
        BLUE,
        vision_latency=real.vision_latency,
        radio_latency=real.radio_latency,
        defend_positive_x=True,  # without a referee the simulator puts blue on +x
    )
    warm_up()  # load (or compile) the numba kernels before anything is timed
    prof = cProfile.Profile() if args.profile else None
    with _common.one_core() as cpu:
        if prof:
            prof.enable()
        result: dict[str, Any] = {"bench": "perception", "cpu": cpu}
        result.update(tracking_phase(sim, per, args.seconds, rng))
        result.update(rolling_phase(sim, per))
        result.update(kick_phase(sim, per, args.kicks, rng))
        result.update(chip_phase(sim, per, args.kicks, rng, BLUE))
        # the opponent kicks flat (passes) before it chips, as in a match (own generator: the
        # chips are the same with --no-their-kicks)
        if args.their_kicks:
            result.update(
                kick_phase(sim, per, args.kicks, np.random.default_rng([args.seed, 2]), YELLOW)
            )
        kickers = ChipKickers(np.random.default_rng([args.seed, 1]))
        result.update(chip_phase(sim, per, args.kicks, rng, YELLOW, kickers))
        result["their_chip_angle_deg"] = round(kickers.team_deg, 1)
        if args.their_kicks:
            # and flat again, now that perception expects their chips: still flat?
            after = kick_phase(sim, per, args.kicks, np.random.default_rng([args.seed, 3]), YELLOW)
            result["their_flat_kicks_called_chip_after_chips"] = after[
                "their_flat_kicks_called_chip"
            ]
            result["their_kick_detect_frames_after_chips"] = after["their_kick_detect_frames"]
            result["_their_kick_after_chips_detail"] = after["_their_kick_detail"]
        if prof:
            prof.disable()
    for key in [k for k in result if k.startswith("_")]:
        rows = result.pop(key)
        if args.detail:
            for row in rows:
                print(key[1:], row, file=sys.stderr)
    result["update_ms_per_packet"] = round(per.process_s / max(per.process_n, 1) * 1000, 4)
    result["world_ms_per_frame"] = round(per.world_s / max(per.world_n, 1) * 1000, 4)
    result["camera_packets"] = per.process_n
    result["measurement_noise_estimate"] = [round(v, 5) for v in per.robots.noise]
    result["counters"] = {
        k: v for k, v in per.counters.items() if k not in ("packets", "detection_frames")
    }
    result["targets"] = TARGETS
    result["simulator_noise"] = {
        "robot_pos_sigma_mm": real.robot_pos_sigma * 1000,
        "ball_pos_sigma_mm": real.ball_pos_sigma * 1000,
    }
    if prof:
        s = io.StringIO()
        pstats.Stats(prof, stream=s).sort_stats("cumulative").print_stats(30)
        print(s.getvalue())
    return result


if __name__ == "__main__":
    _common.run(main)
