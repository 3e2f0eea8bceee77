"""Playbooks: weights, fill-in roles for bigger teams, and writing a playbook back."""

from __future__ import annotations

from strategy_helpers import make_playbook

from smallsize.strategy import (
    DEFAULT_PLAYBOOK,
    format_playbook,
    load_playbook,
    parse_playbook,
)

PLAYS = {
    "p.ply": "PLAY Two\nAPPLICABLE offense\nOROLE 1 best_shot\nROLE 1\n  shoot\nROLE 2\n  mark 1\n",
    "q.ply": "PLAY Other Play\nAPPLICABLE defense\nROLE 1\n  steal\n",
}


def test_weights_names_and_comments():
    book = make_playbook(PLAYS, "# heading\n0.5 Two   # trailing comment\n\n2 Other Play\n")
    assert book.names() == ("Two", "Other Play")
    assert book.prior_weight("Two") == 0.5 and book.prior_weight("Other Play") == 2.0
    assert book.entries[1].line == 4 and "Two" in book


def test_fill_list_in_order_and_its_last_entry_repeats():
    book = make_playbook(
        PLAYS, "1 Two\n1 Other Play\nOROLE 8 most_downfield\nFILL mark 8 shot\nFILL block\n"
    )
    roles = book.roles_for(book.play("Other Play"), 4)
    assert [(r.number, r.tactics[0].name) for r in roles] == [
        (1, "steal"),
        (2, "mark"),
        (3, "block"),
        (4, "block"),
    ]
    assert book.roles_for(book.play("Two"), 1)[0].tactics[0].name == "shoot"
    assert len(book.roles_for(book.play("Two"), 1)) == 1
    assert [o.number for o in book.oroles_for(book.play("Two"))] == [1, 8]


def test_default_playbook_division_a_and_b_role_counts():
    book = load_playbook(DEFAULT_PLAYBOOK)
    for play in book.plays:
        assert len(book.roles_for(play, 5)) == 5, play.name
        assert len(book.roles_for(play, 10)) == 10, play.name
        assert [r.number for r in book.roles_for(play, 10)] == list(range(1, 11))


def test_format_playbook_parses_back_to_the_same_book():
    book = load_playbook(DEFAULT_PLAYBOOK)
    text = format_playbook(book)
    again = parse_playbook(text, "copy.plb", {p.name: p for p in book.plays})
    assert again.names() == book.names()
    assert [e.weight for e in again] == [e.weight for e in book]
    assert all(a.same_call(b) for a, b in zip(again.fill, book.fill, strict=True))
    assert again.oroles == tuple(
        o.__class__(o.number, o.selector, a.line)
        for o, a in zip(book.oroles, again.oroles, strict=True)
    )
