"""Meshes: upload (deduplicated by sha256), list, read, download, delete."""

from __future__ import annotations

import asyncio
from typing import Annotated

from fastapi import APIRouter, Query, Request, Response
from fastapi.responses import FileResponse

from antpath.service.errors import DataLost
from antpath.service.server.api.deps import BINARY, UPLOAD_BODY, IdPath, Limit, Offset, StoreDep
from antpath.service.server.api.operations import ingest_mesh, mesh_out, read_upload
from antpath.service.server.models import MeshList, MeshOut
from antpath.service.server.problems import openapi_responses

meshes = APIRouter(prefix="/meshes", tags=["meshes"])


@meshes.post("", operation_id="upload_mesh", status_code=201, response_model=MeshOut,
             summary="Upload an obstacle mesh (STL, OBJ, PLY)", openapi_extra=UPLOAD_BODY,
             responses={200: {"model": MeshOut, "description": "already stored (same bytes)"},
                        **openapi_responses(400, 413)})
async def upload_mesh(request: Request, store: StoreDep, response: Response,
                      filename: Annotated[str | None, Query(
                          max_length=255, description="file name of a raw upload")] = None,
                      ) -> MeshOut:
    """Store an uploaded mesh once by its sha256: 201 when new, 200 when already stored."""
    name, data = await read_upload(request, filename)
    row, created = await asyncio.to_thread(ingest_mesh, store, name, data)
    response.status_code = 201 if created else 200
    response.headers["Location"] = f"/meshes/{row.id}"
    return mesh_out(row)


@meshes.get("", operation_id="list_meshes", response_model=MeshList,
            responses=openapi_responses())
async def list_meshes(store: StoreDep, limit: Limit = 100, offset: Offset = 0) -> MeshList:
    """A page of the stored meshes, oldest first, and how many there are in all."""
    rows, total = store.list_meshes(limit, offset)
    return MeshList(items=[mesh_out(r) for r in rows], total=total)


@meshes.get("/{mesh_id}", operation_id="get_mesh", response_model=MeshOut,
            responses=openapi_responses(404))
async def get_mesh(store: StoreDep, mesh_id: IdPath) -> MeshOut:
    """One stored mesh: its file name, format, size, triangle count and bounds."""
    return mesh_out(store.get_mesh(mesh_id))


@meshes.get("/{mesh_id}/file", operation_id="get_mesh_file", response_class=Response,
            responses={200: {"content": {"application/octet-stream": BINARY},
                             "description": "the file, byte for byte"},
                       **openapi_responses(404)})
async def get_mesh_file(store: StoreDep, mesh_id: IdPath) -> Response:
    """The mesh's file, byte for byte as it was uploaded."""
    row = store.get_mesh(mesh_id)
    path = store.mesh_path(row.id, row.format)
    if not path.is_file():
        raise DataLost(f"the file of mesh {row.id} is missing from the data directory",
                       field="mesh_id")
    return FileResponse(path, filename=row.filename,
                        media_type="application/octet-stream")


@meshes.delete("/{mesh_id}", operation_id="delete_mesh", status_code=204,
               response_class=Response, responses=openapi_responses(404, 409))
async def delete_mesh(store: StoreDep, mesh_id: IdPath) -> Response:
    """Delete a mesh and its file (409 while a scene uses it)."""
    store.delete_mesh(mesh_id)
    return Response(status_code=204)
