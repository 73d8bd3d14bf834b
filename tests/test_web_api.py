"""The JSON API (tractive.web) with FastAPI's test client: every endpoint gives the numbers of
the Python API for the same input, downloads hold every sample, and the docs are served
offline. Bad requests, work limits, jobs and the real server: tests/test_web_errors.py and
tests/test_web_jobs.py."""

from __future__ import annotations

import io
import json

import numpy as np
import pandas as pd
import pytest
from fastapi.testclient import TestClient

import tractive as tv
from tractive.io.jsonable import jsonable
from tractive.traffic import arrivals, capacity, flow, los, modes, rail
from tractive.web import create_app
from tractive.web.inputs import round_significant

API = "/api/v1"


@pytest.fixture(scope="module")
def client():
    with TestClient(create_app(spare=False)) as c:  # no job runs here: no spare process
        yield c


def post(client, path, body=None, status=200):
    r = client.post(API + path, json=body or {})
    assert r.status_code == status, r.text
    return r.json()


def test_health_presets_and_vehicle(client):
    assert client.get(f"{API}/health").json()["status"] == "ok"
    every = client.get(f"{API}/presets").json()
    assert set(every) == {"vehicles", "routes", "cycles", "chains", "scenarios"}
    names = [v["name"] for v in every["vehicles"]]
    assert names == tv.preset_names()
    bus = next(v for v in every["vehicles"] if v["name"] == "electric-bus")
    assert bus["total_mass_kg"] == pytest.approx(tv.preset("electric-bus").total_mass)
    scen = client.get(f"{API}/presets/scenarios").json()["scenarios"]
    assert "car-platoon" in [s["name"] for s in scen]
    assert client.get(f"{API}/presets/nonsense").status_code == 404
    tram = client.get(f"{API}/presets/vehicles/tram").json()
    assert tram["total_mass_kg"] == pytest.approx(tv.preset("tram").total_mass)
    assert client.get(f"{API}/presets/vehicles/tramm").status_code == 404
    # the vehicle's keys are an inline vehicle: the same trip as the preset
    a = post(client, "/trip", {"vehicle": tram["vehicle"], "route": "tram-line", "points": 0})
    b = post(client, "/trip", {"vehicle": "tram", "route": "tram-line", "points": 0})
    assert a["summary"]["running_time_s"] == b["summary"]["running_time_s"]
    assert a["summary"]["tank_energy_kwh"] == pytest.approx(b["summary"]["tank_energy_kwh"])


def _same_summary(api: dict, lib: dict) -> None:
    for key in ("running_time_s", "distance_m", "tank_energy_kwh", "traction_energy_kwh",
                "regenerated_energy_kwh", "balance_residual_j", "max_speed_kmh"):  # fmt: skip
        assert api[key] == pytest.approx(lib[key], rel=1e-12, abs=1e-12), key
    assert api["status"] == lib["status"]


def test_trip_equals_simulate(client):
    body = {"vehicle": "urban-bus", "route": "demo-urban", "dt": "200 ms", "passengers": 30,
            "coast_distance": "300 m", "head_wind": 10, "points": 500}  # fmt: skip
    data = post(client, "/trip", body)
    veh = tv.preset("urban-bus").with_passengers(30)
    trip = tv.simulate(veh, "demo-urban", dt=0.2, coast_distance=300.0, head_wind=10 / 3.6)
    _same_summary(data["summary"], trip.summary())
    assert data["status"] == "ok" and data["status_message"] is None
    assert data["ledger"]["balance_residual_j"] == pytest.approx(
        trip.ledger.balance_residual, abs=1e-9
    )
    phases = pd.DataFrame(data["phases"])
    np.testing.assert_allclose(phases["time_s"], trip.phase_table()["time_s"], rtol=1e-12)
    s = data["series"]
    df = trip.to_pandas()
    assert s["samples"] == len(df) and s["points"] <= 501
    cols = s["columns"]
    first, last = jsonable(df["time_s"].iloc[[0, -1]].to_numpy())  # JSON's 13 digits
    assert cols["time_s"][0] == first and cols["time_s"][-1] == last
    k = s["stride"]
    np.testing.assert_allclose(
        cols["speed_kmh"][:-1], df["speed_kmh"].to_numpy()[::k][: len(cols["speed_kmh"]) - 1]
    )
    assert set(cols["phase"]) <= {"accelerate", "cruise", "coast", "brake", "dwell"}


