"""position_for_pass [region] [kind]: support, go where a pass followed by a shot is best.

The seed paper's support positioning (IV-B): every supporter of the team is placed on the pass
evaluation fields (`evaluation.pass_fields`: d, a, b, c and the score of each pass kind on a
10 cm grid over the field) through the team's `SupportPlanner` (`evaluation.supporters`): the
field is computed once per frame for all supporters; each one keeps to its region, to cells it
reaches before the pass arrives, away from the spots the other supporters take (discounting)
and from our other robots, and keeps its spot with hysteresis. `kind` picks the score:

    any        every kind (one-touch, receive-turn-shoot, the chip variants, header)
    one_touch  one-touch pass-and-shoot, k(c) min(a, b) / t
    turn       receive-turn-shoot, min(a, b) / t
    chip       the chip-pass variants (over blocking robots, landing to roll to the receiver)
    header     the chip deflection (the ball over the point at half the robot's height)

The region (a play argument, ball- or field-relative, mirrored with S) limits the cells the
planner may choose, and so do the rule zones of the moment (STOP's ball distance, their
defense area margin, kick-off half, ...). When no cell of the region scores, the robot waits
at the region's point with the widest free angle on their goal (else its centre). Without a
region: ahead of the ball in their half.

Signalling (tactics/signals.py) is the passer's and the receiving tactics' business; a
supporter reads the team's pass board only to keep off the lanes of passes announced to other
robots, keeps out of the cone from the ball to their goal (it would block our own shot; both in
`SupportPlanner`), and publishes its spot in `ctx.shared[CLAIMS]` for the frame so that the
sampled rebound search (`SupportTactic`, position_for_rebound) keeps off it.

`SupportTactic` is the older sampled search (`smallsize.evaluation.support`), kept for
position_for_rebound: a rebound comes off their keeper, not from the ball, which the pass fields
do not model.
"""

from __future__ import annotations

import math

import numpy as np

from smallsize.evaluation.pass_fields import KINDS as PASS_KINDS
from smallsize.evaluation.support import SupportParams, SupportSearch, support_scores
from smallsize.evaluation.supporters import SupportChoice, SupportPlanner
from smallsize.evaluation.supporters import SupportParams as PlannerParams
from smallsize.strategy.play import Keyword, TacticCall
from smallsize.tactics._geometry import (
    PositioningTactic,
    ball_xy,
    legal_mask,
    legalize,
    region_center,
    region_contains,
    region_points,
    resolve_region,
    rule_zones,
)
from smallsize.tactics.base import Intent, TacticContext
from smallsize.tactics.signals import PassBoard
from smallsize.world.state import RobotState

__all__ = [
    "CLAIMS",
    "KINDS",
    "PassSupportTactic",
    "PositionForPass",
    "RegionMask",
    "SupportTactic",
    "build",
]

CLAIMS = "support_claims"  # ctx.shared key: {"t": frame time, "points": {robot_id: (x, y)}}
KINDS = ("any", "one_touch", "turn", "chip", "header")  # the play's kind words
# The play's kind word -> the planner's kinds (pass_fields.KINDS or its aliases).
PLANNER_KINDS = {
    "any": PASS_KINDS,
    "one_touch": ("one_touch",),
    "turn": ("turn",),
    "chip": ("chip",),
    "header": ("header",),
}


def _claim(ctx: TacticContext, robot_id: int, point) -> None:
    entry = ctx.shared.get(CLAIMS)
    if not entry or entry.get("t") != ctx.t:
        entry = {"t": ctx.t, "points": {}}
        ctx.shared[CLAIMS] = entry
    entry["points"][robot_id] = (float(point[0]), float(point[1]))


def announced_lanes(ctx: TacticContext, ball: np.ndarray, after_kick: float = 2.0) -> tuple:
    """(receiver id, ball, target) of every pass on the team's board (tactics/signals.py) that
    is still to come or was kicked less than `after_kick` s ago: supporters keep off them."""
    board = ctx.shared.get("passes")
    if not isinstance(board, PassBoard):
        return ()
    out = []
    for plan in board.plans():
        if plan.kicked_t is not None and ctx.t - plan.kicked_t > after_kick:
            continue
        tgt = np.asarray(plan.target, float)
        if np.all(np.isfinite(tgt)):
            out.append((plan.receiver_id, (float(ball[0]), float(ball[1])), tuple(tgt.tolist())))
    return tuple(out)


