"""``import sim``: the notebook API of the package docstring, and each sub-package's ``__all__``."""

import importlib

import numpy as np
import pytest

import sim


def test_notebook_example_runs():
    r = sim.run("antagonistic", {"eta_a": 100, "eta_j": 1}, {"kind": "sine", "f_hat": 1})
    assert isinstance(r, sim.RunResult) and r.time_unit == "tau"
    assert r.t[-1] == pytest.approx(sim.MODELS["antagonistic"].default_duration)
    assert np.array_equal(r.theta_deg, np.degrees(r.theta))
    m = sim.run_sweep(sim.preset("fig6_4B").with_count(4))
    assert m.values.shape == (4, 4) and set(m.axes) == {"eta_a", "eta_j"}
    assert sim.MODELS["beetle"].params["f_hz"].unit == "Hz"


@pytest.mark.parametrize("package", ["sim", "sim.joints", "sim.bodies", "sim.analysis", "sim.tools",
                                     "sim.analysis.sweeps"])
def test_every_public_name_exists(package):
    mod = importlib.import_module(package)
    assert mod.__doc__ and len(mod.__doc__) > 100
    for name in mod.__all__:
        assert getattr(mod, name, None) is not None or importlib.import_module(f"{package}.{name}")
