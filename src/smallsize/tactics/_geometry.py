"""Shared helpers of the defence, support and utility tactics.

- Robust inputs: `ball_xy` (finite, on the carpet), `resolve_point` / `resolve_region` (play
  arguments against the ball and the field).
- Goal geometry: `shot_target` (where the bisector of the angle a point sees of our goal meets
  the goal line), `goal_cone`.
- Ball prediction: `ball_trajectory` (perception's trajectory, else the declared ball model).
- Legal targets: `rule_zones` lists what the game state forbids one robot (field, defense areas,
  ball distance, kick-off half, penalty line, placement stadium, ssl-rules.md section 3) and
  `nearest_legal` moves a target to the nearest point that breaks none of them. Navigation
  enforces the same zones; tactics use these so that their targets, and the time estimates role
  assignment compares, are already legal.
- `PositioningTactic`: the base of every tactic that only chooses where to stand.

Everything is in the team frame (our goal at -x), SI units.
"""

from __future__ import annotations

import math
from abc import abstractmethod
from dataclasses import dataclass

import numpy as np

from smallsize.geom import FieldGeometry, Rect
from smallsize.perception.trajectory import BallTrajectory
from smallsize.strategy.play import Point, Region
from smallsize.tactics.base import (
    EST_ACCEL,
    EST_SPEED,
    Intent,
    Tactic,
    TacticContext,
    travel_time,
)
from smallsize.world.game_state import GameState, Phase
from smallsize.world.state import RobotState, WorldState

# Rule distances (ssl-rules.md section 3), measured from the robot's edge.
BALL_DISTANCE = 0.5  # m, STOP, their free kick and kick-off
THEIR_AREA_DISTANCE = 0.2  # m from their defense area in STOP and free kicks
PENALTY_DISTANCE = 1.0  # m behind the ball at a penalty
PLACEMENT_DISTANCE = 0.5  # m from their ball-to-target stadium
# Kept beyond every rule line by our targets: tracking error must not take a robot across.
ZONE_MARGIN = 0.05  # m
# Kept beyond the 0.5 m ball distance: their kick moves the ball 0.05 m toward us before it
# counts as in play, and a referee sampling at 60 Hz sees it one frame later still (up to
# 6.5 m/s / 60 = 0.11 m more). With 0.05 m, defenders drew DEFENDER_TOO_CLOSE in matches.
BALL_MARGIN = 0.17  # m
# Share of the distance to the robot added to a legal spot's cost (`nearest_legal`).
NEAR_WEIGHT = 0.25

_RING_RADII = np.geomspace(0.03, 6.0, 24)
_RING_DIRS = np.stack(
    [
        np.cos(np.linspace(0, 2 * np.pi, 36, endpoint=False)),
        np.sin(np.linspace(0, 2 * np.pi, 36, endpoint=False)),
    ],
    axis=1,
)
# The ring points around p are p + _RING_OFFSETS (the same floats as adding p to each product).
_RING_OFFSETS = (_RING_RADII[:, None, None] * _RING_DIRS[None]).reshape(-1, 2)
# A scalar check (`Zone.ok1`) whose margin to a zone's line is below this asks the NumPy `ok`
# instead, so that the two can never disagree by rounding (math vs NumPy hypot, 1 ulp).
_SCALAR_GUARD = 1e-12


# ----- robust inputs -----------------------------------------------------------------------------


def robot_radius(field: FieldGeometry) -> float:
    return field.max_robot_radius


def finite_xy(p, fallback=(0.0, 0.0)) -> np.ndarray:
    """p as a float (2,) array; the fallback when p is missing or not finite."""
    try:
        x, y = float(p[0]), float(p[1])
    except (TypeError, ValueError, IndexError):
        x = y = math.nan
    if not (math.isfinite(x) and math.isfinite(y)):
        return np.array(fallback, float)
    return np.array([x, y])


_BALL_XY: list = [None, 0.0, 0.0]  # (world, x, y) of the last `ball_xy`: asked ~20 times a frame


