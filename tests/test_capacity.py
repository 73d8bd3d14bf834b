"""Capacity at minimum spacing, rail signalling and modes (seed §2.5.3, §2.5.5)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

from tractive.errors import ParameterError
from tractive.traffic import capacity as C
from tractive.traffic import modes, rail
from tractive.traffic.spacing import SpacingPolicy


def test_seed_fig_2_15_numbers_to_printed_digits():
    """Seed Fig. 2.15: TE = 0.5 s, aE = 3, aF = 5 m/s², L = 3 m → v_crit = 24.15 km/h and
    Q = 2581 veh/h (the seed truncates 2581.7)."""
    cap = C.min_spacing_capacity(0.5, 3.0, 5.0, 3.0)
    assert round(cap.critical_speed_kmh, 2) == 24.15
    assert int(cap.capacity_per_hour) == 2581
    assert not cap.at_line_speed


def test_corrected_closed_form_matches_numeric_maximum():
    """The derived Q = 1/(TE + √(2L(aF − aE)/(aE·aF))) equals the bounded-Brent maximum of f(v);
    the seed's printed root √(2L·aE·aF/(aF − aE)) does not."""
    te, ae, af, length = 0.5, 3.0, 5.0, 3.0
    res = minimize_scalar(
        lambda v: -C.min_spacing_flow(v, te, ae, af, length),
        bounds=(0.01, 60),
        method="bounded",
        options={"xatol": 1e-10},
    )
    q_num = -res.fun
    assert C.min_spacing_capacity_closed_form(te, ae, af, length) == pytest.approx(q_num, rel=1e-9)
    printed = 1.0 / (te + np.sqrt(2 * length * ae * af / (af - ae)))
    assert abs(printed - q_num) / q_num > 0.1


@settings(max_examples=100, deadline=None)
@given(
    te=st.floats(0.05, 2), ae=st.floats(0.5, 8), extra=st.floats(0.1, 10), length=st.floats(1, 200)
)
def test_property_capacity_bounds_flow(te, ae, extra, length):
    """Q >= f(v) for every speed, and the closed form equals the numeric maximum."""
    af = ae + extra
    cap = C.min_spacing_capacity(te, ae, af, length)
    v = np.linspace(0.0, 5 * cap.critical_speed + 10, 500)
    assert np.all(C.min_spacing_flow(v, te, ae, af, length) <= cap.capacity * (1 + 1e-12))
    num = C.numeric_capacity(
        lambda x: C.min_spacing_flow(x, te, ae, af, length), 10 * cap.critical_speed
    )
    assert num.capacity == pytest.approx(cap.capacity, rel=1e-7)


def test_no_interior_maximum_when_af_not_above_ae():
    """aF <= aE: f(v) grows with v, so Q is reached at the line speed (and needs one)."""
    cap = C.min_spacing_capacity(1.0, 3.0, 3.0, 4.0, line_speed=30.0)
    assert cap.at_line_speed and cap.critical_speed == 30.0
    assert cap.capacity == pytest.approx(30.0 / (1.0 * 30.0 + 4.0))
    with pytest.raises(ParameterError, match="line_speed"):
        C.min_spacing_capacity(1.0, 3.0, 2.0, 4.0)
    capped = C.min_spacing_capacity(0.5, 3.0, 5.0, 3.0, line_speed=5.0)
    assert capped.at_line_speed and capped.critical_speed == 5.0


def test_fixed_block_formulas_seed_2_5_5():
    """LB = v²/(2aE), DH = LE + LT + 2LB, TH = DH/v, Q = 3600/TH."""
    v, ae, lt, le = 20.0, 1.0, 100.0, 150.0
    lb = v * v / 2.0
    assert rail.block_length(v, ae) == lb
    assert rail.fixed_block_headway_distance(v, ae, lt, le) == le + lt + 2 * lb
    assert rail.fixed_block_headway(v, ae, lt, le) == pytest.approx((le + lt + 2 * lb) / v)
    assert rail.fixed_block_capacity(v, ae, lt, le) * 3600 == pytest.approx(3600 * v / (650.0))


@pytest.mark.parametrize("aspects", [3, 4, 5])
def test_fixed_block_optimum_is_numeric_maximum(aspects):
    """Closed-form optimum line speed against the numeric maximum of Q(v)."""
    opt = rail.fixed_block_optimum(1.2, 120.0, 150.0, aspects)
    res = minimize_scalar(
        lambda v: -rail.fixed_block_capacity(v, 1.2, 120.0, 150.0, aspects),
        bounds=(1, 100),
        method="bounded",
        options={"xatol": 1e-10},
    )
    assert opt.critical_speed == pytest.approx(res.x, rel=1e-6)
    assert opt.capacity == pytest.approx(-res.fun, rel=1e-10)


