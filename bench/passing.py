"""Passing scenarios of the seed paper (V-B, issue 7): rates over seeded simulator runs.

    python bench/passing.py [--runs N] [--quick] [--only NAME[,NAME...]] [--seed S]
    smallsize bench passing [--runs N] [--quick]

Every run is the embedded simulator with the realistic preset (vision noise, 45 ms vision
latency, dropped ball detections, 10 ms radio latency, 3 % lost commands), Division B. Our
robots run the real tactics through `sim.scenario.TacticRunner` and see only what
`perception.Perception` makes of the vision packets (never the truth); they share the team's
calibrated one-touch model (config/team.toml), as `Team` does. An opposing keeper is
our own Goalie tactic in a scripted opponent (`sim.opponents.ScriptedOpponent`) that sees the
truth 3 frames late (the vision latency in frames), as the baseline opponents do. Outcomes
(goal, touches, kick times) are read from the simulator's truth.

Cells (each n = --runs seeded runs, a rate and n per cell):

- one_touch.open.v{2,3,4}.c{30,45,60,90}: pass (tactics/pass_ball.py, `speed=` the kick
  speed in m/s) to a one_touch robot (tactics/one_touch.py) 2.5-3 m away, placed so that the
  pass-to-shot angle c (at the receiver, between the way back to the ball and the way to the
  goal centre; skills/passing.pass_to_shot_angle) is the nominal angle +- 2 deg; open goal.
  A goal is the ball crossing their goal line between the posts after the receiver's touch.
- one_touch.goalie.v3.c{30,45,60,90}: the same at 3 m/s with their keeper.
- turn_shoot.c120 (open goal) and turn_shoot.goalie.c120: the same at 120 deg, where
  one_touch receives, turns and shoots.
- chip_pass.blocked: chip_pass over an opponent standing in the lane 0.4-0.6 m in front of the
  ball to a receive_chip robot 2.3-2.8 m away; completed = the receiver controls the ball
  without an opponent touching it first.
- header.goalie: chip_pass to a header robot 1.4-2.0 m away at 45-75 deg, past their keeper;
  header.open: the same into the open goal (how well the header aims, without a keeper).
  The default robot (ER-Force 2020) chips at most 3 m/s, about 0.9 m of flight: this scenario
  gives OUR team a RobotSpec with a 6 m/s chip kicker (`HEADER_SPEC`), the passer a ChipParams
  to match. The keeper's team keeps the default spec.
- shoot.{delta,fixed}: a robot 0.6 m from a resting ball 1.5-3 m from their goal, a keeper in
  the goal: shoot with the delta-margin rule (skills/delta_margin.py) or with the fixed rule
  "kick once aimed within FIXED_TOL_DEG of the free angle's centre"; the same seeds for both.
  Goal rate and time to shot (s from the start to the kick, mean and median over the runs
  that kicked).

Every cell also reports the largest ball speed seen after a touch (the rule: <= 6.5 m/s); the
one_touch and turn_shoot cells how many runs the receiver redirected at once (`redirected`) or
received and turned to shoot (`turned`, where the angle or the incidence is outside what a
one-touch can do).
"""

# No `from __future__ import annotations`: `smallsize bench` loads this file without registering
# it in sys.modules, where dataclasses would look string annotations up.
import argparse
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from smallsize.evaluation.one_touch_config import load_one_touch_params
from smallsize.geom import FieldGeometry
from smallsize.perception.perception import Perception
from smallsize.proto import ssl_gc_referee_message_pb2 as referee_pb2
from smallsize.sim.match import match_latencies
from smallsize.sim.opponents import ScriptedOpponent
from smallsize.sim.robot_spec import RobotSpec
from smallsize.sim.scenario import TacticRunner
from smallsize.sim.simulator import Simulator
from smallsize.sim.truth import BLUE, YELLOW
from smallsize.skills.aim_kick import AimKickParams
from smallsize.skills.ball import TOUCH
from smallsize.skills.chip import ChipParams
from smallsize.skills.delta_margin import DeltaMarginParams
from smallsize.skills.kick_ball import KickBallParams
from smallsize.skills.one_touch_aim import SHARED_KEY as ONE_TOUCH_KEY
from smallsize.skills.one_touch_aim import OneTouchParams
from smallsize.strategy.play import Region
from smallsize.tactics.chip_pass import ChipPass
from smallsize.tactics.header import Header
from smallsize.tactics.one_touch import OneTouch
from smallsize.tactics.pass_ball import PassBall
from smallsize.tactics.receive_chip import ReceiveChip
from smallsize.tactics.shoot import Shoot, ShootParams
from smallsize.team import TeamConfig

