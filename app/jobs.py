"""Jobs: simulations, sweeps and fits, queued to an executor and recorded in the store.

A job's request is hashed with the code version and the versions of the numerical libraries
(:func:`identity`); an identical request is answered by the finished job (or joined to the
running one) instead of being computed again. Sweeps are split into tasks of cells; each
finished task's cells are committed at once, so a restarted server resumes a sweep with only
its missing cells.
"""

from __future__ import annotations

import functools
import hashlib
import heapq
import importlib.metadata
import io
import json
import logging
import math
import threading
import time
from collections import deque

import numpy as np

from app import costs
from app.pool import BACKGROUND, INTERACTIVE, SWEEP, DaskPool, LocalPool, Task
from app.results import npz_load, unpack_json
from app.settings import Settings
from app.store import ACTIVE, DiskFull, ResultDamaged, Store
from sim import code_version, models
from sim.flags import BY_NAME, LOST, UNDEFINED
from sim.params import ParameterError

FLAG_NAME = {f.code: name for name, f in BY_NAME.items()}
from sim.requests import RunRequest
from sim.analysis.sweeps import SweepResult, SweepSpec
from sim.analysis.sweeps.order import coarse_to_fine, region_mask
from sim.analysis.sweeps.runner import extra_metrics, metric_unit


log = logging.getLogger("app")


#: A fit's wall time per model step before one has been timed here [s]: about 3e-7 on one core
#: of the 2-core development machine (docs/service.md, Limits).
FIT_STEP_S = 3e-7


class QueueFull(Exception):
    """Too many queued and running jobs; retry after ``retry_after`` seconds."""

    def __init__(self, retry_after: int):
        super().__init__("the job queue is full")
        self.retry_after = retry_after


#: The libraries whose version can change a number: a job's identity includes their versions.
NUMERICAL_LIBRARIES = ("mujoco", "numba", "numpy")
#: Those of the optional backend "warp" (the extra gpu), in the identity where installed.
OPTIONAL_NUMERICAL_LIBRARIES = ("mujoco-warp", "warp-lang")


@functools.cache
def library_versions() -> dict[str, str]:
    """Installed versions of :data:`NUMERICAL_LIBRARIES` (and of the optional ones that are
    installed), from their package metadata."""
    out = {name: importlib.metadata.version(name) for name in NUMERICAL_LIBRARIES}
    for name in OPTIONAL_NUMERICAL_LIBRARIES:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            pass
    return out


def identity(code: str) -> str:
    """What a job's numbers depend on: the code version and the numerical libraries' versions,
    e.g. ``0.1.0+db7d6ff mujoco=4.0.1 numba=0.68.1 numpy=2.4.6``."""
    return " ".join([code, *(f"{name}={v}" for name, v in sorted(library_versions().items()))])


#: How many of the last finished tasks the queue's measured drain (Retry-After) averages over.
DRAIN_WINDOW = 32

#: The weight of the last finished task in a model's measured rate (the exponentially weighted
#: mean over its recent tasks, per worker; docs/service.md, ETA): 0.5, so that the rate
#: follows the machine's load within two or three tasks (the whole sweep's mean, used before,
#: kept a rate measured at a load that had passed; docs/service.md, the whole-map run).
RATE_WEIGHT = 0.5


