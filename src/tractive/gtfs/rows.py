"""The rows of a GTFS feed that become trips: ``trips.txt`` with each trip's route type and
service day (:func:`trip_table`), ``stop_times.txt`` in stop order with times in seconds
(:func:`stop_times`), and the problems found in them, one line per kind (:class:`Problems`).
:mod:`tractive.gtfs.feed` builds the trips from them."""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import pandas as pd

from tractive.errors import ParameterError, did_you_mean
from tractive.gtfs.calendar import services_on
from tractive.gtfs.options import ImportOptions, is_route_type
from tractive.gtfs.tables import FeedTables, listed, parse_times


class Problems:
    """Problems grouped by kind: one line per kind naming the trips it concerns."""

    def __init__(self, lines: list[str]) -> None:
        self.lines = lines
        self.by_kind: dict[str, list[str]] = defaultdict(list)

    def add(self, kind: str, trip_id: str) -> None:
        self.by_kind[kind].append(trip_id)

    def done(self) -> tuple[str, ...]:
        out = list(self.lines)
        for kind, ids in self.by_kind.items():
            n = len(set(ids))
            out.append(f"{kind}: {n} trip{'s' if n > 1 else ''} ({listed(ids)})")
        return tuple(out)


def trip_table(tables: FeedTables, opts: ImportOptions, probs: Problems) -> pd.DataFrame:
    """trips.txt with each trip's route type (-1: unknown) and the trips of broken
    references left out."""
    trips = tables.get("trips")
    if trips is None:
        return pd.DataFrame(columns=["trip_id", "route_id", "service_id", "route_type"])
    trips = trips.copy()
    for col in ("block_id", "shape_id", "direction_id"):
        if col not in trips:
            trips[col] = ""
    dup = trips["trip_id"].duplicated(keep="first")
    if dup.any():
        probs.lines.append(
            f"trips.txt: trip_id repeated, the first row is used: {listed(trips.trip_id[dup])}"
        )
        trips = trips[~dup]
    every = trips
    if opts.service_ids:
        check_service_ids(tables, opts.service_ids)
        trips = trips[trips["service_id"].isin(opts.service_ids)]
        if trips.empty:
            probs.lines.append(f"trips.txt: no trip of service_ids {', '.join(opts.service_ids)}")
    if opts.service_date is not None:
        running, lines = services_on(tables, opts.service_date)
        probs.lines.extend(lines)
        day = f"{opts.service_date:%Y-%m-%d %A}"
        that_day = listed(sorted(running)) or "none"
        if not every["service_id"].isin(running).any():
            probs.lines.append(f"no trip runs on {day} by the calendar (services that day: "
                               f"{that_day})")  # fmt: skip
        elif not trips.empty and not trips["service_id"].isin(running).any():
            probs.lines.append(f"the service_ids filter ({', '.join(opts.service_ids)}) leaves no "
                               f"trip on {day} (services that day: {that_day})")  # fmt: skip
        trips = trips[trips["service_id"].isin(running)]
    routes = tables.get("routes")
    if routes is None:
        probs.lines.append("routes.txt missing: route types unknown, trips have no speed limit")
        trips["route_type"] = -1
    else:
        types = pd.to_numeric(routes.set_index("route_id")["route_type"], errors="coerce")
        dup = types.index.duplicated()
        if dup.any():
            probs.lines.append(
                f"routes.txt: route_id repeated, the first row is used: {listed(types.index[dup])}"
            )
        types = types[~dup]
        rt = trips["route_id"].map(types)
        known = trips.route_id.isin(types.index)
        valid = rt.map(is_route_type).astype(bool)
        for tid in trips.trip_id[~known]:
            probs.add("trips.txt: route_id not in routes.txt, trip skipped", tid)
        for tid in trips.trip_id[known & ~valid]:
            probs.add("routes.txt: route_type is not a GTFS route type (0-7, 11, 12 or an "
                      "extended type 100-1799), trip skipped", tid)  # fmt: skip
        trips = trips[valid].assign(route_type=rt[valid].astype(int))
    return trips.set_index("trip_id", drop=False)


