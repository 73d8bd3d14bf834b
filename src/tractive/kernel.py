"""Physics kernel: one time step of the longitudinal vehicle equation, and the drivers that call it.

Seed Eq. 2.2: ``FT(v) − FR(v) − Fgrav = ME·dv/dt``. The state of each vehicle is advanced in
steps of ``dt`` with every force held constant over the step:

* ``v1 = v0 + a·dt`` with ``a = (FT − FB − FEB − Froll − Fair − Fgrav)/ME``,
* ``s1 = s0 + (v0 + v1)/2·dt`` (mean speed; scheme ``"exact"``, the default), or
  ``s1 = s0 + v0·dt`` (the seed's explicit Euler scheme of §2.3.2, ``"euler"``).

With the mean-speed update ``½·ME·(v1² − v0²) = ΣF·(s1 − s0)``, so the discrete work of all forces
equals the change of kinetic plus potential energy to rounding (seed §2.4.2), at any dt.

Traction is limited by the force limit at low speed (adhesion, tabulated effort curve) and by
power: when the power limit binds, the traction force over the step is the constant force whose
work over the step is exactly ``ηT·Pmax·dt`` (a quadratic in v1), so a full-power run without
resistances gives ``v² = v0² + 2·ηT·P·t/ME`` exactly, and v = 0 is never singular.

A step that would reverse the speed is shortened so that the vehicle stops exactly (v = 0).

Gravity (seed §2.2.1, §2.4.1): grade = tan α, position s is the distance along the line and the
elevation is h(s) = ∫ sin α ds, so Fgrav = Mtot·g·sin α. A step that crosses a grade change holds
the effective force Mtot·g·Δh/ds (:func:`graded_step`), so the booked potential energy is
Mtot·g·(h_end − h_start) at any dt.

Everything here is plain numeric Python compiled by numba (``cache=True``). Loading this file
under a module name ending in ``_reference`` (see :mod:`tractive.reference`) gives the same
code uncompiled: the pure-Python reference the tests compare against.
"""

from __future__ import annotations

import math

import numpy as np

if __name__.endswith("_reference"):

    def njit(*args, **kwargs):  # type: ignore[no-untyped-def]
        def deco(f):  # type: ignore[no-untyped-def]
            return f

        return deco

    prange = range
else:
    from numba import njit, prange

    from tractive._progress import watch_compiles

    watch_compiles()  # the command line says "compiling kernels (first run only)…"

G = 9.80665

# ---- vehicle parameter columns (one row per vehicle) --------------------------------------
P_MTOT = 0  # total mass Mtot, kg
P_ME = 1  # equivalent mass ME, kg
P_PMAX = 2  # max motor power Pmax, W
P_FMAX = 3  # tractive force limit, N
P_R0 = 4  # rolling coefficient r0
P_K = 5  # quadratic rolling coefficient k, s²/m²
P_DRAG = 6  # ½·ρ·cx·S, kg/m
P_PAUX = 7  # auxiliary power, W
P_VL = 8  # line speed VL, m/s
P_ACC = 9  # driver acceleration, m/s²
P_DEC = 10  # driver service deceleration, m/s²
P_JERK = 11  # driver jerk limit, m/s³
P_EMERG = 12  # emergency deceleration aE, m/s²
P_REGEN_SHARE = 13  # share of braking force done electrically
P_ETA_REC = 14  # regeneration efficiency ηrec
P_COAST_DIST = 15  # coast when the next stop is closer than this, m (0 = never)
P_COAST_MIN = 16  # stop coasting below this share of the target speed
P_EULER = 17  # 1.0: seed's explicit Euler position update
P_MAX_TIME = 18  # give up after this time, s
P_INV_ME = 19  # 1/ME, 1/kg
NPARAM = 20

# ---- state of one vehicle ------------------------------------------------------------------
S_T = 0
S_S = 1
S_V = 2
S_A = 3
S_STOP = 4  # index of the next stop
S_DWELL = 5  # remaining dwell time, s (>0 while dwelling)
S_IG = 6  # grade segment index
S_IL = 7  # limit segment index
S_LATCH = 8  # 0 none, 1 braking for the stop, 2 braking for a lower limit
S_LPOS = 9  # position of the latched braking target, m
S_DONE = 10
S_STATUS = 11  # STATUS_* below
S_VMAX = 12
S_STOPERR = 13  # largest |stop position error|, m
S_STALLPOS = 14
S_COASTING = 15
S_V0 = 16  # speed at start, m/s
S_H = 17  # elevation gained so far, m (h − h_start)
S_MISSED = 18  # cycle: number of steps that ended off the trace (by more than TRACE_TOL)
S_DEFICIT = 19  # cycle: largest trace speed − vehicle speed at the end of a step, m/s
NSTATE = 20

