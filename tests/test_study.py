"""Studies (tractive.study): the study file, grid and Monte Carlo designs, plan, in-process
runs, the results store (atomic parts, resume after SIGKILL equals an uninterrupted run
exactly) and DuckDB queries."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from tractive.cli import main
from tractive.errors import ParameterError
from tractive.gtfs.synthetic import write_feed
from tractive.study import load_study, open_study, plan, query, run
from tractive.study.design import conditions_table
from tractive.study.schema import study_dict

SRC = Path(__file__).resolve().parents[1] / "src"
STUDY = """name = "gen"
vehicles = ["electric-bus"]
dt = "0.5 s"
chunk_size = 8
[feed]
path = "feed"
[conditions]
passengers = [10, 60]
temperature = [-10, 20]
[[auxiliary]]
temperature = -10
power = "24 kW"
[[auxiliary]]
temperature = 20
power = "6 kW"
"""


@pytest.fixture(scope="module")
def study_file(tmp_path_factory):
    folder = tmp_path_factory.mktemp("study")
    write_feed(folder / "feed", lines=2, trips_per_direction=2)
    path = folder / "gen.toml"
    path.write_text(STUDY)
    return path


def _sorted(df: pd.DataFrame) -> pd.DataFrame:
    return df.sort_values(["vehicle", "trip_id", "condition"]).reset_index(drop=True)


def test_unknown_key_did_you_mean():
    with pytest.raises(ParameterError, match="did you mean 'vehicles'"):
        study_dict({"name": "x", "vehicle": ["bus"], "routes": ["demo-urban"]})


@pytest.mark.parametrize(
    ("extra", "field", "text"),
    [
        ({"dt": "-1 s"}, "dt", "must be in [0.0001, 10] s"),
        ({"conditions": {"passengers": [1, -4]}}, "conditions.passengers", "(vehicle bev-car)"),
        ({"conditions": {"passengers": [1, 4000]}}, "conditions.passengers", "capacity"),
        ({"conditions": {"aggressiveness": [0.5, 7]}}, "conditions.aggressiveness", "<= 1"),
    ],
)
def test_bad_step_and_conditions_refused_before_any_run(tmp_path, extra, field, text):
    """A bad time step or condition is refused when the study is opened (not when its probe or
    its run reaches the batch kernel), naming the study file and the condition."""
    base = {"name": "b", "vehicles": ["bev-car"], "routes": ["demo-urban"]}
    with pytest.raises(ParameterError) as exc:
        load_study(study_dict({**base, **extra}), tmp_path)
    assert exc.value.field == field and text in exc.value.message, str(exc.value)
    f = tmp_path / "bad.toml"
    lines = ['name = "b"', 'vehicles = ["bev-car"]', 'routes = ["demo-urban"]']
    if "dt" in extra:
        lines.append(f'dt = "{extra["dt"]}"')
    for key, values in extra.get("conditions", {}).items():
        lines += ["[conditions]", f"{key} = {values}"]
    f.write_text("\n".join(lines) + "\n")
    with pytest.raises(ParameterError, match=r"bad\.toml: " + field.replace(".", r"\.")):
        open_study(f)


def test_grid_and_auxiliary_power_by_temperature(study_file):
    s = open_study(study_file)
    assert s.simulations == 8 * 4
    c = s.conditions
    assert len(c) == 4 and sorted(set(c.passengers)) == [10, 60]
    assert c.set_index("temperature").auxiliary_power.to_dict() == {-10.0: 24000.0, 20.0: 6000.0}
    assert len(s.chunks) == 4  # 8 // 4 conditions = 2 trips per chunk, 4 trips per route


def test_monte_carlo_reproducible_with_seed():
    base = {
        "name": "mc",
        "vehicles": ["electric-bus"],
        "routes": ["demo-urban"],
        "design": {"kind": "monte-carlo", "samples": 50, "seed": 7},
        "conditions": {"passengers": {"low": 0, "high": 80}, "aggressiveness": [0.5, 1.0]},
    }
    a, b = conditions_table(study_dict(base)), conditions_table(study_dict(base))
    pd.testing.assert_frame_equal(a, b)
    assert a.passengers.between(0, 80).all() and set(a.aggressiveness) <= {0.5, 1.0}
    other = conditions_table(study_dict({**base, "design": {**base["design"], "seed": 8}}))
    assert not a.equals(other)
    with pytest.raises(ParameterError, match="samples"):
        conditions_table(study_dict({**base, "design": {"kind": "monte-carlo"}}))


def test_routes_study_runs_and_matches_simulate_many(tmp_path):
    from tractive.drive.batch import simulate_many

    spec = study_dict(
        {
            "name": "r",
            "vehicles": ["electric-bus"],
            "routes": ["demo-urban"],
            "conditions": {"passengers": [0, 50]},
        }
    )
    s = load_study(spec, tmp_path)
    info = run(s, tmp_path / "out")
    assert info["complete"] and info["simulations_run"] == 2
    got = query(tmp_path / "out", "SELECT * FROM results ORDER BY condition")
    ref = simulate_many("electric-bus", "demo-urban", 0.1, passengers=[0, 50])
    assert got.tank_energy_kwh.tolist() == ref.tank_energy_kwh.tolist()


def test_feed_dem_is_read_for_the_study(study_file):
    """``[feed] dem`` reaches the GTFS import (tractive.gtfs.dem; a raster that cannot be read
    is one line naming the file)."""
    spec = study_dict({"name": "d", "vehicles": ["electric-bus"],
                       "feed": {"path": "feed", "dem": "no-such.tif"}})  # fmt: skip
    with pytest.raises(ParameterError, match=r"^dem: .*no-such\.tif"):
        load_study(spec, study_file.parent)


def test_plan_counts_and_estimates(study_file):
    info = plan(open_study(study_file))
    assert info["simulations"] == 32 and info["chunks"] == 4
    assert info["estimated_time_s"] > 0 and info["probe_simulations_per_s"] > 0


def test_run_resume_after_sigkill_equals_uninterrupted(study_file, tmp_path):
    whole = tmp_path / "whole"
    run(open_study(study_file), whole)
    expected = _sorted(query(whole, "SELECT * FROM results"))
    assert len(expected) == 32
    assert (expected.peak_traction_power_kw > 0).all()  # the kernel's maxima are stored too
    killed = tmp_path / "killed"
    child = (
        "import sys, time\n"
        "from tractive.study import open_study, run\n"
        "s = open_study(sys.argv[1])\n"
        "run(s, sys.argv[2], progress=lambda d, n: time.sleep(30))\n"
    )
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    proc = subprocess.Popen([sys.executable, "-c", child, str(study_file), str(killed)], env=env)
    try:
        deadline = time.time() + 60
        while not list(killed.rglob("part-*.parquet")) and time.time() < deadline:
            time.sleep(0.05)
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    parts = list(killed.rglob("part-*.parquet"))
    assert len(parts) == 1  # killed mid-way: one chunk of four done
    info = run(open_study(study_file), killed)
    assert info["chunks_already_done"] == 1 and info["chunks_run"] == 3 and info["complete"]
    assert not list(killed.rglob(".*tmp*"))
    pd.testing.assert_frame_equal(_sorted(query(killed, "SELECT * FROM results")), expected)


def test_store_of_another_study_refused(study_file, tmp_path):
    run(open_study(study_file), tmp_path / "out", max_chunks=1)
    spec = study_dict({"name": "gen", "vehicles": ["electric-bus"], "routes": ["demo-urban"]})
    with pytest.raises(ParameterError, match="another study or of changed inputs"):
        run(load_study(spec, tmp_path), tmp_path / "out")


def test_cli_plan_run_query_json(study_file, tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["study", "plan", str(study_file), "--json"])
    assert exc.value.code == 0 and json.loads(capsys.readouterr().out)["simulations"] == 32
    out = tmp_path / "cli"
    with pytest.raises(SystemExit) as exc:
        main(["study", "run", str(study_file), "--out", str(out), "--json"])
    assert exc.value.code == 0 and json.loads(capsys.readouterr().out)["complete"]
    sql = "SELECT temperature_c, avg(tank_energy_kwh) AS e FROM results GROUP BY 1 ORDER BY 1"
    with pytest.raises(SystemExit) as exc:
        main(["study", "query", str(out), sql, "--json"])
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert [r["temperature_c"] for r in rows] == [-10, 20]
    assert rows[0]["e"] > rows[1]["e"]  # heating on a cold day costs energy
    with pytest.raises(SystemExit) as exc:
        main(["study", "query", str(out), "SELECT nope FROM results"])
    assert exc.value.code == 2


@pytest.mark.parametrize(
    ("extra", "field", "text"),
    [
        ({"conditions": {"passengers": [float("nan")]}}, "conditions.passengers[0]", "finite"),
        ({"conditions": {"passengers": []}}, "conditions.passengers", "at least 1"),
        ({"design": {"kind": "monte-carlo", "samples": 5},
          "conditions": {"passengers": {"low": 40, "high": 10}}}, "conditions.passengers",
         "must be >= low"),
        ({"design": {"kind": "monte-carlo", "samples": 5, "seed": -1}}, "design.seed", ">= 0"),
        ({"vehicles": ["bev-car", "bev-car"]}, "vehicles", "given twice: bev-car"),
    ],
)  # fmt: skip
def test_study_values_that_crashed_or_doubled_are_refused(extra, field, text):
    """Found by a fuzz: NaN passengers, an empty list, a range with high < low and a negative
    seed were tracebacks (IntCastingNaNError, ValueError); a vehicle named twice ran every trip
    twice and doubled the totals. Each is now a one-line error naming the key."""
    base = {"name": "b", "vehicles": ["bev-car"], "routes": ["demo-urban"]}
    with pytest.raises(ParameterError) as exc:
        study_dict({**base, **extra})
    assert exc.value.field == field and text in exc.value.message, str(exc.value)


@pytest.mark.parametrize(
    ("feed", "text"),
    [({"route_ids": ["L1", "NOPE"]}, "feed.route_ids: NOPE not among the routes"),
     ({"service_ids": ["NOPE"]}, "feed.service_ids: NOPE not a service of")],
)  # fmt: skip
def test_feed_filters_that_match_nothing_say_so(tmp_path, feed, text):
    """Found by the fuzz: route_ids with a misspelt id dropped it without a word, and a filter
    that matched nothing ended in "no usable trips in feed: " with nothing after the colon."""
    write_feed(tmp_path / "feed", lines=1, trips_per_direction=1)
    spec = study_dict({"name": "f", "vehicles": ["bev-car"], "feed": {"path": "feed", **feed}})
    with pytest.raises(ParameterError) as exc:
        load_study(spec, tmp_path)
    assert text in str(exc.value)


CAIRNS = Path(__file__).parent / "data" / "gtfs" / "cairns"


@pytest.mark.parametrize(
    ("day", "services", "trips"),
    [
        # read off the feed's calendar.txt and calendar_dates.txt by hand
        ("2014-06-03", ["Weekday-00"], 21),  # a Tuesday
        ("2014-05-30", ["Weekday-00", "Weekday-00-0000100"], 30),  # a Friday: its extra trips
        ("2014-05-31", ["Saturday-00"], 28),
        ("2014-06-09", ["Sunday-00"], 8),  # Queen's Birthday: weekday removed, Sunday added
    ],
)
def test_a_service_date_keeps_the_trips_of_that_day(day, services, trips):
    """A study (and ``ImportOptions.service_date``) can take the trips that run on one date:
    calendar.txt's weekdays within start_date..end_date, with calendar_dates.txt's added and
    removed services (calendar.txt was not read: every service's trips were imported)."""
    import datetime

    from tractive.gtfs import ImportOptions, load_feed

    for date in (day, datetime.date.fromisoformat(day)):  # a string or a TOML date
        spec = study_dict({"name": "c", "vehicles": ["electric-bus"],
                           "feed": {"path": str(CAIRNS), "service_date": date}})  # fmt: skip
        got = load_study(spec, CAIRNS)
        ids = sorted({t.service_id.removeprefix("CNS2014-CNS_MUL-") for t in got.trips})
        assert ids == services and len(got.trips) == trips
    feed = load_feed(CAIRNS, ImportOptions(service_date=day))
    assert len(feed.trips) == trips and feed.problems == ()


def test_a_service_date_without_trips_or_calendar_says_so(tmp_path):
    spec = study_dict({"name": "c", "vehicles": ["electric-bus"],
                       "feed": {"path": str(CAIRNS), "service_date": "2015-01-05"}})  # fmt: skip
    with pytest.raises(ParameterError, match=r"no trip runs on 2015-01-05 Monday by the "
                       r"calendar \(services that day: none\)"):  # fmt: skip
        load_study(spec, CAIRNS)
    with pytest.raises(ParameterError, match=r"feed.service_date: must be a date YYYY-MM-DD"):
        study_dict({"name": "c", "vehicles": ["bev-car"],
                    "feed": {"path": "x", "service_date": "next monday"}})  # fmt: skip
    write_feed(tmp_path / "feed", lines=1, trips_per_direction=1)
    (tmp_path / "feed" / "calendar.txt").unlink()
    spec = study_dict({"name": "f", "vehicles": ["bev-car"],
                       "feed": {"path": "feed", "service_date": "2025-03-03"}})  # fmt: skip
    with pytest.raises(ParameterError, match=r"service_date: .* neither calendar.txt nor "
                       r"calendar_dates.txt"):  # fmt: skip
        load_study(spec, tmp_path)


AUX = [{"temperature": -10, "power": "24 kW"}, {"temperature": 20, "power": "6 kW"}]


@pytest.mark.parametrize(
    ("extra", "field", "text"),
    [
        ({"auxiliary": AUX}, "auxiliary", "conditions.temperature only"),
        ({"auxiliary": [*AUX, {"temperature": 20, "power": "9 kW"}],
          "conditions": {"temperature": [0]}}, "auxiliary", "temperature 20 °C given twice"),
        ({"auxiliary": AUX, "conditions": {"temperature": [-10, 35]}},
         "conditions.temperature", "35 °C is beyond the [[auxiliary]] points (-10 to 20 °C)"),
        ({"auxiliary": AUX, "design": {"kind": "monte-carlo", "samples": 3},
          "conditions": {"temperature": {"low": -20, "high": 0}}}, "conditions.temperature",
         "-20 °C is beyond"),
        ({"design": {"samples": 10}}, "design.samples", "monte-carlo only"),
        ({"design": {"seed": 7}}, "design.seed", "monte-carlo only"),
    ],
)  # fmt: skip
def test_study_keys_without_effect_or_extrapolated_are_refused(tmp_path, extra, field, text):
    """Found by the fuzz: [[auxiliary]] points without a temperature condition, a temperature
    point given twice (np.interp took one of them), samples or a seed under a grid were
    accepted and had no effect, and a temperature beyond the points took the nearest point's
    power, each without a word."""
    base = {"name": "b", "vehicles": ["bev-car"], "routes": ["demo-urban"]}
    with pytest.raises(ParameterError) as exc:
        load_study(study_dict({**base, **extra}), tmp_path)
    assert exc.value.field == field and text in exc.value.message, str(exc.value)
    ok = {"auxiliary": AUX, "conditions": {"temperature": [-10, 5, 20]}}
    table = load_study(study_dict({**base, **ok}), tmp_path).conditions
    assert table["auxiliary_power"].tolist() == [24e3, 15e3, 6e3]  # linear between the points


def test_a_changed_timetable_or_vehicle_file_is_a_changed_input(tmp_path):
    """Found by an audit: the fingerprint hashed the routes' stops, dwells, grades and limits
    only, so a store was resumed after the timetable changed (T1's running time 400 -> 100 s)
    and kept the old late flags; a vehicle file changed in place was not seen either. Both
    are now changed inputs, refused for the old store; the same inputs give the same print."""
    feed = write_feed(tmp_path / "feed", lines=1, trips_per_direction=1)
    (tmp_path / "bus.toml").write_text(Path(load_vehicle_file()).read_text())
    study = tmp_path / "s.toml"
    study.write_text('name = "fp"\nvehicles = ["bus.toml"]\ndt = "1 s"\n[feed]\npath = "feed"\n')
    first = open_study(study).fingerprint
    assert open_study(study).fingerprint == first
    times = pd.read_csv(feed / "stop_times.txt", dtype=str)
    last = times.index[times.trip_id == times.trip_id.iloc[0]][-1]
    times.loc[last, "arrival_time"] = times.loc[last - 1, "departure_time"]  # a faster run
    times.to_csv(feed / "stop_times.txt", index=False)
    second = open_study(study).fingerprint
    assert second != first
    bus = tmp_path / "bus.toml"
    bus.write_text(bus.read_text().replace('auxiliary_power = "', 'auxiliary_power = "1'))
    assert open_study(study).fingerprint not in (first, second)


def load_vehicle_file() -> Path:
    """The electric-bus preset's file (a vehicle file to copy and change)."""
    return SRC / "tractive" / "data" / "vehicles" / "electric-bus.toml"


def test_vehicle_files_are_relative_to_the_study_file(tmp_path, monkeypatch):
    """Found by an audit: a study's vehicle file was read relative to the current directory
    (its feed relative to the study file), so ``tractive study report`` run from elsewhere
    lost the battery check; it is now relative to the study file, as the feed."""
    write_feed(tmp_path / "st" / "feed", lines=1, trips_per_direction=1)
    (tmp_path / "st" / "car.toml").write_text(
        (SRC / "tractive" / "data" / "vehicles" / "bev-car.toml").read_text())  # fmt: skip
    study = tmp_path / "st" / "s.toml"
    study.write_text('name = "rel"\nvehicles = ["car.toml"]\ndt = "1 s"\n[feed]\npath = "feed"\n')
    monkeypatch.chdir(tmp_path)  # not the study's folder
    run(open_study(study), tmp_path / "out")
    from tractive.study.network import network_report

    rep = network_report(tmp_path / "out")
    assert not any("not loaded" in n for n in rep.notes), rep.notes
    assert rep.battery.feasible_blocks.sum() == len(rep.blocks)


@pytest.mark.parametrize(
    ("passengers", "field"),
    [
        ([2.5, 3], "conditions.passengers[0]"),
        ({"low": 0.5, "high": 4}, "conditions.passengers.low"),
    ],
)
def test_fractional_passengers_are_refused(passengers, field):
    """Found by an audit: passengers 2.5 were rounded half to even without a word (2.5 -> 2,
    3.5 -> 4); the batch takes whole passengers, so the study refuses a fraction."""
    spec = {"name": "p", "vehicles": ["electric-bus"], "routes": ["demo-urban"],
            "conditions": {"passengers": passengers}}  # fmt: skip
    if isinstance(passengers, dict):
        spec["design"] = {"kind": "monte-carlo", "samples": 10}
    with pytest.raises(ParameterError, match=r"whole number") as exc:
        conditions_table(study_dict(spec))
    assert exc.value.field == field


def test_a_monte_carlo_passenger_range_draws_each_count_alike():
    """Found by an audit: {low = 10, high = 12} drew rounded uniform numbers, 10/11/12 at
    25/50/25 %; each whole count is now equally likely (1/3 each, to a binomial 5 sigma)."""
    spec = {"name": "p", "vehicles": ["electric-bus"], "routes": ["demo-urban"],
            "design": {"kind": "monte-carlo", "samples": 30000, "seed": 3},
            "conditions": {"passengers": {"low": 10, "high": 12}}}  # fmt: skip
    share = conditions_table(study_dict(spec)).passengers.value_counts(normalize=True)
    assert sorted(share.index) == [10, 11, 12]
    sigma = (1 / 3 * 2 / 3 / 30000) ** 0.5
    assert all(abs(share[k] - 1 / 3) < 5 * sigma for k in (10, 11, 12))


def test_report_tables_show_every_varied_condition(tmp_path, capsys):
    """Found by a new user's trial: two conditions with the same passengers and temperature
    showed different energies, the aggressiveness that told them apart not shown; the day and
    battery tables now show every condition column the study varies."""
    study = tmp_path / "s.toml"
    study.write_text(
        'name = "aggr"\nvehicles = ["bev-car"]\nroutes = ["demo-urban"]\ndt = "1 s"\n'
        "[conditions]\npassengers = [1]\naggressiveness = [0.5, 1.0]\n"
    )
    run(open_study(study), tmp_path / "out")
    with pytest.raises(SystemExit) as exc:
        main(["study", "report", str(tmp_path / "out"), "--out", str(tmp_path / "rep")])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "aggr. [-]" in out and "pax" in out and "temp." not in out
