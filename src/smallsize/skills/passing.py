"""Passer and receiver coordination on top of the team's `PassBoard` (tactics/signals.py).

The paper's signalling (IV): the passer announces where, how and when the ball comes; the
receiver says when it is in position; the passer kicks when the receiver is ready or the
chance decays. Before that the passer must know where the receiver wants the ball: a receiver
publishes a `ReceiverOffer` (the point where it will meet the ball, the kind of pass it
expects, where it will shoot from there) in `ctx.shared["receiver_offers"]`, and the passer
announces its plan to that point.

Where a receiver waits: the evaluation layer may put a point per robot in
`ctx.shared["pass_points"]` (robot id -> (x, y)); without one, `choose_receive_point` scores a
few dozen points of the region with a simple stand-in for the paper's pass evaluation (free
angle on the goal, a clear lane from the ball, room from opponents, a sensible pass length),
keeping the previous choice unless a new point is clearly better.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from smallsize.evaluation.free_angle import free_angle_widths
from smallsize.geom.field import BallModel
from smallsize.perception.trajectory import BallTrajectory
from smallsize.skills.ball import BALL_RADIUS, ROBOT_RADIUS
from smallsize.skills.kicking import flat_kick_for_arrival, goal_posts, goal_target
from smallsize.skills.legal import points_legal
from smallsize.tactics.signals import PassBoard
from smallsize.world.state import RobotState, WorldState

__all__ = [
    "PassingParams",
    "ReceiverOffer",
    "board",
    "choose_receive_point",
    "get_offer",
    "pass_eta",
    "pass_speed",
    "publish_offer",
    "resolve_region",
]

OFFERS = "receiver_offers"
POINTS = "pass_points"


@dataclass(frozen=True)
class PassingParams:
    # Ball speed wanted at the receiver (m/s): a still robot's dribbler holds up to about
    # 1.5 m/s in the simulator; one-touch passes may come faster (the paper: 2-4 m/s).
    arrival_speed: float = 1.5
    one_touch_arrival: float = 2.2
    min_pass_speed: float = 1.2  # m/s, slower passes are intercepted too easily
    max_pass_speed: float = 4.5  # m/s
    # A flat lane needs this much room (m) from an opponent's centre to the ball's path.
    lane_room: float = 0.25
    best_length: tuple[float, float] = (1.2, 4.0)  # m, preferred pass lengths
    switch_gain: float = 1.25  # a new waiting point must score this much better
    samples: int = 7  # per axis of the region grid
    offer_max_age: float = 0.5  # s, an offer older than this is ignored


DEFAULT = PassingParams()


@dataclass(frozen=True)
class ReceiverOffer:
    receiver_id: int
    point: tuple[float, float]  # where the ball should meet the receiver's face
    kind: str  # "flat", "one_touch", "chip", "header"
    t: float
    shot_target: tuple[float, float] | None = None  # where the receiver will shoot from there


def board(ctx) -> PassBoard:
    """The team's pass board (created on first use when the team did not put one there)."""
    b = ctx.shared.get("passes")
    if not isinstance(b, PassBoard):
        b = ctx.shared["passes"] = PassBoard()
    return b


def publish_offer(ctx, offer: ReceiverOffer) -> None:
    ctx.shared.setdefault(OFFERS, {})[offer.receiver_id] = offer


def withdraw_offer(ctx, receiver_id: int) -> None:
    ctx.shared.get(OFFERS, {}).pop(receiver_id, None)


def get_offer(ctx, receiver_id: int, params: PassingParams = DEFAULT) -> ReceiverOffer | None:
    offer = ctx.shared.get(OFFERS, {}).get(receiver_id)
    if offer is None or ctx.t - offer.t > params.offer_max_age:
        return None
    return offer


def single_offer(ctx, params: PassingParams = DEFAULT) -> ReceiverOffer | None:
    """The one live offer, when exactly one receiver offers (a pass without a role map)."""
    live = [o for o in ctx.shared.get(OFFERS, {}).values() if ctx.t - o.t <= params.offer_max_age]
    return live[0] if len(live) == 1 else None


def pass_speed(
    distance: float, kind: str, model: BallModel, params: PassingParams = DEFAULT
) -> float:
    arrival = params.one_touch_arrival if kind == "one_touch" else params.arrival_speed
    v = flat_kick_for_arrival(distance, arrival, model)
    return min(max(v, params.min_pass_speed), params.max_pass_speed)


def pass_eta(distance: float, speed: float, model: BallModel) -> float:
    """Seconds a flat pass of `speed` needs for `distance` (inf if it stops short)."""
    traj = BallTrajectory.flat(0.0, np.zeros(2), np.array([speed, 0.0]), model, sliding=True)
    t = traj.time_at_distance(distance)
    return math.inf if t is None else float(t)


