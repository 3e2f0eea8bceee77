"""The one error type of the playbook language: where it went wrong and what was expected."""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = ["PlayParseError", "did_you_mean"]


class PlayParseError(ValueError):
    """A play or playbook file that cannot be used.

    ``str(err)`` starts with ``"<file>:<line>: <message>"`` (the form editors and compilers use),
    followed, when the offending source line is known, by that line and a caret under the column.
    """

    def __init__(
        self,
        message: str,
        file: str,
        line: int,
        col: int | None = None,
        source_line: str | None = None,
    ) -> None:
        self.message = message
        self.file = str(file)
        self.line = line
        self.col = col
        self.source_line = source_line
        super().__init__(self._render())

    @property
    def location(self) -> str:
        """``"<file>:<line>"``."""
        return f"{self.file}:{self.line}"

    def _render(self) -> str:
        text = f"{self.location}: {self.message}"
        if self.source_line is not None and self.source_line.strip():
            text += f"\n    {self.source_line.rstrip()}"
            if self.col is not None and self.col >= 1:
                text += "\n    " + " " * (self.col - 1) + "^"
        return text


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    """``"; did you mean 'x'?"`` for the closest choice, or ``""`` when nothing is close."""
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return f"; did you mean '{close[0]}'?" if close else ""
