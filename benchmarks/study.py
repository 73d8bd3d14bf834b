"""A network study of >= 1,000,000 trip simulations: in process and on a Dask LocalCluster.

A generated feed (tractive.gtfs.synthetic: ``--lines`` L-shaped lines, ``--trips`` trips per
direction, 2 x ``--leg`` m per trip, stops every 400 m) x a grid of 10,000 conditions (40
passenger loads x 50 temperatures, auxiliary power from two points, x 5 aggressiveness values),
one electric bus, ``--dt`` s; one trip per chunk (10,000 simulations per Dask task). Prints
simulations per second of:

1. raw ``simulate_many``: the same trips x conditions through the batch kernel alone (no labels,
   no store), all cores in process;
2. the in-process study (``tractive.study.run``: labels, Parquet parts), then the network
   report of its store (``tractive.study.network.network_report``: every table, rows per s);
3. the study on a LocalCluster of ``--workers`` processes, NUMBA_NUM_THREADS = cores // workers
   (the default of ``--local-cluster``), without the cluster's start-up (printed apart);
4. the same with ``--workers`` x 2 numba threads (oversubscribed, for comparison), run through
   ``--scheduler`` on a cluster started here;

and each time over the raw time (goal of issue 12: LocalCluster within 1.5x of raw), the
overhead per task of the study on the cluster ((elapsed - raw elapsed) / tasks) and the round
trip of an empty Dask task on the cluster (submit, run, result).

Run: python benchmarks/study.py [--lines 5] [--trips 10] [--dt 1.0] [--workers 2] [--no-cluster]
(under ``flock -x /tmp/bench.lock`` on the shared machine). About 2 minutes at the defaults.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from tractive.drive.batch import simulate_many
from tractive.gtfs.synthetic import write_feed
from tractive.study import open_study, run
from tractive.study.cluster import numba_threads_per_worker
from tractive.study.network import network_report

AUXILIARY = (
    'auxiliary = [{temperature = -10, power = "24 kW"}, {temperature = 20, power = "6 kW"}]\n'
)
STUDY = """name = "bench"
vehicles = ["electric-bus"]
dt = "{dt} s"
chunk_size = 10000
[feed]
path = "feed"
[conditions]
passengers = {passengers}
temperature = {temperature}
aggressiveness = [0.6, 0.7, 0.8, 0.9, 1.0]
"""


def _noop(i: int) -> int:
    return i


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--lines", type=int, default=5)
    ap.add_argument("--trips", type=int, default=10, help="trips per direction of each line")
    ap.add_argument("--leg", type=float, default=1000.0, help="m of each leg (trip = 2 legs)")
    ap.add_argument("--dt", type=float, default=1.0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--no-cluster", action="store_true", help="skip the Dask runs (3 and 4)")
    args = ap.parse_args()

    from distributed import Client, LocalCluster

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        write_feed(folder / "feed", lines=args.lines, trips_per_direction=args.trips, leg=args.leg)
        text = AUXILIARY + STUDY.format(
            dt=args.dt,
            passengers=list(range(0, 80, 2)),
            temperature=list(range(-20, 30)),
        )
        (folder / "bench.toml").write_text(text)
        study = open_study(folder / "bench.toml")
        n, tasks = study.simulations, len(study.chunks)
        print(
            f"study: {len(study.trips)} trips x {len(study.conditions)} conditions = "
            f"{n:,} simulations, {tasks} tasks of {n // tasks:,}; dt = {args.dt} s, "
            f"trip {2 * args.leg / 1000:g} km; cores {len(os.sched_getaffinity(0))}"
        )
        varied = {
            k: study.conditions[k].to_numpy()
            for k in ("passengers", "auxiliary_power", "aggressiveness")
        }
        simulate_many("electric-bus", study.trips[0].route, args.dt, passengers=[0, 1])
        t0 = time.perf_counter()
        for trip in study.trips:
            simulate_many("electric-bus", trip.route, args.dt, **varied)
        raw = time.perf_counter() - t0
        rows = [("raw simulate_many (in process, all cores)", raw, None)]

        info = run(study, folder / "inproc")
        rows.append(("study in process", info["elapsed_s"], None))
        t0 = time.perf_counter()
        rep = network_report(folder / "inproc")
        el = time.perf_counter() - t0
        print(f"network report of the in-process store: {len(rep.trips):,} rows, "
              f"{len(rep.blocks):,} block rows in {el:.2f} s ({len(rep.trips) / el:,.0f} rows/s; "
              f"{'; '.join(rep.notes)})")  # fmt: skip
        if args.no_cluster:
            _table(rows, n, raw)
            return

        info = run(study, folder / "local", local_cluster=args.workers)
        threads = numba_threads_per_worker(args.workers)
        label = f"study LocalCluster {args.workers} workers x {threads} numba thread(s)"
        rows.append((label, info["elapsed_s"], info["startup_s"]))
        local_elapsed = info["elapsed_s"]

        t0 = time.perf_counter()
        with LocalCluster(
            n_workers=args.workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",
            env={"NUMBA_NUM_THREADS": str(2 * threads)},
        ) as cluster:
            startup = time.perf_counter() - t0
            info = run(study, folder / "over", scheduler=cluster.scheduler_address)
            label = f"study --scheduler {args.workers} workers x {2 * threads} numba threads"
            rows.append((label, info["elapsed_s"], startup))
            with Client(cluster) as client:
                client.gather(client.map(_noop, range(100)))  # warm-up
                t0 = time.perf_counter()
                for i in range(200):
                    client.submit(_noop, i, pure=False).result()
                round_trip = (time.perf_counter() - t0) / 200

    _table(rows, n, raw)
    print(
        f"study on the LocalCluster, overhead per task vs raw: "
        f"{(local_elapsed - raw) / tasks * 1e3:.1f} ms ({n // tasks:,} simulations per task, "
        f"raw {raw / tasks * 1e3:.1f} ms per task); empty Dask task round trip "
        f"{round_trip * 1e3:.2f} ms; goal LocalCluster within 1.5x of raw: "
        f"{'PASS' if local_elapsed <= 1.5 * raw else 'FAIL'}"
    )


def _table(rows: list, n: int, raw: float) -> None:
    print(f"{'mode':58s} {'time s':>8s} {'sims/s':>10s} {'x raw':>8s} {'start s':>8s}")
    for label, el, start in rows:
        s = "" if start is None else f"{start:8.2f}"
        print(f"{label:58s} {el:8.2f} {n / el:10,.0f} {el / raw:8.2f} {s}")


if __name__ == "__main__":
    main()
