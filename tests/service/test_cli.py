"""The CLI contract of ``antpath grid`` and ``antpath plan`` (driven as a user would)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from antpath.geometry.grid import build_grid, load_npz, read_pre_txt
from antpath.service.cli.main import main
from antpath.service.storage.scenefile import load_scene_file

EXAMPLES = Path(__file__).resolve().parents[2] / "service" / "examples"
RS010N = EXAMPLES / "rs010n.json"
WAYPOINTS = "0.42,-0.32,0.32;0.92,-0.32,0.27;0.87,0.47,0.37"
FAST = ["--colonies", "4", "--ants", "6", "--quiet"]


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def assert_user_error(code: int, out: str, err: str, *words: str) -> None:
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    for w in words:
        assert w in err, err


def test_grid_json_counts_and_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    npz, txt = tmp_path / "g.npz", tmp_path / "pre.txt"
    code, out, err = run(capsys, "grid", str(RS010N), "--json", "--out", str(npz),
                         "--txt", str(txt))
    assert code == 0, err
    doc = json.loads(out)
    assert doc["cells"] == 20 * 28 * 20 and doc["free"] + doc["blocked"] == doc["cells"]
    assert doc["blocked"] > 0 and doc["edges"] > 0
    assert set(doc["seconds"]) >= {"occupancy", "edges", "safety"}
    ref = build_grid(load_scene_file(RS010N))
    with open(npz, "rb") as f:
        g = load_npz(f)
    with open(txt) as f:
        t = read_pre_txt(f)
    for grid in (g, t):
        assert np.array_equal(grid.obs, ref.obs) and np.array_equal(grid.mov, ref.mov)
        assert np.array_equal(grid.allowed, ref.allowed) and np.array_equal(grid.S, ref.S)
        assert grid.content_hash == ref.content_hash == doc["content_hash"]
    assert int(ref.obs.sum()) == doc["free"] and ref.edge_count() // 2 == doc["edges"]


def test_grid_reads_yaml(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scene = tmp_path / "s.yaml"
    scene.write_text(yaml.safe_dump(json.loads(RS010N.read_text())))
    code, out, _ = run(capsys, "grid", str(scene), "--json")
    assert code == 0 and json.loads(out)["cells"] == 11200


@pytest.mark.parametrize("change,words", [
    ({"cells": [0, 4, 4]}, ["cells"]),
    ({"workspace": {"min": [0, 0, 0], "max": [1, 0, 1]}}, ["workspace"]),
    ({"tool": {"sphere": 5.0}}, ["tool"]),
    ({"obstacles": [{"points": [10 ** 9]}]}, ["obstacles[0]"]),
    ({"obstacles": [{"mesh": "missing.stl"}]}, ["obstacles[0].mesh", "missing.stl"]),
    ({"colour": "red"}, ["colour"]),
])
def test_grid_errors_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                  change: dict, words: list[str]) -> None:
    doc = {**json.loads(RS010N.read_text()), **change}
    doc.pop("pitch") if "cells" in change else None
    scene = tmp_path / "bad.json"
    scene.write_text(json.dumps(doc))
    for extra in ([], ["--json"]):
        assert_user_error(*run(capsys, "grid", str(scene), *extra), *words)


def test_grid_unreadable_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert_user_error(*run(capsys, "grid", str(tmp_path / "nope.json")), "nope.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    assert_user_error(*run(capsys, "grid", str(bad), "--json"), "bad.json")
    empty = tmp_path / "empty.stl"
    empty.write_bytes(b"")
    scene = tmp_path / "mesh.json"
    scene.write_text(json.dumps({"workspace": {"min": [0, 0, 0], "max": [1, 1, 1]},
                                 "cells": [4, 4, 4], "obstacles": [{"mesh": "empty.stl"}]}))
    assert_user_error(*run(capsys, "grid", str(scene)), "obstacles[0]")


def test_plan_json_contract(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out_dir = tmp_path / "out"
    code, out, err = run(capsys, "plan", str(RS010N), "--waypoints", WAYPOINTS, "--seed", "5",
                         "--json", "--out", str(out_dir), *FAST)
    assert code == 0, err
    doc = json.loads(out)
    for key in ("waypoints", "points", "order", "length", "grid_length", "legs", "seed",
                "preset", "seconds", "min_clearance"):
        assert key in doc, key
    assert doc["seed"] == 5 and doc["preset"] == "default" and doc["order"] == [0, 1, 2]
    assert len(doc["points"]) == len(doc["waypoints"]) and min(doc["points"]) >= 1
    grid = build_grid(load_scene_file(RS010N))
    # the path starts and ends exactly at the first/last waypoint, in the cells that hold them
    first, last = (np.array(w.split(","), float) for w in WAYPOINTS.split(";")[::2])
    assert doc["points"][0] == grid.locate(first[None])[0] + 1
    assert doc["points"][-1] == grid.locate(last[None])[0] + 1
    assert doc["waypoints"][0] == first.tolist() and doc["waypoints"][-1] == last.tolist()
    assert doc["units"] == "m" and doc["moves"] == len(doc["waypoints"])
    # taut vertices lie off the lattice: each point is the one whose cell holds its vertex
    assert doc["smoothing"] == "taut"
    assert np.array_equal(grid.locate(np.asarray(doc["waypoints"]))[1:-1] + 1,
                          np.asarray(doc["points"])[1:-1])
    assert [(leg["from"], leg["to"]) for leg in doc["legs"]] == [(0, 1), (1, 2)]
    for leg in doc["legs"]:
        assert leg["optimum"] <= leg["grid_length"] + 1e-9
        assert leg["gap"] == pytest.approx(leg["grid_length"] / leg["optimum"] - 1)
        assert leg["length"] <= leg["grid_length"] + 1e-9 and len(leg["history"]) == 4
        assert leg["taut_gain"] >= 0.0
    assert doc["length"] == pytest.approx(sum(leg["length"] for leg in doc["legs"]))
    assert doc["min_clearance"] > 0
    lines = (out_dir / "waypoints.txt").read_text().splitlines()
    assert np.allclose([list(map(float, ln.split())) for ln in lines], doc["waypoints"])
    assert len(list(out_dir.glob("*.mcap"))) == 1


def test_plan_smoothing_options(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = ["plan", str(RS010N), "--waypoints", WAYPOINTS, "--seed", "5", "--json", "--out",
            str(tmp_path), *FAST]
    taut = json.loads(run(capsys, *args)[1])
    vertex = json.loads(run(capsys, *args, "--smoothing", "shortcut")[1])
    small = json.loads(run(capsys, *args, "--taut-budget", "0")[1])
    assert taut["smoothing"] == "taut" and vertex["smoothing"] == "shortcut"
    assert taut["grid_length"] == vertex["grid_length"]
    # no budget: the vertex shortcut, then the fewest moves, never longer than it
    assert small["length"] <= vertex["length"] + 1e-12
    assert small["move_length_cost"] <= 1e-12
    for lt, lv in zip(taut["legs"], vertex["legs"], strict=True):
        assert lv["taut_gain"] == 0.0
        # the taut stage's gain; the fewest moves then spend at most the tolerance of it
        taut_leg = lv["length"] - lt["taut_gain"]
        assert taut_leg - 1e-9 <= lt["length"] <= min(1.005 * taut_leg, lv["length"]) + 1e-9
    assert taut["length"] <= vertex["length"]
    assert taut["moves"] <= vertex["moves"]
    code, out, err = run(capsys, *args, "--taut-budget", "-3")
    assert code == 2 and out == "" and "--taut-budget" in err
    assert len(err.strip().splitlines()) == 1


def test_plan_is_reproducible_and_seed_matters(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    args = ["plan", str(RS010N), "--waypoints", WAYPOINTS, "--json", "--preset", "paper",
            "--mode", "auto", "--out", str(tmp_path), *FAST]
    a = json.loads(run(capsys, *args, "--seed", "11")[1])
    b = json.loads(run(capsys, *args, "--seed", "11")[1])
    c = json.loads(run(capsys, *args, "--seed", "12")[1])
    for k in ("waypoints", "points", "order", "legs", "length"):
        assert a[k] == b[k], k
    assert [leg["history"] for leg in a["legs"]] != [leg["history"] for leg in c["legs"]]
    assert a["preset"] == "paper" and a["smooth"] is False
    # the grid paths, joined to the exact waypoints (--waypoints are reached exactly)
    given = [[float(c) for c in w.split(",")] for w in WAYPOINTS.split(";")]
    assert a["waypoints"][0] == given[a["order"][0]]
    assert a["waypoints"][-1] == given[a["order"][-1]]
    assert "tsp_history" in a and a["optimal_order_length"] <= a["grid_length"] + 1e-9


def test_plan_points_and_closed_tour(tmp_path: Path,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(capsys, "plan", str(EXAMPLES / "paper75.json"), "--points",
                         "1,50,5,25", "--mode", "auto", "--closed", "--json", "--seed", "2",
                         "--out", str(tmp_path), *FAST)
    assert code == 0, err
    doc = json.loads(out)
    assert doc["order"][0] == doc["order"][-1] == 0 and sorted(doc["order"][:-1]) == [0, 1, 2, 3]
    assert doc["points"][0] == doc["points"][-1] == 1


def test_plan_errors_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    base = ["plan", str(RS010N), "--seed", "1", "--out", str(tmp_path), *FAST]
    for extra in ([], ["--json"]):
        assert_user_error(*run(capsys, *base, "--waypoints", "5,0,0.3;0.92,-0.32,0.27", *extra),
                          "--waypoints: waypoint 1 is outside", "nearest free point")
        assert_user_error(*run(capsys, *base, "--waypoints", "0.65,-0.3,0.3;0.92,-0.32,0.27",
                               *extra), "--waypoints: waypoint 1 lies in an obstacle",
                          "nearest free point")
        assert_user_error(*run(capsys, *base, "--waypoints", "1,2;3,4,5", *extra), "--waypoints")
        assert_user_error(*run(capsys, *base, "--points", "1,99999999", *extra), "--points",
                          "point 99999999")
        assert_user_error(*run(capsys, *base, "--points", "1,2", "--param", "rho=2", *extra),
                          "rho")
    assert not list(tmp_path.glob("*.mcap"))  # nothing recorded for refused requests


def test_plan_no_path_names_the_leg(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scene = tmp_path / "walled.json"
    scene.write_text(json.dumps({
        "workspace": {"min": [0, 0, 0], "max": [1, 1, 1]}, "cells": [6, 6, 6],
        "tool": {"sphere": 0.05},
        "obstacles": [{"box": {"min": [0.45, -1, -1], "max": [0.55, 2, 2]}}]}))
    code, out, err = run(capsys, "plan", str(scene), "--waypoints",
                         "0.1,0.1,0.1;0.2,0.8,0.5;0.9,0.9,0.9", "--seed", "1", "--json",
                         "--out", str(tmp_path), *FAST)
    # waypoints are numbered from 1 for people: the wall is between the 2nd and the 3rd
    assert_user_error(code, out, err, "no collision-free path", "waypoint 2 to waypoint 3")
