"""Benchmark: the Fig. 6.4B map (64 x 64, 5 time units) by the engine, by the thesis's
method, and against a converged reference. ``python -m sim.tools.bench [--out docs/benchmarks.md]``.

* engine: :func:`sim.analysis.sweeps.run_sweep` on the preset (RK4, per-cell stable step, both cores);
* thesis's method: one trajectory at a time, plain Python, explicit Euler at 1e-4 tau
  (0.1 ms with tau = 1 s), timed on a random sample of cells and extrapolated to the map;
* converged reference: the engine with h_max = 1e-4 and safety 0.05 on a sample of cells.
"""

from __future__ import annotations

import argparse
import dataclasses
import glob
import os
import platform
import subprocess
import sys
import tempfile
import time

import numba
import numpy as np

from sim import __version__, models

from sim.analysis import presets, sweeps
from sim.contract import settled

from sim.joints import engine, measures as metrics
from sim.joints.antagonistic import AntagonisticParams
from sim.joints.reference import euler_antagonistic


def _machine() -> str:
    cpu = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return (f"{cpu}, {os.cpu_count()} logical cores, numba threads {numba.get_num_threads()}; "
            f"Python {platform.python_version()}, numpy {np.__version__}, numba {numba.__version__}")


def _metric_of(spec, tr, stimulus):
    """The sweep metric's (values, flags) over reference trajectories ``tr``, as a sweep keeps them."""
    ctx = dataclasses.replace(spec, dt_out=1e-3).metric_context()
    v, f = spec.model_spec.metric(spec.metric).compute(tr, stimulus, ctx)
    return settled(v, f, tr.flags)


def cold_compile_seconds() -> float:
    """JIT compile time of the engine and metrics, measured in a fresh interpreter with an
    empty numba cache directory (what a user pays once, before the on-disk cache exists)."""
    code = ("import time; t = time.perf_counter(); import dataclasses; "
            "from sim.analysis import presets, sweeps; s = presets.get('fig6_4B'); "
            "s = s.with_count(2); "
            "sweeps.run_sweep(s); print(time.perf_counter() - t)")
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                             check=True, timeout=600)
    return float(out.stdout.strip().splitlines()[-1])


def run(n: int = 64, duration: float = 5.0, n_thesis: int = 6, n_ref: int = 48, seed: int = 0,
        cold: bool = True) -> dict:
    spec = presets.get("fig6_4B")
    spec = dataclasses.replace(spec.with_count(n), duration=duration)
    cache_dir = os.path.join(os.path.dirname(engine.__file__), "__pycache__")
    cached = bool(glob.glob(os.path.join(cache_dir, "engine._integrate*.nbi")))
    t0 = time.perf_counter()
    sweeps.run_sweep(spec.with_count(2))
    first_call = time.perf_counter() - t0
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        result = sweeps.run_sweep(spec)
        times.append(time.perf_counter() - t0)
    t_engine = min(times)

    rng = np.random.default_rng(seed)
    grid = spec.grid()
    f_hat = spec.stimulus["f_hat"]
    sample = rng.choice(spec.n_cells, n_thesis, replace=False)
    t0 = time.perf_counter()
    thesis_p2p = []
    for c in sample:
        p = AntagonisticParams(**{**spec.fixed, "eta_a": grid["eta_a"][c], "eta_j": grid["eta_j"][c]})
        th = np.asarray(euler_antagonistic(p, f_hat, duration, dt=1e-4))
        t = np.arange(th.size) * 1e-4
        thesis_p2p.append(metrics.theta_p2p(t, th, 1.0 / f_hat)[0][0])
    t_thesis_cell = (time.perf_counter() - t0) / n_thesis
    t_thesis = t_thesis_cell * spec.n_cells

    ref_cells = rng.choice(spec.n_cells, n_ref, replace=False)
    params, stim = spec.cell_inputs(ref_cells)
    tr = engine.simulate_batch(spec.model, params, stim, duration, dt_out=1e-3, h_max=1e-4, safety=0.05)
    ref, ref_flags = _metric_of(spec, tr, stim)
    ours = result.values.ravel()[ref_cells]
    ok = np.isfinite(ref) & np.isfinite(ours)
    err = float(np.max(np.abs(ours[ok] - ref[ok]))) if ok.any() else float("nan")
    tr2 = engine.simulate_batch(spec.model, spec.cell_inputs(sample)[0], stim, duration, dt_out=1e-3,
                                h_max=1e-4, safety=0.05)
    ref_thesis, _ = _metric_of(spec, tr2, stim)
    thesis_err = float(np.nanmax(np.abs(np.asarray(thesis_p2p) - ref_thesis)))
    compile_s = cold_compile_seconds() if cold else float("nan")
    return {"cells": spec.n_cells, "compile_s": compile_s, "shape": spec.shape, "duration": duration, "cache_before": cached,
            "first_call_s": first_call, "engine_s": t_engine, "engine_runs_s": times,
            "thesis_cell_s": t_thesis_cell, "thesis_s": t_thesis, "ratio": t_thesis / t_engine,
            "max_err_deg": err, "n_ref": int(ok.sum()), "thesis_max_err_deg": thesis_err,
            "n_thesis": n_thesis, "finite_cells": int(np.isfinite(result.values).sum()),
            "machine": _machine(), "version": __version__}


