"""The built-in robot library and URDF files on disk: reads the text and the meshes.

The geometry layer (:func:`antpath.geometry.robot.model.build_model`) is handed the URDF
text, a mesh callable and the joint limits; this module is where those are read: from the
package data under ``service/robots/<model>/`` (``importlib.resources``) for a built-in
model, or from the file system for a URDF path (meshes relative to the URDF file).
Built-in models: KHI's RS013N and RS007N (BSD-3-Clause, ``service/robots/LICENSE-khi_robot``).
"""

from __future__ import annotations

import posixpath
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from antpath.geometry.errors import RobotError
from antpath.geometry.robot.model import MeshFiles, RobotModel, build_model

# model name -> (folder under service/robots, URDF file name)
BUILTIN: dict[str, tuple[str, str]] = {
    "khi-rs013n": ("khi-rs013n", "rs013n.urdf"),
    "khi-rs007n": ("khi-rs007n", "rs007n.urdf"),
}


def _relative(name: str) -> str:
    """A URDF mesh reference as a path relative to the URDF's folder.

    ``package://pkg/sub/x.stl`` becomes ``sub/x.stl`` (the package's own folder is the
    URDF's, as in the built-in models); ``file://`` is dropped.
    """
    if name.startswith("package://"):
        name = name[len("package://"):].split("/", 1)[-1]
    elif name.startswith("file://"):
        name = name[len("file://"):]
    return posixpath.normpath(name)


def _folder_files(root: Any) -> MeshFiles:
    """Mesh bytes from a folder (a ``Path`` or an importlib Traversable)."""

    def read(name: str) -> bytes:
        rel = _relative(name)
        if isinstance(root, Path):
            node: Any = root / rel  # an absolute reference stays absolute
        elif rel.startswith("..") or posixpath.isabs(rel):
            raise FileNotFoundError(name)  # package data: only files inside the model's folder
        else:
            node = root
            for part in rel.split("/"):
                node = node.joinpath(part)
        try:
            return bytes(node.read_bytes())
        except (FileNotFoundError, IsADirectoryError, NotADirectoryError):
            raise FileNotFoundError(name) from None

    return read


def _limits(text: str | None, where: str) -> dict[str, Any] | None:
    if text is None:
        return None
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise RobotError(f"{where}: not valid YAML ({str(exc).splitlines()[0]})",
                         field="robot") from None
    if doc is not None and not isinstance(doc, dict):
        raise RobotError(f"{where}: expected a mapping of joints", field="robot")
    return doc


@lru_cache(maxsize=8)
def builtin_model(name: str) -> RobotModel:
    """A built-in robot by name (``"khi-rs013n"``, ``"khi-rs007n"``), cached.

    Raises
    ------
    RobotError
        An unknown name (the message lists the known ones).
    """
    if name not in BUILTIN:
        known = ", ".join(f'"{k}"' for k in BUILTIN)
        raise RobotError(f"unknown robot model {name!r}; built-in models: {known}",
                         field="robot.model")
    folder, urdf = BUILTIN[name]
    root = resources.files("antpath.service.robots").joinpath(folder)
    limits = root.joinpath("joint_limits.yaml")
    return build_model(root.joinpath(urdf).read_text(encoding="utf-8"), _folder_files(root),
                       limits=_limits(limits.read_text(encoding="utf-8")
                                      if limits.is_file() else None,
                                      f"{name}/joint_limits.yaml"))


def urdf_model(path: Path, *, limits: Path | None = None) -> RobotModel:
    """A robot from a URDF file; its meshes are read relative to the file's folder.

    Parameters
    ----------
    path : Path
        The URDF file.
    limits : Path, optional
        A ``joint_limits.yaml``; default: the one beside the URDF, when present.

    Raises
    ------
    RobotError
        The file cannot be read, or :func:`build_model` refuses the model.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise RobotError(f"cannot read the URDF {path.name}: {exc}", field="robot.urdf") \
            from None
    side = limits if limits is not None else path.parent / "joint_limits.yaml"
    ltext = side.read_text(encoding="utf-8") if side.is_file() else None
    return build_model(text, _folder_files(path.parent), limits=_limits(ltext, side.name))


def load_robot(model: str | None = None, *, urdf: Path | None = None) -> RobotModel:
    """A built-in model by name, or a URDF file (exactly one of the two)."""
    if (model is None) == (urdf is None):
        raise RobotError("give either a built-in model name or a URDF path",
                         field="robot.model")
    return builtin_model(model) if model is not None else urdf_model(Path(urdf))  # type: ignore[arg-type]


# ----------------------------------------------------------------------------- stored robots
# Robots uploaded to the API (POST /robots, service/storage/robotzip.py) live unpacked in the
# store's ``robots/<robot_id>/`` folder; a scene names one by ``robot_id``.

#: What is known of the built-in robots beyond their URDF: a display name and the reach
#: (metres, the maker's figure for the wrist centre).
BUILTIN_INFO: dict[str, tuple[str, float]] = {
    "khi-rs013n": ("Kawasaki RS013N", 1.46),
    "khi-rs007n": ("Kawasaki RS007N", 0.73),
}


def resolve_robot(store: Any, robot_id: str) -> Path:
    """The URDF file of an uploaded robot (its meshes beside it, as uploaded).

    Parameters
    ----------
    store : antpath.service.storage.store.Store
        The API's store.
    robot_id : str
        The id ``POST /robots`` returned.

    Returns
    -------
    Path
        ``<data dir>/robots/<robot_id>/<the URDF's path in the zip>``; load it with
        :func:`urdf_model`.

    Raises
    ------
    RobotError
        No robot of that id is stored (``field="robot.robot_id"``), or its folder is gone.
    """
    row = store.find_robot(str(robot_id))
    if row is None:
        raise RobotError(f"no uploaded robot {robot_id!r} (POST /robots returns the id; "
                         f"built-in models are named by robot.model)",
                         field="robot.robot_id")
    path = Path(store.robot_dir(row.id)).joinpath(*row.urdf.split("/"))
    if not path.is_file():
        raise RobotError(f"the files of robot {row.id} are missing from the data directory",
                         field="robot.robot_id")
    return path


@lru_cache(maxsize=16)
def _stored_model(path: Path) -> RobotModel:
    return urdf_model(path)  # the folder is content-addressed: a path's model never changes


def robot_model(store: Any, robot_id: str) -> RobotModel:
    """A built-in robot by name or an uploaded one by id (cached), for the API."""
    if robot_id in BUILTIN:
        return builtin_model(robot_id)
    return _stored_model(resolve_robot(store, robot_id))
