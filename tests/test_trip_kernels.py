"""The kernels' entry points of one trip (:func:`tractive.drive.route_kernel.route_trip`,
:func:`tractive.drive.cycle_kernel.cycle_trip`: the run started and the initial TRAJ row written
in the kernel) and the OCV lookup of the trip kernels (:func:`tractive.drive._kernel_common.ocv`,
a search from the cell of the last step).

References: the vehicle's and the route's or cycle's own values for the initial row,
``np.interp`` for the OCV curve, a trip run in many small chunks for the continuation, and the
uncompiled kernel computing every step in full for the repeated steps of a recorded cruise.
"""

from __future__ import annotations

import sys

import numpy as np
import pytest

import tractive as T
from tractive import kernel as K
from tractive import reference
from tractive.drive import _kernel_common as C
from tractive.drive.options import DriverOptions
from tractive.physics import records as R
from tractive.physics.records import PH_CRUISE, PH_DWELL

G = 9.80665


def _initial_row_expected(trip: T.Trip, v0: float, grade: float, vlim: float, vtarget: float):  # type: ignore[no-untyped-def]
    veh = trip.vehicle
    eta0 = veh.stage_arrays()[1][0]
    soc0 = veh.battery.initial_soc if veh.battery is not None else 0.0
    return {
        "t": 0.0, "s": 0.0, "v": v0, "a": 0.0, "j": 0.0,
        "phase": PH_DWELL if v0 == 0 else PH_CRUISE, "ft": 0.0, "fb": 0.0, "feb": 0.0,
        "froll": 0.0, "fair": 0.0, "fgrav": veh.total_mass * G * grade / np.sqrt(1 + grade**2),
        "grade": grade, "vlim": vlim, "eta": eta0, "feas": 1.0, "vtarget": vtarget,
        "soc": soc0, "pbat": 0.0, "pfuel": 0.0, "weng": 0.0,
    }  # fmt: skip


@pytest.mark.parametrize("vehicle", ["car", "bev-car", "hybrid-car"])
def test_cycle_trip_starts_the_run_and_writes_the_initial_row(vehicle: str) -> None:
    """The kernel's row 0 and start of the RUN record are the cycle's first sample at rest,
    the vehicle's ηT, line speed and initial SOC, Fgrav of the first grade."""
    cyc = T.DriveCycle(
        np.array([0.0, 10.0, 20.0]),
        np.array([0.0, 10.0, 0.0]),
        np.array([0.03, 0.03, 0.0]),
        name="hill",
    )
    trip = T.follow_cycle(vehicle, cyc, dt=1.0)
    row = trip.trajectory[0]
    want = _initial_row_expected(trip, 0.0, 0.03, trip.vehicle.line_speed, 0.0)
    for name, value in want.items():
        assert row[name] == pytest.approx(value, rel=1e-12, abs=1e-12), name
    assert trip.run["v0"][0] == 0.0
    assert trip.initial_soc == pytest.approx(want["soc"]) or not trip.electric


def test_route_trip_starts_the_run_at_the_initial_speed() -> None:
    """Starting at 10 m/s: row 0 cruising at v0 with the first limit (capped by the line speed)
    as limit and target, Fgrav of the first grade; the RUN record starts at v0."""
    rt = T.Route.from_dict(
        {
            "name": "start",
            "length": "2 km",
            "stops": [{"position": "2 km"}],
            "grades": [{"from": "0 m", "grade": "2 %"}, {"from": "1 km", "grade": "0 %"}],
            "limits": [{"from": "0 m", "speed": "60 km/h"}],
        }
    )
    trip = T.simulate("electric-bus", rt, dt=0.1, initial_speed=10.0)
    vlim = min(trip.vehicle.line_speed, 60 / 3.6)
    want = _initial_row_expected(trip, 10.0, 0.02, vlim, vlim)
    row = trip.trajectory[0]
    for name, value in want.items():
        assert row[name] == pytest.approx(value, rel=1e-12, abs=1e-12), name
    assert trip.run["v0"][0] == 10.0
    assert trip.max_speed >= 10.0


