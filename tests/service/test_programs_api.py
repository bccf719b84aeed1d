"""``GET /plans/{id}/program``: the text, its file name, and the problems (RFC 9457)."""

from __future__ import annotations

import json
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient

from antpath.service.artifacts.programs import FORMATS, ProgramOptions, render
from antpath.service.server.app import create_app
from tests.service.program_readers import read

RS010N = json.loads((Path(__file__).resolve().parents[2] / "service" / "examples"
                     / "rs010n.json").read_text())
EXT = {"kawasaki-as": "pg", "kuka-krl": "src", "abb-rapid": "mod", "fanuc-tp": "ls",
       "urscript": "script"}


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    app = create_app(tmp_path_factory.mktemp("data"), workers=1, max_cells=20_000)
    with TestClient(app, raise_server_exceptions=False) as c:
        yield c


@pytest.fixture(scope="module")
def plan(client: TestClient) -> dict[str, Any]:
    scene = client.post("/scenes", json=RS010N)
    assert scene.status_code in (200, 201), scene.text
    body = {"scene_id": scene.json()["id"], "seed": 11, "params": {"colonies": 4, "ants": 6},
            "waypoints": [[0.425, -0.325, 0.325], [0.925, -0.325, 0.275],
                          [0.875, 0.475, 0.375]]}
    r = client.post("/plans?wait=120", json=body)
    assert r.status_code == 201 and r.json()["status"] == "done", r.text
    return r.json()


@pytest.mark.parametrize("fmt", FORMATS)
def test_program_of_a_done_plan(client: TestClient, plan: dict[str, Any], fmt: str) -> None:
    r = client.get(f"/plans/{plan['id']}/program", params={
        "format": fmt, "orientation": "-10,175,20", "speed": 100, "blend": 4,
        "base": "0.1,0,0,0,0,30", "name": "cell 7"})
    assert r.status_code == 200, r.text
    assert r.headers["content-type"].startswith("text/plain")
    m = re.fullmatch(r'attachment; filename="([^"]+)"', r.headers["content-disposition"])
    assert m and m.group(1).endswith("." + EXT[fmt]) and r.headers["x-program-parts"] == "1"
    options = ProgramOptions(name="cell 7", orientation=(-10.0, 175.0, 20.0), speed=100.0,
                             blend=4.0, base=(0.1, 0.0, 0.0, 0.0, 0.0, 30.0))
    want = render(plan["result"], fmt, options, source=f"plan {plan['id']}")[0]
    assert r.text == want.text and m.group(1) == want.filename
    assert len(read(fmt, [r.text])) == len(plan["result"]["waypoints"])


def test_program_defaults(client: TestClient, plan: dict[str, Any]) -> None:
    r = client.get(f"/plans/{plan['id']}/program?format=urscript")
    assert r.status_code == 200, r.text
    got = read("urscript", [r.text])
    wp = np.asarray(plan["result"]["waypoints"]) * 1000.0
    assert np.max(np.linalg.norm([g.position for g in got] - wp, axis=1)) < 1e-3


def _problem(r: Any, status: int, field: str | None) -> dict[str, Any]:
    assert r.status_code == status, r.text
    assert r.headers["content-type"] == "application/problem+json"
    doc = r.json()
    assert doc["status"] == status and doc["detail"]
    if field is not None:
        assert doc["field"] == field, doc
    return doc


@pytest.mark.parametrize(("query", "field"), [
    ("format=gcode", "format"), ("", "format"),
    ("format=urscript&speed=0", "speed"), ("format=urscript&speed=99999", "speed"),
    ("format=urscript&speed=nan", "speed"), ("format=urscript&blend=-1", "blend"),
    ("format=urscript&blend=1e6", "blend"), ("format=urscript&orientation=1,2", "orientation"),
    ("format=urscript&orientation=a,b,c", "orientation"), ("format=urscript&base=1", "base"),
    ("format=urscript&home=1,2", "home"), ("format=urscript&approach=arc", "approach"),
    ("format=urscript&part=2", "part")])
def test_bad_queries_are_problems(client: TestClient, plan: dict[str, Any], query: str,
                                  field: str) -> None:
    _problem(client.get(f"/plans/{plan['id']}/program?{query}"), 422, field)


def test_unknown_and_unfinished_plans(client: TestClient, plan: dict[str, Any]) -> None:
    _problem(client.get("/plans/nope/program?format=kuka-krl"), 404, "plan_id")
    store = client.app.state.store  # type: ignore[attr-defined]
    row = store.add_plan("queued-by-test", plan["scene_id"], plan["request"])
    doc = _problem(client.get(f"/plans/{row.id}/program?format=kuka-krl"), 409, "plan_id")
    assert "queued" in doc["detail"]
