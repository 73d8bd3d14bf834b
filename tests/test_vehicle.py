"""Vehicle model (seed §2.1): derived masses, validation, TOML round trip."""

import pytest

from tractive.constants import STANDARD_GRAVITY
from tractive.errors import ParameterError, UnknownPresetError
from tractive.physics.vehicle import (
    Vehicle,
    load_vehicle,
    preset,
)


def base(**kw):
    data = dict(empty_mass="10 t", max_power="200 kW", line_speed="60 km/h")
    data.update(kw)
    return Vehicle(**data)


def test_masses_follow_seed_definitions():
    v = base(passengers=40, passenger_mass=75, cargo_mass=500, rotating_mass_factor=0.2)
    assert v.payload_mass == 40 * 75 + 500  # Mpay = Npax·Mpax (+ cargo)
    assert v.total_mass == 10000 + 3500  # Mtot = MV + Mpay
    assert v.equivalent_mass == pytest.approx(1.2 * 13500)  # ME = (1 + λ)·Mtot


def test_units_are_parsed():
    v = base()
    assert v.empty_mass == 10000.0
    assert v.max_power == 200000.0
    assert v.line_speed == pytest.approx(60 / 3.6)


def test_default_force_limit_is_adhesion():
    """Without a motor force limit the start is limited by adhesion: a road vehicle with the
    defaults (front drive, μ 0.8, 59 % on the driven axle, h/L 0.53/2.6) gets
    μ·W·s/(1 + μ·h/L) (the closed form of FASTSim's traction limit)."""
    v = base()
    mu, s, x = 0.8, 0.59, 0.53 / 2.6
    assert v.tractive_force_limit == pytest.approx(mu * s * 10000 * STANDARD_GRAVITY / (1 + mu * x))
    assert base(max_tractive_force="30 kN").tractive_force_limit == 30000  # motor force binds


@pytest.mark.parametrize(
    ("kw", "field", "text"),
    [
        ({"empty_mass": -5}, "empty_mass", "must be > 0 kg (got -5 kg)"),
        ({"transmission_efficiency": 1.2}, "transmission_efficiency", "must be <= 1 (got 1.2)"),
        ({"rolling_coefficient": -0.1}, "rolling_coefficient", "must be >= 0 (got -0.1)"),
        ({"aggressiveness": 2}, "aggressiveness", "must be <= 1 (got 2)"),
        ({"empty_mass": "12 m"}, "empty_mass", "wrong dimension"),
        ({"passengers": 50, "capacity_passengers": 40}, "passengers", "capacity_passengers"),
        ({"service_deceleration": 4, "emergency_deceleration": 3}, "emergency_deceleration", ">="),
        ({"colour": "red"}, "colour", "unknown key"),
        ({"line_sped": 10}, "line_sped", "did you mean 'line_speed'?"),
        # a bool is not a number: pydantic alone reads True as 1 (kg, passenger)
        ({"empty_mass": True}, "empty_mass", "expected a quantity in kg, got True"),
        ({"passengers": True}, "passengers", "expected a whole number, got True"),
        ({"axles": False}, "axles", "expected a whole number, got False"),
        # NaN is no size: not "must be <= 5 (got nan)"
        ({"drag_coefficient": float("nan")}, "drag_coefficient", "must be a finite number"),
        ({"empty_mass": float("nan")}, "empty_mass", "must be a finite number (got nan)"),
    ],
)
def test_bad_input_names_field_and_range(kw, field, text):
    with pytest.raises(ParameterError) as info:
        base(**kw)
    msg = str(info.value)
    assert field in msg and text in msg
    assert "\n" not in msg


