"""The named records of the trip kernels, and the ONE module that packs descriptions into them.

Every kernel argument is a name: numba structured arrays (record dtypes) whose fields are read
as ``rec["field"]`` in compiled and in pure-Python code alike. Records:

* :data:`VEHICLE` (one row per vehicle: physics and driver parameters), with its tables
  :data:`STAGE` (transmission stages) and :data:`CURVE` (tabulated tractive effort), and the
  motor maps (:data:`tractive.physics.motor_map.MOTOR`) of the fleet (one row per map, row 0
  none; a vehicle's ``ev_map``);
* :data:`DRIVER` (options of the route driver and the position-update scheme);
* the line: :data:`GRADE`, :data:`LIMIT` and :data:`STOP` segments; the cycle: :data:`SAMPLE`;
* :data:`RUN` (the state of one run), :data:`LEDGER` (energy ledger, J) and :data:`PHASE`
  (per-phase accumulators, one row per phase code ``PH_*``);
* :data:`TRAJ` (one recorded step).

One packing function per description type (:func:`pack_vehicle` / :func:`pack_vehicles`,
:func:`pack_driver`, :func:`pack_route`, :func:`pack_cycle`); results are unpacked by
:mod:`tractive.drive.result`. The trips, cycles, batches and the microsimulation all pack
their vehicles and routes here. The positions of fields in the float views of the all-float
records (``S_*``, ``L_*``, ``A_*``, ``R_*``, used by the result tables) are defined here only.
"""

from __future__ import annotations

import weakref
from collections.abc import Mapping, Sequence
from functools import lru_cache
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from tractive.physics.adhesion import ADHESION_KEYS, limit_per_weight
from tractive.physics.curves import curve_coefficient
from tractive.physics.engine import ENGINE_FIELDS, ENGINE_LEDGER, pack_engine
from tractive.physics.powertrain import NOCV, pack_electric
from tractive.physics.vehicle import equivalent_mass_of, motor_force_limit_of, total_mass_of

if TYPE_CHECKING:
    from tractive.drive.cycles import DriveCycle
    from tractive.drive.options import DriverOptions
    from tractive.drive.route import Route
    from tractive.physics.vehicle import Vehicle

