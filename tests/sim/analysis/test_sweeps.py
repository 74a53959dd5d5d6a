"""Parameter sweeps and the chapter 6 presets."""

import dataclasses
import json
import math

import numpy as np
import pytest

from sim import flags as flag_codes
from sim.joints import measures as metrics

from sim.joints import engine
from sim.params import ParameterError
from sim.analysis.presets import PRESETS
from sim.joints.stimuli import NoStimulus, Sine
from sim.analysis.sweeps import Axis, SweepSpec, run_sweep
from sim.requests import RunRequest

# L_min/L_0 = 0.5: every cell of the tiny sweep stays inside [0, 180] deg (at the antagonistic
# default 0.05 the strongest, fastest cells overshoot full extension and are cut off).
REF = {"gamma": 1.0, "J_hat": 0.1, "mu_c": 1.0, "mu_m": 1.0, "lmin_ratio": 0.5}


def tiny_spec(**kw):
    return SweepSpec(model="antagonistic", metric="theta_p2p", fixed=REF,
                     axes=(Axis(name="eta_a", start=1.0, stop=1000.0, count=4),
                           Axis(name="f_hat", start=0.5, stop=2.0, count=3)),
                     stimulus={"kind": "sine", "amplitude": 1.0}, duration=4.0, dt_out=2e-3, **kw)


def reduced(name, n=3, duration=None):
    spec = PRESETS[name].with_count(n)
    return dataclasses.replace(spec, duration=duration or spec.duration)


def test_tiny_sweep_shape_and_cell_value():
    """A 4 x 3 sweep returns a 4 x 3 grid whose cells equal a direct simulate_batch + theta_p2p."""
    spec = tiny_spec()
    calls = []
    res = run_sweep(spec, chunk=5, progress=lambda done, total: calls.append((done, total)))
    assert res.values.shape == res.flags.shape == (4, 3)
    assert calls[-1] == (12, 12) and len(calls) == 3
    np.testing.assert_allclose(res.axes["eta_a"], [1.0, 10.0, 100.0, 1000.0])
    i, j = 2, 1
    eta_a, f_hat = res.axes["eta_a"][i], res.axes["f_hat"][j]
    tr = engine.simulate_batch("antagonistic", {**REF, "eta_a": eta_a}, Sine(f_hat=f_hat), spec.duration,
                               dt_out=spec.dt_out)
    p2p, _, _, flags = metrics.theta_p2p(tr.t, tr.theta, 1.0 / f_hat)
    assert res.flags[i, j] == flags[0]
    assert res.values[i, j] == pytest.approx(p2p[0], rel=1e-12)
    assert np.all(np.isfinite(res.values))


def test_sweep_result_serialises():
    """A result round-trips through JSON and its spec through to_dict/from_dict."""
    res = run_sweep(tiny_spec(), cells=np.array([0, 5]))
    assert np.isfinite(res.values.flat[5]) and np.isnan(res.values.flat[1])
    assert res.flags.flat[1] == flag_codes.UNDEFINED
    d = json.loads(json.dumps(res.to_json()))
    assert d["values"][0][1] is None
    assert SweepSpec.from_dict(d["spec"]) == res.spec


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_every_preset_validates(name):
    """Every chapter 6 preset is a valid spec (rebuilding it from its dict re-validates it)."""
    spec = PRESETS[name]
    assert SweepSpec.from_dict(spec.to_dict()) == spec
    assert spec.n_cells == int(np.prod([a.count for a in spec.axes]))


@pytest.mark.parametrize("name,duration", [("fig6_4B", 4.0), ("fig6_2_gamma1", 20.0)])
def test_reduced_presets_run(name, duration):
    """3 x 3 copies of Fig. 6.4B and Fig. 6.2D run and give finite values in most cells."""
    res = run_sweep(reduced(name, 3, duration))
    assert res.values.shape == (3, 3)
    assert np.count_nonzero(np.isfinite(res.values)) >= 6
    assert np.all(np.isfinite(res.values) == np.isin(res.flags, (flag_codes.OK, flag_codes.NOT_PERIODIC)))


@pytest.mark.parametrize("gamma", ["0.1", "1", "100"])
def test_passive_flexion_and_extension_relax_alike(gamma):
    """Sec. 6.2.1: passive flexion from 140 deg and extension from 40 deg give one tau_relax map, for every gamma."""
    flex = run_sweep(reduced(f"fig6_2_gamma{gamma}", 3, 20.0))
    ext = run_sweep(reduced(f"fig6_3_gamma{gamma}", 3, 20.0))
    assert np.count_nonzero(np.isfinite(flex.values)) >= 6, flex.flags
    np.testing.assert_allclose(flex.values, ext.values, rtol=1e-6)


