"""The built-in robot library and URDF files on disk: reads the text and the meshes.

The geometry layer (:func:`antpath.geometry.robot.model.build_model`) is handed the URDF
text, a mesh callable and the joint limits; this module is where those are read: from the
package data under ``service/robots/<model>/`` (``importlib.resources``) for a built-in
model, or from the file system for a URDF path (meshes relative to the URDF file).

A scene's ``robot`` entry names its arm by ``model`` (built in), ``urdf`` (a file, CLI and
facade only) or ``robot_id`` (uploaded to the API, ``POST /robots``); :func:`robot_loader`
is the :data:`antpath.geometry.robot.spec.RobotLoader` that resolves them into a
:class:`~antpath.geometry.robot.spec.RobotSource`. A URDF robot resolves into a
:class:`UrdfRobot`, which also keeps the files it was built from, so that a recording can
carry them and ``antpath replay --verify`` rebuild the very same model.
Built-in models: KHI's RS013N and RS007N (BSD-3-Clause, ``service/robots/LICENSE-khi_robot``).
"""

from __future__ import annotations

import posixpath
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from antpath.geometry.errors import RobotError
from antpath.geometry.robot.model import MeshFiles, RobotModel, build_model
from antpath.geometry.robot.spec import RobotLoader, RobotSource, content_digest

__all__ = ["BUILTIN", "BUILTIN_INFO", "LIMITS_KEY", "UrdfRobot", "builtin_model",
           "builtin_source", "file_robot_loader", "fixed_loader", "load_robot",
           "mesh_reference_path", "parse_limits", "robot_loader", "scene_robot",
           "source_from_files", "stored_source", "urdf_model", "urdf_source"]

# model name -> (folder under service/robots, URDF file name)
BUILTIN: dict[str, tuple[str, str]] = {
    "khi-rs013n": ("khi-rs013n", "rs013n.urdf"),
    "khi-rs007n": ("khi-rs007n", "rs007n.urdf"),
}


def mesh_reference_path(name: str) -> str:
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
        rel = mesh_reference_path(name)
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


