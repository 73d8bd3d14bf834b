"""Frequency-based trips of a GTFS feed: ``frequencies.txt`` (GTFS Schedule reference).

A row ``trip_id, start_time, end_time, headway_secs[, exact_times]`` makes its trip a template:
trips leave the template's first stop at ``start_time + n·headway_secs`` for n = 0, 1, ... while
the departure is before ``end_time`` (``end_time`` itself excluded), each with the template's
stop times shifted by the same amount (the template's ``stop_times`` give the times relative
to its first departure). ``exact_times`` 0 (frequency-based: the headway is what riders are
told) and 1 (schedule-based: exactly these departures) give the same departures here, a
simulation of scheduled trips. The template is not a trip itself; each departure is one, named
``<trip_id>@<HH:MM:SS>`` (``T1@06:10:00``, :func:`expanded_id`) and keeping the template's
route, service, shape and block.

A row that cannot be used (a time that is not ``H:MM:SS``, a headway that is not a positive
integer of seconds, a start not before the end, a period overlapping an earlier one of the
same trip, a trip not in trips.txt) is left out with a problem line; a template without a
usable row is skipped.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from tractive.gtfs.rows import Problems
from tractive.gtfs.tables import FeedTables, format_time, listed, parse_times

COLUMNS = ("trip_id", "start_time", "end_time", "headway_secs")
"""The required columns of frequencies.txt (``exact_times`` is optional, 0 by default)."""


def expanded_id(trip_id: str, departure: float) -> str:
    """The id of a trip of a template: ``T1@06:10:00`` (departure from the first stop, s of the
    service day, as GTFS writes times)."""
    return f"{trip_id}@{format_time(departure)}"


def departures(tables: FeedTables, trips: pd.DataFrame, probs: Problems) -> dict[str, np.ndarray]:
    """Template ``trip_id`` -> the departures from its first stop (s of the service day, in
    order) of the trips frequencies.txt defines, for the imported trips (``trips``, indexed by
    trip_id; the templates of services not imported are left out without a line). The rows'
    problems go to ``probs``; a template none of whose rows can be used maps to an empty array
    (the caller skips it)."""
    freq = tables.get("frequencies")
    if freq is None or freq.empty:
        return {}
    missing = [c for c in COLUMNS if c not in freq.columns]
    if missing:
        probs.lines.append(
            f"frequencies.txt: column{'s' if len(missing) > 1 else ''} {', '.join(missing)} "
            "missing; the table is ignored (its trips count once, at their stop_times)"
        )
        return {}
    all_trips = tables.get("trips")
    in_feed = freq["trip_id"].isin(all_trips["trip_id"] if all_trips is not None else [])
    if not in_feed.all():
        probs.lines.append(f"frequencies.txt: {int((~in_feed).sum())} rows of trips not in "
                           f"trips.txt are ignored ({listed(freq.trip_id[~in_feed])})")  # fmt: skip
    freq = freq[freq["trip_id"].isin(trips.index)]
    start, bad_s = parse_times(freq["start_time"])
    end, bad_e = parse_times(freq["end_time"])
    text = freq["headway_secs"].fillna("").astype(str).str.strip()
    headway = pd.to_numeric(text.where(text.str.fullmatch(r"\d+")), errors="coerce").to_numpy()
    exact = freq.get("exact_times", pd.Series("", index=freq.index)).fillna("").astype(str)
    checks = (
        (bad_s | bad_e | np.isnan(start) | np.isnan(end),
         "start_time/end_time not H:MM:SS, row ignored"),
        (~(headway > 0), "headway_secs not a positive integer of seconds, row ignored"),
        (start >= end, "start_time not before end_time, row ignored"),
    )  # fmt: skip
    usable = np.ones(len(freq), bool)
    ids = freq["trip_id"].to_numpy()
    for bad, what in checks:
        bad = bad & usable  # one line per row: its first problem
        for tid in ids[bad]:
            probs.add(f"frequencies.txt: {what}", str(tid))
        usable &= ~bad
    for tid in ids[~exact.str.strip().isin(["", "0", "1"]).to_numpy()]:
        probs.add("frequencies.txt: exact_times not 0 or 1, read as 0 (the same departures "
                  "here)", str(tid))  # fmt: skip
    out: dict[str, np.ndarray] = {str(t): np.empty(0) for t in ids}
    rows = pd.DataFrame({"trip_id": ids, "start": start, "end": end, "headway": headway})
    for tid, g in rows[usable].sort_values(["trip_id", "start"], kind="stable").groupby("trip_id"):
        runs, last_end = [], -np.inf
        for r in g.itertuples():
            if r.start < last_end:  # GTFS: the periods of one trip must not overlap
                probs.add("frequencies.txt: a period overlaps an earlier one of the same trip, "
                          "row ignored", str(tid))  # fmt: skip
                continue
            runs.append(np.arange(r.start, r.end, r.headway))
            last_end = r.end
        out[str(tid)] = np.concatenate(runs)
    for tid, deps in out.items():
        if deps.size == 0:
            probs.add("frequencies.txt: no usable row for a template trip, trip skipped", tid)
    return out
