"""Regenerate src/smallsize/proto/*_pb2.py from the .proto files beside them.

    python tools/gen_protos.py           # write the generated modules
    python tools/gen_protos.py --check   # exit 1 if the committed modules differ

The protos import each other as "smallsize/proto/<file>.proto", so the generated modules
import each other as `smallsize.proto.<file>_pb2` and live in one descriptor pool tree.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
PROTO_DIR = SRC / "smallsize" / "proto"


def generate(out_dir: Path) -> list[Path]:
    """Run protoc (from grpcio-tools) over every .proto; return the generated files."""
    import grpc_tools
    from grpc_tools import protoc

    include = Path(grpc_tools.__file__).parent / "_proto"
    protos = sorted(str(p.relative_to(SRC)) for p in PROTO_DIR.glob("*.proto"))
    args = ["protoc", f"-I{SRC}", f"-I{include}", f"--python_out={out_dir}", *protos]
    if protoc.main(args) != 0:
        raise RuntimeError("protoc failed")
    return sorted((out_dir / "smallsize" / "proto").glob("*_pb2.py"))


def stale_files() -> list[str]:
    """Names of generated modules that differ from (or are missing next to) the committed ones."""
    with tempfile.TemporaryDirectory() as tmp:
        fresh = {p.name: p.read_bytes() for p in generate(Path(tmp))}
    committed = {p.name: p.read_bytes() for p in PROTO_DIR.glob("*_pb2.py")}
    names = sorted(set(fresh) | set(committed))
    return [n for n in names if fresh.get(n) != committed.get(n)]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only compare, write nothing")
    args = parser.parse_args()
    if args.check:
        stale = stale_files()
        for name in stale:
            print(f"stale: {name}")
        return 1 if stale else 0
    for old in PROTO_DIR.glob("*_pb2.py"):
        old.unlink()
    generate(SRC)
    print(f"generated {len(list(PROTO_DIR.glob('*_pb2.py')))} modules in {PROTO_DIR}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
