"""The scene's ``robot`` entry (issue 24): parsing, refusals, the hash."""

from __future__ import annotations

import copy
import hashlib
import json

import numpy as np
import pytest

import antpath
from antpath.geometry.errors import AntpathError
from antpath.geometry.scene import scene_to_doc

# content hashes of the built-in examples as main had them before the robot entry existed
MAIN_HASHES = {
    "workcell": "bb700c1be3da682a175725205c4d0e981eab68e77b9060a38dd6c3dd343a3334",
    "rs010n": "3b6b06544630a1433cc4c6128219dc608b9075cda71d8a763cda32661b6d9b68",
}

ROBOT = {"model": "khi-rs013n", "base": {"position": [0, -0.8, 0], "rotation_deg": [0, 0, 90]},
         "tcp": {"position": [0, 0, 0.15]},
         "orientation": {"rotation_deg": [180, 0, 0], "spin": "free"}}


def _doc(name: str = "workcell") -> dict:
    return json.loads(antpath.example(name).read_text())


def _load(doc: dict):
    return antpath.load_scene(doc, base_dir=antpath.example("workcell").parent)


@pytest.mark.parametrize("name", sorted(MAIN_HASHES))
def test_without_robot_the_hash_is_mains(name):
    # the examples as main had them: without the units (and so the margin) of issue 25
    doc = json.loads(antpath.example(name).read_text())
    assert doc.pop("units") == "m"
    scene = antpath.load_scene(doc, base_dir=antpath.example(name).parent)
    assert scene.content_hash == MAIN_HASHES[name]


def test_without_robot_the_plan_is_mains():
    # main's plan changed with issue 25 (exact targets, units, the fewest moves): without a
    # robot the plan is the one of the same scene with no robot code involved at all
    planner = antpath.Planner(antpath.example("rs010n"))
    targets = [(0.425, -0.325, 0.325), (0.925, -0.325, 0.275), (0.875, 0.475, 0.375)]
    report = planner.plan(targets, seed=3)
    again = antpath.Planner(antpath.load_scene(scene_to_doc(planner.scene))).plan(targets, seed=3)
    assert hashlib.sha256(np.asarray(report.waypoints).tobytes()).hexdigest() == \
        hashlib.sha256(np.asarray(again.waypoints).tobytes()).hexdigest()
    doc = report.to_doc()
    assert "joints" not in doc and "robot" not in doc and report.joints is None


def test_robot_entry_parses_and_round_trips():
    doc = _doc()
    doc["robot"] = copy.deepcopy(ROBOT)
    scene = _load(doc)
    spec = scene.robot
    assert spec is not None and spec.model == "khi-rs013n" and spec.label == "RS013N"
    assert spec.spin == "free" and spec.tilt_deg == 0.0
    np.testing.assert_allclose(spec.base[:3, 3], [0, -0.8, 0])
    np.testing.assert_allclose(spec.tcp[:3, 3], [0, 0, 0.15])
    np.testing.assert_allclose(spec.tool_rotation[:, 2], [0, 0, -1], atol=1e-12)
    assert scene.content_hash != MAIN_HASHES["workcell"]
    again = _load(scene_to_doc(scene) | {"obstacles": doc["obstacles"]})
    assert again.content_hash == scene.content_hash
    moved = copy.deepcopy(doc)
    moved["robot"]["base"]["position"] = [0, -0.81, 0]
    assert _load(moved).content_hash != scene.content_hash


@pytest.mark.parametrize(("patch", "field"), [
    ({"model": "khi-rs999"}, "robot.model"),
    ({"orientation": {"spin": "sometimes"}}, "robot.orientation.spin"),
    ({"orientation": {"tilt_deg": 95}}, "robot.orientation.tilt_deg"),
    ({"base": {"position": [0, 0]}}, "robot.base.position"),
    ({"tcp": {"place": [0, 0, 0]}}, "robot.tcp.place"),
    ({"tcp_speed": -1}, "robot.tcp_speed"),
    ({"colour": "red"}, "robot.colour"),
    ({"urdf": "missing.urdf"}, "robot"),
    ({"robot_id": "abc"}, "robot"),
])
def test_bad_robot_entries_name_the_field(patch, field):
    doc = _doc()
    doc["robot"] = {**copy.deepcopy(ROBOT), **patch}
    with pytest.raises(AntpathError) as err:
        _load(doc)
    assert err.value.field is not None and err.value.field.startswith(field)
    assert "\n" not in str(err.value)


def test_unknown_model_lists_the_built_in_ones():
    doc = _doc()
    doc["robot"] = {**copy.deepcopy(ROBOT), "model": "khi-rs999"}
    with pytest.raises(AntpathError, match="khi-rs013n"):
        _load(doc)


def test_urdf_relative_to_the_scene_file(tmp_path):
    import shutil
    from importlib import resources

    src = resources.files("antpath.service.robots").joinpath("khi-rs007n")
    dst = tmp_path / "arm"
    shutil.copytree(str(src), dst)
    doc = {"workspace": {"min": [0, 0, 0], "max": [1, 1, 1]}, "cells": [4, 4, 4],
           "robot": {"urdf": "arm/rs007n.urdf"}}
    (tmp_path / "scene.json").write_text(json.dumps(doc))
    scene = antpath.load_scene(tmp_path / "scene.json")
    h = scene.content_hash
    assert antpath.load_scene(tmp_path / "scene.json").content_hash == h
    assert scene.robot is not None and scene.robot.urdf == "arm/rs007n.urdf"
    assert len(scene.robot.robot_model.joint_names) == 6
    # the digest follows the content: the same URDF with one more comment is another robot
    urdf = dst / "rs007n.urdf"
    urdf.write_text(urdf.read_text() + "\n<!-- changed -->\n")
    assert antpath.load_scene(tmp_path / "scene.json").content_hash != h
    mesh = next((dst / "meshes").glob("*.stl"))
    (dst / "meshes" / mesh.name).unlink()
    with pytest.raises(AntpathError, match="missing"):
        antpath.load_scene(tmp_path / "scene.json")


def test_a_urdf_that_is_not_six_axis_is_refused(tmp_path):
    import re
    import shutil
    from importlib import resources

    src = resources.files("antpath.service.robots").joinpath("khi-rs007n")
    dst = tmp_path / "arm"
    shutil.copytree(str(src), dst)
    urdf = dst / "rs007n.urdf"
    text = re.sub(r'(<joint name="joint6" type=")revolute', r"\1fixed", urdf.read_text())
    urdf.write_text(text)
    doc = {"workspace": {"min": [0, 0, 0], "max": [1, 1, 1]}, "cells": [4, 4, 4],
           "robot": {"urdf": "arm/rs007n.urdf"}}
    with pytest.raises(AntpathError) as err:
        antpath.load_scene(doc, base_dir=tmp_path)
    assert err.value.field == "robot.urdf" and "5 revolute joints" in str(err.value)
