"""What a sweep cell costs before this server has measured it: the ETA's prior, kept with each
model (:attr:`sim.contract.ModelSpec.cell_cost_s`, from docs/benchmarks.md). The ETA
(app.jobs.JobManager.eta_s) starts from it and is corrected by the rates the finished tasks
measure.
"""

from __future__ import annotations

from sim import models
from sim.params import ParameterError


def prior(model: str, threads: int = 1) -> float | None:
    """Wall time of one cell of ``model`` per unit of its simulated time [s] on a task of
    ``threads`` threads: the most threads measured up to that; None for a model not measured
    (its first finished task gives the rate)."""
    try:
        table = models.get(model).cell_cost_s
    except ParameterError:
        return None
    if not table:
        return None
    usable = [t for t in table if t <= max(1, threads)]
    return table[max(usable)] if usable else table[min(table)]
