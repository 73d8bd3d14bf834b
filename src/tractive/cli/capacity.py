"""Command line for line capacity (seed §2.5): ``tractive capacity
spacing|greenshields|bike|rail|signal``; every command has ``--json``.

Levels of service, queues, modes and arrivals are in :mod:`tractive.cli.flow`.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any, TypeVar

import typer

from tractive.cli.common import (
    JsonOpt,
    check_out_file,
    console,
    count,
    emit_json,
    frame_table,
    handle_errors,
    labelled_rows,
    optional_qty,
    qty,
    quantity_or_inf,
    rows_table,
    sub_app,
)
from tractive.traffic.signalling import default_text

capacity_app = sub_app(
    "capacity",
    "Line capacity: minimum spacing, Greenshields, bike lanes, rail signalling, signals.",
    "Line capacity: spacing, Greenshields, bike, rail, signals.",
)

F = TypeVar("F", bound=Callable[..., Any])

# The rail signalling defaults (data/rail_signalling.toml) as option texts ("150 m").
LE_TEXT, CBTC_DELAY_TEXT, CBTC_MARGIN_TEXT = map(
    default_text, ("sighting_margin", "system_delay", "safety_margin")
)

PlotOpt = Annotated[Path | None, typer.Option("--plot", help="Write the figure (PNG) here.")]


def plot_command(typer_app: typer.Typer, name: str, short_help: str) -> Callable[[F], F]:
    """Register command ``name`` of ``typer_app`` that takes ``plot: PlotOpt``: with tractive's
    error handling (:func:`handle_errors`), and the PNG file checked before any work;
    ``short_help`` is its line in the group's ``--help``."""

    def register(fn: F) -> F:
        @functools.wraps(fn)
        def checked(*args: Any, **kwargs: Any) -> Any:
            check_out_file(kwargs.get("plot"), "plot", (".png",))
            return fn(*args, **kwargs)

        typer_app.command(name, short_help=short_help)(handle_errors(checked))
        return fn

    return register


def _report(
    title: str,
    result: dict[str, Any],
    as_json: bool,
    plot: Path | None,
    extra_rows: tuple[tuple[str, Any, str], ...] = (),
) -> None:
    """Print ``result`` as JSON or as a table of its labelled keys (:data:`ROW_LABELS`) and
    ``extra_rows``."""
    if plot is not None:
        result["plot"] = str(plot)
    if as_json:
        emit_json(result)
        return
    console.print(rows_table(title, [*labelled_rows(result), *extra_rows]))
    if plot is not None:
        console.print(f"wrote {plot}")


# The commands look alike (duplicate check): options, qty() of each, the shared report
# builder, _report; the options and builders differ.
@plot_command(capacity_app, "spacing", "Capacity at minimum safe spacing, with v_crit.")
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
    from tractive.traffic.report import spacing_report

    te = qty(reaction_time, "s", "s", "reaction_time")
    ae = qty(emergency, "m/s**2", "m/s**2", "emergency_deceleration")
    af = quantity_or_inf(failure, "m/s**2", "m/s**2", "failure_deceleration")
    lv = qty(length, "m", "m", "vehicle_length")
    vl = optional_qty(line_speed, "km/h", "m/s", "line_speed")
    result = spacing_report(te, ae, af, lv, vl)
    if plot is not None:
        from tractive.plots.capacity import plot_min_spacing_flow

        upper = result["numeric_search_max_speed_kmh"] / 3.6
        plot_min_spacing_flow(
            te, ae, af, lv, line_speed=upper if vl is None else vl, path=str(plot)
        )
    _report("Capacity at minimum safe spacing", result, as_json, plot)


# Look-alike command of spacing_cmd (duplicate check): other options and builder.
@plot_command(capacity_app, "greenshields", "Greenshields capacity Q = VF·ρJ/4 at v_crit = VF/2.")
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
    from tractive.traffic.report import greenshields_report

    vf = qty(free_speed, "km/h", "m/s", "free_speed")
    rj = qty(jam_density, "veh/km", "1/m", "jam_density")
    w = optional_qty(wave_speed, "km/h", "m/s", "wave_speed")
    result = greenshields_report(vf, rj, w)
    if plot is not None:
        if w is not None:
            from tractive.plots.flow import plot_fundamental_diagrams

            plot_fundamental_diagrams(vf, rj, w, path=str(plot))
        else:
            from tractive.plots.flow import plot_greenshields

            plot_greenshields(vf, rj, path=str(plot))
    _report("Greenshields model", result, as_json, plot)


