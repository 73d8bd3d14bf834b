"""The motor/inverter efficiency map of ElectricDrive (tractive.physics.powertrain.MotorMap) and
its kernel (tractive.drive._kernel_common: drive_loss, battery_force, motor_force_limit).

Independent values: the loss model itself with the error bound of bilinear interpolation
derived below, the closed form of a constant efficiency, a brute-force search for the battery-
limited force on scipy's interpolation of the same table, the closed-form launch at the torque
limit, and FASTSim 3.1's own run of its 2022 Renault Zoe (tests/data/fastsim/)."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np
import pytest
from numba import njit
from test_electric_kernel import ev as electric_car

import tractive as T
from tractive import DriveCycle, Vehicle, follow_cycle, follow_cycle_many, simulate
from tractive.drive import _kernel_common as C
from tractive.errors import ParameterError
from tractive.io.importers import import_fastsim
from tractive.physics import records as R
from tractive.physics.motor_map import MAP_POWER, MAP_TABLE, MotorMap
from tractive.physics.powertrain import ElectricDrive

DATA = Path(__file__).parent / "data" / "fastsim"
ZOE = DATA / "2022_Renault_Zoe_ZE50_R135.yaml"
BOLT = DATA / "2020_Chevrolet_Bolt_EV_thrml.yaml"

I_GEAR, R_WHEEL = 9.0, 0.33  # gear ratio, wheel radius (m): F = T·i/r, ω = v·i/r
W_TOP = 48.0 * I_GEAR / R_WHEEL  # rad/s: 48 m/s at the wheel, above the line speed
T_TOP = 6.5e3 / 0.98 * R_WHEEL / I_GEAR  # N·m: above the 6 kN wheel-force limit


def ev(drive: dict | None = None, battery: dict | None = None, **kw: object) -> Vehicle:
    """The electric car of tests/test_electric_kernel.py with a 6 kN wheel-force limit."""
    return electric_car(drive, battery, **{"max_tractive_force": "6 kN", **kw})


def table_drive(speed, torque, eff, **kw) -> dict:
    return {"map": {"speed": list(speed), "torque": list(torque),
                    "efficiency": np.asarray(eff).tolist(), **kw},
            "gear_ratio": I_GEAR, "wheel_radius": f"{R_WHEEL} m"}  # fmt: skip


def loss_model_map(n_speed: int = 32, n_torque: int = 32) -> tuple[dict, np.ndarray, np.ndarray]:
    """A map of the default loss model of a 150 kW drive: η = P/(P + Ploss) at its points
    (1 where P = 0: not used), on axes from 0 and then geometric (fine where the loss model
    jumps: at F = 0+ it has P0 + c_fe·v); returns the drive table and the speed and force axes
    (m/s, N)."""
    w = np.concatenate([[0.0], np.geomspace(0.02 * I_GEAR / R_WHEEL, W_TOP, n_speed - 1)])
    t = np.concatenate([[0.0], np.geomspace(0.02, T_TOP, n_torque - 1)])
    v, f = w * R_WHEEL / I_GEAR, t * I_GEAR / R_WHEEL
    loss = ElectricDrive().loss(f[None, :], v[:, None], 150e3)
    p = v[:, None] * f[None, :]
    with np.errstate(invalid="ignore"):
        eta = np.where(p > 0, p / (p + loss), 1.0)
    return table_drive(w, t, eta), v, f


def bilinear_bound(trip: T.Trip, v_axis: np.ndarray, f_axis: np.ndarray) -> float:
    """J: the bound on |drive loss of the map − drive loss of the loss model| over a trip
    whose motoring steps (force FT/ηT at the mean speed ds/dt) are in the trajectory.

    The model is q(F, v) = c·F² + c_fe·v + P0 for F > 0; the map holds q at its points except
    where F = 0 or v = 0 (no output power: loss 0). The bilinear interpolant of the points of
    q errs by −c·(F − Fj)(Fj+1 − F) (the F² term; the linear terms are exact), and the points
    set to 0 change the interpolant by at most their weighted q: (1 − wv)·((1 − wf)·q(Fj, 0) +
    wf·q(Fj+1, 0)) in the first speed cell and (1 − wf)·((1 − wv)·q(0, vi) + wv·q(0, vi+1)) in
    the first force cell (wv, wf: the weights of the cell's upper points)."""
    c_cu, c_fe, p0 = ElectricDrive().loss_coefficients(150e3)
    r = trip.trajectory
    dt = np.diff(r["t"])
    fm = r["ft"][1:] / r["eta"][1:]
    vbar = np.diff(r["s"]) / dt
    on = (fm > 0) & (np.diff(r["s"]) > 0)
    fm, vbar, dt = fm[on], vbar[on], dt[on]
    i = np.clip(np.searchsorted(v_axis, vbar, side="right") - 1, 0, v_axis.size - 2)
    j = np.clip(np.searchsorted(f_axis, fm, side="right") - 1, 0, f_axis.size - 2)
    wv = (vbar - v_axis[i]) / (v_axis[i + 1] - v_axis[i])
    wf = (fm - f_axis[j]) / (f_axis[j + 1] - f_axis[j])

    def q(f, v):
        return c_cu * f * f + c_fe * v + p0

    err = c_cu * (fm - f_axis[j]) * (f_axis[j + 1] - fm)
    err += np.where(i == 0, (1 - wv) * ((1 - wf) * q(f_axis[j], 0) + wf * q(f_axis[j + 1], 0)), 0)
    err += np.where(j == 0, (1 - wf) * ((1 - wv) * q(0, v_axis[i]) + wv * q(0, v_axis[i + 1])), 0)
    return float(np.sum(err * dt))


# ---- the map against the loss model it was made from ----------------------------------------
@pytest.mark.parametrize("where", ["udds", "demo-urban"])
def test_map_of_the_loss_model_gives_its_energies_within_the_bilinear_bound(where: str) -> None:
    """Motoring only (regen_share 0: an efficiency map cannot hold the loss model's generating
    loss where the loss exceeds the power). Same mechanics, and the drive loss and battery
    energy differ by at most the bound of :func:`bilinear_bound` (which is itself small)."""
    drive, v_axis, f_axis = loss_model_map()
    model = ev({"regen_share": 0.0})
    mapped = ev({**drive, "regen_share": 0.0})
    run = simulate if where == "demo-urban" else follow_cycle
    a, b = run(model, where), run(mapped, where)
    np.testing.assert_array_equal(a.trajectory["v"], b.trajectory["v"])
    bound = bilinear_bound(a, v_axis, f_axis)
    la, lb = a.ledger, b.ledger
    assert 0 < bound < 0.03 * la.drive_loss_energy  # the bound is tight enough to mean something
    assert abs(lb.drive_loss_energy - la.drive_loss_energy) <= bound * (1 + 1e-9)
    assert abs(lb.battery_energy - la.battery_energy) <= bound * (1 + 1e-9)
    assert lb.relative_electric_residual <= 1e-9 and lb.relative_residual <= 1e-9


# ---- closed form: constant efficiency --------------------------------------------------------
def _constant(form: str, eta: float, eta_g: float) -> dict:
    if form == "power":
        x = [0.0, 0.3, 1.0]
        return {"map": {"power_fraction": x, "efficiency": [eta] * 3, "generating": [eta_g] * 3}}
    w, t = np.linspace(0, W_TOP, 5), np.linspace(50.0, T_TOP, 4)  # torque axis from 50 N·m
    return table_drive([f"{x * 30 / np.pi} rpm" for x in w], t, np.full((5, 4), eta),
                       generating=np.full((5, 4), eta_g).tolist())  # fmt: skip


@pytest.mark.parametrize("form", ["table", "power"])
def test_constant_efficiency_map_loses_p_over_eta_motoring_and_p_times_one_minus_eta(form) -> None:
    """η = 0.9 motoring, 0.8 generating: drive loss = Wshaft,m·(1/η − 1) + Wshaft,g·(1 − ηg)
    exactly (a bilinear table of F·v is F·v), regeneration returns ηg·Wshaft,g, and the battery
    gives Wshaft,m/η − ηg·Wshaft,g + Paux·t."""
    veh = ev({**_constant(form, 0.9, 0.8), "regen_share": 1.0})
    trip = follow_cycle(veh, "udds")
    r, lg = trip.trajectory[1:], trip.ledger
    ds = np.diff(trip.trajectory["s"])
    shaft_m = float(np.sum(r["ft"] / r["eta"] * ds))
    shaft_g = float(np.sum(r["feb"] * r["eta"] * ds))
    assert shaft_g > 0.1 * shaft_m
    assert lg.drive_loss_energy == pytest.approx(shaft_m * (1 / 0.9 - 1) + shaft_g * 0.2, rel=1e-9)
    assert lg.regenerated_energy == pytest.approx(0.8 * shaft_g, rel=1e-9)
    expect = shaft_m / 0.9 - 0.8 * shaft_g + 300.0 * trip.trajectory["t"][-1]
    assert lg.battery_energy == pytest.approx(expect, rel=1e-9)


# ---- the kernel's table against scipy and a brute-force battery limit ------------------------
@njit(cache=False)
def _kernel(veh, motors, f, v, budget, gen):
    e = C.electric_of(veh, motors)
    return C.drive_loss(e, f, v, gen), C.battery_force(e, v, budget), C.motor_force_limit(e, v)


def _rough_map_vehicle() -> Vehicle:
    rng = np.random.default_rng(7)
    w = np.concatenate([[0.0], np.sort(rng.uniform(10, W_TOP, 9)), [W_TOP + 5]])
    t = np.concatenate([np.sort(rng.uniform(5, T_TOP, 7)), [T_TOP + 10]])
    eta = rng.uniform(0.6, 0.97, (w.size, t.size))
    return ev(table_drive(w, t, eta, generating=rng.uniform(0.5, 0.95, eta.shape).tolist(),
                          max_torque=np.linspace(T_TOP, 0.6 * T_TOP, w.size).tolist()))  # fmt: skip


@pytest.mark.parametrize("form", ["table", "power"])
def test_kernel_loss_and_battery_force_match_scipy_and_a_brute_force_search(form: str) -> None:
    veh = _rough_map_vehicle() if form == "table" else import_fastsim(ZOE).vehicle
    drive = veh.electric_drive
    vr = R.pack_vehicle(veh)
    rng = np.random.default_rng(1)
    f_top = 6.6e3 if form == "table" else 4e3
    for _ in range(60):
        v, f = rng.uniform(0.0, 50.0), rng.uniform(1.0, f_top)
        for gen in (False, True):
            want = drive.loss(f, v, veh.max_power, generating=gen)
            got = _kernel(vr.params[0], vr.motors, f, v, 1.0, gen)[0]
            assert got == pytest.approx(want, rel=1e-12, abs=1e-9)
    grid = np.linspace(0.0, f_top, 400_001)
    for _ in range(25):
        v = rng.uniform(0.5, 45.0)
        budget = rng.uniform(1e3, 1.2 * veh.max_power)
        g = grid * v + drive.loss(grid, v, veh.max_power)
        over = np.flatnonzero(g > budget)
        want = grid[over[0] - 1] if over.size else np.inf
        got = _kernel(vr.params[0], vr.motors, 1.0, v, budget, False)[1]
        if np.isinf(want):
            assert got >= f_top
        else:
            assert want <= got <= want + grid[1] * 1.0001
            assert got * v + drive.loss(got, v, veh.max_power) == pytest.approx(budget, rel=1e-9)
    if form == "table":
        v = rng.uniform(0, 50, 20)
        lim = [_kernel(vr.params[0], vr.motors, 1.0, x, 1.0, False)[2] for x in v]
        np.testing.assert_allclose(lim, drive.force_limit(v), rtol=1e-12)


def test_battery_limit_with_a_map_feeds_back_into_the_step() -> None:
    drive, _, _ = loss_model_map()
    trip = follow_cycle(ev(drive, {"discharge_power": "20 kW"}), "us06")
    assert trip.trajectory["pbat"].max() <= 20e3 * (1 + 1e-9)
    assert trip.infeasible_samples > 0


# ---- the torque limit ------------------------------------------------------------------------
def test_launch_is_torque_limited_at_the_maps_curve() -> None:
    """From rest against a trace it cannot follow: a = (ηT·Tmax(v0)·i/r − FR(v̄))/ME over each
    of the first steps (the force limit at the start speed v0, the resistances at the limited
    step's mean speed v̄ = v0 + a0·dt/2 with a0 from the resistances at v0; the power limit far
    away at low speed), with Tmax falling linearly from 180 N·m at 0 to 90 N·m at 2000 rpm; and
    the electric brake force stays within Tmax(v)·i/r/ηT."""
    w = [0.0, 2000 * np.pi / 30, W_TOP]
    t = [0.0, 100.0, 250.0]
    drive = table_drive(w, t, np.full((3, 3), 0.9), max_torque=[180.0, 90.0, 90.0])
    veh = ev({**drive, "regen_share": 1.0, "fade_speed": 0.0}, max_tractive_force=None)
    cyc = DriveCycle(
        name="launch",
        time=np.array([0.0, 1.0, 30.0, 60.0]),
        speed=np.array([0.0, 30.0, 30.0, 0.0]),
        grade=np.zeros(4),
    )
    trip = follow_cycle(veh, cyc, dt=0.05)
    r = trip.trajectory
    a_abc = veh.road_load_coefficients
    assert a_abc is not None
    for k in range(1, 6):
        v0 = r["v"][k - 1]
        tmax = np.interp(v0 * I_GEAR / R_WHEEL, w, [180.0, 90.0, 90.0])
        fr = lambda u: a_abc[0] + a_abc[1] * u + a_abc[2] * u * u  # noqa: E731
        flim = 0.98 * tmax * I_GEAR / R_WHEEL
        vm = v0 + 0.5 * (flim - fr(v0)) / veh.equivalent_mass * 0.05
        a = (flim - fr(vm)) / veh.equivalent_mass
        assert r["a"][k] == pytest.approx(a, rel=1e-9)
    assert r["v"][5] < 1.0  # still far below the trace: the limit bound
    braking = r["feb"][1:] > 0
    assert braking.any()
    flim = veh.electric_drive.force_limit(r["v"][:-1][braking]) / 0.98
    assert np.all(r["feb"][1:][braking] <= flim * (1 + 1e-12))


# ---- data model ------------------------------------------------------------------------------
def test_map_units_toml_roundtrip_and_batch() -> None:
    drive, _, _ = loss_model_map(6, 5)
    veh = ev(drive)
    m = veh.electric_drive.map
    assert isinstance(m, MotorMap) and m.kind == MAP_TABLE
    assert veh.electric_drive.top_speed == pytest.approx(48.0)
    back = Vehicle.from_dict(tomllib.loads(veh.to_toml()))
    assert back == veh
    rpm = ElectricDrive(map={"speed": ["0 rpm", "6000 rpm"], "torque": [0, "0.2 kN*m"],
                             "efficiency": [[0.9, 0.9], [0.9, 0.95]]},
                        gear_ratio=9, wheel_radius="33 cm")  # fmt: skip
    assert rpm.map.speed[1] == pytest.approx(200 * np.pi) and rpm.map.torque[1] == 200.0
    zoe = import_fastsim(ZOE).vehicle
    assert zoe.electric_drive.kind == MAP_POWER
    cars = [veh, zoe, ev()]
    df = follow_cycle_many(cars, "udds")
    for i, car in enumerate(cars):
        one = follow_cycle(car, "udds")
        assert df["tank_energy_kwh"][i] == pytest.approx(one.tank_energy / 3.6e6, rel=1e-12)
    many = follow_cycle_many(veh, "udds", empty_mass=np.array([1500.0, 1800.0]))
    assert many["tank_energy_kwh"][1] == pytest.approx(df["tank_energy_kwh"][0], rel=1e-12)
    assert R.pack_vehicles(veh.kernel_fields(), 3, [veh]).motors.shape == (2,)  # one map row


W3 = ["0 rpm", "5000 rpm", "14000 rpm"]
GOOD = {"speed": W3, "torque": [0, 100, 250], "efficiency": [[0.9] * 3] * 3}


@pytest.mark.parametrize(
    ("table", "extra", "field"),
    [
        ({**GOOD, "speed": ["0 rpm", "5000 rpm", "4000 rpm"]}, {}, "electric_drive.map.speed"),
        ({**GOOD, "torque": [-5, 100, 250]}, {}, "electric_drive.map.torque"),
        ({**GOOD, "efficiency": [[0.9] * 3] * 2}, {}, "electric_drive.map.efficiency"),
        ({**GOOD, "efficiency": [[0.9] * 2] * 3}, {}, "electric_drive.map.efficiency"),
        (
            {**GOOD, "efficiency": [[0.9] * 3, [0.9, 1.2, 0.9], [0.9] * 3]},
            {},
            "electric_drive.map.efficiency[1]",
        ),
        ({**GOOD, "generating": [[0.0] * 3] * 3}, {}, "electric_drive.map.generating[0]"),
        ({**GOOD, "max_torque": [300, 250, 100]}, {}, "electric_drive.map.max_torque"),
        ({**GOOD, "max_torque": [250, 100]}, {}, "electric_drive.map.max_torque"),
        ({**GOOD, "speed": ["0 kg", "1 kg", "2 kg"]}, {}, "electric_drive.map.speed[0]"),
        ({**GOOD, "power_fraction": [0, 1]}, {}, "electric_drive.map.speed"),
        (
            {"power_fraction": [0, 0.5, 0.9], "efficiency": [0.9] * 3},
            {},
            "electric_drive.map.power_fraction",
        ),
        (
            {"power_fraction": [0, 1], "efficiency": [0.9, 0.9, 0.9]},
            {},
            "electric_drive.map.efficiency",
        ),
        ({**GOOD, "colour": 1}, {}, "electric_drive.map.colour"),
        (GOOD, {"gear_ratio": None}, "electric_drive.gear_ratio"),
        (GOOD, {"copper_loss": 0.05}, "electric_drive.copper_loss"),
        (GOOD, {"max_force": "5 kN"}, "electric_drive.max_force"),
        ({**GOOD, "speed": ["0 rpm", "5000 rpm", "9000 rpm"]}, {}, "electric_drive.map.speed"),
        (None, {"gear_ratio": 9}, "electric_drive.gear_ratio"),
    ],
)
def test_bad_maps_are_one_line_errors_naming_the_field(table, extra, field) -> None:
    drive = {"gear_ratio": I_GEAR, "wheel_radius": R_WHEEL, **extra}
    if table is None:
        drive = {k: v for k, v in drive.items() if k != "wheel_radius"}
    else:
        drive["map"] = table
    drive = {k: v for k, v in drive.items() if v is not None}
    with pytest.raises(ParameterError) as exc:
        ev(drive)
    assert exc.value.field == field
    assert "\n" not in str(exc.value)


# ---- FASTSim 3.1 --------------------------------------------------------------------------
def test_fastsim_bev_import_keeps_its_motor_map() -> None:
    """The Zoe's and the Bolt's em.eff_interp_achieved become the map as they are; FASTSim 3.1
    evaluates η at max(P/Pmax, 0), so regeneration runs at η(0): a constant generating curve."""
    import yaml

    for path, pmax in ((ZOE, 100e3), (BOLT, 149139.974)):
        rep = import_fastsim(path)
        raw = yaml.safe_load(path.read_text())["pt_type"]
        em = next(iter(raw.values()))["em"]["eff_interp_achieved"]["data"]
        x, eff = em["grid"][0]["data"], em["values"]["data"]
        d = rep.vehicle.electric_drive
        assert d.kind == MAP_POWER and rep.vehicle.max_power == pmax
        assert d.map.power_fraction == tuple(x) and d.map.efficiency == tuple(eff)
        assert d.map.generating == (eff[0],) * len(x)
        assert d.regen_share == 1.0 and d.fade_speed == 0.0
        assert not any("eff_interp_achieved" in n for n in rep.not_imported)
        p = np.array(x) * pmax
        f = np.maximum(p, 1.0) / 10.0
        np.testing.assert_allclose(d.efficiency(f, 10.0, pmax)[1:], eff[1:], rtol=1e-12)


def test_fastsim_zoe_battery_energy_within_0p1_percent_of_fastsim() -> None:
    """An independent model, not a measurement: tractive's battery terminal energy of the
    imported Zoe against FASTSim 3.1's own run (tests/data/fastsim/zoe_battery_fastsim.json).
    Today +0.025 % (UDDS) and +0.022 % (HWFET) at dt = 1 s, the motor loss +0.003 % and
    +0.009 % (−0.035 %, −0.002 %, −0.19 %, −0.13 % while the step took the resistances at its
    start speed): guarded at 0.1 % both."""
    rec = json.loads((DATA / "zoe_battery_fastsim.json").read_text())
    veh = import_fastsim(ZOE).vehicle
    for cyc in ("udds", "hwfet"):
        trip = follow_cycle(veh, cyc, dt=1.0)
        lg = trip.ledger
        assert trip.status == "ok"
        assert lg.battery_energy == pytest.approx(rec["battery_energy_j"][cyc], rel=1e-3)
        assert lg.drive_loss_energy == pytest.approx(rec["motor_loss_j"][cyc], rel=1e-3)
        assert lg.auxiliary_energy == pytest.approx(rec["auxiliary_energy_j"][cyc], rel=1e-9)
        assert lg.brake_energy == rec["friction_brake_j"][cyc] == 0.0


def test_parallel_hybrid_refuses_a_map_series_hybrid_takes_it() -> None:
    """A parallel hybrid's engine generates through the motor at the loss model's rated force
    Pmax/vb (physics.hybrid.generator_force), which a map does not define or bound: refused
    with one line naming the field, not run with an unbounded generator force."""
    import tractive as tv

    drive = {"gear_ratio": I_GEAR, "wheel_radius": R_WHEEL, "map": GOOD}
    with pytest.raises(ParameterError) as exc:
        tv.preset("hybrid-car").replace(electric_drive=drive)
    assert exc.value.field == "electric_drive.map"
    assert "\n" not in str(exc.value)
    series = tv.preset("series-hybrid-car")
    speed = series.line_speed * I_GEAR / R_WHEEL * 1.01  # rad/s: the map reaches the line speed
    table = {**GOOD, "speed": [0.0, speed / 2, speed]}
    car = series.replace(electric_drive={**drive, "map": table})
    assert car.electric_drive is not None and car.electric_drive.map is not None


def test_parallel_hybrid_takes_a_power_fraction_map_bounded_by_power() -> None:
    """A map over output-power fraction (FASTSim's motor) loses P·(1 − η) generating, below
    the power at any force: a parallel hybrid takes it (the imported FASTSim HEVs have one),
    the engine's generating through it bounded by the motor's power alone (no force bound,
    as in FASTSim), and the trip's energy balance closes."""
    import tractive as tv
    from tractive.physics.hybrid import generator_force

    fraction = {"power_fraction": [0, 0.2, 1], "efficiency": [0.85, 0.93, 0.92],
                "generating": [0.85] * 3}  # fmt: skip
    car = tv.preset("hybrid-car").replace(
        electric_drive={"map": fraction, "regen_share": 1.0, "fade_speed": 0.0}
    )
    assert car.electric_drive is not None and car.electric_drive.map is not None
    assert np.isinf(generator_force(car, car.max_power))
    capped = car.replace(electric_drive={"map": fraction, "max_force": 3000.0})
    assert generator_force(capped, capped.max_power) == 3000.0
    trip = tv.follow_cycle(car, "udds", dt=1.0)
    assert trip.status == "ok" and trip.fuel_energy > 0
    led = trip.ledger
    assert abs(led.balance_residual) < 1e-6 * led.traction_energy
    assert abs(led.engine_balance_residual) < 1e-6 * led.fuel_energy
    assert abs(led.electric_balance_residual) < 1e-6 * led.traction_energy
