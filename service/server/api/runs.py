"""Runs: the recordings of plans, and replay of an uploaded recording."""

from __future__ import annotations

import asyncio

from fastapi import APIRouter, Request, Response
from fastapi.responses import FileResponse

from antpath.service.errors import NotFound
from antpath.service.server.api.deps import (
    BINARY,
    UPLOAD_BODY,
    IdPath,
    JobsDep,
    Limit,
    MaxAntWalks,
    Offset,
    StoreDep,
)
from antpath.service.server.api.operations import read_upload, replay_summary, run_item
from antpath.service.server.models import ReplayOut, RunList
from antpath.service.server.problems import openapi_responses

runs = APIRouter(prefix="/runs", tags=["runs"])


@runs.get("", operation_id="list_runs", response_model=RunList,
          responses=openapi_responses())
async def list_runs(store: StoreDep, limit: Limit = 50, offset: Offset = 0) -> RunList:
    """A page of the finished plans' MCAP recordings, newest first, and how many there are."""
    rows, total = store.list_runs(limit, offset)
    return RunList(items=[run_item(store, r) for r in rows], total=total)


@runs.post("/replay", operation_id="replay_run", response_model=ReplayOut,
           summary="Summarise an uploaded MCAP recording; verify=true re-runs it",
           openapi_extra=UPLOAD_BODY, responses=openapi_responses(400, 413))
async def replay_run(request: Request, jobs: JobsDep, max_ant_walks: MaxAntWalks,
                     verify: bool = False) -> ReplayOut:
    """The summary of an uploaded MCAP recording, and with ``verify`` its re-run's report."""
    _, data = await read_upload(request, "run.mcap")
    summary = await asyncio.to_thread(replay_summary, data, verify, max_ant_walks)
    report = await jobs.verify(data) if verify else None
    return ReplayOut(summary=summary, verify=report)


@runs.get("/{plan_id}.mcap", operation_id="get_run_recording", response_class=Response,
          responses={200: {"content": {"application/octet-stream": BINARY},
                           "description": "the plan's MCAP recording"},
                     **openapi_responses(404)})
async def get_run_recording(store: StoreDep, plan_id: IdPath) -> Response:
    """A plan's MCAP recording file (404 until the plan has written one)."""
    row = store.get_plan(plan_id)
    path = store.run_path(row.id)
    if not path.exists():
        raise NotFound(f"plan {row.id} ({row.status}) has no recording yet", field="plan_id")
    return FileResponse(path, filename=f"{row.id}.mcap", media_type="application/octet-stream")
