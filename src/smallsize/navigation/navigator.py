"""The navigator: one call per frame turns the whole team's targets into velocity commands.

    nav = Navigator(field, rng=np.random.default_rng(seed))
    out = nav.step(world, [NavTarget(0, (1.0, 2.0), heading=0.0), ...], NavigationRules.stop())
    out.commands   # RobotCommand per target: forward/left/angular set, kick/dribble left at 0
    out.paths      # robot id -> (k, 2) planned polyline, for the viewer and the log

Per frame:
1. Obstacles for the whole team at once (`_Frame`): every robot as a disc (a moving robot as a
   chain of discs covering where it will be within `sweep_time_*` at constant velocity), the
   goals, the defense areas, the field boundary, and the game state's zones from
   `NavigationRules`; plus, for each of our robots, which of them apply to it (not itself, not its
   own defense area if it is the goalie, no ball zone for an exempt kicker, ...).
2. Every target inside an obstacle is moved to the nearest free point, and every robot's straight
   line to its target is checked, in one query each for the whole team.
3. Robots whose line is blocked plan with ERRT (`errt.Planner`), each with its own waypoint cache.
4. Each robot's next command comes from the synchronized trapezoidal profile (`motion`) toward
   its next waypoint; at an intermediate waypoint the profile aims beyond it by the braking
   distance of the speed the turn there allows, so the robot does not stop at every corner.
5. The dynamic safety search (`safety`) checks all commands together and replaces unsafe ones.
6. World velocities become local (forward, left) commands.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from smallsize.geom import FieldGeometry
from smallsize.navigation.errt import ERRTParams, Planner, PlanResult, WaypointCache
from smallsize.navigation.motion import (
    MotionLimits,
    MotionParams,
    next_angular_velocity,
    next_velocity,
)
from smallsize.navigation.obstacles import ObstacleSet, box_from_rect, stadium
from smallsize.navigation.rules import NavigationRules
from smallsize.navigation.safety import SafetyParams, StaticObstacles, safety_search
from smallsize.navigation.warmup import warm_up
from smallsize.world.command import RobotCommand
from smallsize.world.state import WorldState

__all__ = ["NavOutput", "NavTarget", "NavigationParams", "Navigator"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class NavTarget:
    """Where one of our robots should go, and how (team-normalized frame, SI)."""

    robot_id: int
    pos: tuple[float, float]
    heading: float | None = None  # rad; None keeps the current heading
    avoid_ball: bool = False  # keep off the ball (driving around it to get behind it)
    max_speed: float | None = None  # m/s, on top of the robot's and the rules' limits
    is_goalie: bool = False  # may enter our defense area; exempt from the penalty line
    allow_own_defense_area: bool = False
    allow_their_defense_area: bool = False
    # May go past the field lines up to the wall (ball placement of a ball that went out).
    allow_outside_field: bool = False
    priority: int = 0  # higher goes first in the safety search (ties: list order)

    def __post_init__(self) -> None:
        p = self.pos
        # Fast path: already two Python floats (an Intent's position); else through NumPy.
        if not (type(p) is tuple and len(p) == 2 and type(p[0]) is float and type(p[1]) is float):
            p = tuple(float(v) for v in np.asarray(p, dtype=np.float64).reshape(-1))
        if len(p) != 2 or not (math.isfinite(p[0]) and math.isfinite(p[1])):
            raise ValueError(f"NavTarget {self.robot_id}: pos must be 2 finite numbers, got {p}")
        object.__setattr__(self, "pos", p)
        if self.heading is not None and not math.isfinite(self.heading):
            raise ValueError(f"NavTarget {self.robot_id}: heading must be finite or None")
        if self.max_speed is not None and not self.max_speed > 0.0:
            raise ValueError(f"NavTarget {self.robot_id}: max_speed must be positive")


@dataclass(frozen=True)
class NavigationParams:
    """Navigation settings (m, s, m/s). Each one-line comment says why the value is what it is."""

    errt: ERRTParams = field(default_factory=ERRTParams)
    safety: SafetyParams = field(default_factory=SafetyParams)
    motion: MotionParams = field(default_factory=MotionParams)
    # Gap kept between robot edges on planned paths: tracking error and vision noise live here
    # (the safety search keeps its own, smaller margin as the hard limit).
    robot_margin: float = 0.04
    # A moving opponent blocks where it will be within this time at constant velocity.
    sweep_time_theirs: float = 0.4
    # Our own robots need none: the safety search knows their commands, and a sweep would block
    # the ground a teammate may not take after all (and costs planning time).
    sweep_time_ours: float = 0.0
    sweep_min_speed: float = 0.15  # slower robots count as standing (vision noise)
    ball_margin: float = 0.03  # kept between robot edge and ball surface when avoiding the ball
    # Kept beyond the rules' zones (ball distance, defense areas, placement, halves), so that
    # tracking error never takes the robot across a rule line.
    zone_margin: float = 0.06
    # The ball's 0.5 m keep-out gets more: the ball moves (their kicker lines up, it rolls)
    # and we see it a few frames late, and being inside it is a foul at once.
    ball_keepout_margin: float = 0.15
    field_margin: float = 0.1  # how far past the field lines a robot centre may go
    wall_margin: float = 0.03  # kept from the boundary wall (also caps field_margin)
    # Planned this far below a rule speed limit (STOP's 1.5 m/s): the robot overshoots commands
    # briefly when a limit starts, and the referee measures with noisy vision.
    speed_limit_margin: float = 0.25
    frame_dt: float = 1.0 / 60.0  # s, the control period (one vision frame)
    # The profile starts from the velocity commanded last frame, not the measured one, while the
    # two agree this well (m/s, rad/s): the measured velocity lags the setpoint by a few cm/s,
    # and starting from it every frame would brake too gently and overshoot (the firmware ramps
    # from its setpoint the same way). Further off (pushed, blocked), the measurement wins.
    setpoint_tolerance: float = 0.3
    angular_setpoint_tolerance: float = 1.0
    use_safety: bool = True  # run the dynamic safety search (off only for experiments)
    # Beyond the rules' ball keep-out, kept by the safety search's evasive replacements.
    safety_keep_out_margin: float = 0.05


@dataclass(frozen=True)
class NavOutput:
    """One frame's result."""

    commands: tuple[RobotCommand, ...]  # one per target whose robot is on the field
    paths: dict[int, np.ndarray]  # robot id -> (k, 2) polyline from the robot to its goal
    goals: dict[
        int, np.ndarray
    ]  # robot id -> the goal used (the target, or the nearest free point)
    debug: dict  # for the viewer and the log (JSON-friendly)