def ball_xy(world: WorldState) -> np.ndarray:
    """The ball's ground position, finite and on the carpet (a ball seen out of bounds, or lost,
    must not drag targets off the field). A new array each call (callers may change it); the
    numbers are worked out once per world (a frozen WorldState)."""
    last = _BALL_XY
    if last[0] is world:
        return np.array([last[1], last[2]])
    f = world.field
    x = y = 0.0  # finite_xy's fallback, inlined (this runs dozens of times a frame)
    if world.ball is not None:
        p = world.ball.pos[:2]
        try:
            x, y = float(p[0]), float(p[1])
        except (TypeError, ValueError, IndexError):
            x = y = 0.0
        if not (math.isfinite(x) and math.isfinite(y)):
            x = y = 0.0
    bx = f.half_length + f.boundary_width_goal_line
    by = f.half_width + f.boundary_width
    x, y = min(max(x, -bx), bx), min(max(y, -by), by)
    last[0], last[1], last[2] = world, x, y
    return np.array([x, y])


def ball_velocity(world: WorldState) -> np.ndarray:
    v = finite_xy(world.ball.vel[:2] if world.ball is not None else None)
    speed = math.hypot(*v)
    return v if speed < 20.0 else v * (20.0 / speed)  # a glitch, not a real ball


def resolve_point(arg, ball: np.ndarray, field: FieldGeometry, default=None) -> np.ndarray:
    """A play's point argument in metres (team frame); `default` when it is not a point."""
    if isinstance(arg, Point):
        return finite_xy(
            arg.resolve((float(ball[0]), float(ball[1])), field.half_length, field.half_width),
            fallback=ball,
        )
    return np.asarray(default if default is not None else ball, float)


def resolve_region(arg, ball: np.ndarray, field: FieldGeometry):
    """('rect', xmin, ymin, xmax, ymax) or ('circle', cx, cy, r) in metres, or None."""
    if not isinstance(arg, Region):
        return None
    vals = arg.resolve((float(ball[0]), float(ball[1])), field.half_length, field.half_width)
    if not all(math.isfinite(v) for v in vals):
        return None
    return (arg.shape, *vals)


def number(call, name: str, default: float) -> float:
    v = call.number(name, default)
    return v if math.isfinite(v) else default


def facing(frm, to, fallback: float = 0.0) -> float:
    d = np.asarray(to, float) - np.asarray(frm, float)
    if d.shape == (2,):  # the usual case, in plain floats (the same numbers, less overhead)
        dx, dy = float(d[0]), float(d[1])
        if not (math.isfinite(dx) and math.isfinite(dy)) or math.hypot(dx, dy) < 1e-9:
            return fallback
        return math.atan2(dy, dx)
    if not np.all(np.isfinite(d)) or math.hypot(*d) < 1e-9:
        return fallback
    return math.atan2(d[1], d[0])


def unit(v) -> np.ndarray:
    v = np.asarray(v, float)
    n = math.hypot(*v)
    return v / n if n > 1e-12 else np.zeros(2)


def _unit2(dx: float, dy: float) -> tuple[float, float]:
    """`unit((dx, dy))` in plain floats."""
    n = math.hypot(dx, dy)
    return (dx / n, dy / n) if n > 1e-12 else (0.0, 0.0)


def closest_on_segment(p, a, b) -> tuple[np.ndarray, float]:
    """The point of segment a-b nearest p, and its parameter in [0, 1]."""
    a, b, p = (np.asarray(v, float) for v in (a, b, p))
    d = b - a
    dd = float(d @ d)
    s = 0.0 if dd < 1e-12 else float(np.clip((p - a) @ d / dd, 0.0, 1.0))
    return a + s * d, s


def segment_distances(points, a, b) -> np.ndarray:
    """Distance from each of points (n, 2) to segment a-b."""
    pts = np.asarray(points, float).reshape(-1, 2)
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    dd = float(d @ d)
    s = np.zeros(len(pts)) if dd < 1e-12 else np.clip((pts - a) @ d / dd, 0.0, 1.0)
    return np.hypot(*(pts - (a + s[:, None] * d)).T)


# ----- goal geometry -----------------------------------------------------------------------------


def goal_posts(field: FieldGeometry, ours: bool = True) -> tuple[np.ndarray, np.ndarray]:
    return field.goal_posts(ours)


