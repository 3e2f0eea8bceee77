"""Every way a play or playbook file can be broken gets a `file:line: what was expected` error."""

from __future__ import annotations

import pytest

from smallsize.strategy import PlayParseError, load_playbook, load_plays, parse_play

HEAD = "PLAY x\nAPPLICABLE offense\n"


def err(text: str, file: str = "plays/corner.ply") -> PlayParseError:
    with pytest.raises(PlayParseError) as e:
        parse_play(text, file)
    return e.value


CASES = [
    # (play text, line, expected message after "file:line: ")
    (
        HEAD + "TIMEOUT fast\nROLE 1\n  shoot\n",
        3,
        "expected a number of seconds after TIMEOUT, got 'fast'",
    ),
    (HEAD + "TIMEOUT\nROLE 1\n  shoot\n", 3, "expected a number of seconds after TIMEOUT, got end"),
    (HEAD + "TIMEOUT -2\nROLE 1\n  shoot\n", 3, "TIMEOUT must be > 0 s, got -2"),
    (HEAD + "TIMEOUT 3\nTIMEOUT 4\nROLE 1\n  shoot\n", 4, "TIMEOUT given twice (first at line 3)"),
    (HEAD + "ROLE 1\n  shot aim\n", 4, "unknown tactic 'shot'; did you mean 'shoot'?"),
    (
        "PLAY x\nAPPLICABLE ofense\nROLE 1\n  shoot\n",
        2,
        "unknown predicate 'ofense'; did you mean 'offense'?",
    ),
    (
        "PLAY x\nAPPLICABLE !their_sied\nROLE 1\n  shoot\n",
        2,
        "unknown predicate 'their_sied'; did you mean 'their_side'?",
    ),
    ("PLAY x\nAPPLICABLE zzzz\nROLE 1\n  shoot\n", 2, "unknown predicate 'zzzz'\n"),
    (
        "PLAY x\nAPPLICABLE ball_x_gt\nROLE 1\n  shoot\n",
        2,
        "predicate ball_x_gt expects 1 argument in braces: x (number, m); e.g. ball_x_gt{1}",
    ),
    (
        "PLAY x\nAPPLICABLE ball_x_gt{1 2}\nROLE 1\n  shoot\n",
        2,
        "predicate ball_x_gt expects 1 argument: x (number, m); got 2",
    ),
    (
        "PLAY x\nAPPLICABLE ball_x_gt{far}\nROLE 1\n  shoot\n",
        2,
        "predicate ball_x_gt expects a number x, got 'far'",
    ),
    (
        "PLAY x\nAPPLICABLE n_opponents_our_side{1.5}\nROLE 1\n  shoot\n",
        2,
        "predicate n_opponents_our_side expects an integer n, got '1.5'",
    ),
    (
        "PLAY x\nAPPLICABLE offense{1}\nROLE 1\n  shoot\n",
        2,
        "predicate offense takes no arguments, got 'offense{1}'",
    ),
    (
        "PLAY x\nAPPLICABLE !\nROLE 1\n  shoot\n",
        2,
        "expected a predicate (name, !name or name{args}), got '!'",
    ),
    (
        "PLAY x\nAPPLICABLE\nROLE 1\n  shoot\n",
        2,
        "expected at least one predicate after APPLICABLE",
    ),
    (
        HEAD + "DONE won offense\nROLE 1\n  shoot\n",
        3,
        "expected a status (succeeded, failed, aborted, completed) after DONE, got 'won'",
    ),
    (HEAD + "DONE sucseeded offense\nROLE 1\n  shoot\n", 3, "did you mean 'succeeded'?"),
    (
        HEAD + "DONE aborted\nROLE 1\n  shoot\n",
        3,
        "expected at least one predicate after DONE aborted",
    ),
    (
        HEAD + "ROLE 1\nROLE 2\n  shoot\n",
        3,
        "ROLE 1 has no tactics; expected one tactic per line after it",
    ),
    (
        HEAD + "ROLE 1\n  shoot\nROLE 2\n",
        5,
        "ROLE 2 has no tactics; expected one tactic per line after it",
    ),
    (
        HEAD + "ROLE 1\n  shoot\nROLE 3\n  block\n",
        5,
        "ROLE 3 without ROLE 2: roles are numbered 1, 2, 3 ... without gaps",
    ),
    (HEAD + "ROLE 1\n  shoot\nROLE 1\n  block\n", 5, "ROLE 1 declared twice (first at line 3)"),
    (HEAD + "ROLE 11\n  shoot\n", 3, "role numbers are 1 to 10, got 11"),
    (HEAD + "ROLE one\n  shoot\n", 3, "expected a role number (1 to 10) after ROLE, got 'one'"),
    (
        HEAD + "ROLE 1 shoot\n",
        3,
        "unexpected 'shoot' after ROLE 1: tactics go on the lines after it",
    ),
    ("# only a comment\n\n", 1, "missing PLAY line: expected 'PLAY <name>' as the first line"),
    ("", 1, "missing PLAY line"),
    (
        "APPLICABLE offense\nROLE 1\n  shoot\n",
        1,
        "expected 'PLAY <name>' before anything else, got 'APPLICABLE'",
    ),
    ("PLAY\nAPPLICABLE offense\nROLE 1\n  shoot\n", 1, "expected a play name after PLAY"),
    (
        HEAD + "ROLE 1\n  shoot\nPLAY y\n",
        5,
        "a file holds one play; a second PLAY here (the first is at line 1)",
    ),
    ("PLAY x\nROLE 1\n  shoot\n", 1, "play 'x' has no APPLICABLE line; expected at least one"),
    (HEAD, 1, "play 'x' has no ROLE; expected ROLE 1 and its tactics"),
    (HEAD + "TIMOUT 3\nROLE 1\n  shoot\n", 3, "unknown keyword 'TIMOUT'; did you mean 'TIMEOUT'?"),
    (HEAD + "shoot\nROLE 1\n  shoot\n", 3, "got 'shoot' (tactic lines go after a ROLE line)"),
    # tactic arguments: counts and kinds
    (
        HEAD + "ROLE 1\n  defend_lane {1 2}\n",
        4,
        "defend_lane expects 2 arguments: p1 (point), p2 (point); got 1",
    ),
    (
        HEAD + "ROLE 1\n  defend_point\n",
        4,
        "defend_point expects 1 to 3 arguments: center (point), dmin (number, m), "
        "dmax (number, m); got 0",
    ),
    (
        HEAD + "ROLE 1\n  shoot aim chipp\n",
        4,
        "too many arguments for shoot: expected 'shoot [mode] [chip] [speed=<number>]', "
        "got 'chipp'; did you mean 'chip'?",
    ),
    (HEAD + "ROLE 1\n  block 3\n", 4, "too many arguments for block: expected 'block', got '3'"),
    (
        HEAD + "ROLE 1\n  defend_point {1 2} far\n",
        4,
        "expected dmin (number, m) for defend_point, got 'far'",
    ),
    (HEAD + "ROLE 1\n  defend_point {1 2} -1\n", 4, "defend_point: dmin must be >= 0, got -1"),
    (
        HEAD + "ROLE 1\n  defend_point 3\n",
        4,
        "expected a point {x y} for center of defend_point, got '3'",
    ),
    (
        HEAD + "ROLE 1\n  defend_point {1 2 3}\n",
        4,
        "expected a point {x y} (two numbers) for center of defend_point, got '{1 2 3}'",
    ),
    (HEAD + "ROLE 1\n  defend_point {rect 0 0 1 1}\n", 4, "got a region '{rect 0 0 1 1}'"),
    (
        HEAD + "ROLE 1\n  defend_point {BF 1 2}\n",
        4,
        "a point is ball-relative (B) or in field fractions (F), not both",
    ),
    (
        HEAD + "ROLE 1\n  defend_point {Q 1 2}\n",
        4,
        "unknown word 'Q' in '{Q 1 2}' (frames B, F, S; shapes rect, circle)",
    ),
    (
        HEAD + "ROLE 1\n  receive_pass {1 2}\n",
        4,
        "expected a region {rect x1 y1 x2 y2} or {circle x y r} for region of receive_pass, "
        "got '{1 2}'",
    ),
    (
        HEAD + "ROLE 1\n  receive_pass {rect 1 2 3}\n",
        4,
        "a rect region takes 4 numbers, got 3 in '{rect 1 2 3}'",
    ),
    (HEAD + "ROLE 1\n  receive_pass {circle 1 2 0}\n", 4, "a circle's radius must be > 0, got 0"),
    (HEAD + "ROLE 1\n  position {1 2\n", 4, "expected '}' to close the '{' at column 12"),
    (HEAD + "ROLE 1\n  position 1 2}\n", 4, "unexpected '}' without a '{' before it"),
    (HEAD + "ROLE 1\n  position {1 {2}}\n", 4, "unexpected '{' inside braces"),
    (HEAD + "ROLE 1\n  position {1 2}{3 4}\n", 4, "expected a blank after '}', got '{'"),
    (
        HEAD + "ROLE 1\n  shoot sped=3\n",
        4,
        "shoot has no option 'sped' (options: speed); did you mean 'speed'?",
    ),
    (
        HEAD + "ROLE 1\n  shoot speed=fast\n",
        4,
        "expected speed (number, m/s) for shoot, got 'fast'",
    ),
    (HEAD + "ROLE 1\n  shoot speed=9\n", 4, "shoot: speed must be <= 6.5, got 9"),
    (HEAD + "ROLE 1\n  shoot speed=3 speed=4\n", 4, "option 'speed' given twice"),
    (HEAD + "ROLE 1\n  shoot chip chip\n", 4, "flag 'chip' given twice"),
    # keywords, roles and opponent roles
    (
        HEAD + "OROLE 1 best_shot\nROLE 1\n  mark 1 from_shot\n",
        5,
        "expected side (one of ball, our_goal, their_goal, shot) for mark, got 'from_shot'; "
        "did you mean 'shot'?",
    ),
    (HEAD + "ROLE 1\n  pass two\n", 4, "expected a role number for target of pass, got 'two'"),
    (
        HEAD + "ROLE 1\n  pass 3\nROLE 2\n  receive_pass\n",
        4,
        "pass 3 refers to ROLE 3, but the play has roles 1 to 2",
    ),
    (HEAD + "ROLE 1\n  pass 1\n", 4, "pass 1 in ROLE 1 refers to its own role"),
    (
        HEAD + "ROLE 1\n  mark 2\n",
        4,
        "mark 2 refers to OROLE 2, which is not declared (declared: none)",
    ),
    (
        HEAD + "OROLE 1 bestshot\nROLE 1\n  shoot\n",
        3,
        "unknown OROLE selector 'bestshot' (selectors: best_shot, most_downfield, most_upfield, "
        "closest_to_ball, closest_to_shot, best_pass, goalie); did you mean 'best_shot'?",
    ),
    (HEAD + "OROLE 1\nROLE 1\n  shoot\n", 3, "expected a selector after OROLE 1"),
    (
        HEAD + "OROLE x best_shot\nROLE 1\n  shoot\n",
        3,
        "expected an OROLE number (0 to 19), got 'x'",
    ),
    (
        HEAD + "OROLE 1 best_shot\nOROLE 1 goalie\nROLE 1\n  shoot\n",
        4,
        "OROLE 1 declared twice (first at line 3)",
    ),
    (HEAD + "ROLE 1\n  shoot\nFILL pass 1\n", 5, "a FILL tactic cannot refer to a role (pass)"),
    (HEAD + "ROLE 1\n  shoot\nFILL\n", 5, "expected a tactic after FILL"),
]