# Column kinds of the team-wide obstacle set, for the per-robot masks.
_ROBOT, _BALL, _KEEPOUT, _CIRCLE, _PLACE = range(5)
_GOAL, _OWN_DA, _THEIR_DA, _PLACE_BOX = range(5, 9)
_KEEP_IN, _OWN_HALF, _PENALTY = range(9, 12)
_N_KINDS = 12


class Navigator:
    """ERRT + motion profiles + dynamic safety search for the whole team, once per frame.

    Owns the per-robot waypoint caches and the random generator (pass one derived from the match
    seed: the same seed and inputs give the same commands).
    """

    def __init__(
        self,
        field: FieldGeometry,
        params: NavigationParams | None = None,
        limits: MotionLimits | None = None,
        rng: np.random.Generator | None = None,
    ) -> None:
        self.field = field
        self.params = params or NavigationParams()
        self.limits = limits or MotionLimits()
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.planner = Planner(self.params.errt)
        self.caches: dict[int, WaypointCache] = {}
        # robot id -> (time, vx, vy, omega) commanded last frame, for the profiles' start
        self._setpoints: dict[int, tuple[float, float, float, float]] = {}
        self._static_for: FieldGeometry | None = None
        self._set_field(field)
        # The compiled kernels load now (once per process), not in the first frame's budget.
        warm_up(once=True)

    # ----- static parts of the field ------------------------------------------------------

    def _set_field(self, f: FieldGeometry) -> None:
        prm, r = self.params, self.limits.radius
        self.field = f
        hl, hw = f.half_length, f.half_width
        x_lim = min(hl + prm.field_margin, hl + f.boundary_width_goal_line - r - prm.wall_margin)
        y_lim = min(hw + prm.field_margin, hw + f.boundary_width - r - prm.wall_margin)
        self._keep_in = np.array(
            [[1.0, 0.0, x_lim], [-1.0, 0.0, x_lim], [0.0, 1.0, y_lim], [0.0, -1.0, y_lim]]
        )
        self._bounds = (-x_lim, x_lim, -y_lim, y_lim)
        gw, depth, th = f.goal_width / 2.0, f.goal_depth, f.goal_wall_thickness
        self._goals = np.array(
            [
                box_from_rect(-hl - depth - th, -hl, -gw - th, gw + th, r),
                box_from_rect(hl, hl + depth + th, -gw - th, gw + th, r),
            ]
        )
        self._own_da = f.our_defense_area
        self._their_da = f.their_defense_area
        # The safety search's walls: the carpet's boundary wall and the goals' three walls each.
        wx, wy = hl + f.boundary_width_goal_line - r, hw + f.boundary_width - r
        walls = []
        for s in (-1.0, 1.0):
            back = s * (hl + depth)
            xs = sorted((back, back + s * th))
            walls.append((xs[0] - r, xs[1] + r, -gw - th - r, gw + th + r))
            xs = sorted((s * hl, back + s * th))
            walls.append((xs[0] - r, xs[1] + r, gw - r, gw + th + r))
            walls.append((xs[0] - r, xs[1] + r, -gw - th - r, -gw + r))
        self._safety_static = StaticObstacles((-wx, wx, -wy, wy), np.array(walls))
        self._static_for = f
        self._static_cols: dict = {}  # rules' flags -> `_frame_static`

    def _frame_static(self, rules: NavigationRules):
        """The obstacle columns of a frame that depend only on the field and the rules' flags:
        (the goal and defense area boxes (4, 6), the keep-in half-planes (H, 3), their kinds),
        built once per combination (the same floats as building them each frame)."""
        key = (
            rules.their_defense_area_distance,
            rules.own_half,
            rules.penalty_line_x,
            rules.penalty_side,
        )
        hit = self._static_cols.get(key)
        if hit is not None:
            return hit
        prm, r_self = self.params, self.limits.radius
        da = self._own_da
        grow = r_self + prm.zone_margin
        own = box_from_rect(da.x_min, da.x_max, da.y_min, da.y_max, grow)
        da = self._their_da
        grow_t = grow + rules.their_defense_area_distance
        if rules.their_defense_area_distance > 0.0:
            # STOP's 0.2 m line is judged at once after its grace, with noisy vision: more room.
            grow_t += prm.zone_margin
        theirs = box_from_rect(da.x_min, da.x_max, da.y_min, da.y_max, grow_t)
        boxes = np.concatenate([self._goals, np.array([own]), np.array([theirs])])
        planes = [self._keep_in]
        kinds = [_KEEP_IN] * 4
        if rules.own_half:
            planes.append(np.array([[1.0, 0.0, -(r_self + prm.zone_margin)]]))
            kinds.append(_OWN_HALF)
        if rules.penalty_line_x is not None:
            side = rules.penalty_side  # -1: keep x <= line - r; +1: keep x >= line + r
            edge = r_self + prm.zone_margin
            planes.append(
                np.array([[-side * 1.0, 0.0, -side * (rules.penalty_line_x + side * edge)]])
            )
            kinds.append(_PENALTY)
        # Writeable like the per-frame arrays were (a read-only array is another type to the
        # compiled kernels, which would load a second version of each); nobody writes them.
        plane_arr = np.ascontiguousarray(np.concatenate(planes))
        if len(self._static_cols) >= 64:
            self._static_cols.clear()
        hit = (boxes, plane_arr, kinds)
        self._static_cols[key] = hit
        return hit

    # ----- the frame ----------------------------------------------------------------------

    def obstacles_for(
        self, world: WorldState, target: NavTarget, rules: NavigationRules | None = None
    ) -> ObstacleSet:
        """The obstacle set robot `target.robot_id` plans in this frame (tests, tools, bench)."""
        if world.field is not self._static_for and world.field != self._static_for:
            self._set_field(world.field)
        robot = world.our_robot(target.robot_id)
        if robot is None:
            raise KeyError(f"robot {target.robot_id} is not in world.ours")
        frame = _Frame(self, world, [(target, robot)], rules or NavigationRules())
        return frame.obstacles.subset(frame.masks[0])

    def step(
        self,
        world: WorldState,
        targets: Sequence[NavTarget],
        rules: NavigationRules | None = None,
        debug: bool = True,
    ) -> NavOutput:
        """Velocity commands for every target whose robot is on the field.

        debug=False leaves the paths and moved goals out of `NavOutput.debug` (a caller that
        never reads them: the scripted opponents); the commands are the same."""
        t_start = time.perf_counter()
        rules = rules or NavigationRules()
        if world.field is not self._static_for and world.field != self._static_for:
            self._set_field(world.field)
        prm, lim = self.params, self.limits
        ours = {r.robot_id: r for r in world.ours}
        active: list[tuple[NavTarget, object]] = []
        skipped = []
        for tg in targets:
            robot = ours.get(tg.robot_id)
            if robot is None or not math.isfinite(
                float(robot.pos[0] + robot.pos[1] + robot.vel[0] + robot.vel[1])
                + robot.heading
                + robot.omega
            ):
                skipped.append(tg.robot_id)
                continue
            active.append((tg, robot))
        if skipped:
            log.debug("navigation: no usable state for robots %s", skipped)
        if rules.halt:
            cmds = tuple(RobotCommand(tg.robot_id) for tg, _ in active)
            return NavOutput(cmds, {}, {}, {"halt": True, "skipped": skipped})
        n = len(active)
        if n == 0:
            return NavOutput((), {}, {}, {"skipped": skipped})

        frame = _Frame(self, world, active, rules)
        starts = np.array([r.pos for _, r in active], dtype=np.float64)
        goals = np.array([tg.pos for tg, _ in active], dtype=np.float64)
        # Goals inside obstacles move to the nearest free point, and every straight line is
        # checked: one query for the team (a zero-length ray at a goal says whether it is free).
        obs, masks = frame.obstacles, frame.masks
        t = obs.ray_cast(
            np.concatenate([starts, goals]),
            np.concatenate([goals, goals]),
            np.concatenate([masks, masks]),
        )
        moved = {}
        inside = np.flatnonzero(t[n:] < 1.0)
        for i in inside:
            goals[i] = obs.nearest_free(goals[i], masks[i], prm.errt.goal_clearance)
            moved[active[i][0].robot_id] = goals[i].copy()
        direct = t[:n] >= 1.0
        if len(inside):
            direct[inside] = obs.ray_cast(starts[inside], goals[inside], masks[inside]) >= 1.0
        paths: dict[int, np.ndarray] = {}
        # A robot that starts inside an obstacle (deep in a defense area it must leave, inside a
        # rule zone that just began) first drives straight to the nearest free point, unless
        # another obstacle is on that line (the ball's keep-out circle between it and the
        # penalty line) or no way out was found: then the planner takes it, whose segments may
        # leave the obstacles they start in, so it gets out around what is in the way.
        trapped = np.flatnonzero(~direct & ~obs.points_free(starts, masks))
        for i in trapped:
            exit_point = obs.nearest_free(starts[i], masks[i], prm.errt.goal_clearance)
            if np.array_equal(exit_point, starts[i]):
                continue
            if obs.ray_cast(starts[i], exit_point, masks[i] & _free_of(obs, starts[i]))[0] < 1.0:
                continue
            paths[active[i][0].robot_id] = np.stack([starts[i], exit_point])
            direct[i] = True
        lines = np.stack([starts, goals], axis=1)  # (n, 2, 2): one stack, not one per robot
        for i in np.flatnonzero(direct):
            paths.setdefault(active[i][0].robot_id, lines[i])
        # ERRT for the blocked ones, all in lockstep.
        plans: dict[int, PlanResult] = {}
        blocked = np.flatnonzero(~direct)
        if len(blocked):
            caches = []
            for i in blocked:
                rid = active[i][0].robot_id
                if rid not in self.caches:
                    self.caches[rid] = WaypointCache(prm.errt.cache_size)
                caches.append(self.caches[rid])
            results = self.planner.plan_many(
                starts[blocked], goals[blocked], obs, self.rng, caches, masks[blocked], True
            )
            for i, res in zip(blocked, results, strict=True):
                rid = active[i][0].robot_id
                plans[rid] = res
                paths[rid] = res.path

        # Motion: the profile toward the next waypoint, for each robot.
        dt = prm.frame_dt
        mp = prm.motion
        a_plan = lim.max_accel * mp.accel_fraction
        v_rule = (
            math.inf if rules.speed_limit is None else rules.speed_limit - prm.speed_limit_margin
        )
        v_caps = np.empty(n)
        v_start = np.empty((n, 2))  # the velocity each robot's ramp starts from this frame
        desired = np.empty((n, 2))
        omega = np.empty(n)
        for i, (tg, robot) in enumerate(active):
            v_cap = min(lim.max_speed * mp.speed_fraction, v_rule)
            if tg.max_speed is not None:
                v_cap = min(v_cap, tg.max_speed)
            v_cap = max(v_cap, 0.05)
            v_caps[i] = v_cap
            aim = _aim_point(paths[tg.robot_id], v_cap, a_plan, mp.corner_speed_fraction)
            pos = (float(robot.pos[0]), float(robot.pos[1]))
            vel = (float(robot.vel[0]), float(robot.vel[1]))
            w0 = float(robot.omega)
            sp = self._setpoints.get(tg.robot_id)
            if sp is not None and 0.0 < world.t - sp[0] <= 2.5 * dt:
                if math.hypot(sp[1] - vel[0], sp[2] - vel[1]) <= prm.setpoint_tolerance:
                    vel = (sp[1], sp[2])
                if abs(sp[3] - w0) <= prm.angular_setpoint_tolerance:
                    w0 = sp[3]
            v_start[i] = vel
            desired[i] = next_velocity(pos, vel, aim, v_cap, a_plan, dt, mp.sync_iterations)
            heading_goal = robot.heading if tg.heading is None else tg.heading
            omega[i] = next_angular_velocity(
                robot.heading,
                w0,
                heading_goal,
                lim.max_angular_speed * mp.angular_speed_fraction,
                lim.max_angular_accel * mp.angular_accel_fraction,
                dt,
            )

        # Dynamic safety search over the whole team.
        changed: list[int] = []
        unsafe: list[int] = []
        t_safety = time.perf_counter()
        if prm.use_safety:
            order = sorted(range(n), key=lambda i: (-active[i][0].priority, i))
            # From the setpoint, like the profiles: braking commanded relative to the lagging
            # measurement would brake more gently than the search assumes.
            res = safety_search(
                starts,
                v_start,
                desired,
                np.full(n, lim.max_accel),
                np.full(n, lim.max_brake),
                v_caps,
                np.full(n, lim.radius),
                np.array(order),
                frame.others_pos,
                frame.others_vel,
                frame.others_radius,
                self._safety_static,
                dt,
                self.rng,
                prm.safety,
                _safety_keep_out(world, rules, active, lim.radius, prm),
            )
            desired = res.commands
            changed = [active[i][0].robot_id for i in np.flatnonzero(res.changed)]
            unsafe = [active[i][0].robot_id for i in np.flatnonzero(res.unsafe)]
        t_safety = time.perf_counter() - t_safety

        cmds = []
        for i, (tg, robot) in enumerate(active):
            self._setpoints[tg.robot_id] = (
                world.t,
                float(desired[i, 0]),
                float(desired[i, 1]),
                float(omega[i]),
            )
            c, s = math.cos(robot.heading), math.sin(robot.heading)
            vx, vy = float(desired[i, 0]), float(desired[i, 1])
            cmds.append(
                RobotCommand(
                    tg.robot_id, forward=c * vx + s * vy, left=-s * vx + c * vy, angular=omega[i]
                )
            )
        info = {
            "paths": (
                [{"robot_id": rid, "points": p.round(4).tolist()} for rid, p in paths.items()]
                if debug
                else []
            ),
            "goals_moved": {rid: g.round(4).tolist() for rid, g in moved.items()} if debug else {},
            "planned": sorted(plans),
            "failed": sorted(rid for rid, p in plans.items() if not p.reached),
            "safety_changed": changed,
            "safety_unsafe": unsafe,
            "skipped": skipped,
            "safety_ms": round(t_safety * 1e3, 4),
            "ms": round((time.perf_counter() - t_start) * 1e3, 4),
        }
        goals_used = {tg.robot_id: goals[i].copy() for i, (tg, _) in enumerate(active)}
        return NavOutput(tuple(cmds), paths, goals_used, info)


