"""A FASTSim 3 vehicle YAML (NREL FASTSim 3.1, e.g. its resource 2012_Ford_Fusion.yaml) into a
:class:`~tractive.physics.vehicle.Vehicle`; the mapping of every key is in docs/importers.md.

FASTSim names each quantity's unit in its key (``pwr_out_max_watts``, ``mass_kilograms``); the
value goes to the Vehicle as text with that unit ("130500.0 W"), converted there with pint.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from tractive.errors import ParameterError
from tractive.io.importers.base import BATTERY_CHAIN, Builder, ImportReport
from tractive.io.importers.fastsim_hybrid import fs_hybrid
from tractive.io.importers.fastsim_read import (
    TEXT,
    fs_get,
    fs_table,
    is_none,
    read_fastsim,
    show_quantity,
    unread_keys,
)
from tractive.io.importers.powertrain import fs_electric, fs_engine, fs_number
from tractive.physics.engine import DEFAULT_MAPS

FASTSIM_POWERTRAINS = {
    "Conv": "conventional",
    "ConventionalVehicle": "conventional",
    "BEV": "battery-electric",
    "BatteryElectricVehicle": "battery-electric",
    "HEV": "hybrid",
    "HybridElectricVehicle": "hybrid",
    "PHEV": "plug-in hybrid",
    "PlugInHybridElectricVehicle": "plug-in hybrid",
}

FASTSIM_DRIVE = {"FWD": "front", "RWD": "rear", "AWD": "all", "4WD": "all"}

FASTSIM_ELEVATION = 180.0
"""m: FASTSim 3's default elevation (fastsim-core ``air_properties``)."""
FASTSIM_AIR_PRESSURE = 101.29e3 * ((15.04 - 0.00649 * FASTSIM_ELEVATION + 273.15) / 288.08) ** 5.256
"""Pa: the pressure of FASTSim's standard atmosphere at that elevation, p = 101.29 kPa ·
((15.04 − 0.00649·h + 273.15)/288.08)^5.256 (NASA Glenn's atmosphere model, as FASTSim cites)."""
FASTSIM_AIR_TEMPERATURE = 295.15
"""K: FASTSim 3's default air temperature, 22 °C (TE_AIR_DEFAULT)."""
FASTSIM_GAS_CONSTANT = 287.0
"""J/(kg·K): FASTSim 3's specific gas constant of air (GAS_CONSTANT)."""
FASTSIM_AIR_DENSITY = FASTSIM_AIR_PRESSURE / (FASTSIM_GAS_CONSTANT * FASTSIM_AIR_TEMPERATURE)
"""kg/m³: ρ = p/(R·T) = 1.172848, the density FASTSim 3.1 puts into its drag (a vehicle file
holds none, and the ``air_density`` 1.2 it records is not the one used: benchmarks/vs_fastsim.py
measures pwr_drag/(½·cd·A·v̄³) = 1.172848 on every moving step of UDDS and HWFET)."""


def _fs_powertrain(b: Builder, data: dict[str, Any]) -> None:
    """Energy carrier, maximum power, transmission efficiency; the rest goes to not_imported."""
    pt = fs_table(data, "pt_type", b.where)
    if len(pt) != 1 or next(iter(pt)) not in FASTSIM_POWERTRAINS:
        known = ", ".join(FASTSIM_POWERTRAINS)
        raise ParameterError("pt_type", f"expected one of {known} (got {list(pt)})", b.where)
    variant = next(iter(pt))
    body = pt[variant]
    kind = FASTSIM_POWERTRAINS[variant]
    body = body if isinstance(body, dict) else {}
    fc, em, res = body.get("fc"), body.get("em"), body.get("res")
    if kind == "battery-electric":
        b.set("energy_carrier", "electricity", f"pt_type.{variant}")
        b.set("energy_chain", BATTERY_CHAIN, f"pt_type.{variant} (energy stored on board)")
        power = fs_get(em, "pwr_out_max", b.where)
        b.set("max_power", power, f"pt_type.{variant}.em.pwr_out_max")
    else:
        fs = body.get("fs")
        if fs is not None and not isinstance(fs, dict):
            raise ParameterError(f"pt_type.{variant}.fs", f"expected a table (got {fs!r})",
                                 b.where)  # fmt: skip
        carrier = _fs_fuel(fs, f"pt_type.{variant}.fs.fuel_type", b.where)
        b.set("energy_carrier", carrier, f"pt_type.{variant}.fs.fuel_type (none: petrol)")
        power = fs_get(fc, "pwr_out_max", b.where)
        b.set("max_power", power, f"pt_type.{variant}.fc.pwr_out_max (engine)")
    if power is None:
        raise ParameterError("pwr_out_max", f"pt_type.{variant}: no maximum power", b.where)
    _fs_transmission(b, body.get("transmission"), variant)

    def get(table: Any, base: str) -> str | None:
        return fs_get(table, base, b.where)

    p = f"pt_type.{variant}"
    hybrid = False
    if kind == "battery-electric":
        if isinstance(em, dict) and isinstance(res, dict):
            fs_electric(b, em, res, p, get)
        else:
            b.not_imported.append(f"{p}: no em and res tables (electric powertrain not imported)")
    elif b.values["energy_carrier"] in ("petrol", "diesel"):
        if kind == "hybrid":
            hybrid = fs_hybrid(b, body, p, get, _fs_total_mass(data, b.where))
        if not hybrid:
            fs_engine(b, fc, body, p, get)
    _fs_not_imported(b, variant, kind, body, fc, em, res, hybrid)


