"""Every error is RFC 9457 problem JSON with the right status, and names its field."""

from __future__ import annotations

import json
import socket
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
from fastapi.testclient import TestClient

from antpath.service.server.app import create_app

EXAMPLES = Path(__file__).resolve().parents[2] / "service" / "examples"
PAPER75 = json.loads((EXAMPLES / "paper75.json").read_text())
LIMIT = 256 * 1024


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    app = create_app(tmp_path_factory.mktemp("data"), workers=1, max_cells=5000,
                     max_upload=LIMIT)
    with TestClient(app, raise_server_exceptions=False) as c:
        yield c


@pytest.fixture(scope="module")
def scene_id(client: TestClient) -> str:
    return str(client.post("/scenes", json=PAPER75).json()["id"])


def problem(r: httpx.Response, status: int, field: str | None = None) -> dict[str, Any]:
    assert r.status_code == status, r.text
    assert r.headers["content-type"] == "application/problem+json"
    doc = r.json()
    assert doc["status"] == status
    assert {"type", "title", "status", "detail"} <= set(doc)
    if field is not None:
        assert doc["field"] == field, doc
        assert any(e["field"] == field for e in doc["errors"]), doc
    return doc


# ----------------------------------------------------------------------------- uploads


def test_upload_not_a_mesh(client: TestClient) -> None:
    doc = problem(client.post("/meshes", files={"file": ("x.stl", b"hello, not a mesh")}), 422,
                  "file")
    assert "x.stl" in doc["detail"]
    assert client.get("/meshes").json()["total"] == 0  # nothing half-written


def test_upload_empty_and_missing(client: TestClient) -> None:
    problem(client.post("/meshes", files={"file": ("x.stl", b"")}), 422, "file")
    problem(client.post("/meshes", files={"other": ("x.stl", b"abc")}), 422, "file")
    problem(client.post("/meshes", content=b"solid x\nendsolid x\n"), 422, "filename")
    problem(client.post("/meshes?filename=x.step", content=b"abc"), 422, "filename")


def test_upload_non_finite(client: TestClient) -> None:
    text = ("solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 0 0\n"
            "vertex 0 1 0\nendloop\nendfacet\nendsolid t\n")
    problem(client.post("/meshes", files={"file": ("t.stl", text.encode())}), 422, "file")
    obj = "v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n"
    problem(client.post("/meshes", files={"file": ("t.obj", obj.encode())}), 422, "file")


def test_upload_too_large_content_length(client: TestClient) -> None:
    problem(client.post("/meshes?filename=big.stl", content=b"\0" * (LIMIT + 1)), 413)
    problem(client.post("/meshes", files={"file": ("big.stl", b"\0" * (LIMIT + 10))}), 413)
    problem(client.post("/scenes", content=b" " * (LIMIT + 1),
                        headers={"content-type": "application/json"}), 413)


def test_upload_too_large_streamed(client: TestClient) -> None:
    sent = 0

    def chunks() -> Iterator[bytes]:
        nonlocal sent
        for _ in range(64):
            sent += 64 * 1024
            yield b"\0" * (64 * 1024)

    problem(client.post("/meshes?filename=big.stl", content=chunks()), 413)
    sent_json = 0

    def json_chunks() -> Iterator[bytes]:
        nonlocal sent_json
        yield b'{"workspace": "'
        for _ in range(64):
            sent_json += 64 * 1024
            yield b"a" * (64 * 1024)

    problem(client.post("/scenes", content=json_chunks(),
                        headers={"content-type": "application/json"}), 413)


