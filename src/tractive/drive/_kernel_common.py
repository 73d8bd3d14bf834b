"""Helpers shared by the route driver and the cycle follower kernels: booking one step into the
ledger and the phase accumulators (``c``: :class:`Driver`), the electric powertrain of one step
(:class:`Electric`: limits before it, drive losses and the inverter's part of them, battery
current and SOC after it), the fuel of the combustion engine (:class:`Combustion`,
:func:`book_engine`, bound here from :mod:`tractive.drive._kernel_engine`), writing one
recorded step, and the njit switch of the pure-Python reference (:mod:`tractive.reference`).
"""

from __future__ import annotations

import math
from collections import namedtuple

from tractive._jit import jit_for
from tractive.physics.records import PH_CRUISE, PH_DWELL

if __name__.endswith("_reference"):
    from tractive.reference import load_engine, load_map, load_step

    _S = load_step()
    _M = load_map()
    _E = load_engine()
else:
    from tractive.drive import _kernel_engine as _E
    from tractive.drive import _kernel_map as _M
    from tractive.physics import step as _S

njit, prange = jit_for(__name__)

__all__ = [
    "Combustion",
    "Driver",
    "Electric",
    "battery_force",
    "battery_force_over",
    "book",
    "book_dwell",
    "book_electric",
    "book_engine",
    "combustion_of",
    "drive_loss",
    "driver_of",
    "electric_limits",
    "electric_of",
    "graded",
    "inverter_part",
    "loss_of",
    "map_fuel",
    "mean_speed",
    "motor_force_limit",
    "njit",
    "phys_of",
    "prange",
    "resistance",
    "start_trip",
    "step",
    "step_at",
    "tables_of",
    "traction_limits",
    "write_row",
]

Driver = namedtuple("Driver", "vl acc dec jerk emerg paux eta_rec coast_dist coast_min max_time")
"""The driver and the energy book as the kernels see them (values, not references, so that
they stay in registers): line speed VL (m/s), comfort acceleration, service and emergency
deceleration (m/s²), jerk limit (m/s³), auxiliary power (W), ηrec, coasting distance (m) and
minimum share, time limit (s)."""

Electric = namedtuple(
    "Electric",
    "on c_cu c_fe p0 fmot pregen fade inv_f inv_cu inv_fe inv_v q r pdis pchg paux kind pref m",
)
"""The electric powertrain as the kernels see it (scalars and the drive's MOTOR record; the OCV
table is passed beside it): ``on`` (0: the constant chain, nothing else used), the loss model
Ploss = c_cu·F² + c_fe·v + P0 (W/N², W·s/m, W) at the motor-side wheel force F and speed v, the
motor force limit at the wheel (N), the regeneration power limit at the shaft (W), the fade
speed (m/s), the coefficients of the inverter's part of the drive loss (:func:`inverter_part`:
s_inv/Fb 1/N, a_cu/Fb² 1/N², a_fe, 1/vb s/m), the battery's charge Q (C), resistance R (Ω),
discharge and charge power limits (W), the auxiliary power (W, drawn from the battery), the
drive model ``kind`` (0: the loss model; 1: a speed × torque map, 2: a power-fraction map,
:mod:`tractive.physics.powertrain`), the power-fraction map's reference power (W) and the
MOTOR record ``m`` of the map."""

# Deliberately repeated binding block (as in each kernel module): numba resolves globals at
# compile time, so the helpers are bound to module names here, from the compiled or, for the
# uncompiled test reference, the uncompiled module: the one switch, not a second copy.
step = _S.step
step_at = _S.step_at
adhesion_cap = _S.adhesion_cap
resistance = _S.resistance
mean_speed = _S.mean_speed
graded = _S.graded
phys_of = _S.phys_of
transmission_eta = _S.transmission_eta
traction_limits = _S.traction_limits
G = _S.G
drive_loss = _M.drive_loss
loss_of = _M.loss_of
motor_force_limit = _M.motor_force_limit
battery_force = _M.battery_force
battery_force_over = _M.battery_force_over
Combustion = _E.Combustion
combustion_of = _E.combustion_of
map_fuel = _E.map_fuel
book_engine = _E.book_engine


