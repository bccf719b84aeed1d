"""Recording a plan to one self-contained MCAP file.

It opens in Foxglove and is replayed by :mod:`service.replay`.

The layout (channels, schemas, metadata, attachments, timestamps) is documented in
``docs/mcap.md``. In short::

    with open(path, "wb") as f:
        report = plan_report(scene, grid, req, record=f)  # service.planning

which opens a ``PlanRecorder(f, scene=, request=, grid=)``, passes it every event and ends
with ``recorder.result(report)``.

Every message is JSON (``json.dumps(allow_nan=False)``) with a ``jsonschema`` schema; the
Foxglove well-known types keep their names (``foxglove.SceneUpdate``, ``foxglove.PointCloud``,
``foxglove.Log``) and carry every field the official schemas require, all in frame ``world``.
"""

from __future__ import annotations

import base64
import datetime as _dt
import hashlib
import io
import json
import math
import re
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any, Literal

import numpy as np
from mcap.writer import CompressionType, Writer

from antpath.aco.result import Observer
from antpath.report import PlanReport
from antpath.service.storage.resources import data_dir

if TYPE_CHECKING:
    from antpath.geometry.grid import Grid
    from antpath.geometry.scene import Scene
    from antpath.request import PlanRequest

__all__ = ["FORMAT", "FRAME", "STEP_NS", "TOPICS", "PlanRecorder", "json_bytes", "mcap_bytes",
           "schema_for"]

FORMAT = "antpath-run/1"
FRAME = "world"
STEP_NS = 10_000_000  # 10 ms of timeline per colony, so even a 50 ms run scrubs
METADATA_NAME = "antpath"
OUTCOME_NAME = "antpath.outcome"
PROFILE = "antpath"

MEDIA_TYPES = {"stl": "model/stl", "obj": "model/obj", "ply": "application/ply"}

# topic -> schema name
TOPICS: dict[str, str] = {
    "/scene/obstacles": "foxglove.SceneUpdate",
    "/grid/occupancy": "foxglove.PointCloud",
    "/grid/safety": "foxglove.PointCloud",
    "/aco/best_path": "foxglove.SceneUpdate",
    "/aco/convergence": "antpath.Convergence",
    "/aco/tsp": "antpath.TspColony",
    "/plan/path": "foxglove.SceneUpdate",
    "/plan/result": "antpath.PlanResult",
    "/log": "foxglove.Log",
}

LOG_LEVELS = {"unknown": 0, "debug": 1, "info": 2, "warning": 3, "warn": 3, "error": 4,
              "fatal": 5}


# ----------------------------------------------------------------------------- JSON


