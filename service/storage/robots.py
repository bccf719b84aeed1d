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
from antpath.geometry.robot.spec import RobotLoader, RobotSource, content_digest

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


def _recording(files: MeshFiles, seen: dict[str, bytes]) -> MeshFiles:
    """``files`` that remembers every file it served (for the model's content digest)."""

    def read(name: str) -> bytes:
        data = files(name)
        seen[name] = data
        return data

    return read


def file_robot_loader(base: Path) -> RobotLoader:
    """A ``load_robot`` callback for :func:`antpath.geometry.scene.parse_scene` (CLI, facade).

    ``model`` names a built-in robot; ``urdf`` a URDF file relative to ``base`` (the scene
    file's folder), its meshes relative to the URDF. ``robot_id`` (a robot stored by the
    API's ``POST /robots``) is the API's: the server passes its own loader; here it is
    refused with a one-line error.

    Returns
    -------
    callable
        ``load(robot_mapping, field_path) -> RobotSource``; the digest is
        ``"builtin:<name>"`` or the sha256 of the URDF text and its mesh files.
    """

    def load(body: Any, field: str) -> RobotSource:
        if "model" in body:
            name = body["model"]
            try:
                return RobotSource(builtin_model(name), f"builtin:{name}")
            except RobotError as exc:
                raise RobotError(exc.message, field=field) from None
        if "urdf" in body:
            path = base / str(body["urdf"])
            try:
                text = path.read_text(encoding="utf-8")
            except (OSError, UnicodeDecodeError) as exc:
                raise RobotError(f"cannot read the URDF {body['urdf']!r}: "
                                 f"{getattr(exc, 'strerror', None) or exc}", field=field) \
                    from None
            side = path.parent / "joint_limits.yaml"
            ltext = side.read_text(encoding="utf-8") if side.is_file() else None
            seen: dict[str, bytes] = {}
            try:
                model = build_model(text, _recording(_folder_files(path.parent), seen),
                                    limits=_limits(ltext, side.name))
            except RobotError as exc:
                raise RobotError(exc.message, field=field) from None
            if ltext is not None:
                seen["joint_limits.yaml"] = ltext.encode("utf-8")
            return RobotSource(model, content_digest(text, seen))
        raise RobotError("'robot_id' names a robot stored by the API (POST /robots); on the "
                         "command line give 'model' or 'urdf'", field=field)

    return load
