"""The beetle engine on MuJoCo Warp (backend "warp"): the cells of a batch as worlds of one
Warp model, on a GPU, or on Warp's CPU device where there is none.

The contract is :func:`sim.bodies.beetle_engine.run`'s: the same cells, compiled to the same
MuJoCo models, give the same :class:`~sim.bodies.beetle_engine.BeetleRun` records, so sweeps,
map clicks and the service use either engine unchanged. How:

* cells are grouped as the CPU engine groups them (models of equal sizes and time step), and
  further by every model field MuJoCo Warp cannot give per world; each group is one Warp
  model whose fields that differ between its cells (masses and inertias, damping, stiffness,
  armature, terrain boxes, ...) are per-world arrays (Warp's batched model fields), and each
  world's static geom poses are its own cell's (MuJoCo Warp poses static geoms only once);
* per step one kernel (:mod:`sim.bodies.beetle_warp_control`) over (worlds x 18) writes
  ``ctrl`` and the per-world joint damping and marks stance from the touch sensors, then
  ``mujoco_warp.step``; on a CUDA device the steps between two records run as one captured
  graph;
* every ``record_every`` steps the recorded quantities are copied back to the host and
  recorded by the CPU engine's own recorder (same metrics, same debounce).

Differences, each stated in docs/model.md: the physics is float32 (MuJoCo Warp) and on a GPU
not bit-deterministic; ``warnings`` counts record intervals in which a world overflowed its
contact or constraint buffers or its state was not finite (C MuJoCo counts its own warnings);
``mujoco_s`` is the wall time of the whole stepping loop (kernel launches are asynchronous).
Tested on Warp's CPU device only (tests/sim/bodies/test_beetle_warp.py): the CUDA-graph path
has not yet run on a GPU.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import time
from typing import Callable, Sequence

from sim.lazy import mujoco  # loaded when a model is first built or run (sim.lazy)
import numpy as np

from sim.bodies.beetle_body import LEGS, compile_model, total_mass
from sim.bodies.beetle_engine import (_PHASES, N_J, REPLICATE_SIGMA_RAD, STANCE_FRACTION, BeetleRun, Cell, OnFrame,
                                      RunCancelled, _per_cell_controls, _prescribed, _Recorder, _signature,
                                      live_stance)
from sim.bodies.torque_budget import Probe
from sim.data.thesis import G_CGS
from sim.params import ParameterError

#: Contacts per world the Warp data holds: more than the beetle's 20 geoms ever make on the
#: ground (a contact between a capsule and a box is up to 2 points); elliptic cones of condim 6
#: take 6 constraint rows each, and each of the 18 joints up to 2 limit rows.
NCONMAX_PER_GEOM = 4
JOINT_LIMIT_ROWS = 2


def _warp():
    import warp as wp
    wp.config.log_level = wp.LOG_WARNING  # not a line per kernel module loaded
    import mujoco_warp as mjw
    from sim.bodies import beetle_warp_control
    return wp, mjw, beetle_warp_control


def device_name(device: str | None = None) -> str:
    """The Warp device a run uses: ``device``, else Warp's preferred one (a CUDA GPU if there is one)."""
    wp, _, _ = _warp()
    return str(wp.get_device(device) if device else wp.get_preferred_device())


def _batched_fields(mjw) -> tuple[list[str], list[str]]:
    """Model and Option fields that MuJoCo Warp allows per world (leading dimension ``*``)."""
    from mujoco_warp._src import types
    from mujoco_warp._src.warp_util import is_array_spec

    def per_world(cls):
        return [f.name for f in dataclasses.fields(cls)
                if is_array_spec(f.type) and tuple(getattr(f.type, "shape", ()))[:1] == ("*",)]
    return per_world(types.Model), per_world(types.Option)


