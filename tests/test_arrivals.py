"""Random flows and queues (seed §2.6) against integrals, explicit sums and a simulation."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.stats import norm

from tractive.errors import ParameterError
from tractive.traffic import arrivals as A
from tractive.traffic import monte_carlo as MC

LAM = 600 / 3600  # 600 veh/h in 1/s
TR = 30.0  # s


# ---- headways -------------------------------------------------------------------------------
@pytest.mark.parametrize("lam", [0.01, 0.1, 1 / 6, 2.0])
def test_headway_pdf_against_quad_integrals(lam):
    """pdf(tH) integrates to 1; its mean and variance equal 1/λ and 1/λ² (seed §2.6)."""
    total, _ = quad(lambda t: A.headway_pdf(t, lam), 0, np.inf)
    mean, _ = quad(lambda t: t * A.headway_pdf(t, lam), 0, np.inf)
    second, _ = quad(lambda t: t * t * A.headway_pdf(t, lam), 0, np.inf)
    assert total == pytest.approx(1.0, rel=1e-9)
    assert mean == pytest.approx(A.headway_mean(lam), rel=1e-8)
    assert mean == pytest.approx(1 / lam, rel=1e-8)
    assert second - mean**2 == pytest.approx(A.headway_variance(lam), rel=1e-7)
    assert A.headway_variance(lam) == pytest.approx(1 / lam**2)


def test_headway_cdf_against_integral_of_pdf_and_zero_before_zero():
    """cdf(t) = ∫0^t pdf; both vanish for t < 0 (seed Fig. 2.21)."""
    t = np.array([-5.0, -1e-9, 0.0, 3.0, 10.0, 100.0])
    cdf = A.headway_cdf(t, 0.1)
    expected = [quad(lambda x: A.headway_pdf(x, 0.1), 0, max(v, 0))[0] for v in t]
    np.testing.assert_allclose(cdf, expected, rtol=1e-10, atol=1e-15)
    assert A.headway_pdf(-1.0, 0.1) == 0.0
    assert A.headway_pdf(0.0, 0.1) == pytest.approx(0.1)


def test_sampled_headways_against_mean_and_variance_within_4_standard_errors():
    """200 000 seeded headways: sample mean within 4 SE of 1/λ, variance within 4 SE of 1/λ²."""
    lam, n = 0.1, 200_000
    h = A.sample_headways(lam, n, seed=20240601)
    assert h.shape == (n,) and np.all(h >= 0)
    se_mean = (1 / lam) / math.sqrt(n)
    se_var = math.sqrt(8.0 / n) / lam**2  # Var(s²) ≈ (μ4 − σ⁴)/n, μ4 = 9/λ⁴ for the exponential
    assert abs(h.mean() - 1 / lam) < 4 * se_mean
    assert abs(h.var(ddof=1) - 1 / lam**2) < 4 * se_var


def test_sample_headways_seed_accepts_int_and_generator_reproducibly():
    """The same int seed, or a Generator built from it, gives the same headways."""
    a = A.sample_headways(0.2, 5, seed=7)
    b = A.sample_headways(0.2, 5, seed=np.random.default_rng(7))
    np.testing.assert_array_equal(a, b)


# ---- Poisson arrivals -----------------------------------------------------------------------
@settings(max_examples=60, deadline=None)
@given(
    lam=st.floats(min_value=0.0, max_value=5.0),
    t=st.floats(min_value=0.0, max_value=2000.0),
)
def test_poisson_pmf_sums_to_one_over_n(lam, t):
    """Σ_n P(n) = 1 and the pmf's mean is λt for any λ, t (seed §2.6, Fig. 2.22)."""
    mu = lam * t
    n = np.arange(int(mu + 20 * math.sqrt(mu) + 40))
    p = A.poisson_pmf(n, lam, t)
    assert np.all(p >= 0)
    assert p.sum() == pytest.approx(1.0, abs=1e-10)
    assert (n * p).sum() == pytest.approx(A.arrivals_mean(lam, t), rel=1e-9, abs=1e-9)
    assert A.arrivals_variance(lam, t) == pytest.approx(mu)
    np.testing.assert_allclose(A.poisson_cdf(n, lam, t), np.cumsum(p), rtol=1e-9, atol=1e-12)


