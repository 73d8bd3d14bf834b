"""The line microsimulation's descriptions: frozen, validated dataclasses (seed §2.5.2).

A :class:`Scenario` describes the line (an open :class:`~tractive.drive.route.Route` or a closed
ring), the vehicle classes with their control laws (:class:`VehicleClass`), the demand
(:class:`Demand`), traffic lights (:class:`TrafficLight`), detectors and the run (duration,
dt). Quantities are SI numbers, strings with units or pint Quantities. Scenario files are read
into these by :mod:`tractive.microsim.schema`; :mod:`tractive.microsim.build` turns them into
the kernel's arrays.
"""

from __future__ import annotations

import itertools
import math
import warnings
from dataclasses import dataclass
from typing import Literal

import numpy as np

from tractive._checks import check_name, check_range
from tractive.drive.route import Route
from tractive.errors import ParameterError, RoundedInputWarning
from tractive.microsim import layout as M
from tractive.microsim.checks import (
    blocks_stop_trains,
    demand_keys_used,
    light_offsets,
    lights_reachable,
    stations_served,
    traces_within_limits,
)
from tractive.physics.vehicle import Vehicle, load_vehicle
from tractive.plausibility import control_findings, demand_findings, warn_all
from tractive.traffic.signalling import default
from tractive.units import convert_fields

Law = Literal["driver", "timetable", "fixed-block", "cbtc", "trace"]
LAW_CODES = {
    "driver": M.LAW_DRIVER,
    "timetable": M.LAW_TIMETABLE,
    "fixed-block": M.LAW_FIXED_BLOCK,
    "cbtc": M.LAW_CBTC,
    "trace": M.LAW_TRACE,
}


def _positive(name: str, value: float, allow_zero: bool = False, unit: str = "") -> float:
    """``value`` (SI, ``unit`` for the message) > 0, or >= 0 with ``allow_zero``."""
    return float(check_range(value, name, low=0.0, low_open=not allow_zero, unit=unit))


_CLASS_UNITS = {
    "reaction_time": "s",
    "emergency_deceleration": "m/s**2",
    "failure_deceleration": "m/s**2",
    "comfort_time": "s",
    "comfort_deceleration": "m/s**2",
    "min_gap": "m",
    "sighting_margin": "m",
    "entry_speed": "m/s",
}
"""SI units of the :class:`VehicleClass` fields that are quantities (strings and pint
Quantities are converted, numbers are SI); likewise for the other descriptions below."""
_DEMAND_UNITS = {
    "flow": "1/s",
    "start": "s",
    "headway": "s",
    "departures": "s",
    "initial_speed": "m/s",
    "initial_gap": "m",
}
_LIGHT_UNITS = {"position": "m", "red": "s", "green": "s", "offset": "s"}
_SCENARIO_UNITS = {
    "duration": "s",
    "dt": "s",
    "detectors": "m",
    "interval": "s",
    "block_length": "m",
}


