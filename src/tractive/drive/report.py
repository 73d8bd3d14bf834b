"""Results as JSON-ready dicts: the one place that turns a trip, a force diagram, the maximum
speed and the preset lists into the keys of ``tractive ... --json`` and of the web API
(:mod:`tractive.web`), so that both print the same names (``<quantity>_<unit>``, see
``docs/units.md``) and the same numbers.

Values may be NaN or numpy scalars: the edges make them JSON-safe (``io.jsonable.jsonable``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from tractive.drive.result import Trip
from tractive.physics.forces import ForceDiagram
from tractive.physics.vehicle import Vehicle

if TYPE_CHECKING:
    from tractive.drive.accel import AccelerationRun

PRESET_KINDS = ("vehicles", "routes", "cycles", "chains")
"""The preset lists of :func:`preset_rows` (the microsimulation's scenarios are listed by
:func:`tractive.microsim.report.scenario_rows`)."""


def column_records(columns: dict[str, Any]) -> list[dict[str, Any]]:
    """The rows of a small table given as named columns (arrays, lists, pandas Series) as dicts
    of Python values."""
    names = list(columns)
    values = (c.tolist() if hasattr(c, "tolist") else list(c) for c in columns.values())
    return [dict(zip(names, row, strict=True)) for row in zip(*values, strict=True)]


def table_records(df: Any) -> list[dict[str, Any]]:
    """The rows of a small table as dicts of Python values: ``df.to_dict(orient="records")``
    by columns (a tenth of its time: the web API's trips answer within a few ms)."""
    return column_records({str(c): df[c] for c in df.columns})


def trip_report(trip: Trip) -> dict[str, Any]:
    """The summary, the per-phase table and, for a test cycle, the per-phase table of the cycle
    (``cycle_phases``) and the EPA label values (``epa_label``) of ``trip`` (seed §2.3-2.4)."""
    from tractive.drive.labels import epa_label

    summary = trip.summary()
    data: dict[str, Any] = {
        "summary": summary,
        "phases": column_records(trip.phase_columns()),
    }
    if trip.cycle is not None and trip.cycle.phases:  # else empty (a route, a cycle without)
        data["cycle_phases"] = table_records(trip.cycle_phase_table())
    label = epa_label(summary, trip.cycle.name) if trip.cycle and label_applies(trip) else {}
    if label:
        data["epa_label"] = label
    terms = trip.ledger.loss_terms()
    if terms:  # a powertrain model: where its energy goes
        data["losses"] = loss_report(trip.ledger.source_energy, terms)
    return data


def label_applies(trip: Trip) -> bool:
    """Whether the EPA label equations apply to ``trip``: the built-in UDDS or HWFET trace
    itself (its samples, level), followed (status ok) in still air. The equations are fits to
    the test's own conditions; before, a label was chosen by the cycle's name (a user's graded
    trace saved as ``hwfet.csv`` got a highway label, a run against a 100 km/h head wind or one
    that missed the trace got one too; found by an audit), at a step no coarser than its
    samples (1 s: at dt = 10 s the run warned that its energies are not the cycle's, yet
    printed a label, found by a review)."""
    from tractive.drive.cycles import cycle_preset
    from tractive.drive.labels import CYCLE_KIND

    cyc = trip.cycle
    if cyc is None or cyc.name.lower() not in CYCLE_KIND or trip.status != "ok":
        return False
    if trip.head_wind != 0.0:
        return False
    ref = cycle_preset(cyc.name.lower())
    same = np.array_equal(cyc.time, ref.time) and np.array_equal(cyc.speed, ref.speed)
    fine = trip.dt <= float(np.min(np.diff(ref.time))) * (1.0 + 1e-12)
    return bool(same and fine and not np.any(cyc.grade))


def loss_report(source: float, terms: list[tuple[str, float]]) -> dict[str, Any]:
    """``losses`` of a trip's report: the source energy (kWh) and each term of the ledger's
    loss breakdown (:meth:`~tractive.physics.energy.EnergyLedger.loss_terms`) with its label,
    kWh and fraction of the source (`source_fraction`)."""
    from tractive.physics.energy import J_PER_KWH, LOSS_LABELS

    rows = [
        {"term": k, "label": LOSS_LABELS[k], "energy_kwh": v / J_PER_KWH,
         "source_fraction": v / source}
        for k, v in terms
    ]  # fmt: skip
    return {"source_energy_kwh": source / J_PER_KWH, "terms": rows}


def status_line(summary: dict[str, Any]) -> str:
    """One line that says why a run's status is not ok (empty when it is ok)."""
    status = summary.get("status", "ok")
    if status == "ok":
        return ""
    if status == "trace-missed":
        return (
            f"missed the trace in {summary.get('trace_missed_samples', '?')} time steps, largest "
            f"speed deficit {_num(summary.get('max_speed_deficit_kmh'))} km/h, "
            f"{_num(summary.get('distance_short_m'))} m short"
        )
    if status == "battery empty":
        return (
            f"the battery ran empty (state of charge {_num(summary.get('soc_final'))} at the "
            "end): give a larger battery or a higher initial_soc"
        )
    if status == "over limit":
        return (
            f"above a speed limit or the line speed by up to "
            f"{_num(summary.get('max_overspeed_kmh'))} km/h: a lower limit closer than the "
            "vehicle can brake for, or a time step too coarse to hold the speed (a smaller dt)"
        )
    short = _num(summary.get("distance_short_m"))
    return f"the run did not end as planned ({status}, {short} m short)"


def _num(value: Any) -> str:
    try:
        return f"{float(value):.4g}"
    except (TypeError, ValueError):
        return "?"


def vmax_report(vehicle: Vehicle, grade: float, cap: bool) -> dict[str, Any]:
    """The equilibrium (maximum) speed on ``grade`` (tan α) with the limit that binds, and the
    steepest grade the vehicle can start on (seed §2.2.3)."""
    from tractive.physics.forces import equilibrium_speed, max_grade

    v, limit = equilibrium_speed(vehicle, grade, cap_at_line_speed=cap, with_limit=True)
    steepest, start_limit = max_grade(vehicle, with_limit=True)
    return {
        "vehicle": vehicle.name,
        "grade_percent": grade * 100,
        "equilibrium_speed_mps": v,
        "equilibrium_speed_kmh": v * 3.6,
        "equilibrium_limit": limit,
        "line_speed_kmh": vehicle.line_speed * 3.6,
        "capped": cap,
        "max_grade_percent": steepest * 100,
        "max_grade_limit": start_limit,
        "notes": vmax_notes(vehicle, v),
    }


def vmax_notes(vehicle: Vehicle, speed: float) -> list[str]:
    """What a reader of an equilibrium speed ``speed`` (m/s) must know: that it is above the
    vehicle's line speed VL (the driver brakes to VL; ``--cap`` reports VL), and that it lies
    beyond the last point of the tractive-effort curve, whose last force the model holds
    there (an extrapolation of the data)."""
    notes = []
    if speed > vehicle.line_speed * (1 + 1e-9):
        notes.append(
            f"above the line speed VL = {vehicle.line_speed * 3.6:.4g} km/h: in service the "
            "vehicle brakes to VL (--cap reports VL)"
        )
    curve = vehicle.tractive_effort_curve
    if curve and curve[-1][1] > 0.0 and speed > curve[-1][0] * (1 + 1e-9):
        notes.append(
            f"beyond the tractive-effort curve's last point at {curve[-1][0] * 3.6:.4g} km/h, "
            f"where its last force {curve[-1][1] / 1e3:.4g} kN is held (an extrapolation)"
        )
    return notes


def accel_report(run: AccelerationRun) -> dict[str, Any]:
    """A full-throttle acceleration run (``tractive accel --json``): the vehicle, the speeds,
    the grade, the time (s) and the distance (m) to the speed (counted from the rollout point,
    ``rollout_m`` after the start, passed at ``rollout_time_s``), and per speed band the time
    and the traction limit that binds (:func:`tractive.drive.accel.acceleration_run`)."""
    return {
        "vehicle": run.vehicle.name,
        "from_speed_kmh": run.from_speed * 3.6,
        "to_speed_kmh": run.to_speed * 3.6,
        "grade_percent": run.grade * 100,
        "line_speed_kmh": run.vehicle.line_speed * 3.6,
        "time_s": run.time,
        "distance_m": run.distance,
        "rollout_m": run.rollout,
        "rollout_time_s": run.rollout_time,
        "bands": table_records(run.bands),
    }


def forces_report(fd: ForceDiagram) -> dict[str, Any]:
    """The vehicle and the equilibrium speed per grade of a force diagram (seed Fig. 2.3)."""
    return {"vehicle": fd.vehicle.name, "equilibria": fd.equilibria.to_dict(orient="records")}


def preset_rows(kind: str) -> list[dict[str, Any]]:
    """One row per built-in preset of ``kind`` (:data:`PRESET_KINDS`): its name, description and
    main figures (vehicles: mass, power, an engine's power, line speed, carrier; routes:
    :meth:`Route.summary`;
    cycles: duration and distance; chains: carrier and well-to-tank efficiency)."""
    from tractive.drive.cycles import cycle_names, cycle_preset
    from tractive.drive.route import route_names, route_preset
    from tractive.physics.energy import chain_names, energy_chain
    from tractive.physics.vehicle import preset, preset_names

    if kind == "vehicles":
        return [
            {
                "name": n,
                "description": (v := preset(n)).description,
                "total_mass_kg": v.total_mass,
                "max_power_kw": v.max_power / 1000,
                # a hybrid's max_power is its motor's: the engine's beside it (a review read
                # the hybrid-car's 53 kW as its system power)
                "engine_power_kw": v.engine.max_power / 1000
                if v.engine is not None and v.engine.max_power is not None
                else None,
                "line_speed_kmh": v.line_speed * 3.6,
                "energy_carrier": v.energy_carrier,
            }
            for n in preset_names()
        ]
    if kind == "routes":
        overview = ("elevation_change_m", "total_descent_m")  # Route.summary() has them
        rows = []
        for n in route_names():
            r = route_preset(n)
            row = {k: v for k, v in r.summary().items() if k not in overview}
            rows.append({**row, "description": r.description})
        return rows
    if kind == "cycles":
        return [
            {"name": n, "duration_s": (c := cycle_preset(n)).duration, "distance_m": c.distance}
            for n in cycle_names()
        ]
    if kind == "chains":
        return [
            {
                "name": n,
                "carrier": (chain := energy_chain(n)).carrier,
                "well_to_tank": chain.well_to_tank,
                "description": chain.description,
            }
            for n in chain_names()
        ]
    from tractive.errors import ParameterError

    raise ParameterError("kind", f"must be one of {', '.join(PRESET_KINDS)} (got {kind!r})")
