"""Bad input at every edge (issue "Trustworthy answers"): each case is run through the real
entry point ``tractive.cli.main`` (as the shell runs it) or the Python API, and must give

* exit code 2 (bad input) or 3 (a run whose status is not ok, e.g. ``trace-missed``),
* at most two lines on stderr, no traceback,
* the offending field (or option) named in the message,
* with ``--json``: a JSON object ``{"error": {"field", "message", "kind"}}`` on stdout.
"""

from __future__ import annotations

import dataclasses
import json
import os
import stat
from pathlib import Path

import numpy as np
import pytest

import tractive as tv
from tractive import microsim as ms
from tractive.cli import main
from tractive.errors import ParameterError, TractiveError
from tractive.traffic import arrivals, capacity, flow, los, monte_carlo, spacing

# ---- files the cases refer to ({tmp}/name) -----------------------------------------------------
FILES = {
    "v_extra.toml": 'name="x"\nempty_mass="12 t"\nmax_power="250 kW"\nline_speed="60 km/h"\n'
    'colour="red"\n',
    "v_badtoml.toml": "empty_mass = \n",
    "v_blank_name.toml": 'name = " "\nempty_mass = "12 t"\nmax_power = "250 kW"\n',
    "v_negative.toml": 'empty_mass = "-12 t"\nmax_power = "250 kW"\nline_speed = "60 km/h"\n',
    "v_nan.toml": 'empty_mass = "nan kg"\nmax_power = "250 kW"\nline_speed = "60 km/h"\n',
    "v_unit.toml": 'empty_mass = "12 m"\nmax_power = "250 kW"\nline_speed = "60 km/h"\n',
    "v_binary.toml": b"\xff\xfe\x00garbage",
    "empty.csv": "",
    "cyc_nan.csv": "time_s,speed_mps\n0,0\n1,nan\n",
    "cyc_cols.csv": "a,b\n1,2\n",
    "cyc_text.csv": "time_s,speed_mps\n0,0\n1,fast\n",
    "route_bad.csv": "position_m,grade,speed_limit_kmh\n0,0,50\n100,abc,50\n",
    "route_empty.toml": "",
    "route_extra.toml": 'name = "r"\nlength = "1 km"\nlenght = "2 km"\n',
    "sc_table.toml": '[simulaton]\nduration = "10 s"\n',
    "sc_key.toml": '[simulation]\nduraton = "10 s"\n',
    "sc_limit.toml": '[route]\nlength = "1 km"\nspeed_limt = "50 km/h"\n',
    "sc_badtoml.toml": "[simulation\n",
    "notes.txt": "not a plot\n",
}

_K = "kind"


def _fusion_report() -> object:
    """FASTSim's Fusion as an import report (its ``.vehicle`` is the Vehicle)."""
    from tractive.io.importers import import_fastsim

    return import_fastsim(Path(__file__).parent / "data" / "fastsim" / "2012_Ford_Fusion.yaml")


def case(*argv: str, field: str, code: int = 2) -> tuple[tuple[str, ...], str, int]:
    return argv, field, code