F8 = np.float64
VEHICLE = np.dtype(
    [
        ("mtot", F8),  # total mass Mtot, kg
        ("me", F8),  # equivalent mass ME, kg
        ("inv_me", F8),  # 1/ME, 1/kg
        ("pmax", F8),  # max motor power Pmax, W
        ("fmax", F8),  # motor force limit FM at the wheel, N (inf: none)
        ("p_rise", F8),  # power rise limit 1/τ, 1/s (0: none), and its floor, share of pmax:
        ("p_floor", F8),  # output power <= max(the step before's + p_rise·pmax·Δt, p_floor·pmax)
        ("curve_k", F8),  # 1: curve resistance applies (rail), 0: not (road)
        ("adh_share", F8),  # static share of the weight on the driven axles
        ("adh_x", F8),  # weight transfer ±h/L (front +, rear −, all wheels 0)
        ("adh_mu0", F8),  # adhesion μ(v) = mu0 + mu1/(v + mu2)
        ("adh_mu1", F8),  # m/s (0: constant μ)
        ("adh_mu2", F8),  # m/s
        ("adh_k", F8),  # constant μ: the limit per unit weight μ·s/(1 + x·μ) (or μ), N/N
        ("r0", F8),  # rolling coefficient r0
        ("k", F8),  # quadratic rolling coefficient k, s²/m²
        ("drag", F8),  # ½·ρ·cx·S, or the coast-down C, kg/m
        ("road_a", F8),  # coast-down A, N (held as A·cos α; 0 without A, B, C)
        ("road_b", F8),  # coast-down B, N·s/m (0 without A, B, C)
        ("paux", F8),  # auxiliary power, W
        ("vl", F8),  # line speed VL, m/s
        ("acc", F8),  # driver acceleration, m/s²
        ("dec", F8),  # driver service deceleration, m/s²
        ("jerk", F8),  # driver jerk limit, m/s³
        ("emerg", F8),  # emergency deceleration aE, m/s²
        ("regen_share", F8),  # share of the braking force done electrically
        ("eta_rec", F8),  # regeneration efficiency ηrec
        ("nstage", np.int64),  # rows of the stage table in use
        ("ncurve", np.int64),  # rows of the effort curve in use (0: none)
        # electric powertrain (tractive.physics.powertrain; ev_on = 0: the constant chain)
        ("ev_on", np.int64),  # 1: drive losses, battery current and SOC are computed
        ("ev_kind", np.int64),  # drive model: 0 the loss model, 1 speed × torque map, 2 power map
        ("ev_map", np.int64),  # row of the drive's map in the MOTOR records (0: none)
        ("ev_pref", F8),  # reference power Pmax of a power-fraction map, W
        ("ev_c_cu", F8),  # copper-loss coefficient c_cu of Ploss = c_cu·F² + c_fe·v + P0, W/N²
        ("ev_c_fe", F8),  # iron-loss coefficient c_fe, W·s/m
        ("ev_p0", F8),  # fixed loss P0, W
        ("ev_fmot", F8),  # motor force limit at the wheel (both quadrants), N (inf: none)
        ("ev_pregen", F8),  # regeneration power limit at the motor shaft, W
        ("ev_fade", F8),  # regeneration fades linearly to 0 below this speed, m/s
        # the inverter's part of the drive loss: s·y/(s·y + a_cu·y² + a_fe·x^1.5), y = F/Fb,
        # x = v/vb (powertrain.INVERTER_SPLIT), as k_f·F/(k_f·F + k_cu·F² + a_fe·x^1.5)
        ("ev_inv_f", F8),  # k_f = s_inv/Fb, 1/N (0: no inverter part)
        ("ev_inv_cu", F8),  # k_cu = a_cu/Fb², 1/N²
        ("ev_inv_fe", F8),  # a_fe
        ("ev_inv_v", F8),  # 1/vb, s/m
        ("bat_q", F8),  # battery charge Q = capacity/Vnom, C
        ("bat_r", F8),  # internal resistance R, Ω
        ("bat_pdis", F8),  # discharge power limit at the terminals, W (inf: none)
        ("bat_pchg", F8),  # charge power limit at the terminals, W (inf: none)
        ("bat_soc0", F8),  # initial state of charge
        ("bat_eta_ch", F8),  # charger efficiency, wall to battery (1 without a battery)
        ("nocv", np.int64),  # points of the OCV table in use
        ("ocv_soc", F8, (NOCV,)),  # OCV table: state of charge (increasing)
        ("ocv_v", F8, (NOCV,)),  # OCV table: pack open-circuit voltage Voc, V
        *ENGINE_FIELDS,  # combustion engine (fc_on = 0: none; tractive.physics.engine)
    ],
    align=True,
)
"""One vehicle with its driver (seed §2.1): SI floats; the electric powertrain's fields are
zero (``ev_on`` = 0) for a vehicle without ``electric_drive`` and ``battery``."""
STAGE = np.dtype([("v", F8), ("eta", F8)], align=True)
"""A transmission stage: start speed (m/s) and efficiency ηT."""
CURVE = np.dtype([("v", F8), ("f", F8)], align=True)
"""A point of the tractive effort curve: speed (m/s) and force (N)."""
DRIVER = np.dtype(
    [
        ("coast_dist", F8),  # coast when the next stop is closer than this, m (0 = never)
        ("coast_min", F8),  # stop coasting below this share of the target speed
        ("euler", np.bool_),  # the seed's explicit Euler position update
        ("max_time", F8),  # give up after this time, s
        ("wind", F8),  # head wind, m/s (negative: tail wind)
    ],
    align=True,
)
"""Options of the route driver."""
GRADE = np.dtype([("pos", F8), ("grade", F8), ("cos", F8), ("sin", F8), ("curve", F8)], align=True)
"""A segment of constant grade and curvature: start position (m), grade tan α, cos α, sin α and
the specific curve resistance w(R) (N/N, :func:`tractive.physics.curves.curve_coefficient`)."""
LIMIT = np.dtype([("pos", F8), ("v", F8)], align=True)
"""A speed-limit segment: start position (m) and limit (m/s)."""
STOP = np.dtype([("pos", F8), ("dwell", F8)], align=True)
"""A stop the vehicle brakes for: position (m) and dwell time (s)."""
SAMPLE = np.dtype([("t", F8), ("v", F8), ("grade", F8), ("cos", F8), ("sin", F8)], align=True)
"""A drive-cycle sample: time from the start (s), speed (m/s), grade tan α, cos α, sin α."""
RUN = np.dtype(
    [
        ("t", F8),  # time, s
        ("s", F8),  # position, m
        ("v", F8),  # speed, m/s
        ("a", F8),  # acceleration of the last step, m/s²
        ("stop", np.int64),  # route: index of the next stop
        ("dwell", F8),  # route: remaining dwell time, s (> 0 while dwelling)
        ("grade_index", np.int64),  # route: grade segment of the position
        ("limit_index", np.int64),  # route: limit segment of the position
        ("sample", np.int64),  # cycle: the sample at or before the time
        ("latch", np.int64),  # route: 0 none, 1 braking for the stop, 2 for a lower limit
        ("latch_pos", F8),  # route: position of the latched braking target, m
        ("done", np.bool_),
        ("status", np.int64),  # STATUS_*
        ("vmax", F8),  # largest speed, m/s
        ("stop_error", F8),  # route: largest |stop position error|, m
        ("stall_pos", F8),  # route: where the vehicle stalled, m
        ("coasting", np.bool_),  # route: coasting in the last step
        ("v0", F8),  # speed at start, m/s
        ("h", F8),  # elevation gained so far, m (h − h_start)
        ("missed", np.int64),  # cycle: steps that ended off the trace (by more than TRACE_TOL)
        ("deficit", F8),  # cycle: largest trace speed − vehicle speed at a step's end, m/s
        ("soc", F8),  # electric powertrain: state of charge (0 without one)
        ("peak_traction", F8),  # largest traction power at the wheel FT·ds/dt of a step, W
        ("peak_battery", F8),  # largest battery terminal power of a step (>= 0; 0 without one), W
        ("overspeed", F8),  # route: largest speed − speed limit at a step's start (>= 0), m/s
        ("p_out", F8),  # trips: traction power at the drive's output FT·v̄/ηT of the last step, W
    ],
    align=True,
)
"""The state of one run. ``peak_traction`` and ``peak_battery`` are running maxima from 0
(the power of a trip's initial row): the largest of the per-step series ``traction_power_w``
(FT·v̄, v̄ = ds/dt the step's mean speed) and ``battery_power_w`` of a recorded trip."""
LEDGER = np.dtype(
    [
        ("traction", F8),  # WT, work of traction at the wheel, J
        ("motor", F8),  # WM = Σ FT·ds/ηT, J
        ("roll", F8),  # rolling resistance, J
        ("air", F8),  # air drag, J
        ("brake", F8),  # WB, friction brakes, J
        ("ebrake", F8),  # electric (regenerative) braking at the wheel, J
        ("regen", F8),  # Wrec = ηrec·electric braking, J
        ("grav", F8),  # work against gravity = potential energy Mtot·g·Δh, J
        ("aux", F8),  # Waux, J
        # electric powertrain (0 without one); regen is then the energy returned to the DC bus
        ("drive_loss", F8),  # motor + inverter losses (both), traction and regeneration, J
        ("inverter_loss", F8),  # the inverter's part of drive_loss, J (the motor's: the rest)
        ("gear_regen", F8),  # transmission loss of regeneration, (1 − ηT)·electric braking, J
        ("battery", F8),  # energy out of the battery terminals (net), J
        ("battery_loss", F8),  # R·I² losses in the battery, J
        ("cells", F8),  # energy drawn from the cells ∫ Voc·I dt, J
        *ENGINE_LEDGER,  # combustion engine: fuel burnt (LHV), engine loss, J (0 without one)
    ],
    align=True,
)
"""The energy ledger of one run (seed §2.4), J."""
PHASE = np.dtype(
    [
        ("time", F8),  # s
        ("dist", F8),  # m
        ("traction", F8),  # J
        ("motor", F8),  # J
        ("friction", F8),  # rolling + air, J
        ("brake", F8),  # friction + electric braking, J
        ("aux", F8),  # J
    ],
    align=True,
)
"""Time, distance and works of one phase of a run."""
TRAJ = np.dtype(
    [
        (name, F8)
        for name in (
            "t", "s", "v", "a", "j", "phase", "ft", "fb", "feb", "froll", "fair", "fgrav",
            "grade", "vlim", "eta",
            "feas",  # 1 if the step did what was asked (cycle: followed the trace)
            "vtarget",
            "soc",  # electric powertrain: state of charge at the end (0 without one)
            "pbat",  # electric powertrain: battery terminal power over the step, W
            "pfuel", "weng",  # combustion engine: fuel power (W), engine speed (rad/s, gears)
            "prec",  # regenerated power to storage over the step (the ledger's regen), W
        )
    ],
    align=True,
)  # fmt: skip
"""One recorded step: the state at its end, the forces held over it (SI)."""

