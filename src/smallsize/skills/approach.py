"""Approach: get behind a (nearly) resting ball facing an aim direction, then touch it.

States and transitions (the one table is `Approach.TRANSITIONS`):

    GO_BEHIND --in the cone behind the ball, facing the aim--> TOUCH
    TOUCH     --ball on the face--------------------------------> CONTROL
    TOUCH     --left the cone behind the ball------------------> GO_BEHIND
    CONTROL   --ball off the face, still in the cone-----------> TOUCH
    CONTROL   --ball off the face, out of the cone-------------> GO_BEHIND
    any       --ball unknown, or no legal spot behind it-------> BLOCKED
    BLOCKED   --the ball is reachable again--------------------> GO_BEHIND

GO_BEHIND drives (around the ball) to a point `behind` m behind the ball on the aim line; TOUCH
drives slowly onto the ball with the dribbler on (or the kicker armed: `kick` from the caller);
CONTROL holds the ball on the face. A slowly rolling ball is approached where it will be a
moment later.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from smallsize.geom import normalize_angle
from smallsize.skills.ball import TOUCH, BallView, guarded_kick, heading_vec, on_face
from smallsize.skills.base import Skill, make_intent
from smallsize.skills.legal import DEFAULT as DEFAULT_LEGAL
from smallsize.skills.legal import LegalParams, is_goalie, legal_point, rule_speed, waiting_spot
from smallsize.tactics.base import Intent
from smallsize.world.game_state import Phase
from smallsize.world.state import RobotState

__all__ = ["Approach", "ApproachParams", "ApproachState"]


class ApproachState(StrEnum):
    GO_BEHIND = "go_behind"
    TOUCH = "touch"
    CONTROL = "control"
    BLOCKED = "blocked"


S = ApproachState


@dataclass(frozen=True)
class ApproachParams:
    behind: float = 0.25  # m, ball centre to robot centre when lined up (clear of the ball)
    # Driving around the ball from in front of it: by a point this far beside it (m), clear of
    # the navigator's ball obstacle (ball + robot radius + margin = 0.14 m).
    swing_radius: float = 0.25
    # Half-angle of the cone behind the ball that counts as lined up (rad): tighter and the
    # robot dithers at the edge, looser and it pushes the ball sideways.
    cone: float = math.radians(22.0)
    cone_keep: float = math.radians(35.0)  # once touching, leave only past this (hysteresis)
    heading_tol: float = math.radians(20.0)  # heading error allowed to start the touch
    touch_speed: float = 0.7  # m/s, driving onto the ball: gentle so it is not pushed away
    # How far the touch target lies inside the ball contact (m): the profile arrives slowly.
    push_in: float = 0.008
    lookahead: float = 0.25  # s, a rolling ball is approached where it will be this much later
    dribbler_rpm: float = 3000.0  # spins the ball back onto the face
    # The touch target must lie this close to where it is wanted (m), else the spot counts as
    # illegal (in a defense area, beyond the field).
    legal_tol: float = 0.03
    # In open play, a ball whose spot behind on the asked aim is illegal (at the touch line, in
    # a corner) is taken from the nearest legal side, searched in steps of this (rad).
    aim_search_step: float = math.radians(15.0)
    # Where the robot may go (a ball placer may follow the ball past the field lines).
    legal: LegalParams = DEFAULT_LEGAL


class Approach(Skill):
    name = "approach"
    INITIAL = S.GO_BEHIND
    TRANSITIONS = {
        S.GO_BEHIND: frozenset({S.TOUCH, S.BLOCKED, S.CONTROL}),
        S.TOUCH: frozenset({S.CONTROL, S.GO_BEHIND, S.BLOCKED}),
        S.CONTROL: frozenset({S.TOUCH, S.GO_BEHIND, S.BLOCKED}),
        S.BLOCKED: frozenset({S.GO_BEHIND}),
    }

    def __init__(self, params: ApproachParams | None = None) -> None:
        super().__init__()
        self.params = params or ApproachParams()
        self.aim_offset = 0.0  # rad added to the asked aim where its spot behind is illegal

    def reset(self, t: float | None = None, why: str = "reset") -> None:
        super().reset(t, why)
        self.aim_offset = 0.0

    def feasible_aim(self, ctx, ball_xy: np.ndarray, aim: float, legal) -> float:
        """The aim nearest the asked one whose spots behind the ball are legal.

        A ball near the touch line or in a corner often has its spot behind on the asked aim
        beyond the field's run-off: the robot then waited there forever. In open play it takes
        the ball from the nearest legal side instead (and turns with it on the dribbler). The
        last offset is kept while it stays legal, so the aim does not flip from side to side."""
        p = self.params

        def ok(a: float) -> bool:
            u = heading_vec(a)
            for q in (ball_xy - u * p.behind, ball_xy - u * (TOUCH - p.push_in)):
                if float(np.hypot(*(legal(q) - q))) > p.legal_tol:
                    return False
            return True

        if ctx.game is not None and ctx.game.phase is not Phase.RUNNING:
            self.aim_offset = 0.0
            return aim
        if ok(aim):
            self.aim_offset = 0.0
            return aim
        if self.aim_offset != 0.0 and ok(aim + self.aim_offset):
            return aim + self.aim_offset
        for k in range(1, 13):
            for sign in (1.0, -1.0):
                offset = sign * k * p.aim_search_step
                if ok(aim + offset):
                    self.aim_offset = offset
                    return aim + offset
        self.aim_offset = 0.0
        return aim

    # ----- the pieces ----------------------------------------------------------------------

    def aim_point(self, ball: BallView) -> np.ndarray:
        """Where the ball will be when the robot gets there (rolling balls drift)."""
        if ball.speed < 0.05:
            return ball.pos
        return ball.pos + ball.vel * self.params.lookahead

    def in_cone(self, robot: RobotState, ball_xy: np.ndarray, aim: float, half: float) -> bool:
        rel = robot.pos - ball_xy
        d = float(math.hypot(rel[0], rel[1]))
        if d > self.params.behind + 0.25:
            return False
        if d < TOUCH - 0.03:
            return False
        back = math.atan2(rel[1], rel[0])
        return abs(normalize_angle(back - (aim + math.pi))) < half

    # ----- the state machine ---------------------------------------------------------------

    def _decide(self, ctx, robot: RobotState, ball: BallView, aim: float, reachable: bool) -> None:
        t = ctx.t
        if not ball.known or not reachable:
            self.go(S.BLOCKED, "ball unknown" if not ball.known else "no legal spot at the ball", t)
            return
        p = self.params
        ball_xy = self.aim_point(ball)
        face = on_face(robot, ball.pos)
        heading_ok = abs(normalize_angle(robot.heading - aim)) < p.heading_tol
        if self.state == S.BLOCKED:
            self.go(S.GO_BEHIND, "ball reachable", t)
        if self.state == S.GO_BEHIND:
            if face:
                self.go(S.CONTROL, "ball on the face", t)
            elif self.in_cone(robot, ball_xy, aim, p.cone) and heading_ok:
                self.go(S.TOUCH, "lined up behind the ball", t)
        elif self.state == S.TOUCH:
            if face:
                self.go(S.CONTROL, "ball on the face", t)
            elif not self.in_cone(robot, ball_xy, aim, p.cone_keep):
                self.go(S.GO_BEHIND, "left the cone behind the ball", t)
        elif self.state == S.CONTROL and not face:
            if self.in_cone(robot, ball_xy, aim, p.cone_keep):
                self.go(S.TOUCH, "ball slipped off the face", t)
            else:
                self.go(S.GO_BEHIND, "ball lost", t)

    def step(
        self,
        ctx,
        robot: RobotState,
        ball: BallView,
        aim: float,
        *,
        kick_speed: float = 0.0,
        kick_angle_deg: float = 0.0,
        dribble: bool = True,
        max_speed: float | None = None,
        allow_own_area: bool = False,
        allow_their_area: bool = False,
        label: str = "approach",
    ) -> Intent:
        """One frame toward the ball, lined up on heading `aim` (rad)."""
        p = self.params
        allow_own_area = allow_own_area or is_goalie(ctx, robot.robot_id)
        ball_xy = self.aim_point(ball) if ball.known else robot.pos

        def legal(q):
            return legal_point(
                ctx,
                robot.robot_id,
                q,
                p.legal,
                allow_own_area=allow_own_area,
                allow_their_area=allow_their_area,
            )

        if ball.known:
            aim = self.feasible_aim(ctx, ball_xy, aim, legal)
            if self.aim_offset != 0.0:
                kick_speed = 0.0  # not aimed where asked: take the ball, the kick comes later
        u = heading_vec(aim)
        touch_target = ball_xy - u * (TOUCH - p.push_in)
        legal_touch = legal(touch_target)
        reachable = bool(np.hypot(*(legal_touch - touch_target)) < p.legal_tol)
        self._decide(ctx, robot, ball, aim, reachable)
        self.debug = {"aim_deg": round(math.degrees(aim), 1)}
        common = dict(
            fallback=robot.pos,
            allow_own_defense_area=allow_own_area,
            allow_their_defense_area=allow_their_area,
            priority=2,
        )
        if self.state == S.BLOCKED:
            # Wait at the nearest legal spot on the aim line, facing the ball.
            spot = robot.pos
            if ball.known:
                spot = waiting_spot(
                    ctx,
                    robot.robot_id,
                    ball_xy,
                    -u,
                    p.behind,
                    allow_own_area=allow_own_area,
                    allow_their_area=allow_their_area,
                )
            face_ball = math.atan2(*(ball_xy - spot)[::-1]) if ball.known else robot.heading
            cap = rule_speed(ctx.game)
            return make_intent(
                spot,
                face_ball,
                avoid_ball=True,
                max_speed=cap
                if max_speed is None
                else (max_speed if cap is None else min(cap, max_speed)),
                label=f"{label}: blocked",
                **common,
            )
        if self.state == S.GO_BEHIND:
            behind = legal(ball_xy - u * p.behind)
            # In front of the ball: swing around it by a point beside it (on our side) first,
            # a shorter way than the planner's detour around the ball.
            seg = behind - robot.pos
            seg_len = float(np.hypot(*seg))
            if seg_len > 1e-6:
                s = float(np.clip((ball_xy - robot.pos) @ seg / seg_len**2, 0.0, 1.0))
                if float(np.hypot(*(robot.pos + s * seg - ball_xy))) < p.swing_radius - 0.03:
                    n = np.array([-u[1], u[0]])
                    side = 1.0 if float((robot.pos - ball_xy) @ n) >= 0 else -1.0
                    # Diagonally behind the ball: from there the way to the behind point is
                    # clear of the ball.
                    w = (n * side - u) * math.sqrt(0.5)
                    waypoint = legal(ball_xy + w * (p.swing_radius + 0.02))
                    if float(np.hypot(*(waypoint - ball_xy))) > p.swing_radius - 0.05:
                        behind = waypoint
            near = np.hypot(*(robot.pos - behind)) < 0.3
            return make_intent(
                behind,
                aim,
                avoid_ball=True,
                max_speed=max_speed,
                dribbler_rpm=p.dribbler_rpm if (dribble and near) else 0.0,
                label=f"{label}: behind",
                **common,
            )
        # Gentle relative to the ball: a ball rolling away is caught up with, not followed.
        touch = p.touch_speed + (max(float(ball.vel @ u), 0.0) if ball.known else 0.0)
        speed = touch if max_speed is None else min(touch, max_speed)
        if self.state == S.TOUCH:
            return make_intent(
                legal_touch,
                aim,
                max_speed=speed,
                kick_speed=guarded_kick(robot, ball, kick_speed),
                kick_angle_deg=kick_angle_deg,
                dribbler_rpm=p.dribbler_rpm if dribble else 0.0,
                label=f"{label}: touch",
                **common,
            )
        # CONTROL: hold the ball on the face, keep facing the aim.
        hold = ball.pos - heading_vec(robot.heading) * (TOUCH - p.push_in)
        hold = legal(hold)
        return make_intent(
            hold,
            aim,
            max_speed=speed,
            kick_speed=guarded_kick(robot, ball, kick_speed),
            kick_angle_deg=kick_angle_deg,
            dribbler_rpm=p.dribbler_rpm if dribble else 0.0,
            label=f"{label}: control",
            **common,
        )
