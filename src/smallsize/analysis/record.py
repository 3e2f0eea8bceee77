"""What happened in a match, from the simulator's exact state and the referee's events.

`MatchRecorder.add(truth, referee, events)` once per frame; `summary()` at the end gives the
score, goals by situation and kind (as the seed paper's Fig. 10: offense shot, defense shot,
interception, corner kick, free kick, penalty kick x flat direct, flat pass, chip pass), passes
tried and completed, possession and fouls by type per team.

Definitions (vision frame, teams by colour):
- A *kick* is a KICK or CHIP touch. The kick that scored is the last kick before the goal.
- *Kind*: "chip pass" / "flat pass" when the scorer's possession began by receiving a teammate's
  chip / flat kick (the teammate's kick was the touch right before the scorer's), else "flat
  direct" (a chip straight into the goal counts as direct).
- *Situation*: how the scoring team's possession began. A restart of that team: "penalty
  kick", "corner kick" (a free kick within 1.5 m of the opponent goal line and 1.5 m of a touch
  line), "free kick" (any other free kick); in open play "interception" when its first touch
  took a ball the opponent had kicked, "defense shot" when it began in its own half, and
  "offense shot" otherwise. Kick-offs count as "offense shot".
- A *pass* is one of a team's kicks that is not aimed at the opponent goal; it is completed when
  the next robot to touch the ball is a teammate. Passes are also counted by kind (chip: a
  CHIP touch) and by moment (restart: the kick that takes the team's free kick or penalty).
- *Possession*: the share of in-play time each team touched the ball last.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from smallsize.proto import ssl_gc_game_event_pb2 as ge_pb2
from smallsize.proto import ssl_gc_referee_message_pb2 as referee_pb2
from smallsize.sim.truth import BLUE, YELLOW, TouchKind

Cmd = referee_pb2.Referee.Command
SITUATIONS = (
    "offense shot",
    "defense shot",
    "interception",
    "corner kick",
    "free kick",
    "penalty kick",
)
KINDS = ("flat direct", "flat pass", "chip pass")
TEAM_NAMES = {YELLOW: "yellow", BLUE: "blue"}
_FREE_KICKS = {
    Cmd.DIRECT_FREE_YELLOW: YELLOW,
    Cmd.DIRECT_FREE_BLUE: BLUE,
    Cmd.INDIRECT_FREE_YELLOW: YELLOW,
    Cmd.INDIRECT_FREE_BLUE: BLUE,
}
_PENALTIES = {Cmd.PREPARE_PENALTY_YELLOW: YELLOW, Cmd.PREPARE_PENALTY_BLUE: BLUE}
# Events that are not offenses (or are consequences of counted ones: cards).
_NOT_FOULS = {
    "AIMLESS_KICK",  # a restart for the opponent (Division B), not counted as a foul
    "POSSIBLE_GOAL",
    "GOAL",
    "INVALID_GOAL",
    "PLACEMENT_SUCCEEDED",
    "PLACEMENT_FAILED",
    "BALL_LEFT_FIELD_TOUCH_LINE",
    "BALL_LEFT_FIELD_GOAL_LINE",
    "MULTIPLE_FOULS",
    "MULTIPLE_CARDS",
    "NO_PROGRESS_IN_GAME",
    "PENALTY_KICK_FAILED",
}
_PLAYING = {Cmd.NORMAL_START, Cmd.FORCE_START, *_FREE_KICKS}


@dataclass(frozen=True)
class Touch:
    team: int
    robot_id: int
    kind: TouchKind
    t: float
    pos: tuple[float, float]  # ball position
    vel: tuple[float, float]  # ball velocity after the touch


@dataclass
class Goal:
    team: int
    t: float
    situation: str
    kind: str
    scorer: int | None


@dataclass
class _Possession:
    team: int
    start: str  # situation class of how it began
    received_from: str | None = None  # "flat" / "chip" when it began with a teammate's pass


@dataclass
class MatchRecorder:
    """Accumulates one match. The field gives goal positions (vision frame)."""

    half_length: float
    half_width: float
    goal_width: float
    touches: list[Touch] = field(default_factory=list)
    goals: list[Goal] = field(default_factory=list)
    fouls: dict[int, Counter] = field(default_factory=lambda: {YELLOW: Counter(), BLUE: Counter()})
    passes: dict[int, Counter] = field(default_factory=lambda: {YELLOW: Counter(), BLUE: Counter()})
    possession_time: dict[int, float] = field(default_factory=lambda: {YELLOW: 0.0, BLUE: 0.0})
    score: dict[int, int] = field(default_factory=lambda: {YELLOW: 0, BLUE: 0})
    frames: int = 0
    _restart: tuple[str, int, tuple[float, float]] | None = None
    _possession: _Possession | None = None
    _last_t: float | None = None
    _open_pass: Touch | None = None
    _open_pass_keys: tuple[str, ...] = ()  # the extra counters the open pass counts in
    _blue_positive: bool = False

    def add(self, truth, referee, events=()) -> None:
        self.frames += 1
        t = truth.t
        dt = 0.0 if self._last_t is None else t - self._last_t
        self._last_t = t
        if referee is not None:
            self._blue_positive = bool(referee.blue_team_on_positive_half)
            self._note_command(referee, truth)
            if referee.command in _PLAYING and self.touches:
                self.possession_time[self.touches[-1].team] += dt
        ball_pos = (float(truth.ball_pos[0]), float(truth.ball_pos[1]))
        ball_vel = (float(truth.ball_vel[0]), float(truth.ball_vel[1]))
        for touch in sorted(truth.touches, key=lambda tc: tc.kind is TouchKind.CONTACT):
            self._touch(Touch(touch.team, touch.robot_id, touch.kind, t, ball_pos, ball_vel))
        for event in events:
            self._event(event, t)

    # --- touches and possession ---------------------------------------------------------
    def _attacks_positive(self, team: int) -> bool:
        """Whether `team` attacks the goal at +x (blue on the positive half attacks -x)."""
        return (team == BLUE) != self._blue_positive

    def _touch(self, touch: Touch) -> None:
        last = self.touches[-1] if self.touches else None
        if (
            last is not None
            and last.team == touch.team
            and last.robot_id == touch.robot_id
            and touch.kind in (TouchKind.CONTACT, TouchKind.DRIBBLE)
            and last.kind in (TouchKind.CONTACT, TouchKind.DRIBBLE)
        ):
            return  # the same robot still on the ball
        self.touches.append(touch)
        if self._open_pass is not None and not (
            touch.team == self._open_pass.team and touch.robot_id == self._open_pass.robot_id
        ):
            passer = self._open_pass
            if touch.team == passer.team:
                self.passes[passer.team]["completed"] += 1
                for key in self._open_pass_keys:
                    self.passes[passer.team][f"{key}_completed"] += 1
            self._open_pass = None
        kicked = touch.kind in (TouchKind.KICK, TouchKind.CHIP)
        if kicked and not self._aimed_at_goal(touch):
            keys = ("chip",) if touch.kind is TouchKind.CHIP else ()
            if self._restart is not None and self._restart[1] == touch.team:
                keys += ("restart",)  # the restart's kick (its possession has not begun)
            self.passes[touch.team]["tried"] += 1
            for key in keys:
                self.passes[touch.team][f"{key}_tried"] += 1
            self._open_pass, self._open_pass_keys = touch, keys
        if self._possession is None or self._possession.team != touch.team:
            self._possession = _Possession(touch.team, self._situation_of_new(touch, last))
        elif (
            last is not None
            and last.robot_id != touch.robot_id
            and last.team == touch.team
            and last.kind in (TouchKind.KICK, TouchKind.CHIP)
        ):
            self._possession.received_from = "chip" if last.kind is TouchKind.CHIP else "flat"

    def _aimed_at_goal(self, touch: Touch) -> bool:
        vx, vy = touch.vel
        sign = 1.0 if self._attacks_positive(touch.team) else -1.0
        if vx * sign <= 0.1:
            return False
        x_goal = sign * self.half_length
        s = (x_goal - touch.pos[0]) / vx
        y = touch.pos[1] + vy * s
        return abs(y) <= self.goal_width / 2 + 0.2

    def _situation_of_new(self, touch: Touch, last: Touch | None) -> str:
        if self._restart is not None and self._restart[1] == touch.team:
            kind, _, spot = self._restart
            self._restart = None
            return kind
        self._restart = None
        if (
            last is not None
            and last.team != touch.team
            and last.kind in (TouchKind.KICK, TouchKind.CHIP)
        ):
            return "interception"
        own_half = touch.pos[0] < 0 if self._attacks_positive(touch.team) else touch.pos[0] > 0
        return "defense shot" if own_half else "offense shot"

    def _note_command(self, referee, truth) -> None:
        cmd = referee.command
        if cmd in _FREE_KICKS:
            team = _FREE_KICKS[cmd]
            x, y = float(truth.ball_pos[0]), float(truth.ball_pos[1])
            goal_x = self.half_length if self._attacks_positive(team) else -self.half_length
            corner = abs(goal_x - x) < 1.5 and self.half_width - abs(y) < 1.5
            if self._restart is None or self._restart[1] != team:
                self._restart = ("corner kick" if corner else "free kick", team, (x, y))
                self._possession = None
        elif cmd in _PENALTIES:
            self._restart = ("penalty kick", _PENALTIES[cmd], (0.0, 0.0))
            self._possession = None
        elif cmd in (Cmd.PREPARE_KICKOFF_YELLOW, Cmd.PREPARE_KICKOFF_BLUE):
            self._restart = None
            self._possession = None

    # --- referee events -----------------------------------------------------------------
    def _event(self, event, t: float) -> None:
        name = ge_pb2.GameEvent.Type.Name(event.type) if event.type else "UNKNOWN"
        kind = event.WhichOneof("event")
        if kind == "goal":
            team = event.goal.by_team
            self.score[team] = self.score.get(team, 0) + 1
            possession = (
                self._possession if self._possession and self._possession.team == team else None
            )
            situation = possession.start if possession else "offense shot"
            received = possession.received_from if possession else None
            goal_kind = {"chip": "chip pass", "flat": "flat pass"}.get(received, "flat direct")
            scorer = event.goal.kicking_bot if event.goal.HasField("kicking_bot") else None
            self.goals.append(Goal(team, t, situation, goal_kind, scorer))
            self._possession = None
            return
        by_team = None
        if kind is not None:
            sub = getattr(event, kind)
            if sub.DESCRIPTOR.fields_by_name.get("by_team") is not None and sub.HasField("by_team"):
                by_team = sub.by_team
        if by_team in (YELLOW, BLUE) and name not in _NOT_FOULS:
            self.fouls[by_team][name] += 1

    # --- output -------------------------------------------------------------------------
    def summary(self, names: dict[int, str] | None = None) -> dict:
        names = names or TEAM_NAMES
        table = {}
        for team in (BLUE, YELLOW):
            rows = {s: {k: 0 for k in KINDS} for s in SITUATIONS}
            for g in self.goals:
                if g.team == team:
                    rows[g.situation][g.kind] += 1
            table[names[team]] = rows
        total = sum(self.possession_time.values()) or 1.0
        return {
            "score": {
                names[BLUE]: self.score.get(BLUE, 0),
                names[YELLOW]: self.score.get(YELLOW, 0),
            },
            "goals": [
                {
                    "team": names[g.team],
                    "t": round(g.t, 2),
                    "situation": g.situation,
                    "kind": g.kind,
                    "scorer": g.scorer,
                }
                for g in self.goals
            ],
            "goals_by_situation": table,
            "passes": {
                names[tm]: {
                    k: c[k]
                    for k in (
                        "tried",
                        "completed",
                        "chip_tried",
                        "chip_completed",
                        "restart_tried",
                        "restart_completed",
                    )
                }
                for tm, c in self.passes.items()
            },
            "possession": {
                names[tm]: round(v / total, 3) for tm, v in self.possession_time.items()
            },
            "fouls": {names[tm]: dict(sorted(c.items())) for tm, c in self.fouls.items()},
            "fouls_total": {names[tm]: sum(c.values()) for tm, c in self.fouls.items()},
        }


def format_summary(summary: dict) -> str:
    """The summary as a readable table (the seed paper's Fig. 10 layout for the goals)."""
    lines = []
    score = summary["score"]
    lines.append("score: " + "  ".join(f"{k} {v}" for k, v in score.items()))
    for team, rows in summary["goals_by_situation"].items():
        lines.append(f"goals of {team}:")
        lines.append(f"  {'situation':<14}" + "".join(f"{k:>13}" for k in KINDS))
        for situation, kinds in rows.items():
            lines.append(f"  {situation:<14}" + "".join(f"{kinds[k]:>13}" for k in KINDS))
    for team, p in summary["passes"].items():
        rate = f" ({100 * p['completed'] / p['tried']:.0f} %)" if p["tried"] else ""
        lines.append(
            f"passes {team}: {p['completed']} of {p['tried']} completed{rate}"
            f" (chips {p.get('chip_completed', 0)} of {p.get('chip_tried', 0)},"
            f" at restarts {p.get('restart_completed', 0)} of {p.get('restart_tried', 0)})"
        )
    lines.append(
        "possession: " + "  ".join(f"{k} {100 * v:.0f} %" for k, v in summary["possession"].items())
    )
    for team, fouls in summary["fouls"].items():
        detail = ", ".join(f"{k.lower()} {v}" for k, v in fouls.items()) or "none"
        lines.append(f"fouls {team}: {summary['fouls_total'][team]} ({detail})")
    return "\n".join(lines)
