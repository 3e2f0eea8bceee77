"""Emulated radio link: each robot's commands arrive late, and some never arrive.

Latency and loss may be one figure for every robot or one per robot slot.
"""

from __future__ import annotations

import numba
import numpy as np

# A robot that hears nothing for this long stops, as real firmware does.
COMMAND_TIMEOUT = 0.1  # s
# Command columns: forward, left, angular, kick_speed, kick_angle_deg, dribbler_rpm.
COMMAND_FIELDS = 6
_NO_DRAWS = np.zeros(0)


@numba.njit(cache=True)
def enqueue(t, slots, commands, draws, loss_prob, latency, due, slot, cmd, n):
    """Append the rows that are not lost (draws[k] < loss_prob: lost; no draws: none lost)
    after the n rows in flight; return how many rows are in flight now."""
    for k in range(slots.shape[0]):
        s = slots[k]
        if draws.shape[0] and draws[k] < loss_prob[s]:
            continue
        due[n] = t + latency[s]
        slot[n] = s
        cmd[n] = commands[k]
        n += 1
    return n


@numba.njit(cache=True)
def deliver_rows(t, due, slot, cmd, n, current, heard, timeout):
    """Apply the rows due by t in send order (a later command for a robot overrides an earlier
    one), keep the others in order; return (rows still in flight, commands in effect, fresh)."""
    kept = 0
    for k in range(n):
        if due[k] <= t + 1e-9:
            current[slot[k]] = cmd[k]
            heard[slot[k]] = t
        else:
            due[kept], slot[kept] = due[k], slot[k]
            cmd[kept] = cmd[k]
            kept += 1
    out = np.zeros_like(current)
    fresh = np.empty(current.shape[0], np.bool_)
    for i in range(current.shape[0]):
        fresh[i] = t - heard[i] <= timeout
        if fresh[i]:
            out[i] = current[i]
        # A kick order acts in the frame its packet arrives, not for as long as it is remembered.
        current[i, 3] = 0.0
    return kept, out, fresh


class RadioLink:
    """Commands in flight and, per robot slot, the command currently in effect."""

    def __init__(
        self,
        n_slots: int,
        latency: float | np.ndarray,
        loss_prob: float | np.ndarray,
        rng: np.random.Generator,
    ) -> None:
        self.latency = np.broadcast_to(np.asarray(latency, float), (n_slots,)).copy()
        self.loss_prob = np.broadcast_to(np.asarray(loss_prob, float), (n_slots,)).copy()
        if (self.latency < 0).any() or ((self.loss_prob < 0) | (self.loss_prob > 1)).any():
            raise ValueError("radio latency must be >= 0 and loss probability within [0, 1]")
        self.rng = rng
        # Command rows in flight, in the order they were sent: due time, slot, command.
        self._due = np.zeros(64)
        self._slot = np.zeros(64, np.int64)
        self._cmd = np.zeros((64, COMMAND_FIELDS))
        self._in_flight = 0
        self.current = np.zeros((n_slots, COMMAND_FIELDS))
        self._heard = np.full(n_slots, -np.inf)
        self.lost = 0

    def prepare_send(self, k: int) -> np.ndarray:
        """Before k command rows go out: the loss draws (none when nothing can be lost) and room
        for the rows in flight. `send`, or the simulator's compiled frame, then enqueues them."""
        draws = self.rng.random(k) if np.count_nonzero(self.loss_prob) else _NO_DRAWS
        n = self._in_flight
        if n + k > len(self._due):
            size = 2 * (n + k)
            self._due = np.resize(self._due, size)
            self._slot = np.resize(self._slot, size)
            self._cmd = np.resize(self._cmd, (size, COMMAND_FIELDS))
        return draws

    def send(self, t: float, slots: np.ndarray, commands: np.ndarray) -> None:
        """Send one frame's commands: slots (k,) and their rows (k, COMMAND_FIELDS)."""
        k, n = len(slots), self._in_flight
        if k == 0:
            return
        draws = self.prepare_send(k)
        self._in_flight = enqueue(
            t,
            np.asarray(slots, np.int64),
            np.asarray(commands, float),
            draws,
            self.loss_prob,
            self.latency,
            self._due,
            self._slot,
            self._cmd,
            n,
        )
        self.lost += k - (self._in_flight - n)

    def deliver(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(commands (n, COMMAND_FIELDS), fresh (n,) bool) in effect at t; stale rows are 0."""
        self._in_flight, out, fresh = deliver_rows(
            t,
            self._due,
            self._slot,
            self._cmd,
            self._in_flight,
            self.current,
            self._heard,
            COMMAND_TIMEOUT,
        )
        return out, fresh
