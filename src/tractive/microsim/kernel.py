"""Microsimulation kernel: many vehicles on one lane, coupled through their leaders (seed §2.3.2,
§2.5.2). Every vehicle obeys the physics step of :mod:`tractive.physics.step` (power-limited
traction, resistances, grade, equivalent mass, exact energy ledger); a control law per vehicle
class (:mod:`tractive.microsim.laws`) decides the demanded acceleration:

* ``LAW_DRIVER`` (car driver, law 1) and ``LAW_CBTC`` (automated / moving block, law 4): keep the
  minimum safe distance of Eq. 2.6 to the leader (reaction time TE, own emergency deceleration
  aE, assumed failure deceleration aF of the leader; aF = inf is the brick wall) and, when
  enabled, the comfort distance of Eq. 2.7; otherwise reach the line speed; stop at red lights
  when a comfortable stop is possible.
* ``LAW_TIMETABLE`` (bus, tram, law 2): the driver law plus stops: brake exactly onto each stop,
  dwell, and do not leave before the scheduled departure.
* ``LAW_FIXED_BLOCK`` (trains, law 3, Fig. 2.20): blocks of length LB and n aspects; the signal
  at the entrance of block b shows stop when b is occupied, a restrictive aspect when one of
  the next n − 2 blocks is (stop before the signal of the first occupied one), clear
  otherwise. A driver reads the next signal when it comes into sight, LE before it, and
  reacts to the aspect shown at that moment: a restrictive aspect (or stop) sets the stop
  point and a braking curve from the present speed (the train brakes from there on); the
  driver then keeps watching that signal and follows it only when it improves. So a train
  runs unimpeded exactly when its signal is clear at sighting: at a spacing of at least
  LE + LT + (n − 1)·LB (seed §2.5.5). When the service brake no longer suffices to stop
  before the stop point the driver brakes as hard as needed (up to aE), automatic train
  protection at aE.

Update scheme: synchronous. All vehicles decide from the state at the start of the step (in
parallel), then all move. The safe-distance law therefore assumes the leader may brake at aF
during the step and uses TE − dt (one step of delay is already in the update), which keeps the
steady gap at dS(v, v) exactly and the gap invariant ``gap >= dS`` at every step (no collision
while leaders brake at up to aF).

Vehicles are stored in entry order: on a single lane without overtaking the leader of vehicle i
is i − 1, the active vehicles are the contiguous range [first, last), and on a ring the leader
of the first is the last one lap ahead.
"""

from __future__ import annotations

import numpy as np

from tractive._jit import jit_for

if __name__.endswith("_reference"):  # the uncompiled source (tractive.reference.load_micro)
    import sys

    _step = sys.modules["tractive.physics.step_reference"]  # the uncompiled step, loaded first
    _laws = sys.modules["tractive.microsim.laws_reference"]
    _bookkeeping = sys.modules["tractive.microsim.bookkeeping_reference"]
else:
    from tractive.microsim import bookkeeping as _bookkeeping
    from tractive.microsim import laws as _laws
    from tractive.physics import step as _step

from tractive.microsim.layout import X_V, X_X, StepInfo

njit, prange = jit_for(__name__)

# The kernels call their helpers by plain global names, bound here from the modules imported
# above (compiled, or the uncompiled sources of the test reference): deliberately one line a
# name, not a loop over globals(), so that readers, ruff and mypy see where each comes from.
start_step = _step.start_step
graded = _step.graded
phys_of = _step.phys_of
traction_limits = _step.traction_limits
FAST = _laws.FAST
_lookup = _laws._lookup
_follow = _laws._follow
_command = _laws._command
_control = _laws._control
_red_light = _laws._red_light
_wrap = _laws._wrap
_begin = _bookkeeping._begin
_finish = _bookkeeping._finish
_copy = _bookkeeping._copy
_red_positions = _bookkeeping._red_positions
_near_red = _bookkeeping._near_red


@njit(cache=True, inline="always", fastmath=FAST, error_model="numpy")
def _book(ledger, i, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta):
    """Add one step's works (forces in N over ds m) to vehicle i's MLEDGER record (seed §2.4.3:
    W = Σ F·ds). Regenerated energy (ηrec × electric braking) and auxiliary energy (Paux ×
    time on the line) are derived at the end."""
    wt = ft * ds
    r = ledger[i]
    r["traction"] += wt
    r["motor"] += wt / eta
    r["roll"] += froll * ds
    r["air"] += fair * ds
    r["brake"] += fb * ds
    r["ebrake"] += feb * ds
    r["grav"] += fgrav * ds