def _shared_digest(m: mujoco.MjModel, model_fields: list[str], option_fields: list[str]) -> str:
    """A digest of every model field that one Warp model must share across its worlds."""
    from mujoco_warp._src import types
    h = hashlib.sha256()
    for f in dataclasses.fields(types.Model):
        v = getattr(m, f.name, None)
        if f.name not in model_fields and isinstance(v, np.ndarray):
            h.update(f.name.encode() + np.ascontiguousarray(v).tobytes())
    for f in dataclasses.fields(types.Option):
        v = getattr(m.opt, f.name, None)
        if f.name not in option_fields and v is not None:
            h.update(f.name.encode() + np.asarray(v).tobytes())
    return h.hexdigest()


def _per_world(wp, holder, name: str, values: list[np.ndarray], n: int) -> None:
    """Give ``holder.name`` (an (1, ...) Warp array) one row per world from the cells' values,
    if they differ; refuses a field that put_model does not copy as it is."""
    if all(np.array_equal(v, values[0], equal_nan=True) for v in values[1:]):
        return
    arr = getattr(holder, name)
    tail = arr.shape[1:] + tuple(getattr(arr.dtype, "_shape_", ()))
    stacked = np.stack([np.asarray(v, dtype=np.float64).reshape(tail) for v in values])
    if not np.allclose(arr.numpy().reshape((1, *tail))[0], stacked[0], rtol=1e-6, atol=1e-9):
        raise NotImplementedError(f"model field {name} differs between the cells but put_model transforms it")
    new = wp.array(stacked.astype(arr.numpy().dtype), dtype=arr.dtype,
                   shape=(n, *arr.shape[1:]), device=arr.device)
    new._is_batched = True
    setattr(holder, name, new)


def run(cells: Sequence[Cell], duration: float, *, record_every: int = 10, replay_fps: float | None = None,
        on_frame: OnFrame | None = None, nthread: int = 1,
        stop: Callable[[], bool] | None = None, device: str | None = None,
        budget: bool = False) -> list[BeetleRun]:
    """:func:`sim.bodies.beetle_engine.run` on MuJoCo Warp; ``nthread`` is unused (a device
    runs every world at once); ``device`` a Warp device ("cpu", "cuda:0"; default Warp's
    preferred one); ``budget``: the torque budget and self-contacts, by the CPU engine's own
    probe (:class:`sim.bodies.torque_budget.Probe`: C MuJoCo's float64 forward pass of each
    world's state, copied to the host at each record)."""
    if not (math.isfinite(duration) and duration > 0):
        raise ParameterError("duration", "must be a positive finite number [s]")
    if not cells:
        return []
    wp, mjw, _ = _warp()
    model_fields, option_fields = _batched_fields(mjw)
    models = [compile_model(c.body, c.terrain) for c in cells]
    groups: dict[tuple, list[int]] = {}
    for i, m in enumerate(models):
        groups.setdefault((_signature(m), _shared_digest(m, model_fields, option_fields)), []).append(i)
    out: list[BeetleRun | None] = [None] * len(cells)
    dev = wp.get_device(device) if device else wp.get_preferred_device()
    with wp.ScopedDevice(dev):
        for idx in groups.values():
            runs = _run_group([cells[i] for i in idx], [models[i] for i in idx], duration, record_every,
                              replay_fps, on_frame if idx[0] == 0 else None, stop, (model_fields, option_fields),
                              budget)
            for i, r in zip(idx, runs):
                out[i] = r
    return out


