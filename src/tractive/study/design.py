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
from tractive.physics.vehicle import load_vehicle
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
        cols = {}
        for key, v in given.items():
            if isinstance(v, Uniform):
                cols[key] = rng.uniform(v.low, v.high, n)
            else:
                cols[key] = rng.choice(np.asarray(v, float), n)
        df = pd.DataFrame(cols, index=range(n))
    if "passengers" in df:
        df["passengers"] = np.round(df["passengers"]).astype(int)
    if "temperature" in df and spec.auxiliary:
        pts = sorted(spec.auxiliary, key=lambda p: p.temperature)
        df["auxiliary_power"] = np.interp(
            df["temperature"], [p.temperature for p in pts], [p.power for p in pts]
        )
    df.insert(0, "condition", np.arange(len(df)))
    return df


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
        feed = load_feed(folder / f.path, opts)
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
    for name in spec.vehicles:  # a bad condition is refused before any run
        try:
            check_variations(load_vehicle(name), varied)  # as the run loads it
        except ParameterError as exc:
            field = f"conditions.{exc.field}" if exc.field in varied else exc.field
            raise ParameterError(field, f"{exc.message} (vehicle {name})") from None
    chunks = _chunks(trips, spec, len(cond))
    fingerprint = _fingerprint(spec, trips, cond)
    return Study(spec, tuple(trips), cond, chunks, problems, fingerprint, folder.resolve())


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


def _fingerprint(spec: StudyFile, trips: list[GtfsTrip | Route], cond: pd.DataFrame) -> str:
    """A hash of what the results depend on: the study, the trips' routes, the conditions."""
    dump = spec.model_dump(mode="json")
    if dump.get("feed") and dump["feed"].get("service_date") is None:
        del dump["feed"]["service_date"]  # a key added later: the stores before it still match
    h = hashlib.sha256(json.dumps(dump, sort_keys=True).encode())
    for t in trips:
        r = t.route if isinstance(t, GtfsTrip) else t
        for a in (r.stop_positions, r.dwell_times, r.grades, r.speed_limits):
            h.update(np.ascontiguousarray(a).tobytes())
    h.update(pd.util.hash_pandas_object(cond, index=False).to_numpy().tobytes())
    return h.hexdigest()[:16]
