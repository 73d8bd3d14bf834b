"""Bad requests to the JSON API: HTTP 422 naming the field (``loc``) with the library's one-line
message (field, range, unit); work over an endpoint's limit refused with a message naming the
limit; a slow request does not hold up another one."""

from __future__ import annotations

import threading
import time

import pytest
from fastapi.testclient import TestClient

from tractive.web import create_app
from tractive.web import limits as L

API = "/api/v1"
CAR = {"name": "car", "vehicle": "car", "law": "driver"}


def scenario(**changes):
    data = {
        "line": {"length": "2 km", "speed_limit": "50 km/h"},
        "classes": [dict(CAR)],
        "demand": {"kind": "max", "vehicles": 20},
        "simulation": {"duration": "2 min", "dt": "0.5 s"},
    }
    for key, value in changes.items():
        data[key] = value
    return {"scenario": data}


@pytest.fixture(scope="module")
def client():
    with TestClient(create_app(spare=False)) as c:  # no job runs here: no spare process
        yield c


# (path, body, the field the error must name, text the message must contain)
BAD = [
    ("/trip", {"dt": -1}, "dt", "[0.0001, 10] s"),
    ("/trip", {"dt": "fast"}, "dt", "cannot read"),
    ("/trip", {"dt": "1 m"}, "dt", "wrong dimension"),
    ("/trip", {"dt": "-5 ms"}, "dt", "ms"),  # quoted in the unit given
    ("/trip", {"vehicle": "tramm"}, "vehicle", "unknown preset"),
    ("/trip", {"route": "nowhere"}, "route", "unknown preset"),
    ("/trip", {"passengers": -1}, "passengers", "[0, 100,000]"),
    ("/trip", {"coast_distance": "5 s"}, "coast_distance", "wrong dimension"),
    ("/trip", {"scheme": "rk4"}, "scheme", ""),
    (
        "/trip",
        {"vehicle": {"name": "x", "empty_mass": "1 t", "max_power": "-5 kW"}},
        "max_power",
        "kW",
    ),
    ("/trip", {"vehicle": {"name": "x", "empty_mas": "1 t"}}, "empty_mas", "empty_mass"),
    (
        "/trip",
        {"route": {"stops": [{"position": "1 km", "dwell": "-3 s"}]}},
        "dwell",
        "[0, 86400] s",
    ),
    ("/trip", {"columns": ["speed"]}, "columns", "unknown column"),
    ("/trip", {"points": -1}, "points", "[0, 20,000]"),
    ("/trip", {"head_wind": "fast"}, "head_wind", "cannot read"),
    ("/trip", {"dtt": 0.1}, "dtt", ""),
    ("/trip", {"vehicle": 5}, "vehicle", ""),
    ("/cycle", {"cycle": "nedc"}, "cycle", "unknown preset"),
    ("/cycle", {"dt": 20}, "dt", "[0.0001, 10] s"),
    ("/vmax", {"grade": "20 deg"}, "grade", "angle"),
    ("/forces", {"grades": ""}, "grades", "at least one"),
    ("/forces", {"grades": "0,abc"}, "grades", "cannot read"),
    ("/capacity/spacing", {"reaction_time": "-1 s"}, "reaction_time", "s"),
    (
        "/capacity/spacing",
        {"emergency_deceleration": "3 m/s"},
        "emergency_deceleration",
        "wrong dimension",
    ),
    ("/capacity/spacing", {"vehicle_length": 0}, "vehicle_length", "m"),
    ("/capacity/greenshields", {"free_speed": -90}, "free_speed", "km/h"),
    ("/capacity/greenshields", {"jam_density": "100 km"}, "jam_density", "wrong dimension"),
    ("/capacity/bike", {"width": "-3 m"}, "width", "m"),
    ("/capacity/rail", {"aspects": 11}, "aspects", "[3, 10]"),
    ("/capacity/rail", {"line_speed": "-80 km/h"}, "line_speed", "km/h"),
    ("/capacity/rail", {"signalling": "magic"}, "signalling", ""),
    ("/capacity/rail", {"train_capacity": -5}, "train_capacity", "[0, 100,000]"),
    # an option of the other signalling (was ignored: HTTP 200 with the default's answer)
    ("/capacity/rail", {"system_delay": "5 s"}, "system_delay", "fixed-block signalling"),
    ("/capacity/rail", {"safety_margin": "0 m"}, "safety_margin", "fixed-block signalling"),
    (
        "/capacity/rail",
        {"signalling": "moving-block", "aspects": 4},
        "aspects",
        "moving-block signalling",
    ),
    (
        "/capacity/rail",
        {"signalling": "moving-block", "sighting_margin": "100 m"},
        "sighting_margin",
        "moving-block signalling",
    ),
    ("/capacity/signal", {"lanes": 0}, "lanes", "[1, 20]"),
    # a bool is not a count (was read as 1 lane, 0 passengers: HTTP 200)
    ("/capacity/signal", {"lanes": True}, "lanes", "whole number"),
    ("/trip", {"passengers": False}, "passengers", "whole number"),
    ("/trip", {"vehicle": {"name": "x", "empty_mass": True}}, "empty_mass", "got True"),
    ("/los", {"density": "-5/km"}, "density", "km"),
    ("/los", {"speed": 30}, "free_speed", "both"),
    ("/queue", {"flow": "-600 veh/h"}, "flow", "veh/h"),
    ("/queue", {"target_probability": 2}, "target_probability", "(0, 1)"),
    ("/queue", {"red_time": "abc"}, "red_time", "cannot read"),
    ("/arrivals", {"arrival_rate": 0}, "arrival_rate", ">= 1e-06 veh/h"),
    ("/arrivals", {"durations": "10 s,-5 s"}, "durations[1]", ">= 0 s (got -5 s)"),
    ("/arrivals", {"durations": [10, "10 s"]}, "durations", "each interval once"),
    ("/arrivals", {"arrival_rate": "1/s", "durations": [1, 1e7]}, "durations[1]", "<= 1e+06"),
    ("/arrivals", {"max_count": -1}, "max_count", "[0, 10,000]"),
    # an acceleration run
    ("/accel", {"to_speed": "0 km/h"}, "to_speed", "km/h"),
    ("/accel", {"from_speed": "120 km/h"}, "from_speed", "below to_speed"),
    ("/accel", {"to_speed": "5 kg"}, "to_speed", "km/h"),
    ("/accel", {"vehicle": "rocket"}, "vehicle", "unknown preset"),
    ("/accel", {"vehicle": "car", "to_speed": "400 km/h"}, "to_speed", "cannot reach"),
    ("/accel", {"dt": "2 s"}, "dt", "[0.001, 1] s"),
    # an inline cycle
    ("/cycle", {"cycle": {"time": [0], "speed": [0]}}, "time", "at least 2 samples"),
    ("/cycle", {"cycle": {"time": [0, 1, 1], "speed": [0, 5, 9]}}, "time", "sample 2"),
    ("/cycle", {"cycle": {"time": [0, 1, 2], "speed": [0, -5, 9]}}, "speed", ">= 0 km/h"),
    ("/cycle", {"cycle": {"time": [0, 1, 2], "speed": [0, 5]}}, "speed", "one value per time"),
    (
        "/cycle",
        {"cycle": {"time": [0, 1], "speed": [0, 5], "speed_unit": "kg"}},
        "speed_unit",
        "m/s",
    ),
    ("/cycle", {"cycle": {"time": [0, 1], "speed": [0, 5], "grade": [0, 90]}}, "grade", "%"),
    ("/cycle", {"cycle": {"time": [0, 1], "speed": [0, "fast"]}}, "speed", ""),
    ("/cycle", {"cycle": {"time": [0, 1], "speed": [0, 5], "sped": 1}}, "sped", ""),
    ("/jobs/microsim", {"scenario": "nowhere"}, "scenario", "unknown preset"),
    ("/jobs/microsim", scenario(line={"route": "/etc/hosts"}), "route", "built-in route"),
    (
        "/jobs/microsim",
        scenario(classes=[{**CAR, "vehicle": "../my.toml"}]),
        "vehicle",
        "built-in vehicle",
    ),
    ("/jobs/microsim", scenario(simulation={"duraton": "1 s"}), "duraton", "duration"),
    ("/jobs/microsim", scenario(demand={"kind": "max", "vehicles": -3}), "vehicles", ""),
]


