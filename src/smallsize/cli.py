"""The `smallsize` command.

smallsize log info FILE [--json]
smallsize log dump FILE [--type vision|referee|tracker] [--limit N]
smallsize log track IN -o OUT [--color blue|yellow] [--with-input] [--json]
smallsize bench NAME [--json-out PATH] [bench args...]
smallsize bench --list
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import sys
from collections import Counter
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

from google.protobuf.json_format import MessageToDict
from google.protobuf.message import Message

import smallsize
from smallsize.io import debug_records
from smallsize.io.logfile import LogFormatError, LogReader, MessageType, PayloadDecodeError
from smallsize.proto import (
    ssl_gc_referee_message_pb2,
    ssl_vision_geometry_pb2,
    ssl_vision_wrapper_pb2,
    ssl_vision_wrapper_tracked_pb2,
)

__all__ = ["main"]

# `log dump --type` names -> record types (UNKNOWN records are matched by what they decode to)
_DUMP_TYPES: dict[str, frozenset[MessageType]] = {
    "vision": frozenset({MessageType.SSL_VISION_2010, MessageType.SSL_VISION_2014}),
    "referee": frozenset({MessageType.SSL_REFBOX_2013}),
    "tracker": frozenset({MessageType.SSL_VISION_TRACKER_2020}),
}
_DUMP_CLASSES: dict[str, type[Message]] = {
    "vision": ssl_vision_wrapper_pb2.SSL_WrapperPacket,
    "referee": ssl_gc_referee_message_pb2.Referee,
    "tracker": ssl_vision_wrapper_tracked_pb2.TrackerWrapperPacket,
}


# -- log info --------------------------------------------------------------------------------


@dataclass
class _LogSummary:
    """What `log info` accumulates in one streaming pass (mutable on purpose: a tally)."""

    path: str
    compressed: bool = False
    indexed: bool = False
    records: int = 0
    by_type: Counter[str] = field(default_factory=Counter)
    first_ns: int | None = None
    last_ns: int | None = None
    detection_frames: int = 0
    cameras: set[int] = field(default_factory=set)
    robot_ids: dict[str, set[int]] = field(default_factory=lambda: {"blue": set(), "yellow": set()})
    robots_max_per_frame: dict[str, int] = field(default_factory=lambda: {"blue": 0, "yellow": 0})
    balls_max_per_frame: int = 0
    geometry_packets: int = 0
    # distinct geometry payloads, oldest first: grSim and SSL-Vision send one camera's
    # calibration per packet, so the field needs all of them to know every camera
    geometries: dict[bytes, ssl_vision_geometry_pb2.SSL_GeometryData] = field(default_factory=dict)
    referee_messages: int = 0
    referee_last: dict[str, str] | None = None
    tracker_packets: int = 0
    bad_payloads: list[str] = field(default_factory=list)
    error: str | None = None

    def add_wrapper(self, msg: ssl_vision_wrapper_pb2.SSL_WrapperPacket) -> None:
        if msg.HasField("detection"):
            det = msg.detection
            self.detection_frames += 1
            self.cameras.add(det.camera_id)
            for colour, robots in (("blue", det.robots_blue), ("yellow", det.robots_yellow)):
                ids = {r.robot_id for r in robots if r.HasField("robot_id")}
                self.robot_ids[colour] |= ids
                self.robots_max_per_frame[colour] = max(self.robots_max_per_frame[colour], len(ids))
            self.balls_max_per_frame = max(self.balls_max_per_frame, len(det.balls))
        if msg.HasField("geometry"):
            self.geometry_packets += 1
            key = msg.geometry.SerializeToString(deterministic=True)
            self.geometries.pop(key, None)  # re-insert: the latest field must come last
            self.geometries[key] = msg.geometry

    def add_referee(self, msg: ssl_gc_referee_message_pb2.Referee) -> None:
        self.referee_messages += 1
        self.referee_last = {
            "stage": msg.Stage.Name(msg.stage),
            "command": msg.Command.Name(msg.command),
        }

    def to_dict(self) -> dict[str, Any]:
        duration = None
        if self.first_ns is not None and self.last_ns is not None:
            duration = (self.last_ns - self.first_ns) / 1e9
        geometry, geometry_error = _describe_geometry(list(self.geometries.values()))
        return {
            "file": self.path,
            "compressed": self.compressed,
            "indexed": self.indexed,
            "records": self.records,
            "records_by_type": dict(self.by_type),
            "first_timestamp_ns": self.first_ns,
            "last_timestamp_ns": self.last_ns,
            "duration_s": duration,
            "detection_frames": self.detection_frames,
            "cameras": sorted(self.cameras),
            "robots": {
                colour: {
                    "count": len(ids),
                    "ids": sorted(ids),
                    "max_per_frame": self.robots_max_per_frame[colour],
                }
                for colour, ids in self.robot_ids.items()
            },
            "balls_max_per_frame": self.balls_max_per_frame,
            "geometry_packets": self.geometry_packets,
            "geometry": geometry,
            "geometry_error": geometry_error,
            "referee_messages": self.referee_messages,
            "referee_last": self.referee_last,
            "tracker_packets": self.tracker_packets,
            "bad_payloads": len(self.bad_payloads),
            "error": self.error,
        }


def _describe_geometry(
    msgs: list[ssl_vision_geometry_pb2.SSL_GeometryData],
) -> tuple[dict[str, Any] | None, str | None]:
    """(summary, None), or (None, why) when the log's geometry is unusable."""
    if not msgs:
        return None, None
    # The geometry layer owns the interpretation (mm -> m, penalty area from the lines, ...).
    from smallsize.geom import FieldGeometry

    try:
        merged = FieldGeometry.from_ssl(msgs[0])
        for msg in msgs[1:]:
            merged = merged.merge(FieldGeometry.from_ssl(msg))
    except ValueError as e:
        return None, str(e)
    return merged.describe(), None