def format_report(r: dict) -> str:
    return "\n".join([
        f"Fig. 6.4B map, {r['shape'][0]} x {r['shape'][1]} cells, {r['duration']:g} time units "
        f"(sim {r['version']})",
        f"machine: {r['machine']}",
        f"JIT compile, cold cache (fresh interpreter, empty NUMBA_CACHE_DIR): {r['compile_s']:.2f} s",
        f"JIT first call in this run: {r['first_call_s']:.2f} s "
        f"({'loaded from the on-disk cache' if r['cache_before'] else 'compiled, now cached on disk'})",
        f"engine (RK4, per-cell step, whole map incl. metric): {r['engine_s']:.3f} s "
        f"(best of {len(r['engine_runs_s'])}: " + ", ".join(f"{x:.3f}" for x in r['engine_runs_s']) + ")",
        f"thesis's method (plain Python explicit Euler, 1e-4): {r['thesis_cell_s']*1e3:.1f} ms per cell "
        f"on {r['n_thesis']} sampled cells -> {r['thesis_s']:.1f} s for the map (extrapolated)",
        f"ratio thesis / engine: {r['ratio']:.0f}x",
        f"largest |theta_p2p error| vs converged reference (RK4 h=1e-4, {r['n_ref']} sampled cells): "
        f"{r['max_err_deg']:.2e} deg",
        f"largest |theta_p2p error| of the thesis's method on its sampled cells: {r['thesis_max_err_deg']:.2e} deg",
        f"finite cells: {r['finite_cells']} of {r['cells']}",
    ])


#: A preset whose predicted time exceeds this is not timed by :func:`preset_times` [s]: the
#: beetle's maps take minutes each (its own rows time the Fig. 7.6 map).
PRESET_BUDGET_S = 60.0


def predicted_s(spec) -> float:
    """A sweep's predicted time on one thread [s]: its cells' simulated time (each run's
    seconds, replicates counted) x the model's measured cost per simulated time
    (ModelSpec.cell_cost_s; 0 where not measured)."""
    cost = models.get(spec.model).cell_cost_s.get(1, 0.0)
    return float(np.sum(spec.cell_seconds())) * max(1, spec.replicates) * cost


