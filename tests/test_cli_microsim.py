"""`tractive sim`: built-in scenarios and files, --json, outputs, errors."""

import json

import pytest
from typer.testing import CliRunner

from tractive import microsim as ms
from tractive.cli import app

runner = CliRunner()


@pytest.mark.parametrize("name", ms.scenario_names())
def test_builtin_scenarios_run_without_collision(name):
    res = runner.invoke(app, ["sim", name, "--json"])
    assert res.exit_code == 0, res.output
    d = json.loads(res.stdout)
    assert d["summary"]["collisions"] == 0
    assert d["summary"]["max_relative_balance_residual"] <= 1e-9


def test_sim_file_with_outputs(tmp_path):
    scen = tmp_path / "s.toml"
    scen.write_text(
        'name = "mine"\n[line]\nlength = "2 km"\nspeed_limit = "50 km/h"\n'
        '[[classes]]\nvehicle = "car"\nreaction_time = "1 s"\n'
        '[demand]\nkind = "flow"\nflow = "900/h"\nheadways = "poisson"\nseed = 3\n'
        '[[lights]]\nposition = "1.5 km"\nred = "30 s"\ngreen = "30 s"\n'
        '[detectors]\npoints = ["1 km"]\n[simulation]\nduration = "10 min"\ndt = "0.5 s"\n'
        "trajectories = true\n"
    )
    out = tmp_path / "out"
    res = runner.invoke(app, ["sim", str(scen), "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert "Microsimulation: mine" in res.stdout
    for f in ("vehicles.parquet", "detectors.csv", "time_space.png", "detectors.png"):
        assert (out / f).exists()


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ('[line]\nlength = "-2 km"\n[[classes]]\nvehicle = "car"\n', "length"),
        ('[line]\nlength = "2 km"\n[[classes]]\nvehicle = "hovercraft"\n', "vehicle"),
        ('[line]\nlength = "2 km"\n[[classes]]\nvehicle = "car"\nlaw = "psychic"\n', "law"),
        (
            '[line]\nlength = "2 km"\n[[classes]]\nvehicle = "car"\n[demand]\nkind = "flow"\n'
            'flow = "-5/h"\n',
            "demand.flow",
        ),
        ('[line]\nlength = "2 km"\n', "classes"),
    ],
)
def test_bad_scenario_exit_2(tmp_path, text, field):
    scen = tmp_path / "bad.toml"
    scen.write_text(text)
    res = runner.invoke(app, ["sim", str(scen)])
    assert res.exit_code == 2, res.output
    assert res.stderr.startswith("error: ") and field in res.stderr


CAR_LINE = '[line]\nlength = "2 km"\n[[classes]]\nvehicle = "car"\n'


@pytest.mark.parametrize(
    ("text", "quoted"),
    [
        (CAR_LINE + '[demand]\nkind = "flow"\nflow = "-600/h"\n', "> 0 1/h (got -600 1/h)"),
        (CAR_LINE + '[simulation]\nduration = "-1 min"\n', "> 0 min (got -1 min)"),
        (CAR_LINE.replace('"car"\n', '"car"\nreaction_time = "-500 ms"\n'), "(got -500 ms)"),
    ],
)
def test_bad_scenario_is_quoted_in_the_files_unit(tmp_path, text, quoted):
    """As the options are: flow = "-600/h" was refused as "(got -0.166667 veh/s)"."""
    scen = tmp_path / "bad.toml"
    scen.write_text(text)
    res = runner.invoke(app, ["sim", str(scen)])
    assert res.exit_code == 2, res.output
    assert quoted in res.stderr and res.stderr.count("\n") == 1


def _scenario_with(tmp_path, name, old, new):
    from importlib import resources

    text = (resources.files("tractive") / "data" / "scenarios" / f"{name}.toml").read_text()
    assert old in text
    path = tmp_path / f"{name}.toml"
    path.write_text(text.replace(old, new, 1))
    return path


