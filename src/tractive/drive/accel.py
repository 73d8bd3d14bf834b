"""Full-throttle acceleration runs (0-100 km/h, 0-60 mph): the time to a speed and the traction
limit that binds in each speed band.

The run is the cycle follower (:func:`tractive.drive.trip.follow_cycle`) on a trace that asks
for more speed than the vehicle can reach at once, so every step is at the traction limit: the
least of power (ηT·Pmax/v, seed §2.2.1), the motor force, the tabulated effort curve and the
adhesion limit (:mod:`tractive.physics.adhesion`), and a vehicle's power rise limit
(``power_rise_time``). Driver comfort limits do not apply (a test driver at full throttle). The
limit that binds in each step is named with the NumPy law
:func:`tractive.physics.forces.binding_limit` at the step's start speed, or "power rise" where
the recorded step's output power is the power rise limit's cap.
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass

import numpy as np
import pandas as pd

from tractive._checks import check_range
from tractive.drive.cycles import MAX_TRACE_SPEED, DriveCycle
from tractive.drive.result import Trip
from tractive.drive.trip import follow_cycle
from tractive.errors import InfeasibleError, ParameterError
from tractive.physics.forces import (
    binding_limit,
    equilibrium_speed,
    gravity_force,
    limit_names,
    resistance_parts,
)
from tractive.physics.records import pack_vehicle
from tractive.physics.vehicle import Vehicle, load_vehicle
from tractive.units import quantities

MAX_RUN_TIME = 600.0
"""s: an acceleration run that has not reached the speed by then is reported as infeasible."""


@dataclass(frozen=True)
class AccelerationRun:
    """The result of :func:`acceleration_run`.

    ``time`` (s) and ``distance`` (m) to reach ``to_speed`` (m/s) from ``from_speed``, counted
    from the point ``rollout`` m after the start (0: from the start), which the vehicle passes
    ``rollout_time`` s after the start;
    ``bands``: one row per speed band (``from_kmh``, ``to_kmh``, ``time_s``,
    ``cumulative_time_s``, ``limit`` (the limit binding for most of the band's time) and the
    share of the band's time under each limit, ``<limit>_limited_fraction``); ``trip``: the
    whole run.
    """

    vehicle: Vehicle
    from_speed: float
    to_speed: float
    grade: float
    time: float
    distance: float
    bands: pd.DataFrame
    trip: Trip
    rollout: float = 0.0
    rollout_time: float = 0.0


def _time_at_position(t: np.ndarray, v: np.ndarray, s: np.ndarray, position: float) -> float:
    """The time the vehicle first reaches ``position`` (m; constant acceleration within each
    step, so the position is quadratic in time there), s."""
    if position <= s[0]:
        return float(t[0])
    k = int(np.argmax(s >= position))
    dt = t[k] - t[k - 1]
    a = (v[k] - v[k - 1]) / dt
    ds = position - s[k - 1]
    v0 = v[k - 1]
    # the root of v0·τ + a·τ²/2 = ds within the step, written 2ds/(v0 + sqrt(v0² + 2a·ds)):
    # no loss of digits at small a, and ds/v0 at a = 0
    return float(t[k - 1] + 2.0 * ds / (v0 + np.sqrt(max(v0 * v0 + 2.0 * a * ds, 0.0))))


def _crossing(t: np.ndarray, v: np.ndarray, s: np.ndarray, target: float) -> tuple[float, float]:
    """Time and position where the speed first reaches ``target`` (constant acceleration
    within each step, so the position follows from the mean speed over the part step)."""
    tc = _time_at(t, v, target)
    k = max(int(np.argmax(v >= target)), 1)
    return tc, float(s[k - 1] + 0.5 * (v[k - 1] + target) * (tc - t[k - 1]))


ROLLOUT_1FT = 0.3048
"""m: the one-foot rollout of US magazine acceleration tests: the clock starts when the car has
moved one foot, as at a drag strip's timing light (Car and Driver, "Roll Reversal", Dec. 2019,
adopting the industry standard; Road & Track, Mar./Apr. 2020)."""


@quantities(
    to_speed="m/s", from_speed="m/s", band="m/s", dt="s", grade="dimensionless", rollout="m"
)
def acceleration_run(
    vehicle: Vehicle | str,
    to_speed: float = 100 / 3.6,
    *,
    from_speed: float = 0.0,
    grade: float = 0.0,
    band: float = 20 / 3.6,
    dt: float = 0.05,
    rollout: float = 0.0,
) -> AccelerationRun:
    """Accelerate at full traction from ``from_speed`` to ``to_speed`` (m/s) on a grade (tan α)
    with time step ``dt`` (s); the bands are ``band`` (m/s) wide. ``rollout`` (m, default 0):
    the time and distance are counted from the point that far from the start, as US magazine
    tests count their 0-60 mph times (:data:`ROLLOUT_1FT`: one foot); the bands from the start.

    Raises :class:`~tractive.errors.InfeasibleError` when the vehicle cannot reach the speed
    (its equilibrium speed on the grade is lower, or it cannot start). The vehicle's line speed
    VL does not apply (a full-throttle test); the traction limits named per band are those of
    :func:`tractive.physics.forces.binding_limit` (a battery's power limit is not named) and
    "power rise" (the vehicle's power rise limit).
    """
    veh = load_vehicle(vehicle)
    check_range(to_speed, "to_speed", low=0.0, low_open=True, high=150.0, unit="m/s")
    check_range(from_speed, "from_speed", low=0.0, high=150.0, unit="m/s")
    if from_speed >= to_speed:
        raise ParameterError(
            "from_speed",
            f"must be below to_speed ({to_speed * 3.6:g} km/h; got {from_speed * 3.6:g} km/h)",
        )
    check_range(band, "band", low=0.1, high=150.0, unit="m/s")
    check_range(dt, "dt", low=1e-3, high=1.0, unit="s")
    check_range(rollout, "rollout", low=0.0, high=10.0, unit="m")
    v_eq, limit = equilibrium_speed(veh, grade, on_infeasible="zero", with_limit=True)
    if v_eq <= 0.0:
        raise InfeasibleError(f"grade: {veh.name} cannot start on {grade * 100:g} %")
    if v_eq <= to_speed:
        raise InfeasibleError(
            f"to_speed: {veh.name} cannot reach {to_speed * 3.6:.1f} km/h on "
            f"{grade * 100:g} % (its maximum speed there is {v_eq * 3.6:.1f} km/h, limited by "
            f"{limit})"
        )
    # a trace far above the vehicle's reach: every step at the traction limit, within the
    # traces' own bound (MAX_TRACE_SPEED, 540 km/h: before, 0-200 km/h of a car whose top
    # speed is above 270 km/h asked for more and was refused naming speed_mps[1])
    ask = min(2.0 * v_eq, to_speed + 100.0) if np.isfinite(v_eq) else to_speed + 100.0
    ask = min(ask, MAX_TRACE_SPEED)
    cyc = DriveCycle(
        time=np.array([0.0, dt, MAX_RUN_TIME]),
        speed=np.array([from_speed, ask, ask]),
        grade=np.full(3, grade),
        name=f"full throttle to {to_speed * 3.6:.0f} km/h",
    )
    trip = follow_cycle(veh, cyc, dt)
    r = trip.trajectory
    t, v, s = r["t"], r["v"], r["s"]
    if v.max() < to_speed:  # near the equilibrium speed, or under a slow power rise limit
        rise = (
            f"; its power rise limit ({veh.power_rise_time:g} s to the full power) holds it"
            if veh.power_rise_time is not None
            else ""
        )
        raise InfeasibleError(
            f"to_speed: {veh.name} does not reach {to_speed * 3.6:.1f} km/h within "
            f"{MAX_RUN_TIME:g} s (it reaches {v.max() * 3.6:.1f} km/h; its maximum speed there "
            f"is {v_eq * 3.6:.1f} km/h){rise}"
        )
    time, distance = _crossing(t, v, s, to_speed)
    t_roll = _time_at_position(t, v, s, rollout) if rollout > 0.0 else 0.0
    if rollout >= distance:
        raise ParameterError(
            "rollout",
            f"must be shorter than the run ({distance:.3g} m to {to_speed * 3.6:g} km/h; "
            f"got {rollout:g} m)",
        )
    return AccelerationRun(
        veh, from_speed, to_speed, grade, time - t_roll, distance - rollout,
        _bands(veh, t, v, grade, from_speed, to_speed, band, _rise_bound(veh, r, grade)), trip,
        rollout, t_roll,
    )  # fmt: skip


def _bands(
    veh: Vehicle,
    t: np.ndarray,
    v: np.ndarray,
    grade: float,
    from_speed: float,
    to_speed: float,
    band: float,
    rise: np.ndarray | None = None,
) -> pd.DataFrame:
    """The speed bands: time in each and the share of it under each traction limit (``rise``:
    the steps the power rise limit held, named "power rise")."""
    starts = np.arange(from_speed, to_speed, band)
    edges = np.append(starts[starts < to_speed - 1e-9], to_speed)  # no band of zero width
    # each step's limit at its start speed, the step's time split by band edges
    # the full-throttle limits (a hybrid's battery boost included), not the sustained ones
    limits = np.asarray(binding_limit(veh, v[:-1], grade, steady=False), dtype=object)
    names = limit_names(veh, steady=False)
    if rise is not None:
        limits[rise] = "power rise"
        names = (*names, "power rise")
    rows = []
    cum = 0.0
    for lo, hi in itertools.pairwise(edges):
        t_lo = _time_at(t, v, lo)
        t_hi = _time_at(t, v, hi)
        # time of each step inside [t_lo, t_hi]
        overlap = np.clip(np.minimum(t[1:], t_hi) - np.maximum(t[:-1], t_lo), 0.0, None)
        total = float(overlap.sum())
        cum += total
        shares = {
            _share_key(name): float(overlap[limits == name].sum() / total) if total > 0 else 0.0
            for name in names
        }
        main = max(names, key=lambda n: shares[_share_key(n)])
        rows.append(
            {
                "from_kmh": round(lo * 3.6, 9),  # 120, not 119.99999999999999
                "to_kmh": round(hi * 3.6, 9),
                "time_s": total,
                "cumulative_time_s": cum,
                "limit": main,
                **shares,
            }
        )
    return pd.DataFrame(rows)


def _rise_bound(veh: Vehicle, r: np.ndarray, grade: float) -> np.ndarray | None:
    """The steps of a full-traction run whose output power FT·v̄/ηT was held by the power rise
    limit (its cap max(the step before's + Pmax·Δt/τ, floor·Pmax) below Pmax and reached, to a
    rounding; Pmax the kernel's, e.g. a parallel hybrid's engine + motor; a run that starts
    moving rises from the power that held its speed), or None without the limit (as the kernel,
    tractive.drive._kernel_common.power_rise_cap)."""
    rec = pack_vehicle(veh).params[0]
    if rec["p_rise"] <= 0.0:
        return None
    dt = np.diff(r["t"])
    p = r["ft"][1:] * np.diff(r["s"]) / np.where(dt > 0, dt, 1.0) / r["eta"][1:]
    p_max = float(rec["pmax"])
    v0 = float(r["v"][0])
    froll, fair = resistance_parts(veh, v0, grade)
    f_grav = float(gravity_force(veh.total_mass, grade))
    p0 = min(max((float(froll) + float(fair) + f_grav) * v0 / float(r["eta"][1]), 0.0), p_max)
    cap = np.maximum(np.append(p0, p[:-1]) + p_max * rec["p_rise"] * dt, rec["p_floor"] * p_max)
    return (cap < p_max) & (p >= cap * (1.0 - 1e-9))


def _share_key(limit: str) -> str:
    """The column of the share of a band's time under ``limit``."""
    return f"{re.sub(r'[^a-z0-9]+', '_', limit).strip('_')}_limited_fraction"


def _time_at(t: np.ndarray, v: np.ndarray, speed: float) -> float:
    """The time the (rising) speed first reaches ``speed``, s."""
    if speed <= v[0]:
        return float(t[0])
    k = int(np.argmax(v >= speed))
    w = (speed - v[k - 1]) / (v[k] - v[k - 1])
    return float(t[k - 1] + w * (t[k] - t[k - 1]))
