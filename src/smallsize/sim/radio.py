"""Emulated radio link: each robot's commands arrive late, and some never arrive.

Latency and loss may be one figure for every robot or one per robot slot.
"""

from __future__ import annotations

from collections import deque

import numpy as np

# A robot that hears nothing for this long stops, as real firmware does.
COMMAND_TIMEOUT = 0.1  # s
# Command columns: forward, left, angular, kick_speed, kick_angle_deg, dribbler_rpm.
COMMAND_FIELDS = 6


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
        # Batches in flight: (due time per row, slots, commands). With one latency for all
        # robots the batches arrive in the order they were sent; per-robot latencies need a
        # per-row check (see deliver).
        self._flight: deque[tuple[np.ndarray, np.ndarray, np.ndarray]] = deque()
        self.current = np.zeros((n_slots, COMMAND_FIELDS))
        self._heard = np.full(n_slots, -np.inf)
        self.lost = 0

    def send(self, t: float, slots: np.ndarray, commands: np.ndarray) -> None:
        """Send one frame's commands: slots (k,) and their rows (k, COMMAND_FIELDS)."""
        if len(slots) == 0:
            return
        if self.loss_prob.any():
            kept = self.rng.random(len(slots)) >= self.loss_prob[slots]
            self.lost += int(len(slots) - kept.sum())
            slots, commands = slots[kept], commands[kept]
        if len(slots):
            self._flight.append((t + self.latency[slots], slots, commands))

    def deliver(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(commands (n, COMMAND_FIELDS), fresh (n,) bool) in effect at t; stale rows are 0."""
        kept: deque = deque()
        while self._flight:
            due, slots, commands = self._flight.popleft()
            arrived = due <= t + 1e-9
            if arrived.all():
                # In send order: a later command for the same robot overrides an earlier one.
                self.current[slots] = commands
                self._heard[slots] = t
                continue
            if arrived.any():
                self.current[slots[arrived]] = commands[arrived]
                self._heard[slots[arrived]] = t
                keep = ~arrived
                kept.append((due[keep], slots[keep], commands[keep]))
            else:
                kept.append((due, slots, commands))
        self._flight = kept
        fresh = t - self._heard <= COMMAND_TIMEOUT
        out = np.where(fresh[:, None], self.current, 0.0)
        # A kick order acts in the frame its packet arrives, not for as long as it is remembered.
        self.current[:, 3] = 0.0
        return out, fresh
