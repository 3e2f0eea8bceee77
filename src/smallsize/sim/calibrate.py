"""`smallsize calibrate one-touch`: fit the one-touch ball model's beta and gamma.

The model (seed paper V-B, skills/one_touch_aim.py): a ball arriving with velocity v0 at a robot
with heading a, kicked with push k (kicker speed + the robot's speed along its heading), leaves
with

    v1 = beta (Rp . v0) Rp + gamma (v0 - 2 (v0 . Rh) Rh) + k Rh,  Rh = (cos a, sin a),
                                                                  Rp = (-sin a, cos a).

It is linear in (beta, gamma): each redirect gives two equations
[(Rp . v0) Rp, v0 - 2 (v0 . Rh) Rh] [beta, gamma]^T = v1 - k Rh, solved by least squares over
all of them (with --fit-kick-gain a third unknown scales k, for kickers whose real speed is not
the commanded one).

Samples come from the simulator (a robot facing a random heading, a ball rolled at its face
from a random side at a random speed, the kicker armed: v0 is the ball's velocity in the frame
before it first touches the robot, v1 its velocity right after the kick, from the simulator's
exact state) or from a log of real robots (the tracker's kick events of our robots whose ball
was coming at them; the kicker speed of that session must be given).

    smallsize calibrate one-touch                       # 96 simulated redirects, writes config
    smallsize calibrate one-touch --kicks 200 --seed 3 --config config/team.toml
    smallsize calibrate one-touch --log session.log --team blue --kick-speed 5.0 --no-write

The fit is checked on held-out kicks (every `--holdout`-th sample is left out of a first fit):
the predicted outgoing direction against the measured one. The coefficients written to the team
configuration ([one_touch] beta, gamma) are fitted on all samples.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from smallsize.evaluation.one_touch_config import (
    DEFAULT_CONFIG,
    TeamConfigError,
    load_one_touch_params,
    write_one_touch_params,
)

__all__ = [
    "OneTouchFit",
    "RedirectSample",
    "fit_one_touch",
    "load_one_touch_params",
    "main",
    "predict_v1",
    "samples_from_log",
    "simulate_redirects",
]


@dataclass(frozen=True)
class RedirectSample:
    """One redirect: incoming and outgoing ball velocity (m/s), heading (rad), push k (m/s)."""

    v0: np.ndarray  # (2,)
    v1: np.ndarray  # (2,)
    heading: float
    k: float  # kicker speed + robot speed along the heading

    @property
    def incoming_angle(self) -> float:
        """Angle (rad) between the heading and the direction the ball came from."""
        a = math.atan2(-self.v0[1], -self.v0[0]) - self.heading
        return (a + math.pi) % (2 * math.pi) - math.pi


@dataclass(frozen=True)
class OneTouchFit:
    beta: float
    gamma: float
    kick_gain: float  # 1 unless fitted
    n: int
    residuals: np.ndarray  # (n, 2) measured v1 - predicted v1, m/s
    dir_err_deg: np.ndarray  # (n,) signed angle from predicted to measured v1

    @property
    def rms(self) -> float:
        return float(np.sqrt(np.mean(np.sum(self.residuals**2, axis=1)))) if self.n else math.nan

    @property
    def max_dir_err_deg(self) -> float:
        return float(np.max(np.abs(self.dir_err_deg))) if self.n else math.nan


def _frames(heading) -> tuple[np.ndarray, np.ndarray]:
    a = np.asarray(heading, float)
    rh = np.stack([np.cos(a), np.sin(a)], axis=-1)
    rp = np.stack([-np.sin(a), np.cos(a)], axis=-1)
    return rh, rp


def predict_v1(v0, heading, k, beta: float, gamma: float, kick_gain: float = 1.0) -> np.ndarray:
    """The model's v1 for (arrays of) v0 (..., 2), heading (...), k (...)."""
    v0 = np.asarray(v0, float)
    rh, rp = _frames(heading)
    k = np.asarray(k, float)[..., None]
    vp = np.sum(rp * v0, axis=-1, keepdims=True)
    vh = np.sum(rh * v0, axis=-1, keepdims=True)
    return beta * vp * rp + gamma * (v0 - 2.0 * vh * rh) + kick_gain * k * rh