def test_demo_equals_the_demo_trip(client):
    data = client.get(f"{API}/demo?points=0").json()
    _same_summary(data["summary"], tv.simulate("electric-bus", "demo-urban", dt=0.1).summary())
    assert data["series"] is None
    assert len(client.get(f"{API}/demo?points=10").json()["series"]["columns"]["time_s"]) <= 11
    bev = post(client, "/cycle", {"vehicle": "bev-car", "points": 10})  # a battery: SOC too
    assert bev["series"]["columns"]["state_of_charge"][0] == bev["summary"]["soc_initial"]


def test_demo_series_phases_and_ledger_are_the_trips(client):
    """The series holds exactly the plotted columns of ``Trip.columns`` at every stride-th
    sample (to JSON's 13 significant digits, exactly: ``round_significant``), the phases are
    the phase table's rows and the ledger the ledger's terms (written as JSON writes them)."""
    from tractive.web.limits import SERIES_COLUMNS

    data = client.get(f"{API}/demo?points=700").json()
    trip = tv.simulate("electric-bus", "demo-urban", dt=0.1)
    full = trip.columns()
    s = data["series"]
    n, k = s["samples"], s["stride"]
    idx = np.unique(np.append(np.arange(0, n, k), n - 1))
    assert n == len(full["time_s"]) and s["points"] == len(idx) <= 701
    extra = ["state_of_charge"] if "state_of_charge" in full else []
    assert list(s["columns"]) == [*SERIES_COLUMNS, *extra]
    for name, values in s["columns"].items():
        expect = full[name][idx]
        if expect.dtype.kind == "f":
            np.testing.assert_array_equal(
                np.array(values, dtype=float), round_significant(expect), err_msg=name
            )
        else:
            assert values == expect.tolist(), name
    assert data["phases"] == jsonable(trip.phase_table().to_dict(orient="records"))
    assert data["ledger"] == jsonable(trip.ledger.columns())


def test_cycle_equals_follow_cycle(client):
    data = post(client, "/cycle", {"vehicle": "car", "cycle": "wltc", "points": 100,
                                   "columns": ["time_s", "speed_mps"]})  # fmt: skip
    trip = tv.follow_cycle("car", "wltc", dt=1.0)
    _same_summary(data["summary"], trip.summary())
    lib = trip.cycle_phase_table()
    assert [p["phase"] for p in data["cycle_phases"]] == list(lib["phase"])
    np.testing.assert_allclose([p["tank_energy_kwh"] for p in data["cycle_phases"]],
                               lib["tank_energy_kwh"], rtol=1e-12)  # fmt: skip
    assert set(data["series"]["columns"]) == {"time_s", "speed_mps"}
    # hybrids: the charge-balanced run, as the command line
    hyb = post(client, "/cycle", {"vehicle": "hybrid-car", "cycle": "udds", "points": 0})
    from tractive.drive.batch import follow_cycle_balanced

    ref = follow_cycle_balanced("hybrid-car", "udds", dt=1.0)
    _same_summary(hyb["summary"], ref.summary())
    assert "epa_label" in hyb


def test_trace_missed_is_said_in_the_body(client):
    weak = tv.preset("car").to_toml()
    import tomllib

    veh = {**tomllib.loads(weak), "max_power": "20 kW", "name": "weak-car"}
    data = post(client, "/cycle", {"vehicle": veh, "cycle": "us06", "points": 0})
    assert data["status"] == "trace-missed" == data["summary"]["status"]
    assert "missed" in data["status_message"]
    assert data["summary"]["trace_missed_samples"] > 0


