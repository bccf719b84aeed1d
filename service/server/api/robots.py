"""Robots: the built-in arms and uploaded ones.

An upload is a zip of a URDF and its meshes; each robot has a summary, link meshes and
forward kinematics.
"""

from __future__ import annotations

import asyncio
from typing import Annotated

from fastapi import APIRouter, Query, Request, Response
from fastapi import Path as PathParam

from antpath.service.server.api.deps import BINARY, UPLOAD_BODY, IdPath, StoreDep
from antpath.service.server.api.operations import read_upload
from antpath.service.server.api.robot_operations import (
    ingest_robot,
    link_stl,
    robot_fk,
    robot_list,
    robot_model,
    robot_out,
    stored_out,
)
from antpath.service.server.problems import openapi_responses
from antpath.service.server.robot_models import FkIn, FkOut, RobotList, RobotOut
from antpath.service.storage.robots import BUILTIN

robots = APIRouter(prefix="/robots", tags=["robots"])

LinkPath = Annotated[str, PathParam(min_length=1, max_length=256)]


@robots.get("", operation_id="list_robots", response_model=RobotList,
            responses=openapi_responses())
async def list_robots(store: StoreDep) -> RobotList:
    """The built-in robots, then the uploaded ones (oldest first)."""
    return await asyncio.to_thread(robot_list, store)


@robots.post("", operation_id="upload_robot", status_code=201, response_model=RobotOut,
             summary="Upload a robot: a zip of one URDF and the meshes it names",
             openapi_extra=UPLOAD_BODY,
             responses={200: {"model": RobotOut, "description": "already stored (same "
                                                                "content)"},
                        **openapi_responses(400, 413)})
async def upload_robot(request: Request, store: StoreDep, response: Response,
                       filename: Annotated[str | None, Query(
                           max_length=255, description="file name of a raw upload")] = None,
                       ) -> RobotOut:
    """Validate a robot zip and store it once by its content.

    One URDF, a serial 6-axis chain, every mesh it names; 201 when new, 200 with the same id
    when already stored.
    """
    name, data = await read_upload(request, filename or "robot.zip")
    out, created = await asyncio.to_thread(ingest_robot, store, name, data)
    response.status_code = 201 if created else 200
    response.headers["Location"] = f"/robots/{out.id}"
    return out


@robots.get("/{robot_id}", operation_id="get_robot", response_model=RobotOut,
            responses=openapi_responses(404))
async def get_robot(store: StoreDep, robot_id: IdPath) -> RobotOut:
    """One robot: its joints and limits, links and where their meshes are served."""
    if robot_id not in BUILTIN:
        return stored_out(store.get_robot(robot_id))
    model, row = await asyncio.to_thread(robot_model, store, robot_id)
    return robot_out(robot_id, model, row)


@robots.get("/{robot_id}/links/{link}", operation_id="get_robot_link",
            response_class=Response,
            responses={200: {"content": {"model/stl": BINARY},
                             "description": "the link's collision mesh, binary STL in the "
                                            "link's frame (metres)"},
                       **openapi_responses(404)})
async def get_robot_link(store: StoreDep, robot_id: IdPath, link: LinkPath) -> Response:
    """One link's collision mesh (binary STL, its frame, metres); by name or body 0..6."""
    model, _ = await asyncio.to_thread(robot_model, store, robot_id)
    name, data = await asyncio.to_thread(link_stl, model, link)
    return Response(data, media_type="model/stl",
                    headers={"Content-Disposition": f'inline; filename="{name}.stl"',
                             "Cache-Control": "public, max-age=86400, immutable"})


@robots.post("/{robot_id}/fk", operation_id="robot_forward_kinematics", response_model=FkOut,
             summary="Where every link is for given joint angles",
             responses=openapi_responses(404))
async def forward_kinematics(store: StoreDep, robot_id: IdPath, body: FkIn) -> FkOut:
    """Every link's pose and the TCP's for each configuration, in the scene."""
    model, _ = await asyncio.to_thread(robot_model, store, robot_id)
    return await asyncio.to_thread(robot_fk, robot_id, model, body)
