"""The route driver kernel (seed §2.3.2–2.3.3): one vehicle driven along a line with stops.

:func:`route_run` drives one vehicle (VEHICLE, STAGE and CURVE records, the fleet's MOTOR maps,
a DRIVER record) along a line (GRADE, LIMIT, STOP records), advancing a RUN record and booking
into LEDGER and PHASE records, optionally recording TRAJ rows (:mod:`tractive.physics.records`).
:func:`route_trip` starts one recorded trip for Python, :func:`route_chunk` continues it;
:func:`route_many` runs many in parallel; each has a ``*_chain`` twin for the vehicles of the
constant efficiency chain (:func:`has_powertrain`).
"""

from __future__ import annotations

import numpy as np

from tractive.physics.records import (
    OVERSPEED_TOL,
    PH_ACCEL,
    PH_BRAKE,
    PH_COAST,
    PH_CRUISE,
    PH_DWELL,
    SOC_FLOOR,
    STATUS_BATTERY_EMPTY,
    STATUS_OK,
    STATUS_OVER_LIMIT,
    STATUS_OVERRUN,
    STATUS_STALLED,
    STATUS_TIMEOUT,
)

if __name__.endswith("_reference"):
    from tractive.reference import load_common, load_driver, load_hybrid

    _C = load_common()
    _H = load_hybrid()
    _D = load_driver()
else:
    from tractive.drive import _kernel_common as _C
    from tractive.drive import _kernel_hybrid as _H
    from tractive.drive import route_driver as _D

# The helpers this kernel calls, bound to module names (numba resolves globals at compile time),
# from the compiled or, for the uncompiled test reference, the uncompiled helpers. Both kernels
# bind the same names on purpose: this is the one switch, not a second implementation.
njit = _C.njit
prange = _C.prange
book = _C.book
book_engine = _C.book_engine
write_row = _C.write_row
resistance = _C.resistance
mean_speed = _C.mean_speed
step_at = _C.step_at
graded = _C.graded
phys_of = _C.phys_of
transmission_eta = _C.transmission_eta
G = _C.G
driver_of = _C.driver_of
tables_of = _C.tables_of
traction_limits = _C.traction_limits
electric_of = _C.electric_of
electric_limits = _C.electric_limits
power_rise_cap = _C.power_rise_cap
moving_start_power = _C.moving_start_power
book_powertrain = _H.book_powertrain
hybrid_of = _H.hybrid_of
dwell_step = _H.dwell_step
generator_power = _H.generator_power
combustion_of = _C.combustion_of
ocv = _C.ocv
start_trip = _C.start_trip
braking_target = _D.braking_target
command = _D.command
cruise_repeats = _D.cruise_repeats

REPEAT_CRUISE = True
"""Record a steady cruise by repeating its step (bit for bit the step computed again; a
compile-time constant of the kernel). The tests run the uncompiled reference with False, every
step computed in full, and compare."""


@njit(cache=True, fastmath=False, error_model="numpy")
def quotient(x, y):
    """x / y rounded once (IEEE division). Compiled without the kernel's "arcp" (set here: a
    callee inherits its caller's fastmath flags otherwise), so that LLVM cannot turn it into
    x · (1/y) with the reciprocal of other divisions by y (it does so within a basic block, and
    the block's other divisions depend on the code compiled around it: the acceleration of the
    step that comes to rest changed by an ulp with the powertrain's code out of the loop)."""
    return x / y


