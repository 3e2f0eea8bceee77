"""Every restart runs as the rules require (issue 6; ../shared/reference/ssl-rules.md §3).

The whole team (perception -> navigation) plays blue against the scripted `wall` opponent in the
embedded simulator: Division B, realistic vision, blue defending the goal at -x. Each situation
is run once (`functools.cache`) and recorded frame by frame (`match_support.Frame`); the tests
check `always` / `eventually` conditions on the ground truth, on the commands our team sent and
on the auto-referee's game events. Distances are from the robot's edge, as the rules measure
them, with `TOL` for tracking error.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from match_support import FIELD, ROBOT_R, Cmd, GameEvent, Match

from smallsize.sim.truth import BLUE, YELLOW, TouchKind

TOL = 0.02  # m, what vision noise and control error may take off a distance
SETTLE = 1.5  # s after a kick-off prepare before positions are judged (the referee waits 3 s)
READY = 0.5  # s before a penalty's NORMAL_START from which positions are judged
FREE_KICK_TIME = 10.0  # s, Division B: the free kick must be taken within this
KICKOFF_TIME = 10.0  # s after NORMAL_START: the kick-off (or penalty) must be taken within this
GOALIE = 0  # blue's keeper id (RefereeConfig default)
NOT_FOULS = {
    GameEvent.BALL_LEFT_FIELD_TOUCH_LINE,
    GameEvent.BALL_LEFT_FIELD_GOAL_LINE,
    GameEvent.AIMLESS_KICK,
    GameEvent.POSSIBLE_GOAL,
    GameEvent.GOAL,
    GameEvent.INVALID_GOAL,
    GameEvent.PLACEMENT_SUCCEEDED,
    GameEvent.PLACEMENT_FAILED,
    GameEvent.PENALTY_KICK_FAILED,
}


# ----- conditions over a recorded run ---------------------------------------------------------


def always(frames, ok, what: str, detail=None) -> None:
    """ok(frame) holds in every frame."""
    assert frames, f"{what}: no frames to check"
    for f in frames:
        if not ok(f):
            extra = f" ({detail(f)})" if detail is not None else ""
            pytest.fail(f"{what}: broken at t = {f.t:.2f} s{extra}")


def eventually(frames, ok, what: str):
    """The first frame where ok(frame) holds."""
    for f in frames:
        if ok(f):
            return f
    span = f"{frames[0].t:.2f}..{frames[-1].t:.2f} s" if frames else "no frames"
    pytest.fail(f"{what}: never happened ({span})")


def between(frames, t0: float, t1: float = math.inf):
    return [f for f in frames if t0 <= f.t < t1]


def first_t(frames, ok, what: str) -> float:
    return eventually(frames, ok, what).t


def events(frames, kind=None, team=None):
    """(t, event) of the run's game events, of one kind and/or by one team."""
    out = []
    for f in frames:
        for e in f.events:
            if kind is not None and e.type != kind:
                continue
            if team is not None:
                sub = getattr(e, e.WhichOneof("event"))
                if not (sub.HasField("by_team") and sub.by_team == team):
                    continue
            out.append((f.t, e))
    return out


def fouls(frames, team):
    return [
        f"{GameEvent.Type.Name(e.type)} at t = {t:.2f} s"
        for t, e in events(frames, team=team)
        if e.type not in NOT_FOULS
    ]


def gaps_to(f, point) -> np.ndarray:
    """Our robots' edge distances to a point."""
    return np.hypot(*(f.pos - np.asarray(point)[:2]).T) - ROBOT_R


def speeds(f) -> np.ndarray:
    return np.hypot(*f.vel.T)


def touches(f, team):
    return [tc for tc in f.touches if tc.team == team]


# ----- the situations (each run once, recorded) -----------------------------------------------


# The play selection draws from the seed: seed 1 picks Our Kickoff Pass (a pass back, the
# kicker then stays off the ball), seed 3 Our Kickoff Shot.
KICKOFF_SEEDS = [1, 3]