def _arrays(samples: Sequence[RedirectSample]):
    v0 = np.array([s.v0 for s in samples], float).reshape(-1, 2)
    v1 = np.array([s.v1 for s in samples], float).reshape(-1, 2)
    a = np.array([s.heading for s in samples], float)
    k = np.array([s.k for s in samples], float)
    return v0, v1, a, k


def _angle_between(measured: np.ndarray, predicted: np.ndarray) -> np.ndarray:
    cross = predicted[:, 0] * measured[:, 1] - predicted[:, 1] * measured[:, 0]
    dot = np.sum(predicted * measured, axis=1)
    return np.degrees(np.arctan2(cross, dot))


def evaluate_fit(
    samples: Sequence[RedirectSample], beta: float, gamma: float, kick_gain: float = 1.0
) -> OneTouchFit:
    """Residuals and direction errors of given coefficients on samples."""
    v0, v1, a, k = _arrays(samples)
    pred = predict_v1(v0, a, k, beta, gamma, kick_gain)
    res = v1 - pred
    return OneTouchFit(
        float(beta), float(gamma), float(kick_gain), len(v0), res, _angle_between(v1, pred)
    )


def fit_one_touch(samples: Sequence[RedirectSample], fit_kick_gain: bool = False) -> OneTouchFit:
    """Least-squares beta, gamma (and optionally the kick gain) over the samples."""
    v0, v1, a, k = _arrays(samples)
    need = 3 if fit_kick_gain else 2
    if 2 * len(v0) < need:
        raise ValueError(f"need at least {math.ceil(need / 2)} redirect samples, got {len(v0)}")
    rh, rp = _frames(a)
    vp = np.sum(rp * v0, axis=1, keepdims=True)
    vh = np.sum(rh * v0, axis=1, keepdims=True)
    cols = [vp * rp, v0 - 2.0 * vh * rh]
    rhs = v1
    if fit_kick_gain:
        cols.append(k[:, None] * rh)
    else:
        rhs = v1 - k[:, None] * rh
    A = np.stack([c.reshape(-1) for c in cols], axis=1)  # (2n, need), rows x0, y0, x1, y1...
    sol, _, rank, _ = np.linalg.lstsq(A, rhs.reshape(-1), rcond=None)
    if rank < need:
        raise ValueError("the samples do not determine the model (vary the incoming angles)")
    gain = float(sol[2]) if fit_kick_gain else 1.0
    return evaluate_fit(samples, float(sol[0]), float(sol[1]), gain)


# ----- samples from the simulator ---------------------------------------------------------------


@dataclass(frozen=True)
class SimPlan:
    """What the simulated redirects vary (uniformly within the ranges)."""

    speeds: tuple[float, float] = (1.5, 4.0)  # m/s of the ball when it reaches the robot
    angles_deg: tuple[float, float] = (-60.0, 60.0)  # where it comes from, from the heading
    kick_speeds: tuple[float, float] = (2.0, 6.5)  # m/s
    approach: float = 0.6  # m the ball rolls before it reaches the face


