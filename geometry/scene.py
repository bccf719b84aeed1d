"""Scene documents: parse, validate, normalise and hash them.

A scene document is a JSON object (or an already parsed YAML mapping)::

    {"workspace": {"min": [x, y, z], "max": [x, y, z]},
     "cells": [nx, ny, nz]  or  "pitch": p,
     "tool": {"sphere": r}  or  {"box": [hx, hy, hz]},
     "connectivity": "26" | "18" | "6" | "paper",
     "obstacles": [...],
     "robot": {...}}                       # optional: the arm (geometry/robot/spec.py)

See :func:`parse_scene` for every field. The module is pure: mesh bytes are handed in by the
caller's ``load_mesh`` callback; nothing here touches the file system.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, TypeAlias

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:  # trimesh is imported when a mesh is read (a scene of shapes needs none)
    import trimesh

    from antpath.geometry.robot.spec import RobotLoader, RobotSpec

from antpath.geometry.budget import DEFAULT_MAX_MEMORY, check_budget
from antpath.geometry.errors import GridLimitError, MeshError, SceneError
from antpath.geometry.lattice import CONNECTIVITIES

__all__ = [
    "BoxObstacle",
    "CylinderObstacle",
    "MeshLoader",
    "MeshObstacle",
    "MeshSource",
    "Obstacle",
    "PointObstacle",
    "Scene",
    "SphereObstacle",
    "Tool",
    "as_mapping",
    "as_number",
    "as_vec3",
    "check_keys",
    "load_mesh_bytes",
    "mesh_summary",
    "parse_mesh_entry",
    "parse_scene",
    "placement_matrix",
    "scene_to_doc",
]

MESH_TYPES = ("stl", "obj", "ply")


@dataclass(frozen=True)
class MeshSource:
    """The bytes of one mesh file, as handed in by the caller.

    Attributes
    ----------
    name : str
        File name shown to users, e.g. ``"cart.stl"``.
    data : bytes
        The mesh file, byte for byte.
    file_type : str
        ``"stl"``, ``"obj"`` or ``"ply"``.
    """

    name: str
    data: bytes = field(repr=False)
    file_type: str

    @property
    def sha256(self) -> str:
        """Hex sha256 of :attr:`data`."""
        return hashlib.sha256(self.data).hexdigest()


MeshLoader: TypeAlias = Callable[[Mapping[str, Any], str], MeshSource]


@dataclass(frozen=True)
class Tool:
    """The moving tool; it translates only.

    Attributes
    ----------
    kind : {"sphere", "box"}
        Shape of the tool.
    size : (1,) or (3,) float64
        Radius of the sphere, or the half-extents of the axis-aligned box.
    """

    kind: str
    size: NDArray[np.float64]

    @property
    def reach(self) -> float:
        """Radius of the smallest ball around the tool centre holding the tool."""
        return float(np.linalg.norm(self.size)) if self.kind == "box" else float(self.size[0])


@dataclass(frozen=True, eq=False)
class MeshObstacle:
    """A triangle mesh placed in the scene.

    Attributes
    ----------
    source : MeshSource
        The file it came from.
    scale : (3,) float64
        Per-axis scale, applied first.
    position : (3,) float64
        Translation, applied last.
    rotation_deg : (3,) float64
        ``[rx, ry, rz]`` in degrees; the placement is ``T(position) Rz Ry Rx S(scale)``.
    mesh : trimesh.Trimesh
        The placed mesh (world coordinates).
    mesh_id : str or None
        Set when the document named the mesh by ``mesh_id`` (the API's form).
    cleaned : dict
        What loading dropped: ``{"dropped_degenerate": int, "dropped_duplicate": int}``.
    """

    source: MeshSource
    scale: NDArray[np.float64]
    position: NDArray[np.float64]
    rotation_deg: NDArray[np.float64]
    mesh: trimesh.Trimesh = field(repr=False)
    mesh_id: str | None = None
    cleaned: dict[str, int] = field(default_factory=dict)


@dataclass(frozen=True)
class BoxObstacle:
    """Axis-aligned box ``[min, max]``, each a (3,) float64."""

    min: NDArray[np.float64]
    max: NDArray[np.float64]


@dataclass(frozen=True)
class SphereObstacle:
    """Ball with ``center`` (3,) float64 and ``radius`` (float, may be 0)."""

    center: NDArray[np.float64]
    radius: float


@dataclass(frozen=True)
class CylinderObstacle:
    """Solid cylinder: ``center`` (3,) float64, ``radius``, full ``height`` along ``axis``."""

    center: NDArray[np.float64]
    radius: float
    height: float
    axis: str


@dataclass(frozen=True)
class PointObstacle:
    """The paper's point obstacles: ``indices`` (K,) int64, 0-based point indices."""

    indices: NDArray[np.int64]


Obstacle: TypeAlias = MeshObstacle | BoxObstacle | SphereObstacle | CylinderObstacle | PointObstacle


@dataclass(frozen=True, eq=False)
class Scene:
    """A validated, normalised scene.

    Attributes
    ----------
    workspace_min, workspace_max : (3,) float64
        Corners of the box that bounds the tool's centre (its walls are not obstacles).
    cells : tuple of int
        ``(nx, ny, nz)``.
    tool : Tool
        The tool shape.
    connectivity : str
        ``"26"``, ``"18"``, ``"6"`` or ``"paper"``.
    obstacles : tuple of Obstacle
        In document order.
    content_hash : str
        Hex sha256 of the canonical scene (meshes replaced by the sha256 of their bytes).
    safety_margin : float
        Clearance the planner keeps beyond the tool (default 0): planning uses
        :attr:`planning_tool`, the tool grown by it; the certificate requires the tool itself
        to stay more than ``safety_margin`` from every obstacle.
    units : str
        ``"m"`` or ``"mm"``: the length unit of every coordinate, size and distance of the
        scene (and of its plans); ``""`` when the document does not say (unitless, the
        paper's semantics). With units, the safety margin defaults to
        :data:`DEFAULT_MARGIN_M` (10 mm).
    robot : RobotSpec or None
        The arm that carries the tool (the document's ``robot`` entry, issue 24;
        :mod:`antpath.geometry.robot.spec`); the scene's units are then metres (``units``
        is ``"m"``). None: the
        tool flies alone, as before.
    """

    workspace_min: NDArray[np.float64]
    workspace_max: NDArray[np.float64]
    cells: tuple[int, int, int]
    tool: Tool
    connectivity: str
    obstacles: tuple[Obstacle, ...]
    content_hash: str
    safety_margin: float = 0.0
    units: str = ""
    robot: RobotSpec | None = None

    @property
    def planning_tool(self) -> Tool:
        """The tool grown by :attr:`safety_margin` (the sphere's radius, each half-extent)."""
        if self.safety_margin == 0.0:
            return self.tool
        return Tool(self.tool.kind, self.tool.size + self.safety_margin)

    @property
    def pitch(self) -> NDArray[np.float64]:
        """(3,) float64 cell size along X, Y, Z."""
        return (self.workspace_max - self.workspace_min) / np.asarray(self.cells, np.float64)

    @property
    def n_points(self) -> int:
        """Number of movement points ``nx*ny*nz``."""
        return int(np.prod(self.cells))

    def __repr__(self) -> str:
        """One line: cells, pitch, tool, connectivity, obstacles by kind (no arrays)."""
        nx, ny, nz = self.cells
        kinds: dict[str, int] = {}
        for ob in self.obstacles:
            kind = type(ob).__name__.removesuffix("Obstacle").lower()
            kinds[kind] = kinds.get(kind, 0) + 1
        obstacles = ", ".join(f"{n} {k}" for k, n in kinds.items()) or "none"
        tool = " x ".join(f"{float(s):.6g}" for s in np.atleast_1d(self.tool.size))
        margin = f", safety margin {self.safety_margin:g}" if self.safety_margin else ""
        return (f"Scene({nx} x {ny} x {nz} = {self.n_points:,} cells, pitch "
                f"{' x '.join(f'{float(p):.6g}' for p in self.pitch)}, tool "
                f"{self.tool.kind} {tool}, connectivity {self.connectivity}, obstacles: "
                f"{obstacles}{margin}, hash {self.content_hash[:12]})")


# ----------------------------------------------------------------------------- helpers


def _fail(field_path: str, message: str) -> SceneError:
    return SceneError(message, field=field_path)


def check_keys(obj: Mapping[str, Any], allowed: Sequence[str], where: str) -> None:
    """Refuse a key of ``obj`` not in ``allowed`` (SceneError naming ``where.key``)."""
    for key in obj:
        if not isinstance(key, str) or key not in allowed:
            path = f"{where}.{key}" if where else str(key)
            raise _fail(path, f"unknown key {key!r}; allowed: {', '.join(allowed)}")


def as_mapping(value: Any, where: str) -> Mapping[str, Any]:
    """``value`` when it is a mapping, else a SceneError naming ``where``."""
    if not isinstance(value, Mapping):
        raise _fail(where, f"must be an object, got {type(value).__name__}")
    return value


def as_number(value: Any, where: str, *, positive: bool = False,
            nonnegative: bool = False) -> float:
    """A finite number (optionally > 0 or >= 0) as float, else a SceneError naming ``where``."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise _fail(where, f"must be a number, got {type(value).__name__}")
    try:
        out = float(value)
    except OverflowError:
        raise _fail(where, "number is too large") from None
    if not math.isfinite(out):
        raise _fail(where, f"must be finite, got {value!r}")
    if positive and out <= 0:
        raise _fail(where, f"must be > 0, got {out:g}")
    if nonnegative and out < 0:
        raise _fail(where, f"must be >= 0, got {out:g}")
    return out


def as_vec3(value: Any, where: str, *, positive: bool = False,
          nonnegative: bool = False) -> NDArray[np.float64]:
    """A list of 3 numbers as a (3,) float64 array, else a SceneError naming ``where``."""
    if isinstance(value, str | bytes) or not isinstance(value, Sequence) or len(value) != 3:
        raise _fail(where, "must be a list of 3 numbers")
    return np.array([as_number(v, f"{where}[{i}]", positive=positive, nonnegative=nonnegative)
                     for i, v in enumerate(value)], np.float64)


def _integer(value: Any, where: str) -> int:
    if isinstance(value, bool):
        raise _fail(where, "must be an integer, got a boolean")
    if isinstance(value, float) and math.isfinite(value) and value.is_integer():
        value = int(value)
    if not isinstance(value, int):
        raise _fail(where, f"must be an integer, got {value!r}")
    return value


def placement_matrix(scale: NDArray[np.float64], position: NDArray[np.float64],
                     rotation_deg: NDArray[np.float64]) -> NDArray[np.float64]:
    """The 4x4 placement ``T(position) Rz Ry Rx S(scale)``.

    Parameters
    ----------
    scale, position, rotation_deg : (3,) float64
        Per-axis scale, translation and ``[rx, ry, rz]`` in degrees.

    Returns
    -------
    (4, 4) float64
        Homogeneous matrix acting on column vectors.
    """
    rx, ry, rz = np.radians(rotation_deg)
    cx, sx, cy, sy, cz, sz = np.cos(rx), np.sin(rx), np.cos(ry), np.sin(ry), np.cos(rz), np.sin(rz)
    mx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    my = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    mz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    out = np.eye(4)
    out[:3, :3] = mz @ my @ mx @ np.diag(scale)
    out[:3, 3] = position
    return out


def load_mesh_bytes(data: bytes, file_type: str, *, name: str,
                    field: str | None = None) -> trimesh.Trimesh:
    """Decode and validate one mesh file.

    Parameters
    ----------
    data : bytes
        The file contents.
    file_type : {"stl", "obj", "ply"}
        Format of ``data``.
    name : str
        File name used in error messages.
    field : str, optional
        Dotted field path for the error (defaults to ``name``).

    Returns
    -------
    trimesh.Trimesh
        The mesh with duplicate vertices merged and degenerate (height <= 1e-12) and
        duplicate faces removed; ``mesh.metadata["antpath_cleaned"]`` counts them
        (``dropped_degenerate``, ``dropped_duplicate``).

    Raises
    ------
    MeshError
        Empty or unreadable bytes (a truncated binary STL says how many of its triangles it
        holds; bytes that are no STL say so), no faces, non-finite vertices or only
        degenerate faces.
    """
    import trimesh

    where = field or name
    ftype = str(file_type).lower().lstrip(".")
    if ftype not in MESH_TYPES:
        raise MeshError(f"{name}: unsupported mesh type {file_type!r}; use stl, obj or ply",
                        field=where)
    if not isinstance(data, bytes | bytearray) or len(data) == 0:
        raise MeshError(f"{name}: the mesh file is empty", field=where)
    try:
        loaded = trimesh.load(io.BytesIO(bytes(data)), file_type=ftype, force="mesh",
                              process=False)
    except Exception as exc:  # trimesh raises many kinds on garbage
        problem = _stl_problem(bytes(data)) if ftype == "stl" else None
        raise MeshError(f"{name}: {problem or f'cannot read the {ftype} file ({exc})'}",
                        field=where) from None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        problem = _stl_problem(bytes(data)) if ftype == "stl" else None
        raise MeshError(f"{name}: {problem or 'the mesh has no triangles'}", field=where)
    vertices = np.asarray(loaded.vertices, np.float64)
    if not np.isfinite(vertices).all():
        raise MeshError(f"{name}: the mesh has non-finite vertex coordinates", field=where)
    faces = np.asarray(loaded.faces)
    if faces.ndim != 2 or faces.shape[1] != 3 or faces.dtype.kind not in "iu":
        raise MeshError(f"{name}: the faces are not triangles of vertex indices", field=where)
    bad = np.flatnonzero((faces < 0).any(axis=1) | (faces >= len(vertices)).any(axis=1))
    if bad.size:
        raise MeshError(f"{name}: face {int(bad[0])} refers to a vertex that does not exist "
                        f"(the file has {len(vertices)} vertices)", field=where)
    mesh = trimesh.Trimesh(vertices=vertices, faces=faces, process=True, validate=False)
    keep = mesh.nondegenerate_faces(height=1e-12)
    if not keep.any():
        raise MeshError(f"{name}: every triangle is degenerate (zero area)", field=where)
    degenerate = int((~keep).sum())
    # duplicates: the same three vertices (any order) as an earlier kept face
    f = np.asarray(mesh.faces, np.int64)
    _, first = np.unique(np.sort(f, axis=1), axis=0, return_index=True)
    unique = np.zeros(len(f), bool)
    unique[first] = True
    duplicate = int((keep & ~unique).sum())
    keep &= unique
    if not keep.all():
        mesh.update_faces(keep)
        mesh.remove_unreferenced_vertices()
    mesh.metadata["antpath_cleaned"] = {"dropped_degenerate": degenerate,
                                        "dropped_duplicate": duplicate}
    return mesh


def _stl_problem(data: bytes) -> str | None:
    """What is wrong with bytes that did not read as an STL (None: no better words)."""
    head = data[:80].lstrip().lower()
    n = len(data)
    if n < 84:
        if head.startswith(b"solid"):
            return "cannot read the ASCII STL: no complete facet (facet normal, outer loop, " \
                   "three vertex lines, endloop, endfacet)"
        return f"not an STL file: cannot read {n} bytes as ASCII STL (no 'solid' keyword) " \
               "or as binary STL (shorter than its 84-byte header)"
    claimed = int.from_bytes(data[80:84], "little")
    expected = 84 + 50 * claimed
    if n < expected:
        held = (n - 84) // 50
        if held > 0:
            rec = np.frombuffer(data[84:84 + 50 * min(held, 20)], np.uint8).reshape(-1, 50)
            xyz = rec[:, 12:48].copy().view("<f4")
            if np.isfinite(xyz).all() and float(np.abs(xyz).max()) < 1e12:
                return f"truncated binary STL: the file holds {held} of {claimed} triangles " \
                       f"({n} of {expected} bytes)"
    if head.startswith(b"solid") and n != expected:
        return "cannot read the ASCII STL: no complete facet (facet normal, outer loop, " \
               "three vertex lines, endloop, endfacet)"
    if n != expected:
        return f"not an STL file: cannot read it as ASCII STL (no 'solid' keyword) or as " \
               f"binary STL (its header claims {claimed} triangles = {expected} bytes, the " \
               f"file has {n})"
    return None


def mesh_summary(mesh: trimesh.Trimesh) -> dict[str, Any]:
    """Short description of a mesh for users.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Any mesh.

    Returns
    -------
    dict
        ``{"triangles": int, "bounds": [[x, y, z], [x, y, z]], "watertight": bool,
        "dropped_degenerate": int, "dropped_duplicate": int}`` (the last two: what
        :func:`load_mesh_bytes` dropped, 0 for other meshes).
    """
    cleaned = mesh.metadata.get("antpath_cleaned", {})
    return {"triangles": int(len(mesh.faces)),
            "bounds": np.asarray(mesh.bounds, np.float64).tolist(),
            "watertight": bool(mesh.is_watertight),
            "dropped_degenerate": int(cleaned.get("dropped_degenerate", 0)),
            "dropped_duplicate": int(cleaned.get("dropped_duplicate", 0))}


# ----------------------------------------------------------------------------- parsing

_TOP_KEYS = ("workspace", "cells", "pitch", "tool", "connectivity", "safety_margin",
             "obstacles", "units", "robot")
#: The length units a scene may state (issue 25), and the metres in one of each.
UNITS = {"m": 1.0, "mm": 1e-3}
#: The safety margin of a scene that states its units but no margin: 10 mm.
DEFAULT_MARGIN_M = 0.01


def parse_units(doc: Mapping[str, Any]) -> str:
    """The scene's ``units`` (``"m"``, ``"mm"``, or ``""`` when absent), checked.

    A scene with a ``robot`` is in metres (URDF's unit): ``"mm"`` there is refused.
    """
    units = doc.get("units")
    if units is None:
        return ""
    if not isinstance(units, str) or units not in UNITS:
        raise _fail("units", f"must be \"m\" or \"mm\", got {units!r}")
    if units != "m" and doc.get("robot") is not None:
        raise _fail("units", "a scene with a robot is in metres (the robot's URDF units): "
                             "say \"m\" or leave units out")
    return units
_MESH_KEYS = ("mesh", "mesh_id", "scale", "position", "rotation_deg")
_AXES = ("x", "y", "z")


def parse_mesh_entry(ob: Mapping[str, Any], where: str, load_mesh: MeshLoader | None,
                canon: list[Any]) -> MeshObstacle:
    """Read one mesh entry (``mesh``/``mesh_id``, ``scale``, ``position``, ``rotation_deg``).

    Appends its canonical form (the mesh's sha256 and placement) to ``canon``.
    """
    check_keys(ob, _MESH_KEYS, where)
    if "mesh" in ob and "mesh_id" in ob:
        raise _fail(where, "give either 'mesh' or 'mesh_id', not both")
    key = "mesh" if "mesh" in ob else "mesh_id"
    ref = ob[key]
    if not isinstance(ref, str) or not ref:
        raise _fail(f"{where}.{key}", "must be a non-empty string")
    raw_scale = ob.get("scale", 1.0)
    if isinstance(raw_scale, int | float) and not isinstance(raw_scale, bool):
        s = as_number(raw_scale, f"{where}.scale", positive=True)
        scale = np.array([s, s, s])
    else:
        scale = as_vec3(raw_scale, f"{where}.scale", positive=True)
    position = as_vec3(ob.get("position", [0, 0, 0]), f"{where}.position")
    rotation = as_vec3(ob.get("rotation_deg", [0, 0, 0]), f"{where}.rotation_deg")
    if load_mesh is None:
        raise _fail(f"{where}.{key}", "mesh obstacles need a mesh loader, none was given")
    source = load_mesh(ob, where)
    if not isinstance(source, MeshSource):
        raise MeshError("the mesh loader did not return a MeshSource", field=f"{where}.{key}")
    mesh = load_mesh_bytes(source.data, source.file_type, name=source.name,
                           field=f"{where}.{key}")
    mesh.apply_transform(placement_matrix(scale, position, rotation))
    if not np.isfinite(np.asarray(mesh.vertices)).all():
        raise _fail(f"{where}.scale", "the placed mesh has coordinates too large to represent "
                                      "(scale or position out of range)")
    sha = source.sha256
    canon.append({"mesh_sha256": sha, "scale": scale.tolist(), "position": position.tolist(),
                  "rotation_deg": rotation.tolist()})
    cleaned = dict(mesh.metadata.get("antpath_cleaned", {}))
    return MeshObstacle(source=source, scale=scale, position=position, rotation_deg=rotation,
                        mesh=mesh, mesh_id=ref if key == "mesh_id" else None, cleaned=cleaned)


def _parse_points(value: Any, where: str, n_points: int, canon: list[Any]) -> PointObstacle:
    if isinstance(value, Mapping):
        check_keys(value, ("from", "to"), where)
        for k in ("from", "to"):
            if k not in value:
                raise _fail(f"{where}.{k}", "missing")
        lo, hi = _integer(value["from"], f"{where}.from"), _integer(value["to"], f"{where}.to")
        for k, v in (("from", lo), ("to", hi)):
            if not 1 <= v <= n_points:
                raise _fail(f"{where}.{k}", f"point {v} is out of range 1..{n_points}")
        if hi < lo:
            raise _fail(f"{where}.to", f"'to' ({hi}) is smaller than 'from' ({lo})")
        numbers = np.arange(lo, hi + 1, dtype=np.int64)
    elif isinstance(value, Sequence) and not isinstance(value, str | bytes):
        if len(value) == 0:
            raise _fail(where, "must list at least one point number")
        if len(value) > n_points:
            raise _fail(where, f"lists {len(value)} points but the grid has {n_points}")
        numbers = np.array([_integer(v, f"{where}[{i}]") for i, v in enumerate(value)],
                           np.int64)
        bad = np.flatnonzero((numbers < 1) | (numbers > n_points))
        if bad.size:
            i = int(bad[0])
            raise _fail(f"{where}[{i}]", f"point {numbers[i]} is out of range 1..{n_points}")
    else:
        raise _fail(where, "must be a list of point numbers or {'from': a, 'to': b}")
    idx = np.unique(numbers - 1)
    canon.append({"points": (idx + 1).tolist()})
    return PointObstacle(indices=idx)


def _parse_obstacle(ob: Any, where: str, n_points: int, load_mesh: MeshLoader | None,
                    canon: list[Any]) -> Obstacle:
    ob = as_mapping(ob, where)
    if "mesh" in ob or "mesh_id" in ob:
        return parse_mesh_entry(ob, where, load_mesh, canon)
    kinds = [k for k in ("box", "sphere", "cylinder", "points") if k in ob]
    if len(kinds) != 1:
        check_keys(ob, ("mesh", "mesh_id", "box", "sphere", "cylinder", "points"), where)
        raise _fail(where, "needs exactly one of mesh, mesh_id, box, sphere, cylinder, points")
    kind = kinds[0]
    check_keys(ob, (kind,), where)
    w = f"{where}.{kind}"
    if kind == "points":
        return _parse_points(ob[kind], w, n_points, canon)
    body = as_mapping(ob[kind], w)
    if kind == "box":
        check_keys(body, ("min", "max"), w)
        for k in ("min", "max"):
            if k not in body:
                raise _fail(f"{w}.{k}", "missing")
        lo, hi = as_vec3(body["min"], f"{w}.min"), as_vec3(body["max"], f"{w}.max")
        bad = np.flatnonzero(hi < lo)
        if bad.size:
            raise _fail(f"{w}.max", f"max is below min along {_AXES[int(bad[0])]}")
        canon.append({"box": {"min": lo.tolist(), "max": hi.tolist()}})
        return BoxObstacle(min=lo, max=hi)
    if kind == "sphere":
        check_keys(body, ("center", "radius"), w)
        for k in ("center", "radius"):
            if k not in body:
                raise _fail(f"{w}.{k}", "missing")
        c = as_vec3(body["center"], f"{w}.center")
        r = as_number(body["radius"], f"{w}.radius", nonnegative=True)
        canon.append({"sphere": {"center": c.tolist(), "radius": r}})
        return SphereObstacle(center=c, radius=r)
    check_keys(body, ("center", "radius", "height", "axis"), w)
    for k in ("center", "radius", "height"):
        if k not in body:
            raise _fail(f"{w}.{k}", "missing")
    c = as_vec3(body["center"], f"{w}.center")
    r = as_number(body["radius"], f"{w}.radius", nonnegative=True)
    h = as_number(body["height"], f"{w}.height", nonnegative=True)
    axis = body.get("axis", "z")
    if axis not in _AXES:
        raise _fail(f"{w}.axis", f"must be 'x', 'y' or 'z', got {axis!r}")
    canon.append({"cylinder": {"center": c.tolist(), "radius": r, "height": h, "axis": axis}})
    return CylinderObstacle(center=c, radius=r, height=h, axis=axis)


def parse_scene(doc: Mapping[str, Any], *, load_mesh: MeshLoader | None = None,
                load_robot: RobotLoader | None = None, max_cells: int | None = None,
                max_memory: int | None = DEFAULT_MAX_MEMORY, budget_for: str = "plan") -> Scene:
    """Validate a scene document and build the :class:`Scene`.

    Parameters
    ----------
    doc : Mapping
        The document (see the module docstring). ``cells`` gives ``[nx, ny, nz]``;
        alternatively ``pitch`` gives ``cells = max(1, round(extent / pitch))`` per axis, and
        the actual pitch is then ``extent / cells`` (not exactly ``pitch``). ``tool`` defaults
        to the cell's own box (half-extents ``pitch / 2``); ``connectivity`` to ``"26"``.
        Obstacles: ``{"mesh": name | "mesh_id": sha, "scale", "position",
        "rotation_deg"}`` placed as ``T(position) Rz Ry Rx S(scale)`` (scale a number or 3
        numbers, default 1; rotations in degrees about the mesh's own origin, X first);
        ``{"box": {"min", "max"}}``; ``{"sphere": {"center", "radius"}}``;
        ``{"cylinder": {"center", "radius", "height", "axis"}}`` (full height, axis default
        "z"); ``{"points": [n, ...]}`` or ``{"points": {"from": a, "to": b}}`` (1-based,
        inclusive). ``units`` (``"m"`` or ``"mm"``, optional): the scene's length unit.
        ``safety_margin`` (>= 0; default 0, or 10 mm when ``units`` is given or a ``robot`` is):
        planned beyond the tool (see :attr:`Scene.safety_margin`).
    load_mesh : callable, optional
        ``load_mesh(obstacle_mapping, field_path) -> MeshSource``; required when the scene
        has mesh obstacles.
    load_robot : callable, optional
        ``load_robot(robot_mapping, field_path) -> RobotSource``
        (:data:`antpath.geometry.robot.spec.RobotLoader`); required when the scene has a
        ``robot`` entry (:func:`antpath.geometry.robot.spec.parse_robot`).
    max_cells : int, optional
        Upper limit of ``nx*ny*nz`` (default none).
    max_memory : int or None, optional
        Memory budget in bytes (default 8 GiB): a scene whose grid would need more to
        build or to plan on (:func:`geometry.budget.grid_memory`) is refused. None: no
        budget.
    budget_for : {"plan", "build"}, optional
        What ``max_memory`` must cover: building the grid and planning on it (default), or
        building it only (``antpath grid``).

    Returns
    -------
    Scene
        The validated scene.

    Raises
    ------
    SceneError
        Malformed or impossible document; ``.field`` names the field.
    GridLimitError
        Too many cells, or over the memory budget (the message says what it would need).
    MeshError
        A mesh cannot be read or is unusable.
    """
    doc = as_mapping(doc, "scene")
    stated = parse_units(doc)
    # a scene with a robot is in metres (URDF's unit) whether it says so or not
    units = stated or ("m" if doc.get("robot") is not None else "")
    check_keys(doc, _TOP_KEYS, "")
    if "workspace" not in doc:
        raise _fail("workspace", "missing")
    ws = as_mapping(doc["workspace"], "workspace")
    check_keys(ws, ("min", "max"), "workspace")
    for k in ("min", "max"):
        if k not in ws:
            raise _fail(f"workspace.{k}", "missing")
    lo, hi = as_vec3(ws["min"], "workspace.min"), as_vec3(ws["max"], "workspace.max")
    bad = np.flatnonzero(hi <= lo)
    if bad.size:
        raise _fail("workspace.max", f"must be above workspace.min along {_AXES[int(bad[0])]} "
                                     "(the workspace needs a positive volume)")
    extent = hi - lo
    if "cells" in doc and "pitch" in doc:
        raise _fail("cells", "give either 'cells' or 'pitch', not both")
    if "cells" in doc:
        raw = doc["cells"]
        if isinstance(raw, str | bytes) or not isinstance(raw, Sequence) or len(raw) != 3:
            raise _fail("cells", "must be a list of 3 integers [nx, ny, nz]")
        counts = [_integer(v, f"cells[{i}]") for i, v in enumerate(raw)]
        for i, c in enumerate(counts):
            if c <= 0:
                raise _fail(f"cells[{i}]", f"must be >= 1, got {c}")
    elif "pitch" in doc:
        p = as_number(doc["pitch"], "pitch", positive=True)
        ratio = extent / p
        if not np.all(ratio < 1e12):
            raise GridLimitError(f"pitch {p:g} gives far more than 10^12 cells per axis",
                                 field="pitch")
        counts = [max(1, round(float(x))) for x in ratio]
    else:
        raise _fail("cells", "missing: give 'cells' [nx, ny, nz] or 'pitch'")
    total = counts[0] * counts[1] * counts[2]
    cells_field = "cells" if "cells" in doc else "pitch"
    if max_cells is not None and total > max_cells:
        raise GridLimitError(f"{counts[0]}x{counts[1]}x{counts[2]} = {total} cells exceeds "
                             f"the limit of {max_cells}", field=cells_field)
    cells = (int(counts[0]), int(counts[1]), int(counts[2]))
    if max_memory is not None:
        check_budget(cells, str(doc.get("connectivity", "26")), int(max_memory),
                     field=cells_field, use=budget_for)
    pitch = extent / np.asarray(cells, np.float64)

    tool_doc = doc.get("tool")
    if tool_doc is None:
        tool = Tool("box", pitch / 2)
    else:
        tool_doc = as_mapping(tool_doc, "tool")
        check_keys(tool_doc, ("sphere", "box"), "tool")
        if len(tool_doc) != 1:
            raise _fail("tool", "needs exactly one of 'sphere' or 'box'")
        if "sphere" in tool_doc:
            r = as_number(tool_doc["sphere"], "tool.sphere", nonnegative=True)
            if 2 * r > extent.min():
                raise _fail("tool.sphere", f"a sphere of radius {r:g} does not fit in the "
                                           f"workspace (smallest extent {extent.min():g})")
            tool = Tool("sphere", np.array([r]))
        else:
            h = as_vec3(tool_doc["box"], "tool.box", nonnegative=True)
            if np.any(2 * h > extent):
                raise _fail("tool.box", "the box tool is larger than the workspace")
            tool = Tool("box", h)

    default_margin = DEFAULT_MARGIN_M / UNITS[units] if units else 0.0  # with units: 10 mm
    margin = as_number(doc.get("safety_margin", default_margin), "safety_margin",
                       nonnegative=True)
    grown = tool.size + margin
    if (2 * grown[0] > extent.min()) if tool.kind == "sphere" else bool(np.any(2 * grown > extent)):
        raise _fail("safety_margin", f"the tool grown by the safety margin {margin:g} does not "
                                     "fit in the workspace")

    conn = doc.get("connectivity", "26")
    if isinstance(conn, int) and not isinstance(conn, bool):
        conn = str(conn)
    if conn not in CONNECTIVITIES:
        raise _fail("connectivity", f"must be one of {', '.join(CONNECTIVITIES)}, got {conn!r}")

    raw_obs = doc.get("obstacles", [])
    if isinstance(raw_obs, str | bytes) or not isinstance(raw_obs, Sequence):
        raise _fail("obstacles", "must be a list")
    canon: list[Any] = []
    obstacles = tuple(_parse_obstacle(ob, f"obstacles[{i}]", total, load_mesh, canon)
                      for i, ob in enumerate(raw_obs))
    canonical = {"workspace": {"min": lo.tolist(), "max": hi.tolist()}, "cells": list(cells),
                 "tool": {tool.kind: tool.size.tolist()}, "connectivity": conn,
                 "obstacles": canon}
    if margin > 0:     # absent when 0: scenes without a margin keep their hashes
        canonical["safety_margin"] = margin
    robot = None
    if doc.get("robot") is not None:  # absent without a robot: those scenes keep their hashes
        from antpath.geometry.robot.spec import parse_robot

        robot = parse_robot(doc["robot"], load_robot=load_robot, load_mesh=load_mesh)
        canonical["robot"] = robot.canonical
    # a robot scene's stated units say nothing its robot does not: not hashed (its margin
    # is, when not 0)
    if stated and robot is None:  # absent when unitless: those scenes keep their hashes
        canonical["units"] = stated
    digest = hashlib.sha256(json.dumps(canonical, sort_keys=True, separators=(",", ":"))
                            .encode()).hexdigest()
    return Scene(workspace_min=lo, workspace_max=hi, cells=cells, tool=tool,
                 connectivity=conn, obstacles=obstacles, content_hash=digest,
                 safety_margin=margin, robot=robot, units=units)


def scene_to_doc(scene: Scene) -> dict[str, Any]:
    """The canonical document of a scene; ``parse_scene`` of it gives the same scene.

    Parameters
    ----------
    scene : Scene
        A parsed scene.

    Returns
    -------
    dict
        JSON-ready document with explicit ``cells``, ``tool`` and ``connectivity``; meshes as
        ``{"mesh": name, ...}`` or ``{"mesh_id": sha, ...}``; points 1-based.
    """
    obs: list[dict[str, Any]] = []
    for ob in scene.obstacles:
        if isinstance(ob, MeshObstacle):
            ref = {"mesh_id": ob.mesh_id} if ob.mesh_id else {"mesh": ob.source.name}
            obs.append({**ref, "scale": ob.scale.tolist(), "position": ob.position.tolist(),
                        "rotation_deg": ob.rotation_deg.tolist()})
        elif isinstance(ob, BoxObstacle):
            obs.append({"box": {"min": ob.min.tolist(), "max": ob.max.tolist()}})
        elif isinstance(ob, SphereObstacle):
            obs.append({"sphere": {"center": ob.center.tolist(), "radius": ob.radius}})
        elif isinstance(ob, CylinderObstacle):
            obs.append({"cylinder": {"center": ob.center.tolist(), "radius": ob.radius,
                                     "height": ob.height, "axis": ob.axis}})
        else:
            obs.append({"points": (ob.indices + 1).tolist()})
    tool: dict[str, Any] = ({"sphere": float(scene.tool.size[0])} if scene.tool.kind == "sphere"
                            else {"box": scene.tool.size.tolist()})
    out: dict[str, Any] = {"workspace": {"min": scene.workspace_min.tolist(),
                                         "max": scene.workspace_max.tolist()},
                           "cells": list(scene.cells), "tool": tool,
                           "connectivity": scene.connectivity, "obstacles": obs}
    if scene.safety_margin > 0 or scene.units:  # with units, an explicit 0 stays 0
        out["safety_margin"] = scene.safety_margin
    if scene.units:
        out["units"] = scene.units
    if scene.robot is not None:
        from antpath.geometry.robot.spec import robot_to_doc

        out["robot"] = robot_to_doc(scene.robot)
    return out