def preset_times() -> str:
    """Wall time of every sweep preset at its default grid (one run each, warm JIT)."""
    rows = ["| preset | cells | seconds | valid cells |", "| --- | --- | --- | --- |"]
    for name, spec in presets.PRESETS.items():
        if predicted_s(spec) > PRESET_BUDGET_S:
            continue  # minutes each; the beetle rows time the Fig. 7.6 map
        t0 = time.perf_counter()
        r = sweeps.run_sweep(spec)
        rows.append(f"| {name} | {spec.n_cells} | {time.perf_counter() - t0:.2f} | "
                    f"{int(np.isfinite(r.values).sum())} |")
    return "\n".join(rows)


def physics_rows() -> str:
    """The MuJoCo locust joint: steps per second and real-time factor of one run on one core,
    and the 40 x 40 (kappa_pass, beta_pass) map (Fig. 5.9 preset, activation drive) on every
    core against one."""
    from sim.bodies import locust
    p, o = locust.LocustFeTi.table_5_3(), locust.PhysicsJointOptions()
    m = locust.compile_model(p, o)
    locust.simulate(p, locust.protocol("single_spike"), 0.05, o, model=m)
    t0 = time.perf_counter()
    locust.simulate(p, locust.protocol("single_spike"), 10.0, o, model=m)
    el = time.perf_counter() - t0
    steps = 10.0 / o.timestep
    spec = presets.get("fig5_9")
    cores = os.cpu_count() or 1
    t0 = time.perf_counter()
    sweeps.run_sweep(spec.with_count(2), workers=cores)
    t_start = time.perf_counter() - t0
    t0 = time.perf_counter()
    par = sweeps.run_sweep(spec, workers=cores)
    t_par = time.perf_counter() - t0
    t0 = time.perf_counter()
    ser = sweeps.run_sweep(spec, workers=1)
    t_ser = time.perf_counter() - t0
    same = bool(np.allclose(par.values, ser.values, equal_nan=True))
    return "\n".join([
        f"physics joint (MuJoCo {__import__('mujoco').__version__}, 1 ms step, extensor MTU each step, one core): "
        f"{steps / el:,.0f} steps/s, real-time factor {10.0 / el:.0f}x",
        f"Fig. 5.9 map {spec.shape[0]} x {spec.shape[1]} cells (1 s each): {t_par:.2f} s on {cores} worker "
        f"processes (pool started beforehand, {t_start:.1f} s), {t_ser:.2f} s in one process; "
        f"speed-up {t_ser / t_par:.2f}x; identical values: {same}",
    ])


def beetle_numbers(full_map: bool = False, sample_cells: int = 64) -> dict:
    """The beetle engine against MuJoCo's own time, in one run: a 10 s walk on flat and uneven
    ground (one beetle, one thread), a sample of the Fig. 7.6 map (``sample_cells`` cells of
    10 s, in the sweep's batches) on every core and on one, and with ``full_map`` the whole
    20 x 20 map. ``*_mujoco_s`` are the seconds spent inside ``Batch.step``. The engine's
    numbers are without the torque budget (as sweeps run); ``budget_s`` is the flat walk with
    it (as single runs record it) and ``budget_cost`` its wall time over ``run_s``."""
    from sim import models
    from sim.bodies import beetle, beetle_engine
    from sim.bodies.terrain import UnevenBoxes
    beetle.simulate(duration=0.1)  # JIT caches
    out = {}
    for name, kw in (("flat", {}), ("uneven", {"terrain": UnevenBoxes()})):
        t0 = time.perf_counter()
        run = beetle.simulate(duration=10.0, budget=False, **kw)
        wall = time.perf_counter() - t0
        out[f"rt_{name}"] = 10.0 / wall
        if name == "flat":
            out.update(mujoco_s=run.mujoco_s, run_s=wall, run_overhead=wall / run.mujoco_s,
                       physics_only_rt_flat=10.0 / run.mujoco_s)
            t0 = time.perf_counter()
            beetle.simulate(duration=10.0, budget=True)
            out["budget_s"] = time.perf_counter() - t0
            out["budget_cost"] = out["budget_s"] / wall
    spec = presets.get("fig7_6_mean_speed_cm_s")
    cores = os.cpu_count() or 1
    batch = models.get(spec.model).sweep_chunk
    sample = np.linspace(0, spec.n_cells - 1, sample_cells).round().astype(int)

    def sweep(cells, nthread):
        t0, inside = time.perf_counter(), 0.0
        for i in range(0, len(cells), batch):
            runs = beetle_engine.run([beetle.cell_of(v) for v in spec.cell_values(cells[i:i + batch])],
                                     spec.duration, nthread=nthread)
            inside += runs[0].mujoco_s
        return time.perf_counter() - t0, inside

    out["sweep_cells"], out["batch"], out["cores"] = len(sample), batch, cores
    out["sweep_s"], out["sweep_mujoco_s"] = sweep(sample, cores)
    out["sweep_overhead"] = out["sweep_s"] / out["sweep_mujoco_s"]
    out["sweep_1thread_s"], _ = sweep(sample, 1)
    out["thread_speedup"] = out["sweep_1thread_s"] / out["sweep_s"]
    if full_map:
        out["fig7_6_s"], out["fig7_6_mujoco_s"] = sweep(np.arange(spec.n_cells), cores)
    return out


