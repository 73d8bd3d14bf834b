"""The power rise limit (``power_rise_time``, ``power_rise_floor``): NREL FASTSim's transient
limit in the trip kernels (``_kernel_common.power_rise_cap``, in the cycle follower and the
route driver): the power at the drive's output in a step at most max(the step before's +
Pmax·Δt/τ, floor·Pmax); braking is not limited; the microsimulation refuses it."""

from __future__ import annotations

import dataclasses
import sys

import numpy as np
import pytest

import tractive as T
from tractive import microsim
from tractive.drive.accel import acceleration_run
from tractive.errors import ParameterError
from tractive.physics import records as R
from tractive.physics.records import pack_vehicle

P_MAX = 100e3
ETA = 0.9
MASS = 1000.0


def ramped(tau: float = 4.0, floor: float = 0.25, **kw: object) -> T.Vehicle:
    """A vehicle without resistances or rotating mass, whose adhesion never binds."""
    fields: dict[str, object] = dict(
        name="ramped", empty_mass=f"{MASS} kg", max_power=f"{P_MAX} W",
        transmission_efficiency=ETA, rotating_mass_factor=0.0, rolling_coefficient=0.0,
        drag_coefficient=0.0, adhesion_coefficient=2.0, drive="all", line_speed="200 km/h",
        power_rise_time=f"{tau} s", power_rise_floor=floor,
    )  # fmt: skip
    fields.update(kw)
    return T.Vehicle(**fields)


def test_full_power_launch_follows_the_closed_form_of_a_rising_power() -> None:
    """No resistances: every step is power-limited, its output power p_k = min(Pmax, P0 +
    (Pmax/τ)·h·(k − 1)) (P0 = floor·Pmax above one step's rise), so ½·M·v_k² = ηT·h·Σ p_j
    (closed form, 1e-9); the bands name the power rise limit until Pmax is reached."""
    h = 0.5
    run = acceleration_run(ramped(), 30.0, dt=h)
    r = run.trip.trajectory
    k = np.arange(1, r.size)
    p = np.minimum(0.25 * P_MAX + P_MAX / 4.0 * h * (k - 1), P_MAX)
    v = np.sqrt(2.0 * ETA * h * np.cumsum(p) / MASS)
    upto = r["v"][1:] <= 30.0
    np.testing.assert_allclose(r["v"][1:][upto], v[upto], rtol=1e-9)
    assert run.bands["power_rise_limited_fraction"].iloc[0] == pytest.approx(1.0)
    # Pmax is reached at t = 0.75·τ = 3 s (v = 20.9 m/s): the last band is power-limited
    assert run.bands["power_rise_limited_fraction"].iloc[-1] == pytest.approx(0.0)


def test_a_slower_rise_is_slower_and_an_instant_one_is_the_vehicle_without_it() -> None:
    """0-100 km/h takes longer the longer the rise time; a rise time of 1 ms never binds at
    dt = 0.1 s (Pmax·dt/τ = 100·Pmax), so the run is the vehicle's without the limit."""
    times = [acceleration_run(ramped(tau), 100 / 3.6, dt=0.1).time for tau in (2.0, 4.0, 8.0)]
    assert times[0] < times[1] < times[2]
    fast = acceleration_run(ramped(0.001, 0.0), 100 / 3.6, dt=0.1).trip
    plain = acceleration_run(ramped(power_rise_time=None, power_rise_floor=0.0), 100 / 3.6,
                             dt=0.1).trip  # fmt: skip
    np.testing.assert_array_equal(fast.trajectory["v"], plain.trajectory["v"])


