"""Validation of the physics kernel (:mod:`tractive.kernel`) against independent references.

* closed forms of seed Eq. 2.2 (constant force, constant power without resistances),
* a high-accuracy ODE solution (``scipy.integrate.solve_ivp``, DOP853) with resistances and grade,
* the kernel's own uncompiled source (:func:`tractive.reference.load`), step by step,
* the energy balance of seed §2.4.2 (property test with hypothesis).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

import tractive as T
from tractive import kernel as K
from tractive import reference
from tractive.drive.options import DriverOptions
from tractive.drive.route_kernel import has_powertrain
from tractive.physics import records as R
from tractive.physics.forces import max_grade

G = K.G
NO_CURVE = np.zeros(0)
HUGE_DEMAND = 1e9  # m/s²: "full traction", far above any traction limit


# ---- helpers ---------------------------------------------------------------------------------
def _vehicle(**kw: float) -> T.Vehicle:
    base: dict[str, float] = dict(
        empty_mass=1000.0,
        rotating_mass_factor=0.1,
        max_power=1e8,
        max_tractive_force=5000.0,
        drive="all",  # adhesion (2·Mtot·g) far above the force limit: the limit tested binds
        adhesion_coefficient=2.0,
        transmission_efficiency=1.0,
        rolling_coefficient=0.0,
        rolling_coefficient_quadratic=0.0,
        drag_coefficient=0.0,
        line_speed=150.0,
    )
    base.update(kw)
    return T.Vehicle(name="test", **base)


def _row(veh: T.Vehicle, scheme: str = "exact") -> dict:
    """The fields of the vehicle's VEHICLE record (a dict the tests may change) with the
    position-update scheme (``euler``)."""
    rec = R.pack_vehicles(veh.kernel_fields(), 1, [veh]).params[0]
    return {
        **dict(zip(R.VEHICLE.names, rec.item(), strict=True)),
        "euler": scheme == "euler",
        "wind": 0.0,
    }


def _integrate(
    p: dict, veh: T.Vehicle, v0: float, dt: float, t_end: float, grade: float = 0.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Full traction (huge demanded acceleration) with the physics step (K.step) from v0 for
    t_end s; ``p`` from :func:`_row`."""
    sv, se = veh.stage_arrays()
    ph = K.Phys(*(p[f] for f in K.Phys._fields))
    cosa = 1.0 / math.sqrt(1.0 + grade * grade)
    sina = grade * cosa
    n = round(t_end / dt)
    v = np.empty(n + 1)
    s = np.empty(n + 1)
    v[0], s[0] = v0, 0.0
    for k in range(n):
        eta, fcap = K.traction_limits(sv, se, sv.size, p["fmax"], NO_CURVE, NO_CURVE, 0, v[k])
        v1, ds, dtu, *_ = K.step(ph, eta, fcap, v[k], HUGE_DEMAND, False, cosa, sina, dt, 0.0)
        assert dtu == dt
        v[k + 1] = v1
        s[k + 1] = s[k] + ds
    return np.arange(n + 1) * dt, v, s


