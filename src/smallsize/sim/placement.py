"""Vision-frame field zones and restart spots for the auto-referee (ssl-rules §3, §4).

Everything here is in the vision frame (metres), not the team-normalized frame: a team's side is
given as `own_sign`, +1 when its own goal is at +x. Scalar math on plain floats: these run a few
times per stoppage, not per robot per frame.

Free-kick spots (ssl-rules §4): a spot must be >= 0.2 m from every field line and >= 1.0 m from
both defense areas (Euclidean distance to the rectangle, so the forbidden zone is the defense
area grown by a 1 m rounded margin). `nearest_valid_spot` returns the exact nearest point of that
valid region (clamped field rectangle minus the two rounded rectangles): it collects every point
where the nearest point can lie (projections on the field sides and corners, on the straight
edges and arcs of each rounded zone, and the intersections of the zones with the field sides)
and keeps the closest valid one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from smallsize.sim.truth import BLUE, YELLOW

if TYPE_CHECKING:
    from smallsize.geom import FieldGeometry

Point = tuple[float, float]

LINE_MARGIN = 0.2  # m, a free-kick spot keeps this far from every field line (§4)
AREA_MARGIN = 1.0  # m, ... and this far from both defense areas (§4)
GOAL_KICK_DISTANCE = 1.0  # m, goal-kick spot distance from the goal line (§4)
SKIP_DISTANCE = 1.0  # m, placement is skipped when the ball is closer than this (§3)
SKIP_AREA_DISTANCE = 0.7  # m, ... and at least this far from both defense areas (§3)
_EPS = 1e-9


@dataclass(frozen=True)
class Box:
    """An axis-aligned rectangle in the vision frame (m)."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float

    def contains(self, p: Point) -> bool:
        return self.x_min <= p[0] <= self.x_max and self.y_min <= p[1] <= self.y_max

    def distance(self, p: Point) -> float:
        """Euclidean distance from p to the rectangle; 0 inside or on it."""
        dx = max(self.x_min - p[0], 0.0, p[0] - self.x_max)
        dy = max(self.y_min - p[1], 0.0, p[1] - self.y_max)
        return math.hypot(dx, dy)

    def depth(self, p: Point) -> float:
        """How far p lies inside (distance to the nearest edge); negative outside."""
        if not self.contains(p):
            return -self.distance(p)
        return min(p[0] - self.x_min, self.x_max - p[0], p[1] - self.y_min, self.y_max - p[1])

    def corners(self) -> tuple[Point, Point, Point, Point]:
        return (
            (self.x_min, self.y_min),
            (self.x_max, self.y_min),
            (self.x_max, self.y_max),
            (self.x_min, self.y_max),
        )


def own_goal_sign(team: int, blue_on_positive: bool) -> float:
    """+1 when `team`'s own goal is at +x (Referee.blue_team_on_positive_half semantics)."""
    blue_sign = 1.0 if blue_on_positive else -1.0
    if team == BLUE:
        return blue_sign
    if team == YELLOW:
        return -blue_sign
    raise ValueError(f"not a team: {team}")


def other_team(team: int) -> int:
    return BLUE if team == YELLOW else YELLOW if team == BLUE else 0


def defense_area(field: FieldGeometry, own_sign: float) -> Box:
    """The defense area in front of the goal at x = own_sign * L/2."""
    half = field.half_length
    front = half - field.penalty_area_depth
    hw = field.penalty_area_width / 2.0
    if own_sign > 0:
        return Box(front, half, -hw, hw)
    return Box(-half, -front, -hw, hw)


def both_defense_areas(field: FieldGeometry) -> tuple[Box, Box]:
    return defense_area(field, 1.0), defense_area(field, -1.0)


def penalty_mark(field: FieldGeometry, kicker_own_sign: float) -> Point:
    """The mark for a penalty by the team whose own goal is at kicker_own_sign * x.

    It lies goal_center_to_penalty_mark from the attacked goal's centre (8 m in Div A: the mark
    is then in the kicker's own half, ssl-rules §1).
    """
    attacked = -kicker_own_sign
    return (attacked * (field.half_length - field.goal_center_to_penalty_mark), 0.0)


def in_field(field: FieldGeometry, p: Point) -> bool:
    return abs(p[0]) <= field.half_length and abs(p[1]) <= field.half_width


# A ball closer than this to the boundary wall cannot be reached by a robot's dribbler (the robot
# would have to stand in the wall), so the referee places it, as a human referee would.
WALL_REACH = 0.12  # m


def beyond_wall(field: FieldGeometry, p: Point, reach: float = 0.0) -> bool:
    """True when p lies outside the field walls (the ball was kicked over the boundary), or
    within `reach` of them."""
    wx = field.half_length + field.boundary_width_goal_line - reach
    wy = field.half_width + field.boundary_width - reach
    return abs(p[0]) > wx or abs(p[1]) > wy


def is_valid_spot(
    field: FieldGeometry,
    p: Point,
    line_margin: float = LINE_MARGIN,
    area_margin: float = AREA_MARGIN,
) -> bool:
    if abs(p[0]) > field.half_length - line_margin + _EPS:
        return False
    if abs(p[1]) > field.half_width - line_margin + _EPS:
        return False
    return all(a.distance(p) >= area_margin - _EPS for a in both_defense_areas(field))


def _clip(v: float, lo: float, hi: float) -> float:
    return lo if v < lo else hi if v > hi else v