FASTSIM_FUELS = {
    "gasoline": "petrol",
    "petrol": "petrol",
    "diesel": "diesel",
    "hydrogen": "hydrogen",
    "h2": "hydrogen",
}
"""``fs.fuel_type`` (any case) -> energy carrier; none given: petrol (FASTSim's fuel is
gasoline). Another fuel (CNG, E85, ...) is an error, as in the EPA importer: tractive has no
energy chain for it."""


def _fs_fuel(fs: Any, field: str, where: str) -> str:
    """The energy carrier of ``fs.fuel_type`` (:data:`FASTSIM_FUELS`; ``field`` names the key)."""
    fuel = (fs or {}).get("fuel_type")  # a table or None (checked)
    if is_none(fuel):
        return "petrol"
    carrier = FASTSIM_FUELS.get(str(fuel).strip().lower()) if isinstance(fuel, str) else None
    if carrier is None:
        known = ", ".join(FASTSIM_FUELS)
        raise ParameterError(field, f"unknown fuel {fuel!r}; expected one of {known}", where)
    return carrier


def _fs_transmission(b: Builder, tr: Any, variant: str) -> None:
    if tr is not None and not isinstance(tr, dict):
        raise ParameterError(f"pt_type.{variant}.transmission",
                             f"expected a table (got {tr!r})", b.where)  # fmt: skip
    eff = (tr or {}).get("eff_interp")
    if isinstance(eff, dict) and set(eff) == {"Constant"}:
        eff = eff["Constant"]
    src = f"pt_type.{variant}.transmission.eff_interp"
    if isinstance(eff, int | float) and not isinstance(eff, bool):
        b.set("transmission_efficiency", float(eff), src)
    elif isinstance(eff, dict | list):
        b.not_imported.append(f"{src}: an efficiency map (transmission_efficiency left default)")
    elif not is_none(eff):  # text or true/false where FASTSim has a number or a map
        raise ParameterError(src, f"expected a number or a map, got {eff!r}", b.where)


def _fs_power_rise(b: Builder, fc: dict[str, Any], lag: str, p: str) -> None:
    """A conventional car's engine power ramp as the power rise limit: FASTSim 3's engine output
    at most max(the step before's + Pmax·Δt/``pwr_ramp_lag``, ``pwr_out_max_init``), the
    initial power Pmax/10 when not given (FASTSim's FuelConverter.set_curr_pwr_out_max)."""
    from tractive.units import parse_quantity

    def si(text: str, unit: str, key: str) -> float:
        return float(parse_quantity(text, unit, f"{p}.fc.{key}", b.where))

    p_max = si(str(fs_get(fc, "pwr_out_max", b.where)), "W", "pwr_out_max")
    init = fs_get(fc, "pwr_out_max_init", b.where)
    p_init = si(init, "W", "pwr_out_max_init") if init is not None else 0.0
    if not p_init >= 0.0:
        raise ParameterError(
            f"{p}.fc.pwr_out_max_init", f"must be >= 0 W (0: Pmax/10; got {init})", b.where
        )
    if not p_max > 0.0:  # the Vehicle's max_power check, before the share divides by it
        raise ParameterError(f"{p}.fc.pwr_out_max", f"must be > 0 W (got {p_max:g} W)", b.where)
    if not 0.0 < si(lag, "s", "pwr_ramp_lag") <= 600.0:  # power_rise_time's range, by its key
        raise ParameterError(f"{p}.fc.pwr_ramp_lag", f"must be in (0, 600] s (got {lag})", b.where)
    b.set("power_rise_time", lag, f"{p}.fc.pwr_ramp_lag (engine power ramp)")
    floor = p_init / p_max if p_init > 0 else 0.1
    b.set("power_rise_floor", min(floor, 1.0),
          f"{p}.fc.pwr_out_max_init / pwr_out_max (none or 0: FASTSim's 1/10)")  # fmt: skip