@pytest.mark.parametrize(("text", "line", "message"), CASES, ids=[c[2][:40] for c in CASES])
def test_play_error_names_file_line_and_what_was_expected(text, line, message):
    e = err(text)
    assert e.file == "plays/corner.ply" and e.line == line
    assert str(e).startswith(f"plays/corner.ply:{line}: ")
    assert message in str(e) + "\n"


def test_spec_example_message_exactly():
    e = err(
        "PLAY c\nAPPLICABLE offense\nDONE aborted !offense\nROLE 1\n  shoot\n  shoot\n"
        "TIMEOUT fast\n"
    )
    assert str(e).splitlines()[0] == (
        "plays/corner.ply:7: expected a number of seconds after TIMEOUT, got 'fast'"
    )


def test_error_shows_the_line_and_a_caret_under_the_column():
    e = err(HEAD + "ROLE 1\n  shot aim\n")
    assert e.col == 3
    lines = str(e).splitlines()
    assert lines[1] == "      shot aim"
    assert lines[2] == "      ^"


def test_duplicate_play_names_across_a_directory(tmp_path):
    (tmp_path / "a.ply").write_text("PLAY Same\nAPPLICABLE stop\nROLE 1\n  stop\n")
    (tmp_path / "b.ply").write_text("# other\nPLAY Same\nAPPLICABLE halt\nROLE 1\n  stop\n")
    with pytest.raises(PlayParseError) as e:
        load_plays(tmp_path)
    assert str(e.value).startswith(f"{tmp_path / 'b.ply'}:2: duplicate play name 'Same' (also in ")
    assert f"{tmp_path / 'a.ply'}:1)" in str(e.value)