def test_a_run_with_collisions_is_not_ok(tmp_path):
    """Found by a fuzz: a fixed block with sighting margin 0 (drivers see each signal too late)
    ran trains through each other (10 collisions, smallest gap −1.8 km) and a driver law with
    failure_deceleration below emergency_deceleration collided in a platoon, both with exit 0
    and nothing but the count in the table. Now the status is ``collisions``, exit 3 with one
    line on stderr saying why."""
    path = _scenario_with(tmp_path, "metro-fixed-block", 'sighting_margin = "150 m"',
                          'sighting_margin = "0 m"')  # fmt: skip
    res = runner.invoke(app, ["sim", str(path), "--json"])
    assert res.exit_code == 3, res.output
    d = json.loads(res.stdout)
    assert d["summary"]["status"] == "collisions" and d["summary"]["collisions"] > 0
    assert "status: collisions:" in res.stderr and "smallest gap" in res.stderr
    sc = ms.load_scenario(path)
    r = ms.run(sc)
    assert r.status == "collisions" and r.collisions == d["summary"]["collisions"]


def test_a_light_too_close_to_the_entry_is_refused(tmp_path):
    """Found by the fuzz: a light within the comfortable stopping distance of the entry had no
    effect at all (every vehicle entered too late to stop at its red and passed as at amber);
    the run looked like a street without it. Now it is refused, naming the distance needed,
    v²/(2·b) of the entry speed and the service deceleration: 48.2 m for the car at 50 km/h,
    2 m/s²."""
    path = _scenario_with(tmp_path, "signalised-street", 'position = "1.2 km"',
                          'position = "30 m"')  # fmt: skip
    res = runner.invoke(app, ["sim", str(path), "--json"])
    assert res.exit_code == 2, res.output
    msg = json.loads(res.stdout)["error"]["message"]
    need = (50 / 3.6) ** 2 / (2 * 2.0)
    assert f"lights[0].position: must be >= {need:.4g} m from the entry" in msg
    ok = _scenario_with(tmp_path, "signalised-street", 'position = "1.2 km"', 'position = "49 m"')
    ms.load_scenario(ok)  # beyond the stopping distance: accepted


@pytest.mark.parametrize(
    ("make", "field", "text"),
    [
        (lambda: ms.Demand(kind="flow", flow=0.2, headways="poisson", seed=-1), "demand.seed",
         "[0, 2^63)"),
        (lambda: ms.Demand(kind="timetable", departures=(-60.0, 0.0)), "demand.departures",
         ">= 0 s"),
        (lambda: _platoon(trajectory_every=2**70), "trajectory_every", "[1, 1e9]"),
        (lambda: _platoon(interval=1e-6), "interval", ">= dt"),
        (lambda: _platoon(aspects=1_000_000), "aspects", "[2, 8]"),
    ],
)  # fmt: skip
def test_scenario_values_that_broke_or_hung_a_run_are_refused(make, field, text):
    """Found by a fuzz: a negative seed was a ValueError from NumPy (exit 1), a huge
    trajectory_every a numba TypingError, a detector interval of 1 µs a MemoryError or a hang,
    a million aspects a hang, negative departures ran. Each is now a one-line error."""
    from tractive.errors import ParameterError

    with pytest.raises(ParameterError) as exc:
        make()
    assert exc.value.field == field and text in exc.value.message


def _platoon(**kw):
    sc = ms.load_scenario("car-platoon")
    import dataclasses

    return dataclasses.replace(sc, **kw)


