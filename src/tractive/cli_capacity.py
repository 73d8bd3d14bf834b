"""Command line for flows, capacity and random arrivals (seed §2.5–2.6).

``tractive capacity spacing|greenshields|bike|rail|signal``, ``tractive los``,
``tractive queue`` and ``tractive modes``; every command has ``--json``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer

from tractive.cli_common import (
    JsonOpt,
    app,
    check_out_dir,
    check_out_file,
    console,
    count,
    emit_json,
    frame_table,
    handle_errors,
    progress_bar,
    qty,
    qty_list,
    quantity_or_inf,
    rows_table,
)
from tractive.errors import ParameterError

MAX_COUNT = 10_000
"""Largest n of the arrivals table (P(n) of a larger n is below any printable number for flows a
road or stop carries in the intervals one counts)."""
MAX_MC = 100_000_000
"""Most red periods of a Monte Carlo estimate (about 20-30 s on the 2-core development machine;
enough for a probability of 1e-6 within about 10 %)."""

capacity_app = typer.Typer(
    help="Line capacity: minimum spacing, Greenshields, bike lanes, rail signalling, signals.",
    no_args_is_help=True,
    rich_markup_mode=None,
)
app.add_typer(capacity_app, name="capacity")

PlotOpt = Annotated[Path | None, typer.Option("--plot", help="Write the figure (PNG) here.")]


def _report(
    title: str,
    result: dict[str, Any],
    rows: list[tuple[str, Any, str]],
    as_json: bool,
    plot: Path | None,
) -> None:
    if plot is not None:
        result["plot"] = str(plot)
    if as_json:
        emit_json(result)
        return
    console.print(rows_table(title, rows))
    if plot is not None:
        console.print(f"wrote {plot}")


@capacity_app.command("spacing")
@handle_errors
def spacing_cmd(
    reaction_time: Annotated[
        str, typer.Option(help="System delay / reaction time TE [s].")
    ] = "0.5 s",
    emergency: Annotated[
        str, typer.Option(help="Follower's emergency deceleration aE [m/s²].")
    ] = "3 m/s^2",
    failure: Annotated[
        str, typer.Option(help="Leader's failure deceleration aF [m/s²] ('inf' = brick wall).")
    ] = "5 m/s^2",
    length: Annotated[str, typer.Option(help="Vehicle length L [m].")] = "3 m",
    line_speed: Annotated[
        str | None, typer.Option(help="Line speed VL [km/h] (needed when aF <= aE).")
    ] = None,
    plot: PlotOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Capacity at minimum safe spacing (seed §2.5.3, Eq. 2.6, Figs. 2.14/2.15)."""
    from tractive.capacity import (
        min_spacing_capacity,
        min_spacing_flow,
        numeric_capacity,
    )

    check_out_file(plot, "plot", (".png",))
    te = qty(reaction_time, "s", "s", "reaction_time")
    ae = qty(emergency, "m/s**2", "m/s**2", "emergency_deceleration")
    af = quantity_or_inf(failure, "m/s**2", "m/s**2", "failure_deceleration")
    lv = qty(length, "m", "m", "vehicle_length")
    vl = qty(line_speed, "km/h", "m/s", "line_speed") if line_speed else None
    cap = min_spacing_capacity(te, ae, af, lv, vl)
    upper = vl if vl is not None else max(3.0 * cap.critical_speed, 1.0)
    num = numeric_capacity(lambda v: min_spacing_flow(v, te, ae, af, lv), upper)
    if plot is not None:
        from tractive.plots.capacity import plot_min_spacing_flow

        plot_min_spacing_flow(te, ae, af, lv, line_speed=vl or upper, path=str(plot))
    result = {
        "reaction_time_s": te,
        "emergency_deceleration_mps2": ae,
        "failure_deceleration_mps2": af,
        "brick_wall": math.isinf(af),
        "vehicle_length_m": lv,
        "line_speed_kmh": vl * 3.6 if vl else None,
        "capacity_veh_per_h": cap.capacity_per_hour,
        "critical_speed_kmh": cap.critical_speed_kmh,
        "space_headway_m": cap.space_headway,
        "at_line_speed": cap.at_line_speed,
        "numeric_capacity_veh_per_h": num.capacity_per_hour,
        "numeric_critical_speed_kmh": num.critical_speed_kmh,
    }
    rows = [
        ("capacity Q", cap.capacity_per_hour, "veh/h"),
        ("critical speed v_crit", cap.critical_speed_kmh, "km/h"),
        ("space headway at v_crit", cap.space_headway, "m"),
        ("reached at the line speed", str(cap.at_line_speed), ""),
        ("numeric check: Q", num.capacity_per_hour, "veh/h"),
        ("numeric check: v_crit", num.critical_speed_kmh, "km/h"),
    ]
    _report("Capacity at minimum safe spacing", result, rows, as_json, plot)


