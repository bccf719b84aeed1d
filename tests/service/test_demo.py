"""``antpath demo --quick`` writes its txt files, recordings and pictures, reproducibly."""

import io
import json
import re

import numpy as np
import pytest

from antpath.service.cli.commands.demo import RUNS, run_demo
from antpath.service.cli.main import main


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo")
    buf = io.StringIO()
    records = run_demo(out, quick=True, stdout=buf)
    return out, records, buf.getvalue()


def test_demo_writes_every_file(demo):
    out, records, _ = demo
    assert [r["key"] for r in records] == [r.key for r in RUNS]
    names = {p.name for p in out.iterdir()}
    for run in RUNS:
        assert f"{run.key}-waypoints.txt" in names
        assert f"{run.key}.mcap" in names
        assert f"{run.scene_key}-space-{run.request.mode}.png" in names
        assert f"{run.scene_key}-ddiag-{run.request.mode}.png" in names
    assert "paper75-tspddiag.png" in names  # the paper's order colonies
    # Held-Karp solves the default preset's order exactly: no colonies, no tspDdiag
    assert "rs010n-tspddiag.png" not in names and "workcell-tspddiag.png" not in names
    for name in names:
        assert (out / name).stat().st_size > 0, name
    assert (out / "rs010n-space-manual.png").read_bytes().startswith(b"\x89PNG")
    assert (out / "rs010n-manual.mcap").read_bytes()[:8] == b"\x89MCAP0\r\n"


def test_waypoint_files_are_the_paths(demo):
    out, records, _ = demo
    for rec in records:
        rows = (out / f"{rec['key']}-waypoints.txt").read_text().split("\n")
        rows = [r.split() for r in rows if r.strip()]
        # fixed 9 decimals (docs/scene-format.md), within half a unit of the last place
        assert all(re.fullmatch(r"-?\d+\.\d{9}", v) for r in rows for v in r), rows[:3]
        got = np.array([[float(v) for v in r] for r in rows])
        assert got.shape == np.shape(rec["result"]["waypoints"])
        assert np.max(np.abs(got - np.asarray(rec["result"]["waypoints"]))) <= 5e-10


def test_table_and_summary(demo):
    out, records, text = demo
    assert "optimum" in text and "gap" in text
    for run in RUNS:
        assert run.key in text
    summary = json.loads((out / "summary.json").read_text())
    assert len(summary["runs"]) == len(RUNS)
    for rec in records:   # the demo's seeds are fixed and every plan is certified
        assert rec["result"]["seed"] == rec["request"]["seed"]
        assert rec["result"]["min_clearance"] is None or rec["result"]["min_clearance"] >= 0


def test_demo_is_reproducible(tmp_path):
    # Same seeds, same paths: rerun the cheapest scene without pictures.
    runs = tuple(r for r in RUNS if r.scene == "paper75.json")
    a = run_demo(tmp_path / "a", quick=True, plots=False, runs=runs, stdout=io.StringIO())
    b = run_demo(tmp_path / "b", quick=True, plots=False, runs=runs, stdout=io.StringIO())
    assert [r["result"]["waypoints"] for r in a] == [r["result"]["waypoints"] for r in b]
    assert [r["result"]["legs"] for r in a] == [r["result"]["legs"] for r in b]


def test_cli_registers_demo(tmp_path, capsys):
    assert main(["demo", "--help"]) == 0
    assert "--out" in capsys.readouterr().out
