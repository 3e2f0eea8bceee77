"""Angle helpers. Every angle in the project is in radians, normalized to (-pi, pi]."""

from __future__ import annotations

from typing import overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["angle_diff", "angle_of", "normalize_angle", "wrap_angle"]

_TWO_PI = 2.0 * np.pi


@overload
def normalize_angle(a: float) -> float: ...
@overload
def normalize_angle(a: NDArray[np.floating]) -> NDArray[np.float64]: ...
def normalize_angle(a: ArrayLike) -> float | NDArray[np.float64]:
    """Wrap `a` (float or array) into (-pi, pi]; both pi and -pi map to pi.

    Values already in range come back bit-for-bit unchanged, so normalizing twice is the same as
    once (the wrap formula alone is not exact in floating point: pi - (pi - 1e-20) is 0).
    NaN stays NaN; +-inf gives NaN.
    """
    arr = np.asarray(a, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        wrapped = np.pi - np.mod(np.pi - arr, _TWO_PI)
        # np.mod may round up to exactly 2*pi for a tiny negative argument, giving -pi.
        wrapped = np.where(wrapped <= -np.pi, np.pi, wrapped)
        out = np.where((arr > -np.pi) & (arr <= np.pi), arr, wrapped)
    if out.ndim == 0 and not isinstance(a, np.ndarray):
        return float(out)
    return out


def wrap_angle(a: float) -> float:
    """normalize_angle for one float, bit for bit (the same formula: Python's % and np.mod
    agree), without the array round trip; for per-robot loops in the hot path."""
    if -np.pi < a <= np.pi:
        return a
    wrapped = np.pi - (np.pi - a) % _TWO_PI
    return np.pi if wrapped <= -np.pi else wrapped


@overload
def angle_diff(a: float, b: float) -> float: ...
@overload
def angle_diff(a: ArrayLike, b: ArrayLike) -> float | NDArray[np.float64]: ...
def angle_diff(a: ArrayLike, b: ArrayLike) -> float | NDArray[np.float64]:
    """The signed rotation from `b` to `a`, in (-pi, pi]: normalize(a - b)."""
    return normalize_angle(np.subtract(a, b))


def angle_of(v: ArrayLike) -> float | NDArray[np.float64]:
    """The direction of a 2-vector (or of each row of an (..., 2) array), in (-pi, pi].

    The zero vector gives 0 (atan2's convention), not an error.
    """
    arr = np.asarray(v, dtype=np.float64)
    ang = np.arctan2(arr[..., 1], arr[..., 0])
    # atan2 returns -pi for (-1, -0.0); keep the project's (-pi, pi] promise.
    ang = np.where(ang <= -np.pi, np.pi, ang)
    return float(ang) if ang.ndim == 0 else ang