def test_vmax_and_forces(client):
    v = post(client, "/vmax", {"vehicle": "tram", "grade": "5 %"})
    veh = tv.preset("tram")
    assert v["equilibrium_speed_mps"] == pytest.approx(tv.equilibrium_speed(veh, 0.05), rel=1e-12)
    assert v["max_grade_percent"] == pytest.approx(100 * tv.max_grade(veh), rel=1e-12)
    f = post(client, "/forces", {"vehicle": "urban-bus", "grades": [0, "5 %", 0.1 * 100]})
    fd = tv.force_diagram(tv.preset("urban-bus"), [0.0, 0.05, 0.10])
    np.testing.assert_allclose([e["equilibrium_speed_mps"] for e in f["equilibria"]],
                               fd.equilibria["equilibrium_speed_mps"], rtol=1e-12)  # fmt: skip
    assert [c["grade_percent"] for c in f["curves"]] == pytest.approx([0, 5, 10])
    first = fd.table[fd.table["grade_fraction"] == 0.05]
    np.testing.assert_allclose(f["curves"][1]["traction_force_n"], first["traction_force_n"])


def test_capacity_endpoints_equal_the_library(client):
    sp = post(client, "/capacity/spacing", {"reaction_time": 0.5, "emergency_deceleration": 3,
                                            "failure_deceleration": "5 m/s^2",
                                            "vehicle_length": "3 m"})  # fmt: skip
    ref = capacity.min_spacing_capacity(0.5, 3.0, 5.0, 3.0)
    assert sp["capacity_veh_per_h"] == pytest.approx(ref.capacity_per_hour, rel=1e-12)
    assert sp["critical_speed_kmh"] == pytest.approx(24.15, abs=0.01)  # seed Fig. 2.15
    wall = post(client, "/capacity/spacing", {"failure_deceleration": "brick-wall",
                                              "line_speed": 50})  # fmt: skip
    assert wall["brick_wall"] is True and wall["failure_deceleration_mps2"] is None  # inf: null
    g = post(client, "/capacity/greenshields", {"free_speed": 90, "jam_density": 100,
                                                "wave_speed": "20 km/h"})  # fmt: skip
    assert g["capacity_veh_per_h"] == pytest.approx(2250.0)
    tri = flow.triangular_capacity(25.0, 0.1, 20 / 3.6)
    assert g["triangular_capacity_veh_per_h"] == pytest.approx(tri.capacity_per_hour)
    b = post(client, "/capacity/bike", {"width": "2.5 m"})
    ref_b = flow.bike_lane_capacity(width=2.5, free_speed=12 * 0.44704)
    assert b["capacity_bikes_per_h"] == pytest.approx(ref_b.capacity_per_hour, rel=1e-9)
    r = post(client, "/capacity/rail", {"signalling": "moving-block", "dwell_time": "30 s",
                                        "train_capacity": 1200})  # fmt: skip
    rc = rail.rail_line_capacity(
        80 / 3.6, 1.4, 120.0, signalling="moving-block", dwell_time=30.0,
        train_capacity=1200,
    )  # fmt: skip
    assert r["capacity_trains_per_h"] == pytest.approx(rc.trains_per_hour, rel=1e-12)
    assert r["limited_by"] == rc.limited_by
    s = post(client, "/capacity/signal", {"saturation_flow": 1800, "effective_green": 30,
                                          "cycle_length": 90, "lanes": 2})  # fmt: skip
    assert s["capacity_veh_per_h"] == pytest.approx(1200.0)


