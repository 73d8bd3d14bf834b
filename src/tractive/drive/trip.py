"""Trips: a vehicle driven along a route or a drive cycle, with every force and energy.

``simulate(vehicle, route)`` runs the route driver (:mod:`tractive.drive.route_kernel`, seed
§2.3.2–2.3.3); ``follow_cycle(vehicle, cycle)`` follows a prescribed speed trace
(:mod:`tractive.drive.cycle_kernel`). Both return a :class:`~tractive.drive.result.Trip` with the
time series, the energy ledger (seed §2.4) and the per-phase summary. The descriptions are
packed into kernel records once per object (:mod:`tractive.physics.records`), and the tables
are built on first use, so that a call costs little more than its kernel.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Callable
from typing import Any

import numpy as np

from tractive.drive import cycle_kernel as CK
from tractive.drive import route_kernel as RK
from tractive.drive.cycles import DriveCycle, load_cycle, warn_coarse_step
from tractive.drive.options import (
    DriverOptions,
    Scheme,
    check_dt,
    dt_checked,
    warn_coarse_route_step,
)
from tractive.drive.result import Trip
from tractive.drive.route import Route, load_route
from tractive.errors import InfeasibleError, ParameterError
from tractive.physics import records as R
from tractive.physics.vehicle import Vehicle, load_vehicle
from tractive.units import quantities

__all__ = ["check_dt", "check_initial_speed", "estimate_steps", "follow_cycle", "simulate"]

_SCHEME_OPTIONS = {s: DriverOptions(scheme=s) for s in ("exact", "euler")}


def _zeroed_runs() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A zeroed RUN (1,), LEDGER (1,) and PHASE (1, NPHASE) for one trip: the kernels'
    ``*_trip`` entry points start them (:func:`tractive.physics.records.new_runs` does the
    same in Python for batches). Made over zeroed ``bytearray`` buffers (writeable, C-ordered,
    aligned: what ``np.zeros`` gives, so the kernels' signatures are the same), which is 3-4x
    faster than ``np.zeros`` of a record type (1-2 µs of a drive cycle's 90-150 µs)."""
    return (
        np.frombuffer(bytearray(R.RUN.itemsize), R.RUN),
        np.frombuffer(bytearray(R.LEDGER.itemsize), R.LEDGER),
        np.frombuffer(bytearray(R.PHASE.itemsize * R.NPHASE), R.PHASE).reshape(1, R.NPHASE),
    )


