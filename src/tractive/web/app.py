"""The web application: :func:`create_app` builds the FastAPI app of the JSON API under
``/api/v1`` (OpenAPI schema at ``/api/v1/openapi.json``, interactive docs at ``/docs``, served
offline from the ``fastapi-offline`` package's Swagger UI files), with tractive's errors as HTTP
422 and no traceback in any answer.

Errors (``docs/api.md``): a :class:`~tractive.errors.ParameterError` (a field out of range, a
work limit), an unknown preset name in a body and a body that does not match the schema are
HTTP 422 with ``{"detail": [{"loc": [...], "msg": ..., "type": ...}]}``, ``msg`` being the
library's one line naming the field, the range and the unit; an unknown path (a preset kind or
name in the URL, a job id) is 404; an internal error is 500 with one line and no traceback.
"""

from __future__ import annotations

import logging
import os
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from typing import Any

from fastapi import Depends, FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse

from tractive.errors import InfeasibleError, ParameterError, TractiveError, UnknownPresetError
from tractive.web import limits as L
from tractive.web.inputs import WorkLimitError, jsonable
from tractive.web.jobs import JobManager

API = "/api/v1"
JOBS_ENV = "TRACTIVE_WEB_JOBS"
"""The environment variable of ``tractive serve --jobs`` for its worker processes."""
WORKERS_ENV = "TRACTIVE_WEB_WORKERS"
"""The environment variable of ``tractive serve --workers`` (reported by ``/health``)."""
log = logging.getLogger("tractive.web")

PRESET_FIELDS = {"vehicle": "vehicle", "route": "route", "cycle": "cycle", "scenario": "scenario"}
"""The body field named by the ``kind`` of an unknown preset."""


def _detail(loc: list[Any], msg: str, kind: str) -> JSONResponse:
    """HTTP 422 with one error, and the request's warnings (a plausibility warning may be what
    explains the error: 85 W meant as 85 kW, then a grade it cannot climb)."""
    from tractive.web.warned import with_warnings

    body = {"detail": [{"loc": loc, "msg": msg, "type": kind}]}
    return JSONResponse(with_warnings(body), status_code=422)


def _query_names(dependant: Any) -> set[str]:
    """The query parameters an endpoint takes: its own and its dependencies', by alias."""
    names = {p.alias for p in dependant.query_params}
    for sub in dependant.dependencies:
        names |= _query_names(sub)
    return names


async def known_query(request: Request) -> None:
    """Refuse a query parameter the endpoint does not take (``?curv=200`` for ``?curve=200``
    was ignored: the answer came without its curve, a CSV where Parquet was asked): HTTP 422
    naming it and the parameters allowed (a dependency of every API endpoint)."""
    route = request.scope.get("route")
    dependant = getattr(route, "dependant", None)
    if dependant is None or not request.query_params:
        return
    allowed = _query_names(dependant)
    for name in request.query_params:
        if name not in allowed:
            from tractive.errors import did_you_mean

            hint = did_you_mean(name, allowed) if allowed else "this endpoint takes none"
            raise RequestValidationError(
                [{"loc": ["query", name], "msg": f"unknown query parameter {name!r}; {hint}",
                  "type": "extra_forbidden", "input": request.query_params[name]}]
            )  # fmt: skip


def tractive_error(request: Request, exc: Exception) -> JSONResponse:
    """A tractive error in a request: HTTP 422 naming the field (``loc``) and the library's
    one-line message (``msg``); ``type`` is ``parameter_error``, ``work_limit``,
    ``unknown_preset`` or ``infeasible``."""
    if isinstance(exc, ParameterError):
        where = [exc.where] if exc.where and " " not in exc.where else []
        kind = "work_limit" if isinstance(exc, WorkLimitError) else "parameter_error"
        return _detail(["body", *where, *exc.field.split(".")], str(exc), kind)
    if isinstance(exc, UnknownPresetError):
        return _detail(["body", PRESET_FIELDS.get(exc.kind, exc.kind)], str(exc), "unknown_preset")
    if isinstance(exc, InfeasibleError):
        return _detail(["body", exc.field] if exc.field else ["body"], str(exc), "infeasible")
    head = str(exc).split(":", 1)[0]
    return _detail(["body", head] if head.isidentifier() else ["body"], str(exc), "tractive_error")


