"""A ball at the boundary wall is pulled straight off it before it is carried anywhere."""

from __future__ import annotations

import numpy as np
import pytest

from smallsize.geom import FieldGeometry
from smallsize.skills.dribble import wall_escape

FIELD = FieldGeometry.division_b()
WALL_Y = FIELD.half_width + FIELD.boundary_width
WALL_X = FIELD.half_length + FIELD.boundary_width_goal_line


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_ball_at_the_touch_line_wall_is_pulled_straight_into_the_field(sign):
    ball = np.array([1.0, sign * (WALL_Y - 0.03)])
    off = wall_escape(FIELD, ball, near=0.2, escape=0.35)
    assert off == pytest.approx([1.0, sign * (WALL_Y - 0.03 - 0.35)])


def test_a_ball_in_a_corner_is_pulled_off_both_walls():
    ball = np.array([WALL_X - 0.05, -(WALL_Y - 0.05)])
    off = wall_escape(FIELD, ball, near=0.2, escape=0.35)
    step = 0.35 / np.sqrt(2.0)
    assert off == pytest.approx([ball[0] - step, ball[1] + step])


def test_a_ball_away_from_the_walls_has_no_escape_point():
    assert wall_escape(FIELD, np.array([1.0, WALL_Y - 0.3]), near=0.2, escape=0.35) is None
    assert wall_escape(FIELD, np.array([0.0, 0.0]), near=0.2, escape=0.35) is None