@njit(cache=True, inline="always")
def tables_of(veh, stages, curve):
    """The stage table (start speeds m/s, ηT, rows in use) and the effort curve (speeds m/s,
    forces N, rows in use) of a VEHICLE record and its STAGE and CURVE rows, as arrays for
    :func:`traction_limits` (taken once before a kernel's loop)."""
    return stages["v"], stages["eta"], veh["nstage"], curve["v"], curve["f"], veh["ncurve"]


# Deliberately spelt out (like every *_of): numba compiles no generic record -> namedtuple
# conversion (no unpacking of a field list), so each *_of lists its fields in the tuple's order.
@njit(cache=True, inline="always")
def driver_of(veh, drv):
    """:class:`Driver` of a VEHICLE and a DRIVER record."""
    return Driver(
        veh["vl"],
        veh["acc"],
        veh["dec"],
        veh["jerk"],
        veh["emerg"],
        veh["paux"],
        veh["eta_rec"],
        drv["coast_dist"],
        drv["coast_min"],
        drv["max_time"],
    )


@njit(cache=True, inline="always")
def book(c, ledger, acc, phase, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta):
    """Add the works of one step (forces in N over ds m and dtu s) to the LEDGER record and to
    row ``phase`` of the PHASE accumulators (seed §2.4.3: W = Σ F·ds, Waux = Paux·t)."""
    wt = ft * ds
    wm = wt * (1.0 / eta)
    waux = c.paux * dtu
    ledger["traction"] += wt
    ledger["motor"] += wm
    ledger["roll"] += froll * ds
    ledger["air"] += fair * ds
    ledger["brake"] += fb * ds
    ledger["ebrake"] += feb * ds
    ledger["regen"] += c.eta_rec * feb * ds
    ledger["grav"] += fgrav * ds
    ledger["aux"] += waux
    row = acc[phase]
    row["time"] += dtu
    row["dist"] += ds
    row["traction"] += wt
    row["motor"] += wm
    row["friction"] += (froll + fair) * ds
    row["brake"] += (fb + feb) * ds
    row["aux"] += waux


@njit(cache=True, inline="always")
def book_dwell(c, ledger, acc, dtu):
    """:func:`book` of a step of dtu s standing at a stop (PH_DWELL: no distance, no forces
    doing work): the auxiliary energy and the time only. Every other term :func:`book` would
    add is an exact zero (x + 0.0 = x), so the ledger is the same to the bit; the route
    driver dwells a quarter of its steps on a city route with stops."""
    waux = c.paux * dtu
    ledger["aux"] += waux
    row = acc[PH_DWELL]
    row["time"] += dtu
    row["aux"] += waux


@njit(cache=True, inline="always")
def write_row(
    traj, k, t, s, v, a, j, phase, ft, fb, feb, froll, fair, fgrav, grade, vlim, eta, feas, vt,
    soc, pbat, pfuel, weng, prec
):  # fmt: skip
    """Write recorded step k (TRAJ): the state at its end and the forces held over it (SI);
    ``prec`` the regenerated power of the step (W: the ledger's regen over it / its time)."""
    r = traj[k]
    r["t"] = t
    r["s"] = s
    r["v"] = v
    r["a"] = a
    r["j"] = j
    r["phase"] = phase
    r["ft"] = ft
    r["fb"] = fb
    r["feb"] = feb
    r["froll"] = froll
    r["fair"] = fair
    r["fgrav"] = fgrav
    r["grade"] = grade
    r["vlim"] = vlim
    r["eta"] = eta
    r["feas"] = feas
    r["vtarget"] = vt
    r["soc"] = soc
    r["pbat"] = pbat
    r["pfuel"] = pfuel
    r["weng"] = weng
    r["prec"] = prec


