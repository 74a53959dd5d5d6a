"""Whole-body beetle runs (level 4) from flat parameters: body + terrain + MTU actuation +
controller, run by the batched engine (:mod:`sim.bodies.beetle_engine`), whose module
docstring says what each step does, or by the same engine on MuJoCo Warp
(:mod:`sim.bodies.beetle_warp`), as the run option ``backend`` says (:mod:`sim.bodies.backends`).
One run is a batch of one.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sim import flags
from sim.bodies import beetle_engine, beetle_metrics, beetle_sketch, gait_analysis, torque_budget
from sim.bodies.beetle_body import JOINT_WORDS, JOINTS, LEGS, BeetleParams
from sim.bodies.beetle_engine import BeetleRun, Cell, OnFrame
from sim.bodies.controllers import PDMuscleController, TripodGait
from sim.bodies.terrain import TERRAINS, UnevenBoxes
from sim.bodies.timestep import mujoco_steps
from sim.bodies.backends import BeetleOptions, engine
from sim.contract import CellBatch, Live, ModelSpec, StimulusKind, measured_runs
from sim.joints.groups import MN_MM_IN_DYN_CM
from sim.joints.mtu import LENGTH_CONVENTIONS, SIGMA_READING
from sim.joints.stimuli import NoStimulus
from sim.params import Validated, check_flat, infos, param, pick, renamed
from sim.results import RunResult


def simulate(p: BeetleParams = BeetleParams(), gait=TripodGait(),
             controller: PDMuscleController = PDMuscleController(), duration: float = 10.0, *,
             terrain=None, eta_a: float = 100.0, record_every: int = 10, replay_fps: float | None = None,
             activation_profile=None, feti_eta_a: float | None = None,
             on_frame: OnFrame | None = None, budget: bool = True) -> BeetleRun:
    """One beetle for ``duration`` [s]: a batch of one of :func:`sim.bodies.beetle_engine.run`
    (see :class:`~sim.bodies.beetle_engine.Cell` for ``gait`` and ``activation_profile``), with
    its torque budget and self-contacts unless ``budget`` is false."""
    cell = Cell(body=p, gait=gait, controller=controller, terrain=terrain, eta_a=eta_a, feti_eta_a=feti_eta_a,
                profile=activation_profile)
    return beetle_engine.run([cell], duration, record_every=record_every, replay_fps=replay_fps,
                             on_frame=on_frame, budget=budget)[0]


# --- flat parameters (CLI, HTTP, sweeps) ---

MODES = ("free", "fixed")
DRIVES = ("pd", "profile", "sine")
LIMBS = ("feti", "cfe_feti")


#: Table 4.3's S_m unit -> dyn cm (the MuJoCo models are CGS).
S_M_UNITS = {"dyn_cm": 1.0, "mN_mm": MN_MM_IN_DYN_CM}


@dataclass(frozen=True, kw_only=True)
class BeetleSetup(Validated):
    """How a run is set up beyond the body, gait and controller: ground, body mode, drive and
    the MTUs' active stiffness-to-damping ratio."""

    terrain: str = param("flat", symbol="terrain", choices=tuple(TERRAINS),
                         doc="flat ground, or the uneven boxes of section 7.2.3 (terrain_* parameters)")
    mode: str = param("free", symbol="mode", choices=MODES,
                      doc="free: the body walks; fixed: the body is held (section 7.2.2)")
    drive: str = param("pd", symbol="drive", choices=DRIVES,
                       doc="pd: PD control of the gait targets; profile: the fixed-body optimiser's stored "
                           "activation profiles, open loop (sec. 7.2.2, Fig. 7.3); sine: open-loop anti-phase sines")
    limb: str = param("cfe_feti", symbol="limb", choices=LIMBS,
                      doc="joints an open-loop drive (profile, sine) moves (feti: the CFe is locked, Fig. 7.3C)")
    eta_a: float = param(100.0, symbol="η_a", lo=0.0, hi=1e5,
                         doc="active stiffness-to-damping ratio of every MTU (sec. 7: 100)")
    feti_eta_a: float | None = param(None, symbol="η_a,FeTi", lo=0.0, hi=1e5, kind="float", optional=True,
                                     doc="eta_a of the FeTi MTUs only (Fig. 7.3); null: eta_a")
    lmin_ratio: float = param(beetle_engine.LMIN_RATIO, symbol="L_min/L_0", lo=0.0, hi=1.0,
                              doc="shortest MTU length at full activation over L_0 (the thesis gives none; "
                                  "chosen by a one-parameter scan, docs/model.md)")
    length_convention: str = param("printed", symbol="L_m origin", choices=LENGTH_CONVENTIONS,
                                   doc="printed (the default by docs/model.md 7q's rule): sec. 4.6.1's L = cos θ, "
                                       "the angle measured so that the extensor extends; rest: MTU lengths from "
                                       "the rest length (7a)")
    S_m_unit: str = param("dyn_cm", symbol="[S_m]", choices=tuple(S_M_UNITS),
                          doc="unit of Table 4.3's torque scales S_m (printed without one): dyn cm, or mN mm "
                              "as Table 7.1 prints its joint values (10 dyn cm)")
    min_steady_strides: int = param(0, symbol="n_steady", unit="1", lo=0, hi=1000,
                                    doc="a walk lasts at least until its steady part (after the 2 s transient the "
                                        "gait metrics leave out) holds this many strides of f_hz (3 at 0.1 Hz: "
                                        "32.01 s; no change to a 10 s walk from 0.375 Hz on); 0: the duration as "
                                        "asked. The Fig. 7.6 maps set 3")
    replicate: int = param(0, symbol="replicate", lo=0, hi=10_000,
                           doc="0: the walk as specified; k > 0: its initial joint angles moved by "
                               "N(0, 1e-6 rad) seeded by k (a replicate of a chaotic walk)")