@functools.cache
def our_kickoff(seed: int):
    m = Match(seed=seed, first_kickoff=BLUE, halt_time_s=0.3, prepare_time_s=1.0)
    m.until_command(Cmd.NORMAL_START, 8)
    m.until(lambda o: m.frames[-1].ball_in_play, KICKOFF_TIME, "the kick-off's kick")
    m.run(2.5)
    return m.frames


@functools.cache
def their_kickoff():
    m = Match(seed=3, first_kickoff=YELLOW, halt_time_s=0.3, prepare_time_s=1.0)
    m.until_command(Cmd.NORMAL_START, 8)
    m.until(lambda o: m.frames[-1].ball_in_play, KICKOFF_TIME + 0.5, "their kick-off's kick")
    m.run(0.3)
    return m.frames


# The ball rolls out where the case says, touched last by the other team: our free kick.
OUR_FREE_KICKS = {
    "touch_line": ((1.5, 3.05), (0.0, 0.5)),  # in their half, over the touch line
    "corner": ((4.55, 2.0), (0.5, 0.0)),  # over their goal line, off a yellow robot
}


@functools.cache
def our_free_kick(case: str):
    pos, vel = OUR_FREE_KICKS[case]
    m = Match(seed=3, first_kickoff=YELLOW, quick=True, placement="auto")
    m.start_play()
    m.ball_out(pos, vel, last_touch=YELLOW)
    m.until_command(Cmd.DIRECT_FREE_BLUE, 8)
    t0 = m.out.t
    m.until(
        lambda o: m.frames[-1].ball_in_play or o.referee.command != Cmd.DIRECT_FREE_BLUE,
        FREE_KICK_TIME + 0.5,
        "the end of our free kick",
    )
    m.run(2.5)
    return between(m.frames, t0)


@functools.cache
def their_corner():
    m = Match(seed=3, first_kickoff=YELLOW, quick=True, placement="auto")
    m.start_play()
    m.ball_out((-4.55, -2.0), (-0.5, 0.0), last_touch=BLUE)  # over our goal line, off us
    m.until_command(Cmd.DIRECT_FREE_YELLOW, 8)
    t0 = m.out.t
    m.until(
        lambda o: m.frames[-1].ball_in_play or o.referee.command != Cmd.DIRECT_FREE_YELLOW,
        FREE_KICK_TIME + 0.5,
        "the end of their corner kick",
    )
    return between(m.frames, t0)


@functools.cache
def penalty(kicker: int):
    """A penalty for `kicker`: a defender touched the ball inside its own defense area.

    At their penalty our robots come from our defense area (where the foul was) to behind the
    mark in their half, 6-7 m at STOP speed: the referee gives them 5 s, not its usual 3 s (it
    does not check penalty positions; a human referee would wait for them).
    """
    prepare = Cmd.PREPARE_PENALTY_BLUE if kicker == BLUE else Cmd.PREPARE_PENALTY_YELLOW
    prepare_s = 3.0 if kicker == BLUE else 5.0
    m = Match(seed=3, first_kickoff=YELLOW, quick=True, penalty_prepare_s=prepare_s)
    m.start_play()
    m.provoke_penalty(YELLOW if kicker == BLUE else BLUE)
    m.until_command(prepare, 6)
    t0 = m.out.t
    m.until_command(Cmd.NORMAL_START, 6)
    m.until(
        lambda o: (
            any(tc.kind is TouchKind.KICK for tc in o.truth.touches)
            or o.referee.command != Cmd.NORMAL_START
        ),
        KICKOFF_TIME + 0.5,
        "the penalty kick",
    )
    m.run(0.5)
    return between(m.frames, t0)


