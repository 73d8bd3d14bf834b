"""Plausibility warnings (issue "Trustworthy answers"): values far outside what real vehicles of
their kind have warn; every built-in preset and scenario class is inside the ranges."""

import warnings

import pytest

import tractive as tv
from tractive import microsim as ms
from tractive.errors import PlausibilityWarning
from tractive.plausibility import ranges


def test_presets_and_scenarios_are_plausible():
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlausibilityWarning)
        for name in tv.preset_names():
            tv.preset(name).replace()  # re-validated from the fields the file gives
        for name in ms.scenario_names():
            ms.load_scenario(name)


def test_unit_mistakes_warn_with_the_range():
    """The issue's example: 85 (meant kW) and 130 (meant km/h) as SI numbers."""
    with pytest.warns(PlausibilityWarning) as rec:
        tv.Vehicle(name="my-car", empty_mass="1.3 t", max_power=85, line_speed=130)
    msgs = [str(w.message) for w in rec]
    lo, hi = ranges()["road"]["power_per_mass_w_per_kg"]
    assert any("W/kg" in m and f"{lo:g}-{hi:g} W/kg" in m for m in msgs)
    assert any("468 km/h" in m for m in msgs)  # 130 m/s · 3.6


def test_each_kind_has_its_own_range():
    """A 30 t vehicle is plausible as a tram but not as a bicycle."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlausibilityWarning)
        tv.Vehicle(category="rail", empty_mass="30 t", max_power="400 kW", line_speed="70 km/h")
    with pytest.warns(PlausibilityWarning, match="empty_mass"):
        tv.Vehicle(category="bicycle", empty_mass="30 t", max_power="400 W", line_speed="20 km/h")


def test_vehicle_class_warns_and_takes_units():
    car = tv.preset("car")
    c = ms.VehicleClass("car", car, reaction_time="800 ms", min_gap="2 m", entry_speed="36 km/h")
    assert (c.TE, c.min_gap, c.entry_speed) == pytest.approx((0.8, 2.0, 10.0))
    with pytest.warns(PlausibilityWarning, match="reaction_time"):
        ms.VehicleClass("slow", car, reaction_time=10.0)


def test_demand_flow_in_veh_per_s_by_mistake_warns():
    """``flow = 900`` in a scenario is 900 veh/s (SI), far above any lane: a warning."""
    with pytest.warns(PlausibilityWarning, match=r"demand\.flow: 3.24e\+06 veh/h"):
        ms.Demand(kind="flow", flow=900.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlausibilityWarning)
        ms.Demand(kind="flow", flow="900 veh/h")


def test_a_battery_that_cannot_deliver_what_its_drive_draws_warns():
    """A pack of resistance R delivers at most Voc²/4R: the energy-cell default resistance of
    the hybrid-car's small pack (3.4 Ω at 211 V: 3.3 kW) cannot feed its 53 kW motor, and the
    warning says so and what to give; the preset's own resistance (0.033 Ω) does not warn."""
    hy = tv.preset("hybrid-car")
    fields = hy.model_dump(exclude_unset=True)
    battery = hy.battery.model_dump(exclude_unset=True)
    battery.pop("resistance")
    with pytest.warns(PlausibilityWarning) as rec:
        tv.Vehicle(**{**fields, "battery": battery})
    msg = " ".join(str(w.message) for w in rec)
    assert "the default battery.resistance" in msg and "at most Voc²/4R = 3.3" in msg
    assert "give the pack's own resistance" in msg
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlausibilityWarning)
        tv.Vehicle(**fields)
    v, r = hy.battery.nominal_voltage, 0.033
    assert v * v / (4 * r) > hy.max_power / hy.transmission_efficiency  # the closed form holds


