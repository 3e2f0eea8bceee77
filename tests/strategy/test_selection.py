"""Play selection: roulette wheel, sequencing, DONE, TIMEOUT (normal play only), state changes."""

from __future__ import annotations

import numpy as np
import pytest
from strategy_helpers import FakeWorld, make_playbook

from smallsize.strategy import PlaySelector, PlayStatus, TacticStatus

PLAYS = {
    "a.ply": "PLAY A\nAPPLICABLE offense\nROLE 1\n  shoot\n",
    "b.ply": "PLAY B\nAPPLICABLE offense\nROLE 1\n  shoot\n",
    "c.ply": "PLAY C\nAPPLICABLE offense\nROLE 1\n  shoot\n",
    "d.ply": "PLAY D\nAPPLICABLE defense\nROLE 1\n  steal\n",
}
BOOK = "1 A\n2 B\n3 C\n10 D\n"


def selector(plays=PLAYS, book=BOOK, seed=1, **kw) -> PlaySelector:
    from smallsize.strategy import SelectionParams

    return PlaySelector(
        make_playbook(plays, book), np.random.default_rng(seed), SelectionParams(**kw)
    )


def test_roulette_proportions_follow_the_weights():
    sel = selector()
    w = FakeWorld()
    n = 12000
    counts = {"A": 0, "B": 0, "C": 0, "D": 0}
    for i in range(n):
        d = sel.update(i * 0.01, w, normal_play=True, state_changed=True)
        counts[d.play.name] += 1
    assert counts["D"] == 0  # not applicable, however heavy
    for name, expect in (("A", 1 / 6), ("B", 2 / 6), ("C", 3 / 6)):
        assert counts[name] / n == pytest.approx(expect, abs=0.015)


def test_selection_is_deterministic_for_a_seed():
    def run(seed):
        sel = selector(seed=seed)
        w = FakeWorld()
        return [
            sel.update(i, w, normal_play=True, state_changed=True).play.name for i in range(200)
        ]

    assert run(7) == run(7)
    assert run(7) != run(8)


class FixedDraw:
    def __init__(self, r):
        self.r = r

    def random(self):
        return self.r


@pytest.mark.parametrize(
    ("r", "chosen"),
    [(0.0, "A"), (1 / 6 - 1e-9, "A"), (1 / 6 + 1e-9, "B"), (0.5 + 1e-9, "C"), (0.999999, "C")],
)
def test_roulette_wheel_boundaries(r, chosen):
    sel = PlaySelector(make_playbook(PLAYS, BOOK), FixedDraw(r))
    assert sel.update(0.0, FakeWorld(), normal_play=True).play.name == chosen


def test_selection_debug_explains_the_choice():
    sel = PlaySelector(make_playbook(PLAYS, BOOK), FixedDraw(0.75))
    d = sel.update(0.0, FakeWorld(), normal_play=True)
    s = d.debug["selection"]
    assert s["reason"] == "no play" and s["chosen"] == "C"
    assert s["total_weight"] == 6.0 and s["draw"] == pytest.approx(4.5)
    rows = {r["play"]: r for r in s["candidates"]}
    assert rows["D"] == {
        "play": "D",
        "weight": 10.0,
        "applicable": False,
        "because": "no APPLICABLE line holds",
        "p": 0.0,
    }
    assert rows["B"]["p"] == pytest.approx(1 / 3)
    assert rows["C"]["because"] == "APPLICABLE offense (line 2)"
    assert d.new_play and d.debug["play"] == "C" and d.debug["why"]["p"] == 0.5
    # later frames keep the reason the play was chosen, without a new selection
    d2 = sel.update(0.1, FakeWorld(), normal_play=True)
    assert not d2.new_play and "selection" not in d2.debug and d2.debug["why"]["draw"] == 4.5


def test_no_applicable_play_gives_none_and_says_so():
    sel = selector()
    w = FakeWorld(offense=False)
    w.extra["defense"] = False  # neither offense nor defense: no play of BOOK applies
    d = sel.update(0.0, w, normal_play=True)
    assert d.play is None and d.debug["selection"]["chosen"] is None


SEQ = {
    "seq.ply": """\
PLAY Seq
APPLICABLE offense
DONE succeeded ball_x_gt{4}
DONE aborted !offense
TIMEOUT 5
ROLE 1
  position_for_kick
  pass 2
  position_for_rebound
ROLE 2
  receive_pass
  receive_pass
  shoot aim
ROLE 3
  block
""",
    "other.ply": "PLAY Other\nAPPLICABLE offense\nROLE 1\n  shoot\n",
}


