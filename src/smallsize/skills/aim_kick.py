"""Aim and kick: with the ball on the dribbler, turn to the target and kick by the delta-margin
rule (seed paper V-A; `delta_margin.DeltaMarginShooter`).

States and transitions (`AimKick.TRANSITIONS`):

    TURN   --the rule says kick (or "now" mode: aimed inside the range)--> KICK
    TURN   --ball off the face------------------------------------------> LOST
    LOST   --ball back on the face---------------------------------------> TURN
    KICK   --the ball leaves the face fast-------------------------------> KICKED
    KICK   --the kicker did not fire in time, ball off the face----------> LOST

The heading command is rate-limited so that turning does not sling the ball off the dribbler
(its pull is weak: about 4 m/s^2 on the ball in the simulator).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from smallsize.geom import normalize_angle
from smallsize.skills.ball import TOUCH, BallView, guarded_kick, heading_vec, on_face
from smallsize.skills.base import Skill, make_intent
from smallsize.skills.delta_margin import DeltaMarginParams, DeltaMarginShooter, margin
from smallsize.skills.legal import legal_point
from smallsize.tactics.base import Intent
from smallsize.world.state import RobotState

__all__ = ["AimKick", "AimKickParams", "AimKickState"]


class AimKickState(StrEnum):
    TURN = "turn"
    KICK = "kick"
    KICKED = "kicked"
    LOST = "lost"


S = AimKickState


@dataclass(frozen=True)
class AimKickParams:
    # Largest heading step commanded per frame (rad): the profile then turns at a few rad/s,
    # which the dribbler survives.
    turn_step: float = 0.45
    kick_window: float = 0.3  # s the kicker stays armed before the kick counts as failed
    # Frames per kicker pulse: longer than the radio's command latency plus one frame.
    pulse_period: int = 3
    kicked_speed: float = 1.0  # m/s, the ball leaving faster than this means the kick fired
    # "now" mode kicks once the heading is this close to the aim (rad) even if the range is thin.
    now_tol: float = math.radians(6.0)
    dribbler_rpm: float = 3000.0
    # The rules forbid dribbling the ball more than 1 m: once it is this far (m) from where
    # aiming began, it is kicked at once wherever the robot points. Half the rule: the ball
    # often came onto the dribbler (a received pass, a steal) before aiming began.
    dribble_limit: float = 0.5
    delta: DeltaMarginParams = DeltaMarginParams()


class AimKick(Skill):
    name = "aim_kick"
    INITIAL = S.TURN
    TRANSITIONS = {
        S.TURN: frozenset({S.KICK, S.LOST}),
        S.LOST: frozenset({S.TURN}),
        S.KICK: frozenset({S.KICKED, S.LOST}),
        S.KICKED: frozenset(),
    }

    def __init__(self, params: AimKickParams | None = None) -> None:
        super().__init__()
        self.params = params or AimKickParams()
        self.shooter = DeltaMarginShooter(self.params.delta)
        self.kick_heading: float | None = None
        self._pulse = 0
        self.taken_at: np.ndarray | None = None  # where the ball was when aiming began

    def reset(self, t: float | None = None, why: str = "reset") -> None:
        super().reset(t, why)
        self.shooter.reset()
        self.kick_heading = None
        self.taken_at = None

    def dribbled(self, ball: BallView) -> float:
        """How far (m) the ball has moved since aiming began."""
        if self.taken_at is None or not ball.known:
            return 0.0
        return float(np.hypot(*(ball.pos[:2] - self.taken_at)))

    def _decide(self, t, robot, ball, lo, hi, mode, may_kick) -> None:
        p = self.params
        face = on_face(robot, ball.pos, slack=0.03, lateral=0.04)
        if self.state == S.TURN:
            if not face:
                self.shooter.reset()
                self.go(S.LOST, "ball off the face", t)
                return
            if self.dribbled(ball) > p.dribble_limit:
                self.go(S.KICK, f"dribbled {self.dribbled(ball):.2f} m: kick now", t)
                return
            if not may_kick:
                self.shooter.reset()
                return
            centre = 0.5 * (lo + hi)
            if mode == "now":
                err = abs(normalize_angle(robot.heading - centre))
                if margin(robot.heading, lo, hi) >= 0.0 or err < p.now_tol:
                    self.go(S.KICK, "aimed (no-aim mode)", t)
            elif self.shooter.decide(robot.heading, lo, hi):
                self.go(S.KICK, f"delta margin: {self.shooter.last_reason}", t)
            self.debug["margin_rule"] = self.shooter.last_reason
        elif self.state == S.LOST:
            if face:
                self.go(S.TURN, "ball back on the face", t)
        elif self.state == S.KICK:
            away = float((ball.vel - robot.vel) @ heading_vec(robot.heading))
            if away > p.kicked_speed and not on_face(robot, ball.pos, slack=0.0):
                self.go(S.KICKED, f"ball left at {ball.speed:.1f} m/s", t)
            elif self.time_in_state(t) > p.kick_window and not face:
                self.go(S.LOST, "kicker did not fire", t)

    def step(
        self,
        ctx,
        robot: RobotState,
        ball: BallView,
        lo: float,
        hi: float,
        *,
        kick_speed: float,
        kick_angle_deg: float = 0.0,
        mode: str = "delta",
        may_kick: bool = True,
        allow_own_area: bool = False,
        label: str = "aim",
    ) -> Intent:
        """One frame of aiming at [lo, hi] (absolute angles, rad) with the ball on the face."""
        p = self.params
        if self.taken_at is None and ball.known:
            self.taken_at = np.array(ball.pos[:2], float)
        self._decide(ctx.t, robot, ball, lo, hi, mode, may_kick)
        centre = 0.5 * (lo + hi)
        err = normalize_angle(centre - robot.heading)
        step = max(-p.turn_step, min(p.turn_step, err))
        heading = robot.heading + step
        hold = ball.pos - heading_vec(robot.heading) * (TOUCH - 0.005)
        hold = legal_point(ctx, robot.robot_id, hold, allow_own_area=allow_own_area)
        self.debug.update(
            aim_deg=round(math.degrees(centre), 2), range_deg=round(math.degrees(hi - lo), 2)
        )
        kick = 0.0
        if self.state == S.KICK:
            # Pulsed: armed one frame in `pulse_period`. The ball sits in the kicker's reach,
            # so the first pulse the robot receives fires; a command still on its way over
            # the radio cannot then kick the leaving ball a second time.
            if self._pulse % p.pulse_period == 0:
                kick = guarded_kick(robot, ball, kick_speed)
            self._pulse += 1
        else:
            self._pulse = 0
        if self.state == S.KICK and self.kick_heading is None:
            self.kick_heading = robot.heading
        return make_intent(
            hold if np.all(np.isfinite(hold)) else robot.pos,
            heading,
            fallback=robot.pos,
            kick_speed=kick,
            kick_angle_deg=kick_angle_deg,
            # The dribbler is off for the kick: a spinning dribbler gives the leaving ball
            # rolling spin, so it would not slide as the declared ball model says.
            dribbler_rpm=p.dribbler_rpm if self.state == S.TURN else 0.0,
            max_speed=0.5,
            allow_own_defense_area=allow_own_area,
            priority=3,
            label=f"{label}: {self.state}",
        )
