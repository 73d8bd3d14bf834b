"""The powertrain tables of imported vehicles (docs/importers.md): FASTSim 3's fuel converter
(``fc``) as ``[engine]`` (:class:`~tractive.physics.engine.Engine`), its motor (``em``) and
battery (``res``) as ``[electric_drive]`` and ``[battery]``
(:mod:`tractive.physics.powertrain`), and the default powertrain of an EPA test car row, which
gives only its rated power and fuel (:func:`default_powertrain`, also the builder of the EPA
battery-electric validation, tests/test_validation_epa_bev.py).

What a file gives and these models cannot hold goes to ``not_imported``, one line each.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np

from tractive.errors import ParameterError, did_you_mean
from tractive.io.importers.base import Builder
from tractive.io.importers.fastsim_read import mark_read
from tractive.physics.engine import DEFAULT_MAPS, NMAP
from tractive.physics.motor_map import NMV

WHEEL_INERTIA = 0.815
"""kg·m² per wheel: FASTSim's default ``wheel_inertia_kg_m2`` (FASTSim 2 vehicle defaults; also
the 2020 Chevrolet Bolt EV of FASTSim 3.1's resources)."""
WHEEL_RADIUS = 0.336
"""m: FASTSim's default ``wheel_radius_m`` (FASTSim 2 vehicle defaults)."""
WHEELS = 4
"""Wheels of a passenger car."""

BEV_DEFAULTS: dict[str, Any] = {
    "transmission_efficiency": 0.98,  # FASTSim BEV default trans_eff (single-speed reduction)
    "auxiliary_power": "250 W",  # FASTSim BEV default aux_kw 0.25 (EPA test: climate off)
    # tractive.physics.powertrain defaults (FASTSim-derived loss shares) without the iron loss:
    # the row's road load is a coast-down of the whole car (drive unit connected, no torque), so
    # the drive's speed-dependent spin losses are in A, B, C already (COASTDOWN_IRON_LOSS)
    "electric_drive": {"iron_loss": 0.0},
    "battery": {"capacity": "75 kWh"},  # usable capacity of the class (ID.4 77, Ioniq 5 77.4)
    # the motor's power rise limit: FASTSim 2's mc_sec_to_peak_pwr (default 4 s), from the
    # power of the step before, no floor (FASTSim 3 has no motor limit); docs/validation.md
    "power_rise_time": "4 s",
}
"""Defaults of a battery-electric test car (EPA row), with their sources."""
COASTDOWN_IRON_LOSS = (
    "iron_loss 0: the EPA target coefficients A, B, C come from a coast-down of the car on the "
    "road (40 CFR 1066.301-310, SAE J2263) with the drive unit turning at zero torque, so the "
    "drive's speed-proportional no-load loss (magnet iron loss, bearings, seals) is part of the "
    "road load; counting it again while the drive exerts a force would count it twice"
)
"""Why an EPA battery car's drive has no iron loss (docs/importers.md, docs/validation.md)."""
ENGINE_DEFAULTS: dict[str, Any] = {
    "transmission_efficiency": 0.92,  # FASTSim's EPA vehicle import, conventional car: trans_eff
    "auxiliary_power": "700 W",  # the same: aux_kw 0.7
    # the engine's power rise limit as FASTSim 3.1's fuel converter: pwr_ramp_lag 6 s (FASTSim's
    # default fc_sec_to_peak_pwr), from pwr_out_max_init = Pmax/6 (its resource vehicles)
    "power_rise_time": "6 s",
    "power_rise_floor": 1.0 / 6.0,
}
"""Defaults of a conventional test car (EPA row) besides its ``[engine]``: those of FASTSim's own
importer of EPA data for a conventional car (``fastsim-core/src/vehicle_import.rs``, CONV:
``trans_eff`` 0.92, ``aux_kw`` 0.7, and the SI map of :data:`tractive.physics.engine.DEFAULT_MAPS`),
the defaults the 0-60 validation also gives engine cars."""


