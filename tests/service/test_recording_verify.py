"""``antpath replay --verify`` and ``POST /runs/replay?verify=true`` on every kind of plan.

A re-run is identical when everything but the wall-clock timings is: the auto mode's
``stage_seconds`` (and every other timing field) differs from run to run and must not make a
faithful recording "DIFFERENT".
"""

from __future__ import annotations

import io
import json
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from antpath.geometry.grid import build_grid
from antpath.request import PlanRequest
from antpath.service.artifacts.replay import compare_results, strip_timings, verify_run
from antpath.service.cli.commands.demo import RUNS, run_demo
from antpath.service.cli.main import main
from antpath.service.execution.planning import plan_report
from antpath.service.server.app import create_app
from antpath.service.storage.scenefile import load_scene_file

EXAMPLES = Path(__file__).resolve().parents[2] / "service" / "examples"
SMALL = {"colonies": 4, "ants": 6}


@pytest.fixture(scope="module")
def paper75():
    scene = load_scene_file(EXAMPLES / "paper75.json")
    return scene, build_grid(scene)


def _record(scene, grid, request: PlanRequest) -> tuple[bytes, dict]:
    buf = io.BytesIO()
    doc = plan_report(scene, grid, request, record=buf).to_doc()
    return buf.getvalue(), doc


CASES = {
    "manual": PlanRequest(points=(1, 50, 5, 25), mode="manual", seed=3, params=SMALL),
    "auto": PlanRequest(points=(1, 50, 5, 25, 60), mode="auto", seed=3, params=SMALL),
    "closed": PlanRequest(points=(1, 50, 5, 25), mode="auto", end="free", closed=True,
                          seed=4, params=SMALL),
    "closed-manual": PlanRequest(points=(1, 50, 5), mode="manual", end="free", closed=True,
                                 seed=4, params=SMALL),
    "paper": PlanRequest(points=(1, 50, 5, 25), mode="auto", preset="paper", seed=3,
                         params=SMALL),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_rerun_is_identical_for_every_kind_of_plan(paper75, case, tmp_path, capsys):
    scene, grid = paper75
    data, doc = _record(scene, grid, CASES[case])
    report = verify_run(data)
    assert report.identical, report.differences
    assert report.differences == []
    path = tmp_path / f"{case}.mcap"
    path.write_bytes(data)
    assert main(["replay", str(path), "--verify"]) == 0
    out = capsys.readouterr().out
    assert "verify: identical" in out and "DIFFERENT" not in out


def test_the_demos_auto_recording_verifies(tmp_path, capsys):
    runs = tuple(r for r in RUNS if r.key == "rs010n-auto")
    assert len(runs) == 1
    records = run_demo(tmp_path, quick=True, plots=False, runs=runs, stdout=io.StringIO())
    assert "stage_seconds" in records[0]["result"]  # the field that used to differ
    assert main(["replay", str(tmp_path / "rs010n-auto.mcap"), "--verify", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["verify"]["identical"] is True, doc["verify"]["differences"]


def test_strip_timings_drops_every_timing_field_and_keeps_the_rest():
    doc = {"length": 2.5, "seconds": 0.3, "stage_seconds": {"order": 0.1, "smooth": 0.2},
           "legs": [{"from": 0, "history": [1.0], "elapsed": 0.01, "seconds": 1.0}],
           "robot_checks": {"samples": 12, "seconds": 0.4}, "timings": {"a": 1},
           "order": [0, 1], "taut_seconds": 0.2}
    assert strip_timings(doc) == {"length": 2.5, "legs": [{"from": 0, "history": [1.0]}],
                                  "robot_checks": {"samples": 12}, "order": [0, 1]}
    assert doc["stage_seconds"] == {"order": 0.1, "smooth": 0.2}  # the input is not touched


def test_compare_ignores_timings_but_not_results():
    a = {"length": 2.5, "seconds": 0.3, "stage_seconds": {"order": 0.1}, "order": [0, 1, 2]}
    b = {"length": 2.5, "seconds": 9.0, "stage_seconds": {"order": 7.0, "smooth": 1.0},
         "order": [0, 1, 2]}
    assert compare_results(a, b) == []
    assert compare_results(a, {**b, "order": [0, 2, 1]}) == [
        "order[1]: recorded 1, re-run 2", "order[2]: recorded 2, re-run 1"]
    assert compare_results(a, {**b, "length": 2.6}) == ["length: recorded 2.5, re-run 2.6"]


# ----------------------------------------------------------------------------- the API


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    app = create_app(tmp_path_factory.mktemp("data"), workers=1, max_cells=20_000)
    with TestClient(app, raise_server_exceptions=False) as c:
        yield c


def test_a_recorded_api_plan_verifies_over_http(client: TestClient) -> None:
    scene = client.post("/scenes", json=json.loads((EXAMPLES / "paper75.json").read_text()))
    assert scene.status_code in (200, 201), scene.text
    r = client.post("/plans?wait=60", json={"scene_id": scene.json()["id"],
                                            "points": [1, 50, 5, 25], "mode": "auto",
                                            "seed": 9, "params": SMALL})
    assert r.status_code == 201, r.text
    plan = r.json()
    assert plan["status"] == "done" and "stage_seconds" in plan["result"]
    data = client.get(f"/runs/{plan['id']}.mcap").content
    v = client.post("/runs/replay?verify=true", content=data,
                    headers={"content-type": "application/octet-stream"})
    assert v.status_code == 200, v.text
    assert v.json()["verify"]["identical"] is True, v.json()["verify"]["differences"]
    assert v.json()["verify"]["differences"] == []
