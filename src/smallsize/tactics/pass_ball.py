"""pass <role> [speed=<m/s>]: a flat pass to the robot holding another role of the play.

The passer and the receiver coordinate through the team's PassBoard (seed paper IV): the
receiver offers the point where it will meet the ball (skills/passing.py), the passer announces
its plan to that point (kind, kick speed, expected arrival) and takes the ball; it kicks when the
receiver reports ready, or when the chance decays: it has waited `max_wait`, an opponent closes
in on the ball, or the restart's time runs out. The kick speed gives the ball `arrival_speed` at
the receiver under the declared two-phase ball model.

Tactic states (`PassBall.TRANSITIONS`):

    PREPARE --kicked----------------------------------------> KICKED (Succeeded)
    PREPARE --no receiver for `no_receiver_grace`------------> FAILED
    KICKED  --it was our restart's kick---------------------> AFTER (keeps off the ball)

Status: IN_PROGRESS getting the ball, BUSY at the ball, SUCCEEDED on the kick, FAILED without a
receiver.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from smallsize.skills.ball import TOUCH, nearest_robot, unit
from smallsize.skills.base import make_intent
from smallsize.skills.kick_ball import (
    KickBall,
    KickBallParams,
    KickBallState,
    KickRequest,
    our_restart,
)
from smallsize.skills.kicking import KickParams, kick_speed_for, lane_clearance
from smallsize.skills.passing import (
    PassingParams,
    board,
    get_offer,
    pass_eta,
    pass_speed,
    single_offer,
)
from smallsize.skills.play_ball import BallTracker, playable, role_option, speed_option
from smallsize.skills.restart import double_touch_forbidden, keep_away, note_restart_kick
from smallsize.strategy.play import TacticCall
from smallsize.tactics.base import Intent, Status, Tactic, TacticContext, travel_time
from smallsize.tactics.signals import PassPlan
from smallsize.world.state import RobotState

__all__ = ["PassBall", "PassParams", "build"]


class PassState(StrEnum):
    PREPARE = "prepare"
    KICKED = "kicked"
    AFTER = "after"
    FAILED = "failed"


S = PassState


@dataclass(frozen=True)
class PassParams:
    # Longest wait (s) at the ball for the receiver's ready before passing anyway.
    max_wait: float = 1.5
    # An opponent this close to the ball (m, centre to ball) means the chance decays: pass now.
    pressure: float = 0.45
    # Pass anyway when the restart's remaining time drops below this (s).
    restart_reserve: float = 2.0
    no_receiver_grace: float = 1.0  # s without a receiver before the pass fails
    # The announced target moves only when the receiver's point moved this much (m).
    target_hysteresis: float = 0.08
    # Aim tolerance at the receiver (m either side): it can step that far to meet the ball.
    lateral_tol: float = 0.06
    # A lane closer than this to an opponent (m) is blocked: wait (up to 2 x max_wait).
    lane_room: float = 0.2
    busy_distance: float = 0.35  # m, at the ball: BUSY
    kind: str = "flat"
    chip_angle_deg: float = 0.0  # > 0: a chip pass (chip_pass.py)
    kick: KickParams = field(default_factory=KickParams)
    passing: PassingParams = field(default_factory=PassingParams)
    kick_ball: KickBallParams = field(default_factory=KickBallParams)


class PassBall(Tactic):
    name = "pass"
    is_active = True
    TRANSITIONS = {
        S.PREPARE: frozenset({S.KICKED, S.FAILED}),
        S.KICKED: frozenset({S.AFTER}),
        S.AFTER: frozenset(),
        S.FAILED: frozenset(),
    }

    def __init__(
        self,
        receiver_role: int | None = None,
        speed: float | None = None,
        *,
        receiver_id: int | None = None,
        params: PassParams | None = None,
    ) -> None:
        super().__init__()
        self.receiver_role = receiver_role
        self.receiver_id = receiver_id
        self.speed = speed
        self.params = params or PassParams()
        self.ball = BallTracker()
        self.kicker = KickBall(self.params.kick_ball)
        self.state = S.PREPARE
        self.why = "start"
        self.target_point: np.ndarray | None = None
        self.kind = self.params.kind
        self.plan_speed = 0.0
        self._no_receiver_since: float | None = None
        self._ready_wait_since: float | None = None

    def go(self, new: PassState, why: str) -> None:
        if new == self.state:
            return
        if new not in self.TRANSITIONS[self.state]:
            raise RuntimeError(f"pass: {self.state} -> {new} not allowed")
        self.state, self.why = new, why

    # ----- the receiver and the plan ------------------------------------------------------

    def receiver(self, ctx: TacticContext, robot: RobotState) -> RobotState | None:
        rid = self.receiver_id
        if rid is None and self.receiver_role is not None:
            rid = ctx.role_robots.get(self.receiver_role)
        if rid is None:
            offer = single_offer(ctx, self.params.passing)
            rid = None if offer is None else offer.receiver_id
        if rid is None or rid == robot.robot_id:
            return None
        return ctx.world.our_robot(rid)

    def _target(self, ctx, receiver: RobotState, ball) -> np.ndarray:
        offer = get_offer(ctx, receiver.robot_id, self.params.passing)
        if offer is not None:
            point = np.asarray(offer.point, float)
            self.kind = self.kind_for(offer.kind)
        else:
            point = receiver.pos + TOUCH * unit(ball.pos - receiver.pos)
        if self.target_point is None or float(np.hypot(*(point - self.target_point))) > (
            self.params.target_hysteresis
        ):
            self.target_point = point
        return self.target_point

    def kind_for(self, offered: str) -> str:
        """The pass kind to announce for the kind of pass the receiver offers to take."""
        return "one_touch" if offered == "one_touch" else "flat"

    def _eta_after_kick(self, distance: float, ctx) -> float:
        """Seconds from the kick until the ball reaches the receiver."""
        return pass_eta(distance, self.plan_speed, ctx.field.ball_model)

    def kick_request(self, ctx, robot, ball, target, may_kick) -> KickRequest:
        p = self.params
        d = float(np.hypot(*(target - ball.pos)))
        centre = math.atan2(*(target - ball.pos)[::-1])
        half = math.atan2(p.lateral_tol, max(d, 0.1))
        speed = (
            self.speed
            if self.speed is not None
            else pass_speed(d, self.kind, ctx.field.ball_model, p.passing)
        )
        self.plan_speed = speed
        return KickRequest(
            centre - half,
            centre + half,
            kick_speed_for(speed, robot, p.kick),
            0.0,
            "delta",
            may_kick,
        )

    def _may_kick(self, ctx, robot, ball, receiver, plan, target) -> tuple[bool, str]:
        p = self.params
        aligned = self.kicker.state in (
            KickBallState.AIM,
            KickBallState.LINE_UP,
            KickBallState.STRIKE,
        )
        if not aligned:
            self._ready_wait_since = None
            return False, "getting the ball"
        if self._ready_wait_since is None:
            self._ready_wait_since = ctx.t
        waited = ctx.t - self._ready_wait_since
        lane = lane_clearance(ctx.world, ball.pos, target, theirs_only=True)
        opp, d_opp = nearest_robot(ctx.world.theirs, ball.pos)
        game = ctx.game
        remaining = None if game is None else game.action_time_remaining
        if opp is not None and d_opp < p.pressure:
            return True, "under pressure"
        if remaining is not None and our_restart(game) and remaining < p.restart_reserve:
            return True, "restart time running out"
        if lane < p.lane_room and waited < 2 * p.max_wait:
            return False, "lane blocked"
        if plan is not None and plan.receiver_ready:
            return True, "receiver ready"
        if waited > p.max_wait:
            return True, "waited long enough"
        return False, "waiting for the receiver"

    # ----- the frame ----------------------------------------------------------------------

    def step(self, ctx: TacticContext, robot: RobotState) -> Intent:
        p = self.params
        ball = self.ball.update(ctx.world)
        traj = self.ball.trajectory(ctx.world)
        passes = board(ctx)
        self.debug = {"state": str(self.state), "why": self.why}
        if self.state == S.FAILED:
            self._status = Status.FAILED
            return make_intent(robot.pos, robot.heading, fallback=robot.pos, label="pass: failed")
        if self.state in (S.KICKED, S.AFTER):
            self._status = Status.SUCCEEDED
            if self.state == S.KICKED and double_touch_forbidden(ctx, robot.robot_id, ball):
                self.go(S.AFTER, "restart kick: no second touch")
            if self.state == S.AFTER or double_touch_forbidden(ctx, robot.robot_id, ball):
                return keep_away(ctx, robot, ball, label="pass: after")
            face = math.atan2(*(ball.pos - robot.pos)[::-1]) if ball.known else robot.heading
            return make_intent(robot.pos, face, fallback=robot.pos, label="pass: kicked")
        receiver = self.receiver(ctx, robot)
        if receiver is None:
            self._no_receiver_since = self._no_receiver_since or ctx.t
            if ctx.t - self._no_receiver_since > p.no_receiver_grace:
                passes.cancel(robot.robot_id)
                self.go(S.FAILED, "no receiver")
                self._status = Status.FAILED
                return make_intent(
                    robot.pos, robot.heading, fallback=robot.pos, label="pass: no receiver"
                )
            target = ball.pos + np.array([1.0, 0.0]) if ball.known else robot.pos
        else:
            self._no_receiver_since = None
            target = self._target(ctx, receiver, ball) if ball.known else receiver.pos
        plan = passes.by_passer(robot.robot_id)
        may, why = self._may_kick(ctx, robot, ball, receiver, plan, target)
        if receiver is None:
            may = False
        req = (
            self.kick_request(ctx, robot, ball, target, may)
            if ball.known
            else KickRequest(0.0, 0.0, 0.0, may_kick=False)
        )
        ok, why_not = playable(ctx, robot.robot_id, ball)
        if receiver is not None and ball.known:
            d = float(np.hypot(*(target - ball.pos)))
            t_kick = (
                ctx.t
                if self.kicker.state == KickBallState.AIM
                else ctx.t + travel_time(robot, ball.pos)
            )
            eta = t_kick + self._eta_after_kick(d, ctx)
            passes.announce(
                PassPlan(
                    robot.robot_id,
                    receiver.robot_id,
                    (float(target[0]), float(target[1])),
                    self.kind,
                    self.plan_speed,
                    float(min(eta, ctx.t + 30.0)),
                    ctx.t,
                )
            )
        out = self.kicker.step(ctx, robot, ball, traj, req, reachable=ok, label="pass")
        if self.kicker.kicked:
            passes.kicked(robot.robot_id, ctx.t)
            if self.kicker.restart_kick:
                note_restart_kick(ctx, robot.robot_id, ball.pos)
            self.go(S.KICKED, self.kicker.why)
            self._status = Status.SUCCEEDED
        else:
            at_ball = self.kicker.state in (KickBallState.AIM, KickBallState.STRIKE) or (
                self.kicker.near_ball(robot, ball, p.busy_distance) and ok
            )
            self._status = Status.BUSY if at_ball else Status.IN_PROGRESS
        self.debug.update(
            kick=self.kicker.describe(),
            may_kick=why,
            receiver=None if receiver is None else receiver.robot_id,
            target=None if target is None else [round(float(v), 3) for v in target],
        )
        if why_not:
            self.debug["waiting"] = why_not
        return out

    def target(self, ctx: TacticContext) -> np.ndarray:
        ball = np.asarray(ctx.world.ball.pos, float)[:2]
        return ball if np.all(np.isfinite(ball)) else np.zeros(2)


def build(call: TacticCall) -> PassBall:
    return PassBall(receiver_role=role_option(call, "target"), speed=speed_option(call))
