"""The passing scenarios of bench/passing.py: the machinery (our robots see vision through
perception, the keeper sees the truth late) and a few seeded runs of its cells. Rates are the
bench's business (`smallsize bench passing`); these only check single runs."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from smallsize.sim.truth import BLUE, YELLOW

BENCH = Path(__file__).resolve().parents[2] / "bench" / "passing.py"
MAX_BALL = 6.5  # m/s, the rule


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("passing_bench", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_team_sees_the_vision_late_and_noisy_and_the_keeper_sees_the_truth_late(bench):
    scene = bench.Scene(seed=4, blue=1, yellow=1, keeper=True)
    scene.place(BLUE, 0, (1.0, 0.5), 0.0)
    scene.place(YELLOW, 0, (4.4, 0.0), math.pi)
    scene.ball((2.0, -0.5))
    first = scene.runner.step()
    assert scene.runner.world.ours == ()  # nothing seen before the first vision packet
    for _ in range(bench.WARM_UP):
        out = scene.runner.step()
    world = scene.runner.world
    # The newest camera frame is 3 frames (45 ms of latency) or more old; the world is
    # predicted forward from it to when the commands act, as a team's world is.
    assert world.t_capture <= out.truth.t - 3 * scene.sim.frame_dt + 1e-9
    assert world.t > world.t_capture
    ours = world.our_robot(0)
    assert ours is not None and len(world.theirs) == 1
    err = float(np.hypot(*(ours.pos - np.array([1.0, 0.5]))))
    assert 0.0 < err < 0.02  # measured with vision noise, not copied from the truth
    # The keeper (our Goalie tactic, in the scripted opponent) came off its line toward the
    # ball in those frames.
    keeper = out.truth.robot_pos[out.truth.robot_index(YELLOW, 0)]
    assert keeper[0] < 4.4 - 0.02 or abs(keeper[1]) > 0.02
    assert first.truth.t < out.truth.t


def test_a_3_m_s_pass_at_60_deg_is_redirected_into_the_open_goal_in_one_touch(bench):
    goals = 0
    for seed in range(2):
        r = bench.one_touch_trial(seed, 3.0, 60.0, keeper=False)
        assert r.max_ball_speed <= MAX_BALL
        passer = [t for t in r.touches if t[:2] == (BLUE, 0)]
        assert any("kick" in t[2] for t in passer)  # the pass was kicked by the passer
        mine = [t for t in r.touches if t[:2] == (BLUE, 1)]
        if r.goal:
            # One touch of the receiver: contact and kick, never the dribbler.
            assert len(mine) == 1 and "kick" in mine[0][2] and "dribble" not in mine[0][2]
            assert r.why.startswith("done")
        goals += r.goal
    assert goals >= 1


def test_at_120_deg_the_receiver_takes_the_ball_and_turns_to_shoot(bench):
    r = bench.one_touch_trial(0, 3.0, 120.0, keeper=False)
    assert "turn" in r.why or "received" in r.why
    mine = [t for t in r.touches if t[:2] == (BLUE, 1)]
    assert any("dribble" in t[2] for t in mine)  # received first, not redirected


def test_a_chip_pass_goes_over_the_robot_in_the_lane_and_is_controlled(bench):
    r = bench.chip_trial(0)
    assert any("chip" in t[2] for t in r.touches if t[:2] == (BLUE, 0))
    assert not any(t[0] == YELLOW for t in r.touches)  # over the blocker, not through it
    assert r.success and r.why.startswith("controlled")


def test_the_shot_comparison_runs_both_rules_on_the_same_seeded_scene(bench):
    delta = bench.shoot_trial(3, "delta")
    fixed = bench.shoot_trial(3, "fixed")
    for r in (delta, fixed):
        assert r.t_shot is not None and 0.0 < r.t_shot < 5.0  # the kick's time is measured
        assert r.max_ball_speed <= MAX_BALL


def test_the_bench_prints_a_rate_and_n_per_cell(bench):
    out = bench.main(["--runs", "1", "--only", "chip_pass"])
    cell = out["cells"]["chip_pass.blocked"]
    assert cell["n"] == 1 and cell["rate"] in (0.0, 1.0) and cell["target"] == 0.7
