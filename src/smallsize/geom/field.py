"""Field geometry: the presets, and conversion from and to the SSL-Vision geometry packet.

Everything here is SI (m, rad). The frame is the team-normalized one: our goal is at -x and we
attack +x. The field is symmetric, so the only part of the geometry that depends on which side we
play is the camera positions, which stay in the frame the vision system reported them in.

`FieldGeometry.from_ssl` is the one place where SSL-Vision's millimetres are converted, and it is
where missing values are filled in: grSim, for one, leaves the penalty-area size unset and gives
it only through the field lines. Every value filled in without a source is named in `assumed`.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smallsize.geom.shapes import Circle, Rect
from smallsize.proto import ssl_vision_geometry_pb2 as geom_pb

__all__ = [
    "BallModel",
    "CameraInfo",
    "ChipModel",
    "FieldGeometry",
    "default_cameras",
]

log = logging.getLogger(__name__)

Vec = NDArray[np.float64]

_MM = 1000.0  # mm per m, the wire unit of SSL-Vision

# What `to_ssl` writes for a camera that does not say (a nominal camera, not a measured one):
# 780 x 580 px is the classic SSL-Vision FireWire image size; 500 px focal length at 4 m height
# gives a 6.24 x 4.64 m footprint, enough for one Division A quadrant (6 x 4.5 m).
DEFAULT_FOCAL_LENGTH_PX = 500.0
DEFAULT_IMAGE_SIZE_PX = (780, 580)
DEFAULT_CAMERA_HEIGHT_M = 4.0  # grSim's default camera height (grSim log: derived tz 4000 mm)


@dataclass(frozen=True)
class BallModel:
    """Straight two-phase ball model (ER-Force 2016 ETDP; SSL_BallModelStraightTwoPhase).

    Defaults are the ER-Force simulator's values. grSim sends its own (-14, -0.7, 0.7).
    """

    acc_slide: float = -4.5  # m/s^2, deceleration while the ball slides (negative)
    acc_roll: float = -0.35  # m/s^2, deceleration once it rolls (ER-Force measured 0.35)
    k_switch: float = 0.69  # rolling starts when speed falls to this fraction of kick speed


@dataclass(frozen=True)
class ChipModel:
    """Chip model with a fixed speed loss per hop (SSL_BallModelChipFixedLoss)."""

    damping_xy_first_hop: float = 0.715  # ground speed kept after the first bounce
    damping_xy_other_hops: float = 1.0  # ground speed kept after each later bounce
    damping_z: float = 0.566  # vertical speed kept per bounce (ER-Force floor restitution 0.56)


@dataclass(frozen=True)
class CameraInfo:
    """One overhead camera, as much as the simulator and the camera merge need."""

    camera_id: int
    position: tuple[float, float, float]  # m, optical centre in the vision (field) frame
    focal_length: float | None = None  # px; None when unknown
    image_size: tuple[int, int] | None = None  # px (width, height); None when unknown

    def __post_init__(self) -> None:
        pos = tuple(float(v) for v in self.position)
        if len(pos) != 3 or not all(math.isfinite(v) for v in pos):
            raise ValueError(f"camera {self.camera_id}: position must be 3 finite numbers")
        object.__setattr__(self, "position", pos)
        object.__setattr__(self, "camera_id", int(self.camera_id))
        if self.image_size is not None:
            object.__setattr__(
                self, "image_size", (int(self.image_size[0]), int(self.image_size[1]))
            )


def default_cameras(
    length: float,
    width: float,
    n: int,
    height: float = DEFAULT_CAMERA_HEIGHT_M,
    focal_length: float = DEFAULT_FOCAL_LENGTH_PX,
    image_size: tuple[int, int] = DEFAULT_IMAGE_SIZE_PX,
) -> tuple[CameraInfo, ...]:
    """`n` cameras looking straight down from `height`, one over the centre of each grid cell.

    The grid is the nx x ny split (nx * ny == n) whose cells are closest to square. Ids run
    clockwise from twelve o'clock, which for 4 cameras is grSim's numbering: 0 at (+x, +y),
    1 at (+x, -y), 2 at (-x, -y), 3 at (-x, +y).
    """
    if n < 1:
        raise ValueError(f"need at least one camera, got {n}")
    splits = [(nx, n // nx) for nx in range(1, n + 1) if n % nx == 0]
    nx, ny = min(splits, key=lambda s: abs(math.log((length / s[0]) / (width / s[1]))))
    centres = [
        (-length / 2 + (i + 0.5) * length / nx, -width / 2 + (j + 0.5) * width / ny)
        for i in range(nx)
        for j in range(ny)
    ]

    def clockwise_from_noon(c: tuple[float, float]) -> tuple[float, float]:
        ang = math.atan2(c[1], c[0]) if c != (0.0, 0.0) else math.pi / 2
        return ((math.pi / 2 - ang) % (2 * math.pi), math.hypot(*c))

    centres.sort(key=clockwise_from_noon)
    return tuple(
        CameraInfo(i, (x, y, height), focal_length=focal_length, image_size=image_size)
        for i, (x, y) in enumerate(centres)
    )


# The fields that are plain floats in metres; used by to_ssl/isclose/describe.
_LENGTH_FIELDS = (
    "field_length",
    "field_width",
    "goal_width",
    "goal_depth",
    "goal_height",
    "goal_wall_thickness",
    "boundary_width",
    "boundary_width_goal_line",
    "penalty_area_depth",
    "penalty_area_width",
    "center_circle_radius",
    "line_thickness",
    "goal_center_to_penalty_mark",
    "ball_radius",
    "max_robot_radius",
)


@dataclass(frozen=True, kw_only=True)
class FieldGeometry:
    """The playing field, goals, markings, cameras and ball models (all m).

    Dimensions are between line centres as the rules give them. `assumed` names the fields whose
    value is a guess rather than taken from the rules, the seed paper or the vision packet.
    """

    field_length: float  # goal line to goal line
    field_width: float  # touch line to touch line
    goal_width: float  # inner width between the posts
    goal_depth: float  # inner depth behind the goal line
    goal_height: float = 0.16
    goal_wall_thickness: float = 0.02
    boundary_width: float  # margin from the touch lines to the wall
    boundary_width_goal_line: float  # margin from the goal lines to the wall
    penalty_area_depth: float  # defense area, from the goal line into the field
    penalty_area_width: float  # defense area, along the goal line
    center_circle_radius: float = 0.5
    line_thickness: float = 0.01
    goal_center_to_penalty_mark: float  # from the attacked goal's centre along x
    ball_radius: float = 0.0215
    max_robot_radius: float = 0.09
    cameras: tuple[CameraInfo, ...] = ()
    ball_model: BallModel = field(default_factory=BallModel)
    chip_model: ChipModel = field(default_factory=ChipModel)
    name: str = "custom"
    assumed: frozenset[str] = frozenset()

    def __post_init__(self) -> None:
        for name in _LENGTH_FIELDS:
            v = float(getattr(self, name))
            if not math.isfinite(v) or v < 0.0:
                raise ValueError(f"FieldGeometry.{name} must be finite and >= 0, got {v}")
            object.__setattr__(self, name, v)
        for name in ("field_length", "field_width", "goal_width"):
            if getattr(self, name) <= 0.0:
                raise ValueError(f"FieldGeometry.{name} must be > 0")
        if self.penalty_area_depth >= self.field_length / 2:
            raise ValueError("penalty_area_depth must be less than half the field length")
        if self.penalty_area_width > self.field_width:
            raise ValueError("penalty_area_width must not exceed the field width")
        if self.goal_width > self.field_width:
            raise ValueError("goal_width must not exceed the field width")
        cams = tuple(self.cameras)
        if len({c.camera_id for c in cams}) != len(cams):
            raise ValueError("camera ids must be unique")
        object.__setattr__(self, "cameras", cams)
        object.__setattr__(self, "assumed", frozenset(self.assumed))
        unknown = self.assumed - {f.name for f in fields(self)}
        if unknown:
            raise ValueError(f"assumed names unknown fields: {sorted(unknown)}")

    # ----- derived geometry -------------------------------------------------------------------

    @property
    def half_length(self) -> float:
        return self.field_length / 2.0

    @property
    def half_width(self) -> float:
        return self.field_width / 2.0

    @property
    def our_goal_center(self) -> Vec:
        return np.array([-self.half_length, 0.0])

    @property
    def their_goal_center(self) -> Vec:
        return np.array([self.half_length, 0.0])

    def _defense_area(self, sign: float) -> Rect:
        x_goal = sign * self.half_length
        x_front = sign * (self.half_length - self.penalty_area_depth)
        hw = self.penalty_area_width / 2.0
        return Rect(min(x_goal, x_front), max(x_goal, x_front), -hw, hw)

    @property
    def our_defense_area(self) -> Rect:
        """Our defense area: from our goal line (x = -L/2) into the field."""
        return self._defense_area(-1.0)

    @property
    def their_defense_area(self) -> Rect:
        return self._defense_area(1.0)

    def defense_area(self, ours: bool) -> Rect:
        return self.our_defense_area if ours else self.their_defense_area

    def penalty_mark(self, ours: bool) -> Vec:
        """The mark for a penalty kick at our goal (ours=True) or at theirs.

        It lies goal_center_to_penalty_mark from the attacked goal's centre. Under the current
        rules that is 8 m (Div A), so the mark for a kick at our goal is in *their* half.
        """
        sign = -1.0 if ours else 1.0
        return np.array([sign * (self.half_length - self.goal_center_to_penalty_mark), 0.0])

    @property
    def our_penalty_mark(self) -> Vec:
        """Where a penalty kick at our goal is taken from (see `penalty_mark`)."""
        return self.penalty_mark(True)

    @property
    def their_penalty_mark(self) -> Vec:
        """Where our penalty kick at their goal is taken from."""
        return self.penalty_mark(False)

    def goal_posts(self, ours: bool) -> tuple[Vec, Vec]:
        """The inner faces of the posts on the goal line: (y = -w/2, y = +w/2)."""
        x = -self.half_length if ours else self.half_length
        hw = self.goal_width / 2.0
        return np.array([x, -hw]), np.array([x, hw])

    def goal_rect(self, ours: bool) -> Rect:
        """The inside of the goal, behind the goal line."""
        hw = self.goal_width / 2.0
        if ours:
            return Rect(-self.half_length - self.goal_depth, -self.half_length, -hw, hw)
        return Rect(self.half_length, self.half_length + self.goal_depth, -hw, hw)

    @property
    def field_rect(self) -> Rect:
        """The playing area, between the line centres."""
        return Rect(-self.half_length, self.half_length, -self.half_width, self.half_width)

    @property
    def wall_rect(self) -> Rect:
        """The playing area plus the run-off margins: where the wall stands."""
        bx = self.half_length + self.boundary_width_goal_line
        by = self.half_width + self.boundary_width
        return Rect(-bx, bx, -by, by)

    @property
    def center_circle(self) -> Circle:
        return Circle((0.0, 0.0), self.center_circle_radius)

    def in_field(self, p: ArrayLike, margin: float = 0.0) -> bool | NDArray[np.bool_]:
        """True where `p` is in the playing area grown by `margin` (negative: keep inside)."""
        return self.field_rect.contains(p, margin)

    def in_defense_area(
        self, p: ArrayLike, ours: bool, margin: float = 0.0
    ) -> bool | NDArray[np.bool_]:
        """True where `p` is in our (or their) defense area grown by `margin`."""
        return self.defense_area(ours).contains(p, margin)

    # ----- presets ----------------------------------------------------------------------------

    @classmethod
    def division_a(cls) -> FieldGeometry:
        """Division A under the current rules (ssl-rules §1)."""
        return cls(
            field_length=12.0,
            field_width=9.0,
            goal_width=1.8,
            goal_depth=0.18,
            goal_height=0.16,
            goal_wall_thickness=0.02,
            boundary_width=0.3,
            boundary_width_goal_line=0.6,
            penalty_area_depth=1.8,
            penalty_area_width=3.6,
            center_circle_radius=0.5,
            line_thickness=0.01,
            goal_center_to_penalty_mark=8.0,
            ball_radius=0.0215,
            max_robot_radius=0.09,
            # One camera over each quadrant at 4 m: the positions grSim reports for Division A;
            # focal length and image size are nominal (see DEFAULT_FOCAL_LENGTH_PX).
            cameras=default_cameras(12.0, 9.0, 4),
            name="division_a",
            assumed=frozenset({"cameras"}),
        )

    @classmethod
    def division_b(cls) -> FieldGeometry:
        """Division B under the current rules (ssl-rules §1)."""
        return cls(
            field_length=9.0,
            field_width=6.0,
            goal_width=1.0,
            goal_depth=0.18,
            goal_height=0.16,
            goal_wall_thickness=0.02,
            boundary_width=0.3,
            boundary_width_goal_line=0.3,
            penalty_area_depth=1.0,
            penalty_area_width=2.0,
            center_circle_radius=0.5,
            line_thickness=0.01,
            goal_center_to_penalty_mark=6.0,
            ball_radius=0.0215,
            max_robot_radius=0.09,
            # Same layout as Division A by analogy; not taken from a real Div B venue.
            cameras=default_cameras(9.0, 6.0, 4),
            name="division_b",
            assumed=frozenset({"cameras"}),
        )

    @classmethod
    def paper_2006(cls) -> FieldGeometry:
        """The 2006 field of the CMDragons seed paper: 4.9 x 3.8 m, two overhead cameras.

        The paper gives only the size ("a green carpet measuring 4.9m by 3.8m"; it may include
        the run-off, the paper does not say), the robot size (18 cm diameter), the ball (a golf
        ball) and two cameras. The rest is assumed; where from is noted per value.
        """
        return cls(
            field_length=4.9,  # paper
            field_width=3.8,  # paper
            # "Legacy constants" below: the RoboCup 2009 field constants (6050 x 4050 field) as
            # copied into several teams' code (FieldConstantsRoboCup2009), the oldest SSL numbers
            # found; not verified against a 2006 rules text. Goal 700 wide, 180 deep, walls 20.
            goal_width=0.70,
            goal_depth=0.18,
            goal_wall_thickness=0.02,
            goal_height=0.16,  # the later rules' value; no 2006 rules text was found
            boundary_width=0.25,  # legacy constants: boundary_width 250
            boundary_width_goal_line=0.25,  # legacy rules had one margin all round
            # The legacy defense area was two quarter circles (radius 500) joined by a 350 mm
            # stretch (legacy constants); its bounding rectangle is 0.5 deep by 1.35 wide.
            penalty_area_depth=0.5,
            penalty_area_width=1.35,
            center_circle_radius=0.5,  # legacy constants: center_circle_radius 500
            line_thickness=0.01,  # legacy constants: line_width 10
            # Legacy constants: penalty spot 450 mm from the goal line, in front of the goal.
            goal_center_to_penalty_mark=0.45,
            ball_radius=0.0215,  # a golf ball (paper); 43 mm diameter as in the rules
            max_robot_radius=0.09,  # paper: robots up to 18 cm in diameter
            # Paper: two overhead cameras; one over each half at 4 m is assumed.
            cameras=default_cameras(4.9, 3.8, 2),
            name="paper_2006",
            assumed=frozenset(
                {
                    "goal_width",
                    "goal_depth",
                    "goal_height",
                    "goal_wall_thickness",
                    "boundary_width",
                    "boundary_width_goal_line",
                    "penalty_area_depth",
                    "penalty_area_width",
                    "center_circle_radius",
                    "line_thickness",
                    "goal_center_to_penalty_mark",
                    "cameras",
                    # Modern simulator ball models; the paper gives none for its carpet.
                    "ball_model",
                    "chip_model",
                }
            ),
        )

    @classmethod
    def presets(cls) -> dict[str, FieldGeometry]:
        """Every preset by name (for the CLI and for tests)."""
        return {g.name: g for g in (cls.division_a(), cls.division_b(), cls.paper_2006())}

    # ----- SSL-Vision geometry ----------------------------------------------------------------

    @classmethod
    def from_ssl(cls, msg: geom_pb.SSL_GeometryData, name: str = "ssl") -> FieldGeometry:
        """Convert one SSL_GeometryData (mm) into a FieldGeometry (m).

        Values the packet leaves unset are derived (penalty area from the field lines, centre
        circle from its arc, line thickness from the lines) or else defaulted, with a log
        message when a default stands in for a dimension; defaulted fields go into `assumed`.
        SSL-Vision and grSim send one camera's calibration per packet: use `merge` (or
        `from_ssl_packets`) to collect all cameras. Raises ValueError for a packet without a
        usable field size.
        """
        if not msg.HasField("field"):
            raise ValueError("SSL_GeometryData has no field size")
        f = msg.field
        missing = [n for n in ("field_length", "field_width", "goal_width") if not f.HasField(n)]
        if missing:
            raise ValueError(f"SSL_GeometryFieldSize lacks {', '.join(missing)}")
        length, width = f.field_length / _MM, f.field_width / _MM
        if length <= 0.0 or width <= 0.0:
            raise ValueError(f"field size must be positive, got {f.field_length}x{f.field_width}")
        assumed: set[str] = {"goal_wall_thickness"}  # not part of the wire format
        fallback = _nearest_preset(length, width)
        lines = _index_lines(f.field_lines)
        arcs = _index_arcs(f.field_arcs)

        def opt_mm(attr: str) -> float | None:
            return getattr(f, attr) / _MM if f.HasField(attr) else None

        line_thickness = opt_mm("line_thickness")
        if line_thickness is None:
            widths = [ln.thickness for ln in f.field_lines if ln.thickness > 0.0]
            if widths:
                line_thickness = float(np.median(widths)) / _MM
            else:
                line_thickness = fallback.line_thickness
                assumed.add("line_thickness")

        depth, width_pa = opt_mm("penalty_area_depth"), opt_mm("penalty_area_width")
        if depth is None or width_pa is None:
            d_lines, w_lines = _penalty_area_from_lines(lines, arcs, length, width, line_thickness)
            if depth is None and d_lines is not None:
                depth = d_lines
            if width_pa is None and w_lines is not None:
                width_pa = w_lines
        if depth is None or width_pa is None:
            log.warning(
                "geometry packet gives no usable penalty area (neither the sizes nor the "
                "penalty-stretch lines); using %s defaults for a %.2f x %.2f m field",
                fallback.name,
                length,
                width,
            )
            if depth is None:
                depth = fallback.penalty_area_depth
                assumed.add("penalty_area_depth")
            if width_pa is None:
                width_pa = fallback.penalty_area_width
                assumed.add("penalty_area_width")

        circle_r = opt_mm("center_circle_radius")
        if circle_r is None:
            arc = arcs.get("CenterCircle")
            if arc is not None and arc.radius > 0.0:
                # SSL-Vision and grSim draw the arc on the line's centre, half a line inside
                # the nominal radius (grSim: 495 mm for r = 500 mm, thickness 10).
                circle_r = (arc.radius + arc.thickness / 2.0) / _MM
            else:
                circle_r = fallback.center_circle_radius
                assumed.add("center_circle_radius")

        def opt_or(attr: str, default: float) -> float:
            v = opt_mm(attr)
            if v is None:
                assumed.add(attr)
                return default
            return v

        boundary = f.boundary_width / _MM
        penalty_mark = opt_mm("goal_center_to_penalty_mark")
        if penalty_mark is None:
            log.info(
                "geometry packet has no goal_center_to_penalty_mark; using %s's %.2f m",
                fallback.name,
                fallback.goal_center_to_penalty_mark,
            )
            penalty_mark = fallback.goal_center_to_penalty_mark
            assumed.add("goal_center_to_penalty_mark")

        ball_model, chip_model = BallModel(), ChipModel()
        models = msg.models if msg.HasField("models") else None
        if models is not None and models.HasField("straight_two_phase"):
            m = models.straight_two_phase
            ball_model = BallModel(m.acc_slide, m.acc_roll, m.k_switch)
        else:
            assumed.add("ball_model")
        if models is not None and models.HasField("chip_fixed_loss"):
            c = models.chip_fixed_loss
            chip_model = ChipModel(c.damping_xy_first_hop, c.damping_xy_other_hops, c.damping_z)
        else:
            assumed.add("chip_model")

        cams: dict[int, CameraInfo] = {}
        for calib in msg.calib:
            cam = _camera_from_calib(calib)
            if cam is not None:
                cams[cam.camera_id] = cam

        return cls(
            field_length=length,
            field_width=width,
            goal_width=f.goal_width / _MM,
            goal_depth=f.goal_depth / _MM,
            goal_height=opt_or("goal_height", 0.16),
            boundary_width=boundary,
            boundary_width_goal_line=opt_or("boundary_width_goal_line", boundary),
            penalty_area_depth=depth,
            penalty_area_width=width_pa,
            center_circle_radius=circle_r,
            line_thickness=line_thickness,
            goal_center_to_penalty_mark=penalty_mark,
            ball_radius=opt_or("ball_radius", 0.0215),
            max_robot_radius=opt_or("max_robot_radius", 0.09),
            cameras=tuple(cams[i] for i in sorted(cams)),
            ball_model=ball_model,
            chip_model=chip_model,
            name=name,
            assumed=frozenset(assumed),
        )

    @classmethod
    def from_ssl_packets(
        cls, msgs: Iterable[geom_pb.SSL_GeometryData], name: str = "ssl"
    ) -> FieldGeometry:
        """Fold a run of geometry packets: the last one's field, every camera seen."""
        geom: FieldGeometry | None = None
        for msg in msgs:
            g = cls.from_ssl(msg, name=name)
            geom = g if geom is None else geom.merge(g)
        if geom is None:
            raise ValueError("no geometry packets")
        return geom

    def merge(self, newer: FieldGeometry) -> FieldGeometry:
        """`newer`'s field and models, with the cameras of both (`newer` wins per id)."""
        cams = {c.camera_id: c for c in self.cameras}
        cams.update({c.camera_id: c for c in newer.cameras})
        return replace(newer, cameras=tuple(cams[i] for i in sorted(cams)))

    def to_ssl(self) -> geom_pb.SSL_GeometryData:
        """The SSL_GeometryData (mm) SSL-Vision would send for this field.

        Lines are laid out as SSL-Vision and grSim draw them (see `_field_lines_mm`). Each
        camera gets a calibration for a camera looking straight down: rotation 180 degrees about
        x (quaternion q0..q3 = x, y, z, w = 1, 0, 0, 0), translation t = -R C, the derived world
        position C, principal point at the image centre, no distortion. A camera without a focal
        length or image size is written with 500 px and 780 x 580 px; the pixel size fields are
        only set when the camera has an image size.
        `goal_wall_thickness`, `name` and `assumed` have no place in the packet.
        """
        msg = geom_pb.SSL_GeometryData()
        f = msg.field
        for attr in (
            "field_length",
            "field_width",
            "goal_width",
            "goal_depth",
            "boundary_width",
            "boundary_width_goal_line",
            "penalty_area_depth",
            "penalty_area_width",
            "center_circle_radius",
            "line_thickness",
            "goal_center_to_penalty_mark",
            "goal_height",
        ):
            setattr(f, attr, _mm(getattr(self, attr)))
        f.ball_radius = self.ball_radius * _MM
        f.max_robot_radius = self.max_robot_radius * _MM
        t = _mm(self.line_thickness)
        for line_name, (x1, y1), (x2, y2) in _field_lines_mm(self):
            ln = f.field_lines.add()
            ln.name = line_name
            ln.p1.x, ln.p1.y, ln.p2.x, ln.p2.y = x1, y1, x2, y2
            ln.thickness = t
            ln.type = geom_pb.SSL_FieldShapeType.Value(line_name)
        arc = f.field_arcs.add()
        arc.name = "CenterCircle"
        arc.center.x, arc.center.y = 0.0, 0.0
        arc.radius = _mm(self.center_circle_radius) - t / 2.0
        arc.a1, arc.a2 = 0.0, 2.0 * math.pi
        arc.thickness = t
        arc.type = geom_pb.CenterCircle
        for cam in self.cameras:
            _calib_for_camera(msg.calib.add(), cam)
        sm = msg.models.straight_two_phase
        sm.acc_slide = self.ball_model.acc_slide
        sm.acc_roll = self.ball_model.acc_roll
        sm.k_switch = self.ball_model.k_switch
        cm = msg.models.chip_fixed_loss
        cm.damping_xy_first_hop = self.chip_model.damping_xy_first_hop
        cm.damping_xy_other_hops = self.chip_model.damping_xy_other_hops
        cm.damping_z = self.chip_model.damping_z
        return msg

    # ----- comparison and summary -------------------------------------------------------------

    def isclose(self, other: FieldGeometry, abs_tol: float = 1e-3) -> bool:
        """Same geometry within `abs_tol` metres (1 mm: the wire format's resolution).

        Compares dimensions, cameras and models; ignores `name` and `assumed`, which describe
        where the numbers came from rather than the field.
        """
        for attr in _LENGTH_FIELDS:
            if abs(getattr(self, attr) - getattr(other, attr)) > abs_tol:
                return False
        if [c.camera_id for c in self.cameras] != [c.camera_id for c in other.cameras]:
            return False
        for a, b in zip(self.cameras, other.cameras, strict=True):
            if any(abs(u - v) > abs_tol for u, v in zip(a.position, b.position, strict=True)):
                return False
            if (a.focal_length is None) != (b.focal_length is None):
                return False
            if a.focal_length is not None and abs(a.focal_length - b.focal_length) > 1e-3:
                return False
            if a.image_size != b.image_size:
                return False
        ma = (*_model_tuple(self.ball_model), *_model_tuple(self.chip_model))
        mb = (*_model_tuple(other.ball_model), *_model_tuple(other.chip_model))
        return all(abs(u - v) <= 1e-9 for u, v in zip(ma, mb, strict=True))

    def describe(self) -> dict[str, Any]:
        """A JSON-ready summary (plain floats, lists and strings) for `smallsize log info`."""
        return {
            "name": self.name,
            "field": {
                "length": self.field_length,
                "width": self.field_width,
                "line_thickness": self.line_thickness,
                "center_circle_radius": self.center_circle_radius,
            },
            "goal": {
                "width": self.goal_width,
                "depth": self.goal_depth,
                "height": self.goal_height,
                "wall_thickness": self.goal_wall_thickness,
            },
            "defense_area": {"depth": self.penalty_area_depth, "width": self.penalty_area_width},
            "penalty_mark": {
                "goal_center_to_penalty_mark": self.goal_center_to_penalty_mark,
                "ours": [float(v) for v in self.our_penalty_mark],
                "theirs": [float(v) for v in self.their_penalty_mark],
            },
            "boundary": {
                "touch_line": self.boundary_width,
                "goal_line": self.boundary_width_goal_line,
            },
            "ball_radius": self.ball_radius,
            "max_robot_radius": self.max_robot_radius,
            "cameras": {
                "count": len(self.cameras),
                "positions": {str(c.camera_id): list(c.position) for c in self.cameras},
            },
            "ball_model": {
                "acc_slide": self.ball_model.acc_slide,
                "acc_roll": self.ball_model.acc_roll,
                "k_switch": self.ball_model.k_switch,
            },
            "chip_model": {
                "damping_xy_first_hop": self.chip_model.damping_xy_first_hop,
                "damping_xy_other_hops": self.chip_model.damping_xy_other_hops,
                "damping_z": self.chip_model.damping_z,
            },
            "assumed": sorted(self.assumed),
        }


