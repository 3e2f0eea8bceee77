"""Play selection with adaptive weights (CMDragons PlayBook/PlayExecutor, algorithms.md §1.1, §1.3).

Once per frame the team calls `PlaySelector.update`. The selector keeps the running play and
picks a new one when

- there is none,
- the caller signals that the game state changed (``state_changed=True``),
- the running play's active tactic reports Failed/Aborted (the play is aborted),
- one of its ``DONE`` lines holds (the play ends with that line's status), or
- it has run for its ``TIMEOUT`` seconds *of normal play* (time in STOP, HALT and restarts before
  the ball is in play does not count); it then ends Completed if it got through its last step,
  else Aborted.

A new play is drawn among the applicable ones (some ``APPLICABLE`` line holds, none of its
``DONE`` lines does, and the team has at least `Play.min_roles` field robots) at random in
proportion to its current weight (roulette wheel, with the `numpy.random.Generator` handed in).

Sequencing: when the active tactic reports Succeeded or Completed, every role moves to its next
tactic; after the last step the play is marked completed and keeps running. The active role at a
step is the lowest-numbered role whose tactic there is a ball-handling one (`Play.active_role`).

What counts as a game-state change is the caller's (the team's) decision; the intended contract:
signal it when the referee command changes, except (a) PREPARE_KICKOFF/PREPARE_PENALTY ->
NORMAL_START of the same restart, and (b) a restart -> normal play because its ball was kicked
(or its time ran out). Restart plays thus run on into open play, so a set play can finish its
pass and shot; they end by their own DONE lines or their (normal-play) TIMEOUT.

Credit (`credit`): an event goes to the *responsible* play. Only plays that ran during some
normal play can be responsible (a STOP or HALT play cannot have caused a goal). The current play
is responsible if it has run longer than ``responsible_min_runtime`` (2.0 s); otherwise the most
recent earlier play, if it ended less than ``responsible_max_runtime`` (2.0 s) of *normal-play
time* ago. Measuring that window in normal-play time means the seconds of STOP and ball
placement between a foul and the free-kick command do not count; with both windows at 2.0 s the
last play that saw normal play is responsible whenever the current one is not. A play that ran
less than ``credit_min_runtime`` (1.0 s) gets no credit. Goal for us -> Succeeded, goal against
-> Failed, penalty for us -> Succeeded, against -> Failed, free kick for us -> Completed, against
-> Aborted. With ``credit_play_outcomes`` a play's own end (DONE status, an aborted active
tactic, a timeout) is credited to it too, with the same minimum run time; a play ended by a
game-state change gets nothing from that.

Every decision comes with a debug dict (``PlayDecision.debug``): the running play, its step and
clocks, why the last play ended, and on a selection frame every play of the playbook with its
weight, whether and why it is applicable, its probability, the random draw and the choice.
"""

from __future__ import annotations

import logging
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import Any

import numpy as np

from smallsize.strategy.game_states import breaks_play
from smallsize.strategy.play import ORole, Play, PlayStatus, Predicate, Role, TacticCall
from smallsize.strategy.playbook import Playbook
from smallsize.strategy.playbook_lang import format_playbook, parse_playbook
from smallsize.strategy.weights import PlayWeights

__all__ = [
    "CREDIT_OUTCOME",
    "CreditEvent",
    "PlayDecision",
    "PlayRun",
    "PlaySelector",
    "SelectionParams",
    "TacticStatus",
]

log = logging.getLogger(__name__)

Evaluator = Callable[[str, tuple[float, ...]], bool]


class TacticStatus(StrEnum):
    """What a tactic reports each frame (CMDragons ``isDone``)."""

    IN_PROGRESS = "in_progress"
    SUCCEEDED = "succeeded"
    COMPLETED = "completed"
    FAILED = "failed"
    ABORTED = "aborted"
    BUSY = "busy"  # e.g. a kick under way; pins the robot to its role (role assignment)


class CreditEvent(StrEnum):
    """Referee events credited to the responsible play."""

    GOAL_FOR = "goal_for"
    GOAL_AGAINST = "goal_against"
    PENALTY_FOR = "penalty_for"
    PENALTY_AGAINST = "penalty_against"
    FREE_KICK_FOR = "free_kick_for"
    FREE_KICK_AGAINST = "free_kick_against"


CREDIT_OUTCOME = {
    CreditEvent.GOAL_FOR: PlayStatus.SUCCEEDED,
    CreditEvent.GOAL_AGAINST: PlayStatus.FAILED,
    CreditEvent.PENALTY_FOR: PlayStatus.SUCCEEDED,
    CreditEvent.PENALTY_AGAINST: PlayStatus.FAILED,
    CreditEvent.FREE_KICK_FOR: PlayStatus.COMPLETED,
    CreditEvent.FREE_KICK_AGAINST: PlayStatus.ABORTED,
}