def sine_profile(f_hz: float, joints=(1, 2), amplitude: float = 1.0):
    """Open-loop anti-phase activations (offset sines, as in chapter 6) at the stride frequency
    on the given joints (0 ThC, 1 CFe, 2 FeTi), tripod-phased: an alternative drive of the
    Fig. 7.3 limb maps (the thesis drives them with its optimised profiles, drive="profile")."""
    from sim.bodies.controllers import TRIPOD_PHASE
    phases = np.array([TRIPOD_PHASE[leg] for leg in LEGS])

    def profile(t):
        x = np.sin(2 * np.pi * f_hz * t + phases)
        out = np.zeros((len(LEGS), 3, 2))
        for j in joints:
            out[:, j, 0] = 0.5 * amplitude * (1 - x)
            out[:, j, 1] = 0.5 * amplitude * (1 + x)
        return out
    return profile


def parameter_infos() -> dict:
    """Every parameter of a beetle run under its flat name: body, gait, controller, setup and
    the uneven terrain's as ``terrain_<name>``."""
    return {**infos(BeetleParams), **infos(TripodGait), **infos(PDMuscleController),
            **renamed(infos(UnevenBoxes), prefix="terrain_"), **infos(BeetleSetup)}


_DEFAULTS = {k: i.default for k, i in parameter_infos().items()}
#: Steps per record of a flat-parameter run (beetle_engine.run's default).
RECORD_EVERY = 10


@dataclass(frozen=True)
class FlatSetup:
    """The objects a flat parameter set makes (:func:`setup_flat`)."""

    body: BeetleParams
    gait: TripodGait
    controller: PDMuscleController
    terrain: UnevenBoxes | None
    setup: BeetleSetup


def setup_flat(values: dict) -> FlatSetup:
    """Body, gait, controller, terrain and setup from flat names (:func:`parameter_infos`)."""
    values = check_flat(values, parameter_infos(), "beetle")
    setup = BeetleSetup(**pick(values, BeetleSetup))
    open_loop = setup.drive != "pd"
    body = BeetleParams(**pick(values, BeetleParams), fixed_body=(setup.mode == "fixed"),
                        lock_thc=open_loop and setup.mode == "fixed", lock_cfe=open_loop and setup.limb == "feti")
    uneven = setup.terrain == "uneven"
    terrain = UnevenBoxes(**{k[8:]: v for k, v in values.items() if k.startswith("terrain_")}) if uneven else None
    gait = TripodGait(**pick(values, TripodGait))  # one gait for every ground, as in sec. 7.2.3
    return FlatSetup(body, gait, PDMuscleController(**pick(values, PDMuscleController)), terrain, setup)


def cell_of(values: dict) -> Cell:
    """The engine's cell of a flat parameter set (:func:`parameter_infos`)."""
    f = setup_flat(values)
    joints = (2,) if f.setup.limb == "feti" else (1, 2)
    if f.setup.drive == "sine":
        profile = sine_profile(f.gait.f_hz, joints=joints)
    elif f.setup.drive == "profile":
        from sim.bodies.fixed_body import profile_function, stored_profile
        # the profile fitted under this cell's length reading (sim.data.PROFILE_FILES)
        profile = profile_function(stored_profile(f.setup.length_convention).knots, f.gait.f_hz, joints=joints)
    else:
        profile = None
    return Cell(body=f.body, gait=f.gait, controller=f.controller, terrain=f.terrain, eta_a=f.setup.eta_a,
                feti_eta_a=f.setup.feti_eta_a, lmin_ratio=f.setup.lmin_ratio, profile=profile,
                printed=f.setup.length_convention == "printed", s_m_scale=S_M_UNITS[f.setup.S_m_unit],
                replicate=f.setup.replicate)


