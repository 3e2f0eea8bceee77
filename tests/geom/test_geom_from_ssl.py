"""FieldGeometry from and to the SSL-Vision geometry packet, checked against a real grSim log."""

import copy
import logging
import math
import struct
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from smallsize.geom import CameraInfo, FieldGeometry
from smallsize.proto import ssl_vision_geometry_pb2 as geom_pb
from smallsize.proto import ssl_vision_wrapper_pb2

# The recorded grSim run lives in the shared folder next to the checkout (shared/data/README.md).
LOG = Path(__file__).resolve().parents[3] / "shared" / "data" / "grsim_vision_6s.log"

PENALTY_LINES = (
    "LeftPenaltyStretch",
    "RightPenaltyStretch",
    "LeftFieldLeftPenaltyStretch",
    "LeftFieldRightPenaltyStretch",
    "RightFieldLeftPenaltyStretch",
    "RightFieldRightPenaltyStretch",
)


def geometry_packets(path: Path, limit: int | None = None) -> list[geom_pb.SSL_GeometryData]:
    """The geometry of the SSL_WrapperPackets (type 4) in an SSL_LOG_FILE v1 log, in order.

    A minimal local reader so these tests do not depend on the io layer.
    """
    data = path.read_bytes()
    assert data[:12] == b"SSL_LOG_FILE" and struct.unpack(">i", data[12:16])[0] == 1
    out, off = [], 16
    while off + 16 <= len(data) and (limit is None or len(out) < limit):
        _ts, kind, size = struct.unpack(">qii", data[off : off + 16])
        payload = data[off + 16 : off + 16 + size]
        off += 16 + size
        if kind != 4:
            continue
        wrapper = ssl_vision_wrapper_pb2.SSL_WrapperPacket()
        wrapper.ParseFromString(payload)
        if wrapper.HasField("geometry"):
            out.append(wrapper.geometry)
    return out


@pytest.fixture(scope="module")
def grsim_packets() -> list[geom_pb.SSL_GeometryData]:
    if not LOG.exists():
        pytest.skip(f"grSim log not found at {LOG}")
    return geometry_packets(LOG)


@pytest.fixture
def grsim_first(grsim_packets) -> geom_pb.SSL_GeometryData:
    return copy.deepcopy(grsim_packets[0])


def drop_lines(msg: geom_pb.SSL_GeometryData, names) -> geom_pb.SSL_GeometryData:
    out = copy.deepcopy(msg)
    keep = [copy.deepcopy(ln) for ln in out.field.field_lines if ln.name not in names]
    del out.field.field_lines[:]
    out.field.field_lines.extend(keep)
    return out


# ----- the grSim log -----


def test_grsim_packet_leaves_the_penalty_area_to_the_lines(grsim_first):
    f = grsim_first.field
    assert not f.HasField("penalty_area_depth") and not f.HasField("penalty_area_width")
    names = {ln.name for ln in f.field_lines}
    assert set(PENALTY_LINES) <= names


def test_from_grsim_geometry(grsim_first):
    g = FieldGeometry.from_ssl(grsim_first, name="grsim")
    assert g.name == "grsim"
    assert (g.field_length, g.field_width) == (12.0, 9.0)
    assert (g.goal_width, g.goal_depth) == (1.8, 0.18)
    assert (g.boundary_width, g.boundary_width_goal_line) == (0.3, 0.6)
    # Derived from the lines: the Division A defense area, 1.8 deep and 3.6 wide.
    assert math.isclose(g.penalty_area_depth, 1.8, abs_tol=1e-9)
    assert math.isclose(g.penalty_area_width, 3.6, abs_tol=1e-9)
    assert "penalty_area_depth" not in g.assumed and "penalty_area_width" not in g.assumed
    # grSim draws the circle at 495 mm with 10 mm lines: a 0.5 m circle.
    assert math.isclose(g.center_circle_radius, 0.5) and math.isclose(g.line_thickness, 0.01)
    # Unset in grSim's packet, so defaulted and flagged.
    assert g.goal_height == 0.16
    assert {"goal_height", "goal_center_to_penalty_mark", "ball_radius"} <= g.assumed
    assert g.ball_model.acc_slide == -14.0
    assert g.ball_model.acc_roll == pytest.approx(-0.7)
    assert g.ball_model.k_switch == pytest.approx(0.7)
    assert g.chip_model.damping_xy_first_hop == pytest.approx(0.6)
    assert g.chip_model.damping_xy_other_hops == pytest.approx(0.96)
    assert g.chip_model.damping_z == pytest.approx(0.42)
    assert "ball_model" not in g.assumed and "chip_model" not in g.assumed
    # Every dimension agrees with the Division A preset.
    a = FieldGeometry.division_a()
    for attr in (
        "field_length",
        "goal_width",
        "penalty_area_depth",
        "center_circle_radius",
        "boundary_width_goal_line",
        "goal_center_to_penalty_mark",
        "max_robot_radius",
    ):
        assert math.isclose(getattr(g, attr), getattr(a, attr), abs_tol=1e-9), attr


