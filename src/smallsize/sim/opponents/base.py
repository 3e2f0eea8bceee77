"""Scripted baseline opponents that live inside the embedded simulator.

They are part of the simulator, like the scripted robots of other simulators: they read the
simulator's exact state (not vision) and the auto-referee's messages, so they cost little and
behave the same on every run. They see that state as late as a team sees its vision
(`perception_delay` frames): a goalie that reacted to a shot in the very frame it was kicked
would be faster than any real one. They obey the rules through the same game-state handling and
navigation (rule zones, STOP speed, defense areas) as the real team, and use its tactics.

- naive: one goalie; the robot nearest the ball chases it and shoots at the goal; the others
  spread over their half.
- wall: one goalie; defenders stand in a line in front of the defense area; one attacker
  chases the ball and shoots; the rest mark.
"""

from __future__ import annotations

import collections
import functools
import logging
import math

import numpy as np

from smallsize.navigation.game_rules import navigation_rules
from smallsize.navigation.navigator import Navigator
from smallsize.sim.scenario import world_from_truth
from smallsize.strategy import parse_play
from smallsize.strategy.play import TacticCall
from smallsize.tactics import registry
from smallsize.tactics.actuation import actuate, nav_target, step_tactic
from smallsize.tactics.base import Intent, TacticContext
from smallsize.world.command import RobotCommand
from smallsize.world.game_state import GameStateTracker, Phase

log = logging.getLogger(__name__)

OPPONENTS = ("naive", "wall")


@functools.cache
def _call(line: str) -> TacticCall:
    """A tactic line as a play file would write it, parsed and checked by the play language."""
    play = parse_play(
        f"PLAY opponent\nAPPLICABLE normal_play\nROLE 1\n  {line}\n", file="<opponent>"
    )
    return play.roles[0].tactics[0]


class ScriptedOpponent:
    """A baseline team. `step(truth, referee)` -> this frame's RobotCommands for its colour."""

    def __init__(
        self, kind: str, color: int, field, seed: int = 0, perception_delay: int = 0
    ) -> None:
        if kind not in OPPONENTS:
            raise ValueError(f"unknown opponent {kind!r}; choose from {', '.join(OPPONENTS)}")
        self.kind, self.color, self.field = kind, color, field
        self.tracker = GameStateTracker(color, "A" if field.field_length > 10 else "B")
        self.nav = Navigator(field, rng=np.random.default_rng(seed))
        self.shared: dict = {}
        self._tactics: dict[tuple[int, str], object] = {}
        self._attacker: int | None = None
        if perception_delay < 0:
            raise ValueError("perception_delay must be >= 0 frames")
        self._seen: collections.deque = collections.deque(maxlen=perception_delay + 1)

    def _tactic(self, robot_id: int, key: str, call: TacticCall):
        """One tactic object per robot and job, kept while the job stays the same."""
        k = (robot_id, key)
        if k not in self._tactics:
            self._tactics = {kk: v for kk, v in self._tactics.items() if kk[0] != robot_id}
            self._tactics[k] = registry.build(call)
        return self._tactics[k]

    def step(self, truth, referee) -> list[RobotCommand]:
        self._seen.append(truth)
        truth = self._seen[0]  # the state `perception_delay` frames ago
        positive = None
        if referee is not None and referee.HasField("blue_team_on_positive_half"):
            positive = referee.blue_team_on_positive_half == (self.color == 2)
        world = world_from_truth(truth, self.field, self.color, bool(positive))
        game = self.tracker.update(referee, world.ball.pos, world.t)
        ctx = TacticContext(
            world=world, game=game, t=world.t, shared=self.shared, goalie_id=game.our_goalie
        )
        robots = sorted(world.ours, key=lambda r: r.robot_id)
        if not robots:
            return []
        goalie = next((r for r in robots if r.robot_id == game.our_goalie), None)
        field_robots = [r for r in robots if r is not goalie]
        ball = world.ball.pos[:2]
        intents: dict[int, Intent] = {}
        if goalie is not None:
            keeper = self._tactic(goalie.robot_id, "goalie", _call("goalie"))
            intents[goalie.robot_id] = step_tactic(keeper, ctx, goalie)
        attacker = self._choose_attacker(field_robots, ball)
        hl, hw = self.field.half_length, self.field.half_width
        our_restart = game.ours is True and game.phase in (
            Phase.FREE_KICK,
            Phase.KICKOFF,
            Phase.PENALTY,
        )
        for k, robot in enumerate(field_robots):
            rid = robot.robot_id
            if robot is attacker and (game.phase is Phase.RUNNING or our_restart):
                tactic = self._tactic(rid, "shoot", _call("shoot"))
            elif (
                robot is attacker
                and game.phase in (Phase.KICKOFF_PREPARE, Phase.PENALTY_PREPARE)
                and game.ours
            ):
                tactic = self._tactic(rid, "kick", _call("position_for_kick"))
            elif self.kind == "wall" and k < 3:
                y = (k - 1) * 0.25
                x = -(hl - self.field.penalty_area_depth - 0.3)
                tactic = self._tactic(
                    rid, f"wall{k}", _call(f"defend_point {{{x:.2f} {y:.2f}}} 0 0.2")
                )
            else:
                # Spread over our half, a little toward the ball's side.
                row = k % 3
                x = -hl * (0.25 + 0.2 * (k % 2))
                y = (row - 1) * hw * 0.6 + 0.2 * np.sign(ball[1])
                tactic = self._tactic(
                    rid, f"spot{k}", _call(f"position_for_start {{{x:.2f} {y:.2f}}}")
                )
            intents[rid] = step_tactic(tactic, ctx, robot)
        kicker = attacker.robot_id if attacker is not None else None
        rules = navigation_rules(game, world, kicker)
        if game.phase is Phase.HALT:
            return [RobotCommand(rid) for rid in intents]
        targets = [
            nav_target(rid, it, goalie is not None and rid == goalie.robot_id)
            for rid, it in intents.items()
        ]
        try:
            out = self.nav.step(world, targets, rules, debug=False)
        except Exception:  # noqa: BLE001 - a scripted opponent must not stop the match
            log.exception("opponent navigation failed; its robots stop this frame")
            return [RobotCommand(t.robot_id) for t in targets]
        return actuate(out.commands, intents, game)

    def _choose_attacker(self, robots, ball):
        """The robot nearest the ball, kept unless another is clearly nearer (no flicker)."""
        if not robots:
            return None
        dist = {r.robot_id: math.hypot(*(r.pos - ball)) for r in robots}
        best = min(dist, key=dist.get)
        if self._attacker in dist and dist[self._attacker] < dist[best] + 0.3:
            best = self._attacker
        self._attacker = best
        return next(r for r in robots if r.robot_id == best)


def make_opponent(
    kind: str, color: int, field, seed: int = 0, perception_delay: int = 0
) -> ScriptedOpponent:
    return ScriptedOpponent(kind, color, field, seed, perception_delay)