def _summarize(reader: LogReader, summary: _LogSummary) -> None:
    """Fill summary from the log; stops (leaving the error to the caller) at damage."""
    wrapper_cls = ssl_vision_wrapper_pb2.SSL_WrapperPacket
    referee_cls = ssl_gc_referee_message_pb2.Referee
    for record in reader.records():
        summary.records += 1
        summary.by_type[record.type.name] += 1
        if summary.first_ns is None:
            summary.first_ns = record.timestamp_ns
        summary.last_ns = record.timestamp_ns
        if record.type is MessageType.BLANK:
            continue
        try:
            msg = record.decode()
        except PayloadDecodeError as e:
            summary.bad_payloads.append(str(e))
            continue
        if isinstance(msg, wrapper_cls):
            summary.add_wrapper(msg)
        elif isinstance(msg, referee_cls):
            summary.add_referee(msg)
        else:
            summary.tracker_packets += 1


def _print_summary(d: dict[str, Any], out: TextIO) -> None:
    w = out.write
    w(f"file:              {d['file']}")
    flags = [f for f, on in (("gzip", d["compressed"]), ("indexed", d["indexed"])) if on]
    w(f" ({', '.join(flags)})\n" if flags else "\n")
    w(f"records:           {d['records']}\n")
    for name, n in sorted(d["records_by_type"].items()):
        w(f"  {name:<24} {n}\n")
    if d["duration_s"] is not None:
        w(f"duration:          {d['duration_s']:.3f} s\n")
    w(f"detection frames:  {d['detection_frames']}\n")
    w(f"cameras:           {', '.join(map(str, d['cameras'])) or '-'}\n")
    for colour, r in d["robots"].items():
        ids = ", ".join(map(str, r["ids"])) or "-"
        per_frame = r["max_per_frame"]
        w(f"robots {colour + ':':<11} {r['count']} (max {per_frame} per frame; ids {ids})\n")
    w(f"balls per frame:   max {d['balls_max_per_frame']}\n")
    w(f"geometry packets:  {d['geometry_packets']}\n")
    if d["geometry"] is not None:
        w("geometry (SI: m, m/s^2):\n")
        _print_tree(d["geometry"], out, indent=2)
    if d["geometry_error"]:
        w(f"geometry:          unusable: {d['geometry_error']}\n")
    w(f"referee messages:  {d['referee_messages']}")
    if d["referee_last"]:
        w(f" (last: {d['referee_last']['stage']}, {d['referee_last']['command']})")
    w("\n")
    w(f"tracker packets:   {d['tracker_packets']}\n")
    if d["bad_payloads"]:
        w(f"bad payloads:      {d['bad_payloads']}\n")


