"""Shared pieces of the ball-handling tactic tests: hand-built worlds and simulator runs."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from smallsize.geom import FieldGeometry
from smallsize.sim import ball_ground as bg
from smallsize.sim.scenario import TacticRunner
from smallsize.sim.simulator import Simulator, declared_field
from smallsize.sim.truth import BLUE, YELLOW
from smallsize.tactics.base import TacticContext
from smallsize.world.game_state import GameState, Phase
from smallsize.world.state import BallState, RobotState, WorldState

FIELD = declared_field(FieldGeometry.division_b(), bg.BallGroundParams())
TOUCH = 0.08 + 0.0215


def robot(rid, pos, heading=0.0, vel=(0.0, 0.0)) -> RobotState:
    return RobotState(rid, np.array(pos, float), float(heading), np.array(vel, float), 0.0)


def world(ball=(0.0, 0.0), ball_vel=(0.0, 0.0), ours=(), theirs=(), t=0.0) -> WorldState:
    b = BallState(
        pos=np.array([ball[0], ball[1], 0.0215], float),
        vel=np.array([ball_vel[0], ball_vel[1], 0.0], float),
        last_seen=t,
    )
    return WorldState(t=t, field=FIELD, ball=b, ours=tuple(ours), theirs=tuple(theirs))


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


def ctx(w, g=None, shared=None, goalie=None, roles=None) -> TacticContext:
    return TacticContext(
        world=w,
        game=g or game(),
        t=w.t,
        role_robots=roles or {},
        shared={} if shared is None else shared,
        goalie_id=goalie,
    )


# ----- simulator runs ------------------------------------------------------------------------


def sim_b(blue=2, yellow=1) -> Simulator:
    """Division B, perfect vision, no auto-referee; every robot parked off the field."""
    sim = Simulator(FieldGeometry.division_b(), blue=blue, yellow=yellow, auto_referee=False)
    for team, n in ((BLUE, blue), (YELLOW, yellow)):
        for i in range(n):
            sim.teleport_robot(team, i, (0.0, 0.0), present=False)
    return sim


def place(sim, team, rid, pos, heading=0.0):
    sim.teleport_robot(team, rid, tuple(float(v) for v in pos), float(heading))


def settle(sim):
    """One empty frame so the simulator's truth shows the teleported state."""
    sim.step({})


@dataclass
class Run:
    """What happened in a scenario run."""

    frames: int = 0
    t_end: float = 0.0
    goal: bool = False
    max_ball_speed_after_touch: float = 0.0
    # Merged contacts in order: [team, id, {kinds}] (a kick is a contact too).
    touches: list = field(default_factory=list)
    outs: list = field(default_factory=list)


def run(runner: TacticRunner, frames: int, stop=None, until_goal: bool = False, keep=False) -> Run:
    """Step a TacticRunner; stop(out) -> True ends it early. Tracks goals, touches, speeds."""
    f = runner.sim.field
    r = Run()
    last_touch_frame: dict = {}
    touched = False
    for k in range(frames):
        out = runner.step()
        r.frames, r.t_end = k + 1, out.t
        if keep:
            r.outs.append(out)
        for tc in out.truth.touches:
            key = (tc.team, tc.robot_id)
            last = r.touches[-1] if r.touches else None
            if last is None or tuple(last[:2]) != key or last_touch_frame.get(key, -9) < k - 2:
                r.touches.append([tc.team, tc.robot_id, {tc.kind.value}])
            else:
                last[2].add(tc.kind.value)
            last_touch_frame[key] = k
            touched = True
        if touched:
            r.max_ball_speed_after_touch = max(
                r.max_ball_speed_after_touch, float(np.linalg.norm(out.truth.ball_vel))
            )
        bp = out.truth.ball_pos
        if bp[0] > f.half_length and abs(bp[1]) < f.goal_width / 2:
            r.goal = True
            if until_goal:
                break
        if stop is not None and stop(out):
            break
    return r


def double_touch(touches) -> bool:
    """The first toucher touched again before anyone else did."""
    if not touches:
        return False
    # Merged touches alternate robots: a repeat right after the first is a second touch.
    return len(touches) > 1 and tuple(touches[1][:2]) == tuple(touches[0][:2])


def pass_geometry(rng, dist=3.0):
    """A ball, a passer behind it and a receiver `dist` m away, all in the field."""
    b = np.array([rng.uniform(-2.0, -0.5), rng.uniform(-1.2, 1.2)])
    ang = rng.uniform(-0.35, 0.35)
    r = b + dist * np.array([math.cos(ang), math.sin(ang)])
    a = rng.uniform(-math.pi, math.pi)
    passer = b + 0.6 * np.array([math.cos(a), math.sin(a)])
    return b, passer, r
