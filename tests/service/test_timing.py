"""Timing without a robot (issue 25): a trapezoidal profile between stops, in the result
and in the programs' per-move speeds."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import antpath
from antpath.geometry.errors import AntpathError
from antpath.service.artifacts.programs import ProgramOptions, render
from antpath.service.artifacts.programs.common import prepare
from antpath.service.cli.main import main
from antpath.service.execution.timing import blended, trapezoid_times
from tests.service.program_readers import read

ROOT = Path(__file__).resolve().parents[2]
RS010N = ROOT / "service" / "examples" / "rs010n.json"
TARGETS = ((0.425, -0.325, 0.325), (0.925, -0.325, 0.275), (0.875, 0.475, 0.375))


def trapezoid(length: float, v: float, a: float) -> float:
    """The time of one stop-to-stop run, written out."""
    if length >= v * v / a:
        return length / v + v / a
    return 2.0 * math.sqrt(length / a)


@pytest.mark.parametrize("length", [0.001, 0.05, 0.3, 2.0])
def test_one_run_is_the_textbook_trapezoid(length: float) -> None:
    # a run of three collinear segments, stopping only at its ends
    xyz = np.array([[0.0, 0, 0], [length / 4, 0, 0], [3 * length / 4, 0, 0], [length, 0, 0]])
    stops = np.array([True, False, False, True])
    t = trapezoid_times(xyz, stops, speed=0.25, acceleration=1.5)
    assert t.cycle_time_s == pytest.approx(trapezoid(length, 0.25, 1.5), rel=1e-12)
    assert t.stops.tolist() == [0, 3] and (t.segment_times_s > 0).all()
    # symmetric profile: the first and the last quarter take as long
    assert t.segment_times_s[0] == pytest.approx(t.segment_times_s[2], rel=1e-9)
    every = trapezoid_times(xyz, np.ones(4, bool), speed=0.25, acceleration=1.5)
    assert every.cycle_time_s == pytest.approx(
        2 * trapezoid(length / 4, 0.25, 1.5) + trapezoid(length / 2, 0.25, 1.5), rel=1e-12)
    assert every.cycle_time_s > t.cycle_time_s  # stopping costs time


def test_blends_only_where_the_clearance_beyond_the_margin_fits() -> None:
    xyz = np.array([[0.0, 0, 0], [1.0, 0, 0], [1.0, 1, 0], [2.0, 1, 0], [2.0, 2, 0]])
    clearance = np.array([0.5, 0.0105, 0.0115, np.nan, 0.5])
    targets = np.array([True, False, False, False, True])
    go = blended(xyz, clearance, targets, margin=0.01, minimum=0.001)
    assert go.tolist() == [False, False, True, False, False]
    targets[2] = True
    assert not blended(xyz, clearance, targets, margin=0.01, minimum=0.001).any()


@pytest.fixture(scope="module")
def timed() -> dict:
    planner = antpath.Planner(RS010N)
    report = planner.plan(TARGETS, seed=3, tool_speed=0.25, tool_acceleration=1.0)
    return dict(report.to_doc())


def test_the_plan_reports_its_timing(timed: dict) -> None:
    timing = timed["timing"]
    xyz = np.asarray(timed["waypoints"])
    assert len(timing["segment_times_s"]) == len(xyz) - 1
    assert timing["cycle_time_s"] == pytest.approx(sum(timing["segment_times_s"]))
    assert timing["cycle_time_s"] > timed["length"] / 0.25  # never faster than the limit
    stops = timing["stops"]
    assert stops[0] == 0 and stops[-1] == len(xyz) - 1
    for target in TARGETS:  # every target is a stop
        k = next(i for i, p in enumerate(timed["waypoints"]) if p == list(target))
        assert k in stops
    # each run between two stops is one trapezoid over its length
    seg = np.linalg.norm(np.diff(xyz, axis=0), axis=1)
    t = np.asarray(timing["segment_times_s"])
    for s, e in zip(stops[:-1], stops[1:], strict=True):
        assert t[s:e].sum() == pytest.approx(trapezoid(seg[s:e].sum(), 0.25, 1.0), rel=1e-9)


def test_programs_take_their_speeds_from_the_timing(timed: dict) -> None:
    motion = prepare(timed, ProgramOptions(speed=200.0))
    speeds = [m.speed for m in motion.moves[1:]]
    assert all(s is not None and 0 < s <= 200.0 for s in speeds)
    assert max(speeds) == 200.0  # the user's speed stays a cap (0.25 m/s planned)
    slow = prepare(timed, ProgramOptions(speed=2000.0))
    assert max(m.speed for m in slow.moves[1:]) == pytest.approx(250.0, rel=1e-6)
    for fmt in ("kawasaki-as", "kuka-krl", "abb-rapid", "fanuc-tp", "urscript"):
        files = render(timed, fmt, ProgramOptions(speed=2000.0))
        got = read(fmt, [f.text for f in files])
        np.testing.assert_allclose([r.position for r in got],
                                   np.asarray(timed["waypoints"]) * 1000.0, atol=1e-3)
        if fmt != "fanuc-tp":  # Fanuc's header is two short lines; its speeds are per line
            assert "per-move speeds from the plan's timing" in files[0].text


@pytest.mark.parametrize(("options", "field"), [
    ({"tool_speed": 0.0, "tool_acceleration": 1.0}, "tool_speed"),
    ({"tool_speed": 0.2, "tool_acceleration": -1.0}, "tool_acceleration"),
    ({"tool_speed": 0.2}, "tool_acceleration"),
    ({"move_tolerance": 0.0}, "move_tolerance"),
])
def test_bad_timing_input_names_the_field(options: dict, field: str) -> None:
    planner = antpath.Planner(RS010N)
    with pytest.raises(AntpathError) as e:
        planner.plan(TARGETS, seed=3, **options)
    assert e.value.field == field and "\n" not in str(e.value)


@pytest.mark.parametrize("flag", ["--tool-speed", "--tool-acceleration", "--move-tolerance",
                                  "--trajectory"])
def test_cli_bad_numbers_are_one_line(flag: str, capsys: pytest.CaptureFixture[str]) -> None:
    wp = ";".join(",".join(str(c) for c in t) for t in TARGETS)
    for value in ("0", "-1", "nan", "fast"):
        code = main(["plan", str(RS010N), "--waypoints", wp, f"{flag}={value}"])
        out, err = capsys.readouterr()
        assert code == 2 and out == "" and len(err.strip().splitlines()) == 1, err
        assert flag in err


def test_cli_timing_in_the_json(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    wp = ";".join(",".join(str(c) for c in t) for t in TARGETS)
    code = main(["plan", str(RS010N), "--waypoints", wp, "--seed", "3", "--json",
                 "--tool-speed", "0.25", "--tool-acceleration", "1"])
    out, err = capsys.readouterr()
    assert code == 0, err
    doc = json.loads(out)
    assert doc["timing"]["cycle_time_s"] > 0 and doc["units"] == "m"
