"""Strict input files (issue 8, item 2): vehicle, route, cycle and scenario loaders.

Every loader either returns a validated object or raises a :class:`TractiveError` whose
message is one line naming the file (and the line and field where known). The fuzz tests feed
random bytes, random TOML built from random dictionaries and random CSV rows; the explicit
tests check the documented keys, the did-you-mean suggestions against ``difflib`` and the line
numbers against a search of the file's text made in the test.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import tractive as tv
from tractive import microsim as ms
from tractive._checks import MAX_GRADE
from tractive.drive.cycles import DriveCycle, load_cycle
from tractive.drive.route import Route, load_route
from tractive.errors import ParameterError, TractiveError
from tractive.microsim.schema import ScenarioFile, load_scenario
from tractive.physics.forces import equilibrium_speed
from tractive.physics.vehicle import Vehicle, load_vehicle
from tractive.units import parse_quantity

FUZZ = settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)

LOADERS = {
    "vehicle": (".toml", Vehicle.from_toml),
    "route-toml": (".toml", Route.from_toml),
    "route-csv": (".csv", Route.from_csv),
    "cycle": (".csv", DriveCycle.from_csv),
    "scenario": (".toml", load_scenario),
}


def assert_typed_one_line(exc: BaseException, path: Path) -> None:
    """The error contract: a TractiveError, one line, naming the file."""
    assert isinstance(exc, TractiveError), f"{type(exc).__name__}: {exc}"
    msg = str(exc)
    assert "\n" not in msg and "\r" not in msg, msg
    assert path.name in msg, msg


def load_or_error(loader, path: Path):
    try:
        return loader(path)
    except Exception as exc:  # the contract is checked on whatever is raised
        assert_typed_one_line(exc, path)
        return None


# ---- fuzz: random bytes, random structures ---------------------------------------------------
@pytest.mark.parametrize("kind", list(LOADERS))
@FUZZ
@given(data=st.binary(max_size=300))
def test_random_bytes_give_typed_one_line_errors(tmp_path, kind, data):
    ext, loader = LOADERS[kind]
    path = tmp_path / f"fuzz{ext}"
    path.write_bytes(data)
    load_or_error(loader, path)


KEYS = st.sampled_from(
    [
        "name", "length", "stops", "position", "dwell", "grades", "from", "grade", "limits",
        "speed", "elevation", "height", "empty_mass", "max_power", "line_speed", "line",
        "classes", "vehicle", "law", "trace", "demand", "kind", "vehicles", "simulation",
        "duration", "dt", "detectors", "points", "sections", "lights", "red", "green",
        "speed_limit", "class_sequence", "route", "ring", "x", "speed_limt", "duraton",
    ]
)  # fmt: skip
SCALARS = st.one_of(
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.booleans(),
    st.sampled_from(["1 km", "50 km/h", "nan", "inf", "car", "driver", "trace", "-3 s", ""]),
    st.text(max_size=8),
    st.datetimes(),
)
VALUES = st.recursive(
    SCALARS,
    lambda kids: st.one_of(st.lists(kids, max_size=4), st.dictionaries(KEYS, kids, max_size=4)),
    max_leaves=20,
)
TOML_DOCS = st.dictionaries(KEYS, VALUES, max_size=6)


def _write_toml(path: Path, doc: dict) -> bool:
    try:
        path.write_text(tomli_w.dumps(doc), encoding="utf-8")
    except (TypeError, ValueError):  # e.g. a list mixing tables and values: not TOML
        return False
    return True


@pytest.mark.parametrize("kind", ["vehicle", "route-toml", "scenario"])
@FUZZ
@given(doc=TOML_DOCS)
def test_random_toml_documents_give_typed_one_line_errors(tmp_path, kind, doc):
    ext, loader = LOADERS[kind]
    path = tmp_path / f"fuzz{ext}"
    if _write_toml(path, doc):
        load_or_error(loader, path)


VALID_SCENARIO = {
    "name": "fuzz",
    "line": {"length": "1 km", "speed_limit": "50 km/h"},
    "classes": [{"name": "car", "vehicle": "car", "reaction_time": "1 s"}],
    "demand": {"kind": "platoon", "vehicles": 3, "initial_speed": "10 m/s"},
    "lights": [{"position": "0.5 km", "red": "30 s", "green": "30 s"}],
    "detectors": {"points": ["0.2 km"], "sections": [["0.1 km", "0.4 km"]], "interval": "60 s"},
    "simulation": {"duration": "1 min", "dt": "0.5 s"},
}


def _table_keys(table: str) -> list[str]:
    model = ScenarioFile.model_fields[table].annotation
    model = getattr(model, "__args__", (model,))[0]
    return list(model.model_fields)


def test_the_base_of_the_mutations_is_valid(tmp_path):
    path = tmp_path / "valid.toml"
    path.write_text(tomli_w.dumps(VALID_SCENARIO))
    sc = load_scenario(path)
    assert sc.route.length == 1000.0 and sc.lights[0].position == 500.0


@FUZZ
@given(
    table_key=st.sampled_from(
        ["line", "classes", "demand", "lights", "detectors", "simulation"]
    ).flatmap(lambda t: st.tuples(st.just(t), st.sampled_from(_table_keys(t)) | KEYS)),
    value=VALUES | SCALARS,
)
def test_one_mutated_key_of_a_valid_scenario(tmp_path, table_key, value):
    """A valid scenario with one key (mostly a known one) set to a random value: it loads or
    fails typed."""
    table, key = table_key
    doc = {k: (list(v) if isinstance(v, list) else dict(v)) if k != "name" else v
           for k, v in VALID_SCENARIO.items()}  # fmt: skip
    target = doc[table][0] if isinstance(doc[table], list) else doc[table]
    target = dict(target)
    target[key] = value
    if isinstance(doc[table], list):
        doc[table] = [target]
    else:
        doc[table] = target
    path = tmp_path / "fuzz.toml"
    if _write_toml(path, doc):
        load_or_error(load_scenario, path)


CELLS = st.one_of(
    st.sampled_from(["", "0", "1", "-1", "5%", "nan", "inf", "-inf", "abc", "1e400", "A", " "]),
    st.floats(allow_nan=True).map(repr),
    st.text(alphabet="0123456789.,-e% \"'\t", max_size=6),
)


@pytest.mark.parametrize(
    ("kind", "columns"),
    [
        ("route-csv", ["position_m", "grade", "speed_limit_kmh", "stop", "dwell_s", "colour"]),
        ("cycle", ["time_s", "speed_mps", "grade", "t"]),
    ],
)
@FUZZ
@given(data=st.data())
def test_random_csv_rows_give_typed_one_line_errors(tmp_path, kind, columns, data):
    header = data.draw(st.lists(st.sampled_from(columns), max_size=5))
    rows = data.draw(st.lists(st.lists(CELLS, max_size=6), max_size=6))
    text = "\n".join([",".join(header), *(",".join(r) for r in rows)])
    ext, loader = LOADERS[kind]
    path = tmp_path / f"fuzz{ext}"
    path.write_text(text, encoding="utf-8")
    load_or_error(loader, path)


# ---- explicit cases of every loader -------------------------------------------------------------
@pytest.mark.parametrize("kind", list(LOADERS))
@pytest.mark.parametrize("case", ["missing", "directory", "empty", "latin-1", "nan"])
def test_bad_files_of_every_loader(tmp_path, kind, case):
    ext, loader = LOADERS[kind]
    path = tmp_path / f"bad{ext}"
    if case == "directory":
        path.mkdir()
    elif case == "empty":
        path.write_text("")
    elif case == "latin-1":
        path.write_bytes('name = "Zürich"\n'.encode("latin-1"))
    elif case == "nan":
        path.write_text(
            "time_s,speed_mps\n0,0\n1,nan\n"
            if kind == "cycle"
            else "position_m,speed_limit_kmh,stop\n0,50,A\nnan,,B\n"
            if ext == ".csv"
            else "empty_mass = nan\nmax_power = 1e5\nline_speed = 10\n"
            if kind == "vehicle"
            else "[[stops]]\nposition = nan\n"
            if kind == "route-toml"
            else '[line]\nlength = nan\n[[classes]]\nvehicle = "car"\n'
        )
    with pytest.raises(TractiveError) as info:
        loader(path)
    assert_typed_one_line(info.value, path)
    msg = str(info.value)
    if case == "missing":
        assert "file not found" in msg
    if case == "directory":
        assert "is a directory" in msg
    if case == "latin-1":
        assert "not UTF-8" in msg and "line 1" in msg
    if case == "nan":
        assert "nan" in msg.lower()


def test_cycle_errors_name_line_and_column(tmp_path):
    p = tmp_path / "c.csv"
    p.write_text("time_s,speed_mps,grade\n0,0,0\n1,fast,0\n")
    with pytest.raises(ParameterError, match=r"c.csv, line 3: speed_mps: cannot read 'fast'"):
        load_cycle(str(p))
    p.write_text("time_s,speed_mps,grade\n0,0,0\n1,1,5%\n2,1\n")
    with pytest.raises(ParameterError, match=r"c.csv, line 4: row: 2 cells but 3 columns"):
        load_cycle(str(p))
    p.write_text("time_s,speed_mps,grade\n0,0,0\n1,1,5%\n")  # "5 %" read as 0.05
    assert load_cycle(str(p)).grade.tolist() == [0.0, 0.05]
    p.write_text("time_s,speed_mps,gradient\n0,0,0\n1,1,0\n")
    with pytest.raises(ParameterError, match=r"gradient: unknown CSV column; did you mean 'grade'"):
        load_cycle(str(p))


# ---- unknown keys: did you mean ...? ----------------------------------------------------------
SCENARIO = """name = "tiny"