def test_grsim_sends_one_camera_per_packet_and_merging_collects_four(grsim_packets):
    first = FieldGeometry.from_ssl(grsim_packets[0])
    assert [c.camera_id for c in first.cameras] == [0]
    g = FieldGeometry.from_ssl_packets(grsim_packets)
    assert [c.camera_id for c in g.cameras] == [0, 1, 2, 3]
    # grSim sets derived_camera_world_*; its quaternion is a placeholder (0.7, 0.7, 0.7, 0.7).
    assert [c.position for c in g.cameras] == [
        (3.0, 2.25, 4.0),
        (3.0, -2.25, 4.0),
        (-3.0, -2.25, 4.0),
        (-3.0, 2.25, 4.0),
    ]
    assert all(c.focal_length == 390.0 and c.image_size is None for c in g.cameras)
    assert [c.position for c in g.cameras] == [
        c.position for c in FieldGeometry.division_a().cameras
    ]


def test_depth_from_the_front_line_alone(grsim_first):
    sides = PENALTY_LINES[2:]
    g = FieldGeometry.from_ssl(drop_lines(grsim_first, sides))
    assert math.isclose(g.penalty_area_depth, 1.8, abs_tol=1e-9)
    assert math.isclose(g.penalty_area_width, 3.6, abs_tol=1e-9)
    # Without goal lines too, the goal line is taken where SSL-Vision draws it.
    g = FieldGeometry.from_ssl(drop_lines(grsim_first, (*sides, "LeftGoalLine", "RightGoalLine")))
    assert math.isclose(g.penalty_area_depth, 1.8, abs_tol=1e-9)


def test_width_from_the_side_lines_alone(grsim_first):
    g = FieldGeometry.from_ssl(drop_lines(grsim_first, PENALTY_LINES[:2]))
    assert math.isclose(g.penalty_area_depth, 1.8, abs_tol=1e-9)
    assert math.isclose(g.penalty_area_width, 3.6, abs_tol=1e-9)


def test_lines_found_by_shape_type_when_names_differ(grsim_first):
    msg = copy.deepcopy(grsim_first)
    for ln in msg.field.field_lines:
        if ln.name in PENALTY_LINES:
            ln.type = geom_pb.SSL_FieldShapeType.Value(ln.name)
            ln.name = "renamed_" + ln.name
    g = FieldGeometry.from_ssl(msg)
    assert math.isclose(g.penalty_area_depth, 1.8, abs_tol=1e-9)
    assert "penalty_area_depth" not in g.assumed


def test_fallback_to_division_defaults_is_logged(grsim_first, caplog):
    msg = drop_lines(grsim_first, PENALTY_LINES)
    with caplog.at_level(logging.WARNING, logger="smallsize.geom.field"):
        g = FieldGeometry.from_ssl(msg)
    assert (g.penalty_area_depth, g.penalty_area_width) == (1.8, 3.6)
    assert {"penalty_area_depth", "penalty_area_width"} <= g.assumed
    assert any("division_a" in r.getMessage() for r in caplog.records)


def test_fallback_for_a_division_b_sized_field(caplog):
    msg = geom_pb.SSL_GeometryData()
    f = msg.field
    f.field_length, f.field_width, f.goal_width, f.goal_depth, f.boundary_width = (
        9000,
        6000,
        1000,
        180,
        300,
    )
    with caplog.at_level(logging.WARNING, logger="smallsize.geom.field"):
        g = FieldGeometry.from_ssl(msg)
    assert (g.penalty_area_depth, g.penalty_area_width) == (1.0, 2.0)
    assert g.goal_center_to_penalty_mark == 6.0
    assert g.boundary_width_goal_line == 0.3  # defaults to boundary_width
    assert {"boundary_width_goal_line", "ball_model", "line_thickness"} <= g.assumed
    assert g.cameras == ()
    assert any("division_b" in r.getMessage() for r in caplog.records)


