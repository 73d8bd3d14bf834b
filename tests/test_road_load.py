"""Road load given as coast-down coefficients A, B, C (F = A + B·v + C·v² on flat ground).

References: the unit definitions (1 lbf = 4.4482216152605 N, 1 mph = 0.44704 m/s, exact by
definition), a high-accuracy ODE solution of the coast-down ME·dv/dt = −(A + B·v + C·v²)
(``scipy.integrate.solve_ivp``, rtol 1e-10), the NumPy law :func:`forces.road_load` (the kernel's
formula is tested against it) and the energy balance of seed §2.4.2.
"""

from __future__ import annotations

import itertools
import math
import tomllib

import numpy as np
import pytest
from conftest import assert_mean_speed_law
from scipy.integrate import solve_ivp

import tractive as T
from tractive import kernel as K
from tractive import reference
from tractive.errors import ParameterError
from tractive.physics import forces as F
from tractive.physics import records as R

LBF = 4.4482216152605  # N
MPH = 0.44704  # m/s
# a mid-size car from its EPA test-car-list style coefficients
A_LBF, B_LBF, C_LBF = 30.0, 0.25, 0.018


def _car(**kw: object) -> T.Vehicle:
    base: dict[str, object] = dict(
        name="coast-down car",
        empty_mass="1600 kg",
        max_power="150 kW",
        transmission_efficiency=1.0,
        line_speed="150 km/h",
        road_load_a=f"{A_LBF} lbf",
        road_load_b=f"{B_LBF} lbf/mph",
        road_load_c=f"{C_LBF} lbf/mph**2",
    )
    base.update(kw)
    return T.Vehicle(**base)  # type: ignore[arg-type]


def _phys(veh: T.Vehicle) -> tuple:
    """The step's view (K.Phys) of the vehicle's packed VEHICLE record (mean-speed scheme)."""
    rec = R.pack_vehicle(veh).params[0]
    p = {**dict(zip(R.VEHICLE.names, rec.item(), strict=True)), "euler": False, "wind": 0.0}
    return K.Phys(*(p[f] for f in K.Phys._fields))


def test_lbf_mph_units_parse_to_si() -> None:
    v = _car()
    assert v.road_load_a == pytest.approx(A_LBF * LBF, rel=1e-14)
    assert v.road_load_b == pytest.approx(B_LBF * LBF / MPH, rel=1e-14)
    assert v.road_load_c == pytest.approx(C_LBF * LBF / MPH**2, rel=1e-14)
    si = _car(road_load_a=133.4, road_load_b="5 N*s/m", road_load_c="0.4 kg/m")
    assert (si.road_load_a, si.road_load_b, si.road_load_c) == (133.4, 5.0, 0.4)
    assert si.drag_area == pytest.approx(0.4 / (0.5 * 1.25))


def test_abc_and_physical_resistance_do_not_mix() -> None:
    with pytest.raises(ParameterError) as exc:
        _car(drag_coefficient=0.3)
    assert exc.value.field == "drag_coefficient"
    with pytest.raises(ParameterError) as exc:
        _car(rolling_coefficient=0.01, frontal_area=2.2)
    assert exc.value.field == "rolling_coefficient"
    assert "frontal_area" in str(exc.value)
    with pytest.raises(ParameterError) as exc:
        _car(frontal_area=6.0)  # even at the default value: it would be ignored silently
    assert exc.value.field == "frontal_area"
    with pytest.raises(ParameterError) as exc:
        _car(road_load_c=None)
    assert exc.value.field == "road_load_c"
    # replace() keeps which fields were given (the others stay unset defaults)
    assert T.preset("car").replace(passengers=3).model_fields_set == T.preset(
        "car"
    ).model_fields_set | {"passengers"}
    # copies and files keep one description
    v = _car()
    assert v.replace(passengers=2).road_load_a == v.road_load_a
    assert "drag_coefficient" not in v.to_toml()
    back = T.Vehicle.from_dict(tomllib.loads(v.to_toml()))
    assert back == v


def test_default_vehicles_pack_as_before() -> None:
    rec = R.pack_vehicle(T.preset("electric-bus")).params[0]
    assert rec["road_a"] == 0.0 and rec["road_b"] == 0.0
    veh = T.preset("electric-bus")
    assert rec["drag"] == 0.5 * veh.air_density * veh.drag_coefficient * veh.frontal_area
    abc = R.pack_vehicle(_car()).params[0]
    assert (abc["r0"], abc["k"]) == (0.0, 0.0)
    assert abc["drag"] == _car().road_load_c


