"""A GTFS feed as trips on :class:`~tractive.drive.route.Route` lines (issue 12, item 1).

:func:`load_feed` reads a feed (zip or folder) and builds, per trip, a route from the trip's
first stop to its last: stop positions along the shape (``shape_dist_traveled`` where the stop
times and the shape both give it and its unit is recognised, else the stops projected on the
shape geometry, else - no shape - straight lines between the stops), dwell times from
``stop_times`` (departure − arrival), a speed limit by route type and, when given, the
elevation profile of the shape (from a CSV, or sampled from a DEM raster). The scheduled
running time is the arrival at the last stop minus the departure from the first.
``block_id`` groups trips into vehicle schedules. A template trip of ``frequencies.txt`` becomes
one trip per departure (:mod:`tractive.gtfs.frequencies`).

A feed with problems gives one line per problem (:attr:`Feed.problems`) and the trips that can
still be used; times past 24:00 are valid GTFS (service after midnight) and are kept.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from tractive.drive.route import Route
from tractive.drive.route_csv import MAX_SPEED
from tractive.errors import ParameterError, did_you_mean
from tractive.gtfs.frequencies import departures, expanded_id
from tractive.gtfs.geometry import (
    DISTANCE_UNITS,
    FAR_FROM_SHAPE,
    Shape,
    distance_unit,
    straight_positions,
)
from tractive.gtfs.options import ImportOptions
from tractive.gtfs.rows import Problems, stop_times, trip_table
from tractive.gtfs.tables import FeedTables, listed

COVER_TOLERANCE = 10.0
"""m: an elevation profile that leaves more than this of a trip uncovered (the heights held at
its ends) is a problem line; a profile measured along the road may end a few metres before the
shape drawn beside it."""
_SDT_PROBLEM = (
    "stop_times.txt: shape_dist_traveled outside the shape's range or spanning under "
    "1 % of it (another unit than shapes.txt?), stops projected on the shape"
)
POSITION_SOURCES = ("shape_dist_traveled", "projection", "straight")
"""How a trip's stop positions were found (the ``positions_from`` of :class:`GtfsTrip`)."""


@dataclass(frozen=True, eq=False)
class GtfsTrip:
    """One trip of a feed: its ids, its :class:`Route` (positions from its first stop, m) and
    its schedule. ``departure`` and ``arrival`` are seconds of the service day (s; past 86400
    after midnight); ``stop_arrivals`` / ``stop_departures`` per stop of the route (s)."""

    trip_id: str
    route_id: str
    service_id: str
    block_id: str
    shape_id: str
    direction_id: str
    route_type: int
    route: Route
    stop_ids: tuple[str, ...]
    stop_arrivals: np.ndarray
    stop_departures: np.ndarray
    positions_from: str

    @property
    def departure(self) -> float:
        """Scheduled departure from the first stop (s of the service day)."""
        return float(self.stop_departures[0])

    @property
    def arrival(self) -> float:
        """Scheduled arrival at the last stop (s of the service day)."""
        return float(self.stop_arrivals[-1])

    @property
    def scheduled_running_time(self) -> float:
        """Arrival at the last stop minus departure from the first (s), dwells included."""
        return self.arrival - self.departure


@dataclass(frozen=True, eq=False)
class Feed:
    """The usable trips of a feed (by trip id), the problems (one line each) and the blocks
    (``block_id`` -> trip ids in order of departure)."""

    source: str
    trips: dict[str, GtfsTrip]
    problems: tuple[str, ...]
    blocks: dict[str, tuple[str, ...]] = field(default_factory=dict)

    def table(self) -> pd.DataFrame:
        """One row per trip: ids, length (m), stops, departure and arrival (s), the scheduled
        running time (s) and where the positions came from."""
        rows = [
            {
                "trip_id": t.trip_id,
                "route_id": t.route_id,
                "service_id": t.service_id,
                "block_id": t.block_id,
                "shape_id": t.shape_id,
                "direction_id": t.direction_id,
                "route_type": t.route_type,
                "length_m": t.route.length,
                "stops": t.route.stop_positions.size,
                "departure_s": t.departure,
                "arrival_s": t.arrival,
                "scheduled_running_time_s": t.scheduled_running_time,
                "positions_from": t.positions_from,
            }
            for t in self.trips.values()
        ]
        return pd.DataFrame(rows, columns=_TABLE_COLUMNS)


