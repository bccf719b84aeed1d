"""The arm in a recording: what identifies the robot, its link meshes and its motion.

:class:`antpath.service.artifacts.recording.PlanRecorder` calls these when the scene has a
``robot`` (docs/mcap.md, section "The arm"):

* the ``robot`` key of the ``antpath`` metadata record (:func:`robot_manifest`, JSON): the
  source (``builtin`` with the model name, or ``urdf`` with the URDF's name and its content
  digest), the base and TCP poses, the joint and link names, and for a URDF robot the
  attachment of every file the model was built from (``robot/<i>/<name>``), so that
  ``antpath replay --verify`` rebuilds the very same model from the file alone
  (:func:`recorded_robot_loader`);
* ``/robot/links`` (``foxglove.SceneUpdate``, once, at the start): one entity per body, its
  collision mesh as binary STL, ``frame_id`` ``robot/<link>`` and ``frame_locked``, so it
  follows its frame;
* ``/robot/tf`` (``foxglove.FrameTransforms``, one message per path vertex, or per sample
  of the result's ``trajectory`` when it has one): every body's frame and the TCP
  (``robot/tcp``) in ``world``, stamped at the motion's time (:func:`motion_samples`).
"""

from __future__ import annotations

import base64
import hashlib
import json
import re
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

__all__ = ["LINK_TOPIC", "ROBOT_TOPICS", "TF_TOPIC", "frame_transforms",
           "link_entities", "link_frames", "recorded_robot_loader", "robot_attachments",
           "manifest_from_meta", "motion_samples", "robot_manifest", "vertex_times_s"]

LINK_TOPIC = "/robot/links"
TF_TOPIC = "/robot/tf"
ROBOT_TOPICS: dict[str, str] = {LINK_TOPIC: "foxglove.SceneUpdate",
                                TF_TOPIC: "foxglove.FrameTransforms"}
FRAME_PREFIX = "robot/"
TCP_FRAME = "robot/tcp"
#: Seconds per segment on the recorded timeline when the result has no ``timing``.
DEFAULT_SEGMENT_S = 1.0
_LINK_COLOR = {"r": 0.93, "g": 0.62, "b": 0.1, "a": 1.0}


def _pose_doc(position: Any, rotation_deg: Any) -> dict[str, list[float]]:
    return {"position": [float(v) for v in position],
            "rotation_deg": [float(v) for v in rotation_deg]}


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", name.rsplit("/", 1)[-1]) or "file"


def robot_attachments(spec: Any) -> list[tuple[str, str, bytes]]:
    """``(attachment name, key, data)`` of every file a URDF robot was built from.

    ``key`` is the mesh reference as the URDF writes it (or
    :data:`antpath.service.storage.robots.LIMITS_KEY`), the URDF itself is ``""``.
    Built-in robots have none (the model name re-resolves them).
    """
    src = spec.source
    text = getattr(src, "urdf_text", None)
    if text is None:
        return []
    out = [(f"robot/urdf/{_safe(src.urdf_name)}", "", text.encode("utf-8"))]
    for i, (key, data) in enumerate(src.files.items()):
        out.append((f"robot/{i}/{_safe(key)}", key, bytes(data)))
    return out


def robot_manifest(spec: Any, attachments: list[tuple[str, str, bytes]]) -> dict[str, Any]:
    """The ``robot`` metadata document of a scene's robot."""
    src = spec.source
    model = src.model
    doc: dict[str, Any] = {
        "source": "urdf" if attachments else "builtin",
        "model": spec.model, "urdf": spec.urdf, "robot_id": spec.robot_id,
        "digest": src.digest, "name": model.name,
        "base": _pose_doc(spec.base_position, spec.base_rotation_deg),
        "tcp": _pose_doc(spec.tcp_position, spec.tcp_rotation_deg),
        "joint_names": list(model.joint_names), "link_names": list(model.link_names),
        "frames": [FRAME_PREFIX + n for n in model.link_names] + [TCP_FRAME],
    }
    if attachments:
        doc["urdf_name"] = src.urdf_name
        doc["files"] = [{"attachment": name, "key": key, "size": len(data),
                         "sha256": hashlib.sha256(data).hexdigest()}
                        for name, key, data in attachments]
    return doc