# ----- helpers -------------------------------------------------------------------------------


def _mm(v: float) -> int:
    return int(round(v * _MM))


def _model_tuple(m: BallModel | ChipModel) -> tuple[float, ...]:
    return tuple(float(getattr(m, f.name)) for f in fields(m))


def _nearest_preset(length: float, width: float) -> FieldGeometry:
    """The preset whose field size is closest: the source of defaults for unset values."""
    return min(
        (FieldGeometry.division_a(), FieldGeometry.division_b(), FieldGeometry.paper_2006()),
        key=lambda g: math.hypot(g.field_length - length, g.field_width - width),
    )


def _shape_name(name: str, shape_type: int | None) -> str:
    """The canonical name of a line or arc: its SSL_FieldShapeType when set, else its name."""
    if shape_type:
        try:
            return geom_pb.SSL_FieldShapeType.Name(shape_type)
        except ValueError:
            pass
    return name


def _index_lines(
    lines: Sequence[geom_pb.SSL_FieldLineSegment],
) -> dict[str, geom_pb.SSL_FieldLineSegment]:
    out = {}
    for ln in lines:
        out[_shape_name(ln.name, ln.type if ln.HasField("type") else None)] = ln
        out.setdefault(ln.name, ln)  # keep the written name reachable too
    return out


