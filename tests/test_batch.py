"""The batch kernels' peak power (tractive.drive.batch; RUN ``peak_traction``, ``peak_battery``
of tractive.physics.records): the running maxima the kernels keep equal the maxima of the
per-step series of a recorded trip (Trip.columns: ``traction_power_w`` = FT·ds/dt and
``battery_power_w``), for a route and a drive cycle, a battery-electric car and both hybrids;
the batch rows (no records) agree with the recorded trip."""

from __future__ import annotations

import numpy as np
import pytest

import tractive as T
from tractive.drive.batch import follow_cycle_many, simulate_many
from tractive.drive.options import DriverOptions
from tractive.drive.route_kernel import has_powertrain, route_chunk, route_many, route_many_chain
from tractive.physics import records as R

# (vehicle, route or cycle, dt s); the hybrids stand at stops with the engine off (the battery
# gives the auxiliary power) and charge their battery while driving
CASES = [
    ("bev-car", "demo-urban", 0.5, "route"),
    ("series-hybrid-car", "demo-urban", 0.5, "route"),
    ("hybrid-car", "demo-urban", 0.5, "route"),
    ("electric-bus", "demo-urban", 0.5, "route"),  # no battery model: peak_battery NaN
    ("bev-car", "udds", 1.0, "cycle"),
    ("series-hybrid-car", "udds", 1.0, "cycle"),
    ("hybrid-car", "us06", 1.0, "cycle"),
]


def _trip(vehicle, where, dt, kind):
    if kind == "route":
        return T.simulate(vehicle, where, dt=dt)
    return T.follow_cycle(vehicle, where, dt=dt)


def test_variations_are_checked_row_by_row_not_against_the_base():
    """Found by an audit: each varied field was checked alone against the base vehicle, so a
    floor varied with its rise time (a valid pairing) was refused, and a pairing that breaks a
    cross-check in a row where neither field is at its extreme went through. Now the rows of
    each field's extremes are built whole, and the cross-checks hold in every row."""
    from tractive.errors import ParameterError

    car = T.preset("car")
    ok = follow_cycle_many(car, "udds", power_rise_time=[4.0, 600.0], power_rise_floor=[0.1, 0.0])
    assert len(ok) == 2
    with pytest.raises(ParameterError, match=r"power_rise_floor: .*\(variation 0\)"):
        follow_cycle_many(car, "udds", power_rise_floor=[0.1, 0.2])  # no rise time at all
    with pytest.raises(
        ParameterError, match=r"service_deceleration in every variation \(not in variation 1\)"
    ):
        follow_cycle_many(car, "udds", service_deceleration=[1.0, 3.0, 4.0, 0.5],
                          emergency_deceleration=[2.0, 2.5, 9.0, 1.0])  # fmt: skip
    ev = T.vehicle_from_epa_testcar(
        "tests/data/epa/22-tstcar-sample.csv", "make=Tesla,model=Model 3 Long Range AWD"
    )
    a, c = ev.road_load_a, ev.road_load_c

    def least(x):  # the least B of a road load >= 0 at every speed, -2·sqrt(A·C)
        return -2.0 * np.sqrt(x * c)

    with pytest.raises(ParameterError, match=r"road_load_b: .*not in variation 1"):
        follow_cycle_many(ev, "udds", road_load_a=[a, 2 * a, 4 * a],
                          road_load_b=[0.0, 1.1 * least(2 * a), 0.95 * least(4 * a)])  # fmt: skip


