"""What a new user meets on the command line: numeric options refused in one line, negative
waypoints, plain help, one numbering convention, rounded numbers, files only when asked."""

from __future__ import annotations

import argparse
import json
import os
import re
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from antpath.service.cli.main import build_parser, main

EXAMPLES = Path(__file__).resolve().parents[2] / "service" / "examples"
RS010N = EXAMPLES / "rs010n.json"
WORKCELL = EXAMPLES / "workcell.json"
WAYPOINTS = "0.42,-0.32,0.32;0.92,-0.32,0.27;0.87,0.47,0.37"
NEGATIVE = "-0.4125,0.0125,0.1125;0.4125,0.0125,0.1125"  # the workcell's: x < 0 first
FAST = ["--colonies", "3", "--ants", "5", "--quiet"]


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
    assert code == 2, err
    assert out == ""
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in err, err


PLAN = ["plan", str(RS010N), "--waypoints", WAYPOINTS]


@pytest.mark.parametrize(("argv", "words"), [
    ([*PLAN, "--seed", "-1"], ("--seed", "-1 is not in 0..")),
    ([*PLAN, "--seed", str(2**63)], ("--seed", "is not in 0..")),
    ([*PLAN, "--seed", "1.5"], ("--seed", "not a whole number")),
    ([*PLAN, "--colonies", "0"], ("--colonies", "got 0")),
    ([*PLAN, "--ants", "abc"], ("--ants", "'abc' is not a number")),
    ([*PLAN, "--ants", "-3"], ("--ants", "got -3")),
    ([*PLAN, "--rho", "2"], ("--rho", "got 2")),
    ([*PLAN, "--param", "rho=2"], ("--rho", "got 2")),
    ([*PLAN, "--param", "xi=nan"], ("--xi", "not a finite number")),
    ([*PLAN, "--tau0", "inf"], ("--tau0", "not a finite number")),
    ([*PLAN, "--param", "colonies=1.5"], ("--colonies", "1.5")),
    ([*PLAN, "--param", "alpha=-1"], ("--alpha", "got -1")),
    ([*PLAN, "--max-steps", "-1"], ("--max-steps",)),
    (["plan", str(RS010N), "--waypoints", "0.4,-0.3,inf;0.9,-0.3,0.3"], ("--waypoints",
                                                                         "not finite")),
    (["grid", str(RS010N), "--max-cells", "0"], ("--max-cells",)),
    (["serve", "--port", "70000"], ("--port", "70000 is not in 1..65535")),
    (["serve", "--workers", "0"], ("--workers",)),
    (["serve", "--max-upload", "-5"], ("--max-upload",)),
    (["sweep", "--paper", "--seeds", "0"], ("--seeds",)),
    (["sweep", "--paper", "--workers", "x"], ("--workers",)),
    (["plan", str(RS010N)], ("exactly one of --waypoints or --points",)),
    (["plan"], ("scene",)),
])
def test_every_numeric_option_is_refused_in_one_line(argv, words, in_tmp, capsys) -> None:
    one_line_error(*run(capsys, *argv), *words)
    assert list(in_tmp.iterdir()) == []  # nothing written, no ./antpath-runs/


def test_refused_seed_leaves_no_failed_recording(tmp_path, capsys) -> None:
    out = tmp_path / "out"
    one_line_error(*run(capsys, *PLAN, "--seed", "-1", "--out", str(out)), "--seed")
    assert not out.exists() or not list(out.iterdir())


@pytest.mark.parametrize("form", ["space", "equals"])
def test_negative_first_coordinate_as_the_readme_shows(form, in_tmp, capsys) -> None:
    wp = ["--waypoints", NEGATIVE] if form == "space" else [f"--waypoints={NEGATIVE}"]
    code, out, err = run(capsys, "plan", str(WORKCELL), *wp, "--seed", "2", "--json", *FAST)
    assert code == 0, err
    doc = json.loads(out)
    assert doc["waypoints"][0][0] == pytest.approx(-0.4125)
    # negative values work for the other options' own parsing too
    one_line_error(*run(capsys, "plan", str(WORKCELL), "--waypoints", NEGATIVE, "--seed",
                        "-7", *FAST), "--seed", "-7 is not in")


