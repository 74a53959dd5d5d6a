"""Replays (sim.bodies.locust / sim.bodies.beetle) as viser scenes: geometry, poses at a time, camera, and
the standalone offline HTML replay.

A replay holds every geom once (``geom_type``, ``geom_size``, ``geom_body``, ``geom_pos``,
``geom_quat`` wxyz local to the body, ``geom_rgba``, ``body_names``) and, per frame, ``t`` [s],
``pos`` (n, nb, 3) [cm] and ``quat`` (n, nb, 4) wxyz of the moving bodies named in ``body``.
The scene is in the replay's units (cm), z up. One viser frame per moving body carries its
geoms as static children; geoms of bodies that do not move sit in the world frame (the
replays place those bodies at the origin).
"""

from __future__ import annotations

import html
import re
from collections.abc import Mapping

import numpy as np

ROOT = "/replay"
GEOMETRY_KEYS = ("geom_type", "geom_size", "geom_body", "geom_pos", "geom_quat", "geom_rgba", "body_names")
FRAME_KEYS = ("t", "body", "pos", "quat")


def check_replay(replay: Mapping) -> None:
    """Raise ValueError unless ``replay`` has the geometry and frame arrays a viewer needs."""
    missing = [k for k in (*GEOMETRY_KEYS, *FRAME_KEYS) if k not in replay]
    if missing:
        raise ValueError(f"replay lacks {', '.join(missing)}")
    n, nb = len(replay["t"]), len(replay["body"])
    if n == 0:
        raise ValueError("replay has no frames")
    if np.shape(replay["pos"]) != (n, nb, 3) or np.shape(replay["quat"]) != (n, nb, 4):
        raise ValueError("replay pos/quat do not match t and body")
    ng = len(replay["geom_type"])
    for k, width in (("geom_size", 3), ("geom_pos", 3), ("geom_quat", 4), ("geom_rgba", 4)):
        if np.shape(replay[k]) != (ng, width):
            raise ValueError(f"replay {k} must be ({ng}, {width})")
    if ng and (np.min(replay["geom_body"]) < 0 or np.max(replay["geom_body"]) >= len(replay["body_names"])):
        raise ValueError("replay geom_body out of range")


def _node(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]", "_", str(name)) or "_"


def body_node(body: str, root: str = ROOT) -> str:
    """The scene node of a moving body's frame under ``root``."""
    return f"{root}/{_node(body)}"


def _rgb(rgba) -> tuple[tuple[int, int, int], float | None]:
    """viser colour and opacity of a MuJoCo rgba (0..1); fully transparent geoms stay faintly
    visible rather than vanish."""
    r, g, b, a = (float(x) for x in rgba)
    rgb = tuple(int(round(255 * min(max(c, 0.0), 1.0))) for c in (r, g, b))
    return rgb, (None if a >= 0.999 else max(a, 0.15))


def _capsule(radius: float, half_length: float):
    import trimesh
    # trimesh's capsule is centred on the origin along z, as MuJoCo's is.
    mesh = trimesh.creation.capsule(height=2.0 * half_length, radius=radius, count=[16, 16])
    return np.asarray(mesh.vertices, dtype=np.float32), np.asarray(mesh.faces, dtype=np.uint32)