@capacity_app.command("greenshields")
@handle_errors
def greenshields_cmd(
    free_speed: Annotated[str, typer.Option(help="Free-flow speed VF [km/h].")] = "90 km/h",
    jam_density: Annotated[
        str, typer.Option(help="Jam density ρJ [veh/km], e.g. 100.")
    ] = "100 veh/km",
    wave_speed: Annotated[
        str | None,
        typer.Option(help="Backward wave speed w [km/h]: also the triangular diagram."),
    ] = None,
    plot: PlotOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Greenshields capacity Q = VF·ρJ/4 at v_crit = VF/2 (seed §2.5.4, Fig. 2.17)."""
    from tractive.flow import greenshields_capacity, triangular_capacity

    check_out_file(plot, "plot", (".png",))
    vf = qty(free_speed, "km/h", "m/s", "free_speed")
    rj = qty(jam_density, "veh/km", "1/m", "jam_density")
    cap = greenshields_capacity(vf, rj)
    result: dict[str, Any] = {
        "free_speed_kmh": vf * 3.6,
        "jam_density_veh_per_km": rj * 1000,
        "capacity_veh_per_h": cap.capacity_per_hour,
        "critical_speed_kmh": cap.critical_speed_kmh,
        "critical_density_veh_per_km": cap.critical_density_per_km,
    }
    rows = [
        ("capacity Q", cap.capacity_per_hour, "veh/h"),
        ("critical speed v_crit", cap.critical_speed_kmh, "km/h"),
        ("critical density", cap.critical_density_per_km, "veh/km"),
    ]
    if wave_speed is not None:
        w = qty(wave_speed, "km/h", "m/s", "wave_speed")
        tri = triangular_capacity(vf, rj, w)
        result["triangular_capacity_veh_per_h"] = tri.capacity_per_hour
        result["triangular_critical_density_veh_per_km"] = tri.critical_density_per_km
        rows += [
            ("triangular: capacity", tri.capacity_per_hour, "veh/h"),
            ("triangular: critical density", tri.critical_density_per_km, "veh/km"),
        ]
    if plot is not None:
        if wave_speed is not None:
            from tractive.plots.flow import plot_fundamental_diagrams

            plot_fundamental_diagrams(vf, rj, w, path=str(plot))
        else:
            from tractive.plots.flow import plot_greenshields

            plot_greenshields(vf, rj, path=str(plot))
    _report("Greenshields model", result, rows, as_json, plot)


@capacity_app.command("bike")
@handle_errors
def bike_cmd(
    width: Annotated[str, typer.Option(help="Bike lane width [m].")] = "3.5 m",
    free_speed: Annotated[str, typer.Option(help="Free speed VF [km/h].")] = "12 mph",
    plot: PlotOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Bike-lane capacity with the Greenshields model (seed §2.5.4, Fig. 2.19)."""
    from tractive.flow import bike_lane_capacity, bike_lane_jam_density

    check_out_file(plot, "plot", (".png",))
    w = qty(width, "m", "m", "width")
    vf = qty(free_speed, "km/h", "m/s", "free_speed")
    cap = bike_lane_capacity(width=w, free_speed=vf)
    rj = float(bike_lane_jam_density(w))
    if plot is not None:
        from tractive.plots.flow import plot_greenshields

        plot_greenshields(
            vf, rj, path=str(plot), unit="bikes", title=f"Bike lane {w:g} m wide (Greenshields)"
        )
    result = {
        "width_m": w,
        "free_speed_kmh": vf * 3.6,
        "jam_density_bikes_per_km": rj * 1000,
        "capacity_bikes_per_h": cap.capacity_per_hour,
        "critical_speed_kmh": cap.critical_speed_kmh,
    }
    rows = [
        ("jam density ρJ", rj * 1000, "bikes/km"),
        ("capacity Q", cap.capacity_per_hour, "bikes/h"),
        ("critical speed v_crit", cap.critical_speed_kmh, "km/h"),
    ]
    _report("Bike lane capacity", result, rows, as_json, plot)


@capacity_app.command("rail")
@handle_errors
def rail_cmd(
    line_speed: Annotated[str, typer.Option(help="Line speed vmax [km/h].")] = "80 km/h",
    deceleration: Annotated[
        str, typer.Option(help="Emergency deceleration aE [m/s²].")
    ] = "1.4 m/s^2",
    train_length: Annotated[str, typer.Option(help="Train length LT [m].")] = "120 m",
    signalling: Annotated[str, typer.Option(help="fixed-block or moving-block.")] = "fixed-block",
    aspects: Annotated[int, typer.Option(help="Signal aspects (fixed block), 3 to 10.")] = 3,
    sighting_margin: Annotated[str, typer.Option(help="Sighting margin LE [m].")] = "150 m",
    system_delay: Annotated[str, typer.Option(help="CBTC system delay [s].")] = "2 s",
    margin: Annotated[str, typer.Option(help="CBTC safety margin [m].")] = "50 m",
    dwell: Annotated[str, typer.Option(help="Station dwell time [s] (0: open line).")] = "0 s",
    acceleration: Annotated[
        str, typer.Option(help="Acceleration leaving a station [m/s²].")
    ] = "1.0 m/s^2",
    train_capacity: Annotated[int, typer.Option(help="Passengers per train (0 to 100,000).")] = 0,
    plot: PlotOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Rail capacity with fixed-block signalling (Fig. 2.20) or moving block, with the optimum
    line speed and the station headway (seed §2.5.5)."""
    from tractive.capacity import (
        block_length,
        fixed_block_headway_distance,
        fixed_block_optimum,
        rail_line_capacity,
    )

    check_out_file(plot, "plot", (".png",))
    vmax = qty(line_speed, "km/h", "m/s", "line_speed")
    ae = qty(deceleration, "m/s**2", "m/s**2", "emergency_deceleration")
    lt = qty(train_length, "m", "m", "train_length")
    le = qty(sighting_margin, "m", "m", "sighting_margin")
    count(train_capacity, "train_capacity", 0, 100_000)
    delay = qty(system_delay, "s", "s", "system_delay")
    safety = qty(margin, "m", "m", "safety_margin")
    dwell_s = qty(dwell, "s", "s", "dwell_time")
    acc = qty(acceleration, "m/s**2", "m/s**2", "acceleration")
    count(aspects, "aspects", 3, 10)
    rail: dict[str, Any] = {
        "signalling": signalling,
        "aspects": aspects,
        "sighting_margin": le,
        "system_delay": delay,
        "safety_margin": safety,
        "dwell_time": dwell_s,
        "acceleration": acc,
    }
    rc = rail_line_capacity(vmax, ae, lt, train_capacity=train_capacity, **rail)
    opt = fixed_block_optimum(ae, lt, le, aspects)
    if plot is not None:
        from tractive.plots.capacity import plot_rail_capacity

        # the same arguments as rc: the plot shows the printed numbers
        max_speed = max(2 * opt.critical_speed, vmax * 1.2)
        plot_rail_capacity(vmax, ae, lt, max_speed=max_speed, path=str(plot), **rail)
    lb = float(block_length(vmax, ae, aspects))
    dh = float(fixed_block_headway_distance(vmax, ae, lt, le, aspects))
    result = {
        "signalling": signalling,
        "line_speed_kmh": vmax * 3.6,
        "block_length_m": lb,
        "headway_distance_m": dh,
        "line_headway_s": rc.line_headway,
        "station_headway_s": rc.station_headway,
        "headway_s": rc.headway,
        "limited_by": rc.limited_by,
        "capacity_trains_per_h": rc.trains_per_hour,
        "capacity_pax_per_h": rc.passengers_per_hour,
        "optimum_line_speed_kmh": opt.critical_speed_kmh,
        "optimum_capacity_trains_per_h": opt.capacity_per_hour,
    }
    rows = [
        ("block length LB", lb, "m"),
        ("headway distance DH", dh, "m"),
        ("line headway", rc.line_headway, "s"),
        ("station headway", rc.station_headway, "s"),
        ("capacity", rc.trains_per_hour, "trains/h"),
        ("passenger capacity", rc.passengers_per_hour, "pphpd"),
        ("limited by", rc.limited_by, ""),
        ("fixed-block optimum line speed", opt.critical_speed_kmh, "km/h"),
        ("capacity at the optimum (open line)", opt.capacity_per_hour, "trains/h"),
    ]
    _report(f"Rail capacity ({signalling})", result, rows, as_json, plot)


@capacity_app.command("signal")
@handle_errors
def signal_cmd(
    saturation: Annotated[
        str, typer.Option(help="Saturation flow per lane s [veh/h].")
    ] = "1800 veh/h",
    green: Annotated[str, typer.Option(help="Effective green g [s].")] = "30 s",
    cycle: Annotated[str, typer.Option(help="Cycle length C [s].")] = "90 s",
    lanes: Annotated[int, typer.Option(help="Lanes of the approach (1 to 20).")] = 1,
    as_json: JsonOpt = False,
) -> None:
    """Signalised approach capacity c = N·s·g/C (HCM), with the seed's quoted HCM numbers."""
    from tractive.flow import signal_capacity, urban_reference_capacities

    s = qty(saturation, "veh/h", "1/s", "saturation_flow")
    g = qty(green, "s", "s", "effective_green")
    c = qty(cycle, "s", "s", "cycle_length")
    count(lanes, "lanes", 1, 20)
    cap = float(signal_capacity(s, g, c, lanes)) * 3600
    ref = urban_reference_capacities()
    refs = ref[["description", "capacity_veh_per_h"]].to_dict(orient="records")
    result = {
        "saturation_flow_veh_per_h": s * 3600,
        "effective_green_s": g,
        "cycle_length_s": c,
        "lanes": lanes,
        "capacity_veh_per_h": cap,
        "seed_reference": refs,
    }
    if as_json:
        emit_json(result)
        return
    console.print(rows_table("Signalised approach", [("capacity c = N·s·g/C", cap, "veh/h")]))
    console.print(frame_table("Capacities quoted in the seed (HCM 2000)", refs))


@app.command("los")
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
    from tractive.flow import (
        density_range,
        los_from_density,
        los_from_speed_ratio,
        los_table,
        speed_ratio_range,
    )

    result: dict[str, Any] = {}
    rows: list[tuple[str, Any, str]] = []
    if density is not None:
        rho = qty(density, "veh/km", "1/m", "density")
        los = str(los_from_density(rho))
        lo, hi = density_range(los)
        result.update(
            density_veh_per_km=rho * 1000, los=los, range_veh_per_km=[lo * 1000, hi * 1000]
        )
        rows += [
            ("density", rho * 1000, "veh/km"),
            ("level of service", los, ""),
            ("LOS range", f"{lo * 1000:g}–{hi * 1000:g}", "veh/km"),
        ]
    if speed is not None or free_speed is not None:
        if speed is None or free_speed is None:
            raise ParameterError("free_speed", "give both --speed and --free-speed")
        v = qty(speed, "km/h", "m/s", "speed")
        vf = qty(free_speed, "km/h", "m/s", "free_speed")
        los = str(los_from_speed_ratio(v, vf))
        lo, hi = speed_ratio_range(los)
        result.update(
            speed_kmh=v * 3.6,
            free_speed_kmh=vf * 3.6,
            speed_ratio=v / vf,
            urban_los=los,
            ratio_range=[lo, hi],
        )
        rows += [
            ("speed / free speed", v / vf, ""),
            ("urban level of service", los, ""),
            ("LOS range (share of VF)", f"{lo:g}–{hi:g}", ""),
        ]
    if not result:
        table = los_table()
        if as_json:
            emit_json({"table": table.to_dict(orient="records")})
        else:
            console.print(frame_table("HCM 2000 levels of service", table.to_dict("records")))
        return
    if as_json:
        emit_json(result)
        return
    console.print(rows_table("Level of service (HCM 2000)", rows))


@app.command("queue")
@handle_errors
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
    from tractive.arrivals import overflow_monte_carlo, queue_report

    check_out_file(plot, "plot", (".png",))
    lam = qty(flow, "veh/h", "1/s", "flow")
    tr = qty(red, "s", "s", "red_time")
    lb = qty(buffer, "m", "m", "buffer_length")
    lv = qty(vehicle_length, "m", "m", "vehicle_length")
    p_target = None if target is None else qty(target, "dimensionless", "dimensionless", "target")
    count(monte_carlo, "monte_carlo", 0, MAX_MC)
    rep = queue_report(lam, tr, lb, lv, p_target)
    rows: list[tuple[str, Any, str]] = [
        ("arrival flow", rep["flow_veh_per_h"], "veh/h"),
        ("mean arrivals in red λ·TR", rep["mean_arrivals"], "veh"),
        ("buffer NB = ⌊LB/LV⌋", rep["buffer_vehicles"], "veh"),
        ("P(n > NB)", rep["overflow_probability"], ""),
    ]
    if p_target is not None:
        rows += [
            ("buffer for the target", rep["required_buffer_vehicles"], "veh"),
            ("buffer length for the target", rep["required_buffer_length_m"], "m"),
        ]
    if monte_carlo > 0:
        with progress_bar("Monte Carlo", monte_carlo) as tick:
            mc = overflow_monte_carlo(
                lam, tr, int(rep["buffer_vehicles"]), cycles=monte_carlo, seed=seed, progress=tick
            )
        rep["monte_carlo"] = {
            "probability": mc.probability,
            "lower": mc.lower,
            "upper": mc.upper,
            "cycles": mc.cycles,
            "confidence": mc.confidence,
        }
        rows.append(
            (
                "Monte Carlo P(n > NB)",
                f"{mc.probability:.4g} [{mc.lower:.4g}, {mc.upper:.4g}]",
                f"{mc.confidence:.0%} CI",
            )
        )
    if plot is not None:
        from tractive.plots.arrivals import plot_queue_overflow

        plot_queue_overflow(lam, [tr / 2, tr, 2 * tr], path=str(plot))
    _report("Queue at a red light", rep, rows, as_json, plot)


@app.command("modes")
@handle_errors
def modes_cmd(
    plot: PlotOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Theoretical capacities of transport modes under their spacing laws (seed §2.5, §2.7)."""
    from tractive.capacity import compare_modes

    check_out_file(plot, "plot", (".png",))
    table = compare_modes()
    if plot is not None:
        from tractive.plots.capacity import plot_modes

        plot_modes(table, path=str(plot))
    records = table.to_dict(orient="records")
    if as_json:
        emit_json({"modes": records, "plot": str(plot) if plot else None})
        return
    shown = [
        {
            "mode": r["mode"],
            "law": r["law"],
            "veh/h": r["capacity_veh_per_h"],
            "v_crit [km/h]": r["critical_speed_kmh"],
            "pphpd (full)": r["capacity_full_pax_per_h"],
            "pphpd (occupancy)": r["capacity_occupancy_pax_per_h"],
            "m of line per pax": r["line_length_per_passenger_m"],
        }
        for r in records
    ]
    console.print(frame_table("Theoretical line capacity of modes", shown))
    if plot is not None:
        console.print(f"wrote {plot}")


@app.command("arrivals")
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
    from tractive.arrivals import headway_mean, headway_variance, poisson_pmf

    check_out_dir(plot, "plot")
    lam = qty(flow, "veh/h", "1/s", "arrival_rate")
    if not lam > 0:
        raise ParameterError("arrival_rate", f"must be > 0 veh/h (got {lam * 3600:g} veh/h)")
    ts = qty_list(durations, "s", "s", "duration", max_items=20)
    count(max_count, "max_count", 0, MAX_COUNT)
    n = list(range(max_count + 1))
    pmf = np.asarray(poisson_pmf(np.arange(max_count + 1)[:, None], lam, np.asarray(ts)[None, :]))
    table = [
        {"n": k, **{f"P(n) in {t:g} s": float(pmf[k, j]) for j, t in enumerate(ts)}} for k in n
    ]
    result: dict[str, Any] = {
        "arrival_rate_per_s": lam,
        "flow_veh_per_h": lam * 3600,
        "mean_headway_s": float(headway_mean(lam)),
        "headway_variance_s2": float(headway_variance(lam)),
        "durations": [{"duration_s": t, "mean_arrivals": lam * t} for t in ts],
        "pmf": [
            {"n": k, "duration_s": t, "probability": float(pmf[k, j])}
            for k in n
            for j, t in enumerate(ts)
        ],
    }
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
