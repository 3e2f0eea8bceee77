"""Perception against the simulator's ground truth, `realistic` preset (noise, 45 ms vision and
10 ms radio latency, missing ball detections). Each scenario is a few simulated seconds."""

from __future__ import annotations

import math

import numpy as np
import pytest

from smallsize.geom import FieldGeometry
from smallsize.perception import Perception
from smallsize.sim.simulator import Simulator
from smallsize.sim.truth import BLUE, YELLOW, TouchKind
from smallsize.world.command import RobotCommand

R = 0.0215


def make(blue=1, yellow=1, seed=1):
    sim = Simulator(
        FieldGeometry.division_a(),
        blue=blue,
        yellow=yellow,
        seed=seed,
        realism="realistic",
        auto_referee=False,
    )
    real = sim.realism
    # without a referee the simulator puts blue on +x: we (blue) defend +x
    per = Perception(
        BLUE,
        vision_latency=real.vision_latency,
        radio_latency=real.radio_latency,
        defend_positive_x=True,
    )
    return sim, per


def norm(v):
    """Vision frame -> ours (blue defends +x): turned by 180 degrees."""
    return -np.asarray(v, float)


def step(sim, per, cmds=None):
    per.record_commands(cmds or {}, t_sent=sim.t)
    out = sim.step(cmds or {})
    per.step(out.vision, now=out.t)
    return out


def put_ball_at_front(sim, rid, pos, heading):
    d = np.array([math.cos(heading), math.sin(heading)])
    sim.teleport_robot(BLUE, rid, pos, heading)
    sim.teleport_ball((*(np.asarray(pos) + d * (0.08 + R + 0.002)), R))


def test_robots_are_tracked_better_than_detected_and_predicted_through_the_latency():
    sim, per = make(blue=2, yellow=2, seed=3)
    slot = {(s.team, s.robot_id): i for i, s in enumerate(sim.slots)}
    truth = {}
    raw, est, vel, pred_err, stale_err = [], [], [], [], []
    preds = []
    for k in range(150):
        t = sim.t
        cmds = {
            BLUE: [
                RobotCommand(0, forward=1.2 * math.sin(1.5 * t), left=0.6, angular=1.0),
                RobotCommand(1, forward=1.5 if t % 1.0 < 0.5 else -0.5),
            ],
            YELLOW: [RobotCommand(0, left=1.0 * math.cos(2.0 * t)), RobotCommand(1)],
        }
        out = step(sim, per, cmds)
        tr = out.truth
        truth[round(out.t, 4)] = (tr.robot_pos.copy(), tr.robot_vel.copy())
        if k < 30:
            continue
        for p in out.vision:
            if p.HasField("detection"):
                pos, _ = truth[round(p.detection.t_capture, 4)]
                for r in p.detection.robots_blue:
                    i = slot[(BLUE, r.robot_id)]
                    raw.append(math.hypot(r.x / 1000 - pos[i, 0], r.y / 1000 - pos[i, 1]))
        cap = per.world_at_capture()
        pos, v = truth[round(cap.t_capture, 4)]
        for r in cap.ours:
            i = slot[(BLUE, r.robot_id)]
            est.append(np.linalg.norm(r.pos - norm(pos[i])))
            vel.append(np.linalg.norm(r.vel - norm(v[i])))
        w = per.world(out.t)
        preds.append((w.t, {r.robot_id: r.pos.copy() for r in w.ours}, cap))
    for t_pred, ours, cap in preds:
        key = round(round(t_pred / sim.frame_dt) * sim.frame_dt, 4)
        if key not in truth:
            continue
        pos, _ = truth[key]
        for rid, p in ours.items():
            i = slot[(BLUE, rid)]
            pred_err.append(np.linalg.norm(p - norm(pos[i])))
            stale_err.append(np.linalg.norm(cap.our_robot(rid).pos - norm(pos[i])))

    def rms(v):
        return float(np.sqrt(np.mean(np.square(v))))

    assert rms(est) < 0.8 * rms(raw)  # below the measurement noise
    assert rms(vel) < 0.08
    # the world we decide on is where our robots are when the next command acts, not where
    # the cameras saw them 55 ms before
    assert rms(pred_err) < 0.25 * rms(stale_err)
    assert rms(pred_err) < 0.01


