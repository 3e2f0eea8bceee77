"""Helpers shared by the benchmarks (files starting with "_" are not benchmarks)."""

from __future__ import annotations

import contextlib
import json
import os
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

REPO_ROOT = Path(__file__).resolve().parents[1]


def data_dir() -> Path:
    """The shared recordings: $SMALLSIZE_DATA, else ../shared/data beside the repository."""
    env = os.environ.get("SMALLSIZE_DATA")
    path = Path(env) if env else REPO_ROOT.parent / "shared" / "data"
    if not path.is_dir():
        raise FileNotFoundError(f"no data directory at {path} (set SMALLSIZE_DATA)")
    return path


@contextlib.contextmanager
def one_core() -> Iterator[int | None]:
    """Pin this process to the CPU it runs on, for steadier single-core figures.

    Yields the CPU number (None where affinity cannot be set) and restores the old mask.
    """
    if not hasattr(os, "sched_setaffinity"):
        yield None
        return
    old = os.sched_getaffinity(0)
    cpu = min(old)
    try:
        os.sched_setaffinity(0, {cpu})
    except OSError:
        yield None
        return
    try:
        yield cpu
    finally:
        os.sched_setaffinity(0, old)


def rate(work: Callable[[], int], seconds: float) -> tuple[float, int, float]:
    """Call work() (which returns how many items it handled) until `seconds` have passed.

    Returns (items per second, items, elapsed seconds). One untimed warm-up call first.
    """
    work()
    items = 0
    start = time.perf_counter()
    elapsed = 0.0
    while elapsed < seconds:
        items += work()
        elapsed = time.perf_counter() - start
    return items / elapsed, items, elapsed


def run(main: Callable[[list[str]], dict[str, Any]]) -> None:
    """`python bench/NAME.py [args]`: run main and print its result as one JSON line."""
    print(json.dumps(main(sys.argv[1:])))