@njit(cache=True, inline="always")
def start_trip(veh, run, traj, v0, grade, cosa, vlim, vtarget, eta):
    """Start one recorded trip: the fresh (zeroed) RUN record at speed v0 (m/s) and the
    VEHICLE record's initial state of charge, and the initial TRAJ row 0 (at rest or moving at
    v0 on the first grade, Fgrav = Mtot·g·sin α; limit ``vlim`` and target ``vtarget`` m/s,
    ηT ``eta``). Done in the kernel: a record field written from Python costs about a
    microsecond, a tenth of a drive cycle's run."""
    run["v"] = v0
    run["v0"] = v0
    run["vmax"] = v0
    run["soc"] = veh["bat_soc0"]
    write_row(traj, 0, 0.0, 0.0, v0, 0.0, 0.0, PH_DWELL if v0 == 0 else PH_CRUISE, 0.0, 0.0, 0.0,
              0.0, 0.0, veh["mtot"] * G * (grade * cosa), grade, vlim, eta, 1.0, vtarget,
              run["soc"], 0.0, 0.0, 0.0, 0.0)  # fmt: skip


# ---- electric powertrain ------------------------------------------------------------------------
# Deliberately spelt out (like every *_of): numba compiles no generic record -> namedtuple
# conversion (no unpacking of a field list), so each *_of lists its fields in the tuple's order.
@njit(cache=True, inline="always")
def electric_of(veh, motors):
    """:class:`Electric` of a VEHICLE record and the MOTOR records of the packed maps."""
    return Electric(
        veh["ev_on"],
        veh["ev_c_cu"],
        veh["ev_c_fe"],
        veh["ev_p0"],
        veh["ev_fmot"],
        veh["ev_pregen"],
        veh["ev_fade"],
        veh["ev_inv_f"],
        veh["ev_inv_cu"],
        veh["ev_inv_fe"],
        veh["ev_inv_v"],
        veh["bat_q"],
        veh["bat_r"],
        veh["bat_pdis"],
        veh["bat_pchg"],
        veh["paux"],
        veh["ev_kind"],
        veh["ev_pref"],
        motors[veh["ev_map"]],
    )


@njit(cache=True, inline="always")
def ocv(ocv_soc, ocv_v, nocv, soc, j):
    """(Voc V, cell j): the pack's open-circuit voltage Voc(SOC), linear between the table's
    points, constant beyond (the tables are padded to full length with their last point), and
    the cell j of the table it used, the last point below SOC (0 when none), to pass back as
    the start of the next call's search. Any start in [0, nocv) gives the same cell, since the
    SOC axis increases (checked by the battery's validator); starting from the last one the
    search takes a step or two instead of a pass over the table: SOC is on the critical path
    of every step of an electric trip (it sets the limits of the next step)."""
    while j + 1 < nocv and ocv_soc[j + 1] < soc:
        j += 1
    while j > 0 and not (ocv_soc[j] < soc):
        j -= 1
    i = min(j, nocv - 2)
    s0 = ocv_soc[i]
    s1 = ocv_soc[i + 1]
    u0 = ocv_v[i]
    u1 = ocv_v[i + 1]
    w = (soc - s0) / (s1 - s0)
    w = min(max(w, 0.0), 1.0)
    return u0 + w * (u1 - u0), j


@njit(cache=True, inline="always")
def phys_with(ph, pmax, fmax, regen_share):
    """The :class:`~tractive.physics.step.Phys` ``ph`` with another power limit ``pmax`` (W),
    force limit ``fmax`` (N; in :func:`step` only the electric brake's cap uses it) and
    regeneration share. The field list is checked against ``Phys._fields`` by the tests."""
    return _S.Phys(
        ph.mtot,
        ph.me,
        ph.inv_me,
        pmax,
        fmax,
        ph.curve_k,
        ph.adh_share,
        ph.adh_x,
        ph.adh_mu0,
        ph.adh_mu1,
        ph.adh_mu2,
        ph.adh_k,
        ph.r0,
        ph.k,
        ph.drag,
        ph.road_a,
        ph.road_b,
        ph.emerg,
        regen_share,
        ph.euler,
        ph.wind,
    )


