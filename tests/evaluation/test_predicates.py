"""World predicates: each one true and false in constructed worlds, possession hysteresis."""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest

from smallsize.evaluation.predicates import (
    Possession,
    PossessionParams,
    PossessionTracker,
    WorldPredicates,
    game_state_predicate,
)
from smallsize.geom import FieldGeometry
from smallsize.strategy import (
    GAME_STATE_PREDICATES,
    PlaySelector,
    PredicateSpec,
    default_predicate_registry,
)
from smallsize.world.game_state import GameState, Phase
from smallsize.world.state import BallState, RobotState, WorldState

FIELD = FieldGeometry.division_b()  # 9 x 6 m, goal 1.0 m wide
DT = 1.0 / 60.0
R = FIELD.ball_radius


def bot(rid: int, x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> RobotState:
    return RobotState(rid, np.array([x, y]), 0.0, np.array([vx, vy]), 0.0)


def world(
    ball=(0.0, 0.0),
    vel=(0.0, 0.0),
    ours=(),
    theirs=(),
    t: float = 0.0,
    z: float = R,
    carrier=None,
) -> WorldState:
    b = BallState(np.array([ball[0], ball[1], z]), np.array([vel[0], vel[1], 0.0]), carrier=carrier)
    return WorldState(t=t, field=FIELD, ball=b, ours=tuple(ours), theirs=tuple(theirs))


def game(phase=Phase.RUNNING, ours=None, our_goalie=None, their_goalie=None) -> GameState:
    return GameState(
        phase, ours, 0, 0, 0, phase is Phase.RUNNING, None, None, None, our_goalie, their_goalie
    )


def preds(w: WorldState, g: GameState | None = None) -> WorldPredicates:
    wp = WorldPredicates()
    wp.update(w, g if g is not None else game())
    return wp


# Binding -----------------------------------------------------------------------------------


def test_every_registered_predicate_has_an_implementation_and_answers():
    wp = preds(world(ours=[bot(1, -1, 0)], theirs=[bot(2, 1, 0)]))
    ev = wp.evaluator()
    for spec in default_predicate_registry():
        args = tuple(1.0 for _ in spec.params)
        assert isinstance(ev(spec.name, args), bool), spec.name


def test_a_registered_predicate_without_implementation_is_an_error_at_construction():
    reg = default_predicate_registry()
    reg.register(PredicateSpec("ball_spinning", doc="made up"))
    with pytest.raises(ValueError, match="ball_spinning"):
        WorldPredicates(registry=reg)
    wp = WorldPredicates(registry=reg, extra={"ball_spinning": lambda: True})
    wp.update(world(), game())
    assert wp.holds("ball_spinning")


def test_a_smaller_registry_binds_only_its_names():
    reg = default_predicate_registry()
    reg.remove("midfield")
    wp = WorldPredicates(registry=reg)
    wp.update(world(), game())
    with pytest.raises(KeyError):
        wp.holds("midfield")


def test_evaluating_before_the_first_update_is_a_clear_error():
    with pytest.raises(RuntimeError, match="update"):
        WorldPredicates().holds("offense")


# Game state --------------------------------------------------------------------------------


@pytest.mark.parametrize("phase,ours", list(itertools.product(list(Phase), (True, False, None))))
def test_exactly_one_game_state_predicate_holds(phase, ours):
    wp = preds(world(), game(phase, ours))
    true = [n for n in GAME_STATE_PREDICATES if wp.holds(n)]
    assert len(true) == 1
    assert true[0] == game_state_predicate(game(phase, ours))


@pytest.mark.parametrize(
    "phase,ours,name",
    [
        (Phase.HALT, None, "halt"),
        (Phase.STOP, None, "stop"),
        (Phase.RUNNING, None, "normal_play"),
        (Phase.TIMEOUT, True, "team_timeout"),
        (Phase.TIMEOUT, False, "team_timeout"),
        (Phase.KICKOFF_PREPARE, True, "our_kickoff"),
        (Phase.KICKOFF, True, "our_kickoff"),
        (Phase.KICKOFF_PREPARE, False, "their_kickoff"),
        (Phase.FREE_KICK, True, "our_freekick"),
        (Phase.FREE_KICK, False, "their_freekick"),
        (Phase.PENALTY_PREPARE, True, "our_penalty"),
        (Phase.PENALTY, False, "their_penalty"),
        (Phase.BALL_PLACEMENT, True, "our_ball_placement"),
        (Phase.BALL_PLACEMENT, False, "their_ball_placement"),
        (Phase.FREE_KICK, None, "stop"),  # a restart without a side behaves as STOP
    ],
)
def test_game_state_names(phase, ours, name):
    assert game_state_predicate(game(phase, ours)) == name


# Possession --------------------------------------------------------------------------------


def run(tracker: PossessionTracker, frames, t0: float = 0.0) -> list[Possession]:
    """Feed world builders (t -> WorldState) one frame each; the states seen."""
    out = []
    for i, make in enumerate(frames):
        out.append(tracker.update(make(t0 + i * DT)).state)
    return out


def at_our_robot(t, d=0.10, ball_vel=(0.0, 0.0)):
    return world(ball=(d, 0.0), vel=ball_vel, ours=[bot(1, 0, 0)], theirs=[bot(7, 2, 0)], t=t)


def test_possession_needs_the_claim_to_last_gain_time():
    tr = PossessionTracker()
    states = run(tr, [at_our_robot] * 5)
    assert states[0] is Possession.LOOSE  # one frame is not enough
    assert states[3] is Possession.OURS  # 3 frames later = 0.05 s
    assert states[-1] is Possession.OURS


def test_a_one_frame_blip_does_not_change_possession():
    tr = PossessionTracker()
    run(tr, [at_our_robot] * 6)

    def theirs_close(t):  # an opponent's centre 0.05 m nearer than ours, for one frame
        return world(ball=(0.10, 0.0), ours=[bot(1, -0.02, 0)], theirs=[bot(7, 0.17, 0)], t=t)

    states = run(tr, [theirs_close, at_our_robot, at_our_robot], t0=6 * DT)
    assert states == [Possession.OURS] * 3


def test_possession_does_not_flicker_with_noise_at_the_threshold():
    """The ball jitters around gain_distance: at most one change over 2 s."""
    tr = PossessionTracker()
    rng = np.random.default_rng(3)
    states = []
    for i in range(120):
        d = 0.14 + rng.normal(0.0, 0.03)
        states.append(tr.update(at_our_robot(i * DT, d=d)).state)
    changes = sum(a is not b for a, b in itertools.pairwise(states))
    assert changes <= 1
    assert states[-1] is Possession.OURS


def test_a_dribble_bounce_inside_lose_distance_keeps_the_ball():
    tr = PossessionTracker()
    run(tr, [at_our_robot] * 6)
    bounce = [lambda t: at_our_robot(t, d=0.25)] * 30  # 0.5 s with the ball 0.25 m ahead
    assert set(run(tr, bounce, t0=6 * DT)) == {Possession.OURS}


def test_the_ball_leaving_the_holder_becomes_loose_after_lose_time():
    tr = PossessionTracker()
    run(tr, [at_our_robot] * 6)
    away = [lambda t: at_our_robot(t, d=0.5)] * 10
    states = run(tr, away, t0=6 * DT)
    assert states[0] is Possession.OURS  # not at once
    assert states[5] is Possession.OURS  # 0.083 s
    assert states[6] is Possession.LOOSE  # 0.1 s
    assert states[-1] is Possession.LOOSE


def test_a_kicked_ball_stops_holding_at_once_even_close_to_the_robot():
    tr = PossessionTracker()
    run(tr, [at_our_robot] * 6)
    kicked = [lambda t: at_our_robot(t, d=0.15, ball_vel=(4.0, 0.0))] * 8
    states = run(tr, kicked, t0=6 * DT)
    assert states[-1] is Possession.LOOSE


def test_carrier_from_perception_counts_at_once():
    tr = PossessionTracker()
    w = world(ball=(3.0, 0.0), theirs=[bot(4, 2.9, 0)], ours=[bot(1, 0, 0)], carrier=(False, 4))
    assert tr.update(w).state is Possession.THEIRS


def test_the_other_team_takes_the_ball_only_when_clearly_nearer():
    tr = PossessionTracker()
    run(tr, [at_our_robot] * 6)

    def duel(t):  # both 0.11 m from the ball: contested, the holder keeps it
        return world(ball=(0.11, 0.0), ours=[bot(1, 0.0, 0)], theirs=[bot(7, 0.22, 0)], t=t)

    assert set(run(tr, [duel] * 20, t0=6 * DT)) == {Possession.OURS}

    def stolen(t):  # theirs at 0.10 m, ours pushed away to 0.2 m
        return world(ball=(0.10, 0.0), ours=[bot(1, -0.10, 0)], theirs=[bot(7, 0.20, 0)], t=t)

    states = run(tr, [stolen] * 6, t0=26 * DT)
    assert states[0] is Possession.OURS
    assert states[-1] is Possession.THEIRS


def test_a_loose_duel_is_nobodys_ball():
    tr = PossessionTracker()

    def duel(t):
        return world(ball=(0.11, 0.0), ours=[bot(1, 0.0, 0)], theirs=[bot(7, 0.22, 0)], t=t)

    assert set(run(tr, [duel] * 10)) == {Possession.LOOSE}


def test_a_ball_in_the_air_or_rolling_past_is_not_controlled():
    tr = PossessionTracker()
    high = [lambda t: world(ball=(0.1, 0), ours=[bot(1, 0, 0)], t=t, z=0.3)] * 10
    assert set(run(tr, high)) == {Possession.LOOSE}
    fast = [lambda t: world(ball=(0.1, 0), vel=(0, 3.0), ours=[bot(1, 0, 0)], t=t)] * 10
    assert set(run(tr, fast, t0=1.0)) == {Possession.LOOSE}


def test_possession_predicates_follow_the_tracker_and_exactly_one_holds():
    wp = WorldPredicates()
    g = game()
    for i in range(6):
        wp.update(at_our_robot(i * DT), g)
        names = [n for n in ("our_ball", "their_ball", "loose_ball") if wp.holds(n)]
        assert len(names) == 1
    assert wp.holds("our_ball") and wp.holds("offense") and not wp.holds("defense")
    for i in range(6, 12):
        wp.update(world(ball=(2.1, 0), ours=[bot(1, 0, 0)], theirs=[bot(7, 2.2, 0)], t=i * DT), g)
    assert wp.holds("their_ball") and wp.holds("defense") and not wp.holds("offense")


def test_a_shared_tracker_is_used_by_the_predicates():
    tr = PossessionTracker(PossessionParams(gain_time=0.0))
    wp = WorldPredicates(tracker=tr)
    wp.update(at_our_robot(0.0), game())
    assert tr.state is Possession.OURS and wp.holds("our_ball")


# Offense / defense -------------------------------------------------------------------------


def test_loose_ball_offense_when_we_reach_it_first():
    wp = preds(world(ball=(0, 0), ours=[bot(1, -0.8, 0)], theirs=[bot(7, 2.0, 0)]))
    assert wp.holds("loose_ball") and wp.holds("offense") and not wp.holds("defense")
    wp = preds(world(ball=(0, 0), ours=[bot(1, -2.0, 0)], theirs=[bot(7, 0.8, 0)]))
    assert wp.holds("loose_ball") and wp.holds("defense") and not wp.holds("offense")


def test_the_race_follows_the_moving_ball():
    """The ball rolls away from the opponent behind it towards our robot: offense."""
    w = world(ball=(0, 0), vel=(3.0, 0.0), ours=[bot(1, 2.0, 0.3)], theirs=[bot(7, -0.6, 0)])
    assert preds(w).holds("offense")
    still = world(ball=(0, 0), ours=[bot(1, 2.0, 0.3)], theirs=[bot(7, -0.6, 0)])
    assert preds(still).holds("defense")


def test_a_tied_race_keeps_the_previous_answer():
    wp = WorldPredicates()
    g = game()
    wp.update(world(ball=(0, 0), ours=[bot(1, -0.5, 0)], theirs=[bot(7, 2.0, 0)]), g)
    assert wp.holds("offense")
    # Now they are a hair nearer (well inside the 0.1 s race margin): still offense.
    tie = world(ball=(0, 0), ours=[bot(1, -1.0, 0)], theirs=[bot(7, 0.98, 0)], t=DT)
    wp.update(tie, g)
    assert wp.holds("offense")
    wp2 = WorldPredicates()
    wp2.update(world(ball=(0, 0), ours=[bot(1, -2.0, 0)], theirs=[bot(7, 0.5, 0)]), g)
    wp2.update(tie, g)
    assert wp2.holds("defense")


def test_a_ball_that_just_left_us_stays_offense_in_a_tied_race():
    wp = WorldPredicates()
    for i in range(6):
        wp.update(at_our_robot(i * DT), game())
    assert wp.holds("our_ball")
    # Loose now, and the race is a tie: the offense we had stands.
    tie = [bot(1, -1.0, 0)], [bot(7, 0.98, 0)]
    for i in range(6, 14):
        wp.update(world(ball=(0, 0), ours=tie[0], theirs=tie[1], t=i * DT), game())
    assert wp.holds("loose_ball") and wp.holds("offense")


def test_offense_without_opponents_and_defense_without_robots():
    assert preds(world(ours=[bot(1, -3, 0)])).holds("offense")
    assert preds(world(theirs=[bot(1, -3, 0)])).holds("defense")


# Ball regions ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "x,their_side,our_side,midfield",
    [
        (2.0, True, False, False),
        (-2.0, False, True, False),
        (1.4, True, False, True),  # |x| < 4.5 / 3 = 1.5
        (-1.4, False, True, True),
        (0.0, False, False, True),  # the halfway line is on neither side
        (1.6, True, False, False),
    ],
)
def test_sides_and_midfield(x, their_side, our_side, midfield):
    wp = preds(world(ball=(x, 0.5)))
    assert wp.holds("their_side") is their_side
    assert wp.holds("our_side") is our_side
    assert wp.holds("midfield") is midfield


