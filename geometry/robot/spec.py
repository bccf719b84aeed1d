"""The scene's ``robot`` entry: parsed and validated into a frozen :class:`RobotSpec`.

Pure: the robot model arrives through a callable (:data:`RobotLoader`) the caller hands to
:func:`antpath.geometry.scene.parse_scene`, as meshes do; the service layer resolves a
built-in name, a URDF path (CLI: relative to the scene file) or an API ``robot_id``. The
document (names are a contract, issue 24)::

    "robot": {
      "model": "khi-rs013n",            # or "urdf": "arm.urdf", or "robot_id": "<sha256>"
      "base": {"position": [0, 0, 0], "rotation_deg": [0, 0, 0]},
      "tcp": {"position": [0, 0, 0.15], "rotation_deg": [0, 0, 0]},
      "orientation": {"rotation_deg": [180, 0, 0], "spin": "free", "tilt_deg": 0},
      "tool_mesh": {"mesh": "tool.stl", "position": [...], ...},   # optional, flange frame
      "tcp_speed": 0.25                  # optional, m/s (the programs' and timing's)
    }

Units: metres and degrees (the scene is in metres when a robot is present). Frames:
``base`` places the robot's root link in the scene, ``tcp`` is the tool centre point in
the flange frame, ``orientation`` is the tool frame in the scene (fixed-axis X-Y-Z degrees,
``R = Rz Ry Rx``; ``[180, 0, 0]`` points the tool's z straight down).
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from antpath.geometry.errors import RobotError, SceneError

if TYPE_CHECKING:
    from antpath.geometry.robot.model import RobotModel
    from antpath.geometry.scene import MeshLoader, MeshObstacle

__all__ = ["ROBOT_KEYS", "RobotLoader", "RobotSource", "RobotSpec", "SPINS", "parse_robot",
           "robot_to_doc"]

F64 = NDArray[np.float64]

ROBOT_KEYS = ("model", "urdf", "robot_id", "base", "tcp", "orientation", "tool_mesh",
              "tcp_speed")
SPINS = ("fixed", "free")
_SOURCE_KEYS = ("model", "urdf", "robot_id")


@dataclass(frozen=True, eq=False)
class RobotSource:
    """A resolved robot model and the digest that identifies it in the scene's hash.

    Attributes
    ----------
    model : RobotModel
        The arm.
    digest : str
        Identity of the model's content: ``"builtin:<name>"`` for a built-in model, else
        the hex sha256 of the URDF text and the mesh files it names.
    """

    model: RobotModel
    digest: str


#: ``load_robot(robot_mapping, field_path) -> RobotSource``: resolves ``model``, ``urdf`` or
#: ``robot_id`` (the service layer's; raises an AntpathError naming the field).
RobotLoader = Callable[[Mapping[str, Any], str], RobotSource]


@dataclass(frozen=True, eq=False)
class RobotSpec:
    """The validated ``robot`` entry of a scene.

    Attributes
    ----------
    model, urdf, robot_id : str or None
        Exactly one is set: a built-in model name, a URDF path, or the API's stored robot.
    base_position, base_rotation_deg : (3,) float64
        The root link's pose in the scene (metres, fixed-axis X-Y-Z degrees).
    tcp_position, tcp_rotation_deg : (3,) float64
        The TCP in the flange frame.
    rotation_deg : (3,) float64
        The tool frame's orientation in the scene for the whole path.
    spin : {"fixed", "free"}
        ``"free"`` lets the planner turn the tool about its own z axis per vertex.
    tilt_deg : float
        Allowed tilt of the tool axis, degrees (0: none).
    tool_mesh : MeshObstacle or None
        The tool's body, placed in the flange frame (its ``mesh`` in flange coordinates).
    tcp_speed : float or None
        TCP speed, m/s (used by the programs and the timing; not by the path).
    source : RobotSource
        The resolved model.
    canonical : dict
        The canonical entry that enters the scene's content hash.
    """

    model: str | None
    urdf: str | None
    robot_id: str | None
    base_position: F64
    base_rotation_deg: F64
    tcp_position: F64
    tcp_rotation_deg: F64
    rotation_deg: F64
    spin: str
    tilt_deg: float
    tool_mesh: MeshObstacle | None
    tcp_speed: float | None
    source: RobotSource
    canonical: dict[str, Any]

    @property
    def robot_model(self) -> RobotModel:
        """The resolved :class:`RobotModel`."""
        return self.source.model

    @property
    def label(self) -> str:
        """Short name for messages: ``RS013N`` for ``khi-rs013n``, else the URDF's name."""
        if self.model:
            return self.model.split("-", 1)[-1].upper()
        return str(self.source.model.name)

    @property
    def base(self) -> F64:
        """(4, 4) float64: the base frame in the scene."""
        from antpath.geometry.robot.kinematics import pose_matrix

        return pose_matrix(self.base_position, self.base_rotation_deg)

    @property
    def tcp(self) -> F64:
        """(4, 4) float64: the TCP in the flange frame."""
        from antpath.geometry.robot.kinematics import pose_matrix

        return pose_matrix(self.tcp_position, self.tcp_rotation_deg)

    @property
    def tool_rotation(self) -> F64:
        """(3, 3) float64: the requested tool frame in the scene (before spin and tilt)."""
        from antpath.geometry.robot.kinematics import pose_matrix

        return pose_matrix(np.zeros(3), self.rotation_deg)[:3, :3]

    def tool_mesh_arrays(self) -> tuple[F64, NDArray[np.int64]] | None:
        """The tool body's (V, 3) vertices and (F, 3) faces in the flange frame, or None."""
        if self.tool_mesh is None:
            return None
        m = self.tool_mesh.mesh
        return (np.asarray(m.vertices, np.float64), np.asarray(m.faces, np.int64))