STATUS_OK = 0
STATUS_STALLED = 1  # route: cannot climb a grade (cannot start against it)
STATUS_TIMEOUT = 2  # route: the end not reached within max_time
STATUS_OVERRUN = 3  # route: stopped more than 0.5 m beyond a stop
STATUS_TRACE_MISSED = 4  # cycle: at least one step ended off the trace
TRACE_TOL = 2.0 * 0.44704
"""m/s: a cycle step is followed when |v − v_trace| <= this at its end: the EPA's drive-trace
speed tolerance of 2 mi/h (40 CFR 86.115-78(b)(1), 40 CFR 1066.425(b)), so that a vehicle that a
test driver could drive within the dynamometer tolerances does not count as missing the trace."""

# ---- energy ledger --------------------------------------------------------------------------
L_TRACTION = 0  # WT, work of traction at the wheel, J
L_MOTOR = 1  # WM = Σ FT·ds/ηT, J
L_ROLL = 2
L_AIR = 3
L_BRAKE = 4  # WB, friction brakes, J
L_EBRAKE = 5  # electric (regenerative) braking at the wheel, J
L_REGEN = 6  # Wrec = ηrec·electric braking, J
L_GRAV = 7  # work against gravity = potential energy Mtot·g·Δh, J
L_AUX = 8  # Waux, J
NLEDGER = 9

# ---- phases ---------------------------------------------------------------------------------
PH_ACCEL = 0
PH_CRUISE = 1
PH_COAST = 2
PH_BRAKE = 3
PH_DWELL = 4
NPHASE = 5
# per-phase accumulators
A_TIME = 0
A_DIST = 1
A_TRACTION = 2
A_MOTOR = 3
A_FRICTION = 4
A_BRAKE = 5
A_AUX = 6
NACC = 7

# ---- recorded row (state at the end of a step, forces held over that step) -----------------
R_T = 0
R_S = 1
R_V = 2
R_A = 3
R_J = 4
R_PHASE = 5
R_FT = 6
R_FB = 7
R_FEB = 8
R_FROLL = 9
R_FAIR = 10
R_FGRAV = 11
R_GRADE = 12
R_VLIM = 13
R_ETA = 14
R_FEAS = 15  # 1 if the step did what was asked (cycle: followed the trace)
R_VTARGET = 16
NREC = 17


@njit(cache=True, inline="always")
def transmission_eta(stage_v, stage_eta, nstage, v):
    """ηT at speed v from stage tables (start speed, efficiency)."""
    e = stage_eta[0]
    for i in range(1, nstage):
        if v >= stage_v[i]:
            e = stage_eta[i]
        else:
            break
    return e


@njit(cache=True, inline="always")
def force_cap(p, curve_v, curve_f, ncurve, v):
    """Traction force limit at v apart from power: adhesion / motor force and effort curve, N."""
    f = p[P_FMAX]
    if ncurve > 0:
        if v <= curve_v[0]:
            fc = curve_f[0]
        elif v >= curve_v[ncurve - 1]:
            fc = curve_f[ncurve - 1]
        else:
            j = 1
            while curve_v[j] < v:
                j += 1
            w = (v - curve_v[j - 1]) / (curve_v[j] - curve_v[j - 1])
            fc = curve_f[j - 1] + w * (curve_f[j] - curve_f[j - 1])
        if fc < f:
            f = fc
    return f


