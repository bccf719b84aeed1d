"""Faults: SIGKILL of a real server mid-plan and mid-upload (its accepted plans finish after
the restart: durable jobs, issue 18; before, they were failed "server restarted"), a pool
worker that dies during a plan (retried, bounded), and a short load run (zero 5xx)."""

from __future__ import annotations

import hashlib
import os
import signal
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
from fastapi.testclient import TestClient

from antpath.service.artifacts.replay import read_run
from antpath.service.execution.executor import RETRIES
from antpath.service.server.app import create_app
from antpath.service.storage.store import TMP_PREFIX
from bench.bench_load import Server, format_report, run_load, tree_pids
from tests.helpers import KHI
from tests.service import corpus

CUBE = {"workspace": {"min": [0, 0, 0], "max": [10, 10, 10]}, "cells": [10, 10, 10],
        "tool": {"sphere": 0.3}, "obstacles": [{"box": {"min": [3, 3, 0], "max": [7, 7, 6]}}]}
QUICK = {"colonies": 3, "ants": 5}
SLOW = {"colonies": 100_000, "ants": 100}      # tens of seconds on this machine
MEDIUM = {"colonies": 8000, "ants": 20}        # a few seconds


def in_process(seed: int, params: dict[str, int]) -> dict[str, Any]:
    """The result a plan on CUBE, points 1 -> 1000, would have (without its timings)."""
    from antpath.geometry.grid import build_grid
    from antpath.geometry.scene import parse_scene
    from antpath.request import PlanRequest
    from tests.helpers import plan_doc

    scene = parse_scene(CUBE)
    doc = plan_doc(scene, build_grid(scene), PlanRequest(points=(1, 1000), seed=seed,
                                                         params=params))
    return without_seconds(doc)


def without_seconds(doc: Any) -> Any:
    if isinstance(doc, dict):
        # (timings differ; the API's result schema spells out absent fields as null)
        return {k: without_seconds(v) for k, v in doc.items() if k != "seconds" and v is not None}
    if isinstance(doc, list):
        return [without_seconds(v) for v in doc]
    return doc


def wait_status(http: Any, plan_id: str, statuses: tuple[str, ...], timeout: float = 60
                ) -> dict[str, Any]:
    end = time.monotonic() + timeout
    doc: dict[str, Any] = {}
    while time.monotonic() < end:
        doc = http.get(f"/plans/{plan_id}").json()
        if doc["status"] in statuses:
            return doc
        time.sleep(0.05)
    raise AssertionError(f"plan {plan_id} never reached {statuses}: {doc.get('status')}")


def pool_workers(pid: int) -> list[int]:
    """The pool's worker processes under ``pid`` (not the resource tracker)."""
    out = []
    for p in tree_pids(pid):
        if p == pid:
            continue
        try:
            cmd = Path(f"/proc/{p}/cmdline").read_bytes()
        except OSError:
            continue
        if b"spawn_main" in cmd and b"resource_tracker" not in cmd:
            out.append(p)
    return out


def alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat[stat.rindex(")") + 2] != "Z"


def listed_files_are_whole(http: httpx.Client, data: Path) -> None:
    """Every listed mesh and run is complete; no temporary file is left in the directory."""
    assert [p for p in data.rglob(f"{TMP_PREFIX}*")] == []
    for m in http.get("/meshes?limit=1000").json()["items"]:
        f = http.get(f"/meshes/{m['id']}/file")
        assert f.status_code == 200 and hashlib.sha256(f.content).hexdigest() == m["id"]
    for p in http.get("/plans?limit=1000").json()["items"]:
        r = http.get(f"/runs/{p['id']}.mcap")
        if p["status"] == "done":
            assert r.status_code == 200
            run = read_run(r.content)
            assert run.result is not None and run.result["waypoints"] == \
                p["result"]["waypoints"]
        assert p["status"] in ("done", "failed", "cancelled"), p


# ----------------------------------------------------------------------------- SIGKILL