def _index_arcs(
    arcs: Sequence[geom_pb.SSL_FieldCircularArc],
) -> dict[str, geom_pb.SSL_FieldCircularArc]:
    out = {}
    for arc in arcs:
        out[_shape_name(arc.name, arc.type if arc.HasField("type") else None)] = arc
        out.setdefault(arc.name, arc)
    return out


def _penalty_area_from_lines(
    lines: dict[str, geom_pb.SSL_FieldLineSegment],
    arcs: dict[str, geom_pb.SSL_FieldCircularArc],
    length: float,
    width: float,
    thickness: float,
) -> tuple[float | None, float | None]:
    """Penalty-area depth and width (m) from the field lines, or None for what they lack.

    In order of preference:
    1. the side lines (LeftFieldLeftPenaltyStretch, ...) run from the goal line to the front
       line, so their x extent is the depth, and they lie at y = +-width/2;
    2. the front lines (Left/RightPenaltyStretch) span the width; their distance from the goal
       line is the depth minus half a line (SSL-Vision and grSim draw them half a line short);
    3. the pre-2018 rounded area (quarter-circle "...PenaltyArc" arcs of radius R joined by a
       straight stretch S): approximated by its bounding rectangle, R deep and S + 2R wide.
    """
    half_l = length / 2.0
    t_mm = thickness * _MM

    def ok_depth(d: float) -> bool:
        return 0.0 < d < half_l

    def ok_width(w: float) -> bool:
        return 0.0 < w <= width

    def mean(vals: list[float]) -> float | None:
        return float(np.mean(vals)) if vals else None

    side_names = (
        "LeftFieldLeftPenaltyStretch",
        "LeftFieldRightPenaltyStretch",
        "RightFieldLeftPenaltyStretch",
        "RightFieldRightPenaltyStretch",
    )
    sides = [lines[n] for n in side_names if n in lines]
    fronts = [lines[n] for n in ("LeftPenaltyStretch", "RightPenaltyStretch") if n in lines]
    legacy_arcs = [
        arcs[n]
        for n in (
            "LeftFieldLeftPenaltyArc",
            "LeftFieldRightPenaltyArc",
            "RightFieldLeftPenaltyArc",
            "RightFieldRightPenaltyArc",
        )
        if n in arcs
    ]

    if legacy_arcs and not sides:
        radius = mean([a.radius / _MM for a in legacy_arcs])
        stretch = mean([math.hypot(ln.p2.x - ln.p1.x, ln.p2.y - ln.p1.y) / _MM for ln in fronts])
        depth = radius if radius is not None and ok_depth(radius) else None
        w = 2.0 * radius + stretch if radius is not None and stretch is not None else None
        log.info(
            "geometry has a pre-2018 rounded defense area; using its bounding rectangle "
            "(%s deep, %s wide)",
            depth,
            w,
        )
        return depth, (w if w is not None and ok_width(w) else None)

    depth = mean([abs(ln.p2.x - ln.p1.x) / _MM for ln in sides])
    if depth is not None and not ok_depth(depth):
        depth = None
    if depth is None and fronts:
        ds = []
        for ln in fronts:
            goal = lines.get("LeftGoalLine" if ln.p1.x < 0 else "RightGoalLine")
            # Goal line centre as drawn, else where SSL-Vision puts it (a line inside L/2).
            x_goal = abs(goal.p1.x) if goal is not None else half_l * _MM - t_mm
            ds.append((x_goal - abs((ln.p1.x + ln.p2.x) / 2.0) + t_mm / 2.0) / _MM)
        depth = mean(ds)
        if depth is not None and not ok_depth(depth):
            depth = None

    w = mean([math.hypot(ln.p2.x - ln.p1.x, ln.p2.y - ln.p1.y) / _MM for ln in fronts])
    if w is None or not ok_width(w):
        w = mean([2.0 * abs((ln.p1.y + ln.p2.y) / 2.0) / _MM for ln in sides])
    if w is not None and not ok_width(w):
        w = None
    return depth, w


