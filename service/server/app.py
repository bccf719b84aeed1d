"""The REST API: meshes, scenes (grids), plans and their recordings.

``create_app(data_dir)`` builds the application; there is no module-level settings object
and no global state: the store, the job manager and the limits live on ``app.state``.
The routers live in :mod:`antpath.service.server.api` (one module per resource; handlers are thin:
they parse, call one function, and return a response model). Every error becomes RFC 9457
problem JSON in :mod:`antpath.service.server.problems`.
"""

from __future__ import annotations

import asyncio
import os
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from pathlib import Path
from typing import Any

from fastapi import APIRouter, FastAPI, Request
from fastapi.responses import HTMLResponse
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from antpath.geometry.budget import DEFAULT_MAX_MEMORY
from antpath.service import __version__
from antpath.service.execution.executor import RETRIES
from antpath.service.execution.jobs import Jobs
from antpath.service.server.api.meshes import meshes
from antpath.service.server.api.misc import misc
from antpath.service.server.api.plans import plans
from antpath.service.server.api.programs import programs
from antpath.service.server.api.runs import runs
from antpath.service.server.api.scenes import scenes
from antpath.service.server.problems import (
    PROBLEM_JSON,
    PayloadTooLarge,
    install,
    problem,
    problem_response,
)
from antpath.service.server.web_routes import web
from antpath.service.storage.store import Store

#: The API's routers, in the order of the spec (service/server/api/: one module per resource).
ROUTERS: tuple[APIRouter, ...] = (meshes, scenes, plans, programs, runs, misc)
MiB = 1024 * 1024


# ----------------------------------------------------------------------------- body limit


class BodyLimit:
    """413 for bodies over the limit: from Content-Length up front, else while streaming."""

    def __init__(self, app: ASGIApp, limit: int) -> None:
        self.app, self.limit = app, limit

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        """Pass an HTTP request on, answering 413 once its body exceeds the limit."""
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        for k, v in scope.get("headers", ()):
            if k == b"content-length":
                try:
                    n = int(v)
                except ValueError:
                    n = -1
                if n > self.limit or n < 0:
                    doc = (problem(413, f"the request body ({n} bytes) exceeds the limit of "
                                   f"{self.limit} bytes") if n > self.limit else
                           problem(400, "invalid Content-Length header"))
                    await problem_response(doc, headers={"Connection": "close"})(
                        scope, receive, send)
                    return
        seen = 0
        started = False

        async def counted() -> Message:
            nonlocal seen
            message = await receive()
            if message["type"] == "http.request":
                seen += len(message.get("body", b""))
                if seen > self.limit:
                    raise PayloadTooLarge(self.limit)
            return message

        async def watch(message: Message) -> None:
            nonlocal started
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        try:
            await self.app(scope, counted, watch)
        except PayloadTooLarge as exc:
            if started:
                raise
            await problem_response(problem(413, str(exc.detail)),
                                   headers={"Connection": "close"})(scope, receive, send)


# ----------------------------------------------------------------------------- the app


def _problem_openapi(app: FastAPI) -> dict[str, Any]:
    """The spec with every 4xx/5xx response as ``application/problem+json`` only."""
    if app.openapi_schema:
        return app.openapi_schema
    schema = FastAPI.openapi(app)
    ref = {"$ref": "#/components/schemas/Problem"}
    for ops in schema.get("paths", {}).values():
        for op in ops.values():
            for code, resp in op.get("responses", {}).items():
                if code.isdigit() and int(code) >= 400:
                    resp["content"] = {PROBLEM_JSON: {"schema": ref}}
    comps = schema.get("components", {}).get("schemas", {})
    for name in ("HTTPValidationError", "ValidationError"):
        comps.pop(name, None)
    app.openapi_schema = schema
    return schema


#: Where /docs and /redoc load their JavaScript and CSS from: served by this app, from the
#: files the ``fastapi-offline`` package ships (Swagger UI 5, ReDoc 2), so the pages work
#: on a network without internet access.
DOCS_ASSETS = "/docs-assets"


