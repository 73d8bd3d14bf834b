"""Microsimulation plots: time–space diagram of the trajectories and detector time series."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import LineCollection

if TYPE_CHECKING:
    from tractive.microsim import SimResult


def _finish(fig: Any, path: str | None) -> Any:
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=120)
        plt.close(fig)
    return fig


def plot_time_space(
    result: SimResult, path: str | None = None, max_lines: int = 40, max_vehicles: int = 2000
) -> Any:
    """Time–space diagram: one line per vehicle coloured by speed [km/h]; red lights as red
    bars at their positions during red; stops as dotted lines (needs trajectories). When more
    than ``max_lines`` vehicles are on the line at the same time, or more than ``max_vehicles``
    in all, every k-th vehicle is drawn (k in the title) so that the lines stay apart."""
    tr = result.to_pandas("trajectories")
    sc = result.scenario
    fig, ax = plt.subplots(figsize=(11, 6))
    segments, speeds = [], []
    ids = tr["vehicle"].unique()
    at_once = int(tr.groupby("time_s").size().max()) if len(tr) else 0
    every = max(
        1,
        int(np.ceil(at_once / max(max_lines, 1))),
        int(np.ceil(ids.size / max(max_vehicles, 1))),
    )
    drawn_ids = set(ids[::every].tolist())
    length = sc.route.length
    for vid, g in tr.groupby("vehicle", sort=True):
        if vid not in drawn_ids:
            continue
        t = g["time_s"].to_numpy()
        x = g["position_m"].to_numpy()
        if sc.ring:
            x = x % length
        if t.size < 2:
            continue
        pts = np.column_stack([t, x])
        seg = np.stack([pts[:-1], pts[1:]], axis=1)
        if sc.ring:  # do not draw the jump at the end of a lap
            seg = seg[np.diff(x) > -0.5 * length]
        segments.append(seg)
        speeds.append(g["speed_mps"].to_numpy()[1:][: len(seg)] * 3.6)
    if segments:
        lc = LineCollection(list(np.concatenate(segments)), cmap="viridis", linewidths=0.8)
        lc.set_array(np.concatenate(speeds))
        ax.add_collection(lc)
        fig.colorbar(lc, ax=ax, label="speed [km/h]")
    for lt in sc.lights:
        cycle = lt.red + lt.green
        start = lt.offset - cycle * np.ceil(lt.offset / cycle)
        while start < sc.duration:
            ax.plot(
                [max(start, 0), min(start + lt.red, sc.duration)],
                [lt.position] * 2,
                color="red",
                lw=3,
                solid_capstyle="butt",
            )
            start += cycle
    if not sc.ring:
        for sp in sc.route.stop_positions:
            ax.axhline(sp, color="grey", lw=0.5, ls=":")
    ax.set_xlim(0, sc.duration)
    ax.set_ylim(0, length)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("position [m]" + (" (mod ring length)" if sc.ring else ""))
    drawn = ""
    if every > 1:
        suffix = {1: "st", 2: "nd", 3: "rd"}.get(every % 10 if every % 100 // 10 != 1 else 0, "th")
        drawn = f"; every {every}{suffix} drawn"
    ax.set_title(f"Time–space diagram: {sc.name} ({int(len(result.vehicles))} vehicles{drawn})")
    return _finish(fig, path)


def plot_detectors(result: SimResult, path: str | None = None) -> Any:
    """Flow [veh/h] and time-mean speed [km/h] at each point detector per interval."""
    det = result.detectors
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for pos, g in det.groupby("detector"):
        t = g["interval_start_s"].to_numpy() + 0.5 * result.scenario.interval
        ax1.step(t, g["flow_veh_h"], where="mid", label=f"detector at {pos:g} m")
        ax2.plot(t, g["time_mean_speed_kmh"], "o-", ms=3, label=f"detector at {pos:g} m")
    ax1.set_ylabel("flow [veh/h]")
    ax2.set_ylabel("time-mean speed [km/h]")
    ax2.set_xlabel("t [s]")
    ax1.set_title(
        f"Point detectors: {result.scenario.name} (interval {result.scenario.interval:g} s)"
    )
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
        if len(det):
            ax.legend(fontsize=8)
    return _finish(fig, path)
