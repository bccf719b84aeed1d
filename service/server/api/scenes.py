"""Scenes: create (builds or reuses the grid), list, read, the grid and its txt export."""

from __future__ import annotations

import asyncio

from fastapi import APIRouter, Response
from fastapi.responses import FileResponse

from antpath.service.errors import DataLost
from antpath.service.server.api.deps import BINARY, IdPath, JobsDep, Limit, Offset, StoreDep
from antpath.service.server.api.operations import pre_txt_file, scene_out
from antpath.service.server.models import SceneIn, SceneList, SceneOut
from antpath.service.server.problems import openapi_responses

scenes = APIRouter(prefix="/scenes", tags=["scenes"])


@scenes.post("", operation_id="create_scene", status_code=201, response_model=SceneOut,
             summary="Create a scene and build (or reuse) its grid",
             responses={200: {"model": SceneOut, "description": "the same scene exists"},
                        **openapi_responses(400, 409, 413)})
async def create_scene(jobs: JobsDep, response: Response, body: SceneIn) -> SceneOut:
    """Create a scene and build or reuse its grid: 201 when new, 200 when it exists."""
    row, created = await jobs.create_scene(body)
    response.status_code = 201 if created else 200
    response.headers["Location"] = f"/scenes/{row.id}"
    return scene_out(row)


@scenes.get("", operation_id="list_scenes", response_model=SceneList,
            responses=openapi_responses())
async def list_scenes(store: StoreDep, limit: Limit = 100, offset: Offset = 0) -> SceneList:
    """A page of the scenes, oldest first, and how many there are in all."""
    rows, total = store.list_scenes(limit, offset)
    return SceneList(items=[scene_out(r) for r in rows], total=total)


@scenes.get("/{scene_id}", operation_id="get_scene", response_model=SceneOut,
            responses=openapi_responses(404))
async def get_scene(store: StoreDep, scene_id: IdPath) -> SceneOut:
    """One scene: its document, grid size and counts, pitch and meshes."""
    return scene_out(store.get_scene(scene_id))


@scenes.get("/{scene_id}/grid.npz", operation_id="get_scene_grid", response_class=Response,
            responses={200: {"content": {"application/octet-stream": BINARY},
                             "description": "the grid (geometry.grid.save_npz)"},
                       **openapi_responses(404)})
async def get_scene_grid(store: StoreDep, scene_id: IdPath) -> Response:
    """The scene's grid as the ``.npz`` file of ``geometry.grid.save_npz``."""
    row = store.get_scene(scene_id)
    path = store.grid_path(row.content_hash)
    if not path.is_file():
        raise DataLost(f"the grid of scene {row.id} is missing from the data directory",
                       field="scene_id")
    return FileResponse(path, filename=f"{row.id}.npz",
                        media_type="application/octet-stream")


@scenes.get("/{scene_id}/pre.txt", operation_id="get_scene_pre_txt", response_class=Response,
            responses={200: {"content": {"text/plain": {"schema": {"type": "string"}}},
                             "description": "the paper's pre-processor file"},
                       **openapi_responses(404)})
async def get_scene_pre_txt(store: StoreDep, jobs: JobsDep, scene_id: IdPath) -> Response:
    """The scene's grid as the paper's pre-processor text file."""
    path = await asyncio.to_thread(pre_txt_file, store, jobs, store.get_scene(scene_id))
    return FileResponse(path, media_type="text/plain; charset=us-ascii",
                        filename=f"{scene_id}.pre.txt")
