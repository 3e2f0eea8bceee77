"""Protocol throughput: SSL_WrapperPacket decoding and log record reading, on one core.

    python bench/protocol.py [--seconds S] [--data DIR]
    smallsize bench protocol

Target: decode_packets_per_s >= 50,000 (four cameras at 75 Hz are 300 packets/s, so this
leaves the control loop more than 99 % of a core).
"""

from __future__ import annotations

import argparse
import platform
from pathlib import Path
from typing import Any

import _common
from google.protobuf import __version__ as protobuf_version
from google.protobuf.internal import api_implementation

from smallsize.io.logfile import LogReader, MessageType
from smallsize.proto.ssl_vision_wrapper_pb2 import SSL_WrapperPacket

LOGS = ("grsim_vision_6s.log", "grsim_vision_6s_noise.log")
TARGET_DECODE_PER_S = 50_000


def main(argv: list[str]) -> dict[str, Any]:
    parser = argparse.ArgumentParser(prog="bench/protocol.py", description=__doc__)
    parser.add_argument("--seconds", type=float, default=2.0, help="per measurement")
    parser.add_argument("--data", type=Path, help="directory with the logs")
    args = parser.parse_args(argv)
    data = args.data or _common.data_dir()
    paths = [data / name for name in LOGS]

    payloads: list[bytes] = []
    records_per_log: dict[str, int] = {}
    for path in paths:
        with LogReader(path) as log:
            records = [r for r in log if r.type is MessageType.SSL_VISION_2014]
        records_per_log[path.name] = len(records)
        payloads.extend(r.payload for r in records)

    parse = SSL_WrapperPacket.FromString

    def decode_all() -> int:
        for p in payloads:
            parse(p)
        return len(payloads)

    def decode_and_touch_all() -> int:
        # upb builds Python objects for sub-messages lazily, so FromString alone does not
        # pay for them; this is what perception pays to read every detection
        total = 0.0
        for p in payloads:
            det = parse(p).detection
            for r in det.robots_blue:
                total += r.x + r.y + r.orientation
            for r in det.robots_yellow:
                total += r.x + r.y + r.orientation
            for b in det.balls:
                total += b.x + b.y
        return len(payloads)

    def read_all() -> int:
        n = 0
        for path in paths:
            with LogReader(path) as log:
                for _ in log:
                    n += 1
        return n

    with _common.one_core() as cpu:
        decode_rate, decoded, decode_s = _common.rate(decode_all, args.seconds)
        touch_rate, _, _ = _common.rate(decode_and_touch_all, args.seconds)
        read_rate, read, read_s = _common.rate(read_all, args.seconds)

    return {
        "bench": "protocol",
        "decode_packets_per_s": round(decode_rate),
        "decode_target_per_s": TARGET_DECODE_PER_S,
        "decode_meets_target": decode_rate >= TARGET_DECODE_PER_S,
        "decode_and_read_fields_packets_per_s": round(touch_rate),
        "log_records_per_s": round(read_rate),
        "packets": len(payloads),
        "packets_per_log": records_per_log,
        "payload_bytes_mean": round(sum(map(len, payloads)) / max(len(payloads), 1), 1),
        "decoded_total": decoded,
        "read_total": read,
        "decode_s": round(decode_s, 3),
        "read_s": round(read_s, 3),
        "protobuf_backend": api_implementation.Type(),
        "protobuf_version": protobuf_version,
        "python": platform.python_version(),
        "cpu": cpu,
    }


if __name__ == "__main__":
    _common.run(main)
