"""One validator for the numbers of every module (flow, spacing, capacity, arrivals, microsim),
and the one grade range of routes, cycles, forces and the CLI (:data:`MAX_GRADE`).

:func:`check_range` accepts scalars and arrays and raises one
:class:`~tractive.errors.ParameterError` naming the field, the allowed range with its unit and
the first offending value: ``emergency_deceleration: must be finite and > 0 m/s² (got -1
m/s²)``. NaN never passes; infinity passes only where ``allow_inf`` says so (the brick-wall
failure deceleration).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tractive.errors import ParameterError


def as_floats(value: Any, field: str) -> np.ndarray:
    """``value`` as a float array; booleans, ``None`` (which NumPy would read as NaN) and
    non-numbers are a ParameterError."""
    if value is None or isinstance(value, bool | np.bool_):
        raise ParameterError(field, f"must be a number, got {value!r}")
    if isinstance(value, list | tuple | np.ndarray) and np.asarray(value).dtype == object:
        if any(x is None for x in np.ravel(np.asarray(value, dtype=object))):
            raise ParameterError(field, "must be a number or an array of numbers, got None in it")
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(
            field, f"must be a number or an array of numbers, got {value!r}"
        ) from None


def float_or_array(value: Any) -> Any:
    """A result as the caller gave its inputs: a Python float for a scalar (0-d), else the
    array unchanged."""
    return value if np.ndim(value) else float(value)


def check_count(value: int, field: str, low: int, high: int) -> int:
    """An integer within its documented bounds [low, high] (a CLI option, a request field)."""
    if not low <= value <= high:
        raise ParameterError(field, f"must be an integer in [{low:,}, {high:,}] (got {value:,})")
    return value


def check_name(value: Any, field: str = "name", where: str | None = None) -> str:
    """A name that labels results, tables and written files: a string with a visible character
    (surrounding spaces removed); ``where``: the file it came from, for the error."""
    if not isinstance(value, str):
        raise ParameterError(field, f"must be text (got {value!r})", where)
    if not value.strip():
        raise ParameterError(field, f"must not be blank (got {value!r}): it labels results", where)
    return value.strip()


def _rule(low: float | None, high: float | None, low_open: bool, high_open: bool) -> str:
    if low is not None and high is not None:
        return f"in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
    if low is not None:
        return f"{'>' if low_open else '>='} {low:g}"
    if high is not None:
        return f"{'<' if high_open else '<='} {high:g}"
    return "a number"


def check_range(
    value: Any,
    field: str,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
    unit: str = "",
    allow_inf: bool = False,
) -> np.ndarray:
    """``value`` as a float array if every element lies in the range, else a ParameterError.

    Parameters
    ----------
    value : float or array_like
        The number(s) to check (SI).
    field : str
        The parameter's name, for the message.
    low, high : float, optional
        Bounds; ``low_open`` / ``high_open`` exclude them.
    unit : str
        Unit of the value and the bounds, for the message (``"m/s²"``).
    allow_inf : bool
        Let +inf (or -inf) through the range check (it must still satisfy the bounds).
    """
    a = as_floats(value, field)
    ok = ~np.isnan(a)
    if not allow_inf:
        ok &= np.isfinite(a)
    if low is not None:
        ok &= (a > low) if low_open else (a >= low)
    if high is not None:
        ok &= (a < high) if high_open else (a <= high)
    if not np.all(ok):
        bad = float(np.broadcast_to(a, ok.shape)[~ok].flat[0])
        rule = _rule(low, high, low_open, high_open)
        finite = "" if allow_inf or (low is not None and high is not None) else "finite and "
        tail = f" {unit}" if unit else ""
        raise ParameterError(field, f"must be {finite}{rule}{tail} (got {bad:g}{tail})")
    return a


MAX_DECELERATION = 100.0
"""Largest deceleration accepted by the spacing laws and capacities, m/s² (about 10 g): road
vehicles brake at up to about 10 m/s² on dry asphalt (μ ≈ 1), trains at 1-3 m/s² (seed §2.5.3);
beyond this the closed forms lose their digits (1/aE − 1/aF vanishes) and the capacity its
meaning."""
MAX_REACTION_TIME = 60.0
"""Largest reaction time (system delay) TE accepted by the spacing laws, s: drivers 0.5-2.5 s,
automatic systems 0.1-2 s (seed §2.5.3); a minute is far beyond any, and a larger value is most
often a unit mistake (ms for s)."""
MAX_TRAFFIC_SPEED = 150.0
"""Largest free or line speed of the flow models, m/s (540 km/h: the routes' MAX_SPEED)."""

MAX_GRADE = 0.5
"""Largest |grade| accepted everywhere (tan α = 0.5, i.e. 50 %, 26.6°): routes (TOML, CSV,
elevation profiles), :class:`Route`, drive cycles with a grade column, ``tractive vmax --grade``
and ``tractive forces --grades``. Reason: the steepest public streets are about 35-37 %
(Baldwin Street, Ffordd Pen Llech) and the steepest rack railway 48 % (Pilatusbahn); beyond
50 % a vehicle on wheels is a funicular, outside the model of seed §2.2 (the small-angle forms
of §2.2.1 are already off by 10 % at 50 %, which is why tractive uses sin α and cos α)."""


def check_grade(grade: Any, field_name: str = "grade", where: str | None = None) -> np.ndarray:
    """``grade`` (tan α, scalar or array) as a float array, or a ParameterError naming
    ``field_name`` unless every value is finite and within ±MAX_GRADE."""
    try:
        if grade is None:  # (np.asarray(None, float) is NaN: "got nan %")
            raise TypeError
        g = np.asarray(grade, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(field_name, f"expected numbers (got {grade!r})", where) from None
    bad = ~np.isfinite(g) | (np.abs(g) > MAX_GRADE)
    if np.any(bad):
        x = float(g.reshape(-1)[np.argmax(bad.reshape(-1))])
        raise ParameterError(
            field_name,
            f"must be in [-{MAX_GRADE * 100:g} %, {MAX_GRADE * 100:g} %] (got {x * 100:g} %)",
            where,
        )
    return g


def road_load_least(a: Any, b: Any, c: Any) -> np.ndarray:
    """N: the least value over v >= 0 of a coast-down road load A + B·v + C·v² with a negative
    B (arrays too): A − B²/(4C) where C > 0 (at v = −B/(2C)), −inf where C <= 0; A where
    B >= 0. The one rule of the Vehicle's check and of a batch's varied A, B, C."""
    a, b, c = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (a, b, c)))
    with np.errstate(divide="ignore", invalid="ignore"):
        inner = np.where(c > 0.0, a - b * b / (4.0 * c), -np.inf)
    return np.where(b < 0.0, inner, a)
