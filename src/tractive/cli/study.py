"""Command line for network studies (issue 12): ``tractive study plan FILE``, ``tractive study
run FILE [--out DIR]``, ``tractive study query DIR "SQL"`` and ``tractive study report DIR``
(the network outputs: tables and plots; docs/gtfs.md).

``run`` writes each finished chunk as a Parquet part of the results store (default: the folder
``<name>-results`` beside the study file) and, on a store left by an interrupted run, computes
only the chunks still missing; in process, or on Dask with ``--local-cluster N`` or
``--scheduler tcp://host:port`` (tractive.study.cluster).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from tractive.cli import common as c
from tractive.cli.common import JsonOpt, console, emit_json, fmt, handle_errors
from tractive.errors import ParameterError

study_app = c.sub_app(
    "study",
    "Network studies: every trip of a GTFS feed (or routes) x vehicles x conditions.",
    "Network studies: GTFS trips x vehicles x conditions.",
)
FileArg = Annotated[Path, typer.Argument(help="The study file (TOML).", show_default=False)]
StoreArg = Annotated[Path, typer.Argument(help="A results store.", show_default=False)]


def _opt(help: str, **kw: Any) -> Any:
    """An option without a shown default (the help says it)."""
    return typer.Option(help=help, show_default=False, **kw)


@study_app.command("plan", short_help="How many simulations a study has, the estimated time.")
@handle_errors
def plan_cmd(file: FileArg, as_json: JsonOpt = False) -> None:
    """How many simulations the study has and the estimated time (from a short timed probe)."""
    from tractive.study import open_study, plan

    info = plan(open_study(file))
    for line in info["feed_problems"]:
        typer.echo(f"warning: feed: {line}", err=True)
    if as_json:
        emit_json(info)
        return
    console.print(
        f"{info['study']}: {info['trips']} trips x {info['vehicles']} vehicles x "
        f"{info['conditions']} conditions = {info['simulations']:,} simulations in "
        f"{info['chunks']} chunks; estimated {fmt(info['estimated_time_s'])} s "
        f"({fmt(info['probe_simulations_per_s'])} simulations/s in the probe)"
    )


@study_app.command("run", short_help="Run a study in process or on Dask (resumes).")
@handle_errors
def run_cmd(
    file: FileArg,
    out: Annotated[
        Path | None,
        typer.Option(help="Results store (default: <name>-results beside the study file)."),
    ] = None,
    scheduler: Annotated[
        str | None, _opt("Run on the existing Dask cluster with this scheduler (tcp://host:port).")
    ] = None,
    local_cluster: Annotated[
        int | None,
        _opt("Run on a Dask LocalCluster of N worker processes started for this run.", min=1),
    ] = None,
    connect_timeout: Annotated[
        float | None,
        _opt("s to wait for the --scheduler before giving up (default 10 s).", min=0.1),
    ] = None,
    as_json: JsonOpt = False,
) -> None:
    """Run the study: in process (default, the batch kernels on all cores) or on Dask
    (--local-cluster N, --scheduler ADDRESS); an interrupted run goes on where it stopped."""
    from tractive.study import open_study, run

    if scheduler is not None and local_cluster is not None:
        raise ParameterError("scheduler", "give --scheduler or --local-cluster, not both")
    study = open_study(file)
    for line in study.problems:
        typer.echo(f"warning: feed: {line}", err=True)
    folder = out if out is not None else file.resolve().parent / f"{study.spec.name}-results"
    info = run(
        study,
        folder,
        progress=not as_json,
        scheduler=scheduler,
        local_cluster=local_cluster,
        connect_timeout=connect_timeout,
    )
    if as_json:
        emit_json(info)
        return
    console.print(
        f"{info['study']}: {info['chunks_run']} chunks run ({info['chunks_already_done']} "
        f"already done), {info['simulations_run']:,} simulations in {fmt(info['elapsed_s'])} s "
        f"({fmt(info['simulations_per_s'])}/s, {info['mode']}); results in {info['out']}"
    )


@study_app.command("query", short_help="Query a results store with DuckDB (view: results).")
@handle_errors
def query_cmd(
    folder: StoreArg,
    sql: Annotated[str, typer.Argument(help='SQL on the view "results".', show_default=False)],
    as_json: JsonOpt = False,
) -> None:
    """Query a results store with DuckDB (the view ``results`` holds every row)."""
    from tractive.study import query

    df = query(folder, sql)
    if as_json:
        emit_json({"columns": list(df.columns), "rows": df.to_dict(orient="records")})
        return
    console.print(c.frame_table("results", df.to_dict(orient="records")))


_ROUTE_COLS = (
    ("route_id", "route"), ("vehicle", "vehicle"), ("trips", "trips"),
    ("energy_kwh_per_km", "energy/km [kWh/km]"),
    ("energy_kwh_per_km_mean", "trip mean [kWh/km]"),
    ("energy_kwh_per_km_min", "min [kWh/km]"), ("energy_kwh_per_km_max", "max [kWh/km]"),
    ("delay_s_max", "max delay [s]"), ("late_share", "late share [-]"),
    ("peak_traction_power_kw", "peak traction [kW]"),
    ("peak_battery_power_kw", "peak battery [kW]"),
)  # fmt: skip
_CONDITION_COLS = (
    ("passengers", "pax"), ("temperature_c", "temp. [°C]"), ("auxiliary_power_w", "aux. [W]"),
    ("aggressiveness", "aggr. [-]"),
)  # fmt: skip
"""The condition columns a day or battery row shows, those the study varies (two conditions
with the same passengers and temperature differ by another: a new user's trial saw 742 and
737 kWh for "the same" condition, the aggressiveness not shown)."""
_DAY_COLS = (
    ("vehicle", "vehicle"), ("condition", "condition"), *_CONDITION_COLS,
    ("service_id", "service"),
    ("trips", "trips"), ("blocks", "blocks"),
    ("energy_kwh", "energy [kWh]"), ("wall_energy_kwh", "wall [kWh]"), ("fuel_l", "fuel [L]"),
    ("late_trips", "late trips"),
)  # fmt: skip
_BATTERY_COLS = (
    ("vehicle", "vehicle"), ("condition", "condition"), *_CONDITION_COLS,
    ("usable_energy_kwh", "usable [kWh]"), ("blocks", "blocks"),
    ("feasible_blocks", "feasible"), ("feasible_share", "share [-]"),
    ("max_draw_kwh_max", "largest block draw [kWh]"),
)  # fmt: skip


def _show(title: str, df: Any, cols: tuple[tuple[str, str], ...]) -> None:
    keep = tuple((k, h) for k, h in cols if k in df.columns)
    console.print(c.frame_table(title, df.to_dict(orient="records"), keep))


@study_app.command("report", short_help="Energy per trip, block and day; late trips; plots.")
@handle_errors
def report_cmd(
    folder: StoreArg,
    late: Annotated[
        str, typer.Option(help="Delay beyond which a trip is late [min] (default 1 min).")
    ] = "1 min",
    battery: Annotated[
        str | None,
        _opt(
            "Usable battery energy for a block [kWh], for every electric vehicle (default: "
            "each vehicle's battery capacity x its initial state of charge)."
        ),
    ] = None,
    out: Annotated[
        Path | None,
        _opt("Directory for the tables (CSV, Parquet) and PNG plots (default DIR/report)."),
    ] = None,
    as_json: JsonOpt = False,
) -> None:
    """Network outputs of a results store: energy per trip, block and service day per vehicle
    and condition, running time against the schedule (late trips), peak power and energy per
    km per route, the share of blocks a battery can run; tables and plots written to --out."""
    from tractive.plots.network import plot_network
    from tractive.study.network import network_report, write_tables
    from tractive.study.store import check_store

    check_store(folder)
    late_s = c.qty(late, "min", "s", "late")
    battery_j = c.optional_qty(battery, "kWh", "J", "battery")
    target = c.check_out_dir(out if out is not None else folder / "report")
    rep = network_report(folder, late=late_s, battery=battery_j)
    assert target is not None
    files = [str(p) for p in write_tables(rep, target)]
    files += [str(p) for p in plot_network(rep.routes, rep.route_day, rep.late_margin_s, target)]
    for line in rep.notes:
        typer.echo(f"note: {line}", err=True)
    if as_json:
        from tractive.study.network import report_dict

        emit_json({**report_dict(rep, rows=False), "files": files})
        return
    _show("energy and peak power per route (over trips and conditions)", rep.routes, _ROUTE_COLS)
    _show("per service day", rep.days, _DAY_COLS)
    _show("blocks without recharging", rep.battery, _BATTERY_COLS)
    n_late = int(rep.trips["late"].sum())
    console.print(
        f"{n_late} of {len(rep.trips)} trip simulations late (delay > {fmt(late_s / 60)} min); "
        f"{len(files)} files in {target}"
    )