@pytest.mark.parametrize(
    "x,y,ours,theirs",
    [
        (-4.0, 2.5, True, False),
        (-4.0, -1.1, True, False),  # |y| > 0.5 + 0.5 wide of the goal
        (-4.0, 0.9, False, False),  # in front of the goal mouth
        (-2.3, 2.5, True, False),  # within 9/4 = 2.25 m of the goal line
        (-2.0, 2.5, False, False),
        (-4.6, 2.5, True, False),  # over the goal line still counts
        (4.0, -2.5, False, True),
        (2.0, 2.5, False, False),
        (0.0, 2.9, False, False),
    ],
)
def test_corners(x, y, ours, theirs):
    wp = preds(world(ball=(x, y)))
    assert wp.holds("in_our_corner") is ours
    assert wp.holds("in_their_corner") is theirs


def test_ball_coordinate_thresholds_in_metres():
    wp = preds(world(ball=(1.2, -0.7)))
    assert wp.holds("ball_x_gt", 1.0) and not wp.holds("ball_x_gt", 1.5)
    assert wp.holds("ball_x_lt", 1.5) and not wp.holds("ball_x_lt", 1.0)
    assert wp.holds("ball_absy_gt", 0.5) and not wp.holds("ball_absy_gt", 0.8)
    assert wp.holds("ball_absy_lt", 0.8) and not wp.holds("ball_absy_lt", 0.5)
    ev = wp.evaluator()
    assert ev("ball_x_gt", (-3.0,)) and not ev("ball_x_lt", (-3.0,))


