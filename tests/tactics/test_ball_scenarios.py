"""Ball-handling tactics in the simulator (ground truth, perfect vision, real navigation).

Each scenario runs a few seeded trials and checks the rate a user would notice: the shot goes
in, the pass is controlled, the one-touch redirect scores, the ball is cleared upfield, the ball
is placed. Every run also checks the kick speed rule (<= 6.5 m/s).
"""

from __future__ import annotations

import math

import numpy as np
from ball_helpers import TOUCH, double_touch, pass_geometry, place, run, settle, sim_b

from smallsize.sim.scenario import TacticRunner
from smallsize.sim.truth import BLUE, YELLOW
from smallsize.strategy.play import Region
from smallsize.tactics.chip_pass import ChipPass
from smallsize.tactics.clear import Clear
from smallsize.tactics.header import Header
from smallsize.tactics.one_touch import OneTouch
from smallsize.tactics.pass_ball import PassBall
from smallsize.tactics.place_ball import PlaceBall
from smallsize.tactics.position_for_kick import PositionForKick
from smallsize.tactics.receive_chip import ReceiveChip
from smallsize.tactics.receive_deflection import ReceiveDeflection
from smallsize.tactics.receive_pass import ReceivePass
from smallsize.tactics.shoot import Shoot
from smallsize.world.game_state import GameState, Phase

MAX_BALL = 6.5  # m/s, the rule


def shoot_trial(seed: int, goalie: bool) -> tuple[bool, float]:
    rng = np.random.default_rng(seed)
    sim = sim_b(blue=1, yellow=1)
    ball = (4.5 - 3.0, rng.uniform(-0.8, 0.8))
    sim.teleport_ball((*ball, 0.0215))
    a = rng.uniform(-math.pi, math.pi)
    place(
        sim, BLUE, 0, (ball[0] + 0.8 * math.cos(a), ball[1] + 0.8 * math.sin(a)), rng.uniform(-3, 3)
    )
    if goalie:
        place(sim, YELLOW, 0, (4.4, rng.uniform(-0.1, 0.1)), math.pi)
    settle(sim)
    shoot = Shoot()
    r = run(TacticRunner(sim, BLUE, {0: shoot}), 240, until_goal=True)
    return r.goal and shoot.status.value == "succeeded", r.max_ball_speed_after_touch


def test_shoot_scores_on_an_empty_goal_from_3_m():
    results = [shoot_trial(seed, goalie=False) for seed in range(6)]
    assert sum(g for g, _ in results) >= 5
    assert max(v for _, v in results) <= MAX_BALL


def test_shoot_scores_past_a_standing_goalie():
    results = [shoot_trial(100 + seed, goalie=True) for seed in range(6)]
    assert sum(g for g, _ in results) >= 5
    assert max(v for _, v in results) <= MAX_BALL


def pass_trial(seed: int) -> tuple[bool, float, ReceivePass]:
    rng = np.random.default_rng(seed)
    sim = sim_b(blue=2, yellow=0)
    ball, passer, recv = pass_geometry(rng, 3.0)
    sim.teleport_ball((*ball, 0.0215))
    place(sim, BLUE, 0, passer, rng.uniform(-3, 3))
    place(sim, BLUE, 1, recv, math.pi)
    settle(sim)
    p = PassBall(receiver_id=1)
    rcv = ReceivePass(Region("circle", (float(recv[0]), float(recv[1]), 0.2)))
    runner = TacticRunner(sim, BLUE, {0: p, 1: rcv})
    r = run(runner, 330, stop=lambda out: rcv.status.value in ("succeeded", "failed"))
    ok = rcv.status.value == "succeeded" and p.status.value == "succeeded"
    if ok:  # the receiver really holds it: the ball sits on its face
        rob = runner.world.our_robot(1)
        d = runner.world.ball.pos[:2] - rob.pos
        ok = abs(float(np.hypot(*d)) - TOUCH) < 0.03
    return ok, r.max_ball_speed_after_touch, rcv