FIELD = FieldGeometry.division_b()
BALL_Z = FIELD.ball_radius
WARM_UP = 12  # frames of vision before the tactics start: the tracker has everyone by then
# The header scenario's robots (ours only): the default robot with a 6 m/s chip kicker.
HEADER_SPEC = RobotSpec(max_chip_speed=6.0)
FIXED_TOL_DEG = 2.0  # the fixed rule: kick once aimed within this of the free angle's centre
SPEEDS = (2.0, 3.0, 4.0)
ANGLES = (30.0, 45.0, 60.0, 90.0)


@dataclass
class Outcome:
    """What one run showed (simulator truth)."""

    goal: bool = False
    success: bool = False  # the scenario's own success (goal, or the chip pass controlled)
    t_shot: float | None = None  # s from the tactics' start to the shooter's kick or touch
    max_ball_speed: float = 0.0  # m/s after the first touch
    touches: list = field(default_factory=list)  # [(team, id, kinds)], merged per contact
    why: str = ""  # the deciding tactic's last reason
    frames: int = 0


def _referee(goalie: int = 0) -> referee_pb2.Referee:
    """Running play (FORCE_START); blue defends -x, yellow +x; both keepers `goalie`."""
    msg = referee_pb2.Referee(
        packet_timestamp=0,
        stage=1,
        command=referee_pb2.Referee.FORCE_START,
        command_counter=1,
        command_timestamp=0,
        blue_team_on_positive_half=False,
    )
    for info in (msg.yellow, msg.blue):
        info.name, info.score, info.red_cards, info.yellow_cards = "t", 0, 0, 0
        info.timeouts, info.timeout_time, info.goalkeeper = 4, 300_000_000, goalie
    return msg


class Scene:
    """A simulator, our perception-fed TacticRunner (blue) and, optionally, their keeper."""

    def __init__(self, seed: int, blue: int | list, yellow: int, keeper: bool) -> None:
        self.sim = Simulator(
            FIELD, blue=blue, yellow=yellow, seed=seed, realism="realistic", auto_referee=False
        )
        n_blue = blue if isinstance(blue, int) else len(blue)
        for team, n in ((BLUE, n_blue), (YELLOW, yellow)):
            for i in range(n):
                self.sim.teleport_robot(team, i, (0.0, 0.0), present=False)
        latency, vision_frames = match_latencies(self.sim)
        self.perception = Perception(
            BLUE,
            self.sim.field,
            vision_latency=latency.vision_latency,
            radio_latency=latency.radio_latency,
            latency_source="configured",
        )
        self.keeper = None
        other = None
        if keeper:
            self.keeper = ScriptedOpponent(
                "naive", YELLOW, self.sim.field, seed=seed + 1, perception_delay=vision_frames
            )
            ref = _referee(0)
            other = lambda k: {YELLOW: self.keeper.step(self.sim.truth(), ref)}  # noqa: E731
        self.runner = TacticRunner(
            self.sim, BLUE, {}, other_commands=other, seed=seed, perception=self.perception
        )
        # The team's calibrated one-touch model, as Team puts it in its shared memory.
        one_touch = load_one_touch_params(TeamConfig().team_config, missing_ok=True)
        if one_touch:
            self.runner.shared[ONE_TOUCH_KEY] = OneTouchParams(**one_touch)

    def place(self, team: int, rid: int, pos, heading: float) -> None:
        self.sim.teleport_robot(team, rid, (float(pos[0]), float(pos[1])), float(heading))

    def ball(self, pos) -> None:
        self.sim.teleport_ball((float(pos[0]), float(pos[1]), BALL_Z))

    def start(self, tactics: dict) -> None:
        """A few frames of vision with nobody of ours acting, then the tactics take over."""
        for _ in range(WARM_UP):
            self.runner.step()
        self.runner.tactics = tactics

    def run(
        self,
        frames: int,
        shooter: int,
        success: Callable[[Outcome], bool] | None = None,
        stop: Callable[[Any], bool] | None = None,
        shot_kinds: tuple[str, ...] = (),
    ) -> Outcome:
        """Step until a goal, the ball leaves the field, `stop(out)`, or `frames`.

        t_shot: the shooter's first touch (of one of `shot_kinds`, e.g. "kick", if given)."""
        f = self.sim.field
        r = Outcome()
        t0 = self.sim.truth().t
        last: dict = {}
        wanted = set(shot_kinds)
        for k in range(frames):
            out = self.runner.step()
            r.frames = k + 1
            for tc in out.truth.touches:
                key = (tc.team, tc.robot_id)
                prev = r.touches[-1] if r.touches else None
                if prev is None or prev[:2] != key or last.get(key, -9) < k - 2:
                    r.touches.append((tc.team, tc.robot_id, {tc.kind.value}))
                else:
                    prev[2].add(tc.kind.value)
                last[key] = k
                mine = r.t_shot is None and key == (BLUE, shooter)
                if mine and (not wanted or tc.kind.value in wanted):
                    r.t_shot = out.t - t0
            if r.touches:
                r.max_ball_speed = max(r.max_ball_speed, float(np.linalg.norm(out.truth.ball_vel)))
            bp = out.truth.ball_pos
            if bp[0] > f.half_length:
                r.goal = abs(bp[1]) < f.goal_width / 2 and bp[2] < f.goal_height
                break
            if abs(bp[0]) > f.half_length or abs(bp[1]) > f.half_width:
                break
            if stop is not None and stop(out):
                break
        if r.goal:
            # Scored by the shooter: the last of our touches before the goal is its.
            ours = [t for t in r.touches if t[0] == BLUE]
            r.goal = bool(ours) and ours[-1][1] == shooter
        r.success = success(r) if success is not None else r.goal
        return r