@functools.cache
def their_placement():
    m = Match(seed=3, first_kickoff=YELLOW, quick=True, yellow_can_place_ball=True)
    m.start_play()
    # Their corner, which they place: the ball barely rolls over our goal line (a ball at the
    # wall would be placed by the referee).
    m.ball_out((-4.55, -2.0), (-0.05, 0.0), last_touch=BLUE)
    m.until_command(Cmd.BALL_PLACEMENT_YELLOW, 8)
    t0 = m.out.t
    p = m.out.referee.designated_position
    target = np.array([p.x, p.y]) / 1000.0
    m.run(4.0)  # the wall opponent does not place: the ball lies where it left the field
    return between(m.frames, t0), target


@functools.cache
def timeouts():
    """TIMEOUT_BLUE, then TIMEOUT_YELLOW, during the opening STOP while our robots move."""
    m = Match(seed=3, first_kickoff=YELLOW, auto_continue=False)
    m.step()
    m.sim.referee.proceed()  # HALT -> STOP; it then stays STOP
    m.until_command(Cmd.STOP, 1)
    m.run(0.6)
    for command in (Cmd.TIMEOUT_BLUE, Cmd.TIMEOUT_YELLOW):
        m.override(command)
        m.run(2.5)
    m.override(None)
    m.step()
    return m.frames


@functools.cache
def halt_mid_play():
    m = Match(seed=3, first_kickoff=YELLOW, quick=True)
    m.start_play()
    m.run(1.0)  # everyone on the move
    m.override(Cmd.HALT)
    m.run(2.5)
    return m.frames


# ----- kick-offs ------------------------------------------------------------------------------


def kickoff_window(frames, prepare: int):
    """(PREPARE time, NORMAL_START time, the frames from SETTLE after PREPARE to ball in play)."""
    prep = first_t(frames, lambda f: f.command == prepare, Cmd.Name(prepare))
    start = first_t(frames, lambda f: f.command == Cmd.NORMAL_START, "NORMAL_START")
    in_play = first_t(frames, lambda f: f.ball_in_play, "the ball in play")
    return prep, start, between(frames, prep + SETTLE, in_play)


def in_own_half(f, mask=None) -> bool:
    """Robot discs entirely in our half (x < 0), as the game controller checks."""
    x = f.pos[:, 0] if mask is None else f.pos[mask, 0]
    return bool((x <= -ROBOT_R + TOL).all())


def in_centre_circle(f) -> np.ndarray:
    """Robots whose disc reaches into the centre circle."""
    return np.hypot(*f.pos.T) < FIELD.center_circle_radius + ROBOT_R - TOL


@pytest.mark.parametrize("seed", KICKOFF_SEEDS, ids=lambda s: f"seed{s}")
def test_our_kickoff_prepare_keeps_all_but_the_kicker_in_our_half_out_of_the_circle(seed):
    frames = our_kickoff(seed)
    prep, start, window = kickoff_window(frames, Cmd.PREPARE_KICKOFF_BLUE)
    # The referee found the kick-off ready the moment its 3 s of preparation were over (give
    # or take the frames the teams' latencies add).
    assert start - prep <= 3.0 + 0.2, f"NORMAL_START only {start - prep:.2f} s after PREPARE"
    always(
        window,
        lambda f: in_centre_circle(f).sum() <= 1,
        "only our kicker in the centre circle",
        lambda f: f.pos[in_centre_circle(f)].round(2).tolist(),
    )
    always(
        window,
        lambda f: in_own_half(f, ~in_centre_circle(f)),
        "everyone else in our half",
        lambda f: f.pos.round(2).tolist(),
    )
    always(
        between(frames, prep, start),
        lambda f: not touches(f, BLUE),
        "nobody touches the ball before NORMAL_START",
    )


