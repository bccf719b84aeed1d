"""An uploaded robot: a zip of one URDF and the meshes it names, unpacked and validated.

``read_robot_zip(data)`` is what ``POST /robots`` runs before anything is stored. It reads
the archive in memory (never extracting onto the disk before it is accepted), refuses what
is unsafe or not a robot antpath can plan for, and builds the model exactly as a stored robot
will be loaded later (:func:`antpath.service.storage.robots.urdf_model` on the unpacked
folder): mesh references are resolved relative to the URDF's folder, ``package://pkg/x``
as ``x`` there, and only files of the archive are ever read.

Refused (one line, ``field="file"``):

* bytes that are not a zip archive, an encrypted entry, a link entry, an entry whose path is
  absolute or leaves the archive (``..``), two entries with the same path;
* more than :data:`MAX_FILES` files or :data:`MAX_BYTES` bytes unpacked (a zip bomb);
* no ``.urdf`` file, or more than one (a ``.xacro`` alone is named: it must be expanded);
* everything :func:`antpath.geometry.robot.model.build_model` refuses (not a serial chain of
  exactly six revolute joints, prismatic/continuous/planar/floating/mimic joints, missing or
  unusable limits, a collision mesh that is missing or unreadable);
* a visual mesh the URDF names that the archive does not hold.

The robot's id is the sha256 of its content: the sorted paths with each file's sha256
(:func:`content_digest`), so the same files zipped twice (other dates, other compression)
are stored once.
"""

from __future__ import annotations

import hashlib
import io
import posixpath
import stat
import zipfile
from collections.abc import Callable
from dataclasses import dataclass

from antpath.geometry.errors import RobotError
from antpath.geometry.robot.model import RobotModel
from antpath.service.errors import UserError
from antpath.service.storage.robots import UrdfRobot, mesh_reference_path, source_from_files

__all__ = ["MAX_BYTES", "MAX_FILES", "RobotBundle", "content_digest", "read_robot_zip"]

#: Most files a robot archive may hold, and most bytes they may unpack to.
MAX_FILES = 2000
MAX_BYTES = 512 * 1024 * 1024
_IGNORED = ("__MACOSX/",)


@dataclass(frozen=True, eq=False)
class RobotBundle:
    """A validated robot archive.

    Attributes
    ----------
    id : str
        sha256 hex of the content (:func:`content_digest`).
    urdf : str
        The URDF's path inside the archive (``/``-separated).
    files : dict of str to bytes
        Every file of the archive by its normalised path.
    source : UrdfRobot
        The model as the planner will load it, its digest and the files it was built from.
    """

    id: str
    urdf: str
    files: dict[str, bytes]
    source: UrdfRobot

    @property
    def model(self) -> RobotModel:
        """The robot model."""
        return self.source.model


def _fail(message: str) -> UserError:
    return UserError(message, field="file")


def content_digest(files: dict[str, bytes]) -> str:
    """sha256 hex over the sorted ``path NUL sha256(data) LF`` lines of the files."""
    h = hashlib.sha256()
    for path in sorted(files):
        h.update(path.encode("utf-8") + b"\0" + hashlib.sha256(files[path]).hexdigest()
                 .encode("ascii") + b"\n")
    return h.hexdigest()


