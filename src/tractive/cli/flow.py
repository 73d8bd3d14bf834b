"""Command line for levels of service, queues, modes and random arrivals (seed §2.5.4–2.6).

``tractive los``, ``tractive queue``, ``tractive modes`` and ``tractive arrivals``; every command
has ``--json``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from tractive.cli.capacity import PlotOpt, _report, plot_command
from tractive.cli.common import (
    JsonOpt,
    app,
    check_out_dir,
    console,
    count,
    emit_json,
    frame_table,
    handle_errors,
    optional_qty,
    progress_bar,
    qty,
    qty_list,
    rows_table,
)

MAX_COUNT = 10_000
"""Largest n of the arrivals table (P(n) of a larger n is below any printable number for flows a
road or stop carries in the intervals one counts)."""
MAX_MC = 100_000_000
"""Most red periods of a Monte Carlo estimate (about 20-30 s on the 2-core development machine;
enough for a probability of 1e-6 within about 10 %)."""

MODE_COLUMNS = (
    ("mode", "mode"), ("law", "law"), ("stations", "stations"), ("capacity_veh_per_h", "veh/h"),
    ("critical_speed_kmh", "v_crit [km/h]"), ("capacity_full_pax_per_h", "pphpd (full)"),
    ("capacity_occupancy_pax_per_h", "pphpd (occupancy)"),
    ("line_length_per_passenger_m", "m of line per pax"),
)  # fmt: skip
"""The columns of the modes table: (key of ``compare_modes()``, header)."""


LOS_ROWS = (
    ("los", ("density_veh_per_km", "range_veh_per_km", "veh/km"),
     ("density", "level of service", "LOS range")),
    ("urban_los", ("speed_ratio", "ratio_range", ""),
     ("speed / free speed", "urban level of service", "LOS range (share of VF)")),
)  # fmt: skip
"""The rows of ``tractive los``, by the level's key in ``los_report``: (the keys of the value and
of its range, their unit), (the labels of the value, the level and the range)."""


# Look-alike command of capacity.greenshields_cmd (duplicate check): other options and builder.
@app.command("los", short_help="HCM 2000 level of service by density or share of VF.")
@handle_errors
def los_cmd(
    density: Annotated[
        str | None, typer.Option(help="Density [veh/km], e.g. 15 (highways).")
    ] = None,
    speed: Annotated[str | None, typer.Option(help="Average travel speed [km/h] (urban).")] = None,
    free_speed: Annotated[
        str | None, typer.Option(help="Free-flow speed VF [km/h] (urban).")
    ] = None,
    as_json: JsonOpt = False,
) -> None:
    """HCM 2000 level of service: by density (Tab. 2.5) or by share of VF (Tab. 2.6)."""
    from tractive.traffic.report import los_report

    rho = optional_qty(density, "veh/km", "1/m", "density")
    v = optional_qty(speed, "km/h", "m/s", "speed")
    vf = optional_qty(free_speed, "km/h", "m/s", "free_speed")
    result = los_report(rho, v, vf)
    if "table" in result:
        if as_json:
            emit_json(result)
        else:
            console.print(frame_table("HCM 2000 levels of service", result["table"]))
        return
    rows: list[tuple[str, Any, str]] = []
    for level, (value, bounds, unit), (value_label, level_label, range_label) in LOS_ROWS:
        if level in result:
            lo, hi = result[bounds]
            rows += [
                (value_label, result[value], unit),
                (level_label, result[level], ""),
                (range_label, f"{lo:g}–{hi:g}", unit),
            ]
    if as_json:
        emit_json(result)
        return
    console.print(rows_table("Level of service (HCM 2000)", rows))


# Look-alike command of capacity.spacing_cmd (duplicate check): other options and builder.
@plot_command(app, "queue", "Probability that a red light's queue outgrows its buffer.")
def queue_cmd(
    flow: Annotated[str, typer.Option(help="Arrival flow [veh/h], e.g. 600.")] = "600 veh/h",
    red: Annotated[str, typer.Option(help="Red time TR [s].")] = "30 s",
    buffer: Annotated[str, typer.Option(help="Buffer length LB [m].")] = "60 m",
    vehicle_length: Annotated[str, typer.Option(help="Space per queued vehicle LV [m].")] = "6 m",
    target: Annotated[
        str | None,
        typer.Option(help="Target overflow probability [-] in (0, 1): the buffer needed."),
    ] = None,
    monte_carlo: Annotated[
        int,
        typer.Option(help=f"Also estimate by simulating this many red periods (0 to {MAX_MC:,})."),
    ] = 0,
    seed: Annotated[int | None, typer.Option(help="Random seed of the Monte Carlo run.")] = None,
    plot: PlotOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Probability that the queue of a red light outgrows its buffer (seed §2.6, Fig. 2.23)."""
    from tractive.traffic.arrivals import queue_report
    from tractive.traffic.monte_carlo import overflow_monte_carlo

    lam = qty(flow, "veh/h", "1/s", "flow")
    tr = qty(red, "s", "s", "red_time")
    lb = qty(buffer, "m", "m", "buffer_length")
    lv = qty(vehicle_length, "m", "m", "vehicle_length")
    p_target = optional_qty(target, "dimensionless", "dimensionless", "target")
    count(monte_carlo, "monte_carlo", 0, MAX_MC)
    rep = queue_report(lam, tr, lb, lv, p_target)
    extra: tuple[tuple[str, Any, str], ...] = ()
    if monte_carlo > 0:
        with progress_bar("Monte Carlo", monte_carlo) as tick:
            mc = overflow_monte_carlo(
                lam, tr, int(rep["buffer_vehicles"]), cycles=monte_carlo, seed=seed, progress=tick
            )
        from tractive.traffic.report import monte_carlo_report

        rep["monte_carlo"] = monte_carlo_report(mc)
        interval = f"{mc.probability:.4g} [{mc.lower:.4g}, {mc.upper:.4g}]"
        extra = (("Monte Carlo P(n > NB)", interval, f"{mc.confidence:.0%} CI"),)
    if plot is not None:
        from tractive.plots.arrivals import plot_queue_overflow
        from tractive.traffic.arrivals import MAX_MEAN_COUNT

        # half and twice the red time beside it, where the Poisson tail is still accurate
        reds = [x for x in (tr / 2, tr, 2 * tr) if x == tr or lam * x <= MAX_MEAN_COUNT]
        plot_queue_overflow(lam, reds, path=str(plot))
    _report("Queue at a red light", rep, as_json, plot, extra)


