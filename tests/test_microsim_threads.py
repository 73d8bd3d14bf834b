"""The thread choice of ``microsim.run`` (:class:`ThreadChooser`): its decisions from injected
measurements (no timing), the parallel chunk size and the TBB preload."""

from __future__ import annotations

import subprocess
import sys

import pytest

from tractive.microsim import ThreadChooser, runner


def drive(ch: ThreadChooser, chunks: int, cost, cpu, queued=None) -> list[tuple[int, bool]]:  # type: ignore[no-untyped-def]
    """Run ``chunks`` chunks: ``cost(i, threads)`` s per update, ``cpu(i, threads)`` CPU-s and
    ``queued(i, threads)`` s waiting for a CPU per wall-s of chunk ``i`` (``queued`` None: not
    known); returns the (threads, short) of every chunk."""
    seen = []
    for i in range(chunks):
        t, short = ch.next()
        seen.append((t, short))
        updates = 0.25e6 if short else 1e6
        wall = cost(i, t) * updates
        q = None if queued is None else queued(i, t) * wall
        ch.record(t, wall, updates, cpu(i, t) * wall, q)
    return seen


def quiet_cpu(i: int, t: int) -> float:
    return float(t)  # every thread gets a core


def test_a_quiet_machine_keeps_all_threads_without_measuring_one():
    """Quiet (2 CPU-s per wall-s on 2 threads): a short first chunk, then all threads; one
    thread is probed (short) only every `reprobe` chunks, and kept off unless clearly faster."""
    ch = ThreadChooser(2, reprobe=10)
    seen = drive(ch, 25, lambda i, t: 1.0 if t == 2 else 1.7, quiet_cpu)
    assert seen[0] == (2, True)
    assert seen[1:11] == [(2, False)] * 10
    assert seen[11] == (1, True)  # the periodic probe
    assert seen[12:22] == [(2, False)] * 10 and seen[22] == (1, True)
    assert ch.best() == 2 and not ch.contended


def test_a_taken_core_switches_to_one_thread_and_back():
    """Another process takes a core from chunk 5 to 30 (1.2 CPU-s per wall-s on 2 threads, two
    threads slower): the next chunk runs one thread and one thread is kept; all threads are
    probed in short chunks after 8, 16, 32 ... chunks; once the core is free again the probe
    shows it and all threads come back."""
    busy = range(5, 30)

    def cost(i: int, t: int) -> float:
        if i in busy:
            return 2.0 if t == 2 else 1.0
        return 0.6 if t == 2 else 1.0

    def cpu(i: int, t: int) -> float:
        return (1.2 if t == 2 else 1.0) if i in busy else float(t)

    def queued(i: int, t: int) -> float:  # waiting for a CPU (Linux run-queue figures)
        return 0.6 if i in busy and t == 2 else 0.0

    ch = ThreadChooser(2, reprobe=64, wait=8)
    seen = drive(ch, 60, cost, cpu, queued)
    assert seen[:6] == [(2, True)] + [(2, False)] * 5  # chunk 5 shows the taken core
    assert seen[6] == (1, False)  # one thread for a chunk: kept (two were slower)
    assert seen[7:15] == [(1, False)] * 8
    assert seen[15] == (2, True)  # probe after 8 chunks: still busy
    assert seen[16:32] == [(1, False)] * 16  # then after 16
    assert seen[32] == (2, True)  # chunk 32: quiet again, the probe shows it
    assert seen[33:40] == [(2, False)] * 7 and ch.best() == 2


def test_a_taken_core_keeps_all_threads_when_they_stay_clearly_faster():
    """Many cores and one taken (7 of 8 CPU-s): one thread is tried once, all threads stay
    (clearly faster) and one thread is tried again only after `hold` chunks (8, then 16)."""
    ch = ThreadChooser(8, reprobe=64, wait=8)
    seen = drive(
        ch,
        30,
        lambda i, t: 1.0 if t == 8 else 5.0,
        lambda i, t: 6.0 if t == 8 else 1,
        lambda i, t: 0.6 if t == 8 else 0.0,
    )
    assert seen[:3] == [(8, True), (1, False), (8, False)]
    ones = [i for i, (t, _) in enumerate(seen) if t == 1]
    assert ones == [1, 10, 27]  # hold 8, then 16 chunks of all threads between the tries
    assert ch.best() == 8


def test_rates_within_the_margin_follow_the_cpu_evidence():
    """Equal rates, or all threads 20 % faster: a taken core keeps one thread (all must be
    faster by more than 1 / busy_margin); a free one keeps all threads."""
    for many in (1.0, 1 / 1.2):
        ch = ThreadChooser(2)
        seen = drive(
            ch,
            4,
            lambda i, t, m=many: m if t == 2 else 1.0,
            lambda i, t: 1.3 if t == 2 else 1,
            lambda i, t: 0.6 if t == 2 else 0.0,
        )
        assert seen[:3] == [(2, True), (1, False), (1, False)] and ch.best() == 1
    ch = ThreadChooser(2, reprobe=3)
    seen = drive(ch, 6, lambda i, t: 1.0 if t == 2 else 0.95, quiet_cpu)  # one 5 % faster
    assert seen[4] == (1, True) and seen[5] == (2, False) and ch.best() == 2


def test_one_thread_clearly_faster_on_a_quiet_machine_is_kept():
    """A small run where the parallel overhead outweighs the second core: the periodic probe
    finds one thread faster by more than 1 / margin and keeps it; the short probes of all
    threads (quiet, but slower) do not bring them back."""
    ch = ThreadChooser(2, reprobe=4, wait=2)
    seen = drive(ch, 20, lambda i, t: 1.5 if t == 2 else 1.0, quiet_cpu)
    assert seen[5] == (1, True)
    assert [t for t, _ in seen[6:]].count(1) > 10 and ch.best() == 1


