"""Quantities with units at the edges (config files, CLI options, Python API), SI floats inside.

The units policy (see ``docs/units.md``):

* **Inside**, every float is SI (m, s, kg, N, W, J; speeds m/s, flows veh/s, densities veh/m,
  grades as fractions).
* **Python API**: every public function or constructor that takes a physical quantity accepts an
  SI number (or NumPy array), a string with a unit (``"50 km/h"``) or a pint ``Quantity``, all
  through :func:`parse_quantity` (constructors) or the :func:`quantities` decorator (functions).
  A bare number is SI.
* **Command line and files**: options and fields name their unit (``[km/h]``); a quantity with a
  unit is converted; a bare number is read in that displayed unit (:func:`parse_quantity` with
  ``bare_unit``).

Parsing uses pint. ``parse_quantity("50 km/h", "m/s", "line_speed")`` returns 13.888...;
``%`` means 1/100 (``"5 %"`` -> 0.05), ``‰`` 1/1000.
"""

from __future__ import annotations

import functools
import inspect
import math
import numbers
import os
import re
from collections.abc import Callable
from functools import lru_cache
from typing import Any, ParamSpec, TypeVar

import numpy as np
import pint

from tractive.errors import ParameterError

F = TypeVar("F", bound=Callable[..., Any])
P = ParamSpec("P")
R = TypeVar("R")


UNIT_CACHE_ENV = "TRACTIVE_UNIT_CACHE"
"""Environment variable: the folder of pint's cache of its parsed unit definitions (default
``:auto:``, pint's folder in the user's cache directory; empty: no cache)."""


def _new_registry() -> pint.UnitRegistry:
    """A pint registry, built from pint's cache of its parsed definitions file when one can be
    used (0.05 s instead of 0.25-0.45 s at every start of a command; pint keys the cache on the
    definitions' content, so a new pint version parses again), else from the file."""
    folder = os.environ.get(UNIT_CACHE_ENV, ":auto:")
    if folder:
        try:
            return pint.UnitRegistry(autoconvert_offset_to_baseunit=True, cache_folder=folder)
        except Exception:  # an unusable folder or a cache file another process is writing
            pass
    return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


@lru_cache(maxsize=1)
def registry() -> pint.UnitRegistry:
    """The shared pint unit registry (with ``veh``, ``pax``, ``train``, ``bike`` as counts)."""
    ureg: pint.UnitRegistry = _new_registry()
    ureg.define("vehicle = [] = veh = vehicles")
    ureg.define("passenger = [] = pax = passengers")
    ureg.define("train = [] = trains")
    ureg.define("bicycle = [] = bike = bikes = bicycles")
    return ureg


def _unit_text(unit: str) -> str:
    """A unit as a reader writes it (``m/s**2`` -> ``m/s²``, ``percent`` -> ``%``,
    ``dimensionless`` -> ``-``)."""
    if unit in ("", "dimensionless"):
        return ""
    if unit in ("percent", "permille"):
        return "%" if unit == "percent" else "‰"
    return unit.replace("**2", "²").replace("**3", "³").replace("^2", "²").replace("^3", "³")


_NUMBER = re.compile(r"\s*[+-]?(?:(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?|inf(?:inity)?\b)", re.I)
_EXPONENT = re.compile(r"(?:\^|\*\*)\s*[+-]?\d+(?:\.\d+)?")
_PER = re.compile(r"^1\s*/")


class FormError(ValueError):
    """A quantity written in a form that pint would read as another value: a second number
    (``"2 3"``, ``"12/2"``, ``"2*3"``: pint multiplies or divides them), a decimal comma
    (``"2,5"``, read as 25), a ratio (``"1:20"``), ``%`` beside another unit (``"85 % kW"``
    = 0.85 kW, ``"2 %%"``), or no number at all."""


def _check_form(text: str) -> None:
    """Raise :class:`FormError` unless ``text`` is one number and a unit: the unit may carry
    exponents (``m/s^2``, ``m**2``) and start with ``1/`` (``12 1/s``), nothing else with a
    digit (pint reads ``kWh/100km`` as (kWh/100)·km); ``%`` and ``‰`` stand alone."""
    if "," in text:
        raise FormError("use a decimal point, not a comma (and no thousands separator)")
    m = _NUMBER.match(text)
    if m is None:
        raise FormError("it starts with no number")
    rest = text[m.end() :].strip()
    if rest == "1":  # pint's unit of a ratio ("1 1": the factor of the unit "1")
        return
    if any(c in rest for c in ";:=[]{}"):
        raise FormError("one number and a unit are expected")
    if ("%" in rest or "‰" in rest) and rest not in ("%", "‰"):
        raise FormError("'%' and '‰' stand alone after the number")
    if re.search(r"\d", _EXPONENT.sub("", _PER.sub("/", rest))):
        raise FormError("one number and a unit are expected (a second number would be "
                        "multiplied in)")  # fmt: skip