def _stl(vertices: Any, faces: Any) -> bytes:
    import trimesh

    mesh: Any = trimesh.Trimesh(vertices, faces, process=False)
    data = mesh.export(file_type="stl")
    return data if isinstance(data, bytes) else bytes(data)


def link_entities(spec: Any, ns: int, entity: Callable[..., dict[str, Any]]
                  ) -> list[dict[str, Any]]:
    """One SceneEntity per body with geometry, locked to its frame ``robot/<link>``.

    ``entity`` is the recorder's entity builder (``_entity(ns, id, models=..., ...)``).
    """
    out = []
    ident = {"position": {"x": 0.0, "y": 0.0, "z": 0.0},
             "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}
    for i, body in enumerate(spec.source.model.bodies):
        if not len(body.faces):
            continue
        model = {"pose": ident, "scale": {"x": 1.0, "y": 1.0, "z": 1.0},
                 "color": _LINK_COLOR, "override_color": True, "url": "",
                 "media_type": "model/stl",
                 "data": base64.b64encode(_stl(body.vertices, body.faces)).decode("ascii")}
        ent = entity(ns, f"robot/link/{i}", models=[model],
                     metadata=[{"key": "link", "value": body.name},
                               {"key": "body", "value": str(i)}])
        ent["frame_id"] = FRAME_PREFIX + body.name
        ent["frame_locked"] = True
        out.append(ent)
    return out


def link_frames(spec: Any, joints: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(bodies, tcp)``: (P, 7, 4, 4) body frames and (P, 4, 4) TCP poses in the scene."""
    from antpath.geometry.robot.kinematics import Kinematics

    q = np.asarray(joints, np.float64).reshape(-1, 6)
    kin = Kinematics(spec.source.model, tcp=spec.tcp)
    bodies = spec.base @ kin.forward(q)
    return bodies, bodies[:, -1] @ spec.tcp


def vertex_times_s(doc: Mapping[str, Any], n_vertices: int) -> np.ndarray:
    """Seconds from the motion's start to each vertex, (P,) float64.

    The hook for the timed motion: ``timing.segment_times_s`` of the result (issue 25's
    time-optimal parametrization) when it has one time per segment, else
    :data:`DEFAULT_SEGMENT_S` per segment.
    """
    n = max(int(n_vertices) - 1, 0)
    seg = np.full(n, DEFAULT_SEGMENT_S)
    timing = doc.get("timing")
    times = timing.get("segment_times_s") if isinstance(timing, Mapping) else None
    if times is not None and len(times) == n:
        given = np.asarray(times, np.float64)
        if np.all(np.isfinite(given)) and np.all(given >= 0):
            seg = given
    return np.concatenate([[0.0], np.cumsum(seg)])


#: Most /robot/tf messages one recording holds of a sampled trajectory (evenly thinned
#: beyond, the last sample kept).
MAX_TF_SAMPLES = 20_000


def motion_samples(doc: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """``(times_s (S,), joints (S, 6))``: what ``/robot/tf`` records.

    The result's ``trajectory`` (issue 25's ``{t, joints}`` sampled every DT seconds) when
    there is a consistent one, at most :data:`MAX_TF_SAMPLES` of its samples; else the path's
    vertices (``joints``) at :func:`vertex_times_s`.
    """
    traj = doc.get("trajectory")
    if isinstance(traj, Mapping):
        t = np.asarray(traj.get("t") or [], np.float64).reshape(-1)
        q = np.asarray(traj.get("joints") or [], np.float64)
        if len(t) and q.shape == (len(t), 6) and np.all(np.isfinite(t)) and \
                np.all(np.diff(t) >= 0) and t[0] >= 0:
            if len(t) > MAX_TF_SAMPLES:
                keep = np.unique(np.linspace(0, len(t) - 1, MAX_TF_SAMPLES).round().astype(int))
                t, q = t[keep], q[keep]
            return t, q
    q = np.asarray(doc.get("joints") or np.zeros((0, 6)), np.float64).reshape(-1, 6)
    return vertex_times_s(doc, len(q)), q


def _quat(r: np.ndarray) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return np.asarray(Rotation.from_matrix(r).as_quat(), np.float64)  # (..., 4) x, y, z, w


def frame_transforms(spec: Any, bodies: np.ndarray, tcp: np.ndarray, k: int,
                     stamp: dict[str, int], world: str) -> dict[str, Any]:
    """The ``foxglove.FrameTransforms`` of vertex ``k``: every body and the TCP in world."""
    names = [FRAME_PREFIX + n for n in spec.source.model.link_names] + [TCP_FRAME]
    mats = np.concatenate([bodies[k], tcp[k][None]], axis=0)
    quats = _quat(mats[:, :3, :3])
    return {"transforms": [
        {"timestamp": stamp, "parent_frame_id": world, "child_frame_id": name,
         "translation": {"x": float(m[0, 3]), "y": float(m[1, 3]), "z": float(m[2, 3])},
         "rotation": {"x": float(q[0]), "y": float(q[1]), "z": float(q[2]),
                      "w": float(q[3])}}
        for name, m, q in zip(names, mats, quats, strict=True)]}


def recorded_robot_loader(manifest: Mapping[str, Any] | None,
                          attachments: Mapping[str, Any]) -> Any:
    """The :data:`RobotLoader` of a replay: the recorded robot, from the file alone.

    A built-in robot by its model name; a URDF robot (``urdf`` or ``robot_id`` in the
    scene) from its attached files, its digest checked against the recorded one.
    """
    from antpath.geometry.errors import RobotError
    from antpath.service.errors import UserError
    from antpath.service.storage.robots import LIMITS_KEY, builtin_source, source_from_files

    def load(entry: Mapping[str, Any], field: str) -> Any:
        if entry.get("model") is not None:
            return builtin_source(str(entry["model"]), field=field)
        if not manifest or manifest.get("source") != "urdf":
            raise UserError("the recording does not hold this robot's files (recorded "
                            "before robots were recorded?)", field=field)
        files: dict[str, bytes] = {}
        text = None
        for f in manifest.get("files") or ():
            att = attachments.get(f["attachment"])
            if att is None:
                raise UserError(f"attachment {f['attachment']!r} is missing from the "
                                "recording", field=field)
            data = bytes(att.data)
            if hashlib.sha256(data).hexdigest() != f["sha256"]:
                raise UserError(f"attachment {f['attachment']!r} does not match its sha256",
                                field=field)
            if f["key"] == "":
                text = data.decode("utf-8")
            else:
                files[f["key"]] = data
        if text is None:
            raise UserError("the recording holds no URDF for its robot", field=field)
        limits = files.pop(LIMITS_KEY, None)

        def read(ref: str) -> bytes:
            if ref not in files:
                raise FileNotFoundError(ref)
            return files[ref]

        src = source_from_files(str(manifest.get("urdf_name") or "robot.urdf"), text, read,
                                None if limits is None else limits.decode("utf-8"),
                                field=field)
        if src.digest != manifest.get("digest"):
            raise RobotError("the recorded robot's files do not give its recorded digest",
                             field=field)
        return src

    return load


def manifest_from_meta(meta: Mapping[str, str]) -> dict[str, Any] | None:
    """The recorded robot (the ``robot`` key of the ``antpath`` metadata), or None."""
    if "robot" not in meta:
        return None
    doc = json.loads(meta["robot"])
    return doc if isinstance(doc, dict) else None
