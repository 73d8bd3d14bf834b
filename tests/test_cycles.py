"""Drive cycles: shipped EPA data, CSV loading and validation."""

import numpy as np
import pandas as pd
import pytest

import tractive as tv
from tractive.drive.cycles import CyclePhase, DriveCycle, cycle_names, cycle_preset, load_cycle
from tractive.errors import ParameterError, UnknownPresetError


@pytest.mark.parametrize(
    ("name", "n", "duration", "distance"),
    [("udds", 1370, 1369, 11990), ("hwfet", 766, 765, 16507), ("us06", 601, 600, 12888)],
)
def test_epa_cycles_match_their_published_summary(name, n, duration, distance):
    """Points, duration and distance as listed in the data's README (EPA cycle definitions)."""
    c = cycle_preset(name)
    assert c.time.size == n
    assert c.duration == duration
    assert c.distance == pytest.approx(distance, abs=1.0)


def test_names_and_errors(tmp_path):
    assert cycle_names() == ["hwfet", "udds", "us06", "wltc"]
    with pytest.raises(UnknownPresetError):
        load_cycle("wltp")
    p = tmp_path / "c.csv"
    pd.DataFrame({"time_s": [0, 1, 1], "speed_mps": [0, 1, 2]}).to_csv(p, index=False)
    with pytest.raises(ParameterError, match="time_s: times must be finite and increasing"):
        load_cycle(str(p))
    pd.DataFrame({"t": [0, 1]}).to_csv(p, index=False)
    with pytest.raises(ParameterError, match="time_s: missing column"):
        load_cycle(str(p))
    with pytest.raises(ParameterError, match="speed_mps"):
        DriveCycle(time=np.array([0.0, 1.0]), speed=np.array([0.0, -1.0]), grade=np.zeros(2))


# UN GTR No. 15 (WLTP), Annex 1: class 3b = Low3 (0-589 s), Medium3-2 (590-1022 s), High3-2
# (1023-1477 s), Extra High3 (1478-1800 s); durations 589, 433, 455, 323 s and distances 3.095,
# 4.756, 7.162, 8.254 km (23.266 km in 1800 s) as listed in the WLTC development report
# (GRPE-68-03, Tutuianu et al., 2013, Class 3 version 5.3) and /work/shared/data/cycles/README.md.
WLTC_PHASES = [
    ("low", 589, 3095),
    ("medium", 433, 4756),
    ("high", 455, 7162),
    ("extra-high", 323, 8254),
]


def test_wltc_class3b_has_the_published_phases():
    c = cycle_preset("wltc")
    assert c.time.size == 1801 and c.duration == 1800
    assert c.distance == pytest.approx(23266, abs=1.0)
    assert c.speed.max() * 3.6 == pytest.approx(131.3, abs=0.05)
    assert [p.name for p in c.phases] == [n for n, _, _ in WLTC_PHASES]
    for p, (_, duration, distance) in zip(c.phases, WLTC_PHASES, strict=True):
        m = (c.time >= p.start) & (c.time <= p.end)
        assert p.end - p.start == duration
        assert np.trapezoid(c.speed[m], c.time[m]) == pytest.approx(distance, abs=1.0)
    assert cycle_preset("udds").phases == (
        CyclePhase("transient", 0.0, 505.0),
        CyclePhase("stabilized", 505.0, 1369.0),
    )  # 40 CFR 1066.801(c)(1)(i): the first 505 s are the transient portion
    assert cycle_preset("hwfet").phases == ()


@pytest.mark.parametrize(("vehicle", "cycle", "dt"), [("car", "wltc", 1.0), ("car", "udds", 1.0),
                         ("electric-bus", "wltc", 1.0), ("car", "wltc", 0.3)])  # fmt: skip