@njit(cache=True, inline="always")
def physics_step(
    p, stage_v, stage_eta, nstage, curve_v, curve_f, ncurve, v0, a_dem, coast, cosa, sina, dt
):
    """Advance one vehicle by one step.

    Parameters: vehicle row ``p``; transmission stage and effort-curve tables; start speed v0
    (m/s); demanded acceleration a_dem (m/s²); ``coast`` True for no traction and no brake;
    cos α and sin α of the grade; dt (s).

    Returns (v1, ds, dt_used, FT, FB, FEB, Froll, Fair, Fgrav, ηT, stalled).
    """
    mtot = p[P_MTOT]
    me = p[P_ME]
    fg = mtot * G
    froll = (p[P_R0] + p[P_K] * v0 * v0) * fg * cosa
    fair = p[P_DRAG] * v0 * v0
    fgrav = fg * sina
    eta = transmission_eta(stage_v, stage_eta, nstage, v0)
    ft = 0.0
    fb = 0.0
    feb = 0.0
    if v0 <= 0.0 and (coast or a_dem <= 0.0):
        # standing: rolling resistance is static friction, brakes hold the vehicle
        return 0.0, 0.0, dt, 0.0, 0.0, 0.0, 0.0, 0.0, fgrav, eta, False
    if not coast:
        fres = froll + fair + fgrav
        f_wheel = me * a_dem + fres
        if f_wheel >= 0.0:
            ft = min(f_wheel, force_cap(p, curve_v, curve_f, ncurve, v0))
            pw = eta * p[P_PMAX]
            v1 = v0 + (ft - fres) * p[P_INV_ME] * dt
            if ft * 0.5 * (v0 + v1) > pw:
                # power-limited: ME·(v1² − v0²) = 2·ηT·P·dt − FR·(v0 + v1)·dt
                b = fres * dt
                c = me * v0 * v0 + 2.0 * pw * dt - b * v0
                disc = b * b + 4.0 * me * c
                if disc > 0.0:
                    v1p = (-b + math.sqrt(disc)) / (2.0 * me)
                    if v0 + v1p > 0.0:
                        ft = min(ft, 2.0 * pw / (v0 + v1p))
            if v0 <= 0.0 and ft <= froll + fgrav:
                # cannot start: the grade and rolling resistance exceed the traction limit
                return 0.0, 0.0, dt, 0.0, 0.0, 0.0, 0.0, 0.0, fgrav, eta, True
        else:
            # the brakes guarantee the emergency deceleration aE on any grade
            fbrake = min(-f_wheel, me * p[P_EMERG] + max(0.0, -fres))
            share = p[P_REGEN_SHARE]
            if share > 0.0:
                ecap = p[P_FMAX]
                if v0 > 0.0:
                    ecap = min(ecap, p[P_PMAX] / v0)
                feb = min(share * fbrake, ecap)
            fb = fbrake - feb
    net = ft - fb - feb - froll - fair - fgrav
    a = net * p[P_INV_ME]
    v1 = v0 + a * dt
    dtu = dt
    if v1 < 0.0:
        # the vehicle comes to rest inside the step: shorten it so that it stops exactly
        dtu = -v0 / a
        v1 = 0.0
    if p[P_EULER] > 0.5:
        ds = v0 * dtu
    else:
        ds = 0.5 * (v0 + v1) * dtu
    return v1, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta, False


# ---- gravity over a step that crosses a grade change (seed §2.4.1: WP = Mtot·g·Δh) ----------
@njit(cache=True, inline="always")
def _pos_at(tau, v0, v1, dtu, ds, euler):
    """Distance covered tau seconds into a step (constant acceleration up to dtu, then rest)."""
    if tau >= dtu:
        return ds
    if euler:
        return v0 * tau
    return v0 * tau + 0.5 * (v1 - v0) / dtu * tau * tau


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


@njit(cache=True)
def graded_step(
    p,
    stage_v,
    stage_eta,
    nstage,
    curve_v,
    curve_f,
    ncurve,
    v0,
    a_dem,
    coast,
    cosa,
    dt,
    by_time,
    x0,
    knots,
    sines,
    ig,
    length,
    ring,
):
    """:func:`physics_step` for a step that crosses a grade change (sin α not constant over it).

    The gravity force held over the step is the effective one, Fgrav = Mtot·g·Δh/ds, with Δh the
    elevation actually gained over the distance ds covered (:func:`elevation_gain`). ds depends
    on Fgrav, so Fgrav/(Mtot·g) = σ is the root of Φ(σ) = Δh(ds(σ))/ds(σ) = σ: first by
    fixed-point iteration (exact after one iteration whenever the demand is met, since ds then
    does not depend on gravity), else by the Illinois method on the bracket of the smallest and
    largest sin α within reach (ds falls as σ rises, so Φ − σ changes sign on it). Rolling
    resistance keeps the cos α of the segment where the step starts.

    Returns the tuple of :func:`physics_step` followed by Δh (m); Fgrav·ds = Mtot·g·Δh to
    rounding, so the ledger's potential energy is Mtot·g·(h_end − h_start) and the energy
    balance still closes exactly.
    """
    euler = p[P_EULER] > 0.5
    sig = sines[ig]
    r = physics_step(
        p, stage_v, stage_eta, nstage, curve_v, curve_f, ncurve, v0, a_dem, coast, cosa, sig, dt
    )
    tol = 1e-15
    for _ in range(4):
        if r[1] <= 0.0:
            return r + (0.0,)  # noqa: RUF005 (numba)
        dh = elevation_gain(
            by_time, x0, knots, sines, ig, length, ring, v0, r[0], r[2], r[1], euler
        )
        phi = dh / r[1]
        if abs(phi - sig) <= tol:
            return r + (dh,)  # noqa: RUF005 (numba)
        sig = phi
        r = physics_step(
            p, stage_v, stage_eta, nstage, curve_v, curve_f, ncurve, v0, a_dem, coast, cosa, sig, dt
        )
    # bracket: the segments within reach at the smallest sin α (the farthest step)
    lo = sines[ig]
    hi = lo
    while True:
        rl = physics_step(
            p, stage_v, stage_eta, nstage, curve_v, curve_f, ncurve, v0, a_dem, coast, cosa, lo, dt
        )
        x_end = x0 + (dt if by_time else rl[1])
        lo2, hi2 = _sine_range(x_end, knots, sines, ig, length, ring)
        hi = max(hi, hi2)
        if lo2 >= lo:
            break
        lo = lo2
    # Illinois (regula falsi) on g(σ) = Φ(σ) − σ, g(lo) >= 0 >= g(hi)
    a = lo
    b = hi
    ga = 0.0
    gb = 0.0
    for side in range(2):
        s_ = a if side == 0 else b
        rr = physics_step(
            p, stage_v, stage_eta, nstage, curve_v, curve_f, ncurve, v0, a_dem, coast, cosa, s_, dt
        )
        if rr[1] <= 0.0:
            gg = 0.0
        else:
            dhh = elevation_gain(
                by_time, x0, knots, sines, ig, length, ring, v0, rr[0], rr[2], rr[1], euler
            )
            gg = dhh / rr[1] - s_
        if side == 0:
            ga = gg
        else:
            gb = gg
    last = 0
    sig = a
    for _ in range(200):
        if ga == gb:
            sig = 0.5 * (a + b)
        else:
            sig = b - gb * (b - a) / (gb - ga)
            if not (a <= sig <= b):
                sig = 0.5 * (a + b)
        r = physics_step(
            p, stage_v, stage_eta, nstage, curve_v, curve_f, ncurve, v0, a_dem, coast, cosa, sig, dt
        )
        if r[1] <= 0.0:
            return r + (0.0,)  # noqa: RUF005 (numba)
        dh = elevation_gain(
            by_time, x0, knots, sines, ig, length, ring, v0, r[0], r[2], r[1], euler
        )
        g = dh / r[1] - sig
        if abs(g) <= tol or b - a <= tol:
            break
        if g > 0.0:
            a = sig
            ga = g
            if last == 1:
                gb *= 0.5
            last = 1
        else:
            b = sig
            gb = g
            if last == -1:
                ga *= 0.5
            last = -1
    # book the work of the force used, and the elevation actually gained
    return r + (dh,)  # noqa: RUF005 (numba)