def wheel_inertia_factor(total_mass: float) -> float:
    """λ = n·J/(r²·Mtot) of FASTSim's default wheels (:data:`WHEEL_INERTIA`, :data:`WHEEL_RADIUS`,
    4 wheels) for a vehicle of ``total_mass`` kg (FASTSim's wheel-inertia power, see
    docs/importers.md). A mass that is not > 0 kg is a ParameterError naming ``empty_mass``
    (the mass it divides by), not a ZeroDivisionError."""
    if not total_mass > 0.0:  # also NaN
        raise ParameterError("empty_mass", f"must be > 0 kg (got {total_mass:g} kg)")
    return WHEELS * WHEEL_INERTIA / (WHEEL_RADIUS**2 * total_mass)


def default_powertrain(b: Builder, carrier: str, power: str, total_mass: float, src: str) -> None:
    """The powertrain of a vehicle known by its energy carrier, rated power ``power`` (text with
    unit) and total mass (kg) only (an EPA test car row, column names in ``src``): a battery car
    gets :data:`BEV_DEFAULTS`, a petrol or diesel car an ``[engine]`` of that power with
    FASTSim's default map of its fuel (:data:`tractive.physics.engine.DEFAULT_MAPS`) and
    :data:`ENGINE_DEFAULTS`; both FASTSim's default wheels (:func:`wheel_inertia_factor`)."""
    b.set("max_power", power, f"{src} (mechanical hp)")
    b.set("rotating_mass_factor", wheel_inertia_factor(total_mass),
          "FASTSim's default wheels: 4·0.815 kg·m²/(0.336 m)²/Mtot")  # fmt: skip
    if carrier == "electricity":
        defaults = BEV_DEFAULTS
    elif carrier in DEFAULT_MAPS:
        b.set("engine", {"max_power": power}, f"{src}; FASTSim's default {carrier} engine map")
        defaults = ENGINE_DEFAULTS
    else:
        b.not_imported.append(f"{carrier} powertrain: no default model (constant energy chain)")
        return
    for name, value in defaults.items():
        why = COASTDOWN_IRON_LOSS if name == "electric_drive" else "default of the vehicle kind"
        b.set(name, value, f"{why} (docs/importers.md)")


# ---- FASTSim 3 --------------------------------------------------------------------------------
STEP_STRATEGIES = ("LeftNearest", "RightNearest", "Nearest")
"""FASTSim's (ninterp's) step interpolations of a 1-D map, held as a staircase of linear pieces
(:func:`staircase`); ``Linear`` is tractive's own."""
STEP_NAMES = {"Lower": "LeftNearest", "Upper": "RightNearest", "Nearest": "Nearest"}
"""The step strategies as FASTSim's ``to_yaml()`` writes them (``strategy: {Step: Lower}``)."""
STEP_WIDTH = 1e-9
"""Width of a staircase's riser, in units of the map's axis (a power fraction): the value
changes over 1e-9 of the rated power, where FASTSim's step changes at the grid point."""


def fs_array(table: Any) -> Any:
    """The numbers of a FASTSim array: ``{v, dim, data}`` as in its resource files, or the plain
    list that FASTSim's own ``to_yaml()`` writes. A ``dim`` that does not count the ``data``
    (FASTSim's ndarray refuses it) is a ValueError, as any other unreadable array."""
    if not isinstance(table, dict):
        return table
    data, dim = table["data"], table.get("dim")
    mark_read(table, "v")  # the array format's version
    if dim is not None and (not isinstance(dim, list) or int(np.prod(dim)) != len(data)):
        raise ValueError(f"dim {dim!r} does not count the {len(data)} numbers of data")
    return data


