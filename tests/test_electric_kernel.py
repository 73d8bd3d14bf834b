"""The electric powertrain in the trip kernels: energy balances (mechanical and electric, to
1e-9, also as a hypothesis property on random vehicles and cycles), compiled kernels against
their pure-Python reference, the battery and motor limits feeding back into the step, SOC
against the battery's charge, and the regeneration fade."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import tractive as T
from tractive import DriveCycle, Vehicle, follow_cycle, follow_cycle_many, reference, simulate
from tractive import kernel as K
from tractive.drive import _kernel_common as C
from tractive.drive.options import DriverOptions
from tractive.physics import records as R
from tractive.physics.step import Phys

BASE = dict(
    name="ev",
    empty_mass="1800 kg",
    max_power="150 kW",
    line_speed="160 km/h",
    road_load_a="30 lbf",
    road_load_b="0.3 lbf/mph",
    road_load_c="0.018 lbf/mph^2",
    transmission_efficiency=0.98,
    rotating_mass_factor=0.015,
    auxiliary_power="300 W",
    comfort_acceleration="1.5 m/s^2",
    service_deceleration="1.5 m/s^2",
)


def ev(drive: dict | None = None, battery: dict | None = None, **kw: object) -> Vehicle:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return Vehicle(**{**BASE, "electric_drive": drive or {},
                          "battery": {"capacity": "75 kWh", **(battery or {})}, **kw})  # fmt: skip


def random_map(kind: str, seed: int) -> dict:
    """electric_drive fields of a random efficiency map (none for the loss model): speed ×
    torque (gear 9, wheel 0.33 m, up to 50 m/s) with a generating grid and a torque limit, or
    over output-power fraction."""
    if kind == "loss":
        return {}
    rng = np.random.default_rng(seed)
    if kind == "power":
        x = np.concatenate([[0.0], np.sort(rng.uniform(0.01, 0.99, 6)), [1.0]])
        return {"map": {"power_fraction": x.tolist(), "efficiency": rng.uniform(0.5, 0.98, 8)
                        .tolist(), "generating": rng.uniform(0.5, 0.98, 8).tolist()}}  # fmt: skip
    w = np.concatenate([[0.0], np.sort(rng.uniform(1.0, 1300.0, 6)), [1400.0]])
    t = np.sort(rng.uniform(1.0, 400.0, 7))
    return {"map": {"speed": w.tolist(), "torque": t.tolist(),
                    "efficiency": rng.uniform(0.5, 0.98, (8, 7)).tolist(),
                    "generating": rng.uniform(0.3, 0.98, (8, 7)).tolist(),
                    "max_torque": (rng.uniform(0.2, 1.0, 8) * t[-1]).tolist()},
            "gear_ratio": 9.0, "wheel_radius": 0.33}  # fmt: skip


def test_phys_with_keeps_every_field() -> None:
    """phys_with lists the Phys fields by hand (numba has no _replace): it must follow them."""
    ph = Phys(*[float(i + 1) for i in range(len(Phys._fields))])
    out = C.phys_with(ph, -1.0, -2.0, -3.0)
    for name in Phys._fields:
        want = {"pmax": -1.0, "fmax": -2.0, "regen_share": -3.0}.get(name, getattr(ph, name))
        assert getattr(out, name) == want, name


@pytest.mark.parametrize("cycle", ["udds", "hwfet", "us06", "wltc"])
def test_balances_close_and_soc_follows_the_charge(cycle: str) -> None:
    """Mechanical balance (seed §2.4.2) and electric balance (cells = R·I² + drive loss + WM +
    Waux + gear loss of regeneration − WEB) close to 1e-9; the SOC drop is ∫I dt/Q, checked
    through the cells' energy: Σ Voc·I·dt lies between Voc(SOC_end)·ΔQ and Voc(SOC_0)·ΔQ."""
    v = ev()
    trip = follow_cycle(v, cycle)
    lg = trip.ledger
    assert lg.relative_residual <= 1e-9
    assert lg.relative_electric_residual <= 1e-9
    assert lg.wall_energy == pytest.approx(lg.cell_energy / v.battery.charger_efficiency)
    assert lg.drive_loss_energy > 0 and lg.battery_loss_energy > 0
    assert lg.regenerated_energy > 0
    dq = (trip.initial_soc - trip.final_soc) * v.battery.charge
    lo, hi = sorted((v.battery.ocv(trip.final_soc) * dq, v.battery.ocv(trip.initial_soc) * dq))
    assert lo * (1 - 1e-6) <= lg.cell_energy <= hi * (1 + 1e-6)
    s = trip.summary()
    assert s["energy_wall_kwh_per_100km"] > s["energy_battery_kwh_per_100km"] > 0
    df = trip.to_pandas()
    assert df["state_of_charge"].iloc[-1] == pytest.approx(trip.final_soc)
    assert df["battery_energy_j"].iloc[-1] == pytest.approx(lg.battery_energy, rel=1e-9)