@njit(cache=True, inline="always", fastmath=FAST, error_model="numpy")
def _leader(i, first, last, ring, X, min_gap, cls, laws, length):
    """The leader j of vehicle i (−1 for none; the last vehicle for the first one on a ring)
    and the gap to it, m; records the smallest gap seen in ``min_gap`` (a negative one is a
    collision). Returns (j, gap)."""
    j = i - 1
    wrap = False
    if j < first:
        if ring and last - first > 1:
            j = last - 1
            wrap = True
        else:
            return -1, np.inf
    gap = X[X_X, j] + (length if wrap else 0.0) - laws[cls[j]]["length"] - X[X_X, i]
    if gap < min_gap[i]:
        min_gap[i] = gap
    return j, gap


@njit(cache=True, inline="always", fastmath=FAST, error_model="numpy")
def _dwell(i, c, t, x, dt, vstate, stops, timetable):
    """Vehicle i (class c) standing at its next stop at x m: start the dwell when it has just
    arrived (its stop error, m), count it down, and leave when it is over and the scheduled
    departure (timetable offset after its base time) has come (only its own VSTATE record is
    written)."""
    me = vstate[i]
    js = me["next_stop"]
    if me["dwell"] <= 0.0:
        err = abs(stops[js]["pos"] - x)
        if err > me["stop_error"]:
            me["stop_error"] = err
        dwell = stops[js]["dwell"]
        me["dwell"] = dwell if dwell > 0.0 else 1e-9
    else:
        left = me["dwell"] - dt
        if left <= 1e-9 and t + dt >= me["sched"] + timetable[c, js] - 1e-9:
            me["dwell"] = 0.0
            me["next_stop"] = js + 1
        else:
            me["dwell"] = max(left, 1e-9)


@njit(cache=True, inline="always", fastmath=FAST, error_model="numpy")
def _update_one(
    i, first, last, X, XN, vstate, min_gap, cls, vehicles, laws, drivers, sv, se, ns_c, cv, cf,
    nc_c, info, grade_pos, grade_cos, grade_sin, limit_pos, limit_val, stops, timetable, red, occ,
    ledger, traces,
):  # fmt: skip
    """Decide and move vehicle i (new kinematics into XN): the step's numbers ``info``
    (:class:`~tractive.microsim.layout.StepInfo`) and plain arrays (the fields of the Fleet
    and Line records, taken once per step). (At most 30 arguments: a longer call compiles to
    a call with ``*args``, which numba cannot inline.)"""
    t, dt, length, ring = info.t, info.dt, info.length, info.ring
    j, gap = _leader(i, first, last, ring, X, min_gap, cls, laws, length)
    x = X[X_X, i]
    v = X[X_V, i]
    s_loc = _wrap(x, length) if ring else x
    c = cls[i]
    veh = vehicles[c]
    a_cmd, dwelling = _control(
        i, j, gap, X, vstate, c, veh, laws[c], info, s_loc, limit_pos, limit_val, stops, red,
        occ, traces,
    )  # fmt: skip
    if dwelling:
        XN[X_X, i] = x
        XN[X_V, i] = 0.0
        _dwell(i, c, t, x, dt, vstate, stops, timetable)
        return
    gi = 0
    if grade_pos.shape[0] > 1:
        _, gi = _lookup(grade_pos, grade_pos, s_loc)
    ph = phys_of(veh, drivers[0])
    eta0, fcap = traction_limits(sv[c], se[c], ns_c, veh["fmax"], cv[c], cf[c], nc_c, v)
    v1, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta, _stalled = start_step(
        ph, eta0, fcap, v, a_cmd, False, grade_cos[gi], grade_sin[gi], dt, 0.0
    )
    ng = grade_pos.shape[0]
    if ng > 1 and s_loc + ds > (grade_pos[gi + 1] if gi + 1 < ng else (length if ring else np.inf)):
        # the step crosses a grade change: effective gravity Mtot·g·Δh/ds (WP = Mtot·g·Δh)
        v1, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta, _stalled, _dh = graded(
            ph, eta0, fcap, v, a_cmd, False, grade_cos[gi], dt, False, s_loc, grade_pos,
            grade_sin, gi, length, ring, 0.0, False,
        )  # fmt: skip
    _book(ledger, i, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta)
    XN[X_X, i] = x + ds
    XN[X_V, i] = v1