# ---- 1. constant force -----------------------------------------------------------------------
@pytest.mark.parametrize("dt", [0.5, 0.1, 0.013])
def test_constant_force_matches_closed_form_exact_scheme(dt: float) -> None:
    """Reference: closed form of ME·dv/dt = F (no resistance, flat, force limit binds):
    v(t) = F·t/ME, s(t) = F·t²/(2·ME). The mean-speed scheme is exact at any dt."""
    veh = _vehicle()
    p = _row(veh)
    t, v, s = _integrate(p, veh, 0.0, dt, 30.0)
    a = 5000.0 / veh.equivalent_mass
    np.testing.assert_allclose(v, a * t, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(s, 0.5 * a * t**2, rtol=1e-12, atol=1e-12)


def test_constant_force_euler_position_error_is_first_order_closed_form() -> None:
    """Reference: closed form s(t) = F·t²/(2·ME). The seed's Euler update s += v(k)·TS lags
    by exactly a·t·dt/2 (sum of a·k·dt² over k < n), so the error halves when dt halves."""
    veh = _vehicle()
    p = _row(veh, "euler")
    a = 5000.0 / veh.equivalent_mass
    errors = []
    for dt in (0.4, 0.2, 0.1, 0.05):
        t, v, s = _integrate(p, veh, 0.0, dt, 20.0)
        np.testing.assert_allclose(v, a * t, rtol=1e-12, atol=1e-12)  # speed still exact
        err = 0.5 * a * t**2 - s
        np.testing.assert_allclose(err, 0.5 * a * t * dt, rtol=1e-9, atol=1e-9)
        errors.append(err[-1])
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    np.testing.assert_allclose(ratios, 2.0, rtol=1e-9)


# ---- 2. constant power -----------------------------------------------------------------------
@pytest.mark.parametrize(("v0", "dt"), [(0.0, 1.0), (0.0, 0.1), (2.0, 0.37), (5.0, 0.05)])
def test_constant_power_matches_closed_form_v2(v0: float, dt: float) -> None:
    """Reference: closed form of ME·v·dv/dt = ηT·P without resistances:
    v(t)² = v0² + 2·ηT·P·t/ME. The kernel's power-limited step (work ηT·P·dt per step) is exact
    at any dt, also from rest (no P/v singularity)."""
    veh = _vehicle(max_power=150e3, transmission_efficiency=0.9, max_tractive_force=1e7)
    p = _row(veh)
    p["fmax"] = 1e15  # force limit never binds
    p["adh_mu0"] = p["adh_k"] = 1e15  # nor adhesion
    t, v, _ = _integrate(p, veh, v0, dt, 40.0)
    closed = np.sqrt(v0**2 + 2.0 * 0.9 * 150e3 * t / veh.equivalent_mass)
    np.testing.assert_allclose(v, closed, rtol=1e-12, atol=1e-12)


def test_constant_power_position_converges_second_order_to_closed_form() -> None:
    """Reference: s(t) = ME/(3·ηT·P)·[(v0² + c·t)^{3/2} − v0³], c = 2·ηT·P/ME (integral of the
    closed-form v(t)). The speed is exact, the mean-speed position is a trapezoidal rule on a
    smooth v(t): the position error falls ~4x per halving of dt (measured 3.96, 3.99, 4.00;
    max error 3.0e-3 m at dt = 0.1 s over the 30 s run)."""
    veh = _vehicle(
        empty_mass=10_000.0, max_power=150e3, transmission_efficiency=0.9, max_tractive_force=1e7
    )
    p = _row(veh)
    p["fmax"] = 1e15
    v0 = 3.0
    c = 2.0 * 0.9 * 150e3 / veh.equivalent_mass
    errors = []
    for dt in (0.4, 0.2, 0.1, 0.05):
        t, _, s = _integrate(p, veh, v0, dt, 30.0)
        exact = ((v0**2 + c * t) ** 1.5 - v0**3) * 2.0 / (3.0 * c)
        errors.append(np.abs(s - exact).max())
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all((ratios > 3.9) & (ratios < 4.1)), ratios
    assert errors[2] < 4e-3


# ---- 3. resistances and grade vs solve_ivp ---------------------------------------------------
R0, KQ, CX, AREA, RHO, GRADE, PMAX, ETA, FMAX = 0.010, 1e-5, 0.6, 8.0, 1.25, 0.03, 200e3, 0.95, 50e3


@pytest.fixture(scope="module")
def ivp_case() -> dict[str, object]:
    """A 16.5 t bus from 1 m/s for 60 s at full traction on +3 %: kernel runs at several dt and
    the DOP853 reference (rtol = atol = 1e-10) sampled every 2 s (a multiple of every dt)."""
    veh = _vehicle(
        empty_mass=16500.0,
        max_power=PMAX,
        max_tractive_force=FMAX,
        transmission_efficiency=ETA,
        rolling_coefficient=R0,
        rolling_coefficient_quadratic=KQ,
        drag_coefficient=CX,
        frontal_area=AREA,
        air_density=RHO,
    )
    m, me = veh.total_mass, veh.equivalent_mass
    cosa = 1.0 / math.sqrt(1.0 + GRADE**2)
    sina = GRADE * cosa

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        v = y[0]
        ft = min(FMAX, ETA * PMAX / v)
        fr = (R0 + KQ * v * v) * m * G * cosa + 0.5 * CX * RHO * AREA * v * v
        return [(ft - fr - m * G * sina) / me, v]

    t_eval = np.arange(0.0, 60.0 + 1e-9, 2.0)
    sol = solve_ivp(rhs, (0.0, 60.0), [1.0, 0.0], method="DOP853", rtol=1e-10, atol=1e-10,
                    t_eval=t_eval)  # fmt: skip
    assert sol.success
    p = _row(veh)
    errors = {}
    for dt in (0.5, 0.4, 0.25, 0.2, 0.1, 0.08, 0.05, 0.02, 0.01):
        t, v, s = _integrate(p, veh, 1.0, dt, 60.0, GRADE)
        idx = np.round(t_eval / dt).astype(int)
        assert np.allclose(t[idx], t_eval)
        errors[dt] = (np.abs(v[idx] - sol.y[0]).max(), np.abs(s[idx] - sol.y[1]).max())
    return {"errors": errors, "sol": sol}


def test_full_traction_reference_is_self_consistent(ivp_case: dict[str, object]) -> None:
    """Reference check: the DOP853 solution is mechanically plausible — it passes the power
    switch ηT·P/Fmax = 3.8 m/s and stays below the equilibrium speed (seed §2.2.3)."""
    sol = ivp_case["sol"]
    v = sol.y[0]  # type: ignore[attr-defined]
    assert v[0] == 1.0 and np.all(np.diff(v) > 0)
    assert 15.0 < v[-1] < 25.0


def test_full_traction_converges_to_solve_ivp(ivp_case: dict[str, object]) -> None:
    """Reference: scipy solve_ivp (DOP853, rtol = atol = 1e-10) of
    ME·dv/dt = min(Fmax, ηT·P/v) − (r0 + k·v²)·M·g·cos α − ½·cx·ρ·S·v² − M·g·sin α, ds/dt = v.

    The kernel holds the resistances at the step's mean speed and the power over the step at
    ηT·P (work-exact): second order. The one step that crosses the switch from the force to
    the power limit (3.8 m/s) has a local error of order dt² wherever the switch falls in it,
    so err/dt² scatters with the grid. Measured (max over t = 0, 2, ..., 60 s) for dt from
    0.5 to 0.01 s: speed err/dt² 0.008-0.10 m/s³, position 0.10-0.99 m/s²;
    the first-order scheme of the start-of-step resistances had 1.7e-3 m/s at dt = 0.1 s
    (here 6.2e-4) and 1.6e-4 at 0.01 s (here 2.2e-6). Bounds: 0.15·dt² m/s and 1.5·dt² m.
    """
    errors: dict[float, tuple[float, float]] = ivp_case["errors"]  # type: ignore[assignment]
    for dt, (ev, es) in errors.items():
        assert ev <= 0.15 * dt * dt, (dt, ev)
        assert es <= 1.5 * dt * dt, (dt, es)


def test_full_traction_error_at_small_dt_is_bounded(ivp_case: dict[str, object]) -> None:
    """Reference: solve_ivp as above. At dt = 0.01 s the speed error is 2.2e-6 m/s and the
    position error 1.6e-5 m (measured; the start-of-step resistances gave 1.6e-4 m/s and
    7.9e-3 m): bounds 1e-5 m/s and 1e-4 m (1e-5 % of the 960 m run), far above the reference's
    own error (~2e-8 m/s vs Radau)."""
    errors: dict[float, tuple[float, float]] = ivp_case["errors"]  # type: ignore[assignment]
    ev, es = errors[0.01]
    assert ev <= 1e-5 and es <= 1e-4


# ---- 4. compiled kernel vs its pure-Python reference -----------------------------------------
def _route_args(veh: T.Vehicle, rt: T.Route, dt: float, opts: DriverOptions) -> tuple:
    vr = R.pack_vehicle(veh)
    return (*vr, R.pack_driver(opts), *R.pack_route(rt), dt)


def _run_route(
    mod: object, args: tuple, nmax: int, entry: str = "route_chunk"
) -> tuple[np.ndarray, ...]:
    run, led, acc = R.new_runs(1, 0.0)
    traj = np.zeros(nmax, dtype=R.TRAJ)
    k = getattr(mod, entry)(*args, run, led, acc, traj, nmax)
    assert k < nmax
    return _floats(traj[:k], run, led, acc)


def _floats(traj: np.ndarray, run: np.ndarray, led: np.ndarray, acc: np.ndarray) -> tuple:
    """Records as float arrays (RUN field by field) for comparison."""
    state = np.array([float(run[name][0]) for name in R.RUN.names])
    return (R.as_floats(traj, R.NREC), state, R.as_floats(led, R.NLEDGER),
            R.as_floats(acc, R.NACC))  # fmt: skip


def _hilly_route() -> T.Route:
    return T.Route(
        length=2400.0,
        grade_positions=[0.0, 400.0, 900.0, 1500.0, 2000.0],
        grades=[0.0, 0.05, -0.06, 0.02, -0.03],
        limit_positions=[0.0, 700.0, 1700.0],
        speed_limits=[60 / 3.6, 40 / 3.6, 70 / 3.6],
        stop_positions=[0.0, 1100.0, 2400.0],
        dwell_times=[0.0, 15.0, 0.0],
        name="hilly",
    )


def _assert_same(compiled: tuple[np.ndarray, ...], ref: tuple[np.ndarray, ...]) -> None:
    for c, r in zip(compiled, ref, strict=True):
        assert c.shape == r.shape
        np.testing.assert_allclose(c, r, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize(
    ("vehicle", "route", "opts"),
    [
        ("electric-bus", "demo-urban", DriverOptions()),
        ("electric-bus", "hilly", DriverOptions(coast_distance=400.0)),
        ("tram", "hilly", DriverOptions(coast_distance=250.0, scheme="euler")),
    ],
)
def test_route_run_matches_pure_python_reference(
    vehicle: str, route: str, opts: DriverOptions
) -> None:
    """Reference: the same kernel source run uncompiled (tractive.reference.load()). Every
    recorded row, the final state, the ledger and the phase totals agree (in practice bit for
    bit) for regeneration, coasting, dwell, lower limits and both schemes."""
    veh = T.preset(vehicle)
    if vehicle == "electric-bus":
        assert veh.regeneration_share > 0
    rt = _hilly_route() if route == "hilly" else T.route_preset(route)
    args = _route_args(veh, rt, 0.1, opts)
    compiled = _run_route(K, args, 40_000)
    ref = _run_route(reference.load(), args, 40_000)
    _assert_same(compiled, ref)
    # the chain's own loop (route_chunk_chain, what simulate() runs for these vehicles):
    # against its reference, and bit for bit the general loop's result
    assert not has_powertrain(args[0])
    chain = _run_route(K, args, 40_000, "route_chunk_chain")
    _assert_same(chain, _run_route(reference.load(), args, 40_000, "route_chunk_chain"))
    for c, g in zip(chain, compiled, strict=True):
        np.testing.assert_array_equal(c, g)
    phases = set(compiled[0][:, K.R_PHASE].astype(int))
    assert {K.PH_ACCEL, K.PH_CRUISE, K.PH_BRAKE, K.PH_DWELL} <= phases
    if opts.coast_distance > 0:
        assert K.PH_COAST in phases


@pytest.mark.parametrize("dt", [1.0, 0.3])
def test_cycle_run_matches_pure_python_reference(dt: float) -> None:
    """Reference: the uncompiled kernel source. UDDS followed by the electric bus (it cannot
    follow every sample, so the infeasible branch is exercised too): rows, state, ledger and
    phase totals agree."""
    veh = T.preset("electric-bus")
    cyc = T.cycle_preset("udds")
    vr = R.pack_vehicle(veh)
    samples = R.pack_cycle(cyc)
    args = (*vr, R.pack_driver(DriverOptions()), samples, dt)
    n = int(np.ceil(samples["t"][-1] / dt)) + 2
    out = []
    for mod in (K, reference.load()):
        run, led, acc = R.new_runs(1, float(cyc.speed[0]))
        traj = np.zeros(n, dtype=R.TRAJ)
        k = mod.cycle_chunk(*args, run, led, acc, traj, n)
        out.append(_floats(traj[:k], run, led, acc))
    _assert_same(out[0], out[1])
    assert out[0][1][K.S_MISSED] > 0  # some samples infeasible
    assert out[0][1][K.S_T] == pytest.approx(samples["t"][-1])


# ---- braking curve ---------------------------------------------------------------------------
def _braking_distance_numeric(v: float, vj: float, a0: float, dec: float, jerk: float) -> float:
    """Distance to slow from v to vj: a(t) falls from a0 at rate ``jerk`` to −dec, then stays;
    integrated in closed form piece by piece (cubic during the ramp, root found by bisection)."""
    a0 = max(a0, -dec)
    tau = (a0 + dec) / jerk

    def vel(t: float) -> float:
        return v + a0 * t - 0.5 * jerk * t * t

    def pos(t: float) -> float:
        return v * t + 0.5 * a0 * t * t - jerk * t**3 / 6.0

    # the speed first rises (a0 > 0), then falls; find the first t in [0, tau] where vel = vj
    t_peak = max(a0 / jerk, 0.0)
    if tau > t_peak and vel(tau) <= vj:
        lo, hi = min(t_peak, tau), tau
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if vel(mid) > vj else (lo, mid)
        return pos(hi)
    v_after = vel(tau)
    return pos(tau) + (v_after**2 - vj**2) / (2.0 * dec)


@pytest.mark.parametrize(
    ("v", "vj", "a0", "dec", "jerk"),
    [
        (10.0, 0.0, 1.0, 1.2, 1.0),
        (13.9, 8.33, 0.0, 1.2, 1.0),
        (3.0, 0.0, 0.0, 1.0, 1.0),
        (20.0, 0.0, -0.5, 1.0, 0.7),
        (5.0, 0.0, -2.0, 1.0, 1.0),  # already braking harder than dec
    ],
)
def test_braking_distance_matches_piecewise_closed_form(
    v: float, vj: float, a0: float, dec: float, jerk: float
) -> None:
    """Reference: piecewise closed-form integration of a jerk-limited braking manoeuvre
    (cubic s(t) over the ramp, then constant deceleration)."""
    ref = _braking_distance_numeric(v, vj, a0, dec, jerk)
    assert K._braking_distance(v, vj, a0, dec, jerk) == pytest.approx(ref, rel=1e-9, abs=1e-9)


@pytest.mark.parametrize(
    ("v", "vj", "a0", "dec", "jerk"),
    [
        (0.5, 0.0, 0.0, 1.2, 0.3),  # kernel: -1.20 m, true: 0.609 m
        (1.66, 0.0, 1.185, 1.94, 0.456),  # kernel: 14.74 m, true: 14.97 m
    ],
)
def test_braking_distance_when_stopping_within_jerk_ramp_matches_closed_form(
    v: float, vj: float, a0: float, dec: float, jerk: float
) -> None:
    """Reference: piecewise closed-form integration, the target speed being reached while the
    deceleration is still ramping up (slow approach, small jerk limit)."""
    ref = _braking_distance_numeric(v, vj, a0, dec, jerk)
    assert K._braking_distance(v, vj, a0, dec, jerk) == pytest.approx(ref, rel=1e-6, abs=1e-6)


# ---- 5. energy balance (property test) -------------------------------------------------------
@st.composite
def _vehicle_and_route(draw: st.DrawFn) -> tuple[T.Vehicle, T.Route]:
    mass = draw(st.floats(800.0, 40_000.0))
    dec = draw(st.floats(0.5, 2.0))
    veh = T.Vehicle(
        name="random",
        empty_mass=mass,
        max_power=mass * draw(st.floats(5.0, 40.0)),  # 5-40 W/kg
        rolling_coefficient=draw(st.floats(0.002, 0.015)),
        rolling_coefficient_quadratic=draw(st.sampled_from([0.0, 1e-5])),
        drag_coefficient=draw(st.floats(0.2, 0.8)),
        frontal_area=draw(st.floats(2.0, 10.0)),
        regeneration_share=draw(st.floats(0.0, 1.0)),
        regeneration_efficiency=draw(st.floats(0.0, 0.9)),
        auxiliary_power=draw(st.floats(0.0, 20e3)),
        comfort_acceleration=draw(st.floats(0.3, 2.0)),
        service_deceleration=dec,
        emergency_deceleration=max(3.0, 1.5 * dec),
        comfort_jerk=draw(st.floats(0.3, 3.0)),
        line_speed=draw(st.floats(10.0, 40.0)),
    )
    grade = draw(st.floats(-0.06, 0.06))
    assume(grade < 0.8 * max_grade(veh))  # climbable with margin
    rt = T.Route.simple(
        draw(st.floats(300.0, 3000.0)),
        grade=grade,
        speed_limit=draw(st.floats(20.0, 100.0)) / 3.6,
    )
    return veh, rt


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_vehicle_and_route())
def test_energy_balance_closes_and_trip_ends_at_stop_property(
    case: tuple[T.Vehicle, T.Route],
) -> None:
    """Reference: the energy balance of seed §2.4.2, WT = ΔWK + ΔWP + WR + WB + WEB, which the
    mean-speed scheme satisfies to rounding; and the route geometry (ends at rest exactly at the
    final stop, never above min(VL, limit)); and a separate simulate_many run. Ran with 1500
    examples while writing this test (all passed)."""
    veh, rt = case
    trip = T.simulate(veh, rt, 0.1)
    assert trip.status == "ok"
    assert trip.ledger.relative_residual <= 1e-9
    assert abs(trip.distance - rt.length) <= 0.1
    assert trip.stop_error <= 0.1
    assert trip.records[-1, K.R_V] == 0.0
    df = trip.to_pandas()
    assert (df["speed_mps"] - df["speed_limit_mps"]).max() <= 1e-9
    # the batch kernel (no records, steady cruise taken in one step) gives the same trip
    row = T.simulate_many([veh], rt, 0.1).iloc[0]
    assert row["running_time_s"] == pytest.approx(trip.running_time, rel=1e-9)
    assert row["traction_energy_kwh"] * 3.6e6 == pytest.approx(
        trip.ledger.traction_energy, rel=1e-9, abs=1e-6
    )


def test_euler_scheme_residual_matches_closed_form() -> None:
    """Reference: closed form of the Euler scheme's energy defect. With ds = v0·dt the works sum
    to ΣF·v0·dt while ΔWK = ΣF·(v0 + Δv/2)·dt, so WT − (ΔWK + ΔWP + WR + WB + WEB) = −½·ME·ΣΔv².
    Measured on demo-urban with the electric bus: relative residual ≈ 8e-3 at dt = 0.1 s, 4e-3 at
    0.05 s (first order), against ≈ 1e-14 with the default scheme."""
    residuals = []
    for dt in (0.1, 0.05):
        trip = T.simulate("electric-bus", "demo-urban", dt, scheme="euler")
        dv = np.diff(trip.records[:, K.R_V])
        expected = -0.5 * trip.vehicle.equivalent_mass * np.sum(dv * dv)
        assert trip.ledger.balance_residual == pytest.approx(expected, rel=1e-6)
        residuals.append(trip.ledger.relative_residual)
    assert residuals[0] > 1e-3
    assert 1.8 < residuals[0] / residuals[1] < 2.2
    exact = T.simulate("electric-bus", "demo-urban", 0.1)
    assert exact.ledger.relative_residual < 1e-12


def test_a_stop_is_a_stop_not_a_creep_at_rounding_speed():
    """A braking step that rounding leaves at +1e-16 m/s ends at rest: no step of a UDDS run
    moves at 0 < v < 1e-6 m/s, and a 1-ulp change of the mass moves the energy by rounding
    only (it moved a BEV's wall energy by 0.3 % through a creep with traction held against
    rolling resistance, EPA 2022 Audi e-tron 55 Sportback)."""
    for name in ("car", "bev-car"):
        veh = T.preset(name)
        trip = T.follow_cycle(veh, "udds")
        v = trip.to_pandas()["speed_mps"].to_numpy()
        assert not np.any((v > 0) & (v < 1e-6)), name
        m = veh.empty_mass
        e = [
            T.follow_cycle(veh.replace(empty_mass=x), "udds").ledger.traction_energy
            for x in (np.nextafter(m, 0.0), m, np.nextafter(m, np.inf))
        ]
        assert max(e) - min(e) <= 1e-9 * e[1], name
