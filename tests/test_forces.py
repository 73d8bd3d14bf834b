"""Static forces and equilibrium speed (seed §2.2) against closed forms."""

import numpy as np
import pytest

from tractive.constants import STANDARD_GRAVITY as G
from tractive.errors import InfeasibleError, ParameterError
from tractive.physics import forces as F
from tractive.physics.vehicle import Vehicle, preset


def veh(**kw):
    data = dict(
        empty_mass=10000.0,
        max_power=150e3,
        max_tractive_force=1e6,
        drive="all",  # adhesion 2·Mtot·g: far above the limits these tests look at
        adhesion_coefficient=2.0,
        line_speed=40.0,
        transmission_efficiency=0.8,
        rolling_coefficient=0.012,
        drag_coefficient=0.0,
        frontal_area=6.0,
    )
    data.update(kw)
    return Vehicle(**data)


def test_force_functions_match_seed_formulas():
    v = np.array([0.0, 5.0, 20.0])
    assert F.traction_force(v, 100e3, 0.9, 30e3).tolist() == [30e3, 18e3, 4.5e3]
    a = np.arctan(0.05)
    assert F.rolling_resistance(10.0, 1000, 0.01, 1e-4, 0.05) == pytest.approx(
        (0.01 + 1e-4 * 100) * 1000 * G * np.cos(a)
    )
    assert F.air_drag(10.0, 0.5, 8.0, 1.25) == pytest.approx(0.5 * 0.5 * 1.25 * 8 * 100)
    assert F.gravity_force(1000, 0.05) == pytest.approx(1000 * G * np.sin(a))
    assert F.gravity_force(1000, -0.05) < 0


@pytest.mark.parametrize("grade", [0.0, 0.02, 0.05, 0.10])
def test_equilibrium_matches_closed_form_without_drag(grade):
    """With FR constant, FT = ηP/v = Mg(r0 cos α + sin α) gives v = ηP / (Mg(r0 cos α + sin α))."""
    v = veh()
    a = np.arctan(grade)
    expected = 0.8 * 150e3 / (10000 * G * (0.012 * np.cos(a) + np.sin(a)))
    assert F.equilibrium_speed(v, grade) == pytest.approx(expected, rel=1e-9)


def test_equilibrium_with_air_drag_is_root_of_cubic():
    """Flat road: ηP/v = r0·M·g + ½cxρS·v² → c·v³ + r0·M·g·v − ηP = 0 (numpy.roots)."""
    v = veh(drag_coefficient=0.6, frontal_area=8.0)
    c = 0.5 * 0.6 * 1.25 * 8.0
    roots = np.roots([c, 0.0, 0.012 * 10000 * G, -0.8 * 150e3])
    real = roots[np.isreal(roots)].real
    expected = real[real > 0][0]
    got = F.equilibrium_speed(v, 0.0)
    assert got == pytest.approx(expected, rel=1e-9)
    assert abs(float(F.net_force(v, got, 0.0))) < 1e-5


def test_cap_at_line_speed_and_arrays():
    v = veh()
    out = F.equilibrium_speed(v, [0.0, 0.1], cap_at_line_speed=True)
    assert out.shape == (2,)
    assert out[0] == v.line_speed
    assert out[1] < v.line_speed


def test_unclimbable_grade_is_reported_not_nan():
    v = veh(max_tractive_force=20e3)
    g_max = F.max_grade(v)
    # at the steepest startable grade the traction limit equals rolling + gravity at v = 0
    a = np.arctan(g_max)
    assert 20e3 == pytest.approx(10000 * G * (0.012 * np.cos(a) + np.sin(a)), rel=1e-9)
    with pytest.raises(InfeasibleError, match=r"cannot climb 30.0 %.*steepest grade"):
        F.equilibrium_speed(v, 0.30)
    assert F.equilibrium_speed(v, [0.0, 0.30], on_infeasible="zero")[1] == 0.0
    with pytest.raises(ParameterError, match="grade"):
        F.equilibrium_speed(v, np.nan)


def test_transmission_stage_step_at_20_kmh():
    """Fig. 2.3: FT jumps at 20 km/h where the urban bus changes from hydraulic to fixed gears."""
    bus = preset("urban-bus")
    below, above = 20 / 3.6 - 1e-6, 20 / 3.6 + 1e-6
    eta = F.transmission_efficiency(bus, [below, above])
    assert eta[0] < eta[1]
    ft = F.vehicle_traction_force(bus, [below, above])
    assert ft[1] / ft[0] == pytest.approx(eta[1] / eta[0], rel=1e-6)


def test_effort_curve_caps_traction():
    v = veh(max_power=1e6, tractive_effort_curve=[(0.0, 50e3), (10.0, 10e3), (40.0, 2e3)])
    assert float(F.vehicle_traction_force(v, 5.0)) == pytest.approx(30e3)
    assert float(F.vehicle_traction_force(v, 0.0)) == pytest.approx(50e3)


