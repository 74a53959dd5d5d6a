"""The reproduction report and the benchmark run end to end on small grids."""

import json
import re

import pytest

from sim.analysis import report as analysis
from sim.analysis.report import fig7_8
from sim.tools import bench, reproduce


# The report takes about 45 s on two cores: every test that reads it is slow.
@pytest.fixture(scope="module")
def results():
    return analysis.compute(small=True)


@pytest.fixture(scope="module")
def report(results):
    return reproduce.render(results)


@pytest.mark.slow  # over 3 s on two cores (--durations)
def test_every_check_is_a_complete_row_with_a_named_verdict(results):
    """The JSON holds every check with its claim, section, the thesis's words, both values, the
    criterion and a verdict from the named set; whether the thesis is reproduced is the data's
    business, not this test's (many rows honestly are not)."""
    data = json.loads(json.dumps(reproduce.to_json(results)))
    assert data["verdicts"] == list(analysis.VERDICTS) == ["reproduced", "partly reproduced", "not reproduced", "n/a"]
    assert len(data["checks"]) == len(results.checks()) > 40
    for c in data["checks"]:
        for key in ("claim", "section", "quote", "thesis", "ours", "criterion", "verdict"):
            assert isinstance(c[key], str) and c[key].strip(), (key, c)
        assert c["verdict"] in data["verdicts"], c
    judged = [c for c in data["checks"] if c["verdict"] != "n/a"]
    assert len(judged) >= 20  # chapters 6 and 7 state a verdict on each claim they check


@pytest.mark.slow  # reads the report fixture (about a minute on two cores)
def test_the_report_shows_each_checks_verdict(results, report):
    """A check with a verdict column is the row of the Markdown that starts with its claim and
    ends with its verdict."""
    lines = report.splitlines()
    parts = (*results.walking, *results.fig7_6_grid, *results.fig7_8, results.fast_tracking, *results.fig7_3)
    for c in [c for part in parts for c in part.checks]:
        assert f"| {c.claim} | " in report
        assert any(l.startswith(f"| {c.claim} | ") and l.endswith(f" | {c.verdict} |") for l in lines), c.claim


@pytest.mark.slow  # reads the report fixture (about a minute on two cores)
def test_reproduce_writes_the_report_and_its_json(results, report, tmp_path, monkeypatch):
    """`python -m sim reproduce --json FILE` writes the Markdown and the checks from one run."""
    from sim.tools import cli
    monkeypatch.setattr(analysis, "compute", lambda small=False, fig7_6=None: results)
    md, js = tmp_path / "r.md", tmp_path / "r.json"
    assert cli.main(["reproduce", "--small", "--out", str(md), "--json", str(js)]) == 0
    assert md.read_text() == report
    assert json.loads(js.read_text())["checks"] == reproduce.to_json(results)["checks"]


@pytest.mark.slow
def test_report_has_every_section(report):
    """The report covers Table 5.2, Table 5.4, the adaptive gain and the section 6.2 boundaries."""
    for heading in ("Table 5.2", "Table 5.4", "Adaptive deactivation", "Regime boundaries",
                    "Further claims of chapters 5 and 6"):
        assert heading in report
    table_5_2 = report.split("## Table 5.2")[1].split("\n## ")[0]
    assert table_5_2.count("| 3 |") == 4 and table_5_2.count("| 0.05 |") == 4
    assert "L_min/L_0 of the locust joint" in report  # the one-parameter scan
    readings = report.split("### Table 5.2, diagnostic readings")[1].split("\n#")[0]
    assert "readings, not the model" in report and readings.count("| B: pulses of") == 5



