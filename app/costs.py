"""What a sweep cell costs before this server has measured it: the ETA's prior.

Wall time of one cell per unit of its simulated time (the model's time unit) [s], on one
worker task of the project's 2-vCPU development machine, by the threads the task steps on,
from docs/benchmarks.md. The ETA (app.jobs.JobManager.eta_s) starts from these and is
corrected by the rates the finished tasks measure.
"""

from __future__ import annotations

#: model -> {threads of the task: seconds per cell per simulated time unit}
PRIOR_S_PER_CELL_UNIT: dict[str, dict[int, float]] = {
    # --beetle --json: 64 walks of 10 s in 76.83 s on 1 thread, 48.26 s on 2 (batches of 32)
    "beetle": {1: 76.83 / 640, 2: 48.26 / 640},
    # --physics: the Fig. 5.9 map, 1600 cells of 1 s, 10.66 s on 2 worker processes
    "locust_joint": {1: 2 * 10.66 / 1600},
    # the Fig. 6.4B map, 4096 cells of 5 time units, 0.448 s on 2 numba threads (the JIT engine)
    "antagonistic": {1: 2 * 0.448 / (4096 * 5)},
    "single_mtu": {1: 2 * 0.448 / (4096 * 5)},
}


def prior(model: str, threads: int = 1) -> float | None:
    """The prior cost of ``model`` on a task of ``threads`` threads; None for a model not
    measured here (its first finished task gives the rate)."""
    table = PRIOR_S_PER_CELL_UNIT.get(model)
    if not table:
        return None
    usable = [t for t in table if t <= max(1, threads)]
    return table[max(usable)] if usable else table[min(table)]
