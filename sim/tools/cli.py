"""Command line: ``python -m sim {presets,simulate,sweep,fit,reproduce}``.

``simulate`` builds the same request the HTTP service takes and checks it with the same
schema (:mod:`sim.requests`): ``--set NAME=VALUE`` strings are parsed by each parameter's
declaration (numbers, integers, true/false, words), unset values take the registry's
defaults, and the output is the service's result (:meth:`sim.results.RunResult.to_json`).
Errors in names or values exit with status 2 and one line naming the field.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from sim import models
from sim.analysis import presets, sweeps
from sim.bodies.backends import BACKENDS
from sim.data.thesis import PULSE_WIDTH_S
from sim.joints.stimuli import STIMULI
from sim.params import ParameterError, validate
from sim.requests import RunRequest, params_schema


def _pairs(pairs: list[str]) -> dict[str, str]:
    out = {}
    for pair in pairs:
        name, sep, value = pair.partition("=")
        if not sep or not name:
            raise ParameterError(pair, "expected NAME=VALUE")
        out[name] = value
    return out


def simulate_request(model: str, stimulus: str | None, sets: list[str], duration: str | None,
                     replay: bool = False) -> RunRequest:
    """The checked request of ``python -m sim simulate``: ``--set`` names go to the options
    (e.g. dt_out, scheme, replay_fps), the stimulus (its parameters) or the model's parameters.
    What is not given is left out, so the registry's defaults apply as over HTTP."""
    spec = models.get(model)
    values = _pairs(sets)
    if stimulus is None:
        stim = dict(spec.default_stimulus)
    else:
        stim = {"kind": "protocol", "name": stimulus} if stimulus in models.protocols() else {"kind": stimulus}
    stim_names = set(spec.stimulus_infos(stim["kind"])) if stim["kind"] in spec.stimuli else set()
    options = {k: v for k, v in values.items() if k in spec.option_infos}
    given = {k: v for k, v in values.items() if k in stim_names and k not in options}
    params = {k: v for k, v in values.items() if k not in given and k not in options}
    if replay:
        if not spec.has_replay:
            raise ParameterError("replay", "replays are recorded for "
                                 + ", ".join(m.name for m in models.MODELS.values() if m.has_replay))
        options.setdefault("replay_fps", "30")
    leave_out = stimulus is None and not given
    return RunRequest.parse({"model": model, "params": params, "stimulus": None if leave_out else {**stim, **given},
                             "duration": duration, "options": options}, strings=True)


def cmd_simulate(a) -> int:
    req = simulate_request(a.model, a.stimulus, a.set or [], a.duration, replay=bool(a.replay))
    res = req.run()
    if a.replay:
        from sim.bodies.replay import save_replay
        save_replay(res.replay, a.replay)
    if a.format == "csv":
        sys.stdout.write(res.to_csv())
        return 0
    json.dump({**res.to_json(), "request": req.as_dict()}, sys.stdout)
    sys.stdout.write("\n")
    return 0


def cmd_sweep(a) -> int:
    import dataclasses
    if a.spec in presets.PRESETS:
        spec = presets.get(a.spec)
    else:
        path = Path(a.spec)
        if not path.is_file():
            raise ParameterError("spec", f"neither a preset nor a file: {a.spec!r} "
                                         f"(presets: python -m sim presets)")
        spec = sweeps.SweepSpec.from_dict(json.loads(path.read_text()))
    if a.count:
        spec = spec.with_count(a.count)
    if a.backend:
        spec = dataclasses.replace(spec, backend=a.backend)
    if a.trace:
        from sim.analysis.calibration import load_trace_csv
        tr = load_trace_csv(Path(a.trace).read_bytes())
        spec = spec.with_trace({"t": tr.t.tolist(), "theta_deg": tr.theta_deg.tolist()})
    from tqdm import tqdm
    with tqdm(total=spec.n_cells, unit="cells", file=sys.stderr, disable=a.quiet, dynamic_ncols=True) as bar:
        result = sweeps.run_sweep(spec, progress=lambda done, total: bar.update(done - bar.n))
    if a.out:
        result.save(a.out)
        sys.stderr.write(f"wrote {a.out} ({result.elapsed_s:.2f} s)\n")
    else:
        json.dump(result.to_json(), sys.stdout)
        sys.stdout.write("\n")
    return 0