@pytest.mark.parametrize("grade", [0.0, 0.04, -0.07])
def test_kernel_resistance_is_the_numpy_law(grade: float) -> None:
    veh = _car()
    ph = _phys(veh)
    cosa = 1.0 / math.sqrt(1.0 + grade * grade)
    v = np.array([0.0, 1.0, 13.9, 27.8, 40.0])
    froll, fair = F.road_load(v, veh.road_load_a, veh.road_load_b, veh.road_load_c, grade)
    ref = reference.load()
    for i, vi in enumerate(v):
        r, a = K.resistance(ph, vi, ph.mtot * K.G, cosa, 0.0)
        assert r == pytest.approx(froll[i], rel=1e-14, abs=1e-12)
        assert a == pytest.approx(fair[i], rel=1e-14, abs=1e-12)
        assert ref.resistance(ph, vi, ph.mtot * K.G, cosa, 0.0) == (r, a)  # uncompiled source
    fr, fa = F.resistance_parts(veh, v, grade)
    np.testing.assert_allclose(fr + fa, F.vehicle_resistance(veh, v, grade))
    np.testing.assert_array_equal(fr, froll)
    # flat ground: exactly A + B·v + C·v²
    flat = F.vehicle_resistance(veh, v)
    a_, b_, c_ = veh.road_load_a, veh.road_load_b, veh.road_load_c
    np.testing.assert_allclose(flat, a_ + b_ * v + c_ * v * v, rtol=1e-14)


def _coast(veh: T.Vehicle, v0: float, dt: float, t_end: float) -> np.ndarray:
    ph = _phys(veh)
    n = round(t_end / dt)
    v = np.empty(n + 1)
    v[0] = v0
    for k in range(n):
        v[k + 1] = K.step(ph, 1.0, 1e9, v[k], 0.0, True, 1.0, 0.0, dt, 0.0)[0]
    return v


def test_coast_down_matches_solve_ivp_second_order() -> None:
    """Brakes off from 100 km/h on flat ground: the speed trace against
    ME·dv/dt = −(A + B·v + C·v²) solved with rtol 1e-10. A coasting step holds the forces of
    its mean speed predicted from those at the start speed (Heun's predictor-corrector in v),
    so the error is second order in dt: it falls 4× per halving (measured 4.00, 4.00)."""
    veh = _car()
    a_, b_, c_, me = veh.road_load_a, veh.road_load_b, veh.road_load_c, veh.equivalent_mass
    v0, t_end = 100 / 3.6, 60.0
    t = np.linspace(0.0, t_end, 61)
    sol = solve_ivp(
        lambda _t, y: [-(a_ + b_ * y[0] + c_ * y[0] ** 2) / me],
        (0.0, t_end),
        [v0],
        method="DOP853",
        rtol=1e-10,
        atol=1e-12,
        t_eval=t,
    )
    errs = []
    for dt in (0.1, 0.05, 0.025):
        v = _coast(veh, v0, dt, t_end)
        errs.append(float(np.max(np.abs(v[:: round(1.0 / dt)] - sol.y[0]))))
    assert errs[0] < 1e-4  # m/s after a minute of coasting from 27.8 m/s
    for e1, e2 in itertools.pairwise(errs):
        assert e1 / e2 == pytest.approx(4.0, rel=0.05)
    # the deceleration at 100 km/h is the coast-down force: a sanity figure (~0.3 m/s²)
    assert 0.2 < (v0 - sol.y[0][1]) < 0.5


def test_trip_with_abc_closes_the_ledger_and_books_terms() -> None:
    veh = _car()
    rt = T.Route.simple(3000.0, grade=0.03, speed_limit=90 / 3.6)
    trip = T.simulate(veh, rt, 0.1)
    assert trip.status == "ok"
    assert trip.ledger.relative_residual <= 1e-9
    df = trip.to_pandas()
    v = df["speed_mps"].to_numpy()
    cosa = 1.0 / math.sqrt(1.0 + 0.03**2)
    assert trip.ledger.friction_energy > 0
    # the forces recorded per step: C·v² and A·cos α + B·v at the step's mean speed (as the
    # route driver predicts it from the previous step's acceleration)
    rows = trip.records
    v, acc = rows[:, K.R_V], rows[:, K.R_A]
    air = lambda u: veh.road_load_c * u * u  # noqa: E731
    assert_mean_speed_law(v, rows[:, K.R_FAIR], air, accel=acc, dt=0.1)
    law = lambda u: veh.road_load_a * cosa + veh.road_load_b * u  # noqa: E731
    assert_mean_speed_law(v, rows[:, K.R_FROLL], law, accel=acc, dt=0.1)
    assert v.max() <= 90 / 3.6 + 1e-9
    # the batch kernel gives the same trip
    row = T.simulate_many([veh], rt, 0.1).iloc[0]
    assert row["running_time_s"] == pytest.approx(trip.running_time, rel=1e-9)