def interp_1d(
    interp: Any, field: str = "interpolator", where: str = ""
) -> tuple[list[float], list[float], str] | None:
    """(grid, values, strategy) of a 1-D FASTSim Interpolator (``data.grid[0]``,
    ``data.values``, ``strategy``: each array as ``{v, dim, data}`` in FASTSim's resource files
    or a plain list as ``to_yaml()`` writes it; or ``x``/``f_x``), a constant (``{Constant: c}``
    or a number: grid [0, 1]), or None. The strategy is ``Linear`` unless the file says
    otherwise (:data:`STEP_STRATEGIES`). A NaN or infinite number, or a grid that does not
    increase (FASTSim's interpolator refuses an unsorted grid) is a ParameterError naming
    ``field`` (the key in the file) at ``where``."""
    if isinstance(interp, dict) and set(interp) == {"Constant"}:
        interp = interp["Constant"]
    if isinstance(interp, int | float) and not isinstance(interp, bool):
        return [0.0, 1.0], [float(interp)] * 2, "Linear"
    try:
        if "data" in interp:
            grid, values = interp["data"]["grid"], fs_array(interp["data"]["values"])
            if len(grid) != 1:
                return None
            x = fs_array(grid[0])
        else:
            x, values = interp["x"], interp["f_x"]
        out = [float(a) for a in x], [float(a) for a in values]
    except (TypeError, KeyError, ValueError, IndexError):
        return None
    strategy = interp.get("strategy") or "Linear"
    # beyond the grid tractive holds the end values (FASTSim's Clamp); the maps it reads span
    # every fraction the kernel asks (a power fraction in [0, 1]), so no other rule is reached
    mark_read(interp, "extrapolate")
    if isinstance(strategy, dict) and set(strategy) == {"Step"}:
        # to_yaml()'s spelling of the step strategies (FASTSim 3.1 reads a resource's
        # LeftNearest map back as ``Step: Lower``)
        strategy = STEP_NAMES.get(str(strategy["Step"]), str(strategy))
    if not len(out[0]) == len(out[1]) >= 2:
        return None
    if not np.all(np.isfinite(out[0] + out[1])):
        raise ParameterError(field, "grid and values must be finite numbers (got nan or inf)",
                             where)  # fmt: skip
    if any(b <= a for a, b in itertools.pairwise(out[0])):
        raise ParameterError(field, f"the grid must increase (got {out[0]})", where)
    return (*out, str(strategy))


def staircase(x: list[float], y: list[float], strategy: str) -> tuple[list[float], list[float]]:
    """The points of a linear map equal to FASTSim's step interpolation ``strategy`` of (x, y)
    (:data:`STEP_STRATEGIES`) except on risers :data:`STEP_WIDTH` wide: ``LeftNearest`` holds
    each value up to the next grid point, ``RightNearest`` from the previous one, ``Nearest``
    up to the midpoints; ``Linear`` returns (x, y) as they are."""
    if strategy == "Linear":
        return list(x), list(y)
    xs, ys = [x[0]], [y[0]]
    for i in range(1, len(x)):
        if strategy == "LeftNearest":
            xs += [x[i] - STEP_WIDTH, x[i]]
            ys += [y[i - 1], y[i]]
        elif strategy == "RightNearest":
            xs += [x[i - 1] + STEP_WIDTH, x[i]]
            ys += [y[i], y[i]]
        else:
            mid = 0.5 * (x[i - 1] + x[i])
            xs += [mid, mid + STEP_WIDTH, x[i]]
            ys += [y[i - 1], y[i], y[i]]
    return xs, ys


def linear_map(
    b: Builder, found: tuple[list[float], list[float], str], n_max: int, where: str
) -> tuple[list[float], list[float]] | None:
    """(x, y) of an imported map as tractive holds it (linear between points): FASTSim's step
    interpolation as a staircase (:func:`staircase`) when it fits into ``n_max`` points, else
    its grid read as linear and listed (``where``: the map's key); None, and listed, for a
    strategy tractive does not know."""
    x, y, strategy = found
    if strategy != "Linear" and strategy not in STEP_STRATEGIES:
        b.not_imported.append(f"{where}: interpolation strategy {strategy!r} (map not imported)")
        return None
    xs, ys = staircase(x, y, strategy)
    if len(xs) <= n_max:
        return xs, ys
    b.not_imported.append(
        f"{where}: strategy {strategy} (a step map) needs {len(xs)} points as a staircase, "
        f"more than the {n_max} tractive holds: its {len(x)} points read as linear"
    )
    return x, y