def seq_selector(**kw):
    return selector(plays=SEQ, book="1 Seq\n0 Other\n", **kw)


def test_active_tactic_success_advances_every_role_then_completes():
    sel = seq_selector()
    w = FakeWorld()
    d = sel.update(0.0, w, normal_play=True, n_field_robots=3)
    assert d.play.name == "Seq" and d.step == 0 and d.active_role == 1
    assert [d.tactic(r).name for r in (1, 2, 3)] == ["position_for_kick", "receive_pass", "block"]
    d = sel.update(0.1, w, normal_play=True, active_status=TacticStatus.SUCCEEDED)
    assert d.step == 1 and d.step_changed and not d.new_play
    assert d.tactic(1).name == "pass" and d.tactic(1).same_call(d.tactic(1))
    d = sel.update(0.2, w, normal_play=True, active_status="completed")
    assert d.step == 2 and d.active_role == 2 and d.tactic(2).name == "shoot"
    assert d.tactic(1).name == "position_for_rebound" and d.tactic(3).name == "block"
    d = sel.update(0.3, w, normal_play=True, active_status=TacticStatus.SUCCEEDED)
    assert d.play.name == "Seq" and d.step == 2 and not d.step_changed
    assert sel.current.completed and d.debug["completed"]


def test_a_status_for_another_step_is_ignored():
    sel = seq_selector()
    w = FakeWorld()
    sel.update(0.0, w, normal_play=True)
    d = sel.update(0.1, w, normal_play=True, active_status="succeeded", active_step=0)
    assert d.step == 1
    d = sel.update(0.2, w, normal_play=True, active_status="succeeded", active_step=0)
    assert d.step == 1 and not d.step_changed


def test_in_progress_and_busy_change_nothing():
    sel = seq_selector()
    w = FakeWorld()
    sel.update(0.0, w, normal_play=True)
    for st in ("in_progress", "busy", None):
        d = sel.update(0.1, w, normal_play=True, active_status=st)
        assert d.step == 0 and not d.new_play


def test_active_tactic_failure_aborts_the_play():
    sel = seq_selector()
    w = FakeWorld()
    sel.update(0.0, w, normal_play=True)
    d = sel.update(1.5, w, normal_play=True, active_status=TacticStatus.FAILED)
    assert d.new_play and d.step == 0
    ended = d.debug["ended"]
    assert ended["play"] == "Seq" and ended["outcome"] == "aborted"
    assert ended["reason"] == "active tactic failed"
    assert ended["credit"]["applied"] and sel.weights.weight("Seq") == pytest.approx(0.75)


def test_done_conditions_end_the_play_with_their_status():
    sel = seq_selector()
    w = FakeWorld()
    sel.update(0.0, w, normal_play=True)
    w.ball = (4.2, 0.0)
    d = sel.update(2.0, w, normal_play=True)
    assert d.debug["ended"]["outcome"] == "succeeded"
    assert d.debug["ended"]["reason"] == "DONE succeeded ball_x_gt{4} (line 3)"
    assert sel.weights.weight("Seq") == pytest.approx(4.0)


def test_negated_done_condition():
    sel = seq_selector()
    w = FakeWorld()
    sel.update(0.0, w, normal_play=True)
    w.offense = False
    d = sel.update(2.0, w, normal_play=True)
    assert d.debug["ended"]["reason"].startswith("DONE aborted !offense")
    assert d.play is None  # nothing applicable in defense in this playbook


def test_timeout_counts_only_normal_play():
    sel = seq_selector()
    w = FakeWorld()
    t = 0.0
    sel.update(t, w, normal_play=False)
    for _ in range(600):  # 60 s of STOP / restart: no timeout
        t += 0.1
        d = sel.update(t, w, normal_play=False)
        assert not d.new_play
    assert sel.current.normal_time == 0.0
    for _ in range(50):  # 5.0 s of normal play: still running (TIMEOUT 5)
        t += 0.1
        d = sel.update(t, w, normal_play=True)
        assert not d.new_play
    t += 0.1
    d = sel.update(t, w, normal_play=True)
    assert d.new_play
    assert d.debug["ended"]["reason"] == "TIMEOUT 5 s of normal play"
    assert d.debug["ended"]["outcome"] == "aborted"  # it never got through its steps


