"""Emulated radio link: each robot's commands arrive late, and some never arrive.

Latency and loss may be one figure for every robot or one per robot slot.
"""

from __future__ import annotations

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
        self._due = np.zeros(0)
        self._slots = np.zeros(0, np.int64)
        self._commands = np.zeros((0, COMMAND_FIELDS))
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
        self._due = np.concatenate([self._due, t + self.latency[slots]])
        self._slots = np.concatenate([self._slots, slots])
        self._commands = np.concatenate([self._commands, commands])

    def deliver(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(commands (n, COMMAND_FIELDS), fresh (n,) bool) in effect at t; stale rows are 0."""
        if len(self._due):
            due = self._due <= t + 1e-9
            if due.any():
                # Arrival order: a later command for the same robot overrides an earlier one.
                order = np.flatnonzero(due)[np.argsort(self._due[due], kind="stable")]
                self.current[self._slots[order]] = self._commands[order]
                self._heard[self._slots[order]] = t
                keep = ~due
                self._due, self._slots = self._due[keep], self._slots[keep]
                self._commands = self._commands[keep]
        fresh = t - self._heard <= COMMAND_TIMEOUT
        out = np.where(fresh[:, None], self.current, 0.0)
        # A kick order acts in the frame its packet arrives, not for as long as it is remembered.
        self.current[:, 3] = 0.0
        return out, fresh
