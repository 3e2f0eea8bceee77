"""The one-touch model's calibrated coefficients in the team configuration file (TOML).

`smallsize calibrate one-touch` writes them; the one-touch aiming skill reads them:

    [one_touch]
    beta = 0.31            # damping of the ball's velocity along the face
    gamma = 0.52           # share of the ball's velocity reflected by the face

    [one_touch.calibration]  # how they were obtained (not read by the skill)
    samples = 96
    ...

    params = OneTouchParams(**load_one_touch_params("config/team.toml"))

Only this module reads or writes the [one_touch] section; everything else in the file is kept
as it is when the section is rewritten.
"""

from __future__ import annotations

import math
import os
import re
import tomllib
from pathlib import Path
from typing import Any

__all__ = [
    "DEFAULT_CONFIG",
    "SECTION",
    "load_one_touch_params",
    "write_one_touch_params",
]

DEFAULT_CONFIG = Path("config") / "team.toml"
SECTION = "one_touch"
_HEADER = re.compile(r"^\s*\[\[?\s*([A-Za-z0-9_.\-\"' ]+?)\s*\]\]?\s*(#.*)?$")


class TeamConfigError(ValueError):
    """A team configuration file that cannot be used (which file, what is wrong)."""


def load_one_touch_params(
    path: str | os.PathLike[str] = DEFAULT_CONFIG, missing_ok: bool = False
) -> dict[str, float]:
    """{"beta": ..., "gamma": ...} from the [one_touch] section of a team configuration.

    missing_ok: return {} when the file or the section does not exist (then the skill keeps
    its defaults). Raises TeamConfigError for a malformed file or out-of-range values.
    """
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text())
    except FileNotFoundError:
        if missing_ok:
            return {}
        raise
    except tomllib.TOMLDecodeError as e:
        raise TeamConfigError(f"{p}: {e}") from None
    section = data.get(SECTION)
    if section is None:
        if missing_ok:
            return {}
        raise TeamConfigError(f"{p}: no [{SECTION}] section")
    if not isinstance(section, dict):
        raise TeamConfigError(f"{p}: [{SECTION}] must be a table")
    out: dict[str, float] = {}
    for name in ("beta", "gamma"):
        if name not in section:
            raise TeamConfigError(f"{p}: [{SECTION}] needs {name}")
        v = section[name]
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise TeamConfigError(f"{p}: [{SECTION}] {name} must be a finite number, got {v!r}")
        if not -0.5 <= float(v) <= 2.0:
            raise TeamConfigError(f"{p}: [{SECTION}] {name} = {v} is outside [-0.5, 2]")
        out[name] = float(v)
    return out


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"cannot write {v} to TOML")
        return repr(round(v, 6))
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write a {type(v).__name__} to TOML")


def _section_of(line: str) -> str | None:
    m = _HEADER.match(line)
    if not m:
        return None
    return m.group(1).strip().strip("\"'")


def write_one_touch_params(
    path: str | os.PathLike[str],
    beta: float,
    gamma: float,
    calibration: dict[str, Any] | None = None,
) -> Path:
    """Write (or replace) the [one_touch] section (and [one_touch.calibration]) of `path`,
    keeping the rest of the file. Creates the file and its folder when needed."""
    p = Path(path)
    old = p.read_text() if p.exists() else ""
    if old:
        try:
            tomllib.loads(old)
        except tomllib.TOMLDecodeError as e:
            raise TeamConfigError(f"{p}: will not rewrite a malformed file: {e}") from None
    kept: list[str] = []
    inside = False
    for line in old.splitlines():
        name = _section_of(line)
        if name is not None:
            inside = name == SECTION or name.startswith(SECTION + ".")
        if not inside:
            kept.append(line)
    while kept and not kept[-1].strip():
        kept.pop()
    block = [
        f"[{SECTION}]",
        f"beta = {_toml_value(float(beta))}  # damping of the ball's velocity along the face",
        f"gamma = {_toml_value(float(gamma))}  # share of the ball's velocity reflected",
    ]
    if calibration:
        block += ["", f"[{SECTION}.calibration]"]
        block += [f"{k} = {_toml_value(v)}" for k, v in calibration.items()]
    text = "\n".join([*kept, *([""] if kept else []), *block]) + "\n"
    check = tomllib.loads(text)[SECTION]
    if abs(check["beta"] - float(beta)) > 1e-5 or abs(check["gamma"] - float(gamma)) > 1e-5:
        raise TeamConfigError(f"{p}: the rewritten [{SECTION}] does not read back")
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(text)
    return p