@pytest.mark.slow
def test_report_carries_its_digest_the_exploration_and_the_self_contacts(report):
    """The header names the code it was made from; the exploration and the 1.2 Hz walk's
    self-contacts are sections of their own, the flat walk's figures a table of chapter 7."""
    from sim.tools import digest
    assert digest.parse_digest(report.split("\n## ")[0]) == digest.report_digest()
    assert "### Exploration: every combination of the structural readings" in report
    assert "### Self-contacts of the 1.2 Hz walk under each `contact_exclusions` reading" in report
    walk = report.split("#### The 1.2 Hz flat walk")[1].split("\n#")[0]
    assert all(f"| {lengths} | " in walk for lengths in ("rest", "printed")) and "duty factor R3" in walk


@pytest.mark.slow
def test_report_has_a_chapter_7_section_with_a_verdict_per_claim(report):
    """Chapter 7: walking, Fig. 7.6, Fig. 7.8 and Fig. 7.3, each claim with its criterion and
    verdict under both length readings, every number a median and range over replicates."""
    part = report.split("## Chapter 7")[1].split("\n## ")[0]
    for lengths in ("rest", "printed"):
        for claim in ("1.2 Hz", "without retuning", "tripod gait", "tilts slightly to the right", "at the FeTi",
                      "collapses onto the ground", "linear in f", "falls with S_mass", "4-5 Hz", "region of interest",
                      "(1 Hz, 1) walks straight", "η_j 5×", "η_j 0.2×", "η_a 0.2×", "η_a 5×", "α has the mildest",
                      "α 5× drifts sideways", "tripod-like coordination", "B: the boundary is diagonal",
                      "C: more diagonal", "B-D: the default point", "D: the structure"):
            row = next(line for line in part.splitlines() if claim in line and f"[{lengths} lengths]" in line)
            assert row.rstrip(" |").endswith(("reproduced", "n/a")), row
        # Each condition's three scales, named as the thesis's caption names them (η_j, α).
        words = fig7_8.WORDS
        assert part.count(f"| {lengths} | {words['eta_j_scale']} × ") == part.count(f"| {lengths} | {words['alpha']} × ") == 3
        fig7_3 = part.split(f"### Fig. 7.3: regimes of FeTi motion under the optimised profiles ({lengths} lengths)")[1]
        fig7_3 = fig7_3.split("\n### ")[0]
        assert all(f"| {p} | " in fig7_3 for p in "ABCD") and "17° contour" in fig7_3
    assert "A: the I → II boundary" in part and "with the body held" in part
    # a range where the legs step; "undefined" where one does not (the rest lengths' tuned 25/rad,
    # and the solved default posture, whose front feet stay up while it walks: docs/model.md §10)
    tripod = [line for line in part.splitlines() if "tripod gait (Fig. 7.5C)" in line]
    assert tripod and all(" to " in line or "undefined" in line for line in tripod)


@pytest.mark.slow
def test_report_shows_each_models_lmin_scan_with_its_default(report):
    from sim.bodies import beetle_engine
    beetle_scan = report.split("### L_min/L_0 of the beetle")[1].split("\n#")[0]
    assert f"| {beetle_engine.LMIN_RATIO:g} (default) |" in beetle_scan and "replicates" in beetle_scan
    assert "### L_min/L_0 of the antagonistic joint" in report and "### L_min/L_0 of the locust joint" in report
    readings = report.split("### Table 5.2, diagnostic readings")[1].split("\n#")[0]
    assert "| C: active element without its velocity term" in readings


@pytest.mark.slow
def test_the_whole_fig_7_6_map_is_analysed_from_a_saved_sweep(tmp_path):
    """`reproduce --fig7-6 MAP` reads a saved Fig. 7.6 sweep and states where its contours fall;
    another map is refused with exit status 2."""
    import dataclasses
    import subprocess
    import sys

    from sim.analysis import presets, sweeps
    from sim.tools import chapter7
    spec = presets.get("fig7_6_cfe_rmse_deg")
    spec = dataclasses.replace(spec, duration=2.5, axes=(
        dataclasses.replace(spec.axes[0], start=0.5, stop=4.0, count=3),
        dataclasses.replace(spec.axes[1], start=1.0, stop=10.0, count=2)))
    r = sweeps.run_sweep(spec)
    rows = "\n".join(chapter7.fig7_6_map_rows(r))
    checks = analysis.fig7_6_map.fig7_6_map(r).checks
    assert "3 × 2 cells" in rows and len(checks) == 10
    assert all(c.verdict in analysis.VERDICTS and f"| {c.claim} | " in rows for c in checks)
    other = tmp_path / "other.json"
    sweeps.run_sweep(presets.get("fig6_4B").with_count(2)).save(other)
    p = subprocess.run([sys.executable, "-m", "sim", "reproduce", "--small", "--fig7-6", str(other),
                        "--out", str(tmp_path / "r.md")], capture_output=True, text=True, timeout=300)
    assert p.returncode == 2 and "--fig7-6" in p.stderr


