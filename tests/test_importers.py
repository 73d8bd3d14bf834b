"""Vehicles from existing files (issue 10 item 5): FASTSim 3 YAML and EPA Test Car List rows
(tests/data/fastsim and tests/data/epa, with their sources), the CLI ``tractive import``, and the
table builder of benchmarks/vs_fastsim.py on made-up numbers."""

import importlib.util
import itertools
import json
import warnings
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from tractive import follow_cycle
from tractive.cli import app
from tractive.errors import ParameterError
from tractive.io.importers import (
    NotImportedWarning,
    import_epa_testcar,
    import_fastsim,
    vehicle_from_epa_testcar,
    vehicle_from_fastsim,
)
from tractive.io.importers.fastsim import FASTSIM_AIR_DENSITY
from tractive.io.importers.powertrain import fastsim_motor_map, fit_motor_losses
from tractive.physics.vehicle import Vehicle

DATA = Path(__file__).parent / "data"
FUSION = DATA / "fastsim" / "2012_Ford_Fusion.yaml"
BOLT = DATA / "fastsim" / "2020_Chevrolet_Bolt_EV_thrml.yaml"
PRIUS = DATA / "fastsim" / "2016_TOYOTA_Prius_Two.yaml"
LEAF = DATA / "fastsim" / "2016_Nissan_Leaf_30_kWh_thrml.yaml"
LEAF_DUMP = DATA / "fastsim" / "2016_Nissan_Leaf_30_kWh_thrml_to_yaml.yaml"
PACIFICA = DATA / "fastsim" / "2026_Chrysler_Pacifica_Select.yaml"
SONATA = DATA / "fastsim" / "2021_Hyundai_Sonata_Hybrid_Blue_thrml.yaml"
TSTCAR = DATA / "epa" / "22-tstcar-sample.csv"
COMPACT = DATA / "epa" / "epa_bev_testcar-sample.csv"
LB, LBF, MPH, HP = 0.45359237, 4.4482216152605, 0.44704, 745.69987158227
runner = CliRunner()


def quiet(fn, *args):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fn(*args)


# ---- FASTSim ----------------------------------------------------------------------------------
def test_fusion_maps_every_field_it_can():
    r = import_fastsim(FUSION)
    v = r.vehicle
    mass = 1644.2724500334996  # the file's mass_kilograms
    assert v.total_mass == pytest.approx(mass, rel=1e-12)
    assert v.cargo_mass == 136.0 and v.passengers == 0
    assert (v.drag_coefficient, v.frontal_area, v.rolling_coefficient) == (0.393, 2.12, 0.007)
    assert v.max_power == 130500.0 and v.transmission_efficiency == 0.875
    assert v.auxiliary_power == 700.0 and v.energy_carrier == "petrol"
    assert v.rotating_mass_factor == pytest.approx(4 * 0.82 / (0.326**2 * mass), rel=1e-12)
    assert v.air_density == pytest.approx(FASTSIM_AIR_DENSITY) == pytest.approx(1.1728477, 1e-7)
    assert v.drive == "front" and v.driven_axle_load_share == 0.59
    assert (v.centre_of_gravity_height, v.wheelbase, v.adhesion_coefficient) == (0.53, 2.72, 0.7)
    eng = v.engine
    assert eng is not None and eng.max_power == 130500.0 and eng.idle_fuel_power == 0.0
    assert eng.efficiency_map[7] == (0.2, 0.36) and len(eng.efficiency_map) == 12
    assert not eng.stop_start
    missing = " ".join(r.not_imported)
    assert "eff_interp_from_pwr_out" not in missing  # the engine map is imported
    assert "power ramp" not in missing and "fuel tank" in missing
    # the engine power ramp as the power rise limit: 6 s, from pwr_out_max_init 21.75 kW
    assert v.power_rise_time == 6.0 and v.power_rise_floor == pytest.approx(21750.0 / 130500.0)
    assert {f for f, _, _ in r.mapping} >= {"empty_mass", "max_power", "rotating_mass_factor"}
    assert any("car preset" in d for d in r.defaults)


def test_fastsim_text_gives_the_same_vehicle_and_the_function_warns():
    from_text = import_fastsim(FUSION.read_text()).vehicle.model_dump(exclude={"source"})
    assert from_text == import_fastsim(FUSION).vehicle.model_dump(exclude={"source"})
    with pytest.warns(NotImportedWarning, match="fuel tank"):
        vehicle_from_fastsim(str(FUSION))


def test_fastsim_battery_electric_and_hybrid_list_what_is_missing():
    bolt = import_fastsim(BOLT)
    assert bolt.vehicle.energy_carrier == "electricity"
    assert bolt.vehicle.energy_chain == "grid-thermal-battery"
    assert bolt.vehicle.max_power == pytest.approx(149139.974)  # the motor's
    bat, drive = bolt.vehicle.battery, bolt.vehicle.electric_drive
    assert bat is not None and drive is not None
    assert bat.capacity == pytest.approx(237.6e6)  # energy_capacity · (max_soc − min_soc = 1)
    assert bat.discharge_power == bat.charge_power == 165000.0  # res.pwr_out_max
    text = " ".join(bolt.not_imported)
    assert "eff_interp_achieved" not in text  # the motor map is kept as it is
    assert "res.eff_interp" in text and "cabin" in text
    plugin = import_fastsim(PRIUS.read_text().replace("  HEV:\n", "  PHEV:\n"))
    assert plugin.vehicle.hybrid is None and plugin.vehicle.battery is None
    assert plugin.vehicle.max_power == 71000.0  # a plug-in hybrid: its engine alone
    text = " ".join(plugin.not_imported)
    assert "plug-in hybrid powertrain (imported as its engine alone" in text
    assert "res: battery of the hybrid" in text and "pt_cntrl: powertrain control" in text


# ---- FASTSim hybrid (HEV) -----------------------------------------------------------------------
def test_fastsim_hybrid_is_a_parallel_hybrid_with_its_engine_motor_battery_and_control():
    """The Prius (FASTSim's HEV) as tractive's parallel hybrid; each value worked out here from
    the YAML's numbers, as docs/importers.md says."""
    r = import_fastsim(PRIUS)
    v = r.vehicle
    assert v.hybrid == "parallel" and v.energy_carrier == "petrol"
    assert v.max_power == 53000.0  # em.pwr_out_max: the vehicle's power is the motor's
    eng, drive, bat = v.engine, v.electric_drive, v.battery
    assert eng is not None and drive is not None and bat is not None
    assert eng.max_power == 71000.0 and eng.idle_fuel_power == 0.0
    assert eng.efficiency_map[6] == (0.14, 0.38) and len(eng.efficiency_map) == 12
    assert drive.map is not None and drive.map.efficiency[0] == 0.85
    assert drive.map.generating == (0.85,) * 11  # FASTSim generates at η(0)
    assert (drive.regen_share, drive.fade_speed) == (1.0, 0.0)
    lo, hi, usable = 0.25, 0.95, 2.7e6 * 0.7
    assert bat.capacity == pytest.approx(usable, rel=1e-12)
    assert bat.initial_soc == pytest.approx((0.5 - lo) / (hi - lo), rel=1e-12)
    # RGWDB's fc-on buffer at standstill, min_soc + ½·m·v²/E_usable, in the usable window
    soc = lo + 0.5 * 1635.0 * 26.8224**2 / usable
    assert eng.soc_target == pytest.approx((soc - lo) / (hi - lo), rel=1e-12)
    assert eng.soc_target == pytest.approx(0.44455, abs=1e-5)
    # R: the loss of FASTSim's constant efficiency at 20 kW, R·(P/Voc)² = (1 − η)·P
    voc = bat.ocv(eng.soc_target)
    p, eta = 20e3, 0.9848857801796105
    assert bat.pack_resistance * (p / voc) ** 2 == pytest.approx((1 - eta) * p, rel=1e-12)
    assert bat.discharge_power == bat.charge_power == 1e6
    text = " ".join(r.not_imported)
    for part in ("speed_soc_disch_buffer", "speed_soc_regen_buffer", "fc_min_time_on",
                 "speed_fc_forced_on", "frac_pwr_demand_fc_forced_on", "power ramp"):  # fmt: skip
        assert part in text, part
    assert "temp_fc" not in text  # ~ in the file: nothing to list
    assert "engine alone" not in text and "motor of the hybrid" not in text
    assert "frac_of_most_eff_pwr_to_run_fc" not in text  # 1.0: tractive's rule
    assert any(f == "hybrid rule" and "frac_of_most_eff" in s_ for f, _, s_ in r.mapping)
    # a value tractive's rule does not have is listed
    other = import_fastsim(PRIUS.read_text().replace("run_fc: 1.0", "run_fc: 0.8"))
    assert "frac_of_most_eff_pwr_to_run_fc = 0.8" in " ".join(other.not_imported)
    # without the battery's capacity: the engine alone, said so
    bare = import_fastsim(PRIUS.read_text().replace("energy_capacity_joules: 2700000.0",
                                                    "energy_capacity_joules: ~"))  # fmt: skip
    assert bare.vehicle.hybrid is None and bare.vehicle.max_power == 71000.0
    assert "imported as its engine alone" in " ".join(bare.not_imported)


