"""Typed exceptions. Every message is one line that names the field and the allowed range."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


def one_line(text: str) -> str:
    """``text`` with line breaks escaped, so that a message stays on one line."""
    return str(text).replace("\r", "\\r").replace("\n", "\\n")


def warning_line(message: object) -> str:
    """A warning's message as one line, as the command line prints it after ``warning:`` and
    the web API answers it (``warnings``)."""
    return " ".join(str(message).split())


def did_you_mean(name: str, choices: Iterable[str]) -> str:
    """``"did you mean 'duration'?"`` for the closest of ``choices`` (difflib), else the list."""
    known = sorted({str(c) for c in choices})
    close = difflib.get_close_matches(str(name), known, n=1, cutoff=0.6)
    if close:
        return f"did you mean {close[0]!r}?"
    return f"allowed: {', '.join(known)}" if known else "no keys allowed here"


class TractiveError(ValueError):
    """Base class of all errors raised by tractive for bad input."""


class ParameterError(TractiveError):
    """A parameter is missing, malformed or outside its allowed range.

    ``field`` names the parameter (dotted for nested keys, e.g. ``simulation.duration``);
    ``where`` optionally names the file and line it came from (``"s.toml, line 12"``). The
    message is ``"{where}: {field}: {message}"`` on one line.
    """

    def __init__(self, field: str, message: str, where: str | None = None) -> None:
        self.field = one_line(field)
        self.where = one_line(where) if where else where
        self.message = one_line(message)
        prefix = f"{self.where}: " if self.where else ""
        super().__init__(f"{prefix}{self.field}: {self.message}")


class UnknownPresetError(TractiveError):
    """A preset name (vehicle, route, cycle, energy chain) is not known."""

    def __init__(self, kind: str, name: str, known: list[str]) -> None:
        self.kind = kind
        self.name = name
        super().__init__(
            one_line(f"{kind}: unknown preset {name!r}; choose one of {', '.join(known)}")
        )


class InfeasibleError(TractiveError):
    """The requested motion is physically impossible (e.g. a grade the vehicle cannot climb).

    The message starts with the input it is about (``"grade: bus cannot climb 30.0 %"``):
    :attr:`field` (None when it does not)."""

    @property
    def field(self) -> str | None:
        """The input the message starts with (``grade``, ``to_speed``), or None."""
        head = str(self).split(":", 1)[0]
        return head if head.isidentifier() else None


class PlausibilityWarning(UserWarning):
    """A value lies far outside the range known for real vehicles of its kind (often a unit
    mistake: 85 W meant as 85 kW). See :mod:`tractive.plausibility` for the ranges and sources."""


class RoundedInputWarning(UserWarning):
    """An input was rounded to what the computation can do, and the result is for the rounded
    value (e.g. a microsimulation duration that is not a whole number of time steps)."""


class ScenarioWarning(UserWarning):
    """A scenario runs as given but does something its line does not allow (a prescribed trace
    above the speed limit): the run is what was asked for, and the warning says where it
    departs from the line."""