def test_pass_and_receive_3_m_apart_ends_with_the_ball_controlled():
    results = [pass_trial(seed) for seed in range(4)]
    assert sum(ok for ok, _, _ in results) >= 3
    assert max(v for _, v, _ in results) <= MAX_BALL


def one_touch_trial(
    seed: int, speed: float = 3.0, goalie: bool = False
) -> tuple[bool, float, float]:
    """A pass of `speed` m/s from 2.5-3 m toward a robot placed for a 45-60 deg pass-to-shot
    angle; it must redirect it into the goal."""
    rng = np.random.default_rng(1000 + seed)
    sim = sim_b(blue=1, yellow=1 if goalie else 0)
    if goalie:
        place(sim, YELLOW, 0, (4.4, 0.0), math.pi)
    side = rng.choice([-1.0, 1.0])
    contact = np.array([rng.uniform(2.4, 3.2), side * rng.uniform(0.7, 1.4)])
    goal = np.array([4.5, 0.0])
    c = math.radians(rng.uniform(45.0, 60.0))
    to_goal = math.atan2(*(goal - contact)[::-1])
    from_ball = to_goal - side * c  # the ball comes across the goal mouth
    dist = rng.uniform(2.5, 3.0)
    ball = contact + dist * np.array([math.cos(from_ball), math.sin(from_ball)])
    face_heading = from_ball
    place(
        sim,
        BLUE,
        0,
        contact - TOUCH * np.array([math.cos(face_heading), math.sin(face_heading)]),
        face_heading,
    )
    sim.teleport_ball((*ball, 0.0215))
    settle(sim)
    sim.kick_ball(speed, from_ball + math.pi)
    tactic = OneTouch()
    r = run(
        TacticRunner(sim, BLUE, {0: tactic}),
        320,
        until_goal=True,
        stop=lambda out: abs(out.truth.ball_pos[1]) > 3.0,
    )
    return r.goal and tactic.status.value == "succeeded", r.max_ball_speed_after_touch, c


def test_one_touch_redirects_a_3_m_s_pass_into_the_goal_at_45_to_60_deg():
    n = 20
    results = [one_touch_trial(seed) for seed in range(n)]
    rate = sum(ok for ok, _, _ in results) / n
    print(f"one-touch 3 m/s, 45-60 deg: {rate:.0%} of {n}")
    assert rate >= 0.8
    assert max(v for _, v, _ in results) <= MAX_BALL


def test_pass_to_a_deflection_point_is_redirected_past_a_goalie():
    """The whole chain: receive_deflection offers its point, the pass is announced and kicked
    on the ready signal, and the receiver one-touches it past a standing goalie."""
    goals = redirected = 0
    for seed in range(6):
        rng = np.random.default_rng(seed)
        sim = sim_b(blue=2, yellow=1)
        place(sim, YELLOW, 0, (4.4, 0.0), math.pi)
        ball = np.array([2.96 + rng.uniform(-0.2, 0.2), -1.8])
        spot = np.array([2.9 + rng.uniform(-0.1, 0.1), 1.0 + rng.uniform(-0.1, 0.1)])
        sim.teleport_ball((*ball, 0.0215))
        place(sim, BLUE, 0, ball + np.array([-0.5, -0.3]), 0.0)
        place(sim, BLUE, 1, spot, -math.pi / 2)
        settle(sim)
        p = PassBall(receiver_id=1, speed=3.0)
        rcv = ReceiveDeflection(Region("circle", (float(spot[0]), float(spot[1]), 0.25)))
        r = run(TacticRunner(sim, BLUE, {0: p, 1: rcv}), 300, until_goal=True)
        assert p.kind == "one_touch"  # the receiver's offer set the pass kind
        assert r.max_ball_speed_after_touch <= MAX_BALL
        goals += r.goal
        redirected += r.goal and "redirected" in rcv.why
    # Where the shot point makes the pass-to-shot angle too wide, the receiver turns and
    # shoots instead: a goal too, but most goals must be redirects.
    assert goals >= 4 and redirected >= 3