# The flags of the cycle follower's kernel (fastmath "arcp" and "contract" only, error_model
# "numpy"; see tractive.drive.cycle_kernel): ulps, far inside the 1e-9 of the golden and
# reference tests; 10,000 demo-route variants 7-15 % faster on one thread (same run).
@njit(cache=True, fastmath={"arcp", "contract"}, error_model="numpy")
def route_run(veh, stages, curve, motors, drv, grades, limits, stops, dt, run, ledger, acc, traj,
              record, max_steps, powertrain=True):  # fmt: skip
    """Drive one vehicle along a route (seed §2.3.2–2.3.3) until it is done or ``max_steps``
    steps have been taken. Returns the number of steps taken (TRAJ rows written when
    ``record``). ``run`` (RUN), ``ledger`` (LEDGER) and ``acc`` (PHASE rows) are advanced.
    ``powertrain`` False (a compile-time constant, see :func:`has_powertrain`): the vehicle
    has the constant efficiency chain only (no battery model, engine or hybrid).

    The route driver accelerates within the traction limit, the comfort acceleration and the
    jerk limit; cruises at min(VL, limit) (braking downhill to hold it); optionally coasts
    before stops; brakes at the service deceleration along exact braking curves so that it
    meets every lower limit and stops at each stop; dwells.

    The jerk limit holds in motion except (a) at the step in which the vehicle comes to rest
    (the stopping jerk), (b) when more than 1.25× the service deceleration is needed to meet a
    braking target, and (c) in the last step before a target speed is reached, where the
    acceleration is cut so that the limit is not exceeded.
    """
    # The same prologue as the other trip kernel's, deliberately spelt out in each: the records
    # are read into scalars and namedtuples once (kept in registers), and the arrays stay plain
    # locals, since a tuple holding arrays would be copied with reference counting at every
    # use (docs/architecture.md, "The kernel"); numba cannot unpack a generic field list.
    ph = phys_of(veh, drv)
    c = driver_of(veh, drv)
    e = electric_of(veh, motors)
    ocv_soc = veh["ocv_soc"]
    ocv_v = veh["ocv_v"]
    nocv = veh["nocv"]
    g = combustion_of(veh)
    fc_x = veh["fc_x"]
    fc_eff = veh["fc_eff"]
    fc_gear = veh["fc_gear"]
    hy = hybrid_of(veh)
    # the powertrain's switches: compile-time zeros for the constant efficiency chain (the
    # buses and trains of the presets), so that the battery's, the engine's and the hybrids'
    # code leaves the loop and the registers it held (demo trip kernel alone, same run: about
    # 160 -> 150 µs; 10,000 demo variants on one thread about 1.5 -> 1.25 s)
    e_on = e.on if powertrain else 0
    g_on = g.on if powertrain else 0
    hy_mode = hy.mode if powertrain else 0
    pgen = generator_power(hy, g)
    stage_v, stage_eta, nstage, curve_v, curve_f, ncurve = tables_of(veh, stages, curve)
    ng = grades.shape[0]
    nl = limits.shape[0]
    nstop = stops.shape[0]
    knots = grades["pos"]
    gsin = grades["sin"]
    acc_c = c.acc
    tau_max = (acc_c + c.dec) / c.jerk
    inv_2dec = 0.5 / c.dec
    fg_tot = ph.mtot * G
    inv_dt = 1.0 / dt
    max_time = c.max_time
    # local copy of the state (written back at the end)
    t = run["t"]
    s = run["s"]
    v = run["v"]
    a_prev = run["a"]
    istop = run["stop"]
    dwell = run["dwell"]
    ig = run["grade_index"]
    il = run["limit_index"]
    latch = run["latch"]
    lpos = run["latch_pos"]
    done = run["done"]
    status = run["status"]
    vmax = run["vmax"]
    stoperr = run["stop_error"]
    over = run["overspeed"]
    stallpos = run["stall_pos"]
    coasting = run["coasting"]
    h = run["h"]
    soc, peak_tr, peak_bat = run["soc"], run["peak_traction"], run["peak_battery"]
    p_rise, p_floor, p_out = veh["p_rise"], veh["p_floor"], run["p_out"]  # power rise limit
    j_ocv = 0  # the OCV table's cell of the last step (the start of the next search)
    grade = grades[ig]["grade"]
    cosa = grades[ig]["cos"]
    sina = grade * cosa
    crv = grades[ig]["curve"]
    eta0 = transmission_eta(stage_v, stage_eta, nstage, 0.0)
    if p_rise > 0.0 and t == 0.0 and v > 0.0:  # a run that starts moving: as if cruising
        p_out = moving_start_power(ph, transmission_eta(stage_v, stage_eta, nstage, v), v, cosa,
                                   sina, crv)  # fmt: skip
    k = 0
    while k < max_steps and not done:
        moved = False
        while ig + 1 < ng and knots[ig + 1] <= s:
            ig += 1
            moved = True
        if moved:
            grade = grades[ig]["grade"]
            cosa = grades[ig]["cos"]
            sina = grade * cosa
            crv = grades[ig]["curve"]
        while il + 1 < nl and limits[il + 1]["pos"] <= s:
            il += 1
        vlim = min(c.vl, limits[il]["v"])
        if v - vlim > over:  # a lower limit closer than the vehicle could brake for
            over = v - vlim
            if over > OVERSPEED_TOL and status == STATUS_OK:
                status = STATUS_OVER_LIMIT

        if dwell > 0.0:
            if t + dwell > max_time:  # the run's time ends within the dwell: stand until then
                dwell = max_time - t
                if dwell <= 1e-12:
                    status = STATUS_TIMEOUT
                    done = True
                    break
            # the dwell's steps in a loop of their own: standing, nothing above changes
            while True:
                voc, j_ocv = ocv(ocv_soc, ocv_v, nocv, soc, j_ocv) if e_on else (0.0, j_ocv)
                t, dwell, soc, dtu, pbat, pfuel, weng = dwell_step(
                    c, ledger, acc, record, powertrain, t, dwell, dt, e, voc, soc, g, hy, fc_x,
                    fc_eff, fc_gear, eta0)  # fmt: skip
                peak_bat = max(peak_bat, pbat)
                if record:
                    # brakes hold the vehicle against gravity: shown as brake force, no work
                    fgrav = fg_tot * sina
                    write_row(traj, k, t, s, 0.0, 0.0, -a_prev / dtu, PH_DWELL, 0.0,
                              max(fgrav, 0.0), 0.0, 0.0, 0.0, fgrav, grade, vlim, eta0, 1.0, 0.0,
                              soc, pbat, pfuel, weng, 0.0)  # fmt: skip
                a_prev = 0.0
                k += 1
                if soc < SOC_FLOOR and status == STATUS_OK:  # the auxiliaries drained it
                    status = STATUS_BATTERY_EMPTY
                if dwell <= 1e-12:
                    dwell = 0.0
                    istop += 1
                    if istop >= nstop:
                        done = True
                    if t >= max_time * (1.0 - 1e-12) - 1e-9:  # cut at max_time (to rounding)
                        status = STATUS_TIMEOUT
                        done = True
                    break
                if k >= max_steps:
                    break
            continue

        s_stop = stops[istop]["pos"]
        d_stop = s_stop - s
        # ``reach`` bounds every jerk-limited braking distance from the next step's state
        vq = v + acc_c * dt
        reach = vq * (tau_max + dt) + acc_c * tau_max * tau_max / 3.0 + vq * vq * inv_2dec
        if latch == 2 and s >= lpos:
            latch = 0
        latch_in = latch
        coasting_in = coasting
        # the step's resistances at the mean speed predicted from the previous step's
        # acceleration (the driver's jerk limit keeps it within jerk·dt²/2 of the step's own):
        # known before the driver's decision, so off the path from one step's speed to the next
        vr = v if ph.euler else mean_speed(v, a_prev, dt)
        target = braking_target(c, limits, il, s, v, vlim, s_stop, latch, lpos, a_prev,
                                 reach, dt)  # fmt: skip
        a_cmd, phase, coast, latch, lpos, vlim, best_kind = command(
            c, ph, target, s, v, vlim, d_stop, latch, lpos, coasting, a_prev, cosa, sina, dt, crv
        )
        coasting = coast

        eta_v, fcap = traction_limits(stage_v, stage_eta, nstage, ph.fmax, curve_v, curve_f,
                                      ncurve, v)  # fmt: skip
        ph_s = ph
        if p_rise > 0.0 and not coast:
            ph_s = power_rise_cap(ph, p_rise, p_floor, p_out, a_cmd, vr, cosa, sina, dt, crv)
        voc = 0.0
        if e_on and not coast:
            voc, j_ocv = ocv(ocv_soc, ocv_v, nocv, soc, j_ocv)
            ph_s, fcap = electric_limits(e, ph_s, voc, soc, v, a_cmd, vr, cosa, sina, dt, eta_v,
                                         fcap, crv, pgen)  # fmt: skip
        elif e_on:
            voc, j_ocv = ocv(ocv_soc, ocv_v, nocv, soc, j_ocv)
        v1, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta, stalled = step_at(
            ph_s, eta_v, fcap, v, a_cmd, vr, True, coast, cosa, sina, dt, crv
        )
        crossing = ig + 1 < ng and s + ds > knots[ig + 1]
        dh = 0.0
        if crossing:
            # the step crosses a grade change: hold the effective gravity force Mtot·g·Δh/ds
            v1, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta, stalled, dh = graded(
                ph_s, eta_v, fcap, v, a_cmd, coast, cosa, dt, False, s, knots, gsin, ig, 0.0, False,
                crv, True)  # fmt: skip
        if stalled:  # (an empty battery gives no traction: that is the cause then)
            status = STATUS_BATTERY_EMPTY if e_on and soc <= 1e-6 else STATUS_STALLED
            stallpos = s
            done = True
            break
        # a step's phase is the seed's (§2.3.3), by the forces it held: the brakes acting while
        # the vehicle slows is braking, whatever the command (the jerk-limited release of the
        # brakes before a higher limit or a cruise); brakes holding the speed on a downhill
        # (or easing it up) is the maintaining (cruise) phase with FT = FR + Fgrav < 0; a
        # braking command whose step still has traction and no brake (the jerk-limited end of
        # the traction) is accelerating or, not speeding up, maintaining, as in the cycle
        # follower
        if fb + feb > 0.0:
            if phase == PH_ACCEL or phase == PH_CRUISE:
                phase = PH_BRAKE if v1 < v else PH_CRUISE
        elif phase == PH_BRAKE and ft > 0.0:
            phase = PH_ACCEL if v1 > v else PH_CRUISE
        if phase == PH_CRUISE and ft == 0.0 and fb + feb == 0.0 and v1 < v:
            phase = PH_COAST
        a = (v1 - v) * inv_dt if dtu == dt else quotient(v1 - v, dtu)
        if p_rise > 0.0:  # FT·v̄/ηT, the output power the next step rises from
            p_out = quotient(ft * ds, dtu * eta) if dtu > 0.0 else 0.0
        # a recorded steady cruise: the state (v, a, no latch, not coasting) is exactly the one
        # this step started from, so the next steps repeat this one until a rule that depends
        # on the position can act (see below); no battery or hybrid state changes with them
        again = (REPEAT_CRUISE and record and phase == PH_CRUISE and best_kind == 0
                 and latch_in == 0 and latch == 0 and not coasting_in and not crossing
                 and v1 == v and a == a_prev and ds > 0.0 and e_on == 0
                 and hy_mode == 0)  # fmt: skip
        if (
            not record
            and phase == PH_CRUISE
            and best_kind == 0
            and hy_mode == 0
            and abs(a_prev) < 1e-9
            and abs(v1 - vlim) <= 1e-9 * vlim
            and ds > 0.0
        ):
            nrep = cruise_repeats(c, grades, limits, ig, il, s, s_stop, v1, ds, dt)
            nrep = min(nrep, max(1, int((max_time - t) / dt)))  # (no jump past max_time)
            if nrep > 1:
                ds *= nrep
                dtu *= nrep
                a = 0.0
        regen0 = ledger["regen"]
        pbat = pfuel = weng = 0.0  # (book_powertrain's for the constant efficiency chain)
        if powertrain:
            fb, feb, soc, pbat, pfuel, weng = book_powertrain(
                e, g, hy, ledger, voc, soc, fc_x, fc_eff, fc_gear, ds, dtu, ft, fb, feb, eta,
                v <= 0.0 and v1 <= 0.0, v, v1)  # fmt: skip
        book(c, ledger, acc, phase, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta)
        prec = (ledger["regen"] - regen0) / dtu if record else 0.0  # regenerated power, W
        if soc < SOC_FLOOR and status == STATUS_OK:  # drawn below empty
            status = STATUS_BATTERY_EMPTY
        t += dtu
        s += ds
        h += dh if crossing else ds * sina
        if record:
            write_row(traj, k, t, s, v1, a, (a - a_prev) / dtu, phase, ft, fb, feb, froll, fair,
                      fgrav, grade, vlim, eta, 1.0, vlim, soc, pbat, pfuel, weng, prec)  # fmt: skip
        v = v1
        a_prev = a
        if v1 > vmax:
            vmax = v1
        peak_tr, peak_bat = max(peak_tr, ft * ds / dtu), max(peak_bat, pbat)  # FT·v̄, W
        k += 1
        # ---- arrival at the stop
        if latch == 1 and v1 <= 0.0:
            err = s - s_stop
            if abs(err) > stoperr:
                stoperr = abs(err)
            if err > 0.5:
                status = STATUS_OVERRUN
            latch = 0
            if stops[istop]["dwell"] > 0.0:
                # a_prev is kept so that the first dwell row records the stopping jerk
                dwell = stops[istop]["dwell"]
            else:
                a_prev = 0.0
                istop += 1
                if istop >= nstop:
                    done = True
        if t > max_time:
            status = STATUS_TIMEOUT
            done = True
        while again and not done and k < max_steps:
            # the step from s is this one again unless a braking target (the stop, the next
            # limit) is within reach (the braking target's first test), the coasting point is
            # passed or the step would reach the next grade segment: then the full step runs
            if (
                s_stop - s <= reach
                or (il + 1 < nl and limits[il + 1]["pos"] - s <= reach)
                or (c.coast_dist > 0.0 and s_stop - s <= c.coast_dist)
                or (ig + 1 < ng and s + ds > knots[ig + 1])
            ):
                break
            if g_on:  # without battery and hybrid, book_powertrain books the engine's fuel
                book_engine(g, ledger, fc_x, fc_eff, fc_gear, ds, dtu, ft, eta, False, v1, v1)
            book(c, ledger, acc, phase, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta)
            t += dtu
            s += ds
            h += ds * sina
            write_row(traj, k, t, s, v1, a, (a - a_prev) / dtu, phase, ft, fb, feb, froll, fair,
                      fgrav, grade, vlim, eta, 1.0, vlim, soc, pbat, pfuel, weng, prec)  # fmt: skip
            k += 1
            if t > max_time:
                status = STATUS_TIMEOUT
                done = True
    run["t"] = t
    run["s"] = s
    run["v"] = v
    run["a"] = a_prev
    run["stop"] = istop
    run["dwell"] = dwell
    run["grade_index"] = ig
    run["limit_index"] = il
    run["latch"] = latch
    run["latch_pos"] = lpos
    run["done"] = done
    run["status"] = status
    run["vmax"] = vmax
    run["stop_error"] = stoperr
    run["overspeed"] = over
    run["stall_pos"] = stallpos
    run["coasting"] = coasting
    run["h"] = h
    run["soc"], run["peak_traction"], run["peak_battery"] = soc, peak_tr, peak_bat
    run["p_out"] = p_out
    return k


