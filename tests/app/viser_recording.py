"""Read back what a standalone replay (app.viewer_scene.standalone_html) embeds: viser's scene
recording, as its client reads it (base64 in ``window.__VISER_EMBED_DATA__``; an 8-byte size,
then zstd of an 8-byte msgpack length, the msgpack and the binary buffers, as
``viser.infra.StateSerializer.serialize`` writes it), and the scene it describes at a time:
the initial camera and each node's position and orientation."""

from __future__ import annotations

import base64
import re
from dataclasses import dataclass, field

import msgspec
import numpy as np
import zstandard
from scipy.spatial.transform import Rotation

#: viser's default vertical field of view (``InitialCameraConfig.fov``), which the replay keeps.
VISER_FOV = np.radians(75.0)


def recorded_messages(page: str | bytes) -> list[tuple[float, dict]]:
    """The recording's messages, (time [s], message) in the order the client applies them."""
    text = page.decode() if isinstance(page, bytes) else page
    found = re.search(r'window\.__VISER_EMBED_DATA__="([^"]+)"', text)
    if found is None:
        raise ValueError("no embedded viser recording")
    raw = base64.b64decode(found.group(1))
    inner = zstandard.ZstdDecompressor().decompress(raw[8:], max_output_size=int.from_bytes(raw[:8], "little"))
    n = int.from_bytes(inner[:8], "little")
    return [(float(t), m) for t, m in msgspec.msgpack.decode(inner[8:8 + n])["messages"]]


@dataclass
class Scene:
    """The recorded scene at one time: the initial camera [cm] and, per node name, its last
    position [cm] and orientation (wxyz) set at or before that time (unset: the origin, identity)."""

    camera_position: np.ndarray | None = None
    camera_look_at: np.ndarray | None = None
    position: dict[str, np.ndarray] = field(default_factory=dict)
    wxyz: dict[str, np.ndarray] = field(default_factory=dict)
    moves: dict[str, int] = field(default_factory=dict)  # position updates per node after time 0

    def pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        return self.position.get(name, np.zeros(3)), self.wxyz.get(name, np.array([1.0, 0.0, 0.0, 0.0]))


def scene_at(messages: list[tuple[float, dict]], time: float) -> Scene:
    s = Scene()
    for t, m in messages:
        if t > time + 1e-9:
            break
        kind = m.get("type")
        if kind == "SetCameraPositionMessage":
            s.camera_position = np.asarray(m["position"], dtype=float)
        elif kind == "SetCameraLookAtMessage":
            s.camera_look_at = np.asarray(m["look_at"], dtype=float)
        elif kind == "SetPositionMessage":
            s.position[m["name"]] = np.asarray(m["position"], dtype=float)
            if t > 0:
                s.moves[m["name"]] = s.moves.get(m["name"], 0) + 1
        elif kind == "SetOrientationMessage":
            s.wxyz[m["name"]] = np.asarray(m["wxyz"], dtype=float)
        elif "props" in m and "name" in m:  # a node's creation carries its starting pose, if any
            props = m["props"]
            if "position" in props:
                s.position[m["name"]] = np.asarray(props["position"], dtype=float)
            if "wxyz" in props:
                s.wxyz[m["name"]] = np.asarray(props["wxyz"], dtype=float)
    return s


def look_at_wxyz(position, look_at, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """A camera's orientation (wxyz, viser's convention: +z forward, +y down) at ``position``
    looking at ``look_at`` with ``up`` up, as viser's client orients it."""
    forward = np.asarray(look_at, dtype=float) - np.asarray(position, dtype=float)
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, np.asarray(up, dtype=float))
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    x, y, z, w = Rotation.from_matrix(np.stack([right, down, forward], axis=1)).as_quat()
    return np.array([w, x, y, z])
