"""The hybrid powertrains in the trip kernels (:mod:`tractive.physics.hybrid`): the energy
management's rules of one step (:func:`series_power`, :func:`parallel_power`), both bookings in
one step (:func:`book_series`, :func:`book_parallel`), :func:`book_powertrain`, the one
booking call of the kernels for every powertrain, and the route driver's :func:`dwell_step`
(standing at a stop: the powertrain gives the auxiliary power).
"""

from __future__ import annotations

import math
from collections import namedtuple

if __name__.endswith("_reference"):
    from tractive.reference import load_common

    _C = load_common()
else:
    from tractive.drive import _kernel_common as _C

# Deliberately repeated binding block (as in each kernel module): numba resolves globals at
# compile time, so the helpers are bound to module names here, from the compiled or, for the
# uncompiled test reference, the uncompiled module: the one switch, not a second copy.
njit = _C.njit
_drive_works = _C._drive_works
_battery_works = _C._battery_works
map_fuel = _C.map_fuel
book_electric = _C.book_electric
book_engine = _C.book_engine
book_dwell = _C.book_dwell
battery_room = _C.battery_room
loss_of = _C.loss_of
inverter_part = _C.inverter_part
battery_force = _C.battery_force
motor_force_limit = _C.motor_force_limit

__all__ = [
    "Hybrid",
    "book_parallel",
    "book_powertrain",
    "book_series",
    "dwell_step",
    "generator_power",
    "hybrid_of",
    "parallel_power",
    "series_power",
]

Hybrid = namedtuple("Hybrid", "mode eta_gen soc_t k pbest pon vlaunch pmot fgen")
"""The hybrid energy management as the kernels see it (:mod:`tractive.physics.hybrid`):
``mode`` (0: none, 1: series, 2: parallel), generator efficiency ηgen, target SOC, SOC
feedback gain k (W per unit of SOC), engine power at the map's best efficiency and the
engine-on threshold (W, at the engine's output), the electric launch speed (m/s), the
motor's power limit (W) and its force limit as the engine's generator (N)."""


# Deliberately spelt out (like every *_of): numba compiles no generic record -> namedtuple
# conversion (no unpacking of a field list), so each *_of lists its fields in the tuple's order.
@njit(cache=True, inline="always")
def hybrid_of(veh):
    """:class:`Hybrid` of a VEHICLE record."""
    return Hybrid(
        veh["hy_mode"], veh["hy_eta_gen"], veh["hy_soc_t"], veh["hy_k"], veh["hy_pbest"],
        veh["hy_pon"], veh["hy_vlaunch"], veh["hy_pmot"], veh["hy_fgen"],
    )  # fmt: skip


@njit(cache=True, inline="always")
def generator_power(hy, g):
    """The largest power a hybrid's engine adds to the DC bus for the electric traction limit
    (:func:`~tractive.drive._kernel_common.electric_limits`), W: ηgen·Pe,max through a series
    hybrid's generator, Pe,max for a parallel hybrid (its engine drives the shaft), 0 without
    a hybrid (``g``: the kernels' Combustion)."""
    return hy.eta_gen * g.pmax if hy.mode == 1 else (g.pmax if hy.mode == 2 else 0.0)


@njit(cache=True, inline="always")
def series_power(e, g, hy, voc, soc, p_bus, standing, dt):
    """Engine output Pe (W) of the series hybrid's rule for one step with the DC-bus demand
    ``p_bus`` (W: drive input + Paux, negative while regenerating): the power follower
    Preq = (p_bus + k·(SOC_target − SOC))/ηgen; the engine runs when Preq >= the on threshold,
    at max(Preq, best-efficiency power) <= its power, and is off at standstill; it runs anyway
    when the battery alone cannot give p_bus (at least (p_bus − Pbat,max)/ηgen), and gives no
    more than the battery can take (charge limit; nothing at SOC >= 1) on top of p_bus."""
    r_gen = 1.0 / hy.eta_gen
    req = (p_bus + hy.k * (hy.soc_t - soc)) * r_gen
    pe = 0.0
    if req >= hy.pon and not standing:
        pe = min(max(req, hy.pbest), g.pmax)
    pch, pbmax = battery_room(e, voc, soc, dt)
    pe = max(pe, min((p_bus - pbmax) * r_gen, g.pmax))
    pe = min(pe, (p_bus + pch) * r_gen)
    return max(pe, 0.0)