def test_fastsim_hybrid_engine_parts_a_hybrid_does_not_use_are_listed():
    text = PRIUS.read_text().replace("pwr_idle_fuel_watts: 0.0", "pwr_idle_fuel_watts: 1960.0")
    r = import_fastsim(text)
    assert r.vehicle.hybrid == "parallel" and r.vehicle.engine.idle_fuel_power == 0.0
    assert "pwr_idle_fuel = 1960.0 W" in " ".join(r.not_imported)


def _prius_balanced(vehicle):
    from tractive.drive.batch import follow_cycle_balanced

    return {c: follow_cycle_balanced(vehicle, c, dt=1.0) for c in ("udds", "hwfet")}


def test_fastsim_hybrid_against_fastsims_own_balanced_run():
    """Against an independent model (not a measurement): FASTSim 3.1's charge-balanced run of its
    Prius (tests/data/fastsim/prius_fuel_fastsim.json, recorded once). The vehicle is the same,
    so the road load agrees as for the Fusion (rolling +0.07 %: FASTSim's g 9.8; air and inertia to
    1e-5; traction at dt = 1 s +0.012 % and +0.017 %: both take the step's resistances at its
    mean speed). The energy managements differ (docs/validation.md): FASTSim's RGWDB drives with
    the motor first and runs the engine at its best-efficiency power, charging through the motor
    (η 0.85) and the battery; tractive's rule drives with the engine above the launch speed. So
    tractive's fuel is lower, and by what the two rules lose in the motor and the battery: the
    engine works less by the difference of those losses (to 0.3 %), and burns at its map's
    efficiency at or above the best-efficiency power (0.32-0.38)."""
    rec = json.loads((DATA / "fastsim" / "prius_fuel_fastsim.json").read_text())
    trips = _prius_balanced(import_fastsim(PRIUS).vehicle)
    for cyc, trip in trips.items():
        assert trip.status == "ok" and abs(trip.final_soc - trip.initial_soc) <= 1e-3
        led = trip.ledger
        fs = {k[: -len("_energy_j")]: v[cyc] for k, v in rec.items() if k.endswith("_energy_j")}
        assert led.rolling_energy == pytest.approx(fs["rolling"], rel=1e-3), cyc
        assert led.air_energy == pytest.approx(fs["air"], rel=1e-3), cyc
        assert led.traction_energy == pytest.approx(fs["traction"], rel=1e-3), cyc
        assert led.auxiliary_energy == pytest.approx(fs["aux"], rel=1e-9), cyc
        assert led.brake_energy <= 1e-3 * fs["brake"]  # the motor brakes, as in FASTSim
        # the engine's work differs by the difference of the motor's and battery's losses
        d_engine = led.engine_shaft_energy - fs["engine"]
        d_losses = (led.drive_loss_energy - fs["motor_loss"]) + (
            led.battery_loss_energy - fs["battery_loss"]
        )
        assert d_engine < 0 and abs(d_engine - d_losses) <= 3e-3 * fs["engine"], cyc
        assert 0.32 <= led.engine_shaft_energy / trip.fuel_energy <= 0.38, cyc
        diff = trip.fuel_energy / fs["fuel"] - 1.0
        assert -0.20 < diff < 0.0, cyc
    # today -14.5 % (UDDS) and -5.4 % (HWFET); a guard, so that a change of either side shows
    assert trips["udds"].fuel_energy / rec["fuel_energy_j"]["udds"] - 1 == pytest.approx(
        -0.145, abs=0.005
    )
    assert trips["hwfet"].fuel_energy / rec["fuel_energy_j"]["hwfet"] - 1 == pytest.approx(
        -0.054, abs=0.005
    )


def test_fastsim_hybrid_burns_the_fuel_of_the_hand_written_preset():
    """The hybrid-car preset was written by hand from the same YAML; where its derivation is
    the importer's (masses, engine, motor power, battery window and R, wheels), the two burn
    the same fuel. It chose differently in one place (its source says so): the drive is
    tractive's default loss model (the import keeps FASTSim's map); its road load C is given
    rounded to 4 digits. With those put in, the fuel agrees to 0.1 % (the charge balance's 1e-3
    of the SOC, 1.9 kJ of the battery, is 0.04 % of the fuel; λ 0.020 and R 0.033 Ω are
    rounded); as they are, the preset burns 2.9 % more (UDDS) and 0.6 % less (HWFET)
    than the import."""
    imported = import_fastsim(PRIUS).vehicle
    hand = Vehicle.from_toml(
        Path(__file__).resolve().parents[1] / "src" / "tractive" / "data" / "vehicles"
        / "hybrid-car.toml"
    )  # fmt: skip
    fields = {k: getattr(imported, k) for k in imported.model_fields_set}
    for k in ("rolling_coefficient", "drag_coefficient", "frontal_area", "air_density"):
        fields.pop(k, None)
    fields.update({k: getattr(hand, k) for k in ("road_load_a", "road_load_b", "road_load_c",
                                                  "air_density")})  # fmt: skip
    fields["electric_drive"] = hand.electric_drive
    with_choices = Vehicle(**fields)
    ours, theirs = _prius_balanced(with_choices), _prius_balanced(hand)
    as_is = _prius_balanced(imported)
    for cyc in ours:
        assert ours[cyc].fuel_energy == pytest.approx(theirs[cyc].fuel_energy, rel=1e-3), cyc
        assert abs(as_is[cyc].fuel_energy / theirs[cyc].fuel_energy - 1) <= 0.04, cyc