def test_equilibrium_speed_and_max_grade_use_the_same_law() -> None:
    veh = _car()
    vmax = T.equilibrium_speed(veh, 0.02)
    ft = float(F.vehicle_traction_force(veh, vmax))
    fr = float(F.vehicle_resistance(veh, vmax, 0.02) + F.gravity_force(veh.total_mass, 0.02))
    assert ft == pytest.approx(fr, rel=1e-8)
    g = T.max_grade(veh)
    cosa = 1.0 / math.sqrt(1.0 + g * g)
    f0 = float(F.vehicle_traction_force(veh, 0.0, g))
    assert f0 == pytest.approx(veh.road_load_a * cosa + veh.total_mass * K.G * g * cosa)


def test_batches_vary_the_coefficients() -> None:
    veh = _car()
    rt = T.Route.simple(2000.0, speed_limit=80 / 3.6)
    c = np.array([0.3, 0.45, 0.6])
    tab = T.simulate_many(
        veh,
        rt,
        0.2,
        road_load_a=[veh.road_load_a] * 3,
        road_load_b=[veh.road_load_b] * 3,
        road_load_c=c,
    )
    e = tab["traction_energy_kwh"].to_numpy()
    assert np.all(np.diff(e) > 0)
    one = T.simulate(veh.replace(road_load_c=0.45), rt, 0.2)
    assert e[1] * 3.6e6 == pytest.approx(one.ledger.traction_energy, rel=1e-9)
    # a list mixing a coast-down car with a physical one packs row by row
    mixed = T.simulate_many([veh, T.preset("electric-bus")], rt, 0.2)
    assert mixed.iloc[0]["traction_energy_kwh"] == pytest.approx(
        T.simulate(veh, rt, 0.2).ledger.traction_energy / 3.6e6, rel=1e-9
    )


def test_vehicle_file_with_coast_down_coefficients(tmp_path) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "car.toml"
    path.write_text(
        'name = "car"\nempty_mass = "1600 kg"\nmax_power = "150 kW"\nline_speed = "150 km/h"\n'
        f'road_load_a = "{A_LBF} lbf"\nroad_load_b = "{B_LBF} lbf/mph"\n'
        f'road_load_c = "{C_LBF} lbf/mph^2"\n',
        encoding="utf-8",
    )
    v = T.load_vehicle(str(path))
    assert v.road_load_c == pytest.approx(C_LBF * LBF / MPH**2, rel=1e-14)
    path.write_text(path.read_text(encoding="utf-8") + "frontal_area = 2.3\n", encoding="utf-8")
    with pytest.raises(ParameterError, match="frontal_area"):
        T.load_vehicle(str(path))


def test_negative_b_allowed_while_road_load_stays_positive():
    """EPA target coefficients may have B < 0 (e.g. 2022 Hyundai Kona Electric: A 24.859 lbf,
    B -0.20036 lbf/mph, C 0.023656 lbf/mph², EPA 22-tstcar.csv); allowed while A + B·v + C·v²
    >= 0 for all v, i.e. B >= -2·sqrt(A·C)."""
    v = _car(
        road_load_a="24.859 lbf", road_load_b="-0.20036 lbf/mph", road_load_c="0.023656 lbf/mph**2"
    )
    assert v.road_load_b == pytest.approx(-0.20036 * LBF / MPH, rel=1e-14)
    speeds = np.linspace(0, 60, 601)
    f = v.road_load_a + v.road_load_b * speeds + v.road_load_c * speeds**2
    assert f.min() > 0
    with pytest.raises(ParameterError) as exc:
        _car(road_load_a="10 lbf", road_load_b="-2 lbf/mph", road_load_c="0.02 lbf/mph**2")
    assert exc.value.field == "road_load_b"
    assert "B >= -2·sqrt(A·C)" in str(exc.value)