def test_a_rise_time_below_a_nanosecond_is_no_limit_without_a_warning() -> None:
    """Found by an audit: τ = 5e-324 s overflowed 1/τ ("overflow encountered in divide" on the
    command line; the numbers were right). τ is held at 1 ns when packed: still no limit."""
    import warnings

    plain = acceleration_run(ramped(power_rise_time=None, power_rise_floor=0.0), 25.0).trip
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tiny = acceleration_run(ramped(5e-324, 0.0), 25.0).trip
        assert pack_vehicle(ramped(5e-324, 0.0)).params["p_rise"][0] == 1.0 / 1e-9
    np.testing.assert_array_equal(tiny.trajectory["v"], plain.trajectory["v"])


def test_a_run_held_below_its_speed_by_a_slow_rise_says_so() -> None:
    """Found by an audit: a run the power rise limit keeps below the speed within the 600 s of
    an acceleration run said only "does not reach". Closed form: from 0 without resistances at
    p = Pmax·t/τ, ½·M·v² = ηT·Pmax·t²/(2τ), so at 600 s with τ = 600 s and 10 t: 73.5 m/s."""
    from tractive.errors import InfeasibleError

    slow = ramped(600.0, 0.0, empty_mass="10000 kg", line_speed="500 km/h")
    v600 = np.sqrt(ETA * P_MAX * 600.0 / 10000.0)
    assert v600 == pytest.approx(73.48, abs=0.01)
    with pytest.raises(
        InfeasibleError, match=r"within 600 s \(it reaches 26[45]\.\d km/h.*power rise"
    ):
        acceleration_run(slow, 100.0)


def test_braking_is_not_limited_and_the_ledger_closes() -> None:
    """The limit holds traction only: a regenerating vehicle braking from 20 m/s to rest
    (its power before the braking 0, so the limit's cap is tiny) regenerates as without it;
    on UDDS the ledger closes to 1e-9 with the limit (a battery car and an engine car)."""
    trace = T.DriveCycle(
        time=np.array([0.0, 20.0]), speed=np.array([20.0, 0.0]), grade=np.zeros(2), name="stop"
    )
    kw = dict(regeneration_share=1.0, regeneration_efficiency=0.8)
    slow = T.follow_cycle(ramped(600.0, 0.0, **kw), trace, dt=0.5)
    plain = T.follow_cycle(ramped(power_rise_time=None, power_rise_floor=0.0, **kw), trace,
                           dt=0.5)  # fmt: skip
    assert slow.ledger.regenerated_energy > 0.0
    assert slow.ledger.regenerated_energy == plain.ledger.regenerated_energy
    for name in ("bev-car", "car"):
        trip = T.follow_cycle(T.preset(name).replace(power_rise_time=4.0), "udds")
        assert trip.ledger.relative_residual <= 1e-9


def output_power_within_the_limit(trip: T.Trip, dt: float) -> tuple[bool, int]:
    """Recomputed from the recorded steps (NumPy, independent of the kernels): each step's
    output power FT·v̄/ηT against max(the step before's + Pmax·dt/τ, floor·Pmax), Pmax the
    packed one (a parallel hybrid's engine + motor), from rest; returns (every step within it
    to 1e-9, steps where it binds). The steps that cross a grade change are left out: the
    kernels decide braking or traction on the step's first grade (power_rise_cap)."""
    r = trip.trajectory
    rec = pack_vehicle(trip.vehicle).params[0]
    p_max = float(rec["pmax"])
    ddt = np.diff(r["t"])
    p = r["ft"][1:] * np.diff(r["s"]) / np.where(ddt > 0, ddt, 1.0) / r["eta"][1:]
    cap = np.maximum(np.append(0.0, p[:-1]) + p_max * rec["p_rise"] * dt, rec["p_floor"] * p_max)
    tol = 1e-9 * p_max
    # a row holds the grade its step started on: a step crossing a change is followed by a
    # row of another grade
    same_grade = np.append(np.diff(r["grade"])[1:] == 0.0, True)
    within = p[same_grade] <= cap[same_grade] + tol
    return bool(np.all(within)), int(np.sum((cap < p_max) & (p >= cap - tol)))