def test_fastsim_hybrid_round_trips_and_the_cycle_command_prints_its_fuel(tmp_path):
    out = tmp_path / "prius.toml"
    res = runner.invoke(app, ["import", "fastsim", str(PRIUS), "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert "speed_soc_regen_buffer" in res.stderr and "engine alone" not in res.stderr
    text = out.read_text()
    assert 'hybrid = "parallel"' in text and "[electric_drive.map]" in text
    back = Vehicle.from_toml(out)
    assert back.model_dump() == import_fastsim(PRIUS).vehicle.model_dump()
    cyc = runner.invoke(app, ["cycle", "--vehicle", str(out), "--cycle", "udds"])
    assert cyc.exit_code == 0, cyc.output
    assert "fuel per 100 km" in cyc.stdout and "L/100 km" in cyc.stdout
    js = runner.invoke(app, ["cycle", "--vehicle", str(out), "--cycle", "udds", "--json"])
    summary = json.loads(js.stdout)["summary"]
    assert summary["status"] == "ok" and 2.0 < summary["fuel_l_per_100km"] < 5.0


def test_fusion_import_burns_the_fuel_of_the_hand_written_toml_and_of_fastsim():
    """Against an independent model (not a measurement): FASTSim 3.1's fuel energy of its 2012
    Ford Fusion on UDDS and HWFET (tests/data/fastsim/fusion_fuel_fastsim.json, recorded once
    from FASTSim), goal 3 %; and the importer's vehicle burns what the vehicle written out by
    hand from the same YAML (2012_ford_fusion.toml) burns, to 1e-9."""
    rec = json.loads((DATA / "fastsim" / "fusion_fuel_fastsim.json").read_text())
    imported = quiet(vehicle_from_fastsim, FUSION)
    by_hand = Vehicle.from_toml(DATA / "fastsim" / "2012_ford_fusion.toml")
    assert imported.engine == by_hand.engine
    for cycle in ("udds", "hwfet"):
        trip = follow_cycle(imported, cycle, dt=1.0)
        assert trip.status == "ok"
        hand = follow_cycle(by_hand, cycle, dt=1.0).fuel_energy
        assert trip.fuel_energy == pytest.approx(hand, rel=1e-9)
        fs = rec["fuel_energy_j"][cycle]
        assert abs(trip.fuel_energy / fs - 1.0) <= 0.03, cycle
        assert abs(trip.fuel_energy / fs - 1.0) <= 0.002, cycle  # today -0.09 %, -0.05 % (guard)


def test_fastsim_engine_map_it_cannot_hold_is_listed_and_stop_start_read():
    text = FUSION.read_text().replace("                - 1.0\n          values:",
                                      "                - 1.2\n          values:")  # fmt: skip
    assert "1.2" in text
    r = import_fastsim(text.replace("pwr_idle_fuel_watts: 0.0", "pwr_idle_fuel_watts: 1960.0\n"
                                    "      stop_start: true"))  # fmt: skip
    eng = r.vehicle.engine
    assert eng is not None and eng.efficiency_map == () and eng.stop_start
    assert eng.idle_fuel_power == 1960.0
    assert "a map tractive cannot hold" in " ".join(r.not_imported)


def _without_sources(vehicle: Vehicle) -> dict:
    """The vehicle's fields without the texts that say where each came from."""

    def strip(d):
        if isinstance(d, dict):
            return {k: strip(v) for k, v in d.items() if k not in ("source", "description")}
        return d

    return strip(vehicle.model_dump())


def test_fastsim_to_yaml_dump_imports_as_the_resource_file():
    """FASTSim's own ``to_yaml()`` writes arrays as plain lists and a step strategy as
    ``Step: Lower`` where its resource files have ``{v, dim, data}`` and ``LeftNearest``: both
    texts of the 2016 Leaf give the same vehicle (before, the dump's maps were silently
    replaced by defaults), and nothing of its maps is listed as not imported."""
    raw, dump = quiet(import_fastsim, LEAF), quiet(import_fastsim, LEAF_DUMP)
    assert "Step:" in LEAF_DUMP.read_text() and "LeftNearest" in LEAF.read_text()
    assert _without_sources(dump.vehicle) == _without_sources(raw.vehicle)
    assert dump.vehicle.electric_drive is not None and dump.vehicle.electric_drive.map is not None
    assert not any("em" in n and "map" in n for n in dump.not_imported)


@pytest.mark.parametrize("strategy", ["LeftNearest", "RightNearest", "Nearest"])
def test_staircase_is_fastsims_step_interpolation_off_its_risers(strategy):
    """The linear staircase of a step map equals the step function (as ninterp defines the
    three strategies: the left point's value, the right point's, the nearest point's) at
    every point farther than the riser width from a step."""
    from tractive.io.importers.powertrain import STEP_WIDTH, staircase

    x = [0.0, 0.02, 0.1, 0.35, 0.6, 1.0]
    y = [0.84, 0.88, 0.92, 0.95, 0.94, 0.93]
    xs, ys = staircase(x, y, strategy)
    assert all(b > a for a, b in itertools.pairwise(xs)) and xs[0] == 0.0 and xs[-1] == 1.0
    q = np.linspace(0.0, 1.0, 20001)
    xa = np.array(x)
    if strategy == "LeftNearest":
        idx = np.searchsorted(xa, q, side="right") - 1
        steps = xa[1:]
    elif strategy == "RightNearest":
        idx = np.searchsorted(xa, q, side="left")
        steps = xa[:-1]
    else:
        mids = 0.5 * (xa[1:] + xa[:-1])
        idx = np.searchsorted(mids, q, side="left")
        steps = mids
    expect = np.array(y)[np.clip(idx, 0, len(y) - 1)]
    far = np.min(np.abs(q[:, None] - steps[None, :]), axis=1) > 2 * STEP_WIDTH
    np.testing.assert_array_equal(np.interp(q, xs, ys)[far], expect[far])


def test_fastsim_step_map_too_long_for_a_staircase_is_read_linear_and_listed():
    """An engine map of 12 points with a step strategy needs 23 staircase points, more than an
    engine map holds (16): its points are read as linear and the line says so."""
    text = FUSION.read_text().replace("strategy: Linear", "strategy: LeftNearest", 1)
    r = quiet(import_fastsim, text)
    eng = r.vehicle.engine
    assert eng is not None and len(eng.efficiency_map) == 12
    assert any("strategy LeftNearest" in n and "read as linear" in n for n in r.not_imported)
    odd = quiet(import_fastsim, FUSION.read_text().replace("strategy: Linear", "strategy: Cubic"))
    assert odd.vehicle.engine is not None and odd.vehicle.engine.efficiency_map == ()
    assert any("strategy 'Cubic'" in n for n in odd.not_imported)


def test_fastsim_leaf_step_motor_map_battery_within_0p1_percent_of_fastsim():
    """An independent model, not a measurement: the imported 2016 Leaf (motor map with the step
    interpolation LeftNearest) against FASTSim 3.1's own run
    (tests/data/fastsim/leaf_pacifica_fastsim.json; its HVAC energy is 0 at FASTSim's 22 °C).
    Today +0.02 % on both cycles; read as linear between its points it was −1.06 % (UDDS) and
    −0.85 % (HWFET)."""
    rec = json.loads((DATA / "fastsim" / "leaf_pacifica_fastsim.json").read_text())["leaf"]
    veh = quiet(import_fastsim, LEAF).vehicle
    for cyc in ("udds", "hwfet"):
        lg = follow_cycle(veh, cyc, dt=1.0).ledger
        assert lg.battery_energy == pytest.approx(rec["battery_energy_j"][cyc], rel=1e-3)
        assert lg.drive_loss_energy == pytest.approx(rec["motor_loss_j"][cyc], rel=2e-3)
        assert lg.auxiliary_energy == pytest.approx(rec["auxiliary_energy_j"][cyc], rel=1e-9)


def test_fastsim_pacifica_engine_map_zero_at_zero_power_start_stop_and_fuel_cut_off():
    """The 2026 Pacifica's engine map has η = 0 at zero power (before: refused, the default SI
    map used, peak 0.36 for its own 0.315): imported as it is, its StartStop control as
    ``stop_start`` (the minimum on-time listed) and its DfcoControls as ``fuel_cut_off`` (10
    m/s, 0.3 m/s²). Against FASTSim 3.1's own runs (leaf_pacifica_fastsim.json): without
    start-stop and cut-off in both within 0.1 % (today +0.01 %); as shipped and with the
    cut-off alone tractive burns more by exactly the auxiliaries' fuel at peak efficiency
    while its engine is off (FASTSim drops the auxiliary load then): less that, within 0.1 %
    (today +0.007 % UDDS, +0.012 % HWFET; as shipped +1.9 % and +0.37 % in all)."""
    rec = json.loads((DATA / "fastsim" / "leaf_pacifica_fastsim.json").read_text())
    fuel_j = rec["pacifica_fuel_j"]
    r = quiet(import_fastsim, PACIFICA)
    veh, eng = r.vehicle, r.vehicle.engine
    assert eng is not None and eng.efficiency_map[0] == (0.0, 0.0) and eng.stop_start
    assert eng.fuel_cut_off and (eng.fuel_cut_off_speed, eng.fuel_cut_off_deceleration) == (
        10.0,
        0.3,
    )
    peak = max(e for _, e in eng.efficiency_map)
    assert peak == pytest.approx(0.3152537)
    lines = " ".join(r.not_imported)
    assert "fc_min_time_on = 5.0 s" in lines
    assert "dfco" not in lines and "cannot hold" not in lines
    variants = {
        "normal_nodfco": veh.replace(engine=eng.replace(stop_start=False, fuel_cut_off=False)),
        "normal_dfco": veh.replace(engine=eng.replace(stop_start=False)),
        "asis": veh,
    }
    for key, v in variants.items():
        for cyc in ("udds", "hwfet"):
            trip = follow_cycle(v, cyc, dt=1.0)
            rows = trip.trajectory[1:]
            off = np.isclose(rows["pfuel"], veh.auxiliary_power / peak, rtol=1e-12)
            dts = np.diff(trip.trajectory["t"])
            engine_off_aux = float(np.sum(dts[off])) * veh.auxiliary_power / peak
            assert (key == "normal_nodfco") == (engine_off_aux == 0.0)
            fuel = trip.ledger.fuel_energy - engine_off_aux
            assert fuel == pytest.approx(fuel_j[cyc][key], rel=1e-3), (key, cyc)


def test_fastsim_hybrid_battery_map_over_c_rate_and_temperature_gives_its_resistance():
    """The 2021 Sonata Hybrid's battery efficiency is a map over C-rate and temperature: read at
    the reference power's C-rate (20 kW of 1.6 kWh: 12.5 C, clamped to the grid's 5 C as FASTSim
    clamps) and 23 °C (the grid's nearest to FASTSim's 22 °C ambient), η = 0.864026, R =
    (1 − η)·Voc²/P as for a constant efficiency. Before: the default resistance of a 1.6 kWh
    pack, 5.9 Ω, which capped the battery at 5.5 kW (now 37 kW)."""
    from tractive.io.importers.fastsim_hybrid import HEV_BATTERY_REFERENCE_POWER
    from tractive.physics.powertrain import Battery

    r = quiet(import_fastsim, SONATA)
    bat, eng = r.vehicle.battery, r.vehicle.engine
    assert bat is not None and eng is not None
    voc = Battery(capacity=1.0).ocv(eng.soc_target)
    expect = (1.0 - 0.864025853742296) * voc**2 / HEV_BATTERY_REFERENCE_POWER
    assert bat.resistance == pytest.approx(expect, rel=1e-12)
    assert voc**2 / (4 * bat.resistance) > 30e3
    row = next(m for m in r.mapping if m[0] == "battery.resistance")
    assert "CRateTemperature map" in row[2] and "clamped to 5 C" in row[2] and "23 °C" in row[2]
    assert not any("res.eff_interp" in n for n in r.not_imported)


@pytest.mark.parametrize(
    ("old", "new"),
    [
        (
            "                data:\n                  - 23.0",
            "                data:\n                  - .nan",
        ),
        (
            "                dim:\n                  - 4\n",
            "                dim:\n                  - 5\n",
        ),
    ],
)
def test_fastsim_battery_map_unreadable_is_not_imported(old, new):
    """Found by the fuzz: a NaN in the temperature grid picked a column at random, and a
    ``dim`` that does not count its data (FASTSim refuses both) was read anyway. Now the map
    is not imported, a line says so and the default resistance is used."""
    text = SONATA.read_text()
    assert old in text
    r = quiet(import_fastsim, text.replace(old, new, 1))
    assert any("res.eff_interp: battery efficiency map" in n for n in r.not_imported)
    assert not any(m[0] == "battery.resistance" for m in r.mapping)


def test_engine_efficiency_zero_only_at_zero_power():
    """η = 0 is accepted at zero power only (the fuel over the first interval then tends to
    Pmax·x1/η1), anywhere else it is a one-line error naming the field."""
    from tractive.physics.engine import Engine

    e = Engine(max_power=1e5, efficiency_map=[[0, 0], [0.5, 0.3], [1, 0.3]])
    assert e.fuel_power(1.0) == pytest.approx(1e5 * 0.5 / 0.3)
    assert e.fuel_power(0.0) == 0.0
    with pytest.raises(ParameterError, match="0 allowed at zero power") as exc:
        Engine(max_power=1e5, efficiency_map=[[0, 0.1], [0.5, 0.0], [1, 0.3]])
    assert exc.value.field == "efficiency_map"


def test_motor_map_fit_reproduces_a_loss_model_map():
    """The fit of the loss model to a motor map over power: exact on a map made by the model."""
    x = np.array([0.0, 0.02, 0.05, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0])
    eta = np.where(x > 0, x / (x + 0.05 * x * x + 0.004 + (x == 0)), 0.8)
    s_cu, s_c, rms = fit_motor_losses(x, eta)
    assert (s_cu, s_c) == (pytest.approx(0.05, rel=1e-6), pytest.approx(0.004, rel=1e-6))
    assert rms < 1e-9
    bolt = import_fastsim(BOLT).vehicle
    assert bolt.electric_drive is not None
    d = bolt.electric_drive
    # the Bolt's map, kept as FASTSim's: 0.9565 at 10 %, 0.9876 at 40 %, 0.9669 at 100 % of
    # 149 kW (FASTSim 3.1), at any speed (the map has none)
    for frac, eff in ((0.1, 0.9565), (0.4, 0.9876), (1.0, 0.9669)):
        for v in (5.0, 30.0):
            f = frac * bolt.max_power / v
            assert d.efficiency(f, v, bolt.max_power) == pytest.approx(eff, abs=1e-4)
    # a map tractive cannot hold as it is (over [0.1, 1]) is still fitted by the loss model
    x, eta = [0.1, 0.5, 1.0], [0.9, 0.95, 0.93]
    assert fastsim_motor_map(x, eta) is None
    assert fastsim_motor_map([0.0, 1.0], [0.8, 0.9]) == {
        "power_fraction": [0.0, 1.0],
        "efficiency": [0.8, 0.9],
        "generating": [0.8, 0.8],
    }
    sym = fastsim_motor_map([-1.0, 0.0, 1.0], [0.7, 0.8, 0.9])
    assert sym == {"power_fraction": [0.0, 1.0], "efficiency": [0.8, 0.9], "generating": [0.8, 0.7]}
    trip = follow_cycle(bolt, "udds")
    assert trip.status == "ok" and trip.ledger.relative_electric_residual <= 1e-9


def test_epa_conventional_row_gets_the_default_engine_of_its_fuel():
    ford = quiet(vehicle_from_epa_testcar, TSTCAR, "6")
    assert ford.engine is not None and ford.engine.efficiency_map == ()
    assert ford.engine.map_arrays("petrol")[1].max() == 0.36  # FASTSim's default SI map
    assert ford.transmission_efficiency == 0.92 and ford.auxiliary_power == 700.0  # FASTSim's
    trip = follow_cycle(ford, "hwfet")
    assert trip.status == "ok" and trip.fuel_energy > 0
    assert 3.0 < trip.summary()["fuel_l_per_100km"] < 20.0


def test_fastsim_unit_variants_are_converted_and_two_variants_refused():
    text = FUSION.read_text()
    text = text.replace("mass_kilograms: 1644.2724500334996", "mass_pounds: 3625.0")
    text = text.replace("pwr_out_max_watts: 130500.0", "pwr_out_max_kilowatts: 130.5")
    v = import_fastsim(text).vehicle
    assert v.total_mass == pytest.approx(3625 * LB)
    assert v.max_power == pytest.approx(130500.0)
    both = FUSION.read_text().replace("pwr_aux_base_watts: 700.0", "pwr_aux_base_watts: 700.0\n"
                                      "pwr_aux_base_kilowatts: 0.7")  # fmt: skip
    with pytest.raises(ParameterError, match="pwr_aux_base: give one unit variant"):
        import_fastsim(both)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("name: x\npt_type: [unclosed\n", "not valid YAML"),
        ("name: just a mapping\n", "not a FASTSim 3 vehicle file"),
        ("pt_type:\n  Tram: {}\nchassis: {}\n", "pt_type: expected one of"),
    ],
)
def test_fastsim_bad_files_are_one_line_errors(text, match):
    with pytest.raises(ParameterError, match=match) as exc:
        import_fastsim(text)
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        ("  drive_type: FWD", "  drive_type: [FWD]", "drive_type: expected one of"),
        ("      min_soc: 0.25", "      min_soc: 0.99", "min_soc: must be below max_soc"),
        ("      min_soc: 0.25", "      min_soc: abc", "min_soc: must be a number in"),
        ("    transmission:\n", "    transmission: 0.98\n    other:\n", "expected a table"),
        ("    fs:\n", "    fs: petrol\n    other:\n", "fs: expected a table"),
    ],
)
def test_fastsim_parts_of_another_type_are_one_line_errors_or_defaults(old, new, match):
    """Found by a mutation fuzz of the FASTSim files (every key deleted or given a string,
    NaN, a list, ...): a table or number of another type than FASTSim writes was a traceback
    (AttributeError, TypeError, ZeroDivisionError). Now it is a one-line error naming the
    key."""
    text = PRIUS.read_text()
    assert old in text
    bad = text.replace(old, new, 1)
    with pytest.raises(ParameterError, match=match) as exc:
        quiet(import_fastsim, bad)
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize(
    ("path", "old", "new", "match"),
    [
        (PACIFICA, "second_squared: -0.3", "second_squared: 2", "minimum_dfco_deceleration: must"),
        (PACIFICA, "dfco_enabled: true", 'dfco_enabled: "true"', "dfco_enabled: expected true or"),
        (PACIFICA, "      StartStop:\n", "      StartStop: 5\n      other:\n", "StartStop: exp"),
        (SONATA, "energy_capacity_joules: 5760000.0", "energy_capacity_joules: 0", "capacity: "),
        (
            PACIFICA,
            "minimum_dfco_speed_meters",
            "minimum_dfco_sped_meters",
            r"dfco_cntrl.minimum_dfco_sped_meters_per_second: unknown key; did you mean "
            "'minimum_dfco_speed_meters_per_second'",
        ),
    ],
)
def test_fastsim_controls_and_battery_that_fastsim_refuses_are_refused(path, old, new, match):
    """Found by the fuzz, after the fixes above: a positive minimum DFCO deceleration (FASTSim
    refuses it) was imported as its magnitude, a cut-off switch of another type than a bool
    or a StartStop that is not a table silently changed the control, and a zero battery
    capacity ended in the importer's last net, a misspelt key of dfco_cntrl left the default in
    force; each is now a one-line error naming the key."""
    text = path.read_text()
    assert old in text
    with pytest.raises(ParameterError, match=match) as exc:
        quiet(import_fastsim, text.replace(old, new, 1))
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize(
    ("bad", "match"),
    [(".nan", "must be finite numbers"), (".inf", "must be finite numbers"),
     ("-0.5", r"the grid must increase \(got \[0.0, -0.5, 0.04")],
)  # fmt: skip
def test_fastsim_map_grid_not_finite_or_unsorted_names_the_key(bad, match):
    """Found by the fuzz: a NaN in the Leaf's motor-map grid was reported at the index of the
    staircase tractive builds from it (``electric_drive.map.power_fraction[1]``), and an inf or
    an unsorted grid (FASTSim's interpolator refuses it) was fitted by the loss model with a
    NumPy warning. Now each is a one-line error naming the key in the file."""
    old = "              data:\n                - 0.0\n                - 0.02\n"
    text = LEAF.read_text()
    assert old in text
    with pytest.raises(ParameterError, match=match) as exc:
        import_fastsim(text.replace(old, old.replace("0.02", bad), 1))
    assert exc.value.field == "pt_type.BatteryElectricVehicle.em.eff_interp_achieved"