def test_los_queue_arrivals_modes(client):
    d = post(client, "/los", {"density": "15/km"})
    assert d["los"] == los.los_from_density(0.015)
    u = post(client, "/los", {"speed": 30, "free_speed": 50})
    assert u["urban_los"] == los.los_from_speed_ratio(30 / 3.6, 50 / 3.6)
    assert len(post(client, "/los")["table"]) == len(los.los_table())
    q = post(client, "/queue", {"flow": 600, "red_time": 30, "target_probability": 0.001,
                                "monte_carlo": 20_000, "seed": 7})  # fmt: skip
    assert q["overflow_probability"] == pytest.approx(
        arrivals.overflow_probability(600 / 3600, 30.0, 10), rel=1e-12
    )
    from tractive.traffic.monte_carlo import overflow_monte_carlo

    mc = overflow_monte_carlo(600 / 3600, 30.0, 10, cycles=20_000, seed=7)
    assert q["monte_carlo"]["probability"] == mc.probability
    a = post(client, "/arrivals", {"arrival_rate": "0.1/s", "durations": [10, "1 min"],
                                   "max_count": 5})  # fmt: skip
    assert len(a["pmf"]) == 12
    p = next(r for r in a["pmf"] if r["n"] == 3 and r["duration_s"] == 60.0)
    assert p["probability"] == pytest.approx(float(arrivals.poisson_pmf(3, 0.1, 60.0)))
    m = client.get(f"{API}/modes").json()["modes"]
    ref = modes.compare_modes()
    np.testing.assert_allclose([r["capacity_veh_per_h"] for r in m], ref["capacity_veh_per_h"])


def test_downloads_hold_every_sample(client):
    body = {"vehicle": "tram", "route": "tram-line"}
    trip = tv.simulate("tram", "tram-line", dt=0.1)
    df = trip.to_pandas()
    r = client.post(f"{API}/trip/download?format=csv", json=body)
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/csv")
    got = pd.read_csv(io.StringIO(r.text))
    assert list(got.columns) == list(df.columns) and len(got) == len(df)
    np.testing.assert_allclose(got["speed_mps"], df["speed_mps"], rtol=1e-12)
    r = client.post(f"{API}/trip/download?format=parquet", json=body)
    pq = pd.read_parquet(io.BytesIO(r.content))
    np.testing.assert_array_equal(pq["position_m"], df["position_m"])
    r = client.post(f"{API}/cycle/download?format=json", json={"cycle": "hwfet"})
    data = json.loads(r.content)
    assert len(data["columns"]["time_s"]) == len(tv.follow_cycle("car", "hwfet").to_pandas())
    assert data["summary"]["route"] == "hwfet"
    assert client.post(f"{API}/trip/download?format=xls", json=body).status_code == 422


def test_openapi_and_offline_docs(client):
    spec = client.get(f"{API}/openapi.json").json()
    paths = set(spec["paths"])
    wanted = "/trip /cycle /demo /forces /vmax /capacity/spacing /los /queue /arrivals /modes"
    wanted += " /jobs/microsim /jobs/{job_id} /presets"
    for p in wanted.split():
        assert API + p in paths, p
    trip = spec["components"]["schemas"]["TripIn"]["properties"]
    assert "[s]" in trip["dt"]["description"] and trip["points"]["maximum"] == 20_000
    html = client.get("/docs").text
    assert "cdn." not in html and f"{API}/openapi.json" in html
    js = next(part.split('"')[1] for part in html.split("src=")[1:] if "swagger" in part)
    assert client.get(js).status_code == 200  # the Swagger UI bundle is served from here


def test_internal_error_has_no_traceback(monkeypatch):
    from tractive.traffic import report

    def broken(*args, **kwargs):
        raise RuntimeError("secret detail of a bug")

    monkeypatch.setattr(report, "bike_report", broken)
    with TestClient(create_app(), raise_server_exceptions=False) as c:
        r = c.post(f"{API}/capacity/bike", json={})
    assert r.status_code == 500
    assert r.json() == {"detail": "internal error: RuntimeError (see the server's log)"}