STARTSTOP_NOT_IMPORTED = {
    "fc_min_time_on": "the engine's minimum on-time (tractive: off whenever the vehicle stands)",
    "time_delay_after_stop_until_fc_can_turn_off": (
        "the engine's delay before it stops (tractive: off from the first standing step)"
    ),
    "stopped_speed_threshold": "the speed below which the engine may stop (tractive: at rest)",
}
"""FASTSim 3.1's StartStop times that tractive's rule has not: each listed when > 0."""


def _fuel_storage_power(b: Builder, fs: Any, p: str) -> None:
    """FASTSim's fuel storage limits, ``fs.pwr_out_max`` and its ramp ``fs.pwr_ramp_lag``:
    tractive does not limit the fuel flow, so they are read with no effect where they cannot
    bind (the engine's fuel power at full output, Pmax/η(1) of its map, within pwr_out_max and
    reached within 1 s at pwr_out_max/pwr_ramp_lag: 1 MW and 1 s in FASTSim's resources), and
    listed as not imported otherwise."""
    from tractive.units import parse_quantity

    limit, lag = fs_get(fs, "pwr_out_max", b.where), fs_get(fs, "pwr_ramp_lag", b.where)
    if limit is None and lag is None:
        return
    engine = b.values.get("engine")
    carrier = b.values.get("energy_carrier", "")
    full = None
    if isinstance(engine, dict) and isinstance(engine.get("max_power"), str):
        points = engine.get("efficiency_map") or DEFAULT_MAPS.get(carrier)
        if points and points[-1][1] > 0.0:
            full = parse_quantity(engine["max_power"], "W", "fc.pwr_out_max") / points[-1][1]
    p_fs = parse_quantity(limit, "W", f"{p}.fs.pwr_out_max", b.where) if limit else np.inf
    t_fs = parse_quantity(lag, "s", f"{p}.fs.pwr_ramp_lag", b.where) if lag else 0.0
    if full is not None and full <= p_fs and t_fs * full / p_fs <= 1.0:  # full power within 1 s
        return
    shown = ", ".join(f"{k} = {v}" for k, v in (("pwr_out_max", limit), ("pwr_ramp_lag", lag)) if v)
    b.not_imported.append(
        f"{p}.fs: {shown}: the fuel storage's power limit (tractive does not limit the fuel "
        "flow; it may bind on this engine)"
    )