def check_service_ids(tables: FeedTables, service_ids: tuple[str, ...]) -> None:
    """ParameterError ``service_ids`` naming the ids that the feed has in none of calendar.txt,
    calendar_dates.txt and trips.txt (a misspelt id would drop its trips without a word), with
    the closest id it has."""
    known: set[str] = set()
    for name in ("calendar", "calendar_dates", "trips"):
        table = tables.get(name)
        if table is not None and "service_id" in table:
            known |= set(table["service_id"].astype(str))
    missing = [s for s in service_ids if s not in known]
    if missing:
        raise ParameterError(
            "service_ids",
            f"{', '.join(missing)} not a service of {tables.source.name} (in none of "
            f"calendar.txt, calendar_dates.txt, trips.txt; {did_you_mean(missing[0], known)})",
        )


def stop_times(tables: FeedTables, trips: pd.DataFrame, probs: Problems) -> pd.DataFrame | None:
    """stop_times.txt of the known trips, in stop order, times in seconds (NaN: not given)."""
    st = tables.get("stop_times")
    if st is None or trips.empty:
        return None
    unknown = ~st["trip_id"].isin(trips.index)
    if unknown.any():
        ids = st.loc[unknown, "trip_id"]
        all_trips = tables.get("trips")
        if all_trips is not None:  # trips of services not imported are not "unknown"
            ids = ids[~ids.isin(all_trips["trip_id"])]
        if len(ids):
            probs.lines.append(
                f"stop_times.txt: {len(ids)} rows of trips not in trips.txt are ignored "
                f"({listed(ids)})"
            )
    st = st[~unknown]
    same = st.duplicated(keep="first")  # a row given twice (every column the same)
    if same.any():
        probs.lines.append(f"stop_times.txt: {int(same.sum())} repeated rows are ignored "
                           f"(trips {listed(st.trip_id[same].unique())})")  # fmt: skip
    st = st[~same].copy()
    arr, bad_a = parse_times(st["arrival_time"])
    dep, bad_d = parse_times(st["departure_time"])
    seq = pd.to_numeric(st["stop_sequence"], errors="coerce")
    # two different rows at one stop_sequence of a trip: the order of its stops is not known
    twice = (
        st.assign(seq=seq).duplicated(["trip_id", "seq"], keep=False).to_numpy()
        & seq.notna().to_numpy()
    )
    bad = bad_a | bad_d | seq.isna().to_numpy() | twice
    for tid in st.trip_id[twice].unique():
        probs.add("stop_times.txt: stop_sequence repeated with other values, trip skipped", tid)
    for tid in st.trip_id[bad_a | bad_d].unique():
        probs.add("stop_times.txt: arrival_time/departure_time not H:MM:SS, trip skipped", tid)
    for tid in st.trip_id[seq.isna().to_numpy()].unique():
        probs.add("stop_times.txt: stop_sequence is not a number, trip skipped", tid)
    st["arr"] = np.where(np.isnan(arr), dep, arr)  # one of the two given: both the same
    st["dep"] = np.where(np.isnan(dep), arr, dep)
    st["seq"] = seq
    if "shape_dist_traveled" in st:
        st["sdt"] = pd.to_numeric(st["shape_dist_traveled"], errors="coerce")
    else:
        st["sdt"] = np.nan
    bad_trips = st.trip_id[bad].unique()
    st = st[~st.trip_id.isin(bad_trips)]
    missing = trips.index[~trips.index.isin(st.trip_id) & ~trips.index.isin(bad_trips)]
    for tid in missing:
        probs.add("trips.txt: trip has no stop_times, skipped", tid)
    return st.sort_values(["trip_id", "seq"], kind="stable")
