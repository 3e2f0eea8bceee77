"""Redirect a moving ball at a target without stopping it: the one-touch pass-and-shoot and the
chip "header" (seed paper V-B).

Each frame the skill picks the contact point P on the ball's predicted path (for a flat ball
the point of the path nearest to the robot that it can reach in time; for a header the point
where the chipped ball comes down through `header_height`), solves the one-touch model for the
heading that sends the ball from P at the target (`one_touch_aim.solve_heading`), and puts the
robot so that P lies on the centre of its face: centre = P - TOUCH * Rh(heading). A one-touch
arms the kicker (speed chosen so the predicted outgoing ball stays under the rule's limit); a
header does not kick and aims by pure reflection (beta = 0, gamma = 1).

States and transitions (`Redirect.TRANSITIONS`):

    WAIT     --a ball comes our way (a planned contact point exists)--> POSITION
    POSITION --the ball is about to arrive----------------------------> STRIKE
    STRIKE   --the ball arrives too late / the path moved-------------> POSITION
    POSITION, STRIKE --touched, and the ball leaves-------------------> DONE
    POSITION, STRIKE --the ball went past or stopped, untouched-------> MISSED
    MISSED   --a new contact point is reachable-----------------------> POSITION
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from smallsize.skills.ball import TOUCH, BallView, guarded_kick, heading_vec
from smallsize.skills.base import Skill, make_intent
from smallsize.skills.intercept import InterceptParams
from smallsize.skills.legal import legal_point
from smallsize.skills.one_touch_aim import (
    OneTouchParams,
    header_params,
    kick_for_speed,
    solve_heading,
)
from smallsize.tactics.base import Intent
from smallsize.world.state import RobotState

__all__ = ["ContactPlan", "Redirect", "RedirectParams", "RedirectState", "plan_contact"]


class RedirectState(StrEnum):
    WAIT = "wait"
    POSITION = "position"
    STRIKE = "strike"
    DONE = "done"
    MISSED = "missed"


S = RedirectState


@dataclass(frozen=True)
class RedirectParams:
    # Predicted ball speed after a one-touch kick (m/s): under the 6.5 m/s rule with room for
    # the model's error on the reflected part (the simulator reflects 0.2-0.5 of the normal).
    shot_speed: float = 5.0
    max_kick: float = 6.0  # m/s, kicker setting cap
    strike_time: float = 0.35  # s before the ball arrives: hold still, kicker armed
    arm_distance: float = 0.8  # m, the kicker is armed once the ball is this close
    header_height: float = 0.075  # m, ball centre at half the robot's 0.15 m height
    touch_slack: float = 0.03  # m beyond the face contact that counts as a touch
    min_ball_speed: float = 0.3  # m/s, slower balls are not redirected (received instead)
    reach: InterceptParams = field(default_factory=InterceptParams)
    model: OneTouchParams = field(default_factory=OneTouchParams)
    header_model: OneTouchParams = field(default_factory=header_params)
    # A header's run-up (m): the robot waits this far behind its contact pose and drives
    # through it as the ball comes, so the face meets the ball moving (the simulator's face
    # keeps 0-0.5 of a ball's normal speed, so a face standing still sends it off at 1 m/s,
    # scattered by tens of degrees). 0: wait at the contact pose (the paper's header).
    header_runup: float = 0.0
    header_run_time: float = 0.35  # s before the ball arrives that the run-up starts
    header_overshoot: float = 0.35  # m past the contact pose the run-up aims (no braking)
    header_latency: float = 0.055  # s the robot's motion lags its command (radio, servo)
    # The face's speed at contact after the run-up, for the model's k (measured in the header
    # bench: 0.8-1.5 m/s, mean 1.2, along the heading).
    header_contact_speed: float = 1.2


@dataclass(frozen=True)
class ContactPlan:
    ball_point: np.ndarray  # (2,) ball centre at contact
    t_ball: float  # s (absolute)
    v0: np.ndarray  # (2,) ball velocity at contact (predicted)
    heading: float
    robot_point: np.ndarray
    kick_speed: float
    predicted_v1: np.ndarray
    bracketed: bool


def _reach_time(d: np.ndarray, p: InterceptParams) -> np.ndarray:
    ramp = p.speed * p.speed / p.accel
    return np.where(d < ramp, 2.0 * np.sqrt(d / p.accel), d / p.speed + p.speed / p.accel)


def _candidates(traj, t_now: float, header: bool, height: float, horizon: float, dt: float):
    """(times, positions (n,3), velocities (n,3)) where a contact could happen."""
    if header:
        ts = np.arange(t_now + 0.02, min(t_now + horizon, traj.flight_end() + 1e-3), 0.005)
        if ts.size < 2:
            return None
        pos = np.asarray(traj.position(ts))
        vel = np.asarray(traj.velocity(ts))
        z = pos[:, 2]
        # Coming down through the header height.
        hits = np.flatnonzero((z[:-1] > height) & (z[1:] <= height) & (vel[1:, 2] < 0))
        if hits.size == 0:
            return None
        # The first flight only: after a bounce the ball comes down low and slow.
        i = hits[:1] + 1
        return ts[i], pos[i], vel[i]
    t_end = min(t_now + horizon, float(traj.stop_time))
    ts = np.arange(t_now + dt, t_end, dt)
    if ts.size == 0:
        return None
    pos = np.asarray(traj.position(ts))
    vel = np.asarray(traj.velocity(ts))
    low = pos[:, 2] < 0.05
    return ts[low], pos[low], vel[low]


def _project(traj, anchor, t_now: float, p: RedirectParams):
    """The point of a straight ball path nearest to `anchor`, still ahead of the ball:
    (point, time, velocity) or None."""
    origin = getattr(traj, "origin", None)
    direction = getattr(traj, "direction", None)
    if origin is None or direction is None or getattr(traj, "chipped", False):
        return None
    s_now = float(traj.distance(t_now))
    s = float((np.asarray(anchor, float) - origin) @ direction)
    if s <= s_now + 0.05 or s > float(traj.total_distance):
        return None
    t = traj.time_at_distance(s)
    if t is None:
        return None
    v0 = np.asarray(traj.velocity(t))[:2]
    if float(np.hypot(*v0)) < p.min_ball_speed:
        return None
    return origin + s * direction, float(t), v0


def header_speed(p: RedirectParams) -> float:
    """The face's speed (m/s) at a header's contact (0 without a run-up)."""
    return p.header_contact_speed if p.header_runup > 0.0 else 0.0


def header_push(p: RedirectParams) -> float:
    """The model's k for a header: a face moving at u into the ball adds (1 + e) u to its
    normal speed (e: the face's restitution, the model's gamma)."""
    return (1.0 + p.header_model.gamma) * header_speed(p)


def _solve(ball_point, v0, target_fn, p: RedirectParams, header: bool):
    """(heading solution, kicker speed) for redirecting v0 at ball_point toward the target."""
    g = np.asarray(target_fn(ball_point), float) - ball_point
    if float(np.hypot(*g)) < 1e-6:
        return None
    if header:
        return solve_heading(v0, g, header_push(p), p.header_model), 0.0
    k, sol = kick_for_speed(v0, g, p.shot_speed, p.model, p.max_kick)
    return sol, k


def _in_time(robot: RobotState, robot_point, t_hit: float, t_now: float, p: RedirectParams) -> bool:
    d = float(np.hypot(*(np.asarray(robot_point) - robot.pos)))
    if d < p.reach.arrive_tol:
        return t_hit > t_now  # already there
    t_need = float(_reach_time(np.array([d]), p.reach)[0]) + p.reach.reaction
    return t_need + p.reach.slack * 0.5 <= t_hit - t_now


def _make(ball_point, t_hit, v0, target_fn, p, header) -> ContactPlan | None:
    solved = _solve(ball_point, v0, target_fn, p, header)
    if solved is None:
        return None
    sol, k = solved
    robot_point = np.asarray(ball_point, float) - TOUCH * heading_vec(sol.heading)
    return ContactPlan(
        np.array(ball_point, float),
        float(t_hit),
        np.array(v0, float),
        sol.heading,
        robot_point,
        k,
        sol.v1,
        sol.bracketed,
    )


def plan_contact(
    traj,
    robot: RobotState,
    t_now: float,
    target_fn,
    params: RedirectParams,
    header: bool = False,
    anchor=None,
    legal=None,
) -> ContactPlan | None:
    """The contact point, heading and kick for redirecting the ball to target_fn(P) -> point.

    A flat ball is met where its path passes nearest to `anchor` (where the robot's face would
    like to meet it; default its face now) if the robot gets there in time, else at the first
    point of the path it can reach; a chipped ball (header) where it comes down through the
    header height."""
    p = params
    if traj is None:
        return None

    def usable(plan: ContactPlan | None) -> bool:
        if plan is None or not _in_time(robot, plan.robot_point, plan.t_ball, t_now, p):
            return False
        return legal is None or math.hypot(*(legal(plan.robot_point) - plan.robot_point)) < 0.02

    face = robot.pos + heading_vec(robot.heading) * TOUCH if anchor is None else anchor
    if not header:
        exact = _project(traj, face, t_now, p)
        if exact is not None:
            plan = _make(*exact, target_fn, p, header)
            if usable(plan):
                return plan
    c = _candidates(traj, t_now, header, p.header_height, p.reach.horizon, p.reach.dt)
    if c is None or c[0].size == 0:
        return None
    ts, pos, vel = c
    xy, vxy = pos[:, :2], vel[:, :2]
    speed = np.hypot(vxy[:, 0], vxy[:, 1])
    # A lower bound of the reach time (the robot point is within TOUCH of the ball point)
    # screens the candidates; the exact check follows for the survivors.
    d = np.maximum(np.hypot(*(xy - robot.pos).T) - TOUCH, 0.0)
    t_need = _reach_time(d, p.reach)
    ok = (speed > p.min_ball_speed) & (t_need <= ts - t_now)
    if header:
        ok = speed > p.min_ball_speed  # one chance: tried even where the reach looks tight
    first = None
    for i in np.flatnonzero(ok)[:40]:
        plan = _make(xy[i], ts[i], vxy[i], target_fn, p, header)
        if usable(plan):
            return plan
        first = first or plan
    # A header has one chance: try it even when the reach estimate says it is tight.
    return first if header else None


class Redirect(Skill):
    name = "redirect"
    INITIAL = S.WAIT
    TRANSITIONS = {
        S.WAIT: frozenset({S.POSITION, S.MISSED}),
        S.POSITION: frozenset({S.STRIKE, S.DONE, S.MISSED}),
        S.STRIKE: frozenset({S.POSITION, S.DONE, S.MISSED}),
        S.MISSED: frozenset({S.POSITION}),
        S.DONE: frozenset(),
    }

    def __init__(self, params: RedirectParams | None = None, header: bool = False) -> None:
        super().__init__()
        self.params = params or RedirectParams()
        self.header = header
        self.plan: ContactPlan | None = None
        self.touched = False
        self.touch_t: float | None = None
        self.running = False  # a header's run-up is on (the ball is due within run time)

    def _ball_gone(self, robot: RobotState, ball: BallView) -> bool:
        rel = ball.pos - robot.pos
        return float(rel @ ball.vel) > 0.0 and float(np.hypot(*rel)) > 0.3

    def _decide(self, t: float, robot: RobotState, ball: BallView, plan) -> None:
        p = self.params
        dist = float(np.hypot(*(ball.pos - robot.pos)))
        if self.state in (S.POSITION, S.STRIKE) and dist < TOUCH + p.touch_slack + 0.01:
            self.touched, self.touch_t = True, t
        if self.state == S.WAIT:
            if plan is not None:
                self.go(S.POSITION, "ball coming: contact point planned", t)
            return
        if self.state in (S.POSITION, S.STRIKE):
            leaving = float((ball.pos - robot.pos) @ ball.vel) > 0.0 and ball.speed > 0.5
            eta = None if plan is None else plan.t_ball - t
            if self.touched and leaving and dist > TOUCH + 0.02:
                self.go(S.DONE, f"redirected at {ball.speed:.1f} m/s", t)
            elif self.touched and ball.speed <= 0.5 and dist > TOUCH + 0.05:
                self.go(S.DONE, f"touched, the ball left slowly ({ball.speed:.1f} m/s)", t)
            elif not self.touched and (self._ball_gone(robot, ball) or ball.speed < 0.1):
                self.go(S.MISSED, "ball went by" if ball.speed >= 0.1 else "ball stopped", t)
            elif plan is None and not self.touched and ball.speed < p.min_ball_speed:
                self.go(S.MISSED, "ball too slow to redirect", t)
            elif self.state == S.POSITION and eta is not None and eta < p.strike_time:
                self.go(S.STRIKE, "ball about to arrive", t)
            elif self.state == S.STRIKE and eta is not None and eta > p.strike_time + 0.3:
                self.go(S.POSITION, "ball later than planned", t)
        elif self.state == S.MISSED and plan is not None and ball.speed > p.min_ball_speed:
            self.touched = False
            self.go(S.POSITION, "reachable again", t)

    def step(
        self,
        ctx,
        robot: RobotState,
        ball: BallView,
        traj,
        target_fn,
        *,
        wait_point=None,
        wait_heading: float | None = None,
        expect_ball: bool = True,
        label: str = "redirect",
    ) -> Intent:
        """target_fn(contact point) -> where the ball should go. wait_point / wait_heading:
        where to stand before the ball comes."""
        p = self.params

        def legal(q):
            return legal_point(ctx, robot.robot_id, q)

        plan = None
        coming = ball.known and (ball.speed > p.min_ball_speed or ball.airborne)
        if coming and expect_ball and self.state != S.DONE:
            anchor = None
            if self.plan is not None:
                anchor = self.plan.ball_point
            if anchor is None and wait_point is not None:
                anchor = (
                    np.asarray(wait_point, float)
                    + heading_vec(robot.heading if wait_heading is None else wait_heading) * TOUCH
                )
            plan = plan_contact(traj, robot, ctx.t, target_fn, p, self.header, anchor, legal)
        self._decide(ctx.t, robot, ball, plan)
        if plan is not None:
            self.plan = plan
        plan = self.plan if self.state in (S.POSITION, S.STRIKE) else plan
        common = dict(fallback=robot.pos, priority=3)
        if plan is not None:
            self.debug = {
                "contact": [round(float(v), 3) for v in plan.ball_point],
                "heading_deg": round(math.degrees(plan.heading), 1),
                "kick": round(plan.kick_speed, 2),
                "eta": round(plan.t_ball - ctx.t, 2),
                "bracketed": plan.bracketed,
            }
        if self.state in (S.POSITION, S.STRIKE) and plan is not None:
            near = ball.known and float(np.hypot(*(ball.pos - robot.pos))) < p.arm_distance
            kick = plan.kick_speed if (near and not self.header) else 0.0
            kick = guarded_kick(robot, ball, kick)  # once kicked, never again
            goal = plan.robot_point
            max_speed = None
            if self.header and p.header_runup > 0.0 and not self.touched:
                # Wait behind the contact pose; then drive through it at the speed that gets
                # the face there when the ball is (closed loop: what is left over the time
                # left, each frame).
                rh = heading_vec(plan.heading)
                eta = plan.t_ball - ctx.t
                self.running = eta <= p.header_run_time
                if self.running:
                    left = float((plan.robot_point - robot.pos) @ rh)
                    speed = left / max(eta - p.header_latency, 0.02)
                    max_speed = min(max(speed, 0.3), 2.5)
                    goal = plan.robot_point + p.header_overshoot * rh
                else:
                    goal = plan.robot_point - p.header_runup * rh
            return make_intent(
                legal(goal),
                plan.heading,
                kick_speed=kick,
                max_speed=max_speed,
                label=f"{label}: {self.state}",
                **common,
            )
        if self.state == S.DONE:
            return make_intent(robot.pos, robot.heading, label=f"{label}: done", **common)
        # WAIT or MISSED: stand where asked, facing where the ball will come from.
        spot = robot.pos if wait_point is None else legal(wait_point)
        if wait_heading is None and ball.known:
            wait_heading = math.atan2(*(ball.pos - spot)[::-1])
        return make_intent(spot, wait_heading, label=f"{label}: {self.state}", **common)