def _cylinder(radius: float, half_length: float):
    import trimesh
    mesh = trimesh.creation.cylinder(radius=radius, height=2.0 * half_length, sections=24)
    return np.asarray(mesh.vertices, dtype=np.float32), np.asarray(mesh.faces, dtype=np.uint32)


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vector ``v`` by the unit quaternion ``q`` (wxyz)."""
    w, u = q[0], q[1:]
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def scene_extent(replay: Mapping) -> tuple[np.ndarray, float]:
    """Centre [cm] and size [cm] of the non-plane geoms in the first frame."""
    moving = {str(b): j for j, b in enumerate(replay["body"])}
    names = [str(b) for b in replay["body_names"]]
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for i, typ in enumerate(replay["geom_type"]):
        if str(typ) == "plane":
            continue
        local = np.asarray(replay["geom_pos"][i], dtype=float)
        j = moving.get(names[int(replay["geom_body"][i])])
        centre = local if j is None else (np.asarray(replay["pos"][0][j], dtype=float)
                                          + _rotate(np.asarray(replay["quat"][0][j], dtype=float), local))
        s = np.asarray(replay["geom_size"][i], dtype=float)
        reach = s[0] + s[1] if str(typ) in ("capsule", "cylinder") else float(np.max(s))
        lo, hi = np.minimum(lo, centre - reach), np.maximum(hi, centre + reach)
    if not np.all(np.isfinite(lo)):
        return np.zeros(3), 1.0
    return (lo + hi) / 2, max(float(np.max(hi - lo)), 0.1)


def build_scene(scene, replay: Mapping, root: str = ROOT) -> dict:
    """Add ``replay``'s geometry to a viser ``scene`` under ``root``; returns the frame handle
    of each moving body by name (posed at the first frame)."""
    check_replay(replay)
    names = [str(b) for b in replay["body_names"]]
    moving = [str(b) for b in replay["body"]]
    pos0, quat0 = np.asarray(replay["pos"][0], dtype=float), np.asarray(replay["quat"][0], dtype=float)
    handles = {b: scene.add_frame(body_node(b, root), show_axes=False, position=pos0[j], wxyz=quat0[j])
               for j, b in enumerate(moving)}
    scene.add_frame(f"{root}/static", show_axes=False)
    _, size = scene_extent(replay)
    for i, typ in enumerate(str(x) for x in replay["geom_type"]):
        body = names[int(replay["geom_body"][i])]
        parent = body_node(body, root) if body in handles else f"{root}/static"
        name = f"{parent}/g{i}_{typ}"
        s = [float(x) for x in replay["geom_size"][i]]
        pose = {"position": np.asarray(replay["geom_pos"][i], dtype=float),
                "wxyz": np.asarray(replay["geom_quat"][i], dtype=float)}
        color, opacity = _rgb(replay["geom_rgba"][i])
        if typ == "capsule":
            v, f = _capsule(s[0], s[1])
            scene.add_mesh_simple(name, v, f, color=color, opacity=opacity, **pose)
        elif typ == "cylinder":
            v, f = _cylinder(s[0], s[1])
            scene.add_mesh_simple(name, v, f, color=color, opacity=opacity, **pose)
        elif typ == "ellipsoid":
            scene.add_icosphere(name, radius=1.0, color=color, opacity=opacity, subdivisions=3,
                                scale=(s[0], s[1], s[2]), **pose)
        elif typ == "sphere":
            scene.add_icosphere(name, radius=s[0], color=color, opacity=opacity, subdivisions=3, **pose)
        elif typ == "box":
            scene.add_box(name, color=color, opacity=opacity, dimensions=(2 * s[0], 2 * s[1], 2 * s[2]), **pose)
        elif typ == "plane":
            # MuJoCo plane size 0 means infinite: draw a grid a few scene sizes wide.
            w = 2 * s[0] if s[0] > 0 else 8 * size
            h = 2 * s[1] if s[1] > 0 else 8 * size
            cell = float(10.0 ** np.floor(np.log10(max(size, 1e-3))))  # 1 cm for an insect
            scene.add_grid(name, width=w, height=h, plane="xy", cell_size=cell, section_size=10 * cell,
                           cell_color=(190, 190, 190), section_color=(120, 120, 120),
                           plane_opacity=0.0, **pose)
        # other geom types (mesh, hfield) are not in our models' replays
    return handles


def _axes(q: np.ndarray) -> np.ndarray:
    """The rotation matrix of the unit quaternion ``q`` (wxyz): columns are the local axes."""
    return np.stack([_rotate(q, e) for e in np.eye(3)], axis=1)


def body_points(replay: Mapping, pos: np.ndarray, quat: np.ndarray) -> np.ndarray:
    """World points [cm] that bound the moving bodies' geoms at the poses ``pos`` (nb, 3),
    ``quat`` (nb, 4): each geom's centre moved along its local axes by its reach (a capsule's
    half length plus radius along z, its radius across; a box's half extents; an ellipsoid's
    radii). Static geoms (the ground, terrain blocks) are left out."""
    moving = {str(b): j for j, b in enumerate(replay["body"])}
    names = [str(b) for b in replay["body_names"]]
    out = []
    for i, typ in enumerate(str(x) for x in replay["geom_type"]):
        j = moving.get(names[int(replay["geom_body"][i])])
        if j is None or typ == "plane":
            continue
        s = np.asarray(replay["geom_size"][i], dtype=float)
        reach = {"capsule": (s[0], s[0], s[0] + s[1]), "cylinder": (s[0], s[0], s[1]),
                 "sphere": (s[0], s[0], s[0])}.get(typ, tuple(s))
        q_body = np.asarray(quat[j], dtype=float)
        centre = np.asarray(pos[j], dtype=float) + _rotate(q_body, np.asarray(replay["geom_pos"][i], dtype=float))
        axes = _axes(q_body) @ _axes(np.asarray(replay["geom_quat"][i], dtype=float))
        for k in range(3):
            out += [centre + reach[k] * axes[:, k], centre - reach[k] * axes[:, k]]
    return np.array(out) if out else np.zeros((1, 3))


#: Where the framing camera looks from: behind-left of the walking direction (+x) and above.
VIEW_DIRECTION = np.array([0.55, -1.0, 0.6]) / np.linalg.norm([0.55, -1.0, 0.6])
#: Distance of the framing camera over the bodies' largest extent: with viser's vertical field
#: of view (75 deg) the beetle then fills about a third of the view's height (tests check at
#: least a sixth at t = 0 and, following, at the end of a walk).
FRAME_DISTANCE = 1.3


def frame_camera(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A camera position and look-at point [cm] that frame ``points`` (:func:`body_points`)."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre, size = (lo + hi) / 2, max(float(np.max(hi - lo)), 0.1)
    return centre + FRAME_DISTANCE * size * VIEW_DIRECTION, centre


def projected_height(points: np.ndarray, position, wxyz, fov: float) -> float:
    """The fraction of a camera's view height that ``points`` span: a pinhole camera at
    ``position`` [cm] with orientation ``wxyz`` (viser's convention: P_world = R p_camera + t,
    +z forward, +y down) and vertical field of view ``fov`` [rad]. 0 when a point is behind
    the camera."""
    R = _axes(np.asarray(wxyz, dtype=float))
    cam = (np.asarray(points, dtype=float) - np.asarray(position, dtype=float)) @ R
    if np.any(cam[:, 2] <= 0):
        return 0.0
    y = cam[:, 1] / cam[:, 2]
    return float((y.max() - y.min()) / (2.0 * np.tan(fov / 2.0)))


def stance_feet(replay: Mapping) -> list[tuple[str, np.ndarray, float]]:
    """Per leg of ``replay["stance_body"]`` (when the replay marks stance): the body, the foot's
    position in that body's frame [cm] (the end of its capsule farthest from the body's origin,
    where the joint is) and the capsule's radius [cm]."""
    if "stance_body" not in replay or "stance" not in replay:
        return []
    names = [str(b) for b in replay["body_names"]]
    out = []
    for body in (str(b) for b in replay["stance_body"]):
        foot, radius = None, 0.0
        for i, typ in enumerate(str(x) for x in replay["geom_type"]):
            if typ != "capsule" or names[int(replay["geom_body"][i])] != body:
                continue
            s = replay["geom_size"][i]
            c = np.asarray(replay["geom_pos"][i], dtype=float)
            half = _rotate(np.asarray(replay["geom_quat"][i], dtype=float), np.array([0.0, 0.0, float(s[1])]))
            foot = max((c + half, c - half), key=lambda p: float(np.linalg.norm(p)))
            radius = float(s[0])
        if foot is not None:
            out.append((body, foot, radius))
    return out


