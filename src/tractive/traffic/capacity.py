"""Line capacity at minimum spacing (seed §2.5.2–2.5.3): flow and capacity of a spacing law.

Rail signalling (fixed and moving block, stations) is in :mod:`tractive.traffic.rail`, the
comparison of modes in :mod:`tractive.traffic.modes`.

SI inside: flows in veh/s, speeds in m/s, lengths in m; multiply by 3600 for veh/h (vphpd).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import minimize_scalar

from tractive._checks import MAX_DECELERATION, check_range, float_or_array
from tractive.errors import ParameterError
from tractive.traffic.spacing import SpacingPolicy, safe_distance
from tractive.units import quantities

ArrayLike = Any


@dataclass(frozen=True)
class Capacity:
    """The maximum of a flow: capacity Q in veh/s, reached at ``critical_speed`` in m/s; the
    base of :class:`SpacingCapacity` and :class:`~tractive.traffic.flow.FundamentalCapacity`
    (the one definition of their report units)."""

    capacity: float
    critical_speed: float

    @property
    def capacity_per_hour(self) -> float:
        """Capacity in veh/h (vphpd)."""
        return self.capacity * 3600.0

    @property
    def critical_speed_kmh(self) -> float:
        """Critical speed in km/h."""
        return self.critical_speed * 3.6


@dataclass(frozen=True)
class SpacingCapacity(Capacity):
    """Capacity of a line at minimum spacing (seed §2.5.3).

    capacity in veh/s, critical_speed in m/s; ``at_line_speed`` is True when f(v) has no interior
    maximum below the line speed, so that the capacity is reached at the line speed.
    """

    space_headway: float
    at_line_speed: bool


@quantities(
    "speed", "reaction_time", "emergency_deceleration", "failure_deceleration", "vehicle_length"
)
def min_spacing_flow(
    speed: ArrayLike,
    reaction_time: float,
    emergency_deceleration: float,
    failure_deceleration: float,
    vehicle_length: float,
) -> Any:
    """Flow at minimum safe spacing f(v) = v / (dS(v, v) + L), veh/s (seed §2.5.3, Fig. 2.14).

    dS is :func:`~tractive.traffic.spacing.safe_distance` (Eq. 2.6) at equal speeds; 3600·f is the
    seed's flow in veh/h.
    """
    check_range(vehicle_length, "vehicle_length", low=0.0, low_open=True, unit="m")
    v = np.asarray(speed, dtype=float)
    ds = safe_distance(v, v, reaction_time, emergency_deceleration, failure_deceleration)
    f = v / (ds + vehicle_length)
    return float_or_array(f)


@quantities("speed", "vehicle_length")
def policy_flow(speed: ArrayLike, policy: SpacingPolicy, vehicle_length: float) -> Any:
    """Flow at the gap a spacing policy keeps at equal speeds, f(v) = v/(gap(v, v) + L), veh/s."""
    v = np.asarray(speed, dtype=float)
    f = v / (np.asarray(policy.required_gap(v, v)) + vehicle_length)
    return float_or_array(f)


def _check_spacing(emergency_deceleration: float, failure_deceleration: float,
                   vehicle_length: float) -> None:  # fmt: skip
    """aE in (0, MAX_DECELERATION], aF > 0 (inf: the brick wall), L > 0 (a negative aE gave a
    negative capacity, L = 0 a division by zero)."""
    check_range(emergency_deceleration, "emergency_deceleration", low=0.0, low_open=True,
                high=MAX_DECELERATION, unit="m/s²")  # fmt: skip
    check_range(vehicle_length, "vehicle_length", low=0.0, low_open=True, unit="m")
    check_range(
        failure_deceleration, "failure_deceleration", low=0.0, low_open=True, unit="m/s²",
        allow_inf=True,
    )  # fmt: skip


@quantities("emergency_deceleration", "failure_deceleration", "vehicle_length")
def min_spacing_critical_speed(
    emergency_deceleration: float, failure_deceleration: float, vehicle_length: float
) -> float:
    """v_crit = √(2·L·aE·aF/(aF − aE)), m/s (seed §2.5.3); inf when aF <= aE (no interior
    maximum: the flow grows with speed)."""
    _check_spacing(emergency_deceleration, failure_deceleration, vehicle_length)
    ae, af, length = emergency_deceleration, failure_deceleration, vehicle_length
    if af <= ae:
        return float("inf")
    if np.isinf(af):
        return float(np.sqrt(2.0 * length * ae))
    return float(np.sqrt(2.0 * length * ae * af / (af - ae)))


@quantities(
    "reaction_time",
    "emergency_deceleration",
    "failure_deceleration",
    "vehicle_length",
    "line_speed",
)
def min_spacing_capacity(
    reaction_time: float,
    emergency_deceleration: float,
    failure_deceleration: float,
    vehicle_length: float,
    line_speed: float | None = None,
) -> SpacingCapacity:
    """Capacity at minimum safe spacing Q = max_v f(v) and the critical speed (seed §2.5.3).

    With b = (1/aE − 1/aF)/2 > 0, f(v) = v/(TE·v + b·v² + L) has its maximum at
    v_crit = √(L/b) = √(2·L·aE·aF/(aF − aE)), and

        Q = f(v_crit) = 1 / (TE + 2·√(b·L)) = 1 / (TE + √(2·L·(aF − aE)/(aE·aF))).

    The seed prints Q = 1/(TE + √(2L·aE·aF/(aF − aE))): a typo, since that root is v_crit (a
    speed), not a time; Q = 1/(TE + 2L/v_crit) as above. Its numbers — v_crit = 24.15 km/h and
    Q = 2581 veh/h for TE = 0.5 s, aE = 3 m/s², aF = 5 m/s², L = 3 m — follow from the
    corrected form. When aF <= aE the flow grows with speed and the capacity is reached at
    ``line_speed`` (required then); likewise when v_crit > line_speed.
    """
    _check_spacing(emergency_deceleration, failure_deceleration, vehicle_length)
    if line_speed is not None:
        check_range(line_speed, "line_speed", low=0.0, low_open=True, unit="m/s")
    v_crit = min_spacing_critical_speed(
        emergency_deceleration, failure_deceleration, vehicle_length
    )
    at_line = False
    if line_speed is not None and v_crit > line_speed:
        v_crit, at_line = float(line_speed), True
    if not np.isfinite(v_crit):
        raise ParameterError(
            "line_speed",
            "needed: with failure_deceleration <= emergency_deceleration the flow grows with "
            "speed and the capacity is reached at the line speed",
        )
    q = float(
        min_spacing_flow(
            v_crit, reaction_time, emergency_deceleration, failure_deceleration, vehicle_length
        )
    )
    return SpacingCapacity(
        capacity=q, critical_speed=v_crit, space_headway=v_crit / q, at_line_speed=at_line
    )


@quantities("reaction_time", "emergency_deceleration", "failure_deceleration", "vehicle_length")
def min_spacing_capacity_closed_form(
    reaction_time: float,
    emergency_deceleration: float,
    failure_deceleration: float,
    vehicle_length: float,
) -> float:
    """Q = 1/(TE + √(2·L·(aF − aE)/(aE·aF))), veh/s, for aF > aE (derived in
    :func:`min_spacing_capacity`)."""
    _check_spacing(emergency_deceleration, failure_deceleration, vehicle_length)
    check_range(reaction_time, "reaction_time", low=0.0, unit="s")
    ae, af, length = emergency_deceleration, failure_deceleration, vehicle_length
    if not af > ae:
        raise ParameterError(
            "failure_deceleration",
            f"must exceed emergency_deceleration {ae:g} m/s² here (got {af:g} m/s²)",
        )
    term = 2.0 * length / ae if np.isinf(af) else 2.0 * length * (af - ae) / (ae * af)
    return float(1.0 / (reaction_time + np.sqrt(term)))


@quantities("line_speed")
def numeric_capacity(
    flow_of_speed: Any, line_speed: float, speed_floor: float = 1e-3
) -> SpacingCapacity:
    """Maximise any flow function f(v) on (0, line_speed] numerically (bounded Brent), veh/s."""
    check_range(line_speed, "line_speed", low=0.0, low_open=True, unit="m/s")
    if line_speed <= speed_floor:  # the whole range is below the search's floor: f(line_speed)
        q = float(flow_of_speed(line_speed))
        return SpacingCapacity(capacity=q, critical_speed=float(line_speed),
                               space_headway=line_speed / q if q > 0 else float("inf"),
                               at_line_speed=True)  # fmt: skip
    res = minimize_scalar(
        lambda v: -float(flow_of_speed(v)),
        bounds=(speed_floor, line_speed),
        method="bounded",
        options={"xatol": 1e-9},
    )
    v = float(res.x)
    q_line = float(flow_of_speed(line_speed))
    if q_line >= -res.fun:
        v, q = float(line_speed), q_line
    else:
        q = float(-res.fun)
    return SpacingCapacity(
        capacity=q,
        critical_speed=v,
        space_headway=v / q if q > 0 else float("inf"),
        at_line_speed=bool(abs(v - line_speed) <= 1e-6 * line_speed),
    )
