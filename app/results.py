"""Results of ``sim`` runs as compact bytes for the store (their JSON and CSV views are
:mod:`sim.results`)."""

from __future__ import annotations

import gzip
import io
import json

import numpy as np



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
