"""The cycle follower kernel: one vehicle following a prescribed speed trace v(t).

:func:`cycle_run` follows SAMPLE records (time s, speed m/s, grade) with one vehicle (VEHICLE,
STAGE, CURVE, the fleet's MOTOR maps and DRIVER records), advancing a RUN record and booking
into LEDGER and PHASE records, optionally recording TRAJ rows (:mod:`tractive.physics.records`).
:func:`cycle_trip` runs one recorded trip for Python (its start included), :func:`cycle_chunk`
continues a run; :func:`cycle_many` runs many in parallel; one trip and the batch have twins
for the series and the parallel hybrid (:func:`kernel_kind`).
"""

from __future__ import annotations

import numpy as np

from tractive.physics.records import (
    PH_ACCEL,
    PH_BRAKE,
    PH_COAST,
    PH_CRUISE,
    PH_DWELL,
    SOC_FLOOR,
    STATUS_BATTERY_EMPTY,
    STATUS_TRACE_MISSED,
    TRACE_TOL,
)

if __name__.endswith("_reference"):
    from tractive.reference import load_common, load_hybrid

    _C = load_common()
    _H = load_hybrid()
else:
    from tractive.drive import _kernel_common as _C
    from tractive.drive import _kernel_hybrid as _H

# The helpers this kernel calls, bound to module names (numba resolves globals at compile time),
# from the compiled or, for the uncompiled test reference, the uncompiled helpers. Both kernels
# bind the same names on purpose: this is the one switch, not a second implementation.
njit = _C.njit
prange = _C.prange
book = _C.book
write_row = _C.write_row
step_at = _C.step_at
graded = _C.graded
phys_of = _C.phys_of
driver_of = _C.driver_of
tables_of = _C.tables_of
traction_limits = _C.traction_limits
electric_of = _C.electric_of
electric_limits = _C.electric_limits
power_rise_cap = _C.power_rise_cap
moving_start_power = _C.moving_start_power
book_powertrain = _H.book_powertrain
book_series = _H.book_series
book_parallel = _H.book_parallel
hybrid_of = _H.hybrid_of
generator_power = _H.generator_power
ocv = _C.ocv
combustion_of = _C.combustion_of
start_trip = _C.start_trip
G = _C.G

KIND_GENERAL = 0
"""cycle_run's loop for any vehicle."""
KIND_SERIES = 1
"""cycle_run's loop for series hybrids only (VEHICLE ``hy_mode`` 1)."""
KIND_PARALLEL = 2
"""cycle_run's loop for parallel hybrids only (``hy_mode`` 2)."""


@njit(cache=True, inline="always")
def _phase_of(v, v1, ft, fb, feb):
    """The phase code of a cycle step from speed v to v1 (m/s) with the forces it held (N)."""
    if v <= 0.0 and v1 <= 0.0:
        return PH_DWELL
    if fb + feb > 0.0:
        return PH_BRAKE
    if ft <= 0.0:
        return PH_COAST
    if v1 > v + 1e-9:
        return PH_ACCEL
    return PH_CRUISE


