"""The API takes 1,000 waypoints in one auto plan (and refuses 1,001), with stage progress."""

from __future__ import annotations

import json
import time
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient

from antpath.geometry.grid import build_grid
from antpath.service.server.app import create_app
from antpath.service.storage.scenefile import load_scene_file

SCENE = {"workspace": {"min": [0, 0, 0], "max": [1.2, 1.2, 0.8]}, "cells": [12, 12, 8],
         "tool": {"sphere": 0.01}, "connectivity": "26",
         "obstacles": [{"box": {"min": [0.5, 0.0, 0.0], "max": [0.6, 0.9, 0.8]}}]}


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    app = create_app(tmp_path_factory.mktemp("data"), workers=1, max_cells=5000)
    with TestClient(app, raise_server_exceptions=False) as c:
        yield c


@pytest.fixture(scope="module")
def scene(client: TestClient) -> dict[str, Any]:
    r = client.post("/scenes", json=SCENE)
    assert r.status_code == 201, r.text
    return dict(r.json())


def free_points(tmp_path_factory: pytest.TempPathFactory, k: int) -> list[int]:
    """k free point numbers of SCENE (its grid built here the same way)."""
    path = tmp_path_factory.mktemp("scene") / "scene.json"
    path.write_text(json.dumps(SCENE))
    grid = build_grid(load_scene_file(path))
    free = np.flatnonzero(np.asarray(grid.obs) == 1) + 1
    assert free.size >= k
    return [int(p) for p in free[:k]]


def test_1001_waypoints_are_refused(client: TestClient, scene: dict[str, Any]) -> None:
    pts = list(range(1, 1002))
    r = client.post("/plans", json={"scene_id": scene["id"], "points": pts, "mode": "auto"})
    assert r.status_code == 422
    assert r.headers["content-type"] == "application/problem+json"
    assert r.json()["field"] == "points"
    wps = [[0.05, 0.05, 0.05]] * 1001
    r = client.post("/plans", json={"scene_id": scene["id"], "waypoints": wps, "mode": "auto"})
    assert r.status_code == 422 and r.json()["field"] == "waypoints"


def test_paper_preset_past_its_bound_is_422(client: TestClient, scene: dict[str, Any],
                                            tmp_path_factory: pytest.TempPathFactory) -> None:
    pts = free_points(tmp_path_factory, 60)
    r = client.post("/plans", json={"scene_id": scene["id"], "points": pts, "mode": "auto",
                                    "preset": "paper", "seed": 1})
    assert r.status_code == 422, r.text
    assert r.json()["field"] == "preset"


def test_1000_waypoints_plan_with_stage_progress(
        client: TestClient, scene: dict[str, Any],
        tmp_path_factory: pytest.TempPathFactory) -> None:
    pts = free_points(tmp_path_factory, 1000)
    r = client.post("/plans", json={"scene_id": scene["id"], "points": pts, "mode": "auto",
                                    "seed": 2, "smooth": False})
    assert r.status_code in (201, 202), r.text
    plan_id = r.json()["id"]
    deadline = time.monotonic() + 300
    seen_stages: set[str] = set()
    doc = r.json()
    while doc["status"] in ("queued", "running") and time.monotonic() < deadline:
        time.sleep(0.5)
        doc = client.get(f"/plans/{plan_id}").json()
        seen_stages |= {s["stage"] for s in doc["progress"].get("stages", [])}
    assert doc["status"] == "done", doc.get("error")
    res = doc["result"]
    assert res["order"][0] == 0 and sorted(res["order"]) == list(range(1000))
    assert len(res["legs"]) == 999 and all(leg["gap"] == 0.0 for leg in res["legs"])
    assert {s["stage"] for s in doc["progress"]["stages"]} == {"matrix", "order", "legs"}
    assert doc["progress"]["fraction"] == 1.0
    assert set(res["stage_seconds"]) >= {"matrix", "order", "legs"}
    assert np.isfinite(res["length"])
