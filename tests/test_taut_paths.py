"""Taut paths end to end: known shortest paths, and random scenes under the safety oracle.

* The exact-answer scenes of ``bench/exact_scenes.py`` (one box, a wall with one hole, a
  slot): the default plan is within 0.5 % of the known shortest path (and never below it),
  certified by the independent oracle of ``tests/test_path_safety.py``.
* Random scenes (the safety test's generator): the taut path has 0 unsafe segments under the
  oracle and no leg is longer than the vertex shortcut of the same grid path.

``ANTPATH_TAUT_SCENES`` sets the number of random scenes (default 30).
"""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from antpath.aco.errors import AntsFailedError, NoPathError, WaypointError
from antpath.geometry.collision import World
from antpath.geometry.grid import build_grid
from antpath.geometry.scene import parse_scene
from antpath.request import PlanRequest
from bench.exact_scenes import EXACT_SCENES, exact_length, exact_scene
from tests.helpers import plan_doc
from tests.test_path_safety import (
    Oracle,
    check_refused_target,
    free_component,
    loader,
    random_request,
    random_scene,
)

N_SCENES = int(os.environ.get("ANTPATH_TAUT_SCENES", "30"))


@pytest.mark.parametrize("name", sorted(EXACT_SCENES))
def test_known_shortest_paths_within_half_a_percent(name: str) -> None:
    doc, a, b = exact_scene(name)
    scene = parse_scene(doc)
    grid = build_grid(scene)
    world = World(scene)
    best = exact_length(name)
    req = PlanRequest(waypoints=(tuple(a), tuple(b)), seed=7)
    taut = plan_doc(scene, grid, req, world=world)
    vertex = plan_doc(scene, grid, PlanRequest(**{**req.__dict__, "smoothing": "shortcut"}),
                      world=world)
    assert taut["smoothing"] == "taut" and vertex["smoothing"] == "shortcut"
    # the taut stage's path (before the fewest moves, which may spend 0.5 % more)
    taut_length = taut["length"] / (1 + taut["move_length_cost"])
    assert best * (1 - 1e-6) <= taut_length <= best * 1.005, (taut_length, best)
    assert best * (1 - 1e-6) <= taut["length"] <= min(taut_length * 1.005 * (1 + 1e-12),
                                                      vertex["length"])
    assert vertex["length"] > best * 1.005  # the lattice's directions alone do not get there
    gain = taut["legs"][0]["taut_gain"]
    assert gain == pytest.approx(vertex["length"] - taut_length, abs=1e-9)
    assert taut["grid_length"] == vertex["grid_length"]
    bad, clearance = Oracle(doc, {}).check(np.asarray(taut["waypoints"]))
    assert bad == []
    # honest: the reported clearance is the certified one (the oracle agrees)
    assert 0 < taut["min_clearance"] <= clearance + 1e-9


_SEEN: list[str] = []


@pytest.mark.parametrize("seed", range(N_SCENES))
def test_random_scenes_taut_is_safe_and_never_longer_than_the_shortcut(seed: int) -> None:
    rng = np.random.default_rng([20261215, seed])
    doc, files = random_scene(rng)
    scene = parse_scene(doc, load_mesh=loader(files))
    grid = build_grid(scene)
    comp = free_component(grid)
    if len(comp) < 2:
        pytest.skip("no free pair in this random scene")
    base = random_request(rng, grid, comp)
    world = World(scene)
    docs = {}
    try:
        for smoothing in ("taut", "shortcut"):
            req = PlanRequest(**{**base.__dict__, "preset": "default", "smooth": True,
                                 "smoothing": smoothing})
            docs[smoothing] = plan_doc(scene, grid, req, world=world)
    except WaypointError as exc:  # an exact target its cell's centre cannot reach
        check_refused_target(exc, doc, files, grid, base)
        return
    except (AntsFailedError, NoPathError):
        pytest.skip("no path for this random request")
    taut, vertex = docs["taut"], docs["shortcut"]
    where = f"seed {seed}: {json.dumps(doc)} {base.to_doc()}"
    bad, _ = Oracle(doc, files).check(np.asarray(taut["waypoints"], np.float64))
    assert bad == [], f"unsafe segments {bad}; {where}"
    assert taut["order"] == vertex["order"], where
    for lt, lv in zip(taut["legs"], vertex["legs"], strict=True):
        assert lt["points"] == lv["points"], where  # the same grid path under both
        assert lt["length"] <= lv["length"] + 1e-9 * max(1.0, lv["length"]), where
        assert lt["taut_gain"] >= 0.0
    assert taut["length"] <= vertex["length"] + 1e-9 * max(1.0, vertex["length"]), where
    if taut["length"] < vertex["length"] - 1e-9:
        _SEEN.append("shorter")
    _SEEN.append("done")


def test_random_scenes_exercised_the_taut_stage() -> None:
    if _SEEN.count("done") < N_SCENES // 2:
        pytest.skip("run with the random-scene test")
    # many random legs are straight lines already; enough of them are not
    assert _SEEN.count("shorter") >= max(3, _SEEN.count("done") // 8)