def fs_engine(
    b: Builder, fc: Any, body: dict[str, Any], p: str, get: Any, hybrid: bool = False
) -> dict[str, Any]:
    """``[engine]`` from FASTSim's fuel converter: ``pwr_out_max``, ``eff_interp_from_pwr_out``
    (efficiency over output-power fraction, as tractive's map), ``pwr_idle_fuel``, and
    ``stop_start`` when the file has it; ``get`` reads a quantity with its unit. Set on the
    vehicle, and returned; a ``hybrid``'s is returned only (its rules switch the engine and
    burn fuel from the map alone: an idle fuel power > 0 and stop-start are listed as not
    imported)."""
    if not isinstance(fc, dict):
        return {}
    engine: dict[str, Any] = {"max_power": get(fc, "pwr_out_max")}
    where = f"{p}.fc.eff_interp_from_pwr_out"
    found = interp_1d(fc.get("eff_interp_from_pwr_out"), where, b.where)
    held = None if found is None else linear_map(b, found, NMAP, where)
    if held is not None:
        x, eff = held
        ok = len(x) <= NMAP and x[0] == 0.0 and x[-1] == 1.0
        # η may be 0 at zero power (no output, e.g. FASTSim's 2026 Pacifica), nowhere else
        ok = ok and 0 <= eff[0] <= 1 and all(0 < e <= 1 for e in eff[1:])
        if ok and all(b_ > a for a, b_ in itertools.pairwise(x)):
            engine["efficiency_map"] = [[a, e] for a, e in zip(x, eff, strict=True)]
        else:
            b.not_imported.append(
                f"{where}: a map tractive cannot hold (needs 2-{NMAP} increasing power "
                "fractions from 0 to 1, efficiencies in (0, 1], 0 allowed at zero power); the "
                "default map of the fuel is used"
            )
    elif found is None and fc.get("eff_interp_from_pwr_out") is not None:
        b.not_imported.append(f"{where}: not a 1-D map (default map)")
    idle = get(fc, "pwr_idle_fuel")
    if idle is not None and hybrid and float(idle.partition(" ")[0]) > 0.0:
        b.not_imported.append(f"{p}.fc.pwr_idle_fuel = {idle}: a hybrid's engine burns the "
                              "map's fuel only (tractive.physics.hybrid)")  # fmt: skip
    elif idle is not None:
        engine["idle_fuel_power"] = idle
    for table in (fc, body):
        if isinstance(table.get("stop_start"), bool):
            if hybrid:  # the hybrid's rules stop and start the engine themselves
                b.not_imported.append(f"{p}: stop_start (the hybrid's rules switch the engine)")
            else:
                engine["stop_start"] = table["stop_start"]
    cntrl = body.get("pt_cntrl")
    if isinstance(cntrl, dict) and "StartStop" in cntrl:
        if not isinstance(cntrl["StartStop"], dict):
            got = cntrl["StartStop"]
            raise ParameterError(f"{p}.pt_cntrl.StartStop", f"expected a table (got {got!r})",
                                 b.where)  # fmt: skip
        if not hybrid:  # FASTSim's conventional StartStop: the engine off while it stands
            engine["stop_start"] = True
    dfco = body.get("dfco_cntrl")
    if dfco is not None and not isinstance(dfco, dict):
        raise ParameterError(f"{p}.dfco_cntrl", f"expected a table (got {dfco!r})", b.where)
    if isinstance(dfco, dict):
        _check_dfco_keys(dfco, f"{p}.dfco_cntrl", b.where)
    if isinstance(dfco, dict) and not isinstance(dfco.get("dfco_enabled", False), bool):
        got = dfco["dfco_enabled"]
        raise ParameterError(f"{p}.dfco_cntrl.dfco_enabled",
                             f"expected true or false (got {got!r})", b.where)  # fmt: skip
    if not hybrid and isinstance(dfco, dict) and dfco.get("dfco_enabled") is True:
        # FASTSim's DfcoControls: no fuel without traction at >= its speed and deceleration
        engine["fuel_cut_off"] = True
        speed = get(dfco, "minimum_dfco_speed")
        if speed is not None:
            engine["fuel_cut_off_speed"] = speed
        decel = get(dfco, "minimum_dfco_deceleration")
        if decel is not None:
            number, _, unit = decel.partition(" ")
            if float(number) > 0.0:  # FASTSim refuses it too (DfcoControls::init)
                raise ParameterError(
                    f"{p}.dfco_cntrl.minimum_dfco_deceleration",
                    f"must be <= 0 (a deceleration; got {decel})",
                    b.where,
                )
            engine["fuel_cut_off_deceleration"] = f"{abs(float(number))!r} {unit}".strip()
    if not hybrid:
        parts = [("stop_start", ", pt_cntrl StartStop"), ("fuel_cut_off", ", dfco_cntrl")]
        b.set("engine", engine, f"{p}.fc: pwr_out_max, eff_interp_from_pwr_out, pwr_idle_fuel"
              + "".join(t for k, t in parts if engine.get(k)))  # fmt: skip
    return engine