def test_accel_equals_the_python_api_and_the_cli_json(client, capsys):
    from tractive.cli import main
    from tractive.drive.accel import acceleration_run

    got = post(client, "/accel", {"vehicle": "car", "to_speed": "100 km/h"})
    run = acceleration_run("car", 100 / 3.6)
    assert got["time_s"] == jsonable(run.time) and got["distance_m"] == jsonable(run.distance)
    assert [b["limit"] for b in got["bands"]] == list(run.bands["limit"])
    assert [b["time_s"] for b in got["bands"]] == jsonable(list(run.bands["time_s"]))
    with pytest.raises(SystemExit):
        main(["accel", "--vehicle", "car", "--to", "100km/h", "--json"])
    assert json.loads(capsys.readouterr().out) == got  # one builder (drive.report.accel_report)
    slow = post(client, "/accel", {"vehicle": "urban-bus", "to_speed": 30, "grade": 4,
                                   "band": "10 km/h", "dt": "0.1 s"})  # fmt: skip
    ref = acceleration_run("urban-bus", 30 / 3.6, grade=0.04, band=10 / 3.6, dt=0.1)
    assert slow["time_s"] == jsonable(ref.time) and len(slow["bands"]) == 3
    # the magazines' one-foot rollout, as the CLI's --rollout 1ft
    timed = post(client, "/accel", {"vehicle": "car", "to_speed": "60 mph", "rollout": "1 ft"})
    ref = acceleration_run("car", 60 * 0.44704, rollout=0.3048)
    assert timed["time_s"] == jsonable(ref.time) and timed["rollout_m"] == pytest.approx(0.3048)
    with pytest.raises(SystemExit):
        main(["accel", "--vehicle", "car", "--to", "60mph", "--rollout", "1ft", "--json"])
    assert json.loads(capsys.readouterr().out) == timed


def test_an_inline_cycle_equals_the_same_cycle_from_python(client):
    t = np.arange(0.0, 121.0)
    v_kmh = np.clip(60 * np.sin(np.pi * t / 120), 0, None)
    body = {"vehicle": "car", "points": 0, "cycle": {"name": "hill", "time": t.tolist(),
            "speed": v_kmh.tolist(), "grade": [2.0] * t.size}}  # fmt: skip
    got = post(client, "/cycle", body)
    cyc = tv.DriveCycle(time=t, speed=v_kmh / 3.6, grade=np.full(t.size, 0.02), name="hill")
    want = tv.follow_cycle(tv.preset("car"), cyc, dt=1.0).summary()
    for key in ("distance_m", "traction_energy_kwh", "tank_energy_kwh", "max_speed_kmh"):
        assert got["summary"][key] == pytest.approx(want[key], rel=1e-12), key
    # units of the arrays: minutes and m/s give the same cycle
    same = {**body["cycle"], "time": (t / 60).tolist(), "time_unit": "min",
            "speed": (v_kmh / 3.6).tolist(), "speed_unit": "m/s"}  # fmt: skip
    again = post(client, "/cycle", {**body, "cycle": same})
    assert again["summary"]["distance_m"] == pytest.approx(want["distance_m"], rel=1e-12)
    csv = client.post(f"{API}/cycle/download?format=csv", json=body)
    assert len(pd.read_csv(io.StringIO(csv.text))) == len(tv.follow_cycle(
        tv.preset("car"), cyc, dt=1.0).to_pandas())  # fmt: skip