def test_timeout_of_a_completed_play_is_completed():
    sel = seq_selector()
    w = FakeWorld()
    sel.update(0.0, w, normal_play=True)
    for i, st in enumerate(("succeeded", "succeeded", "succeeded")):
        sel.update(0.1 * (i + 1), w, normal_play=True, active_status=st)
    assert sel.current.completed
    d = sel.update(5.5, w, normal_play=True)
    assert d.debug["ended"]["outcome"] == "completed"
    assert sel.weights.weight("Seq") == pytest.approx(4 / 3)


def test_game_state_change_ends_the_play_without_credit():
    sel = seq_selector()
    w = FakeWorld()
    sel.update(0.0, w, normal_play=True)
    sel.update(0.1, w, normal_play=True, active_status="succeeded")
    d = sel.update(3.0, w, normal_play=False, state_changed=True)
    assert d.new_play and d.step == 0
    assert d.debug["ended"] == {
        "play": "Seq",
        "reason": "game state changed",
        "outcome": None,
        "run_time": 3.0,
    }
    assert sel.weights.weight("Seq") == 1.0


def test_plays_needing_more_robots_are_not_applicable():
    plays = {
        "p.ply": "PLAY Pass\nAPPLICABLE offense\nROLE 1\n  pass 2\nROLE 2\n  receive_pass\n",
        "s.ply": "PLAY Solo\nAPPLICABLE offense\nROLE 1\n  shoot\n",
    }
    sel = selector(plays=plays, book="100 Pass\n1 Solo\n")
    d = sel.update(0.0, FakeWorld(), normal_play=True, n_field_robots=1)
    assert d.play.name == "Solo"
    rows = {r["play"]: r for r in d.debug["selection"]["candidates"]}
    assert rows["Pass"]["because"] == "needs 2 field robots, has 1"


def test_fill_in_roles_for_more_robots_and_drop_for_fewer():
    plays = {
        "p.ply": "PLAY P\nAPPLICABLE offense\nOROLE 1 best_shot\n"
        "ROLE 1\n  shoot\nROLE 2\n  block\nROLE 3\n  mark 1\n",
        "h.ply": "PLAY H\nAPPLICABLE stop\nROLE 1\n  stop\nFILL stand\n",
    }
    book = "1 P\n1 H\nOROLE 8 most_downfield\nFILL mark 8 shot\nFILL defend_point {F -0.5 0}\n"
    sel = selector(plays=plays, book=book)
    d = sel.update(0.0, FakeWorld(), normal_play=True, n_field_robots=6)
    assert [r.number for r in d.roles] == [1, 2, 3, 4, 5, 6]
    assert [d.tactic(n).name for n in range(1, 7)] == [
        "shoot",
        "block",
        "mark",
        "mark",
        "defend_point",
        "defend_point",
    ]
    assert [o.number for o in d.oroles] == [1, 8]
    d = sel.update(0.1, FakeWorld(), normal_play=True, n_field_robots=2)
    assert [r.number for r in d.roles] == [1, 2]
    # a play's own FILL replaces the playbook's
    d = sel.update(
        0.2, FakeWorld(state="stop"), normal_play=False, state_changed=True, n_field_robots=4
    )
    assert d.play.name == "H" and [d.tactic(n).name for n in (1, 2, 3, 4)] == [
        "stop",
        "stand",
        "stand",
        "stand",
    ]


def test_a_failing_predicate_is_false_and_reported_not_raised():
    sel = selector()

    def evaluate(name, args):
        if name == "offense":
            raise RuntimeError("no ball")
        return name == "defense"

    d = sel.update(0.0, evaluate, normal_play=True)
    assert d.play.name == "D"
    assert d.debug["predicate_errors"] == {"offense": "RuntimeError: no ball"}


def test_predicates_are_evaluated_once_per_frame():
    sel = selector()
    w = FakeWorld()
    sel.update(0.0, w, normal_play=True)
    assert w.calls.count(("offense", ())) == 1