@njit(cache=True, inline="always", fastmath=FAST, error_model="numpy")
def _update_simple(
    i, first, last, X, XN, min_gap, cls, vehicles, laws, drivers, sv, se, ns_c, cv, cf, nc_c, dt,
    length, ring, v_limit, cosa, sina, red, ordered, ledger,
):  # fmt: skip
    """:func:`_update_one` for scenarios where every class follows law 1 (driver) or 4 (CBTC)
    and the line has one speed limit ``v_limit`` and one grade (cos α, sin α): the same
    decisions and physics without the lookups and branches that cannot apply (limits ahead,
    stops, blocks, traces, grade changes). ``red``: the positions of the lights that are red in
    this step (:func:`_red_positions`), None on a line without lights or in a step where
    this vehicle is not near a red stop line (numba then drops the check before compiling).
    ``ordered`` (None: not checked): set to 0 when this step may break the order of the
    positions (see :class:`~tractive.microsim.layout.NearRed`): the vehicle moved back or
    ends beyond where its leader i − 1 started (the leader does not move back either, or it
    sets the flag itself). Called with the constants
    ``ns_c = 1, nc_c = 0`` (one transmission stage, no effort curve) the compiler drops those
    table lookups too."""
    j, gap = _leader(i, first, last, ring, X, min_gap, cls, laws, length)
    c = cls[i]
    veh = vehicles[c]
    law = laws[c]
    v = X[X_V, i]
    vt = min(veh["vl"], v_limit)
    dec = veh["dec"]
    lower = -dec
    a_cap = np.inf
    if j >= 0:
        vt, lower, a_cap = _follow(gap, v, X[X_V, j], law, dt, dec, vt, lower, a_cap)
    if red is not None and red.shape[0] > 0:  # as _control: the red light ahead that binds
        x = X[X_X, i]
        s_loc = _wrap(x, length) if ring else x
        vt, lower, a_cap = _red_light(
            red, s_loc, v, dt, dec, law["ae"], ring, length, vt, lower, a_cap
        )
    a_cmd = _command(vt, v, dt, veh["acc"], lower, a_cap, law["ae"])
    eta, fcap = traction_limits(sv[c], se[c], ns_c, veh["fmax"], cv[c], cf[c], nc_c, v)
    v1, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta, _stalled = start_step(
        phys_of(veh, drivers[0]), eta, fcap, v, a_cmd, False, cosa, sina, dt, 0.0
    )
    _book(ledger, i, ds, dtu, ft, fb, feb, froll, fair, fgrav, eta)
    x1 = X[X_X, i] + ds
    XN[X_X, i] = x1
    XN[X_V, i] = v1
    if ordered is not None and (ds < 0.0 or (j == i - 1 and x1 > X[X_X, j])):
        ordered[0] = 0


@njit(cache=True, fastmath=FAST, error_model="numpy")
def _update_near_red(first, last, X, XN, min_gap, cls, ledger, fleet, line, red, near, nr):
    """After a parallel update that ignored the red lights: the vehicles near a red stop line
    (the ``nr`` ranges of :func:`_near_red`) once more, from their saved MLEDGER records, with
    the red lights ``red`` (serial: a few vehicles a light). Their decisions read only the old
    state X, so the result is that of an update of every vehicle with the red lights.
    (Shared by the simple variants: the stage and curve table sizes of each class.)"""
    veh = fleet.vehicles
    k = line.consts[()]
    m = 0
    for r in range(nr):
        for i in range(near.ranges[r, 0], near.ranges[r, 1]):
            ledger[i] = near.saved[m]  # undo the booking of the update without the lights
            m += 1
            c = cls[i]
            _update_simple(
                i, first, last, X, XN, min_gap, cls, veh, fleet.laws, fleet.driver,
                fleet.stages["v"], fleet.stages["eta"], veh[c]["nstage"], fleet.curves["v"],
                fleet.curves["f"], veh[c]["ncurve"], k["dt"], k["length"], k["ring"],
                line.limits[0]["v"], line.grades[0]["cos"], line.grades[0]["sin"], red,
                near.ordered, ledger,
            )  # fmt: skip


