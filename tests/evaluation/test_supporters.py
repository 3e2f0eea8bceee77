"""Several supporters on one pass field: discounting, hysteresis, reach, caching."""

import numpy as np

from smallsize.evaluation.pass_fields import KINDS, kind_indices
from smallsize.evaluation.supporters import SupportParams, SupportPlanner, move_time
from smallsize.geom import FieldGeometry
from smallsize.world.state import BallState, RobotState, WorldState

F = FieldGeometry.division_a()


def robot(rid, x, y):
    return RobotState(rid, np.array([x, y], float), 0.0, np.zeros(2), 0.0)


OURS = (
    robot(0, -5.8, 0.0),
    robot(1, 0.4, -1.0),  # the passer, on the ball
    robot(3, 1.0, 1.5),
    robot(4, 2.5, -2.5),
    robot(5, 2.0, 0.5),
)
THEIRS = (
    robot(0, 5.8, 0.0),
    robot(1, 4.0, 1.0),
    robot(2, 4.0, -1.2),
    robot(3, 2.5, 2.8),
    robot(4, 1.5, -0.2),
)
SUPPORTERS = (3, 4, 5)


def world(t=0.0, frame=0, noise=0.0, rng=None, theirs=THEIRS, ours=OURS):
    def jit(r):
        if not noise:
            return r
        return robot(r.robot_id, *(r.pos + rng.normal(0.0, noise, 2)))

    ball = np.array([0.5, -1.0]) + (rng.normal(0.0, noise, 2) if noise else 0.0)
    return WorldState(
        t=t,
        field=F,
        ball=BallState(np.array([ball[0], ball[1], 0.0215]), np.zeros(3)),
        ours=tuple(jit(r) for r in ours),
        theirs=tuple(jit(r) for r in theirs),
        frame_number=frame,
    )


def test_supporters_spread_out_over_the_field():
    planner = SupportPlanner(SupportParams(shot_cone_factor=1.0))  # the discount alone
    plan = planner.plan(world(), SUPPORTERS)
    assert set(plan) == set(SUPPORTERS)
    pts = np.array([plan[r].point for r in SUPPORTERS])
    assert all(plan[r].score > 0.0 and plan[r].kind in KINDS for r in SUPPORTERS)
    gaps = [np.hypot(*(pts[i] - pts[j])) for i in range(3) for j in range(i + 1, 3)]
    assert min(gaps) >= planner.params.discount_inner
    # Without the discount the first two would crowd the same best spot.
    alone = SupportPlanner(
        SupportParams(discount_inner=0.0, discount_outer=1e-6, shot_cone_factor=1.0)
    )
    crowd = alone.plan(world(), SUPPORTERS)
    crowd_pts = np.array([crowd[r].point for r in SUPPORTERS])
    crowd_gaps = [
        np.hypot(*(crowd_pts[i] - crowd_pts[j])) for i in range(3) for j in range(3) if i < j
    ]
    assert min(crowd_gaps) < min(gaps)


def test_targets_do_not_jitter_or_swap_under_small_noise():
    rng = np.random.default_rng(7)
    planner = SupportPlanner()
    first = planner.plan(world(), SUPPORTERS)
    switches = 0
    for k in range(1, 40):
        plan = planner.plan(world(k / 60, k, noise=0.01, rng=rng), SUPPORTERS)
        for r in SUPPORTERS:
            if not np.allclose(plan[r].point, first[r].point):
                switches += 1
            assert plan[r].kept
    assert switches == 0


def test_a_clearly_better_spot_wins_over_the_kept_one():
    planner = SupportPlanner()
    before = planner.plan(world(), (5,))[5]
    # An opponent right on the kept spot takes it away; the supporter moves on.
    taken = (*THEIRS, robot(9, *before.point))
    after = planner.plan(world(0.1, 6, theirs=taken), (5,))[5]
    assert not after.kept and np.hypot(*(after.point - before.point)) > 0.3
    assert after.score > 0.0


