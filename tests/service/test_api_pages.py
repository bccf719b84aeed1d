"""405s name every method in ``Allow``; /docs and /redoc work offline; mesh problems agree
with docs/api.md."""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from antpath.service.server.app import create_app

DOCS_API = (Path(__file__).resolve().parents[2] / "docs" / "api.md").read_text()


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    app = create_app(tmp_path_factory.mktemp("data"), workers=1)
    with TestClient(app, raise_server_exceptions=False) as c:
        yield c


@pytest.mark.parametrize(("method", "url", "allow"), [
    ("PUT", "/plans/nope", "GET, DELETE"),
    ("PATCH", "/plans", "GET, POST"),
    ("DELETE", "/healthz", "GET"),
    ("POST", "/meshes/abc/file", "GET"),
    ("PUT", "/runs/abc.mcap", "GET"),
    ("GET", "/runs/replay", "POST"),
])
def test_405_names_every_allowed_method(client: TestClient, method: str, url: str,
                                        allow: str) -> None:
    r = client.request(method, url)
    assert r.status_code == 405, r.text
    assert r.headers["allow"] == allow
    assert r.json()["detail"] == f"{method} is not allowed here; use {allow}"


@pytest.mark.parametrize("page", ["/docs", "/redoc"])
def test_doc_pages_load_no_asset_from_outside(client: TestClient, page: str) -> None:
    r = client.get(page)
    assert r.status_code == 200
    html = r.text
    urls = re.findall(r"""(?:src|href)=["']([^"']+)["']""", html) + \
        re.findall(r"""(?:url|Url):\s*['"]([^'"]+)['"]""", html)
    assert urls, html
    for url in urls:
        assert url.startswith("/"), f"{page} loads {url} from outside the service"
        if url == "/openapi.json":
            continue
        asset = client.get(url)
        assert asset.status_code == 200, url
        assert len(asset.content) > 100, url
    assert "cdn" not in html.lower() and "fonts.googleapis" not in html


def test_docs_assets_are_swagger_ui_5(client: TestClient) -> None:
    js = client.get("/docs-assets/swagger-ui-bundle.js").text
    assert "SwaggerUIBundle" in js
    # the spec is OpenAPI 3.1, which Swagger UI renders from version 5 on
    assert client.get("/openapi.json").json()["openapi"].startswith("3.1")
    assert re.search(r'"5\.\d+\.\d+"', js)


def _slug_row(slug: str) -> str:
    row = next(line for line in DOCS_API.splitlines() if f"/problems/{slug}`" in line)
    return row


def test_empty_and_non_finite_upload_are_invalid_mesh_as_documented(client: TestClient) -> None:
    row = _slug_row("invalid-mesh")
    assert "empty" in row and "non-finite" in row
    r = client.post("/meshes", files={"file": ("x.stl", b"")})
    assert r.status_code == 422
    assert r.json()["type"] == "/problems/invalid-mesh"
    assert r.json()["field"] == "file"
    text = ("solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 0 0\n"
            "vertex 0 1 0\nendloop\nendfacet\nendsolid t\n")
    r = client.post("/meshes", files={"file": ("t.stl", text.encode())})
    assert r.json()["type"] == "/problems/invalid-mesh", r.text