def test_near_their_goal_is_the_distance_to_their_goal_centre():
    # Division B: their goal centre at (4.5, 0).
    wp = preds(world(ball=(3.0, 1.2)))  # 1.92 m away
    assert wp.holds("near_their_goal", 2.0) and not wp.holds("near_their_goal", 1.9)
    assert not preds(world(ball=(math.nan, 0.0))).holds("near_their_goal", 100.0)


def test_near_their_goal_is_about_their_goal_not_ours():
    # The mirror image of the ball above, 1.92 m from our goal centre: far from theirs.
    assert not preds(world(ball=(-3.0, 1.2))).holds("near_their_goal", 2.0)
    assert preds(world(ball=(-3.0, 1.2))).holds("near_their_goal", 7.6)  # 7.59 m away
    # Division A: their goal centre at (6, 0).
    fa = FieldGeometry.division_a()
    b = BallState(np.array([4.5, 0.0, R]), np.zeros(3))
    wp = WorldPredicates()
    wp.update(WorldState(t=0.0, field=fa, ball=b, ours=(), theirs=()), game())
    assert wp.holds("near_their_goal", 1.6) and not wp.holds("near_their_goal", 1.4)


def test_a_non_finite_ball_makes_every_region_false_without_crashing():
    wp = preds(world(ball=(math.nan, 0.0), ours=[bot(1, 0, 0)], theirs=[bot(2, 1, 0)]))
    for name in ("their_side", "our_side", "midfield", "in_our_corner", "in_their_corner"):
        assert not wp.holds(name)
    assert not wp.holds("ball_x_gt", -10.0) and not wp.holds("ball_absy_lt", 10.0)


