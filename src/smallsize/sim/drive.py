"""The robot's low-level controller: local velocity command -> servo target within the spec."""

from __future__ import annotations

import numpy as np


def servo_targets(
    command_local: np.ndarray,
    heading: np.ndarray,
    vel_world: np.ndarray,
    omega: np.ndarray,
    limits: np.ndarray,
    dt: float,
) -> np.ndarray:
    """World-frame (vx, vy, omega) targets for the next frame, for N robots at once.

    command_local: (N,3) forward, left, angular. vel_world / omega: the velocity the ramp starts
    from (the controller's last setpoint, see `ramp_origin`). limits: (N,8) columns max_speed,
    max_omega, acc_forward, acc_sideways, brake_forward, brake_sideways, acc_angular, (unused).
    The speed is clipped to max_speed; the change of velocity within one frame is limited per
    robot axis (forward/sideways), with the braking limit where the change slows the robot down.
    """
    c, s = np.cos(heading), np.sin(heading)
    cmd = command_local[:, :2].copy()
    speed = np.hypot(cmd[:, 0], cmd[:, 1])
    over = speed > limits[:, 0]
    cmd[over] *= (limits[over, 0] / speed[over])[:, None]
    # Current velocity in the robot frame.
    cur = np.stack(
        [c * vel_world[:, 0] + s * vel_world[:, 1], -s * vel_world[:, 0] + c * vel_world[:, 1]],
        axis=1,
    )
    dv = cmd - cur
    braking = np.sign(dv) != np.sign(cur)
    acc = np.where(braking, limits[:, 4:6], limits[:, 2:4]) * dt
    # Scale the whole change so the per-axis limits hold as an ellipse (direction preserved).
    ratio = np.sqrt((dv[:, 0] / acc[:, 0]) ** 2 + (dv[:, 1] / acc[:, 1]) ** 2)
    scale = np.where(ratio > 1.0, 1.0 / np.maximum(ratio, 1e-12), 1.0)
    new_local = cur + dv * scale[:, None]
    w_cmd = np.clip(command_local[:, 2], -limits[:, 1], limits[:, 1])
    dw = np.clip(w_cmd - omega, -limits[:, 6] * dt, limits[:, 6] * dt)
    out = np.empty((len(heading), 3))
    out[:, 0] = c * new_local[:, 0] - s * new_local[:, 1]
    out[:, 1] = s * new_local[:, 0] + c * new_local[:, 1]
    out[:, 2] = omega + dw
    return out


def ramp_origin(
    setpoint: np.ndarray,
    actual: np.ndarray,
    limits: np.ndarray,
    dt: float,
) -> np.ndarray:
    """Where this frame's ramp starts: the last setpoint, as firmware ramps do (so servo lag
    does not slow the acceleration down), unless the robot is far off it (blocked, pushed,
    teleported); then the measured velocity."""
    off = np.abs(setpoint - actual) > 3.0 * dt * limits[:, [2, 2, 6]]
    return np.where(off, actual, setpoint)