def has_powertrain(vehs: np.ndarray) -> bool:
    """True when a VEHICLE record (or any row of packed ones) has a battery model, an engine
    or a hybrid; False for the constant efficiency chain only (the buses and trains of the
    presets): the vehicles the ``*_chain`` entry points run. (One trip reads the fields of
    its record: 2 µs, where ``np.any`` over the field views took 13 µs.)"""
    if vehs.shape[0] == 1:
        veh = vehs[0]
        return bool(veh["ev_on"] or veh["fc_on"] or veh["hy_mode"])
    return bool(vehs["ev_on"].any() or vehs["fc_on"].any() or vehs["hy_mode"].any())


# The entry points from Python (one trip, a continued chunk, a parallel batch) have the same
# shape in both trip kernels on purpose: numba compiles an entry point for its own argument
# list (the route's line records, the cycle's samples), so each kernel keeps its own. Each
# comes twice, the general one and the ``*_chain`` one for vehicles without a powertrain model
# (:func:`has_powertrain`, chosen in Python): each passes ``powertrain`` to route_run as a
# constant, so LLVM compiles a loop of its own for the chain, without the battery's, engine's
# and hybrids' code and the registers it held (demo trip kernel ~6-10 % faster, 10,000 demo
# variants ~15-19 %, same run), and each entry compiles on its first call only (one loop,
# not both, for the first `tractive demo`).
@njit(cache=True, inline="always")
def _start(vehs, stages, grades, limits, runs, traj, v0):
    """Starts the fresh RUN record of the first vehicle at speed v0 (m/s) and writes the
    initial TRAJ row 0 (:func:`~tractive.drive._kernel_common.start_trip`)."""
    veh = vehs[0]
    stage0 = stages[0, 0]
    vlim = min(veh["vl"], limits[0]["v"])
    start_trip(veh, runs[0], traj, v0, grades[0]["grade"], grades[0]["cos"], vlim, vlim,
               stage0["v"] if veh["nstage"] == 0 else stage0["eta"])  # fmt: skip


