"""Validated, frozen descriptions (vehicle, energy chain, ...) and the schema tools of files.

Fields hold SI floats. Construction accepts numbers (SI) or strings with units
(``"12 t"``); each subclass lists the unit of each field in ``_units``. Invalid input raises
:class:`~tractive.errors.ParameterError` with a one-line message naming the field and range;
an unknown key is reported with the closest allowed key ("did you mean 'duration'?").

File schemas (scenario, route) are :class:`FileTable` models: frozen, ``extra="forbid"``,
strict types, quantities declared with :func:`quantity` (a bare number is in the declared
unit). :func:`validate` turns a pydantic error into a :class:`ParameterError` naming the
file, the line (when the TOML text is given) and the dotted field.
"""

from __future__ import annotations

import difflib
import math
import re
import typing
from typing import Annotated, Any, ClassVar, Self, TypeVar

import pint
import pydantic
from pydantic import BaseModel, BeforeValidator, ConfigDict, FiniteFloat, Strict, model_validator

from tractive._checks import check_name
from tractive.errors import ParameterError, did_you_mean
from tractive.io.files import where_at
from tractive.units import _unit_text, convert, given_unit, parse_quantity

_BOUNDS = {"gt": ">", "ge": ">=", "lt": "<", "le": "<="}

INF_WORDS = ("inf", "infinity", "∞", "brick-wall")
"""Words read as +∞ by quantities that allow it (e.g. a brick-wall failure deceleration)."""


def format_loc(loc: tuple[str | int, ...]) -> str:
    """``("classes", 0, "law")`` -> ``"classes[0].law"``."""
    out = ""
    for p in loc:
        if isinstance(p, int):
            out += f"[{p}]"
        else:
            out += f".{p}" if out else str(p)
    return out or "value"


_NAMED = re.compile(r"^([A-Za-z_][\w.\[\]]*): (.*)$")
_LOC_PART = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


def parse_loc(field: str) -> tuple[str | int, ...]:
    """``"classes[0].law"`` -> ``("classes", 0, "law")`` (the inverse of :func:`format_loc`)."""
    return tuple(int(i) if i else name for name, i in _LOC_PART.findall(field))


