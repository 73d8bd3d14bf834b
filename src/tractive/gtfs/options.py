"""Options of the GTFS import: speed limits by route type and the elevation profiles (a CSV, or
a DEM raster sampled along the shapes, :mod:`tractive.gtfs.dem`)."""

from __future__ import annotations

import datetime as dt
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from numbers import Integral
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
import pandas as pd

from tractive.errors import ParameterError
from tractive.gtfs.dem import DEM_SPACING, Dem, read_dem
from tractive.io.files import read_text
from tractive.units import parse_quantity

URBAN_LIMIT = 50.0 / 3.6
"""m/s: the general urban speed limit of 50 km/h (Australian Road Rules r. 25, German StVO
§ 3 (3), French Code de la route R413-3; the default for buses and trams on streets)."""
ROUTE_TYPE_LIMITS: MappingProxyType[int, float | None] = MappingProxyType(
    {0: URBAN_LIMIT, 3: URBAN_LIMIT, 5: URBAN_LIMIT, 11: URBAN_LIMIT}
)
"""Speed limit (m/s) by GTFS ``route_type``: street modes (0 tram, 3 bus, 5 cable tram,
11 trolleybus) at the urban limit; the others (metro, rail, ferry, ...) have no road limit here
and run at the vehicle's ``line_speed``. Extended route types (HVT codes, 100-1700) map to
the basic ones by their hundreds (7xx bus, 8xx trolleybus, 9xx tram, 1xx rail, 4xx metro)."""
_EXTENDED = {1: 2, 2: 3, 4: 1, 7: 3, 8: 11, 9: 0, 10: 4, 12: 4, 13: 6, 14: 7}


def is_route_type(value: float) -> bool:
    """True for a GTFS ``route_type``: a basic type (0-7, 11, 12) or an extended (HVT) one,
    100-1799, as an integer (NaN, inf, 3.7 or 99 are not)."""
    if not (isinstance(value, int | float) and math.isfinite(value) and value == int(value)):
        return False
    t = int(value)
    return t in (0, 1, 2, 3, 4, 5, 6, 7, 11, 12) or 100 <= t <= 1799


