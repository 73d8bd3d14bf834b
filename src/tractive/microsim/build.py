"""From the descriptions of :mod:`tractive.microsim.model` to the kernel's records.

:func:`build` packs a :class:`~tractive.microsim.model.Scenario` into the records
:mod:`tractive.microsim.kernel` steps (defined in :mod:`tractive.microsim.layout`): the
:class:`~tractive.microsim.layout.Fleet` (VEHICLE records and their tables packed by
:func:`tractive.physics.records.pack_vehicles`, the one packing of vehicles shared with trips,
cycles and batches; LAW records, timetable, traces), the
:class:`~tractive.microsim.layout.Line` (constants; grades, limits and stops packed by
:func:`tractive.physics.records.pack_route`; lights, blocks), the detectors, the per-vehicle
state with the entry schedule and the initial platoon. :func:`estimate_size` estimates a run's
memory before it is built.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from tractive.drive.batch import vehicle_fields
from tractive.drive.options import DriverOptions
from tractive.drive.trip import simulate
from tractive.errors import ParameterError
from tractive.microsim import layout as M
from tractive.microsim.laws import equilibrium_gap
from tractive.microsim.model import Scenario
from tractive.physics import records as K


@dataclass(eq=False)
class Arrays:
    """The kernel's records of one run (``ADVANCE_DOC`` of :mod:`tractive.microsim.kernel`):
    ``args()`` are the arguments after ``nsteps`` and ``state``; ``simple`` and ``plain``
    choose the update variant; ``entries``: vehicles enter during the run (open line, not a
    platoon)."""

    state: np.ndarray
    X: np.ndarray
    XN: np.ndarray
    vstate: np.ndarray
    min_gap: np.ndarray
    cls: np.ndarray
    entry_time: np.ndarray
    ledger: np.ndarray
    fleet: M.Fleet
    line: M.Line
    det: M.Detectors
    traj: np.ndarray
    traj_every: int
    nsteps: int
    simple: bool
    plain: bool
    entries: bool
    near: M.NearRed

    def args(self) -> tuple[Any, ...]:
        """The entry times go to the kernel only when vehicles enter during the run (``entries``;
        None otherwise: the kernel then compiles no entries, see ``_begin``); the last argument,
        ``signals``, is None for a streamlined run on a line without lights and blocks (no
        aspects, occupancy or queues compiled), the :class:`~tractive.microsim.layout.NearRed`
        scratch ``near`` for a streamlined run with them, else True."""
        signals: Any = True
        if self.simple:
            none = self.line.lights.size == 0 and self.line.consts["block"] <= 0.0
            signals = None if none else self.near
        return (
            self.X, self.XN, self.vstate, self.min_gap, self.cls,
            self.entry_time if self.entries else None, self.ledger, self.fleet, self.line,
            self.det, self.traj, self.traj_every, signals,
        )  # fmt: skip


def _entry_schedule(sc: Scenario, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Entry times and class indices of all vehicles (in entry order)."""
    d = sc.demand
    if d.kind in ("platoon", "max"):
        n = d.vehicles if d.vehicles is not None else (len(d.class_sequence) or 100)
        times = np.zeros(n) + (d.start if d.kind == "max" else 0.0)
    elif d.kind == "flow":
        horizon = sc.duration - d.start
        if d.headways == "constant":
            n = int(np.floor(horizon * d.flow)) + 1
            times = d.start + np.arange(n) / d.flow
        else:
            n_est = int(horizon * d.flow + 10 * np.sqrt(horizon * d.flow + 1) + 10)
            times = d.start + np.cumsum(rng.exponential(1.0 / d.flow, n_est))
            times = times[times <= sc.duration]
            n = times.size
        if d.vehicles and n > d.vehicles:
            times = times[: d.vehicles]
            n = d.vehicles
    else:
        if d.departures:
            times = np.array(d.departures, dtype=np.float64)
        else:
            count = 10 if d.vehicles is None else d.vehicles
            times = d.start + d.headway * np.arange(count, dtype=np.float64)
        times = times[times <= sc.duration]
        n = times.size
    shares = np.array([c.share for c in sc.classes])
    if d.class_sequence:
        if max(d.class_sequence) >= len(sc.classes):
            raise ParameterError("demand.class_sequence", f"has no class {max(d.class_sequence)}")
        cls = np.resize(np.array(d.class_sequence, dtype=np.int64), n)
    elif len(sc.classes) == 1:
        cls = np.zeros(n, dtype=np.int64)
    else:
        cls = rng.choice(len(sc.classes), size=n, p=shares / shares.sum()).astype(np.int64)
    return np.ascontiguousarray(times, dtype=float), cls


