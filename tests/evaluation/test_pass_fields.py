"""Pass evaluation fields: d, a, b, c and the scores on hand-built situations."""

import math
from dataclasses import replace

import numpy as np
import pytest

from smallsize.evaluation import pass_fields as pf_mod
from smallsize.evaluation.free_angle import free_angle_widths
from smallsize.evaluation.pass_fields import (
    KINDS,
    PassFieldParams,
    field_grid,
    goal_free_angles,
    k_angle,
    kind_indices,
    pass_field,
    world_pass_field,
)
from smallsize.evaluation.pass_time import C_DHEAD, C_DROLL, C_DSTOP, chip_table
from smallsize.geom import BallModel, FieldGeometry
from smallsize.world.state import BallState, RobotState, WorldState

F = FieldGeometry.division_a()
P = PassFieldParams()
NONE = np.zeros((0, 2))
K = {name: i for i, name in enumerate(KINDS)}


def at(points, ball=(0.0, 0.0), opponents=NONE, teammates=NONE, params=P):
    return pass_field(np.array(points, float), ball, F, opponents, teammates, params)


# ----- k(c) -------------------------------------------------------------------------------------


def test_k_angle_rises_to_45_holds_to_90_then_falls_to_zero():
    deg = np.radians
    assert k_angle(0.0) == 0.0
    assert k_angle(deg(22.5)) == pytest.approx(0.5)
    for c in (45, 60, 75, 90):
        assert k_angle(deg(c)) == pytest.approx(1.0)
    assert k_angle(deg(100)) == pytest.approx(0.5)  # falls over k_fall = 20 deg
    assert k_angle(deg(110)) == 0.0 and k_angle(deg(150)) == 0.0
    cs = np.radians(np.linspace(0, 180, 361))
    ks = k_angle(cs)
    rising, falling = ks[cs <= deg(90)], ks[cs >= deg(90)]
    assert np.all(np.diff(rising) >= 0) and np.all(np.diff(falling) <= 0)


# ----- the variables and scores against hand computation ----------------------------------------


def _flat_time(s, v0, bm):
    a_s, a_r, ks = -bm.acc_slide, -bm.acc_roll, bm.k_switch
    v1 = ks * v0
    s1 = (v0**2 - v1**2) / (2 * a_s)
    if s <= s1:
        return (v0 - math.sqrt(v0**2 - 2 * a_s * s)) / a_s
    return (v0 - v1) / a_s + (v1 - math.sqrt(v1**2 - 2 * a_r * (s - s1))) / a_r


def _reach(t, react, acc, vmax):
    te = max(t - react, 0.0)
    return 0.5 * acc * te**2 if te <= vmax / acc else vmax * te - vmax**2 / (2 * acc)