# ---- codes -------------------------------------------------------------------------------------
PH_ACCEL, PH_CRUISE, PH_COAST, PH_BRAKE, PH_DWELL = range(5)
NPHASE = 5
STATUS_OK = 0
STATUS_STALLED = 1  # route: cannot climb a grade (cannot start against it)
STATUS_TIMEOUT = 2  # route: the end not reached within max_time
STATUS_OVERRUN = 3  # route: stopped more than 0.5 m beyond a stop
STATUS_TRACE_MISSED = 4  # cycle: at least one step ended off the trace
STATUS_OVER_LIMIT = 5  # route: above a limit by > OVERSPEED_TOL (one it could not brake for)
STATUS_BATTERY_EMPTY = 6  # electric powertrain: the state of charge went below SOC_FLOOR
SOC_FLOOR = -1e-4  # a draining step's own resistive loss overshoots 0 by up to about 3e-5
OVERSPEED_TOL = 0.1  # m/s (0.36 km/h); the driver meets every limit it can brake for
TRACE_TOL = 2.0 * 0.44704
"""m/s: a cycle step is followed when |v − v_trace| <= this at its end: the EPA's drive-trace
tolerance of 2 mi/h (40 CFR 86.115-78(b)(1), 1066.425(b))."""

# ---- positions of the fields in the float views of the all-float records --------------------
(L_TRACTION, L_MOTOR, L_ROLL, L_AIR, L_BRAKE, L_EBRAKE, L_REGEN, L_GRAV, L_AUX, L_DLOSS,
 L_INVLOSS, L_GEAR_REGEN, L_BATTERY, L_BLOSS, L_CELLS, L_FUEL, L_ELOSS, L_GEN, L_GLOSS,
 L_SHAFT) = range(20)  # fmt: skip
