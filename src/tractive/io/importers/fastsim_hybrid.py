"""A FASTSim 3 hybrid (``pt_type`` HEV / HybridElectricVehicle) as tractive's parallel hybrid
(``hybrid = "parallel"``, :mod:`tractive.physics.hybrid`): the engine (``fc``), the motor
(``em``, its map over output-power fraction kept as FASTSim's), the battery (``res``) and the
parts of FASTSim's control (``pt_cntrl``, RGWDB) that tractive's rules have a parameter for;
the mapping and what stays out are in docs/importers.md ("Hybrid"). The derivations follow the
hand-written ``hybrid-car`` preset (data/vehicles/hybrid-car.toml, made from FASTSim's 2016
Toyota Prius Two)."""

from __future__ import annotations

from typing import Any

import numpy as np

from tractive.io.importers.base import Builder
from tractive.io.importers.fastsim_read import mark_read
from tractive.io.importers.powertrain import (
    energy_capacity,
    fs_array,
    fs_battery,
    fs_drive,
    fs_engine,
    fs_number,
    soc_window,
)
from tractive.physics.hybrid import DEFAULT_SOC_TARGET
from tractive.physics.powertrain import Battery
from tractive.units import parse_quantity

HEV_BATTERY_REFERENCE_POWER = 20e3
"""W: the power at which the battery's internal resistance R gives the loss of FASTSim's
constant battery efficiency η (``res.eff_interp`` Constant): R = (1 − η)·Voc²/P at the SOC
target. The derivation of the hand-written ``hybrid-car`` preset (0.985 at 20 kW: 0.033 Ω at
210 V); FASTSim's loss is proportional to the power, R·I² to its square, so they agree at this
power only (below it tractive's battery loses less, above it more)."""

FASTSIM_AMBIENT_C = 22.0
"""°C: FASTSim 3.1's default ambient temperature of a cycle (its HVAC's set point), the
temperature at which a battery map over temperature is read."""

RGWDB_NOT_IMPORTED = {
    "speed_soc_disch_buffer": "discharge buffer (derating the battery's discharge near min_soc)",
    "speed_soc_regen_buffer": "regeneration buffer (derating the charge near max_soc)",
    "fc_min_time_on": "the engine's minimum on-time",
    "speed_fc_forced_on": "engine forced on above this speed",
    "frac_pwr_demand_fc_forced_on": "engine forced on above this share of the rated powers",
    "temp_fc_forced_on": "engine forced on below this engine temperature",
    "temp_fc_allowed_off": "engine allowed off above this engine temperature",
}
"""RGWDB fields tractive's rules have no parameter for (each listed when the file has it)."""


def _efficiency_at_reference_power(
    eff: dict[str, Any], capacity: str | None
) -> tuple[float, str] | None:
    """FASTSim's battery efficiency over C-rate (``CRate``) or over C-rate and temperature
    (``CRateTemperature``) at the discharge C-rate of :data:`HEV_BATTERY_REFERENCE_POWER`
    (P/capacity, 1/h; clamped to the grid, as FASTSim's ``extrapolate: Clamp``), at the grid's
    temperature nearest FASTSim's default ambient 22 °C; with the text saying so, or None."""
    kind, table = next(iter(eff.items()))
    try:
        data = table["data"]
        grid = [np.asarray(fs_array(g), dtype=float) for g in data["grid"]]
        values = np.asarray(fs_array(data["values"]), dtype=float).reshape([g.size for g in grid])
        joules = parse_quantity(capacity, "J", "energy_capacity") if capacity else None
    except (TypeError, KeyError, ValueError, IndexError):
        return None
    if joules is None or joules <= 0 or len(grid) != (2 if kind == "CRateTemperature" else 1):
        return None
    if not all(np.all(np.isfinite(a)) for a in (*grid, values)):
        return None  # a NaN temperature would pick a column at random
    c_rate = HEV_BATTERY_REFERENCE_POWER / (joules / 3600.0)
    column, where = values, ""
    if kind == "CRateTemperature":
        j = int(np.argmin(np.abs(grid[1] - FASTSIM_AMBIENT_C)))
        column, where = values[:, j], f", {grid[1][j]:g} °C (nearest {FASTSIM_AMBIENT_C:g} °C)"
    if np.any(np.diff(grid[0]) <= 0):
        return None
    c = min(max(c_rate, grid[0][0]), grid[0][-1])
    value = float(np.interp(c, grid[0], column))
    text = f"{kind} map, η = {value:.6g} at {c_rate:.4g} C (clamped to {c:g} C){where}"
    return value, text