def follow_anchor(root_pos, z: float) -> np.ndarray:
    """The point [cm] a following camera keeps its offset from: the root body's (the first
    moving body's, the thorax's) x and y at the height ``z`` [cm] it was framed at, so that
    the camera does not bob with each step. The live viewer and the offline replay follow by it."""
    return np.array([float(root_pos[0]), float(root_pos[1]), float(z)])


def pose_at(t: np.ndarray, pos: np.ndarray, quat: np.ndarray, time: float) -> tuple[int, np.ndarray, np.ndarray]:
    """Frame index at or before ``time`` [s] and the body poses interpolated to ``time``
    (linear in position, normalised linear in quaternion, which for 30 frames/s is as good as
    slerp). Exactly the recorded pose at a frame's time."""
    n = len(t)
    if n == 1 or time <= t[0]:
        return 0, pos[0], quat[0]
    if time >= t[n - 1]:
        return n - 1, pos[n - 1], quat[n - 1]
    i = int(np.searchsorted(t, time, side="right")) - 1
    a = (time - t[i]) / (t[i + 1] - t[i])
    if a <= 0.0:
        return i, pos[i], quat[i]
    q0, q1 = quat[i], quat[i + 1]
    q1 = q1 * np.where(np.sum(q0 * q1, axis=1) < 0, -1.0, 1.0)[:, None]  # the shorter way round
    q = (1 - a) * q0 + a * q1
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return i, (1 - a) * pos[i] + a * pos[i + 1], q


