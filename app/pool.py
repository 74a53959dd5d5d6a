"""Executors that run tasks (``app.tasks`` functions by name) off the event loop.

:class:`LocalPool` keeps ``workers`` spawned processes, each fed over its own pipe by one
dispatcher thread. Owning the processes (rather than using ``ProcessPoolExecutor``) is what
lets it kill a task: a cancelled or over-time task's worker is terminated and replaced, and a
worker that dies fails only the task it was running, with the reason; the other jobs go on.
:class:`DaskPool` sends the same tasks to a Dask distributed scheduler.

Both call ``on_start(task)`` when a task begins and ``on_done(task, ok, value)`` when it ends
(``value``: the result, or the reason of the failure), from a background thread.
"""

from __future__ import annotations

import itertools
import logging
import math
import multiprocessing
import os
import threading
import time
from collections import deque
from dataclasses import dataclass, field
from multiprocessing.connection import wait
from typing import Any, Callable

log = logging.getLogger("app")


def _guarded(callback: Callable, *args) -> None:
    """A job manager's callback on the executor's thread: whatever it raises (a store that cannot
    be written, a bug) is one log line, never the end of that thread, which serves every task."""
    try:
        callback(*args)
    except Exception as exc:  # noqa: BLE001
        task = args[0]
        log.error("%s of task %s (job %s) failed: %s: %s", getattr(callback, "__name__", "callback"),
                  getattr(task, "fn", "?"), getattr(task, "job_id", "?"), type(exc).__name__, exc)


def limit_reason(task: "Task") -> str:
    """Why a task was stopped at its time limit: the words every pool uses."""
    return f"time limit exceeded (a task ran past its limit of {task.timeout_s:.0f} s)"


def _limit(time_limit: Callable, task: "Task") -> float:
    """``time_limit(task)``, or the task's own ``timeout_s`` when pricing it fails."""
    try:
        return float(time_limit(task))
    except Exception as exc:  # noqa: BLE001  (a limit is an estimate; the task still runs under its own)
        log.error("time limit of task %s (job %s): %s: %s", task.fn, task.job_id, type(exc).__name__, exc)
        return task.timeout_s


#: Task priorities, highest first: what a person waits for (a run, a map click, a fit), a
#: sweep's cells, the start-up computation of the cheap maps (docs/service.md, Priorities).
INTERACTIVE, SWEEP, BACKGROUND = 2, 1, 0


@dataclass
class Task:
    """``fn`` (a name in app.tasks) applied to ``args``, for job ``job_id``; stopped when it
    has run for ``timeout_s`` [s] (set again when it starts where the pool has a ``time_limit``:
    the job manager's limit from its expected cost, docs/service.md, Time limits). Queued tasks start highest ``priority`` first, in
    submission order within one priority: by default a ``sweep_cells`` task is a SWEEP task,
    a ``background`` one BACKGROUND (the start-up computation of the cheap maps), any other
    INTERACTIVE. A ``long`` task (a sweep task of a costly model: a minute or more) may be
    kept off the workers the pool reserves for interactive work."""

    job_id: str
    fn: str
    args: tuple
    timeout_s: float
    id: int = field(default_factory=itertools.count().__next__)
    deadline: float = math.inf
    meta: Any = None
    background: bool = False
    priority: int | None = None
    long: bool = False
    log_id: int | None = None  # the job manager's record of this task (app.store tasks)
    attempt: int = 1  # 2: a retry after its first worker died (app.jobs, docs/service.md)
    died: bool = False  # set by the pool when the task failed because its worker process died
    started: float | None = None  # when a worker took it [s since the epoch], as the job manager logged it
    # What its options make of its cost (the job manager's ETA): a run's or a sweep cell's predicted
    # steps over those at the default options (sim ModelSpec.work); a fit's model steps.
    work: float = 1.0

    def __post_init__(self):
        if self.priority is None:
            self.priority = BACKGROUND if self.background else SWEEP if self.fn == "sweep_cells" else INTERACTIVE
        self.background = self.priority <= BACKGROUND

    def retry(self) -> "Task":
        """The same work as a new task (a new id, not started yet), attempt one more."""
        return Task(job_id=self.job_id, fn=self.fn, args=self.args, timeout_s=self.timeout_s,
                    priority=self.priority, long=self.long, attempt=self.attempt + 1, work=self.work)


