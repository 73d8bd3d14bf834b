"""Network outputs (tractive.study.network, tractive.plots.network, ``tractive study report``):
on a generated feed with exact distances and a known timetable (tractive.gtfs.synthetic), block
and day sums against independent DuckDB sums of the store's rows, the late flag against the
hand-computed schedule, the battery share against its closed form, the peak power against the
power limit, a DuckDB max over the stored rows and recorded runs of every trip (the
independent reference: Trip.columns step by step), a store of the earlier format (no peak
power) refused by ``run`` and read with a note, bad options as one-line errors (exit code 2)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from tractive.cli import main
from tractive.drive.trip import simulate
from tractive.errors import ParameterError
from tractive.gtfs.synthetic import write_feed
from tractive.physics.vehicle import load_vehicle
from tractive.study import open_study, query, run
from tractive.study.design import VARIED
from tractive.study.network import (
    block_table,
    network_report,
    study_of_store,
    trip_table,
    usable_energy,
)

SPEED = 40.0 / 3.6  # m/s between stops in the timetable
LEG, SPACING, DWELL = 2000.0, 400.0, 20.0
STUDY = """name = "net"
vehicles = ["bev-car", "electric-bus"]
dt = "0.5 s"
[feed]
path = "feed"
[conditions]
passengers = [1, 4]
"""


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    """A run store: 2 lines x 2 directions x 3 trips; line L1 is one block of its 6 trips, L2
    has blocks L2-B0, L2-B1 (out and back) and two trips without block_id."""
    folder = tmp_path_factory.mktemp("net")
    feed = write_feed(folder / "feed", lines=2, trips_per_direction=3, leg=LEG,
                      stop_spacing=SPACING, speed=SPEED, dwell=DWELL)  # fmt: skip
    trips = pd.read_csv(feed / "trips.txt", dtype=str)
    trips.loc[trips.route_id == "L1", "block_id"] = "L1-all"
    trips.loc[trips.block_id == "L2-B2", "block_id"] = ""
    trips.to_csv(feed / "trips.txt", index=False)
    (folder / "net.toml").write_text(STUDY)
    run(open_study(folder / "net.toml"), folder / "out")
    return folder / "out"


@pytest.fixture(scope="module")
def report(store):
    return network_report(store)


def test_block_sums_equal_the_sum_of_trip_rows(store, report):
    sql = """SELECT vehicle, condition, block_id, count(*) AS n, sum(tank_energy_kwh) AS e,
             sum(distance_m) / 1000 AS km FROM results WHERE block_id <> ''
             GROUP BY ALL"""
    ref = query(store, sql)
    b = report.blocks.merge(ref, on=["vehicle", "condition", "block_id"])
    assert len(b) == 2 * 2 * 3  # vehicles x conditions x named blocks
    np.testing.assert_allclose(b.energy_kwh, b.e, rtol=1e-12)
    np.testing.assert_allclose(b.distance_km, b.km, rtol=1e-12)
    assert (b.trips == b.n).all()
    one = report.blocks.query("block_id == 'L1-all'").iloc[0]
    assert one.trips == 6 and one.trip_ids.split() == sorted(
        one.trip_ids.split(), key=lambda t: (int(t[-1]), t[3])
    )  # in order of departure: out T0, back T0, out T1, ...
    own = report.blocks[report.blocks.block_source == "trip"]
    assert set(own.block_id) == {"L2-0-T2", "L2-1-T2"} and (own.trips == 1).all()
    assert any("single trips without block_id" in n for n in report.notes)


def test_max_draw_follows_the_trips_in_order():
    """A trip that gives energy back (downhill) lowers the draw: the battery must cover the
    largest cumulative draw at a trip's end, not the sum."""
    rows = []
    for block, draws in (("A", [2.0, -1.0, 3.0]), ("B", [1.0, -2.0, 3.0])):
        for k, d in enumerate(draws):
            rows.append({"vehicle": "v", "condition": 0, "service_id": "S", "block_id": block,
                         "trip_id": f"{block}{k}", "departure_s": 100.0 * (3 - k),  # reversed
                         "arrival_s": 100.0 * (3 - k) + 50, "distance_km": 1.0,
                         "energy_kwh": d, "wall_energy_kwh": np.nan, "fuel_l": np.nan,
                         "battery_draw_kwh": d, "running_time_s": 50.0,
                         "scheduled_running_time_s": 50.0, "late": False,
                         "status": "stalled" if (block, k) == ("A", 1) else "ok"})  # fmt: skip
    b = block_table(pd.DataFrame(rows)).set_index("block_id")
    # in departure order A runs 3, -1, 2 (cumulative 3, 2, 4: the sum) and B runs 3, -2, 1
    # (cumulative 3, 1, 2: the battery must hold 3, more than the sum 2)
    assert b.loc["A", "energy_kwh"] == 4.0 and b.loc["A", "max_draw_kwh"] == 4.0
    assert b.loc["B", "energy_kwh"] == 2.0 and b.loc["B", "max_draw_kwh"] == 3.0
    assert b.loc["A", "trip_ids"] == "A2 A1 A0"
    assert b.loc["A", "trips_not_ok"] == 1 and b.loc["B", "trips_not_ok"] == 0