def test_passive_equilibrium_is_where_passive_run_settles():
    """The 'equilibrium' reference is where a passive run settles: eta_j (theta - theta_rest) = -gamma sin theta."""
    p = {"gamma": [0.0, 0.1, 1.0, 3.0], "eta_j": [1.0, 1.0, 2.0, 5.0], "J_hat": 0.1, "theta0_deg": 140.0}
    tr = engine.simulate_batch("antagonistic", p, NoStimulus(), 40.0, dt_out=1e-2)
    eq = engine.passive_equilibrium("antagonistic", tr.params)
    np.testing.assert_allclose(tr.theta[:, -1], eq, atol=1e-7)
    residual = -tr.params["eta_j"] * (eq - math.pi / 2) - tr.params["gamma"] * np.sin(eq)
    np.testing.assert_allclose(residual, 0.0, atol=1e-9)


def test_passive_equilibrium_without_joint_spring_is_gravity_zero():
    """With eta_j = 0 only gravity acts, so the passive equilibrium is theta_g, where a long passive run settles."""
    p = {"gamma": 1.0, "eta_j": 0.0, "J_hat": 0.1, "theta0_deg": 140.0, "gravity_zero_deg": [0.0, 30.0]}
    tr = engine.simulate_batch("antagonistic", p, NoStimulus(), 60.0, dt_out=1e-2)
    np.testing.assert_allclose(tr.theta_deg[:, -1], [0.0, 30.0], atol=1e-6)
    eq = engine.passive_equilibrium("antagonistic", tr.params)
    np.testing.assert_allclose(np.degrees(eq), [0.0, 30.0], atol=1e-6)


def test_single_mtu_passive_equilibrium():
    """Single MTU (theta_rest = 90, theta_g = 0): eta_p cos(theta) sin(theta) = gamma sin(theta) where it settles."""
    p = {"gamma": [0.4, 1.0], "eta_p": [3.0, 2.0], "J_hat": 1e-2, "theta0_deg": 90.0}
    tr = engine.simulate_batch("single_mtu", p, NoStimulus(), 30.0, dt_out=1e-2)
    eq = engine.passive_equilibrium("single_mtu", tr.params)
    np.testing.assert_allclose(tr.theta[:, -1], eq, atol=1e-6)
    np.testing.assert_allclose(eq, np.arccos(np.array([0.4, 1.0]) / [3.0, 2.0]), atol=1e-9)


def test_invalid_specs_raise_named_error():
    """Unknown metrics, axes that are no parameter, bad axis ranges and p2p without a sine are refused."""
    cases = [
        (dict(metric="wobble"), "metric"),
        (dict(axes=(Axis(name="colour", start=1, stop=2, count=2),)), "axes.colour"),
        (dict(metric="theta_p2p", stimulus={"kind": "none"}), "metric"),
        (dict(model="hexapod"), "model"),
        (dict(fixed={**REF, "eta_a": -1.0}), "fixed.eta_a"),
        (dict(fixed={**REF, "length_convention": "sideways"}), "fixed.length_convention"),
        (dict(stimulus={"kind": "sine", "f_hat": 0.0}, metric="theta_p2p"), "stimulus.f_hat"),
        (dict(metric_options={"cycles": 2.5}), "metric_options.cycles"),
        (dict(axes=(Axis(name="length_convention", start=1, stop=2, count=2),)), "axes.length_convention"),
        (dict(axes=(Axis(name="eta_j", start=-1, stop=2, count=2, scale="linear"),)), "axes.eta_j"),
        (dict(model="antagonistic_dimensional"), "model"),
    ]
    base = dict(model="antagonistic", metric="tau_relax", fixed=REF,
                axes=(Axis(name="eta_j", start=0.1, stop=10, count=2),), stimulus={"kind": "none"})
    for change, field in cases:
        with pytest.raises(ParameterError) as e:
            SweepSpec(**{**base, **change})
        assert e.value.field == field
    with pytest.raises(ParameterError):
        Axis(name="eta_j", start=0.0, stop=1.0, count=3, scale="log")
    with pytest.raises(ParameterError):
        Axis(name="eta_j", start=1.0, stop=2.0, count=0)


def test_result_round_trips_through_npz_and_json(tmp_path):
    """A saved sweep reloads with the same values, flags, axes, spec and code version."""
    import numpy as np
    from sim.analysis.sweeps import Axis, SweepResult, SweepSpec, run_sweep

    spec = SweepSpec(model="antagonistic", metric="tau_relax", fixed={"gamma": 0.0, "theta0_deg": 140.0},
                     axes=(Axis(name="eta_j", start=0.5, stop=5.0, count=3),
                           Axis(name="J_hat", start=0.05, stop=0.2, count=2, scale="linear")),
                     duration=20.0, dt_out=5e-3)
    r = run_sweep(spec)
    assert "+" in r.code_version or r.code_version.count(".") == 2
    for name in ("r.npz", "r.json"):
        r.save(str(tmp_path / name))
        back = SweepResult.load(str(tmp_path / name))
        np.testing.assert_allclose(back.values, r.values)
        np.testing.assert_array_equal(back.flags, r.flags)
        np.testing.assert_allclose(back.axes["J_hat"], r.axes["J_hat"])
        assert back.spec == r.spec and back.code_version == r.code_version