[line]
length = "1 km"
speed_limit = "50 km/h"

[[classes]]
name = "car"
vehicle = "car"
reaction_time = "1 s"

[simulation]
duration = "30 s"
dt = "0.5 s"
"""


def _line_of(text: str, pattern: str) -> int:
    """1-based line of the first line matching ``pattern`` (found independently of tractive)."""
    return next(i for i, ln in enumerate(text.splitlines(), 1) if re.match(pattern, ln))


@pytest.mark.parametrize(
    ("old", "new", "field", "line_pattern"),
    [
        ("speed_limit =", "speed_limt =", "line.speed_limt", r"speed_limt"),
        ("duration =", "duraton =", "simulation.duraton", r"duraton"),
        ("[simulation]", "[simulaton]", "simulaton", r"\[simulaton\]"),
        ("reaction_time =", "reaction_tme =", "classes[0].reaction_tme", r"reaction_tme"),
    ],
)
def test_misspelt_scenario_keys_fail_with_a_suggestion(tmp_path, old, new, field, line_pattern):
    text = SCENARIO.replace(old, new)
    path = tmp_path / "s.toml"
    path.write_text(text)
    with pytest.raises(ParameterError) as info:
        load_scenario(path)
    wrong = field.split(".")[-1].split("]")[-1]
    right = old.strip("[] =")
    assert difflib.get_close_matches(wrong, [right])  # the suggestion difflib would make
    line = _line_of(text, line_pattern)
    assert str(info.value) == (
        f"{path}, line {line}: {field}: unknown key; did you mean {right!r}?"
    )


def test_misspelt_vehicle_and_route_keys_fail_with_a_suggestion(tmp_path):
    v = tmp_path / "v.toml"
    v.write_text('empty_mass = "1 t"\nmax_power = "50 kW"\nline_speed = 20\nfrontal_aera = 2\n')
    with pytest.raises(ParameterError, match=r"v.toml, line 4: frontal_aera: unknown key; did "
                       r"you mean 'frontal_area'\?"):  # fmt: skip
        Vehicle.from_toml(v)
    r = tmp_path / "r.toml"
    r.write_text('[[stops]]\nposition = "0 m"\n[[stops]]\nposition = "1 km"\ndwel = "20 s"\n')
    with pytest.raises(ParameterError, match=r"r.toml, line 5: stops\[1\].dwel: unknown key; "
                       r"did you mean 'dwell'\?"):  # fmt: skip
        load_route(str(r))
    r.write_text('[[stops]]\nposition = "1 km"\n[[limit]]\nspeed = "50 km/h"\n')
    with pytest.raises(ParameterError, match=r"line 3: limit: unknown key; did you mean 'limits'"):
        load_route(str(r))


# ---- every documented key loads ---------------------------------------------------------------
FULL = """name = "full"

