"""What handlers are given: the store, the job manager, the limits, the common parameters."""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Query, Request
from fastapi import Path as PathParam

from antpath.service.execution.jobs import Jobs
from antpath.service.storage.store import Store

IdPath = Annotated[str, PathParam(min_length=1, max_length=128)]
Limit = Annotated[int, Query(ge=1, le=1000, description="page size")]
Offset = Annotated[int, Query(ge=0, le=10**12, description="items to skip")]

BINARY = {"schema": {"type": "string", "format": "binary"}}
UPLOAD_BODY = {"requestBody": {"required": True, "content": {
    "multipart/form-data": {"schema": {"type": "object", "required": ["file"],
                                       "properties": {"file": {"type": "string",
                                                               "format": "binary"}}}},
    "application/octet-stream": BINARY}}}


def _store(request: Request) -> Store:
    return request.app.state.store


def _jobs(request: Request) -> Jobs:
    return request.app.state.jobs


def _max_ant_walks(request: Request) -> int:
    return int(request.app.state.max_ant_walks)


StoreDep = Annotated[Store, Depends(_store)]
JobsDep = Annotated[Jobs, Depends(_jobs)]
MaxAntWalks = Annotated[int, Depends(_max_ant_walks)]
