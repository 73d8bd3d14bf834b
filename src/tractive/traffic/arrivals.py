"""Random vehicle flows, arrivals and the build-up of a queue (seed §2.6).

Pure, vectorised functions over NumPy arrays (arguments broadcast against each other); SI units
inside: rates in 1/s, times in s, lengths in m. Counts (``n``, ``buffer_vehicles``) are integers.

The model of the seed:

* time headways tH of a random flow are exponentially distributed with rate λ = 1/TH
  (seed §2.6, Fig. 2.21): pdf(tH) = λ·exp(−λ·tH) for tH >= 0, mean 1/λ, variance 1/λ²;
* the number n of arrivals during a time t is then Poisson distributed (seed Fig. 2.22):
  P(n) = (λt)^n·exp(−λt)/n!, mean and variance λt;
* a queue builds up during the red time TR of a traffic light (seed Fig. 2.23). With a buffer of
  length LB for NB = ⌊LB/LV⌋ vehicles the queue overflows with probability
  P(n > NB) = 1 − Σ_{n=0}^{NB} (λTR)^n·exp(−λTR)/n! (the last equation of seed §2.6).

Model assumption (stated by the seed): every vehicle in the queue leaves during the green time,
so each red period starts with an empty queue (no carry-over from cycle to cycle); likewise the
arriving bus takes all waiting passengers. If some vehicles or passengers are left behind, the
system is a general queue, which needs queueing theory and is not modelled here.

Zero rates: the headway functions need ``arrival_rate > 0`` (with no flow there are no headways);
the counting functions accept ``arrival_rate = 0`` (then n = 0 surely, P(n > NB) = 0, NB = 0).

Numerics: probabilities come from :mod:`scipy.stats.poisson` (log-space / regularised incomplete
gamma functions), never from n! directly, so they stay finite for λt = 1e6 and accurate for tail
probabilities far below 1e-16 (the survival function is used, not 1 − cdf).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.stats import poisson

from tractive._checks import as_floats, check_range
from tractive.errors import ParameterError
from tractive.units import quantities

ArrayLike = Any
Seed = int | np.random.Generator | None

__all__ = [
    "arrivals_mean",
    "arrivals_variance",
    "buffer_vehicles",
    "headway_cdf",
    "headway_mean",
    "headway_pdf",
    "headway_variance",
    "overflow_probability",
    "poisson_cdf",
    "poisson_pmf",
    "queue_report",
    "required_buffer",
    "required_buffer_length",
    "required_bus_capacity",
    "sample_headways",
    "stop_overflow_probability",
]


# ---- validation -----------------------------------------------------------------------------
def _fmt(value: float, unit: str) -> str:
    return f"{value:g} {unit}".rstrip() if unit else f"{value:g}"


def _first(arr: np.ndarray, bad: np.ndarray) -> float:
    return float(np.broadcast_to(arr, bad.shape)[bad].flat[0])


def _check_nonnegative(value: ArrayLike, field: str, unit: str, strict: bool = False) -> np.ndarray:
    """Finite and >= 0 (or > 0 when ``strict``); the message names the range and the unit."""
    return check_range(value, field, low=0.0, low_open=strict, unit=unit)


def _rate(value: ArrayLike, field: str, allow_zero: bool) -> np.ndarray:
    return _check_nonnegative(value, field, "1/s", strict=not allow_zero)


def _count(value: ArrayLike, field: str) -> np.ndarray:
    """Non-negative integer(s): accepts ints and integral floats (10.0), returns int64."""
    arr = as_floats(value, field)
    bad = ~np.isfinite(arr) | (arr < 0) | (arr != np.floor(arr))
    if np.any(bad):
        raise ParameterError(field, f"must be an integer >= 0, got {_fmt(_first(arr, bad), '')}")
    return arr.astype(np.int64)


def _integer(value: ArrayLike, field: str) -> np.ndarray:
    """Integer(s) of any sign (the argument n of a probability function), returns float."""
    arr = as_floats(value, field)
    bad = np.isnan(arr) | (np.isfinite(arr) & (arr != np.floor(arr)))
    if np.any(bad):
        raise ParameterError(field, f"must be an integer number, got {_fmt(_first(arr, bad), '')}")
    return arr


def _times(value: ArrayLike, field: str) -> np.ndarray:
    """Evaluation times of a density or distribution: any real number (s), not NaN."""
    arr = as_floats(value, field)
    if np.any(np.isnan(arr)):
        raise ParameterError(field, "must be a number (s), got nan")
    return arr


def _target(value: ArrayLike, field: str = "target_probability") -> np.ndarray:
    arr = as_floats(value, field)
    bad = ~(arr > 0) | ~(arr < 1)
    if np.any(bad):
        raise ParameterError(
            field,
            "must be in (0, 1) exclusive (0 would need an infinite buffer, 1 none), "
            f"got {_fmt(_first(arr, bad), '')}",
        )
    return arr


def _scalar(arr: np.ndarray, field: str) -> float:
    if arr.ndim != 0:
        raise ParameterError(field, f"must be a single value, got an array of shape {arr.shape}")
    return float(arr)


def _out(x: ArrayLike) -> Any:
    """0-d results become NumPy scalars, arrays stay arrays (as in
    :mod:`tractive.physics.forces`)."""
    return np.asarray(x)[()]


def _rng(seed: Seed) -> np.random.Generator:
    if isinstance(seed, bool):
        raise ParameterError("seed", f"must be None, an integer >= 0 or a Generator, got {seed!r}")
    try:
        return np.random.default_rng(seed)
    except (TypeError, ValueError):
        raise ParameterError(
            "seed", f"must be None, an integer >= 0 or a Generator, got {seed!r}"
        ) from None


# ---- headways (seed §2.6, Fig. 2.21) --------------------------------------------------------
@quantities("t", "arrival_rate")
def headway_pdf(t: ArrayLike, arrival_rate: ArrayLike) -> np.ndarray:
    """Probability density of the time headway, pdf(tH) = λ·exp(−λ·tH) for tH >= 0, else 0,
    in 1/s (seed §2.6, Fig. 2.21). ``t`` in s, ``arrival_rate`` λ = 1/TH in 1/s (> 0)."""
    tt = _times(t, "t")
    lam = _rate(arrival_rate, "arrival_rate", allow_zero=False)
    val = lam * np.exp(-lam * np.where(tt >= 0, tt, 0.0))
    return _out(np.where(tt >= 0, val, 0.0))


@quantities("t", "arrival_rate")
def headway_cdf(t: ArrayLike, arrival_rate: ArrayLike) -> np.ndarray:
    """Probability P(tH <= t) = 1 − exp(−λ·t) for t >= 0, else 0 (seed §2.6); ``t`` in s,
    ``arrival_rate`` λ in 1/s (> 0). Uses ``expm1`` so tiny λ·t keep their precision."""
    tt = _times(t, "t")
    lam = _rate(arrival_rate, "arrival_rate", allow_zero=False)
    val = -np.expm1(-lam * np.where(tt >= 0, tt, 0.0))
    return _out(np.where(tt >= 0, val, 0.0))


@quantities("arrival_rate")
def headway_mean(arrival_rate: ArrayLike) -> np.ndarray:
    """Mean time headway E{tH} = TH = 1/λ, s (seed §2.6); ``arrival_rate`` λ in 1/s (> 0)."""
    lam = _rate(arrival_rate, "arrival_rate", allow_zero=False)
    return _out(1.0 / lam)


@quantities("arrival_rate")
def headway_variance(arrival_rate: ArrayLike) -> np.ndarray:
    """Variance of the time headway σ²(tH) = 1/λ², s² (seed §2.6); λ in 1/s (> 0)."""
    lam = _rate(arrival_rate, "arrival_rate", allow_zero=False)
    return _out(1.0 / (lam * lam))


@quantities("arrival_rate")
def sample_headways(arrival_rate: float, n: int, seed: Seed = None) -> np.ndarray:
    """``n`` random time headways tH, s, exponential with rate λ (seed §2.6, Fig. 2.21).

    ``arrival_rate`` λ in 1/s (> 0, one value); ``seed`` is None, an int or a
    :class:`numpy.random.Generator` (passed to :func:`numpy.random.default_rng`).
    """
    lam = _scalar(_rate(arrival_rate, "arrival_rate", allow_zero=False), "arrival_rate")
    size = _scalar(_count(n, "n"), "n")
    return _rng(seed).exponential(1.0 / lam, size=int(size))


# ---- arrivals in a time t (seed §2.6, Fig. 2.22) --------------------------------------------
MAX_MEAN_COUNT = 1e6
"""Largest mean count λ·t of the Poisson arrivals, arrivals: up to it scipy's Poisson survival
function (``poisson.sf``, boost's regularised incomplete gamma) agrees with the tail summed
term by term in log space to 1e-6 six standard deviations above the mean, beyond it that
tail drifts (-4e-4 at 3e6, -2 % at 1e7, -29 % at 1e8: a buffer sized on it overflows more
often than asked; ``tests/test_arrivals.py``). A million vehicles in one red time, or
passengers at one stop, is far beyond any demand; before, 1e12 was allowed."""


def _mean_count(arrival_rate: ArrayLike, duration: ArrayLike, rate_field: str, time_field: str):
    lam = _rate(arrival_rate, rate_field, allow_zero=True)
    t = _check_nonnegative(duration, time_field, "s")
    mu = lam * t
    if np.any(~np.isfinite(mu)):
        raise ParameterError(time_field, f"{rate_field}·{time_field} must be finite (overflow)")
    if np.any(mu > MAX_MEAN_COUNT):
        worst = float(np.max(mu))
        raise ParameterError(
            time_field,
            f"the mean count {rate_field}·{time_field} must be <= {MAX_MEAN_COUNT:g} arrivals "
            f"(got {worst:.4g}): the Poisson tail is not accurate beyond",
        )
    return mu


@quantities("arrival_rate", "duration")
def poisson_pmf(n: ArrayLike, arrival_rate: ArrayLike, duration: ArrayLike) -> np.ndarray:
    """Probability of exactly n arrivals in a time t, P(n) = (λt)^n·exp(−λt)/n! (seed §2.6,
    Fig. 2.22); dimensionless. ``n`` integer (P = 0 for n < 0), ``arrival_rate`` λ in 1/s
    (>= 0), ``duration`` t in s (>= 0). Computed in log space (scipy), finite for λt = 1e6."""
    k = _integer(n, "n")
    mu = _mean_count(arrival_rate, duration, "arrival_rate", "duration")
    return _out(poisson.pmf(k, mu))


@quantities("arrival_rate", "duration")
def poisson_cdf(n: ArrayLike, arrival_rate: ArrayLike, duration: ArrayLike) -> np.ndarray:
    """Probability of at most n arrivals in a time t, P(N <= n) = Σ_{k<=n} P(k) (seed §2.6);
    dimensionless; arguments as in :func:`poisson_pmf` (0 for n < 0)."""
    k = _integer(n, "n")
    mu = _mean_count(arrival_rate, duration, "arrival_rate", "duration")
    return _out(poisson.cdf(k, mu))


@quantities("arrival_rate", "duration")
def arrivals_mean(arrival_rate: ArrayLike, duration: ArrayLike) -> np.ndarray:
    """Mean number of arrivals in a time t, E{n} = NA = λt = t/TH (seed §2.6); λ in 1/s,
    t in s."""
    return _out(_mean_count(arrival_rate, duration, "arrival_rate", "duration"))


@quantities("arrival_rate", "duration")
def arrivals_variance(arrival_rate: ArrayLike, duration: ArrayLike) -> np.ndarray:
    """Variance of the number of arrivals in a time t, σ²(n) = λt (Poisson, seed §2.6)."""
    return _out(_mean_count(arrival_rate, duration, "arrival_rate", "duration"))


# ---- queue at a traffic light (seed §2.6, Fig. 2.23) ----------------------------------------
@quantities("buffer_length", "vehicle_length")
def buffer_vehicles(buffer_length: ArrayLike, vehicle_length: ArrayLike) -> np.ndarray:
    """Number of vehicles a buffer holds, NB = ⌊LB/LV⌋ (seed §2.6, Fig. 2.23); int.

    ``buffer_length`` LB and ``vehicle_length`` LV in m (> 0; LV includes the gap to the next
    vehicle when standing). The buffer must hold at least one vehicle. A ratio within 1e-9
    (relative) of an integer counts as that integer, so 0.3 m / 0.1 m gives 3, not 2.
    """
    lb = _check_nonnegative(buffer_length, "buffer_length", "m", strict=True)
    lv = _check_nonnegative(vehicle_length, "vehicle_length", "m", strict=True)
    lb, lv = np.broadcast_arrays(lb, lv)
    ratio = lb / lv
    near = np.rint(ratio)
    nb = np.where(np.abs(ratio - near) <= 1e-9 * np.maximum(near, 1.0), near, np.floor(ratio))
    bad = nb < 1
    if np.any(bad):
        i = np.flatnonzero(bad)[0]
        raise ParameterError(
            "buffer_length",
            f"must be >= vehicle_length ({lv.flat[i]:g} m), got {lb.flat[i]:g} m",
        )
    return _out(nb.astype(np.int64))


def _sf(count: np.ndarray, mu: np.ndarray) -> np.ndarray:
    return np.asarray(poisson.sf(count, mu), dtype=float)


def _overflow(
    rate: ArrayLike, duration: ArrayLike, places: ArrayLike, fields: tuple[str, str, str]
) -> Any:
    """P(n > places) of the Poisson arrivals in ``duration`` s at ``rate`` 1/s (the last equation
    of seed §2.6): the queue at a red light and the passengers at a stop alike; ``fields`` name
    the three arguments in errors."""
    k = _count(places, fields[2])
    return _out(_sf(k, _mean_count(rate, duration, fields[0], fields[1])))


def _places_needed(
    rate: ArrayLike, duration: ArrayLike, target: ArrayLike, fields: tuple[str, str]
) -> Any:
    """Smallest integer k with P(n > k) <= ``target`` for those arrivals (see :func:`_overflow`)."""
    mu = _mean_count(rate, duration, *fields)
    return _out(_smallest_count(mu, _target(target)))


def _smallest_count(mu: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Smallest integer k >= 0 with P(n > k) <= target for Poisson(mu), exact.

    ``poisson.isf`` gives the first guess; it is only approximate (off by one at 1e-15, NaN below
    1e-16), so an integer bisection on ``poisson.sf`` around the guess makes the result exact.
    """
    mu, q = np.broadcast_arrays(np.asarray(mu, float), np.asarray(target, float))
    guess = np.asarray(poisson.isf(q, mu), dtype=float)
    fallback = mu + 10.0 * np.sqrt(mu) + 10.0
    ok = np.isfinite(guess)
    lo = np.where(ok, np.maximum(guess - 2.0, -1.0), -1.0)
    hi = np.where(ok, guess + 1.0, np.ceil(fallback))
    # invariant: sf(lo) > q (sf(-1) = 1 > q) and sf(hi) <= q
    lo = np.where(_sf(lo, mu) > q, lo, -1.0)
    for _ in range(200):
        above = _sf(hi, mu) > q
        if not np.any(above):
            break
        lo = np.where(above, hi, lo)
        hi = np.where(above, 2.0 * hi + 10.0, hi)
    else:  # pragma: no cover - sf decreases to 0, the doubling always ends
        raise ParameterError("target_probability", "cannot be reached (numerical failure)")
    while np.any(hi - lo > 1):
        mid = np.floor((lo + hi) / 2.0)
        down = _sf(mid, mu) <= q
        hi = np.where(down & (hi - lo > 1), mid, hi)
        lo = np.where(~down & (hi - lo > 1), mid, lo)
    return hi.astype(np.int64)


@quantities("arrival_rate", "red_time")
def overflow_probability(
    arrival_rate: ArrayLike, red_time: ArrayLike, buffer_vehicles: ArrayLike
) -> np.ndarray:
    """Probability that the queue built up during the red time exceeds the buffer,
    P(n > NB) = 1 − Σ_{n=0}^{NB} (λTR)^n·exp(−λTR)/n! (last equation of seed §2.6).

    ``arrival_rate`` λ = 1/TH in 1/s (>= 0), ``red_time`` TR in s (>= 0), ``buffer_vehicles``
    NB an integer >= 0. Computed as the Poisson survival function, accurate also for tiny
    probabilities. Assumes the queue empties in every green time (no carry-over, see module).
    """
    fields = ("arrival_rate", "red_time", "buffer_vehicles")
    return _overflow(arrival_rate, red_time, buffer_vehicles, fields)


def buffer_axis(mean_arrivals: float) -> int:
    """The largest buffer NB [veh] worth showing for a mean count λTR [veh]: λTR + 6·√(λTR) + 5,
    rounded up (P(n > NB) is below about 1e-9 beyond it)."""
    return math.ceil(mean_arrivals + 6.0 * math.sqrt(mean_arrivals) + 5.0)


@quantities("arrival_rate", "red_time")
def required_buffer(
    arrival_rate: ArrayLike, red_time: ArrayLike, target_probability: ArrayLike
) -> np.ndarray:
    """Smallest buffer NB (vehicles, int) with P(n > NB) <= ``target_probability`` (seed §2.6).

    ``arrival_rate`` λ in 1/s (>= 0), ``red_time`` TR in s (>= 0), ``target_probability`` in
    the open interval (0, 1). Exact: P(n > NB) <= target < P(n > NB − 1) (or NB = 0).
    """
    return _places_needed(arrival_rate, red_time, target_probability, ("arrival_rate", "red_time"))


@quantities("arrival_rate", "red_time", "vehicle_length")
def required_buffer_length(
    arrival_rate: ArrayLike,
    red_time: ArrayLike,
    target_probability: ArrayLike,
    vehicle_length: ArrayLike,
) -> np.ndarray:
    """Buffer length LB = NB·LV, m, for the smallest NB with P(n > NB) <= target (seed §2.6,
    Fig. 2.23); ``vehicle_length`` LV in m (> 0), other arguments as :func:`required_buffer`."""
    lv = _check_nonnegative(vehicle_length, "vehicle_length", "m", strict=True)
    nb = required_buffer(arrival_rate, red_time, target_probability)
    return _out(nb * lv)


# ---- passengers at a stop between two buses (seed §2.6) -------------------------------------
@quantities("passenger_rate", "bus_headway")
def stop_overflow_probability(
    passenger_rate: ArrayLike, bus_headway: ArrayLike, bus_capacity: ArrayLike
) -> np.ndarray:
    """Probability that more passengers arrive at a stop during one bus headway than the next
    bus has free places, P(n > C) = 1 − Σ_{n=0}^{C} (λT)^n·exp(−λT)/n! (seed §2.6).

    ``passenger_rate`` λ in pax/s (>= 0), ``bus_headway`` T in s (>= 0), ``bus_capacity`` C the
    free places, an integer >= 0. Assumes the arriving bus takes all waiting passengers when
    they fit (nobody waits for a second bus; otherwise it is a general queue, see module).
    """
    fields = ("passenger_rate", "bus_headway", "bus_capacity")
    return _overflow(passenger_rate, bus_headway, bus_capacity, fields)


@quantities("passenger_rate", "bus_headway")
def required_bus_capacity(
    passenger_rate: ArrayLike, bus_headway: ArrayLike, target_probability: ArrayLike
) -> np.ndarray:
    """Smallest number of free places C (int) with P(n > C) <= ``target_probability`` for the
    passengers arriving during one bus headway (seed §2.6); arguments as in
    :func:`stop_overflow_probability`, target in (0, 1)."""
    fields = ("passenger_rate", "bus_headway")
    return _places_needed(passenger_rate, bus_headway, target_probability, fields)


# ---- report for the CLI ---------------------------------------------------------------------
# Look-alike signature (duplicate check) of report.spacing_report: other inputs.
@quantities("flow", "red_time", "buffer_length", "vehicle_length")
def queue_report(
    flow: float,
    red_time: float,
    buffer_length: float,
    vehicle_length: float,
    target_probability: float | None = None,
) -> dict[str, Any]:
    """Queue at a traffic light (seed §2.6, Fig. 2.23) as a flat dict of plain Python numbers.

    ``flow`` λ in veh/s (>= 0; the report gives veh/h too), ``red_time`` TR in s,
    ``buffer_length`` LB and ``vehicle_length`` LV in m. Keys: ``flow_veh_per_h``,
    ``arrival_rate_per_s``, ``mean_headway_s`` (inf for zero flow), ``red_time_s``,
    ``buffer_length_m``, ``vehicle_length_m``, ``buffer_vehicles`` (NB), ``mean_arrivals``
    (λTR), ``overflow_probability`` (P(n > NB)); with a target also ``target_probability``,
    ``required_buffer_vehicles``, ``required_buffer_length_m`` and ``meets_target``.
    """
    lam = _scalar(_rate(flow, "flow", allow_zero=True), "flow")
    tr = _scalar(_check_nonnegative(red_time, "red_time", "s"), "red_time")
    lb = _scalar(
        _check_nonnegative(buffer_length, "buffer_length", "m", strict=True), "buffer_length"
    )
    lv = _scalar(
        _check_nonnegative(vehicle_length, "vehicle_length", "m", strict=True), "vehicle_length"
    )
    nb = int(buffer_vehicles(lb, lv))
    mu = float(_mean_count(lam, tr, "flow", "red_time"))
    p = float(overflow_probability(lam, tr, nb))
    report: dict[str, Any] = {
        "flow_veh_per_h": lam * 3600.0,
        "arrival_rate_per_s": lam,
        "mean_headway_s": 1.0 / lam if lam > 0 else math.inf,
        "red_time_s": tr,
        "buffer_length_m": lb,
        "vehicle_length_m": lv,
        "buffer_vehicles": nb,
        "mean_arrivals": mu,
        "overflow_probability": p,
    }
    if target_probability is not None:
        q = _scalar(_target(target_probability), "target_probability")
        need = int(required_buffer(lam, tr, q))
        report.update(
            target_probability=q,
            required_buffer_vehicles=need,
            required_buffer_length_m=need * lv,
            meets_target=bool(p <= q),
        )
    return report