def test_route_trip_with_dwell_books_aux_from_the_battery() -> None:
    trip = simulate(ev(), "demo-urban")
    lg = trip.ledger
    assert lg.relative_electric_residual <= 1e-9
    assert trip.final_soc < trip.initial_soc
    rows = trip.trajectory[1:]
    dwell = rows[rows["phase"] == R.PH_DWELL]
    assert dwell.size > 0
    np.testing.assert_allclose(dwell["pbat"], 300.0, rtol=1e-12)


def test_battery_power_limit_feeds_back_into_the_step() -> None:
    """A 20 kW discharge limit: the battery never gives more (within the start-speed estimate),
    and the car falls behind the trace where it needs more."""
    trip = follow_cycle(ev(battery={"discharge_power": "20 kW"}), "us06")
    assert trip.trajectory["pbat"].max() <= 20e3 * (1 + 1e-9)
    assert trip.infeasible_samples > 0
    free = follow_cycle(ev(), "us06")
    assert free.trajectory["pbat"].max() > 40e3


def test_charge_limit_and_fade_cap_regeneration() -> None:
    """The charge limit caps what goes back (terminal power >= −limit); below the fade speed
    the electric brake force falls linearly to 0."""
    trip = follow_cycle(ev(battery={"charge_power": "10 kW"}), "us06")
    assert trip.trajectory["pbat"].min() >= -10e3 * (1 + 1e-9)
    slow = ev(drive={"fade_speed": "40 km/h", "regen_share": 1.0})
    r = follow_cycle(slow, "udds").trajectory
    braking = (r["feb"][1:] + r["fb"][1:]) > 0
    v_start = r["v"][:-1][braking]
    feb = r["feb"][1:][braking]
    total = feb + r["fb"][1:][braking]
    low = v_start < 40 / 3.6
    # share v/v_fade of the braking force (or friction when regeneration would not pay)
    ok = np.isclose(feb, total * v_start / (40 / 3.6), rtol=1e-9) | (feb == 0.0)
    assert low.any() and np.all(ok[low])
    assert np.all(np.isclose(feb[~low], total[~low], rtol=1e-9) | (feb[~low] == 0.0))


def test_empty_battery_cannot_drive() -> None:
    """An empty battery gives no traction; its auxiliaries drew it below 0 with status
    "trace-missed" (found by an audit: -0.00145 on UDDS, a hybrid "ok" at -0.007): the status
    is now "battery empty", the missed samples still counted."""
    trip = follow_cycle(ev(battery={"initial_soc": 0.0}), "udds")
    assert trip.ledger.traction_energy == 0.0
    assert trip.status == "battery empty"
    s = trip.summary()
    assert s["trace_missed_samples"] > 0 and s["soc_final"] < 0.0
    from tractive.drive.report import status_line

    assert "battery ran empty" in status_line(s)
    assert follow_cycle(ev(), "udds").status == "ok"


