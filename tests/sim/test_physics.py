"""Ground-truth scenarios: the simulated ball and robots behave as the simulator declares."""

from __future__ import annotations

import math

import numpy as np
import pytest

from smallsize.sim.robot_spec import RobotSpec
from smallsize.sim.scenario import always, eventually
from smallsize.sim.truth import BLUE, TouchKind
from smallsize.world.command import RobotCommand

G = 9.81
FACE = RobotSpec().center_to_dribbler
BALL_R = 0.0215


def _ball_in_front(sim, x=-3.0, y=0.0, gap=0.002):
    sim.teleport_robot(BLUE, 0, (x, y), 0.0)
    sim.teleport_ball((x + FACE + BALL_R + gap, y, BALL_R))


def _record(sim, frames, command):
    rows = []
    for k in range(frames):
        out = sim.step(command(k))
        rows.append((out.t, *out.truth.ball_pos, *out.truth.ball_vel))
    return np.array(rows)


def test_flat_kick_follows_the_declared_two_phase_model(physics_sim):
    sim = physics_sim()
    model = sim.field.ball_model
    _ball_in_front(sim)
    rec = _record(sim, 150, lambda k: {BLUE: [RobotCommand(0, kick_speed=5.0 if k < 2 else 0)]})
    speed = np.hypot(rec[:, 4], rec[:, 5])
    assert speed[0] == pytest.approx(5.0, rel=0.02)
    v_switch = model.k_switch * speed[0]
    sliding = speed > v_switch + 0.05
    rolling = (speed < v_switch - 0.05) & (speed > 0.3)
    t = rec[:, 0]
    acc_slide = np.polyfit(t[sliding], speed[sliding], 1)[0]
    acc_roll = np.polyfit(t[rolling], speed[rolling], 1)[0]
    assert acc_slide == pytest.approx(model.acc_slide, rel=0.15)
    assert acc_roll == pytest.approx(model.acc_roll, rel=0.15)
    # The phases switch where the declared k_switch says.
    first_rolling = np.argmax(speed < v_switch + 0.01)
    assert speed[first_rolling] == pytest.approx(v_switch, abs=0.1)


def test_chip_lands_where_the_declared_chip_model_says_and_bounces_with_its_damping(physics_sim):
    sim = physics_sim()
    chip = sim.field.chip_model
    _ball_in_front(sim)
    kick = RobotCommand(0, kick_speed=3.0, kick_angle_deg=45.0)
    rec = _record(sim, 90, lambda k: {BLUE: [kick if k < 2 else RobotCommand(0)]})
    x0 = rec[0, 1] - rec[0, 4] * sim.frame_dt  # launch point (kicked within the first frame)
    vxy0, vz0 = 3.0 * math.cos(math.pi / 4), 3.0 * math.sin(math.pi / 4)
    assert rec[0, 4] == pytest.approx(vxy0, rel=0.02)
    t_flight = 2 * vz0 / G
    predicted = x0 + vxy0 * t_flight
    # Touchdowns: frames where vz jumps from negative to positive.
    vz = rec[:, 6]
    hops = np.flatnonzero((vz[:-1] < 0) & (vz[1:] >= 0))
    assert len(hops) >= 2
    k = hops[0]
    # Interpolate the landing between the two frames around the touchdown.
    landing_x = rec[k, 1] + rec[k, 4] * (rec[k, 3] - BALL_R) / max(-vz[k], 1e-6)
    assert landing_x == pytest.approx(predicted, abs=0.1)
    assert rec[k + 1, 4] / rec[k, 4] == pytest.approx(chip.damping_xy_first_hop, rel=0.05)
    # Vertical damping from the apex heights of the first two flights: h2 / h1 = damping_z^2.
    apex1 = rec[: k + 1, 3].max() - BALL_R
    apex2 = rec[k + 1 : hops[1] + 1, 3].max() - BALL_R
    assert math.sqrt(apex2 / apex1) == pytest.approx(chip.damping_z, rel=0.05)
    k2 = hops[1]
    assert rec[k2 + 1, 4] / rec[k2, 4] == pytest.approx(chip.damping_xy_other_hops, rel=0.05)


def test_robot_reaches_commanded_speed_within_its_acceleration_limit(physics_sim):
    sim = physics_sim()
    spec = sim.slots[0].spec
    sim.teleport_robot(BLUE, 0, (-4.0, 0.0), 0.0)
    sim.teleport_ball((5.0, 4.0, BALL_R))
    outs = always(
        sim,
        lambda k: {BLUE: [RobotCommand(0, forward=2.0)]},
        lambda o: np.hypot(*o.truth.robot_vel[0]) <= 2.0 + 0.02,
        90,
        "speed limit",
    )
    speed = np.array([np.hypot(*o.truth.robot_vel[0]) for o in outs])
    accel = np.diff(np.concatenate([[0.0], speed])) / sim.frame_dt
    assert accel.max() <= spec.acc_forward * 1.05
    assert speed[-1] == pytest.approx(2.0, abs=0.02)
    # Reached within the time the limit allows, plus a few frames of servo lag.
    reached = np.argmax(speed > 1.98) * sim.frame_dt
    assert reached <= 2.0 / spec.acc_forward + 5 * sim.frame_dt
    # A command beyond the robot's top speed is clipped to it.
    outs = always(
        sim,
        lambda k: {BLUE: [RobotCommand(0, left=5.0)]},
        lambda o: np.hypot(*o.truth.robot_vel[0]) <= spec.max_speed + 0.02,
        90,
        "top speed",
    )


