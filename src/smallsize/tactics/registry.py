"""Tactic name (as written in play files) -> the module that builds it.

Each module exposes `build(call: TacticCall) -> Tactic`. Modules are imported when first needed,
so a playbook that names a tactic nobody wrote fails with a clear message at load time
(`check_all`), not in the middle of a match.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterable

from smallsize.strategy.play import TacticCall
from smallsize.tactics.base import Tactic

MODULES: dict[str, str] = {
    # ball handling
    "shoot": "shoot",
    "pass": "pass_ball",
    "chip_pass": "chip_pass",
    "receive_pass": "receive_pass",
    "receive_chip": "receive_chip",
    "one_touch": "one_touch",
    "receive_deflection": "receive_deflection",
    "header": "header",
    "clear": "clear",
    "steal": "steal",
    "active_def": "active_def",
    "position_for_kick": "position_for_kick",
    "position_for_penalty": "position_for_penalty",
    "place_ball": "place_ball",
    # support
    "position_for_pass": "position_for_pass",
    "position_for_deflection": "position_for_deflection",
    "position_for_rebound": "position_for_rebound",
    "position_for_loose_ball": "position_for_loose_ball",
    "position_for_start": "position_for_start",
    # defense
    "goalie": "goalie",
    "defend_point": "defend_point",
    "defend_line": "defend_line",
    "defend_lane": "defend_lane",
    "block": "block",
    "mark": "mark",
    # utility
    "stand": "stand",
    "stop": "stop",
    "success": "outcome",
    "complete": "outcome",
}


class UnknownTactic(LookupError):
    pass


def build(call: TacticCall) -> Tactic:
    try:
        module = MODULES[call.name]
    except KeyError:
        raise UnknownTactic(f"no tactic named {call.name!r}") from None
    try:
        mod = importlib.import_module(f"smallsize.tactics.{module}")
    except ModuleNotFoundError as exc:
        raise UnknownTactic(f"tactic {call.name!r} is not implemented ({exc})") from None
    return mod.build(call)


def build_named(name: str) -> Tactic:
    """A tactic that takes no arguments (the goalie) outside any play file."""
    return build(TacticCall(name=name, args=(), line=0, file="<team>"))


def check_all(names: Iterable[str]) -> list[str]:
    """The names among `names` that cannot be built (for a clear error at playbook load)."""
    missing = []
    for name in sorted(set(names)):
        module = MODULES.get(name)
        try:
            if module is None:
                raise ModuleNotFoundError(name)
            mod = importlib.import_module(f"smallsize.tactics.{module}")
            if not callable(getattr(mod, "build", None)):
                raise ModuleNotFoundError(name)
        except ModuleNotFoundError:
            missing.append(name)
    return missing
