"""Physical capabilities of a simulated robot (defaults: ER-Force generation 2020)."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class RobotSpec:
    """One team's robot hardware. Units: m, kg, s, rad."""

    radius: float = 0.09  # rule cylinder; ER-Force 2020 is 0.089
    height: float = 0.15
    mass: float = 2.3  # issue default "about 2.3 kg" (ER-Force 2020 lists 1.5 kg)
    # Distance from the centre to the flat front face that carries dribbler and kicker.
    center_to_dribbler: float = 0.08
    max_speed: float = 2.5  # m/s
    max_angular_speed: float = 6.0  # rad/s
    acc_forward: float = 7.0  # m/s^2, ER-Force 2020 drive limit
    acc_sideways: float = 6.0
    acc_angular: float = 60.0  # rad/s^2
    brake_forward: float = 7.0  # braking may differ from speeding up
    brake_sideways: float = 6.0
    max_kick_speed: float = 6.5  # flat kick, m/s
    max_chip_speed: float = 3.0  # chip kick (3D speed), m/s
    default_chip_angle_deg: float = 45.0
    # A kicker fires at most once in this time: its capacitors recharge (real ones take a
    # second or more). Without it a kick order still in effect the next frame fired again on
    # the ball leaving the face and doubled its speed.
    kick_recharge_s: float = 0.5
    dribbler_width: float = 0.07
    # Largest pull the dribbler exerts on the ball; past it a hard turn loses the ball.
    dribbler_max_force: float = 0.2  # N: ~4 m/s^2 on the ball, so fast turns lose it
    # Spin rate that counts as "on" (the sim protocol commands rpm).
    dribbler_min_rpm: float = 100.0

    @property
    def front_half_width(self) -> float:
        """Half the width of the flat front face where the cylinder is cut."""
        return math.sqrt(max(self.radius**2 - self.center_to_dribbler**2, 0.0))

    def __post_init__(self) -> None:
        if not 0.0 < self.center_to_dribbler < self.radius:
            raise ValueError("center_to_dribbler must lie inside the robot radius")
        for name in ("radius", "height", "mass", "max_speed", "acc_forward", "acc_sideways"):
            if getattr(self, name) <= 0:
                raise ValueError(f"RobotSpec.{name} must be positive")
        if not self.kick_recharge_s >= 0.0:
            raise ValueError("RobotSpec.kick_recharge_s must be >= 0")
