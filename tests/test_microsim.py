"""Line microsimulation (issue 4): each test compares the simulation with an independent value."""

import dataclasses
import math
import warnings

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq
from scipy.stats import norm

import tractive as tv
from tractive import microsim as ms
from tractive.errors import ScenarioWarning
from tractive.microsim.laws import equilibrium_gap
from tractive.plots.microsim import plot_time_space
from tractive.reference import load_micro
from tractive.traffic.arrivals import overflow_probability
from tractive.traffic.capacity import min_spacing_capacity, min_spacing_flow
from tractive.traffic.rail import fixed_block_headway, fixed_block_headway_distance

CAR = tv.Vehicle(
    name="test-car",
    empty_mass=1200.0,
    max_power=90e3,
    max_tractive_force=9e3,
    line_speed=40.0,
    drag_coefficient=0.3,
    frontal_area=2.2,
    rolling_coefficient=0.011,
    emergency_deceleration=9.0,
    service_deceleration=2.0,
    comfort_acceleration=2.0,
    vehicle_length=4.5,
    energy_carrier="petrol",
)


def driver(**kw):
    args = dict(
        name="car",
        vehicle=CAR,
        law="driver",
        reaction_time=1.0,
        emergency_deceleration=3.0,
        failure_deceleration=5.0,
    )
    args.update(kw)
    return ms.VehicleClass(**args)


def crossing_times(traj, x):
    """Interpolated times at which each vehicle's trajectory passes position x."""
    out = []
    for _, g in traj.groupby("vehicle"):
        g = g.sort_values("time_s")
        px, pt = g["position_m"].to_numpy(), g["time_s"].to_numpy()
        k = np.searchsorted(px, x)
        if 0 < k < px.size:
            out.append(pt[k - 1] + (x - px[k - 1]) / (px[k] - px[k - 1]) * (pt[k] - pt[k - 1]))
    return np.sort(np.array(out))


# ---- no collision, ever (law 1) ------------------------------------------------------------------
# the adversarial leader's trace may ask for speeds above the line's limit (it warns): the
# followers' safety does not depend on it
@pytest.mark.filterwarnings("ignore::tractive.errors.ScenarioWarning")
@settings(max_examples=30, deadline=None)
@given(
    v0=st.floats(0.0, 30.0),
    te=st.floats(0.2, 2.0),
    ae=st.floats(2.0, 6.0),
    af_ratio=st.one_of(st.floats(0.2, 1.0), st.just(1.0), st.floats(1.0, 3.0)),
    extra=st.floats(0.0, 30.0),
    segments=st.lists(
        st.tuples(st.floats(0.5, 15.0), st.floats(-1.0, 1.0)), min_size=1, max_size=8
    ),
    dt=st.sampled_from([0.1, 0.2, 0.5]),
)
def test_no_collision_when_leader_brakes_within_af(v0, te, ae, af_ratio, extra, segments, dt):
    """Property: the leader follows an adversarial acceleration trace whose braking never
    exceeds the followers' assumed failure deceleration aF (here: any value in [−aF, 1] m/s²,
    including full aF stops); from any feasible start (gap >= the law's safe gap) no follower
    ever comes closer than 0 m (the gap invariant of Eq. 2.6). aF = 0.2…3 × aE: a leader
    assumed to brake more gently than the follower (aF < aE, where the worst case's closest
    approach can come while both still brake), as hard, or harder. With aF >= aE the followers
    (braking at most aE) are leaders within aF of the next ones, so a platoon of three is
    checked; with aF < aE only the follower of the trace is (a follower braking at aE > aF
    breaks the next one's assumption: the seed's law is safe only against leaders within
    aF)."""
    te = max(te, dt)
    af = af_ratio * ae
    t, trace = 0.0, []
    for dur, frac in segments:
        trace.append((t, frac * af if frac < 0 else frac))
        t += dur
    lead = ms.VehicleClass(name="lead", vehicle=CAR, law="trace", trace=tuple(trace))
    fol = driver(reaction_time=te, emergency_deceleration=ae, failure_deceleration=af)
    row = fol.law_record()
    gap = float(equilibrium_gap(row, v0, v0)) + extra
    sc = ms.Scenario(
        route=tv.Route.simple(1e5, speed_limit=40.0),
        classes=(lead, fol),
        demand=ms.Demand(
            kind="platoon",
            initial_speed=v0,
            initial_gap=gap,
            class_sequence=(0, 1, 1, 1) if af >= ae else (0, 1),
        ),
        duration=math.ceil((t + 40.0) / dt) * dt,  # whole steps (else rounded with a warning)
        dt=dt,
    )
    res = ms.run(sc)
    assert res.collisions == 0
    assert res.vehicles["min_gap_m"].min() >= -1e-9