@njit(cache=True, inline="always")
def power_rise_cap(ph, p_rise, p_floor, p_out, a_dem, vr, cosa, sina, dt, crv):
    """``ph`` with the power rise limit of a traction step of dt s: the power at the drive's
    output at most max(p_out + p_rise·Pmax·dt, p_floor·Pmax) (p_out that of the step before, W;
    p_rise = 1/τ, 1/s; p_floor a share; Pmax = ``ph.pmax``, the whole powertrain's), NREL
    FASTSim's transient limit (FASTSim 2 ``fc_sec_to_peak_pwr``, ``mc_sec_to_peak_pwr``;
    FASTSim 3 ``pwr_ramp_lag``, ``pwr_out_max_init``). A braking step (the demanded wheel force
    below 0, as :func:`~tractive.physics.step.step_at` finds it) keeps ``ph``: the limit is on
    traction only. The test takes the step's first grade: a step that crosses a grade change
    is a traction or a braking step by its first grade (docs/validation.md)."""
    cap = max(p_out + p_rise * ph.pmax * dt, p_floor * ph.pmax)
    if cap >= ph.pmax:
        return ph
    fg = ph.mtot * G
    froll, fair = resistance(ph, vr, fg, cosa, crv)
    if ph.me * a_dem + froll + fair + fg * sina < 0.0:
        return ph
    return phys_with(ph, cap, ph.fmax, ph.regen_share)


@njit(cache=True, inline="always")
def moving_start_power(ph, eta, v, cosa, sina, crv):
    """The output power a run that starts at speed v (m/s) rises from under the power rise
    limit: the power that holds v against the resistances and the grade, FR·v/ηT, within
    [0, Pmax] (a vehicle that was cruising at v; 0 at rest)."""
    fg = ph.mtot * G
    froll, fair = resistance(ph, v, fg, cosa, crv)
    return min(max((froll + fair + fg * sina) * v / eta, 0.0), ph.pmax)


@njit(cache=True, inline="always")
def battery_room(e, voc, soc, dt):
    """(charge, discharge) power limits of one step of dt s from the state of charge, W at the
    terminals: the charge that fills the battery to SOC 1, or empties it to 0, within the step
    (Voc·Q·(1 − SOC)/dt and Voc·Q·SOC/dt), also the rated limits; 0 at the bounds. Keeps SOC
    within [0, 1] (to the resistive loss of a draining step)."""
    if dt <= 0.0:
        return 0.0, 0.0
    qv = voc * e.q * (1.0 / dt)
    pch = min(e.pchg, qv * (1.0 - soc)) if soc < 1.0 else 0.0
    pdis = min(e.pdis, voc * voc * (0.25 / e.r), qv * soc) if soc > 0.0 else 0.0
    return pch, pdis