def nearest_valid_spot(
    field: FieldGeometry,
    p: Point,
    line_margin: float = LINE_MARGIN,
    area_margin: float = AREA_MARGIN,
) -> Point:
    """The valid free-kick spot nearest to p (p itself when it is valid)."""
    p = (float(p[0]), float(p[1]))
    if not (math.isfinite(p[0]) and math.isfinite(p[1])):
        p = (0.0, 0.0)
    if is_valid_spot(field, p, line_margin, area_margin):
        return p
    hx = max(field.half_length - line_margin, 0.0)
    hy = max(field.half_width - line_margin, 0.0)
    cands: list[Point] = [(_clip(p[0], -hx, hx), _clip(p[1], -hy, hy))]
    for sx in (-hx, hx):
        cands.append((sx, _clip(p[1], -hy, hy)))
        for sy in (-hy, hy):
            cands.append((sx, sy))
    for sy in (-hy, hy):
        cands.append((_clip(p[0], -hx, hx), sy))
    r = area_margin + 1e-6  # a hair outside, so float error cannot make a candidate invalid
    for a in both_defense_areas(field):
        # Straight edges of the rounded zone.
        cands.append((a.x_min - r, _clip(p[1], a.y_min, a.y_max)))
        cands.append((a.x_max + r, _clip(p[1], a.y_min, a.y_max)))
        cands.append((_clip(p[0], a.x_min, a.x_max), a.y_min - r))
        cands.append((_clip(p[0], a.x_min, a.x_max), a.y_max + r))
        # Arcs around the corners (invalid ones are filtered out below).
        for cx, cy in a.corners():
            dx, dy = p[0] - cx, p[1] - cy
            n = math.hypot(dx, dy)
            if n < _EPS:
                dx, dy = cx - (a.x_min + a.x_max) / 2.0, cy - (a.y_min + a.y_max) / 2.0
                n = math.hypot(dx, dy) or 1.0
            cands.append((cx + dx / n * r, cy + dy / n * r))
        # Where the zone boundary meets the sides of the allowed rectangle.
        for sx in (-hx, hx):
            d = max(a.x_min - sx, 0.0, sx - a.x_max)
            if d <= r:
                s = math.sqrt(r * r - d * d)
                cands += [(sx, a.y_min - s), (sx, a.y_max + s)]
        for sy in (-hy, hy):
            d = max(a.y_min - sy, 0.0, sy - a.y_max)
            if d <= r:
                s = math.sqrt(r * r - d * d)
                cands += [(a.x_min - s, sy), (a.x_max + s, sy)]
    best: Point | None = None
    best_d = math.inf
    for c in cands:
        if not is_valid_spot(field, c, line_margin, area_margin):
            continue
        d = math.hypot(c[0] - p[0], c[1] - p[1])
        if d < best_d - 1e-12:
            best, best_d = c, d
    return best if best is not None else cands[0]


def touch_line_spot(field: FieldGeometry, x_cross: float, y_sign: float) -> Point:
    """0.2 m inside the touch line at the crossing, >= 0.2 m from the goal lines (§4)."""
    hx = field.half_length - LINE_MARGIN
    y = math.copysign(field.half_width - LINE_MARGIN, y_sign or 1.0)
    return nearest_valid_spot(field, (_clip(x_cross, -hx, hx), y))


def goal_line_spot(field: FieldGeometry, goal_sign: float, y_sign: float, goal_kick: bool) -> Point:
    """Goal kick: 1.0 m from the goal line; corner: 0.2 m; both 0.2 m from the touch line (§4).

    goal_sign is the side of the goal line the ball crossed, y_sign the side it left on.
    """
    depth = GOAL_KICK_DISTANCE if goal_kick else LINE_MARGIN
    x = math.copysign(field.half_length - depth, goal_sign or 1.0)
    y = math.copysign(field.half_width - LINE_MARGIN, y_sign or 1.0)
    return nearest_valid_spot(field, (x, y))


def placement_skippable(
    field: FieldGeometry, ball: Point, ball_speed: float, target: Point, stationary_speed: float
) -> bool:
    """ssl-rules §3: no placement when the ball is stationary, < 1 m from the target, in the
    field and >= 0.7 m from both defense areas."""
    if ball_speed >= stationary_speed:
        return False
    if math.hypot(ball[0] - target[0], ball[1] - target[1]) >= SKIP_DISTANCE:
        return False
    if not in_field(field, ball):
        return False
    return all(a.distance(ball) >= SKIP_AREA_DISTANCE for a in both_defense_areas(field))


def point_segment_distance(p: Point, a: Point, b: Point) -> float:
    ax, ay = b[0] - a[0], b[1] - a[1]
    n2 = ax * ax + ay * ay
    if n2 < 1e-18:
        return math.hypot(p[0] - a[0], p[1] - a[1])
    s = _clip(((p[0] - a[0]) * ax + (p[1] - a[1]) * ay) / n2, 0.0, 1.0)
    return math.hypot(p[0] - a[0] - s * ax, p[1] - a[1] - s * ay)


__all__ = [
    "AREA_MARGIN",
    "Box",
    "LINE_MARGIN",
    "beyond_wall",
    "both_defense_areas",
    "defense_area",
    "goal_line_spot",
    "in_field",
    "is_valid_spot",
    "nearest_valid_spot",
    "other_team",
    "own_goal_sign",
    "penalty_mark",
    "placement_skippable",
    "point_segment_distance",
    "touch_line_spot",
]
