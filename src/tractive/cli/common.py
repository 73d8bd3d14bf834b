"""Shared pieces of the command line: the app, JSON output, error handling, formatting."""

from __future__ import annotations

import functools
import json
import math
import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any, TypeVar

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from tractive._progress import terminal_bar
from tractive.errors import ParameterError, TractiveError
from tractive.io.jsonable import jsonable

app = typer.Typer(
    name="tractive",
    help=(
        "Vehicle dynamics, energy and line capacity from first principles.\n\n"
        "Options take quantities with units (50km/h, 12t, 5%); a bare number is read in the "
        "unit shown in brackets, e.g. [km/h]. Exit codes: 0 done; 1 internal error (rerun "
        "with --debug); 2 bad input (one line naming the field and the allowed range); 3 the "
        "run ended with a status other than ok (e.g. trace-missed)."
    ),
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,  # option help shows its unit in brackets, e.g. [km/h]: no rich tags
)
console = Console(width=None if sys.stdout.isatty() else 120)


def sub_app(name: str, help: str, short_help: str) -> typer.Typer:
    """The group of commands ``tractive <name> ...`` (help without rich markup, as the root's;
    the group alone prints its help). ``short_help`` is its line in ``tractive --help`` (click
    would cut ``help`` at its first period, which may be an abbreviation's)."""
    group = typer.Typer(help=help, no_args_is_help=True, rich_markup_mode=None)
    app.add_typer(group, name=name, short_help=short_help)
    return group


F = TypeVar("F", bound=Callable[..., Any])

OutOpt = Annotated[
    Path | None,
    typer.Option(help="Directory for the time series (CSV, Parquet), summary and PNG plots."),
]
YesOpt = Annotated[
    bool,
    typer.Option(
        "--yes", help="Go on when the run needs more than half the memory or writes over 1 GB."
    ),
]
VehicleOpt = Annotated[str, typer.Option(help="Preset name or TOML file.")]
DtOpt = Annotated[str, typer.Option(help="Time step [s], in [0.0001, 10] s.")]
WindOpt = Annotated[
    str,
    typer.Option(
        "--head-wind", help="Wind against the direction of travel [km/h]; negative: tail wind."
    ),
]
JsonOpt = Annotated[
    bool, typer.Option("--json", help="Print machine-readable JSON instead of tables.")
]


EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_INPUT = 2
EXIT_STATUS = 3
"""Exit codes: 0 done; 1 internal error (a bug: rerun with --debug); 2 bad input (one line naming
the field); 3 the run finished but its status is not ``ok`` (e.g. ``trace-missed``)."""

_state: dict[str, Any] = {"debug": False, "json": False}
_given: dict[str, tuple[str, str]] = {}  # field -> (SI unit, unit the user gave) of this command
_warnings: list[str] = []  # warnings shown during this command (also put into --json output)


def qty(value: Any, unit: str, si: str, field: str, *, allow_inf: bool = False) -> float:
    """An option's value in SI: a quantity with a unit is converted, a bare number is read in
    the option's displayed ``unit`` (``--saturation 1800`` with ``[veh/h]`` is 1800 veh/h).
    The unit the user gave is kept so that an error about ``field`` is quoted in it."""
    from tractive.units import given_unit, parse_quantity  # pint loads on first use, not for --help

    out = parse_quantity(value, si, field, bare_unit=unit, allow_inf=allow_inf)
    _given[field] = (si, given_unit(value, unit))
    if unit == "percent":
        _warn_fraction(value, field)
    return out


FRACTION_LIKE = 0.15
"""A bare grade on the command line at most this (and not 0) looks like a fraction: the line
reads bare grades in %, so ``--grade 0.05`` is 0.05 %, where a route file's ``grade = 0.05``
and the Python API's 0.05 are 5 % (a new user's trial ran 0.05 % without a word)."""


def _warn_fraction(text: Any, field: str) -> None:
    """Warn (PlausibilityWarning) when a bare grade ``text`` looks like a fraction."""
    import warnings

    from tractive.errors import PlausibilityWarning

    try:
        x = float(str(text).strip())
    except ValueError:
        return  # with a unit: said what it means
    if 0.0 < abs(x) <= FRACTION_LIKE:
        warnings.warn(
            f"{field}: a bare {x:g} is read as {x:g} % (the command line reads bare grades in %); "
            f"for {x * 100:g} % write {x * 100:g} or '{x * 100:g} %'",
            PlausibilityWarning,
            stacklevel=3,
        )


