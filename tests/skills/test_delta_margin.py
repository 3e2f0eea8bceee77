import math

import numpy as np
import pytest

from smallsize.skills.delta_margin import DeltaMarginShooter, margin


def test_margin_is_the_distance_to_the_nearest_edge_and_negative_outside():
    assert margin(0.0, -0.2, 0.2) == pytest.approx(0.2)
    assert margin(0.15, -0.2, 0.2) == pytest.approx(0.05)
    assert margin(0.3, -0.2, 0.2) == pytest.approx(-0.1)
    # Angles wrap: a range around pi.
    assert margin(math.pi, math.pi - 0.1, math.pi + 0.1) == pytest.approx(0.1)


def test_kicks_when_aimed_at_the_centre():
    s = DeltaMarginShooter()
    assert s.decide(0.0, -0.2, 0.2)


def test_never_kicks_outside_the_range():
    s = DeltaMarginShooter()
    assert not any(s.decide(0.5, -0.2, 0.2) for _ in range(10))


def test_waits_while_the_margin_improves_and_kicks_when_it_stops():
    """A robot turning toward the centre of a fixed range: it waits while the margin grows and
    kicks once it no longer grows (here when the turn stops short of the beta threshold)."""
    s = DeltaMarginShooter()
    headings = [0.18, 0.15, 0.12, 0.10, 0.10]
    decisions = [s.decide(a, -0.2, 0.2) for a in headings]
    assert decisions == [False, False, False, False, True]


def test_shoots_as_soon_as_a_closing_range_starts_to_hurt():
    """A goalie closing the gap from one side: the margin shrinks, so the shot goes at once."""
    s = DeltaMarginShooter()
    g1s = np.linspace(0.3, 0.1, 10)
    decisions = [s.decide(0.0, -0.1, g1) for g1 in g1s]
    first = decisions.index(True)
    assert first <= 2


def test_waits_while_the_range_widens():
    """An opening goal (g1 growing) with the robot tracking the centre a little late."""
    s = DeltaMarginShooter()
    out = []
    for k in range(8):
        g1 = 0.05 + 0.05 * k
        alpha = (-0.05 + g1) / 2 - 0.5 * 0.05  # lags half a step behind the centre
        out.append(s.decide(alpha, -0.05, g1))
    assert not any(out[:4])