# ---- platoon flow = min_spacing_flow(v) ---------------------------------------------------------
@pytest.mark.parametrize("v_kmh", [15.0, 24.15, 40.0, 70.0])
def test_platoon_flow_matches_min_spacing_flow(v_kmh):
    """Vehicles released as fast as law 1 allows at line speed v: the detector flow equals
    f(v) = v/(dS(v, v) + L) of tractive.traffic.capacity within 2 %."""
    v = v_kmh / 3.6
    sc = ms.Scenario(
        route=tv.Route.simple(6000.0, speed_limit=v),
        classes=(driver(),),
        demand=ms.Demand(kind="max", vehicles=3000),
        duration=1800.0,
        dt=0.2,
        detectors=(1500.0,),
        interval=300.0,
    )
    res = ms.run(sc)
    det = res.detectors
    steady = det[det["interval_start_s"] >= 1500.0 / v + 10.0]  # once the platoon has arrived
    flows = steady["flow_veh_per_h"].to_numpy()
    assert flows.size >= 2
    expected = min_spacing_flow(v, 1.0, 3.0, 5.0, CAR.vehicle_length) * 3600
    assert res.collisions == 0
    assert flows == pytest.approx(np.full(flows.size, expected), rel=0.02)


@pytest.mark.parametrize("af", [5.0, 3.0, 2.0, np.inf], ids=["aF>aE", "aF=aE", "aF<aE", "wall"])
@pytest.mark.parametrize("v_kmh", [15.0, 40.0, 72.0, 110.0])
def test_platoon_flow_equals_min_spacing_flow_for_every_af(af, v_kmh):
    """Law 1 (TE = 1 s, aE = 3 m/s²) for a leader assumed to brake harder, as hard, more
    gently than the follower, or to stop dead (brick wall): 40 vehicles released as fast as the
    law allows at line speed v pass the end of the line at the flow
    capacity.min_spacing_flow(v) = v/(dS(v, v) + L) within 2 % (mean exit headway of vehicles
    5…40), and none ever brakes (the kernel keeps exactly the gap the spacing law asks for)."""
    v = v_kmh / 3.6
    expected = min_spacing_flow(v, 1.0, 3.0, af, CAR.vehicle_length)
    sc = ms.Scenario(
        route=tv.Route.simple(1000.0, speed_limit=v),
        classes=(driver(failure_deceleration=af),),
        demand=ms.Demand(kind="max", vehicles=40),
        duration=math.ceil((1000.0 / v + 1.2 * 40 / expected) / 0.2) * 0.2,  # whole steps
        dt=0.2,
    )
    res = ms.run(sc)
    t_out = res.vehicles["exit_time_s"].to_numpy()[5:]
    assert np.isfinite(t_out).all()
    flow = (t_out.size - 1) / (t_out[-1] - t_out[0])
    assert flow == pytest.approx(expected, rel=0.02)
    assert res.collisions == 0
    assert res.vehicles["speed_mps"].min() == pytest.approx(v)


def test_platoon_flow_maximum_matches_q_and_vcrit():
    """Over line speeds 16…32 km/h the largest simulated flow is Q of min_spacing_capacity
    (within 2 %) and is reached at the grid speed nearest v_crit = 24.15 km/h... for
    TE = 1 s, aE = 3, aF = 5 m/s², L = 4.5 m: v_crit = √(2·L·aE·aF/(aF − aE))."""
    cap = min_spacing_capacity(1.0, 3.0, 5.0, CAR.vehicle_length)
    grid = np.linspace(0.6, 1.4, 9) * cap.critical_speed
    flows = []
    for v in grid:
        sc = ms.Scenario(
            route=tv.Route.simple(3000.0, speed_limit=float(v)),
            classes=(driver(),),
            demand=ms.Demand(kind="max", vehicles=2000),
            duration=1200.0,
            dt=0.2,
            detectors=(2500.0,),
            interval=400.0,
        )
        flows.append(ms.run(sc).detectors["flow_veh_per_h"].to_numpy()[-2])
    k = int(np.argmax(flows))
    assert flows[k] == pytest.approx(cap.capacity_per_hour, rel=0.02)
    assert abs(grid[k] - cap.critical_speed) <= 0.5 * (grid[1] - grid[0]) + 1e-9


def test_ring_settles_at_the_equilibrium_of_eq_2_6():
    """A dense ring: all vehicles settle at the speed v where dS(v, v) + L equals the spacing
    C/N; the section flow equals min_spacing_flow(v) (2 %)."""
    c, n = 3000.0, 120
    spacing = c / n
    v_eq = brentq(lambda v: min_spacing_flow(v, 1.0, 3.0, 5.0, 4.5) - v / spacing, 0.1, 39.0)
    sc = ms.Scenario(
        route=tv.Route.simple(c, speed_limit=40.0),
        classes=(driver(),),
        demand=ms.Demand(kind="platoon", vehicles=n, initial_speed=0.0),
        duration=1200.0,
        dt=0.2,
        ring=True,
        sections=((0.0, c),),
        interval=300.0,
    )
    res = ms.run(sc)
    last = res.sections.iloc[-1]
    assert last["space_mean_speed_kmh"] / 3.6 == pytest.approx(v_eq, rel=0.02)
    assert last["flow_veh_per_h"] == pytest.approx(
        min_spacing_flow(v_eq, 1.0, 3.0, 5.0, 4.5) * 3600, rel=0.02
    )
    assert last["density_veh_per_km"] == pytest.approx(n / c * 1000, rel=1e-6)
    assert res.collisions == 0