DFCO_KEYS = ("dfco_enabled", "minimum_dfco_speed_meters_per_second",
             "minimum_dfco_deceleration_meters_per_second_squared",
             "stopped_speed_threshold_meters_per_second", "save_interval", "state",
             "history")  # fmt: skip
"""The keys of FASTSim 3.1's ``DfcoControls`` as its resources write them (the 2012 Ford
Fusion's and the 2026 Pacifica's); the stopped-speed threshold is not used by tractive's rule."""


def _check_dfco_keys(dfco: dict[Any, Any], field: str, where: str) -> None:
    """A key of ``dfco_cntrl`` FASTSim does not have (a misspelt speed would leave its default
    in force without a word) is an error naming it; the others are marked read (without
    ``dfco_enabled`` they have no effect)."""
    for key in dfco:
        if key not in DFCO_KEYS:
            raise ParameterError(f"{field}.{key}",
                                 f"unknown key; {did_you_mean(str(key), DFCO_KEYS)}",
                                 where)  # fmt: skip
    mark_read(dfco, *DFCO_KEYS)


def fit_motor_losses(x: Any, eff: Any) -> tuple[float, float, float]:
    """(s_cu, s_c, rms) of the loss model at the base speed, η(x) = x/(x + s_cu·x² + s_c), fitted
    by least squares on the efficiency to a motor map η over output-power fraction x (points
    with x > 0; s_c = s_fe + s_0 the constant share); rms: the fit's error in efficiency."""
    from scipy.optimize import least_squares

    xa, ea = np.asarray(x, dtype=float), np.asarray(eff, dtype=float)
    keep = np.isfinite(xa) & (xa > 0) & (ea > 0) & (ea < 1)  # inf would reach LAPACK
    xa, ea = xa[keep], ea[keep]
    if xa.size < 2:
        raise ValueError("needs two points with 0 < x and 0 < efficiency < 1")
    loss = xa * (1.0 / ea - 1.0)  # linear start: loss share = s_cu·x² + s_c
    start = np.linalg.lstsq(np.stack([xa * xa, np.ones_like(xa)], axis=1), loss, rcond=None)[0]
    start = np.clip(start, 1e-6, 0.49)

    def resid(s: np.ndarray) -> np.ndarray:
        return xa / (xa + s[0] * xa * xa + s[1]) - ea

    fit = least_squares(resid, start, bounds=([0.0, 0.0], [0.5, 0.5]))
    rms = float(np.sqrt(np.mean(resid(fit.x) ** 2)))
    return float(fit.x[0]), float(fit.x[1]), rms