def test_physics_joint_sweep_in_parallel_equals_serial_and_has_iso_line():
    """A small (kappa_pass, beta_pass) map of the MuJoCo joint gives the same values on two
    processes as on one, carries the other metrics, and its equal-peak line passes between
    cells on either side of the target."""
    import dataclasses

    import numpy as np
    from sim.analysis import presets
    from sim.analysis.sweeps import Axis, run_sweep

    spec = dataclasses.replace(presets.get("fig5_5"), duration=0.4,
                               axes=(Axis(name="kappa_pass", start=1e-2, stop=1e2, count=3),
                                     Axis(name="beta_pass", start=1e-1, stop=1e2, count=4)))
    par = run_sweep(spec, workers=2)
    ser = run_sweep(spec, workers=1)
    np.testing.assert_allclose(par.values, ser.values)
    assert set(par.extra) == {"peak_velocity", "tau_relax", "theta_final", "warnings"}
    assert np.all(par.extra["warnings"] == 0)  # MuJoCo warned about no cell
    assert np.all(np.isfinite(par.values))
    # strong damping suppresses the extension (sec. 5.3.2)
    assert np.all(par.values[:, -1] < par.values[:, 0])
    level = float(np.median(par.values))
    pts = par.iso_line(level)
    assert pts and all(1e-2 <= x <= 1e2 and 1e-1 <= y <= 1e2 for x, y in pts)


def test_physics_sweep_validates_its_spec():
    """Unknown axes, engine-only metrics and non-protocol stimuli are refused."""
    import dataclasses

    import pytest
    from sim.analysis import presets
    from sim.params import ParameterError
    from sim.analysis.sweeps import Axis

    base = presets.get("fig5_5")
    with pytest.raises(ParameterError, match="axes.eta_j"):
        dataclasses.replace(base, axes=(Axis(name="eta_j", start=1, stop=2, count=2),))
    with pytest.raises(ParameterError, match="metric"):
        dataclasses.replace(base, metric="theta_p2p")
    with pytest.raises(ParameterError, match="stimulus"):
        dataclasses.replace(base, stimulus={"kind": "sine"})
    with pytest.raises(ParameterError, match="trace"):
        dataclasses.replace(base, metric="rmse")


def test_cell_request_reruns_the_cell():
    """cell_request gives the exact run behind a map cell: re-running it reproduces the value."""
    import dataclasses

    from sim.joints import measures as metrics

    from sim.analysis import presets
    from sim.analysis.sweeps import run_sweep

    spec = presets.get("fig6_4C")
    spec = dataclasses.replace(spec.with_count(3), duration=10.0)
    r = run_sweep(spec)
    req = spec.cell_request((2, 1))
    assert req["stimulus"]["f_hat"] == r.axes["f_hat"][1] and req["params"]["eta_a"] == r.axes["eta_a"][2]
    run = RunRequest.parse(req).run()
    p2p = metrics.theta_p2p(run.t, run.theta, 1.0 / req["stimulus"]["f_hat"])[0][0]
    assert abs(p2p - r.values[2, 1]) < 1e-9


@pytest.mark.slow
def test_workers_die_with_their_parent(tmp_path):
    """A sweep process killed with SIGKILL leaves no worker computing on."""
    import os
    import signal
    import subprocess
    import sys
    import textwrap

    from app.polling import wait_for

    # The sweep process prints its two workers' pids once each has run a task (so each is past
    # its initializer, die_with_parent), then a line per finished chunk of the sweep.
    code = textwrap.dedent("""
        import dataclasses, os
        from sim.analysis import presets, sweeps
        spec = dataclasses.replace(presets.get('fig5_9'), duration=5.0)
        pool = sweeps.process_pool(2)
        pids = set()
        while len(pids) < 2:
            pids.update(f.result() for f in [pool.submit(os.getpid) for _ in range(8)])
        print(*sorted(pids), flush=True)
        sweeps.run_sweep(spec, workers=2, progress=lambda done, total: print(done, total, flush=True))
    """)
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        children = p.stdout.readline().split()  # blocks until both workers answered (or the process ended)
        assert len(children) == 2, "the sweep should have two worker processes"
        assert set(children) <= set(subprocess.run(["pgrep", "-P", str(p.pid)], capture_output=True,
                                                   text=True).stdout.split())
        assert p.stdout.readline(), "the sweep should have finished a first chunk"  # its workers are busy
    finally:
        os.kill(p.pid, signal.SIGKILL)
        p.wait()
        p.stdout.close()

    def alive() -> list[str]:
        return [c for c in children if os.path.exists(f"/proc/{c}") and
                open(f"/proc/{c}/stat").read().split()[2] != "Z"]

    wait_for(alive, 10, 0.2, "the orphan workers to stop", until=lambda running: not running)
