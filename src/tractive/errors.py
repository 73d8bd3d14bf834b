"""Typed exceptions. Every message is one line that names the field and the allowed range."""

from __future__ import annotations

import re


class TractiveError(ValueError):
    """Base class of all errors raised by tractive for bad input."""


class ParameterError(TractiveError):
    """A parameter is missing, malformed or outside its allowed range.

    ``field`` names the parameter; ``where`` optionally names the file and line it came from.
    """

    def __init__(self, field: str, message: str, where: str | None = None) -> None:
        self.field = field
        self.where = where
        self.message = message
        prefix = f"{where}: " if where else ""
        super().__init__(f"{prefix}{field}: {message}")

    def in_unit(self, si_unit: str, user_unit: str) -> ParameterError:
        """The same error with its numbers quoted in the unit the user gave the value in.

        Numbers followed by ``si_unit`` (the range) and the number after ``got`` (the value) are
        converted, e.g. ``must be <= 150 m/s (got 166.7)`` -> ``must be <= 540 km/h (got 600
        km/h)``. Returns ``self`` when nothing needs converting.
        """
        from tractive.units import _unit_text, convert

        si_text, user_text = _unit_text(si_unit), _unit_text(user_unit)
        if si_text == user_text or not user_text:
            return self
        num = r"(-?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)"
        forms = sorted({si_text, si_unit, si_unit.replace("**", "^")}, key=len, reverse=True)
        units = "|".join(re.escape(u) for u in forms if u)

        def quoted(m: re.Match[str]) -> str:
            return f"{convert(float(m.group(1)), si_unit, user_unit):.5g} {user_text}"

        msg = re.sub(num + r"\s*(?:" + units + r")(?![\w/*^²³])", quoted, self.message)
        msg = re.sub(
            r"(got )" + num + r"(?=\)|,|;|$)",
            lambda m: m.group(1) + quoted(re.match(num, m.group(2)) or m),  # type: ignore[arg-type]
            msg,
        )
        if msg == self.message:
            return self
        return ParameterError(self.field, msg, self.where)


class UnknownPresetError(TractiveError):
    """A preset name (vehicle, route, cycle, energy chain) is not known."""

    def __init__(self, kind: str, name: str, known: list[str]) -> None:
        self.kind = kind
        self.name = name
        super().__init__(f"{kind}: unknown preset {name!r}; choose one of {', '.join(known)}")


class InfeasibleError(TractiveError):
    """The requested motion is physically impossible (e.g. a grade the vehicle cannot climb)."""


class PlausibilityWarning(UserWarning):
    """A value lies far outside the range known for real vehicles of its kind (often a unit
    mistake: 85 W meant as 85 kW). See :mod:`tractive.plausibility` for the ranges and sources."""
