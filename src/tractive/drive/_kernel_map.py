"""The motor maps of the electric drive in the trip kernels (:mod:`tractive.physics.motor_map`):
the drive's loss at a force and speed (:func:`drive_loss`: the loss model, a speed × torque map's
loss tables over wheel speed × motor-side force, bilinear, or a power-fraction map's η), the
torque limit (:func:`motor_force_limit`) and the largest force the battery can carry
(:func:`battery_force`, :func:`battery_force_over`). ``e`` is the kernels'
:class:`~tractive.drive._kernel_common.Electric`.
"""

from __future__ import annotations

import math

from tractive._jit import jit_for

njit, _ = jit_for(__name__)

__all__ = ["battery_force", "battery_force_over", "drive_loss", "loss_of", "motor_force_limit"]

# Plain compiled calls, not numba IR inlining (inline="always"): inlined at every call site of
# the trip and hybrid kernels they made the first `tractive demo` after an install compile for
# 4.5 min instead of 66 s (2 cores), at the same speed per step within the noise (UDDS: car
# 0.110-0.113 vs 0.115-0.117 ms, bev-car 0.181-0.191 vs 0.181-0.185 ms, same run).


@njit(cache=True)
def _cell(x, n, xs):
    """(j, w): the cell j of the increasing axis ``xs`` (first n points) holding x and the weight
    w of its upper point (x held within the axis)."""
    j = 0
    for i in range(1, n - 1):  # the last point <= x: a count on an increasing axis, no branch
        j += xs[i] <= x
    w = (x - xs[j]) / (xs[j + 1] - xs[j])
    return j, min(max(w, 0.0), 1.0)


@njit(cache=True)
def _column(m, table, i, wv, j):
    """The loss of the table at force point j, linear in speed between rows i and i + 1, W."""
    return table[i, j] + wv * (table[i + 1, j] - table[i, j])


@njit(cache=True)
def _map_eta(m, eff, x):
    """η of a power-fraction map at fraction x (linear, held within [0, 1])."""
    j, w = _cell(x, m["nv"], m["v"])
    return eff[j] + w * (eff[j + 1] - eff[j])


@njit(cache=True, inline="always")
def _loss_model(e, fm, v):
    """The loss model Ploss = c_cu·F² + c_fe·v + P0 (W) at motor-side force fm (N) and speed
    v (m/s), the same both ways (:mod:`tractive.physics.powertrain`)."""
    return e.c_cu * fm * fm + e.c_fe * v + e.p0


def _in_cycle_follower(expr, caller_ir, callee_ir):
    """numba's inlining cost model of :func:`loss_of` (called with the call expression and the
    IR of the function being compiled and of the callee): inline into the cycle follower's
    loop (``cycle_run``) only; every other kernel (the route driver's, compiled by the first
    ``tractive demo``) calls it, so that their compile time does not grow."""
    return bool(caller_ir.func_id.func_name == "cycle_run")


@njit(cache=True, inline=_in_cycle_follower)
def loss_of(e, fm, v, generating):
    """:func:`drive_loss` at the battery path's call sites (the drive's works of a step, the
    parallel hybrid's motor): in the cycle follower the loss model (``e.kind`` 0) is evaluated
    in place and only a map is a call. A call in the step loop makes the caller keep its
    floating-point values on the stack around it (every xmm register is caller-saved); in
    place, UDDS bev-car 122 -> 114 µs and the hybrids 157 -> 145 and 148 -> 135 µs (kernel
    alone, same run). Not in the route driver: inlining the loss model at its 14 call sites
    there cost the first ``tractive demo`` 6-8 s of compiling (docs/architecture.md)."""
    if e.kind == 0:
        return _loss_model(e, fm, v)
    return drive_loss(e, fm, v, generating)


@njit(cache=True)
def drive_loss(e, fm, v, generating):
    """Ploss (W) of the drive at motor-side wheel force fm (N, > 0) and speed v (m/s): the loss
    model c_cu·F² + c_fe·v + P0 (the same both ways); a speed × torque map's loss table of the
    quadrant, bilinear (held within the map); a power-fraction map's P·(1/η − 1) motoring and
    P·(1 − η) generating at P = F·v, η at P/Pref."""
    if e.kind == 0:
        return _loss_model(e, fm, v)
    m = e.m
    if e.kind == 2:
        p = fm * v
        if generating:
            return p * (1.0 - _map_eta(m, m["eg"], p / e.pref))
        return p * (1.0 / _map_eta(m, m["em"], p / e.pref) - 1.0)
    table = m["lg"] if generating else m["lm"]
    i, wv = _cell(v, m["nv"], m["v"])
    j, wf = _cell(fm, m["nf"], m["f"])
    lo = _column(m, table, i, wv, j)
    return lo + wf * (_column(m, table, i, wv, j + 1) - lo)


@njit(cache=True)
def motor_force_limit(e, v):
    """The motor's force limit at its side of the gear at speed v (m/s), N, both quadrants: a
    speed × torque map's torque limit (linear between its speeds, held beyond); inf otherwise."""
    if e.kind != 1:
        return math.inf
    m = e.m
    i, w = _cell(v, m["nv"], m["v"])
    return m["flim"][i] + w * (m["flim"][i + 1] - m["flim"][i])


@njit(cache=True)
def battery_force(e, v, budget):
    """The largest motor-side force F (N) at speed v (m/s) whose drive input F·v + Ploss(F, v)
    stays within ``budget`` (W) at every force up to it, for a map (kind 1 or 2; exact: the
    input is piecewise linear in F along a speed of the loss table, and P/η(P/Pref) of a
    linear η is solved per segment). 0 for budget <= 0; the map's largest force (kind 1) or
    inf (kind 2 at v = 0) when the budget is never reached."""
    if budget <= 0.0:
        return 0.0
    m = e.m
    if e.kind == 2:
        if v <= 0.0:
            return math.inf
        xs = m["v"]
        eff = m["em"]
        for j in range(m["nv"] - 1):
            g1 = xs[j + 1] * e.pref / eff[j + 1]
            if g1 > budget:
                s = (eff[j + 1] - eff[j]) / (xs[j + 1] - xs[j])
                return budget * (eff[j] - s * xs[j]) / (1.0 - budget * s / e.pref) / v
        return budget * eff[m["nv"] - 1] / v  # beyond P = Pref: η held
    i, wv = _cell(v, m["nv"], m["v"])
    fs = m["f"]
    g0 = 0.0
    for j in range(m["nf"] - 1):
        g1 = fs[j + 1] * v + _column(m, m["lm"], i, wv, j + 1)
        if g1 > budget:
            return fs[j] + (budget - g0) / (g1 - g0) * (fs[j + 1] - fs[j])
        g0 = g1
    return fs[m["nf"] - 1]


@njit(cache=True)
def battery_force_over(e, v_low, v_high, budget):
    """:func:`battery_force` that holds at every speed in [v_low, v_high] (m/s): a speed × torque
    map's input F·v + Ploss is linear in v between the map's speeds, so the least force over
    both ends and the map's speeds between them holds on the whole range; the input of a
    power-fraction map rises with v (the end speed alone)."""
    if e.kind != 1:
        return battery_force(e, v_high, budget)
    f = min(battery_force(e, v_low, budget), battery_force(e, v_high, budget))
    m = e.m
    for i in range(m["nv"]):
        if v_low < m["v"][i] < v_high:
            f = min(f, battery_force(e, m["v"][i], budget))
    return f
