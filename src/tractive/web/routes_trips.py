"""Endpoints of one vehicle: presets, the demo trip, a trip on a route, a drive cycle (built in
or inline), their downloads, the acceleration run, the maximum speed and the force diagram
(``tractive presets|demo|run|cycle|accel|vmax|forces``). The numbers are the library's
(:mod:`tractive.drive.report`); the endpoints are plain
``def`` functions, which FastAPI runs in its thread pool, so that users do not wait for each
other."""

from __future__ import annotations

import io
from typing import Annotated, Any, Literal

import numpy as np
from fastapi import APIRouter, HTTPException, Query
from fastapi.responses import Response

from tractive.web import limits as L
from tractive.web.inputs import (
    Inputs,
    check_count,
    check_work,
    cycle_of,
    dumps,
    route_of,
    vehicle_of,
)
from tractive.web.schemas import AccelIn, CycleIn, ForcesIn, SeriesIn, TripIn, VmaxIn
from tractive.web.warned import with_warnings

router = APIRouter()

KINDS = ("vehicles", "routes", "cycles", "chains", "scenarios")
Format = Literal["csv", "parquet", "json"]
CURVE_COLUMNS = ("speed_kmh", "traction_force_n", "total_resistance_n", "gravity_force_n")
"""The columns of a force diagram's curves (``ForceDiagram.table``)."""
MEDIA = {"csv": "text/csv", "parquet": "application/vnd.apache.parquet", "json": "application/json"}


def json_response(obj: Any) -> Response:
    """``obj`` as compact JSON (NaN as null), without FastAPI's generic encoder (a time series
    of thousands of numbers would cost more there than the run), with the request's warnings
    (:mod:`tractive.web.warned`)."""
    return Response(dumps(with_warnings(obj)), media_type="application/json")


def _rows(kind: str) -> list[dict[str, Any]]:
    if kind == "scenarios":
        from tractive.microsim.report import scenario_rows

        return scenario_rows()
    from tractive.drive.report import preset_rows

    return preset_rows(kind)


@router.get("/presets", summary="All built-in presets")
def presets() -> Response:
    """The built-in vehicles, routes, drive cycles, energy chains and scenarios."""
    return json_response({k: _rows(k) for k in KINDS})


@router.get("/presets/{kind}", summary="Built-in presets of one kind")
def presets_of(kind: str) -> Response:
    """One kind of preset: vehicles, routes, cycles, chains or scenarios (404 for another)."""
    if kind not in KINDS:
        raise HTTPException(404, f"unknown preset kind {kind!r}; one of {', '.join(KINDS)}")
    return json_response({kind: _rows(kind)})


@router.get("/presets/vehicles/{name}", summary="One built-in vehicle, as its TOML keys")
def vehicle_preset(name: str) -> Response:
    """The vehicle's data with units (the keys of a vehicle TOML file: usable as an inline
    ``vehicle`` of a request) and its main figures; 404 for an unknown name."""
    import tomllib

    from tractive.errors import UnknownPresetError
    from tractive.physics.vehicle import preset

    try:
        veh = preset(name)
    except UnknownPresetError as exc:
        raise HTTPException(404, str(exc)) from None
    figures = {
        "total_mass_kg": veh.total_mass,
        "equivalent_mass_kg": veh.equivalent_mass,
        "max_power_kw": veh.max_power / 1000,
        "line_speed_kmh": veh.line_speed * 3.6,
        "tractive_force_limit_kn": veh.tractive_force_limit / 1000,
    }
    return json_response({"name": veh.name, "vehicle": tomllib.loads(veh.to_toml()), **figures})


# ---- trips ---------------------------------------------------------------------------------
def run_trip(body: TripIn, u: Inputs) -> Any:
    """The trip of ``body`` (:func:`tractive.drive.trip.simulate`) within the step limit."""
    from tractive.drive.options import check_dt
    from tractive.drive.trip import estimate_steps, simulate

    v = u.fields(body)
    dt, coast, wind = check_dt(v["dt"]), v["coast_distance"], v["head_wind"]
    veh = vehicle_of(body.vehicle)
    if body.passengers is not None:
        veh = veh.with_passengers(check_count(body.passengers, "passengers", 0, 100_000))
    rt = route_of(body.route)
    check_work("dt", estimate_steps(veh, rt, dt), L.MAX_TRIP_STEPS, "time steps")
    return simulate(veh, rt, dt=dt, scheme=body.scheme, coast_distance=coast, head_wind=wind)