@dataclass(frozen=True)
class SelectionParams:
    """Selection and credit parameters (names and values of CMDragons' strategy.cc)."""

    # s; the current play is responsible for an event once it has run this long
    responsible_min_runtime: float = 2.0
    # s of normal play; an earlier play is responsible if it ended less than this long ago
    responsible_max_runtime: float = 2.0
    # s; a play that ran less than this gets no credit at all
    credit_min_runtime: float = 1.0
    # PLAYBOOK_ADAPT_WEIGHTS: off keeps the priors (credit is still recorded in the debug)
    adapt_weights: bool = True
    # a play's own end (DONE status, aborted tactic, timeout) counts as its outcome
    credit_play_outcomes: bool = True
    # weight clamp, as multiples of the prior w0 (see smallsize.strategy.weights)
    min_weight_ratio: float = 4.0**-4
    max_weight_ratio: float = 4.0**4
    # ended plays remembered for credit (only the most recent few can ever qualify)
    history: int = 8


@dataclass
class PlayRun:
    """One run of a play: its clocks, step and ending. Owned and mutated by the selector."""

    play: Play
    started: float  # game time, s
    start_normal_clock: float  # the selector's normal-play clock at the start, s
    step: int = 0
    completed: bool = False  # got through its last step
    normal_time: float = 0.0  # s of normal play while running (the TIMEOUT clock)
    saw_normal_play: bool = False  # ran during some normal play (can be responsible)
    ended: float | None = None
    ended_normal_clock: float | None = None
    outcome: PlayStatus | None = None
    end_reason: str = ""
    why: dict = field(default_factory=dict)  # the selection that chose it (short form)

    def run_time(self, t: float) -> float:
        end = self.ended if self.ended is not None else t
        return end - self.started


@dataclass(frozen=True)
class PlayDecision:
    """The selector's answer for one frame."""

    play: Play | None
    step: int
    active_role: int | None  # the role whose tactic outcome the caller reports next frame
    new_play: bool  # a different run started this frame (new tactics for every role)
    step_changed: bool  # the running play moved to its next step (new tactics)
    roles: tuple[Role, ...]  # with fill-ins for n_field_robots (the play's roles when not given)
    oroles: tuple[ORole, ...]  # the play's and the playbook's, in resolution order
    debug: dict[str, Any]

    def tactic(self, role: int) -> TacticCall | None:
        """The tactic that role ``role`` runs at the current step (fill roles: their one)."""
        for r in self.roles:
            if r.number == role:
                return r.tactic(self.step)
        return None


