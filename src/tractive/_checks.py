"""One validator for the numbers of every module (flow, spacing, capacity, arrivals, microsim).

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
    """``value`` as a float array; booleans and non-numbers are a ParameterError."""
    if isinstance(value, bool | np.bool_):
        raise ParameterError(field, f"must be a number, got {value!r}")
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(
            field, f"must be a number or an array of numbers, got {value!r}"
        ) from None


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
