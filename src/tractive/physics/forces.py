"""Static vehicle forces and the equilibrium (maximum) speed (seed §2.2).

Pure, vectorised functions over NumPy arrays; SI units (N, m/s, kg, W). ``grade`` is tan α.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import pandas as pd

from tractive._checks import check_grade, check_range
from tractive.constants import STANDARD_GRAVITY
from tractive.errors import InfeasibleError
from tractive.physics.adhesion import adhesion_force
from tractive.physics.vehicle import AIR_DENSITY, Vehicle, motor_force_limit_of
from tractive.units import quantities

ArrayLike = Any


def _angle(grade: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    # finite (the ±50 % of the entry points, check_grade, is theirs: the steepest-grade
    # search evaluates these laws up to 90°)
    g = check_range(grade, "grade")
    cos_a = 1.0 / np.sqrt(1.0 + g * g)
    return cos_a, g * cos_a


def _at_least_0(**values: tuple[Any, str]) -> None:
    """Each ``name=(value, unit)`` finite and >= 0 (the pure laws were given a negative area or
    mass, or an efficiency of 5, and returned a number)."""
    for name, (value, unit) in values.items():
        check_range(value, name, low=0.0, unit=unit)


@quantities("speed", "max_power", "max_tractive_force")
def traction_force(
    speed: ArrayLike,
    max_power: float,
    transmission_efficiency: ArrayLike = 1.0,
    max_tractive_force: float = np.inf,
) -> np.ndarray:
    """Maximum traction force FT(v) = ηT·Pmax/v, capped at the force limit, N (seed §2.2.1).

    At v = 0 the result is ``max_tractive_force`` (P/v never goes to infinity).
    """
    v = check_range(speed, "speed", low=0.0, unit="m/s")
    _at_least_0(max_power=(max_power, "W"))
    check_range(transmission_efficiency, "transmission_efficiency", low=0.0, low_open=True,
                high=1.0)  # fmt: skip
    check_range(max_tractive_force, "max_tractive_force", low=0.0, unit="N", allow_inf=True)
    with np.errstate(divide="ignore"):
        f = np.asarray(transmission_efficiency, dtype=float) * max_power / v
    return np.minimum(np.where(v > 0, f, np.inf), max_tractive_force)


# Look-alike signature (duplicate check) of los.signal_capacity: forces and traffic functions
# are different laws with their own inputs, one pure function per law (pvlib style).
@quantities("speed", "total_mass", "grade")
def rolling_resistance(
    speed: ArrayLike,
    total_mass: float,
    rolling_coefficient: float,
    rolling_coefficient_quadratic: float = 0.0,
    grade: ArrayLike = 0.0,
) -> np.ndarray:
    """Froll = (r0 + k·v²)·FG·cos α, N, with FG = Mtot·g (seed §2.2.2)."""
    v = check_range(speed, "speed", unit="m/s")
    _at_least_0(total_mass=(total_mass, "kg"), rolling_coefficient=(rolling_coefficient, ""),
                rolling_coefficient_quadratic=(rolling_coefficient_quadratic, "s²/m²"))  # fmt: skip
    cos_a, _ = _angle(grade)
    return (
        (rolling_coefficient + rolling_coefficient_quadratic * v * v)
        * total_mass
        * (STANDARD_GRAVITY * cos_a)
    )


# Look-alike signature of rail.fixed_block_headway_distance (duplicate check): another law.
@quantities("speed", "frontal_area", "air_density", "head_wind")
def air_drag(
    speed: ArrayLike,
    drag_coefficient: float,
    frontal_area: float,
    air_density: float = AIR_DENSITY,
    head_wind: float = 0.0,
) -> np.ndarray:
    """Fair = ½·cx·ρ·S·v², N (seed §2.2.2); with a head wind w (m/s, negative for a tail
    wind) the air speed is v + w: Fair = ½·cx·ρ·S·(v + w)·|v + w|."""
    _at_least_0(drag_coefficient=(drag_coefficient, ""), frontal_area=(frontal_area, "m²"),
                air_density=(air_density, "kg/m³"))  # fmt: skip
    va = check_range(speed, "speed", unit="m/s") + check_range(head_wind, "head_wind", unit="m/s")
    return 0.5 * drag_coefficient * air_density * frontal_area * va * np.abs(va)


@quantities("speed", "head_wind", "road_load_a", "road_load_b", "road_load_c", "grade")
def road_load(
    speed: ArrayLike,
    road_load_a: float,
    road_load_b: float,
    road_load_c: float,
    grade: ArrayLike = 0.0,
    head_wind: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Coast-down road load as (rolling part A·cos α + B·v, air part C·v²), N; with a head
    wind w (m/s) the air part is C·(v + w)·|v + w| (A and B are taken as not aerodynamic).

    On flat ground A + B·v + C·v² is what a coast-down test measures (SAE J2263, EPA test car
    list: rolling, air and drivetrain drag together). On a grade A is taken as rolling
    resistance and scales with the normal force, cos α, like r0·FG·cos α of seed §2.2.2; B·v and
    C·v² do not (a documented modelling choice: at the grades of roads cos α > 0.98, so the
    choice moves the force by under 2 % of A). The ledger books A·cos α + B·v as rolling and
    C·v² as air resistance; the kernels use the same law (:func:`tractive.physics.step.resistance`).
    """
    v = np.asarray(speed, dtype=float)
    cos_a, _ = _angle(grade)
    va = v + head_wind
    return road_load_a * cos_a + road_load_b * v, road_load_c * va * np.abs(va)


