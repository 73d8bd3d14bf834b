"""The route driver's rules (seed §2.3.2–2.3.3), inlined into
:func:`~tractive.drive.route_kernel.route_run`: the jerk-limited braking distance, the braking
target (the next stop and every lower limit before it whose braking curve must start now), the
cruise command towards a target speed, the driver's command of one step, and the number of
identical steps of a steady cruise.
"""

from __future__ import annotations

import math

from tractive.physics.records import PH_ACCEL, PH_BRAKE, PH_COAST, PH_CRUISE

if __name__.endswith("_reference"):
    from tractive.reference import load_common

    _C = load_common()
else:
    from tractive.drive import _kernel_common as _C

# the helpers these rules call, bound to module names (numba resolves globals at compile time),
# compiled or, for the uncompiled test reference, uncompiled
njit, resistance, G = _C.njit, _C.resistance, _C.G

__all__ = ["braking_distance", "braking_target", "command", "cruise_repeats"]


@njit(cache=True, inline="always")
def braking_distance(v, vj, a0, dec, jerk):
    """Distance to slow from v to vj (m/s) at deceleration dec (m/s²), entered from acceleration
    a0 with a linear jerk ramp (jerk limit ``jerk``, m/s³), m."""
    if a0 < -dec:
        a0 = -dec
    tau = (a0 + dec) / jerk
    v_after = v + 0.5 * (a0 - dec) * tau
    s_ramp = v * tau + a0 * tau * tau / 3.0 - dec * tau * tau / 6.0
    if v_after <= vj:
        # vj is reached during the ramp: v + a0·t − J·t²/2 = vj
        ts = (a0 + math.sqrt(a0 * a0 + 2.0 * jerk * (v - vj))) / jerk
        return v * ts + 0.5 * a0 * ts * ts - jerk * ts * ts * ts / 6.0
    return s_ramp + (v_after * v_after - vj * vj) / (2.0 * dec)


@njit(cache=True, inline="always")
def _late_next_step(v, vj, dj, a_prev, acc_c, dec, jerk, dt):
    """True when, after one more step of (at most) jerk-limited acceleration, the jerk-limited
    braking curve from v to vj would no longer fit into the distance dj: brake now."""
    a_nx = min(acc_c, a_prev + jerk * dt)
    v_nx = max(v + a_nx * dt, 0.0)
    if vj >= v_nx:
        return False
    ds_nx = 0.5 * (v + v_nx) * dt
    return dj - ds_nx <= braking_distance(v_nx, vj, a_nx, dec, jerk)


@njit(cache=True, inline="always")
def _coast_acceleration(ph, v, cosa, sina, crv):
    """Acceleration without traction and brakes, −(Froll + Fair + Fgrav)/ME, m/s²."""
    fg = ph.mtot * G
    froll, fair = resistance(ph, v, fg, cosa, crv)
    fres = froll + fair + fg * sina
    return -fres / ph.me


@njit(cache=True, inline="always")
def braking_target(c, limits, il, s, v, vlim, s_stop, latch, lpos, a_prev, reach, dt):
    """The braking target (kind 0 none, 1 the stop, 2 a lower limit; position m, speed m/s,
    required deceleration m/s²): the next stop and every lower limit before it whose
    jerk-limited braking curve must start now (or is latched). Targets beyond ``reach`` (m from
    the next step's state) need no exact check."""
    acc_c = c.acc
    dec = c.dec
    jerk = c.jerk
    vl = c.vl
    d_stop = s_stop - s
    best_areq = -1.0
    best_kind = 0
    best_pos = 0.0
    best_v = 0.0
    if d_stop <= 0.0:
        best_kind = 1
        best_pos = s_stop
        best_areq = c.emerg
    elif latch == 1 or (
        d_stop <= reach and _late_next_step(v, 0.0, d_stop, a_prev, acc_c, dec, jerk, dt)
    ):
        best_kind = 1
        best_pos = s_stop
        best_areq = v * v / (2.0 * d_stop)
    # the lower limits before the stop, up to the first out of reach: a loop with one exit
    # (its test, no break), so that numba's reference-count pruning drops the increment and
    # the decrements of ``limits`` around every call (see physics.limits.transmission_eta):
    # they were three calls per step, with the live registers saved around them (demo trip
    # kernel alone, same run: about 172 -> 162 µs, the 10 km route 274 -> 252 µs; 6 % fewer
    # instructions per step without records, counted by valgrind)
    nl = limits.shape[0]
    jl = il + 1
    while jl < nl:
        lp = limits[jl]["pos"]
        vj = min(vl, limits[jl]["v"])
        dj = lp - s
        lower = vj < vlim and dj > 0.0  # a lower limit ahead
        is_latched = latch == 2 and abs(lpos - lp) < 1e-9
        if lp >= s_stop or (lower and dj > reach and not is_latched):
            jl = nl  # none before the stop, or out of reach (and so are those after it)
            continue
        if lower and (is_latched or _late_next_step(v, vj, dj, a_prev, acc_c, dec, jerk, dt)):
            areq = (v * v - vj * vj) / (2.0 * dj)
            if areq > best_areq:
                best_areq = areq
                best_kind = 2
                best_pos = lp
                best_v = vj
        jl += 1
    return best_kind, best_pos, best_v, best_areq


