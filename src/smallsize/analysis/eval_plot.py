"""`smallsize eval-plot`: a picture like the seed paper's Fig. 5 of a pass situation.

    smallsize eval-plot --scenario corner.toml -o corner.png
    smallsize eval-plot --log match.log --time 12.5 --team blue -o frame.png --kind one_touch

The PNG shows the field (wall to wall), the pass evaluation in grayscale (black 0, white the
maximum, values under 0.5 % of the maximum not drawn, so the carpet shows through), our robots
(blue), theirs (yellow), the ball (orange), and a red line from each supporter to the point it
chose (a red ring there). What is drawn is the evaluation each supporter sees (its own reach
and the discount around the others), the best over the supporters at every point; `--kind`
restricts the pass kinds (default: every kind; `one_touch` is the field of Fig. 5).

A scenario file is TOML (or JSON with the same keys), coordinates team-normalized (m, our goal
at -x, we attack +x; headings in degrees):

    field = "division_a"            # a FieldGeometry preset
    supporters = [3, 4]             # our robot ids placed by the evaluation
    kind = "any"                    # optional: kind or alias (see pass_fields.KIND_ALIASES)
    passer = 2                      # optional: our robot taking the pass (default: nearest)
    [ball]
    pos = [1.0, 0.5]
    [[ours]]
    id = 2
    pos = [0.9, 0.5]
    heading = 0.0
    [[theirs]]
    id = 0
    pos = [5.8, 0.0]

No plotting library is needed: the image is drawn with numpy and written as PNG with zlib.
"""

from __future__ import annotations

import argparse
import json
import math
import struct
import sys
import tomllib
import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from smallsize.evaluation.pass_fields import KINDS, field_grid, kind_indices
from smallsize.evaluation.supporters import SupportChoice, SupportParams, SupportPlanner
from smallsize.geom import FieldGeometry
from smallsize.world.state import BallState, RobotState, WorldState

__all__ = ["Scenario", "load_scenario", "main", "read_png", "render", "write_png"]

CARPET = (22, 96, 38)
LINES = (200, 200, 200)
OURS = (40, 90, 255)
THEIRS = (250, 215, 0)
BALL = (255, 140, 0)
CHOICE = (230, 20, 20)
MIN_SHARE = 0.005  # values under 0.5 % of the maximum are not drawn (Fig. 5)


class ScenarioError(ValueError):
    """A scenario file that cannot be used (file, what is wrong)."""


@dataclass(frozen=True)
class Scenario:
    world: WorldState
    supporters: tuple[int, ...]
    kind: str | None = None
    passer: int | None = None


# ----- PNG --------------------------------------------------------------------------------------


def write_png(path: str | Path, rgb: np.ndarray) -> None:
    """Write an (h, w, 3) uint8 image as an 8-bit RGB PNG."""
    img = np.ascontiguousarray(rgb, dtype=np.uint8)
    if img.ndim != 3 or img.shape[2] != 3:
        raise ValueError("write_png takes an (h, w, 3) image")
    h, w, _ = img.shape
    raw = np.zeros((h, 1 + 3 * w), np.uint8)  # filter byte 0 (none) per row
    raw[:, 1:] = img.reshape(h, 3 * w)

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (
            struct.pack(">I", len(data))
            + kind
            + data
            + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
        )

    header = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)
    data = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
    data += chunk(b"IDAT", zlib.compress(raw.tobytes(), 6)) + chunk(b"IEND", b"")
    Path(path).write_bytes(data)