def _print_tree(value: Any, out: TextIO, indent: int) -> None:
    pad = " " * indent
    if isinstance(value, dict):
        for key, item in value.items():
            if isinstance(item, dict) or (isinstance(item, list) and item and _nested(item)):
                out.write(f"{pad}{key}:\n")
                _print_tree(item, out, indent + 2)
            else:
                out.write(f"{pad}{key}: {_scalar(item)}\n")
    elif isinstance(value, list):
        for item in value:
            if _nested([item]):
                out.write(f"{pad}-\n")
                _print_tree(item, out, indent + 2)
            else:
                out.write(f"{pad}- {_scalar(item)}\n")
    else:
        out.write(f"{pad}{_scalar(value)}\n")


def _nested(items: list[Any]) -> bool:
    return any(isinstance(i, dict | list) for i in items)


def _scalar(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, list):
        return "[" + ", ".join(_scalar(v) for v in value) + "]"
    return str(value)


def _cmd_log_info(args: argparse.Namespace) -> int:
    summary = _LogSummary(path=args.file)
    status = 0
    try:
        with LogReader(args.file) as reader:
            summary.compressed = reader.compressed
            summary.indexed = reader.index() is not None
            try:
                _summarize(reader, summary)
            except LogFormatError as e:
                summary.error = str(e)  # keep what was read before the damage
    except LogFormatError as e:  # unreadable from the start: nothing to summarize
        print(f"smallsize: {e}", file=sys.stderr)
        return 1
    d = summary.to_dict()
    if args.json:
        print(json.dumps(d))
    else:
        _print_summary(d, sys.stdout)
    sys.stdout.flush()
    if summary.bad_payloads:
        n = len(summary.bad_payloads)
        first = summary.bad_payloads[0]
        print(f"smallsize: {args.file}: {n} bad payload(s); first: {first}", file=sys.stderr)
        status = 1
    if summary.error:
        print(f"smallsize: {summary.error}", file=sys.stderr)
        status = 1
    return status


# -- log dump --------------------------------------------------------------------------------


def _dump_lines(reader: LogReader, kind: str | None, limit: int | None) -> Iterator[str]:
    types = _DUMP_TYPES.get(kind) if kind else None
    cls = _DUMP_CLASSES.get(kind) if kind else None
    emitted = 0
    if limit is not None and limit <= 0:
        return
    for record in reader.records():
        if record.type is MessageType.BLANK:
            # Blank records carry smallsize's debug annotations (or nothing at all).
            note = debug_records.decode(record.payload) if kind in (None, "debug") else None
            if note is not None:
                yield json.dumps({"timestamp_ns": record.timestamp_ns, "type": "DEBUG",
                                  "offset": record.offset, "message": note},
                                 separators=(",", ":"))
                emitted += 1
                if limit is not None and emitted >= limit:
                    return
            continue
        if kind == "debug":
            continue
        if (
            types is not None
            and record.type not in types
            and record.type is not MessageType.UNKNOWN
        ):
            continue
        try:
            msg = record.decode()
        except PayloadDecodeError as e:
            print(f"smallsize: {reader.name}: {e}", file=sys.stderr)
            reader.bad_payloads += 1
            continue
        if cls is not None and not isinstance(msg, cls):
            continue  # an UNKNOWN record that turned out to be another stream
        obj = {
            "timestamp_ns": record.timestamp_ns,
            "type": record.type.name,
            "offset": record.offset,
            "message": MessageToDict(msg, preserving_proto_field_name=True),
        }
        yield json.dumps(obj, separators=(",", ":"))
        emitted += 1
        if limit is not None and emitted >= limit:
            return  # before reading further: a damaged record past the limit is not our business


