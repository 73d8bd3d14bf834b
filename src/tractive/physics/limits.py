"""Traction limits from the tables of a vehicle (shared by the trip kernels and the
microsimulation through :mod:`tractive.physics.step`): the transmission efficiency ηT of the
stage a speed is in, and the force limit of the motor and the tabulated effort curve (seed
§2.2.1, Fig. 2.3). Plain numeric Python compiled by numba (``cache=True``); loaded under a
module name ending in ``_reference`` it is the same code uncompiled (see
:mod:`tractive.reference`)."""

from __future__ import annotations

from tractive._jit import jit_for

njit, prange = jit_for(__name__)


@njit(cache=True, inline="always")
def transmission_eta(stage_v, stage_eta, nstage, v):
    """ηT at speed v from stage tables (start speeds increasing, m/s; efficiencies): the
    efficiency of the last stage starting at or below v. (No early exit from the loop: a single
    exit lets numba's reference-count pruning drop the per-call increments of the tables.)"""
    e = stage_eta[0]
    for i in range(1, nstage):
        if v >= stage_v[i]:
            e = stage_eta[i]
    return e


@njit(cache=True, inline="always")
def force_cap(fmax, curve_v, curve_f, ncurve, v):
    """Traction force limit at v apart from power and adhesion, N: the limit ``fmax`` (motor
    force) and the tabulated effort curve (linear between its points, constant beyond; the
    first ``ncurve`` rows, none when 0; the arrays have at least one row)."""
    # every table read before any branch, so that numba's reference-count pruning drops the
    # per-call increments of the tables (see transmission_eta); the tables have >= 1 row
    # (padded) and increasing speeds
    j = 0  # points below v: v lies in (curve_v[j - 1], curve_v[j]]
    for i in range(ncurve):
        if curve_v[i] < v:
            j += 1
    last = max(ncurve - 1, 0)
    lo = max(j - 1, 0)
    hi = min(j, last)
    v_lo = curve_v[lo]
    v_hi = curve_v[hi]
    v_last = curve_v[last]
    f_lo = curve_f[lo]
    f_hi = curve_f[hi]
    f_last = curve_f[last]
    f = fmax
    if ncurve > 0:
        if j == 0:
            fc = f_lo
        elif v >= v_last:
            fc = f_last
        else:
            w = (v - v_lo) / (v_hi - v_lo)
            fc = f_lo + w * (f_hi - f_lo)
        if fc < f:
            f = fc
    return f


@njit(cache=True, inline="always")
def traction_limits(stage_v, stage_eta, nstage, fmax, curve_v, curve_f, ncurve, v):
    """(ηT, traction force limit apart from power in N) at speed v (m/s): the inputs of
    :func:`step` that come from the stage and effort-curve tables."""
    return (
        transmission_eta(stage_v, stage_eta, nstage, v),
        force_cap(fmax, curve_v, curve_f, ncurve, v),
    )