def test_run_queue_waits_confirm_the_cpu_evidence_where_known():
    """A first chunk with little CPU time (threads waking up) but no wait for a CPU is quiet;
    little CPU time and waiting for a CPU 60 % of the wall time is a taken core."""
    ch = ThreadChooser(2)
    seen = drive(ch, 5, lambda i, t: 1.0, lambda i, t: 1.3 if i == 0 else 2.0, lambda i, t: 0.01)
    assert seen == [(2, True)] + [(2, False)] * 4 and not ch.contended
    ch = ThreadChooser(2)
    seen = drive(ch, 3, lambda i, t: 1.0, lambda i, t: 1.5, lambda i, t: 0.6 if t == 2 else 0.0)
    assert seen == [(2, True), (1, False), (1, False)] and ch.contended
    ch = ThreadChooser(2)
    seen = drive(ch, 3, lambda i, t: 1.0, lambda i, t: 2.0, lambda i, t: 0.6)
    assert seen == [(2, True), (2, False), (2, False)] and not ch.contended  # all CPU time


def test_without_run_queue_figures_only_much_less_cpu_time_is_a_taken_core():
    """Where the waits are not known (not Linux), CPU time alone decides, with a stricter bound
    (busy_unknown_queue = 0.6 CPU-s per wall-s per thread): 1.5 of 2 (a serial share of each
    step, sleeping workers) keeps all threads; 1.0 of 2 (a core taken) tries one thread."""
    ch = ThreadChooser(2)
    seen = drive(ch, 4, lambda i, t: 1.0, lambda i, t: 1.5 if t == 2 else 1.0)
    assert seen == [(2, True)] + [(2, False)] * 3 and not ch.contended
    ch = ThreadChooser(2)
    seen = drive(ch, 3, lambda i, t: 1.0, lambda i, t: 1.0)
    assert seen[1] == (1, False) and ch.contended


def test_a_fixed_thread_count_is_checked():
    """``run(threads=k)`` needs 1 <= k <= numba's thread count: a ParameterError naming it."""
    import numba
    import pytest

    from tractive.drive.route import Route
    from tractive.errors import ParameterError
    from tractive.microsim import Demand, Scenario, VehicleClass, run
    from tractive.physics.vehicle import preset

    sc = Scenario(
        route=Route.simple(500.0),
        classes=(VehicleClass("car", preset("car")),),
        demand=Demand(kind="max", vehicles=2),
        duration=5.0,
    )
    for bad in (0, -1, numba.config.NUMBA_NUM_THREADS + 1, 1.5, True):
        with pytest.raises(ParameterError, match="threads: must be an integer in"):
            run(sc, threads=bad)


def test_run_queue_seconds_where_linux_keeps_them():
    q = runner.run_queue_seconds()
    assert q is None or (q[0] > 0 and q[1] >= 0)


def test_fixed_and_single_thread_choosers_do_not_measure():
    fixed = ThreadChooser(2, fixed=True)
    assert fixed.next() == (2, False) and fixed.options == [2]
    fixed.record(2, 1.0, 1e6, 0.5)
    assert fixed.next() == (2, False) and fixed.rate == {}
    single = ThreadChooser(1)
    assert single.next() == (1, False)
    empty = ThreadChooser(2)
    empty.record(2, 0.0, 0.0, 0.0)  # a chunk without updates is not measured
    assert empty.next() == (2, True) and empty.rate == {}


def test_parallel_chunk_splits_small_runs():
    assert runner.parallel_chunk(100_000) == runner.PARALLEL_CHUNK
    assert runner.parallel_chunk(16_000) == 1000
    assert runner.parallel_chunk(10) == 256


def test_preload_tbb_is_safe_to_call_again():
    from tractive import _jit

    assert _jit.preload_tbb() == _jit.TBB_PRELOADED


FRESH_RUN = """
import dataclasses, types
import numba.np.ufunc.parallel as parallel
from tractive import microsim
from tractive.microsim import kernel
layer_up = []

def advance_for(simple, plain):
    advance = kernel.advance_for(simple, plain)

    def first_call_sees(*args):
        layer_up.append(parallel._is_initialized)
        return advance(*args)
    return first_call_sees

s = microsim.load_scenario({name!r})
r = microsim.run(dataclasses.replace(s, duration=120.0), kernel=types.SimpleNamespace(
    advance_for=advance_for))
print(len(r.vehicles), layer_up[0])
"""


@pytest.mark.parametrize("name", ["car-platoon", "signalised-street"])
def test_a_fresh_process_starts_the_threading_layer_before_the_kernel(name):
    """numba issue 8578: a cached kernel whose parallel loop is in a function it calls (advance_*
    calling _step_*) crashed (SIGSEGV) on its first call in a fresh process when numba's
    threading layer was not up yet; every web job process did (seen with a warm cache).
    ``microsim.run`` starts the layer before its first kernel call: a fresh interpreter checks
    that the layer is up at that call, and that the run finishes."""
    proc = subprocess.run(
        [sys.executable, "-c", FRESH_RUN.format(name=name)],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert proc.returncode == 0, f"exit {proc.returncode}: {proc.stderr[-2000:]}"
    vehicles, layer_up = proc.stdout.split()[-2:]
    assert int(vehicles) > 0
    assert layer_up == "True", "the first kernel call came before numba's threading layer"
