"""Insect joint neuromechanics: the model hierarchy of the thesis, as pure numerical code.

Levels: :mod:`sim.mtu` (muscle-tendon unit), :mod:`sim.activation` (spikes to activation),
:mod:`sim.single_mtu` and :mod:`sim.antagonistic` (joint models), :mod:`sim.groups`
(Table 4.1 converters), :mod:`sim.engine` (batched JIT integration), :mod:`sim.metrics`,
:mod:`sim.sweeps` and :mod:`sim.presets`. Nothing here imports FastAPI, viser or plotly.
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