def _worker_main(conn, threads: int) -> None:
    """A worker's loop: receive (fn, args), send back ("ok", value) or ("error", reason)."""
    import ctypes
    import signal
    import sys
    os.environ.setdefault("NUMBA_NUM_THREADS", str(threads))
    if sys.platform.startswith("linux"):
        try:  # die with the server, so a killed server leaves no orphan computing on
            ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)
        except OSError:
            pass
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C stops the server, which stops us
    from app import tasks
    tasks.warm_up()  # imports and JIT caches load here, not inside a user's time limit
    conn.send(("ready", None))
    while True:
        try:
            msg = conn.recv()
        except EOFError:
            return
        if msg is None:
            return
        fn, args = msg
        try:
            conn.send(("ok", getattr(tasks, fn)(*args)))
        except Exception as e:  # the task's failure is data for its job, not the worker's end
            from sim.params import ParameterError
            reason = f"{e.field}: {e.reason}" if isinstance(e, ParameterError) else f"{type(e).__name__}: {e}"
            conn.send(("error", reason))


class _Worker:
    def __init__(self, ctx, threads: int):
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_worker_main, args=(child, threads), daemon=True)
        self.proc.start()
        child.close()
        self.task: Task | None = None
        self.ready = False

    def stop(self, kill: bool = False) -> None:
        if kill:
            self.proc.kill()
        else:
            try:
                self.conn.send(None)
            except OSError:
                pass
        self.proc.join(timeout=5)
        if self.proc.is_alive():
            self.proc.kill()
            self.proc.join(timeout=5)
        self.conn.close()


