"""Round trips through every endpoint of the REST API (TestClient, a 2-process pool)."""

from __future__ import annotations

import csv
import hashlib
import io
import json
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient

from antpath.geometry.grid import load_npz, read_pre_txt
from antpath.service.server.app import create_app
from tests.helpers import KHI

EXAMPLES = Path(__file__).resolve().parents[2] / "service" / "examples"
PAPER75 = json.loads((EXAMPLES / "paper75.json").read_text())
FAST = {"colonies": 4, "ants": 6}


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    app = create_app(tmp_path_factory.mktemp("data"), workers=2, max_cells=20_000)
    with TestClient(app, raise_server_exceptions=False) as c:
        yield c


@pytest.fixture(scope="module")
def paper_scene(client: TestClient) -> dict[str, Any]:
    r = client.post("/scenes", json=PAPER75)
    assert r.status_code in (200, 201), r.text
    return r.json()


def wait_final(client: TestClient, plan_id: str, timeout: float = 30.0) -> dict[str, Any]:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        doc = client.get(f"/plans/{plan_id}").json()
        if doc["status"] in ("done", "failed", "cancelled"):
            return doc
        time.sleep(0.05)
    raise AssertionError(f"plan {plan_id} did not finish: {doc}")


def test_health_and_version(client: TestClient) -> None:
    assert client.get("/healthz").json()["status"] == "ok"
    v = client.get("/version").json()
    assert set(v) == {"version", "api"}


@pytest.mark.parametrize("path", sorted(KHI.glob("*.stl")), ids=lambda p: p.name)
def test_upload_every_khi_mesh(client: TestClient, path: Path) -> None:
    data = path.read_bytes()
    r = client.post("/meshes", files={"file": (path.name, data, "model/stl")})
    assert r.status_code in (200, 201), r.text
    doc = r.json()
    assert doc["id"] == doc["sha256"] == hashlib.sha256(data).hexdigest()
    assert doc["format"] == "stl" and doc["triangles"] > 1000 and doc["size"] == len(data)
    assert len(doc["bounds"]) == 2 and all(len(c) == 3 for c in doc["bounds"])
    assert doc["watertight"] is ("WD002N_F502_C" not in path.name)
    assert r.headers["location"] == f"/meshes/{doc['id']}"
    assert client.get(f"/meshes/{doc['id']}").json() == doc
    f = client.get(f"/meshes/{doc['id']}/file")
    assert f.status_code == 200 and f.content == data


def test_upload_is_idempotent_raw_and_multipart(client: TestClient) -> None:
    data = (KHI / "RS007N_J2.stl").read_bytes()
    first = client.post("/meshes?filename=j2.stl", content=data,
                        headers={"content-type": "application/octet-stream"})
    again = client.post("/meshes", files={"file": ("other-name.stl", data)})
    assert first.status_code in (200, 201) and again.status_code == 200
    assert first.json()["id"] == again.json()["id"]
    listing = client.get("/meshes").json()
    assert [m["id"] for m in listing["items"]].count(first.json()["id"]) == 1
    assert listing["total"] == len(listing["items"])


def test_upload_ascii_stl_obj_ply(client: TestClient) -> None:
    import trimesh

    box = trimesh.creation.box(extents=(1.0, 2.0, 3.0))
    for ext in ("stl", "obj", "ply"):
        kwargs = {"encoding": "ascii"} if ext == "ply" else {}
        data = box.export(file_type="stl_ascii" if ext == "stl" else ext, **kwargs)
        data = data.encode() if isinstance(data, str) else data
        r = client.post("/meshes", files={"file": (f"box.{ext}", data)})
        assert r.status_code in (200, 201), r.text
        assert r.json()["format"] == ext and r.json()["triangles"] == 12
        assert r.json()["watertight"] is True


def test_scene_round_trip_with_mesh(client: TestClient) -> None:
    data = (KHI / "RS007N_J0.stl").read_bytes()
    mesh_id = client.post("/meshes", files={"file": ("j0.stl", data)}).json()["id"]
    doc = {"workspace": {"min": [-0.3, -0.4, 0.0], "max": [0.3, 0.3, 0.4]}, "cells": [8, 8, 5],
           "tool": {"sphere": 0.01},
           "obstacles": [{"mesh_id": mesh_id, "position": [0, 0, 0], "rotation_deg": [0, 0, 0]}]}
    r = client.post("/scenes", json=doc)
    assert r.status_code == 201, r.text
    scene = r.json()
    assert r.headers["location"] == f"/scenes/{scene['id']}"
    assert scene["grid"]["cells"] == 320 and 0 < scene["grid"]["blocked"] < 320
    assert scene["mesh_ids"] == [mesh_id]
    again = client.post("/scenes", json=doc)
    assert again.status_code == 200 and again.json()["id"] == scene["id"]
    assert client.get(f"/scenes/{scene['id']}").json() == scene
    npz = client.get(f"/scenes/{scene['id']}/grid.npz")
    grid = load_npz(io.BytesIO(npz.content))
    assert grid.content_hash == scene["content_hash"] and grid.n_points == 320
    txt = client.get(f"/scenes/{scene['id']}/pre.txt")
    assert txt.status_code == 200 and txt.headers["content-type"].startswith("text/plain")
    back = read_pre_txt(io.StringIO(txt.text))
    assert np.array_equal(back.obs, grid.obs) and np.array_equal(back.mov, grid.mov)
    assert scene["id"] in [s["id"] for s in client.get("/scenes").json()["items"]]
    # a scene uses the mesh: it cannot be deleted
    d = client.delete(f"/meshes/{mesh_id}")
    assert d.status_code == 409 and d.headers["content-type"] == "application/problem+json"


