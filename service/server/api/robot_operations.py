"""The operations behind the robot routes: intake of an upload, summaries, link meshes, FK.

Nothing here knows of routes; :mod:`antpath.service.server.api.robots` calls these.
A robot id is a built-in model name (``khi-rs013n``) or the sha256 an upload returned.
"""

from __future__ import annotations

import json
from functools import lru_cache
from typing import Any

import numpy as np

from antpath.geometry.robot.kinematics import Kinematics, pose_matrix
from antpath.geometry.robot.model import RobotModel
from antpath.service.errors import Conflict, NotFound
from antpath.service.server.robot_models import (
    FkIn,
    FkOut,
    JointOut,
    LinkOut,
    RobotList,
    RobotOut,
    RobotPointsOut,
)
from antpath.service.storage.robots import (
    BUILTIN,
    BUILTIN_INFO,
    builtin_model,
    stored_source,
)
from antpath.service.storage.robotzip import read_robot_zip
from antpath.service.storage.store import RobotRow, SceneRow, Store

__all__ = ["ingest_robot", "link_index", "link_stl", "robot_fk", "robot_list", "robot_model",
           "robot_out", "robot_points", "stored_out"]


def robot_model(store: Store, robot_id: str) -> tuple[RobotModel, RobotRow | None]:
    """The model of a built-in (by name) or uploaded (by id) robot, and its row if uploaded.

    Raises
    ------
    NotFound
        Neither a built-in name nor a stored id (``field="robot_id"``).
    """
    if robot_id in BUILTIN:
        return builtin_model(robot_id), None
    row = store.get_robot(robot_id)
    return stored_source(store, row.id, field="robot_id").model, row


def _analytic(model: RobotModel) -> bool:
    return Kinematics(model).analytic


def _nan_none(x: float) -> float | None:
    return None if not np.isfinite(x) else float(x)


def robot_out(robot_id: str, model: RobotModel, row: RobotRow | None) -> RobotOut:
    """The summary of a robot (``GET /robots/{id}``)."""
    joints = [JointOut(name=n, lower=float(model.lower[i]), upper=float(model.upper[i]),
                       velocity=_nan_none(model.velocity[i]),
                       acceleration=_nan_none(model.acceleration[i]))
              for i, n in enumerate(model.joint_names)]
    links = [LinkOut(name=b.name, body=i, triangles=len(b.faces),
                     mesh=f"/robots/{robot_id}/links/{b.name}" if len(b.faces) else None)
             for i, b in enumerate(model.bodies)]
    name, reach = BUILTIN_INFO.get(robot_id, (model.name, None))
    extra: dict[str, Any] = {}
    if row is not None:
        extra = {"filename": row.filename, "urdf": row.urdf, "size": row.size,
                 "files": row.files, "created_at": row.created}
    return RobotOut(id=robot_id, kind="uploaded" if row is not None else "builtin",
                    name=name, urdf_name=model.name, joints=joints,
                    joint_names=list(model.joint_names), links=links,
                    base_link=model.base_link, flange_link=model.flange_link, reach=reach,
                    analytic=_analytic(model), **extra)


def robot_list(store: Store) -> RobotList:
    """List the built-in robots, then the uploaded ones.

    Uploads come oldest first, from their stored summaries (no model loaded).
    """
    items = [robot_out(name, builtin_model(name), None) for name in BUILTIN]
    items += [stored_out(row) for row in store.list_robots()]
    return RobotList(items=items, total=len(items))


def stored_out(row: RobotRow) -> RobotOut:
    """An uploaded robot's summary as stored at its upload."""
    return RobotOut.model_validate({**row.summary, "filename": row.filename, "urdf": row.urdf,
                                    "size": row.size, "files": row.files,
                                    "created_at": row.created})


def ingest_robot(store: Store, name: str, data: bytes) -> tuple[RobotOut, bool]:
    """Validate an uploaded zip (:func:`read_robot_zip`) and store it once by its content.

    Nothing is written before the whole archive is accepted; a refusal leaves the store as
    it was. Returns the summary and whether the robot is new.
    """
    bundle = read_robot_zip(data)
    summary = robot_out(bundle.id, bundle.model, None).model_dump(
        mode="json", exclude={"filename", "urdf", "size", "files", "created_at"})
    summary["kind"] = "uploaded"
    row, created = store.add_robot(bundle.id, bundle.model.name, name or "robot.zip",
                                   bundle.urdf, bundle.files, summary)
    return stored_out(row), created


