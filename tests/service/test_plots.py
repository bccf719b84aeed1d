"""The pictures: non-empty PNGs with the expected names, from plain result documents."""

import numpy as np
import pytest
import trimesh

from antpath.geometry.grid import build_grid
from antpath.geometry.scene import MeshSource, parse_scene
from antpath.request import PlanRequest
from antpath.service.artifacts import plots
from tests.helpers import plan_doc

PNG = b"\x89PNG\r\n\x1a\n"
TET = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
                      [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


def _png(path):
    data = path.read_bytes()
    assert data.startswith(PNG) and len(data) > 5000, path
    return data


@pytest.fixture(scope="module")
def scene_grid():
    """Every kind of obstacle in one small scene."""
    doc = {
        "workspace": {"min": [0, 0, 0], "max": [8, 6, 4]}, "cells": [8, 6, 4],
        "obstacles": [
            {"mesh": "tet.stl", "position": [5.2, 3.2, 0.2], "scale": [1.5, 1.5, 1.5]},
            {"box": {"min": [2.1, 0.0, 0.0], "max": [2.9, 3.9, 2.9]}},
            {"sphere": {"center": [6.5, 1.5, 2.5], "radius": 0.7}},
            {"cylinder": {"center": [4.5, 1.0, 2.0], "radius": 0.4, "height": 4.0,
                          "axis": "z"}},
            {"points": [40, 41]},
        ],
    }
    stl = trimesh.exchange.stl.export_stl(TET)
    scene = parse_scene(doc, load_mesh=lambda ob, where: MeshSource("tet.stl", stl, "stl"))
    return scene, build_grid(scene)


def _plan(scene, grid, mode, preset="paper"):
    free = np.flatnonzero(grid.obs == 1)
    pts = (int(free[0]) + 1, int(free[-1]) + 1, int(free[len(free) // 2]) + 1)
    req = PlanRequest(points=pts, mode=mode, preset=preset, seed=5,
                      params={"colonies": 6, "ants": 8})
    return plan_doc(scene, grid, req)


@pytest.mark.parametrize("mode", ["manual", "auto"])
def test_plot_result_writes_the_pictures(tmp_path, scene_grid, mode):
    scene, grid = scene_grid
    result = _plan(scene, grid, mode)
    files = plots.plot_result(scene, grid, result, tmp_path / "pics", prefix="x-",
                              title="all kinds")
    names = sorted(p.name for p in files)
    expected = [f"x-ddiag-{mode}.png", f"x-space-{mode}.png"]
    if mode == "auto":
        expected.append("x-tspddiag.png")
    assert names == sorted(expected)
    for p in files:
        assert p.exists()
        _png(p)


def test_same_inputs_same_picture(tmp_path, scene_grid):
    scene, grid = scene_grid
    result = _plan(scene, grid, "manual")
    a = plots.plot_space(scene, grid, result, tmp_path / "a.png", view=(30, -60))
    b = plots.plot_space(scene, grid, result, tmp_path / "b.png", view=(30, -60))
    assert _png(a) == _png(b)


def test_diagrams_cope_with_missing_history(tmp_path):
    result = {"mode": "auto", "preset": "exact", "order": [0, 1], "length": 1.0,
              "legs": [{"from": 0, "to": 1, "length": 1.0, "grid_length": 1.0,
                        "optimum": 1.0, "gap": 0.0, "points": [1, 2],
                        "history": [None, 3.0, 1.0]}],
              "tsp_history": [], "optimal_order_length": 1.0}
    _png(plots.plot_ddiag(result, tmp_path / "d.png"))
    _png(plots.plot_tsp(result, tmp_path / "t.png"))


def test_convergence_figure(tmp_path):
    curves = {"w1 = 1": [5.0, 4.0, 3.0] * 10, "w1 = 2": [6.0, None, 3.0] * 10}
    _png(plots.plot_convergence(curves, tmp_path / "c.png", optimum=3.0, title="t",
                                bands={"w1 = 1": ([2.5] * 30, [5.5] * 30)}))


def test_decimate_keeps_big_meshes_small():
    sphere = trimesh.creation.icosphere(subdivisions=5)  # 20480 faces
    tri = plots.decimate(np.asarray(sphere.vertices), np.asarray(sphere.faces), 2000)
    assert 100 < len(tri) <= 2000 and tri.shape[1:] == (3, 3)
    # Still the same body: every vertex near the unit sphere.
    r = np.linalg.norm(tri.reshape(-1, 3), axis=1)
    assert np.all(np.abs(r - 1) < 0.1)
    small = plots.decimate(np.asarray(TET.vertices), np.asarray(TET.faces), 2000)
    assert small.shape == (4, 3, 3)


def test_targets_follow_the_visiting_order(scene_grid):
    scene, grid = scene_grid
    result = _plan(scene, grid, "auto")
    targets = plots.result_targets(grid, result)
    assert [i for i, _ in targets] == result["order"]
    first = grid.points[result["legs"][0]["points"][0] - 1]
    assert np.allclose(targets[0][1], first)


def test_diagrams_of_a_1000_target_plan_stay_small(tmp_path):
    from PIL import Image

    k = 1000
    r = np.random.default_rng(0)
    order = [0, *(1 + r.permutation(k - 1)).tolist()]
    legs = [{"from": a, "to": b, "length": 1.0, "grid_length": 1.0, "optimum": 1.0,
             "gap": 0.0, "points": [1, 2], "history": []}
            for a, b in zip(order[:-1], order[1:], strict=True)]
    hist = (50.0 + 10.0 / np.arange(1, 3001)).tolist()
    result = {"mode": "auto", "preset": "default", "order": order, "length": 999.0,
              "legs": legs, "tsp_history": hist, "optimal_order_length": min(hist),
              "optimal_order_exact": False}
    d = plots.plot_ddiag(result, tmp_path / "d.png")
    t = plots.plot_tsp(result, tmp_path / "t.png")
    for p in (d, t):
        w, h = Image.open(p).size
        assert w * h <= 4000 * 4000  # a few panels, not one per leg
    assert plots._order_text(result).endswith("(1000 stops)")