_TABLE_COLUMNS = [
    "trip_id", "route_id", "service_id", "block_id", "shape_id", "direction_id", "route_type",
    "length_m", "stops", "departure_s", "arrival_s", "scheduled_running_time_s", "positions_from",
]  # fmt: skip


def load_feed(source: str | Path, options: ImportOptions | None = None) -> Feed:
    """Read a GTFS feed (zip file or folder) into :class:`GtfsTrip` routes (module docstring).

    Raises :class:`ParameterError` only when ``source`` is not a feed at all or an option asks
    for what the feed lacks (a ``service_ids`` entry it does not have, a ``service_date``
    without calendar tables); every problem of the feed's content is a line of
    :attr:`Feed.problems` and the trips it concerns are left out (or, without shapes, measured
    as straight lines, which the line says). The trips of ``frequencies.txt`` are one trip per
    departure, ``<trip_id>@<HH:MM:SS>`` (:mod:`tractive.gtfs.frequencies`).
    """
    opts = options or ImportOptions()
    tables = FeedTables(source)
    probs = Problems(tables.problems)
    trips = trip_table(tables, opts, probs)
    st = stop_times(tables, trips, probs)
    at_frequency = departures(tables, trips, probs)
    built: dict[str, GtfsTrip] = {}
    taken = set(trips.index)  # the ids of trips.txt (an expanded trip may not take one)
    if st is not None:
        ctx = _Context(tables, opts, probs)
        for trip_id, rows in st.groupby("trip_id", sort=False):
            trip = ctx.build(trips.loc[str(trip_id)], rows)
            if trip is None:
                continue
            if trip.trip_id not in at_frequency:
                built[trip.trip_id] = trip
                continue
            for t in _expand(trip, at_frequency[trip.trip_id], taken, probs):
                built[t.trip_id] = t
    return Feed(str(source), built, probs.done(), _blocks(built))


def _expand(template: GtfsTrip, starts: np.ndarray, taken: set[str],
            probs: Problems) -> list[GtfsTrip]:  # fmt: skip
    """The trips of a frequencies.txt template: one per departure ``starts`` (s of the service
    day), the template's schedule shifted to leave its first stop then, named
    :func:`~tractive.gtfs.frequencies.expanded_id` (an id that trips.txt already has: skipped
    with a line)."""
    out = []
    for start in starts:
        tid = expanded_id(template.trip_id, float(start))
        if tid in taken:
            probs.add("frequencies.txt: a trip it defines has the id of a trip of trips.txt, "
                      "skipped", tid)  # fmt: skip
            continue
        shift = float(start) - template.departure
        route = replace(template.route, name=tid, where=f"trip {tid}")
        out.append(replace(template, trip_id=tid, route=route,
                           stop_arrivals=template.stop_arrivals + shift,
                           stop_departures=template.stop_departures + shift))  # fmt: skip
    return out


def _blocks(trips: dict[str, GtfsTrip]) -> dict[str, tuple[str, ...]]:
    """``block_id`` -> the ids of its trips in order of departure (trips without a block are
    in none)."""
    blocks: dict[str, list[GtfsTrip]] = defaultdict(list)
    for t in trips.values():
        if t.block_id:
            blocks[t.block_id].append(t)
    return {
        b: tuple(t.trip_id for t in sorted(ts, key=lambda t: t.departure))
        for b, ts in blocks.items()
    }


