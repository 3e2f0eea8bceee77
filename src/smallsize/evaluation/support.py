"""A simple support-position evaluation (algorithms.md section 1.5, SPAR-like).

Where should a robot without the ball stand so that it is worth passing to? Each frame the
search samples points in the tactic's region, adds the point it chose last time and the robot's
own position, and scores every point (vectorized) by

- an open pass lane from the ball (hard 0 when an opponent stands on it, then softer with the
  clearance),
- the free angle at their goal from the point (the seed paper's b, `free_angle_widths`),
- distance from opponents and from teammates (and from the points other supporters chose this
  frame: the paper's "discount the areas occupied by other robots"),
- a pass length that is neither too short nor too long,
- not standing in our ball's shot cone,

then keeps the previous choice unless the new best beats it by `hysteresis` (no jitter).

Only position_for_rebound uses it now (through tactics/position_for_pass.SupportTactic, with
kind "rebound": the "pass" comes off their keeper, which the paper's pass fields do not model).
position_for_pass and position_for_deflection stand on the pass fields (pass_fields.py) through
the team's SupportPlanner (supporters.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from smallsize.evaluation.free_angle import free_angle_widths
from smallsize.geom import FieldGeometry

__all__ = ["SupportParams", "SupportSearch", "support_scores"]


@dataclass(frozen=True)
class SupportParams:
    """Weights and limits of the support evaluation (m, rad)."""

    samples: int = 40  # points per frame: algorithms.md 1.5 samples "about 40"
    hysteresis: float = 0.2  # a new best must beat the kept point by 20 %: no jitter
    lane_clearance: float = 0.3  # m past touching where an opponent no longer narrows the lane
    opponent_comfort: float = 1.0  # m: an opponent this far away no longer threatens the point
    teammate_comfort: float = 1.2  # m: teammates closer than this crowd the same space
    pass_min: float = 1.0  # m: a shorter pass gains little ground
    pass_max: float = 5.0  # m: a longer flat pass is slow and easy to intercept
    good_angle: float = 0.25  # rad of free goal angle that counts as a full chance
    shot_range: float = 6.0  # m: the shot score falls off linearly to 0 at this distance
    area_margin: float = 0.3  # m kept from both defense areas (no fouls, room to receive)
    field_inset: float = 0.25  # m kept inside the field lines (room to receive and turn)
    robot_radius: float = 0.09  # m, robots as circles for the lane and the free angle
    ball_radius: float = 0.0215  # m
    rebound_source_radius: float = 0.5  # m: their keeper near the goal mouth sends the rebound
    one_touch_full: float = math.radians(45)  # k(c) reaches 1 at 45 deg (seed paper)
    one_touch_max: float = math.radians(90)  # and falls to 0 past 90 deg


def _k_angle(c: np.ndarray, p: SupportParams) -> np.ndarray:
    """The paper's angular preference k(c): linear 0 -> 1 up to 45 deg, 1 to 90 deg, then 0."""
    k = np.clip(c / p.one_touch_full, 0.0, 1.0)
    return np.where(c > p.one_touch_max, 0.0, k)


