"""The robot's low-level controller: local velocity command -> servo target within the spec.

Like robot firmware, it ramps a velocity setpoint toward the command within the acceleration
limits (per robot axis, braking limits where the change slows the robot down) and hands the
setpoint to the wheel servos (here MuJoCo velocity actuators).
"""

from __future__ import annotations

import math

import numba
import numpy as np

# Columns of the limits array, one row per robot slot.
LIMIT_COLUMNS = (
    "max_speed",
    "max_angular_speed",
    "acc_forward",
    "acc_sideways",
    "brake_forward",
    "brake_sideways",
    "acc_angular",
)


def limits_row(spec) -> tuple[float, ...]:
    return tuple(float(getattr(spec, name)) for name in LIMIT_COLUMNS)


@numba.njit(cache=True)
def servo_targets(command_local, heading, vel_world, omega, setpoint, limits, dt, present):
    """World-frame (vx, vy, omega) setpoints for the next frame, for N robots at once.

    command_local (N,3): forward, left, angular. vel_world (N,2) / omega (N,): measured.
    setpoint (N,3): last frame's setpoint, where the ramp continues from (so servo lag does not
    slow the acceleration), unless the robot is far off it (blocked, pushed, teleported): then
    the ramp restarts from the measured velocity. Absent robots get 0.
    """
    n = heading.shape[0]
    out = np.zeros((n, 3))
    for i in range(n):
        if not present[i]:
            continue
        max_v, max_w = limits[i, 0], limits[i, 1]
        acc_f, acc_s, brk_f, brk_s, acc_w = (
            limits[i, 2],
            limits[i, 3],
            limits[i, 4],
            limits[i, 5],
            limits[i, 6],
        )
        vx, vy, w = setpoint[i, 0], setpoint[i, 1], setpoint[i, 2]
        tol = 3.0 * dt * acc_f
        if abs(vx - vel_world[i, 0]) > tol or abs(vy - vel_world[i, 1]) > tol:
            vx, vy = vel_world[i, 0], vel_world[i, 1]
        if abs(w - omega[i]) > 3.0 * dt * acc_w:
            w = omega[i]
        c, s = math.cos(heading[i]), math.sin(heading[i])
        # Command, clipped to the top speed, and the current setpoint, both in the robot frame.
        fx, fy = command_local[i, 0], command_local[i, 1]
        speed = math.hypot(fx, fy)
        if speed > max_v:
            fx *= max_v / speed
            fy *= max_v / speed
        cx, cy = c * vx + s * vy, -s * vx + c * vy
        dx, dy = fx - cx, fy - cy
        ax = (brk_f if dx * cx < 0 else acc_f) * dt
        ay = (brk_s if dy * cy < 0 else acc_s) * dt
        # Scale the whole change so the per-axis limits hold as an ellipse (direction kept).
        ratio = math.sqrt((dx / ax) ** 2 + (dy / ay) ** 2)
        if ratio > 1.0:
            dx /= ratio
            dy /= ratio
        nx, ny = cx + dx, cy + dy
        out[i, 0] = c * nx - s * ny
        out[i, 1] = s * nx + c * ny
        wc = min(max(command_local[i, 2], -max_w), max_w)
        dw = min(max(wc - w, -acc_w * dt), acc_w * dt)
        out[i, 2] = w + dw
    return out


# Python's math.radians multiplies by this same constant.
_DEG = math.pi / 180.0
# Steepest chip the kicker can do (deg).
MAX_CHIP_ANGLE_DEG = 80.0


@numba.njit(cache=True)
def robot_inputs(
    command,
    present,
    dribbler_min_rpm,
    max_kick,
    max_chip,
    heading,
    vel_world,
    omega,
    setpoint,
    limits,
    dt,
):
    """What each robot's firmware makes of the command in effect (N, COMMAND_FIELDS):
    servo targets (N,3) (see servo_targets), dribbler on (N,), and the kicker armed for this
    frame: kick speed (N,) (0: not armed; capped by the spec's flat or chip limit) and
    elevation (N,) rad (a chip above 0 deg, at most MAX_CHIP_ANGLE_DEG). Absent robots do
    nothing. The comparisons mirror Python's min and max exactly.
    """
    n = command.shape[0]
    local = np.zeros((n, 3))
    dribbler = np.zeros(n, np.bool_)
    kick_speed = np.zeros(n)
    kick_angle = np.zeros(n)
    for i in range(n):
        if present[i]:
            local[i, 0], local[i, 1], local[i, 2] = command[i, 0], command[i, 1], command[i, 2]
            rpm, speed, angle = command[i, 5], command[i, 3], command[i, 4]
        else:
            rpm, speed, angle = 0.0, 0.0, 0.0
        dribbler[i] = rpm >= dribbler_min_rpm[i]
        if speed > 0:
            angle = MAX_CHIP_ANGLE_DEG if angle > MAX_CHIP_ANGLE_DEG else angle
            cap = max_chip[i] if angle > 0 else max_kick[i]
            kick_speed[i] = cap if cap < speed else speed
            kick_angle[i] = (0.0 if angle < 0.0 else angle) * _DEG
    targets = servo_targets(local, heading, vel_world, omega, setpoint, limits, dt, present)
    return targets, dribbler, kick_speed, kick_angle
