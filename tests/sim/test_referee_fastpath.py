"""The referee's shortcuts (skipped foul detectors, the reused foul context, the compiled
kick-off check) give exactly what the plain path gives."""

import numpy as np
import pytest

from smallsize.geom import FieldGeometry
from smallsize.sim import referee as referee_mod
from smallsize.sim.random_drive import random_command_pool
from smallsize.sim.simulator import Simulator
from smallsize.sim.truth import BLUE, YELLOW


class _Plain:
    """A detector wrapper: the referee no longer sees its default detectors and runs every
    check() every frame, each with a context of its own."""

    def __init__(self, det):
        self.det = det

    def check(self, truth, ctx):
        return self.det.check(truth, ctx)


@pytest.mark.parametrize("division,n,seed", [("B", 6, 11), ("A", 11, 12)])
def test_fast_path_matches_plain_detectors(division, n, seed):
    field = FieldGeometry.division_b() if division == "B" else FieldGeometry.division_a()
    fast = Simulator(field, blue=n, yellow=n, seed=seed, realism="realistic")
    plain = Simulator(field, blue=n, yellow=n, seed=seed, realism="realistic")
    plain.referee._detectors = [_Plain(d) for d in plain.referee._detectors]
    pool = random_command_pool(np.random.default_rng(seed), n, 30, max_kick=7.0)
    kinds = set()
    for k in range(2400):
        cmds = pool[(k // 20) % len(pool)]
        a, b = fast.step(cmds), plain.step(cmds)
        assert a.referee.SerializeToString() == b.referee.SerializeToString(), k
        assert [e.SerializeToString() for e in a.events] == [
            e.SerializeToString() for e in b.events
        ], k
        assert np.array_equal(a.truth.ball_pos, b.truth.ball_pos), k
        kinds.update(e.type for e in a.events)
    assert fast.referee.internal_errors == plain.referee.internal_errors == 0
    assert len(kinds) >= 4  # fouls happened: the comparison judged something


def test_compiled_kickoff_check_matches_numpy():
    sim = Simulator(FieldGeometry.division_b(), blue=6, yellow=6, seed=3)
    ref = sim.referee
    rng = np.random.default_rng(5)
    truth = sim.truth()
    r = sim.field.center_circle_radius
    for command in (
        referee_mod.Ref.PREPARE_KICKOFF_YELLOW,
        referee_mod.Ref.PREPARE_KICKOFF_BLUE,
    ):
        ref._command = command
        for blue_positive in (False, True):
            ref._blue_positive = blue_positive
            for trial in range(400):
                pos = rng.uniform(-1.5, 1.5, truth.robot_pos.shape)
                if trial % 3 == 0:  # some exactly on the centre circle
                    ang = rng.uniform(0, 2 * np.pi, len(pos))
                    pos = np.stack([r * np.cos(ang), r * np.sin(ang)], axis=1)
                if trial % 2:  # most in their own half: the circle test decides
                    sign = np.where(
                        truth.robot_team == BLUE,
                        ref.own_goal_sign(BLUE),
                        ref.own_goal_sign(YELLOW),
                    )
                    pos[:, 0] = np.where(
                        (truth.robot_team == referee_mod._command_team(command)) | (trial % 4 == 1),
                        pos[:, 0],
                        sign * np.abs(pos[:, 0]) + sign * 0.2,
                    )
                present = rng.random(len(pos)) < 0.9
                t = type(truth).__new__(type(truth))
                t.__dict__.update(truth.__dict__, robot_pos=pos, robot_present=present)
                assert ref._kickoff_ready(t) == ref._kickoff_ready_exact(t)


def test_compiled_min_distances_match_numpy():
    sim = Simulator(FieldGeometry.division_a(), blue=5, yellow=4, seed=4)
    truth = sim.truth()
    rng = np.random.default_rng(9)
    for trial in range(300):
        pos = rng.normal(0, 3, truth.robot_pos.shape)
        present = rng.random(len(pos)) < (0.2 if trial % 5 == 0 else 0.9)
        t = type(truth).__new__(type(truth))
        t.__dict__.update(truth.__dict__, robot_pos=pos, robot_present=present)
        p = (float(rng.normal(0, 3)), float(rng.normal(0, 3)))
        got = referee_mod._min_distances(pos, truth.robot_team, present, p[0], p[1], YELLOW, BLUE)
        want = (
            referee_mod._min_robot_distance(t, p, YELLOW),
            referee_mod._min_robot_distance(t, p, BLUE),
            referee_mod._min_robot_distance(t, p),
        )
        assert np.array_equal(np.array(got).view(np.int64), np.array(want).view(np.int64))