def test_regeneration_per_step_adds_up_to_the_ledger() -> None:
    """The time series' regenerated energy and the cycle phase table's were
    ηrec·FEB·Δs, 0 for a car whose regeneration goes through its drive model (found by an
    audit: every WLTC phase 0.0 against 1.1 kWh in the summary); they now add the ledger's
    regeneration of each step."""
    trip = follow_cycle(ev(), "wltc")
    total = trip.ledger.regenerated_energy
    assert total > 1e5
    series = trip.to_pandas()["regenerated_energy_j"].to_numpy()
    assert series[-1] == pytest.approx(total, rel=1e-9)
    assert np.all(np.diff(series) >= 0.0)
    phases = trip.cycle_phase_table()["regenerated_energy_kwh"]
    assert phases.sum() * 3.6e6 == pytest.approx(total, rel=1e-9)
    assert (phases > 0).all()


def test_compiled_kernels_match_the_reference() -> None:
    """Cycle (UDDS, with a battery limit) and route (with dwell) of an electric car: every row,
    the final state and the ledger agree with the uncompiled source."""
    veh = ev(battery={"discharge_power": "40 kW", "charge_power": "30 kW"})
    vr = R.pack_vehicle(veh)
    samples = R.pack_cycle(T.cycle_preset("udds"))
    n = int(samples["t"][-1]) + 2
    out = []
    for mod in (K, reference.load()):
        run, led, acc = R.new_runs(1, 0.0, vr.params)
        traj = np.zeros(n, dtype=R.TRAJ)
        k = mod.cycle_chunk(*vr, R.pack_driver(DriverOptions()),
                            samples, 1.0, run, led, acc, traj, n)  # fmt: skip
        out.append((R.as_floats(traj[:k], R.NREC), R.as_floats(led, R.NLEDGER), run["soc"]))
    for a, b in zip(*out, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)
    rt = T.load_route("demo-urban")
    line = R.pack_route(rt)
    out = []
    for mod in (K, reference.load()):
        run, led, acc = R.new_runs(1, 0.0, vr.params)
        traj = np.zeros(20000, dtype=R.TRAJ)
        k = mod.route_chunk(*vr, R.pack_driver(DriverOptions()),
                            *line, 0.5, run, led, acc, traj, 20000)  # fmt: skip
        out.append((R.as_floats(traj[:k], R.NREC), R.as_floats(led, R.NLEDGER), run["soc"]))
    for a, b in zip(*out, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)


def test_batch_rows_equal_single_trips() -> None:
    cars = [ev(), ev(battery={"capacity": "40 kWh"}), T.preset("car")]
    df = follow_cycle_many(cars, "udds")
    for i, car in enumerate(cars):
        trip = follow_cycle(car, "udds")
        assert df["tank_energy_kwh"][i] == pytest.approx(trip.tank_energy / 3.6e6, rel=1e-12)
        assert df["wall_energy_kwh"][i] == pytest.approx(trip.wall_energy / 3.6e6, rel=1e-12)
    assert np.isnan(df["soc_final"][2]) and df["soc_final"][0] < 0.9


@settings(max_examples=25, deadline=None)
@example(mass=900.0, power=20000.0, pdis=10000.0, pchg=5000.0, fade=0.0, share=0.0, soc0=1.0,
         speeds=[0.0, 8.442826170267216e-10, 0.0], grade=0.0, kind="loss", seed=0)  # fmt: skip
