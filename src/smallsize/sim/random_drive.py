"""Random drive and kick commands for both teams: the load of the simulator benchmark and of the
tests that compare two ways of running the same frames."""

from __future__ import annotations

import numpy as np

from smallsize.sim.truth import BLUE, YELLOW
from smallsize.world.command import RobotCommand


def random_command_pool(
    rng: np.random.Generator, n: int, count: int, max_kick: float = 6.0
) -> list[dict]:
    """`count` command sets for robots 0..n-1 of each team: drive, turn, dribble, and arm the
    kicker now and then (flat or a 45 deg chip, 2..max_kick m/s)."""
    return [
        {
            team: [
                RobotCommand(
                    i,
                    forward=float(rng.uniform(-2, 2)),
                    left=float(rng.uniform(-2, 2)),
                    angular=float(rng.uniform(-4, 4)),
                    kick_speed=float(rng.uniform(2, max_kick)) if rng.random() < 0.3 else 0.0,
                    kick_angle_deg=45.0 if rng.random() < 0.2 else 0.0,
                    dribbler_rpm=3000.0 if rng.random() < 0.5 else 0.0,
                )
                for i in range(n)
            ]
            for team in (BLUE, YELLOW)
        }
        for _ in range(count)
    ]