def clean_json(obj: Any) -> Any:
    """JSON-ready copy: numpy scalars/arrays to Python, non-finite floats to ``None``."""
    if isinstance(obj, Mapping):
        return {str(k): clean_json(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [clean_json(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return clean_json(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        return x if math.isfinite(x) else None
    return obj


def json_bytes(obj: Any) -> bytes:
    """Compact JSON, never NaN or Infinity (those become ``null``)."""
    return json.dumps(clean_json(obj), allow_nan=False, separators=(",", ":")).encode("utf-8")


def _num(x: Any) -> float | None:
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


# ----------------------------------------------------------------------------- schemas
# The Foxglove well-known types use the official schema documents, verbatim, from
# service/foxglove_schemas/ (package data; @foxglove/schemas 2.1.0); antpath's own types
# are defined here.

FOXGLOVE_SCHEMAS = data_dir("foxglove_schemas")


def official_schema_bytes(name: str) -> bytes:
    """The official schema document of a ``foxglove.*`` type, byte for byte as shipped."""
    return (FOXGLOVE_SCHEMAS / f"{name}.json").read_bytes()


def _obj(props: dict[str, Any], title: str | None = None,
         required: Sequence[str] | None = None) -> dict[str, Any]:
    s: dict[str, Any] = {"type": "object", "properties": props,
                         "required": list(props) if required is None else list(required)}
    if title:
        s["title"] = title
    return s


_NUM = {"type": "number"}
_INT = {"type": "integer"}
_UINT = {"type": "integer", "minimum": 0}
_TIME = _obj({"sec": _UINT, "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999}},
             "time", required=[])


def _arr(items: dict[str, Any]) -> dict[str, Any]:
    return {"type": "array", "items": items}


_SCHEMAS: dict[str, dict[str, Any]] = {
    "antpath.Convergence": _obj({
        "timestamp": _TIME, "leg": _arr(_INT), "leg_index": _INT, "colony": _INT,
        "colonies": _INT, "best_length": {"type": ["number", "null"]},
        "mean_length": {"type": ["number", "null"]},
        "best_so_far": {"type": ["number", "null"]}, "elapsed": {"type": ["number", "null"]},
        "best_points": _arr(_INT)}, "antpath.Convergence",
        required=["timestamp", "leg", "leg_index", "colony", "colonies"]),
    "antpath.TspColony": _obj({
        "timestamp": _TIME, "colony": _INT, "colonies": _INT, "order": _arr(_INT),
        "length": {"type": ["number", "null"]}, "best_so_far": {"type": ["number", "null"]}},
        "antpath.TspColony", required=["timestamp", "colony", "colonies"]),
    "antpath.PlanResult": {
        "title": "antpath.PlanResult", "type": "object",
        "description": "The result document of plan_report (antpath plan --json); waypoints "
                       "in world coordinates, points 1-based.",
        "properties": {"waypoints": _arr(_arr(_NUM)), "points": _arr(_INT),
                       "order": _arr(_INT), "length": _NUM, "grid_length": _NUM,
                       "legs": _arr({"type": "object"}), "seed": _INT},
        "required": ["waypoints", "points", "order", "length", "legs"]},
}


def schema_bytes(name: str) -> bytes:
    """The schema data antpath writes for a schema name (official ones verbatim)."""
    if name.startswith("foxglove."):
        return official_schema_bytes(name)
    return json_bytes(_SCHEMAS[name])


def schema_for(name: str) -> dict[str, Any]:
    """The JSON schema antpath writes for a schema name."""
    return dict(json.loads(schema_bytes(name)))


# ----------------------------------------------------------------------------- builders


def _time(ns: int) -> dict[str, int]:
    return {"sec": int(ns // 1_000_000_000), "nsec": int(ns % 1_000_000_000)}


def _v(p: Any) -> dict[str, float]:
    return {"x": float(p[0]), "y": float(p[1]), "z": float(p[2])}


_IDENT_Q = {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}


def _pose(position: Any = (0.0, 0.0, 0.0),
          orientation: Mapping[str, float] | None = None) -> dict[str, Any]:
    return {"position": _v(position), "orientation": dict(orientation or _IDENT_Q)}


def _color(r: float, g: float, b: float, a: float) -> dict[str, float]:
    return {"r": r, "g": g, "b": b, "a": a}


def _entity(ns: int, eid: str, **prims: list[dict[str, Any]]) -> dict[str, Any]:
    metadata = prims.pop("metadata", [])
    ent: dict[str, Any] = {"timestamp": _time(ns), "frame_id": FRAME, "id": eid,
                           "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": False,
                           "metadata": metadata}
    for key in ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts",
                "models"):
        ent[key] = prims.pop(key, [])
    if prims:
        raise TypeError(f"unknown primitives {sorted(prims)}")
    return ent


def _kv(**items: Any) -> list[dict[str, str]]:
    return [{"key": k, "value": v if isinstance(v, str) else json.dumps(clean_json(v))}
            for k, v in items.items()]


def _line(points: np.ndarray, color: dict[str, float], thickness: float) -> dict[str, Any]:
    return {"type": 0, "pose": _pose(), "thickness": float(thickness),
            "scale_invariant": False, "points": [_v(p) for p in points], "color": color,
            "colors": [], "indices": []}


def _quat_z_to(axis: Any) -> dict[str, float]:
    """Quaternion turning +Z onto ``axis`` ("x" | "y" | "z" or a 3-vector)."""
    if isinstance(axis, str):
        axis = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}.get(
            axis.lower(), (0.0, 0.0, 1.0))
    a = np.asarray(axis, np.float64).reshape(3)
    n = float(np.linalg.norm(a))
    if not math.isfinite(n) or n == 0.0:
        return dict(_IDENT_Q)
    a = a / n
    z = np.array([0.0, 0.0, 1.0])
    d = float(np.dot(z, a))
    if d < -1.0 + 1e-12:
        return {"x": 1.0, "y": 0.0, "z": 0.0, "w": 0.0}
    c = np.cross(z, a)
    q = np.array([c[0], c[1], c[2], 1.0 + d])
    q /= np.linalg.norm(q)
    return {"x": float(q[0]), "y": float(q[1]), "z": float(q[2]), "w": float(q[3])}


def _stl_bytes(mesh: Any) -> bytes:
    """Binary STL of a trimesh (placed in world coordinates)."""
    data = mesh.export(file_type="stl")
    return data if isinstance(data, bytes) else bytes(data)


_OBSTACLE_COLOR = _color(0.85, 0.35, 0.2, 0.9)


def _obstacle_entity(ns: int, index: int, ob: Any, grid: Grid | None) -> dict[str, Any]:
    """One SceneEntity for an obstacle (duck-typed on the geometry.scene classes)."""
    eid = f"obstacle/{index}"
    kind = type(ob).__name__
    meta = _kv(kind=kind)
    if getattr(ob, "mesh", None) is not None:
        src = getattr(ob, "source", None)
        if src is not None:
            meta += _kv(mesh=str(src.name), sha256=hashlib.sha256(src.data).hexdigest())
        model = {"pose": _pose(), "scale": _v((1.0, 1.0, 1.0)), "color": _OBSTACLE_COLOR,
                 "override_color": True, "url": "", "media_type": "model/stl",
                 "data": base64.b64encode(_stl_bytes(ob.mesh)).decode("ascii")}
        return _entity(ns, eid, models=[model], metadata=meta)
    if getattr(ob, "indices", None) is not None:
        idx = np.asarray(ob.indices, np.int64).reshape(-1)
        cubes = []
        if grid is not None:
            size = _v(grid.pitch)
            cubes = [{"pose": _pose(grid.points[i]), "size": size, "color": _OBSTACLE_COLOR}
                     for i in idx if 0 <= i < grid.n_points]
        return _entity(ns, eid, cubes=cubes, metadata=meta + _kv(points=(idx + 1).tolist()))
    if hasattr(ob, "min") and hasattr(ob, "max"):
        lo, hi = np.asarray(ob.min, np.float64), np.asarray(ob.max, np.float64)
        cube = {"pose": _pose((lo + hi) / 2.0), "size": _v(hi - lo), "color": _OBSTACLE_COLOR}
        return _entity(ns, eid, cubes=[cube], metadata=meta)
    if hasattr(ob, "radius") and hasattr(ob, "height"):
        r, h = float(ob.radius), float(ob.height)
        cyl = {"pose": _pose(np.asarray(ob.center, np.float64),
                             _quat_z_to(getattr(ob, "axis", "z"))),
               "size": _v((2 * r, 2 * r, h)), "bottom_scale": 1.0, "top_scale": 1.0,
               "color": _OBSTACLE_COLOR}
        return _entity(ns, eid, cylinders=[cyl], metadata=meta)
    if hasattr(ob, "radius") and hasattr(ob, "center"):
        d = 2.0 * float(ob.radius)
        sph = {"pose": _pose(np.asarray(ob.center, np.float64)), "size": _v((d, d, d)),
               "color": _OBSTACLE_COLOR}
        return _entity(ns, eid, spheres=[sph], metadata=meta)
    return _entity(ns, eid, metadata=meta + _kv(note="no visual for this obstacle kind"))


def _point_cloud(ns: int, columns: Sequence[tuple[str, np.ndarray]]) -> dict[str, Any]:
    """A foxglove.PointCloud with packed little-endian float32 fields."""
    n = len(columns[0][1]) if columns else 0
    packed = np.empty((n, len(columns)), dtype="<f4")
    for j, (_, col) in enumerate(columns):
        packed[:, j] = np.asarray(col, np.float64)
    return {"timestamp": _time(ns), "frame_id": FRAME, "pose": _pose(),
            "point_stride": 4 * len(columns),
            "fields": [{"name": name, "offset": 4 * j, "type": 7}
                       for j, (name, _) in enumerate(columns)],
            "data": base64.b64encode(packed.tobytes()).decode("ascii")}


def scene_document(scene: Scene) -> dict[str, Any]:
    """``geometry.scene.scene_to_doc`` (looked up when called)."""
    from antpath.geometry.scene import scene_to_doc

    return dict(scene_to_doc(scene))


def mesh_sources(scene: Scene) -> list[tuple[int, Any]]:
    """``(obstacle index, MeshSource)`` for every mesh obstacle of a scene."""
    out = []
    for i, ob in enumerate(getattr(scene, "obstacles", ())):
        src = getattr(ob, "source", None)
        if src is not None and getattr(src, "data", None) is not None:
            out.append((i, src))
    return out


# ----------------------------------------------------------------------------- recorder


#: Most movement points a /grid/* point cloud holds; larger grids are subsampled.
GRID_CLOUD_MAX = 8_000_000


def grid_stride(cells: Any) -> int:
    """Stride per axis of the recorded grid clouds: 1 up to ``GRID_CLOUD_MAX`` points."""
    nx, ny, nz = (int(c) for c in cells)
    s = 1
    while -(-nx // s) * -(-ny // s) * -(-nz // s) > GRID_CLOUD_MAX:
        s += 1
    return s


def _centres(grid: Any, idx: np.ndarray) -> np.ndarray:
    """Cell centres of points ``idx`` (bit for bit ``grid.points[idx]``, without it)."""
    from antpath.geometry.lattice import axis_coordinates

    nx, _, nz = grid.cells
    xs, ys, zs = axis_coordinates(grid.workspace_min, grid.workspace_max, grid.cells)
    return np.stack([xs[idx % nx], ys[idx // (nx * nz)], zs[(idx // nx) % nz]], axis=1)


def strided(cells: Any, stride: int) -> Any:
    """Point indices of the cells whose indices are multiples of ``stride`` (point order)."""
    nx, ny, nz = (int(c) for c in cells)
    if stride == 1:
        return slice(None)
    cx, cy, cz = (np.arange(0, n, stride, dtype=np.int64) for n in (nx, ny, nz))
    return (cx[None, None, :] + nx * cz[None, :, None] + nx * nz * cy[:, None, None]).ravel()


class PlanRecorder(Observer):
    """Write one plan to an MCAP stream; a context manager and an ``aco`` observer.

    Parameters
    ----------
    file : binary file object
        Where the MCAP goes (a file opened ``"wb"`` or a ``BytesIO``); not closed here.
    scene, grid : the plan's Scene and Grid.
    request : PlanRequest
        The request as run (with its seed).
    forward : observer, optional
        Receives every event after it is recorded (progress bars, the API's progress);
        a ``Cancelled`` it raises propagates to ``aco.plan``.
    start_ns : int, optional
        Wall-clock start in ns since the epoch (default: now).
    step_ns : int
        Timeline step per colony (default 10 ms).
    chunk_size : int
        MCAP chunk size in bytes.
    """

    def __init__(self, file: IO[bytes], *, scene: Scene, request: PlanRequest, grid: Grid,
                 forward: Any = None, start_ns: int | None = None, step_ns: int = STEP_NS,
                 chunk_size: int = 1 << 20) -> None:
        if request.seed is None:
            raise ValueError("PlanRecorder needs the seeded request (PlanRequest.with_seed())")
        self.file = file
        self.scene = scene
        self.request = request
        self.grid = grid
        self.forward = forward
        self.start_ns = int(time.time_ns() if start_ns is None else start_ns)
        self.step_ns = int(step_ns)
        self.tick = 0                     # colony counter: log_time = start + tick * step
        self.counts: dict[str, int] = dict.fromkeys(TOPICS, 0)
        self._writer = Writer(file, chunk_size=chunk_size, compression=CompressionType.ZSTD,
                              enable_crcs=True, enable_data_crcs=True)
        self._channels: dict[str, int] = {}
        self._started = False
        self._finished = False
        self._result_written = False
        self._done_legs: dict[tuple[int, int], np.ndarray] = {}
        self._leg: tuple[int, int] | None = None
        self._leg_best: tuple[float, np.ndarray] | None = None

    # -- lifecycle ---------------------------------------------------------------------

    def __enter__(self) -> PlanRecorder:
        try:
            self.start()
        except BaseException as exc:
            self.__exit__(type(exc), exc, exc.__traceback__)
            raise
        return self

    def __exit__(self, exc_type: Any, exc: BaseException | None, tb: Any) -> Literal[False]:
        try:
            if exc is not None and self._started and not self._finished:
                from antpath.aco.errors import Cancelled

                if isinstance(exc, Cancelled):
                    self.log("warning", f"cancelled: {exc}")
                    status = "cancelled"
                else:
                    self.log("error", f"{type(exc).__name__}: {exc}")
                    status = "error"
                self._outcome(status, f"{type(exc).__name__}: {exc}")
        finally:
            self.finish()
        return False

    def start(self) -> None:
        """Header, metadata, the mesh attachments, the scene and the grid (time = start)."""
        if self._started:
            return
        from antpath.service import __version__

        self._started = True
        w = self._writer
        w.start(profile=PROFILE, library=f"antpath {__version__}")
        schema_ids: dict[str, int] = {}  # one schema record per type, shared by channels
        for topic, schema_name in TOPICS.items():
            if schema_name not in schema_ids:
                schema_ids[schema_name] = w.register_schema(schema_name, "jsonschema",
                                                            schema_bytes(schema_name))
            self._channels[topic] = w.register_channel(topic, "json", schema_ids[schema_name])
        meshes: list[dict[str, Any]] = []
        for i, src in mesh_sources(self.scene):
            meshes.append({"obstacle": i, "name": str(src.name),
                           "file_type": str(src.file_type),
                           "sha256": hashlib.sha256(src.data).hexdigest(),
                           "attachment": _attachment_name(i, src.name),
                           "size": len(src.data)})
        scene_doc = scene_document(self.scene)
        started = _dt.datetime.fromtimestamp(self.start_ns / 1e9, _dt.UTC)
        meta = {
            "format": FORMAT,
            "antpath_version": __version__,
            "request": json_bytes(self.request.to_doc()).decode(),
            "scene": json_bytes(scene_doc).decode(),
            "scene_hash": str(getattr(self.scene, "content_hash", "")),
            "grid_hash": str(self.grid.content_hash),
            "grid_cells": json.dumps(list(self.grid.cells)),
            "grid_points": str(self.grid.n_points),
            "start_time": started.isoformat().replace("+00:00", "Z"),
            "start_ns": str(self.start_ns),
            "step_ns": str(self.step_ns),
            "meshes": json.dumps(meshes),
        }
        w.add_metadata(METADATA_NAME, meta)
        for (_, src), m in zip(mesh_sources(self.scene), meshes, strict=True):
            w.add_attachment(create_time=0, log_time=self.start_ns, name=m["attachment"],
                             media_type=MEDIA_TYPES.get(m["file_type"],
                                                        "application/octet-stream"),
                             data=bytes(src.data))
        self._write_scene()
        self._write_grid()
        r = self.request
        targets = r.waypoints if r.waypoints is not None else r.points
        self.log("info", f"plan: {r.mode} mode, preset {r.preset}, seed {r.seed}, "
                         f"{len(targets or ())} waypoints; grid "
                         f"{' x '.join(map(str, self.grid.cells))} ({self.grid.n_points} points)")

    def finish(self) -> None:
        """Write the summary and footer (idempotent; the stream stays open)."""
        if self._finished:
            return
        self._finished = True
        if not self._started:
            self._started = True
            self._writer.start(profile=PROFILE, library="antpath")
        if not self._result_written and not self._outcome_written:
            self._outcome("incomplete", "no result was recorded")
        self._writer.finish()
        flush = getattr(self.file, "flush", None)
        if flush is not None:
            flush()

    _outcome_written = False

    def _outcome(self, status: str, message: str = "") -> None:
        if self._outcome_written:
            return
        self._outcome_written = True
        self._writer.add_metadata(OUTCOME_NAME, {
            "status": status, "message": message, "ticks": str(self.tick),
            "counts": json.dumps(self.counts),
            "end_time": _dt.datetime.now(_dt.UTC).isoformat().replace("+00:00", "Z")})

    # -- writing -----------------------------------------------------------------------

    @property
    def now_ns(self) -> int:
        """The timestamp (ns) of the current tick: the start plus one step per tick."""
        return self.start_ns + self.tick * self.step_ns

    def _write(self, topic: str, msg: Mapping[str, Any], ns: int | None = None) -> None:
        if self._finished:
            raise RuntimeError("the recording is finished")
        if not self._started:
            self.start()
        if topic not in self._channels:  # start() failed before registering channels
            return
        ns = self.now_ns if ns is None else ns
        seq = self.counts[topic]
        self._writer.add_message(self._channels[topic], log_time=ns, publish_time=ns,
                                 data=json_bytes(msg), sequence=seq)
        self.counts[topic] = seq + 1

    def _write_scene(self) -> None:
        ns = self.start_ns
        stride = grid_stride(self.grid.cells)
        lo = np.asarray(self.scene.workspace_min, np.float64)
        hi = np.asarray(self.scene.workspace_max, np.float64)
        box = {"pose": _pose((lo + hi) / 2.0), "size": _v(hi - lo),
               "color": _color(0.3, 0.6, 1.0, 0.08)}
        entities = [_entity(ns, "workspace", cubes=[box],
                            metadata=_kv(cells=list(self.grid.cells),
                                         connectivity=self.grid.connectivity) + (
                                _kv(grid_stride=stride) if stride > 1 else []))]
        for i, ob in enumerate(getattr(self.scene, "obstacles", ())):
            entities.append(_obstacle_entity(ns, i, ob, self.grid))
        self._write("/scene/obstacles", {"deletions": [], "entities": entities}, ns)

    def _write_grid(self) -> None:
        ns = self.start_ns
        g = self.grid
        # Huge grids: every stride-th cell along each axis only (docs/mcap.md), so that a
        # cloud holds at most GRID_CLOUD_MAX points.
        stride = grid_stride(g.cells)
        idx = strided(g.cells, stride)
        free = g.obs[idx] == 1
        p = g.points if stride == 1 else _centres(g, idx)
        blocked = ~free
        self._write("/grid/occupancy", _point_cloud(
            ns, [("x", p[blocked, 0]), ("y", p[blocked, 1]), ("z", p[blocked, 2])]), ns)
        s = g.S[idx]
        s = np.where(np.isfinite(s), s, 0.0)
        self._write("/grid/safety", _point_cloud(
            ns, [("x", p[:, 0]), ("y", p[:, 1]), ("z", p[:, 2]), ("S", s),
                 ("free", free.astype(np.float64))]), ns)

    def log(self, level: int | str, message: str, *, name: str = "antpath") -> None:
        """Record a message on ``/log`` (``level``: "debug".."fatal" or 0..5)."""
        lvl = LOG_LEVELS.get(level.lower(), 0) if isinstance(level, str) else int(level)
        lvl = min(max(lvl, 0), 5)
        ns = self.now_ns
        self._write("/log", {"timestamp": _time(ns), "level": lvl, "message": str(message),
                             "name": name, "file": "", "line": 0}, ns)

    def _points_xyz(self, points: Any) -> np.ndarray:
        if points is None:
            return np.zeros((0, 3))
        idx = np.asarray(points, np.int64).reshape(-1)
        idx = idx[(idx >= 0) & (idx < self.grid.n_points)]
        return self.grid.points[idx]

    # -- observer ----------------------------------------------------------------------

    def on_colony(self, event: Any) -> None:
        """One colony of one leg finished."""
        self.tick += 1
        ns = self.now_ns
        leg = tuple(int(v) for v in event.leg)
        if self._leg is not None and leg != self._leg and self._leg_best is not None:
            self._done_legs[self._leg] = self._leg_best[1]
        if leg != self._leg:
            self._leg, self._leg_best = leg, None  # type: ignore[assignment]
        pts = None if event.best_points is None else np.asarray(event.best_points, np.int64)
        best = _num(event.best_length)
        if pts is not None and pts.size and best is not None and (
                self._leg_best is None or best < self._leg_best[0]):
            self._leg_best = (best, pts)
        self._write("/aco/convergence", {
            "timestamp": _time(ns), "leg": list(leg), "leg_index": int(event.leg_index),
            "colony": int(event.colony), "colonies": int(event.colonies),
            "best_length": best, "mean_length": _num(event.mean_length),
            "best_so_far": _num(event.best_so_far), "elapsed": _num(event.elapsed),
            "best_points": [] if pts is None else (pts + 1).tolist()}, ns)
        lines = [_line(self._points_xyz(p), _color(0.55, 0.55, 0.55, 0.6), 0.6 * self._thick)
                 for key, p in self._done_legs.items() if key != leg]
        if pts is not None and pts.size:
            lines.append(_line(self._points_xyz(pts), _color(0.1, 0.9, 0.3, 1.0), self._thick))
        self._write("/aco/best_path", {"deletions": [], "entities": [_entity(
            ns, "best_path", lines=lines,
            metadata=_kv(leg=list(leg), leg_index=int(event.leg_index),
                         colony=int(event.colony), best_length=best))]}, ns)
        if self.forward is not None:
            self.forward(event)

    def on_order(self, event: Any) -> None:
        """One colony of the waypoint-order search (auto mode) finished."""
        self.tick += 1
        ns = self.now_ns
        self._write("/aco/tsp", {
            "timestamp": _time(ns), "colony": int(event.colony),
            "colonies": int(event.colonies),
            # The order only when it beats the best so far: bounded at K = 1,000 targets.
            "order": [] if event.order is None or not self._tsp_improved(event) else
                     [int(i) for i in event.order],
            "length": _num(event.length), "best_so_far": _num(event.best_so_far)}, ns)
        if self.forward is not None:
            self.forward(event)

    def _tsp_improved(self, event: Any) -> bool:
        """The colony's order is shorter than every earlier one of this plan."""
        length = float(event.length) if event.length is not None else math.inf
        best = getattr(self, "_tsp_best", math.inf)
        if event.colony == 0 or length < best:
            self._tsp_best = length
            return True
        return False

    @property
    def _thick(self) -> float:
        return float(np.min(self.grid.pitch)) * 0.15

    def result(self, report: PlanReport | Mapping[str, Any]) -> None:
        """Record the final result (a :class:`PlanReport` or its document) and the path."""
        doc: Mapping[str, Any] = report.to_doc() if isinstance(report, PlanReport) else report
        self.tick += 1
        ns = self.now_ns
        self._write("/plan/result", doc, ns)
        wp = np.asarray(doc.get("waypoints") or np.zeros((0, 3)), np.float64).reshape(-1, 3)
        self._write("/plan/path", {"deletions": [], "entities": [
            _entity(ns, "plan", lines=[_line(wp, _color(1.0, 0.85, 0.1, 1.0),
                                             self._thick * 1.2)],
                    metadata=_kv(length=doc.get("length"), order=doc.get("order", [])))]}, ns)
        self._result_written = True
        clearance = _num(doc.get("min_clearance"))
        self.log("info", f"done: length {float(doc.get('length') or 0.0):.6g} (grid path "
                         f"{float(doc.get('grid_length') or 0.0):.6g}), "
                         f"{len(wp)} path vertices, min clearance "
                         f"{'-' if clearance is None else format(clearance, '.3g')}")
        self._outcome("ok", "")


def _attachment_name(index: int, name: str) -> str:
    safe = re.sub(r"[^A-Za-z0-9._-]+", "_", Path(str(name)).name) or "mesh"
    return f"meshes/{index}/{safe}"


# ----------------------------------------------------------------------------- helpers


def mcap_bytes(scene: Scene, grid: Grid, request: PlanRequest, doc: Mapping[str, Any],
               events: Sequence[Any] = ()) -> bytes:
    """A recording built in memory from given events and result (tests, the API)."""
    buf = io.BytesIO()
    with PlanRecorder(buf, scene=scene, request=request, grid=grid) as rec:
        for ev in events:
            rec(ev)
        rec.result(doc)
    return buf.getvalue()

