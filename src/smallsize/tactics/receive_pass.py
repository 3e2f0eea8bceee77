"""receive_pass [region]: get open in the region, tell the passer, and take the flat pass.

The receiver waits where a pass followed by a shot looks best (the evaluation layer's point for
it in ctx.shared["pass_points"], else skills/passing.choose_receive_point in the region), offers
that point to the passer, goes to the point the passer announces, reports ready when it is there
facing the ball, and once the ball is kicked meets it on its path (skills/intercept.py) and takes
it onto the dribbler.

Tactic states (`ReceivePass.TRANSITIONS`):

    POSITION  --in place, facing the ball---------------------> READY
    READY     --moved off the spot / the target moved----------> POSITION
    POSITION, READY --the pass is kicked-----------------------> RECEIVING
    RECEIVING --ball on the dribbler---------------------------> CONTROLLED (Succeeded)
    RECEIVING --missed, an opponent took it, or far too late---> LOST (Failed)
    CONTROLLED --the ball got away, moving---------------------> RECEIVING

Status: IN_PROGRESS before the kick, BUSY while the ball is coming, SUCCEEDED when controlled,
FAILED when the pass is lost.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from smallsize.skills.ball import TOUCH, nearest_robot, unit
from smallsize.skills.base import make_intent
from smallsize.skills.intercept import Intercept, InterceptParams, InterceptState
from smallsize.skills.legal import legal_point, off_the_ball
from smallsize.skills.passing import (
    PassingParams,
    ReceiverLink,
    choose_receive_point,
    resolve_region,
)
from smallsize.skills.play_ball import BallTracker
from smallsize.strategy.play import Region, TacticCall
from smallsize.tactics.base import Intent, Status, Tactic, TacticContext
from smallsize.world.state import RobotState

__all__ = ["ReceivePass", "ReceiveParams", "build"]


class ReceiveState(StrEnum):
    POSITION = "position"
    READY = "ready"
    RECEIVING = "receiving"
    CONTROLLED = "controlled"
    LOST = "lost"


S = ReceiveState


@dataclass(frozen=True)
class ReceiveParams:
    ready_distance: float = 0.07  # m from the spot that counts as in place
    ready_heading: float = math.radians(12.0)  # heading error that counts as facing the ball
    ready_speed: float = 0.25  # m/s, settled
    reevaluate: float = 0.25  # s between new choices of the waiting point
    control_frames: int = 3  # frames in control before Succeeded
    late: float = 2.5  # s past the announced arrival: the pass is lost
    # An opponent this close to the ball (m), and closer than us, has taken it ...
    opponent_has_it: float = 0.13
    # ... unless the ball still moves faster than this (m/s): a pass flying past or over an
    # opponent (a chip is seen as airborne only a few frames after the kick) is not theirs.
    opponent_has_it_speed: float = 1.0
    default_region: tuple[float, float, float, float] = (0.05, -0.8, 0.75, 0.8)  # F fractions
    passing: PassingParams = field(default_factory=PassingParams)
    intercept: InterceptParams = field(default_factory=InterceptParams)


class ReceivePass(Tactic):
    name = "receive_pass"
    is_active = True
    kind = "flat"
    TRANSITIONS = {
        S.POSITION: frozenset({S.READY, S.RECEIVING}),
        S.READY: frozenset({S.POSITION, S.RECEIVING}),
        S.RECEIVING: frozenset({S.CONTROLLED, S.LOST}),
        S.CONTROLLED: frozenset({S.RECEIVING}),
        S.LOST: frozenset(),
    }

    def __init__(self, region: Region | None = None, params: ReceiveParams | None = None) -> None:
        super().__init__()
        self.region = region
        self.params = params or ReceiveParams()
        self.ball = BallTracker()
        self.link = ReceiverLink(self.kind, self.params.passing)
        self.intercept = Intercept(self.params.intercept)
        self.state = S.POSITION
        self.why = "start"
        self.spot: np.ndarray | None = None  # where the ball should meet the face
        self._chosen_t = -math.inf
        self._control_count = 0
        self._offer_spot: np.ndarray | None = None

    def go(self, new: ReceiveState, why: str) -> None:
        if new == self.state:
            return
        if new not in self.TRANSITIONS[self.state]:
            raise RuntimeError(f"{self.name}: {self.state} -> {new} not allowed")
        self.state, self.why = new, why

    # ----- where to wait -----------------------------------------------------------------

    def bounds(self, ctx: TacticContext, ball_xy) -> tuple[float, ...]:
        f = ctx.field
        if self.region is not None:
            return resolve_region(self.region, ball_xy, f)
        x0, y0, x1, y1 = self.params.default_region
        return (x0 * f.half_length, y0 * f.half_width, x1 * f.half_length, y1 * f.half_width)

    def choose_spot(self, ctx: TacticContext, robot: RobotState, ball) -> np.ndarray:
        """The face point where the ball should meet us."""
        plan = self.link.plan(ctx, robot.robot_id)
        if plan is not None and plan.target is not None:
            self.spot = np.asarray(plan.target, float)
        if ctx.t - self._chosen_t >= self.params.reevaluate or self.spot is None:
            self._chosen_t = ctx.t
            previous = None if self.spot is None else self.spot - TOUCH * unit(ball.pos - self.spot)
            centre = choose_receive_point(
                ctx,
                robot,
                self.bounds(ctx, ball.pos),
                self.kind,
                previous,
                self.params.passing,
                passer_id=None if plan is None else plan.passer_id,
            )
            centre = legal_point(ctx, robot.robot_id, centre)
            spot = centre + TOUCH * unit(ball.pos - centre)
            if plan is None or plan.target is None:
                self.spot = spot
            self._offer_spot = spot
        return self.spot

    def wait_pose(self, ball_xy, spot) -> tuple[np.ndarray, float]:
        u = unit(np.asarray(ball_xy) - spot)
        return spot - TOUCH * u, math.atan2(u[1], u[0])

    # ----- the frame ---------------------------------------------------------------------

    def _lost(self, ctx, robot, ball) -> str:
        p = self.params
        if self.intercept.state == InterceptState.MISSED:
            return "missed the ball"
        opp, d_opp = nearest_robot(ctx.world.theirs, ball.pos)
        d_us = float(np.hypot(*(ball.pos - robot.pos)))
        held = ball.speed < p.opponent_has_it_speed and not ball.airborne
        if opp is not None and d_opp < p.opponent_has_it and d_opp < d_us and held:
            return "an opponent has the ball"
        plan = self.link.plan(ctx, robot.robot_id)
        if plan is not None and ctx.t > plan.eta + p.late:
            return "far too late"
        if self.link.kick_seen_t is not None and ctx.t - self.link.kick_seen_t > 6.0:
            return "far too late"
        return ""

    def _decide(self, ctx, robot: RobotState, ball) -> None:
        p = self.params
        if self.state in (S.POSITION, S.READY):
            if ball.known and self.link.kicked(ctx, robot, ball):
                self.link.set_ready(ctx, robot.robot_id, False)
                self.intercept.reset(ctx.t, "pass kicked")
                self.go(S.RECEIVING, "pass kicked")
                return
            if self.spot is None or not ball.known:
                return
            pos, heading = self.wait_pose(ball.pos, self.spot)
            there = float(np.hypot(*(robot.pos - pos))) < p.ready_distance
            facing = abs(math.remainder(robot.heading - heading, 2 * math.pi)) < p.ready_heading
            still = float(np.hypot(*robot.vel)) < p.ready_speed
            if self.state == S.POSITION and there and facing and still:
                self.go(S.READY, "in place facing the ball")
            elif self.state == S.READY and not (there and facing):
                self.go(S.POSITION, "off the spot")
        elif self.state == S.RECEIVING:
            if self.intercept.state == InterceptState.CONTROL:
                self._control_count += 1
                if self._control_count >= p.control_frames:
                    self.go(S.CONTROLLED, "ball controlled")
                return
            self._control_count = 0
            why = self._lost(ctx, robot, ball)
            if why:
                self.go(S.LOST, why)
        elif self.state == S.CONTROLLED and self.intercept.state not in (
            InterceptState.CONTROL,
            InterceptState.SECURE,
        ):
            self.go(S.RECEIVING, "ball got away")

    def step(self, ctx: TacticContext, robot: RobotState) -> Intent:
        ball = self.ball.update(ctx.world)
        traj = self.ball.trajectory(ctx.world)
        if self.state in (S.POSITION, S.READY) and ball.known:
            self.choose_spot(ctx, robot, ball)
            self.link.offer(
                ctx, robot.robot_id, self._offer_spot if self._offer_spot is not None else self.spot
            )
        self._decide(ctx, robot, ball)
        self.debug = {
            "state": str(self.state),
            "why": self.why,
            "spot": None if self.spot is None else [round(float(v), 3) for v in self.spot],
        }
        if self.state in (S.POSITION, S.READY):
            self.link.set_ready(ctx, robot.robot_id, self.state == S.READY)
            self._status = Status.IN_PROGRESS
            if not ball.known or self.spot is None:
                return make_intent(
                    robot.pos, robot.heading, fallback=robot.pos, label=f"{self.name}: wait"
                )
            pos, heading = self.wait_pose(ball.pos, self.spot)
            return make_intent(
                off_the_ball(ctx, robot.robot_id, pos),
                heading,
                fallback=robot.pos,
                dribbler_rpm=3000.0 if self.state == S.READY else 0.0,
                label=f"{self.name}: {self.state}",
            )
        if self.state == S.LOST:
            self._status = Status.FAILED
            self.link.withdraw(ctx, robot.robot_id)
            face = math.atan2(*(ball.pos - robot.pos)[::-1]) if ball.known else robot.heading
            return make_intent(robot.pos, face, fallback=robot.pos, label=f"{self.name}: lost")
        out = self.intercept.step(ctx, robot, ball, traj, label=self.name)
        self.debug["intercept"] = self.intercept.describe()
        if self.state == S.CONTROLLED:
            self._status = Status.SUCCEEDED
            self.link.withdraw(ctx, robot.robot_id)
        else:
            self._status = Status.BUSY
        return out

    def target(self, ctx: TacticContext) -> np.ndarray:
        ball = np.asarray(ctx.world.ball.pos, float)[:2]
        if self.spot is not None:
            return self.spot
        if not np.all(np.isfinite(ball)):
            ball = np.zeros(2)
        b = self.bounds(ctx, ball)
        return (
            np.array([b[0], b[1]])
            if len(b) == 3
            else np.array([(b[0] + b[2]) / 2, (b[1] + b[3]) / 2])
        )


def build(call: TacticCall) -> ReceivePass:
    region = call.get("region")
    return ReceivePass(region if isinstance(region, Region) else None)
