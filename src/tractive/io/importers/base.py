"""What every importer shares: the report, the builder that records where each field came
from, and the defaults taken from the ``car`` preset (docs/importers.md)."""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Any

from tractive.errors import ParameterError
from tractive.physics.vehicle import Vehicle, preset
from tractive.plausibility import warn_all


class NotImportedWarning(UserWarning):
    """Parts of a vehicle file that tractive cannot represent yet (see ImportReport)."""


@dataclass(frozen=True)
class ImportReport:
    """A vehicle read from a file, with what was mapped and what was not.

    ``mapping``: (tractive field, value as given to Vehicle, where it came from) per field set;
    ``not_imported``: what the file describes that the Vehicle cannot hold (one line each);
    ``defaults``: Vehicle fields not in the file and the default taken (with its source)."""

    vehicle: Vehicle
    mapping: tuple[tuple[str, str, str], ...] = ()
    not_imported: tuple[str, ...] = ()
    defaults: tuple[str, ...] = ()

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: the vehicle's fields (SI), the mapping, not imported, defaults."""
        return {
            "vehicle": self.vehicle.model_dump(),
            "mapping": [{"field": f, "value": v, "source": s} for f, v, s in self.mapping],
            "not_imported": list(self.not_imported),
            "defaults": list(self.defaults),
        }


CAR_PRESET_FIELDS = (
    "line_speed",
    "comfort_acceleration",
    "service_deceleration",
    "emergency_deceleration",
    "comfort_jerk",
    "reaction_time",
    "aggressiveness",
    "vehicle_length",
)
"""Fields of the driver and of use, in neither file: the ``car`` preset's values
(data/vehicles/car.toml, with their sources)."""

ADHESION_FIELDS = (
    "drive",
    "driven_axle_load_share",
    "centre_of_gravity_height",
    "wheelbase",
    "adhesion_coefficient",
)
"""The Vehicle fields of the adhesion limit (issue 10 item 1): set when the Vehicle has them,
else listed as not imported."""

BATTERY_CHAIN = "grid-thermal-battery"
"""Energy chain of an imported electric car, which stores its energy on board
(data/energy_chains.toml)."""


@dataclass
class Builder:
    """Collects the Vehicle fields, where each came from, and what was not imported."""

    where: str
    values: dict[str, Any] = field(default_factory=dict)
    mapping: list[tuple[str, str, str]] = field(default_factory=list)
    not_imported: list[str] = field(default_factory=list)
    defaults: list[str] = field(default_factory=list)

    def set(self, name: str, value: Any, source: str) -> None:
        """Set Vehicle field ``name`` (a value with its unit as text, or a plain value)."""
        self.values[name] = value
        self.mapping.append((name, str(value), source))

    def pending(self, name: str, value: Any, source: str) -> None:
        """A field the Vehicle may not have yet (adhesion): set it, or say it is waiting."""
        if name in Vehicle.model_fields:
            self.set(name, value, source)
        else:
            self.not_imported.append(f"{source} = {value} (Vehicle has no field {name} yet)")

    def report(self) -> ImportReport:
        """The validated Vehicle (errors name the file) and the report."""
        car = preset("car")
        for name in CAR_PRESET_FIELDS:
            if name not in self.values:
                value = getattr(car, name)
                self.values[name] = value
                unit = Vehicle._units.get(name, "dimensionless").replace("**", "^")
                unit = "" if unit == "dimensionless" else f" {unit}"
                self.defaults.append(f"{name} = {value:g}{unit} (the car preset's)")
        try:
            vehicle = Vehicle(**self.values)
        except ParameterError as exc:
            raise ParameterError(exc.field, exc.message, exc.where or self.where) from None
        warn_all(road_load_findings_of(vehicle), f"vehicle {vehicle.name!r}")
        return ImportReport(
            vehicle, tuple(self.mapping), tuple(self.not_imported), tuple(self.defaults)
        )


def road_load_findings_of(vehicle: Vehicle) -> list[str]:
    """:func:`tractive.plausibility.road_load_findings` of ``vehicle``: its resistance on flat
    ground at the kind's reference speed (a coast-down row of zeros is a data error)."""
    from tractive.physics.forces import vehicle_resistance
    from tractive.plausibility import ranges, road_load_findings

    speed = ranges()[vehicle.category].get("road_load_speed_kmh")
    if speed is None:
        return []
    force = float(vehicle_resistance(vehicle, speed / 3.6))
    return road_load_findings(vehicle.category, vehicle.total_mass, force)


def warned(report: ImportReport) -> Vehicle:
    """The report's vehicle, after a :class:`NotImportedWarning` listing what was not imported."""
    if report.not_imported:
        warnings.warn(
            f"{report.vehicle.name}: not imported: " + "; ".join(report.not_imported),
            NotImportedWarning,
            stacklevel=3,
        )
    return report.vehicle