def optional_qty(value: Any | None, unit: str, si: str, field: str) -> float | None:
    """:func:`qty` of an option that may be left out: None when it is not given."""
    return None if value is None else qty(value, unit, si, field)


def qty_list(text: str, unit: str, si: str, field: str, max_items: int = 100) -> list[float]:
    """A comma-separated list of quantities, bare numbers in ``unit`` (see :func:`qty`)."""
    from tractive.units import given_unit, parse_list

    out = parse_list(text, si, field, bare_unit=unit, max_items=max_items)
    _given[field] = (si, given_unit(text.split(",")[0], unit))
    if unit == "percent":
        for item in text.split(","):
            _warn_fraction(item, field)
    return out


def count(value: int, field: str, low: int, high: int) -> int:
    """An integer option within its bounds [low, high] (:func:`tractive._checks.check_count`,
    imported on use: _checks loads numpy, which `tractive --help` must not)."""
    from tractive._checks import check_count

    return check_count(value, field, low, high)


def check_out_dir(path: Path | None, field: str = "out") -> Path | None:
    """Check, before any work, that ``path`` can take the outputs: create the directory (it
    must not be an existing file) and write and remove a probe file in it."""
    if path is None:
        return None
    if path.exists() and not path.is_dir():
        raise ParameterError(field, f"{path} is an existing file; give a directory")
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
    except OSError as exc:
        raise ParameterError(
            field, f"cannot write into {path}: {exc.strerror or exc}".rstrip()
        ) from None
    return path


def check_out_file(path: Path | None, field: str = "plot", suffixes: tuple[str, ...] = ()) -> None:
    """Check, before any work, that a file can be written at ``path``: not a directory, the
    suffix is one of ``suffixes``, its folder can be created and written, an existing file can
    be overwritten."""
    if path is None:
        return
    if path.is_dir():
        raise ParameterError(field, f"{path} is a directory; give a file name")
    if suffixes and path.suffix.lower() not in suffixes:
        raise ParameterError(field, f"{path}: the file name must end in {' or '.join(suffixes)}")
    if path.exists() and not os.access(path, os.W_OK):
        raise ParameterError(field, f"cannot overwrite {path}: permission denied")
    check_out_dir(path.parent, field)


def confirm_size(nbytes: float, what: str, yes: bool, limit: float | None = None) -> None:
    """Refuse work whose output or memory exceeds ``limit`` bytes (default: 1 GB for files)
    unless the user gave ``--yes``; the message says how big it would be."""
    limit = 1e9 if limit is None else limit
    if nbytes > limit and not yes:
        raise ParameterError(
            "yes",
            f"{what} would take about {nbytes / 1e9:.1f} GB (more than {limit / 1e9:.1f} GB); "
            "rerun with --yes to go on",
        )


def memory_bytes() -> float:
    """Physical memory of this machine, bytes (for the 'half the machine' limit)."""
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):  # pragma: no cover - non-POSIX
        return 8e9


def progress_bar(label: str, total: float) -> Any:
    """A progress bar on stderr (see :func:`tractive._progress.terminal_bar`), none with --json."""
    return terminal_bar(label, total, enabled=not _state["json"])


def emit_json(obj: Any) -> None:
    """Print ``obj`` as JSON on stdout (with the warnings shown during the command, if any)."""
    if _warnings and isinstance(obj, dict):
        obj = {**obj, "warnings": list(_warnings)}
    typer.echo(json.dumps(jsonable(obj), indent=2))


def report_error(field: str | None, message: str, kind: str) -> None:
    """One line on stderr and, with --json, a JSON object on stdout."""
    typer.echo(f"error: {message}" if kind != "internal" else message, err=True)
    if _state["json"]:
        typer.echo(
            json.dumps({"error": {"field": field, "message": message, "kind": kind}}, indent=2)
        )


