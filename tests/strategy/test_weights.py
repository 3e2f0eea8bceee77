"""Adaptive weights: the update rule, the credit rules and their timing, save and load."""

from __future__ import annotations

import json

import numpy as np
import pytest
from strategy_helpers import FakeWorld, make_playbook

from smallsize.strategy import (
    CreditEvent,
    PlaySelector,
    PlayStatus,
    PlayWeights,
    SelectionParams,
    parse_playbook,
)

PLAYS = {
    "a.ply": "PLAY Attack\nAPPLICABLE normal_play offense\nROLE 1\n  shoot\n",
    "b.ply": "PLAY Counter\nAPPLICABLE normal_play offense\nROLE 1\n  shoot\n",
    "s.ply": "PLAY Stop\nAPPLICABLE stop\nROLE 1\n  stop\n",
    "k.ply": "PLAY Kick\nAPPLICABLE our_freekick\nTIMEOUT 3\nROLE 1\n  position_for_kick\n"
    "  shoot\n",
}
BOOK = "1 Attack\n0 Counter\n1 Stop\n1 Kick\nOROLE 8 goalie\nFILL mark 8 ball\nFILL block\n"


@pytest.mark.parametrize(
    ("status", "factor"),
    [
        (PlayStatus.SUCCEEDED, 4.0),
        (PlayStatus.FAILED, 0.25),
        (PlayStatus.COMPLETED, 4 / 3),
        (PlayStatus.ABORTED, 0.75),
    ],
)
def test_each_outcome_multiplies_the_weight(status, factor):
    w = PlayWeights({"p": 2.0})
    assert w.apply("p", status) == pytest.approx(2.0 * factor)
    assert getattr(w.record("p"), status.value) == 1


def test_weight_follows_the_formula():
    w = PlayWeights({"p": 0.5})
    for st in ["succeeded"] * 3 + ["failed"] + ["completed"] * 2 + ["aborted"] * 5:
        w.apply("p", PlayStatus(st))
    expect = 0.5 * 4.0 ** (3 - 1) * (4 / 3) ** (2 - 5)
    assert w.weight("p") == pytest.approx(expect)
    assert w.record("p").formula() == pytest.approx(expect)


def test_weights_are_clamped_and_recover():
    w = PlayWeights({"p": 1.0, "off": 0.0}, min_ratio=1 / 16, max_ratio=16)
    for _ in range(10):
        w.apply("p", PlayStatus.FAILED)
    assert w.weight("p") == 1 / 16  # never vanishes
    w.apply("p", PlayStatus.SUCCEEDED)
    assert w.weight("p") == pytest.approx(0.25)  # one success is felt at once
    for _ in range(10):
        w.apply("p", PlayStatus.SUCCEEDED)
    assert w.weight("p") == 16
    w.apply("off", PlayStatus.SUCCEEDED)
    assert w.weight("off") == 0.0  # a disabled play stays disabled


def make(seed=0, **kw) -> PlaySelector:
    return PlaySelector(
        make_playbook(PLAYS, BOOK), np.random.default_rng(seed), SelectionParams(**kw)
    )


def run_open_play(sel, w, t0, t1, dt=0.1):
    t = t0
    while t < t1 - 1e-9:
        t = round(t + dt, 6)
        sel.update(t, w, normal_play=True)
    return t


def test_goal_for_credits_the_current_play_after_two_seconds():
    sel, w = make(), FakeWorld()
    sel.update(0.0, w, normal_play=True)
    run_open_play(sel, w, 0.0, 2.5)
    assert sel.credit(CreditEvent.GOAL_FOR, 2.5) == "Attack"
    assert sel.weights.weight("Attack") == pytest.approx(4.0)
    assert sel.weights.record("Attack").succeeded == 1


