"""Where a ball-handling robot may be asked to go (ssl-rules.md §1, §3, §5).

- Non-goalies stay fully outside our defense area (DEFENDER_IN_DEFENSE_AREA is a penalty).
- Attackers stay out of the opponent's defense area (touching the ball while partly inside it is
  a foul), and 0.2 m from it in STOP and at free kicks before the ball is in play.
- Every target lies where the navigation can take the robot: inside the field lines plus a small
  run-off margin, away from the wall.

The navigator enforces the same zones; these helpers make sure a skill never *asks* for an
illegal point, so its intent and its debug say what it will really do.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from smallsize.geom import FieldGeometry
from smallsize.geom.shapes import Rect
from smallsize.world.game_state import GameState, Phase

__all__ = [
    "LegalParams",
    "ball_in_defense_area",
    "is_goalie",
    "legal_point",
    "ball_keepout",
    "off_the_ball",
    "point_is_legal",
    "rule_speed",
    "waiting_spot",
    "points_legal",
]

ROBOT_RADIUS = 0.09


@dataclass(frozen=True)
class LegalParams:
    # Kept between the robot's edge and a defense area it must not enter (m): tracking error.
    area_margin: float = 0.05
    # How far past the field lines a robot centre may be sent (m); the navigator allows 0.1.
    run_off: float = 0.08
    # Kept from the boundary wall (m), robot edge to wall.
    wall_margin: float = 0.04
    # Rule distance to their defense area in STOP and before a free kick is in play (m).
    stop_area_distance: float = 0.2


DEFAULT = LegalParams()


def is_goalie(ctx, robot_id: int) -> bool:
    goalie = ctx.goalie_id
    if goalie is None and ctx.game is not None:
        goalie = ctx.game.our_goalie
    return goalie is not None and goalie == robot_id


def _their_area_distance(game: GameState | None, p: LegalParams) -> float:
    if game is None:
        return 0.0
    if game.phase in (Phase.STOP, Phase.FREE_KICK, Phase.KICKOFF_PREPARE, Phase.PENALTY_PREPARE):
        return p.stop_area_distance
    return 0.0


def _bounds(f: FieldGeometry, p: LegalParams) -> tuple[float, float]:
    x = f.half_length + min(p.run_off, f.boundary_width_goal_line - ROBOT_RADIUS - p.wall_margin)
    y = f.half_width + min(p.run_off, f.boundary_width - ROBOT_RADIUS - p.wall_margin)
    return x, y


@functools.lru_cache(maxsize=16)
def _areas(f: FieldGeometry) -> tuple[Rect, Rect]:
    """(our, their) defense areas of a field (cached: legal_point runs many times a frame)."""
    return f.our_defense_area, f.their_defense_area


def _push_out(point: np.ndarray, area: Rect, grow: float, field_side: float) -> np.ndarray:
    """Move `point` out of `area` grown by `grow`, never toward the goal line behind it.

    field_side: +1 for our area (the field lies at larger x), -1 for theirs.
    """
    x0, x1 = area.x_min - grow, area.x_max + grow
    y0, y1 = area.y_min - grow, area.y_max + grow
    x, y = float(point[0]), float(point[1])
    if not (x0 <= x <= x1 and y0 <= y <= y1):
        return point
    front = x1 if field_side > 0 else x0
    options = [
        (abs(x - front), (front + field_side * 1e-3, y)),
        (abs(y - y0), (x, y0 - 1e-3)),
        (abs(y1 - y), (x, y1 + 1e-3)),
    ]
    return np.array(min(options, key=lambda o: o[0])[1])


def legal_point(
    ctx,
    robot_id: int,
    point,
    params: LegalParams = DEFAULT,
    allow_own_area: bool = False,
    allow_their_area: bool = False,
) -> np.ndarray:
    """The legal point nearest to `point` for this robot (team frame, m)."""
    f: FieldGeometry = ctx.field
    p = np.asarray(point, dtype=float).reshape(-1)[:2]
    if p.size != 2 or not np.all(np.isfinite(p)):
        p = np.zeros(2)
    bx, by = _bounds(f, params)
    p = np.array([min(max(p[0], -bx), bx), min(max(p[1], -by), by)])
    goalie = is_goalie(ctx, robot_id)
    ours, theirs = _areas(f)
    for _ in range(2):  # pushing out of one area may not push into the other
        q = p
        if not (goalie or allow_own_area):
            q = _push_out(q, ours, ROBOT_RADIUS + params.area_margin, +1.0)
        if not allow_their_area:
            grow = ROBOT_RADIUS + params.area_margin + _their_area_distance(ctx.game, params)
            q = _push_out(q, theirs, grow, -1.0)
        if q is p:
            break  # nothing moved: legal
        p = np.array([min(max(q[0], -bx), bx), min(max(q[1], -by), by)])
    return p


def point_is_legal(ctx, robot_id: int, point, params: LegalParams = DEFAULT) -> bool:
    p = np.asarray(point, dtype=float)[:2]
    if not np.all(np.isfinite(p)):
        return False
    q = legal_point(ctx, robot_id, p, params)
    return bool(math.hypot(*(q - p)) < 1e-6)


def points_legal(ctx, robot_id: int, points, params: LegalParams = DEFAULT) -> np.ndarray:
    """`point_is_legal` for many points (n, 2) at once."""
    f: FieldGeometry = ctx.field
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    bx, by = _bounds(f, params)
    ok = np.all(np.isfinite(pts), axis=1)
    ok &= (np.abs(pts[:, 0]) <= bx) & (np.abs(pts[:, 1]) <= by)
    grow = ROBOT_RADIUS + params.area_margin
    ours, theirs = _areas(f)
    if not is_goalie(ctx, robot_id):
        ok &= ~ours.expanded(grow).contains(pts)
    ok &= ~theirs.expanded(grow + _their_area_distance(ctx.game, params)).contains(pts)
    return ok


# Robot centre to ball kept where the rules keep robots 0.5 m (from their edge) off the ball,
# with a margin for tracking error (m).
KEEPOUT = 0.5 + ROBOT_RADIUS + 0.1


def ball_keepout(game: GameState | None) -> float:
    """Robot centre to ball distance (m) the game state requires of a robot that may not play
    the ball now: STOP, the opponent's restarts and placement; 0 when none applies."""
    if game is None:
        return 0.0
    if game.phase is Phase.STOP:
        return KEEPOUT
    theirs = game.ours is False
    if theirs and game.phase in (
        Phase.FREE_KICK,
        Phase.KICKOFF,
        Phase.KICKOFF_PREPARE,
        Phase.PENALTY,
        Phase.PENALTY_PREPARE,
        Phase.BALL_PLACEMENT,
    ):
        return KEEPOUT
    return 0.0