def test_late_flag_against_the_hand_computed_schedule(store):
    rows = query(store, "SELECT * FROM results")
    # 11 stops 400 m apart on 2 x 2000 m at 40 km/h, 9 intermediate dwells of 20 s
    scheduled = 2 * LEG / SPEED + 9 * DWELL
    assert scheduled == 540.0
    np.testing.assert_allclose(rows.scheduled_running_time_s, scheduled, atol=0.5)
    flips = set()
    for margin in (0.0, 10.0, 60.0, 120.0):
        t = trip_table(rows, late=margin)
        expected = t.running_time_s - 540.0 > margin
        assert (t.late == expected).all()
        np.testing.assert_allclose(t.delay_s, t.running_time_s - 540.0, atol=0.5)
        flips.add(int(t.late.sum()))
    assert len(flips) > 1  # the margins split the trips: the flag is not constant


def test_per_day_totals(store, report):
    ref = query(store, "SELECT vehicle, condition, service_id, count(*) AS n, "
                       "sum(tank_energy_kwh) AS e FROM results GROUP BY ALL")  # fmt: skip
    d = report.days.merge(ref, on=["vehicle", "condition", "service_id"])
    assert len(d) == 4 and (d.trips == 12).all() and (d.trips == d.n).all()
    assert (d.blocks == 5).all()  # L1-all, L2-B0, L2-B1 and two trips on their own
    np.testing.assert_allclose(d.energy_kwh, d.e, rtol=1e-12)
    by_blocks = report.blocks.groupby(["vehicle", "condition"]).energy_kwh.sum()
    np.testing.assert_allclose(d.set_index(["vehicle", "condition"]).energy_kwh, by_blocks)


def test_battery_share_closed_form(store):
    """Trips of both lines and directions have the same geometry, so every trip draws about the
    same energy e; the blocks draw 6e, 2e, 2e, e, e. A battery of 3e runs 4 of the 5 blocks,
    1.5e runs 2, 7e all of them, e/2 none."""
    base = network_report(store)
    for _, t in base.trips.groupby(["vehicle", "condition"]):
        e = t.battery_draw_kwh.to_numpy()
        assert e.std() < 0.05 * e.mean()
    for veh, t in base.trips.groupby("vehicle"):
        e = t.battery_draw_kwh.mean() * 3.6e6  # J
        for factor, share in ((3.0, 0.8), (1.5, 0.4), (7.0, 1.0), (0.5, 0.0)):
            rep = network_report(store, battery=factor * e)
            assert len(rep.battery) == 4  # both vehicles are electric, two conditions each
            b = rep.battery[rep.battery.vehicle == veh]
            np.testing.assert_allclose(b.feasible_share, share)
            assert (b.blocks == 5).all() and (b.feasible_blocks == round(5 * share)).all()


def test_usable_energy_of_the_vehicle_battery():
    car = load_vehicle("bev-car")
    assert car.battery is not None
    assert usable_energy(car) == car.battery.capacity * car.battery.initial_soc
    assert usable_energy(car, 1e8) == 1e8  # an explicit usable energy wins
    assert np.isnan(usable_energy(load_vehicle("electric-bus")))  # no battery model
    assert np.isnan(usable_energy(load_vehicle("petrol-car"), 1e8))  # not electric


def test_routes_energy_spread_and_peak_power(report):
    r = report.routes
    assert set(r.route_id) == {"L1", "L2"} and (r.trips == 6).all()
    assert (r.energy_kwh_per_km_min <= r.energy_kwh_per_km_mean).all()
    assert (r.energy_kwh_per_km_mean <= r.energy_kwh_per_km_max).all()
    bus = load_vehicle("electric-bus")
    # accelerating at 1.2 m/s² to 50 km/h needs more than 200 kW: the power limit binds and
    # the peak at the wheel is ηT·Pmax
    peak = r[r.vehicle == "electric-bus"].peak_traction_power_kw
    np.testing.assert_allclose(peak, bus.transmission_efficiency * bus.max_power / 1e3, rtol=1e-9)
    car = r[r.vehicle == "bev-car"]
    assert (car.peak_battery_power_kw > car.peak_traction_power_kw).all()  # drive losses


