"""Trip commands of the ``tractive`` command line: demo, presets, vmax, forces, run, cycle.

Options take quantities with units (``50km/h``, ``12t``, ``5%``). Bad input prints one line
naming the field and the allowed range, and exits with code 2.
"""

from __future__ import annotations

from contextlib import nullcontext
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.markup import escape
from rich.table import Table

from tractive.cli.common import (
    ELECTRIC_LABELS,
    ENGINE_LABELS,
    EXIT_STATUS,
    NOT_FOR_HYBRID,
    DtOpt,
    JsonOpt,
    OutOpt,
    VehicleOpt,
    WindOpt,
    YesOpt,
    app,
    check_out_dir,
    check_out_file,
    confirm_size,
    console,
    emit_json,
    fmt,
    frame_table,
    handle_errors,
    labelled_rows,
    memory_bytes,
    progress_bar,
    qty,
    qty_list,
    rows_table,
)
from tractive.errors import ParameterError

PHASE_COLUMNS = [
    ("phase", "phase"),
    ("time_s", "time [s]"),
    ("distance_m", "distance [m]"),
    ("traction_energy_kwh", "WT [kWh]"),
    ("motor_energy_kwh", "WM [kWh]"),
    ("friction_energy_kwh", "WR [kWh]"),
    ("braking_energy_kwh", "WB+WEB [kWh]"),
    ("auxiliary_energy_kwh", "Waux [kWh]"),
]


def _labelled_table(
    title: str, columns: list[tuple[str, str]], rows: list[dict[str, Any]], no_wrap: bool = True
) -> Table:
    """A table of ``rows`` with the (key, label) ``columns``; the phase names left-aligned."""
    table = Table(title=title)
    for key, label in columns:
        left = key == "phase"
        table.add_column(escape(label), justify="left" if left else "right", no_wrap=no_wrap)
    for row in rows:
        table.add_row(*(fmt(row[key]) for key, _ in columns))
    return table


def _phase_table(trip: Any) -> Table:
    rows = trip.phase_table().to_dict(orient="records")
    return _labelled_table("Phases (seed §2.3.3, §2.4.3)", PHASE_COLUMNS, rows)


CYCLE_PHASE_COLUMNS = [
    ("phase", "phase"),
    ("time_s", "time [s]"),
    ("distance_m", "distance [m]"),
    ("mean_speed_kmh", "mean speed [km/h]"),
    ("traction_energy_kwh", "WT [kWh]"),
    ("tank_energy_kwh", "WV [kWh]"),
    ("tank_energy_kwh_per_100km", "WV [kWh/100 km]"),
]


def _cycle_phase_table(rows: list[dict[str, Any]], cycle_name: str, hybrid: bool) -> Table:
    """The cycle's phases and their total; a hybrid's with the battery's energy per phase
    (its WV is the phase's fuel, not charge-balanced: cycle_phases.cycle_phase_table)."""
    km = sum(float(r["distance_m"]) for r in rows) / 1000.0
    time = sum(float(r["time_s"]) for r in rows)
    total = {"phase": "total", "time_s": time, "distance_m": km * 1000.0,
             "mean_speed_kmh": km / time * 3600.0 if time > 0 else 0.0,
             "traction_energy_kwh": sum(float(r["traction_energy_kwh"]) for r in rows),
             "tank_energy_kwh": (wv := sum(float(r["tank_energy_kwh"]) for r in rows)),
             "tank_energy_kwh_per_100km": wv / km * 100.0 if km > 0 else float("nan"),
             "battery_energy_kwh": sum(float(r["battery_energy_kwh"]) for r in rows)}  # fmt: skip
    title = f"Phases of the {cycle_name} test cycle"
    columns = CYCLE_PHASE_COLUMNS
    if hybrid:
        title += " (WV: the phase's fuel; battery: the energy it gave (+) or took (−) in the phase)"
        columns = [*columns, ("battery_energy_kwh", "battery [kWh]")]
    return _labelled_table(title, columns, [*rows, total], no_wrap=False)


TRIP_COLUMNS = 30  # columns of Trip.to_pandas() (for the size estimate of a run)
BYTES_PER_STEP_MEMORY = 8 * (17 * 3 + TRIP_COLUMNS)  # records, their copies and the table
BYTES_PER_STEP_FILES = 8 * TRIP_COLUMNS * 2.5  # CSV (about 12 characters a cell) and Parquet

LONG_RUN = 2_000_000  # steps (about 0.3 s): longer trips show a progress bar on a terminal