def resolve_region(region, ball_xy, field) -> tuple[float, ...] | None:
    if region is None:
        return None
    return region.resolve(
        (float(ball_xy[0]), float(ball_xy[1])), field.half_length, field.half_width
    )


def _region_points(bounds, n: int) -> np.ndarray:
    if len(bounds) == 3:
        cx, cy, r = bounds
        ang = np.linspace(0, 2 * math.pi, n * n, endpoint=False)
        rad = r * np.sqrt((np.arange(n * n) % n + 0.5) / n)
        return np.column_stack([cx + rad * np.cos(ang), cy + rad * np.sin(ang)])
    x0, y0, x1, y1 = bounds
    xs, ys = np.linspace(x0, x1, n), np.linspace(y0, y1, n)
    return np.array([(x, y) for x in xs for y in ys])


def one_touch_preference(c: float) -> float:
    """The paper's k(c): 0 at c = 0 rising to 1 at 45 deg, 1 to 90 deg, then falling fast."""
    d = math.degrees(c)
    if d <= 45.0:
        return max(d / 45.0, 0.0)
    if d <= 90.0:
        return 1.0
    return max(0.0, 1.0 - (d - 90.0) / 20.0)


def pass_to_shot_angle(ball_xy, point, shot_point) -> float:
    """c: the angle at `point` between the pass line (back toward the ball) and the shot."""
    a = np.asarray(ball_xy, float) - np.asarray(point, float)
    b = np.asarray(shot_point, float) - np.asarray(point, float)
    na, nb = float(np.hypot(*a)), float(np.hypot(*b))
    if na < 1e-9 or nb < 1e-9:
        return 0.0
    return math.acos(max(-1.0, min(1.0, float(a @ b) / (na * nb))))


def score_points(
    ctx,
    world: WorldState,
    robot: RobotState,
    ball_xy,
    pts,
    kind: str,
    params: PassingParams = DEFAULT,
    passer_id: int | None = None,
) -> np.ndarray:
    """A simple pass-then-shot score of waiting at each point (n, 2); 0 = useless.

    Hard constraints (0/1): a legal spot, a pass of at least 0.6 m, a lane clear of opponents
    for flat passes, a free angle on the goal. Soft: the free angle's width, a sensible pass
    length, room from opponents, closeness to the goal and to the robot, and for one-touch
    kinds the paper's preference k(c) for the pass-to-shot angle.
    """
    f = world.field
    pts = np.asarray(pts, float).reshape(-1, 2)
    ball_xy = np.asarray(ball_xy, float)[:2]
    ok = points_legal(ctx, robot.robot_id, pts)
    d = pts - ball_xy
    length = np.hypot(d[:, 0], d[:, 1])
    ok &= length >= 0.6
    opp = world.positions(False)
    opp = opp[np.all(np.isfinite(opp), axis=1)] if len(opp) else opp
    if len(opp) and kind not in ("chip", "header"):
        # Distance of each opponent to each pass segment ball -> point.
        dd = np.maximum(length**2, 1e-12)
        rel = opp[None, :, :] - ball_xy  # (1, m, 2)
        t = np.clip(
            np.einsum("nk,nmk->nm", d, np.broadcast_to(rel, (len(pts), *rel.shape[1:])))
            / dd[:, None],
            0.0,
            1.0,
        )
        closest = ball_xy + t[:, :, None] * d[:, None, :]
        room = np.min(np.hypot(*(closest - opp[None]).transpose(2, 0, 1)), axis=1)
        ok &= room >= params.lane_room
    a, b = goal_posts(f)
    others = [r.pos for r in world.ours if r.robot_id != robot.robot_id]
    others += [r.pos for r in world.theirs]
    obs = np.array([q for q in others if np.all(np.isfinite(q))], float).reshape(-1, 2)
    ang = free_angle_widths(pts, a, b, obs, ROBOT_RADIUS + BALL_RADIUS, facing=(-1.0, 0.0))
    width = np.maximum(ang[:, 1] - ang[:, 0], 0.0)
    ok &= width > 0.0
    lo, hi = params.best_length
    below = np.maximum(lo - length, 0.0)
    above = np.maximum(length - hi, 0.0)
    length_pref = np.exp(-(below + above))
    if len(opp):
        dmin = np.min(np.hypot(*(pts[:, None, :] - opp[None]).transpose(2, 0, 1)), axis=1)
        space = np.minimum(1.0, dmin / 0.8)
    else:
        space = np.ones(len(pts))
    goal_dist = np.hypot(*(f.their_goal_center - pts).T)
    closeness = 1.0 / (1.0 + 0.3 * goal_dist)
    reach = 1.0 / (1.0 + 0.3 * np.hypot(*(robot.pos - pts).T))
    score = width * length_pref * space * closeness * reach
    if kind in ("one_touch", "header"):
        centre = 0.5 * (ang[:, 0] + ang[:, 1])
        aim_y = pts[:, 1] + np.tan(centre) * (f.half_length - pts[:, 0])
        shot = np.column_stack([np.full(len(pts), f.half_length), aim_y])
        back = ball_xy - pts
        cosc = np.einsum("nk,nk->n", back, shot - pts) / np.maximum(
            np.hypot(*back.T) * np.hypot(*(shot - pts).T), 1e-12
        )
        c = np.arccos(np.clip(cosc, -1.0, 1.0))
        score *= np.array([one_touch_preference(float(v)) for v in c])
    return np.where(ok, score, 0.0)