def _model_of(annotation: Any) -> type[BaseModel] | None:
    """The pydantic model inside an annotation such as ``list[X] | None``."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        found = _model_of(arg)
        if found is not None:
            return found
    return None


def _model_at(root: type[BaseModel], loc: tuple[str | int, ...]) -> type[BaseModel] | None:
    """The model that holds the last key of ``loc`` (walking nested tables and lists)."""
    model: type[BaseModel] | None = root
    for p in loc[:-1]:
        if isinstance(p, int) or model is None:
            continue
        info = next((i for n, i in model.model_fields.items() if p in (n, i.alias)), None)
        if info is None:
            return None
        model = _model_of(info.annotation)
    return model


def _fields(model: type[BaseModel] | None) -> dict[str, Any]:
    """Keys (aliases where given) of a model and their field infos."""
    if model is None:
        return {}
    return {info.alias or name: info for name, info in model.model_fields.items()}


def _unknown_key(name: str, value: Any, model: type[BaseModel] | None) -> str:
    """``unknown key; did you mean 'x'?`` -- for a misnamed table also the table whose keys fit
    it (``[route]`` holding ``length`` -> ``'line'``) and the first of its keys unknown there."""
    fields = _fields(model)
    msg = f"unknown key; {did_you_mean(name, fields)}"
    if not isinstance(value, dict):
        return msg
    tables = {k: _model_of(f.annotation) for k, f in fields.items()}
    tables = {k: m for k, m in tables.items() if m is not None}
    close = difflib.get_close_matches(name, list(tables), n=1, cutoff=0.6)
    if close:
        target = close[0]
    else:
        fit = max(tables, key=lambda k: len(set(value) & set(_fields(tables[k]))), default=None)
        if fit is None or not set(value) & set(_fields(tables[fit])):
            return msg
        target = fit
        msg = f"unknown key; did you mean {target!r}?"
    inner = _fields(tables[target])
    odd = [str(k) for k in value if k not in inner]
    if odd:
        msg += f" (and {odd[0]}: {did_you_mean(odd[0], inner)})"
    return msg


def _range_message(bound: tuple[str, Any], got: float, unit: str, shown: str) -> str:
    """``must be <= 540 km/h (got 600 km/h)``: a range error in the unit the user gave."""
    if not unit:
        return f"must be {bound[0]} {float(bound[1]):g} (got {got!r})"
    lim = convert(float(bound[1]), unit, shown) if shown != unit else float(bound[1])
    val = convert(float(got), unit, shown) if shown != unit else float(got)
    text = _unit_text(shown)
    sep = " " if text else ""
    # a value just beyond the bound shows the digits that put it there (600.0000001 s)
    digits = 6 if f"{val:.6g}" != f"{lim:.6g}" or val == lim else 15
    return f"must be {bound[0]} {lim:.6g}{sep}{text} (got {val:.{digits}g}{sep}{text})"


def describe(
    exc: pydantic.ValidationError,
    root: type[BaseModel],
    units: dict[str, str] | None = None,
    given: dict[str, str] | None = None,
) -> tuple[tuple[str | int, ...], str]:
    """(location, one-line message) of the first error of a pydantic validation error.

    A range error is quoted in the unit the user gave the value in (``given``: field -> unit),
    e.g. ``must be <= 540 km/h (got 600 km/h)``; otherwise in the field's SI unit.
    """
    errors = exc.errors()
    # an unknown key first: a misspelt key is often why another one seems to be missing; then
    # an error about the value rather than a union member of another type ("expected a list"
    # for the table {low = 40, high = 10} whose own error is that high < low)
    own = [e for e in errors if e.get("type") not in _TYPE_MISMATCH] or errors
    err = next((e for e in errors if e.get("type") == "extra_forbidden"), own[0])
    loc = tuple(p for p in (err.get("loc") or ()) if isinstance(p, str | int) and not _tag(p))
    kind = err.get("type", "")
    if kind == "extra_forbidden":
        model = _model_at(root, loc) if loc else None
        return loc, _unknown_key(str(loc[-1]) if loc else "", err.get("input"), model)
    msg = _plain(str(err.get("msg", "invalid")).removeprefix("Value error, "))
    cause = (err.get("ctx") or {}).get("error")
    if isinstance(cause, ParameterError):  # raised by a validator: it names the field itself
        return parse_loc(cause.field), cause.message
    if kind in ("value_error", "assertion_error"):
        m = _NAMED.match(msg)
        if m and not loc:  # a model validator's "field: message"
            return parse_loc(m.group(1)), m.group(2)
        return loc, msg
    key = str(loc[0]) if loc else ""
    unit = (units or {}).get(key, "")
    got = err.get("input")
    ctx = err.get("ctx") or {}
    bound = next(((op, ctx[k]) for k, op in _BOUNDS.items() if k in ctx), None)
    if bound is not None and isinstance(got, float) and math.isnan(got):
        return loc, "must be a finite number (got nan)"  # not "must be <= 5": NaN is no size
    if bound is not None and isinstance(got, int | float) and not isinstance(got, bool):
        unit = "" if unit == "dimensionless" else unit
        return loc, _range_message(bound, got, unit, (given or {}).get(key, unit) or unit)
    if got is not None and not isinstance(got, dict) and kind != "missing":
        text = repr(got)
        msg += f" (got {text if len(text) <= 60 else text[:57] + '...'})"
    return loc, msg


_TYPE_MISMATCH = frozenset(
    ("list_type", "dict_type", "model_type", "model_attributes_type", "tuple_type", "none_required")
)
"""pydantic error types of a value of another type than a (union member) field takes."""
_TYPE_TAGS = ("int", "str", "float", "bool", "list", "dict", "tuple", "none")
_PLAIN = (
    (re.compile(r"^Input should be a valid dictionary( or instance of \w+)?"), "expected a table"),
    (re.compile(r"^Input should be a valid list"), "expected a list"),
    (re.compile(r"^Input should be a valid tuple"), "expected a list"),
    (re.compile(r"^List should have at least (\d+) items? after validation.*"),
     r"needs at least \1 item(s)"),
)  # fmt: skip


def _tag(part: str | int) -> bool:
    """True for a part of a pydantic error location that names a member of a union type
    (``int``, ``list[nullable[float]]``, ``function-after[...]``), not a key of the file."""
    return isinstance(part, str) and (
        part in _TYPE_TAGS or "[" in part or "-" in part or part.startswith("lax-")
    )


def _plain(msg: str) -> str:
    """pydantic's messages in the words of the files (a table, a list), without class names."""
    for pattern, text in _PLAIN:
        msg = pattern.sub(text, msg, count=1)
    return msg