def test_store_records_its_study(store):
    s = study_of_store(store)
    assert s is not None and s.spec.name == "net"
    assert s.fingerprint == json.loads((store / "manifest.json").read_text())["fingerprint"]


def test_bad_options_are_one_line_errors(store, tmp_path, capsys):
    with pytest.raises(ParameterError, match=r"^late: .*\[0, 86400\] s"):
        network_report(store, late=-1.0)
    with pytest.raises(ParameterError, match=r"^battery: "):
        network_report(store, battery=0.0)
    for args in (["--late", "-1"], ["--battery", "0 kWh"], ["--late", "5 kg"]):
        with pytest.raises(SystemExit) as exc:
            main(["study", "report", str(store), "--out", str(tmp_path / "r"), *args])
        err = capsys.readouterr().err.strip()
        assert exc.value.code == 2 and err.startswith("error: ") and "\n" not in err
    with pytest.raises(SystemExit) as exc:
        main(["study", "report", str(tmp_path)])
    assert exc.value.code == 2 and "not a results store" in capsys.readouterr().err


def test_cli_report_tables_and_plots(store, tmp_path, capsys):
    out = tmp_path / "rep"
    with pytest.raises(SystemExit) as exc:
        main(["study", "report", str(store), "--late", "1.5", "--battery", "5 kWh",
              "--out", str(out), "--json"])  # fmt: skip
    assert exc.value.code == 0
    info = json.loads(capsys.readouterr().out)
    assert info["late_margin_s"] == 90.0 and info["usable_energy_kwh"]["bev-car"] == 5.0
    assert {r["route_id"] for r in info["routes"]} == {"L1", "L2"}
    for name in ("trips", "blocks", "days", "routes", "battery", "route_day"):
        assert (out / f"{name}.csv").exists() and (out / f"{name}.parquet").exists()
    pd.testing.assert_frame_equal(
        pd.read_parquet(out / "blocks.parquet"), pd.read_csv(out / "blocks.csv"),
        check_dtype=False, check_exact=False,
    )  # fmt: skip
    for png in ("energy_per_km.png", "route-L1.png", "route-L2.png"):
        assert (out / png).read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(SystemExit) as exc:
        main(["study", "report", str(store), "--out", str(out)])
    text = capsys.readouterr().out
    assert exc.value.code == 0 and "kWh/km" in text and "traction" in text and "[kW]" in text


def test_docs_example_runs(tmp_path, monkeypatch):
    """The Python example of docs/gtfs.md, "Network outputs", runs as written."""
    import re
    from pathlib import Path

    monkeypatch.chdir(tmp_path)
    text = (Path(__file__).resolve().parents[1] / "docs" / "gtfs.md").read_text(encoding="utf-8")
    section = text[text.index("## Network outputs") :]
    code = re.findall(r"```python\n(.*?)```", section, re.S)[0]
    exec(compile(code, "docs/gtfs.md", "exec"), {"__name__": "docs"})
    assert (tmp_path / "net" / "report" / "route-L1.png").exists()


def test_store_of_an_earlier_version_gains_its_study(store, tmp_path):
    import shutil

    old = tmp_path / "old"
    shutil.copytree(store, old)
    man = json.loads((old / "manifest.json").read_text())
    del man["spec"], man["folder"]
    (old / "manifest.json").write_text(json.dumps(man))
    assert study_of_store(old) is None
    info = run(open_study(store.parent / "net.toml"), old)  # resume: nothing left to run
    assert info["chunks_run"] == 0 and study_of_store(old) is not None


def test_route_peak_is_the_duckdb_max_of_the_stored_rows(store, report):
    sql = """SELECT route_id, vehicle, max(peak_traction_power_kw) AS tr,
             max(peak_battery_power_kw) AS bat FROM results GROUP BY ALL"""
    ref = query(store, sql)
    r = report.routes.merge(ref, on=["route_id", "vehicle"])
    assert len(r) == 4 and (r.tr > 0).all()
    np.testing.assert_array_equal(r.peak_traction_power_kw, r.tr)
    np.testing.assert_array_equal(r.peak_battery_power_kw, r.bat)  # NaN for the bus
    assert r[r.vehicle == "electric-bus"].bat.isna().all()
    assert (r[r.vehicle == "bev-car"].bat > 0).all()


