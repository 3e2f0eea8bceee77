"""SSL log files: the shared grSim logs read completely, logs round-trip, damage is reported."""

from __future__ import annotations

import gzip
import shutil
import zlib
from pathlib import Path

import numpy as np
import pytest

from smallsize.io.logfile import (
    HEADER_SIZE,
    MAX_PAYLOAD_SIZE,
    LogFormatError,
    LogReader,
    LogRecord,
    LogWriter,
    MessageType,
    PayloadDecodeError,
)
from smallsize.proto import (
    ssl_gc_referee_message_pb2,
    ssl_vision_wrapper_pb2,
    ssl_vision_wrapper_tracked_pb2,
)

WrapperPacket = ssl_vision_wrapper_pb2.SSL_WrapperPacket
Referee = ssl_gc_referee_message_pb2.Referee
TrackerWrapperPacket = ssl_vision_wrapper_tracked_pb2.TrackerWrapperPacket


def read_all(path: Path) -> list[LogRecord]:
    with LogReader(path) as log:
        return list(log)


def read_until_error(path: Path) -> tuple[list[LogRecord], LogFormatError]:
    """The records a damaged log yields, and the error it then raises."""
    good: list[LogRecord] = []
    with LogReader(path) as log, pytest.raises(LogFormatError) as info:
        for record in log:
            good.append(record)
    return good, info.value


def wrapper(frame_number: int = 1, camera_id: int = 0) -> WrapperPacket:
    msg = WrapperPacket()
    det = msg.detection
    det.frame_number, det.t_capture, det.t_sent, det.camera_id = frame_number, 1.5, 1.6, camera_id
    ball = det.balls.add(confidence=0.9, x=10.0, y=-20.0, pixel_x=1.0, pixel_y=2.0)
    ball.z = 0.0
    return msg


def referee() -> Referee:
    msg = Referee(
        packet_timestamp=1_700_000_000_000_000,
        stage=Referee.NORMAL_FIRST_HALF,
        command=Referee.STOP,
        command_counter=3,
        command_timestamp=1_700_000_000_000_000,
    )
    for team in (msg.yellow, msg.blue):
        team.name, team.score, team.red_cards, team.yellow_cards, team.timeouts = "x", 0, 0, 0, 4
        team.timeout_time = 300_000_000
        team.goalkeeper = 0
    assert msg.IsInitialized()
    return msg


def tracker() -> TrackerWrapperPacket:
    msg = TrackerWrapperPacket(uuid="9b2c", source_name="test")
    assert msg.IsInitialized()
    return msg


# -- the shared grSim logs ---------------------------------------------------------------------


def test_shared_log_decodes_completely(shared_log: Path) -> None:
    cameras: set[int] = set()
    robots: dict[str, set[int]] = {"blue": set(), "yellow": set()}
    geometry = None
    with LogReader(shared_log) as log:
        assert not log.compressed and log.index() is None
        pairs = list(log.messages())
    assert len(pairs) == 1485
    for record, msg in pairs:
        assert record.type is MessageType.SSL_VISION_2014
        assert isinstance(msg, WrapperPacket)
        cameras.add(msg.detection.camera_id)
        robots["blue"] |= {r.robot_id for r in msg.detection.robots_blue}
        robots["yellow"] |= {r.robot_id for r in msg.detection.robots_yellow}
        if msg.HasField("geometry"):
            geometry = msg.geometry
    assert cameras == {0, 1, 2, 3}
    assert robots == {"blue": set(range(11)), "yellow": set(range(11))}
    assert geometry is not None
    assert (geometry.field.field_length, geometry.field.field_width) == (12000, 9000)
    two_phase = geometry.models.straight_two_phase
    assert (two_phase.acc_slide, two_phase.acc_roll, two_phase.k_switch) == (-14, -0.7, 0.7)
    timestamps = [r.timestamp_ns for r, _ in pairs]
    assert 5.9 < (timestamps[-1] - timestamps[0]) / 1e9 < 6.1
    # records tile the file exactly: each offset is where the previous record ended
    offsets = [r.offset for r, _ in pairs]
    ends = [r.offset + r.size for r, _ in pairs]
    assert offsets[0] == HEADER_SIZE and offsets[1:] == ends[:-1]
    assert ends[-1] == shared_log.stat().st_size


def test_each_iteration_starts_again_and_streams(clean_log: Path) -> None:
    with LogReader(clean_log) as log:
        first, second = iter(log), iter(log)
        a = next(first)
        assert next(second) == a  # independent file handles, interleaved
        assert next(first).offset > a.offset
        assert sum(1 for _ in log) == 1485


def test_close_stops_running_iterations(clean_log: Path) -> None:
    log = LogReader(clean_log)
    it = iter(log)
    next(it)
    log.close()
    assert list(it) == []
    with pytest.raises(ValueError, match="closed"):
        iter(log)


