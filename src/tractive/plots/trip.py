"""Plots of the chapter's figures (matplotlib, PNG). Plots take results, never recompute physics.

* :func:`plot_profile` — speed and way profile over time with the phases shaded (Fig. 2.4),
* :func:`plot_energy` — cumulative energies over time (Fig. 2.8),
* :func:`plot_force_diagram` — traction and resistance plus gravity over speed (Fig. 2.3),
* :func:`plot_losses` — where the powertrain's source energy goes (wall or fuel to wheel).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import matplotlib.pyplot as plt
import numpy as np

from tractive.physics.energy import LOSS_LABELS
from tractive.plots._style import MIN_SPEED_SPAN_KMH, distance_unit, finish

if TYPE_CHECKING:
    from tractive.drive.result import Trip
    from tractive.physics.forces import ForceDiagram

PHASE_COLORS = {
    "accelerate": "#8fd18f",
    "cruise": "#9ec9ff",
    "coast": "#ffe08a",
    "brake": "#ff9e9e",
    "dwell": "#d0d0d0",
}


def _shade_phases(ax: Any, t: np.ndarray, phase: np.ndarray) -> None:
    """Shade contiguous runs of one phase; row k's phase holds over (t[k-1], t[k]]."""
    if t.size < 2:
        return
    codes = phase[1:]
    starts = np.concatenate([[0], np.nonzero(codes[1:] != codes[:-1])[0] + 1])
    ends = np.append(starts[1:], codes.size)
    for a, b in zip(starts, ends, strict=True):
        name = str(codes[a])
        ax.axvspan(t[a], t[b], color=PHASE_COLORS.get(name, "white"), alpha=0.35, lw=0)


def plot_profile(trip: Trip, path: str | None = None) -> Any:
    """Speed profile v(t) [km/h] and way profile s(t) [m, or km above 3 km], phases shaded
    (seed Fig. 2.4)."""
    df = trip.to_pandas()
    t = df["time_s"].to_numpy()
    phase = df["phase"].astype(str).to_numpy()
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    _shade_phases(ax1, t, phase)
    ax1.plot(t, df["speed_kmh"], color="k", lw=1.4, label="speed v")
    if trip.kind == "route":
        ax1.step(
            t,
            df["speed_limit_mps"] * 3.6,
            where="post",
            color="tab:red",
            lw=0.9,
            ls="--",
            label="speed limit",
        )
    else:
        ax1.plot(
            t, df["target_speed_mps"] * 3.6, color="tab:blue", lw=0.8, ls="--", label="cycle trace"
        )
        bad = ~df["feasible"].to_numpy()
        if bad.any():
            ax1.plot(
                t[bad],
                df["speed_kmh"].to_numpy()[bad],
                "x",
                color="tab:red",
                ms=4,
                label="cannot follow",
            )
    ax1.set_ylabel("speed v [km/h]")
    title = trip.route.name if trip.route is not None else (trip.cycle.name if trip.cycle else "")
    ax1.set_title(f"Speed and way profile: {trip.vehicle.name} on {title}")
    handles, labels = ax1.get_legend_handles_labels()
    from matplotlib.patches import Patch

    present = [p for p in PHASE_COLORS if p in set(phase[1:])]
    handles += [Patch(color=PHASE_COLORS[p], alpha=0.5) for p in present]
    labels += present
    ax1.legend(handles, labels, loc="upper right", fontsize=8, ncol=4)  # two rows in the headroom
    top = float(np.nanmax(df["speed_kmh"].to_numpy())) if len(df) else 0.0
    if trip.kind == "route":
        limits = df["speed_limit_mps"].to_numpy() * 3.6
        top = max(top, float(np.nanmax(np.where(np.isfinite(limits), limits, np.nan))))
    elif len(df):  # the trace above what was reached: its peak under the legend otherwise
        top = max(top, float(np.nanmax(df["target_speed_mps"].to_numpy())) * 3.6)
    ax1.set_ylim(  # headroom for the legend above the curves; at least 5 km/h of span
        min(0.0, float(df["speed_kmh"].min())) - 1, max(top, MIN_SPEED_SPAN_KMH) * 1.35
    )
    ax1.grid(alpha=0.3)
    _shade_phases(ax2, t, phase)
    x = df["position_m"].to_numpy()
    extent = float(np.nanmax(np.abs(x))) if x.size else 0.0
    if trip.route is not None:
        extent = max(extent, trip.route.length)
    k, unit = distance_unit(extent)
    ax2.plot(t, x * k, color="k", lw=1.4)
    if trip.route is not None:
        for sp in trip.route.stop_positions:
            ax2.axhline(sp * k, color="grey", lw=0.5, ls=":")
    ax2.set_xlabel("time t [s]")
    ax2.set_ylabel(f"way s [{unit}]")
    ax2.grid(alpha=0.3)
    return finish(fig, path)


def plot_energy(trip: Trip, path: str | None = None) -> Any:
    """Cumulative energies over time in kWh (seed Fig. 2.8)."""
    df = trip.to_pandas()
    t = df["time_s"].to_numpy()
    k = 1.0 / 3.6e6
    fig, ax = plt.subplots(figsize=(10, 5))
    series = [
        ("traction_energy_j", "traction WT", "tab:green", "-"),
        ("friction_energy_j", "friction WR (rolling + air)", "tab:orange", "-"),
        ("brake_energy_j", "friction brake WB", "tab:red", "-"),
        ("electric_brake_energy_j", "electric brake", "tab:purple", "-"),
        ("regenerated_energy_j", "regenerated Wrec", "tab:purple", ":"),
        ("kinetic_energy_j", "kinetic WK", "tab:blue", "-"),
        ("potential_energy_j", "potential WP", "tab:brown", "-"),
        ("auxiliary_energy_j", "auxiliary Waux", "tab:gray", "--"),
    ]
    for col, label, color, ls in series:
        y = df[col].to_numpy() * k
        if np.any(np.abs(y) > 0):
            ax.plot(t, y, label=label, color=color, ls=ls, lw=1.4)
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("cumulative energy [kWh]")
    lg = trip.ledger
    ax.set_title(
        f"Energies of {trip.vehicle.name}: balance residual "
        f"{lg.balance_residual:.2e} J ({lg.relative_residual:.1e} of the largest term)"
    )
    ax.legend(loc="upper left", fontsize=8)
    ax.grid(alpha=0.3)
    return finish(fig, path)


