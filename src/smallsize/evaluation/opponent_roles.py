"""Opponent roles: which opponent each ``OROLE <n> <selector>`` of the running play names.

`assign_opponent_roles(world, game, oroles)` resolves the declarations in increasing number,
each selector taking the best opponent not already taken by a lower number (so ``OROLE 1
most_downfield`` and ``OROLE 2 most_downfield`` are the two deepest attackers). It is a pure
function of its inputs: deterministic, ties broken by robot id. An optional ``previous``
mapping (last frame's answer) gives the opponent already in a role a small head start
(``keep_margin_m`` / ``keep_margin_rad``) so a marker does not switch between two opponents that
score the same; without it nothing is remembered.

The frame is team-normalized: our goal is at -x, so the opponents attack towards -x, and
"downfield" is downfield for *them*. Every selector but ``goalie`` leaves their goalie out
(unless nobody else is left). Their goalie (`their_goalie_id`) is ``GameState.their_goalie``
when that robot is on the field, else the opponent deepest (largest x) inside their defense
area grown by ``goalie_area_margin`` (0.2 m: a goalie often stands on the area's edge), else
none.

Selectors (all distances m, angles rad):

- ``best_shot``: the opponent with the widest free angle (evaluation.free_angle) at our goal
  mouth, past every other robot except our goalie (who moves to cover whichever shot comes, so
  counting it would make every shooter look alike). Ties: nearer our goal first.
- ``most_downfield``: the opponent nearest our goal line (smallest x): their deepest attacker.
- ``most_upfield``: the opponent farthest from our goal line (largest x), goalie excluded.
- ``closest_to_ball``: the opponent nearest the ball.
- ``closest_to_shot``: the opponent nearest the line of a shot from the ball at our goal
  (segment ball -> our goal centre): the one set to deflect or follow up. Opponents within
  ``shooter_radius`` (0.3 m) of the ball (the shooter itself) come last.
- ``best_pass``: their best pass receiver. The opponent nearest the ball, when within
  ``passer_radius`` (0.5 m), is the passer and comes last. A receiver qualifies when the lane
  from the ball to it is open (none of our robots within ``lane_clearance``, 0.11 m = robot +
  ball radius, of the segment) and it has at least ``pass_min_angle`` (0.2442 rad = 14 deg, the
  CMDragons threshold) of free angle at our goal; the qualifier nearest the ball wins (the
  quickest pass). Without a qualifier: the widest free angle at our goal.
- ``goalie``: their goalie as above; none when there is none (or it is taken).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from smallsize.evaluation.free_angle import free_angle
from smallsize.world.game_state import GameState
from smallsize.world.state import RobotState, WorldState

__all__ = [
    "ORoleAssignment",
    "ORoleParams",
    "SELECTORS",
    "assign_opponent_roles",
    "their_goalie_id",
]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class ORoleParams:
    """Selector thresholds (see the module docstring)."""

    # m; their defense area grown by this still holds their goalie (it stands on the edge)
    goalie_area_margin: float = 0.2
    # m; robots as circles of this radius for free angles
    robot_radius: float = 0.09
    # m; closest_to_shot: opponents this near the ball are the shooter, not a follow-up threat
    shooter_radius: float = 0.3
    # m; best_pass: the opponent nearest the ball within this is the passer, not a receiver
    passer_radius: float = 0.5
    # rad (14 deg); best_pass: a receiver needs this much free angle at our goal (CMDragons)
    pass_min_angle: float = 0.2442
    # m; a pass lane is open when none of our robots is nearer than this (robot + ball radius)
    lane_clearance: float = 0.11
    # m / rad; with ``previous``, the opponent already in a role wins ties within this much
    keep_margin_m: float = 0.10
    keep_margin_rad: float = 0.03


@dataclass(frozen=True)
class ORoleAssignment:
    """Opponent role number -> their robot id, for this frame."""

    robots: dict[int, int]  # the roles that found an opponent (TacticContext.orole_robots)
    unassigned: tuple[int, ...]  # role numbers left without one (too few opponents ...)
    their_goalie: int | None
    debug: dict[str, Any] = field(default_factory=dict)

    def get(self, number: int) -> int | None:
        return self.robots.get(number)


def _on_field(robots: Iterable[RobotState], robot_id: int | None) -> RobotState | None:
    if robot_id is None:
        return None
    return next((r for r in robots if r.robot_id == robot_id), None)


def _finite(r: RobotState) -> bool:
    return math.isfinite(r.pos[0]) and math.isfinite(r.pos[1])


def their_goalie_id(
    world: WorldState, game: GameState | None, area_margin: float = 0.2
) -> int | None:
    """Their goalie: ``game.their_goalie`` if on the field, else the deepest robot in their area."""
    if game is not None and _on_field(world.theirs, game.their_goalie) is not None:
        return game.their_goalie
    area = world.field.their_defense_area.expanded(area_margin)
    best: RobotState | None = None
    for r in world.theirs:
        x, y = float(r.pos[0]), float(r.pos[1])
        inside = area.x_min <= x <= area.x_max and area.y_min <= y <= area.y_max
        if not inside:
            continue
        if best is None or (x, -r.robot_id) > (float(best.pos[0]), -best.robot_id):
            best = r
    return None if best is None else best.robot_id


def _seg_dists(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances (m) of (m, 2) points from the segment a-b."""
    ab = b - a
    L2 = float(ab @ ab)
    rel = points - a
    s = np.zeros(len(points)) if L2 < 1e-12 else np.clip(rel @ ab / L2, 0.0, 1.0)
    return np.hypot(*(rel - s[:, None] * ab).T)


