"""Embedded simulator speed and fidelity.

    python bench/sim.py [--seconds S]
    smallsize bench sim

rtf_*: simulated seconds per wall second for physics + vision emulation (realistic preset) +
auto-referee, with random drive, dribble and kick commands, on one core. Targets: >= 50 for
Division A 11 v 11, >= 100 for Division B 6 v 6. Each figure is the median over --repeats
segments of --seconds / --repeats wall seconds each (one simulator run, warmed up first), so a
burst of load on a shared machine moves it less; rtf_cpu_* are the same runs in process CPU
seconds (what the simulator itself costs, whatever else the machine runs).
ball_model: the declared two-phase and chip models against what the physics does, measured
from the ground truth of a flat kick at 5 m/s and a chip at 3 m/s, 45 deg.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from typing import Any

import _common
import numpy as np

from smallsize.geom import FieldGeometry
from smallsize.sim.random_drive import random_command_pool
from smallsize.sim.simulator import Simulator
from smallsize.sim.truth import BLUE
from smallsize.world.command import RobotCommand

G = 9.81


def rtf(field: FieldGeometry, n: int, seconds: float, repeats: int = 5, seed: int = 1):
    """Real-time factors of one run: the median of `repeats` segments, wall and CPU time."""
    sim = Simulator(field, blue=n, yellow=n, seed=seed, realism="realistic")
    rng = np.random.default_rng(seed)
    pool = random_command_pool(rng, n, 40)
    hold = 20  # frames each command set is held (a third of a second)
    for k in range(60):  # warm-up
        sim.step(pool[(k // hold) % len(pool)])
    frames = 0
    segments = []  # (frames, wall s, cpu s)
    for _ in range(max(1, repeats)):
        start, cpu0, first = time.perf_counter(), time.process_time(), frames
        while time.perf_counter() - start < seconds / max(1, repeats):
            for _ in range(60):
                sim.step(pool[(frames // hold) % len(pool)])
                frames += 1
        segments.append((frames - first, time.perf_counter() - start, time.process_time() - cpu0))
    wall = statistics.median(f * sim.frame_dt / w for f, w, _ in segments)
    cpu = statistics.median(f * sim.frame_dt / max(c, 1e-9) for f, _, c in segments)
    return {"rtf": wall, "rtf_cpu": cpu, "ms_per_frame": sim.frame_dt / wall * 1e3}


def _kick_record(angle_deg: float, speed: float, frames: int) -> tuple[Simulator, np.ndarray]:
    sim = Simulator(FieldGeometry.division_a(), blue=1, yellow=0, auto_referee=False)
    face = sim.slots[0].spec.center_to_dribbler
    sim.teleport_robot(BLUE, 0, (-4.0, 0.0), 0.0)
    sim.teleport_ball((-4.0 + face + 0.0215 + 0.002, 0.0, 0.0215))
    rows = []
    for k in range(frames):
        cmd = RobotCommand(0, kick_speed=speed if k < 2 else 0.0, kick_angle_deg=angle_deg)
        out = sim.step({BLUE: [cmd]})
        rows.append((out.t, *out.truth.ball_pos, *out.truth.ball_vel))
    return sim, np.array(rows)


def ball_model_figures() -> dict[str, Any]:
    sim, rec = _kick_record(0.0, 5.0, 200)
    model = sim.field.ball_model
    speed = np.hypot(rec[:, 4], rec[:, 5])
    v0 = speed[0]
    v_switch = model.k_switch * v0
    sliding = speed > v_switch + 0.05
    rolling = (speed < v_switch - 0.05) & (speed > 0.3)
    acc_slide = float(np.polyfit(rec[sliding, 0], speed[sliding], 1)[0])
    acc_roll = float(np.polyfit(rec[rolling, 0], speed[rolling], 1)[0])
    k_measured = float(speed[np.argmax(speed < v_switch + 0.01)] / v0)
    sim, rec = _kick_record(45.0, 3.0, 120)
    chip = sim.field.chip_model
    vz = rec[:, 6]
    hops = np.flatnonzero((vz[:-1] < 0) & (vz[1:] >= 0))
    k = hops[0]
    x0 = rec[0, 1] - rec[0, 4] * sim.frame_dt
    vxy0, vz0 = rec[0, 4], rec[0, 6] + G * sim.frame_dt
    predicted = x0 + vxy0 * 2 * vz0 / G
    landing = rec[k, 1] + rec[k, 4] * (rec[k, 3] - 0.0215) / max(-vz[k], 1e-6)
    # h2 / h1 = damping_z^2 for the apex heights of the first two flights.
    apex1 = rec[: k + 1, 3].max() - 0.0215
    apex2 = rec[k + 1 : hops[1] + 1, 3].max() - 0.0215
    return {
        "declared_acc_slide": model.acc_slide,
        "measured_acc_slide": round(acc_slide, 3),
        "declared_acc_roll": model.acc_roll,
        "measured_acc_roll": round(acc_roll, 3),
        "declared_k_switch": round(model.k_switch, 4),
        "measured_k_switch": round(k_measured, 4),
        "chip_landing_error_m": round(float(abs(landing - predicted)), 4),
        "declared_damping_xy_first_hop": chip.damping_xy_first_hop,
        "measured_damping_xy_first_hop": round(float(rec[k + 1, 4] / rec[k, 4]), 4),
        "declared_damping_z": chip.damping_z,
        "measured_damping_z": round(float(math.sqrt(apex2 / apex1)), 4),
        "declared_damping_xy_other_hops": chip.damping_xy_other_hops,
        "measured_damping_xy_other_hops": round(float(rec[hops[1] + 1, 4] / rec[hops[1], 4]), 4)
        if len(hops) > 1
        else None,
    }


def main(argv: list[str]) -> dict[str, Any]:
    parser = argparse.ArgumentParser(prog="bench/sim.py", description=__doc__)
    parser.add_argument("--seconds", type=float, default=5.0, help="wall time per RTF figure")
    parser.add_argument("--repeats", type=int, default=5, help="segments per RTF figure")
    args = parser.parse_args(argv)
    with _common.one_core() as cpu:
        a = rtf(FieldGeometry.division_a(), 11, args.seconds, args.repeats)
        b = rtf(FieldGeometry.division_b(), 6, args.seconds, args.repeats)
        model = ball_model_figures()
    return {
        "bench": "sim",
        "rtf_div_a_11v11": round(a["rtf"], 1),
        "rtf_div_b_6v6": round(b["rtf"], 1),
        "ms_per_frame_div_a": round(a["ms_per_frame"], 3),
        "ms_per_frame_div_b": round(b["ms_per_frame"], 3),
        "rtf_cpu_div_a_11v11": round(a["rtf_cpu"], 1),
        "rtf_cpu_div_b_6v6": round(b["rtf_cpu"], 1),
        "rtf_method": f"median of {max(1, args.repeats)} segments of "
        f"{args.seconds / max(1, args.repeats):.2g} s",
        "targets": {"rtf_div_a_11v11": 50, "rtf_div_b_6v6": 100},
        "ball_model": model,
        "cpu": cpu,
    }


if __name__ == "__main__":
    _common.run(main)