def _book(tmp_path, text: str):
    (tmp_path / "offense.ply").write_text(
        "PLAY Offense Shoot\nAPPLICABLE offense\nOROLE 1 best_shot\nROLE 1\n  shoot\n"
    )
    (tmp_path / "stop.ply").write_text("PLAY Stop\nAPPLICABLE stop\nROLE 1\n  stop\n")
    path = tmp_path / "book.plb"
    path.write_text(text)
    with pytest.raises(PlayParseError) as e:
        load_playbook(path)
    return path, str(e.value)


BOOK_CASES = [
    ("1 Offense Shoot\n1 Ofense Shoot\n", 2, "no play named 'Ofense Shoot' in "),
    ("1 Offense Shoot\n1 Ofense Shoot\n", 2, "; did you mean 'Offense Shoot'?"),
    (
        "fast Offense Shoot\n",
        1,
        "expected a weight (a number >= 0) before the play name, got 'fast'",
    ),
    ("-1 Offense Shoot\n", 1, "expected a weight (a number >= 0) before the play name, got '-1'"),
    ("1.x Offense Shoot\n", 1, "got '1.x'"),
    ("nan Offense Shoot\n", 1, "got 'nan'"),
    ("2\n", 1, "expected a play name after the weight 2"),
    ("1 Stop\n# c\n2 Stop\n", 3, "play 'Stop' is listed twice (first at line 1)"),
    ("# nothing\n", 1, "the playbook lists no plays"),
    ("1 Stop\nFIL block\n", 2, "unknown keyword 'FIL'; did you mean 'FILL'?"),
    ("1 Stop\nROLE 1\n", 2, "ROLE belongs in a play file"),
    ("1 Stop\nFILL mark 8 shot\n", 2, "mark 8 refers to OROLE 8, which is not declared"),
    ("1 Stop\nFILL pass 2\n", 2, "a FILL tactic cannot refer to a role (pass)"),
    ("1 Stop\nFILL blok\n", 2, "unknown tactic 'blok'; did you mean 'block'?"),
    ("1 Stop\nOROLE 3 best_pass\nOROLE 3 goalie\n", 3, "OROLE 3 declared twice"),
]


