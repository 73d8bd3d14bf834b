"""Single trips and batches, timed in the same run with the baseline code and with this code.

The speed of this machine moves (other processes, a VM two times slower on some days), so an
absolute figure says little; a ratio measured in the same run does. This benchmark runs the same
work with up to three trees, each in a fresh interpreter with its own numba cache directory:

* ``base``: the code when the speed goals were written (issue "One data model ...", item 4;
  commit 5b79bbe, a read-only worktree given by ``--base``, default ``/work/wt-base``);
* ``main``: the main checkout (``--main``, default ``/work/main``; ``--main ''`` skips it);
* ``this``: the tree this file belongs to.

The goals of the issue were measured with the base: one UDDS ``follow_cycle`` <= 0.1 ms when the
base took 0.20 ms, a 10 km route with 17 stops at dt = 0.1 s <= 0.5 ms when it took 1.1 ms,
10,000 route variants <= 1 s when they took 1.8-2.3 s. The single trips' goals are scaled by
base-today / base-then (the machine's speed moves) and printed beside the figures. The 10,000
route variants keep the absolute 1 s: the base's own figure today does not scale, since on the
days its single trips ran at the issue's figures (UDDS 0.18-0.21 ms, 10 km 0.82-0.95 ms) its
10,000 variants took 0.53-0.71 s on the demo route and 0.80-1.06 s on the 10 km route, never
1.8-2.3 s (the issue does not say which route ran); the line below the table prints what the
scaled reading (goal x base today / 2.3 s) would ask. The powertrain presets the base lacks
(``bev-car``, ``petrol-car``, ``hybrid-car``, ``series-hybrid-car``) are compared with the
base's ``car``, and 10,000 UDDS variants keep the absolute 1 s (no base figure was given).

Run: python benchmarks/trip_vs_base.py [--rounds 2] (under ``flock -x /tmp/bench.lock``)
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parents[1] / "src"

TEN_KM: dict[str, Any] = {
    "name": "ten-km",
    "length": "10 km",
    "stops": [{"position": f"{x} m", "dwell": "20 s"} for x in range(0, 10001, 625)],
    "grades": [{"from": "0 m", "grade": "1 %"}, {"from": "5 km", "grade": "-1 %"}],
    "limits": [{"from": "0 m", "speed": "50 km/h"}],
}
"""The 10 km route with 17 stops (20 s dwell) of the goal, also used by benchmarks/trip.py."""

# (key, label, goal then (s), base figure then (s)): scaled goal = goal · base now / base then
WORK: list[tuple[str, str, float | None, float | None]] = [
    ("udds-car", "one UDDS, car (old model)", 0.1e-3, 0.20e-3),
    ("udds-bev-car", "one UDDS, bev-car", 0.1e-3, 0.20e-3),
    ("udds-petrol-car", "one UDDS, petrol-car", 0.1e-3, 0.20e-3),
    ("udds-hybrid-car", "one UDDS, hybrid-car", 0.1e-3, 0.20e-3),
    ("udds-series-hybrid-car", "one UDDS, series-hybrid-car", 0.1e-3, 0.20e-3),
    ("udds01-car", "one UDDS dt=0.1 s, car", None, None),
    ("ten-km", "10 km route, 17 stops, dt=0.1 s", 0.5e-3, 1.1e-3),
    ("demo", "demo trip (5.2 km, dt=0.1 s)", None, None),
    ("many-demo", "10,000 variants, demo route", 1.0, None),
    ("many-ten-km", "10,000 variants, 10 km route", 1.0, None),
    ("many-udds-car", "10,000 variants on UDDS, car", 1.0, None),
    ("many-udds-bev-car", "10,000 variants on UDDS, bev-car", 1.0, None),
]


def best_of(fn: Callable[[], Any], repeat: int) -> float:
    """Least wall time of ``repeat`` calls of ``fn`` after one warm-up call, s."""
    fn()
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def worker() -> None:
    """Times every piece of WORK with the tractive found on sys.path; JSON on stdout."""
    import numpy as np

    from tractive import Route, follow_cycle, follow_cycle_many, simulate, simulate_many

    def vehicle(name: str) -> str:
        try:
            follow_cycle(name, "udds", dt=1.0)
        except Exception:  # a preset the base lacks: its car
            return "car"
        return name

    ten = Route.from_dict(TEN_KM)
    n = 10_000
    masses = np.linspace(12_000.0, 16_000.0, n)
    r0 = np.linspace(0.008, 0.015, n)
    m_ev = np.linspace(1600.0, 2400.0, n)
    out: dict[str, Any] = {}
    for key, *_ in WORK:
        if key.startswith("udds01-"):
            name = vehicle(key[7:])
            fn: Callable[[], Any] = lambda name=name: follow_cycle(name, "udds", dt=0.1)  # noqa: E731
            out[key] = (best_of(fn, 50), name)
        elif key.startswith("udds-"):
            name = vehicle(key[5:])
            fn = lambda name=name: follow_cycle(name, "udds", dt=1.0)  # noqa: E731
            out[key] = (best_of(fn, 300), name)
        elif key == "ten-km":
            out[key] = (best_of(lambda: simulate("electric-bus", ten, dt=0.1), 100), "")
        elif key == "demo":
            out[key] = (best_of(lambda: simulate("electric-bus", "demo-urban", dt=0.1), 100), "")
        elif key == "many-demo":
            fn = lambda: simulate_many("electric-bus", "demo-urban", dt=0.1, empty_mass=masses)  # noqa: E731
            out[key] = (best_of(fn, 3), "")
        elif key == "many-ten-km":
            fn = lambda: simulate_many("electric-bus", ten, dt=0.1, empty_mass=masses)  # noqa: E731
            out[key] = (best_of(fn, 3), "")
        elif key == "many-udds-car":
            fn = lambda: follow_cycle_many("car", "udds", dt=1.0, rolling_coefficient=r0)  # noqa: E731
            out[key] = (best_of(fn, 3), "car")
        elif key == "many-udds-bev-car":
            name = vehicle("bev-car")
            fn = lambda name=name: follow_cycle_many(name, "udds", dt=1.0, empty_mass=m_ev)  # noqa: E731
            out[key] = (best_of(fn, 3), name)
    print(json.dumps(out))


def measure(src: Path, cache: str) -> dict[str, Any]:
    """The worker's figures for the tree ``src`` (a fresh interpreter, its own numba cache)."""
    env = {**os.environ, "PYTHONPATH": str(src), "NUMBA_CACHE_DIR": cache}
    proc = subprocess.run(
        [sys.executable, __file__, "--worker"], env=env, capture_output=True, text=True, check=False
    )
    if proc.returncode != 0:
        raise SystemExit(f"worker for {src} failed: {proc.stderr.strip()[-2000:]}")
    result: dict[str, Any] = json.loads(proc.stdout.strip().splitlines()[-1])
    return result


