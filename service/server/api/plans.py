"""Plans: queue (or wait for) a plan, list, read, cancel, and its path as text."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Query, Response
from fastapi.responses import PlainTextResponse

from antpath.service.server.api.deps import IdPath, JobsDep, Limit, Offset, StoreDep
from antpath.service.server.api.operations import path_lines, plan_out
from antpath.service.server.models import PlanIn, PlanList, PlanOut
from antpath.service.server.problems import openapi_responses
from antpath.service.storage.store import FINAL_STATUSES

plans = APIRouter(prefix="/plans", tags=["plans"])


@plans.post("", operation_id="create_plan", status_code=202, response_model=PlanOut,
            summary="Queue a plan (validated first); ?wait=SECONDS to wait for it",
            responses={201: {"model": PlanOut, "description": "finished within ?wait"},
                       **openapi_responses(400, 413)})
async def create_plan(jobs: JobsDep, response: Response, body: PlanIn,  # type: ignore[valid-type]
                      wait: Annotated[float, Query(ge=0, le=600, allow_inf_nan=False,
                                                   description="seconds to wait")] = 0.0,
                      ) -> PlanOut:
    """Validate a plan request and queue it: 202 while it runs, 201 once final within ``wait``."""
    row = await jobs.submit_plan(body)
    if wait > 0:
        row = await jobs.wait(row.id, wait)
    response.status_code = 201 if row.status in FINAL_STATUSES else 202
    response.headers["Location"] = f"/plans/{row.id}"
    return plan_out(row)


@plans.get("", operation_id="list_plans", response_model=PlanList,
           responses=openapi_responses())
async def list_plans(store: StoreDep, limit: Limit = 50, offset: Offset = 0) -> PlanList:
    """A page of the plans, newest first, and how many there are in all."""
    rows, total = store.list_plans(limit, offset)
    return PlanList(items=[plan_out(r) for r in rows], total=total)


@plans.get("/{plan_id}", operation_id="get_plan", response_model=PlanOut,
           responses=openapi_responses(404))
async def get_plan(store: StoreDep, plan_id: IdPath) -> PlanOut:
    """One plan: its status, progress, request, and the result once done."""
    return plan_out(store.get_plan(plan_id))


@plans.delete("/{plan_id}", operation_id="cancel_plan", response_model=PlanOut,
              summary="Cancel a plan (202 while the cancel is pending, 200 once final)",
              responses={202: {"model": PlanOut, "description": "cancel requested"},
                         **openapi_responses(404)})
async def cancel_plan(jobs: JobsDep, response: Response, plan_id: IdPath) -> PlanOut:
    """Ask a plan to stop: 202 while the cancel is pending, 200 once it is final."""
    row = jobs.cancel(plan_id)
    response.status_code = 200 if row.status in FINAL_STATUSES else 202
    return plan_out(row)


@plans.get("/{plan_id}/waypoints.txt", operation_id="get_plan_waypoints_txt",
           response_class=PlainTextResponse,
           responses={200: {"content": {"text/plain": {"schema": {"type": "string"}}},
                            "description": "one `x y z` line per path point"},
                      **openapi_responses(404, 409)})
async def get_plan_waypoints_txt(store: StoreDep, plan_id: IdPath) -> PlainTextResponse:
    """A finished plan's path as text, one ``x y z`` line per path point."""
    return PlainTextResponse(path_lines(store.get_plan(plan_id), csv=False))


@plans.get("/{plan_id}/waypoints.csv", operation_id="get_plan_waypoints_csv",
           response_class=PlainTextResponse,
           responses={200: {"content": {"text/csv": {"schema": {"type": "string"}}},
                            "description": "header x,y,z,point, one row per path point"},
                      **openapi_responses(404, 409)})
async def get_plan_waypoints_csv(store: StoreDep, plan_id: IdPath) -> PlainTextResponse:
    """A finished plan's path as CSV: header ``x,y,z,point``, one row per path point."""
    return PlainTextResponse(path_lines(store.get_plan(plan_id), csv=True),
                             media_type="text/csv")