@quantities("total_mass", "grade")
def gravity_force(total_mass: float, grade: ArrayLike) -> np.ndarray:
    """Fgrav = Mtot·g·sin α, N (seed §2.2.1); negative downhill."""
    _at_least_0(total_mass=(total_mass, "kg"))
    _, sin_a = _angle(grade)
    return total_mass * STANDARD_GRAVITY * sin_a


# ---- the same for a Vehicle -----------------------------------------------------------------
@quantities("speed")
def transmission_efficiency(vehicle: Vehicle, speed: ArrayLike) -> np.ndarray:
    """ηT(v) from the vehicle's transmission stages (Fig. 2.3's step at 20 km/h)."""
    v = np.asarray(speed, dtype=float)
    sv, se = vehicle.stage_arrays()
    i = np.searchsorted(sv, v, side="right") - 1
    return se[np.clip(i, 0, None)]


COASTING = "resistances (coasting downhill)"
"""The limit of an equilibrium speed where the vehicle has no traction left (an effort curve
that ends, downhill): the resistances alone balance the grade (before, "effort curve" was
named at a tram's 322 km/h on -5 %, found by a new user's trial)."""

LIMITS = ("power", "motor force", "effort curve", "adhesion", "battery")
"""The traction limits of :func:`traction_limit_parts`, in the order of its columns."""


def _packed(vehicle: Vehicle) -> Any:
    """The vehicle's VEHICLE record (packed once per vehicle): the propulsion limits as the
    trip kernels take them."""
    from tractive.physics.records import pack_vehicle  # the one packing module

    return pack_vehicle(vehicle).params[0]


def _propulsion_power(vehicle: Vehicle, steady: bool = True) -> float:
    """The propulsion power P (W) of the steady-state limits: the kernels' (Pmax; an engine
    car's engine power less the auxiliaries, at most Pmax; a series hybrid's motor), and for
    a parallel hybrid its engine's less the auxiliaries: its charge-sustaining energy
    management leaves the battery nothing to give on balance (the motor's boost lasts as long
    as a small battery does)."""
    p = _packed(vehicle)
    if steady and int(p["hy_mode"]) == 2:
        return float(p["fc_pmax"]) - float(p["paux"])
    return float(p["pmax"])  # (transient: a parallel hybrid's motor and engine together)


