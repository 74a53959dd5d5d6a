"""Insect joint neuromechanics: the model hierarchy of the thesis, as pure numerical code.

Sub-packages, by level of the thesis's hierarchy (each lists its public API in ``__all__``):

* :mod:`sim.joints` - levels 1 and 2: the muscle-tendon unit, the activation model, stimuli,
  the single-MTU and antagonistic joints (dimensional and nondimensional, Table 4.1 groups),
  the dimensional reference integrator and the batched JIT engine;
* :mod:`sim.bodies` - levels 3 and 4 in MuJoCo: the locust femur-tibia joint, the dung beetle
  body, terrain, controllers, the fixed-body optimiser and replays;
* :mod:`sim.analysis` - metrics, the metric registry, sweeps, the thesis's maps as presets,
  calibration against recorded traces;
* :mod:`sim.tools` - the command line (``python -m sim``), the reproduction report, benchmarks.

At the top: :mod:`sim.params` (one declaration per parameter), :mod:`sim.models` (the model
registry), :mod:`sim.requests` (a run as data, checked by the schema generated from the
declarations) and :mod:`sim.results` (:class:`RunResult`). Nothing here imports FastAPI,
viser or plotly.

In a notebook::

    import sim
    r = sim.run("antagonistic", {"eta_a": 100, "eta_j": 1}, {"kind": "sine", "f_hat": 1})
    r.t, r.theta_deg                                   # tau, deg
    m = sim.run_sweep(sim.preset("fig6_4B").with_count(16))
    m.values, m.axes                                   # deg, {"eta_a": ..., "eta_j": ...}
    sim.MODELS["beetle"].params["f_hz"]                # symbol, unit, default, range, doc
"""

__version__ = "0.1.0"

#: Public names, imported on first use so that ``import sim.params`` stays light.
_LAZY = {
    "MODELS": ("sim.models", "MODELS"), "run": ("sim.requests", "run"), "RunResult": ("sim.results", "RunResult"),
    "RunRequest": ("sim.requests", "RunRequest"), "ParameterError": ("sim.params", "ParameterError"),
    "SweepSpec": ("sim.analysis.sweeps", "SweepSpec"), "Axis": ("sim.analysis.sweeps", "Axis"),
    "SweepResult": ("sim.analysis.sweeps", "SweepResult"), "run_sweep": ("sim.analysis.sweeps", "run_sweep"),
    "PRESETS": ("sim.analysis.presets", "PRESETS"), "preset": ("sim.analysis.presets", "get"),
    "simulate_batch": ("sim.joints.engine", "simulate_batch"),
    "NoStimulus": ("sim.joints.stimuli", "NoStimulus"), "Pulses": ("sim.joints.stimuli", "Pulses"),
    "Sine": ("sim.joints.stimuli", "Sine"), "Spikes": ("sim.joints.stimuli", "Spikes"),
    "Sampled": ("sim.joints.stimuli", "Sampled"),
}
__all__ = ["__version__", "code_version", *_LAZY]


def __getattr__(name: str):
    if name not in _LAZY:
        raise AttributeError(f"module 'sim' has no attribute {name!r}")
    import importlib
    module, attr = _LAZY[name]
    value = getattr(importlib.import_module(module), attr)
    globals()[name] = value
    return value


def code_version() -> str:
    """Package version, plus the git commit when running from a checkout (for provenance)."""
    import subprocess
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    try:
        out = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"],
                             capture_output=True, text=True, timeout=5)
        commit = out.stdout.strip() if out.returncode == 0 else ""
    except (OSError, subprocess.SubprocessError):
        commit = ""
    return f"{__version__}+{commit}" if commit else __version__
