"""Efficiency chains (seed §2.4.4) and the ledger arithmetic."""

import numpy as np
import pytest

from tractive.errors import ParameterError, UnknownPresetError
from tractive.physics.energy import EnergyChain, EnergyLedger, chain_names, energy_chain


def test_chain_products_follow_seed():
    c = EnergyChain(generation=0.4, storage=1.0, distribution=0.9, vehicle_storage=0.95, motor=0.9)
    assert c.well_to_tank == pytest.approx(0.36)  # ηWTT = ηG·ηS·ηD
    assert c.tank_to_wheel(0.95) == pytest.approx(0.95 * 0.9 * 0.95)  # ηTTW = ηSV·ηM·ηT
    assert c.well_to_wheel(0.95) == pytest.approx(0.36 * 0.95 * 0.9 * 0.95)


def test_tank_and_primary_energy():
    c = EnergyChain(generation=0.5, motor=0.8, vehicle_storage=0.9)
    wv = c.tank_energy(100.0, 10.0, 5.0)
    assert wv == pytest.approx(100 / (0.8 * 0.9) + 10 / 0.9 - 5)
    assert c.primary_energy(wv) == pytest.approx(wv / 0.5)
    d = EnergyChain(generation=0.85, motor=0.33, auxiliary_via_motor=True)
    assert d.tank_energy(100.0, 10.0) == pytest.approx(110 / 0.33)


def test_chain_validation_and_presets():
    with pytest.raises(ParameterError, match="motor"):
        EnergyChain(generation=0.5, motor=1.5)
    with pytest.raises(UnknownPresetError):
        energy_chain("coal-steam")
    assert {"diesel", "petrol", "grid-thermal", "renewable", "food"} <= set(chain_names())


def test_ledger_residual_and_terms():
    lg = EnergyLedger(
        motor_energy=12.0,
        traction_energy=10.0,
        rolling_energy=2.0,
        air_energy=1.0,
        brake_energy=3.0,
        electric_brake_energy=2.0,
        regenerated_energy=1.0,
        translational_kinetic_energy=1.0,
        rotational_kinetic_energy=0.2,
        potential_energy=0.5,
        auxiliary_energy=4.0,
    )
    assert lg.friction_energy == 3.0
    assert lg.kinetic_energy == pytest.approx(1.2)
    assert lg.balance_residual == pytest.approx(10 - (1.2 + 0.5 + 3 + 3 + 2))
    assert lg.largest_term == 10.0
    assert set(lg.as_dict()) >= {"friction_energy", "balance_residual", "kinetic_energy"}


# ---- one source of truth (issue 8 item 7) ------------------------------------------------------
def _urban_bus_without_auxiliaries():  # type: ignore[no-untyped-def]
    import tractive as T

    return T.preset("urban-bus").replace(auxiliary_power=0.0)


def test_well_to_wheel_uses_the_transmission_efficiency_the_physics_used():
    """Reference: the definitions of seed §2.4.4 applied to the ledger terms, computed here:
    WV = WM/(ηM·ηSV) + Waux/ηSV − Wrec and ηWTW = ηWTT·WT/WV (no auxiliaries, no regeneration:
    the tank-to-wheel efficiency is WT/WV). The urban bus has stages 0.6/0.85; its scalar
    transmission_efficiency 0.8 (what the summary used before) gives another value."""
    import tractive as T

    bus = _urban_bus_without_auxiliaries()
    assert bus.transmission_stages and bus.regeneration_share == 0.0
    trip = T.simulate(bus, "demo-urban", 0.1)
    lg, c = trip.ledger, trip.chain
    wv = (
        lg.motor_energy / (c.motor * c.vehicle_storage)
        + lg.auxiliary_energy / c.vehicle_storage
        - lg.regenerated_energy
    )
    wtt = c.generation * c.storage * c.distribution
    s = trip.summary()
    assert s["well_to_wheel"] == pytest.approx(wtt * lg.traction_energy / wv, rel=1e-12)
    assert s["tank_to_wheel"] == pytest.approx(lg.traction_energy / wv, rel=1e-12)
    scalar = wtt * c.vehicle_storage * c.motor * bus.transmission_efficiency
    assert abs(s["well_to_wheel"] / scalar - 1.0) > 0.01
    # the effective ηT lies between the stages and is the motoring-weighted mean of the
    # recorded per-step efficiencies: Σ FT·ds / Σ FT·ds/ηT
    df = trip.to_pandas()
    ds = np.diff(df["position_m"].to_numpy(), prepend=0.0)
    w = df["traction_force_n"].to_numpy() * ds
    eta_mean = w.sum() / (w / df["transmission_efficiency"].to_numpy()).sum()
    assert s["transmission_efficiency"] == pytest.approx(eta_mean, rel=1e-9)
    assert 0.6 < s["transmission_efficiency"] < 0.85