class _Context:
    """The feed's stops and shapes, and the positions found per (shape, stop pattern)."""

    def __init__(self, tables: FeedTables, opts: ImportOptions, probs: Problems) -> None:
        self.opts = opts
        self.probs = probs
        self.dem_profiles: dict[str, tuple[np.ndarray, np.ndarray] | str] = {}
        stops = tables.get("stops")
        self.stops: pd.DataFrame | None = None
        if stops is not None:
            dup = stops["stop_id"].duplicated()
            if dup.any():
                probs.lines.append(
                    f"stops.txt: stop_id repeated, the first row is used: "
                    f"{listed(stops.stop_id[dup])}"
                )
            stops = stops[~dup].set_index("stop_id")
            lat = pd.to_numeric(stops["stop_lat"], errors="coerce")
            lon = pd.to_numeric(stops["stop_lon"], errors="coerce")
            # outside WGS 84 (inf, lat 999): as not a number (the projection fails on them)
            self.stops = stops.assign(
                lat=lat.where(lat.between(-90.0, 90.0)), lon=lon.where(lon.between(-180.0, 180.0))
            )
        self.shape_rows: dict[str, pd.DataFrame] = {}
        shapes = tables.get("shapes")
        self.has_shapes = shapes is not None
        if shapes is not None:
            shapes = shapes.assign(
                seq=pd.to_numeric(shapes["shape_pt_sequence"], errors="coerce"),
                lat=pd.to_numeric(shapes["shape_pt_lat"], errors="coerce"),
                lon=pd.to_numeric(shapes["shape_pt_lon"], errors="coerce"),
                sdt=pd.to_numeric(shapes.get("shape_dist_traveled", np.nan), errors="coerce"),
            )
            for sid, g in shapes.groupby("shape_id", sort=False):
                self.shape_rows[str(sid)] = g.sort_values("seq", kind="stable")
        self.shapes: dict[str, Shape | None] = {}
        self.placed: dict[tuple[str, tuple[str, ...]], tuple[np.ndarray, str]] = {}
        # the problem kinds of a placed stop pattern, named for every trip that reuses it
        self.placed_problems: dict[tuple[str, tuple[str, ...]], list[str]] = {}
        if not self.has_shapes:
            probs.lines.append(
                "shapes.txt missing: stop positions are straight lines between the stops "
                "(shorter than the road)"
            )
        unknown = [sid for sid in opts.elevation if sid not in self.shape_rows]
        if unknown and self.has_shapes:  # a typo ("sh1" for "SH1") would leave its shape flat
            same = [k for k in self.shape_rows if k.casefold() == unknown[0].casefold()]
            hint = (
                f"did you mean {same[0]!r}?" if same else did_you_mean(unknown[0], self.shape_rows)
            )
            hint = f" ({hint})" if hint.startswith("did you mean") else ""
            probs.lines.append(f"elevation CSV: shape_id not in shapes.txt, profile unused: "
                               f"{listed(unknown)}{hint}")  # fmt: skip

    def shape(self, shape_id: str) -> Shape | None:
        """The shape in metres, None when the feed lacks it or its points are unusable."""
        if shape_id not in self.shapes:
            g = self.shape_rows.get(shape_id)
            ok = (
                g is not None and len(g) >= 2 and bool(g[["seq", "lat", "lon"]].notna().all().all())
            )
            self.shapes[shape_id] = (
                Shape.from_points(shape_id, g["lat"].to_numpy(), g["lon"].to_numpy())
                if ok and g is not None
                else None
            )
        return self.shapes[shape_id]

    def positions(self, trip_id: str, shape_id: str, rows: pd.DataFrame) -> tuple[Any, str] | None:
        """Stop positions (m) of a trip and where they came from, None if they cannot be found."""
        stop_ids = tuple(rows["stop_id"])
        key = (shape_id, stop_ids)
        sdt = rows["sdt"].to_numpy(float)
        if key in self.placed and not np.all(np.isfinite(sdt)):
            for kind in self.placed_problems.get(key, ()):  # the pattern's problems, this trip's
                self.probs.add(kind, trip_id)
            return self.placed[key]
        before = {k: len(v) for k, v in self.probs.by_kind.items()}
        shape = self.shape(shape_id) if shape_id else None
        if shape_id and shape is None and self.has_shapes:
            self.probs.add("trips.txt: shape_id not in shapes.txt (or unusable), straight "
                           "lines between the stops used", trip_id)  # fmt: skip
        if shape is not None and np.all(np.isfinite(sdt)):
            g = self.shape_rows[shape_id]["sdt"].to_numpy(float)
            unit = (
                distance_unit(shape.length, float(g[-1] - g[0])) if np.all(np.isfinite(g)) else None
            )
            if unit is not None and _within_shape(sdt, g):
                return (sdt - g[0]) * DISTANCE_UNITS[unit], "shape_dist_traveled"
            if unit is not None:
                self.probs.add(_SDT_PROBLEM, trip_id)
        if self.stops is None:
            self.probs.add("stops.txt unusable: stop positions unknown, trip skipped", trip_id)
            return None
        known = rows["stop_id"].isin(self.stops.index)
        if not known.all():
            self.probs.add("stop_times.txt: stop_id not in stops.txt, trip skipped", trip_id)
            return None
        where = self.stops.loc[list(stop_ids)]
        if where[["lat", "lon"]].isna().any().any():
            self.probs.add("stops.txt: stop_lat/stop_lon not a number in [-90, 90] / "
                           "[-180, 180] degrees, trip skipped", trip_id)  # fmt: skip
            return None
        lat, lon = where["lat"].to_numpy(), where["lon"].to_numpy()
        if shape is None:
            if self.has_shapes and not shape_id:
                self.probs.add("trips.txt: no shape_id, straight lines between the stops used",
                               trip_id)  # fmt: skip
            out: tuple[Any, str] = (straight_positions(lat, lon), "straight")
        else:
            pos, off = shape.place(lat, lon)
            if off.max() > FAR_FROM_SHAPE:
                self.probs.add(f"stops farther than {FAR_FROM_SHAPE:g} m from the trip's shape "
                               "(positions may be wrong)", trip_id)  # fmt: skip
            out = (pos, "projection")
        self.placed[key] = out
        self.placed_problems[key] = [  # the trip's own shape_dist_traveled: its own problem
            k
            for k, v in self.probs.by_kind.items()
            if len(v) > before.get(k, 0) and k != _SDT_PROBLEM
        ]
        return out

    def build(self, trip: pd.Series, rows: pd.DataFrame) -> GtfsTrip | None:
        """The :class:`GtfsTrip` of one trip, or None (the reason added to the problems)."""
        tid = str(trip["trip_id"])
        if len(rows) < 2:
            self.probs.add("stop_times.txt: fewer than 2 stops, trip skipped", tid)
            return None
        found = self.positions(tid, str(trip["shape_id"]), rows)
        if found is None:
            return None
        pos, source = found
        arr, dep = rows["arr"].to_numpy(float), rows["dep"].to_numpy(float)
        sched = _schedule(np.asarray(pos, float), arr, dep, self.opts.merge_distance)
        if isinstance(sched, str):
            self.probs.add(sched, tid)
            return None
        keep, pos_m, arr_m, dep_m = sched
        stop_ids = tuple(np.asarray(rows["stop_id"])[keep])
        try:
            route = self._route(trip, stop_ids, pos_m, arr_m, dep_m)
        except ParameterError as exc:
            self.probs.add(f"route not usable ({exc.field}: {exc.message}), trip skipped", tid)
            return None
        return GtfsTrip(
            trip_id=tid, route_id=str(trip["route_id"]), service_id=str(trip["service_id"]),
            block_id=str(trip["block_id"]), shape_id=str(trip["shape_id"]),
            direction_id=str(trip["direction_id"]), route_type=int(trip["route_type"]),
            route=route, stop_ids=stop_ids, stop_arrivals=arr_m, stop_departures=dep_m,
            positions_from=source,
        )  # fmt: skip

    def dem_profile(self, shape_id: str, trip_id: str) -> tuple[np.ndarray, np.ndarray] | None:
        """The DEM's profile of a shape (sampled once per shape), or None (a problem)."""
        if shape_id not in self.dem_profiles:
            self.dem_profiles[shape_id] = _dem_profile_of(self, shape_id)
        found = self.dem_profiles[shape_id]
        if isinstance(found, str):
            self.probs.add(found, trip_id)
            return None
        return found

    def _route(self, trip: pd.Series, stop_ids: tuple[str, ...], pos: np.ndarray,
               arr: np.ndarray, dep: np.ndarray) -> Route:  # fmt: skip
        s = pos - pos[0]
        dwell = np.concatenate([[0.0], dep[1:-1] - arr[1:-1], [0.0]])
        limit = self.opts.limit_for(int(trip["route_type"]))
        data: dict[str, Any] = {
            "name": str(trip["trip_id"]),
            "source": "GTFS",
            "stops": [
                {"position": float(p), "dwell": float(d), "name": n}
                for p, d, n in zip(s, dwell, stop_ids, strict=True)
            ],
            "limits": [{"from": 0.0, "speed": MAX_SPEED if limit is None else limit}],
        }
        sid, tid = str(trip["shape_id"]), str(trip["trip_id"])
        profile = self.opts.elevation.get(sid)
        if profile is None and self.opts.dem is not None:
            profile = self.dem_profile(sid, tid)
        elif profile is None and self.opts.elevation:
            self.probs.add("elevation CSV: no profile for the trip's shape_id, flat", tid)
        if profile is not None:
            data["elevation"] = _elevation(profile, float(pos[0]), float(pos[-1]))
            d = profile[0]
            if _uncovered(d, float(pos[0]), float(pos[-1])) > COVER_TOLERANCE:
                self.probs.add(f"elevation CSV: the profile of shape {sid} covers "
                               f"{d[0]:g}-{d[-1]:g} m along it, less than the trip; the heights "
                               "beyond are held constant", tid)  # fmt: skip
        return Route.from_dict(data, where=f"trip {tid}")


