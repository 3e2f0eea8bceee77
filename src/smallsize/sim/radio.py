"""Emulated radio link: each robot's commands arrive late, and some never arrive."""

from __future__ import annotations

from collections import deque

import numpy as np

from smallsize.world.command import RobotCommand

# A robot that hears nothing for this long stops, as real firmware does.
COMMAND_TIMEOUT = 0.1  # s


class RadioLink:
    """Per robot slot: a delay line of commands and the command currently in effect."""

    def __init__(
        self, n_slots: int, latency: float, loss_prob: float, rng: np.random.Generator
    ) -> None:
        self.latency = latency
        self.loss_prob = loss_prob
        self.rng = rng
        self._queue: deque[tuple[float, int, RobotCommand]] = deque()
        self.current: list[RobotCommand | None] = [None] * n_slots
        self._heard = np.full(n_slots, -np.inf)
        self.lost = 0

    def send(self, t: float, slot: int, command: RobotCommand) -> None:
        if self.loss_prob > 0 and self.rng.random() < self.loss_prob:
            self.lost += 1
            return
        self._queue.append((t + self.latency, slot, command))

    def deliver(self, t: float) -> list[RobotCommand | None]:
        """Commands in effect at t (None where a robot has no fresh command)."""
        while self._queue and self._queue[0][0] <= t + 1e-9:
            _, slot, cmd = self._queue.popleft()
            self.current[slot] = cmd
            self._heard[slot] = t
        stale = t - self._heard > COMMAND_TIMEOUT
        return [None if stale[i] else c for i, c in enumerate(self.current)]
