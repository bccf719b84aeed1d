"""The pictures are readable: projections beside the 3D view with occlusion and sections,
the tightest point, labels that do not overlap, integer colony ticks, a visible best so far,
titles in grid lengths, a complete legend, and flat convergence said in words."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from matplotlib.collections import PathCollection
from matplotlib.text import Text

from antpath.geometry.collision import World
from antpath.geometry.grid import build_grid
from antpath.geometry.scene import parse_scene
from antpath.request import PlanRequest
from antpath.service.artifacts import plots
from antpath.service.storage.scenefile import load_scene_file
from tests.helpers import plan_doc

EXAMPLES = Path(__file__).resolve().parents[2] / "service" / "examples"


@pytest.fixture
def figures(monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    """Keep every figure a plot function makes (instead of closing it after saving)."""
    kept: list[Any] = []
    real = plots._save

    def keep(fig, path):
        kept.append(fig)
        fig.savefig(path, format="png")
        return path

    monkeypatch.setattr(plots, "_save", keep)
    yield kept
    import matplotlib.pyplot as plt

    for fig in kept:
        plt.close(fig)
    assert real is not None


def _texts(fig) -> list[str]:
    out = [t.get_text() for t in fig.findobj(lambda a: hasattr(a, "get_text"))]
    return [t for t in out if t]


@pytest.fixture(scope="module")
def rs010n():
    scene = load_scene_file(EXAMPLES / "rs010n.json")
    grid = build_grid(scene)
    req = PlanRequest(waypoints=((0.425, -0.325, 0.325), (0.925, -0.325, 0.275),
                                 (0.875, 0.475, 0.375)), mode="auto", seed=11,
                      params={"colonies": 6, "ants": 8})
    return scene, grid, plan_doc(scene, grid, req)


def test_space_has_top_and_side_views_and_the_tightest_point(tmp_path, rs010n, figures):
    scene, grid, result = rs010n
    plots.plot_space(scene, grid, result, tmp_path / "s.png", title="RS010N")
    [fig] = figures
    assert len(fig.axes) == 3
    assert fig.axes[0].name == "3d"
    titles = [ax.get_title() for ax in fig.axes[1:]]
    assert titles[0].startswith("top view") and titles[1].startswith("side view")
    suptitle = fig._suptitle.get_text()
    clearance = plots.clearance_text(result["min_clearance"], scene.units)
    assert f"min clearance: {clearance}" in suptitle
    # the star, in each view, and named in the 3D legend with the certified clearance
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert f"tightest point: {clearance}" in legend or \
        f"tightest point: clearance {clearance}" in legend
    assert "path hidden behind an obstacle (side views)" in legend
    for ax in fig.axes[1:]:
        stars = [c for c in ax.collections if isinstance(c, PathCollection) and
                 c.get_sizes().size and c.get_sizes()[0] == 120]
        assert len(stars) == 1
        assert ax.get_aspect() == 1.0  # true proportions


def test_hidden_in_view_is_occlusion():
    box = plots.obstacle_triangles(type("B", (), {"min": np.array([0.4, 0.4, 0.4]),
                                                 "max": np.array([0.6, 0.6, 0.6])})())[1]
    pts = np.array([[0.5, 0.5, 0.1],    # under the box: hidden from above
                    [0.5, 0.5, 0.9],    # above it: in front
                    [0.1, 0.5, 0.1],    # beside it: nothing covers it
                    [0.5, 0.9, 0.5]])   # behind it seen from -y, in front seen from +z? no
    top = plots.hidden_in_view(pts, box, (0, 1), 2, 1.0)
    assert top.tolist() == [True, False, False, False]
    side = plots.hidden_in_view(pts, box, (0, 2), 1, -1.0)  # viewer at -y
    assert side.tolist() == [False, False, False, True]


def test_section_of_a_box_is_its_outline():
    box = plots.obstacle_triangles(type("B", (), {"min": np.zeros(3),
                                                 "max": np.array([1.0, 2.0, 3.0])})())[1]
    cut = plots.section_segments(box, 2, 1.5)
    assert np.allclose(cut[:, :, 2], 1.5)
    total = float(np.linalg.norm(cut[:, 1] - cut[:, 0], axis=1).sum())
    assert total == pytest.approx(2 * (1.0 + 2.0))
    assert len(plots.section_segments(box, 2, 4.0)) == 0


def test_tightest_point_is_where_the_path_passes_closest():
    doc = {"workspace": {"min": [0, 0, 0], "max": [1, 1, 1]}, "cells": [10, 10, 10],
           "tool": {"sphere": 0.05},
           "obstacles": [{"sphere": {"center": [0.5, 0.5, 0.5], "radius": 0.2}}]}
    world = World(parse_scene(doc))
    path = np.array([[0.1, 0.1, 0.85], [0.9, 0.9, 0.85]])  # passes 0.35 above the centre
    where, clearance = plots.tightest_point(world, path)
    assert np.allclose(where, [0.5, 0.5, 0.85], atol=0.01)
    assert clearance == pytest.approx(0.35 - 0.2 - 0.05, abs=2e-3)


def test_labels_of_close_targets_do_not_overlap(tmp_path, rs010n, figures):
    """Four targets one cell apart: no two target labels overlap in any of the views."""
    scene, grid, _ = rs010n
    close = ((0.425, -0.325, 0.325), (0.475, -0.325, 0.325), (0.425, -0.275, 0.325),
             (0.475, -0.275, 0.375))
    result = plan_doc(scene, grid, PlanRequest(waypoints=close, seed=2,
                                               params={"colonies": 3, "ants": 5}))
    plots.plot_space(scene, grid, result, tmp_path / "c.png")
    [fig] = figures
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:
        # the label boxes themselves (an annotation's extent would include its leader line)
        boxes = [Text.get_window_extent(t, renderer) for t in ax.texts
                 if t.get_text()[:1].isdigit()]
        assert len(boxes) == 4, ax
        for i in range(4):
            for j in range(i):
                assert not boxes[i].overlaps(boxes[j]), (ax.get_title(), i, j)


def test_75_point_picture_names_every_marker(tmp_path, figures):
    scene = load_scene_file(EXAMPLES / "paper75.json")
    grid = build_grid(scene)
    result = plan_doc(scene, grid, PlanRequest(points=(1, 50, 5, 25), preset="paper",
                                               seed=3, params={"colonies": 4, "ants": 5}))
    plots.plot_space(scene, grid, result, tmp_path / "p.png")
    legend = [t.get_text() for t in figures[0].axes[0].get_legend().get_texts()]
    assert "free movement points" in legend and "point obstacles" in legend
    assert "waypoints, numbered from 1 (#point)" in legend and "start" in legend
    texts = _texts(figures[0])
    assert "1 (#1)" in texts and "2 (#50)" in texts


def _leg(history, optimum, grid_length, length):
    return {"from": 0, "to": 1, "length": length, "grid_length": grid_length,
            "optimum": optimum, "gap": grid_length / optimum - 1, "points": [1, 2],
            "history": history}


def test_ddiag_ticks_best_so_far_titles_and_flat_legs(tmp_path, figures):
    moving = _leg([3.0, 2.6, 2.8, 2.5, 2.5, 2.7, 2.5], 2.5, 2.5, 2.31)
    flat = {**_leg([2.0] * 7, 2.0, 2.0, 1.9), "from": 1, "to": 2}
    result = {"mode": "manual", "preset": "default", "smooth": True, "length": 4.21,
              "legs": [moving, flat], "order": [0, 1, 2]}
    plots.plot_ddiag(result, tmp_path / "d.png")
    [fig] = figures
    ax_moving, ax_flat = fig.axes[:2]
    ticks = ax_moving.get_xticks()
    shown = [t for t in ticks if ax_moving.get_xlim()[0] <= t <= ax_moving.get_xlim()[1]]
    assert shown and all(float(t).is_integer() for t in shown)
    lines = {ln.get_label(): ln for ln in ax_moving.get_lines()}
    so_far, colony = lines["best so far"], lines["best grid path of each colony"]
    assert so_far.get_zorder() > colony.get_zorder()
    assert so_far.get_linewidth() > colony.get_linewidth()
    assert {"best so far", "best grid path of each colony", "grid optimum 2.5000"} <= {
        t.get_text() for t in ax_moving.get_legend().get_texts()}
    # titles give the grid length the curves show, not the smoothed one
    assert "best grid path 2.5000" in ax_moving.get_title()
    assert "2.31" not in ax_moving.get_title()
    # a flat leg is said, not drawn
    assert not ax_flat.get_lines()
    assert any("grid optimum 2.0000, found by every colony (7)" in t for t in _texts(fig))
    assert "smoothed, is 4.2100" in fig._suptitle.get_text()


def test_flat_history_words():
    h = np.array([2.0, 2.0, 2.0])
    assert "already found the grid optimum (2.0000)" in plots.flat_history(h, 2.0)
    assert "25.0% above" in plots.flat_history(np.array([2.5, 2.5]), 2.0)
    assert plots.flat_history(np.array([2.5, 2.0]), 2.0) is None
    assert plots.flat_history(np.array([np.nan, 2.0]), 2.0) is None


def test_tspddiag_flat_is_said(tmp_path, figures):
    result = {"mode": "auto", "order": [0, 2, 1], "tsp_history": [5.0] * 10,
              "optimal_order_length": 5.0, "legs": []}
    plots.plot_tsp(result, tmp_path / "t.png")
    [fig] = figures
    assert not fig.axes[0].get_lines()
    assert any("Held-Karp optimal order (5.0000)" in t for t in _texts(fig))
    assert "1\u21923\u21922" in fig.axes[0].get_title()