def _parsers() -> list[tuple[str, argparse.ArgumentParser]]:
    parser = build_parser()
    out = [("antpath", parser)]
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            out += sorted(action.choices.items())
    return out


@pytest.mark.parametrize(("name", "parser"), _parsers(), ids=lambda x: str(x)[:20])
def test_help_is_plain_and_every_option_is_described(name, parser) -> None:
    text = parser.format_help()
    for markup in ("``", ":mod:", ":func:", ":class:", ":data:"):
        assert markup not in text, (name, markup)
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            continue
        assert action.help and action.help.strip(), (name, action.dest)


def test_help_exits_0_and_describes_preset(capsys) -> None:
    assert main(["plan", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "--preset {paper,default,exact} solver settings" in text
    assert "1-based" in text


def test_table_numbers_waypoints_from_1_and_rounds(in_tmp, capsys) -> None:
    code, out, err = run(capsys, *PLAN, "--mode", "auto", "--seed", "4", *FAST)
    assert code == 0, err
    legs = re.findall(r"^\s+(\d+)->(\d+)\s", out, flags=re.M)
    assert legs and all(1 <= int(a) <= 3 and 1 <= int(b) <= 3 for a, b in legs), out
    order = re.search(r"^order (\S+)", out, flags=re.M)
    assert order and sorted(map(int, order.group(1).split("->"))) == [1, 2, 3], out
    assert "numbered from 1" in out
    clearance = re.search(r"min clearance (\S+)", out)
    # 4 significant digits (a taut path's clearance is tiny: 8.786e-08 is four of them)
    mantissa = clearance.group(1).split("e")[0] if clearance else ""
    assert clearance and len(mantissa.replace("0.", "").replace(".", "").lstrip("0")) <= 4, out
    for num in re.findall(r"-?\d+\.\d+", out):
        assert len(num.split(".")[1]) <= 7, num  # no 0.0008113904191288162 or ...00004
    assert list(in_tmp.iterdir()) == []  # a plan without --out/--record writes nothing


def test_json_keeps_0_based_indices_and_full_precision(in_tmp, capsys) -> None:
    code, out, _ = run(capsys, *PLAN, "--mode", "auto", "--seed", "4", "--json", *FAST)
    doc = json.loads(out)
    assert sorted(doc["order"]) == [0, 1, 2]
    assert {leg["from"] for leg in doc["legs"]} <= {0, 1, 2}
    assert "recording" not in doc
    assert list(in_tmp.iterdir()) == []


def test_record_and_out_write_where_asked(tmp_path, capsys) -> None:
    rec = tmp_path / "rec"
    code, out, _ = run(capsys, *PLAN, "--seed", "4", "--json", "--record", str(rec), *FAST)
    assert code == 0
    doc = json.loads(out)
    [mcap] = rec.glob("*.mcap")
    assert doc["recording"] == str(mcap) and not (rec / "waypoints.txt").exists()
    dest = tmp_path / "out"
    code, out, _ = run(capsys, *PLAN, "--seed", "4", "--json", "--out", str(dest), *FAST)
    doc = json.loads(out)
    assert len(list(dest.glob("*.mcap"))) == 1
    lines = (dest / "waypoints.txt").read_text().splitlines()
    assert all(re.fullmatch(r"-?\d+\.\d{9} -?\d+\.\d{9} -?\d+\.\d{9}", ln) for ln in lines)
    assert np.max(np.abs(np.array([[float(v) for v in ln.split()] for ln in lines])
                         - np.asarray(doc["waypoints"]))) <= 5e-10


def test_formats_module() -> None:
    from antpath.service.artifacts.text import coord, order_text, waypoint_lines

    assert coord(-0.29000000000000004) == "-0.290000000"
    assert coord(-1e-12) == "0.000000000"
    assert waypoint_lines([[0.1, -0.2, 0.3]], [7], csv=True) == \
        "x,y,z,point\n0.100000000,-0.200000000,0.300000000,7\n"
    assert order_text([0, 3, 2], closed=True) == "1->4->3->1"
