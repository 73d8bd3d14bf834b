"""Long runs as jobs: a microsimulation runs in a process of its own, reports its progress
(0-1) between chunks of steps, and can be cancelled at any time, from any worker process of the
server.

Why a process, not a thread: the compiled microsimulation kernel holds the GIL while it steps a
chunk (20-40 ms, about 2,000,000 vehicle-updates; its kernels are not compiled with
``nogil``), and a run keeps every core busy, so a run in a thread would slow every other request
of the server; a process also ends at once when a job is cancelled (``SIGTERM``), wherever the
run is. Starting one costs a few seconds (importing numba, loading the cached kernels), so the
manager keeps a spare process that has done so and waits for the next job (started while no
job runs, so that its warming does not slow a run).

Several server processes (``tractive serve --workers N``) share the jobs through a
:class:`~tractive.web.jobstore.JobStore`: a SQLite file in the server's state directory (one per
server, a temporary directory that ``tractive serve`` removes at the end) with a row per job
(state, progress, times, estimate, error, the result as JSON and the process id of its run); a
finished run's tables are Parquet files beside it (``jobs/<id>/<table>.parquet``, written by the
run's process). Any worker queues a job, answers its status and cancels it (a running job's
process is ended by its id); one worker, the *host* (the one that holds the lock file
``host.lock``; another takes over when it ends), starts the queued jobs, watches their processes
and keeps the spare one. A worker that is not the host sees a job it queued start within
:data:`POLL` s.

:class:`JobManager` runs at most ``workers`` jobs at once, keeps at most ``max_queued`` waiting
(more are refused) and the results of the ``kept`` most recent finished jobs.
"""

from __future__ import annotations

import contextlib
import fcntl
import multiprocessing as mp
import os
import shutil
import signal
import sys
import tempfile
import threading
import time
import uuid
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import orjson

from tractive.web.jobstore import ACTIVE, COLUMNS, Job, JobStore

PROGRESS_EVERY = 0.1
"""Seconds between two progress messages of a run."""
POLL = 0.1
"""Seconds between two looks of the host at the store for queued jobs (a job queued by the
host itself starts at once)."""
STATE_ENV = "TRACTIVE_WEB_STATE"
"""The environment variable naming the state directory shared by the workers of a server
(``tractive serve`` sets it; without it each app makes a temporary one of its own)."""


class QueueFullError(RuntimeError):
    """The job queue is full (HTTP 429)."""


def warm_up() -> None:
    """Import the microsimulation and load its compiled kernel (a 10 s run of the
    car-platoon scenario), so that a spare process starts a job at once."""
    from tractive import microsim as ms
    from tractive.io.files import preset_toml

    data, where, _ = preset_toml("scenario", "scenarios", "car-platoon", "scenario")
    data["simulation"].update(duration="10 s", trajectories=False)
    ms.run(ms.scenario_from_dict(data, where=where))


def sim_worker(conn: Any) -> None:
    """A job's process: warm up (:func:`warm_up`), wait for ``(spec, table_dir)`` on ``conn``,
    run the scenario and send ``("progress", share)`` messages, write the result's tables to
    ``table_dir/<table>.parquet``, then send ``("done", report, table names)`` or ``("error",
    kind, message)``."""
    try:
        warm_up()
    except Exception:  # the job itself will report what is wrong
        pass
    try:
        spec, out = conn.recv()
        from tractive import microsim as ms
        from tractive.microsim.report import TABLES, sim_report
        from tractive.web.inputs import jsonable, scenario_of

        sc = scenario_of(spec)
        last = [0.0]

        def tick(t: float, total: float) -> None:
            now = time.monotonic()
            if now - last[0] >= PROGRESS_EVERY:
                last[0] = now
                conn.send(("progress", min(t / total, 1.0) if total > 0 else 1.0))

        res = ms.run(sc, progress=tick)
        tables = {n: df for n in TABLES if (df := getattr(res, n)) is not None and len(df.columns)}
        Path(out).mkdir(parents=True, exist_ok=True)
        for name, df in tables.items():
            df.to_parquet(Path(out) / f"{name}.parquet", index=False)
        conn.send(("done", jsonable(sim_report(res)), sorted(tables)))
    except EOFError:  # the server ended before it gave this spare process a job
        pass
    except Exception as exc:  # reported to the client as the job's error, no traceback
        from tractive.errors import TractiveError

        kind = "input" if isinstance(exc, TractiveError) else "internal"
        text = str(exc) if kind == "input" else f"internal error: {type(exc).__name__}"
        conn.send(("error", kind, text))
    finally:
        conn.close()
    os._exit(0)  # all is sent: skip the slow teardown of numba's threads at exit


@contextlib.contextmanager
def _main_without_missing_file() -> Iterator[None]:
    """Hide a ``__main__.__file__`` that is no file (a script piped on stdin: ``<stdin>``)
    while a process is spawned: ``multiprocessing``'s spawn would run it again in the child
    and fail; the child needs nothing of it (its target is this module's)."""
    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    hide = path is not None and not os.path.isfile(path)
    if hide:
        del main.__file__  # type: ignore[union-attr]
    try:
        yield
    finally:
        if hide:
            main.__file__ = path  # type: ignore[union-attr]


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover - not ours, but it exists
        return True
    return True