@pytest.mark.parametrize(("path", "body", "field", "text"), BAD)
def test_bad_request_is_422_naming_the_field(client, path, body, field, text):
    r = client.post(API + path, json=body)
    assert r.status_code == 422, r.text
    detail = r.json()["detail"][0]  # pydantic may list one error per type of a union
    assert field in [str(x) for x in detail["loc"]], detail
    if detail["type"] in ("parameter_error", "unknown_preset", "work_limit"):
        assert field in detail["msg"] and "\n" not in detail["msg"]
    assert text in detail["msg"], detail["msg"]
    assert "Traceback" not in r.text


def test_at_least_30_bad_requests():
    assert len(BAD) >= 30


def test_a_body_that_is_not_json(client):
    r = client.post(
        f"{API}/trip", content=b"{not json", headers={"content-type": "application/json"}
    )
    assert r.status_code == 422


@pytest.mark.parametrize(
    ("path", "body"),
    [("/vmax", '{"vehicle": "urban-bus", "cap": NaN}'), ("/vmax", "NaN"),
     ("/queue", '{"flow": Infinity}'), ("/forces", '{"vehicle": -Infinity}')],
)  # fmt: skip
def test_nan_or_infinity_in_a_body_is_422_not_500(client, path, body):
    """Found by a fuzz: Python's JSON reader takes NaN and Infinity; the 422 answer echoed the
    input, and writing that answer failed (HTTP 500 "Out of range float values"). Now 422 with
    the input as text."""
    r = client.post(f"{API}{path}", content=body, headers={"content-type": "application/json"})
    assert r.status_code == 422, r.text
    assert r.json()["detail"]


