"""The committed *_pb2.py modules are exactly what the generator makes from the .proto files."""

import importlib.util
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest
from google.protobuf import descriptor_pool

import smallsize.proto

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.skipif(importlib.util.find_spec("grpc_tools") is None, reason="needs grpcio-tools")
def test_committed_modules_match_a_fresh_generation():
    result = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "gen_protos.py"), "--check"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, f"regenerate with tools/gen_protos.py:\n{result.stdout}"


def test_every_proto_has_a_module_and_all_load_in_one_pool():
    proto_dir = Path(smallsize.proto.__file__).parent
    protos = {p.stem for p in proto_dir.glob("*.proto")}
    modules = {m.name.removesuffix("_pb2") for m in pkgutil.iter_modules([str(proto_dir)])}
    assert protos == modules
    for name in sorted(modules):
        importlib.import_module(f"smallsize.proto.{name}_pb2")
    pool = descriptor_pool.Default()
    # The tracker's RobotId is the game controller's one: one tree, no second definition.
    tracked = pool.FindMessageTypeByName("TrackedRobot")
    assert tracked.fields_by_name["robot_id"].message_type.file.name.endswith("ssl_gc_common.proto")
    assert pool.FindMessageTypeByName("SSL_GeometryModels").fields_by_name["chip_fixed_loss"]