def simulate_redirects(
    n: int = 96,
    seed: int = 0,
    plan: SimPlan | None = None,
    max_frames: int = 120,
) -> tuple[list[RedirectSample], int]:
    """`n` redirect kicks in the embedded simulator; returns (samples, failed attempts)."""
    from smallsize.geom import FieldGeometry
    from smallsize.sim.simulator import BLUE, Simulator
    from smallsize.sim.truth import TouchKind
    from smallsize.sim.world import BALL_RADIUS
    from smallsize.world.command import RobotCommand

    plan = plan or SimPlan()
    rng = np.random.default_rng(seed)
    sim = Simulator(FieldGeometry.division_b(), blue=1, yellow=0, seed=seed, auto_referee=False)
    spec = sim.slots[sim.robot_slot(BLUE, 0)].spec
    a_roll = abs(sim.field.ball_model.acc_roll)
    samples: list[RedirectSample] = []
    failed = 0
    idle = {BLUE: [RobotCommand(0)]}
    for _ in range(n * 3):
        if len(samples) >= n:
            break
        heading = float(rng.uniform(-math.pi, math.pi))
        phi = math.radians(float(rng.uniform(*plan.angles_deg)))
        v_in = float(rng.uniform(*plan.speeds))
        kick = float(rng.uniform(*plan.kick_speeds))
        rh = np.array([math.cos(heading), math.sin(heading)])
        contact = (spec.center_to_dribbler + BALL_RADIUS) * rh
        come = np.array([math.cos(heading + phi), math.sin(heading + phi)])
        start = contact + plan.approach * come
        v_launch = math.sqrt(v_in * v_in + 2.0 * a_roll * plan.approach)
        sim.teleport_robot(BLUE, 0, (0.0, 0.0), heading)
        sim.teleport_ball((start[0], start[1], BALL_RADIUS), (*(-v_launch * come), 0.0))
        armed = {BLUE: [RobotCommand(0, kick_speed=kick)]}
        prev = sim.truth()
        v0 = None
        sample = None
        for _f in range(max_frames):
            out = sim.step(armed)
            tr = out.truth
            mine = [t for t in tr.touches if t.team == BLUE and t.robot_id == 0]
            if mine and v0 is None:
                v0 = prev.ball_vel[:2].copy()
            if any(t.kind == TouchKind.KICK for t in mine):
                i = tr.robot_index(BLUE, 0)
                a = float(tr.robot_heading[i])
                rh_k = np.array([math.cos(a), math.sin(a)])
                k = kick + float(tr.robot_vel[i] @ rh_k)
                v_a = tr.ball_vel[:2].copy()
                v_b = sim.step(idle).truth.ball_vel[:2]
                # The kick came somewhere inside the frame: back half a frame of sliding.
                v1 = v_a + 0.5 * (v_a - v_b)
                if v0 is not None and float(np.hypot(*v0)) > 0.3:
                    sample = RedirectSample(v0, v1, a, k)
                break
            prev = tr
        if sample is None:
            failed += 1
        else:
            samples.append(sample)
        for _f in range(math.ceil(spec.kick_recharge_s / sim.frame_dt)):
            sim.step(idle)  # the kicker recharges before the next redirect
    return samples, failed


# ----- samples from a log -----------------------------------------------------------------------


def samples_from_log(
    path,
    our_color: int,
    kick_speed: float,
    min_incoming: float = 0.5,
    lead: float = 0.05,
    settle: tuple[float, float] = (0.04, 0.2),
    dedupe: float = 0.3,
) -> list[RedirectSample]:
    """Redirects by our robots in an SSL log.

    For every tracked kick of ours (flat, not within `dedupe` s of the previous one) whose ball
    was coming at the kicker's front faster than `min_incoming` `lead` s before it: v0 is that
    tracked ball velocity; v1 the tracked velocity over `settle` s after the kick (once the
    filter has caught up), fitted by a line and taken at the kick time (the ball slides and
    slows meanwhile); k = kick_speed + the robot's speed along its heading (a log does not say
    what the kicker was told)."""
    from smallsize.io.logfile import LogReader, MessageType, PayloadDecodeError
    from smallsize.perception.perception import Perception
    from smallsize.proto import ssl_gc_referee_message_pb2, ssl_vision_wrapper_pb2

    per = Perception(our_color)
    history: list[tuple[float, np.ndarray]] = []  # (t, ball velocity), team-normalized
    samples: list[RedirectSample] = []
    pending: list[dict] = []
    last_kick = -math.inf
    wanted = (MessageType.SSL_VISION_2014, MessageType.SSL_VISION_2010, MessageType.SSL_REFBOX_2013)

    def finish(item: dict) -> None:
        ts = np.array([t for t, _ in item["after"]]) - item["t"]
        vs = np.array([v for _, v in item["after"]])
        if len(ts) < 3:
            return
        A = np.column_stack([np.ones_like(ts), ts])
        coef, *_ = np.linalg.lstsq(A, vs, rcond=None)
        v1 = coef[0]
        if float(v1 @ item["rh"]) <= 0.0:
            return  # did not leave forwards: not a kick of this robot's
        samples.append(RedirectSample(item["v0"], v1, item["heading"], item["k"]))

    with LogReader(path) as reader:
        for record in reader.records():
            if record.type not in wanted:
                continue
            try:
                msg = record.decode()
            except PayloadDecodeError:
                continue
            if isinstance(msg, ssl_gc_referee_message_pb2.Referee):
                per.update_referee(msg)
                continue
            if not isinstance(msg, ssl_vision_wrapper_pb2.SSL_WrapperPacket):
                continue
            if not per.process(msg):
                continue
            world = per.world_at_capture()
            vel = np.asarray(world.ball.vel, float)[:2].copy()
            history.append((world.t, vel))
            del history[:-120]
            for item in list(pending):
                dt = world.t - item["t"]
                if settle[0] <= dt <= settle[1]:
                    item["after"].append((world.t, vel))
                elif dt > settle[1]:
                    pending.remove(item)
                    finish(item)
            kick = world.kick
            if kick is None or kick.robot is None or kick.chip or kick.t - last_kick < dedupe:
                continue
            team, rid = kick.robot
            robot = world.our_robot(rid)
            if team != our_color or robot is None:
                continue
            last_kick = kick.t
            before = [v for t, v in history if t <= kick.t - lead]
            if not before:
                continue
            v0 = before[-1]
            rh = np.array([math.cos(robot.heading), math.sin(robot.heading)])
            if float(np.hypot(*v0)) < min_incoming or float(v0 @ rh) >= 0.0:
                continue  # not a ball coming at the robot's front: a plain kick
            k = kick_speed + float(np.asarray(robot.vel) @ rh)
            pending.append(
                {"t": kick.t, "v0": v0, "heading": robot.heading, "rh": rh, "k": k, "after": []}
            )
    for item in pending:
        finish(item)
    return samples


