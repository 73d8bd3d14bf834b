"""A study as data: its trips, vehicles and conditions, and the chunks of simulations.

The conditions are a table (one row per condition: passengers, auxiliary power (W),
aggressiveness, temperature (°C)) from a grid (every combination of the listed values) or a
Monte Carlo design (``samples`` rows drawn uniformly from the ranges, or from the listed values,
with numpy's PCG64 generator seeded by ``seed``: the same file gives the same rows). Every trip
runs with every vehicle under every condition. A chunk is the work of one task and one Parquet
part: trips of one route with one vehicle, about ``chunk_size`` simulations.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from tractive.drive.batch import check_variations
from tractive.drive.options import dt_checked
from tractive.drive.route import Route, load_route
from tractive.errors import ParameterError
from tractive.gtfs import GtfsTrip, ImportOptions, load_feed
from tractive.gtfs.dem import read_dem
from tractive.physics.vehicle import Vehicle, load_vehicle
from tractive.study.schema import StudyFile, Uniform

CONDITION_KEYS = ("passengers", "auxiliary_power", "aggressiveness", "temperature")
VARIED = ("passengers", "auxiliary_power", "aggressiveness")
"""The condition columns passed to the batch kernel as vehicle fields."""


def varied_columns(cond: pd.DataFrame) -> dict[str, Any]:
    """The columns of a conditions table that vary vehicle fields (:data:`VARIED`), as the
    batch kernel takes them."""
    return {k: cond[k].to_numpy() for k in VARIED if k in cond}


@dataclass(frozen=True)
class Chunk:
    """One task: ``trips`` (indices into the study's trip list) of route ``route_id`` with
    ``vehicle`` under every condition."""

    index: int
    route_id: str
    vehicle: str
    trips: tuple[int, ...]


@dataclass(frozen=True, eq=False)
class Study:
    """A resolved study: trips (``GtfsTrip`` or plain routes), conditions, chunks."""

    spec: StudyFile
    trips: tuple[GtfsTrip | Route, ...]
    conditions: pd.DataFrame
    chunks: tuple[Chunk, ...]
    problems: tuple[str, ...]
    fingerprint: str
    folder: Path | None = None
    """The folder of the study file (its paths are relative to it); None: not known."""

    def vehicle_path(self, name: str) -> str:
        """A vehicle of the study as :func:`~tractive.physics.vehicle.load_vehicle` takes it:
        a file (``.toml``) relative to the study file's folder, as the feed and route files
        are (before, relative to the current directory: ``tractive study report`` run from
        elsewhere lost the battery check), or a preset name."""
        return vehicle_path(self.folder, name)

    @property
    def simulations(self) -> int:
        """Trip simulations of the study: trips × vehicles × conditions."""
        return len(self.trips) * len(self.spec.vehicles) * len(self.conditions)


def conditions_table(spec: StudyFile) -> pd.DataFrame:
    """The table of conditions of a study (module docstring)."""
    cond = spec.conditions
    given = {k: getattr(cond, k) for k in CONDITION_KEYS if getattr(cond, k) is not None}
    if "temperature" in given and "auxiliary_power" in given:
        raise ParameterError(
            "conditions.temperature", "give temperature or auxiliary_power, not both"
        )
    if "temperature" in given and not spec.auxiliary:
        raise ParameterError("auxiliary", "temperature needs [[auxiliary]] points (°C, power)")
    _check_unused(spec, given)
    _whole_passengers(given.get("passengers"))
    if spec.design.kind == "grid":
        for key, v in given.items():
            if isinstance(v, Uniform):
                raise ParameterError(f"conditions.{key}", "a grid needs a list of values")
        combos = list(itertools.product(*given.values())) if given else [()]
        df = pd.DataFrame(combos, columns=list(given), dtype=float)
    else:
        n = spec.design.samples
        if n is None:
            raise ParameterError("design.samples", "a monte-carlo design needs samples >= 1")
        rng = np.random.default_rng(spec.design.seed)
        cols: dict[str, np.ndarray] = {}
        for key, v in given.items():
            if isinstance(v, Uniform) and key == "passengers":  # each count equally likely
                cols[key] = rng.integers(round(v.low), round(v.high), n, endpoint=True)
            elif isinstance(v, Uniform):
                cols[key] = rng.uniform(v.low, v.high, n)
            else:
                cols[key] = rng.choice(np.asarray(v, float), n)
        df = pd.DataFrame(cols, index=range(n))
    if "passengers" in df:
        df["passengers"] = df["passengers"].astype(int)  # whole numbers (_whole_passengers)
    if "temperature" in df and spec.auxiliary:
        pts = sorted(spec.auxiliary, key=lambda p: p.temperature)
        df["auxiliary_power"] = np.interp(
            df["temperature"], [p.temperature for p in pts], [p.power for p in pts]
        )
    df.insert(0, "condition", np.arange(len(df)))
    return df


def _whole_passengers(value: object) -> None:
    """Passengers are whole numbers: a list of them, or a range with whole ends whose counts a
    Monte Carlo design draws each equally likely. Before, 2.5 was rounded half to even (2, and
    3.5 to 4) without a word, and a range {low = 10, high = 12} drew 10, 11, 12 at 25/50/25 %
    (rounded uniform draws; found by an audit). The batch kernel takes whole passengers (their
    mass is passengers × passenger_mass): for a mean load, vary the mass (or list the counts)."""
    if value is None:
        return
    if isinstance(value, Uniform):
        for end in ("low", "high"):
            x = getattr(value, end)
            if x != round(x):
                raise ParameterError(
                    f"conditions.passengers.{end}", f"must be a whole number (got {x:g})"
                )
        return
    for i, x in enumerate(value):  # type: ignore[arg-type]
        if x != round(x):
            raise ParameterError(
                f"conditions.passengers[{i}]",
                f"must be a whole number of passengers (got {x:g})",
            )


def _check_unused(spec: StudyFile, given: dict[str, object]) -> None:
    """Refuse what would have no effect or be extrapolated without a word: [[auxiliary]]
    points without a temperature condition, a temperature point given twice, a temperature
    beyond the points (its power would be that of the nearest point), samples or a seed for a
    grid (it takes every combination)."""
    if spec.auxiliary and "temperature" not in given:
        raise ParameterError(
            "auxiliary", "the points are used with conditions.temperature only (none given)"
        )
    if spec.auxiliary:
        temps = [p.temperature for p in spec.auxiliary]
        twice = sorted({t for t in temps if temps.count(t) > 1})
        if twice:
            raise ParameterError("auxiliary", f"temperature {twice[0]:g} °C given twice")
        t = given["temperature"]
        ends = [t.low, t.high] if isinstance(t, Uniform) else list(t)  # type: ignore[call-overload]
        lo, hi = min(temps), max(temps)
        out = [x for x in ends if not lo <= x <= hi]
        if out:
            raise ParameterError(
                "conditions.temperature",
                f"{out[0]:g} °C is beyond the [[auxiliary]] points ({lo:g} to {hi:g} °C): add "
                "a point there (the power is not extrapolated)",
            )
    if spec.design.kind == "grid":  # (a stored study's dump holds the defaults: None, 0)
        for key, unset in (("samples", None), ("seed", 0)):
            if getattr(spec.design, key) != unset:
                raise ParameterError(
                    f"design.{key}",
                    "is used by kind = monte-carlo only (a grid takes every combination)",
                )


def load_study(spec: StudyFile, folder: Path) -> Study:
    """Resolve a study file: read the feed (or routes), the conditions, the chunks."""
    problems: tuple[str, ...] = ()
    if (spec.feed is None) == (spec.routes is None):
        raise ParameterError("feed", "give either [feed] or routes")
    trips: list[GtfsTrip | Route]
    if spec.feed is not None:
        f = spec.feed
        elev = {} if f.elevation is None else {"elevation": _read_elev(folder / f.elevation)}
        elev |= {} if f.dem is None else {"dem": read_dem(folder / f.dem)}
        opts = ImportOptions(service_ids=tuple(f.service_ids), service_date=f.service_date, **elev)
        try:
            feed = load_feed(folder / f.path, opts)
        except ParameterError as exc:  # the study file's key
            if exc.field in ("service_ids", "service_date"):
                raise ParameterError(f"feed.{exc.field}", exc.message, exc.where) from None
            raise
        problems = feed.problems
        usable = {t.route_id for t in feed.trips.values()}
        missing = [r for r in f.route_ids if r not in usable]
        if missing:  # a misspelt id would drop its route without a word
            raise ParameterError(
                "feed.route_ids",
                f"{', '.join(missing)} not among the routes with usable trips in {f.path} "
                f"({', '.join(sorted(usable)) or 'none'})",
            )
        trips = [t for t in feed.trips.values() if not f.route_ids or t.route_id in f.route_ids]
        trips = trips[: f.max_trips] if f.max_trips else trips
        if not trips:
            why = "; ".join(problems) or (
                f"service_ids {', '.join(f.service_ids)} match no trip" if f.service_ids else ""
            )
            raise ParameterError("feed", f"no usable trips in {f.path}: {why}")
    else:
        trips = [load_route(_local(folder, r)) for r in spec.routes or []]
    dt_checked(spec.dt)
    cond = conditions_table(spec)
    varied = varied_columns(cond)
    vehicles = []
    for name in spec.vehicles:  # a bad condition is refused before any run
        try:
            vehicles.append(load_vehicle(vehicle_path(folder, name)))  # as the run loads it
            check_variations(vehicles[-1], varied)
        except ParameterError as exc:
            field = f"conditions.{exc.field}" if exc.field in varied else exc.field
            raise ParameterError(field, f"{exc.message} (vehicle {name})") from None
    chunks = _chunks(trips, spec, len(cond))
    fingerprint = _fingerprint(spec, trips, cond, vehicles)
    return Study(spec, tuple(trips), cond, chunks, problems, fingerprint, folder.resolve())


def vehicle_path(folder: Path | None, name: str) -> str:
    """:meth:`Study.vehicle_path` for a study file in ``folder`` (None: the current one): a
    file relative to it, as :func:`_local` reads the route files."""
    return name if folder is None else _local(folder, name)


def _read_elev(path: Path):  # type: ignore[no-untyped-def]
    from tractive.gtfs import read_elevation

    return read_elevation(path)


def _local(folder: Path, name: str) -> str:
    p = folder / name
    return str(p) if p.suffix in (".toml", ".csv") else name


def route_id_of(trip: GtfsTrip | Route) -> str:
    """The route id of a trip (a plain route: its name)."""
    return trip.route_id if isinstance(trip, GtfsTrip) else trip.name


def _chunks(trips: list[GtfsTrip | Route], spec: StudyFile, n_cond: int) -> tuple[Chunk, ...]:
    by_route: dict[str, list[int]] = {}
    for i, t in enumerate(trips):
        by_route.setdefault(route_id_of(t), []).append(i)
    per_chunk = max(1, spec.chunk_size // max(n_cond, 1))
    out: list[Chunk] = []
    for vehicle in spec.vehicles:
        for rid, idx in by_route.items():
            for a in range(0, len(idx), per_chunk):
                out.append(Chunk(len(out), rid, vehicle, tuple(idx[a : a + per_chunk])))
    return tuple(out)


def _fingerprint(
    spec: StudyFile, trips: list[GtfsTrip | Route], cond: pd.DataFrame, vehicles: list[Vehicle]
) -> str:
    """A hash of what the results depend on: the study, the trips (their ids, schedule and
    whole route: length, stops, dwells, grades, limits, curves, each with its positions), the
    vehicles (the values they load with: a vehicle file changed in place changes it), the
    conditions. Before, only the routes' stops, dwells, grades and limits (not their positions)
    were hashed: a store of a changed timetable (T1's running time 400 -> 100 s) was resumed
    with the old late flags, found by an audit; a store of that version is refused now (run it
    into a new folder)."""
    dump = spec.model_dump(mode="json")
    if dump.get("feed") and dump["feed"].get("service_date") is None:
        del dump["feed"]["service_date"]
    h = hashlib.sha256(json.dumps(dump, sort_keys=True).encode())
    for t in trips:
        r = t.route if isinstance(t, GtfsTrip) else t
        if isinstance(t, GtfsTrip):
            ids = (t.trip_id, t.route_id, t.service_id, t.block_id, *t.stop_ids)
            h.update(json.dumps(ids).encode())
            h.update(np.ascontiguousarray(t.stop_arrivals, dtype=float).tobytes())
            h.update(np.ascontiguousarray(t.stop_departures, dtype=float).tobytes())
        h.update(np.float64(r.length).tobytes())
        for a in (r.stop_positions, r.dwell_times, r.grade_positions, r.grades,
                  r.limit_positions, r.speed_limits, r.curve_positions, r.curve_radii):  # fmt: skip
            h.update(np.ascontiguousarray(a, dtype=float).tobytes())
    for vehicle in vehicles:
        h.update(vehicle.to_toml().encode())
    h.update(pd.util.hash_pandas_object(cond, index=False).to_numpy().tobytes())
    return h.hexdigest()[:16]