@pytest.mark.slow
def test_table_5_4_reproduced_from_table_5_3_in_mN_mm(report):
    """Read in mN mm, Table 5.3 gives Table 5.4's mu_j = 29 and gamma = 6 (one significant figure)."""
    row = next(l for l in report.splitlines() if l.startswith("| μ_j |"))
    ours = float(row.split("|")[3])
    assert round(ours) == 29
    row = next(l for l in report.splitlines() if l.startswith("| γ |"))
    assert round(float(row.split("|")[3])) == 6


@pytest.mark.slow
def test_gaps_are_stated_not_hidden(report):
    """Where we do not match, the report says so."""
    assert report.count("**Gap.**") >= 2


def test_benchmark_runs_and_is_accurate():
    """The benchmark's engine agrees with the converged reference well within 0.05 deg."""
    r = bench.run(n=6, n_thesis=1, n_ref=8, cold=False)
    assert r["cells"] == 36 and r["finite_cells"] == 36
    assert r["max_err_deg"] < 0.05
    assert r["ratio"] > 1
    assert re.search(r"ratio thesis / engine: \d+x", bench.format_report(r))


@pytest.mark.slow
def test_beetle_benchmark_reports_its_ratios_against_mujoco():
    """--beetle --json: every key of the issue, and MuJoCo's time inside each wall time."""
    n = bench.beetle_numbers(sample_cells=2)
    for key in ("mujoco_s", "run_s", "run_overhead", "physics_only_rt_flat", "rt_flat", "rt_uneven", "sweep_s",
                "sweep_mujoco_s", "sweep_overhead", "thread_speedup", "budget_s", "budget_cost"):
        assert n[key] > 0, key
    assert n["run_s"] >= n["mujoco_s"] and n["sweep_s"] >= n["sweep_mujoco_s"]
    assert n["run_overhead"] == pytest.approx(n["run_s"] / n["mujoco_s"])
    assert n["budget_cost"] == pytest.approx(n["budget_s"] / n["run_s"])


@pytest.mark.slow
def test_reading_without_the_active_velocity_term_is_integrated_like_the_model():
    """Reading C of Table 5.2 integrates the single-MTU joint by scipy's Radau. Keeping the
    velocity term it gives the engine's peak; dropping it, the active element no longer damps
    the pulse's extension, so the peak is higher."""
    import math

    from sim.joints import measures as metrics
    from sim.joints import engine
    from sim.joints.single_mtu import SingleMTUParams
    from sim.joints.stimuli import Pulses
    p, pulse = SingleMTUParams.table_5_1(), Pulses(width=0.003)
    tr = engine.simulate_batch("single_mtu", {**p.as_dict(), "theta0_deg": 90.0}, pulse, 1.0, dt_out=2e-4)
    model_peak = float(metrics.theta_peak(tr.t, tr.theta)[0])
    from sim.analysis.report.chapter5 import without_active_velocity_term
    kept, _ = without_active_velocity_term(p, pulse, 90.0, duration=1.0, keep=True)
    dropped, tau = without_active_velocity_term(p, pulse, 90.0, duration=1.0)
    assert kept == pytest.approx(model_peak, abs=0.05)
    assert dropped > model_peak + 5.0 and math.isfinite(tau)