[line]
length = "2 km"
grade = "1 %"
speed_limit = "50 km/h"
ring = false
aspects = 4
block_length = "300 m"

[[classes]]
name = "lead"
vehicle = "car"
law = "trace"
trace = [["0 s", "0 m/s^2"], ["4 s", "-0.5 m/s^2"], {time = "8 s", acceleration = 0}]

[[classes]]
name = "follower"
vehicle = "car"
law = "driver"
reaction_time = "1 s"
emergency_deceleration = "3 m/s^2"
failure_deceleration = "inf"
comfort_time = "1.5 s"
comfort_deceleration = "1 m/s^2"
min_gap = "2 m"

[[classes]]
name = "train"
vehicle = "car"
law = "fixed-block"
sighting_margin = "100 m"
automatic_brake = false

[demand]
kind = "platoon"
vehicles = 3
initial_speed = "36 km/h"
initial_gap = "40 m"
class_sequence = ["lead", 1]
start = "0 s"

[[lights]]
position = "1.5 km"
red = "20 s"
green = "40 s"
offset = "5 s"

[detectors]
points = ["0.5 km"]
sections = [["0.2 km", "0.8 km"]]
interval = "10 s"

[simulation]
duration = "20 s"
dt = "0.5 s"
trajectories = true
trajectory_every = 2
"""


def test_every_documented_key_loads_and_a_trace_class_runs(tmp_path):
    """The file gives the same scenario as the dataclasses built by hand, and runs the same."""
    path = tmp_path / "full.toml"
    path.write_text(FULL)
    sc = load_scenario(path)
    car = tv.preset("car")
    expect = ms.Scenario(
        route=Route.simple(2000.0, grade=0.01, speed_limit=50 / 3.6),
        classes=(
            ms.VehicleClass(
                "lead", car, law="trace", trace=((0.0, 0.0), (4.0, -0.5), (8.0, 0.0)),
            ),
            ms.VehicleClass(
                "follower", car, law="driver", reaction_time=1.0, emergency_deceleration=3.0,
                failure_deceleration=math.inf, comfort_time=1.5, comfort_deceleration=1.0,
                min_gap=2.0,
            ),
            ms.VehicleClass(
                "train", car, law="fixed-block", sighting_margin=100.0, automatic_brake=False
            ),
        ),
        demand=ms.Demand(
            kind="platoon", vehicles=3, initial_speed=10.0, initial_gap=40.0,
            class_sequence=(0, 1), start=0.0,  # a seed is for poisson flows only
        ),
        lights=(ms.TrafficLight(position=1500.0, red=20.0, green=40.0, offset=5.0),),
        detectors=(500.0,),
        sections=((200.0, 800.0),),
        interval=10.0,
        duration=20.0,
        dt=0.5,
        ring=False,
        aspects=4,
        block_length=300.0,
        trajectories=True,
        trajectory_every=2,
        name="full",
    )  # fmt: skip
    for f in dataclasses.fields(ms.Scenario):
        if f.name != "route":
            assert getattr(sc, f.name) == getattr(expect, f.name), f.name
    for attr in ("length", "grades", "speed_limits", "stop_positions"):
        np.testing.assert_array_equal(getattr(sc.route, attr), getattr(expect.route, attr))
    got, ref = ms.run(sc), ms.run(expect)
    # class_sequence (0, 1) repeated: lead, follower, lead
    assert list(got.vehicles["class"].astype(str)) == ["lead", "follower", "lead"]
    np.testing.assert_array_equal(
        got.trajectories["speed_mps"].to_numpy(), ref.trajectories["speed_mps"].to_numpy()
    )
    # the lead follows its trace: -0.5 m/s² from 4 s to 8 s, so it loses at most 2 m/s
    lead = got.trajectories[got.trajectories["vehicle"] == 0]
    v_end = lead["speed_mps"].iloc[-1]
    assert v_end < 10.0 - 1.0 and v_end >= 10.0 - 0.5 * 4.0 - 1e-9


def test_share_and_entry_speed_load_where_the_demand_uses_them(tmp_path):
    """The two class keys the platoon of FULL would ignore (its class_sequence decides, its
    vehicles start at initial_speed; both refused there) load in a flow of drawn classes."""
    text = (
        FULL.replace('law = "trace"\n', 'law = "trace"\nentry_speed = "36 km/h"\n', 1)
        .replace('min_gap = "2 m"\n', 'min_gap = "2 m"\nshare = 0.5\n', 1)
        .replace('kind = "platoon"\nvehicles = 3\ninitial_speed = "36 km/h"\n'
                 'initial_gap = "40 m"\nclass_sequence = ["lead", 1]\n',
                 'kind = "flow"\nflow = "600/h"\n')
    )  # fmt: skip
    path = tmp_path / "flow.toml"
    path.write_text(text)
    sc = load_scenario(path)
    assert sc.classes[0].entry_speed == pytest.approx(10.0)
    assert sc.classes[1].share == 0.5


def test_trace_needs_the_trace_law_and_class_sequence_names_exist(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO.replace('reaction_time = "1 s"', "trace = [[0, 1]]"))
    with pytest.raises(ParameterError, match=r"classes\[0\].trace: a trace is only used with"):
        load_scenario(path)
    path.write_text(SCENARIO + '[demand]\nclass_sequence = ["bus"]\n')
    with pytest.raises(ParameterError, match=r"demand.class_sequence\[0\]: unknown class 'bus'"):
        load_scenario(path)


def test_schema_lists_every_key_of_the_documentation():
    """Every key shown in the scenario example of docs/microsim.md is a field of the schema."""
    doc = (Path(__file__).parents[1] / "docs" / "microsim.md").read_text(encoding="utf-8")
    example = doc.split("## Scenario files (TOML)", 1)[1].split("```toml", 1)[1].split("```")[0]
    # uncomment the commented-out keys of the example (``# vehicles = 100``)
    keys: set[tuple[str, str]] = set()
    table = ""
    for ln in example.splitlines():
        m = re.match(r"^\s*\[\[?(\w+)\]?\]", ln)
        if m:
            table = m.group(1)
            continue
        for key in re.findall(r"(?:^|[#;(]\s*|\bor\s+)(\w+)\s*=", ln):
            keys.add((table, key))
    schema = {("", k) for k, f in ScenarioFile.model_fields.items() if k in ("name",)}
    schema |= {(t, k) for t in ScenarioFile.model_fields if t != "name" for k in _table_keys(t)}
    assert keys == schema  # every documented key is in the schema, every key is documented


def test_the_documented_example_loads(tmp_path):
    doc = (Path(__file__).parents[1] / "docs" / "microsim.md").read_text(encoding="utf-8")
    example = doc.split("## Scenario files (TOML)", 1)[1].split("```toml", 1)[1].split("```")[0]
    path = tmp_path / "example.toml"
    path.write_text(example)
    sc = load_scenario(path)
    raw = tomllib.loads(example)
    assert sc.route.length == parse_quantity(raw["line"]["length"], "m", "length")
    assert sc.classes[0].comfort_time == parse_quantity(raw["classes"][0]["comfort_time"], "s", "")
    assert sc.demand.flow == pytest.approx(900 / 3600)


def test_every_builtin_scenario_loads_with_the_values_of_its_file():
    """Reference: the built-in TOML parsed here with tomllib and parse_quantity."""
    from importlib import resources

    for name in ms.scenario_names():
        sc = ms.load_scenario(name)
        raw = tomllib.loads(
            (resources.files("tractive") / "data" / "scenarios" / f"{name}.toml").read_text()
        )
        sim = raw["simulation"]
        assert sc.duration == parse_quantity(sim["duration"], "s", "d")
        assert sc.dt == parse_quantity(sim["dt"], "s", "dt")
        assert sc.name == raw["name"]
        assert [c.law for c in sc.classes] == [c.get("law", "driver") for c in raw["classes"]]
        assert sc.demand.kind == raw["demand"]["kind"]
        pts = raw.get("detectors", {}).get("points", [])
        assert sc.detectors == tuple(parse_quantity(p, "m", "p") for p in pts)


# ---- the grade range is the same everywhere ---------------------------------------------------
@pytest.mark.parametrize("grade", [MAX_GRADE, -MAX_GRADE, MAX_GRADE * 1.01, -MAX_GRADE * 1.01])
def test_one_grade_range_in_routes_cycles_and_force_commands(tmp_path, grade):
    ok = abs(grade) <= MAX_GRADE
    steep = tv.Vehicle(
        name="goat",
        empty_mass=1000.0,
        max_power=1e6,
        max_tractive_force=1e5,
        line_speed=10.0,
        drive="all",
        adhesion_coefficient=2.0,
    )
    csv = tmp_path / "r.csv"
    csv.write_text(f"position_m,grade,speed_limit_kmh,stop\n0,{grade},30,A\n100,,,B\n")
    toml = tmp_path / "r.toml"
    toml.write_text(f"[[stops]]\nposition = 100\n[[grades]]\ngrade = {grade}\n")
    cyc = tmp_path / "c.csv"
    cyc.write_text(f"time_s,speed_mps,grade\n0,0,{grade}\n1,1,0\n")
    scen = tmp_path / "s.toml"
    scen.write_text(SCENARIO.replace('speed_limit = "50 km/h"', f"grade = {grade}"))
    checks = [
        lambda: Route.from_csv(csv),
        lambda: Route.from_toml(toml),
        lambda: Route.simple(100.0, grade=grade),
        lambda: DriveCycle.from_csv(cyc),
        lambda: load_scenario(scen),
        lambda: equilibrium_speed(steep, grade),
    ]
    for check in checks:
        if ok:
            check()
        else:
            with pytest.raises(ParameterError, match="grade"):
                check()
    from typer.testing import CliRunner

    from tractive.cli import app

    runner = CliRunner()
    res = runner.invoke(app, ["vmax", "--vehicle", "metro", "--grade", f"{grade * 100} %"])
    res2 = runner.invoke(app, ["forces", "--vehicle", "metro", "--grades", f"0,{grade * 100}%"])
    for r in (res, res2):
        if ok:
            assert r.exit_code in (0, 2)  # 2: the metro cannot climb it (InfeasibleError)
            assert "must be in" not in r.stderr
        else:
            assert r.exit_code == 2 and f"{MAX_GRADE * 100:g} %" in r.stderr


def test_loaders_accept_what_they_write(tmp_path):
    """Round trip of a preset vehicle through to_toml and load_vehicle (the strict schema
    accepts the file the project itself writes)."""
    v = tv.preset("electric-bus")
    path = tmp_path / "bus.toml"
    v.to_toml(path)
    assert load_vehicle(str(path)) == v


def test_route_and_cycle_value_errors_name_the_line(tmp_path):
    """Errors found after parsing (order, ranges) still point at the line of the file; the
    expected line is located in the text by the test."""
    r = tmp_path / "r.toml"
    text = (
        '[[stops]]\nposition = "0 m"\n[[stops]]\nposition = "2 km"\n[[stops]]\n'
        'position = "1 km"\n[[limits]]\nspeed = "50 km/h"\n[[limits]]\nfrom = "0.5 km"\n'
        'speed = "-5 km/h"\n'
    )
    r.write_text(text.replace('speed = "-5 km/h"', 'speed = "20 km/h"'))
    third_stop = _line_of(text, 'position = "1 km"')  # the key of the third [[stops]]
    with pytest.raises(ParameterError, match=rf"r.toml, line {third_stop}: stops\[2\].position"):
        load_route(str(r))
    r.write_text(text.replace('position = "1 km"', 'position = "3 km"'))
    second_limit = _line_of(text, 'speed = "-5 km/h"')
    with pytest.raises(ParameterError, match=rf"line {second_limit}: limits\[1\].speed: must be"):
        load_route(str(r))
    c = tmp_path / "c.csv"
    c.write_text("time_s,speed_mps\n0,0\n1,1\n\n1,2\n")
    with pytest.raises(ParameterError, match=r"c.csv, line 5: time_s: times must be finite and"):
        load_cycle(str(c))
    c.write_text("time_s,speed_mps\n0,0\n1,-1\n")
    with pytest.raises(ParameterError, match=r"c.csv, line 3: speed_mps: must be >= 0"):
        load_cycle(str(c))
    p = tmp_path / "r.csv"
    p.write_text("position_m,grade,speed_limit_kmh,stop\n0,0,50,A\n100,1%,,\n100,2%,,\n200,,,B\n")
    with pytest.raises(ParameterError, match=r"r.csv, line 4: grade: a second value at the same"):
        Route.from_csv(p)
    p.write_text("position_m,speed_limit_kmh,stop\n0,50,A\n100,0,\n200,,B\n")
    with pytest.raises(ParameterError, match=r"r.csv, line 3: speed_limit_kmh: must be in"):
        Route.from_csv(p)


VALID_ROUTE = {
    "name": "fuzz",
    "default_dwell": "10 s",
    "stops": [{"name": "A", "position": "0 m"}, {"name": "B", "position": "1 km", "dwell": 5}],
    "grades": [{"from": 0, "grade": "1 %"}, {"from": "0.5 km", "grade": -0.02}],
    "limits": [{"from": 0, "speed": "50 km/h"}],
}


@FUZZ
@given(
    kind=st.sampled_from(["vehicle", "route-toml"]),
    key=KEYS | st.sampled_from(sorted(Vehicle.model_fields)),
    value=VALUES | SCALARS,
    where=st.integers(0, 3),
)
def test_one_mutated_key_of_a_valid_vehicle_or_route(tmp_path, kind, key, value, where):
    """A valid vehicle (the car preset) or route with one key set to a random value, at the top
    level or in one of the route's tables: it loads or fails typed."""
    if kind == "vehicle":
        doc = tomllib.loads(tv.preset("car").to_toml())
        doc[key] = value
    else:
        doc = {
            k: ([dict(x) for x in v] if isinstance(v, list) else v) for k, v in VALID_ROUTE.items()
        }
        table = [None, "stops", "grades", "limits"][where]
        if table is None:
            doc[key] = value
        else:
            doc[table][-1][key] = value
    path = tmp_path / "fuzz.toml"
    if _write_toml(path, doc):
        load_or_error(LOADERS[kind][1], path)