def shot_target(field: FieldGeometry, p, ours: bool = True) -> np.ndarray:
    """Where the bisector of the angle `p` sees of the goal meets the goal line.

    Covering this line covers the shot cone symmetrically. A point on or behind the goal line
    sees no angle: the answer is then the goal-mouth point nearest it.
    """
    p = np.asarray(p, float)
    lo, hi = field.goal_posts(ours)
    x_line = float(lo[0])
    sign = -1.0 if ours else 1.0  # the goal lies at sign * x
    hw = field.goal_width / 2.0
    # Plain floats: the same operations as unit(lo - p) + unit(hi - p) and np.clip, elementwise.
    px, py = float(p[0]), float(p[1])
    if (px - x_line) * -sign <= 1e-3:
        return np.array([x_line, min(max(py, -hw), hw)])
    ax, ay = _unit2(float(lo[0]) - px, float(lo[1]) - py)
    bx, by = _unit2(float(hi[0]) - px, float(hi[1]) - py)
    ux, uy = ax + bx, ay + by
    if abs(ux) < 1e-9:
        return np.array([x_line, min(max(py, -hw), hw)])
    t = (x_line - px) / ux
    return np.array([x_line, min(max(py + t * uy, -hw), hw)])


def goal_cone(field: FieldGeometry, p, ours: bool = True) -> tuple[float, float]:
    """(lo, hi) angles from p to the posts, lo < hi, relative directions unwrapped."""
    a, b = field.goal_posts(ours)
    ang_a = facing(p, a)
    ang_b = facing(p, b)
    mid = facing(p, (a + b) / 2.0)
    da = math.remainder(ang_a - mid, 2 * math.pi)
    db = math.remainder(ang_b - mid, 2 * math.pi)
    return (mid + min(da, db), mid + max(da, db))


# ----- ball prediction ---------------------------------------------------------------------------


def ball_trajectory(world: WorldState) -> BallTrajectory:
    """Where the ball goes: perception's trajectory when it has one, else the declared flat
    model from the current position and velocity. The fallback assumes the ball already rolls
    (the smaller deceleration): a defender then expects it farther and sooner, the safe side."""
    traj = world.ball_trajectory
    if isinstance(traj, BallTrajectory):
        return traj
    return BallTrajectory.flat(
        world.t,
        ball_xy(world),
        ball_velocity(world),
        world.field.ball_model,
        ball_radius=world.field.ball_radius,
    )


# ----- legal targets -----------------------------------------------------------------------------


class Zone:
    """One restriction on a robot centre: `ok` says where it holds, `project` moves a point
    onto the nearest allowed point of this zone alone."""

    def ok(self, pts: np.ndarray) -> np.ndarray:  # (n, 2) -> (n,) bool
        raise NotImplementedError

    def ok1(self, x: float, y: float) -> bool:
        """`ok` of the one point (x, y), as plain floats (no NumPy overhead); same answer."""
        return bool(self.ok(np.array([[x, y]], float))[0])

    def project(self, p: np.ndarray) -> np.ndarray:
        raise NotImplementedError


@dataclass(frozen=True)
class KeepIn(Zone):
    """Stay inside a rectangle (the field)."""

    rect: Rect

    def ok(self, pts):
        r = self.rect
        return (
            (pts[:, 0] >= r.x_min - 1e-9)
            & (pts[:, 0] <= r.x_max + 1e-9)
            & (pts[:, 1] >= r.y_min - 1e-9)
            & (pts[:, 1] <= r.y_max + 1e-9)
        )

    def ok1(self, x, y):
        r = self.rect
        return (
            x >= r.x_min - 1e-9
            and x <= r.x_max + 1e-9
            and y >= r.y_min - 1e-9
            and y <= r.y_max + 1e-9
        )

    def project(self, p):
        r = self.rect
        return np.array([np.clip(p[0], r.x_min, r.x_max), np.clip(p[1], r.y_min, r.y_max)])