@dataclass(frozen=True)
class VehicleClass:
    """A class of vehicles and its control law (seed §2.5.2).

    law : ``driver`` (car driver, law 1), ``timetable`` (bus/tram: law 1 on sight plus stops
        and schedule, law 2), ``fixed-block`` (trains, law 3), ``cbtc`` (automated / moving
        block: brick wall with a short system delay, law 4) or ``trace`` (a prescribed
        acceleration a(t): ``trace`` = ((t0, a0), (t1, a1), ...), piecewise constant; for
        lead vehicles of experiments).
    reaction_time : TE, s (system delay for cbtc); default the vehicle's.
    emergency_deceleration : aE used in the safe distance, m/s²; default the vehicle's (it may
        not exceed what the vehicle can do).
    failure_deceleration : aF assumed for the leader, m/s² (inf = brick wall); default aE for
        ``driver``, inf for ``timetable`` and ``cbtc``.
    comfort_time, comfort_deceleration : TC, aC of Eq. 2.7 (None: no comfort criterion).
    min_gap : standstill gap, m. sighting_margin : LE for fixed block, m (default the seed's
        150 m, ``data/rail_signalling.toml``, as ``tractive capacity rail``).
    automatic_brake : fixed block: automatic train protection applies the emergency brake when
        the service brake no longer suffices to stop before a red signal.
    share : share of the demand (mixes of classes). entry_speed : m/s (default line speed).
    """

    name: str
    vehicle: Vehicle  # or a preset name or vehicle file (loaded on construction)
    law: Law = "driver"
    reaction_time: float | None = None
    emergency_deceleration: float | None = None
    failure_deceleration: float | None = None
    comfort_time: float = 0.0
    comfort_deceleration: float | None = None
    min_gap: float = 0.0
    sighting_margin: float | None = None
    share: float = 1.0
    entry_speed: float | None = None
    trace: tuple[tuple[float, float], ...] = ()
    automatic_brake: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "name", check_name(self.name, "classes.name"))
        if not isinstance(self.vehicle, Vehicle):  # a preset name or file, as everywhere
            object.__setattr__(self, "vehicle", load_vehicle(self.vehicle))
        convert_fields(self, _CLASS_UNITS)  # quantities with units, as everywhere
        if self.law not in LAW_CODES:
            raise ParameterError("law", f"must be one of {', '.join(LAW_CODES)} (got {self.law!r})")
        ae = self.aE
        if ae > self.vehicle.emergency_deceleration + 1e-12:
            raise ParameterError(
                "emergency_deceleration",
                f"must be <= the vehicle's {self.vehicle.emergency_deceleration} m/s² (got {ae})",
            )
        _positive("emergency_deceleration", ae, unit="m/s²")
        if not self.aF > 0:
            raise ParameterError("failure_deceleration", f"must be in (0, inf] (got {self.aF})")
        _positive("reaction_time", self.TE, allow_zero=True, unit="s")
        _positive("comfort_time", self.comfort_time, allow_zero=True, unit="s")
        if self.comfort_deceleration is not None:
            _positive("comfort_deceleration", self.comfort_deceleration, unit="m/s²")
        _positive("min_gap", self.min_gap, allow_zero=True, unit="m")
        if self.sighting_margin is not None:
            _positive("sighting_margin", self.sighting_margin, allow_zero=True, unit="m")
        _positive("share", self.share)
        if self.entry_speed is not None:
            _positive("entry_speed", self.entry_speed, allow_zero=True, unit="m/s")
            if self.entry_speed > self.vehicle.line_speed:
                raise ParameterError(
                    "entry_speed",
                    f"must be <= the vehicle's line_speed {self.vehicle.line_speed * 3.6:.4g} km/h "
                    f"(got {self.entry_speed * 3.6:.4g} km/h; it would enter at its line speed)",
                )
        if self.comfort_time and self.comfort_deceleration is None:
            raise ParameterError(
                "comfort_time", "needs comfort_deceleration (the comfort term uses both)"
            )
        train_only = {"sighting_margin": self.sighting_margin is not None,
                      "automatic_brake": self.automatic_brake}  # fmt: skip
        for name, given in train_only.items():
            if given and self.law != "fixed-block":
                raise ParameterError(
                    name, f"is used with law = fixed-block only (got law = {self.law})"
                )
        if self.law == "trace":
            if not self.trace:
                raise ParameterError("trace", "a trace class needs ((t0, a0), (t1, a1), ...)")
            ts = [t for t, _ in self.trace]
            if any(b <= a for a, b in itertools.pairwise(ts)):
                raise ParameterError("trace", "times must increase")
        warn_all(control_findings(self.TE, self.aE), f"class {self.name!r}")

    @property
    def TE(self) -> float:
        """Reaction time / system delay, s."""
        return self.vehicle.reaction_time if self.reaction_time is None else self.reaction_time

    @property
    def LE(self) -> float:
        """Sighting margin of a fixed block, m: given, or the signalling default."""
        if self.sighting_margin is None:
            return float(default("sighting_margin"))
        return self.sighting_margin

    @property
    def aE(self) -> float:
        """Emergency deceleration in the safe distance, m/s²."""
        if self.emergency_deceleration is None:
            return self.vehicle.emergency_deceleration
        return self.emergency_deceleration

    @property
    def aF(self) -> float:
        """Assumed failure deceleration of the leader, m/s²."""
        if self.failure_deceleration is not None:
            return self.failure_deceleration
        return self.aE if self.law == "driver" else float("inf")

    def law_record(self) -> np.void:
        """The kernel's LAW record of this class (the fields derived for the step dt are set
        by :func:`tractive.microsim.build.pack_laws`)."""
        if self.entry_speed is not None:
            entry = self.entry_speed
        else:  # timetabled vehicles depart from the origin stop; others enter at line speed
            entry = 0.0 if self.law == "timetable" else self.vehicle.line_speed
        rec = np.zeros(1, dtype=M.LAW)[0]
        for name, value in (
            ("kind", LAW_CODES[self.law]), ("te", self.TE), ("ae", self.aE), ("af", self.aF),
            ("tc", self.comfort_time), ("ac", self.comfort_deceleration or 0.0),
            ("min_gap", self.min_gap), ("length", self.vehicle.vehicle_length),
            ("sight", self.LE), ("stops", self.law == "timetable"),
            ("entry_speed", entry), ("atp", self.automatic_brake),
        ):  # fmt: skip
            rec[name] = value
        return rec