def test_simulate_in_small_chunks_equals_one_run() -> None:
    """With ``progress`` the trip runs in ~50 buffers (route_trip, then route_chunk): the same
    trajectory, ledger and final state as one buffer."""
    whole = T.simulate("electric-bus", "demo-urban", dt=0.1)
    calls: list[tuple[float, float]] = []
    parts = T.simulate(
        "electric-bus", "demo-urban", dt=0.1, progress=lambda d, t: calls.append((d, t))
    )
    assert len(calls) > 10
    assert parts.records.shape == whole.records.shape
    np.testing.assert_array_equal(parts.records, whole.records)
    np.testing.assert_array_equal(parts.ledger_record.view(float), whole.ledger_record.view(float))
    assert parts.summary() == whole.summary()


def test_ocv_search_from_any_cell_is_the_interpolated_curve() -> None:
    """Voc from every start cell equals np.interp of the curve (constant beyond its ends), and
    the cell returned is the last point below SOC, wherever the search started."""
    soc_axis = np.array([0.0, 0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 1.0, 1.0, 1.0])
    volts = np.array([3.0, 3.3, 3.45, 3.6, 3.7, 3.85, 4.05, 4.2, 4.2, 4.2])
    n = 8  # points in use; the rest is padding
    socs = np.concatenate([np.linspace(-0.1, 1.1, 97), soc_axis[:n]])
    for soc in socs:
        want = np.interp(soc, soc_axis[:n], volts[:n])
        below = np.nonzero(soc_axis[1:n] < soc)[0]
        cell = int(below[-1]) + 1 if below.size else 0
        for start in range(n):
            voc, j = C.ocv(soc_axis, volts, n, float(soc), start)
            assert voc == pytest.approx(want, rel=1e-14), (soc, start)
            assert j == cell, (soc, start)


def _cruise_route() -> T.Route:
    """Long cruises at 50 and 70 km/h crossing grade changes and a higher and a lower limit."""
    return T.Route(
        length=4000.0,
        grade_positions=[0.0, 800.0, 1900.0, 3100.0],
        grades=[0.0, 0.02, -0.03, 0.01],
        limit_positions=[0.0, 1200.0, 2600.0],
        speed_limits=[50 / 3.6, 70 / 3.6, 40 / 3.6],
        stop_positions=[0.0, 2200.0, 4000.0],
        dwell_times=[0.0, 10.0, 0.0],
        name="cruise",
    )


