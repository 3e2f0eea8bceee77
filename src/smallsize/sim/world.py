"""The MuJoCo model of a field: carpet, boundary walls, goals, the ball and both teams' robots.

Robots are planar bodies (slide x, slide y, hinge yaw) driven by velocity actuators whose force
limits are the spec's acceleration limits. The ball is a free body; its contact with the carpet
is not left to MuJoCo's soft contacts (which make a sliding ball hop) but handled by
`ball_ground.BallGroundModel`, so the declared ball model is the physics, not a fit to it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from smallsize.geom import FieldGeometry
from smallsize.sim.robot_spec import RobotSpec
from smallsize.sim.truth import BLUE, YELLOW

BALL_RADIUS = 0.0215  # m, golf ball
BALL_MASS = 0.046  # kg
WALL_HEIGHT = 0.2  # m, field boundary wall
# Collision groups (bit masks). A robot has two geoms: a sphere "hull" whose horizontal section
# at its centre is the robot's circle, for robot-robot and robot-wall contacts (analytic and
# cheap; robots move in the plane), and the exact cut-cylinder mesh for the ball only.
# The ball never touches the carpet in MuJoCo (see ball_ground.py).
# MuJoCo's midphase (per-body bounding-volume trees) costs more than it prunes in this scene
# (bodies of one or two geoms, a few walls); without it MuJoCo finds the same contacts in the
# same order (it sorts midphase contacts to match the all-pairs order): only the speed changes.
# No joint has a spring or a damper (the servos are actuators), so MuJoCo's passive springs and
# dampers (and their velocity derivatives in the implicit integrator) are switched off too:
# they only ever added zeros.
_HULL_GROUP = 1
_BALL_GROUP = 2
_WALL_GROUP = 4
_FACE_GROUP = 8
# A hull or the ball that cannot reach a wall within the coming frame moves to its "far" group
# for that frame (Physics decides): the same contacts with robots and faces as before, but
# MuJoCo skips its wall tests (a long wall's bounding sphere covers most of the field, so
# without this every robot was tested against every long wall at every sub-step).
_HULL_FAR_GROUP = 16
_BALL_FAR_GROUP = 32
# (contype, conaffinity) of each geom kind, near a wall (as compiled) and far from them.
HULL_FILTER = (_HULL_GROUP, _HULL_GROUP | _WALL_GROUP)
HULL_FAR_FILTER = (_HULL_FAR_GROUP, _HULL_FAR_GROUP | _HULL_GROUP)
BALL_FILTER = (_BALL_GROUP, _FACE_GROUP | _WALL_GROUP)
BALL_FAR_FILTER = (_BALL_FAR_GROUP, _FACE_GROUP)
FACE_FILTER = (_FACE_GROUP, _BALL_GROUP)
WALL_FILTER = (_WALL_GROUP, _HULL_GROUP | _BALL_GROUP)
# Ball/robot restitution about 0.6 (ER-Force measurement): a damping ratio well under 1.
_BALL_ROBOT_SOLREF = "0.004 0.35"


@dataclass(frozen=True)
class RobotSlot:
    """One robot body in the model: which team and id it is, and its spec."""

    team: int
    robot_id: int
    spec: RobotSpec


def _robot_mesh_vertices(spec: RobotSpec, segments: int = 20) -> str:
    """A cylinder with its front cut flat at center_to_dribbler (convex, so MuJoCo collides it)."""
    cut = math.acos(spec.center_to_dribbler / spec.radius)
    angles = np.linspace(cut, 2 * math.pi - cut, segments)
    pts = [
        (spec.radius * math.cos(a), spec.radius * math.sin(a), z)
        for z in (0.0, spec.height)
        for a in angles
    ]
    return " ".join(f"{x:.5f} {y:.5f} {z:.5f}" for x, y, z in pts)


def _box(name: str, center, half, group: int, rgba: str = "0.9 0.9 0.9 1") -> str:
    cx, cy, cz = center
    hx, hy, hz = half
    return (
        f'<geom name="{name}" type="box" pos="{cx:.4f} {cy:.4f} {cz:.4f}" '
        f'size="{hx:.4f} {hy:.4f} {hz:.4f}" contype="{group}" '
        f'conaffinity="{WALL_FILTER[1]}" '
        f'rgba="{rgba}"/>'
    )


def _goal_geoms(field: FieldGeometry, side: float) -> list[str]:
    """Back wall and two side walls of the goal behind the goal line on the given side (+1/-1)."""
    t = field.goal_wall_thickness
    h = field.goal_height / 2
    x_line = side * field.half_length
    x_back = x_line + side * (field.goal_depth + t / 2)
    name = "pos" if side > 0 else "neg"
    hw = field.goal_width / 2
    geoms = [_box(f"goal_{name}_back", (x_back, 0, h), (t / 2, hw + t, h), _WALL_GROUP)]
    for s, label in ((1, "left"), (-1, "right")):
        geoms.append(
            _box(
                f"goal_{name}_{label}",
                (x_line + side * field.goal_depth / 2, s * (hw + t / 2), h),
                (field.goal_depth / 2, t / 2, h),
                _WALL_GROUP,
            )
        )
    return geoms


def build_mjcf(field: FieldGeometry, slots: list[RobotSlot], timestep: float) -> str:
    """MJCF text of the whole world."""
    wall_x = field.half_length + field.boundary_width_goal_line
    wall_y = field.half_width + field.boundary_width
    t = 0.05
    h = WALL_HEIGHT / 2
    walls = [
        _box("wall_top", (0, wall_y + t / 2, h), (wall_x + t, t / 2, h), _WALL_GROUP),
        _box("wall_bottom", (0, -wall_y - t / 2, h), (wall_x + t, t / 2, h), _WALL_GROUP),
        _box("wall_pos", (wall_x + t / 2, 0, h), (t / 2, wall_y + t, h), _WALL_GROUP),
        _box("wall_neg", (-wall_x - t / 2, 0, h), (t / 2, wall_y + t, h), _WALL_GROUP),
        *_goal_geoms(field, 1.0),
        *_goal_geoms(field, -1.0),
    ]
    specs = sorted({s.spec for s in slots}, key=lambda s: (s.radius, s.center_to_dribbler))
    mesh_name = {spec: f"robot_mesh_{i}" for i, spec in enumerate(specs)}
    meshes = "".join(
        f'<mesh name="{mesh_name[s]}" vertex="{_robot_mesh_vertices(s)}"/>' for s in specs
    )
    bodies = []
    actuators = []
    for i, slot in enumerate(slots):
        spec = slot.spec
        color = "0.95 0.85 0.1 1" if slot.team == YELLOW else "0.1 0.3 0.95 1"
        # Slide joints measure from the body's reference position: keep it at the origin so
        # qpos is the robot's field position.
        bodies.append(
            f'<body name="robot{i}" pos="0 0 0">'
            f'<joint name="r{i}x" type="slide" axis="1 0 0"/>'
            f'<joint name="r{i}y" type="slide" axis="0 1 0"/>'
            f'<joint name="r{i}w" type="hinge" axis="0 0 1"/>'
            f'<geom name="robot{i}" type="mesh" mesh="{mesh_name[spec]}" mass="0" '
            f'contype="{FACE_FILTER[0]}" conaffinity="{FACE_FILTER[1]}" '
            f'friction="0.3 0.005 0.0001" rgba="{color}"/>'
            f'<geom name="hull{i}" type="sphere" size="{spec.radius}" pos="0 0 {spec.height / 2}" '
            f'mass="{spec.mass}" contype="{HULL_FILTER[0]}" conaffinity="{HULL_FILTER[1]}" '
            f'friction="0.3 0.005 0.0001" group="3"/>'
            "</body>"
        )
        # Velocity servos: the force limit is what bounds the acceleration.
        f_lin = spec.mass * max(spec.acc_forward, spec.acc_sideways, spec.brake_forward)
        inertia = 0.5 * spec.mass * spec.radius**2
        tau = inertia * spec.acc_angular
        kv_lin = spec.mass / (2 * timestep) * 0.5
        kv_ang = inertia / (2 * timestep) * 0.5
        for axis, kv, f in (("x", kv_lin, f_lin), ("y", kv_lin, f_lin), ("w", kv_ang, tau)):
            actuators.append(
                f'<velocity name="r{i}{axis}" joint="r{i}{axis}" kv="{kv:.5f}" '
                f'forcerange="{-f:.4f} {f:.4f}" forcelimited="true"/>'
            )
    return f"""
