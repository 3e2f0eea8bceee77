"""A simulator frame from the radio to the last MuJoCo sub-step in one compiled call.

Simulator.step used to cross from Python into numba four times before the physics was done
(radio enqueue, radio delivery, the firmware's servo ramps, the sub-step loop), converting some
fifty arguments and boxing eight result arrays. `sim_frame` runs the same kernels in the same
order on the same arrays (radio.enqueue, radio.deliver_rows, drive.robot_inputs,
ball_kernels.frame_substeps), so the results are those of the separate calls. What needs the
random generator (the loss draws) stays in Python, before the call, as before.
"""

from __future__ import annotations

import numba
import numpy as np

from smallsize.sim import ball_kernels as bk
from smallsize.sim.drive import robot_inputs
from smallsize.sim.radio import deliver_rows, enqueue


@numba.njit(cache=True)
def sim_frame(
    t,
    slots,
    commands,
    draws,
    loss_prob,
    latency,
    due,
    slot,
    cmd,
    n_flight,
    current,
    heard,
    timeout,
    drib_min_rpm,
    max_kick,
    max_chip,
    setpoint,
    limits,
    ctrl,
    qpos,
    qvel,
    xfrc,
    idx,
    ri,
    rf,
    present,
    state,
    p,
    walls,
    contype,
    conaff,
    body_type,
    body_aff,
    h,
    substeps,
    t_physics,
):
    """Send this frame's command rows, deliver what is due at t, ramp the servo setpoints
    (setpoint is updated in place), set the actuators and run the frame's sub-steps.

    Returns (rows in flight after sending, rows in flight after delivery, touch bits (N,),
    kick speeds (N,), dribbling (N,) bool, physics time after the frame, state after the frame:
    (robot positions (N, 2), headings (N,), velocities (N, 2), angular velocities (N,), ball
    position (3,), ball velocity (3,)), copies of qpos and qvel, as Physics.robot_state and
    Physics.ball_state give them)."""
    if slots.shape[0] > 0:
        n_flight = enqueue(t, slots, commands, draws, loss_prob, latency, due, slot, cmd, n_flight)
    sent = n_flight
    n_flight, active, _ = deliver_rows(t, due, slot, cmd, n_flight, current, heard, timeout)
    n = ri.shape[1]
    heading = np.empty(n)
    vel = np.empty((n, 2))
    omega = np.empty(n)
    for i in range(n):
        q, v = ri[bk.RI_Q, i], ri[bk.RI_V, i]
        heading[i] = qpos[q + 2]
        vel[i, 0], vel[i, 1], omega[i] = qvel[v], qvel[v + 1], qvel[v + 2]
    frame_dt = h * substeps
    targets, dribbler, kick_speed, kick_angle = robot_inputs(
        active,
        present,
        drib_min_rpm,
        max_kick,
        max_chip,
        heading,
        vel,
        omega,
        setpoint,
        limits,
        frame_dt,
    )
    for i in range(n):
        for j in range(3):
            setpoint[i, j] = targets[i, j]
            ctrl[3 * i + j] = targets[i, j]
    touch, touch_speed, t_physics = bk.frame_substeps(
        qpos,
        qvel,
        xfrc,
        idx,
        ri,
        rf,
        present,
        dribbler,
        kick_speed,
        kick_angle,
        state,
        p,
        walls,
        contype,
        conaff,
        body_type,
        body_aff,
        h,
        substeps,
        t_physics,
    )
    dribbling = np.zeros(n, np.bool_)
    pos, heading_out = np.empty((n, 2)), np.empty(n)
    vel_out, omega_out = np.empty((n, 2)), np.empty(n)
    for i in range(n):
        dribbling[i] = (touch[i] & bk.TOUCH_DRIBBLE) > 0
        q, v = ri[bk.RI_Q, i], ri[bk.RI_V, i]
        pos[i, 0], pos[i, 1], heading_out[i] = qpos[q], qpos[q + 1], qpos[q + 2]
        vel_out[i, 0], vel_out[i, 1], omega_out[i] = qvel[v], qvel[v + 1], qvel[v + 2]
    bq, bv = idx[bk.IX_BALL_Q], idx[bk.IX_BALL_V]
    ball_pos, ball_vel = qpos[bq : bq + 3].copy(), qvel[bv : bv + 3].copy()
    state = (pos, heading_out, vel_out, omega_out, ball_pos, ball_vel)
    return sent, n_flight, touch, touch_speed, dribbling, t_physics, state


__all__ = ["sim_frame"]