def test_choices_are_reachable_before_the_pass_arrives():
    p = SupportParams(prep_time=0.3)
    planner = SupportPlanner(p)
    plan = planner.plan(world(), SUPPORTERS)
    for r in SUPPORTERS:
        c = plan[r]
        pos = next(o.pos for o in OURS if o.robot_id == r)
        t_move = float(move_time(np.hypot(*(c.point - pos)), p.move_acc, p.move_speed))
        assert t_move <= c.t_pass + p.prep_time + 1e-9


def test_regions_and_kinds_limit_the_choice():
    planner = SupportPlanner()
    region = (2.0, 0.0, 4.0, 3.0)
    plan = planner.plan(world(), (5,), kinds={5: "chip"}, regions={5: region})
    c = plan[5]
    chip_kinds = {KINDS[i] for i in kind_indices("chip")}
    if c.score > 0.0:
        assert c.kind in chip_kinds
        assert 2.0 <= c.point[0] <= 4.0 and 0.0 <= c.point[1] <= 3.0
    one = planner.plan(world(0.5, 30), (3,), kinds="one_touch")[3]
    assert one.kind == "one_touch" and one.score > 0.0


def test_one_plan_per_frame_with_the_cache():
    planner = SupportPlanner()
    cache: dict = {}
    w = world()
    a = planner.plan(w, SUPPORTERS, cache=cache)
    field = planner.last_field
    b = planner.plan(w, list(reversed(SUPPORTERS)), cache=cache)
    assert a is b and planner.last_field is field  # not evaluated again
    c = planner.plan(world(1 / 60, 1), SUPPORTERS, cache=cache)
    assert c is not a and planner.last_field is not field


def test_request_plans_every_robot_that_asks_together():
    shared: dict = {}
    planner = SupportPlanner.in_shared(shared)
    assert SupportPlanner.in_shared(shared) is planner
    w0 = world()
    for r in SUPPORTERS:  # the first frame learns who asks
        assert planner.request(w0, r, "any", cache=shared) is not None
    # Next frame: the first robot to ask is planned with the others (known from last frame),
    # so the later requests are answered from the same plan.
    w1 = world(1 / 60, 1)
    early = planner.request(w1, 3, "any", cache=shared)
    field = planner.last_field
    rest = {r: planner.request(w1, r, "any", cache=shared) for r in (4, 5)}
    assert planner.last_field is field
    plan = planner.plan(w1, SUPPORTERS, kinds={r: "any" for r in SUPPORTERS}, cache=shared)
    assert planner.last_field is field
    assert early is plan[3] and rest[4] is plan[4] and rest[5] is plan[5]
    pts = [plan[r].point for r in SUPPORTERS]
    assert min(np.hypot(*(a - b)) for i, a in enumerate(pts) for b in pts[i + 1 :]) > 0.5
    assert planner.request(w1, 42, cache=shared) is None  # not on the field
    # Tactics pass a new region object every call: still one plan per frame.
    w2 = world(2 / 60, 2)
    for r in SUPPORTERS:
        c = planner.request(w2, r, "any", cache=shared, region=lambda p: p[:, 0] > 0.0)
        assert c.score == 0.0 or c.point[0] > 0.0
        if r == SUPPORTERS[0]:
            field = planner.last_field
    assert planner.last_field is field


def test_new_targets_are_not_crossed():
    # Two supporters on opposite wings: each takes the spot on its own side.
    ours = (robot(0, -5.8, 0.0), robot(1, 0.4, -1.0), robot(3, 2.5, -3.0), robot(4, 2.5, 3.0))
    plan = SupportPlanner().plan(world(ours=ours), (3, 4))
    a, b = plan[3].point, plan[4].point
    walk = np.hypot(*(a - (2.5, -3.0))) + np.hypot(*(b - (2.5, 3.0)))
    crossed = np.hypot(*(b - (2.5, -3.0))) + np.hypot(*(a - (2.5, 3.0)))
    assert walk <= crossed + 0.2


