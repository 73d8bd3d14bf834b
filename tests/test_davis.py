"""Davis coefficients for trains (issue "Real vehicles", item 2): per mass, per axle and the
aerodynamic term, against Davis's published formula, in the NumPy law and in the kernels."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import assert_mean_speed_law

import tractive as T
from tractive.errors import ParameterError
from tractive.physics import forces as F

LBF = 4.4482216152605  # N
MPH = 0.44704  # m/s
SHORT_TON = 907.18474  # kg


def _car(**kw):
    """A 70 short-ton freight car of 4 axles with Davis's 1926 coefficients (lead car, 85 ft²)."""
    data = dict(
        name="davis-car",
        category="rail",
        empty_mass=f"{70 * SHORT_TON} kg",
        max_power="2 MW",
        line_speed="100 km/h",
        axles=4,
        davis_a_per_mass="1.3 lbf/ton",
        davis_a_per_axle="29 lbf",
        davis_b_per_mass="0.045 lbf/(ton*mph)",
        davis_c=f"{0.0005 * 85} lbf/mph^2",
    )
    data.update(kw)
    return T.Vehicle(**data)


def test_davis_formula_in_us_units():
    """Reference: W. J. Davis (1926), R = 1.3·W + 29·n + 0.045·W·V + 0.0005·Af·V² lbf with W
    in short tons, n axles, V in mi/h, Af in ft² (pint's ``ton`` is the short ton)."""
    veh = _car()
    mph = np.linspace(0, 60, 13)
    froll, fair = F.resistance_parts(veh, mph * MPH)
    davis = 1.3 * 70 + 29 * 4 + 0.045 * 70 * mph + 0.0005 * 85 * mph**2
    np.testing.assert_allclose((froll + fair) / LBF, davis, rtol=1e-12)
    assert veh.drag_area == pytest.approx(0.0005 * 85 * LBF / MPH**2 / (0.5 * veh.air_density))


def test_per_mass_terms_follow_the_load():
    """A and B grow with the mass on board (per-mass terms), the per-axle term does not."""
    empty = _car()
    loaded = _car(cargo_mass=f"{30 * SHORT_TON} kg")
    a0, b0, c0 = empty.road_load_coefficients
    a1, b1, c1 = loaded.road_load_coefficients
    assert a1 - a0 == pytest.approx(1.3 * 30 * LBF)
    assert b1 / b0 == pytest.approx(100 / 70)
    assert c1 == c0


def test_kernel_books_the_davis_resistance():
    """Reference: the NumPy law at each step's mean speed: the trip kernel's rolling and air
    forces of a Davis train on a flat line are A + B·v and C·v², also in a batch of loads."""
    veh = _car()
    trip = T.simulate(veh, T.Route.simple(3000.0, speed_limit=80 / 3.6), dt=0.5)
    r = trip.to_pandas()
    v = r["speed_mps"].to_numpy()
    a, b, c = veh.road_load_coefficients
    acc = r["acceleration_mps2"]
    assert_mean_speed_law(v, r["rolling_resistance_n"], lambda u: a + b * u, accel=acc, dt=0.5)
    assert_mean_speed_law(v, r["air_drag_n"], lambda u: c * u * u, accel=acc, dt=0.5)
    heavy = veh.replace(cargo_mass=20000.0)
    tab = T.simulate_many([veh, heavy], T.Route.simple(3000.0, speed_limit=80 / 3.6), 0.5)
    one = T.simulate(heavy, T.Route.simple(3000.0, speed_limit=80 / 3.6), 0.5).summary()
    assert tab["rolling_energy_kwh"].iloc[1] == pytest.approx(one["rolling_energy_kwh"], rel=1e-12)


def test_davis_mixing_and_missing_axles_are_refused():
    with pytest.raises(ParameterError) as exc:
        _car(drag_coefficient=0.8)
    assert exc.value.field == "drag_coefficient"
    with pytest.raises(ParameterError) as exc:
        _car(road_load_a=100.0, road_load_b=1.0, road_load_c=1.0)
    assert exc.value.field.startswith("road_load")
    with pytest.raises(ParameterError) as exc:
        _car(axles=None)
    assert exc.value.field == "axles"


def test_davis_vehicle_toml_round_trip(tmp_path):
    veh = _car()
    path = tmp_path / "car.toml"
    veh.to_toml(path)
    back = T.Vehicle.from_toml(path)
    assert back.road_load_coefficients == pytest.approx(veh.road_load_coefficients, rel=1e-12)


def test_davis_without_a_constant_term_is_refused():
    with pytest.raises(ParameterError) as exc:
        T.Vehicle(
            name="x", category="rail", empty_mass="50 t", max_power="1 MW", line_speed="100 km/h",
            davis_c=5.0,
        )  # fmt: skip
    assert exc.value.field == "davis_a_per_mass"