def _entries(data: bytes) -> dict[str, bytes]:
    try:
        archive = zipfile.ZipFile(io.BytesIO(data))
    except (zipfile.BadZipFile, zipfile.LargeZipFile, ValueError, EOFError):
        raise _fail("the upload is not a zip archive (a URDF and its meshes, zipped)") \
            from None
    files: dict[str, bytes] = {}
    total = 0
    with archive:
        infos = [i for i in archive.infolist()
                 if not i.is_dir() and not i.filename.startswith(_IGNORED)]
        if len(infos) > MAX_FILES:
            raise _fail(f"the archive holds {len(infos)} files; at most {MAX_FILES} are "
                        "accepted")
        for info in infos:
            name = info.filename
            if info.flag_bits & 0x1:
                raise _fail(f"zip entry {name!r} is encrypted")
            if stat.S_ISLNK(info.external_attr >> 16):
                raise _fail(f"zip entry {name!r} is a link; links are refused")
            path = posixpath.normpath(name.replace("\\", "/"))
            if posixpath.isabs(path) or path == ".." or path.startswith("../") or \
                    ":" in path.split("/", 1)[0]:
                raise _fail(f"zip entry {name!r} lies outside the archive")
            if path in files:
                raise _fail(f"zip entry {name!r} appears twice")
            total += info.file_size
            if total > MAX_BYTES:
                raise _fail(f"the archive unpacks to more than {MAX_BYTES} bytes")
            try:
                with archive.open(info) as f:
                    body = f.read(info.file_size + 1)
            except (zipfile.BadZipFile, NotImplementedError, OSError, EOFError,
                    RuntimeError, ValueError) as exc:
                raise _fail(f"zip entry {name!r} cannot be read ({exc})") from None
            if len(body) != info.file_size:
                raise _fail(f"zip entry {name!r} is not the size its header says")
            files[path] = body
    if not files:
        raise _fail("the archive is empty")
    return files


def _resolver(files: dict[str, bytes], folder: str) -> tuple[Callable[[str], bytes],
                                                            Callable[[str], str]]:
    """``(read, where)``: a mesh reference of the URDF -> its bytes from the archive."""

    def where(ref: str) -> str:
        rel = mesh_reference_path(ref)
        return posixpath.normpath(posixpath.join(folder, rel)) if not \
            posixpath.isabs(rel) else rel

    def read(ref: str) -> bytes:
        path = where(ref)
        if path not in files:
            raise FileNotFoundError(ref)
        return files[path]

    return read, where


def read_robot_zip(data: bytes) -> RobotBundle:
    """Unpack and validate a robot archive (see the module's list of what is refused).

    Parameters
    ----------
    data : bytes
        The zip file.

    Returns
    -------
    RobotBundle

    Raises
    ------
    UserError, RobotError
        One line naming the problem, ``field="file"``.
    """
    if not data:
        raise _fail("the upload is empty (0 bytes)")
    files = _entries(data)
    urdfs = sorted(p for p in files if p.lower().endswith(".urdf"))
    if len(urdfs) != 1:
        if urdfs:
            raise _fail(f"the archive holds {len(urdfs)} URDF files ({', '.join(urdfs[:4])}); "
                        "it must hold exactly one")
        xacro = [p for p in files if p.lower().endswith(".xacro")]
        raise _fail("the archive holds no .urdf file" + (
            f" ({xacro[0]} is xacro: expand it to URDF first)" if xacro else ""))
    urdf = urdfs[0]
    try:
        text = files[urdf].decode("utf-8")
    except UnicodeDecodeError:
        raise _fail(f"{urdf} is not UTF-8 text") from None
    folder = posixpath.dirname(urdf)
    read, where = _resolver(files, folder)
    side = posixpath.join(folder, "joint_limits.yaml") if folder else "joint_limits.yaml"
    source = source_from_files(posixpath.basename(urdf), text, read,
                               files[side].decode("utf-8", "replace") if side in files else None,
                               field="file")
    _check_visuals(text, urdf, files, where)
    return RobotBundle(id=content_digest(files), urdf=urdf, files=files, source=source)


def _check_visuals(text: str, urdf: str, files: dict[str, bytes],
                   where: Callable[[str], str]) -> None:
    """Every visual mesh the URDF names is in the archive (collision meshes were read)."""
    import yourdfpy

    parsed = yourdfpy.URDF.load(io.BytesIO(text.encode("utf-8")), build_scene_graph=False,
                                load_meshes=False, build_collision_scene_graph=False)
    for link in parsed.robot.links:
        for vis in link.visuals or ():
            mesh = vis.geometry.mesh if vis.geometry is not None else None
            if mesh is not None and where(str(mesh.filename)) not in files:
                raise RobotError(f"{urdf}: link '{link.name}': its visual mesh "
                                 f"'{mesh.filename}' is missing from the archive",
                                 field="file")
