"""Field presets and the derived geometry the layers above rely on."""

import json
import math

import numpy as np
import pytest

from smallsize.geom import CameraInfo, FieldGeometry, Rect, default_cameras


def test_division_a_numbers():
    f = FieldGeometry.division_a()
    assert (f.field_length, f.field_width) == (12.0, 9.0)
    assert (f.goal_width, f.goal_depth, f.goal_height) == (1.8, 0.18, 0.16)
    assert (f.penalty_area_depth, f.penalty_area_width) == (1.8, 3.6)
    assert (f.boundary_width, f.boundary_width_goal_line) == (0.3, 0.6)
    assert f.goal_center_to_penalty_mark == 8.0
    assert (f.center_circle_radius, f.line_thickness) == (0.5, 0.01)
    assert (f.ball_radius, f.max_robot_radius, f.goal_wall_thickness) == (0.0215, 0.09, 0.02)
    # The rules' carpet: 13.4 x 10.4 m including 0.7 m run-off; the wall stands at the margins.
    assert f.wall_rect == Rect(-6.6, 6.6, -4.8, 4.8)
    assert [c.camera_id for c in f.cameras] == [0, 1, 2, 3]
    # grSim's Division A layout: one camera over each quadrant centre, 4 m up.
    assert [c.position for c in f.cameras] == [
        (3.0, 2.25, 4.0),
        (3.0, -2.25, 4.0),
        (-3.0, -2.25, 4.0),
        (-3.0, 2.25, 4.0),
    ]


def test_division_b_numbers():
    f = FieldGeometry.division_b()
    assert (f.field_length, f.field_width) == (9.0, 6.0)
    assert (f.penalty_area_depth, f.penalty_area_width, f.goal_width) == (1.0, 2.0, 1.0)
    assert (f.boundary_width, f.boundary_width_goal_line) == (0.3, 0.3)
    np.testing.assert_allclose(f.our_penalty_mark, [1.5, 0.0])  # rules: x = -+1.5
    assert len(f.cameras) == 4


def test_paper_2006_numbers_and_assumptions():
    f = FieldGeometry.paper_2006()
    assert (f.field_length, f.field_width) == (4.9, 3.8)  # the seed paper
    assert f.max_robot_radius == 0.09  # paper: 18 cm diameter
    assert len(f.cameras) == 2  # paper: two overhead cameras, one per half
    assert sorted(c.position[0] for c in f.cameras) == [-1.225, 1.225]
    for name in ("goal_width", "penalty_area_depth", "penalty_area_width", "cameras"):
        assert name in f.assumed
    assert "field_length" not in f.assumed and "field_width" not in f.assumed
    # The defense area must fit the small field.
    assert f.our_defense_area.x_max < 0.0


def test_derived_points_follow_the_team_convention():
    f = FieldGeometry.division_a()
    np.testing.assert_allclose(f.our_goal_center, [-6.0, 0.0])
    np.testing.assert_allclose(f.their_goal_center, [6.0, 0.0])
    assert f.our_defense_area == Rect(-6.0, -4.2, -1.8, 1.8)
    assert f.their_defense_area == Rect(4.2, 6.0, -1.8, 1.8)
    # Penalty marks 8 m from the attacked goal centre, in the kicker's own half.
    np.testing.assert_allclose(f.our_penalty_mark, [2.0, 0.0])
    np.testing.assert_allclose(f.their_penalty_mark, [-2.0, 0.0])
    low, high = f.goal_posts(ours=True)
    np.testing.assert_allclose(low, [-6.0, -0.9])
    np.testing.assert_allclose(high, [-6.0, 0.9])
    np.testing.assert_allclose(f.goal_posts(ours=False)[1], [6.0, 0.9])
    assert f.field_rect == Rect(-6.0, 6.0, -4.5, 4.5)
    assert f.goal_rect(ours=True) == Rect(-6.18, -6.0, -0.9, 0.9)
    assert f.center_circle.radius == 0.5


def test_in_field_vectorized():
    f = FieldGeometry.division_b()
    pts = np.array([[0.0, 0.0], [4.5, 3.0], [4.6, 0.0], [0.0, -3.2]])
    np.testing.assert_array_equal(f.in_field(pts), [True, True, False, False])
    np.testing.assert_array_equal(f.in_field(pts, margin=0.25), [True, True, True, True])
    np.testing.assert_array_equal(f.in_field(pts, margin=-0.1), [True, False, False, False])