def test_poisson_pmf_against_explicit_factorial_formula_small_counts():
    """P(n) = (λt)^n e^{−λt} / n! computed with math.factorial (seed §2.6)."""
    lam, t = 0.1, 50.0
    for n in range(15):
        exact = (lam * t) ** n * math.exp(-lam * t) / math.factorial(n)
        assert A.poisson_pmf(n, lam, t) == pytest.approx(exact, rel=1e-12)
    assert A.poisson_pmf(-1, lam, t) == 0.0
    assert A.poisson_cdf(-1, lam, t) == 0.0


def test_poisson_pmf_at_one_million_against_normal_approximation():
    """At λt = 1e6 the pmf is finite and within 1e-3 (relative) of the normal density near the
    mean (|n − λt| <= σ); a factorial-based formula would overflow."""
    mu = 1e6
    sigma = math.sqrt(mu)
    n = np.array([mu - 1000, mu - 300, mu, mu + 500, mu + 1000])
    p = A.poisson_pmf(n, 1e4, 100.0)
    assert np.all(np.isfinite(p)) and np.all(p > 0)
    approx = norm.pdf(n, loc=mu, scale=sigma)
    np.testing.assert_allclose(p, approx, rtol=1e-3)
    assert A.poisson_cdf(mu + 10 * sigma, 1e4, 100.0) == pytest.approx(1.0)
    assert A.overflow_probability(1e4, 1.0, 10_000) == pytest.approx(
        norm.sf(10_000.5, 1e4, 100), rel=0.05
    )


# ---- queue at the traffic light -------------------------------------------------------------
def test_buffer_vehicles_floor_of_buffer_over_vehicle_length():
    """NB = ⌊LB/LV⌋ (seed Fig. 2.23), robust to float ratios such as 0.3/0.1."""
    assert A.buffer_vehicles(60.0, 6.0) == 10
    assert A.buffer_vehicles(65.9, 6.0) == 10
    assert A.buffer_vehicles(0.3, 0.1) == 3
    np.testing.assert_array_equal(A.buffer_vehicles([6.0, 12.0, 100.0], 6.0), [1, 2, 16])
    assert A.buffer_vehicles([6.0, 12.0], 6.0).dtype == np.int64


@pytest.mark.parametrize("nb", [0, 1, 2, 5, 10, 15, 25])
@pytest.mark.parametrize("mu", [0.0, 0.3, 5.0, 12.0])
def test_overflow_probability_against_explicit_factorial_sum(nb, mu):
    """P(n > NB) = 1 − Σ_{n=0}^{NB} (λTR)^n e^{−λTR}/n! with math.factorial (last seed eq.)."""
    lam = mu / TR
    explicit = 1.0 - sum(mu**n * math.exp(-mu) / math.factorial(n) for n in range(nb + 1))
    got = A.overflow_probability(lam, TR, nb)
    assert got == pytest.approx(explicit, rel=1e-9, abs=1e-15)


def test_overflow_probability_seed_example_600_per_hour():
    """600 veh/h, TR = 30 s, LB = 60 m, LV = 6 m → NB = 10, λTR = 5, P(n > 10) ≈ 0.0137."""
    nb = A.buffer_vehicles(60.0, 6.0)
    assert nb == 10
    assert A.arrivals_mean(LAM, TR) == pytest.approx(5.0)
    assert A.overflow_probability(LAM, TR, nb) == pytest.approx(0.013695268598, rel=1e-9)


