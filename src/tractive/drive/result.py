"""Results of trips: the :class:`Trip` of one run and the table of a batch, unpacked from the
kernel records (:mod:`tractive.physics.records`); tables are built on first use."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Literal

import numpy as np
import pandas as pd

from tractive.drive import trip_columns as C
from tractive.drive.cycles import DriveCycle
from tractive.drive.route import Route
from tractive.drive.trip_columns import PHASES as PHASES  # the kernel's phase names
from tractive.errors import ParameterError
from tractive.physics import records as R
from tractive.physics.energy import (
    DEFAULT_CHAIN,
    J_PER_KWH,
    EnergyChain,
    EnergyLedger,
    energy_chain,
)
from tractive.physics.engine import fuel_figures
from tractive.physics.records import pack_vehicle
from tractive.physics.vehicle import Vehicle

Scheme = Literal["exact", "euler"]


STATUSES = (
    "ok", "stalled", "timeout", "overran stop", "trace-missed", "over limit", "battery empty",
)  # fmt: skip
"""Trip statuses, in the order of the kernel's status codes (``records.STATUS_*``):

* ``ok``: the route was driven to its end (every stop within 0.5 m), or every step of the
  drive cycle ended within ``records.TRACE_TOL`` (2 mi/h, the EPA's drive-trace tolerance) of
  the trace;
* ``stalled`` (route): the vehicle cannot climb a grade — it stood and could not start against
  it (:func:`simulate` raises :class:`~tractive.errors.InfeasibleError` unless
  ``raise_on_stall=False``); ``distance_short_m`` says how far from the end it stopped;
* ``timeout`` (route): the end was not reached within ``max_time``;
* ``overran stop`` (route): the vehicle stopped more than 0.5 m beyond a stop;
* ``over limit`` (route): the vehicle was above a speed limit by more than
  ``records.OVERSPEED_TOL`` (0.36 km/h) where it starts: a lower limit closer than the vehicle
  can brake for even at its emergency deceleration; ``max_overspeed_kmh`` says by how much;
* ``battery empty`` (electric powertrain): the state of charge went below
  ``records.SOC_FLOOR`` (−1e-4: the battery gave what it did not hold, the auxiliaries of an
  empty battery), or the vehicle stood with an empty battery (a route: not a stall), see
  ``soc_final``; a cycle's missed samples then follow from it;
* ``trace-missed`` (cycle): the vehicle could not follow the trace (traction, power or brake
  limit) in ``trace_missed_samples`` steps; ``max_speed_deficit_mps`` is the largest trace
  speed − vehicle speed, ``distance_short_m`` the cycle's distance not covered.
"""


def run_efficiencies(wt: Any, wrec: Any, tank: Any, prim: Any) -> tuple[Any, Any]:
    """(tank-to-wheel, well-to-wheel) of a run (numbers or arrays of runs, J), seed §2.4.4:
    ηTTW = WT/WV and ηWTW = WT/Wprim = ηWTT·ηTTW, with WV = ``tank`` + Wrec (the regenerated
    energy counted as drawn again: the net tank energy has it credited, and WT/net exceeded 1
    for a battery car); NaN where the store or the primary energy is not > 0. The one rule of
    :meth:`Trip.chain_efficiencies` and the batch tables."""
    tank, prim = np.asarray(tank, dtype=float), np.asarray(prim, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        ok = (tank > 0) & (prim > 0)
        ttw = np.where(ok, np.asarray(wt, dtype=float) / (tank + wrec), np.nan)
        return ttw, np.where(ok, ttw * tank / prim, np.nan)


def chain_for(vehicle: Vehicle) -> EnergyChain:
    """The energy chain of a vehicle (its own, or the default of its energy carrier); a chain
    of another carrier is refused (a diesel bus was costed as grid electricity)."""
    chain = energy_chain(vehicle.energy_chain or DEFAULT_CHAIN[vehicle.energy_carrier])
    if chain.carrier != vehicle.energy_carrier:
        raise ParameterError(
            "energy_chain",
            f"{vehicle.energy_chain!r} is a chain of {chain.carrier}, the vehicle "
            f"{vehicle.name!r} has energy_carrier {vehicle.energy_carrier}",
        )
    return chain


def kernel_ledger(
    ledgers: np.ndarray, vehicles: np.ndarray, runs: np.ndarray, arrays: bool = False
) -> list[Any]:
    """[EnergyLedger] of n runs from their LEDGER (n,), VEHICLE (n,) and RUN (n,) records: one
    ledger of plain floats when n = 1 (unless ``arrays``, as for a batch), else one ledger of
    arrays (seed §2.4)."""
    led = R.as_floats(ledgers, R.NLEDGER)
    if ledgers.shape[0] == 1 and not arrays:
        veh = vehicles[0]
        run = runs[0]
        on = bool(veh["ev_on"])
        return [
            EnergyLedger.from_kernel(led[0], veh["me"], veh["mtot"], run["v0"], run["v"],
                                     float(veh["bat_eta_ch"]) if on else 1.0, on,
                                     bool(veh["hy_mode"]))
        ]  # fmt: skip
    on = vehicles["ev_on"] == 1
    eta_ch = np.where(on, vehicles["bat_eta_ch"], 1.0)
    return [
        EnergyLedger.from_kernel(led, vehicles["me"], vehicles["mtot"], runs["v0"], runs["v"],
                                 eta_ch, on, vehicles["hy_mode"] > 0)
    ]  # fmt: skip


DEFICIT_TOL, SHORT_TOL = 1e-9, 1e-9
"""m/s, share of the distance: a smaller deficit or shortfall is a rounding, shown as 0."""


def short_of(target: Any, driven: Any) -> Any:
    """How far ``driven`` falls short of ``target`` (m, >= 0; a rounding is 0), scalar or array."""
    gap = np.maximum(np.asarray(target, dtype=float) - driven, 0.0)
    out = np.where(gap > SHORT_TOL * np.abs(target), gap, 0.0)
    return float(out) if np.ndim(out) == 0 else out


@dataclass(frozen=True, eq=False)
class Trip:
    """The result of :func:`simulate` or :func:`follow_cycle`.

    ``trajectory`` holds the kernel's TRAJ rows (row 0: the initial state), ``run`` its final
    RUN record, ``ledger_record`` and ``phase_record`` its LEDGER and PHASE records
    (:mod:`tractive.physics.records`). ``records`` is the same trajectory as a (steps + 1, NREC)
    float array; :meth:`to_pandas` gives a labelled table (built on first use);
    ``ledger`` is the :class:`EnergyLedger`.
    """

    vehicle: Vehicle
    trajectory: np.ndarray
    run: np.ndarray
    ledger_record: np.ndarray
    phase_record: np.ndarray
    kind: Literal["route", "cycle"]
    route: Route | None = None
    cycle: DriveCycle | None = None
    dt: float = 0.1
    scheme: str = "exact"
    head_wind: float = 0.0  # m/s, the run's (negative: tail wind)
    _frame: dict[str, Any] = field(default_factory=dict, repr=False)

    @property
    def records(self) -> np.ndarray:
        """The trajectory as a (steps + 1, NREC) float array (columns ``R_*``)."""
        return R.as_floats(self.trajectory, R.NREC)

    @property
    def state(self) -> Any:
        """The final RUN record (fields by name, or by position ``S_*``)."""
        return self.run[0]

    @property
    def phase_totals(self) -> np.ndarray:
        """(NPHASE, NACC) time, distance and works per phase (columns ``A_*``)."""
        return R.as_floats(self.phase_record, R.NACC)

    @cached_property
    def ledger(self) -> EnergyLedger:
        """The energy ledger (seed §2.4)."""
        return kernel_ledger(self.ledger_record, self.vehicle_record, self.run)[0]

    @cached_property
    def vehicle_record(self) -> np.ndarray:
        """The (1,) VEHICLE record the trip ran with."""
        return pack_vehicle(self.vehicle).params

    @cached_property
    def chain(self) -> EnergyChain:
        """The vehicle's energy chain."""
        return chain_for(self.vehicle)

    # -- scalar results
    @property
    def running_time(self) -> float:
        """Ttot, s (including dwell times at intermediate stops)."""
        return float(self.run["t"][0])

    @property
    def distance(self) -> float:
        """Stot, m."""
        return float(self.run["s"][0])

    @property
    def mean_speed(self) -> float:
        """v̄ = Stot/Ttot, m/s (seed §2.3.3)."""
        return self.distance / self.running_time if self.running_time > 0 else 0.0

    @property
    def max_speed(self) -> float:
        """Largest speed reached, m/s."""
        return float(self.run["vmax"][0])

    @property
    def status(self) -> str:
        """``ok``, ``stalled``, ``timeout``, ``overran stop``, ``over limit`` (routes) or
        ``trace-missed`` (cycles); see :data:`STATUSES`."""
        return STATUSES[int(self.run["status"][0])]

    @property
    def stop_error(self) -> float:
        """Largest distance between a stop and where the vehicle stopped, m (route trips)."""
        return float(self.run["stop_error"][0]) if self.kind == "route" else 0.0

    @property
    def infeasible_samples(self) -> int:
        """Number of steps in which the vehicle could not follow the cycle (ended more than
        ``TRACE_TOL`` off the trace); the samples missed at dt = the sample interval."""
        return int(self.run["missed"][0]) if self.kind == "cycle" else 0

    @property
    def max_speed_deficit(self) -> float:
        """Largest trace speed − vehicle speed at a step's end, m/s (cycles; else, or a
        rounding below :data:`DEFICIT_TOL`, 0)."""
        d = float(self.run["deficit"][0]) if self.kind == "cycle" else 0.0
        return d if d > DEFICIT_TOL else 0.0

    @property
    def distance_short(self) -> float:
        """How far short of the route's end or the trace's distance the vehicle ended, m."""
        target = self.route.length if self.kind == "route" and self.route is not None else (
            self.cycle.distance if self.cycle is not None else self.distance)  # fmt: skip
        return float(short_of(target, self.distance))

    @property
    def electric(self) -> bool:
        """True when the vehicle ran with the electric powertrain model (drive and battery)."""
        return self.vehicle.electric_drive is not None

    @property
    def engine(self) -> bool:
        """True when the vehicle ran with the combustion-engine fuel model (``[engine]``)."""
        return self.vehicle.engine is not None

    @property
    def hybrid(self) -> bool:
        """True for a series hybrid (engine, generator, electric drive and battery)."""
        return self.vehicle.hybrid is not None

    @property
    def tank_energy(self) -> float:
        """WV drawn from the vehicle's store (fuel, battery, line), J (seed §2.4.4); with the
        electric powertrain the energy out of the battery terminals (:attr:`battery_energy`),
        with an engine (hybrids too) the fuel's chemical energy (:attr:`fuel_energy`)."""
        lg = self.ledger
        if self.electric and not self.hybrid:
            return float(lg.battery_energy)
        if self.engine:
            return float(lg.fuel_energy)
        return float(
            self.chain.tank_energy(lg.motor_energy, lg.auxiliary_energy, lg.regenerated_energy)
        )

    @property
    def primary_energy(self) -> float:
        """Wprim = WV/ηWTT, J; with the electric powertrain the wall energy / ηWTT."""
        if self.electric and not self.hybrid:
            return float(self.chain.primary_energy(self.wall_energy))
        return float(self.chain.primary_energy(self.tank_energy))

    @property
    def fuel_energy(self) -> float:
        """Chemical energy (LHV) of the fuel burnt, J; 0 without an engine."""
        return float(self.ledger.fuel_energy)

    def fuel_figures(self) -> dict[str, float]:
        """With an engine: ``fuel_l`` (L), ``fuel_l_per_100km``, ``fuel_mpg_us`` (miles per US
        gallon, 3.785411784 L; 1 mi = 1609.344 m), ``co2_ttw_g_per_km`` and
        ``co2_wtw_g_per_km`` (tank- and well-to-wheel, :class:`~tractive.physics.engine.Fuel`
        of ``data/fuels.toml``); empty without one."""
        if not self.engine:
            return {}
        return fuel_figures(self.vehicle.energy_carrier, self.fuel_energy, self.distance)

    @property
    def battery_energy(self) -> float:
        """Energy out of the battery terminals over the trip (net of regeneration), J; 0
        without the electric powertrain."""
        return float(self.ledger.battery_energy)

    @property
    def wall_energy(self) -> float:
        """Energy from the wall that recharges what the cells gave, J (cells / ηcharger); 0
        without the electric powertrain. Net, like the cells' energy: negative for a trip
        that ends with more in the battery than it started with (downhill), the wall energy
        the next charge saves, and so is ``charger_loss_energy`` (the charger loss saved)."""
        return float(self.ledger.wall_energy)

    @property
    def initial_soc(self) -> float:
        """State of charge at the start (NaN without the electric powertrain)."""
        return float(self.trajectory["soc"][0]) if self.electric else float("nan")

    @property
    def final_soc(self) -> float:
        """State of charge at the end (NaN without the electric powertrain)."""
        return float(self.run["soc"][0]) if self.electric else float("nan")

    def per_100km(self, energy: float) -> float:
        """An energy (J) per 100 km of the trip's distance, kWh/100 km."""
        km = self.distance / 1000.0
        return energy / J_PER_KWH / km * 100.0 if km > 0 else float("nan")

    @property
    def transmission_efficiency(self) -> float:
        """Effective ηT of the trip, WT/WM: the efficiency the physics used (the vehicle's
        stages weighted by the motoring energy); NaN when there was no traction. The chain's
        ηSV·ηM·ηT and ηWTT·ηSV·ηM·ηT at it are the run's ``tank_to_wheel`` and
        ``well_to_wheel`` without auxiliaries (:meth:`chain_efficiencies`)."""
        return float(self.ledger.transmission_efficiency)

    def summary(self) -> dict[str, Any]:
        """The ``vehicle``, the ``route`` (a route's name, or a drive cycle's: kept for the
        readers of that key; cycles also give ``cycle``), running time, distance, mean speed
        Stot/Ttot, max speed, the energy ledger
        (``EnergyLedger.columns``: kWh, the residual in J and relative), tank and primary energy
        per km and per passenger-km, time, distance and energies per phase
        (``accelerate_time_s``, ``brake_distance_m``, ...), the effective
        ``transmission_efficiency`` WT/WM with ``tank_to_wheel`` and ``well_to_wheel``, the
        ``status`` (:data:`STATUSES`) and ``distance_short_m``; routes add
        ``max_stop_error_m`` and ``max_overspeed_kmh``, cycles ``trace_missed_samples``
        (:attr:`infeasible_samples`),
        ``max_speed_deficit_mps`` and ``max_speed_deficit_kmh``."""
        km = self.distance / 1000.0
        pkm = km * self.vehicle.passengers
        out: dict[str, Any] = {
            "vehicle": self.vehicle.name,
            "route": self.route.name if self.route else (self.cycle.name if self.cycle else ""),
            **({"cycle": self.cycle.name} if self.kind == "cycle" and self.cycle else {}),
            "status": self.status,
            "running_time_s": self.running_time,
            "distance_m": self.distance,
            "mean_speed_kmh": self.mean_speed * 3.6,
            "max_speed_kmh": self.max_speed * 3.6,
            "head_wind_kmh": self.head_wind * 3.6,  # (the input, so that a run can be redone)
        }
        out.update(self.ledger_columns())
        tank, prim = self.tank_energy / J_PER_KWH, self.primary_energy / J_PER_KWH
        nan = float("nan")
        out["tank_energy_kwh"] = tank
        out["primary_energy_kwh"] = prim
        out["tank_energy_kwh_per_km"] = tank / km if km > 0 else nan
        out["primary_energy_kwh_per_km"] = prim / km if km > 0 else nan
        out["tank_energy_kwh_per_pkm"] = tank / pkm if pkm > 0 else nan
        a = self.phase_record
        for i, ph in enumerate(PHASES):
            out[f"{ph}_time_s"] = float(a["time"][i])
            out[f"{ph}_distance_m"] = float(a["dist"][i])
            out[f"{ph}_traction_energy_kwh"] = float(a["traction"][i]) / J_PER_KWH
            out[f"{ph}_friction_energy_kwh"] = float(a["friction"][i]) / J_PER_KWH
            out[f"{ph}_braking_energy_kwh"] = float(a["brake"][i]) / J_PER_KWH
        out["energy_chain"] = self.chain.name
        eta = self.transmission_efficiency
        out["transmission_efficiency"] = eta
        out["tank_to_wheel"], out["well_to_wheel"] = self.chain_efficiencies()
        if self.kind == "route":
            out["max_stop_error_m"] = self.stop_error
            out["max_overspeed_kmh"] = float(self.run["overspeed"][0]) * 3.6
        else:
            out["trace_missed_samples"] = self.infeasible_samples
            out["max_speed_deficit_mps"] = self.max_speed_deficit
            out["max_speed_deficit_kmh"] = self.max_speed_deficit * 3.6
        out["distance_short_m"] = self.distance_short
        out.update(self.fuel_figures())
        if self.electric:
            out["energy_battery_kwh_per_100km"] = self.per_100km(self.battery_energy)
            out["energy_wall_kwh_per_100km"] = self.per_100km(self.wall_energy)
            out["soc_initial"] = self.initial_soc
            out["soc_final"] = self.final_soc
        if self.vehicle.hybrid is not None:  # no plug: no energy from the wall, no charger
            for key in C.NO_PLUG:
                out.pop(key, None)
        return out

    def chain_efficiencies(self) -> tuple[float, float]:
        """(tank-to-wheel, well-to-wheel) efficiency of the run, seed §2.4.4: the traction work
        at the wheel WT over the energy fed into the vehicle WV and over the primary energy
        (all in: auxiliaries and idling; :func:`run_efficiencies`), for every vehicle. Without
        auxiliaries a constant-chain vehicle's figures are its chain's ηSV·ηM·ηT and
        ηWTT·ηSV·ηM·ηT (ηT of the run); before, the chain's product was printed with the
        auxiliaries left out (the car on UDDS: 0.196 beside WT/Wprim = 0.175, found by a
        review). NaN when the store gave nothing."""
        lg = self.ledger
        ttw, wtw = run_efficiencies(
            lg.traction_energy, lg.regenerated_energy, self.tank_energy, self.primary_energy
        )
        return float(ttw), float(wtw)

    def ledger_columns(self) -> dict[str, float]:
        """The energy ledger's terms (:meth:`EnergyLedger.columns`: kWh, the balance residual
        in J and relative) as floats, computed once per trip (the summary and the web API's
        ``ledger`` share them)."""
        if "ledger" not in self._frame:
            self._frame["ledger"] = {k: float(v) for k, v in self.ledger.columns().items()}
        return dict(self._frame["ledger"])

    def phase_columns(self) -> dict[str, Any]:
        """Time (s), distance (m) and energies (kWh) per phase (seed §2.3.3, §2.4.3) as named
        columns: ``phase`` the names (:data:`PHASES`), the rest arrays; :meth:`phase_table`'s
        columns, without building a frame (the web API's answer). ``braking_energy_kwh`` is
        the braking work at the wheel, friction and electric (WB + WEB); the summary's
        ``brake_energy_kwh`` is the friction brakes' WB alone."""
        a = self.phase_record
        return {
            "phase": list(PHASES),
            "time_s": a["time"],
            "distance_m": a["dist"],
            "traction_energy_kwh": a["traction"] / J_PER_KWH,
            "motor_energy_kwh": a["motor"] / J_PER_KWH,
            "friction_energy_kwh": a["friction"] / J_PER_KWH,
            "braking_energy_kwh": a["brake"] / J_PER_KWH,  # friction + electric, at the wheel
            "auxiliary_energy_kwh": a["aux"] / J_PER_KWH,
        }

    def phase_table(self) -> pd.DataFrame:
        """Time, distance and energies per phase (seed §2.3.3, §2.4.3): :meth:`phase_columns`
        as a frame."""
        return pd.DataFrame(self.phase_columns())

    def cycle_phase_table(self) -> pd.DataFrame:
        """Time, distance, traction and tank energy (kWh, kWh/100 km) per phase of the test
        cycle (WLTC low/medium/high/extra-high, UDDS transient/stabilized); empty for a route or
        a cycle without phases. See :func:`tractive.drive.cycle_phases.cycle_phase_table`."""
        from tractive.drive.cycle_phases import cycle_phase_table

        return cycle_phase_table(self)

    def step_works(self) -> dict[str, np.ndarray]:
        """Per recorded row k, what the step from row k-1 to k did (row 0: zeros): ``time`` (s),
        ``distance`` (m) and the works (J) WT = FT·Δs, WM = FT·Δs/ηT, Waux = Paux·Δt and
        Wrec = ηrec·FEB·Δs, whose sums are the energy ledger (seed §2.4.3). Used by the time
        series (cumulative) and the per-phase table of a cycle. ``battery``: the energy out of
        the battery terminals (electric powertrain; 0 without one)."""
        r = self.trajectory
        ds = np.diff(r["s"], prepend=r["s"][0])
        dt = np.diff(r["t"], prepend=r["t"][0])
        return {
            "time": dt,
            "distance": ds,
            "traction": r["ft"] * ds,
            "motor": r["ft"] * ds / r["eta"],
            "aux": self.vehicle.auxiliary_power * dt,
            "regen": r["prec"] * dt,
            "battery": r["pbat"] * dt,
            "fuel": r["pfuel"] * dt,
        }

    def column_names(self) -> list[str]:
        """The names of :meth:`columns` (and of :meth:`to_pandas`), in their order: the base
        columns, then the battery's (electric powertrain), the fuel's and the engine speed
        (an engine with a gearbox); see :mod:`tractive.drive.trip_columns`."""
        return C.column_names(self)

    def columns(self, names: Iterable[str] | None = None) -> dict[str, np.ndarray]:
        """The time series as named arrays: the columns of :meth:`to_pandas` (SI, unit
        suffixes, cumulative energies in J), the phase as its name; all of them
        (:meth:`column_names`) or only ``names``, each computed on first use
        (:func:`tractive.drive.trip_columns.columns`: the web API's series asks for the dozen
        it plots). An unknown name raises ``KeyError``."""
        return C.columns(self, names)

    def to_pandas(self) -> pd.DataFrame:
        """The time series with SI columns and unit suffixes, plus cumulative energies (J)."""
        if "ts" in self._frame:
            return self._frame["ts"]
        cols = self.columns()
        codes = self.trajectory["phase"].astype(int)
        phase = pd.Categorical.from_codes(codes, categories=list(PHASES))
        df = pd.DataFrame({**cols, "phase": phase})  # the phase keeps its column (dict order)
        self._frame["ts"] = df
        return df

    def write(self, directory: str, stem: str = "trip") -> list[str]:
        """Write the time series (``<stem>.csv``, ``.parquet``), the summary (``_summary.json``),
        the driving phases (``_driving_phases.csv``) and a test cycle's phases
        (``_cycle_phases.csv``); returns the paths."""
        import json
        from pathlib import Path

        from tractive.io.jsonable import jsonable

        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        df = self.to_pandas()
        paths = [d / f"{stem}.csv", d / f"{stem}.parquet", d / f"{stem}_summary.json"]
        df.to_csv(paths[0], index=False)
        df.to_parquet(paths[1], index=False)
        summary = jsonable(self.summary())  # NaN as null, as in --json (a strict JSON file)
        paths[2].write_text(json.dumps(summary, indent=2), encoding="utf-8")
        paths.append(d / f"{stem}_driving_phases.csv")
        self.phase_table().to_csv(paths[-1], index=False)
        if self.kind == "cycle" and self.cycle is not None and self.cycle.phases:
            paths.append(d / f"{stem}_cycle_phases.csv")
            self.cycle_phase_table().to_csv(paths[-1], index=False)
        return [str(p) for p in paths]