def read_png(path: str | Path) -> np.ndarray:
    """Read back an 8-bit RGB PNG as written by `write_png` (filter 0 rows only; for tests)."""
    data = Path(path).read_bytes()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG file")
    pos, idat = 8, b""
    w = h = 0
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos : pos + 4])
        kind = data[pos + 4 : pos + 8]
        body = data[pos + 8 : pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, color = struct.unpack(">IIBB", body[:10])
            if depth != 8 or color != 2:
                raise ValueError(f"{path}: only 8-bit RGB PNGs are read here")
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(h, 1 + 3 * w)
    if np.any(raw[:, 0] != 0):
        raise ValueError(f"{path}: filtered rows are not supported by this reader")
    return raw[:, 1:].reshape(h, w, 3).copy()


# ----- drawing ----------------------------------------------------------------------------------


class _Canvas:
    """Field coordinates (m, +y up) onto pixels (row 0 at the top)."""

    def __init__(self, field: FieldGeometry, scale: float) -> None:
        wall = field.wall_rect
        self.x0, self.y1 = wall.x_min, wall.y_max
        self.scale = float(scale)
        self.w = int(math.ceil((wall.x_max - wall.x_min) * scale))
        self.h = int(math.ceil((wall.y_max - wall.y_min) * scale))
        self.img = np.empty((self.h, self.w, 3), np.uint8)
        self.img[:] = CARPET
        cols = (np.arange(self.w) + 0.5) / scale + self.x0
        rows = self.y1 - (np.arange(self.h) + 0.5) / scale
        self.px_x, self.px_y = np.meshgrid(cols, rows)

    def to_px(self, x: float, y: float) -> tuple[float, float]:
        return (x - self.x0) * self.scale, (self.y1 - y) * self.scale

    def disc(self, center, radius: float, color, ring: float | None = None) -> None:
        cx, cy = self.to_px(float(center[0]), float(center[1]))
        r = radius * self.scale
        i0, i1 = max(int(cy - r - 1), 0), min(int(cy + r + 2), self.h)
        j0, j1 = max(int(cx - r - 1), 0), min(int(cx + r + 2), self.w)
        if i0 >= i1 or j0 >= j1:
            return
        yy, xx = np.mgrid[i0:i1, j0:j1]
        d = np.hypot(xx + 0.5 - cx, yy + 0.5 - cy)
        mask = d <= r if ring is None else (d <= r) & (d >= r - ring)
        self.img[i0:i1, j0:j1][mask] = color

    def line(self, a, b, color, width: float = 1.5) -> None:
        ax, ay = self.to_px(float(a[0]), float(a[1]))
        bx, by = self.to_px(float(b[0]), float(b[1]))
        n = max(2, int(math.hypot(bx - ax, by - ay) * 2) + 1)
        t = np.linspace(0.0, 1.0, n)
        xs, ys = ax + t * (bx - ax), ay + t * (by - ay)
        half = width / 2.0
        for dx in np.arange(-half, half + 1e-9, 0.5):
            for dy in np.arange(-half, half + 1e-9, 0.5):
                jj = np.clip((xs + dx).astype(int), 0, self.w - 1)
                ii = np.clip((ys + dy).astype(int), 0, self.h - 1)
                self.img[ii, jj] = color

    def rect(self, x0, y0, x1, y1, color) -> None:
        for a, b in (
            ((x0, y0), (x1, y0)),
            ((x1, y0), (x1, y1)),
            ((x1, y1), (x0, y1)),
            ((x0, y1), (x0, y0)),
        ):
            self.line(a, b, color, 1.0)

    def circle(self, center, radius: float, color) -> None:
        ang = np.linspace(0, 2 * math.pi, 97)
        pts = [(center[0] + radius * math.cos(a), center[1] + radius * math.sin(a)) for a in ang]
        for a, b in zip(pts[:-1], pts[1:], strict=True):
            self.line(a, b, color, 1.0)


def _field_lines(cv: _Canvas, f: FieldGeometry) -> None:
    hl, hw = f.half_length, f.half_width
    cv.rect(-hl, -hw, hl, hw, LINES)
    cv.line((0.0, -hw), (0.0, hw), LINES, 1.0)
    cv.circle((0.0, 0.0), f.center_circle_radius, LINES)
    for ours in (True, False):
        a = f.defense_area(ours)
        cv.rect(a.x_min, a.y_min, a.x_max, a.y_max, LINES)
        g = f.goal_rect(ours)
        cv.rect(g.x_min, g.y_min, g.x_max, g.y_max, (235, 235, 235))


def _grayscale(cv: _Canvas, f: FieldGeometry, values: np.ndarray, resolution: float) -> None:
    """Draw grid values (ny, nx) in grayscale over the carpet (black 0, white the maximum)."""
    vmax = float(np.max(values)) if values.size else 0.0
    if not vmax > 0.0:
        return
    ny, nx = values.shape
    ix = np.floor((cv.px_x + f.half_length) / (f.field_length / nx)).astype(int)
    iy = np.floor((cv.px_y + f.half_width) / (f.field_width / ny)).astype(int)
    inside = (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny)
    v = np.zeros(ix.shape)
    v[inside] = values[iy[inside], ix[inside]]
    drawn = inside & (v >= MIN_SHARE * vmax)
    gray = np.round(255.0 * np.clip(v / vmax, 0.0, 1.0)).astype(np.uint8)
    cv.img[drawn] = gray[drawn][:, None]


def render(
    world: WorldState,
    supporters: Sequence[int],
    kind: str | None = None,
    passer: int | None = None,
    scale: float = 50.0,
    params: SupportParams | None = None,
) -> tuple[np.ndarray, dict[int, SupportChoice], np.ndarray]:
    """(image (h, w, 3) uint8, the supporters' choices, the drawn values on the grid)."""
    f = world.field
    planner = SupportPlanner(params)
    sup = tuple(int(s) for s in supporters)
    choices = planner.plan(world, sup, kinds=kind, passer_id=passer) if sup else {}
    grid = field_grid(f, planner.params.field.resolution)
    if planner.last_views:
        values = np.max(np.stack(list(planner.last_views.values())), axis=0)
    else:
        # No supporters: the receiver-independent field itself.
        from smallsize.evaluation.pass_fields import world_pass_field

        pf = world_pass_field(world, (), passer, grid.points, planner.params.field)
        values = pf.score[:, list(kind_indices(kind))].max(axis=1)
    values = values[: len(grid.points)].reshape(grid.shape)
    cv = _Canvas(f, scale)
    _grayscale(cv, f, values, planner.params.field.resolution)
    _field_lines(cv, f)
    r = f.max_robot_radius
    for robot in world.theirs:
        cv.disc(robot.pos, r, THEIRS)
    for robot in world.ours:
        cv.disc(robot.pos, r, OURS)
        tip = robot.pos + r * np.array([math.cos(robot.heading), math.sin(robot.heading)])
        cv.line(robot.pos, tip, (255, 255, 255), 1.0)
    cv.disc(np.asarray(world.ball.pos)[:2], max(f.ball_radius, 1.5 / scale), BALL)
    for rid, choice in choices.items():
        robot = world.our_robot(rid)
        if robot is None or choice.score <= 0.0:
            continue
        cv.line(robot.pos, choice.point, CHOICE, 2.0)
        cv.disc(choice.point, 0.12, CHOICE, ring=2.0)
    return cv.img, choices, values


# ----- input: scenario files and logs -----------------------------------------------------------


def _vec(value, what: str, path: str, n: int = 2) -> np.ndarray:
    try:
        arr = np.asarray(value, float).reshape(-1)
    except (TypeError, ValueError):
        raise ScenarioError(f"{path}: {what} must be a list of {n} numbers") from None
    if arr.size != n or not np.all(np.isfinite(arr)):
        raise ScenarioError(f"{path}: {what} must be a list of {n} finite numbers, got {value!r}")
    return arr


def _robots(items, team: str, path: str) -> tuple[RobotState, ...]:
    if not isinstance(items, list):
        raise ScenarioError(f"{path}: [[{team}]] must be a list of tables")
    out, seen = [], set()
    for k, item in enumerate(items):
        if not isinstance(item, dict) or "id" not in item or "pos" not in item:
            raise ScenarioError(f"{path}: {team}[{k}] needs an id and a pos")
        rid = item["id"]
        if not isinstance(rid, int) or rid < 0 or rid in seen:
            raise ScenarioError(f"{path}: {team}[{k}].id must be a new non-negative integer")
        seen.add(rid)
        heading = math.radians(float(item.get("heading", 0.0)))
        vel = _vec(item.get("vel", (0.0, 0.0)), f"{team}[{k}].vel", path)
        out.append(RobotState(rid, _vec(item["pos"], f"{team}[{k}].pos", path), heading, vel, 0.0))
    return tuple(out)


def load_scenario(path: str | Path) -> Scenario:
    """Read a scenario file (TOML, or JSON by its .json suffix); ScenarioError when unusable."""
    p = Path(path)
    name = str(p)
    try:
        text = p.read_text()
    except OSError as e:
        raise ScenarioError(f"{name}: cannot read ({e.strerror})") from None
    try:
        data = json.loads(text) if p.suffix.lower() == ".json" else tomllib.loads(text)
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as e:
        raise ScenarioError(f"{name}: {e}") from None
    presets = FieldGeometry.presets()
    fname = data.get("field", "division_a")
    if fname not in presets:
        raise ScenarioError(f"{name}: unknown field {fname!r}; choose from {sorted(presets)}")
    f = presets[fname]
    ball = data.get("ball")
    if not isinstance(ball, dict) or "pos" not in ball:
        raise ScenarioError(f"{name}: needs a [ball] table with pos")
    bpos = _vec(ball["pos"], "ball.pos", name)
    bvel = _vec(ball.get("vel", (0.0, 0.0)), "ball.vel", name)
    ours = _robots(data.get("ours", []), "ours", name)
    theirs = _robots(data.get("theirs", []), "theirs", name)
    sup = data.get("supporters", [])
    ids = {r.robot_id for r in ours}
    if not isinstance(sup, list) or any(s not in ids for s in sup):
        raise ScenarioError(f"{name}: supporters must list ids of our robots ({sorted(ids)})")
    kind = data.get("kind")
    if kind is not None:
        try:
            kind_indices(kind)
        except ValueError as e:
            raise ScenarioError(f"{name}: {e}") from None
    passer = data.get("passer")
    if passer is not None and passer not in ids:
        raise ScenarioError(f"{name}: passer {passer!r} is not one of our robots")
    world = WorldState(
        t=0.0,
        field=f,
        ball=BallState(np.array([bpos[0], bpos[1], f.ball_radius]), np.array([*bvel, 0.0])),
        ours=ours,
        theirs=theirs,
    )
    return Scenario(world, tuple(int(s) for s in sup), kind, passer)


def world_from_log(path: str | Path, t_rel: float, our_color: int) -> WorldState:
    """The tracked world `t_rel` seconds after the first vision frame of a log."""
    from smallsize.io.logfile import LogReader, MessageType, PayloadDecodeError
    from smallsize.perception.perception import Perception
    from smallsize.proto import ssl_gc_referee_message_pb2, ssl_vision_wrapper_pb2

    per = Perception(our_color)
    t_first = None
    with LogReader(path) as reader:
        for record in reader.records():
            if record.type not in (
                MessageType.SSL_VISION_2014,
                MessageType.SSL_VISION_2010,
                MessageType.SSL_REFBOX_2013,
            ):
                continue
            try:
                msg = record.decode()
            except PayloadDecodeError:
                continue
            if isinstance(msg, ssl_gc_referee_message_pb2.Referee):
                per.update_referee(msg)
                continue
            if not isinstance(msg, ssl_vision_wrapper_pb2.SSL_WrapperPacket):
                continue
            if msg.HasField("detection"):
                tc = msg.detection.t_capture
                if t_first is None:
                    t_first = tc
                if tc - t_first > t_rel:
                    break
            per.process(msg, recv_time=record.timestamp_ns / 1e9)
    if t_first is None:
        raise ValueError(f"{path}: no vision frames in this log")
    return per.world_at_capture()


def _default_supporters(world: WorldState, passer: int | None) -> tuple[int, ...]:
    """Our robots except the one nearest our goal (the keeper) and the passer."""
    if not world.ours:
        return ()
    goal = world.field.our_goal_center
    keeper = min(world.ours, key=lambda r: float(np.hypot(*(r.pos - goal)))).robot_id
    ball = np.asarray(world.ball.pos)[:2]
    if passer is None:
        passer = min(world.ours, key=lambda r: float(np.hypot(*(r.pos - ball)))).robot_id
    return tuple(r.robot_id for r in world.ours if r.robot_id not in (keeper, passer))


# ----- command line -----------------------------------------------------------------------------


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="smallsize eval-plot",
        description="Render the pass evaluation of a situation as a PNG (seed paper, Fig. 5).",
    )
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--scenario", help="scenario file (TOML or JSON)")
    src.add_argument("--log", help="SSL log file (vision packets)")
    ap.add_argument("--time", type=float, default=0.0, help="s after the log's first frame")
    ap.add_argument("--team", choices=("blue", "yellow"), default="blue", help="our colour (log)")
    ap.add_argument(
        "--supporters",
        help="comma-separated robot ids (default: scenario's, or "
        "all of ours but the keeper and the passer)",
    )
    ap.add_argument("--kind", help=f"pass kind or alias: {', '.join(KINDS)}, any, flat, chip")
    ap.add_argument("--passer", type=int, help="our robot that passes (default: nearest)")
    ap.add_argument("--scale", type=float, default=50.0, help="pixels per metre (default 50)")
    ap.add_argument("-o", "--output", default="eval.png", help="PNG to write (default eval.png)")
    return ap


