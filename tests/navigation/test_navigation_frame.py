"""The navigator's per-frame obstacle build gives the same columns, kinds and masks as the
reference build it replaced (nav_reference.FrameRef), for any robots and rules."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from nav_reference import FrameRef

from smallsize.geom import FieldGeometry
from smallsize.navigation import NavigationRules, Navigator, NavTarget
from smallsize.navigation.navigator import _Frame
from smallsize.world.state import BallState, RobotState, WorldState

FIELD = FieldGeometry.division_b()
NAV = Navigator(FIELD)

coord = st.floats(-5.0, 5.0, allow_nan=False)
speed = st.floats(-3.0, 3.0, allow_nan=False)
robot = st.tuples(coord, coord, speed, speed, st.booleans())  # x, y, vx, vy, standing still


def _robots(rows, first_id):
    out = []
    for k, (x, y, vx, vy, still) in enumerate(rows):
        vel = (0.0, 0.0) if still else (vx, vy)
        out.append(RobotState(first_id + k, np.array([x, y]), 0.0, np.array(vel), 0.0))
    return tuple(out)


rules_strategy = st.builds(
    NavigationRules,
    ball_keepout=st.one_of(st.none(), st.just(0.5)),
    their_defense_area_distance=st.sampled_from([0.0, 0.2]),
    placement=st.one_of(st.none(), st.tuples(st.tuples(coord, coord), st.tuples(coord, coord))),
    own_half=st.booleans(),
    center_circle=st.booleans(),
    penalty_line_x=st.one_of(st.none(), st.floats(-3.0, 3.0)),
    penalty_side=st.sampled_from([-1, 1]),
    exempt=st.frozensets(st.integers(0, 5), max_size=2),
)


@settings(max_examples=150, deadline=None)
@given(
    ours=st.lists(robot, min_size=1, max_size=6),
    theirs=st.lists(robot, max_size=6),
    ball=st.tuples(coord, coord),
    rules=rules_strategy,
    flags=st.lists(st.tuples(st.booleans(), st.booleans(), st.booleans()), min_size=6, max_size=6),
)
def test_frame_matches_the_reference_build(ours, theirs, ball, rules, flags):
    our_robots = _robots(ours, 0)
    world = WorldState(
        1.0,
        FIELD,
        BallState(np.array([*ball, 0.0215]), np.zeros(3)),
        our_robots,
        _robots(theirs, 10),
    )
    active = []
    for r, (avoid, keeper, outside) in zip(our_robots, flags, strict=False):
        tg = NavTarget(
            r.robot_id,
            (0.0, 0.0),
            avoid_ball=avoid,
            is_goalie=keeper and r.robot_id == 0,
            allow_outside_field=outside,
        )
        active.append((tg, r))
    new, ref = _Frame(NAV, world, active, rules), FrameRef(NAV, world, active, rules)
    for name in ("circles", "boxes", "halfplanes"):
        np.testing.assert_array_equal(getattr(new.obstacles, name), getattr(ref.obstacles, name))
    assert new.obstacles.bounds == ref.obstacles.bounds
    np.testing.assert_array_equal(new.kind, ref.kind)
    np.testing.assert_array_equal(new.masks, ref.masks)
    for name in ("others_pos", "others_vel", "others_radius"):
        np.testing.assert_array_equal(getattr(new, name), getattr(ref, name))