@dataclass(frozen=True)
class KeepOutRect(Zone):
    """Stay out of a rectangle (a defense area grown by the robot radius and a margin), leaving
    it through one of the `exits` sides ('x_min', 'x_max', 'y_min', 'y_max')."""

    rect: Rect
    exits: tuple[str, ...] = ("x_min", "x_max", "y_min", "y_max")

    def ok(self, pts):
        r = self.rect
        inside = (
            (pts[:, 0] > r.x_min + 1e-9)
            & (pts[:, 0] < r.x_max - 1e-9)
            & (pts[:, 1] > r.y_min + 1e-9)
            & (pts[:, 1] < r.y_max - 1e-9)
        )
        return ~inside

    def ok1(self, x, y):
        r = self.rect
        return not (
            x > r.x_min + 1e-9 and x < r.x_max - 1e-9 and y > r.y_min + 1e-9 and y < r.y_max - 1e-9
        )

    def project(self, p):
        x, y = float(p[0]), float(p[1])
        if self.ok1(x, y):
            return p.copy()
        r = self.rect
        dist = {
            "x_min": abs(x - r.x_min),
            "x_max": abs(r.x_max - x),
            "y_min": abs(y - r.y_min),
            "y_max": abs(r.y_max - y),
        }
        best = min(self.exits, key=dist.__getitem__)  # the first of equal ones, as before
        if best == "x_min":
            return np.array([r.x_min, y])
        if best == "x_max":
            return np.array([r.x_max, y])
        if best == "y_min":
            return np.array([x, r.y_min])
        return np.array([x, r.y_max])


@dataclass(frozen=True)
class KeepOutCircle(Zone):
    """Stay `radius` or more from a centre (the ball, the centre circle)."""

    center: tuple[float, float]
    radius: float
    away: tuple[float, float] = (-1.0, 0.0)  # direction used from the exact centre

    def ok(self, pts):
        return np.hypot(*(pts - np.asarray(self.center)).T) >= self.radius - 1e-9

    def ok1(self, x, y):
        lim = self.radius - 1e-9
        d = math.hypot(x - self.center[0], y - self.center[1])
        if abs(d - lim) > _SCALAR_GUARD:
            return d >= lim
        return Zone.ok1(self, x, y)  # on the line to rounding: NumPy's hypot decides

    def project(self, p):
        c = np.asarray(self.center)
        d = p - c
        n = math.hypot(*d)
        u = d / n if n > 1e-9 else np.asarray(self.away, float)
        return p.copy() if n >= self.radius else c + self.radius * u


@dataclass(frozen=True)
class HalfPlane(Zone):
    """Stay where normal . p <= offset (own half, the penalty line)."""

    normal: tuple[float, float]
    offset: float

    def ok(self, pts):
        return pts @ np.asarray(self.normal) <= self.offset + 1e-9

    def ok1(self, x, y):
        lim = self.offset + 1e-9
        s = x * self.normal[0] + y * self.normal[1]
        if abs(s - lim) > _SCALAR_GUARD:
            return s <= lim
        return Zone.ok1(self, x, y)  # on the line to rounding: NumPy's product decides

    def project(self, p):
        n = np.asarray(self.normal, float)
        excess = float(p @ n) - self.offset
        return p - max(excess, 0.0) * n


@dataclass(frozen=True)
class KeepOutStadium(Zone):
    """Stay `radius` or more from the segment a-b (their ball placement)."""

    a: tuple[float, float]
    b: tuple[float, float]
    radius: float

    def ok(self, pts):
        return segment_distances(pts, self.a, self.b) >= self.radius - 1e-9

    def project(self, p):
        q, _ = closest_on_segment(p, self.a, self.b)
        d = p - q
        n = math.hypot(*d)
        if n >= self.radius:
            return p.copy()
        if n < 1e-9:
            seg = np.asarray(self.b) - np.asarray(self.a)
            d = np.array([-seg[1], seg[0]]) if math.hypot(*seg) > 1e-9 else np.array([-1.0, 0.0])
            n = math.hypot(*d)
        return q + self.radius * d / n


def _restart(game: GameState) -> tuple[Phase, bool | None]:
    """The restart whose positions count now: the current one, or during STOP the one that
    follows (ssl-rules section 6: pre-position for next_command while obeying STOP)."""
    if game.phase is Phase.STOP and game.next_phase is not None:
        return game.next_phase, game.next_ours
    return game.phase, game.ours