@pytest.mark.parametrize(
    ("engine", "match"),
    [
        ({"efficiency_map": [[0, 0.1], [0.5, 1e-300], [1, 0.3]]}, r"efficiency of 1e-300 above"),
        ({"efficiency_map": [[0, 0.01], [0.5, 0.02], [1, 0.02]]}, r"map peak: 0.02 is far"),
        ({"willans_efficiency": 0.9, "friction_torque": 10, "gear_ratios": [3, 2]}, "willans"),
    ],
)
def test_an_engine_that_burns_absurd_fuel_warns(engine, match):
    """An engine map with a point of efficiency 1e-300 asks for 1e300 times the work in fuel: a
    warning naming the field (found by a fuzz: before, the trip's status was "ok" without a
    word); every engine of FASTSim 3.1's resources and the presets stays silent (above)."""
    fields = tv.preset("petrol-car").model_dump(exclude_unset=True)
    with pytest.warns(PlausibilityWarning, match=match):
        tv.Vehicle(**{**fields, "engine": engine})


def test_the_fastsim_engines_are_plausible():
    """The engine maps of FASTSim 3.1's resources (Fusion, Pacifica with 0 at zero power,
    Prius, Sonata) are inside the engine ranges (the Prius's 1000 kW battery limit, FASTSim's
    "no limit", warns of its own)."""
    from pathlib import Path

    from tractive.io.importers import import_fastsim

    here = Path(__file__).parent / "data" / "fastsim"
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always", PlausibilityWarning)
        for name in ("2012_Ford_Fusion", "2026_Chrysler_Pacifica_Select", "2016_TOYOTA_Prius_Two",
                     "2021_Hyundai_Sonata_Hybrid_Blue_thrml"):  # fmt: skip
            import_fastsim(here / f"{name}.yaml")
    assert not [w for w in rec if "engine" in str(w.message)]


def test_a_transmission_efficiency_far_below_any_drivetrain_warns():
    """Found by a fuzz: transmission_efficiency = 1e-30 gave a tank energy of 8e29 kWh with
    status ok and no word; now a warning (the range: data/plausibility.toml, drivetrain)."""
    with pytest.warns(PlausibilityWarning, match="transmission_efficiency: 1e-30 is far below"):
        tv.preset("electric-bus").replace(transmission_efficiency=1e-30)


def test_an_implausible_air_density_is_named_not_the_drag_area_it_gives():
    """Found by a fuzz: the hybrid-car (road load A, B, C) with air_density = 1e-30 warned
    about a drag area of 8e29 m², C/(½ρ), although C fixes the drag; the warning now names
    the density (range: data/plausibility.toml, air) and only it."""
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always", PlausibilityWarning)
        tv.preset("hybrid-car").replace(air_density=1e-30)
    msgs = [str(w.message) for w in rec]
    assert len(msgs) == 1 and "air_density: 1e-30 kg/m³ is far outside" in msgs[0]


def test_a_road_load_of_zero_or_far_below_any_car_warns():
    """Found by an audit: a vehicle of zero road load (an EPA row with A = B = C = 0) raised no
    plausibility warning. ``road_load_findings``: F(80 km/h)/(Mtot·g) below 0.003 (about half
    a 40 t truck's 0.007 on the best tyres, data/plausibility.toml) warns. The lowest car of
    the 2022 EPA list, the Lucid Air Dream P, (34.19 + 0.1331·49.71 + 0.01444·49.71²) lbf /
    5500 lb = 0.0140, does not; 0 N and 40 N for a 1.5 t car (40/(1500·9.80665) = 0.00272) do;
    a train is not checked."""
    from tractive.plausibility import road_load_findings

    lb, lbf, v = 0.45359237, 4.4482216152605, 80 / 3.6 / 0.44704
    lucid = (34.19 + 0.1331 * v + 0.01444 * v**2) * lbf
    assert lucid / (5500 * lb * 9.80665) == pytest.approx(0.0140, abs=1e-4)
    assert road_load_findings("road", 5500 * lb, lucid) == []
    assert road_load_findings("road", 1500.0, 0.0)[0].startswith("road load: 0 N at 80 km/h")
    assert "0.00272 of the weight" in road_load_findings("road", 1500.0, 40.0)[0]
    assert road_load_findings("rail", 400e3, 0.0) == []
    assert ranges()["road"]["road_load_per_weight_min"] == 0.003