@pytest.mark.parametrize(
    ("kw", "field", "text"),
    [
        ({"kind": "max", "flow": 0.2}, "demand.flow", "not used with kind = max"),
        ({"kind": "max", "initial_speed": 10.0}, "demand.initial_speed", "kind = max"),
        ({"kind": "platoon", "vehicles": 5, "seed": 3}, "demand.seed", "kind = platoon"),
        ({"kind": "timetable", "departures": (0.0, 60.0), "headway": 30.0}, "demand.headway",
         "not both"),
        ({"kind": "flow", "flow": 0.2, "seed": 3}, "demand.seed", "constant headways"),
    ],
)  # fmt: skip
def test_a_demand_key_its_kind_does_not_use_is_refused(kw, field, text):
    """Found by the fuzz: such keys were ignored without a word (the run was that of the
    demand without them)."""
    from tractive.errors import ParameterError

    with pytest.raises(ParameterError) as exc:
        ms.Demand(**kw)
    assert exc.value.field == field and text in exc.value.message


@pytest.mark.parametrize(
    ("make", "field", "text"),
    [
        (lambda: ms.VehicleClass("c", "car", entry_speed=500 / 3.6), "entry_speed",
         "line_speed"),
        (lambda: ms.VehicleClass("c", "car", comfort_time=2.0), "comfort_time",
         "comfort_deceleration"),
        (lambda: ms.VehicleClass("c", "car", automatic_brake=True), "automatic_brake",
         "fixed-block"),
        (lambda: _ring(initial_gap=10.0), "demand.initial_gap", "ring"),
        (lambda: ms.VehicleClass("c", "car", sighting_margin=50.0), "sighting_margin",
         "fixed-block only"),
        (lambda: _platoon(aspects=4), "aspects", "law = fixed-block only"),
        (lambda: _platoon(block_length=400.0), "block_length", "law = fixed-block only"),
    ],
)  # fmt: skip
def test_class_and_ring_keys_without_effect_are_refused(make, field, text):
    """Found by the fuzz: an entry speed above the vehicle's line speed was capped, a comfort
    time without its deceleration, train protection for a road driver, an initial gap on a
    ring, a sighting margin for a road driver and the signal aspects or block length of a
    line without trains were ignored, each without a word."""
    from tractive.errors import ParameterError

    with pytest.raises(ParameterError) as exc:
        make()
    assert exc.value.field == field and text in exc.value.message


def _ring(**demand):
    import dataclasses

    sc = ms.load_scenario("ring-road")
    return dataclasses.replace(sc, demand=dataclasses.replace(sc.demand, **demand))


def test_a_class_level_error_names_the_class_and_the_line(tmp_path):
    """Found by the fuzz: ``reaction_time: of class car must be >= dt`` named neither the
    class's table nor the line of the file."""
    path = _scenario_with(tmp_path, "car-platoon", 'reaction_time = "1 s"',
                          'reaction_time = "0.1 s"')  # fmt: skip
    res = runner.invoke(app, ["sim", str(path), "--json"])
    assert res.exit_code == 2
    msg = json.loads(res.stdout)["error"]["message"]
    assert ", line " in msg and "classes[0].reaction_time: of class car must be >= dt" in msg


def test_a_duration_of_no_whole_number_of_steps_is_rounded_and_said(tmp_path):
    """Found by the fuzz: 1 s at dt = 0.3 s ran 3 steps (0.9 s) without a word. The duration
    is rounded to the nearest whole number of steps (at least one), with a warning, and the
    scenario carries the rounded duration (its flows and intervals are those of the run)."""
    import dataclasses

    from tractive.errors import RoundedInputWarning

    sc = ms.load_scenario("car-platoon")
    with pytest.warns(RoundedInputWarning, match=r"1 s is not a whole number of steps of dt = "
                      r"0.3 s; 3 steps \(0.9 s\)"):  # fmt: skip
        short = dataclasses.replace(sc, duration=1.0, dt=0.3)
    assert short.duration == pytest.approx(0.9, rel=1e-15)
    with pytest.warns(RoundedInputWarning, match=r"; 1 step \(0.5 s\)"):
        one = dataclasses.replace(sc, duration=0.1, dt=0.5)  # never 0 steps
    assert one.duration == 0.5
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        exact = dataclasses.replace(sc, duration=0.3 * 7, dt=0.3)  # 2.1 s: 7 steps (to 1e-9)
    assert exact.duration == 0.3 * 7
    path = _scenario_with(tmp_path, "car-platoon", 'dt = "0.2 s"', 'dt = "0.7 s"')
    with pytest.warns(RoundedInputWarning, match=r"900 s is not a whole number of steps of "
                      r"dt = 0.7 s; 1286 steps \(900.2 s\) simulated"):  # fmt: skip
        res = runner.invoke(app, ["sim", str(path), "--json"])
    assert res.exit_code == 0, res.output


