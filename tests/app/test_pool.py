"""LocalPool on its own: what a library pool was checked against (docs/service.md, Executor).
A task starts when a worker takes it, a killed worker (busy or idle) costs only its own task,
cancel drops the queued tasks and replaces only the worker it stopped."""

import os
import signal
import threading

import pytest

from app.pool import LocalPool, Task

# One numba kernel: about 0.25 s of engine time per simulated second here.
def _engine(duration: float) -> dict:
    return {"model": "antagonistic", "duration": duration, "options": {"scheme": "euler", "h_max": 1e-6}}


LONG = _engine(200)  # far longer than any test here waits: it is killed or cancelled
SHORT = _engine(2)


class Log:
    """What the pool reported: the order of starts and ends, and each task's outcome."""

    def __init__(self):
        self.events: list[tuple[str, int]] = []
        self.done: dict[int, tuple[bool, object]] = {}
        self._cv = threading.Condition()

    def on_start(self, task: Task) -> None:
        with self._cv:
            self.events.append(("start", task.id))
            self._cv.notify_all()

    def on_done(self, task: Task, ok: bool, value) -> None:
        with self._cv:
            self.events.append(("done", task.id))
            self.done[task.id] = (ok, value if not ok else "ok")
            self._cv.notify_all()

    def started(self, task: Task) -> bool:
        return ("start", task.id) in self.events

    def wait(self, what: str, until, timeout: float = 120) -> None:
        with self._cv:
            if not self._cv.wait_for(until, timeout):
                raise TimeoutError(f"waiting for {what}; events: {self.events}")


def _pool(workers: int) -> tuple[LocalPool, Log]:
    log = Log()
    return LocalPool(workers, log.on_start, log.on_done), log


def _alive(pid: int) -> bool:
    try:
        return open(f"/proc/{pid}/stat").read().split()[2] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.slow  # over 3 s on two cores (--durations)
def test_a_task_starts_when_a_worker_takes_it_not_when_it_is_submitted():
    pool, log = _pool(1)
    try:
        first, second = (Task(job_id=j, fn="simulation", args=(SHORT,), timeout_s=120) for j in "ab")
        pool.submit(first)
        pool.submit(second)
        log.wait("both tasks", lambda: len(log.done) == 2)
        assert log.events == [("start", first.id), ("done", first.id), ("start", second.id), ("done", second.id)]
        assert log.done == {first.id: (True, "ok"), second.id: (True, "ok")}
    finally:
        pool.close()


@pytest.mark.slow
def test_a_killed_worker_fails_only_its_task_busy_or_idle():
    pool, log = _pool(2)
    try:
        x, y = (Task(job_id=j, fn="simulation", args=(LONG,), timeout_s=600) for j in "xy")
        queued = Task(job_id="z", fn="pack_json", args=({"z": 1},), timeout_s=60)
        for t in (x, y, queued):
            pool.submit(t)
        log.wait("x and y running", lambda: log.started(x) and log.started(y))
        victim = pool.worker_pids()[0]
        os.kill(victim, signal.SIGKILL)
        log.wait("the killed worker's task", lambda: x.id in log.done or y.id in log.done)
        (lost,) = [t for t in (x, y) if t.id in log.done]
        other = y if lost is x else x
        assert log.done[lost.id] == (False, "worker process died (exit code -9)")
        log.wait("the queued task, on the replacement", lambda: queued.id in log.done)
        assert log.done[queued.id] == (True, "ok") and other.id not in log.done, "only the killed worker's task failed"
        pool.cancel_job(other.job_id)
        log.wait("the cancelled task", lambda: other.id in log.done)
        assert log.done[other.id] == (False, "cancelled")

        idle = pool.worker_pids()[1]  # nothing running: an idle worker killed from outside
        os.kill(idle, signal.SIGKILL)
        after = Task(job_id="after", fn="pack_json", args=({},), timeout_s=60)
        pool.submit(after)
        log.wait("a task after an idle worker died", lambda: after.id in log.done)
        assert log.done[after.id] == (True, "ok")
        assert len(pool.worker_pids()) == 2 and victim not in pool.worker_pids()
        assert pool.pending() == 0
    finally:
        pool.close()


@pytest.mark.slow
def test_cancel_drops_the_queued_tasks_and_replaces_one_worker():
    pool, log = _pool(1)
    try:
        running, *queued = (Task(job_id="a", fn="simulation", args=(LONG,), timeout_s=600) for _ in range(4))
        for t in (running, *queued):
            pool.submit(t)
        log.wait("the job's first task running", lambda: log.started(running))
        (busy,) = pool.worker_pids()
        pool.cancel_job("a")
        after = Task(job_id="b", fn="pack_json", args=({},), timeout_s=60)
        pool.submit(after)
        log.wait("the next job's task", lambda: after.id in log.done)
        assert log.done == {running.id: (False, "cancelled"), after.id: (True, "ok")}
        assert not any(log.started(t) for t in queued), "a cancelled queued task was started"
        (replacement,) = pool.worker_pids()
        assert replacement != busy and not _alive(busy)
        assert pool.pending() == 0
    finally:
        pool.close()


@pytest.mark.slow
def test_background_tasks_wait_behind_tasks_submitted_after_them():
    pool, log = _pool(1)
    try:
        busy = Task(job_id="busy", fn="simulation", args=(SHORT,), timeout_s=120)
        pool.submit(busy)
        log.wait("the first task to start", lambda: log.started(busy))
        bg = [Task(job_id=f"bg{k}", fn="simulation", args=(SHORT,), timeout_s=120, background=True) for k in "12"]
        for t in bg:
            pool.submit(t)
        user = Task(job_id="user", fn="simulation", args=(SHORT,), timeout_s=120)
        pool.submit(user)
        log.wait("all tasks", lambda: len(log.done) == 4)
        starts = [i for what, i in log.events if what == "start"]
        assert starts == [busy.id, user.id, bg[0].id, bg[1].id]
    finally:
        pool.close()