def test_goal_against_soon_after_a_switch_credits_the_previous_play():
    sel, w = make(), FakeWorld()
    sel.update(0.0, w, normal_play=True)
    run_open_play(sel, w, 0.0, 3.0)
    sel.update(3.0, w, normal_play=True, state_changed=True)  # a new run (of Attack again)
    run_open_play(sel, w, 3.0, 4.5)  # current ran 1.5 s < 2.0: not responsible
    assert sel.responsible(4.5) is sel.history[-1]
    assert sel.credit("goal_against", 4.5) == "Attack"
    assert sel.weights.weight("Attack") == pytest.approx(0.25)


def test_previous_play_that_ended_too_long_ago_gets_nothing():
    # With the default 2.0 s windows the previous play always qualifies while the current one
    # has run under 2.0 s; a shorter window shows the cut-off.
    sel, w = make(responsible_max_runtime=1.0), FakeWorld()
    sel.update(0.0, w, normal_play=True)
    run_open_play(sel, w, 0.0, 3.0)
    sel.update(3.0, w, normal_play=True, state_changed=True)
    run_open_play(sel, w, 3.0, 3.5)
    assert sel.credit(CreditEvent.GOAL_FOR, 3.5) == "Attack"  # ended 0.5 s ago
    run_open_play(sel, w, 3.5, 4.5)
    assert sel.responsible(4.5) is None  # current ran 1.5 s, previous ended 1.5 s ago
    assert sel.credit(CreditEvent.GOAL_FOR, 4.5) is None
    assert sel.credits[-1]["why"] == "no responsible play"
    assert sel.weights.weight("Attack") == pytest.approx(4.0)


def test_no_play_before_the_first_is_responsible():
    sel, w = make(), FakeWorld()
    sel.update(0.0, w, normal_play=True)
    run_open_play(sel, w, 0.0, 1.5)
    assert sel.credit(CreditEvent.GOAL_AGAINST, 1.5) is None


def test_responsibility_window_is_normal_play_time():
    sel, w = make(), FakeWorld()
    sel.update(0.0, w, normal_play=True)
    run_open_play(sel, w, 0.0, 2.0)
    sel.update(2.0, w, normal_play=True, state_changed=True)
    run_open_play(sel, w, 2.0, 3.0)
    # ball out at 3.0: STOP (the Stop play cannot be responsible, it never saw normal play)
    w.state = "stop"
    sel.update(3.0, w, normal_play=False, state_changed=True)
    t = 3.0
    for _ in range(100):  # 10 s of STOP and placement before the free-kick command
        t += 0.1
        sel.update(t, w, normal_play=False)
    assert sel.current.play.name == "Stop" and sel.current.run_time(t) > 2.0
    assert sel.credit(CreditEvent.FREE_KICK_AGAINST, t) == "Attack"  # the 2.0-3.0 run
    assert sel.weights.weight("Attack") == pytest.approx(0.75)


def test_a_play_that_ran_under_a_second_gets_no_credit():
    sel, w = make(), FakeWorld()
    sel.update(0.0, w, normal_play=True)
    run_open_play(sel, w, 0.0, 0.8)
    sel.update(0.8, w, normal_play=True, state_changed=True)
    run_open_play(sel, w, 0.8, 1.5)
    assert sel.responsible(1.5).run_time(1.5) == pytest.approx(0.8)
    assert sel.credit(CreditEvent.GOAL_FOR, 1.5) is None
    assert sel.credits[-1]["applied"] is False and "< 1.0 s" in sel.credits[-1]["why"]
    assert sel.weights.weight("Attack") == 1.0


def test_restart_credit_rules():
    expect = {
        CreditEvent.PENALTY_FOR: 4.0,
        CreditEvent.PENALTY_AGAINST: 0.25,
        CreditEvent.FREE_KICK_FOR: 4 / 3,
        CreditEvent.FREE_KICK_AGAINST: 0.75,
        CreditEvent.GOAL_FOR: 4.0,
        CreditEvent.GOAL_AGAINST: 0.25,
    }
    for event, factor in expect.items():
        sel, w = make(), FakeWorld()
        sel.update(0.0, w, normal_play=True)
        run_open_play(sel, w, 0.0, 3.0)
        assert sel.credit(event, 3.0) == "Attack"
        assert sel.weights.weight("Attack") == pytest.approx(factor), event