@pytest.mark.parametrize("name", ["car", "electric-bus"])
def test_route_trips_hold_the_limit_and_take_longer(name: str) -> None:
    """A route trip (the route kernel, engine-chain car and battery bus) holds every step's
    output power within the limit (recomputed from its records), the limit binds in the
    launches, the trip takes longer than without it, and its ledger closes (1e-9); a batch of
    route variants takes the rise time as a varied field, its first variant the single trip."""
    base = T.preset(name)
    veh = base.replace(power_rise_time=8.0)
    trip = T.simulate(veh, "demo-urban", dt=0.1)
    within, binding = output_power_within_the_limit(trip, 0.1)
    assert within and binding > 0
    assert trip.ledger.relative_residual <= 1e-9
    assert (
        trip.summary()["running_time_s"]
        > T.simulate(base, "demo-urban", dt=0.1).summary()["running_time_s"]
    )
    many = T.simulate_many(name, "demo-urban", dt=0.1, power_rise_time=np.array([8.0, 2.0]))
    assert many["running_time_s"].iloc[0] == pytest.approx(trip.summary()["running_time_s"])
    assert many["running_time_s"].iloc[0] > many["running_time_s"].iloc[1]


@pytest.mark.parametrize("name", ["bev-car", "hybrid-car", "series-hybrid-car", "petrol-car"])
def test_drive_cycles_hold_the_limit(name: str) -> None:
    """On US06 (hard accelerations) the output power of a battery car, a parallel and a series
    hybrid (their own loops) and an engine car stays within the limit at every step
    (recomputed from the records, with the packed Pmax: a parallel hybrid's engine + motor)
    and the limit binds at some; a batch of the same vehicles gives the single runs."""
    veh = T.preset(name).replace(power_rise_time=8.0, power_rise_floor=0.05)
    trip = T.follow_cycle(veh, "us06", dt=0.5)
    within, binding = output_power_within_the_limit(trip, 0.5)
    assert within and binding > 0
    many = T.follow_cycle_many([veh, veh.replace(power_rise_time=None, power_rise_floor=0.0)],
                               "us06", dt=0.5)  # fmt: skip
    assert many["traction_energy_kwh"].iloc[0] == pytest.approx(
        trip.ledger.traction_energy / 3.6e6, rel=1e-12
    )
    assert many["running_time_s"].iloc[0] == pytest.approx(trip.summary()["running_time_s"])


def test_a_run_that_starts_moving_rises_from_the_power_that_held_its_speed() -> None:
    """A trip that starts at speed was cruising: on a constant-speed trace the limit, however
    slow, changes nothing (its first step may use the power that holds the speed), and a
    rolling start accelerates from that power: 80-120 km/h with the limit is slower than
    without, by less than a launch from rest from zero power would cost."""
    slow = T.preset("car").replace(power_rise_time=600.0)
    trace = T.DriveCycle(
        time=np.array([0.0, 60.0]), speed=np.array([20.0, 20.0]), grade=np.zeros(2), name="c"
    )
    held = T.follow_cycle(slow, trace, dt=0.5).trajectory["v"]
    np.testing.assert_array_equal(held, np.full(held.size, 20.0))
    car = T.preset("car")
    quick = acceleration_run(car, 120 / 3.6, from_speed=80 / 3.6, dt=0.05).time
    ramped_run = acceleration_run(car.replace(power_rise_time=4.0), 120 / 3.6, from_speed=80 / 3.6,
                                  dt=0.05)  # fmt: skip
    # slower, but by less than τ: the power starts from the cruise's, not from zero
    assert quick < ramped_run.time < quick + 4.0
    assert ramped_run.bands["power_rise_limited_fraction"].iloc[0] > 0.0