# -- round trips -------------------------------------------------------------------------------


def copy_log(src: Path, dst: Path, index: bool) -> list[int]:
    with LogReader(src) as log, LogWriter(dst, index=index) as out:
        return [out.write_record(r) for r in log]


@pytest.mark.parametrize("name", ["copy.log", "copy.log.gz"])
@pytest.mark.parametrize("index", [False, True])
def test_round_trip_of_a_shared_log(
    clean_log: Path, tmp_path: Path, name: str, index: bool
) -> None:
    dst = tmp_path / name
    written_offsets = copy_log(clean_log, dst, index)
    original, copied = read_all(clean_log), read_all(dst)
    assert copied == original  # timestamp, type, payload and offset of every record
    assert written_offsets == [r.offset for r in original]
    with LogReader(dst) as log:
        assert log.compressed == name.endswith(".gz")
        # an index is for seeking, which a gzip stream cannot do
        expected_index = tuple(written_offsets) if index and not log.compressed else None
        assert log.index() == expected_index
        if index:
            *records, trailer = log.records(include_index=True)
            assert records == original
            assert trailer.type is MessageType.INDEX_2021 and trailer.timestamp_ns == 0
    raw = gzip.decompress(dst.read_bytes()) if name.endswith(".gz") else dst.read_bytes()
    if not index:
        assert raw == clean_log.read_bytes()  # byte for byte
    else:
        assert raw.startswith(clean_log.read_bytes()) and raw.endswith(b"INDEXED")


def test_index_trailer_layout(tmp_path: Path) -> None:
    path = tmp_path / "small.log"
    with LogWriter(path, index=True) as out:
        a = out.write(1_000, MessageType.SSL_VISION_2014, wrapper(1))
        b = out.write(2_000, MessageType.SSL_REFBOX_2013, referee())
    data = path.read_bytes()
    # ssl-go-tools: offsets, then int64 seek-back = whole index record length, then INDEXED
    seek_back = int.from_bytes(data[-15:-7], "big")
    assert data[-7:] == b"INDEXED"
    assert seek_back == 16 + 2 * 8 + 15
    start = len(data) - seek_back
    assert int.from_bytes(data[start : start + 8], "big") == 0  # timestamp 0
    assert int.from_bytes(data[start + 8 : start + 12], "big") == 6
    assert [
        int.from_bytes(data[start + 16 + 8 * i : start + 24 + 8 * i], "big") for i in (0, 1)
    ] == [
        a,
        b,
    ]
    with LogReader(path) as log:
        assert log.index() == (a, b)


def test_records_from_an_index_offset(tmp_path: Path, clean_log: Path) -> None:
    dst = tmp_path / "indexed.log"
    copy_log(clean_log, dst, index=True)
    original = read_all(clean_log)
    with LogReader(dst) as log:
        offsets = log.index()
        assert offsets is not None and len(offsets) == 1485
        assert list(log.records_from(offsets[1000])) == original[1000:]
    gz = tmp_path / "indexed.log.gz"
    copy_log(clean_log, gz, index=True)
    with LogReader(gz) as log:  # gzip: same records, reached by decompressing up to there
        assert list(log.records_from(offsets[1400])) == original[1400:]


def test_messages_of_every_type_round_trip(tmp_path: Path) -> None:
    path = tmp_path / "mixed.log.gz"
    sent = [
        (10, MessageType.SSL_VISION_2014, wrapper(7, camera_id=2)),
        (20, MessageType.SSL_REFBOX_2013, referee()),
        (30, MessageType.SSL_VISION_TRACKER_2020, tracker()),
        (40, MessageType.BLANK, b""),
        (50, MessageType.UNKNOWN, referee()),
        (60, MessageType.UNKNOWN, wrapper(8)),
        (70, MessageType.UNKNOWN, tracker()),
    ]
    with LogWriter(path) as out:
        for ts, kind, msg in sent:
            out.write(ts, kind, msg)
    with LogReader(path) as log:
        records = list(log)
        got = list(log.messages())
        referees = list(log.messages(types=[MessageType.SSL_REFBOX_2013]))
    assert [(r.timestamp_ns, r.type) for r in records] == [(t, k) for t, k, _ in sent]
    assert [(r.timestamp_ns, m) for r, m in got] == [(t, m) for t, _, m in sent if m != b""]
    assert [m for _, m in referees] == [referee()]
    with pytest.raises(PayloadDecodeError, match="BLANK"):
        records[3].decode()