def frame_cache(ctx: TacticContext) -> dict:
    """A dict shared by the tactics for this frame only (emptied when the world or the game
    state object changes), for values every tactic needs: the rule zones."""
    cache = ctx.shared.get("_tactic_frame_cache")
    if cache is None or cache.get("world") is not ctx.world or cache.get("game") is not ctx.game:
        cache = {"world": ctx.world, "game": ctx.game}
        ctx.shared["_tactic_frame_cache"] = cache
    return cache


def rule_zones(ctx: TacticContext, *, goalie: bool = False, kicker: bool = False) -> list[Zone]:
    """Everything the game state forbids one robot's centre now (ssl-rules.md section 3).

    goalie: may stand in our defense area and ignores the penalty line (it is on its goal line).
    kicker: the kicker of our restart, exempt from the centre circle and the penalty line (it
    must reach the ball); in STOP it keeps the ball distance like everyone.
    """
    cache = frame_cache(ctx)
    key = ("zones", goalie, kicker)
    if key not in cache:
        cache[key] = _rule_zones(ctx, goalie, kicker)
    return cache[key]


_FIELD_ZONES: dict[tuple[int, bool, bool], tuple[FieldGeometry, list[Zone]]] = {}


def _field_zones(f: FieldGeometry, goalie: bool, far: bool) -> list[Zone]:
    """The zones that depend on the field alone: the field, our defense area (not for the
    goalie) and their defense area (with STOP's and free kicks' 0.2 m when `far`). Built once
    per field object (the field and the zones are frozen); the caller copies the list."""
    key = (id(f), goalie, far)
    hit = _FIELD_ZONES.get(key)
    if hit is not None and hit[0] is f:
        return hit[1]
    m = robot_radius(f) + ZONE_MARGIN  # every rule distance is from the robot's edge + slack
    zones: list[Zone] = [KeepIn(f.field_rect)]  # first: the fallback of `nearest_legal`
    if not goalie:
        # Our defense area is the goalie's (a defender entirely inside touching the ball gives a
        # penalty); leave it toward the field, never through the goal line.
        a = f.our_defense_area
        zones.append(
            KeepOutRect(
                Rect(a.x_min - 1.0, a.x_max + m, a.y_min - m, a.y_max + m),
                exits=("x_max", "y_min", "y_max"),
            )
        )
    # Their defense area: never inside; 0.2 m off it in STOP and at free kicks.
    a = f.their_defense_area
    g = m + (THEIR_AREA_DISTANCE if far else 0.0)
    zones.append(
        KeepOutRect(
            Rect(a.x_min - g, a.x_max + 1.0, a.y_min - g, a.y_max + g),
            exits=("x_min", "y_min", "y_max"),
        )
    )
    if len(_FIELD_ZONES) >= 64:
        _FIELD_ZONES.clear()
    _FIELD_ZONES[key] = (f, zones)
    return zones