NLEDGER = len(LEDGER.names or ())
assert (LEDGER.names or ())[L_SHAFT] == "engine_shaft" and NLEDGER == 20
A_TIME, A_DIST, A_TRACTION, A_MOTOR, A_FRICTION, A_BRAKE, A_AUX = range(7)
NACC = len(PHASE.names or ())
(R_T, R_S, R_V, R_A, R_J, R_PHASE, R_FT, R_FB, R_FEB, R_FROLL, R_FAIR, R_FGRAV, R_GRADE,
 R_VLIM, R_ETA, R_FEAS, R_VTARGET, R_SOC, R_PBAT, R_PFUEL, R_WENG, R_PREC) = range(22)  # fmt: skip
NREC = len(TRAJ.names or ())
assert (TRAJ.names or ())[R_PREC] == "prec" and NREC == 22
_RUN_NAMES: tuple[str, ...] = RUN.names or ()
S_T, S_S, S_V, S_A = (_RUN_NAMES.index(n) for n in ("t", "s", "v", "a"))
S_STATUS, S_VMAX, S_MISSED, S_DEFICIT, S_H, S_STOPERR, S_STALLPOS, S_V0, S_DONE = (
    _RUN_NAMES.index(n)
    for n in ("status", "vmax", "missed", "deficit", "h", "stop_error", "stall_pos", "v0", "done")
)
"""Positions of RUN fields (``trip.state[S_H]``)."""