def test_ring_with_a_long_red_queues_every_vehicle():
    """A ring with one light that stays red: every vehicle ends up standing behind it, so the
    longest queue is the number of vehicles (counted once each across the ring's seam); the
    kernel counts exactly N vehicle updates per step. With two such lights every vehicle is
    counted in exactly one of the two queues."""
    n = 20
    sc = ms.Scenario(
        route=tv.Route.simple(1000.0, speed_limit=15.0),
        classes=(driver(),),
        demand=ms.Demand(kind="platoon", vehicles=n, initial_speed=10.0),
        duration=400.0,
        dt=0.5,
        ring=True,
        lights=(ms.TrafficLight(500.0, 10_000.0, 10.0),),
        interval=10.0,
    )
    res = ms.run(sc)
    q = res.queues["max_queue_veh"].to_numpy()
    assert q[-1] == n
    assert q[0] < n  # at first the vehicles are still moving round
    assert res.extra["updates"] == n * 800
    assert res.collisions == 0
    # two lights that stay red: the vehicles split between them, each counted at one light
    two = dataclasses.replace(
        sc, lights=(ms.TrafficLight(250.0, 10_000.0, 10.0), ms.TrafficLight(750.0, 10_000.0, 10.0))
    )
    res = ms.run(two)
    last = res.queues[res.queues["interval_start_s"] == res.queues["interval_start_s"].max()]
    q = last["max_queue_veh"].to_numpy()
    assert q.sum() == n and (q > 0).all()
    assert (res.vehicles["speed_mps"] < 1e-6).all()


# ---- fixed block -------------------------------------------------------------------------------
def test_fixed_block_headway_equals_closed_form():
    """Trains dispatched as fast as the signals allow (no driver sees a yellow): the measured
    headway downstream equals TH = (LE + LT + 2·LB)/vmax (seed §2.5.5) within one time step."""
    metro = tv.preset("metro")
    vmax = 80 / 3.6
    cls = ms.VehicleClass("metro", metro, law="fixed-block", sighting_margin=150.0)
    dt = 0.2
    sc = ms.Scenario(
        route=tv.Route.simple(12000.0, speed_limit=vmax),
        classes=(cls,),
        demand=ms.Demand(kind="max", vehicles=12),
        duration=900.0,
        dt=dt,
        trajectories=True,
        trajectory_every=1,
    )
    res = ms.run(sc)
    th = fixed_block_headway(vmax, metro.emergency_deceleration, metro.vehicle_length, 150.0)
    heads = np.diff(crossing_times(res.trajectories, 10000.0))
    assert heads.size >= 8
    assert np.all(np.abs(heads - th) <= dt)
    assert res.trajectories["speed_mps"].min() == pytest.approx(vmax)  # nobody braked


def test_fixed_block_signals_protect_a_slow_train():
    """A slow train ahead: the fast trains behind it meet yellow and red signals, brake and
    stop short of the red ones; no train ever enters an occupied block (gap > 0 always)."""
    metro = tv.preset("metro")
    slow = ms.VehicleClass("slow", metro.replace(line_speed=30 / 3.6), law="fixed-block")
    fast = ms.VehicleClass("fast", metro, law="fixed-block")
    sc = ms.Scenario(
        route=tv.Route.simple(8000.0, speed_limit=80 / 3.6),
        classes=(slow, fast),
        demand=ms.Demand(kind="max", vehicles=4, class_sequence=(0, 1, 1, 1)),
        duration=1200.0,
        dt=0.2,
        trajectories=True,
        trajectory_every=5,
    )
    res = ms.run(sc)
    lb = sc.effective_block_length
    assert res.collisions == 0
    assert res.vehicles["min_gap_m"].iloc[1:].min() > lb * 0.5
    fast_min = res.trajectories[res.trajectories["vehicle"] > 0].groupby("vehicle")["speed_mps"]
    assert (fast_min.min() < 30 / 3.6 + 1e-6).all()  # they had to slow down


def _follower_brakes(aspects, spacing, block_length=None, dt=0.2):
    """Two trains at vmax, ``spacing`` m head to head: does the second ever brake?"""
    metro = tv.preset("metro")
    vmax = 80 / 3.6
    cls = ms.VehicleClass("metro", metro, law="fixed-block", sighting_margin=150.0)
    # with 2 aspects LE = 150 m is below the braking distance 176 m: the scenario warns
    # (checks.blocks_stop_trains), and the signals' closed form holds all the same
    unsafe = aspects == 2 and 150.0 < vmax**2 / (2 * metro.emergency_deceleration)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore" if unsafe else "error", ScenarioWarning)
        sc = _follower_scenario(metro, cls, vmax, spacing, dt, aspects, block_length)
    res = ms.run(sc)
    tr = res.trajectories
    assert res.collisions == 0
    return bool(tr[tr["vehicle"] == 1]["speed_mps"].min() < vmax - 1e-9), sc