def test_cycle_phase_table_adds_up_to_the_trip(vehicle, cycle, dt):
    trip = tv.follow_cycle(vehicle, cycle, dt=dt)
    df = trip.cycle_phase_table()
    assert df["phase"].tolist() == [p.name for p in trip.cycle.phases]
    s = trip.summary()
    for col, total in [
        ("time_s", s["running_time_s"]),
        ("distance_m", s["distance_m"]),
        ("traction_energy_kwh", s["traction_energy_kwh"]),
        ("motor_energy_kwh", s["motor_energy_kwh"]),
        ("auxiliary_energy_kwh", s["auxiliary_energy_kwh"]),
        ("regenerated_energy_kwh", s["regenerated_energy_kwh"]),
        ("tank_energy_kwh", s["tank_energy_kwh"]),
    ]:
        assert df[col].sum() == pytest.approx(total, rel=1e-9, abs=1e-12), col
    per_100km = df["tank_energy_kwh"] / (df["distance_m"] / 1e5)
    np.testing.assert_allclose(df["tank_energy_kwh_per_100km"], per_100km, rtol=1e-12)
    if dt == 1.0 and cycle == "wltc" and vehicle == "car":  # the car follows the trace
        np.testing.assert_allclose(df["time_s"], [d for _, d, _ in WLTC_PHASES])
        np.testing.assert_allclose(df["distance_m"], [x for _, _, x in WLTC_PHASES], atol=1.0)


@pytest.mark.parametrize("vehicle", ["hybrid-car", "series-hybrid-car", "bev-car"])
def test_cycle_phases_give_the_battery_energy_of_each_phase(vehicle):
    """Found by an audit: a hybrid's phase table gave each phase's fuel with no word that the
    battery gave a quarter of the low phase's energy and the medium phase put it back; each
    phase now carries the energy out of the battery terminals, which adds up to the ledger's
    and, for a battery car, is its tank energy; NaN without a battery."""
    trip = tv.follow_cycle(vehicle, "wltc", dt=1.0)
    df = trip.cycle_phase_table()
    assert df["battery_energy_kwh"].sum() == pytest.approx(
        trip.ledger.battery_energy / 3.6e6, rel=1e-9, abs=1e-12)  # fmt: skip
    if vehicle == "bev-car":
        np.testing.assert_allclose(df["battery_energy_kwh"], df["tank_energy_kwh"], rtol=1e-12)
    else:  # the battery gives in some phases and takes in others
        assert (df["battery_energy_kwh"] > 0).any() and (df["battery_energy_kwh"] < 0).any()
    assert tv.follow_cycle("car", "wltc").cycle_phase_table()["battery_energy_kwh"].isna().all()


def test_cycle_out_files_hold_both_phase_tables_and_the_label(tmp_path):
    """Found by an audit: ``tractive cycle --out`` wrote the driving phases (accelerate ...
    dwell) as ``cycle_phases.csv`` and the test's phases and the EPA label in no file. Now
    ``cycle_driving_phases.csv``, ``cycle_cycle_phases.csv`` and ``epa_label`` in the summary
    JSON, equal to what ``--json`` prints."""
    import json

    from tractive.cli.entry import main as cli

    def run(*args):
        with pytest.raises(SystemExit) as exc:
            cli(list(args))
        assert exc.value.code == 0

    run("cycle", "--vehicle", "petrol-car", "--cycle", "udds", "--out", str(tmp_path / "u"))
    trip = tv.follow_cycle("petrol-car", "udds", dt=1.0)
    test = pd.read_csv(tmp_path / "u" / "cycle_cycle_phases.csv")
    assert test["phase"].tolist() == ["transient", "stabilized"]
    np.testing.assert_allclose(test["tank_energy_kwh"], trip.cycle_phase_table()["tank_energy_kwh"])
    driving = pd.read_csv(tmp_path / "u" / "cycle_driving_phases.csv")
    assert set(driving["phase"]) <= {"accelerate", "cruise", "coast", "brake", "dwell"}
    summary = json.loads((tmp_path / "u" / "cycle_summary.json").read_text())
    from tractive.drive.report import trip_report

    assert summary["epa_label"] == pytest.approx(trip_report(trip)["epa_label"], rel=1e-12)
    run("cycle", "--vehicle", "petrol-car", "--cycle", "hwfet", "--out", str(tmp_path / "h"))
    assert not (tmp_path / "h" / "cycle_cycle_phases.csv").exists()  # HWFET has no phases
    assert "epa_label" in json.loads((tmp_path / "h" / "cycle_summary.json").read_text())


