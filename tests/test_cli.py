"""The `smallsize` command on the shared grSim logs: log info, log dump, bench."""

from __future__ import annotations

import gzip
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from smallsize.cli import main
from smallsize.io.logfile import LogWriter, MessageType
from smallsize.proto.ssl_vision_wrapper_pb2 import SSL_WrapperPacket

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(os.environ.get("SMALLSIZE_DATA", ROOT.parent / "shared" / "data"))
LOG = DATA / "grsim_vision_6s.log"
NOISE_LOG = DATA / "grsim_vision_6s_noise.log"


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


@pytest.mark.parametrize("log", [LOG, NOISE_LOG], ids=lambda p: p.name)
def test_log_info_json(capsys: pytest.CaptureFixture[str], log: Path) -> None:
    status, out, err = run(capsys, "log", "info", str(log), "--json")
    assert status == 0 and err == ""
    info = json.loads(out)
    assert info["records_by_type"] == {"SSL_VISION_2014": 1485}
    assert info["detection_frames"] == 1485
    assert info["cameras"] == [0, 1, 2, 3]
    for colour in ("blue", "yellow"):
        assert info["robots"][colour]["count"] == 11
        assert info["robots"][colour]["ids"] == list(range(11))
        assert 1 <= info["robots"][colour]["max_per_frame"] <= 11
    assert 5.9 < info["duration_s"] < 6.1
    assert info["geometry_packets"] == 52
    geometry = info["geometry"]
    assert (geometry["field"]["length"], geometry["field"]["width"]) == (12.0, 9.0)  # m
    assert geometry["ball_model"] == {"acc_slide": -14.0, "acc_roll": -0.7, "k_switch": 0.7}
    assert geometry["cameras"]["count"] == 4  # one calibration per packet, all merged
    assert info["error"] is None and info["bad_payloads"] == 0


def test_log_info_text(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(capsys, "log", "info", str(LOG))
    assert status == 0
    assert "SSL_VISION_2014          1485" in out
    assert "cameras:           0, 1, 2, 3" in out
    assert "robots blue:       11" in out and "robots yellow:     11" in out
    assert "length: 12" in out and "acc_slide: -14" in out


def test_log_info_on_a_damaged_log_prints_what_it_read_then_fails(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    cut = tmp_path / "grsim.log"
    cut.write_bytes(LOG.read_bytes()[:123_456])
    status, out, err = run(capsys, "log", "info", str(cut), "--json")
    assert status == 1
    info = json.loads(out)
    assert 0 < info["records"] < 1485 and info["cameras"] == [0, 1, 2, 3]
    assert "truncated record at byte" in err and str(cut) in err
    assert info["error"] in err


def test_log_info_on_a_non_log(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    bad = tmp_path / "notes.txt"
    bad.write_text("hello")
    status, out, err = run(capsys, "log", "info", str(bad))
    assert status == 1 and out == "" and "not an SSL log file" in err


def test_log_info_on_a_gzip_log(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    gz = tmp_path / "copy.log.gz"
    gz.write_bytes(gzip.compress(LOG.read_bytes()))
    status, out, _ = run(capsys, "log", "info", str(gz), "--json")
    info = json.loads(out)
    assert status == 0 and info["compressed"] and info["detection_frames"] == 1485


def test_log_dump_lines(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, err = run(capsys, "log", "dump", str(LOG), "--type", "vision", "--limit", "3")
    assert status == 0 and err == ""
    lines = [json.loads(line) for line in out.splitlines()]
    assert len(lines) == 3
    first = lines[0]
    assert first["type"] == "SSL_VISION_2014" and first["offset"] == 16
    assert isinstance(first["timestamp_ns"], int)
    assert set(first["message"]["detection"]) >= {"frame_number", "camera_id", "t_capture", "balls"}
    assert lines[1]["offset"] > lines[0]["offset"]


def test_log_dump_filters_by_stream(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(capsys, "log", "dump", str(LOG), "--type", "referee")
    assert status == 0 and out == ""  # the grSim logs carry vision only


def test_log_dump_every_message(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(capsys, "log", "dump", str(LOG))
    assert status == 0 and len(out.splitlines()) == 1485


def test_log_dump_reports_bad_payloads_and_continues(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    path = tmp_path / "mixed.log"
    good = SSL_WrapperPacket()
    good.detection.frame_number, good.detection.t_capture = 1, 0.0
    good.detection.t_sent, good.detection.camera_id = 0.0, 2
    with LogWriter(path) as out:
        out.write(1, MessageType.SSL_VISION_2014, b"\xff\xff")
        out.write(2, MessageType.SSL_VISION_2014, good)
    status, out, err = run(capsys, "log", "dump", str(path))
    assert status == 1
    assert json.loads(out)["message"]["detection"]["camera_id"] == 2
    assert "record at byte 16" in err


def test_bench_list_and_unknown(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(capsys, "bench", "--list")
    assert status == 0 and "protocol" in out.split()
    assert not any(name.startswith("_") for name in out.split())
    status, _, err = run(capsys, "bench", "no_such_bench")
    assert status == 1 and "no benchmark 'no_such_bench'" in err


def test_bench_runs_a_module_and_prints_its_json(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    bench = tmp_path / "bench"
    bench.mkdir()
    (bench / "_helper.py").write_text("SCALE = 2\n")
    (bench / "tiny.py").write_text(
        "import _helper\n\ndef main(argv):\n    return {'argv': argv, 'x': _helper.SCALE}\n"
    )
    monkeypatch.chdir(tmp_path)  # bench/ under the current directory comes first
    out_file = tmp_path / "result.json"
    status, out, _ = run(capsys, "bench", "tiny", "--json-out", str(out_file), "--fast")
    assert status == 0
    assert json.loads(out) == {"argv": ["--fast"], "x": 2}
    assert json.loads(out_file.read_text()) == {"argv": ["--fast"], "x": 2}


def test_usage_errors_return_a_status(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([]) == 2
    assert main(["log", "info"]) == 2
    assert main(["log", "info", str(LOG), "--bogus"]) == 2
    capsys.readouterr()


def test_installed_command_log_info(tmp_path: Path) -> None:
    exe = shutil.which("smallsize")
    cmd = [exe] if exe else [sys.executable, "-m", "smallsize.cli"]
    result = subprocess.run(
        [*cmd, "log", "info", str(LOG), "--json"], capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["cameras"] == [0, 1, 2, 3]
