"""Batches: thousands of vehicle variants along one route or drive cycle, in parallel.

``simulate_many`` / ``follow_cycle_many`` run the kernels of :mod:`tractive.drive` over many
packed vehicles (numba ``prange``, no records) and return one summary row per variant (memory
grows with variants, not with steps).
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from tractive._checks import road_load_least
from tractive._progress import terminal_bar
from tractive.drive import cycle_kernel as CK
from tractive.drive import route_kernel as RK
from tractive.drive.cycles import DriveCycle, load_cycle, warn_coarse_step
from tractive.drive.options import DriverOptions, check_dt, warn_coarse_route_step
from tractive.drive.result import (
    DEFICIT_TOL,
    STATUSES,
    Trip,
    chain_for,
    kernel_ledger,
    run_efficiencies,
    short_of,
)
from tractive.drive.route import Route, load_route
from tractive.drive.trip import check_initial_speed, follow_cycle, time_out_unfinished
from tractive.drive.trip_columns import NO_PLUG
from tractive.errors import ParameterError
from tractive.physics import records as R
from tractive.physics.adhesion import ADHESION_KEYS
from tractive.physics.energy import J_PER_KWH, EnergyChain
from tractive.physics.engine import fuel_columns
from tractive.physics.vehicle import DAVIS_FIELDS, Vehicle, load_vehicle
from tractive.units import quantities

VARIABLE_FIELDS = (
    "empty_mass",
    "passengers",
    "passenger_mass",
    "cargo_mass",
    "rotating_mass_factor",
    "max_power",
    "max_tractive_force",
    "power_rise_time",
    "power_rise_floor",
    "rolling_coefficient",
    "rolling_coefficient_quadratic",
    "drag_coefficient",
    "frontal_area",
    "air_density",
    "road_load_a",
    "road_load_b",
    "road_load_c",
    "auxiliary_power",
    "line_speed",
    "comfort_acceleration",
    "service_deceleration",
    "emergency_deceleration",
    "comfort_jerk",
    "aggressiveness",
    "regeneration_share",
    "regeneration_efficiency",
)
"""Vehicle fields that :func:`simulate_many` and :func:`follow_cycle_many` can vary."""
OPTIONAL_FIELDS = ("max_tractive_force", "power_rise_time")  # None: no limit
_SCRATCH = np.zeros(1, dtype=R.TRAJ)  # the TRAJ argument of runs without records


def _variation_array(key: str, values: Any) -> np.ndarray:
    """The values of one varied field as a flat float array (SI numbers, as the kernel takes
    them; a string or pint Quantity is refused rather than read in a guessed unit)."""
    dtype = getattr(values, "dtype", None)  # an array or a pandas Series; else its items
    if dtype is not None:
        flags = getattr(dtype, "kind", "") == "b"
    else:
        flags = any(isinstance(v, bool | np.bool_) for v in _flat(values))
    if flags:
        raise ParameterError(key, "variation values must be numbers, not true/false")
    try:
        return np.asarray(values, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError(
            key, "variation values must be numbers in SI units (an array or a list)"
        ) from None


def _flat(values: Any) -> list[Any]:
    """The items of a (nested) list or tuple, or the value itself."""
    if isinstance(values, list | tuple):
        return [x for v in values for x in _flat(v)]
    return [values]


def check_variations(vehicle: Vehicle, variations: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """The varied fields of a batch of ``vehicle`` (:data:`VARIABLE_FIELDS`, SI numbers) as
    flat float arrays of one length, each checked: finite numbers (not true/false), whole
    numbers of passengers; the variations in which a field has its smallest or largest value
    through the model, each with all its varied fields (the ranges and cross-checks); and in
    every variation the cross-checks between varied fields (:func:`_check_pairs`), so that a
    bad value is refused before any run."""
    unknown = set(variations) - set(VARIABLE_FIELDS)
    if unknown:
        raise ParameterError(
            sorted(unknown)[0], f"cannot be varied; choose from {', '.join(VARIABLE_FIELDS)}"
        )
    arrays = {k: _variation_array(k, v) for k, v in variations.items()}
    sizes = {a.size for a in arrays.values()}
    if len(sizes) > 1:
        raise ParameterError(sorted(arrays)[0], f"variation arrays differ in length: {sizes}")
    for key, arr in arrays.items():
        if arr.size == 0:
            raise ParameterError(key, "give at least one variation value")
        if not np.all(np.isfinite(arr)):
            raise ParameterError(key, "variation values must be finite")
        if key == "passengers" and np.any(arr != np.round(arr)):
            raise ParameterError(key, "variation values must be whole numbers")
    rows = sorted({int(f(a)) for a in arrays.values() for f in (np.argmin, np.argmax)})
    for i in rows:
        row = {k: int(a[i]) if k == "passengers" else float(a[i]) for k, a in arrays.items()}
        try:
            vehicle.replace(**row)
        except ParameterError as exc:
            raise ParameterError(exc.field, f"{exc.message} (variation {i})") from None
    _check_pairs(vehicle, arrays)
    return arrays


def _check_pairs(vehicle: Vehicle, arrays: Mapping[str, np.ndarray]) -> None:
    """The Vehicle's cross-checks between fields that can be varied, in every variation:
    emergency >= service deceleration, and a coast-down road load A + B·v + C·v² that is not
    negative at any speed (B >= -2·sqrt(A·C))."""
    n = next(iter(arrays.values())).size if arrays else 0

    def col(name: str) -> np.ndarray:
        value = arrays[name] if name in arrays else getattr(vehicle, name)
        return np.broadcast_to(np.asarray(value, dtype=float), (n,))

    def first(bad: np.ndarray, field: str, what: str) -> None:
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ParameterError(field, f"{what} in every variation (not in variation {i})")

    if {"service_deceleration", "emergency_deceleration"} & set(arrays):
        first(
            col("emergency_deceleration") < col("service_deceleration"),
            "emergency_deceleration",
            "must be >= service_deceleration",
        )
    abc = ("road_load_a", "road_load_b", "road_load_c")
    if set(abc) & set(arrays) and vehicle.road_load_coefficients is not None:
        a, b, c = (col(k) for k in abc)
        bad = (b < 0.0) & (road_load_least(a, b, c) < 0.0)
        first(bad, "road_load_b", "a negative B must be >= -2·sqrt(A·C)")


def _variants(
    vehicles: Vehicle | str | Sequence[Vehicle | str], variations: Mapping[str, Any]
) -> tuple[list[Vehicle], dict[str, Any], int, pd.DataFrame]:
    """Resolve a batch: a list of vehicles, or one vehicle with arrays of varied fields."""
    if isinstance(vehicles, Vehicle | str):
        base = load_vehicle(vehicles)
        arrays = check_variations(base, variations)
        n = next(iter(arrays.values())).size if arrays else 1
        fields: dict[str, Any] = base.kernel_fields()
        fields.update(arrays)
        return [base], fields, n, pd.DataFrame(arrays)
    vs = [load_vehicle(v) for v in vehicles]
    if not vs:
        raise ParameterError("vehicles", "needs at least one vehicle")
    if variations:
        raise ParameterError("variations", "give either a list of vehicles or variations")
    return vs, vehicle_fields(vs), len(vs), pd.DataFrame({"vehicle": [v.name for v in vs]})


def vehicle_fields(vehicles: Sequence[Vehicle]) -> dict[str, np.ndarray]:
    """The kernel-relevant fields of several vehicles as arrays (input of the packing)."""
    dumps = [v.kernel_fields() for v in vehicles]
    return {
        k: np.array([d[k] for d in dumps], dtype=object if k in OPTIONAL_FIELDS else float)
        for k in (*VARIABLE_FIELDS, *ADHESION_KEYS, *DAVIS_FIELDS, "axles", "curve_k")
    }


def _ticker(progress: bool | Callable[[float, float], None], label: str, total: float) -> Any:
    """A context giving ``tick(done, total)``: the caller's callback, a terminal bar for
    ``True``, or nothing."""
    if callable(progress):
        return contextlib.nullcontext(progress)
    return terminal_bar(label, total, enabled=bool(progress))


def _table(vr: R.VehicleRecord, runs: np.ndarray, ledgers: np.ndarray, vs: list[Vehicle],
           fields: Mapping[str, Any], label: pd.DataFrame, kind: str,
           target: float) -> pd.DataFrame:  # fmt: skip
    chains = [chain_for(v) for v in vs]
    return batch_table(vr.params, runs, ledgers, chains, fields["passengers"], label, kind, target)


@quantities(dt="s", initial_speed="m/s")
def simulate_many(
    vehicles: Vehicle | str | Sequence[Vehicle | str],
    route: Route | str,
    dt: float = 0.1,
    *,
    options: DriverOptions | None = None,
    initial_speed: float = 0.0,
    progress: bool | Callable[[float, float], None] = False,
    **variations: Any,
) -> pd.DataFrame:
    """Run many independent vehicle variants along one route in parallel (numba, no records).

    Either pass a list of vehicles, or one vehicle plus arrays of the fields to vary, e.g.
    ``simulate_many("electric-bus", "demo-urban", empty_mass=np.linspace(12e3, 15e3, 10000))``.
    Returns one row per variant: running time, speeds, the peak traction power at the wheel
    and at the battery terminals (kW; NaN without the electric powertrain model), energy
    ledger (kWh), tank and primary energy, per-km figures and the status. ``progress=True``
    draws a progress bar on a terminal (or pass a callback ``progress(variants done,
    variants)``); the variants then run in 20 parallel slices.
    """
    rt = load_route(route)
    dt = check_dt(dt)
    warn_coarse_route_step(dt)
    opts = options or DriverOptions()
    vs, fields, n, label = _variants(vehicles, variations)
    vr = R.pack_vehicles(fields, n, vs)
    line = R.pack_route(rt)
    drv = R.pack_driver(opts)
    v0 = check_initial_speed(initial_speed, float(np.min(vr.params["vl"])), rt)
    runs, leds, accs = R.new_runs(n, v0, vr.params)
    max_steps = int(opts.max_time / dt) + 10
    step = n if progress is False else max(1, -(-n // 20))
    kernel = RK.MANY_ENTRIES[RK.has_powertrain(vr.params)]  # the loop of its kind
    with _ticker(progress, "variants", n) as tick:
        for a in range(0, n, step):
            b = min(a + step, n)
            kernel(vr.params[a:b], vr.stages[a:b], vr.curve[a:b], vr.motors, drv, *line, dt,
                   runs[a:b], leds[a:b], accs[a:b], _SCRATCH, max_steps)  # fmt: skip
            tick(b, n)
    time_out_unfinished(runs)  # a step budget that ran out before the end
    return _table(vr, runs, leds, vs, fields, label, "route", rt.length)


@quantities(dt="s")
def follow_cycle_many(
    vehicles: Vehicle | str | Sequence[Vehicle | str],
    cycle: DriveCycle | str,
    dt: float = 1.0,
    **variations: Any,
) -> pd.DataFrame:
    """Follow one drive cycle with many vehicle variants in parallel (see :func:`simulate_many`)."""
    cyc = load_cycle(cycle)
    dt = check_dt(dt)
    warn_coarse_step(cyc, dt)
    vs, fields, n, label = _variants(vehicles, variations)
    vr = R.pack_vehicles(fields, n, vs)
    samples = R.pack_cycle(cyc)
    runs, leds, accs = R.new_runs(n, float(samples["v"][0]), vr.params)
    max_steps = int(np.ceil(samples["t"][-1] / dt)) + 2
    kernel = CK.MANY_ENTRIES[CK.kernel_kind(vr.params)]  # the loop of its kind (a hybrid's own)
    kernel(vr.params, vr.stages, vr.curve, vr.motors, R.pack_driver(DriverOptions()), samples,
           dt, runs, leds, accs, _SCRATCH, max_steps)  # fmt: skip
    return _table(vr, runs, leds, vs, fields, label, "cycle", cyc.distance)


@quantities(dt="s", head_wind="m/s")
def follow_cycle_balanced(
    vehicle: Vehicle | str,
    cycle: DriveCycle | str,
    dt: float = 1.0,
    *,
    tolerance: float = 1e-3,
    max_runs: int = 20,
    head_wind: float = 0.0,
) -> Trip:
    """:func:`~tractive.drive.trip.follow_cycle` of a hybrid, run again from the state of charge
    it ended at until it ends where it started (|SOC_end − SOC_start| <= ``tolerance``, absolute
    SOC) - the charge-balanced test of SAE J1711 (FASTSim's ``balance_soc``: iterate the initial
    SOC). Starts from the battery's ``initial_soc``; once a start above and one below the
    balance are known, bisects between them (the rules switch the engine on and off, so the end
    SOC can jump with the start: plain iteration may alternate). Returns the balanced trip, or
    after ``max_runs`` the best one if it is within 0.01 (the issue's 1 SOC point; else a
    ParameterError naming the vehicle). Vehicles that are not hybrids (a battery-electric car
    depletes its charge by design): one run. ``head_wind`` (m/s): as for
    :func:`~tractive.drive.trip.follow_cycle`."""
    if not (isinstance(tolerance, float | int) and 0.0 < tolerance <= 0.1):
        raise ParameterError("tolerance", f"must be in (0, 0.1] (SOC; got {tolerance})")
    if not (isinstance(max_runs, int) and 1 <= max_runs <= 200):
        raise ParameterError("max_runs", f"must be an integer in [1, 200] (got {max_runs})")
    veh = load_vehicle(vehicle)
    bat = veh.battery
    trip = follow_cycle(veh, cycle, dt, head_wind=head_wind)
    if bat is None or veh.hybrid is None:
        return trip
    best = trip
    above: float | None = None  # a start SOC that ends lower (f < 0)
    below: float | None = None  # a start SOC that ends higher (f > 0)
    for _ in range(max_runs - 1):
        s0, f = trip.initial_soc, trip.final_soc - trip.initial_soc
        if abs(f) < abs(best.final_soc - best.initial_soc):
            best = trip
        if abs(f) <= tolerance:
            return trip
        if f < 0:
            above = s0
        else:
            below = s0
        nxt = trip.final_soc if above is None or below is None else 0.5 * (above + below)
        veh = veh.replace(battery=bat.replace(initial_soc=min(max(nxt, 0.0), 1.0)))
        trip = follow_cycle(veh, cycle, dt, head_wind=head_wind)
    if abs(trip.final_soc - trip.initial_soc) < abs(best.final_soc - best.initial_soc):
        best = trip
    if abs(best.final_soc - best.initial_soc) > max(tolerance, 0.01):
        raise ParameterError(
            "tolerance",
            f"the SOC of {veh.name} did not balance within {max_runs} runs (best: "
            f"{abs(best.final_soc - best.initial_soc):.3g}; a battery this small for the "
            "cycle swings from empty to full: give a larger battery.capacity)",
        )
    return best


def _maxima(runs: np.ndarray, electric: np.ndarray) -> dict[str, np.ndarray]:
    """The running maxima the kernels keep in the RUN records: the largest speed (km/h), the
    largest traction power at the wheel FT·v̄ of a step and at the battery terminals (kW; NaN
    where the vehicle has no electric powertrain model)."""
    return {
        "max_speed_kmh": runs["vmax"] * 3.6,
        "peak_traction_power_kw": runs["peak_traction"] / 1000.0,
        "peak_battery_power_kw": np.where(electric, runs["peak_battery"] / 1000.0, np.nan),
    }


def batch_table(
    vehicles: np.ndarray,
    runs: np.ndarray,
    ledgers: np.ndarray,
    chains: list[EnergyChain],
    passengers: Any,
    label: pd.DataFrame,
    kind: str,
    target_distance: float,
) -> pd.DataFrame:
    """One summary row per run of a batch (the columns of :meth:`Trip.summary`), after the
    ``label`` columns; ``chains``: one chain for all runs or one per run."""
    n = runs.shape[0]
    (lg,) = kernel_ledger(ledgers, vehicles, runs, arrays=True)
    electric = vehicles["ev_on"] == 1
    if len(chains) == 1:
        tank = chains[0].tank_energy(lg.motor_energy, lg.auxiliary_energy, lg.regenerated_energy)
        wtt = np.full(n, chains[0].well_to_tank)
    else:
        tank = np.array(
            [
                c.tank_energy(m, a, r)
                for c, m, a, r in zip(
                    chains, lg.motor_energy, lg.auxiliary_energy, lg.regenerated_energy, strict=True
                )
            ]
        )
        wtt = np.array([c.well_to_tank for c in chains])
    tank = np.where(electric, lg.battery_energy, tank)
    engine = vehicles["fc_on"] == 1
    tank = np.where(engine, lg.fuel_energy, tank)
    dist, time, eta_t = runs["s"], runs["t"], lg.transmission_efficiency
    pax = np.broadcast_to(np.asarray(passengers, dtype=float), (n,))
    with np.errstate(divide="ignore", invalid="ignore"):
        prim = np.where(electric & ~engine, lg.wall_energy, tank) / wtt
        # seed §2.4.4 for every run (Trip.chain_efficiencies): WT/WV and WT/Wprim
        ttw_run, wtw_run = run_efficiencies(lg.traction_energy, lg.regenerated_energy, tank, prim)
        df = pd.DataFrame(
            {
                "status": pd.Categorical.from_codes(
                    runs["status"].astype(int), categories=list(STATUSES)
                ),
                "running_time_s": time,
                "distance_m": dist,
                "mean_speed_kmh": np.where(time > 0, dist / time * 3.6, 0.0),
                **_maxima(runs, electric),
                **lg.columns(),
                "tank_energy_kwh": tank / J_PER_KWH,
                "primary_energy_kwh": prim / J_PER_KWH,
                "tank_energy_kwh_per_km": tank / J_PER_KWH / (dist / 1000.0),
                "tank_energy_kwh_per_pkm": tank / J_PER_KWH / (dist / 1000.0 * pax),
                "transmission_efficiency": eta_t,
                "tank_to_wheel": ttw_run,
                "well_to_wheel": wtw_run,
            }
        )
        if kind == "route":
            df["max_stop_error_m"] = runs["stop_error"]
        else:
            missed = runs["missed"].astype(int)
            deficit = np.where(runs["deficit"] > DEFICIT_TOL, runs["deficit"], 0.0)
            df["infeasible_samples"] = missed
            df["trace_missed_samples"] = missed
            df["max_speed_deficit_mps"] = deficit
            df["max_speed_deficit_kmh"] = deficit * 3.6
        df["distance_short_m"] = short_of(target_distance, dist)
        if electric.any():
            per_100 = 100.0 / J_PER_KWH / (dist / 1000.0)
            df["energy_battery_kwh_per_100km"] = np.where(electric, lg.battery_energy * per_100,
                                                          np.nan)  # fmt: skip
            df["energy_wall_kwh_per_100km"] = np.where(electric, lg.wall_energy * per_100, np.nan)
            df["soc_final"] = np.where(electric, runs["soc"], np.nan)
        if engine.any():
            carriers = [c.carrier for c in chains] if len(chains) > 1 else chains[0].carrier
            for key, value in fuel_columns(carriers, lg.fuel_energy, dist, engine).items():
                df[key] = value
        _no_plug(df, vehicles["hy_mode"] != 0)
    return pd.concat([label.reset_index(drop=True), df], axis=1)


def _no_plug(df: pd.DataFrame, hybrid: np.ndarray) -> None:
    """A hybrid's rows have no :data:`~tractive.drive.trip_columns.NO_PLUG` figures, as
    :meth:`Trip.summary` leaves them out (NaN; they held its net battery change over the
    charger: -0.06 kWh on demo-urban)."""
    if hybrid.any():
        for key in NO_PLUG:
            if key in df:
                df[key] = np.where(hybrid, np.nan, df[key])
