"""Navigation timing on a Division A field with 21 other robots, on one core.

    python bench/navigation.py [--seed N] [--episodes N] [--frames N]
    smallsize bench navigation

The world is kinematic (no physics: the figures are the navigation's, not the simulator's):
opponents drive at random velocities up to 2 m/s and bounce off the field's edges; our robots
follow what navigation commands exactly.

- errt_plan_ms_p50 / _p99: one robot crossing the field to random goals among 10 teammates and
  11 opponents, replanning every frame (so the waypoint cache works as in a match); the time of
  `Planner.plan`, straight-line check included, over every frame. The same figures over only the
  frames whose straight line was blocked (where ERRT actually grows a tree) are given as
  errt_blocked_ms_*, with the share of such frames.
- plain_rrt_time_ratio / plain_rrt_length_ratio: a plain RRT (no goal bias, no waypoint cache,
  everything else the same) on exactly the same blocked problems, each frame: mean plain time /
  mean ERRT time, and mean plain path length / mean ERRT path length (frames both solved).
- dss_ms_11 (median, and _p99): the safety search for 11 robots against 11 opponents, as timed
  inside the navigator; nav_ms_11_p50 / _p99: the whole `Navigator.step` for 11 robots driving
  to random goals (each sees 21 other robots).

Targets (issue 5): ERRT median <= 0.2 ms and p99 <= 1 ms; 11-robot call p99 <= 3 ms, on one
core. The *_ms_* figures (and `meets_targets`) are wall-clock (time.perf_counter); *_cpu_ms_* are
the same calls' CPU time (time.thread_time, and `meets_targets_cpu`), which leaves out the time
the process was not running: on a shared machine the wall-clock tails include other processes'
turns (`load_avg` gives the machine's 1-minute load average before and after). The compiled
kernels are loaded (or compiled) by an untimed `warm_up()` first, as a Navigator does when built.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import time
from typing import Any

import _common
import numpy as np

from smallsize.geom import FieldGeometry
from smallsize.navigation import (
    NavigationParams,
    Navigator,
    NavTarget,
    Planner,
    WaypointCache,
    warm_up,
)
from smallsize.navigation.errt import plain_rrt_params
from smallsize.world.state import BallState, RobotState, WorldState

TARGETS = {"errt_plan_ms_p50": 0.2, "errt_plan_ms_p99": 1.0, "nav_ms_11_p99": 3.0}
# The same targets on the CPU-time figures.
CPU_KEYS = {
    "errt_plan_ms_p50": "errt_plan_cpu_ms_p50",
    "errt_plan_ms_p99": "errt_plan_cpu_ms_p99",
    "nav_ms_11_p99": "nav_cpu_ms_11_p99",
}
DT = 1.0 / 60.0


class _Opponents:
    """11 robots driving straight at random speeds, bouncing off the field's edges."""

    def __init__(self, rng: np.random.Generator, field: FieldGeometry, n: int = 11) -> None:
        self.rng, self.hl, self.hw = rng, field.half_length - 0.2, field.half_width - 0.2
        self.pos = rng.uniform([-self.hl, -self.hw], [self.hl, self.hw], (n, 2))
        self.vel = self._draw(n)

    def _draw(self, n: int) -> np.ndarray:
        ang = self.rng.uniform(0, 2 * np.pi, n)
        speed = self.rng.uniform(0.0, 2.0, n)
        return np.stack([speed * np.cos(ang), speed * np.sin(ang)], axis=1)

    def step(self) -> None:
        self.pos += self.vel * DT
        for k, lim in ((0, self.hl), (1, self.hw)):
            out = np.abs(self.pos[:, k]) > lim
            self.vel[out, k] *= -1.0
            self.pos[:, k] = np.clip(self.pos[:, k], -lim, lim)
        change = self.rng.random(len(self.pos)) < 0.01  # a new heading now and then
        if change.any():
            self.vel[change] = self._draw(int(change.sum()))

    def states(self) -> tuple[RobotState, ...]:
        return tuple(
            RobotState(k, self.pos[k].copy(), 0.0, self.vel[k].copy(), 0.0)
            for k in range(len(self.pos))
        )