def _window(soc: float, lo: float, hi: float) -> float:
    """FASTSim's SOC (of the whole energy capacity) as tractive's SOC of the usable window."""
    return (soc - lo) / (hi - lo)


def fs_hybrid(b: Builder, body: dict[str, Any], p: str, get: Any, total_mass: float | None) -> bool:
    """``hybrid = "parallel"`` with ``[engine]``, ``[electric_drive]`` and ``[battery]`` from
    FASTSim's ``fc``, ``em``, ``res`` and ``pt_cntrl`` of an HEV (``p`` names the powertrain in
    the messages, ``get`` reads a quantity with its unit, ``total_mass`` kg: the vehicle's, for
    the SOC buffer). The vehicle's ``max_power`` is the motor's (``em.pwr_out_max``), the
    engine's its own; the battery's SOC runs over FASTSim's window min_soc..max_soc. False (and
    nothing set) when the file lacks the motor's power or the battery's capacity."""
    fc, em, res = body.get("fc"), body.get("em"), body.get("res")
    if not (isinstance(fc, dict) and isinstance(em, dict) and isinstance(res, dict)):
        return False
    if get(em, "pwr_out_max") is None or get(res, "energy_capacity") is None:
        return False
    energy_capacity(res, p, get, b.where)  # > 0, before the SOC target divides by it
    b.set("hybrid", "parallel", f"{p} (engine and motor on one shaft, FASTSim's HEV)")
    b.mapping[:] = [m for m in b.mapping if m[0] != "max_power"]  # the engine's, set before
    b.set("max_power", get(em, "pwr_out_max"), f"{p}.em.pwr_out_max (the motor's)")
    engine = fs_engine(b, fc, body, p, get, hybrid=True)
    lo, hi = soc_window(res, p, b.where)
    cntrl = body.get("pt_cntrl")
    rgwdb = cntrl.get("RGWDB") if isinstance(cntrl, dict) else None
    rgwdb = rgwdb if isinstance(rgwdb, dict) else None
    target = _soc_target(b, rgwdb, res, get, total_mass, p)
    if target is not None:
        engine["soc_target"] = target
    else:
        b.defaults.append("engine.soc_target: the hybrid's default (tractive.physics.hybrid)")
    b.defaults.append(
        "engine.on_share, soc_time, launch_speed: the hybrid's defaults "
        "(tractive.physics.hybrid; FASTSim's rule has no such parameters)"
    )
    drive = fs_drive(b, em, p)
    battery = fs_battery(b, res, p, get)
    soc0 = fs_number(res.get("state"), "soc", f"{p}.res.state.soc", b.where)
    if soc0 is not None and lo <= soc0 <= hi:
        battery["initial_soc"] = _window(float(soc0), lo, hi)
        b.mapping.append(("battery.initial_soc", f"{battery['initial_soc']:.6g}",
                          f"{p}.res.state.soc = {soc0} in the window {lo}-{hi}"))  # fmt: skip
    eff = res.get("eff_interp")
    if isinstance(eff, dict) and set(eff) == {"Constant"}:
        eff = eff["Constant"]
    what = f"{p}.res.eff_interp = {eff}"
    if isinstance(eff, dict) and len(eff) == 1 and next(iter(eff)) in ("CRate", "CRateTemperature"):
        found = _efficiency_at_reference_power(eff, get(res, "energy_capacity"))
        if found is not None:
            eff, what = found[0], f"{p}.res.eff_interp: {found[1]}"
    if isinstance(eff, int | float) and 0.0 < eff < 1.0:
        voc = Battery(capacity=1.0).ocv(engine.get("soc_target", DEFAULT_SOC_TARGET))
        r = (1.0 - float(eff)) * voc**2 / HEV_BATTERY_REFERENCE_POWER
        battery["resistance"] = f"{r!r} ohm"
        b.mapping.append(
            (
                "battery.resistance",
                f"{r:.6g} ohm",
                f"{what}: R = (1 − η)·Voc²/P at the SOC target, "
                f"P = {HEV_BATTERY_REFERENCE_POWER:g} W (HEV_BATTERY_REFERENCE_POWER)",
            )
        )
    elif eff is not None:
        b.not_imported.append(f"{p}.res.eff_interp: battery efficiency map (tractive: internal "
                              "resistance, default)")  # fmt: skip
    b.set("engine", engine, f"{p}.fc: pwr_out_max, eff_interp_from_pwr_out; pt_cntrl")
    b.set("electric_drive", drive, f"{p}.em (map over output-power fraction; FASTSim's "
          "regeneration at η(0) and without fade)")  # fmt: skip
    b.set("battery", battery, f"{p}.res: energy_capacity·(max_soc − min_soc), pwr_out_max")
    _control_not_imported(b, cntrl, rgwdb, body, p)
    return True