def walk_seconds(values: dict, duration: float) -> float:
    """How long a run of the flat parameters ``values`` asked for ``duration`` [s] lasts [s]: at
    least until its steady part (:func:`sim.bodies.gait_analysis.steady_state`) holds
    ``min_steady_strides`` strides of ``f_hz`` (no gait frequency, or 0 strides: ``duration``)."""
    # Read directly (with the declared defaults), not through setup_flat: a sweep asks this of
    # every cell, and the service of every task it costs.
    f_hz = float(values.get("f_hz", _DEFAULTS["f_hz"]))
    n = int(values.get("min_steady_strides", _DEFAULTS["min_steady_strides"]))
    if n <= 0 or f_hz <= 0:
        return float(duration)
    timestep = float(values.get("timestep", _DEFAULTS["timestep"]))
    record_s = RECORD_EVERY * timestep  # the metrics read records, every RECORD_EVERY steps
    return max(float(duration), gait_analysis.run_for_steady(n / f_hz, record_s))


def _run_by_duration(run_cells, values: list[dict], duration: float, **kw) -> list[BeetleRun]:
    """``run_cells(cells, seconds, **kw)`` (an engine) over ``values``, each cell for its
    :func:`walk_seconds`: cells of equal length as one batch (the engine steps a batch for one
    duration), the runs back in the order of ``values``."""
    seconds = [walk_seconds(v, duration) for v in values]
    out: list = [None] * len(values)
    for d in sorted(set(seconds)):
        idx = [i for i, s in enumerate(seconds) if s == d]
        for i, r in zip(idx, run_cells([cell_of(values[i]) for i in idx], d, **kw)):
            out[i] = r
    return out


def run_flat(values: dict, duration: float, *, replay_fps: float | None = None,
             on_frame: OnFrame | None = None,
             stop: Callable[[], bool] | None = None, backend: str = "cpu", budget: bool = True) -> BeetleRun:
    """A beetle run from flat names for exactly ``duration`` [s] on ``backend``
    (sim.bodies.backends); ``on_frame``, ``stop`` and ``budget`` as in
    :func:`sim.bodies.beetle_engine.run` (a single run records its torque budget and
    self-contacts by default). The requests, the live viewer and the sweeps ask
    :func:`walk_seconds` first."""
    return engine(backend)([cell_of(values)], duration, replay_fps=replay_fps, on_frame=on_frame, stop=stop,
                           budget=budget)[0]


def _simulate_cells(batch: CellBatch) -> list[BeetleRun]:
    """Every cell of a sweep task, each for its :func:`walk_seconds` (cells of one length in one
    batch), on the task's threads or on MuJoCo Warp's device; the torque budget and
    self-contacts are recorded only when the sweep measures a metric that needs them
    (:data:`sim.bodies.beetle_metrics.BUDGET_METRICS`, ``on_demand``: measured only when mapped;
    they cost one more forward pass per cell and record, docs/model.md §10)."""
    budget = any(m in beetle_metrics.BUDGET_METRICS for m in batch.metrics)
    return _run_by_duration(engine(batch.options.backend), [batch.cell(i) for i in range(batch.n)], batch.duration,
                            nthread=batch.nthread, budget=budget)


def _run(params: dict, stimulus, duration: float, options: BeetleOptions) -> RunResult:
    """The request layer's run: ``duration`` is already the walk's (ModelSpec.seconds)."""
    run = run_flat(params, duration, replay_fps=options.replay_fps, backend=options.backend)
    return run_result(run, params, options.backend)


def run_result(run: BeetleRun, params: dict, backend: str = "cpu") -> RunResult:
    """The service's result of a finished run made from the flat ``params`` on ``backend``
    (a simulation job's, and a live viewer run's once it ends)."""
    flag = flags.of_physics(bool(np.all(np.isfinite(run.path))), run.warnings)
    n = len(run.t)
    used = {**{k: i.default for k, i in parameter_infos().items()}, **params}
    return RunResult(model="beetle", time_unit="s", t=run.t, flag=flag, params=used,
                     mujoco_warnings=run.warnings, replay=run.replay, backend=backend,
                     joint_names=[f"{leg}_{j}" for leg in LEGS for j in JOINTS],
                     joint_deg=run.q_deg.reshape(n, -1), target_deg=run.target_deg.reshape(n, -1),
                     activation=run.activation.reshape(n, -1, 2),
                     joint_torque=run.mtu_torque.reshape(n, -1), torque_unit="dyn cm",
                     stance={leg: run.stance[:, i] for i, leg in enumerate(LEGS)}, path=run.path,
                     metrics=run.metrics,
                     torque_budget=None if run.budget is None else {k: v.reshape(n, -1) for k, v in run.budget.items()},
                     torque_budget_words=torque_budget.PART_WORDS)