def parse_limits(text: str | None, where: str) -> dict[str, Any] | None:
    """Parse a ``joint_limits.yaml`` text (None: there is none) into its mapping."""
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
                       limits=parse_limits(limits.read_text(encoding="utf-8")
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
    return build_model(text, _folder_files(path.parent), limits=parse_limits(ltext, side.name))


def load_robot(model: str | None = None, *, urdf: Path | None = None) -> RobotModel:
    """A built-in model by name, or a URDF file (exactly one of the two)."""
    if (model is None) == (urdf is None):
        raise RobotError("give either a built-in model name or a URDF path",
                         field="robot.model")
    return builtin_model(model) if model is not None else urdf_model(Path(urdf))  # type: ignore[arg-type]




# ----------------------------------------------------------------------------- sources

#: What is known of the built-in robots beyond their URDF: a display name and the reach
#: (metres, the maker's figure for the wrist centre).
BUILTIN_INFO: dict[str, tuple[str, float]] = {
    "khi-rs013n": ("Kawasaki RS013N", 1.46),
    "khi-rs007n": ("Kawasaki RS007N", 0.73),
}

#: The key of a ``joint_limits.yaml`` among a URDF robot's files (no mesh reference has it).
LIMITS_KEY = "<joint_limits.yaml>"


@dataclass(frozen=True, eq=False)
class UrdfRobot(RobotSource):
    """A robot built from URDF text and the files it names, kept to be recorded.

    Attributes
    ----------
    model, digest
        As :class:`RobotSource`; ``digest`` is
        :func:`antpath.geometry.robot.spec.content_digest` of the URDF text and
        :attr:`files` (the same files give the same digest, wherever they came from).
    urdf_name : str
        The URDF's file name (for messages and the recording).
    urdf_text : str
        The URDF document.
    files : mapping of str to bytes
        Every file the model was built from: each mesh reference exactly as the URDF writes
        it, and the ``joint_limits.yaml`` beside the URDF under :data:`LIMITS_KEY`.
    """

    urdf_name: str
    urdf_text: str
    files: Mapping[str, bytes]


def source_from_files(urdf_name: str, urdf_text: str, read: MeshFiles,
                      limits_text: str | None, *, field: str = "robot") -> UrdfRobot:
    """Build a URDF robot, keeping every file the build reads.

    Parameters
    ----------
    urdf_name : str
        The URDF's file name.
    urdf_text : str
        The document.
    read : callable
        Mesh reference (as written in the URDF) -> bytes.
    limits_text : str or None
        The ``joint_limits.yaml`` text, when there is one.
    field : str
        The field refusals are reported under.

    Raises
    ------
    RobotError
        ``build_model`` refuses the model (``field`` set).
    """
    seen: dict[str, bytes] = {}

    def keep(ref: str) -> bytes:
        data = read(ref)
        seen[ref] = data
        return data

    try:
        model = build_model(urdf_text, keep, limits=parse_limits(limits_text,
                                                                 "joint_limits.yaml"))
    except RobotError as exc:
        raise RobotError(f"{urdf_name}: {exc.message}", field=field) from None
    files = dict(sorted(seen.items()))
    if limits_text is not None:
        files[LIMITS_KEY] = limits_text.encode("utf-8")
    return UrdfRobot(model=model, digest=content_digest(urdf_text, files), urdf_name=urdf_name,
                     urdf_text=urdf_text, files=files)


def builtin_source(name: str, *, field: str = "robot.model") -> RobotSource:
    """A built-in robot as a scene's source (digest ``builtin:<name>``)."""
    try:
        model = builtin_model(name)
    except RobotError as exc:
        raise RobotError(exc.message, field=field) from None
    return RobotSource(model=model, digest=f"builtin:{name}")


def urdf_source(path: Path, *, field: str = "robot.urdf") -> UrdfRobot:
    """A robot from a URDF file on disk (meshes and ``joint_limits.yaml`` beside it)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise RobotError(f"cannot read the URDF {path.name}: "
                         f"{getattr(exc, 'strerror', None) or exc}", field=field) from None
    side = path.parent / "joint_limits.yaml"
    try:
        limits = side.read_text(encoding="utf-8") if side.is_file() else None
    except (OSError, UnicodeDecodeError) as exc:
        raise RobotError(f"cannot read {side.name}: {exc}", field=field) from None
    return source_from_files(path.name, text, _folder_files(path.parent), limits, field=field)


@lru_cache(maxsize=8)
def _stored(path: Path) -> UrdfRobot:
    return urdf_source(path, field="robot.robot_id")  # content-addressed: never changes


def stored_source(store: Any, robot_id: str, *, field: str = "robot.robot_id") -> UrdfRobot:
    """An uploaded robot (``POST /robots``) by its id, from the store's folder (cached).

    Parameters
    ----------
    store : antpath.service.storage.store.Store
        The API's store.
    robot_id : str
        The id the upload returned.

    Raises
    ------
    RobotError
        No robot of that id is stored, or its files are gone (``field`` set).
    """
    row = store.find_robot(str(robot_id))
    if row is None:
        raise RobotError(f"no uploaded robot {robot_id!r} (POST /robots returns the id; "
                         "built-in robots are named by robot.model)", field=field)
    path = Path(store.robot_dir(row.id)).joinpath(*row.urdf.split("/"))
    if not path.is_file():
        raise RobotError(f"the files of robot {row.id} are missing from the data directory",
                         field=field)
    try:
        return _stored(path)
    except RobotError as exc:
        raise RobotError(exc.message, field=field) from None


def robot_loader(*, base_dir: Path | None = None, store: Any = None) -> RobotLoader:
    """The :data:`RobotLoader` of a scene: ``model``, ``urdf`` or ``robot_id``.

    Parameters
    ----------
    base_dir : Path, optional
        Where ``urdf`` paths are relative to (the scene file's folder). None (the API):
        ``urdf`` is refused, a service never reads paths a request names.
    store : Store, optional
        Where ``robot_id`` is looked up (the API). None (the CLI): ``robot_id`` is refused.
    """

    def load(entry: Mapping[str, Any], field: str) -> RobotSource:
        if entry.get("model") is not None:
            return builtin_source(str(entry["model"]), field=field)
        if entry.get("robot_id") is not None:
            if store is None:
                raise RobotError("robot_id names a robot uploaded to the API (POST /robots); "
                                 "here give 'model' or 'urdf'", field=field)
            return stored_source(store, str(entry["robot_id"]), field=field)
        if entry.get("urdf") is not None:
            if base_dir is None:
                raise RobotError("the API reads no file paths: upload the URDF and its "
                                 "meshes as a zip (POST /robots) and name it by robot_id",
                                 field=field)
            p = Path(str(entry["urdf"]))
            return urdf_source(p if p.is_absolute() else Path(base_dir) / p, field=field)
        raise RobotError("needs one of 'model', 'urdf' or 'robot_id'", field=field)

    return load


def file_robot_loader(base: Path) -> RobotLoader:
    """The :data:`RobotLoader` of the CLI and the facade.

    ``model`` or ``urdf`` (relative to ``base``, the scene file's folder); ``robot_id`` is
    the API's and refused here.
    """
    return robot_loader(base_dir=Path(base))


def scene_robot(doc: Mapping[str, Any], *, store: Any = None,
                base_dir: Path | None = None) -> RobotSource | None:
    """The resolved robot of a scene document (None without a ``robot`` entry).

    For jobs that run where the store is not (a worker of the executor seam): resolve here,
    ship the :class:`RobotSource` (picklable: the model's arrays and, for a URDF robot, its
    files) and hand :func:`fixed_loader` of it to ``parse_scene`` there.

    Raises
    ------
    RobotError
        As :func:`robot_loader` (``field`` ``robot.model``, ``robot.robot_id``, ...).
    """
    entry = doc.get("robot")
    if not isinstance(entry, Mapping):
        return None
    key = next((k for k in ("model", "urdf", "robot_id") if entry.get(k) is not None), "model")
    return robot_loader(base_dir=base_dir, store=store)(entry, f"robot.{key}")


def fixed_loader(source: RobotSource | None) -> RobotLoader | None:
    """A :data:`RobotLoader` that returns ``source`` (resolved elsewhere: :func:`scene_robot`)."""
    if source is None:
        return None

    def load(entry: Mapping[str, Any], field: str) -> RobotSource:
        return source

    return load