@njit(cache=True)
def route_trip(vehs, stages, curves, motors, drvs, grades, limits, stops, dt, v0, runs, ledgers,
               accs, traj, max_steps):  # fmt: skip
    """The first chunk of one recorded trip from Python with the first vehicle of the packed
    arrays: starts the run (:func:`_start`), then runs :func:`route_run` into the rows after
    row 0 (:func:`route_chunk` continues); returns the steps taken."""
    _start(vehs, stages, grades, limits, runs, traj, v0)
    return route_run(vehs[0], stages[0], curves[0], motors, drvs[0], grades, limits, stops, dt,
                     runs[0], ledgers[0], accs[0], traj[1:], True, max_steps, True)  # fmt: skip


@njit(cache=True)
def route_trip_chain(vehs, stages, curves, motors, drvs, grades, limits, stops, dt, v0, runs,
                     ledgers, accs, traj, max_steps):  # fmt: skip
    """:func:`route_trip` for a vehicle without a powertrain model (:func:`has_powertrain`)."""
    _start(vehs, stages, grades, limits, runs, traj, v0)
    return route_run(vehs[0], stages[0], curves[0], motors, drvs[0], grades, limits, stops, dt,
                     runs[0], ledgers[0], accs[0], traj[1:], True, max_steps, False)  # fmt: skip