#: Beetles per sweep task: one batch. Measured on 2 cores (docs/benchmarks.md, 64 cells of the
#: Fig. 7.6 map): 2 threads over 1 gave 1.64x at 8 beetles a batch, 1.67x at 16, 1.82x at 32
#: (MuJoCo's threads share the steps of a batch; few simulations balance badly); the time
#: outside MuJoCo is 5-6 % at each. More per task would only coarsen progress and what a
#: killed worker loses.
BEETLE_BATCH = 32


def _axis(name, start, stop, count, scale):
    return {"name": name, "start": start, "stop": stop, "count": count, "scale": scale}


#: The parameters the dashboard's live form offers (the rest take the clicked cell's values or
#: the defaults).
LIVE_FORM = ("f_hz", "S_mass", "terrain", "terrain_seed")


def stream(params: dict, duration: float, fps: float, on_geometry: Callable, on_frame: OnFrame) -> tuple:
    """A live run (:class:`sim.contract.Live`): checked flat ``params`` for ``duration`` [s];
    ``on_geometry`` gets a one-step replay (the static geometry and body names) before the first
    frame, ``on_frame(t [s], pos [cm], quat, stance)`` each replay frame at ``fps``. Returns (the
    run's JSON result, the replay's frame times [s], its debounced stance per frame)."""
    on_geometry(run_flat(params, 1e-3, replay_fps=fps).replay)
    run = run_flat(params, duration, replay_fps=fps, on_frame=on_frame)
    return run_result(run, params).to_json(), run.replay["t"], run.replay["stance"]


SPEC = ModelSpec(
    name="beetle", description="MuJoCo dung beetle, 6 legs x 3 joints, antagonistic MTUs under PD control, tripod "
                               "gait (sec. 4.7, 7)",
    kind="mujoco", time_unit="s", params=parameter_infos(), options=BeetleOptions, run=_run, build=setup_flat,
    stimulus_kinds={"none": StimulusKind.of(NoStimulus)}, default_stimulus={"kind": "none"}, default_duration=10.0,
    has_replay=True, body_word="beetle", metrics=beetle_metrics.METRICS, sweep_chunk=BEETLE_BATCH, run_seconds=walk_seconds,
    steps=mujoco_steps, step_params=("timestep",),
    run_cells=measured_runs(_simulate_cells, beetle_metrics.METRICS, beetle_sketch.sketch), batched=True, costly=True,
    # docs/benchmarks.md (`--beetle --json`): 64 walks of 10 s in batches of 32, 76.83 s on one
    # thread, 48.26 s on two [s per simulated s of one beetle]
    cell_cost_s={1: 76.83 / 640, 2: 48.26 / 640},
    part_names={f"{leg}_{j}": f"{leg} {JOINT_WORDS[j]}" for leg in LEGS for j in JOINTS},
    live=Live(form=LIVE_FORM, stream=stream), readings=(SIGMA_READING,),
    run_example={"params": {"f_hz": 1.2, "S_mass": 1, "terrain": "flat", "mode": "free"}, "duration": 2,
                 "options": {"replay_fps": 30}},
    sweep_example={"axes": [_axis("f_hz", 0.1, 10.0, 4, "log"), _axis("S_mass", 1.0, 20.0, 4, "linear")],
                   "metric": "forward_distance_cm", "stimulus": {"kind": "none"}, "duration": 4.0})


def run_records(cells: list[dict], duration: float, *, nthread: int = 1, backend: str = "cpu",
                budget: bool = True) -> list[dict]:
    """Everything each run reports (:func:`sim.bodies.beetle_metrics.record`, with the torque
    budget's shares and the self-contacts unless ``budget`` is false) and its MuJoCo warning
    count, one dict per flat parameter set, each for its :func:`walk_seconds` (one batch per
    length) on ``nthread`` threads (or on MuJoCo Warp's device, ``backend="warp"``)."""
    runs = _run_by_duration(engine(backend), cells, duration, nthread=nthread, budget=budget)
    return [{**r.metrics, "warnings": float(r.warnings)} for r in runs]