def _seg_dist(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    return float(_seg_dists(np.asarray(p, float).reshape(1, 2), a, b)[0])


# A candidate's sort key: (tier, value, secondary); lower is better. `value` gets the keep
# margin (in the returned unit) when the candidate held the role last frame.
Key = tuple[int, float, float]


class _Frame:
    """What the selectors of one call share: positions, their goalie, cached free angles."""

    def __init__(self, world: WorldState, game: GameState | None, params: ORoleParams) -> None:
        self.world = world
        self.game = game
        self.params = params
        self.ball = np.asarray(world.ball.pos[:2], float)
        self.our_goalie = None if game is None else game.our_goalie
        self.their_goalie = their_goalie_id(world, game, params.goalie_area_margin)
        self._angles: dict[int, float] = {}
        self._blockers: np.ndarray | None = None
        self._their_ids: list[int] = []
        self._n_ours = 0

    def shot_angle(self, robot: RobotState) -> float:
        """Free angle (rad) of this opponent at our goal mouth."""
        rid = robot.robot_id
        if rid not in self._angles:
            if self._blockers is None:
                w = self.world
                ours = [r.pos[:2] for r in w.ours if r.robot_id != self.our_goalie]
                theirs = [r.pos[:2] for r in w.theirs]
                self._their_ids = [r.robot_id for r in w.theirs]
                self._blockers = np.array(ours + theirs, float).reshape(-1, 2)
                self._n_ours = len(ours)
            keep = np.ones(len(self._blockers), bool)
            for k, other in enumerate(self._their_ids):
                if other == rid:
                    keep[self._n_ours + k] = False  # not its own obstacle
            a, b = self.world.field.goal_posts(ours=True)
            if not _finite(robot):
                self._angles[rid] = 0.0
            else:
                fa = free_angle(
                    robot.pos[:2],
                    a,
                    b,
                    self._blockers[keep],
                    self.params.robot_radius,
                    facing=(1.0, 0.0),
                )
                self._angles[rid] = max(0.0, float(fa.width))
        return self._angles[rid]

    def to_goal(self, robot: RobotState) -> float:
        return float(np.hypot(*(robot.pos[:2] - self.world.field.our_goal_center)))

    def to_ball(self, robot: RobotState) -> float:
        return float(np.hypot(*(robot.pos[:2] - self.ball)))


Selector = Callable[[_Frame, list[RobotState]], list[tuple[Key, float]]]


def _best_shot(f: _Frame, cands: list[RobotState]) -> list[tuple[Key, float]]:
    m = f.params.keep_margin_rad
    return [((0, -f.shot_angle(r), f.to_goal(r)), m) for r in cands]


def _most_downfield(f: _Frame, cands: list[RobotState]) -> list[tuple[Key, float]]:
    m = f.params.keep_margin_m
    return [((0, float(r.pos[0]), abs(float(r.pos[1]))), m) for r in cands]


def _most_upfield(f: _Frame, cands: list[RobotState]) -> list[tuple[Key, float]]:
    m = f.params.keep_margin_m
    return [((0, -float(r.pos[0]), abs(float(r.pos[1]))), m) for r in cands]


def _closest_to_ball(f: _Frame, cands: list[RobotState]) -> list[tuple[Key, float]]:
    m = f.params.keep_margin_m
    return [((0, f.to_ball(r), 0.0), m) for r in cands]


def _closest_to_shot(f: _Frame, cands: list[RobotState]) -> list[tuple[Key, float]]:
    m = f.params.keep_margin_m
    goal = f.world.field.our_goal_center
    out = []
    for r in cands:
        tier = 1 if f.to_ball(r) < f.params.shooter_radius else 0
        out.append(((tier, _seg_dist(r.pos[:2], f.ball, goal), f.to_ball(r)), m))
    return out


def _best_pass(f: _Frame, cands: list[RobotState]) -> list[tuple[Key, float]]:
    p = f.params
    everyone = [r for r in f.world.theirs if _finite(r)]
    passer = min(everyone, key=lambda r: (f.to_ball(r), r.robot_id), default=None)
    if passer is not None and f.to_ball(passer) >= p.passer_radius:
        passer = None
    ours = np.array([r.pos[:2] for r in f.world.ours], float).reshape(-1, 2)
    out = []
    for r in cands:
        if passer is not None and r.robot_id == passer.robot_id:
            out.append(((2, f.to_ball(r), 0.0), p.keep_margin_m))
            continue
        lane_open = bool(np.all(_seg_dists(ours, f.ball, r.pos[:2]) > p.lane_clearance))
        angle = f.shot_angle(r)
        if lane_open and angle >= p.pass_min_angle:
            out.append(((0, f.to_ball(r), -angle), p.keep_margin_m))
        else:
            out.append(((1, -angle, f.to_ball(r)), p.keep_margin_rad))
    return out


SELECTORS: dict[str, Selector] = {
    "best_shot": _best_shot,
    "most_downfield": _most_downfield,
    "most_upfield": _most_upfield,
    "closest_to_ball": _closest_to_ball,
    "closest_to_shot": _closest_to_shot,
    "best_pass": _best_pass,
}


def _declarations(oroles: Iterable[Any]) -> list[tuple[int, str]]:
    """ORole objects or (number, selector) pairs -> [(number, selector)] in number order."""
    out = []
    for o in oroles:
        if hasattr(o, "number") and hasattr(o, "selector"):
            out.append((int(o.number), str(o.selector)))
        else:
            n, s = o
            out.append((int(n), str(s)))
    return sorted(out, key=lambda ns: ns[0])


def assign_opponent_roles(
    world: WorldState,
    game: GameState | None,
    oroles: Iterable[Any],
    *,
    previous: Mapping[int, int] | None = None,
    params: ORoleParams | None = None,
) -> ORoleAssignment:
    """Give each OROLE declaration (``ORole`` or ``(number, selector)``) a different opponent.

    Declarations are resolved in increasing number; an unknown selector or a repeated number is
    logged and left unassigned (the playbook parser rejects both, so this is a programming
    error that must not stop the control loop).
    """
    p = params if params is not None else ORoleParams()
    f = _Frame(world, game, p)
    prev = dict(previous or {})
    free = {r.robot_id: r for r in world.theirs if _finite(r)}
    robots: dict[int, int] = {}
    unassigned: list[int] = []
    rows: list[dict[str, Any]] = []
    seen: set[int] = set()
    for number, selector in _declarations(oroles):
        row: dict[str, Any] = {"orole": number, "selector": selector}
        rows.append(row)
        if number in seen:
            log.warning("OROLE %d declared twice; the second (%s) is ignored", number, selector)
            row.update(robot=None, why="number declared twice")
            continue
        seen.add(number)
        if selector == "goalie":
            g = f.their_goalie
            if g is not None and g in free:
                robots[number] = g
                del free[g]
                row.update(robot=g, why="their goalie")
            else:
                unassigned.append(number)
                row.update(robot=None, why="no goalie" if g is None else "goalie taken")
            continue
        fn = SELECTORS.get(selector)
        if fn is None:
            log.warning("unknown OROLE selector %r; OROLE %d left unassigned", selector, number)
            unassigned.append(number)
            row.update(robot=None, why=f"unknown selector {selector!r}")
            continue
        cands = [r for rid, r in sorted(free.items()) if rid != f.their_goalie]
        note = ""
        if not cands and f.their_goalie in free:
            cands = [free[f.their_goalie]]
            note = " (only their goalie left)"
        if not cands:
            unassigned.append(number)
            row.update(robot=None, why="no opponent left")
            continue
        scored = []
        for r, (key, margin) in zip(cands, fn(f, cands), strict=True):
            tier, value, second = key
            kept = prev.get(number) == r.robot_id
            if kept:
                value -= margin
            scored.append(((tier, value, second, r.robot_id), r, kept))
        scored.sort(key=lambda s: s[0])
        best_key, best, kept = scored[0]
        robots[number] = best.robot_id
        del free[best.robot_id]
        row.update(
            robot=best.robot_id,
            why=f"best of {len(cands)}{' (kept)' if kept else ''}{note}",
            scores={s[1].robot_id: [s[0][0], round(s[0][1], 4), round(s[0][2], 4)] for s in scored},
        )
    debug = {"their_goalie": f.their_goalie, "oroles": rows}
    return ORoleAssignment(robots, tuple(unassigned), f.their_goalie, debug)