def test_a_flat_kick_is_detected_within_three_frames_with_its_kicker():
    sim, per = make(blue=2, yellow=1, seed=4)
    sim.teleport_robot(YELLOW, 0, (-5.0, -4.0), 0.0)
    sim.teleport_robot(BLUE, 1, (-5.0, 4.0), 0.0)
    stand = {BLUE: [RobotCommand(0)]}
    for pos, heading, speed in (((1.0, 0.8), -0.7, 5.0), ((-2.0, -1.0), 2.4, 3.0)):
        for _ in range(3):  # a robot keeps its last command (kicker armed) for 0.1 s
            step(sim, per, stand)
        put_ball_at_front(sim, 0, pos, heading)
        for _ in range(25):
            step(sim, per, stand)
        n = len(per.kicks)
        first_after = None
        for _ in range(30):
            cmd = {BLUE: [RobotCommand(0, kick_speed=speed)]} if first_after is None else {}
            out = step(sim, per, cmd)
            if first_after is None and any(t.kind is TouchKind.KICK for t in out.truth.touches):
                first_after = out.t
                v_true = out.truth.ball_vel.copy()
            if len(per.kicks) > n:
                break
        assert first_after is not None and len(per.kicks) == n + 1
        kick = per.kicks[-1]
        frames = round((kick.t_detected - first_after) / sim.frame_dt) + 1
        assert frames <= 3
        assert kick.robot == (BLUE, 0) and not kick.chip
        assert kick.speed == pytest.approx(np.linalg.norm(v_true), abs=0.3)
        assert abs(kick.direction - math.atan2(v_true[1], v_true[0])) < 0.05
        # the world state (our frame) carries it while the ball moves
        w = per.world()
        assert w.kick is not None and w.kick.robot == (BLUE, 0)
        assert np.allclose(w.kick.vel[:2], -kick.vel[:2])


def first_touchdown(prev_pos, prev_vel):
    """Where a ball in free flight at the last frame before it landed met the ground (frames
    miss the landing, and on the next one the ball may be up on its first hop)."""
    a, b, c = 0.5 * 9.81, -prev_vel[2], R - prev_pos[2]
    t = (-b + math.sqrt(max(b * b - 4.0 * a * c, 0.0))) / (2.0 * a)
    return prev_pos[:2] + prev_vel[:2] * t


def chip_and_predict(sim, per, team, pos, heading, speed, angle):
    """Chip from (team, robot 0) and return (the kick event at the first frame 0.15 s after
    the kick, the true touchdown, the cameras that saw the ball in those 0.15 s, |z| errors
    of the world's ball while it flies)."""
    other = YELLOW if team == BLUE else BLUE
    sim.teleport_robot(other, 0, (-5.0, -4.0), 0.0)
    d = np.array([math.cos(heading), math.sin(heading)])
    sim.teleport_robot(team, 0, pos, heading)
    sim.teleport_ball((*(np.asarray(pos) + d * (0.08 + R + 0.002)), R))
    for _ in range(25):
        step(sim, per)
    cmd = {team: [RobotCommand(0, kick_speed=speed, kick_angle_deg=angle)]}
    t_kick = touchdown = kick = prev = None
    cams, z_err = set(), []
    for _ in range(80):
        out = step(sim, per, cmd if t_kick is None else {})
        tr = out.truth
        if t_kick is None and any(t.kind is TouchKind.CHIP for t in tr.touches):
            t_kick = tr.touches[0].t
        if t_kick is None:
            continue
        for p in out.vision:
            det = p.detection
            if p.HasField("detection") and len(det.balls) and det.t_capture <= t_kick + 0.15:
                cams.add(det.camera_id)
        if touchdown is None:
            if prev is not None and (tr.ball_vel[2] > prev[1][2] or tr.ball_pos[2] <= R):
                touchdown = first_touchdown(*prev)
            flying = tr.ball_pos[2] > R + 1e-4
            prev = (tr.ball_pos.copy(), tr.ball_vel.copy()) if flying else None
        if kick is None and per.t_capture >= t_kick + 0.15 - 1e-6:
            assert per.kicks, "no kick detected within 0.15 s"
            kick = per.kicks[-1]
            if kick.chip:
                # the flight in the world state: in the air, chipped
                w = per.world_at_capture()
                assert w.ball.chipped and w.ball.pos[2] > 0.1
                assert w.ball_trajectory.chipped
        if kick is not None and kick.chip and touchdown is None and prev is not None:
            w = per.world(out.t, lookahead=0.0)
            z_err.append(abs(w.ball.pos[2] - tr.ball_pos[2]))
        if kick is not None and touchdown is not None:
            break
    assert t_kick is not None and touchdown is not None and kick is not None
    return kick, touchdown, cams, z_err


