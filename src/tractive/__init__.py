"""tractive: vehicle dynamics, energy and line capacity from first principles.

Follows the chapter "Vehicles" of *Sustainable Transportation Engineering* (J. Schweizer):
forces and equilibrium speed (§2.2), speed and way profiles by time-discrete simulation (§2.3),
energies and efficiency chains (§2.4).
"""

from __future__ import annotations

import importlib
import importlib.util
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the names below are imported on first use (keeps `tractive --help` fast)
    from tractive.cycles import DriveCycle, cycle_names, cycle_preset, load_cycle
    from tractive.energy import EnergyChain, EnergyLedger, chain_names, energy_chain
    from tractive.errors import InfeasibleError, ParameterError, TractiveError, UnknownPresetError
    from tractive.forces import (
        air_drag,
        equilibrium_speed,
        force_diagram,
        gravity_force,
        max_grade,
        rolling_resistance,
        traction_force,
    )
    from tractive.route import Route, load_route, route_names, route_preset
    from tractive.trip import (
        DriverOptions,
        Trip,
        follow_cycle,
        follow_cycle_many,
        simulate,
        simulate_many,
    )
    from tractive.vehicle import Vehicle, load_vehicle, preset, preset_names

_WHERE = {
    "DriveCycle": "cycles", "cycle_names": "cycles", "cycle_preset": "cycles",
    "load_cycle": "cycles",
    "EnergyChain": "energy", "EnergyLedger": "energy", "chain_names": "energy",
    "energy_chain": "energy",
    "InfeasibleError": "errors", "ParameterError": "errors", "TractiveError": "errors",
    "UnknownPresetError": "errors",
    "air_drag": "forces", "equilibrium_speed": "forces", "force_diagram": "forces",
    "gravity_force": "forces", "max_grade": "forces", "rolling_resistance": "forces",
    "traction_force": "forces",
    "Route": "route", "load_route": "route", "route_names": "route", "route_preset": "route",
    "DriverOptions": "trip", "Trip": "trip", "follow_cycle": "trip",
    "follow_cycle_many": "trip", "simulate": "trip", "simulate_many": "trip",
    "Vehicle": "vehicle", "load_vehicle": "vehicle", "preset": "vehicle",
    "preset_names": "vehicle",
}  # fmt: skip
"""Where each public name lives: ``tractive.X`` imports its module on first use (PEP 562)."""


def __getattr__(name: str) -> Any:
    module = _WHERE.get(name)
    if module is None:  # a submodule, e.g. tractive.units
        if not name.startswith("_") and importlib.util.find_spec(f"tractive.{name}") is not None:
            return importlib.import_module(f"tractive.{name}")
        raise AttributeError(f"module 'tractive' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"tractive.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_WHERE})


__version__ = "0.1.0"

__all__ = [
    "DriveCycle",
    "DriverOptions",
    "EnergyChain",
    "EnergyLedger",
    "InfeasibleError",
    "ParameterError",
    "Route",
    "TractiveError",
    "Trip",
    "UnknownPresetError",
    "Vehicle",
    "air_drag",
    "chain_names",
    "cycle_names",
    "cycle_preset",
    "energy_chain",
    "equilibrium_speed",
    "follow_cycle",
    "follow_cycle_many",
    "force_diagram",
    "gravity_force",
    "load_cycle",
    "load_route",
    "load_vehicle",
    "max_grade",
    "preset",
    "preset_names",
    "rolling_resistance",
    "route_names",
    "route_preset",
    "simulate",
    "simulate_many",
    "traction_force",
]