def _follower_scenario(metro, cls, vmax, spacing, dt, aspects, block_length):
    return ms.Scenario(
        route=tv.Route.simple(6000.0, speed_limit=vmax),
        classes=(cls,),
        demand=ms.Demand(
            kind="platoon",
            vehicles=2,
            initial_speed=vmax,
            initial_gap=spacing - metro.vehicle_length,
        ),
        duration=100.0,
        dt=dt,
        aspects=aspects,
        block_length=block_length,
        trajectories=True,
        trajectory_every=1,
    )


@pytest.mark.parametrize("aspects", [2, 3, 4])
def test_fixed_block_unimpeded_spacing_equals_closed_form_for_n_aspects(aspects):
    """Signals with n aspects, read at the sighting distance LE: the smallest steady spacing
    at which a following train never brakes (found by bisection over simulated pairs of
    trains) is the closed-form headway distance DH = LE + LT + (n − 1)·LB (seed §2.5.5,
    capacity.fixed_block_headway_distance; for n = 2 with a given LB) within one step's
    travel, and a train one step's travel closer brakes."""
    metro = tv.preset("metro")
    vmax, dt = 80 / 3.6, 0.2
    lb = 300.0 if aspects == 2 else None
    _, sc = _follower_brakes(aspects, 1000.0, lb, dt)
    if aspects == 2:
        dh = 150.0 + metro.vehicle_length + sc.effective_block_length
    else:
        dh = fixed_block_headway_distance(
            vmax, metro.emergency_deceleration, metro.vehicle_length, 150.0, aspects
        )
    # brakes at lo (the leader's tail is just past the signal when the follower sees it),
    # runs unimpeded at hi
    lo, hi = 150.0 + metro.vehicle_length + 1.0, 2.0 * dh
    assert _follower_brakes(aspects, lo, lb, dt)[0] and not _follower_brakes(aspects, hi, lb, dt)[0]
    while hi - lo > 0.25 * vmax * dt:
        mid = 0.5 * (lo + hi)
        if _follower_brakes(aspects, mid, lb, dt)[0]:
            lo = mid
        else:
            hi = mid
    assert abs(hi - dh) <= vmax * dt
    assert _follower_brakes(aspects, dh - 1.01 * vmax * dt, lb, dt)[0]


# ---- random arrivals at a red light -------------------------------------------------------------
def test_poisson_arrivals_at_red_light_match_overflow_probability():
    """Poisson entries (seeded) upstream of a light (red = green = 40 s): the share of red
    periods in which more than NB vehicles arrive at the light matches P(n > NB) of seed §2.6
    within the 99 % Wilson interval of the simulated share. Arrivals at the light are counted by
    a point detector upstream of the longest queue, over the red periods shifted by the
    free-flow travel time from the detector to the light (the seed's n: arrivals in TR)."""
    lam, red, nb = 0.1, 40.0, 5
    v = 50 / 3.6
    x_light, x_det = 1200.0, 600.0
    shift = (x_light - x_det) / v
    fol = driver(
        reaction_time=0.5, emergency_deceleration=3.0, failure_deceleration=3.0, min_gap=1.0
    )
    sc = ms.Scenario(
        route=tv.Route.simple(1600.0, speed_limit=v),
        classes=(fol,),
        demand=ms.Demand(kind="flow", flow=lam, headways="poisson", seed=11),
        duration=2 * red * 2000,
        dt=0.5,
        lights=(ms.TrafficLight(x_light, red, red, offset=shift),),
        detectors=(x_det,),
        interval=red,
    )
    res = ms.run(sc)
    counts = res.detectors["count"].to_numpy()
    red_counts = counts[2::2]  # intervals [2k·TR, (2k+1)·TR] at the detector = red at the light
    share = float(np.mean(red_counts > nb))
    nobs = red_counts.size
    z = norm.ppf(0.995)
    centre = (share + z * z / (2 * nobs)) / (1 + z * z / nobs)
    half = z * np.sqrt(share * (1 - share) / nobs + z * z / (4 * nobs * nobs)) / (1 + z * z / nobs)
    p = float(overflow_probability(lam, red, nb))
    assert centre - half <= p <= centre + half
    assert res.collisions == 0
    assert res.vehicles["min_gap_m"].min() >= 1.0 - 1e-6  # the standstill gap is kept
    assert res.queues["max_queue_veh"].max() > nb  # queues do form at the light


# ---- energy, timetable, detectors, reference ---------------------------------------------
def test_every_vehicle_ledger_closes():
    """The core energy balance (seed §2.4.2) closes for each vehicle: buses with stops and cars
    at a light, to 1e-9 of the largest term."""
    bus = ms.VehicleClass("bus", tv.preset("electric-bus"), law="timetable")
    sc = ms.Scenario(
        route=tv.route_preset("demo-urban"),
        classes=(bus,),
        demand=ms.Demand(kind="timetable", headway=90.0, vehicles=5),
        duration=1200.0,
        dt=0.1,
    )
    res = ms.run(sc)
    assert res.vehicles["relative_balance_residual"].max() <= 1e-9
    cars = ms.Scenario(
        route=tv.Route.simple(2000.0, grade=0.02, speed_limit=14.0),
        classes=(driver(),),
        demand=ms.Demand(kind="flow", flow=0.2, seed=1, headways="poisson"),
        duration=900.0,
        dt=0.2,
        lights=(ms.TrafficLight(1000.0, 30.0, 30.0),),
    )
    assert ms.run(cars).vehicles["relative_balance_residual"].max() <= 1e-9