# ---- the step of all vehicles, one entry point per update variant ------------------------------
# A run compiles only the variant it uses (compiling all four in one parallel function took
# ~58 s). The per-vehicle update stays inlined into the parallel loop's body (numba IR inlining):
# a serial loop over ranges of vehicles in a separate function, called from a parallel loop
# over the ranges, compiled faster but ran 2.7x slower (19 vs 52 M updates/s on one thread).
# "simple": every class follows law 1 or 4, one limit and one grade (_update_simple; lights or
# none);
# "plain": every class has one transmission stage and no effort curve (the constant table sizes
# 1 and 0 let the compiler drop the stage and curve lookups).


@njit(cache=True, parallel=True, fastmath=FAST, error_model="numpy")
def _step_simple_plain(first, last, t, X, XN, min_gap, cls, ledger, fleet, line, signals):
    """Decide and move every active vehicle (variant simple, plain), in parallel: the new
    kinematics into XN (synchronous update: every decision reads the old state X; a vehicle
    writes only its own entries). The fields of the records are taken once, outside the loop."""
    vehicles, laws, drivers = fleet.vehicles, fleet.laws, fleet.driver
    sv, se, cv, cf = fleet.stages["v"], fleet.stages["eta"], fleet.curves["v"], fleet.curves["f"]
    k = line.consts[()]
    dt, length, ring = k["dt"], k["length"], k["ring"]
    vl, ca, sa = line.limits[0]["v"], line.grades[0]["cos"], line.grades[0]["sin"]
    if signals is None:  # no lights (numba drops the other branch, and the check in the update)
        for i in prange(first, last):
            _update_simple(
                i, first, last, X, XN, min_gap, cls, vehicles, laws, drivers, sv, se, 1, cv, cf,
                0, dt, length, ring, vl, ca, sa, None, None, ledger,
            )  # fmt: skip
    else:  # lights: only the vehicles near a red stop line look at them (_near_red)
        # deliberately two loops alike: numba compiles the first without the red-light check
        red = _red_positions(line.lights)
        nr = _near_red(first, last, X, red, fleet, line, signals, ledger)
        ordered = signals.ordered
        if nr >= 0:  # the others' update is that of a line without lights
            for i in prange(first, last):
                _update_simple(
                    i, first, last, X, XN, min_gap, cls, vehicles, laws, drivers, sv, se, 1,
                    cv, cf, 0, dt, length, ring, vl, ca, sa, None, ordered, ledger,
                )  # fmt: skip
            if nr > 0:
                _update_near_red(
                    first, last, X, XN, min_gap, cls, ledger, fleet, line, red, signals, nr
                )  # fmt: skip
        else:  # every vehicle looks at the red lights
            for i in prange(first, last):
                _update_simple(
                    i, first, last, X, XN, min_gap, cls, vehicles, laws, drivers, sv, se, 1,
                    cv, cf, 0, dt, length, ring, vl, ca, sa, red, ordered, ledger,
                )  # fmt: skip


@njit(cache=True, parallel=True, fastmath=FAST, error_model="numpy")
def _step_simple(first, last, t, X, XN, min_gap, cls, ledger, fleet, line, signals):
    """:func:`_step_simple_plain` for the variant simple."""
    vehicles, laws, drivers = fleet.vehicles, fleet.laws, fleet.driver
    sv, se, cv, cf = fleet.stages["v"], fleet.stages["eta"], fleet.curves["v"], fleet.curves["f"]
    ns, nc = vehicles["nstage"], vehicles["ncurve"]
    k = line.consts[()]
    dt, length, ring = k["dt"], k["length"], k["ring"]
    vl, ca, sa = line.limits[0]["v"], line.grades[0]["cos"], line.grades[0]["sin"]
    if signals is None:  # no lights (see _step_simple_plain)
        for i in prange(first, last):
            _update_simple(
                i, first, last, X, XN, min_gap, cls, vehicles, laws, drivers, sv, se,
                ns[cls[i]], cv, cf, nc[cls[i]], dt, length, ring, vl, ca, sa, None, None,
                ledger,
            )  # fmt: skip
    else:  # lights (see _step_simple_plain)
        # deliberately two loops alike: numba compiles the first without the red-light check
        red = _red_positions(line.lights)
        nr = _near_red(first, last, X, red, fleet, line, signals, ledger)
        ordered = signals.ordered
        if nr >= 0:
            for i in prange(first, last):
                _update_simple(
                    i, first, last, X, XN, min_gap, cls, vehicles, laws, drivers, sv, se,
                    ns[cls[i]], cv, cf, nc[cls[i]], dt, length, ring, vl, ca, sa, None,
                    ordered, ledger,
                )  # fmt: skip
            if nr > 0:
                _update_near_red(
                    first, last, X, XN, min_gap, cls, ledger, fleet, line, red, signals, nr
                )  # fmt: skip
        else:
            for i in prange(first, last):
                _update_simple(
                    i, first, last, X, XN, min_gap, cls, vehicles, laws, drivers, sv, se,
                    ns[cls[i]], cv, cf, nc[cls[i]], dt, length, ring, vl, ca, sa, red,
                    ordered, ledger,
                )  # fmt: skip