def score_point(
    ctx,
    world,
    robot,
    ball_xy,
    p,
    kind,
    params: PassingParams = DEFAULT,
    passer_id: int | None = None,
) -> float:
    """`score_points` for one point."""
    return float(score_points(ctx, world, robot, ball_xy, [p], kind, params, passer_id)[0])


def choose_receive_point(
    ctx,
    robot: RobotState,
    bounds,
    kind: str,
    previous=None,
    params: PassingParams = DEFAULT,
    passer_id: int | None = None,
):
    """Where to wait for a pass in the region `bounds` (resolved rect or circle)."""
    world = ctx.world
    given = ctx.shared.get(POINTS, {}).get(robot.robot_id)
    if given is not None and np.all(np.isfinite(np.asarray(given, float))):
        return np.asarray(given, float)[:2]
    ball_xy = np.asarray(world.ball.pos, float)[:2]
    if not np.all(np.isfinite(ball_xy)):
        return robot.pos.copy() if previous is None else previous
    pts = _region_points(bounds, params.samples)
    if previous is not None:
        pts = np.vstack([pts, previous])
    scores = score_points(ctx, world, robot, ball_xy, pts, kind, params, passer_id)
    best = int(np.argmax(scores))
    if previous is not None:
        prev_score = scores[-1]
        if prev_score > 0 and scores[best] < params.switch_gain * prev_score:
            return np.asarray(previous, float)
    if scores[best] <= 0.0:
        # Nothing scores: the region's point nearest the goal side that is legal.
        centre = pts[:-1].mean(axis=0) if previous is not None else pts.mean(axis=0)
        return centre
    return pts[best].copy()


def shot_point_from(world: WorldState, p, exclude_id: int | None = None) -> np.ndarray:
    gt = goal_target(world, p, exclude_id=exclude_id)
    if gt.width > 0.0:
        return gt.point
    a, b = goal_posts(world.field)
    return 0.5 * (a + b)


def coming_to(ball, robot_pos, min_speed: float = 0.5, cone_deg: float = 25.0) -> bool:
    """True when the ball moves toward `robot_pos` (within the cone) faster than min_speed."""
    if not ball.known or ball.speed < min_speed:
        return False
    to = np.asarray(robot_pos, float) - ball.pos
    d = float(np.hypot(*to))
    if d < 1e-6:
        return True
    return float(to @ ball.vel) / (d * ball.speed) > math.cos(math.radians(cone_deg))


class ReceiverLink:
    """A receiving tactic's side of the signalling: offer a point, read the plan, say ready."""

    def __init__(self, kind: str, params: PassingParams = DEFAULT) -> None:
        self.kind = kind
        self.params = params
        self.ready = False
        self.kick_seen_t: float | None = None

    def plan(self, ctx, robot_id: int):
        return board(ctx).for_receiver(robot_id)

    def offer(self, ctx, robot_id: int, point, shot_target=None) -> None:
        st = None if shot_target is None else (float(shot_target[0]), float(shot_target[1]))
        publish_offer(
            ctx, ReceiverOffer(robot_id, (float(point[0]), float(point[1])), self.kind, ctx.t, st)
        )

    def set_ready(self, ctx, robot_id: int, ready: bool) -> None:
        self.ready = ready
        board(ctx).set_ready(robot_id, ready)

    def kicked(self, ctx, robot, ball) -> bool:
        """The pass is on its way to us: announced as kicked, or a ball coming at us."""
        plan = self.plan(ctx, robot.robot_id)
        if plan is not None and plan.kicked_t is not None and ctx.t - plan.kicked_t < 6.0:
            self.kick_seen_t = self.kick_seen_t or plan.kicked_t
            return True
        if coming_to(ball, robot.pos, min_speed=0.8):
            self.kick_seen_t = self.kick_seen_t or ctx.t
            return True
        return False

    def withdraw(self, ctx, robot_id: int) -> None:
        withdraw_offer(ctx, robot_id)