def beetle_rows(full_map: bool = False) -> str:
    n = beetle_numbers(full_map)
    rows = [f"beetle, 10 s flat walk, one beetle on one thread: {n['run_s']:.2f} s, of which {n['mujoco_s']:.2f} s "
            f"inside MuJoCo's step: run_overhead {n['run_overhead']:.2f} (target <= 1.3)",
            f"real-time factors: physics only {n['physics_only_rt_flat']:.1f}x, flat {n['rt_flat']:.1f}x, "
            f"uneven {n['rt_uneven']:.1f}x",
            f"the same walk recording its torque budget and self-contacts (one more forward pass per record): "
            f"{n['budget_s']:.2f} s, budget_cost {n['budget_cost']:.2f}",
            f"Fig. 7.6 sample of {n['sweep_cells']} cells of 10 s in batches of {n['batch']} on {n['cores']} threads: "
            f"{n['sweep_s']:.1f} s, {n['sweep_mujoco_s']:.1f} s inside MuJoCo: sweep_overhead "
            f"{n['sweep_overhead']:.2f} (target <= 1.15)",
            f"the same sample on one thread: {n['sweep_1thread_s']:.1f} s; thread_speedup {n['thread_speedup']:.2f} "
            f"(target >= 1.8)"]
    if "fig7_6_s" in n:
        rows.append(f"Fig. 7.6 full map (400 cells of 10 s) on {n['cores']} threads: {n['fig7_6_s']:.0f} s, "
                    f"of which {n['fig7_6_mujoco_s']:.0f} s inside MuJoCo (its physics floor)")
    return "\n".join(rows)


def warp_numbers(cells: int | None = None, duration: float | None = None, device: str | None = None) -> dict:
    """The beetle engine on MuJoCo Warp against the CPU engine, in one run, on the cells of the
    Fig. 7.6 map (all 400, or ``cells`` of them evenly spread; each for the map's 10 s or
    ``duration``): Warp's time with every cell a world of one batch (after a warm-up that
    compiles its kernels, timed apart), its world-steps per second, and the CPU engine's time
    for the same cells in the sweep's batches on every core."""
    from sim import models
    from sim.bodies import beetle, beetle_engine, beetle_warp
    spec = presets.get("fig7_6_mean_speed_cm_s")
    duration = float(duration or spec.duration)
    n = spec.n_cells if cells is None else int(cells)
    sample = np.linspace(0, spec.n_cells - 1, n).round().astype(int)
    todo = [beetle.cell_of(v) for v in spec.cell_values(sample)]
    dev = beetle_warp.device_name(device)
    t0 = time.perf_counter()
    beetle_warp.run(todo[:1], 0.002, device=dev)  # compiles (or loads) the kernels of this model
    compile_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    runs = beetle_warp.run(todo, duration, device=dev)
    warp_s = time.perf_counter() - t0
    steps = int(round(duration / float(todo[0].body.timestep)))
    cores = os.cpu_count() or 1
    batch = models.get(spec.model).sweep_chunk
    t0 = time.perf_counter()
    for i in range(0, n, batch):
        beetle_engine.run(todo[i:i + batch], duration, nthread=cores)
    cpu_s = time.perf_counter() - t0
    return {"backend": "warp", "device": dev, "cells": n, "whole_map": n == spec.n_cells, "duration_s": duration,
            "compile_s": compile_s, "warp_s": warp_s, "world_steps_per_s": n * steps / warp_s,
            "warp_warnings": int(sum(r.warnings for r in runs)), "cpu_s": cpu_s, "cpu_threads": cores,
            "cpu_batch": batch, "speedup_over_cpu": cpu_s / warp_s, "machine": _machine()}


