"""Request input of the web API: quantities with units read like the command line's options,
vehicles, routes, cycles and scenarios by preset name or inline, work limits, and JSON out.

Quantities: a string with a unit (``"50 km/h"``) is converted; a bare number is read in the
unit the field's schema names (as ``tractive --help`` shows it in brackets), so ``"flow": 600``
is 600 veh/h. An error about a field given with a unit is quoted in that unit
(:func:`tractive.units.in_unit`). Files are never read: a vehicle, route, cycle or scenario is a
built-in preset's name or an inline object with the keys of its TOML file.
"""

from __future__ import annotations

import math
from types import TracebackType
from typing import Any

import numpy as np
import orjson

from tractive._checks import check_count as check_count  # the one integer bounds check
from tractive.errors import ParameterError
from tractive.io.jsonable import jsonable as jsonable  # the one rule, used here


class WorkLimitError(ParameterError):
    """A request asks for more work (steps, vehicles, samples) than the endpoint's limit."""


class Inputs:
    """The quantities of one request, parsed to SI; the unit each was given in is kept so that
    an error about it is quoted in that unit. Use as a context manager around the work."""

    def __init__(self) -> None:
        self.given: dict[str, tuple[str, str]] = {}

    def q(self, value: Any, unit: str, si: str, field: str, *, allow_inf: bool = False) -> float:
        """``value`` in SI (``si``); a bare number is in ``unit``."""
        from tractive.units import given_unit, parse_quantity

        out = parse_quantity(value, si, field, bare_unit=unit, allow_inf=allow_inf)
        self.given[field] = (si, given_unit(value, unit))
        return out

    def fields(self, body: Any) -> dict[str, Any]:
        """Every quantity field of a request ``body`` (those with an ``x-unit`` in the schema,
        :func:`tractive.web.schemas.quantity`) in SI, None where not given; ``inf`` and
        ``brick-wall`` where the field allows an infinite value."""
        from tractive.web.schemas import SI

        out: dict[str, Any] = {}
        for name, info in type(body).model_fields.items():
            extra = info.json_schema_extra
            if not isinstance(extra, dict) or "x-unit" not in extra:
                continue
            value, unit, inf = getattr(body, name), str(extra["x-unit"]), bool(extra["x-allow-inf"])
            if value is None:
                out[name] = None
            elif inf and isinstance(value, str) and value.strip().lower() == "brick-wall":
                out[name] = math.inf
            else:
                out[name] = self.q(value, unit, SI[unit], name, allow_inf=inf)
        return out

    def q_list(self, value: Any, unit: str, si: str, field: str, max_items: int) -> list[float]:
        """A list of quantities (a JSON list, or a comma-separated string as on the command
        line) of at most ``max_items`` values, in SI."""
        items = value.split(",") if isinstance(value, str) else list(value)
        items = [v.strip() if isinstance(v, str) else v for v in items]
        if not items or items == [""]:
            raise ParameterError(field, f"give at least one value in {unit}")
        if "" in items:  # "0,,5": a value left out by mistake (the command line's rule)
            raise ParameterError(field, f"item {items.index('') + 1} of {value!r} is empty")
        if len(items) > max_items:
            raise WorkLimitError(
                field, f"at most {max_items} values, the limit of this endpoint (got {len(items)})"
            )
        out = [self.q(v, unit, si, field) for v in items]
        return out

    def __enter__(self) -> Inputs:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        if isinstance(exc, ParameterError) and exc.field in self.given:
            from tractive.units import in_unit

            quoted = in_unit(exc, *self.given[exc.field])
            if quoted is not exc:
                raise quoted from None


def check_work(field: str, amount: float, limit: float, what: str) -> None:
    """Refuse work over an endpoint's limit: ``what`` (e.g. "time steps") ``amount`` > ``limit``."""
    if amount > limit:
        raise WorkLimitError(
            field,
            f"the request needs about {amount:,.0f} {what}; the limit of this endpoint is "
            f"{limit:,.0f} (use the Python API or the command line for larger runs)",
        )


# ---- vehicles, routes, cycles, scenarios ------------------------------------------------------
def vehicle_of(spec: str | dict[str, Any], field: str = "vehicle") -> Any:
    """A built-in vehicle by name, or one from an inline object (the keys of a vehicle TOML)."""
    from tractive.physics.vehicle import Vehicle, preset

    if isinstance(spec, str):
        return preset(spec)
    return Vehicle.from_dict(spec, where=field)


def route_of(spec: str | dict[str, Any], field: str = "route") -> Any:
    """A built-in route by name, or one from an inline object (the keys of a route TOML)."""
    from tractive.drive.route import Route, route_preset

    if isinstance(spec, str):
        return route_preset(spec)
    return Route.from_dict(spec, where=field)