class LocalPool:
    """``workers`` processes; queued tasks start by priority, then in submission order. While
    ``reserve`` workers (at most all but one) are kept for interactive tasks, ``long`` and
    background tasks hold at most the other workers: an interactive task then finds a free
    worker at once."""

    def __init__(self, workers: int, on_start: Callable, on_done: Callable, threads_per_worker: int = 1,
                 reserve: int = 0, time_limit: Callable[[Task], float] | None = None):
        self._ctx = multiprocessing.get_context("spawn")
        # A task's limit is priced when a worker takes it, from the rates measured until then.
        self._time_limit = time_limit
        self.reserve = max(0, min(reserve, workers - 1))
        self._threads = threads_per_worker
        self._on_start, self._on_done = on_start, on_done
        self._lock = threading.Lock()
        self._queue: deque[Task] = deque()
        self._workers = [_Worker(self._ctx, threads_per_worker) for _ in range(workers)]
        self._wake_r, self._wake_w = self._ctx.Pipe(duplex=False)
        self._closed = False
        self._thread = threading.Thread(target=self._loop, name="local-pool", daemon=True)
        self._thread.start()

    # --- the API the job manager uses ---

    def submit(self, task: Task) -> None:
        with self._lock:  # behind every task of its priority or higher, before the lower ones;
            # a retry ahead of its priority's queued tasks (it was running already)
            k = next((i for i, t in enumerate(self._queue)
                      if t.priority < task.priority or (task.attempt > 1 and t.priority == task.priority)),
                     len(self._queue))
            self._queue.insert(k, task)
        self._wake()

    def cancel_job(self, job_id: str) -> None:
        """Drop the job's queued tasks and stop its running ones (their workers are replaced)."""
        with self._lock:
            self._queue = deque(t for t in self._queue if t.job_id != job_id)
            for w in self._workers:
                if w.task is not None and w.task.job_id == job_id:
                    w.task.meta = "cancelled"
                    w.proc.kill()
        self._wake()

    def pending(self) -> int:
        with self._lock:
            return len(self._queue) + sum(w.task is not None for w in self._workers)

    def snapshot(self) -> dict:
        """What the pool holds now: ``running`` [(task, seconds it has run)], ``queued`` (in the
        order they will start) and the number of ``workers``."""
        now = time.time()
        with self._lock:
            running = [(w.task, max(0.0, now - (w.task.deadline - w.task.timeout_s)))
                       for w in self._workers if w.task is not None]
            return {"running": running, "queued": list(self._queue), "workers": len(self._workers)}

    def worker_pids(self) -> list[int]:
        with self._lock:
            return [w.proc.pid for w in self._workers]

    def close(self) -> None:
        self._closed = True
        self._wake()
        self._thread.join(timeout=10)
        for w in self._workers:
            w.stop(kill=w.task is not None)

    # --- the dispatcher thread ---

    def _wake(self) -> None:
        try:
            self._wake_w.send(b"")
        except OSError:
            pass

    def _loop(self) -> None:
        while not self._closed:
            try:
                self._turn()
            except Exception as exc:  # noqa: BLE001  (this thread serves every task: it never ends on an error)
                log.error("local pool: %s: %s", type(exc).__name__, exc)
                time.sleep(0.1)

    def _turn(self) -> None:
        self._dispatch()
        with self._lock:
            waitables = [self._wake_r] + [w.conn for w in self._workers] + [w.proc.sentinel for w in self._workers]
            deadlines = [w.task.deadline for w in self._workers if w.task is not None]
        timeout = max(0.0, min(deadlines) - time.time()) if deadlines else None
        ready = wait(waitables, timeout=timeout)
        if self._wake_r in ready:
            while self._wake_r.poll():
                self._wake_r.recv_bytes()
        self._collect(ready)
        self._enforce_deadlines()

    def _next(self) -> Task | None:
        """Take the first queued task that may start now: an interactive one always; a long or a
        background one only while fewer than ``workers - reserve`` long or background tasks run
        (a running task is not pre-empted, so a background map's tasks on the reserved worker
        would make a click wait for them); short sweep tasks on any free worker (called with the
        lock held)."""
        holding = sum(w.task is not None and (w.task.long or w.task.background) for w in self._workers)
        for i, t in enumerate(self._queue):
            if (t.priority >= INTERACTIVE or not (t.long or t.background)
                    or holding < len(self._workers) - self.reserve):
                del self._queue[i]
                return t
        return None

    def _dispatch(self) -> None:
        started = []
        with self._lock:
            for w in self._workers:
                if w.ready and w.task is None and self._queue:
                    task = self._next()
                    if task is None:
                        break
                    if self._time_limit is not None:
                        task.timeout_s = _limit(self._time_limit, task)
                    task.deadline = time.time() + task.timeout_s
                    try:
                        w.conn.send((task.fn, task.args))
                    except OSError:
                        self._queue.appendleft(task)
                        continue
                    w.task = task
                    started.append(task)
        for t in started:
            _guarded(self._on_start, t)

    def _collect(self, ready) -> None:
        finished = []
        with self._lock:
            for i, w in enumerate(self._workers):
                if not w.ready and w.conn in ready:
                    try:
                        w.ready = w.conn.recv()[0] == "ready"
                    except (EOFError, OSError):
                        pass
                if w.task is None:
                    continue
                if w.conn in ready:
                    try:
                        status, value = w.conn.recv()
                        finished.append((w.task, status == "ok", value))
                        w.task = None
                        continue
                    except (EOFError, OSError):
                        pass
                if w.proc.sentinel in ready or not w.proc.is_alive():
                    w.proc.join(timeout=1)
                    task = w.task
                    task.died = not isinstance(task.meta, str)  # not killed by us (cancel, time limit)
                    reason = (task.meta if isinstance(task.meta, str) else
                              f"worker process died (exit code {w.proc.exitcode})")
                    finished.append((task, False, reason))
                    w.task = None
                    w.conn.close()
                    self._workers[i] = _Worker(self._ctx, self._threads)
            for i, w in enumerate(self._workers):  # idle workers that died (e.g. killed from outside)
                if w.task is None and not w.proc.is_alive():
                    w.conn.close()
                    self._workers[i] = _Worker(self._ctx, self._threads)
        for task, ok, value in finished:
            _guarded(self._on_done, task, ok, value)

    def _enforce_deadlines(self) -> None:
        with self._lock:
            for w in self._workers:
                if w.task is not None and w.task.deadline <= time.time() and w.task.meta is None:
                    w.task.meta = limit_reason(w.task)
                    w.proc.kill()


