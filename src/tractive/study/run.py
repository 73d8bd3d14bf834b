"""Running a study: chunks through the batch kernel (``simulate_many``), parts to the store
(in process here; on Dask in :mod:`tractive.study.cluster`).

Each chunk runs its trips one route at a time with all the study's conditions as the variants
of one :func:`~tractive.drive.batch.simulate_many` call (numba, all cores); its rows are one
Parquet part (:mod:`tractive.study.store`). ``plan`` counts the simulations and estimates the
time from a short timed probe (one trip under up to 256 conditions, after a warm-up run that
compiles or loads the kernels).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from tractive._progress import terminal_bar
from tractive.drive.batch import simulate_many
from tractive.drive.route import Route
from tractive.gtfs import GtfsTrip
from tractive.study.cluster import CONNECT_TIMEOUT
from tractive.study.design import Chunk, Study, route_id_of, varied_columns
from tractive.study.store import finish_store, open_store, write_part

LATE_MARGIN = 60.0
"""s: a trip is late when its simulated running time exceeds the scheduled one by more than
one minute (the granularity of most timetables; TCQSM 3rd ed. counts "on time" within 0-5 min)."""


def run_trips(
    study: Study, vehicle: str, trips: tuple[int, ...], cond: pd.DataFrame
) -> pd.DataFrame:
    """The rows of ``trips`` (indices) with ``vehicle`` under the conditions ``cond``."""
    varied = varied_columns(cond)
    frames = []
    for i in trips:
        trip = study.trips[i]
        route = trip.route if isinstance(trip, GtfsTrip) else trip
        df = simulate_many(study.vehicle_path(vehicle), route, study.spec.dt, **varied)
        df = df.drop(columns=[k for k in varied if k in df.columns])
        frames.append(pd.concat([_labels(study, trip, vehicle, cond), df], axis=1))
    return pd.concat(frames, ignore_index=True)


def _labels(study: Study, trip: GtfsTrip | Route, vehicle: str, cond: pd.DataFrame) -> pd.DataFrame:
    n = len(cond)
    lab: dict[str, Any] = {
        "study": study.spec.name,
        "route_id": route_id_of(trip),
        "vehicle": vehicle,
    }
    if isinstance(trip, GtfsTrip):
        lab |= {
            "trip_id": trip.trip_id,
            "service_id": trip.service_id,
            "block_id": trip.block_id,
            "departure_s": trip.departure,
            "scheduled_running_time_s": trip.scheduled_running_time,
        }
    else:
        lab |= {"trip_id": trip.name, "service_id": "", "block_id": "",
                "departure_s": 0.0, "scheduled_running_time_s": np.nan}  # fmt: skip
    df = pd.DataFrame({k: [v] * n for k, v in lab.items()})
    renamed = cond.rename(columns={"auxiliary_power": "auxiliary_power_w",
                                   "temperature": "temperature_c"})  # fmt: skip
    return pd.concat([df, renamed.reset_index(drop=True)], axis=1)


def late_of(running: Any, scheduled: Any, margin: float = LATE_MARGIN) -> Any:
    """True where the running time (s) exceeds the scheduled one (s) by more than ``margin``
    (s); False where no schedule is known (NaN)."""
    return running > scheduled + margin


def run_chunk(study: Study, chunk: Chunk) -> pd.DataFrame:
    """The rows of one chunk, with ``late`` (running time beyond schedule + margin)."""
    df = run_trips(study, chunk.vehicle, chunk.trips, study.conditions)
    df["late"] = late_of(df["running_time_s"], df["scheduled_running_time_s"])
    return df


def plan(study: Study) -> dict[str, Any]:
    """Simulations, chunks and the estimated run time (s) from a timed probe."""
    cond = study.conditions.iloc[:256]
    first = study.chunks[0]
    run_trips(study, first.vehicle, first.trips[:1], cond.iloc[:2])  # warm-up: kernels ready
    t0 = time.perf_counter()
    run_trips(study, first.vehicle, first.trips[:1], cond)
    rate = len(cond) / max(time.perf_counter() - t0, 1e-9)
    return {
        "study": study.spec.name,
        "trips": len(study.trips),
        "vehicles": len(study.spec.vehicles),
        "conditions": len(study.conditions),
        "simulations": study.simulations,
        "chunks": len(study.chunks),
        "probe_simulations_per_s": rate,
        "estimated_time_s": study.simulations / rate,
        "feed_problems": list(study.problems),
    }


def run(
    study: Study,
    out: str | Path,
    *,
    progress: bool | Callable[[float, float], None] = False,
    max_chunks: int | None = None,
    scheduler: str | None = None,
    local_cluster: int | None = None,
    connect_timeout: float | None = None,
) -> dict[str, Any]:
    """Run the chunks of ``study`` not yet in the store ``out``; each finished chunk is written
    as its part at once. In process by default (the batch kernels on all cores); on Dask with
    ``scheduler`` (the address of an existing cluster, ``tcp://host:port``) or ``local_cluster``
    (N worker processes started here), see :mod:`tractive.study.cluster`; ``connect_timeout``
    (s, default ``cluster.CONNECT_TIMEOUT``) bounds the wait for the scheduler. ``max_chunks``
    stops after that many (tests)."""
    folder = Path(out)
    todo = open_store(folder, study)
    skipped = len(study.chunks) - len(todo)
    todo = todo[:max_chunks] if max_chunks else todo
    t0 = time.perf_counter()
    n_cond = len(study.conditions)
    done = [0]
    extra: dict[str, Any] = {"mode": "in-process"}
    bar = terminal_bar("chunks", len(study.chunks), enabled=progress is True)
    with bar as tick:

        def on_part(chunk: Chunk) -> None:
            done[0] += 1
            (progress if callable(progress) else tick)(skipped + done[0], len(study.chunks))

        if scheduler is None and local_cluster is None:
            for chunk in todo:
                write_part(folder, study, chunk, run_chunk(study, chunk))
                on_part(chunk)
            elapsed = time.perf_counter() - t0
        else:
            from tractive.study.cluster import connect, run_on_client

            timeout = CONNECT_TIMEOUT if connect_timeout is None else connect_timeout
            with connect(scheduler, local_cluster, timeout=timeout) as client:
                t1 = time.perf_counter()  # the cluster's start-up is not the study's time
                extra = run_on_client(client, study, folder, todo, run_chunk, on_part)
                elapsed = time.perf_counter() - t1
                extra["mode"] = "scheduler" if scheduler is not None else "local-cluster"
                extra["startup_s"] = t1 - t0
    sims = sum(len(c.trips) for c in todo) * n_cond
    info = finish_store(folder, study)
    return {
        "study": study.spec.name,
        "out": str(folder),
        "chunks": len(study.chunks),
        "chunks_run": len(todo),
        "chunks_already_done": skipped,
        "simulations_run": sims,
        "elapsed_s": elapsed,
        "simulations_per_s": sims / elapsed if elapsed > 0 else 0.0,
        "complete": info["complete"],
        **extra,
    }