def run_cycle(body: CycleIn, u: Inputs) -> Any:
    """The drive cycle of ``body`` (hybrids: charge-balanced, as ``tractive cycle``)."""
    from tractive.drive.batch import follow_cycle_balanced
    from tractive.drive.options import check_dt
    from tractive.drive.trip import follow_cycle

    v = u.fields(body)
    dt, wind = check_dt(v["dt"]), v["head_wind"]
    cyc = cycle_of(body.cycle)
    check_work("dt", cyc.duration / dt, L.MAX_TRIP_STEPS, "time steps")
    veh = vehicle_of(body.vehicle)
    if veh.hybrid:
        return follow_cycle_balanced(veh, cyc, dt=dt, head_wind=wind)
    return follow_cycle(veh, cyc, dt=dt, head_wind=wind)


def series(trip: Any, body: SeriesIn) -> dict[str, Any] | None:
    """The time series for a plot: ``columns`` of :meth:`Trip.to_pandas` (only those are
    computed, :meth:`Trip.columns`), every k-th sample (k = ``stride``) so that at most
    ``points`` remain, the first and the last sample kept."""
    if body.points == 0:
        return None
    from tractive.errors import ParameterError, did_you_mean

    check_count(body.points, "points", 0, L.MAX_POINTS)
    names = trip.column_names()
    cols = list(body.columns or L.SERIES_COLUMNS)
    if body.columns is None and "state_of_charge" in names:
        cols.append("state_of_charge")
    for c in cols:
        if c not in names:
            raise ParameterError("columns", f"unknown column {c!r}; {did_you_mean(c, names)}")
    n = len(trip.trajectory)
    stride = max(1, -(-n // body.points))
    idx = np.arange(0, n, stride)
    if idx[-1] != n - 1:
        idx = np.append(idx, n - 1)
    table = trip.columns(cols)
    columns = {c: _plain(table[c][idx]) for c in cols}
    return {"samples": n, "points": len(idx), "stride": stride, "columns": columns}


def _plain(col: np.ndarray) -> Any:
    """A column for orjson: numbers and booleans as the array, text (the phase) as a list."""
    return col if col.dtype.kind in "fiub" else col.tolist()


def trip_json(trip: Any, body: SeriesIn) -> dict[str, Any]:
    """``tractive run --json``'s report, the run's status (with a line saying why it is not
    ok), the energy ledger with its balance residual, and the time series."""
    from tractive.drive.report import status_line, trip_report

    data = trip_report(trip)
    summary = data["summary"]
    return {
        "status": summary["status"],
        "status_message": status_line(summary) or None,
        **data,
        "ledger": {k: summary[k] for k in trip.ledger_columns() if k in summary},
        "series": series(trip, body),
    }


@router.get("/demo", summary="The demo trip (tractive demo)")
def demo(
    points: int = Query(1000, description=f"Samples per series column, 0 to {L.MAX_POINTS:,}"),
) -> Response:
    """The electric 12 m bus on the built-in urban line, dt = 0.1 s."""
    body = TripIn.model_validate({"points": points})
    with Inputs() as u:
        return json_response(trip_json(run_trip(body, u), body))


@router.post("/trip", summary="A vehicle on a route (tractive run)")
def trip(body: TripIn) -> Response:
    """Profile, running time, energies and ledger of a trip (seed §2.3-2.4); at most
    500,000 time steps (work limit)."""
    with Inputs() as u:
        return json_response(trip_json(run_trip(body, u), body))


@router.post("/cycle", summary="A vehicle on a drive cycle (tractive cycle)")
def cycle(body: CycleIn) -> Response:
    """Forces, energies, samples the vehicle cannot follow (``status`` trace-missed), the test
    cycle's phases and EPA label values; at most 500,000 time steps (work limit)."""
    with Inputs() as u:
        return json_response(trip_json(run_cycle(body, u), body))


def column(col: Any) -> Any:
    """A table column for JSON: numbers as an array, categories (the phase) as text."""
    return col.to_numpy() if col.dtype.kind in "fiub" else col.astype(str).tolist()


def frame_response(
    df: Any, fmt: Format, stem: str, extra: dict[str, Any] | None = None
) -> Response:
    """A table as a download: CSV, Parquet (pandas' writers, as ``--out``), or JSON
    (``{"columns": {name: [...]}}`` and ``extra``), named ``stem.fmt``."""
    if fmt == "csv":
        content = df.to_csv(index=False).encode("utf-8")
    elif fmt == "parquet":
        buf = io.BytesIO()
        df.to_parquet(buf, index=False)
        content = buf.getvalue()
    else:
        content = dumps({**(extra or {}), "columns": {str(c): column(df[c]) for c in df.columns}})
    headers = {"Content-Disposition": f'attachment; filename="{stem}.{fmt}"'}
    return Response(content, media_type=MEDIA[fmt], headers=headers)


def download(trip: Any, fmt: Format, stem: str) -> Response:
    """The full time series of ``trip`` (``Trip.to_pandas``: every sample, SI with unit
    suffixes; JSON with the summary)."""
    extra = {"summary": trip.summary()} if fmt == "json" else None
    return frame_response(trip.to_pandas(), fmt, stem, extra)


@router.post("/trip/download", summary="A trip's time series as CSV, Parquet or JSON")
def trip_download(body: TripIn, format: Annotated[Format, Query()] = "csv") -> Response:
    """Every sample of the trip (the columns of ``tractive run --out``'s CSV)."""
    with Inputs() as u:
        return download(run_trip(body, u), format, "trip")


@router.post("/cycle/download", summary="A drive cycle's time series as CSV, Parquet or JSON")
def cycle_download(body: CycleIn, format: Annotated[Format, Query()] = "csv") -> Response:
    """Every sample of the drive cycle (the columns of ``tractive cycle --out``'s CSV)."""
    with Inputs() as u:
        return download(run_cycle(body, u), format, "cycle")


# ---- acceleration --------------------------------------------------------------------------
@router.post("/accel", summary="Full-throttle acceleration (tractive accel)")
def accel(body: AccelIn) -> Response:
    """The time and distance to a speed at full traction (e.g. 0-100 km/h) and, per speed band,
    the traction limit that binds (power, motor force, effort curve, adhesion): ``tractive
    accel --json``'s answer. The run lasts at most 600 s, so at most 500,000 time steps (work
    limit: dt >= 0.0012 s)."""
    from tractive.drive.accel import MAX_RUN_TIME, acceleration_run
    from tractive.drive.options import check_dt
    from tractive.drive.report import accel_report

    with Inputs() as u:
        v = u.fields(body)
        check_work("dt", MAX_RUN_TIME / check_dt(v["dt"]), L.MAX_TRIP_STEPS, "time steps")
        run = acceleration_run(
            vehicle_of(body.vehicle),
            v["to_speed"],
            from_speed=v["from_speed"],
            grade=v["grade"],
            band=v["band"],
            dt=v["dt"],
            rollout=v["rollout"],
        )
    return json_response(accel_report(run))


# ---- forces --------------------------------------------------------------------------------
@router.post("/vmax", summary="Maximum speed on a grade (tractive vmax)")
def vmax(body: VmaxIn) -> Response:
    """FT(v) = FR(v) + Fgrav (seed §2.2.3) and the steepest startable grade, with the limits
    that bind."""
    from tractive.drive.report import vmax_report

    with Inputs() as u:
        grade = u.fields(body)["grade"]
        return json_response(vmax_report(vehicle_of(body.vehicle), grade, body.cap))


@router.post("/forces", summary="Force diagram and equilibrium speeds (tractive forces)")
def forces(body: ForcesIn) -> Response:
    """Seed Fig. 2.3: per grade, the traction FT(v) and the resistance + gravity over 300
    speeds (``curves``, for a plot) and the equilibrium speed; at most 20 grades."""
    from tractive.drive.report import forces_report
    from tractive.physics.forces import force_diagram

    with Inputs() as u:
        grades = u.q_list(body.grades, "percent", "dimensionless", "grades", L.MAX_GRADES)
        fd = force_diagram(vehicle_of(body.vehicle), grades)
    curves = [
        {"grade_percent": float(g) * 100, **{c: part[c].to_numpy() for c in CURVE_COLUMNS}}
        for g, part in fd.table.groupby("grade_fraction", sort=False)
    ]
    return json_response({**forces_report(fd), "curves": curves})
