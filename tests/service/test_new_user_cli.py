"""What a new user still tripped over on the command line (issue "What a new user still trips
over", items 5-13, 16, 17): files that cannot be written, closed pipes, 1-based numbers, the
nearest free point, grid refusals, batch and tsp exit codes, typos, start-up imports, floats,
short reprs, the server's URL, the sweep that measures nothing."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

import antpath
from antpath.service.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "service" / "examples"
RS010N = EXAMPLES / "rs010n.json"
PAPER75 = EXAMPLES / "paper75.json"
WAYPOINTS = "0.425,-0.325,0.325;0.925,-0.325,0.275"
FAST = ["--colonies", "2", "--ants", "3", "--quiet"]
PLAN = ["plan", str(RS010N), "--waypoints", WAYPOINTS, "--seed", "1", *FAST]
#: A folder that cannot be created: /proc takes no new entries, not even for root.
NOWHERE = "/proc/antpath-nope/sub"


@pytest.fixture
def in_tmp(tmp_path: Path) -> Iterator[Path]:
    old = Path.cwd()
    os.chdir(tmp_path)
    try:
        yield tmp_path
    finally:
        os.chdir(old)


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(code: int, out: str, err: str, *words: str) -> None:
    assert code == 2, (code, err)
    assert out == ""
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in err, err


def tree(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def scene_file(folder: Path, doc: dict) -> Path:
    path = folder / "scene.json"
    path.write_text(json.dumps(doc))
    return path


TINY = {"workspace": {"min": [0, 0, 0], "max": [1, 1, 1]}, "cells": [2, 2, 2],
        "tool": {"sphere": 0.1}}


#: A wall through the middle of 4 x 1 x 1 cells: points 1, 2 on one side, 4 on the other.
WALL = {**TINY, "cells": [4, 1, 1], "tool": {"sphere": 0.01},
        "obstacles": [{"box": {"min": [0.55, -1, -1], "max": [0.7, 2, 2]}}]}


# ----------------------------------------------------------------------------- 5: files


def _writers(folder: Path, target: str) -> list[tuple[list[str], str]]:
    """Every command that writes, with ``target`` where its output goes."""
    scene = str(scene_file(folder, TINY))
    jobs = folder / "jobs.jsonl"
    jobs.write_text(json.dumps({"scene": scene, "points": [1, 8], "preset": "exact"}) + "\n")
    plan_json = folder / "plan.json"
    plan_json.write_text(json.dumps({"waypoints": [[0.25, 0.25, 0.25], [0.75, 0.75, 0.75]],
                                     "points": [1, 8], "legs": [], "min_clearance": 0.1,
                                     "waypoint_clearance": [0.1, 0.1]}))
    return [
        ([*PLAN, "--out", target], "--out"),
        ([*PLAN, "--record", target], "--record"),
        ([*PLAN, "--plot", target], "--plot"),
        (["grid", scene, "--out", f"{target}/g.npz"], "--out"),
        (["grid", scene, "--txt", f"{target}/g.txt"], "--txt"),
        (["sweep", scene, "--points", "1,8", "--vary", "w1=1,2", "--seeds", "1", "--quiet",
          "--workers", "1", "--out", target], "--out"),
        (["batch", str(jobs), "--out", target, "--quiet", "--workers", "1"], "--out"),
        (["demo", "--out", target, "--quiet"], "--out"),
        (["export", str(plan_json), "--format", "urscript", "--out", f"{target}/p.script"],
         "--out"),
    ]


@pytest.mark.parametrize("k", range(9))
def test_an_uncreatable_folder_is_one_line_and_writes_nothing(k, in_tmp, capsys) -> None:
    argv, flag = _writers(in_tmp, NOWHERE)[k]
    before = tree(in_tmp)
    one_line_error(*run(capsys, *argv), flag, "/proc/antpath-nope")
    assert tree(in_tmp) == before


@pytest.mark.parametrize("k", [0, 1, 2, 5, 6, 7])
def test_a_file_where_a_folder_is_meant_is_one_line(k, in_tmp, capsys) -> None:
    (in_tmp / "taken").write_text("mine\n")
    argv, flag = _writers(in_tmp, "taken")[k]
    before = tree(in_tmp)
    one_line_error(*run(capsys, *argv), flag, "not a folder")
    assert tree(in_tmp) == before and (in_tmp / "taken").read_text() == "mine\n"


def test_a_folder_where_a_file_is_meant_is_one_line(in_tmp, capsys) -> None:
    scene = str(scene_file(in_tmp, TINY))
    (in_tmp / "g.npz").mkdir()
    one_line_error(*run(capsys, "grid", scene, "--out", "g.npz"), "--out", "is a folder")


@pytest.mark.parametrize("argv", [
    ["plan", str(RS010N), "--waypoints", WAYPOINTS, "--seed", "1", *FAST],
    ["plan", str(RS010N), "--waypoints", WAYPOINTS, "--seed", "1", "--json", *FAST],
    ["--help"], ["plan", "--help"]])
def test_a_closed_pipe_ends_quietly(argv) -> None:
    # the reader is gone before the command writes (as ``| head -3`` once it has its lines)
    proc = subprocess.Popen([sys.executable, "-m", "antpath.service.cli.main", *argv], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()
    err = proc.stderr.read()
    code = proc.wait(timeout=300)
    assert "Traceback" not in err and "BrokenPipe" not in err, err
    # 141 = 128 + SIGPIPE, the shell's code for a writer whose reader left; argparse's help
    # swallows the error itself and ends with 0
    assert err == "" and code == (0 if "--help" in argv else 141), (code, err)


def test_planner_record_to_an_uncreatable_path_is_an_antpath_error(tmp_path) -> None:
    planner = antpath.Planner(RS010N)
    with pytest.raises(antpath.AntpathError) as info:
        planner.plan([(0.425, -0.325, 0.325), (0.925, -0.325, 0.275)], seed=1,
                     record=f"{NOWHERE}/x.mcap")
    assert info.value.field == "record"


# ----------------------------------------------------------------------------- 6, 7: numbers


def test_auto_mode_names_the_unreachable_leg_from_1(tmp_path, capsys) -> None:
    scene = str(scene_file(tmp_path, WALL))
    code, out, err = run(capsys, "plan", scene, "--points", "1,4", "--mode", "auto",
                         "--preset", "exact", "--quiet")
    one_line_error(code, out, err, "from waypoint 1 to waypoint 2")


def test_a_closed_tour_prints_its_start_once_at_the_end(capsys) -> None:
    code, out, err = run(capsys, "plan", str(PAPER75), "--points", "1,50,5,25", "--mode",
                         "auto", "--closed", "--seed", "3", *FAST)
    assert code == 0, err
    [line] = [ln for ln in out.splitlines() if ln.startswith("order ")]
    order = line.split()[1].split("->")
    assert len(order) == 5 and order[0] == order[-1] == "1", line
    assert sorted(order[:-1]) == ["1", "2", "3", "4"], line


def test_a_waypoint_in_an_obstacle_names_the_nearest_free_coordinates(capsys) -> None:
    code, out, err = run(capsys, "plan", str(RS010N), "--waypoints",
                         "0.65,-0.3,0.3;0.9,0,0.3", *FAST)
    one_line_error(code, out, err, "--waypoints", "waypoint 1 lies in an obstacle",
                   "nearest free point is")
    assert "at (0.525, -0.325, 0.275)" in err, err


def test_no_free_point_at_all_suggests_the_units(tmp_path, capsys) -> None:
    doc = {**TINY, "obstacles": [{"box": {"min": [-1, -1, -1], "max": [2, 2, 2]}}]}
    scene = str(scene_file(tmp_path, doc))
    code, out, err = run(capsys, "plan", scene, "--points", "1,8", *FAST)
    one_line_error(code, out, err, "no point of the grid is free", "units")
    assert "None" not in err


# ----------------------------------------------------------------------------- 8: grid


def test_grid_refuses_what_plan_refuses_before_building(tmp_path, capsys) -> None:
    doc = {**TINY, "cells": [1200, 1200, 1000]}
    scene = str(scene_file(tmp_path, doc))
    code, out, err = run(capsys, "grid", scene, "--out", str(tmp_path / "g.npz"))
    one_line_error(code, out, err, "memory budget")
    code_plan, _, err_plan = run(capsys, "plan", scene, "--points", "1,2", "--quiet")
    assert code_plan == 2 and err.split("error: ")[1] == err_plan.split("error: ")[1]
    assert tree(tmp_path) == ["scene.json"]


def test_grid_refuses_a_txt_too_large_before_building(tmp_path, capsys) -> None:
    scene = str(scene_file(tmp_path, {**TINY, "cells": [300, 300, 100]}))  # 9 M cells
    code, out, err = run(capsys, "grid", scene, "--txt", str(tmp_path / "pre.txt"),
                         "--max-memory", "64G")
    one_line_error(code, out, err, "--txt", "8,000,000")
    assert tree(tmp_path) == ["scene.json"]


def test_grid_files_are_written_whole(tmp_path, capsys) -> None:
    scene = str(scene_file(tmp_path, TINY))
    code, _, err = run(capsys, "grid", scene, "--out", str(tmp_path / "a" / "g.npz"),
                       "--txt", str(tmp_path / "a" / "g.txt"))
    assert code == 0, err
    assert tree(tmp_path) == ["a", "a/g.npz", "a/g.txt", "scene.json"]


def test_grid_shows_progress_on_a_terminal_for_a_large_build(tmp_path, capsys,
                                                            monkeypatch) -> None:
    import antpath.service.cli.commands.grid as grid_cmd
    import antpath.service.execution.progress as progress

    scene = str(scene_file(tmp_path, {**TINY, "cells": [4, 4, 4]}))
    monkeypatch.setattr(progress, "want_progress", lambda quiet: not quiet)  # a terminal
    monkeypatch.setattr(grid_cmd, "PROGRESS_CELLS", 10)  # 64 cells count as large here
    code, _, err = run(capsys, "grid", scene)
    assert code == 0 and "grid:" in err and "layer" in err, err
    code, _, err = run(capsys, "grid", scene, "--quiet")
    assert code == 0 and err == "", err
    monkeypatch.setattr(grid_cmd, "PROGRESS_CELLS", 1000)  # a small build: no bar
    code, _, err = run(capsys, "grid", scene)
    assert code == 0 and err == "", err


# ----------------------------------------------------------------------------- 9: refusals


def test_batch_exits_non_zero_when_a_job_failed(tmp_path, capsys) -> None:
    scene = scene_file(tmp_path, WALL)  # points 1 and 2 connect; 3 lies behind the wall
    jobs = tmp_path / "jobs.jsonl"
    jobs.write_text(json.dumps({"scene": scene.name, "points": [1, 2], "preset": "exact"})
                    + "\n" + json.dumps({"scene": scene.name, "points": [1, 4],
                                         "preset": "exact"}) + "\n")
    code, out, err = run(capsys, "batch", str(jobs), "--out", str(tmp_path / "out"),
                         "--quiet", "--workers", "1")
    assert code == 1, (out, err)
    assert "1 failed" in out and "1 of 2 jobs failed" in err


@pytest.mark.parametrize("kind", ["ATSP", "HCP", "SOP"])
def test_tsp_refuses_what_it_does_not_solve(kind, tmp_path, capsys) -> None:
    f = tmp_path / "x.tsp"
    f.write_text(f"NAME: x\nTYPE: {kind}\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\n"
                 "EDGE_WEIGHT_FORMAT: FULL_MATRIX\nEDGE_WEIGHT_SECTION\n0 1 2\n1 0 3\n2 3 0\nEOF\n")
    one_line_error(*run(capsys, "tsp", str(f), "--seconds", "1"), "TYPE", kind)


@pytest.mark.parametrize(("argv", "words"), [
    (["--points", "1,2", "--end", "fixed"], ("--end", "--mode auto")),
    (["--points", "1,1"], ("--points", "point 1", "to itself")),
    (["--points", "1,2,1", "--mode", "auto"], ("--points", "waypoints 1 and 3")),
    (["--points", "1"], ("--points", "at least two")),
    (["--waypoints", "0.4,0.1,0.3;0.4,0.1,0.3"], ("--waypoints", "to itself")),
])
def test_plan_refuses_what_makes_no_sense(argv, words, in_tmp, capsys) -> None:
    one_line_error(*run(capsys, "plan", str(PAPER75), *argv, *FAST), *words)
    assert tree(in_tmp) == []


def test_a_point_request_blames_points(capsys) -> None:
    one_line_error(*run(capsys, "plan", str(PAPER75), "--points", "12,50", *FAST), "--points",
                   "lies in an obstacle")


@pytest.mark.parametrize(("argv", "hint"), [
    (["plan", str(RS010N), "--points", "1,2", "--mdoe", "auto"], "--mode"),
    (["plan", str(RS010N), "--points", "1,2", "--mode", "atuo"], "'auto'"),
    (["plna", "x"], "'plan'"),
    (["grid", str(RS010N), "--jsn"], "--json"),
    (["export", "plan.json", "--fromat", "urscript"], "--format"),
])
def test_a_typo_gets_a_suggestion(argv, hint, capsys) -> None:
    code, out, err = run(capsys, *argv)
    one_line_error(code, out, err, f"did you mean {hint}?")
    if argv[0] != "plna":
        assert err.startswith(f"antpath {argv[0]}: error"), err


# ----------------------------------------------------------------------------- 10: start-up

HEAVY = ("trimesh", "numba", "fastapi", "distributed", "dask", "matplotlib", "scipy",
         "uvicorn", "mcap", "fcl")


@pytest.mark.parametrize("argv", [["--help"], ["plan", "--help"], ["grid", "--help"],
                                  ["plan", "x.json", "--seed", "-1"]])
def test_help_and_argument_errors_import_no_heavy_module(argv) -> None:
    code = ("import sys\nfrom antpath.service.cli.main import main\n"
            f"rc = main({argv!r})\n"
            f"print(sorted(m for m in {HEAVY!r} if m in sys.modules), rc)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT, timeout=120)
    assert proc.stdout.strip().splitlines()[-1].startswith("[] "), proc.stdout + proc.stderr


def test_a_scene_of_shapes_reads_without_trimesh() -> None:
    code = ("import sys\nfrom antpath.service.storage.scenefile import load_scene_file\n"
            f"load_scene_file({str(RS010N)!r})\nprint('trimesh' in sys.modules)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT, timeout=120)
    assert proc.stdout.strip() == "False", proc.stdout + proc.stderr


# ----------------------------------------------------------------------------- 11: floats


def test_the_pre_txt_writes_shortest_round_trip_floats(tmp_path, capsys) -> None:
    doc = {"workspace": {"min": [0, 0, 0], "max": [0.3, 0.3, 0.3]}, "pitch": 0.1,
           "tool": {"sphere": 0.01}}
    scene = str(scene_file(tmp_path, doc))
    code, _, err = run(capsys, "grid", scene, "--txt", str(tmp_path / "pre.txt"))
    assert code == 0, err
    text = (tmp_path / "pre.txt").read_text()
    assert "0.29999999999999999" not in text and "\n4 0.3 0.0 0.0\n" in text, text[:400]
    section = text[text.index("\nnodes2 "):text.index("\nobs ")].splitlines()[2:]
    for line in section:  # every float in its shortest round-trip form
        for tok in line.split()[1:]:
            assert repr(float(tok)) == tok, line
    from antpath.geometry.grid import build_grid, read_pre_txt
    from antpath.service.storage.scenefile import load_scene_file

    with open(tmp_path / "pre.txt", encoding="ascii") as f:
        back = read_pre_txt(f)
    grid = build_grid(load_scene_file(scene))
    np.testing.assert_array_equal(back.points, grid.points)
    np.testing.assert_array_equal(back.S, grid.S)


def test_pitch_for_people_is_what_the_user_typed() -> None:
    from antpath.service.artifacts.text import pitch_as_given

    computed = [0.025, 0.024999999999999998, 0.025000000000000001]
    assert pitch_as_given(computed, {"pitch": 0.025}) == [0.025, 0.025, 0.025]
    # with cells, the pitch is what the cells give, in the shortest form that round-trips
    assert pitch_as_given([0.1 + 0.2, 0.5, 0.5], {"cells": [3, 2, 2]}) == [0.1 + 0.2, 0.5, 0.5]
    # a pitch the grid could not keep (the extent is no multiple of it) is not claimed
    assert pitch_as_given([0.0333, 0.025, 0.025], {"pitch": 0.025}) == [0.0333, 0.025, 0.025]


def test_the_api_returns_the_pitch_as_typed(tmp_path) -> None:
    from fastapi.testclient import TestClient

    from antpath.service.server.app import create_app

    # 1.4 / 28 = 0.049999999999999996 in float64: the y axis of a pitch typed as 0.05
    doc = {"workspace": {"min": [0.3, -0.7, 0.0], "max": [1.3, 0.7, 1.0]}, "pitch": 0.05,
           "tool": {"sphere": 0.03}}
    with TestClient(create_app(tmp_path / "data", workers=1)) as client:
        r = client.post("/scenes", json=doc)
        assert r.status_code == 201, r.text
        assert r.json()["pitch"] == [0.05, 0.05, 0.05]
        assert '"pitch":[0.05,0.05,0.05]' in r.text.replace(" ", "")


# ----------------------------------------------------------------------------- 12: reprs


def test_short_reprs() -> None:
    planner = antpath.Planner(RS010N)
    report = planner.plan([(0.425, -0.325, 0.325), (0.925, -0.325, 0.275)], seed=1,
                          params={"colonies": 2, "ants": 3})
    for obj, words in ((report, ("order 1->2", "length", "gap", "clearance", "seconds")),
                       (planner.grid, ("cells", "free", "connectivity 26", "pitch 0.05")),
                       (planner.scene, ("cells", "pitch 0.05", "sphere", "obstacles"))):
        text = repr(obj)
        assert len(text) < 300 and "\n" not in text and "array" not in text, text
        for w in words:
            assert w in text, text


# ----------------------------------------------------------------------------- 13: server


def test_serve_logs_the_workbench_url(tmp_path) -> None:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    import queue
    import threading

    proc = subprocess.Popen([sys.executable, "-m", "antpath.service.cli.main", "serve", "--port",
                             str(port), "--data", str(tmp_path / "data"), "--workers", "1"],
                            stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True,
                            cwd=ROOT)
    lines: queue.Queue[str] = queue.Queue()

    def read() -> None:
        assert proc.stderr is not None
        for line in proc.stderr:
            lines.put(line)

    threading.Thread(target=read, daemon=True).start()
    seen: list[str] = []
    try:
        # the server's log until a few lines after it listens (or two minutes, whichever first)
        after = None
        while after is None or len(seen) < after + 3:
            try:
                seen.append(lines.get(timeout=120 if after is None else 5))
            except queue.Empty:
                break
            if after is None and ("Uvicorn running" in seen[-1] or "Traceback" in seen[-1]):
                after = len(seen)
            if "workbench" in seen[-1]:
                break
    finally:
        proc.terminate()
        proc.wait(timeout=60)
    assert any(f"http://127.0.0.1:{port}/" in ln and "workbench" in ln for ln in seen), seen


def test_workbench_url_for_people() -> None:
    from antpath.service.cli.commands.serve import workbench_url

    assert workbench_url("0.0.0.0", 8000) == "http://localhost:8000/"
    assert workbench_url("::1", 80) == "http://[::1]:80/"


# ----------------------------------------------------------------------------- 16, 17: docs


def test_sweep_warns_when_the_preset_measures_nothing(in_tmp, capsys) -> None:
    code, out, err = run(capsys, "sweep", str(PAPER75), "--points", "1,50", "--vary",
                         "w1=1,2", "--seeds", "1", "--workers", "1", "--quiet")
    assert code == 0, err
    assert "warning" in err and "measures nothing" in err and "--preset paper" in err
    code, out, err = run(capsys, "sweep", str(PAPER75), "--points", "1,50", "--vary",
                         "w1=1,2", "--seeds", "1", "--workers", "1", "--quiet", "--preset",
                         "paper", "--colonies", "3", "--ants", "4")
    assert code == 0 and "warning" not in err, err


def _readme_cli() -> str:
    text = (ROOT / "README.md").read_text()
    return text[text.index("## CLI"):text.index("## API in brief")]


def test_readme_sweep_example_uses_the_paper_preset() -> None:
    [line] = [ln for ln in _readme_cli().splitlines() if "antpath sweep SCENE" in ln]
    assert "--preset paper" in line


def test_readme_cli_wording() -> None:
    cli = _readme_cli()
    assert "neither writes nothing" not in cli
    assert "[--out grid.npz]" not in cli
    assert "<scene>" in cli and "hash" in cli[cli.index("<scene>") - 400:
                                               cli.index("<scene>") + 400]