@lru_cache(maxsize=4096)
def _parse_text(text: str, unit: str, bare_unit: str) -> tuple[float, str]:
    """(value in ``unit``, the unit the text was given in) of a quantity written as text."""
    ureg = registry()
    text = text.replace("\u2212", "-")  # a typographic minus
    _check_form(text)
    cleaned = text.strip().replace("‰", " permille").replace("²", "**2").replace("³", "**3")
    if not cleaned:
        raise ValueError("empty")
    q: Any = ureg.Quantity(cleaned)
    if not isinstance(q, pint.Quantity):  # pragma: no cover - pint returns a number for "5"
        q = ureg.Quantity(float(q), bare_unit)
    elif q.dimensionless and q.units == ureg.dimensionless:
        q = ureg.Quantity(float(q.magnitude), bare_unit)
    given = bare_unit if q.units == ureg.dimensionless else f"{q.units:~C}"
    if q.dimensionless and _is_angle(q):
        raise AngleError(given)
    return float(q.to(unit).magnitude), given


class AngleError(ValueError):
    """An angle (deg, rad) where a ratio is asked for: pint counts angles as dimensionless,
    so ``"20 deg"`` would silently become 0.349 (a grade is tan α, not α)."""


def _is_angle(q: Any) -> bool:
    names = {str(u) for u in q.units._units}
    return bool(names & _ANGLE_UNITS)


_ANGLE_UNITS = {
    "degree", "radian", "arcminute", "arcsecond", "turn", "gradian", "milliradian", "revolution",
}  # fmt: skip


def _from_pint(value: Any, unit: str) -> tuple[float | np.ndarray, str]:
    """Convert a pint Quantity (of any registry) to ``unit``; return (magnitude, its unit)."""
    ureg = registry()
    q = value if value._REGISTRY is ureg else ureg.Quantity(value.magnitude, str(value.units))
    mag = q.to(unit).magnitude
    return (np.asarray(mag, dtype=float) if np.ndim(mag) else float(mag)), f"{q.units:~C}"


def _text_value(value: str, unit: str, bare: str, field: str, where: str | None,
                expected: str) -> float:  # fmt: skip
    """:func:`parse_quantity` of a text: the value in ``unit``, or a ParameterError saying
    why it cannot be read (an angle, the wrong dimension, a form pint would misread)."""
    example = f"12 {_unit_text(bare)}" if _unit_text(bare) else "0.05 or 5 %"
    try:
        return _parse_text(value, unit, bare)[0]
    except AngleError:
        raise ParameterError(
            field,
            f"{value!r} is an angle; give a ratio (a grade as rise over run: '5 %' or tan(angle))",
            where,
        ) from None
    except pint.DimensionalityError:
        raise ParameterError(
            field, f"{value!r} has the wrong dimension; expected {expected}", where
        ) from None
    except FormError as exc:
        raise ParameterError(
            field, f"cannot read {value!r} as {expected}: {exc} (e.g. '{example}')", where
        ) from None
    except Exception:
        raise ParameterError(
            field, f"cannot read {value!r} as {expected} (e.g. '{example}')", where
        ) from None


