"""The persistent store: one SQLite file (jobs, their requests, hashes, status, timings and
every finished sweep cell) and one file per result array, under the data directory.

Every state change is committed when it happens, so a server killed at any moment restarts
with every finished cell and result. File names are job ids made here, never request text.
"""

from __future__ import annotations

import contextlib
import errno
import json
import logging
import math
import os
import shutil
import sqlite3
import threading
import time
import uuid
from pathlib import Path

log = logging.getLogger("app")

SCHEMA = """
CREATE TABLE IF NOT EXISTS jobs (
    id TEXT PRIMARY KEY, kind TEXT NOT NULL, hash TEXT NOT NULL, status TEXT NOT NULL,
    request TEXT NOT NULL, code_version TEXT NOT NULL, error TEXT,
    created REAL NOT NULL, started REAL, finished REAL, elapsed_s REAL,
    done INTEGER NOT NULL DEFAULT 0, total INTEGER NOT NULL DEFAULT 1);
CREATE INDEX IF NOT EXISTS jobs_hash ON jobs (hash, status);
CREATE TABLE IF NOT EXISTS cells (
    job_id TEXT NOT NULL, cell INTEGER NOT NULL, value REAL, flag INTEGER NOT NULL, extra TEXT,
    PRIMARY KEY (job_id, cell));
CREATE TABLE IF NOT EXISTS traces (
    id TEXT PRIMARY KEY, created REAL NOT NULL, rows INTEGER NOT NULL, data TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS tasks (
    seq INTEGER PRIMARY KEY AUTOINCREMENT, job_id TEXT NOT NULL, fn TEXT NOT NULL, cells TEXT,
    started REAL NOT NULL, finished REAL, ok INTEGER);
CREATE INDEX IF NOT EXISTS tasks_job ON tasks (job_id);
CREATE TABLE IF NOT EXISTS cell_runs (key TEXT PRIMARY KEY, data TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS cell_sketches (key TEXT PRIMARY KEY, data TEXT NOT NULL);
"""
ACTIVE = ("queued", "running")
TERMINAL = ("done", "failed", "cancelled")
JOB_COLUMNS = ("id", "kind", "hash", "status", "request", "code_version", "error", "created", "started",
               "finished", "elapsed_s", "done", "total")


STORE_FILE = "lab.sqlite3"

#: The errors of a write that failed for space: no space left, over quota.
SPACE_ERRNOS = (errno.ENOSPC, errno.EDQUOT)
#: While the disk is full, space counts as back when a probe of this many bytes can be written
#: (and fsynced) beside the store, at most once per PROBE_EVERY_S; then the job states kept in
#: memory meanwhile are written and new work is accepted again.
PROBE_BYTES = 256 * 1024
PROBE_EVERY_S = 1.0


class DiskFull(Exception):
    """A write of the store failed for space (or the disk is still full): a named condition,
    not damage. ``path`` is the data directory and ``free_kb`` what was free there."""

    def __init__(self, path: Path, free_kb: int | None):
        self.path, self.free_kb = Path(path), free_kb
        free = "?" if free_kb is None else f"{free_kb}"
        super().__init__(f"disk full ({free} kB free at {self.path})")


def is_space_error(exc: BaseException) -> bool:
    """An OSError of :data:`SPACE_ERRNOS`, or SQLite's "database or disk is full" (SQLITE_FULL)."""
    if isinstance(exc, DiskFull):
        return True
    if isinstance(exc, OSError):
        return exc.errno in SPACE_ERRNOS
    if isinstance(exc, sqlite3.Error):
        return getattr(exc, "sqlite_errorcode", None) == sqlite3.SQLITE_FULL or "disk is full" in str(exc)
    return False


class StoreDamaged(SystemExit):
    """The store file cannot be used. A SystemExit, so that ``python -m app`` ends with this one
    line on stderr (status 1) and no traceback; ``path`` and ``what`` say which and why."""

    def __init__(self, path: Path, what: str):
        self.path, self.what = Path(path), " ".join(str(what).split())
        aside = f"{self.path}.damaged"
        super().__init__(f"error: the store {self.path} is damaged ({self.what}); move it aside to start an "
                         f"empty one (mv {self.path} {aside}, and its -wal and -shm files if any) or restore "
                         f"a backup, then start again")


