"""Replays of MuJoCo runs: the static geometry once, then per frame the poses of the moving
bodies (positions in cm, quaternions wxyz, as MuJoCo and viser both use), saved as .npz of
float32 arrays. Viewers (app.viewer) read nothing else."""

from __future__ import annotations

from dataclasses import dataclass

from sim.lazy import mujoco  # loaded when a model is first built or run (sim.lazy)
import numpy as np

from sim.params import Validated, param


@dataclass(frozen=True, kw_only=True)
class ReplayOptions(Validated):
    """What a MuJoCo run records besides its trajectories."""

    replay_fps: float | None = param(None, symbol="fps", unit="1/s", lo=0.0, lo_open=True, hi=120.0,
                                     kind="float", optional=True,
                                     doc="record a replay at this frame rate; null: no replay")


def static_geometry(m: mujoco.MjModel) -> dict:
    """Every geom once: type name, size, body, local pos and wxyz quat, rgba (for viewers)."""
    types = [mujoco.mjtGeom(int(t)).name.replace("mjGEOM_", "").lower() for t in m.geom_type]
    return {"geom_type": np.array(types), "geom_size": m.geom_size.astype(np.float32),
            "geom_body": m.geom_bodyid.astype(np.int16), "geom_pos": m.geom_pos.astype(np.float32),
            "geom_quat": m.geom_quat.astype(np.float32), "geom_rgba": m.geom_rgba.astype(np.float32),
            "body_names": np.array([m.body(i).name for i in range(m.nbody)])}


def body_replay(m: mujoco.MjModel, frames) -> dict:
    """A replay of every moving body from ``frames`` [(t [s], pos (nb, 3) [cm], quat (nb, 4) wxyz)]."""
    t = np.array([f[0] for f in frames], dtype=np.float32)
    return {**static_geometry(m), "fps": np.float32(1.0 / np.median(np.diff(t))) if len(t) > 1 else np.float32(0),
            "t": t, "body": np.array([m.body(i).name for i in range(1, m.nbody)]),
            "pos": np.stack([f[1] for f in frames]).astype(np.float32),
            "quat": np.stack([f[2] for f in frames]).astype(np.float32)}


def save_replay(replay: dict, path: str) -> None:
    """Write a replay (static geometry once, then per frame body poses and the angle) as a
    compressed .npz of float32 arrays."""
    np.savez_compressed(path, **replay)


def load_replay(path: str) -> dict:
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}
