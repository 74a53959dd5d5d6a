"""Running a sweep: its cells in chunks through the model's ``run_cells`` (the one contract of
:mod:`sim.contract`), in process on threads for batched models, else spread over a pool of
worker processes. Progress is reported after each chunk."""

from __future__ import annotations

import os
import time
from typing import Callable

import numpy as np

from sim.analysis.sweeps.result import SweepResult
from sim.analysis.sweeps.spec import SweepSpec
from sim.contract import CellResults
from sim.flags import OK, UNDEFINED
from sim.worker_process import die_with_parent


def extra_metrics(spec: SweepSpec) -> tuple[str, ...]:
    """What a sweep records per cell besides its metric: the model's other metrics and
    MuJoCo's warning count where a run measures every metric at once (none otherwise); with
    replicates, the range of the mapped metric (``<metric>_min``, ``<metric>_max``)."""
    spread = (f"{spec.metric}_min", f"{spec.metric}_max") if spec.replicates > 1 else ()
    return (*spec.measured()[1:], "warnings", *spread) if spec.model_spec.records_every_metric else spread


def _replicated(spec: SweepSpec, res: CellResults, n: int) -> CellResults:
    """Per cell, the median over its replicates (flag ok if finite) and the mapped metric's range;
    the sketch of its first replicate (a drawing of one run, not of a median)."""
    r = spec.replicates
    if r == 1:
        return res
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a cell whose replicates are all undefined
        values = {k: np.nanmedian(v.reshape(n, r), axis=1) for k, v in res.values.items()}
        extra = {k: np.nanmedian(v.reshape(n, r), axis=1) for k, v in res.extra.items()}
        own = res.values[spec.metric].reshape(n, r)
        extra[f"{spec.metric}_min"], extra[f"{spec.metric}_max"] = np.nanmin(own, axis=1), np.nanmax(own, axis=1)
    flags = {k: np.where(np.isfinite(v), OK, UNDEFINED) for k, v in values.items()}
    sketches = res.sketches[::r] if res.sketches is not None else None
    return CellResults(values=values, flags=flags, extra=extra, sketches=sketches)


def run_chunk(spec_dict: dict, cells: list[int], nthread: int = 1) -> CellResults:
    """Worker: the model's results for the given flat cells."""
    spec = SweepSpec.from_dict(spec_dict)
    return _replicated(spec, spec.model_spec.run_cells(spec.cell_batch(cells, nthread)), len(cells))


def _chunks(spec: SweepSpec, todo: np.ndarray, chunk: int, workers: int, progress):
    """(cells, results) per chunk as they finish: batched models one chunk after another on
    ``workers`` threads in process, the others spread over ``workers`` processes."""
    model = spec.model_spec
    if not model.batched:
        chunk = max(1, min(chunk, -(-len(todo) // (16 * max(workers, 1)))))
    chunks = [todo[i:i + chunk].tolist() for i in range(0, len(todo), chunk)]
    done = 0
    if workers <= 1 or model.batched:
        results = ((c, run_chunk(spec.to_dict(), c, workers)) for c in chunks)
    else:
        from concurrent.futures import as_completed
        pool = process_pool(workers)
        futures = {pool.submit(run_chunk, spec.to_dict(), c): c for c in chunks}
        results = ((futures[f], f.result()) for f in as_completed(futures))
    for cells, res in results:
        done += len(cells)
        yield cells, res
        if progress:
            progress(done, len(todo))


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
    ``sweep_chunk`` cells (or ``chunk``). Batched models step each chunk on ``workers``
    threads (the engine's models on numba's own), the others spread chunks over ``workers``
    processes (default: every core)."""
    t0 = time.perf_counter()
    model = spec.model_spec
    total = spec.n_cells
    todo = np.arange(total) if cells is None else np.asarray(cells, dtype=int)
    workers = workers if workers is not None else (os.cpu_count() or 1)
    values = np.full(total, np.nan)
    flags = np.full(total, UNDEFINED, dtype=np.int64)
    extra = {k: np.full(total, np.nan) for k in extra_metrics(spec)}
    chunk = chunk or max(1, model.sweep_chunk // spec.replicates)
    for idx, res in _chunks(spec, todo, chunk, workers, progress):
        values[idx], flags[idx] = res.values[spec.metric], res.flags[spec.metric]
        for k, column in extra.items():
            column[idx] = res.values[k] if k in res.values else res.extra[k]
    return SweepResult(spec=spec, values=values.reshape(spec.shape), flags=flags.reshape(spec.shape),
                       axes=spec.axis_values(), unit=metric_unit(spec), elapsed_s=time.perf_counter() - t0,
                       extra={k: v.reshape(spec.shape) for k, v in extra.items()})


def metric_unit(spec: SweepSpec) -> str:
    """The unit of the sweep's metric in the model's time unit."""
    model = spec.model_spec
    return model.metric(spec.metric).unit_in(model.time_unit)