def test_ball_rolling_into_a_spinning_dribbler_is_held(physics_sim):
    sim = physics_sim()
    sim.teleport_robot(BLUE, 0, (0.0, 0.0), math.pi)  # facing -x
    sim.teleport_ball((-1.0, 0.0, BALL_R), (1.0, 0.0, 0.0))
    hold = {BLUE: [RobotCommand(0, dribbler_rpm=3000)]}
    eventually(sim, lambda k: hold, lambda o: o.truth.robot_dribbling[0], 120)
    outs = always(sim, lambda k: hold, lambda o: o.truth.robot_dribbling[0], 60, "held")
    ball = outs[-1].truth.ball_pos
    assert np.hypot(*outs[-1].truth.ball_vel[:2]) < 0.05
    assert ball[0] == pytest.approx(-(FACE + BALL_R), abs=0.01)
    # Driving slowly backwards keeps the ball; a hard spin loses it.
    always(
        sim,
        lambda k: {BLUE: [RobotCommand(0, forward=-0.3, dribbler_rpm=3000)]},
        lambda o: o.truth.robot_dribbling[0],
        40,
        "held while moving",
    )
    eventually(
        sim,
        lambda k: {BLUE: [RobotCommand(0, angular=6.0, dribbler_rpm=3000)]},
        lambda o: not o.truth.robot_dribbling[0],
        120,
    )


def test_without_dribbler_the_ball_bounces_off(physics_sim):
    sim = physics_sim()
    sim.teleport_robot(BLUE, 0, (0.0, 0.0), math.pi)
    sim.teleport_ball((-1.0, 0.0, BALL_R), (1.0, 0.0, 0.0))
    _, out = eventually(
        sim,
        lambda k: None,
        lambda o: any(t.kind is TouchKind.CONTACT for t in o.truth.touches),
        120,
    )
    for _ in range(10):
        out = sim.step()
    assert out.truth.ball_vel[0] < -0.1  # rebounded towards -x


def test_kick_on_a_moving_ball_adds_to_the_contact(physics_sim):
    """A ball rolling at the face when the kicker fires leaves with the kick plus its rebound."""
    sim = physics_sim()
    sim.teleport_robot(BLUE, 0, (0.0, 0.0), 0.0)
    sim.teleport_ball((0.6, 0.0, BALL_R), (-1.5, 0.0, 0.0))
    _, out = eventually(
        sim,
        lambda k: {BLUE: [RobotCommand(0, kick_speed=4.0)]},
        lambda o: any(t.kind is TouchKind.KICK for t in o.truth.touches),
        60,
    )
    vx = out.truth.ball_vel[0]
    # More than the bare rebound, less than the kick plus a full elastic rebound.
    assert 3.0 < vx < 4.0 + 1.5


@pytest.mark.parametrize("gap", [0.0, 0.010, 0.018, 0.022, 0.026])
def test_a_kicker_fires_once_then_recharges(physics_sim, gap):
    """A kick order held for several frames (the team sees its kick only after the vision
    latency) kicks once: the kicker recharges for the spec's kick_recharge_s. Without that, a
    face reaching the ball late in a frame fired again the next frame on the ball leaving it
    and doubled its speed (7 m/s from a 3.2 m/s order at gaps 0.018 and 0.026)."""
    sim = physics_sim()
    recharge = RobotSpec().kick_recharge_s
    _ball_in_front(sim, gap=gap)
    kicks, top = [], 0.0
    for _ in range(int(recharge / sim.frame_dt) - 3):
        out = sim.step({BLUE: [RobotCommand(0, forward=0.5, kick_speed=3.2)]})
        kicks += [t for t in out.truth.touches if t.kind is TouchKind.KICK]
        top = max(top, float(np.hypot(*out.truth.ball_vel[:2])))
    assert len(kicks) == 1
    assert top < 3.2 + 1.0  # the kick plus the push of a face moving at 0.5 m/s
    while sim.t < kicks[0].t + recharge:
        sim.step({BLUE: [RobotCommand(0)]})
    _ball_in_front(sim)  # recharged: the next order kicks again
    out = sim.step({BLUE: [RobotCommand(0, kick_speed=3.2)]})
    assert any(t.kind is TouchKind.KICK for t in out.truth.touches)


def test_same_seed_same_commands_same_run(physics_sim):
    def run():
        sim = physics_sim(blue=3, yellow=3, realism="realistic", seed=7)
        rng = np.random.default_rng(3)
        packets = []
        for _ in range(60):
            cmds = {
                BLUE: [RobotCommand(i, *rng.uniform(-2, 2, 3), kick_speed=3.0) for i in range(3)]
            }
            out = sim.step(cmds)
            packets += [p.SerializeToString() for p in out.vision]
        return packets, sim.truth().robot_pos.copy(), sim.truth().ball_pos.copy()

    a, b = run(), run()
    assert a[0] == b[0]
    np.testing.assert_array_equal(a[1], b[1])
    np.testing.assert_array_equal(a[2], b[2])


def test_bad_commands_are_rejected_not_applied(physics_sim):
    sim = physics_sim()
    sim.teleport_robot(BLUE, 0, (0.0, 0.0), 0.0)
    out = sim.step({BLUE: [RobotCommand(0, forward=math.nan), RobotCommand(7, forward=1.0)]})
    assert sim.rejected_commands == 2
    assert np.allclose(out.truth.robot_vel[0], 0.0, atol=1e-3)