def _dem_profile_of(ctx: _Context, shape_id: str) -> tuple[np.ndarray, np.ndarray] | str:
    """The DEM's profile of a shape, or why there is none."""
    shape = ctx.shape(shape_id) if shape_id else None
    if shape is None or ctx.opts.dem is None:
        return "no shape to sample the DEM along, no elevation"
    d, h = ctx.opts.dem.profile(shape, ctx.opts.dem_spacing)
    if not np.all(np.isfinite(h)):
        return f"shape leaves the DEM {ctx.opts.dem.path} or meets nodata, no elevation"
    return d, h


def _uncovered(d: np.ndarray, s0: float, s1: float) -> float:
    """m of the stretch ``s0``-``s1`` along a shape (a trip) beyond the profile's distances
    ``d`` (m), where the heights are held at the profile's first or last."""
    return max(0.0, min(float(d[0]), s1) - s0) + max(0.0, s1 - max(float(d[-1]), s0))


def _within_shape(sdt: np.ndarray, shape_sdt: np.ndarray) -> bool:
    """Whether a trip's ``shape_dist_traveled`` at its stops fits its shape's (in the file's
    unit): within the shape's range (to 1 % of it) and spanning at least 1 % of it. A stop
    beyond the shape, or distances in km beside a shape in m (1,000× too short a trip), fail."""
    lo, hi = float(shape_sdt[0]), float(shape_sdt[-1])
    span = hi - lo
    if not span > 0.0:
        return False
    inside = sdt.min() >= lo - 0.01 * span and sdt.max() <= hi + 0.01 * span
    return bool(inside and sdt[-1] - sdt[0] >= 0.01 * span)


