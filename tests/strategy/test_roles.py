"""Role assignment: goalie, active role first, optimal rest, hysteresis, BUSY, opportunism."""

from __future__ import annotations

import itertools
import json
import logging
import math

import numpy as np
import pytest

from smallsize.geom import FieldGeometry
from smallsize.strategy.roles import RoleAssigner, RoleParams, goalie_id
from smallsize.strategy.selection import TacticStatus
from smallsize.tactics.base import Intent, Tactic, TacticContext
from smallsize.world.game_state import GameState, Phase
from smallsize.world.state import BallState, RobotState, WorldState

FIELD = FieldGeometry.division_b()


class GoTo(Tactic):
    """A role that wants its robot at a point (base-class time estimate: a trapezoidal run)."""

    name = "goto"

    def __init__(self, x: float, y: float, status: TacticStatus = TacticStatus.IN_PROGRESS):
        super().__init__()
        self.point = np.array([x, y])
        self._status = status

    def step(self, ctx, robot):
        return Intent(tuple(self.point))

    def target(self, ctx):
        return self.point


class Table(Tactic):
    """A role whose time for each robot id is given: cost[robot_id]."""

    name = "table"

    def __init__(self, cost: dict[int, float]):
        super().__init__()
        self.cost = cost

    def step(self, ctx, robot):
        return Intent((0.0, 0.0))

    def target(self, ctx):
        return np.zeros(2)

    def estimated_time(self, ctx, robot):
        return self.cost[robot.robot_id]


def bot(rid: int, x: float = 0.0, y: float = 0.0) -> RobotState:
    return RobotState(rid, np.array([x, y]), 0.0, np.zeros(2), 0.0)


def ctx(ours, phase=Phase.RUNNING, side=None, goalie=None) -> TacticContext:
    b = BallState(np.array([0.0, 0.0, 0.0215]), np.zeros(3))
    w = WorldState(t=0.0, field=FIELD, ball=b, ours=tuple(ours), theirs=())
    g = GameState(phase, side, 0, 0, 0, phase is Phase.RUNNING, None, None, None, goalie, None)
    return TacticContext(world=w, game=g, t=0.0)


# The goalie ---------------------------------------------------------------------------------


def test_the_goalie_never_takes_a_role():
    robots = [bot(0, -4.3, 0), bot(1, 1, 0), bot(2, 2, 0)]
    roles = [GoTo(-4.2, 0.0), GoTo(1, 0), GoTo(2, 0)]  # role 1 right where the goalie is
    res = RoleAssigner().assign(ctx(robots, goalie=0), roles)
    assert res.goalie == 0
    assert 0 not in res.robots.values()
    assert res.unfilled == (3,)  # two field robots for three roles
    assert res.robots[1] in (1, 2)


def test_a_goalie_id_not_on_the_field_means_no_goalie():
    robots = [bot(1, 1, 0), bot(2, 2, 0)]
    c = ctx(robots, goalie=7)
    assert goalie_id(c.world, c.game) is None
    res = RoleAssigner().assign(c, [GoTo(1, 0), GoTo(2, 0)])
    assert res.goalie is None and res.robots == {1: 1, 2: 2}


# Active role first, then the optimum -------------------------------------------------------


def test_the_active_role_takes_its_fastest_robot_before_the_sum_is_minimised():
    robots = [bot(1), bot(2)]
    active = Table({1: 1.0, 2: 1.1})
    support = Table({1: 1.0, 2: 5.0})
    res = RoleAssigner().assign(ctx(robots), [active, support])
    # The global optimum would be 2 -> active, 1 -> support (2.1 s); active-first gives 1.
    assert res.robots == {1: 1, 2: 2}
    assert res.active_robot == 1 and res.active_role == 1


def test_the_active_role_may_be_any_number():
    robots = [bot(1), bot(2), bot(3)]
    roles = {
        1: Table({1: 0.5, 2: 9, 3: 9}),
        2: Table({1: 9, 2: 9, 3: 0.2}),
        3: Table({1: 1, 2: 1, 3: 1}),
    }
    res = RoleAssigner().assign(ctx(robots), roles, active_role=2)
    assert res.active_role == 2 and res.robots[2] == 3 and res.robots[1] == 1