@njit(cache=True, inline="always")
def _book(p, ledger, acc, phase, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta):
    """Add the works of one step to the ledger and the phase accumulators."""
    wt = ft * ds
    wm = wt / eta
    waux = p[P_PAUX] * dtu
    ledger[L_TRACTION] += wt
    ledger[L_MOTOR] += wm
    ledger[L_ROLL] += froll * ds
    ledger[L_AIR] += fair * ds
    ledger[L_BRAKE] += fb * ds
    ledger[L_EBRAKE] += feb * ds
    ledger[L_REGEN] += p[P_ETA_REC] * feb * ds
    ledger[L_GRAV] += fgrav * ds
    ledger[L_AUX] += waux
    acc[phase, A_TIME] += dtu
    acc[phase, A_DIST] += ds
    acc[phase, A_TRACTION] += wt
    acc[phase, A_MOTOR] += wm
    acc[phase, A_FRICTION] += (froll + fair) * ds
    acc[phase, A_BRAKE] += (fb + feb) * ds
    acc[phase, A_AUX] += waux


@njit(cache=True, inline="always")
def _braking_distance(v, vj, a0, dec, jerk):
    """Distance to slow from v to vj at deceleration dec, entered from acceleration a0 with a
    linear jerk ramp (jerk limit ``jerk``), m."""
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
    return dj - ds_nx <= _braking_distance(v_nx, vj, a_nx, dec, jerk)


@njit(cache=True, inline="always")
def _coast_acceleration(p, v, cosa, sina):
    """Acceleration without traction and brakes, −(Froll + Fair + Fgrav)/ME, m/s²."""
    fg = p[P_MTOT] * G
    fres = (p[P_R0] + p[P_K] * v * v) * fg * cosa + p[P_DRAG] * v * v + fg * sina
    return -fres / p[P_ME]


@njit(cache=True)
def route_init(st, v0):
    """Reset a vehicle state to the start of the route (position 0)."""
    for i in range(NSTATE):
        st[i] = 0.0
    st[S_V] = v0
    st[S_V0] = v0
    st[S_VMAX] = v0


@njit(cache=True, inline="always")
def _write(
    rec, k, t, s, v, a, j, phase, ft, fb, feb, froll, fair, fgrav, grade, vlim, eta, feas, vt
):
    rec[k, R_T] = t
    rec[k, R_S] = s
    rec[k, R_V] = v
    rec[k, R_A] = a
    rec[k, R_J] = j
    rec[k, R_PHASE] = phase
    rec[k, R_FT] = ft
    rec[k, R_FB] = fb
    rec[k, R_FEB] = feb
    rec[k, R_FROLL] = froll
    rec[k, R_FAIR] = fair
    rec[k, R_FGRAV] = fgrav
    rec[k, R_GRADE] = grade
    rec[k, R_VLIM] = vlim
    rec[k, R_ETA] = eta
    rec[k, R_FEAS] = feas
    rec[k, R_VTARGET] = vt