def test_timetable_buses_keep_schedule_and_stop_on_the_marks():
    """Timetabled buses (law 2) every 120 s: each one runs the free-run time of
    tractive.simulate (within 1 %), stops within 0.1 m of every stop and never closer than 0 m
    to the bus ahead."""
    bus = tv.preset("electric-bus")
    rt = tv.route_preset("demo-urban")
    sc = ms.Scenario(
        route=rt,
        classes=(ms.VehicleClass("bus", bus, law="timetable"),),
        demand=ms.Demand(kind="timetable", headway=120.0, vehicles=4),
        duration=1500.0,
        dt=0.1,
    )
    res = ms.run(sc)
    v = res.vehicles
    free = tv.simulate(bus, rt, dt=0.1).running_time
    assert v["travel_time_s"].to_numpy() == pytest.approx(np.full(4, free), rel=0.01)
    assert v["max_stop_error_m"].max() <= 0.1
    assert (v["min_gap_m"].dropna() >= 0).all()


def test_detectors_obey_edie_and_count_every_vehicle():
    """Sections: flow = density × space-mean speed (Edie); point detectors count each vehicle
    that passes once."""
    sc = ms.Scenario(
        route=tv.Route.simple(3000.0, speed_limit=20.0),
        classes=(driver(),),
        demand=ms.Demand(kind="flow", flow=0.3, vehicles=100),
        duration=900.0,
        dt=0.2,
        detectors=(1000.0, 2000.0),
        sections=((500.0, 2500.0),),
        interval=900.0,
    )
    res = ms.run(sc)
    sec = res.sections.iloc[0]
    assert sec["flow_veh_per_h"] == pytest.approx(
        sec["density_veh_per_km"] * sec["space_mean_speed_kmh"], rel=1e-9
    )
    exited = res.vehicles["exit_time_s"].notna().sum()
    assert res.detectors.groupby("detector_position_m")["count"].sum().min() >= exited
    assert res.detectors["count"].sum() == 2 * 100


def test_compiled_kernel_matches_pure_python_reference():
    """The numba kernel against its own pure-Python source (tractive.reference.load_micro),
    step for step on a small mixed scenario with a light."""
    sc = ms.Scenario(
        route=tv.Route.simple(800.0, grade=0.01, speed_limit=15.0),
        classes=(driver(),),
        demand=ms.Demand(kind="flow", flow=0.25, vehicles=6),
        duration=120.0,
        dt=0.5,
        lights=(ms.TrafficLight(500.0, 20.0, 20.0),),
        detectors=(400.0,),
        trajectories=True,
        trajectory_every=1,
    )
    a = ms.run(sc)
    b = ms.run(sc, kernel=load_micro())
    num = a.vehicles.select_dtypes("number").columns
    np.testing.assert_allclose(
        a.vehicles[num].to_numpy(), b.vehicles[num].to_numpy(), rtol=1e-9, atol=1e-9
    )
    np.testing.assert_allclose(
        a.trajectories.to_numpy(), b.trajectories.to_numpy(), rtol=1e-9, atol=1e-9
    )


@pytest.mark.parametrize("ring", [False, True])
@pytest.mark.parametrize("staged", [False, True])
@pytest.mark.parametrize("light", [False, True])
def test_streamlined_update_equals_general_update_and_reference(ring, staged, light):
    """Lines with only driver / CBTC classes, one limit and one grade take the streamlined
    update (``specialise=True``; with a ``light`` it stops at red too); without
    ``staged`` no class has transmission stages and the stage and curve lookups are compiled
    out. Compared with the fully general update (``specialise=False``) and with the pure-Python
    reference: the same trajectories and per-vehicle results."""
    bus = tv.preset("urban-bus")
    classes = (
        driver(comfort_time=1.5, comfort_deceleration=1.0),
        driver(name="cbtc", law="cbtc", failure_deceleration=float("inf"), reaction_time=0.5),
    )
    if staged:
        classes += (driver(name="bus", vehicle=bus, emergency_deceleration=2.5),)
    seq = tuple(k % len(classes) for k in range(7))
    demand = (
        ms.Demand(kind="platoon", initial_speed=5.0, class_sequence=seq)
        if ring
        else ms.Demand(kind="flow", flow=0.3, vehicles=7, class_sequence=seq)
    )
    sc = ms.Scenario(
        route=tv.Route.simple(600.0 if ring else 900.0, grade=0.02, speed_limit=14.0),
        ring=ring,
        classes=classes,
        demand=demand,
        duration=150.0,
        dt=0.5,
        detectors=(300.0,),
        lights=(ms.TrafficLight(450.0, 25.0, 20.0),) if light else (),
        trajectories=True,
        trajectory_every=1,
    )
    fast = ms.run(sc)
    general = ms.run(sc, specialise=False)
    ref = ms.run(sc, kernel=load_micro())
    # the balance residual is rounding noise (about 1e-9 J): compared as the ledger check
    num = [c for c in fast.vehicles.select_dtypes("number").columns if "residual" not in c]
    assert fast.vehicles["relative_balance_residual"].max() < 1e-9
    for other in (general, ref):
        np.testing.assert_allclose(
            fast.trajectories.to_numpy(), other.trajectories.to_numpy(), rtol=1e-9, atol=1e-9
        )
        np.testing.assert_allclose(
            fast.vehicles[num].to_numpy(), other.vehicles[num].to_numpy(), rtol=1e-9, atol=1e-9
        )
    assert fast.collisions == 0
    assert fast.trajectories["speed_mps"].max() > 10.0  # the vehicles did move


