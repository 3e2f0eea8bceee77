"""Dribble: carry the ball on the dribbler to a destination (ball placement, dribbling to a
better spot).

Two ways to carry: *push* (the robot behind the ball drives toward the destination, facing it)
and *pull* (the robot on the destination's side faces the ball and backs up, used where the
robot cannot get behind the ball: a ball against the wall or at a defense area). Carrying is slow
because the dribbler pulls the ball back with only about 4 m/s^2.

States and transitions (`Dribble.TRANSITIONS`):

    GRAB    --ball on the face, lined up--------------------------> CARRY
    CARRY   --ball at the destination, slow-----------------------> ARRIVED
    CARRY, ARRIVED --ball off the face------------------------------> GRAB
    ARRIVED --ball pushed away from the destination----------------> CARRY
    CARRY   --dribbled `max_distance` (the 1 m rule)----------------> RELEASE
    RELEASE --the ball separated from the face----------------------> GRAB
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from smallsize.skills.approach import Approach, ApproachParams, ApproachState
from smallsize.skills.ball import TOUCH, BallView, heading_vec, on_face, unit
from smallsize.skills.base import Skill, make_intent
from smallsize.skills.legal import DEFAULT as DEFAULT_LEGAL
from smallsize.skills.legal import LegalParams, is_goalie, legal_point
from smallsize.tactics.base import Intent
from smallsize.world.state import RobotState

__all__ = ["Dribble", "DribbleParams", "DribbleState"]


def wall_escape(field, ball_xy, near: float, escape: float):
    """A point `escape` m straight off the boundary wall(s) for a ball within `near` m of one,
    else None (team frame; the walls are symmetric)."""
    x, y = float(ball_xy[0]), float(ball_xy[1])
    wx = field.half_length + field.boundary_width_goal_line
    wy = field.half_width + field.boundary_width
    nx = -math.copysign(1.0, x) if wx - abs(x) < near else 0.0
    ny = -math.copysign(1.0, y) if wy - abs(y) < near else 0.0
    if nx == 0.0 and ny == 0.0:
        return None
    n = np.array([nx, ny]) / math.hypot(nx, ny)
    return np.array([x, y]) + n * escape


class DribbleState(StrEnum):
    GRAB = "grab"
    CARRY = "carry"
    ARRIVED = "arrived"
    RELEASE = "release"


S = DribbleState


@dataclass(frozen=True)
class DribbleParams:
    push_speed: float = 0.8  # m/s: braking from this does not lose the ball
    pull_speed: float = 0.35  # m/s: backing up, the dribbler alone holds the ball
    # A ball this close to the boundary wall (m, centre to wall) is pulled straight off it
    # first, to a point this far (m) from where it lies, at wall_pull_speed.
    wall_near: float = 0.2
    wall_escape: float = 0.35
    wall_pull_speed: float = 0.15
    pull_slack: float = 0.05  # m the ball may trail the face while pulled before it counts lost
    tolerance: float = 0.05  # m, ball centre to destination that counts as arrived
    leave: float = 0.1  # m, an arrived ball pushed further than this is carried again
    settle_speed: float = 0.15  # m/s, the ball is still enough
    # Near the destination the carrying direction is frozen (m): no spinning on the spot.
    freeze: float = 0.3
    release_time: float = 0.25  # s with the dribbler off before regrabbing
    dribbler_rpm: float = 3000.0
    # A carry longer than this (m) is released first (None: no limit, e.g. ball placement).
    max_distance: float | None = None
    # Where the robot may go (a placer may follow a ball past the field lines).
    legal: LegalParams = DEFAULT_LEGAL


class Dribble(Skill):
    name = "dribble"
    INITIAL = S.GRAB
    TRANSITIONS = {
        S.GRAB: frozenset({S.CARRY, S.ARRIVED}),
        S.CARRY: frozenset({S.ARRIVED, S.GRAB, S.RELEASE}),
        S.ARRIVED: frozenset({S.CARRY, S.GRAB}),
        S.RELEASE: frozenset({S.GRAB}),
    }

    def __init__(self, params: DribbleParams | None = None) -> None:
        super().__init__()
        self.params = params or DribbleParams()
        self.grab = Approach(ApproachParams(legal=self.params.legal))
        self.mode = "push"
        self.direction: np.ndarray | None = None
        self.carry_start: np.ndarray | None = None

    def reset(self, t: float | None = None, why: str = "reset") -> None:
        super().reset(t, why)
        self.grab.reset(t, why)
        self.direction = None
        self.carry_start = None

    def choose_mode(self, ctx, robot: RobotState, ball: BallView, dest, allow_areas) -> str:
        """Push when the spot behind the ball is legal and reachable, else pull."""
        u = unit(np.asarray(dest) - ball.pos)
        if not np.any(u):
            return "push"
        behind = ball.pos - u * 0.25
        touch = ball.pos - u * TOUCH
        ok = all(
            float(
                np.hypot(
                    *(
                        legal_point(
                            ctx,
                            robot.robot_id,
                            q,
                            self.params.legal,
                            allow_own_area=allow_areas,
                            allow_their_area=allow_areas,
                        )
                        - q
                    )
                )
            )
            < 0.02
            for q in (behind, touch)
        )
        return "push" if ok else "pull"

    def _decide(self, ctx, robot, ball: BallView, dest, allow_areas) -> None:
        p, t = self.params, ctx.t
        to_dest = float(np.hypot(*(np.asarray(dest) - ball.pos)))
        face = on_face(robot, ball.pos)
        if self.state == S.GRAB:
            if face and self.grab.state == ApproachState.CONTROL:
                self.carry_start = ball.pos.copy()
                self.go(S.CARRY, f"ball held ({self.mode})", t)
            elif to_dest < p.tolerance and ball.speed < p.settle_speed:
                self.go(S.ARRIVED, "ball already there", t)
        elif self.state == S.CARRY:
            if self.mode == "pull":
                # Backing off, the ball trails the face by a little: not lost yet.
                face = on_face(robot, ball.pos, slack=p.pull_slack)
            if not face:
                self.go(S.GRAB, "ball lost", t)
            elif to_dest < p.tolerance and ball.speed < p.settle_speed:
                self.go(S.ARRIVED, "ball at the destination", t)
            elif (
                p.max_distance is not None
                and self.carry_start is not None
                and float(np.hypot(*(ball.pos - self.carry_start))) > p.max_distance
            ):
                self.go(S.RELEASE, "dribble distance limit", t)
        elif self.state == S.ARRIVED:
            if to_dest > p.leave:
                self.go(S.CARRY if face else S.GRAB, "ball left the destination", t)
        elif self.state == S.RELEASE and not face and self.time_in_state(t) > p.release_time:
            self.go(S.GRAB, "released", t)

    def step(
        self,
        ctx,
        robot: RobotState,
        ball: BallView,
        dest,
        *,
        allow_areas: bool = False,
        label: str = "dribble",
    ) -> Intent:
        """One frame of carrying the ball to `dest` (ball centre, team frame)."""
        p = self.params
        own = allow_areas or is_goalie(ctx, robot.robot_id)
        dest = np.asarray(dest, float)[:2]
        common = dict(
            fallback=robot.pos,
            allow_own_defense_area=own,
            allow_their_defense_area=allow_areas,
            priority=2,
        )
        if not ball.known:
            return make_intent(robot.pos, robot.heading, label=f"{label}: no ball", **common)
        if self.state == S.GRAB and self.grab.state != ApproachState.CONTROL:
            self.mode = self.choose_mode(ctx, robot, ball, dest, allow_areas)
        self._decide(ctx, robot, ball, dest, allow_areas)
        # A ball at the wall is first pulled straight off it, slowly: pulled toward a
        # destination along the wall, it slid along the wall away from the robot's face.
        carry_to, at_wall = dest, False
        if self.mode == "pull":
            off = wall_escape(ctx.field, ball.pos, p.wall_near, p.wall_escape)
            if off is not None:
                carry_to, at_wall = off, True
        to_dest = carry_to - ball.pos
        if self.direction is None or float(np.hypot(*to_dest)) > p.freeze:
            u = unit(to_dest)
            if np.any(u):
                self.direction = u
        u = self.direction if self.direction is not None else heading_vec(robot.heading)
        facing = u if self.mode == "push" else -u
        aim = math.atan2(facing[1], facing[0])
        rpm = p.dribbler_rpm
        self.debug = {"mode": self.mode, "to_dest": round(float(np.hypot(*to_dest)), 3)}

        def legal(q):
            return legal_point(
                ctx, robot.robot_id, q, p.legal, allow_own_area=own, allow_their_area=allow_areas
            )

        if self.state == S.GRAB:
            return self.grab.step(
                ctx,
                robot,
                ball,
                aim,
                allow_own_area=own,
                allow_their_area=allow_areas,
                label=f"{label}: grab",
            )
        if self.state == S.RELEASE:
            return make_intent(robot.pos, robot.heading, label=f"{label}: release", **common)
        if self.state == S.ARRIVED:
            hold = ball.pos - heading_vec(robot.heading) * (TOUCH - 0.005)
            return make_intent(
                legal(hold),
                robot.heading,
                dribbler_rpm=rpm,
                max_speed=0.3,
                label=f"{label}: arrived",
                **common,
            )
        # CARRY: the robot centre where it will be when the ball is at the destination.
        target = carry_to - facing * TOUCH
        speed = p.push_speed if self.mode == "push" else p.pull_speed
        if at_wall:
            speed = p.wall_pull_speed
        return make_intent(
            legal(target), aim, dribbler_rpm=rpm, max_speed=speed, label=f"{label}: carry", **common
        )
