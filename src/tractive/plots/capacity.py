"""Capacity plots: flow at minimum spacing over speed (Figs. 2.14, 2.15), rail capacity over line
speed (§2.5.5) and the capacities of modes (§2.7)."""

from __future__ import annotations

from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from tractive.plots._style import finish
from tractive.traffic.capacity import SpacingCapacity, min_spacing_capacity, min_spacing_flow
from tractive.traffic.rail import (
    RAIL_DEFAULTS,
    open_line_optimum,
    rail_capacity_curves,
    rail_line_capacity,
    rail_speed_grid,
)


def plot_min_spacing_flow(
    reaction_time: float,
    emergency_deceleration: float,
    failure_deceleration: float,
    vehicle_length: float,
    line_speed: float = 80 / 3.6,
    path: str | None = None,
) -> Any:
    """Flow f(v) [veh/h] over speed [km/h] at minimum safe spacing with Q and v_crit marked
    (seed Figs. 2.14 and 2.15)."""
    v = np.linspace(0.0, line_speed, 400)
    f = (
        np.asarray(
            min_spacing_flow(
                v, reaction_time, emergency_deceleration, failure_deceleration, vehicle_length
            )
        )
        * 3600.0
    )
    cap = min_spacing_capacity(
        reaction_time, emergency_deceleration, failure_deceleration, vehicle_length, line_speed
    )
    fig, ax = plt.subplots(figsize=(8, 5))
    ax.plot(v * 3.6, f, color="k", lw=1.6, label="flow f(v) at minimum safe spacing")
    q = cap.capacity_per_hour
    vc = cap.critical_speed_kmh
    ax.axhline(q, color="tab:red", ls="--", lw=1)
    ax.axvline(vc, color="tab:blue", ls=":", lw=1)
    ax.plot([vc], [q], "o", color="tab:red")
    ax.annotate(
        f"Q = {q:.0f} veh/h\nv_crit = {vc:.2f} km/h",
        (vc, q),
        xytext=(12, -40),
        textcoords="offset points",
        fontsize=9,
    )
    af = "∞" if np.isinf(failure_deceleration) else f"{failure_deceleration:.2f}"
    ax.set_title(
        "Flow at minimum safe spacing (seed Figs. 2.14, 2.15)\n"
        f"TE = {reaction_time:.2f} s, aE = {emergency_deceleration:.2f} m/s², "
        f"aF = {af} m/s², L = {vehicle_length:g} m"
    )
    ax.set_xlabel("velocity v [km/h]")
    ax.set_ylabel("flow f(v) [veh/h]")
    ax.set_ylim(0, q * 1.2)
    ax.set_xlim(0, line_speed * 3.6)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    return finish(fig, path)


def _draw_both_limits(ax: Any, x: np.ndarray, tab: pd.DataFrame, dwell_time: float) -> None:
    """The open-line and the station capacity as thin dashed curves."""
    ax.plot(
        x,
        tab["line_trains_per_h"],
        color="k",
        lw=1.0,
        ls="--",
        label="open line: 3600/h_line",
    )
    ax.plot(
        x,
        tab["station_trains_per_h"],
        color="tab:orange",
        lw=1.0,
        ls="--",
        label=f"station stop, dwell {dwell_time:g} s: 3600/h_station",
    )


def _draw_binding_capacity(ax: Any, x: np.ndarray, q: np.ndarray, by_station: np.ndarray) -> None:
    """The binding capacity as a thick curve coloured by the constraint that binds."""
    # the binding capacity, coloured by the constraint (masked where the other one binds)
    colors = {"line": "k", "station": "tab:orange"}
    for name, mask in (("line", ~by_station), ("station", by_station)):
        if not mask.any():
            continue
        # extend each run by one point so that the two colours join
        shown = mask | np.concatenate([[False], mask[:-1]]) | np.concatenate([mask[1:], [False]])
        ax.plot(
            x,
            np.where(shown, q, np.nan),
            color=colors[name],
            lw=3.0,
            alpha=0.8,
            label=f"capacity, {'open line' if name == 'line' else 'station'} binds",
            gid=f"capacity-{name}",
        )


def _mark_speeds(
    ax: Any, vc: float, qc: float, binds: str, opt: SpacingCapacity | None, max_speed: float
) -> None:
    """Mark the chosen line speed [km/h] with its capacity, and the open-line optimum."""
    ax.plot([vc], [qc], "o", color="tab:red", ms=7, zorder=4)
    ax.axvline(vc, color="tab:red", lw=0.8, ls=":")
    ax.text(
        0.02,
        0.97,
        f"● at the line speed {vc:.0f} km/h: {qc:.1f} trains/h\nlimited by {binds}",
        transform=ax.transAxes,
        va="top",
        fontsize=9,
        color="tab:red",
        bbox={"facecolor": "white", "edgecolor": "tab:red", "alpha": 0.9},
    )
    if opt is not None and opt.critical_speed <= max_speed:
        ax.plot([opt.critical_speed_kmh], [opt.capacity_per_hour], "s", color="grey", ms=5)
        ax.annotate(
            f"open-line optimum {opt.capacity_per_hour:.0f}/h at {opt.critical_speed_kmh:.0f} km/h",
            (opt.critical_speed_kmh, opt.capacity_per_hour),
            xytext=(6, 6),
            textcoords="offset points",
            fontsize=8,
            color="dimgrey",
        )


