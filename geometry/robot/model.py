"""The robot model: a serial chain of six revolute joints read from URDF text.

Pure: the URDF arrives as text and its meshes through a callable (file name -> bytes), so
this module reads no file. The URDF is parsed by yourdfpy (``URDF.load`` of the text with
no scene graph and no mesh loading), not by hand.

Why yourdfpy and not Pinocchio (``pin``): ``bench/bench_robot.py`` measures both (figures
in docs/benchmarks.md, section "The arm"). The planner needs the parse once per model and
then forward kinematics over batches of thousands of configurations, which antpath does in
numpy (:mod:`.kinematics`), vectorised; Pinocchio parses faster (a fraction of a
millisecond against about 2 ms, both negligible next to reading the meshes) and its C++
forward kinematics costs about as much per configuration as the vectorised numpy code once
called from a Python loop, but Pinocchio installs about 380 MB of compiled libraries
(boost, urdfdom, coal, assimp) while yourdfpy is a 220 kB pure-Python package on lxml and
trimesh. yourdfpy's own forward kinematics (a scene graph, one configuration at a time,
about a millisecond each) is the independent check in the tests.

Strategy: walk the chain from the URDF's root link; fixed joints are folded into the next
revolute joint's origin (and a fixed child link's geometry into its moving body), so the
model is six origins, six axes and seven bodies (the root body, then one per joint).
"""

from __future__ import annotations

import io
import math
import posixpath
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import trimesh
from numpy.typing import NDArray

from antpath.geometry.errors import MeshError, RobotError

__all__ = ["LinkGeometry", "MeshFiles", "RobotModel", "build_model"]

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]

#: The mesh source handed to :func:`build_model`: a URDF mesh file name (as written in the
#: URDF) -> the file's bytes; raises ``FileNotFoundError`` (or ``KeyError``) when missing.
MeshFiles = Callable[[str], bytes]

N_JOINTS = 6


@dataclass(frozen=True, eq=False)
class LinkGeometry:
    """The collision surface of one body, in that body's frame.

    Attributes
    ----------
    name : str
        The URDF link name of the body (its first link when fixed links were merged in).
    vertices : (V, 3) float64
        Vertices in metres, every collision origin (and fixed-joint offset) applied.
    faces : (F, 3) int64
        Triangles (degenerate and duplicate faces dropped).
    """

    name: str
    vertices: F64
    faces: I64

    @property
    def triangles(self) -> F64:
        """(F, 3, 3) float64: the triangles' corners."""
        return self.vertices[self.faces]


@dataclass(frozen=True, eq=False)
class RobotModel:
    """A serial 6R arm: joint frames, axes, limits and the bodies' collision meshes.

    Frames: body 0 is the URDF's root link (the *base frame*; every pose of
    :mod:`.kinematics` is in it); body ``j`` (1..6) is the child link of joint ``j``, whose
    frame is the joint's frame. Body 6 is the flange.

    Attributes
    ----------
    name : str
        The URDF robot name.
    joint_names : tuple of str
        The six revolute joints, base to flange.
    link_names : tuple of str
        The seven bodies' URDF link names (root link, then each joint's child).
    origins : (6, 4, 4) float64
        Fixed transform of each joint: its parent body's frame -> the joint frame at angle 0
        (fixed joints between them folded in).
    axes : (6, 3) float64
        Unit rotation axis of each joint in its own frame.
    lower, upper : (6,) float64
        Position limits from the URDF, radians.
    velocity, acceleration : (6,) float64
        Velocity (rad/s) and acceleration (rad/s^2) limits: the limits mapping handed to
        :func:`build_model` (KHI's ``joint_limits.yaml``), else the URDF's velocity; ``nan``
        where neither says.
    bodies : tuple of LinkGeometry
        The seven bodies' collision meshes (empty arrays for a body without geometry).
    """

    name: str
    joint_names: tuple[str, ...]
    link_names: tuple[str, ...]
    origins: F64
    axes: F64
    lower: F64
    upper: F64
    velocity: F64
    acceleration: F64
    bodies: tuple[LinkGeometry, ...]

    @property
    def flange_link(self) -> str:
        """URDF name of the flange (the last joint's child link)."""
        return self.link_names[-1]

    @property
    def base_link(self) -> str:
        """URDF name of the root link (the base frame)."""
        return self.link_names[0]

    @property
    def n_bodies(self) -> int:
        """Number of bodies (7: the root and one per joint)."""
        return len(self.link_names)


