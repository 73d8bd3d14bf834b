"""Flows, densities, capacity and level of service (seed §2.5.1, §2.5.4) against the seed's
numbers, closed forms, numeric maxima and properties."""

import inspect

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

from tractive.errors import ParameterError
from tractive.plots.flow import plot_fundamental_diagrams, plot_greenshields
from tractive.traffic import flow as F
from tractive.traffic import los

KMH = 1 / 3.6
SEED_VF = 90 * KMH  # m/s
SEED_RJ = F.from_per_km(100.0)  # veh/m

speeds = st.floats(0.5, 60.0)  # m/s
jams = st.floats(0.01, 0.3)  # veh/m (10 ... 300 veh/km)
waves = st.floats(1.0, 10.0)  # m/s
unit = st.floats(0.0, 1.0)
fast = settings(max_examples=60, deadline=None)


# ---- seed numbers ---------------------------------------------------------------------------
def test_greenshields_seed_example_q2250_vcrit45():
    """Seed §2.5.4 / Fig. 2.17: ρJ = 100 veh/km, VF = 90 km/h → Q = 2250 veh/h, v_crit = 45 km/h."""
    cap = F.greenshields_capacity(SEED_VF, SEED_RJ)
    assert round(cap.capacity_per_hour) == 2250
    assert cap.critical_speed_kmh == pytest.approx(45.0)
    assert cap.critical_density_per_km == pytest.approx(50.0)
    assert cap.capacity == pytest.approx(cap.critical_speed * cap.critical_density)


def test_bike_lane_seed_example_3p5m():
    """Seed §2.5.4 / Fig. 2.19, 3.5 m lane: ρJ ≈ 1036 bikes/km, VF ≈ 19.3 km/h, v_crit ≈ 9.6 km/h
    (the seed truncates 9.656), Q = 5002 bikes/h; 0.0275 bikes/ft² = 0.2960 bikes/m²."""
    assert F.BIKE_AREA_JAM_DENSITY == pytest.approx(0.2960, abs=5e-5)
    assert round(float(F.per_km(F.bike_lane_jam_density(3.5)))) == 1036
    assert round(F.BIKE_FREE_SPEED / KMH, 1) == 19.3
    cap = F.bike_lane_capacity()
    assert 9.6 <= cap.critical_speed_kmh < 9.7
    assert round(cap.capacity_per_hour) == 5002


def test_los_seed_example_50kmh_free_12kmh_is_F():
    """Seed §2.5.4 after Tab. 2.6: VF = 50 km/h, average 12 km/h → LOS F."""
    assert str(los.los_from_speed_ratio(12 * KMH, 50 * KMH)) == "F"


def test_urban_reference_capacities_are_the_seed_quotes_only():
    """Seed §2.5.4 text on Tab. 2.7 / 2.9: 250, 450, 570, 830, 780 vphpd — nothing else."""
    df = los.urban_reference_capacities()
    assert isinstance(df, pd.DataFrame)
    assert len(df) == 5
    by = df.set_index("case")["capacity_veh_per_h"].to_dict()
    assert by == {
        "unsignalized-left30": 250,
        "unsignalized-left05": 450,
        "signalized-III-C": 570,
        "signalized-IV-E": 830,
        "signalized-IV-E-15kmh": 780,
    }
    sig = df[df["control"] == "signalized"]
    assert (sig["left_turn_share"] == 0.10).all()
    assert df["source"].str.contains("Highway Capacity Manual 2000").all()
    row = df.set_index("case").loc["signalized-III-C"]
    assert (row["average_speed_kmh"], row["signal_spacing_m"], row["los"]) == (27.5, 330, "C")


# ---- definitions (§2.5.1) -------------------------------------------------------------------
def test_definitions_match_seed_eqs_2_3_to_2_5():
    """f = 1/TH (Eq. 2.3), ρ = 1/SH = f/v (Eq. 2.4), f = ρ·v, pphpd = NP·3600/TH."""
    assert F.per_hour(F.flow_from_headway(2.0)) == pytest.approx(1800.0)
    assert F.headway_from_flow(0.5) == pytest.approx(2.0)
    assert F.headway_from_flow(0.0) == np.inf
    assert F.space_headway(20.0, 5.0) == pytest.approx(25.0)
    assert F.density_from_space_headway(25.0) == pytest.approx(0.04)
    assert F.flow_from_density(0.04, 10.0) == pytest.approx(0.4)
    assert F.density_from_flow(0.4, 10.0) == pytest.approx(0.04)
    assert F.per_hour(F.passenger_flow(F.flow_from_headway(120.0), 80)) == pytest.approx(2400.0)
    assert F.capacity_factor(0.3, 0.6) == pytest.approx(0.5)
    assert F.per_km(F.from_per_km(28.0)) == pytest.approx(28.0)
    assert F.from_per_hour(F.per_hour(0.25)) == pytest.approx(0.25)
    np.testing.assert_allclose(F.flow_from_headway([1.0, 2.0, 4.0]), [1.0, 0.5, 0.25])