@njit(cache=True)
def route_run(
    p,
    stage_v,
    stage_eta,
    nstage,
    curve_v,
    curve_f,
    ncurve,
    grade_pos,
    grade_val,
    limit_pos,
    limit_val,
    stop_pos,
    stop_dwell,
    dt,
    st,
    ledger,
    acc,
    rec,
    record,
    max_steps,
):
    """Drive one vehicle along a route (seed §2.3.2–2.3.3) until it is done or ``max_steps``
    steps have been taken. Returns the number of steps taken (rows written when ``record``).

    The route driver accelerates within the traction limit, ``P_ACC`` and the jerk limit; cruises
    at min(VL, limit) (braking downhill to hold it); optionally coasts before stops; brakes at the
    service deceleration along exact braking curves so that it meets every lower limit and stops
    at each stop; dwells. Route arrays are distance-indexed: segment start positions (m) with
    grade (tan α) and speed limit (m/s); stops as positions (m) with dwell times (s).

    The jerk limit holds in motion except (a) at the step in which the vehicle comes to rest
    (the stopping jerk), (b) when more than 1.25× the service deceleration is needed to meet a
    braking target, and (c) in the last step before a target speed is reached, where the
    acceleration is cut so that the limit is not exceeded.
    """
    ng = grade_pos.shape[0]
    nl = limit_pos.shape[0]
    nstop = stop_pos.shape[0]
    vl = p[P_VL]
    acc_c = p[P_ACC]
    dec = p[P_DEC]
    jerk = p[P_JERK]
    aem = p[P_EMERG]
    coast_dist = p[P_COAST_DIST]
    coast_min = p[P_COAST_MIN]
    max_time = p[P_MAX_TIME]
    fg_tot = p[P_MTOT] * G
    inv_dt = 1.0 / dt
    jdt = jerk * dt
    tau_max = (acc_c + dec) / jerk
    inv_2dec = 0.5 / dec
    # local copy of the state (written back at the end)
    t = st[S_T]
    s = st[S_S]
    v = st[S_V]
    a_prev = st[S_A]
    istop = int(st[S_STOP])
    dwell = st[S_DWELL]
    ig = int(st[S_IG])
    il = int(st[S_IL])
    latch = int(st[S_LATCH])
    lpos = st[S_LPOS]
    done = st[S_DONE] > 0.5
    status = int(st[S_STATUS])
    vmax = st[S_VMAX]
    stoperr = st[S_STOPERR]
    stallpos = st[S_STALLPOS]
    coasting = st[S_COASTING] > 0.5
    h = st[S_H]
    grade = grade_val[ig]
    cosa = 1.0 / math.sqrt(1.0 + grade * grade)
    sina = grade * cosa
    gsin = grade_val / np.sqrt(1.0 + grade_val * grade_val)
    eta0 = transmission_eta(stage_v, stage_eta, nstage, 0.0)
    k = 0
    while k < max_steps and not done:
        moved = False
        while ig + 1 < ng and grade_pos[ig + 1] <= s:
            ig += 1
            moved = True
        if moved:
            grade = grade_val[ig]
            cosa = 1.0 / math.sqrt(1.0 + grade * grade)
            sina = grade * cosa
        while il + 1 < nl and limit_pos[il + 1] <= s:
            il += 1
        vlim = min(vl, limit_val[il])

        if dwell > 0.0:
            # ---- dwell at a stop
            # without records the whole dwell is one step (nothing changes while standing)
            dtu = min(dt, dwell) if record else dwell
            fgrav = fg_tot * sina
            _book(p, ledger, acc, PH_DWELL, 0.0, dtu, 0.0, 0.0, 0.0, 0.0, 0.0, fgrav, eta0)
            t += dtu
            dwell -= dtu
            if record:
                # brakes hold the vehicle against gravity: shown as brake force, no work
                _write(
                    rec,
                    k,
                    t,
                    s,
                    0.0,
                    0.0,
                    -a_prev / dtu,
                    PH_DWELL,
                    0.0,
                    max(fgrav, 0.0),
                    0.0,
                    0.0,
                    0.0,
                    fgrav,
                    grade,
                    vlim,
                    eta0,
                    1.0,
                    0.0,
                )
            a_prev = 0.0
            if dwell <= 1e-12:
                dwell = 0.0
                istop += 1
                if istop >= nstop:
                    done = True
            k += 1
            continue

        s_stop = stop_pos[istop]
        d_stop = s_stop - s

        # ---- braking curves: the next stop and every lower limit before it
        # (``reach`` bounds every jerk-limited braking distance from the next step's state, so
        # targets farther away need no exact check)
        vq = v + acc_c * dt
        reach = vq * (tau_max + dt) + acc_c * tau_max * tau_max / 3.0 + vq * vq * inv_2dec
        if latch == 2 and s >= lpos:
            latch = 0
        best_areq = -1.0
        best_kind = 0
        best_pos = 0.0
        best_v = 0.0
        if d_stop <= 0.0:
            best_kind = 1
            best_pos = s_stop
            best_v = 0.0
            best_areq = aem
        elif latch == 1 or (
            d_stop <= reach and _late_next_step(v, 0.0, d_stop, a_prev, acc_c, dec, jerk, dt)
        ):
            best_kind = 1
            best_pos = s_stop
            best_v = 0.0
            best_areq = v * v / (2.0 * d_stop)
        for jl in range(il + 1, nl):
            lp = limit_pos[jl]
            if lp >= s_stop:
                break
            vj = min(vl, limit_val[jl])
            if vj >= vlim:
                continue
            dj = lp - s
            if dj <= 0.0:
                continue
            is_latched = latch == 2 and abs(lpos - lp) < 1e-9
            if dj > reach and not is_latched:
                break
            if is_latched or _late_next_step(v, vj, dj, a_prev, acc_c, dec, jerk, dt):
                areq = (v * v - vj * vj) / (2.0 * dj)
                if areq > best_areq:
                    best_areq = areq
                    best_kind = 2
                    best_pos = lp
                    best_v = vj
        coast = False
        phase = PH_ACCEL
        if best_kind == 2 and v <= best_v:
            # a lower limit ahead that the vehicle must not exceed but is not above yet: it
            # caps the target speed (approached like a cruise target)
            latch = 2
            lpos = best_pos
            vlim = min(vlim, best_v)
            best_kind = 0
        if best_kind > 0:
            latch = best_kind
            lpos = best_pos
            phase = PH_BRAKE
            if best_kind == 1 and v <= 1e-9 and d_stop > 1e-6:
                # stopped short of the stop (should not happen): release and creep on
                latch = 0
                phase = PH_ACCEL
                a_cmd = min(acc_c, a_prev + jdt)
            else:
                a_need = min(best_areq, aem)
                a_cmd = -a_need
                if _braking_distance(v, best_v, a_prev, dec, jerk) <= best_pos - s:
                    # comfort: the jerk-limited entry into the braking curve still fits, so
                    # take it (never above the current limit); otherwise brake at once with
                    # the constant deceleration that meets the target exactly
                    a_cmd = min(max(a_cmd, a_prev - jdt), (vlim - v) * inv_dt)
        else:
            if latch == 1:
                latch = 0
            if v > vlim + 1e-9:
                # above the limit (only possible when the trip starts above it): brake down to
                # it at once, without the jerk limit
                a_cmd = max((vlim - v) * inv_dt, -dec)
                phase = PH_BRAKE
            elif (
                coast_dist > 0.0
                and d_stop <= coast_dist
                and (coasting or v >= vlim - 1e-6)
                and v > coast_min * vlim
                and v + dt * _coast_acceleration(p, v, cosa, sina) <= vlim
            ):
                coast = True
                phase = PH_COAST
                a_cmd = 0.0
            else:
                dv = vlim - v
                a_cmd = dv * inv_dt
                if a_cmd > acc_c:
                    a_cmd = acc_c
                if a_cmd > 0.0 and a_cmd * a_cmd > 2.0 * jerk * dv:
                    # approach the target speed so that a can fall to 0 at the jerk limit by
                    # the time it is reached: m steps of J·dt left with J·dt²·m(m+1)/2 = Δv
                    # (→ √(2·J·Δv) as dt → 0)
                    a_cmd = jdt * (math.sqrt(0.25 + 2.0 * dv / (jdt * dt)) - 0.5)
                lo = a_prev - jdt
                hi = a_prev + jdt
                if a_cmd < lo:
                    a_cmd = lo
                elif a_cmd > hi:
                    a_cmd = hi
                if v + a_cmd * dt > vlim:
                    a_cmd = dv * inv_dt
                phase = PH_CRUISE if dv <= 1e-3 else PH_ACCEL
        coasting = coast

        v1, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta, stalled = physics_step(
            p,
            stage_v,
            stage_eta,
            nstage,
            curve_v,
            curve_f,
            ncurve,
            v,
            a_cmd,
            coast,
            cosa,
            sina,
            dt,
        )
        crossing = ig + 1 < ng and s + ds > grade_pos[ig + 1]
        dh = 0.0
        if crossing:
            # the step crosses a grade change: hold the effective gravity force Mtot·g·Δh/ds
            v1, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta, stalled, dh = graded_step(
                p,
                stage_v,
                stage_eta,
                nstage,
                curve_v,
                curve_f,
                ncurve,
                v,
                a_cmd,
                coast,
                cosa,
                dt,
                False,
                s,
                grade_pos,
                gsin,
                ig,
                0.0,
                False,
            )
        if stalled:
            status = STATUS_STALLED
            stallpos = s
            done = True
            break
        if phase == PH_ACCEL and ft <= 0.0 and fb + feb > 0.0:
            phase = PH_CRUISE
        if phase == PH_CRUISE and ft == 0.0 and fb + feb == 0.0 and v1 < v:
            phase = PH_COAST
        a = (v1 - v) * inv_dt if dtu == dt else (v1 - v) / dtu
        if (
            not record
            and phase == PH_CRUISE
            and best_kind == 0
            and abs(a_prev) < 1e-9
            and abs(v1 - vlim) <= 1e-9 * vlim
            and ds > 0.0
        ):
            # steady cruise without records: the state repeats step after step until the next
            # event (grade or limit change, braking or coasting point), so take those identical
            # steps at once
            s_ev = s_stop - _braking_distance(v1, 0.0, acc_c, dec, jerk) - 3.0 * v1 * dt
            if coast_dist > 0.0:
                s_ev = min(s_ev, s_stop - coast_dist)
            if ig + 1 < ng:
                s_ev = min(s_ev, grade_pos[ig + 1])
            if il + 1 < nl:
                s_ev = min(s_ev, limit_pos[il + 1])
            for jl in range(il + 1, nl):
                lp = limit_pos[jl]
                if lp >= s_stop:
                    break
                vj = min(vl, limit_val[jl])
                if vj < v1:
                    d_b = _braking_distance(v1, vj, acc_c, dec, jerk)
                    s_ev = min(s_ev, lp - d_b - 3.0 * v1 * dt)
            nrep = int((s_ev - s) / ds) - 2
            if nrep > 1:
                ds *= nrep
                dtu *= nrep
                a = 0.0
        _book(p, ledger, acc, phase, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta)
        t += dtu
        s += ds
        h += dh if crossing else ds * sina
        if record:
            _write(
                rec,
                k,
                t,
                s,
                v1,
                a,
                (a - a_prev) / dtu,
                phase,
                ft,
                fb,
                feb,
                froll,
                fair,
                fgrav,
                grade,
                vlim,
                eta,
                1.0,
                vlim,
            )
        v = v1
        a_prev = a
        if v1 > vmax:
            vmax = v1
        k += 1
        # ---- arrival at the stop
        if latch == 1 and v1 <= 0.0:
            err = s - s_stop
            if abs(err) > stoperr:
                stoperr = abs(err)
            if err > 0.5:
                status = STATUS_OVERRUN
            latch = 0
            if stop_dwell[istop] > 0.0:
                # a_prev is kept so that the first dwell row records the stopping jerk
                dwell = stop_dwell[istop]
            else:
                a_prev = 0.0
                istop += 1
                if istop >= nstop:
                    done = True
        if t > max_time:
            status = STATUS_TIMEOUT
            done = True
    st[S_T] = t
    st[S_S] = s
    st[S_V] = v
    st[S_A] = a_prev
    st[S_STOP] = istop
    st[S_DWELL] = dwell
    st[S_IG] = ig
    st[S_IL] = il
    st[S_LATCH] = latch
    st[S_LPOS] = lpos
    st[S_DONE] = 1.0 if done else 0.0
    st[S_STATUS] = status
    st[S_VMAX] = vmax
    st[S_STOPERR] = stoperr
    st[S_STALLPOS] = stallpos
    st[S_COASTING] = 1.0 if coasting else 0.0
    st[S_H] = h
    return k