def handle_errors(fn: F) -> F:
    """Run a command: tractive's typed errors become one line on stderr (and a JSON object on
    stdout with ``--json``) and exit code 2; an error about an option given with a unit is
    quoted in that unit."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        _given.clear()
        _warnings.clear()
        _state["json"] = bool(kwargs.get("as_json", False))
        try:
            return fn(*args, **kwargs)
        except TractiveError as exc:
            if isinstance(exc, ParameterError) and exc.field in _given:
                from tractive.units import in_unit

                exc = in_unit(exc, *_given[exc.field])
            field = getattr(exc, "field", None) or getattr(exc, "kind", None)
            report_error(field, str(exc), "input")
            raise typer.Exit(EXIT_INPUT) from None
        except OSError as exc:  # a file that cannot be read or written (disk full, permissions)
            name = exc.filename or "file"
            report_error("file", f"{name}: {exc.strerror or exc}", "input")
            raise typer.Exit(EXIT_INPUT) from None

    return wrapper  # type: ignore[return-value]


def fmt(value: Any, digits: int = 4) -> str:
    """Format a table cell: 4 significant digits, thousands unabbreviated, tiny values in e;
    none (a value the row has not, as NaN) "-"."""
    if value is None:
        return "-"
    if isinstance(value, bool) or not isinstance(value, float | int):
        return str(value)
    value = float(value)
    if not math.isfinite(value):
        return "-" if math.isnan(value) else ("∞" if value > 0 else "-∞")
    if value != 0 and abs(value) < 1e-3:
        return f"{value:.3e}"
    if abs(value) >= 1e4:
        return f"{value:,.0f}"
    return f"{value:.{digits}g}"


def quantity_or_inf(text: str, unit: str, si: str, field: str) -> float:
    """Like :func:`qty`, also accepting ``inf`` or ``brick-wall`` (e.g. the brick wall aF)."""
    if text.strip().lower() == "brick-wall":
        return float("inf")
    return qty(text, unit, si, field, allow_inf=True)


ROW_LABELS: dict[str, tuple[str, str]] = {
    # trip summary (tractive demo, run, cycle)
    "status": ("status", ""),
    "running_time_s": ("running time", "s"),
    "distance_m": ("distance", "m"),
    "mean_speed_kmh": ("mean speed Stot/Ttot", "km/h"),
    "max_speed_kmh": ("max speed", "km/h"),
    "traction_energy_kwh": ("traction energy WT", "kWh"),
    "motor_energy_kwh": ("motor energy WM", "kWh"),
    "rolling_energy_kwh": ("rolling resistance", "kWh"),
    "air_energy_kwh": ("air drag", "kWh"),
    "brake_energy_kwh": ("friction brake WB", "kWh"),
    "electric_brake_energy_kwh": ("electric brake", "kWh"),
    "regenerated_energy_kwh": ("regenerated Wrec", "kWh"),
    "kinetic_energy_kwh": ("kinetic ΔWK", "kWh"),
    "potential_energy_kwh": ("potential ΔWP", "kWh"),
    "auxiliary_energy_kwh": ("auxiliary Waux", "kWh"),
    "balance_residual_j": ("balance residual", "J"),
    "tank_energy_kwh": ("tank energy WV", "kWh"),
    "tank_energy_kwh_per_km": ("tank energy per km", "kWh/km"),
    "tank_energy_kwh_per_pkm": ("tank energy per passenger-km", "kWh/pkm"),
    "primary_energy_kwh": ("primary energy Wprim", "kWh"),
    "primary_energy_kwh_per_km": ("primary energy per km", "kWh/km"),
    # electric powertrain (tractive.physics.powertrain): trips of vehicles with one only
    "drive_loss_energy_kwh": ("motor + inverter loss", "kWh"),
    "motor_loss_energy_kwh": ("  of which motor", "kWh"),
    "inverter_loss_energy_kwh": ("  of which inverter", "kWh"),
    "battery_loss_energy_kwh": ("battery loss R·I²", "kWh"),
    "charger_loss_energy_kwh": ("charger loss", "kWh"),
    "battery_energy_kwh": ("battery energy (terminals)", "kWh"),
    "wall_energy_kwh": ("energy from the wall", "kWh"),
    "energy_battery_kwh_per_100km": ("from the battery per 100 km", "kWh/100 km"),
    "energy_wall_kwh_per_100km": ("from the wall per 100 km", "kWh/100 km"),
    "soc_initial": ("initial state of charge", ""),
    "soc_final": ("final state of charge", ""),
    # combustion engine (tractive.physics.engine): trips of vehicles with one only
    "fuel_energy_kwh": ("fuel energy (LHV)", "kWh"),
    "engine_loss_energy_kwh": ("engine loss", "kWh"),
    "generator_energy_kwh": ("generator output (series hybrid)", "kWh"),
    "generator_loss_energy_kwh": ("generator loss", "kWh"),
    "engine_shaft_energy_kwh": ("engine work on the shaft (parallel hybrid)", "kWh"),
    "fuel_l": ("fuel", "L"),
    "fuel_l_per_100km": ("fuel per 100 km", "L/100 km"),
    "fuel_mpg_us": ("fuel economy", "mpg (US)"),
    "co2_ttw_g_per_km": ("CO2 tank-to-wheel", "g/km"),
    "co2_wtw_g_per_km": ("CO2-eq well-to-wheel", "g/km"),
    # EPA label values (tractive.drive.labels) of UDDS and HWFET trips
    "label_fuel_mpg_us": ("label fuel economy", "mpg (US)"),
    "label_fuel_l_per_100km": ("label fuel per 100 km", "L/100 km"),
    "label_energy_wall_kwh_per_100km": ("label energy from the wall per 100 km", "kWh/100 km"),
    "energy_chain": ("energy chain", ""),
    "well_to_wheel": ("well-to-wheel efficiency WT/(WV+Wrec)·WV/Wprim", ""),
    "max_stop_error_m": ("largest stop position error", "m"),
    "trace_missed_samples": ("time steps it could not follow the trace", ""),
    # tractive capacity spacing, greenshields, bike, rail
    "capacity_veh_per_h": ("capacity Q", "veh/h"),
    "jam_density_bikes_per_km": ("jam density ρJ", "bikes/km"),
    "capacity_bikes_per_h": ("capacity Q", "bikes/h"),
    "critical_speed_kmh": ("critical speed v_crit", "km/h"),
    "space_headway_m": ("space headway at v_crit", "m"),
    "at_line_speed": ("reached at the line speed", ""),
    "critical_density_veh_per_km": ("critical density", "veh/km"),
    "triangular_capacity_veh_per_h": ("triangular: capacity", "veh/h"),
    "triangular_critical_density_veh_per_km": ("triangular: critical density", "veh/km"),
    "numeric_capacity_veh_per_h": ("numeric check: Q", "veh/h"),
    "numeric_critical_speed_kmh": ("numeric check: v_crit", "km/h"),
    "block_length_m": ("block length LB", "m"),
    "headway_distance_m": ("headway distance DH", "m"),
    "line_headway_s": ("line headway", "s"),
    "station_headway_s": ("station headway", "s"),
    "capacity_trains_per_h": ("capacity", "trains/h"),
    "capacity_pax_per_h": ("passenger capacity", "pphpd"),
    "limited_by": ("limited by", ""),
    "optimum_line_speed_kmh": ("open-line optimum line speed", "km/h"),
    "optimum_capacity_trains_per_h": ("capacity at the optimum (open line)", "trains/h"),
    # tractive queue
    "flow_veh_per_h": ("arrival flow", "veh/h"),
    "mean_arrivals": ("mean arrivals in red λ·TR", "veh"),
    "buffer_vehicles": ("buffer NB = ⌊LB/LV⌋", "veh"),
    "overflow_probability": ("P(n > NB)", ""),
    "target_probability": ("target P(n > NB)", ""),
    "meets_target": ("buffer meets the target", ""),
    "required_buffer_vehicles": ("buffer for the target", "veh"),
    "required_buffer_length_m": ("buffer length for the target", "m"),
}
"""Label and unit of each JSON key that a command also prints as a row of its table, in the
order of the rows (one table: a key has the same label wherever it is printed)."""


ELECTRIC_LABELS = frozenset(
    ROW_LABELS[k][0]
    for k in ("drive_loss_energy_kwh", "motor_loss_energy_kwh", "inverter_loss_energy_kwh",
              "battery_loss_energy_kwh", "charger_loss_energy_kwh", "battery_energy_kwh",
              "wall_energy_kwh", "generator_energy_kwh", "generator_loss_energy_kwh",
              "engine_shaft_energy_kwh")
)  # fmt: skip
"""Labels of the ledger rows of the electric powertrain (0 in every other trip: not printed;
the generator's rows are in both sets: printed for hybrids only)."""
ENGINE_LABELS = frozenset(
    ROW_LABELS[k][0]
    for k in ("fuel_energy_kwh", "engine_loss_energy_kwh", "generator_energy_kwh",
              "generator_loss_energy_kwh", "engine_shaft_energy_kwh")
)  # fmt: skip
"""Labels of the ledger rows of the combustion engine (0 in every other trip: not printed)."""
NOT_FOR_HYBRID = {
    "series": frozenset({ROW_LABELS["engine_shaft_energy_kwh"][0]}),
    "parallel": frozenset(
        ROW_LABELS[k][0] for k in ("generator_energy_kwh", "generator_loss_energy_kwh")
    ),
}
"""Rows of the other kind of hybrid (0 there: not printed). A hybrid's summary has no wall or
charger rows at all (no plug, :meth:`tractive.drive.result.Trip.summary`)."""


def labelled_rows(values: dict[str, Any]) -> list[tuple[str, Any, str]]:
    """The :func:`rows_table` rows (label, value, unit) of the keys of ``values`` that
    :data:`ROW_LABELS` names, in its order (keys a result lacks are left out)."""
    return [
        (label, values[key], unit) for key, (label, unit) in ROW_LABELS.items() if key in values
    ]


def rows_table(title: str, rows: list[tuple[str, Any, str]]) -> Table:
    """A three-column table: quantity, value, unit."""
    table = Table(title=escape(title))
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("unit")
    for label, value, unit in rows:
        table.add_row(label, fmt(value), unit)
    return table


HEADER_UNITS = (
    ("_veh_per_h", "veh/h"), ("_pax_per_h", "pax/h"), ("_bikes_per_h", "bikes/h"),
    ("_trains_per_h", "trains/h"), ("_veh_per_km", "veh/km"), ("_g_per_km", "g/km"),
    ("_kwh_per_km", "kWh/km"), ("_l_per_100km", "L/100 km"), ("_kwh_per_100km", "kWh/100 km"),
    ("_per_s", "1/s"), ("_per_h", "1/h"), ("_per_km", "1/km"), ("_mps2", "m/s²"),
    ("_kmh", "km/h"), ("_mps", "m/s"), ("_percent", "%"), ("_kwh", "kWh"), ("_kw", "kW"),
    ("_km", "km"), ("_kg", "kg"), ("_kn", "kN"), ("_s2", "s²"), ("_m", "m"), ("_s", "s"),
    ("_h", "h"), ("_j", "J"), ("_w", "W"),
)  # fmt: skip
"""Unit suffixes of the JSON keys (docs/nomenclature.md), the longer ones first, and the unit a
table header shows for each."""


def header(key: str) -> str:
    """A table header for a JSON key: words apart, so that a narrow column wraps between words,
    and the unit suffix in brackets (``min_grade_percent`` -> ``min grade [%]``)."""
    for suffix, unit in HEADER_UNITS:
        if key.endswith(suffix) and len(key) > len(suffix):
            return f"{key[: -len(suffix)].replace('_', ' ')} [{unit}]"
    return key.replace("_", " ")


def frame_table(
    title: str,
    records: list[dict[str, Any]],
    columns: tuple[tuple[str, str], ...] | None = None,
) -> Table:
    """A table of records (list of dicts with the same keys) under :func:`header`s of their
    keys (escaped). With ``columns``, (key, header) pairs: those keys only, in that order,
    under those headers."""
    if columns is not None:
        records = [{label: rec[key] for key, label in columns} for rec in records]
    else:
        records = [{header(str(k)): v for k, v in rec.items()} for rec in records]
    table = Table(title=escape(title))
    if records:
        for i, col in enumerate(records[0]):  # the first column names the row: kept whole
            table.add_column(escape(str(col)), overflow="fold", no_wrap=i == 0)
        for rec in records:
            table.add_row(*(fmt(v) for v in rec.values()))
    return table