def test_d_a_b_c_and_scores_match_hand_computation():
    p = np.array([3.0, 3.0])
    pf = at([p])
    bm = F.ball_model
    # b: the goal mouth (6, -0.9)..(6, 0.9) seen from p, nothing in the way.
    lo, hi = math.atan2(-3.9, 3.0), math.atan2(-2.1, 3.0)
    assert pf.b[0] == pytest.approx(hi - lo, abs=1e-12)
    # The shot along the centre of the free angle; c between it and the way back to the ball.
    mid = 0.5 * (lo + hi)
    shot = np.array([math.cos(mid), math.sin(mid)])
    assert pf.shot_len[0] == pytest.approx(3.0 / math.cos(mid))
    assert pf.aim[0] == pytest.approx(p + pf.shot_len[0] * shot)
    back = -p / np.linalg.norm(p)
    c = math.acos(back @ shot)
    assert pf.c[0] == pytest.approx(c, abs=1e-12)
    # One-touch pass: kicked to arrive at 2.2 m/s under the two-phase model (it arrives rolling).
    L = math.hypot(3.0, 3.0)
    a_s, a_r, ks = -bm.acc_slide, -bm.acc_roll, bm.k_switch
    v0 = math.sqrt((2.2**2 + 2 * a_r * L) / (ks**2 + a_r * (1 - ks**2) / a_s))
    t_pass = _flat_time(L, v0, bm)
    assert pf.t_pass[0, K["one_touch"]] == pytest.approx(t_pass, rel=1e-12)
    d = _reach(t_pass, P.receiver_react, P.receiver_acc, P.receiver_speed)
    assert pf.d[0, K["one_touch"]] == pytest.approx(d, rel=1e-12)
    a = 2 * math.atan(d / L)
    assert pf.a[0, K["one_touch"]] == pytest.approx(a, rel=1e-12)
    t_shot = _flat_time(pf.shot_len[0], P.shot_speed, bm)
    kc = (
        min(math.degrees(c) / 45.0, 1.0)
        if math.degrees(c) <= 90
        else max(0.0, 1.0 - (math.degrees(c) - 90.0) / 20.0)
    )
    assert pf.score[0, K["one_touch"]] == pytest.approx(kc * min(a, hi - lo) / (t_pass + t_shot))
    # Receive-turn-shoot: slower pass (1.5 m/s at the receiver), plus settling and the turn.
    v0s = math.sqrt((1.5**2 + 2 * a_r * L) / (ks**2 + a_r * (1 - ks**2) / a_s))
    ts = _flat_time(L, v0s, bm)
    w, al = P.turn_rate, P.turn_acc
    turn = P.receive_time + (2 * math.sqrt(c / al) if c <= w * w / al else c / w + w / al)
    a_s_ = 2 * math.atan(_reach(ts, P.receiver_react, P.receiver_acc, P.receiver_speed) / L)
    assert pf.score[0, K["turn"]] == pytest.approx(min(a_s_, hi - lo) / (ts + turn + t_shot))


def test_pass_speed_is_capped_by_the_kick_limit():
    # On a slow carpet 9 m for 2.2 m/s on arrival would need more than 6.5 m/s: kicked at 6.5.
    slow = replace(F, ball_model=BallModel(acc_slide=-14.0, acc_roll=-1.0, k_switch=0.7))
    pf = pass_field(np.array([(3.5, 1.0)]), (-5.5, 1.0), slow, NONE, NONE, P)
    assert pf.t_pass[0, K["one_touch"]] == pytest.approx(_flat_time(9.0, 6.5, slow.ball_model))
    assert pf.t_pass[0, K["turn"]] < pf.t_pass[0, K["one_touch"]] * 1.5  # not capped


def test_hard_constraints_field_defense_areas_and_length():
    pts = [
        (5.5, 0.0),  # their defense area
        (-5.5, 0.5),  # ours
        (3.0, 4.48),  # past the field inset
        (0.2, 0.0),  # a pass shorter than min_pass_length
        (3.0, 2.0),  # fine
    ]
    pf = at(pts)
    assert pf.hard.tolist() == [False, False, False, False, True]
    assert np.all(pf.score[:4] == 0.0) and pf.score[4].max() > 0.0


# ----- constraints and comparisons --------------------------------------------------------------


def test_open_one_touch_spot_beats_blocked_ones():
    # The ball on the right wing; three spots whose pass-to-shot angles suit a one-touch.
    ball = (4.5, 3.2)
    spots = [(3.0, 1.0), (2.0, 2.0), (3.0, -0.3)]
    on_lane = (3.25, 2.6)  # halfway to the second spot
    in_shot = (4.8, -0.5)  # in front of the third spot's shot
    clear = at(spots, ball=ball)
    pf = at(spots, ball=ball, opponents=np.array([on_lane, in_shot]))
    assert np.all((np.degrees(clear.c) > 45.0) & (np.degrees(clear.c) < 90.0))  # k(c) = 1
    s, s_clear = pf.score[:, K["one_touch"]], clear.score[:, K["one_touch"]]
    assert np.all(s_clear > 0.0)
    assert s[0] == pytest.approx(s_clear[0])  # neither opponent is in its way
    assert not pf.lane_ok[1, K["one_touch"]] and s[1] == 0.0  # lane blocked: 0
    assert pf.b[2] < clear.b[2] and 0.0 < s[2] < s_clear[2]  # shot narrowed: lower
    assert s[0] > s[1] and s_clear[2] > s[2]


