"""goal_target holds a steady target where the gap the goalie can close is about to close.

A shooter 3 m out with their keeper standing so that its reach (how far it gets before the shot
passes) nearly closes the open side: vision noise of a few mm moved the keeper across the point
where that thin gap closes, and the target jumped frame to frame between the thin gap (0-1 deg)
and the widest gap past where the keeper stands (about 7 deg), so the delta-margin rule fired at
the post. The target must narrow smoothly instead.
"""

import math

import numpy as np
from skill_world import robot, world

from smallsize.skills.kicking import KickParams, goal_target

SHOOTER = (1.5, -0.6)
KEEPER = (4.35, -0.09)  # its grown circle leaves about 0.05 deg on the open side


def _target(keeper, params=None):
    params = params or KickParams()
    return goal_target(world(ball=SHOOTER, theirs=[robot(1, keeper)]), SHOOTER, params=params)


def test_the_target_does_not_flip_under_vision_noise():
    rng = np.random.default_rng(0)
    los, his = [], []
    for _ in range(200):
        k = (KEEPER[0] + rng.normal(0.0, 0.004), KEEPER[1] + rng.normal(0.0, 0.004))
        gt = _target(k)
        los.append(gt.lo)
        his.append(gt.hi)
    assert math.degrees(np.ptp(los)) < 0.5
    assert math.degrees(np.ptp(his)) < 0.5
    assert min(h - lo for h, lo in zip(his, los, strict=True)) >= KickParams().min_window - 1e-9


def test_the_target_narrows_continuously_as_the_keeper_closes_the_gap():
    prev = None
    for ky in np.arange(-0.13, -0.05, 0.002):
        gt = _target((KEEPER[0], float(ky)))
        if prev is not None:
            assert abs(gt.lo - prev.lo) < math.radians(0.5)
            assert abs(gt.hi - prev.hi) < math.radians(0.5)
        prev = gt


def test_a_wide_enough_gap_is_the_reach_grown_one():
    # min_window 0 is the plain reach-grown gap (the behaviour before min_window).
    plain = _target((KEEPER[0], -0.2), KickParams(min_window=0.0))
    gt = _target((KEEPER[0], -0.2))
    assert gt.width > KickParams().min_window
    assert (gt.lo, gt.hi) == (plain.lo, plain.hi)