@pytest.mark.parametrize(("vehicle", "where", "dt", "kind"), CASES)
def test_kernel_peak_is_the_max_of_the_recorded_series(vehicle, where, dt, kind):
    trip = _trip(vehicle, where, dt, kind)
    cols = trip.columns()
    p_tr = cols["traction_power_w"]
    assert p_tr.max() > 1e3  # the trip drives: the test compares a real peak
    # the kernel's maximum against the series that Trip.columns derives from the rows (the
    # times differenced there, ds/dtu in the kernel: equal to rounding)
    assert trip.state["peak_traction"] == pytest.approx(p_tr.max(), rel=1e-12)
    if "battery_power_w" in cols:
        p_bat = cols["battery_power_w"]
        assert trip.state["peak_battery"] == p_bat.max()
        assert p_bat.max() > 0.0
    else:
        assert trip.state["peak_battery"] == 0.0
    many = simulate_many if kind == "route" else follow_cycle_many
    row = many(vehicle, where, dt, passengers=[T.preset(vehicle).passengers]).iloc[0]
    # the batch runs no records (a steady cruise is taken in one step); its maxima are those
    # of the same physics
    assert row.peak_traction_power_kw == pytest.approx(p_tr.max() / 1e3, rel=1e-6)
    if "battery_power_w" in cols:
        assert row.peak_battery_power_kw == pytest.approx(cols["battery_power_w"].max() / 1e3,
                                                          rel=1e-6)  # fmt: skip
    else:
        assert np.isnan(row.peak_battery_power_kw)


@pytest.mark.parametrize("vehicle", ["bev-car", "series-hybrid-car", "hybrid-car"])
def test_a_dwell_step_counts_in_the_battery_peak(vehicle):
    """At a stop the battery gives the auxiliary power (the hybrids' engines are off at
    standstill); the route kernel books dwell steps apart from driving ones, and they count in
    the peak: one step of a run that is dwelling sets it to that step's battery power."""
    veh = T.preset(vehicle)
    vr = R.pack_vehicle(veh)
    runs, leds, accs = R.new_runs(1, 0.0, vr.params)
    runs["dwell"] = 20.0
    traj = np.zeros(2, dtype=R.TRAJ)
    drv = R.pack_driver(DriverOptions())
    line = R.pack_route(T.Route.simple(1000.0))
    k = route_chunk(vr.params, vr.stages, vr.curve, vr.motors, drv, *line, 0.5, runs, leds,
                    accs, traj, 1)  # fmt: skip
    assert k == 1 and traj[0]["phase"] == R.PH_DWELL and runs["dwell"][0] == 19.5
    assert traj[0]["pbat"] == pytest.approx(veh.auxiliary_power, rel=1e-12)
    assert runs["peak_battery"][0] == traj[0]["pbat"]
    assert runs["peak_traction"][0] == 0.0


def test_peaks_in_chunks_equal_one_run():
    """A trip recorded in ~50 buffers (``progress``: route_trip, then route_chunk, the RUN
    record carried over) keeps the maxima of one run."""
    whole = T.simulate("bev-car", "demo-urban", dt=0.1)
    calls: list[tuple[float, float]] = []
    parts = T.simulate("bev-car", "demo-urban", dt=0.1, progress=lambda d, t: calls.append((d, t)))
    assert len(calls) > 10
    for key in ("peak_traction", "peak_battery"):
        assert parts.state[key] == whole.state[key] > 0.0


def test_batch_peak_grows_with_the_load_up_to_the_power_limit():
    """More passengers need more traction power to accelerate, until the motor's limit binds:
    the peak at the wheel never exceeds ηT·Pmax (the constant-chain vehicle's motor power
    through the transmission)."""
    bus = T.preset("electric-bus")
    df = simulate_many(bus, "demo-urban", 0.5, passengers=[0, 40, 80])
    peak = df.peak_traction_power_kw.to_numpy()
    assert (np.diff(peak) >= -1e-9).all()
    assert peak.max() <= bus.transmission_efficiency * bus.max_power / 1e3 * (1 + 1e-12)


@pytest.mark.parametrize(
    ("variations", "text"),
    [
        ({"empty_mass": np.array([])}, "at least one"),  # was numpy's ValueError
        ({"empty_mass": ["12 t", "13 t"]}, "numbers in SI units"),  # was numpy's ValueError
        ({"passengers": [10, 20.5]}, "whole numbers"),  # was run with 20.5 passengers
        ({"max_power": [True, 250e3]}, "not true/false"),  # was run with 1 W
        ({"max_power": np.array([True, False])}, "not true/false"),
    ],
)
def test_bad_variations_are_parameter_errors(variations, text):
    from tractive.errors import ParameterError

    with pytest.raises(ParameterError, match=text) as info:
        simulate_many("electric-bus", "demo-urban", 0.5, **variations)
    assert info.value.field == next(iter(variations))