def as_floats(records: np.ndarray, width: int) -> np.ndarray:
    """An all-float record array as a float array with a last axis of ``width`` (no copy)."""
    return records.view(F8).reshape((*records.shape, width))


# ---- vehicles ----------------------------------------------------------------------------------
class VehicleRecord(NamedTuple):
    """Packed vehicles: parameters (n,) VEHICLE, stages (n, ks) STAGE, curve (n, kc) CURVE,
    motor maps (m,) MOTOR (m >= 1: row 0 is no map; rows are shared by the variants of one
    vehicle, not repeated)."""

    params: np.ndarray
    stages: np.ndarray
    curve: np.ndarray
    motors: np.ndarray


def _columns(fields: Mapping[str, Any]) -> dict[str, Any]:
    """The VEHICLE fields (scalars or arrays) from vehicle fields (seed §2.1, §2.2)."""

    def col(name: str) -> Any:
        value = fields[name]
        return float(value) if np.ndim(value) == 0 else np.asarray(value, dtype=float)

    mtot = total_mass_of(
        col("empty_mass"), col("passengers"), col("passenger_mass"), col("cargo_mass")
    )
    me = equivalent_mass_of(mtot, col("rotating_mass_factor"))
    fm = fields.get("max_tractive_force")
    fmax = motor_force_limit_of(None if fm is None else np.asarray(fm, dtype=object))
    scale = 0.5 + 0.5 * col("aggressiveness")
    tau = np.maximum(_floats(fields.get("power_rise_time")), 1e-9)  # NaN: None; 1 ns: no limit
    res = _resistance_columns(fields, col, mtot)
    return {
        "mtot": mtot,
        "me": me,
        "inv_me": 1.0 / me,
        "pmax": col("max_power"),
        "fmax": fmax,
        "p_rise": 1.0 / np.where(np.isfinite(tau), tau, np.inf),
        "p_floor": col("power_rise_floor"),
        "curve_k": col("curve_k"),
        **{key: col(key) for key in ADHESION_KEYS},
        "adh_k": limit_per_weight(col("adh_mu0"), col("adh_share"), col("adh_x")),
        **res,
        "paux": col("auxiliary_power"),
        "vl": col("line_speed"),
        "acc": col("comfort_acceleration") * scale,
        "dec": col("service_deceleration") * scale,
        "jerk": col("comfort_jerk") * scale,
        "emerg": col("emergency_deceleration"),
        "regen_share": col("regeneration_share"),
        "eta_rec": col("regeneration_efficiency"),
    }