@settings(max_examples=12, deadline=None)
@given(
    seq=st.lists(st.integers(0, 2), min_size=2, max_size=9),
    v0=st.floats(0.0, 25.0),
    spread=st.floats(1.2, 4.0),
    grade=st.floats(-0.04, 0.04),
    dt=st.sampled_from([0.2, 0.5, 1.0]),
)
def test_streamlined_update_property_equals_general_and_never_collides(seq, v0, spread, grade, dt):
    """Property: random mixes of driver (with and without Eq. 2.7), CBTC and staged-bus
    vehicles on a ring, any start speed, spacing `spread` times the longest vehicle, any grade
    and step: the streamlined update gives the trajectories of the fully general update, and
    no vehicle ever comes closer than 0 m to its leader."""
    bus = tv.preset("urban-bus")
    classes = (
        driver(reaction_time=1.0),
        driver(name="cbtc", law="cbtc", reaction_time=1.0, failure_deceleration=float("inf")),
        driver(name="bus", vehicle=bus, emergency_deceleration=2.5, comfort_deceleration=1.0),
    )
    n = len(seq)
    ring = n * spread * 12.0
    sc = ms.Scenario(
        route=tv.Route.simple(ring, grade=grade, speed_limit=20.0),
        ring=True,
        classes=classes,
        demand=ms.Demand(kind="platoon", initial_speed=v0, class_sequence=tuple(seq)),
        duration=60.0,
        dt=dt,
        trajectories=True,
        trajectory_every=1,
    )
    fast = ms.run(sc)
    general = ms.run(sc, specialise=False)
    np.testing.assert_allclose(
        fast.trajectories.to_numpy(), general.trajectories.to_numpy(), rtol=1e-9, atol=1e-9
    )
    # from a feasible start (every gap at least the law's safe gap at v0) nobody collides
    spacing = ring / n
    lengths = [classes[k].vehicle.vehicle_length for k in seq]
    gaps = [spacing - lengths[k - 1] for k in range(n)]  # the leader of 0 is the last one
    need = [float(equilibrium_gap(classes[k].law_record(), v0, v0)) for k in seq]
    if all(g >= r for g, r in zip(gaps, need, strict=True)):
        assert fast.collisions == 0
        assert fast.vehicles["min_gap_m"].min() >= -1e-9


def test_collision_in_the_last_step_is_counted():
    """A leader braking at 9 m/s² (beyond the follower's assumed aF) 1 m ahead: after one 1 s
    step the follower's front is 2 m into the leader (by hand: leader 20·1 − 9/2 = 15.5 m,
    follower at −3 m/s² (20 + 17)/2 = 18.5 m). The run has just that step, so only the check of
    the final state sees it."""
    lead = ms.VehicleClass(name="lead", vehicle=CAR, law="trace", trace=((0.0, -9.0),))
    sc = ms.Scenario(
        route=tv.Route.simple(1e4, speed_limit=40.0),
        classes=(lead, driver()),
        demand=ms.Demand(
            kind="platoon", initial_speed=20.0, initial_gap=1.0, class_sequence=(0, 1)
        ),
        duration=1.0,
        dt=1.0,
    )
    res = ms.run(sc)
    assert res.collisions == 1
    assert res.vehicles["min_gap_m"].iloc[1] == pytest.approx(1.0 + 15.5 - 18.5)


def test_bad_scenarios_raise_named_errors():
    with pytest.raises(tv.ParameterError, match="reaction_time"):
        ms.Scenario(
            route=tv.Route.simple(100.0),
            classes=(driver(reaction_time=0.1),),
            demand=ms.Demand(),
            duration=10.0,
            dt=0.5,
        )
    with pytest.raises(tv.ParameterError, match="emergency_deceleration"):
        driver(emergency_deceleration=20.0)
    with pytest.raises(tv.ParameterError, match=r"demand\.flow"):
        ms.Demand(kind="flow", flow=-1.0)
    with pytest.raises(tv.ParameterError, match="law"):
        driver(law="telepathy")
    with pytest.raises(tv.ParameterError, match="class names must be unique"):
        ms.Scenario(
            route=tv.Route.simple(100.0),
            classes=(driver(), driver(reaction_time=2.0)),
            demand=ms.Demand(),
            duration=10.0,
        )


