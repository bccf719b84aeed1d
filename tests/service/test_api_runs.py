"""GET /runs and POST /runs/replay: recordings listed, summarised and re-run over HTTP."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from antpath.service.server.app import create_app

EXAMPLES = Path(__file__).resolve().parents[2] / "service" / "examples"
PAPER75 = json.loads((EXAMPLES / "paper75.json").read_text())


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    app = create_app(tmp_path_factory.mktemp("data"), workers=1, max_cells=20_000)
    with TestClient(app, raise_server_exceptions=False) as c:
        yield c


@pytest.fixture(scope="module")
def done_plan(client: TestClient) -> dict:
    scene = client.post("/scenes", json=PAPER75).json()
    r = client.post("/plans?wait=60", json={"scene_id": scene["id"], "points": [1, 50, 5],
                                            "mode": "auto", "preset": "paper", "seed": 7,
                                            "params": {"colonies": 5, "ants": 8}})
    assert r.status_code == 201, r.text
    assert r.json()["status"] == "done"
    return r.json()


def test_runs_list_the_recorded_plan(client: TestClient, done_plan: dict) -> None:
    doc = client.get("/runs").json()
    assert doc["total"] == 1
    item = doc["items"][0]
    assert item["id"] == done_plan["id"] and item["status"] == "done"
    assert item["mode"] == "auto" and item["preset"] == "paper" and item["seed"] == 7
    assert item["waypoints"] == 3 and item["size"] > 1000
    assert client.get(item["recording"]).status_code == 200


def test_replay_upload_summarises_and_verifies(client: TestClient, done_plan: dict) -> None:
    data = client.get(f"/runs/{done_plan['id']}.mcap").content
    r = client.post("/runs/replay?verify=true", content=data,
                    headers={"content-type": "application/octet-stream"})
    assert r.status_code == 200, r.text
    doc = r.json()
    assert doc["summary"]["request"]["seed"] == 7
    assert doc["summary"]["result"]["waypoints"] == done_plan["result"]["waypoints"]
    assert doc["verify"]["identical"] is True, doc["verify"]
    plain = client.post("/runs/replay", files={"file": ("run.mcap", data)}).json()
    assert plain["verify"] is None and plain["summary"]["status"] == doc["summary"]["status"]


def test_replay_of_a_damaged_file_is_a_problem(client: TestClient, done_plan: dict) -> None:
    data = client.get(f"/runs/{done_plan['id']}.mcap").content
    for body in (b"", b"not an mcap at all", data[: len(data) // 2]):
        r = client.post("/runs/replay", content=body,
                        headers={"content-type": "application/octet-stream"})
        assert 400 <= r.status_code < 500, (r.status_code, r.text)
        assert r.headers["content-type"].startswith("application/problem+json")
        assert r.json()["status"] == r.status_code and r.json()["detail"]


def test_replay_verify_is_held_to_the_work_bound(tmp_path, client: TestClient,
                                                 done_plan: dict) -> None:
    data = client.get(f"/runs/{done_plan['id']}.mcap").content
    small = create_app(tmp_path, workers=1, max_ant_walks=100)  # the run made 5 x 8 x 3 = 120
    with TestClient(small, raise_server_exceptions=False) as c:
        headers = {"content-type": "application/octet-stream"}
        r = c.post("/runs/replay?verify=true", content=data, headers=headers)
        assert r.status_code == 422 and r.json()["field"] == "request.params", r.text
        assert c.post("/runs/replay", content=data, headers=headers).status_code == 200
