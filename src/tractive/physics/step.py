"""The physics step: one time step of the longitudinal vehicle equation (shared by the trip
kernels and the microsimulation).

Seed Eq. 2.2: ``FT(v) − FR(v) − Fgrav = ME·dv/dt``. The state of each vehicle is advanced in
steps of ``dt`` with every force held constant over the step:

* ``v1 = v0 + a·dt`` with ``a = (FT − FB − FEB − Froll − Fair − Fgrav)/ME``,
* ``s1 = s0 + (v0 + v1)/2·dt`` (mean speed; scheme ``"exact"``, the default), or
  ``s1 = s0 + v0·dt`` (the seed's explicit Euler scheme of §2.3.2, ``"euler"``).

With the mean-speed update ``½·ME·(v1² − v0²) = ΣF·(s1 − s0)``, so the discrete work of all forces
equals the change of kinetic plus potential energy to rounding (seed §2.4.2), at any dt.

The speed-dependent resistances (rolling with its v² term, air drag, coast-down B·v and C·v²)
are held at the step's mean speed (midpoint rule, second order in dt), not at its start
speed (first order): at the mean speed of the demanded step, ``v0 + a_dem·dt/2`` (``v0/2``
when the demand stops the vehicle inside the step); when a force or the power limit binds,
at the mean speed of the limited step (taken again once); coasting, at the mean speed
predicted from the resistances at v0. The resistances then do the same work over a step as
``FR(v̄)·v̄·dt``, the rule of FASTSim and ADVISOR (drag power ½·ρ·cx·S·v̄³ at the step's mean
speed v̄), and a cycle's road-load energies at dt = 1 s agree with its own dt → 0 limit to
about 0.01 % (at the start speed: 0.2 % low in traction on UDDS). The Euler scheme keeps the
seed's forces at v0, and so does :func:`start_step`, the microsimulation's step. The trip
kernels give the speed to :func:`step_at` before the step's decision: the cycle follower the
trace's mean speed, the route driver the mean speed predicted from its previous step's
acceleration. Whatever the
speed taken, the forces are constant over the step, so the energy balance above stays exact.

Traction is limited by the force limit at low speed (adhesion, tabulated effort curve) and by
power: when the power limit binds, the traction force over the step is the constant force whose
work over the step is exactly ``ηT·Pmax·dt`` (a quadratic in v1), so a full-power run without
resistances gives ``v² = v0² + 2·ηT·P·t/ME`` exactly, and v = 0 is never singular.

A step that would reverse the speed is shortened so that the vehicle stops exactly (v = 0).

Gravity (seed §2.2.1, §2.4.1): grade = tan α, position s is the distance along the line and the
elevation is h(s) = ∫ sin α ds, so Fgrav = Mtot·g·sin α. A step that crosses a grade change holds
the effective force Mtot·g·Δh/ds (:func:`graded`), so the booked potential energy is
Mtot·g·(h_end − h_start) at any dt.

The vehicle enters as a :class:`Phys` tuple of numbers (built from a VEHICLE and a DRIVER
record by :func:`phys_of`): one implementation of the physics for trips, cycles, batches and
the microsimulation.
Everything here is plain numeric Python compiled by numba (``cache=True``). Loaded under a
module name ending in ``_reference`` (see :mod:`tractive.reference`) it is the same code
uncompiled: the pure-Python reference the tests compare against.
"""

from __future__ import annotations

import math
from collections import namedtuple

from tractive._jit import jit_for
from tractive.constants import STANDARD_GRAVITY

if __name__.endswith("_reference"):
    from tractive.reference import load_elevation, load_limits

    _L = load_limits()
    _E = load_elevation()
else:
    from tractive.physics import elevation as _E
    from tractive.physics import limits as _L

njit, prange = jit_for(__name__)

transmission_eta = _L.transmission_eta
force_cap = _L.force_cap
traction_limits = _L.traction_limits
elevation_gain = _E.elevation_gain
_sine_range = _E._sine_range

G = STANDARD_GRAVITY
"""Standard gravity, m/s² (a compile-time constant of the kernels)."""
V_REST = 1e-9
"""m/s: a braking step that ends below this speed ends at rest, and a vehicle below it that is
not asked to accelerate stands (1 nm/s: far below any physical speed, far above the rounding
of v0 + a·dt that would otherwise leave it creeping, with traction holding it against rolling
resistance and the drive's fixed losses counted, through a whole stop)."""

