"""The API's operations behind the handlers: uploads, mesh intake, text exports, replay checks.

Nothing here knows of routes; handlers call these and turn the rows into response models.
"""

from __future__ import annotations

import hashlib
import io
import math
import os
from pathlib import Path
from typing import Any

from fastapi import Request
from pydantic import ValidationError
from starlette.datastructures import UploadFile
from starlette.formparsers import MultiPartException, MultiPartParser

from antpath.geometry.errors import MeshError
from antpath.geometry.grid import write_pre_txt
from antpath.geometry.scene import MESH_TYPES, load_mesh_bytes, mesh_summary
from antpath.service.errors import Conflict, UserError
from antpath.service.execution.jobs import Jobs
from antpath.service.server.models import (
    MeshOut,
    PlanIn,
    PlanOut,
    PlanResultOut,
    Progress,
    RunItem,
    SceneOut,
)
from antpath.service.storage.store import MeshRow, PlanRow, SceneRow, Store, write_atomic


def mesh_out(row: MeshRow) -> MeshOut:
    """The API model of a stored mesh row."""
    return MeshOut(id=row.id, sha256=row.id, filename=row.filename, format=row.format,  # type: ignore[arg-type]
                   size=row.size, created_at=row.created, **row.summary)


def scene_out(row: SceneRow) -> SceneOut:
    """The API model of a stored scene row (its grid's counts and the document)."""
    g = row.grid
    return SceneOut(id=row.id, content_hash=row.content_hash, cells_xyz=g["cells_xyz"],
                    connectivity=g["connectivity"], pitch=g["pitch"], workspace=g["workspace"],
                    grid={k: g[k] for k in ("cells", "free", "blocked", "edges")},  # type: ignore[arg-type]
                    mesh_ids=list(row.mesh_ids), document=row.doc, created_at=row.created)


def plan_out(row: PlanRow) -> PlanOut:
    """The API model of a stored plan row; ``result`` only once the plan is done."""
    progress = row.progress or {"done": 0, "total": None, "fraction": 0.0, "legs": [],
                                "tsp": None}
    return PlanOut(id=row.id, scene_id=row.scene_id, status=row.status,  # type: ignore[arg-type]
                   progress=Progress.model_validate(progress), error=row.error,  # type: ignore[arg-type]
                   result=(PlanResultOut.validate_python(row.result)
                           if row.status == "done" and row.result else None),
                   request=row.request,
                   created_at=row.created, started_at=row.started, finished_at=row.finished)


async def read_upload(request: Request, filename: str | None) -> tuple[str, bytes]:
    """The uploaded file's name and bytes, multipart (field ``file``) or a raw body."""
    ctype = request.headers.get("content-type", "")
    if ctype.startswith("multipart/form-data"):
        parser = MultiPartParser(request.headers, request.stream(), max_files=1, max_fields=8)
        try:
            form = await parser.parse()
        except MultiPartException as exc:
            raise UserError(f"malformed multipart body: {exc.message}", field="file") from None
        try:
            part = form.get("file")
            if not isinstance(part, UploadFile):
                raise UserError("the multipart body needs a file field named 'file'",
                                field="file")
            data = await part.read()
            name = filename or part.filename or ""
        finally:
            await form.close()
    else:
        chunks = []
        async for chunk in request.stream():
            chunks.append(chunk)
        data = b"".join(chunks)
        name = filename or ""
        if not name:
            raise UserError("a raw upload needs ?filename=NAME.stl|.obj|.ply", field="filename")
    return name, data


def ingest_mesh(store: Store, name: str, data: bytes) -> tuple[MeshRow, bool]:
    """Validate an uploaded mesh with trimesh and store it once by its sha256."""
    base = os.path.basename(name.replace("\\", "/"))[:255]
    ext = os.path.splitext(base)[1].lower().lstrip(".")
    if ext not in MESH_TYPES:
        raise UserError(f"unsupported mesh type {ext or base!r}: the file name must end in "
                        ".stl, .obj or .ply", field="filename")
    if not data:
        raise MeshError("the mesh file is empty (0 bytes)", field="file")
    sha = hashlib.sha256(data).hexdigest()
    old = store.find_mesh(sha)
    if old is not None:
        return old, False
    mesh = load_mesh_bytes(data, ext, name=base, field="file")
    summary = mesh_summary(mesh)
    if not all(math.isfinite(v) for corner in summary["bounds"] for v in corner):
        raise MeshError("the mesh has non-finite coordinates", field="file")
    return store.add_mesh(sha, base, ext, data, summary)


def path_lines(row: PlanRow, *, csv: bool) -> str:
    """A finished plan's path as text, one line per path point (``x y z`` or CSV)."""
    if row.status != "done" or not row.result:
        raise Conflict(f"plan {row.id} is {row.status}; its path exists once it is done",
                       field="plan_id")
    from antpath.service.artifacts.text import (
        waypoint_lines,  # fixed precision (docs/scene-format.md)
    )

    return waypoint_lines(row.result.get("waypoints") or [], row.result.get("points") or [],
                          csv=csv)


def pre_txt_file(store: Store, jobs: Jobs, row: SceneRow) -> Path:
    """The scene's paper pre-processor file, written once into the grid cache."""
    path = store.pre_txt_path(row.content_hash)
    if not path.exists():
        grid = jobs.grid(row.content_hash)

        def write(f: Any) -> None:
            text = io.TextIOWrapper(f, encoding="ascii", newline="\n")
            write_pre_txt(grid, text)
            text.flush()
            text.detach()

        write_atomic(path, write)
    return path


def run_item(store: Store, row: PlanRow) -> RunItem:
    """The API model of a plan's recording (its request in brief, file size, URL)."""
    req = row.request
    targets = req.get("waypoints") or req.get("points") or []
    return RunItem(id=row.id, status=row.status, scene_id=row.scene_id, mode=req.get("mode"),
                   preset=req.get("preset"), seed=(row.result or {}).get("seed", req.get("seed")),
                   waypoints=len(targets), size=store.run_path(row.id).stat().st_size,
                   created=row.created, recording=f"/runs/{row.id}.mcap")


def replay_summary(data: bytes, verify: bool, max_ant_walks: int) -> dict[str, Any]:
    """Read a recording; when it is to be re-run, hold it to the service's limits first."""
    from antpath.request import PlanRequest
    from antpath.service.artifacts.replay import read_run
    from antpath.service.execution.planning import ant_walks, solver_params

    summary = read_run(data)
    if verify:
        # an uploaded recording re-runs in the pool: hold it to the limits of POST /plans
        # (its request could ask for 10^9 colonies); the scene to max_cells in the worker
        try:
            PlanIn.model_validate({**summary.request, "scene_id": "recording"})
        except ValidationError as exc:
            err = exc.errors()[0]
            where = ".".join(str(x) for x in err.get("loc", ()))
            raise UserError(f"the recorded request is outside this service's limits: "
                            f"{err.get('msg')}", field=f"request.{where}".rstrip(".")) from None
        req = PlanRequest.from_doc(summary.request)
        targets = len(req.waypoints or req.points or ())
        if ant_walks(req, solver_params(req), targets) > max_ant_walks:
            raise UserError(f"the recorded plan needs more than {max_ant_walks:,} ant walks "
                            "(colonies x ants x legs), this service's limit",
                            field="request.params")
    return summary.to_doc()