def test_route_trips_in_chunks_carry_the_limit_across_them() -> None:
    """A route trip run in chunks (a progress callback) carries the previous step's power
    across the chunks: the same records as in one chunk, to the bit."""
    veh = T.preset("electric-bus").replace(power_rise_time=8.0)
    one = T.simulate(veh, "demo-urban", dt=0.1).trajectory
    calls: list[float] = []
    chunked = T.simulate(veh, "demo-urban", dt=0.1, progress=lambda *a: calls.append(a[0]))
    assert len(calls) > 3
    for col in ("t", "s", "v", "ft"):
        np.testing.assert_array_equal(chunked.trajectory[col], one[col])


def test_the_microsimulation_refuses_the_limit() -> None:
    """The microsimulation does not model it: a class with the limit is refused naming the
    field (not run as a faster vehicle)."""
    veh = T.preset("car").replace(power_rise_time=4.0)
    sc = microsim.load_scenario("car-platoon")
    cls = dataclasses.replace(sc.classes[0], vehicle=veh)
    with pytest.raises(ParameterError, match="power_rise_time"):
        microsim.run(dataclasses.replace(sc, classes=(cls, *sc.classes[1:]), duration=10.0))


def test_a_value_just_beyond_its_bound_shows_the_digits_that_put_it_there() -> None:
    """Found by an audit: 600.0000001 s was refused as "(got 600 s)"."""
    with pytest.raises(ParameterError, match=r"must be <= 600 s \(got 600.0000001 s\)"):
        ramped(600.0000001)
    with pytest.raises(ParameterError, match=r"must be <= 600 s \(got 700 s\)"):
        ramped(700.0)


def test_floor_without_rise_time_is_refused() -> None:
    with pytest.raises(ParameterError, match="power_rise_floor"):
        ramped(power_rise_time=None, power_rise_floor=0.1)


@pytest.mark.parametrize("name", ["electric-bus", "petrol-car"])
def test_the_kernels_match_their_uncompiled_source_with_the_limit(name: str) -> None:
    """Reference: the same kernel sources run uncompiled (``tractive.reference.load()``). With
    the limit and its floor, a route trip (a battery bus with regeneration, an engine car) and
    UDDS followed at dt = 1 s agree in every recorded row, the final state (the last step's
    output power included), the ledger and the phase totals (1e-9)."""
    from tractive import reference
    from tractive.drive import cycle_kernel, route_kernel
    from tractive.drive.options import DriverOptions

    veh = T.preset(name).replace(power_rise_time=6.0, power_rise_floor=0.1)
    vr = pack_vehicle(veh)
    drv = R.pack_driver(DriverOptions())
    reference.load()  # the uncompiled modules, registered under *_reference
    ref_route = sys.modules["tractive.drive.route_kernel_reference"]
    ref_cycle = sys.modules["tractive.drive.cycle_kernel_reference"]
    samples = R.pack_cycle(T.cycle_preset("udds"))
    route_args = (*vr, drv, *R.pack_route(T.route_preset("demo-urban")), 0.1)
    cycle_args = (*vr, drv, samples, 1.0)
    for entry, args, n, kernels in (
        ("route_chunk", route_args, 60_000, (route_kernel, ref_route)),
        ("cycle_chunk", cycle_args, 1_500, (cycle_kernel, ref_cycle)),
    ):
        out = []
        for mod in kernels:
            run, led, acc = R.new_runs(1, 0.0)
            traj = np.zeros(n, dtype=R.TRAJ)
            k = getattr(mod, entry)(*args, run, led, acc, traj, n)
            assert k < n
            state = np.array([float(run[f][0]) for f in R.RUN.names or ()])
            out.append((R.as_floats(traj[:k], R.NREC), state, R.as_floats(led, R.NLEDGER),
                        R.as_floats(acc, R.NACC)))  # fmt: skip
        for c, r in zip(*out, strict=True):
            np.testing.assert_allclose(c, r, rtol=1e-9, atol=1e-9)
        assert out[0][1][list(R.RUN.names or ()).index("p_out")] >= 0.0