@pytest.mark.parametrize("seed", KICKOFF_SEEDS, ids=lambda s: f"seed{s}")
def test_our_kickoff_is_kicked_after_normal_start_without_a_double_touch(seed):
    frames = our_kickoff(seed)
    start = first_t(frames, lambda f: f.command == Cmd.NORMAL_START, "NORMAL_START")
    after = between(frames, start)
    kick = eventually(after, lambda f: f.touches, "a touch after NORMAL_START")
    assert kick.touches[0].team == BLUE, "their robot touched our kick-off first"
    in_play = first_t(after, lambda f: f.ball_in_play, "the ball in play")
    assert in_play - start < KICKOFF_TIME
    assert not events(frames, GameEvent.ATTACKER_DOUBLE_TOUCHED_BALL, BLUE)
    assert not fouls(frames, BLUE)


def test_their_kickoff_keeps_us_in_our_half_out_of_the_circle():
    frames = their_kickoff()
    prep, start, window = kickoff_window(frames, Cmd.PREPARE_KICKOFF_YELLOW)
    # Their kick-off also waits for their robots: the scripted team sees the state 3 frames
    # late, and its kicker sometimes needs another second to leave the edge of the circle (the
    # referee waits for every robot of both teams in its own half).
    assert start - prep <= 3.0 + 1.5, f"NORMAL_START only {start - prep:.2f} s after PREPARE"
    always(
        window,
        lambda f: not in_centre_circle(f).any(),
        "none of us in the centre circle",
        lambda f: f.pos[in_centre_circle(f)].round(2).tolist(),
    )
    always(window, in_own_half, "all of us in our half", lambda f: f.pos.round(2).tolist())
    always(
        between(frames, start),
        lambda f: f.ball_in_play or gaps_to(f, f.ball).min() >= 0.5 - TOL,
        "0.5 m from the ball until it is in play",
    )
    assert not events(frames, GameEvent.DEFENDER_TOO_CLOSE_TO_KICK_POINT, BLUE)
    assert not fouls(frames, BLUE)


# ----- free kicks -----------------------------------------------------------------------------


@pytest.mark.parametrize("case", list(OUR_FREE_KICKS))
def test_our_free_kick_is_taken_within_the_divisions_time(case):
    frames = our_free_kick(case)
    t0 = frames[0].t
    first = eventually(frames, lambda f: f.touches, "a touch of the ball")
    assert first.touches[0].team == BLUE, "their robot touched our free kick first"
    in_play = eventually(frames, lambda f: f.ball_in_play, "the ball in play")
    assert in_play.command == Cmd.DIRECT_FREE_BLUE, "play stopped before our kick"
    assert in_play.t - t0 < FREE_KICK_TIME, f"kicked only after {in_play.t - t0:.1f} s"
    moved = np.hypot(*(in_play.ball[:2] - frames[0].ball[:2]))
    assert moved >= 0.05, "the ball came into play by the clock, not by our kick"


@pytest.mark.parametrize("case", ["touch_line", "corner"])
def test_our_free_kick_has_no_double_touch_and_no_foul(case):
    frames = our_free_kick(case)
    doubles = events(frames, GameEvent.ATTACKER_DOUBLE_TOUCHED_BALL, BLUE)
    assert not doubles, f"double touch at t = {doubles[0][0]:.2f} s"
    assert not fouls(frames, BLUE)


def test_their_corner_kick_keeps_us_half_a_metre_from_the_ball_and_out_of_our_area():
    frames = their_corner()
    before = [f for f in frames if not f.ball_in_play]
    always(
        before,
        lambda f: gaps_to(f, f.ball).min() >= 0.5 - TOL,
        "0.5 m from the ball at their free kick",
        lambda f: f"{gaps_to(f, f.ball).min():.2f} m",
    )
    area = FIELD.our_defense_area

    def outside_area(f):
        field_robots = f.ids != GOALIE
        x, y = f.pos[field_robots].T
        inside = (x < area.x_max + ROBOT_R - TOL) & (np.abs(y) < area.y_max + ROBOT_R - TOL)
        return not inside.any()

    always(frames, outside_area, "our field robots outside our defense area")
    assert not events(frames, GameEvent.DEFENDER_TOO_CLOSE_TO_KICK_POINT, BLUE)
    assert not fouls(frames, BLUE)


