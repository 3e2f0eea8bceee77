"""2D vector helpers on NumPy arrays of shape (2,) or (..., 2).

Plain arrays rather than a Vector class: the hot code (evaluation grids, obstacle checks) works on
whole arrays of points at once, and every helper here broadcasts over the leading axes.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["cross", "dist", "dot", "norm", "perp", "rotate", "unit", "vec"]

Vec = NDArray[np.float64]


def vec(x: float, y: float) -> Vec:
    """A float64 2-vector."""
    return np.array([x, y], dtype=np.float64)


def _arr(v: ArrayLike) -> Vec:
    return np.asarray(v, dtype=np.float64)


def norm(v: ArrayLike) -> float | Vec:
    """Euclidean length of each vector (hypot: no overflow for large coordinates)."""
    a = _arr(v)
    return np.hypot(a[..., 0], a[..., 1])


def unit(v: ArrayLike) -> Vec:
    """`v` scaled to length 1; the zero vector stays zero (callers need no special case)."""
    a = _arr(v)
    n = np.hypot(a[..., 0], a[..., 1])[..., np.newaxis]
    safe = np.where(n > 0.0, n, 1.0)
    return np.where(n > 0.0, a / safe, 0.0)


def rotate(v: ArrayLike, angle: ArrayLike) -> Vec:
    """`v` rotated counter-clockwise by `angle` (rad); both broadcast."""
    a = _arr(v)
    c, s = np.cos(angle), np.sin(angle)
    x, y = a[..., 0], a[..., 1]
    return np.stack([c * x - s * y, s * x + c * y], axis=-1)


def perp(v: ArrayLike) -> Vec:
    """`v` rotated by +90 degrees: (-y, x)."""
    a = _arr(v)
    return np.stack([-a[..., 1], a[..., 0]], axis=-1)


def dot(a: ArrayLike, b: ArrayLike) -> float | Vec:
    """Dot product of each pair of vectors."""
    u, w = _arr(a), _arr(b)
    return u[..., 0] * w[..., 0] + u[..., 1] * w[..., 1]


def cross(a: ArrayLike, b: ArrayLike) -> float | Vec:
    """2D cross product a.x*b.y - a.y*b.x: positive when b is counter-clockwise of a."""
    u, w = _arr(a), _arr(b)
    return u[..., 0] * w[..., 1] - u[..., 1] * w[..., 0]


def dist(a: ArrayLike, b: ArrayLike) -> float | Vec:
    """Distance between each pair of points."""
    d = _arr(a) - _arr(b)
    return np.hypot(d[..., 0], d[..., 1])