def test_lane_constraint_zeroes_points_behind_an_opponent():
    g = field_grid(F, 0.1)
    opp = np.array([(2.0, 0.0)])
    pf = pass_field(g.points, (0.0, 0.0), F, opp, NONE, P, grid_shape=g.shape)
    x, y = g.points[:, 0], g.points[:, 1]
    behind = (x > 2.5) & (np.abs(y) < 0.05 * x) & pf.hard
    beside = (x > 2.5) & (x < 4.0) & (np.abs(y) > 0.6 * x) & pf.hard
    for kind in ("one_touch", "turn"):
        assert not pf.lane_ok[behind, K[kind]].any()
        assert pf.lane_ok[beside, K[kind]].all()
        assert np.all(pf.score[behind, K[kind]] == 0.0)


def test_opponents_grow_with_the_time_they_have():
    # The same offset from the pass line blocks near the receiver (late) but not near the passer.
    target = [(3.5, 0.0)]
    early = at(target, ball=(-2.0, 0.0), opponents=np.array([(-1.5, 0.25)]))
    late = at(target, ball=(-2.0, 0.0), opponents=np.array([(3.0, 0.25)]))
    assert early.lane_ok[0, K["turn"]]
    assert not late.lane_ok[0, K["turn"]]
    # At least the robot radius: touching the line blocks even where there is no time.
    touching = at(target, ball=(-2.0, 0.0), opponents=np.array([(-1.7, 0.1)]))
    assert not touching.lane_ok[0, K["turn"]]
    # Our robots that stay put are plain circles: 0.25 m off the line does not block.
    mate = at(target, ball=(-2.0, 0.0), teammates=np.array([(3.0, 0.25)]))
    assert mate.lane_ok[0, K["turn"]]


def test_chip_scores_where_the_flat_lane_is_blocked_but_lands_in_time():
    table = chip_table(
        F.ball_model,
        F.chip_model,
        P.chip_angle_deg,
        P.chip_min_speed,
        P.chip_max_speed,
        P.chip_rows,
    )
    lo, hi = table.rows[0, C_DROLL], table.rows[-1, C_DSTOP]
    L = 0.5 * (table.rows[-1, C_DROLL] + hi)  # reachable: rolls there after its hops
    target = [(-1.0 + L, 0.3)]
    blocker = np.array([(-0.5, 0.03)])  # right in front of the ball
    pf = at(target, ball=(-1.0, 0.3), opponents=blocker + (0.0, 0.3))
    assert not pf.lane_ok[0, K["one_touch"]] and not pf.lane_ok[0, K["turn"]]
    assert pf.lane_ok[0, K["chip_turn"]]
    assert pf.score[0, K["chip_turn"]] > 0.0
    assert pf.t_pass[0, K["chip_turn"]] > pf.t_pass[0, K["turn"]]  # chips are slower
    # Closer than where the gentlest chip stops hopping, or past where the strongest one
    # stops: no chip pass.
    near = at([(-1.0 + 0.9 * lo, 0.3)], ball=(-1.0, 0.3))
    far = at([(-1.0 + hi + 0.3, 0.3)], ball=(-1.0, 0.3))
    if lo >= P.min_pass_length:
        assert not near.lane_ok[0, K["chip_turn"]]
    assert not far.lane_ok[0, K["chip_turn"]]
    # An opponent where the chip comes down again blocks it too.
    landing = np.array([(-1.0 + L - 0.2, 0.3)])
    assert not at(target, ball=(-1.0, 0.3), opponents=landing).lane_ok[0, K["chip_turn"]]