def basic_route_type(route_type: int) -> int:
    """The basic GTFS route type (0-12) of a basic or extended ``route_type``."""
    if route_type >= 100:
        return _EXTENDED.get(route_type // 100, -1)
    return route_type


@dataclass(frozen=True, eq=False)
class ImportOptions:
    """How trips become routes.

    ``speed_limits``: speed limit (m/s, or a quantity text such as ``"60 km/h"``; None for no
    limit) by GTFS ``route_type``, merged into the defaults :data:`ROUTE_TYPE_LIMITS` (a key
    given replaces that type's default, the others stay); a key is a basic type (0-7, 11, 12)
    or an extended one (100-1799), and an extended key wins over its basic type
    (:meth:`limit_for`); ``elevation``: a CSV of ``shape_id, distance_m, elevation_m``
    (distance along the shape, m; elevation, m) giving the height profile of the shapes it
    lists (:func:`read_elevation`); ``dem``: a DEM raster (:func:`~tractive.gtfs.dem.read_dem`)
    sampled every ``dem_spacing`` m along the shapes without a CSV profile; ``service_ids``:
    import only these services (all if empty); ``service_date``: import only the trips that
    run on this date (a ``datetime.date`` or ``"YYYY-MM-DD"``; by calendar.txt and
    calendar_dates.txt, :mod:`tractive.gtfs.calendar`; None: every service);
    ``merge_distance``: consecutive stops closer than this (m) along the line are one stop.
    """

    speed_limits: MappingProxyType[int, float | None] = field(
        default_factory=lambda: ROUTE_TYPE_LIMITS
    )
    elevation: MappingProxyType[str, tuple[np.ndarray, np.ndarray]] = field(
        default_factory=lambda: MappingProxyType({})
    )
    service_ids: tuple[str, ...] = ()
    service_date: dt.date | None = None
    merge_distance: float = 1.0
    dem: Dem | None = None
    dem_spacing: float = DEM_SPACING

    def __post_init__(self) -> None:
        object.__setattr__(self, "speed_limits", _speed_limits(self.speed_limits))
        object.__setattr__(self, "service_ids", _service_ids(self.service_ids))
        if self.service_date is not None:
            from tractive.gtfs.calendar import service_date

            object.__setattr__(self, "service_date", service_date(self.service_date))
        if not (0.0 <= self.merge_distance <= 50.0):
            raise ParameterError("merge_distance", "must be in [0, 50] m")
        if not (1.0 <= self.dem_spacing <= 1000.0):
            raise ParameterError("dem_spacing", f"must be in [1, 1000] m (got {self.dem_spacing})")

    def limit_for(self, route_type: int) -> float | None:
        """The speed limit (m/s) of a route type, None for none: the limit of the type itself
        (an extended type given in ``speed_limits``), else of its basic type."""
        if route_type in self.speed_limits:
            return self.speed_limits[route_type]
        return self.speed_limits.get(basic_route_type(route_type))

    @classmethod
    def with_elevation(cls, path: str | Path, **kwargs: Any) -> ImportOptions:
        """Options with the elevation profiles of a CSV file (:func:`read_elevation`)."""
        return cls(elevation=read_elevation(path), **kwargs)

    @classmethod
    def with_dem(cls, path: str | Path, **kwargs: Any) -> ImportOptions:
        """Options with the heights of a DEM raster (:func:`~tractive.gtfs.dem.read_dem`)."""
        return cls(dem=read_dem(path), **kwargs)


def _route_type_key(key: object) -> int:
    """A key of ``speed_limits``: a GTFS route_type as an integer (or its digits as text)."""
    value = key.strip() if isinstance(key, str) else key
    if isinstance(value, str) and value.isdigit():
        value = int(value)
    if isinstance(value, bool) or not isinstance(value, Integral) or not is_route_type(int(value)):
        raise ParameterError(
            f"speed_limits[{key!r}]",
            "the key must be a GTFS route_type: 0-7, 11, 12 or an extended type 100-1799 "
            "(3 is bus, 0 tram, 700 bus service, 900 tram service)",
        )
    return int(value)


def _speed_limits(given: object) -> MappingProxyType[int, float | None]:
    """:data:`ROUTE_TYPE_LIMITS` with the limits ``given`` (m/s, a quantity text, or None)
    merged in, each key a route type and each limit in (0, 150] m/s."""
    if not isinstance(given, Mapping):
        raise ParameterError("speed_limits", f"must be a mapping route_type -> m/s (got {given!r})")
    limits = dict(ROUTE_TYPE_LIMITS)
    for key, value in given.items():
        k = _route_type_key(key)
        name = f"speed_limits[{k}]"
        if value is None:
            limits[k] = None
            continue
        v = parse_quantity(value, "m/s", name, allow_inf=False)
        if not 0.0 < v <= 150.0:
            raise ParameterError(name, f"must be in (0, 150] m/s (got {v:g} m/s)")
        limits[k] = v
    return MappingProxyType(limits)


def _service_ids(given: object) -> tuple[str, ...]:
    """``service_ids`` as a tuple of texts (one text alone is refused: ``"WK"`` is not a list
    of the services W and K, nor silently the service WK)."""
    if isinstance(given, str) or not isinstance(given, Iterable):
        raise ParameterError(
            "service_ids", f"must be a list of service_id texts, e.g. ['WK'] (got {given!r})"
        )
    ids = tuple(given)
    for i, sid in enumerate(ids):
        if not isinstance(sid, str) or not sid.strip():
            raise ParameterError(f"service_ids[{i}]", f"must be a service_id text (got {sid!r})")
    return tuple(sid.strip() for sid in ids)


def read_elevation(path: str | Path) -> MappingProxyType[str, tuple[np.ndarray, np.ndarray]]:
    """Elevation profiles from CSV ``shape_id, distance_m, elevation_m``: per shape, distances
    along the shape (m, increasing) and elevations (m)."""
    import io

    text = read_text(Path(path), "elevation")
    df = pd.read_csv(io.StringIO(text), dtype={"shape_id": str})
    missing = {"shape_id", "distance_m", "elevation_m"} - set(df.columns)
    if missing:
        raise ParameterError("elevation", f"{path}: columns {', '.join(sorted(missing))} missing")
    out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for sid, g in df.groupby("shape_id", sort=False):
        d = g["distance_m"].to_numpy(float)
        h = g["elevation_m"].to_numpy(float)
        if d.size < 2 or np.any(np.diff(d) <= 0) or not np.all(np.isfinite(h)):
            raise ParameterError(
                f"elevation[{sid}]", f"{path}: needs >= 2 rows with increasing distance_m"
            )
        out[str(sid)] = (d, h)
    return MappingProxyType(out)
