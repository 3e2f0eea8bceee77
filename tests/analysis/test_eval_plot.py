"""smallsize eval-plot: the Fig. 5 picture of a situation, from a scenario file or a log."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from smallsize.analysis.eval_plot import (
    CARPET,
    CHOICE,
    MIN_SHARE,
    load_scenario,
    main,
    read_png,
    render,
    write_png,
)

SCENARIO = """
field = "division_b"
supporters = [3, 4]
kind = "any"
[ball]
pos = [0.5, -1.0]
[[ours]]
id = 0
pos = [-4.3, 0.0]
[[ours]]
id = 2
pos = [0.4, -1.0]
[[ours]]
id = 3
pos = [1.5, 1.5]
[[ours]]
id = 4
pos = [2.5, -2.0]
[[theirs]]
id = 0
pos = [4.3, 0.0]
[[theirs]]
id = 1
pos = [3.0, 0.5]
[[theirs]]
id = 2
pos = [1.5, -0.3]
"""

DATA = Path(__file__).resolve().parents[3] / "shared" / "data" / "grsim_vision_6s.log"


@pytest.fixture
def scenario(tmp_path):
    path = tmp_path / "situation.toml"
    path.write_text(SCENARIO)
    return path


def _px(x, y, scale, f):
    col = int((x + f.half_length + f.boundary_width_goal_line) * scale)
    row = int((f.half_width + f.boundary_width - y) * scale)
    return row, col


def test_png_round_trip(tmp_path):
    img = np.random.default_rng(0).integers(0, 256, (7, 11, 3), dtype=np.uint8)
    write_png(tmp_path / "x.png", img)
    assert np.array_equal(read_png(tmp_path / "x.png"), img)


def test_eval_plot_writes_a_field_sized_png_bright_where_the_field_is_good(
    scenario, tmp_path, capsys
):
    out = tmp_path / "fig5.png"
    assert main(["--scenario", str(scenario), "-o", str(out), "--scale", "40"]) == 0
    summary = json.loads(capsys.readouterr().out)
    img = read_png(out)
    sc = load_scenario(scenario)
    f = sc.world.field
    w = math.ceil((f.field_length + 2 * f.boundary_width_goal_line) * 40)
    h = math.ceil((f.field_width + 2 * f.boundary_width) * 40)
    assert img.shape == (h, w, 3) and summary["size"] == [w, h]
    # Render again to know the drawn values: the best cell is white, cells under 0.5 % of the
    # maximum are the carpet.
    _, choices, values = render(sc.world, sc.supporters, sc.kind, sc.passer, 40)
    assert set(choices) == {3, 4} and all(c.score > 0 for c in choices.values())
    iy, ix = np.unravel_index(np.argmax(values), values.shape)
    ny, nx = values.shape
    x = -f.half_length + (ix + 0.5) * f.field_length / nx
    y = -f.half_width + (iy + 0.5) * f.field_width / ny
    near = [(c.point, rid) for rid, c in choices.items()]
    far_from_marks = all(np.hypot(*(p - (x, y))) > 0.25 for p, _ in near)
    r, c = _px(x, y, 40, f)
    if far_from_marks:
        assert img[r, c].min() >= 250  # white at the maximum
    low = np.argwhere(values < MIN_SHARE * values.max())
    iy0, ix0 = low[len(low) // 2]
    x0 = -f.half_length + (ix0 + 0.5) * f.field_length / nx
    y0 = -f.half_width + (iy0 + 0.5) * f.field_width / ny
    r0, c0 = _px(x0, y0, 40, f)
    robots = [r.pos for r in (*sc.world.ours, *sc.world.theirs)]
    if all(np.hypot(*(p - (x0, y0))) > 0.2 for p in robots):
        assert tuple(img[r0, c0]) in (CARPET, (200, 200, 200), (235, 235, 235))
    # Plenty of the field drawn in gray, and a red line to each chosen point.
    gray = (img[..., 0] == img[..., 1]) & (img[..., 1] == img[..., 2]) & (img[..., 0] > 40)
    assert gray.mean() > 0.05
    red = np.all(img == CHOICE, axis=-1)
    for rid, ch in choices.items():
        rr, cc = _px(*ch.point, 40, f)
        assert red[max(rr - 6, 0) : rr + 7, max(cc - 6, 0) : cc + 7].any(), rid


def test_bad_scenarios_are_reported_not_raised(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(SCENARIO.replace("supporters = [3, 4]", "supporters = [9]"))
    assert main(["--scenario", str(bad), "-o", str(tmp_path / "x.png")]) == 1
    assert "supporters" in capsys.readouterr().err
    bad.write_text('field = "moon"\n[ball]\npos = [0, 0]\n')
    assert main(["--scenario", str(bad), "-o", str(tmp_path / "x.png")]) == 1
    assert "unknown field" in capsys.readouterr().err
    assert main(["--scenario", str(tmp_path / "missing.toml")]) == 1


@pytest.mark.skipif(not DATA.exists(), reason="shared grSim log not available")
def test_eval_plot_from_a_log(tmp_path, capsys):
    out = tmp_path / "log.png"
    # Blue has the kick-off in this recording: its supporters find spots; yellow's field is 0
    # (a blue robot stands on the ball, so every lane is blocked).
    assert main(["--log", str(DATA), "--time", "1.0", "--team", "blue", "-o", str(out)]) == 0
    summary = json.loads(capsys.readouterr().out)
    img = read_png(out)
    assert summary["size"] == [img.shape[1], img.shape[0]] == [660, 480]  # Division A at 50
    assert summary["max"] > 0.0
    assert any(c["score"] > 0 for c in summary["supporters"].values())
    assert main(["--log", str(DATA), "--time", "1.0", "--team", "yellow", "-o", str(out)]) == 0
    assert json.loads(capsys.readouterr().out)["max"] == 0.0
