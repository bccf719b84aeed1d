"""The arm in a recording: the robot's identity and files, link meshes once, the arm at
every vertex as foxglove.FrameTransforms, and a replay that rebuilds the same robot."""

from __future__ import annotations

import base64
import io
import json
import shutil
from importlib import resources
from pathlib import Path

import jsonschema
import numpy as np
import pytest
import trimesh
from mcap.reader import make_reader

from antpath.geometry.grid import grid_from_obs
from antpath.geometry.robot.kinematics import Kinematics, pose_matrix
from antpath.geometry.scene import parse_scene
from antpath.request import PlanRequest
from antpath.service.artifacts.recording import PlanRecorder
from antpath.service.artifacts.replay import read_run, rebuild
from antpath.service.artifacts.robot_recording import TF_TOPIC, vertex_times_s
from antpath.service.errors import UserError
from antpath.service.storage.robots import robot_loader

SCHEMAS = Path(__file__).parent / "foxglove_schemas"
ROBOTS = Path(str(resources.files("antpath.service.robots")))
START = 1_700_000_000_000_000_000
BASE = {"position": [0.1, -0.2, 0.0], "rotation_deg": [0.0, 0.0, 30.0]}
TCP = {"position": [0.0, 0.0, 0.12], "rotation_deg": [0.0, 0.0, 0.0]}
JOINTS = [[0.0, 0.1, -0.2, 0.0, 0.3, 0.0], [0.2, 0.2, -0.1, 0.1, 0.4, -0.5],
          [0.4, 0.3, 0.0, 0.2, 0.5, -1.0]]
REQUEST = PlanRequest(waypoints=((0.5, 0.0, 0.3), (0.6, 0.1, 0.3)), mode="manual", seed=7,
                      params={"colonies": 2, "ants": 2})


def scene_doc(robot: dict) -> dict:
    return {"workspace": {"min": [-1, -1, 0], "max": [1, 1, 1.5]}, "cells": [4, 4, 3],
            "tool": {"sphere": 0.01}, "robot": {**robot, "base": BASE, "tcp": TCP}}


def result_doc(timing: dict | None = None) -> dict:
    doc = {"waypoints": [[0.5, 0.0, 0.3], [0.55, 0.05, 0.3], [0.6, 0.1, 0.3]], "points": [],
           "order": [0, 1], "length": 0.14, "legs": [], "seed": 7, "joints": JOINTS}
    if timing is not None:
        doc["timing"] = timing
    return doc


def record(scene, doc) -> bytes:
    obs = np.ones(scene.n_points, np.uint8)
    grid = grid_from_obs(scene.workspace_min, scene.workspace_max, scene.cells, "26", obs,
                         content_hash="g" * 64)
    buf = io.BytesIO()
    with PlanRecorder(buf, scene=scene, request=REQUEST, grid=grid, start_ns=START) as rec:
        rec.result(doc)
    return buf.getvalue()


@pytest.fixture(scope="module")
def builtin_scene():
    return parse_scene(scene_doc({"model": "khi-rs007n"}), load_robot=robot_loader())


@pytest.fixture(scope="module")
def urdf_scene(tmp_path_factory):
    d = tmp_path_factory.mktemp("cell")
    shutil.copytree(ROBOTS / "khi-rs007n", d / "arm")
    return parse_scene(scene_doc({"urdf": "arm/rs007n.urdf"}),
                       load_robot=robot_loader(base_dir=d))


def _validator(name: str) -> jsonschema.Draft202012Validator:
    return jsonschema.Draft202012Validator(json.loads((SCHEMAS / f"{name}.json").read_text()))


