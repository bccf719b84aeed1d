"""Foxglove's TypeScript libraries read antpath's recordings without a warning.

``bench/mcap_js_check.py`` runs ``@mcap/core`` (CRCs on, indexed and streaming) and compares
every embedded ``foxglove.*`` schema with ``@foxglove/schemas`` 2.1.0, pinned in
``bench/js/package-lock.json``; the packages are installed here with ``npm ci`` when missing.
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest
import trimesh

from antpath.geometry.grid import build_grid
from antpath.request import PlanRequest
from antpath.service.artifacts import recording
from antpath.service.artifacts.recording import PlanRecorder
from antpath.service.artifacts.replay import read_run
from antpath.service.storage.scenefile import load_scene_file
from bench import mcap_js_check
from tests.helpers import plan_doc

EXAMPLES = Path(__file__).resolve().parents[2] / "service" / "examples"
PARAMS = {"colonies": 4, "ants": 5}


@pytest.fixture(scope="module", autouse=True)
def node_packages() -> Path:
    return mcap_js_check.install()


@pytest.fixture(scope="module")
def mesh_scene(tmp_path_factory):
    d = tmp_path_factory.mktemp("scene")
    (d / "block.stl").write_bytes(trimesh.creation.box(extents=(0.3, 0.3, 0.6))
                                  .export(file_type="stl"))
    doc = {"workspace": {"min": [0, 0, 0], "max": [1, 1, 0.6]}, "cells": [5, 5, 3],
           "tool": {"sphere": 0.02},
           "obstacles": [{"mesh": "block.stl", "position": [0.5, 0.5, 0.3]},
                         {"sphere": {"center": [0.85, 0.15, 0.3], "radius": 0.1}}]}
    (d / "scene.json").write_text(json.dumps(doc))
    scene = load_scene_file(d / "scene.json")
    return scene, build_grid(scene)


def _record(path: Path, scene, grid, request) -> Path:
    with open(path, "wb") as f, PlanRecorder(f, scene=scene, request=request,
                                             grid=grid) as rec:
        rec.result(plan_doc(scene, grid, request, observer=rec))
    return path


def test_real_recordings_read_without_warnings(tmp_path, mesh_scene):
    scene, grid = mesh_scene
    paper = load_scene_file(EXAMPLES / "paper75.json")
    runs = [
        _record(tmp_path / "manual.mcap", scene, grid, PlanRequest(
            waypoints=((0.1, 0.1, 0.1), (0.9, 0.9, 0.5)), seed=5, params=PARAMS)),
        _record(tmp_path / "auto.mcap", paper, build_grid(paper), PlanRequest(
            points=(1, 50, 5, 25), mode="auto", seed=3, params=PARAMS)),
    ]
    for path in runs:
        report = mcap_js_check.check(path)
        assert report["warnings"] == [], (path, report)
        assert report["messages"] == sum(read_run(path).counts.values())
        assert report["counts"]["/log"] >= 2
        assert set(report["schemas"]) == {"foxglove.SceneUpdate", "foxglove.PointCloud",
                                          "foxglove.Log"}
        assert mcap_js_check.main([str(path)]) == 0


def test_a_schema_that_differs_is_a_warning(tmp_path, mesh_scene, monkeypatch):
    """The check can fail: a compact re-typed Log schema (the old files) is caught."""
    scene, grid = mesh_scene
    real = recording.schema_bytes

    def stripped(name: str) -> bytes:
        data = real(name)
        if name == "foxglove.Log":
            doc = json.loads(data)
            doc.pop("description")
            return json.dumps(doc).encode()
        return data

    monkeypatch.setattr(recording, "schema_bytes", stripped)
    path = _record(tmp_path / "old.mcap", scene, grid, PlanRequest(
        waypoints=((0.1, 0.1, 0.1), (0.9, 0.9, 0.5)), seed=5, params=PARAMS))
    report = mcap_js_check.check(path)
    assert report["warnings"] == ["foxglove.Log: the embedded schema differs from "
                                  "@foxglove/schemas"]
    assert mcap_js_check.main([str(path)]) == 1


def test_a_damaged_file_is_refused(tmp_path, mesh_scene):
    scene, grid = mesh_scene
    buf = io.BytesIO()
    with PlanRecorder(buf, scene=scene, request=PlanRequest(
            waypoints=((0.1, 0.1, 0.1), (0.9, 0.9, 0.5)), seed=5, params=PARAMS),
            grid=grid) as rec:
        rec.log("info", "x")
    data = bytearray(buf.getvalue())
    data[len(data) // 2] ^= 0xFF
    (tmp_path / "bad.mcap").write_bytes(bytes(data))
    with pytest.raises(RuntimeError, match="could not read"):
        mcap_js_check.check(tmp_path / "bad.mcap")
