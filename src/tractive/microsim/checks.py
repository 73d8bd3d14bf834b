"""Checks of a microsimulation scenario that look at its line and classes together, run when it
is built (:class:`~tractive.microsim.model.Scenario`): a scenario whose run would show something
other than what it describes is refused, or one that departs from its line warns, with one line
naming the key."""

from __future__ import annotations

import itertools
import warnings
from typing import TYPE_CHECKING

from tractive.errors import ParameterError, ScenarioWarning

if TYPE_CHECKING:
    from tractive.microsim.model import Scenario

TRACE_MARGIN = 0.5
"""m/s: how far a trace may ask for a speed above the line's highest limit and its vehicle's
line speed (a trace that is meant to return to its entry speed is not refused for rounding)."""


def lights_reachable(sc: Scenario) -> None:
    """On a straight line, a light closer to the entry than the comfortable stopping
    distance v²/(2·b) of a class entering at speed v (its entry speed within its own and
    the line's limit, service deceleration b) is refused: such vehicles enter too late to
    stop at its red and pass it as at amber, so the light would have no effect (the run
    would show a street without it). On a ring the vehicles are placed at t = 0."""
    if sc.ring or not sc.lights:
        return
    v_line = float(sc.route.speed_limit_at(0.0))
    for i, lt in enumerate(sc.lights):
        for c in sc.classes:
            if c.law == "fixed-block":
                continue  # trains obey their signals, not the lights
            v = min(float(c.law_record()["entry_speed"]), c.vehicle.line_speed, v_line)
            need = v * v / (2.0 * c.vehicle.service_deceleration)
            if lt.position < need:
                raise ParameterError(
                    f"lights[{i}].position",
                    f"must be >= {need:.4g} m from the entry (got {lt.position:g} m): class "
                    f"{c.name} enters at {v * 3.6:.4g} km/h and needs v²/(2·b) = "
                    f"{need:.4g} m to stop at its red with service_deceleration b = "
                    f"{c.vehicle.service_deceleration:g} m/s² (else it passes as at amber)",
                )


def traces_within_limits(sc: Scenario) -> None:
    """A trace class (a prescribed acceleration a(t), the trace's first value before its first
    time, in the run's time) is followed as given, limits or not (a disturbance experiment may
    want that): a trace under which a vehicle of the class would rise from its entry speed
    above the line's highest speed limit and its vehicle's line speed (by more than
    :data:`TRACE_MARGIN`) within the duration warns (ScenarioWarning; it ran a car at 198 km/h
    on a 50 km/h line without a word). The speed v(t) = max(0, v(t0) + a·(t − t0)) is
    followed over the trace's pieces (a vehicle that has stopped starts again from 0): from
    t = 0 at the platoon's initial speed, or from every trace time at the entry speed for
    demands that enter later (the worst entry is at one of them); its largest value is at a
    trace time."""
    v_line = float(sc.route.speed_limits.max())
    v_entry = float(sc.route.speed_limit_at(0.0))
    for i, c in enumerate(sc.classes):
        if c.law != "trace":
            continue
        top = min(v_line, c.vehicle.line_speed)
        # a platoon starts at its initial speed (microsim.build); the others enter at the entry
        # speed within the vehicle's line speed and the limit at the entry (bookkeeping)
        v0 = (
            sc.demand.initial_speed
            if sc.demand.kind == "platoon"
            else min(float(c.law_record()["entry_speed"]), c.vehicle.line_speed, v_entry)
        )
        cuts = sorted({0.0, sc.duration, *(t for t, _ in c.trace if 0.0 < t < sc.duration)})
        pieces = [
            (t1, t1 - t0, next((a for t, a in reversed(c.trace) if t <= t0), c.trace[0][1]))
            for t0, t1 in itertools.pairwise(cuts)
        ]
        entries = [0] if sc.demand.kind == "platoon" else range(len(pieces))
        v, t_peak = v0, 0.0
        for first in entries:
            u = v0
            for t1, span, a in pieces[first:]:
                u = max(0.0, u + a * span)
                if u > v:
                    v, t_peak = u, t1
        if v > top + TRACE_MARGIN:
            warnings.warn(
                f"classes[{i}].trace: class {c.name} is asked for {v * 3.6:.4g} km/h (at t = "
                f"{t_peak:g} s), above the line's speed limit and the vehicle's line speed "
                f"({top * 3.6:.4g} km/h); a trace is followed as given (within the vehicle's "
                "power), limits or not",
                ScenarioWarning,
                stacklevel=4,
            )