@njit(cache=True, inline="always")
def _cruise_command(c, v, vlim, a_prev, dt, inv_dt):
    """Acceleration towards the target speed vlim within the comfort acceleration and the
    jerk limit, so that a can fall to 0 at the jerk limit by the time vlim is reached, m/s²."""
    acc_c = c.acc
    jdt = c.jerk * dt
    dv = vlim - v
    a_cmd = dv * inv_dt
    if a_cmd > acc_c:
        a_cmd = acc_c
    if a_cmd > 0.0 and a_cmd * a_cmd > 2.0 * c.jerk * dv:
        # m steps of J·dt left with J·dt²·m(m+1)/2 = Δv (→ √(2·J·Δv) as dt → 0)
        a_cmd = jdt * (math.sqrt(0.25 + 2.0 * dv / (jdt * dt)) - 0.5)
    lo = a_prev - jdt
    hi = a_prev + jdt
    if a_cmd < lo:
        a_cmd = lo
    elif a_cmd > hi:
        a_cmd = hi
    if v + a_cmd * dt > vlim:
        a_cmd = dv * inv_dt
    return a_cmd


@njit(cache=True, inline="always")
def command(c, ph, target, s, v, vlim, d_stop, latch, lpos, coasting, a_prev, cosa, sina,
             dt, crv):  # fmt: skip
    """The driver's command for the next step: (demanded acceleration m/s², phase code, coast,
    latch, latched position m, target speed m/s, braking kind) from the braking target
    ``target`` (:func:`braking_target`) and the state."""
    best_kind, best_pos, best_v, best_areq = target
    inv_dt = 1.0 / dt
    coast = False
    phase = PH_ACCEL
    if best_kind > 0:
        lpos = best_pos
    if best_kind == 2 and v <= best_v:
        # a lower limit ahead that the vehicle must not exceed but is not above yet: it caps
        # the target speed (approached like a cruise target)
        latch = 2
        vlim = min(vlim, best_v)
        best_kind = 0
    if best_kind > 0:
        latch = best_kind
        phase = PH_BRAKE
        if best_kind == 1 and v <= 1e-9 and d_stop > 1e-6:
            # stopped short of the stop (should not happen): release and creep on
            latch = 0
            phase = PH_ACCEL
            a_cmd = min(c.acc, a_prev + c.jerk * dt)
        else:
            a_cmd = -min(best_areq, c.emerg)
            if braking_distance(v, best_v, a_prev, c.dec, c.jerk) <= best_pos - s:
                # comfort: the jerk-limited entry into the braking curve still fits, so take it
                # (never above the current limit); otherwise brake at once with the constant
                # deceleration that meets the target exactly
                a_cmd = min(max(a_cmd, a_prev - c.jerk * dt), (vlim - v) * inv_dt)
        return a_cmd, phase, coast, latch, lpos, vlim, best_kind
    if latch == 1:
        latch = 0
    if v > vlim + 1e-9:
        # above the limit (only possible when the trip starts above it): brake down to it at
        # once, without the jerk limit
        return max((vlim - v) * inv_dt, -c.dec), PH_BRAKE, coast, latch, lpos, vlim, 0
    coast_dist = c.coast_dist
    if (
        coast_dist > 0.0
        and d_stop <= coast_dist
        and (coasting or v >= vlim - 1e-6)
        and v > c.coast_min * vlim
        and v + dt * _coast_acceleration(ph, v, cosa, sina, crv) <= vlim
    ):
        return 0.0, PH_COAST, True, latch, lpos, vlim, 0
    a_cmd = _cruise_command(c, v, vlim, a_prev, dt, inv_dt)
    phase = PH_CRUISE if vlim - v <= 1e-3 else PH_ACCEL
    return a_cmd, phase, coast, latch, lpos, vlim, 0


@njit(cache=True, inline="always")
def cruise_repeats(c, grades, limits, ig, il, s, s_stop, v1, ds, dt):
    """In a steady cruise without records the state repeats step after step until the next
    event (grade or limit change, braking or coasting point): the number of identical steps
    that can be taken at once (> 1), else 0."""
    acc_c = c.acc
    dec = c.dec
    jerk = c.jerk
    s_ev = s_stop - braking_distance(v1, 0.0, acc_c, dec, jerk) - 3.0 * v1 * dt
    if c.coast_dist > 0.0:
        s_ev = min(s_ev, s_stop - c.coast_dist)
    # the tables read on every path and a loop with one exit (no break), so that numba's
    # reference-count pruning drops the increments and decrements of ``grades`` and
    # ``limits`` around every call (five calls in each steady cruise step without records,
    # see braking_target)
    ng = grades.shape[0]
    nl = limits.shape[0]
    g_next = grades[min(ig + 1, ng - 1)]["pos"]
    l_next = limits[min(il + 1, nl - 1)]["pos"]
    if ig + 1 < ng:
        s_ev = min(s_ev, g_next)
    if il + 1 < nl:
        s_ev = min(s_ev, l_next)
    jl = il + 1
    while jl < nl:
        lp = limits[jl]["pos"]
        vj = min(c.vl, limits[jl]["v"])
        if lp >= s_stop:
            jl = nl  # (and so are those after it)
            continue
        if vj < v1:
            d_b = braking_distance(v1, vj, acc_c, dec, jerk)
            s_ev = min(s_ev, lp - d_b - 3.0 * v1 * dt)
        jl += 1
    nrep = int((s_ev - s) / ds) - 2
    return nrep if nrep > 1 else 0
