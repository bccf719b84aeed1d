"""The workbench: the browser page at ``/`` and its static files (``service/web/``).

The page is plain ES modules with three.js vendored (``make web-vendor``); it talks only to
the public REST API. Its files are served from the package (so a wheel serves the page with
no build step), gzip-compressed when the client accepts it, with an ``ETag``. The built-in
example scenes (``service/examples/``) are served read-only under ``/web/examples/`` so the
page can upload their meshes through ``POST /meshes`` like any other. None of these routes
is part of the API's schema.
"""

from __future__ import annotations

import gzip
import hashlib
import json
from functools import lru_cache
from pathlib import Path

from fastapi import APIRouter, Request, Response

from antpath.service.errors import NotFound
from antpath.service.storage.resources import data_dir

WEB_DIR = data_dir("web")
EXAMPLES_DIR = data_dir("examples")

MEDIA_TYPES = {
    ".html": "text/html; charset=utf-8",
    ".js": "text/javascript; charset=utf-8",
    ".css": "text/css; charset=utf-8",
    ".json": "application/json",
    ".svg": "image/svg+xml",
    ".stl": "model/stl",
    ".obj": "model/obj",
    ".ply": "application/ply",
    "": "text/plain; charset=utf-8",  # LICENSE, VERSION
}
#: what the page may fetch from the package (never package.json or the lock file)
WEB_SUFFIXES = {".html", ".js", ".css", ".svg", ""}
EXAMPLE_SUFFIXES = {".json", ".yaml", ".stl", ".obj", ".ply", ".md", ""}
#: the page is small; only these are worth compressing
COMPRESSIBLE = {".html", ".js", ".css", ".json", ".svg", ".stl", ".obj", ".ply", ""}

# Content Security Policy: everything from this origin only (the page makes no request to
# any other host); blob: for downloads, data: for three.js' internal images.
CSP = ("default-src 'self'; img-src 'self' data: blob:; connect-src 'self'; "
       "style-src 'self'; script-src 'self'; worker-src 'self' blob:; "
       "object-src 'none'; base-uri 'none'; frame-ancestors 'none'")

web = APIRouter(include_in_schema=False)


@lru_cache(maxsize=256)
def _load(path: Path, mtime_ns: int) -> tuple[bytes, bytes, str]:
    """The file's bytes, their gzip and an ETag (cached per modification time)."""
    data = path.read_bytes()
    tag = '"' + hashlib.sha256(data).hexdigest()[:32] + '"'
    packed = gzip.compress(data, compresslevel=9, mtime=0)
    return data, packed, tag


def _resolve(root: Path, rel: str, suffixes: set[str]) -> Path:
    """``root/rel`` when it is a servable file inside ``root``, else a 404."""
    target = (root / rel).resolve()
    if (root not in target.parents or not target.is_file()
            or target.suffix.lower() not in suffixes or target.name.startswith(".")):
        raise NotFound(f"no such file: {rel}", field="path")
    return target


def _serve(request: Request, path: Path) -> Response:
    st = path.stat()
    data, packed, tag = _load(path, st.st_mtime_ns)
    headers = {"ETag": tag, "Cache-Control": "no-cache", "Vary": "Accept-Encoding",
               "X-Content-Type-Options": "nosniff"}
    suffix = path.suffix.lower()
    if suffix == ".html":
        headers["Content-Security-Policy"] = CSP
    if tag in request.headers.get("if-none-match", ""):
        return Response(status_code=304, headers=headers)
    media = MEDIA_TYPES.get(suffix, "application/octet-stream")
    accepts_gzip = "gzip" in request.headers.get("accept-encoding", "").lower()
    if accepts_gzip and suffix in COMPRESSIBLE and len(packed) < len(data):
        headers["Content-Encoding"] = "gzip"
        return Response(packed, media_type=media, headers=headers)
    return Response(data, media_type=media, headers=headers)


@web.get("/")
async def index(request: Request) -> Response:
    """The workbench page."""
    return _serve(request, WEB_DIR / "index.html")


def example_requests() -> dict[str, dict[str, object]]:
    """Per example file, the targets and request of its first ``antpath demo`` run.

    ``targets`` (coordinates) or ``points`` (1-based movement points), ``mode``, ``end``,
    ``closed``, ``preset``, ``seed``.
    """
    from antpath.service.cli.commands.demo import RUNS  # the demo's table, read on request

    out: dict[str, dict[str, object]] = {}
    for run in RUNS:
        if run.scene in out:
            continue
        req = run.request
        item: dict[str, object] = {"mode": req.mode, "end": req.end, "closed": req.closed,
                                   "preset": req.preset, "seed": req.seed}
        if req.waypoints is not None:
            item["targets"] = [[float(v) for v in w] for w in req.waypoints]
        elif req.points is not None:
            item["points"] = [int(p) for p in req.points]
        out[run.scene] = item
    return out


@web.get("/web/examples.json")
async def examples_index() -> Response:
    """The built-in example scenes for the page's example picker.

    ``[{name, file, ...}]`` with the demo's targets and request for each
    (:func:`example_requests`).
    """
    demo = example_requests()
    items = [{"name": p.stem, "file": f"/web/examples/{p.name}", **demo.get(p.name, {})}
             for p in sorted(EXAMPLES_DIR.glob("*.json"))]
    return Response(json.dumps(items), media_type="application/json",
                    headers={"Cache-Control": "no-cache"})


@web.get("/web/examples/{rel:path}")
async def example_file(request: Request, rel: str) -> Response:
    """One file of the built-in example scenes."""
    return _serve(request, _resolve(EXAMPLES_DIR, rel, EXAMPLE_SUFFIXES))


@web.get("/web/{rel:path}")
async def web_file(request: Request, rel: str) -> Response:
    """One static file of the workbench (HTML, JS, CSS, SVG)."""
    return _serve(request, _resolve(WEB_DIR, rel, WEB_SUFFIXES))