def test_overflow_probability_tiny_tail_is_accurate_not_one_minus_cdf():
    """Tail far below 1e-16 keeps relative accuracy (first term of the tail dominates)."""
    mu, nb = 5.0, 60
    first_terms = sum(
        math.exp(n * math.log(mu) - mu - math.lgamma(n + 1)) for n in range(nb + 1, nb + 40)
    )
    assert A.overflow_probability(mu / TR, TR, nb) == pytest.approx(first_terms, rel=1e-9)


@settings(max_examples=80, deadline=None)
@given(
    mu=st.one_of(st.just(0.0), st.floats(min_value=1e-3, max_value=1e5)),
    log_target=st.floats(min_value=-250.0, max_value=-1e-3),
)
def test_required_buffer_is_minimal(mu, log_target):
    """P(n > NB) <= target < P(n > NB − 1): the buffer is the smallest that meets the target."""
    target = 10.0**log_target
    nb = int(A.required_buffer(mu / TR, TR, target))
    assert nb >= 0
    assert A.overflow_probability(mu / TR, TR, nb) <= target
    if nb > 0:
        assert A.overflow_probability(mu / TR, TR, nb - 1) > target


def test_required_buffer_vectorised_and_length():
    """Array targets broadcast; LB = NB·LV; seed example needs 11 vehicles for 1 %."""
    nb = A.required_buffer(LAM, TR, np.array([0.5, 0.1, 0.01, 1e-6]))
    np.testing.assert_array_equal(nb, [5, 8, 11, 19])
    assert A.required_buffer_length(LAM, TR, 0.01, 6.0) == pytest.approx(66.0)
    assert A.required_buffer(0.0, TR, 1e-9) == 0


def test_bus_stop_functions_against_traffic_light_formulas():
    """Passengers between buses follow the same Poisson model (seed §2.6)."""
    rate, headway = 0.05, 600.0  # 180 pax/h, a bus every 10 min → 30 pax expected
    assert A.stop_overflow_probability(rate, headway, 40) == pytest.approx(
        A.overflow_probability(rate, headway, 40)
    )
    c = int(A.required_bus_capacity(rate, headway, 0.01))
    assert A.stop_overflow_probability(rate, headway, c) <= 0.01
    assert A.stop_overflow_probability(rate, headway, c - 1) > 0.01


# ---- simulation -----------------------------------------------------------------------------
def test_monte_carlo_interval_contains_closed_form_seed_example():
    """Simulated exponential headways over 100 000 red periods: the 99 % Wilson interval
    contains P(n > 10) for 600 veh/h, TR = 30 s, LB = 60 m, LV = 6 m."""
    nb = int(A.buffer_vehicles(60.0, 6.0))
    est = MC.overflow_monte_carlo(LAM, TR, nb, cycles=100_000, seed=12345, confidence=0.99)
    exact = float(A.overflow_probability(LAM, TR, nb))
    assert isinstance(est, MC.MonteCarloEstimate)
    assert est.cycles == 100_000 and est.confidence == 0.99
    assert est.lower <= est.probability <= est.upper
    assert est.contains(exact)
    assert est.upper - est.lower < 0.003


@pytest.mark.parametrize(("lam", "tr", "nb"), [(0.5, 20.0, 0), (0.5, 20.0, 12), (2.0, 100.0, 230)])
def test_monte_carlo_interval_contains_closed_form_other_cases(lam, tr, nb):
    """Long blocks of headways (NB = 230) and the empty buffer (NB = 0) also agree."""
    est = MC.overflow_monte_carlo(lam, tr, nb, cycles=40_000, seed=99)
    assert est.contains(float(A.overflow_probability(lam, tr, nb)))


def test_monte_carlo_zero_flow_never_overflows():
    """No arrivals: P = 0, interval [0, small]."""
    est = MC.overflow_monte_carlo(0.0, TR, 0, cycles=1000, seed=1)
    assert est.probability == 0.0 and est.lower == 0.0 and 0 < est.upper < 0.01