def test_stored_peaks_equal_recorded_runs(store, report):
    """The independent reference (the report's former way): every trip recorded step by step
    (tractive.drive.trip.simulate) with each vehicle under each condition as in
    tractive.study.run.run_trips; its per-step maxima (Trip.columns) against the stored rows,
    which the batch kernel wrote without records (steady cruises in one step: not exact)."""
    study = study_of_store(store)
    assert study is not None
    got = report.trips.set_index(["trip_id", "vehicle", "condition"])
    n = 0
    for name in study.spec.vehicles:
        base = load_vehicle(name)
        for c in study.conditions.itertuples(index=False):
            fields = {k: getattr(c, k) for k in VARIED if k in study.conditions}
            fields["passengers"] = int(fields["passengers"])
            veh = base.replace(**fields)
            for trip in study.trips:
                cols = simulate(veh, trip.route, study.spec.dt).columns()
                row = got.loc[(trip.trip_id, name, int(c.condition))]
                assert row.peak_traction_power_kw == pytest.approx(
                    cols["traction_power_w"].max() / 1e3, rel=1e-9
                )
                if "battery_power_w" in cols:
                    assert row.peak_battery_power_kw == pytest.approx(
                        cols["battery_power_w"].max() / 1e3, rel=1e-9
                    )
                else:
                    assert np.isnan(row.peak_battery_power_kw)
                n += 1
    assert n == len(report.trips) == 2 * 2 * 12


def test_store_of_the_earlier_format_refused_by_run_read_with_a_note(store, tmp_path):
    import shutil

    old = tmp_path / "v1"
    shutil.copytree(store, old)
    man = json.loads((old / "manifest.json").read_text())
    del man["format"]
    (old / "manifest.json").write_text(json.dumps(man))
    # format 1 rows had no peak columns: drop them from one part
    part = sorted(old.rglob("part-*.parquet"))[0]
    pd.read_parquet(part).drop(columns=["peak_traction_power_kw", "peak_battery_power_kw"]
                               ).to_parquet(part, index=False)  # fmt: skip
    with pytest.raises(ParameterError, match=r"^out: .*store format 1 .*another --out"):
        run(open_study(store.parent / "net.toml"), old)
    rep = network_report(old)
    assert any(n.startswith("peak power: the store has rows of format 1") for n in rep.notes)
    assert len(rep.trips) == len(network_report(store).trips)


def _two_services_one_block(folder, date=True):
    """The generated feed with L1's trips split between services WD and SCH (both running every
    day of 2025) in one block L1-all; returns the study file."""
    feed = write_feed(folder / "feed", lines=1, trips_per_direction=2, leg=LEG,
                      stop_spacing=SPACING, speed=SPEED, dwell=DWELL)  # fmt: skip
    trips = pd.read_csv(feed / "trips.txt", dtype=str)
    trips["block_id"] = "L1-all"
    trips.loc[trips.trip_id.str.endswith("T1"), "service_id"] = "SCH"
    trips.to_csv(feed / "trips.txt", index=False)
    cal = pd.read_csv(feed / "calendar.txt", dtype=str)
    pd.concat([cal, cal.assign(service_id="SCH")]).to_csv(feed / "calendar.txt", index=False)
    day = "service_date = 2025-03-04\n" if date else ""
    (folder / "s.toml").write_text(STUDY.replace('"electric-bus"', "").replace(
        '[feed]\npath = "feed"\n', f'[feed]\npath = "feed"\n{day}'))  # fmt: skip
    return folder / "s.toml"


def test_a_block_of_several_services_on_one_date_is_one_block(tmp_path):
    """Found by an audit: a block was split by service_id, so with a service date a vehicle
    running a weekday trip and a school-day trip of one block showed two short blocks, each
    feasible on a battery the whole block exceeds. With a service date a block is its block_id
    over the services of that day (their ids listed); without one, per service as before."""
    rep = network_report(run_to(_two_services_one_block(tmp_path / "a"), tmp_path / "a" / "o"))
    rows = rep.trips[rep.trips.condition == 0]
    assert sorted(rows.service_id.unique()) == ["SCH", "WD"] and len(rows) == 4
    b = rep.blocks[rep.blocks.condition == 0]
    assert len(b) == 1 and b.iloc[0].trips == 4 and b.iloc[0].service_id == "SCH WD"
    assert b.iloc[0].energy_kwh == pytest.approx(rows.energy_kwh.sum(), rel=1e-12)
    d = rep.days[rep.days.condition == 0]
    assert len(d) == 1 and d.iloc[0].service_date == "2025-03-04" and d.iloc[0].blocks == 1
    # a battery between one service's part and the whole block: not feasible now
    half = rows[rows.service_id == "WD"].battery_draw_kwh.sum()
    mid = (half + rows.battery_draw_kwh.sum()) / 2 * 3.6e6
    one = network_report(tmp_path / "a" / "o", battery=mid).battery
    assert one[one.condition == 0].feasible_blocks.iloc[0] == 0
    # without a date the services are other days: a block per service
    plain = network_report(run_to(_two_services_one_block(tmp_path / "b", date=False),
                                  tmp_path / "b" / "o"))  # fmt: skip
    assert len(plain.blocks[plain.blocks.condition == 0]) == 2
    assert sorted(plain.days.service_id.unique()) == ["SCH", "WD"]