@njit(cache=True)
def route_chunk(vehs, stages, curves, motors, drvs, grades, limits, stops, dt, runs, ledgers,
                accs, traj, max_steps):  # fmt: skip
    """:func:`route_run` with records for the first vehicle of the packed arrays (one trip
    from Python); returns the steps taken."""
    return route_run(vehs[0], stages[0], curves[0], motors, drvs[0], grades, limits, stops, dt,
                     runs[0], ledgers[0], accs[0], traj, True, max_steps, True)  # fmt: skip


@njit(cache=True)
def route_chunk_chain(vehs, stages, curves, motors, drvs, grades, limits, stops, dt, runs,
                      ledgers, accs, traj, max_steps):  # fmt: skip
    """:func:`route_chunk` for a vehicle without a powertrain model (:func:`has_powertrain`)."""
    return route_run(vehs[0], stages[0], curves[0], motors, drvs[0], grades, limits, stops, dt,
                     runs[0], ledgers[0], accs[0], traj, True, max_steps, False)  # fmt: skip


@njit(cache=True, parallel=True)
def route_many(vehs, stages, curves, motors, drvs, grades, limits, stops, dt, runs, ledgers, accs,
               traj, max_steps):  # fmt: skip
    """:func:`route_run` for N independent vehicles (rows of the packed arrays, one DRIVER
    record for all), in parallel, no records (``traj``: one TRAJ row, never written);
    advances runs, ledgers and accs."""
    for i in prange(vehs.shape[0]):
        route_run(vehs[i], stages[i], curves[i], motors, drvs[0], grades, limits, stops, dt,
                  runs[i], ledgers[i], accs[i], traj, False, max_steps, True)  # fmt: skip


@njit(cache=True, parallel=True)
def route_many_chain(vehs, stages, curves, motors, drvs, grades, limits, stops, dt, runs, ledgers,
                     accs, traj, max_steps):  # fmt: skip
    """:func:`route_many` for vehicles without a powertrain model (:func:`has_powertrain`)."""
    for i in prange(vehs.shape[0]):
        route_run(vehs[i], stages[i], curves[i], motors, drvs[0], grades, limits, stops, dt,
                  runs[i], ledgers[i], accs[i], traj, False, max_steps, False)  # fmt: skip


TRIP_ENTRIES = {True: route_trip, False: route_trip_chain}
"""The one-trip entry point by :func:`has_powertrain` (as the cycle follower's by its kind)."""
CHUNK_ENTRIES = {True: route_chunk, False: route_chunk_chain}
"""The continuing entry point by :func:`has_powertrain`."""
MANY_ENTRIES = {True: route_many, False: route_many_chain}
"""The batch entry point by :func:`has_powertrain`."""