def _rule_zones(ctx: TacticContext, goalie: bool, kicker: bool) -> list[Zone]:
    f = ctx.world.field
    r = robot_radius(f)
    m = r + ZONE_MARGIN  # every rule distance is from the robot's edge; plus tracking slack
    ball = ball_xy(ctx.world)
    game = ctx.game
    phase, ours = _restart(game)
    stop_like = game.phase in (Phase.STOP, Phase.BALL_PLACEMENT)
    zones = list(_field_zones(f, goalie, stop_like or phase is Phase.FREE_KICK))
    # 0.5 m from the ball: everyone in STOP and placements (our kicker too; our placer runs its
    # own tactic, and the referee counts any other robot near the ball), and all of us at their
    # restarts.
    keep_ball = stop_like or (
        phase in (Phase.FREE_KICK, Phase.KICKOFF_PREPARE, Phase.KICKOFF) and ours is False
    )
    if keep_ball:
        zones.append(
            KeepOutCircle((float(ball[0]), float(ball[1])), BALL_DISTANCE + r + BALL_MARGIN)
        )
    if (
        game.phase is Phase.BALL_PLACEMENT
        and game.ours is False
        and game.placement_target is not None
    ):
        # Their placement: off the stadium around the ball's way to the target.
        tgt = finite_xy(game.placement_target, fallback=ball)
        zones.append(
            KeepOutStadium(
                (float(ball[0]), float(ball[1])),
                (float(tgt[0]), float(tgt[1])),
                PLACEMENT_DISTANCE + m,
            )
        )
    if phase in (Phase.KICKOFF_PREPARE, Phase.KICKOFF) and not (kicker and ours):
        # Kick-off: own half, outside the centre circle (our kicker may enter it).
        zones.append(HalfPlane((1.0, 0.0), -m))
        zones.append(KeepOutCircle((0.0, 0.0), f.center_circle_radius + m))
    if phase in (Phase.PENALTY_PREPARE, Phase.PENALTY) and not kicker and not goalie:
        # Penalty: 1 m behind the ball on the kicker's side. Before the prepare command (in
        # STOP) the ball may not be on the mark yet: use the mark.
        mark = ball if game.phase is not Phase.STOP else f.penalty_mark(ours=not ours)
        if ours:
            zones.append(HalfPlane((1.0, 0.0), float(mark[0]) - PENALTY_DISTANCE - m))
        else:
            zones.append(HalfPlane((-1.0, 0.0), -(float(mark[0]) + PENALTY_DISTANCE + m)))
    return zones


def nearest_legal(p, zones: list[Zone], near=None, near_weight: float = NEAR_WEIGHT) -> np.ndarray:
    """The point nearest p that every zone allows (p itself when it is legal).

    Candidates: p, its projection onto each zone, a chain of alternating projections, and rings
    of points around p; the nearest candidate that breaks no zone wins. With `near` (the robot's
    position), `near_weight` times the distance to it is added: of two about equally near spots
    on either side of a forbidden zone the robot takes the one on its own side, instead of
    crossing the zone (and flipping sides as the zone moves). When nothing qualifies
    (contradictory zones) the first zone's projection (the field) is returned, so the answer is
    always a finite point on the field.
    """
    p = finite_xy(p)
    if _legal1(p, zones):
        return p
    return _pick(p, _candidates(p, zones), zones, near, near_weight)


def _legal1(p: np.ndarray, zones: list[Zone]) -> bool:
    x, y = float(p[0]), float(p[1])
    return all(z.ok1(x, y) for z in zones)


def _candidates(p: np.ndarray, zones: list[Zone]):
    """`nearest_legal`'s candidates for an illegal p that break no zone, in order, with their
    distances to p; None when none does. Independent of `near`: one robot's answer serves
    every robot asking for the same p this frame (see `legalize`)."""
    cands = [p] + [z.project(p) for z in zones]
    q = p.copy()
    for _ in range(4):
        for z in zones:
            if not z.ok1(float(q[0]), float(q[1])):
                q = z.project(q)
    cands.append(q)
    allc = np.vstack([np.array(cands), p + _RING_OFFSETS])
    good = np.ones(len(allc), bool)
    for z in zones:
        good &= z.ok(allc)
    if not good.any():
        return None
    c = allc[good]
    return c, np.hypot(*(c - p).T)


def _pick(p: np.ndarray, found, zones: list[Zone], near, near_weight: float) -> np.ndarray:
    """The cheapest of `_candidates` (p's distance plus `near_weight` times near's)."""
    if found is None:
        return zones[0].project(p) if zones else p
    c, cost = found
    if near is not None:
        r = finite_xy(near, fallback=p)
        cost = cost + near_weight * np.hypot(*(c - r).T)
    return c[np.argmin(cost)].copy()


def legal_mask(points, zones: list[Zone]) -> np.ndarray:
    """Which of points (n, 2) break no zone."""
    pts = np.asarray(points, float).reshape(-1, 2)
    ok = np.ones(len(pts), bool)
    for z in zones:
        ok &= z.ok(pts)
    return ok