# ----- command line -----------------------------------------------------------------------------


def _split(samples: list[RedirectSample], every: int):
    if every <= 1 or len(samples) < 2 * every:
        return samples, []
    test = samples[every - 1 :: every]
    train = [s for i, s in enumerate(samples) if (i + 1) % every]
    return train, test


def _range(text: str, what: str) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{what}: give LO,HI, not {text!r}") from None
    if not lo <= hi:
        raise argparse.ArgumentTypeError(f"{what}: LO must not exceed HI")
    return lo, hi


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="smallsize calibrate", description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="what", required=True)
    one = sub.add_parser("one-touch", help="fit the one-touch redirect model (beta, gamma)")
    one.add_argument("--kicks", type=int, default=96, help="simulated redirects (default 96)")
    one.add_argument("--seed", type=int, default=0)
    one.add_argument(
        "--speeds",
        type=lambda s: _range(s, "--speeds"),
        default=(1.5, 4.0),
        help="incoming ball speeds LO,HI m/s (default 1.5,4)",
    )
    one.add_argument(
        "--angles",
        type=lambda s: _range(s, "--angles"),
        default=(-60.0, 60.0),
        help="incoming directions from the heading LO,HI deg (default -60,60; write "
        "--angles=-45,45 for a negative LO)",
    )
    one.add_argument(
        "--kick-speeds",
        type=lambda s: _range(s, "--kick-speeds"),
        default=(2.0, 6.5),
        help="kicker speeds LO,HI m/s (default 2,6.5)",
    )
    one.add_argument("--log", help="read redirects of our robots from this SSL log instead")
    one.add_argument("--team", choices=("blue", "yellow"), default="blue", help="our colour (log)")
    one.add_argument("--kick-speed", type=float, help="kicker speed used in the log's session")
    one.add_argument(
        "--fit-kick-gain",
        action="store_true",
        help="also fit a factor on k (real kickers rarely give the commanded speed)",
    )
    one.add_argument(
        "--holdout",
        type=int,
        default=4,
        help="leave every Nth sample out of the check fit (default 4; 0: none)",
    )
    one.add_argument(
        "--config",
        default=str(DEFAULT_CONFIG),
        help=f"team configuration to update (default {DEFAULT_CONFIG})",
    )
    one.add_argument("--no-write", action="store_true", help="print the fit only")
    one.add_argument("--verbose", action="store_true", help="print every sample's residual")
    one.add_argument("--json", action="store_true", help="print the summary as one JSON line")
    return ap