@njit(cache=True, inline="always")
def electric_limits(e, ph, voc, soc, v, a_dem, vr, cosa, sina, dt, eta, fcap, crv, pgen):
    """The limits of one step (dt s) from the electric powertrain at its start speed v (m/s),
    demanded acceleration a_dem (m/s²) and the speed vr of its resistances
    (:func:`~tractive.physics.step.resistance_speed`, as :func:`step_at` takes it), state of
    charge and Voc (V), and the largest power
    ``pgen`` (W) a series hybrid's generator adds to the DC bus (0 otherwise): returns (Phys for
    :func:`step`, traction force limit N).

    Traction: the battery gives at most min(discharge limit, Voc²/(4R)) at its terminals (0 at
    SOC <= 0), less the auxiliary power; the drive's electrical input F·v + c_cu·F² + c_fe·v + P0
    must stay within it, so the motor-side force F is at most Fel(v), the root of that quadratic,
    and the wheel force at most ηT·Fel and the motor force limit. Fel falls with v: taken at the
    highest speed the step can reach, v + max(a_dem, 0)·dt, it holds the battery limit at every
    speed of the step (the demand capped by the acceleration the force limits allow). Braking
    (the demanded wheel force below 0 at v): the
    electric brake force at most the motor force limit and (shaft power limit, and the charge
    limit at the terminals plus the auxiliary power, 0 at SOC >= 1)/(ηT·v), and the share of
    the braking force done electrically faded by min(1, v/v_fade). A map (``e.kind`` > 0): Fel
    from :func:`battery_force_over` the speeds the step can reach (from the coasting speed
    v + min(−FR/ME, 0)·dt to that highest speed: a map's input need not rise with the speed),
    and the motor-side force at most the map's torque
    limit at v (:func:`motor_force_limit`: traction FT <= ηT·Flim, electric brake FEB <=
    Flim/ηT)."""
    fg = ph.mtot * G
    # the resistances where :func:`step` takes them, so that both see the same braking sign
    froll, fair = resistance(ph, vr, fg, cosa, crv)
    braking = ph.me * a_dem + froll + fair + fg * sina < 0.0
    pch, pb = battery_room(e, voc, soc, dt)
    if braking:
        pr = min(e.pregen, pch + e.paux)
        fr = 0.0
        share = ph.regen_share
        if v > 0.0:
            fr = min(e.fmot, pr / (eta * v))
            if e.kind == 1:
                fr = min(fr, motor_force_limit(e, v) / eta)
            if v < e.fade:
                share *= v / e.fade
        return phys_with(ph, max(ph.pmax, fr * v), fr, share), fcap
    # the highest speed the step can reach: the demand, at most what the force limits allow
    a_reach = (min(fcap, adhesion_cap(ph, v, fg, cosa)) - froll - fair - fg * sina) * ph.inv_me
    ve = v + min(max(a_dem, 0.0), max(a_reach, 0.0)) * dt
    if e.kind != 0:
        v_low = max(v + min(-(froll + fair + fg * sina) * ph.inv_me, 0.0) * dt, 0.0)
        fm = battery_force_over(e, v_low, ve, pb + pgen - e.paux)
        return ph, min(fcap, eta * min(fm, motor_force_limit(e, v)), e.fmot)
    rest = pb + pgen - e.paux - e.c_fe * ve - e.p0
    fw = fcap / eta
    if rest >= ph.pmax + e.c_cu * fw * fw:
        return ph, min(fcap, e.fmot)  # the drive cannot draw more than the battery gives
    fm = 0.0
    if rest > 0.0:
        if e.c_cu > 0.0:
            fm = 2.0 * rest / (ve + math.sqrt(ve * ve + 4.0 * e.c_cu * rest))
        elif ve > 0.0:
            fm = rest / ve
        else:
            fm = math.inf
    return ph, min(fcap, eta * fm, e.fmot)


# x * (1.0 / dtu), x * (1.0 / eta) in the bookings, not x / dtu: the reciprocal depends on the
# step's length (or ηT) only, so it is ready long before x, and the multiplication is 3 cycles
# on the step's chain instead of a division's 13. arcp does not make that change by itself:
# LLVM shares a reciprocal only among the divisions of one basic block, and the guards
# (``if dtu > 0.0``) split them (UDDS kernel alone, same run: hybrid-car 109 -> 104 µs,
# series-hybrid-car 108 -> 101, bev-car 84 -> 79, car 47.5 -> 47; exact at dt = 1 s, where the
# reciprocal is 1, a rounding otherwise).
@njit(cache=True, inline="always")
def _drive_works(e, ds, dtu, ft, fb, feb, eta):
    """The drive's side of one step (see :func:`book_electric`): returns (fb, feb, energy the
    DC bus must give over the step J incl. Paux, returned energy J, drive loss J, the
    motor-side force of the step's flow N (traction or electric braking: a step has one, not
    both; for :func:`inverter_part`), gear loss J)."""
    vbar = ds * (1.0 / dtu) if dtu > 0.0 else 0.0
    loss_t = 0.0
    shaft_t = 0.0
    if ft > 0.0 and ds > 0.0:
        fm = ft * (1.0 / eta)
        shaft_t = fm * ds
        loss_t = loss_of(e, fm, vbar, False) * dtu
    back = 0.0
    loss_r = 0.0
    if feb > 0.0 and ds > 0.0:
        fm = feb * eta
        loss_r = loss_of(e, fm, vbar, True) * dtu
        back = fm * ds - loss_r
        if back <= 0.0:
            fb += feb
            feb = 0.0
            back = 0.0
            loss_r = 0.0
    gear = (1.0 - eta) * feb * ds
    e_bus = shaft_t + loss_t - back + e.paux * dtu
    return fb, feb, e_bus, back, loss_t + loss_r, ft * (1.0 / eta) if ft > 0.0 else feb * eta, gear