# Counts ------------------------------------------------------------------------------------


def test_n_opponents_our_side_counts_strictly_negative_x_without_their_goalie():
    theirs = [bot(0, -1.0, 0), bot(1, -0.5, 1), bot(2, -2.0, -1), bot(3, 1.0, 0), bot(4, 0.0, 0)]
    wp = preds(world(theirs=theirs), game(their_goalie=9))
    assert wp.holds("n_opponents_our_side", 3) and not wp.holds("n_opponents_our_side", 4)
    assert wp.holds("n_opponents_our_side", 0)
    # Robot 0 is their goalie (the referee says so): it does not count.
    wp = preds(world(theirs=theirs), game(their_goalie=0))
    assert wp.holds("n_opponents_our_side", 2) and not wp.holds("n_opponents_our_side", 3)


# Debug and the play selector ---------------------------------------------------------------


def test_debug_is_json_and_explains_possession():
    wp = WorldPredicates()
    assert wp.debug() == {"updated": False}
    for i in range(5):
        wp.update(at_our_robot(i * DT), game(Phase.RUNNING))
    d = wp.debug()
    json.dumps(d)
    assert d["game_state"] == "normal_play" and d["possession"] == "ours"
    assert d["possession_detail"]["ours"]["robot"] == 1
    assert set(d["regions"]) == {
        "their_side",
        "our_side",
        "midfield",
        "in_our_corner",
        "in_their_corner",
    }


def test_the_default_playbook_selects_with_these_predicates():
    from smallsize.strategy import DEFAULT_PLAYBOOK, load_playbook

    book = load_playbook(DEFAULT_PLAYBOOK)
    sel = PlaySelector(book, np.random.default_rng(0))
    wp = WorldPredicates()
    ours = [bot(i, -1.0 - 0.5 * i, 0.3 * i) for i in range(6)]
    theirs = [bot(i, 1.0 + 0.5 * i, -0.3 * i) for i in range(6)]
    for phase, ours_flag in [(Phase.RUNNING, None), (Phase.FREE_KICK, True), (Phase.STOP, None)]:
        g = game(phase, ours_flag, our_goalie=0, their_goalie=5)
        wp.update(world(ball=(-0.8, 0.0), ours=ours, theirs=theirs), g)
        dec = sel.update(
            0.0, wp.evaluator(), game_state=wp.game_state, state_changed=True, n_field_robots=5
        )
        assert dec.play is not None
        assert "predicate_errors" not in dec.debug
