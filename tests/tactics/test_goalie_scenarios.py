"""Goalie scenarios in the simulator (ground truth through the real navigation)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from smallsize.geom import FieldGeometry
from smallsize.sim.scenario import TacticRunner, always, eventually
from smallsize.sim.simulator import Simulator
from smallsize.sim.truth import BLUE, YELLOW
from smallsize.tactics.goalie import Goalie, GoalieState
from smallsize.world.game_state import GameState, Phase

GOALIE = 0


def running(_k):
    return GameState(Phase.RUNNING, None, 2, 0, 1, True, None, None, None, GOALIE, None)


def _sim(field=None):
    sim = Simulator(field or FieldGeometry.division_b(), blue=1, yellow=1, auto_referee=False)
    return sim, sim.field


def _in_goal(truth, f) -> bool:
    b = truth.ball_pos
    return b[0] < -f.half_length - f.ball_radius and abs(b[1]) < f.goal_width / 2


def _shoot(angle_deg: float, corner: float, speed: float = 4.0, dist: float = 3.0, field=None):
    """A ball `dist` from our goal centre at `angle_deg`, kicked at `speed` at a goal corner
    once the goalie has settled; True when the ball stayed out of the goal for 2.5 s."""
    sim, f = _sim(field)
    hl = f.half_length
    sim.teleport_robot(YELLOW, 0, (hl - 1.0, f.half_width - 0.5), math.pi)
    sim.teleport_robot(BLUE, GOALIE, (-hl + 0.3, 0.0), 0.0)
    a = math.radians(angle_deg)
    ball = np.array([-hl + dist * math.cos(a), dist * math.sin(a)])
    sim.teleport_ball((*ball, f.ball_radius))
    goalie = Goalie()
    runner = TacticRunner(sim, BLUE, {GOALIE: goalie}, game=running)
    for _ in range(45):  # settle in the cover position
        runner.step()
    aim = np.array([-hl, corner * (f.goal_width / 2 - 0.05)])  # just inside the post
    d = aim - ball
    sim.kick_ball(speed, math.atan2(d[1], d[0]))
    saw_intercept = False
    for _ in range(150):
        out = runner.step()
        saw_intercept |= goalie.state is GoalieState.INTERCEPT
        if _in_goal(out.truth, f):
            return False
    assert saw_intercept
    return True


SHOTS = [(a, c) for a in (-60, -30, 0, 30, 60) for c in (-1.0, 1.0)]


def test_goalie_saves_4ms_corner_shots_from_3m():
    saves = [_shoot(a, c) for a, c in SHOTS]
    assert sum(saves) == len(SHOTS), [s for s, ok in zip(SHOTS, saves, strict=True) if not ok]


def test_the_same_shots_score_without_a_goalie():
    """The control: the shots of the save test are on target."""
    sim, f = _sim()
    hl = f.half_length
    sim.teleport_robot(BLUE, GOALIE, (-hl + 0.5, f.half_width - 0.3), 0.0)
    sim.teleport_robot(YELLOW, 0, (hl - 1.0, f.half_width - 0.5), math.pi)
    for a, c in SHOTS[::3]:
        ball = np.array([-hl + 3.0 * math.cos(math.radians(a)), 3.0 * math.sin(math.radians(a))])
        sim.teleport_ball((*ball, f.ball_radius))
        d = np.array([-hl, c * (f.goal_width / 2 - 0.05)]) - ball
        sim.kick_ball(4.0, math.atan2(d[1], d[0]))
        eventually(sim, _no_commands, lambda out: _in_goal(out.truth, f), 150, "goal")


def test_goalie_saves_in_division_a():
    f = FieldGeometry.division_a()
    assert all(_shoot(a, c, field=f) for a, c in [(0, 1.0), (40, -1.0), (-40, 1.0)])


@pytest.mark.parametrize("start,vel", [((-3.0, 0.3), (-0.8, 0.0)), ((-3.2, -0.7), (-0.6, -0.15))])
def test_goalie_clears_a_slow_ball_rolled_into_the_area(start, vel):
    sim, f = _sim()
    hl = f.half_length
    area = f.our_defense_area
    sim.teleport_robot(YELLOW, 0, (2.0, 2.0), math.pi)
    sim.teleport_robot(BLUE, GOALIE, (-hl + 0.3, 0.0), 0.0)
    sim.teleport_ball((*start, f.ball_radius), (*vel, 0.0))
    goalie = Goalie()
    run = _RunnerSim(TacticRunner(sim, BLUE, {GOALIE: goalie}, game=running))
    entered, out_of_area = [], []

    def watch(out) -> bool:
        """Record where ball and goalie are; fail the run on a goal."""
        g = out.truth.robot_pos[out.truth.robot_index(BLUE, GOALIE)]
        out_of_area.append(max(g[0] - area.x_max, abs(g[1]) - area.y_max))
        entered.append(bool(area.contains(out.truth.ball_pos[:2])))
        assert not _in_goal(out.truth, f)
        return True

    def cleared(out) -> bool:
        b, v = out.truth.ball_pos, out.truth.ball_vel
        return watch(out) and b[0] > area.x_max + 0.3 and v[0] > 1.0

    eventually(run, _no_commands, cleared, 300, "ball cleared upfield")
    assert any(entered), "the ball never reached the defense area"
    assert max(out_of_area) < 0.3, "the goalie left its area by more than a little"
    assert goalie.state is GoalieState.COVER
    always(run, _no_commands, lambda out: not _in_goal(out.truth, f), 60, "no goal after the clear")


class _RunnerSim:
    """Lets eventually/always step a TacticRunner (they call `.step(commands)`)."""

    def __init__(self, runner: TacticRunner) -> None:
        self.runner = runner
        self.frame_dt = runner.sim.frame_dt

    def step(self, _commands=None):
        return self.runner.step()


def _no_commands(_k):
    return None