# ---- report ---------------------------------------------------------------------------------
def test_queue_report_seed_example():
    """The CLI's dict: inputs (flow also in veh/h), NB, λTR, P(n > NB), required buffer."""
    r = A.queue_report(LAM, TR, 60.0, 6.0, target_probability=0.001)
    assert r["flow_veh_per_h"] == pytest.approx(600.0)
    assert r["mean_headway_s"] == pytest.approx(6.0)
    assert r["buffer_vehicles"] == 10
    assert r["mean_arrivals"] == pytest.approx(5.0)
    assert r["overflow_probability"] == pytest.approx(0.0136953, rel=1e-5)
    assert r["required_buffer_vehicles"] == 13
    assert r["required_buffer_length_m"] == pytest.approx(78.0)
    assert r["meets_target"] is False
    assert "required_buffer_vehicles" not in A.queue_report(LAM, TR, 60.0, 6.0)


# ---- validation -----------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("call", "field"),
    [
        (lambda: A.overflow_probability(-0.1, TR, 10), "arrival_rate"),
        (lambda: A.queue_report(-600 / 3600, TR, 60.0, 6.0), "flow"),
        (lambda: A.headway_pdf(1.0, 0.0), "arrival_rate"),
        (lambda: A.sample_headways(-1.0, 10), "arrival_rate"),
        (lambda: A.poisson_pmf(3, 0.1, -1.0), "duration"),
        (lambda: A.poisson_pmf(2.5, 0.1, 1.0), "n"),
        (lambda: A.overflow_probability(0.1, -30.0, 10), "red_time"),
        (lambda: A.overflow_probability(0.1, 30.0, 10.5), "buffer_vehicles"),
        (lambda: A.overflow_probability(0.1, 30.0, -1), "buffer_vehicles"),
        (lambda: A.buffer_vehicles(4.0, 6.0), "buffer_length"),
        (lambda: A.buffer_vehicles(60.0, 0.0), "vehicle_length"),
        (lambda: A.buffer_vehicles(-60.0, 6.0), "buffer_length"),
        (lambda: A.required_buffer(0.1, 30.0, 0.0), "target_probability"),
        (lambda: A.required_buffer(0.1, 30.0, 1.0), "target_probability"),
        (lambda: A.required_buffer(0.1, 30.0, 1.5), "target_probability"),
        (lambda: A.required_buffer(0.1, 30.0, -0.1), "target_probability"),
        (lambda: A.queue_report(LAM, TR, 60.0, 6.0, 2.0), "target_probability"),
        (lambda: A.stop_overflow_probability(0.1, 600.0, -3), "bus_capacity"),
        (lambda: A.required_bus_capacity(-0.1, 600.0, 0.01), "passenger_rate"),
        (lambda: MC.overflow_monte_carlo(LAM, TR, 10, cycles=0), "cycles"),
        (lambda: MC.overflow_monte_carlo(LAM, TR, 10, confidence=1.0), "confidence"),
    ],
)
def test_parameter_errors_name_the_field_in_one_line(call, field):
    """Bad input raises ParameterError naming the field, one line."""
    with pytest.raises(ParameterError) as info:
        call()
    assert info.value.field == field
    assert "\n" not in str(info.value)
    assert str(info.value).startswith(f"{field}: ")


@pytest.mark.parametrize(
    ("call", "field"),
    [
        (lambda: A.poisson_pmf(None, 0.1, 10.0), "n"),
        (lambda: A.poisson_pmf(3, None, 10.0), "arrival_rate"),
        (lambda: A.overflow_probability(0.1, 30.0, [10, None]), "buffer_vehicles"),
    ],
)
def test_none_is_named_as_none_not_as_nan(call, field):
    """A missing value (None) is reported as None: NumPy would read it as NaN, and "got nan"
    names a value the caller never gave."""
    with pytest.raises(ParameterError, match="None") as info:
        call()
    assert info.value.field == field
    assert "nan" not in str(info.value)


