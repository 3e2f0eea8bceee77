"""Role assignment: which robot runs which role of the running play (algorithms.md §1.4).

Each frame the team calls `RoleAssigner.assign(ctx, roles, ...)` with the play's roles (tactic
objects, in priority order; role numbers as in the play) and gets robot id per role. Rules, in
the order they are applied:

1. Goalie: ``GameState.our_goalie`` (the referee's ``TeamInfo.goalkeeper``) runs ``goalie``
   always and never takes a role. If that id is not on the field there is no goalie (everybody
   else still plays field roles; the goalie is not replaced by a guess).
2. Pinned: a role whose tactic reports BUSY (a kick under way) keeps its robot. During a
   restart before its ball is in play (``hold_during_restarts``): in theirs every role keeps
   its robot; in ours only the active role is handed out again (it may take any robot that is
   not BUSY; the role that robot leaves is refilled in step 4, normally with the active role's
   old robot) and every other role keeps its robot. A role whose robot left the field is free
   again, and ``new_play=True`` (the caller's signal that the play changed) lifts every hold:
   the new play's roles are handed out afresh, without hysteresis.
3. Active role (``active_role``, the play's ball role): the free robot with the smallest
   estimated time for its tactic, after the hysteresis bias (the robot already in a role gets
   ``-hysteresis`` = -0.3 s on that role's time, so a switch needs a 0.3 s gain).
   Opportunism overrides that (``offense=True``, in normal play): any free robot whose
   estimated time for the active tactic (or for ``opportunity``, e.g. a ``shoot aim`` tactic
   object, when given) is within ``opportunism_time`` (0.5 s) takes the active role; the
   robot that took it that way last frame gets ``opportunist_bias`` (0.2 s) off its time, and
   among several the one with the smallest time wins (the current holder with its 0.3 s
   hysteresis on top, so two shooters of about equal time do not trade the ball back and forth).
4. The other roles: the assignment that minimises the sum of the (biased) estimated times
   (`scipy.optimize.linear_sum_assignment`) over the remaining robots. With fewer robots than
   roles the lowest-priority roles go unfilled; with more robots than roles some stay without
   a role (``unassigned``).

A tactic's ``estimated_time(ctx, robot)`` that raises or is not finite costs ``max_cost`` (and
is logged once per tactic name) rather than stopping the control loop. A tactic may offer
``estimated_times(ctx, robots) -> array`` to answer for all robots at once. Ties go to the lower
robot id, so the answer is a deterministic function of the inputs and the assigner's memory
(last frame's roles and opportunist). Every answer carries a debug dict: the cost matrix, the
biases, and why each role got its robot.
"""

from __future__ import annotations

import logging
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.optimize import linear_sum_assignment

from smallsize.strategy.selection import TacticStatus
from smallsize.world.game_state import GameState, Phase
from smallsize.world.state import RobotState, WorldState

if TYPE_CHECKING:
    from smallsize.tactics.base import Tactic, TacticContext

__all__ = ["RoleAssigner", "RoleAssignment", "RoleParams", "goalie_id"]

log = logging.getLogger(__name__)

_RESTART_PHASES = (
    Phase.KICKOFF_PREPARE,
    Phase.KICKOFF,
    Phase.FREE_KICK,
    Phase.PENALTY_PREPARE,
    Phase.PENALTY,
)


@dataclass(frozen=True)
class RoleParams:
    """Role-assignment parameters (CMDragons strategy.cc values, algorithms.md §1.4)."""

    # s; the robot already in a role gets this much off that role's time (no dithering)
    hysteresis: float = 0.3
    # s; a robot that can run the active tactic (shoot) within this takes the active role
    opportunism_time: float = 0.5
    # s; the current opportunist's head start, so it is not displaced by a near tie
    opportunist_bias: float = 0.2
    # opportunism only while the ball is in play (not in STOP or before a restart's kick)
    opportunism_in_play_only: bool = True
    # CMDragons also lets a robot that can `clear` at once take the active role in defense
    opportunism_in_defense: bool = False
    # our restart: only the active role may move; theirs: every role holds its robot
    hold_during_restarts: bool = True
    # s; what a failed or non-finite time estimate costs (never chosen over a real one)
    max_cost: float = 1.0e4


@dataclass(frozen=True)
class RoleAssignment:
    """One frame's answer."""

    robots: dict[int, int]  # role number -> our robot id (TacticContext.role_robots)
    goalie: int | None  # our goalie's id, running `goalie`; None when it is not on the field
    active_role: int | None
    active_robot: int | None
    opportunist: int | None  # the robot that took the active role by opportunism, if any
    unfilled: tuple[int, ...]  # role numbers without a robot (more roles than robots)
    unassigned: tuple[int, ...]  # field robots without a role (more robots than roles)
    debug: dict[str, Any] = field(default_factory=dict)

    def role_of(self, robot_id: int) -> int | None:
        for role, rid in self.robots.items():
            if rid == robot_id:
                return role
        return None