@plot_command(app, "modes", "Theoretical capacities of transport modes.")
def modes_cmd(
    plot: PlotOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Theoretical capacities of transport modes under their spacing laws (seed §2.5, §2.7)."""
    from tractive.traffic.modes import compare_modes

    table = compare_modes()
    if plot is not None:
        from tractive.plots.capacity import plot_modes

        plot_modes(table, path=str(plot))
    records = table.to_dict(orient="records")
    if as_json:
        emit_json({"modes": records, "plot": str(plot) if plot else None})
        return
    title = "Theoretical line capacity of modes (stations none: an open line without stops)"
    console.print(frame_table(title, records, MODE_COLUMNS))
    if plot is not None:
        console.print(f"wrote {plot}")


# Look-alike options of capacity.signal_cmd (duplicate check): other options and builder.
@app.command("arrivals", short_help="Random flow: exponential headways, Poisson arrivals P(n).")
@handle_errors
def arrivals_cmd(
    flow: Annotated[
        str, typer.Option(help="Mean flow λ [veh/h], e.g. 360 or 0.1/s.")
    ] = "360 veh/h",
    durations: Annotated[
        str,
        typer.Option(help="Comma-separated counting intervals t [s], e.g. 10,30,60 (at most 20)."),
    ] = "10 s,30 s,60 s",
    max_count: Annotated[
        int, typer.Option(help=f"Largest n in the P(n) table (0 to {MAX_COUNT:,}).")
    ] = 15,
    plot: Annotated[
        Path | None, typer.Option(help="Directory for Fig. 2.21 and 2.22 (PNG).")
    ] = None,
    as_json: JsonOpt = False,
) -> None:
    """Random flow: exponential headways and Poisson arrivals P(n) in t (seed §2.6)."""
    from tractive.traffic.report import arrivals_report

    check_out_dir(plot, "plot")
    lam = qty(flow, "veh/h", "1/s", "arrival_rate")
    ts = qty_list(durations, "s", "s", "durations", max_items=20)
    count(max_count, "max_count", 0, MAX_COUNT)
    result = arrivals_report(lam, ts, max_count)
    pmf = result["pmf"]  # one record per (n, duration), n first
    table = [
        {
            "n": k,
            **{f"P(n) in {t:g} s": pmf[k * len(ts) + j]["probability"] for j, t in enumerate(ts)},
        }
        for k in range(max_count + 1)
    ]
    if plot is not None:
        from tractive.plots.arrivals import plot_arrivals_pmf, plot_headway_pdf

        plot.mkdir(parents=True, exist_ok=True)
        files = [str(plot / "headway_pdf.png"), str(plot / "arrivals_pmf.png")]
        plot_headway_pdf((lam,), path=files[0])
        plot_arrivals_pmf(lam, ts, path=files[1])
        result["plots"] = files
    if as_json:
        emit_json(result)
        return
    console.print(
        rows_table(
            "Random flow (exponential headways)",
            [
                ("flow λ", lam * 3600, "veh/h"),
                ("mean headway 1/λ", result["mean_headway_s"], "s"),
                ("headway variance 1/λ²", result["headway_variance_s2"], "s²"),
            ],
        )
    )
    console.print(frame_table("Poisson arrivals P(n)", table))
    for f in result.get("plots", []):
        console.print(f"wrote {f}")
