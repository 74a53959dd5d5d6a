"""Running a sweep: engine cells in chunks through the batched JIT engine (numba's threads),
MuJoCo cells on a pool of worker processes, each measured by the metrics of the model's
registry entry. Progress is reported after each chunk."""

from __future__ import annotations

import os
import time
from typing import Callable

import numpy as np

from sim.analysis.sweeps.result import SweepResult
from sim.analysis.sweeps.spec import SweepSpec
from sim.joints import engine
from sim.joints.engine import OK, UNDEFINED
from sim.worker_process import die_with_parent


def evaluate_metric(spec: SweepSpec, tr: engine.Trajectories, stimulus) -> tuple[np.ndarray, np.ndarray]:
    """The spec's metric for every cell of ``tr``; returns (values, flags)."""
    v, flags = spec.model_spec.metric(spec.metric).compute(tr, stimulus, spec.metric_context())
    flags = np.where(tr.flags != OK, tr.flags, flags)
    v = np.where(np.isin(flags, (OK, engine.NOT_PERIODIC)), v, np.nan)
    flags = np.where((flags == OK) & ~np.isfinite(v), UNDEFINED, flags)
    return v, flags


def measured(spec: SweepSpec) -> tuple[str, ...]:
    """What a MuJoCo sweep records per cell: its metric, the model's other metrics (rmse only
    with a trace) and MuJoCo's warning count."""
    names = [m.name for m in spec.model_spec.metrics if m.needs != "trace" or spec.trace() is not None]
    return (spec.metric, *[n for n in names if n != spec.metric], "warnings")


def extra_metrics(spec: SweepSpec) -> tuple[str, ...]:
    """What a sweep records per cell besides its metric (MuJoCo sweeps; none for the engine's)."""
    return measured(spec)[1:] if spec.model_spec.kind == "mujoco" else ()


def _mujoco_chunk(spec_dict: dict, cells: list[int], nthread: int = 1) -> list[dict]:
    """Worker: the run metrics of MuJoCo cells (flat indices)."""
    spec = SweepSpec.from_dict(spec_dict)
    return spec.model_spec.run_cells(spec.cell_values(cells), spec, nthread)


def _run_mujoco(spec: SweepSpec, todo: np.ndarray, chunk: int, workers: int, progress) -> dict[int, dict]:
    """Cells of a MuJoCo sweep in chunks: batched models run each chunk as one batch on
    ``workers`` threads in process, the others spread chunks over ``workers`` processes."""
    got: dict[int, dict] = {}
    chunks = [todo[i:i + chunk].tolist() for i in range(0, len(todo), chunk)]
    done = 0

    def take(cells, records):
        nonlocal done
        got.update(zip(cells, records))
        done += len(cells)
        if progress:
            progress(done, len(todo))

    if workers <= 1 or spec.model_spec.batched:
        for c in chunks:
            take(c, _mujoco_chunk(spec.to_dict(), c, workers))
        return got
    from concurrent.futures import as_completed
    pool = process_pool(workers)
    futures = {pool.submit(_mujoco_chunk, spec.to_dict(), c): c for c in chunks}
    for fut in as_completed(futures):
        take(futures[fut], fut.result())
    return got


_POOLS: dict = {}


def process_pool(workers: int):
    """A process pool of ``workers`` spawned interpreters, kept for later sweeps so that each
    sweep does not pay the workers' start-up (imports, JIT cache loading) again."""
    import atexit
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    pool = _POOLS.get(workers)
    if pool is None or getattr(pool, "_broken", False):
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                                   initializer=die_with_parent)
        _POOLS[workers] = pool
        if len(_POOLS) == 1:
            atexit.register(lambda: [p.shutdown(wait=False, cancel_futures=True) for p in _POOLS.values()])
    return pool


def run_sweep(spec: SweepSpec, *, progress: Callable[[int, int], None] | None = None,
              cells: np.ndarray | None = None, workers: int | None = None,
              chunk: int | None = None) -> SweepResult:
    """Compute every cell of ``spec`` (or only ``cells``, flat indices; the others stay NaN
    with flag UNDEFINED). ``progress(done, total)`` is called after each chunk of the model's
    ``sweep_chunk`` cells (or ``chunk``). Engine models use numba's threads; the beetle runs
    each chunk as one batch on ``workers`` threads, the locust joint its chunks on ``workers``
    processes (default: every core)."""
    t0 = time.perf_counter()
    model = spec.model_spec
    chunk = chunk or model.sweep_chunk
    total = spec.n_cells
    todo = np.arange(total) if cells is None else np.asarray(cells, dtype=int)
    values = np.full(total, np.nan)
    flags = np.full(total, UNDEFINED, dtype=np.int64)
    extra = {}
    if model.kind == "mujoco":
        workers = workers if workers is not None else (os.cpu_count() or 1)
        per = chunk if model.batched else max(1, min(chunk, -(-len(todo) // (16 * max(workers, 1)))))
        got = _run_mujoco(spec, todo, per, workers, progress)
        columns = {m: np.full(total, np.nan) for m in measured(spec)}
        for cell, record in got.items():
            for k in columns:
                columns[k][cell] = record.get(k, np.nan)
        values = columns.pop(spec.metric)
        flags[todo] = np.where(np.isfinite(values[todo]), OK, UNDEFINED)
        extra = {k: v.reshape(spec.shape) for k, v in columns.items()}
    else:
        done = 0
        for i in range(0, len(todo), chunk):
            idx = todo[i:i + chunk]
            params, stimulus = spec.cell_inputs(idx)
            tr = engine.simulate_batch(spec.model, params, stimulus, spec.duration, dt_out=spec.dt_out,
                                       scheme=spec.scheme, h_max=spec.h_max)
            values[idx], flags[idx] = evaluate_metric(spec, tr, stimulus)
            done += len(idx)
            if progress:
                progress(done, len(todo))
    return SweepResult(spec=spec, values=values.reshape(spec.shape), flags=flags.reshape(spec.shape),
                       axes=spec.axis_values(), unit=metric_unit(spec),
                       elapsed_s=time.perf_counter() - t0, extra=extra)


def metric_unit(spec: SweepSpec) -> str:
    """The unit of the sweep's metric in the model's time unit."""
    model = spec.model_spec
    return model.metric(spec.metric).unit_in(model.time_unit)