@njit(cache=True, parallel=True, fastmath=FAST, error_model="numpy")
def _step_general_plain(first, last, t, X, XN, vstate, min_gap, cls, ledger, fleet, line):
    """:func:`_step_simple_plain` for the variant general, plain (:func:`_update_one`)."""
    vehicles, laws, drivers = fleet.vehicles, fleet.laws, fleet.driver
    sv, se, cv, cf = fleet.stages["v"], fleet.stages["eta"], fleet.curves["v"], fleet.curves["f"]
    timetable, traces = fleet.timetable, fleet.traces
    k = line.consts[()]
    info = StepInfo(t, k["dt"], k["length"], k["ring"], k["block"], k["aspects"])
    grade_pos, grade_cos, grade_sin = line.grades["pos"], line.grades["cos"], line.grades["sin"]
    limit_pos, limit_val = line.limits["pos"], line.limits["v"]
    stops, occ = line.stops, line.occupancy
    red = _red_positions(line.lights)
    for i in prange(first, last):
        _update_one(
            i, first, last, X, XN, vstate, min_gap, cls, vehicles, laws, drivers, sv, se, 1, cv,
            cf, 0, info, grade_pos, grade_cos, grade_sin, limit_pos, limit_val, stops,
            timetable, red, occ, ledger, traces,
        )  # fmt: skip


@njit(cache=True, parallel=True, fastmath=FAST, error_model="numpy")
def _step_general(first, last, t, X, XN, vstate, min_gap, cls, ledger, fleet, line):
    """:func:`_step_simple_plain` for the variant general (:func:`_update_one`)."""
    vehicles, laws, drivers = fleet.vehicles, fleet.laws, fleet.driver
    sv, se, cv, cf = fleet.stages["v"], fleet.stages["eta"], fleet.curves["v"], fleet.curves["f"]
    ns, nc = vehicles["nstage"], vehicles["ncurve"]
    timetable, traces = fleet.timetable, fleet.traces
    k = line.consts[()]
    info = StepInfo(t, k["dt"], k["length"], k["ring"], k["block"], k["aspects"])
    grade_pos, grade_cos, grade_sin = line.grades["pos"], line.grades["cos"], line.grades["sin"]
    limit_pos, limit_val = line.limits["pos"], line.limits["v"]
    stops, occ = line.stops, line.occupancy
    red = _red_positions(line.lights)
    for i in prange(first, last):
        _update_one(
            i, first, last, X, XN, vstate, min_gap, cls, vehicles, laws, drivers, sv, se,
            ns[cls[i]], cv, cf, nc[cls[i]], info, grade_pos, grade_cos, grade_sin, limit_pos,
            limit_val, stops, timetable, red, occ, ledger, traces,
        )  # fmt: skip


ADVANCE_DOC = """Advance the simulation by ``nsteps`` steps; the state after them is in X.

    The records are those of :mod:`tractive.microsim.layout`. ``state``: the run (0-d RUN:
    time, active range, next vehicle waiting to enter, step counter, trajectory samples
    written, vehicle updates done). Per vehicle: kinematics X and XN (the second buffer), the
    VSTATE records, the smallest gap seen (m), class ``cls``, entry time (s; None when no
    vehicle enters during the run) and MLEDGER records. ``fleet``:
    :class:`~tractive.microsim.layout.Fleet`, ``line``:
    :class:`~tractive.microsim.layout.Line`, ``det``:
    :class:`~tractive.microsim.layout.Detectors`.

    Each step: :func:`_begin` (entries, occupancy, lights), the parallel update of this
    variant, :func:`_finish` (detectors, exits, queues, trajectories); ``signals`` is None
    when the line has neither lights nor blocks (then in a streamlined variant), so that those
    parts are not compiled, else True. Detectors accumulate per
    interval: point detectors count, speed sum and occupancy time; sections total distance and
    time travelled (Edie); lights the longest queue. ``traj`` (SAMPLE records, when it has
    rows) receives (t, vehicle, x, v, a) every ``traj_every`` steps.
    """


