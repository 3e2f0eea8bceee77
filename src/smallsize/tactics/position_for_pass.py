"""position_for_pass [region] [kind]: support, go where a pass followed by a shot is best.

A simple evaluation for now (`smallsize.evaluation.support`): sampled points in the region,
scored by an open pass lane from the ball, the free angle at their goal, room from opponents
and teammates (and from the spots other supporters took this frame), a sensible pass length;
the kept point changes only for a clearly better one. `kind` picks the score variant (issue 7
gives each kind its own pass-and-shoot field). Without a region: ahead of the ball in their
half.

`SupportTactic` is the shared machinery of position_for_pass, position_for_deflection and
position_for_rebound.
"""

from __future__ import annotations

import numpy as np

from smallsize.evaluation.support import SupportParams, SupportSearch, support_scores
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
from smallsize.world.state import RobotState

__all__ = ["CLAIMS", "PositionForPass", "SupportTactic", "build"]

CLAIMS = "support_claims"  # ctx.shared key: {"t": frame time, "points": {robot_id: (x, y)}}
KINDS = ("any", "one_touch", "turn", "chip", "header")


class SupportTactic(PositioningTactic):
    """Sampled support search in a region, with per-robot memory and hysteresis."""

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
        entry = ctx.shared.get(CLAIMS)
        if not entry or entry.get("t") != ctx.t:
            entry = {"t": ctx.t, "points": {}}
            ctx.shared[CLAIMS] = entry
        entry["points"][robot.robot_id] = intent.pos
        return intent

    def target(self, ctx: TacticContext) -> np.ndarray:
        return legalize(ctx, self.choose(ctx, None))


class PositionForPass(SupportTactic):
    name = "position_for_pass"
    label = "position for pass"


def build(call: TacticCall) -> PositionForPass:
    kind = call.get("kind")
    word = kind.word if isinstance(kind, Keyword) else "any"
    return PositionForPass(call.get("region"), word if word in KINDS else "any")
