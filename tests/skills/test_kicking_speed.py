"""in_field_speed: a kick hard enough to go far, soft enough to stop inside the field."""

import math

import numpy as np
import pytest
from skill_world import FIELD

from smallsize.perception.trajectory import BallTrajectory
from smallsize.skills.kicking import in_field_speed


def stop_distance(from_xy, angle, speed):
    """How far a fresh flat kick rolls under the declared ball model (m)."""
    u = np.array([math.cos(angle), math.sin(angle)])
    traj = BallTrajectory.flat(0.0, np.array(from_xy, float), speed * u, FIELD.ball_model, True)
    return traj.total_distance


def room(from_xy, angle):
    """Distance (m) along the ray from `from_xy` to the field boundary."""
    u = (math.cos(angle), math.sin(angle))
    out = []
    for axis, half in ((0, FIELD.half_length), (1, FIELD.half_width)):
        if abs(u[axis]) > 1e-9:
            out.append((math.copysign(half, u[axis]) - from_xy[axis]) / u[axis])
    return min(out)


@pytest.mark.parametrize(
    "from_xy,angle_deg",
    [
        ((0.0, 0.0), 0.0),  # centre spot toward their goal line: 4.5 m of room
        ((-3.0, 0.0), 0.0),  # from our half: 7.5 m
        ((0.0, 0.0), 90.0),  # toward the touch line: 3 m
        ((-4.0, -2.5), 80.0),  # steep across the field from our corner
        ((1.0, 1.0), 17.0),  # the goal line and the touch line both in play
    ],
)
def test_the_ball_stops_margin_inside_the_field_along_the_direction(from_xy, angle_deg):
    a = math.radians(angle_deg)
    v = in_field_speed(FIELD, from_xy, a, max_speed=10.0, margin=0.5)
    assert stop_distance(from_xy, a, v) == pytest.approx(room(from_xy, a) - 0.5, abs=0.02)
    end = np.array(from_xy) + stop_distance(from_xy, a, v) * np.array([math.cos(a), math.sin(a)])
    assert FIELD.in_field(end, 0.0)


def test_a_larger_margin_stops_the_ball_earlier():
    v_half = in_field_speed(FIELD, (0.0, 0.0), 0.0, 10.0, margin=0.5)
    v_two = in_field_speed(FIELD, (0.0, 0.0), 0.0, 10.0, margin=2.0)
    assert v_two < v_half
    assert stop_distance((0.0, 0.0), 0.0, v_two) == pytest.approx(2.5, abs=0.02)


def test_the_speed_is_capped_at_max_speed():
    uncapped = in_field_speed(FIELD, (-3.0, 0.0), 0.0, max_speed=10.0)
    assert uncapped > 2.0
    assert in_field_speed(FIELD, (-3.0, 0.0), 0.0, max_speed=2.0) == 2.0
    assert in_field_speed(FIELD, (-3.0, 0.0), 0.0, max_speed=uncapped + 1.0) == pytest.approx(
        uncapped
    )


def test_along_the_field_from_our_goal_is_faster_than_toward_a_near_touch_line():
    ball = (-3.5, 2.0)  # 1 m from the touch line, 8 m from their goal line
    along = in_field_speed(FIELD, ball, 0.0, max_speed=10.0)
    to_side = in_field_speed(FIELD, ball, math.radians(90.0), max_speed=10.0)
    assert along > 2.0 * to_side
    # The short one still stops inside the field.
    assert ball[1] + stop_distance(ball, math.radians(90.0), to_side) < FIELD.half_width
