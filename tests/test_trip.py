"""Trip-level behaviour of :func:`tractive.simulate` and :func:`tractive.follow_cycle` (§2.3-2.4).

References: the route's own geometry (stops, dwell times, limits, elevation), the drive cycle's
trapezoidal distance, the energy balance of §2.4.2, and separate single runs for the batches.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import tractive as T
from tractive import kernel as K
from tractive.errors import RoundedInputWarning
from tractive.physics.energy import J_PER_KWH

G = 9.80665


@pytest.fixture(scope="module")
def demo() -> T.Trip:
    """The demo trip: electric bus on demo-urban, dt = 0.1 s."""
    return T.simulate("electric-bus", "demo-urban", 0.1)


@pytest.fixture(scope="module")
def demo_route() -> T.Route:
    return T.route_preset("demo-urban")


# ---- summary and phase totals ----------------------------------------------------------------
SUMMARY_KEYS = {
    "vehicle", "route", "status", "running_time_s", "distance_m", "mean_speed_kmh",
    "max_speed_kmh", "motor_energy_kwh", "traction_energy_kwh", "rolling_energy_kwh",
    "air_energy_kwh", "friction_energy_kwh", "brake_energy_kwh", "electric_brake_energy_kwh",
    "regenerated_energy_kwh", "kinetic_energy_kwh", "potential_energy_kwh",
    "auxiliary_energy_kwh", "balance_residual_j", "relative_balance_residual",
    "tank_energy_kwh", "primary_energy_kwh", "tank_energy_kwh_per_km", "max_stop_error_m",
    "distance_short_m", "transmission_efficiency", "tank_to_wheel", "well_to_wheel",
}  # fmt: skip


def test_demo_summary_is_consistent_with_its_definitions(demo: T.Trip, demo_route: T.Route) -> None:
    """Reference: seed §2.3.3 definitions — v̄ = Stot/Ttot; Stot = route length; the summary's
    kWh figures are the ledger's J divided by 3.6e6; the largest speed is the largest recorded."""
    s = demo.summary()
    assert SUMMARY_KEYS <= set(s)
    assert s["status"] == "ok"
    assert s["route"] == "demo-urban" and s["vehicle"] == demo.vehicle.name
    assert "cycle" not in s  # a route trip names no cycle; a cycle trip names both keys:
    c = T.follow_cycle("car", "hwfet").summary()
    assert c["cycle"] == c["route"] == "hwfet"
    assert s["distance_m"] == pytest.approx(demo_route.length, abs=0.1)
    assert s["mean_speed_kmh"] == pytest.approx(3.6 * s["distance_m"] / s["running_time_s"])
    assert demo.mean_speed == pytest.approx(demo.distance / demo.running_time, rel=1e-15)
    assert s["running_time_s"] == pytest.approx(demo.records[-1, K.R_T], rel=1e-15)
    assert s["max_speed_kmh"] == pytest.approx(3.6 * demo.records[:, K.R_V].max(), rel=1e-15)
    lg = demo.ledger
    assert s["traction_energy_kwh"] == pytest.approx(lg.traction_energy / J_PER_KWH)
    assert s["friction_energy_kwh"] == pytest.approx(
        s["rolling_energy_kwh"] + s["air_energy_kwh"], rel=1e-12
    )
    # motor energy WM = WT/ηT with a constant ηT
    assert lg.motor_energy == pytest.approx(
        lg.traction_energy / demo.vehicle.transmission_efficiency, rel=1e-12
    )
    assert lg.regenerated_energy == pytest.approx(
        demo.vehicle.regeneration_efficiency * lg.electric_brake_energy, rel=1e-12
    )
    assert lg.auxiliary_energy == pytest.approx(
        demo.vehicle.auxiliary_power * demo.running_time, rel=1e-12
    )
    assert s["relative_balance_residual"] < 1e-12


def test_phase_totals_sum_to_trip_totals(demo: T.Trip) -> None:
    """Reference: the trip totals. Seed §2.3.3: Ttot = ta + tm + tc + tb + td and
    Stot = sa + sm + sc + sb; the per-phase energies (§2.4.3) add up to the ledger."""
    ph = demo.phase_table()
    assert list(ph["phase"]) == ["accelerate", "cruise", "coast", "brake", "dwell"]
    lg = demo.ledger
    assert ph["time_s"].sum() == pytest.approx(demo.running_time, rel=1e-12)
    assert ph["distance_m"].sum() == pytest.approx(demo.distance, rel=1e-12)
    kwh = lambda x: x / J_PER_KWH  # noqa: E731
    assert ph["traction_energy_kwh"].sum() == pytest.approx(kwh(lg.traction_energy), rel=1e-12)
    assert ph["motor_energy_kwh"].sum() == pytest.approx(kwh(lg.motor_energy), rel=1e-12)
    assert ph["friction_energy_kwh"].sum() == pytest.approx(kwh(lg.friction_energy), rel=1e-12)
    # the braking work at the wheel, friction and electric (the summary's brake_energy_kwh is
    # the friction brakes' alone: one name had both meanings)
    assert ph["braking_energy_kwh"].sum() == pytest.approx(
        kwh(lg.brake_energy + lg.electric_brake_energy), rel=1e-12
    )
    assert "brake_energy_kwh" not in ph
    s = demo.summary()
    assert sum(s[f"{p}_braking_energy_kwh"] for p in ph["phase"]) == pytest.approx(
        kwh(lg.brake_energy + lg.electric_brake_energy), rel=1e-12
    )
    assert s["brake_energy_kwh"] == pytest.approx(kwh(lg.brake_energy), rel=1e-12)
    assert ph["auxiliary_energy_kwh"].sum() == pytest.approx(kwh(lg.auxiliary_energy), rel=1e-12)
    # the vehicle does not move while dwelling; dwell time = sum of the route's dwell times
    dwell = ph.set_index("phase").loc["dwell"]
    assert dwell["distance_m"] == 0.0
    _, dwells = T.route_preset("demo-urban").trip_stops
    assert dwell["time_s"] == pytest.approx(dwells.sum(), rel=1e-12)
    assert ph.set_index("phase").loc["brake", "traction_energy_kwh"] >= 0.0