def test_links_once_and_the_arm_at_every_vertex(builtin_scene):
    data = record(builtin_scene, result_doc())
    summary = read_run(data)
    assert summary.robot["source"] == "builtin" and summary.robot["model"] == "khi-rs007n"
    assert summary.robot["base"] == BASE and summary.robot["tcp"] == TCP
    assert summary.robot["digest"] == "builtin:khi-rs007n" and "files" not in summary.robot
    links = summary.contents.topic("/robot/links")
    assert len(links) == 1
    model = builtin_scene.robot.robot_model
    ents = links[0]["entities"]
    assert [e["frame_id"] for e in ents] == [f"robot/{b.name}" for b in model.bodies
                                             if len(b.faces)]
    assert all(e["frame_locked"] for e in ents)
    stl = base64.b64decode(ents[2]["models"][0]["data"])
    mesh = trimesh.load(io.BytesIO(stl), file_type="stl", process=False)
    assert len(mesh.faces) == len(model.bodies[2].faces)
    scene_v, tf_v = _validator("foxglove.SceneUpdate"), _validator("foxglove.FrameTransforms")
    assert not list(scene_v.iter_errors(links[0]))
    tfs = [m for m in summary.contents.messages if m.topic == TF_TOPIC]
    assert len(tfs) == len(JOINTS)
    for m in tfs:
        assert m.schema == "foxglove.FrameTransforms" and not list(tf_v.iter_errors(m.data))
    # the TCP frame is the forward kinematics of the joints, independently composed here
    base = pose_matrix(np.array(BASE["position"]), np.array(BASE["rotation_deg"]))
    tcp = pose_matrix(np.array(TCP["position"]), np.array(TCP["rotation_deg"]))
    want = base @ Kinematics(model).forward(np.array(JOINTS))[:, -1] @ tcp
    for k, m in enumerate(tfs):
        frames = {t["child_frame_id"]: t for t in m.data["transforms"]}
        assert set(frames) == {f"robot/{n}" for n in model.link_names} | {"robot/tcp"}
        tr = frames["robot/tcp"]["translation"]
        assert np.allclose([tr["x"], tr["y"], tr["z"]], want[k, :3, 3], atol=1e-12)
        q = frames["robot/tcp"]["rotation"]
        from scipy.spatial.transform import Rotation

        r = Rotation.from_quat([q["x"], q["y"], q["z"], q["w"]]).as_matrix()
        assert np.allclose(r, want[k, :3, :3], atol=1e-9)
    # 1 s per segment without a timing, after the result
    times = [m.log_time for m in tfs]
    assert np.diff(times).tolist() == [1_000_000_000] * (len(JOINTS) - 1)
    result_t = next(m.log_time for m in summary.contents.messages if m.topic == "/plan/result")
    assert times[0] == result_t


def test_timing_of_the_result_stamps_the_motion(builtin_scene):
    data = record(builtin_scene, result_doc({"cycle_time_s": 0.75,
                                             "segment_times_s": [0.25, 0.5], "stops": []}))
    tfs = [m for m in read_run(data).contents.messages if m.topic == TF_TOPIC]
    assert np.diff([m.log_time for m in tfs]).tolist() == [250_000_000, 500_000_000]
    assert vertex_times_s({"timing": {"segment_times_s": [1.0]}}, 3).tolist() == [0, 1, 2]
    assert vertex_times_s({"timing": {"segment_times_s": [0.1, -1]}}, 3).tolist() == [0, 1, 2]


def test_without_joints_no_motion_is_recorded(builtin_scene):
    doc = result_doc()
    del doc["joints"]
    summary = read_run(record(builtin_scene, doc))
    assert summary.counts.get(TF_TOPIC, 0) == 0 and summary.counts["/robot/links"] == 1


def test_a_urdf_robot_is_rebuilt_from_the_file_alone(urdf_scene):
    data = record(urdf_scene, result_doc())
    summary = read_run(data)
    assert summary.robot["source"] == "urdf"
    assert summary.robot["digest"] == urdf_scene.robot.source.digest
    names = {f["attachment"] for f in summary.robot["files"]}
    independent = {a.name for a in make_reader(io.BytesIO(data)).iter_attachments()}
    assert names <= independent
    assert any(n.endswith("rs007n.urdf") for n in names)
    assert sum(1 for f in summary.robot["files"] if f["key"].endswith(".stl")) == 7
    scene, _, _, _ = rebuild(summary)  # no file outside the recording is read
    assert scene.content_hash == urdf_scene.content_hash
    a, b = scene.robot.robot_model, urdf_scene.robot.robot_model
    assert np.array_equal(a.origins, b.origins) and np.array_equal(a.velocity, b.velocity)
    assert all(np.array_equal(x.vertices, y.vertices) for x, y in zip(a.bodies, b.bodies,
                                                                      strict=True))