class DaskPool:
    """The same tasks on a Dask distributed scheduler at ``address`` (its workers need this
    package installed). A cancelled or over-time task is cancelled on the cluster; Dask cannot
    interrupt a task already running, so its result is then discarded."""

    def __init__(self, address: str, on_start: Callable, on_done: Callable, client=None,
                 time_limit: Callable[[Task], float] | None = None):
        from distributed import Client
        self._time_limit = time_limit
        self._client = client or Client(address, timeout=10)
        self._on_start, self._on_done = on_start, on_done
        self._lock = threading.Lock()
        self._futures: dict[int, tuple[Task, Any]] = {}
        self._closed = False
        self._timer = threading.Thread(target=self._watch, name="dask-deadlines", daemon=True)
        self._timer.start()

    def submit(self, task: Task) -> None:
        from app import tasks
        if self._time_limit is not None:  # from the submission: Dask does not say when a task starts
            task.timeout_s = _limit(self._time_limit, task)
        task.deadline = time.time() + task.timeout_s
        # Dask runs higher priorities first: interactive +1, sweeps 0, background -1.
        fut = self._client.submit(getattr(tasks, task.fn), *task.args, pure=False,
                                  priority=task.priority - SWEEP)
        with self._lock:
            self._futures[task.id] = (task, fut)
        _guarded(self._on_start, task)
        fut.add_done_callback(lambda f, t=task: self._finished(t, f))

    def _finished(self, task: Task, fut) -> None:
        with self._lock:
            if self._futures.pop(task.id, None) is None:
                return
        if fut.cancelled():
            ok, value = False, task.meta or "cancelled"
        else:
            try:
                ok, value = True, fut.result()
            except Exception as e:  # the task's failure is data for its job, as in a local worker
                ok, value = False, self._reason(e)
        _guarded(self._on_done, task, ok, value)

    @staticmethod
    def _reason(e: Exception) -> str:
        """The failure as the local workers word it: a ParameterError names its field."""
        from sim.params import ParameterError
        return f"{e.field}: {e.reason}" if isinstance(e, ParameterError) else f"{type(e).__name__}: {e}"

    def cancel_job(self, job_id: str) -> None:
        with self._lock:
            mine = [(t, f) for t, f in self._futures.values() if t.job_id == job_id]
        for t, f in mine:
            t.meta = "cancelled"
            f.cancel()

    def pending(self) -> int:
        with self._lock:
            return len(self._futures)

    def snapshot(self) -> dict:
        """As LocalPool's, from what this client knows: the futures not yet finished, as many
        running as the cluster has threads (highest priority, earliest first)."""
        with self._lock:
            tasks = sorted((t for t, _ in self._futures.values()), key=lambda t: (-t.priority, t.id))
        try:
            workers = max(1, sum(self._client.nthreads().values()))
        except Exception:  # a cluster that does not answer: count one
            workers = 1
        now = time.time()
        running = [(t, max(0.0, now - (t.deadline - t.timeout_s))) for t in tasks[:workers]]
        return {"running": running, "queued": tasks[workers:], "workers": workers}

    def _watch(self) -> None:
        while not self._closed:
            time.sleep(0.5)
            with self._lock:
                late = [(t, f) for t, f in self._futures.values() if t.deadline <= time.time()]
            for t, f in late:
                t.meta = limit_reason(t)
                f.cancel()

    def close(self) -> None:
        self._closed = True
        self._client.close()
