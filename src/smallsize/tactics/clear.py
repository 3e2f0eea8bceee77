"""clear: get the ball away from our goal, kicked (or chipped over a blocker) upfield.

The direction is the best of a fan of upfield directions: as far upfield as possible, along a
lane free of opponents, staying inside the field for a few metres, and approachable from behind
by this robot without entering a defense area. Near their goal the best clearance is a shot:
with a usable free angle on the goal within `shot_range`, the ball is kicked into it. A lane
with an opponent close to the ball is chipped over it; otherwise the ball is kicked flat, as
hard as lets it stop inside the field (over a line, it is their free kick). Clearing needs no
fine aim: the kick goes as soon as the heading is inside the chosen direction's window.

Tactic states (`Clear.TRANSITIONS`):

    CLEARING --kicked-------------------------------> CLEARED (Succeeded)
    CLEARED  --it was our restart's kick-------------> AFTER (keeps off the ball)

Status: IN_PROGRESS getting to the ball, BUSY at it, SUCCEEDED once kicked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from smallsize.skills.ball import TOUCH, heading_vec
from smallsize.skills.base import MAX_CHIP, make_intent
from smallsize.skills.chip import blockers_along
from smallsize.skills.kick_ball import KickBall, KickBallParams, KickBallState, KickRequest
from smallsize.skills.kicking import (
    KickParams,
    goal_target,
    in_field_speed,
    kick_speed_for,
    lane_clearance,
)
from smallsize.skills.legal import point_is_legal
from smallsize.skills.play_ball import BallTracker, playable
from smallsize.skills.restart import double_touch_forbidden, keep_away, note_restart_kick
from smallsize.strategy.play import TacticCall
from smallsize.tactics.base import Intent, Status, Tactic, TacticContext
from smallsize.world.state import RobotState

__all__ = ["Clear", "ClearParams", "build"]


class ClearState(StrEnum):
    CLEARING = "clearing"
    CLEARED = "cleared"
    AFTER = "after"


S = ClearState


@dataclass(frozen=True)
class ClearParams:
    flat_speed: float = 5.5  # m/s: far upfield, under the 6.5 m/s rule
    chip_angle_deg: float = 45.0  # over a robot close in front (peaks at about 0.25 m)
    fan_deg: tuple[float, ...] = (0, 15, -15, 30, -30, 45, -45, 60, -60, 75, -75)
    # m: the cleared ball stops this far inside the field (out over the touch line or their
    # goal line, an aimless kick, hands them a free kick)
    stop_margin: float = 0.5
    lane_length: float = 2.5  # m of the lane that must be free of opponents
    lane_room: float = 0.35  # m, an opponent closer than this to the lane blocks it
    chip_reach: float = 0.7  # m, blockers closer than this along the lane are chipped over
    stay_in: float = 3.0  # m along the direction that should stay inside the field
    window_deg: float = 8.0  # the kick goes once aimed within this of the direction
    switch_gain: float = 1.2  # a new direction must score this much better
    rechoose: float = 0.1  # s between new choices of the direction (the fan costs ~2 ms)
    # A ball this close to their goal (m) with a free angle of at least `shot_width` (rad) is
    # shot at the goal: clearing it upfield from there would only give it away.
    shot_range: float = 3.5
    shot_width: float = math.radians(4.0)
    kick: KickParams = field(default_factory=KickParams)
    kick_ball: KickBallParams = field(default_factory=KickBallParams)


@dataclass(frozen=True)
class ClearChoice:
    angle: float  # rad
    score: float
    chip: bool
    # A shot at the goal: the free angle [lo, hi] (rad) to kick into, else None.
    shot: tuple[float, float] | None = None


class Clear(Tactic):
    name = "clear"
    is_active = True
    TRANSITIONS = {
        S.CLEARING: frozenset({S.CLEARED}),
        S.CLEARED: frozenset({S.AFTER}),
        S.AFTER: frozenset(),
    }

    def __init__(self, params: ClearParams | None = None) -> None:
        super().__init__()
        self.params = params or ClearParams()
        self.ball = BallTracker()
        self.kicker = KickBall(self.params.kick_ball)
        self.state = S.CLEARING
        self.why = "start"
        self.choice: ClearChoice | None = None
        self._chosen_t = -math.inf

    def go(self, new: ClearState, why: str) -> None:
        if new == self.state:
            return
        if new not in self.TRANSITIONS[self.state]:
            raise RuntimeError(f"clear: {self.state} -> {new} not allowed")
        self.state, self.why = new, why

    def score(self, ctx, robot: RobotState, ball_xy, angle: float) -> ClearChoice:
        p, f = self.params, ctx.field
        u = heading_vec(angle)
        if not (
            point_is_legal(ctx, robot.robot_id, ball_xy - u * TOUCH)
            and point_is_legal(ctx, robot.robot_id, ball_xy - u * 0.25)
        ):
            return ClearChoice(angle, 0.0, False)
        end = ball_xy + u * p.stay_in
        inside = 1.0 if f.in_field(end, -0.1) else 0.3
        lane_end = ball_xy + u * p.lane_length
        room = lane_clearance(ctx.world, ball_xy, lane_end, theirs_only=True)
        blockers = blockers_along(ctx.world, ball_xy, lane_end)
        chip = bool(blockers) and blockers[0] < p.chip_reach
        openness = 1.0 if chip else min(room / p.lane_room, 1.0) ** 2
        upfield = 0.5 * (1.0 + math.cos(angle))
        # Never toward our own goal mouth.
        to_goal = f.our_goal_center - ball_xy
        toward_goal = math.cos(angle - math.atan2(to_goal[1], to_goal[0])) > 0.9
        return ClearChoice(angle, 0.0 if toward_goal else upfield * openness * inside, chip)

    def shot(self, ctx, robot: RobotState, ball_xy) -> ClearChoice | None:
        """A shot at their goal when the ball is close enough and the goal open enough."""
        p, f = self.params, ctx.field
        if float(np.hypot(*(f.their_goal_center - ball_xy))) > p.shot_range:
            return None
        gt = goal_target(ctx.world, ball_xy, exclude_id=robot.robot_id, params=p.kick)
        if gt.hi - gt.lo < p.shot_width:
            return None
        angle = 0.5 * (gt.lo + gt.hi)
        if not point_is_legal(ctx, robot.robot_id, ball_xy - heading_vec(angle) * TOUCH):
            return None
        return ClearChoice(angle, math.inf, False, (gt.lo, gt.hi))

    def choose(self, ctx, robot: RobotState, ball_xy) -> ClearChoice:
        p = self.params
        if self.choice is not None and ctx.t - self._chosen_t < p.rechoose:
            return self.choice
        self._chosen_t = ctx.t
        shot = self.shot(ctx, robot, ball_xy)
        if shot is not None:
            self.choice = shot
            return shot
        best = max(
            (self.score(ctx, robot, ball_xy, math.radians(a)) for a in p.fan_deg),
            key=lambda c: c.score,
        )
        if self.choice is not None:
            keep = self.score(ctx, robot, ball_xy, self.choice.angle)
            if keep.score > 0 and best.score < p.switch_gain * keep.score:
                best = keep
        if best.score <= 0.0:
            # Nothing good: straight away from our goal.
            away = ball_xy - ctx.field.our_goal_center
            best = ClearChoice(math.atan2(away[1], away[0]), 0.0, False)
        self.choice = best
        return best

    def flat_speed(self, ctx, ball_xy, angle: float) -> float:
        p = self.params
        return in_field_speed(ctx.field, ball_xy, angle, p.flat_speed, p.stop_margin)

    def step(self, ctx: TacticContext, robot: RobotState) -> Intent:
        p = self.params
        ball = self.ball.update(ctx.world)
        traj = self.ball.trajectory(ctx.world)
        self.debug = {"state": str(self.state), "why": self.why}
        if self.state in (S.CLEARED, S.AFTER):
            self._status = Status.SUCCEEDED
            if double_touch_forbidden(ctx, robot.robot_id, ball):
                self.go(S.AFTER, "restart kick: no second touch")
                return keep_away(ctx, robot, ball, label="clear: after")
            face = math.atan2(*(ball.pos - robot.pos)[::-1]) if ball.known else robot.heading
            return make_intent(robot.pos, face, fallback=robot.pos, label="clear: cleared")
        ok, why_not = playable(ctx, robot.robot_id, ball)
        if ball.known:
            choice = self.choose(ctx, robot, ball.pos)
            w = math.radians(p.window_deg)
            if choice.shot is not None:
                req = KickRequest(
                    *choice.shot, kick_speed_for(p.kick.shot_speed, robot, p.kick), 0.0, "now"
                )
            elif choice.chip:
                req = KickRequest(
                    choice.angle - w, choice.angle + w, MAX_CHIP, p.chip_angle_deg, "now"
                )
            else:
                req = KickRequest(
                    choice.angle - w,
                    choice.angle + w,
                    kick_speed_for(self.flat_speed(ctx, ball.pos, choice.angle), robot, p.kick),
                    0.0,
                    "now",
                )
            self.debug["direction_deg"] = round(math.degrees(choice.angle), 1)
            self.debug["chip"] = choice.chip
            self.debug["shot"] = choice.shot is not None
        else:
            req = KickRequest(0.0, 0.0, 0.0, may_kick=False)
        out = self.kicker.step(ctx, robot, ball, traj, req, reachable=ok, label="clear")
        if self.kicker.kicked:
            if self.kicker.restart_kick:
                note_restart_kick(ctx, robot.robot_id, ball.pos)
            self.go(S.CLEARED, self.kicker.why)
            self._status = Status.SUCCEEDED
        else:
            at_ball = self.kicker.state in (KickBallState.AIM, KickBallState.STRIKE) or (
                ok and self.kicker.near_ball(robot, ball)
            )
            self._status = Status.BUSY if at_ball else Status.IN_PROGRESS
        if why_not:
            self.debug["waiting"] = why_not
        self.debug["kick"] = self.kicker.describe()
        return out

    def target(self, ctx: TacticContext) -> np.ndarray:
        ball = np.asarray(ctx.world.ball.pos, float)[:2]
        if not np.all(np.isfinite(ball)):
            return np.zeros(2)
        away = ball - ctx.field.our_goal_center
        n = float(np.hypot(*away))
        return ball - (away / n if n > 1e-9 else np.array([1.0, 0.0])) * 0.2


def build(call: TacticCall) -> Clear:
    return Clear()
