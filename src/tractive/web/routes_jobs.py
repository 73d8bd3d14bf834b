"""Endpoints of the jobs: a microsimulation (``tractive sim``) runs as a job that the page polls
(state, progress 0-1, the result when done), cancels (DELETE) and downloads the tables of."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from fastapi import APIRouter, HTTPException, Query, Request
from fastapi.responses import Response

from tractive.web import limits as L
from tractive.web.inputs import Inputs, check_work, dumps, scenario_of
from tractive.web.jobs import JobManager, QueueFullError
from tractive.web.jobstore import Job
from tractive.web.routes_trips import MEDIA, Format, frame_response, json_response
from tractive.web.schemas import SimJobIn
from tractive.web.warned import with_warnings

router = APIRouter()

Table = Literal["vehicles", "detectors", "sections", "queues", "trajectories"]


def manager(request: Request) -> JobManager:
    """The app's job manager (its jobs are shared by the server's workers)."""
    jobs: JobManager = request.app.state.jobs
    return jobs


def sim_estimate(spec: Any) -> dict[str, float]:
    """Build the scenario (a bad one is refused before it is queued) and estimate its work:
    vehicles, steps, vehicle-updates (vehicles × steps, an upper bound), trajectory rows and
    memory; refuse work over the limits (:mod:`tractive.web.limits`)."""
    from tractive.microsim import estimate_size

    with Inputs():
        sc = scenario_of(spec)
    size = estimate_size(sc)
    steps = round(sc.duration / sc.dt)  # a whole number (the duration is rounded to steps)
    updates = size["vehicles"] * steps
    check_work("scenario", updates, L.MAX_SIM_UPDATES, "vehicle-updates (vehicles × steps)")
    check_work("scenario", size["memory_bytes"], L.MAX_SIM_MEMORY, "bytes of memory")
    rows = size["trajectory_rows"]
    check_work("scenario", rows, L.MAX_SIM_TRAJECTORY_ROWS, "trajectory samples")
    return with_warnings(
        {  # the scenario's warnings stay with the job (GET /jobs/{id})
            "name": sc.name,
            "vehicles": size["vehicles"],
            "steps": steps,
            "vehicle_updates": updates,
            "trajectory_rows": rows,
            "memory_bytes": size["memory_bytes"],
        }
    )


def _job(request: Request, job_id: str) -> Job:
    try:
        return manager(request).get(job_id)
    except KeyError:
        raise HTTPException(404, f"no job {job_id!r} (unknown, or forgotten)") from None


@router.post("/jobs/microsim", status_code=202, summary="Start a microsimulation job")
def start_microsim(body: SimJobIn, request: Request) -> Response:
    """Queue a line microsimulation (seed §2.3.2, §2.5). Work limits: 1e9 vehicle-updates
    (vehicles × steps), 1 GB of memory, 5,000,000 trajectory samples; 4 jobs waiting at most
    (then HTTP 429). Returns the job (``id``, ``state``); poll GET /api/v1/jobs/{id}."""
    estimate = sim_estimate(body.scenario)
    try:
        job = manager(request).submit("microsim", body.scenario, estimate)
    except QueueFullError as exc:
        raise HTTPException(429, str(exc)) from None
    location = f"{request.url.path.rsplit('/jobs/', 1)[0]}/jobs/{job.id}"
    return Response(
        dumps(with_warnings(job.info())), status_code=202, media_type="application/json",
        headers={"Location": location},
    )  # fmt: skip


@router.get("/jobs", summary="All jobs kept")
def jobs(request: Request) -> Response:
    """The jobs (without their results), oldest first."""
    return json_response({"jobs": [j.info() for j in manager(request).list()]})


@router.get("/jobs/{job_id}", summary="A job's state, progress and result")
def job(job_id: str, request: Request) -> Response:
    """``state`` (queued, running, done, failed, cancelled), ``progress`` 0-1 and, when done,
    ``result`` (``tractive sim --json``'s report: summary, classes, detectors, sections,
    queues); a failed job has ``error`` (kind ``input`` or ``internal``, the message)."""
    return json_response(_job(request, job_id).info(with_result=True))


@router.delete("/jobs/{job_id}", summary="Cancel a job (or forget a finished one)")
def cancel(job_id: str, request: Request) -> Response:
    """A queued or running job is cancelled at once (its process ends); a finished job is
    forgotten. Returns the job's last state."""
    _job(request, job_id)
    try:
        return json_response(manager(request).cancel(job_id).info())
    except KeyError:  # pragma: no cover - forgotten between the two calls
        raise HTTPException(404, f"no job {job_id!r}") from None


@router.get("/jobs/{job_id}/download", summary="A table of a finished job")
def download(
    job_id: str,
    request: Request,
    table: Annotated[Table, Query()] = "vehicles",
    format: Annotated[Format, Query()] = "csv",
) -> Response:
    """One table of the result (``tractive sim --out``'s files): vehicles, detectors,
    sections, queues or trajectories, as CSV, Parquet or JSON (columns)."""
    j = _job(request, job_id)
    if j.state != "done":
        raise HTTPException(409, f"job {job_id} is {j.state}; its tables exist when it is done")
    if table not in j.tables:
        raise HTTPException(404, f"the run has no {table} table (trajectories: set "
                            "simulation.trajectories = true)")  # fmt: skip
    path = manager(request).table_path(job_id, table)
    try:
        if format == "parquet":  # the file the run wrote
            headers = {"Content-Disposition": f'attachment; filename="{table}.parquet"'}
            return Response(path.read_bytes(), media_type=MEDIA["parquet"], headers=headers)
        import pandas as pd

        return frame_response(pd.read_parquet(path), format, table)
    except FileNotFoundError:  # forgotten since
        raise HTTPException(404, f"no job {job_id!r} (unknown, or forgotten)") from None
