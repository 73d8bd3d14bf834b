"""JSON-safe values: the one rule of every JSON answer (the command line's ``--json``, the web
API, the summary file of ``tractive run --out``): NaN and ±inf become null (JSON has neither,
and ``json.dumps`` would write ``NaN``, which strict parsers refuse), numpy scalars and arrays
become Python numbers and lists, and a float is written to 13 significant digits
(:data:`SIGNIFICANT_DIGITS`): the last of a double's 16 carry the arithmetic's rounding, not
the model (a line speed of 130 km/h read back from m/s is 130.00000000000003), and 13 keep a
relative resolution of 5e-13 or finer, below every tolerance of the model (the ledger's
1e-9). No numpy import (the command line's ``--help`` stays fast): numpy values are recognised
by their ``tolist``."""

from __future__ import annotations

import math
from typing import Any

__all__ = ["SIGNIFICANT_DIGITS", "jsonable"]

SIGNIFICANT_DIGITS = 13
"""Significant digits of a float in a JSON answer (module docstring)."""


def jsonable(obj: Any) -> Any:
    """``obj`` with NaN and ±inf as None, floats to :data:`SIGNIFICANT_DIGITS` significant
    digits, numpy scalars as Python numbers and numpy arrays as (nested) lists, inside dicts
    (keys as strings), lists and tuples."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, float):
        return float(f"{obj:.{SIGNIFICANT_DIGITS}g}") if math.isfinite(obj) else None
    if obj is None or isinstance(obj, str | int):
        return obj
    tolist = getattr(obj, "tolist", None)  # numpy arrays and scalars
    if callable(tolist):
        return jsonable(tolist())
    return obj