@quantities("speed")
def battery_force_limit(vehicle: Vehicle, speed: ArrayLike, steady: bool = True) -> np.ndarray:
    """The motor-side force the battery can feed at a steady speed v (m/s), N (inf without an
    electric powertrain and for a parallel hybrid, whose engine drives the shaft): the drive's
    input F·v + Ploss(F, v) within the battery's discharge limit min(Pdis, Voc²/(4R)) at its
    initial state of charge (0 when empty; at steady state 0 for a series hybrid, which
    sustains its charge from the generator's ηgen·Pe), plus a hybrid's engine power on the
    bus (series ηgen·Pe, parallel Pe; ``steady=False``: the battery's boost too, as at full
    throttle), less the auxiliaries; the kernels' electric limit
    (``drive._kernel_common.electric_limits``) at a constant speed."""
    p = _packed(vehicle)
    v = np.asarray(speed, dtype=float)
    mode = int(p["hy_mode"])
    if not p["ev_on"] or (steady and mode == 2):
        return np.full(v.shape, np.inf)
    soc, r = float(p["bat_soc0"]), float(p["bat_r"])
    voc = float(vehicle.battery.ocv(soc))  # type: ignore[union-attr]
    boost = soc > 0.0 and (mode == 0 or not steady)  # a hybrid's battery: while it lasts
    pb = min(float(p["bat_pdis"]), voc * voc / (4.0 * r)) if boost else 0.0
    pe = float(p["fc_pmax"])
    # the rule of the kernels' generator_power (drive._kernel_hybrid), which takes the
    # compiled namedtuples: spelt out here over the record's fields
    pgen = float(p["hy_eta_gen"]) * pe if mode == 1 else (pe if mode == 2 else 0.0)
    rest = pb + pgen - float(p["paux"])
    if int(p["ev_kind"]) == 0:  # the loss model: the root of c_cu·F² + v·F = rest − c_fe·v − P0
        c_cu = float(p["ev_c_cu"])
        room = rest - float(p["ev_c_fe"]) * v - float(p["ev_p0"])
        with np.errstate(divide="ignore", invalid="ignore"):
            fm = np.where(room > 0.0, 2.0 * room / (v + np.sqrt(v * v + 4.0 * c_cu * room)), 0.0)
        return np.asarray(fm, dtype=float)
    drive, pref = vehicle.electric_drive, float(p["ev_pref"])  # a map: bisection on F
    lo, hi = np.zeros(v.shape), np.full(v.shape, 1e7)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        ok = mid * v + drive.loss(mid, v, pref) <= rest  # type: ignore[union-attr]
        lo, hi = np.where(ok, mid, lo), np.where(ok, hi, mid)
    return lo


@quantities("speed", "grade")
def traction_limit_parts(
    vehicle: Vehicle, speed: ArrayLike, grade: ArrayLike = 0.0, steady: bool = True
) -> dict[str, np.ndarray]:
    """Each limit of the traction force at speed v on a grade, N (inf where it does not apply):
    ``power`` ηT(v)·P/v (seed §2.2.1) with the steady propulsion power P (Pmax; an engine
    car's engine power less the auxiliaries, at most Pmax; a parallel hybrid's engine less
    the auxiliaries: :func:`_propulsion_power`), ``motor force`` the drive-line limit
    ``max_tractive_force`` (and an electric drive's ``max_force`` and a map's torque limit),
    ``effort curve`` the tabulated tractive effort, ``adhesion`` μ(v) × the driven-axle load
    (:func:`tractive.physics.adhesion.adhesion_force`), ``battery`` ηT·:func:`battery_force_limit`
    (the battery's discharge limit at its initial state of charge). ``steady`` (default): a
    hybrid's sustained limits (vmax, the steepest grade); False: the transient ones of full
    throttle, motor boost included (the acceleration bands)."""
    v = np.asarray(speed, dtype=float)
    shape = np.broadcast_shapes(v.shape, np.shape(grade))
    eta = transmission_efficiency(vehicle, v)
    power = traction_force(v, _propulsion_power(vehicle, steady), eta)
    fm = np.full(v.shape, motor_force_limit_of(vehicle.max_tractive_force))
    drive = getattr(vehicle, "electric_drive", None)
    if drive is not None and vehicle.battery is not None:  # the kernels cap at these too
        if drive.max_force is not None:
            fm = np.minimum(fm, drive.max_force)
        fm = np.minimum(fm, eta * drive.force_limit(v))
    cv, cf = vehicle.curve_arrays()
    curve = np.interp(v, cv, cf) if cv.size else np.full(v.shape, np.inf)
    adhesion = adhesion_force(vehicle.adhesion, vehicle.total_mass, v, grade)
    battery = eta * battery_force_limit(vehicle, v, steady)
    parts = (power, fm, curve, adhesion, battery)
    return {k: np.broadcast_to(x, shape).astype(float) for k, x in zip(LIMITS, parts, strict=True)}