def _slow_upload(url: str, started: threading.Event, result: dict[str, Any]) -> None:
    body = corpus.good_stl()

    def gen() -> Iterator[bytes]:
        yield body[:84]
        started.set()
        for _ in range(10_000):              # never finishes before the kill
            time.sleep(0.01)
            yield b"\0" * 50
    try:
        r = httpx.post(f"{url}/meshes?filename=slow.stl", content=gen(),
                       headers={"content-type": "application/octet-stream"}, timeout=60)
        result["status"] = r.status_code
    except httpx.HTTPError as exc:
        result["error"] = repr(exc)


@pytest.mark.parametrize("whole_group", [False], ids=["main-only"])
def test_sigkill_mid_plan_and_upload_then_restart(tmp_path: Path, whole_group: bool) -> None:
    data = tmp_path / "data"
    log = tmp_path / "server.log"
    server = Server(data, workers=2, log=log).wait_ready()
    try:
        http = httpx.Client(base_url=server.url, timeout=60)
        mesh = http.post("/meshes", files={"file": ("cube.stl", corpus.good_stl())}).json()
        sid = http.post("/scenes", json=CUBE).json()["id"]
        done = []
        for seed in (1, 2):
            p = http.post("/plans?wait=60", json={"scene_id": sid, "points": [1, 1000],
                                                  "seed": seed, "params": QUICK}).json()
            assert p["status"] == "done", p
            done.append(p)
        running = [http.post("/plans", json={"scene_id": sid, "points": [1, 1000], "seed": s,
                                             "params": MEDIUM}).json()["id"] for s in (3, 4)]
        queued = http.post("/plans", json={"scene_id": sid, "points": [1, 1000], "seed": 5,
                                           "params": MEDIUM}).json()["id"]
        for pid in running:
            wait_status(http, pid, ("running",))
        started, upload = threading.Event(), {}
        t = threading.Thread(target=_slow_upload, args=(server.url, started, upload))
        t.start()
        assert started.wait(10)
        time.sleep(0.3)
        workers = pool_workers(server.proc.pid)
        assert len(workers) == 2, workers
        http.close()
        if whole_group:
            server.kill()
        else:
            os.kill(server.proc.pid, signal.SIGKILL)
            server.proc.wait(10)
        t.join(30)
        assert "status" not in upload or upload["status"] >= 400, upload
        if not whole_group:
            # orphaned workers must not go on burning CPU (and writing) for a dead server
            end = time.monotonic() + 15
            while time.monotonic() < end and any(alive(w) for w in workers):
                time.sleep(0.2)
            left = [w for w in workers if alive(w)]
            for w in left:
                os.kill(w, signal.SIGKILL)
            assert left == [], "pool workers outlived the killed server"
    finally:
        server.kill()

    with Server(data, workers=2, port=server.port, log=log) as again:
        http = httpx.Client(base_url=again.url, timeout=60)
        for p in done:
            assert http.get(f"/plans/{p['id']}").json() == p
        # accepted before the kill: queued again, and the result they would have had
        for pid, seed in zip([*running, queued], (3, 4, 5), strict=True):
            doc = wait_status(http, pid, ("done", "failed", "cancelled"), timeout=180)
            assert doc["status"] == "done", doc
            assert without_seconds(doc["result"]) == in_process(seed, MEDIUM)
            assert http.get(f"/runs/{pid}.mcap").status_code == 200
        assert [m["id"] for m in http.get("/meshes").json()["items"]] == [mesh["id"]]
        listed_files_are_whole(http, data)
        # and it still plans
        p = http.post("/plans?wait=60", json={"scene_id": sid, "points": [1, 1000],
                                              "seed": 9, "params": QUICK}).json()
        assert p["status"] == "done", p
        http.close()


# ----------------------------------------------------------------------------- worker death


def _kill_when_running(c: Any, plan_id: str, killed: set[int]) -> None:
    """SIGKILL the pool's workers once the plan runs on a worker not killed before."""
    jobs = c.app.state.jobs
    end = time.monotonic() + 60
    while True:
        fresh = set(jobs.executor.worker_pids()) - killed  # first: a new worker exists
        doc = c.get(f"/plans/{plan_id}").json()             # only once the plan is requeued
        assert doc["status"] in ("queued", "running"), doc
        if doc["status"] == "running" and fresh:
            break
        assert time.monotonic() < end, doc
        time.sleep(0.05)
    for pid in fresh:
        os.kill(pid, signal.SIGKILL)
    killed |= fresh