def test_converters_of_the_report_units():
    """The four converters (one factory): each its own name, parameter, docstring and unit."""
    assert F.per_hour(flow=0.5) == 1800.0
    assert F.from_per_hour(900.0) == 0.25
    assert F.per_km("20 veh/km") == pytest.approx(20.0)
    assert F.from_per_km(np.array([100.0, 28.0])).tolist() == [0.1, 0.028]
    assert str(inspect.signature(F.from_per_km)) == (
        "(density_per_km: 'ArrayLike') -> 'np.ndarray'"
    )
    assert F.per_hour.__name__ == "per_hour"
    assert F.from_per_km.__tractive_units__ == {"density_per_km": "1/km"}
    # a value with a unit converts to the same target unit, whichever unit it is given in
    assert F.from_per_hour("600 veh/h") == pytest.approx(1 / 6, rel=1e-12)
    assert F.from_per_hour("0.1 veh/s") == pytest.approx(0.1, rel=1e-12)
    assert F.from_per_km("28 veh/km") == pytest.approx(0.028, rel=1e-12)
    assert F.per_hour("600 veh/h") == pytest.approx(600.0, rel=1e-12)
    assert F.per_km.__doc__ == "Convert a density from 1/m to 1/km (veh/m → veh/km)."
    assert F.from_per_hour.__doc__ == "Convert a flow from 1/h to 1/s (veh/h → veh/s)."
    with pytest.raises(TypeError, match="per_km"):
        F.per_km(rho=1.0)


@fast
@given(
    th=st.floats(0.5, 100.0),
    v=st.just(0.0) | st.floats(0.01, 60.0),
    L=st.floats(1.0, 30.0),
)
def test_space_headway_v_th_equals_gap_plus_length(th, v, L):
    """SH = v·TH = d + L with d = v·TH − L (seed §2.5.1), and ρ·v = f when v > 0."""
    sh = F.space_headway_from_time(th, v)
    if sh >= L:
        assert F.space_headway(sh - L, L) == pytest.approx(sh)
    if v > 0:
        rho = F.density_from_space_headway(sh)
        assert F.flow_from_density(rho, v) == pytest.approx(F.flow_from_headway(th))


@fast
@given(rho=st.floats(0.0, 0.3), v=st.floats(0.01, 60.0))
def test_flow_density_speed_round_trip(rho, v):
    """f = ρ·v and ρ = f/v are inverse (seed Eq. 2.4)."""
    assert F.density_from_flow(F.flow_from_density(rho, v), v) == pytest.approx(rho, abs=1e-15)


# ---- Greenshields ---------------------------------------------------------------------------
def test_greenshields_q_equals_numeric_maximum_of_f_of_v_and_f_of_rho():
    """Q = VF·ρJ/4 at v_crit = VF/2 equals scipy's maximum of f(v) and of f(ρ)."""
    cap = F.greenshields_capacity(SEED_VF, SEED_RJ)
    by_v = minimize_scalar(
        lambda v: -F.greenshields_flow_from_speed(v, SEED_VF, SEED_RJ),
        bounds=(0, SEED_VF),
        method="bounded",
        options={"xatol": 1e-9},
    )
    assert -by_v.fun == pytest.approx(cap.capacity, rel=1e-9)
    assert by_v.x == pytest.approx(cap.critical_speed, rel=1e-6)
    by_rho = minimize_scalar(
        lambda r: -F.greenshields_flow(r, SEED_VF, SEED_RJ),
        bounds=(0, SEED_RJ),
        method="bounded",
        options={"xatol": 1e-12},
    )
    assert -by_rho.fun == pytest.approx(cap.capacity, rel=1e-9)
    assert by_rho.x == pytest.approx(cap.critical_density, rel=1e-6)


@fast
@given(vf=speeds, rj=jams, s=unit)
def test_greenshields_flow_never_exceeds_capacity(vf, rj, s):
    """f(v) <= Q and f(ρ) <= Q for every 0 <= v <= VF, 0 <= ρ <= ρJ; f = ρ(v)·v."""
    q = F.greenshields_capacity(vf, rj).capacity
    v, rho = s * vf, s * rj
    fv = F.greenshields_flow_from_speed(v, vf, rj)
    assert 0.0 <= fv <= q * (1 + 1e-12)
    assert 0.0 <= F.greenshields_flow(rho, vf, rj) <= q * (1 + 1e-12)
    r_of_v = F.greenshields_density(v, vf, rj)
    assert F.flow_from_density(r_of_v, v) == pytest.approx(fv, rel=1e-9, abs=1e-15)
    assert F.greenshields_speed(r_of_v, vf, rj) == pytest.approx(v, rel=1e-9, abs=1e-12)