def _field_lines_mm(
    g: FieldGeometry,
) -> list[tuple[str, tuple[float, float], tuple[float, float]]]:
    """The named field lines in mm, placed as SSL-Vision and grSim place them.

    grSim's Division A packet (shared/data/grsim_vision_6s.log) puts the goal lines a full line
    thickness inside L/2 (x = +-5990 for L = 12000, t = 10), the touch lines half a line inside
    W/2 (y = +-4495), the penalty side lines from the goal line to depth (x = -5990 .. -4190) at
    y = +-width/2, and the front lines half a line short of the depth (x = -4195). Matching that
    layout keeps `from_ssl` exact on both our packets and theirs.
    """
    t = _mm(g.line_thickness)
    x_max = _mm(g.half_length) - t
    y_max = _mm(g.half_width) - t / 2.0
    d = _mm(g.penalty_area_depth)
    hw = _mm(g.penalty_area_width) / 2.0
    xl = x_max + t / 2.0
    return [
        ("TopTouchLine", (-xl, y_max), (xl, y_max)),
        ("BottomTouchLine", (-xl, -y_max), (xl, -y_max)),
        ("LeftGoalLine", (-x_max, -y_max), (-x_max, y_max)),
        ("RightGoalLine", (x_max, -y_max), (x_max, y_max)),
        ("HalfwayLine", (0.0, -y_max), (0.0, y_max)),
        ("CenterLine", (-x_max, 0.0), (x_max, 0.0)),
        ("LeftPenaltyStretch", (-x_max + d - t / 2.0, -hw), (-x_max + d - t / 2.0, hw)),
        ("RightPenaltyStretch", (x_max - d + t / 2.0, -hw), (x_max - d + t / 2.0, hw)),
        ("LeftFieldLeftPenaltyStretch", (-x_max, hw), (-x_max + d, hw)),
        ("LeftFieldRightPenaltyStretch", (-x_max, -hw), (-x_max + d, -hw)),
        ("RightFieldLeftPenaltyStretch", (x_max, -hw), (x_max - d, -hw)),
        ("RightFieldRightPenaltyStretch", (x_max, hw), (x_max - d, hw)),
    ]


