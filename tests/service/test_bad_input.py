"""Bad input: every malformed mesh, scene and plan request gets a 4xx problem naming the
problem, the service stays up, and nothing stored changes (listings and files compared)."""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from antpath.service.server.app import create_app
from tests.service import corpus

PROBLEM_KEYS = {"type", "title", "status", "detail"}
MESHES = {**corpus.meshes(), **corpus.meshes_needing_fixes()}


@pytest.fixture(scope="module")
def data_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("data")


@pytest.fixture(scope="module")
def client(data_dir: Path) -> Iterator[TestClient]:
    app = create_app(data_dir, workers=1, max_cells=50_000, max_upload=4 * 1024 * 1024)
    with TestClient(app, raise_server_exceptions=False) as c:
        yield c


@pytest.fixture(scope="module")
def stored(client: TestClient) -> dict[str, Any]:
    """Something stored already: a mesh, a scene using it, a finished plan."""
    mesh = client.post("/meshes", files={"file": ("cube.stl", corpus.good_stl())})
    assert mesh.status_code == 201, mesh.text
    scene = dict(corpus.W, obstacles=[{"mesh_id": mesh.json()["id"], "scale": 0.5,
                                       "position": [2, 2, 2]}])
    sc = client.post("/scenes", json=scene)
    assert sc.status_code == 201, sc.text
    plan = client.post("/plans?wait=60", json={"scene_id": sc.json()["id"], "points": [1, 64],
                                               "seed": 1, "params": {"colonies": 2, "ants": 3}})
    assert plan.status_code == 201 and plan.json()["status"] == "done", plan.text
    return {"mesh": mesh.json(), "scene": sc.json(), "plan": plan.json()}


def snapshot(client: TestClient, data_dir: Path) -> dict[str, Any]:
    """Everything a user or the disk can see (SQLite's own files aside)."""
    files = {}
    for p in sorted(data_dir.rglob("*")):
        if p.is_file() and not p.name.startswith("antpath.sqlite3"):
            files[str(p.relative_to(data_dir))] = hashlib.sha256(p.read_bytes()).hexdigest()
    return {"meshes": client.get("/meshes?limit=1000").json(),
            "scenes": client.get("/scenes?limit=1000").json(),
            "plans": client.get("/plans?limit=1000").json(), "files": files}


def assert_problem(r: Any, pattern: str, statuses: tuple[int, ...] = (400, 413, 415, 422)
                   ) -> dict[str, Any]:
    assert r.status_code in statuses, (r.status_code, r.text[:500])
    assert r.headers["content-type"].startswith("application/problem+json"), r.headers
    doc = r.json()
    assert PROBLEM_KEYS <= set(doc), doc
    assert doc["status"] == r.status_code
    assert isinstance(doc["detail"], str) and doc["detail"], doc
    assert doc["type"].startswith("/problems/"), doc
    text = f"{doc.get('field', '')}: {doc['detail']}"
    assert re.search(pattern, text, re.I), f"{pattern!r} not in {text!r}"
    return doc


def _post(client: TestClient, url: str, body: Any) -> Any:
    if isinstance(body, str | bytes):
        return client.post(url, content=body, headers={"content-type": "application/json"})
    return client.post(url, json=body)


@pytest.fixture
def unchanged(client: TestClient, data_dir: Path, stored: dict[str, Any]) -> Iterator[None]:
    before = snapshot(client, data_dir)
    yield
    assert client.get("/healthz").json()["status"] == "ok"
    after = snapshot(client, data_dir)
    assert after == before


@pytest.mark.parametrize("name", sorted(MESHES))
def test_malformed_mesh_multipart(client: TestClient, unchanged: None, name: str) -> None:
    data, pattern = MESHES[name]
    r = client.post("/meshes", files={"file": (name, data, "application/octet-stream")})
    doc = assert_problem(r, pattern)
    assert doc.get("field") == "file"


@pytest.mark.parametrize("name", sorted(MESHES))
def test_malformed_mesh_raw(client: TestClient, unchanged: None, name: str) -> None:
    data, pattern = MESHES[name]
    r = client.post(f"/meshes?filename={name}", content=data,
                    headers={"content-type": "application/octet-stream"})
    assert_problem(r, pattern)