def _fail(message: str) -> RobotError:
    return RobotError(message, field="robot")


def _matrix(origin: Any) -> F64:
    return np.eye(4) if origin is None else np.asarray(origin, np.float64).reshape(4, 4)


def _limits_row(limits: Mapping[str, Any] | None, joint: str) -> Mapping[str, Any]:
    if not limits:
        return {}
    table = limits.get("joint_limits", limits)
    row = table.get(joint, {}) if isinstance(table, Mapping) else {}
    return row if isinstance(row, Mapping) else {}


def _positive(value: Any, where: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise _fail(f"{where} is {value!r}, not a number") from None
    if not (math.isfinite(x) and x > 0):
        raise _fail(f"{where} is {x}; it must be a positive finite number")
    return x


def _primitive_mesh(geom: Any) -> trimesh.Trimesh | None:
    if geom.box is not None:
        return trimesh.creation.box(extents=np.asarray(geom.box.size, np.float64))
    if geom.cylinder is not None:
        return trimesh.creation.cylinder(radius=float(geom.cylinder.radius),
                                         height=float(geom.cylinder.length), sections=32)
    if geom.sphere is not None:
        return trimesh.creation.icosphere(subdivisions=2, radius=float(geom.sphere.radius))
    return None


def _mesh_file(name: str, files: MeshFiles, link: str) -> trimesh.Trimesh:
    from antpath.geometry.scene import load_mesh_bytes

    try:
        data = files(name)
    except (FileNotFoundError, KeyError, IsADirectoryError):
        raise _fail(f"link '{link}': its collision mesh '{name}' is missing") from None
    ext = posixpath.splitext(name)[1].lower().lstrip(".")
    try:
        return load_mesh_bytes(data, ext, name=name)
    except MeshError as exc:
        raise _fail(f"link '{link}': {exc.message}") from None


def _link_surface(link: Any, files: MeshFiles, to_body: F64) -> tuple[list[F64], list[I64]]:
    verts: list[F64] = []
    faces: list[I64] = []
    for col in link.collisions or ():
        geom = col.geometry
        if geom is None:
            continue
        if geom.mesh is not None:
            mesh = _mesh_file(str(geom.mesh.filename), files, link.name)
            v = np.asarray(mesh.vertices, np.float64)
            if geom.mesh.scale is not None:
                v = v * np.asarray(geom.mesh.scale, np.float64).reshape(-1)[:3]
            f = np.asarray(mesh.faces, np.int64)
        else:
            prim = _primitive_mesh(geom)
            if prim is None:
                continue
            v, f = np.asarray(prim.vertices, np.float64), np.asarray(prim.faces, np.int64)
        t = to_body @ _matrix(col.origin)
        verts.append(v @ t[:3, :3].T + t[:3, 3])
        faces.append(f)
    return verts, faces


def _merge(name: str, verts: list[F64], faces: list[I64]) -> LinkGeometry:
    if not verts:
        return LinkGeometry(name, np.zeros((0, 3)), np.zeros((0, 3), np.int64))
    offsets = np.cumsum([0] + [len(v) for v in verts[:-1]])
    return LinkGeometry(name, np.ascontiguousarray(np.concatenate(verts)),
                        np.ascontiguousarray(np.concatenate(
                            [f + o for f, o in zip(faces, offsets, strict=True)])))


def build_model(urdf: str, files: MeshFiles, *,
                limits: Mapping[str, Any] | None = None) -> RobotModel:
    """Read a serial six-revolute-joint arm from URDF text.

    Parameters
    ----------
    urdf : str
        The URDF document.
    files : callable
        Mesh file name as written in the URDF -> its bytes (see :data:`MeshFiles`).
    limits : mapping, optional
        Joint velocity and acceleration limits, ``{joint: {"max_velocity": v,
        "max_acceleration": a}}`` or the same under a ``"joint_limits"`` key (the layout of
        ROS's ``joint_limits.yaml``).

    Returns
    -------
    RobotModel

    Raises
    ------
    RobotError
        One line naming the problem: the text is no URDF, the links do not form one serial
        chain (a link with two child joints, two root links), a joint that is not revolute
        or fixed (prismatic, continuous, planar, floating, mimic), not exactly six revolute
        joints, a missing or unreadable mesh, a limit that is not a number or not ordered.
    """
    import yourdfpy

    try:
        parsed = yourdfpy.URDF.load(io.BytesIO(urdf.encode("utf-8")), build_scene_graph=False,
                                    load_meshes=False, build_collision_scene_graph=False)
    except Exception as exc:  # lxml and yourdfpy raise many kinds on bad text
        raise _fail(f"the URDF cannot be read ({str(exc).splitlines()[0][:120]})") from None
    robot = parsed.robot
    links = {ln.name: ln for ln in robot.links}
    children: dict[str, list[Any]] = {}
    child_links = set()
    for j in robot.joints:
        if j.parent not in links or j.child not in links:
            raise _fail(f"joint '{j.name}' names a link that does not exist")
        children.setdefault(j.parent, []).append(j)
        child_links.add(j.child)
    roots = [ln for ln in links if ln not in child_links]
    if len(roots) != 1:
        raise _fail(f"not a serial chain: {len(roots)} root links ({', '.join(roots[:4])})")
    # Strategy: one walk from the root; a fixed joint accumulates into `offset` (the current
    # link's frame in the current body's frame), a revolute joint starts a new body.
    link = roots[0]
    offset = np.eye(4)
    body_links = [link]
    body_verts: list[list[F64]] = [[]]
    body_faces: list[list[I64]] = [[]]
    origins, axes, joints, lower, upper, urdf_vel = [], [], [], [], [], []
    while True:
        v, f = _link_surface(links[link], files, offset)
        body_verts[-1] += v
        body_faces[-1] += f
        kids = children.get(link, [])
        if not kids:
            break
        if len(kids) > 1:
            names = ", ".join(f"'{k.name}'" for k in kids[:4])
            raise _fail(f"not a serial chain: link '{link}' has {len(kids)} child joints "
                        f"({names})")
        j = kids[0]
        if j.mimic is not None:
            raise _fail(f"joint '{j.name}' mimics another joint; only independent revolute "
                        "joints are supported")
        if j.type == "fixed":
            offset = offset @ _matrix(j.origin)
        elif j.type == "revolute":
            axis = np.asarray(j.axis if j.axis is not None else [1.0, 0.0, 0.0], np.float64)
            n = float(np.linalg.norm(axis))
            if not n > 0:
                raise _fail(f"joint '{j.name}' has a zero axis")
            lim = j.limit
            lo = None if lim is None else lim.lower
            hi = None if lim is None else lim.upper
            if lo is None or hi is None or not (math.isfinite(lo) and math.isfinite(hi)
                                                and lo < hi):
                raise _fail(f"joint '{j.name}' has no usable position limits "
                            f"(lower {lo}, upper {hi})")
            origins.append(offset @ _matrix(j.origin))
            axes.append(axis / n)
            joints.append(j.name)
            lower.append(float(lo))
            upper.append(float(hi))
            urdf_vel.append(lim.velocity)
            offset = np.eye(4)
            body_links.append(j.child)
            body_verts.append([])
            body_faces.append([])
        else:
            raise _fail(f"joint '{j.name}' is {j.type}; only revolute (and fixed) joints are "
                        "supported")
        link = j.child
    if len(joints) != N_JOINTS:
        raise _fail(f"the chain has {len(joints)} revolute joints; antpath needs a serial "
                    f"chain of exactly {N_JOINTS}")
    vel = np.full(N_JOINTS, np.nan)
    acc = np.full(N_JOINTS, np.nan)
    for i, name in enumerate(joints):
        row = _limits_row(limits, name)
        if row.get("max_velocity") is not None:
            vel[i] = _positive(row["max_velocity"], f"joint_limits.{name}.max_velocity")
        elif urdf_vel[i] is not None:
            vel[i] = _positive(urdf_vel[i], f"joint '{name}' velocity limit")
        if row.get("max_acceleration") is not None:
            acc[i] = _positive(row["max_acceleration"], f"joint_limits.{name}.max_acceleration")
    bodies = tuple(_merge(name, v, f) for name, v, f in
                   zip(body_links, body_verts, body_faces, strict=True))
    return RobotModel(name=robot.name, joint_names=tuple(joints), link_names=tuple(body_links),
                      origins=np.ascontiguousarray(np.stack(origins)),
                      axes=np.ascontiguousarray(np.stack(axes)), lower=np.array(lower),
                      upper=np.array(upper), velocity=vel, acceleration=acc, bodies=bodies)
