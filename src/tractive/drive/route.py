"""Routes: distance-indexed grade, speed limits and stops with dwell times (seed §2.3).

A :class:`Route` is frozen and validated on construction. Positions are metres along the line
from its origin; ``grades`` are tan α (rise over run) from each ``grade_positions`` entry to the
next; ``speed_limits`` (m/s) likewise from each ``limit_positions`` entry; stops are positions
with dwell times (s). The last stop is the end of the route; a stop at position 0 is the
departure and its dwell is not part of the trip.

Files: TOML (``[[stops]]``, ``[[grades]]`` or ``[[elevation]]``, ``[[limits]]`` tables with
units) and CSV (columns ``position_m, grade, speed_limit_kmh, stop, dwell_s``; one row per
change, blank cells mean "no change"). Built-in examples are in ``tractive/data/routes/``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from tractive._checks import MAX_GRADE, check_name
from tractive._model import format_loc, parse_loc, validate
from tractive.drive.route_csv import MAX_SPEED, csv_fields
from tractive.drive.route_schema import (
    GradeEntry,
    LimitEntry,
    RouteFile,
)
from tractive.errors import ParameterError
from tractive.io import files as _files
from tractive.io.files import read_text, read_toml, where_at
from tractive.physics.curves import MIN_CURVE_RADIUS
from tractive.units import convert_fields, quantities

_ROUTE_UNITS = {
    "length": "m",
    "grade_positions": "m",
    "grades": "dimensionless",
    "limit_positions": "m",
    "speed_limits": "m/s",
    "stop_positions": "m",
    "dwell_times": "s",
    "curve_positions": "m",
    "curve_radii": "m",
}
"""The unit of each quantity field of :class:`Route`: given as text (``"1.2 km"``,
``["0 m", "500 m"]``) or pint Quantities, they are converted, as in every constructor."""

MIN_LENGTH = 1.0
"""The shortest route, m: twice the stop tolerance of the route driver (0.5 m), so that a
trip's distance is the route's (a 1 mm route was driven 6.7 mm, with per-km figures of that)."""


def _arr(x: Any, name: str = "", where: str | None = None) -> np.ndarray:
    try:
        a = np.array(x, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError(
            name, f"must be numbers (SI) or quantities (got {x!r})", where
        ) from None
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Route:
    """A line with grades, speed limits and stops. All arrays are SI and read-only."""

    length: float
    grade_positions: np.ndarray
    grades: np.ndarray
    limit_positions: np.ndarray
    speed_limits: np.ndarray
    stop_positions: np.ndarray
    dwell_times: np.ndarray
    stop_names: tuple[str, ...] = ()
    name: str = "route"
    description: str = ""
    source: str = ""
    curve_positions: Any = None
    curve_radii: Any = None
    where: str | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        w = self.where
        object.__setattr__(self, "name", check_name(self.name, where=w))
        convert_fields(self, _ROUTE_UNITS)
        try:
            object.__setattr__(self, "length", float(self.length))
        except (TypeError, ValueError):
            raise ParameterError(
                "length", f"must be a number of m (got {self.length!r})", w
            ) from None
        if not np.isfinite(self.length) or self.length < MIN_LENGTH:
            raise ParameterError(
                "length", f"must be finite and >= {MIN_LENGTH:g} m (got {self.length:g} m)", w
            )
        for name in (
            "grade_positions",
            "grades",
            "limit_positions",
            "speed_limits",
            "stop_positions",
            "dwell_times",
        ):
            object.__setattr__(self, name, _arr(getattr(self, name), name, w))
        self._set_curves()
        if len(self.stop_names) != len(self.stop_positions):
            names = tuple(f"stop {i + 1}" for i in range(len(self.stop_positions)))
            object.__setattr__(self, "stop_names", names)
        self._check_segments(
            "grades", self.grade_positions, self.grades, -MAX_GRADE, MAX_GRADE, ("%", 100.0)
        )
        self._check_segments(
            "speed_limits", self.limit_positions, self.speed_limits, 1e-3, MAX_SPEED,
            ("km/h", 3.6),
        )  # fmt: skip
        sp = self.stop_positions
        if sp.size == 0:
            raise ParameterError("stops", "a route needs at least one stop (its end)", w)
        _check_finite("stops", "position", sp, w)
        # a negative position first (it said "must increase"), then the order, then the end
        for out, check in ((sp < 0, None), (np.diff(sp, prepend=-np.inf) <= 0, "increase"),
                           (sp > self.length + 1e-9, None)):  # fmt: skip
            if np.any(out):
                i = int(np.argmax(out))
                why = (f"stop positions must increase (got {sp[i]} m)" if check else
                       f"must be within [0, {self.length:g}] m (got {sp[i]:g} m)")  # fmt: skip
                raise ParameterError(f"stops[{i}].position", why, w)
        if abs(sp[-1] - self.length) > 1e-6:
            raise ParameterError(
                "stops",
                f"the last stop must be at the end of the route ({self.length} m), got {sp[-1]} m",
                w,
            )
        if self.dwell_times.shape != sp.shape:
            raise ParameterError("stops.dwell", "one dwell time per stop is needed", w)
        bad = ~np.isfinite(self.dwell_times) | (self.dwell_times < 0) | (self.dwell_times > 86400)
        if np.any(bad):
            i = int(np.argmax(bad))
            raise ParameterError(
                f"stops[{i}].dwell", f"must be in [0, 86400] s (got {self.dwell_times[i]:g} s)", w
            )

    def _set_curves(self) -> None:
        """Curves as segments from 0 m (radius inf = straight); none given: one straight."""
        w = self.where
        pos = _arr([] if self.curve_positions is None else self.curve_positions, "curves", w)
        rad = _arr([] if self.curve_radii is None else self.curve_radii, "curves", w)
        if pos.shape != rad.shape:
            raise ParameterError("curves", "one radius per curve start", self.where)
        bad = np.isnan(rad) | (rad < MIN_CURVE_RADIUS)
        if np.any(bad):
            i = int(np.argmax(bad))
            raise ParameterError(
                f"curves[{i}].radius",
                f"must be >= {MIN_CURVE_RADIUS:g} m or 'straight' (got {rad[i]:g} m)",
                self.where,
            )
        _check_finite("curves", "from", pos, self.where)
        if pos.size and (pos[0] < 0.0 or np.any(np.diff(pos) <= 0) or pos[-1] >= self.length):
            raise ParameterError(
                "curves.from", f"curve starts must increase within [0, {self.length}) m", self.where
            )
        if not pos.size or pos[0] > 0.0:  # straight before the first curve
            pos, rad = _arr([0.0, *pos]), _arr([np.inf, *rad])
        object.__setattr__(self, "curve_positions", pos)
        object.__setattr__(self, "curve_radii", rad)

    @property
    def has_curves(self) -> bool:
        """True when the route has a curve (a radius below infinity)."""
        return bool(np.any(np.isfinite(self.curve_radii)))

    def curve_radius_at(self, s: np.ndarray | float) -> np.ndarray:
        """Curve radius (m, inf on a straight) at positions s (m)."""
        i = np.searchsorted(self.curve_positions, s, side="right") - 1
        return self.curve_radii[np.clip(i, 0, None)]

    def _check_segments(
        self,
        field_name: str,
        pos: np.ndarray,
        val: np.ndarray,
        lo: float,
        hi: float,
        shown: tuple[str, float],
    ) -> None:
        """Segment starts from 0 m, increasing, within the route; values in [lo, hi] (SI),
        quoted in ``shown`` (unit, factor from SI: grades in %, limits in km/h)."""
        w = self.where
        if pos.size == 0 or pos.shape != val.shape:
            raise ParameterError(field_name, "needs one value per segment start, at least one", w)
        _check_finite(field_name, "from", pos, w)
        if pos[0] != 0.0:
            raise ParameterError(field_name, "the first segment must start at 0 m", w)
        if np.any(np.diff(pos) <= 0):
            i = int(np.argmax(np.diff(pos) <= 0)) + 1
            raise ParameterError(
                f"{field_name}[{i}].from", f"segment starts must increase (got {pos[i]} m)", w
            )
        if pos[-1] >= self.length:
            i = int(np.argmax(pos >= self.length))
            raise ParameterError(
                f"{field_name}[{i}].from",
                f"must be < the route's length {self.length:g} m (got {pos[i]:g} m)",
                w,
            )
        bad = ~np.isfinite(val) | (val < lo) | (val > hi)
        if np.any(bad):
            i = int(np.argmax(bad))
            unit, k = shown
            raise ParameterError(
                f"{field_name}[{i}]",
                f"must be in [{lo * k:g}, {hi * k:g}] {unit} (got {val[i] * k:g} {unit})",
                w,
            )

    # ---- queries --------------------------------------------------------------------------
    def grade_at(self, s: np.ndarray | float) -> np.ndarray:
        """Grade tan α at positions s (m)."""
        i = np.searchsorted(self.grade_positions, s, side="right") - 1
        return self.grades[np.clip(i, 0, None)]

    def speed_limit_at(self, s: np.ndarray | float) -> np.ndarray:
        """Speed limit (m/s) at positions s (m)."""
        i = np.searchsorted(self.limit_positions, s, side="right") - 1
        return self.speed_limits[np.clip(i, 0, None)]

    def elevation_at(self, s: np.ndarray | float) -> np.ndarray:
        """Elevation above the origin (m) at positions s along the line: ∫ sin α ds."""
        sin_a = self.grades / np.sqrt(1.0 + self.grades**2)
        knots = np.append(self.grade_positions, self.length)
        h_knots = np.concatenate([[0.0], np.cumsum(np.diff(knots) * sin_a)])
        return np.interp(s, knots, h_knots)

    @property
    def trip_stops(self) -> tuple[np.ndarray, np.ndarray]:
        """Stops the vehicle brakes for (positions > 0) and their dwell times."""
        keep = self.stop_positions > 0.0
        return self.stop_positions[keep].copy(), self.dwell_times[keep].copy()

    def summary(self) -> dict[str, Any]:
        """Length, number of stops, grade range, limit range; the elevation of the end over
        the origin (m) and the climb and descent summed over the grade segments (m)."""
        seg = np.diff(np.append(self.grade_positions, self.length))
        rise = seg * self.grades / np.sqrt(1.0 + self.grades**2)
        return {
            "name": self.name,
            "length_m": self.length,
            "stops": int(self.stop_positions.size),
            "min_grade_percent": 100 * float(self.grades.min()),
            "max_grade_percent": 100 * float(self.grades.max()),
            "min_speed_limit_kmh": float(self.speed_limits.min() * 3.6),
            "max_speed_limit_kmh": float(self.speed_limits.max() * 3.6),
            "elevation_change_m": float(self.elevation_at(self.length)),
            "total_climb_m": float(rise[rise > 0].sum()),
            "total_descent_m": float(-rise[rise < 0].sum()) + 0.0,  # +0.0: not -0.0
        }

    # ---- constructors ---------------------------------------------------------------------
    @classmethod
    @quantities("length", "grade", "speed_limit", "dwell")
    def simple(
        cls,
        length: float,
        grade: float = 0.0,
        speed_limit: float = MAX_SPEED,
        dwell: float = 0.0,
        name: str = "simple",
    ) -> Route:
        """One segment of constant grade and limit from a stop at 0 to a stop at ``length``."""
        return cls(
            length=length,
            grade_positions=np.zeros(1),
            grades=np.array([grade]),
            limit_positions=np.zeros(1),
            speed_limits=np.array([speed_limit]),
            stop_positions=np.array([0.0, length]),
            dwell_times=np.array([0.0, dwell]),
            stop_names=("start", "end"),
            name=name,
        )

    @classmethod
    def from_dict(
        cls, data: dict[str, Any], where: str | None = None, text: str | None = None
    ) -> Route:
        """Build from parsed TOML (see module docstring and ``docs/routes.md``).

        Keys are checked against a schema (unknown keys: "did you mean ...?"); errors name
        ``where`` (the file), the line of the key when the TOML ``text`` is given, and the field.
        """
        w = where or "route"
        f = validate(RouteFile, data, w, text)

        def at(*loc: Any) -> str:
            return where_at(w, text, loc)

        default_dwell = f.default_dwell if f.default_dwell is not None else 0.0
        spos = [st.position for st in f.stops]
        sdw = [default_dwell if st.dwell is None else st.dwell for st in f.stops]
        snames = [
            st.name if st.name is not None else f"stop {i + 1}" for i, st in enumerate(f.stops)
        ]
        length = f.length if f.length is not None else spos[-1]
        if f.elevation is not None and f.grades is not None:
            raise ParameterError(
                "elevation", "give either [[grades]] or [[elevation]]", at("elevation")
            )
        if f.elevation is not None:
            gpos, gval = _elevation_grades(f.elevation, length, at)
        else:
            grades = f.grades or [GradeEntry(**{"from": 0.0, "grade": 0.0})]
            gpos = np.array([g.from_ for g in grades])
            gval = np.array([g.grade for g in grades])
        curves = f.curves or []
        cpos = [c.from_ for c in curves]
        crad = [np.inf if c.radius is None else c.radius for c in curves]
        limits = f.limits or [LimitEntry(**{"from": 0.0, "speed": None})]
        lpos = np.array([x.from_ for x in limits])
        lval = np.array([MAX_SPEED if x.speed is None else x.speed for x in limits])
        try:
            return cls(
                length=length,
                grade_positions=gpos,
                grades=gval,
                limit_positions=lpos,
                speed_limits=lval,
                stop_positions=np.array(spos),
                dwell_times=np.array(sdw),
                stop_names=tuple(snames),
                name=f.name if f.name is not None else "route",
                description=f.description or "",
                source=f.source or "",
                curve_positions=np.array(cpos),
                curve_radii=np.array(crad),
                where=where,
            )
        except ParameterError as exc:  # name the key of the file (and its line)
            loc = _file_loc(parse_loc(exc.field), elevation=f.elevation is not None)
            raise ParameterError(format_loc(loc), exc.message, at(*loc)) from None

    @classmethod
    def from_toml(cls, path: str | Path) -> Route:
        """Load a route from a TOML file."""
        data, text = read_toml(path, "route")
        return cls.from_dict(data, where=str(Path(path)), text=text)

    @classmethod
    def from_csv(cls, path: str | Path, name: str | None = None) -> Route:
        """Load a route from CSV: ``position_m, grade, speed_limit_kmh, stop, dwell_s``.

        Each row is a point of change: a new grade (``grade`` as a number or ``"5 %"``), a new
        speed limit, and/or a stop named ``stop``. The last row must be a stop (the end). The
        ``speed_limit_kmh`` column is required and its first row must give the limit at 0 m
        (``none`` for no limit), so that a file without limits is never read as "no limit".
        """
        p = Path(path)
        text = read_text(p, "route")
        return cls.from_csv_text(text, name=name or p.stem, where=str(p))

    @classmethod
    def from_csv_text(cls, text: str, name: str = "route", where: str | None = None) -> Route:
        """Parse route CSV text (see :meth:`from_csv`)."""
        return cls(**csv_fields(text, where), name=name, where=where)


def _elevation_grades(
    elevation: list[Any], length: float, at: Any
) -> tuple[np.ndarray, np.ndarray]:
    """(segment starts m, grades tan α) of an ``[[elevation]]`` profile: from 0 m to the end
    of the route (the heights are not extrapolated), |Δh| < Δs, grades within ±MAX_GRADE."""
    ep = np.array([e.position for e in elevation])
    eh = np.array([e.height for e in elevation])
    if ep.size < 2 or ep[0] != 0 or np.any(np.diff(ep) <= 0):
        raise ParameterError(
            "elevation",
            "needs >= 2 points with increasing positions from 0 m",
            at("elevation"),
        )
    if abs(ep[-1] - length) > 1e-6:  # beyond it, the last slope was extended
        raise ParameterError(
            f"elevation[{ep.size - 1}].position",
            f"the last point must be at the end of the route ({length:g} m), got "
            f"{ep[-1]:g} m: the heights are not extrapolated",
            at("elevation", ep.size - 1),
        )
    sin_a = np.diff(eh) / np.diff(ep)
    if np.any(np.abs(sin_a) >= 1):
        raise ParameterError("elevation", "height change exceeds the distance", at("elevation"))
    gpos = ep[:-1]
    gval = sin_a / np.sqrt(1 - sin_a**2)
    bad = np.abs(gval) > MAX_GRADE
    if np.any(bad):
        i = int(np.argmax(bad))
        raise ParameterError(
            f"elevation[{i + 1}].height",
            f"gives a grade of {gval[i] * 100:.1f} %, outside ±{MAX_GRADE * 100:g} %",
            at("elevation", i + 1),
        )
    return gpos, gval


def _check_finite(field_name: str, key: str, pos: np.ndarray, where: str | None) -> None:
    """Positions must be finite numbers (a NaN position dropped its stop, limit or grade)."""
    bad = ~np.isfinite(pos)
    if np.any(bad):
        i = int(np.argmax(bad))
        raise ParameterError(
            f"{field_name}[{i}].{key}", f"must be a finite position in m (got {pos[i]:g})", where
        )


def _file_loc(loc: tuple[Any, ...], elevation: bool) -> tuple[Any, ...]:
    """The TOML key of a :class:`Route` field (``speed_limits[1]`` -> ``limits[1].speed``)."""
    if not loc:
        return loc
    head, rest = loc[0], loc[1:]
    if head == "speed_limits":
        head = "limits"
    if head == "grades" and elevation:
        if rest and isinstance(rest[0], int):
            return ("elevation", rest[0] + 1, "height")
        return ("elevation",)
    if head in ("limits", "grades") and len(rest) == 1 and isinstance(rest[0], int):
        rest = (rest[0], "speed" if head == "limits" else "grade")
    return (head, *rest)


# The preset functions look like physics.vehicle's (duplicate check): one public entry each,
# their rules in io.files (preset_names, preset_model, load_spec).
def route_names() -> list[str]:
    """Names of the built-in example routes (``tractive/data/routes``)."""
    return _files.preset_names("routes")


@cache
def route_preset(name: str) -> Route:
    """A built-in route by name (see :func:`route_names`)."""
    return _files.preset_model(Route.from_dict, "route", "routes", name, "route preset")


def load_route(spec: str | Path | Route) -> Route:
    """A route from a preset name, a TOML or CSV path, or a :class:`Route`."""
    route: Route = _files.load_spec(
        spec,
        Route,
        route_preset,
        {".csv": Route.from_csv, ".toml": Route.from_toml},
        Route.from_toml,
        field="route",
    )
    return route