def brute_force(cost: np.ndarray, rows: list[int], cols: list[int]) -> float:
    """The smallest sum over injective maps of cols onto rows (len(cols) <= len(rows))."""
    best = math.inf
    for perm in itertools.permutations(rows, len(cols)):
        best = min(best, sum(cost[r, c] for r, c in zip(perm, cols, strict=True)))
    return best if cols else 0.0


@pytest.mark.parametrize("seed", range(40))
def test_assignment_is_optimal_against_brute_force(seed):
    rng = np.random.default_rng(seed)
    n, k = int(rng.integers(1, 7)), int(rng.integers(1, 7))
    cost = rng.uniform(0.1, 5.0, (n, k))
    robots = [bot(10 + i) for i in range(n)]
    roles = [Table({10 + i: float(cost[i, j]) for i in range(n)}) for j in range(k)]
    res = RoleAssigner().assign(ctx(robots), roles)
    # The active role (role 1) goes to its fastest robot.
    a = int(np.argmin(cost[:, 0]))
    assert res.robots[1] == 10 + a
    # Roles beyond the robots are the lowest-priority ones.
    filled = min(n, k)
    assert sorted(res.robots) == list(range(1, filled + 1))
    assert res.unfilled == tuple(range(filled + 1, k + 1))
    assert len(set(res.robots.values())) == filled
    # The rest is a minimum-sum assignment of the remaining robots.
    rest_rows = [i for i in range(n) if i != a]
    rest_cols = list(range(1, filled))
    got = sum(cost[res.robots[j + 1] - 10, j] for j in rest_cols)
    assert got == pytest.approx(brute_force(cost, rest_rows, rest_cols))
    if n > k:
        assert len(res.unassigned) == n - k


def test_more_robots_than_roles_leaves_the_slowest_without_a_role():
    robots = [bot(1, 0, 0), bot(2, 3, 0), bot(3, -3, 0)]
    res = RoleAssigner().assign(ctx(robots), [GoTo(2.8, 0), GoTo(-2.8, 0)])
    assert res.robots == {1: 2, 2: 3} and res.unassigned == (1,)


# Hysteresis ---------------------------------------------------------------------------------


def jitter_frames(params: RoleParams, frames: int = 60) -> int:
    """Two robots near (0, 1), two targets at (0, 0) and (0, 2): how often the roles swap."""
    rng = np.random.default_rng(7)
    ra = RoleAssigner(params)
    roles = [GoTo(0.0, 0.0), GoTo(0.0, 2.0)]
    last, changes = None, 0
    for _ in range(frames):
        robots = [bot(1, *rng.normal((0.0, 1.0), 0.05)), bot(2, *rng.normal((0.0, 1.0), 0.05))]
        res = ra.assign(ctx(robots), roles, active_role=None)
        if last is not None and res.robots != last:
            changes += 1
        last = res.robots
    return changes


def test_hysteresis_keeps_roles_under_small_perturbations():
    assert jitter_frames(RoleParams()) == 0
    assert jitter_frames(RoleParams(hysteresis=0.0)) > 5  # without it the roles dither


def test_a_clear_gain_still_switches_roles():
    ra = RoleAssigner()
    roles = [GoTo(0.0, 0.0), GoTo(3.0, 0.0)]
    first = ra.assign(ctx([bot(1, 0.1, 0), bot(2, 2.9, 0)]), roles)
    assert first.robots == {1: 1, 2: 2}
    swapped = ra.assign(ctx([bot(1, 2.9, 0), bot(2, 0.1, 0)]), roles)
    assert swapped.robots == {1: 2, 2: 1}