@pytest.mark.parametrize(("vehicle", "where", "dt", "kind"), CASES)
def test_batch_rows_have_the_wall_figures_of_the_trip_summary(vehicle, where, dt, kind):
    """Found by an audit (the study's wall energy): a hybrid's batch rows carried a wall energy
    (its net battery change over the charger, -0.06 kWh on demo-urban) that its trip summary
    leaves out (no plug); they are NaN now, and a battery car's agree with its summary."""
    summary = _trip(vehicle, where, dt, kind).summary()
    many = simulate_many if kind == "route" else follow_cycle_many
    row = many(vehicle, where, dt, passengers=[T.preset(vehicle).passengers]).iloc[0]
    for key in ("wall_energy_kwh", "charger_loss_energy_kwh", "energy_wall_kwh_per_100km"):
        if key in summary:
            assert row[key] == pytest.approx(summary[key], rel=1e-5, abs=1e-9), key  # (cruise)
        elif key in row:
            assert np.isnan(row[key]) or (row[key] == 0.0 and "hybrid" not in vehicle), key


@pytest.mark.parametrize(
    ("vehicle", "general"),
    [("electric-bus", False), ("tram", False), ("metro", False), ("regional-train", False),
     ("bev-car", True), ("car", False), ("petrol-car", True), ("hybrid-car", True),
     ("series-hybrid-car", True)],
)  # fmt: skip
def test_vehicles_without_a_powertrain_model_run_the_chain_loop_alike(vehicle, general):
    """has_powertrain sends the vehicles with a battery model, an engine or a hybrid to the
    general loop and the others to the constant chain's (route_many_chain, simulate_many's
    choice); for the chain's vehicles both loops give the same runs, ledgers and phase totals
    bit for bit (the chain's loop only leaves out code that does nothing for them)."""
    veh = T.preset(vehicle)
    n = 8
    vr = R.pack_vehicles(
        {**veh.kernel_fields(), "empty_mass": np.linspace(0.9, 1.1, n) * veh.empty_mass}, n, [veh]
    )
    assert has_powertrain(vr.params) is general
    assert has_powertrain(vr.params[:1]) is general
    if general:
        return
    drv = R.pack_driver(DriverOptions())
    line = R.pack_route(T.route_preset("demo-urban"))
    out = []
    for kernel in (route_many, route_many_chain):
        runs, leds, accs = R.new_runs(n, 0.0, vr.params)
        kernel(vr.params, vr.stages, vr.curve, vr.motors, drv, *line, 0.1, runs, leds, accs,
               np.zeros(1, dtype=R.TRAJ), 200_000)  # fmt: skip
        assert runs["done"].all()
        out.append((R.as_floats(leds, R.NLEDGER), R.as_floats(accs, R.NACC),
                    np.array([runs[f] for f in R.RUN.names], dtype=float)))  # fmt: skip
    for a, b in zip(*out, strict=True):
        np.testing.assert_array_equal(a, b)


def test_batches_pass_read_only_vehicle_arrays_as_single_trips_do():
    """pack_vehicles (batches) gives read-only arrays as pack_vehicle (one trip) does, so that
    a batch entry point compiles once for both callers (a writeable and a read-only argument
    are two numba signatures, each a compilation of the whole loop): every signature of the
    batch entries in this process takes read-only vehicle arrays."""
    from tractive.drive import cycle_kernel as CK
    from tractive.drive import route_kernel as RK

    car = T.preset("car")
    vr = R.pack_vehicles(car.kernel_fields(), 3, [car])
    assert not any(a.flags.writeable for a in vr)
    assert not any(a.flags.writeable for a in R.pack_vehicle(car))
    follow_cycle_many("car", "udds", empty_mass=np.array([1200.0, 1400.0]))
    simulate_many("electric-bus", "demo-urban", dt=0.5, empty_mass=np.array([12e3, 14e3]))
    entries = [*CK.MANY_ENTRIES.values(), *RK.MANY_ENTRIES.values()]
    sigs = [sig for entry in entries for sig in entry.signatures]
    assert sigs and all(not sig[k].mutable for sig in sigs for k in range(4))