def _cmd_log_dump(args: argparse.Namespace) -> int:
    try:
        with LogReader(args.file) as reader:
            write = sys.stdout.write
            try:
                for line in _dump_lines(reader, args.type, args.limit):
                    write(line)
                    write("\n")
            except LogFormatError as e:
                sys.stdout.flush()
                print(f"smallsize: {e}", file=sys.stderr)
                return 1
            return 1 if reader.bad_payloads else 0
    except LogFormatError as e:
        print(f"smallsize: {e}", file=sys.stderr)
        return 1


# -- log track -------------------------------------------------------------------------------


def _cmd_log_track(args: argparse.Namespace) -> int:
    # perception is imported here: `log info` and `log dump` need none of it
    from smallsize.perception import BLUE, YELLOW
    from smallsize.perception.logtrack import track_log

    if os.path.abspath(args.file) == os.path.abspath(args.output):
        print("smallsize: log track: OUT must differ from IN", file=sys.stderr)
        return 2
    try:
        summary = track_log(
            args.file,
            args.output,
            our_color=BLUE if args.color == "blue" else YELLOW,
            include_input=args.with_input,
        )
    except LogFormatError as e:
        print(f"smallsize: {e}", file=sys.stderr)
        return 1
    except OSError as e:
        print(f"smallsize: log track: {e}", file=sys.stderr)
        return 1
    d = summary.to_dict()
    if args.json:
        print(json.dumps(d))
    else:
        w = sys.stdout.write
        w(f"tracked:           {d['input']} -> {d['output']}\n")
        w(f"vision packets:    {d['vision_packets']} of {d['records']} records\n")
        w(f"tracker frames:    {d['frames_written']} (type 5 records)\n")
        w(f"robots tracked:    {d['robots_tracked']}\n")
        w(f"kicks:             {len(d['kicks'])}\n")
        for k in d["kicks"]:
            kind = "chip" if k["chip"] else "flat"
            w(
                f"  t={k['t_from_start']:.3f} s  {kind}  by {k['robot'] or '?'}  "
                f"{k['speed']:.2f} m/s  dir {k['direction']:.3f} rad\n"
            )
        skipped = {
            k: v
            for k, v in d["counters"].items()
            if k not in ("packets", "detection_frames", "geometry_updates")
        }
        if skipped:
            w(f"counters:          {skipped}\n")
    sys.stdout.flush()
    if summary.error:
        print(f"smallsize: {summary.error}", file=sys.stderr)
    return 1 if summary.error or summary.bad_payloads else 0


# -- bench -----------------------------------------------------------------------------------


def _bench_dirs() -> list[Path]:
    """Where bench/ may be: under the current directory, or beside the source tree."""
    candidates = [Path.cwd() / "bench", Path(smallsize.__file__).resolve().parents[2] / "bench"]
    seen: list[Path] = []
    for c in candidates:
        if c.is_dir() and c.resolve() not in seen:
            seen.append(c.resolve())
    return seen


def _bench_names(directory: Path) -> list[str]:
    # files starting with "_" are helpers, not benchmarks
    return sorted(p.stem for p in directory.glob("*.py") if not p.name.startswith("_"))


def _find_bench(name: str) -> Path | None:
    for d in _bench_dirs():
        path = d / f"{name}.py"
        if path.is_file() and not name.startswith("_"):
            return path
    return None