def _put(wp, mjw, models, fields, qpos0: np.ndarray):
    """The Warp model of a group (per-world fields where the cells differ) and its data with
    each world's initial positions, forward-computed."""
    m = models[0]
    N = len(models)
    wm = mjw.put_model(m)
    model_fields, option_fields = fields
    for name in model_fields:
        values = [getattr(mm, name, None) for mm in models]
        if isinstance(values[0], np.ndarray) and values[0].size:
            _per_world(wp, wm, name, values, N)
    for name in option_fields:
        values = [getattr(mm.opt, name, None) for mm in models]
        if values[0] is not None:
            _per_world(wp, wm.opt, name, [np.asarray(v) for v in values], N)
    nconmax = NCONMAX_PER_GEOM * m.ngeom
    njmax = 6 * nconmax + JOINT_LIMIT_ROWS * m.njnt
    wd = mjw.put_data(m, mujoco.MjData(m), nworld=N, nconmax=nconmax, njmax=njmax)
    wd.qpos.assign(qpos0.astype(np.float32))
    # MuJoCo Warp poses the static geoms (the ground, the boxes of uneven terrain) once, from the
    # data it was given, and never again: each world gets its own cell's, from C MuJoCo.
    xpos, xquat = np.zeros((N, m.ngeom, 3)), np.zeros((N, m.ngeom, 4))
    for b, mm in enumerate(models):
        dd = mujoco.MjData(mm)
        mujoco.mj_kinematics(mm, dd)
        xpos[b] = dd.geom_xpos
        for g in range(mm.ngeom):
            mujoco.mju_mat2Quat(xquat[b, g], dd.geom_xmat[g])
    wd.geom_xpos.assign(xpos.astype(np.float32))
    wd.geom_xquat.assign(xquat.astype(np.float32))
    mjw.forward(wm, wd)
    return wm, wd