def test_the_current_assignment_can_be_given_explicitly():
    robots = [bot(1), bot(2)]
    roles = [Table({1: 1.0, 2: 1.2}), Table({1: 1.0, 2: 1.0})]
    assert RoleAssigner().assign(ctx(robots), roles).robots[1] == 1
    res = RoleAssigner().assign(ctx(robots), roles, current={1: 2, 2: 1})
    assert res.robots == {1: 2, 2: 1}  # 1.2 - 0.3 beats 1.0
    res = RoleAssigner().assign(ctx(robots), roles, current={1: 2, 2: 1}, new_play=True)
    assert res.robots == {1: 1, 2: 2}


# BUSY ---------------------------------------------------------------------------------------


def test_a_busy_tactic_keeps_its_robot():
    ra = RoleAssigner()
    kicker = GoTo(0.0, 0.0)
    roles = [kicker, GoTo(3.0, 0.0)]
    ra.assign(ctx([bot(1, 0.1, 0), bot(2, 2.9, 0)]), roles)
    kicker._status = TacticStatus.BUSY
    res = ra.assign(ctx([bot(1, 2.9, 0), bot(2, 0.1, 0)]), roles)
    assert res.robots == {1: 1, 2: 2}
    assert "busy" in res.debug["why"][1]
    kicker._status = TacticStatus.IN_PROGRESS
    res = ra.assign(ctx([bot(1, 2.9, 0), bot(2, 0.1, 0)]), roles)
    assert res.robots == {1: 2, 2: 1}


def test_a_busy_role_whose_robot_left_is_reassigned():
    ra = RoleAssigner()
    kicker = GoTo(0.0, 0.0)
    ra.assign(ctx([bot(1, 0.1, 0), bot(2, 2.9, 0)]), [kicker])
    kicker._status = TacticStatus.BUSY
    res = ra.assign(ctx([bot(2, 2.9, 0)]), [kicker])
    assert res.robots == {1: 2}


# Opportunism --------------------------------------------------------------------------------


def test_a_robot_that_can_shoot_within_half_a_second_takes_the_active_role():
    ra = RoleAssigner()
    robots = [bot(1), bot(2), bot(3)]
    shoot = Table({1: 0.6, 2: 0.45, 3: 3.0})
    other = Table({1: 1.0, 2: 1.0, 3: 1.0})
    # Robot 1 holds the active role: 0.6 - 0.3 hysteresis beats robot 2's 0.45 ...
    res = ra.assign(ctx(robots), [shoot, other], current={1: 1, 2: 2}, offense=False)
    assert res.robots[1] == 1 and res.opportunist is None
    # ... but in offense robot 2 can shoot within 0.5 s, so it takes over.
    res = ra.assign(ctx(robots), [shoot, other], current={1: 1, 2: 2}, offense=True)
    assert res.robots[1] == 2 and res.opportunist == 2
    assert "opportunism" in res.debug["why"][1]
    assert res.robots[2] == 1  # the former active robot takes the free role


def test_the_current_opportunist_gets_a_head_start():
    ra = RoleAssigner()
    robots = [bot(1), bot(2), bot(3)]
    other = Table({1: 1.0, 2: 1.0, 3: 1.0})
    res = ra.assign(ctx(robots), [Table({1: 2.0, 2: 0.4, 3: 2.0}), other], offense=True)
    assert res.opportunist == 2
    # 0.65 s: past the 0.5 s threshold, within it with the 0.2 s bias; robot 3 at 0.45 s does
    # not displace it.
    res = ra.assign(ctx(robots), [Table({1: 2.0, 2: 0.65, 3: 0.45}), other], offense=True)
    assert res.opportunist == 2 and res.robots[1] == 2
    fresh = RoleAssigner().assign(
        ctx(robots), [Table({1: 2.0, 2: 0.65, 3: 0.45}), other], offense=True
    )
    assert fresh.opportunist == 3


def test_opportunism_only_in_normal_play_and_with_an_opportunity_tactic():
    robots = [bot(1), bot(2)]
    roles = [Table({1: 0.8, 2: 0.6}), Table({1: 1.0, 2: 1.0})]
    stop = RoleAssigner().assign(ctx(robots, Phase.STOP), roles, current={1: 1}, offense=True)
    assert stop.robots[1] == 1 and stop.opportunist is None
    # A separate "can it shoot" tactic decides instead of the active one.
    shoot = Table({1: 2.0, 2: 0.3})
    res = RoleAssigner().assign(ctx(robots), roles, current={1: 1}, offense=True, opportunity=shoot)
    assert res.robots[1] == 2 and res.opportunist == 2


