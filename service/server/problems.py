"""Domain errors -> RFC 9457 problem details: the ONE place errors become HTTP.

Every 4xx/5xx the API sends is ``application/problem+json`` with ``type``, ``title``,
``status`` (equal to the HTTP status) and ``detail``; validation errors add ``field`` and an
``errors`` list of ``{field, message}``. Problem types are relative URIs ``/problems/<slug>``
(documented in docs/api.md).
"""

from __future__ import annotations

import logging
import re
from http import HTTPStatus
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.responses import JSONResponse, Response

from antpath.aco.errors import ACOError, Cancelled, NoPathError, WaypointError
from antpath.geometry.errors import GeometryError, GridLimitError, MeshError
from antpath.service.errors import Conflict, DataLost, NotFound, Unavailable, UserError
from antpath.service.server.models import UNION_TAGS

log = logging.getLogger("antpath.api")

PROBLEM_JSON = "application/problem+json"

_SLUG_BY_STATUS = {400: "bad-request", 404: "not-found", 405: "method-not-allowed",
                   406: "not-acceptable", 409: "conflict", 413: "content-too-large",
                   415: "unsupported-media-type", 422: "validation-error",
                   500: "internal-error", 503: "service-unavailable"}


class PayloadTooLarge(StarletteHTTPException):
    """The request body exceeds the upload limit (raised while it streams in)."""

    def __init__(self, limit: int) -> None:
        super().__init__(413, f"the request body exceeds the limit of {limit} bytes")
        self.limit = limit


def _title(status: int) -> str:
    try:
        return HTTPStatus(status).phrase
    except ValueError:
        return "Error"


def problem(status: int, detail: str, *, slug: str | None = None, title: str | None = None,
            field: str | None = None, errors: list[dict[str, str]] | None = None,
            **extra: Any) -> dict[str, Any]:
    """A problem document (a plain dict, also stored as a failed plan's ``error``)."""
    doc: dict[str, Any] = {"type": f"/problems/{slug or _SLUG_BY_STATUS.get(status, 'error')}",
                           "title": title or _title(status), "status": status,
                           "detail": detail}
    if field is not None:
        doc["field"] = field
        doc["errors"] = errors if errors is not None else [{"field": field, "message": detail}]
    elif errors:
        doc["errors"] = errors
    doc.update({k: v for k, v in extra.items() if v is not None})
    return doc


# The HTTP status of each service error: the one place it is decided.
_USER_ERRORS: dict[type, tuple[int, str | None]] = {
    NotFound: (404, "not-found"), Conflict: (409, "conflict"),
    DataLost: (500, None), Unavailable: (503, None)}


def from_exception(exc: BaseException) -> dict[str, Any]:
    """The problem document of a domain error (user errors, geometry, aco, limits)."""
    doc = getattr(exc, "doc", None)
    if isinstance(exc, UserError) and isinstance(doc, dict):
        return dict(doc)  # a problem made elsewhere (a worker), passed on as it is
    if isinstance(exc, UserError):
        status, slug = _USER_ERRORS.get(type(exc), (422, None))
        return problem(status, exc.message, slug=slug, field=exc.field)
    if isinstance(exc, WaypointError):
        return problem(422, exc.message, slug="invalid-waypoint", title="Invalid waypoint",
                       field=exc.field, index=exc.index, nearest_free=exc.nearest_free)
    if isinstance(exc, NoPathError):
        return problem(422, exc.message, slug="no-path", title="No path",
                       field=exc.field, leg=list(exc.leg))
    if isinstance(exc, Cancelled):
        return problem(409, exc.message or "cancelled", slug="cancelled", title="Cancelled")
    if isinstance(exc, GridLimitError):
        return problem(422, exc.message, slug="grid-limit", title="Grid too large",
                       field=exc.field)
    if isinstance(exc, MeshError):
        return problem(422, exc.message, slug="invalid-mesh", title="Invalid mesh",
                       field=exc.field or "file")
    if isinstance(exc, GeometryError):
        return problem(422, exc.message, slug="invalid-scene", title="Invalid scene",
                       field=exc.field)
    if isinstance(exc, ACOError):
        return problem(422, exc.message, slug="invalid-plan", title="Invalid plan request",
                       field=exc.field)
    return problem(500, "internal server error", slug="internal-error")


def _model_names() -> frozenset[str]:
    from pydantic import BaseModel

    from antpath.service.server import models as api_models

    return frozenset(k for k, v in vars(api_models).items()
                     if isinstance(v, type) and issubclass(v, BaseModel))


_MODEL_NAMES = _model_names()
_LABEL = re.compile(r"[\[\](),-]")


