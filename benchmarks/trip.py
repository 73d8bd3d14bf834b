"""Speed of the core: route trips, drive cycles and batches of vehicle variants.

Prints steps per second for the demo trip at dt = 0.1 s, the time of a 10 km route at dt = 0.1 s,
the time of one UDDS cycle, and the time of 10,000 variants with simulate_many / follow_cycle_many.
Each single trip is split into the kernel call alone and the Python around it (packing, buffers,
the Trip), both best of the repeats, and the kernel's time per step.
Goals (issue 2, on a 2-core machine): 10 km route < 5 ms, one UDDS < 1 ms, 10,000 variants < 2 s;
the single-trip goals of the trip brief: 10 km route <= 0.5 ms, one UDDS <= 0.1 ms; issue 10: the
same for the electric powertrain model (bev-car) beside the old constant chain (car).

The same work timed beside the baseline code (the ratio of the same run, and the goals scaled
by it) is benchmarks/trip_vs_base.py.

Run: python benchmarks/trip.py
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
from trip_vs_base import TEN_KM

from tractive import Route, follow_cycle, follow_cycle_many, simulate, simulate_many
from tractive.drive import cycle_kernel as CK
from tractive.drive import route_kernel as RK


def best_of(fn, repeat: int = 7) -> float:  # type: ignore[no-untyped-def]
    fn()  # warm-up (numba compile or cache load)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def split(fn: Callable[[], Any], repeat: int = 7) -> tuple[float, float, int]:
    """(whole call s, kernel calls alone s, steps) of ``fn``, each the best of ``repeat``: the
    kernel entry points used by the trip module are wrapped with a timer while ``fn`` runs."""
    fn()
    spent = [0.0, 0]

    def timed(kernel: Any) -> Any:
        def call(*args: Any) -> Any:
            t0 = time.perf_counter()
            k = kernel(*args)
            spent[0] += time.perf_counter() - t0
            spent[1] += int(k)
            return k

        return call

    # the entry points of one trip, by the loop's kind, in the kernels' dicts (the objects the
    # trip module reads): each wrapped for the call
    tables = (RK.TRIP_ENTRIES, RK.CHUNK_ENTRIES, CK.TRIP_ENTRIES)
    saved = [dict(table) for table in tables]
    for table in tables:
        for kind, kernel in list(table.items()):
            table[kind] = timed(kernel)
    whole, alone, steps = [], [], 0
    try:
        for _ in range(repeat):
            spent[0], spent[1] = 0.0, 0
            t0 = time.perf_counter()
            fn()
            whole.append(time.perf_counter() - t0)
            alone.append(spent[0])
            steps = int(spent[1])
    finally:
        for table, kept in zip(tables, saved, strict=True):
            table.update(kept)
    return min(whole), min(alone), steps


def show_split(label: str, fn: Callable[[], Any]) -> None:
    whole, alone, steps = split(fn)
    print(
        f"  {label}: whole call {whole * 1e3:.3f} ms = kernel {alone * 1e3:.3f} ms "
        f"({alone / max(steps, 1) * 1e9:.1f} ns/step, {steps} steps) "
        f"+ Python {(whole - alone) * 1e6:.0f} us"
    )


def main() -> None:
    demo = simulate("electric-bus", "demo-urban", dt=0.1)
    steps = demo.records.shape[0] - 1
    t_demo = best_of(lambda: simulate("electric-bus", "demo-urban", dt=0.1))
    print(
        f"demo trip (5.2 km, dt=0.1 s): {steps} steps in {t_demo * 1e3:.2f} ms "
        f"= {steps / t_demo / 1e6:.2f} M steps/s (with records and Trip construction)"
    )

    ten = Route.from_dict(TEN_KM)
    tr = simulate("electric-bus", ten, dt=0.1)
    t_ten = best_of(lambda: simulate("electric-bus", ten, dt=0.1))
    print(
        f"10 km route, 17 stops (dt=0.1 s): {tr.records.shape[0] - 1} steps in "
        f"{t_ten * 1e3:.2f} ms (goal < 5 ms; <= 0.5 ms)"
    )

    t_udds = best_of(lambda: follow_cycle("car", "udds", dt=1.0))
    print(f"one UDDS cycle (dt=1 s): {t_udds * 1e3:.3f} ms (goal < 1 ms; <= 0.1 ms)")
    t_ev = best_of(lambda: follow_cycle("bev-car", "udds", dt=1.0))
    print(
        f"one UDDS cycle (dt=1 s), old model (car, constant chain) vs new (bev-car, drive "
        f"losses + battery + SOC): {t_udds * 1e3:.3f} ms | {t_ev * 1e3:.3f} ms (goal <= 0.1 ms)"
    )
    t_ice = best_of(lambda: follow_cycle("petrol-car", "udds", dt=1.0))
    print(
        f"one UDDS cycle (dt=1 s), old model (car, constant chain) vs new (petrol-car, engine "
        f"map + fuel): {t_udds * 1e3:.3f} ms | {t_ice * 1e3:.3f} ms (goal <= 0.1 ms)"
    )
    for name, what in (("hybrid-car", "parallel hybrid"), ("series-hybrid-car", "series hybrid")):
        t_h = best_of(lambda name=name: follow_cycle(name, "udds", dt=1.0))
        print(
            f"one UDDS cycle (dt=1 s), old model (car) vs new ({name}, {what}, one run from its "
            f"start SOC): {t_udds * 1e3:.3f} ms | {t_h * 1e3:.3f} ms (goal <= 0.1 ms)"
        )
    t_udds01 = best_of(lambda: follow_cycle("car", "udds", dt=0.1))
    print(f"one UDDS cycle (dt=0.1 s): {t_udds01 * 1e3:.3f} ms")

    n = 10_000
    masses = np.linspace(12_000.0, 16_000.0, n)
    t_many = best_of(
        lambda: simulate_many("electric-bus", "demo-urban", dt=0.1, empty_mass=masses), repeat=3
    )
    print(
        f"simulate_many: {n} variants on demo-urban (dt=0.1 s): {t_many:.3f} s "
        f"= {n * steps / t_many / 1e6:.1f} M equivalent vehicle-steps/s (goal < 2 s)"
    )
    r0 = np.linspace(0.008, 0.015, n)
    t_cyc = best_of(
        lambda: follow_cycle_many("car", "udds", dt=1.0, rolling_coefficient=r0), repeat=3
    )
    print(f"follow_cycle_many: {n} variants on UDDS (dt=1 s): {t_cyc:.3f} s")
    m_ev = np.linspace(1600.0, 2400.0, n)
    t_cyc_ev = best_of(
        lambda: follow_cycle_many("bev-car", "udds", dt=1.0, empty_mass=m_ev), repeat=3
    )
    print(
        f"follow_cycle_many: {n} variants on UDDS, old model (car) vs new (bev-car): "
        f"{t_cyc:.3f} s | {t_cyc_ev:.3f} s (goal <= 1 s)"
    )

    t_cyc_ice = best_of(
        lambda: follow_cycle_many("petrol-car", "udds", dt=1.0, empty_mass=m_ev - 400.0), repeat=3
    )
    print(
        f"follow_cycle_many: {n} variants on UDDS, old model (car) vs new (petrol-car): "
        f"{t_cyc:.3f} s | {t_cyc_ice:.3f} s (goal <= 1 s)"
    )

    print("per-call split (best of 7 each; the Python part includes the timer, ~1 us):")
    show_split("demo trip dt=0.1", lambda: simulate("electric-bus", "demo-urban", dt=0.1))
    show_split("10 km route dt=0.1", lambda: simulate("electric-bus", ten, dt=0.1))
    show_split("UDDS dt=1", lambda: follow_cycle("car", "udds", dt=1.0))
    show_split("UDDS dt=1 bev-car", lambda: follow_cycle("bev-car", "udds", dt=1.0))
    show_split("UDDS dt=1 petrol-car", lambda: follow_cycle("petrol-car", "udds", dt=1.0))
    show_split("UDDS dt=0.1", lambda: follow_cycle("car", "udds", dt=0.1))


if __name__ == "__main__":
    main()