def test_batches_and_trips_share_efficiencies_and_ledger_columns():
    """Reference: the single trip's summary for the same vehicles (urban bus with its 6 kW of
    auxiliaries, car): the batch row carries the same ledger columns and the same
    efficiencies, seed §2.4.4 ηWTW = WT/Wprim with the regenerated energy counted as drawn
    again (WT/(WV + Wrec)·WV/Wprim: auxiliaries in, not the chain's ηWTT·ηSV·ηM·WT/WM)."""
    import tractive as T

    rows = T.simulate_many(["urban-bus", "car"], "demo-urban", 0.1)
    for i, name in enumerate(["urban-bus", "car"]):
        trip = T.simulate(name, "demo-urban", 0.1)
        s = trip.summary()
        lg, c = trip.ledger, trip.chain
        wv, wprim = trip.tank_energy, trip.primary_energy
        wtw = lg.traction_energy / (wv + lg.regenerated_energy) * wv / wprim
        assert s["well_to_wheel"] == pytest.approx(wtw, rel=1e-12)
        assert wprim == pytest.approx(wv / c.well_to_tank, rel=1e-12)
        chain = c.well_to_tank * c.vehicle_storage * c.motor * lg.traction_energy / lg.motor_energy
        assert s["well_to_wheel"] < chain  # the auxiliaries' energy is part of WV
        for key in [*lg.columns(), "transmission_efficiency", "tank_to_wheel", "well_to_wheel"]:
            assert key in rows.columns
            if "residual" in key:  # rounding of two runs (steady cruise taken at once)
                assert abs(rows[key].iloc[i]) <= 1e-9 * lg.largest_term or key.startswith("rel")
                assert rows["relative_balance_residual"].iloc[i] <= 1e-9
            else:
                assert rows[key].iloc[i] == pytest.approx(s[key], rel=1e-9, abs=1e-12), key


def test_derived_vehicle_quantities_have_one_definition():
    """Reference: the seed's definitions computed here — Mtot = MV + Npax·Mpax + cargo,
    ME = (1 + λ)·Mtot, motor force limit = max_tractive_force (inf when not given), starting
    limit = min(motor force, μ·Mtot·g·s/(1 + x·μ)) — for the vehicle properties and for the
    kernel rows of a batch with and without a given force limit."""
    import tractive as T
    from tractive.drive.batch import vehicle_fields
    from tractive.physics.records import pack_vehicles

    vs = [
        T.preset("urban-bus"),
        T.preset("car"),
        T.preset("tram").replace(passengers=100),
        T.preset("car").replace(max_tractive_force=None, name="no-motor-limit"),
    ]
    P = pack_vehicles(vehicle_fields(vs), len(vs), vs).params
    for v, row in zip(vs, P, strict=True):
        mtot = v.empty_mass + v.passengers * v.passenger_mass + v.cargo_mass
        fm = v.max_tractive_force or float("inf")
        law = v.adhesion
        mu = law.mu0 + law.mu1 / law.mu2  # μ(v = 0): Curtius-Kniffler on rail, constant on road
        d = 1 + law.transfer * mu
        f_adh = mu * mtot * 9.80665 * (law.share / d if d > law.share else 1.0)
        assert v.total_mass == pytest.approx(mtot, rel=1e-15)
        assert v.equivalent_mass == pytest.approx((1 + v.rotating_mass_factor) * mtot, rel=1e-15)
        assert v.tractive_force_limit == pytest.approx(min(fm, f_adh), rel=1e-15)
        assert row["mtot"] == v.total_mass
        assert row["me"] == v.equivalent_mass
        assert row["fmax"] == fm
        assert (row["adh_share"], row["adh_x"], row["adh_mu0"]) == law[:3]


def test_microsimulation_ledger_columns_are_the_trip_ledger_columns():
    """Reference: a single-vehicle microsimulation of a car on a flat line and the ledger of a
    trip: the vehicle table carries every ledger column name of a trip summary, and its
    residual is the EnergyLedger residual of its own columns."""
    import tractive as T
    from tractive import microsim as ms

    sc = ms.Scenario(
        route=T.Route.simple(2000.0, grade=0.01, speed_limit=14.0),
        classes=(ms.VehicleClass("car", T.preset("car"), law="driver"),),
        demand=ms.Demand(kind="platoon", vehicles=3, initial_speed=10.0, initial_gap=20.0),
        duration=100.0,
        dt=0.5,
    )
    veh = ms.run(sc).vehicles
    trip = T.simulate("car", "demo-urban", 0.5)
    names = set(trip.ledger.columns())
    assert names <= set(veh.columns)
    kwh = 3.6e6
    resid = veh["traction_energy_kwh"] - (
        veh["kinetic_energy_kwh"]
        + veh["potential_energy_kwh"]
        + veh["rolling_energy_kwh"]
        + veh["air_energy_kwh"]
        + veh["brake_energy_kwh"]
        + veh["electric_brake_energy_kwh"]
    )
    np.testing.assert_allclose(veh["balance_residual_j"], resid * kwh, atol=1e-6)