def plot_losses(trip: Trip, path: str | None = None) -> Any:
    """Where the source energy of a vehicle with a powertrain model goes (wall for a battery
    car, fuel and battery for engine cars and hybrids): one bar per term of
    :meth:`~tractive.physics.energy.EnergyLedger.loss_breakdown` in kWh with its share; the
    terms add up to the source energy (the title gives both). Terms within 1e-9 of the source
    energy of 0 (kinetic and potential energy from rest to rest) are left out."""
    lg = trip.ledger
    source = lg.source_energy
    if not np.isfinite(source):
        from tractive.errors import ParameterError

        raise ParameterError("vehicle", f"{trip.vehicle.name} has no powertrain model (the "
                             "constant efficiency chain): no losses to break down")  # fmt: skip
    terms = [(LOSS_LABELS[k], v / 3.6e6) for k, v in lg.loss_terms()]
    fig, ax = plt.subplots(figsize=(9, 0.45 * len(terms) + 1.6))
    y = np.arange(len(terms))[::-1]
    values = np.array([v for _, v in terms])
    ax.barh(y, values, color=["tab:red" if v < 0 else "tab:blue" for v in values])
    ax.set_yticks(y, [name for name, _ in terms])
    for yi, v in zip(y, values, strict=True):
        ax.annotate(f"{v:.3g} kWh ({100.0 * v * 3.6e6 / source:.1f} %)", (max(v, 0.0), yi),
                    xytext=(4, 0), textcoords="offset points", va="center", fontsize=8)  # fmt: skip
    ax.axvline(0, color="k", lw=0.6)
    ax.set_xlim(min(0.0, float(values.min()) * 1.1), float(values.max()) * 1.35)
    ax.set_xlabel("energy [kWh]")
    total = float(values.sum()) * 3.6e6
    ax.set_title(
        f"Where the energy of {trip.vehicle.name} goes: {source / 3.6e6:.4g} kWh "
        f"(terms add up to it within {abs(total - source):.1e} J)",
        fontsize=10,
    )
    ax.grid(alpha=0.3, axis="x")
    return finish(fig, path)


def plot_force_diagram(diagram: ForceDiagram, path: str | None = None) -> Any:
    """FT(v) and FR(v) + Fgrav for several grades with the equilibrium speeds (seed Fig. 2.3)."""
    tab = diagram.table
    fig, ax = plt.subplots(figsize=(9, 5.5))
    first = tab[tab["grade_fraction"] == tab["grade_fraction"].iloc[0]]
    ax.plot(
        first["speed_kmh"],
        first["traction_force_n"] / 1000,
        color="k",
        lw=2,
        label=f"traction FT at {tab['grade_fraction'].iloc[0] * 100:g} %",
    )
    colors = plt.cm.viridis(np.linspace(0, 0.85, tab["grade_fraction"].nunique()))
    ft0 = first["traction_force_n"].to_numpy()
    for (grade, grp), c in zip(tab.groupby("grade_fraction", sort=True), colors, strict=True):
        ax.plot(
            grp["speed_kmh"],
            grp["total_resistance_n"] / 1000,
            color=c,
            lw=1.3,
            label=f"FR + Fgrav at {grade * 100:g} %",
        )
        ft = grp["traction_force_n"].to_numpy()
        lower = np.abs(ft - ft0) > 1e-3 * np.nanmax(ft0)  # adhesion falls with cos α
        if np.any(lower):  # drawn where it is below the first grade's (elsewhere it is that)
            shown = np.where(lower | np.roll(lower, 1) | np.roll(lower, -1), ft / 1000, np.nan)
            ax.plot(grp["speed_kmh"], shown, color=c, lw=1.3, ls="--",
                    label=f"traction FT at {grade * 100:g} % (adhesion-limited)")  # fmt: skip
    eq = diagram.equilibria
    vtop = float(tab["speed_kmh"].max())
    for row in eq.itertuples():
        v = float(row.equilibrium_speed_kmh)
        label = f"{row.grade_fraction * 100:g} %"
        if not row.feasible:
            ax.plot([], [], " ", label=f"{label}: cannot climb")
            continue
        if not np.isfinite(v) or v > vtop:
            ax.plot([], [], " ", label=f"{label}: v_max = {v:.1f} km/h (off the plot)")
            continue
        grp = tab[tab["grade_fraction"] == row.grade_fraction]
        f = float(np.interp(v, grp["speed_kmh"], grp["traction_force_n"])) / 1000
        ax.plot([v], [f], "o", color="tab:red")
        ax.annotate(
            f"{label}: {v:.1f} km/h", (v, f), textcoords="offset points", xytext=(6, 6), fontsize=8
        )
    ax.axvline(diagram.vehicle.line_speed * 3.6, color="grey", ls=":", lw=1, label="line speed VL")
    top = float(np.nanmax(first["traction_force_n"])) / 1000
    ax.set_ylim(0, top * 1.15)
    ax.set_xlabel("speed v [km/h]")
    ax.set_ylabel("force [kN]")
    ax.set_title(f"Force diagram: {diagram.vehicle.name}")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return finish(fig, path)
