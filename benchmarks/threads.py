"""Line microsimulation: vehicle updates per second on straight lines and rings, without and with
5 traffic lights, on 2 threads and on 1 thread, on a quiet machine and with one competing busy
process, and the thread choice of ``microsim.run`` (issue "One data model ...", item 4).

Each row: the default run (``threads=None``: ``microsim.run`` measures all threads against one
thread and keeps the faster, see ``microsim.ThreadChooser``), the run fixed at 2 threads and
fixed at 1 thread, best of ``--repeats``; "competing" starts a Python busy loop on this machine
for the row (it takes one core). The goal: the default run is never slower than 0.9x the same
run on one thread.

Run: python benchmarks/threads.py [--vehicles 100000] [--steps 100] [--repeats 3]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

import numba

import tractive as tv
from tractive import microsim as ms

SPEED = 13.89  # m/s, as in microsim_vs_sumo.py
GAP = 1.0 * SPEED + 2.5 + 3.0  # tau·v + minGap + 3 m
LENGTH = 5.0


def car_class() -> ms.VehicleClass:
    vehicle = tv.Vehicle(
        name="car",
        empty_mass=1000.0,
        rotating_mass_factor=0.0,
        max_power=500e3,
        max_tractive_force=20e3,
        rolling_coefficient=0.0,
        drag_coefficient=0.0,
        line_speed=55.56,
        comfort_acceleration=2.6,
        service_deceleration=4.5,
        emergency_deceleration=9.0,
        reaction_time=1.0,
        vehicle_length=LENGTH,
    )
    return ms.VehicleClass(
        "car", vehicle, reaction_time=1.0, emergency_deceleration=4.5, failure_deceleration=4.5,
        min_gap=2.5,
    )  # fmt: skip


def scenario(n: int, steps: int, ring: bool, lights: int) -> ms.Scenario:
    spacing = GAP + LENGTH
    length = n * spacing if ring else n * spacing + 2.0 * SPEED * steps + 1000.0
    lts = tuple(
        ms.TrafficLight(position=length * (k + 1) / (lights + 1), red=30.0, green=30.0)
        for k in range(lights)
    )
    return ms.Scenario(
        route=tv.Route.simple(length, speed_limit=SPEED),
        classes=(car_class(),),
        demand=ms.Demand(kind="platoon", vehicles=n, initial_speed=SPEED, initial_gap=GAP),
        duration=float(steps),
        dt=1.0,
        ring=ring,
        lights=lts,
        name=f"{'ring' if ring else 'straight'}, {lights} lights",
    )


def rate(sc: ms.Scenario, threads: int | None, repeats: int) -> float:
    best = 0.0
    for _ in range(repeats):
        res = ms.run(sc, threads=threads)
        best = max(best, res.extra["updates"] / res.wall_time)
    return best / 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vehicles", type=int, default=100_000)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    nthreads = numba.config.NUMBA_NUM_THREADS
    print(f"machine: {os.cpu_count()} CPUs, numba {numba.__version__} with {nthreads} threads, ")
    print(f"{args.vehicles:,} vehicles, {args.steps} steps of 1 s, best of {args.repeats}")
    cases = [(ring, lights) for ring in (False, True) for lights in (0, 5)]
    t0 = time.perf_counter()
    ms.run(scenario(1000, 5, False, 5))  # compile or load the kernels
    print(f"warm-up (numba compile / cache load): {time.perf_counter() - t0:.1f} s\n")
    head = f"{'line':<20} {'machine':<10} {'default':>9} {'2 threads':>10} {'1 thread':>9}"
    print(head + f" {'default/1 thread':>17}")
    print("-" * (len(head) + 18))
    for ring, lights in cases:
        sc = scenario(args.vehicles, args.steps, ring, lights)
        for busy in (False, True):
            proc = subprocess.Popen([sys.executable, "-c", "while True: pass"]) if busy else None
            try:
                time.sleep(0.3 if busy else 0.0)
                d = rate(sc, None, args.repeats)
                two = rate(sc, nthreads, args.repeats)
                one = rate(sc, 1, args.repeats)
            finally:
                if proc is not None:
                    proc.kill()
                    proc.wait()
            machine = "competing" if busy else "quiet"
            print(
                f"{sc.name:<20} {machine:<10} {d:>8.1f}M {two:>9.1f}M {one:>8.1f}M"
                f" {d / one:>16.2f}x"
            )
    print("\ndefault = microsim.run(threads=None): measured choice between all threads and one;")
    print("goal: default >= 0.9x the 1-thread run on a machine with one other busy core")


if __name__ == "__main__":
    main()
