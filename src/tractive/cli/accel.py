"""``tractive accel``: a full-throttle acceleration run and the limit that binds per speed band."""

from __future__ import annotations

from typing import Annotated

import typer

from tractive.cli.common import (
    JsonOpt,
    VehicleOpt,
    app,
    console,
    emit_json,
    frame_table,
    handle_errors,
    qty,
)

BAND_COLUMNS = (
    ("from_kmh", "from [km/h]"), ("to_kmh", "to [km/h]"), ("time_s", "time [s]"),
    ("cumulative_time_s", "cumulative [s]"), ("limit", "limit"),
)  # fmt: skip
"""The columns of the speed-band table: (key of ``AccelerationRun.bands``, header)."""


def _as_given(text: str, shown: str) -> str:
    """`` (60mph)``: the option as the user wrote it, when in another unit than ``shown``
    (the line prints 96.56 km/h for ``--to 60mph``)."""
    from tractive.units import given_unit

    return "" if given_unit(text, shown) == shown else f" ({text.strip()})"


@app.command(short_help="Full-throttle acceleration to a speed, the limit per band.")
@handle_errors
def accel(
    vehicle: VehicleOpt = "car",
    to: Annotated[str, typer.Option("--to", help="Target speed [km/h], e.g. 100km/h or 60mph.")] = (
        "100 km/h"
    ),
    start: Annotated[str, typer.Option("--from", help="Start speed [km/h].")] = "0 km/h",
    grade: Annotated[str, typer.Option(help="Grade [%], e.g. 5 (= 5 %).")] = "0 %",
    band: Annotated[str, typer.Option(help="Width of the speed bands [km/h].")] = "20 km/h",
    dt: Annotated[str, typer.Option(help="Time step [s].")] = "0.05 s",
    rollout: Annotated[
        str,
        typer.Option(
            help="Count the time from this distance after the start [m], e.g. 1ft: US "
            "magazines' 0-60 mph times start the clock after a one-foot rollout."
        ),
    ] = "0 m",
    as_json: JsonOpt = False,
) -> None:
    """Full-throttle acceleration (e.g. 0-100 km/h): the time, the distance and, per speed band,
    the traction limit that binds (power, motor force, effort curve, adhesion, power rise, the
    battery: its power or its charge)."""
    from tractive.drive.accel import acceleration_run
    from tractive.drive.report import accel_report

    run = acceleration_run(
        vehicle,
        qty(to, "km/h", "m/s", "to_speed"),
        from_speed=qty(start, "km/h", "m/s", "from_speed"),
        grade=qty(grade, "percent", "dimensionless", "grade"),
        band=qty(band, "km/h", "m/s", "band"),
        dt=qty(dt, "s", "s", "dt"),
        rollout=qty(rollout, "m", "m", "rollout"),
    )
    data = accel_report(run)  # the web API's /accel answers the same
    bands = data["bands"]
    if as_json:
        emit_json(data)
        return
    console.print(
        f"{run.vehicle.name}: {run.from_speed * 3.6:.4g}-{run.to_speed * 3.6:.4g} km/h"
        f"{_as_given(to, 'km/h')} on {run.grade * 100:g} % in {run.time:.2f} s over "
        f"{run.distance:.0f} m"
        + (
            f" after a {run.rollout:.4g} m{_as_given(rollout, 'm')} rollout "
            f"({run.rollout_time:.2f} s)"
            if run.rollout > 0
            else ""
        )
        + (
            f" (above its line speed VL = {run.vehicle.line_speed * 3.6:g} km/h)"
            if run.to_speed > run.vehicle.line_speed
            else ""
        )
    )
    title = "Speed bands"
    if run.rollout > 0:  # the bands count from the standing start, the headline after the rollout
        title += f" (from the standing start: {run.time + run.rollout_time:.2f} s in all)"
    console.print(frame_table(title, bands, BAND_COLUMNS))
