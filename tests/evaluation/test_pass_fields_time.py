"""Pass times from the declared ball models, against perception's trajectories and the simulator."""

import math

import numpy as np
import pytest

from smallsize.evaluation.pass_time import (
    C_D1,
    C_DHEAD,
    C_DROLL,
    C_DSTOP,
    C_THEAD,
    C_VXY,
    chip_table,
    flat_kick_for_arrival,
    flat_speed_at,
    flat_time,
)
from smallsize.geom import FieldGeometry
from smallsize.perception.trajectory import BallTrajectory
from smallsize.sim.simulator import Simulator


@pytest.fixture(scope="module")
def sim():
    return Simulator(FieldGeometry.division_a(), blue=0, yellow=0, auto_referee=False)


def test_flat_time_is_the_trajectory_time_at_distance():
    model = FieldGeometry.division_a().ball_model
    for v0 in (1.5, 3.0, 6.5):
        traj = BallTrajectory.flat(0.0, np.zeros(2), np.array([v0, 0.0]), model, sliding=True)
        for s in (0.3, 1.0, 2.5, 5.0, 9.0):
            expect = traj.time_at_distance(s)
            got = flat_time(s, v0, model)
            if expect is None:
                assert got == math.inf
            else:
                assert got == pytest.approx(expect, rel=1e-9)


def test_kick_for_arrival_round_trip():
    model = FieldGeometry.division_b().ball_model
    d = np.array([0.5, 1.0, 2.0, 4.0, 7.0])
    for va in (0.5, 1.5, 2.2, 4.0):
        v0 = flat_kick_for_arrival(d, va, model)
        assert flat_speed_at(d, v0, model) == pytest.approx(np.full(d.shape, va), rel=1e-9)


def _time_to(sim, distance: float, start) -> tuple[float, float]:
    """(time, speed) at which the ball, just kicked from `start`, has covered `distance`."""
    t0 = sim.t
    p_prev, t_prev = np.array(start, float), t0
    for _ in range(600):
        out = sim.step()
        p = out.truth.ball_pos[:2]
        s_prev = float(np.hypot(*(p_prev - start)))
        s = float(np.hypot(*(p - start)))
        if s >= distance:
            f = (distance - s_prev) / max(s - s_prev, 1e-12)
            speed = float(np.hypot(*out.truth.ball_vel[:2]))
            return t_prev - t0 + f * (out.t - t_prev), speed
        p_prev, t_prev = p, out.t
    raise AssertionError("the ball never got there")


@pytest.mark.parametrize("speed,distance", [(2.5, 1.5), (4.0, 3.0), (6.5, 6.0)])
def test_pass_time_matches_a_simulated_kick(sim, speed, distance):
    start = (-3.0, 0.5)
    sim.teleport_ball((*start, 0.0215))
    sim.kick_ball(speed, 0.0)
    t_sim, _ = _time_to(sim, distance, np.array(start))
    t_model = flat_time(distance, speed, sim.field.ball_model)
    assert t_model == pytest.approx(t_sim, rel=0.03)


def test_a_pass_kicked_for_an_arrival_speed_arrives_at_it(sim):
    start = np.array([-3.0, -1.0])
    v0 = flat_kick_for_arrival(4.0, 1.5, sim.field.ball_model)
    sim.teleport_ball((*start, 0.0215))
    sim.kick_ball(v0, 0.0)
    _, v_arr = _time_to(sim, 4.0, start)
    assert v_arr == pytest.approx(1.5, rel=0.05)


def test_chip_table_matches_a_simulated_chip(sim):
    table = chip_table(sim.field.ball_model, sim.field.chip_model, 45.0, 1.0, 3.0, 5)
    row = table.rows[-1]  # 3 m/s at 45 deg
    start = np.array([-2.0, 1.0])
    sim.teleport_ball((*start, 0.0215))
    sim.kick_ball(3.0, 0.0, 45.0)
    touchdown = None
    rolling_from = None
    head_cross = None
    was_up = False
    z_prev = 0.0215
    for _ in range(300):
        out = sim.step()
        z = out.truth.ball_pos[2]
        s = float(np.hypot(*(out.truth.ball_pos[:2] - start)))
        if head_cross is None and z_prev > table.header_height >= z and was_up:
            head_cross = (out.t, s)
        if z > 0.03:
            was_up = True
        elif was_up and touchdown is None:
            touchdown = s
        landed = touchdown is not None and abs(out.truth.ball_vel[2]) < 1e-9 and z <= 0.0216
        if landed and rolling_from is None:
            rolling_from = s
        z_prev = z
        if rolling_from is not None:
            break
    assert touchdown == pytest.approx(row[C_D1], abs=0.06)
    assert head_cross[1] == pytest.approx(row[C_DHEAD], abs=0.06)
    assert rolling_from == pytest.approx(row[C_DROLL], abs=0.1)
    assert row[C_THEAD] == pytest.approx(row[C_DHEAD] / row[C_VXY])
    assert row[C_DSTOP] > row[C_DROLL]