# ----- penalties ------------------------------------------------------------------------------


def penalty_window(frames):
    """(PREPARE time, NORMAL_START time, the frames from READY before NORMAL_START to the ball
    in play). The auto-referee does not check penalty positions (a human referee would wait):
    it gives NORMAL_START after its 3 s, so everyone must be in place by then."""
    prep = frames[0].t
    start = first_t(frames, lambda f: f.command == Cmd.NORMAL_START, "NORMAL_START")
    in_play = first_t(frames, lambda f: f.ball_in_play, "the ball in play")
    return prep, start, between(frames, start - READY, in_play)


def test_our_penalty_prepare_only_the_kicker_near_the_ball_others_behind():
    frames = penalty(BLUE)
    prep, start, window = penalty_window(frames)
    # The referee puts the ball on the mark (a scripted defender may nudge it afterwards: the
    # rule below follows the ball where it lies).
    mark = next(f for f in frames if f.t >= prep).ball[:2]
    assert mark == pytest.approx(FIELD.penalty_mark(ours=False), abs=0.05)

    def kicker_row(f):
        return int(np.argmin(gaps_to(f, f.ball)))

    def others_behind(f):
        others = np.arange(len(f.ids)) != kicker_row(f)
        # 1 m behind the ball on the kicker's side (we attack +x: behind is -x), edge included.
        return bool((f.pos[others, 0] + ROBOT_R <= f.ball[0] - 1.0 + TOL).all())

    always(window, others_behind, "all but the kicker 1 m behind the ball", lambda f: f.pos)
    always(
        between(frames, prep, start),
        lambda f: not touches(f, BLUE),
        "nobody touches the ball before NORMAL_START",
    )


def test_our_penalty_kicker_shoots_after_normal_start():
    frames = penalty(BLUE)
    start = first_t(frames, lambda f: f.command == Cmd.NORMAL_START, "NORMAL_START")
    after = between(frames, start)
    first = eventually(after, lambda f: f.touches, "a touch after NORMAL_START")
    assert first.touches[0].team == BLUE
    kicker = first.touches[0].robot_id
    shot = eventually(
        after,
        lambda f: any(tc.kind is TouchKind.KICK for tc in touches(f, BLUE)),
        "our penalty shot",
    )
    assert shot.t - start < KICKOFF_TIME
    assert {tc.robot_id for tc in touches(shot, BLUE)} == {kicker}, "a second robot kicked"
    later = between(after, shot.t + 0.1)
    assert later[0].ball[0] > shot.ball[0], "the shot did not go toward their goal"
    failed = events(between(frames, 0.0, shot.t), GameEvent.PENALTY_KICK_FAILED)
    assert not failed, f"the penalty failed before our shot: {failed[0][1]}"
    assert not fouls(frames, BLUE)


def test_their_penalty_puts_our_keeper_on_the_goal_line_between_the_posts():
    frames = penalty(YELLOW)
    _, _, window = penalty_window(frames)

    def on_line(f):
        x, y = f.pos[f.robot(GOALIE)]
        touching = abs(x + FIELD.half_length) <= ROBOT_R + 0.03  # the disc on the goal line
        return touching and abs(y) <= FIELD.goal_width / 2

    always(window, on_line, "our keeper on the goal line", lambda f: f.pos[f.robot(GOALIE)])


def test_their_penalty_keeps_everyone_else_behind_the_ball():
    frames = penalty(YELLOW)
    _, _, window = penalty_window(frames)

    def others_behind(f):
        others = f.ids != GOALIE
        # 1 m behind the ball on their kicker's side (+x), robot edge included.
        return bool((f.pos[others, 0] - ROBOT_R >= f.ball[0] + 1.0 - TOL).all())

    always(window, others_behind, "everyone but our keeper 1 m behind the ball", lambda f: f.pos)