def test_the_bases_of_the_vehicle_and_route_mutations_are_valid(tmp_path):
    path = tmp_path / "r.toml"
    path.write_text(tomli_w.dumps(VALID_ROUTE))
    r = Route.from_toml(path)
    assert r.dwell_times.tolist() == [10.0, 5.0] and r.grades.tolist() == [0.01, -0.02]


@pytest.mark.parametrize(
    ("args", "name", "text", "field"),
    [
        (["cycle", "--cycle"], "empty.csv", "", "time_s: empty CSV"),
        (["cycle", "--cycle"], "c.csv", "time_s,speed_mps\n0,0\n1,x\n", "line 3: speed_mps"),
        (["run", "--vehicle", "tram", "--route"], "r.csv", "position_m,stop\n0,A\n9,B\n",
         "speed_limit_kmh: missing CSV column"),
        (["sim"], "s.toml", SCENARIO.replace("duration", "duraton"),
         "simulation.duraton: unknown key; did you mean 'duration'?"),
        (["vmax", "--vehicle"], "v.toml", "\x00\x01 = 3", "vehicle: invalid TOML"),
    ],
)  # fmt: skip
def test_the_command_line_reports_bad_files_in_one_line_with_exit_2(
    tmp_path, args, name, text, field
):
    """The issue's example: an empty cycle CSV printed a traceback with exit code 1."""
    from typer.testing import CliRunner

    from tractive.cli import app

    path = tmp_path / name
    path.write_text(text)
    res = CliRunner().invoke(app, [*args, str(path)])
    assert res.exit_code == 2, res.output
    err = res.stderr.strip()
    assert err.startswith(f"error: {path}") and "\n" not in err and field in err, err