def test_legacy_vision_keeps_detection_and_drops_the_2010_geometry() -> None:
    msg = wrapper(5)
    # 2010 geometry: field 1 was line_width etc.; today's schema would misread it
    msg.geometry.field.field_length = 10
    msg.geometry.field.field_width, msg.geometry.field.goal_width = 20, 30
    msg.geometry.field.goal_depth, msg.geometry.field.boundary_width = 40, 50
    record = LogRecord(0, MessageType.SSL_VISION_2010, msg.SerializeToString(), HEADER_SIZE)
    decoded = record.decode()
    assert decoded.detection == msg.detection
    assert not decoded.HasField("geometry")


def test_misnamed_gzip_is_detected_by_its_magic(tmp_path: Path, clean_log: Path) -> None:
    path = tmp_path / "actually_gzip.log"
    path.write_bytes(gzip.compress(clean_log.read_bytes()))
    with LogReader(path) as log:
        assert log.compressed
        assert list(log) == read_all(clean_log)


def test_writer_refuses_what_would_make_a_bad_log(tmp_path: Path) -> None:
    out = LogWriter(tmp_path / "w.log")
    with pytest.raises(ValueError, match="index"):
        out.write(0, MessageType.INDEX_2021, b"")
    with pytest.raises(ValueError):
        out.write(0, 9, b"")
    with pytest.raises(ValueError, match="int64"):
        out.write(2**63, MessageType.SSL_VISION_2014, b"")
    out.close()
    with pytest.raises(ValueError, match="closed"):
        out.write(0, MessageType.SSL_VISION_2014, b"")


# -- damaged logs --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "where",
    ["header+3", "header+15", "payload+1", "payload-1", "boundary"],
)
@pytest.mark.parametrize("record_index", [0, 700, 1484])
def test_truncated_log_yields_the_good_records_then_names_the_offset(
    tmp_path: Path, clean_log: Path, where: str, record_index: int
) -> None:
    original = read_all(clean_log)
    cut_record = original[record_index]
    cut = {
        "header+3": cut_record.offset + 3,
        "header+15": cut_record.offset + 15,
        "payload+1": cut_record.offset + 16 + 1,
        "payload-1": cut_record.offset + cut_record.size - 1,
        "boundary": cut_record.offset,
    }[where]
    path = tmp_path / "grsim.log"
    path.write_bytes(clean_log.read_bytes()[:cut])
    if where == "boundary":  # a cut between records is indistinguishable from a shorter log
        assert read_all(path) == original[:record_index]
        return
    good, err = read_until_error(path)
    assert good == original[:record_index]
    assert err.offset == cut_record.offset
    assert str(path) in str(err) and f"truncated record at byte {cut_record.offset}" in str(err)
    if where.startswith("payload"):
        found = cut - cut_record.offset - 16
        assert f"expected {len(cut_record.payload)} payload bytes, found {found}" in str(err)


@pytest.mark.parametrize("fraction", [0.1, 0.5, 0.97])
def test_truncated_gzip_log_yields_every_decompressible_record(
    tmp_path: Path, clean_log: Path, fraction: float
) -> None:
    original = read_all(clean_log)
    compressed = gzip.compress(clean_log.read_bytes())
    path = tmp_path / "cut.log.gz"
    path.write_bytes(compressed[: int(len(compressed) * fraction)])
    good, err = read_until_error(path)
    # exactly the records whose bytes made it through the decompressor survive
    available = len(zlib.decompressobj(wbits=31).decompress(path.read_bytes()))
    complete = [r for r in original if r.offset + r.size <= available]
    assert good == complete
    assert err.offset == original[len(good)].offset
    assert f"truncated record at byte {err.offset}" in str(err)


def test_random_bytes_after_the_header_are_corrupt(tmp_path: Path) -> None:
    rng = np.random.default_rng(7)
    path = tmp_path / "garbage.log"
    path.write_bytes(b"SSL_LOG_FILE\x00\x00\x00\x01" + rng.bytes(4096))
    good, err = read_until_error(path)
    assert good == [] and err.offset == HEADER_SIZE
    assert "corrupt record at byte 16" in str(err)


def test_garbage_after_good_records(tmp_path: Path, clean_log: Path) -> None:
    original = read_all(clean_log)[:100]
    end = original[-1].offset + original[-1].size
    rng = np.random.default_rng(11)
    path = tmp_path / "tail.log"
    path.write_bytes(clean_log.read_bytes()[:end] + rng.bytes(1000))
    good, err = read_until_error(path)
    assert good == original and err.offset == end


