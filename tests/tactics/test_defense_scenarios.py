"""Defence scenarios in the simulator: a marker on a moving opponent, a blocker with the goalie."""

from __future__ import annotations

import math

import numpy as np

from smallsize.geom import FieldGeometry
from smallsize.sim.scenario import TacticRunner, always, eventually
from smallsize.sim.simulator import Simulator
from smallsize.sim.truth import BLUE, YELLOW
from smallsize.tactics._geometry import segment_distances
from smallsize.tactics.base import Tactic
from smallsize.tactics.block import Block
from smallsize.tactics.goalie import Goalie
from smallsize.tactics.mark import Mark
from smallsize.world.command import RobotCommand
from smallsize.world.game_state import GameState, Phase

GOALIE = 0


def running(_k):
    return GameState(Phase.RUNNING, None, 2, 0, 1, True, None, None, None, GOALIE, None)


class WithORoles(Tactic):
    """The runner fills no OROLE table: this wrapper puts the play's in the context."""

    name = "with_oroles"

    def __init__(self, inner: Tactic, oroles: dict[int, int]) -> None:
        super().__init__()
        self.inner, self.oroles = inner, oroles

    def step(self, ctx, robot):
        ctx.orole_robots.update(self.oroles)
        return self.inner.step(ctx, robot)

    def target(self, ctx):
        ctx.orole_robots.update(self.oroles)
        return self.inner.target(ctx)


class RunnerSim:
    """Lets eventually/always step a TacticRunner."""

    def __init__(self, runner: TacticRunner) -> None:
        self.runner = runner
        self.frame_dt = runner.sim.frame_dt

    def step(self, _commands=None):
        return self.runner.step()


def _no_commands(_k):
    return None


def test_marker_stays_between_a_moving_opponent_and_the_ball():
    sim = Simulator(FieldGeometry.division_b(), blue=2, yellow=1, auto_referee=False)
    sim.teleport_robot(YELLOW, 0, (-1.5, -1.0), 0.0)
    sim.teleport_robot(BLUE, 1, (-3.0, 1.5), 0.0)
    sim.teleport_robot(BLUE, GOALIE, (-4.2, 0.0), 0.0)
    sim.teleport_ball((1.0, 0.5, 0.0215))

    def opponent(k):
        # Strafes across the field at ~1 m/s, turning back every 2 s.
        v = 1.0 if (k // 120) % 2 == 0 else -1.0
        return {YELLOW: [RobotCommand(0, forward=0.3 * v, left=v)]}

    marker = WithORoles(Mark(1, "ball"), {1: 0})
    runner = TacticRunner(sim, BLUE, {1: marker}, game=running, other_commands=opponent)
    run = RunnerSim(runner)

    def between(out) -> bool:
        t = out.truth
        o = t.robot_pos[t.robot_index(YELLOW, 0)]
        me = t.robot_pos[t.robot_index(BLUE, 1)]
        b = t.ball_pos[:2]
        s = (me - o) @ (b - o) / ((b - o) @ (b - o))
        # Within a robot radius and a ball radius of the line: its body blocks the pass.
        return segment_distances(me[None], o, b)[0] < 0.115 and 0.0 < s < 1.0

    eventually(run, _no_commands, between, 180, "marker reaches the pass line")
    while runner.frame < 180:  # through the opponent's first turn, while still closing in
        runner.step()
    # Two more turns of the opponent: the marker keeps the line all the time.
    always(run, _no_commands, between, 300, "marker between opponent and ball")


def test_goalie_and_blocker_together_save_shots_from_the_edge_of_the_area():
    f = FieldGeometry.division_b()
    saves = 0
    shots = [(-2.6, 1.2, 1.0), (-2.4, -0.8, -1.0), (-2.2, 0.0, 1.0), (-2.6, -1.6, 1.0)]
    for bx, by, corner in shots:
        sim = Simulator(f, blue=2, yellow=1, auto_referee=False)
        sim.teleport_robot(YELLOW, 0, (2.0, 2.5), math.pi)
        sim.teleport_robot(BLUE, GOALIE, (-4.2, 0.0), 0.0)
        sim.teleport_robot(BLUE, 1, (-3.0, 0.0), 0.0)
        sim.teleport_ball((bx, by, 0.0215))
        runner = TacticRunner(sim, BLUE, {GOALIE: Goalie(), 1: Block()}, game=running)
        for _ in range(60):
            runner.step()
        aim = np.array([-f.half_length, corner * (f.goal_width / 2 - 0.05)])
        d = aim - np.array([bx, by])
        sim.kick_ball(5.5, math.atan2(d[1], d[0]))
        goal = False
        for _ in range(120):
            b = runner.step().truth.ball_pos
            if b[0] < -f.half_length - f.ball_radius and abs(b[1]) < f.goal_width / 2:
                goal = True
                break
        saves += not goal
    assert saves == len(shots)