def _free_of(obs: ObstacleSet, p: np.ndarray) -> np.ndarray:
    """(len(obs),) True for the obstacles that do not contain point p."""
    return obs.points_free(np.broadcast_to(p, (len(obs), 2)), np.eye(len(obs), dtype=bool))


def _safety_keep_out(world, rules: NavigationRules, active, radius: float, prm):
    """The rules' ball keep-out for the safety search (see safety_search), or None."""
    if rules.ball_keepout is None:
        return None
    bx, by = float(world.ball.pos[0]), float(world.ball.pos[1])
    if not (math.isfinite(bx) and math.isfinite(by)):
        return None
    applies = np.array([rules.binds(tg.robot_id) for tg, _ in active], dtype=bool)
    return bx, by, rules.ball_keepout + radius + prm.safety_keep_out_margin, applies


def _aim_point(path: np.ndarray, v_cap: float, a: float, corner_fraction: float):
    """Where the profile should head: the next waypoint, or beyond it at a corner.

    At an intermediate waypoint the robot may pass at the speed the turn allows,
    v = v_cap * corner_fraction * (1 + cos(turn)) / 2, but no faster than it can still stop
    within the rest of the path; aiming that speed's braking distance beyond the waypoint makes
    the profile arrive there with about that speed.
    """
    pts = path.tolist()  # plain floats: cheaper than NumPy calls for a handful of vertices
    if len(pts) < 2:
        return (pts[0][0], pts[0][1])
    (x0, y0), (wx, wy) = pts[0], pts[1]
    if len(pts) == 2:
        return (wx, wy)
    d1x, d1y = wx - x0, wy - y0
    d2x, d2y = pts[2][0] - wx, pts[2][1] - wy
    l1, l2 = math.hypot(d1x, d1y), math.hypot(d2x, d2y)
    if l1 < 1e-6 or l2 < 1e-6:
        return (wx, wy)
    cos_turn = (d1x * d2x + d1y * d2y) / (l1 * l2)
    rest = float(np.hypot(*np.diff(path[1:], axis=0).T).sum())
    v = min(v_cap * corner_fraction * 0.5 * (1.0 + cos_turn), math.sqrt(2.0 * a * rest))
    extra = v * v / (2.0 * a)
    return (wx + d1x / l1 * extra, wy + d1y / l1 * extra)