# Deliberately specialised: one `advance_*` per update variant, identical but for the parallel
# step it calls, so that a run compiles only its own variant (a car platoon compiles in ~5 s
# instead of ~58 s for all four inside one function); a step function passed as an argument
# would not be inlined into the parallel loop. See advance_for.
@njit(cache=True)
def advance_simple_plain(
    nsteps, state, X, XN, vstate, min_gap, cls, entry_time, ledger, fleet, line, det, traj,
    traj_every, signals,
):  # fmt: skip
    cur = X
    nxt = XN
    for _ in range(nsteps):
        t, first, last = _begin(state, cur, vstate, min_gap, cls, entry_time, fleet, line, signals)
        _step_simple_plain(first, last, t, cur, nxt, min_gap, cls, ledger, fleet, line, signals)
        _finish(
            state, t, first, last, cur, nxt, vstate, cls, fleet, line, det, traj, traj_every,
            signals,
        )  # fmt: skip
        cur, nxt = nxt, cur
    if nsteps % 2 == 1:
        _copy(cur, X)


# Deliberately specialised copy of advance_simple_plain (one per variant, see above).
@njit(cache=True)
def advance_simple(
    nsteps, state, X, XN, vstate, min_gap, cls, entry_time, ledger, fleet, line, det, traj,
    traj_every, signals,
):  # fmt: skip
    cur = X
    nxt = XN
    for _ in range(nsteps):
        t, first, last = _begin(state, cur, vstate, min_gap, cls, entry_time, fleet, line, signals)
        _step_simple(first, last, t, cur, nxt, min_gap, cls, ledger, fleet, line, signals)
        _finish(
            state, t, first, last, cur, nxt, vstate, cls, fleet, line, det, traj, traj_every,
            signals,
        )  # fmt: skip
        cur, nxt = nxt, cur
    if nsteps % 2 == 1:
        _copy(cur, X)


# Deliberately specialised copy of advance_simple_plain (one per variant, see above).
@njit(cache=True)
def advance_general_plain(
    nsteps, state, X, XN, vstate, min_gap, cls, entry_time, ledger, fleet, line, det, traj,
    traj_every, signals,
):  # fmt: skip
    cur = X
    nxt = XN
    for _ in range(nsteps):
        t, first, last = _begin(state, cur, vstate, min_gap, cls, entry_time, fleet, line, signals)
        _step_general_plain(first, last, t, cur, nxt, vstate, min_gap, cls, ledger, fleet, line)
        _finish(
            state, t, first, last, cur, nxt, vstate, cls, fleet, line, det, traj, traj_every,
            signals,
        )  # fmt: skip
        cur, nxt = nxt, cur
    if nsteps % 2 == 1:
        _copy(cur, X)


# Deliberately specialised copy of advance_simple_plain (one per variant, see above).
@njit(cache=True)
def advance_general(
    nsteps, state, X, XN, vstate, min_gap, cls, entry_time, ledger, fleet, line, det, traj,
    traj_every, signals,
):  # fmt: skip
    cur = X
    nxt = XN
    for _ in range(nsteps):
        t, first, last = _begin(state, cur, vstate, min_gap, cls, entry_time, fleet, line, signals)
        _step_general(first, last, t, cur, nxt, vstate, min_gap, cls, ledger, fleet, line)
        _finish(
            state, t, first, last, cur, nxt, vstate, cls, fleet, line, det, traj, traj_every,
            signals,
        )  # fmt: skip
        cur, nxt = nxt, cur
    if nsteps % 2 == 1:
        _copy(cur, X)


for _f in (advance_simple_plain, advance_simple, advance_general_plain, advance_general):
    _f.__doc__ = ADVANCE_DOC


def advance_for(simple, plain):  # type: ignore[no-untyped-def]
    """The advance function of an update variant (``simple``: :func:`_update_simple` applies;
    ``plain``: every class has one transmission stage and no effort curve); only the variant a
    run calls is compiled."""
    if simple:
        return advance_simple_plain if plain else advance_simple
    return advance_general_plain if plain else advance_general