def _fail(where: str, message: str) -> SceneError:
    return SceneError(message, field=where)


def _pose(doc: Any, where: str) -> tuple[F64, F64]:
    from antpath.geometry.scene import as_mapping, as_vec3, check_keys

    body = as_mapping(doc, where)
    check_keys(body, ("position", "rotation_deg"), where)
    return (as_vec3(body.get("position", [0, 0, 0]), f"{where}.position"),
            as_vec3(body.get("rotation_deg", [0, 0, 0]), f"{where}.rotation_deg"))


def parse_robot(doc: Any, *, load_robot: RobotLoader | None,
                load_mesh: MeshLoader | None, where: str = "robot") -> RobotSpec:
    """Validate a scene's ``robot`` entry and resolve its model.

    Parameters
    ----------
    doc : Mapping
        The entry (see the module docstring).
    load_robot : callable or None
        Resolves the model (see :data:`RobotLoader`); required.
    load_mesh : callable or None
        Reads ``tool_mesh`` (the scene's mesh loader).
    where : str, optional
        The entry's field path.

    Returns
    -------
    RobotSpec

    Raises
    ------
    SceneError
        A malformed entry, ``.field`` naming the field (``robot.orientation.spin``, ...).
    RobotError
        The loader's refusal (unknown model, not a serial 6-axis chain, missing meshes).
    """
    from antpath.geometry.scene import as_mapping, as_number, as_vec3, check_keys, parse_mesh_entry

    body = as_mapping(doc, where)
    check_keys(body, ROBOT_KEYS, where)
    given = [k for k in _SOURCE_KEYS if k in body]
    if len(given) != 1:
        raise _fail(where, "needs exactly one of 'model' (a built-in robot), 'urdf' (a URDF "
                           "file) or 'robot_id' (a stored robot)"
                    + (f"; got {', '.join(given)}" if given else ""))
    key = given[0]
    ref = body[key]
    if not isinstance(ref, str) or not ref:
        raise _fail(f"{where}.{key}", "must be a non-empty string")
    base_p, base_r = _pose(body.get("base", {}), f"{where}.base")
    tcp_p, tcp_r = _pose(body.get("tcp", {}), f"{where}.tcp")
    orient = as_mapping(body.get("orientation", {}), f"{where}.orientation")
    check_keys(orient, ("rotation_deg", "spin", "tilt_deg"), f"{where}.orientation")
    rot = as_vec3(orient.get("rotation_deg", [180, 0, 0]), f"{where}.orientation.rotation_deg")
    spin = orient.get("spin", "fixed")
    if spin not in SPINS:
        raise _fail(f"{where}.orientation.spin", f"must be 'fixed' or 'free', got {spin!r}")
    tilt = as_number(orient.get("tilt_deg", 0.0), f"{where}.orientation.tilt_deg",
                   nonnegative=True)
    if tilt >= 90.0:
        raise _fail(f"{where}.orientation.tilt_deg", f"must be below 90 degrees, got {tilt:g}")
    speed = None
    if body.get("tcp_speed") is not None:
        speed = as_number(body["tcp_speed"], f"{where}.tcp_speed", positive=True)
    tool = None
    mesh_canon: list[Any] = []
    if body.get("tool_mesh") is not None:
        tool = parse_mesh_entry(as_mapping(body["tool_mesh"], f"{where}.tool_mesh"),
                           f"{where}.tool_mesh", load_mesh, mesh_canon)
        if not math.isfinite(float(np.abs(np.asarray(tool.mesh.vertices)).max())):
            raise _fail(f"{where}.tool_mesh", "the tool mesh has non-finite coordinates")
    if load_robot is None:
        raise _fail(f"{where}.{key}", "robot scenes need a robot loader, none was given")
    source = load_robot(body, f"{where}.{key}")
    if not isinstance(source, RobotSource):
        raise RobotError("the robot loader did not return a RobotSource", field=f"{where}.{key}")
    canonical: dict[str, Any] = {
        "source": source.digest,
        "base": {"position": base_p.tolist(), "rotation_deg": base_r.tolist()},
        "tcp": {"position": tcp_p.tolist(), "rotation_deg": tcp_r.tolist()},
        "orientation": {"rotation_deg": rot.tolist(), "spin": spin, "tilt_deg": tilt},
    }
    if mesh_canon:
        canonical["tool_mesh"] = mesh_canon[0]
    if speed is not None:
        canonical["tcp_speed"] = speed
    return RobotSpec(model=ref if key == "model" else None, urdf=ref if key == "urdf" else None,
                     robot_id=ref if key == "robot_id" else None, base_position=base_p,
                     base_rotation_deg=base_r, tcp_position=tcp_p, tcp_rotation_deg=tcp_r,
                     rotation_deg=rot, spin=str(spin), tilt_deg=tilt, tool_mesh=tool,
                     tcp_speed=speed, source=source, canonical=canonical)


