"""Cold start: how long a new user waits the first time (issue "One data model ...", item 4).

Each command runs in a fresh process with a fresh, empty numba cache directory (as after
``pip install``), then once more with that cache warm:

* ``tractive --help`` (goal < 0.5 s; the package imports lazily, nothing is compiled);
* ``tractive sim car-platoon`` (goal < 15 s including compilation, and the line "compiling
  kernels (first run only)…" while it compiles);
* ``tractive demo`` (a route trip: the trip kernel);
* ``tractive cycle --cycle udds`` (the cycle follower).

Run: python benchmarks/cold_start.py [--repeats 1] [--only "sim car-platoon"]
Prints one row per command: cold seconds, warm seconds, and whether the compile message appeared.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

COMMANDS = [
    ("tractive --help", ["--help"], 0.5),
    ("tractive sim car-platoon", ["sim", "car-platoon"], 15.0),
    ("tractive demo", ["demo"], None),
    ("tractive cycle --cycle udds", ["cycle", "--cycle", "udds"], None),
]
MESSAGE = "compiling kernels (first run only)"


def run(args: list[str], cache: str) -> tuple[float, str]:
    """Seconds of one run of the CLI (a new interpreter, as the shell starts it) and its stderr."""
    env = {**os.environ, "NUMBA_CACHE_DIR": cache}
    code = "import sys; from tractive.cli import main; sys.argv[0] = 'tractive'; main()"
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-c", code, *args], env=env, capture_output=True, text=True, check=False
    )
    seconds = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(args)} failed ({proc.returncode}): {proc.stderr.strip()}")
    return seconds, proc.stderr


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=1, help="cold runs per command (best)")
    parser.add_argument(
        "--only", default="", metavar="TEXT", help="only the commands whose text contains TEXT"
    )
    opts = parser.parse_args(argv)
    load = os.getloadavg()[0]
    print(f"cold start, {os.cpu_count()} CPUs, load average {load:.2f} at the start")
    print(f"{'command':28s} {'cold [s]':>9s} {'warm [s]':>9s} {'goal [s]':>9s}  compile message")
    for label, args, goal in COMMANDS:
        if opts.only not in label:
            continue
        colds, said = [], False
        for _ in range(opts.repeats):
            cache = tempfile.mkdtemp(prefix="tractive-cold-")
            try:
                seconds, err = run(args, cache)
                colds.append(seconds)
                said = said or MESSAGE in err
                warm, _ = run(args, cache)
            finally:
                shutil.rmtree(cache, ignore_errors=True)
        goal_text = f"{goal:9.1f}" if goal else f"{'':9s}"
        print(f"{label:28s} {min(colds):9.2f} {warm:9.2f} {goal_text}  {'yes' if said else 'no'}")


if __name__ == "__main__":
    main()
