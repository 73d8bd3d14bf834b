"""The time series of a trip (:meth:`tractive.drive.result.Trip.columns`): each column's name
and how it is computed from the kernel's TRAJ rows (:mod:`tractive.physics.records`), so that a
caller that wants a few columns (the web API's series) computes only those. Forces in N, powers
in W, cumulative works Σ F·Δs and energies Σ P·Δt in J (seed §2.3-2.4).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

import numpy as np

PHASES = ("accelerate", "cruise", "coast", "brake", "dwell")
"""Phase names, in the order of the kernel's phase codes (seed §2.3.3)."""

_BASE_COLUMNS = (
    "time_s", "position_m", "speed_mps", "speed_kmh", "acceleration_mps2", "jerk_mps3", "phase",
    "grade", "speed_limit_mps", "target_speed_mps", "traction_force_n", "brake_force_n",
    "electric_brake_force_n", "rolling_resistance_n", "air_drag_n", "resistance_n",
    "gravity_force_n", "transmission_efficiency", "traction_power_w", "motor_power_w",
    "feasible", "traction_energy_j", "motor_energy_j", "rolling_energy_j", "air_energy_j",
    "friction_energy_j", "brake_energy_j", "electric_brake_energy_j", "regenerated_energy_j",
    "kinetic_energy_j", "translational_kinetic_energy_j", "potential_energy_j",
    "auxiliary_energy_j",
)  # fmt: skip
"""The columns of every trip's time series (:func:`columns`), in their order."""
_BATTERY_COLUMNS = ("state_of_charge", "battery_power_w", "battery_energy_j")
"""The columns of a trip with the electric powertrain."""
_FUEL_COLUMNS = ("fuel_power_w", "fuel_energy_j")
"""The columns of a trip with an engine (``engine_speed_rpm`` too when it has a gearbox)."""


def column_names(trip: Any) -> list[str]:
    """The columns of ``trip`` (a :class:`~tractive.drive.result.Trip`), in their order."""
    names = list(_BASE_COLUMNS)
    if trip.electric:
        names += _BATTERY_COLUMNS
    if trip.engine:
        names += _FUEL_COLUMNS
        if trip.vehicle.engine is not None and trip.vehicle.engine.gear_ratios:
            names.append("engine_speed_rpm")
    return names


def columns(trip: Any, names: Iterable[str] | None = None) -> dict[str, np.ndarray]:
    """The columns ``names`` of ``trip`` (all: None), each computed once and kept in the trip's
    cache; an unknown name raises ``KeyError``."""
    wanted = column_names(trip) if names is None else list(names)
    done: dict[str, np.ndarray] = trip._frame.setdefault("col", {})
    known = None
    for name in wanted:
        if name in done:
            continue
        if known is None:
            known = set(column_names(trip))
        if name not in known:
            raise KeyError(name)
        done[name] = _COLUMN[name](trip)
    return {name: done[name] for name in wanted}


def _part(trip: Any, key: str) -> np.ndarray:
    """An intermediate array of the columns, computed once: ``ds`` and ``dt`` (the step's
    distance, m, and time, s: row 0 zero) and ``ptr`` (the traction power WT/Δt, W)."""
    done: dict[str, np.ndarray] = trip._frame.setdefault("part", {})
    if key not in done:
        r = trip.trajectory
        if key == "ptr":
            dtt = _part(trip, "dt")
            with np.errstate(divide="ignore", invalid="ignore"):
                done[key] = np.where(dtt > 0, r["ft"] * _part(trip, "ds") / dtt, 0.0)
        else:
            x = r["s" if key == "ds" else "t"]
            d = np.empty(len(x))
            d[:1] = 0.0
            np.subtract(x[1:], x[:-1], out=d[1:])  # np.diff(x, prepend=x[0]), cheaper
            done[key] = d
    return done[key]


# ---- how each column is computed from the TRAJ rows ----------------------------------------
_FIELD = {"time_s": "t", "position_m": "s", "speed_mps": "v", "acceleration_mps2": "a",
          "jerk_mps3": "j", "grade": "grade", "speed_limit_mps": "vlim",
          "target_speed_mps": "vtarget", "traction_force_n": "ft", "brake_force_n": "fb",
          "electric_brake_force_n": "feb", "rolling_resistance_n": "froll",
          "air_drag_n": "fair", "gravity_force_n": "fgrav", "transmission_efficiency": "eta",
          "state_of_charge": "soc", "battery_power_w": "pbat",
          "fuel_power_w": "pfuel"}  # fmt: skip
