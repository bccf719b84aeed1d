"""Reading scene files from disk for the CLI (the API reads meshes from its store)."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from antpath.geometry.budget import DEFAULT_MAX_MEMORY
from antpath.geometry.scene import MeshSource, Scene, parse_scene
from antpath.service.errors import UserError

MESH_TYPES = {".stl": "stl", ".obj": "obj", ".ply": "ply"}


def read_document(path: Path) -> dict[str, Any]:
    """Parse a JSON or YAML scene document."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise UserError(f"cannot read scene file: {exc}", field=str(path)) from exc
    try:
        doc = yaml.safe_load(text) if path.suffix.lower() in (".yaml", ".yml") else json.loads(
            text)
    except (yaml.YAMLError, json.JSONDecodeError, RecursionError) as exc:
        raise UserError(f"not a valid scene document: {str(exc).splitlines()[0]}",
                        field=str(path)) from exc
    if not isinstance(doc, dict):
        raise UserError("a scene document must be a JSON/YAML object", field=str(path))
    return doc


def file_mesh_loader(base: Path):
    """A ``load_mesh`` callback that reads ``{"mesh": path}`` relative to ``base``."""

    def load(ob: Any, field: str) -> MeshSource:
        ref = ob.get("mesh") if isinstance(ob, dict) else None
        if not isinstance(ref, str) or not ref:
            raise UserError("a mesh obstacle needs a file path in 'mesh' (mesh_id is for the "
                            "API)", field=f"{field}.mesh")
        path = (base / ref)
        kind = MESH_TYPES.get(path.suffix.lower())
        if kind is None:
            raise UserError(f"unsupported mesh type {path.suffix!r}; use .stl, .obj or .ply",
                            field=f"{field}.mesh")
        try:
            data = path.read_bytes()
        except OSError as exc:
            raise UserError(f"cannot read mesh file {ref!r}: {exc.strerror or exc}",
                            field=f"{field}.mesh") from exc
        return MeshSource(name=path.name, data=data, file_type=kind)

    return load


def robot_loader_for(doc: Any, base: Path) -> Any:
    """The file robot loader for a document with a ``robot`` entry, else None.

    (The robot library, trimesh and yourdfpy are imported only for scenes with a robot.)
    """
    if not isinstance(doc, Mapping) or doc.get("robot") is None:
        return None
    from antpath.service.storage.robots import file_robot_loader

    return file_robot_loader(base)


def load_scene_file(path: str | Path, *, max_cells: int | None = None,
                    max_memory: int | None = DEFAULT_MAX_MEMORY,
                    budget_for: str = "plan") -> Scene:
    """Read and parse a scene file; mesh and URDF paths are relative to the file."""
    p = Path(path)
    doc = read_document(p)
    return parse_scene(doc, load_mesh=file_mesh_loader(p.parent),
                       load_robot=robot_loader_for(doc, p.parent), max_cells=max_cells,
                       max_memory=max_memory, budget_for=budget_for)