def _run_chunks(
    step_fn: Any,
    est_steps: int,
    max_steps: int,
    progress: Callable[[float, float], None] | None,
) -> np.ndarray:
    """Call ``step_fn(traj, first, n)`` with TRAJ buffers until it reports done; returns the
    TRAJ rows. The first buffer (``first`` True) has the initial row in front, written by the
    kernel, so that a trip that fits into it is returned without a copy. With ``progress``,
    the buffers are about 1/50 of the estimate and ``progress(steps done, estimated steps)``
    is called after each."""
    chunks = []
    total = 0
    size = max(256, est_steps if progress is None else est_steps // 50)
    head = 1
    while True:
        traj = np.empty(size + head, dtype=R.TRAJ)
        n, done = step_fn(traj, head == 1, size)
        chunks.append(traj[: n + head])
        head = 0
        total += n
        if progress is not None:
            progress(total, max(est_steps, total))
        if done or n == 0 or total >= max_steps:
            break
        if progress is None:
            size = min(size * 2, 1_000_000)
    return chunks[0] if len(chunks) == 1 else np.concatenate(chunks)


def time_out_unfinished(runs: np.ndarray) -> None:
    """Give the RUN records that are not done the status STATUS_TIMEOUT: a route run whose
    step budget (max_time/dt + 10 steps) ran out before its end, which the kernel, stopping
    after each chunk of steps, cannot tell from a pause."""
    runs["status"][~runs["done"].astype(bool)] = R.STATUS_TIMEOUT


@quantities("initial_speed", "line_speed")
def check_initial_speed(initial_speed: Any, line_speed: float, route: Route) -> float:
    """The speed at the start of a route trip (m/s) if it lies within [0, min(VL, the limit at
    0 m)]: above the limit at the start the driver could not meet it (the run had said "ok");
    ``line_speed``: VL (m/s; the lowest of a batch's variants)."""
    try:
        speed = float(initial_speed)
    except (TypeError, ValueError):
        msg = f"must be a speed in m/s (got {initial_speed!r})"
        raise ParameterError("initial_speed", msg) from None
    limit = float(route.speed_limits[0])
    top = min(line_speed, limit)
    if not (0.0 <= speed <= top):  # NaN too
        which = "the line speed VL" if line_speed <= limit else "the speed limit at 0 m"
        raise ParameterError(
            "initial_speed", f"must be in [0, {top:g}] m/s, {which} (got {speed:g} m/s)"
        )
    return speed


def _options(options: DriverOptions | None, **kw: Any) -> DriverOptions:
    if options is not None:
        return options
    if (
        kw["coast_distance"] == 0.0
        and kw["coast_min_share"] == 0.6
        and kw["max_time"] == 86400.0
        and kw.get("head_wind", 0.0) == 0.0
    ):
        scheme_options = _SCHEME_OPTIONS.get(kw["scheme"])
        if scheme_options is not None:
            return scheme_options
    return DriverOptions(**kw)


# simulate and follow_cycle share leading parameters (vehicle, dt, scheme, head_wind; duplicate
# check): two entry points with their own options.
@quantities("dt", "coast_distance", "initial_speed", "max_time", "head_wind")
def simulate(
    vehicle: Vehicle | str,
    route: Route | str,
    dt: float = 0.1,
    *,
    scheme: Scheme = "exact",
    coast_distance: float = 0.0,
    coast_min_share: float = 0.6,
    initial_speed: float = 0.0,
    max_time: float = 86400.0,
    head_wind: float = 0.0,
    options: DriverOptions | None = None,
    raise_on_stall: bool = True,
    progress: Callable[[float, float], None] | None = None,
) -> Trip:
    """Drive ``vehicle`` along ``route`` with time step ``dt`` (s); seed §2.3.2.

    The driver accelerates within the traction limit, the comfort acceleration and jerk, cruises
    at min(VL, limit), coasts before stops when ``coast_distance`` > 0, brakes at the service
    deceleration to meet every lower limit and stop at each stop, and dwells. ``scheme="euler"``
    uses the seed's explicit Euler update; the default closes the energy balance exactly.
    ``head_wind`` (m/s, negative for a tail wind) adds to the air speed of the drag.

    Raises :class:`~tractive.errors.InfeasibleError` when the vehicle cannot climb a grade
    (unless ``raise_on_stall`` is False: then the trip ends there with status ``stalled``).
    ``progress(steps done, estimated steps)`` is called as the run goes (the CLI's progress bar).
    """
    veh = load_vehicle(vehicle)
    rt = load_route(route)
    dt = dt_checked(dt)
    warn_coarse_route_step(dt)
    opts = _options(
        options,
        scheme=scheme,
        coast_distance=coast_distance,
        coast_min_share=coast_min_share,
        max_time=max_time,
        head_wind=head_wind,
    )
    v0 = check_initial_speed(initial_speed, veh.line_speed, rt)
    vr = R.pack_vehicle(veh)
    line = R.pack_route(rt)
    drv = R.pack_driver(opts)
    run, led, acc = _zeroed_runs()
    general = RK.has_powertrain(vr.params)  # the loop of its kind (the chain's own)
    trip_kernel, chunk_kernel = RK.TRIP_ENTRIES[general], RK.CHUNK_ENTRIES[general]

    def step(traj: np.ndarray, first: bool, n: int) -> tuple[int, bool]:
        if first:  # the kernel starts the run and writes the initial row
            k = trip_kernel(vr.params, vr.stages, vr.curve, vr.motors, drv, *line, dt, v0, run,
                            led, acc, traj, n)  # fmt: skip
        else:
            k = chunk_kernel(vr.params, vr.stages, vr.curve, vr.motors, drv, *line, dt, run, led,
                             acc, traj, n)  # fmt: skip
        return k, bool(run["done"][0])

    est = int(_estimate_steps(veh, rt, dt))
    traj = _run_chunks(step, est, int(opts.max_time / dt) + 10, progress)
    time_out_unfinished(run)  # the step budget ran out before the end (and max_time)
    trip = Trip(veh, traj, run, led, acc[0], "route", route=rt, dt=dt, scheme=opts.scheme,
                head_wind=opts.head_wind)  # fmt: skip
    if run["status"][0] == R.STATUS_STALLED and raise_on_stall:
        s = float(run["stall_pos"][0])
        grade = float(rt.grade_at(s))
        raise InfeasibleError(
            f"grade: {veh.name} cannot climb {grade * 100:.1f} % at position {s:.0f} m of "
            f"route {rt.name} (traction limit {veh.tractive_force_limit / 1000:.1f} kN); "
            "use a smaller grade or a stronger vehicle"
        )
    return trip


MAX_CYCLE_STEPS = 20_000_000
"""The most time steps of one :func:`follow_cycle` run: its records take 176 bytes a step, 3.5
GB (every shipped cycle at the smallest dt, 0.1 ms: WLTC 1.8e7 steps; or 231 days at 1 s)."""


@quantities("dt", "head_wind")
def follow_cycle(
    vehicle: Vehicle | str,
    cycle: DriveCycle | str,
    dt: float = 1.0,
    *,
    scheme: Scheme = "exact",
    head_wind: float = 0.0,
) -> Trip:
    """Follow a prescribed speed trace (drive-cycle mode) with time step ``dt`` (s).

    Computes the same forces and energies as :func:`simulate`; steps in which the vehicle cannot
    follow the trace (traction or brake limit) are flagged in the ``feasible`` column and counted
    in ``summary()["trace_missed_samples"]``. The trace is interpolated linearly between samples.
    ``head_wind`` (m/s, negative for a tail wind) adds to the air speed of the drag. A run of
    more than :data:`MAX_CYCLE_STEPS` steps (duration / dt) is refused, naming ``dt``.
    """
    veh = load_vehicle(vehicle)
    cyc = load_cycle(cycle)
    dt = dt_checked(dt)
    warn_coarse_step(cyc, dt)
    opts = (_SCHEME_OPTIONS.get(scheme) if head_wind == 0.0 else None) or DriverOptions(
        scheme=scheme, head_wind=head_wind
    )
    vr = R.pack_vehicle(veh)
    samples = R.pack_cycle(cyc)
    run, led, acc = _zeroed_runs()
    n = math.ceil(_cycle_end(cyc, samples) / dt) + 2
    if n > MAX_CYCLE_STEPS:  # its records would not fit (numpy's MemoryError or ValueError)
        raise ParameterError(
            "dt",
            f"cycle {cyc.name!r} of {cyc.duration:g} s at dt = {dt:g} s takes {n:.4g} steps; "
            f"at most {MAX_CYCLE_STEPS:.0e} (their records take {R.TRAJ.itemsize} bytes each): "
            "a longer dt or a shorter cycle",
        )
    traj = np.empty(n + 1, dtype=R.TRAJ)  # row 0: the initial record, then the kernel's rows
    kernel = CK.TRIP_ENTRIES[CK.kernel_kind(vr.params)]  # the loop of its kind (a hybrid's own)
    k = kernel(vr.params, vr.stages, vr.curve, vr.motors, R.pack_driver(opts), samples, dt, run,
               led, acc, traj, n)  # fmt: skip
    return Trip(veh, traj[: k + 1], run, led, acc[0], "cycle", cycle=cyc, dt=dt, scheme=scheme,
                head_wind=opts.head_wind)  # fmt: skip


@quantities("dt")
def estimate_steps(vehicle: Vehicle | str, route: Route | str, dt: float) -> float:
    """Number of time steps a trip of ``vehicle`` on ``route`` takes at step ``dt`` (s),
    estimated before the run from the route's length at half the lowest speed limit plus the
    dwell times (the first buffer size of :func:`simulate`; the command line uses it to refuse
    runs that would not fit in memory)."""
    veh = load_vehicle(vehicle)
    rt = load_route(route)
    return _estimate_steps(veh, rt, check_dt(dt))


_ROUTE_FIGURES: weakref.WeakKeyDictionary[Route, tuple[float, float]] = weakref.WeakKeyDictionary()
_CYCLE_ENDS: weakref.WeakKeyDictionary[DriveCycle, float] = weakref.WeakKeyDictionary()


def _estimate_steps(veh: Vehicle, rt: Route, dt: float) -> float:
    figures = _ROUTE_FIGURES.get(rt)
    if figures is None:  # (lowest limit m/s, dwell times s) of the (frozen) route, once
        figures = float(rt.speed_limits.min()), float(R.pack_route(rt).stops["dwell"].sum())
        _ROUTE_FIGURES[rt] = figures
    vmin = min(figures[0], veh.line_speed)
    return (rt.length / (0.5 * vmin) + figures[1]) / dt + 64


def _cycle_end(cycle: DriveCycle, samples: np.ndarray) -> float:
    """The duration of a (frozen) drive cycle's SAMPLE records, s (looked up once)."""
    end = _CYCLE_ENDS.get(cycle)
    if end is None:
        end = _CYCLE_ENDS[cycle] = float(samples["t"][-1])
    return end
