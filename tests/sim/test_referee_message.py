"""The referee's cached message: every frame a new message equal to one built from scratch."""

import numpy as np
from test_referee_support import Ref, playing_world

from smallsize.geom import FieldGeometry
from smallsize.sim.referee import PLACEMENT
from smallsize.sim.simulator import Simulator
from smallsize.sim.truth import BLUE, YELLOW
from smallsize.world.command import RobotCommand


def _from_scratch(ref) -> Ref:
    """The Referee message of the referee's current state, built field by field."""
    m = Ref()
    m.source_identifier = ref.config.source_identifier
    m.packet_timestamp = ref._us(ref._t if ref._t is not None else 0.0)
    m.stage = ref._stage
    m.stage_time_left = int(round(ref._stage_left * 1e6))
    m.command = ref._command
    m.command_counter = ref._counter
    m.command_timestamp = ref._us(ref._command_t)
    for info, team in ((m.yellow, YELLOW), (m.blue, BLUE)):
        tm = ref._teams[team]
        info.name = tm.name
        info.score = tm.score
        info.red_cards = tm.red_cards
        info.yellow_card_times.extend(max(int(round(c * 1e6)), 0) for c in tm.card_times)
        info.yellow_cards = tm.yellow_cards
        info.timeouts = 4
        info.timeout_time = 300_000_000
        info.goalkeeper = max(int(tm.goalkeeper), 0)
        info.foul_counter = len(tm.fouls)
        info.ball_placement_failures = tm.placement_failures
        info.ball_placement_failures_reached = (
            tm.placement_failures >= ref.config.max_placement_failures
        )
        info.can_place_ball = ref._may_place(team) and ref.config.placement == "team"
        info.max_allowed_bots = ref._max_allowed(team)
    if ref._command in PLACEMENT and ref._target is not None:
        m.designated_position.x = ref._target[0] * 1000.0
        m.designated_position.y = ref._target[1] * 1000.0
    m.blue_team_on_positive_half = ref._blue_positive
    if (nxt := ref._next_command()) is not None:
        m.next_command = nxt
    m.game_events.extend(ref._game_events)
    m.current_action_time_remaining = (
        int(round(ref._action_left * 1e6)) if ref._action_active else 0
    )
    m.status_message = ref._status
    return m


def test_every_frame_a_new_message_equal_to_a_fresh_build():
    sim = Simulator(FieldGeometry.division_b(), blue=6, yellow=6, seed=3, realism="realistic")
    rng = np.random.default_rng(3)
    previous, seen = None, set()
    for k in range(2400):
        if k % 20 == 0:
            cmds = {
                team: [
                    RobotCommand(
                        i,
                        forward=float(rng.uniform(-2, 2)),
                        left=float(rng.uniform(-2, 2)),
                        angular=float(rng.uniform(-4, 4)),
                        kick_speed=float(rng.uniform(2, 7)) if rng.random() < 0.3 else 0.0,
                    )
                    for i in range(6)
                ]
                for team in (BLUE, YELLOW)
            }
        msg = sim.step(cmds).referee
        assert msg == _from_scratch(sim.referee)
        assert msg is not previous
        seen.add(
            (msg.stage, msg.command, len(msg.game_events) > 0, len(msg.yellow.yellow_card_times))
        )
        previous = msg
    assert len(seen) > 5  # stages, commands, events and cards all came and went


def test_message_follows_score_command_and_stage_and_old_ones_stay():
    w = playing_world()
    before = w.msg
    assert before.stage == Ref.NORMAL_FIRST_HALF and before.command == Ref.NORMAL_START
    attack = w.ref.own_goal_sign(BLUE)  # yellow shoots at the blue goal from 1 m
    w.place_ball(attack * (w.field.half_length - 1.0), 0.2)
    w.kick(YELLOW, 2, (attack * 4.0, 0.0, 0.0))
    w.run_until(lambda u: u.message.command == Ref.STOP, 2.0)
    assert w.msg.yellow.score == 1 and w.msg.command == Ref.STOP
    assert w.msg == _from_scratch(w.ref)
    # a message handed out earlier is not changed by later frames
    assert before.yellow.score == 0 and before.command == Ref.NORMAL_START
