"""one_touch: meet the pass on its way and redirect it into the goal at once (seed paper V-B).

Runs after receive_pass (the pass is normally already on its way) or stands where it is until
the pass comes. While the ball comes, the robot puts the centre of its face on the ball's path
with the heading the one-touch model asks for (skills/one_touch_aim.py, skills/redirect.py),
the kicker armed. When the pass-to-shot angle is outside what a one-touch can do (the paper:
30-90 deg) it receives the ball and turns to shoot instead (receive-turn-shoot).

Tactic states (`OneTouch.TRANSITIONS`):

    WAITING    --the pass is on its way, angle fits----------> REDIRECTING
    WAITING    --the pass is on its way, angle does not fit--> TURN_SHOOT
    REDIRECTING --redirected toward the goal-----------------> DONE (Succeeded)
    REDIRECTING --missed---------------------------------------> FAILED
    TURN_SHOOT --shot--------------------------------------------> DONE (Succeeded)
    TURN_SHOOT --the ball was lost-------------------------------> FAILED

Status: IN_PROGRESS while waiting, BUSY while the ball comes, SUCCEEDED once the ball is
redirected toward the goal, FAILED when the pass was missed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from enum import StrEnum

import numpy as np

from smallsize.skills.ball import TOUCH, heading_vec, unit
from smallsize.skills.base import make_intent
from smallsize.skills.kick_ball import KickBall, KickBallState, KickRequest
from smallsize.skills.kicking import KickParams, goal_target, kick_speed_for
from smallsize.skills.legal import legal_point, off_the_ball
from smallsize.skills.one_touch_aim import calibrated, solve_heading
from smallsize.skills.passing import (
    PassingParams,
    ReceiverLink,
    choose_receive_point,
    pass_to_shot_angle,
    resolve_region,
)
from smallsize.skills.play_ball import BallTracker
from smallsize.skills.redirect import Redirect, RedirectParams, RedirectState, header_push
from smallsize.strategy.play import Region, TacticCall
from smallsize.tactics.base import Intent, Status, Tactic, TacticContext
from smallsize.tactics.shoot import heading_to_goal
from smallsize.world.state import RobotState

__all__ = ["OneTouch", "OneTouchTacticParams", "build"]


class OneTouchState(StrEnum):
    WAITING = "waiting"
    REDIRECTING = "redirecting"
    TURN_SHOOT = "turn_shoot"
    DONE = "done"
    FAILED = "failed"


S = OneTouchState


@dataclass(frozen=True)
class OneTouchTacticParams:
    # Pass-to-shot angles (deg) a one-touch handles; outside, receive and turn to shoot. The
    # paper gives 30-90 deg; the model still solves a little beyond.
    min_angle: float = 25.0
    max_angle: float = 95.0
    # Largest angle (deg) between the face normal and the incoming ball: a slow pass and a
    # strong kick turn the face almost along the ball's path, where it only grazes the ball
    # and the model's aim is off by tens of degrees in the simulator.
    max_incidence: float = 60.0
    goal_slack: float = 0.2  # m outside a post that still counts as "toward the goal"
    ready_distance: float = 0.08  # m, in place for the ready signal
    reevaluate: float = 0.25  # s between new choices of the waiting point (with a region)
    redirect: RedirectParams = field(default_factory=RedirectParams)
    passing: PassingParams = field(default_factory=PassingParams)
    kick: KickParams = field(default_factory=KickParams)  # the turn-and-shoot's kick
    # Where a redirect aims (goal_target): a redirected ball goes 1-5 deg off the model's
    # direction (calibration, held-out: 5-20 cm at 2-3 m), so the aim keeps 8 cm inside the
    # posts (a shot's 3 cm sent redirects just past the post).
    aim: KickParams = field(default_factory=lambda: KickParams(post_margin=0.08))


class OneTouch(Tactic):
    name = "one_touch"
    is_active = True
    header = False
    calibrated_header = True  # a header takes the team's calibrated model (ctx.shared)
    kind = "one_touch"
    TRANSITIONS = {
        S.WAITING: frozenset({S.REDIRECTING, S.TURN_SHOOT}),
        S.REDIRECTING: frozenset({S.DONE, S.FAILED}),
        S.TURN_SHOOT: frozenset({S.DONE, S.FAILED}),
        S.DONE: frozenset(),
        S.FAILED: frozenset(),
    }

    def __init__(
        self, region: Region | None = None, params: OneTouchTacticParams | None = None
    ) -> None:
        super().__init__()
        self.region = region
        self.params = params or OneTouchTacticParams()
        self.ball = BallTracker()
        self.link = ReceiverLink(self.kind, self.params.passing)
        self.redirect = Redirect(self.params.redirect, header=self.header)
        self.kicker = KickBall()
        self.state = S.WAITING
        self.why = "start"
        self.spot: np.ndarray | None = None  # robot centre to wait at
        self._chosen_t = -math.inf
        self.angle_deg: float | None = None
        self.incidence_deg: float | None = None

    def go(self, new: OneTouchState, why: str) -> None:
        if new == self.state:
            return
        if new not in self.TRANSITIONS[self.state]:
            raise RuntimeError(f"{self.name}: {self.state} -> {new} not allowed")
        self.state, self.why = new, why

    # ----- where to shoot and to wait ------------------------------------------------------

    def wait_back(self) -> float:
        """How far (m) behind the pose that meets the ball the robot waits (a header's run-up)."""
        return 0.0

    def shot_point(self, ctx: TacticContext, robot: RobotState, point) -> np.ndarray:
        return goal_target(
            ctx.world, point, exclude_id=robot.robot_id, params=self.params.aim
        ).point

    def wait_spot(self, ctx: TacticContext, robot: RobotState, ball) -> np.ndarray:
        """Where the robot centre waits before the pass (the region's best point, or here)."""
        plan = self.link.plan(ctx, robot.robot_id)
        if self.spot is None:
            self.spot = robot.pos.copy()
        if self.region is not None and ctx.t - self._chosen_t >= self.params.reevaluate:
            self._chosen_t = ctx.t
            bounds = resolve_region(self.region, ball.pos, ctx.field)
            self.spot = choose_receive_point(
                ctx,
                robot,
                bounds,
                self.kind,
                self.spot,
                self.params.passing,
                passer_id=None if plan is None else plan.passer_id,
            )
        return legal_point(ctx, robot.robot_id, self.spot)

    def wait_pose(self, ctx, robot, ball, centre) -> tuple[np.ndarray, float, np.ndarray]:
        """(robot centre, heading, face point) for meeting a pass from the ball's spot."""
        incoming = unit(centre - ball.pos)
        face = centre + TOUCH * unit(ball.pos - centre)
        if not np.any(incoming):
            return centre, robot.heading, face
        g = self.shot_point(ctx, robot, face) - face
        v0 = incoming * self.params.passing.one_touch_arrival
        try:
            if self.header:
                rp = self.redirect.params
                sol = solve_heading(v0, g, header_push(rp), rp.header_model)
            else:
                sol = solve_heading(
                    v0, g, self.params.redirect.shot_speed, self.redirect.params.model
                )
            heading = sol.heading
        except ValueError:
            heading = math.atan2(-incoming[1], -incoming[0])
        return face - TOUCH * heading_vec(heading), heading, face

    def incidence(self, ctx, robot, ball, face) -> float:
        """Angle (deg) between the face's normal and the way back to the incoming ball at the
        heading the model asks for: near 90 the ball would only graze the face."""
        v = ball.vel if ball.speed > 0.1 else unit(face - ball.pos)
        v0 = unit(v) * max(ball.speed * 0.8, 0.5)
        g = self.shot_point(ctx, robot, face) - face
        try:
            sol = solve_heading(v0, g, self.params.redirect.shot_speed, self.redirect.params.model)
        except ValueError:
            return 90.0
        back = -unit(v0)
        cos = float(back @ heading_vec(sol.heading))
        return math.degrees(math.acos(max(-1.0, min(1.0, cos))))

    # ----- the frame ----------------------------------------------------------------------

    def _decide(self, ctx: TacticContext, robot: RobotState, ball) -> None:
        p = self.params
        if self.state == S.WAITING:
            if ball.known and self.link.kicked(ctx, robot, ball):
                face = robot.pos + TOUCH * heading_vec(robot.heading)
                c = math.degrees(
                    pass_to_shot_angle(ball.pos, face, self.shot_point(ctx, robot, face))
                )
                self.angle_deg = c
                self.incidence_deg = self.incidence(ctx, robot, ball, face)
                self.link.set_ready(ctx, robot.robot_id, False)
                fits = p.min_angle <= c <= p.max_angle and self.incidence_deg <= p.max_incidence
                if fits or self.header:
                    self.go(S.REDIRECTING, f"pass on its way, pass-to-shot {c:.0f} deg")
                else:
                    self.go(
                        S.TURN_SHOOT,
                        f"pass-to-shot {c:.0f} deg, incidence "
                        f"{self.incidence_deg:.0f} deg: receive and turn",
                    )
        elif self.state == S.REDIRECTING:
            if self.redirect.state == RedirectState.DONE:
                toward = heading_to_goal(ctx.field, ball.pos, ball.vel, p.goal_slack)
                self.go(
                    S.DONE if toward else S.FAILED,
                    "redirected at the goal" if toward else "redirected off target",
                )
            elif self.redirect.state == RedirectState.MISSED:
                self.go(S.FAILED, f"missed: {self.redirect.why}")
        elif self.state == S.TURN_SHOOT:
            if self.kicker.kicked:
                self.go(S.DONE, "received, turned and shot")
            elif self.kicker.debug.get("get_missed"):
                self.go(S.FAILED, "missed the pass")

    def step(self, ctx: TacticContext, robot: RobotState) -> Intent:
        model = calibrated(ctx.shared, self.params.redirect.model)
        if not self.header and model != self.redirect.params.model:
            self.redirect.params = replace(self.redirect.params, model=model)
        if self.header and self.calibrated_header:
            # A header does not kick: the face alone turns the ball. The paper aims it by pure
            # reflection; where the team has calibrated how its face reflects the ball (the
            # simulator's keeps about 0.3 of the normal part, not all), that model is used.
            hm = calibrated(ctx.shared, self.params.redirect.header_model)
            if hm != self.redirect.params.header_model:
                self.redirect.params = replace(self.redirect.params, header_model=hm)
        ball = self.ball.update(ctx.world)
        traj = self.ball.trajectory(ctx.world)
        self._decide(ctx, robot, ball)
        self.debug = {"state": str(self.state), "why": self.why, "angle_deg": self.angle_deg}
        if self.state == S.WAITING:
            self._status = Status.IN_PROGRESS
            if not ball.known:
                return make_intent(
                    robot.pos, robot.heading, fallback=robot.pos, label=f"{self.name}: wait"
                )
            centre = self.wait_spot(ctx, robot, ball)
            pos, heading, face = self.wait_pose(ctx, robot, ball, centre)
            plan = self.link.plan(ctx, robot.robot_id)
            if plan is not None and plan.target is not None and plan.kicked_t is None:
                # The passer aims at our face: stand so the face is where it aims.
                face = np.asarray(plan.target, float)
                pos, heading, _ = self.wait_pose(
                    ctx, robot, ball, face - TOUCH * unit(ball.pos - face)
                )
                pos = face - TOUCH * heading_vec(heading)
            pos = pos - self.wait_back() * heading_vec(heading)
            self.link.offer(ctx, robot.robot_id, face, self.shot_point(ctx, robot, face))
            there = float(np.hypot(*(robot.pos - pos))) < self.params.ready_distance
            self.link.set_ready(ctx, robot.robot_id, there)
            return make_intent(
                off_the_ball(ctx, robot.robot_id, pos),
                heading,
                fallback=robot.pos,
                label=f"{self.name}: wait",
            )
        if self.state in (S.DONE, S.FAILED):
            self._status = Status.SUCCEEDED if self.state == S.DONE else Status.FAILED
            self.link.withdraw(ctx, robot.robot_id)
            face = math.atan2(*(ball.pos - robot.pos)[::-1]) if ball.known else robot.heading
            return make_intent(
                robot.pos, face, fallback=robot.pos, label=f"{self.name}: {self.state}"
            )
        self._status = Status.BUSY
        if self.state == S.TURN_SHOOT:
            gt = goal_target(ctx.world, ball.pos, exclude_id=robot.robot_id)
            req = KickRequest(gt.lo, gt.hi, kick_speed_for(self.params.kick.shot_speed, robot))
            out = self.kicker.step(ctx, robot, ball, traj, req, label=f"{self.name}: turn")
            if self.kicker.state == KickBallState.KICKED:
                self._status = Status.SUCCEEDED
            return out
        out = self.redirect.step(
            ctx,
            robot,
            ball,
            traj,
            lambda q: self.shot_point(ctx, robot, q),
            wait_point=robot.pos,
            wait_heading=robot.heading,
            label=self.name,
        )
        self.debug["redirect"] = self.redirect.describe()
        return out

    def target(self, ctx: TacticContext) -> np.ndarray:
        if self.spot is not None:
            return self.spot
        ball = np.asarray(ctx.world.ball.pos, float)[:2]
        return ball if np.all(np.isfinite(ball)) else np.zeros(2)


def build(call: TacticCall) -> OneTouch:
    return OneTouch()
