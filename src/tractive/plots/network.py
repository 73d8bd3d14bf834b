"""Plots of a network study (issue 12, item 5); they take the tables of
:mod:`tractive.study.network` and compute nothing.

* :func:`plot_energy_per_km` — energy per km by route: one bar per vehicle (the mean over the
  route's trips and the conditions), whiskers from the minimum to the maximum.
* :func:`plot_route_day` — a map-free chart of one route over the service day: energy per km
  of each trip by its departure time (mean over the conditions, whiskers min-max) and the
  delay against the schedule (simulated − scheduled running time, mean over the conditions)
  with the late threshold; points, not lines, as the trips of both directions and of several
  service days alternate.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.ticker import FuncFormatter, MultipleLocator

from tractive.plots._style import finish


def plot_energy_per_km(routes: pd.DataFrame, path: str | Path | None = None) -> Any:
    """Bars of ``energy_kwh_per_km`` (the route's energy over its distance) by route (x) and
    vehicle (colour), whiskers from ``energy_kwh_per_km_min`` to ``_max`` (the spread of the
    trips' own figures over trips and conditions); ``routes``:
    :func:`tractive.study.network.route_table`."""
    route_ids = sorted(routes["route_id"].unique())
    vehicles = sorted(routes["vehicle"].unique())
    width = 0.8 / max(len(vehicles), 1)
    x = np.arange(len(route_ids))
    fig, ax = plt.subplots(figsize=(max(6.0, 1.2 * len(route_ids) + 3.0), 4.5))
    for k, veh in enumerate(vehicles):
        r = routes[routes["vehicle"] == veh].set_index("route_id").reindex(route_ids)
        mean = r["energy_kwh_per_km"].to_numpy()
        err = np.vstack([mean - r["energy_kwh_per_km_min"], r["energy_kwh_per_km_max"] - mean])
        ax.bar(x + (k - (len(vehicles) - 1) / 2) * width, mean, width, label=veh,
               yerr=err, capsize=3, error_kw={"lw": 0.9})  # fmt: skip
    ax.set_xticks(x, route_ids, rotation=30 if len(route_ids) > 6 else 0)
    ax.set_xlabel("route")
    ax.set_ylabel("energy per km [kWh/km]")
    ax.set_title(
        "Energy per km by route\n(bar: the route's energy / distance; whiskers: min-max of\n"
        "the trips' own figures over trips and conditions)",
        fontsize=10,
    )
    ax.legend(title="vehicle", fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(axis="y", alpha=0.3)
    return finish(fig, path)


def plot_route_day(
    day: pd.DataFrame, route_id: str, late_margin_s: float, path: str | Path | None = None
) -> Any:
    """Energy per km (kWh/km) and delay (min) of each trip of ``route_id`` by departure time
    (h of the service day), one line per vehicle; late trips (under any condition) marked.
    ``day``: :func:`tractive.study.network.route_day_table`."""
    d = day[day["route_id"] == route_id]
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    several = d["service_id"].nunique() > 1
    for (veh, service), r in d.groupby(["vehicle", "service_id"], sort=True):
        h = r["departure_h"].to_numpy()
        label = f"{veh}, {service}" if several else str(veh)
        mean = r["energy_kwh_per_km_mean"].to_numpy()
        spread = np.vstack([mean - r["energy_kwh_per_km_min"], r["energy_kwh_per_km_max"] - mean])
        bars = ax1.errorbar(h, mean, yerr=spread, fmt="o", ms=4, capsize=2, lw=0.8, label=label)
        colour = bars[0].get_color()
        ax2.plot(h, r["delay_s_mean"] / 60.0, "o", ms=4, color=colour)
        late = r["late"].to_numpy(dtype=bool)
        if late.any():
            ax2.plot(h[late], r["delay_s_max"].to_numpy()[late] / 60.0, "x", color="tab:red", ms=7)
    ax2.axhline(late_margin_s / 60.0, color="tab:red", ls="--", lw=0.9,
                label=f"late beyond {late_margin_s / 60.0:.3g} min")  # fmt: skip
    ax2.axhline(0.0, color="0.5", lw=0.6)
    ax1.set_ylabel("energy per km [kWh/km]")
    ax1.set_title(f"Route {route_id}: trips by departure (whiskers: min-max over the conditions)")
    ax1.legend(title="vehicle, service" if several else "vehicle", fontsize=8,
               loc="upper left", bbox_to_anchor=(1.01, 1.0))  # fmt: skip
    ax2.set_ylabel("delay: simulated - scheduled\nrunning time [min]")
    ax2.set_xlabel("departure from the first stop [h:min of the service day]")
    if d["late"].any():
        ax2.plot([], [], "x", color="tab:red", ms=7, label="late (largest delay)")
    ax2.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    span = float(np.ptp(d["departure_h"])) if len(d) else 0.0
    ax2.xaxis.set_major_locator(MultipleLocator(next(s for s in (0.25, 0.5, 1, 2, 3, 4, 6)
                                                     if span / s <= 12)))  # fmt: skip
    ax2.xaxis.set_major_formatter(FuncFormatter(_clock))
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
    return finish(fig, path)


def _clock(hours: float, _pos: Any = None) -> str:
    """Hours of the service day as ``H:MM`` (past 24 after midnight, as GTFS writes them)."""
    minutes = round(hours * 60.0)
    return f"{minutes // 60}:{minutes % 60:02d}"


def plot_network(
    routes: pd.DataFrame, day: pd.DataFrame, late_margin_s: float, folder: str | Path
) -> list[Path]:
    """Write ``energy_per_km.png`` and one ``route-<id>.png`` per route into ``folder``."""
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "energy_per_km.png"]
    plot_energy_per_km(routes, paths[0])
    for rid in sorted(day["route_id"].unique()):
        safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in str(rid))
        paths.append(out / f"route-{safe}.png")
        plot_route_day(day, rid, late_margin_s, paths[-1])
    return paths
