"""place_ball: our ball placement (ssl-rules.md §3): the ball to the referee's designated
position (GameState.placement_target) within 0.15 m, then released with nobody within 0.05 m.

The robot carries the ball on the dribbler (skills/dribble.py: pushing it, or pulling it where it
cannot get behind the ball, e.g. against the wall), aims for `tolerance` (well inside the rule's
0.15 m), lets the ball settle, switches the dribbler off, and backs away along its heading until
its edge is `clearance` from the ball. During placement defense areas may be entered (the rules
allow it), but only when the ball lies in one.

Tactic states (`PlaceBall.TRANSITIONS`):

    CARRY    --ball at the target and still-----------------> RELEASE
    RELEASE  --dribbler off for release_time------------------> BACK_OFF
    BACK_OFF --clear of the ball, ball still in place---------> PLACED (Succeeded)
    RELEASE, BACK_OFF, PLACED --ball rolled off the target----> CARRY

Status: BUSY while carrying (do not switch the robot), SUCCEEDED once placed and released,
IN_PROGRESS otherwise (no target yet, ball unseen).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from enum import StrEnum

import numpy as np

from smallsize.skills.ball import BALL_RADIUS, ROBOT_RADIUS, heading_vec
from smallsize.skills.base import make_intent
from smallsize.skills.dribble import Dribble, DribbleParams, DribbleState
from smallsize.skills.legal import LegalParams, legal_point
from smallsize.skills.play_ball import BallTracker
from smallsize.strategy.play import TacticCall
from smallsize.tactics.base import Intent, Status, Tactic, TacticContext
from smallsize.world.state import RobotState

__all__ = ["PlaceBall", "PlaceBallParams", "build"]


class PlaceState(StrEnum):
    CARRY = "carry"
    RELEASE = "release"
    BACK_OFF = "back_off"
    PLACED = "placed"


S = PlaceState


@dataclass(frozen=True)
class PlaceBallParams:
    tolerance: float = 0.05  # m, aimed for (the rule allows 0.15 m)
    rule_tolerance: float = 0.15  # m, the rule's
    still_speed: float = 0.05  # m/s, "stationary"
    release_time: float = 0.3  # s with the dribbler off before backing away
    # Robot edge to ball surface at the end (m): the rule wants 0.05 m; more for margin.
    clearance: float = 0.12
    back_speed: float = 0.5  # m/s, backing off gently so the ball is not dragged along
    dribble: DribbleParams = field(default_factory=lambda: DribbleParams(tolerance=0.04))


class PlaceBall(Tactic):
    name = "place_ball"
    is_active = True
    TRANSITIONS = {
        S.CARRY: frozenset({S.RELEASE}),
        S.RELEASE: frozenset({S.BACK_OFF, S.CARRY}),
        S.BACK_OFF: frozenset({S.PLACED, S.CARRY}),
        S.PLACED: frozenset({S.CARRY}),
    }

    def __init__(self, params: PlaceBallParams | None = None) -> None:
        super().__init__()
        self.params = params or PlaceBallParams()
        self.ball = BallTracker()
        # No dribble limit while placing, and the run-off up to the wall is allowed.
        self.dribble = Dribble(replace(self.params.dribble, max_distance=None,
                                       legal=LegalParams(run_off=1.0, wall_margin=0.005)))
        self.state = S.CARRY
        self.why = "start"
        self.since = 0.0
        self.back_dir: np.ndarray | None = None

    def go(self, new: PlaceState, why: str, t: float) -> None:
        if new == self.state:
            return
        if new not in self.TRANSITIONS[self.state]:
            raise RuntimeError(f"place_ball: {self.state} -> {new} not allowed")
        self.state, self.why, self.since = new, why, t
        if new == S.CARRY:
            self.dribble.reset(t, "placing again")

    def _decide(self, ctx, robot: RobotState, ball, target) -> None:
        p, t = self.params, ctx.t
        off = float(np.hypot(*(ball.pos - target)))
        gap = float(np.hypot(*(ball.pos - robot.pos))) - ROBOT_RADIUS - BALL_RADIUS
        if self.state == S.CARRY:
            if self.dribble.state == DribbleState.ARRIVED and ball.speed < p.still_speed:
                self.back_dir = -heading_vec(robot.heading)
                self.go(S.RELEASE, f"ball {off:.3f} m from the target", t)
        elif off > p.rule_tolerance * 0.8:
            self.go(S.CARRY, f"ball rolled off ({off:.2f} m)", t)
        elif self.state == S.RELEASE and t - self.since >= p.release_time:
            self.go(S.BACK_OFF, "released", t)
        elif self.state == S.BACK_OFF and gap >= p.clearance and ball.speed < p.still_speed:
            self.go(S.PLACED, f"placed {off:.3f} m from the target", t)

    def step(self, ctx: TacticContext, robot: RobotState) -> Intent:
        # A ball to place may lie past the field lines: the placer may follow it to the wall.
        return replace(self._step(ctx, robot), allow_outside_field=True)

    def _step(self, ctx: TacticContext, robot: RobotState) -> Intent:
        p = self.params
        ball = self.ball.update(ctx.world)
        target = None if ctx.game is None else ctx.game.placement_target
        self.debug = {"state": str(self.state), "why": self.why}
        if target is None or not ball.known or not np.all(np.isfinite(np.asarray(target, float))):
            self._status = Status.IN_PROGRESS
            face = math.atan2(*(ball.pos - robot.pos)[::-1]) if ball.known else robot.heading
            return make_intent(robot.pos, face, fallback=robot.pos, label="place_ball: no target")
        target = np.asarray(target, float)[:2]
        self._decide(ctx, robot, ball, target)
        f = ctx.field
        in_area = bool(
            f.in_defense_area(ball.pos, True, 0.3) or f.in_defense_area(ball.pos, False, 0.3)
        )
        self.debug["to_target"] = round(float(np.hypot(*(ball.pos - target))), 3)
        if self.state == S.CARRY:
            self._status = Status.BUSY
            out = self.dribble.step(
                ctx, robot, ball, target, allow_areas=in_area, label="place_ball"
            )
            self.debug["dribble"] = self.dribble.describe()
            return out
        self._status = Status.SUCCEEDED if self.state == S.PLACED else Status.BUSY
        common = dict(
            fallback=robot.pos, allow_own_defense_area=in_area, allow_their_defense_area=in_area
        )
        if self.state == S.RELEASE:
            return make_intent(robot.pos, robot.heading, label="place_ball: release", **common)
        back = self.back_dir if self.back_dir is not None else -heading_vec(robot.heading)
        dist = ROBOT_RADIUS + BALL_RADIUS + p.clearance + 0.05
        spot = legal_point(
            ctx,
            robot.robot_id,
            ball.pos + back * dist,
            allow_own_area=in_area,
            allow_their_area=in_area,
        )
        return make_intent(
            spot,
            robot.heading,
            max_speed=p.back_speed,
            avoid_ball=True,
            label=f"place_ball: {self.state}",
            **common,
        )

    def target(self, ctx: TacticContext) -> np.ndarray:
        ball = np.asarray(ctx.world.ball.pos, float)[:2]
        return ball if np.all(np.isfinite(ball)) else np.zeros(2)


def build(call: TacticCall) -> PlaceBall:
    return PlaceBall()