def fastsim_motor_map(x: Any, eff: Any) -> dict[str, Any] | None:
    """``electric_drive.map`` of FASTSim 3.1's motor efficiency over output-power fraction
    (``em.eff_interp_achieved``), as FASTSim evaluates it: η at max(P/Pmax, 0) for a grid over
    [0, 1], so that regeneration (P < 0) runs at η(0) (read off FASTSim 3.1's history on the
    2022 Renault Zoe: em.eff = 0.84 = η(0) on every regenerating step), kept as a constant
    ``generating`` curve; a grid over [−1, 1] symmetric about 0: motoring from its positive
    half, generating from its negative half mirrored. None for a map tractive cannot hold (more
    than NMV points, another axis, efficiencies outside (0, 1])."""
    xa, ea = np.asarray(x, dtype=float), np.asarray(eff, dtype=float)
    if not (np.all(ea > 0) and np.all(ea <= 1)) or np.any(np.diff(xa) <= 0):
        return None
    if xa[0] == 0.0 and xa[-1] == 1.0:
        gen = np.full(xa.size, ea[0])
    elif xa[0] == -1.0 and xa[-1] == 1.0 and np.allclose(xa, -xa[::-1], rtol=0, atol=1e-12):
        half = xa.size // 2
        if xa.size % 2 == 0 or xa[half] != 0.0:
            return None
        xa, gen, ea = xa[half:], ea[half::-1], ea[half:]
    else:
        return None
    if xa.size > NMV:
        return None
    return {"power_fraction": xa.tolist(), "efficiency": ea.tolist(), "generating": gen.tolist()}


def fs_drive(b: Builder, em: dict[str, Any], p: str) -> dict[str, Any]:
    """``[electric_drive]`` of FASTSim's motor (battery-electric and hybrid): its map as it is
    (:func:`fastsim_motor_map`; else fitted by the loss model, :func:`fit_motor_losses`; else
    the default loss shares, listed), FASTSim's braking (the motor takes the whole braking
    force within its power, down to standstill: ``regen_share`` 1, no fade)."""
    drive: dict[str, Any] = {"regen_share": 1.0, "fade_speed": 0.0}
    mark_read(em, "eff_interp_at_max_input")  # FASTSim derives it from eff_interp_achieved
    key = "eff_interp_achieved" if em.get("eff_interp_achieved") is not None else "eff_interp_fwd"
    found_map = interp_1d(em.get(key), f"{p}.em.{key}", b.where)
    # a step map's staircase (FASTSim's LeftNearest maps of the 2016 Leaf and the 2022 Tesla
    # Model 3 RWD: linear between their points, the battery energy on UDDS was 1.1-1.5 % low)
    found = None if found_map is None else linear_map(b, found_map, NMV, f"{p}.em.{key}")
    motor_map = None if found is None else fastsim_motor_map(*found)
    if motor_map is not None:
        drive["map"] = motor_map
    elif found is not None:
        try:
            s_cu, s_c, rms = fit_motor_losses(*found)
        except ValueError:
            found = None
        else:
            drive.update(copper_loss=s_cu, iron_loss=s_c / 2, fixed_loss=s_c / 2)
            b.not_imported.append(
                f"{p}.em.{key}: a motor map tractive cannot hold as it is (up to {NMV} "
                f"power fractions over [0, 1] or [-1, 1]), fitted by the loss model at the base "
                f"speed (s_cu {s_cu:.4g}, iron = fixed {s_c / 2:.4g}; rms {rms:.2g} in "
                "efficiency); speed dependence assumed"
            )
    if found is None:
        b.not_imported.append(f"{p}.em: no 1-D motor map (default loss shares)")
    return drive


def fs_number(table: Any, key: str, field: str, where: str) -> float | None:
    """The plain number ``table[key]`` of a FASTSim table (None when absent or null); text,
    true/false or a table where FASTSim has a number is an error naming the key (``field``:
    its full name), never read as absent."""
    value = table.get(key) if isinstance(table, dict) else None
    if value is None or (isinstance(value, str) and value.strip() in ("None", "~", "")):
        return None
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterError(field, f"expected a number, got {value!r}", where)
    return float(value)


