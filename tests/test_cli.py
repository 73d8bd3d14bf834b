"""The command line: every command with --json, units on options, exit code 2 on bad input."""

import json

import pandas as pd
import pytest
from typer.testing import CliRunner

from tractive.cli import app

runner = CliRunner()


def run(*args):
    return runner.invoke(app, list(args))


def as_json(*args):
    res = run(*args, "--json")
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


def test_demo_json_and_files(tmp_path):
    res = run("demo", "--out", str(tmp_path), "--json")
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    s = data["summary"]
    assert s["route"] == "demo-urban" and s["status"] == "ok"
    assert s["relative_balance_residual"] < 1e-9
    names = {p.split("/")[-1] for p in data["files"]}
    assert {"demo.csv", "demo.parquet", "demo_profile.png", "demo_energy.png"} <= names
    df = pd.read_parquet(tmp_path / "demo.parquet")
    assert {"time_s", "speed_mps", "phase", "traction_force_n"} <= set(df.columns)
    assert (tmp_path / "demo_profile.png").stat().st_size > 20_000


def test_demo_table():
    res = run("demo")
    assert res.exit_code == 0
    assert "running time" in res.stdout and "accelerate" in res.stdout


def test_presets_json():
    data = as_json("presets")
    assert {"vehicles", "routes", "cycles", "chains"} == set(data)
    names = {v["name"] for v in data["vehicles"]}
    assert {"car", "urban-bus", "electric-bus", "trolleybus", "tram", "metro",
            "regional-train", "bicycle"} <= names  # fmt: skip
    assert as_json("presets", "--kind", "cycles")["cycles"][0]["name"] == "hwfet"


def test_vmax_with_units():
    a = as_json("vmax", "--vehicle", "tram", "--grade", "5%")
    b = as_json("vmax", "--vehicle", "tram", "--grade", "5")  # a bare number is in [%]
    c = as_json("vmax", "--vehicle", "tram", "--grade", "50 ‰")
    assert a["equilibrium_speed_mps"] == pytest.approx(b["equilibrium_speed_mps"])
    assert a["equilibrium_speed_mps"] == pytest.approx(c["equilibrium_speed_mps"])
    assert a["grade_percent"] == pytest.approx(5.0)
    capped = as_json("vmax", "--vehicle", "tram", "--grade", "0%", "--cap")
    assert capped["equilibrium_speed_kmh"] <= capped["line_speed_kmh"] + 1e-9
    assert "v_max" in run("vmax", "--vehicle", "tram", "--grade", "5%").stdout


def test_vmax_says_when_the_equilibrium_is_above_the_line_speed_or_beyond_the_data():
    """An equilibrium speed above VL is what the vehicle would reach, not what it drives (the
    driver brakes to VL): the answer says so, and --cap gives VL without the note. A speed
    beyond the last point of an effort curve that ends above 0 N is an extrapolation (the
    last force held): said too; a curve that ends at 0 N (the tram's) needs no note."""
    from tractive.drive.report import vmax_report
    from tractive.physics.vehicle import preset

    bus = as_json("vmax", "--vehicle", "urban-bus", "--grade", "0%")
    assert bus["equilibrium_speed_kmh"] > bus["line_speed_kmh"]
    assert len(bus["notes"]) == 1 and "above the line speed VL = 70 km/h" in bus["notes"][0]
    assert "note: v_max is above the line speed" in run("vmax", "--vehicle", "urban-bus").stdout
    assert as_json("vmax", "--vehicle", "urban-bus", "--cap")["notes"] == []
    tram = as_json("vmax", "--vehicle", "tram", "--grade", "-50%")
    assert tram["equilibrium_speed_kmh"] > 500 and len(tram["notes"]) == 1  # curve ends at 0 N
    assert as_json("vmax", "--vehicle", "tram", "--grade", "8%")["notes"] == []  # 55 km/h
    held = preset("tram").model_copy(
        update={"tractive_effort_curve": ((0.0, 40e3), (10.0, 20e3)), "line_speed": 40.0}
    )
    notes = vmax_report(held, 0.0, False)["notes"]
    held_note = [n for n in notes if "effort curve" in n]
    assert len(held_note) == 1 and "last point at 36 km/h" in held_note[0]
    assert "20 kN" in held_note[0]


def test_forces_plot(tmp_path):
    png = tmp_path / "f.png"
    data = as_json("forces", "--vehicle", "urban-bus", "--grades", "0,5%,10%,18%",
                   "--plot", str(png))  # fmt: skip
    assert len(data["equilibria"]) == 4 and png.stat().st_size > 10_000
    assert "Equilibrium speeds" in run("forces", "--vehicle", "urban-bus").stdout