def link_index(model: RobotModel, link: str) -> int:
    """The body of a link name (or a body number 0..6).

    Raises
    ------
    NotFound
        No such body, or a body without geometry (``field="link"``).
    """
    names = list(model.link_names)
    if link in names:
        i = names.index(link)
    elif link.isdigit() and int(link) < len(names):
        i = int(link)
    else:
        raise NotFound(f"robot {model.name!r} has no link {link!r} (links: "
                       f"{', '.join(names)})", field="link")
    if not len(model.bodies[i].faces):
        raise NotFound(f"link {names[i]!r} has no geometry", field="link")
    return i


@lru_cache(maxsize=64)
def _stl(model: RobotModel, body: int) -> bytes:
    import trimesh

    b = model.bodies[body]
    mesh: Any = trimesh.Trimesh(b.vertices, b.faces, process=False)
    data = mesh.export(file_type="stl")
    return data if isinstance(data, bytes) else bytes(data)


def link_stl(model: RobotModel, link: str) -> tuple[str, bytes]:
    """``(link name, binary STL)``: a body's collision mesh in its own frame (metres)."""
    i = link_index(model, link)
    return model.link_names[i], _stl(model, i)


def robot_fk(robot_id: str, model: RobotModel, body: FkIn) -> FkOut:
    """Every body's pose in the scene for every configuration (:meth:`Kinematics.forward`)."""
    base = np.eye(4) if body.base is None else pose_matrix(
        np.asarray(body.base.position, np.float64), np.asarray(body.base.rotation_deg,
                                                               np.float64))
    tcp = np.eye(4) if body.tcp is None else pose_matrix(
        np.asarray(body.tcp.position, np.float64), np.asarray(body.tcp.rotation_deg,
                                                              np.float64))
    q = np.asarray(body.joints, np.float64).reshape(-1, 6)
    frames = base @ Kinematics(model, tcp=tcp).forward(q)  # (N, 7, 4, 4)
    within = np.all((q >= model.lower) & (q <= model.upper), axis=1)
    return FkOut(robot_id=robot_id, link_names=list(model.link_names),
                 poses=frames.tolist(), tcp=(frames[:, -1] @ tcp).tolist(),
                 within_limits=within.tolist())


#: The status of a cell that is no movement point at all (an obstacle's or the tool's).
BLOCKED = -1


def _statuses(store: Store, jobs: Any, row: SceneRow) -> np.ndarray:
    """(N,) int8 per cell: -1 blocked, else the index in ``POINT_REASONS`` (0: ok)."""
    import io

    from antpath.geometry.collision import World
    from antpath.geometry.robot.arm import POINT_REASONS
    from antpath.geometry.scene import parse_scene
    from antpath.service.execution.arm import arm_for
    from antpath.service.execution.worker import mesh_loader
    from antpath.service.storage.robots import robot_loader
    from antpath.service.storage.store import write_atomic

    path = store.robot_points_path(row.content_hash)
    if path.is_file():
        return np.load(path, allow_pickle=False)
    scene = parse_scene(row.doc, load_mesh=mesh_loader(store),
                        load_robot=robot_loader(store=store), max_cells=None, max_memory=None)
    if scene.robot is None:
        raise Conflict(f"scene {row.id} has no robot", field="scene_id")
    grid = jobs.grid(row.content_hash)
    arm = arm_for(scene, World(scene))
    status = np.full(grid.n_points, BLOCKED, np.int8)
    free = np.flatnonzero(np.asarray(grid.obs) == 1)
    pts = np.asarray(grid.points, np.float64)
    # Strategy: the arm's batched screening, 4096 cells a call (the planner's own code)
    for i in range(0, len(free), 4096):
        status[free[i:i + 4096]] = arm.point_status(pts[free[i:i + 4096]])
    assert int(status.max(initial=0)) < len(POINT_REASONS)

    def write(f: Any) -> None:
        buf = io.BytesIO()
        np.save(buf, status, allow_pickle=False)
        f.write(buf.getvalue())

    write_atomic(path, write)
    counts = {name: int(np.count_nonzero(status == i)) for i, name in enumerate(POINT_REASONS)}
    def write_counts(f: Any) -> None:
        f.write(json.dumps(counts).encode("utf-8"))

    write_atomic(store.robot_counts_path(row.content_hash), write_counts)
    return status


def robot_points(store: Store, jobs: Any, row: SceneRow) -> RobotPointsOut:
    """Every free cell of a robot scene: a movement point for the arm, or why not."""
    from antpath.geometry.robot.arm import POINT_REASONS

    status = _statuses(store, jobs, row)
    counts = {name: int(np.count_nonzero(status == i)) for i, name in enumerate(POINT_REASONS)}
    points = {name: (np.flatnonzero(status == i) + 1).tolist()
              for i, name in enumerate(POINT_REASONS) if i > 0}
    return RobotPointsOut(scene_id=row.id, reasons=list(POINT_REASONS), counts=counts,
                          points=points)