def _fs_not_imported(
    b: Builder, variant: str, kind: str, body: dict[str, Any], fc: Any, em: Any, res: Any,
    hybrid: bool = False,
) -> None:  # fmt: skip
    """One line for each part of the powertrain that the Vehicle cannot hold yet (``hybrid``:
    imported as tractive's parallel hybrid, whose control lines fs_hybrid wrote)."""
    p = f"pt_type.{variant}"
    if kind == "plug-in hybrid":
        b.not_imported.append(
            f"{p}: plug-in hybrid powertrain (imported as its engine alone: tractive's hybrid "
            "rules are charge-sustaining, a plug-in's charge-depleting use is not modelled)"
        )
    elif kind == "hybrid" and not hybrid:
        b.not_imported.append(
            f"{p}: hybrid powertrain (imported as its engine alone: the file "
            "lacks the motor's pwr_out_max or the battery's energy_capacity)"
        )
    if isinstance(fc, dict):
        if b.values["energy_carrier"] not in ("petrol", "diesel"):
            b.not_imported.append(f"{p}.fc: engine of fuel {b.values['energy_carrier']} "
                                  "(no engine model; constant energy chain)")  # fmt: skip
        lag = fs_get(fc, "pwr_ramp_lag", b.where)
        if kind == "conventional" and lag is not None and float(lag.partition(" ")[0]) != 0:
            _fs_power_rise(b, fc, lag, p)
        elif fs_get(fc, "pwr_out_max_init", b.where) or lag:
            b.not_imported.append(f"{p}.fc.pwr_out_max_init, pwr_ramp_lag: engine power ramp")
    fs = body.get("fs")
    cap = fs_get(fs, "energy_capacity", b.where)
    if cap:
        b.not_imported.append(f"{p}.fs.energy_capacity = {show_quantity(cap)}: fuel tank (range)")
    _fuel_storage_power(b, fs, p)
    if kind != "battery-electric" and not hybrid and isinstance(em, dict):
        b.not_imported.append(f"{p}.em: motor of the hybrid (not imported)")
    if kind != "battery-electric" and not hybrid and isinstance(res, dict):
        cap = fs_get(res, "energy_capacity", b.where)
        b.not_imported.append(f"{p}.res: battery of the hybrid ({show_quantity(cap)})")
    alt = fs_number(body, "alt_eff", f"{p}.alt_eff", b.where)
    if alt is not None and alt != 1.0:
        b.not_imported.append(f"{p}.alt_eff = {alt}: alternator efficiency of the auxiliaries")
    cntrl = body.get("pt_cntrl")
    if not hybrid and kind == "conventional" and isinstance(cntrl, dict) and "StartStop" in cntrl:
        rest = cntrl["StartStop"] if isinstance(cntrl["StartStop"], dict) else {}
        for key, what in STARTSTOP_NOT_IMPORTED.items():
            value = fs_get(rest, key, b.where)
            if value is not None and float(value.partition(" ")[0]) > 0.0:
                b.not_imported.append(f"{p}.pt_cntrl.StartStop.{key} = {value}: {what}")
        for key in ("temp_fc_forced_on", "temp_fc_allowed_off"):
            if fs_get(rest, key, b.where) is not None:
                b.not_imported.append(f"{p}.pt_cntrl.StartStop.{key}: engine temperature rule")
    elif not hybrid and (isinstance(cntrl, dict) or cntrl not in (None, "Normal")):
        b.not_imported.append(f"{p}.pt_cntrl: powertrain control (start-stop, hybrid rules)")
    if isinstance(fc, dict) and fc.get("thrml") not in (None, "None"):
        b.not_imported.append(f"{p}.fc.thrml: engine thermal model (warm-up; tractive: a warm "
                              "engine)")  # fmt: skip
    dfco = body.get("dfco_cntrl")
    if isinstance(dfco, dict) and dfco.get("dfco_enabled") and hybrid:
        b.not_imported.append(f"{p}.dfco_cntrl: deceleration fuel cut-off (a hybrid's rules "
                              "switch the engine)")  # fmt: skip


def _fs_chassis(b: Builder, data: dict[str, Any]) -> None:
    """Resistances, mass, rotating wheels and the adhesion inputs of the chassis."""
    ch = fs_table(data, "chassis", b.where)
    for name, key, dimensionless in (
        ("drag_coefficient", "drag_coef", True),
        ("frontal_area", "frontal_area", False),
        ("rolling_coefficient", "wheel_rr_coef", True),
    ):
        value = fs_get(ch, key, b.where, dimensionless)
        if value is None:
            raise ParameterError(key, "missing in chassis", b.where)
        b.set(name, value, f"chassis.{key}")
    b.set(
        "air_density", f"{FASTSIM_AIR_DENSITY!r} kg/m^3", "FASTSim 3 default air (not in the file)"
    )
    _fs_mass(b, data, ch)
    drive = ch.get("drive_type")
    if drive is not None:
        if not isinstance(drive, str) or drive not in FASTSIM_DRIVE:
            raise ParameterError(
                "drive_type", f"expected one of {', '.join(FASTSIM_DRIVE)}", b.where
            )
        b.pending("drive", FASTSIM_DRIVE[drive], "chassis.drive_type")
    for name, key, dimensionless, unit, hi in CHASSIS_ADHESION:
        value = fs_get(ch, key, b.where, dimensionless)
        if value is None:
            continue
        if key == "cg_height" and value.startswith("-"):
            value = value[1:]  # FASTSim 2 files: a negative CG height meant rear drive
        else:
            _check_range(value, key, unit, hi, b.where)
        b.pending(name, value, f"chassis.{key}")