def test_buffer_shorter_than_vehicle_message():
    """The message names the vehicle length and the buffer length with units."""
    with pytest.raises(ParameterError, match=r"must be >= vehicle_length \(6 m\), got 4 m"):
        A.buffer_vehicles(4.0, 6.0)


# ---- plots ----------------------------------------------------------------------------------
def test_plots_write_non_empty_png_files(tmp_path):
    """Figs. 2.21, 2.22 and the overflow curves are written as PNG files."""
    from tractive.plots import arrivals as P

    paths = [tmp_path / "headway.png", tmp_path / "pmf.png", tmp_path / "overflow.png"]
    P.plot_headway_pdf((0.1, 0.2), path=str(paths[0]))
    P.plot_arrivals_pmf(0.1, [10.0, 50.0, 100.0], path=str(paths[1]))
    P.plot_queue_overflow(LAM, [30.0, 60.0], path=str(paths[2]))
    for p in paths:
        data = p.read_bytes()
        assert len(data) > 5000
        assert data[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_mean_count_beyond_exact_integers_is_refused():
    """Found by a fuzz: ``tractive queue --flow 1e30veh/h --target 0.05`` hung (the buffer
    search's bisection cannot split floats of 1e30); the mean count λ·TR is now at most 1e6
    (where the Poisson tail is still accurate, see the next test)."""
    from tractive.traffic.arrivals import MAX_MEAN_COUNT, required_buffer

    with pytest.raises(ParameterError, match=r"red_time: the mean count .* <= 1e\+06"):
        required_buffer(1e30 / 3600.0, 30.0, 0.05)
    with pytest.raises(ParameterError, match=r"red_time: the mean count"):
        required_buffer(1.2e10 / 3600.0, 30.0, 1e-9)  # λTR = 1e8: the tail was 29 % low
    assert required_buffer(MAX_MEAN_COUNT, 1.0, 0.05) > MAX_MEAN_COUNT


def _tail_by_sum(k: int, mu: float) -> float:
    """P(n > k) of Poisson(mu) summed term by term in log space (an independent reference)."""
    total, j = 0.0, k + 1
    log_p = j * math.log(mu) - mu - math.lgamma(j + 1)
    while True:
        term = math.exp(log_p)
        total += term
        if term < total * 1e-17:
            return total
        j += 1
        log_p += math.log(mu) - math.log(j)


@pytest.mark.parametrize("mu", [1e3, 1e5, 1e6])
@pytest.mark.parametrize("z", [0.0, 3.0, 6.0, 8.0])
def test_overflow_probability_agrees_with_the_summed_tail_up_to_the_largest_mean(mu, z):
    """Validation against the Poisson tail summed term by term (log space): the survival
    function is accurate to 1e-6 up to MAX_MEAN_COUNT, also 6-8 standard deviations above the
    mean (found by an audit: at λTR = 1e12 the required buffer came out 785,000 vehicles
    short, the true overflow probability 1e-7 against the 1e-9 asked for)."""
    from tractive.traffic.arrivals import MAX_MEAN_COUNT, overflow_probability

    assert mu <= MAX_MEAN_COUNT
    k = int(mu + z * math.sqrt(mu))
    got = float(overflow_probability(mu, 1.0, k))
    assert got == pytest.approx(_tail_by_sum(k, mu), rel=1e-6)


def test_plots_of_large_counts_draw_a_bounded_number_of_points(tmp_path):
    """Found by an audit: ``tractive queue --buffer 1e12 --plot`` drew one point per vehicle
    (149 GiB); a count axis now has at most MAX_POINTS points, its ends included."""
    from tractive.plots import arrivals as PA

    axis = PA._axis(10**12)
    assert axis.size <= PA.MAX_POINTS and axis[0] == 0 and axis[-1] == 10**12
    assert PA._axis(50).tolist() == list(range(51))
    PA.plot_queue_overflow(1e5 / 3600, [30.0], max_buffer=10**12, path=str(tmp_path / "q.png"))
    assert (tmp_path / "q.png").stat().st_size > 5000
