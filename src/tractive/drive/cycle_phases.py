"""Results per phase of a test cycle (WLTC low/medium/high/extra-high, UDDS bags): time,
distance, traction and tank energy of each phase's time window, from the recorded trajectory.

The phases are those of the cycle (:attr:`DriveCycle.phases`, from
``tractive/data/cycles/phases.toml`` for the built-in cycles). Not the driving phases
accelerate/cruise/coast/brake/dwell of :meth:`Trip.phase_table` (seed §2.3.3).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from tractive.physics.energy import J_PER_KWH

if TYPE_CHECKING:
    from tractive.drive.result import Trip

COLUMNS = (
    "phase",
    "start_s",
    "end_s",
    "time_s",
    "distance_m",
    "mean_speed_kmh",
    "traction_energy_kwh",
    "motor_energy_kwh",
    "auxiliary_energy_kwh",
    "regenerated_energy_kwh",
    "tank_energy_kwh",
    "tank_energy_kwh_per_100km",
    "battery_energy_kwh",
)
"""Columns of :func:`cycle_phase_table`, ``<quantity>_<unit>``."""


def cycle_phase_table(trip: Trip) -> pd.DataFrame:
    """Per phase of the trip's cycle (rows in the cycle's order): ``start_s``, ``end_s``, the
    ``time_s`` and ``distance_m`` driven, ``mean_speed_kmh``, the traction WT, motor WM,
    auxiliary Waux and regenerated Wrec energies and the tank energy WV = WM/(ηM·ηSV) +
    Waux/ηSV − Wrec (seed §2.4.4) in kWh, and WV per 100 km (kWh/100 km), and with a battery
    model the energy out of its terminals in the phase, ``battery_energy_kwh`` (negative: the
    phase charged it; NaN without a battery model). A hybrid's phases are not charge-balanced:
    its WV is the phase's fuel, and the battery column says how much of the phase's energy the
    battery gave or took (WLTC: the low phase takes a quarter of its energy from a charge the
    medium phase puts back), as UN GTR No. 15 (Annex 8) records the REESS energy change per
    phase; only the cycle's total is charge-balanced (found by an audit: the table looked like
    per-phase consumption).

    Each time step belongs to the phase that holds its midpoint, so the phases add up to the
    trip's totals (the ledger and :attr:`Trip.tank_energy`; with an engine, hybrids too, the fuel
    energy).
    Empty (with these columns) for a route trip or a cycle without phases."""
    phases = trip.cycle.phases if trip.kind == "cycle" and trip.cycle is not None else ()
    if not phases:
        return pd.DataFrame(
            {c: pd.Series(dtype=object if c == "phase" else float) for c in COLUMNS}
        )
    step = {k: v[1:] for k, v in trip.step_works().items()}
    t = trip.trajectory["t"]
    mid = 0.5 * (t[1:] + t[:-1])
    inner = np.array([p.end for p in phases[:-1]])
    which = np.searchsorted(inner, mid, side="right")  # steps past the last bound: last phase
    n = len(phases)
    sums = {k: np.bincount(which, weights=v, minlength=n) for k, v in step.items()}
    if trip.engine:  # the engine model's fuel (LHV; hybrids too)
        tank = sums["fuel"]
    elif trip.electric:  # the battery model's energy out of the terminals
        tank = sums["battery"]
    else:
        tank = trip.chain.tank_energy(sums["motor"], sums["aux"], sums["regen"])
    km = sums["distance"] / 1000.0
    with np.errstate(divide="ignore", invalid="ignore"):
        per_100km = np.where(km > 0, tank / J_PER_KWH / km * 100.0, np.nan)
        mean_kmh = np.where(sums["time"] > 0, sums["distance"] / sums["time"] * 3.6, 0.0)
    return pd.DataFrame(
        {
            "phase": [p.name for p in phases],
            "start_s": [p.start for p in phases],
            "end_s": [p.end for p in phases],
            "time_s": sums["time"],
            "distance_m": sums["distance"],
            "mean_speed_kmh": mean_kmh,
            "traction_energy_kwh": sums["traction"] / J_PER_KWH,
            "motor_energy_kwh": sums["motor"] / J_PER_KWH,
            "auxiliary_energy_kwh": sums["aux"] / J_PER_KWH,
            "regenerated_energy_kwh": sums["regen"] / J_PER_KWH,
            "tank_energy_kwh": tank / J_PER_KWH,
            "tank_energy_kwh_per_100km": per_100km,
            "battery_energy_kwh": sums["battery"] / J_PER_KWH if trip.electric else np.nan,
        }
    )