Phys = namedtuple(
    "Phys",
    "mtot me inv_me pmax fmax curve_k adh_share adh_x adh_mu0 adh_mu1 adh_mu2 adh_k r0 k drag "
    "road_a road_b emerg regen_share euler wind",
)
"""The vehicle as the step sees it: masses (kg), 1/ME, Pmax (W), motor force limit (N), the
adhesion law (:class:`tractive.physics.adhesion.AdhesionLaw`: driven share, weight transfer
±h/L, μ(v) = mu0 + mu1/(v + mu2), and for a constant μ the limit per unit weight adh_k), rolling
coefficients r0 and k (s²/m²), ½·ρ·cx·S or the coast-down C (kg/m), the coast-down A (N) and
B (N·s/m) (both 0 without coast-down coefficients), aE (m/s²), regenerated braking share,
the Euler flag and the head wind (m/s). Scalars only: a tuple holding arrays would be
copied with a reference-count increment and decrement per use in the kernels' loops
(atomic operations, most of a step's time); the stage and effort-curve tables enter through
:func:`traction_limits`."""


# Deliberately spelt out (like every *_of): numba compiles no generic record -> namedtuple
# conversion (no unpacking of a field list), so each *_of lists its fields in the tuple's order.
@njit(cache=True, inline="always")
def phys_of(veh, drv):
    """:class:`Phys` of a VEHICLE and a DRIVER record."""
    return Phys(
        veh["mtot"],
        veh["me"],
        veh["inv_me"],
        veh["pmax"],
        veh["fmax"],
        veh["curve_k"],
        veh["adh_share"],
        veh["adh_x"],
        veh["adh_mu0"],
        veh["adh_mu1"],
        veh["adh_mu2"],
        veh["adh_k"],
        veh["r0"],
        veh["k"],
        veh["drag"],
        veh["road_a"],
        veh["road_b"],
        veh["emerg"],
        veh["regen_share"],
        drv["euler"],
        drv["wind"],
    )


@njit(cache=True, inline="always")
def resistance(ph, v, fg, cosa, crv):
    """(Froll, Fair) at speed v, N: Froll = (r0 + k·v²)·Mtot·g·cos α + A·cos α + B·v and
    Fair = drag·(v + w)·|v + w| with the head wind w (seed §2.2.2; coast-down road load
    A + B·v + C·v², see :func:`tractive.physics.forces.road_load`). ``fg`` = Mtot·g. Without
    A, B, C the extra terms are exactly 0 and without wind (v + 0)·|v + 0| = v·v, so the sums
    are those of the seed's law bit for bit. ``crv`` is the specific curve resistance w(R) of
    the segment (:mod:`tractive.physics.curves`), booked with Froll for rail vehicles
    (``curve_k`` 1) as w·Mtot·g; on a straight it adds exactly 0."""
    froll = (ph.r0 + ph.k * v * v) * fg * cosa + (ph.road_a * cosa + ph.road_b * v)
    froll += ph.curve_k * crv * fg
    va = v + ph.wind
    return froll, ph.drag * va * abs(va)


@njit(cache=True, inline="always")
def mean_speed(v0, a, dt):
    """Mean speed of a step from v0 (m/s) at constant acceleration a (m/s²) over dt (s), m/s:
    v0 + a·dt/2, or v0/2 when the step stops inside dt (the mean while it moves)."""
    # v0 + a·dt/2 >= v0/2 exactly when the step does not stop: one max, no branch
    return max(v0 + 0.5 * a * dt, 0.5 * v0)


@njit(cache=True, inline="always")
def resistance_speed(ph, v0, a_dem, dt):
    """The speed (m/s) at which :func:`step` evaluates the resistances of a step demanding a_dem
    (m/s²): the step's mean speed under the demand (:func:`mean_speed`), v0 for the Euler
    scheme."""
    if ph.euler:
        return v0
    return mean_speed(v0, a_dem, dt)