class ResultDamaged(Exception):
    """A result file of a finished job cannot be read back (truncated, garbage): ``path`` and
    ``what`` say which and why. The job is marked failed with this reason, so posting the same
    request again runs it afresh (a sweep's finished cells are copied, not recomputed)."""

    def __init__(self, path: Path, what: str, kind: str):
        self.path, self.what = Path(path), " ".join(str(what).split())[:200] or "unreadable"
        again = {"sweep": "POST /api/sweeps", "fit": "POST /api/fits"}.get(kind, "POST /api/simulations")
        super().__init__(f"the result file {self.path} is damaged ({self.what}); the result is marked damaged "
                         f"(the job is failed): re-run it ({again} with the same request)")


class TraceQuotaFull(Exception):
    """As many traces as settings ``max_traces`` are kept already."""

    def __init__(self, limit: int):
        super().__init__(f"{limit} traces are kept already (settings max_traces); "
                         "DELETE /api/traces/{id} one you no longer need")
        self.limit = limit


def check_store(data_dir: Path) -> str:
    """Open the store of ``data_dir`` and run SQLite's ``PRAGMA quick_check``. Returns a line
    for the log (a new store, an empty file, or how many jobs it holds); raises StoreDamaged
    when SQLite cannot read it or finds it damaged."""
    path = Path(data_dir) / STORE_FILE
    if not path.exists():
        return f"store {path}: new, starting an empty history"
    if path.stat().st_size == 0:
        return f"store {path}: the file is empty (0 bytes), starting an empty history"
    try:
        db = sqlite3.connect(path, isolation_level=None)
        try:
            problems = [r[0] for r in db.execute("PRAGMA quick_check").fetchall() if r[0] != "ok"]
            tables = {r[0] for r in db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
            jobs = db.execute("SELECT count(*) FROM jobs").fetchone()[0] if "jobs" in tables and not problems else 0
        finally:
            db.close()
    except sqlite3.DatabaseError as exc:
        raise StoreDamaged(path, str(exc)) from None
    if problems:
        more = f" and {len(problems) - 2} more problems" if len(problems) > 2 else ""
        raise StoreDamaged(path, "quick_check: " + "; ".join(problems[:2]) + more)
    return f"store {path}: {jobs} jobs, quick_check ok" if jobs else f"store {path}: no jobs yet, quick_check ok"


def _real(x):
    return None if x is None or not math.isfinite(x) else float(x)


class Store:
    def __init__(self, data_dir: Path):
        self.dir = Path(data_dir)
        for sub in ("results", "replays", "sweeps"):
            (self.dir / sub).mkdir(parents=True, exist_ok=True)
        self._lock = threading.Lock()
        self._db = sqlite3.connect(self.dir / STORE_FILE, check_same_thread=False, isolation_level=None)
        self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute("PRAGMA synchronous=NORMAL")
        self._db.executescript(SCHEMA)
        self._full: DiskFull | None = None  # set while writes fail for space
        self._probed = 0.0  # when space was last probed [s, monotonic]
        # Job fields the database could not take while the disk was full (a job failed with
        # "disk full"): read as if written, and written once space is back.
        self._pending: dict[str, dict] = {}

    def close(self) -> None:
        with self._lock:
            self._db.close()

    # --- a full disk: a named condition, not a crash ---

    def free_kb(self) -> int | None:
        try:
            return shutil.disk_usage(self.dir).free // 1024
        except OSError:
            return None

    def _space(self, exc: BaseException) -> DiskFull:
        """Record that a write failed for space; the DiskFull to raise."""
        full = DiskFull(self.dir, self.free_kb())
        if self._full is None:
            log.error("store %s: a write failed for space (%s); %s: new work is refused until space is freed",
                      self.dir, exc if not isinstance(exc, DiskFull) else "no space", full)
        self._full = full
        self._probed = time.monotonic()
        return full

    @contextlib.contextmanager
    def _writing(self, transaction: bool = False):
        """Around a database write (under ``_lock``): a failure for space rolls back and raises
        DiskFull; any other error is raised as it is."""
        try:
            if transaction:
                self._db.execute("BEGIN")
            yield
            if transaction:
                self._db.execute("COMMIT")
        except (OSError, sqlite3.Error) as exc:
            if transaction:
                with contextlib.suppress(sqlite3.Error):
                    self._db.execute("ROLLBACK")
            if is_space_error(exc):
                raise self._space(exc) from None
            raise

    def disk_full(self) -> DiskFull | None:
        """The condition while the disk is full, else None. While full, at most once per
        PROBE_EVERY_S: a probe write; when it succeeds the job states kept in memory are
        written and the condition ends (so work resumes without a restart)."""
        if self._full is None:
            return None
        if time.monotonic() - self._probed < PROBE_EVERY_S:
            return self._full
        self._probed = time.monotonic()
        probe = self.dir / ".space-probe"
        try:
            self._write_file(probe, b"\0" * PROBE_BYTES)
            with self._lock:
                with self._writing(transaction=True):
                    for job_id, fields in self._pending.items():
                        self._db.execute(f"UPDATE jobs SET {', '.join(f'{k} = ?' for k in fields)} WHERE id = ?",
                                         (*fields.values(), job_id))
                recorded = len(self._pending)
                self._pending.clear()
        except (OSError, sqlite3.Error, DiskFull) as exc:
            if not is_space_error(exc):
                raise
            self._full = DiskFull(self.dir, self.free_kb())
            return self._full
        finally:
            with contextlib.suppress(OSError):
                probe.unlink()
        log.warning("store %s: space is back (%s kB free); %d job states kept in memory were written",
                    self.dir, self.free_kb(), recorded)
        self._full = None
        return None

    def _overlay(self, job: dict | None) -> dict | None:
        if job is not None and job["id"] in self._pending:
            job = {**job, **self._pending[job["id"]]}
        return job

    # --- jobs ---

    def new_job(self, kind: str, hash_: str, request: dict, code_version: str, total: int) -> dict:
        job = {"id": uuid.uuid4().hex, "kind": kind, "hash": hash_, "status": "queued",
               "request": json.dumps(request), "code_version": code_version, "error": None,
               "created": time.time(), "started": None, "finished": None, "elapsed_s": None,
               "done": 0, "total": total}
        with self._lock, self._writing():
            self._db.execute(f"INSERT INTO jobs ({','.join(JOB_COLUMNS)}) VALUES ({','.join('?' * len(JOB_COLUMNS))})",
                             [job[c] for c in JOB_COLUMNS])
        return job

    def job(self, job_id: str) -> dict | None:
        with self._lock:
            row = self._db.execute(f"SELECT {','.join(JOB_COLUMNS)} FROM jobs WHERE id = ?", (job_id,)).fetchone()
            return self._overlay(dict(zip(JOB_COLUMNS, row))) if row else None

    def find(self, kind: str, hash_: str, statuses: tuple[str, ...]) -> dict | None:
        """The newest job of that request in one of ``statuses``."""
        q = (f"SELECT {','.join(JOB_COLUMNS)} FROM jobs WHERE kind = ? AND hash = ? AND status IN "
             f"({','.join('?' * len(statuses))}) ORDER BY created DESC LIMIT 8")
        with self._lock:
            rows = self._db.execute(q, (kind, hash_, *statuses)).fetchall()
            jobs = [self._overlay(dict(zip(JOB_COLUMNS, r))) for r in rows]
        return next((j for j in jobs if j["status"] in statuses), None)

    def jobs(self, kind: str | None = None, statuses: tuple[str, ...] | None = None, limit: int = 100) -> list[dict]:
        where, args = [], []
        if kind:
            where.append("kind = ?")
            args.append(kind)
        if statuses:
            where.append(f"status IN ({','.join('?' * len(statuses))})")
            args.extend(statuses)
        q = f"SELECT {','.join(JOB_COLUMNS)} FROM jobs {'WHERE ' + ' AND '.join(where) if where else ''} " \
            f"ORDER BY created DESC LIMIT ?"
        with self._lock:
            rows = self._db.execute(q, (*args, limit)).fetchall()
            jobs = [self._overlay(dict(zip(JOB_COLUMNS, r))) for r in rows]
        return [j for j in jobs if not statuses or j["status"] in statuses]

    def count_active(self) -> int:
        with self._lock:
            ids = [r[0] for r in self._db.execute("SELECT id FROM jobs WHERE status IN ('queued','running')")]
            return sum(self._pending.get(i, {}).get("status", "queued") in ACTIVE for i in ids)

    def update(self, job_id: str, *, only_if_active: bool = True, **fields) -> bool:
        """Set job fields; with ``only_if_active`` a finished or cancelled job is left as it is."""
        sets = ", ".join(f"{k} = ?" for k in fields)
        q = f"UPDATE jobs SET {sets} WHERE id = ?" + (" AND status IN ('queued','running')" if only_if_active else "")
        with self._lock:
            if job_id in self._pending:  # a state kept in memory: it is the job's state
                current = self._pending[job_id].get("status")
                if only_if_active and current is not None and current not in ACTIVE:
                    return False
                self._pending[job_id].update(fields)
                return True
            try:
                with self._writing():
                    cur = self._db.execute(q, (*fields.values(), job_id))
            except DiskFull:
                if "status" not in fields:
                    raise
                # The job's new state (failed: "disk full", or another) is kept in memory, read as
                # if written, and written once space is back (disk_full()).
                row = self._db.execute("SELECT status FROM jobs WHERE id = ?", (job_id,)).fetchone()
                if row is None or (only_if_active and row[0] not in ACTIVE):
                    return False
                self._pending[job_id] = dict(fields)
                return True
        return cur.rowcount > 0

    # --- sweep cells ---

    def add_cells(self, job_id: str, cells, values, flags, extra: dict) -> int:
        """Record finished cells in one transaction; returns how many cells the job now has."""
        names = list(extra)
        rows = [(job_id, int(c), _real(v), int(f),
                 json.dumps({k: _real(extra[k][i]) for k in names}) if names else None)
                for i, (c, v, f) in enumerate(zip(cells, values, flags))]
        with self._lock, self._writing(transaction=True):
            self._db.executemany("INSERT OR REPLACE INTO cells VALUES (?, ?, ?, ?, ?)", rows)
            n = self._db.execute("SELECT COUNT(*) FROM cells WHERE job_id = ?", (job_id,)).fetchone()[0]
            self._db.execute("UPDATE jobs SET done = ? WHERE id = ?", (n, job_id))
        return n

    def cell(self, job_id: str, cell: int) -> tuple | None:
        """(value or None, flag, extra dict or None) of one finished cell; None if not finished."""
        with self._lock:
            row = self._db.execute("SELECT value, flag, extra FROM cells WHERE job_id = ? AND cell = ?",
                                   (job_id, int(cell))).fetchone()
        return None if row is None else (row[0], row[1], json.loads(row[2]) if row[2] else None)

    def count_cells(self, job_id: str, flag: int) -> int:
        """How many of the job's finished cells have ``flag``."""
        with self._lock:
            return self._db.execute("SELECT COUNT(*) FROM cells WHERE job_id = ? AND flag = ?",
                                    (job_id, int(flag))).fetchone()[0]

    def cells(self, job_id: str) -> list[tuple]:
        """(cell, value or None, flag, extra dict or None) of every finished cell."""
        with self._lock:
            rows = self._db.execute("SELECT cell, value, flag, extra FROM cells WHERE job_id = ? ORDER BY cell",
                                    (job_id,)).fetchall()
        return [(c, v, f, json.loads(e) if e else None) for c, v, f, e in rows]

    # --- the cell store: every metric of one sweep cell's run, keyed by the run's identity ---

    def put_cell_runs(self, rows: list[tuple[str, dict]]) -> None:
        """(key, {metric: [value or None, flag]}) of finished cells, in one transaction."""
        data = [(k, json.dumps({m: [_real(v), int(f)] for m, (v, f) in d.items()})) for k, d in rows]
        with self._lock, self._writing(transaction=True):
            self._db.executemany("INSERT OR REPLACE INTO cell_runs VALUES (?, ?)", data)

    def cell_runs(self, keys: list[str]) -> dict[str, dict]:
        """The stored runs among ``keys``: key -> {metric: [value or None, flag]}."""
        out = {}
        with self._lock:
            for i in range(0, len(keys), 500):
                part = keys[i:i + 500]
                q = f"SELECT key, data FROM cell_runs WHERE key IN ({','.join('?' * len(part))})"
                out.update((k, json.loads(d)) for k, d in self._db.execute(q, part).fetchall())
        return out

    def put_cell_sketches(self, rows: list[tuple[str, dict]]) -> None:
        """(key, sketch) of finished cells whose model draws its runs small, in one transaction."""
        data = [(k, json.dumps(d, allow_nan=False)) for k, d in rows]
        with self._lock, self._writing(transaction=True):
            self._db.executemany("INSERT OR REPLACE INTO cell_sketches VALUES (?, ?)", data)

    def cell_sketches(self, keys: list[str]) -> dict[str, dict]:
        """The stored sketches among ``keys``: key -> sketch."""
        out = {}
        with self._lock:
            for i in range(0, len(keys), 500):
                part = keys[i:i + 500]
                q = f"SELECT key, data FROM cell_sketches WHERE key IN ({','.join('?' * len(part))})"
                out.update((k, json.loads(d)) for k, d in self._db.execute(q, part).fetchall())
        return out

    # --- the task log: one row per task a worker started, in the order they started ---

    def task_started(self, job_id: str, fn: str, cells: list[int] | None, started: float) -> int:
        with self._lock, self._writing():
            cur = self._db.execute("INSERT INTO tasks (job_id, fn, cells, started) VALUES (?, ?, ?, ?)",
                                   (job_id, fn, None if cells is None else json.dumps([int(c) for c in cells]),
                                    started))
        return cur.lastrowid

    def task_finished(self, seq: int, finished: float, ok: bool) -> None:
        with self._lock, self._writing():
            self._db.execute("UPDATE tasks SET finished = ?, ok = ? WHERE seq = ?", (finished, int(ok), seq))

    def tasks(self, job_id: str | None = None) -> list[dict]:
        """The task log (of one job, or all), in the order the tasks started (``seq``); ``cells``:
        a sweep task's flat cells, else None."""
        cols = ("seq", "job_id", "fn", "cells", "started", "finished", "ok")
        q = f"SELECT {','.join(cols)} FROM tasks" + (" WHERE job_id = ?" if job_id else "") + " ORDER BY seq"
        with self._lock:
            rows = self._db.execute(q, (job_id,) if job_id else ()).fetchall()
        return [{**dict(zip(cols, r)), "cells": json.loads(r[3]) if r[3] else None} for r in rows]

    # --- traces ---

    def add_trace(self, t: list, theta_deg: list, *, limit: int | None = None) -> str:
        """Keep a trace; TraceQuotaFull when ``limit`` traces are kept already."""
        tid = uuid.uuid4().hex
        data = json.dumps({"t": t, "theta_deg": theta_deg})
        with self._lock:
            if limit is not None and self._db.execute("SELECT count(*) FROM traces").fetchone()[0] >= limit:
                raise TraceQuotaFull(limit)
            with self._writing():
                self._db.execute("INSERT INTO traces VALUES (?, ?, ?, ?)", (tid, time.time(), len(t), data))
        return tid

    def delete_trace(self, trace_id: str) -> bool:
        """Remove a trace (jobs made from it keep their own copy); False when there is none."""
        with self._lock, self._writing():
            return self._db.execute("DELETE FROM traces WHERE id = ?", (trace_id,)).rowcount > 0

    def trace(self, trace_id: str) -> dict | None:
        with self._lock:
            row = self._db.execute("SELECT data FROM traces WHERE id = ?", (trace_id,)).fetchone()
        return json.loads(row[0]) if row else None

    # --- array files ---

    def path(self, sub: str, job_id: str, ext: str) -> Path:
        uuid.UUID(hex=job_id)  # never a name that came from outside
        return self.dir / sub / f"{job_id}.{ext}"

    @staticmethod
    def _write_file(path: Path, data: bytes) -> None:
        """The file layer: every file the store writes goes through here (written and fsynced)."""
        with open(path, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())

    def write(self, sub: str, job_id: str, ext: str, data: bytes) -> None:
        """Atomic: a reader sees the whole file or none. A write that fails for space leaves no
        partial file and raises DiskFull."""
        p = self.path(sub, job_id, ext)
        tmp = p.with_suffix(p.suffix + ".tmp")
        try:
            self._write_file(tmp, data)
            os.replace(tmp, p)
        except OSError as exc:
            with contextlib.suppress(OSError):
                tmp.unlink()
            if is_space_error(exc):
                raise self._space(exc) from None
            raise

    def read(self, sub: str, job_id: str, ext: str) -> bytes | None:
        p = self.path(sub, job_id, ext)
        return p.read_bytes() if p.exists() else None
