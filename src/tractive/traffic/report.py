"""Flows, capacity, levels of service and arrivals as JSON-ready dicts: the one place that
turns the closed forms of seed §2.5-2.6 into the keys of ``tractive capacity|los|arrivals
--json`` and of the web API (:mod:`tractive.web`). Arguments are SI floats (the edges parse the
units); keys carry their unit (``capacity_veh_per_h``, ``critical_speed_kmh``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from tractive.errors import ParameterError


def capacity_keys(cap: Any, prefix: str = "", unit: str = "veh") -> dict[str, float]:
    """The JSON keys of a capacity maximum (:class:`~tractive.traffic.capacity.Capacity`):
    ``<prefix>capacity_<unit>_per_h`` and ``<prefix>critical_speed_kmh``."""
    return {
        f"{prefix}capacity_{unit}_per_h": cap.capacity_per_hour,
        f"{prefix}critical_speed_kmh": cap.critical_speed_kmh,
    }


# Look-alike signature (duplicate check) of arrivals.queue_report: other inputs.
def spacing_report(
    reaction_time: float,
    emergency_deceleration: float,
    failure_deceleration: float,
    vehicle_length: float,
    line_speed: float | None = None,
) -> dict[str, Any]:
    """Capacity at minimum safe spacing (seed §2.5.3, Eq. 2.6) with the closed form and the
    numeric maximum of f(v) up to the line speed (or 3 v_crit) as a check; s, m/s², m, m/s."""
    from tractive.traffic.capacity import min_spacing_capacity, min_spacing_flow, numeric_capacity

    te, ae, af, lv, vl = (
        reaction_time,
        emergency_deceleration,
        failure_deceleration,
        vehicle_length,
        line_speed,
    )
    cap = min_spacing_capacity(te, ae, af, lv, vl)
    upper = vl if vl is not None else max(3.0 * cap.critical_speed, 1.0)
    num = numeric_capacity(lambda v: min_spacing_flow(v, te, ae, af, lv), upper)
    return {
        "reaction_time_s": te,
        "emergency_deceleration_mps2": ae,
        "failure_deceleration_mps2": af,
        "brick_wall": math.isinf(af),
        "vehicle_length_m": lv,
        "line_speed_kmh": vl * 3.6 if vl is not None else None,
        **capacity_keys(cap),
        "space_headway_m": cap.space_headway,
        "at_line_speed": cap.at_line_speed,
        **capacity_keys(num, "numeric_"),
        "numeric_search_max_speed_kmh": upper * 3.6,
    }


def greenshields_report(
    free_speed: float, jam_density: float, wave_speed: float | None = None
) -> dict[str, Any]:
    """Greenshields capacity Q = VF·ρJ/4 at v_crit = VF/2 (seed §2.5.4) and, with a backward
    wave speed (m/s), the triangular diagram's; m/s, veh/m."""
    from tractive.traffic.flow import greenshields_capacity, triangular_capacity

    cap = greenshields_capacity(free_speed, jam_density)
    result: dict[str, Any] = {
        "free_speed_kmh": free_speed * 3.6,
        "jam_density_veh_per_km": jam_density * 1000,
        **capacity_keys(cap),
        "critical_density_veh_per_km": cap.critical_density_per_km,
    }
    if wave_speed is not None:
        tri = triangular_capacity(free_speed, jam_density, wave_speed)
        result["triangular_capacity_veh_per_h"] = tri.capacity_per_hour
        result["triangular_critical_density_veh_per_km"] = tri.critical_density_per_km
    return result


def bike_report(width: float, free_speed: float) -> dict[str, Any]:
    """Bike-lane capacity with the Greenshields model (seed §2.5.4, Fig. 2.19); m, m/s."""
    from tractive.traffic.flow import bike_lane_capacity, bike_lane_jam_density

    cap = bike_lane_capacity(width=width, free_speed=free_speed)
    return {
        "width_m": width,
        "free_speed_kmh": free_speed * 3.6,
        "jam_density_bikes_per_km": float(bike_lane_jam_density(width)) * 1000,
        **capacity_keys(cap, unit="bikes"),
    }


def rail_report(
    line_speed: float,
    emergency_deceleration: float,
    train_length: float,
    *,
    signalling: str,
    aspects: int,
    sighting_margin: float,
    train_capacity: int = 0,
    **rail: Any,
) -> dict[str, Any]:
    """Rail capacity with fixed-block signalling or moving block, the station headway and the
    open-line optimum line speed of the signalling (seed §2.5.5); ``rail``: the other keyword
    arguments of :func:`tractive.traffic.rail.rail_line_capacity` (system_delay,
    safety_margin, dwell_time, acceleration), SI."""
    from tractive.traffic.rail import (
        block_length,
        fixed_block_headway_distance,
        open_line_optimum,
        rail_line_capacity,
    )

    vmax, ae, lt, le = line_speed, emergency_deceleration, train_length, sighting_margin
    rc = rail_line_capacity(
        vmax, ae, lt, signalling=signalling, aspects=aspects, sighting_margin=le,
        train_capacity=train_capacity, **rail,
    )  # fmt: skip
    opt = open_line_optimum(
        ae, lt, signalling=signalling, aspects=aspects, sighting_margin=le,
        **{k: v for k, v in rail.items() if k in ("system_delay", "safety_margin")},
    )  # fmt: skip
    blocks: dict[str, float] = (
        {  # a moving block has no blocks; its DH = v·TH of CBTC
            "block_length_m": float(block_length(vmax, ae, aspects)),
            "headway_distance_m": float(fixed_block_headway_distance(vmax, ae, lt, le, aspects)),
        }
        if signalling == "fixed-block"
        else {"headway_distance_m": vmax * rc.line_headway}
    )
    return {
        "signalling": signalling,
        "line_speed_kmh": vmax * 3.6,
        **blocks,
        "line_headway_s": rc.line_headway,
        "station_headway_s": rc.station_headway,
        "headway_s": rc.headway,
        "limited_by": rc.limited_by,
        "capacity_trains_per_h": rc.trains_per_hour,
        "capacity_pax_per_h": rc.passengers_per_hour,
        "optimum_line_speed_kmh": opt.critical_speed_kmh,
        "optimum_capacity_trains_per_h": opt.capacity_per_hour,
    }


