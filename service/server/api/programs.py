"""``GET /plans/{id}/program``: a finished plan as a robot program (one APIRouter).

The text comes from :mod:`antpath.service.artifacts.programs`; problems (unknown plan, a
plan that is not done, an unknown format, a speed or blend out of range, a malformed
orientation) are RFC 9457 documents made by :mod:`antpath.service.server.problems`.
"""

from __future__ import annotations

import asyncio
from typing import Annotated, Literal

from fastapi import APIRouter, Query
from fastapi.responses import PlainTextResponse

from antpath.service.artifacts.programs import FORMATS, ProgramOptions, render
from antpath.service.artifacts.programs.common import (
    BLEND_RANGE,
    DEFAULT_BLEND,
    DEFAULT_SPEED,
    SPEED_RANGE,
    parse_numbers,
)
from antpath.service.errors import Conflict, UserError
from antpath.service.server.api.deps import IdPath, StoreDep
from antpath.service.server.problems import openapi_responses

programs = APIRouter(prefix="/plans", tags=["plans"])

Format = Literal["kawasaki-as", "kuka-krl", "abb-rapid", "fanuc-tp", "urscript"]
assert set(Format.__args__) == set(FORMATS)  # type: ignore[attr-defined]
MEDIA = "text/plain; charset=utf-8"


@programs.get(
    "/{plan_id}/program", operation_id="get_plan_program", response_class=PlainTextResponse,
    summary="The plan as a robot program (Kawasaki AS, KUKA KRL, ABB RAPID, Fanuc TP, "
            "URScript)",
    description="Blends are capped per corner by the certified clearance; targets stop "
                "exactly. Orientations are fixed-axis X-Y-Z degrees in the scene frame; the "
                "base is the robot's pose in the scene (x, y, z in scene units). A program "
                "of several files (Fanuc pages) says so in `X-Program-Parts`; ask for each "
                "with `part`. See docs/programs.md.",
    responses={200: {"content": {"text/plain": {"schema": {"type": "string"}}},
                     "description": "the program; its file name in Content-Disposition",
                     "headers": {"Content-Disposition": {"schema": {"type": "string"}},
                                 "X-Program-Parts": {"schema": {"type": "integer"}}}},
               **openapi_responses(404, 409)})
async def get_plan_program(
    store: StoreDep,
    plan_id: IdPath,
    format: Annotated[Format, Query(description="the controller's language")],
    orientation: Annotated[str | None, Query(
        max_length=200, description="RX,RY,RZ degrees, fixed-axis X-Y-Z in the scene frame "
                                    "(default 180,0,0: the tool straight down)")] = None,
    base: Annotated[str | None, Query(
        max_length=300, description="X,Y,Z,RX,RY,RZ: the robot's base in the scene "
                                    "(default: the scene origin)")] = None,
    speed: Annotated[float, Query(ge=SPEED_RANGE[0], le=SPEED_RANGE[1],
                                  description="mm/s")] = DEFAULT_SPEED,
    blend: Annotated[float, Query(ge=BLEND_RANGE[0], le=BLEND_RANGE[1],
                                  description="requested corner blend, mm (capped per "
                                              "corner by the clearance)")] = DEFAULT_BLEND,
    name: Annotated[str, Query(min_length=1, max_length=100,
                               description="program name (sanitised)")] = "antpath",
    approach: Annotated[Literal["linear", "joint"], Query(
        description="motion type of the first move")] = "linear",
    home: Annotated[str | None, Query(
        max_length=300, description="J1,...,J6 degrees to start and end at")] = None,
    part: Annotated[int, Query(ge=1, le=10_000, description="file of a paged program")] = 1,
) -> PlainTextResponse:
    """A finished plan as a program (one file of it) for the chosen controller."""
    row = store.get_plan(plan_id)
    if row.status != "done" or not row.result:
        raise Conflict(f"plan {row.id} is {row.status}; its program exists once it is done",
                       field="plan_id")
    options = ProgramOptions(
        name=name,
        orientation=(parse_numbers(orientation, 3, "orientation")  # type: ignore[arg-type]
                     if orientation is not None else ProgramOptions.orientation),
        base=parse_numbers(base, 6, "base") if base is not None else None,  # type: ignore[arg-type]
        speed=speed, blend=blend, approach=approach,
        home=parse_numbers(home, 6, "home") if home is not None else None)
    # a long tour takes a moment to format: off the event loop
    files = await asyncio.to_thread(render, row.result, format, options,
                                    source=f"plan {row.id}")
    if part > len(files):
        raise UserError(f"the program has {len(files)} file(s)", field="part")
    pf = files[part - 1]
    return PlainTextResponse(pf.text, media_type=MEDIA, headers={
        "Content-Disposition": f'attachment; filename="{pf.filename}"',
        "X-Program-Parts": str(len(files))})
