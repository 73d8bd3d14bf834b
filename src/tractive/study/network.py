"""Network outputs of a study (issue 12, item 5): tables a transport planner reads, from the
results store (pandas over a DuckDB query).

* :func:`trip_table` — per trip, vehicle and condition: energy (kWh, from the battery or the
  tank; wall energy and fuel litres where the vehicle has them), energy per km, the simulated
  against the scheduled running time and the ``late`` flag (delay beyond ``late`` s), the
  energy drawn from the battery (``battery_draw_kwh``) and the peak power (the running maxima
  of the batch kernel, stored with the rows: ``peak_traction_power_kw`` at the wheel, FT·v̄ of
  a step, ``peak_battery_power_kw`` at the battery terminals, NaN without a battery model).
* :func:`block_table` — per vehicle block (``block_id``; a trip without one is its own block,
  ``block_source = "trip"``), vehicle and condition: the block's trips in order of departure
  summed, and the largest depletion of the battery at the end of a trip (``max_draw_kwh``).
* :func:`day_table` — per service day (``service_id``), vehicle and condition: sums of the
  day's trips.
* :func:`route_table` — per route and vehicle, over its trips and the conditions: energy per km
  (mean, min, max), running times, late trips and the peak power.
* :func:`battery_table` — per vehicle and condition: the share of blocks an electric vehicle
  can run without recharging, ``max_draw_kwh`` <= the usable energy (:func:`usable_energy`).

Energy between trips (layovers, dead runs to and from the depot) is not simulated and is not in
the block and day sums. :func:`network_report` builds them all; :func:`write_tables` writes them
as CSV and Parquet.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from tractive._checks import check_range
from tractive.errors import ParameterError, TractiveError
from tractive.physics.energy import J_PER_KWH
from tractive.physics.vehicle import Vehicle, load_vehicle
from tractive.study.design import Study, load_study, vehicle_path
from tractive.study.run import LATE_MARGIN, late_of
from tractive.study.schema import study_dict
from tractive.study.store import FORMAT, MANIFEST, query, store_format

CONDITION_COLUMNS = ("passengers", "auxiliary_power_w", "temperature_c", "aggressiveness")
_TRIP_KEYS = ("vehicle", "condition", "route_id", "service_id", "block_id", "trip_id")
PEAK_COLUMNS = ("peak_traction_power_kw", "peak_battery_power_kw")
_SUMS = ("distance_km", "energy_kwh", "wall_energy_kwh", "fuel_l", "battery_draw_kwh",
         "running_time_s", "scheduled_running_time_s")  # fmt: skip


@dataclass(frozen=True)
class NetworkReport:
    """The network outputs of one store (module docstring); ``notes``: what could not be
    computed and why, and how blocks were formed."""

    trips: pd.DataFrame
    blocks: pd.DataFrame
    days: pd.DataFrame
    routes: pd.DataFrame
    battery: pd.DataFrame
    route_day: pd.DataFrame
    late_margin_s: float
    usable_energy_kwh: dict[str, float]
    notes: tuple[str, ...]

    def tables(self) -> dict[str, pd.DataFrame]:
        """The tables by name (the files of :func:`write_tables`)."""
        return {"trips": self.trips, "blocks": self.blocks, "days": self.days,
                "routes": self.routes, "battery": self.battery,
                "route_day": self.route_day}  # fmt: skip


def check_late(late: float) -> float:
    """The late threshold (s): finite and in [0, 86400] s."""
    return float(check_range(late, "late", low=0.0, high=86400.0, unit="s"))


def check_battery(battery: float | None) -> float | None:
    """An explicit usable battery energy (J): > 0 and at most 100 MWh (1e12 J, the bound of
    ``Battery.capacity``)."""
    if battery is None:
        return None
    return float(check_range(battery, "battery", low=0.0, low_open=True, high=1e12, unit="J"))


_ROW_COLUMNS = (*_TRIP_KEYS, *CONDITION_COLUMNS, "departure_s", "scheduled_running_time_s",
                "status", "distance_m", "tank_energy_kwh", "wall_energy_kwh", "fuel_l",
                "cell_energy_kwh", "running_time_s", *PEAK_COLUMNS)  # fmt: skip


def load_rows(out: str | Path) -> pd.DataFrame:
    """The columns of every simulation row of a results store that the tables use (a million
    rows of all 60-odd columns would take half a GB)."""
    have = set(query(out, "SELECT * FROM results LIMIT 0").columns)
    cols = ", ".join(f'"{c}"' for c in _ROW_COLUMNS if c in have)
    return query(out, f"SELECT {cols} FROM results")


def trip_table(
    rows: pd.DataFrame, late: float = LATE_MARGIN, vehicles: Mapping[str, Vehicle] | None = None
) -> pd.DataFrame:
    """One row per trip, vehicle and condition (module docstring). ``energy_kwh`` is the tank
    energy of the rows: out of the battery terminals for an electric powertrain (or the energy
    chain's storage), the fuel's heating value for an engine; ``battery_draw_kwh`` the energy
    taken from the cells (∫Voc·I dt) with a battery model, the tank energy of another electric
    vehicle, NaN for fuel; ``delay_s`` running − scheduled running time; ``late``: delay >
    ``late`` s (:func:`tractive.study.run.late_of`)."""
    late = check_late(late)
    vehicles = vehicles or {}
    electric = {v: _electric(vehicles.get(v)) for v in rows["vehicle"].unique()}
    model = {v: _battery_model(vehicles.get(v)) for v in electric}
    df = rows.sort_values(["vehicle", "condition", "departure_s", "trip_id"], kind="stable")
    out = df[[c for c in (*_TRIP_KEYS, *CONDITION_COLUMNS) if c in df]].copy()
    out["departure_s"] = df["departure_s"]
    out["arrival_s"] = df["departure_s"] + df["scheduled_running_time_s"]
    out["status"] = df["status"].astype(str)
    out["distance_km"] = df["distance_m"] / 1000.0
    out["energy_kwh"] = df["tank_energy_kwh"]
    # from the wall: a vehicle charged from it (electric, with a battery model), negative
    # where the trip regenerates more than it draws (the saving at the next charge; the sums
    # keep it); NaN for the others (fuel, hybrids, an energy chain's vehicle: their rows hold 0
    # or a hybrid's net battery change). Before, every value <= 0 was dropped: a downhill
    # trip's -0.52 kWh vanished from the day's sum (found by an audit).
    wall = df["wall_energy_kwh"]
    known = df["vehicle"].map(lambda v: vehicles.get(v) is not None).to_numpy(dtype=bool)
    plugged = df["vehicle"].map(lambda v: _plugged(vehicles.get(v))).to_numpy(dtype=bool)
    out["wall_energy_kwh"] = wall.where(np.where(known, plugged, wall != 0))
    out["fuel_l"] = df["fuel_l"] if "fuel_l" in df else np.nan
    out["energy_kwh_per_km"] = out["energy_kwh"] / out["distance_km"]
    cells = df["cell_energy_kwh"] if "cell_energy_kwh" in df else 0.0 * df["tank_energy_kwh"]
    is_model = df["vehicle"].map(model).to_numpy(dtype=bool)
    is_electric = df["vehicle"].map(electric).to_numpy(dtype=bool)
    tank = df["tank_energy_kwh"].to_numpy()
    out["battery_draw_kwh"] = np.where(is_model, cells, np.where(is_electric, tank, np.nan))
    out["running_time_s"] = df["running_time_s"]
    out["scheduled_running_time_s"] = df["scheduled_running_time_s"]
    out["delay_s"] = df["running_time_s"] - df["scheduled_running_time_s"]
    out["late"] = late_of(df["running_time_s"], df["scheduled_running_time_s"], late)
    for col in PEAK_COLUMNS:
        if col in df:
            out[col] = df[col]
    return out.reset_index(drop=True)


def _plugged(v: Vehicle | None) -> bool:
    """True for a vehicle charged from the wall: electric with a battery model."""
    return _electric(v) and _battery_model(v)


def _battery_model(v: Vehicle | None) -> bool:
    return v is not None and v.battery is not None


def _electric(v: Vehicle | None) -> bool:
    """True for a vehicle that runs on electricity (None: not known, counted as electric only
    when the rows show no fuel)."""
    return v is not None and v.energy_carrier == "electricity" and v.engine is None


def _blocks_of(trips: pd.DataFrame) -> pd.DataFrame:
    """``trips`` with ``block`` (the block_id, or the trip_id of a trip without one) and
    ``block_source`` ("block_id" or "trip")."""
    out = trips.copy()
    bid = out["block_id"].fillna("").astype(str)
    out["block_source"] = np.where(bid != "", "block_id", "trip")
    out["block"] = np.where(bid != "", bid, out["trip_id"].astype(str))
    return out


def _services(ids: pd.Series) -> str:
    """The service ids of a group, sorted, space-separated."""
    return " ".join(sorted({str(x) for x in ids}))


def block_table(trips: pd.DataFrame, one_day: bool = False) -> pd.DataFrame:
    """One row per block, vehicle and condition: its trips in order of departure (``trip_ids``,
    space-separated), first departure and last arrival (s of the service day), the sums of
    :data:`_SUMS`, late trips, trips whose run did not end ``ok`` (``trips_not_ok``) and
    ``max_draw_kwh``: the largest cumulative battery draw at the end of a trip of the block
    (the sum, unless a later trip gives energy back).

    ``one_day``: the trips are those of one date (a study's ``service_date``): a block is its
    ``block_id`` over every service running that day (GTFS lets one block hold trips of
    several services, a weekday block with school-day extras), ``service_id`` lists them;
    otherwise a block is a ``block_id`` within one service (services of other days do not
    add up). Before, a block was always split by service: with a service date the battery
    check saw two short blocks where one vehicle runs both (found by an audit: 0.27 + 0.21 kWh
    of one block over a 0.4 kWh battery counted feasible)."""
    t = _blocks_of(trips).sort_values(["departure_s", "trip_id"], kind="stable")
    keys = ["vehicle", "condition", *([] if one_day else ["service_id"]), "block", "block_source"]
    cum = t.groupby(keys, sort=False)["battery_draw_kwh"].cumsum()
    t = t.assign(_cum=cum.where(t["battery_draw_kwh"].notna()), _not_ok=_not_ok(t))
    g = t.groupby(keys, sort=True)
    out = g[list(_SUMS)].sum(min_count=1)
    if one_day:
        out.insert(0, "service_id", g["service_id"].agg(_services))
    out.insert(0, "trips", g.size())
    out.insert(1, "trip_ids", g["trip_id"].agg(" ".join))
    out.insert(2, "first_departure_s", g["departure_s"].min())
    out.insert(3, "last_arrival_s", g["arrival_s"].max())
    out["energy_kwh_per_km"] = out["energy_kwh"] / out["distance_km"]
    out["late_trips"] = g["late"].sum().astype(int)
    out["trips_not_ok"] = g["_not_ok"].sum().astype(int)
    out["max_draw_kwh"] = g["_cum"].max().clip(lower=0.0)
    cond = [c for c in CONDITION_COLUMNS if c in t]
    out = out.join(g[cond].first()) if cond else out
    out = out.reset_index().rename(columns={"block": "block_id"})
    lead = ["vehicle", "condition", "service_id", "block_id", "block_source"]
    return out[[*lead, *[c for c in out.columns if c not in lead]]]


def day_table(trips: pd.DataFrame, service_date: str | None = None) -> pd.DataFrame:
    """One row per service day, vehicle and condition: trips, blocks and the sums of the day's
    trips (distance, energy, wall energy, fuel, battery draw), late trips. A day is a
    ``service_id``, or with ``service_date`` (the study's: its trips run that date) that date,
    over every service running then (``service_id`` lists them; blocks as
    :func:`block_table` with ``one_day``)."""
    t = _blocks_of(trips).assign(_not_ok=lambda d: _not_ok(d))
    if service_date is not None:
        t = t.assign(service_date=service_date)
    keys = ["vehicle", "condition", "service_date" if service_date else "service_id"]
    g = t.groupby(keys, sort=True)
    out = g[["distance_km", "energy_kwh", "wall_energy_kwh", "fuel_l", "battery_draw_kwh"]].sum(
        min_count=1
    )
    if service_date is not None:
        out.insert(0, "service_id", g["service_id"].agg(_services))
    out.insert(0, "trips", g.size())
    out.insert(1, "blocks", g["block"].nunique())
    out["energy_kwh_per_km"] = out["energy_kwh"] / out["distance_km"]
    out["late_trips"] = g["late"].sum().astype(int)
    out["trips_not_ok"] = g["_not_ok"].sum().astype(int)
    cond = [c for c in CONDITION_COLUMNS if c in t]
    out = out.join(g[cond].first()) if cond else out
    return out.reset_index()


def _not_ok(trips: pd.DataFrame) -> pd.Series:
    """True for a trip whose run did not end ``ok`` (stalled, timeout, overran stop, over
    limit): its energy may cover only the part driven."""
    if "status" not in trips:
        return pd.Series(False, index=trips.index)
    return trips["status"].astype(str) != "ok"


def route_day_table(trips: pd.DataFrame) -> pd.DataFrame:
    """One row per route, vehicle and trip over the conditions, by departure: the departure
    (h of the service day, past 24 after midnight), energy per km (mean, min, max), delay (s;
    mean, max) and whether the trip is late under any condition (the line charts per route)."""
    g = trips.groupby(["route_id", "vehicle", "trip_id"], sort=False)
    out = pd.DataFrame(
        {
            "service_id": g["service_id"].first(),
            "departure_h": g["departure_s"].first() / 3600.0,
            "energy_kwh_per_km_mean": g["energy_kwh_per_km"].mean(),
            "energy_kwh_per_km_min": g["energy_kwh_per_km"].min(),
            "energy_kwh_per_km_max": g["energy_kwh_per_km"].max(),
            "delay_s_mean": g["delay_s"].mean(),
            "delay_s_max": g["delay_s"].max(),
            "late": g["late"].any(),
        }
    )
    return out.reset_index().sort_values(["route_id", "vehicle", "departure_h"], kind="stable")


def route_table(trips: pd.DataFrame) -> pd.DataFrame:
    """One row per route and vehicle over its trips and every condition: energy per km (the
    route's energy over its distance, ``energy_kwh_per_km``; and the trips' own figures: mean,
    min, max, the spread over trips and conditions), energy per trip (mean), running time
    (mean) and delay (max), the share of late trips, and the peak power (max) when the trips
    carry it."""
    g = trips.groupby(["route_id", "vehicle"], sort=True)
    e = g["energy_kwh_per_km"]
    out = pd.DataFrame(
        {
            "trips": g["trip_id"].nunique(),
            "simulations": g.size(),
            # the route's energy over its distance (as the days table gives it): a short turn
            # weighs by its km; the mean of the trips' own figures weighs each trip alike
            "energy_kwh_per_km": g["energy_kwh"].sum(min_count=1) / g["distance_km"].sum(),
            "energy_kwh_per_km_mean": e.mean(),
            "energy_kwh_per_km_min": e.min(),
            "energy_kwh_per_km_max": e.max(),
            "energy_kwh_mean": g["energy_kwh"].mean(),
            "running_time_s_mean": g["running_time_s"].mean(),
            "delay_s_max": g["delay_s"].max(),
            "late_share": g["late"].mean(),
        }
    )
    for col in PEAK_COLUMNS:
        if col in trips:
            out[col] = g[col].max()
    return out.reset_index()


def usable_energy(vehicle: Vehicle | None, battery: float | None = None) -> float:
    """Usable battery energy for one block (J): ``battery`` when given (an explicit usable
    energy); else the vehicle's battery ``capacity`` (the usable capacity,
    :class:`~tractive.physics.powertrain.Battery`) × its window from the start of the block,
    ``initial_soc`` down to SOC 0 (the bottom of the usable capacity); NaN for a vehicle without
    a battery model or not electric."""
    if vehicle is not None and not _electric(vehicle):
        return float("nan")
    if battery is not None:
        return battery
    if vehicle is None or vehicle.battery is None:
        return float("nan")
    return vehicle.battery.capacity * vehicle.battery.initial_soc


def battery_table(blocks: pd.DataFrame, usable_kwh: Mapping[str, float]) -> pd.DataFrame:
    """Per vehicle and condition: blocks, blocks feasible without recharging
    (``max_draw_kwh`` <= the usable energy, kWh by vehicle) and their share; ``blocks`` gains
    ``usable_energy_kwh`` and ``feasible`` (NaN where the vehicle has no usable energy)."""
    usable = blocks["vehicle"].map(lambda v: usable_kwh.get(v, np.nan)).astype(float)
    blocks["usable_energy_kwh"] = usable
    ok = blocks["max_draw_kwh"] <= usable
    blocks["feasible"] = ok.where(usable.notna() & blocks["max_draw_kwh"].notna())
    known = blocks[blocks["feasible"].notna()]
    g = known.groupby(["vehicle", "condition"], sort=True)
    out = pd.DataFrame(
        {
            "usable_energy_kwh": g["usable_energy_kwh"].first(),
            "blocks": g.size(),
            "feasible_blocks": g["feasible"].sum().astype(int),
            "max_draw_kwh_max": g["max_draw_kwh"].max(),
        }
    )
    out["feasible_share"] = out["feasible_blocks"] / out["blocks"]
    cond = [c for c in CONDITION_COLUMNS if c in known]
    out = out.join(g[cond].first()) if cond else out
    return out.reset_index()


def study_of_store(out: str | Path) -> Study | None:
    """The study a store was run from, when its manifest records it (``spec``, ``folder``)
    and the inputs still give the store's fingerprint; else None."""
    man = _manifest(out)
    if "spec" not in man or "folder" not in man:
        return None
    try:
        study = load_study(study_dict(man["spec"]), Path(man["folder"]))
    except (TractiveError, OSError):
        return None
    return study if study.fingerprint == man.get("fingerprint") else None


def _manifest(out: str | Path) -> dict[str, Any]:
    """The store's manifest (:data:`~tractive.study.store.MANIFEST`), read once per report."""
    data: dict[str, Any] = json.loads((Path(out) / MANIFEST).read_text(encoding="utf-8"))
    return data


def _partial(man: dict[str, Any], rows: int) -> str | None:
    """A note when the store holds fewer rows than its study's simulations (a run stopped or
    still going, ``max_chunks``): its sums, blocks and battery check cover the rows present
    only, and a block with trips in the missing chunks looks shorter, so feasible (before, the
    report said nothing; found by an audit)."""
    total = man.get("simulations")
    if not isinstance(total, int) or rows >= total:
        return None
    return (
        f"partial store: {rows:,} of {total:,} trip simulations are in it; the sums, the "
        "blocks and the battery check cover those only (a block whose other trips are "
        "missing looks shorter): run the study again into the same --out to finish it"
    )


def _service_date(man: dict[str, Any]) -> str | None:
    """The study's ``feed.service_date`` (ISO text) from the store's manifest, or None."""
    date = ((man.get("spec") or {}).get("feed") or {}).get("service_date")
    return None if date is None else str(date)


def _vehicles(names: list[str], notes: list[str], man: dict[str, Any]) -> dict[str, Vehicle]:
    """The vehicles of the rows, by name; files relative to the study file's folder (the
    manifest's ``folder``), as the run loaded them."""
    folder = Path(man["folder"]) if man.get("folder") else None
    found = {}
    for name in names:
        try:
            found[name] = load_vehicle(vehicle_path(folder, name))
        except (TractiveError, OSError) as exc:
            notes.append(f"vehicle {name}: not loaded ({exc}); no battery check for it")
    return found


def network_report(
    out: str | Path,
    *,
    late: float = LATE_MARGIN,
    battery: float | None = None,
) -> NetworkReport:
    """The network outputs of the store ``out`` (module docstring). ``late`` (s): the delay
    beyond which a trip is late (default :data:`~tractive.study.run.LATE_MARGIN`);
    ``battery`` (J): an explicit usable battery energy for every electric vehicle (default:
    each vehicle's own, :func:`usable_energy`). A store of an earlier format
    (:data:`~tractive.study.store.FORMAT`) has no peak power: the report says so in a note."""
    late = check_late(late)
    battery = check_battery(battery)
    rows = load_rows(out)
    if rows.empty:
        raise ParameterError("dir", f"{out} holds no results yet (run the study first)")
    notes: list[str] = []
    man = _manifest(out)
    partial = _partial(man, len(rows))
    if partial:
        notes.append(partial)
    vehicles = _vehicles(sorted(rows["vehicle"].unique()), notes, man)
    trips = trip_table(rows, late, vehicles)
    fmt = store_format(out)
    if fmt != FORMAT:
        notes.append(
            f"peak power: the store has rows of format {fmt}, without it (this version "
            f"writes format {FORMAT}); run the study into a new folder"
        )
    date = _service_date(man)
    blocks = block_table(trips, one_day=date is not None)
    n_bad = int(_not_ok(trips).sum())
    if n_bad:
        notes.append(f"{n_bad} trip simulations did not end ok (status): their energy covers "
                     "only the part driven (blocks: trips_not_ok)")  # fmt: skip
    n_own = int((blocks["block_source"] == "trip").sum())
    if n_own:
        notes.append(f"{n_own} of {len(blocks)} block rows are single trips without block_id")
    usable = {
        v: usable_energy(vehicles.get(v), battery) / J_PER_KWH for v in rows["vehicle"].unique()
    }
    for v, e in usable.items():
        if not np.isfinite(e) and _electric(vehicles.get(v)):
            notes.append(f"battery: {v} has no battery model; give the usable energy (battery)")
    return NetworkReport(trips, blocks, day_table(trips, date), route_table(trips),
                         battery_table(blocks, usable), route_day_table(trips), late, usable,
                         tuple(notes))  # fmt: skip


def write_tables(report: NetworkReport, folder: str | Path) -> list[Path]:
    """Write each table of ``report`` as ``<name>.csv`` and ``<name>.parquet`` in ``folder``
    (created); return the paths."""
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, df in report.tables().items():
        for suffix, write in ((".csv", df.to_csv), (".parquet", df.to_parquet)):
            path = out / f"{name}{suffix}"
            write(path, index=False)
            paths.append(path)
    return paths


def report_dict(report: NetworkReport, *, rows: bool = True) -> dict[str, Any]:
    """The report as JSON-ready dicts (``--json``): every table's rows unless ``rows`` is
    False (then only the per route, per day and battery tables)."""
    tables = report.tables() if rows else {k: v for k, v in report.tables().items()
                                          if k in ("routes", "days", "battery")}  # fmt: skip
    return {
        "late_margin_s": report.late_margin_s,
        "usable_energy_kwh": report.usable_energy_kwh,
        "notes": list(report.notes),
        **{name: df.to_dict(orient="records") for name, df in tables.items()},
    }