def is_count(annotation: Any) -> bool:
    """True for an ``int`` or ``int | None`` field: a count, which a bool is not (pydantic
    reads True as 1: one passenger, one lane)."""
    return annotation is int or set(typing.get_args(annotation)) == {int, type(None)}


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
            loc, msg = describe(exc, type(self), self._units, given)
            raise ParameterError(format_loc(loc), msg) from None

    @model_validator(mode="before")
    @classmethod
    def _parse_units(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        out = dict(data)
        for key, unit in cls._units.items():
            # a bool is refused there (pydantic would read True as 1 kg)
            if key in out and isinstance(out[key], str | pint.Quantity | bool):
                out[key] = parse_quantity(out[key], unit, key)
        for key, value in out.items():
            field = cls.model_fields.get(key)
            if isinstance(value, bool) and field is not None and is_count(field.annotation):
                raise ParameterError(key, f"expected a whole number, got {value!r}")
        return out

    @classmethod
    def from_dict(cls, data: Any, where: str | None = None, text: str | None = None) -> Self:
        """Build from a mapping (e.g. parsed TOML); errors name ``where`` (file), the line of
        the key when the TOML ``text`` is given, and the field."""
        if not isinstance(data, dict):
            raise ParameterError("value", f"expected a table, got {type(data).__name__}", where)
        bad = [k for k in data if not isinstance(k, str)]
        if bad:
            raise ParameterError(str(bad[0]), "keys must be names", where)
        try:
            return cls(**data)
        except ParameterError as exc:
            if where is None:
                raise
            loc = parse_loc(exc.field)
            raise ParameterError(exc.field, exc.message, where_at(where, text, loc)) from None

    def replace(self, **changes: Any) -> Self:
        """A validated copy with some fields changed (the fields left at their defaults stay
        unset in the copy, so that "given" keeps its meaning in the validators)."""
        return type(self)(**{**self.model_dump(include=self.model_fields_set), **changes})


# ---- file schemas ------------------------------------------------------------------------------
class FileTable(BaseModel):
    """A table of an input file: frozen, unknown keys forbidden, strict types."""

    model_config = ConfigDict(frozen=True, extra="forbid", strict=True)


def _quantity_validator(
    unit: str, allow_inf: bool, none_words: tuple[str, ...], nullable: bool = True
) -> Any:
    def convert(value: Any) -> Any:
        if value is None:
            if not nullable:  # JSON null or Python None for a value that must be given
                raise ValueError(f"must be a quantity in {unit} (got null)")
            return None
        if isinstance(value, str):
            word = value.strip().lower()
            if word in none_words:
                return None
            if allow_inf and word in INF_WORDS:
                return math.inf
        try:
            x = parse_quantity(value, unit, "value")
        except ParameterError as exc:
            raise ValueError(exc.message) from None
        if math.isnan(x) or (math.isinf(x) and not (allow_inf and x > 0)):
            allowed = "a finite quantity or inf" if allow_inf else "a finite quantity"
            where = "" if unit == "dimensionless" else f" in {unit}"
            raise ValueError(f"must be {allowed}{where} (got {value!r})")
        return x

    return BeforeValidator(convert)


def quantity(
    unit: str, *, allow_inf: bool = False, none_words: tuple[str, ...] = (), nullable: bool = True
) -> Any:
    """Annotation of an optional quantity field: a number (in ``unit``) or a string with units,
    converted to a finite float in ``unit`` (``inf`` too with ``allow_inf``; a word of
    ``none_words`` gives None). ``nullable=False``: an explicit None (JSON null, which TOML
    cannot write) is refused, for a field that must be given or has a default other than None
    (else None reaches the arrays as NaN)."""
    return Annotated[float | None, _quantity_validator(unit, allow_inf, none_words, nullable)]


FiniteNumber = Annotated[FiniteFloat, Strict()]
"""A finite float of a file or request (not a bool, text, NaN or inf), for fields that take
plain numbers rather than quantities."""


def _name(value: Any) -> Any:
    try:
        return check_name(value)
    except ParameterError as exc:
        raise ValueError(exc.message) from None


Name = Annotated[str, BeforeValidator(_name)]
"""Annotation of a model's ``name``: text with a visible character (:func:`check_name`)."""

M = TypeVar("M", bound=BaseModel)


def validate(
    model: type[M], data: Any, where: str, text: str | None = None, prefix: tuple[Any, ...] = ()
) -> M:
    """``model.model_validate(data)`` with errors as one-line :class:`ParameterError`."""
    try:
        return model.model_validate(data)
    except pydantic.ValidationError as exc:
        loc, msg = describe(exc, model)
        loc = (*prefix, *loc)
        raise ParameterError(format_loc(loc), msg, where_at(where, text, loc)) from None


__all__ = [
    "INF_WORDS",
    "FileTable",
    "FiniteNumber",
    "TractiveModel",
    "describe",
    "format_loc",
    "quantity",
    "validate",
]
