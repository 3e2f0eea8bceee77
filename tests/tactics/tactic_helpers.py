"""Helpers shared by the tactic tests: constructed worlds, contexts, play-line tactic calls."""

from __future__ import annotations

import math

import numpy as np

from smallsize.geom import FieldGeometry
from smallsize.strategy import parse_play
from smallsize.tactics import registry
from smallsize.tactics.base import TacticContext
from smallsize.world.game_state import GameState, Phase
from smallsize.world.state import BallState, RobotState, WorldState

FIELD_B = FieldGeometry.division_b()
FIELD_A = FieldGeometry.division_a()
R = FIELD_B.max_robot_radius


def robot(rid: int, x: float, y: float, heading: float = 0.0, vel=(0.0, 0.0)) -> RobotState:
    return RobotState(rid, np.array([x, y], float), heading, np.array(vel, float), 0.0)


def world(
    ball=(0.0, 0.0),
    ball_vel=(0.0, 0.0),
    ours=(),
    theirs=(),
    field: FieldGeometry = FIELD_B,
    t: float = 10.0,
    ball_z: float = 0.0215,
) -> WorldState:
    """ours/theirs: (id, x, y) or (id, x, y, vx, vy) tuples."""

    def mk(spec):
        rid, x, y, *v = spec
        return robot(rid, x, y, vel=tuple(v) if v else (0.0, 0.0))

    b = BallState(
        pos=np.array([ball[0], ball[1], ball_z], float),
        vel=np.array([ball_vel[0], ball_vel[1], 0.0], float),
    )
    return WorldState(
        t=t,
        field=field,
        ball=b,
        ours=tuple(mk(s) for s in ours),
        theirs=tuple(mk(s) for s in theirs),
    )


def game(
    phase: Phase = Phase.RUNNING,
    ours: bool | None = None,
    goalie: int | None = 0,
    next_phase: Phase | None = None,
    next_ours: bool | None = None,
    placement=None,
) -> GameState:
    return GameState(
        phase=phase,
        ours=ours,
        command=0,
        command_counter=1,
        stage=1,
        ball_in_play=phase is Phase.RUNNING,
        placement_target=None if placement is None else np.asarray(placement, float),
        next_phase=next_phase,
        next_ours=next_ours,
        our_goalie=goalie,
        their_goalie=0,
    )


def ctx(w: WorldState, g: GameState | None = None, oroles=None, shared=None) -> TacticContext:
    g = g or game()
    return TacticContext(
        world=w,
        game=g,
        t=w.t,
        orole_robots=dict(oroles or {}),
        shared={} if shared is None else shared,
        goalie_id=g.our_goalie,
        rng=np.random.default_rng(1),
    )


_PLAY = """PLAY test
APPLICABLE normal_play
OROLE 1 most_downfield
OROLE 2 best_shot
ROLE 1
  {line}
"""


def call(line: str):
    """The TacticCall of one play line, parsed and validated as a play file would be."""
    play = parse_play(_PLAY.format(line=line), "test.ply")
    return play.roles[0].tactics[0]


def build(line: str):
    """A tactic built from a play line through the tactic registry."""
    return registry.build(call(line))


def legal_for_field_robot(p, f: FieldGeometry = FIELD_B, margin: float = 0.0) -> bool:
    """Inside the field, outside both defense areas (robot edge), finite."""
    x, y = p
    if not (math.isfinite(x) and math.isfinite(y)):
        return False
    if abs(x) > f.half_length + 1e-9 or abs(y) > f.half_width + 1e-9:
        return False
    for area in (f.our_defense_area, f.their_defense_area):
        if area.contains(np.array([x, y]), f.max_robot_radius + margin - 1e-6):
            return False
    return True
