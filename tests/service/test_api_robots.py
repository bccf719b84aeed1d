"""The robot routes: built-in arms, uploads (a zip of a URDF and its meshes), refusals as
422 problem JSON, link meshes, forward kinematics checked against yourdfpy."""

from __future__ import annotations

import io
import zipfile
from collections.abc import Iterator
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import trimesh
from fastapi.testclient import TestClient

from antpath.service.server.app import create_app
from antpath.service.storage.robotzip import content_digest

ROBOTS = Path(str(resources.files("antpath.service.robots")))
RS007N = ROBOTS / "khi-rs007n"


def rs007n_files(prefix: str = "arm/") -> dict[str, bytes]:
    """The built-in RS007N's files, as a user would zip them."""
    return {prefix + str(p.relative_to(RS007N)).replace("\\", "/"): p.read_bytes()
            for p in sorted(RS007N.rglob("*")) if p.is_file()}


def zipped(files: dict[str, bytes], *, compression: int = zipfile.ZIP_DEFLATED) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression) as z:
        for name, data in files.items():
            z.writestr(name, data)
    return buf.getvalue()


def upload(client: TestClient, data: bytes, name: str = "arm.zip") -> Any:
    return client.post("/robots", files={"file": (name, data, "application/zip")})


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    app = create_app(tmp_path_factory.mktemp("data"), workers=1, max_cells=20_000)
    with TestClient(app, raise_server_exceptions=False) as c:
        yield c


@pytest.fixture(scope="module")
def uploaded(client: TestClient) -> dict[str, Any]:
    r = upload(client, zipped(rs007n_files()))
    assert r.status_code == 201, r.text
    return r.json()


def test_builtin_robots_are_listed_with_their_joints(client: TestClient) -> None:
    doc = client.get("/robots").json()
    ids = [r["id"] for r in doc["items"]]
    assert ids[:2] == ["khi-rs013n", "khi-rs007n"]
    rs013 = doc["items"][0]
    assert rs013["kind"] == "builtin" and rs013["reach"] == 1.46 and rs013["analytic"]
    assert rs013["joint_names"] == [f"joint{i}" for i in range(1, 7)]
    assert len(rs013["links"]) == 7 and all(ln["triangles"] > 0 for ln in rs013["links"])
    j1 = rs013["joints"][0]
    assert j1["lower"] < 0 < j1["upper"] and j1["velocity"] > 0 and j1["acceleration"] > 0


def test_upload_stores_once_by_content(client: TestClient, uploaded: dict[str, Any]) -> None:
    files = rs007n_files()
    assert uploaded["id"] == content_digest(files) and uploaded["kind"] == "uploaded"
    assert uploaded["urdf"] == "arm/rs007n.urdf" and uploaded["files"] == len(files)
    # the same files, zipped otherwise (stored, no compression): the same robot, 200
    again = upload(client, zipped(files, compression=zipfile.ZIP_STORED), "other.zip")
    assert again.status_code == 200 and again.json()["id"] == uploaded["id"]
    assert again.headers["location"] == f"/robots/{uploaded['id']}"
    listed = [r["id"] for r in client.get("/robots").json()["items"]]
    assert listed.count(uploaded["id"]) == 1
    got = client.get(f"/robots/{uploaded['id']}").json()
    builtin = client.get("/robots/khi-rs007n").json()
    assert got["joints"] == builtin["joints"]
    assert [ln["triangles"] for ln in got["links"]] == [ln["triangles"] for ln in
                                                        builtin["links"]]


def test_raw_zip_body_is_accepted(client: TestClient, uploaded: dict[str, Any]) -> None:
    r = client.post("/robots?filename=arm.zip", content=zipped(rs007n_files()),
                    headers={"content-type": "application/octet-stream"})
    assert r.status_code == 200 and r.json()["id"] == uploaded["id"]


def _urdf(files: dict[str, bytes]) -> str:
    return files["arm/rs007n.urdf"].decode()


def _with_urdf(text: str) -> dict[str, bytes]:
    files = rs007n_files()
    files["arm/rs007n.urdf"] = text.encode()
    return files