def _world(field, t, ours_pos, ours_vel, heading, opp: _Opponents) -> WorldState:
    ours = tuple(
        RobotState(k, ours_pos[k].copy(), float(heading[k]), ours_vel[k].copy(), 0.0)
        for k in range(len(ours_pos))
    )
    ball = BallState(np.array([0.0, 0.0, 0.0215]), np.zeros(3))
    return WorldState(t, field, ball, ours, opp.states())


def _free_point(rng, field, avoid, clearance=0.45):
    hl, hw = field.half_length - 0.3, field.half_width - 0.3
    while True:
        p = rng.uniform([-hl + 1.6, -hw], [hl - 1.6, hw])  # off the defense areas
        if len(avoid) == 0 or np.min(np.hypot(*(avoid - p).T)) > clearance:
            return p


def _pct(values, q) -> float:
    return round(float(np.percentile(values, q)), 4) if len(values) else float("nan")


def bench_errt(field, rng, episodes, frames_per_episode):
    """One robot among 21 others: ERRT and plain RRT on the same problem every frame."""
    nav = Navigator(field, rng=np.random.default_rng(1))
    errt, plain = Planner(nav.params.errt), Planner(plain_rrt_params(nav.params.errt))
    rng_e, rng_p = np.random.default_rng(2), np.random.default_rng(3)
    opp = _Opponents(rng, field)
    mates = np.array([_free_point(rng, field, opp.pos) for _ in range(10)])
    t_all, c_all, t_blocked, t_plain, len_e, len_p = [], [], [], [], [], []
    fails_e = fails_p = 0
    t = 0.0
    for _ in range(episodes):
        cache = WaypointCache(nav.params.errt.cache_size)
        pos = _free_point(rng, field, np.concatenate([mates, opp.pos]))
        pos[0] = -abs(pos[0]) - 1.0
        goal = _free_point(rng, field, mates)
        goal[0] = 1.0 + abs(goal[0]) * 0.75  # short of their defense area
        for _ in range(frames_per_episode):
            ours = np.concatenate([pos[None], mates])
            world = _world(field, t, ours, np.zeros_like(ours), np.zeros(len(ours)), opp)
            target = NavTarget(0, goal)
            obs = nav.obstacles_for(world, target)
            c0, s0 = time.thread_time(), time.perf_counter()
            res = errt.plan(pos, goal, obs, rng_e, cache)
            dt_e = time.perf_counter() - s0
            t_all.append(dt_e)
            c_all.append(time.thread_time() - c0)
            if not res.direct:
                t_blocked.append(dt_e)
                s0 = time.perf_counter()
                pres = plain.plan(pos, goal, obs, rng_p, None)
                t_plain.append(time.perf_counter() - s0)
                fails_e += not res.reached
                fails_p += not pres.reached
                if res.reached and pres.reached:
                    len_e.append(res.length)
                    len_p.append(pres.length)
            # Follow the plan at 2 m/s (the motion control is not what is measured here).
            if len(res.path) > 1:
                d = res.path[1] - pos
                dist = math.hypot(d[0], d[1])
                pos = pos + d * min(1.0, 2.0 * DT / max(dist, 1e-9))
            opp.step()
            t += DT
            if np.hypot(*(pos - goal)) < 0.05:
                break
    t_all, c_all, t_blocked, t_plain = (
        np.array(v) * 1e3 for v in (t_all, c_all, t_blocked, t_plain)
    )
    return {
        "errt_plan_ms_p50": _pct(t_all, 50),
        "errt_plan_ms_p99": _pct(t_all, 99),
        "errt_plan_ms_mean": round(float(t_all.mean()), 4),
        "errt_plan_cpu_ms_p50": _pct(c_all, 50),
        "errt_plan_cpu_ms_p99": _pct(c_all, 99),
        "errt_frames": len(t_all),
        "errt_blocked_share": round(len(t_blocked) / max(len(t_all), 1), 3),
        "errt_blocked_ms_p50": _pct(t_blocked, 50),
        "errt_blocked_ms_p99": _pct(t_blocked, 99),
        "errt_blocked_fail_share": round(fails_e / max(len(t_blocked), 1), 4),
        "plain_rrt_blocked_ms_p50": _pct(t_plain, 50),
        "plain_rrt_blocked_ms_p99": _pct(t_plain, 99),
        "plain_rrt_fail_share": round(fails_p / max(len(t_plain), 1), 4),
        "plain_rrt_time_ratio": round(float(t_plain.mean() / max(t_blocked.mean(), 1e-9)), 3),
        "plain_rrt_length_ratio": round(float(np.mean(len_p) / np.mean(len_e)), 4)
        if len_e
        else float("nan"),
    }