class JobManager:
    def __init__(self, settings: Settings, *, dask_client=None):
        self.settings = settings
        self.store = Store(settings.data_dir)
        self.code_version = code_version()
        self._specs: dict[str, SweepSpec] = {}
        self._lock = threading.Lock()
        self._task_s = 1.0  # running mean of a task's wall time [s]: the cost of a task nothing else prices
        self._drain: deque[float] = deque(maxlen=DRAIN_WINDOW)  # busy seconds per finished task (Retry-After)
        self._last_finish = -math.inf  # when the last task ended [s since the epoch]
        self._drain_lock = threading.Lock()  # not _lock: _admit reads the drain while _submit holds that
        self._run_rate: dict[str, float] = {}  # model -> a run's wall time per simulated time [s/unit]
        self._fn_s: dict[str, float] = {}  # task function -> running mean of its wall time [s] (fits)
        self._rate: dict[tuple[str, int], float] = {}  # (model, threads) -> sweep task wall time per cell-unit [s]
        self._eta_at: dict[str, tuple] = {}  # job -> (when it should end, when it starts, jobs ahead, state made at)
        self._ends = 0  # tasks ended so far: a queued job's estimate is remade when the work ahead of it moves
        self._lost: dict[str, str] = {}  # sweep job -> why some of its cells were lost (their worker died twice)
        self._work: dict[str, float] = {}  # sweep job -> its cells' work over the default options' (Task.work)
        self._fit_step_s = FIT_STEP_S  # running mean of a fit's wall time per model step [s]
        if settings.executor == "local":
            self.pool = LocalPool(settings.workers, self._on_start, self._on_done,
                                  threads_per_worker=settings.threads_per_worker,
                                  reserve=settings.interactive_reserve, time_limit=self.time_limit)
        else:
            self.pool = DaskPool(settings.executor, self._on_start, self._on_done, client=dask_client,
                                 time_limit=self.time_limit)
        self._recover()

    def close(self) -> None:
        self.pool.close()
        self.store.close()

    # --- submitting ---

    def _hash(self, kind: str, request: dict) -> str:
        text = json.dumps({"kind": kind, "request": request, "code": identity(self.code_version)}, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()

    def _existing(self, kind: str, h: str) -> dict | None:
        return self.store.find(kind, h, ("done",)) or self.store.find(kind, h, ACTIVE)

    def _admit(self) -> None:
        full = self.store.disk_full()  # new work is refused while the disk is full (507)
        if full is not None:
            raise full
        if self.store.count_active() >= self.settings.max_queue:
            raise QueueFull(retry_after=max(1, math.ceil(self.drain_s())))

    def drain_s(self) -> float:
        """Seconds until the tasks the pool holds (queued and running) have drained, at the
        measured drain: the mean time between task ends while the pool was busy (each end's
        interval counts from the previous end, or from the task's start if it started later)
        over the last :data:`DRAIN_WINDOW` ends, times the tasks held. So it counts what the
        workers really achieve together (a long task held off the reserved worker, dispatch,
        start-up), not a task's duration over the number of workers. Before any task has
        ended: the held tasks' expected costs (:meth:`_task_cost`) over the workers."""
        with self._drain_lock:
            drain = list(self._drain)
        if drain:
            return self.pool.pending() * (sum(drain) / len(drain))
        snap = self.pool.snapshot()
        held = [max(0.0, self._task_cost(t) - ran) for t, ran in snap["running"]]
        held += [self._task_cost(t) for t in snap["queued"]]
        return sum(held) / max(1, snap["workers"])

    def submit_simulation(self, req: RunRequest) -> tuple[dict, bool]:
        """(job, answered from an earlier job)."""
        request = json.loads(req.key())
        return self._submit("simulation", request, 1, lambda job: self._queue_simulation(job["id"], request))

    def with_backend(self, spec: SweepSpec) -> SweepSpec:
        """``spec`` with its engine named: a model with a backend option and a spec that names
        none runs on the service's default (``Settings.sweep_backend``), and its key says so."""
        if spec.backend is None and "backend" in spec.model_spec.option_infos:
            import dataclasses
            return dataclasses.replace(spec, backend=self.settings.sweep_backend)
        return spec

    def submit_sweep(self, spec: SweepSpec, *, background: bool = False) -> tuple[dict, bool]:
        """(job, answered from an earlier job). A ``background`` sweep's tasks wait behind every
        other task (app.pool.Task.background)."""
        spec = self.with_backend(spec)
        self.settings.limits.check_sweep(spec)
        request = spec.to_dict()
        return self._submit("sweep", request, spec.n_cells,
                            lambda job: self._start_sweep(job["id"], spec, np.arange(spec.n_cells),
                                                          background=background))

    def find_sweep(self, spec: SweepSpec) -> dict | None:
        """The finished, else the queued or running, job of exactly ``spec``; None when there is none."""
        return self._existing("sweep", self._hash("sweep", self.with_backend(spec).to_dict()))

    def latest_sweep(self, spec: SweepSpec) -> dict | None:
        """As :meth:`find_sweep`, else the newest failed or cancelled job of ``spec`` (what its
        gallery card shows: why it stopped; posting it again resumes it)."""
        h = self._hash("sweep", self.with_backend(spec).to_dict())
        return self._existing("sweep", h) or self.store.find("sweep", h, ("failed", "cancelled"))

    def eta_s(self, job: dict) -> float | None:
        """Seconds until a queued or running sweep is done: one estimate (:meth:`_sweep_schedule`:
        the work ahead of it, then its own) made when the sweep starts and again each time a
        task ends (of it, or of the work ahead), counting down in between, so that every reader
        (the gallery card, the map panel, its event stream) gets the same number at the same
        moment. None when the job is not an active sweep or its model has no cost yet."""
        at = self._estimate(job)
        return None if at is None else max(0.0, at[0] - time.time())

    def ahead_of(self, job: dict) -> tuple[float | None, list[dict]]:
        """(seconds until the first task of a queued sweep starts, the jobs whose work is ahead
        of it: [{id, kind, label}] in the order they hold the workers). (None, []) once it runs,
        or for a job that is not an active sweep."""
        at = self._estimate(job)
        if at is None or job["status"] != "queued":
            return None, []
        return max(0.0, at[1] - time.time()), [self.job_label(j) for j in at[2]]

    def _estimate(self, job: dict) -> tuple | None:
        if job["kind"] != "sweep" or job["status"] not in ACTIVE:
            self._eta_at.pop(job["id"], None)
            return None
        state = (job["status"], job["done"], self._ends)
        at = self._eta_at.get(job["id"])
        if at is None or at[3] != state:
            plan = self._sweep_schedule(job)
            if plan is None:
                return None
            now = time.time()
            at = self._eta_at[job["id"]] = (now + plan[0], now + plan[1], plan[2], state)
        return at

    def job_label(self, job_id: str) -> dict:
        """A job as the page names it in a queue: a thesis map by its figure ("Fig. 7.6A"),
        another sweep, run or fit by its model."""
        job = self.store.job(job_id)
        if job is None:
            return {"id": job_id, "kind": None, "label": "a job"}
        request = json.loads(job["request"])
        model = request.get("model") if isinstance(request.get("model"), str) else None
        if job["kind"] == "sweep" and request.get("preset"):
            from sim.analysis import thesis_claims
            label = thesis_claims.figure_of(request["preset"], request.get("title") or "").figure
        elif job["kind"] == "fit":
            label = "a fit"
        else:
            name = (model or "model").replace("_", " ")
            label = f"{'an' if name[0] in 'aeiou' else 'a'} {name} {'map' if job['kind'] == 'sweep' else 'run'}"
        return {"id": job_id, "kind": job["kind"], "label": label}

    def _sweep_schedule(self, job: dict) -> tuple[float, float, list[str]] | None:
        """(seconds until the sweep is done, seconds until its first queued task starts (0 when
        one runs), the other jobs whose tasks run or start before its first) from the pool's
        tasks laid on its workers in the order they start, each with its expected time
        (:meth:`_task_cost`; a running task its time left): a long or background task only on
        the workers the reserve leaves them (LocalPool._next). Without tasks of it in the pool,
        its own work alone (:meth:`_sweep_estimate`); None when its model has no cost yet."""
        spec = self.spec(job)
        if self._model_rate(spec.model, self._sweep_threads(spec)) is None:
            return None
        snap = self.pool.snapshot()
        jid = job["id"]
        mine_left = sum(t.job_id == jid for t in snap["queued"])
        if not mine_left and not any(t.job_id == jid for t, _ in snap["running"]):
            own = self._sweep_estimate(job)
            return None if own is None else (own, 0.0, [])
        workers = max(1, snap["workers"])
        local = isinstance(self.pool, LocalPool)
        any_free = [0.0] * workers  # when each worker is free [s from now]
        long_free = [0.0] * max(1, workers - self.pool.reserve if local else workers)
        ahead: list[str] = []
        end, start = 0.0, None

        def place(t: Task, cost: float) -> tuple[float, float]:
            limited = local and (t.long or t.background) and t.priority < INTERACTIVE
            a = heapq.heappop(any_free)
            b = heapq.heappop(long_free) if limited else 0.0
            begin = max(a, b)
            heapq.heappush(any_free, begin + cost)
            if limited:
                heapq.heappush(long_free, begin + cost)
            return begin, begin + cost

        for t, ran in snap["running"]:
            _, fin = place(t, max(0.0, self._task_cost(t) - ran))
            if t.job_id == jid:
                end, start = max(end, fin), 0.0
            elif t.job_id not in ahead:
                ahead.append(t.job_id)
        for t in snap["queued"]:
            if not mine_left:
                break
            begin, fin = place(t, self._task_cost(t))
            if t.job_id == jid:
                mine_left -= 1
                end = max(end, fin)
                start = begin if start is None else min(start, begin)
            elif start is None and t.job_id not in ahead:
                ahead.append(t.job_id)
        return end, start or 0.0, ahead if job["status"] == "queued" else []

    def _sweep_threads(self, spec: SweepSpec) -> int:
        t = self._batch_threads(spec)
        return t if t is not None else self.settings.threads_per_worker

    def _model_rate(self, model: str, threads: int) -> float | None:
        """A sweep task's wall time per cell-unit (simulated time x work) on one worker [s]: the
        exponentially weighted mean over the model's recent tasks here (:data:`RATE_WEIGHT`),
        else its benchmark prior (app.costs); None when neither is known."""
        return self._rate.get((model, threads)) or costs.prior(model, threads)

    def _sweep_estimate(self, job: dict) -> float | None:
        """The sweep's own work: cells left x their simulated time x the model's rate
        (:meth:`_model_rate`: its recent tasks', else its prior), over the tasks of it that
        run at once."""
        spec = self.spec(job)
        left = job["total"] - job["done"]
        threads = self._sweep_threads(spec)
        rate = self._model_rate(spec.model, threads)
        if rate is None:
            return None
        if spec.model_spec.costly and isinstance(self.pool, LocalPool):
            slots = self.settings.workers - self.pool.reserve
        else:
            slots = self.pool.snapshot()["workers"]
        tasks_left = math.ceil(left / max(1, spec.model_spec.sweep_chunk))
        # a cell's simulated time is its own (a slow beetle walk lasts longer: ModelSpec.seconds)
        work = self._work.get(job["id"], 1.0)  # own rates are per unit of work already
        return left * float(spec.cell_seconds().mean()) * work * rate / max(1, min(slots, tasks_left))

    def _task_seconds(self, t: Task) -> float:
        """The simulated time a sweep or simulation task runs, over all its cells [model time
        unit]: each cell's or the run's own (ModelSpec.seconds), not the requested duration."""
        if t.fn == "sweep_cells":
            spec = self._specs.get(t.job_id) or SweepSpec.from_dict(t.args[0])
            return float(spec.cell_seconds(t.args[1]).sum()) if len(t.args[1]) else 0.0
        request = t.args[0]
        duration = float(request.get("duration") or 0)
        try:
            return models.get(request.get("model")).seconds(request.get("params") or {}, duration)
        except Exception:  # a model this service no longer knows: the request's own duration
            return duration

    def _task_cost(self, t: Task) -> float:
        """Expected wall time of a task [s]: its model's measured time per simulated second of
        its cells (sweep tasks: the recent tasks' rate on as many threads, :meth:`_model_rate`)
        or of the run, else its model's prior cost (app.costs), else the running mean of any task."""
        if t.fn in ("sweep_cells", "simulation"):
            model, seconds = t.args[0].get("model"), self._task_seconds(t)
            threads = t.args[2] if t.fn == "sweep_cells" and len(t.args) > 2 else self.settings.threads_per_worker
            if t.fn == "sweep_cells" and (rate := self._rate.get((model, threads))) is not None:
                return rate * seconds * t.work
            if t.fn == "simulation" and (rate := self._run_rate.get(model)) is not None:
                return rate * seconds * t.work
            prior = costs.prior(model, threads) if model else None
            return prior * seconds * t.work if prior is not None else self._task_s
        if t.fn == "fit":  # the model steps of the fit at the measured (or prior) time per step
            return self._fit_step_s * t.work
        return self._fn_s.get(t.fn, self._task_s)

    def time_limit(self, t: Task) -> float:
        """A task's time limit [s], set when a worker takes it (docs/service.md, Time limits):
        ``IJL_TASK_LIMIT_MARGIN`` x its expected cost, at least ``IJL_JOB_TIMEOUT_S``. The
        expected cost is the larger of the measured one (:meth:`_task_cost`) and the one its
        model's benchmark prior gives, so a rate measured on an idle moment does not cut a
        task short when the load comes back. A job as a whole has no limit: a map of any size
        the limits accept finishes, task by task."""
        cost = self._task_cost(t)
        if t.fn in ("sweep_cells", "simulation"):
            model = t.args[0].get("model")
            threads = t.args[2] if t.fn == "sweep_cells" and len(t.args) > 2 else self.settings.threads_per_worker
            prior = costs.prior(model, threads) if model else None
            if prior is not None:
                cost = max(cost, prior * self._task_seconds(t) * t.work)
        elif t.fn == "fit":
            cost = max(cost, FIT_STEP_S * t.work)
        return max(self.settings.job_timeout_s, self.settings.task_limit_margin * cost)

    def queue_state(self, job: dict) -> tuple[int | None, float | None]:
        """(position, eta_s) of an active job. ``position``: how many queued tasks start before
        the job's first queued one (0: it is next), None once a task of it runs. ``eta_s`` of a
        run or a fit: seconds until it is done, the pool's running and queued tasks ahead of it
        laid on its workers with their expected times (:meth:`_task_cost`); of a sweep,
        :meth:`eta_s`."""
        if job["status"] not in ACTIVE:
            return None, None
        snap = self.pool.snapshot()
        mine_running = [(t, ran) for t, ran in snap["running"] if t.job_id == job["id"]]
        queued = snap["queued"]
        position = None
        if not mine_running:
            position = next((k for k, t in enumerate(queued) if t.job_id == job["id"]), None)
        if job["kind"] == "sweep":
            return position, self.eta_s(job)
        if mine_running:
            t, ran = mine_running[0]
            return None, max(0.0, self._task_cost(t) - ran)
        if position is None:
            return None, None
        free = sorted(max(0.0, self._task_cost(t) - ran) for t, ran in snap["running"])
        free += [0.0] * max(0, snap["workers"] - len(free))
        heapq.heapify(free)
        for t in queued[:position]:
            heapq.heappush(free, heapq.heappop(free) + self._task_cost(t))
        return position, free[0] + self._task_cost(queued[position])

    def submit_fit(self, trace: dict, options: dict) -> tuple[dict, bool]:
        """(job, answered from an earlier job); a fit larger than the limits' ``max_fit_steps``
        is refused (ParameterError naming ``maxiter``)."""
        from sim.analysis.calibration import FIT_PARAMS, FIT_POPSIZE, fit_steps, trace_steps
        free = max(1, len([n for n in FIT_PARAMS if n not in options.get("fixed", {})]))
        ensemble, maxiter = options.get("ensemble", 1), options.get("maxiter", 1000)
        self.settings.limits.check_fit(fit_steps(trace["t"], free=free, ensemble=ensemble, maxiter=maxiter),
                                       f"{ensemble} members x a population of {FIT_POPSIZE * free} x "
                                       f"{maxiter + 1} generations x {trace_steps(trace['t'])} steps of one run over "
                                       f"the trace ({trace_steps(trace['t']) - len(trace['t'])} steps of its span + "
                                       f"{len(trace['t'])} rows)")
        request = {"trace": trace, "options": options}
        return self._submit("fit", request, 1, lambda job: self._queue_fit(job["id"], request))

    def _submit(self, kind: str, request: dict, total: int, queue) -> tuple[dict, bool]:
        h = self._hash(kind, request)
        with self._lock:
            old = self._existing(kind, h)
            if old is not None:
                return old, True
            self._admit()
            job = self.store.new_job(kind, h, request, identity(self.code_version), total)
        queue(job)
        return self.store.job(job["id"]) or job, False  # a sweep the cell store filled is done already

    def _timeout(self) -> float:
        """A task's limit until a worker takes it and :meth:`time_limit` prices it."""
        return self.settings.job_timeout_s

    # Priorities (app.pool; docs/service.md, Priorities): runs (map clicks among them) and fits
    # are interactive and start ahead of any queued sweep task; sweeps' tasks come next, the
    # start-up precompute's last. A costly model's sweep task is ``long``: while the local
    # pool keeps ``IJL_INTERACTIVE_RESERVE`` workers for interactive work, long tasks hold the
    # others only, and a batched model's batch is stepped on the threads of the kept workers.

    @staticmethod
    def _run_work(request: dict) -> float:
        """A run's predicted steps over those of the same run at the default options (1 where
        the model predicts none): the ETA's factor (docs/service.md, Limits)."""
        try:
            req = RunRequest.parse(request)
            _, stimulus, opts = req.build()
            return req.spec.work(stimulus, req.spec.seconds(req.params, req.duration), opts, req.params)
        except Exception:  # noqa: BLE001  (an estimate; the run itself reports any problem)
            return 1.0

    @staticmethod
    def _sweep_work(spec: SweepSpec) -> float:
        """As :meth:`_run_work`, for a sweep's costliest cell."""
        from sim.requests import sweep_cell_inputs
        ms = spec.model_spec
        if ms.steps is None:
            return 1.0
        try:
            return sweep_cell_inputs(spec).work(ms)
        except Exception:  # noqa: BLE001
            return 1.0

    @staticmethod
    def _fit_work(request: dict) -> float:
        from sim.analysis.calibration import FIT_PARAMS, fit_steps
        options = request["options"]
        free = max(1, len([n for n in FIT_PARAMS if n not in options.get("fixed", {})]))
        return fit_steps(request["trace"]["t"], free=free, ensemble=options.get("ensemble", 1),
                         maxiter=options.get("maxiter", 1000))

    def _queue_simulation(self, job_id: str, request: dict) -> None:
        self.pool.submit(Task(job_id=job_id, fn="simulation", args=(request,), timeout_s=self._timeout(),
                              priority=INTERACTIVE, work=self._run_work(request)))

    def _queue_fit(self, job_id: str, request: dict) -> None:
        self.pool.submit(Task(job_id=job_id, fn="fit", args=(request["trace"], request["options"]),
                              timeout_s=self._timeout(), priority=INTERACTIVE, work=self._fit_work(request)))

    def _batch_threads(self, spec: SweepSpec) -> int | None:
        """Threads a long task of a batched model steps its batch on: its worker's and a share
        of the reserved workers' (which stay idle until interactive work comes); None: the worker's."""
        reserve = getattr(self.pool, "reserve", 0)
        if not (spec.model_spec.batched and spec.model_spec.costly and reserve):
            return None
        w = self.settings.workers
        return self.settings.threads_per_worker * max(1, w // (w - reserve))

    @staticmethod
    def cell_order(spec: SweepSpec) -> np.ndarray:
        """Every flat cell of ``spec`` in the order its tasks compute them: coarse to fine
        (sim.analysis.sweeps.order: every 4th cell along each axis first), and within each
        level the region of interest its preset's thesis figure names (Fig. 7.6's) first."""
        first = None
        if spec.preset:
            from sim.analysis import thesis_claims
            names = [a.name for a in spec.axes]
            regions = [c for c in thesis_claims.claims_on(spec.preset, names, spec.metric)
                       if isinstance(c, thesis_claims.Region)]
            if regions:
                values = spec.axis_values()
                first = np.logical_or.reduce([region_mask([values[n] for n in names], [r.bounds.get(n) for n in names])
                                              for r in regions])
        return coarse_to_fine(spec.shape, first=first)

    # --- the cell store: one computation per cell (docs/service.md, Cell store) ---

    def cell_key(self, spec: SweepSpec, cell: int) -> str | None:
        """The identity of a cell's run: its exact run (model, every parameter, stimulus,
        duration, options: ``SweepSpec.cell_request``), what it measures (the metrics and their
        options) and the code and library versions. None for a model whose runs do not measure
        every metric at once (its cells are stored with their sweep only)."""
        if not spec.model_spec.records_every_metric:
            return None
        prefix = json.dumps({"measured": sorted(spec.measured()), "metric_options": spec.metric_options,
                             "code": identity(self.code_version)}, sort_keys=True)
        text = prefix + json.dumps(spec.cell_request(int(cell)), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()

    def _start_sweep(self, job_id: str, spec: SweepSpec, todo: np.ndarray, *, background: bool = False) -> None:
        """Fill the sweep's cells that an earlier failed or cancelled job of the same request
        finished, and those the cell store holds; queue the others (none: done)."""
        todo = self._reuse_cells(job_id, spec, [int(c) for c in todo])
        if spec.model_spec.records_every_metric and todo:
            keys = {c: self.cell_key(spec, c) for c in todo}
            found = self.store.cell_runs(list(keys.values()))
            have = [c for c in todo if keys[c] in found]
            if have:
                names = extra_metrics(spec)
                nan = float("nan")
                got = [found[keys[c]] for c in have]
                values = [nan if d[spec.metric][0] is None else d[spec.metric][0] for d in got]
                flags = [d[spec.metric][1] for d in got]
                extra = {k: [nan if d.get(k, [None])[0] is None else d[k][0] for d in got] for k in names}
                self.store.add_cells(job_id, have, values, flags, extra)
                todo = [c for c in todo if keys[c] not in found]
        if todo:
            self._queue_cells(job_id, spec, np.asarray(todo, dtype=int), background=background)
        else:
            self._finish_sweep(job_id)

    def _reuse_cells(self, job_id: str, spec: SweepSpec, todo: list[int]) -> list[int]:
        """Copy into the job the cells of ``todo`` that the newest failed or cancelled job of the
        same request (the same hash: the same spec, code and library versions) finished, but
        not its lost ones; returns the cells still to compute."""
        job = self.store.job(job_id)
        prev = self.store.find("sweep", job["hash"], ("failed", "cancelled")) if job and todo else None
        if prev is None or prev["id"] == job_id:
            return todo
        want = set(todo)
        rows = [r for r in self.store.cells(prev["id"]) if r[0] in want and r[2] != LOST]
        if rows:
            names = extra_metrics(spec)
            self.store.add_cells(job_id, [r[0] for r in rows], [r[1] for r in rows], [r[2] for r in rows],
                                 {k: [(r[3] or {}).get(k) for r in rows] for k in names})
        have = {r[0] for r in rows}
        return [c for c in todo if c not in have]

    def _store_cell_runs(self, task: Task, value: dict) -> None:
        """Every metric of a finished task's cells into the cell store (a cancelled sweep's too)."""
        if not value.get("metrics"):
            return
        spec = SweepSpec.from_dict(task.args[0])
        metrics = value["metrics"]
        rows = [(self.cell_key(spec, c), {m: (v[i], f[i]) for m, (v, f) in metrics.items()})
                for i, c in enumerate(value["cells"])]
        self.store.put_cell_runs([r for r in rows if r[0] is not None])
        sketches = [(self.cell_key(spec, c), d) for c, d in zip(value["cells"], value.get("sketches") or [])]
        self.store.put_cell_sketches([(k, d) for k, d in sketches if k is not None and d is not None])

    def cell_sketches(self, job: dict, cells: list[int]) -> dict[int, dict]:
        """The stored sketches of ``cells`` of a sweep (cell -> sketch): the cell store's, so a
        map whose cells another map computed has them too; none for a model without sketches."""
        spec = self.spec(job)
        keys = {c: self.cell_key(spec, c) for c in cells}
        found = self.store.cell_sketches([k for k in keys.values() if k is not None])
        return {c: found[k] for c, k in keys.items() if k in found}

    def _queue_cells(self, job_id: str, spec: SweepSpec, todo: np.ndarray, *, background: bool = False) -> None:
        self._specs[job_id] = spec
        rank = np.empty(spec.n_cells, dtype=int)
        rank[self.cell_order(spec)] = np.arange(spec.n_cells)
        todo = np.asarray(todo, dtype=int)
        todo = todo[np.argsort(rank[todo], kind="stable")]  # coarse to fine: the whole map early
        chunk = spec.model_spec.sweep_chunk
        d = spec.to_dict()
        threads = self._batch_threads(spec)
        extra = () if threads is None else (threads,)
        work = self._work[job_id] = self._sweep_work(spec)
        for i in range(0, len(todo), chunk):
            self.pool.submit(Task(job_id=job_id, fn="sweep_cells", args=(d, todo[i:i + chunk].tolist(), *extra),
                                  timeout_s=self._timeout(), priority=BACKGROUND if background else SWEEP,
                                  long=spec.model_spec.costly, work=work))

    def _recover(self) -> None:
        """Requeue what a previous server left queued or running: a sweep only its missing cells."""
        for job in reversed(self.store.jobs(statuses=ACTIVE, limit=10_000)):
            request = json.loads(job["request"])
            self.store.update(job["id"], status="queued")
            if job["kind"] == "simulation":
                self._queue_simulation(job["id"], request)
            elif job["kind"] == "fit":
                self._queue_fit(job["id"], request)
            else:
                try:
                    spec = SweepSpec.from_dict(request)
                except ParameterError as e:  # e.g. a warp sweep left by a server that had MuJoCo Warp
                    self.store.update(job["id"], status="failed", error=f"{e.field}: {e.reason}",
                                      finished=time.time())
                    continue
                have = {c for c, *_ in self.store.cells(job["id"])}
                todo = np.array([c for c in range(spec.n_cells) if c not in have], dtype=int)
                self._start_sweep(job["id"], spec, todo)

    # --- callbacks from the executor's thread ---

    def _on_start(self, task: Task) -> None:
        task.started = time.time()
        try:
            task.log_id = self.store.task_started(task.job_id, task.fn,
                                                  task.args[1] if task.fn == "sweep_cells" else None, task.started)
        except Exception:  # the log is for reading; a task runs without its row
            task.log_id = None
        job = self.store.job(task.job_id)
        if job and job["status"] == "queued":
            self.store.update(task.job_id, status="running", started=job["started"] or time.time())

    def _on_done(self, task: Task, ok: bool, value) -> None:
        now = time.time()
        if task.log_id is not None:
            try:
                self.store.task_finished(task.log_id, now, ok)
            except Exception:
                pass
        if task.started is not None:  # the drain: busy time since the previous end (Retry-After)
            with self._drain_lock:
                self._drain.append(max(0.0, now - max(self._last_finish, task.started)))
                self._last_finish = max(self._last_finish, now)
        self._ends += 1  # the queued jobs' estimates are remade (eta_s)
        w = RATE_WEIGHT
        if ok and math.isfinite(task.deadline):
            took = max(0.0, time.time() - (task.deadline - task.timeout_s))
            self._task_s = 0.9 * self._task_s + 0.1 * took
            # Every rate is per worker and per unit of work (Task.work), the exponentially
            # weighted mean over the recent tasks (RATE_WEIGHT: the last task's weight).
            if task.fn == "sweep_cells" and task.args[1]:
                model = task.args[0].get("model")
                units = self._task_seconds(task) * task.work
                if units > 0:
                    key = (model, task.args[2] if len(task.args) > 2 else self.settings.threads_per_worker)
                    old = self._rate.get(key)
                    self._rate[key] = took / units if old is None else (1 - w) * old + w * took / units
            elif task.fn == "simulation" and self._task_seconds(task) > 0:
                model, rate = task.args[0].get("model"), took / self._task_seconds(task) / task.work
                old = self._run_rate.get(model)
                self._run_rate[model] = rate if old is None else (1 - w) * old + w * rate
            elif task.fn == "fit" and task.work > 0:
                self._fit_step_s = (1 - w) * self._fit_step_s + w * took / task.work
            else:
                old = self._fn_s.get(task.fn)
                self._fn_s[task.fn] = took if old is None else (1 - w) * old + w * took
        if ok and task.fn == "sweep_cells":
            try:
                self._store_cell_runs(task, value)
            except Exception:  # the cell store saves work later; this sweep has its cells below
                pass
        job = self.store.job(task.job_id)
        if job is None or job["status"] not in ACTIVE:
            return  # cancelled or failed meanwhile: the late result is dropped (its cells are stored)
        if not ok and task.died:  # its worker process died (not a cancel, not a time limit)
            if task.attempt < 2:  # once more, on a new worker (the pool replaced the dead one)
                self.pool.submit(task.retry())
                return
            if task.fn == "sweep_cells":  # only this task's cells fail; the sweep goes on
                self._lose_cells(job, task, str(value))
                return
            self._fail(task.job_id, f"{value}, twice (the task was retried once on a new worker)")
            return
        if not ok:
            reason = str(value)
            if reason.startswith("time limit exceeded"):
                reason += (f": {self.settings.task_limit_margin:g} x its expected {self._task_cost(task):.0f} s, at "
                           f"least IJL_JOB_TIMEOUT_S = {self.settings.job_timeout_s:g} s (docs/service.md, Time limits)")
            if task.fn == "sweep_cells":
                reason += "; POST the same sweep again to resume it: its finished cells are kept"
            self._fail(task.job_id, reason)
            return
        try:
            if task.fn == "sweep_cells":
                n = self.store.add_cells(task.job_id, value["cells"], value["values"], value["flags"], value["extra"])
                if n >= job["total"]:
                    self._finish_sweep(task.job_id)
            else:
                self.store.write("results", task.job_id, "json.gz", value["result"])
                if value.get("replay") is not None:
                    self.store.write("replays", task.job_id, "npz", value["replay"])
                self.store.update(task.job_id, status="done", done=1, finished=time.time(),
                                  elapsed_s=value["elapsed_s"])
        except DiskFull as e:  # a named condition: the job fails with it, the server goes on
            self._fail(task.job_id, f"{e}: the result could not be stored; free space and run it again")
        except Exception as e:  # a result that cannot be stored fails its job, not the server
            self._fail(task.job_id, f"storing the result failed: {type(e).__name__}: {e}")

    def _lose_cells(self, job: dict, task: Task, reason: str) -> None:
        """Record a sweep task's cells as LOST (NaN, flag ``lost``) after its worker died twice."""
        cells = task.args[1]
        nan = [float("nan")] * len(cells)
        self._lost[job["id"]] = reason
        try:
            names = extra_metrics(self.spec(job))
            n = self.store.add_cells(job["id"], cells, nan, [LOST] * len(cells), {k: nan for k in names})
            if n >= job["total"]:
                self._finish_sweep(job["id"])
        except Exception as e:
            self._fail(job["id"], f"storing the lost cells failed: {e if isinstance(e, DiskFull) else type(e).__name__ + ': ' + str(e)}")

    def _fail(self, job_id: str, reason: str) -> None:
        if self.store.update(job_id, status="failed", error=reason, finished=time.time()):
            self.pool.cancel_job(job_id)

    def _finish_sweep(self, job_id: str) -> None:
        """Every cell has an outcome: the job is done, or failed when some cells were lost
        (their worker died twice); its grid is kept either way, and the same request posted
        again reuses its finished cells (:meth:`_reuse_cells`)."""
        self._eta_at.pop(job_id, None)
        job = self.store.job(job_id)
        lost = self.store.count_cells(job_id, LOST)
        if lost:
            why = self._lost.pop(job_id, "worker process died")
            self._fail(job_id, f"{lost} of {job['total']} cells lost: the worker process computing them died twice "
                               f"({why}); POST the same sweep again to compute them (its other cells are reused)")
            return
        result = self.sweep_result(job)
        buf = io.BytesIO()
        result.save(buf)
        self.store.write("sweeps", job_id, "npz", buf.getvalue())
        finished = time.time()
        self.store.update(job_id, status="done", finished=finished,
                          elapsed_s=finished - (job["started"] or job["created"]))

    # --- reading ---

    def job(self, job_id: str) -> dict | None:
        return self.store.job(job_id)

    #: Why a job was cancelled, as its ``error`` says (the page shows it beside "Resume").
    CANCELLED = "cancelled by a client (DELETE; the page cancels the map it started when it starts another)"

    def cancel(self, job_id: str, reason: str = CANCELLED) -> dict | None:
        job = self.store.job(job_id)
        if self.store.update(job_id, status="cancelled", finished=time.time(),
                             error=reason + ("; POST the same sweep again to resume it: its finished cells are kept"
                                             if job and job["kind"] == "sweep" else "")):
            self.pool.cancel_job(job_id)
        return self.store.job(job_id)

    def spec(self, job: dict) -> SweepSpec:
        spec = self._specs.get(job["id"])
        if spec is None:
            spec = self._specs[job["id"]] = SweepSpec.from_dict(json.loads(job["request"]))
        return spec

    def _decoded(self, job: dict, sub: str, ext: str, decode):
        """``decode`` of the job's result file (None when there is none). A file that cannot be
        decoded raises ResultDamaged after marking the job failed with that reason (one log
        line, no traceback), so that the same request posted again runs afresh."""
        data = self.store.read(sub, job["id"], ext)
        if data is None:
            return None
        try:
            return decode(data)
        except Exception as exc:  # noqa: BLE001  (gzip, zlib, zip, JSON, numpy: any reading error)
            damaged = ResultDamaged(self.store.path(sub, job["id"], ext), f"{type(exc).__name__}: {exc}", job["kind"])
            log.error("%s", damaged)
            self._mark_damaged(job["id"], str(damaged))
            raise damaged from None

    def _mark_damaged(self, job_id: str, reason: str) -> None:
        try:
            self.store.update(job_id, only_if_active=False, status="failed", error=reason)
        except Exception as exc:  # noqa: BLE001  (a store that cannot be written: the 503 still names the file)
            log.error("job %s: cannot mark its result damaged: %s", job_id, exc)

    def sweep_result(self, job: dict) -> SweepResult:
        """The grid so far: NaN and flag UNDEFINED where a cell is not finished."""
        if job["status"] == "done":
            result = self._decoded(job, "sweeps", "npz", lambda data: SweepResult.load(io.BytesIO(data)))
            if result is not None:
                return result
        spec = self.spec(job)
        n = spec.n_cells
        values = np.full(n, np.nan)
        flags = np.full(n, UNDEFINED, dtype=np.int64)
        extra = {k: np.full(n, np.nan) for k in extra_metrics(spec)}
        for c, v, f, e in self.store.cells(job["id"]):
            values[c] = np.nan if v is None else v
            flags[c] = f
            for k in extra:
                x = (e or {}).get(k)
                extra[k][c] = np.nan if x is None else x
        return SweepResult(spec=spec, values=values.reshape(spec.shape), flags=flags.reshape(spec.shape),
                           axes=spec.axis_values(), unit=metric_unit(spec),
                           code_version=job["code_version"], elapsed_s=job["elapsed_s"] or 0.0,
                           extra={k: v.reshape(spec.shape) for k, v in extra.items()})

    def cell_metrics(self, job: dict, cell: int) -> dict:
        """What the store holds of one cell of a sweep, read without running anything:
        ``computed`` (False while it is not finished, or when it was lost) and ``metrics``
        {name: {value, flag}}: every metric its run measured, each with its own flag, from the
        cell store where the model records every metric, else the sweep's own cell (its mapped
        metric with its flag, the other recorded values without one)."""
        spec = self.spec(job)
        row = self.store.cell(job["id"], cell)
        if row is None or row[1] == LOST:
            return {"computed": False, "metrics": {}}
        value, flag, extra = row
        key = self.cell_key(spec, cell)
        stored = self.store.cell_runs([key]).get(key) if key else None
        if stored:
            metrics = {m: {"value": v, "flag": FLAG_NAME[f]} for m, (v, f) in stored.items()}
        else:
            metrics = {spec.metric: {"value": value, "flag": FLAG_NAME[flag]},
                       **{k: {"value": v, "flag": None} for k, v in (extra or {}).items()}}
        return {"computed": True, "metrics": metrics}

    def result(self, job: dict) -> dict | None:
        return self._decoded(job, "results", "json.gz", unpack_json)

    def replay(self, job_id: str) -> dict:
        """The replay arrays of a finished run; KeyError when there is none, ResultDamaged
        when its file cannot be read."""
        try:
            self.store.path("replays", job_id, "npz")
        except ValueError:
            raise KeyError(job_id) from None
        job = self.store.job(job_id)
        arrays = self._decoded(job, "replays", "npz", npz_load) if job is not None else None
        if arrays is None:
            raise KeyError(job_id)
        return arrays

    def has_replay(self, job_id: str) -> bool:
        return self.store.path("replays", job_id, "npz").exists()

    def replay_bytes(self, job_id: str) -> bytes | None:
        try:
            return self.store.read("replays", job_id, "npz")
        except ValueError:
            return None