@njit(cache=True)
def cycle_run(
    p,
    stage_v,
    stage_eta,
    nstage,
    curve_v,
    curve_f,
    ncurve,
    cyc_t,
    cyc_v,
    cyc_grade,
    dt,
    st,
    ledger,
    acc,
    rec,
    record,
    max_steps,
):
    """Follow a prescribed speed trace v(t) (drive-cycle mode) for up to ``max_steps`` steps.

    At each step the demanded acceleration is the one that reaches the trace speed at the end of
    the step (trace linearly interpolated); traction and brake limits apply. A step that misses
    the trace speed by more than ``TRACE_TOL`` (2 mi/h, the EPA tolerance) is flagged
    (``R_FEAS`` = 0), counted in ``S_MISSED`` and sets the status ``STATUS_TRACE_MISSED``;
    ``S_DEFICIT`` keeps the largest trace speed − vehicle speed. The vehicle goes on from the
    speed it reached. Returns the number of steps taken.
    """
    n = cyc_t.shape[0]
    t_end = cyc_t[n - 1]
    csin = cyc_grade / np.sqrt(1.0 + cyc_grade * cyc_grade)
    graded = False
    for i in range(1, n):
        if cyc_grade[i] != cyc_grade[0]:
            graded = True
            break
    k = 0
    while k < max_steps and st[S_DONE] < 0.5:
        t = st[S_T]
        v = st[S_V]
        s = st[S_S]
        a_prev = st[S_A]
        t1 = min(t + dt, t_end)
        h = t1 - t
        if h <= 1e-12:
            st[S_DONE] = 1.0
            break
        # trace speed at t1 and grade at t (step function of the sample before)
        i = int(st[S_IG])
        while i + 1 < n and cyc_t[i + 1] <= t1:
            i += 1
        if i + 1 < n:
            w = (t1 - cyc_t[i]) / (cyc_t[i + 1] - cyc_t[i])
            vt = cyc_v[i] + w * (cyc_v[i + 1] - cyc_v[i])
        else:
            vt = cyc_v[n - 1]
        ig = int(st[S_IG])
        while ig + 1 < n and cyc_t[ig + 1] <= t:
            ig += 1
        grade = cyc_grade[ig]
        st[S_IG] = ig
        cosa = 1.0 / math.sqrt(1.0 + grade * grade)
        sina = grade * cosa
        a_cmd = (vt - v) / h
        v1, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta, _stalled = physics_step(
            p, stage_v, stage_eta, nstage, curve_v, curve_f, ncurve, v, a_cmd, False, cosa, sina, h
        )
        crossing = graded and ig + 1 < n and cyc_t[ig + 1] < t1
        dh = 0.0
        if crossing:
            # the step crosses a sample with another grade: effective gravity Mtot·g·Δh/ds
            v1, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta, _stalled, dh = graded_step(
                p,
                stage_v,
                stage_eta,
                nstage,
                curve_v,
                curve_f,
                ncurve,
                v,
                a_cmd,
                False,
                cosa,
                h,
                True,
                t,
                cyc_t,
                csin,
                ig,
                0.0,
                False,
            )
        if dtu < h:
            # stopped inside the step: stay at rest for the rest of it
            dtu = h
        feas = 1.0 if abs(v1 - vt) <= TRACE_TOL else 0.0
        if feas < 0.5:
            st[S_MISSED] += 1.0
            st[S_STATUS] = STATUS_TRACE_MISSED
        if vt - v1 > st[S_DEFICIT]:
            st[S_DEFICIT] = vt - v1
        if v <= 0.0 and v1 <= 0.0:
            phase = PH_DWELL
        elif fb + feb > 0.0:
            phase = PH_BRAKE
        elif ft <= 0.0:
            phase = PH_COAST
        elif v1 > v + 1e-9:
            phase = PH_ACCEL
        else:
            phase = PH_CRUISE
        _book(p, ledger, acc, phase, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta)
        a = (v1 - v) / dtu
        st[S_T] = t1
        st[S_S] = s + ds
        st[S_V] = v1
        st[S_H] += dh if crossing else ds * sina
        st[S_A] = a
        if v1 > st[S_VMAX]:
            st[S_VMAX] = v1
        if record:
            _write(
                rec,
                k,
                t1,
                s + ds,
                v1,
                a,
                (a - a_prev) / dtu,
                phase,
                ft,
                fb,
                feb,
                froll,
                fair,
                fgrav,
                grade,
                p[P_VL],
                eta,
                feas,
                vt,
            )
        k += 1
        if t1 >= t_end - 1e-12:
            st[S_DONE] = 1.0
    return k