def test_automatic_train_protection_brakes_harder_than_the_driver():
    """With automatic_brake a train that meets a red signal too late for the service brake
    stops at the emergency deceleration aE (the driver alone brakes just as hard as needed)."""
    metro = tv.preset("metro")
    vmax = 80 / 3.6
    decs = {}
    for atp in (False, True):
        slow = ms.VehicleClass("slow", metro.replace(line_speed=20 / 3.6), law="fixed-block")
        fast = ms.VehicleClass(
            "fast", metro, law="fixed-block", sighting_margin=50.0, automatic_brake=atp
        )
        # 150 m blocks are shorter than the braking distance (176 m) on purpose: the late red
        with pytest.warns(ScenarioWarning, match="block_length: 1 × 150 m = 150 m"):
            sc = ms.Scenario(
                route=tv.Route.simple(6000.0, speed_limit=vmax),
                classes=(slow, fast),
                demand=ms.Demand(kind="max", vehicles=2, class_sequence=(0, 1)),
                duration=600.0,
                dt=0.2,
                trajectories=True,
                trajectory_every=1,
                block_length=150.0,
            )
        res = ms.run(sc)
        assert res.collisions == 0
        tr = res.trajectories
        decs[atp] = -tr[tr["vehicle"] == 1]["acceleration_mps2"].min()
    assert decs[True] == pytest.approx(metro.emergency_deceleration, rel=1e-6)
    assert decs[False] < decs[True]


def test_time_space_plot_thins_dense_lines():
    """With more vehicles on the line at once than ``max_lines``, every k-th vehicle is drawn
    (k = ceil(at once / max_lines)), and the title says so."""
    from matplotlib.collections import LineCollection

    sc = ms.Scenario(
        route=tv.Route.simple(3000.0, speed_limit=15.0),
        classes=(driver(),),
        demand=ms.Demand(kind="platoon", vehicles=30, initial_speed=5.0),
        duration=20.0,
        dt=0.5,
        trajectories=True,
        trajectory_every=1,
    )
    res = ms.run(sc)
    fig = plot_time_space(res)
    ax = fig.axes[0]
    assert "drawn" not in ax.get_title()
    fig = plot_time_space(res, max_lines=10)
    ax = fig.axes[0]
    assert "every 3rd drawn" in ax.get_title()
    (lc,) = [c for c in ax.collections if isinstance(c, LineCollection)]
    assert len(lc.get_segments()) == 10 * 39  # 10 vehicles, 40 points each


def test_results_do_not_depend_on_the_thread_count():
    sc = ms.load_scenario("signalised-street")
    sc = ms.Scenario(**{**sc.__dict__, "duration": 300.0})
    a = ms.run(sc, threads=1)
    b = ms.run(sc, threads=2)
    c = ms.run(sc)
    pd.testing.assert_frame_equal(a.vehicles, b.vehicles)
    pd.testing.assert_frame_equal(a.vehicles, c.vehicles)
    pd.testing.assert_frame_equal(a.detectors, c.detectors)


def _from(text: str) -> ms.Scenario:
    import tomllib

    from tractive.microsim.schema import scenario_from_dict

    return scenario_from_dict(tomllib.loads(text))


_PART = """
name = "part"
[line]
length = "3 km"
speed_limit = "50 km/h"
[[classes]]
vehicle = "car"
[demand]
kind = "flow"
flow = "1200/h"
[detectors]
points = ["0.001 km"]
sections = [["0 km", "1 km"]]
interval = "60 s"
[simulation]
duration = "90 s"
dt = "1 s"
"""


def test_the_last_partial_interval_is_divided_by_its_own_length():
    """Found by an audit: 10 vehicles in the last 30 s of a 60 s interval were 600 veh/h (so
    the mean 900 of a constant 1200 veh/h). Hand value: a constant 1200 veh/h is 1200 in
    every interval, and the summary's mean is the vehicles over the duration."""
    res = ms.run(_from(_PART))
    det = res.detectors
    assert det["interval_start_s"].tolist() == [0.0, 60.0]
    assert det["count"].tolist() == [20, 10]
    assert det["flow_veh_per_h"].tolist() == pytest.approx([1200.0, 1200.0])
    assert res.summary()["detector_flows"][0]["mean_flow_veh_per_h"] == pytest.approx(1200.0)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (('points = ["0.001 km"]', 'points = ["0 km"]'), "detectors"),
        (('kind = "flow"\nflow = "1200/h"', 'kind = "flow"\nflow = "1200/h"\ninitial_gap = "5 m"'),
         "demand.initial_gap"),
        (('kind = "flow"\nflow = "1200/h"', 'kind = "max"\nheadways = "poisson"'),
         "demand.headways"),
        (('kind = "flow"\nflow = "1200/h"', 'kind = "platoon"\nvehicles = 5\nstart = "100 s"'),
         "demand.start"),
    ],
)  # fmt: skip
def test_scenario_keys_that_count_nothing_or_do_nothing_are_refused(change, field):
    """Found by an audit: a detector at 0 m counted none of the vehicles entering there, and
    these demand keys were ignored without a word."""
    with pytest.raises(tv.ParameterError, match=rf"{field}"):
        _from(_PART.replace(*change))