def legalize(
    ctx: TacticContext, p, *, goalie: bool = False, kicker: bool = False, robot=None
) -> np.ndarray:
    """p moved to the nearest point the rules allow this robot now (on the robot's side of a
    forbidden zone when `robot`, a RobotState, is given)."""
    near = robot.pos if robot is not None else None
    zones = rule_zones(ctx, goalie=goalie, kicker=kicker)
    # nearest_legal(p, zones, near=near), with the candidates of an illegal p computed once per
    # frame: role assignment and the tactic's step ask for the same p with different robots.
    p = finite_xy(p)
    if _legal1(p, zones):
        return p
    cache = frame_cache(ctx)
    key = ("legal", goalie, kicker, p.tobytes())
    if key not in cache:
        cache[key] = _candidates(p, zones)
    return _pick(p, cache[key], zones, near, NEAR_WEIGHT)


_AREAS: dict[int, tuple[FieldGeometry, Rect]] = {}


def our_defense_area(field: FieldGeometry) -> Rect:
    """`field.our_defense_area`, built once per field object (the field is frozen)."""
    hit = _AREAS.get(id(field))
    if hit is not None and hit[0] is field:
        return hit[1]
    if len(_AREAS) >= 64:
        _AREAS.clear()
    area = field.our_defense_area
    _AREAS[id(field)] = (field, area)
    return area


def outside_our_area_along(field: FieldGeometry, p, origin, margin: float) -> np.ndarray:
    """If p is inside our defense area grown by `margin`, the point where the ray from
    `origin` through p leaves it (keeps a defender on its line to the goal); else p."""
    a = our_defense_area(field)
    x1, y1 = a.x_max + margin, a.y_max + margin
    p, o = np.asarray(p, float), np.asarray(origin, float)
    if not (p[0] < x1 and abs(p[1]) < y1):
        return p
    d = p - o
    if math.hypot(*d) < 1e-9:
        d = np.array([1.0, 0.0])
    ts = []
    if d[0] > 1e-12:
        ts.append((x1 - o[0]) / d[0])
    if abs(d[1]) > 1e-12:
        ts.append((math.copysign(y1, d[1]) - o[1]) / d[1])
    ts = [t for t in ts if t > 0]
    if not ts:
        return np.array([x1, p[1]])
    return o + min(ts) * d


# ----- the base of the positioning tactics -------------------------------------------------------


def travel_times(robots, targets: np.ndarray) -> np.ndarray:
    """`base.travel_time(robot, target)` (no heading) of each robot to its row of targets,
    vectorised: elementwise the same operations, so the same floats."""
    pos = np.array([r.pos for r in robots], float).reshape(-1, 2)
    d = np.hypot(*(targets - pos).T)
    ramp = EST_SPEED**2 / EST_ACCEL
    return np.where(d < ramp, 2 * np.sqrt(d / EST_ACCEL), d / EST_SPEED + EST_SPEED / EST_ACCEL)