def _resistance_columns(fields: Mapping[str, Any], col: Any, mtot: Any) -> dict[str, Any]:
    """r0, k, drag, road_a, road_b: from r0, k, cx, S, ρ (road_a = road_b = 0), or, per row
    where the coast-down A, B, C are given (not None / NaN), from them: r0 = k = 0, drag = C
    (:func:`tractive.physics.forces.road_load`), or, per row where Davis coefficients are
    given, A = a_m·Mtot + a_axle·axles, B = b_m·Mtot, C = c (:func:`davis_road_load`)."""
    out = {
        "r0": col("rolling_coefficient"),
        "k": col("rolling_coefficient_quadratic"),
        "drag": 0.5 * col("air_density") * col("drag_coefficient") * col("frontal_area"),
        "road_a": 0.0,
        "road_b": 0.0,
    }
    abc = _floats(fields.get("road_load_a"))
    davis = [_floats(fields.get(k)) for k in ("davis_a_per_mass", "davis_a_per_axle",
                                              "davis_b_per_mass", "davis_c")]  # fmt: skip
    davis_given = np.any([np.isfinite(x) for x in davis], axis=0)
    if np.any(davis_given):
        am, aax, bm, c = (np.where(np.isfinite(x), x, 0.0) for x in davis)
        n_ax = np.where(
            np.isfinite(_floats(fields.get("axles"))), _floats(fields.get("axles")), 0.0
        )
        a_davis = am * mtot + aax * n_ax
        abc = np.where(davis_given, a_davis, abc)
        b = np.where(davis_given, bm * mtot, _floats(fields.get("road_load_b")))
        c = np.where(davis_given, c, _floats(fields.get("road_load_c")))
    elif not np.any(np.isfinite(abc)):
        return out
    else:
        b = _floats(fields["road_load_b"])
        c = _floats(fields["road_load_c"])
    given = np.isfinite(abc)
    for key, value in (
        ("r0", 0.0),
        ("k", 0.0),
        ("drag", c),
        ("road_a", abc),
        ("road_b", b),
    ):
        mixed = np.where(given, value, out[key])
        out[key] = float(mixed) if mixed.ndim == 0 else mixed
    return out


def _floats(value: Any) -> np.ndarray:
    """A field's value(s) as floats, None as NaN (an absent or unset optional field)."""
    if value is None:
        return np.asarray(np.nan)
    if isinstance(value, float | int) or (
        isinstance(value, np.ndarray) and value.dtype.kind in "fi"
    ):
        return np.asarray(value, dtype=float)
    arr = np.asarray(value, dtype=object)
    absent = np.vectorize(lambda x: x is None, otypes=[bool])(arr)
    return np.where(absent, np.nan, np.where(absent, 0.0, arr)).astype(float)


def _table_arrays(vehicles: Sequence[Vehicle]) -> tuple[np.ndarray, np.ndarray]:
    """Stage and curve tables of several vehicles, padded (stages with ηT = 1)."""
    stages = [v.stage_arrays() for v in vehicles]
    curves = [v.curve_arrays() for v in vehicles]
    st = np.zeros((len(vehicles), max(len(s[0]) for s in stages)), dtype=STAGE)
    st["eta"] = 1.0
    cv = np.zeros((len(vehicles), max(1, max(len(c[0]) for c in curves))), dtype=CURVE)
    for i, ((a, b), (c, d)) in enumerate(zip(stages, curves, strict=True)):
        st["v"][i, : len(a)] = a
        st["eta"][i, : len(b)] = b
        cv["v"][i, : len(c)] = c
        cv["f"][i, : len(d)] = d
    return st, cv


def pack_vehicles(fields: Mapping[str, Any], n: int, vehicles: Sequence[Vehicle]) -> VehicleRecord:
    """n vehicle records from vehicle fields (scalars or length-n arrays) and the vehicles
    giving the tables (one vehicle: its tables for every row). Read-only as every packed input
    (writeable and read-only are two numba signatures: two compilations)."""
    params = np.zeros(n, dtype=VEHICLE)
    for name, value in _columns(fields).items():
        params[name] = value
    stages, curve = _table_arrays(vehicles)
    # (one vehicle's table lengths broadcast to every row)
    params["nstage"] = [len(v.stage_arrays()[0]) for v in vehicles]
    params["ncurve"] = [len(v.curve_arrays()[0]) for v in vehicles]
    if len(vehicles) == 1 and n > 1:
        stages = np.ascontiguousarray(np.repeat(stages, n, axis=0))
        curve = np.ascontiguousarray(np.repeat(curve, n, axis=0))
    motors = pack_electric(params, vehicles)  # electric powertrains (and maps), if any
    pack_engine(params, vehicles)  # combustion engines, if any
    for a in (rec := VehicleRecord(params, stages, curve, motors)):
        a.setflags(write=False)
    return rec


