"""The tracker on the two shared grSim recordings (../shared/data)."""

from __future__ import annotations

import os
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest

from smallsize.io.logfile import LogReader, MessageType
from smallsize.perception import BLUE, YELLOW, Perception

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(os.environ.get("SMALLSIZE_DATA", ROOT.parent / "shared" / "data"))
CLEAN = DATA / "grsim_vision_6s.log"
NOISY = DATA / "grsim_vision_6s_noise.log"


def packets(path: Path):
    with LogReader(path) as log:
        return [m for _, m in log.messages(types={MessageType.SSL_VISION_2014})]


def track(path: Path):
    """Run the log; per frame: (capture time, {(team, id): (pos, vel)})."""
    per = Perception(BLUE)
    frames = []
    for msg in packets(path):
        if per.process(msg):
            w = per.world_at_capture()
            robots = {(BLUE, r.robot_id): (r.pos, r.vel) for r in w.ours}
            robots.update({(YELLOW, r.robot_id): (r.pos, r.vel) for r in w.theirs})
            frames.append((w.t_capture, robots))
    per.flush()
    return per, frames


def raw_positions(path: Path):
    """(team, id) -> {capture time: (x, y)} from the detections themselves."""
    out: dict = defaultdict(dict)
    for msg in packets(path):
        det = msg.detection
        for team, robots in ((YELLOW, det.robots_yellow), (BLUE, det.robots_blue)):
            for r in robots:
                out[(team, r.robot_id)][round(det.t_capture, 4)] = (r.x / 1000, r.y / 1000)
    return out


@pytest.fixture(scope="module")
def clean():
    return track(CLEAN)


@pytest.fixture(scope="module")
def noisy():
    return track(NOISY)


@pytest.mark.parametrize("which", ["clean", "noisy"])
def test_every_robot_is_tracked_through_the_whole_log(which, request):
    per, frames = request.getfixturevalue(which)
    assert per.counters["internal_error"] == 0
    seen = defaultdict(list)
    for t, robots in frames:
        for key in robots:
            seen[key].append(t)
    assert len(seen) == 22  # 11 per team
    t_end = frames[-1][0]
    for key, times in seen.items():
        times = np.array(times)
        assert times[0] - frames[0][0] < 0.05, key  # from the start
        gaps = np.diff(np.r_[times, t_end])
        assert gaps.max() <= 0.1 + 1e-6, (key, gaps.max())


@pytest.mark.parametrize("which", ["clean", "noisy"])
def test_tracked_positions_follow_the_robots(which, request):
    _, frames = request.getfixturevalue(which)
    truth = raw_positions(CLEAN)  # the noise-free recording is the same scripted run
    seen = raw_positions(NOISY if which == "noisy" else CLEAN)
    errs, raw_errs = [], []
    for t, robots in frames[30:]:
        for key, (pos, _) in robots.items():
            p = truth[key].get(round(t, 4))
            q = seen[key].get(round(t, 4))
            if p is not None and q is not None:
                errs.append(np.hypot(pos[0] - p[0], pos[1] - p[1]))
                raw_errs.append(np.hypot(q[0] - p[0], q[1] - p[1]))
    rms = float(np.sqrt(np.mean(np.square(errs))))
    if which == "clean":
        assert rms < 0.001
    else:  # better than the detections it is made of
        assert rms < 0.8 * float(np.sqrt(np.mean(np.square(raw_errs))))


def test_standing_robots_in_the_noisy_log_have_velocities_below_5_cm_per_s(noisy):
    _, frames = noisy
    raw = raw_positions(CLEAN)
    # the robots that never move (in the noise-free recording of the same run)
    standing = {
        key
        for key, series in raw.items()
        if np.ptp(np.array(list(series.values())), axis=0).max() < 0.002
    }
    assert len(standing) >= 15
    t0 = frames[0][0]
    speeds = [
        np.hypot(*robots[key][1])
        for t, robots in frames
        if t - t0 > 0.5  # the filters converge on the first frames
        for key in standing
        if key in robots
    ]
    assert len(speeds) > 15 * 300
    assert max(speeds) < 0.05


@pytest.mark.parametrize("which", ["clean", "noisy"])
def test_the_kick_is_detected_with_its_kicker(which, request):
    per, frames = request.getfixturevalue(which)
    t0 = frames[0][0]
    assert len(per.kicks) == 1
    kick = per.kicks[0]
    assert kick.robot == (BLUE, 0)
    assert 1.3 <= kick.t - t0 <= 1.8  # the script kicks at about 1.4-1.6 s
    assert not kick.chip
    assert abs(kick.direction) < 0.1  # blue 0 drives and kicks along +x
    assert 2.5 < kick.speed < 6.5