def test_more_aspects_more_capacity_and_cbtc_above_fixed_block():
    v = 80 / 3.6
    q3 = rail.fixed_block_capacity(v, 1.2, 120.0, 150.0, 3)
    q4 = rail.fixed_block_capacity(v, 1.2, 120.0, 150.0, 4)
    qm = 1 / rail.moving_block_headway(v, 1.2, 120.0, 2.0, 50.0)
    assert q3 < q4 < qm


def test_station_headway_limits_line():
    """With a 30 s dwell the station headway (dwell + clearing time) exceeds the line headway."""
    rc = rail.rail_line_capacity(
        80 / 3.6, 1.4, 120.0, dwell_time=30.0, acceleration=1.0, train_capacity=1000
    )
    sep = 150.0 + rail.block_length(80 / 3.6, 1.4)
    assert rc.station_headway == pytest.approx(30.0 + np.sqrt(2 * (120 + sep) / 1.0))
    assert rc.limited_by == "station" and rc.headway == rc.station_headway
    assert rc.passengers_per_hour == pytest.approx(rc.trains_per_hour * 1000)
    open_line = rail.rail_line_capacity(80 / 3.6, 1.4, 120.0)
    assert open_line.limited_by == "line" and open_line.station_headway == 0.0
    with pytest.raises(ParameterError, match="signalling"):
        rail.rail_line_capacity(20.0, 1.0, 100.0, signalling="telepathy")
    with pytest.raises(ParameterError, match="aspects"):
        rail.block_length(20.0, 1.0, aspects=2)


def test_policy_flow_uses_the_same_safe_distance():
    p = SpacingPolicy(reaction_time=0.5, emergency_deceleration=3.0, failure_deceleration=5.0)
    v = np.linspace(1, 30, 7)
    assert C.policy_flow(v, p, 3.0) == pytest.approx(C.min_spacing_flow(v, 0.5, 3.0, 5.0, 3.0))


def test_compare_modes_table():
    df = modes.compare_modes()
    assert set(modes.mode_names()) == set(df["mode"])
    assert (df["capacity_veh_per_h"] > 0).all()
    row = df.set_index("mode")
    # automation raises the road capacity; CBTC beats fixed block for the same metro
    assert (
        row.loc["car-automated", "capacity_veh_per_h"] > row.loc["car-driver", "capacity_veh_per_h"]
    )
    assert (
        row.loc["metro-cbtc", "capacity_veh_per_h"]
        >= row.loc["metro-fixed-block", "capacity_veh_per_h"]
    )
    assert (df["capacity_full_pax_per_h"] >= df["capacity_occupancy_pax_per_h"]).all()
    with pytest.raises(ParameterError, match="mode"):
        modes.compare_modes(["zeppelin"])


def test_modes_say_whether_a_station_dwell_is_included():
    """Found by a new user's trial: a bus lane (1191 veh/h, 107,210 pphpd without stops) looked
    like twice a metro line (with its 30 s station dwell); each row now says which (the dwell
    of data/modes.toml, or none: an open line), in the table and on the plot's ticks."""
    import tomllib
    from importlib import resources

    data = tomllib.loads((resources.files("tractive") / "data" / "modes.toml").read_text())
    row = modes.compare_modes().set_index("mode")
    for name in modes.mode_names():
        m = data.get(name) or data.get("modes", {}).get(name, {})
        dwell = m.get("dwell_time")
        want = "none" if dwell in (None, 0, "0 s") else f"{float(str(dwell).split()[0]):g} s dwell"
        assert row.loc[name, "stations"] == want, name
    assert row.loc["metro-fixed-block", "stations"] == "30 s dwell"
    assert row.loc["bus-driver", "stations"] == "none"


def test_gentle_leader_flow_uses_the_exact_worst_case_gap():
    """aF < aE (issue 8): at 20 m/s, TE 1 s, aE 3, aF 2 m/s², L 4.5 m the safe gap is the
    closest approach while both brake, aE·aF·TE²/(2(aE − aF)) = 3 m, so f = 20/(3 + 4.5) veh/s =
    9600 veh/h (Eq. 2.6 with max(aF, aE) would give 20 m and 2,940 veh/h); the flow still grows
    with speed, so the capacity is the flow at the line speed."""
    assert C.min_spacing_flow(20.0, 1.0, 3.0, 2.0, 4.5) * 3600 == pytest.approx(9600.0)
    v = np.linspace(1.0, 40.0, 80)
    assert np.all(np.diff(C.min_spacing_flow(v, 1.0, 3.0, 2.0, 4.5)) > 0)
    cap = C.min_spacing_capacity(1.0, 3.0, 2.0, 4.5, line_speed=20.0)
    assert cap.at_line_speed and cap.capacity_per_hour == pytest.approx(9600.0)