_PACKED: dict[int, VehicleRecord] = {}


def pack_vehicle(vehicle: Vehicle) -> VehicleRecord:
    """The record of one vehicle (n = 1), packed once per (frozen) Vehicle object."""
    key = id(vehicle)
    rec = _PACKED.get(key)
    if rec is None:
        rec = pack_vehicles(vehicle.kernel_fields(), 1, [vehicle])
        _PACKED[key] = rec
        weakref.finalize(vehicle, _PACKED.pop, key, None)
    return rec


# ---- driver, line, cycle -----------------------------------------------------------------------
@lru_cache(maxsize=64)
def pack_driver(options: DriverOptions) -> np.ndarray:
    """The (1,) DRIVER record of the driver options."""
    d = np.zeros(1, dtype=DRIVER)
    d["coast_dist"] = options.coast_distance
    d["coast_min"] = options.coast_min_share
    d["euler"] = options.scheme == "euler"
    d["max_time"] = options.max_time
    d["wind"] = options.head_wind
    d.setflags(write=False)
    return d


class LineRecord(NamedTuple):
    """A packed route: GRADE, LIMIT and STOP segments."""

    grades: np.ndarray
    limits: np.ndarray
    stops: np.ndarray


_LINES: weakref.WeakKeyDictionary[Any, LineRecord] = weakref.WeakKeyDictionary()
_CYCLES: weakref.WeakKeyDictionary[Any, np.ndarray] = weakref.WeakKeyDictionary()


def _slopes(records: np.ndarray, grade: np.ndarray) -> None:
    records["grade"] = grade
    records["cos"] = 1.0 / np.sqrt(1.0 + grade * grade)
    records["sin"] = grade / np.sqrt(1.0 + grade * grade)


def pack_route(route: Route) -> LineRecord:
    """The line record of a route (packed once per Route object)."""
    line = _LINES.get(route)
    if line is None:
        # segments start where the grade or the curvature changes
        knots = np.union1d(route.grade_positions, route.curve_positions)
        grades = np.zeros(knots.size, dtype=GRADE)
        grades["pos"] = knots
        _slopes(grades, np.asarray(route.grade_at(knots), dtype=float))
        grades["curve"] = curve_coefficient(route.curve_radius_at(knots))
        limits = np.zeros(route.speed_limits.size, dtype=LIMIT)
        limits["pos"] = route.limit_positions
        limits["v"] = route.speed_limits
        stop_pos, stop_dwell = route.trip_stops
        stops = np.zeros(stop_pos.size, dtype=STOP)
        stops["pos"] = stop_pos
        stops["dwell"] = stop_dwell
        line = LineRecord(grades, limits, stops)
        for a in line:
            a.setflags(write=False)
        _LINES[route] = line
    return line


def pack_cycle(cycle: DriveCycle) -> np.ndarray:
    """The SAMPLE records of a drive cycle, times from its start (packed once per cycle)."""
    samples = _CYCLES.get(cycle)
    if samples is None:
        samples = np.zeros(cycle.time.size, dtype=SAMPLE)
        samples["t"] = cycle.time - cycle.time[0]
        samples["v"] = cycle.speed
        _slopes(samples, np.asarray(cycle.grade, dtype=float))
        samples.setflags(write=False)
        _CYCLES[cycle] = samples
    return samples


# ---- run state and results ---------------------------------------------------------------------
def new_runs(
    n: int, v0: Any, vehicles: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fresh RUN (n,) at speed v0 (m/s), at the initial state of charge of the VEHICLE
    records ``vehicles`` when given, with zeroed LEDGER (n,) and PHASE (n, NPHASE)."""
    run = np.zeros(n, dtype=RUN)
    run["v"] = v0
    run["v0"] = v0
    run["vmax"] = v0
    if vehicles is not None:
        run["soc"] = vehicles["bat_soc0"]
    return run, np.zeros(n, dtype=LEDGER), np.zeros((n, NPHASE), dtype=PHASE)