def _quat_to_matrix(x: float, y: float, z: float, w: float) -> NDArray[np.float64] | None:
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if not math.isfinite(n) or n == 0.0:
        return None
    # Normalize first: grSim sends q = (0.7, 0.7, 0.7, 0.7), which is not unit length.
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def _camera_from_calib(calib: geom_pb.SSL_GeometryCameraCalibration) -> CameraInfo | None:
    """The camera's optical centre in metres, or None (logged) when it cannot be had."""
    derived = ("derived_camera_world_tx", "derived_camera_world_ty", "derived_camera_world_tz")
    if all(calib.HasField(n) for n in derived):
        pos = np.array([getattr(calib, n) for n in derived], dtype=np.float64) / _MM
    else:
        # q and t map field to camera coordinates (x_c = R x_f + t), so the centre is -R^T t.
        rot = _quat_to_matrix(calib.q0, calib.q1, calib.q2, calib.q3)
        if rot is None:
            log.warning(
                "camera %d: zero quaternion and no derived position; skipped", calib.camera_id
            )
            return None
        t = np.array([calib.tx, calib.ty, calib.tz], dtype=np.float64)
        pos = -rot.T @ t / _MM
    if not np.all(np.isfinite(pos)):
        log.warning("camera %d: non-finite position; skipped", calib.camera_id)
        return None
    size = None
    if calib.HasField("pixel_image_width") and calib.HasField("pixel_image_height"):
        size = (calib.pixel_image_width, calib.pixel_image_height)
    return CameraInfo(
        camera_id=calib.camera_id,
        position=(float(pos[0]), float(pos[1]), float(pos[2])),
        focal_length=float(calib.focal_length),
        image_size=size,
    )


def _calib_for_camera(out: geom_pb.SSL_GeometryCameraCalibration, cam: CameraInfo) -> None:
    """Fill `out` for `cam` looking straight down (see FieldGeometry.to_ssl)."""
    cx, cy, cz = (v * _MM for v in cam.position)
    w, h = cam.image_size if cam.image_size is not None else DEFAULT_IMAGE_SIZE_PX
    out.camera_id = cam.camera_id
    out.focal_length = cam.focal_length if cam.focal_length is not None else DEFAULT_FOCAL_LENGTH_PX
    out.principal_point_x = w / 2.0
    out.principal_point_y = h / 2.0
    out.distortion = 0.0
    # 180 degrees about x: camera x = field x, camera y = -field y, optical axis = -field z.
    out.q0, out.q1, out.q2, out.q3 = 1.0, 0.0, 0.0, 0.0
    # t = -R C with R = diag(1, -1, -1).
    out.tx, out.ty, out.tz = -cx, cy, cz
    out.derived_camera_world_tx = cx
    out.derived_camera_world_ty = cy
    out.derived_camera_world_tz = cz
    if cam.image_size is not None:
        out.pixel_image_width, out.pixel_image_height = cam.image_size