# ---- triangular -----------------------------------------------------------------------------
def test_triangular_capacity_equals_numeric_maximum():
    """ρc = w·ρJ/(VF + w), Q = VF·ρc equals scipy's maximum of min(VF·ρ, w·(ρJ − ρ))."""
    w = 20 * KMH
    cap = F.triangular_capacity(SEED_VF, SEED_RJ, w)
    res = minimize_scalar(
        lambda r: -F.triangular_flow(r, SEED_VF, SEED_RJ, w),
        bounds=(0, SEED_RJ),
        method="bounded",
        options={"xatol": 1e-12},
    )
    assert -res.fun == pytest.approx(cap.capacity, rel=1e-7)
    assert res.x == pytest.approx(cap.critical_density, rel=1e-6)
    assert cap.critical_speed == SEED_VF


@fast
@given(vf=speeds, rj=jams, w=waves, s=unit)
def test_triangular_flow_never_exceeds_capacity_and_wave_speed_round_trips(vf, rj, w, s):
    """f(ρ) <= Q everywhere; triangular_wave_speed inverts triangular_capacity; f = ρ·v(ρ)."""
    cap = F.triangular_capacity(vf, rj, w)
    rho = s * rj
    f = F.triangular_flow(rho, vf, rj, w)
    assert 0.0 <= f <= cap.capacity * (1 + 1e-12)
    assert F.triangular_wave_speed(vf, rj, cap.capacity) == pytest.approx(w, rel=1e-9)
    if rho > 0:
        v = F.triangular_speed(rho, vf, rj, w)
        assert F.flow_from_density(rho, v) == pytest.approx(f, rel=1e-9, abs=1e-15)


# ---- level of service -----------------------------------------------------------------------
def test_los_from_density_matches_tab_2_5_with_bounds_to_the_better_level():
    """Tab. 2.5 (veh/km): A ≤ 7 < B ≤ 11 < C ≤ 16 < D ≤ 22 < E ≤ 28 < F."""
    km = [0, 6.9, 7, 7.01, 11, 12, 16, 20, 22, 25, 28, 28.01, 200]
    want = ["A", "A", "A", "B", "B", "C", "C", "D", "D", "E", "E", "F", "F"]
    assert los.los_from_density(F.from_per_km(km)).tolist() == want
    assert los.density_range("a") == (0.0, pytest.approx(0.007))
    assert los.density_range("F") == (pytest.approx(0.028), np.inf)


def test_los_from_speed_ratio_matches_tab_2_6():
    """Tab. 2.6: A ≥ 0.9 VF > B ≥ 0.7 > C ≥ 0.5 > D ≥ 0.4 > E ≥ 0.33 > F (0.25 VF typical F)."""
    r = np.array([1.2, 1.0, 0.9, 0.89, 0.7, 0.6, 0.5, 0.45, 0.4, 0.35, 0.33, 0.32, 0.25, 0.0])
    want = ["A", "A", "A", "B", "B", "C", "C", "D", "D", "E", "E", "F", "F", "F"]
    assert los.los_from_speed_ratio(r * 10.0, 10.0).tolist() == want
    assert los.speed_ratio_range("A") == (0.9, np.inf)
    assert los.speed_ratio_range("F") == (0.0, 0.33)


@fast
@given(km=st.floats(0.0, 500.0))
def test_los_density_round_trip(km):
    """density → letter → range contains the density (low < ρ <= high; A holds 0)."""
    rho = float(F.from_per_km(km))
    low, high = los.density_range(str(los.los_from_density(rho)))
    assert (low < rho <= high) or (rho == 0.0 and low == 0.0)


@fast
@given(ratio=st.floats(0.0, 1.5), vf=speeds)
def test_los_speed_ratio_round_trip(ratio, vf):
    """speed → letter → ratio range contains v/VF (low <= r < high), the ratio to 12 digits
    (:func:`los.speed_ratio`: a ratio at a bound within rounding is at the bound)."""
    v = ratio * vf
    low, high = los.speed_ratio_range(str(los.los_from_speed_ratio(v, vf)))
    r = float(los.speed_ratio(v, vf))
    assert low <= r < high
    assert r == pytest.approx(v / vf, rel=1e-11, abs=1e-300)


def test_los_table_comes_from_the_data_file():
    """The LOS tables are the packaged TOML (HCM 2000 as quoted in Tab. 2.5 / 2.6)."""
    df = los.los_table()
    assert df["los"].tolist() == list("ABCDEF")
    assert df["density_high_veh_per_km"].tolist()[:5] == pytest.approx([7, 11, 16, 22, 28])
    assert df["speed_ratio_low"].tolist() == [0.9, 0.7, 0.5, 0.4, 0.33, 0.0]
    assert "Highway Capacity Manual 2000" in los.los_source()


