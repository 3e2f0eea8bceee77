"""Free-kick spots in the vision frame: nearest valid spot, ball-out spots, placement skip."""

from __future__ import annotations

import math

import numpy as np
import pytest

from smallsize.geom import FieldGeometry
from smallsize.sim.placement import (
    defense_area,
    goal_line_spot,
    is_valid_spot,
    nearest_valid_spot,
    own_goal_sign,
    penalty_mark,
    placement_skippable,
    touch_line_spot,
)
from smallsize.sim.truth import BLUE, YELLOW

FIELDS = [FieldGeometry.division_a(), FieldGeometry.division_b()]


def valid_grid(field: FieldGeometry, step: float = 0.02) -> np.ndarray:
    """Every valid free-kick spot on a grid (brute force)."""
    xs = np.arange(-field.half_length, field.half_length + step, step)
    ys = np.arange(-field.half_width, field.half_width + step, step)
    gx, gy = np.meshgrid(xs, ys)
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    ok = (np.abs(pts[:, 0]) <= field.half_length - 0.2) & (
        np.abs(pts[:, 1]) <= field.half_width - 0.2
    )
    for sign in (1.0, -1.0):
        a = defense_area(field, sign)
        dx = np.maximum(np.maximum(a.x_min - pts[:, 0], pts[:, 0] - a.x_max), 0.0)
        dy = np.maximum(np.maximum(a.y_min - pts[:, 1], pts[:, 1] - a.y_max), 0.0)
        ok &= np.hypot(dx, dy) >= 1.0
    return pts[ok]


@pytest.mark.parametrize("field", FIELDS, ids=["A", "B"])
def test_nearest_valid_spot_matches_a_brute_force_search(field):
    rng = np.random.default_rng(7)
    hl, hw = field.half_length, field.half_width
    # points around the defense areas (where the answer is interesting) and anywhere else
    pts = [
        (s * (hl - rng.uniform(0, 3.0)), rng.uniform(-hw - 0.5, hw + 0.5))
        for s in (1, -1)
        for _ in range(12)
    ]
    pts += [(rng.uniform(-hl - 0.6, hl + 0.6), rng.uniform(-hw - 0.4, hw + 0.4)) for _ in range(8)]
    pts += [(hl - 0.1, 0.0), (-hl, hw), (hl + 1.0, 0.0)]
    grid = valid_grid(field)
    for p in pts:
        q = nearest_valid_spot(field, p)
        assert is_valid_spot(field, q), (p, q)
        d = math.hypot(q[0] - p[0], q[1] - p[1])
        brute = float(np.hypot(grid[:, 0] - p[0], grid[:, 1] - p[1]).min())
        assert d <= brute + 1e-6, (p, q)


def test_valid_spot_is_kept_and_a_spot_in_the_area_moves_out_the_short_way():
    a = FieldGeometry.division_a()
    assert nearest_valid_spot(a, (1.0, -2.0)) == (1.0, -2.0)
    # 0.4 m inside the area's front line: out through the front, to 1 m from it
    q = nearest_valid_spot(a, (-4.6, 0.5))
    assert q == pytest.approx((-3.2, 0.5), abs=1e-5)
    # near the area's corner: onto the rounded 1 m margin
    q = nearest_valid_spot(a, (-3.5, 2.3))
    c = (-4.2, 1.8)
    assert math.hypot(q[0] - c[0], q[1] - c[1]) == pytest.approx(1.0, abs=1e-5)


@pytest.mark.parametrize("field", FIELDS, ids=["A", "B"])
def test_ball_out_spots(field):
    hl, hw = field.half_length, field.half_width
    assert touch_line_spot(field, 1.3, 1.0) == pytest.approx((1.3, hw - 0.2))
    assert touch_line_spot(field, -hl - 0.3, -1.0) == pytest.approx((-hl + 0.2, -hw + 0.2))
    assert goal_line_spot(field, 1.0, -1.0, goal_kick=True) == pytest.approx((hl - 1.0, -hw + 0.2))
    assert goal_line_spot(field, -1.0, 1.0, goal_kick=False) == pytest.approx((-hl + 0.2, hw - 0.2))


def test_penalty_mark_is_in_the_kickers_own_half():
    a = FieldGeometry.division_a()
    # blue defends +x (blue_team_on_positive_half): blue attacks -x, mark 8 m from x = -6
    sign = own_goal_sign(BLUE, True)
    assert sign == 1.0 and own_goal_sign(YELLOW, True) == -1.0
    assert penalty_mark(a, sign) == pytest.approx((2.0, 0.0))
    b = FieldGeometry.division_b()
    assert penalty_mark(b, -1.0) == pytest.approx((-1.5, 0.0))


def test_placement_skip_rule():
    a = FieldGeometry.division_a()
    target = (1.0, 1.0)
    assert placement_skippable(a, (1.5, 1.2), 0.0, target, 0.1)
    assert not placement_skippable(a, (1.5, 1.2), 0.5, target, 0.1)  # rolling
    assert not placement_skippable(a, (2.1, 1.0), 0.0, target, 0.1)  # >= 1 m away
    assert not placement_skippable(a, (1.0, 4.6), 0.0, (1.0, 4.3), 0.1)  # outside the field
    assert not placement_skippable(a, (-3.6, 0.0), 0.0, (-3.2, 0.0), 0.1)  # 0.6 m from the area