def support_scores(
    points: np.ndarray,
    ball: np.ndarray,
    opponents: np.ndarray,
    teammates: np.ndarray,
    field: FieldGeometry,
    params: SupportParams = SupportParams(),
    kind: str = "any",
    lane_from: np.ndarray | None = None,
) -> np.ndarray:
    """Score (>= 0, higher is better) for each of points (n, 2).

    kind: "any"/"turn" (receive, then shoot), "one_touch"/"header" (also weighted by the
    paper's k(c) of the pass-to-shot angle), "chip" (the lane may be blocked: the ball flies
    over), "rebound" (the lane is from their goal, where a rebound comes from).
    lane_from: where the pass comes from (default: the ball).
    """
    pts = np.asarray(points, float).reshape(-1, 2)
    n = len(pts)
    if n == 0:
        return np.zeros(0)
    ball = np.asarray(ball, float)
    src = ball if lane_from is None else np.asarray(lane_from, float)
    opp = np.asarray(opponents, float).reshape(-1, 2)
    mates = np.asarray(teammates, float).reshape(-1, 2)
    hl, hw = field.half_length, field.half_width
    r, br = params.robot_radius, params.ball_radius

    # Hard constraints: inside the field (inset), outside both defense areas (with margin).
    inset = params.field_inset
    ok = (np.abs(pts[:, 0]) <= hl - inset) & (np.abs(pts[:, 1]) <= hw - inset)
    m = params.area_margin
    for area in (field.our_defense_area, field.their_defense_area):
        inside = (
            (pts[:, 0] > area.x_min - m)
            & (pts[:, 0] < area.x_max + m)
            & (np.abs(pts[:, 1]) < area.y_max + m)
        )
        ok &= ~inside

    # Pass lane from the source to each point: the closest opponent to the segment.
    lane = np.ones(n)
    lane_opp = opp
    if kind == "rebound" and len(opp):
        # The rebound comes off their keeper: it does not block its own rebound's lane.
        lane_opp = opp[np.hypot(*(opp - src).T) > params.rebound_source_radius]
    if len(lane_opp) and kind != "chip":
        opp_l = lane_opp
        d = pts - src  # (n, 2)
        dd = np.maximum(np.einsum("ij,ij->i", d, d), 1e-12)
        w = opp_l[None, :, :] - src[None, None, :]  # (1, k, 2)
        s = np.clip(np.einsum("ikj,ij->ik", w, d) / dd[:, None], 0.0, 1.0)  # (n, k)
        closest = src[None, None, :] + s[..., None] * d[:, None, :]
        dist = np.hypot(*(opp_l[None, :, :] - closest).transpose(2, 0, 1))  # (n, k)
        clearance = dist.min(axis=1) - (r + br)
        # Blocked: 0. Open but narrow: still worth 0.3 (a precise pass gets through).
        soft = 0.3 + 0.7 * np.clip(clearance / params.lane_clearance, 0.0, 1.0)
        lane = np.where(clearance <= 0.0, 0.0, soft)

    # Free angle at their goal from each point (opponents as circles).
    a, b = field.goal_posts(False)
    lohi = free_angle_widths(pts, a, b, opp, radius=r, facing=(-1.0, 0.0))
    width = np.maximum(lohi[:, 1] - lohi[:, 0], 0.0)
    goal = field.their_goal_center
    shot_dist = np.hypot(*(pts - goal).T)
    shot = np.clip(width / params.good_angle, 0.0, 1.0) * np.clip(
        1.0 - shot_dist / params.shot_range, 0.0, 1.0
    )

    # Room: distance from the nearest opponent and the nearest teammate.
    def room(others: np.ndarray, comfort: float) -> np.ndarray:
        if len(others) == 0:
            return np.ones(n)
        dmin = np.hypot(*(pts[:, None, :] - others[None, :, :]).transpose(2, 0, 1)).min(axis=1)
        return np.clip(dmin / comfort, 0.0, 1.0)

    opp_room = room(opp, params.opponent_comfort)
    mate_room = room(mates, params.teammate_comfort)

    # Pass length: full score between pass_min and pass_max, falling off outside.
    plen = np.hypot(*(pts - src).T)
    length = np.clip(plen / params.pass_min, 0.0, 1.0) * np.clip(
        1.5 - 0.5 * plen / params.pass_max, 0.0, 1.0
    )
    if kind == "rebound":
        length = np.ones(n)

    # Not in the cone of our ball's shot at their goal (we would block our own shooter).
    cone = _in_triangle(pts, ball, a, b, margin=r)
    shot_cone = np.where(cone & (ball[0] < a[0]), 0.1, 1.0)

    score = lane * (0.25 + 0.75 * shot) * (0.3 + 0.7 * opp_room) * (0.2 + 0.8 * mate_room)
    score = score * (0.3 + 0.7 * length) * shot_cone
    if kind in ("one_touch", "header"):
        pass_dir = np.arctan2(*(src - pts).T[::-1])  # from the point back to the ball
        goal_dir = np.arctan2(*(goal - pts).T[::-1])
        c = np.abs(np.remainder(goal_dir - pass_dir + np.pi, 2 * np.pi) - np.pi)
        score = score * _k_angle(c, params)
    return np.where(ok, score, 0.0)


def _in_triangle(pts: np.ndarray, a, b, c, margin: float = 0.0) -> np.ndarray:
    """Which points lie inside triangle a-b-c grown by about `margin`."""
    a, b, c = (np.asarray(v, float) for v in (a, b, c))

    def side(p, q):
        e = q - p
        n = math.hypot(*e)
        return ((pts[:, 0] - p[0]) * e[1] - (pts[:, 1] - p[1]) * e[0]) / max(n, 1e-12)

    s1, s2, s3 = side(a, b), side(b, c), side(c, a)
    pos = (s1 >= -margin) & (s2 >= -margin) & (s3 >= -margin)
    neg = (s1 <= margin) & (s2 <= margin) & (s3 <= margin)
    return pos | neg


class SupportSearch:
    """Per-robot memory of the sampled search: the kept point and its hysteresis."""

    def __init__(self, params: SupportParams = SupportParams()) -> None:
        self.params = params
        self.best: np.ndarray | None = None
        self.best_score = 0.0

    def step(
        self,
        candidates: np.ndarray,
        score_fn,
        keep_ok=lambda p: True,
    ) -> np.ndarray | None:
        """Score `candidates` plus the kept point; switch only for a clearly better one.

        score_fn(points) -> scores. keep_ok(point) says whether the kept point is still
        allowed (inside the region). Returns the chosen point, or None with nothing positive.
        """
        cands = np.asarray(candidates, float).reshape(-1, 2)
        kept = self.best is not None and keep_ok(self.best)
        pts = np.vstack([cands, self.best[None]]) if kept else cands
        if len(pts) == 0:
            return self.best
        scores = np.asarray(score_fn(pts), float)
        scores = np.where(np.isfinite(scores), scores, 0.0)
        i = int(np.argmax(scores))
        if kept:
            kept_score = float(scores[-1])
            self.best_score = kept_score
            if scores[i] > kept_score * (1.0 + self.params.hysteresis) + 1e-9:
                self.best, self.best_score = pts[i].copy(), float(scores[i])
        elif scores[i] > 0.0:
            self.best, self.best_score = pts[i].copy(), float(scores[i])
        return self.best