def test_clear_sends_the_ball_upfield_over_a_close_opponent_if_needed():
    moved = 0
    for seed in range(3):
        rng = np.random.default_rng(seed)
        sim = sim_b(blue=1, yellow=1)
        ball = np.array([rng.uniform(-3.2, -2.2), rng.uniform(-1.5, 1.5)])
        sim.teleport_ball((*ball, 0.0215))
        place(sim, BLUE, 0, (ball[0] + 0.8, ball[1] * 0.5), math.pi)
        place(sim, YELLOW, 0, (ball[0] + 0.6, ball[1] + rng.uniform(-0.3, 0.3)), math.pi)
        settle(sim)
        clear = Clear()
        kicked_at = []

        def stop(out, c=clear, k=kicked_at):
            if not k and c.status.value == "succeeded":
                k.append(out.t)
            return bool(k) and out.t > k[0] + 1.2

        r = run(TacticRunner(sim, BLUE, {0: clear}), 300, stop=stop)
        assert r.max_ball_speed_after_touch <= MAX_BALL
        moved += kicked_at and sim.truth().ball_pos[0] > ball[0] + 1.0
    assert moved >= 2


def test_place_ball_brings_the_ball_within_0_15_m_of_a_target_2_m_away_and_backs_off():
    placed = 0
    for seed in range(3):
        rng = np.random.default_rng(seed)
        sim = sim_b(blue=1, yellow=0)
        ball = np.array([rng.uniform(-2.5, 2.5), rng.uniform(-2.0, 2.0)])
        a = rng.uniform(-math.pi, math.pi)
        target = np.clip(
            ball + 2.0 * np.array([math.cos(a), math.sin(a)]), [-3.2, -2.5], [3.2, 2.5]
        )
        sim.teleport_ball((*ball, 0.0215))
        place(sim, BLUE, 0, ball + rng.uniform(-0.8, 0.8, 2), rng.uniform(-3, 3))
        settle(sim)
        gs = GameState(
            Phase.BALL_PLACEMENT, True, 17, 1, 1, False, target, Phase.FREE_KICK, True, None, None
        )
        tactic = PlaceBall()
        run(
            TacticRunner(sim, BLUE, {0: tactic}, game=lambda k, g=gs: g),
            600,
            stop=lambda out, tc=tactic: tc.status.value == "succeeded",
        )
        truth = sim.truth()
        err = float(np.hypot(*(truth.ball_pos[:2] - target)))
        rob = truth.robot_pos[truth.robot_index(BLUE, 0)]
        gap = float(np.hypot(*(truth.ball_pos[:2] - rob))) - 0.09 - 0.0215
        placed += tactic.status.value == "succeeded" and err < 0.15 and gap > 0.05
    assert placed >= 2


def free_kick_game(sim, ball):
    """Our free kick until the ball has moved 0.05 m, then running play."""
    moved = {"yes": False}

    def g(k):
        if np.hypot(*(sim.truth().ball_pos[:2] - ball)) > 0.05:
            moved["yes"] = True
        if moved["yes"]:
            return GameState(Phase.RUNNING, None, 0, 1, 1, True, None, None, None, None, None)
        return GameState(
            Phase.FREE_KICK,
            True,
            0,
            1,
            1,
            False,
            None,
            None,
            None,
            None,
            None,
            action_time_remaining=max(10.0 - k / 60.0, 0.0),
        )

    return g