def bench_team(field, rng, frames):
    """11 of our robots with random goals among 11 opponents: the whole navigation call."""
    nav = Navigator(field, NavigationParams(), rng=np.random.default_rng(4))
    opp = _Opponents(rng, field)
    pos = np.array([_free_point(rng, field, opp.pos) for _ in range(11)])
    vel = np.zeros((11, 2))
    heading = np.zeros(11)
    goals = np.array([_free_point(rng, field, pos) for _ in range(11)])
    t_nav, c_nav, t_dss, planned = [], [], [], []
    t = 0.0
    for _ in range(frames):
        world = _world(field, t, pos, vel, heading, opp)
        targets = [NavTarget(i, goals[i], heading=0.0) for i in range(11)]
        c0, s0 = time.thread_time(), time.perf_counter()
        out = nav.step(world, targets)
        t_nav.append(time.perf_counter() - s0)
        c_nav.append(time.thread_time() - c0)
        planned.append(len(out.debug["planned"]))
        t_dss.append(out.debug["safety_ms"])
        # Kinematic robots: they do what they are told.
        for i, c in enumerate(out.commands):
            ch, sh = math.cos(heading[i]), math.sin(heading[i])
            vel[i] = (ch * c.forward - sh * c.left, sh * c.forward + ch * c.left)
            heading[i] += c.angular * DT
        pos = pos + vel * DT
        opp.step()
        t += DT
        for i in range(11):
            if np.hypot(*(pos[i] - goals[i])) < 0.05 or rng.random() < 1.0 / 240.0:
                goals[i] = _free_point(rng, field, np.delete(pos, i, axis=0))
    t_nav, c_nav, t_dss = np.array(t_nav) * 1e3, np.array(c_nav) * 1e3, np.array(t_dss)
    return {
        "dss_ms_11": _pct(t_dss, 50),
        "dss_ms_11_p99": _pct(t_dss, 99),
        "nav_ms_11_p50": _pct(t_nav, 50),
        "nav_ms_11_p99": _pct(t_nav, 99),
        "nav_cpu_ms_11_p50": _pct(c_nav, 50),
        "nav_cpu_ms_11_p99": _pct(c_nav, 99),
        "nav_frames": len(t_nav),
        "nav_planned_robots_mean": round(float(np.mean(planned)), 2),
    }


def main(argv: list[str]) -> dict[str, Any]:
    parser = argparse.ArgumentParser(prog="bench/navigation.py", description=__doc__)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--episodes", type=int, default=30, help="ERRT crossings")
    parser.add_argument("--frames", type=int, default=1200, help="11-robot frames")
    args = parser.parse_args(argv)
    field = FieldGeometry.division_a()
    load = [round(os.getloadavg()[0], 2)]
    with _common.one_core() as cpu:
        warm_up()  # untimed: loads the compiled kernels (or compiles them, without a cache)
        errt = bench_errt(field, np.random.default_rng(args.seed), args.episodes, 360)
        team = bench_team(field, np.random.default_rng(args.seed + 1), args.frames)
    load.append(round(os.getloadavg()[0], 2))
    result: dict[str, Any] = {"bench": "navigation", "field": field.name, **errt, **team}
    result["targets"] = TARGETS
    result["meets_targets"] = {k: bool(result[k] <= v) for k, v in TARGETS.items()}
    result["meets_targets_cpu"] = {k: bool(result[CPU_KEYS[k]] <= v) for k, v in TARGETS.items()}
    result["load_avg"] = load
    result["python"] = platform.python_version()
    result["numpy"] = np.__version__
    result["cpu"] = cpu
    return result


if __name__ == "__main__":
    _common.run(main)