def test_no_cycle_phases():
    assert tv.follow_cycle("car", "hwfet").cycle_phase_table().empty
    assert tv.simulate("tram", "tram-line").cycle_phase_table().empty
    with pytest.raises(ParameterError, match="phases: phases must be contiguous"):
        DriveCycle(time=np.array([0.0, 1.0, 2.0]), speed=np.zeros(3), grade=np.zeros(3),
                   phases=(("a", 0.0, 1.0), ("b", 1.5, 2.0)))  # fmt: skip


def test_a_preset_name_is_read_from_a_file_of_that_name_once_there_is_one(tmp_path, monkeypatch):
    """load_spec remembers a name it resolved to a preset only while nothing of that name
    exists: a file created later is read (and a directory of that name is no file)."""
    monkeypatch.chdir(tmp_path)
    assert load_cycle("udds") is cycle_preset("udds")
    assert load_cycle("udds") is cycle_preset("udds")  # the remembered name
    trace = pd.DataFrame({"time_s": [0.0, 10.0], "speed_mps": [0.0, 5.0]})
    trace.to_csv(tmp_path / "udds", index=False)
    assert load_cycle("udds").duration == 10.0
    (tmp_path / "udds").unlink()
    (tmp_path / "udds").mkdir()
    assert load_cycle("udds") is cycle_preset("udds")


def test_the_cycle_follower_is_compiled_with_rounding_only_fastmath():
    """Only the flags whose effect is a rounding (reciprocal divisions, fused multiply-adds),
    none that changes NaN, inf or signed zeros (docs/architecture.md, "The kernel")."""
    from tractive.drive import cycle_kernel

    assert set(cycle_kernel.cycle_run.targetoptions["fastmath"]) == {"arcp", "contract"}


def test_a_trace_faster_than_540_kmh_is_refused():
    """A speed_mps column in km/h (500 = 1800 km/h) ran and only missed the trace."""
    import numpy as np

    from tractive.drive.cycles import DriveCycle
    from tractive.errors import ParameterError

    with pytest.raises(ParameterError, match=r"speed_mps\[1\]: must be <= 150 m/s"):
        DriveCycle(time=np.array([0.0, 1.0]), speed=np.array([0.0, 500.0]), grade=np.zeros(2))


def test_a_trace_followed_exactly_reports_no_deficit_or_shortfall():
    """Found by an audit of the page: the summary of a trace the car followed showed a largest
    speed deficit of 1.6e-15 km/h and 9.1e-11 m short of the cycle, roundings shown as values;
    they are 0 now (trips and batches alike), and a trace that is missed keeps its figures."""
    s = tv.follow_cycle("car", "wltc", dt=1.0).summary()
    assert s["max_speed_deficit_kmh"] == 0.0 and s["distance_short_m"] == 0.0
    row = tv.follow_cycle_many("car", "wltc", passengers=[2]).iloc[0]
    assert row["max_speed_deficit_kmh"] == 0.0 and row["distance_short_m"] == 0.0
    missed = tv.follow_cycle("urban-bus", "us06", dt=1.0).summary()
    assert missed["max_speed_deficit_kmh"] > 30 and missed["distance_short_m"] > 700


def test_a_cycle_too_long_for_its_records_is_refused_naming_dt():
    """Found by an audit: a 1e30 s trace gave numpy's "Maximum allowed dimension exceeded"
    (ValueError) and 1e12 s a MemoryError of 160 TiB, not a typed error; every shipped cycle at
    the smallest dt (0.1 ms) stays within the limit."""
    from tractive.drive.trip import MAX_CYCLE_STEPS

    for end in (1e30, 1e12):
        long = DriveCycle(np.array([0.0, end]), np.zeros(2), np.zeros(2), name="long")
        with pytest.raises(ParameterError, match=r"dt: cycle 'long' of .* steps; at most 2e\+07"):
            tv.follow_cycle("car", long, 1.0)
    for name in ("udds", "hwfet", "us06", "wltc"):
        assert load_cycle(name).duration / 1e-4 + 3 <= MAX_CYCLE_STEPS
