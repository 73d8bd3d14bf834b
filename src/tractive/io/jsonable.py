"""JSON-safe values: the one rule of every JSON answer (the command line's ``--json``, the web
API, the summary file of ``tractive run --out``): NaN and ±inf become null (JSON has neither,
and ``json.dumps`` would write ``NaN``, which strict parsers refuse), numpy scalars and arrays
become Python numbers and lists. No numpy import (the command line's ``--help`` stays fast):
numpy values are recognised by their ``tolist``."""

from __future__ import annotations

import math
from typing import Any

__all__ = ["jsonable"]


def jsonable(obj: Any) -> Any:
    """``obj`` with NaN and ±inf as None, numpy scalars as Python numbers and numpy arrays as
    (nested) lists, inside dicts (keys as strings), lists and tuples."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if obj is None or isinstance(obj, str | int):
        return obj
    tolist = getattr(obj, "tolist", None)  # numpy arrays and scalars
    if callable(tolist):
        return jsonable(tolist())
    return obj