def _bad_archives() -> list[tuple[str, bytes, str]]:
    files = rs007n_files()
    urdf = _urdf(files)
    no_mesh = dict(files)
    del no_mesh["arm/meshes/RS007N_J3.stl"]
    two = dict(files)
    two["arm/copy.urdf"] = files["arm/rs007n.urdf"]
    xacro = {k: v for k, v in files.items() if not k.endswith(".urdf")}
    xacro["arm/rs007n.urdf.xacro"] = b"<robot/>"
    prismatic = urdf.replace('<joint name="joint3" type="revolute">',
                             '<joint name="joint3" type="prismatic">', 1)
    assert prismatic != urdf
    # joint6 made fixed: five revolute joints
    five = urdf.replace('<joint name="joint6" type="revolute">',
                        '<joint name="joint6" type="fixed">', 1)
    assert five != urdf
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for name, data in files.items():
            z.writestr(name, data)
        z.writestr("../evil.txt", b"x")
    return [
        ("not-a-zip", b"solid nothing\nendsolid\n", "not a zip archive"),
        ("empty", b"", "empty"),
        ("missing-mesh", zipped(no_mesh), "RS007N_J3.stl' is missing"),
        ("two-urdfs", zipped(two), "exactly one"),
        ("xacro-only", zipped(xacro), "expand it to URDF"),
        ("prismatic", zipped(_with_urdf(prismatic)), "joint 'joint3' is prismatic"),
        ("five-joints", zipped(_with_urdf(five)), "5 revolute joints"),
        ("not-urdf", zipped(_with_urdf("<html>no robot</html>")), "rs007n.urdf"),
        ("traversal", buf.getvalue(), "outside the archive"),
    ]


@pytest.mark.parametrize(("name", "data", "message"), _bad_archives(),
                         ids=[c[0] for c in _bad_archives()])
def test_refusals_are_422_naming_the_problem_and_store_nothing(
        client: TestClient, uploaded: dict[str, Any], name: str, data: bytes,
        message: str) -> None:
    before = client.get("/robots").json()
    r = upload(client, data, f"{name}.zip")
    assert r.status_code == 422, r.text
    assert r.headers["content-type"].startswith("application/problem+json")
    doc = r.json()
    assert doc["status"] == 422 and doc["field"] == "file"
    assert message in doc["detail"], doc["detail"]
    assert client.get("/robots").json() == before  # nothing stored, nothing lost


def test_unknown_robot_is_404(client: TestClient) -> None:
    r = client.get("/robots/" + "0" * 64)
    assert r.status_code == 404 and r.json()["field"] == "robot_id"
    assert client.get("/robots/khi-rs013n/links/nope").status_code == 404


def test_link_meshes_are_the_collision_meshes(client: TestClient,
                                              uploaded: dict[str, Any]) -> None:
    for rid in ("khi-rs013n", uploaded["id"]):
        doc = client.get(f"/robots/{rid}").json()
        for link in doc["links"]:
            r = client.get(link["mesh"])
            assert r.status_code == 200 and r.headers["content-type"] == "model/stl"
            mesh = trimesh.load(io.BytesIO(r.content), file_type="stl", process=False)
            assert len(mesh.faces) == link["triangles"]
    by_number = client.get("/robots/khi-rs013n/links/3")
    by_name = client.get(f"/robots/khi-rs013n/links/{doc['links'][3]['name']}")
    assert doc["id"] == uploaded["id"] and by_number.content != b""
    assert client.get("/robots/khi-rs013n").json()["links"][3]["name"] in \
        by_name.headers["content-disposition"]