def _schedule_offsets(sc: Scenario) -> np.ndarray:
    """Scheduled departure offsets (s) per class at each stop of the STOP records (the stops
    after the origin): the free-run departure times of :func:`~tractive.drive.trip.simulate`
    of the class's vehicle (timetable classes), else 0."""
    stops = K.pack_route(sc.route).stops["pos"]
    out = np.zeros((len(sc.classes), max(stops.size, 1)))
    for k, c in enumerate(sc.classes):
        if c.law != "timetable" or sc.ring:
            continue
        trip = simulate(c.vehicle, sc.route, dt=sc.dt)
        df = trip.to_pandas()
        for js, sp in enumerate(stops):
            at = df[((df["position_m"] - sp).abs() <= 0.5) & (df["speed_mps"] <= 1e-9)]
            out[k, js] = float(at["time_s"].max()) if len(at) else 0.0
    return out


def pack_laws(sc: Scenario) -> np.ndarray:
    """The LAW records of the classes, with the fields derived for the step dt."""
    laws = np.zeros(len(sc.classes), dtype=M.LAW)
    for k, c in enumerate(sc.classes):
        laws[k] = c.law_record()
    laws["safe_b"] = np.maximum(laws["te"] - sc.dt, 0.0) + 0.5 * sc.dt
    laws["comf_b"] = np.maximum(laws["tc"] - sc.dt, 0.0) + 0.5 * sc.dt
    return laws


def pack_fleet(sc: Scenario) -> M.Fleet:
    """The :class:`~tractive.microsim.layout.Fleet` of the classes (one row each)."""
    vehicles = [c.vehicle for c in sc.classes]
    for k, v in enumerate(vehicles):
        if v.electric_drive is not None or v.engine is not None:  # energy silently wrong
            what = "an electric_drive and battery" if v.engine is None else "an engine"
            raise ParameterError(
                f"classes[{k}].vehicle",
                f"{v.name!r} has {what}: the microsimulation keeps the constant efficiency "
                "chain; use a vehicle without them (trips model them)",
            )
        if v.power_rise_time is not None:  # a faster vehicle than the one given otherwise
            raise ParameterError(
                f"classes[{k}].vehicle",
                f"{v.name!r} has a power_rise_time: the microsimulation does not model the power "
                "rise limit; leave it unset (trips model it)",
            )
    vr = K.pack_vehicles(vehicle_fields(vehicles), len(vehicles), vehicles)
    kt = max(1, max(len(c.trace) for c in sc.classes))
    traces = np.zeros((len(sc.classes), kt), dtype=M.TRACE)
    traces["t"] = np.inf
    for k, c in enumerate(sc.classes):
        for q, (tq, aq) in enumerate(c.trace):
            traces[k, q] = (tq, aq)
    return M.Fleet(
        vr.params, vr.stages, vr.curve, K.pack_driver(DriverOptions()), pack_laws(sc),
        _schedule_offsets(sc), traces,
    )  # fmt: skip


def pack_line(sc: Scenario) -> M.Line:
    """The :class:`~tractive.microsim.layout.Line` of the scenario."""
    lb = sc.effective_block_length
    nblocks = int(np.ceil(sc.route.length / lb)) + 3 if lb > 0 else 1
    consts = np.zeros((), dtype=M.CONST)
    k = consts[()]
    k["length"] = sc.route.length
    k["ring"] = sc.ring
    k["dt"] = sc.dt
    k["block"] = lb
    k["aspects"] = sc.n_aspects
    k["interval"] = sc.interval
    k["queue_speed"] = 1.0
    k["queue_gap"] = 10.0
    lights = np.zeros(len(sc.lights), dtype=M.LIGHT)
    for q, lt in enumerate(sc.lights):
        lights[q] = (lt.position, lt.red, lt.green, lt.offset, False)
    if sc.route.has_curves:
        raise ParameterError(
            "route.curves",
            "curve resistance is not modelled in the microsimulation (trips only); "
            "give the line without [[curves]]",
        )
    rt = K.pack_route(sc.route)
    return M.Line(consts, rt.grades, rt.limits, rt.stops, lights, np.zeros(nblocks, np.int8))