ALL_FASTSIM = sorted((DATA / "fastsim").glob("*.yaml"))


@pytest.mark.parametrize("path", ALL_FASTSIM, ids=lambda p: p.stem)
def test_fastsim_resources_have_no_key_left_unread(path):
    """Every key of FASTSim's own resource files (and of its to_yaml dump) is mapped, listed as
    not imported, or known to have no effect (run state, component masses, derived maps)."""
    r = quiet(import_fastsim, path)
    assert not [n for n in r.not_imported if "does not read" in n]


@pytest.mark.parametrize(
    ("old", "new", "key"),
    [
        ("mass_kilograms: 1644.2724500334996",
         "mass_kilograms: 1644.2724500334996\nextra_unknown_key: 5", "extra_unknown_key"),
        ("  drag_coef: 0.393", "  drag_coef: 0.393\n  drag_coefficient: 0.3",
         "chassis.drag_coefficient"),
        ("      pwr_ramp_lag_seconds: 6.0", "      pwr_ramp_lag_seconds: 6.0\n      ramp_lag_s: 4",
         "pt_type.Conv.fc.ramp_lag_s"),
    ],
)  # fmt: skip
def test_fastsim_key_it_does_not_know_is_listed_not_dropped(old, new, key):
    """A key tractive does not read (a misspelling, a key of another program) is a line of
    what was not imported, not a silent loss; the file's own drag coefficient stays."""
    text = FUSION.read_text()
    assert old in text
    r = quiet(import_fastsim, text.replace(old, new, 1))
    assert f"{key}: a key tractive does not read (not imported)" in r.not_imported
    assert r.vehicle.drag_coefficient == 0.393


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        (
            "pwr_out_max_init_watts: 21750.0",
            "pwr_out_max_init_watts: -21750.0",
            r"fc\.pwr_out_max_init: must be >= 0 W",
        ),
        (
            "pwr_ramp_lag_seconds: 6.0",
            "pwr_ramp_lag_seconds: -6.0",
            r"fc\.pwr_ramp_lag: must be in \(0, 600\] s",
        ),
        (
            "pwr_ramp_lag_seconds: 6.0",
            "pwr_ramp_lag_seconds: 700.0",
            r"fc\.pwr_ramp_lag: must be in \(0, 600\] s",
        ),
        (
            "pwr_out_max_watts: 130500.0",
            "pwr_out_max_watts: 0.0",
            r"fc\.pwr_out_max: must be > 0 W",
        ),
        (
            "pwr_ramp_lag_seconds: 6.0",
            "pwr_ramp_lag_seconds: .nan",
            r"pwr_ramp_lag_seconds: must be a finite number",
        ),
        ("pwr_ramp_lag_seconds: 6.0", "pwr_ramp_lag_meters: 6.0", "has the wrong dimension"),
    ],
)
def test_fastsim_engine_ramp_out_of_range_names_the_key(old, new, match):
    """The engine power ramp's keys are checked where they are read: a negative initial power
    was FASTSim's 1/10 fallback, a negative lag dropped the ramp, a zero engine power divided by
    zero; each is now an error naming the file's key."""
    text = FUSION.read_text()
    assert old in text
    with pytest.raises(ParameterError, match=match) as exc:
        quiet(import_fastsim, text.replace(old, new, 1))
    assert "\n" not in str(exc.value) and str(FUSION) not in str(exc.value)


