"""``antpath export``: the CLI contract (files, stdout, recordings, one-line errors)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from antpath.service.artifacts.programs import FORMATS
from antpath.service.cli.main import main
from tests.helpers import DATA
from tests.service.program_readers import read

PLAN = DATA / "programs" / "rs010n-manual.json"
RS010N = Path(__file__).resolve().parents[2] / "service" / "examples" / "rs010n.json"
WAYPOINTS = np.asarray(json.loads(PLAN.read_text())["waypoints"]) * 1000.0


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    try:
        code = main(list(argv))
    except SystemExit as exc:  # argparse's own errors
        code = int(exc.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


def assert_user_error(code: int, out: str, err: str, *words: str) -> None:
    assert code == 2 and out == "", (code, out, err)
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in err, err


@pytest.mark.parametrize("fmt", FORMATS)
def test_export_to_stdout_reads_back(fmt: str, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(capsys, "export", str(PLAN), "--format", fmt)
    assert code == 0, err
    got = read(fmt, [out])
    assert np.max(np.linalg.norm([g.position for g in got] - WAYPOINTS, axis=1)) < 1e-3


def test_export_matches_the_golden_file(tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "prog.pg"
    code, stdout, err = run(capsys, "export", str(PLAN), "--format", "kawasaki-as",
                            "--out", str(out))
    assert code == 0 and str(out) in stdout, err
    assert out.read_text() == (DATA / "programs" / "rs010n-manual.pg").read_text()


@pytest.mark.parametrize("spaced", [True, False])
def test_negative_option_values(spaced: bool, capsys: pytest.CaptureFixture[str]) -> None:
    args = ["--orientation", "-10,170,-5", "--base", "-0.5,0.25,0,0,0,-90"]
    if not spaced:
        args = [f"{args[0]}={args[1]}", f"{args[2]}={args[3]}"]
    code, out, err = run(capsys, "export", str(PLAN), "--format", "kuka-krl", *args)
    assert code == 0, err
    first = read("kuka-krl", [out])[0]
    from scipy.spatial.transform import Rotation

    rb = Rotation.from_euler("xyz", [0, 0, -90], degrees=True)
    want = rb.inv().apply(WAYPOINTS[0] / 1000.0 - [-0.5, 0.25, 0]) * 1000.0
    assert np.linalg.norm(first.position - want) < 1e-3
    ori = rb.inv() * Rotation.from_euler("xyz", [-10, 170, -5], degrees=True)
    assert np.degrees((first.rotation.inv() * ori).magnitude()) < 1e-3


@pytest.mark.parametrize(("argv", "words"), [
    (["--format", "gcode"], ["format", "gcode"]),
    ([], ["--format"]),
    (["--format", "urscript", "--speed", "0"], ["--speed"]),
    (["--format", "urscript", "--speed", "fast"], ["--speed"]),
    (["--format", "urscript", "--blend", "-3"], ["--blend"]),
    (["--format", "urscript", "--blend", "1e9"], ["--blend"]),
    (["--format", "urscript", "--orientation", "1,2"], ["--orientation"]),
    (["--format", "urscript", "--base", "1,2,3"], ["--base"]),
    (["--format", "urscript", "--approach", "spline"], ["--approach"]),
    (["--format", "urscript", "--home", "0,0,0"], ["--home"]),
    (["--format", "urscript", "--orientation"], ["--orientation"]),
    (["--format", "urscript", "--bogus", "1"], ["--bogus"]),
    (["--format", "urscript", "extra.json"], ["extra.json"]),
])
def test_bad_options_are_one_line(argv: list[str], words: list[str],
                                  capsys: pytest.CaptureFixture[str]) -> None:
    assert_user_error(*run(capsys, "export", str(PLAN), *argv), *words)


def test_missing_and_bad_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert_user_error(*run(capsys, "export", str(tmp_path / "nope.json"), "--format",
                           "urscript"), "nope.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    assert_user_error(*run(capsys, "export", str(bad), "--format", "urscript"), "bad.json")
    running = tmp_path / "running.json"
    running.write_text(json.dumps({"status": "running", "result": None}))
    assert_user_error(*run(capsys, "export", str(running), "--format", "urscript"),
                      "running")
    damaged = tmp_path / "cut.mcap"
    damaged.write_bytes(b"\x89MCAP0\r\n\x01")
    assert_user_error(*run(capsys, "export", str(damaged), "--format", "urscript"),
                      "cut.mcap")
    assert_user_error(*run(capsys, "export"), "PLAN")


def test_paged_program_needs_out(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rng = np.random.default_rng(1)
    plan = tmp_path / "tour.json"
    plan.write_text(json.dumps({"waypoints": rng.uniform(0, 1, (10_500, 3)).tolist(),
                                "units": "m"}))
    assert_user_error(*run(capsys, "export", str(plan), "--format", "fanuc-tp"), "--out")
    code, out, err = run(capsys, "export", str(plan), "--format", "fanuc-tp", "--out",
                         str(tmp_path / "tour.ls"))
    assert code == 0, err
    assert (tmp_path / "tour.ls").exists() and (tmp_path / "TOUR_2.ls").exists()
    texts = [(tmp_path / "tour.ls").read_text(), (tmp_path / "TOUR_2.ls").read_text()]
    assert len(read("fanuc-tp", texts)) == 10_500


def test_export_converts_by_the_plans_units_and_refuses_a_unitless_plan(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    xyz = [[0.5, 0.25, 0.125], [0.75, 0.5, 0.25]]
    unitless = tmp_path / "plain.json"
    unitless.write_text(json.dumps({"waypoints": xyz}))
    assert_user_error(*run(capsys, "export", str(unitless), "--format", "kuka-krl"),
                      "--units", "no units")
    assert_user_error(*run(capsys, "export", str(unitless), "--format", "kuka-krl",
                           "--units", "cm"), "--units", '"m" or "mm"')
    for units, scale in (("m", 1000.0), ("mm", 1.0)):
        code, out, err = run(capsys, "export", str(unitless), "--format", "kuka-krl",
                             "--units", units)
        assert code == 0, err
        got = [r.position for r in read("kuka-krl", [out])]
        np.testing.assert_allclose(got, np.asarray(xyz) * scale, atol=1e-3)
        assert f"read as {units} (--units)" in out
        own = tmp_path / f"own-{units}.json"
        own.write_text(json.dumps({"waypoints": xyz, "units": units}))
        code, text, err = run(capsys, "export", str(own), "--format", "urscript")
        assert code == 0, err
        np.testing.assert_allclose([r.position for r in read("urscript", [text])],
                                   np.asarray(xyz) * scale, atol=1e-3)
        assert f"robot base frame, m (the plan's scene is in {units})" in text
        other = "mm" if units == "m" else "m"
        assert_user_error(*run(capsys, "export", str(own), "--format", "urscript",
                               "--units", other), "--units", "contradicts")


def test_plan_json_and_recording_export(tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    """``antpath plan --json`` output is a PLAN.json; its recording exports the same."""
    code, out, err = run(capsys, "plan", str(RS010N), "--waypoints",
                         "0.425,-0.325,0.325;0.925,-0.325,0.275", "--seed", "3",
                         "--colonies", "4", "--ants", "6", "--quiet", "--json",
                         "--out", str(tmp_path))
    assert code == 0, err
    plan = tmp_path / "plan.json"
    plan.write_text(out)
    result = json.loads(out)
    mcap = result["recording"]
    texts = {}
    for src in (str(plan), mcap):
        code, text, err = run(capsys, "export", src, "--format", "abb-rapid", "--name", "p")
        assert code == 0, err
        texts[src] = text
        got = read("abb-rapid", [text])
        assert np.max(np.linalg.norm([g.position for g in got]
                                     - np.asarray(result["waypoints"]) * 1000, axis=1)) < 1e-3
    a, b = texts.values()
    # the same program, but for the line naming its source file
    assert a.splitlines()[2:] == b.splitlines()[2:]