"""The columns that are a TRAJ field as it is (``records.TRAJ``)."""


def _field(key: str) -> Callable[[Any], np.ndarray]:
    return lambda t: t.trajectory[key]


def _work(key: str) -> Callable[[Any], np.ndarray]:
    """The cumulative work of a force, Σ F·Δs (J)."""
    return lambda t: np.cumsum(t.trajectory[key] * _part(t, "ds"))


def _energy_of_power(key: str) -> Callable[[Any], np.ndarray]:
    """The cumulative energy of a power, Σ P·Δt (J)."""
    return lambda t: np.cumsum(t.trajectory[key] * _part(t, "dt"))


def _kinetic(t: Any, mass: float) -> np.ndarray:
    v = t.trajectory["v"]
    return 0.5 * mass * (v**2 - v[0] ** 2)


def _resistance(t: Any) -> np.ndarray:
    r = t.trajectory
    return r["froll"] + r["fair"]  # type: ignore[no-any-return]


def _speed_limit(t: Any) -> np.ndarray:
    """A route's speed limit; NaN on a drive cycle, which has none: its trace prescribes the
    speed, and the vehicle's line speed does not cap it (a review found a bus's 70 km/h as the
    limit column beside its 123 km/h on WLTC)."""
    vlim = t.trajectory["vlim"]
    return vlim if t.kind == "route" else np.full(vlim.shape, np.nan)


_COLUMN: dict[str, Callable[[Any], np.ndarray]] = {
    **{name: _field(key) for name, key in _FIELD.items()},
    "speed_limit_mps": _speed_limit,
    "speed_kmh": lambda t: t.trajectory["v"] * 3.6,
    "phase": lambda t: np.asarray(PHASES)[t.trajectory["phase"].astype(int)],
    "resistance_n": _resistance,
    "traction_power_w": lambda t: _part(t, "ptr"),
    "motor_power_w": lambda t: _part(t, "ptr") / t.trajectory["eta"],
    "feasible": lambda t: t.trajectory["feas"] > 0.5,
    "traction_energy_j": _work("ft"),
    "motor_energy_j": lambda t: np.cumsum(
        t.trajectory["ft"] * _part(t, "ds") / t.trajectory["eta"]
    ),
    "rolling_energy_j": _work("froll"),
    "air_energy_j": _work("fair"),
    "friction_energy_j": lambda t: np.cumsum(_resistance(t) * _part(t, "ds")),
    "brake_energy_j": _work("fb"),
    "electric_brake_energy_j": _work("feb"),
    # the ledger's regeneration of each step (ηrec·FEB·Δs, or what an electric drive returned
    # to its battery: it was 0 for those, whose ηrec is the drive's loss model)
    "regenerated_energy_j": _energy_of_power("prec"),
    "kinetic_energy_j": lambda t: _kinetic(t, t.vehicle.equivalent_mass),
    "translational_kinetic_energy_j": lambda t: _kinetic(t, t.vehicle.total_mass),
    "potential_energy_j": _work("fgrav"),
    "auxiliary_energy_j": lambda t: (
        t.vehicle.auxiliary_power * (t.trajectory["t"] - t.trajectory["t"][0])
    ),
    "battery_energy_j": _energy_of_power("pbat"),
    "fuel_energy_j": _energy_of_power("pfuel"),
    "engine_speed_rpm": lambda t: t.trajectory["weng"] * 60.0 / (2.0 * np.pi),
}
"""How each column of :func:`columns` is computed (the time series of seed §2.3-2.4:
forces N, powers W, cumulative works J = Σ F·Δs, energies of powers J = Σ P·Δt)."""

NO_PLUG = ("wall_energy_kwh", "charger_loss_energy_kwh", "energy_wall_kwh_per_100km")
"""The summary keys a hybrid has not (no plug: no energy from the wall, no charger), left out
of :meth:`Trip.summary` and NaN in a batch's rows."""
