"""What a download is called and what it holds: file names from a run's model and parameters
(never its id alone) and from a map's figure, metric and axes; a run's CSV with every series it
recorded, each with its unit; a map's CSV with its flags named; one zip of a run's JSON, CSV
and, where it has a replay, the standalone HTML replay (stdlib ``zipfile``, made here on
request)."""

from __future__ import annotations

import io
import json
import re
import zipfile

from sim.results import csv_header, csv_of

MAX_STEM = 80  # characters of a file name before its extension


def safe_stem(text: str) -> str:
    """``text`` as a file name: letters, digits, ``.``, ``_``, ``-``; the rest ``_``."""
    return re.sub(r"_+", "_", re.sub(r"[^A-Za-z0-9_.-]", "_", text)).strip("_.")[:MAX_STEM] or "download"


def run_stem(request: dict) -> str:
    """A run's file name: its model and the parameters its request gave (in its order), ``beetle_S_mass-3_f_hz-1.2``
    (numbers to 4 significant digits), then its stimulus kind when it has one."""
    params = request.get("params") or {}
    parts = [str(request.get("model") or "run")]
    for k, v in params.items():
        parts.append(f"{k}-{float(v):.4g}" if isinstance(v, (int, float)) and not isinstance(v, bool) else f"{k}-{v}")
    kind = (request.get("stimulus") or {}).get("kind")
    if kind and kind != "none":
        parts.append(str(kind))
    return safe_stem("_".join(parts))


def run_bundle(stem: str, result: dict, csv_text: str, replay_html: bytes | None) -> bytes:
    """The zip of one run: ``<stem>.json`` (the result), ``<stem>.csv`` and, when given,
    ``<stem>-replay.html``."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as z:
        z.writestr(f"{stem}.json", json.dumps(result, separators=(",", ":")))
        z.writestr(f"{stem}.csv", csv_text)
        if replay_html is not None:
            z.writestr(f"{stem}-replay.html", replay_html)
    return buf.getvalue()


def attachment(name: str) -> dict:
    return {"Content-Disposition": f'attachment; filename="{name}"'}


def _fmt(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "1" if v else "0"
    return f"{v:.9g}"


def run_csv(res: dict) -> str:
    """One row per sample of a JSON result (:meth:`sim.results.RunResult.to_json`), a header
    naming each column with its unit. A joint's columns are :func:`sim.results.csv_of`'s, then
    the deactivation rate g_a [1] where recorded; a beetle's are every series it recorded: per
    joint its angle and target [deg], flexor and extensor activation [1] and MTU-pair torque
    [``torque_unit``], then per leg its stance (1 in stance, 0 in swing) and the thorax path x,
    y, z [cm]. Both end with each joint's torque budget parts [``torque_unit``] where the run
    recorded one (``"R3_CFe budget gravity [dyn cm]"``; the one-joint locust: ``"budget ..."``)."""
    if "joint_deg" not in res and "torque_budget" not in res and "deactivation_rate" not in res:
        return csv_of(res)
    head = csv_header(res)
    cols: list[str] = []
    series: list = []  # per column, its samples

    def add(name: str, values) -> None:
        cols.append(name)
        series.append(values)

    tu = res.get("torque_unit") or "1"
    if "joint_deg" in res:
        add(head["t"], res["t"])
        names = res["joint_names"]
        for k, n in enumerate(names):
            add(f"{n} [deg]", [row[k] for row in res["joint_deg"]])
        if res.get("target_deg") is not None:
            for k, n in enumerate(names):
                add(f"{n} target [deg]", [row[k] for row in res["target_deg"]])
        if res.get("activation") is not None:
            for side, word in ((0, "flexor"), (1, "extensor")):
                for k, n in enumerate(names):
                    add(f"{n} {word} activation [1]", [row[k][side] for row in res["activation"]])
        if res.get("joint_torque") is not None:
            for k, n in enumerate(names):
                add(f"{n} MTU torque [{tu}]", [row[k] for row in res["joint_torque"]])
        for leg, flags in (res.get("stance") or {}).items():
            add(f"{leg} stance [1 = stance; 0 = swing]", flags)
        if res.get("path") is not None:
            for k, axis in enumerate("xyz"):
                add(f"thorax {axis} [cm]", [row[k] for row in res["path"]])
    else:
        names = [c for c in ("t", "theta_deg", "omega", "a_fl", "a_ext", "torque") if c in res]
        for c in names:
            add(head[c], res[c])
        if res.get("deactivation_rate") is not None:
            add("g_a [1]", res["deactivation_rate"])
        names = None
    for part, values in (res.get("torque_budget") or {}).items():
        if values and not isinstance(values[0], list):  # one joint, one value per sample
            values = [[v] for v in values]
        for k in range(len(values[0]) if values else 0):
            joint = f"{names[k]} " if names and len(values[0]) > 1 else ""
            add(f"{joint}budget {part} [{tu}]", [row[k] for row in values])
    rows = zip(*series)
    return "\n".join([",".join(cols)] + [",".join(_fmt(v) for v in r) for r in rows]) + "\n"


def map_stem(spec, figure: str | None) -> str:
    """A map's file name: its thesis figure (else its model), its metric and its axes,
    ``Fig7.6A_cfe_rmse_deg_over_f_hz_S_mass``, as the page names the map's images."""
    what = re.sub(r"\.\s*", "", figure, count=1) if figure else spec.model
    return safe_stem("_".join([what, spec.metric, "over", *(a.name for a in spec.axes)]))


def map_csv(result) -> str:
    """A sweep result's CSV (:meth:`sim.analysis.sweeps.result.SweepResult.to_csv`) with each
    cell's flag named beside its code: a column ``flag name`` (``ok``, ``unbounded``, ...; what
    each means: GET /api/models ``flags``)."""
    from sim.flags import FLAG_NAMES
    lines = result.to_csv().splitlines()
    at = lines[0].split(",").index("flag")
    out = []
    for i, line in enumerate(lines):
        cells = line.split(",")
        word = "flag name" if i == 0 else FLAG_NAMES.get(int(cells[at]), "unknown").split(":")[0]
        out.append(",".join([*cells[:at + 1], word, *cells[at + 1:]]))
    return "\n".join(out) + "\n"