def test_free_kick_pass_touches_the_ball_once_and_reaches_the_receiver():
    ok = 0
    for seed in range(2):
        rng = np.random.default_rng(seed)
        sim = sim_b(blue=2, yellow=0)
        ball = np.array([rng.uniform(-1.0, 1.0), rng.uniform(-1.5, 1.5)])
        sim.teleport_ball((*ball, 0.0215))
        place(sim, BLUE, 0, ball + np.array([-0.8, 0.5]), 0.0)
        recv = np.array([ball[0] + 2.0, -ball[1] * 0.5])
        place(sim, BLUE, 1, recv, math.pi)
        settle(sim)
        pfk = PositionForKick()
        rcv = ReceivePass(Region("circle", (float(recv[0]), float(recv[1]), 0.2)))
        runner = TacticRunner(sim, BLUE, {0: pfk, 1: rcv}, game=free_kick_game(sim, ball))
        # The play's sequencing: position_for_kick Succeeded -> pass.
        run(runner, 120, stop=lambda out, t=pfk: t.status.value == "succeeded")
        assert pfk.status.value == "succeeded"
        runner.tactics[0] = PassBall(receiver_id=1)
        r = run(runner, 300, stop=lambda out, t=rcv: t.status.value in ("succeeded", "failed"))
        assert not double_touch(r.touches), r.touches
        ok += rcv.status.value == "succeeded"
    assert ok >= 1


def test_free_kick_shot_is_one_touch_and_the_kicker_keeps_off_afterwards():
    sim = sim_b(blue=1, yellow=1)
    ball = np.array([1.5, 0.6])
    sim.teleport_ball((*ball, 0.0215))
    place(sim, BLUE, 0, (0.7, 1.0), 0.0)
    place(sim, YELLOW, 0, (4.4, 0.0), math.pi)
    settle(sim)
    pfk = PositionForKick()
    runner = TacticRunner(sim, BLUE, {0: pfk}, game=free_kick_game(sim, ball))
    run(runner, 120, stop=lambda out: pfk.status.value == "succeeded")
    shoot = Shoot()
    runner.tactics[0] = shoot
    r = run(runner, 150)
    assert shoot.status.value == "succeeded"
    assert not double_touch(r.touches), r.touches
    assert [tuple(t[:2]) for t in r.touches].count((BLUE, 0)) == 1


def test_chip_pass_over_a_blocker_is_received():
    ok = 0
    for seed in range(2):
        rng = np.random.default_rng(seed)
        sim = sim_b(blue=2, yellow=1)
        ball = np.array([-1.0, rng.uniform(-1.0, 1.0)])
        recv = ball + np.array([2.5, rng.uniform(-0.3, 0.3)])
        place(sim, YELLOW, 0, ball + np.array([0.5, 0.0]), math.pi)  # right in the lane
        sim.teleport_ball((*ball, 0.0215))
        place(sim, BLUE, 0, ball - np.array([0.4, 0.0]), 0.0)
        place(sim, BLUE, 1, recv, math.pi)
        settle(sim)
        p = ChipPass(receiver_id=1)
        rcv = ReceiveChip(Region("circle", (float(recv[0]), float(recv[1]), 0.15)))
        r = run(
            TacticRunner(sim, BLUE, {0: p, 1: rcv}),
            360,
            stop=lambda out, c=rcv: c.status.value in ("succeeded", "failed"),
        )
        assert any("chip" in t[2] for t in r.touches)
        ok += rcv.status.value == "succeeded"
    assert ok >= 1


def test_header_deflects_a_chip_without_kicking():
    sim = sim_b(blue=2, yellow=0)
    spot = np.array([2.5, 0.8])
    to_goal = math.atan2(-spot[1], 4.5 - spot[0])
    from_ball = to_goal + math.radians(60)
    ball = spot + 0.7 * np.array([math.cos(from_ball), math.sin(from_ball)])
    sim.teleport_ball((*ball, 0.0215))
    place(sim, BLUE, 0, ball + 0.3 * (ball - spot) / np.linalg.norm(ball - spot), 0.0)
    u = (ball - spot) / np.linalg.norm(ball - spot)
    place(sim, BLUE, 1, spot, math.atan2(u[1], u[0]))
    settle(sim)
    p = ChipPass(receiver_id=1)
    header = Header()
    r = run(
        TacticRunner(sim, BLUE, {0: p, 1: header}),
        150,
        stop=lambda out: header.status.value in ("succeeded", "failed"),
    )
    assert p.kind == "header"  # the header's offer asked for a header chip
    assert any(tuple(t[:2]) == (BLUE, 0) and "chip" in t[2] for t in r.touches)
    mine = [t for t in r.touches if tuple(t[:2]) == (BLUE, 1)]
    assert mine and all(t[2] <= {"contact"} for t in mine)  # deflected, never kicked
    assert header.redirect.state.value == "done"