CHASSIS_ADHESION = (
    ("driven_axle_load_share", "drive_axle_weight_frac", True, "", 1.0),
    ("centre_of_gravity_height", "cg_height", False, "m", 20.0),
    ("wheelbase", "wheel_base", False, "m", 500.0),
    ("adhesion_coefficient", "wheel_fric_coef", True, "", 2.0),
)
"""(Vehicle field, FASTSim chassis key, dimensionless, SI unit, upper bound): the adhesion
inputs, each in (0, upper bound] as the Vehicle's field (the CG height from 0). Only the CG
height's sign is dropped (FASTSim 2's negative height for rear drive); a negative axle share,
wheelbase or friction coefficient is an error naming the key."""


def _check_range(value: str, key: str, unit: str, hi: float, where: str) -> None:
    """``value`` ("number unit", FASTSim key ``key``) in (0, ``hi``] ``unit``, else an error
    naming the key and the range."""
    from tractive.units import parse_quantity

    x = parse_quantity(value, unit or "dimensionless", key, where)
    if not 0.0 < x <= hi:
        u = f" {unit}" if unit else ""
        raise ParameterError(f"chassis.{key}", f"must be in (0, {hi:g}]{u} (got {value})", where)


def _fs_total_mass(data: dict[str, Any], where: str) -> float | None:
    """kg: the vehicle's ``mass`` (else ``chassis.mass``), None when neither is given."""
    from tractive.units import parse_quantity

    mass = fs_get(data, "mass", where) or fs_get(data.get("chassis"), "mass", where)
    return None if mass is None else parse_quantity(mass, "kg", "mass", where)


def _fs_mass(b: Builder, data: dict[str, Any], ch: dict[str, Any]) -> None:
    """Mtot = the vehicle's ``mass`` (FASTSim's simulated mass, cargo included), split into
    ``cargo_mass`` = chassis.cargo_mass and ``empty_mass`` = the rest; λ from the wheels."""
    from tractive.units import parse_quantity

    mass = fs_get(data, "mass", b.where)
    src = "mass (the vehicle's total mass, cargo included)"
    if mass is None:
        mass, src = fs_get(ch, "mass", b.where), "chassis.mass"
    if mass is None:
        raise ParameterError(
            "mass",
            "the file gives no vehicle mass (mass_kilograms); FASTSim can derive it from the "
            "component masses, tractive does not: give the vehicle's mass_kilograms",
            b.where,
        )
    total = parse_quantity(mass, "kg", "mass", b.where)
    if not total > 0.0:  # before the cargo is checked against it
        raise ParameterError("mass", f"must be > 0 kg (got {total:g} kg)", b.where)
    _component_masses(data, b.where)
    cargo_text = fs_get(ch, "cargo_mass", b.where)
    cargo = parse_quantity(cargo_text, "kg", "cargo_mass", b.where) if cargo_text else 0.0
    if not 0 <= cargo < total:
        raise ParameterError("cargo_mass", f"must be in [0, mass = {total:g} kg)", b.where)
    b.set("empty_mass", f"{total - cargo!r} kg", f"{src} - chassis.cargo_mass")
    b.set("cargo_mass", f"{cargo!r} kg", "chassis.cargo_mass")
    _fs_wheels(b, ch, total)


COMPONENT_MASS_KEYS = ("mass", "glider_mass", "specific_pwr", "specific_energy")
"""The components' masses and their specific power or energy (chassis, fs, fc, em, res,
transmission): FASTSim derives the vehicle's mass from them when it has no ``mass``; tractive
needs the vehicle's mass, which holds them (read, with no further effect)."""


def _component_masses(data: dict[str, Any], where: str) -> None:
    """Marks :data:`COMPONENT_MASS_KEYS` of the chassis and of every powertrain component read
    (each a quantity of one unit variant, else the error of :func:`fs_get`)."""
    pt = data.get("pt_type")
    body = next(iter(pt.values()), None) if isinstance(pt, dict) and len(pt) == 1 else None
    tables = [data.get("chassis")]
    if isinstance(body, dict):
        tables += [body.get(k) for k in ("fs", "fc", "em", "res", "transmission")]
    for table in tables:
        for key in COMPONENT_MASS_KEYS:
            fs_get(table, key, where)


