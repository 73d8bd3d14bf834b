"""A small NumPy reference of one microsimulation step: laws 1 (driver) and 4 (CBTC) on an
open line or a ring with grades, speed limits and traffic lights (no stops, no signals).

Written from the definitions (docs/microsim.md, seed Eq. 2.6 and 2.7, the forces of §2.2 from
:mod:`tractive.physics.forces`), vectorised over vehicles with NumPy and independent of the numba
kernel (:mod:`tractive.microsim.kernel`); the tests step the kernel and this function from the same
states and compare the results. Slow (a few array passes per class); not for production runs.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from tractive.constants import STANDARD_GRAVITY
from tractive.physics import forces as F
from tractive.physics.adhesion import adhesion_force
from tractive.physics.vehicle import motor_force_limit_of
from tractive.traffic.spacing import safe_distance


def _class_arrays(classes: Sequence[Any], cls: np.ndarray) -> dict[str, np.ndarray]:
    """Per-vehicle parameters of the classes (vehicle and law), SI."""
    rows = []
    for c in classes:
        v = c.vehicle
        scale = 0.5 + 0.5 * v.aggressiveness
        rows.append(
            {
                "mtot": v.total_mass,
                "me": v.equivalent_mass,
                "fmax": motor_force_limit_of(v.max_tractive_force),
                "vl": v.line_speed,
                "acc": v.comfort_acceleration * scale,
                "dec": v.service_deceleration * scale,
                "emerg": v.emergency_deceleration,
                "share": v.regeneration_share,
                "te": c.TE,
                "ae": c.aE,
                "af": c.aF,
                "tc": c.comfort_time,
                "ac": c.comfort_deceleration or 0.0,
                "gap0": c.min_gap,
                "length": v.vehicle_length,
            }
        )
    return {k: np.array([r[k] for r in rows], dtype=float)[cls] for k in rows[0]}


def _largest_speed(a: np.ndarray, b: np.ndarray | float, room: np.ndarray) -> np.ndarray:
    """Largest v >= 0 with v²/(2a) + b·v <= room (0 for room <= 0)."""
    r = np.maximum(room, 0.0)
    return (np.sqrt(b * b + 2.0 * r / a) - b) * a


def _largest_safe_speed(
    room: np.ndarray, dt: float, w: np.ndarray, te: np.ndarray, ae: np.ndarray, af: np.ndarray
) -> np.ndarray:
    """Largest v2 >= 0 with v2·dt/2 + dS(v2, w) <= room, dS = spacing.safe_distance (the exact
    worst-case gap, with reaction time ``te``), found by bisection (dS grows with v2); 0 where
    room <= 0. A numerical inverse, independent of the kernel's closed-form one."""
    lo = np.zeros_like(room)
    hi = np.maximum(2.0 * room / dt, 0.0)  # dS >= 0: v2·dt/2 <= room
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        ok = 0.5 * mid * dt + safe_distance(mid, w, te, ae, af) <= room
        lo = np.where(ok, mid, lo)
        hi = np.where(ok, hi, mid)
        if np.all(hi - lo <= 1e-13 * np.maximum(hi, 1.0)):
            break
    return lo