@pytest.mark.parametrize(
    ("path", "body", "field"),
    [("/capacity/greenshields", {"free_speed": 1e308}, "free_speed"),
     ("/capacity/bike", {"width": 1e308}, "width"),
     ("/capacity/spacing", {"reaction_time": 1e308}, "reaction_time"),
     ("/capacity/spacing", {"emergency_deceleration": 1e308}, "emergency_deceleration")],
)  # fmt: skip
def test_overflowing_capacity_inputs_are_refused(client, path, body, field):
    """Found by the fuzz: 1e308 gave HTTP 200 with a null capacity (an overflow) or a 500
    (a division by zero); the inputs now have upper bounds (tractive._checks, flow)."""
    r = client.post(f"{API}{path}", json=body)
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"][-1] == field


LIMITS = [
    ("/trip", {"dt": "0.0001 s"}, "dt", "time steps"),
    ("/cycle", {"cycle": "udds", "dt": "1 ms"}, "dt", "time steps"),
    (
        "/cycle",
        {"cycle": {"time": list(range(L.MAX_CYCLE_SAMPLES + 1)), "speed": [0] * 2}},
        "time",
        "samples",
    ),
    ("/cycle", {"cycle": {"time": [0, 100_000], "speed": [0, 0]}, "dt": "0.1 s"}, "dt", "steps"),
    ("/accel", {"dt": "0.001 s"}, "dt", "time steps"),
    (
        "/arrivals",
        {"max_count": 10_000, "durations": list(range(1, 21))},
        "max_count",
        "probabilities",
    ),
    ("/queue", {"monte_carlo": L.MAX_MONTE_CARLO + 1}, "monte_carlo", "red periods"),
    ("/forces", {"grades": list(range(21))}, "grades", "at most 20"),
    (
        "/jobs/microsim",
        scenario(
            demand={"kind": "max", "vehicles": 100_000},
            simulation={"duration": "10 h", "dt": "0.5 s"},
        ),
        "scenario",
        "vehicle-updates",
    ),
]


