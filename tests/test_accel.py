"""Full-throttle acceleration runs (``tractive accel``, :func:`acceleration_run`)."""

from __future__ import annotations

import json

import pytest

import tractive as T
from tractive.cli.entry import main
from tractive.drive.accel import acceleration_run

G = 9.80665


def _vehicle(**kw):
    data = dict(
        name="closed-form",
        empty_mass="1000 kg",
        max_power="100 kW",
        transmission_efficiency=0.9,
        rotating_mass_factor=0.05,
        rolling_coefficient=0.0,
        drag_coefficient=0.0,
        drive="all",
        adhesion_coefficient=0.7,
        line_speed="200 km/h",
    )
    data.update(kw)
    return T.Vehicle(**data)


def test_time_matches_the_two_phase_closed_form():
    """Reference: no resistance: adhesion F = μ·W binds up to v* = ηP/F (a = F/ME, t1 =
    ME·v*/F), then constant power (t2 = ME·(v² − v*²)/(2ηP)). The kernel's power step is
    exact, the switch step is off by less than one step's worth."""
    veh = _vehicle()
    f = 0.7 * 1000 * G
    me = veh.equivalent_mass
    v_star = 0.9 * 100e3 / f
    v = 100 / 3.6
    closed = me * v_star / f + me * (v**2 - v_star**2) / (2 * 0.9 * 100e3)
    run = acceleration_run(veh, v, dt=0.01)
    assert run.time == pytest.approx(closed, abs=2e-3)
    assert list(run.bands["limit"])[:2] == ["adhesion", "adhesion"]
    assert run.bands["limit"].iloc[-1] == "power"
    assert run.bands["cumulative_time_s"].iloc[-1] == pytest.approx(run.time, rel=1e-9)


@pytest.mark.parametrize("to_kmh", [200.0, 250.0, 500.0])
def test_a_fast_car_reaches_high_speeds_by_the_closed_form(to_kmh):
    """Found by an audit: a run above 180 km/h of a car with no (or a high) top speed asked its
    trace for to_speed + 100 m/s, over the traces' 540 km/h bound, and was refused naming an
    internal field (speed_mps[1]); now the trace is capped there. Reference: the two-phase
    closed form of the test above (no resistance: the car has no top speed)."""
    veh = _vehicle(max_power="400 kW")
    f = 0.7 * 1000 * G
    me = veh.equivalent_mass
    v_star = 0.9 * 400e3 / f
    v = to_kmh / 3.6
    closed = me * v_star / f + me * (v**2 - v_star**2) / (2 * 0.9 * 400e3)
    run = acceleration_run(veh, v, dt=0.01)
    assert run.time == pytest.approx(closed, abs=2e-3)


def test_rollout_is_the_closed_form_time_to_one_foot():
    """Reference: under the adhesion limit the acceleration is a = μ·W/ME from the start, so
    the one-foot rollout point is passed at sqrt(2·0.3048 m/a); the time counted from there is
    the time from the start less that, the distance less one foot (the bands keep the start)."""
    veh = _vehicle()
    a = 0.7 * 1000 * G / veh.equivalent_mass
    v = 100 / 3.6
    full = acceleration_run(veh, v, dt=0.01)
    run = acceleration_run(veh, "100 km/h", dt="0.01 s", rollout="1 ft")
    assert run.rollout == pytest.approx(0.3048, rel=1e-12)
    assert run.rollout_time == pytest.approx((2 * 0.3048 / a) ** 0.5, rel=1e-9)
    assert run.time == pytest.approx(full.time - run.rollout_time, rel=1e-12)
    assert run.distance == pytest.approx(full.distance - 0.3048, rel=1e-12)
    assert run.bands["cumulative_time_s"].iloc[-1] == pytest.approx(full.time, rel=1e-12)
    with pytest.raises(T.ParameterError, match="rollout"):
        acceleration_run(veh, "30 km/h", rollout="9 m")  # past the 30 km/h point (5.2 m)


def test_unreachable_speed_is_infeasible_and_cli_errors_are_one_line(capsys):
    with pytest.raises(T.InfeasibleError, match="cannot reach"):
        acceleration_run("bicycle", 60 / 3.6)
    with pytest.raises(SystemExit) as exc:
        main(["accel", "--vehicle", "bicycle", "--to", "60mph"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "to_speed" in err[0]


def test_cli_accel_json(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["accel", "--vehicle", "car", "--to", "100km/h", "--json"])
    assert exc.value.code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["to_speed_kmh"] == pytest.approx(100)
    assert 5 < out["time_s"] < 20
    assert out["bands"][0]["limit"] == "adhesion"


def test_battery_limited_start_is_not_throttled_by_the_target_speed():
    """Reference: at walking pace the battery's power limit (50 kW) does not bind (P/v is far
    above the force limits), so the first step pulls the adhesion or motor force limit; the
    run reaches 100 km/h, and the power-limited part follows ηT·P closely."""
    bev = T.preset("bev-car")
    weak = bev.replace(battery=bev.battery.replace(discharge_power=50e3))
    run = acceleration_run(weak, 100 / 3.6, dt=0.05)
    r = run.trip.to_pandas()
    from tractive.physics.forces import vehicle_traction_force

    assert r["traction_force_n"].iloc[1] == pytest.approx(
        float(vehicle_traction_force(weak, 0.0)), rel=1e-6
    )
    assert 10 < run.time < 40


def test_bands_have_width_and_messages_name_the_cause():
    run = acceleration_run("car", 100 / 3.6, band=33.3333333333 / 3.6)
    assert (run.bands["to_kmh"] - run.bands["from_kmh"]).min() > 1.0
    with pytest.raises(T.ParameterError, match="below to_speed"):
        acceleration_run("car", 50 / 3.6, from_speed=50 / 3.6)
    with pytest.raises(T.InfeasibleError, match="cannot start"):
        acceleration_run("car", 50 / 3.6, grade=0.45)


def test_cli_accel_line_quotes_the_users_units(capsys):
    """--to 60mph --rollout 1ft printed "0-96.5606 km/h ... after a 0.3048 m rollout": the
    speeds to 4 digits, and the values as given beside them."""
    with pytest.raises(SystemExit) as exc:
        main(["accel", "--vehicle", "car", "--to", "60mph", "--rollout", "1ft"])
    assert exc.value.code == 0
    line = capsys.readouterr().out.splitlines()[0]
    assert line.startswith("car: 0-96.56 km/h (60mph) on 0 % in ")
    assert "after a 0.3048 m (1ft) rollout" in line
    with pytest.raises(SystemExit):
        main(["accel", "--vehicle", "car", "--to", "100"])
    assert capsys.readouterr().out.startswith("car: 0-100 km/h on 0 % in ")


def test_the_band_table_says_it_counts_from_the_standing_start(capsys):
    """Found by a new user's trial: with a rollout the headline time (9.50 s) and the bands'
    cumulative time (9.91 s) differed without a word: the bands count from the standing start;
    the table's title now says so, with the total, which equals the last cumulative time."""
    run = acceleration_run("car", 60 * 0.44704, rollout=0.3048)
    with pytest.raises(SystemExit):
        main(["accel", "--vehicle", "car", "--to", "60mph", "--rollout", "1ft"])
    out = capsys.readouterr().out
    total = run.time + run.rollout_time
    assert f"(from the standing start: {total:.2f} s in all)" in out
    assert run.bands["cumulative_time_s"].iloc[-1] == pytest.approx(total, abs=0.01)
