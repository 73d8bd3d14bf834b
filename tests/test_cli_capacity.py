"""Command line of issue 3: capacity, los, queue, modes (--json, units, exit code 2)."""

import json

import pytest
from typer.testing import CliRunner

from tractive.cli import app

runner = CliRunner()


def as_json(*args):
    res = runner.invoke(app, [*args, "--json"])
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


def test_capacity_spacing_seed_numbers(tmp_path):
    png = tmp_path / "f.png"
    d = as_json(
        "capacity",
        "spacing",
        "--reaction-time",
        "0.5s",
        "--emergency",
        "3m/s^2",
        "--failure",
        "5m/s^2",
        "--length",
        "3m",
        "--plot",
        str(png),
    )
    assert int(d["capacity_veh_per_h"]) == 2581 and round(d["critical_speed_kmh"], 2) == 24.15
    assert d["numeric_capacity_veh_per_h"] == pytest.approx(d["capacity_veh_per_h"], rel=1e-6)
    assert png.stat().st_size > 10_000
    brick = as_json("capacity", "spacing", "--failure", "inf")
    assert brick["failure_deceleration_mps2"] is None  # inf is not JSON: null


def test_capacity_greenshields_bike_rail_signal(tmp_path):
    g = as_json("capacity", "greenshields", "--free-speed", "90km/h", "--jam-density", "100/km")
    assert g["capacity_veh_per_h"] == pytest.approx(2250) and g["critical_speed_kmh"] == 45
    t = as_json(
        "capacity", "greenshields", "--wave-speed", "20 km/h", "--plot", str(tmp_path / "fd.png")
    )
    assert t["triangular_capacity_veh_per_h"] > 0
    b = as_json("capacity", "bike", "--width", "3.5m")
    assert round(b["capacity_bikes_per_h"]) == 5002
    r = as_json(
        "capacity",
        "rail",
        "--line-speed",
        "80km/h",
        "--dwell",
        "30 s",
        "--train-capacity",
        "1200",
        "--plot",
        str(tmp_path / "r.png"),
    )
    assert r["limited_by"] == "station" and r["capacity_pax_per_h"] > 0
    m = as_json("capacity", "rail", "--signalling", "moving-block")
    assert m["capacity_trains_per_h"] > r["capacity_trains_per_h"]
    # the moving block's own headway distance DH = v·TH (it printed the fixed block's DH and
    # block length beside the CBTC headway), and no block length
    assert "block_length_m" not in m
    assert m["headway_distance_m"] == pytest.approx(80 / 3.6 * m["line_headway_s"])
    f = as_json("capacity", "rail")
    assert f["headway_distance_m"] == pytest.approx(80 / 3.6 * f["line_headway_s"])
    s = as_json("capacity", "signal", "--saturation", "1800/h", "--green", "30s", "--cycle", "90s")
    assert s["capacity_veh_per_h"] == pytest.approx(600)
    assert {row["capacity_veh_per_h"] for row in s["seed_reference"]} >= {250, 450, 570, 830, 780}


def test_los_and_queue():
    assert as_json("los", "--density", "15/km")["los"] == "C"
    assert as_json("los", "--speed", "12km/h", "--free-speed", "50km/h")["urban_los"] == "F"
    assert len(as_json("los")["table"]) == 6
    q = as_json(
        "queue",
        "--flow",
        "600/h",
        "--red",
        "30s",
        "--buffer",
        "60m",
        "--vehicle-length",
        "6m",
        "--target",
        "0.001",
        "--monte-carlo",
        "50000",
        "--seed",
        "3",
    )
    assert q["buffer_vehicles"] == 10 and q["required_buffer_vehicles"] == 13
    mc = q["monte_carlo"]
    assert mc["lower"] <= q["overflow_probability"] <= mc["upper"]


def test_modes(tmp_path):
    d = as_json("modes", "--plot", str(tmp_path / "m.png"))
    assert len(d["modes"]) >= 6 and (tmp_path / "m.png").exists()
    assert "Theoretical line capacity" in runner.invoke(app, ["modes"]).stdout


@pytest.mark.parametrize(
    ("args", "text"),
    [
        (("queue", "--flow", "-600/h"), "flow"),
        (("queue", "--buffer", "4 m", "--vehicle-length", "6 m"), "buffer_length"),
        (("queue", "--target", "1.5"), "target_probability"),
        (("capacity", "spacing", "--emergency", "0 m/s^2"), "emergency_deceleration"),
        (("capacity", "spacing", "--failure", "2 m/s^2"), "line_speed"),
        (("capacity", "rail", "--aspects", "2"), "aspects"),
        # an option of the other signalling was ignored without a word
        (("capacity", "rail", "--signalling", "moving-block", "--aspects", "4"), "--aspects"),
        (
            ("capacity", "rail", "--signalling", "moving-block", "--sighting-margin", "100"),
            "--sighting-margin",
        ),
        (("capacity", "rail", "--system-delay", "3 s"), "fixed-block"),
        (("capacity", "rail", "--margin", "30 m"), "margin: --margin"),  # named as given
        # an unknown signalling is named as such (not as an option of another signalling)
        (("capacity", "rail", "--signalling", "magic", "--aspects", "4"), "signalling: must be"),
        (("capacity", "signal", "--green", "100 s", "--cycle", "90 s"), "effective_green"),
        (("capacity", "greenshields", "--jam-density", "0/km"), "jam_density"),
        (("los", "--density", "-3/km"), "density"),
        (("los", "--speed", "10 km/h"), "free_speed"),
    ],
)
def test_bad_input_exit_2(args, text):
    res = runner.invoke(app, list(args))
    assert res.exit_code == 2, res.output
    assert res.stderr.startswith("error: ") and text in res.stderr
    assert res.stderr.count("\n") == 1


def test_arrivals_command(tmp_path):
    d = as_json("arrivals", "--flow", "360/h", "--durations", "10s,60s", "--plot", str(tmp_path))
    assert d["mean_headway_s"] == pytest.approx(10.0)
    p60 = [row["probability"] for row in d["pmf"] if row["duration_s"] == 60.0]
    assert sum(p60) == pytest.approx(1.0, abs=1e-3)
    assert all(
        (tmp_path / f).stat().st_size > 5000 for f in ("headway_pdf.png", "arrivals_pmf.png")
    )
    res = runner.invoke(app, ["arrivals", "--flow", "0/h"])
    assert res.exit_code == 2 and "arrival_rate" in res.stderr and "veh/h" in res.stderr


def test_spacing_capacity_at_a_line_speed_below_the_search_floor():
    """Found by a fuzz: --line-speed 1e-6km/h was an internal error (the bounded search's
    floor, 1 mm/s, above the line speed); the capacity is then the flow at the line speed."""
    from tractive.traffic.capacity import numeric_capacity

    res = CliRunner().invoke(app, ["capacity", "spacing", "--line-speed", "1e-6km/h", "--json"])
    assert res.exit_code == 0, res.output
    cap = numeric_capacity(lambda v: v / (1.0 + v), 1e-4)
    assert cap.critical_speed == 1e-4 and cap.capacity == 1e-4 / (1.0 + 1e-4)