CLI_CASES = [
    # ---- units: values out of range, wrong dimension, garbage, NaN/inf -------------------------
    case("demo", "--dt", "-1", field="dt"),
    # a motion the vehicle cannot make (InfeasibleError): the input is named, in JSON too
    case("accel", "--vehicle", "car", "--to", "400 km/h", field="to_speed"),
    case("accel", "--vehicle", "tram", "--grade", "20 %", field="grade"),
    case("demo", "--dt", "0", field="dt"),
    case("demo", "--dt", "nan", field="dt"),
    case("demo", "--dt", "inf", field="dt"),
    case("demo", "--dt", "1 m", field="dt"),
    case("demo", "--dt", "fast", field="dt"),
    case("demo", "--dt", "", field="dt"),
    case("demo", "--dt", "100 s", field="dt"),
    case("run", "--vehicle", "tram", "--route", "tram-line", "--dt", "-0.1 s", field="dt"),
    case("run", "--vehicle", "tram", "--route", "tram-line", "--coast", "3 kg", field="coast"),
    case("run", "--vehicle", "tram", "--route", "tram-line", "--coast", "-5", field="coast"),
    case("run", "--vehicle", "tram", "--route", "tram-line", "--passengers", "-3", field="passeng"),
    case("run", "--vehicle", "tram", "--route", "tram-line", "--passengers", "x", field="passeng"),
    case("run", "--vehicle", "tram", "--route", "tram-line", "--scheme", "rk4", field="scheme"),
    case("run", "--vehicle", "tram", field="route"),
    case("run", "--route", "tram-line", field="vehicle"),
    case("run", "--vehicle", "spaceship", "--route", "tram-line", field="vehicle"),
    case("run", "--vehicle", "tram", "--route", "moon-line", field="route"),
    case("run", "--vehicle", "tram", "--route", "tram-line", "--foo", "1", field="--foo"),
    case("vmax", "--grade", "abc", field="grade"),
    case("vmax", "--grade", "5 m", field="grade"),
    case("vmax", "--grade", "nan", field="grade"),
    case("vmax", "--grade", "500 %", field="grade"),
    case("vmax", "--vehicle", "nothing", field="vehicle"),
    case("vmax", "--vehicle", "urban-bus", "--grade", "60 %", field="grade"),
    case("forces", "--grades", ",", field="grades"),
    case("forces", "--grades", "0,x", field="grades"),
    case("forces", "--grades", ",".join(["1"] * 30), field="grades"),
    case("forces", "--grades", "0,inf", field="grades"),
    case("forces", "--plot", "{tmp}", field="plot"),
    case("forces", "--plot", "{tmp}/notes.txt", field="plot"),
    case("forces", "--plot", "{tmp}/notes.txt/fig.png", field="plot"),
    case("cycle", "--cycle", "nedc", field="cycle"),
    case("cycle", "--cycle", "{tmp}/empty.csv", field="empty.csv"),
    case("cycle", "--cycle", "{tmp}/cyc_nan.csv", field="speed"),
    case("cycle", "--cycle", "{tmp}/cyc_cols.csv", field="time_s"),
    case("cycle", "--cycle", "{tmp}/cyc_text.csv", field="speed"),
    case("cycle", "--cycle", "{tmp}/missing.csv", field="cycle"),
    case("cycle", "--dt", "0 s", field="dt"),
    case("cycle", "--vehicle", "bicycle", "--cycle", "us06", field="trace-missed", code=3),
    case("cycle", "--out", "{tmp}/notes.txt", field="out"),
    case("presets", "--kind", "boats", field="kind"),
    # ---- vehicle, route, cycle and scenario files ------------------------------------------------
    case("run", "--vehicle", "{tmp}/v_extra.toml", "--route", "tram-line", field="colour"),
    case("run", "--vehicle", "{tmp}/v_badtoml.toml", "--route", "tram-line", field="v_badtoml"),
    case("run", "--vehicle", "{tmp}/v_negative.toml", "--route", "tram-line", field="empty_mass"),
    case("run", "--vehicle", "{tmp}/v_blank_name.toml", "--route", "tram-line", field="name"),
    case("run", "--vehicle", "{tmp}/v_nan.toml", "--route", "tram-line", field="empty_mass"),
    case("run", "--vehicle", "{tmp}/v_unit.toml", "--route", "tram-line", field="empty_mass"),
    case("run", "--vehicle", "{tmp}/v_binary.toml", "--route", "tram-line", field="v_binary"),
    case("run", "--vehicle", "{tmp}/nope.toml", "--route", "tram-line", field="vehicle"),
    case("run", "--vehicle", "tram", "--route", "{tmp}/route_bad.csv", field="grade"),
    case("run", "--vehicle", "tram", "--route", "{tmp}/route_empty.toml", field="route_empty"),
    case("run", "--vehicle", "tram", "--route", "{tmp}/route_extra.toml", field="lenght"),
    case("run", "--vehicle", "tram", "--route", "{tmp}/empty.csv", field="empty.csv"),
    case(
        "run", "--vehicle", "tram", "--route", "tram-line", "--out", "{tmp}/notes.txt", field="out"
    ),
    case("sim", "{tmp}/sc_table.toml", field="simulaton"),
    case("sim", "{tmp}/sc_key.toml", field="duraton"),
    case("sim", "{tmp}/sc_limit.toml", field="speed_limt"),
    case("sim", "{tmp}/sc_badtoml.toml", field="sc_badtoml"),
    case("sim", "{tmp}/nothing.toml", field="scenario"),
    case("sim", "no-such-scenario", field="scenario"),
    case("sim", "car-platoon", "--out", "{tmp}/notes.txt", field="out"),
    case("sim", "car-platoon", "--trajectory-format", "xlsx", field="trajectory_format"),
    case("sim", field="SCENARIO"),
    # ---- capacity ------------------------------------------------------------------------------
    case("capacity", "spacing", "--reaction-time", "-1", field="reaction_time"),
    case("capacity", "spacing", "--reaction-time", "1 m", field="reaction_time"),
    case("capacity", "spacing", "--emergency", "0", field="emergency_deceleration"),
    case("capacity", "spacing", "--emergency", "-3 m/s^2", field="emergency_deceleration"),
    case("capacity", "spacing", "--failure", "0", field="failure_deceleration"),
    case("capacity", "spacing", "--failure", "fast", field="failure_deceleration"),
    case("capacity", "spacing", "--length", "-3", field="vehicle_length"),
    case("capacity", "spacing", "--line-speed", "-50", field="line_speed"),
    case("capacity", "spacing", "--plot", "{tmp}/fig.jpg", field="plot"),
    case("capacity", "greenshields", "--free-speed", "0", field="free_speed"),
    case("capacity", "greenshields", "--free-speed", "90 m", field="free_speed"),
    case("capacity", "greenshields", "--jam-density", "-100", field="jam_density"),
    case("capacity", "greenshields", "--jam-density", "100 km", field="jam_density"),
    case("capacity", "greenshields", "--wave-speed", "-20", field="wave_speed"),
    case("capacity", "bike", "--width", "0", field="width"),
    case("capacity", "bike", "--width", "3.5 s", field="width"),
    case("capacity", "bike", "--free-speed", "-12", field="free_speed"),
    case("capacity", "rail", "--line-speed", "0", field="line_speed"),
    case("capacity", "rail", "--deceleration", "0", field="emergency_deceleration"),
    case("capacity", "rail", "--train-length", "-1", field="train_length"),
    case("capacity", "rail", "--aspects", "1", field="aspects"),
    case("capacity", "rail", "--aspects", "99", field="aspects"),
    case("capacity", "rail", "--signalling", "semaphore", field="signalling"),
    case("capacity", "rail", "--sighting-margin", "-150", field="sighting_margin"),
    case("capacity", "rail", "--dwell", "-30", field="dwell"),
    case("capacity", "rail", "--train-capacity", "-5", field="train_capacity"),
    case("capacity", "rail", "--acceleration", "0", field="acceleration"),
    case("capacity", "signal", "--saturation", "-1800", field="saturation_flow"),
    case("capacity", "signal", "--green", "100 s", "--cycle", "90 s", field="effective_green"),
    case("capacity", "signal", "--cycle", "0", field="cycle_length"),
    case("capacity", "signal", "--lanes", "0", field="lanes"),
    case("capacity", "signal", "--lanes", "abc", field="--lanes"),
    case("capacity", "signal", "--saturation", "1800 m", field="saturation_flow"),
    case("capacity", "warp", field="warp"),
    case("los", "--density", "-5", field="density"),
    case("los", "--density", "15 m", field="density"),
    case("los", "--speed", "12", field="free_speed"),
    case("los", "--speed", "-12", "--free-speed", "50", field="speed"),
    case("los", "--speed", "12", "--free-speed", "0", field="free_speed"),
    case("queue", "--flow", "-600", field="flow: must be finite and >= 0 veh/h (got -600 veh/h)"),
    case("queue", "--flow", "600 m", field="flow"),
    case("queue", "--red", "-30", field="red_time"),
    case("queue", "--buffer", "-60", field="buffer_length"),
    case("queue", "--vehicle-length", "0", field="vehicle_length"),
    case("queue", "--target", "1.5", field="target"),
    case("queue", "--target", "0", field="target"),
    case("queue", "--monte-carlo", "-1", field="monte_carlo"),
    case("queue", "--monte-carlo", "1000000000000", field="monte_carlo"),
    case("queue", "--plot", "{tmp}", field="plot"),
    case("arrivals", "--flow", "0", field="arrival_rate"),
    # a flow whose headway variance 1/λ² overflows: a numpy warning and a null variance before
    case("arrivals", "--flow", "1e-300", field="arrival_rate: must be >= 1e-06 veh/h"),
    case("arrivals", "--flow", "-360", field="arrival_rate"),
    case("arrivals", "--flow", "1 m", field="arrival_rate"),
    case("arrivals", "--durations", "-10", field="durations[0]: must be finite and >= 0 s"),
    case("arrivals", "--durations", "10,1e9", field="durations[1]: the mean count"),
    case("arrivals", "--durations", "", field="durations"),
    case("arrivals", "--max-count", "100000000", field="max_count"),
    case("arrivals", "--max-count", "-1", field="max_count"),
    case("arrivals", "--plot", "{tmp}/notes.txt", field="plot"),
    case("modes", "--plot", "{tmp}/modes.gif", field="plot"),
    case("nonsense", field="nonsense"),
]


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("bad")
    for name, text in FILES.items():
        p = d / name
        if isinstance(text, bytes):
            p.write_bytes(text)
        else:
            p.write_text(text, encoding="utf-8")
    return d