def test_413_before_the_body_is_read(tmp_path: Path) -> None:
    """Over a real socket: the answer comes while the client is still sending."""
    import uvicorn

    app = create_app(tmp_path, workers=1, max_upload=LIMIT)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="error",
                                           lifespan="off"))
    th = threading.Thread(target=server.run, daemon=True)
    th.start()
    try:
        end = time.monotonic() + 10
        while not server.started:
            assert time.monotonic() < end
            time.sleep(0.02)
        for headers in ({"Content-Length": str(100 * LIMIT)}, {"Transfer-Encoding": "chunked"}):
            with socket.create_connection(("127.0.0.1", port), timeout=5) as c:
                head = "".join(f"{k}: {v}\r\n" for k, v in headers.items())
                c.sendall(f"POST /meshes?filename=a.stl HTTP/1.1\r\nHost: x\r\n{head}"
                          "Content-Type: application/octet-stream\r\n\r\n".encode())
                chunked = "Transfer-Encoding" in headers
                sent, reply = 0, b""
                c.settimeout(0.01)
                while sent < 100 * LIMIT and not reply:
                    block = b"\0" * 16384
                    try:
                        c.sendall((b"4000\r\n" + block + b"\r\n") if chunked else block)
                    except OSError:
                        break
                    sent += len(block)
                    try:
                        reply = c.recv(65536)
                    except TimeoutError:
                        pass
                c.settimeout(5)
                while b"\r\n\r\n" not in reply:
                    more = c.recv(65536)
                    if not more:
                        break
                    reply += more
                assert reply.startswith(b"HTTP/1.1 413"), reply[:200]
                assert b"application/problem+json" in reply
                assert sent < 100 * LIMIT  # answered before the whole body was sent
    finally:
        server.should_exit = True
        th.join(10)
        app.state.jobs.shutdown()


# ----------------------------------------------------------------------------- ids


@pytest.mark.parametrize("path", ["/meshes/nope", "/meshes/nope/file", "/scenes/nope",
                                  "/scenes/nope/grid.npz", "/scenes/nope/pre.txt",
                                  "/plans/nope", "/plans/nope/waypoints.txt",
                                  "/plans/nope/waypoints.csv", "/runs/nope.mcap", "/nothing"])
def test_unknown_ids_in_path_are_404(client: TestClient, path: str) -> None:
    problem(client.get(path), 404)


def test_unknown_ids_in_body_are_422(client: TestClient) -> None:
    problem(client.post("/plans", json={"scene_id": "nope", "points": [1, 2]}), 422,
            "scene_id")
    doc = {**PAPER75, "obstacles": [{"mesh_id": "f" * 64}]}
    problem(client.post("/scenes", json=doc), 422, "obstacles[0].mesh_id")


def test_delete_unknown(client: TestClient) -> None:
    problem(client.delete("/meshes/nope"), 404)
    problem(client.delete("/plans/nope"), 404)
    problem(client.put("/plans/nope"), 405)


# ----------------------------------------------------------------------------- bodies


def test_server_paths_are_rejected(client: TestClient) -> None:
    doc = {**PAPER75, "obstacles": [{"mesh": "/etc/passwd"}]}
    d = problem(client.post("/scenes", json=doc), 422, "obstacles[0].mesh")
    assert "mesh_id" in d["detail"]


@pytest.mark.parametrize("body,field", [
    ({**PAPER75, "colour": "red"}, "colour"),
    ({**PAPER75, "workspace": {"min": [0, 0, 0], "max": [1, 1, 1], "x": 1}}, "workspace.x"),
    ({**PAPER75, "obstacles": [{"box": {"min": [0, 0, 0], "max": [1, 1, 1], "q": 1}}]},
     "obstacles[0].box.q"),
    ({**PAPER75, "cells": [5, 5, 1e300]}, "cells[2]"),
    ({**PAPER75, "workspace": {"min": [0, 0, 0], "max": [1e300, 1, 1]}}, "workspace.max[0]"),
    ({**PAPER75, "cells": [100, 100, 100]}, "cells"),
    ({**PAPER75, "workspace": {"min": [0, 0, 0], "max": [0, 1, 1]}}, "workspace.max"),
    ({**PAPER75, "obstacles": [{"box": {"min": [0, 0, 0]}}]}, "obstacles[0].box.max"),
    ({**PAPER75, "obstacles": [{"sphere": {"center": [0, 0, 0], "radius": -1}}]},
     "obstacles[0].sphere.radius"),
    ({**PAPER75, "obstacles": [{"points": [0]}]}, "obstacles[0].points[0]"),
    ({**PAPER75, "obstacles": [{"points": [999]}]}, "obstacles[0].points[0]"),
])
def test_bad_scenes(client: TestClient, body: dict[str, Any], field: str) -> None:
    problem(client.post("/scenes", json=body), 422, field)


