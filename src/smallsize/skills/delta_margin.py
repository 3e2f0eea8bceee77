"""The delta-margin shooting rule of the seed paper (Section V-A): when to kick.

Each frame the shooter knows the target angle range [g0, g1] (the widest free angle on the goal)
and its heading alpha. The margin is the angular distance to the nearest edge of the range,

    m(t) = min(N(alpha - g0), N(g1 - alpha)),       negative outside the range,

(the printed Eq. (1) has max, which contradicts the text; see reference/seed-notes.md), and the
decision is

    S(t) = 0  if m(t) < 0                      (not aimed inside the range)
           1  if m(t) > beta (g1 - g0) / 2     (close enough to the centre)
           0  if m(t) > m(t-1)                 (still improving: wait)
           1  otherwise                        (the margin stopped improving: kick now)

with beta = 0.9. So the robot aims at the centre, waits while the opening widens or its aim
improves, and shoots as soon as its chance starts to drop.

For comparison (bench/passing.py) the same shooter can apply the plain rule the paper argues
against, "kick once aimed within x of the centre" (`DeltaMarginParams(rule="fixed")`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from smallsize.geom import normalize_angle


@dataclass(frozen=True)
class DeltaMarginParams:
    # Fraction of the half-width at which the aim counts as centred (the paper's beta).
    beta: float = 0.9
    # Smallest range (rad) worth a shot at all: below it the goal counts as closed.
    min_range: float = 0.02
    # "delta": the delta-margin rule; "fixed": kick once the heading is within `fixed_tol`
    # (rad) of the range's centre, however the range moves (the baseline it is compared with).
    rule: str = "delta"
    fixed_tol: float = math.radians(2.0)

    def __post_init__(self) -> None:
        if self.rule not in ("delta", "fixed"):
            raise ValueError(f"DeltaMarginParams.rule: 'delta' or 'fixed', not {self.rule!r}")


def margin(alpha: float, g0: float, g1: float) -> float:
    """Angular distance from heading alpha to the nearest edge of [g0, g1]; < 0 outside."""
    return min(float(normalize_angle(alpha - g0)), float(normalize_angle(g1 - alpha)))


class DeltaMarginShooter:
    """Remembers the last margin; `decide` is called once per frame while aiming."""

    def __init__(self, params: DeltaMarginParams | None = None) -> None:
        self.params = params or DeltaMarginParams()
        self.last_margin: float | None = None
        self.last_reason = ""

    def reset(self) -> None:
        self.last_margin = None

    def decide(self, alpha: float, g0: float, g1: float) -> bool:
        """True: kick now."""
        p = self.params
        if g1 - g0 < p.min_range or not math.isfinite(g0 + g1 + alpha):
            self.last_margin = None
            self.last_reason = "no target range"
            return False
        m = margin(alpha, g0, g1)
        previous, self.last_margin = self.last_margin, m
        if p.rule == "fixed":
            off = abs(float(normalize_angle(alpha - 0.5 * (g0 + g1))))
            aimed = off <= p.fixed_tol
            self.last_reason = "aimed within the fixed tolerance" if aimed else "aiming"
            return aimed
        if m < 0:
            self.last_reason = "outside the range"
            return False
        if m > p.beta * (g1 - g0) / 2:
            self.last_reason = "centred"
            return True
        if previous is not None and m > previous:
            self.last_reason = "margin improving"
            return False
        if previous is None:
            # No history yet: one more frame tells whether the margin improves.
            self.last_reason = "first look"
            return False
        self.last_reason = "margin stopped improving"
        return True