@dataclass(frozen=True)
class Demand:
    """Who enters the line, and when.

    kind : ``platoon`` (``vehicles`` placed at t = 0 from the origin on, or evenly on a ring, at
        ``initial_speed`` and their equilibrium gap unless ``initial_gap`` is given), ``flow``
        (entries at ``flow`` veh/s with ``headways`` constant or poisson, seeded), ``max`` (as
        fast as the spacing law allows) or ``timetable`` (``departures`` times, or ``vehicles``
        every ``headway`` s from ``start``).
    class_sequence : class index of each vehicle in entry order (repeated when shorter);
        without it classes are drawn by their ``share``.
    """

    kind: Literal["platoon", "flow", "max", "timetable"] = "max"
    vehicles: int | None = None
    flow: float = 0.0
    headways: Literal["constant", "poisson"] = "constant"
    seed: int | None = None
    start: float = 0.0
    headway: float = 0.0
    departures: tuple[float, ...] = ()
    initial_speed: float = 0.0
    initial_gap: float | None = None
    class_sequence: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        convert_fields(self, _DEMAND_UNITS)
        if any(c < 0 for c in self.class_sequence):
            raise ParameterError("demand.class_sequence", "class indices must be >= 0")
        if self.kind not in ("platoon", "flow", "max", "timetable"):
            raise ParameterError("demand.kind", "must be platoon, flow, max or timetable")
        if self.vehicles is not None and not (0 <= self.vehicles <= 50_000_000):
            raise ParameterError("demand.vehicles", f"must be in [0, 5e7] (got {self.vehicles})")
        if self.kind == "flow":
            _positive("demand.flow", self.flow, unit="veh/s")
            warn_all(demand_findings(self.flow), "demand")
        if self.headways not in ("constant", "poisson"):
            raise ParameterError("demand.headways", "must be constant or poisson")
        _positive("demand.start", self.start, allow_zero=True, unit="s")
        _positive("demand.initial_speed", self.initial_speed, allow_zero=True, unit="m/s")
        if self.initial_gap is not None:
            _positive("demand.initial_gap", self.initial_gap, allow_zero=True, unit="m")
        if self.kind == "timetable" and not self.departures:
            _positive("demand.headway", self.headway, unit="s")
        if any(b < a for a, b in zip(self.departures, self.departures[1:], strict=False)):
            raise ParameterError("demand.departures", "must not decrease")
        self._check_unused()
        if self.departures and self.departures[0] < 0.0:
            raise ParameterError(
                "demand.departures", f"must be >= 0 s (got {self.departures[0]:g} s)"
            )
        if self.seed is not None and not (0 <= self.seed < 2**63):
            raise ParameterError(
                "demand.seed", f"must be an integer in [0, 2^63) (got {self.seed})"
            )

    def _check_unused(self) -> None:
        """A key the demand's kind does not use (:data:`UNUSED_DEMAND`) is an error, as are a
        timetable's departures beside its headway and a seed with constant headways: such a
        key would be ignored without a word."""
        defaults = {"flow": 0.0, "headway": 0.0, "seed": None, "departures": (),
                    "initial_speed": 0.0, "headways": "constant", "start": 0.0,
                    "initial_gap": None}  # fmt: skip
        for key in UNUSED_DEMAND[self.kind]:
            if getattr(self, key) != defaults[key]:
                raise ParameterError(f"demand.{key}", f"is not used with kind = {self.kind}")
        if self.kind == "timetable" and self.departures and self.headway:
            raise ParameterError("demand.headway", "give either departures or a headway, not both")
        if self.kind == "flow" and self.headways == "constant" and self.seed is not None:
            raise ParameterError("demand.seed", "is not used with constant headways")