def test_non_finite_json(client: TestClient) -> None:
    raw = json.dumps(PAPER75).replace("50,", "NaN,", 1)
    problem(client.post("/scenes", content=raw, headers={"content-type": "application/json"}),
            422)
    problem(client.post("/scenes", content=b"{not json",
                        headers={"content-type": "application/json"}), 422)
    problem(client.post("/scenes", content=b"[" * 100_000,
                        headers={"content-type": "application/json"}), 422)


@pytest.mark.parametrize("extra,field", [
    ({"colour": 1}, "colour"),
    ({"mode": "random"}, "mode"),
    ({"params": {"rho": 2}}, "params.rho"),
    ({"params": {"gamma": 2}}, "params.gamma"),
    ({"params": {"colonies": 0}}, "params.colonies"),
    ({"params": {"ants": 10**12}}, "params.ants"),
    ({"params": {"colonies": 100_000, "ants": 100_000}}, "params"),  # over max_ant_walks
    ({"seed": -1}, "seed"),
    ({"preset": "fastest"}, "preset"),
    ({"smoothing": "rubber"}, "smoothing"),
    ({"taut_budget": -1}, "taut_budget"),
    ({"taut_budget": 10**9}, "taut_budget"),
    ({"taut_budget": 1.5}, "taut_budget"),
])
def test_bad_plan_requests(client: TestClient, scene_id: str, extra: dict[str, Any],
                           field: str) -> None:
    problem(client.post("/plans", json={"scene_id": scene_id, "points": [1, 50], **extra}),
            422, field)


def test_bad_waypoints(client: TestClient, scene_id: str) -> None:
    base = {"scene_id": scene_id}
    problem(client.post("/plans", json={**base, "points": [1, 50], "waypoints": [[1, 1, 1]]}),
            422)
    problem(client.post("/plans", json={**base}), 422)
    problem(client.post("/plans", json={**base, "points": [1]}), 422, "points")
    problem(client.post("/plans", json={**base, "points": [1, 76]}), 422, "points[1]")
    # point 12 is an obstacle; (500, 5, 5) is outside the workspace
    d = problem(client.post("/plans", json={**base, "points": [1, 12]}), 422, "waypoints[1]")
    assert d["index"] == 1
    d = problem(client.post("/plans", json={**base, "waypoints": [[5, 5, 5], [500, 5, 5]]}),
                422, "waypoints[1]")
    raw = json.dumps({"scene_id": scene_id, "waypoints": [[5, 5, 5], [float("inf"), 5, 5]]})
    assert "Infinity" in raw
    problem(client.post("/plans", content=raw, headers={"content-type": "application/json"}),
            422)
    problem(client.post("/plans?wait=-1", json={**base, "points": [1, 50]}), 422, "wait")
    problem(client.post("/plans?wait=nan", json={**base, "points": [1, 50]}), 422, "wait")
    problem(client.get("/plans?limit=0"), 422, "limit")
    problem(client.get("/plans?offset=-3"), 422, "offset")


def test_no_path_names_the_leg(client: TestClient) -> None:
    # a wall of point obstacles cuts the 75-point space in two (the layer y = 2 blocked)
    wall = list(range(31, 46))
    doc = {**PAPER75, "obstacles": [{"points": wall}]}
    sid = client.post("/scenes", json=doc).json()["id"]
    r = client.post("/plans?wait=30", json={"scene_id": sid, "points": [1, 75, 2],
                                           "params": {"colonies": 2, "ants": 2}})
    if r.status_code == 422:
        d = problem(r, 422)
        assert d.get("leg") == [0, 1], d
    else:
        plan = r.json()
        assert plan["status"] == "failed", plan
        assert plan["error"]["leg"] == [0, 1] and plan["error"]["status"] == 422


def test_wrong_media_types(client: TestClient) -> None:
    problem(client.post("/scenes", content=json.dumps(PAPER75),
                        headers={"content-type": "text/plain"}), 422)
    problem(client.post("/meshes", content=b"--x\r\n",
                        headers={"content-type": "multipart/form-data; boundary=x"}), 422)