def test_a_trace_above_the_line_limit_warns():
    """Found by the fuzz: a trace class followed its acceleration trace to 198 km/h on a 50
    km/h line without a word. A trace is a prescribed a(t) (disturbance experiments may want
    it as given), so it still runs, with a ScenarioWarning giving the speed it asks for: the
    start speed plus the largest rise of the integral of a (from t = 0 at a platoon's initial
    speed, from any trace time at the entry speed for demands that enter later)."""
    import dataclasses
    import warnings

    from tractive.errors import ScenarioWarning

    sc = ms.load_scenario("car-platoon")
    line = sc.route  # 50 km/h, the car enters at it
    assert float(line.speed_limits.max()) == pytest.approx(50 / 3.6)
    v0 = 50 / 3.6
    # (a platoon starts at its initial_speed: a class entry_speed is refused there)
    lead = ms.VehicleClass("lead", "car", law="trace",
                           trace=((0.0, 0.0), (10.0, 1.0), (20.0, 0.0)))  # fmt: skip
    demand = ms.Demand(kind="platoon", vehicles=2, class_sequence=(0, 1), initial_speed=v0)
    with pytest.warns(ScenarioWarning, match=r"classes\[0\].trace: class lead is asked for 86 "
                      r"km/h \(at t = 20 s\), above .* \(50 km/h\)"):  # fmt: skip
        dataclasses.replace(sc, classes=(lead, sc.classes[0]), demand=demand)
    trace = ((0.0, -1.0), (5.0, 1.0), (10.0, 0.0))
    back = ms.VehicleClass("lead", "car", law="trace", trace=trace)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # down 5 m/s and back up: within the limit
        dataclasses.replace(sc, classes=(back, sc.classes[0]), demand=demand)
    back = ms.VehicleClass("lead", "car", law="trace", entry_speed=v0, trace=trace)
    flow = ms.Demand(kind="flow", flow=0.1, class_sequence=(0, 1))
    with pytest.warns(ScenarioWarning, match=r"asked for 68 km/h \(at t = 10 s\)"):
        # entering at t = 5 s, a vehicle gains the whole 5 m/s of the second segment
        dataclasses.replace(sc, classes=(back, sc.classes[0]), demand=flow)


def test_a_trace_that_stops_and_starts_again_is_counted_from_rest():
    """Found by the review: a platoon's trace that brakes to a stop and then accelerates
    reached 107 km/h on a 50 km/h line without a warning (the speed cannot go below 0, the
    integral of a did). Entry 10 m/s, −5 m/s² for 10 s (at rest after 2 s), then +1 m/s² to
    t = 40 s: 30 m/s = 108 km/h."""
    import dataclasses

    from tractive.errors import ScenarioWarning

    sc = dataclasses.replace(ms.load_scenario("car-platoon"), duration=40.0)
    lead = ms.VehicleClass("lead", "car", law="trace", trace=((0.0, -5.0), (10.0, 1.0)))
    demand = ms.Demand(kind="platoon", vehicles=2, class_sequence=(0, 1), initial_speed=10.0)
    with pytest.warns(ScenarioWarning, match=r"asked for 108 km/h \(at t = 40 s\)"):
        dataclasses.replace(sc, classes=(lead, sc.classes[0]), demand=demand)
