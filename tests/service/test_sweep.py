"""``antpath sweep`` on a tiny grid: the CSV, one figure per variation, worker independence."""

import csv

import pytest

from antpath.service.cli.main import main
from antpath.service.errors import UserError
from antpath.service.execution.sweep import CSV_COLUMNS, parse_vary

SCENE = """{"workspace": {"min": [0, 0, 0], "max": [4, 4, 2]}, "cells": [4, 4, 2],
 "connectivity": "paper", "obstacles": [{"points": [6, 7]}]}"""


def _sweep(tmp_path, name, *extra):
    scene = tmp_path / "tiny.json"
    scene.write_text(SCENE)
    out = tmp_path / name
    code = main(["sweep", str(scene), "--points", "1,32", "--preset", "paper",
                 "--colonies", "7", "--ants", "5", "--vary", "w1=0.5,2",
                 "--vary", "w1=w2=w3=0.5,1,5", "--seeds", "3", "--out", str(out), "--quiet",
                 *extra])
    assert code == 0
    return out


def _rows(out):
    with open(out / "runs.csv", newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def one_worker(tmp_path_factory):
    return _sweep(tmp_path_factory.mktemp("sweep"), "w1", "--workers", "1")


def test_csv_rows_and_figures(one_worker):
    rows = _rows(one_worker)
    assert tuple(rows[0]) == CSV_COLUMNS
    # (2 + 3 values) x 3 seeds x 7 colonies
    assert len(rows) == 5 * 3 * 7
    assert {r["experiment"] for r in rows} == {"w1", "w1=w2=w3"}
    assert {r["seed"] for r in rows} == {"0", "1", "2"}
    assert {int(r["colony"]) for r in rows} == set(range(1, 8))
    for r in rows:
        assert not r["error"]
        best, so_far, opt = float(r["best_length"]), float(r["best_so_far"]), \
            float(r["optimum"])
        assert so_far <= best + 1e-12 and opt <= so_far + 1e-9
    assert (one_worker / "sweep-w1.png").stat().st_size > 0
    assert (one_worker / "sweep-w1-w2-w3.png").stat().st_size > 0
    assert (one_worker / "summary.csv").exists()


def test_same_numbers_with_two_workers(one_worker, tmp_path):
    two = _sweep(tmp_path, "w2", "--workers", "2")
    assert (two / "runs.csv").read_bytes() == (one_worker / "runs.csv").read_bytes()
    assert (two / "summary.csv").read_bytes() == (one_worker / "summary.csv").read_bytes()


def test_parse_vary():
    v = parse_vary("w1=w2=w3=0.5,1")
    assert v.names == ("w1", "w2", "w3") and v.values == (0.5, 1.0)
    assert v.label == "w1=w2=w3" and v.slug == "w1-w2-w3"
    assert parse_vary("colonies=10,20").params(10.0) == {"colonies": 10}
    for bad in ("w9=1", "w1=", "w1=a,b", "w1=w1=1", "ants=0.5"):
        with pytest.raises(UserError):
            parse_vary(bad)


def test_bad_value_is_one_line_error(tmp_path, capsys):
    scene = tmp_path / "tiny.json"
    scene.write_text(SCENE)
    code = main(["sweep", str(scene), "--points", "1,32", "--vary", "xi=0.5,1.5",
                 "--out", str(tmp_path / "o"), "--quiet"])
    assert code == 2
    err = capsys.readouterr().err
    assert "xi" in err and len(err.strip().splitlines()) == 1