def test_stages_and_curve_validation():
    v = base(transmission_stages=[{"from": "0 km/h", "efficiency": 0.6}, ("20 km/h", 0.85)])
    assert v.transmission_stages == ((0.0, 0.6), (pytest.approx(20 / 3.6), 0.85))
    with pytest.raises(ParameterError, match="first stage"):
        base(transmission_stages=[("5 km/h", 0.6)])
    with pytest.raises(ParameterError, match="increase"):
        base(transmission_stages=[(0, 0.6), (5, 0.7), (3, 0.8)])
    with pytest.raises(ParameterError, match="tractive_effort_curve"):
        base(tractive_effort_curve=[(0, 1000)])


def test_toml_round_trip(tmp_path):
    v = base(
        passengers=12,
        transmission_stages=[(0, 0.6), (5, 0.85)],
        tractive_effort_curve=[(0, 50e3), (10, 20e3)],
    )
    path = tmp_path / "v.toml"
    v.to_toml(path)
    w = Vehicle.from_toml(path)
    assert w == v
    assert load_vehicle(str(path)) == v


def test_toml_error_names_file(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('empty_mass = "-3 t"\nmax_power = "1 kW"\nline_speed = 10\n')
    with pytest.raises(ParameterError, match=r"bad.toml, line 1: empty_mass"):
        Vehicle.from_toml(path)
    with pytest.raises(ParameterError, match="file not found"):
        Vehicle.from_toml(tmp_path / "none.toml")


def test_unknown_preset_lists_choices():
    with pytest.raises(UnknownPresetError, match=r"choose one of .*electric-bus"):
        preset("hovercraft")


def test_replace_validates():
    v = preset("electric-bus")
    assert v.with_passengers(10).passengers == 10
    with pytest.raises(ParameterError, match="passengers"):
        v.with_passengers(10_000)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"axles": 4}, "axles"),
        ({"adhesion_coefficient": 0.7, "surface": "wet"}, "surface"),
        ({"regeneration_share": 1.0, "regeneration_efficiency": 1.0}, "regeneration_share"),
        ({"transmission_efficiency": 0.3,
          "transmission_stages": [{"from": "0 km/h", "efficiency": 0.9}]},
         "transmission_efficiency"),
    ],
)  # fmt: skip
def test_keys_that_do_nothing_or_contradict_are_refused(change, field):
    """Found by an audit: each was accepted and ignored (axles without a per-axle Davis term,
    a surface beside the coefficient that replaces it, a stage table beside the efficiency it
    replaces) or gave a wrong number (a petrol car "regenerated" into its fuel tank)."""
    base = preset("car")  # petrol, no battery
    with pytest.raises(ParameterError, match=rf"^{field}:"):
        base.replace(**change)


def test_a_chain_of_another_carrier_is_refused():
    """A diesel bus with the grid chain was costed as grid electricity."""
    import tractive as tv

    bus = preset("urban-bus").replace(energy_chain="grid-thermal")
    with pytest.raises(ParameterError, match=r"^energy_chain: 'grid-thermal' is a chain of"):
        tv.simulate(bus, "demo-urban").summary()


def test_a_written_vehicle_with_a_coefficient_or_stages_loads_again(tmp_path):
    """``to_toml`` leaves out the keys the coefficient and the stages replace."""
    for v in (preset("urban-bus"), preset("car").replace(adhesion_coefficient=0.7)):
        path = tmp_path / f"{v.name}.toml"
        v.to_toml(path)
        again = Vehicle.from_toml(path)
        assert again.stage_arrays()[1].tolist() == v.stage_arrays()[1].tolist()
        assert again.adhesion == v.adhesion


def test_keys_at_their_defaults_beside_the_ones_that_replace_them_load():
    """Found by a review: files written before (``to_toml`` wrote every key, the FASTSim
    importer gives a coefficient) hold ``surface = "dry"`` beside ``adhesion_coefficient``
    and the default efficiency beside stages; at their defaults they are accepted."""
    car = preset("car")
    assert car.replace(adhesion_coefficient=0.7, surface="dry").adhesion_coefficient == 0.7
    stages = [{"from": "0 km/h", "efficiency": 0.9}]
    assert car.replace(transmission_efficiency=0.9, transmission_stages=stages).stage_arrays()
