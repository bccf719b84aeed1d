"""Every JSON response of every route validates against the committed spec, strictly.

Strictly: an object schema that declares ``properties`` is held to exactly those
properties (``additionalProperties: true`` is no declaration), so a field the API sends but
the spec does not declare (the drift of issue 23: ``taut_gain``, ``smoothing``,
``stage_seconds``, ``notes``, ``optimal_order_exact``) fails here; a client generated from
``openapi/openapi.json`` would drop or reject it.
"""

from __future__ import annotations

import copy
import json
import re
import time
from collections.abc import Iterator
from typing import Any

import jsonschema
import pytest
from fastapi.testclient import TestClient
from httpx import Response
from referencing import Registry, Resource
from referencing.jsonschema import DRAFT202012

from antpath.service.server.app import create_app
from tests.helpers import EXAMPLES, KHI, ROOT

SPEC = json.loads((ROOT / "openapi" / "openapi.json").read_text())
FAST = {"colonies": 3, "ants": 4}


def _strict(node: Any) -> Any:
    """The spec with undeclared properties forbidden on every object that lists its
    properties (RFC 9457's problem alone keeps its extension members)."""
    if isinstance(node, dict):
        out = {k: _strict(v) for k, v in node.items()}
        if "properties" in out and out.get("title") != "Problem" and \
                out.get("additionalProperties") in (None, True):
            out["additionalProperties"] = False
        return out
    if isinstance(node, list):
        return [_strict(v) for v in node]
    return node


STRICT = _strict(copy.deepcopy(SPEC))
REGISTRY = Registry().with_resource("urn:spec", Resource.from_contents(
    STRICT, default_specification=DRAFT202012))
ROUTES = [(re.compile("^" + re.sub(r"\{[^}]+\}", "[^/]+", path) + "$"), path)
          for path in SPEC["paths"]]


def check(r: Response, method: str) -> Response:
    """Validate one response against its operation's schema for its status code."""
    path = r.request.url.path
    template = next((t for rx, t in ROUTES if rx.match(path)), None)
    assert template is not None, f"{path} is not in the spec"
    op = STRICT["paths"][template][method.lower()]
    declared = op["responses"].get(str(r.status_code))
    assert declared is not None, f"{method} {template}: status {r.status_code} undeclared"
    ctype = r.headers.get("content-type", "").split(";")[0]
    content = declared.get("content", {})
    if ctype not in ("application/json", "application/problem+json"):
        return r
    assert ctype in content or "application/json" in content, (template, ctype, content)
    schema = (content.get(ctype) or content["application/json"]).get("schema", {})
    ref = {"$ref": "urn:spec#/components/schemas/" + schema["$ref"].rsplit("/", 1)[1]} \
        if "$ref" in schema else schema
    validator = jsonschema.Draft202012Validator(ref, registry=REGISTRY)
    errors = sorted(validator.iter_errors(r.json()), key=lambda e: list(e.path))
    assert not errors, f"{method} {path} {r.status_code}: " + "; ".join(
        f"{'/'.join(map(str, e.path))}: {e.message[:300]}" for e in errors[:5])
    return r


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    app = create_app(tmp_path_factory.mktemp("data"), workers=1, max_cells=20_000)
    with TestClient(app, raise_server_exceptions=False) as c:
        yield c


def _plan(client: TestClient, body: dict[str, Any]) -> dict[str, Any]:
    r = check(client.post("/plans?wait=60", json=body), "POST")
    assert r.status_code in (201, 202), r.text
    doc = r.json()
    end = time.monotonic() + 60
    while doc["status"] not in ("done", "failed", "cancelled") and time.monotonic() < end:
        time.sleep(0.05)
        doc = check(client.get(f"/plans/{doc['id']}"), "GET").json()
    assert doc["status"] == "done", doc
    return doc