def test_worker_killed_during_a_plan_is_retried(tmp_path: Path) -> None:
    """Until issue 18 the plan failed at once (worker-died); now it runs again."""
    with TestClient(create_app(tmp_path, workers=1), raise_server_exceptions=False) as c:
        sid = c.post("/scenes", json=CUBE).json()["id"]
        pid = c.post("/plans", json={"scene_id": sid, "points": [1, 1000], "seed": 6,
                                     "params": MEDIUM}).json()["id"]
        _kill_when_running(c, pid, set())
        doc = wait_status(c, pid, ("failed", "done", "cancelled"), timeout=120)
        assert doc["status"] == "done", doc
        assert without_seconds(doc["result"]) == in_process(6, MEDIUM)


def test_a_plan_that_keeps_killing_its_worker_stops(tmp_path: Path) -> None:
    with TestClient(create_app(tmp_path, workers=1), raise_server_exceptions=False) as c:
        sid = c.post("/scenes", json=CUBE).json()["id"]
        pid = c.post("/plans", json={"scene_id": sid, "points": [1, 1000], "seed": 1,
                                     "params": SLOW}).json()["id"]
        killed: set[int] = set()
        for _ in range(RETRIES + 1):
            _kill_when_running(c, pid, killed)
        doc = wait_status(c, pid, ("failed", "done", "cancelled"), timeout=30)
        assert doc["status"] == "failed", doc
        err = doc["error"]
        assert err["status"] == 500 and err["type"] == "/problems/worker-died", err
        assert "died" in err["detail"] and f"tried {RETRIES + 1} time" in err["detail"]
        # the service goes on: a new pool, the next plan succeeds
        assert c.get("/healthz").json()["status"] == "ok"
        ok = c.post("/plans?wait=60", json={"scene_id": sid, "points": [1, 1000], "seed": 2,
                                            "params": QUICK}).json()
        assert ok["status"] == "done", ok
        assert c.post("/scenes", json=dict(CUBE, cells=[5, 5, 5])).status_code == 201


# ----------------------------------------------------------------------------- short load


def test_short_load_has_no_server_errors(tmp_path: Path) -> None:
    with Server(tmp_path / "data", workers=2) as server:
        report = run_load(server.url, server, clients=8, seconds=10)
    print(format_report(report, 300))
    assert report.errors == [], report.errors
    assert report.requests >= 10 and report.counts.get("plan", 0) >= 3, report.counts
    assert report.provoked_4xx > 0
    assert report.rss_growth_mib < 300


def test_worker_killed_during_a_scene_build(tmp_path: Path) -> None:
    """The build's request gets a clear 503 problem (not a bare 500); the next build works."""
    cart = KHI / "WD002N_F502_Cart.stl"
    with TestClient(create_app(tmp_path, workers=1), raise_server_exceptions=False) as c:
        mid = c.post("/meshes", files={"file": ("cart.stl", cart.read_bytes())}).json()["id"]
        lo, hi = c.get(f"/meshes/{mid}").json()["bounds"]
        doc = {"workspace": {"min": lo, "max": hi}, "cells": [120, 120, 60],
               "obstacles": [{"mesh_id": mid}]}
        out: dict[str, Any] = {}
        t = threading.Thread(target=lambda: out.setdefault("r", c.post("/scenes", json=doc)))
        t.start()
        jobs = c.app.state.jobs  # type: ignore[attr-defined]
        end = time.monotonic() + 30
        while time.monotonic() < end and not jobs.executor.worker_pids():
            time.sleep(0.05)
        time.sleep(1.0)
        for pid in jobs.executor.worker_pids():
            os.kill(pid, signal.SIGKILL)
        t.join(60)
        r = out["r"]
        assert r.status_code == 503, r.text
        assert r.headers["content-type"].startswith("application/problem+json")
        assert "worker" in r.json()["detail"] and "died" in r.json()["detail"]
        assert c.get("/scenes").json()["total"] == 0
        assert c.post("/scenes", json=dict(CUBE, cells=[4, 4, 4])).status_code == 201