def test_opportunism_never_picks_the_goalie():
    robots = [bot(0), bot(1), bot(2)]
    roles = [Table({0: 0.1, 1: 2.0, 2: 3.0}), Table({0: 1.0, 1: 1.0, 2: 1.0})]
    res = RoleAssigner().assign(ctx(robots, goalie=0), roles, offense=True)
    assert res.robots[1] == 1 and res.opportunist is None and res.goalie == 0


# Restarts -----------------------------------------------------------------------------------


def test_their_restart_holds_every_role_and_ours_only_moves_the_active_one():
    roles = [GoTo(0.0, 0.0), GoTo(3.0, 0.0), GoTo(-3.0, 0.0)]
    near = [bot(1, 0.1, 0), bot(2, 2.9, 0), bot(3, -2.9, 0)]
    moved = [bot(1, 2.9, 0), bot(2, -2.9, 0), bot(3, 0.1, 0)]
    ra = RoleAssigner()
    ra.assign(ctx(near, Phase.FREE_KICK, False), roles)
    res = ra.assign(ctx(moved, Phase.FREE_KICK, False), roles)
    assert res.robots == {1: 1, 2: 2, 3: 3} and res.debug["hold"] == "their"
    ra = RoleAssigner()
    ra.assign(ctx(near, Phase.FREE_KICK, True), roles)
    res = ra.assign(ctx(moved, Phase.FREE_KICK, True), roles)
    assert res.robots[1] == 3  # the active role moved to the robot now at the ball
    assert res.robots[2] == 2  # held
    assert res.robots[3] == 1  # robot 3 left it for the active role: the old kicker fills in
    res = ra.assign(ctx(moved, Phase.FREE_KICK, True), roles, new_play=True)
    assert res.robots == {1: 3, 2: 1, 3: 2}


# Robustness and debug -----------------------------------------------------------------------


class Broken(Tactic):
    name = "broken"

    def step(self, ctx, robot):
        return Intent((0.0, 0.0))

    def target(self, ctx):
        raise RuntimeError("no target")


def test_a_failing_or_nan_estimate_costs_max_and_is_logged(caplog):
    robots = [bot(1, 0, 0), bot(2, 1, 0), bot(3, 2, 0)]
    roles = [GoTo(0, 0), Broken(), Table({1: math.nan, 2: math.nan, 3: 0.5})]
    with caplog.at_level(logging.WARNING):
        res = RoleAssigner().assign(ctx(robots), roles)
    assert res.robots == {1: 1, 2: 2, 3: 3}
    assert "broken" in caplog.text and "not finite" in caplog.text
    assert res.debug["cost"][0][1] == RoleParams().max_cost


def test_debug_has_the_cost_matrix_and_why_and_is_json():
    robots = [bot(1, 0, 0), bot(2, 1, 0), bot(3, 2, 0)]
    res = RoleAssigner().assign(ctx(robots), [GoTo(0, 0), GoTo(2, 0)])
    d = res.debug
    json.dumps(d)
    assert np.array(d["cost"]).shape == (3, 2)
    assert set(d["why"]) == {1, 2}
    assert d["unassigned"] == [2] and res.role_of(3) == 2 and res.role_of(2) is None


def test_assignment_is_deterministic():
    rng = np.random.default_rng(11)
    robots = [bot(i, *rng.uniform(-3, 3, 2)) for i in range(11)]
    roles = [GoTo(*rng.uniform(-3, 3, 2)) for _ in range(10)]
    a = RoleAssigner().assign(ctx(robots, goalie=4), roles, offense=True)
    b = RoleAssigner().assign(ctx(list(reversed(robots)), goalie=4), roles, offense=True)
    assert a.robots == b.robots and a.debug["cost"] == b.debug["cost"]
    assert len(a.robots) == 10 and a.goalie == 4