def limit_names(vehicle: Vehicle, steady: bool = True) -> tuple[str, ...]:
    """The names of the traction limits of ``vehicle``, in the order of :data:`LIMITS`: a
    series hybrid's steady electric supply is the engine's generator, not its battery."""
    if steady and vehicle.hybrid == "series":
        return (*LIMITS[:-1], "engine (generator)")
    return LIMITS


@quantities("speed", "grade")
def binding_limit(
    vehicle: Vehicle, speed: ArrayLike, grade: ArrayLike = 0.0, steady: bool = True
) -> Any:
    """The name of the traction limit that binds at speed v on a grade (one of :data:`LIMITS`;
    the first of equal ones; a series hybrid's ``battery`` part is named "engine
    (generator)"): a string for scalars, an array of strings otherwise."""
    parts = traction_limit_parts(vehicle, speed, grade, steady)
    which = np.argmin(np.stack(list(parts.values())), axis=0)
    names = limit_names(vehicle, steady)
    if np.ndim(which) == 0:
        return names[int(which)]
    return np.array(names, dtype=object)[which]


@quantities("speed", "grade")
def vehicle_traction_force(
    vehicle: Vehicle, speed: ArrayLike, grade: ArrayLike = 0.0
) -> np.ndarray:
    """Maximum traction force of ``vehicle`` at speed v on a grade, N: the least of
    :func:`traction_limit_parts` (power, motor force, effort curve, adhesion)."""
    parts = traction_limit_parts(vehicle, speed, grade)
    return np.minimum.reduce(list(parts.values()))


