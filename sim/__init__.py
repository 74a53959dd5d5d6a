"""Insect joint neuromechanics: the model hierarchy of the thesis, as pure numerical code.

Levels: :mod:`sim.joints.mtu` (muscle-tendon unit), :mod:`sim.joints.activation` (spikes to activation),
:mod:`sim.joints.single_mtu` and :mod:`sim.joints.antagonistic` (joint models), :mod:`sim.joints.groups`
(Table 4.1 converters), :mod:`sim.joints.engine` (batched JIT integration), :mod:`sim.analysis.metrics`,
:mod:`sim.analysis.sweeps` and :mod:`sim.analysis.presets`. Nothing here imports FastAPI, viser or plotly.
"""

__version__ = "0.1.0"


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