def test_fastsim_start_stop_times_and_a_binding_fuel_storage_limit_are_listed():
    r = quiet(import_fastsim, PACIFICA)
    lines = " ".join(r.not_imported)
    assert "StartStop.time_delay_after_stop_until_fc_can_turn_off = 1.0 s" in lines
    assert "fs:" not in lines  # 2 MW of fuel power: it cannot bind
    low = FUSION.read_text().replace("pwr_out_max_watts: 1000000.0", "pwr_out_max_watts: 100000.0")
    r = quiet(import_fastsim, low)
    assert any(n.startswith("pt_type.Conv.fs: pwr_out_max = 100000.0 W") for n in r.not_imported)
    slow = FUSION.read_text().replace("pwr_ramp_lag_seconds: 1.0", "pwr_ramp_lag_seconds: 10.0")
    assert any("fuel storage's power limit" in n for n in quiet(import_fastsim, slow).not_imported)


def test_fastsim_exponent_without_a_dot_is_a_number():
    """Found by the fuzz: ``1e5`` (a number in YAML 1.2 and in FASTSim) was read by PyYAML's
    YAML 1.1 rules as the text "1e5" and refused as not a number."""
    text = FUSION.read_text().replace("mass_kilograms: 1644.2724500334996", "mass_kilograms: 16e2")
    veh = quiet(import_fastsim, text).vehicle
    assert veh.total_mass == pytest.approx(1600.0)


def test_fastsim_negative_mass_is_named_as_the_mass():
    """Found by the fuzz: a negative vehicle mass was blamed on cargo_mass."""
    text = FUSION.read_text().replace("mass_kilograms: 1644.2724500334996", "mass_kilograms: -9")
    with pytest.raises(ParameterError, match=r"mass: must be > 0 kg \(got -9 kg\)") as exc:
        import_fastsim(text)
    assert exc.value.field == "mass"


