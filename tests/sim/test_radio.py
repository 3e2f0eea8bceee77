import numpy as np

from smallsize.sim.radio import COMMAND_TIMEOUT, RadioLink


def _cmd(v):
    return np.array([[v, 0, 0, 0, 0, 0]], float)


def test_commands_arrive_after_the_latency_per_robot():
    link = RadioLink(2, latency=np.array([0.02, 0.05]), loss_prob=0.0, rng=np.random.default_rng(0))
    link.send(0.0, np.array([0, 1]), np.array([[1.0, 0, 0, 0, 0, 0], [2.0, 0, 0, 0, 0, 0]]))
    cmds, fresh = link.deliver(0.01)
    assert not fresh.any() and (cmds == 0).all()
    cmds, fresh = link.deliver(0.03)
    assert fresh.tolist() == [True, False] and cmds[0, 0] == 1.0
    cmds, fresh = link.deliver(0.06)
    assert cmds[1, 0] == 2.0


def test_a_robot_that_hears_nothing_stops():
    link = RadioLink(1, latency=0.0, loss_prob=0.0, rng=np.random.default_rng(0))
    link.send(0.0, np.array([0]), _cmd(1.5))
    assert link.deliver(0.0)[0][0, 0] == 1.5
    cmds, fresh = link.deliver(COMMAND_TIMEOUT + 0.01)
    assert not fresh[0] and cmds[0, 0] == 0.0


def test_loss_rate_matches_the_probability():
    link = RadioLink(1, latency=0.0, loss_prob=0.2, rng=np.random.default_rng(1))
    for k in range(5000):
        link.send(k * 0.016, np.array([0]), _cmd(1.0))
    assert abs(link.lost / 5000 - 0.2) < 0.02


def test_simulator_applies_a_robots_own_radio_latency():
    from smallsize.geom import FieldGeometry
    from smallsize.sim.simulator import Simulator
    from smallsize.sim.truth import BLUE
    from smallsize.world.command import RobotCommand

    sim = Simulator(FieldGeometry.division_b(), blue=2, yellow=0, auto_referee=False)
    sim.set_radio(BLUE, 1, latency=0.1)
    go = {BLUE: [RobotCommand(0, forward=1.0), RobotCommand(1, forward=1.0)]}
    for _ in range(4):
        out = sim.step(go)
    speeds = np.hypot(*out.truth.robot_vel[[sim.robot_slot(BLUE, 0), sim.robot_slot(BLUE, 1)]].T)
    assert speeds[0] > 0.2 and speeds[1] < 1e-3


def test_a_kick_order_acts_only_in_the_frame_it_arrives():
    link = RadioLink(1, latency=0.0, loss_prob=0.0, rng=np.random.default_rng(0))
    link.send(0.0, np.array([0]), np.array([[1.0, 0, 0, 5.0, 0, 3000.0]]))
    first, _ = link.deliver(0.0)
    later, fresh = link.deliver(0.05)
    assert first[0, 3] == 5.0 and later[0, 3] == 0.0
    assert fresh[0] and later[0, 0] == 1.0 and later[0, 5] == 3000.0  # motion and dribbler stay