def _check_run_size(steps: float, out: Path | None, yes: bool) -> None:
    """Refuse (without --yes) a run whose records need more than half the memory, or whose
    files would exceed 1 GB; both are estimated before the run."""
    confirm_size(steps * BYTES_PER_STEP_MEMORY, "the run", yes, 0.5 * memory_bytes())
    if out is not None:
        confirm_size(steps * BYTES_PER_STEP_FILES, f"the files in {out}", yes)


def _report_trip(trip: Any, out: Path | None, as_json: bool, stem: str, allow_miss: bool) -> None:
    written: list[str] = []
    if out is not None:
        import math

        from tractive.plots.trip import plot_energy, plot_losses, plot_profile

        written = trip.write(str(out), stem)
        plots = [("profile", plot_profile), ("energy", plot_energy)]
        if math.isfinite(trip.ledger.source_energy):  # a powertrain model: its losses
            plots.append(("losses", plot_losses))
        for name, fn in plots:
            p = out / f"{stem}_{name}.png"
            fn(trip, str(p))
            written.append(str(p))
    from tractive.drive.report import trip_report

    data = trip_report(trip)
    summary = data["summary"]
    status = str(summary.get("status", "ok"))
    cycle_phases = data.get("cycle_phases", [])
    label = data.get("epa_label", {})
    if out is not None and label:  # the label beside the summary it is derived from
        import json

        from tractive.io.jsonable import jsonable

        path = out / f"{stem}_summary.json"
        path.write_text(json.dumps(jsonable({**summary, "epa_label": label}), indent=2),
                        encoding="utf-8")  # fmt: skip
    if as_json:
        emit_json({**data, "files": written})
    else:
        title = f"{trip.vehicle.name} — {summary['route']}"
        electric = "soc_final" in summary  # else the electric powertrain's rows are 0
        engine = "fuel_l" in summary  # else the engine's rows are 0
        rows = [
            r
            for r in labelled_rows(summary)
            if (electric or r[0] not in ELECTRIC_LABELS)
            and (engine or r[0] not in ENGINE_LABELS)
            and r[0] not in NOT_FOR_HYBRID.get(str(trip.vehicle.hybrid), frozenset())
        ]
        console.print(rows_table(title, rows))
        console.print(_phase_table(trip))
        if cycle_phases:
            hybrid = trip.vehicle.hybrid is not None
            console.print(_cycle_phase_table(cycle_phases, str(summary["route"]), hybrid))
        if label:
            how = ("battery-electric: unadjusted × 1/0.7" if "label_energy_wall_kwh_per_100km"
                   in label else "derived 5-cycle equations")  # fmt: skip
            console.print(rows_table(f"EPA label ({how}, 40 CFR 600.210-08)", labelled_rows(label)))
        for w in written:
            console.print(f"wrote {w}")
    if status != "ok":
        accepted = allow_miss and status == "trace-missed"
        typer.echo(f"status: {status}: {_status_line(summary, accepted)}", err=True)
        if not accepted:
            raise typer.Exit(EXIT_STATUS)


def _status_line(summary: dict[str, Any], accepted: bool = False) -> str:
    """One line that says why a run's status is not ok, and the exit code (0 when
    ``--allow-trace-miss`` accepted a missed trace: the line said 3 while the command exited 0,
    found by an audit)."""
    from tractive.drive.report import status_line

    if accepted:
        return f"{status_line(summary)} (accepted by --allow-trace-miss: exit code 0)"
    if summary.get("status") == "trace-missed":
        return f"{status_line(summary)} (exit code 3; --allow-trace-miss accepts it)"
    return f"{status_line(summary)} (exit code 3)"


@app.command(short_help="Electric 12 m bus on the built-in urban line.")
@handle_errors
def demo(
    out: OutOpt = None,
    dt: DtOpt = "0.1 s",
    yes: YesOpt = False,
    as_json: JsonOpt = False,
) -> None:
    """Electric 12 m bus on the built-in urban line (9 stops, ±6 %, 30/50 km/h)."""
    from tractive.drive.options import check_dt
    from tractive.drive.trip import estimate_steps, simulate

    check_out_dir(out)
    step = check_dt(qty(dt, "s", "s", "dt"))
    steps = estimate_steps("electric-bus", "demo-urban", step)
    _check_run_size(steps, out, yes)
    with progress_bar("simulating", steps) if steps > LONG_RUN else nullcontext() as tick:
        trip = simulate("electric-bus", "demo-urban", dt=step, progress=tick)
    _report_trip(trip, out, as_json, "demo", False)


