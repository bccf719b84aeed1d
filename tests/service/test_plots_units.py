"""Pictures for a new user: units on the axes and in the numbers, "touching" instead of
``1.6e-07``, no empty panels (flat legs merged, no "no TSP colonies" picture), and one camera
for ``antpath plan --plot``, ``antpath replay --plot`` and ``antpath demo``."""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

import pytest

from antpath.geometry.grid import build_grid
from antpath.geometry.scene import parse_scene
from antpath.request import PlanRequest
from antpath.service.artifacts import plots
from antpath.service.cli.commands.demo import RUNS, run_demo
from antpath.service.cli.main import main
from antpath.service.execution.planning import plan_report
from antpath.service.storage.scenefile import load_scene_file

EXAMPLES = Path(__file__).resolve().parents[2] / "service" / "examples"
RS010N = ((0.425, -0.325, 0.325), (0.925, -0.325, 0.275), (0.875, 0.475, 0.375))


@pytest.fixture
def figures(monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    """Keep every figure a plot function makes (instead of closing it after saving)."""
    kept: list[Any] = []

    def keep(fig, path):
        kept.append((Path(path).name, fig))
        fig.savefig(path, format="png")
        return path

    monkeypatch.setattr(plots, "_save", keep)
    yield kept
    import matplotlib.pyplot as plt

    for _, fig in kept:
        plt.close(fig)


def _texts(fig) -> list[str]:
    out = [t.get_text() for t in fig.findobj(lambda a: hasattr(a, "get_text"))]
    return [t for t in out if t]


@pytest.fixture(scope="module")
def rs010n():
    # the example without its units and margin: a unitless scene whose taut path grazes
    example = load_scene_file(EXAMPLES / "rs010n.json")
    assert plots.scene_units(example) == "m" and example.safety_margin == 0.01
    doc = json.loads((EXAMPLES / "rs010n.json").read_text())
    doc.pop("units")
    scene = parse_scene(doc)
    grid = build_grid(scene)
    auto = plan_report(scene, grid, PlanRequest(waypoints=RS010N, mode="auto", seed=11,
                                                move_tolerance=1e-12)).to_doc()
    return scene, grid, auto


class WithUnits:
    """A scene that states its units (issue 25 adds ``"units"`` to the scene format)."""

    def __init__(self, scene: Any, units: str) -> None:
        self._scene, self.units = scene, units

    def __getattr__(self, name: str) -> Any:
        return getattr(self._scene, name)


# ----------------------------------------------------------------------------- numbers


@pytest.mark.parametrize(("x", "units", "text"), [
    (1.6e-7, "m", "touching (< 1 µm)"),
    (9.99e-7, "m", "touching (< 1 µm)"),
    (2.5e-3, "m", "2.5 mm"),
    (0.145, "m", "145 mm"),
    (4.2e-5, "m", "0.042 mm"),
    (2.0e-4, "mm", "touching (< 1 µm)"),
    (3.25, "mm", "3.25 mm"),
    (1.6e-7, "", "touching (< 1e-06)"),
    (0.1234567, "", "0.1235"),
    (None, "m", "-"),
])
def test_clearance_for_people(x, units, text):
    assert plots.clearance_text(x, units) == text


def test_lengths_carry_their_units():
    assert plots.length_text(1.92562, "m") == "1.9256 m"
    assert plots.length_text(1.92562, "") == "1.9256"


# ----------------------------------------------------------------------------- space


def test_space_axes_and_numbers_in_the_scenes_units(tmp_path, rs010n, figures):
    scene, grid, result = rs010n
    assert result["min_clearance"] < 1e-6  # the taut path grazes: the case to say in words
    plots.plot_space(WithUnits(scene, "m"), grid, result, tmp_path / "s.png")
    [(_, fig)] = figures
    ax3d, top, side = fig.axes
    assert (ax3d.get_xlabel(), ax3d.get_ylabel(), ax3d.get_zlabel()) == ("x (m)", "y (m)",
                                                                       "z (m)")
    assert (top.get_xlabel(), top.get_ylabel()) == ("x (m)", "y (m)")
    assert (side.get_xlabel(), side.get_ylabel()) == ("x (m)", "z (m)")
    title = fig._suptitle.get_text()
    assert f"path length {result['length']:.4f} m" in title
    assert "min clearance: touching (< 1 µm)" in title
    assert "e-0" not in " ".join(_texts(fig))  # no 1.649e-07 anywhere in the picture
    legend = [t.get_text() for t in ax3d.get_legend().get_texts()]
    assert "tightest point: touching (< 1 µm)" in legend
    assert " m \u2605" in side.get_title() or " m through" in side.get_title()


def test_units_argument_and_unitless_default(tmp_path, rs010n, figures):
    scene, grid, result = rs010n
    plots.plot_space(scene, grid, result, tmp_path / "a.png")
    plots.plot_space(scene, grid, result, tmp_path / "b.png", units="mm")
    (_, plain), (_, mm) = figures
    assert plain.axes[0].get_xlabel() == "x" and plain.axes[1].get_ylabel() == "y"
    assert f"path length {result['length']:.4f} \u2014" in plain._suptitle.get_text() or \
        f"path length {result['length']:.4f}," in plain._suptitle.get_text()
    assert mm.axes[0].get_xlabel() == "x (mm)"
    assert f"path length {result['length']:.4f} mm" in mm._suptitle.get_text()


# ----------------------------------------------------------------------------- diagrams


def _leg(a, b, history, optimum, grid_length):
    return {"from": a, "to": b, "length": grid_length, "grid_length": grid_length,
            "optimum": optimum, "gap": grid_length / optimum - 1, "points": [1, 2],
            "history": history}


def test_flat_legs_share_one_panel(tmp_path, figures):
    result = {"mode": "manual", "preset": "default", "smooth": True, "length": 4.0,
              "order": [0, 1, 2, 3], "legs": [
                  _leg(0, 1, [2.0] * 5, 2.0, 2.0),
                  _leg(1, 2, [3.0, 2.6, 2.5, 2.5, 2.5], 2.5, 2.5),
                  _leg(2, 3, [1.0] * 5, 1.0, 1.0)]}
    plots.plot_ddiag(result, tmp_path / "d.png", units="m")
    [(_, fig)] = figures
    shown = [ax for ax in fig.axes if ax.get_visible()]
    assert len(shown) == 2  # the moving leg, and one panel for both flat legs
    assert shown[0].get_ylabel() == "grid path length (m)"
    assert "best grid path 2.5000 m" in shown[0].get_title()
    words = " ".join(t.get_text() for t in shown[1].texts)
    assert "leg 1 \u2192 2" in words and "leg 3 \u2192 4" in words and "2.0000 m" in words
    assert not shown[1].get_lines()


def test_a_ddiag_of_only_flat_legs_is_one_panel(tmp_path, figures):
    result = {"mode": "auto", "preset": "default", "order": [0, 1, 2], "legs": [
        {**_leg(0, 1, [], 2.0, 2.0)}, {**_leg(1, 2, [], 1.0, 1.0)}]}
    plots.plot_ddiag(result, tmp_path / "d.png")
    [(_, fig)] = figures
    assert len([ax for ax in fig.axes if ax.get_visible()]) == 1
    assert "no colonies" in " ".join(_texts(fig))


def test_no_tsp_picture_when_held_karp_solved_the_order(tmp_path, rs010n, figures):
    scene, grid, result = rs010n
    assert not result.get("tsp_history") and result["optimal_order_exact"]
    files = plots.plot_result(scene, grid, result, tmp_path)
    assert sorted(p.name for p in files) == ["ddiag-auto.png", "space-auto.png"]
    space = dict(figures)["space-auto.png"]
    assert "order solved exactly by Held-Karp" in space._suptitle.get_text()
    ddiag = dict(figures)["ddiag-auto.png"]
    assert "order solved exactly by Held-Karp" in " ".join(_texts(ddiag))


def test_plot_tsp_without_colonies_says_held_karp(tmp_path, figures):
    result = {"mode": "auto", "order": [0, 2, 1], "tsp_history": [],
              "optimal_order_length": 5.0, "optimal_order_exact": True, "legs": []}
    plots.plot_tsp(result, tmp_path / "t.png")
    [(_, fig)] = figures
    words = " ".join(_texts(fig))
    assert "order solved exactly by Held-Karp" in words and "no TSP colonies" not in words


# ----------------------------------------------------------------------------- camera


def test_plan_replay_and_demo_share_the_camera(tmp_path, figures, capsys):
    (run,) = [r for r in RUNS if r.key == "rs010n-manual"]
    run_demo(tmp_path / "demo", quick=True, runs=(run,), stdout=io.StringIO())
    wp = ";".join(",".join(str(c) for c in w) for w in run.request.waypoints)
    assert main(["plan", str(EXAMPLES / "rs010n.json"), "--waypoints", wp, "--seed", "11",
                 "--quiet", "--colonies", "4", "--ants", "6", "--record", str(tmp_path / "r"),
                 "--plot", str(tmp_path / "plan")]) == 0
    (mcap,) = (tmp_path / "r").glob("*.mcap")
    assert main(["replay", str(mcap), "--plot", str(tmp_path / "replay")]) == 0
    capsys.readouterr()
    cameras = [(name, round(fig.axes[0].elev, 6), round(fig.axes[0].azim, 6))
               for name, fig in figures if "space" in name]
    assert len(cameras) == 3
    assert len({c[1:] for c in cameras}) == 1, cameras