class RegionMask:
    """The cells a supporter may take: inside the play's region and legal now (rule zones).

    Handed to `SupportPlanner` as its region (a callable on the grid points). The repr names
    the region and the game state, so that the planner's per-frame cache tells two apart.
    """

    def __init__(self, region, zones, key) -> None:
        self.region = region
        self.zones = zones
        self.key = key
        # (x0, y0, x1, y1) around the region: the planner evaluates only the cells inside.
        self.bounds = None
        if region is not None and region[0] == "circle":
            _, cx, cy, r = region
            self.bounds = (cx - abs(r), cy - abs(r), cx + abs(r), cy + abs(r))
        elif region is not None:
            _, x0, y0, x1, y1 = region
            self.bounds = (min(x0, x1), min(y0, y1), max(x0, x1), max(y0, y1))

    def __call__(self, pts: np.ndarray) -> np.ndarray:
        pts = np.asarray(pts, float).reshape(-1, 2)
        reg = self.region
        if reg is None:
            inside = np.ones(len(pts), bool)
        elif reg[0] == "circle":
            _, cx, cy, r = reg
            inside = np.hypot(pts[:, 0] - cx, pts[:, 1] - cy) <= abs(r)
        else:
            _, x0, y0, x1, y1 = reg
            inside = (
                (pts[:, 0] >= min(x0, x1))
                & (pts[:, 0] <= max(x0, x1))
                & (pts[:, 1] >= min(y0, y1))
                & (pts[:, 1] <= max(y0, y1))
            )
        idx = np.flatnonzero(inside)
        if len(idx) and self.zones:
            inside[idx] = legal_mask(pts[idx], self.zones)
        return inside

    def __repr__(self) -> str:
        reg = None if self.region is None else tuple(round(float(v), 4) for v in self.region[1:])
        shape = None if self.region is None else self.region[0]
        return f"RegionMask({shape}, {reg}, {self.key})"


class PassSupportTactic(PositioningTactic):
    """A supporter placed by the team's SupportPlanner on the paper's pass fields."""

    label = "support"
    kind = "any"

    def __init__(
        self, region=None, kind: str | None = None, params: PlannerParams | None = None
    ) -> None:
        super().__init__()
        self.region_arg = region
        if kind is not None:
            if kind not in PLANNER_KINDS:
                raise ValueError(f"unknown support kind {kind!r}; known: {', '.join(KINDS)}")
            self.kind = kind
        self.params = params  # None: the team's planner with its own parameters
        self.best: np.ndarray | None = None  # the spot of the last step
        self.choice: SupportChoice | None = None

    def default_region(self, ctx: TacticContext):
        f = ctx.world.field
        hl, hw = f.half_length, f.half_width
        x0 = max(ball_xy(ctx.world)[0] - 1.0, -0.2 * hl)
        return ("rect", min(x0, 0.6 * hl), -0.85 * hw, 0.75 * hl, 0.85 * hw)

    def region(self, ctx: TacticContext):
        reg = resolve_region(self.region_arg, ball_xy(ctx.world), ctx.world.field)
        return reg if reg is not None else self.default_region(ctx)

    def planner(self, ctx: TacticContext) -> SupportPlanner:
        return SupportPlanner.in_shared(ctx.shared, self.params)

    def _fallback(self, ctx: TacticContext, reg, mask: RegionMask) -> np.ndarray:
        """Nothing in the region scores: the kept spot if it is still inside, else the region's
        cell with the widest free angle on their goal (the paper's b), else its centre."""
        if self.best is not None and region_contains(reg, self.best, 0.3):
            return self.best
        pf = self.planner(ctx).last_field
        if pf is not None and len(pf.points):
            ok = mask(pf.points) & pf.hard
            b = np.where(ok, pf.b, 0.0)
            i = int(np.argmax(b))
            if b[i] > 0.0:
                return pf.points[i].copy()
        return region_center(reg)

    def choose(self, ctx: TacticContext, robot: RobotState | None) -> np.ndarray:
        if self.best is not None:
            return self.best
        return region_center(self.region(ctx))

    def step(self, ctx: TacticContext, robot: RobotState) -> Intent:
        reg = self.region(ctx)
        zones = rule_zones(ctx, goalie=self.is_goalie(ctx, robot))
        game = ctx.game
        key = None if game is None else (str(game.phase), game.ours)
        mask = RegionMask(reg, zones, key)
        w = ctx.world
        choice = None
        ball = None if w.ball is None else np.asarray(w.ball.pos, float)[:2]
        if ball is not None and np.all(np.isfinite(ball)):
            choice = self.planner(ctx).request(
                w,
                robot.robot_id,
                PLANNER_KINDS[self.kind],
                cache=ctx.shared,
                region=mask,
                keep_clear=announced_lanes(ctx, ball),
            )
        self.choice = choice
        if choice is not None and choice.score > 0.0:
            self.best = np.asarray(choice.point, float).copy()
        else:
            self.best = np.asarray(self._fallback(ctx, reg, mask), float).copy()
        intent = super().step(ctx, robot)
        self.debug.update(
            score=0.0 if choice is None else round(float(choice.score), 4),
            kind="" if choice is None else choice.kind,
            kept=bool(choice is not None and choice.kept),
            reachable=bool(choice is None or choice.reachable),
        )
        if choice is not None and math.isfinite(choice.t_pass):
            self.debug["t_pass"] = round(float(choice.t_pass), 3)
        _claim(ctx, robot.robot_id, intent.pos)
        return intent