@pytest.mark.parametrize(
    ("vehicle", "coast"), [("electric-bus", 0.0), ("petrol-car", 0.0), ("tram", 300.0)]
)
def test_repeated_cruise_steps_are_the_full_steps(vehicle: str, coast: float) -> None:
    """A recorded steady cruise repeats its step (``route_kernel.REPEAT_CRUISE``) until a rule
    that depends on the position could act. Reference: the uncompiled kernel with every step
    computed in full (REPEAT_CRUISE False). With the same arithmetic (the uncompiled kernel
    with the repetition) every row, the final state, the ledger and the phase totals are the
    same bit for bit (the fuel of an engine too; with coasting); the compiled kernel, whose
    fastmath flags may reorder a rounding, agrees with it to 1e-9."""
    ref = reference.load()
    ref_kernel = sys.modules["tractive.drive.route_kernel_reference"]
    vr = R.pack_vehicle(T.preset(vehicle))
    args = (*vr, R.pack_driver(DriverOptions(coast_distance=coast)),
            *R.pack_route(_cruise_route()), 0.1)  # fmt: skip

    def run(mod: object) -> list[np.ndarray]:
        runs, led, acc = R.new_runs(1, 0.0)
        traj = np.zeros(20_000, dtype=R.TRAJ)
        k = mod.route_chunk(*args, runs, led, acc, traj, 20_000)  # type: ignore[attr-defined]
        assert bool(runs["done"][0]) and k < 20_000
        state = np.array([float(runs[name][0]) for name in R.RUN.names or ()])
        return [R.as_floats(traj[:k], R.NREC), state, R.as_floats(led, R.NLEDGER),
                R.as_floats(acc, R.NACC)]  # fmt: skip

    compiled = run(K)
    assert ref_kernel.REPEAT_CRUISE
    repeated = run(ref)
    ref_kernel.REPEAT_CRUISE = False
    try:
        full = run(ref)
    finally:
        ref_kernel.REPEAT_CRUISE = True
    rows = repeated[0]
    steady = (rows[1:, K.R_PHASE] == PH_CRUISE) & (rows[1:, K.R_V] == rows[:-1, K.R_V])
    assert steady.sum() > 1000  # the repetition had work to do
    # the regenerated power of a row is the step's increase of the ledger's regen (a growing
    # sum): repeated or computed again, it may differ in the last bits
    np.testing.assert_allclose(repeated[0][:, R.R_PREC], full[0][:, R.R_PREC], rtol=1e-12)
    repeated[0][:, R.R_PREC] = full[0][:, R.R_PREC]
    for got, want in zip(repeated, full, strict=True):
        np.testing.assert_array_equal(got, want)
    for got, want in zip(compiled, full, strict=True):
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize(
    ("vehicle", "kind"),
    [("series-hybrid-car", "KIND_SERIES"), ("hybrid-car", "KIND_PARALLEL"),
     ("bev-car", "KIND_GENERAL"), ("petrol-car", "KIND_GENERAL"), ("car", "KIND_GENERAL")],
)  # fmt: skip
def test_a_hybrids_own_cycle_loop_gives_the_general_loops_results(vehicle: str, kind: str) -> None:
    """kernel_kind sends a series or parallel hybrid to the loop compiled for it alone
    (cycle_trip_series, cycle_trip_parallel, cycle_many_*: follow_cycle's and
    follow_cycle_many's choice); on UDDS and a graded trace its trajectory, run, ledger and
    phase totals equal those of the general loop (cycle_trip) to roundings (1e-9, the
    tolerance of the golden and reference tests: with fastmath "arcp" each loop's LLVM shares
    the reciprocals of its own basic blocks; measured ≤ 5e-11 absolute), and so do the
    batch's entries."""
    from tractive.drive import cycle_kernel as CK

    veh = T.preset(vehicle)
    vr = R.pack_vehicle(veh)
    assert CK.kernel_kind(vr.params) == getattr(CK, kind)
    assert CK.TRIP_ENTRIES[getattr(CK, kind)] is not CK.cycle_trip or kind == "KIND_GENERAL"
    drv = R.pack_driver(DriverOptions())
    hill = T.DriveCycle(np.arange(0.0, 121.0, 10.0),
                        np.array([0, 8, 14, 14, 9, 0, 0, 6, 12, 12, 5, 0, 0.0]),
                        np.array([0.04, 0.04, -0.03, -0.03, 0.0, 0.02, 0.02, -0.05, 0.01, 0.0,
                                  0.0, 0.0, 0.0]), name="hill")  # fmt: skip
    for cyc in (T.load_cycle("udds"), hill):
        samples = R.pack_cycle(cyc)
        n = int(np.ceil(samples["t"][-1])) + 2
        out = []
        for kernel in (CK.cycle_trip, CK.TRIP_ENTRIES[getattr(CK, kind)]):
            run, led, acc = R.new_runs(1, 0.0, vr.params)
            traj = np.zeros(n + 1, dtype=R.TRAJ)
            k = kernel(vr.params, vr.stages, vr.curve, vr.motors, drv, samples, 1.0, run, led,
                       acc, traj, n)  # fmt: skip
            out.append((R.as_floats(traj[: k + 1], R.NREC), R.as_floats(led, R.NLEDGER),
                        R.as_floats(acc, R.NACC),
                        np.array([run[f] for f in R.RUN.names], dtype=float)))  # fmt: skip
        for a, b in zip(*out, strict=True):
            np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)
        many = []
        for kernel in (CK.cycle_many, CK.MANY_ENTRIES[getattr(CK, kind)]):
            runs, leds, accs = R.new_runs(1, float(samples["v"][0]), vr.params)
            kernel(vr.params, vr.stages, vr.curve, vr.motors, drv, samples, 1.0, runs, leds, accs,
                   np.zeros(1, dtype=R.TRAJ), n)  # fmt: skip
            many.append(R.as_floats(leds, R.NLEDGER))
        np.testing.assert_allclose(many[0], many[1], rtol=1e-9, atol=1e-9)