def signal_report(
    saturation_flow: float, effective_green: float, cycle_length: float, lanes: int = 1
) -> dict[str, Any]:
    """Signalised approach capacity c = N·s·g/C (HCM) with the HCM numbers the seed quotes;
    veh/s, s, s."""
    from tractive.traffic.los import signal_capacity, urban_reference_capacities

    cap = float(signal_capacity(saturation_flow, effective_green, cycle_length, lanes)) * 3600
    ref = urban_reference_capacities()
    return {
        "saturation_flow_veh_per_h": saturation_flow * 3600,
        "effective_green_s": effective_green,
        "cycle_length_s": cycle_length,
        "lanes": lanes,
        "capacity_veh_per_h": cap,
        "seed_reference": ref[["description", "capacity_veh_per_h"]].to_dict(orient="records"),
    }


def los_report(
    density: float | None = None, speed: float | None = None, free_speed: float | None = None
) -> dict[str, Any]:
    """HCM 2000 level of service by density (veh/m, Tab. 2.5) and/or by the share of the free
    speed (m/s, Tab. 2.6); without arguments the table itself (``table``)."""
    from tractive.traffic.los import (
        density_range,
        los_from_density,
        los_from_speed_ratio,
        los_table,
        speed_ratio,
        speed_ratio_range,
    )

    result: dict[str, Any] = {}
    if density is not None:
        los = str(los_from_density(density))
        lo, hi = density_range(los)
        result.update(
            density_veh_per_km=density * 1000, los=los, range_veh_per_km=[lo * 1000, hi * 1000]
        )
    if speed is not None or free_speed is not None:
        if speed is None or free_speed is None:
            raise ParameterError("free_speed", "give both the speed and the free speed")
        los = str(los_from_speed_ratio(speed, free_speed))
        lo, hi = speed_ratio_range(los)
        result.update(
            speed_kmh=speed * 3.6,
            free_speed_kmh=free_speed * 3.6,
            speed_ratio=float(speed_ratio(speed, free_speed)),
            urban_los=los,
            ratio_range=[lo, hi],
        )
    if not result:
        result["table"] = los_table().to_dict(orient="records")
    return result


MIN_FLOW_VEH_PER_H = 1e-6
"""veh/h: the least flow of the arrivals report, one vehicle in 114 years (far below any
counted flow; near 1e-150 veh/h the headway variance 1/λ² is no longer a finite double)."""


def arrivals_report(arrival_rate: float, durations: list[float], max_count: int) -> dict[str, Any]:
    """Exponential headways and Poisson arrivals P(n) in each counting interval, n = 0 ..
    ``max_count`` (seed §2.6); 1/s, s. ``pmf`` has one record per (n, duration).

    A bad interval is named by its place, ``durations[1]`` (counted from 0), and an interval
    given twice is refused: the tables have one column per interval, by its value."""
    from tractive.traffic.arrivals import arrivals_mean, headway_mean, headway_variance, poisson_pmf

    lam = arrival_rate
    if not lam * 3600 >= MIN_FLOW_VEH_PER_H:
        raise ParameterError(
            "arrival_rate",
            f"must be >= {MIN_FLOW_VEH_PER_H:g} veh/h (got {lam * 3600:g} veh/h)",
        )
    ts = np.asarray(durations, dtype=float)
    if ts.ndim != 1 or ts.size == 0:
        raise ParameterError("durations", "give at least one counting interval in s")
    for j, t in enumerate(ts):
        try:
            arrivals_mean(lam, t)
        except ParameterError as exc:
            raise ParameterError(f"durations[{j}]", exc.message) from None
    shown = [f"{t:g}" for t in ts]  # the tables' columns (one per interval, as printed)
    twice = sorted({x for x in shown if shown.count(x) > 1})
    if twice:
        raise ParameterError("durations", f"each interval once (given {twice[0]} s twice)")
    pmf = np.asarray(poisson_pmf(np.arange(max_count + 1)[:, None], lam, ts[None, :]))
    return {
        "arrival_rate_per_s": lam,
        "flow_veh_per_h": lam * 3600,
        "mean_headway_s": float(headway_mean(lam)),
        "headway_variance_s2": float(headway_variance(lam)),
        "durations": [{"duration_s": float(t), "mean_arrivals": lam * float(t)} for t in ts],
        "pmf": [
            {"n": k, "duration_s": float(t), "probability": float(pmf[k, j])}
            for k in range(max_count + 1)
            for j, t in enumerate(ts)
        ],
    }


def monte_carlo_report(mc: Any) -> dict[str, Any]:
    """The Monte Carlo estimate of the overflow probability
    (:func:`tractive.traffic.monte_carlo.overflow_monte_carlo`) with its confidence interval."""
    return {
        "probability": mc.probability,
        "lower": mc.lower,
        "upper": mc.upper,
        "cycles": mc.cycles,
        "confidence": mc.confidence,
    }
