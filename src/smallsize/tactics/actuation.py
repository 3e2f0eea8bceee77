"""From tactics to Intents to navigation targets, and back to full robot commands.

`step_tactic` runs one robot's tactic for the frame (a failing tactic holds that robot still and
is logged, so the control loop goes on). Navigation turns each Intent's target into a velocity
command; the kicker and dribbler parts of the Intent are added back here, switched off while the
rules forbid playing the ball (STOP and the prepare phases), except the dribbler of our own ball
placer.
"""

from __future__ import annotations

import logging
from collections.abc import Iterable, Mapping

from smallsize.navigation.navigator import NavTarget
from smallsize.tactics.base import Intent
from smallsize.world.command import RobotCommand
from smallsize.world.game_state import GameState, Phase

log = logging.getLogger(__name__)


def step_tactic(tactic, ctx, robot) -> Intent:
    """tactic.step(ctx, robot); if it raises, the robot holds still this frame (logged)."""
    try:
        return tactic.step(ctx, robot)
    except Exception:  # noqa: BLE001 - a failing tactic must not stop the team or the match
        name = tactic.describe() if hasattr(tactic, "describe") else type(tactic).__name__
        log.exception("tactic %s failed for robot %d", name, robot.robot_id)
        return Intent(pos=tuple(robot.pos), heading=robot.heading, label="error")


def nav_target(robot_id: int, intent: Intent, is_goalie: bool) -> NavTarget:
    return NavTarget(
        robot_id,
        intent.pos,
        intent.heading,
        avoid_ball=intent.avoid_ball,
        max_speed=intent.max_speed,
        is_goalie=is_goalie,
        allow_own_defense_area=intent.allow_own_defense_area,
        allow_their_defense_area=intent.allow_their_defense_area,
        allow_outside_field=intent.allow_outside_field,
        priority=intent.priority,
    )


def actuate(
    motion: Iterable[RobotCommand], intents: Mapping[int, Intent], game: GameState | None
) -> list[RobotCommand]:
    """Navigation's velocity commands with each Intent's kick and dribble added."""
    playing = game is None or not game.stopped
    dribble = playing or (game is not None and game.is_(Phase.BALL_PLACEMENT, True))
    out = []
    for c in motion:
        it = intents[c.robot_id]
        out.append(
            RobotCommand(
                c.robot_id,
                c.forward,
                c.left,
                c.angular,
                kick_speed=it.kick_speed if playing else 0.0,
                kick_angle_deg=it.kick_angle_deg,
                dribbler_rpm=it.dribbler_rpm if dribble else 0.0,
            )
        )
    return out