@app.command(short_help="List the built-in vehicles, routes, cycles and chains.")
@handle_errors
def presets(
    kind: Annotated[str, typer.Option(help="vehicles, routes, cycles, chains or all.")] = "all",
    as_json: JsonOpt = False,
) -> None:
    """List the built-in vehicles, routes, drive cycles and energy chains."""
    from tractive.drive.report import PRESET_KINDS, preset_rows

    if kind not in (*PRESET_KINDS, "all"):
        raise ParameterError(
            "kind", f"must be one of {', '.join(PRESET_KINDS)}, all (got {kind!r})"
        )
    data = {k: preset_rows(k) for k in PRESET_KINDS if kind in (k, "all")}
    if as_json:
        emit_json(data)
        return
    for section, rows in data.items():  # the table: each description's first sentence
        short = [_table_row(r) for r in rows]
        console.print(frame_table(section, short))


def _table_row(row: dict[str, Any]) -> dict[str, Any]:
    """A preset row of the table: the description's first sentence; an engine's power in the
    max power's cell (a hybrid's max power is its motor's), not a column of its own."""
    out = dict(row)
    if "description" in out:
        out["description"] = _first_sentence(out["description"])
    if "engine_power_kw" in out:
        engine = out.pop("engine_power_kw")
        if engine is not None:
            out["max_power_kw"] = f"{fmt(out['max_power_kw'])}, engine {fmt(engine)}"
    return out


def _first_sentence(text: Any) -> str:
    """The first sentence of a preset's description (the whole one is in ``--json``), without
    its parenthesised details: a table row of two lines, not twenty."""
    import re

    text = str(text).strip()
    while (plain := re.sub(r" ?\([^()]*\)", "", text)) != text:  # innermost brackets first: a
        text = plain  # sentence end inside one ("(about 40 %; ...)") is not the row's end
    return re.split(r"(?<=[a-z0-9])[.:;] ", text, maxsplit=1)[0].rstrip(".").strip()


@app.command(short_help="Maximum speed on a grade, steepest grade to start on.")
@handle_errors
def vmax(
    vehicle: VehicleOpt = "urban-bus",
    grade: Annotated[str, typer.Option(help="Grade [%], e.g. 5 (= 5 %) or '50 ‰'.")] = "0 %",
    cap: Annotated[bool, typer.Option(help="Cap at the vehicle's line speed VL.")] = False,
    as_json: JsonOpt = False,
) -> None:
    """Equilibrium (maximum) speed on a grade: FT(v) = FR(v) + Fgrav (seed §2.2.3), and the
    steepest grade the vehicle can start on, each with the limit that binds (power, motor
    force, effort curve, adhesion, line speed)."""
    from tractive.drive.report import vmax_report
    from tractive.physics.vehicle import load_vehicle

    veh = load_vehicle(vehicle)
    g = qty(grade, "percent", "dimensionless", "grade")
    result = vmax_report(veh, g, cap)
    v, limit = result["equilibrium_speed_mps"], result["equilibrium_limit"]
    steepest, start_limit = result["max_grade_percent"] / 100, result["max_grade_limit"]
    if as_json:
        emit_json(result)
        return
    console.print(
        f"{veh.name} on {g * 100:g} %: v_max = {v * 3.6:.2f} km/h ({v:.3f} m/s), "
        f"limited by {limit}; steepest startable grade {steepest * 100:.1f} % "
        f"(limited by {start_limit})"
    )
    for note in result["notes"]:
        console.print(f"note: v_max is {note}")


@app.command(short_help="Force diagram: traction, resistance + gravity over speed.")
@handle_errors
def forces(
    vehicle: VehicleOpt = "urban-bus",
    grades: Annotated[
        str, typer.Option(help="Comma-separated grades [%], e.g. 0,5,10,18 (at most 20).")
    ] = ("0,5%,10%,18%"),
    plot: Annotated[Path | None, typer.Option(help="Write the force diagram PNG here.")] = None,
    as_json: JsonOpt = False,
) -> None:
    """Force diagram (seed Fig. 2.3): traction and resistance + gravity over speed."""
    from tractive.physics.forces import force_diagram
    from tractive.physics.vehicle import load_vehicle

    check_out_file(plot, "plot", (".png",))
    veh = load_vehicle(vehicle)
    gl = qty_list(grades, "percent", "dimensionless", "grades", max_items=20)
    fd = force_diagram(veh, gl)
    if plot is not None:
        from tractive.plots import plot_force_diagram

        plot_force_diagram(fd, str(plot))
    eq = fd.equilibria
    if as_json:
        from tractive.drive.report import forces_report

        emit_json({**forces_report(fd), "plot": str(plot) if plot else None})
        return
    table = Table(title=f"Equilibrium speeds of {veh.name}")
    for col in ("grade [%]", "equilibrium speed [km/h]", "capped at VL [km/h]", "climbable"):
        table.add_column(escape(col), justify="right")
    for row in eq.itertuples():
        table.add_row(
            fmt(row.grade_fraction * 100),
            fmt(float(row.equilibrium_speed_kmh)),
            fmt(float(row.capped_speed_kmh)),
            "yes" if row.feasible else "no",
        )
    console.print(table)
    if plot is not None:
        console.print(f"wrote {plot}")