@pytest.mark.parametrize(("path", "body", "field", "text"), LIMITS)
def test_work_over_the_limit_is_refused(client, path, body, field, text):
    r = client.post(API + path, json=body)
    assert r.status_code == 422, r.text
    (detail,) = r.json()["detail"]
    assert detail["type"] == "work_limit" and field in detail["loc"]
    assert text in detail["msg"] and "limit" in detail["msg"]


def test_limits_are_listed_and_in_the_schema(client):
    lim = client.get(f"{API}/limits").json()
    assert lim["max_trip_steps"] == L.MAX_TRIP_STEPS and lim["max_sim_updates"] == 1e9
    spec = client.get(f"{API}/openapi.json").json()
    text = spec["paths"][f"{API}/jobs/microsim"]["post"]["description"]
    assert "1e9 vehicle-updates" in text
    assert "500,000 time steps" in spec["paths"][f"{API}/trip"]["post"]["description"]


def test_a_slow_request_does_not_hold_up_a_fast_one(client):
    """Two users: while a Monte Carlo check of 2,000,000 red periods runs (about a second),
    another user's request is answered (the endpoints run in FastAPI's thread pool)."""
    done: dict[str, float] = {}

    def slow():
        r = client.post(f"{API}/queue", json={"monte_carlo": L.MAX_MONTE_CARLO, "seed": 1})
        assert r.status_code == 200
        done["slow"] = time.perf_counter()

    t0 = time.perf_counter()
    worker = threading.Thread(target=slow)
    worker.start()
    time.sleep(0.05)
    for _ in range(3):
        assert client.post(f"{API}/capacity/bike", json={}).status_code == 200
    done["fast"] = time.perf_counter()
    worker.join()
    assert done["fast"] < done["slow"], (done["fast"] - t0, done["slow"] - t0)


@pytest.mark.parametrize(
    ("change", "field"),
    [(("lights", 0, "red", None), "lights[0].red"),
     (("detectors", "points", 0, None), "points[0]"),
     (("lights", 0, "red", "1e-9 s"), "lights[0].red")],
)  # fmt: skip
def test_layout_of_a_scenario_with_null_or_tiny_lights_is_422(client, change, field):
    """Found by a fuzz: a null light field or detector point in an inline scenario was a 500
    (TypeError), and lights of 1e-9 s red and green held a worker while it built 1.8e12
    phases; null is now refused, and red and green below dt (the lights are looked at once a
    step), with the number of phases a work limit."""
    import tomllib
    from importlib import resources

    text = resources.files("tractive") / "data" / "scenarios" / "signalised-street.toml"
    sc = tomllib.loads(text.read_text())
    *path, last, value = change
    node = sc
    for key in path:
        node = node[key]
    node[last] = value
    r = client.post(f"{API}/microsim/layout", json={"scenario": sc})
    assert r.status_code == 422, r.text
    assert field in r.json()["detail"][0]["msg"]


@pytest.mark.parametrize(
    "body",
    ['{"columns": {"a": [1, "x", null, true]}}', '{"columns": {"a": [NaN, Infinity]}}',
     '{"columns": {"a": [true, false]}}'],
)  # fmt: skip
def test_export_of_a_mixed_or_non_finite_column_is_422(client, body):
    """Found by a fuzz: a column of mixed types was a 500 (ArrowInvalid) with Parquet, and NaN
    or Infinity went into the CSV as text. A column is now of numbers or of text (null
    allowed); a column of each still exports."""
    head = {"content-type": "application/json"}
    r = client.post(f"{API}/export/trip?format=parquet", content=body, headers=head)
    assert r.status_code == 422, r.text
    ok = client.post(f"{API}/export/trip?format=parquet",
                     json={"columns": {"a": [1, 2.5, None], "b": ["x", None, "y"]}})  # fmt: skip
    assert ok.status_code == 200