def test_moving_block_optimum_agrees_with_a_numerical_maximum():
    """Q(v) = v/(TE·v + v²/(2aE) + M + LT) maximised numerically (scipy) against the closed
    form v = √(2aE(M + LT)), Q = 1/(TE + 2√((M + LT)/(2aE))). Found by an audit: the
    moving-block report gave the fixed-block optimum (129.6 trains/h below its own 217)."""
    from scipy.optimize import minimize_scalar

    from tractive.traffic.rail import moving_block_headway, moving_block_optimum
    from tractive.traffic.report import rail_report

    ae, lt, te, m = 1.4, 120.0, 1.0, 50.0
    opt = moving_block_optimum(ae, lt, te, m)
    num = minimize_scalar(lambda v: moving_block_headway(v, ae, lt, te, m), bounds=(1, 100),
                          method="bounded", options={"xatol": 1e-9})  # fmt: skip
    assert opt.critical_speed == pytest.approx(num.x, rel=1e-5)
    assert opt.capacity == pytest.approx(1.0 / num.fun, rel=1e-9)
    r = rail_report(22.22, ae, lt, signalling="moving-block", aspects=3, sighting_margin=150.0,
                    system_delay=te, safety_margin=m)  # fmt: skip
    assert r["optimum_capacity_trains_per_h"] >= r["capacity_trains_per_h"]
    assert r["optimum_capacity_trains_per_h"] == pytest.approx(opt.capacity * 3600)


@pytest.mark.parametrize(
    ("call", "field"),
    [
        (lambda R: R.rail_line_capacity(22.22, -5, 120, signalling="moving-block", dwell_time=30),
         "emergency_deceleration"),
        (lambda R: R.rail_line_capacity(22.22, 0, 120, signalling="moving-block"),
         "emergency_deceleration"),
        (lambda R: R.rail_line_capacity(22.22, 1.4, -100, signalling="moving-block"),
         "train_length"),
        (lambda R: R.moving_block_headway(20, 1.4, 120, -5, -500), "system_delay"),
        (lambda R: R.station_headway(30, -120, 1, 300), "train_length"),
        (lambda R: R.block_length(-20, 1.4), "line_speed"),
        (lambda R: R.fixed_block_optimum(1.4, 120, 150, 2), "aspects"),
        (lambda R: R.fixed_block_optimum(-1.4, 120), "emergency_deceleration"),
        (lambda R: R.rail_speed_grid(20, 1.4, 120, aspect=10), "aspect"),
    ],
)  # fmt: skip
def test_rail_inputs_out_of_range_are_refused(call, field):
    """Found by an audit: a negative deceleration gave 76.8 trains/h, a negative train length
    538, a negative delay a negative headway, two aspects a ZeroDivisionError and a misspelt
    option was ignored."""
    from tractive.traffic import rail as R

    with pytest.raises(ParameterError, match=rf"^{field}:"):
        call(R)


@pytest.mark.parametrize(
    ("call", "field"),
    [
        (lambda: C.min_spacing_capacity_closed_form(-5, 3, 5, 3), "reaction_time"),
        (lambda: C.min_spacing_capacity_closed_form(0.5, 0, 5, 3), "emergency_deceleration"),
        (lambda: C.min_spacing_capacity_closed_form(0.5, 3, 5, -3), "vehicle_length"),
        (lambda: C.min_spacing_critical_speed(-3, 5, 3), "emergency_deceleration"),
        (lambda: C.numeric_capacity(lambda v: v, -5), "line_speed"),
    ],
)
def test_spacing_capacity_inputs_out_of_range_are_refused(call, field):
    """Found by an audit: -876.9 veh/h from a negative reaction time, a ZeroDivisionError
    for aE = 0, NaN for L < 0, a capacity of -5 for a negative line speed."""
    with pytest.raises(ParameterError, match=rf"^{field}:"):
        call()


def test_signal_capacity_bounds_and_message():
    from tractive.traffic.los import signal_capacity

    with pytest.raises(ParameterError, match=r"effective_green: must be <= cycle_length 90 s"):
        signal_capacity(0.5, 100.0, 90.0)
    with pytest.raises(ParameterError, match=r"^lanes: must be a whole number"):
        signal_capacity(0.5, 30.0, 90.0, lanes=1.5)
    with pytest.raises(ParameterError, match=r"^saturation_flow:"):
        signal_capacity(1e9 / 3600.0, 30.0, 90.0)  # a unit slip
    assert float(signal_capacity(0.5, 30.0, 90.0, lanes=2)) == pytest.approx(2 * 0.5 * 30 / 90)
