"""EPA label adjustment (drive.labels) against the rule's equations and published pairs."""

import pytest

from tractive.drive.labels import label_electric, label_fuel_per_distance, label_mpg
from tractive.errors import ParameterError

L_PER_GAL = 3.785411784
KM_PER_MI = 1.609344


def test_derived_five_cycle_equations():
    """Reference: 40 CFR 600.210-08(a)(2): city 1/(0.003259 + 1.1805/FTP), highway
    1/(0.001376 + 1.3466/HFET); e.g. 30 mpg unadjusted city is 23.47 mpg on the label and 40
    mpg highway is 28.54 mpg."""
    assert label_mpg(30.0, "city") == pytest.approx(1 / (0.003259 + 1.1805 / 30))
    assert label_mpg(30.0, "city") == pytest.approx(23.47, abs=0.005)
    assert label_mpg(40.0, "highway") == pytest.approx(28.54, abs=0.005)


def test_litres_per_100_km_round_trip():
    """The label of a consumption in L/100 km is the label mpg converted back."""
    l100 = 8.0
    gal_per_mile_per_unit = KM_PER_MI / 100 / L_PER_GAL  # gal/mi of 1 L/100 km
    mpg = 1 / (l100 * gal_per_mile_per_unit)
    expect = 1 / (label_mpg(mpg, "city") * gal_per_mile_per_unit)
    assert label_fuel_per_distance(l100, "city", gal_per_mile_per_unit) == pytest.approx(expect)
    assert label_fuel_per_distance(l100, "city", gal_per_mile_per_unit) > l100


def test_electric_factor_and_bad_input():
    assert label_electric(0.21) == pytest.approx(0.3)
    with pytest.raises(ParameterError):
        label_mpg(-3, "city")
    with pytest.raises(ParameterError):
        label_mpg(30, "combined")  # type: ignore[arg-type]


def test_cycle_trips_carry_the_label_values():
    """UDDS (city) and HWFET (highway) trips of an engine car and a BEV get the label values
    computed from their own unadjusted results; other cycles get none."""
    import tractive as T
    from tractive.drive.labels import epa_label

    s = T.follow_cycle("petrol-car", "udds").summary()
    lab = epa_label(s, "udds")
    assert lab["label_fuel_mpg_us"] == pytest.approx(label_mpg(s["fuel_mpg_us"], "city"))
    assert lab["label_fuel_l_per_100km"] == pytest.approx(
        235.214583 / lab["label_fuel_mpg_us"], rel=1e-6
    )  # 235.2146 (L/100 km)·mpg
    e = T.follow_cycle("bev-car", "hwfet").summary()
    assert epa_label(e, "hwfet") == {
        "label_energy_wall_kwh_per_100km": pytest.approx(e["energy_wall_kwh_per_100km"] / 0.7)
    }
    assert epa_label(s, "wltc") == {}


def test_the_label_applies_to_the_test_trace_itself_only():
    """Found by an audit: the EPA label was chosen by the cycle's name, so a user's graded trace
    saved as ``hwfet.csv`` got a highway label (19.4 mpg), as did a run against a head wind or
    one that missed the trace. The label equations are fits to the test: the built-in trace,
    level, still air, followed (status ok)."""
    import numpy as np

    import tractive as tv
    from tractive.drive.cycles import DriveCycle, cycle_preset
    from tractive.drive.report import trip_report

    def labelled(*args, **kw):
        return "epa_label" in trip_report(tv.follow_cycle(*args, dt=1.0, **kw))

    u = cycle_preset("udds")
    assert labelled("petrol-car", "udds") and labelled("bev-car", "hwfet")
    assert not labelled("petrol-car", "udds", head_wind=5.0)
    graded = DriveCycle(time=u.time, speed=u.speed, grade=np.full(u.time.size, 0.03), name="hwfet")
    assert not labelled("petrol-car", graded)
    same = DriveCycle(time=u.time, speed=u.speed, grade=np.zeros(u.time.size), name="udds")
    assert labelled("petrol-car", same)  # the same trace from a file: the same test
    assert not labelled("urban-bus", "udds")  # no engine map: no label either way