def test_choice_unpacks_as_point_score_kind():
    plan = SupportPlanner().plan(world(), (5,))
    point, score, kind = plan[5]
    assert point.shape == (2,) and score == plan[5].score and kind == plan[5].kind


def test_a_region_is_planned_on_its_cells_only_with_the_same_choice():
    from smallsize.evaluation.supporters import _region_mask

    region = (1.5, -3.0, 4.0, 0.5)
    on_cells = SupportPlanner()
    whole = SupportPlanner()
    for k in range(3):
        w = world(k / 60, k)
        a = on_cells.plan(w, (4, 5), regions={4: region, 5: (1.0, 0.0, 3.0, 3.0)})
        b = whole.plan(  # callables without bounds: the whole field is evaluated
            w,
            (4, 5),
            regions={
                4: lambda p: _region_mask(region, p),
                5: lambda p: _region_mask((1.0, 0.0, 3.0, 3.0), p),
            },
        )
        assert len(on_cells.last_field.points) < len(whole.last_field.points) / 2
        for r in (4, 5):
            assert np.allclose(a[r].point, b[r].point) and a[r].kind == b[r].kind
            assert a[r].score == b[r].score and a[r].score > 0.0


def test_a_supporter_far_from_its_region_walks_toward_its_best_spot():
    ours = (*OURS[:2], robot(3, -5.0, 3.0))
    plan = SupportPlanner().plan(world(ours=ours), (3,), regions={3: (3.5, -3.0, 4.5, 3.0)})
    c = plan[3]
    assert not c.reachable and c.score > 0.0
    assert 3.5 <= c.point[0] <= 4.5
    near = SupportPlanner().plan(world(), (5,), regions={5: (1.5, -1.0, 3.0, 2.0)})[5]
    assert near.reachable


def test_supporters_keep_off_our_other_robots():
    planner = SupportPlanner()
    free = planner.plan(world(), (5,))[5]
    # Another of our robots (not a supporter, not the passer) stands right beside that spot,
    # off its pass lane and its shot: only the discount keeps the supporter away from it.
    mate = robot(7, *(free.point + (0.0, 0.25)))
    ours = (*OURS, mate)
    moved = SupportPlanner().plan(world(ours=ours), (5,))[5]
    assert np.hypot(*(moved.point - mate.pos)) >= planner.params.mate_inner
    blind = SupportParams(mate_inner=0.0, mate_outer=1e-6)
    crowd = SupportPlanner(blind).plan(world(ours=ours), (5,))[5]
    assert np.hypot(*(crowd.point - mate.pos)) < planner.params.mate_inner


def test_supporters_keep_out_of_our_shot_and_off_announced_pass_lanes():
    # Without the rule the supporter takes a spot inside the cone from the ball to their goal.
    blind = SupportPlanner(SupportParams(shot_cone_factor=1.0)).plan(world(), (5,))[5]
    a, b = F.goal_posts(False)
    ball = np.array([0.5, -1.0])

    def in_cone(p):  # between the lines from the ball to the posts, before the goal line
        def side(q):
            d, e = q - ball, p - ball
            return d[0] * e[1] - d[1] * e[0]

        return p[0] < a[0] and side(np.array(a)) * side(np.array(b)) < 0.0

    planner = SupportPlanner()
    free = planner.plan(world(), (5,))[5]
    assert in_cone(blind.point) and not in_cone(free.point)
    assert free.score > 0.0
    # A pass announced to robot 3 from the ball: robot 5 keeps off its lane.
    target = free.point + (0.8, 0.0)
    lane = [(3, tuple(ball), tuple(target))]
    off = SupportPlanner().plan(world(), (5,), keep_clear=lane)[5]
    e = target - ball
    t = np.clip((off.point - ball) @ e / (e @ e), 0.0, 1.0)
    assert np.hypot(*(off.point - (ball + t * e))) >= planner.params.lane_clear
    # ... but not off a lane announced to itself.
    own = SupportPlanner().plan(world(), (5,), keep_clear=[(5, tuple(ball), tuple(target))])[5]
    assert np.allclose(own.point, free.point)
