"""Service days of a GTFS feed: which ``service_id`` runs on a date (``calendar.txt``,
``calendar_dates.txt``; GTFS Schedule reference).

A feed's trips belong to services, and the services to days: a weekday timetable, a Saturday
one, a holiday that runs the Sunday service. Without a date the import keeps the trips of every
service (a study then reports each ``service_id`` as a day of its own); with
``ImportOptions(service_date=...)`` it keeps the trips that run on that date.
"""

from __future__ import annotations

import datetime as dt
import re

import pandas as pd

from tractive.errors import ParameterError
from tractive.gtfs.tables import FeedTables, listed

DAYS = ("monday", "tuesday", "wednesday", "thursday", "friday", "saturday", "sunday")
"""The weekday columns of calendar.txt, Monday first (``date.weekday()`` is their index)."""


def service_date(value: object) -> dt.date:
    """A service date from a ``date`` or an ISO text ``YYYY-MM-DD`` (a TOML date, a command-line
    or JSON string); ParameterError ``service_date`` otherwise."""
    if isinstance(value, dt.datetime):
        raise ParameterError("service_date", f"must be a date YYYY-MM-DD, not a time (got {value})")
    if isinstance(value, dt.date):
        return value
    if isinstance(value, str) and re.fullmatch(r"\d{4}-\d{2}-\d{2}", value.strip()):
        try:
            return dt.date.fromisoformat(value.strip())
        except ValueError:
            pass
    raise ParameterError("service_date", f"must be a date YYYY-MM-DD (got {value!r})")


def _dates(values: pd.Series) -> pd.Series:
    """GTFS dates ``YYYYMMDD`` as timestamps (NaT where the cell is not one)."""
    text = values.fillna("").astype(str).str.strip()
    text = text.where(text.str.fullmatch(r"\d{8}"), "")  # "2014063" is not a date
    return pd.to_datetime(text, format="%Y%m%d", errors="coerce")


def services_on(tables: FeedTables, day: dt.date) -> tuple[set[str], list[str]]:
    """The service_ids that run on ``day``, and the problem lines of the calendar tables.

    A service of ``calendar.txt`` runs on the days whose weekday column is 1 from its
    ``start_date`` to its ``end_date`` (both included); ``calendar_dates.txt`` adds a service
    on a date (``exception_type`` 1) or removes it (2). A row with a date that is not
    ``YYYYMMDD``, a weekday that is not 0 or 1 or an exception type that is not 1 or 2 is left
    out with a line. A feed with neither table cannot say which trips run on a date:
    ParameterError ``service_date``."""
    cal = tables.get("calendar")
    exc = tables.get("calendar_dates")
    if cal is None and exc is None:
        raise ParameterError(
            "service_date",
            f"{tables.source} has neither calendar.txt nor calendar_dates.txt: which services run "
            f"on {day} is not known (leave service_date out to import every service)",
        )
    problems: list[str] = []
    running: set[str] = set()
    stamp = pd.Timestamp(day)
    if cal is not None:
        need = {"service_id", "start_date", "end_date", *DAYS}
        missing = need - set(cal.columns)
        if missing:
            problems.append(f"calendar.txt: columns {', '.join(sorted(missing))} missing, ignored")
        else:
            start, end = _dates(cal["start_date"]), _dates(cal["end_date"])
            flags = cal[list(DAYS)].fillna("").astype(str).apply(lambda c: c.str.strip())
            ok = start.notna() & end.notna() & flags.isin(["0", "1"]).all(axis=1)
            if not ok.all():
                problems.append(
                    "calendar.txt: start_date/end_date not YYYYMMDD or a weekday not 0/1, rows "
                    f"ignored: services {listed(cal.service_id[~ok])}"
                )
            backwards = ok & (start > end)
            if backwards.any():
                problems.append(
                    "calendar.txt: start_date after end_date, rows ignored: services "
                    f"{listed(cal.service_id[backwards])}"
                )
                ok &= ~backwards
            on = ok & (flags[DAYS[day.weekday()]] == "1")
            on &= (start <= stamp) & (end >= stamp)  # NaT compares False
            running = set(cal.service_id[on].astype(str))
    if exc is not None:
        if {"service_id", "date", "exception_type"} - set(exc.columns):
            problems.append("calendar_dates.txt: columns service_id, date, exception_type "
                            "needed, ignored")  # fmt: skip
        else:
            when = _dates(exc["date"])
            kind = exc["exception_type"].fillna("").astype(str).str.strip()
            ok = when.notna() & kind.isin(["1", "2"])
            if not ok.all():
                problems.append(
                    "calendar_dates.txt: date not YYYYMMDD or exception_type not 1/2, rows "
                    f"ignored: services {listed(exc.service_id[~ok])}"
                )
            today = ok & (when == stamp)
            running |= set(exc.service_id[today & (kind == "1")].astype(str))
            running -= set(exc.service_id[today & (kind == "2")].astype(str))
    return running, problems
