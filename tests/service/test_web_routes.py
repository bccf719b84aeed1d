"""The workbench's static routes (no browser): what is served, how, and what is not."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from antpath.service.server.app import create_app
from antpath.service.server.web_routes import WEB_DIR


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory):  # noqa: ANN201
    app = create_app(tmp_path_factory.mktemp("web"), workers=1)
    with TestClient(app) as c:
        yield c


def test_the_page_is_served_at_the_root_with_a_same_origin_policy(client: TestClient) -> None:
    r = client.get("/")
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/html")
    csp = r.headers["content-security-policy"]
    assert "default-src 'self'" in csp and "connect-src 'self'" in csp
    html = r.text
    for hook in ("upload-input", "example-select", "pitch-input", "tool-radius-input",
                 "build-scene", "viewport", "target-add", "mode-select", "preset-select",
                 "seed-input", "plan-button", "plan-progress", "plan-result", "result-length",
                 "result-optimum", "result-clearance", "download-waypoints", "download-mcap",
                 "replay-input"):
        assert f'data-testid="{hook}"' in html, hook


def test_every_reference_of_the_page_is_relative_to_its_origin() -> None:
    """No URL with a scheme or a protocol-relative one in any file the page loads."""
    for path in [*WEB_DIR.glob("*.html"), *WEB_DIR.glob("*.css"), *WEB_DIR.glob("js/*.js")]:
        text = path.read_text()
        assert not re.search(r"""(src|href|url)\s*[=(]\s*["']?(https?:)?//""", text), path
        assert not re.search(r"""fetch\(\s*["'`]https?:""", text), path
        assert not re.search(r"""\bimport\b[^'"]*['"]https?:""", text), path


def test_assets_are_compressed_and_revalidated(client: TestClient) -> None:
    r = client.get("/web/vendor/three/three.core.js", headers={"Accept-Encoding": "gzip"})
    assert r.status_code == 200 and r.headers["content-encoding"] == "gzip"
    assert r.headers["content-type"].startswith("text/javascript")
    raw = (WEB_DIR / "vendor/three/three.core.js").read_bytes()
    assert r.content == raw      # httpx decodes gzip
    assert int(r.headers["content-length"]) < len(raw) / 3
    etag = r.headers["etag"]
    again = client.get("/web/vendor/three/three.core.js", headers={"If-None-Match": etag})
    assert again.status_code == 304 and again.content == b""
    plain = client.get("/web/app.css", headers={"Accept-Encoding": "identity"})
    assert "content-encoding" not in plain.headers and plain.content == (
        WEB_DIR / "app.css").read_bytes()


def test_three_is_vendored_with_its_licence_at_the_pinned_version() -> None:
    pinned = json.loads((WEB_DIR / "package.json").read_text())["dependencies"]["three"]
    lock = json.loads((WEB_DIR / "package-lock.json").read_text())
    assert lock["packages"]["node_modules/three"]["version"] == pinned
    vendor = WEB_DIR / "vendor/three"
    assert (vendor / "VERSION").read_text().strip() == pinned
    assert "MIT License" in (vendor / "LICENSE").read_text()
    revision = re.search(r"const REVISION = '(\d+)'", (vendor / "three.core.js").read_text())
    assert revision and pinned == f"0.{revision.group(1)}.0"


@pytest.mark.parametrize("path", ["/web/package.json", "/web/package-lock.json",
                                  "/web/../app.py", "/web/%2e%2e/app.py", "/web/js",
                                  "/web/examples/../app.py", "/web/nothing.js",
                                  "/web/examples/meshes/missing.stl"])
def test_nothing_else_is_served(client: TestClient, path: str) -> None:
    r = client.get(path)
    assert r.status_code == 404
    assert r.headers["content-type"] == "application/problem+json"
    assert r.json()["status"] == 404


def test_examples_are_listed_and_their_meshes_served(client: TestClient) -> None:
    items = client.get("/web/examples.json").json()
    names = {i["name"] for i in items}
    assert {"workcell", "rs010n", "paper75"} <= names
    work = client.get(next(i["file"] for i in items if i["name"] == "workcell")).json()
    mesh = next(o["mesh"] for o in work["obstacles"] if "mesh" in o)
    r = client.get(f"/web/examples/{mesh}")
    examples = Path(WEB_DIR).parent / "examples"
    assert r.status_code == 200 and r.content == (examples / mesh).read_bytes()


def test_the_static_routes_are_not_in_the_api_schema(client: TestClient) -> None:
    paths = client.get("/openapi.json").json()["paths"]
    assert "/" not in paths and not any(p.startswith("/web") for p in paths)
