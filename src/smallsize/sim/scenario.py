"""Conditions for scenario tests over the simulator: `eventually(...)` and `always(...)`.

    eventually(sim, commands, lambda out: out.truth.ball_pos[0] > 6.0, frames=180)
    always(sim, commands, lambda out: speed(out) <= 1.5, frames=300, what="STOP speed")

`commands(k)` gives the commands for frame k (a mapping team -> RobotCommand list, or None).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import numpy as np

from smallsize.geom.angles import wrap_angle
from smallsize.sim.simulator import Simulator, StepResult
from smallsize.world.state import BallState, RobotState, WorldState

Commands = Callable[[int], Mapping | None]


class ScenarioFailure(AssertionError):
    """A scenario condition did not hold."""


def eventually(
    sim: Simulator,
    commands: Commands,
    cond: Callable[[StepResult], bool],
    frames: int,
    what: str = "condition",
) -> tuple[int, StepResult]:
    """Step until cond holds; return (frame index, result). Fails after `frames` frames."""
    for k in range(frames):
        out = sim.step(commands(k))
        if cond(out):
            return k, out
    raise ScenarioFailure(f"{what} not met within {frames} frames ({frames * sim.frame_dt:.2f} s)")


def always(
    sim: Simulator,
    commands: Commands,
    cond: Callable[[StepResult], bool],
    frames: int,
    what: str = "condition",
) -> list[StepResult]:
    """Step `frames` frames; fail at the first frame where cond is false. Returns the results."""
    outs = []
    for k in range(frames):
        out = sim.step(commands(k))
        if not cond(out):
            raise ScenarioFailure(f"{what} broken at frame {k} (t = {out.t:.3f} s)")
        outs.append(out)
    return outs


# --- running tactics directly on the simulator's ground truth (tactic scenario tests) ---------


def world_from_truth(
    truth, field, our_color: int, we_defend_positive_x: bool = False, ball_trajectory=None
) -> WorldState:
    """A perfect WorldState from the simulator's exact state, team-normalized for our_color.

    For tactic and navigation tests and the scripted opponents: our team runs on perception,
    never on ground truth.
    """
    flip = -1.0 if we_defend_positive_x else 1.0
    turn = math.pi if flip < 0 else 0.0
    robots: dict[bool, list] = {True: [], False: []}
    for i in np.flatnonzero(truth.robot_present):
        robots[bool(truth.robot_team[i] == our_color)].append(
            RobotState(
                robot_id=int(truth.robot_id[i]),
                pos=truth.robot_pos[i] * flip,
                heading=wrap_angle(float(truth.robot_heading[i]) + turn),
                vel=truth.robot_vel[i] * flip,
                omega=float(truth.robot_omega[i]),
                last_seen=truth.t,
            )
        )
    scale = np.array([flip, flip, 1.0])
    ball = BallState(
        pos=truth.ball_pos * scale,
        vel=truth.ball_vel * scale,
        chipped=bool(truth.ball_pos[2] > 0.03),
        last_seen=truth.t,
    )
    return WorldState(
        t=truth.t,
        field=field,
        ball=ball,
        ours=tuple(robots[True]),
        theirs=tuple(robots[False]),
        ball_trajectory=ball_trajectory,
    )


class TacticRunner:
    """Drives some of one team's robots with given tactics, through the real navigation.

        runner = TacticRunner(sim, BLUE, {0: Goalie(...), 1: Shoot(...)})
        out = runner.step()              # one frame: world -> tactics -> navigation -> sim
        runner.intents[1], runner.tactics[1].status

    The world is the simulator's exact state (no perception), or, with `perception` (a
    `perception.Perception` for our colour), what that tracker makes of the simulator's vision
    packets, as a team sees it; the game state is whatever `game` returns for the frame
    (default: running play, no referee).
    """

    def __init__(
        self,
        sim,
        our_color: int,
        tactics: dict,
        *,
        game=None,
        we_defend_positive_x: bool = False,
        other_commands=None,
        seed: int = 0,
        perception=None,
    ):
        import numpy as np

        from smallsize.navigation.navigator import Navigator

        self.sim, self.our_color, self.tactics = sim, our_color, tactics
        self.game = game
        self.we_defend_positive_x = we_defend_positive_x
        self.other_commands = other_commands or (lambda k: {})
        self.nav = Navigator(sim.field, rng=np.random.default_rng(seed))
        self.shared: dict = {}
        self.intents: dict = {}
        self.frame = 0
        self.world = None
        self.perception = perception
        self._packets: list = []  # vision packets of the last simulator step

    def _game_state(self):
        from smallsize.world.game_state import GameState, Phase

        if self.game is not None:
            return self.game(self.frame)
        return GameState(Phase.RUNNING, None, 2, 0, 1, True, None, None, None, None, None)

    def step(self):
        from smallsize.navigation.rules import NavigationRules
        from smallsize.tactics.actuation import actuate, nav_target
        from smallsize.tactics.base import TacticContext

        if self.perception is None:
            world = world_from_truth(
                self.sim.truth(), self.sim.field, self.our_color, self.we_defend_positive_x
            )
        else:
            self.perception.process_many(self._packets)
            world = self.perception.world()
        self.world = world
        game = self._game_state()
        ctx = TacticContext(
            world=world, game=game, t=world.t, shared=self.shared, goalie_id=game.our_goalie
        )
        targets, extras = [], {}
        for rid, tactic in self.tactics.items():
            robot = world.our_robot(rid)
            if robot is None:
                continue
            intent = tactic.step(ctx, robot)
            self.intents[rid] = intent
            targets.append(nav_target(rid, intent, rid == game.our_goalie))
            extras[rid] = intent
        out = self.nav.step(world, targets, NavigationRules())
        cmds = actuate(out.commands, extras, game)
        commands = dict(self.other_commands(self.frame))
        commands[self.our_color] = list(commands.get(self.our_color, [])) + cmds
        self.frame += 1
        out = self.sim.step(commands)
        if self.perception is not None:
            self.perception.record_commands(cmds)
            self._packets = out.vision
        return out
