"""The compiled frame (frame_kernel.sim_frame, mj_step from numba, wall tests skipped far from
the walls) gives exactly the run of the Python path it replaces."""

from __future__ import annotations

import ctypes
import hashlib

import numpy as np
import pytest

from smallsize.geom import FieldGeometry
from smallsize.sim import ball_kernels as bk
from smallsize.sim.mj_native import MJ_STEP, MJCB_TIME
from smallsize.sim.random_drive import random_command_pool
from smallsize.sim.simulator import Simulator, StepResult
from smallsize.sim.truth import BLUE, YELLOW, SimTruth, frozen_record
from smallsize.sim.world import BALL_FILTER, HULL_FILTER
from smallsize.world.command import RobotCommand

native = pytest.mark.skipif(MJ_STEP == 0, reason="MuJoCo's library was not found")


def _run(compiled: bool, frames: int, n: int = 6) -> list[str]:
    sim = Simulator(FieldGeometry.division_b(), blue=n, yellow=n, seed=3, realism="realistic")
    sim.physics.native = compiled
    sim.teleport_robot(YELLOW, n - 1, (0.0, 0.0), present=False)  # one robot off the field
    rng = np.random.default_rng(3)
    pool = random_command_pool(rng, n, 12)
    out = []
    for k in range(frames):
        r = sim.step(pool[(k // 20) % len(pool)])
        h = hashlib.sha256()
        t = r.truth
        for a in (t.ball_pos, t.ball_vel, t.robot_pos, t.robot_heading, t.robot_vel, t.robot_omega):
            h.update(np.ascontiguousarray(a).tobytes())
        h.update(t.robot_dribbling.tobytes() + repr((t.touches, t.crashes)).encode())
        for p in r.vision:
            h.update(p.SerializeToString())
        h.update(r.referee.SerializeToString())
        out.append(h.hexdigest())
    return out


@native
def test_compiled_frame_replays_the_python_path_bit_for_bit():
    compiled, python = _run(True, 700), _run(False, 700)
    first_diff = next(
        (k for k, (a, b) in enumerate(zip(compiled, python, strict=True)) if a != b), None
    )
    assert first_diff is None, f"the runs part at frame {first_diff}"


@native
def test_wall_groups_are_the_compiled_ones_between_frames():
    sim = Simulator(FieldGeometry.division_b(), blue=6, yellow=6, seed=1)
    m = sim.physics.m
    hulls = sim.physics._ri[bk.RI_HULL]
    ball = sim.physics._idx[bk.IX_BALL_GEOM]
    before = (m.geom_contype.copy(), m.geom_conaffinity.copy(), m.body_contype.copy())
    for _ in range(30):
        sim.step({BLUE: [RobotCommand(i, forward=1.5) for i in range(6)]})
        assert all((m.geom_contype[g], m.geom_conaffinity[g]) == HULL_FILTER for g in hulls)
        assert (m.geom_contype[ball], m.geom_conaffinity[ball]) == BALL_FILTER
    after = (m.geom_contype, m.geom_conaffinity, m.body_contype)
    assert all(np.array_equal(a, b) for a, b in zip(before, after, strict=True))


@native
def test_far_robots_skip_the_walls_and_near_ones_keep_them():
    sim = Simulator(FieldGeometry.division_b(), blue=2, yellow=0, seed=1, auto_referee=False)
    ph = sim.physics
    wall_x = sim.field.half_length + sim.field.boundary_width_goal_line
    sim.teleport_robot(BLUE, 0, (0.0, 0.0))  # mid-field: far from every wall
    sim.teleport_robot(BLUE, 1, (wall_x - 0.3, 1.0))  # next to the wall at +x
    f = (ph.m.geom_contype, ph.m.geom_conaffinity, ph.m.body_contype, ph.m.body_conaffinity)
    args = (ph._qpos, ph._qvel, ph._idx, ph._ri, ph._rf, ph.params, ph._walls, ph.frame_dt, 0.0)
    switched = bk.set_wall_filters(*args, *f, True)
    hull0, hull1 = ph._ri[bk.RI_HULL]
    assert ph.m.geom_contype[hull0] != HULL_FILTER[0]  # robot 0 and the ball are far
    assert ph.m.geom_contype[hull1] == HULL_FILTER[0]  # robot 1 keeps its wall tests
    assert switched == 2
    bk.set_wall_filters(*args, *f, False)
    assert ph.m.geom_contype[hull0] == HULL_FILTER[0]


def test_a_robot_against_the_wall_is_still_stopped_by_it():
    sim = Simulator(FieldGeometry.division_b(), blue=1, yellow=0, seed=1, auto_referee=False)
    wall_x = sim.field.half_length + sim.field.boundary_width_goal_line
    sim.teleport_robot(BLUE, 0, (wall_x - 1.5, 0.5))
    for _ in range(180):
        out = sim.step({BLUE: [RobotCommand(0, forward=2.0)]})
    radius = sim.slots[0].spec.radius
    assert out.truth.robot_pos[0, 0] < wall_x - radius + 0.01


def test_frozen_record_builds_what_the_constructor_builds():
    a, b = np.zeros(3), np.zeros((2, 2))
    values = (1.0, 2, a, a, np.ones(2), np.ones(2), np.ones(2, bool), b, a[:2], b, a[:2])
    values += (np.zeros(2, bool), (), ())
    fast, slow = frozen_record(SimTruth, *values), SimTruth(*values)
    assert type(fast) is SimTruth and fast == slow and repr(fast) == repr(slow)
    with pytest.raises(AttributeError):
        fast.t = 3.0  # still frozen
    with pytest.raises(TypeError):
        frozen_record(StepResult, 1.0, [])


@native
def test_bodies_that_can_touch_nothing_leave_the_broad_phase_for_the_frame():
    sim = Simulator(FieldGeometry.division_b(), blue=3, yellow=0, seed=1, auto_referee=False)
    ph = sim.physics
    sim.teleport_robot(BLUE, 0, (-1.5, 0.0))  # alone in its half, far from walls and ball
    sim.teleport_robot(BLUE, 1, (1.0, 0.0))
    sim.teleport_robot(BLUE, 2, (1.0, 0.35))  # 0.17 m between the two outlines: too close
    sim.teleport_ball((0.0, -1.0, 0.0215))  # alone too
    m = ph.m
    f = (m.geom_contype, m.geom_conaffinity, m.body_contype, m.body_conaffinity)
    args = (ph._qpos, ph._qvel, ph._idx, ph._ri, ph._rf, ph.params, ph._walls, ph.frame_dt, 0.0)
    bk.set_wall_filters(*args, *f, True)
    assert bk.isolate_bodies(*args, m.body_contype, m.body_conaffinity) == 2
    bodies = ph._ri[bk.RI_BODY]
    ball_body = ph._idx[bk.IX_BALL_BODY]
    assert m.body_contype[bodies[0]] == 0 and m.body_contype[ball_body] == 0
    assert m.body_contype[bodies[1]] != 0 and m.body_contype[bodies[2]] != 0
    bk.set_wall_filters(*args, *f, False)
    assert m.body_contype[bodies[0]] != 0 and m.body_contype[ball_body] != 0
    # A kick that may come this frame brings the ball's reach to the robots.
    bk.set_wall_filters(*args, *f, True)
    assert bk.isolate_bodies(*args[:-1], 40.0, m.body_contype, m.body_conaffinity) == 0
    bk.set_wall_filters(*args, *f, False)


@native
def test_mujocos_timer_is_back_after_each_frame():
    if MJCB_TIME == 0:
        pytest.skip("mjcb_time was not found")
    timer = ctypes.c_void_p.from_address(MJCB_TIME)
    before = timer.value
    sim = Simulator(FieldGeometry.division_b(), blue=2, yellow=2, seed=1)
    for _ in range(5):
        sim.step({BLUE: [RobotCommand(0, forward=1.0)]})
        assert timer.value == before