class PositionForPass(PassSupportTactic):
    name = "position_for_pass"
    label = "position for pass"


class SupportTactic(PositioningTactic):
    """Sampled support search in a region, with per-robot memory and hysteresis (the rebound
    waiter's search; its score comes from `evaluation.support`)."""

    label = "support"
    kind = "any"
    region_slack = 0.3  # m: the kept point may drift this far out of a ball-relative region

    def __init__(
        self, region=None, kind: str | None = None, params: SupportParams | None = None
    ) -> None:
        super().__init__()
        self.region_arg = region
        if kind is not None:
            self.kind = kind
        self.params = params or SupportParams()
        self.search = SupportSearch(self.params)
        self._rng = np.random.default_rng(0)  # when the team hands no generator down

    # Subclasses say where to look by default and where the ball would come from.
    def default_region(self, ctx: TacticContext):
        f = ctx.world.field
        hl, hw = f.half_length, f.half_width
        x0 = max(ball_xy(ctx.world)[0] - 1.0, -0.2 * hl)
        return ("rect", min(x0, 0.6 * hl), -0.85 * hw, 0.75 * hl, 0.85 * hw)

    def lane_from(self, ctx: TacticContext) -> np.ndarray | None:
        return None  # the ball

    def region(self, ctx: TacticContext):
        reg = resolve_region(self.region_arg, ball_xy(ctx.world), ctx.world.field)
        return reg if reg is not None else self.default_region(ctx)

    def _claims(self, ctx: TacticContext, robot_id: int | None) -> list[np.ndarray]:
        entry = ctx.shared.get(CLAIMS)
        if not entry or entry.get("t") != ctx.t:
            return []
        return [np.asarray(p) for rid, p in entry["points"].items() if rid != robot_id]

    def scores(self, ctx: TacticContext, robot: RobotState | None, pts: np.ndarray) -> np.ndarray:
        w = ctx.world
        rid = robot.robot_id if robot is not None else None
        mates = [o.pos for o in w.ours if o.robot_id != rid] + self._claims(ctx, rid)
        mates = np.array(mates, float).reshape(-1, 2)
        s = support_scores(
            pts,
            ball_xy(w),
            w.positions(False),
            mates,
            w.field,
            self.params,
            kind=self.kind,
            lane_from=self.lane_from(ctx),
        )
        zones = rule_zones(ctx, goalie=self.is_goalie(ctx, robot))
        return s * legal_mask(pts, zones)

    def choose(self, ctx: TacticContext, robot: RobotState | None) -> np.ndarray:
        if self.search.best is not None:
            return self.search.best
        return region_center(self.region(ctx))

    def step(self, ctx: TacticContext, robot: RobotState) -> Intent:
        reg = self.region(ctx)
        rng = ctx.rng if ctx.rng is not None else self._rng
        cands = region_points(reg, self.params.samples, rng)
        if region_contains(reg, robot.pos):
            cands = np.vstack([cands, robot.pos[None]])  # staying put is a candidate too
        self.search.step(
            cands,
            lambda pts: self.scores(ctx, robot, pts),
            keep_ok=lambda p: region_contains(reg, p, self.region_slack),
        )
        intent = super().step(ctx, robot)
        self.debug["score"] = self.search.best_score
        _claim(ctx, robot.robot_id, intent.pos)
        return intent

    def target(self, ctx: TacticContext) -> np.ndarray:
        return legalize(ctx, self.choose(ctx, None))


def build(call: TacticCall) -> PositionForPass:
    kind = call.get("kind")
    word = kind.word if isinstance(kind, Keyword) else "any"
    return PositionForPass(call.get("region"), word if word in KINDS else "any")
