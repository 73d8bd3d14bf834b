"""The elevation a step gains over a line or a drive cycle of grade segments (the geometry
behind :func:`tractive.physics.step.graded`, seed §2.2.1, §2.4.1: h(s) = ∫ sin α ds). Plain
numeric Python compiled by numba (``cache=True``); loaded under a module name ending in
``_reference`` it is the same code uncompiled (see :mod:`tractive.reference`)."""

from __future__ import annotations

import numpy as np

from tractive._jit import jit_for

njit, prange = jit_for(__name__)


@njit(cache=True, inline="always")
def _pos_at(tau, v0, v1, dtu, ds, euler):
    """Distance covered tau seconds into a step (constant acceleration up to dtu, then rest)."""
    if tau >= dtu:
        return ds
    if euler:
        return v0 * tau
    return v0 * tau + 0.5 * (v1 - v0) / dtu * tau * tau


# _sine_range walks the segments the same way (duplicate check): see the comment there.
@njit(cache=True)
def elevation_gain(by_time, x0, knots, sines, ig, length, ring, v0, v1, dtu, ds, euler):
    """Elevation gained over one step, m: ∫ sin α ds over the distance covered.

    ``by_time`` False (routes): segment j of constant sin α starts at position ``knots[j]`` (m);
    the step covers [x0, x0 + ds] and starts in segment ``ig``; the last segment ends at
    ``length`` on a ring (then the line repeats) and extends for ever otherwise.
    ``by_time`` True (drive cycles): segment j starts at time ``knots[j]`` (s); the step starts
    at time x0 and the distance covered by time x0 + τ is that of constant acceleration from
    v0 to v1 over dtu (mean-speed scheme; ``euler``: speed v0), at rest afterwards.
    """
    n = knots.shape[0]
    j = ig
    off = 0.0
    a = x0
    d_a = 0.0
    dh = 0.0
    while True:
        if j + 1 < n:
            end = knots[j + 1] + off
        elif ring:
            end = length + off
        else:
            end = np.inf
        if by_time:
            d_end = _pos_at(end - x0, v0, v1, dtu, ds, euler)
        else:
            d_end = end - x0
        if d_end >= ds:
            dh += sines[j] * (ds - d_a)
            return dh
        dh += sines[j] * (d_end - d_a)
        d_a = d_end
        a = end
        j += 1
        if j >= n:
            j = 0
            off += length
        if by_time and a > x0 + dtu:
            return dh


# Walks the grade segments like elevation_gain, collecting the range of sin α instead of the
# elevation: two small compiled loops rather than one with a mode flag in the inner loop.
@njit(cache=True)
def _sine_range(x_end, knots, sines, ig, length, ring):
    """Smallest and largest sin α of the segments from ``ig`` up to position (or time) x_end."""
    n = knots.shape[0]
    lo = sines[ig]
    hi = lo
    j = ig
    off = 0.0
    while True:
        if j + 1 < n:
            end = knots[j + 1] + off
        elif ring:
            end = length + off
        else:
            return lo, hi
        if end >= x_end:
            return lo, hi
        j += 1
        if j >= n:
            j = 0
            off += length
        lo = min(lo, sines[j])
        hi = max(hi, sines[j])