# Look-alike signature (duplicate check) of plots.capacity.plot_rail_capacity: unrelated.
def parse_quantity(
    value: Any,
    unit: str,
    field: str,
    where: str | None = None,
    *,
    bare_unit: str | None = None,
    allow_inf: bool = True,
) -> float:
    """Convert ``value`` (number, string with unit or pint Quantity) to a float in ``unit``.

    Parameters
    ----------
    value : float, int, str or pint.Quantity
        ``12.5``, ``"12 t"``, ``"50km/h"``, ``"5 %"``, ``"600/h"``, ``ureg("3 m/s^2")``.
    unit : str
        Target unit understood by pint (``"kg"``, ``"m/s"``, ``"W"``, ``"dimensionless"``).
    field : str
        Name of the parameter, used in the error message.
    where : str, optional
        File (and line) the value came from, for the error message.
    bare_unit : str, optional
        Unit of a bare number (``"1800"``); default ``unit``. The command line and files read
        bare numbers in their displayed unit (``--saturation 1800`` is 1800 veh/h).
    allow_inf : bool
        Accept ``inf`` (e.g. the brick-wall failure deceleration; the range checks of the
        caller reject it where it makes no sense); NaN is never accepted.

    Raises
    ------
    ParameterError
        If the value cannot be read, has the wrong dimension, or is not a finite number.
    """
    bare = bare_unit or unit
    expected = f"a quantity in {_unit_text(bare)}" if _unit_text(bare) else "a ratio"
    if isinstance(value, bool) or value is None:
        raise ParameterError(field, f"expected {expected}, got {value!r}", where)
    if isinstance(value, numbers.Real):
        out = float(value)
        if bare != unit:
            out = float(registry().Quantity(out, bare).to(unit).magnitude)
    elif isinstance(value, pint.Quantity):
        try:
            conv, _ = _from_pint(value, unit)
        except pint.DimensionalityError:
            raise ParameterError(
                field, f"{value} has the wrong dimension; expected {expected}", where
            ) from None
        if np.ndim(conv):
            raise ParameterError(field, f"expected a single value, got {value}", where)
        out = float(conv)
    elif isinstance(value, str):
        if value.strip().lower() in ("inf", "+inf", "infinity", "∞") and allow_inf:
            return math.inf
        out = _text_value(value, unit, bare, field, where, expected)
    else:
        raise ParameterError(field, f"expected {expected}, got {value!r}", where)
    if math.isnan(out) or (math.isinf(out) and not allow_inf):
        raise ParameterError(field, f"must be a finite number (got {value!r})", where)
    return out


def given_unit(value: Any, bare_unit: str) -> str:
    """The unit a user wrote ``value`` in (``"50 km/h"`` -> ``km/h``; a bare number ->
    ``bare_unit``), used to quote errors in the user's unit."""
    if isinstance(value, pint.Quantity):
        return f"{value.units:~C}"
    if isinstance(value, str):
        try:
            return _parse_text(value, bare_unit, bare_unit)[1]
        except Exception:
            return bare_unit
    return bare_unit


def with_unit(value: Any, unit: str | None) -> Any:
    """An SI value as a file writes it: ``"1200.0 kg"``, ``"3.0 m/s^2"`` (the one spelling of
    units in the TOML that tractive writes); a value without a unit, or a ratio, as it is."""
    if unit and unit != "dimensionless":
        return f"{value} {unit.replace('**', '^')}"
    return value


def convert(value: float, unit_from: str, unit_to: str) -> float:
    """``value`` in ``unit_from`` expressed in ``unit_to`` (pint; offsets handled)."""
    return float(registry().Quantity(value, unit_from).to(unit_to).magnitude)


def to_si(value: Any, unit: str, field: str) -> Any:
    """SI value of an API argument: numbers and arrays are SI already and pass unchanged;
    strings and pint Quantities (scalars or arrays) are converted to ``unit``."""
    if isinstance(value, str):
        return parse_quantity(value, unit, field)
    if isinstance(value, pint.Quantity):
        try:
            return _from_pint(value, unit)[0]
        except pint.DimensionalityError:
            raise ParameterError(
                field, f"{value} has the wrong dimension; expected a quantity in {unit}"
            ) from None
    if isinstance(value, list | tuple) and any(isinstance(v, str | pint.Quantity) for v in value):
        return np.array([to_si(v, unit, field) for v in value], dtype=float)
    return value


def convert_fields(obj: Any, units: dict[str, str]) -> None:
    """Convert the quantity fields of a frozen dataclass in place (from ``__post_init__``):
    strings and pint Quantities (also inside tuples) become SI floats; numbers stay."""
    for name, unit in units.items():
        value = getattr(obj, name)
        if isinstance(value, tuple | list) and any(map(_needs_parsing, value)):
            new: Any = tuple(parse_quantity(v, unit, name) for v in value)
        elif isinstance(value, str | pint.Quantity):
            new = parse_quantity(value, unit, name)
        else:
            continue
        object.__setattr__(obj, name, new)


def _needs_parsing(value: Any) -> bool:
    if isinstance(value, str | pint.Quantity):
        return True
    if isinstance(value, list | tuple):
        return any(isinstance(v, str | pint.Quantity) for v in value)
    return False


