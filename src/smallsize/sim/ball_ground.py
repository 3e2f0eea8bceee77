"""The ball's contact with the carpet: Coulomb sliding, rolling resistance, fixed-loss hops.

MuJoCo handles the ball's contacts with robots and walls; this model handles the carpet, as a
rigid-body contact that MuJoCo's soft contacts get wrong for a small sliding sphere (they make it
hop). It acts through forces and torques on the ball body (ball_kernels.py applies it between
sub-steps), so spin is real: a kicked ball slides until its contact point stops slipping, which
for a solid sphere happens at 5/7 of the kick speed; that is the declared k_switch, not a
parameter of this model. A chip flies ballistically and loses fixed fractions of its speed at
each touchdown; once a hop is lower than min_hop_height it rolls.
"""

from __future__ import annotations

from dataclasses import dataclass

GRAVITY = 9.81


@dataclass(frozen=True)
class BallGroundParams:
    """The carpet as the ball feels it. Units: m/s^2 and ratios."""

    # Sliding deceleration mu_slide * g (ER-Force measured mu = 0.35 on their carpet).
    acc_slide: float = 0.35 * GRAVITY
    # Rolling resistance as a deceleration (ER-Force: 0.35 m/s^2).
    acc_roll: float = 0.35
    # Fixed-loss hops: kept fraction of vxy and of vz at each touchdown (first hop and vz:
    # ER-Force simulator; later hops: TIGERs' measurement on a real carpet, 0.85).
    damping_xy_first_hop: float = 0.715
    damping_xy_other_hops: float = 0.85
    damping_z: float = 0.566
    # A hop lower than this ends the flight: the ball rolls from then on.
    min_hop_height: float = 0.01


def rolling_spin(vx: float, vy: float, r: float) -> tuple[float, float]:
    """Spin (wx, wy) of a ball rolling without slipping at (vx, vy)."""
    return -vy / r, vx / r
