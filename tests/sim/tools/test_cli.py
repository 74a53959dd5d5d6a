"""The command line, run as a user would: a real subprocess, its exit code and output."""

import json
import subprocess
import sys

import numpy as np
import pytest


def sim(*args, check=True):
    p = subprocess.run([sys.executable, "-m", "sim", *args], capture_output=True, text=True, timeout=300)
    if check:
        assert p.returncode == 0, p.stderr
    return p


def test_simulate_json_has_trajectory_and_every_parameter():
    """JSON output carries t, theta_deg and each parameter used, and starts at theta0."""
    p = sim("simulate", "antagonistic", "--stimulus", "sine", "--set", "eta_a=100", "--set", "eta_j=1",
            "--set", "theta0_deg=100", "--duration", "0.5", "--format", "json")
    out = json.loads(p.stdout)
    assert len(out["t"]) == len(out["theta_deg"]) == 501
    assert out["theta_deg"][0] == pytest.approx(100.0)
    assert out["params"]["eta_a"] == 100 and out["params"]["eta_j"] == 1
    assert {"gamma", "J_hat", "mu_c", "mu_m", "lmin_ratio"} <= set(out["params"])
    assert out["request"]["stimulus"]["kind"] == "sine"


def test_simulate_csv_dimensional_model():
    """A dimensional model prints a CSV trajectory with a header."""
    p = sim("simulate", "single_mtu_dimensional", "--stimulus", "pulse", "--set", "kappa_p=20",
            "--set", "beta_p=5", "--duration", "0.05", "--format", "csv")
    lines = [l for l in p.stdout.splitlines() if not l.startswith("#")]
    assert lines[0] == "t [s],theta [deg],omega [rad/s],a_fl [1],a_ext [1]"
    rows = np.array([[float(x) for x in l.split(",")] for l in lines[1:]])
    assert rows.shape == (51, 5) and np.all(np.isfinite(rows))
    assert rows[:, 4].max() == 1.0  # the 3 ms pulse is on the extensor


@pytest.mark.parametrize("args,field", [
    (["--set", "eta_j=-1"], "eta_j"),
    (["--set", "bogus=1"], "bogus"),
    (["--set", "gamma=nan"], "gamma"),
    (["--set", "eta_a"], "eta_a"),
])
def test_bad_parameter_exits_nonzero_with_one_line_naming_it(args, field):
    """Unknown names and out-of-range values exit 2 with one line naming the parameter."""
    p = sim("simulate", "antagonistic", *args, check=False)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0]


def test_help_lists_parameters_with_units_and_defaults():
    """--help lists every parameter of every model with its unit and default."""
    p = sim("simulate", "--help")
    for name in ("eta_a", "eta_p", "eta_j", "mu_j", "mu_c", "mu_m", "gamma", "J_hat", "f_hat",
                 "theta0_deg", "kappa_max_fl", "beta_j"):
        assert name in p.stdout
    assert "default 66" in p.stdout  # eta_a of Table 5.1


@pytest.mark.slow
def test_presets_and_sweep_to_file(tmp_path):
    """presets lists the chapter 6 maps; sweep writes an npz with axes, values and flags."""
    p = sim("presets")
    assert "fig6_4B" in p.stdout and "fig6_2_gamma1" in p.stdout and "fig6_6B_gamma100" in p.stdout
    out = tmp_path / "m.npz"
    p = sim("sweep", "fig6_4B", "--count", "4", "--out", str(out))
    assert "4/4" in p.stderr or "16/16" in p.stderr  # the progress bar
    d = np.load(out)
    assert d["values"].shape == (4, 4) and d["flags"].shape == (4, 4)
    assert np.all(np.isfinite(d["values"]))
    assert json.loads(str(d["spec"]))["metric"] == "theta_p2p"