# Our chips (perception knows the order: speed and elevation): anywhere on the field, seen by
# several cameras, by one camera nearly above the ball, or flying straight at a far camera
# (its image hardly moves at first and no new ball track starts).
OUR_CHIPS = {
    "four cameras": (2, (0.3, 0.2), -0.6, 3.0, 45.0, 4),
    "one camera, across": (2, (1.2, 1.0), -0.6, 3.0, 45.0, 1),
    "one camera, sideways": (1, (-1.5, -0.8), 2.6, 2.5, 50.0, 1),
    "below camera 2": (3, (-3.05, -2.2), 0.3, 2.1, 52.0, 1),
    "below camera 1": (4, (2.8, -2.4), 2.9, 2.7, 38.0, 1),
    "below camera 0": (5, (3.1, 2.15), -0.45, 2.7, 50.0, 1),
    "below camera 3, steep": (6, (-2.9, 2.3), -1.2, 2.4, 60.0, 1),
    "at a far camera": (7, (0.86, 1.38), 0.18, 2.6, 57.0, 1),
}


@pytest.mark.parametrize(
    "seed, pos, heading, speed, angle, n_cams", OUR_CHIPS.values(), ids=OUR_CHIPS
)
def test_our_chip_is_recognised_and_its_touchdown_predicted_from_150_ms_of_flight(
    seed, pos, heading, speed, angle, n_cams
):
    sim, per = make(blue=1, yellow=1, seed=seed)
    kick, touchdown, cams, z_err = chip_and_predict(sim, per, BLUE, pos, heading, speed, angle)
    assert len(cams) == n_cams  # the geometry this case is about
    assert kick.chip and kick.robot == (BLUE, 0)
    err = float(np.linalg.norm(kick.touchdown[1] - touchdown))
    assert err < 0.15
    # the uncertainty it reports is honest, and within the 0.15 m it is held to
    assert err < 3.0 * kick.touchdown_sigma + 0.01 and kick.touchdown_sigma < 0.15
    # its height while it flies
    assert np.mean(z_err) < 0.05 and max(z_err) < 0.1


def test_their_chip_is_predicted_from_vision_alone():
    # seen by two cameras: the flight's height is in the data
    sim, per = make(blue=1, yellow=1, seed=8)
    kick, touchdown, cams, _ = chip_and_predict(sim, per, YELLOW, (0.4, 0.3), 1.2, 2.6, 48.0)
    assert len(cams) >= 2 and kick.chip and kick.robot == (YELLOW, 0)
    err = float(np.linalg.norm(kick.touchdown[1] - touchdown))
    assert err < 0.15
    assert err < 3.0 * kick.touchdown_sigma + 0.01


def test_their_chip_below_one_camera_reports_its_larger_uncertainty():
    # One camera nearly above the ball sees little of its height in 0.15 s and nothing tells
    # the kick's speed and elevation: the prediction says how unsure it is.
    sim, per = make(blue=1, yellow=1, seed=9)
    kick, touchdown, cams, _ = chip_and_predict(sim, per, YELLOW, (2.8, -2.4), 2.9, 2.7, 38.0)
    assert len(cams) == 1 and kick.chip
    err = float(np.linalg.norm(kick.touchdown[1] - touchdown))
    assert err < 3.0 * kick.touchdown_sigma + 0.01
    assert kick.touchdown_sigma > 0.05