# Look-alike command of spacing_cmd (duplicate check): other options, builder and plot.
@plot_command(capacity_app, "bike", "Bike-lane capacity with the Greenshields model.")
def bike_cmd(
    width: Annotated[str, typer.Option(help="Bike lane width [m].")] = "3.5 m",
    free_speed: Annotated[str, typer.Option(help="Free speed VF [km/h].")] = "12 mph",
    plot: PlotOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Bike-lane capacity with the Greenshields model (seed §2.5.4, Fig. 2.19)."""
    from tractive.traffic.report import bike_report

    w = qty(width, "m", "m", "width")
    vf = qty(free_speed, "km/h", "m/s", "free_speed")
    result = bike_report(w, vf)
    if plot is not None:
        from tractive.plots.flow import plot_greenshields

        rj = result["jam_density_bikes_per_km"] / 1000
        plot_greenshields(
            vf, rj, path=str(plot), unit="bikes", title=f"Bike lane {w:g} m wide (Greenshields)"
        )
    _report("Bike lane capacity", result, as_json, plot)


@plot_command(capacity_app, "rail", "Rail capacity: fixed or moving block, station headway.")
def rail_cmd(
    line_speed: Annotated[str, typer.Option(help="Line speed vmax [km/h].")] = "80 km/h",
    deceleration: Annotated[
        str, typer.Option(help="Emergency deceleration aE [m/s²].")
    ] = "1.4 m/s^2",
    train_length: Annotated[str, typer.Option(help="Train length LT [m].")] = "120 m",
    signalling: Annotated[str, typer.Option(help="fixed-block or moving-block.")] = "fixed-block",
    aspects: Annotated[
        int | None,
        typer.Option(help="Signal aspects (fixed block), 3 to 10.", show_default="3"),
    ] = None,
    sighting_margin: Annotated[
        str | None, typer.Option(help="Sighting margin LE [m] (fixed block).", show_default=LE_TEXT)
    ] = None,
    system_delay: Annotated[
        str | None, typer.Option(help="CBTC system delay [s].", show_default=CBTC_DELAY_TEXT)
    ] = None,
    margin: Annotated[
        str | None, typer.Option(help="CBTC safety margin [m].", show_default=CBTC_MARGIN_TEXT)
    ] = None,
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
    from tractive.traffic.report import rail_report

    _one_signalling(signalling, aspects=aspects, sighting_margin=sighting_margin,
                    system_delay=system_delay, safety_margin=margin)  # fmt: skip
    aspects = 3 if aspects is None else aspects
    sighting_margin = LE_TEXT if sighting_margin is None else sighting_margin
    system_delay = CBTC_DELAY_TEXT if system_delay is None else system_delay
    margin = CBTC_MARGIN_TEXT if margin is None else margin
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
    result = rail_report(vmax, ae, lt, train_capacity=train_capacity, **rail)
    if plot is not None:
        from tractive.plots.capacity import plot_rail_capacity

        # the same arguments as the result: the plot shows the printed numbers
        plot_rail_capacity(vmax, ae, lt, path=str(plot), **rail)
    _report(f"Rail capacity ({signalling})", result, as_json, plot)


def _one_signalling(signalling: str, **given: Any) -> None:
    """Refuse an option of the other signalling (it would be ignored without a word):
    ``--aspects`` and ``--sighting-margin`` are fixed block's, ``--system-delay`` and
    ``--margin`` moving block's (:func:`tractive.traffic.rail.check_signalling_fields`)."""
    from tractive.traffic.rail import check_signalling_fields

    options = {"aspects": "--aspects", "sighting_margin": "--sighting-margin",
               "system_delay": "--system-delay", "safety_margin": "--margin"}  # fmt: skip
    check_signalling_fields(signalling, {k for k, v in given.items() if v is not None}, options)


@capacity_app.command("signal", short_help="Signalised approach capacity c = N·s·g/C (HCM).")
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
    from tractive.traffic.report import signal_report

    s = qty(saturation, "veh/h", "1/s", "saturation_flow")
    g = qty(green, "s", "s", "effective_green")
    c = qty(cycle, "s", "s", "cycle_length")
    count(lanes, "lanes", 1, 20)
    result = signal_report(s, g, c, lanes)
    cap, refs = result["capacity_veh_per_h"], result["seed_reference"]
    if as_json:
        emit_json(result)
        return
    console.print(rows_table("Signalised approach", [("capacity c = N·s·g/C", cap, "veh/h")]))
    console.print(frame_table("Capacities quoted in the seed (HCM 2000)", refs))
