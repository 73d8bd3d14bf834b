"""Head and tail wind in the air drag (issue "Real vehicles", item 2, optional wind)."""

from __future__ import annotations

from functools import partial

import pytest
from conftest import assert_mean_speed_law

import tractive as T
from tractive.physics import forces as F


def test_air_drag_with_wind_closed_form():
    """Reference: Fair = ½·cx·ρ·S·(v + w)·|v + w|: a head wind adds, a tail wind faster than
    the vehicle pushes (negative drag)."""
    assert float(F.air_drag(20.0, 0.3, 2.0, 1.25, head_wind=5.0)) == pytest.approx(
        0.5 * 0.3 * 1.25 * 2.0 * 25.0**2
    )
    assert float(F.air_drag(2.0, 0.3, 2.0, 1.25, head_wind=-5.0)) == pytest.approx(
        -0.5 * 0.3 * 1.25 * 2.0 * 9.0
    )
    froll, fair = F.road_load(20.0, 100.0, 2.0, 0.4, 0.0, head_wind=-4.0)
    assert (float(froll), float(fair)) == pytest.approx((140.0, 0.4 * 16.0**2))


def test_kernels_use_the_wind_and_no_wind_is_unchanged():
    """Reference: the NumPy law at each step's mean speed; with w = 0 the trip is the same
    bit for bit as without the option."""
    car = T.preset("car")
    calm = T.follow_cycle(car, "hwfet", dt=1.0)
    zero = T.follow_cycle(car, "hwfet", dt=1.0, head_wind=0.0)
    assert calm.summary() == zero.summary()
    windy = T.follow_cycle(car, "hwfet", dt=1.0, head_wind="20 km/h")
    r = windy.to_pandas()
    law = partial(F.air_drag, drag_coefficient=car.drag_coefficient,
                  frontal_area=car.frontal_area, air_density=car.air_density,
                  head_wind=20 / 3.6)  # fmt: skip
    assert_mean_speed_law(r["speed_mps"], r["air_drag_n"], law)
    assert windy.summary()["air_energy_kwh"] > calm.summary()["air_energy_kwh"]
    route = T.simulate(car, "demo-urban", head_wind="-3 m/s").summary()
    assert route["air_energy_kwh"] < T.simulate(car, "demo-urban").summary()["air_energy_kwh"]
    assert windy.ledger.relative_residual <= 1e-9


def test_head_wind_stronger_than_the_traction_at_rest_stalls_cleanly():
    """A head wind whose drag at rest exceeds the traction limit: the start fails with the
    status stalled (an InfeasibleError from simulate), never a crash."""
    bike = T.preset("bicycle")
    trip = T.simulate(bike, "demo-urban", head_wind=20.0, raise_on_stall=False)
    assert trip.status == "stalled"
    with pytest.raises(T.InfeasibleError):
        T.simulate(bike, "demo-urban", head_wind=20.0)
