"""Beyond one machine: sweeps, batches and the API's plans on a Dask ``LocalCluster``
(2 worker processes, loopback only), against the local executor; a worker SIGKILLed during a
batch and during an API plan; cancel on the cluster; an unreachable scheduler."""

from __future__ import annotations

import json
import os
import signal
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from antpath.geometry.grid import build_grid
from antpath.geometry.scene import parse_scene
from antpath.request import PlanRequest
from antpath.service.artifacts.replay import verify_run
from antpath.service.cli.main import main
from antpath.service.execution.batch import RESULTS, run_batch
from antpath.service.execution.executor import DaskExecutor, start_local_cluster
from antpath.service.server.app import create_app
from tests.helpers import plan_doc

TINY = {"workspace": {"min": [0, 0, 0], "max": [4, 4, 2]}, "cells": [4, 4, 2],
        "connectivity": "paper", "obstacles": [{"points": [6, 7]}]}
CUBE = {"workspace": {"min": [0, 0, 0], "max": [10, 10, 10]}, "cells": [10, 10, 10],
        "tool": {"sphere": 0.3}, "obstacles": [{"box": {"min": [3, 3, 0], "max": [7, 7, 6]}}]}
SLOW = {"colonies": 100_000, "ants": 100}


@pytest.fixture(scope="module")
def cluster() -> Iterator[Any]:
    c = start_local_cluster(2)
    try:
        yield c
    finally:
        c.close()


def _address(cluster: Any) -> str:
    assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")  # loopback only
    return str(cluster.scheduler_address)


def _without_seconds(doc: Any) -> Any:
    if isinstance(doc, dict):
        # (timings differ; the API's result schema spells out absent fields as null)
        return {k: _without_seconds(v) for k, v in doc.items() if k != "seconds" and v is not None}
    if isinstance(doc, list):
        return [_without_seconds(v) for v in doc]
    return doc


def _wait(c: Any, plan_id: str, statuses: tuple[str, ...], timeout: float = 60,
          ) -> dict[str, Any]:
    end = time.monotonic() + timeout
    doc: dict[str, Any] = {}
    while time.monotonic() < end:
        doc = c.get(f"/plans/{plan_id}").json()
        if doc["status"] in statuses:
            return doc
        time.sleep(0.05)
    raise AssertionError(f"plan {plan_id} never reached {statuses}: {doc}")


def _jobs(tmp: Path, n: int, colonies: int = 5) -> Path:
    (tmp / "tiny.json").write_text(json.dumps(TINY))
    lines = [json.dumps({"scene": "tiny.json", "points": [1, 32 - (i % 6)], "preset": "paper",
                         "seed": i, "params": {"colonies": colonies, "ants": 5}})
             for i in range(n)]
    path = tmp / "jobs.jsonl"
    path.write_text("\n".join(lines) + "\n")
    return path


def _results(out: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in (out / RESULTS).read_text().splitlines()]


# ----------------------------------------------------------------------------- same results


def test_the_cluster_retries_nothing_itself(cluster: Any) -> None:
    assert cluster.scheduler.allowed_failures == 0  # our bounded retries count the deaths
    assert len(cluster.scheduler_info["workers"]) == 2