def _run_group(cells, models, duration, record_every, replay_fps, on_frame, stop, fields,
               budget: bool = False) -> list[BeetleRun]:
    wp, mjw, k = _warp()
    m = models[0]
    N = len(cells)
    jids = np.array([m.joint(f"{leg}_{j}").id for leg in LEGS for j in ("ThC", "CFe", "FeTi")])
    qadr = m.jnt_qposadr[jids].astype(np.int32)
    vadr = m.jnt_dofadr[jids].astype(np.int32)
    aids = np.array([m.actuator(f"{leg}_{j}").id for leg in LEGS for j in ("ThC", "CFe", "FeTi")], dtype=np.int32)
    damping0 = np.stack([mm.dof_damping for mm in models])
    beta0 = np.ascontiguousarray(damping0[:, vadr])
    h = float(m.opt.timestep)
    qpos0 = np.stack([mm.qpos0 for mm in models]).astype(np.float64)
    for b, cell in enumerate(cells):  # replicates, as beetle_engine._perturb
        if cell.replicate > 0:
            qpos0[b, qadr] += np.random.default_rng(cell.replicate).normal(0.0, REPLICATE_SIGMA_RAD, len(qadr))
    wm, wd = _put(wp, mjw, models, fields, qpos0)
    wm.dof_damping = wp.array(damping0.astype(np.float32), dtype=wp.float32)
    wm.dof_damping._is_batched = True
    c = _per_cell_controls(cells, h)
    n = int(round(duration / h))
    prof_all = _prescribed(cells, c["mode"], n, h)
    chunk = record_every if len(prof_all) > 1 else 1
    touch_adr = np.array([m.sensor(f"{leg}_touch").adr[0] for leg in LEGS], dtype=np.int32)
    threshold = np.array([STANCE_FRACTION * total_mass(cell.body) * G_CGS for cell in cells])
    f64, i32 = wp.float64, wp.int32
    a = {"gait": wp.array(c["gait"], dtype=f64), "phases": wp.array(_PHASES.astype(np.float64), dtype=f64),
         "mode": wp.array(c["mode"].astype(np.int32), dtype=i32), "kp": wp.array(c["kp"], dtype=f64),
         "kd": wp.array(c["kd"], dtype=f64), "a0": wp.array(c["a0"], dtype=f64), "w": wp.array(c["w"], dtype=f64),
         "eta": wp.array(c["eta"], dtype=f64), "lmin": wp.array(c["lmin"], dtype=f64),
         "S": wp.array(c["S"], dtype=f64), "printed": wp.array(c["printed"].astype(np.int32), dtype=i32),
         "beta0": wp.array(beta0, dtype=f64), "threshold": wp.array(threshold, dtype=f64)}
    step, prof_base = wp.zeros(1, dtype=i32), wp.zeros(1, dtype=i32)
    prof = wp.zeros((chunk, N, N_J, 2), dtype=f64)
    act, target = wp.zeros((N, 2, N_J), dtype=f64), wp.zeros((N, N_J), dtype=f64)
    touching = wp.zeros((N, len(LEGS)), dtype=i32)
    mtu = wp.zeros((N, N_J), dtype=f64)
    inputs = [step, prof_base, h, wd.qpos, wd.qvel, wd.sensordata, wp.array(qadr, dtype=i32),
              wp.array(vadr, dtype=i32), wp.array(aids, dtype=i32), wp.array(touch_adr, dtype=i32), a["gait"],
              a["phases"], a["mode"], prof, a["kp"], a["kd"], a["a0"], a["w"], a["eta"], a["lmin"], a["S"],
              a["printed"], a["beta0"], a["threshold"], act, target, wd.ctrl, wm.dof_damping, touching, mtu]

    def load_prof(first: int) -> None:
        """The prescribed values of steps ``first`` .. ``first + chunk - 1`` onto the device."""
        if len(prof_all) == 1:
            return
        part = prof_all[first:first + chunk]
        buf = np.zeros((chunk, N, N_J, 2))
        buf[:len(part)] = part
        prof.assign(buf)
        prof_base.assign(np.array([first], dtype=np.int32))

    def control() -> None:
        wp.launch(k.control, dim=(N, N_J), inputs=inputs)

    def advance() -> None:
        mjw.step(wm, wd)
        wp.launch(k.advance, dim=1, inputs=[step])
        control()

    rec = _Recorder(N, n, record_every)
    probe = Probe(models, vadr, beta0, rec.nrec) if budget else None
    thorax, abdomen = m.body("thorax").id, m.body("abdomen").id
    warnings = np.zeros(N, dtype=np.int64)
    frames = []
    stride = max(1, int(round(1.0 / (replay_fps * h)))) if replay_fps else 0
    d0 = mujoco.MjData(m) if stride else None
    graph = None

    def record(i: int) -> None:
        xquat = wd.xquat.numpy()
        xmat = np.zeros((N, m.nbody, 9))
        for b in range(N):
            mujoco.mju_quat2Mat(xmat[b, thorax], xquat[b, thorax].astype(np.float64))
        qpos = wd.qpos.numpy().astype(np.float64)
        rec.touching[:] = touching.numpy() != 0
        touching.zero_()
        if probe is not None:
            f64 = np.float64
            probe.record(rec.k, qpos, wd.qvel.numpy().astype(f64), wd.ctrl.numpy().astype(f64),
                         wm.dof_damping.numpy().astype(f64), mtu.numpy(), np.full(N, i * h))
        rec.record(i * h, np.degrees(qpos[:, qadr]), np.degrees(target.numpy()), act.numpy(), mtu.numpy(),
                   wd.xipos.numpy().astype(np.float64), xmat, thorax, abdomen)
        warnings[:] += (wd.overflow.numpy() != 0) | ~np.all(np.isfinite(qpos), axis=1)
        wd.overflow.zero_()

    def frame(i: int) -> None:
        d0.qpos[:] = wd.qpos.numpy()[0]
        mujoco.mj_kinematics(m, d0)
        frames.append((i * h, d0.xpos[1:].copy(), d0.xquat[1:].copy()))
        if on_frame is not None:
            on_frame(*frames[-1], live_stance(rec))

    t_start = time.perf_counter()
    load_prof(0)
    control()
    record(0)
    if stride:
        frame(0)
    i = 0
    while i < n:
        if stop is not None and stop():
            raise RunCancelled()
        steps = min(record_every - i % record_every, n - i)
        load_prof(i + 1)
        if stride:  # a replay: one step at a time, for its frames
            for _ in range(steps):
                advance()
                i += 1
                if i % stride == 0:
                    frame(i)
        elif wp.get_device().is_cuda and steps == record_every and i > 0:  # the first segment loads the kernels
            if graph is None:
                with wp.ScopedCapture() as capture:
                    for _ in range(steps):
                        advance()
                graph = capture.graph
            wp.capture_launch(graph)
            i += steps
        else:
            for _ in range(steps):
                advance()
            i += steps
        if i % record_every == 0:
            record(i)
    wp.synchronize()
    loop_s = time.perf_counter() - t_start
    return rec.runs(cells, m, h, record_every, warnings, frames, stride, loop_s, probe)