def test_delete_unused_mesh(client: TestClient) -> None:
    import trimesh

    data = trimesh.creation.icosphere(subdivisions=1).export(file_type="stl")
    mid = client.post("/meshes", files={"file": ("ball.stl", data)}).json()["id"]
    assert client.delete(f"/meshes/{mid}").status_code == 204
    assert client.get(f"/meshes/{mid}").status_code == 404
    assert client.get(f"/meshes/{mid}/file").status_code == 404


def test_plan_wait_done_and_files(client: TestClient, paper_scene: dict[str, Any]) -> None:
    body = {"scene_id": paper_scene["id"], "points": [1, 50, 5, 25], "preset": "paper",
            "seed": 7, "params": FAST}
    r = client.post("/plans?wait=60", json=body)
    assert r.status_code == 201, r.text
    plan = r.json()
    assert r.headers["location"] == f"/plans/{plan['id']}"
    assert plan["status"] == "done", plan
    res = plan["result"]
    assert res["seed"] == 7 and res["points"][0] == 1 and res["points"][-1] == 25
    assert plan["progress"]["fraction"] == 1.0
    assert client.get(f"/plans/{plan['id']}").json() == plan
    txt = client.get(f"/plans/{plan['id']}/waypoints.txt").text.splitlines()
    assert len(txt) == len(res["waypoints"])
    assert [float(v) for v in txt[0].split()] == pytest.approx(res["waypoints"][0], abs=5e-10)
    assert all(len(v.split(".")[1]) == 9 for line in txt for v in line.split())
    rows = list(csv.reader(io.StringIO(client.get(f"/plans/{plan['id']}/waypoints.csv").text)))
    assert rows[0] == ["x", "y", "z", "point"] and len(rows) == len(res["waypoints"]) + 1
    assert int(rows[1][3]) == res["points"][0]
    rec = client.get(f"/runs/{plan['id']}.mcap")
    assert rec.status_code == 200 and rec.content[:8] == b"\x89MCAP0\r\n"
    # same seed, same path
    again = client.post("/plans?wait=60", json=body).json()
    assert again["result"]["points"] == res["points"]


def test_plan_async_fresh_seed_and_listing(client: TestClient,
                                           paper_scene: dict[str, Any]) -> None:
    r = client.post("/plans", json={"scene_id": paper_scene["id"], "points": [1, 50],
                                    "params": FAST})
    assert r.status_code in (201, 202), r.text
    plan = r.json()
    assert plan["status"] in ("queued", "running", "done")
    assert isinstance(plan["request"]["seed"], int)
    done = wait_final(client, plan["id"])
    assert done["status"] == "done" and done["result"]["seed"] == plan["request"]["seed"]
    page = client.get("/plans?limit=1&offset=0").json()
    assert page["total"] >= 1 and len(page["items"]) == 1
    assert page["items"][0]["id"] == plan["id"]  # newest first
    assert client.get("/plans?limit=1000&offset=100000").json()["items"] == []


def test_plan_with_world_waypoints(client: TestClient, paper_scene: dict[str, Any]) -> None:
    r = client.post("/plans?wait=60", json={"scene_id": paper_scene["id"], "seed": 3,
                                            "waypoints": [[5, 5, 5], [45, 45, 25]],
                                            "params": FAST})
    assert r.status_code == 201 and r.json()["status"] == "done", r.text


def test_cancel_running_plan(client: TestClient, paper_scene: dict[str, Any]) -> None:
    body = {"scene_id": paper_scene["id"], "points": [1, 50, 5, 25, 75], "mode": "manual",
            "seed": 1, "params": {"colonies": 100_000, "ants": 40}}
    plan = client.post("/plans", json=body).json()
    end = time.monotonic() + 20
    while client.get(f"/plans/{plan['id']}").json()["status"] != "running":
        assert time.monotonic() < end
        time.sleep(0.05)
    r = client.delete(f"/plans/{plan['id']}")
    assert r.status_code in (200, 202)
    t0 = time.monotonic()
    final = wait_final(client, plan["id"], timeout=20)
    assert final["status"] == "cancelled" and final["result"] is None
    assert time.monotonic() - t0 < 5
    assert final["progress"]["done"] > 0
    # the recording of a cancelled plan is complete, and cancelling again is harmless
    assert client.get(f"/runs/{plan['id']}.mcap").content[:8] == b"\x89MCAP0\r\n"
    assert client.delete(f"/plans/{plan['id']}").status_code == 200
    assert client.get(f"/plans/{plan['id']}/waypoints.txt").status_code == 409


def test_cancel_queued_plan(client: TestClient, paper_scene: dict[str, Any]) -> None:
    body = {"scene_id": paper_scene["id"], "points": [1, 50], "seed": 2,
            "params": {"colonies": 100_000, "ants": 40}}
    plans = [client.post("/plans", json=body).json() for _ in range(4)]
    last = plans[-1]
    assert client.get(f"/plans/{last['id']}").json()["status"] == "queued"
    r = client.delete(f"/plans/{last['id']}")
    assert r.status_code in (200, 202)
    final = wait_final(client, last["id"], timeout=10)
    assert final["status"] == "cancelled" and final["started_at"] is None
    for p in plans[:-1]:
        client.delete(f"/plans/{p['id']}")
    for p in plans[:-1]:
        assert wait_final(client, p["id"], timeout=20)["status"] == "cancelled"