def test_sweep_on_the_cluster_equals_local(cluster: Any, tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    scene = tmp_path / "tiny.json"
    scene.write_text(json.dumps(TINY))
    outs = {}
    for name, extra in (("local", ["--workers", "1"]),
                        ("dask", ["--scheduler", _address(cluster)])):
        code = main(["sweep", str(scene), "--points", "1,32", "--preset", "paper",
                     "--colonies", "6", "--ants", "5", "--vary", "w1=0.5,2",
                     "--vary", "w1=w2=w3=0.5,5", "--seeds", "2", "--out",
                     str(tmp_path / name), "--quiet", "--json", *extra])
        assert code == 0
        outs[name] = json.loads(capsys.readouterr().out)
    assert (tmp_path / "local" / "runs.csv").read_bytes() == \
        (tmp_path / "dask" / "runs.csv").read_bytes()
    local, dask = outs["local"]["runs"], outs["dask"]["runs"]
    assert _without_seconds(local) == _without_seconds(dask)
    # one entry per run, in task order: variations, values, seeds
    assert [(r["experiment"], r.get("w1"), r["seed"]) for r in local] == [
        (e, v, s) for e, vals in (("w1", (0.5, 2.0)), ("w1=w2=w3", (0.5, 5.0)))
        for v in vals for s in (0, 1)]
    r = local[0]
    assert set(r) >= {"seed", "length", "grid_length", "gap", "seconds"}
    assert r["grid_length"] > 0 and r["length"] <= r["grid_length"] + 1e-9
    assert {k: v for k, v in local[-1].items() if k in ("w1", "w2", "w3")} == \
        {"w1": 5.0, "w2": 5.0, "w3": 5.0}


def test_batch_on_the_cluster_equals_the_local_pool_and_resumes(cluster: Any,
                                                               tmp_path: Path) -> None:
    jobs = _jobs(tmp_path, 10)
    local = run_batch(jobs, tmp_path / "local", workers=2)
    assert (local.done, local.failed, local.skipped) == (10, 0, 0)
    executor = DaskExecutor(_address(cluster))
    try:
        dask = run_batch(jobs, tmp_path / "dask", executor=executor)
        assert (dask.done, dask.failed) == (10, 0)
        a, b = _results(tmp_path / "local"), _results(tmp_path / "dask")
        assert [r["line"] for r in a] == list(range(1, 11))  # input order
        assert _without_seconds(a) == _without_seconds(b)
        # resumable: a cut file (a killed run) keeps its whole lines, the rest runs again
        text = (tmp_path / "dask" / RESULTS).read_text()
        cut = "".join(text.splitlines(keepends=True)[:4]) + text.splitlines()[4][:30]
        (tmp_path / "dask" / RESULTS).write_text(cut)
        again = run_batch(jobs, tmp_path / "dask", executor=executor)
        assert (again.skipped, again.done) == (4, 6)
        assert _without_seconds(_results(tmp_path / "dask")) == _without_seconds(a)
        assert run_batch(jobs, tmp_path / "dask", executor=executor).skipped == 10
    finally:
        executor.close()


def test_batch_errors_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    jobs = _jobs(tmp_path, 3)
    jobs.write_text(jobs.read_text() + '{"scene": "tiny.json", "points": [1, 99]}\n')
    assert main(["batch", str(jobs), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert "line 4" in err and "99" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "o" / RESULTS).exists()  # nothing ran
    jobs.write_text('{"scene": "tiny.json", "points": [1, 2], "colour": "red"}\n')
    assert main(["batch", str(jobs), "--quiet"]) == 2
    assert "line 1.colour" in capsys.readouterr().err


def test_unreachable_scheduler_is_one_line(tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    jobs = _jobs(tmp_path, 1)
    t0 = time.monotonic()
    code = main(["batch", str(jobs), "--scheduler", "tcp://127.0.0.1:9", "--quiet",
                 "--out", str(tmp_path / "o")])
    assert code == 2 and time.monotonic() - t0 < 30
    captured = capsys.readouterr()
    err = captured.err.strip()
    assert len(err.splitlines()) == 1 and "--scheduler" in err and "tcp://127.0.0.1:9" in err
    assert captured.out == ""
    for bad in ("udp://x", "local:0", "local:two"):
        assert main(["batch", str(jobs), "--scheduler", bad, "--quiet"]) == 2
        assert "--scheduler" in capsys.readouterr().err


# ----------------------------------------------------------------------------- faults


def test_worker_killed_during_a_batch(cluster: Any, tmp_path: Path) -> None:
    jobs = _jobs(tmp_path, 8, colonies=4000)   # ~0.5-1 s each
    executor = DaskExecutor(_address(cluster))
    try:
        pids = executor.worker_pids()
        assert len(pids) == 2
        out: dict[str, Any] = {}
        seen = []

        def batch() -> None:
            out["report"] = run_batch(jobs, tmp_path / "killed", executor=executor,
                                      on_done=seen.append)

        t = threading.Thread(target=batch)
        t.start()
        end = time.monotonic() + 60
        while not seen and time.monotonic() < end:
            time.sleep(0.02)
        time.sleep(0.2)          # both workers busy with their next job
        os.kill(pids[0], signal.SIGKILL)
        t.join(180)
        assert not t.is_alive()
        report = out["report"]
        assert (report.done, report.failed) == (8, 0), _results(tmp_path / "killed")
        # the same results as an undisturbed run (in this process, the same worker code)
        ref = run_batch(jobs, tmp_path / "ref", workers=1)
        assert ref.done == 8
        assert _without_seconds(_results(tmp_path / "killed")) == \
            _without_seconds(_results(tmp_path / "ref"))
    finally:
        executor.close()
    end = time.monotonic() + 60    # the nanny brings the worker back for the next tests
    while len(cluster.scheduler_info["workers"]) < 2 and time.monotonic() < end:
        time.sleep(0.2)


# ----------------------------------------------------------------------------- the API


def test_api_on_the_cluster(cluster: Any, tmp_path: Path) -> None:
    scene = parse_scene(CUBE)
    grid = build_grid(scene)
    app = create_app(tmp_path, scheduler=_address(cluster))
    with TestClient(app, raise_server_exceptions=False) as c:
        assert c.get("/healthz").json()["workers"] == 2
        sid = c.post("/scenes", json=CUBE).json()["id"]
        assert c.get(f"/scenes/{sid}/grid.npz").status_code == 200  # stored on the API host
        body = {"scene_id": sid, "points": [1, 1000], "seed": 4,
                "params": {"colonies": 5, "ants": 5}}
        plan = c.post("/plans?wait=120", json=body).json()
        assert plan["status"] == "done", plan
        req = PlanRequest(points=(1, 1000), seed=4, params={"colonies": 5, "ants": 5})
        assert _without_seconds(plan["result"]) == _without_seconds(plan_doc(scene, grid, req))
        rec = c.get(f"/runs/{plan['id']}.mcap")
        assert rec.status_code == 200 and verify_run(rec.content).identical
        # progress, then a cancel of a running plan and of a queued one
        slow = [c.post("/plans", json={**body, "params": SLOW}).json()["id"] for _ in range(3)]
        end = time.monotonic() + 60
        while True:
            docs = [c.get(f"/plans/{p}").json() for p in slow]
            running = [d for d in docs if d["status"] == "running" and d["progress"]["done"]]
            if len(running) == 2:
                break
            assert time.monotonic() < end, docs
            time.sleep(0.05)
        queued = next(d["id"] for d in docs if d["status"] == "queued")
        r = c.delete(f"/plans/{queued}")
        assert r.status_code == 200 and r.json()["status"] == "cancelled"
        t0 = time.monotonic()
        for d in running:
            assert c.delete(f"/plans/{d['id']}").status_code in (200, 202)
        for d in running:
            doc = _wait(c, d["id"], ("cancelled", "done", "failed"), timeout=30)
            assert doc["status"] == "cancelled", doc
            assert c.get(f"/runs/{d['id']}.mcap").status_code == 200  # returned by the worker
        assert time.monotonic() - t0 < 10


def test_api_plan_survives_a_killed_worker(cluster: Any, tmp_path: Path) -> None:
    scene = parse_scene(CUBE)
    grid = build_grid(scene)
    params = {"colonies": 6000, "ants": 20}
    with TestClient(create_app(tmp_path, scheduler=_address(cluster)),
                    raise_server_exceptions=False) as c:
        sid = c.post("/scenes", json=CUBE).json()["id"]
        pid = c.post("/plans", json={"scene_id": sid, "points": [1, 1000], "seed": 8,
                                     "params": params}).json()["id"]
        doc = _wait(c, pid, ("running",))
        jobs = c.app.state.jobs  # type: ignore[attr-defined]
        # the worker running it: the one whose pid reports the plan's task
        running = jobs.executor.client.processing()
        busy = [addr for addr, keys in running.items() if keys]
        assert len(busy) == 1, running
        pid_of = jobs.executor.client.run(os.getpid, workers=busy)
        os.kill(next(iter(pid_of.values())), signal.SIGKILL)
        doc = _wait(c, pid, ("done", "failed", "cancelled"), timeout=120)
        assert doc["status"] == "done", doc
        req = PlanRequest(points=(1, 1000), seed=8, params=params)
        assert _without_seconds(doc["result"]) == _without_seconds(plan_doc(scene, grid, req))
        row = jobs.store._query("SELECT attempts FROM plans WHERE id=?", (pid,))
        assert row[0][0] == 1  # one attempt lost with its worker, then done elsewhere
    end = time.monotonic() + 60
    while len(cluster.scheduler_info["workers"]) < 2 and time.monotonic() < end:
        time.sleep(0.2)


def test_api_on_the_cluster_resumes_plans_after_a_restart(cluster: Any,
                                                          tmp_path: Path) -> None:
    """Durable on Dask too: plans a killed server left live run when it starts again."""
    with TestClient(create_app(tmp_path, scheduler=_address(cluster))) as c:
        sid = c.post("/scenes", json=CUBE).json()["id"]
        done = c.post("/plans?wait=60", json={"scene_id": sid, "points": [1, 1000],
                                              "seed": 2, "params": {"colonies": 4,
                                                                    "ants": 4}}).json()
        store = c.app.state.store  # type: ignore[attr-defined]
        store.add_plan("c" * 32, sid, done["request"])       # accepted, never run
        store.add_plan("d" * 32, sid, done["request"])
        assert store.start_plan("d" * 32)                     # running when the server died
    with TestClient(create_app(tmp_path, scheduler=_address(cluster))) as c:
        for pid in ("c" * 32, "d" * 32):
            doc = _wait(c, pid, ("done", "failed", "cancelled"))
            assert doc["status"] == "done", doc
            assert _without_seconds(doc["result"]) == _without_seconds(done["result"])