def _unit(a: float) -> np.ndarray:
    return np.array([math.cos(a), math.sin(a)])


def _playable(p, margin: float = 0.25) -> bool:
    """Inside the field with room for a robot behind it, outside both defense areas."""
    f = FIELD
    x, y = float(p[0]), float(p[1])
    if abs(x) > f.half_length - 0.35 or abs(y) > f.half_width - 0.35:
        return False
    depth, half_w = f.penalty_area_depth, f.penalty_area_width / 2
    return not (abs(x) > f.half_length - depth - margin and abs(y) < half_w + margin)


def pass_shot_geometry(rng, angle_deg: float, dist=(2.5, 3.0)):
    """(contact point, ball spot, the ball's direction seen from the contact) for a pass to
    a point 2.4-3.2 m downfield, 0.7-1.4 m off the axis, at pass-to-shot angle c +- 2 deg."""
    goal = np.array([FIELD.half_length, 0.0])
    for _ in range(200):
        side = float(rng.choice([-1.0, 1.0]))
        contact = np.array([rng.uniform(2.4, 3.2), side * rng.uniform(0.7, 1.4)])
        c = math.radians(angle_deg + rng.uniform(-2.0, 2.0))
        to_goal = math.atan2(*(goal - contact)[::-1])
        from_ball = to_goal - side * c  # the ball comes from across the goal mouth
        ball = contact + rng.uniform(*dist) * _unit(from_ball)
        if _playable(ball) and _playable(ball + 0.35 * _unit(from_ball), 0.1):
            return contact, ball, from_ball
    raise RuntimeError(f"no pass geometry for {angle_deg} deg")


def one_touch_trial(seed: int, speed: float, angle_deg: float, keeper: bool) -> Outcome:
    """Robot 0 passes at `speed` m/s to robot 1 (one_touch), which redirects at the goal."""
    rng = np.random.default_rng(seed)
    contact, ball, from_ball = pass_shot_geometry(rng, angle_deg)
    scene = Scene(seed, blue=2, yellow=1 if keeper else 0, keeper=keeper)
    if keeper:
        scene.place(YELLOW, 0, (FIELD.half_length - 0.1, 0.0), math.pi)
    scene.ball(ball)
    # The passer just behind the ball, the receiver facing it at the contact point.
    scene.place(BLUE, 0, ball + 0.3 * _unit(from_ball), from_ball + math.pi)
    scene.place(BLUE, 1, contact - TOUCH * _unit(from_ball), from_ball)
    receiver = OneTouch()
    scene.start({0: PassBall(receiver_id=1, speed=speed), 1: receiver})
    r = scene.run(360, shooter=1)
    r.why = f"{receiver.state}: {receiver.why}"
    return r