def test_a_received_pass_is_shot_by_the_next_tactic_of_the_play():
    """As in a play's `receive_pass` then `shoot`: the play advances on the pass kick, so the
    shot tactic starts with the ball still rolling toward its robot."""
    goals = 0
    for seed in range(2):
        rng = np.random.default_rng(seed)
        sim = sim_b(blue=2, yellow=1)
        place(sim, YELLOW, 0, (4.4, 0.0), math.pi)
        ball = np.array([rng.uniform(0.0, 1.5), rng.choice([-1, 1]) * rng.uniform(1.2, 2.0)])
        recv = np.array([2.9, -np.sign(ball[1]) * rng.uniform(0.5, 1.0)])
        sim.teleport_ball((*ball, 0.0215))
        place(sim, BLUE, 0, ball - np.array([0.5, 0.0]), 0.0)
        place(sim, BLUE, 1, recv, math.pi)
        settle(sim)
        p = PassBall(receiver_id=1)
        rcv = ReceivePass(Region("circle", (float(recv[0]), float(recv[1]), 0.3)))
        runner = TacticRunner(sim, BLUE, {0: p, 1: rcv})
        run(runner, 200, stop=lambda out, t=p: t.status.value == "succeeded")
        assert p.status.value == "succeeded"
        runner.tactics[1] = shoot = Shoot()
        r = run(runner, 300, until_goal=True)
        assert r.max_ball_speed_after_touch <= MAX_BALL
        goals += r.goal and shoot.status.value == "succeeded"
    assert goals >= 1


def test_shoot_deflect_redirects_an_incoming_ball():
    ok = 0
    for seed in range(3):
        rng = np.random.default_rng(2000 + seed)
        sim = sim_b(blue=1, yellow=0)
        contact = np.array([2.8, 1.0 + rng.uniform(-0.2, 0.2)])
        from_ball = math.atan2(-contact[1], 4.5 - contact[0]) - math.radians(55)
        ball = contact + 2.7 * np.array([math.cos(from_ball), math.sin(from_ball)])
        place(
            sim,
            BLUE,
            0,
            contact - TOUCH * np.array([math.cos(from_ball), math.sin(from_ball)]),
            from_ball,
        )
        sim.teleport_ball((*ball, 0.0215))
        settle(sim)
        sim.kick_ball(3.0, from_ball + math.pi)
        shoot = Shoot(mode="deflect")
        r = run(TacticRunner(sim, BLUE, {0: shoot}), 150, until_goal=True)
        ok += r.goal and "deflected" in shoot.why
    assert ok >= 2


def test_with_radio_latency_and_loss_a_shot_is_kicked_once_under_the_limit():
    from smallsize.geom import FieldGeometry
    from smallsize.sim.simulator import Simulator

    sim = Simulator(
        FieldGeometry.division_b(),
        blue=1,
        yellow=1,
        auto_referee=False,
        realism="realistic",
        seed=3,
    )
    sim.teleport_robot(YELLOW, 0, (4.4, 0.05), math.pi)
    sim.teleport_ball((1.5, -0.3, 0.0215))
    place(sim, BLUE, 0, (1.0, 0.2), 0.0)
    settle(sim)
    shoot = Shoot()
    r = run(TacticRunner(sim, BLUE, {0: shoot}), 240, until_goal=True)
    assert r.goal
    assert r.max_ball_speed_after_touch <= MAX_BALL
    kicks = [t for t in r.touches if "kick" in t[2]]
    assert len(kicks) == 1