@njit(cache=True, inline="always")
def book_series(e, g, hy, ledger, fc_x, fc_eff, voc, soc, ds, dtu, ft, fb, feb, eta, standing):
    """A series hybrid's works of one step into the LEDGER: the drive as in
    :func:`book_electric` (DC-bus energy Ebus incl. Paux), the engine's output Pe of
    :func:`series_power` through the generator (ηgen·Pe·dtu to the bus, (1 − ηgen)·Pe·dtu the
    generator loss), fuel Pe/η(Pe/Pmax)·dtu (the efficiency map; engine off: no fuel), and the
    battery giving Ebus − ηgen·Pe·dtu; returns (fb, feb, SOC, battery power W, fuel power W)."""
    fb, feb, e_bus, back, loss, fm, gear = _drive_works(e, ds, dtu, ft, fb, feb, eta)
    p_bus = e_bus * (1.0 / dtu) if dtu > 0.0 else 0.0
    pe = series_power(e, g, hy, voc, soc, p_bus, standing, dtu)
    pf = map_fuel(g, fc_x, fc_eff, pe)
    wgen = hy.eta_gen * pe * dtu
    ledger["regen"] += back
    ledger["drive_loss"] += loss
    ledger["inverter_loss"] += inverter_part(e, loss, fm, ds * (1.0 / dtu) if dtu > 0.0 else 0.0)
    ledger["gear_regen"] += gear
    ledger["fuel"] += pf * dtu
    ledger["engine_loss"] += (pf - pe) * dtu
    ledger["generator"] += wgen
    ledger["generator_loss"] += pe * dtu - wgen
    soc, p = _battery_works(e, ledger, voc, soc, e_bus - wgen, dtu)
    return fb, feb, soc, p, pf