def _run_bench(path: Path, argv: list[str]) -> dict[str, Any]:
    spec = importlib.util.spec_from_file_location(f"smallsize_bench_{path.stem}", path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot load {path}")
    module = importlib.util.module_from_spec(spec)
    # bench modules import their helpers (bench/_*.py) as top-level modules, as they do when
    # run as `python bench/NAME.py`
    sys.path.insert(0, str(path.parent))
    try:
        spec.loader.exec_module(module)
        result = module.main(argv)
    finally:
        sys.path.remove(str(path.parent))
    if not isinstance(result, dict):
        raise TypeError(f"{path.name}: main() returned {type(result).__name__}, not a dict")
    return result


def _cmd_bench(args: argparse.Namespace, extra: list[str]) -> int:
    dirs = _bench_dirs()
    if args.list:
        if not dirs:
            print("smallsize: no bench/ directory found", file=sys.stderr)
            return 1
        for name in _bench_names(dirs[0]):
            print(name)
        return 0
    if not args.name:
        print("smallsize bench: give a benchmark NAME or --list", file=sys.stderr)
        return 2
    path = _find_bench(args.name)
    if path is None:
        where = ", ".join(map(str, dirs)) or "nowhere (no bench/ directory found)"
        known = ", ".join(_bench_names(dirs[0])) if dirs else ""
        print(f"smallsize: no benchmark {args.name!r} in {where}; known: {known}", file=sys.stderr)
        return 1
    result = _run_bench(path, extra)
    text = json.dumps(result)
    print(text)
    if args.json_out:
        Path(args.json_out).write_text(text + "\n")
    return 0


# -- match ---------------------------------------------------------------------------------


def _add_match_parser(commands) -> None:
    match = commands.add_parser(
        "match", help="play a full match in the embedded simulator",
        description="smallsize (blue) against a baseline opponent or itself, headless.")
    match.add_argument("--opponent", default="wall", choices=["naive", "wall", "smallsize"])
    match.add_argument("--division", default="B", choices=["A", "B"])
    match.add_argument("--robots", type=int, metavar="N", help="robots per team (6 B / 11 A)")
    match.add_argument("--half", type=float, default=300.0, metavar="S",
                       help="playing time per half in simulated seconds (default 300)")
    match.add_argument("--seed", type=int, default=0)
    match.add_argument("--realism", default="realistic", choices=["perfect", "realistic"])
    match.add_argument("--placement", default="team", choices=["team", "auto"],
                       help="who places the ball: the teams, or the referee (teleport)")
    match.add_argument("--log", metavar="PATH",
                       help="SSL log file to write (default out/match-<seed>.log.gz)")
    match.add_argument("--no-log", action="store_true", help="write no log file")
    match.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    match.add_argument("--quiet", action="store_true", help="no progress bar")
    match.add_argument("--opponent-process", default="auto", choices=["auto", "on", "off"],
                       help="run a scripted opponent in its own process (auto: where a second "
                            "core is free; the match is the same either way)")


def _cmd_match(args: argparse.Namespace) -> int:
    from smallsize.analysis.record import format_summary
    from smallsize.sim.match import MatchConfig, run_match

    log_path = None
    if not args.no_log:
        log_path = Path(args.log or f"out/match-{args.seed}.log.gz")
        log_path.parent.mkdir(parents=True, exist_ok=True)
    config = MatchConfig(division=args.division, team_size=args.robots, half_s=args.half,
                         opponent=args.opponent, seed=args.seed, realism=args.realism,
                         log_path=log_path, placement=args.placement,
                         opponent_process={"auto": None, "on": True, "off": False}[
                             args.opponent_process])

    def progress(fraction: float, stage: str, score: dict) -> None:
        bar = "#" * int(30 * fraction)
        text = "  ".join(f"{k} {v}" for k, v in score.items())
        print(f"\r[{bar:<30}] {100 * fraction:5.1f} %  {stage:<24} {text}", end="",
              file=sys.stderr, flush=True)

    result = run_match(config, None if args.quiet else progress)
    if not args.quiet:
        print(file=sys.stderr)
    if args.json:
        print(json.dumps(result.summary))
    else:
        print(format_summary(result.summary))
        print(f"simulated {result.sim_seconds:.0f} s in {result.wall_seconds:.0f} s wall")
    if log_path is not None:
        print(f"log: {log_path}", file=sys.stderr if args.json else sys.stdout)
    return 0


# -- entry point -----------------------------------------------------------------------------


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="smallsize", description="RoboCup SSL team controller tools."
    )
    parser.add_argument("--version", action="version", version=f"smallsize {smallsize.__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    log = commands.add_parser("log", help="inspect SSL log files (.log, .log.gz)")
    log_commands = log.add_subparsers(dest="log_command", metavar="LOG_COMMAND", required=True)
    info = log_commands.add_parser(
        "info", help="record counts, duration, cameras, robots, geometry of a log"
    )
    info.add_argument("file", metavar="FILE")
    info.add_argument("--json", action="store_true", help="print one JSON object")
    dump = log_commands.add_parser("dump", help="print each message as one JSON line")
    dump.add_argument("file", metavar="FILE")
    dump.add_argument("--type", choices=sorted([*_DUMP_TYPES, "debug"]),
                      help="only this stream (debug: the team's annotations)")
    dump.add_argument("--limit", type=int, metavar="N", help="stop after N messages")
    track = log_commands.add_parser(
        "track",
        help="run the tracker over a log and write its output as tracker records",
        description="Track every vision packet of IN and write one TrackerWrapperPacket "
        "record (type 5) per vision frame into OUT, with KickedBall for detected kicks.",
    )
    track.add_argument("file", metavar="IN")
    track.add_argument("-o", "--output", required=True, metavar="OUT", help="new log file")
    track.add_argument(
        "--color", choices=("blue", "yellow"), default="blue", help="our team (default blue)"
    )
    track.add_argument("--with-input", action="store_true", help="copy IN's records into OUT too")
    track.add_argument("--json", action="store_true", help="print the summary as one JSON object")

    bench = commands.add_parser(
        "bench",
        help="run a benchmark from bench/ and print its JSON",
        description="Run bench/NAME.py; arguments after NAME that smallsize does not know "
        "are passed to the benchmark.",
    )
    bench.add_argument("name", nargs="?", metavar="NAME")
    bench.add_argument("--list", action="store_true", help="list the benchmarks")
    bench.add_argument("--json-out", metavar="PATH", help="also write the JSON to PATH")
    _add_match_parser(commands)
    # These two parse their own arguments (the rest of the command line).
    commands.add_parser("eval-plot", help="render the pass evaluation of a situation as a PNG",
                        add_help=False)
    commands.add_parser("calibrate", help="fit the one-touch aiming model (calibrate one-touch)",
                        add_help=False)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = _parser()
    try:
        args, extra = parser.parse_known_args(list(sys.argv[1:] if argv is None else argv))
        if args.command == "eval-plot":
            from smallsize.analysis.eval_plot import main as eval_plot_main

            return eval_plot_main(extra)
        if args.command == "calibrate":
            from smallsize.sim.calibrate import main as calibrate_main

            return calibrate_main(extra)
        if extra and args.command != "bench":
            parser.error(f"unrecognized arguments: {' '.join(extra)}")
    except SystemExit as e:  # argparse exits on --help and usage errors; report as a status
        return e.code if isinstance(e.code, int) else 2
    try:
        if args.command == "match":
            return _cmd_match(args)
        if args.command == "log":
            if args.log_command == "info":
                return _cmd_log_info(args)
            if args.log_command == "track":
                return _cmd_log_track(args)
            return _cmd_log_dump(args)
        return _cmd_bench(args, extra)
    except BrokenPipeError:
        # the reader went away (`smallsize log dump x.log | head`): not an error
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