@pytest.mark.parametrize("route", ["demo-urban", "regional-line", "tram-line"])
def test_route_steps_slowing_under_the_brakes_are_braking(route: str) -> None:
    """Reference: the seed's driving phases (§2.3.3): braking is the phase in which the brakes
    act and the vehicle slows; maintaining holds dv/dt = 0 with FT = FR + Fgrav (a negative FT,
    the brakes, on a downhill). Found by a review: the jerk-limited release of the brakes before
    a higher limit was labelled cruise (regional-line: 0.95 kWh of braking work in its cruise
    row, now 0), and the jerk-limited end of the traction before a brake curve was labelled
    brake (tram-line: 17 steps at dt 0.1 s, 14 of them speeding up under traction)."""
    vehicle = {"demo-urban": "electric-bus", "regional-line": "regional-train",
               "tram-line": "tram"}[route]  # fmt: skip
    df = T.simulate(vehicle, route, dt=0.5).to_pandas()
    braking = df["brake_force_n"] + df["electric_brake_force_n"] > 0.0
    slowing = df["speed_mps"].diff() < 0.0
    assert (df["phase"][braking & slowing] == "brake").all()
    assert (braking & slowing).any()
    # and a braking step has a brake force: the end of the traction ramp before it is not
    in_brake = df["phase"] == "brake"
    assert (braking | (df["speed_mps"] == 0.0))[in_brake].all()


def test_kinetic_energy_is_zero_at_the_end_and_balance_closes(demo: T.Trip) -> None:
    """Reference: seed §2.4.3 — start and end at rest, so ΔWK = 0 and
    WT = WP + WR + WB (+ electric braking) (§2.4.2)."""
    lg = demo.ledger
    assert demo.records[-1, K.R_V] == 0.0
    assert lg.kinetic_energy == 0.0
    assert lg.traction_energy == pytest.approx(
        lg.potential_energy + lg.friction_energy + lg.brake_energy + lg.electric_brake_energy,
        rel=1e-12,
    )
    df = demo.to_pandas()
    assert df["kinetic_energy_j"].iloc[-1] == 0.0
    assert df["traction_energy_j"].iloc[-1] == pytest.approx(lg.traction_energy, rel=1e-12)
    assert df["potential_energy_j"].iloc[-1] == pytest.approx(lg.potential_energy, rel=1e-9)


@pytest.mark.parametrize("dt", [0.2, 0.1, 0.05, 0.02])
def test_potential_energy_matches_route_elevation(dt: float, demo_route: T.Route) -> None:
    """Reference: WP = Mtot·g·h(Stot), h from Route.elevation_at (seed §2.4.1), to rounding at
    any dt: a step that crosses a grade change holds the effective gravity force Mtot·g·Δh/ds.
    (Before issue 8 the start segment's grade was held over such a step, and this test only
    bounded the error by Mtot·g·Σ|Δ sin α|·vmax·dt.)"""
    trip = T.simulate("electric-bus", demo_route, dt)
    h_end = float(demo_route.elevation_at(trip.distance))
    mg = trip.vehicle.total_mass * G
    assert trip.ledger.potential_energy == pytest.approx(mg * h_end, rel=1e-9)
    assert trip.state[K.S_H] == pytest.approx(h_end, rel=1e-9)


