"""Helpers shared by the strategy tests: a tiny fake world for predicates, a playbook builder."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from smallsize.strategy import Playbook, parse_play, parse_playbook


@dataclass
class FakeWorld:
    """Answers the default predicates from a handful of facts (not the real evaluation layer)."""

    state: str = "normal_play"
    offense: bool = True
    possession: str = "ours"  # ours | theirs | loose
    ball: tuple[float, float] = (1.0, 0.0)
    half_length: float = 4.5
    half_width: float = 3.0
    opponents_our_side: int = 0
    extra: dict[str, bool] = field(default_factory=dict)
    calls: list[tuple[str, tuple]] = field(default_factory=list)

    def __call__(self, name: str, args: tuple[float, ...]) -> bool:
        self.calls.append((name, args))
        if name in self.extra:
            return self.extra[name]
        x, y = self.ball
        corner = abs(x) > self.half_length * 0.5 and abs(y) > self.half_width * 0.5
        table = {
            "offense": self.offense,
            "defense": not self.offense,
            "our_ball": self.possession == "ours",
            "their_ball": self.possession == "theirs",
            "loose_ball": self.possession == "loose",
            "their_side": x > 0,
            "our_side": x < 0,
            "midfield": abs(x) < self.half_length / 3,
            "in_their_corner": corner and x > 0,
            "in_our_corner": corner and x < 0,
        }
        if name in table:
            return table[name]
        if name == "ball_x_gt":
            return x > args[0]
        if name == "ball_x_lt":
            return x < args[0]
        if name == "ball_absy_gt":
            return abs(y) > args[0]
        if name == "ball_absy_lt":
            return abs(y) < args[0]
        if name == "near_their_goal":
            return math.hypot(x - self.half_length, y) < args[0]
        if name == "n_opponents_our_side":
            return self.opponents_our_side >= args[0]
        if name == "shot_open":  # an empty field: the goal is open (tests set extra to close it)
            return True
        return name == self.state  # the game-state predicates


def make_playbook(plays: dict[str, str], book: str) -> Playbook:
    """Parse play texts (file name -> text) and a playbook text that refers to them."""
    parsed = {}
    for fname, text in plays.items():
        p = parse_play(text, fname)
        parsed[p.name] = p
    return parse_playbook(book, "test.plb", parsed)
