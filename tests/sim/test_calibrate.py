"""smallsize calibrate one-touch: the least-squares fit, simulated redirects, the team config."""

import json
import math

import numpy as np
import pytest

from smallsize.evaluation.one_touch_config import (
    TeamConfigError,
    load_one_touch_params,
    write_one_touch_params,
)
from smallsize.sim.calibrate import (
    RedirectSample,
    SimPlan,
    evaluate_fit,
    fit_one_touch,
    main,
    predict_v1,
    simulate_redirects,
)


def synthetic(n, beta, gamma, gain=1.0, noise=0.0, seed=0):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        a = rng.uniform(-math.pi, math.pi)
        come = a + rng.uniform(-1.0, 1.0)
        v0 = -rng.uniform(1.5, 4.0) * np.array([math.cos(come), math.sin(come)])
        k = rng.uniform(2.0, 6.5)
        v1 = predict_v1(v0, a, k, beta, gamma, gain) + rng.normal(0.0, noise, 2)
        out.append(RedirectSample(v0, v1, a, k))
    return out


def test_fit_recovers_known_coefficients_exactly():
    fit = fit_one_touch(synthetic(20, 0.23, 0.61))
    assert fit.beta == pytest.approx(0.23, abs=1e-12)
    assert fit.gamma == pytest.approx(0.61, abs=1e-12)
    assert fit.rms < 1e-12 and fit.max_dir_err_deg < 1e-9
    gained = fit_one_touch(synthetic(20, 0.1, 0.5, gain=0.8), fit_kick_gain=True)
    assert (gained.beta, gained.gamma, gained.kick_gain) == pytest.approx((0.1, 0.5, 0.8))


def test_fit_with_noise_and_the_papers_values():
    fit = fit_one_touch(synthetic(200, 0.1, 0.5, noise=0.05, seed=3))
    assert fit.beta == pytest.approx(0.1, abs=0.02) and fit.gamma == pytest.approx(0.5, abs=0.02)
    assert fit.rms == pytest.approx(0.05 * math.sqrt(2), rel=0.2)


def test_fit_needs_varied_samples():
    with pytest.raises(ValueError):
        fit_one_touch(synthetic(1, 0.1, 0.5)[:0])


def test_model_matches_the_aiming_skill():
    one_touch_aim = pytest.importorskip("smallsize.skills.one_touch_aim")
    params = one_touch_aim.OneTouchParams(beta=0.3, gamma=0.4)
    v0, a, k = np.array([-2.0, 1.0]), 0.4, 5.0
    assert predict_v1(v0, a, k, 0.3, 0.4) == pytest.approx(
        one_touch_aim.redirect_velocity(v0, a, k, params)
    )


def test_simulated_redirects_fit_the_model():
    samples, failed = simulate_redirects(24, seed=5, plan=SimPlan(speeds=(2.0, 4.0)))
    assert len(samples) == 24 and failed <= 2
    fit = fit_one_touch(samples[:16])
    held = evaluate_fit(samples[16:], fit.beta, fit.gamma)
    # The simulator's face contact damps and reflects; fitted values (seed 0, 96 kicks):
    # beta ~ 0.45, gamma ~ 0.32.
    assert 0.3 < fit.beta < 0.6 and 0.2 < fit.gamma < 0.45
    assert float(np.mean(np.abs(held.dir_err_deg))) < 2.5
    for s in samples:  # the ball came at the robot's front and left forwards
        rh = np.array([math.cos(s.heading), math.sin(s.heading)])
        assert s.v0 @ rh < 0 < s.v1 @ rh


def test_config_write_keeps_the_rest_and_reads_back(tmp_path):
    path = tmp_path / "config" / "team.toml"
    path.parent.mkdir()
    path.write_text(
        'name = "smallsize"\n\n[navigation]\nmax_speed = 2.5\n\n'
        "[one_touch]\nbeta = 0.1\ngamma = 0.5\n\n[one_touch.calibration]\nsamples = 3\n"
        "\n[shoot]\nbeta = 0.9\n"
    )
    write_one_touch_params(path, 0.42, 0.31, {"samples": 96, "source": "simulator"})
    assert load_one_touch_params(path) == {"beta": 0.42, "gamma": 0.31}
    import tomllib

    data = tomllib.loads(path.read_text())
    assert data["name"] == "smallsize" and data["navigation"]["max_speed"] == 2.5
    assert data["shoot"]["beta"] == 0.9
    assert data["one_touch"]["calibration"] == {"samples": 96, "source": "simulator"}
    # A new file is created with its folder.
    fresh = tmp_path / "new" / "team.toml"
    write_one_touch_params(fresh, 0.2, 0.6)
    assert load_one_touch_params(fresh) == {"beta": 0.2, "gamma": 0.6}