@quantities("speed", "grade", "head_wind")
def resistance_parts(
    vehicle: Vehicle, speed: ArrayLike, grade: ArrayLike = 0.0, head_wind: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """(Froll, Fair) of ``vehicle`` at speed v on grade with a head wind, N: from r0, k, cx, S
    (seed §2.2.2), or from the coast-down coefficients A, B, C (:func:`road_load`) when the
    vehicle gives them."""
    abc = vehicle.road_load_coefficients  # coast-down or Davis coefficients
    if abc is not None:
        return road_load(speed, *abc, grade, head_wind)
    froll = rolling_resistance(
        speed,
        vehicle.total_mass,
        vehicle.rolling_coefficient,
        vehicle.rolling_coefficient_quadratic,
        grade,
    )
    return froll, air_drag(
        speed, vehicle.drag_coefficient, vehicle.frontal_area, vehicle.air_density, head_wind
    )


@quantities("speed", "grade")
def vehicle_resistance(vehicle: Vehicle, speed: ArrayLike, grade: ArrayLike = 0.0) -> np.ndarray:
    """FR = Froll + Fair of ``vehicle`` at speed v on grade, N (:func:`resistance_parts`)."""
    froll, fair = resistance_parts(vehicle, speed, grade)
    return froll + fair


@quantities("speed", "grade")
def net_force(vehicle: Vehicle, speed: ArrayLike, grade: ArrayLike = 0.0) -> np.ndarray:
    """FT(v) − FR(v) − Fgrav at full traction, N (left side of seed Eq. 2.2)."""
    return (
        vehicle_traction_force(vehicle, speed, grade)
        - vehicle_resistance(vehicle, speed, grade)
        - gravity_force(vehicle.total_mass, grade)
    )


def _start_margin(vehicle: Vehicle, alpha: float) -> float:
    """Traction at rest minus rolling resistance and gravity on the grade angle alpha, N."""
    grade = np.tan(alpha)
    froll, _ = resistance_parts(vehicle, 0.0, grade)
    fgrav = gravity_force(vehicle.total_mass, grade)
    return float(vehicle_traction_force(vehicle, 0.0, grade) - froll - fgrav)


def max_grade(vehicle: Vehicle, *, with_limit: bool = False) -> Any:
    """Steepest grade (tan α) the vehicle can start on: FT(0, α) = Froll(0, α) + Fgrav(α).

    The traction at rest is the least of the motor force, the effort curve and the adhesion
    limit (which falls with cos α). ``with_limit=True`` returns ``(grade, limit)`` with the
    name of the limit that binds there (:data:`LIMITS`). 0 when it cannot start on the flat,
    inf when no grade stops it."""
    from scipy.optimize import brentq  # here: scipy.optimize takes 0.4 s to import

    top = 0.5 * np.pi * (1.0 - 1e-9)
    if _start_margin(vehicle, 0.0) <= 0.0:
        alpha = 0.0
    elif _start_margin(vehicle, top) >= 0.0:
        alpha = np.inf
    else:
        alpha = brentq(lambda a: _start_margin(vehicle, a), 0.0, top, xtol=1e-14, rtol=1e-13)
    grade = float(np.tan(alpha)) if np.isfinite(alpha) else float("inf")
    if not with_limit:
        return grade
    limit = binding_limit(vehicle, 0.0, grade if np.isfinite(grade) else 1e9)
    return grade, limit


def _equilibrium_one(vehicle: Vehicle, grade: float, vmax_search: float) -> float:
    from scipy.optimize import brentq

    def f(v: float) -> float:
        return float(net_force(vehicle, v, grade))

    if f(0.0) <= 0.0:
        return float("nan")
    grid = np.concatenate([np.linspace(1e-6, 5.0, 51), np.geomspace(5.0, vmax_search, 200)[1:]])
    vals = net_force(vehicle, grid, grade)
    neg = np.nonzero(vals <= 0.0)[0]
    if neg.size == 0:
        return float("inf")
    j = int(neg[0])
    lo = 0.0 if j == 0 else float(grid[j - 1])
    hi = float(grid[j])
    if f(lo) > 0 and f(hi) <= 0:
        # a drop of FT at a stage change can make FT jump: the root may sit at a jump
        try:
            return float(brentq(f, lo, hi, xtol=1e-10, rtol=1e-12))
        except ValueError:  # pragma: no cover - sign checked above
            return hi
    return hi


@quantities("grade")
def equilibrium_speed(
    vehicle: Vehicle,
    grade: ArrayLike = 0.0,
    *,
    cap_at_line_speed: bool = False,
    on_infeasible: Literal["raise", "zero"] = "raise",
    with_limit: bool = False,
) -> Any:
    """Maximum (equilibrium) speed on a grade: FT(vmax) = FR(vmax) + Fgrav, m/s (seed §2.2.3).

    The speed the vehicle reaches from standstill at full traction: the first speed where the net
    force stops being positive. ``cap_at_line_speed`` limits it to VL. Returns a float for a scalar
    grade, an array otherwise. A grade the vehicle cannot climb raises
    :class:`~tractive.errors.InfeasibleError` (or gives 0 with ``on_infeasible="zero"``). With no
    resistance growing with speed the result can be ``inf``. ``with_limit=True`` returns
    ``(speed, limit)``: the name of the traction limit that binds at that speed
    (:data:`LIMITS`), ``"line speed"`` where VL caps it, ``"none"`` for an infinite speed and
    ``"cannot start"`` for an infeasible grade.
    """
    g = check_grade(grade)  # the one grade range of routes, cycles and the CLI
    out = np.array([_equilibrium_one(vehicle, float(x), 1000.0) for x in g.reshape(-1)])
    bad = np.isnan(out)
    if np.any(bad):
        if on_infeasible == "raise":
            gb = float(g.reshape(-1)[np.argmax(bad)])
            raise InfeasibleError(
                f"grade: {vehicle.name} cannot climb {gb * 100:.1f} % (steepest grade it can "
                f"start on: {max_grade(vehicle) * 100:.1f} %)"
            )
        out[bad] = 0.0
    flat = g.reshape(-1)
    limits = np.array(
        [
            "cannot start"
            if x <= 0
            else "none"
            if not np.isfinite(x)
            else COASTING
            if vehicle_traction_force(vehicle, x, gr) <= 0.0
            else binding_limit(vehicle, x, gr)
            for x, gr in zip(out, flat, strict=True)
        ],
        dtype=object,
    )
    if cap_at_line_speed:
        limits[out >= vehicle.line_speed] = "line speed"
        out = np.minimum(out, vehicle.line_speed)
    out = out.reshape(g.shape)
    limits = limits.reshape(g.shape)
    speed = float(out) if out.ndim == 0 else out
    if not with_limit:
        return speed
    return speed, (str(limits) if limits.ndim == 0 else limits)


@dataclass(frozen=True)
class ForceDiagram:
    """Data of seed Fig. 2.3: FT(v) and FR(v) + Fgrav for several grades, and their crossings.

    ``table`` (long format): speed_mps, speed_kmh, grade, traction_force_n, resistance_n,
    gravity_force_n, total_resistance_n. ``equilibria``: grade, equilibrium_speed_mps/kmh,
    feasible, and the net force reserve at VL. Plot it with
    :func:`tractive.plots.plot_force_diagram`.
    """

    vehicle: Vehicle
    table: pd.DataFrame
    equilibria: pd.DataFrame


@quantities("grades", "speeds")
def force_diagram(
    vehicle: Vehicle, grades: ArrayLike = (0.0, 0.05, 0.10, 0.18), speeds: ArrayLike | None = None
) -> ForceDiagram:
    """Traction and resistance-plus-gravity forces over speed for several grades (Fig. 2.3)."""
    # checked before any force is computed (an infinite grade gave a NumPy warning first)
    g = np.atleast_1d(check_grade(grades, "grades"))
    v = (
        np.linspace(0.0, vehicle.line_speed * 1.15, 300)
        if speeds is None
        else np.asarray(speeds, dtype=float)
    )
    rows = []
    for gr in g:
        ft = vehicle_traction_force(vehicle, v, gr)  # adhesion falls with cos α
        fr = vehicle_resistance(vehicle, v, gr)
        fgv = np.broadcast_to(gravity_force(vehicle.total_mass, gr), v.shape)
        rows.append(
            pd.DataFrame(
                {
                    "speed_mps": v,
                    "speed_kmh": v * 3.6,
                    "grade_fraction": gr,
                    "traction_force_n": ft,
                    "resistance_n": fr,
                    "gravity_force_n": fgv,
                    "total_resistance_n": fr + fgv,
                }
            )
        )
    veq = equilibrium_speed(vehicle, g, on_infeasible="zero")
    eq = pd.DataFrame(
        {
            "grade_fraction": g,
            "equilibrium_speed_mps": veq,
            "equilibrium_speed_kmh": veq * 3.6,
            "feasible": veq > 0,
            "capped_speed_kmh": np.minimum(veq, vehicle.line_speed) * 3.6,
        }
    )
    return ForceDiagram(vehicle=vehicle, table=pd.concat(rows, ignore_index=True), equilibria=eq)
