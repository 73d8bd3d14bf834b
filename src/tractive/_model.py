"""Base class of the validated, frozen descriptions (vehicle, energy chain, ...).

Fields hold SI floats. Construction accepts numbers (SI) or strings with units
(``"12 t"``); each subclass lists the unit of each field in ``_units``. Invalid input raises
:class:`~tractive.errors.ParameterError` with a one-line message naming the field and range.
"""

from __future__ import annotations

from typing import Any, ClassVar, Self

import pint
import pydantic
from pydantic import BaseModel, ConfigDict, model_validator

from tractive.errors import ParameterError
from tractive.units import _unit_text, convert, given_unit, parse_quantity

_BOUNDS = {"gt": ">", "ge": ">=", "lt": "<", "le": "<="}


def _describe(
    exc: pydantic.ValidationError, units: dict[str, str], given: dict[str, str]
) -> tuple[str, str]:
    """(field, one-line message) of the first error of a pydantic validation error.

    A range error is quoted in the unit the user gave the value in (``given``: field -> unit),
    e.g. ``must be <= 540 km/h (got 600 km/h)``; otherwise in the field's SI unit.
    """
    err = exc.errors()[0]
    loc = err.get("loc") or ("value",)
    field = ".".join(str(p) for p in loc)
    msg = str(err.get("msg", "invalid")).replace("Value error, ", "")
    key = str(loc[0])
    unit = units.get(key, "")
    got = err.get("input")
    ctx = err.get("ctx") or {}
    bound = next(((op, ctx[k]) for k, op in _BOUNDS.items() if k in ctx), None)
    if bound is not None and isinstance(got, int | float) and not unit:
        return field, f"must be {bound[0]} {bound[1]:g} (got {got!r})"
    if bound is not None and isinstance(got, int | float) and unit:
        shown = given.get(key, unit)
        lim = convert(float(bound[1]), unit, shown) if shown != unit else float(bound[1])
        val = convert(float(got), unit, shown) if shown != unit else float(got)
        text = _unit_text(shown)
        sep = " " if text else ""
        return field, f"must be {bound[0]} {lim:.6g}{sep}{text} (got {val:.6g}{sep}{text})"
    if got is not None and not isinstance(got, dict):
        msg += f" (got {got!r})"
    return field, msg


class TractiveModel(BaseModel):
    """Frozen pydantic model whose fields may be given as quantities with units."""

    model_config = ConfigDict(frozen=True, extra="forbid", arbitrary_types_allowed=True)
    _units: ClassVar[dict[str, str]] = {}

    def __init__(self, **data: Any) -> None:
        given = {
            k: given_unit(v, self._units[k])
            for k, v in data.items()
            if k in self._units and isinstance(v, str | pint.Quantity)
        }
        try:
            super().__init__(**data)
        except pydantic.ValidationError as exc:
            field, msg = _describe(exc, self._units, given)
            raise ParameterError(field, msg) from None

    @model_validator(mode="before")
    @classmethod
    def _parse_units(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        out = dict(data)
        for key, unit in cls._units.items():
            if key in out and isinstance(out[key], str | pint.Quantity):
                out[key] = parse_quantity(out[key], unit, key)
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any], where: str | None = None) -> Self:
        """Build from a mapping (e.g. parsed TOML); errors name ``where`` (file) and field."""
        try:
            return cls(**data)
        except ParameterError as exc:
            if where is None:
                raise
            raise ParameterError(exc.field, exc.message, where) from None

    def replace(self, **changes: Any) -> Self:
        """A validated copy with some fields changed."""
        return type(self)(**{**self.model_dump(), **changes})
