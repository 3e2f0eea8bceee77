"""Only STOP limits the robots' speed; the kick-off and penalty preparations do not."""

import numpy as np
import pytest

from smallsize.geom import FieldGeometry
from smallsize.navigation.game_rules import navigation_rules
from smallsize.navigation.rules import NavigationRules
from smallsize.world.game_state import GameState, Phase
from smallsize.world.state import BallState, WorldState

FIELD = FieldGeometry.division_b()
KICKER = 3


def state(phase, ours):
    return GameState(phase, ours, 0, 0, 1, phase is Phase.RUNNING, None, None, None, None, None)


def rules(phase, ours):
    b = BallState(np.array([0.0, 0.0, FIELD.ball_radius]), np.zeros(3))
    w = WorldState(t=0.0, field=FIELD, ball=b, ours=(), theirs=())
    return navigation_rules(state(phase, ours), w, KICKER)


def test_stop_limits_the_speed_to_1_5_m_s():
    assert rules(Phase.STOP, None).speed_limit == pytest.approx(1.5)
    assert state(Phase.STOP, None).speed_limit == pytest.approx(1.5)


@pytest.mark.parametrize("phase", [Phase.KICKOFF_PREPARE, Phase.PENALTY_PREPARE])
@pytest.mark.parametrize("ours", [True, False])
def test_the_preparations_have_no_speed_limit(phase, ours):
    assert rules(phase, ours).speed_limit is None
    assert state(phase, ours).speed_limit is None


@pytest.mark.parametrize("ours", [True, False])
def test_the_preparations_keep_their_zones(ours):
    assert rules(Phase.KICKOFF_PREPARE, ours) == NavigationRules.kickoff(
        ours, KICKER if ours else None
    )
    assert rules(Phase.PENALTY_PREPARE, ours) == NavigationRules.penalty(
        FIELD, ours, KICKER if ours else None
    )


@pytest.mark.parametrize(
    "phase,ours",
    [
        (Phase.KICKOFF, True),
        (Phase.PENALTY, False),
        (Phase.FREE_KICK, True),
        (Phase.FREE_KICK, False),
        (Phase.RUNNING, None),
    ],
)
def test_play_has_no_speed_limit(phase, ours):
    assert rules(phase, ours).speed_limit is None
    assert state(phase, ours).speed_limit is None


def test_halt_stops_everything():
    assert rules(Phase.HALT, None).halt
    assert state(Phase.HALT, None).speed_limit == 0.0


def _rolling_world(vel):
    b = BallState(np.array([1.0, 0.5, FIELD.ball_radius]), np.array([*vel, 0.0]))
    return WorldState(t=0.0, field=FIELD, ball=b, ours=(), theirs=())


@pytest.mark.parametrize("phase,ours", [(Phase.STOP, None), (Phase.FREE_KICK, False)])
def test_a_rolling_ball_is_kept_off_along_its_way_not_only_where_it_is(phase, ours):
    """A ball bouncing back off the wall in STOP ran into robots standing 0.65 m away."""
    r = navigation_rules(state(phase, ours), _rolling_world((-2.0, 0.0)), KICKER)
    assert r.ball_keepout == pytest.approx(0.5)
    (x0, y0), (x1, y1) = r.placement
    assert (x0, y0) == pytest.approx((1.0, 0.5))
    assert x1 == pytest.approx(1.0 - 2.0) and y1 == pytest.approx(0.5)  # 1 s of its roll
    assert r.placement_distance == pytest.approx(0.5)
    # A slow ball stops sooner than the horizon; a ball at rest has only its circle.
    slow = navigation_rules(state(phase, ours), _rolling_world((0.4, 0.0)), KICKER)
    assert slow.placement[1][0] == pytest.approx(1.0 + 0.4**2 / (2 * 0.35))
    rest = navigation_rules(state(phase, ours), _rolling_world((0.1, 0.0)), KICKER)
    assert rest.placement is None


def test_a_rolling_ball_in_open_play_makes_no_zone():
    r = navigation_rules(state(Phase.RUNNING, None), _rolling_world((-2.0, 0.0)), KICKER)
    assert r.placement is None and r.ball_keepout is None