@pytest.mark.parametrize(
    ("text", "line", "message"), BOOK_CASES, ids=[c[2][:40] for c in BOOK_CASES]
)
def test_playbook_errors(tmp_path, text, line, message):
    path, msg = _book(tmp_path, text)
    assert msg.startswith(f"{path}:{line}: ")
    assert message in msg


def test_playbook_orole_clash_with_a_play_is_reported_at_the_play(tmp_path):
    path, msg = _book(tmp_path, "1 Offense Shoot\nOROLE 1 most_downfield\n")
    assert msg.startswith(f"{tmp_path / 'offense.ply'}:3: OROLE 1 is also declared by the playbook")
    assert f"({path}:2)" in msg


def test_a_broken_play_in_the_directory_fails_the_load_with_its_own_location(tmp_path):
    (tmp_path / "bad.ply").write_text("PLAY Bad\nAPPLICABLE offense\nROLE 1\n  shoot 1 2\n")
    (tmp_path / "book.plb").write_text("1 Bad\n")
    with pytest.raises(PlayParseError, match=r"bad\.ply:4: "):
        load_playbook(tmp_path / "book.plb")


def test_non_utf8_file(tmp_path):
    (tmp_path / "bin.ply").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(PlayParseError, match=r"bin\.ply:1: not a UTF-8 text file"):
        load_plays(tmp_path)
