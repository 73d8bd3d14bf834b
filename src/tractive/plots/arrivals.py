"""Plots of random flows and queues (seed §2.6).

The values come from :mod:`tractive.traffic.arrivals`.

* :func:`plot_headway_pdf` — probability density of time headways (Fig. 2.21),
* :func:`plot_arrivals_pmf` — probability of n arrivals during t for several t (Fig. 2.22),
* :func:`plot_queue_overflow` — P(n > NB) over the buffer NB for several red times (Fig. 2.23).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from tractive.errors import ParameterError
from tractive.plots._style import finish
from tractive.traffic import arrivals


def _values(values: float | Sequence[float], field: str) -> list[float]:
    arr = np.atleast_1d(np.asarray(values, dtype=float)).ravel()
    if arr.size == 0:
        raise ParameterError(field, "needs at least one value")
    return [float(v) for v in arr]


def plot_headway_pdf(
    arrival_rates: float | Sequence[float] = (0.1,),
    path: str | None = None,
    t_max: float | None = None,
) -> Any:
    """pdf(tH) = λ·exp(−λ·tH) [1/s] over the time headway tH [s] for each arrival rate λ [1/s],
    the mean headway 1/λ marked (seed Fig. 2.21, drawn there for λ = 0.1 1/s).

    ``t_max`` (s) defaults to 5 mean headways of the slowest flow.
    """
    rates = _values(arrival_rates, "arrival_rates")
    means = [float(arrivals.headway_mean(lam)) for lam in rates]
    if t_max is None:
        t_max = 5.0 * max(means)
    elif not (math.isfinite(t_max) and t_max > 0):
        raise ParameterError("t_max", f"must be finite and > 0 s, got {t_max:g} s")
    t = np.linspace(0.0, t_max, 400)
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for lam, mean in zip(rates, means, strict=True):
        (line,) = ax.plot(
            t,
            arrivals.headway_pdf(t, lam),
            lw=1.8,
            label=f"λ = {lam:.3g} 1/s ({lam * 3600:.4g} veh/h), mean headway 1/λ = {mean:.3g} s",
        )
        if mean <= t_max:
            ax.axvline(mean, color=line.get_color(), ls="--", lw=0.9)
    ax.set_xlim(0.0, t_max)
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel("time headway $t_H$ [s]")
    ax.set_ylabel("pdf($t_H$) [1/s]")
    ax.set_title("Probability density of random headways (seed Fig. 2.21)")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=9)
    return finish(fig, path)


MAX_POINTS = 2001
"""Most counts drawn on a curve of counts: beyond, evenly spaced integers (a buffer axis to
1e12 vehicles took 149 GiB as one point per vehicle)."""


def _axis(n_max: int) -> np.ndarray:
    """The integer counts 0..n_max drawn: all of them, or MAX_POINTS evenly spaced."""
    if n_max < MAX_POINTS:
        return np.arange(n_max + 1)
    return np.unique(np.round(np.linspace(0, n_max, MAX_POINTS)).astype(np.int64))


def plot_arrivals_pmf(
    arrival_rate: float, durations: float | Sequence[float], path: str | None = None
) -> Any:
    """Poisson probability P(n) of n arrivals during each time t [s] at rate λ [1/s], as markers
    and lines over n [veh] (seed Fig. 2.22). n runs to λt + 5·√(λt) + 5 of the longest t."""
    times = _values(durations, "durations")
    means = [float(arrivals.arrivals_mean(arrival_rate, t)) for t in times]
    n_max = max(math.ceil(mu + 5.0 * math.sqrt(mu) + 5.0) for mu in means)
    n = _axis(n_max)
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    marker_size = 5.0 if n_max <= 60 else 2.5
    for t, mu in zip(times, means, strict=True):
        ax.plot(
            n,
            arrivals.poisson_pmf(n, arrival_rate, t),
            marker="o",
            ms=marker_size,
            lw=1.0,
            label=f"t = {t:.3g} s (mean λt = {mu:.3g} veh)",
        )
    ax.set_xlim(0, n_max)
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel("number of arrivals n [veh]")
    ax.set_ylabel("P(n) [–]")
    ax.set_title(
        f"Arrivals of a random flow, λ = {arrival_rate:.3g} 1/s "
        f"({arrival_rate * 3600:.4g} veh/h) (seed Fig. 2.22)"
    )
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=9)
    return finish(fig, path)


def plot_queue_overflow(
    arrival_rate: float,
    red_times: float | Sequence[float],
    max_buffer: int | None = None,
    path: str | None = None,
) -> Any:
    """Overflow probability P(n > NB) [–] (log scale) over the buffer NB [veh] for each red time
    TR [s] at arrival rate λ [1/s] (seed §2.6, Fig. 2.23, last equation).

    ``max_buffer`` defaults to λTR + 6·√(λTR) + 5 of the longest red time; the y axis is cut at
    1e-12 (probabilities below that are not design-relevant).
    """
    reds = _values(red_times, "red_times")
    means = [float(arrivals.arrivals_mean(arrival_rate, tr)) for tr in reds]
    if max_buffer is None:
        max_buffer = max(arrivals.buffer_axis(mu) for mu in means)
    if (
        isinstance(max_buffer, bool)
        or not isinstance(max_buffer, int | np.integer)
        or max_buffer < 1
    ):
        raise ParameterError("max_buffer", f"must be an integer >= 1, got {max_buffer!r}")
    nb_max = int(max_buffer)
    nb = _axis(nb_max)
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    floor = 1e-300
    lowest = 1.0
    for tr, mu in zip(reds, means, strict=True):
        p = np.asarray(arrivals.overflow_probability(arrival_rate, tr, nb), dtype=float)
        shown = np.where(p > floor, p, np.nan)  # log axis: leave out exact zeros
        if np.any(p > floor):
            lowest = min(lowest, float(np.nanmin(shown)))
        ax.plot(
            nb,
            shown,
            marker="o",
            ms=3.5 if nb_max <= 60 else 0.0,
            lw=1.2,
            label=f"TR = {tr:.3g} s (mean λTR = {mu:.3g} veh)",
        )
    ax.set_yscale("log")
    ax.set_ylim(max(lowest, 1e-12) / 2.0, 2.0)  # design targets are 1e-2 .. 1e-9
    ax.set_xlim(0, nb_max)
    ax.set_xlabel("buffer $N_B$ = ⌊$L_B$/$L_V$⌋ [veh]")
    ax.set_ylabel("P(n > $N_B$) [–]")
    ax.set_title(
        f"Queue overflow during red, λ = {arrival_rate:.3g} 1/s ({arrival_rate * 3600:.4g} veh/h)"
    )
    ax.grid(alpha=0.3, which="both")
    ax.legend(loc="lower left", fontsize=9)
    return finish(fig, path)