class PlaySelector:
    """Chooses, sequences and ends plays; keeps and adapts the playbook's weights."""

    def __init__(
        self,
        playbook: Playbook,
        rng: np.random.Generator,
        params: SelectionParams | None = None,
    ) -> None:
        self.playbook = playbook
        self.rng = rng
        self.params = params if params is not None else SelectionParams()
        self.weights = PlayWeights(
            {e.play.name: e.weight for e in playbook.entries},
            min_ratio=self.params.min_weight_ratio,
            max_ratio=self.params.max_weight_ratio,
        )
        self.current: PlayRun | None = None
        self.history: deque[PlayRun] = deque(maxlen=max(1, self.params.history))
        self.normal_clock = 0.0  # s of normal play since the selector started
        self.credits: deque[dict] = deque(maxlen=32)  # recent credit decisions, for the debug
        self._last_t: float | None = None
        self._last_state: str | None = None
        self._pred_errors: dict[str, str] = {}

    # The per-frame step -------------------------------------------------------------------

    def update(
        self,
        t: float,
        evaluate: Evaluator,
        *,
        normal_play: bool | None = None,
        state_changed: bool = False,
        game_state: str | None = None,
        active_status: TacticStatus | str | None = None,
        active_step: int | None = None,
        n_field_robots: int | None = None,
    ) -> PlayDecision:
        """Advance to game time ``t`` and return the play to run.

        ``evaluate(name, args)`` answers world predicates (negation is applied here);
        ``normal_play`` says whether the ball is in play this frame (the TIMEOUT clock);
        ``game_state`` (a `GAME_STATE_PREDICATES` name, optional) lets the selector detect
        play-ending changes itself (`game_states.breaks_play`, added to ``state_changed``) and
        gives ``normal_play`` when that is left out;
        ``active_status`` is what the active role's tactic reported last frame, for step
        ``active_step`` when given (a report for another step is ignored); ``n_field_robots``
        is the number of robots that take roles (the goalie excluded).
        """
        if game_state is not None:
            state_changed = state_changed or breaks_play(self._last_state, game_state)
            self._last_state = game_state
            if normal_play is None:
                normal_play = game_state == "normal_play"
        if normal_play is None:
            raise ValueError("update() needs normal_play or game_state")
        dt = 0.0 if self._last_t is None else max(0.0, t - self._last_t)
        self._last_t = t
        if normal_play:
            self.normal_clock += dt
        cache: dict[tuple[str, tuple[float, ...]], bool] = {}
        self._pred_errors = {}

        def holds(p: Predicate) -> bool:
            key = (p.name, p.args)
            if key not in cache:
                try:
                    cache[key] = bool(evaluate(p.name, p.args))
                except Exception as e:  # a broken predicate must not stop the control loop
                    cache[key] = False
                    msg = f"{type(e).__name__}: {e}"
                    if p.name not in self._pred_errors:
                        log.warning(
                            "predicate %s%s failed (%s); taken as false", p.name, p.args or "", msg
                        )
                    self._pred_errors[p.name] = msg
            return cache[key] != p.negated

        run = self.current
        ended: dict[str, Any] | None = None
        step_changed = False
        if run is not None:
            if normal_play:
                run.normal_time += dt
                run.saw_normal_play = True
            outcome, reason = None, ""
            if state_changed:
                reason = "game state changed"
            else:
                status = TacticStatus(active_status) if active_status is not None else None
                if active_step is not None and active_step != run.step:
                    status = None
                if status in (TacticStatus.SUCCEEDED, TacticStatus.COMPLETED):
                    if run.step + 1 < run.play.n_steps:
                        run.step += 1
                        step_changed = True
                    else:
                        run.completed = True
                elif status in (TacticStatus.FAILED, TacticStatus.ABORTED):
                    outcome, reason = PlayStatus.ABORTED, f"active tactic {status.value}"
                if not reason:
                    for rule in run.play.done:
                        if all(holds(p) for p in rule.conditions):
                            conds = " ".join(str(p) for p in rule.conditions)
                            outcome = rule.status
                            reason = f"DONE {rule.status.value} {conds} (line {rule.line})"
                            break
                if not reason and run.normal_time > run.play.timeout:
                    outcome = PlayStatus.COMPLETED if run.completed else PlayStatus.ABORTED
                    reason = f"TIMEOUT {run.play.timeout:g} s of normal play"
            if reason:
                ended = self._end(run, t, outcome, reason)
                step_changed = False

        selection = None
        if self.current is None:
            why = "no play" if ended is None else ended["reason"]
            selection = self._select(t, holds, why, n_field_robots)
        run = self.current
        debug: dict[str, Any] = {"t": t, "normal_clock": self.normal_clock}
        if run is not None:
            debug.update(
                play=run.play.name,
                file=f"{run.play.file}:{run.play.line}",
                step=run.step,
                n_steps=run.play.n_steps,
                completed=run.completed,
                run_time=run.run_time(t),
                normal_time=run.normal_time,
                timeout=run.play.timeout,
                why=run.why,
            )
        else:
            debug["play"] = None
        if ended is not None:
            debug["ended"] = ended
        if selection is not None:
            debug["selection"] = selection
        if self._pred_errors:
            debug["predicate_errors"] = dict(self._pred_errors)
        if run is None:
            return PlayDecision(None, 0, None, False, False, (), (), debug)
        roles = (
            self.playbook.roles_for(run.play, n_field_robots)
            if n_field_robots is not None
            else run.play.roles
        )
        active = run.play.active_role(run.step)
        debug["active_role"] = active
        return PlayDecision(
            play=run.play,
            step=run.step,
            active_role=active,
            new_play=selection is not None,
            step_changed=step_changed,
            roles=roles,
            oroles=self.playbook.oroles_for(run.play),
            debug=debug,
        )

    def _end(self, run: PlayRun, t: float, outcome: PlayStatus | None, reason: str) -> dict:
        run.ended = t
        run.ended_normal_clock = self.normal_clock
        run.outcome = outcome
        run.end_reason = reason
        self.history.append(run)
        self.current = None
        info: dict[str, Any] = {
            "play": run.play.name,
            "reason": reason,
            "outcome": outcome.value if outcome is not None else None,
            "run_time": run.run_time(t),
        }
        if outcome is not None and self.params.credit_play_outcomes:
            info["credit"] = self._credit_run(run, outcome, t, f"own end: {reason}")
        return info

    # Selection -----------------------------------------------------------------------------

    def applicable(
        self,
        play: Play,
        holds: Callable[[Predicate], bool],
        n_field_robots: int | None = None,
    ) -> tuple[bool, str]:
        """Whether ``play`` may be chosen now, and why (which APPLICABLE line held)."""
        if n_field_robots is not None and n_field_robots < play.min_roles:
            return False, f"needs {play.min_roles} field robots, has {n_field_robots}"
        for alt in play.applicable:
            if all(holds(p) for p in alt):
                line = alt[0].line if alt else play.line
                for rule in play.done:  # it would end on its first frame
                    if all(holds(p) for p in rule.conditions):
                        return False, f"its DONE line {rule.line} already holds"
                return True, f"APPLICABLE {' '.join(str(p) for p in alt)} (line {line})"
        return False, "no APPLICABLE line holds"

    def _select(
        self,
        t: float,
        holds: Callable[[Predicate], bool],
        reason: str,
        n_field_robots: int | None,
    ) -> dict:
        rows = []
        names, weights = [], []
        for e in self.playbook.entries:
            ok, because = self.applicable(e.play, holds, n_field_robots)
            w = self.weights.weight(e.play.name)
            rows.append({"play": e.play.name, "weight": w, "applicable": ok, "because": because})
            if ok and w > 0:
                names.append(e.play.name)
                weights.append(w)
        total = float(sum(weights))
        info: dict[str, Any] = {"reason": reason, "candidates": rows, "total_weight": total}
        for row in rows:
            ok = row["applicable"] and row["weight"] > 0
            row["p"] = row["weight"] / total if ok and total > 0 else 0.0
        if not names:
            info.update(draw=None, chosen=None)
            log.debug("t=%.3f: no applicable play (%s)", t, reason)
            return info
        draw = float(self.rng.random()) * total
        acc = 0.0
        chosen = names[-1]
        for n, w in zip(names, weights, strict=True):
            acc += w
            if draw < acc:
                chosen = n
                break
        info.update(draw=draw, chosen=chosen)
        play = self.playbook.play(chosen)
        row = next(r for r in rows if r["play"] == chosen)
        self.current = PlayRun(
            play=play,
            started=t,
            start_normal_clock=self.normal_clock,
            why={
                "reason": reason,
                "because": row["because"],
                "weight": row["weight"],
                "p": row["p"],
                "draw": draw,
                "total_weight": total,
                "t": t,
            },
        )
        return info

    # Credit -------------------------------------------------------------------------------

    def responsible(self, t: float) -> PlayRun | None:
        """The play responsible for an event at game time ``t`` (module docstring), or None."""
        p = self.params
        run = self.current
        if run is not None and run.saw_normal_play and run.run_time(t) > p.responsible_min_runtime:
            return run
        for old in reversed(self.history):
            if not old.saw_normal_play:
                continue
            ago = self.normal_clock - (old.ended_normal_clock or 0.0)
            return old if ago < p.responsible_max_runtime else None
        return None

    def credit(self, event: CreditEvent | str, t: float) -> str | None:
        """Credit a referee event to the responsible play; returns its name, or None."""
        ev = CreditEvent(event)
        run = self.responsible(t)
        if run is None:
            self.credits.append(
                {"t": t, "event": ev.value, "play": None, "why": "no responsible play"}
            )
            return None
        info = self._credit_run(run, CREDIT_OUTCOME[ev], t, ev.value)
        return run.play.name if info["applied"] else None

    def _credit_run(self, run: PlayRun, status: PlayStatus, t: float, what: str) -> dict:
        ran = run.run_time(t)
        info: dict[str, Any] = {
            "t": t,
            "event": what,
            "play": run.play.name,
            "outcome": status.value,
            "run_time": ran,
        }
        if ran < self.params.credit_min_runtime:
            info.update(applied=False, why=f"ran {ran:.2f} s < {self.params.credit_min_runtime} s")
        elif not self.params.adapt_weights:
            info.update(applied=False, why="adaptation off")
        else:
            before = self.weights.weight(run.play.name)
            after = self.weights.apply(run.play.name, status)
            info.update(applied=True, weight_before=before, weight_after=after)
        self.credits.append(info)
        return info

    # Persistence --------------------------------------------------------------------------

    def save_weights(self, path: str | Path) -> None:
        """Write the learned weights: a playbook file for ``*.plb``, else JSON."""
        p = Path(path)
        if p.suffix == ".plb":
            p.write_text(format_playbook(self.playbook, self.weights.as_dict()), encoding="utf-8")
        else:
            self.weights.save(p)

    def load_weights(self, path: str | Path) -> None:
        """Read weights written by `save_weights` (either form) into this playbook's plays."""
        p = Path(path)
        if p.suffix != ".plb":
            self.weights.load(p)
            return
        plays = {e.play.name: e.play for e in self.playbook.entries}
        # Only the weight lines matter here; OROLE and FILL lines are blanked (keeping the line
        # numbers) so that they need not validate against this team's tactic registry.
        lines = [
            "" if ln.split()[:1] in (["OROLE"], ["FILL"]) else ln
            for ln in p.read_text(encoding="utf-8").splitlines()
        ]
        learned = parse_playbook("\n".join(lines), str(p), plays)
        for e in learned.entries:
            self.weights.set_weight(e.play.name, e.weight)