def goalie_id(world: WorldState, game: GameState | None) -> int | None:
    """``game.our_goalie`` when that robot is on the field, else None."""
    if game is None or game.our_goalie is None:
        return None
    return game.our_goalie if world.our_robot(game.our_goalie) is not None else None


def _numbered(roles: Mapping[int, Tactic] | Sequence[Tactic]) -> list[tuple[int, Tactic]]:
    if isinstance(roles, Mapping):
        return sorted(((int(n), t) for n, t in roles.items()), key=lambda nt: nt[0])
    return [(i + 1, t) for i, t in enumerate(roles)]


def _tactic_name(t: Any) -> str:
    return str(getattr(t, "name", type(t).__name__))


class RoleAssigner:
    """Hands the play's roles to our robots each frame; remembers last frame's roles."""

    def __init__(self, params: RoleParams | None = None) -> None:
        self.params = params if params is not None else RoleParams()
        self.current: dict[int, int] = {}
        self.opportunist: int | None = None
        self._warned: set[str] = set()

    def reset(self) -> None:
        """Forget the last assignment (the next one is made afresh)."""
        self.current = {}
        self.opportunist = None

    # Costs ---------------------------------------------------------------------------------

    def _times(self, ctx: TacticContext, tactic: Any, robots: Sequence[RobotState]) -> np.ndarray:
        big = self.params.max_cost
        many = getattr(tactic, "estimated_times", None)
        try:
            if callable(many):
                out = np.asarray(many(ctx, robots), float).reshape(len(robots))
            else:
                out = np.array([float(tactic.estimated_time(ctx, r)) for r in robots], float)
        except Exception as e:  # noqa: BLE001 - a broken estimate must not stop the team
            name = _tactic_name(tactic)
            if name not in self._warned:
                self._warned.add(name)
                log.warning("estimated_time of %s failed (%s: %s)", name, type(e).__name__, e)
            return np.full(len(robots), big)
        bad = ~np.isfinite(out)
        if bad.any():
            name = _tactic_name(tactic)
            if name not in self._warned:
                self._warned.add(name)
                log.warning("estimated_time of %s is not finite; costing %g s", name, big)
            out[bad] = big
        return np.minimum(out, big)

    # The per-frame step --------------------------------------------------------------------

    def assign(
        self,
        ctx: TacticContext,
        roles: Mapping[int, Tactic] | Sequence[Tactic],
        *,
        active_role: int | None = 1,
        offense: bool = False,
        robots: Sequence[RobotState] | None = None,
        current: Mapping[int, int] | None = None,
        new_play: bool = False,
        opportunity: Tactic | None = None,
        exclude: Collection[int] = (),
    ) -> RoleAssignment:
        """Robot id per role number for this frame (the module docstring has the rules).

        ``roles``: role number -> tactic, or a sequence numbered from 1 (priority order);
        ``active_role``: the play's ball role (`PlayDecision.active_role`), None for none;
        ``offense``: the ``offense`` predicate (opportunism); ``robots``: our robots (default
        ``ctx.world.ours``); ``current``: the assignment to be sticky to (default: this
        assigner's last answer); ``new_play``: start afresh; ``opportunity``: the tactic whose
        time decides opportunism (default: the active role's); ``exclude``: robot ids to leave
        out (e.g. robots the team has taken off).
        """
        p = self.params
        world, game = ctx.world, ctx.game
        goalie = goalie_id(world, game)
        pool = list(world.ours if robots is None else robots)
        field_robots = sorted(
            (r for r in pool if r.robot_id != goalie and r.robot_id not in exclude),
            key=lambda r: r.robot_id,
        )
        ids = [r.robot_id for r in field_robots]
        index = {rid: i for i, rid in enumerate(ids)}
        numbered = _numbered(roles)
        numbers = [n for n, _ in numbered]
        col = {n: j for j, n in enumerate(numbers)}
        tactics = [t for _, t in numbered]
        cur = {} if new_play else dict(self.current if current is None else current)
        prev_opp = None if new_play else self.opportunist
        n, k = len(field_robots), len(numbers)

        raw = np.zeros((n, k))
        for j, t in enumerate(tactics):
            if n:
                raw[:, j] = self._times(ctx, t, field_robots)
        bias = np.zeros((n, k))
        for role, rid in cur.items():
            if role in col and rid in index:
                bias[index[rid], col[role]] = -p.hysteresis
        cost = raw + bias

        active = active_role if active_role in col else None
        fixed: dict[int, int] = {}  # role number -> robot index
        why: dict[int, str] = {}
        used: set[int] = set()

        def pin(role: int, i: int, reason: str) -> None:
            fixed[role] = i
            used.add(i)
            why[role] = reason

        # 2. BUSY pins, then the restart holds.
        for role, t in numbered:
            rid = cur.get(role)
            busy = getattr(t, "status", None) == TacticStatus.BUSY
            if busy and rid in index and index[rid] not in used:
                pin(role, index[rid], "busy: keeps its robot")
        hold = self._hold_mode(game) if p.hold_during_restarts and not new_play else None

        def hold_roles() -> None:
            for role in numbers:
                rid = cur.get(role)
                if role not in fixed and rid in index and index[rid] not in used:
                    pin(role, index[rid], f"held during {hold} restart")

        if hold == "their":
            hold_roles()

        # 3. The active role: opportunism, else the smallest biased time.
        opportunist = None
        opp_debug: dict[str, Any] = {}
        if active is not None and active not in fixed:
            ja = col[active]
            free = [i for i in range(n) if i not in used]
            if free and self._opportunism_on(game, offense):
                if opportunity is None:
                    t_opp = raw[:, ja]
                else:
                    t_opp = self._times(ctx, opportunity, field_robots)
                b = t_opp.copy()
                if prev_opp in index:
                    b[index[prev_opp]] -= p.opportunist_bias
                cands = [i for i in free if b[i] <= p.opportunism_time]
                opp_debug = {
                    "times": {ids[i]: round(float(t_opp[i]), 4) for i in free},
                    "previous": prev_opp,
                    "candidates": [ids[i] for i in cands],
                }
                if cands:
                    holder = cur.get(active)

                    def rank(i: int) -> tuple[float, int]:
                        h = p.hysteresis if ids[i] == holder else 0.0
                        return (float(b[i]) - h, ids[i])

                    i = min(cands, key=rank)
                    opportunist = ids[i]
                    pin(active, i, f"opportunism: can run it in {t_opp[i]:.2f} s")
                    opp_debug["winner"] = opportunist
            if active not in fixed and free:
                i = min(free, key=lambda i: (float(cost[i, ja]), ids[i]))
                pin(active, i, f"active: smallest time {cost[i, ja]:.2f} s")

        if hold == "ours":
            hold_roles()  # after the active role: its robot may come from another role

        # 4. The rest: minimum total time; the lowest-priority roles go unfilled.
        rest = [role for role in numbers if role not in fixed]
        free = [i for i in range(n) if i not in used]
        fill = rest[: len(free)]
        unfilled = tuple(rest[len(free) :])
        if fill and free:
            sub = cost[np.ix_(free, [col[r] for r in fill])]
            rows, cols = linear_sum_assignment(sub)
            for r_i, c_i in zip(rows, cols, strict=True):
                pin(fill[c_i], free[r_i], "min total time")
        assignment = {role: ids[fixed[role]] for role in numbers if role in fixed}
        unassigned = tuple(ids[i] for i in range(n) if i not in used)
        for role in unfilled:
            why[role] = "unfilled: more roles than robots"

        self.current = dict(assignment)
        self.opportunist = opportunist
        total = float(sum(cost[fixed[r], col[r]] for r in fixed))
        debug: dict[str, Any] = {
            "goalie": goalie,
            "robots": ids,
            "roles": [{"role": r, "tactic": _tactic_name(t)} for r, t in numbered],
            "cost": np.round(raw, 4).tolist(),
            "bias": np.round(bias, 4).tolist(),
            "active_role": active,
            "assignment": dict(assignment),
            "why": {r: why[r] for r in numbers if r in why},
            "unfilled": list(unfilled),
            "unassigned": list(unassigned),
            "total_cost": round(total, 4),
            "hold": hold,
            "new_play": new_play,
        }
        if opp_debug:
            debug["opportunism"] = opp_debug
        return RoleAssignment(
            robots=assignment,
            goalie=goalie,
            active_role=active,
            active_robot=assignment.get(active) if active is not None else None,
            opportunist=opportunist,
            unfilled=unfilled,
            unassigned=unassigned,
            debug=debug,
        )

    def _opportunism_on(self, game: GameState | None, offense: bool) -> bool:
        p = self.params
        if p.opportunism_in_play_only and game is not None and game.phase is not Phase.RUNNING:
            return False
        return bool(offense) or p.opportunism_in_defense

    @staticmethod
    def _hold_mode(game: GameState | None) -> str | None:
        """Whose restart it is ("ours" / "their") before its ball is in play, else None."""
        if game is None or game.phase not in _RESTART_PHASES or game.ours is None:
            return None
        return "ours" if game.ours else "their"