class _Frame:
    """The team-wide obstacle set of one frame and each robot's mask over it.

    Columns, in order: discs (every robot, the end discs of the moving ones' sweeps, the ball,
    the ball's keep-out, the centre circle, the placement stadium's ends), boxes (the sweeps'
    middles, the goals, our and their defense area, the placement stadium's middle), keep-in
    half-planes (the field, our half, the penalty line). The parts that depend only on the field
    and the rules' flags are built once per Navigator (`Navigator._frame_static`).
    """

    def __init__(
        self,
        nav: Navigator,
        world: WorldState,
        active: list[tuple[NavTarget, object]],
        rules: NavigationRules,
    ) -> None:
        prm, r_self = nav.params, nav.limits.radius
        f = world.field
        # All robots, ours first: positions, velocities, radii (robots are all rule-sized).
        ours, theirs = world.ours, world.theirs
        n_ours = len(ours)
        robots = [*ours, *theirs]
        n_rob = len(robots)
        if robots:
            rp = np.concatenate([r.pos for r in robots]).astype(np.float64).reshape(-1, 2)
            rv = np.concatenate([r.vel for r in robots]).astype(np.float64).reshape(-1, 2)
        else:
            rp = rv = np.zeros((0, 2))
        fin = np.isfinite(rp)
        ok = fin[:, 0] & fin[:, 1]
        vfin = np.isfinite(rv)
        if not vfin.all():
            rv[~vfin] = 0.0
        index_of = {ours[k].robot_id: k for k in range(n_ours)}
        self_list = [index_of[tg.robot_id] for tg, _ in active]
        self_idx = np.array(self_list, dtype=np.int64)
        # The safety search predicts everyone it does not drive at constant velocity.
        other = ok.copy()
        other[self_idx] = False
        self.others_pos = rp[other]
        self.others_vel = rv[other]
        self.others_radius = np.full(int(np.count_nonzero(other)), f.max_robot_radius)

        # Each robot is a disc; a moving one is the stadium its disc sweeps within the
        # look-ahead at constant velocity (the end discs plus the box between them).
        base = f.max_robot_radius + r_self + prm.robot_margin
        st_ours, st_theirs = prm.sweep_time_ours, prm.sweep_time_theirs
        sweep_t = np.empty(n_rob)
        sweep_t[:n_ours] = st_ours
        sweep_t[n_ours:] = st_theirs
        speed = np.hypot(rv[:, 0], rv[:, 1])
        moving = ok & (speed > prm.sweep_min_speed)
        if not st_ours > 0.0:
            moving[:n_ours] = False
        if not st_theirs > 0.0:
            moving[n_ours:] = False
        idx_all = np.flatnonzero(ok)
        idx_mov = np.flatnonzero(moving)
        n_all, n_mov = len(idx_all), len(idx_mov)
        ball = world.ball.pos
        bx, by = float(ball[0]), float(ball[1])
        ball_ok = math.isfinite(bx) and math.isfinite(by)
        extra: list[tuple[float, float, float]] = []  # ball, keep-out and circle discs
        extra_kinds: list[int] = []
        if ball_ok and any(tg.avoid_ball for tg, _ in active):
            extra.append((bx, by, f.ball_radius + r_self + prm.ball_margin))
            extra_kinds.append(_BALL)
        if ball_ok and rules.ball_keepout is not None:
            extra.append((bx, by, rules.ball_keepout + r_self + prm.ball_keepout_margin))
            extra_kinds.append(_KEEPOUT)
        if rules.center_circle:
            extra.append((0.0, 0.0, f.center_circle_radius + r_self + prm.zone_margin))
            extra_kinds.append(_CIRCLE)
        place = None
        if rules.placement is not None:
            place = stadium(
                rules.placement[0],
                rules.placement[1],
                rules.placement_distance + r_self + prm.zone_margin,
            )
            extra_kinds += [_PLACE, _PLACE]
        fixed_boxes, planes, plane_kinds = nav._frame_static(rules)
        n_extra = len(extra_kinds)

        n_disc = n_all + n_mov + n_extra
        disc_arr = np.empty((n_disc, 3))
        disc_arr[:n_all, :2] = rp[idx_all]
        disc_arr[: n_all + n_mov, 2] = base
        n_box = n_mov + len(fixed_boxes) + (1 if place is not None else 0)
        box_arr = np.empty((n_box, 6))
        if n_mov:
            ends = rp[idx_mov] + rv[idx_mov] * sweep_t[idx_mov, None]
            disc_arr[n_all : n_all + n_mov, :2] = ends
            u = rv[idx_mov] / speed[idx_mov, None]
            box_arr[:n_mov, 0:2] = 0.5 * (rp[idx_mov] + ends)
            box_arr[:n_mov, 2:4] = u
            box_arr[:n_mov, 4] = 0.5 * speed[idx_mov] * sweep_t[idx_mov]
            box_arr[:n_mov, 5] = base
        k0 = n_all + n_mov
        if extra:
            disc_arr[k0 : k0 + len(extra)] = extra
        box_arr[n_mov : n_mov + len(fixed_boxes)] = fixed_boxes
        if place is not None:
            disc_arr[k0 + len(extra) :] = place[0]
            box_arr[n_mov + len(fixed_boxes) :] = place[1]
        # Kinds and owners of every column (the owner: the robot index of a robot's disc or
        # sweep, else -1).
        kind_list = [_ROBOT] * (n_all + n_mov) + extra_kinds + [_ROBOT] * n_mov
        kind_list += [_GOAL, _GOAL, _OWN_DA, _THEIR_DA]
        if place is not None:
            kind_list.append(_PLACE_BOX)
        kind_list += plane_kinds
        kind = np.array(kind_list)
        n_cols = len(kind_list)
        owner_all = np.full(n_cols, -1)
        owner_all[:n_all] = idx_all
        owner_all[n_all : n_all + n_mov] = idx_mov
        owner_all[n_disc : n_disc + n_mov] = idx_mov
        self.obstacles = ObstacleSet(disc_arr, box_arr, planes, bounds=nav._bounds)
        self.kind = kind

        # Masks: which columns apply to which of the active robots. A table of which kinds
        # apply to each robot, then every column by its kind, minus the robot's own disc(s).
        rows = []
        for tg, _ in active:
            a = [True] * _N_KINDS
            a[_BALL] = tg.avoid_ball
            if not rules.binds(tg.robot_id):
                for k in (_KEEPOUT, _CIRCLE, _PLACE, _PLACE_BOX, _OWN_HALF, _PENALTY):
                    a[k] = False
            if tg.is_goalie or tg.allow_own_defense_area:
                a[_OWN_DA] = False
            if tg.allow_their_defense_area:
                a[_THEIR_DA] = False
            if tg.is_goalie:
                a[_PENALTY] = False
            if tg.allow_outside_field:
                a[_KEEP_IN] = False
            rows.append(a)
        allowed = np.array(rows, dtype=bool).reshape(len(active), _N_KINDS)
        masks = allowed[:, kind]
        masks &= owner_all[None, :] != self_idx[:, None]
        self.masks = masks