@njit(cache=True, parallel=True)
def route_many(
    P,
    stage_v,
    stage_eta,
    nstage,
    curve_v,
    curve_f,
    ncurve,
    grade_pos,
    grade_val,
    limit_pos,
    limit_val,
    stop_pos,
    stop_dwell,
    dt,
    V0,
    ST,
    LEDGER,
    ACC,
    max_steps,
):
    """Run :func:`route_run` for N independent vehicles (rows of P), in parallel, no records.
    Writes final states, ledgers and phase accumulators into ST, LEDGER, ACC."""
    n = P.shape[0]
    for i in prange(n):
        rec = np.zeros((1, NREC))
        route_init(ST[i], V0[i])
        route_run(
            P[i],
            stage_v[i],
            stage_eta[i],
            nstage[i],
            curve_v[i],
            curve_f[i],
            ncurve[i],
            grade_pos,
            grade_val,
            limit_pos,
            limit_val,
            stop_pos,
            stop_dwell,
            dt,
            ST[i],
            LEDGER[i],
            ACC[i],
            rec,
            False,
            max_steps,
        )


@njit(cache=True, parallel=True)
def cycle_many(
    P,
    stage_v,
    stage_eta,
    nstage,
    curve_v,
    curve_f,
    ncurve,
    cyc_t,
    cyc_v,
    cyc_grade,
    dt,
    V0,
    ST,
    LEDGER,
    ACC,
    max_steps,
):
    """Run :func:`cycle_run` for N independent vehicles (rows of P), in parallel, no records."""
    n = P.shape[0]
    for i in prange(n):
        rec = np.zeros((1, NREC))
        route_init(ST[i], V0[i])
        cycle_run(
            P[i],
            stage_v[i],
            stage_eta[i],
            nstage[i],
            curve_v[i],
            curve_f[i],
            ncurve[i],
            cyc_t,
            cyc_v,
            cyc_grade,
            dt,
            ST[i],
            LEDGER[i],
            ACC[i],
            rec,
            False,
            max_steps,
        )