@njit(cache=True, inline="always")
def adhesion_cap(ph, v, fg, cosa):
    """Traction limit from adhesion at speed v (m/s), N: μ(v)·FG·cos α·s/(1 + x·μ), at most
    μ·FG·cos α (the whole weight on the driven wheels); ``fg`` = Mtot·g. The law of
    :mod:`tractive.physics.adhesion` (:func:`~tractive.physics.adhesion.adhesion_force`)."""
    if ph.adh_mu1 == 0.0:  # constant μ: the limit per unit weight is packed (no division)
        return ph.adh_k * fg * cosa
    mu = ph.adh_mu0 + ph.adh_mu1 / (v + ph.adh_mu2)
    f = mu * fg * cosa
    d = 1.0 + ph.adh_x * mu
    if d > ph.adh_share:
        f *= ph.adh_share / d
    return f


@njit(cache=True, inline="always")
def _power_speed(me, v0, pw, fres, dt):
    """End speed (m/s) of a step at constant traction power pw (W) against the resistance fres
    (N) held over it: the root of ME·(v1² − v0²) = 2·pw·dt − fres·(v0 + v1)·dt, or −1 when
    there is none with v0 + v1 > 0."""
    b = fres * dt
    c = me * v0 * v0 + 2.0 * pw * dt - b * v0
    disc = b * b + 4.0 * me * c
    if disc > 0.0:
        v1p = (-b + math.sqrt(disc)) / (2.0 * me)
        if v0 + v1p > 0.0:
            return v1p
    return -1.0


@njit(cache=True, inline="always")
def _traction(ph, eta, fcap, v0, f_wheel, froll, fair, fgrav, fg, cosa, dt, crv, mid):
    """The traction force of a step that demands the wheel force f_wheel >= 0 (N), with
    (Froll, Fair) at the demand's mean speed: (FT, Froll, Fair). FT is at most the force limits
    and ηT·Pmax at the step's mean speed (see :func:`step`); a step where a limit binds goes to
    :func:`_limited`."""
    ft = min(f_wheel, fcap, adhesion_cap(ph, v0, fg, cosa))
    pw = eta * ph.pmax
    fres = froll + fair + fgrav
    if ft < f_wheel or ft * (v0 + 0.5 * (ft - fres) * ph.inv_me * dt) > pw:
        return _limited(ph, pw, ft, ft < f_wheel, v0, froll, fair, fgrav, fg, cosa, dt, crv, mid)
    return ft, froll, fair


@njit(cache=True, inline="always")
def _limited(ph, pw, ft, capped, v0, froll, fair, fgrav, fg, cosa, dt, crv, mid):
    """:func:`_traction` of a step where the force limit (``capped``: FT below the demand) or
    the power pw = ηT·Pmax (W) binds. The step's mean speed is then lower than the demand's,
    and the resistances are taken again at the mean speed of the limited step (exact scheme):
    for a force limit the constant-force step (its acceleration from the resistances at v0:
    the demand's mean speed may be far beyond reach, as in a full-traction run), for the power
    limit the root of :func:`_power_speed` with them (one correction: the power is then exactly
    pw against the resistances held over the step). ``mid`` False (:func:`start_step`): no
    correction, the resistances stay at the start speed."""
    fres = froll + fair + fgrav
    exact = mid and not ph.euler
    if capped and exact:
        froll, fair = resistance(ph, v0, fg, cosa, crv)
        a_lim = (ft - froll - fair - fgrav) * ph.inv_me
        froll, fair = resistance(ph, mean_speed(v0, a_lim, dt), fg, cosa, crv)
        fres = froll + fair + fgrav
    v1 = v0 + (ft - fres) * ph.inv_me * dt
    if ft * 0.5 * (v0 + v1) > pw:
        # power-limited: ME·(v1² − v0²) = 2·ηT·P·dt − FR·(v0 + v1)·dt
        v1p = _power_speed(ph.me, v0, pw, fres, dt)
        if v1p >= 0.0 and exact:
            froll, fair = resistance(ph, 0.5 * (v0 + v1p), fg, cosa, crv)
            fres = froll + fair + fgrav
            v1p = _power_speed(ph.me, v0, pw, fres, dt)
        if v1p >= 0.0:
            ft = min(ft, 2.0 * pw / (v0 + v1p))
    return ft, froll, fair