def driver_step(
    x: np.ndarray,
    v: np.ndarray,
    classes: Sequence[Any],
    cls: np.ndarray,
    dt: float,
    route: Any,
    t: float = 0.0,
    lights: Sequence[Any] = (),
    ring: bool = False,
) -> dict[str, np.ndarray]:
    """One synchronous step, from time ``t``, of vehicles at positions ``x`` (m, in line order:
    the leader of vehicle i is i − 1; on a ``ring`` the route's length is the circumference and
    the leader of the first is the last, one lap ahead) with speeds ``v`` (m/s); ``classes``
    are the scenario's :class:`~tractive.microsim.model.VehicleClass` objects, ``cls`` the class of
    each vehicle, ``route`` a :class:`~tractive.drive.route.Route` (grades and limits piecewise from
    their positions) and ``lights`` :class:`~tractive.microsim.model.TrafficLight` objects.

    Decision (from the state at the start of the step), in this order: the target speed is
    min(VL, limit here) and, on an open line, at most the speed from which the service
    deceleration still reaches a lower next limit at its start one step later; it is lowered
    to the largest end-of-step speed v₂ that keeps the exact worst-case gap of Eq. 2.6
    (:func:`tractive.traffic.spacing.safe_distance`, reaction time TE − dt: the update adds one
    step)
    to a leader that brakes at aF during the step, the follower moving at its mean speed
    (found by bisection), and, when
    the class has a comfort deceleration, to the speed that keeps Eq. 2.7 to a leader going on
    at constant speed; a red light ahead that the vehicle can still stop for at its service
    deceleration lowers v₂ to the speed that stops 0.5 m before it. The demanded acceleration
    (v₂ − v)/dt is limited to the comfort acceleration, and from below to −aE (safe distance,
    light) or the service deceleration (comfort, limits); when not even a standstill at the
    end of the step keeps the gap (or the light), the vehicle stops in the distance that is
    left.
    Motion (constant forces over the step, position from the mean speed): rolling, air and
    grade resistance at the start speed; traction up to the force limit (and effort curve)
    and up to ηT·Pmax at the step's mean speed; brakes up to ME·aE plus the resistances, a
    share of them electric (at most Pmax/v and the force limit); a vehicle that would reverse
    stops inside the step.

    Returns arrays ``x``, ``v`` (after the step) and the works of the step (J): ``traction``,
    ``motor``, ``roll``, ``air``, ``brake``, ``ebrake``, ``grav``.
    """
    x = np.asarray(x, dtype=float)
    v = np.asarray(v, dtype=float)
    cls = np.asarray(cls)
    p = _class_arrays(classes, cls)
    length = float(route.length)
    s_loc = np.mod(x, length) if ring else x
    # the grade and the limit of the segment each vehicle is in
    gi = np.clip(np.searchsorted(route.grade_positions, s_loc, side="right") - 1, 0, None)
    grade = np.asarray(route.grades, dtype=float)[gi]
    a_cmd = _decide(x, v, p, dt, route, t, lights, ring, s_loc)
    f = _forces(v, classes, cls, grade, p)
    motion = functools.partial(_motion, v, a_cmd, dt, p, f)
    v1, ds, ft, fb, feb, still = motion(f.fgrav)
    fgrav = _graded_gravity(motion, f.fgrav, s_loc, ds, gi, route, ring, p)
    if fgrav is not f.fgrav:
        v1, ds, ft, fb, feb, still = motion(fgrav)
    zero = np.zeros(x.size)
    ft, fb, feb, froll, fair = (np.where(still, zero, g) for g in (ft, fb, feb, f.froll, f.fair))
    return {
        "x": x + ds,
        "v": v1,
        "traction": ft * ds,
        "motor": ft * ds / f.eta,
        "roll": froll * ds,
        "air": fair * ds,
        "brake": fb * ds,
        "ebrake": feb * ds,
        "grav": fgrav * ds,
    }


@dataclass
class _Decision:
    """The decision in progress, per vehicle: the target speed v₂ (m/s), the deepest
    deceleration it may ask for (``lower``, m/s², negative) and the deceleration that stops
    within the distance left (``a_cap``, m/s², inf for none)."""

    target: np.ndarray
    lower: np.ndarray
    a_cap: np.ndarray | float


def _decide(
    x: np.ndarray,
    v: np.ndarray,
    p: dict[str, np.ndarray],
    dt: float,
    route: Any,
    t: float,
    lights: Sequence[Any],
    ring: bool,
    s_loc: np.ndarray,
) -> np.ndarray:
    """The demanded acceleration from the state at the start of the step (see
    :func:`driver_step`): limits, leader (safe and comfort distances), red lights, m/s²."""
    d = _Decision(_limit_target(x, v, p, dt, route, ring, s_loc), -p["dec"], np.inf)
    _follow_leader(d, x, v, p, dt, float(route.length) if ring else None)
    length = float(route.length)
    for lt in lights:
        if (t - lt.offset) % (lt.red + lt.green) < lt.red:
            dist = np.mod(lt.position - s_loc, length) if ring else lt.position - x
            _heed_light(d, dist, v, p, dt)
    a_cmd = np.clip((d.target - v) / dt, d.lower, p["acc"])
    return np.where(d.a_cap < a_cmd, np.maximum(d.a_cap, -p["ae"]), a_cmd)


