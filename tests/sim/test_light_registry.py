"""A light registry (issue 30 item 5): listing models, presets and parameters imports neither
numba nor MuJoCo; a model's engine loads when it first runs (sim.lazy). Each check runs in a
fresh interpreter, the only place where what an import loads can be seen."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from sim.analysis.sweeps import SweepSpec

ROOT = Path(__file__).resolve().parents[2]
ENGINES = ("numba", "mujoco")


def loaded_after(code: str) -> dict[str, bool]:
    """Which engines are imported once ``code`` has run in a fresh interpreter."""
    probe = f"{code}\nimport json, sys\nprint(json.dumps({{m: m in sys.modules for m in {ENGINES!r}}}))"
    out = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, capture_output=True, text=True, timeout=120,
                         env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_the_registry_the_presets_and_the_parameters_load_no_engine():
    code = ("import sim.models\nfrom sim.analysis import presets\nfrom sim.requests import params_schema\n"
            "from sim.tools import cli\n"
            "for spec in sim.models.MODELS.values():\n"
            "    params_schema(spec.name); [i.doc for i in spec.params.values()]; spec.option_infos\n"
            "[p.title for p in presets.PRESETS.values()]")
    assert loaded_after(code) == {"numba": False, "mujoco": False}


@pytest.mark.slow  # a fresh interpreter loads both engines (3-4 s on the loaded 2-core machine)
def test_each_engine_loads_when_its_model_first_runs_and_runs_as_numbas_own():
    """The joint's first run loads numba and not MuJoCo, the locust joint's then MuJoCo; after
    them every placeholder is numba's dispatcher and the parallel engine loop is numba's prange
    (a placeholder left there would make numba refuse to compile it)."""
    code = ("import sim.models, sys\nfrom sim.requests import run\n"
            "assert run('antagonistic', duration=0.01).flag == 0\n"
            "assert 'numba' in sys.modules and 'mujoco' not in sys.modules\n"
            "assert run('locust_joint', duration=0.01).flag == 0\n"
            "import numba\nfrom sim.joints import engine, mtu\nfrom sim import lazy\n"
            "assert engine.prange is numba.prange and lazy.prange is numba.prange\n"
            "assert isinstance(engine._integrate, numba.core.registry.CPUDispatcher)\n"
            "assert isinstance(mtu.active_force_hat, numba.core.registry.CPUDispatcher)")
    assert loaded_after(code) == {"numba": True, "mujoco": True}


def test_every_preset_names_itself_in_its_spec_as_a_checked_spec_would():
    """The registry labels its specs without checking them twice (presets._named): each label is
    the preset's name and passes the spec's own check."""
    from sim.analysis import presets
    for name, spec in presets.PRESETS.items():
        assert spec.preset == name
        assert SweepSpec.from_dict(spec.to_dict()) == spec