def offline_docs(app: FastAPI) -> None:
    """``/docs`` (Swagger UI) and ``/redoc`` with every asset served locally (no CDN).

    FastAPI's documented self-hosting recipe, with the asset files of ``fastapi-offline``.
    """
    import fastapi_offline
    from fastapi.openapi.docs import (
        get_redoc_html,
        get_swagger_ui_html,
        get_swagger_ui_oauth2_redirect_html,
    )
    from fastapi.staticfiles import StaticFiles

    static = Path(fastapi_offline.__file__).parent / "static"
    app.mount(DOCS_ASSETS, StaticFiles(directory=static), name="docs-assets")

    @app.get("/docs", include_in_schema=False)
    async def swagger_ui(request: Request) -> HTMLResponse:
        root = request.scope.get("root_path", "")
        return get_swagger_ui_html(
            openapi_url=f"{root}{app.openapi_url}", title=f"{app.title} - Swagger UI",
            oauth2_redirect_url=f"{root}/docs/oauth2-redirect",
            swagger_js_url=f"{root}{DOCS_ASSETS}/swagger-ui-bundle.js",
            swagger_css_url=f"{root}{DOCS_ASSETS}/swagger-ui.css",
            swagger_favicon_url=f"{root}{DOCS_ASSETS}/favicon.png")

    @app.get("/docs/oauth2-redirect", include_in_schema=False)
    async def swagger_ui_redirect() -> HTMLResponse:
        return get_swagger_ui_oauth2_redirect_html()

    @app.get("/redoc", include_in_schema=False)
    async def redoc(request: Request) -> HTMLResponse:
        root = request.scope.get("root_path", "")
        return get_redoc_html(openapi_url=f"{root}{app.openapi_url}",
                              title=f"{app.title} - ReDoc",
                              redoc_js_url=f"{root}{DOCS_ASSETS}/redoc.standalone.js",
                              redoc_favicon_url=f"{root}{DOCS_ASSETS}/favicon.png",
                              with_google_fonts=False)


def create_app(data_dir: Path, *, max_upload: int = 64 * MiB, max_cells: int | None = None,
               max_ant_walks: int = 50_000_000, workers: int | None = None,
               warm: bool = False, max_memory: int | None = DEFAULT_MAX_MEMORY,
               scheduler: str | None = None) -> FastAPI:
    """The API over the data directory ``data_dir`` (created when missing).

    Parameters
    ----------
    data_dir : Path
        Where the SQLite index and the files live.
    max_upload : int
        Largest request body in bytes (413 beyond).
    max_cells : int, optional
        Largest grid in cells (422 beyond; default no cell limit, the memory budget rules).
    max_ant_walks : int
        Most ant walks (colonies x ants x legs) one plan may ask for (422 beyond), so that no
        single request holds a worker for hours.
    workers : int, optional
        Processes in the planning pool (default: CPU count, at least 1).
    warm : bool
        Start the workers when the app starts (``antpath serve`` does).
    max_memory : int, optional
        Memory budget of one grid in bytes (default 8 GiB; 422 beyond, saying what the grid
        would need); None: no budget.
    scheduler : str, optional
        Run the plans on a Dask cluster (``tcp://HOST:PORT`` or ``local:N``) instead of the
        local pool; the store stays here (see ``docs/scale.md``).
    """
    store = Store(Path(data_dir))
    store.recover(max_attempts=RETRIES + 1)  # plans a killed server left live: queued again
    jobs = Jobs(store, workers=workers or os.cpu_count() or 1, max_cells=max_cells,
                max_ant_walks=max_ant_walks, max_memory=max_memory, scheduler=scheduler)

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        if warm:
            await asyncio.to_thread(jobs.warm_up)
        jobs.resume()
        try:
            yield
        finally:
            await asyncio.to_thread(jobs.shutdown)

    app = FastAPI(title="antpath", version=__version__, lifespan=lifespan,
                  redirect_slashes=False,  # one spelling per resource: /meshes/ is a 404
                  docs_url=None, redoc_url=None,  # offline_docs serves them without a CDN
                  description="Collision-aware 3D path planning for robot tools: meshes -> "
                              "movement-point grid -> Ant Colony Optimisation.")
    app.state.store = store
    app.state.jobs = jobs
    app.state.max_upload = max_upload
    app.state.max_cells = max_cells
    app.state.max_memory = max_memory
    app.state.max_ant_walks = max_ant_walks
    install(app)
    offline_docs(app)
    for router in ROUTERS:
        app.include_router(router)
    app.include_router(web)  # the workbench page at / and its files (not in the spec)
    app.add_middleware(BodyLimit, limit=max_upload)
    app.openapi = lambda: _problem_openapi(app)  # type: ignore[method-assign]
    return app