def test_every_route_answers_as_the_spec_says(client: TestClient) -> None:
    check(client.get("/healthz"), "GET")
    check(client.get("/version"), "GET")
    mesh = check(client.post("/meshes", files={"file": ("j0.stl", (KHI / "RS007N_J0.stl")
                                                         .read_bytes())}), "POST").json()
    check(client.get("/meshes"), "GET")
    check(client.get(f"/meshes/{mesh['id']}"), "GET")
    check(client.get("/meshes/nope"), "GET")                       # 404 problem
    rs010n = json.loads((EXAMPLES / "rs010n.json").read_text())
    rs010n["obstacles"] = [ob for ob in rs010n["obstacles"] if "mesh" not in ob]
    scene = check(client.post("/scenes", json=rs010n), "POST").json()
    check(client.get("/scenes"), "GET")
    check(client.get(f"/scenes/{scene['id']}"), "GET")
    check(client.post("/scenes", json={"workspace": {}}), "POST")  # 422 problem
    targets = [[0.425, -0.325, 0.325], [0.925, -0.325, 0.275], [0.875, 0.475, 0.375]]
    manual = _plan(client, {"scene_id": scene["id"], "waypoints": targets, "seed": 1,
                            "params": FAST})
    auto = _plan(client, {"scene_id": scene["id"], "waypoints": targets, "mode": "auto",
                          "closed": True, "seed": 2})
    assert "stage_seconds" in auto["result"] and "taut_gain" in auto["result"]["legs"][0]
    paper = json.loads((EXAMPLES / "paper75.json").read_text())
    pscene = check(client.post("/scenes", json=paper), "POST").json()
    _plan(client, {"scene_id": pscene["id"], "points": [1, 50, 5, 25], "mode": "auto",
                   "preset": "paper", "seed": 3, "params": FAST})
    check(client.get("/plans"), "GET")
    check(client.get(f"/plans/{manual['id']}"), "GET")
    check(client.delete(f"/plans/{manual['id']}"), "DELETE")
    check(client.post("/plans", json={"scene_id": scene["id"], "points": [1]}), "POST")
    runs = check(client.get("/runs"), "GET").json()
    assert runs["items"]
    data = client.get(runs["items"][0]["recording"]).content
    check(client.post("/runs/replay", content=data,
                      headers={"content-type": "application/octet-stream"}), "POST")
    check(client.post("/runs/replay?verify=true", content=data,
                      headers={"content-type": "application/octet-stream"}), "POST")
    check(client.delete(f"/meshes/{mesh['id']}"), "DELETE")


def test_every_robot_route_answers_as_the_spec_says(client: TestClient) -> None:
    from tests.service.test_api_robots import rs007n_files, zipped

    check(client.get("/robots"), "GET")
    check(client.get("/robots/khi-rs013n"), "GET")
    check(client.get("/robots/nope"), "GET")                       # 404 problem
    up = check(client.post("/robots", files={"file": ("arm.zip", zipped(rs007n_files()))}),
               "POST")
    assert up.status_code == 201, up.text
    again = check(client.post("/robots", files={"file": ("arm.zip", zipped(rs007n_files()))}),
                  "POST")
    assert again.status_code == 200
    check(client.post("/robots", files={"file": ("arm.zip", b"no zip")}), "POST")  # 422
    rid = up.json()["id"]
    check(client.get(f"/robots/{rid}"), "GET")
    link = check(client.get(f"/robots/{rid}/links/1"), "GET")
    assert link.headers["content-type"] == "model/stl"
    check(client.get(f"/robots/{rid}/links/nope"), "GET")          # 404 problem
    fk = check(client.post(f"/robots/{rid}/fk", json={"joints": [[0.0] * 6]}), "POST")
    assert fk.status_code == 200
    check(client.post(f"/robots/{rid}/fk", json={"joints": []}), "POST")  # 422
    from tests.service.test_api_robots import ROBOT_SCENE

    scene = check(client.post("/scenes", json=ROBOT_SCENE), "POST").json()
    check(client.get(f"/scenes/{scene['id']}/robot-points"), "GET")
    plain = {k: v for k, v in ROBOT_SCENE.items() if k != "robot"}
    other = check(client.post("/scenes", json=plain), "POST").json()
    check(client.get(f"/scenes/{other['id']}/robot-points"), "GET")   # 409 problem
    # a robot plan: the arm's result fields as the spec declares them
    done = _plan(client, {"scene_id": scene["id"], "seed": 4,
                          "waypoints": [[0.5, 0.3, 0.5], [0.1, -0.5, 0.5]]})
    assert done["result"]["joints"] and done["result"]["robot"]["joint_names"]


def test_the_strict_check_catches_an_undeclared_field() -> None:
    """The check itself can fail: a result with one field more is refused."""
    schema = {"$ref": "urn:spec#/components/schemas/PlanDoc"}
    validator = jsonschema.Draft202012Validator(schema, registry=REGISTRY)
    props = STRICT["components"]["schemas"]["PlanDoc"]["properties"]
    assert "taut_gain" in STRICT["components"]["schemas"]["LegDoc"]["properties"]
    assert not props.get("surprise")
    doc = {"surprise": 1}
    assert any("surprise" in e.message for e in validator.iter_errors(doc))
