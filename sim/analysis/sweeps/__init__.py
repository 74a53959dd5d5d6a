"""Parameter sweeps: a spec (data) in, a gridded result (an array with its axes) out.

:mod:`~sim.analysis.sweeps.spec` (:class:`Axis`, :class:`SweepSpec`: what to sweep, checked
against the model's declarations), :mod:`~sim.analysis.sweeps.runner` (:func:`run_sweep`:
each model's ``run_cells`` in chunks, in process or on a process pool),
:mod:`~sim.analysis.sweeps.result` (:class:`SweepResult` and its files: JSON, NPZ) and
:mod:`~sim.analysis.sweeps.iso` (iso-lines of a map). What a sweep can map is each model's
metrics (:class:`sim.contract.Metric`). Nothing here knows about HTTP or plotting.
"""

from sim.analysis.sweeps.iso import iso_line
from sim.analysis.sweeps.result import SweepResult
from sim.analysis.sweeps.runner import process_pool, run_sweep
from sim.analysis.sweeps.spec import Axis, SweepSpec

__all__ = ["Axis", "SweepSpec", "SweepResult", "run_sweep", "process_pool", "iso_line"]