def show(value: float) -> str:
    return f"{value * 1e3:9.3f} ms" if value < 0.1 else f"{value:9.3f} s "


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--base", default="/work/wt-base", help="baseline worktree (5b79bbe)")
    parser.add_argument("--main", default="/work/main", help="main checkout ('' to skip)")
    parser.add_argument("--rounds", type=int, default=2, help="runs of each tree (best kept)")
    parser.add_argument("--cache", default="", help="numba caches kept here (default: fresh)")
    opts = parser.parse_args(argv)
    if opts.worker:
        worker()
        return
    trees = [("base", Path(opts.base) / "src")]
    if opts.main:
        trees.append(("main", Path(opts.main) / "src"))
    trees.append(("this", HERE))
    print(f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f} at the start")
    figures: dict[str, dict[str, Any]] = {}
    with tempfile.TemporaryDirectory(prefix="tractive-vs-base-") as fresh:
        tmp = opts.cache or fresh
        for _ in range(opts.rounds):  # alternate the trees so that a drift hits all of them
            for label, src in trees:
                got = measure(src, os.path.join(tmp, label))
                old = figures.setdefault(label, got)
                for key, (sec, name) in got.items():
                    old[key] = (min(old[key][0], sec), name)
    head = "".join(f"{label:>13s}" for label, _ in trees)
    print(f"{'work':36s}{head} {'this/base':>9s} {'goal then':>12s} {'goal today':>12s}")
    for key, label, goal, then in WORK:
        base = figures["base"][key][0]
        this = figures["this"][key][0]
        cells = "".join(show(figures[t][key][0]) for t, _ in trees)
        if goal is None:
            goals = f"{'':>12s} {'':>12s}"
        elif then is None:
            goals = f"{show(goal)} {show(goal)}"
        else:
            goals = f"{show(goal)} {show(goal * base / then)}"
        mark = ""
        if goal is not None:
            mark = "  met" if this <= (goal * base / then if then else goal) else "  NOT met"
        name = figures["base"][key][1]
        note = f"  (base: {name})" if name and name not in label.split() else ""
        print(f"{label:36s}{cells} {this / base:9.2f} {goals}{mark}{note}")
    print(
        "goal today = goal x base today / base then (base then: UDDS 0.20 ms, 10 km 1.1 ms); "
        "10,000 variants: the absolute 1 s (see the docstring)"
    )
    scaled = {key: 1.0 * figures["base"][key][0] / 2.3 for key in ("many-demo", "many-ten-km")}
    print(
        "the scaled reading of the 10,000 route variants (1 s x base today / 2.3 s) would ask "
        + ", ".join(f"{show(v).strip()} ({k[5:]})" for k, v in scaled.items())
    )


if __name__ == "__main__":
    main()