def robot_to_doc(spec: RobotSpec) -> dict[str, Any]:
    """The canonical ``robot`` entry of a spec (``parse_robot`` of it gives the same spec)."""
    out: dict[str, Any] = {}
    for key in _SOURCE_KEYS:
        if getattr(spec, key) is not None:
            out[key] = getattr(spec, key)
    out["base"] = {"position": spec.base_position.tolist(),
                   "rotation_deg": spec.base_rotation_deg.tolist()}
    out["tcp"] = {"position": spec.tcp_position.tolist(),
                  "rotation_deg": spec.tcp_rotation_deg.tolist()}
    out["orientation"] = {"rotation_deg": spec.rotation_deg.tolist(), "spin": spec.spin}
    if spec.tilt_deg:
        out["orientation"]["tilt_deg"] = spec.tilt_deg
    if spec.tool_mesh is not None:
        ob = spec.tool_mesh
        ref = {"mesh_id": ob.mesh_id} if ob.mesh_id else {"mesh": ob.source.name}
        out["tool_mesh"] = {**ref, "scale": ob.scale.tolist(), "position": ob.position.tolist(),
                            "rotation_deg": ob.rotation_deg.tolist()}
    if spec.tcp_speed is not None:
        out["tcp_speed"] = spec.tcp_speed
    return out


def content_digest(urdf: str, files: Mapping[str, bytes]) -> str:
    """Hex sha256 of a URDF text and the mesh files it names (name -> bytes)."""
    h = hashlib.sha256(urdf.encode("utf-8"))
    h.update(json.dumps(sorted((k, hashlib.sha256(v).hexdigest()) for k, v in files.items()))
             .encode())
    return h.hexdigest()
