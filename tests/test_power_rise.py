"""The power rise limit (``power_rise_time``, ``power_rise_floor``): NREL FASTSim's transient
limit in the cycle follower (tractive.drive.cycle_kernel, ``_kernel_common.power_rise_cap``):
the power at the drive's output in a step at most max(the step before's + Pmax·Δt/τ,
floor·Pmax); braking is not limited; route trips and the microsimulation refuse it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import tractive as T
from tractive import microsim
from tractive.drive.accel import acceleration_run
from tractive.errors import ParameterError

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


def test_route_trips_and_the_microsimulation_refuse_the_limit() -> None:
    """Only the cycle follower models it: a route trip, a batch of route variants and a
    microsimulation class with the limit are refused naming the field (not run faster)."""
    veh = T.preset("car").replace(power_rise_time=4.0)
    with pytest.raises(ParameterError, match="power_rise_time"):
        T.simulate(veh, "demo-urban")
    with pytest.raises(ParameterError, match="power_rise_time"):
        T.simulate_many("car", "demo-urban", power_rise_time=np.array([4.0, 6.0]))
    sc = microsim.load_scenario("car-platoon")
    cls = dataclasses.replace(sc.classes[0], vehicle=veh)
    with pytest.raises(ParameterError, match="power_rise_time"):
        microsim.run(dataclasses.replace(sc, classes=(cls, *sc.classes[1:]), duration=10.0))


def test_floor_without_rise_time_is_refused() -> None:
    with pytest.raises(ParameterError, match="power_rise_floor"):
        ramped(power_rise_time=None, power_rise_floor=0.1)