def test_pre_2018_rounded_defense_area_becomes_its_bounding_box():
    msg = geom_pb.SSL_GeometryData()
    f = msg.field
    f.field_length, f.field_width, f.goal_width, f.goal_depth, f.boundary_width = (
        9000,
        6000,
        1000,
        180,
        250,
    )
    ln = f.field_lines.add(name="LeftPenaltyStretch", thickness=10)
    ln.p1.x, ln.p1.y, ln.p2.x, ln.p2.y = -3500, -250, -3500, 250
    for name, a1, a2, sy in (
        ("LeftFieldLeftPenaltyArc", 0.0, math.pi / 2, 250),
        ("LeftFieldRightPenaltyArc", 3 * math.pi / 2, 2 * math.pi, -250),
    ):
        arc = f.field_arcs.add(name=name, radius=1000, a1=a1, a2=a2, thickness=10)
        arc.center.x, arc.center.y = -4500, sy
    g = FieldGeometry.from_ssl(msg)
    assert math.isclose(g.penalty_area_depth, 1.0)
    assert math.isclose(g.penalty_area_width, 2.5)


def test_explicit_penalty_sizes_win_over_the_lines(grsim_first):
    msg = copy.deepcopy(grsim_first)
    msg.field.penalty_area_depth = 1234
    msg.field.penalty_area_width = 2345
    msg.field.goal_center_to_penalty_mark = 7000
    msg.field.goal_height = 155
    g = FieldGeometry.from_ssl(msg)
    assert (g.penalty_area_depth, g.penalty_area_width) == (1.234, 2.345)
    assert g.goal_center_to_penalty_mark == 7.0 and g.goal_height == 0.155
    assert not {"penalty_area_depth", "goal_center_to_penalty_mark", "goal_height"} & g.assumed
    back = FieldGeometry.from_ssl(g.to_ssl())
    assert back.isclose(g)


# ----- bad input -----


def test_packet_without_field_is_an_error():
    with pytest.raises(ValueError, match="no field"):
        FieldGeometry.from_ssl(geom_pb.SSL_GeometryData())


def test_zero_field_size_is_an_error():
    msg = geom_pb.SSL_GeometryData()
    msg.field.field_length, msg.field.field_width, msg.field.goal_width = 0, 9000, 1800
    with pytest.raises(ValueError, match="positive"):
        FieldGeometry.from_ssl(msg)


def test_camera_with_zero_quaternion_and_no_position_is_skipped(caplog):
    msg = FieldGeometry.division_b().to_ssl()
    c = msg.calib[1]
    for n in ("derived_camera_world_tx", "derived_camera_world_ty", "derived_camera_world_tz"):
        c.ClearField(n)
    c.q0 = c.q1 = c.q2 = c.q3 = 0.0
    with caplog.at_level(logging.WARNING, logger="smallsize.geom.field"):
        g = FieldGeometry.from_ssl(msg)
    assert [cam.camera_id for cam in g.cameras] == [0, 2, 3]
    assert caplog.records


# ----- to_ssl and the round trip -----


@pytest.mark.parametrize("preset", sorted(FieldGeometry.presets()))
def test_round_trip_of_every_preset(preset):
    f = FieldGeometry.presets()[preset]
    msg = f.to_ssl()
    wire = geom_pb.SSL_GeometryData.FromString(msg.SerializeToString())  # through the wire
    back = FieldGeometry.from_ssl(wire, name=f.name)
    assert back.isclose(f, abs_tol=1e-6)
    assert back.cameras == f.cameras
    assert back.ball_model == f.ball_model and back.chip_model == f.chip_model
    assert back.assumed == {"goal_wall_thickness"}  # everything else came from the packet


