"""The compiled pre-selections of the foul detectors keep every robot the exact tests accept."""

import math

import numpy as np
import pytest

from smallsize.sim import fouls
from smallsize.sim.placement import Box, point_segment_distance
from smallsize.sim.truth import BLUE, YELLOW, SimTruth


def _truth(rng, n):
    pos = rng.uniform(-1.0, 1.0, (n, 2))
    pos[: n // 4] = np.round(pos[: n // 4], 1)  # some exactly on limits and box edges
    return SimTruth(
        t=0.0,
        frame=0,
        ball_pos=np.zeros(3),
        ball_vel=np.zeros(3),
        robot_team=rng.choice([YELLOW, BLUE], n),
        robot_id=np.arange(n),
        robot_present=np.ones(n, bool),
        robot_pos=pos,
        robot_heading=np.zeros(n),
        robot_vel=np.zeros((n, 2)),
        robot_omega=np.zeros(n),
        robot_dribbling=np.zeros(n, bool),
    )


@pytest.mark.parametrize("seed", range(5))
def test_point_and_segment_selection(seed):
    rng = np.random.default_rng(seed)
    truth = _truth(rng, 200)
    rows = np.flatnonzero(rng.random(200) < 0.8)
    a, b = (0.1, -0.2), (0.1, -0.2) if seed == 0 else (0.5, 0.3)
    for limit in (-0.1, 0.0, 0.3, 0.5, 2.0):
        got = fouls._rows_near_segment(truth, rows, a, b, limit)
        dist = [point_segment_distance(tuple(truth.robot_pos[i]), a, b) for i in rows]
        assert set(rows[np.array(dist) < limit]) <= set(got)
        assert set(got) <= set(rows[np.array(dist) < limit + 1e-5])
        assert list(got) == sorted(got)
        point = fouls._rows_nearer_than(truth, rows, a, limit)
        d = [math.hypot(*(truth.robot_pos[i] - a)) for i in rows]
        assert set(rows[np.array(d) < limit]) <= set(point)


@pytest.mark.parametrize("seed", range(5))
def test_opponent_area_selection(seed):
    rng = np.random.default_rng(seed)
    truth = _truth(rng, 200)
    rows = np.arange(200)
    areas = {YELLOW: Box(-1.0, -0.6, -0.3, 0.3), BLUE: Box(0.6, 1.0, -0.3, 0.3)}
    if seed == 1:
        del areas[BLUE]
    for limit in (-0.5, 0.0, 0.29):
        got = set(fouls._rows_near_opponent_area(truth, rows, areas, limit))
        for i in rows:
            opp = BLUE if truth.robot_team[i] == YELLOW else YELLOW
            if opp not in areas:
                assert i not in got
                continue
            p = tuple(truth.robot_pos[i])
            if areas[opp].contains(p) or areas[opp].distance(p) < limit:
                assert i in got