def test_set_play_that_runs_into_open_play_is_credited_for_its_goal():
    sel, w = make(), FakeWorld(state="our_freekick")
    sel.update(0.0, w, normal_play=False)
    assert sel.current.play.name == "Kick"
    sel.update(3.0, w, normal_play=False, active_status="succeeded")  # ready: kick step
    w.state = "normal_play"
    sel.update(3.1, w, normal_play=True)  # the ball is in play (no state change signalled)
    sel.update(3.5, w, normal_play=True)
    assert sel.credit(CreditEvent.GOAL_FOR, 3.5) == "Kick"


def test_adaptation_off_keeps_the_priors():
    sel, w = make(adapt_weights=False), FakeWorld()
    sel.update(0.0, w, normal_play=True)
    run_open_play(sel, w, 0.0, 3.0)
    assert sel.credit(CreditEvent.GOAL_FOR, 3.0) is None
    assert sel.credits[-1]["why"] == "adaptation off"
    assert sel.weights.weight("Attack") == 1.0


def test_zero_weight_play_is_never_chosen():
    sel, w = make(), FakeWorld()
    for i in range(200):
        assert sel.update(i, w, normal_play=True, state_changed=True).play.name == "Attack"


def _trained() -> PlaySelector:
    sel, w = make(), FakeWorld()
    sel.update(0.0, w, normal_play=True)
    run_open_play(sel, w, 0.0, 3.0)
    sel.credit(CreditEvent.GOAL_FOR, 3.0)
    sel.credit(CreditEvent.FREE_KICK_AGAINST, 3.0)
    w.state = "stop"
    sel.update(3.0, w, normal_play=False, state_changed=True)
    return sel


def test_save_and_load_json_round_trip(tmp_path):
    sel = _trained()
    path = tmp_path / "weights.json"
    sel.save_weights(path)
    data = json.loads(path.read_text())
    assert data["plays"]["Attack"]["succeeded"] == 1 and data["plays"]["Attack"]["aborted"] == 1
    fresh = make()
    fresh.load_weights(path)
    assert fresh.weights.as_dict() == sel.weights.as_dict()
    assert fresh.weights.record("Attack") == sel.weights.record("Attack")


def test_save_and_load_playbook_format_round_trip(tmp_path):
    sel = _trained()
    path = tmp_path / "running.plb"
    sel.save_weights(path)
    text = path.read_text()
    assert "3 Attack  # w0 1" in text and "FILL mark 8 ball" in text
    # it is a valid playbook with the same plays, fill-ins and the learned weights
    book = parse_playbook(text, str(path), {p.name: p for p in sel.playbook.plays})
    assert book.fill and [c.name for c in book.fill] == ["mark", "block"]
    assert book.prior_weight("Attack") == pytest.approx(3.0)
    fresh = make()
    fresh.load_weights(path)
    assert fresh.weights.weight("Attack") == pytest.approx(3.0)
    assert fresh.weights.prior("Attack") == 1.0


def test_load_rejects_bad_files(tmp_path):
    sel = make()
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ValueError, match=r"bad\.json:1: not valid JSON"):
        sel.load_weights(bad)
    bad.write_text(
        json.dumps({"format": "smallsize-play-weights", "plays": {"Attack": {"weight": -1}}})
    )
    with pytest.raises(ValueError, match="weight must be a number >= 0"):
        sel.load_weights(bad)
    bad.write_text(json.dumps({"plays": {}}))
    with pytest.raises(ValueError, match="not a play-weights file"):
        sel.load_weights(bad)


def test_load_skips_plays_no_longer_in_the_playbook(tmp_path):
    sel = make()
    path = tmp_path / "w.json"
    path.write_text(
        json.dumps(
            {
                "format": "smallsize-play-weights",
                "version": 1,
                "plays": {"Gone": {"weight": 3.0}, "Attack": {"weight": 2.0, "succeeded": 1}},
            }
        )
    )
    sel.load_weights(path)
    assert sel.weights.weight("Attack") == 2.0 and "Gone" not in sel.weights
