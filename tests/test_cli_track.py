"""`smallsize log track IN -o OUT` on the shared grSim logs, and on bad input."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from smallsize.cli import main
from smallsize.io.logfile import LogReader, LogWriter, MessageType
from smallsize.proto import ssl_gc_common_pb2 as common_pb2
from smallsize.proto.ssl_vision_wrapper_pb2 import SSL_WrapperPacket

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(os.environ.get("SMALLSIZE_DATA", ROOT.parent / "shared" / "data"))
LOGS = [DATA / "grsim_vision_6s.log", DATA / "grsim_vision_6s_noise.log"]


def run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


@pytest.mark.parametrize("log", LOGS, ids=lambda p: p.name)
def test_log_track_writes_tracker_records_with_the_kick(capsys, tmp_path, log):
    out_path = tmp_path / "tracked.log"
    status, out, err = run(capsys, "log", "track", str(log), "-o", str(out_path), "--json")
    assert status == 0, err
    summary = json.loads(out)
    assert summary["vision_packets"] == 1485
    assert summary["robots_tracked"] == 22
    assert [k["robot"] for k in summary["kicks"]] == ["blue 0"]
    assert 1.3 <= summary["kicks"][0]["t_from_start"] <= 1.8
    frames = []
    with LogReader(out_path) as reader:
        for record, msg in reader.messages():
            assert record.type is MessageType.SSL_VISION_TRACKER_2020
            frames.append(msg.tracked_frame)
    assert len(frames) == summary["frames_written"] > 300
    stamps = np.array([f.timestamp for f in frames])
    assert np.all(np.diff(stamps) > 0)
    # every robot in every frame but the first ones (confirmation), none lost > 0.1 s
    last_seen: dict = {}
    for f in frames[3:]:
        ids = {(r.robot_id.team, r.robot_id.id) for r in f.robots}
        for key in ids:
            if key in last_seen:
                assert f.timestamp - last_seen[key] <= 0.1 + 1e-6
            last_seen[key] = f.timestamp
        assert len(ids) == 22
    # the kick is in kicked_ball while its ball moves, with the kicker
    kicked = [f for f in frames if f.HasField("kicked_ball")]
    assert kicked
    kb = kicked[0].kicked_ball
    assert (kb.robot_id.team, kb.robot_id.id) == (common_pb2.BLUE, 0)
    assert kb.start_timestamp - frames[0].timestamp == pytest.approx(1.66, abs=0.2)
    assert kb.vel.x > 2.0


def test_log_track_text_summary_and_copying_the_input(capsys, tmp_path):
    out_path = tmp_path / "both.log"
    status, out, err = run(
        capsys, "log", "track", str(LOGS[0]), "-o", str(out_path), "--with-input"
    )
    assert status == 0 and "tracker frames:" in out and "by blue 0" in out
    with LogReader(out_path) as reader:
        types = [r.type for r in reader]
    assert types.count(MessageType.SSL_VISION_2014) == 1485
    assert types.count(MessageType.SSL_VISION_TRACKER_2020) > 300


def test_log_track_bad_input(capsys, tmp_path):
    missing = tmp_path / "missing.log"
    status, _, err = run(capsys, "log", "track", str(missing), "-o", str(tmp_path / "o.log"))
    assert status == 1 and "missing.log" in err
    status, _, err = run(capsys, "log", "track", str(LOGS[0]), "-o", str(LOGS[0]))
    assert status == 2 and "differ" in err
    # a log that breaks off in the middle of a record, with a bad payload before
    src = tmp_path / "cut.log"
    with LogReader(LOGS[0]) as reader, LogWriter(src) as writer:
        for i, record in enumerate(reader):
            if i == 200:
                writer.write(record.timestamp_ns, MessageType.SSL_VISION_2014, b"\xff\xff\xff")
            writer.write_record(record)
            if i == 600:
                break
    data = src.read_bytes()
    src.write_bytes(data[:-40])
    out_path = tmp_path / "cut.track.log"
    status, out, err = run(capsys, "log", "track", str(src), "-o", str(out_path), "--json")
    assert status == 1
    summary = json.loads(out)
    assert summary["bad_payloads"] == 1 and summary["error"]
    assert summary["frames_written"] > 100  # what came before the damage
    with LogReader(out_path) as reader:
        assert sum(1 for _ in reader) == summary["frames_written"]
    # not a log at all
    junk = tmp_path / "junk.log"
    junk.write_bytes(SSL_WrapperPacket().SerializeToString() + b"not a log")
    status, _, err = run(capsys, "log", "track", str(junk), "-o", str(tmp_path / "j.log"))
    assert status == 1 and err