_NAMES_BY_UNIT: dict[str, tuple[str, ...]] = {
    "m/s": ("speed", "speeds", "line_speed", "free_speed", "wave_speed",
            "initial_speed", "from_speed", "to_speed", "speed_limit", "band", "head_wind",
            "v_follower", "v_leader"),
    "m/s**2": ("acceleration", "deceleration", "comfort_deceleration", "emergency_deceleration",
               "failure_deceleration"),
    "s": ("dt", "t", "duration", "max_time", "reaction_time", "delay", "system_delay",
          "comfort_time", "time_headway", "red_time", "cycle_length", "effective_green",
          "dwell", "dwell_time", "operating_margin", "bus_headway"),
    "m": ("length", "vehicle_length", "train_length", "gap", "space_headway", "buffer_length",
          "sighting_margin", "safety_margin", "separation", "coast_distance", "width"),
    "m**2": ("frontal_area",),
    "1/s": ("flow", "capacity", "arrival_rate", "passenger_rate", "saturation_flow"),
    "1/m": ("density", "jam_density"),
    "1/m**2": ("area_jam_density",),
    "kg": ("total_mass",),
    "kg/m**3": ("air_density",),
    "W": ("max_power",),
    "N": ("max_tractive_force", "road_load_a"),
    "N*s/m": ("road_load_b",),
    "N*s**2/m**2": ("road_load_c",),
    "dimensionless": ("grade", "grades"),
}  # fmt: skip
QUANTITY_UNITS: dict[str, str] = {
    name: unit for unit, names in _NAMES_BY_UNIT.items() for name in names
}
"""The SI unit of each quantity by its parameter name in the Python API (one name per quantity,
docs/nomenclature.md): what :func:`quantities` converts a parameter of that name to."""


def quantities(*names: str, **units: str) -> Callable[[F], F]:
    """Decorator: the named parameters of a public function accept SI numbers or arrays, unit
    strings and pint Quantities alike (the one helper of the units policy).

    ``@quantities("speed", "duration")`` converts ``speed="50 km/h"`` to 13.89 before the
    call, each parameter to its unit in :data:`QUANTITY_UNITS` (the one table of the unit of
    each name); a keyword (``@quantities(speed="m/s")``) gives the unit of a parameter the table
    does not name. Numbers and arrays pass through untouched (they are SI), so the cost on the
    numeric path is one type check per argument. A :class:`~tractive.errors.ParameterError`
    that the function raises for a parameter given with a unit is quoted in that unit too.
    """
    unnamed = [n for n in names if n not in QUANTITY_UNITS]
    if unnamed:  # pragma: no cover - programming error
        raise TypeError(f"no unit in QUANTITY_UNITS for {unnamed}; give it as name='unit'")
    units = {**{n: QUANTITY_UNITS[n] for n in names}, **units}

    def deco(fn: F) -> F:
        sig = inspect.signature(fn)
        names = list(sig.parameters)
        unknown = set(units) - set(names)
        if unknown:  # pragma: no cover - programming error
            raise TypeError(f"{fn.__name__} has no parameters {sorted(unknown)}")

        positions = [i for i, name in enumerate(names) if name in units]

        @functools.wraps(fn)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            # fast path: none of the declared quantities is given as text or a pint Quantity
            if not any(i < len(args) and _needs_parsing(args[i]) for i in positions) and not any(
                _needs_parsing(v) for k, v in kwargs.items() if k in units
            ):
                return fn(*args, **kwargs)
            bound = sig.bind(*args, **kwargs)
            given: dict[str, Any] = {}
            for name, unit in units.items():
                if name in bound.arguments and _needs_parsing(bound.arguments[name]):
                    given[name] = bound.arguments[name]
                    bound.arguments[name] = to_si(bound.arguments[name], unit, name)
            try:
                return fn(*bound.args, **bound.kwargs)
            except ParameterError as exc:
                if exc.field in given:
                    unit = units[exc.field]
                    raise in_unit(exc, unit, given_unit(given[exc.field], unit)) from None
                raise

        wrapper.__tractive_units__ = dict(units)  # type: ignore[attr-defined]
        return wrapper  # type: ignore[return-value]

    return deco