UNUSED_DEMAND = {
    "platoon": ("flow", "headway", "seed", "departures", "headways", "start"),
    "flow": ("headway", "departures", "initial_speed", "initial_gap"),
    "max": ("flow", "headway", "seed", "departures", "initial_speed", "headways",
            "initial_gap"),
    "timetable": ("flow", "seed", "headways", "initial_gap"),
}  # fmt: skip
"""The [demand] keys each kind does not use (a key given there would be ignored)."""

MAX_ASPECTS = 8
"""Most signal aspects of a fixed block: railways use 2-4 (seed §2.5.5, Fig. 2.20: 3), a few
high-density lines 5-6 (e.g. the 4- and 5-aspect lines of British and French railways)."""


@dataclass(frozen=True)
class TrafficLight:
    """A fixed-time signal at ``position`` (m): red for ``red`` s, then green for ``green`` s,
    starting red at ``offset`` s."""

    position: float
    red: float
    green: float
    offset: float = 0.0

    def __post_init__(self) -> None:
        convert_fields(self, _LIGHT_UNITS)
        _positive("lights.position", self.position, allow_zero=True, unit="m")
        _positive("lights.red", self.red, unit="s")
        _positive("lights.green", self.green, unit="s")
        if not np.isfinite(self.offset):
            raise ParameterError("lights.offset", "must be finite")

    def phases(self, t_end: float, t_start: float = 0.0) -> list[tuple[float, float, bool]]:
        """Phases over [t_start, t_end] [s] as (start, end, red) intervals, clipped to that
        window: red for ``red`` s from ``offset + k·(red + green)``, then green for ``green`` s
        (the rule of the kernel, ``(t − offset) mod cycle < red``)."""
        cycle = self.red + self.green
        t = self.offset + cycle * math.floor((t_start - self.offset) / cycle)
        out: list[tuple[float, float, bool]] = []
        while t < t_end:
            for duration, red in ((self.red, True), (self.green, False)):
                a, b = max(t, t_start), min(t + duration, t_end)
                if b > a:
                    out.append((a, b, red))
                t += duration
        return out


