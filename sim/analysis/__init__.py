"""What the models are used for: :mod:`~sim.analysis.sweeps` (regime maps: a spec in, a gridded result out),
:mod:`~sim.analysis.presets` (the thesis's maps as sweep specs, by figure) and
:mod:`~sim.analysis.calibration` (fitting the single-MTU groups to a recorded trace,
section 5.3.1) and :mod:`~sim.analysis.report` (the reproduction report's experiments and
checks, one row per claim of the thesis). Import the submodules (``from sim.analysis import
sweeps``)."""

__all__ = ["sweeps", "presets", "calibration", "report"]
