"""``antpath tsp``: the JSON contract and one-line errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from antpath.aco.order import tsplib
from antpath.service.cli.main import main

DATA = Path(__file__).resolve().parents[1] / "data" / "tsplib"


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_json_tour_and_length(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(capsys, "tsp", str(DATA / "eil51-untidy.tsp"), "--seconds", "0.5",
                         "--seed", "3", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert set(doc) == {"name", "dimension", "tour", "length", "seconds"}
    assert doc["name"] == "eil51" and doc["dimension"] == 51
    assert sorted(doc["tour"]) == list(range(1, 52))
    m = tsplib.read(DATA / "eil51.tsp").matrix
    assert isinstance(doc["length"], int)
    assert doc["length"] == tsplib.tour_length(m, np.asarray(doc["tour"]) - 1)
    assert doc["length"] >= 426  # the proven optimum
    assert 0 < doc["seconds"] < 60


def test_summary_line(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "tsp", str(DATA / "berlin52.tsp"), "--seconds", "0.2")
    assert code == 0 and out.startswith("berlin52: 52 nodes (EUC_2D), tour length ")


@pytest.mark.parametrize("args,word", [
    (["/no/such/file.tsp"], "cannot read"),
    (["--seconds", "0", str(DATA / "berlin52.tsp")], "--seconds"),
    (["--seconds", "nan", str(DATA / "berlin52.tsp")], "--seconds"),
    (["--seed", "-1", str(DATA / "berlin52.tsp")], "--seed"),
    ([str(DATA / "README.md")], "cannot read"),
])
def test_errors_are_one_line_exit_2(capsys: pytest.CaptureFixture[str], args: list[str],
                                    word: str) -> None:
    code, out, err = run(capsys, "tsp", *args)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and word in err and err.startswith("antpath tsp: error:")
