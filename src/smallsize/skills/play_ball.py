"""What every ball-handling tactic checks each frame before it plays the ball.

- Is the ball known and playable by this robot: inside the field, not in the opponent's
  defense area (attackers may not touch it there), not in ours unless the robot is the goalie?
- Is the robot banned from touching it (double touch after our restart kick)?
- Reading the play file's arguments (`speed=`, regions, points) into numbers.
"""

from __future__ import annotations

import math

import numpy as np

from smallsize.skills.ball import BALL_RADIUS, BallPredictor, BallView, ball_view
from smallsize.skills.legal import is_goalie
from smallsize.strategy.play import Keyword, Number, Point, RoleRef
from smallsize.world.game_state import Phase

__all__ = ["BallTracker", "playable", "speed_option"]


def playable(ctx, robot_id: int, ball: BallView) -> tuple[bool, str]:
    """(may this robot go and play the ball now, why not)."""
    if not ball.known:
        return False, "ball unknown"
    f = ctx.field
    if not f.in_field(ball.pos, 0.02):
        return False, "ball out of the field"
    if f.in_defense_area(ball.pos, False, BALL_RADIUS):
        return False, "ball in their defense area"
    if f.in_defense_area(ball.pos, True, -BALL_RADIUS) and not is_goalie(ctx, robot_id):
        return False, "ball in our defense area"
    game = ctx.game
    if game is not None and game.phase in (
        Phase.HALT,
        Phase.STOP,
        Phase.TIMEOUT,
        Phase.BALL_PLACEMENT,
        Phase.KICKOFF_PREPARE,
        Phase.PENALTY_PREPARE,
    ):
        return False, f"game state {game.phase.value}"
    if (
        game is not None
        and game.phase in (Phase.FREE_KICK, Phase.KICKOFF, Phase.PENALTY)
        and (game.ours is False)
    ):
        return False, "their restart"
    return True, ""


class BallTracker:
    """The ball view and prediction one tactic keeps across frames."""

    def __init__(self) -> None:
        self.view: BallView | None = None
        self.predictor = BallPredictor()

    def update(self, world) -> BallView:
        self.view = ball_view(world, self.view)
        self.predictor.observe(world, self.view)
        return self.view

    def trajectory(self, world):
        return self.predictor.trajectory(world, self.view) if self.view is not None else None


def speed_option(call, name: str = "speed") -> float | None:
    """A `speed=` option in m/s (None when not written or not a positive number)."""
    if call is None:
        return None
    v = call.get(name)
    if isinstance(v, Number) and math.isfinite(v.value) and v.value > 0.0:
        return float(v.value)
    return None


def role_option(call, name: str = "target") -> int | None:
    if call is None:
        return None
    v = call.get(name)
    return v.role if isinstance(v, RoleRef) else None


def keyword_option(call, name: str, default: str) -> str:
    if call is None:
        return default
    v = call.get(name)
    return v.word if isinstance(v, Keyword) else default


def point_option(call, name: str = "target"):
    if call is None:
        return None
    v = call.get(name)
    return v if isinstance(v, Point) else None


def resolve_point(point, ctx, ball_xy) -> np.ndarray | None:
    if point is None:
        return None
    f = ctx.field
    return np.asarray(
        point.resolve((float(ball_xy[0]), float(ball_xy[1])), f.half_length, f.half_width), float
    )
