"""What the team sends to each robot every frame: the simulation protocol's robot command."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class RobotCommand:
    """A command in the robot's own frame (m/s, rad/s), as in MoveLocalVelocity.

    kick_speed > 0 arms the kicker for this frame: it fires when the ball is in front of it.
    kick_angle_deg 0 is a flat kick, > 0 a chip at that elevation.
    """

    robot_id: int
    forward: float = 0.0
    left: float = 0.0
    angular: float = 0.0
    kick_speed: float = 0.0
    kick_angle_deg: float = 0.0
    dribbler_rpm: float = 0.0

    def is_finite(self) -> bool:
        # One check on the sum: any NaN or infinity makes the sum non-finite.
        return math.isfinite(
            self.forward
            + self.left
            + self.angular
            + self.kick_speed
            + self.kick_angle_deg
            + self.dribbler_rpm
        )