def test_fixed_block_trains_on_a_line_with_stations_are_refused():
    """Found by an audit: fixed-block trains ran through the 7 stations of demo-urban (421.7 s
    with status ok, against 671 s for the line's trip): only the timetable law stops."""
    text = """
name = "fb"
[line]
route = "demo-urban"
[[classes]]
vehicle = "metro"
law = "fixed-block"
[demand]
kind = "max"
vehicles = 3
[simulation]
duration = "10 min"
dt = "0.5 s"
"""
    with pytest.raises(tv.ParameterError, match=r"classes\[0\]\.law: fixed-block trains do not"):
        _from(text)


def test_demand_above_capacity_warns():
    """3600 veh/h on one lane (about 1600 veh/h possible): the vehicles that could not enter
    were dropped with status ok."""
    text = _PART.replace('flow = "1200/h"', 'flow = "3600/h"')
    from tractive.errors import ScenarioWarning

    with pytest.warns(ScenarioWarning, match=r"could not enter"):
        ms.run(_from(text))


def test_a_light_offset_beyond_a_day_is_refused():
    text = (
        _PART + '[[lights]]\nposition = "2 km"\nred = "30 s"\ngreen = "30 s"\noffset = "1e300 s"\n'
    )
    with pytest.raises(tv.ParameterError, match=r"lights\[0\]\.offset: must be within"):
        _from(text)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (('kind = "flow"\nflow = "1200/h"', 'kind = "timetable"\nvehicles = 5\n'
          'departures = ["0 s", "30 s"]'), "demand.vehicles"),
        (('vehicle = "car"', 'vehicle = "car"\nshare = 0.5'), None),
        (('kind = "flow"\nflow = "1200/h"', 'kind = "platoon"\nvehicles = 3'), None),
    ],
)  # fmt: skip
def test_demand_and_class_keys_the_demand_would_ignore_are_refused(change, field):
    """Found by an audit: 5 vehicles beside 2 departures (2 entered), a share beside a class
    sequence and a class entry speed in a platoon were ignored without a word."""
    text = _PART.replace(*change)
    if field is None:  # the share and the entry speed alone are used: no error
        _from(text)
        return
    with pytest.raises(tv.ParameterError, match=rf"{field}: is not used with departures"):
        _from(text)
    seq = _PART.replace('vehicle = "car"', 'vehicle = "car"\nshare = 0.5').replace(
        'flow = "1200/h"', 'flow = "1200/h"\nclass_sequence = [0]'
    )
    with pytest.raises(tv.ParameterError, match=r"classes\[0\]\.share: is not used"):
        _from(seq)
    plat = _PART.replace('vehicle = "car"', 'vehicle = "car"\nentry_speed = "30 km/h"').replace(
        'kind = "flow"\nflow = "1200/h"', 'kind = "platoon"\nvehicles = 3'
    )
    with pytest.raises(tv.ParameterError, match=r"classes\[0\]\.entry_speed: is not used"):
        _from(plat)


def test_blocks_too_short_to_stop_a_train_warn():
    """Found by an audit: a given block_length below the braking distance (20 m blocks at
    80 km/h, aE 1.4 m/s²: 176 m) ran "ok" with gaps a brick-wall stop cannot keep. The seed's
    rule (§2.5.5) is (n − 2)·LB >= v²/(2·aE); with 2 aspects the sighting margin LE is the only
    room; the default block length (the rule itself) does not warn."""
    metro = tv.preset("metro")
    vmax = 80 / 3.6
    need = vmax**2 / (2 * metro.emergency_deceleration)

    def scenario(**kw):
        return ms.Scenario(
            route=tv.Route.simple(3000.0, speed_limit=vmax),
            classes=(ms.VehicleClass("metro", metro, law="fixed-block", **kw.pop("cls", {})),),
            demand=ms.Demand(kind="max", vehicles=2), duration=60.0, dt=0.5, **kw)  # fmt: skip

    with pytest.warns(ScenarioWarning, match=f"1 × 20 m = 20 m is shorter than the emergency "
                      f"braking distance {need:.0f} m of class metro from 80 km/h"):  # fmt: skip
        scenario(block_length=20.0)
    with pytest.warns(ScenarioWarning, match="2 × 80 m = 160 m"):
        scenario(aspects=4, block_length=80.0)  # 160 m < 176 m
    with pytest.warns(ScenarioWarning, match=r"classes\[0\]\.sighting_margin: 150 m"):
        scenario(aspects=2, block_length=500.0, cls={"sighting_margin": 150.0})
    with warnings.catch_warnings():
        warnings.simplefilter("error", ScenarioWarning)
        scenario()  # LB = the braking distance
        scenario(block_length=need)
        scenario(aspects=4, block_length=need / 2)
        scenario(aspects=2, block_length=300.0, cls={"sighting_margin": need + 1.0})