def test_run_and_cycle(tmp_path):
    data = as_json("run", "--vehicle", "tram", "--route", "tram-line", "--dt", "200 ms",
                   "--coast", "300 m")  # fmt: skip
    assert data["summary"]["status"] == "ok"
    coast = next(p for p in data["phases"] if p["phase"] == "coast")
    assert coast["time_s"] > 0
    cyc = as_json("cycle", "--vehicle", "car", "--cycle", "udds", "--out", str(tmp_path))
    assert cyc["summary"]["distance_m"] == pytest.approx(11990, rel=0.005)
    assert (tmp_path / "cycle_profile.png").exists()
    assert [p["phase"] for p in cyc["cycle_phases"]] == ["transient", "stabilized"]


def test_cycle_wltc_prints_its_phases():
    data = as_json("cycle", "--vehicle", "car", "--cycle", "wltc")
    phases = data["cycle_phases"]
    assert [p["phase"] for p in phases] == ["low", "medium", "high", "extra-high"]
    assert sum(p["time_s"] for p in phases) == pytest.approx(1800)
    assert sum(p["distance_m"] for p in phases) == pytest.approx(23266, abs=1.0)
    assert sum(p["tank_energy_kwh"] for p in phases) == pytest.approx(
        data["summary"]["tank_energy_kwh"], rel=1e-9
    )
    assert all(p["tank_energy_kwh_per_100km"] > 0 for p in phases)
    text = run("cycle", "--vehicle", "car", "--cycle", "wltc").stdout
    assert "Phases of the wltc test cycle" in text and "extra-high" in text and "kWh/100" in text
    assert "cycle_phases" not in as_json("cycle", "--vehicle", "car", "--cycle", "hwfet")


def test_run_with_vehicle_and_route_files(tmp_path):
    vfile = tmp_path / "v.toml"
    vfile.write_text(
        'name = "mine"\nempty_mass = "12 t"\nmax_power = "250 kW"\nline_speed = "60 km/h"\n'
    )
    rfile = tmp_path / "r.csv"
    rfile.write_text("position_m,grade,speed_limit_kmh,stop,dwell_s\n0,0,50,A,0\n900,,,B,0\n")
    data = as_json("run", "--vehicle", str(vfile), "--route", str(rfile), "--passengers", "20")
    assert data["summary"]["vehicle"] == "mine"
    assert data["summary"]["distance_m"] == pytest.approx(900.0, abs=0.1)


@pytest.mark.parametrize(
    ("args", "field"),
    [
        (("vmax", "--vehicle", "hovercraft"), "vehicle: unknown preset"),
        (("vmax", "--vehicle", "tram", "--grade", "steep"), "grade: cannot read"),
        (("vmax", "--vehicle", "tram", "--grade", "40%"), "grade: tram cannot climb"),
        (("vmax", "--vehicle", "tram", "--grade", "60%"), "grade: must be in [-50 %, 50 %]"),
        (("run", "--vehicle", "tram", "--route", "tram-line", "--dt", "-1"), "dt: must be in"),
        (("run", "--vehicle", "tram", "--route", "tram-line", "--dt", "5 m"), "dt:"),
        (("run", "--vehicle", "tram", "--route", "x.csv"), "route: file not found"),
        (("run", "--vehicle", "tram", "--route", "tram-line", "--scheme", "rk4"), "scheme"),
        (
            ("run", "--vehicle", "tram", "--route", "tram-line", "--passengers", "5000"),
            "passengers",
        ),
        (("cycle", "--cycle", "wltp"), "cycle: unknown preset"),
        (("presets", "--kind", "boats"), "kind: must be one of"),
    ],
)
def test_bad_input_one_line_exit_2(args, field):
    res = run(*args)
    assert res.exit_code == 2, res.output
    err = res.stderr.strip()
    assert err.startswith("error: ") and field in err
    assert "\n" not in err and "Traceback" not in res.output


def test_bad_vehicle_file_names_field(tmp_path):
    vfile = tmp_path / "v.toml"
    vfile.write_text('empty_mass = "-12 t"\nmax_power = "250 kW"\nline_speed = "60 km/h"\n')
    res = run("run", "--vehicle", str(vfile), "--route", "demo-urban")
    assert res.exit_code == 2
    assert "v.toml, line 1: empty_mass: must be > 0 t (got -12 t)" in res.stderr


def test_malformed_route_file(tmp_path):
    rfile = tmp_path / "r.toml"
    rfile.write_text('[[stops]]\nposition = "1 km"\n[[stops]]\nposition = "0.5 km"\n')
    res = run("run", "--vehicle", "tram", "--route", str(rfile))
    assert res.exit_code == 2
    assert "stops[1].position: stop positions must increase" in res.stderr