class JobManager:
    """Runs jobs in child processes, at most ``workers`` at once, the jobs in the
    :class:`JobStore` of ``root`` (see the module docstring); ``root`` None: a temporary
    directory of its own, removed at :meth:`shutdown`."""

    spawn_lock = threading.Lock()
    """Held while a process is spawned (:func:`_main_without_missing_file`)."""

    def __init__(
        self,
        workers: int = 1,
        max_queued: int = 4,
        kept: int = 16,
        target: Callable[[Any], None] = sim_worker,
        spare: bool = True,
        root: str | Path | None = None,
    ) -> None:
        self.workers, self.max_queued, self.kept, self.target = workers, max_queued, kept, target
        self.own_root = root is None
        self.root = Path(tempfile.mkdtemp(prefix="tractive-jobs-") if root is None else root)
        self.store = JobStore(self.root)
        self.lock = threading.Lock()  # this process's processes, spare and host state
        self.context = mp.get_context("spawn")  # no fork of a threaded server
        self.keep_spare = spare
        self.spare: tuple[Any, Any] | None = None  # a started, warming process and its pipe
        self.processes: dict[str, Any] = {}  # the runs this process watches, by job id
        self.host_file: Any = None  # the open, locked host.lock while this is the host
        self.closed = False
        self.wake = threading.Event()
        self.poller: threading.Thread | None = None

    # ---- the API of the endpoints (any worker) ----
    def submit(self, kind: str, spec: Any, estimate: dict[str, float]) -> Job:
        """Queue a job; :class:`QueueFullError` when ``max_queued`` jobs wait already."""
        job = Job(id=uuid.uuid4().hex, kind=kind, spec=spec, estimate=estimate)
        job.created = time.time()
        with self.store.transaction() as db:
            (waiting,) = db.execute("SELECT COUNT(*) FROM jobs WHERE state = 'queued'").fetchone()
            if waiting >= self.max_queued:
                raise QueueFullError(
                    f"{waiting} jobs are waiting (the limit is {self.max_queued}); "
                    "try again when one has finished"
                )
            db.execute(
                f"INSERT INTO jobs ({', '.join(COLUMNS)}) VALUES ({', '.join('?' * 14)})",
                (job.id, kind, orjson.dumps(spec), orjson.dumps(estimate), "queued", 0.0,
                 job.created, None, None, None, None, b"[]", None, None),
            )  # fmt: skip
            done = self.store.select(db, "WHERE state NOT IN ('queued', 'running')")
            for old in done[: max(0, len(done) - self.kept)]:
                self.store.forget(db, old.id)
        self.wake.set()
        if self.host_file is not None:
            self._start_waiting()
        return job

    def get(self, job_id: str) -> Job:
        """The job ``job_id`` (KeyError when unknown or forgotten)."""
        return self.store.get(job_id)

    def list(self) -> list[Job]:
        """All jobs kept, oldest first."""
        return self.store.list()

    def table_path(self, job_id: str, table: str) -> Path:
        """The Parquet file of a finished job's table."""
        return self.store.table_dir(job_id) / f"{table}.parquet"

    def cancel(self, job_id: str) -> Job:
        """Cancel a queued or running job (a running one's process is ended, whichever worker
        started it); a finished job is forgotten. Returns the job (KeyError when unknown)."""
        with self.store.transaction() as db:
            found = self.store.select(db, "WHERE id = ?", (job_id,))
            if not found:
                raise KeyError(job_id)
            job = found[0]
            if job.state not in ACTIVE:
                self.store.forget(db, job_id)
                return job
            job.state, job.finished = "cancelled", time.time()
            db.execute(
                "UPDATE jobs SET state = ?, finished = ? WHERE id = ?",
                (job.state, job.finished, job_id),
            )
        if job.pid is not None:
            self._end(job.pid, self.processes.get(job_id))
        self.wake.set()
        if self.host_file is not None:
            self._start_waiting()
        return job

    # ---- life ----
    def start(self) -> None:
        """Try to become the host and start the poller thread (and the spare process)."""
        self._try_host()
        self.poller = threading.Thread(target=self._poll, daemon=True, name="tractive-jobs")
        self.poller.start()
        if self.host_file is not None:
            with self.lock:
                self._prepare_spare()

    def shutdown(self) -> None:
        """The host cancels every job that is still queued or running; end the spare process,
        leave the host lock; remove the state directory when it is this manager's own."""
        with self.lock:
            self.closed, spare, self.spare = True, self.spare, None
        self.wake.set()
        if self.poller is not None:
            self.poller.join(5)
        if self.host_file is not None:
            for job in self.list():
                if job.state in ACTIVE:
                    self.cancel(job.id)
            for process in list(self.processes.values()):
                process.join(5)
        if spare is not None:  # it holds nothing yet
            spare[1].close()
            spare[0].terminate()
            spare[0].join()
        if self.host_file is not None:
            self.host_file.close()  # releases the lock
            self.host_file = None
        if self.own_root:
            shutil.rmtree(self.root, ignore_errors=True)

    # ---- the host ----
    def _try_host(self) -> None:
        if self.host_file is not None or self.closed:
            return
        f = open(self.root / "host.lock", "w")  # held open while the host
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.close()
            return
        self.host_file = f

    def _poll(self) -> None:
        while not self.closed:
            self.wake.wait(POLL)
            self.wake.clear()
            if self.closed:
                break
            try:
                self._try_host()
                if self.host_file is not None:
                    self._orphans()
                    self._start_waiting()
            except Exception:  # pragma: no cover - the next round tries again
                time.sleep(POLL)

    def _orphans(self) -> None:
        """Jobs that a host which has ended was running: failed (their process ended with
        it, or ends now)."""
        me = os.getpid()
        with self.store.transaction() as db:
            running = self.store.select(db, "WHERE state = 'running' AND owner != ?", (me,))
            lost = [j for j in running if j.owner is None or not _alive(j.owner)]
            for j in lost:
                msg = "the server process that ran the job ended"
                db.execute(
                    "UPDATE jobs SET state = 'failed', finished = ?, error = ? WHERE id = ?",
                    (time.time(), orjson.dumps({"kind": "internal", "message": msg}), j.id),
                )
        for j in lost:
            if j.pid is not None and _alive(j.pid):
                self._end(j.pid, None)

    def _start_waiting(self) -> None:
        """Start queued jobs while fewer than ``workers`` run; warm a spare when none runs."""
        with self.lock:
            if self.closed:
                return
            while True:
                with self.store.transaction() as db:
                    (running,) = db.execute(
                        "SELECT COUNT(*) FROM jobs WHERE state = 'running'"
                    ).fetchone()
                    queued = self.store.select(db, "WHERE state = 'queued'", limit=1)
                    if running >= self.workers or not queued:
                        break
                    job = queued[0]
                    job.started = time.time()
                    db.execute(
                        "UPDATE jobs SET state = 'running', started = ?, owner = ? WHERE id = ?",
                        (job.started, os.getpid(), job.id),
                    )
                self._start(job)
            if running == 0:  # warm the next one while no run needs the cores
                self._prepare_spare()

    def _process(self) -> tuple[Any, Any]:
        ours, theirs = self.context.Pipe()
        process = self.context.Process(
            target=self.target, args=(theirs,), daemon=True, name="tractive-job"
        )
        with self.spawn_lock, _main_without_missing_file():
            process.start()
        theirs.close()
        return process, ours

    def _prepare_spare(self) -> None:
        if self.keep_spare and self.spare is None and not self.closed:
            self.spare = self._process()

    def _start(self, job: Job) -> None:
        (process, conn), self.spare = self.spare or self._process(), None
        self.processes[job.id] = process
        self.store.update(job.id, pid=process.pid)
        if self.store.get(job.id).state != "running":  # cancelled before its pid was known
            self._end(process.pid, process)
        else:
            with contextlib.suppress(OSError):  # a dead process: its watcher says it failed
                conn.send((job.spec, str(self.store.table_dir(job.id))))
        threading.Thread(target=self._watch, args=(job, process, conn), daemon=True).start()

    @staticmethod
    def _end(pid: int, process: Any) -> None:
        """End a job's process: ours by its handle (and reap it), another worker's by its id
        (that worker's watcher reaps it)."""
        if process is not None:
            process.terminate()
            process.join(2.0)
            if process.is_alive():  # pragma: no cover - terminate is enough for our child
                process.kill()
                process.join()
            return
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGTERM)

    # ---- the watcher thread of a running job (in the host) ----
    def _watch(self, job: Job, process: Any, conn: Any) -> None:
        message: tuple[Any, ...] = ("error", "internal", "the job's process ended without a result")
        last = 0.0
        try:
            while True:
                message = conn.recv()
                if message[0] != "progress":
                    break
                if time.monotonic() - last >= PROGRESS_EVERY / 2:
                    last = time.monotonic()
                    self.store.update(job.id, "running", progress=float(message[1]))
        except (EOFError, OSError):
            pass
        finally:
            conn.close()
        if message[0] not in ("done", "error"):  # it died: its exit code tells how
            message = ("error", "internal", "the job's process ended without a result")
            process.join()
        now = time.time()
        if message[0] == "done":
            self.store.update(job.id, "running", state="done", progress=1.0, finished=now,
                              result=message[1], tables=list(message[2]), pid=None)  # fmt: skip
        else:
            error = {"kind": str(message[1]), "message": str(message[2])}
            if process.exitcode not in (0, None) and message[1] == "internal":
                error["message"] += f" (exit code {process.exitcode})"
            self.store.update(job.id, "running", state="failed", finished=now, error=error,
                              pid=None)  # fmt: skip
        process.join()
        self.processes.pop(job.id, None)
        self._start_waiting()
