"""Emulated radio link: each robot's commands arrive late, and some never arrive."""

from __future__ import annotations

from collections import deque

import numpy as np

# A robot that hears nothing for this long stops, as real firmware does.
COMMAND_TIMEOUT = 0.1  # s
# Command columns: forward, left, angular, kick_speed, kick_angle_deg, dribbler_rpm.
COMMAND_FIELDS = 6


class RadioLink:
    """A delay line of command batches and, per robot slot, the command currently in effect."""

    def __init__(
        self, n_slots: int, latency: float, loss_prob: float, rng: np.random.Generator
    ) -> None:
        self.latency = latency
        self.loss_prob = loss_prob
        self.rng = rng
        self._queue: deque[tuple[float, np.ndarray, np.ndarray]] = deque()
        self.current = np.zeros((n_slots, COMMAND_FIELDS))
        self._heard = np.full(n_slots, -np.inf)
        self.lost = 0

    def send(self, t: float, slots: np.ndarray, commands: np.ndarray) -> None:
        """Send one frame's commands: slots (k,) and their rows (k, COMMAND_FIELDS)."""
        if self.loss_prob > 0 and len(slots):
            kept = self.rng.random(len(slots)) >= self.loss_prob
            self.lost += int(len(slots) - kept.sum())
            slots, commands = slots[kept], commands[kept]
        if len(slots):
            self._queue.append((t + self.latency, slots, commands))

    def deliver(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(commands (n, COMMAND_FIELDS), fresh (n,) bool) in effect at t; stale rows are 0."""
        while self._queue and self._queue[0][0] <= t + 1e-9:
            _, slots, commands = self._queue.popleft()
            self.current[slots] = commands
            self._heard[slots] = t
        fresh = t - self._heard <= COMMAND_TIMEOUT
        return np.where(fresh[:, None], self.current, 0.0), fresh
