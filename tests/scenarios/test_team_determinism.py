"""The same seed replays the same match: simulator, perception, play selection, navigation."""

from smallsize.geom import FieldGeometry
from smallsize.sim.match import match_latencies
from smallsize.sim.opponents import make_opponent
from smallsize.sim.simulator import Simulator
from smallsize.sim.truth import BLUE, YELLOW
from smallsize.team import Team


def _run(seed: int, frames: int = 420):
    field = FieldGeometry.division_b()
    sim = Simulator(field, blue=6, yellow=6, seed=seed, realism="realistic")
    latency, delay = match_latencies(sim)  # as `smallsize match` sets the teams up
    team = Team(BLUE, field, config=latency, seed=seed)
    opponent = make_opponent("wall", YELLOW, field, seed=seed + 1, perception_delay=delay)
    commands: dict = {}
    trace = []
    for _ in range(frames):
        out = sim.step(commands)
        ours = team.step(out.vision, out.referee)
        commands = {BLUE: ours.commands, YELLOW: opponent.step(out.truth, out.referee)}
        trace.append(
            tuple((c.robot_id, c.forward, c.left, c.angular, c.kick_speed) for c in ours.commands)
        )
    return trace, sim.truth().robot_pos.copy(), sim.truth().ball_pos.copy()


def test_same_seed_same_match():
    a, b = _run(11), _run(11)
    assert a[0] == b[0]
    assert (a[1] == b[1]).all() and (a[2] == b[2]).all()