@njit(cache=True, inline="always")
def parallel_power(e, g, hy, voc, soc, pshaft, vbar, standing, dt):
    """Engine output Pe (W) of the parallel hybrid's rule for one step with the shaft demand
    ``pshaft`` (W, FT·v̄/ηT; 0 when not in traction) at mean speed ``vbar`` (m/s): the power
    follower Preq = Pshaft + k·(SOC_target − SOC); off at standstill, without traction, below
    the launch speed and when Preq < the on threshold; on: min(max(Preq, Pbest), Pe,max), no
    more than Pshaft + the motor's power as a generator (at most its force ``fgen`` at v̄, and
    the battery's charge limit; nothing at SOC >= 1; no more than Pshaft when the generating
    loss at that power would be at least the power); on anyway when the motor (its power; its
    input with its loss within the battery's power less Paux) cannot give Pshaft.

    Returns (Pe W, the engine power P whose generating loss was evaluated for that check (−1:
    none), that loss Ploss((P − Pshaft)/v̄, v̄) W): :func:`book_parallel` books it when Pe = P
    instead of looking the motor's loss up again at the same force."""
    if pshaft <= 0.0 or standing:
        return 0.0, -1.0, 0.0
    req = pshaft + hy.k * (hy.soc_t - soc)
    r_vbar = 1.0 / vbar if vbar > 0.0 else 0.0
    pe = 0.0
    pe_gen = -1.0  # the engine power whose generating loss ``loss_gen`` is known (-1: none)
    loss_gen = 0.0
    pch, pbmax = battery_room(e, voc, soc, dt)
    if req >= hy.pon and vbar >= hy.vlaunch:
        pgen = min(hy.pmot, hy.fgen * vbar, pch + e.paux if soc < 1.0 else 0.0)
        pe = min(max(req, hy.pbest), g.pmax, pshaft + pgen)
        # no charging through a motor whose generating loss at v̄ eats what it generates
        # (at a crawl the copper loss of the generator force exceeds its power): it would
        # draw from the battery instead of charging it
        if pe > pshaft:
            loss_gen = loss_of(e, (pe - pshaft) * r_vbar, vbar, True)
            if loss_gen >= pe - pshaft:
                pe = pshaft
            else:
                pe_gen = pe
    # the motor's largest shaft power Pm with Pm + Ploss(Pm/v̄, v̄) <= Pbat,max − Paux
    pm_max = 0.0
    if e.kind != 0:
        if vbar > 0.0:
            fm = min(battery_force(e, vbar, pbmax - e.paux), motor_force_limit(e, vbar))
            pm_max = min(hy.pmot, fm * vbar)
        return min(max(pe, pshaft - pm_max, 0.0), g.pmax), pe_gen, loss_gen
    # the limit binds only when the motor is left more than it can give, need = Pshaft − Pe >
    # Pm,max: need > Pmot, or its input need + c_cu·need²/v̄² above the rest of the battery's
    # power (rising in need > 0). Tested without the root, which is taken only then: a branch
    # that predicts "not binding" (UDDS: never binding) instead of a max that waits for a sqrt
    # and a division in every step (hybrid-car UDDS kernel about 103 -> 89 µs)
    need = pshaft - pe
    rest = pbmax - e.paux - e.c_fe * vbar - e.p0
    a = e.c_cu * (r_vbar * r_vbar)
    if need > 0.0 and (need > hy.pmot or need + a * need * need > rest):
        if rest > 0.0:
            pm_max = min(hy.pmot, 2.0 * rest / (1.0 + math.sqrt(1.0 + 4.0 * a * rest)))
        pe = max(pe, pshaft - pm_max)
    return min(max(pe, 0.0), g.pmax), pe_gen, loss_gen


@njit(cache=True, inline="always")
def book_parallel(e, g, hy, ledger, fc_x, fc_eff, voc, soc, ds, dtu, ft, fb, feb, eta, standing):
    """A parallel hybrid's works of one step into the LEDGER: the shaft demand
    Pshaft = FT·ds/ηT/dtu split into the engine's Pe (:func:`parallel_power`; fuel
    Pe/η(Pe/Pmax)·dtu, its work on the shaft Pe·dtu) and the motor's Pm = Pshaft − Pe (W; < 0:
    the engine drives the motor as a generator), the motor's loss Ploss(|Pm|/v̄, v̄)·dtu (a map:
    its generating grid when Pm < 0); the
    electric brake as in :func:`book_electric`; the battery gives (Pm + Ploss)·dtu − regenerated
    + Paux·dtu; returns (fb, feb, SOC, battery power W, fuel power W)."""
    fb, feb, e_bus, back, loss, fm_r, gear = _drive_works(e, ds, dtu, 0.0, fb, feb, eta)
    vbar = ds * (1.0 / dtu) if dtu > 0.0 else 0.0
    pshaft = ft * vbar * (1.0 / eta) if ft > 0.0 and dtu > 0.0 else 0.0
    r_vbar = 1.0 / vbar if vbar > 0.0 else 0.0
    pe, pe_gen, loss_gen = parallel_power(e, g, hy, voc, soc, pshaft, vbar, standing, dtu)
    pm = pshaft - pe
    loss_m = 0.0
    if pe == pe_gen:
        # the generating loss parallel_power took at this power: the same force |Pm|/v̄
        # (pshaft − pe = −(pe − pshaft) exactly), not looked up twice
        loss_m = loss_gen * dtu
    elif pm != 0.0 and vbar > 0.0:
        fm = abs(pm) * r_vbar
        loss_m = loss_of(e, fm, vbar, pm < 0.0) * dtu
    pf = map_fuel(g, fc_x, fc_eff, pe)
    ledger["regen"] += back
    # the motor works for the engine's split (traction) or brakes (regeneration), not both
    fm = abs(pm) * r_vbar if loss_m > 0.0 and vbar > 0.0 else fm_r
    ledger["drive_loss"] += loss + loss_m
    ledger["inverter_loss"] += inverter_part(e, loss + loss_m, fm, vbar)
    ledger["gear_regen"] += gear
    ledger["fuel"] += pf * dtu
    ledger["engine_loss"] += (pf - pe) * dtu
    ledger["engine_shaft"] += pe * dtu
    soc, p = _battery_works(e, ledger, voc, soc, e_bus + pm * dtu + loss_m, dtu)
    return fb, feb, soc, p, pf


