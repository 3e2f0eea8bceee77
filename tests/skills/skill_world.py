"""Hand-built worlds for the ball-handling skill tests (team frame, Division B field)."""

from __future__ import annotations

import math

import numpy as np

from smallsize.geom import FieldGeometry
from smallsize.sim import ball_ground as bg
from smallsize.sim.simulator import declared_field
from smallsize.tactics.base import TacticContext
from smallsize.world.game_state import GameState, Phase
from smallsize.world.state import BallState, RobotState, WorldState

FIELD = declared_field(FieldGeometry.division_b(), bg.BallGroundParams())
TOUCH = 0.08 + 0.0215


def robot(rid, pos, heading=0.0, vel=(0.0, 0.0)) -> RobotState:
    return RobotState(rid, np.array(pos, float), float(heading), np.array(vel, float), 0.0)


def world(
    ball=(0.0, 0.0),
    ball_vel=(0.0, 0.0),
    ours=(),
    theirs=(),
    t=0.0,
    z=0.0215,
    vz=0.0,
    trajectory=None,
) -> WorldState:
    pos = np.array([ball[0], ball[1], z], float)
    vel = np.array([ball_vel[0], ball_vel[1], vz], float)
    b = BallState(pos=pos, vel=vel, chipped=z > 0.03, last_seen=t)
    return WorldState(
        t=t, field=FIELD, ball=b, ours=tuple(ours), theirs=tuple(theirs), ball_trajectory=trajectory
    )


def game(phase=Phase.RUNNING, ours=None, placement=None, goalie=None, remaining=None):
    return GameState(
        phase,
        ours,
        0,
        0,
        1,
        phase is Phase.RUNNING,
        None if placement is None else np.array(placement, float),
        None,
        None,
        goalie,
        None,
        action_time_remaining=remaining,
    )


def ctx(w: WorldState, g: GameState | None = None, shared=None, goalie=None, roles=None):
    return TacticContext(
        world=w,
        game=g or game(),
        t=w.t,
        role_robots=roles or {},
        shared={} if shared is None else shared,
        goalie_id=goalie,
    )


def behind(ball, aim, dist):
    return (ball[0] - dist * math.cos(aim), ball[1] - dist * math.sin(aim))


def on_face_pose(ball, heading):
    """A robot pose with the ball touching its face."""
    return (ball[0] - TOUCH * math.cos(heading), ball[1] - TOUCH * math.sin(heading))