def cycle_of(spec: Any) -> Any:
    """A built-in drive cycle by name, or an inline one (:class:`~tractive.web.schemas.
    CycleData`: time and speed arrays with units, optional grade), checked here so that an
    error names the array, the sample and the unit it was given in (``loc`` ``cycle.<array>``),
    at most :data:`~tractive.web.limits.MAX_CYCLE_SAMPLES` samples."""
    from tractive.drive.cycles import DriveCycle, cycle_preset
    from tractive.units import parse_quantity
    from tractive.web import limits as L

    if isinstance(spec, str):
        return cycle_preset(spec)
    w = "cycle"
    n = len(spec.time)
    check_work("cycle.time", n, L.MAX_CYCLE_SAMPLES, "samples")
    if n < 2:
        raise ParameterError("time", f"a cycle needs at least 2 samples (got {n})", w)
    arrays = {}
    for name, si in (("time", "s"), ("speed", "m/s"), ("grade", "dimensionless")):
        values = getattr(spec, name)
        if values is None:
            continue
        unit = getattr(spec, f"{name}_unit")
        if len(values) != n:
            raise ParameterError(name, f"needs one value per time ({n}; got {len(values)})", w)
        a = np.asarray(values, dtype=float)
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            raise ParameterError(name, f"must be finite (sample {bad[0]}: got {a[bad[0]]})", w)
        step = np.flatnonzero(np.diff(a) <= 0) + 1 if name == "time" else np.flatnonzero(a < 0)
        if name != "grade" and step.size:
            i = int(step[0])
            rule = f"got {a[i]:g} after {a[i - 1]:g}" if name == "time" else f"got {a[i]:g}"
            need = "increasing" if name == "time" else f">= 0 {unit}"
            raise ParameterError(name, f"must be {need} (sample {i}: {rule} {unit})", w)
        factor = parse_quantity(f"1 {unit}", si, f"{name}_unit", w, allow_inf=False)
        arrays[name] = a * factor
    if "grade" in arrays:
        from tractive._checks import check_grade

        check_grade(arrays["grade"], "grade", w)
    return DriveCycle(
        time=arrays["time"],
        speed=arrays["speed"],
        grade=arrays.get("grade", np.zeros(n)),
        name=spec.name,
        where=w,
    )


def scenario_of(spec: str | dict[str, Any]) -> Any:
    """A built-in scenario by name, or one from an inline object (the keys of a scenario TOML);
    the vehicles and the route it names must be presets (no file is read)."""
    from tractive.io.files import preset_toml
    from tractive.microsim.schema import scenario_from_dict

    if isinstance(spec, str):
        data, where, text = preset_toml("scenario", "scenarios", spec, "scenario")
        return scenario_from_dict(data, where=where, text=text)
    _presets_only(spec)
    return scenario_from_dict(spec, where="scenario")


def _presets_only(data: dict[str, Any]) -> None:
    """The vehicles and the route an inline scenario names must be built-in presets."""
    from tractive.drive.route import route_names
    from tractive.physics.vehicle import preset_names

    line = data.get("line")
    route = line.get("route") if isinstance(line, dict) else None
    if route is not None and str(route).strip().lower() not in route_names():
        raise ParameterError(
            "line.route", f"must be a built-in route ({', '.join(route_names())})", "scenario"
        )
    classes = data.get("classes")
    for i, c in enumerate(classes if isinstance(classes, list) else []):
        veh = c.get("vehicle") if isinstance(c, dict) else None
        if veh is not None and str(veh).strip().lower() not in preset_names():
            raise ParameterError(
                f"classes.{i}.vehicle",
                f"must be a built-in vehicle ({', '.join(preset_names())})",
                "scenario",
            )


# ---- output -------------------------------------------------------------------------------
def _fallback(obj: Any) -> Any:
    """What orjson does not encode itself: arrays it refuses (not C-contiguous, object or
    other dtypes) and numpy scalars, through :func:`jsonable`."""
    if isinstance(obj, np.ndarray | np.generic):
        return jsonable(obj)
    raise TypeError(f"{type(obj).__name__} is not JSON serialisable")


def round_significant(a: np.ndarray) -> np.ndarray:
    """Float array ``a`` to ``SIGNIFICANT_DIGITS`` significant digits, as :func:`jsonable`
    writes a float: m / 10**k with the integer m of that many digits is correctly rounded, so
    it is the double that the decimal reads as. Values whose shifted value lies within 1/64 of
    a half (where the shift's own rounding could tip it), and those whose power of ten is not
    exact in a double (below 1e-11 or from 1e23 in magnitude; rare), go through
    :func:`jsonable` one by one; zeros and non-finite values are kept."""
    from tractive.io.jsonable import SIGNIFICANT_DIGITS

    out = np.array(a, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = SIGNIFICANT_DIGITS - 1 - np.floor(np.log10(np.abs(out)))
    ok = np.isfinite(k) & (np.abs(k) <= 22)
    v, kk = out[ok], k[ok]
    p = 10.0 ** np.abs(kk)
    scaled = np.where(kk >= 0, v * p, v / p)  # within an ulp of the exact decimal shift
    rounded = np.round(scaled)
    out[ok] = np.where(kk >= 0, rounded / p, rounded * p)
    # a shift that lands near a half may round the other way than the exact decimal does:
    # those (about 3 %) and the rare magnitudes are written by jsonable itself
    tie = np.zeros(out.shape, dtype=bool)
    tie[ok] = np.abs(np.abs(scaled - rounded) - 0.5) < 1.0 / 64.0
    rest = np.flatnonzero((np.isfinite(k) & ~ok) | tie)
    out.flat[rest] = [jsonable(float(x)) for x in np.asarray(a, dtype=float).flat[rest]]
    return out


def _tidy(obj: Any) -> Any:
    """``obj`` with its floats and float arrays to the JSON answers' significant digits."""
    if isinstance(obj, dict):
        return {k: _tidy(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_tidy(v) for v in obj]
    if isinstance(obj, float | np.floating):
        return jsonable(obj)
    if isinstance(obj, np.ndarray) and obj.dtype.kind == "f":
        return round_significant(obj)
    return obj


def dumps(obj: Any) -> bytes:
    """Compact JSON of ``obj``, UTF-8: NaN and ±inf as null, floats to the significant digits
    of :func:`jsonable` (float arrays by :func:`round_significant`), numpy arrays as lists
    (orjson, which encodes a float array in C; the rest as :func:`jsonable`)."""
    return orjson.dumps(
        _tidy(obj), default=_fallback, option=orjson.OPT_SERIALIZE_NUMPY | orjson.OPT_NON_STR_KEYS
    )