def standalone_html(replay: Mapping, title: str, *, follow: bool = True) -> bytes:
    """A single self-contained HTML file that plays ``replay`` offline: viser's own web client
    (inlined in one file) with the scene recording embedded, which brings play/pause, a time
    scrubber and a speed menu. Built on a short-lived loopback viser server: the recording
    serialises what a server broadcasts.

    Its initial camera frames the bodies at the first frame as the live viewer's does
    (:func:`frame_camera`). ``follow`` (the live viewer's default) keeps them framed as they
    walk: a recording cannot move the camera of whoever plays it, so the scene's root frame
    moves back by the root body's travel (:func:`follow_anchor`) and the camera, wherever its
    viewer turns it, keeps its offset from the walking body. Without ``follow`` the scene
    stands still and the bodies walk out of the initial view."""
    import viser
    check_replay(replay)
    server = viser.ViserServer(host="127.0.0.1", port=0, label=title, verbose=False)
    try:
        server.scene.set_up_direction("+z")
        t = np.asarray(replay["t"], dtype=float)
        pos, quat = np.asarray(replay["pos"], dtype=float), np.asarray(replay["quat"], dtype=float)
        position, look_at = frame_camera(body_points(replay, pos[0], quat[0]))
        server.initial_camera.position = tuple(position)
        server.initial_camera.look_at = tuple(look_at)
        root = server.scene.add_frame(ROOT, show_axes=False)
        handles = list(build_scene(server.scene, replay).values())
        z0 = float(pos[0, 0, 2])
        start = follow_anchor(pos[0, 0], z0)
        ser = server.get_scene_serializer()
        for k in range(len(t)):
            with server.atomic():
                if follow:
                    root.position = tuple(start - follow_anchor(pos[k, 0], z0))
                for j, h in enumerate(handles):
                    h.position = pos[k, j]
                    h.wxyz = quat[k, j]
            if k + 1 < len(t):
                ser.insert_sleep(max(float(t[k + 1] - t[k]), 0.0))
        page = ser.as_html()
    finally:
        server.stop()
    page = page.replace("<title>Viser</title>", f"<title>{html.escape(title)}</title>", 1)
    return page.encode("utf-8")
