"""Command line: ``python -m sim {presets,simulate,sweep,fit,reproduce}``.

Errors in names or values exit with status 2 and one line naming the parameter.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from sim import models

from sim.analysis import presets, sweeps
from sim.joints.activation import ActivationParams
from sim.joints.engine import FLAG_NAMES
from sim.params import ParameterError, infos

ENUMS = {"length_convention", "target", "shape", "drive", "terrain", "mode"}
BOOLS = {"adaptive", "mtu"}


def _parse_sets(pairs: list[str]) -> dict:
    out = {}
    for pair in pairs:
        name, sep, value = pair.partition("=")
        if not sep or not name:
            raise ParameterError(pair, "expected NAME=VALUE")
        if name in ENUMS:
            out[name] = value
        elif name in BOOLS:
            if value.lower() not in ("true", "false", "1", "0"):
                raise ParameterError(name, "must be true or false")
            out[name] = value.lower() in ("true", "1")
        else:
            try:
                out[name] = float(value)
            except ValueError:
                raise ParameterError(name, f"must be a number, got {value!r}") from None
    return out


def _build_stimulus(kind: str, values: dict):
    from sim.bodies import locust
    if kind in locust.PROTOCOLS:
        drive = values.get("drive", "activation")
        return locust.Protocol(protocol=kind, drive=drive), {"drive"}
    stim_names = set(models.stimulus_params(kind)) | {"target", "shape"}
    act_names = set(infos(ActivationParams)) | {"adaptive"}
    stim = {k: v for k, v in values.items() if k in stim_names}
    if kind == "spikes":
        act = {k: v for k, v in values.items() if k in act_names}
        stim["activation"] = ActivationParams(**{"adaptive": True, **ActivationParams.table_5_3().as_dict(),
                                                 **act})
    return models.make_stimulus(kind, stim), set(stim) | (act_names if kind == "spikes" else set())


def _jsonable(v):
    if isinstance(v, np.ndarray):
        return [None if not math.isfinite(x) else x for x in v.tolist()]
    if isinstance(v, float) and not math.isfinite(v):
        return None if math.isnan(v) else ("inf" if v > 0 else "-inf")
    if isinstance(v, (np.floating, np.integer)):
        return _jsonable(v.item())
    if isinstance(v, dict):
        return {k: _jsonable(x) for k, x in v.items()}
    return v


def cmd_simulate(a) -> int:
    values = _parse_sets(a.set or [])
    stim, used = _build_stimulus(a.stimulus, values)
    params = {k: v for k, v in values.items() if k not in used}
    spec = models.get(a.model)
    for name in params:
        if name not in spec.params and name not in ("length_convention", "terrain", "mode", "adaptive", "mtu"):
            raise ParameterError(name, f"unknown parameter of model {a.model} or stimulus {a.stimulus}")
    options = {"dt_out": a.dt_out}
    if a.scheme and spec.time_unit == "tau":
        options["scheme"] = a.scheme
    if a.replay:
        if a.model not in ("locust_joint", "beetle"):
            raise ParameterError("replay", "replays are recorded for locust_joint and beetle")
        options["replay_fps"] = a.fps
    r = models.run(a.model, params, stim, a.duration, **options)
    if a.model == "beetle":
        return _print_beetle(a, r)
    if a.replay:
        from sim.bodies import locust
        __import__("sim.bodies.replay").bodies.replay.save_replay(r["replay"], a.replay)
    theta_deg = np.degrees(r["theta"])
    omega_deg = np.degrees(r["omega"])
    if a.format == "csv":
        print(f"# model={a.model} stimulus={a.stimulus} time_unit={r['time_unit']} flag={FLAG_NAMES[r['flags']].split(':')[0]}")
        print("t,theta_deg,omega_deg,a_fl,a_ext")
        for row in zip(r["t"], theta_deg, omega_deg, r["a_fl"], r["a_ext"]):
            print(",".join(f"{x:.9g}" for x in row))
        return 0
    stim_dict = {k: v for k, v in stim.__dict__.items() if k != "activation"}
    if "mujoco_warnings" in r:
        extra = {"mujoco_warnings": r["mujoco_warnings"], "torque_dyn_cm": r["torque"]}
    else:
        extra = {}
    if a.stimulus == "spikes":
        stim_dict["activation"] = stim.activation.as_dict()
    out = {"model": a.model, "stimulus": {"kind": a.stimulus, **stim_dict}, "duration": a.duration,
           "time_unit": r["time_unit"], "flag": r["flags"], "flag_name": FLAG_NAMES[r["flags"]].split(":")[0],
           "params": r["params"], "t": r["t"], "theta_deg": theta_deg, "omega_deg": omega_deg,
           "a_fl": r["a_fl"], "a_ext": r["a_ext"], **extra}
    json.dump(_jsonable(out), sys.stdout)
    sys.stdout.write("\n")
    return 0


def _print_beetle(a, r) -> int:
    from sim.bodies import locust
    if a.replay:
        __import__("sim.bodies.replay").bodies.replay.save_replay(r["replay"], a.replay)
    if a.format == "csv":
        legs = list(r["stance"])
        print("t," + ",".join(f"stance_{leg}" for leg in legs) + ",x_cm,y_cm,z_cm")
        for i, t in enumerate(r["t"]):
            print(f"{t:.6g}," + ",".join(str(int(r['stance'][leg][i])) for leg in legs) + ","
                  + ",".join(f"{x:.6g}" for x in r["path"][i]))
        return 0
    out = {"model": "beetle", "duration": a.duration, "time_unit": "s", "params": r["params"],
           "metrics": r["metrics"], "mujoco_warnings": r["mujoco_warnings"], "t": r["t"],
           "stance": {k: v.astype(bool).tolist() for k, v in r["stance"].items()},
           "path_cm": r["path"].tolist(), "joint_deg": r["joint_deg"].tolist(),
           "target_deg": r["target_deg"].tolist()}
    json.dump(_jsonable(out), sys.stdout)
    sys.stdout.write("\n")
    return 0


def _progress(done: int, total: int) -> None:
    width = 40
    fill = int(width * done / max(total, 1))
    sys.stderr.write(f"\r[{'#' * fill}{'.' * (width - fill)}] {done}/{total} cells")
    if done >= total:
        sys.stderr.write("\n")
    sys.stderr.flush()


def cmd_sweep(a) -> int:
    if a.spec in presets.PRESETS:
        spec = presets.get(a.spec)
    else:
        path = Path(a.spec)
        if not path.is_file():
            raise ParameterError("spec", f"neither a preset nor a file: {a.spec!r} "
                                         f"(presets: python -m sim presets)")
        spec = sweeps.SweepSpec.from_dict(json.loads(path.read_text()))
    import dataclasses
    if a.count:
        spec = spec.with_count(a.count)
    if a.trace:
        from sim.analysis.calibration import load_trace_csv
        tr = load_trace_csv(Path(a.trace).read_bytes())
        spec = dataclasses.replace(spec, metric="rmse", metric_options={
            **spec.metric_options, "trace": {"t": tr.t.tolist(), "theta_deg": tr.theta_deg.tolist()}})
    result = sweeps.run_sweep(spec, progress=None if a.quiet else _progress)
    if a.out:
        result.save(a.out)
        sys.stderr.write(f"wrote {a.out} ({result.elapsed_s:.2f} s)\n")
    else:
        json.dump(result.to_json(), sys.stdout)
        sys.stdout.write("\n")
    return 0


def cmd_fit(a) -> int:
    from sim.analysis import calibration
    tr = calibration.load_trace_csv(Path(a.trace).read_bytes())
    stim = models.make_stimulus("pulse", {"width": a.width, "count": a.count, "rate": a.rate})
    fixed = _parse_sets(a.set or [])
    fit = calibration.fit_single_mtu(tr, stim, fixed=fixed, seed=a.seed, ensemble=a.ensemble,
                                     maxiter=a.maxiter)
    json.dump(_jsonable({"params": fit.params, "sse_deg2": fit.sse, "rmse_deg": fit.rmse,
                         "evaluations": fit.nfev,
                         "members": [{"seed": s, "params": p, "sse_deg2": e} for s, p, e in fit.members]}),
              sys.stdout)
    sys.stdout.write("\n")
    return 0


def cmd_presets(a) -> int:
    for name, spec in presets.PRESETS.items():
        axes = " x ".join(f"{ax.name}[{ax.start:g}..{ax.stop:g},{ax.count},{ax.scale}]" for ax in spec.axes)
        print(f"{name:20s} {spec.metric:11s} {axes}  {spec.title}")
    return 0


def cmd_reproduce(a) -> int:
    from sim.tools import reproduce
    text = reproduce.report(small=a.small)
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(text)
    sys.stderr.write(f"wrote {a.out}\n")
    return 0


def _param_help() -> str:
    lines = ["parameters (--set NAME=VALUE), by model:"]
    for name, spec in models.MODELS.items():
        lines.append(f"  {name} ({spec.description}; time in {spec.time_unit}):")
        for p in spec.params.values():
            lines.append(f"    {p.name:18s} {p.symbol:8s} [{p.unit}] default {p.default:g}  {p.doc}")
        lines.append("    length_convention  rest|printed (default rest)")
    lines.append("stimulus parameters:")
    for kind in models.STIMULI:
        ps = models.stimulus_params(kind)
        extra = {"pulse": " target=ext|fl", "sine": " shape=offset|rectified",
                 "spikes": " plus activation: " + ", ".join(infos(ActivationParams)) + ", adaptive"}.get(kind, "")
        desc = ", ".join(f"{p.name} [{p.unit}] ={p.default:g}" for p in ps.values())
        lines.append(f"  {kind}: {desc or '(none)'}{extra}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m sim", description="Insect joint models of the thesis.",
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=_param_help())
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("presets", help="list sweep presets")
    s = sub.add_parser("simulate", help="print one trajectory", epilog=_param_help(),
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    s.add_argument("model", choices=list(models.MODELS))
    from sim.bodies import locust
    s.add_argument("--stimulus", default="none", choices=list(models.STIMULI) + list(locust.PROTOCOLS),
                   help="for locust_joint also the protocols; --set drive=pulse|activation")
    s.add_argument("--set", action="append", metavar="NAME=VALUE")
    s.add_argument("--duration", type=float, default=1.0, help="in tau (nondimensional) or s (dimensional)")
    s.add_argument("--dt-out", type=float, default=1e-3, help="output interval")
    s.add_argument("--scheme", choices=["rk4", "euler"], default=None)
    s.add_argument("--format", choices=["json", "csv"], default="json")
    s.add_argument("--replay", metavar="FILE", help="locust_joint: write a replay (.npz) here")
    s.add_argument("--fps", type=float, default=30.0, help="replay frame rate")
    w = sub.add_parser("sweep", help="compute a regime map")
    w.add_argument("spec", help="preset name or JSON spec file")
    w.add_argument("--out", help="write .npz or .json here instead of JSON on stdout")
    w.add_argument("--count", type=int, help="cells per axis (overrides the preset)")
    w.add_argument("--quiet", action="store_true", help="no progress bar")
    w.add_argument("--trace", metavar="CSV", help="map the RMSE (eq. 5.1) against this trace (time s, angle deg)")
    f = sub.add_parser("fit", help="fit the single-MTU groups to a trace (differential evolution, sec. 5.3.1)")
    f.add_argument("trace", metavar="CSV", help="time [s], angle [deg]")
    f.add_argument("--width", type=float, default=0.003, help="square pulse length [s] (3 ms)")
    f.add_argument("--count", type=float, default=1, help="number of pulses")
    f.add_argument("--rate", type=float, default=20.0, help="pulse rate [Hz]")
    f.add_argument("--seed", type=int, default=0)
    f.add_argument("--ensemble", type=int, default=1, help="independent runs; the best is kept")
    f.add_argument("--maxiter", type=int, default=1000)
    f.add_argument("--set", action="append", metavar="NAME=VALUE", help="hold a parameter fixed")
    r = sub.add_parser("reproduce", help="write the reproduction report")
    r.add_argument("--out", default="docs/reproduction.md")
    r.add_argument("--small", action="store_true", help="coarse grids (for tests)")
    a = ap.parse_args(argv)
    try:
        return {"presets": cmd_presets, "simulate": cmd_simulate, "sweep": cmd_sweep,
                "reproduce": cmd_reproduce, "fit": cmd_fit}[a.cmd](a)
    except ParameterError as e:
        sys.stderr.write(f"error: {e}\n")
        return 2
    except (ValueError, TypeError) as e:
        sys.stderr.write(f"error: {str(e).splitlines()[0]}\n")
        return 2