def run_to(study_file, out):
    run(open_study(study_file), out)
    return out


def test_wall_energy_keeps_negative_trips_and_blanks_vehicles_without_a_plug():
    """Found by an audit: every wall energy <= 0 was dropped, so a downhill trip's -0.52 kWh
    vanished from the day's sum; now a vehicle charged from the wall keeps its sign, and a
    vehicle without a plug (fuel, hybrid: its rows hold 0 or its net battery change) is NaN."""
    veh = {v: load_vehicle(v) for v in ("bev-car", "hybrid-car", "petrol-car")}
    rows = pd.DataFrame({"vehicle": ["bev-car", "bev-car", "hybrid-car", "petrol-car"],
                         "condition": 0, "route_id": "R", "service_id": "S", "block_id": "B",
                         "trip_id": ["a", "b", "a", "a"], "departure_s": [0.0, 10.0, 0.0, 0.0],
                         "scheduled_running_time_s": 100.0, "status": "ok",
                         "distance_m": 1000.0, "tank_energy_kwh": [-0.4, 0.2, 0.3, 0.5],
                         "wall_energy_kwh": [-0.5168, 0.2478, -0.06, 0.0],
                         "fuel_l": [np.nan, np.nan, 0.1, 0.2],
                         "running_time_s": 100.0})  # fmt: skip
    t = trip_table(rows, vehicles=veh)
    np.testing.assert_array_equal(t.wall_energy_kwh.to_numpy()[:2], [-0.5168, 0.2478])
    assert t.wall_energy_kwh.iloc[2:].isna().all()
    from tractive.study.network import day_table

    d = day_table(t).set_index("vehicle")
    assert d.loc["bev-car", "wall_energy_kwh"] == pytest.approx(-0.269, abs=1e-12)


def test_a_partial_store_says_so(tmp_path):
    """Found by an audit: the report of a partly run store (max_chunks) gave no note; its
    blocks look shorter, so feasible. It now says how many simulations it holds."""
    f = _two_services_one_block(tmp_path)
    f.write_text(f.read_text().replace('dt = "0.5 s"', 'dt = "0.5 s"\nchunk_size = 2'))
    study = open_study(f)
    assert len(study.chunks) == 4 and study.simulations == 8  # a trip x 2 conditions each
    run(study, tmp_path / "o", max_chunks=1)
    rep = network_report(tmp_path / "o")
    assert "partial store: 2 of 8 trip simulations are in it" in " ".join(rep.notes)
    run(study, tmp_path / "o")  # the rest
    assert not any("partial" in x for x in network_report(tmp_path / "o").notes)


def test_route_energy_per_km_is_weighted_by_distance():
    """Found by an audit: the routes table gave only the mean of the trips' own kWh/km (a
    short turn weighs as a full trip), which disagrees with the days table's total over total
    distance; ``energy_kwh_per_km`` is now that total ratio, the mean beside it."""
    from tractive.study.network import route_table

    trips = pd.DataFrame({"route_id": "R", "vehicle": "v", "trip_id": ["full", "turn"],
                          "distance_km": [2.006, 0.5015], "energy_kwh": [-0.4518, 0.05175],
                          "running_time_s": 1.0, "delay_s": 0.0, "late": False})  # fmt: skip
    trips["energy_kwh_per_km"] = trips.energy_kwh / trips.distance_km
    r = route_table(trips).iloc[0]
    assert r.energy_kwh_per_km == pytest.approx((-0.4518 + 0.05175) / 2.5075, rel=1e-12)
    assert r.energy_kwh_per_km_mean == pytest.approx(trips.energy_kwh_per_km.mean(), rel=1e-12)
    assert r.energy_kwh_per_km_min <= r.energy_kwh_per_km <= r.energy_kwh_per_km_max
