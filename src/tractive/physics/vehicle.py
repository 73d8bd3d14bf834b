"""The generic vehicle of seed §2.1 (Tab. "generic vehicle" and Fig. 2.1), frozen and validated.

All fields are SI floats; construction also accepts strings with units (``empty_mass="12 t"``).
Presets are TOML files in ``tractive/data/vehicles/`` with their sources.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path
from typing import Any, ClassVar, Literal

import numpy as np
import tomli_w
from pydantic import Field, field_validator, model_validator

from tractive._checks import road_load_least
from tractive._model import Name, TractiveModel
from tractive.errors import ParameterError
from tractive.io import files as _files
from tractive.io.files import read_toml
from tractive.physics import engine as _eng
from tractive.physics import powertrain as _pt
from tractive.physics.adhesion import (
    ADHESION_KEYS,
    AdhesionLaw,
    Drive,
    Surface,
    adhesion_force,
    adhesion_law,
)
from tractive.physics.pairs import parse_pairs
from tractive.physics.vehicle_keys import check_tables, check_vehicle_keys, written_keys
from tractive.plausibility import (
    air_findings,
    battery_findings,
    drivetrain_findings,
    engine_findings,
    vehicle_findings,
    warn_all,
)
from tractive.units import with_unit

Carrier = Literal["diesel", "petrol", "electricity", "hydrogen", "food"]


# ---- derived quantities: the one definition of each, for one vehicle or arrays of variants ----
def total_mass_of(empty_mass: Any, passengers: Any, passenger_mass: Any, cargo_mass: Any) -> Any:
    """Mtot = MV + Npax·Mpax + cargo, kg (seed §2.1, §2.2.1); scalars or arrays."""
    return empty_mass + passengers * passenger_mass + cargo_mass


def equivalent_mass_of(total_mass: Any, rotating_mass_factor: Any) -> Any:
    """ME = (1 + λ)·Mtot, kg (seed §2.3, Tab. 2.3); scalars or arrays."""
    return (1.0 + rotating_mass_factor) * total_mass


def motor_force_limit_of(max_tractive_force: Any) -> Any:
    """The motor (drive-line) force limit FM at the wheel, N: ``max_tractive_force`` where
    given (not None), else inf (no limit but power and adhesion). Scalars, or arrays (``None``
    entries of an object array give inf)."""
    fm = np.asarray(max_tractive_force, dtype=object)
    if fm.ndim == 0:
        value = fm.item()
        return float("inf") if value is None else float(value)
    given = np.array([x is not None for x in fm.reshape(-1)]).reshape(fm.shape)
    return np.where(given, np.where(given, fm, 0.0).astype(float), np.inf)


ROAD_LOAD_FIELDS = ("road_load_a", "road_load_b", "road_load_c")
"""Coast-down coefficients A (N), B (N·s/m), C (N·s²/m²): F = A + B·v + C·v² on the flat."""
DAVIS_FIELDS = ("davis_a_per_mass", "davis_a_per_axle", "davis_b_per_mass", "davis_c")
"""Davis coefficients of a train: F = a_m·Mtot + a_axle·axles + b_m·Mtot·v + c·v² on the flat."""
RESISTANCE_FIELDS = (
    "rolling_coefficient",
    "rolling_coefficient_quadratic",
    "drag_coefficient",
    "frontal_area",
)
"""The fields of the physical description of the resistance, replaced by A, B, C."""


_UNITS: dict[str, str] = {
    "empty_mass": "kg",
    "passenger_mass": "kg",
    "cargo_mass": "kg",
    "max_power": "W",
    "max_tractive_force": "N",
    "power_rise_time": "s",
    "power_rise_floor": "dimensionless",
    "driven_axle_load_share": "dimensionless",
    "centre_of_gravity_height": "m",
    "wheelbase": "m",
    "adhesion_coefficient": "dimensionless",
    "transmission_efficiency": "dimensionless",
    "rolling_coefficient": "dimensionless",
    "rolling_coefficient_quadratic": "s**2/m**2",
    "drag_coefficient": "dimensionless",
    "frontal_area": "m**2",
    "air_density": "kg/m**3",
    "road_load_a": "N",
    "road_load_b": "N*s/m",
    "road_load_c": "N*s**2/m**2",
    "davis_a_per_mass": "N/kg",
    "davis_a_per_axle": "N",
    "davis_b_per_mass": "N*s/(m*kg)",
    "davis_c": "N*s**2/m**2",
    "rotating_mass_factor": "dimensionless",
    "auxiliary_power": "W",
    "line_speed": "m/s",
    "comfort_acceleration": "m/s**2",
    "service_deceleration": "m/s**2",
    "emergency_deceleration": "m/s**2",
    "comfort_jerk": "m/s**3",
    "reaction_time": "s",
    "aggressiveness": "dimensionless",
    "regeneration_share": "dimensionless",
    "regeneration_efficiency": "dimensionless",
    "vehicle_length": "m",
}


AIR_DENSITY = 1.25
"""ρ in kg/m³, the seed's "specific density of the air 1.25kg/m3" (§2.2.2): the default of
``Vehicle.air_density`` and of :func:`tractive.physics.forces.air_drag`."""


def davis_road_load(
    total_mass: Any, axles: Any, a_per_mass: Any, a_per_axle: Any, b_per_mass: Any, c: Any
) -> tuple[Any, Any, Any]:
    """(A N, B N·s/m, C N·s²/m²) of a train's resistance from Davis coefficients:
    A = a_m·Mtot + a_axle·axles, B = b_m·Mtot, C = c, so F = A + B·v + C·v² on the flat.

    The form of W. J. Davis, "The tractive resistance of electric locomotives and cars",
    General Electric Review 29 (1926): per car, R = 1.3·W + 29·n + 0.045·W·V + 0.0005·Af·V² lbf
    (W short tons, n axles, V mi/h, Af ft²; 0.00035 for trailing cars). Scalars or arrays."""
    return (
        a_per_mass * total_mass + a_per_axle * axles,
        b_per_mass * total_mass,
        c,
    )


class Vehicle(TractiveModel):
    """A generic road or rail vehicle with its driver (seed §2.1, Fig. 2.1).

    Masses in kg, power in W, forces in N, speeds in m/s, accelerations in m/s², jerk in m/s³,
    times in s. ``aggressiveness`` D in [0, 1] scales the driver's use of the comfort limits:
    the driver accelerates at ``(0.5 + 0.5 D)·comfort_acceleration``, brakes at
    ``(0.5 + 0.5 D)·service_deceleration`` and changes acceleration at
    ``(0.5 + 0.5 D)·comfort_jerk``; D = 1 (default) uses the full limits.
    """

    _units: ClassVar[dict[str, str]] = _UNITS

    name: Name = "vehicle"
    description: str = ""
    source: str = ""
    category: Literal["road", "rail", "bicycle"] = "road"
    energy_carrier: Carrier = "electricity"
    energy_chain: str = ""  # preset name of the efficiency chain; "" = default for the carrier

    # The field blocks below look alike (duplicate check): one validated field per parameter.
    # masses (seed: MV, Npax, Mpax, Mpay)
    empty_mass: float = Field(gt=0, le=5e6)
    passengers: int = Field(default=0, ge=0, le=100_000)
    capacity_passengers: int = Field(default=0, ge=0, le=100_000)
    passenger_mass: float = Field(default=75.0, ge=0, le=500)
    cargo_mass: float = Field(default=0.0, ge=0, le=5e6)
    rotating_mass_factor: float = Field(default=0.1, ge=0, le=1)

    # propulsion (Pmax, ηT, traction limit)
    max_power: float = Field(gt=0, le=1e8)
    max_tractive_force: float | None = Field(default=None, gt=0, le=1e7)
    transmission_efficiency: float = Field(default=0.9, gt=0, le=1)
    transmission_stages: tuple[tuple[float, float], ...] = ()
    tractive_effort_curve: tuple[tuple[float, float], ...] = ()
    # power rise limit (trips; the microsimulation refuses it): output power at most max(the
    # step before's + Pmax·Δt/τ, floor·Pmax); None: none (FASTSim's transient limit,
    # tractive.drive._kernel_common.power_rise_cap)
    power_rise_time: float | None = Field(default=None, gt=0, le=600)
    power_rise_floor: float = Field(default=0.0, ge=0, le=1)

    # adhesion: traction limit μ(v) × driven-axle load with weight transfer (physics/adhesion.py;
    # None takes the category's default from data/adhesion.toml)
    drive: Drive | None = None
    driven_axle_load_share: float | None = Field(default=None, gt=0, le=1)
    centre_of_gravity_height: float | None = Field(default=None, ge=0, le=20)
    wheelbase: float | None = Field(default=None, gt=0, le=500)
    adhesion_coefficient: float | None = Field(default=None, gt=0, le=2)
    surface: Surface = "dry"

    # resistances (r0, k, cx, S, ρ)
    rolling_coefficient: float = Field(default=0.012, ge=0, le=0.2)
    rolling_coefficient_quadratic: float = Field(default=0.0, ge=0, le=0.01)
    drag_coefficient: float = Field(default=0.5, ge=0, le=5)
    frontal_area: float = Field(default=6.0, ge=0, le=50)
    air_density: float = Field(default=AIR_DENSITY, gt=0, le=2)

    # or the coast-down road load F = A + B·v + C·v² (all three or none; see road_load_of)
    road_load_a: float | None = Field(default=None, ge=0, le=1e7)
    # B may be negative (fitted coast-down curves of some EPA test cars), as long as the road
    # load A + B·v + C·v² stays >= 0 at every speed (checked in _check_road_load)
    road_load_b: float | None = Field(default=None, ge=-1e6, le=1e6)
    road_load_c: float | None = Field(default=None, ge=0, le=1e5)

    # or Davis coefficients (trains): per mass, per axle and the aerodynamic c (davis_road_load)
    axles: int | None = Field(default=None, ge=1, le=2000)
    davis_a_per_mass: float | None = Field(default=None, ge=0, le=1)
    davis_a_per_axle: float | None = Field(default=None, ge=0, le=1e5)
    davis_b_per_mass: float | None = Field(default=None, ge=0, le=1)
    davis_c: float | None = Field(default=None, ge=0, le=1e3)

    auxiliary_power: float = Field(default=0.0, ge=0, le=1e7)

    # usage and driver (VL, aC, aE, JC, TE, D)
    line_speed: float = Field(gt=0, le=150)
    comfort_acceleration: float = Field(default=1.0, gt=0, le=10)
    service_deceleration: float = Field(default=1.0, gt=0, le=10)
    emergency_deceleration: float = Field(default=3.0, gt=0, le=15)
    comfort_jerk: float = Field(default=1.0, gt=0, le=50)
    reaction_time: float = Field(default=1.0, ge=0, le=10)
    aggressiveness: float = Field(default=1.0, ge=0, le=1)

    # regenerative braking (share of braking force done by the motor, ηrec)
    regeneration_share: float = Field(default=0.0, ge=0, le=1)
    regeneration_efficiency: float = Field(default=0.0, ge=0, le=1)

    vehicle_length: float = Field(default=12.0, gt=0, le=2000)
    electric_drive: _pt.DriveTable = None  # [electric_drive] and [battery]: both or none
    battery: _pt.BatteryTable = None  # (tractive.physics.powertrain)
    engine: _eng.EngineTable = None  # [engine] (tractive.physics.engine); not with electric_drive
    hybrid: Literal["series", "parallel"] | None = None  # all three tables (physics.hybrid)

    @field_validator("transmission_stages", mode="before")
    @classmethod
    def _stages(cls, v: Any) -> Any:
        return parse_pairs(
            v, "transmission_stages", ("from", "efficiency"), ("m/s", "dimensionless")
        )

    @field_validator("tractive_effort_curve", mode="before")
    @classmethod
    def _curve(cls, v: Any) -> Any:
        return parse_pairs(v, "tractive_effort_curve", ("speed", "force"), ("m/s", "N"))

    @model_validator(mode="after")
    def _consistency(self) -> Vehicle:
        check_tables(self)
        self._check_road_load()
        if self.power_rise_floor > 0.0 and self.power_rise_time is None:
            raise ParameterError("power_rise_floor", "applies with power_rise_time only")
        check_vehicle_keys(self)
        _pt.check_powertrain(self)
        _ = self.adhesion  # a surface the category has no law for is refused here
        if self.emergency_deceleration < self.service_deceleration:
            raise ValueError(
                "emergency_deceleration: must be >= service_deceleration "
                f"({self.service_deceleration} m/s²)"
            )
        if self.capacity_passengers and self.passengers > self.capacity_passengers:
            raise ValueError(
                f"passengers: must be <= capacity_passengers ({self.capacity_passengers})"
            )
        v = (self.category, self.max_power, self.total_mass, self.empty_mass, self.line_speed)
        air = air_findings(self.air_density)
        warn_all(air, f"vehicle {self.name!r}")
        # a drag area derived from C through an implausible ρ: the density is the finding
        derived = air and self.road_load_coefficients is not None
        warn_all(vehicle_findings(*v, 0.0 if derived else self.drag_area), f"vehicle {self.name!r}")
        warn_all(drivetrain_findings(self.transmission_efficiency), f"vehicle {self.name!r}")
        bat = self.battery
        if bat is not None:
            draw = bat.discharge_power or self.max_power / self.transmission_efficiency
            found = battery_findings(
                bat.nominal_voltage, bat.pack_resistance, draw, bat.resistance is not None
            )
            warn_all(found, f"vehicle {self.name!r}")
        eng = self.engine
        if eng is not None:
            w = eng.willans_efficiency
            effs = [w] if w is not None else [e for _, e in eng.efficiency_map[1:]]
            if effs:  # the default maps (no map given) are FASTSim's own
                warn_all(engine_findings(effs, w is not None), f"vehicle {self.name!r}")
        return self

    def _check_davis(self) -> None:
        """Davis coefficients: not with A, B, C nor with r0, k, cx, S given; a per-axle term
        needs the number of axles."""
        davis = [n for n in DAVIS_FIELDS if getattr(self, n) is not None]
        if not davis:
            return
        other = [n for n in (*ROAD_LOAD_FIELDS, *RESISTANCE_FIELDS) if n in self.model_fields_set]
        if other:
            raise ParameterError(
                other[0],
                f"{', '.join(other)} not used with the Davis coefficients "
                f"({', '.join(davis)}): give one description of the resistance",
            )
        if self.davis_a_per_mass is None and self.davis_a_per_axle is None:
            raise ParameterError(
                "davis_a_per_mass",
                "the Davis resistance needs its constant term: davis_a_per_mass and/or "
                "davis_a_per_axle (with axles)",
            )
        if self.davis_a_per_axle is not None and self.axles is None:
            raise ParameterError("axles", "davis_a_per_axle needs the number of axles (>= 1)")

    def _check_road_load(self) -> None:
        """A, B, C all given or none; with them, r0, k, cx and S must not be given too (not even
        at their default values: a given value that is not used would be a silent surprise)."""
        self._check_davis()
        abc = {n: getattr(self, n) for n in ROAD_LOAD_FIELDS}
        given = [n for n, x in abc.items() if x is not None]
        if not given:
            return
        if len(given) < 3:
            missing = [n for n in ROAD_LOAD_FIELDS if n not in given]
            raise ParameterError(
                missing[0],
                "the coast-down road load needs all of road_load_a, road_load_b and "
                f"road_load_c (missing {', '.join(missing)})",
            )
        a, b, c = self.road_load_a, self.road_load_b, self.road_load_c
        assert a is not None and b is not None and c is not None
        least = float(road_load_least(a, b, c))
        if b < 0.0 and least < 0.0:
            shown = f"{least:.6g} N" if np.isfinite(least) else "-inf"
            raise ParameterError(
                "road_load_b",
                f"a negative B ({b:.6g} N·s/m) makes the road load A + B·v + C·v² negative "
                f"at some speed (least value {shown}); allowed: B >= -2·sqrt(A·C)",
            )
        clash = [n for n in RESISTANCE_FIELDS if n in self.model_fields_set]
        if clash:
            raise ParameterError(
                clash[0],
                f"{', '.join(clash)} not used with the coast-down road load "
                "road_load_a/b/c: give one description of the resistance",
            )

    # ---- derived quantities -------------------------------------------------------------
    @property
    def has_davis(self) -> bool:
        """True when the resistance is given as Davis coefficients."""
        return any(getattr(self, n) is not None for n in DAVIS_FIELDS)

    @property
    def has_road_load(self) -> bool:
        """True when the resistance is given as A, B, C: coast-down or Davis coefficients."""
        return self.road_load_a is not None or self.has_davis

    @property
    def road_load_coefficients(self) -> tuple[float, float, float] | None:
        """(A N, B N·s/m, C N·s²/m²) of F = A + B·v + C·v² on the flat: the coast-down
        coefficients, or the Davis coefficients at this vehicle's mass and axles
        (:func:`davis_road_load`); None for the r0, k, cx, S description."""
        if self.has_davis:
            return davis_road_load(
                self.total_mass,
                self.axles or 0,
                self.davis_a_per_mass or 0.0,
                self.davis_a_per_axle or 0.0,
                self.davis_b_per_mass or 0.0,
                self.davis_c or 0.0,
            )
        if self.road_load_a is None or self.road_load_b is None or self.road_load_c is None:
            return None
        return self.road_load_a, self.road_load_b, self.road_load_c

    @property
    def drag_area(self) -> float:
        """cx·S, m²: given, or C/(½·ρ) from the coast-down or Davis coefficient C."""
        abc = self.road_load_coefficients
        if abc is not None:
            return abc[2] / (0.5 * self.air_density)
        return self.drag_coefficient * self.frontal_area

    @property
    def payload_mass(self) -> float:
        """Mpay = Npax·Mpax + cargo, kg (seed §2.1)."""
        return self.passengers * self.passenger_mass + self.cargo_mass

    @property
    def total_mass(self) -> float:
        """Mtot = MV + Mpay, kg (seed §2.2.1; :func:`total_mass_of`)."""
        return float(
            total_mass_of(self.empty_mass, self.passengers, self.passenger_mass, self.cargo_mass)
        )

    @property
    def equivalent_mass(self) -> float:
        """ME = (1 + λ)·Mtot, kg (seed §2.3, Tab. 2.3; :func:`equivalent_mass_of`)."""
        return float(equivalent_mass_of(self.total_mass, self.rotating_mass_factor))

    @property
    def adhesion(self) -> AdhesionLaw:
        """The adhesion law (μ(v), driven share, weight transfer) with the category's defaults
        for the fields not given (:func:`tractive.physics.adhesion.adhesion_law`)."""
        return adhesion_law(
            self.category,
            self.surface,
            self.drive,
            self.driven_axle_load_share,
            self.centre_of_gravity_height,
            self.wheelbase,
            self.adhesion_coefficient,
        )

    @property
    def tractive_force_limit(self) -> float:
        """Force limit at the wheel when starting on the flat, N: the smaller of the motor
        force limit ``max_tractive_force`` (none when not given) and the adhesion limit
        (:func:`tractive.physics.adhesion.adhesion_force` at v = 0). It keeps FT = ηT·P/v
        finite at v = 0."""
        fa = float(adhesion_force(self.adhesion, self.total_mass, 0.0))
        return min(float(motor_force_limit_of(self.max_tractive_force)), fa)

    def kernel_fields(self) -> dict[str, Any]:
        """The fields the packing (:mod:`tractive.physics.records`) reads: the model's fields
        and the resolved adhesion law (``adh_*``)."""
        return {
            **self.model_dump(),
            **dict(zip(ADHESION_KEYS, self.adhesion, strict=True)),
            "curve_k": 1.0 if self.category == "rail" else 0.0,
        }

    def stage_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """Transmission stages as (start speeds m/s, efficiencies)."""
        if self.transmission_stages:
            a = np.array(self.transmission_stages, dtype=float)
            return a[:, 0].copy(), a[:, 1].copy()
        return np.zeros(1), np.array([self.transmission_efficiency])

    def curve_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """Tabulated tractive effort F(v) as (speeds m/s, forces N); empty when not given."""
        if self.tractive_effort_curve:
            a = np.array(self.tractive_effort_curve, dtype=float)
            return a[:, 0].copy(), a[:, 1].copy()
        return np.zeros(0), np.zeros(0)

    def with_passengers(self, passengers: int) -> Vehicle:
        """A copy with another occupancy."""
        return self.replace(passengers=passengers)

    # ---- files --------------------------------------------------------------------------
    @classmethod
    def from_toml(cls, path: str | Path) -> Vehicle:
        """Load a vehicle from a TOML file; quantities may carry units (``"12 t"``)."""
        data, text = read_toml(path, "vehicle")
        return cls.from_dict(data, where=str(Path(path)), text=text)

    def to_toml(self, path: str | Path | None = None) -> str:
        """TOML text with explicit SI units; written to ``path`` when given."""
        data: dict[str, Any] = {}
        for key, value in written_keys(self, self.model_dump()).items():
            if self.has_road_load and key in RESISTANCE_FIELDS:
                continue  # not used (and not allowed) beside A, B, C
            if (value is None or (isinstance(value, tuple) and not value)) or (
                self.electric_drive is not None and key.startswith("regeneration_")
            ):
                continue  # regeneration_*: not used (nor allowed) beside the powertrain
            unit = _UNITS.get(key)
            if isinstance(value, dict):
                data[key] = _pt.table_of(getattr(self, key))
            elif key == "transmission_stages":
                data[key] = [{"from": f"{v} m/s", "efficiency": e} for v, e in value]
            elif key == "tractive_effort_curve":
                data[key] = [{"speed": f"{v} m/s", "force": f"{f} N"} for v, f in value]
            else:
                data[key] = with_unit(value, unit)
        text = tomli_w.dumps(data)
        if path is not None:
            Path(path).write_text(text, encoding="utf-8")
        return text


# ---- presets ------------------------------------------------------------------------------
# Look-alike of drive.route's preset functions (duplicate check): the rules are in io.files.
def preset_names() -> list[str]:
    """Names of the built-in vehicle presets (``tractive/data/vehicles``)."""
    return _files.preset_names("vehicles")


@cache
def preset(name: str) -> Vehicle:
    """A built-in vehicle preset by name (see :func:`preset_names`)."""
    return _files.preset_model(Vehicle.from_dict, "vehicle", "vehicles", name, "preset")


def load_vehicle(spec: str | Path | Vehicle) -> Vehicle:
    """A vehicle from a preset name, a TOML path, or a :class:`Vehicle` (returned as is)."""
    vehicle: Vehicle = _files.load_spec(
        spec, Vehicle, preset, {".toml": Vehicle.from_toml}, Vehicle.from_toml, field="vehicle"
    )
    return vehicle