# ---- signals --------------------------------------------------------------------------------
def test_signal_capacity_is_s_g_over_c():
    """HCM: c = N·s·g/C; 1900 veh/h/lane, g = 30 s, C = 90 s → 633.3 veh/h per lane."""
    s = F.from_per_hour(1900.0)
    assert F.per_hour(los.signal_capacity(s, 30.0, 90.0)) == pytest.approx(1900 / 3)
    assert F.per_hour(los.signal_capacity(s, 30.0, 90.0, lanes=2)) == pytest.approx(3800 / 3)
    np.testing.assert_allclose(los.signal_capacity(s, [0.0, 45.0, 90.0], 90.0), [0.0, s / 2, s])


# ---- validation -----------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("call", "field"),
    [
        (lambda: F.flow_from_headway(0.0), "time_headway"),
        (lambda: F.flow_from_headway([1.0, -2.0]), "time_headway"),
        (lambda: F.headway_from_flow(-1.0), "flow"),
        (lambda: F.flow_from_density(-0.1, 10.0), "density"),
        (lambda: F.flow_from_density(0.1, -10.0), "speed"),
        (lambda: F.flow_from_density(np.nan, 10.0), "density"),
        (lambda: F.density_from_flow(0.1, 0.0), "speed"),
        (lambda: F.space_headway(-1.0, 5.0), "gap"),
        (lambda: F.density_from_space_headway(0.0), "space_headway"),
        (lambda: F.passenger_flow(0.1, -1), "occupancy"),
        (lambda: F.capacity_factor(0.1, 0.0), "capacity"),
        (lambda: F.greenshields_capacity(0.0, 0.1), "free_speed"),
        (lambda: F.greenshields_capacity(25.0, -0.1), "jam_density"),
        (lambda: F.greenshields_speed(0.11, 25.0, 0.1), "density"),
        (lambda: F.greenshields_flow(0.11, 25.0, 0.1), "density"),
        (lambda: F.greenshields_flow_from_speed(26.0, 25.0, 0.1), "speed"),
        (lambda: F.triangular_flow(0.05, 25.0, 0.1, 0.0), "wave_speed"),
        (lambda: F.triangular_wave_speed(25.0, 0.1, 2.5), "capacity"),
        (lambda: F.bike_lane_jam_density(0.0), "width"),
        (lambda: los.density_range("G"), "los"),
        (lambda: los.speed_ratio_range(""), "los"),
        (lambda: los.los_from_density(-0.001), "density"),
        (lambda: los.los_from_speed_ratio(10.0, 0.0), "free_speed"),
        (lambda: los.signal_capacity(0.5, 100.0, 90.0), "effective_green"),
        (lambda: los.signal_capacity(0.5, 30.0, 0.0), "cycle_length"),
        (lambda: los.signal_capacity(0.5, 30.0, 90.0, lanes=0), "lanes"),
    ],
)
def test_parameter_errors_name_the_field_on_one_line(call, field):
    """Bad input raises ParameterError naming the field, with a one-line message."""
    with pytest.raises(ParameterError) as exc:
        call()
    assert exc.value.field == field
    assert str(exc.value).startswith(f"{field}: ")
    assert "\n" not in str(exc.value)


# ---- plots ----------------------------------------------------------------------------------
def test_plots_write_non_empty_pngs(tmp_path):
    """Figs. 2.17 and 2.19 and the fundamental-diagram comparison are written as PNG."""
    paths = [tmp_path / n for n in ("fig217.png", "fig219.png", "fd.png")]
    plot_greenshields(SEED_VF, SEED_RJ, paths[0])
    plot_greenshields(
        F.BIKE_FREE_SPEED, float(F.bike_lane_jam_density(3.5)), paths[1], unit="bikes"
    )
    fig = plot_fundamental_diagrams(SEED_VF, SEED_RJ, 20 * KMH, paths[2])
    assert fig is not None
    for p in paths:
        assert p.stat().st_size > 10_000
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    ("speed", "free", "los"),
    [("20 km/h", "50 km/h", "D"), ("27 km/h", "30 km/h", "A"), ("63 km/h", "70 km/h", "A"),
     ("12 km/h", "30 km/h", "D"), ("9.9 km/h", "30 km/h", "E"), ("12 km/h", "50 km/h", "F")],
)  # fmt: skip
def test_a_speed_ratio_at_a_bound_belongs_to_the_better_level(speed, free, los):
    """Tab. 2.6, a bound belongs to the better level: 20/50 = 0.4 is D. Found by an audit: the
    speeds converted to m/s one by one gave 0.39999999999999997, hence E."""
    from tractive.traffic.los import los_from_speed_ratio

    assert str(los_from_speed_ratio(speed, free)) == los