@given(
    mass=st.floats(900.0, 3000.0),
    power=st.floats(20e3, 400e3),
    pdis=st.floats(10e3, 300e3),
    pchg=st.floats(5e3, 200e3),
    fade=st.floats(0.0, 10.0),
    share=st.floats(0.0, 1.0),
    soc0=st.floats(0.05, 1.0),
    speeds=st.lists(st.floats(0.0, 35.0), min_size=3, max_size=40),
    grade=st.floats(-0.06, 0.06),
    kind=st.sampled_from(["loss", "table", "power"]),
    seed=st.integers(0, 2**16),
)
def test_property_balances_close_on_random_cycles(mass, power, pdis, pchg, fade, share, soc0,
                                                  speeds, grade, kind, seed) -> None:  # fmt: skip
    """Property: for any car and any trace (random speeds every 10 s, a random grade from
    halfway), with the loss model or a random efficiency map (speed × torque with a torque limit,
    or over power fraction) and any inverter share, both balances close to 1e-9, the SOC stays
    in [0, 1] up to one step, and the drive loss splits into a motor and an inverter part,
    both >= 0 (no step has traction and electric braking at once)."""
    inverter = float(np.random.default_rng(seed).uniform(0.0, 0.2))
    veh = ev(drive={"fade_speed": fade, "regen_share": share, "inverter_loss": inverter,
                    **random_map(kind, seed)},
             battery={"discharge_power": pdis, "charge_power": pchg, "initial_soc": soc0,
                      "capacity": "5 kWh"},
             empty_mass=mass, max_power=power)  # fmt: skip
    t = np.arange(len(speeds) + 1) * 10.0
    v = np.array([0.0, *speeds])
    g = np.where(t >= t[-1] / 2, grade, 0.0)
    cyc = DriveCycle(name="random", time=t, speed=v, grade=g)
    trip = follow_cycle(veh, cyc, dt=1.0)
    lg = trip.ledger
    assert lg.relative_residual <= 1e-9
    assert lg.relative_electric_residual <= 1e-9
    soc = trip.trajectory["soc"]
    assert soc.min() >= -0.01 and soc.max() <= 1.01
    assert 0.0 <= lg.inverter_loss_energy <= lg.drive_loss_energy
    assert lg.motor_loss_energy >= 0.0
    # where the wall's energy goes: the terms of the breakdown add up to it
    assert sum(lg.loss_breakdown().values()) == pytest.approx(lg.source_energy, rel=1e-9)
    tr = trip.trajectory  # one flow per step (the kernels' inverter_part relies on it)
    assert not np.any((tr["ft"] > 0.0) & (tr["feb"] > 0.0))
    assert (lg.inverter_loss_energy > 0.0) == (inverter > 0.0 and lg.drive_loss_energy > 0.0)


def test_cli_cycle_prints_and_gives_kwh_per_100km_and_soc() -> None:
    import json

    from typer.testing import CliRunner

    from tractive.cli import app

    runner = CliRunner()
    out = runner.invoke(app, ["cycle", "--vehicle", "bev-car", "--cycle", "udds", "--json"])
    assert out.exit_code == 0, out.output
    s = json.loads(out.output)["summary"]
    trip = follow_cycle("bev-car", "udds")
    assert s["energy_wall_kwh_per_100km"] == pytest.approx(trip.per_100km(trip.wall_energy))
    assert s["energy_battery_kwh_per_100km"] == pytest.approx(trip.per_100km(trip.battery_energy))
    assert s["soc_final"] == pytest.approx(trip.final_soc)
    losses = json.loads(out.output)["losses"]  # where the wall's energy goes
    total = sum(t["energy_kwh"] for t in losses["terms"])
    assert total == pytest.approx(losses["source_energy_kwh"])
    assert total == pytest.approx(s["wall_energy_kwh"])
    parts = s["motor_loss_energy_kwh"] + s["inverter_loss_energy_kwh"]
    assert s["inverter_loss_energy_kwh"] > 0 and parts == pytest.approx(s["drive_loss_energy_kwh"])
    text = runner.invoke(app, ["cycle", "--vehicle", "bev-car", "--cycle", "udds"]).output
    assert "from the wall per 100 km" in text and "final state of charge" in text
    assert "of which motor" in text and "of which inverter" in text
    car = runner.invoke(app, ["cycle", "--vehicle", "car", "--cycle", "udds"]).output
    assert "charger loss" not in car and "of which inverter" not in car


def test_a_battery_that_runs_out_on_a_route_is_battery_empty_not_a_stall() -> None:
    """Found by a review: a battery car running out on a route stood still and was reported
    as unable to climb 0.0 % (InfeasibleError from simulate); the batch said "stalled"."""
    low = ev(battery={"initial_soc": 0.01})
    trip = simulate(low, "regional-line")
    assert trip.status == "battery empty"
    assert simulate(ev(), "demo-urban").status == "ok"
    assert T.simulate_many([low], "regional-line")["status"].tolist() == ["battery empty"]