def test_header_needs_the_ball_in_flight_over_the_point_near_the_goal():
    table = chip_table(
        F.ball_model,
        F.chip_model,
        P.chip_angle_deg,
        P.chip_min_speed,
        P.chip_max_speed,
        P.chip_rows,
    )
    dh = table.rows[:, C_DHEAD]
    dh = dh[np.isfinite(dh)]
    ball = np.array([4.0, 2.2])
    toward = np.array([-0.3, -1.0]) / math.hypot(0.3, 1.0)
    inside = ball + (dh[-1] - 0.02) * toward  # the strongest chips: near the 3 m/s limit
    beyond = ball + (dh[-1] + 0.3) * toward
    pf = at([inside, beyond], ball=ball)
    assert pf.score[0, K["header"]] > 0.0
    assert pf.score[1, K["header"]] == 0.0
    # Headers fly all the way: a robot under the flight does not block it.
    under = ball + 0.55 * dh[-1] * toward  # below the top of the flight
    blocked_flat = at([inside], ball=ball, opponents=np.array([under]))
    assert blocked_flat.lane_ok[0, K["header"]] and not blocked_flat.lane_ok[0, K["turn"]]
    # Far from their goal a header's slow deflection never gets there.
    mid = at([(0.0, 0.7)], ball=(0.0, 0.0))
    assert mid.score[0, K["header"]] == 0.0


# ----- vectorization and the fast free angle ----------------------------------------------------


def test_goal_free_angles_match_the_shooting_free_angle():
    # Obstacles kept off the goal line: there free_angle skips robots farther than the goal's
    # midpoint (one beside the far post, say), which the pass fields' kernel does not.
    rng = np.random.default_rng(4)
    a, b = F.goal_posts(False)
    for _ in range(5):
        obs = rng.uniform((-6, -4.5), (5.5, 4.5), (20, 2))
        pts = rng.uniform((-5.5, -4.4), (4.0, 4.4), (400, 2))
        ref = free_angle_widths(pts, a, b, obs, 0.09, (-1.0, 0.0))
        ours = goal_free_angles(pts, a, b, obs, 0.09, (-1.0, 0.0))
        assert ours == pytest.approx(ref, abs=1e-9)


def _exact_shot_masks(pts, seg, fo, fr):
    """The obstacles that may cut each point's cone to the segment, in float64 (the four
    conditions `_free_gap` tests exactly), as a (points, obstacles) bool array."""
    ax, ay, ux, uy, vx, vy, y_a, y_b = seg
    pu, pv = pts @ (ux, uy), pts @ (vx, vy)
    h = ((ax - pts[:, 0]) * ux + (ay - pts[:, 1]) * uy)[:, None]
    y0, y1 = (y_a - pv)[:, None], (y_b - pv)[:, None]
    ox, oy = fo[None, :, 0] - pu[:, None], fo[None, :, 1] - pv[:, None]
    n0, n1 = np.sqrt(h * h + y0 * y0), np.sqrt(h * h + y1 * y1)
    return (
        (ox + fr > 0.0)
        & (ox - fr < h)
        & (h * oy - y1 * ox <= fr * n1)
        & (y0 * ox - h * oy <= fr * n0)
    )


def test_float32_shot_masks_flag_every_obstacle_the_exact_test_takes():
    # The masks are a float32 prefilter: flagging too many only costs time, too few would
    # lose a shadow. Obstacles on the cone's edges (tangent to the rays to the posts) and on
    # the goal line are where rounding decides.
    rng = np.random.default_rng(11)
    a, b = F.goal_posts(False)
    seg = pf_mod._segment_frame(a, b, (-1.0, 0.0))
    pts = np.vstack([rng.uniform((-6, -4.5), (6, 4.5), (3000, 2)), field_grid(F, 0.1).points])
    for _ in range(20):
        obs = rng.uniform((-6, -4.5), (6.2, 4.5), (30, 2))
        # Tangent to the ray from a point to a post, on either side, and on the goal line.
        p = pts[rng.integers(len(pts), size=20)]
        post = np.where(rng.random((20, 1)) < 0.5, a, b)
        ray = (post - p) / np.linalg.norm(post - p, axis=1)[:, None]
        normal = np.column_stack([-ray[:, 1], ray[:, 0]]) * rng.choice((-1.0, 1.0), (20, 1))
        along = rng.uniform(0.2, 0.9, (20, 1)) * np.linalg.norm(post - p, axis=1)[:, None]
        obs[:20] = p + along * ray + 0.09 * normal
        obs[20:25, 0] = 6.0 + rng.choice((-0.09, 0.09), 5)
        fo = np.ascontiguousarray(obs @ np.array([[seg[2], seg[4]], [seg[3], seg[5]]]))
        fr = np.full(len(obs), 0.09)
        mask = np.empty(len(pts), np.int64)
        pf_mod._shot_masks(pts, *seg, fo, fr, mask)
        bits = (mask[:, None] >> np.arange(len(obs))) & 1
        exact = _exact_shot_masks(pts, seg, fo, fr)
        assert not np.any(exact & (bits == 0))


