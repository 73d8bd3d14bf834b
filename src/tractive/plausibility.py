"""Plausibility of vehicle data: warn when a value lies far outside what real vehicles have.

The ranges, by vehicle kind, and the vehicles they were taken from are in
``tractive/data/plausibility.toml``. A value outside its range is allowed (a study may explore it)
but raises a :class:`~tractive.errors.PlausibilityWarning` that names the field, the value and the
range in the units engineers use (W/kg, km/h, t, m²); the command line shows it as one line.
"""

from __future__ import annotations

import tomllib
import warnings
from collections.abc import Sequence
from functools import cache
from importlib import resources
from typing import Any

from tractive.constants import STANDARD_GRAVITY
from tractive.errors import PlausibilityWarning


@cache
def ranges() -> dict[str, dict[str, Any]]:
    """The plausible ranges by kind (``road``, ``rail``, ``bicycle``, ``control``, ``engine``)."""
    text = (resources.files("tractive") / "data" / "plausibility.toml").read_text("utf-8")
    return tomllib.loads(text)


def _outside(name: str, value: float, lo: float, hi: float, unit: str, what: str) -> str | None:
    if lo <= value <= hi:
        return None
    u = f" {unit}" if unit else ""
    return f"{name}: {value:.4g}{u} is far outside the range of {what} ({lo:g}-{hi:g}{u})"


def vehicle_findings(
    category: str,
    max_power: float,
    total_mass: float,
    empty_mass: float,
    line_speed: float,
    drag_area: float,
) -> list[str]:
    """One message per value of a vehicle outside its kind's range (SI inputs)."""
    r = ranges()[category]
    kind = f"{category} vehicles"
    checks = [
        ("max_power/total_mass", max_power / total_mass, "power_per_mass_w_per_kg", "W/kg"),
        ("line_speed", line_speed * 3.6, "line_speed_kmh", "km/h"),
        ("empty_mass", empty_mass / 1000.0, "empty_mass_t", "t"),
        ("drag_coefficient*frontal_area", drag_area, "drag_area_m2", "m²"),
    ]
    out = []
    for name, value, key, unit in checks:
        if key == "drag_area_m2" and value == 0.0:
            continue  # no air drag at all: a deliberate model choice (e.g. validation runs)
        lo, hi = r[key]
        msg = _outside(name, value, lo, hi, unit, kind)
        if msg:
            out.append(msg)
    return out


def road_load_findings(category: str, total_mass: float, road_load: float) -> list[str]:
    """A message when a vehicle's road load ``road_load`` (N, on flat ground without wind at
    ``road_load_speed_kmh`` of its kind: A + B·v + C·v², or r0·Mtot·g + ½·ρ·cx·S·v²) per its
    weight Mtot·g (``total_mass`` kg) lies below ``road_load_per_weight_min``: zero or far below
    any real vehicle's, most often a coast-down row of zeros. Kinds without the bound
    (rail, bicycles) are not checked."""
    r = ranges()[category]
    if "road_load_per_weight_min" not in r:
        return []
    low, speed = r["road_load_per_weight_min"], r["road_load_speed_kmh"]
    share = road_load / (total_mass * STANDARD_GRAVITY)
    if share >= low:
        return []
    return [
        f"road load: {road_load:.4g} N at {speed:g} km/h is {share:.3g} of the weight, far "
        f"below any {category} vehicle's ({low:g} and more; cars 0.014-0.027): check A, B, C "
        "(or rolling_coefficient, drag_coefficient·frontal_area)"
    ]


def control_findings(reaction_time: float, emergency_deceleration: float) -> list[str]:
    """One message per control-law parameter outside the known range (SI inputs)."""
    r = ranges()["control"]
    out = []
    for name, value, key, unit in (
        ("reaction_time", reaction_time, "reaction_time_s", "s"),
        ("emergency_deceleration", emergency_deceleration, "emergency_deceleration_mps2", "m/s²"),
    ):
        lo, hi = r[key]
        msg = _outside(name, value, lo, hi, unit, "drivers and train control systems")
        if msg:
            out.append(msg)
    return out


def demand_findings(flow: float) -> list[str]:
    """A message when an entry flow (veh/s) exceeds what any lane carries."""
    lo, hi = ranges()["demand"]["flow_veh_per_h"]
    msg = _outside("demand.flow", flow * 3600.0, lo, hi, "veh/h", "flows one lane carries")
    return [msg] if msg else []


def battery_findings(voltage: float, resistance: float, power: float, given: bool) -> list[str]:
    """A message when a battery of open-circuit voltage ``voltage`` (V, nominal) and internal
    resistance ``resistance`` (Ω; ``given`` False: the default) cannot deliver ``power`` (W,
    what its drive may draw): a source of resistance R delivers at most Voc²/4R (at half its
    voltage; beyond, a larger current gives less power). Such a pack limits the drive silently,
    e.g. the energy-cell default resistance taken for a small hybrid pack. (Large losses short
    of that limit are not flagged: real packs lose 10-15 % at their peak power.)"""
    most = voltage * voltage / (4.0 * resistance)
    if power <= most:
        return []
    origin = "battery.resistance" if given else "the default battery.resistance"
    fix = "" if given else ": give the pack's own resistance"
    return [
        f"{origin} {resistance:.4g} ohm lets the {voltage:.4g} V pack deliver at most "
        f"Voc²/4R = {most / 1e3:.4g} kW, below the {power / 1e3:.4g} kW its drive may draw{fix}"
    ]


def air_findings(air_density: float) -> list[str]:
    """A message when the air density ρ lies outside what air on the ground has (kg/m³)."""
    lo, hi = ranges()["air"]["air_density_kg_per_m3"]
    msg = _outside("air_density", air_density, lo, hi, "kg/m³", "air at ground level")
    return [msg] if msg else []


def drivetrain_findings(transmission_efficiency: float) -> list[str]:
    """A message when the transmission efficiency ηT lies below what drivetrains have."""
    low = ranges()["drivetrain"]["transmission_efficiency_min"]
    if transmission_efficiency >= low:
        return []
    return [
        f"transmission_efficiency: {transmission_efficiency:.4g} is far below any drivetrain's "
        f"({low:g} and more; 0.92-0.98 for cars): the motor's energy is 1/ηT times the wheel's"
    ]


def engine_findings(efficiencies: Sequence[float], willans: bool) -> list[str]:
    """Messages when an engine's efficiencies lie outside what engines reach: the peak of the
    map (or the Willans internal efficiency, ``willans`` True) outside ``peak_efficiency``, or a
    map point above zero power below ``low_load_efficiency_min`` (``efficiencies``: the map's
    values from its second point on, or the one Willans efficiency). Such an engine burns a
    fuel a real one never would (an efficiency of 1e-6 asks for 10⁶ times the work in fuel)."""
    r = ranges()["engine"]
    lo, hi = r["peak_efficiency"]
    name = "engine.willans_efficiency" if willans else "engine.efficiency_map peak"
    out = []
    msg = _outside(name, max(efficiencies), lo, hi, "", "combustion engines")
    if msg:
        out.append(msg)
    low = r["low_load_efficiency_min"]
    if not willans and min(efficiencies) < low:
        out.append(
            f"engine.efficiency_map: an efficiency of {min(efficiencies):.4g} above zero power "
            f"is far below any engine's ({low:g} and more; 0 is allowed at zero power only)"
        )
    return out


def warn_all(messages: list[str], subject: str) -> None:
    """Issue one :class:`PlausibilityWarning` per message, prefixed with ``subject``."""
    for msg in messages:
        warnings.warn(f"{subject}: {msg}", PlausibilityWarning, stacklevel=4)