def validation_error(request: Request, exc: Exception) -> JSONResponse:
    """A body that does not match the schema: HTTP 422 with FastAPI's error list, its echoed
    ``input`` through :func:`~tractive.web.inputs.jsonable` (NaN and Infinity as null, as in
    every answer: such a number in the body, which Python's JSON reader takes, was an internal
    error when the answer was written)."""
    from fastapi.encoders import jsonable_encoder

    from tractive.web.warned import with_warnings

    errors = exc.errors() if isinstance(exc, RequestValidationError) else []
    body = {"detail": jsonable(jsonable_encoder(errors))}
    return JSONResponse(with_warnings(body), status_code=422)


def internal_error(request: Request, exc: Exception) -> JSONResponse:
    """A bug: HTTP 500 with one line (the traceback goes to the server's log only)."""
    log.error("internal error in %s %s", request.method, request.url.path, exc_info=exc)
    return JSONResponse(
        {"detail": f"internal error: {type(exc).__name__} (see the server's log)"},
        status_code=500,
    )


def create_app(
    job_workers: int = L.JOB_WORKERS,
    max_queued: int = L.MAX_JOBS_QUEUED,
    jobs_kept: int = L.JOBS_KEPT,
    spare: bool = True,
    state_dir: str | None = None,
    warm: bool = False,
    workers: int = 1,
) -> FastAPI:
    """The FastAPI app of tractive's JSON API (``tractive serve`` runs it with uvicorn).

    ``job_workers`` microsimulation jobs run at once (each in a process of its own), at most
    ``max_queued`` wait, and the results of the ``jobs_kept`` most recent finished jobs are
    kept; the jobs still running end with the app. ``spare``: keep a warmed-up process ready
    for the next job. ``state_dir``: the directory of the job store that the server's worker
    processes share (None: a temporary one of this app's own; see
    :class:`~tractive.web.jobs.JobManager`). ``warm``: run a short demo trip at startup, so
    that the first request does not load the compiled kernels. ``workers``: the number of
    server processes, as ``/health`` reports it."""
    from fastapi_offline import FastAPIOffline

    from tractive.web import page, routes_jobs, routes_page, routes_traffic, routes_trips, warned

    jobs = JobManager(
        workers=job_workers, max_queued=max_queued, kept=jobs_kept, spare=spare, root=state_dir
    )

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        if warm:
            routes_trips.demo(points=10)
        jobs.start()
        yield
        jobs.shutdown()

    app = FastAPIOffline(
        title="tractive",
        version=_version(),
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
        openapi_url=f"{API}/openapi.json",
        docs_url="/docs",
        redoc_url="/redoc",
        static_url=f"{API}/docs-static",
        lifespan=lifespan,
    )
    app.state.jobs = jobs
    app.add_middleware(warned.CollectWarnings)  # the warnings of a request are answered with it
    app.add_exception_handler(TractiveError, tractive_error)
    app.add_exception_handler(RequestValidationError, validation_error)
    app.add_exception_handler(Exception, internal_error)
    known = [Depends(known_query)]
    for module in (routes_trips, routes_traffic, routes_jobs, routes_page):
        app.include_router(module.router, prefix=API, dependencies=known)
    page.mount(app)  # the web page at /

    @app.get(f"{API}/health", summary="Is the server up", dependencies=known)
    def health() -> dict[str, Any]:
        """``{"status": "ok", "version": ..., "workers": ..., "pid": ...}``: the server's
        number of worker processes (``tractive serve --workers``) and the id of the one that
        answered."""
        return {"status": "ok", "version": app.version, "workers": workers, "pid": os.getpid()}

    @app.get(f"{API}/limits", summary="The work limits of the endpoints", dependencies=known)
    def limits() -> dict[str, Any]:
        """Every work limit (:mod:`tractive.web.limits`), by name."""
        return {k.lower(): getattr(L, k) for k in dir(L) if k.isupper() and k != "SERIES_COLUMNS"}

    return app


def serve_app() -> FastAPI:
    """The app of one worker process of ``tractive serve`` (uvicorn's app factory,
    ``tractive.web.app:serve_app``): the job store in the directory
    :data:`~tractive.web.jobs.STATE_ENV` names (shared by the workers), :data:`JOBS_ENV` jobs
    at once, warmed up."""
    from tractive.web.jobs import STATE_ENV

    return create_app(
        job_workers=int(os.environ.get(JOBS_ENV, L.JOB_WORKERS)),
        state_dir=os.environ.get(STATE_ENV),
        warm=True,
        workers=int(os.environ.get(WORKERS_ENV, 1)),
    )


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("tractive")
    except PackageNotFoundError:  # pragma: no cover - run from a source tree
        return "0"