@njit(cache=True, inline="always")
def _stand(ph, eta, v0, fg, cosa, fgrav, dt, crv):
    """:func:`step` of a vehicle at rest (or below V_REST) that is not asked to accelerate:
    rolling resistance is static friction, brakes hold the vehicle."""
    if v0 <= 0.0:
        return 0.0, 0.0, dt, 0.0, 0.0, 0.0, 0.0, 0.0, fgrav, eta, False
    # a creep below V_REST stops in this step at constant deceleration and stands for the
    # rest of it, its kinetic energy ½·me·v0² booked (by the resistances, and the brakes for
    # what they do not take): without it the ledger lost ½·me·v0² (about 1e-15 J, but all
    # of a trace of nm/s speeds; found by the property test of the electric kernel)
    froll, fair = resistance(ph, v0, fg, cosa, crv)
    fres = froll + fair + fgrav
    need = ph.me * v0 / dt
    if fres >= need:
        ds = 0.5 * v0 * (ph.me * v0 / fres)
        return 0.0, ds, dt, 0.0, 0.0, 0.0, froll, fair, fgrav, eta, False
    return 0.0, 0.5 * v0 * dt, dt, 0.0, need - fres, 0.0, froll, fair, fgrav, eta, False


@njit(cache=True, inline="always")
def step(ph, eta, fcap, v0, a_dem, coast, cosa, sina, dt, crv):
    """Advance one vehicle by one step (seed Eq. 2.2, the one implementation of the physics).

    Parameters: the vehicle ``ph`` (:class:`Phys`); ηT and the traction force limit apart
    from power and adhesion ``fcap`` (N) at v0 (:func:`traction_limits`; the adhesion limit
    :func:`adhesion_cap` on the step's grade is applied here); start speed v0 (m/s); demanded
    acceleration a_dem (m/s²); ``coast`` True for no traction and no brake; cos α and sin α of
    the grade; dt (s); the specific curve resistance ``crv`` of the segment (N/N).

    Returns (v1 m/s, ds m, dt_used s, FT, FB, FEB, Froll, Fair, Fgrav N, ηT, stalled).
    """
    vr = resistance_speed(ph, v0, a_dem, dt)
    if coast and not ph.euler:  # the mean speed of coasting, predicted from the forces at v0
        fg = ph.mtot * G
        froll, fair = resistance(ph, v0, fg, cosa, crv)
        vr = mean_speed(v0, -(froll + fair + fg * sina) * ph.inv_me, dt)
    return step_at(ph, eta, fcap, v0, a_dem, vr, True, coast, cosa, sina, dt, crv)


@njit(cache=True, inline="always")
def start_step(ph, eta, fcap, v0, a_dem, coast, cosa, sina, dt, crv):
    """:func:`step` with the resistances at the start speed v0 (first order in dt): the rule
    of the microsimulation, whose vehicles are many and whose questions are flows. (Its
    energies at dt = 1 s differ from the mean-speed rule's by about 0.1-0.2 % in traction; the
    mean-speed rule made its update about 15 % slower: the resistances then wait for the
    decision a_dem, and the limited steps' corrections take registers.)"""
    return step_at(ph, eta, fcap, v0, a_dem, v0, False, coast, cosa, sina, dt, crv)


@njit(cache=True, inline="always")
def step_rule(mid, ph, eta, fcap, v0, a_dem, coast, cosa, sina, dt, crv):
    """:func:`step` (``mid`` True: the resistances at the mean speed) or :func:`start_step`."""
    if mid:
        return step(ph, eta, fcap, v0, a_dem, coast, cosa, sina, dt, crv)
    return start_step(ph, eta, fcap, v0, a_dem, coast, cosa, sina, dt, crv)