def test_config_errors_are_clear(tmp_path):
    assert load_one_touch_params(tmp_path / "none.toml", missing_ok=True) == {}
    with pytest.raises(FileNotFoundError):
        load_one_touch_params(tmp_path / "none.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[one_touch]\nbeta = 'x'\ngamma = 0.5\n")
    with pytest.raises(TeamConfigError, match="beta must be a finite number"):
        load_one_touch_params(bad)
    bad.write_text("[one_touch\n")
    with pytest.raises(TeamConfigError):
        load_one_touch_params(bad)
    with pytest.raises(TeamConfigError, match="malformed"):
        write_one_touch_params(bad, 0.1, 0.5)


def test_calibrate_command_writes_the_team_config(tmp_path, capsys):
    cfg = tmp_path / "team.toml"
    rc = main(["one-touch", "--kicks", "12", "--seed", "2", "--config", str(cfg), "--json"])
    assert rc == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    params = load_one_touch_params(cfg)
    assert params == pytest.approx({"beta": summary["beta"], "gamma": summary["gamma"]}, abs=1e-4)
    assert summary["samples"] == 12 and summary["heldout_samples"] == 3
    one_touch_aim = pytest.importorskip("smallsize.skills.one_touch_aim")
    assert one_touch_aim.OneTouchParams(**params).beta == params["beta"]
    # Usage errors are return codes, not exceptions.
    assert main(["one-touch", "--log", str(tmp_path / "x.log")]) == 1
    assert main(["volley"]) == 2


def _redirect_log(path, kicks: int, kick_speed: float) -> None:
    """A vision log of a robot redirecting balls rolled at it (perfect cameras)."""
    from smallsize.geom import FieldGeometry
    from smallsize.io.logfile import LogWriter, MessageType
    from smallsize.sim.simulator import BLUE, Simulator
    from smallsize.world.command import RobotCommand

    sim = Simulator(FieldGeometry.division_b(), blue=1, yellow=0, seed=0, auto_referee=False)
    rng = np.random.default_rng(1)
    contact = sim.slots[0].spec.center_to_dribbler + 0.0215
    roll = abs(sim.field.ball_model.acc_roll)
    with LogWriter(path) as log:
        for _ in range(kicks):
            a = rng.uniform(-math.pi, math.pi)
            come = a + math.radians(rng.uniform(-45, 45))
            d = np.array([math.cos(come), math.sin(come)])
            start = contact * np.array([math.cos(a), math.sin(a)]) + d
            v = math.sqrt(rng.uniform(2.0, 3.5) ** 2 + 2 * roll)
            sim.teleport_robot(BLUE, 0, (0.0, 0.0), a)
            sim.teleport_ball((*start, 0.0215), (*(-v * d), 0.0))
            for _ in range(80):
                out = sim.step({BLUE: [RobotCommand(0, kick_speed=kick_speed)]})
                for pkt in out.vision:
                    log.write(int(out.t * 1e9) + 10**9, MessageType.SSL_VISION_2014, pkt)


def test_calibrate_from_a_log_of_redirects(tmp_path, capsys):
    path = tmp_path / "redirects.log"
    _redirect_log(path, 8, 4.0)
    rc = main(
        [
            "one-touch",
            "--log",
            str(path),
            "--team",
            "blue",
            "--kick-speed",
            "4.0",
            "--no-write",
            "--json",
            "--holdout",
            "0",
        ]
    )
    assert rc == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["samples"] >= 6  # one per redirect, no duplicates
    assert summary["samples"] <= 8
    assert 0.2 < summary["beta"] < 0.7 and 0.2 < summary["gamma"] < 0.6
    assert summary["dir_err_deg_mean"] < 5.0  # tracked velocities: a little noisier