<mujoco model="smallsize_field">
  <option timestep="{timestep:.6f}" gravity="0 0 -9.81" integrator="implicitfast">
    <flag midphase="disable" spring="disable" damper="disable"/>
  </option>
  <size memory="8M"/>
  <asset>{meshes}</asset>
  <default><geom solref="0.004 1" solimp="0.95 0.99 0.001"/></default>
  <worldbody>
    <geom name="carpet" type="plane" size="{wall_x + 0.5:.3f} {wall_y + 1.5:.3f} 0.1"
          contype="0" conaffinity="0" rgba="0.1 0.5 0.15 1"/>
    {"".join(walls)}
    <body name="ball" pos="0 0 {BALL_RADIUS}">
      <freejoint name="ball"/>
      <geom name="ball" type="sphere" size="{BALL_RADIUS}" mass="{BALL_MASS}"
            contype="{BALL_FILTER[0]}" conaffinity="{BALL_FILTER[1]}"
            friction="0.2 0.005 0.0001" solref="{_BALL_ROBOT_SOLREF}" condim="3"
            rgba="1 0.5 0 1"/>
    </body>
    {"".join(bodies)}
  </worldbody>
  <actuator>{"".join(actuators)}</actuator>
</mujoco>
"""


def team_slots(yellow: list[RobotSpec], blue: list[RobotSpec]) -> list[RobotSlot]:
    """Slots in a fixed order (yellow ids 0.., then blue ids 0..), so indices are stable."""
    slots = [RobotSlot(YELLOW, i, s) for i, s in enumerate(yellow)]
    slots += [RobotSlot(BLUE, i, s) for i, s in enumerate(blue)]
    return slots


def compile_world(field: FieldGeometry, slots: list[RobotSlot], timestep: float):
    """(MjModel, MjData) for the field and robots."""
    model = mujoco.MjModel.from_xml_string(build_mjcf(field, slots, timestep))
    return model, mujoco.MjData(model)