def test_a_tampered_robot_attachment_is_refused(urdf_scene):
    summary = read_run(record(urdf_scene, result_doc()))
    name = next(f["attachment"] for f in summary.robot["files"] if f["key"].endswith(".stl"))
    att = summary.contents.attachments[name]
    summary.contents.attachments[name] = type(att)(
        log_time=att.log_time, create_time=att.create_time, name=att.name,
        media_type=att.media_type, data=bytes([att.data[0] ^ 1]) + att.data[1:])
    with pytest.raises(UserError, match="does not match its sha256"):
        rebuild(summary)


def test_a_builtin_robot_scene_rebuilds_with_the_same_hash(builtin_scene):
    scene, _, _, _ = rebuild(read_run(record(builtin_scene, result_doc())))
    assert scene.content_hash == builtin_scene.content_hash


def test_the_tool_mesh_is_attached_and_rebuilt():
    from antpath.geometry.scene import MeshSource

    stl = trimesh.creation.box(extents=(0.04, 0.04, 0.1)).export(file_type="stl")

    def load_mesh(ob, where):
        assert where == "robot.tool_mesh"
        return MeshSource(name="tool.stl", data=stl, file_type="stl")

    doc = scene_doc({"model": "khi-rs007n"})
    doc["robot"]["tool_mesh"] = {"mesh": "tool.stl", "position": [0, 0, 0.05]}
    scene = parse_scene(doc, load_mesh=load_mesh, load_robot=robot_loader())
    summary = read_run(record(scene, result_doc()))
    tool = [m for m in summary.meshes if m["obstacle"] == -1]
    assert len(tool) == 1 and tool[0]["name"] == "tool.stl"
    assert bytes(summary.contents.attachments[tool[0]["attachment"]].data) == stl
    rebuilt, _, _, _ = rebuild(summary)
    assert rebuilt.content_hash == scene.content_hash
    assert np.array_equal(rebuilt.robot.tool_mesh_arrays()[0], scene.robot.tool_mesh_arrays()[0])


def test_a_sampled_trajectory_is_recorded_at_its_times(builtin_scene):
    from antpath.service.artifacts.robot_recording import MAX_TF_SAMPLES, motion_samples

    q = np.array(JOINTS)
    dense = np.concatenate([q[:1] + (q[1:2] - q[:1]) * f for f in np.linspace(0, 1, 5)]
                           + [q[1:2] + (q[2:3] - q[1:2]) * f for f in np.linspace(0, 1, 5)[1:]])
    t = np.linspace(0.0, 0.8, len(dense))
    doc = result_doc()
    doc["trajectory"] = {"t": t.tolist(), "joints": dense.tolist()}
    tfs = [m for m in read_run(record(builtin_scene, doc)).contents.messages
           if m.topic == TF_TOPIC]
    assert len(tfs) == len(dense)
    assert np.allclose(np.diff([m.log_time for m in tfs]), np.diff(t) * 1e9, atol=1)
    # a huge trajectory is thinned evenly, its end kept; a bad one falls back to the vertices
    big = {"joints": JOINTS, "trajectory": {"t": np.arange(50_000.0).tolist(),
                                            "joints": np.zeros((50_000, 6)).tolist()}}
    bt, bq = motion_samples(big)
    assert len(bt) == MAX_TF_SAMPLES and bt[-1] == 49_999.0 and bq.shape == (MAX_TF_SAMPLES, 6)
    bad = {"joints": JOINTS, "trajectory": {"t": [0.0, 2.0, 1.0], "joints": JOINTS}}
    assert motion_samples(bad)[0].tolist() == [0.0, 1.0, 2.0]
