"""Team.step cost, and the wall time of the default match.

    python bench/team.py [--frames N] [--no-match]
    smallsize bench team

step_ms_*: one Team.step (perception of the frame's packets through navigation) against the
wall opponent in the embedded simulator with the realistic preset, one core; the simulator and
the opponent are not timed. Targets: p99 <= 5 ms in Division B (6 v 6), <= 10 ms in A (11 v 11).
match_wall_s: the default `smallsize match` (Division B, wall, 2 x 300 s); target < 180 s. It
runs as `smallsize match` does: the scripted opponent in its own process where a second core is
free (match_cores says how many the match used), our team in this one.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import _common
import numpy as np

from smallsize.geom import FieldGeometry
from smallsize.sim.match import MatchConfig, run_match
from smallsize.sim.opponent_process import processes_worth_it
from smallsize.sim.opponents import make_opponent
from smallsize.sim.simulator import Simulator
from smallsize.sim.truth import BLUE, YELLOW
from smallsize.team import Team


def step_times(field: FieldGeometry, n: int, frames: int, seed: int = 1) -> np.ndarray:
    sim = Simulator(field, blue=n, yellow=n, seed=seed, realism="realistic")
    team = Team(BLUE, field, seed=seed)
    opponent = make_opponent("wall", YELLOW, field, seed=seed + 1)
    commands: dict = {}
    times = []
    for k in range(frames):
        out = sim.step(commands)
        start = time.perf_counter()
        ours = team.step(out.vision, out.referee)
        if k >= 60:  # skip start-up (JIT, first plays)
            times.append(time.perf_counter() - start)
        commands = {BLUE: ours.commands, YELLOW: opponent.step(out.truth, out.referee)}
    return np.array(times) * 1e3


def main(argv: list[str]) -> dict[str, Any]:
    parser = argparse.ArgumentParser(prog="bench/team.py", description=__doc__)
    parser.add_argument("--frames", type=int, default=1800, help="frames per division")
    parser.add_argument("--no-match", action="store_true", help="skip the full match")
    args = parser.parse_args(argv)
    result: dict[str, Any] = {"bench": "team"}
    with _common.one_core() as cpu:
        b = step_times(FieldGeometry.division_b(), 6, args.frames)
        a = step_times(FieldGeometry.division_a(), 11, args.frames)
        result.update({
            "step_ms_p50_div_b": round(float(np.percentile(b, 50)), 3),
            "step_ms_p99_div_b": round(float(np.percentile(b, 99)), 3),
            "step_ms_p50_div_a": round(float(np.percentile(a, 50)), 3),
            "step_ms_p99_div_a": round(float(np.percentile(a, 99)), 3),
        })
        result["cpu"] = cpu
    if not args.no_match:  # unpinned: the opponent may take the second core, as in a match
        match = run_match(MatchConfig())
        result["match_wall_s"] = round(match.wall_seconds, 1)
        result["match_sim_s"] = round(match.sim_seconds, 1)
        result["match_score"] = match.summary["score"]
        result["match_cores"] = 2 if processes_worth_it() else 1
    result["targets"] = {"step_ms_p99_div_b": 5, "step_ms_p99_div_a": 10, "match_wall_s": 180}
    return result


if __name__ == "__main__":
    _common.run(main)
