"""What a download is called and what a run's bundle holds: file names from a run's model and
parameters (never its id alone), and one zip of a run's JSON, CSV and, where it has a replay,
the standalone HTML replay (stdlib ``zipfile``, made here on request)."""

from __future__ import annotations

import io
import json
import re
import zipfile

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