def cmd_fit(a) -> int:
    from sim.analysis import calibration
    from sim.results import jsonable
    spec = models.declaring("fit")
    tr = calibration.load_trace_csv(Path(a.trace).read_bytes())
    stim = spec.build_stimulus("pulse", {"width": a.width, "count": a.count, "rate": a.rate})
    fixed = validate(params_schema(spec.name), _pairs(a.set or []), "fixed", strings=True)
    fit = calibration.fit_single_mtu(tr, stim, fixed=fixed, seed=a.seed, ensemble=a.ensemble,
                                     maxiter=a.maxiter)
    json.dump(jsonable({"params": fit.params, "sse_deg2": fit.sse, "rmse_deg": fit.rmse,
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
    if a.cache:
        os.environ["IJL_REPORT_CACHE"] = str(Path(a.cache).resolve())
    from sim.tools import reproduce
    maps = []
    # what a Fig. 7.6 map is: the model and axes of the fig7_6_* presets
    fig7_6_maps = [(p.model, {ax.name for ax in p.axes}) for n, p in presets.PRESETS.items() if n.startswith("fig7_6")]
    for path in a.fig7_6 or ():
        from sim.analysis.sweeps import SweepResult
        m = SweepResult.load(path)
        if (m.spec.model, {ax.name for ax in m.spec.axes}) not in fig7_6_maps:
            sys.stderr.write(f"error: --fig7-6: {path} is not a beetle map over f_hz x S_mass (a fig7_6_* preset)\n")
            return 2
        maps.append(m)
    fig7_6 = maps or None
    from sim.analysis import report
    results = report.compute(small=a.small, fig7_6=fig7_6)
    outputs = [(a.out, reproduce.render(results))]
    if a.json:
        outputs.append((a.json, json.dumps(reproduce.to_json(results), indent=1, ensure_ascii=False) + "\n"))
    for path, text in outputs:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(text)
        sys.stderr.write(f"wrote {path}\n")
    return 0


def _describe(p) -> str:
    kind = "|".join(p.choices) if p.kind == "choice" else p.kind
    public = p.public()
    default = "null" if public["default"] is None and p.optional else public["default"]
    if isinstance(default, float):
        default = f"{default:g}"
    within = f" in {p.range_text}" if p.numeric else ""
    return f"{p.name:20s} {p.symbol:10s} [{p.unit}] {kind}{within}, default {default}  {p.doc}"


def _param_help() -> str:
    lines = ["parameters and options (--set NAME=VALUE), by model:"]
    for spec in models.MODELS.values():
        lines.append(f"  {spec.name} ({spec.description}; time in {spec.time_unit}, "
                     f"default duration {spec.default_duration:g}; stimuli {', '.join(spec.stimuli)}):")
        lines += [f"    {_describe(p)}" for p in (*spec.params.values(), *spec.option_infos.values())]
    lines.append("stimulus parameters (--stimulus KIND):")
    spec = max(models.MODELS.values(), key=lambda m: len(m.stimuli))  # the one that takes every kind
    for kind in spec.stimuli:
        lines.append(f"  {kind}:" + ("" if spec.stimulus_infos(kind) else " (none)"))
        lines += [f"    {_describe(p)}" for p in spec.stimulus_infos(kind).values()]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m sim", description="Insect joint models of the thesis.",
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("presets", help="list sweep presets")
    s = sub.add_parser("simulate", help="print one trajectory", epilog=_param_help(),
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    s.add_argument("model", choices=list(models.MODELS))
    s.add_argument("--stimulus", default=None, choices=["protocol", *STIMULI, *models.protocols()],
                   help="stimulus kind (unset: the model's default); for "
                        + ", ".join(m.name for m in models.MODELS.values() if m.protocols) + " also a protocol "
                        "name, with --set drive=pulse|activation")
    s.add_argument("--set", action="append", metavar="NAME=VALUE")
    s.add_argument("--duration", default=None, help="in tau (nondimensional) or s; unset: the model's default")
    s.add_argument("--format", choices=["json", "csv"], default="json")
    s.add_argument("--replay", metavar="FILE", help="MuJoCo models: write a replay (.npz) here "
                                                    "(--set replay_fps=N, default 30)")
    w = sub.add_parser("sweep", help="compute a regime map")
    w.add_argument("spec", help="preset name or JSON spec file")
    w.add_argument("--out", help="write .npz or .json here instead of JSON on stdout")
    w.add_argument("--count", type=int, help="cells per axis (overrides the preset)")
    w.add_argument("--quiet", action="store_true", help="no progress bar")
    w.add_argument("--trace", metavar="CSV", help="map the RMSE (eq. 5.1) against this trace (time s, angle deg)")
    w.add_argument("--backend", choices=BACKENDS, help="the beetle's engine: cpu (C MuJoCo, the default) or warp "
                                                      "(MuJoCo Warp, the extra gpu; float32)")
    f = sub.add_parser("fit", help="fit the single-MTU groups to a trace (differential evolution, sec. 5.3.1)")
    f.add_argument("trace", metavar="CSV", help="time [s], angle [deg]")
    f.add_argument("--width", type=float, default=PULSE_WIDTH_S, help="square pulse length [s] (3 ms)")
    f.add_argument("--count", type=int, default=1, help="number of pulses")
    f.add_argument("--rate", type=float, default=20.0, help="pulse rate [Hz]")
    f.add_argument("--seed", type=int, default=0)
    f.add_argument("--ensemble", type=int, default=1, help="independent runs; the best is kept")
    f.add_argument("--maxiter", type=int, default=1000)
    f.add_argument("--set", action="append", metavar="NAME=VALUE", help="hold a parameter fixed")
    r = sub.add_parser("reproduce", help="write the reproduction report")
    r.add_argument("--out", default="docs/reproduction.md")
    r.add_argument("--small", action="store_true", help="coarse grids (for tests)")
    r.add_argument("--fig7-6", metavar="MAP", nargs="+",
                   help="saved results of fig7_6_* sweeps to analyse whole (the first: the default readings; "
                        "the others, e.g. under another length reading, beside it)")
    r.add_argument("--json", metavar="FILE", help="also write every check (claim, thesis, ours, verdict) as JSON")
    r.add_argument("--cache", metavar="DIR", help="keep the walks here and reuse them while the simulation code is "
                                                  "unchanged (IJL_REPORT_CACHE)")
    a = ap.parse_args(argv)
    try:
        return {"presets": cmd_presets, "simulate": cmd_simulate, "sweep": cmd_sweep,
                "reproduce": cmd_reproduce, "fit": cmd_fit}[a.cmd](a)
    except ParameterError as e:
        sys.stderr.write(f"error: {e}\n")
        return 2