@dataclass(frozen=True)
class Scenario:
    """A microsimulation scenario. ``route`` is the line; ``ring=True`` closes it into a ring of
    circumference ``route.length`` (stops are then ignored)."""

    route: Route
    classes: tuple[VehicleClass, ...]
    demand: Demand
    duration: float
    dt: float = 0.5
    ring: bool = False
    lights: tuple[TrafficLight, ...] = ()
    detectors: tuple[float, ...] = ()
    sections: tuple[tuple[float, float], ...] = ()
    interval: float = 60.0
    block_length: float | None = None
    aspects: int | None = None
    trajectories: bool = False
    trajectory_every: int = 10
    name: str = "scenario"

    def __post_init__(self) -> None:
        object.__setattr__(self, "name", check_name(self.name))
        convert_fields(self, _SCENARIO_UNITS)
        if not self.classes:
            raise ParameterError("classes", "a scenario needs at least one vehicle class")
        names = [c.name for c in self.classes]
        if len(set(names)) != len(names):
            raise ParameterError("classes", f"class names must be unique (got {names})")
        _positive("duration", self.duration, unit="s")
        if not (1e-3 <= self.dt <= 10):
            raise ParameterError("dt", f"must be in [0.001, 10] s (got {self.dt})")
        _positive("interval", self.interval, unit="s")
        if self.duration / self.dt > 1e8:
            raise ParameterError("duration", "more than 1e8 steps: use a larger dt")
        self._whole_steps()
        for i, c in enumerate(self.classes):
            if c.law in ("driver", "cbtc", "timetable") and c.TE < self.dt - 1e-12:
                raise ParameterError(
                    f"classes[{i}].reaction_time",
                    f"of class {c.name} must be >= dt = {self.dt} s (got {c.TE}); the update "
                    "itself has one step of delay",
                )
        for d in self.detectors:  # (at 0 m it counted none: vehicles enter there)
            if not (0 < d <= self.route.length):
                raise ParameterError(
                    "detectors",
                    f"must be within (0, {self.route.length:g}] m: vehicles enter at 0 m (got "
                    f"{d:g} m)",
                )
        for a, b in self.sections:
            if not (0 <= a < b <= self.route.length):
                raise ParameterError("sections", f"need 0 <= start < end <= {self.route.length} m")
        for i, lt in enumerate(self.lights):
            if lt.position > self.route.length:
                raise ParameterError(f"lights[{i}].position",
                                     f"must be <= {self.route.length} m")  # fmt: skip
            for name in ("red", "green"):  # the lights are looked at once a step
                if getattr(lt, name) < self.dt - 1e-12:
                    raise ParameterError(
                        f"lights[{i}].{name}",
                        f"must be >= dt = {self.dt:g} s (got {getattr(lt, name):g} s)",
                    )
        lights_reachable(self)
        traces_within_limits(self)
        stations_served(self)
        light_offsets(self)
        demand_keys_used(self)
        n = self.n_aspects
        if int(n) != n or not 2 <= n <= MAX_ASPECTS:
            raise ParameterError("aspects", f"must be an integer in [2, {MAX_ASPECTS}] (got {n})")
        trains = any(c.law == "fixed-block" for c in self.classes)
        for name in ("aspects", "block_length"):
            if getattr(self, name) is not None and not trains:
                raise ParameterError(
                    name, "is used by classes with law = fixed-block only (this scenario has none)"
                )
        if self.block_length is not None:
            _positive("block_length", self.block_length, unit="m")
            blocks_stop_trains(self)
        elif n == 2 and trains:
            raise ParameterError("block_length", "must be given with 2 aspects (stop / clear)")
        if not (1 <= self.trajectory_every <= 1e9):
            raise ParameterError(
                "trajectory_every", f"must be in [1, 1e9] steps (got {self.trajectory_every})"
            )
        if self.interval < self.dt - 1e-12:
            raise ParameterError(
                "interval",
                f"must be >= dt = {self.dt:g} s (got {self.interval:g} s): the detectors count "
                "once a step",
            )
        if self.ring and self.demand.kind != "platoon":
            raise ParameterError("demand.kind", "a ring needs a platoon (vehicles placed at t = 0)")
        if self.ring and self.demand.initial_gap is not None:
            raise ParameterError(
                "demand.initial_gap", "is not used on a ring (the vehicles are spread evenly)"
            )

    def _whole_steps(self) -> None:
        """The run takes whole steps of dt: a duration that is not a whole number of them is
        rounded to the nearest (at least one step) and the run says so; its flows, counts and
        detector intervals are those of the rounded duration (before, 1 s at dt = 0.3 s ran
        0.9 s without a word)."""
        steps = self.duration / self.dt
        n = max(1, round(steps))
        if abs(steps - n) > 1e-9 * max(1.0, steps):
            rounded = n * self.dt
            warnings.warn(
                f"duration: {self.duration:g} s is not a whole number of steps of dt = "
                f"{self.dt:g} s; {n} step{'s' if n > 1 else ''} ({rounded:g} s) simulated",
                RoundedInputWarning,
                stacklevel=4,
            )
            object.__setattr__(self, "duration", rounded)

    @property
    def n_aspects(self) -> int:
        """Signal aspects n of the fixed blocks: given, or 3 (seed Fig. 2.20)."""
        return 3 if self.aspects is None else self.aspects

    @property
    def effective_block_length(self) -> float:
        """LB (m): given (required with n = 2 aspects), or the braking distance at the line
        speed of the fixed-block class spread over n − 2 blocks (seed §2.5.5); 0 without
        fixed-block classes."""
        if self.block_length is not None:
            return self.block_length
        fb = [c for c in self.classes if c.law == "fixed-block"]
        if not fb:
            return 0.0
        vmax = max(min(c.vehicle.line_speed, float(self.route.speed_limits.max())) for c in fb)
        ae = min(c.aE for c in fb)
        return vmax * vmax / (2.0 * ae * (self.n_aspects - 2))