def test_forward_kinematics_matches_yourdfpy(client: TestClient) -> None:
    import yourdfpy

    rng = np.random.default_rng(7)
    doc = client.get("/robots/khi-rs013n").json()
    lo = np.array([j["lower"] for j in doc["joints"]])
    hi = np.array([j["upper"] for j in doc["joints"]])
    q = rng.uniform(lo, hi, size=(5, 6))
    base = {"position": [0.5, -0.2, 0.1], "rotation_deg": [0, 0, 90]}
    tcp = {"position": [0, 0, 0.15], "rotation_deg": [0, 0, 0]}
    r = client.post("/robots/khi-rs013n/fk", json={"joints": q.tolist(), "base": base,
                                                    "tcp": tcp})
    assert r.status_code == 200, r.text
    out = r.json()
    poses = np.array(out["poses"])
    assert poses.shape == (5, 7, 4, 4) and all(out["within_limits"])
    urdf = yourdfpy.URDF.load(str(ROBOTS / "khi-rs013n" / "rs013n.urdf"),
                              build_scene_graph=True, load_meshes=False)
    bmat = np.eye(4)
    bmat[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    bmat[:3, 3] = base["position"]
    for k in range(len(q)):
        urdf.update_cfg(dict(zip(doc["joint_names"], q[k], strict=True)))
        for i, name in enumerate(out["link_names"]):
            ref = bmat @ urdf.get_transform(name, doc["base_link"])
            assert np.allclose(poses[k, i], ref, atol=1e-9)
        flange = bmat @ urdf.get_transform(doc["flange_link"], doc["base_link"])
        assert np.allclose(np.array(out["tcp"][k])[:3, 3], flange[:3, :3] @ [0, 0, 0.15]
                           + flange[:3, 3], atol=1e-9)
    bad = client.post("/robots/khi-rs013n/fk", json={"joints": [[0, 0, 0]]})
    assert bad.status_code == 422 and bad.json()["field"].startswith("joints")


def test_scene_robot_entry_refuses_server_paths(client: TestClient) -> None:
    scene = {"workspace": {"min": [0, 0, 0], "max": [1, 1, 1]}, "cells": [4, 4, 4],
             "robot": {"urdf": "/etc/arm.urdf"}}
    r = client.post("/scenes", json=scene)
    assert r.status_code == 422 and r.json()["field"] == "robot.urdf"
    both = {**scene, "robot": {"model": "khi-rs013n", "robot_id": "x"}}
    r = client.post("/scenes", json=both)
    assert r.status_code == 422 and r.json()["field"] == "robot.model", r.json()


ROBOT_SCENE = {"workspace": {"min": [-1.2, -1.2, 0.0], "max": [1.2, 1.2, 1.2]},
               "pitch": 0.2, "tool": {"sphere": 0.02},
               "obstacles": [{"box": {"min": [0.3, -0.1, 0.0], "max": [0.5, 0.1, 0.3]}}],
               "robot": {"model": "khi-rs007n",
                         "base": {"position": [0, 0, 0], "rotation_deg": [0, 0, 0]},
                         "tcp": {"position": [0, 0, 0.1], "rotation_deg": [0, 0, 0]},
                         "orientation": {"rotation_deg": [180, 0, 0], "spin": "free"}}}


def test_robot_points_of_a_scene_by_reason(client: TestClient,
                                           uploaded: dict[str, Any]) -> None:
    r = client.post("/scenes", json=ROBOT_SCENE)
    assert r.status_code in (200, 201), r.text
    scene = r.json()
    assert scene["robot_points"] is None  # not computed before it is asked for
    doc = client.get(f"/scenes/{scene['id']}/robot-points")
    assert doc.status_code == 200, doc.text
    out = doc.json()
    assert out["reasons"] == ["ok", "unreachable", "joint-limit", "singular", "arm-collision"]
    assert sum(out["counts"].values()) == scene["grid"]["free"]
    assert out["counts"]["ok"] > 0 and out["counts"]["unreachable"] > 0
    assert client.get(f"/scenes/{scene['id']}").json()["robot_points"] == out["counts"]
    # an independent reach check: a cell whose centre is farther from the shoulder than
    # the arm's whole length (joint origins and the TCP, summed) is never served
    cells = scene["cells_xyz"]
    lo, hi = np.array(ROBOT_SCENE["workspace"]["min"]), np.array(ROBOT_SCENE["workspace"]["max"])
    pitch = (hi - lo) / cells
    nx, _, nz = cells
    far = []
    for p in range(1, cells[0] * cells[1] * cells[2] + 1):
        i = p - 1
        c = lo + pitch * (np.array([i % nx, i // (nx * nz), (i // nx) % nz]) + 0.5)
        if np.linalg.norm(c - [0, 0, 0.43]) > 1.2:
            far.append(p)
    served = set(range(1, cells[0] * cells[1] * cells[2] + 1)) - {
        q for pts in out["points"].values() for q in pts}
    assert far and not served & set(far)  # none of the far cells is served
    assert set(far) & set(out["points"]["unreachable"])
    # by uploaded robot id: the same robot, the same statuses
    by_id = {**ROBOT_SCENE, "robot": {**ROBOT_SCENE["robot"], "model": None,
                                      "robot_id": uploaded["id"]}}
    del by_id["robot"]["model"]
    r2 = client.post("/scenes", json=by_id)
    assert r2.status_code in (200, 201), r2.text
    out2 = client.get(f"/scenes/{r2.json()['id']}/robot-points").json()
    assert out2["counts"] == out["counts"] and out2["points"] == out["points"]


def test_robot_points_need_a_robot_and_robot_id_must_exist(client: TestClient) -> None:
    plain = {k: v for k, v in ROBOT_SCENE.items() if k != "robot"}
    scene = client.post("/scenes", json=plain).json()
    r = client.get(f"/scenes/{scene['id']}/robot-points")
    assert r.status_code == 409 and r.json()["field"] == "scene_id"
    missing = {**plain, "robot": {"robot_id": "f" * 64}}
    r = client.post("/scenes", json=missing)
    assert r.status_code == 422 and r.json()["field"] == "robot.robot_id", r.json()
    assert "no uploaded robot" in r.json()["detail"]


def _wait(client: TestClient, plan_id: str, timeout: float = 300.0) -> dict[str, Any]:
    import time

    end = time.monotonic() + timeout
    while time.monotonic() < end:
        doc = client.get(f"/plans/{plan_id}").json()
        if doc["status"] in ("done", "failed", "cancelled"):
            return doc
        time.sleep(0.1)
    raise AssertionError(f"plan {plan_id} did not finish")


@pytest.mark.slow
def test_a_plan_for_an_uploaded_robot_is_recorded_and_verified_bit_for_bit(
        client: TestClient, uploaded: dict[str, Any]) -> None:
    from antpath.service.artifacts.replay import read_run

    doc = {**ROBOT_SCENE, "robot": {k: v for k, v in ROBOT_SCENE["robot"].items()
                                    if k != "model"} | {"robot_id": uploaded["id"]}}
    scene = client.post("/scenes", json=doc).json()
    r = client.post("/plans", json={"scene_id": scene["id"], "seed": 3,
                                    "waypoints": [[0.5, 0.3, 0.5], [0.1, -0.5, 0.5]]})
    assert r.status_code in (201, 202), r.text
    plan = _wait(client, r.json()["id"])
    assert plan["status"] == "done", plan["error"]
    result = plan["result"]
    assert len(result["joints"]) == len(result["waypoints"])
    data = client.get(f"/runs/{plan['id']}.mcap").content
    summary = read_run(data)
    assert summary.robot["source"] == "urdf" and summary.robot["robot_id"] == uploaded["id"]
    assert summary.counts["/robot/tf"] == len(result["waypoints"])
    v = client.post("/runs/replay?verify=true", content=data,
                    headers={"content-type": "application/octet-stream"})
    assert v.status_code == 200, v.text
    assert v.json()["verify"]["identical"], v.json()["verify"]["differences"]


def test_an_uploaded_robot_survives_a_restart_and_half_writes_are_swept(tmp_path: Path) -> None:
    from antpath.service.server.api.robot_operations import ingest_robot
    from antpath.service.storage.robots import stored_source
    from antpath.service.storage.store import TMP_PREFIX, Store

    store = Store(tmp_path)
    out, created = ingest_robot(store, "arm.zip", zipped(rs007n_files()))
    assert created
    half = store.robots_dir / f"{TMP_PREFIX}dead-{out.id}"
    (half / "arm").mkdir(parents=True)
    (half / "arm" / "rs007n.urdf").write_text("<robot/>")
    again = Store(tmp_path)
    again.recover_files()
    assert not half.exists()
    assert [r.id for r in again.list_robots()] == [out.id]
    assert again.get_robot(out.id).summary["joint_names"] == out.joint_names
    src = stored_source(again, out.id)
    assert src.model.joint_names == tuple(out.joint_names)


def test_a_robot_resolved_in_one_place_parses_the_same_scene_elsewhere(
        tmp_path: Path) -> None:
    """scene_robot + fixed_loader: what a worker without the store parses with."""
    import pickle

    from antpath.geometry.scene import parse_scene
    from antpath.service.server.api.robot_operations import ingest_robot
    from antpath.service.storage.robots import fixed_loader, robot_loader, scene_robot
    from antpath.service.storage.store import Store

    store = Store(tmp_path)
    out, _ = ingest_robot(store, "arm.zip", zipped(rs007n_files()))
    doc = {**ROBOT_SCENE, "robot": {"robot_id": out.id, "base": ROBOT_SCENE["robot"]["base"]}}
    here = parse_scene(doc, load_robot=robot_loader(store=store))
    shipped = pickle.loads(pickle.dumps(scene_robot(doc, store=store)))
    there = parse_scene(doc, load_robot=fixed_loader(shipped))
    assert there.content_hash == here.content_hash
    assert scene_robot({"workspace": {}}) is None and fixed_loader(None) is None
    with pytest.raises(Exception, match="no uploaded robot") as err:
        scene_robot({"robot": {"robot_id": "0" * 64}}, store=store)
    assert err.value.field == "robot.robot_id"  # type: ignore[attr-defined]