def field_path(loc: tuple[Any, ...] | list[Any]) -> str:
    """``("body", "obstacles", 0, "box", "box", "min", 1)`` -> ``obstacles[0].box.min[1]``.

    Pydantic's labels for union members and validators are dropped.
    """
    parts = list(loc)
    if parts and parts[0] in ("body", "query", "path"):
        parts = parts[1:]
    out = ""
    prev: Any = None
    for p in parts:
        if isinstance(p, int):
            out += f"[{p}]"
        elif isinstance(prev, int) and p in UNION_TAGS and p != "mesh_id":
            pass  # the discriminated union's tag, repeated by its own field
        elif _LABEL.search(str(p)) or p in _MODEL_NAMES:
            pass
        else:
            out += ("." if out else "") + str(p)
        prev = p
    return out


def _validation_errors(exc: RequestValidationError) -> list[dict[str, str]]:
    errors = []
    for e in exc.errors():
        loc = tuple(e.get("loc", ()))
        path = field_path(loc)
        msg = str(e.get("msg", "invalid"))
        if e.get("type") == "json_invalid":
            # loc is ("body", <character offset>): not a field of the document
            where = loc[1] if len(loc) > 1 and isinstance(loc[1], int) else None
            reason = (e.get("ctx") or {}).get("error") or "malformed"
            path, msg = "body", (f"the body is not valid JSON ({reason}"
                                 + (f" at character {where})" if where is not None else ")"))
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
            # a model validator names its own field in the message: "field: message"
            head, sep, tail = msg.partition(": ")
            if sep and " " not in head:
                path = ".".join(x for x in (path, head) if x) if not path else f"{path}.{head}"
                msg = tail
        if e.get("type") == "missing" and path:
            msg = "field required"
        item = {"field": path or "body", "message": msg}
        if item not in errors:
            errors.append(item)
    return errors


def problem_response(doc: dict[str, Any], headers: dict[str, str] | None = None) -> Response:
    """A problem document as an ``application/problem+json`` response of its status."""
    return JSONResponse(doc, status_code=int(doc["status"]), media_type=PROBLEM_JSON,
                        headers=headers)


async def _validation_handler(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, RequestValidationError)
    errors = _validation_errors(exc)
    first = errors[0] if errors else {"field": "body", "message": "invalid request"}
    detail = "; ".join(f"{e['field']}: {e['message']}" for e in errors[:5])
    return problem_response(problem(422, detail, field=first["field"], errors=errors))


async def _http_handler(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, StarletteHTTPException)
    status = exc.status_code if 400 <= exc.status_code <= 599 else 500
    detail = exc.detail if isinstance(exc.detail, str) else _title(status)
    if status == 400 and detail == "There was an error parsing the body":
        return problem_response(problem(422, "the body cannot be parsed (malformed or nested "
                                        "too deeply)", field="body"))
    if status == 404 and detail == "Not Found":
        detail = f"no route for {request.method} {request.url.path}"
    headers = dict(exc.headers or {})
    if status == 405:
        headers["Allow"] = ", ".join(_allowed_methods(request))
        detail = f"{request.method} is not allowed here; use {headers['Allow']}"
    if status == 413:
        headers["Connection"] = "close"
    return problem_response(problem(status, detail), headers=headers or None)


_METHODS = ("GET", "POST", "PUT", "PATCH", "DELETE")


def _allowed_methods(request: Request) -> list[str]:
    """Every method the path supports (Starlette names only the first matching route's).

    Each method is tried against the app's routes with Starlette's own ``matches``, so
    routes inside included routers (which FastAPI keeps as one route each) count too.
    """
    from starlette.routing import Match

    methods = []
    for method in _METHODS:
        scope = {**request.scope, "method": method}
        if any(route.matches(scope)[0] == Match.FULL for route in request.app.router.routes):
            methods.append(method)
    return methods


async def _domain_handler(request: Request, exc: Exception) -> Response:
    doc = from_exception(exc)
    if doc["status"] >= 500:
        log.exception("unexpected error", exc_info=exc)
    return problem_response(doc)


async def _last_resort(request: Request, exc: Exception) -> Response:
    log.error("internal error on %s %s", request.method, request.url.path, exc_info=exc)
    return problem_response(problem(500, "internal server error"))


def install(app: FastAPI) -> None:
    """Register every handler on ``app``."""
    app.add_exception_handler(RequestValidationError, _validation_handler)
    app.add_exception_handler(StarletteHTTPException, _http_handler)
    for cls in (UserError, GeometryError, ACOError):
        app.add_exception_handler(cls, _domain_handler)
    app.add_exception_handler(Exception, _last_resort)


def openapi_responses(*statuses: int) -> dict[int | str, dict[str, Any]]:
    """The ``responses=`` of a route: the listed problem statuses, all problem JSON."""
    from antpath.service.server.models import Problem

    out: dict[int | str, dict[str, Any]] = {}
    for s in sorted(set(statuses) | {422, 500}):
        out[s] = {"model": Problem, "description": _title(s),
                  "content": {PROBLEM_JSON: {}}}
    return out