def main(argv: Sequence[str] | None = None) -> int:
    ap = build_parser()
    try:
        args = ap.parse_args(list(argv) if argv is not None else None)
    except SystemExit as e:  # --help, or a usage error argparse has already printed
        return int(e.code) if isinstance(e.code, int) else 2
    try:
        if args.scenario:
            sc = load_scenario(args.scenario)
            world, supporters, kind, passer = sc.world, sc.supporters, sc.kind, sc.passer
        else:
            from smallsize.perception.detections import BLUE, YELLOW

            color = BLUE if args.team == "blue" else YELLOW
            world = world_from_log(args.log, args.time, color)
            supporters, kind, passer = (), None, None
        if args.kind is not None:
            kind_indices(args.kind)
            kind = args.kind
        if args.passer is not None:
            passer = args.passer
        if args.supporters:
            supporters = tuple(int(s) for s in args.supporters.split(",") if s.strip())
        elif not supporters:
            supporters = _default_supporters(world, passer)
        if not args.scale > 0:
            raise ValueError("--scale must be > 0")
        img, choices, values = render(world, supporters, kind, passer, args.scale)
        write_png(args.output, img)
    except (ScenarioError, ValueError, OSError) as e:
        print(f"smallsize eval-plot: {e}", file=sys.stderr)
        return 1
    summary = {
        "output": str(args.output),
        "size": [int(img.shape[1]), int(img.shape[0])],
        "max": float(values.max()) if values.size else 0.0,
        "supporters": {
            str(rid): {
                "point": [round(float(v), 3) for v in c.point],
                "score": round(c.score, 5),
                "kind": c.kind,
            }
            for rid, c in choices.items()
        },
    }
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