def stations_served(sc: Scenario) -> None:
    """A line with stations (stops inside it) and a class with law = fixed-block is refused:
    the fixed-block law keeps the spacing of the signals but does not stop (only the
    timetable law serves stops), so such trains ran through every station with status ok
    (found by an audit: 421.7 s where the line's trip takes 671 s)."""
    inner = [p for p in sc.route.stop_positions if 0.0 < p < sc.route.length]
    if not inner or sc.ring:
        return
    for i, c in enumerate(sc.classes):
        if c.law == "fixed-block":
            raise ParameterError(
                f"classes[{i}].law",
                f"fixed-block trains do not stop at the line's {len(inner)} stations (the "
                "timetable law serves them): use law = timetable, or a line without stations",
            )


def blocks_stop_trains(sc: Scenario) -> None:
    """A block layout that cannot stop a train warns (ScenarioWarning): the seed's rule
    (§2.5.5) is that the restrictive blocks before a stop signal hold the braking distance at
    the line speed, (n − 2)·LB >= vmax²/(2·aE) (with 2 aspects, stop / clear, the sighting
    margin LE is all there is). With a given ``block_length`` below it the trains run closer
    than a brick-wall stop allows, and a capacity read off the run is not a safe one (found by
    an audit: 20 m blocks at 80 km/h ran "ok" with 190 m gaps where 205 m are needed to stop)."""
    if sc.block_length is None:
        return
    n = sc.n_aspects
    for i, c in enumerate(sc.classes):
        if c.law != "fixed-block":
            continue
        v = min(c.vehicle.line_speed, float(sc.route.speed_limits.max()))
        need = v * v / (2.0 * c.aE)
        room = (n - 2) * sc.block_length if n > 2 else c.LE
        if room < need * (1.0 - 1e-9):
            what = (f"block_length: {n - 2} × {sc.block_length:g} m = {room:g} m" if n > 2 else
                    f"classes[{i}].sighting_margin: {room:g} m (with 2 aspects the only room "
                    "to stop before a stop signal)")  # fmt: skip
            warnings.warn(
                f"{what} is shorter than the emergency braking distance {need:.0f} m of class "
                f"{c.name} from {v * 3.6:g} km/h (aE = {c.aE:g} m/s²): a train may pass a stop "
                "signal, and the spacing is not brick-wall safe (seed §2.5.5: (n − 2)·LB >= "
                "v²/(2·aE))",
                ScenarioWarning,
                stacklevel=5,
            )


def light_offsets(sc: Scenario) -> None:
    """A light's offset beyond a day (|offset| > 86,400 s): the kernel's (t − offset) mod cycle
    loses its digits (1e300 s froze the light on red); an offset is meant within a cycle."""
    for i, lt in enumerate(sc.lights):
        if abs(lt.offset) > 86_400.0:
            raise ParameterError(
                f"lights[{i}].offset", f"must be within ±86,400 s (got {lt.offset:g} s)"
            )


def demand_keys_used(sc: Scenario) -> None:
    """Keys of the demand and the classes that the demand would ignore: ``vehicles`` beside
    ``departures`` of another count (the departures decide), a class's ``share`` beside a
    ``class_sequence`` (the sequence decides), a class's ``entry_speed`` in a platoon (placed
    at the demand's ``initial_speed``)."""
    d = sc.demand
    if d.departures and d.vehicles is not None and d.vehicles != len(d.departures):
        raise ParameterError(
            "demand.vehicles",
            f"is not used with departures (their {len(d.departures)} times are the vehicles)",
        )
    for i, c in enumerate(sc.classes):
        if d.class_sequence and c.share != 1.0:
            raise ParameterError(
                f"classes[{i}].share", "is not used with demand.class_sequence (it decides)"
            )
        if d.kind == "platoon" and c.entry_speed is not None:
            raise ParameterError(
                f"classes[{i}].entry_speed",
                "is not used by a platoon (its vehicles start at demand.initial_speed)",
            )