@njit(cache=True, inline="always")
def inverter_part(e, loss, fm, v):
    """The inverter's part of a drive loss ``loss`` (J or W: motor and inverter together, as
    the loss model and the maps give it) at motor-side force fm (N) and speed v (m/s), either
    way: the share it has in the measured drive at the same point relative to the rated one,
    y = fm/Fb, x = v/vb, s_inv·y/(s_inv·y + a_cu·y² + a_fe·x^1.5)
    (:data:`tractive.physics.powertrain.INVERTER_SPLIT`), with the coefficients in force
    (s_inv/Fb, a_cu/Fb²: finite for any s_inv >= 0); the motor's part is the rest."""
    num = e.inv_f * fm
    x = v * e.inv_v
    den = num + e.inv_cu * fm * fm + e.inv_fe * x * math.sqrt(x)
    return loss * num / max(den, 1e-300)  # 0 without a force or with s_inv = 0


@njit(cache=True, inline="always")
def _battery_works(e, ledger, voc, soc, e_term, dtu):
    """The battery's side of one step: ``e_term`` J out of its terminals over dtu s into the
    LEDGER; returns (SOC at the end, terminal power W)."""
    p = e_term * (1.0 / dtu) if dtu > 0.0 else 0.0
    disc = voc * voc - 4.0 * e.r * p
    cur = 2.0 * p / (voc + math.sqrt(max(disc, 0.0)))
    ledger["battery"] += e_term
    ledger["battery_loss"] += e.r * cur * cur * dtu
    ledger["cells"] += voc * cur * dtu
    return soc - cur * dtu / e.q, p


@njit(cache=True, inline="always")
def book_electric(e, ledger, voc, soc, ds, dtu, ft, fb, feb, eta):
    """The electric powertrain's works of one step (forces in N over ds m and dtu s, ηT) into
    the LEDGER record; returns (fb, feb, SOC at the end, battery terminal power W).

    Mean speed v̄ = ds/dtu; traction: shaft work FT·ds/ηT plus the drive loss
    Ploss(FT/ηT, v̄)·dtu from the DC bus; regeneration: shaft work ηT·FEB·ds less
    Ploss(ηT·FEB, v̄)·dtu back to it (the gear loss (1 − ηT)·FEB·ds booked; a step whose
    regeneration would not cover the drive's losses brakes by friction instead: same forces,
    FEB moved to FB). The battery gives P = (traction − regeneration)/dtu + Paux at its
    terminals: I = 2P/(Voc + sqrt(Voc² − 4RP)) (the root of P = Voc·I − R·I² that is 0 at
    P = 0), loss R·I²·dtu, cells Voc·I·dtu, SOC −= I·dtu/Q."""
    fb, feb, e_term, back, loss, fm, gear = _drive_works(e, ds, dtu, ft, fb, feb, eta)
    ledger["regen"] += back
    ledger["drive_loss"] += loss
    ledger["inverter_loss"] += inverter_part(e, loss, fm, ds * (1.0 / dtu) if dtu > 0.0 else 0.0)
    ledger["gear_regen"] += gear
    soc, p = _battery_works(e, ledger, voc, soc, e_term, dtu)
    return fb, feb, soc, p
