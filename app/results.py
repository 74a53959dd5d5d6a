"""Results of ``sim`` runs as JSON-ready data and as compact bytes for the store."""

from __future__ import annotations

import gzip
import io
import json

import numpy as np

from sim.joints.engine import FLAG_NAMES


def jsonable(x):
    """Lists and plain numbers; NaN and infinity become None (JSON has no NaN)."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        if x.dtype.kind == "f":
            return np.where(np.isfinite(x), x, None).tolist()
        return x.tolist()
    if isinstance(x, (np.floating, float)):
        return float(x) if np.isfinite(x) else None
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def simulation_json(out: dict) -> dict:
    """The API's view of a :func:`sim.models.run` result: angles in degrees, per-run flag."""
    flag = int(out["flags"])
    res = {"t": out["t"], "time_unit": out["time_unit"], "flags": flag,
           "flag_name": FLAG_NAMES.get(flag, "unknown").split(":")[0], "params": out["params"],
           "has_replay": out.get("replay") is not None}
    if "joint_deg" in out:  # the beetle: 18 joint angles per sample
        from sim.bodies.beetle_body import JOINTS, LEGS
        n = len(out["t"])
        res.update({"t_joint": out["t"], "joint_names": [f"{leg}_{j}" for leg in LEGS for j in JOINTS],
                    "joint_deg": out["joint_deg"].reshape(n, -1), "target_deg": out["target_deg"].reshape(n, -1),
                    "activation": out["activation"].reshape(n, -1, 2), "stance": out["stance"],
                    "path": out["path"], "metrics": out["metrics"],
                    "mujoco_warnings": out.get("mujoco_warnings", 0)})
        return jsonable(res)
    res.update({"theta_deg": np.degrees(out["theta"]), "omega": out["omega"], "a_fl": out["a_fl"],
                "a_ext": out["a_ext"]})
    if "torque" in out:
        res["torque"] = out["torque"]
        res["torque_unit"] = "dyn cm" if out["time_unit"] == "s" else "1 (scaled)"
    if "mujoco_warnings" in out:
        res["mujoco_warnings"] = out["mujoco_warnings"]
    return jsonable(res)


def pack_json(d: dict) -> bytes:
    return gzip.compress(json.dumps(d, separators=(",", ":")).encode(), compresslevel=1)


def unpack_json(b: bytes) -> dict:
    return json.loads(gzip.decompress(b))


def npz_bytes(arrays: dict) -> bytes:
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    return buf.getvalue()


def npz_load(b: bytes) -> dict:
    with np.load(io.BytesIO(b), allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


CSV_COLUMNS = ("t", "theta_deg", "omega", "a_fl", "a_ext", "torque")


def simulation_csv(res: dict) -> str:
    """One row per sample; the beetle's joint angles as one column per joint."""
    if "joint_deg" in res:
        cols = ["t"] + res["joint_names"]
        rows = ([t, *q] for t, q in zip(res["t"], res["joint_deg"]))
    else:
        cols = [c for c in CSV_COLUMNS if c in res]
        rows = zip(*(res[c] for c in cols))
    fmt = lambda v: "" if v is None else f"{v:.9g}"  # noqa: E731
    return "\n".join([",".join(cols)] + [",".join(fmt(v) for v in r) for r in rows]) + "\n"
