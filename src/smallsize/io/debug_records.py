"""The team's debug annotations inside an SSL log file.

They are stored as records of type 0 (MESSAGE_BLANK), which every SSL log tool skips, with a
payload of a fixed prefix and a JSON object; `smallsize log dump --type debug` shows them.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

PREFIX = b"smallsize.debug\n"


def _plain(value: Any) -> Any:
    """JSON-ready: numpy arrays and scalars as lists and numbers, floats rounded to 1 mm."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        return _plain(value.item())
    if isinstance(value, float):
        return round(value, 3) if np.isfinite(value) else None
    if isinstance(value, str | int | bool) or value is None:
        return value
    return str(value)


def encode(annotations: dict) -> bytes:
    return PREFIX + json.dumps(_plain(annotations), separators=(",", ":")).encode()


def decode(payload: bytes) -> dict | None:
    """The annotations in a BLANK record's payload, or None when it is not ours."""
    if not payload.startswith(PREFIX):
        return None
    try:
        return json.loads(payload[len(PREFIX) :])
    except ValueError:
        return None