def same_inputs(base: Callable[P, Any]) -> Callable[[Callable[..., R]], Callable[P, R]]:
    """Decorator: a public function that takes exactly the parameters of ``base`` (names, order,
    defaults, units of :func:`quantities`), written once, in ``base``'s signature.

    For the functions of one model that differ only in what they return (the fixed-block
    headway distance, headway and capacity; the exact and the printed safe distance): the
    decorated function receives the arguments bound to ``base``'s signature, defaults filled
    in, positionally and in SI (so its body may name them by the model's symbols), and
    ``inspect.signature``, ``help()`` and type checkers show ``base``'s parameters.
    """
    sig = inspect.signature(base)
    units = dict(getattr(base, "__tractive_units__", {}))
    params = list(sig.parameters.values())
    # fast path (no inspect binding, which costs ~15 µs): the arguments after the positional
    # ones are taken by name or their defaults; anything else (a missing or unknown argument)
    # is left to Signature.bind, for its error
    plain = all(p.kind is p.POSITIONAL_OR_KEYWORD for p in params)
    names = tuple(p.name for p in params)
    defaults = tuple(p.default for p in params)
    later = [frozenset(names[i:]) for i in range(len(names) + 1)]

    def deco(fn: Callable[..., R]) -> Callable[P, R]:
        @functools.wraps(fn)
        def bound(*args: Any, **kwargs: Any) -> R:
            n = len(args)
            if plain and n <= len(names) and kwargs.keys() <= later[n]:
                rest = [kwargs.get(k, d) for k, d in zip(names[n:], defaults[n:], strict=True)]
                if not any(r is inspect.Parameter.empty for r in rest):
                    return fn(*args, *rest)
            call = sig.bind(*args, **kwargs)
            call.apply_defaults()
            return fn(*call.args, **call.kwargs)

        returns = inspect.signature(fn).return_annotation
        bound.__signature__ = sig.replace(return_annotation=returns)  # type: ignore[attr-defined]
        del bound.__wrapped__  # the signature is base's, not fn's positional names
        return quantities(**units)(bound)

    return deco


def parse_list(
    text: str, unit: str, field: str, *, bare_unit: str | None = None, max_items: int = 1000
) -> list[float]:
    """Parse a comma-separated list of quantities, e.g. ``"0,5%,10%"`` (at most ``max_items``)."""
    items = [p.strip() for p in str(text).split(",")]
    if not any(items):
        shown = _unit_text(bare_unit or unit) or "1 (ratios)"
        raise ParameterError(field, f"expected a comma-separated list of quantities in {shown}")
    if not all(items):  # "1,2,,3": a value left out by mistake, not a list of three
        raise ParameterError(field, f"item {items.index('') + 1} of {text!r} is empty")
    if len(items) > max_items:
        raise ParameterError(field, f"at most {max_items} values (got {len(items)})")
    return [parse_quantity(t, unit, field, bare_unit=bare_unit) for t in items]


def format_quantity(value: float, unit_from: str, unit_to: str, digits: int = 3) -> str:
    """Format an SI float in another unit, e.g. ``format_quantity(13.9, "m/s", "km/h")``."""
    q = registry().Quantity(value, unit_from).to(unit_to)
    return f"{q.magnitude:.{digits}g} {unit_to}"


def in_unit(error: ParameterError, si_unit: str, user_unit: str) -> ParameterError:
    """``error`` with its numbers quoted in the unit the user gave the value in.

    Numbers followed by ``si_unit`` (the range) and the number after ``got`` (the value) are
    converted, e.g. ``must be <= 150 m/s (got 166.7)`` -> ``must be <= 540 km/h (got 600
    km/h)``, ``must be in [0, 10] m (got 40 ft)`` -> ``must be in [0, 32.808] ft (got 40
    ft)``. Returns ``error`` when nothing needs converting.
    """
    si_text, user_text = _unit_text(si_unit), _unit_text(user_unit)
    if si_text == user_text or not user_text:
        return error
    num = r"(-?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)"
    forms = {si_text, si_unit, si_unit.replace("**", "^")}
    if si_unit.startswith("1/"):  # flows and densities are written veh/s, veh/m as well
        forms |= {f"{c}/{si_unit[2:]}" for c in ("veh", "pax", "bikes", "trains")}
    units = "|".join(re.escape(u) for u in sorted(forms, key=len, reverse=True) if u)

    def quoted(m: re.Match[str]) -> str:
        return f"{convert(float(m.group(1)), si_unit, user_unit):.5g} {user_text}"

    def interval(m: re.Match[str]) -> str:
        lo, hi = (f"{convert(float(m.group(k)), si_unit, user_unit):.5g}" for k in (2, 3))
        return f"{m.group(1)}{lo}, {hi}{m.group(4)} {user_text}"

    # a range written as an interval, "[0, 10] m" or "(0, 10] m", then a number with its unit
    msg = re.sub(
        r"([\[(])" + num + r",\s*" + num + r"([\])])\s*(?:" + units + r")(?![\w/*^²³])",
        interval,
        error.message,
    )
    msg = re.sub(num + r"\s*(?:" + units + r")(?![\w/*^²³])", quoted, msg)
    msg = re.sub(
        r"(got )" + num + r"(?=\)|,|;|$)",
        lambda m: m.group(1) + quoted(re.match(num, m.group(2)) or m),  # type: ignore[arg-type]
        msg,
    )
    if msg == error.message:
        return error
    return ParameterError(error.field, msg, error.where)