# ---- stops, dwell, limits, jerk --------------------------------------------------------------
def _nearest_stop(pos: np.ndarray, stops: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    d = np.abs(pos[:, None] - stops[None, :])
    i = np.argmin(d, axis=1)
    return i, d[np.arange(pos.size), i]


def test_dwell_rows_are_at_stop_positions_within_10cm(demo: T.Trip, demo_route: T.Route) -> None:
    """Reference: the route's stop positions. Every row in phase "dwell" lies within 0.1 m of a
    stop (dt = 0.1 s), every stop with a dwell time is dwelt at, and the trip ends at rest at the
    terminus."""
    df = demo.to_pandas()
    dwell = df[df["phase"] == "dwell"]
    _, dist = _nearest_stop(dwell["position_m"].to_numpy(), demo_route.stop_positions)
    assert dist.max() <= 0.1
    assert demo.stop_error <= 0.1
    idx, _ = _nearest_stop(dwell["position_m"].to_numpy(), demo_route.stop_positions)
    with_dwell = set(np.nonzero(demo_route.dwell_times > 0)[0])
    assert with_dwell <= set(idx)
    assert df["position_m"].iloc[-1] == pytest.approx(demo_route.length, abs=0.1)
    assert df["speed_mps"].iloc[-1] == 0.0
    # at rest (v = 0) only at stops
    rest = df[df["speed_mps"] == 0.0]
    _, dist_rest = _nearest_stop(rest["position_m"].to_numpy(), demo_route.stop_positions)
    assert dist_rest.max() <= 0.1


def test_dwell_time_per_stop_equals_route_dwell(demo: T.Trip, demo_route: T.Route) -> None:
    """Reference: the route's dwell time of each stop (default 20 s, University 30 s)."""
    df = demo.to_pandas()
    step = np.diff(df["time_s"].to_numpy(), prepend=0.0)
    is_dwell = (df["phase"] == "dwell").to_numpy()
    idx, _ = _nearest_stop(df["position_m"].to_numpy()[is_dwell], demo_route.stop_positions)
    per_stop = np.bincount(idx, weights=step[is_dwell], minlength=demo_route.stop_positions.size)
    np.testing.assert_allclose(per_stop, demo_route.dwell_times, rtol=1e-9, atol=1e-9)


def test_speed_never_exceeds_the_limit(demo: T.Trip, demo_route: T.Route) -> None:
    """Reference: min(VL, route limit at the position) from Route.speed_limit_at. A row's speed
    is reached at the end of the step, under the limit of the segment where the step started."""
    df = demo.to_pandas()
    assert (df["speed_mps"] - df["speed_limit_mps"]).max() <= 1e-9
    start = np.r_[0.0, df["position_m"].to_numpy()[:-1]]
    limit = np.minimum(demo_route.speed_limit_at(start), demo.vehicle.line_speed)
    np.testing.assert_array_equal(df["speed_limit_mps"].to_numpy()[1:], limit[1:])
    assert demo.max_speed <= demo_route.speed_limits.max() + 1e-9


def _jerk_exceptions(df: pd.DataFrame, veh: T.Vehicle) -> dict[str, np.ndarray]:
    """Masks of the steps where the jerk limit may be exceeded, by reason."""
    v = df["speed_mps"].to_numpy()
    a = df["acceleration_mps2"].to_numpy()
    vlim = df["speed_limit_mps"].to_numpy()
    grade = df["grade"].to_numpy()
    prev = lambda x: np.r_[x[0], x[:-1]]  # noqa: E731
    at_limit = np.abs(v - vlim) <= 1e-9
    return {
        # the stopping jerk: the step that ends at rest, and the first step at rest
        "stop or departure": (v == 0.0) | (prev(v) == 0.0),
        # the last step before the target speed is cut to land on it; the next step is a = 0
        "reaching the target speed": at_limit | prev(at_limit),
        # the gravity force changes stepwise at a grade change (the traction cannot follow when
        # it is at its power limit): in the step that crosses it (effective gravity, recorded
        # with the old grade) and the step after it
        "grade change": (grade != prev(grade)) | (grade != np.r_[grade[1:], grade[-1]]),
        # more than 1.25x the service deceleration needed: no jerk limit (kernel docstring (b))
        "hard braking": (a < -1.25 * veh.service_deceleration)
        | (prev(a) < -1.25 * veh.service_deceleration),
    }


def test_jerk_within_comfort_limit_except_documented_steps(demo: T.Trip) -> None:
    """Reference: the comfort jerk JC of the vehicle, applied to the finite difference of the
    recorded acceleration, Δa/Δt (computed here, not the kernel's jerk column).

    Allowed exceptions (documented in kernel.route_run): the step ending at rest and the step
    after it (a jumps from about −dec to 0: 12 m/s³ at dt = 0.1 s), the last step before the
    target speed (acceleration cut to land on it, up to 3.8 m/s³ on demo-urban) and the step
    after it, and steps whose grade differs from the step before (up to 2.7 m/s³ on the 6 %
    climb, where the bus is at its power limit)."""
    df = demo.to_pandas()
    jc = demo.vehicle.comfort_jerk
    a = df["acceleration_mps2"].to_numpy()
    jerk = np.r_[0.0, np.diff(a) / np.diff(df["time_s"].to_numpy())]
    exc = _jerk_exceptions(df, demo.vehicle)
    allowed = np.logical_or.reduce(list(exc.values()))
    bad = (np.abs(jerk) > jc * (1 + 1e-9)) & ~allowed
    assert not bad.any(), df.loc[bad, ["time_s", "position_m", "speed_mps", "phase"]]
    # the exceptions really occur (the test would be vacuous otherwise) and are bounded
    over = np.abs(jerk) > jc * (1 + 1e-9)
    assert (over & exc["stop or departure"]).any()
    assert np.abs(jerk[~exc["stop or departure"]]).max() < 5.0 * jc


def test_jerk_column_is_finite_difference_of_acceleration(demo: T.Trip) -> None:
    """Reference: Δa/Δt of the recorded acceleration column (the definition j = da/dt of seed
    Tab. 2.2)."""
    df = demo.to_pandas()
    fd = np.diff(df["acceleration_mps2"].to_numpy()) / np.diff(df["time_s"].to_numpy())
    np.testing.assert_allclose(df["jerk_mps3"].to_numpy()[1:], fd, rtol=1e-9, atol=1e-9)


def test_speed_limit_holds_when_braking_starts_while_accelerating() -> None:
    """Reference: the route's speed limit (10 m/s). A light car on an 84 m hop starts braking
    for the stop while still accelerating toward the limit; the speed reaches 10.040 m/s."""
    veh = T.Vehicle(
        name="light", empty_mass=800.0, max_power=8400.0, rolling_coefficient=0.0078125,
        drag_coefficient=0.25, frontal_area=2.0, line_speed=10.0, comfort_acceleration=1.5,
        service_deceleration=1.5, emergency_deceleration=3.0, comfort_jerk=3.0,
    )  # fmt: skip
    trip = T.simulate(veh, T.Route.simple(84.0, speed_limit=10.0), 0.1)
    df = trip.to_pandas()
    assert (df["speed_mps"] - df["speed_limit_mps"]).max() <= 1e-9


def test_speed_limit_holds_while_coasting_downhill() -> None:
    """Reference: the route's speed limit (20 km/h). Coasting zone before the end stop on −3.1 %
    (where gravity would push the vehicle over the limit, so the driver holds the limit with the
    brakes instead of coasting) followed by +2 % (where it coasts): the speed never exceeds
    the limit (before the fix it did by up to 0.022 m/s in 584 rows, dt = 0.05 s)."""
    veh = T.Vehicle(
        name="light", empty_mass=800.0, max_power=4000.0, rolling_coefficient=0.0078125,
        drag_coefficient=0.5, frontal_area=2.0, line_speed=10.0,
    )  # fmt: skip
    for grades in ([-0.03125], [-0.03125, 0.02]):
        rt = T.Route(
            length=500.0,
            grade_positions=np.array([0.0, 350.0][: len(grades)]),
            grades=np.array(grades),
            limit_positions=np.zeros(1),
            speed_limits=np.array([20 / 3.6]),
            stop_positions=np.array([0.0, 500.0]),
            dwell_times=np.zeros(2),
        )
        trip = T.simulate(veh, rt, 0.05, coast_distance=250.0)
        df = trip.to_pandas()
        assert (df["speed_mps"] - df["speed_limit_mps"]).max() <= 1e-9
        coasting = df[df["phase"] == "coast"]
        if len(grades) == 2:
            assert len(coasting) > 0 and coasting["position_m"].min() >= 350.0 - 1.0


# ---- drive cycles ----------------------------------------------------------------------------
def _car() -> T.Vehicle:
    if "car" in T.preset_names():
        return T.preset("car")
    return T.Vehicle(
        name="car", empty_mass=1300.0, passengers=2, max_power=85e3, max_tractive_force=6.5e3,
        transmission_efficiency=0.92, rolling_coefficient=0.011, drag_coefficient=0.3,
        frontal_area=2.2, line_speed=130 / 3.6, energy_carrier="petrol",
    )  # fmt: skip


@pytest.mark.parametrize("dt", [1.0, 0.5])
def test_follow_cycle_distance_matches_trapezoidal_cycle_distance(dt: float) -> None:
    """Reference: DriveCycle.distance, the trapezoidal integral of the UDDS trace. A vehicle
    that follows every sample with the mean-speed update drives exactly that distance."""
    cyc = T.cycle_preset("udds")
    trip = T.follow_cycle(_car(), cyc, dt)
    assert trip.infeasible_samples == 0
    assert trip.distance == pytest.approx(cyc.distance, rel=5e-3)
    assert trip.running_time == pytest.approx(cyc.duration)
    assert trip.ledger.relative_residual <= 1e-9
    df = trip.to_pandas()
    assert df["feasible"].all()
    # the trace is followed: end-of-step speeds equal the trace at those times
    np.testing.assert_allclose(
        df["speed_mps"], np.interp(df["time_s"], cyc.time - cyc.time[0], cyc.speed), atol=0.01
    )
    s = trip.summary()
    assert s["trace_missed_samples"] == 0 and "max_stop_error_m" not in s


def test_weak_vehicle_cannot_follow_the_cycle() -> None:
    """Reference: UDDS's steepest accelerations (1.48 m/s²) need far more than 10 kW for a car;
    the infeasible steps are flagged and counted, and the car falls behind the trace."""
    cyc = T.cycle_preset("udds")
    weak = _car().replace(max_power=10e3)
    trip = T.follow_cycle(weak, cyc)
    assert trip.infeasible_samples > 0
    assert trip.infeasible_samples == int((~trip.to_pandas()["feasible"]).sum())
    assert trip.distance < cyc.distance
    assert trip.ledger.relative_residual <= 1e-9


# ---- batches ---------------------------------------------------------------------------------
def test_simulate_many_matches_separate_simulate_calls() -> None:
    """Reference: three separate :func:`simulate` calls (with records), against one
    :func:`simulate_many` run (parallel, no records, steady cruise taken in one step)."""
    names = ["electric-bus", "tram"] + (["car"] if "car" in T.preset_names() else [])
    batch = T.simulate_many(names, "demo-urban", 0.1)
    for i, name in enumerate(names):
        trip = T.simulate(name, "demo-urban", 0.1)
        row = batch.iloc[i]
        assert row["vehicle"] == trip.vehicle.name
        assert row["status"] == trip.status
        assert row["running_time_s"] == pytest.approx(trip.running_time, rel=1e-9)
        assert row["distance_m"] == pytest.approx(trip.distance, rel=1e-9)
        assert row["traction_energy_kwh"] == pytest.approx(
            trip.ledger.traction_energy / J_PER_KWH, rel=1e-9
        )
        assert row["brake_energy_kwh"] == pytest.approx(
            trip.ledger.brake_energy / J_PER_KWH, rel=1e-9, abs=1e-12
        )
        assert row["tank_energy_kwh"] == pytest.approx(trip.tank_energy / J_PER_KWH, rel=1e-9)


def test_simulate_many_variations_match_separate_simulate_calls() -> None:
    """Reference: :func:`simulate` of each varied vehicle (Vehicle.replace)."""
    masses = [12e3, 13.5e3, 15e3]
    batch = T.simulate_many("electric-bus", "demo-urban", 0.1, empty_mass=masses)
    base = T.preset("electric-bus")
    for i, m in enumerate(masses):
        trip = T.simulate(base.replace(empty_mass=m), "demo-urban", 0.1)
        assert batch["empty_mass"].iloc[i] == m
        assert batch["running_time_s"].iloc[i] == pytest.approx(trip.running_time, rel=1e-9)
        assert batch["traction_energy_kwh"].iloc[i] == pytest.approx(
            trip.ledger.traction_energy / J_PER_KWH, rel=1e-9
        )
    assert batch["traction_energy_kwh"].is_monotonic_increasing


def test_follow_cycle_many_matches_separate_follow_cycle_calls() -> None:
    """Reference: separate :func:`follow_cycle` calls."""
    weak = _car().replace(name="weak car", max_power=10e3)
    vehicles = [_car(), T.preset("electric-bus"), weak]
    batch = T.follow_cycle_many(vehicles, "udds", 1.0)
    for i, veh in enumerate(vehicles):
        trip = T.follow_cycle(veh, "udds", 1.0)
        row = batch.iloc[i]
        assert row["running_time_s"] == pytest.approx(trip.running_time, rel=1e-9)
        assert row["distance_m"] == pytest.approx(trip.distance, rel=1e-9)
        assert row["traction_energy_kwh"] == pytest.approx(
            trip.ledger.traction_energy / J_PER_KWH, rel=1e-9
        )
        assert row["infeasible_samples"] == trip.infeasible_samples
    assert batch["infeasible_samples"].iloc[2] > 0


# ---- output ----------------------------------------------------------------------------------
UNIT_SUFFIXES = ("_s", "_m", "_mps", "_kmh", "_mps2", "_mps3", "_n", "_w", "_j")
DIMENSIONLESS = {"phase", "grade", "transmission_efficiency", "feasible"}


def test_to_pandas_columns_carry_unit_suffixes(demo: T.Trip) -> None:
    """Reference: the naming rule (SI columns with unit suffixes; the few dimensionless columns
    listed explicitly)."""
    df = demo.to_pandas()
    assert len(df) == demo.records.shape[0]
    for col in df.columns:
        assert col in DIMENSIONLESS or col.endswith(UNIT_SUFFIXES), col
    assert {"time_s", "position_m", "speed_mps", "acceleration_mps2", "traction_force_n"} <= set(
        df.columns
    )
    np.testing.assert_allclose(df["speed_kmh"], 3.6 * df["speed_mps"])
    assert np.all(np.diff(df["time_s"]) > 0)
    assert np.all(np.diff(df["position_m"]) >= 0)


def test_trip_write_files_read_back(demo: T.Trip, tmp_path: Path) -> None:
    """Reference: the in-memory time series and summary, compared with what the files hold."""
    paths = [Path(p) for p in demo.write(str(tmp_path), stem="demo")]
    assert all(p.exists() for p in paths)
    df = demo.to_pandas()
    csv = pd.read_csv(tmp_path / "demo.csv")
    parquet = pd.read_parquet(tmp_path / "demo.parquet")
    assert list(csv.columns) == list(df.columns) == list(parquet.columns)
    assert len(csv) == len(df) == len(parquet)
    for col in ("time_s", "position_m", "speed_mps", "traction_energy_j"):
        np.testing.assert_allclose(csv[col], df[col], rtol=1e-12)
        np.testing.assert_array_equal(parquet[col], df[col])
    assert list(parquet["phase"].astype(str)) == list(df["phase"].astype(str))
    summary = json.loads((tmp_path / "demo_summary.json").read_text(encoding="utf-8"))
    assert summary["running_time_s"] == pytest.approx(demo.running_time)
    phases = pd.read_csv(tmp_path / "demo_driving_phases.csv")
    assert phases["time_s"].sum() == pytest.approx(demo.running_time)


# ---- errors ----------------------------------------------------------------------------------
def test_unclimbable_grade_raises_infeasible_error() -> None:
    """Reference: forces.max_grade — 45 % is above what the bus can start on (its 50 kN limit
    is less than Mtot·g·(r0·cos α + sin α))."""
    veh = T.preset("electric-bus")
    assert T.max_grade(veh) < 0.45
    rt = T.Route.simple(1000.0, grade=0.45)
    with pytest.raises(T.InfeasibleError, match="grade"):
        T.simulate(veh, rt)
    trip = T.simulate(veh, rt, raise_on_stall=False)
    assert trip.status == "stalled"
    assert trip.distance == 0.0


@pytest.mark.parametrize("dt", [0.0, -0.1, float("nan")])
def test_nonpositive_dt_raises_parameter_error(dt: float) -> None:
    """Reference: the documented range of dt, [1e-4, 10] s."""
    with pytest.raises(T.ParameterError, match="dt"):
        T.simulate("electric-bus", "demo-urban", dt)
    with pytest.raises(T.ParameterError, match="dt"):
        T.follow_cycle("electric-bus", "udds", dt)
    with pytest.raises(T.ParameterError, match="dt"):
        T.simulate_many(["electric-bus"], "demo-urban", dt)


# ---- honest statuses (issue 8 item 4) ------------------------------------------------------
def _weak_climber() -> tuple[T.Vehicle, float, float]:
    """A vehicle without air drag on a 5 % grade: power-limited, its equilibrium speed is
    v_eq = ηT·P/(Mtot·g·(r0·cos α + sin α)) (seed §2.2.1, FT = ηT·P/v = FR + Fgrav)."""
    veh = T.Vehicle(
        name="weak",
        empty_mass=1000.0,
        max_power=10e3,
        transmission_efficiency=0.9,
        rolling_coefficient=0.01,
        drag_coefficient=0.0,
        frontal_area=0.0,
        line_speed=40.0,
    )
    grade = 0.05
    cos_a = 1.0 / np.sqrt(1.0 + grade**2)
    v_eq = 0.9 * 10e3 / (1000.0 * G * (0.01 * cos_a + grade * cos_a))
    return veh, grade, v_eq


def test_cycle_above_the_reachable_speed_is_trace_missed_with_computed_deficit() -> None:
    """Reference: the closed-form equilibrium speed. The trace starts at v_eq and asks for
    20 m/s from t = 1 s on for 600 s: the vehicle stays at v_eq (full power just balances the
    resistances), so every one of the 600 steps misses, the largest deficit is 20 − v_eq and the
    distance short is the trace's trapezoidal distance − 600·v_eq."""
    veh, grade, v_eq = _weak_climber()
    t = np.arange(601.0)
    speed = np.full(t.size, 20.0)
    speed[0] = v_eq
    cyc = T.DriveCycle(time=t, speed=speed, grade=np.full(t.size, grade), name="above")
    trip = T.follow_cycle(veh, cyc, 1.0)
    s = trip.summary()
    assert trip.status == s["status"] == "trace-missed"
    assert s["trace_missed_samples"] == 600 == trip.infeasible_samples
    assert s["max_speed_deficit_mps"] == pytest.approx(20.0 - v_eq, rel=1e-9)
    assert s["max_speed_deficit_kmh"] == pytest.approx(3.6 * (20.0 - v_eq), rel=1e-9)
    short = (0.5 * (v_eq + 20.0) + 599 * 20.0) - 600 * v_eq
    assert s["distance_short_m"] == pytest.approx(short, rel=1e-9)
    row = T.follow_cycle_many([veh], cyc, 1.0).iloc[0]
    assert row["status"] == "trace-missed"
    assert row["trace_missed_samples"] == 600
    assert row["max_speed_deficit_mps"] == pytest.approx(20.0 - v_eq, rel=1e-9)
    assert row["distance_short_m"] == pytest.approx(short, rel=1e-9)


def test_cycle_at_the_reachable_speed_is_ok() -> None:
    """Reference: the same closed form; a trace at v_eq − 0.5 m/s is followed: status ok, no
    sample missed, no deficit, no distance short (to the trapezoidal distance)."""
    veh, grade, v_eq = _weak_climber()
    t = np.arange(301.0)
    cyc = T.DriveCycle(time=t, speed=np.full(t.size, v_eq - 0.5), grade=np.full(t.size, grade))
    s = T.follow_cycle(veh, cyc, 1.0).summary()
    assert s["status"] == "ok" and s["trace_missed_samples"] == 0
    assert s["max_speed_deficit_mps"] <= 1e-9
    assert s["distance_short_m"] <= 1e-6 * cyc.distance


def test_bicycle_on_us06_is_trace_missed() -> None:
    """Reference: the issue's case — a bicycle on US06 (up to 129 km/h) misses most samples
    (513 of 600 when the issue was written); the deficit is at least the cycle's top speed −
    the bicycle's top speed, the distance short at least the trace distance − top speed ×
    duration, and the distance short is the trace distance − the distance ridden."""
    us06 = T.cycle_preset("us06")
    trip = T.follow_cycle("bicycle", us06, 1.0)
    s = trip.summary()
    assert s["status"] == "trace-missed"
    assert s["trace_missed_samples"] > 0.8 * (us06.time.size - 1)
    assert s["max_speed_deficit_mps"] >= us06.speed.max() - trip.max_speed - 1e-9
    assert s["distance_short_m"] >= us06.distance - trip.max_speed * us06.duration
    assert s["distance_short_m"] == pytest.approx(us06.distance - trip.distance, rel=1e-12)


def test_route_trip_that_cannot_keep_its_route_says_how_far_short() -> None:
    """Reference: the route length. A trip stopped by ``max_time`` ends ``timeout`` with
    distance_short_m = length − distance; a stalled trip (raise_on_stall=False) ends
    ``stalled`` that far from the end as its stall position says; a completed trip is 0 short."""
    rt = T.route_preset("demo-urban")
    trip = T.simulate("electric-bus", rt, 0.1, max_time=200.0)
    s = trip.summary()
    assert s["status"] == "timeout"
    assert s["distance_short_m"] == pytest.approx(rt.length - trip.distance, rel=1e-12)
    assert s["distance_short_m"] > 0
    steep = T.Route.simple(1000.0, grade=0.4)
    stalled = T.simulate("tram", steep, 0.1, raise_on_stall=False)
    assert stalled.status == "stalled"
    assert stalled.summary()["distance_short_m"] == pytest.approx(
        1000.0 - stalled.state[K.S_STALLPOS], abs=1e-9
    )
    assert T.simulate("electric-bus", rt, 0.1).summary()["distance_short_m"] <= 0.1


def test_simulate_many_progress_slices_give_the_same_table():
    """``progress`` runs the variants in 20 slices: the same numbers, and the callback reaches
    (n, n)."""
    masses = np.linspace(12e3, 15e3, 45)
    calls = []
    a = T.simulate_many("electric-bus", "demo-urban", empty_mass=masses)
    b = T.simulate_many(
        "electric-bus", "demo-urban", empty_mass=masses, progress=lambda d, t: calls.append((d, t))
    )
    pd.testing.assert_frame_equal(a, b)
    assert calls[-1] == (45, 45) and len(calls) == 15  # slices of ceil(45 / 20) = 3 variants


def test_trip_whose_step_budget_runs_out_is_a_timeout() -> None:
    """Found by a fuzz: a bus of 1e-6 W crept downhill for 85,000 s, the step budget
    (max_time/dt + 10 steps) ran out before max_time, and the trip ended 706 m into the 5.2 km
    route with status ok. The trip and the batch now end ``timeout`` when the end is not
    reached."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the 1e-6 W bus is implausible on purpose
        weak = T.preset("electric-bus").replace(max_power=1e-6)
    rt = T.route_preset("demo-urban")
    trip = T.simulate(weak, rt, 0.1)
    assert trip.status == "timeout" and trip.distance < rt.length
    df = T.simulate_many(weak, rt, 0.1, max_power=np.array([1e-6, 150e3]))
    assert list(df["status"]) == ["timeout", "ok"]


def _ideal() -> T.Vehicle:
    """No resistances, aF 1, aS 0.5, aE 3 m/s², VL 20 m/s (hand calculations below)."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the power per mass is far beyond a road vehicle's
        return T.Vehicle(
            name="ideal", empty_mass=10000, max_power=1e8, line_speed=20.0,
            rolling_coefficient=0, drag_coefficient=0, frontal_area=0, rotating_mass_factor=0,
            comfort_acceleration=1.0, service_deceleration=0.5, emergency_deceleration=3.0,
            comfort_jerk=50, transmission_efficiency=1.0, regeneration_share=0.0,
        )  # fmt: skip


def test_initial_speed_is_checked_by_simulate_many_and_against_the_first_limit():
    """Found by an audit: ``simulate_many`` took any initial speed (-1 m/s ran "ok", 30 m/s
    above VL reached 108 km/h), and a start above the limit at 0 m braked to it at service
    rate, 375 m over the limit, with status "ok"."""
    veh = _ideal()
    rt = T.Route.simple(2000.0)
    for v0 in (-1.0, 30.0, float("nan")):
        with pytest.raises(T.ParameterError, match=r"^initial_speed: must be in \[0, 20\] m/s"):
            T.simulate_many(veh, rt, dt=0.1, initial_speed=v0)
    slow = T.Route.simple(2000.0, speed_limit=5.0)
    with pytest.raises(T.ParameterError, match=r"in \[0, 5\] m/s, the speed limit at 0 m"):
        T.simulate(veh, slow, dt=0.1, initial_speed=20.0)
    assert T.simulate_many(veh, rt, dt=0.1, initial_speed=10.0)["status"].tolist() == ["ok"]


def test_a_limit_closer_than_the_vehicle_can_brake_for_ends_over_limit():
    """Hand calculation: from 20 m/s to a 5 m/s limit 50 m ahead needs (20² − 5²)/(2·3) =
    62.5 m even at the emergency deceleration; braking at 3 m/s² over 50 m leaves
    √(20² − 2·3·50) = 10 m/s, 5 m/s over the limit. The run said "ok"."""
    veh = _ideal()
    rt = T.Route(length=2000.0, grade_positions=[0.0], grades=[0.0],
                 limit_positions=[0.0, 50.0], speed_limits=[20.0, 5.0],
                 stop_positions=[0.0, 2000.0], dwell_times=[0.0, 0.0])  # fmt: skip
    for trip in (T.simulate(veh, rt, dt=0.01, initial_speed=20.0),):
        assert trip.status == "over limit"
        over = trip.summary()["max_overspeed_kmh"] / 3.6
        assert over == pytest.approx(np.sqrt(20.0**2 - 2 * 3.0 * 50.0) - 5.0, rel=0.02)
    batch = T.simulate_many(veh, rt, dt=0.01, initial_speed=20.0)
    assert batch["status"].tolist() == ["over limit"]
    assert T.simulate("electric-bus", "demo-urban").summary()["max_overspeed_kmh"] == 0.0


def test_max_time_holds_within_a_dwell():
    """A 1000 s dwell with max_time 100 s ran to 1080 s (status timeout); the last stop's dwell
    cut by max_time ended "ok" with a running time short of the dwell."""
    veh = _ideal()
    mid = T.Route(length=2000.0, grade_positions=[0.0], grades=[0.0], limit_positions=[0.0],
                  speed_limits=[20.0], stop_positions=[0.0, 1000.0, 2000.0],
                  dwell_times=[0.0, 1000.0, 0.0])  # fmt: skip
    trip = T.simulate(veh, mid, dt=0.1, max_time=100.0)
    assert trip.status == "timeout" and trip.running_time <= 100.0 + 0.1
    row = T.simulate_many([veh], mid, dt=0.1, options=T.DriverOptions(max_time=100.0)).iloc[0]
    assert row["status"] == "timeout" and row["running_time_s"] <= 100.0 + 1e-9
    end = T.Route.simple(2000.0, dwell=1000.0)
    assert T.simulate(veh, end, dt=0.1, max_time=200.0).status == "timeout"
    assert T.simulate(veh, end, dt=0.1).status == "ok"


def test_the_summary_file_is_strict_json(tmp_path):
    """``Trip.write`` wrote NaN (a vehicle without passengers: per passenger-km) that strict
    parsers refuse; it is null, as in ``--json``."""
    trip = T.simulate(_ideal(), T.Route.simple(500.0), dt=0.1)
    paths = trip.write(str(tmp_path))
    text = Path(next(p for p in paths if p.endswith("_summary.json"))).read_text()

    def refuse(name: str) -> None:
        raise ValueError(name)

    data = json.loads(text, parse_constant=refuse)
    assert data["tank_energy_kwh_per_pkm"] is None


@pytest.mark.parametrize("name", ["petrol-car", "bev-car", "hybrid-car"])
def test_efficiencies_of_a_powertrain_model_are_the_runs(name):
    """Found by an audit: a vehicle with an engine or battery model printed the chain's
    constants (petrol-car 0.23 tank-to-wheel where its map ran at 0.29): now the run's WT over
    tank + regenerated energy (below 1: WT over the net battery energy gave 1.35 on UDDS), and
    that times tank/primary, the same in a batch."""
    trip = T.follow_cycle(name, "udds")
    s = trip.summary()
    wt, wrec = trip.ledger.traction_energy, trip.ledger.regenerated_energy
    ttw = wt / (trip.tank_energy + wrec)  # the regenerated energy is drawn again
    assert s["tank_to_wheel"] == pytest.approx(ttw, rel=1e-12)
    assert 0.0 < s["tank_to_wheel"] < 1.0 and 0.0 < s["well_to_wheel"] < s["tank_to_wheel"]
    assert s["well_to_wheel"] == pytest.approx(
        ttw * trip.tank_energy / trip.primary_energy, rel=1e-12
    )
    for route in ("demo-urban", "tram-line"):  # a review: a battery car gave 1.57 and 1.69
        assert T.simulate(name, route).summary()["tank_to_wheel"] < 1.0
    row = T.follow_cycle_many([name], "udds").iloc[0]
    assert row["tank_to_wheel"] == pytest.approx(s["tank_to_wheel"], rel=1e-9)
    assert row["well_to_wheel"] == pytest.approx(s["well_to_wheel"], rel=1e-9)
    # a constant-chain car: the same rule; without auxiliaries it is its chain's ηSV·ηM·ηT
    generic = T.follow_cycle("car", "udds")
    g = generic.summary()
    lg = generic.ledger
    assert g["tank_to_wheel"] == pytest.approx(
        lg.traction_energy / (generic.tank_energy + lg.regenerated_energy), rel=1e-12
    )
    bare = T.follow_cycle(T.preset("car").replace(auxiliary_power=0.0), "udds")
    assert bare.summary()["tank_to_wheel"] == pytest.approx(
        bare.chain.tank_to_wheel(bare.transmission_efficiency), rel=1e-12
    )


def test_a_step_coarser_than_the_cycle_samples_warns():
    """Found by an audit: WLTC at dt 10 s lost 7 % of its traction work with status ok."""
    with pytest.warns(RoundedInputWarning, match=r"dt: 10 s is coarser than the samples"):
        T.follow_cycle("car", "wltc", dt=10.0)
    with pytest.warns(RoundedInputWarning, match="coarser"):
        T.follow_cycle_many("car", "udds", dt=2.0, rolling_coefficient=np.array([0.01, 0.012]))
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        T.follow_cycle("car", "udds", dt=1.0)


def test_a_coarse_route_step_warns_with_its_measured_cost():
    """Found by a review: the demo at dt 5 s ran 16 % longer than at a fine step, status ok,
    without a word. The figures the warning quotes are measured here (demo route, electric
    bus, against dt = 0.01 s)."""
    import warnings

    from tractive.drive.options import COARSE_ROUTE_STEP

    fine = T.simulate("electric-bus", "demo-urban", 0.01).summary()
    with pytest.warns(RoundedInputWarning, match=r"dt: 5 s is coarse .*use dt <= 0.5 s"):
        coarse = T.simulate("electric-bus", "demo-urban", 5.0).summary()
    assert coarse["running_time_s"] / fine["running_time_s"] - 1 == pytest.approx(0.16, abs=0.01)
    with pytest.warns(RoundedInputWarning, match="coarse"):
        one = T.simulate_many("electric-bus", "demo-urban", 1.0, passengers=[10, 20]).iloc[0]
    assert one["running_time_s"] / fine["running_time_s"] - 1 == pytest.approx(0.04, abs=0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        T.simulate("electric-bus", "demo-urban", COARSE_ROUTE_STEP)


def test_no_epa_label_for_a_step_coarser_than_the_cycle():
    """Found by a review: at dt = 10 s (the warning above: its energies are not the cycle's)
    the run still printed a label (32.52 mpg against 31.22 at 1 s)."""
    from tractive.drive.report import trip_report

    with pytest.warns(RoundedInputWarning):
        coarse = T.follow_cycle("petrol-car", "udds", dt=10.0)
    assert coarse.status == "ok" and "epa_label" not in trip_report(coarse)
    for dt in (1.0, 0.5):
        assert "epa_label" in trip_report(T.follow_cycle("petrol-car", "udds", dt=dt))


def test_the_summary_records_the_head_wind():
    """``cycle --json`` did not say which head wind it ran with."""
    assert T.follow_cycle("car", "udds", head_wind=-5.0).summary()["head_wind_kmh"] == -18.0
    assert T.simulate("electric-bus", "demo-urban").summary()["head_wind_kmh"] == 0.0


def test_a_batch_stops_at_max_time_as_the_trip_does():
    """Found by a review: the batch's repeated steady-cruise steps jumped past max_time
    (114.95 s and 897 m against the trip's 100.05 s and 690 m)."""
    rt = T.Route.simple(20000.0, speed_limit=20.0)
    trip = T.simulate("car", rt, dt=0.1, max_time=100.0)
    row = T.simulate_many(["car"], rt, dt=0.1, options=T.DriverOptions(max_time=100.0)).iloc[0]
    assert trip.status == row["status"] == "timeout"
    assert row["running_time_s"] == pytest.approx(trip.running_time, rel=1e-9)
    assert row["distance_m"] == pytest.approx(trip.distance, rel=1e-9)