def _limit_target(
    x: np.ndarray,
    v: np.ndarray,
    p: dict[str, np.ndarray],
    dt: float,
    route: Any,
    ring: bool,
    s_loc: np.ndarray,
) -> np.ndarray:
    """min(VL, limit here) and, on an open line, at most the speed from which the service
    deceleration still reaches a lower next limit at its start one step later, m/s."""
    li = np.clip(np.searchsorted(route.limit_positions, s_loc, side="right") - 1, 0, None)
    limits = np.asarray(route.speed_limits, dtype=float)
    target = np.minimum(limits[li], p["vl"])
    if not ring:
        nxt = li + 1
        has_next = nxt < limits.size
        vj = np.minimum(limits[np.minimum(nxt, limits.size - 1)], p["vl"])
        dj = np.asarray(route.limit_positions, dtype=float)[np.minimum(nxt, limits.size - 1)] - x
        reach = np.sqrt(vj * vj + 2.0 * p["dec"] * np.maximum(dj - v * dt, 0.0))
        target = np.where(has_next & (vj < v), np.minimum(target, reach), target)
    return target


def _follow_leader(
    d: _Decision,
    x: np.ndarray,
    v: np.ndarray,
    p: dict[str, np.ndarray],
    dt: float,
    ring_length: float | None,
) -> None:
    """Lower the target to the safe speed of Eq. 2.6 (to a leader braking at aF during the
    step; then braking down to −aE is allowed) and to the comfort speed of Eq. 2.7; when not
    even a standstill at the end of the step keeps the gap, stop in the distance left."""
    n = x.size
    # ---- the leader: gap and speed (the front vehicle of an open line has none)
    xl = np.empty(n)
    xl[1:] = x[:-1]
    vl = np.empty(n)
    vl[1:] = v[:-1]
    ll = np.empty(n)
    ll[1:] = p["length"][:-1]
    if ring_length is not None and n > 1:
        xl[0], vl[0], ll[0] = x[-1] + ring_length, v[-1], p["length"][-1]
    elif n:
        xl[0], vl[0], ll[0] = np.inf, 0.0, 0.0
    gap = xl - ll - x
    has_leader = np.isfinite(xl)
    # where the leader can be at the end of the step, braking at af, and its speed then
    af = p["af"]
    with np.errstate(invalid="ignore", divide="ignore"):
        t_stop = np.where(np.isinf(af), 0.0, np.minimum(vl / af, dt))
        lead_run = np.where(np.isinf(af), 0.0, vl * t_stop - 0.5 * af * t_stop**2)
        w_lead = np.where(np.isinf(af), 0.0, np.maximum(vl - af * t_stop, 0.0))
    room = gap + lead_run - 0.5 * v * dt - p["gap0"]  # the follower moves (v + v₂)/2·dt
    t_react = np.maximum(p["te"] - dt, 0.0)
    v_safe = np.zeros(n)
    m = has_leader & (room > 0.0)
    v_safe[m] = _largest_safe_speed(room[m], dt, w_lead[m], t_react[m], p["ae"][m], af[m])
    blocked = has_leader & (room <= 0.0)  # not even a standstill after a full step is safe
    by_safe = has_leader & (v_safe < d.target) | blocked
    d.target = np.where(by_safe, v_safe, d.target)
    d.lower = np.where(by_safe, -p["ae"], d.lower)
    comfort = has_leader & (p["ac"] > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        room_c = gap + vl * dt - 0.5 * v * dt - p["gap0"] + vl * vl / (2 * p["ac"])
        b_c = np.maximum(p["tc"] - dt, 0.0) + 0.5 * dt
        v_comf = np.where(comfort, _largest_speed(p["ac"], b_c, room_c), np.inf)
    by_comf = v_comf < d.target
    d.target = np.where(by_comf, v_comf, d.target)
    d.lower = np.where(by_comf, -p["dec"], d.lower)
    # no full step fits at any speed: stop within the distance left (not harder than aE)
    left = np.maximum(room + 0.5 * v * dt, 1e-12)
    d.a_cap = np.where(blocked, -v * v / (2 * left), np.inf)


def _heed_light(
    d: _Decision, dist: np.ndarray, v: np.ndarray, p: dict[str, np.ndarray], dt: float
) -> None:
    """A red light ``dist`` ahead (m) that the vehicle can still stop for at its service
    deceleration lowers v₂ to the speed that stops 0.5 m before it."""
    heed = (dist > 0.0) & (v * v <= 2.0 * p["dec"] * dist)
    room_l = dist - 0.5 * v * dt - 0.5  # stop 0.5 m before the line
    stop_now = heed & (room_l <= 0.0)
    d.a_cap = np.where(
        stop_now, np.minimum(d.a_cap, -v * v / (2 * np.maximum(dist - 0.5, 1e-12))), d.a_cap
    )
    v_light = _largest_speed(p["dec"], 0.5 * dt, room_l)
    by_light = stop_now | (heed & (v_light < d.target))
    d.target = np.where(stop_now, 0.0, np.where(by_light, v_light, d.target))
    d.lower = np.where(by_light, -p["ae"], d.lower)


@dataclass
class _Forces:
    """Per vehicle at the start speed: rolling, air and grade resistance (N), transmission
    efficiency, traction force limit (N, with the effort curve) and motor power (W)."""

    froll: np.ndarray
    fair: np.ndarray
    fgrav: np.ndarray
    eta: np.ndarray
    fcap: np.ndarray
    pmax: np.ndarray


def _forces(
    v: np.ndarray,
    classes: Sequence[Any],
    cls: np.ndarray,
    grade: np.ndarray,
    p: dict[str, np.ndarray],
) -> _Forces:
    """The forces at the start speed (core force model, seed §2.2)."""
    n = v.size
    f = _Forces(np.zeros(n), np.zeros(n), np.zeros(n), np.ones(n), p["fmax"].copy(), np.zeros(n))
    for k, c in enumerate(classes):
        m = cls == k
        veh = c.vehicle
        f.froll[m], f.fair[m] = F.resistance_parts(veh, v[m], grade[m])
        f.fgrav[m] = F.gravity_force(veh.total_mass, grade[m])
        f.eta[m] = F.transmission_efficiency(veh, v[m])
        cv, cf = veh.curve_arrays()
        if cv.size:
            f.fcap[m] = np.minimum(f.fcap[m], np.interp(v[m], cv, cf))
        f.fcap[m] = np.minimum(
            f.fcap[m], adhesion_force(veh.adhesion, veh.total_mass, v[m], grade[m])
        )
        f.pmax[m] = veh.max_power
    return f


def _motion(
    v: np.ndarray,
    a_cmd: np.ndarray,
    dt: float,
    p: dict[str, np.ndarray],
    f: _Forces,
    fgrav: np.ndarray,
) -> tuple[np.ndarray, ...]:
    """The step with gravity force ``fgrav`` held over it (constant forces, position from the
    mean speed): (v1, ds, FT, FB, FEB, still)."""
    me = p["me"]
    froll, fair, eta, fcap, pmax = f.froll, f.fair, f.eta, f.fcap, f.pmax
    fres = froll + fair + fgrav
    f_wheel = me * a_cmd + fres
    # traction: the force limit, then ηT·Pmax at the mean speed of the step
    ft = np.where(f_wheel >= 0, np.minimum(f_wheel, fcap), 0.0)
    pw = eta * pmax
    v1_force = v + (ft - fres) / me * dt
    # ME·(v₁² − v₀²) = 2·ηT·P·dt − FR·(v₀ + v₁)·dt
    bq = fres * dt
    disc = bq * bq + 4 * me * (me * v * v + 2 * pw * dt - bq * v)
    v1_power = (-bq + np.sqrt(np.maximum(disc, 0.0))) / (2 * me)
    over = (ft * 0.5 * (v + v1_force) > pw) & (disc > 0) & (v + v1_power > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        ft = np.where(over, np.minimum(ft, 2 * pw / (v + v1_power)), ft)
    # brakes: at most ME·aE plus what the resistances do not already brake
    fbrake = np.where(
        f_wheel < 0, np.minimum(-f_wheel, me * p["emerg"] + np.maximum(0, -fres)), 0.0
    )
    with np.errstate(divide="ignore"):
        ecap = np.where(v > 0, np.minimum(p["fmax"], pmax / v), p["fmax"])
    feb = np.where(p["share"] > 0, np.minimum(p["share"] * fbrake, ecap), 0.0)
    fb = fbrake - feb
    # standing vehicles stay (brakes hold them); a vehicle that cannot start does not move
    standing = (v <= 0) & (a_cmd <= 0)
    stalled = (v <= 0) & (f_wheel >= 0) & (ft <= froll + fgrav)
    still = standing | stalled
    acc = (ft - fb - feb - froll - fair - fgrav) / me
    v1 = v + acc * dt
    with np.errstate(invalid="ignore", divide="ignore"):
        dtu = np.where(v1 < 0, -v / acc, dt)
    v1 = np.maximum(v1, 0.0)
    ds = np.where(still, 0.0, 0.5 * (v + v1) * dtu)
    return np.where(still, 0.0, v1), ds, ft, fb, feb, still


def _graded_gravity(
    motion: Callable[[np.ndarray], tuple[np.ndarray, ...]],
    fgrav: np.ndarray,
    s_loc: np.ndarray,
    ds: np.ndarray,
    gi: np.ndarray,
    route: Any,
    ring: bool,
    p: dict[str, np.ndarray],
) -> np.ndarray:
    """The gravity force of the step (N): a step that crosses a grade change holds
    Mtot·g·Δh/ds (seed §2.4.1: WP = Mtot·g·Δh), Δh from the route's elevation profile;
    σ = Δh(ds(σ))/ds(σ) is found by bisection between the smallest and largest sin α of the
    route. Returns ``fgrav`` itself when no step crosses one."""
    n = s_loc.size
    length = float(route.length)
    sines = np.asarray(route.grades, dtype=float) / np.sqrt(1.0 + np.asarray(route.grades) ** 2)
    gpos = np.asarray(route.grade_positions, dtype=float)
    knot = np.where(gi + 1 < gpos.size, gpos[np.minimum(gi + 1, gpos.size - 1)], np.inf)
    if ring:
        knot = np.where(gi + 1 < gpos.size, knot, length)
    cross = (gpos.size > 1) & (s_loc + ds > knot)
    if not np.any(cross):
        return fgrav
    mg = p["mtot"] * STANDARD_GRAVITY

    def elevation(s: np.ndarray) -> np.ndarray:
        """h(s) from the route's profile; the first and last grade go on beyond the ends (a
        ring repeats itself)."""
        if ring:
            laps = np.floor(s / length)
            return laps * route.elevation_at(length) + route.elevation_at(s - laps * length)
        return (
            route.elevation_at(np.clip(s, 0.0, length))
            + sines[0] * np.minimum(s, 0.0)
            + sines[-1] * np.maximum(s - length, 0.0)
        )

    def excess(sig: np.ndarray) -> np.ndarray:
        ds_ = motion(np.where(cross, mg * sig, fgrav))[1]
        with np.errstate(invalid="ignore", divide="ignore"):
            phi = (elevation(s_loc + ds_) - elevation(s_loc)) / ds_
        return np.where(cross & (ds_ > 0), phi - sig, 0.0)

    lo = np.full(n, sines.min())
    hi = np.full(n, sines.max())
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        up = excess(mid) > 0.0
        lo = np.where(up, mid, lo)
        hi = np.where(up, hi, mid)
    return np.where(cross, mg * 0.5 * (lo + hi), fgrav)