def _fs_wheels(b: Builder, ch: dict[str, Any], total: float) -> None:
    """λ = n·J/(r²·Mtot) of ``chassis.num_wheels`` (a whole number >= 1; 4.0 is 4),
    ``wheel_inertia`` and ``wheel_radius`` (kg·m², m, any unit of length or inertia); the
    Vehicle default, said in ``defaults``, without all three (listed when one or two are
    given)."""
    from tractive.units import parse_quantity

    inertia = fs_get(ch, "wheel_inertia", b.where)
    radius = fs_get(ch, "wheel_radius", b.where)
    wheels = ch.get("num_wheels")
    if is_none(wheels):
        wheels = None
    elif (
        isinstance(wheels, bool)
        or not isinstance(wheels, int | float)
        or not (wheels >= 1 and float(wheels).is_integer())
    ):
        raise ParameterError(
            "chassis.num_wheels", f"must be a whole number >= 1 (got {wheels!r})", b.where
        )
    given = {"num_wheels": wheels, "wheel_inertia": inertia, "wheel_radius": radius}
    if None in given.values():
        if any(v is not None for v in given.values()):
            have = ", ".join(k for k, v in given.items() if v is not None)
            lack = ", ".join(k for k, v in given.items() if v is None)
            b.not_imported.append(
                f"chassis.{have}: wheel inertia without {lack} (rotating_mass_factor: the "
                "Vehicle default)"
            )
        else:
            b.defaults.append(
                "rotating_mass_factor: no wheel inertia in the file (Vehicle default)"
            )
        return
    assert inertia is not None and radius is not None and wheels is not None
    j = parse_quantity(inertia, "kg*m^2", "wheel_inertia", b.where)
    r = parse_quantity(radius, "m", "wheel_radius", b.where)
    if r <= 0:
        raise ParameterError("wheel_radius", "must be > 0 m", b.where)
    b.set(
        "rotating_mass_factor",
        int(wheels) * j / (r * r * total),
        "chassis: num_wheels·wheel_inertia/(wheel_radius²·mass)",
    )


def import_fastsim(path_or_text: str | Path) -> ImportReport:
    """Read a FASTSim 3 vehicle (a YAML file, or its text) into a :class:`Vehicle`, with the
    mapping and the list of what was not imported (docs/importers.md)."""
    data, where = read_fastsim(path_or_text)
    try:
        return _import_fastsim(data, where)
    except (TypeError, AttributeError, ValueError, KeyError, IndexError, ZeroDivisionError) as exc:
        if isinstance(exc, ParameterError):
            raise
        # a part of the file of another type or shape than FASTSim 3 writes, not caught by a
        # check of its own: one line naming the file, not a traceback
        raise ParameterError(
            "file",
            f"not a FASTSim 3 vehicle tractive can read ({type(exc).__name__}: {exc})",
            where,
        ) from None


def _import_fastsim(data: dict[str, Any], where: str) -> ImportReport:
    """:func:`import_fastsim` of the parsed YAML ``data`` read from ``where``."""
    b = Builder(where)
    name = str(data.get("name") or "").strip() or Path(where).stem
    b.set("name", name, "name")
    words = [str(data[k]) for k in ("year", "make", "model", "trim") if not is_none(data.get(k))]
    label = " ".join(words) if len(words) > 1 else name
    doc = "" if is_none(data.get("doc")) else f"; {data['doc']}"
    b.set("description", f"FASTSim 3 vehicle {label}{doc}", "name, year, make, model, trim, doc")
    version = data.get("min_fastsim_version")
    b.set(
        "source",
        (
            "FASTSim 3 vehicle YAML text"
            if where == TEXT
            else f"FASTSim 3 vehicle file {Path(where).name}"
        )
        + (f" (min_fastsim_version {version})" if version else "")
        + "; imported by tractive (docs/importers.md)",
        "file name, min_fastsim_version",
    )
    b.set("category", "road", "FASTSim models road vehicles")
    _fs_powertrain(b, data)
    _fs_chassis(b, data)
    aux = fs_get(data, "pwr_aux_base", b.where)
    if aux is not None:
        b.set("auxiliary_power", aux, "pwr_aux_base")
    for key in ("cabin", "hvac"):
        if not is_none(data.get(key)):
            b.not_imported.append(f"{key}: thermal model (cabin, HVAC)")
    for path in unread_keys(data):
        b.not_imported.append(f"{path}: a key tractive does not read (not imported)")
    return b.report()