def test_a_rolling_ball_is_tracked_with_its_velocity():
    sim, per = make(blue=0, yellow=1, seed=2)
    sim.teleport_robot(YELLOW, 0, (-5.0, -4.0), 0.0)
    sim.teleport_ball((-3.0, -1.0, R), (2.0, 1.0, 0.0))
    truth = {}
    perr, verr = [], []
    for k in range(120):
        out = step(sim, per)
        truth[round(out.t, 4)] = (out.truth.ball_pos.copy(), out.truth.ball_vel.copy())
        if k < 20:
            continue
        cap = per.world_at_capture()
        p, v = truth[round(cap.t_capture, 4)]
        perr.append(np.linalg.norm(cap.ball.pos[:2] - norm(p[:2])))
        verr.append(np.linalg.norm(cap.ball.vel[:2] - norm(v[:2])))
    assert float(np.sqrt(np.mean(np.square(verr)))) < 0.1
    assert float(np.sqrt(np.mean(np.square(perr)))) < 0.003
    # where it stops: the rolling model from the current state, against the simulator's
    traj = per.world_at_capture().ball_trajectory
    for _ in range(400):
        out = step(sim, per)
    # (a velocity error of 0.03 m/s moves the stop of a 1.5 m/s ball by 0.13 m)
    assert np.linalg.norm(traj.stop_position - norm(out.truth.ball_pos[:2])) < 0.15


def test_the_world_is_team_normalized_from_the_referee_side():
    sim, per = make(blue=1, yellow=1, seed=5)
    sim.teleport_robot(BLUE, 0, (2.0, 1.0), 0.0)
    sim.teleport_robot(YELLOW, 0, (-2.0, -1.0), 0.0)
    for _ in range(10):
        step(sim, per)
    per.set_side_from_referee(blue_team_on_positive_half=True)
    w = per.world_at_capture()
    assert w.our_robot(0).pos[0] == pytest.approx(-2.0, abs=0.01)  # our half is -x
    assert w.their_robot(0).pos[0] == pytest.approx(2.0, abs=0.01)
    per.set_side_from_referee(blue_team_on_positive_half=False)
    assert per.world_at_capture().our_robot(0).pos[0] == pytest.approx(2.0, abs=0.01)


# ----- their chips: what their kickers showed before -----------------------------------------

THEIR_CHIP_DEG = 55.0  # the opponent's chip plate (perception is never told)


def kick_flat(sim, per, team, pos, heading, speed):
    """A flat kick by (team, robot 0); steps until its analysis is over. The kick event."""
    other = YELLOW if team == BLUE else BLUE
    sim.teleport_robot(other, 0, (-5.0, -4.0), 0.0)
    d = np.array([math.cos(heading), math.sin(heading)])
    sim.teleport_robot(team, 0, pos, heading)
    sim.teleport_ball((*(np.asarray(pos) + d * (0.08 + R + 0.002)), R))
    for _ in range(25):
        step(sim, per)
    n = per.counters["kicks_detected"]
    cmd = {team: [RobotCommand(0, kick_speed=speed)]}
    kicked = False
    for _ in range(40):
        out = step(sim, per, {} if kicked else cmd)
        kicked = kicked or any(t.kind is TouchKind.KICK for t in out.truth.touches)
    assert kicked and per.counters["kicks_detected"] == n + 1
    return per.kicks[-1]


def land(sim, per):
    """Step until perception has seen the chip in flight come down."""
    n = per.counters["chips_landed"]
    for _ in range(60):
        step(sim, per)
        if per.counters["chips_landed"] > n:
            return
    raise AssertionError("the chip never landed")


def watch_their_play(sim, per):
    """What perception sees of the opponent before the chips under test: three passes and
    one chip that all four cameras see."""
    for pos, heading, speed in (
        ((1.0, -0.5), 2.2, 4.0),
        ((-1.5, 1.0), -0.4, 3.0),
        ((0.5, 1.2), -2.0, 3.5),
    ):
        assert not kick_flat(sim, per, YELLOW, pos, heading, speed).chip
    kick, touchdown, cams, _ = chip_and_predict(
        sim, per, YELLOW, (0.3, 0.2), -0.6, 3.0, THEIR_CHIP_DEG
    )
    assert len(cams) == 4 and kick.chip
    land(sim, per)
    # what it learned of their kickers: the elevation, and that they kick straight
    angle, sd = per.ball.chip_angle(YELLOW)
    assert abs(math.degrees(angle) - THEIR_CHIP_DEG) < 1.0 and sd < math.radians(3.0)
    assert per.ball.kick_direction_sigma(YELLOW) < 0.05


