"""A restart keeps every finished plan and run; plans a dead (or stopped) server left live
are queued again and finish with the result they would have had (durable jobs: until issue
18 they were marked failed, "server restarted")."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from fastapi.testclient import TestClient

from antpath.service.server.app import create_app
from antpath.service.storage.store import TMP_PREFIX
from tests.helpers import KHI

EXAMPLES = Path(__file__).resolve().parents[2] / "service" / "examples"


def test_restart_keeps_finished_plans_and_runs(tmp_path: Path) -> None:
    mesh = (KHI / "WD002N_F502_LOGO_Kawasaki.stl").read_bytes()
    with TestClient(create_app(tmp_path, workers=1), raise_server_exceptions=False) as c:
        mesh_id = c.post("/meshes", files={"file": ("logo.stl", mesh)}).json()["id"]
        scene = c.post("/scenes", json=json.loads((EXAMPLES / "paper75.json").read_text()))
        sid = scene.json()["id"]
        plan = c.post("/plans?wait=60", json={"scene_id": sid, "points": [1, 50], "seed": 5,
                                              "params": {"colonies": 3, "ants": 4}}).json()
        assert plan["status"] == "done"
        mcap = c.get(f"/runs/{plan['id']}.mcap").content
        # a failed upload leaves nothing behind
        assert c.post("/meshes", files={"file": ("bad.stl", b"junk")}).status_code == 422
        store = c.app.state.store  # type: ignore[attr-defined]
        # plans a dead server left behind: one running, one queued, and a half-written run
        store.add_plan("a" * 32, sid, plan["request"])
        assert store.start_plan("a" * 32)
        store.add_plan("b" * 32, sid, plan["request"])
    (tmp_path / "runs" / f"{TMP_PREFIX}x-{'a' * 32}.mcap").write_bytes(b"\x89MCAP0\r\n")

    with TestClient(create_app(tmp_path, workers=1), raise_server_exceptions=False) as c:
        again = c.get(f"/plans/{plan['id']}").json()
        assert again == plan
        assert c.get(f"/runs/{plan['id']}.mcap").content == mcap
        assert c.get(f"/plans/{plan['id']}/waypoints.txt").status_code == 200
        for pid in ("a" * 32, "b" * 32):   # re-queued: the same request, the same result
            doc = _wait(c, pid)
            assert doc["status"] == "done", doc
            assert _without_seconds(doc["result"]) == _without_seconds(plan["result"])
            assert c.get(f"/runs/{pid}.mcap").status_code == 200
        assert [m["id"] for m in c.get("/meshes").json()["items"]] == [mesh_id]
        assert c.get(f"/scenes/{sid}/grid.npz").status_code == 200
        assert c.get("/plans").json()["total"] == 3
    leftovers = [p for p in tmp_path.rglob(f"{TMP_PREFIX}*")]
    assert leftovers == []


def test_stopping_the_server_keeps_live_plans_queued(tmp_path: Path) -> None:
    """A stop interrupts the running plan at once; on the next start both plans are live
    again (until issue 18 they were failed "server restarted")."""
    app = create_app(tmp_path, workers=1)
    with TestClient(app, raise_server_exceptions=False) as c:
        sid = c.post("/scenes", json=json.loads((EXAMPLES / "paper75.json").read_text()))
        body = {"scene_id": sid.json()["id"], "points": [1, 50],
                "params": {"colonies": 100_000, "ants": 40}}
        running = c.post("/plans", json=body).json()
        queued = c.post("/plans", json=body).json()
        end = time.monotonic() + 60
        # colonies running (a fresh worker compiles its kernels first: not interruptible)
        while c.get(f"/plans/{running['id']}").json()["progress"]["done"] == 0:
            assert time.monotonic() < end
            time.sleep(0.05)
        t0 = time.monotonic()
    assert time.monotonic() - t0 < 8  # the lifespan's shutdown stopped the worker
    store = app.state.store
    for p in (running, queued):
        row = store.get_plan(p["id"])
        assert row.status == "queued" and row.progress is None, row
        assert not (tmp_path / "runs" / f"{p['id']}.mcap").exists()
    with TestClient(create_app(tmp_path, workers=1), raise_server_exceptions=False) as c:
        first = _wait(c, running["id"], ("running",))
        assert first["error"] is None
        for p in (queued, running):  # the queued one is final at once, the running one soon
            assert c.delete(f"/plans/{p['id']}").status_code in (200, 202)
        for p in (running, queued):
            assert _wait(c, p["id"], ("cancelled", "done", "failed"))["status"] == "cancelled"
        attempts = c.app.state.store._query(  # type: ignore[attr-defined]
            "SELECT attempts FROM plans WHERE id=?", (running["id"],))[0][0]
        assert attempts == 0  # a polite stop is no failed attempt


def _wait(c: TestClient, plan_id: str, statuses: tuple[str, ...] = ("done", "failed",
                                                                     "cancelled"),
          timeout: float = 60) -> dict[str, Any]:
    end = time.monotonic() + timeout
    doc: dict[str, Any] = {}
    while time.monotonic() < end:
        doc = c.get(f"/plans/{plan_id}").json()
        if doc["status"] in statuses:
            return doc
        time.sleep(0.05)
    raise AssertionError(f"plan {plan_id} never reached {statuses}: {doc}")


def _without_seconds(doc: Any) -> Any:
    if isinstance(doc, dict):
        return {k: _without_seconds(v) for k, v in doc.items() if k != "seconds"}
    if isinstance(doc, list):
        return [_without_seconds(v) for v in doc]
    return doc
