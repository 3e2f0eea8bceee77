"""Conditions for scenario tests over the simulator: `eventually(...)` and `always(...)`.

    eventually(sim, commands, lambda out: out.truth.ball_pos[0] > 6.0, frames=180)
    always(sim, commands, lambda out: speed(out) <= 1.5, frames=300, what="STOP speed")

`commands(k)` gives the commands for frame k (a mapping team -> RobotCommand list, or None).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from smallsize.sim.simulator import Simulator, StepResult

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
