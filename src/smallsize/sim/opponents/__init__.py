"""Baseline opponents for measuring the team: `naive` and `wall` (see base.py)."""

from smallsize.sim.opponents.base import OPPONENTS, ScriptedOpponent, make_opponent

__all__ = ["OPPONENTS", "ScriptedOpponent", "make_opponent"]