JSON_COMMANDS = [
    ["demo"],
    ["presets"],
    ["vmax"],
    ["forces"],
    ["run", "--vehicle", "tram", "--route", "tram-line"],
    ["cycle", "--allow-trace-miss"],
    ["cycle", "--vehicle", "petrol-car"],
    ["cycle", "--vehicle", "bev-car", "--cycle", "hwfet"],
    ["accel"],
    ["capacity", "spacing", "--failure", "inf", "--line-speed", "80"],
    ["capacity", "greenshields", "--wave-speed", "20"],
    ["capacity", "bike"],
    ["capacity", "rail", "--dwell", "30"],
    ["capacity", "signal"],
    ["los", "--density", "15", "--speed", "12", "--free-speed", "50"],
    ["los"],
    ["queue", "--target", "0.001", "--monte-carlo", "1000"],
    ["modes"],
    ["arrivals"],
    ["sim", "signalised-street"],
]
UNIT_TOKENS = (
    "_s", "_m", "_km", "_kg", "_t", "_mps", "_kmh", "_mps2", "_j", "_kwh", "_w", "_kw", "_n",
    "_per_s", "_per_h", "_per_km", "_per_100km", "_per_pkm", "_percent", "_fraction", "_s2",
    "_veh", "_m2", "_l", "_mpg_us",
)  # fmt: skip
DIMENSIONLESS = {
    "overflow_probability", "target_probability", "probability", "lower", "upper", "confidence",
    "speed_ratio", "well_to_wheel", "well_to_tank", "tank_to_wheel", "transmission_efficiency",
    "relative_balance_residual", "relative_electric_balance_residual", "soc_initial",
    "soc_final", "max_relative_balance_residual", "mean_arrivals",
    "buffer_vehicles", "required_buffer_vehicles", "n", "lanes", "steps", "collisions", "count",
    "vehicles", "vehicles_entered", "vehicles_exited", "occupancy", "infeasible_samples",
    "trace_missed_samples", "stops", "aspects", "passengers", "speed_ratio_low",
    "speed_ratio_high", "relative_engine_balance_residual",
}  # fmt: skip


def _walk(obj, path=""):
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield k, v, f"{path}.{k}"
            yield from _walk(v, f"{path}.{k}")
    elif isinstance(obj, list):
        for v in obj[:5]:
            yield from _walk(v, path)


@pytest.mark.parametrize("args", JSON_COMMANDS, ids=[" ".join(a) for a in JSON_COMMANDS])
def test_json_keys_follow_one_rule(args):
    """docs/units.md: keys are snake case `<quantity>_<unit>`; a float without a unit token is
    a dimensionless quantity from the documented list."""
    import re

    data = as_json(*args)
    for key, value, where in _walk(data):
        assert re.fullmatch(r"[a-z][a-z0-9]*(_[a-z0-9]+)*", key), where
        if isinstance(value, float) and not isinstance(value, bool):
            assert key.endswith(UNIT_TOKENS) or key in DIMENSIONLESS, where


@pytest.mark.parametrize(
    ("args", "unit"),
    [
        (["capacity", "signal"], "[veh/h]"),
        (["los"], "[veh/km]"),
        (["capacity", "rail"], "[km/h]"),
        (["run"], "[s]"),
        (["vmax"], "[%]"),
        (["queue"], "[m]"),
    ],
)
def test_help_names_the_units(args, unit):
    """The unit a bare number is read in is printed in --help (docs/units.md)."""
    res = run(*args, "--help")
    assert res.exit_code == 0 and unit in res.stdout


def _command_lines(help_text):
    """The (name, short help) rows of the ``Commands:`` section of a --help text (a row's
    continuation lines joined to it)."""
    import re

    rows: list[list[str]] = []
    section = help_text.split("Commands:", 1)[1]
    for line in section.splitlines():
        head = re.fullmatch(r"  (\S+)\s{2,}(.*)", line)
        if head:
            rows.append([head[1], head[2]])
        elif line.startswith("   ") and rows:
            rows[-1][1] += " " + line.strip()
    return [(name, text.strip()) for name, text in rows]


@pytest.mark.parametrize("group", [[], ["capacity"], ["import"], ["study"]])
def test_short_help_is_a_whole_phrase(group):
    """Each command's line in --help is a whole phrase: click cuts a docstring at its first
    word ending in '.', which was an abbreviation's ("accel  Full-throttle acceleration (e.g.")."""
    res = run(*group, "--help")
    assert res.exit_code == 0
    rows = _command_lines(res.stdout)
    assert len(rows) >= 2
    for name, text in rows:
        assert text.count("(") == text.count(")"), (name, text)
        assert not text.endswith(("e.g.", "Tab.", "Fig.", "Figs.", "Eq.", "...")), (name, text)