def _report(fit: OneTouchFit, held: OneTouchFit | None, failed: int, source: str) -> dict:
    out = {
        "source": source,
        "samples": fit.n,
        "failed_attempts": failed,
        "beta": round(fit.beta, 4),
        "gamma": round(fit.gamma, 4),
        "kick_gain": round(fit.kick_gain, 4),
        "rms_m_s": round(fit.rms, 4),
        "dir_err_deg_mean": round(float(np.mean(np.abs(fit.dir_err_deg))), 3),
        "dir_err_deg_max": round(fit.max_dir_err_deg, 3),
    }
    if held is not None and held.n:
        out["heldout_samples"] = held.n
        out["heldout_dir_err_deg_mean"] = round(float(np.mean(np.abs(held.dir_err_deg))), 3)
        out["heldout_dir_err_deg_max"] = round(held.max_dir_err_deg, 3)
        err = np.abs(held.dir_err_deg)
        out["heldout_dir_err_deg_p90"] = round(float(np.percentile(err, 90)), 3)
        out["heldout_within_3deg"] = round(float(np.mean(err <= 3.0)), 3)
    return out


def main(argv: Iterable[str] | None = None) -> int:
    ap = build_parser()
    try:
        args = ap.parse_args(list(argv) if argv is not None else None)
    except SystemExit as e:  # --help, or a usage error argparse has already printed
        return int(e.code) if isinstance(e.code, int) else 2
    try:
        if args.log:
            if args.kick_speed is None:
                raise ValueError("--log needs --kick-speed (the kicker speed of that session)")
            from smallsize.perception.detections import BLUE, YELLOW

            color = BLUE if args.team == "blue" else YELLOW
            samples = samples_from_log(args.log, color, args.kick_speed)
            failed, source = 0, f"log {args.log}"
        else:
            if args.kicks < 2:
                raise ValueError("--kicks must be at least 2")
            plan = SimPlan(args.speeds, args.angles, args.kick_speeds)
            samples, failed = simulate_redirects(args.kicks, args.seed, plan)
            source = f"simulator, {len(samples)} kicks, seed {args.seed}"
        if len(samples) < 2:
            raise ValueError(f"only {len(samples)} usable redirects: nothing to fit")
        train, test = _split(samples, args.holdout)
        check = fit_one_touch(train, args.fit_kick_gain)
        held = evaluate_fit(test, check.beta, check.gamma, check.kick_gain) if test else None
        fit = fit_one_touch(samples, args.fit_kick_gain)
    except (ValueError, OSError) as e:
        print(f"smallsize calibrate: {e}", file=sys.stderr)
        return 1
    summary = _report(fit, held, failed, source)
    if args.verbose:
        print("   v0x    v0y  |v0|  in_deg     k    v1x    v1y   res_x  res_y  dir_err")
        for s, r, e in zip(samples, fit.residuals, fit.dir_err_deg, strict=True):
            print(
                f"{s.v0[0]:6.2f} {s.v0[1]:6.2f} {np.hypot(*s.v0):5.2f} "
                f"{math.degrees(s.incoming_angle):7.1f} {s.k:5.2f} {s.v1[0]:6.2f} {s.v1[1]:6.2f} "
                f"{r[0]:7.3f} {r[1]:6.3f} {e:7.2f}"
            )
    if not args.json:
        print(
            f"one-touch fit from {source}: beta = {fit.beta:.4f}, gamma = {fit.gamma:.4f}"
            + (f", kick gain = {fit.kick_gain:.4f}" if args.fit_kick_gain else "")
        )
        print(
            f"  residual rms {fit.rms:.3f} m/s; direction error mean "
            f"{summary['dir_err_deg_mean']:.2f} deg, max {summary['dir_err_deg_max']:.2f} deg"
        )
        if held is not None and held.n:
            print(
                f"  held out ({held.n} kicks, fit without them): direction error mean "
                f"{summary['heldout_dir_err_deg_mean']:.2f} deg, "
                f"p90 {summary['heldout_dir_err_deg_p90']:.2f} deg, "
                f"max {summary['heldout_dir_err_deg_max']:.2f} deg; "
                f"{100 * summary['heldout_within_3deg']:.0f} % within 3 deg"
            )
    if not args.no_write:
        meta = {k: v for k, v in summary.items() if k not in ("beta", "gamma")}
        try:
            path = write_one_touch_params(args.config, fit.beta, fit.gamma, meta)
        except (TeamConfigError, OSError) as e:
            print(f"smallsize calibrate: {e}", file=sys.stderr)
            return 1
        summary["written"] = str(path)
        if not args.json:
            print(f"  wrote [one_touch] beta, gamma to {path}")
    if args.json:
        print(json.dumps(summary))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
