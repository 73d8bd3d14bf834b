"""Options of the GTFS import: speed limits by route type and the elevation profiles (a CSV, or
a DEM raster sampled along the shapes, :mod:`tractive.gtfs.dem`)."""

from __future__ import annotations

import datetime as dt
import math
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
import pandas as pd

from tractive.errors import ParameterError
from tractive.gtfs.dem import DEM_SPACING, Dem, read_dem
from tractive.io.files import read_text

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

    ``speed_limits``: m/s by (basic) route type, None for no limit (defaults
    :data:`ROUTE_TYPE_LIMITS`); ``elevation``: a CSV of ``shape_id, distance_m, elevation_m``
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
        limits = {int(k): v for k, v in dict(self.speed_limits).items()}
        for k, v in limits.items():
            if v is not None and not (np.isfinite(v) and 0 < v <= 150.0):
                raise ParameterError(f"speed_limits[{k}]", f"must be in (0, 150] m/s (got {v})")
        object.__setattr__(self, "speed_limits", MappingProxyType(limits))
        if self.service_date is not None:
            from tractive.gtfs.calendar import service_date

            object.__setattr__(self, "service_date", service_date(self.service_date))
        if not (0.0 <= self.merge_distance <= 50.0):
            raise ParameterError("merge_distance", "must be in [0, 50] m")
        if not (1.0 <= self.dem_spacing <= 1000.0):
            raise ParameterError("dem_spacing", f"must be in [1, 1000] m (got {self.dem_spacing})")

    def limit_for(self, route_type: int) -> float | None:
        """The speed limit (m/s) of a route type, None for none."""
        return self.speed_limits.get(basic_route_type(route_type))

    @classmethod
    def with_elevation(cls, path: str | Path, **kwargs: Any) -> ImportOptions:
        """Options with the elevation profiles of a CSV file (:func:`read_elevation`)."""
        return cls(elevation=read_elevation(path), **kwargs)

    @classmethod
    def with_dem(cls, path: str | Path, **kwargs: Any) -> ImportOptions:
        """Options with the heights of a DEM raster (:func:`~tractive.gtfs.dem.read_dem`)."""
        return cls(dem=read_dem(path), **kwargs)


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
