"""The combustion engine in the trip kernels (:mod:`tractive.physics.engine`): the engine as
the kernels see it (:class:`Combustion`, :func:`combustion_of`), the fuel of its efficiency map
(:func:`map_fuel`) and the fuel of one step booked into the ledger (:func:`book_engine`). The
kernels reach them through :mod:`tractive.drive._kernel_common`.
"""

from __future__ import annotations

from collections import namedtuple

from tractive._jit import jit_for

njit, _ = jit_for(__name__)

__all__ = ["Combustion", "book_engine", "combustion_of", "map_fuel"]

Combustion = namedtuple(
    "Combustion", "on pmax pidle ss peak e tfr widle wshift ngear nmap paux cut_v cut_a"
)
"""The combustion engine as the kernels see it (scalars; map and gear tables beside it): ``on``
(0: no engine model), engine power (W), idle fuel power (W), stop-start flag, the map's peak
efficiency, the Willans e (0: the efficiency map) and friction torque (N·m), idle and upshift
speeds (rad/s), gears and map points in use, auxiliary power (W, driven by the engine), and the
deceleration fuel cut-off's lowest end speed (m/s; inf: no cut-off) and least deceleration
(m/s², a magnitude)."""


# Deliberately spelt out (like every *_of): numba compiles no generic record -> namedtuple
# conversion (no unpacking of a field list), so each *_of lists its fields in the tuple's order.
@njit(cache=True, inline="always")
def combustion_of(veh):
    """:class:`Combustion` of a VEHICLE record."""
    return Combustion(
        veh["fc_on"],
        veh["fc_pmax"],
        veh["fc_pidle"],
        veh["fc_ss"],
        veh["fc_peak"],
        veh["fc_e"],
        veh["fc_tfr"],
        veh["fc_widle"],
        veh["fc_wshift"],
        veh["fc_ngear"],
        veh["fc_nmap"],
        veh["paux"],
        veh["fc_cut_v"],
        veh["fc_cut_a"],
    )


@njit(cache=True, inline="always")
def map_fuel(g, fc_x, fc_eff, pout):
    """Pfuel = Pout/η(Pout/Pmax), W, of the efficiency map (η linear between the map's points,
    constant beyond; 0 at Pout <= 0)."""
    x = pout / g.pmax
    j = 0
    # no search with the engine off (Pout <= 0: a hybrid's, most of a city cycle), by the
    # loop's bound and not by a branch around the table reads: read on every path, the tables
    # need no reference counting per call (see physics.step.transmission_eta); a branch made
    # the petrol car's UDDS run 1.5x slower. The cell is the count of points above the first
    # that lie below x (the axis increases: the last such point), without a branch per point
    # (a compare that the power of the step decides is a misprediction half the time)
    for i in range(1, g.nmap if pout > 0.0 else 1):
        j += fc_x[i] < x
    j = min(j, g.nmap - 2)
    x0 = fc_x[j]
    x1 = fc_x[j + 1]
    e0 = fc_eff[j]
    e1 = fc_eff[j + 1]
    u = min(max((x - x0) / (x1 - x0), 0.0), 1.0)
    return pout / (e0 + u * (e1 - e0)) if pout > 0.0 else 0.0


@njit(cache=True, inline="always")
def book_engine(g, ledger, fc_x, fc_eff, fc_gear, ds, dtu, ft, eta, standing, v0, v1):
    """The fuel of one step (forces in N over ds m and dtu s, ηT; start and end speeds v0, v1
    m/s) into the LEDGER record; returns (fuel power W, engine speed rad/s; 0 without gears or
    with the engine off).

    Engine output Pout = (FT·ds/ηT + Paux·dtu)/dtu (the auxiliaries are driven by the engine;
    braking and coasting: Paux only). Deceleration fuel cut-off (when the engine has it): a step
    without traction that ends at v1 >= the cut-off speed and decelerates by at least the
    cut-off deceleration burns no fuel of its own (FASTSim 3.1's rule); the auxiliaries then
    cost fuel at the map's peak efficiency, as with stop-start. Efficiency map:
    Pfuel = Pout/η(Pout/Pmax), η linear between the map's points, constant beyond; Willans
    line: Pfuel = (Pout + Tfr·ω)/e with ω from the gear rule at the mean speed ds/dtu (the
    highest gear with ω >= the upshift speed, else first gear; at least the idle speed).
    Pfuel >= the idle fuel power. Standing (``standing``) with stop-start: engine off, the
    auxiliary energy costs fuel at the map's peak efficiency (the starter battery recharged
    later). Engine loss = fuel − output."""
    wm = ft * ds / eta if ft > 0.0 else 0.0
    waux = g.paux * dtu
    vbar = ds / dtu if dtu > 0.0 else 0.0
    w = g.widle
    if g.ngear > 0:
        wg = vbar * fc_gear[0]
        for i in range(1, g.ngear):
            wi = vbar * fc_gear[i]
            if wi >= g.wshift:
                wg = wi
        w = max(wg, g.widle)
    else:
        w = 0.0
    pout = (wm + waux) / dtu if dtu > 0.0 else 0.0
    if g.e > 0.0:
        pf = (pout + g.tfr * w) / g.e
    else:
        pf = map_fuel(g, fc_x, fc_eff, pout)
    pf = max(pf, g.pidle)
    # the engine off (stop-start at rest), or its fuel cut on overrun (it turns, dragged by the
    # wheels; inf as the cut-off speed when there is none): the auxiliaries at peak efficiency
    stop = standing and g.ss
    if stop or (v1 >= g.cut_v and ft <= 0.0 and v1 - v0 <= -g.cut_a * dtu):
        pf = g.paux / g.peak
        if stop:
            w = 0.0
    fuel = pf * dtu
    ledger["fuel"] += fuel
    ledger["engine_loss"] += fuel - wm - waux
    return pf, w