def test_default_playbook_runs_through_a_match_like_sequence():
    from smallsize.strategy import DEFAULT_PLAYBOOK, load_playbook

    sel = PlaySelector(load_playbook(DEFAULT_PLAYBOOK), np.random.default_rng(3))
    w = FakeWorld(state="halt")
    d = sel.update(0.0, w, normal_play=False, n_field_robots=5)
    assert d.play.name == "Halt"
    w.state = "stop"
    d = sel.update(1.0, w, normal_play=False, state_changed=True, n_field_robots=5)
    assert d.play.name == "Stop" and len(d.roles) == 5
    w.state = "our_kickoff"
    w.ball = (0.0, 0.0)
    d = sel.update(3.0, w, normal_play=False, state_changed=True, n_field_robots=5)
    assert d.play.name in ("Our Kickoff Pass", "Our Kickoff Shot")
    d = sel.update(4.0, w, normal_play=False, active_status="succeeded", n_field_robots=5)
    assert d.step == 1  # NORMAL_START: the kicker is ready, the kick step begins
    w.state = "normal_play"  # the ball is kicked; not a state change for the play
    d = sel.update(4.5, w, normal_play=True, n_field_robots=5)
    assert d.play.name.startswith("Our Kickoff") and not d.new_play
    d = sel.update(20.0, w, normal_play=True, n_field_robots=10)
    assert d.new_play and "TIMEOUT" in d.debug["ended"]["reason"]
    # Out of shooting range at the centre spot: a passing play (or, rarely, a long shot).
    assert len(d.roles) == 10 and d.play.name in (
        "Offense Pass",
        "Offense Chip Pass",
        "Offense One Touch",
        "Offense Long Shot",
    )
    assert PlayStatus(d.debug["ended"]["outcome"]) is PlayStatus.ABORTED


def test_a_play_whose_done_line_already_holds_is_not_chosen():
    plays = {
        "x.ply": "PLAY X\nAPPLICABLE offense\nDONE aborted ball_x_gt{0}\nROLE 1\n  shoot\n",
        "y.ply": "PLAY Y\nAPPLICABLE offense\nROLE 1\n  shoot\n",
    }
    sel = selector(plays=plays, book="100 X\n1 Y\n")
    d = sel.update(0.0, FakeWorld(ball=(1.0, 0.0)), normal_play=True)
    assert d.play.name == "Y"
    rows = {r["play"]: r for r in d.debug["selection"]["candidates"]}
    assert rows["X"]["because"] == "its DONE line 3 already holds"


def test_game_state_names_and_play_breaking_changes():
    from smallsize.strategy import breaks_play, game_state_name

    assert game_state_name("kickoff_prepare", True) == "our_kickoff"
    assert game_state_name("kickoff", True) == "our_kickoff"  # NORMAL_START: same state
    assert game_state_name("free_kick", False) == "their_freekick"
    assert game_state_name("ball_placement", True) == "our_ball_placement"
    assert game_state_name("running", None) == "normal_play"
    assert game_state_name("timeout", False) == "team_timeout"
    assert game_state_name("something new", None) == "stop"
    assert not breaks_play(None, "stop")
    assert not breaks_play("our_kickoff", "our_kickoff")
    assert not breaks_play("our_freekick", "normal_play")  # the set play runs on
    assert not breaks_play("their_penalty", "normal_play")
    assert breaks_play("normal_play", "stop")
    assert breaks_play("stop", "our_freekick")
    assert breaks_play("our_ball_placement", "normal_play")  # placement is no kick
    assert breaks_play("our_freekick", "stop")


def test_update_with_game_state_detects_changes_itself():
    plays = {
        "k.ply": "PLAY K\nAPPLICABLE our_freekick\nTIMEOUT 2\nROLE 1\n  position_for_kick\n"
        "  shoot\n",
        "s.ply": "PLAY S\nAPPLICABLE stop\nROLE 1\n  stop\n",
        "o.ply": "PLAY O\nAPPLICABLE normal_play\nROLE 1\n  shoot\n",
    }
    sel = selector(plays=plays, book="1 K\n1 S\n1 O\n")
    w = FakeWorld(state="stop")
    assert sel.update(0.0, w, game_state="stop").play.name == "S"
    w.state = "our_freekick"
    d = sel.update(1.0, w, game_state="our_freekick")
    assert d.new_play and d.play.name == "K"
    w.state = "normal_play"
    d = sel.update(2.0, w, game_state="normal_play")
    assert not d.new_play and d.play.name == "K"  # ran on into open play
    d = sel.update(4.5, w, game_state="normal_play")  # 2.5 s of normal play > TIMEOUT 2
    assert d.new_play and d.play.name == "O"
    with pytest.raises(ValueError, match="needs normal_play or game_state"):
        sel.update(5.0, w)