def test_warnings_of_a_request_are_answered_with_it(client):
    """Plausibility warnings (the issue's 85 W meant as 85 kW) and rounded inputs were printed
    by the command line but lost by the API (HTTP 200 with the absurd trip and no word). Every
    answer with one carries ``warnings``, each time the mistake is made (not once per server),
    and an answer without one has no such key."""
    car = {"name": "my-car", "empty_mass": "1.3 t", "max_power": "85 W", "line_speed": "130 km/h"}
    body = {"vehicle": car, "route": "demo-urban", "points": 0}
    for _ in range(2):
        got = post(client, "/vmax", {"vehicle": car})
        assert any("W/kg" in w and "max_power" in w for w in got["warnings"]), got.get("warnings")
    trip = post(client, "/trip", body)
    assert any("W/kg" in w for w in trip["warnings"])
    assert "warnings" not in post(client, "/vmax", {"vehicle": "car"})
    # a scenario's warning stays with its job
    spec = {"name": "w", "simulation": {"duration": "1 s", "dt": "0.3 s"},
            "line": {"length": "1 km"}, "classes": [{"vehicle": "car"}],
            "demand": {"kind": "platoon", "vehicles": 2}}  # fmt: skip
    r = client.post(f"{API}/jobs/microsim", json={"scenario": spec})
    assert r.status_code == 202, r.text
    line = "duration: 1 s is not a whole number of steps of dt = 0.3 s; 3 steps (0.9 s) simulated"
    assert r.json()["warnings"] == [line]
    assert r.json()["estimate"]["warnings"] == [line]


def test_an_error_answer_keeps_the_warnings_before_it(client):
    """Found by an audit: a 422 dropped the request's warnings, though the warning (85 W
    meant as 85 kW) is what explains the error (the car cannot reach 100 km/h)."""
    car = {"name": "my-car", "empty_mass": "1.3 t", "max_power": "85 W", "line_speed": "130 km/h"}
    r = client.post(f"{API}/accel", json={"vehicle": car, "to_speed": "100 km/h"})
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"] == ["body", "to_speed"]
    assert any("W/kg" in w and "max_power" in w for w in r.json()["warnings"])
    r = client.post(f"{API}/accel", json={"vehicle": "car", "to_speed": "400 km/h"})
    assert r.status_code == 422 and "warnings" not in r.json()


@pytest.mark.parametrize(
    ("method", "path", "query", "hint"),
    [("post", "/capacity/spacing", "curv=50", "did you mean 'curve'?"),
     ("post", "/trip/download", "fmt=parquet", "did you mean 'format'?"),
     ("get", "/demo", "points=3&pionts=2", "did you mean 'points'?"),
     ("get", "/health", "verbose=1", "this endpoint takes none"),
     ("get", "/presets", "kind=vehicles", "this endpoint takes none")],
)  # fmt: skip
def test_an_unknown_query_parameter_is_refused(client, method, path, query, hint):
    """Found by an audit: a misspelt query parameter was ignored with HTTP 200 (``?curv=50``
    answered without the curve, ``?fmt=parquet`` with a CSV). It is now 422 naming it."""
    extra = {"json": {}} if method == "post" else {}
    r = getattr(client, method)(f"{API}{path}?{query}", **extra)
    assert r.status_code == 422, r.text
    name = query.split("&")[-1].split("=")[0]
    detail = r.json()["detail"][0]
    assert detail["loc"] == ["query", name] and detail["type"] == "extra_forbidden"
    assert f"unknown query parameter {name!r}; {hint}" == detail["msg"]
    ok = client.post(f"{API}/capacity/spacing?curve=5", json={})
    assert ok.status_code == 200 and len(ok.json()["curve"]["speed_kmh"]) == 5


@pytest.mark.parametrize(
    ("path", "body", "field"),
    [
        ("/forces", {"grades": "0,,5"}, "grades"),
        ("/forces", {"grades": [0, "", 5]}, "grades"),
        ("/arrivals", {"durations": "10,30,"}, "durations"),
    ],
)
def test_an_empty_list_item_is_refused_as_on_the_command_line(client, path, body, field):
    """Found by an audit: the API dropped the empty item and computed for two values."""
    r = client.post(f"{API}{path}", json=body)
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"][-1] == field
    assert "is empty" in r.text
