"""Peak power of the trips of a study (issue 12, item 5: peak power per route).

The batch kernel behind the study's rows keeps no per-step maximum, so the peak comes from
recorded runs (:func:`tractive.drive.trip.simulate`, the same physics step by step): one run per
distinct trip route (trips of the same stops, dwells, grades and limits give the same run),
vehicle and condition, with the condition's passengers, auxiliary power and aggressiveness as
in :func:`tractive.study.run.run_trips`. ``peak_traction_power_kw`` is the largest traction
power at the wheel FT·v over a step; ``peak_battery_power_kw`` the largest power at the battery
terminals (electric powertrain model only; NaN otherwise).
"""

from __future__ import annotations

import hashlib

import numpy as np
import pandas as pd

from tractive.drive.route import Route
from tractive.drive.trip import simulate
from tractive.gtfs import GtfsTrip
from tractive.physics.vehicle import load_vehicle
from tractive.study.design import Study
from tractive.study.run import VARIED


def _route_key(route: Route) -> str:
    h = hashlib.sha256()
    for a in (route.stop_positions, route.dwell_times, route.grades, route.speed_limits):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def peak_power(study: Study, *, max_runs: int = 5000) -> pd.DataFrame | None:
    """One row per trip, vehicle and condition with ``peak_traction_power_kw`` and
    ``peak_battery_power_kw``; None when more than ``max_runs`` recorded runs would be needed."""
    routes: dict[str, Route] = {}
    key_of: list[tuple[str, str]] = []
    for trip in study.trips:
        route = trip.route if isinstance(trip, GtfsTrip) else trip
        key = _route_key(route)
        routes.setdefault(key, route)
        key_of.append((trip.trip_id if isinstance(trip, GtfsTrip) else trip.name, key))
    cond = study.conditions
    if len(routes) * len(study.spec.vehicles) * len(cond) > max_runs:
        return None
    peaks = []
    for name in study.spec.vehicles:
        base = load_vehicle(name)
        for c in cond.itertuples(index=False):
            fields = {k: getattr(c, k) for k in VARIED if k in cond}
            if "passengers" in fields:
                fields["passengers"] = int(fields["passengers"])
            veh = base.replace(**fields)
            for key, route in routes.items():
                ts = simulate(veh, route, study.spec.dt, raise_on_stall=False).columns()
                pbat = ts["battery_power_w"].max() if "battery_power_w" in ts else np.nan
                peaks.append((name, int(c.condition), key, ts["traction_power_w"].max(), pbat))
    cols = ["peak_traction_power_kw", "peak_battery_power_kw"]
    per_run = pd.DataFrame(peaks, columns=["vehicle", "condition", "_key", *cols])
    per_run[cols] /= 1000.0
    trips = pd.DataFrame(key_of, columns=["trip_id", "_key"])
    return trips.merge(per_run, on="_key").drop(columns="_key")