# One camera only, nearly above the ball, or straight at a far camera: vision alone cannot tell
# a faster, higher flight from a slower, lower one in 0.15 s; their kickers' elevation and
# straightness, seen in their earlier kicks, can.
THEIR_HARD_CHIPS = {
    k: OUR_CHIPS[k] for k in ("one camera, across", "below camera 1", "at a far camera")
}


@pytest.mark.parametrize(
    "seed, pos, heading, speed, angle, n_cams", THEIR_HARD_CHIPS.values(), ids=THEIR_HARD_CHIPS
)
def test_their_chip_seen_by_one_camera_is_predicted_once_their_kickers_were_seen(
    seed, pos, heading, speed, angle, n_cams
):
    sim, per = make(blue=1, yellow=1, seed=seed)
    watch_their_play(sim, per)
    deg = THEIR_CHIP_DEG + 0.7  # this robot's plate, a little off the team's
    kick, touchdown, cams, z_err = chip_and_predict(sim, per, YELLOW, pos, heading, speed, deg)
    assert len(cams) == n_cams == 1
    assert kick.chip and kick.robot == (YELLOW, 0)
    err = float(np.linalg.norm(kick.touchdown[1] - touchdown))
    assert err < 0.15
    assert err < 3.0 * kick.touchdown_sigma + 0.01
    assert np.mean(z_err) < 0.05
    # and their flat kicks stay flat
    assert not kick_flat(sim, per, YELLOW, (-2.0, -1.0), 2.4, 3.0).chip


def test_their_chip_straight_at_a_far_camera_is_recognised_without_a_kick_order():
    # Its image creeps away from the kicker too slowly to call a kick, and no new ball track
    # starts: the ball leaving the kicker's face is watched until its flight shows.
    seed, pos, heading, speed, angle, _ = OUR_CHIPS["at a far camera"]
    sim, per = make(blue=1, yellow=1, seed=seed)
    kick, touchdown, cams, _ = chip_and_predict(sim, per, YELLOW, pos, heading, speed, angle)
    assert cams == {0}
    assert kick.chip and kick.robot == (YELLOW, 0)
    assert kick.t_chip_detected - kick.t <= 0.15
    # nothing known of their kickers yet: unsure, and it says so
    err = float(np.linalg.norm(kick.touchdown[1] - touchdown))
    assert err < 3.0 * kick.touchdown_sigma + 0.01


def test_a_ball_pushed_slowly_off_their_robot_is_no_kick():
    sim, per = make(blue=1, yellow=1, seed=12)
    sim.teleport_robot(BLUE, 0, (-5.0, -4.0), 0.0)
    pos, heading = np.array([1.0, 1.4]), 0.2  # toward camera 0, as the far-camera chip
    d = np.array([math.cos(heading), math.sin(heading)])
    sim.teleport_robot(YELLOW, 0, pos, heading)
    ball = pos + d * (0.08 + R + 0.002)
    sim.teleport_ball((*ball, R))
    for _ in range(25):
        step(sim, per)
    sim.teleport_ball((*ball, R), (*(0.7 * d), 0.0))  # leaves the face at 0.7 m/s
    for _ in range(40):
        step(sim, per)
    # watched as a possible chip at a far camera, then let go: it rolls, no kick
    assert per.counters["slow_departures"] == 1
    assert per.counters["kicks_detected"] == 0 and not per.kicks
    w = per.world_at_capture()
    assert not w.ball.chipped and np.linalg.norm(w.ball.vel[:2]) > 0.3


def test_a_ball_placed_where_cameras_overlap_is_one_ball():
    # each camera starts its own track of a ball that appears out of nowhere: one ball, not two
    sim, per = make(blue=0, yellow=1, seed=13)
    sim.teleport_robot(YELLOW, 0, (-5.0, -4.0), 0.0)
    for place in ((0.1, 0.1), (-0.2, 0.3), (0.3, -0.1)):
        sim.teleport_ball((*place, R))
        for _ in range(40):
            step(sim, per)
        assert per.ball.candidates() == []
        assert np.linalg.norm(per.world_at_capture().ball.pos[:2] - norm(place)) < 0.01
