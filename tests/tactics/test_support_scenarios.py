"""Restart positioning and support in the simulator (ground truth through the real navigation)."""

from __future__ import annotations

import math

import numpy as np

from smallsize.geom import FieldGeometry
from smallsize.navigation import rules as rules_module
from smallsize.navigation.rules import NavigationRules
from smallsize.sim.scenario import TacticRunner, always, eventually
from smallsize.sim.simulator import Simulator
from smallsize.sim.truth import BLUE, YELLOW
from smallsize.strategy.play import Frame, Point, Region
from smallsize.tactics.base import Tactic
from smallsize.tactics.block import Block
from smallsize.tactics.defend_point import DefendPoint
from smallsize.tactics.goalie import Goalie
from smallsize.tactics.mark import Mark
from smallsize.tactics.position_for_pass import PositionForPass
from smallsize.tactics.position_for_start import PositionForStart
from smallsize.world.game_state import GameState, Phase

GOALIE = 0
R = 0.09


def state(phase, ours=None):
    def game(_k):
        return GameState(
            phase, ours, 2, 0, 1, phase is Phase.RUNNING, None, None, None, GOALIE, None
        )

    return game


class RunnerSim:
    def __init__(self, runner: TacticRunner) -> None:
        self.runner = runner
        self.frame_dt = runner.sim.frame_dt

    def step(self, _commands=None):
        return self.runner.step()


def _no_commands(_k):
    return None


class WithORoles(Tactic):
    name = "with_oroles"

    def __init__(self, inner: Tactic, oroles: dict[int, int]) -> None:
        super().__init__()
        self.inner, self.oroles = inner, oroles

    def step(self, ctx, robot):
        ctx.orole_robots.update(self.oroles)
        return self.inner.step(ctx, robot)

    def target(self, ctx):
        return self.inner.target(ctx)


def _blue(out, rid):
    return out.truth.robot_pos[out.truth.robot_index(BLUE, rid)]


def test_their_kickoff_positions_end_in_our_half_outside_the_circle():
    sim = Simulator(FieldGeometry.division_b(), blue=5, yellow=1, auto_referee=False)
    # Our robots start scattered, some in their half and in the centre circle.
    starts = {1: (1.5, 1.0), 2: (0.2, -0.1), 3: (2.5, -2.0), 4: (-1.0, 2.5)}
    targets = {
        1: Point(-0.15, 0.45, Frame.FIELD),
        2: Point(-0.15, -0.45, Frame.FIELD),
        3: Point(0.1, 0.0),
        4: Point(0.3, 0.8),
    }  # two of them illegal as written
    for rid, p in starts.items():
        sim.teleport_robot(BLUE, rid, p, 0.0)
    sim.teleport_robot(BLUE, GOALIE, (-4.2, 0.0), 0.0)
    sim.teleport_robot(YELLOW, 0, (0.6, 0.0), math.pi)
    sim.teleport_ball((0.0, 0.0, 0.0215))
    tactics = {rid: PositionForStart(t) for rid, t in targets.items()}
    tactics[GOALIE] = Goalie()
    run = RunnerSim(TacticRunner(sim, BLUE, tactics, game=state(Phase.KICKOFF_PREPARE, False)))

    def legal(out) -> bool:
        for rid in targets:
            p = _blue(out, rid)
            if p[0] > -R or math.hypot(*p) < 0.5 + R:
                return False
        return True

    eventually(run, _no_commands, legal, 360, "everyone in our half, outside the circle")
    always(run, _no_commands, legal, 60, "stays legal")


def test_stop_formation_keeps_half_a_metre_from_the_ball(monkeypatch):
    # TacticRunner always navigates with NavigationRules() (running play). The paths are
    # navigation's part of STOP, so give it the STOP rules the team would: the runner looks the
    # class up at each step.
    stop_rules = NavigationRules.stop()
    monkeypatch.setattr(rules_module, "NavigationRules", lambda: stop_rules)
    sim = Simulator(FieldGeometry.division_b(), blue=6, yellow=2, auto_referee=False)
    ball = np.array([-1.0, 0.8])
    sim.teleport_ball((*ball, 0.0215))
    for rid, p in {
        1: (-1.2, 0.6),
        2: (-0.7, 1.0),
        3: (-1.3, 1.1),
        4: (0.5, 0.0),
        5: (-2.0, -1.0),
    }.items():
        sim.teleport_robot(BLUE, rid, p, 0.0)  # several start inside the 0.5 m circle
    sim.teleport_robot(BLUE, GOALIE, (-4.2, 0.0), 0.0)
    sim.teleport_robot(YELLOW, 0, (-0.8, 0.5), math.pi)
    sim.teleport_robot(YELLOW, 1, (-2.5, -0.5), math.pi)
    tactics = {
        GOALIE: Goalie(),
        1: DefendPoint(Point(0.0, 0.0, Frame.BALL), 0.65, 0.9),
        2: Block(),
        3: WithORoles(Mark(1, "shot"), {1: 0}),
        4: PositionForPass(Region("rect", (0.0, -0.9, 0.6, 0.9), Frame.FIELD)),
        5: WithORoles(Mark(1, "shot"), {1: 1}),
    }
    run = RunnerSim(TacticRunner(sim, BLUE, tactics, game=state(Phase.STOP)))

    runner = run.runner

    def clear_of_ball(out) -> bool:
        b = out.truth.ball_pos[:2]
        targets_ok = all(
            np.linalg.norm(np.array(it.pos) - b) >= 0.5 + R for it in runner.intents.values()
        )
        return targets_ok and all(np.linalg.norm(_blue(out, rid) - b) >= 0.5 + R for rid in tactics)

    eventually(run, _no_commands, clear_of_ball, 180, "everyone 0.5 m from the ball")
    always(run, _no_commands, clear_of_ball, 120, "keeps the distance")