@pytest.mark.parametrize(
    ("type_id", "size", "message"),
    [
        (7, 4, "unknown type 7"),
        (-1, 4, "unknown type -1"),
        (4, -5, "implausible payload size -5"),
        (4, MAX_PAYLOAD_SIZE + 1, f"implausible payload size {MAX_PAYLOAD_SIZE + 1}"),
    ],
)
def test_implausible_record_headers(tmp_path: Path, type_id: int, size: int, message: str) -> None:
    path = tmp_path / "bad.log"
    with LogWriter(path) as out:
        first = out.write(5, MessageType.SSL_VISION_2014, wrapper())
    header = (6).to_bytes(8, "big") + type_id.to_bytes(4, "big", signed=True)
    header += size.to_bytes(4, "big", signed=True)
    with open(path, "ab") as f:
        f.write(header + b"\x00" * 64)
    good, err = read_until_error(path)
    assert [r.offset for r in good] == [first]
    second = first + good[0].size
    assert err.offset == second and f"corrupt record at byte {second}: {message}" in str(err)


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"", "not an SSL log file"),
        (b"SSL_LOG", "not an SSL log file"),
        (b"NOT_A_LOG___\x00\x00\x00\x01", "not an SSL log file"),
        (b"SSL_LOG_FILE\x00\x00", "truncated header"),
        (b"SSL_LOG_FILE\x00\x00\x00\x02", "unsupported log format version 2"),
        (b"SSL_LOG_FILE\x00\x00\x00\x00", "unsupported log format version 0"),
    ],
)
def test_bad_headers(tmp_path: Path, content: bytes, message: str) -> None:
    path = tmp_path / "head.log"
    path.write_bytes(content)
    with pytest.raises(LogFormatError, match=message) as info:
        LogReader(path)
    assert str(path) in str(info.value)
    gz = tmp_path / "head.log.gz"
    gz.write_bytes(gzip.compress(content))
    with pytest.raises(LogFormatError, match=message):
        LogReader(gz)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(LogFormatError, match="cannot open"):
        LogReader(tmp_path / "nope.log")


def test_bad_payload_is_named_by_offset(tmp_path: Path) -> None:
    path = tmp_path / "payload.log"
    with LogWriter(path) as out:
        out.write(1, MessageType.SSL_VISION_2014, wrapper(1))
        bad = out.write(2, MessageType.SSL_VISION_2014, b"\xff\xff\xff")
        partial = out.write(
            3, MessageType.SSL_REFBOX_2013, Referee(command_counter=1).SerializePartialToString()
        )
        out.write(4, MessageType.SSL_VISION_2014, wrapper(2))
    with LogReader(path) as log:
        records = list(log)
        with pytest.raises(PayloadDecodeError, match=f"byte {bad}.*SSL_WrapperPacket"):
            records[1].decode()
        with pytest.raises(PayloadDecodeError, match="missing required fields"):
            records[2].decode()
        got = []
        with pytest.raises(LogFormatError, match=f"payload.log: record at byte {bad}"):
            for pair in log.messages():
                got.append(pair)
        assert len(got) == 1
        kept = list(log.messages(skip_bad_payloads=True))
        assert [m.detection.frame_number for _, m in kept] == [1, 2]
        assert log.bad_payloads == 2
    assert partial > bad


def test_unknown_payload_that_is_nothing_known(tmp_path: Path) -> None:
    record = LogRecord(0, MessageType.UNKNOWN, b"\x08\x96\x01", HEADER_SIZE)  # field 1 = 150
    with pytest.raises(PayloadDecodeError, match="UNKNOWN"):
        record.decode()


def test_damaged_index_is_ignored_not_trusted(tmp_path: Path, clean_log: Path) -> None:
    path = tmp_path / "idx.log"
    copy_log(clean_log, path, index=True)
    data = bytearray(path.read_bytes())
    data[-15:-7] = (10**9).to_bytes(8, "big")  # seek-back points before the file
    path.write_bytes(bytes(data))
    with LogReader(path) as log:
        assert log.index() is None
        assert sum(1 for _ in log) == 1485


def test_shared_log_copy_reads_the_same_from_any_name(tmp_path: Path, clean_log: Path) -> None:
    plain = tmp_path / "plain.bin"
    shutil.copy(clean_log, plain)
    assert read_all(plain) == read_all(clean_log)


def test_corrupt_gzip_data_is_a_log_format_error(tmp_path: Path, clean_log: Path) -> None:
    original = read_all(clean_log)
    data = bytearray(gzip.compress(clean_log.read_bytes()))
    middle = len(data) // 2
    data[middle : middle + 64] = bytes(64)  # zeroed deflate data: bad codes or a CRC mismatch
    path = tmp_path / "corrupt.log.gz"
    path.write_bytes(bytes(data))
    good, err = read_until_error(path)
    assert err.offset is not None and err.offset >= HEADER_SIZE
    assert str(path) in str(err) and f"at byte {err.offset}" in str(err)
    # Deflate has no per-block check (only a CRC at the end), so the last records before the
    # error may carry garbled payloads; everything well before the damage is intact.
    intact = 0
    while intact < len(good) and good[intact] == original[intact]:
        intact += 1
    assert intact >= 100