def chip_trial(seed: int) -> Outcome:
    """Robot 0 chips over an opponent in the lane to robot 1 (receive_chip)."""
    rng = np.random.default_rng(seed)
    ball = np.array([rng.uniform(-2.0, 0.0), rng.uniform(-1.2, 1.2)])
    a = rng.uniform(-0.3, 0.3)
    recv = ball + rng.uniform(2.3, 2.8) * _unit(a)
    scene = Scene(seed, blue=2, yellow=1, keeper=False)
    scene.place(YELLOW, 0, ball + rng.uniform(0.4, 0.6) * _unit(a), a + math.pi)
    scene.ball(ball)
    scene.place(BLUE, 0, ball - 0.35 * _unit(a), a)
    scene.place(BLUE, 1, recv, a + math.pi)
    receiver = ReceiveChip(Region("circle", (float(recv[0]), float(recv[1]), 0.2)))
    scene.start({0: ChipPass(receiver_id=1), 1: receiver})

    def done(out) -> bool:
        return receiver.status.value in ("succeeded", "failed")

    def completed(r: Outcome) -> bool:
        firsts = [t for t in r.touches if t[:2] != (BLUE, 0)]
        chipped = any("chip" in t[2] for t in r.touches if t[:2] == (BLUE, 0))
        return (
            chipped
            and receiver.status.value == "succeeded"
            and bool(firsts)
            and firsts[0][:2] == (BLUE, 1)
        )

    r = scene.run(360, shooter=0, success=completed, stop=done)
    r.why = f"{receiver.state}: {receiver.why}"
    return r


def header_trial(seed: int, keeper: bool = True) -> Outcome:
    """Robot 0 chips to robot 1 (header) 1.4-2.0 m away, which deflects it at the goal (past
    the keeper with `keeper`)."""
    rng = np.random.default_rng(seed)
    contact, ball, from_ball = pass_shot_geometry(rng, rng.uniform(45.0, 75.0), dist=(1.4, 2.0))
    scene = Scene(seed, blue=[HEADER_SPEC, HEADER_SPEC], yellow=1 if keeper else 0, keeper=keeper)
    if keeper:
        scene.place(YELLOW, 0, (FIELD.half_length - 0.1, 0.0), math.pi)
    scene.ball(ball)
    scene.place(BLUE, 0, ball + 0.3 * _unit(from_ball), from_ball + math.pi)
    scene.place(BLUE, 1, contact - TOUCH * _unit(from_ball), from_ball)
    header = Header()
    chip = ChipParams(max_speed=HEADER_SPEC.max_chip_speed)
    scene.start({0: ChipPass(receiver_id=1, chip=chip), 1: header})
    r = scene.run(300, shooter=1)
    r.why = f"{header.state}: {header.why}"
    return r


def shoot_trial(seed: int, rule: str) -> Outcome:
    """A robot 0.6 m from a resting ball 1.5-3 m out shoots past the keeper ("delta" or
    "fixed")."""
    rng = np.random.default_rng(seed)
    d = rng.uniform(1.5, 3.0)
    a = rng.uniform(-0.6, 0.6)
    ball = np.array([FIELD.half_length, 0.0]) - d * _unit(a)
    scene = Scene(seed, blue=1, yellow=1, keeper=True)
    scene.place(YELLOW, 0, (FIELD.half_length - 0.1, rng.uniform(-0.2, 0.2)), math.pi)
    scene.ball(ball)
    b = rng.uniform(-math.pi, math.pi)
    scene.place(BLUE, 0, ball + 0.6 * _unit(b), rng.uniform(-math.pi, math.pi))
    delta = DeltaMarginParams()
    if rule == "fixed":
        delta = replace(delta, rule="fixed", fixed_tol=math.radians(FIXED_TOL_DEG))
    params = ShootParams(kick_ball=KickBallParams(aim=AimKickParams(delta=delta)))
    shoot = Shoot(params=params)
    scene.start({0: shoot})
    r = scene.run(
        300, shooter=0, stop=lambda out: shoot.shots > 0 and _over(out), shot_kinds=("kick",)
    )
    r.why = f"{shoot.state}: {shoot.why}"
    return r


def _over(out) -> bool:
    """The shot is over: the ball has stopped or comes back."""
    v = out.truth.ball_vel
    return float(np.hypot(v[0], v[1])) < 0.2 or v[0] < -0.2


# ----- cells ------------------------------------------------------------------------------