class PositioningTactic(Tactic):
    """A tactic that only picks a spot: each frame `choose` a point, make it legal, face the
    ball. Remembers its last target (what `target` answers between frames)."""

    label = "position"
    avoid_ball = True  # never bump the ball on the way (it is someone else's)

    def __init__(self) -> None:
        super().__init__()
        self._last: np.ndarray | None = None
        self._place_cache = None  # ((world, game, goalie), spot) of the last `place`

    @abstractmethod
    def choose(self, ctx: TacticContext, robot: RobotState | None) -> np.ndarray:
        """Where to stand (before the rule zones)."""

    def is_goalie(self, ctx: TacticContext, robot: RobotState | None) -> bool:
        return robot is not None and ctx.goalie_id == robot.robot_id

    def place(self, ctx: TacticContext, robot: RobotState | None) -> np.ndarray:
        p = self.choose(ctx, robot)
        return legalize(ctx, p, goalie=self.is_goalie(ctx, robot), robot=robot)

    def heading(self, ctx: TacticContext, pos: np.ndarray) -> float:
        return facing(pos, ball_xy(ctx.world))

    def step(self, ctx: TacticContext, robot: RobotState) -> Intent:
        p = self.place(ctx, robot)  # always fresh: other robots' claims of this frame count
        self._last = p
        self._place_cache = ((ctx.world, ctx.game, self.is_goalie(ctx, robot)), p)
        self.debug["target"] = (float(p[0]), float(p[1]))
        return Intent(
            (float(p[0]), float(p[1])),
            heading=self.heading(ctx, p),
            avoid_ball=self.avoid_ball,
            label=self.label,
        )

    def _cached_place(self, ctx: TacticContext, robot: RobotState | None) -> np.ndarray:
        """`place` once per frame for role assignment: the spot barely depends on which robot
        asks (the goalie's exemptions; the side of a forbidden zone, from the first asker), so
        every candidate robot reuses it."""
        key = (ctx.world, ctx.game, self.is_goalie(ctx, robot))
        cached = self._place_cache
        if (
            cached is not None
            and cached[0][0] is key[0]
            and cached[0][1] is key[1]
            and (cached[0][2] == key[2])
        ):
            return cached[1]
        p = self.place(ctx, robot)
        self._place_cache = (key, p)
        return p

    def target(self, ctx: TacticContext) -> np.ndarray:
        return self._cached_place(ctx, None)

    def estimated_time(self, ctx: TacticContext, robot: RobotState) -> float:
        return travel_time(robot, self._cached_place(ctx, robot))

    def estimated_times(self, ctx: TacticContext, robots) -> np.ndarray:
        """`estimated_time` of each robot at once (role assignment asks this): the same
        numbers, the same `_cached_place` calls in the same order, one vectorised
        `travel_time`."""
        if type(self).estimated_time is not PositioningTactic.estimated_time:
            return np.array([float(self.estimated_time(ctx, r)) for r in robots], float)
        if len(robots) == 0:
            return np.zeros(0)
        targets = np.array([self._cached_place(ctx, r) for r in robots], float).reshape(-1, 2)
        return travel_times(robots, targets)


def region_points(region, n: int, rng: np.random.Generator) -> np.ndarray:
    """n uniform samples in a resolved region (see `resolve_region`)."""
    if region is None or n <= 0:
        return np.zeros((0, 2))
    if region[0] == "circle":
        _, cx, cy, r = region
        rad = abs(r) * np.sqrt(rng.random(n))
        ang = rng.random(n) * 2 * np.pi
        return np.stack([cx + rad * np.cos(ang), cy + rad * np.sin(ang)], axis=1)
    _, x0, y0, x1, y1 = region
    return np.stack([rng.uniform(x0, x1, n), rng.uniform(y0, y1, n)], axis=1)


def region_center(region) -> np.ndarray:
    if region[0] == "circle":
        return np.array([region[1], region[2]], float)
    _, x0, y0, x1, y1 = region
    return np.array([(x0 + x1) / 2, (y0 + y1) / 2], float)


def region_contains(region, p, slack: float = 1e-6) -> bool:
    if region is None:
        return True
    if region[0] == "circle":
        return math.hypot(p[0] - region[1], p[1] - region[2]) <= abs(region[3]) + slack
    _, x0, y0, x1, y1 = region
    return x0 - slack <= p[0] <= x1 + slack and y0 - slack <= p[1] <= y1 + slack


def clamp_to_region(region, p) -> np.ndarray:
    p = np.asarray(p, float)
    if region is None:
        return p
    if region[0] == "circle":
        c = np.array(region[1:3])
        d = p - c
        n = math.hypot(*d)
        r = abs(region[3])
        return p if n <= r else c + d * (r / n)
    _, x0, y0, x1, y1 = region
    return np.array([np.clip(p[0], x0, x1), np.clip(p[1], y0, y1)])


__all__ = [
    "BALL_DISTANCE",
    "BALL_MARGIN",
    "ZONE_MARGIN",
    "HalfPlane",
    "KeepIn",
    "KeepOutCircle",
    "KeepOutRect",
    "KeepOutStadium",
    "PositioningTactic",
    "Zone",
    "ball_trajectory",
    "ball_velocity",
    "ball_xy",
    "closest_on_segment",
    "facing",
    "finite_xy",
    "goal_cone",
    "legal_mask",
    "legalize",
    "nearest_legal",
    "our_defense_area",
    "number",
    "outside_our_area_along",
    "region_center",
    "region_contains",
    "region_points",
    "resolve_point",
    "resolve_region",
    "robot_radius",
    "rule_zones",
    "segment_distances",
    "shot_target",
    "unit",
]