def run_main(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    with pytest.raises(SystemExit) as info:
        main(argv)
    out, err = capsys.readouterr()
    code = info.value.code
    return (code if isinstance(code, int) else 0), out, err


def test_at_least_100_distinct_cli_cases() -> None:
    assert len({c[0] for c in CLI_CASES}) >= 100


@pytest.mark.parametrize(
    ("argv", "field", "code"), CLI_CASES, ids=[" ".join(c[0]) for c in CLI_CASES]
)
def test_cli_bad_input(argv, field, code, files, capsys) -> None:
    args = [a.replace("{tmp}", str(files)) for a in argv]
    got, out, err = run_main(args, capsys)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert got == code, err
    assert "Traceback" not in err + out
    # a NumPy floating-point warning means a bad value was computed with before its check
    assert not any("encountered in" in ln for ln in lines), err
    problems = [ln for ln in lines if not ln.startswith("warning:")]
    assert 1 <= len(problems) <= 2, err
    assert field.lower() in " ".join(problems).lower(), err


JSON_CASES = [c for c in CLI_CASES if c[2] == 2 and "{tmp}" not in " ".join(c[0])][::4]


@pytest.mark.parametrize(
    ("argv", "field", "code"), JSON_CASES, ids=[" ".join(c[0]) for c in JSON_CASES]
)
def test_cli_bad_input_json(argv, field, code, capsys) -> None:
    got, out, err = run_main([*argv, "--json"], capsys)
    assert got == 2
    data = json.loads(out)
    assert set(data["error"]) == {"field", "message", "kind"}
    assert data["error"]["field"], data  # the field is named in its own key too
    assert field.lower() in data["error"]["message"].lower()
    assert data["error"]["message"] in err


@pytest.mark.parametrize("host", ["", " ", "127.0.0.1 "])
def test_serve_refuses_an_empty_host(host, monkeypatch, capsys) -> None:
    """``--host ""`` made uvicorn listen on every interface (and print http://:8000): exit 2,
    one line naming host, before any server starts."""
    import uvicorn

    import tractive.web.workers

    def started(*args, **kwargs):
        raise AssertionError("a server was started")

    monkeypatch.setattr(uvicorn, "run", started)
    monkeypatch.setattr(tractive.web.workers, "run", started)
    code, _out, err = run_main(["serve", "--host", host, "--workers", "1"], capsys)
    assert code == 2 and err.startswith("error: host: must be an address"), err
    assert len(err.strip().splitlines()) == 1


def test_internal_error_is_one_line(monkeypatch, capsys) -> None:
    """An unexpected exception (a bug) is one line with exit code 1; --debug shows it."""
    import tractive.drive.trip

    def boom(*a, **k):
        raise RuntimeError("kaboom")

    monkeypatch.setattr(tractive.drive.trip, "simulate", boom)
    code, _out, err = run_main(["demo"], capsys)
    assert code == 1 and "Traceback" not in err
    assert err.strip().startswith("internal error: RuntimeError: kaboom")
    assert "--debug" in err and len(err.strip().splitlines()) == 1
    with pytest.raises(RuntimeError, match="kaboom"):
        main(["--debug", "demo"])


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write anywhere")
def test_unwritable_out_dir(tmp_path, capsys) -> None:  # pragma: no cover - CI runs as root
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(stat.S_IRUSR | stat.S_IXUSR)
    code, _, err = run_main(["demo", "--out", str(ro / "x")], capsys)
    assert code == 2 and "out" in err


def test_out_is_checked_before_the_run(files, capsys, monkeypatch) -> None:
    """The output path is refused before any simulation runs."""
    import tractive.microsim as ms

    called = []
    monkeypatch.setattr(ms, "run", lambda *a, **k: called.append(1))
    code, _, _err = run_main(["sim", "car-platoon", "--out", str(files / "notes.txt")], capsys)
    assert code == 2 and not called


def test_bare_numbers_are_in_the_displayed_unit(capsys) -> None:
    """The examples of the issue: a bare number is read in the unit shown in --help."""
    code, out, _ = run_main(
        ["capacity", "signal", "--saturation", "1800", "--green", "30", "--cycle", "90", "--json"],
        capsys,
    )
    assert code == 0 and json.loads(out)["capacity_veh_per_h"] == pytest.approx(600.0)
    code, out, _ = run_main(["capacity", "greenshields", "--jam-density", "100", "--json"], capsys)
    assert json.loads(out)["capacity_veh_per_h"] == pytest.approx(90 / 3.6 * 0.1 / 4 * 3600)
    code, out, _ = run_main(["arrivals", "--flow", "360", "--durations", "10", "--json"], capsys)
    pmf = json.loads(out)["pmf"]
    p0 = next(r for r in pmf if r["n"] == 0)
    assert p0["probability"] == pytest.approx(np.exp(-1.0))  # λt = 360/h · 10 s = 1


def test_error_quoted_in_the_users_unit(capsys) -> None:
    code, _, err = run_main(["capacity", "rail", "--line-speed", "-80"], capsys)
    assert code == 2 and "km/h" in err and "-80" in err


def test_plausibility_warning_is_one_line(tmp_path, capsys) -> None:
    v = tmp_path / "car.toml"
    v.write_text('name = "my-car"\nempty_mass = "1.3 t"\nmax_power = 85\nline_speed = 130\n')
    code, _out, err = run_main(["vmax", "--vehicle", str(v)], capsys)
    warn = [ln for ln in err.splitlines() if ln.startswith("warning:")]
    assert code == 0 and len(warn) == 2
    assert "W/kg" in warn[0] and "km/h" in warn[1]


# ---- the Python API -----------------------------------------------------------------------------
def _bus(**kw):
    base = {"empty_mass": "12 t", "max_power": "250 kW", "line_speed": "70 km/h"}
    return tv.Vehicle(**{**base, **kw})


API_CASES = [
    (lambda: _bus(line_speed="600 km/h"), "line_speed", "540 km/h"),
    (lambda: _bus(line_speed=float("nan")), "line_speed", "line_speed"),
    (lambda: _bus(empty_mass="-3 t"), "empty_mass", "-3 t"),
    (lambda: _bus(empty_mass="12 m"), "empty_mass", "dimension"),
    (lambda: _bus(max_power="250 km"), "max_power", "dimension"),
    (lambda: _bus(max_power=None), "max_power", "max_power"),
    (lambda: _bus(passengers=-1), "passengers", ">= 0"),
    (lambda: _bus(colour="red"), "colour", "colour"),
    (lambda: _bus(frontal_area="-2 m^2"), "frontal_area", "m²"),
    (lambda: tv.equilibrium_speed(_bus(), "5 m"), "grade", "dimension"),
    (lambda: tv.air_drag("50 km/h", 0.3, "2 kg"), "frontal_area", "dimension"),
    (lambda: flow.greenshields_capacity("-90 km/h", "100/km"), "free_speed", "km/h"),
    (lambda: flow.greenshields_capacity("90 km/h", "100 km"), "jam_density", "dimension"),
    (lambda: los.signal_capacity("1800/h", "100 s", "90 s", 1), "effective_green", "cycle"),
    (lambda: arrivals.overflow_probability("-600/h", "30 s", 10), "arrival_rate", "-600 1/h"),
    (lambda: arrivals.poisson_pmf(1, "360/h", "-10 s"), "duration", "duration"),
    (lambda: monte_carlo.overflow_monte_carlo(0.1, 30, 10, cycles=0), "cycles", ">= 1"),
    (lambda: spacing.safe_distance(-1.0, 10.0, 1.0, 3.0, 5.0), "v_follower", ">= 0"),
    (
        lambda: spacing.safe_distance(10.0, 10, 1.0, 0.0, 5.0),
        "emergency_deceleration",
        "in (0, 100] m/s²",
    ),
    (lambda: capacity.min_spacing_flow(10.0, -1.0, 3.0, 5.0, 3.0), "reaction_time", "reaction"),
    (lambda: tv.simulate("tram", "tram-line", dt=-1), "dt", "dt"),
    (lambda: tv.follow_cycle("car", "udds", dt=float("nan")), "dt", "dt"),
    (lambda: tv.follow_cycle("car", "udds", dt=[1, 2]), "dt", "dt"),
    # an object that is neither the model nor a name or path (an import report, a number)
    (lambda: tv.follow_cycle(_fusion_report(), "udds"), "vehicle", "pass its .vehicle"),
    (lambda: tv.simulate("car", 3.5), "route", "got float"),
    (lambda: tv.follow_cycle("car", None), "cycle", "expected a DriveCycle"),
    (lambda: tv.follow_cycle_many("car", "udds", {"empty_mass": [1500]}), "dt", "dt"),
    (lambda: tv.preset("spaceship"), "vehicle", "spaceship"),
    (lambda: tv.route_preset("moon"), "route", "moon"),
    (lambda: tv.cycle_preset("nedc"), "cycle", "nedc"),
    # a blank name labels nothing (results, tables, written files)
    (lambda: _bus(name=""), "name", "blank"),
    (lambda: _bus(name=3), "name", "text"),
    (
        lambda: tv.Route.from_dict(
            {"name": " ", "length": "1 km", "stops": [{"position": "1 km"}]}
        ),
        "name",
        "blank",
    ),
    (lambda: tv.DriveCycle([0.0, 10.0], [0.0, 1.0], [0.0, 0.0], name=""), "name", "blank"),
    (lambda: ms.VehicleClass("", tv.preset("car")), "classes.name", "blank"),
    (lambda: dataclasses.replace(ms.load_scenario("car-platoon"), name=""), "name", "blank"),
]


@pytest.mark.parametrize(("call", "field", "text"), API_CASES)
def test_api_bad_input(call, field, text) -> None:
    with pytest.raises(TractiveError) as info:
        call()
    msg = str(info.value)
    assert "\n" not in msg
    assert field in msg and text in msg, msg
    if isinstance(info.value, ParameterError):
        assert info.value.field.startswith(field) or field in info.value.message