def waiting_spot(ctx, robot_id: int, ball_xy, away, near: float = 0.35, **kw) -> np.ndarray:
    """Where to wait for a ball we may not play yet: `near` m from it in direction `away`
    (a unit vector), or as far as the rules keep robots off it; always a legal point."""
    dist = max(near, ball_keepout(ctx.game))
    away = np.asarray(away, float)
    n = float(np.hypot(*away))
    away = away / n if n > 1e-9 else np.array([-1.0, 0.0])
    return legal_point(ctx, robot_id, np.asarray(ball_xy, float) + away * dist, **kw)


def off_the_ball(ctx, robot_id: int, point, **kw) -> np.ndarray:
    """`point` moved radially off the ball as far as the rules keep robots off it now (a
    legal point; unchanged when no rule applies or the ball is unknown)."""
    p = np.asarray(point, float)[:2]
    keep = ball_keepout(ctx.game)
    ball = np.asarray(ctx.world.ball.pos, float)[:2]
    if keep > 0.0 and np.all(np.isfinite(ball)) and np.all(np.isfinite(p)):
        d = p - ball
        n = float(np.hypot(*d))
        if n < keep:
            p = ball + (d / n if n > 1e-9 else np.array([-1.0, 0.0])) * keep
    return legal_point(ctx, robot_id, p, **kw)


def rule_speed(game: GameState | None, margin: float = 0.3) -> float | None:
    """A speed cap (m/s) under the rules' limit now (STOP: 1.5 m/s), None without one."""
    limit = None if game is None else game.speed_limit
    return None if limit is None else max(limit - margin, 0.1)


def ball_in_defense_area(f: FieldGeometry, ball_xy, ours: bool, margin: float = 0.0) -> bool:
    return bool(f.in_defense_area(np.asarray(ball_xy, float)[:2], ours, margin))


def ball_in_field(f: FieldGeometry, ball_xy, margin: float = 0.0) -> bool:
    return bool(f.in_field(np.asarray(ball_xy, float)[:2], margin))