def test_to_ssl_writes_the_full_named_line_set():
    msg = FieldGeometry.division_a().to_ssl()
    f = msg.field
    names = [ln.name for ln in f.field_lines]
    assert names == [
        "TopTouchLine",
        "BottomTouchLine",
        "LeftGoalLine",
        "RightGoalLine",
        "HalfwayLine",
        "CenterLine",
        *PENALTY_LINES[:1],
        *PENALTY_LINES[1:2],
        *PENALTY_LINES[2:],
    ]
    assert all(geom_pb.SSL_FieldShapeType.Name(ln.type) == ln.name for ln in f.field_lines)
    assert [(a.name, a.type) for a in f.field_arcs] == [("CenterCircle", geom_pb.CenterCircle)]
    assert (f.penalty_area_depth, f.penalty_area_width) == (1800, 3600)
    assert f.boundary_width_goal_line == 600 and f.goal_height == 160
    assert msg.models.straight_two_phase.acc_slide == -4.5
    assert [c.camera_id for c in msg.calib] == [0, 1, 2, 3]
    cam = msg.calib[0]
    assert (cam.focal_length, cam.principal_point_x, cam.principal_point_y) == (500, 390, 290)
    assert (cam.pixel_image_width, cam.pixel_image_height) == (780, 580)


def test_to_ssl_lines_lie_where_grsim_draws_them(grsim_first):
    ours = {ln.name: ln for ln in FieldGeometry.division_a().to_ssl().field.field_lines}
    theirs = {ln.name: ln for ln in grsim_first.field.field_lines}
    for name, ln in ours.items():
        g = theirs[name]
        assert ln.thickness == g.thickness
        # The same segment, possibly drawn in the other direction.
        ends = {(ln.p1.x, ln.p1.y), (ln.p2.x, ln.p2.y)}
        assert ends == {(g.p1.x, g.p1.y), (g.p2.x, g.p2.y)}, name
    arc = FieldGeometry.division_a().to_ssl().field.field_arcs[0]
    assert arc.radius == grsim_first.field.field_arcs[0].radius


def test_camera_centre_from_quaternion_when_not_derived():
    f = FieldGeometry.division_a()
    msg = f.to_ssl()
    for c in msg.calib:
        for n in ("derived_camera_world_tx", "derived_camera_world_ty", "derived_camera_world_tz"):
            c.ClearField(n)
    back = FieldGeometry.from_ssl(msg)
    for a, b in zip(back.cameras, f.cameras, strict=True):
        np.testing.assert_allclose(a.position, b.position, atol=1e-9)


def _quat_matrix(x, y, z, w):
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


@settings(max_examples=50)
@given(
    st.tuples(*[st.floats(-1, 1) for _ in range(4)]).filter(
        lambda q: math.sqrt(sum(v * v for v in q)) > 0.1
    ),
    st.tuples(st.floats(-6, 6), st.floats(-4.5, 4.5), st.floats(2, 6)),
)
def test_camera_centre_is_minus_r_transpose_t(q, centre):
    n = math.sqrt(sum(v * v for v in q))
    x, y, z, w = (v / n for v in q)
    rot = _quat_matrix(x, y, z, w)
    t = -rot @ (np.array(centre) * 1000.0)  # x_c = R x_f + t, so C = -R^T t
    msg = FieldGeometry.division_b().to_ssl()
    del msg.calib[:]
    c = msg.calib.add(camera_id=7, focal_length=400, principal_point_x=0, principal_point_y=0)
    c.distortion = 0.0
    c.q0, c.q1, c.q2, c.q3 = (3.0 * v for v in (x, y, z, w))  # scale must not matter
    c.tx, c.ty, c.tz = (float(v) for v in t)
    (cam,) = FieldGeometry.from_ssl(msg).cameras
    np.testing.assert_allclose(cam.position, centre, atol=5e-3)  # float32 mm on the wire


def test_packet_without_models_gets_the_default_models(grsim_first):
    msg = copy.deepcopy(grsim_first)
    msg.ClearField("models")
    g = FieldGeometry.from_ssl(msg)
    assert g.ball_model == FieldGeometry.division_a().ball_model
    assert {"ball_model", "chip_model"} <= g.assumed


def test_merge_keeps_the_newer_field_and_every_camera():
    old = FieldGeometry.division_a()  # cameras 0..3
    moved = CameraInfo(1, (0.0, 0.0, 5.0), focal_length=500.0)
    merged = old.merge(replace(FieldGeometry.division_b(), cameras=(moved,)))
    assert merged.field_length == 9.0
    assert [c.camera_id for c in merged.cameras] == [0, 1, 2, 3]
    assert merged.cameras[1] == moved
    assert merged.cameras[0] == old.cameras[0]