def test_defense_area_membership():
    f = FieldGeometry.division_a()
    assert f.in_defense_area([-5.5, 0.0], ours=True)
    assert not f.in_defense_area([-5.5, 0.0], ours=False)
    assert f.in_defense_area([5.5, 1.7], ours=False)
    assert f.in_defense_area([-4.2, 1.8], ours=True)  # lines belong to the area they bound
    assert not f.in_defense_area([-4.1, 0.0], ours=True)
    # A robot centre within its radius of the area counts with margin = robot radius.
    assert f.in_defense_area([-4.15, 0.0], ours=True, margin=0.09)
    pts = np.array([[-5.0, 0.0], [-5.0, 2.0], [0.0, 0.0], [-4.0, 0.0]])
    np.testing.assert_array_equal(f.in_defense_area(pts, ours=True), [True, False, False, False])
    assert f.in_defense_area(np.zeros((3, 4, 2)), ours=True).shape == (3, 4)


def test_describe_is_json_ready():
    for f in FieldGeometry.presets().values():
        d = json.loads(json.dumps(f.describe()))
        assert d["name"] == f.name
        assert d["field"]["length"] == f.field_length
        assert d["cameras"]["count"] == len(f.cameras)
        assert d["defense_area"] == {"depth": f.penalty_area_depth, "width": f.penalty_area_width}
        assert d["assumed"] == sorted(f.assumed)
        assert set(d) >= {"goal", "penalty_mark", "boundary", "ball_model", "chip_model"}


def test_default_models():
    f = FieldGeometry.division_a()
    assert (f.ball_model.acc_slide, f.ball_model.acc_roll, f.ball_model.k_switch) == (
        -4.5,
        -0.35,
        0.69,
    )
    cm = f.chip_model
    assert (cm.damping_xy_first_hop, cm.damping_xy_other_hops, cm.damping_z) == (0.715, 1.0, 0.566)


def test_default_cameras_layouts():
    assert [c.position[:2] for c in default_cameras(6.0, 4.0, 1)] == [(0.0, 0.0)]
    two = default_cameras(9.0, 6.0, 2)
    assert [c.position[:2] for c in two] == [(2.25, 0.0), (-2.25, 0.0)]
    eight = default_cameras(12.0, 9.0, 8)
    assert len({c.position for c in eight}) == 8
    assert all(abs(c.position[0]) < 6.0 and abs(c.position[1]) < 4.5 for c in eight)
    with pytest.raises(ValueError):
        default_cameras(12.0, 9.0, 0)


def test_invalid_geometry_is_rejected_clearly():
    base = FieldGeometry.division_b()
    kwargs = {
        f: getattr(base, f)
        for f in (
            "field_length",
            "field_width",
            "goal_width",
            "goal_depth",
            "boundary_width",
            "boundary_width_goal_line",
            "penalty_area_depth",
            "penalty_area_width",
            "goal_center_to_penalty_mark",
        )
    }
    with pytest.raises(ValueError, match="field_length"):
        FieldGeometry(**{**kwargs, "field_length": -1.0})
    with pytest.raises(ValueError, match="penalty_area_depth"):
        FieldGeometry(**{**kwargs, "penalty_area_depth": 5.0})
    with pytest.raises(ValueError, match="finite"):
        FieldGeometry(**{**kwargs, "goal_width": math.nan})
    with pytest.raises(ValueError, match="unique"):
        FieldGeometry(**kwargs, cameras=(CameraInfo(0, (0, 0, 4)), CameraInfo(0, (1, 0, 4))))
    with pytest.raises(ValueError, match="unknown"):
        FieldGeometry(**kwargs, assumed=frozenset({"no_such_field"}))


def test_geometry_is_frozen_and_hashable():
    f = FieldGeometry.division_a()
    with pytest.raises(AttributeError):
        f.field_length = 1.0  # type: ignore[misc]
    assert f == FieldGeometry.division_a()
    assert hash(f) == hash(FieldGeometry.division_a())
