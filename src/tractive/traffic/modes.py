"""Comparing transport modes (seed §2.7: "the theoretical capacities of different transport
systems"): each mode of ``data/modes.toml`` names a vehicle preset and a spacing law.
"""

from __future__ import annotations

import tomllib
from functools import cache
from importlib import resources
from typing import Any

import pandas as pd

from tractive.errors import ParameterError
from tractive.traffic.capacity import numeric_capacity, policy_flow
from tractive.traffic.rail import rail_line_capacity
from tractive.traffic.signalling import default
from tractive.traffic.spacing import SpacingPolicy


# ---- comparing modes (seed §2.7: "the theoretical capacities of different transport systems") --
@cache
def _modes() -> dict[str, dict[str, Any]]:
    text = (resources.files("tractive") / "data" / "modes.toml").read_text(encoding="utf-8")
    data: dict[str, dict[str, Any]] = tomllib.loads(text)
    return data


def mode_names() -> list[str]:
    """Names of the built-in mode definitions (``data/modes.toml``)."""
    return list(_modes())


def compare_modes(names: list[str] | None = None) -> pd.DataFrame:
    """Theoretical capacity of transport modes under their spacing policies.

    For each mode of ``data/modes.toml`` (vehicle preset + spacing law: human driver, on-sight,
    fixed block, CBTC, automated): capacity in veh/h, the critical speed, pphpd at full vehicles
    and at the preset's average occupancy, and the line length each passenger occupies at
    capacity (space headway / passengers per vehicle); ``stations``: whether the figure
    includes a station's dwell (the rail modes that give one) or is that of an open line
    without stops (the spacing laws of road vehicles, a bus lane's rather than a bus line's:
    a line with stops carries far fewer vehicles, limited by its busiest stop).
    """
    from tractive.physics.vehicle import preset
    from tractive.units import parse_quantity

    rows = []
    for name in names or mode_names():
        if name not in _modes():
            raise ParameterError(
                "mode", f"unknown mode {name!r}; choose from {', '.join(_modes())}"
            )
        m = _modes()[name]
        veh = preset(m["vehicle"])

        def q(
            key: str, unit: str, default: Any = None, m: dict[str, Any] = m, n: str = name
        ) -> float:
            return parse_quantity(m.get(key, default), unit, f"modes.{n}.{key}")

        dwell = q("dwell_time", "s", 0.0)
        vl = min(veh.line_speed, q("line_speed", "m/s", veh.line_speed))
        length = veh.vehicle_length
        law = m["law"]
        if law in ("fixed-block", "moving-block"):
            rc = rail_line_capacity(
                vl,
                q("emergency_deceleration", "m/s**2", veh.emergency_deceleration),
                length,
                signalling=law,
                aspects=int(m.get("aspects", 3)),
                sighting_margin=q("sighting_margin", "m", default("sighting_margin")),
                system_delay=q("system_delay", "s", default("system_delay")),
                safety_margin=q("safety_margin", "m", default("safety_margin")),
                dwell_time=dwell,
                acceleration=veh.comfort_acceleration,
            )
            cap = rc.capacity
            vcrit = vl
            note = f"{law}, limited by {rc.limited_by}"
        else:
            policy = SpacingPolicy(
                reaction_time=q("reaction_time", "s", veh.reaction_time),
                emergency_deceleration=q(
                    "emergency_deceleration", "m/s**2", veh.emergency_deceleration
                ),
                failure_deceleration=q("failure_deceleration", "m/s**2", "inf"),
                min_gap=q("min_gap", "m", 0.0),
                name=name,
            )
            sc = numeric_capacity(lambda v, p=policy, n=length: policy_flow(v, p, n), vl)
            cap, vcrit = sc.capacity, sc.critical_speed
            note = law
        full = veh.capacity_passengers or 1
        rows.append(
            {
                "mode": name,
                "vehicle": veh.name,
                "law": note,
                # what the figure includes: an open line, or a station's dwell (the road modes'
                # spacing laws have no stops: a bus lane's 1191 veh/h is not a bus line's)
                "stations": f"{dwell:g} s dwell" if dwell > 0 else "none",
                "capacity_veh_per_h": cap * 3600.0,
                "critical_speed_kmh": vcrit * 3.6,
                "capacity_full_pax_per_h": cap * 3600.0 * full,
                "capacity_occupancy_pax_per_h": cap * 3600.0 * max(veh.passengers, 1),
                "line_length_per_passenger_m": vcrit / cap / full,
                "description": m.get("description", ""),
            }
        )
    return pd.DataFrame(rows)