KEPT = "\n## The beetle"  # from here on the file is written by hand (runs of other tools, notes)


def write_generated(path: str, generated: str) -> None:
    """Replace the generated head of ``path`` and keep everything from :data:`KEPT` on."""
    try:
        with open(path) as f:
            old = f.read()
    except FileNotFoundError:
        old = ""
    i = old.find(KEPT)
    with open(path, "w") as f:
        f.write(generated + (old[i:] if i >= 0 else ""))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m sim.tools.bench", description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=64)
    ap.add_argument("--out", help="also write this Markdown file (e.g. docs/benchmarks.md)")
    ap.add_argument("--presets", action="store_true", help="also time every sweep preset")
    ap.add_argument("--physics", action="store_true", help="also time the MuJoCo joint and its map")
    ap.add_argument("--beetle", action="store_true", help="also time the beetle engine (minutes)")
    ap.add_argument("--full", action="store_true", help="with --beetle: also the whole Fig. 7.6 map")
    ap.add_argument("--json", action="store_true", help="with --beetle: print its numbers as one JSON object only")
    ap.add_argument("--backend", choices=("cpu", "warp"), default="cpu",
                    help="with --beetle: warp times MuJoCo Warp against the CPU engine on the Fig. 7.6 map's cells")
    ap.add_argument("--cells", type=int, help="with --backend warp: this many of the map's cells (default all 400)")
    ap.add_argument("--duration", type=float, help="with --backend warp: seconds per cell (default the map's 10)")
    ap.add_argument("--device", help="with --backend warp: the Warp device (default: a GPU if there is one)")
    a = ap.parse_args(argv)
    if a.beetle and a.backend == "warp":
        import json
        print(json.dumps(warp_numbers(a.cells, a.duration, a.device), indent=None if a.json else 1))
        return 0
    if a.json:
        import json
        print(json.dumps(beetle_numbers(a.full)))
        return 0
    text = format_report(run(n=a.n))
    print(text, flush=True)
    for flag, rows in ((a.physics, physics_rows), (a.beetle, lambda: beetle_rows(a.full))):
        if flag:
            more = rows()
            print(more, flush=True)
            text += "\n" + more
    table = preset_times() if a.presets else ""
    if table:
        print(table)
    if a.out:
        generated = ("# Benchmarks\n\nOutput of `python -m sim.tools.bench --physics --beetle --presets --out "
                     "docs/benchmarks.md`:\n\n```\n" + text + "\n```\n\nMachine: the project's 2-core development "
                     "machine (no GPU). Targets: issue 2, the Fig. 6.4B map in <= 0.5 s after warm-up, >= 500x the "
                     "thesis's method, theta_p2p within 0.05 deg of the converged reference; issue 11, the beetle "
                     "engine: run_overhead <= 1.3, sweep_overhead <= 1.15, thread_speedup >= 1.8.\n"
                     + (f"\n## Every sweep preset (`--presets`)\n\n{table}\n" if table else ""))
        write_generated(a.out, generated)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