def pack_detectors(sc: Scenario) -> M.Detectors:
    """The :class:`~tractive.microsim.layout.Detectors` of the scenario (zero counts)."""
    nint = int(np.ceil(sc.duration / sc.interval))
    points = np.zeros(len(sc.detectors), dtype=M.POINT)
    points["pos"] = np.array(sc.detectors, dtype=float)
    sections = np.zeros(len(sc.sections), dtype=M.SECTION)
    for q, (a, b) in enumerate(sc.sections):
        sections[q] = (a, b)
    return M.Detectors(
        points,
        np.zeros((points.size, nint), dtype=M.COUNT),
        sections,
        np.zeros((sections.size, nint), dtype=M.TRAVEL),
        np.zeros((len(sc.lights), nint)),
    )


def _trajectory_buffer(sc: Scenario, n: int, nsteps: int) -> np.ndarray:
    """SAMPLE records for the trajectories: an estimate of the vehicles on the line at once
    times the samples, at most 5e7 (none without trajectories)."""
    if not sc.trajectories:
        return np.zeros(0, dtype=M.SAMPLE)
    est_active = n if sc.ring else min(n, int(sc.route.length / 5.0) + 10)
    rows = (nsteps // sc.trajectory_every + 1) * max(est_active, 1)
    return np.zeros(min(rows, 50_000_000), dtype=M.SAMPLE)


def build(sc: Scenario, specialise: bool = True) -> Arrays:
    """The kernel's records of a run of ``sc`` (the state at t = 0). ``specialise``: choose
    the streamlined update variants where they apply (see :func:`tractive.microsim.runner.run`)."""
    rng = np.random.default_rng(sc.demand.seed)
    entry_time, cls = _entry_schedule(sc, rng)
    n = entry_time.size
    fleet = pack_fleet(sc)
    X = np.zeros((M.NX, max(n, 1)))
    XN = np.zeros((M.NX, max(n, 1)))
    vstate = np.zeros(max(n, 1), dtype=M.VSTATE)
    min_gap = np.full(max(n, 1), np.inf)
    ledger = np.zeros(max(n, 1), dtype=M.MLEDGER)
    rt = sc.route
    simple = specialise and (
        all(c.law in ("driver", "cbtc") for c in sc.classes)
        and len(rt.limit_positions) == 1
        and len(rt.grade_positions) == 1
    )
    v = fleet.vehicles
    plain = specialise and bool((v["nstage"] == 1).all() and (v["ncurve"] == 0).all())
    nsteps = int(round(sc.duration / sc.dt))
    traj = _trajectory_buffer(sc, n, nsteps)
    state = np.zeros((), dtype=M.RUN)
    if sc.demand.kind == "platoon":
        _place_platoon(sc, X, vstate, cls, fleet.laws, state, n)
    return Arrays(
        state, X, XN, vstate, min_gap, cls, entry_time, ledger, fleet, pack_line(sc),
        pack_detectors(sc), traj, int(sc.trajectory_every), nsteps, simple, plain,
        not sc.ring and sc.demand.kind != "platoon",  # a platoon is placed at t = 0
        pack_near_red(sc, n),
    )  # fmt: skip


def pack_near_red(sc: Scenario, n: int) -> M.NearRed:
    """The :class:`~tractive.microsim.layout.NearRed` scratch of a run with ``n`` vehicles: room
    for 4 index ranges a light (a stretch at each lap it is seen at, at least 8) and for the
    records of a 32nd of the vehicles (at least 256), so that the serial second update of the
    vehicles near red stop lines stays a small part of a step."""
    return M.NearRed(
        np.zeros(1, dtype=np.int64),
        np.zeros((max(8, 4 * len(sc.lights)), 2), dtype=np.int64),
        np.zeros(max(256, n // 32), dtype=M.MLEDGER),
    )


def _place_platoon(
    sc: Scenario,
    X: np.ndarray,
    vstate: np.ndarray,
    cls: np.ndarray,
    laws: np.ndarray,
    state: np.ndarray,
    n: int,
) -> None:
    """Place the initial platoon, front vehicle first: at the equilibrium gap of each
    follower's law (or the given gap), the last one at the origin and the others ahead of it;
    on a ring evenly spread."""
    d = sc.demand
    v0 = d.initial_speed
    length = sc.route.length
    lengths = laws["length"][cls[:n]]
    if sc.ring:
        spacing = length / max(n, 1)
        if n and spacing < lengths.max():
            raise ParameterError("demand.vehicles", f"{n} vehicles do not fit on the ring")
        x = -spacing * np.arange(n)
    else:
        if d.initial_gap is not None:
            gaps_cls = np.full(len(sc.classes), d.initial_gap)
        else:
            gaps_cls = np.array([float(equilibrium_gap(law, v0, v0)) for law in laws])
        step = lengths[:-1] + gaps_cls[cls[1:n]]  # leader length + follower's gap
        x = -np.concatenate([[0.0], np.cumsum(step)])
        if n:
            x -= x[-1]
            if x[0] > length:
                raise ParameterError(
                    "demand.vehicles", f"the platoon of {n} vehicles is longer than the line"
                )
    X[M.X_X, :n] = x
    X[M.X_V, :n] = v0
    vstate["t_out"][:n] = np.nan
    vstate["target"][:n] = np.inf
    vstate["signal"][:n] = -1
    run = state[()]
    run["first"] = 0
    run["last"] = n
    run["next"] = n


# ---- sizes -------------------------------------------------------------------------------------
TRAJECTORY_ROW_BYTES = 5 * 8
"""Bytes of one trajectory sample in memory (time, vehicle, position, speed, acceleration)."""
TRAJECTORY_ROW_FILE_BYTES = {"parquet": 5 * 8, "csv": 5 * 14, "both": 5 * 22}
"""Bytes of one trajectory sample on disk, about (CSV: 14 characters a number)."""
TABLE_ROW_BYTES = 6 * 8 * 3
"""Bytes of one row of the detector, section or queue tables (six numbers), with the copies of
building the DataFrame, about."""
VEHICLE_BYTES = 1000
"""Bytes per vehicle of a run in memory with its result tables, about (state 184 B, ledger and
tables; measured peak 419-443 B, doubled as a margin)."""


def estimate_size(sc: Scenario) -> dict[str, float]:
    """Vehicles, trajectory samples and memory of a run of ``sc``, estimated before the run
    (the command line refuses runs over half the memory or writing over 1 GB without --yes).

    Returns ``vehicles``, ``trajectory_rows``, ``memory_bytes``.
    """
    d = sc.demand
    if d.vehicles is not None:
        n = float(d.vehicles)
    elif d.kind == "flow":
        n = d.flow * sc.duration + 10.0
    elif d.kind == "timetable":
        n = float(len(d.departures)) or (sc.duration - d.start) / max(d.headway, sc.dt) + 1.0
    else:  # as fast as the law admits: at most one vehicle a step
        n = sc.duration / sc.dt + 1.0
    nsteps = sc.duration / sc.dt
    # the tables of the detectors, sections and lights: one row per interval each
    tables = float(math.ceil(sc.duration / sc.interval)) * (
        len(sc.detectors) + len(sc.sections) + len(sc.lights)
    )
    lb = sc.effective_block_length
    blocks = sc.route.length / lb + 3.0 if lb > 0 else 1.0
    rows = 0.0
    if sc.trajectories:
        active = n if sc.ring else min(n, sc.route.length / 5.0 + 10.0)
        rows = (nsteps // sc.trajectory_every + 1) * max(active, 1.0)
    return {
        "vehicles": n,
        "trajectory_rows": rows,
        "memory_bytes": n * VEHICLE_BYTES
        + rows * TRAJECTORY_ROW_BYTES * 3
        + tables * TABLE_ROW_BYTES
        + blocks,
    }
