"""Scene ``units`` (issue 25): m or mm, a default margin of 10 mm, unitless unchanged."""

from __future__ import annotations

import pytest

from antpath.geometry.errors import SceneError
from antpath.geometry.scene import parse_scene, scene_to_doc

BASE = {"workspace": {"min": [0, 0, 0], "max": [1, 1, 1]}, "cells": [4, 4, 4],
        "tool": {"sphere": 0.05}}


def test_unitless_scenes_keep_their_margin_and_hash() -> None:
    plain = parse_scene(BASE)
    assert plain.units == "" and plain.safety_margin == 0.0
    assert "units" not in scene_to_doc(plain)
    assert parse_scene({**BASE, "safety_margin": 0}).content_hash == plain.content_hash


@pytest.mark.parametrize(("units", "margin"), [("m", 0.01), ("mm", 10.0)])
def test_units_give_a_ten_millimetre_margin_by_default(units: str, margin: float) -> None:
    doc = {**BASE, "units": units}
    if units == "mm":
        doc = {**doc, "workspace": {"min": [0, 0, 0], "max": [1000, 1000, 1000]},
               "tool": {"sphere": 50}}
    scene = parse_scene(doc)
    assert scene.units == units and scene.safety_margin == margin
    again = parse_scene(scene_to_doc(scene))
    assert again.units == units and again.content_hash == scene.content_hash
    zero = parse_scene({**doc, "safety_margin": 0})  # an explicit 0 stays 0
    assert zero.safety_margin == 0.0 and parse_scene(scene_to_doc(zero)).safety_margin == 0.0
    assert zero.content_hash != scene.content_hash
    assert parse_scene(BASE).content_hash != parse_scene({**BASE, "units": "m",
                                                          "safety_margin": 0}).content_hash


@pytest.mark.parametrize("bad", ["cm", "M", "", 1, None.__class__.__name__])
def test_a_bad_unit_is_one_line_naming_the_field(bad: object) -> None:
    with pytest.raises(SceneError) as e:
        parse_scene({**BASE, "units": bad})
    assert e.value.field == "units" and "\n" not in str(e.value)
    assert '"m" or "mm"' in str(e.value)


def test_a_robot_scene_is_in_metres() -> None:
    with pytest.raises(SceneError) as e:
        parse_scene({**BASE, "units": "mm", "robot": {"model": "khi-rs013n"}})
    assert e.value.field == "units" and "metres" in str(e.value)
