"""Locations of the shared grSim recordings (../shared/data, or $SMALLSIZE_DATA)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(os.environ.get("SMALLSIZE_DATA", ROOT.parent / "shared" / "data"))
SHARED_LOGS = ("grsim_vision_6s.log", "grsim_vision_6s_noise.log")


@pytest.fixture(params=SHARED_LOGS)
def shared_log(request: pytest.FixtureRequest) -> Path:
    """Each shared log in turn (every developer and CI has ../shared, so no skip)."""
    return DATA / request.param


@pytest.fixture
def clean_log() -> Path:
    """The noise-free shared log."""
    return DATA / SHARED_LOGS[0]
