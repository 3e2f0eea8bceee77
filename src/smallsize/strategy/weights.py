"""Adaptive play weights (CMDragons PlayBook::weight/credit, algorithms.md §1.3).

``w = w0 * 4^(succeeded - failed) * (4/3)^(completed - aborted)``: each outcome multiplies the
weight of the play it is credited to by Succeeded x4, Failed x1/4, Completed x4/3, Aborted x3/4.
The weight is kept as a running product and clamped after every update to
``[w0 * min_ratio, w0 * max_ratio]`` so that no play's weight vanishes (or swamps the rest) and a
long losing streak can be undone by a few wins; until the clamp bites it equals the formula. The
counts are kept alongside for the log and the debug view. A play with w0 = 0 stays at 0
(disabled).

Weights are saved as JSON (``save`` / ``load``); the play selector can also write them back as a
playbook file with the learned weights (the CMDragons ``running.plb``). Writing files is for the
caller at the edges (the match runner), never inside ``Team.step``.
"""

from __future__ import annotations

import json
import logging
import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from pathlib import Path

from smallsize.strategy.play import PlayStatus

__all__ = ["OUTCOME_FACTOR", "PlayWeights", "WeightRecord"]

log = logging.getLogger(__name__)

OUTCOME_FACTOR = {
    PlayStatus.SUCCEEDED: 4.0,
    PlayStatus.FAILED: 0.25,
    PlayStatus.COMPLETED: 4.0 / 3.0,
    PlayStatus.ABORTED: 0.75,
}
_FORMAT = "smallsize-play-weights"


@dataclass
class WeightRecord:
    """One play's prior, current weight and outcome counts."""

    w0: float
    weight: float
    succeeded: int = 0
    failed: int = 0
    completed: int = 0
    aborted: int = 0

    def formula(self) -> float:
        """The unclamped ``w0 * 4^(s-f) * (4/3)^(c-a)``."""
        return (
            self.w0
            * 4.0 ** (self.succeeded - self.failed)
            * (4.0 / 3.0) ** (self.completed - self.aborted)
        )


class PlayWeights:
    """Current weights of a playbook's plays, updated by credited outcomes."""

    def __init__(
        self,
        priors: Mapping[str, float],
        *,
        min_ratio: float = 4.0**-4,  # lowest weight / w0: 4 net failures deep
        max_ratio: float = 4.0**4,  # highest weight / w0: 4 net successes high
    ) -> None:
        if not 0 < min_ratio <= 1 <= max_ratio:
            raise ValueError("need 0 < min_ratio <= 1 <= max_ratio")
        self.min_ratio = min_ratio
        self.max_ratio = max_ratio
        self._rec: dict[str, WeightRecord] = {}
        for name, w0 in priors.items():
            w0 = float(w0)
            if not (math.isfinite(w0) and w0 >= 0):
                raise ValueError(f"prior weight of {name!r} must be a finite number >= 0")
            self._rec[name] = WeightRecord(w0, w0)

    def __contains__(self, name: object) -> bool:
        return name in self._rec

    def names(self) -> tuple[str, ...]:
        return tuple(self._rec)

    def weight(self, name: str) -> float:
        return self._rec[name].weight

    def prior(self, name: str) -> float:
        return self._rec[name].w0

    def record(self, name: str) -> WeightRecord:
        return self._rec[name]

    def as_dict(self) -> dict[str, float]:
        return {n: r.weight for n, r in self._rec.items()}

    def apply(self, name: str, status: PlayStatus) -> float:
        """Credit ``status`` to play ``name``; returns its new weight."""
        r = self._rec[name]
        st = PlayStatus(status)
        setattr(r, st.value, getattr(r, st.value) + 1)
        w = r.weight * OUTCOME_FACTOR[st]
        r.weight = min(max(w, r.w0 * self.min_ratio), r.w0 * self.max_ratio)
        return r.weight

    def reset(self) -> None:
        for r in self._rec.values():
            r.weight = r.w0
            r.succeeded = r.failed = r.completed = r.aborted = 0

    # Persistence ---------------------------------------------------------------------------

    def to_json(self) -> dict:
        return {
            "format": _FORMAT,
            "version": 1,
            "min_ratio": self.min_ratio,
            "max_ratio": self.max_ratio,
            "plays": {n: asdict(r) for n, r in self._rec.items()},
        }

    def save(self, path: str | Path) -> None:
        """Write the weights as JSON."""
        Path(path).write_text(json.dumps(self.to_json(), indent=2) + "\n", encoding="utf-8")

    def update_from_json(self, data: Mapping, source: str = "<json>") -> None:
        """Take the learned weights and counts of the plays this object knows from ``data``.

        The priors stay those of the current playbook; plays the data does not name keep their
        weights; names this playbook does not have are skipped with a log line.
        """
        if not isinstance(data, Mapping) or data.get("format") != _FORMAT:
            raise ValueError(f"{source}: not a play-weights file (format {_FORMAT!r})")
        plays = data.get("plays")
        if not isinstance(plays, Mapping):
            raise ValueError(f"{source}: 'plays' must be an object")
        for name, rec in plays.items():
            if name not in self._rec:
                log.info("%s: skipping weights of play %r, not in this playbook", source, name)
                continue
            if not isinstance(rec, Mapping):
                raise ValueError(f"{source}: play {name!r}: expected an object")
            w = rec.get("weight")
            number = isinstance(w, int | float) and not isinstance(w, bool)
            if not number or not math.isfinite(w) or w < 0:
                raise ValueError(f"{source}: play {name!r}: weight must be a number >= 0")
            r = self._rec[name]
            counts = {}
            for k in ("succeeded", "failed", "completed", "aborted"):
                v = rec.get(k, 0)
                if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                    raise ValueError(f"{source}: play {name!r}: {k} must be an integer >= 0")
                counts[k] = v
            r.weight = min(max(float(w), r.w0 * self.min_ratio), r.w0 * self.max_ratio)
            for k, v in counts.items():
                setattr(r, k, v)

    def set_weight(self, name: str, weight: float) -> None:
        """Set a learned weight directly (clamped), e.g. from a ``running.plb``."""
        r = self._rec[name]
        r.weight = min(max(float(weight), r.w0 * self.min_ratio), r.w0 * self.max_ratio)

    def load(self, path: str | Path) -> None:
        """Read weights written by `save`."""
        p = Path(path)
        try:
            data = json.loads(p.read_text(encoding="utf-8"))
        except json.JSONDecodeError as e:
            raise ValueError(f"{p}:{e.lineno}: not valid JSON ({e.msg})") from None
        self.update_from_json(data, str(p))