@pytest.mark.slow  # over 3 s on two cores (--durations)
def test_sweep_from_spec_file(tmp_path):
    """A user-defined one-axis spec in a JSON file runs."""
    spec = {"model": "antagonistic", "metric": "tau_relax", "fixed": {"gamma": 0.0, "theta0_deg": 140},
            "axes": [{"name": "eta_j", "start": 0.5, "stop": 5, "count": 3, "scale": "log"}],
            "duration": 20.0, "dt_out": 0.005}
    f = tmp_path / "spec.json"
    f.write_text(json.dumps(spec))
    out = json.loads(sim("sweep", str(f), "--quiet").stdout)
    tau = np.array(out["values"], dtype=float)
    assert np.all(np.diff(tau) < 0)  # stiffer joints relax faster


def test_locust_joint_simulate_with_replay(tmp_path):
    """The physics joint runs from the CLI with a protocol, a drive and a replay file."""
    rep = tmp_path / "r.npz"
    p = sim("simulate", "locust_joint", "--stimulus", "spikes_5_at_20hz", "--set", "drive=pulse",
            "--set", "kappa_pass=0.01", "--duration", "0.5", "--replay", str(rep), "--set", "replay_fps=20")
    out = json.loads(p.stdout)
    assert out["mujoco_warnings"] == 0 and out["time_unit"] == "s"
    assert max(out["theta_deg"]) > 100 and out["params"]["kappa_pass"] == 0.01
    assert np.load(rep)["t"].size == 11


@pytest.mark.slow
def test_fit_and_rmse_map_from_a_trace_file(tmp_path):
    """`fit` recovers the parameters of a noise-free model trace; `sweep --trace` maps the RMSE."""
    from sim.analysis import calibration
    from sim.joints.stimuli import Pulses
    truth = {"eta_a": 50.0, "eta_p": 4.0, "mu_j": 3.0, "gamma": 0.3, "J_hat": 2e-3}
    t = np.arange(0, 0.5, 2e-3)
    th = calibration.simulate_at(t, truth, Pulses(width=0.03))[0]
    f = tmp_path / "trace.csv"
    np.savetxt(f, np.c_[t, th], delimiter=",", header="time_s,angle_deg", comments="")
    fit = json.loads(sim("fit", str(f), "--width", "0.03", "--maxiter", "300", "--seed", "2").stdout)
    for k, v in truth.items():
        assert fit["params"][k] == pytest.approx(v, rel=0.02), k
    out = json.loads(sim("sweep", "fig6_4B", "--count", "2", "--quiet", "--trace", str(f)).stdout)
    assert out["spec"]["metric"] == "rmse" and out["unit"] == "deg"
    assert all(v is not None and v > 0 for row in out["values"] for v in row)


def test_bad_trace_file_exits_2(tmp_path):
    f = tmp_path / "bad.csv"
    f.write_text("0,90\n0,91\n")
    p = sim("fit", str(f), check=False)
    assert p.returncode == 2 and "increasing" in p.stderr


@pytest.mark.slow
def test_beetle_cli_json_and_replay(tmp_path):
    """`simulate beetle` prints t, the metrics and per-leg stance arrays, and writes a replay."""
    rep = tmp_path / "b.npz"
    p = sim("simulate", "beetle", "--set", "f_hz=1.2", "--set", "S_mass=1", "--set", "terrain=flat",
            "--set", "mode=free", "--duration", "2", "--format", "json", "--replay", str(rep))
    out = json.loads(p.stdout)
    for k in ("total_mass_g", "forward_distance_cm", "mean_speed_cm_s", "cfe_rmse_deg", "p2p_ratio"):
        assert k in out["metrics"]
    assert set(out["stance"]) == {"L1", "L2", "L3", "R1", "R2", "R3"}
    assert all(len(v) == len(out["t"]) for v in out["stance"].values())
    assert out["metrics"]["total_mass_g"] == pytest.approx(0.0906)
    r = np.load(rep)
    assert r["pos"].shape[1] == 20 and r["quat"].shape[2] == 4 and r["t"].size == 61