# Look-alike signature (duplicate check) of units.parse_quantity: unrelated keyword layout.
def plot_rail_capacity(
    line_speed: float,
    emergency_deceleration: float,
    train_length: float,
    *,
    max_speed: float | None = None,
    path: str | None = None,
    **options: Any,
) -> Any:
    """Rail line capacity [trains/h] over line speed [km/h] (seed §2.5.5) for one signalling
    system, from :func:`tractive.traffic.rail.rail_line_capacity` with the same arguments as
    ``tractive capacity rail`` — the plot shows the numbers the table prints.

    Drawn: the capacity of the line (``RailCapacity.trains_per_hour``) as a thick curve coloured
    by the constraint that binds (``gid`` ``"capacity-line"`` where the open line binds,
    ``"capacity-station"`` where the station does; NaN elsewhere; the speed grid includes
    ``line_speed``); with ``dwell_time`` > 0 also the open-line capacity 3600/h_line and the
    station capacity 3600/h_station as thin dashed curves. The chosen line speed is marked with
    its capacity and binding constraint (as in the title); the open-line optimum speed of the
    signalling is marked as well.
    ``options`` are the keyword options of ``rail_line_capacity`` (signalling, aspects,
    sighting_margin, system_delay, safety_margin, dwell_time, acceleration; the same defaults).
    ``max_speed`` [m/s] defaults to the larger of 2 × the open-line optimum and 1.2 ×
    ``line_speed``.
    """
    rail = {**RAIL_DEFAULTS, **options}  # the defaults of rail_line_capacity: one source
    signalling, aspects = rail["signalling"], rail["aspects"]
    sighting_margin, system_delay = rail["sighting_margin"], rail["system_delay"]
    dwell_time, acceleration = rail["dwell_time"], rail["acceleration"]
    chosen = rail_line_capacity(line_speed, emergency_deceleration, train_length, **rail)
    opt = open_line_optimum(emergency_deceleration, train_length, **rail)
    v = rail_speed_grid(
        line_speed, emergency_deceleration, train_length, max_speed=max_speed, **rail
    )
    if max_speed is None:
        max_speed = float(v[-1])
    tab = rail_capacity_curves(v, emergency_deceleration, train_length, **rail)
    x = tab["line_speed_kmh"].to_numpy()
    q = tab["trains_per_h"].to_numpy()
    station = dwell_time > 0
    system = (
        f"fixed block, {aspects} aspects"
        if signalling == "fixed-block"
        else f"moving block (CBTC), delay {system_delay:g} s"
    )
    fig, ax = plt.subplots(figsize=(9, 5.5))
    if station:  # without dwell the open-line curve is the capacity curve itself
        _draw_both_limits(ax, x, tab, dwell_time)
    _draw_binding_capacity(ax, x, q, tab["limited_by"].to_numpy() == "station")
    qc, vc = chosen.trains_per_hour, line_speed * 3.6
    binds = "station (dwell)" if chosen.limited_by == "station" else "open line"
    _mark_speeds(ax, vc, qc, binds, opt, max_speed)
    ax.set_xlabel("line speed vmax [km/h]")
    ax.set_ylabel("capacity Q [trains/h]")
    ax.set_title(
        f"Rail capacity, {system}: {qc:.1f} trains/h at {vc:.0f} km/h, limited by {binds}\n"
        f"aE = {emergency_deceleration:g} m/s², LT = {train_length:g} m"
        + (f", LE = {sighting_margin:g} m" if signalling == "fixed-block" else "")
        + (f", dwell {dwell_time:g} s, a = {acceleration:g} m/s²" if station else ", no dwell"),
        fontsize=10,
    )
    ax.set_xlim(0.0, max_speed * 3.6)
    ax.set_ylim(0.0, float(np.nanmax(tab["line_trains_per_h"])) * 1.15)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    return finish(fig, path)


def plot_modes(table: pd.DataFrame, path: str | None = None) -> Any:
    """Bar chart of the theoretical capacity of modes, in veh/h and passengers/h per direction
    (log scale; each bar labelled with its value)."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 5), sharey=True)
    y = np.arange(len(table))
    ax1.barh(y, table["capacity_veh_per_h"], color="tab:blue")
    ax1.set_xscale("log")
    ax1.set_xlabel("capacity [veh/h]")
    # the tick says what the figure includes: an open line, or with a station's dwell
    stations = table["stations"] if "stations" in table else ["none"] * len(table)
    ticks = [
        m if st == "none" else f"{m}\n(with {st})"
        for m, st in zip(table["mode"], stations, strict=True)
    ]
    ax1.set_yticks(y, ticks)
    ax1.invert_yaxis()
    ax2.barh(
        y - 0.2,
        table["capacity_full_pax_per_h"],
        height=0.4,
        color="tab:orange",
        label="full vehicles",
    )
    ax2.barh(
        y + 0.2,
        table["capacity_occupancy_pax_per_h"],
        height=0.4,
        color="tab:green",
        label="average occupancy",
    )
    ax2.set_xscale("log")
    ax2.set_xlabel("capacity [passengers/h per direction]")
    ax2.legend(fontsize=8, loc="lower right")
    # log scale: bar lengths are not proportional to the values, so each bar carries its value
    for ax, cols in (
        (ax1, ["capacity_veh_per_h"]),
        (ax2, ["capacity_full_pax_per_h", "capacity_occupancy_pax_per_h"]),
    ):
        for bars in ax.containers:
            ax.bar_label(bars, fmt="{:,.0f}", fontsize=7, padding=2)
        values = table[cols].to_numpy(dtype=float)
        values = values[np.isfinite(values) & (values > 0)]
        if values.size:  # bars start a full decade below the smallest value, labels fit right
            ax.set_xlim(10.0 ** np.floor(np.log10(values.min())), values.max() * 4.0)
        ax.grid(alpha=0.3, axis="x", which="both")
    fig.suptitle("Theoretical line capacity of transport modes (seed §2.5, §2.7): an open line "
                 "without stops unless a station dwell is named")  # fmt: skip
    return finish(fig, path)