@njit(cache=True, inline="always")
def book_powertrain(e, g, hy, ledger, voc, soc, fc_x, fc_eff, fc_gear, ds, dtu, ft, fb, feb, eta,
                    standing, v0, v1):  # fmt: skip
    """The powertrain's works of one step: a hybrid (:func:`book_series`,
    :func:`book_parallel`), or the
    electric powertrain (:func:`book_electric`) and/or the engine (:func:`book_engine`);
    returns (fb, feb, SOC, battery power W, fuel power W, engine speed rad/s)."""
    pbat = 0.0
    pfuel = 0.0
    weng = 0.0
    if hy.mode == 1:
        fb, feb, soc, pbat, pfuel = book_series(e, g, hy, ledger, fc_x, fc_eff, voc, soc, ds,
                                                dtu, ft, fb, feb, eta, standing)  # fmt: skip
        return fb, feb, soc, pbat, pfuel, weng
    if hy.mode == 2:
        fb, feb, soc, pbat, pfuel = book_parallel(e, g, hy, ledger, fc_x, fc_eff, voc, soc, ds,
                                                  dtu, ft, fb, feb, eta, standing)  # fmt: skip
        return fb, feb, soc, pbat, pfuel, weng
    if e.on:
        fb, feb, soc, pbat = book_electric(e, ledger, voc, soc, ds, dtu, ft, fb, feb, eta)
    if g.on:
        pfuel, weng = book_engine(g, ledger, fc_x, fc_eff, fc_gear, ds, dtu, ft, eta, standing,
                                  v0, v1)  # fmt: skip
    return fb, feb, soc, pbat, pfuel, weng


@njit(cache=True, inline="always")
def dwell_step(c, ledger, acc, record, powertrain, t, dwell, dt, e, voc, soc, g, hy, fc_x, fc_eff,
               fc_gear, eta0):  # fmt: skip
    """One dwell step of the route driver at a stop (without records the whole dwell is one
    step: nothing changes while standing, the battery or the engine gives the auxiliary
    power); returns (time s, remaining dwell s, SOC, the step's length s, battery terminal
    power W, fuel power W, engine speed rad/s); ``powertrain`` False (the kernel's
    compile-time constant): the constant efficiency chain, whose dwell books the auxiliaries
    only. The kernel writes the step's row: ``traj``
    passed into this inlined helper cost a reference-count increment and decrement per
    dwell step (numba's pruning keeps them when the array is used in a branch)."""
    dtu = min(dt, dwell) if record else dwell
    pbat = pfuel = weng = 0.0  # (book_powertrain's without battery model, engine or hybrid)
    if powertrain:
        _fb, _feb, soc, pbat, pfuel, weng = book_powertrain(
            e, g, hy, ledger, voc, soc, fc_x, fc_eff, fc_gear, 0.0, dtu, 0.0, 0.0, 0.0, eta0,
            True, 0.0, 0.0)  # fmt: skip
    book_dwell(c, ledger, acc, dtu)
    return t + dtu, dwell - dtu, soc, dtu, pbat, pfuel, weng