def cells() -> dict[str, Callable[[int], Outcome]]:
    out: dict[str, Callable[[int], Outcome]] = {}
    for v in SPEEDS:
        for c in ANGLES:
            out[f"one_touch.open.v{v:g}.c{c:g}"] = lambda s, v=v, c=c: one_touch_trial(
                s, v, c, keeper=False
            )
    for c in ANGLES:
        out[f"one_touch.goalie.v3.c{c:g}"] = lambda s, c=c: one_touch_trial(s, 3.0, c, True)
    out["turn_shoot.c120"] = lambda s: one_touch_trial(s, 3.0, 120.0, keeper=False)
    out["turn_shoot.goalie.c120"] = lambda s: one_touch_trial(s, 3.0, 120.0, keeper=True)
    out["chip_pass.blocked"] = chip_trial
    out["header.open"] = lambda s: header_trial(s, keeper=False)
    out["header.goalie"] = header_trial
    out["shoot.delta"] = lambda s: shoot_trial(s, "delta")
    out["shoot.fixed"] = lambda s: shoot_trial(s, "fixed")
    return out


TARGETS = {"one_touch.open": 0.8, "chip_pass": 0.7, "header.goalie": 0.3}


def summarize(name: str, results: list[Outcome]) -> dict[str, Any]:
    n = len(results)
    ok = int(sum(bool(r.success) for r in results))
    row: dict[str, Any] = {"rate": round(ok / n, 3) if n else None, "n": n, "ok": ok}
    for prefix, target in TARGETS.items():
        if name.startswith(prefix):
            row["target"] = target
    shots = [r.t_shot for r in results if r.t_shot is not None]
    if name.startswith(("one_touch.", "turn_shoot.")):
        # How the receiver played it: redirected at once, or received and turned to shoot.
        row["redirected"] = sum("redirected" in r.why for r in results)
        row["turned"] = sum(r.why.startswith("turn_shoot") or "turned" in r.why for r in results)
    if name.startswith("shoot."):
        row["time_to_shot_mean_s"] = round(float(np.mean(shots)), 3) if shots else None
        row["time_to_shot_median_s"] = round(float(np.median(shots)), 3) if shots else None
        row["kicked"] = len(shots)
    row["max_ball_speed"] = round(max((r.max_ball_speed for r in results), default=0.0), 2)
    return row


def main(argv: list[str]) -> dict[str, Any]:
    ap = argparse.ArgumentParser(prog="bench/passing.py", description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=30, help="seeded runs per cell (default 30)")
    ap.add_argument("--quick", action="store_true", help="5 runs per cell, for iteration")
    ap.add_argument("--only", default="", help="comma-separated cell name prefixes")
    ap.add_argument("--seed", type=int, default=0, help="first seed")
    ap.add_argument("--verbose", action="store_true", help="one line per run on stderr")
    args = ap.parse_args(argv)
    runs = 5 if args.quick and args.runs == 30 else args.runs
    todo = cells()
    if args.only:
        prefixes = [p for p in args.only.split(",") if p]
        todo = {k: v for k, v in todo.items() if any(k.startswith(p) for p in prefixes)}
    start = time.perf_counter()
    result: dict[str, Any] = {"runs": runs, "realism": "realistic", "cells": {}}
    for name, trial in todo.items():
        outs = []
        for i in range(runs):
            seed = args.seed + i
            r = trial(seed)
            outs.append(r)
            if args.verbose:
                import sys

                touches = [(t[0], t[1], sorted(t[2])) for t in r.touches]
                print(
                    f"{name} seed={seed} ok={r.success} t_shot={r.t_shot} why={r.why!r} "
                    f"touches={touches}",
                    file=sys.stderr,
                )
        result["cells"][name] = summarize(name, outs)
    cells_ = result["cells"]
    if "shoot.delta" in cells_ and "shoot.fixed" in cells_:
        result["delta_vs_fixed"] = {
            "fixed_tol_deg": FIXED_TOL_DEG,
            "goal_rate": [cells_["shoot.delta"]["rate"], cells_["shoot.fixed"]["rate"]],
            "time_to_shot_mean_s": [
                cells_["shoot.delta"]["time_to_shot_mean_s"],
                cells_["shoot.fixed"]["time_to_shot_mean_s"],
            ],
        }
    misses = [
        k
        for k, v in cells_.items()
        if "target" in v and v["rate"] is not None and v["rate"] < v["target"]
    ]
    result["below_target"] = misses
    result["wall_s"] = round(time.perf_counter() - start, 1)
    return result


if __name__ == "__main__":
    import _common

    _common.run(main)