@pytest.mark.parametrize("name, pattern", [
    ("cube.txt", r"filename.*unsupported"), ("cube", r"filename.*unsupported"),
    ("cube.stl.exe", r"filename.*unsupported"), (".stl", r"filename"),
    ("cube.stl\x00.png", r"filename"), ("", r"filename|file"),
])
def test_bad_mesh_file_names(client: TestClient, unchanged: None, name: str,
                             pattern: str) -> None:
    r = client.post("/meshes", files={"file": (name, corpus.good_stl())})
    assert_problem(r, pattern)


@pytest.mark.parametrize("body, ctype, pattern", [
    (b"--x\r\nContent-Disposition: form-data; name=\"file\"\r\n\r\nabc", "multipart/form-data",
     r"multipart|file"),
    (b"--b\r\nContent-Disposition: form-data; name=\"other\"; filename=\"a.stl\"\r\n\r\n"
     b"abc\r\n--b--\r\n", "multipart/form-data; boundary=b", r"file"),
    (b"", "multipart/form-data; boundary=b", r"file|multipart"),
    (b"solid", "application/octet-stream", r"filename"),    # raw without ?filename
])
def test_malformed_upload_bodies(client: TestClient, unchanged: None, body: bytes, ctype: str,
                                 pattern: str) -> None:
    r = client.post("/meshes", content=body, headers={"content-type": ctype})
    assert_problem(r, pattern)


def test_mesh_over_the_upload_limit(client: TestClient, unchanged: None) -> None:
    big = b"\0" * (4 * 1024 * 1024 + 1)
    r = client.post("/meshes?filename=big.stl", content=big,
                    headers={"content-type": "application/octet-stream"})
    assert_problem(r, r"limit", statuses=(413,))


@pytest.mark.parametrize("name", sorted(corpus.SCENES))
def test_malformed_scene(client: TestClient, unchanged: None, name: str) -> None:
    body, pattern = corpus.SCENES[name]
    assert_problem(_post(client, "/scenes", body), pattern)


def test_malformed_plans(client: TestClient, data_dir: Path, stored: dict[str, Any]) -> None:
    cases = corpus.plans(stored["scene"]["id"])
    for name, (body, pattern) in sorted(cases.items()):
        before = snapshot(client, data_dir)
        r = _post(client, "/plans?wait=5", body)
        try:
            assert_problem(r, pattern)
        except AssertionError as exc:
            raise AssertionError(f"plan case {name!r}: {exc}") from None
        assert snapshot(client, data_dir) == before, name
    assert client.get("/healthz").json()["status"] == "ok"


@pytest.mark.parametrize("url", ["/plans?wait=-1", "/plans?wait=nan", "/plans?wait=inf",
                                 "/plans?wait=1e9", "/plans?wait=abc"])
def test_bad_wait(client: TestClient, unchanged: None, stored: dict[str, Any],
                  url: str) -> None:
    r = client.post(url, json={"scene_id": stored["scene"]["id"], "points": [1, 2]})
    assert_problem(r, r"wait")


@pytest.mark.parametrize("url", ["/meshes?limit=0", "/meshes?limit=100000", "/scenes?offset=-1",
                                 "/plans?limit=abc", "/plans?offset=1e99"])
def test_bad_listing_queries(client: TestClient, unchanged: None, url: str) -> None:
    assert_problem(client.get(url), r"limit|offset")


def test_bad_input_never_breaks_good_input(client: TestClient, stored: dict[str, Any]) -> None:
    """After the whole corpus, the stored objects are still served and a new plan works."""
    assert client.get(f"/meshes/{stored['mesh']['id']}").json() == stored["mesh"]
    assert client.get(f"/plans/{stored['plan']['id']}").json() == stored["plan"]
    r = client.post("/plans?wait=60", json={"scene_id": stored["scene"]["id"],
                                            "points": [1, 64], "seed": 2,
                                            "params": {"colonies": 2, "ants": 3}})
    assert r.status_code == 201 and r.json()["status"] == "done", r.text
    assert json.loads(json.dumps(r.json()["result"]))["min_clearance"] > 0
