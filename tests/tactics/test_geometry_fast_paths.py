"""The fast paths of the legal-target helpers give exactly the answers of the plain NumPy ones."""

import math

import numpy as np

from smallsize.geom import FieldGeometry, Rect
from smallsize.tactics import _geometry as g
from smallsize.tactics.base import travel_time
from smallsize.world.state import RobotState


def _zones():
    field = FieldGeometry.division_b()
    return field, [
        g.KeepIn(field.field_rect),
        g.KeepOutRect(Rect(-5.5, -3.45, -1.15, 1.15), exits=("x_max", "y_min", "y_max")),
        g.KeepOutRect(Rect(3.25, 5.5, -1.35, 1.35), exits=("x_min", "y_min", "y_max")),
        g.KeepOutCircle((0.3, -0.2), 0.76),
        g.HalfPlane((1.0, 0.0), -0.14),
        g.HalfPlane((-1.0, 0.0), 0.5),
        g.KeepOutStadium((0.3, -0.2), (1.5, 2.0), 0.64),
    ]


def _points(zones, rng, n=4000):
    pts = [rng.uniform((-5.5, -4.2), (5.5, 4.2), (n, 2))]
    # Points on the zones' lines (projections of random points), where rounding could matter.
    for z in zones:
        pts.append(np.array([z.project(p) for p in pts[0][:300]]))
    return np.vstack(pts)


def test_scalar_check_matches_numpy_check():
    _, zones = _zones()
    pts = _points(zones, np.random.default_rng(1))
    for z in zones:
        want = z.ok(pts)
        got = np.array([z.ok1(float(x), float(y)) for x, y in pts])
        assert (got == want).all(), type(z).__name__


def _reference_nearest_legal(p, zones, near=None, near_weight=0.25):
    """nearest_legal as it was written before its fast paths."""
    p = g.finite_xy(p)
    if all(z.ok(p[None])[0] for z in zones):
        return p
    cands = [p] + [z.project(p) for z in zones]
    q = p.copy()
    for _ in range(4):
        for z in zones:
            if not z.ok(q[None])[0]:
                q = z.project(q)
    cands.append(q)
    rings = (p + g._RING_RADII[:, None, None] * g._RING_DIRS[None]).reshape(-1, 2)
    allc = np.vstack([np.array(cands), rings])
    good = np.ones(len(allc), bool)
    for z in zones:
        good &= z.ok(allc)
    if not good.any():
        return zones[0].project(p)
    idx = np.flatnonzero(good)
    cost = np.hypot(*(allc[idx] - p).T)
    if near is not None:
        cost = cost + near_weight * np.hypot(*(allc[idx] - g.finite_xy(near, fallback=p)).T)
    return allc[idx[np.argmin(cost)]].copy()


def test_nearest_legal_matches_the_plain_search():
    _, zones = _zones()
    rng = np.random.default_rng(2)
    pts = _points(zones, rng, n=600)[::3]
    for k, p in enumerate(pts):
        near = rng.uniform((-5, -4), (5, 4)) if k % 2 else None
        sub = zones[: 3 + k % 5]
        got = g.nearest_legal(p, sub, near=near)
        want = _reference_nearest_legal(p, sub, near=near)
        assert got.tobytes() == want.tobytes(), (p, near)


def test_shot_target_and_facing_match_numpy_forms():
    field = FieldGeometry.division_a()
    rng = np.random.default_rng(3)
    lo, hi = field.goal_posts(True)
    hw = field.goal_width / 2.0
    for p in rng.uniform((-6.5, -5), (6.5, 5), (500, 2)):
        u = g.unit(lo - p) + g.unit(hi - p)
        if (p[0] - lo[0]) <= 1e-3 or abs(u[0]) < 1e-9:
            want_y = float(np.clip(p[1], -hw, hw))
        else:
            want_y = float(np.clip(p[1] + (lo[0] - p[0]) / u[0] * u[1], -hw, hw))
        got = g.shot_target(field, p)
        assert got[0] == lo[0] and got[1] == want_y
        d = lo - p
        assert g.facing(p, lo) == math.atan2(d[1], d[0])
    assert g.facing((0.0, 0.0), (math.nan, 1.0), fallback=0.5) == 0.5
    assert g.facing((1.0, 1.0), (1.0, 1.0), fallback=-1.0) == -1.0


def test_estimated_times_equal_travel_time_per_robot():
    rng = np.random.default_rng(4)
    robots = [RobotState(i, rng.uniform(-4, 4, 2), 0.0, np.zeros(2), 0.0) for i in range(8)] + [
        RobotState(9, np.array([0.7, -1.29]), 0.0, np.zeros(2), 0.0)
    ]
    targets = rng.uniform(-4, 4, (len(robots), 2))
    got = g.travel_times(robots, targets)
    want = [travel_time(r, t) for r, t in zip(robots, targets, strict=True)]
    assert got.tolist() == want