def test_fastsim_without_mass_says_which_key_to_give():
    text = FUSION.read_text().replace("mass_kilograms: 1644.2724500334996", "mass_kilograms: ~")
    with pytest.raises(ParameterError, match="mass: the file gives no vehicle mass"):
        import_fastsim(text)


def test_fastsim_missing_file_names_it(tmp_path):
    with pytest.raises(ParameterError, match="file not found") as info:
        import_fastsim(str(tmp_path / "nope.yaml"))
    assert info.value.field == "file"  # the argument FILE, as `import epa` names it


# ---- EPA Test Car List ------------------------------------------------------------------------
def test_epa_query_of_one_car_tested_in_several_procedures():
    r = import_epa_testcar(TSTCAR, "make=Tesla,model=Model 3 Long Range AWD")
    v = r.vehicle
    assert v.name == "2022 Tesla Model 3 Long Range AWD"
    assert v.total_mass == pytest.approx(4250 * LB)
    assert v.road_load_a == pytest.approx(34.98 * LBF)
    assert v.road_load_b == pytest.approx(0.0865 * LBF / MPH)
    assert v.road_load_c == pytest.approx(0.0148 * LBF / MPH**2)
    assert v.max_power == pytest.approx(393 * HP)
    assert v.drive == "all"
    assert v.rotating_mass_factor == pytest.approx(4 * 0.815 / 0.336**2 / (4250 * LB))
    assert v.electric_drive is not None and v.battery is not None and v.engine is None
    assert v.battery.capacity == pytest.approx(75 * 3.6e6) and v.transmission_efficiency == 0.98
    assert v.energy_carrier == "electricity" and v.energy_chain == "grid-thermal-battery"
    assert "8, 9, 10, 11, 12, 13" in v.source  # the six test procedures of the car
    assert "engine and gearbox" in r.not_imported[0]


def test_epa_rows_drive_codes_fuels_and_a_negative_b():
    perf = quiet(vehicle_from_epa_testcar, TSTCAR, "model=model 3 performance awd")
    assert perf.road_load_b < 0  # EPA's fitted B (allowed while A + B·v + C·v² >= 0)
    jeep = quiet(vehicle_from_epa_testcar, TSTCAR, 0)
    assert jeep.energy_carrier == "diesel" and jeep.drive == "rear"
    assert jeep.engine is not None and jeep.engine.max_power == jeep.max_power
    assert jeep.engine.map_arrays("diesel")[1].max() == 0.42  # FASTSim's default diesel map
    ford = quiet(vehicle_from_epa_testcar, TSTCAR, "6")
    assert ford.drive == "all" and ford.energy_carrier == "petrol"  # P: part-time 4WD


def test_epa_hybrid_rows_say_they_are_imported_as_engine_cars():
    """The Test Car List has no powertrain type: a hybrid is found by its model name (Prius) or,
    for a plug-in whose name does not say so (BMW 330e), by its charge-depleting tests, and the
    report (and the CLI's warning) says that it was imported as an engine-only car."""
    prius = import_epa_testcar(TSTCAR, 28)
    assert prius.vehicle.name == "2022 TOYOTA PRIUS" and prius.vehicle.engine is not None
    line = next(x for x in prius.not_imported if x.startswith("hybrid powertrain"))
    assert "model name says 'PRIUS'" in line and 'hybrid = "parallel"' in line
    bmw = import_epa_testcar(TSTCAR, 35)  # its HWFE test
    assert "charge-depleting tests: a plug-in hybrid" in " ".join(bmw.not_imported)
    camry = import_epa_testcar(TSTCAR, "model=CAMRY")  # an engine car: no such line
    assert not any(x.startswith("hybrid") for x in camry.not_imported)
    tesla = import_epa_testcar(TSTCAR, "model=Model 3 RWD")  # a BEV with charge-depleting tests
    assert not any(x.startswith("hybrid") for x in tesla.not_imported)
    res = CliRunner().invoke(app, ["import", "epa", str(TSTCAR), "--row", "28"])
    assert res.exit_code == 0 and "hybrid powertrain" in res.output


def test_epa_ambiguous_and_empty_queries_list_candidates():
    with pytest.raises(ParameterError, match="matches 2 different vehicles") as exc:
        import_epa_testcar(TSTCAR, "model=CAMRY AWD LE/SE")
    assert "3750 lb" in str(exc.value) and "3875 lb" in str(exc.value)
    with pytest.raises(ParameterError, match=r"no row matches.*Model 3 Long Range AWD"):
        import_epa_testcar(TSTCAR, "make=Tesla,model=Model 3")
    with pytest.raises(ParameterError, match="did you mean 'model'"):
        import_epa_testcar(TSTCAR, "modle=Model 3 RWD")
    with pytest.raises(ParameterError, match=r"row: must be a data row in \[0, 35\]"):
        import_epa_testcar(TSTCAR, 36)
    for negative in (-1, "-1"):  # a negative row (--row -1) names the range too
        with pytest.raises(
            ParameterError, match=r"row: must be a data row in \[0, 35\] \(got -1\)"
        ):
            import_epa_testcar(TSTCAR, negative)


@pytest.mark.parametrize(
    ("row", "match"),
    [
        ("make=Tesla,make=Ford", r"row: 'make' given twice"),  # the second replaced the first
        (True, "row: expected a row number or key=value pairs, got True"),  # was int('True')
        (1.5, "row: expected a row number or key=value pairs, got 1.5"),
        ("1.5", "row: a row number is a whole number"),
    ],
)
def test_epa_row_given_twice_or_not_a_row_is_refused(row, match):
    with pytest.raises(ParameterError, match=match) as exc:
        import_epa_testcar(TSTCAR, row)
    assert str(TSTCAR) in str(exc.value)


@pytest.mark.parametrize(
    ("column", "value", "match"),
    [
        ("Target Coef A (lbf)", "nan", r"Target Coef A \(lbf\): data row \d+: must be finite"),
        ("Rated Horsepower", "inf", r"Rated Horsepower: data row \d+: must be finite"),
        ("Equivalent Test Weight (lbs.)", "1", r"must be >= 1000 lb, the lightest"),
        ("Test Fuel Type Description", "CNG", r"unknown fuel 'CNG'; tractive reads electricity"),
    ],
)
def test_epa_cell_out_of_range_names_its_column_and_row(tmp_path, column, value, match):
    """A NaN read as "nan lbf" (a message about units), a test weight of 1 lb blamed the
    rotating mass factor it gave, an unknown fuel named neither file nor row."""
    path = _camry(tmp_path, "edited", {column: value})
    with pytest.raises(ParameterError, match=match) as exc:
        import_epa_testcar(path, 0)
    assert str(path) in str(exc.value)


def test_epa_column_it_reads_given_twice_is_refused(tmp_path):
    """Found by an audit: pandas renames a repeated header "X.1", so the first copy was read
    without a word; a repeated column tractive does not read stays harmless."""
    text = TSTCAR.read_text(encoding="latin-1").splitlines()
    for name, ok in (("Target Coef A (lbf)", False), ("Vehicle Type", True)):
        path = tmp_path / "twice.csv"
        lines = [f"{text[0]},{name}"] + [f"{line},1" for line in text[1:]]
        path.write_text("\n".join(lines) + "\n", encoding="latin-1")
        if ok:
            assert quiet(import_epa_testcar, path, 22).vehicle.total_mass > 0
        else:
            with pytest.raises(ParameterError, match=r"Target Coef A \(lbf\): column given twice"):
                import_epa_testcar(path, 22)


def test_epa_compact_validation_table():
    v = quiet(vehicle_from_epa_testcar, COMPACT, "make=Tesla,model=Model 3 Long Range AWD")
    full = quiet(vehicle_from_epa_testcar, TSTCAR, "make=Tesla,model=Model 3 Long Range AWD")
    for name in ("total_mass", "road_load_a", "road_load_b", "road_load_c", "max_power"):
        assert getattr(v, name) == pytest.approx(getattr(full, name), rel=1e-12)
    assert v.energy_carrier == "electricity" and v.drive == "all"


def test_epa_not_a_test_car_list(tmp_path):
    p = tmp_path / "x.csv"
    p.write_text("a,b\n1,2\n")
    with pytest.raises(ParameterError, match="not an EPA Test Car List"):
        import_epa_testcar(p, 0)