def test_table_headers_are_words_with_the_unit_in_brackets():
    """A table's header is its JSON key in words, the unit suffix in brackets, so that a narrow
    column wraps between words (it wrapped 'min_grade_p|ercent'); the JSON keeps the keys."""
    from tractive.cli.common import header

    assert header("min_grade_percent") == "min grade [%]"
    assert header("arrival_rate_per_s") == "arrival rate [1/s]"
    assert header("fuel_l_per_100km") == "fuel [L/100 km]"
    assert header("capacity_veh_per_h") == "capacity [veh/h]"
    assert header("n") == "n" and header("stops") == "stops" and header("p_n") == "p n"
    out = run("presets", "--kind", "routes").stdout
    assert "length [m]" in out and "ercent" not in out and "_" not in out.split("\n")[2]
    assert "min_grade_percent" in as_json("presets", "--kind", "routes")["routes"][0]


def test_arrivals_with_an_interval_twice_is_refused():
    """The table's columns are named by interval: two of one name showed one (found by an
    audit: ``--durations 10,10 s,20`` printed two columns)."""
    res = run("arrivals", "--durations", "10,10 s,20")
    assert res.exit_code == 2 and "durations: each interval once (given 10 s twice)" in res.output


def test_a_directory_given_as_a_route_is_named_so(tmp_path):
    res = run("run", "--vehicle", "car", "--route", str(tmp_path))
    assert res.exit_code == 2 and "is a directory" in res.output


def test_an_accepted_trace_miss_says_exit_code_0():
    """Found by an audit: with --allow-trace-miss the status line still said "(exit code 3;
    --allow-trace-miss accepts it)" while the command exited 0."""
    res = run("cycle", "--vehicle", "urban-bus", "--cycle", "us06", "--allow-trace-miss")
    assert res.exit_code == 0
    assert "(accepted by --allow-trace-miss: exit code 0)" in res.stderr
    res = run("cycle", "--vehicle", "urban-bus", "--cycle", "us06")
    assert res.exit_code == 3 and "(exit code 3; --allow-trace-miss accepts it)" in res.stderr


@pytest.mark.parametrize(("command", "option", "bare", "quiet"), [
    (["vmax", "--vehicle", "tram"], "--grade", "0.05", ["5", "5 %", "0", "0.05 %"]),
    (["forces", "--vehicle", "tram"], "--grades", "0,0.05,5", ["0,5,10", "0,0.05 %"]),
    (["accel", "--vehicle", "car"], "--grade", "-0.02", ["-2", "-2 %"]),
])  # fmt: skip
def test_a_bare_grade_that_looks_like_a_fraction_warns(command, option, bare, quiet, capsys):
    """Found by a new user's trial: ``--grade 0.05`` ran 0.05 % without a word, where a route
    file's ``grade = 0.05`` and the API's 0.05 are 5 %; it still runs 0.05 % (the documented
    rule) and says how it was read; a grade with its unit, 0 or a bare 5 do not warn."""
    from tractive.cli.entry import main

    def stderr(*argv):
        with pytest.raises(SystemExit) as info:
            main(list(argv))
        assert info.value.code in (0, None)
        return capsys.readouterr().err

    err = stderr(*command, option, bare)
    field = option.lstrip("-")
    assert f"warning: {field}: a bare " in err and "is read as" in err, err
    for text in quiet:
        assert "is read as" not in stderr(*command, option, text), text


def test_presets_table_shows_each_description_s_first_sentence():
    """Found by a new user's trial: every preset's whole description (sources included) made
    each row 10-20 lines; the table shows the first sentence, ``--json`` the whole."""
    res = run("presets", "--kind", "vehicles")
    assert res.exit_code == 0
    whole = as_json("presets", "--kind", "vehicles")["vehicles"]
    bus = next(r for r in whole if r["name"] == "electric-bus")
    words = " ".join(res.stdout.replace("│", " ").split())  # the cells' wrapped lines joined
    assert len(bus["description"]) > 40 and "battery-electric" in words
    car = next(r for r in whole if r["name"] == "car")["description"]
    assert "(about 40 % of the seats;" in car  # a sentence end inside brackets
    assert "2 occupants" in words and "40 %" not in words  # the row ends after its sentence
    hybrid = next(r for r in whole if r["name"] == "hybrid-car")
    assert (hybrid["max_power_kw"], hybrid["engine_power_kw"]) == (53.0, 71.0)  # motor, engine
    assert "FASTSim 3.1 vehicle file" not in res.stdout  # a source, not the first sentence