@njit(cache=True, inline="always")
def step_at(ph, eta, fcap, v0, a_dem, vr, mid, coast, cosa, sina, dt, crv):
    """:func:`step` with the speed vr (m/s) of the step's resistances given by the caller (as
    :func:`step` finds it: :func:`resistance_speed` of (v0, a_dem, dt), or coasting's). A cycle
    follower knows it before a_dem, (v0 + v_trace)/2, and so keeps the division of
    a_dem = (v_trace − v0)/dt off the path from one step's speed to the next. With ``mid``
    (a constant of the call site) and the exact scheme, a step where a force or the power
    limit binds takes its resistances again at the mean speed of the limited step
    (:func:`_limited`); ``mid`` False (:func:`start_step`): at vr = v0 throughout."""
    mtot = ph.mtot
    me = ph.me
    fg = mtot * G
    fgrav = fg * sina
    if v0 <= V_REST and (coast or a_dem <= 0.0):
        return _stand(ph, eta, v0, fg, cosa, fgrav, dt, crv)
    froll, fair = resistance(ph, vr, fg, cosa, crv)
    ft = 0.0
    fb = 0.0
    feb = 0.0
    if not coast:
        fres = froll + fair + fgrav
        f_wheel = me * a_dem + fres
        if f_wheel >= 0.0:
            ft, froll, fair = _traction(ph, eta, fcap, v0, f_wheel, froll, fair, fgrav, fg,
                                        cosa, dt, crv, mid)  # fmt: skip
            if v0 <= 0.0 and ft <= froll + fair + fgrav:
                # cannot start: the grade, rolling resistance and a head wind's drag exceed the
                # traction limit (the limited step's mean speed is then 0: fair is 0 at rest
                # without wind)
                return 0.0, 0.0, dt, 0.0, 0.0, 0.0, 0.0, 0.0, fgrav, eta, True
        else:
            # the brakes guarantee the emergency deceleration aE on any grade
            fbrake = min(-f_wheel, me * ph.emerg + max(0.0, -fres))
            share = ph.regen_share
            if share > 0.0:
                ecap = ph.fmax
                if v0 > 0.0:
                    ecap = min(ecap, ph.pmax / v0)
                feb = min(share * fbrake, ecap)
            fb = fbrake - feb
    net = ft - fb - feb - froll - fair - fgrav
    a = net * ph.inv_me
    v1 = v0 + a * dt
    dtu = dt
    if v1 < 0.0 or (a < 0.0 and v1 <= V_REST):
        # the vehicle comes to rest inside the step: shorten it so that it stops exactly (a
        # speed left below V_REST by rounding is a stop too, not a creep at 1e-16 m/s)
        if v1 < 0.0:
            dtu = -v0 / a
        v1 = 0.0
    if ph.euler:
        ds = v0 * dtu
    else:
        ds = 0.5 * (v0 + v1) * dtu
    return v1, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta, False


@njit(cache=True)
def graded(
    ph,
    eta,
    fcap,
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
    crv,
    mid,
):
    """:func:`step` for a step that crosses a grade change (sin α not constant over it);
    ``eta`` and ``fcap`` at v0 as for :func:`step`; ``mid`` False: :func:`start_step`.

    The gravity force held over the step is the effective one, Fgrav = Mtot·g·Δh/ds, with Δh the
    elevation actually gained over the distance ds covered (:func:`elevation_gain`). ds depends
    on Fgrav, so Fgrav/(Mtot·g) = σ is the root of Φ(σ) = Δh(ds(σ))/ds(σ) = σ: first by
    fixed-point iteration (exact after one iteration whenever the demand is met, since ds then
    does not depend on gravity), else by the Illinois method on the bracket of the smallest and
    largest sin α within reach (ds falls as σ rises, so Φ − σ changes sign on it). Rolling
    resistance keeps the cos α of the segment where the step starts.

    Returns the tuple of :func:`step` followed by Δh (m); Fgrav·ds = Mtot·g·Δh to
    rounding, so the ledger's potential energy is Mtot·g·(h_end − h_start) and the energy
    balance still closes exactly.
    """
    euler = ph.euler
    sig = sines[ig]
    r = step_rule(mid, ph, eta, fcap, v0, a_dem, coast, cosa, sig, dt, crv)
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
        r = step_rule(mid, ph, eta, fcap, v0, a_dem, coast, cosa, sig, dt, crv)
    # bracket: the segments within reach at the smallest sin α (the farthest step)
    lo = sines[ig]
    hi = lo
    while True:
        rl = step_rule(mid, ph, eta, fcap, v0, a_dem, coast, cosa, lo, dt, crv)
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
        rr = step_rule(mid, ph, eta, fcap, v0, a_dem, coast, cosa, s_, dt, crv)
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
        r = step_rule(mid, ph, eta, fcap, v0, a_dem, coast, cosa, sig, dt, crv)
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
