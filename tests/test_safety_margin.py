"""The scene's safety margin: clearance kept beyond the tool, reported separately (issue 13)."""

from __future__ import annotations

import numpy as np
import pytest

from antpath.geometry.collision import World
from antpath.geometry.errors import SceneError
from antpath.geometry.grid import build_grid
from antpath.geometry.scene import parse_scene, scene_to_doc
from antpath.request import PlanRequest
from tests.helpers import plan_doc

WALL = {"workspace": {"min": [0, 0, 0], "max": [10, 10, 1]}, "cells": [10, 10, 1],
        "tool": {"sphere": 0.2}, "connectivity": "26",
        "obstacles": [{"box": {"min": [4, 0, 0], "max": [6, 8, 1]}},
                      {"cylinder": {"center": [8, 5, 0.5], "radius": 0.6, "height": 1,
                                    "axis": "z"}}]}
ENDS = ((1.5, 1.5, 0.5), (8.5, 1.5, 0.5))


def test_the_default_margin_changes_nothing():
    plain = parse_scene(WALL)
    zero = parse_scene(dict(WALL, safety_margin=0))
    assert plain.safety_margin == zero.safety_margin == 0.0
    assert plain.content_hash == zero.content_hash           # today's scenes keep their hash
    assert plain.planning_tool is plain.tool
    assert "safety_margin" not in scene_to_doc(plain)
    g0, g1 = build_grid(plain), build_grid(zero)
    np.testing.assert_array_equal(g0.allowed, g1.allowed)


@pytest.mark.parametrize("tool,grown", [({"sphere": 0.2}, {"sphere": 0.5}),
                                        ({"box": [0.2, 0.1, 0.05]}, {"box": [0.5, 0.4, 0.35]})])
def test_planning_uses_the_tool_grown_by_the_margin(tool, grown):
    with_margin = parse_scene(dict(WALL, tool=tool, safety_margin=0.3))
    bigger = parse_scene(dict(WALL, tool=grown))
    assert with_margin.content_hash != parse_scene(dict(WALL, tool=tool)).content_hash
    assert scene_to_doc(with_margin)["safety_margin"] == 0.3
    assert parse_scene(scene_to_doc(with_margin)).content_hash == with_margin.content_hash
    a, b = build_grid(with_margin), build_grid(bigger)
    np.testing.assert_array_equal(a.obs, b.obs)
    np.testing.assert_array_equal(a.allowed, b.allowed)
    assert a.stats["free"] < build_grid(parse_scene(dict(WALL, tool=tool))).stats["free"]


def test_a_plan_keeps_the_margin_and_reports_the_tools_own_clearance():
    scene = parse_scene(dict(WALL, safety_margin=0.3))
    result = plan_doc(scene, build_grid(scene),
                      PlanRequest(waypoints=ENDS, seed=3, params={"colonies": 3, "ants": 5}))
    assert result["safety_margin"] == 0.3
    assert result["min_clearance"] > 0.3
    # the reported clearance is the tool's own: the world without a margin says the same
    own = World(parse_scene(WALL)).certify(np.asarray(result["waypoints"]))
    assert own.safe
    assert abs(own.min_clearance - result["min_clearance"]) <= 1e-12
    assert min(result["waypoint_clearance"]) > 0.3


TALL = dict(WALL, workspace={"min": [0, 0, 0], "max": [10, 10, 3]}, cells=[10, 10, 3],
            obstacles=[{"box": {"min": [4, 0, 0], "max": [6, 8, 3]}}])


def test_the_certificate_refuses_a_path_inside_the_margin():
    path = np.array([[1.5, 8.5, 1.5], [8.5, 8.5, 1.5]])   # passes 0.5 beside the wall's end
    plain = World(parse_scene(TALL)).certify(path)
    assert plain.safe and abs(plain.min_clearance - 0.3) <= 1e-12
    for margin, safe in ((0.25, True), (0.35, False)):
        cert = World(parse_scene(dict(TALL, safety_margin=margin))).certify(path)
        assert cert.safe is safe and cert.safety_margin == margin
        assert abs(cert.min_clearance - 0.3) <= 1e-12       # always the tool's own clearance
        assert cert.unsafe_segments == (() if safe else (0,))


@pytest.mark.parametrize("value,words", [(-0.1, ">= 0"), ("1", "number"),
                                         (0.45, "does not fit")])
def test_bad_margins_name_the_field(value, words):
    with pytest.raises(SceneError) as info:
        parse_scene(dict(WALL, safety_margin=value))
    assert info.value.field == "safety_margin" and words in str(info.value)


def test_the_api_takes_the_margin(tmp_path):
    from fastapi.testclient import TestClient

    from antpath.service.server.app import create_app

    with TestClient(create_app(tmp_path, workers=1)) as c:
        r0 = c.post("/scenes", json=WALL)
        r1 = c.post("/scenes", json=dict(WALL, safety_margin=0.3))
        assert r0.status_code in (200, 201) and r1.status_code in (200, 201), r1.text
        assert r0.json()["content_hash"] != r1.json()["content_hash"]
        assert r1.json()["grid"]["free"] < r0.json()["grid"]["free"]
        bad = c.post("/scenes", json=dict(WALL, safety_margin=-1))
        assert bad.status_code == 422 and "safety_margin" in bad.text