# ----- ball placement, timeout, HALT ----------------------------------------------------------


def segment_gaps(f, a, b) -> np.ndarray:
    """Our robots' edge distances to the segment a-b (the placement stadium's core)."""
    a, b = np.asarray(a, float)[:2], np.asarray(b, float)[:2]
    d = b - a
    s = np.clip(((f.pos - a) @ d) / max(float(d @ d), 1e-12), 0.0, 1.0)
    return np.hypot(*(f.pos - (a + s[:, None] * d)).T) - ROBOT_R


def test_their_ball_placement_keeps_us_out_of_the_stadium():
    frames, target = their_placement()
    assert frames[0].seen == Cmd.BALL_PLACEMENT_YELLOW
    grace = between(frames, frames[0].t + 2.0)  # the rules: more than 2 s inside is a foul
    always(
        grace,
        lambda f: segment_gaps(f, f.ball, target).min() >= 0.5 - TOL,
        "0.5 m from the ball-to-target stadium",
        lambda f: f"{segment_gaps(f, f.ball, target).min():.2f} m",
    )
    assert not events(frames, GameEvent.BOT_INTERFERED_PLACEMENT, BLUE)
    assert not fouls(frames, BLUE)


@pytest.mark.parametrize("command", [Cmd.TIMEOUT_BLUE, Cmd.TIMEOUT_YELLOW], ids=Cmd.Name)
def test_timeout_our_robots_stop_where_they_are(command):
    frames = timeouts()
    window = [f for f in frames if f.seen == command]
    before = [f for f in frames if f.t < window[0].t]
    if command == Cmd.TIMEOUT_BLUE:
        assert speeds(before[-1]).max() > 0.3, "nobody was moving: the test would prove nothing"

    # The rules allow anything in a timeout. Our team stops where it is (team_timeout.ply),
    # the keeper too: at rest within 1 s, no kicks, and never faster than in STOP (people walk
    # onto the field).
    def field_speed(f):
        return speeds(f).max()

    always(window, lambda f: speeds(f).max() <= 1.5, "at most STOP speed in a timeout")
    rest = eventually(window, lambda f: field_speed(f) < 0.05, "every robot at rest")
    assert rest.t - window[0].t <= 1.0, f"at rest only after {rest.t - window[0].t:.2f} s"
    always(between(window, rest.t), lambda f: field_speed(f) < 0.1, "staying at rest")
    always(
        window,
        lambda f: all(c.kick_speed == 0 and c.dribbler_rpm == 0 for c in f.commands),
        "no kick or dribbler in a timeout",
    )
    always(window, lambda f: not touches(f, BLUE), "nobody touches the ball in a timeout")


def test_halt_mid_play_zeroes_every_command_within_a_tenth_and_brakes_in_two_seconds():
    frames = halt_mid_play()
    halt = first_t(frames, lambda f: f.seen == Cmd.HALT and f.t > 1.0, "HALT mid-play")
    before = between(frames, halt - 0.1, halt)
    assert max(speeds(f).max() for f in before) > 0.5, "nobody was moving before the HALT"
    assert all(f.command == Cmd.NORMAL_START for f in before), "play was not running"

    def all_zero(f):
        commanded = {c.robot_id for c in f.commands}
        still = all(
            c.forward == c.left == c.angular == c.kick_speed == c.dribbler_rpm == 0
            for c in f.commands
        )
        return still and set(f.ids.tolist()) <= commanded

    always(between(frames, halt + 0.1), all_zero, "every command zero after HALT")
    always(
        between(frames, halt + 2.0),
        lambda f: speeds(f).max() < 0.05,
        "every robot braked to rest within 2 s",
        lambda f: f"{speeds(f).max():.2f} m/s",
    )
