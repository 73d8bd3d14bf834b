"""The job store of the web API's microsimulation jobs (:mod:`tractive.web.jobs`): a SQLite file
that the worker processes of a server share, one row per job (state, progress, times, estimate,
error, the result as JSON, the process id of its run and the server process that owns it), the
tables of a finished run as Parquet files beside it.
"""

from __future__ import annotations

import contextlib
import shutil
import sqlite3
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import orjson

ACTIVE = ("queued", "running")
STATES = ("queued", "running", "done", "failed", "cancelled")

COLUMNS = ("id", "kind", "spec", "estimate", "state", "progress", "created", "started",
           "finished", "error", "result", "tables", "pid", "owner")  # fmt: skip
"""The columns of a job's row (:data:`SCHEMA`), in the order of :class:`Job`'s fields."""
SCHEMA = """
CREATE TABLE IF NOT EXISTS jobs (
    seq INTEGER PRIMARY KEY AUTOINCREMENT, id TEXT UNIQUE NOT NULL, kind TEXT NOT NULL,
    spec BLOB NOT NULL, estimate BLOB NOT NULL, state TEXT NOT NULL, progress REAL NOT NULL,
    created REAL NOT NULL, started REAL, finished REAL, error BLOB, result BLOB,
    tables BLOB NOT NULL, pid INTEGER, owner INTEGER)
"""


@dataclass(eq=False)
class Job:
    """One job as stored: its state (:data:`STATES`), progress 0-1, timing, the error of a
    failed one, and when done the result (a JSON-ready dict) and the names of its tables;
    ``pid``: the process of its run (while it runs)."""

    id: str
    kind: str
    spec: Any
    estimate: dict[str, float]
    state: str = "queued"
    progress: float = 0.0
    created: float = 0.0
    started: float | None = None
    finished: float | None = None
    error: dict[str, str] | None = None
    result: dict[str, Any] | None = None
    tables: tuple[str, ...] = ()
    pid: int | None = None
    owner: int | None = None

    def info(self, with_result: bool = False) -> dict[str, Any]:
        """The job's status as JSON: id, kind, state, progress, times, estimate, error, and the
        result when ``with_result`` and the job is done."""
        end = self.finished or time.time()
        out: dict[str, Any] = {
            "id": self.id,
            "kind": self.kind,
            "state": self.state,
            "progress": self.progress,
            "created": self.created,
            "started": self.started,
            "finished": self.finished,
            "elapsed_s": None if self.started is None else end - self.started,
            "estimate": self.estimate,
            "error": self.error,
            "tables": sorted(self.tables),
        }
        if with_result:
            out["result"] = self.result
        return out


def _load(blob: Any) -> Any:
    return None if blob is None else orjson.loads(blob)


class JobStore:
    """The jobs of a server in a SQLite file ``jobs.sqlite`` of ``root`` (WAL journal, so that
    readers do not wait for a writer), their tables in ``root/jobs/<id>/``. Safe to use from
    several threads and processes: each call opens its own connection, and the changes that
    must not interleave run in one ``BEGIN IMMEDIATE`` transaction (:meth:`transaction`)."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self.path = root / "jobs.sqlite"
        root.mkdir(parents=True, exist_ok=True)
        with self.transaction() as db:
            db.execute(SCHEMA)

    @contextlib.contextmanager
    def transaction(self) -> Iterator[sqlite3.Connection]:
        """A connection inside one write transaction (committed at the end, rolled back on an
        exception)."""
        db = sqlite3.connect(self.path, timeout=30, isolation_level=None)
        try:
            db.execute("PRAGMA journal_mode=WAL")
            db.execute("BEGIN IMMEDIATE")
            try:
                yield db
            except BaseException:
                db.execute("ROLLBACK")
                raise
            db.execute("COMMIT")
        finally:
            db.close()

    def table_dir(self, job_id: str) -> Path:
        """The directory of a job's tables (``<table>.parquet``)."""
        return self.root / "jobs" / job_id

    @staticmethod
    def job(row: tuple[Any, ...]) -> Job:
        """A :class:`Job` of a row (columns :data:`COLUMNS`)."""
        d = dict(zip(COLUMNS, row, strict=True))
        for key in ("spec", "estimate", "error", "result"):
            d[key] = _load(d[key])
        d["tables"] = tuple(_load(d["tables"]))
        return Job(**d)

    @staticmethod
    def select(
        db: sqlite3.Connection, where: str = "", args: tuple[Any, ...] = (), limit: int = -1
    ) -> list[Job]:
        """The jobs of a ``where`` clause, oldest first (at most ``limit``; -1: all)."""
        sql = f"SELECT {', '.join(COLUMNS)} FROM jobs {where} ORDER BY seq LIMIT {int(limit)}"
        return [JobStore.job(r) for r in db.execute(sql, args)]

    def get(self, job_id: str) -> Job:
        """The job ``job_id`` (KeyError when unknown or forgotten)."""
        with self.transaction() as db:
            found = self.select(db, "WHERE id = ?", (job_id,))
        if not found:
            raise KeyError(job_id)
        return found[0]

    def list(self) -> list[Job]:
        """Every job kept, oldest first."""
        with self.transaction() as db:
            return self.select(db)

    def update(self, job_id: str, only_if: str | None = None, **values: Any) -> bool:
        """Set columns of a job (dicts and lists as JSON), when ``only_if`` its state is that;
        True when a row changed."""
        for key in ("error", "result", "tables", "spec", "estimate"):
            if key in values and values[key] is not None:
                values[key] = orjson.dumps(values[key])
        sets = ", ".join(f"{k} = ?" for k in values)
        sql, args = f"UPDATE jobs SET {sets} WHERE id = ?", (*values.values(), job_id)
        if only_if is not None:
            sql, args = sql + " AND state = ?", (*args, only_if)
        with self.transaction() as db:
            return db.execute(sql, args).rowcount > 0

    def forget(self, db: sqlite3.Connection, job_id: str) -> None:
        """Delete a job's row (in the transaction ``db``) and its tables."""
        db.execute("DELETE FROM jobs WHERE id = ?", (job_id,))
        shutil.rmtree(self.table_dir(job_id), ignore_errors=True)