CHARGER_KEYS = ("chrg_eff", "chg_eff", "charger_eff", "charger_efficiency")
"""The keys of a charger efficiency in ``res`` or ``em`` (FASTSim 2's ``chg_eff`` and
spellings of it; FASTSim 3.1's vehicles have none)."""


def energy_capacity(res: dict[str, Any], p: str, get: Any, where: str) -> str:
    """FASTSim's ``res.energy_capacity`` as "number unit" (``get`` reads a quantity), which
    must be given and > 0, else a ParameterError naming it."""
    cap = get(res, "energy_capacity")
    if cap is None or not float(cap.partition(" ")[0]) > 0.0:
        raise ParameterError(f"{p}.res.energy_capacity", f"must be > 0 (got {cap})", where)
    return str(cap)


def soc_window(res: dict[str, Any], p: str, where: str) -> tuple[float, float]:
    """(min_soc, max_soc) of FASTSim's ``res``: numbers with 0 <= min < max <= 1 (defaults 0
    and 1), else a ParameterError naming the key."""
    out = []
    for key, default in (("min_soc", 0.0), ("max_soc", 1.0)):
        value = res.get(key, default)
        value = default if value is None else value
        if isinstance(value, bool) or not isinstance(value, int | float) or not 0 <= value <= 1:
            raise ParameterError(
                f"{p}.res.{key}", f"must be a number in [0, 1] (got {value!r})", where
            )
        out.append(float(value))
    if out[0] >= out[1]:
        raise ParameterError(
            f"{p}.res.min_soc", f"must be below max_soc (got {out[0]:g} >= {out[1]:g})", where
        )
    return out[0], out[1]


def fs_battery(b: Builder, res: dict[str, Any], p: str, get: Any) -> dict[str, Any]:
    """``[battery]`` of FASTSim's ``res`` (which has ``energy_capacity``): the usable energy
    over the SOC window, the power limits, a charger efficiency when given; the thermal model
    listed as not imported."""
    cap = energy_capacity(res, p, get, b.where)
    lo, hi = soc_window(res, p, b.where)
    number, _, unit = cap.partition(" ")
    battery: dict[str, Any] = {"capacity": f"{float(number) * (hi - lo)!r} {unit}"}
    power = get(res, "pwr_out_max")
    if power is not None:  # FASTSim limits charge and discharge by pwr_out_max
        battery["discharge_power"] = battery["charge_power"] = power
    for key in CHARGER_KEYS:
        eff = fs_number(res, key, f"{p}.res.{key}", b.where)
        if eff is not None:
            battery["charger_efficiency"] = eff
    if res.get("thrml") not in (None, "None"):
        b.not_imported.append(f"{p}.res.thrml: battery thermal model")
    return battery


def fs_electric(b: Builder, em: Any, res: Any, p: str, get: Any) -> None:
    """``[electric_drive]`` and ``[battery]`` of a battery-electric FASTSim vehicle (mapping and
    what stays out: docs/importers.md): :func:`fs_drive`, :func:`fs_battery`; the battery
    efficiency map is listed as not imported (the default internal resistance)."""
    if get(res, "energy_capacity") is None:
        b.not_imported.append(f"{p}.em, res: no battery energy_capacity (powertrain not imported)")
        return
    drive = fs_drive(b, em, p)
    key = "eff_interp_achieved" if em.get("eff_interp_achieved") is not None else "eff_interp_fwd"
    b.set("electric_drive", drive, f"{p}.em.{key} (map over output-power fraction; FASTSim's "
          "regeneration at η(0) and without fade)")  # fmt: skip
    battery = fs_battery(b, res, p, get)
    for key in CHARGER_KEYS:
        eff = fs_number(em, key, f"{p}.em.{key}", b.where)
        if eff is not None:
            battery["charger_efficiency"] = eff
    b.set("battery", battery, f"{p}.res: energy_capacity·(max_soc − min_soc), pwr_out_max")
    if res.get("eff_interp") is not None:
        b.not_imported.append(
            f"{p}.res.eff_interp: battery efficiency map (tractive: internal resistance, default)"
        )