def _soc_target(
    b: Builder, rgwdb: dict[str, Any] | None, res: dict[str, Any], get: Any,
    total_mass: float | None, p: str,
) -> float | None:  # fmt: skip
    """The SOC target of tractive's rule (of the usable window) from RGWDB's fc-on buffer at
    standstill: FASTSim forces the engine on below SOC = min_soc + coeff·½·m·v_buf²/E_usable
    (E_usable = energy_capacity·(max_soc − min_soc)), the highest SOC its rule sustains (the
    buffer falls with speed); None when the file lacks a part (the default is kept)."""
    if rgwdb is None or total_mass is None:
        return None
    speed, cap = get(rgwdb, "speed_soc_fc_on_buffer"), get(res, "energy_capacity")
    key = "speed_soc_fc_on_buffer_coeff"
    coeff = fs_number(rgwdb, key, f"{p}.pt_cntrl.RGWDB.{key}", b.where)
    coeff = 1.0 if coeff is None else coeff
    if speed is None or cap is None:
        return None
    lo, hi = soc_window(res, p, b.where)
    v = parse_quantity(speed, "m/s", "speed_soc_fc_on_buffer", b.where)
    usable = parse_quantity(cap, "J", "energy_capacity", b.where) * (hi - lo)
    soc = lo + float(coeff) * 0.5 * total_mass * v * v / usable
    target = _window(soc, lo, hi)
    src = (f"{p}.pt_cntrl.RGWDB: the fc-on buffer at standstill, min_soc + "
           f"speed_soc_fc_on_buffer_coeff·½·mass·speed_soc_fc_on_buffer²/usable energy = "
           f"{soc:.4g} (of the capacity), {target:.4g} of the window")  # fmt: skip
    if not 0.05 <= target <= 0.95:
        b.not_imported.append(f"{src}: outside tractive's soc_target range 0.05-0.95 (default)")
        return None
    b.mapping.append(("engine.soc_target", f"{target:.6g}", src))
    return target


def _control_not_imported(
    b: Builder, cntrl: Any, rgwdb: dict[str, Any] | None, body: dict[str, Any], p: str
) -> None:
    """One line for each part of FASTSim's control that tractive's rules do not have."""
    if rgwdb is None:
        if cntrl is not None:
            b.not_imported.append(f"{p}.pt_cntrl = {cntrl!r}: not RGWDB (tractive's rule)")
        return
    q = f"{p}.pt_cntrl.RGWDB"
    frac = rgwdb.get("frac_of_most_eff_pwr_to_run_fc")
    if isinstance(frac, int | float) and frac == 1.0:
        b.mapping.append(
            (
                "hybrid rule",
                "the engine runs at least at its best-efficiency power",
                f"{q}.frac_of_most_eff_pwr_to_run_fc = 1.0, tractive's rule",
            )
        )
    elif frac is not None:
        b.not_imported.append(f"{q}.frac_of_most_eff_pwr_to_run_fc = {frac}: tractive's engine "
                              "runs at least at its best-efficiency power (1.0)")  # fmt: skip
    for key, what in RGWDB_NOT_IMPORTED.items():
        names = [k for k, v in rgwdb.items() if (k == key or k.startswith(key + "_"))
                 and v is not None and v != "None"]  # fmt: skip
        if names:
            b.not_imported.append(f"{q}.{', '.join(names)}: {what}")
            mark_read(rgwdb, *names)
    aux = body.get("aux_cntrl")
    if aux not in (None, "AuxOnResPriority"):
        b.not_imported.append(f"{p}.aux_cntrl = {aux}: tractive's hybrid draws Paux from the "
                              "battery (FASTSim's AuxOnResPriority)")  # fmt: skip