def _schedule(pos: np.ndarray, arr: np.ndarray, dep: np.ndarray, merge: float) -> Any:
    """Stops kept (closer than ``merge`` m to the previous: one stop), positions (m),
    arrivals and departures (s), times missing at intermediate stops interpolated by
    distance; or the problem (a string)."""
    if np.isnan(arr[0]) or np.isnan(dep[-1]) or np.isnan(arr[-1]):
        return "stop_times.txt: no time at the first or last stop, trip skipped"
    if np.any(np.diff(pos) < -1e-6):
        return "shape_dist_traveled decreases along the trip, trip skipped"
    arr, dep = arr.copy(), dep.copy()
    timed = ~np.isnan(arr)
    if not timed.all():  # from the departure before to the arrival after, by distance
        gap = np.flatnonzero(~timed)
        known = np.flatnonzero(timed)
        after = known[np.searchsorted(known, gap)]
        before = known[np.searchsorted(known, gap) - 1]
        span = pos[after] - pos[before]
        frac = np.divide(pos[gap] - pos[before], span, out=np.zeros(gap.size), where=span > 0)
        arr[gap] = dep[before] + frac * (arr[after] - dep[before])
        dep[gap] = arr[gap]
    if np.any(dep < arr) or np.any(arr[1:] < dep[:-1]):
        return "stop_times.txt: times go backwards, trip skipped"
    keep = np.ones(pos.size, bool)
    last = 0
    for k in range(1, pos.size):  # merge stops closer than `merge`: first arrival, last departure
        if pos[k] - pos[last] < merge:
            keep[k] = False
            dep[last] = dep[k]
        else:
            last = k
    if not keep[-1]:  # the end stays the last stop of the trip
        keep[last], keep[-1] = False, True
        arr[-1] = arr[last]
    if keep.sum() < 2:
        return "stops all at one place, trip skipped"
    return keep, pos[keep], arr[keep], dep[keep]


def _elevation(profile: tuple[np.ndarray, np.ndarray], s0: float, s1: float) -> list[dict]:
    """The elevation entries of a route from ``s0`` to ``s1`` (m along the shape)."""
    d, h = profile
    inner = (d > s0) & (d < s1)
    ds = np.concatenate([[s0], d[inner], [s1]])
    hs = np.interp(ds, d, h)
    return [{"position": float(x - s0), "height": float(y)} for x, y in zip(ds, hs, strict=True)]