# ---- TOML round trip and CLI ------------------------------------------------------------------
@pytest.mark.parametrize(
    "make",
    [
        lambda: import_fastsim(FUSION),
        lambda: import_fastsim(BOLT),
        lambda: quiet(import_fastsim, LEAF),
        lambda: quiet(import_fastsim, PACIFICA),
        lambda: import_epa_testcar(TSTCAR, 14),
        lambda: import_epa_testcar(TSTCAR, 0),
    ],
)
def test_imported_vehicle_round_trips_through_toml(tmp_path, make):
    v = make().vehicle
    path = tmp_path / "v.toml"
    v.to_toml(path)
    back = Vehicle.from_toml(path).model_dump()
    for key, value in v.model_dump().items():
        assert (
            back[key] == pytest.approx(value, rel=1e-12)
            if isinstance(value, float)
            else back[key] == value
        ), key


def test_cli_import_fastsim_writes_a_vehicle_the_cycle_command_loads(tmp_path):
    out = tmp_path / "fusion.toml"
    res = runner.invoke(app, ["import", "fastsim", str(FUSION), "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert "not imported: pt_type.Conv.fs.energy_capacity" in res.stderr
    assert "power_rise_time" in out.read_text()  # the engine power ramp
    assert "eff_interp_from_pwr_out" not in res.stderr
    assert "[engine]" in out.read_text()
    assert "wrote" in res.stdout and out.read_text().startswith("# Written by")
    cyc = runner.invoke(app, ["cycle", "--vehicle", str(out), "--cycle", "hwfet", "--json"])
    assert cyc.exit_code == 0, cyc.output
    summary = json.loads(cyc.stdout)["summary"]
    assert summary["vehicle"] == "2012 Ford Fusion" and summary["status"] == "ok"


def test_cli_import_epa_json_and_bad_input():
    res = runner.invoke(app, ["import", "epa", str(TSTCAR), "--row", "model=Model 3 RWD", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["vehicle"]["empty_mass_kg"] == pytest.approx(4250 * LB)
    assert data["vehicle"]["max_power_w"] == pytest.approx(257 * HP)
    assert data["not_imported"] and data["toml"].count("road_load_") == 3
    bad = runner.invoke(app, ["import", "epa", str(TSTCAR), "--row", "model=CAMRY AWD LE/SE"])
    assert bad.exit_code == 2 and "matches 2 different vehicles" in bad.stderr
    assert len(bad.stderr.strip().splitlines()) == 1
    missing = runner.invoke(app, ["import", "fastsim", "no-such-file.yaml"])
    assert missing.exit_code == 2 and "file not found" in missing.stderr


def test_cli_import_prints_the_toml_without_output_file():
    res = runner.invoke(app, ["import", "fastsim", str(BOLT)])
    assert res.exit_code == 0
    assert 'energy_chain = "grid-thermal-battery"' in res.stdout
    assert "not imported" in res.stderr


# ---- the benchmark's table (made-up numbers: FASTSim is not installed in CI) -----------------
def test_vs_fastsim_table_builder_on_made_up_numbers():
    path = Path(__file__).resolve().parents[1] / "benchmarks" / "vs_fastsim.py"
    spec = importlib.util.spec_from_file_location("vs_fastsim", path)
    assert spec and spec.loader
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    ours = {"rolling": 3.6e6, "air": 2 * 3.6e6, "inertia": 1.0, "traction": 1.0, "brake": 0.0}
    theirs = {"rolling": 3.6e6 * 0.999, "air": 2 * 3.6e6, "inertia": 1.0, "traction": 2.0}
    rows = mod.comparison_rows(
        {**ours, "fuel": 1.0, "fuel_chain": 2.0}, {**theirs, "brake": 0.0, "fuel": 4.0}
    )
    assert rows[-1][0] == "fuel, old constant chain 0.25" and rows[-1][3] == pytest.approx(-0.5)
    rows = rows[:-1]
    assert rows[0][:3] == ("rolling resistance", 1.0, pytest.approx(0.999))
    assert rows[0][3] == pytest.approx(1 / 999)
    assert rows[3][3] == pytest.approx(-0.5) and rows[-1][3] == pytest.approx(-0.75)
    assert rows[4][3] != rows[4][3]  # 0 / 0: NaN, not an error
    assert "+0.100 %" in mod.format_rows(rows)
    keys = [k for k, _ in mod.HEV_ROWS]
    hev = mod.table_rows(
        mod.HEV_ROWS, {k: 2.0 for k in keys}, {k: 1.0 for k in keys} | {"brake": 0.0}
    )
    assert [r[0] for r in hev][4:6] == ["braking at the wheel (negative)", "fuel (charge-balanced)"]
    assert hev[0][3] == pytest.approx(1.0) and hev[4][3] != hev[4][3]


def test_cli_import_epa_conventional_row_writes_an_engine_the_cycle_command_drives(tmp_path):
    out = tmp_path / "jeep.toml"
    res = runner.invoke(app, ["import", "epa", str(TSTCAR), "--row", "0", "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert "warning: not imported: engine and gearbox" in res.stderr
    assert "[engine]" in out.read_text()
    cyc = runner.invoke(app, ["cycle", "--vehicle", str(out), "--cycle", "udds", "--json"])
    assert cyc.exit_code == 0, cyc.output
    assert json.loads(cyc.stdout)["summary"]["fuel_l_per_100km"] > 0


def _subclasses(cls):
    for sub in cls.__subclasses__():
        yield sub
        yield from _subclasses(sub)


def test_cli_import_json_names_the_unit_of_every_part():
    """``import --json``: the engine, battery and motor of a vehicle carry their unit in the key
    as the vehicle's own fields do (they were SI numbers without one: engine.idle_speed 83.8,
    battery.capacity 2.4e8), and every unit of every model has a key suffix."""
    from tractive._model import TractiveModel
    from tractive.cli.importing import _SUFFIX

    for model in _subclasses(TractiveModel):
        units = {**model._units, **getattr(model, "_lists", {})}
        assert set(units.values()) - {"dimensionless"} <= set(_SUFFIX), model.__name__
    res = runner.invoke(app, ["import", "fastsim", str(FUSION), "--json"])
    assert res.exit_code == 0, res.output
    engine = json.loads(res.stdout)["vehicle"]["engine"]
    assert {"max_power_w", "idle_speed_rad_per_s", "launch_speed_mps"} <= set(engine)
    assert "idle_speed" not in engine and "max_power" not in engine
    res = runner.invoke(app, ["import", "fastsim", str(BOLT), "--json"])
    assert res.exit_code == 0, res.output
    vehicle = json.loads(res.stdout)["vehicle"]
    assert "capacity_j" in vehicle["battery"] and "resistance_ohm" in vehicle["battery"]
    assert "regen_power_w" in vehicle["electric_drive"]


# ---- audit of the importers' silent defaults ------------------------------------------------
FUSION_MASS = 1644.2724500334996  # kg, the Fusion's mass_kilograms


@pytest.mark.parametrize(
    ("old", "new", "radius"),
    [
        ("num_wheels: 4", "num_wheels: 4.0", 0.326),
        ("wheel_radius_meters: 0.326", "wheel_radius_inches: 12.83", 12.83 * 0.0254),
    ],
)
def test_fastsim_wheel_inertia_of_a_float_count_or_inches_is_kept(old, new, radius):
    """Found by an audit: ``num_wheels: 4.0`` (not an int) or ``wheel_radius_inches`` (a unit
    not in FASTSIM_UNITS) made the importer drop the wheels and take the default λ = 0.1
    (UDDS fuel +2.6 %), with ``defaults`` saying the file had no wheel inertia. Now λ =
    n·J/(r²·Mtot) = 4·0.82/(0.326²·1644.27) = 0.018770 (12.83 in = 0.325882 m: 0.018784)."""
    text = FUSION.read_text()
    assert old in text
    report = import_fastsim(text.replace(old, new))
    hand = 4 * 0.82 / (radius**2 * FUSION_MASS)
    assert hand == pytest.approx(0.018770 if radius == 0.326 else 0.018784, abs=1e-6)
    assert report.vehicle.rotating_mass_factor == pytest.approx(hand, rel=1e-12)
    assert not any("rotating_mass_factor" in d for d in report.defaults)


def test_fastsim_unknown_unit_suffix_is_read_by_pint_or_an_error_naming_the_key():
    """Found by an audit: ``cg_height_inches: 20.87`` gave no centre_of_gravity_height and no
    word (a suffix not in FASTSIM_UNITS was skipped). Now a unit pint knows is converted
    (20.87 in = 0.530098 m), an ending that is no unit is an error naming the key, and a count
    in text or not whole is an error naming num_wheels; a wheel inertia without its radius is
    listed as not imported, not called absent."""
    text = FUSION.read_text().replace("cg_height_meters: 0.53", "cg_height_inches: 20.87")
    v = import_fastsim(text).vehicle
    assert v.centre_of_gravity_height == pytest.approx(20.87 * 0.0254, rel=1e-12)
    bad = FUSION.read_text().replace("cg_height_meters: 0.53", "cg_height_inchez: 20.87")
    with pytest.raises(ParameterError, match=r"cg_height_inchez: unknown unit 'inchez'") as e:
        import_fastsim(bad)
    assert "\n" not in str(e.value)
    for wheels in ('"4"', "4.5", "0", "true"):
        bad = FUSION.read_text().replace("num_wheels: 4", f"num_wheels: {wheels}")
        with pytest.raises(ParameterError, match=r"chassis.num_wheels: must be a whole number"):
            import_fastsim(bad)
    partial = import_fastsim(FUSION.read_text().replace("  wheel_radius_meters: 0.326\n", ""))
    assert any("without wheel_radius" in line for line in partial.not_imported)
    assert not any("no wheel inertia in the file" in d for d in partial.defaults)


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        ("wheel_fric_coef: 0.7", "wheel_fric_coef: -0.7", r"wheel_fric_coef: must be in \(0, 2\]"),
        (
            "drive_axle_weight_frac: 0.59",
            "drive_axle_weight_frac: -0.59",
            r"drive_axle_weight_frac: must be in \(0, 1\]",
        ),
        (
            "wheel_base_meters: 2.72",
            "wheel_base_meters: -2.72",
            r"wheel_base: must be in \(0, 500\] m \(got -2.72 m\)",
        ),
    ],
)
def test_fastsim_negative_chassis_values_are_errors_not_sign_flipped(old, new, match):
    """Found by an audit: a negative friction coefficient, driven-axle share or wheelbase was
    imported as its magnitude (0.7, 0.59, 2.72 m); only FASTSim 2's negative CG height (rear
    drive) is meant so. Now they are errors naming the key and the allowed range; −0.53 m of
    CG height is still 0.53 m."""
    text = FUSION.read_text()
    assert old in text
    with pytest.raises(ParameterError, match=match) as exc:
        import_fastsim(text.replace(old, new))
    assert "\n" not in str(exc.value)
    cg = import_fastsim(text.replace("cg_height_meters: 0.53", "cg_height_meters: -0.53"))
    assert cg.vehicle.centre_of_gravity_height == 0.53


def _camry_row() -> dict:
    """Data row 22 of the EPA sample, the 2022 Toyota Camry (3875 lb), by column."""
    import csv

    with TSTCAR.open(newline="") as f:
        rows = list(csv.DictReader(f))
    assert rows[22]["Equivalent Test Weight (lbs.)"] == "3875"
    return rows[22]


def _camry(tmp_path, name, changes):
    """A one-row EPA file of the Camry with ``changes`` {column: text}."""
    import csv

    row = {**_camry_row(), **changes}
    path = tmp_path / f"{name}.csv"
    with path.open("w", newline="") as f:
        out = csv.DictWriter(f, fieldnames=list(row))
        out.writeheader()
        out.writerow(row)
    return path


def test_epa_zero_test_weight_is_an_error_naming_the_weight(tmp_path):
    """Found by an audit: ``Equivalent Test Weight (lbs.)`` = 0 gave ``internal error:
    ZeroDivisionError`` (exit 1): λ = 4·0.815/(0.336²·Mtot) divided by it before the Vehicle
    checked the mass. Now a ParameterError naming the column (exit 2), as for a negative
    weight; the wheel-inertia factor itself refuses a mass <= 0 (at 1757.67 kg it is
    4·0.815/(0.336²·1757.67) = 0.016429)."""
    from tractive.io.importers.powertrain import wheel_inertia_factor

    for weight in ("0", "-3875", "nan"):
        path = _camry(tmp_path, f"etw{weight}", {"Equivalent Test Weight (lbs.)": weight})
        match = r"Equivalent Test Weight \(lbs.\): .*(>= 1000 lb|finite)"
        with pytest.raises(ParameterError, match=match):
            quiet(import_epa_testcar, path, 0)
    res = runner.invoke(app, ["import", "epa", str(tmp_path / "etw0.csv"), "--row", "0"])
    assert res.exit_code == 2 and "Equivalent Test Weight (lbs.)" in res.stderr
    assert wheel_inertia_factor(3875 * LB) == pytest.approx(0.016429, abs=1e-6)
    with pytest.raises(ParameterError, match="empty_mass: must be > 0 kg"):
        wheel_inertia_factor(0.0)


def test_fastsim_unknown_fuel_and_numbers_given_as_text_are_errors():
    """Found by an audit: ``fs.fuel_type: CNG`` (or E85, anything unknown) became petrol without
    a word, ``res.chrg_eff: "0.9"`` left the default 0.86, and ``transmission.eff_interp:
    "0.875"`` was listed as "an efficiency map". Now each is an error naming the key (the
    fuels known listed); Diesel is still diesel and ``chrg_eff: 0.9`` gives 0.9."""
    text = FUSION.read_text()
    for fuel in ("CNG", "E85"):
        with pytest.raises(ParameterError, match=r"fs.fuel_type: unknown fuel .* gasoline"):
            import_fastsim(text.replace("fuel_type: ~", f"fuel_type: {fuel}"))
    diesel = quiet(import_fastsim, text.replace("fuel_type: ~", "fuel_type: Diesel"))
    assert diesel.vehicle.energy_carrier == "diesel"
    with pytest.raises(ParameterError, match=r"transmission.eff_interp: expected a number"):
        import_fastsim(text.replace("eff_interp: 0.875", 'eff_interp: "0.875"'))
    zoe = (DATA / "fastsim" / "2022_Renault_Zoe_ZE50_R135.yaml").read_text()
    assert "      min_soc: 0.029" in zoe
    good = zoe.replace("      min_soc: 0.029", "      min_soc: 0.029\n      chrg_eff: 0.9")
    assert quiet(import_fastsim, good).vehicle.battery.charger_efficiency == 0.9
    with pytest.raises(ParameterError, match=r"res.chrg_eff: expected a number, got '0.9'"):
        quiet(import_fastsim, good.replace("chrg_eff: 0.9", 'chrg_eff: "0.9"'))


def test_epa_row_of_zero_road_load_warns(tmp_path):
    """Found by an audit: a row with A = B = C = 0 (a data error: no car coasts without
    resistance) was imported without a word. Now it warns (PlausibilityWarning, not an
    error): its road load at 80 km/h is 0 of its weight, below 0.003 (data/plausibility.toml);
    the Camry's own row, (24.843 + 0.40298·49.71 + 0.015068·49.71²) lbf / 3875 lb = 0.0212,
    does not warn."""
    from tractive.errors import PlausibilityWarning

    cols = ("Target Coef A (lbf)", "Target Coef B (lbf/mph)", "Target Coef C (lbf/mph**2)")
    good = _camry(tmp_path, "camry", {})
    a, b, c = (float(_camry_row()[k]) for k in cols)
    mph = 80 / 3.6 / MPH
    assert (a + b * mph + c * mph**2) / 3875 == pytest.approx(0.0212, abs=1e-4)
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlausibilityWarning)
        kept = import_epa_testcar(good, 0)
    assert kept.vehicle.road_load_a == pytest.approx(a * LBF)
    zero = _camry(tmp_path, "zero", dict.fromkeys(cols, "0"))
    with pytest.warns(PlausibilityWarning, match=r"road load: 0 N at 80 km/h is 0 of the weight"):
        import_epa_testcar(zero, 0)