# run and cycle share their option definitions (cli.common); their look-alike parameter
# lists (duplicate check) are those shared options in a row.
@app.command(short_help="Simulate a vehicle on a route: profile, time, energies.")
@handle_errors
def run(
    vehicle: VehicleOpt,
    route: Annotated[str, typer.Option(help="Preset name, TOML or CSV file.")],
    dt: DtOpt = "0.1 s",
    scheme: Annotated[str, typer.Option(help="exact (balance closes) or euler (seed).")] = "exact",
    coast: Annotated[
        str, typer.Option(help="Coast when the next stop is closer than this [m], e.g. 300.")
    ] = "0 m",
    passengers: Annotated[
        int | None, typer.Option(help="Override the occupancy (0 to 100,000).")
    ] = None,
    head_wind: WindOpt = "0 km/h",
    out: OutOpt = None,
    yes: YesOpt = False,
    as_json: JsonOpt = False,
) -> None:
    """Simulate a vehicle on a route: profile, running time, energies (seed §2.3–2.4).

    Exit code 3 when the trip does not end as planned (e.g. status stalled)."""
    from tractive.drive.options import check_dt
    from tractive.drive.route import load_route
    from tractive.drive.trip import estimate_steps, simulate
    from tractive.physics.vehicle import load_vehicle

    check_out_dir(out)
    if scheme not in ("exact", "euler"):
        raise ParameterError("scheme", f"must be exact or euler (got {scheme!r})")
    step = check_dt(qty(dt, "s", "s", "dt"))
    coast_m = qty(coast, "m", "m", "coast_distance")
    veh = load_vehicle(vehicle)
    if passengers is not None:
        veh = veh.with_passengers(passengers)
    rt = load_route(route)
    steps = estimate_steps(veh, rt, step)
    _check_run_size(steps, out, yes)
    with progress_bar("simulating", steps) if steps > LONG_RUN else nullcontext() as tick:
        trip = simulate(
            veh,
            rt,
            dt=step,
            scheme=scheme,  # type: ignore[arg-type]
            coast_distance=coast_m,
            head_wind=qty(head_wind, "km/h", "m/s", "head_wind"),
            progress=tick,
        )
    _report_trip(trip, out, as_json, "trip", False)


# Look-alike options of run (duplicate check): the shared option definitions of cli.common.
@app.command(short_help="Follow a drive cycle v(t): forces, energies, missed samples.")
@handle_errors
def cycle(
    vehicle: VehicleOpt = "car",
    cycle: Annotated[
        str, typer.Option("--cycle", help="udds, hwfet, us06, wltc or a CSV file.")
    ] = "udds",
    dt: DtOpt = "1 s",
    allow_trace_miss: Annotated[
        bool,
        typer.Option(
            "--allow-trace-miss", help="Exit 0 even when the vehicle cannot follow the trace."
        ),
    ] = False,
    head_wind: WindOpt = "0 km/h",
    out: OutOpt = None,
    yes: YesOpt = False,
    as_json: JsonOpt = False,
) -> None:
    """Follow a drive cycle v(t): forces, energies, samples the vehicle cannot follow.

    When the vehicle cannot follow the trace the status is trace-missed: one line says how many
    samples it missed, the largest speed deficit and the distance short; exit code 3 unless
    --allow-trace-miss."""
    from tractive.drive.batch import follow_cycle_balanced
    from tractive.drive.cycles import load_cycle
    from tractive.drive.options import check_dt
    from tractive.drive.trip import follow_cycle
    from tractive.physics.vehicle import load_vehicle

    check_out_dir(out)
    step = check_dt(qty(dt, "s", "s", "dt"))
    cyc = load_cycle(cycle)
    _check_run_size(cyc.duration / step, out, yes)
    wind = qty(head_wind, "km/h", "m/s", "head_wind")
    veh = load_vehicle(vehicle)
    if veh.hybrid:  # hybrids: the charge-balanced run (SAE J1711), SOC at the end = the start
        trip = follow_cycle_balanced(veh, cyc, dt=step, head_wind=wind)
    else:
        trip = follow_cycle(veh, cyc, dt=step, head_wind=wind)
    _report_trip(trip, out, as_json, "cycle", allow_trace_miss)