def test_line_of_skips_multi_line_strings_and_arrays():
    """Reference: the line numbers of the keys, counted in the text by the test."""
    from tractive.io.files import line_of

    text = (
        'name = "x"\ndescription = """a\n[fake]\nlaw = 1\n"""\n[[classes]]\ntrace = [\n'
        "  [0, 1],\n]\nlaw = 'x'\n[[classes]]  # second\nlaw = 2\n[demand]\nkind = 1\n"
    )
    lines = text.splitlines()
    law = [i for i, ln in enumerate(lines, 1) if ln.startswith("law")]
    assert line_of(text, ("classes", 0, "law")) == law[1]  # law[0] is inside the string
    assert line_of(text, ("classes", 1, "law")) == law[2]
    assert line_of(text, ("fake", "law")) is None
    assert line_of(text, ("demand", "kind")) == lines.index("kind = 1") + 1
    assert line_of(text, ("classes", 1)) == lines.index("[[classes]]  # second") + 1


def test_a_misnamed_table_is_matched_by_its_keys_and_unknown_keys_come_first(tmp_path):
    """``[route]`` holding ``length`` is the ``[line]`` table (the only table with that key);
    its misspelt key is named too. An unknown key is reported before the keys it leaves
    missing (``[line]`` and ``[[classes]]`` are missing here as well)."""
    path = tmp_path / "s.toml"
    path.write_text('[route]\nlength = "1 km"\nspeed_limt = "50 km/h"\n')
    tables = [k for k in ScenarioFile.model_fields if k != "name"]
    assert [t for t in tables if "length" in _table_keys(t)] == ["line"]
    with pytest.raises(ParameterError) as info:
        load_scenario(path)
    assert str(info.value) == (
        f"{path}, line 1: route: unknown key; did you mean 'line'? "
        "(and speed_limt: did you mean 'speed_limit'?)"
    )
    path.write_text('[simulation]\nduraton = "10 s"\n')
    with pytest.raises(ParameterError, match=r"line 2: simulation.duraton: unknown key; did you"):
        load_scenario(path)
    p = tmp_path / "r.csv"  # no stop column: the row errors first, then "names no stop"
    p.write_text("position_m,grade,speed_limit_kmh\n0,0,50\n100,abc,50\n")
    with pytest.raises(ParameterError, match=r"r.csv, line 3: grade: cannot read 'abc'"):
        Route.from_csv(p)
    p.write_text("position_m,grade,speed_limit_kmh\n0,0,50\n100,0,50\n")
    with pytest.raises(ParameterError, match=r"r.csv: stop: the CSV names no stop"):
        Route.from_csv(p)


@pytest.mark.parametrize(
    ("data", "text"),
    [
        ({"stops": [5]}, "stops[0]: expected a table (got 5)"),
        ({"stops": []}, "stops: needs at least 1 item(s)"),
    ],
)
def test_schema_errors_are_in_the_words_of_the_file(data, text):
    """Found by a fuzz: pydantic's jargon reached the user ("Input should be a valid
    dictionary or instance of StopEntry", "List should have at least 1 item after
    validation", a stray ``.int`` of a union member in ``class_sequence[0].int``)."""
    with pytest.raises(ParameterError) as exc:
        Route.from_dict({"name": "r", "length": "1 km", **data})
    assert text in str(exc.value)
    assert "StopEntry" not in str(exc.value) and "validation" not in str(exc.value)


def test_a_union_member_is_not_named_in_the_location(tmp_path):
    from importlib import resources

    text = (resources.files("tractive") / "data" / "scenarios" / "car-platoon.toml").read_text()
    path = tmp_path / "s.toml"
    path.write_text(text.replace("[demand]", "[demand]\nclass_sequence = [1.5]", 1))
    with pytest.raises(ParameterError) as exc:
        load_scenario(path)
    assert exc.value.field == "demand.class_sequence[0]"