# fastmath "arcp" and "contract" (and no other flag): a division may be done as a multiplication
# by the reciprocal (the divisions by the step's length and by a constant of the vehicle share
# one reciprocal) and a*b + c as one fused multiply-add; each changes a result by a rounding
# (ulps, far inside the 1e-9 of the golden and reference tests), none changes NaN, inf or
# signed-zero semantics. Divisions are most of a step's latency: UDDS 5-13 % faster (car
# 80 -> 70 µs, series hybrid 155 -> 140 µs, kernel alone, same run). error_model "numpy": a
# float division is not preceded by a test of its divisor for zero (numba's default raises
# ZeroDivisionError); every division of the kernels is guarded or has a validated divisor, so
# none takes that path (hybrids 3-5 % faster on UDDS, same run). The route driver's kernel
# takes the same flags.
@njit(cache=True, fastmath={"arcp", "contract"}, error_model="numpy")
def cycle_run(veh, stages, curve, motors, drv, samples, dt, run, ledger, acc, traj, record,
              max_steps, kind=KIND_GENERAL):  # fmt: skip
    """Follow a prescribed speed trace v(t) (drive-cycle mode) for up to ``max_steps`` steps.

    At each step the demanded acceleration is the one that reaches the trace speed at the end of
    the step (trace linearly interpolated; grade of the sample at the step's start); traction
    and brake limits apply. A step that misses the trace speed by more than ``TRACE_TOL``
    (2 mi/h, the EPA tolerance) is flagged (TRAJ ``feas`` = 0), counted in RUN ``missed`` and
    sets the status ``STATUS_TRACE_MISSED``; RUN ``deficit`` keeps the largest trace speed −
    vehicle speed. The vehicle goes on from the speed it reached. Returns the steps taken.
    ``kind`` (a constant of the entry point, :func:`kernel_kind`): ``KIND_SERIES`` and
    ``KIND_PARALLEL`` compile the loop of that hybrid alone, ``KIND_GENERAL`` any vehicle.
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
    pgen = generator_power(hy, g)
    e_on = e.on if kind == KIND_GENERAL else 1  # (a hybrid has its battery and motor)
    stage_v, stage_eta, nstage, curve_v, curve_f, ncurve = tables_of(veh, stages, curve)
    n = samples.shape[0]
    st = samples["t"]
    sv = samples["v"]
    ssin = samples["sin"]
    t_end = st[n - 1]
    graded_trace = False
    for i in range(1, n):
        if samples[i]["grade"] != samples[0]["grade"]:
            graded_trace = True
            break
    t = run["t"]
    v = run["v"]
    s = run["s"]
    a_prev = run["a"]
    ig = run["sample"]
    h_gain = run["h"]
    vmax = run["vmax"]
    missed = run["missed"]
    deficit = run["deficit"]
    status = run["status"]
    done = run["done"]
    soc, peak_tr, peak_bat = run["soc"], run["peak_traction"], run["peak_battery"]
    p_rise, p_floor, p_out = veh["p_rise"], veh["p_floor"], run["p_out"]  # power rise limit
    j_ocv = 0  # the OCV table's cell of the last step (the start of the next search)
    grade = samples[ig]["grade"]
    cosa = samples[ig]["cos"]
    sina = grade * cosa
    fg = ph.mtot * G  # Mtot·g, as step_at takes it
    eta_rest = traction_limits(stage_v, stage_eta, nstage, ph.fmax, curve_v, curve_f, ncurve,
                               0.0)[0]  # fmt: skip
    if p_rise > 0.0 and t == 0.0 and v > 0.0:  # a run that starts moving: as if cruising
        p_out = moving_start_power(ph, traction_limits(stage_v, stage_eta, nstage, ph.fmax,
                                   curve_v, curve_f, ncurve, v)[0], v, cosa, sina, 0.0)  # fmt: skip
    k = 0
    while k < max_steps and not done:
        t1 = min(t + dt, t_end)
        h = t1 - t
        if h <= 1e-12:
            done = True
            break
        # trace speed at t1 and grade at t (step function of the sample before)
        i = ig
        while i + 1 < n and st[i + 1] <= t1:
            i += 1
        if i + 1 < n:
            w = (t1 - st[i]) / (st[i + 1] - st[i])
            vt = sv[i] + w * (sv[i + 1] - sv[i])
        else:
            vt = sv[n - 1]
        moved = False
        while ig + 1 < n and st[ig + 1] <= t:
            ig += 1
            moved = True
        if moved:
            grade = samples[ig]["grade"]
            cosa = samples[ig]["cos"]
            sina = grade * cosa
        r_h = 1.0 / h  # every division by the step's length a multiplication (_kernel_common)
        a_cmd = (vt - v) * r_h
        vr = v if ph.euler else 0.5 * (v + vt)  # resistance_speed(ph, v, a_cmd, h), no division
        voc = 0.0
        if e_on:
            voc, j_ocv = ocv(ocv_soc, ocv_v, nocv, soc, j_ocv)
        crossing = graded_trace and ig + 1 < n and st[ig + 1] < t1
        dh = 0.0
        if v <= 0.0 and vt <= 0.0 and not crossing:
            # at rest with the trace at rest (a sixth of UDDS): step_at's result for it (_stand
            # at v0 = 0: Fgrav only, ηT at rest), without the traction and electric limits it
            # would not use (the same values to the bit; UDDS kernel alone, same runs: 4-9 % fewer
            # µs for series-hybrid-car, 0-4 % for the others; valgrind: 4-5 % fewer instructions)
            v1, ds, ft, fb, feb, froll, fair, fgrav, eta = (
                0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, fg * sina, eta_rest)  # fmt: skip
        else:
            eta0, fcap = traction_limits(
                stage_v, stage_eta, nstage, ph.fmax, curve_v, curve_f, ncurve, v
            )
            ph_s = ph
            if p_rise > 0.0:
                ph_s = power_rise_cap(ph, p_rise, p_floor, p_out, a_cmd, vr, cosa, sina, h, 0.0)
            if e_on:
                ph_s, fcap = electric_limits(e, ph_s, voc, soc, v, a_cmd, vr, cosa, sina, h,
                                             eta0, fcap, 0.0, pgen)  # fmt: skip
            v1, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta, _stalled = step_at(
                ph_s, eta0, fcap, v, a_cmd, vr, True, False, cosa, sina, h, 0.0
            )
            if crossing:
                # the step crosses a sample with another grade: effective gravity Mtot·g·Δh/ds
                v1, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta, _stalled, dh = graded(
                    ph_s, eta0, fcap, v, a_cmd, False, cosa, h, True, t, st, ssin, ig, 0.0, False,
                    0.0, True)  # fmt: skip
        # a step of the trace lasts h: stopped inside it (step's dtu < h), the vehicle stays at
        # rest for the rest of it; h itself, not max(dtu, h), so that every division by the
        # step's length in the bookings shares one reciprocal (a step's own dtu is at most h,
        # to a rounding)
        dtu = h
        feas = 1.0 if abs(v1 - vt) <= TRACE_TOL else 0.0
        if feas < 0.5:
            missed += 1
            if status != STATUS_BATTERY_EMPTY:  # the cause, when the battery ran empty
                status = STATUS_TRACE_MISSED
        if vt - v1 > deficit:
            deficit = vt - v1
        phase = _phase_of(v, v1, ft, fb, feb)
        regen0 = ledger["regen"]
        if kind == KIND_SERIES:  # book_powertrain's branch of the hybrid, alone in its loop
            weng = 0.0
            fb, feb, soc, pbat, pfuel = book_series(e, g, hy, ledger, fc_x, fc_eff, voc, soc,
                                                    ds, dtu, ft, fb, feb, eta,
                                                    phase == PH_DWELL)  # fmt: skip
        elif kind == KIND_PARALLEL:
            weng = 0.0
            fb, feb, soc, pbat, pfuel = book_parallel(e, g, hy, ledger, fc_x, fc_eff, voc, soc,
                                                      ds, dtu, ft, fb, feb, eta,
                                                      phase == PH_DWELL)  # fmt: skip
        else:
            fb, feb, soc, pbat, pfuel, weng = book_powertrain(
                e, g, hy, ledger, voc, soc, fc_x, fc_eff, fc_gear, ds, dtu, ft, fb, feb, eta,
                phase == PH_DWELL, v, v1)  # fmt: skip
        book(c, ledger, acc, phase, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta)
        if p_rise > 0.0:
            p_out = ft * ds * r_h / eta  # FT·v̄/ηT, the output power the next step rises from
        if soc < SOC_FLOOR:  # drawn below empty (the auxiliaries, from an empty battery)
            status = STATUS_BATTERY_EMPTY
        a = (v1 - v) * r_h
        s = s + ds
        h_gain += dh if crossing else ds * sina
        if v1 > vmax:
            vmax = v1
        peak_tr, peak_bat = max(peak_tr, ft * ds * r_h), max(peak_bat, pbat)  # FT·v̄, W
        if record:
            write_row(traj, k, t1, s, v1, a, (a - a_prev) * r_h, phase, ft, fb, feb, froll, fair,
                      fgrav, grade, c.vl, eta, feas, vt, soc, pbat, pfuel, weng,
                      (ledger["regen"] - regen0) * r_h)  # fmt: skip
        t = t1
        v = v1
        a_prev = a
        k += 1
        if t1 >= t_end - 1e-12:
            done = True
    run["t"] = t
    run["s"] = s
    run["v"] = v
    run["a"] = a_prev
    run["sample"] = ig
    run["h"] = h_gain
    run["vmax"] = vmax
    run["missed"] = missed
    run["deficit"] = deficit
    run["status"] = status
    run["done"] = done
    run["soc"], run["peak_traction"], run["peak_battery"] = soc, peak_tr, peak_bat
    run["p_out"] = p_out
    return k


def kernel_kind(vehs: np.ndarray) -> int:
    """The loop a VEHICLE record (or all rows of packed ones) runs in: ``KIND_SERIES`` or
    ``KIND_PARALLEL`` when every row is that hybrid, else ``KIND_GENERAL``. (One trip reads
    the fields of its record: a few µs less than ``np.all`` over the field views.)"""
    if vehs.shape[0] == 1:
        mode = int(vehs[0]["hy_mode"]) if vehs[0]["ev_on"] else 0
    else:
        modes = vehs["hy_mode"]
        mode = int(modes[0]) if (modes == modes[0]).all() and vehs["ev_on"].all() else 0
    return KIND_SERIES if mode == 1 else KIND_PARALLEL if mode == 2 else KIND_GENERAL


# The entry points from Python (one trip, a continued chunk, a parallel batch) have the same
# shape in both trip kernels on purpose: numba compiles an entry point for its own argument
# list (the route's line records, the cycle's samples), so each kernel keeps its own. One trip
# and the batch come once per kind (kernel_kind, chosen in Python): each passes its kind to
# cycle_run as a constant, so LLVM compiles the loop of a series or a parallel hybrid without
# the other powertrains' code and the registers it held (series-hybrid-car UDDS kernel alone
# about 8 % faster, same run), and each compiles on its first call only.
@njit(cache=True, inline="always")
def _trip(vehs, stages, curves, motors, drvs, samples, dt, runs, ledgers, accs, traj, max_steps,
          kind):  # fmt: skip
    s0 = samples[0]
    v0 = s0["v"]
    start_trip(vehs[0], runs[0], traj, v0, s0["grade"], s0["cos"], vehs[0]["vl"], v0,
               stages[0, 0]["eta"])  # fmt: skip
    return cycle_run(vehs[0], stages[0], curves[0], motors, drvs[0], samples, dt, runs[0],
                     ledgers[0], accs[0], traj[1:], True, max_steps, kind)  # fmt: skip


@njit(cache=True)
def cycle_trip(vehs, stages, curves, motors, drvs, samples, dt, runs, ledgers, accs, traj,
               max_steps):  # fmt: skip
    """One recorded trip from Python with the first vehicle of the packed arrays: starts the
    fresh RUN record at the trace's first speed and writes the initial TRAJ row 0
    (:func:`~tractive.drive._kernel_common.start_trip`), then runs :func:`cycle_run` into the
    rows after it; returns the steps taken."""
    return _trip(vehs, stages, curves, motors, drvs, samples, dt, runs, ledgers, accs, traj,
                 max_steps, KIND_GENERAL)  # fmt: skip


@njit(cache=True)
def cycle_trip_series(vehs, stages, curves, motors, drvs, samples, dt, runs, ledgers, accs, traj,
                      max_steps):  # fmt: skip
    """:func:`cycle_trip` of a series hybrid (``KIND_SERIES``)."""
    return _trip(vehs, stages, curves, motors, drvs, samples, dt, runs, ledgers, accs, traj,
                 max_steps, KIND_SERIES)  # fmt: skip


@njit(cache=True)
def cycle_trip_parallel(vehs, stages, curves, motors, drvs, samples, dt, runs, ledgers, accs,
                        traj, max_steps):  # fmt: skip
    """:func:`cycle_trip` of a parallel hybrid (``KIND_PARALLEL``)."""
    return _trip(vehs, stages, curves, motors, drvs, samples, dt, runs, ledgers, accs, traj,
                 max_steps, KIND_PARALLEL)  # fmt: skip


@njit(cache=True)
def cycle_chunk(vehs, stages, curves, motors, drvs, samples, dt, runs, ledgers, accs, traj,
                max_steps):  # fmt: skip
    """:func:`cycle_run` with records for the first vehicle of the packed arrays; returns the
    steps taken."""
    return cycle_run(vehs[0], stages[0], curves[0], motors, drvs[0], samples, dt, runs[0],
                     ledgers[0], accs[0], traj, True, max_steps, KIND_GENERAL)  # fmt: skip


@njit(cache=True, parallel=True)
def cycle_many(vehs, stages, curves, motors, drvs, samples, dt, runs, ledgers, accs, traj,
               max_steps):  # fmt: skip
    """:func:`cycle_run` for N independent vehicles (rows of the packed arrays), in parallel,
    no records (``traj``: one TRAJ row, never written)."""
    for i in prange(vehs.shape[0]):
        cycle_run(vehs[i], stages[i], curves[i], motors, drvs[0], samples, dt, runs[i],
                  ledgers[i], accs[i], traj, False, max_steps, KIND_GENERAL)  # fmt: skip


@njit(cache=True, parallel=True)
def cycle_many_series(vehs, stages, curves, motors, drvs, samples, dt, runs, ledgers, accs, traj,
                      max_steps):  # fmt: skip
    """:func:`cycle_many` of series hybrids (``KIND_SERIES``)."""
    for i in prange(vehs.shape[0]):
        cycle_run(vehs[i], stages[i], curves[i], motors, drvs[0], samples, dt, runs[i],
                  ledgers[i], accs[i], traj, False, max_steps, KIND_SERIES)  # fmt: skip


@njit(cache=True, parallel=True)
def cycle_many_parallel(vehs, stages, curves, motors, drvs, samples, dt, runs, ledgers, accs,
                        traj, max_steps):  # fmt: skip
    """:func:`cycle_many` of parallel hybrids (``KIND_PARALLEL``)."""
    for i in prange(vehs.shape[0]):
        cycle_run(vehs[i], stages[i], curves[i], motors, drvs[0], samples, dt, runs[i],
                  ledgers[i], accs[i], traj, False, max_steps, KIND_PARALLEL)  # fmt: skip


TRIP_ENTRIES = {KIND_GENERAL: cycle_trip, KIND_SERIES: cycle_trip_series,
                KIND_PARALLEL: cycle_trip_parallel}  # fmt: skip
"""The one-trip entry point of each :func:`kernel_kind`."""
MANY_ENTRIES = {KIND_GENERAL: cycle_many, KIND_SERIES: cycle_many_series,
                KIND_PARALLEL: cycle_many_parallel}  # fmt: skip
"""The batch entry point of each :func:`kernel_kind`."""
