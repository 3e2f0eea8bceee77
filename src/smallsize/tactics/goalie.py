"""goalie: the goalkeeper. Cover the shot cone, intercept shots, clear slow balls.

States (the transitions are all in `Goalie._next_state`):

    COVER          on the bisector of the angle the ball sees of our goal, a little in front of
                   the goal line (an arc of `cover_depth_frac` of the defense-area depth around
                   the goal mouth), facing the ball
    PENALTY_LINE   their penalty before the kick: on the goal line between the posts (rules)
    INTERCEPT      a shot is coming (the predicted ball track crosses the goal line between the
                   posts within `shot_horizon`): stand on the track where the goalie arrives
                   with the most time to spare
    CLEAR_APPROACH a slow ball lies in our defense area during play: get behind it, aimed
                   upfield away from the robots
    CLEAR_KICK     drive through the ball with the kicker armed

    any   -> INTERCEPT       a shot on goal (while the ball may be played)
    any   -> PENALTY_LINE    their penalty, ball not kicked yet, no shot
    COVER -> CLEAR_APPROACH  ball slow in our area, ball in play
    CLEAR_APPROACH -> CLEAR_KICK  lined up behind the ball
    CLEAR_KICK -> CLEAR_APPROACH  the ball is no longer in front of the kicker
    CLEAR_* -> COVER         the ball is kicked (fast) or left the area (+ `clear_leave_margin`)
    INTERCEPT -> COVER       no shot any more (slower than half `shot_min_speed`, or wide)

The ball track comes from `world.ball_trajectory` (perception) when there is one, else from
the declared ball model of the field (constant deceleration), see `_geometry.ball_trajectory`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from smallsize.skills.kicking import in_field_speed, kick_speed_for
from smallsize.strategy.play import TacticCall
from smallsize.tactics._geometry import (
    ball_trajectory,
    ball_velocity,
    ball_xy,
    facing,
    finite_xy,
    legalize,
    robot_radius,
    shot_target,
    unit,
)
from smallsize.tactics.base import Intent, Tactic, TacticContext, travel_time
from smallsize.world.game_state import Phase
from smallsize.world.state import RobotState

__all__ = ["Goalie", "GoalieParams", "GoalieState", "build"]


class GoalieState(Enum):
    COVER = "cover"
    PENALTY_LINE = "penalty_line"
    INTERCEPT = "intercept"
    CLEAR_APPROACH = "clear_approach"
    CLEAR_KICK = "clear_kick"


# Phases in which the ball may be played, so a moving ball is a shot to stop. Free kicks and
# kick-offs count: their ball moving means it was just kicked (the game state lags 5 cm).
_PLAYABLE = (Phase.RUNNING, Phase.FREE_KICK, Phase.KICKOFF, Phase.PENALTY)


@dataclass(frozen=True)
class GoalieParams:
    """Goalkeeper settings (m, s, rad, m/s)."""

    # Cover distance in front of the goal line, as a share of the defense-area depth (0.3 m in
    # Division B, 0.54 m in A): far enough out to narrow the cone, close enough to reach the
    # posts and not be chipped.
    cover_depth_frac: float = 0.3
    line_gap: float = 0.02  # m between the robot's back and the goal line: never rub the goal
    ball_gap: float = 0.05  # m kept between robot and ball when covering a ball close by
    shot_min_speed: float = 0.4  # m/s: slower balls are rolling, not shot (CLEAR handles them)
    shot_horizon: float = 3.0  # s: a ball arriving later is not a shot yet
    post_margin: float = 0.1  # m outside a post still counted as on target (prediction error)
    intercept_samples: int = 32  # points tried along the ball track
    intercept_hold: float = 0.05  # s: keep the last intercept point unless one beats it by this
    clear_max_speed: float = 0.8  # m/s: a ball slower than this in our area is cleared
    clear_leave_margin: float = 0.15  # m: how far the goalie may follow the ball out of its area
    clear_done_speed: float = 1.5  # m/s: a ball this fast after our kick is cleared
    kick_speed: float = 4.5  # m/s clearing kick: far upfield, well under the 6.5 m/s limit
    clear_angle_max: float = math.radians(70)  # widest clearing direction off straight upfield
    approach_gap: float = 0.06  # m between the robot's front and the ball when lining up
    place_tolerance: float = 0.04  # m: lined up when this close to the spot behind the ball
    aim_tolerance: float = 0.12  # rad: and facing the clearing direction this well
    kick_approach_speed: float = 1.0  # m/s while driving into the ball: keeps it on the kicker
    lost_ball_angle: float = 0.6  # rad off the heading: the ball is no longer in front
    # A clearing direction that leaves over the touch line short of this x (m) is penalised.
    clear_out_x: float = 0.0
    others_range: float = 4.0  # m: robots farther than this do not shape the clearing direction


class Goalie(Tactic):
    name = "goalie"

    def __init__(self, params: GoalieParams | None = None) -> None:
        super().__init__()
        self.params = params or GoalieParams()
        self.state = GoalieState.COVER
        self._clear_dir: np.ndarray | None = None
        self._clear_from: np.ndarray | None = None
        self._intercept: np.ndarray | None = None
        self._last: np.ndarray | None = None

    # ----- geometry ------------------------------------------------------------------------------

    def cover_position(self, ctx: TacticContext) -> np.ndarray:
        """On the bisector of the ball's view of the goal, cover_depth in front of the mouth."""
        f = ctx.world.field
        r = robot_radius(f)
        hl, gw = f.half_length, f.goal_width / 2.0
        ball = ball_xy(ctx.world)
        x_min = -hl + r + self.params.line_gap
        if ball[0] <= -hl + 1e-3:
            # On or behind the goal line (in the goal, or out): guard the near part of the mouth.
            return np.array([x_min, float(np.clip(ball[1], -gw + r, gw - r))])
        g = shot_target(f, ball)
        to_ball = ball - g
        depth = self.params.cover_depth_frac * f.penalty_area_depth
        # A ball closer than that: stand between it and the goal, off the ball.
        depth = min(
            depth, max(math.hypot(*to_ball) - (r + f.ball_radius + self.params.ball_gap), 0.0)
        )
        p = g + depth * unit(to_ball)
        return np.array([max(p[0], x_min), float(np.clip(p[1], -gw - r, gw + r))])

    def penalty_position(self, ctx: TacticContext) -> np.ndarray:
        """Touching the goal line (robot edge on it) between the posts, on the ball's bisector."""
        f = ctx.world.field
        r = robot_radius(f)
        g = shot_target(f, ball_xy(ctx.world))
        hw = f.goal_width / 2.0 - r
        return np.array([-f.half_length + r, float(np.clip(g[1], -hw, hw))])

    def shot(self, ctx: TacticContext, loose: bool = False):
        """(trajectory, crossing time) of a ball heading into our goal, or None.

        loose: the thresholds used while already intercepting (hysteresis).
        """
        if ctx.game.phase not in _PLAYABLE:
            return None
        f = ctx.world.field
        prm = self.params
        ball = ball_xy(ctx.world)
        traj = ball_trajectory(ctx.world)
        speed = math.hypot(*traj.velocity(max(ctx.t, traj.t0))[:2])
        if speed < prm.shot_min_speed * (0.5 if loose else 1.0) or ball[0] <= -f.half_length:
            return None
        x = -f.half_length
        t = traj.time_at_line(np.array([x, -1.0]), np.array([x, 1.0]), segment=False)
        if t is None or t - ctx.t > prm.shot_horizon:
            return None
        y = float(traj.position(t)[1])
        margin = prm.post_margin * (1.5 if loose else 1.0)
        if abs(y) > f.goal_width / 2.0 + margin:
            return None
        return traj, t

    def intercept_point(self, ctx: TacticContext, robot: RobotState, traj, t_cross) -> np.ndarray:
        """The point of the ball track (inside the goalie's zone) with the most spare time:
        ball arrival time minus the goalie's travel time."""
        f = ctx.world.field
        prm = self.params
        r = robot_radius(f)
        area = f.our_defense_area
        s0 = float(traj.distance(max(ctx.t, traj.t0)))
        s1 = float(traj.distance(t_cross))
        s = np.linspace(s0, s1, prm.intercept_samples)
        pts = traj.origin[None] + s[:, None] * traj.direction[None]
        x_min = -f.half_length + r + prm.line_gap
        lm = prm.clear_leave_margin
        zone = (
            (pts[:, 0] >= x_min)
            & (pts[:, 0] <= area.x_max + lm)
            & (np.abs(pts[:, 1]) <= area.y_max + lm)
        )
        best, best_slack = None, -math.inf
        for p, si, ok in zip(pts, s, zone, strict=True):
            if not ok:
                continue
            tb = traj.time_at_distance(float(si))
            if tb is None:
                continue
            slack = (tb - ctx.t) - travel_time(robot, p)
            if slack > best_slack:
                best, best_slack = p, slack
        if best is None:
            # The track reaches the line without passing the zone's front: meet it at the line.
            y = float(traj.position(t_cross)[1])
            best = np.array([x_min, float(np.clip(y, -f.goal_width / 2, f.goal_width / 2))])
        # Hold the previous point while it is still on the track and nearly as good.
        if self._intercept is not None:
            q = self._intercept
            off = abs((q - traj.origin) @ np.array([-traj.direction[1], traj.direction[0]]))
            if off < 0.03:
                sq = float((q - traj.origin) @ traj.direction)
                tq = traj.time_at_distance(max(sq, 0.0))
                if tq is not None and (tq - ctx.t) - travel_time(robot, q) >= (
                    best_slack - prm.intercept_hold
                ):
                    best = q
        self._intercept = np.asarray(best, float).copy()
        return self._intercept

    def _ball_clearable(self, ctx: TacticContext, margin: float, max_speed: float) -> bool:
        if ctx.game.phase is not Phase.RUNNING:
            return False  # in STOP and restarts the goalie may not play the ball
        f = ctx.world.field
        ball = ball_xy(ctx.world)
        a = f.our_defense_area
        if not (-f.half_length < ball[0] < a.x_max + margin and abs(ball[1]) < a.y_max + margin):
            return False
        if ctx.world.ball.pos.shape[0] > 2 and ctx.world.ball.pos[2] > 0.05:
            return False  # in the air: wait for it to come down
        return math.hypot(*ball_velocity(ctx.world)) < max_speed

    def clear_direction(self, ctx: TacticContext, robot_id: int | None) -> np.ndarray:
        """Upfield, away from the robots in front of the ball; only directions whose spot
        behind the ball the goalie can reach (on the field, clear of the goal's walls)."""
        f = ctx.world.field
        prm = self.params
        r = robot_radius(f)
        ball = ball_xy(ctx.world)
        back = r + f.ball_radius + prm.approach_gap
        hl = f.half_length
        post = f.goal_width / 2.0 + f.goal_wall_thickness + r

        def reachable(behind: np.ndarray) -> np.ndarray:
            in_field = (behind[:, 0] >= -hl) & (np.abs(behind[:, 1]) <= f.half_width)
            in_mouth = np.abs(behind[:, 1]) < post  # in front of the goal: not into it
            return in_field & (~in_mouth | (behind[:, 0] >= -hl + r + prm.line_gap))

        angles = np.linspace(-prm.clear_angle_max, prm.clear_angle_max, 29)
        dirs = np.stack([np.cos(angles), np.sin(angles)], axis=1)
        ok = reachable(ball[None] - back * dirs)
        if not ok.any():
            # A ball hugging the goal line: clear it toward the near touch line instead.
            side = 1.0 if ball[1] >= 0 else -1.0
            angles = side * np.linspace(prm.clear_angle_max, math.radians(95), 6)
            dirs = np.stack([np.cos(angles), np.sin(angles)], axis=1)
            ok = reachable(ball[None] - back * dirs)
            if not ok.any():
                return dirs[-1]
        others = [o.pos for o in ctx.world.theirs] + [
            o.pos for o in ctx.world.ours if o.robot_id != robot_id
        ]
        clearance = np.full(len(angles), 0.6)
        for o in others:
            rel = np.asarray(o, float) - ball
            d = math.hypot(*rel)
            if not (0.05 < d < prm.others_range):
                continue
            half = math.asin(min(1.0, (r + f.ball_radius) / d))
            gap = (
                np.abs(np.remainder(math.atan2(rel[1], rel[0]) - angles + np.pi, 2 * np.pi) - np.pi)
                - half
            )
            clearance = np.minimum(clearance, gap)
        # Clear of robots first; then away from our goal (across its mouth only when nothing
        # else is reachable), and straighter upfield.
        away = unit(ball - f.our_goal_center)
        score = (
            np.minimum(clearance, 0.6) + 0.25 * (dirs @ away) - 0.1 * np.abs(angles) / (math.pi / 2)
        )
        # A clearance that crosses the touch line in our half gives them a free kick there.
        dy = np.abs(dirs[:, 1])
        to_side = np.where(
            dy > 1e-6,
            (f.half_width - 0.1 - np.sign(dirs[:, 1]) * ball[1]) / np.maximum(dy, 1e-6),
            np.inf,
        )
        out_x = ball[0] + to_side * dirs[:, 0]
        score = score - np.where(out_x < prm.clear_out_x, 0.4, 0.0)
        score = np.where(ok, score, -math.inf)
        return dirs[int(np.argmax(score))]

    # ----- the state machine ---------------------------------------------------------------------

    def _next_state(self, ctx: TacticContext, robot: RobotState) -> GoalieState:
        prm = self.params
        s = self.state
        game = ctx.game
        if self.shot(ctx, loose=s is GoalieState.INTERCEPT) is not None:
            return GoalieState.INTERCEPT
        if game.phase in (Phase.PENALTY_PREPARE, Phase.PENALTY) and game.ours is False:
            return GoalieState.PENALTY_LINE
        if s in (GoalieState.CLEAR_APPROACH, GoalieState.CLEAR_KICK):
            if not self._ball_clearable(ctx, prm.clear_leave_margin, prm.clear_done_speed):
                return GoalieState.COVER
            return self._clear_substate(ctx, robot)
        if self._ball_clearable(ctx, 0.0, prm.clear_max_speed):
            self._clear_dir = None
            return GoalieState.CLEAR_APPROACH
        return GoalieState.COVER

    def _clear_substate(self, ctx: TacticContext, robot: RobotState) -> GoalieState:
        prm = self.params
        f = ctx.world.field
        ball = ball_xy(ctx.world)
        d = self._clear_dir if self._clear_dir is not None else np.array([1.0, 0.0])
        if self.state is GoalieState.CLEAR_APPROACH:
            spot = ball - d * (robot_radius(f) + f.ball_radius + prm.approach_gap)
            aimed = abs(math.remainder(robot.heading - math.atan2(d[1], d[0]), 2 * math.pi))
            if math.hypot(*(robot.pos - spot)) < prm.place_tolerance and aimed < prm.aim_tolerance:
                return GoalieState.CLEAR_KICK
            return GoalieState.CLEAR_APPROACH
        rel = ball - robot.pos
        off = abs(math.remainder(math.atan2(rel[1], rel[0]) - robot.heading, 2 * math.pi))
        far = math.hypot(*rel) > robot_radius(f) + f.ball_radius + prm.approach_gap + 0.1
        if off > prm.lost_ball_angle or far:
            return GoalieState.CLEAR_APPROACH
        return GoalieState.CLEAR_KICK

    # ----- Tactic --------------------------------------------------------------------------------

    def step(self, ctx: TacticContext, robot: RobotState) -> Intent:
        f = ctx.world.field
        prm = self.params
        ball = ball_xy(ctx.world)
        if ctx.game.phase in (Phase.HALT, Phase.TIMEOUT):
            # A timeout stops the team where it is (plays/team_timeout.ply), the keeper too.
            p = finite_xy(robot.pos)
            label = "goalie halt" if ctx.game.phase is Phase.HALT else "goalie timeout"
            return Intent(
                (float(p[0]), float(p[1])),
                heading=None,
                allow_own_defense_area=True,
                label=label,
            )
        new = self._next_state(ctx, robot)
        if new is not GoalieState.INTERCEPT:
            self._intercept = None
        self.state = new
        self.debug["state"] = new.value
        kick = 0.0
        max_speed = None
        avoid = False
        if new is GoalieState.INTERCEPT:
            traj, t_cross = self.shot(ctx, loose=True)
            p = self.intercept_point(ctx, robot, traj, t_cross)
            heading = facing(p, ball)
            # Behind the ball (farther from the goal than it is): go round, never push it in.
            avoid = robot.pos[0] > ball[0]
        elif new is GoalieState.PENALTY_LINE:
            p = self.penalty_position(ctx)
            heading = facing(p, ball)
        elif new in (GoalieState.CLEAR_APPROACH, GoalieState.CLEAR_KICK):
            moved = self._clear_from is None or math.hypot(*(ball - self._clear_from)) > 0.2
            if self._clear_dir is None or moved:
                self._clear_dir = self.clear_direction(ctx, robot.robot_id)
                self._clear_from = ball.copy()
            d = self._clear_dir
            heading = math.atan2(d[1], d[0])
            if new is GoalieState.CLEAR_APPROACH:
                p = ball - d * (robot_radius(f) + f.ball_radius + prm.approach_gap)
                avoid = True
            else:
                p = ball + 0.05 * d  # through the ball: the kicker fires on contact
                # Far upfield, but stopping inside the field (no free kick for them).
                kick = kick_speed_for(in_field_speed(f, ball, heading, prm.kick_speed), robot)
                max_speed = prm.kick_approach_speed
        else:
            p = self.cover_position(ctx)
            heading = facing(p, ball)
        p = legalize(ctx, p, goalie=True, robot=robot)
        self._last = p
        self.debug["target"] = (float(p[0]), float(p[1]))
        return Intent(
            (float(p[0]), float(p[1])),
            heading=heading,
            avoid_ball=avoid,
            max_speed=max_speed,
            allow_own_defense_area=True,
            kick_speed=kick,
            priority=1,  # stopping a shot beats everyone else's plans in the safety search
            label=f"goalie {new.value}",
        )

    def target(self, ctx: TacticContext) -> np.ndarray:
        if self._last is not None:
            return self._last
        return legalize(ctx, self.cover_position(ctx), goalie=True)

    def estimated_time(self, ctx: TacticContext, robot: RobotState) -> float:
        return travel_time(robot, self.target(ctx))


def build(call: TacticCall) -> Goalie:
    return Goalie()