def test_nearest_to_takes_the_closest_within_reach_the_last_on_a_tie():
    def robot(rid, x, y):
        return RobotState(rid, np.array([x, y]), 0.0, np.zeros(2), 0.0)

    ball = np.array([0.0, 0.0])
    assert pf_mod.nearest_to((), ball) is None
    assert pf_mod.nearest_to((robot(1, 0.6, 0.0),), ball) is None
    assert pf_mod.nearest_to((robot(1, 0.5, 0.0),), ball) == 1  # within is inclusive
    robots = (robot(1, 0.3, 0.0), robot(2, float("nan"), 0.0), robot(3, 0.0, 0.2))
    assert pf_mod.nearest_to(robots, ball) == 3
    tie = (robot(4, 0.0, -0.2), robot(5, 0.2, 0.0), robot(6, 0.3, 0.3))
    assert pf_mod.nearest_to(tie, ball) == 5


def test_sampled_points_give_the_grid_values():
    rng = np.random.default_rng(2)
    g = field_grid(F, 0.1)
    opp = rng.uniform((-2, -4), (6, 4), (11, 2))
    mates = rng.uniform((-4, -4), (3, 4), (5, 2))
    full = pass_field(g.points, (0.5, -1.0), F, opp, mates)
    idx = rng.choice(len(g.points), 300, replace=False)
    some = pass_field(g.points[idx], (0.5, -1.0), F, opp, mates)
    assert some.score == pytest.approx(full.score[idx])
    assert some.t_pass == pytest.approx(full.t_pass[idx])
    assert some.b == pytest.approx(full.b[idx])


def test_world_field_leaves_out_the_passer_and_the_supporters():
    def robot(rid, x, y):
        return RobotState(rid, np.array([x, y]), 0.0, np.zeros(2), 0.0)

    ball = np.array([0.0, 0.0])
    world = WorldState(
        t=0.0,
        field=F,
        ball=BallState(np.array([0.0, 0.0, 0.0215]), np.zeros(3)),
        ours=(robot(1, -0.1, 0.0), robot(2, 3.0, 2.0), robot(3, 1.5, 1.0)),
        theirs=(),
    )
    # Robot 3 stands on the lane to (3, 2); as a supporter it will move, so it does not block.
    as_supporter = world_pass_field(world, supporters=(2, 3), points=[(3.0, 2.0)])
    staying = world_pass_field(world, supporters=(2,), points=[(3.0, 2.0)])
    assert as_supporter.lane_ok[0, K["turn"]] and not staying.lane_ok[0, K["turn"]]
    assert np.allclose(as_supporter.ball, ball)


def test_kind_aliases():
    assert kind_indices(None) == tuple(range(len(KINDS)))
    assert kind_indices("any") == tuple(range(len(KINDS)))
    assert [KINDS[i] for i in kind_indices("chip")] == ["chip_one_touch", "chip_turn"]
    assert [KINDS[i] for i in kind_indices(["header", "one_touch"])] == ["one_touch", "header"]
    with pytest.raises(ValueError, match="unknown pass kind"):
        kind_indices("volley")
