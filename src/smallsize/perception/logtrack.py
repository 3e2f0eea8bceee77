"""Run the tracker over a recorded log and write its output as tracker records.

`smallsize log track IN -o OUT` uses this: every vision packet of IN goes through Perception, and
each completed vision frame becomes one TrackerWrapperPacket record (type 5,
MESSAGE_SSL_VISION_TRACKER_2020) in OUT, stamped with the receive time of the packet that
completed it, with `kicked_ball` set while a detected kick's ball is moving. Referee records set
the side (not needed for the tracker's vision-frame output, but kept for the world state).
"""

from __future__ import annotations

import os
from collections import Counter
from dataclasses import dataclass, field
from typing import Any

from smallsize.io.logfile import (
    LogFormatError,
    LogReader,
    LogWriter,
    MessageType,
    PayloadDecodeError,
)
from smallsize.perception.detections import BLUE
from smallsize.perception.perception import Perception
from smallsize.proto import ssl_gc_referee_message_pb2, ssl_vision_wrapper_pb2

_VISION = frozenset({MessageType.SSL_VISION_2014, MessageType.SSL_VISION_2010})


@dataclass
class TrackSummary:
    """What `track_log` did (a tally, filled while it runs)."""

    input: str
    output: str
    records: int = 0
    vision_packets: int = 0
    referee_messages: int = 0
    frames_written: int = 0
    bad_payloads: int = 0
    error: str | None = None
    kicks: list[dict[str, Any]] = field(default_factory=list)
    counters: Counter[str] = field(default_factory=Counter)
    robots: dict[str, int] = field(default_factory=dict)  # "blue 3" -> frames tracked
    first_timestamp: float | None = None  # capture time of the first frame written

    def to_dict(self) -> dict[str, Any]:
        return {
            "input": self.input,
            "output": self.output,
            "records": self.records,
            "vision_packets": self.vision_packets,
            "referee_messages": self.referee_messages,
            "frames_written": self.frames_written,
            "bad_payloads": self.bad_payloads,
            "error": self.error,
            "robots_tracked": len(self.robots),
            "kicks": self.kicks,
            "counters": dict(self.counters),
        }


def track_log(
    src: str | os.PathLike[str],
    dst: str | os.PathLike[str],
    our_color: int = BLUE,
    include_input: bool = False,
    perception: Perception | None = None,
) -> TrackSummary:
    """Track `src`, write tracker records to `dst` (and the input records too if asked).

    Raises LogFormatError when `src` cannot be opened at all; damage later in the file ends the
    run with what was read so far (`error` says where).
    """
    per = perception or Perception(our_color)
    summary = TrackSummary(os.fspath(src), os.fspath(dst))
    wrapper_cls = ssl_vision_wrapper_pb2.SSL_WrapperPacket
    referee_cls = ssl_gc_referee_message_pb2.Referee
    with LogReader(src) as reader, LogWriter(dst) as writer:
        last_ts = 0
        try:
            for record in reader.records():
                summary.records += 1
                last_ts = record.timestamp_ns
                if include_input:
                    writer.write_record(record)
                if record.type is MessageType.BLANK:
                    continue
                if record.type not in _VISION and record.type not in (
                    MessageType.SSL_REFBOX_2013,
                    MessageType.UNKNOWN,
                ):
                    continue
                try:
                    msg = record.decode()
                except PayloadDecodeError:
                    summary.bad_payloads += 1
                    continue
                if isinstance(msg, referee_cls):
                    summary.referee_messages += 1
                    per.update_referee(msg)
                    continue
                if not isinstance(msg, wrapper_cls):
                    continue
                summary.vision_packets += 1
                if per.process(msg, recv_time=record.timestamp_ns / 1e9):
                    _write(per, writer, record.timestamp_ns, summary)
        except LogFormatError as e:
            summary.error = str(e)
        if per.flush():
            _write(per, writer, last_ts, summary)
    summary.counters = Counter(per.counters)
    summary.kicks = [
        {
            "t": round(k.t, 4),
            "t_from_start": round(k.t - (summary.first_timestamp or k.t), 4),
            "robot": None if k.robot is None else _robot_name(*k.robot),
            "speed": round(k.speed, 3),
            "direction": round(k.direction, 4),
            "chip": k.chip,
            "touchdown": None
            if k.touchdown is None
            else [round(float(v), 3) for v in k.touchdown[1]],
        }
        for k in per.kicks
    ]
    return summary


def _write(per: Perception, writer: LogWriter, ts: int, summary: TrackSummary) -> None:
    pkt = per.tracker_packet()
    writer.write(ts, MessageType.SSL_VISION_TRACKER_2020, pkt)
    summary.frames_written += 1
    if summary.first_timestamp is None:
        summary.first_timestamp = pkt.tracked_frame.timestamp
    for r in pkt.tracked_frame.robots:
        name = _robot_name(1 if r.robot_id.team == 1 else 2, r.robot_id.id)
        summary.robots[name] = summary.robots.get(name, 0) + 1


def _robot_name(team: int, rid: int) -> str:
    return f"{'yellow' if team == 1 else 'blue'} {rid}"