def test_force_diagram_table():
    bus = preset("urban-bus")
    fd = F.force_diagram(bus, [0.0, 0.05, 0.10, 0.18])
    assert set(fd.table["grade_fraction"]) == {0.0, 0.05, 0.10, 0.18}
    eq = fd.equilibria.set_index("grade_fraction")
    # steeper grade, lower equilibrium speed
    assert eq["equilibrium_speed_mps"].is_monotonic_decreasing
    row = fd.table[fd.table["grade_fraction"] == 0.05]
    assert np.allclose(row["total_resistance_n"], row["resistance_n"] + row["gravity_force_n"])


def _top_speed_of_a_run(vehicle, seconds: float = 1500.0) -> float:
    """The speed a trip settles at after ``seconds`` behind an unreachable trace (300 km/h):
    an independent value of the equilibrium speed, from the trip kernel's step physics."""
    import tractive as tv
    from tractive.drive.cycles import DriveCycle

    t = np.arange(0.0, seconds + 1.0)
    trace = DriveCycle(time=t, speed=np.full(t.size, 300 / 3.6), grade=np.zeros(t.size))
    # dt 0.1 s: a step holds the battery's limit at the highest speed it can reach (v + a·dt)
    return float(tv.follow_cycle(vehicle, trace, dt=0.1).to_pandas()["speed_mps"].iloc[-1])


@pytest.mark.parametrize(
    ("vehicle", "change", "limit"),
    [
        ("bev-car", {"discharge_power": 30e3}, "battery"),
        ("hybrid-car", {}, "power"),
        ("series-hybrid-car", {}, "engine (generator)"),
        ("petrol-car", {}, "power"),
    ],
)
def test_equilibrium_speed_is_where_the_trip_settles(vehicle, change, limit):
    """Found by an audit: ``vmax`` took the max_power alone: a battery limited to 30 kW gave
    248.9 km/h "limited by power" (the run settles near 134 km/h), a parallel hybrid the
    motor's 53 kW (176 km/h, though its engine alone holds 194.7 km/h), an engine car's
    auxiliaries were not taken from the engine's power. Validation against the speed the
    trip kernel settles at behind an unreachable trace (its own step physics; the battery
    cars' state of charge stays within the pack over the run)."""
    base = preset(vehicle)
    v = base.replace(battery=base.battery.model_copy(update=change)) if change else base
    vmax, binds = F.equilibrium_speed(v, 0.0, with_limit=True)
    assert binds == limit
    assert _top_speed_of_a_run(v) == pytest.approx(vmax, rel=0.005)


@pytest.mark.parametrize(
    ("call", "field"),
    [
        (lambda: F.air_drag(10, 0.3, -2.2), "frontal_area"),
        (lambda: F.rolling_resistance(10, -1000, 0.01), "total_mass"),
        (lambda: F.traction_force(10, 1e5, 5.0), "transmission_efficiency"),
        (lambda: F.traction_force(-5, 1e5), "speed"),
        (lambda: F.traction_force(float("nan"), 1e5), "speed"),
        (lambda: F.gravity_force(-1.0, 0.05), "total_mass"),
        (lambda: F.gravity_force(1000.0, float("nan")), "grade"),
    ],
)
def test_the_force_laws_refuse_inputs_out_of_range(call, field):
    """Found by an audit: a negative area gave a negative drag, an efficiency of 5 a five-fold
    traction, a negative or NaN speed inf."""
    with pytest.raises(ParameterError, match=rf"^{field}:"):
        call()


@pytest.mark.parametrize("vehicle", ["hybrid-car", "series-hybrid-car", "bev-car", "petrol-car"])
def test_the_acceleration_bands_take_the_full_throttle_limits(vehicle):
    """Found by a review: the bands named the sustained limits, a hybrid's without its motor
    boost (series hybrid at 70 km/h: "engine (generator)" at 2539 N where the run gave 4003 N).
    Validation against the trip kernel's traction force at full throttle: within 1.5 %
    of the least transient limit (the run holds each step's forces at its mean speed)."""
    import tractive as tv

    veh = preset(vehicle)
    r = tv.acceleration_run(veh, "150 km/h").trip.to_pandas()
    for kmh in (30.0, 70.0, 120.0):
        i = int(np.argmax(r["speed_kmh"].to_numpy() >= kmh))
        v, ft = float(r["speed_mps"].iloc[i - 1]), float(r["traction_force_n"].iloc[i])
        limit = min(F.traction_limit_parts(veh, v, 0.0, steady=False).values())
        assert ft == pytest.approx(float(limit), rel=0.015)


def test_an_equilibrium_without_traction_is_named_coasting():
    """Found by a new user's trial: a tram on -5 % reached 322 km/h "limited by effort curve",
    where its effort curve ends at about 71 km/h: the speed is the one at which the resistances
    alone balance the grade (checked here: Froll + Fair = M·g·sin α there), named so."""
    import math

    from tractive.physics.forces import COASTING, equilibrium_speed, resistance_parts

    tram = preset("tram")
    v, limit = equilibrium_speed(tram, -0.05, with_limit=True)
    assert limit == COASTING
    froll, fair = resistance_parts(tram, v, -0.05)
    downhill = tram.total_mass * G * math.sin(math.atan(0.05))
    assert float(froll + fair) == pytest.approx(downhill, rel=1e-6)
    assert equilibrium_speed(tram, 0.0, with_limit=True)[1] == "effort curve"
    assert equilibrium_speed(preset("car"), -0.05, with_limit=True)[1] == "power"
