"""The committed program samples are what the code writes (``make docs`` regenerates them).

docs/programs.md's samples and the goldens in tests/data/programs/ once showed a 9-move plan
from before the taut stage while the demo wrote 82 moves; now they are generated, and this
test fails as soon as the planner or a dialect writes something else.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from antpath.service.artifacts import docs_gen
from antpath.service.artifacts.programs import FORMATS
from antpath.service.cli.commands.demo import RUNS

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def expected() -> dict[Path, str]:
    return docs_gen.expected_files(ROOT)


def test_committed_samples_are_what_the_code_writes(expected: dict[Path, str]) -> None:
    stale = [str(rel) for rel, text in expected.items()
             if (ROOT / rel).read_text(encoding="utf-8") != text]
    assert stale == [], f"{stale} differ from what the code writes: run `make docs`"


def test_the_golden_plan_is_the_demos_manual_plan(expected: dict[Path, str]) -> None:
    plan = json.loads(expected[docs_gen.GOLDEN / "rs010n-manual.json"])
    (run,) = [r for r in RUNS if r.key == "rs010n-manual"]
    assert plan["seed"] == run.request.seed and plan["mode"] == "manual"
    assert np.allclose([plan["waypoints"][0], plan["waypoints"][-1]],
                       [run.request.waypoints[0], run.request.waypoints[-1]], atol=1e-12)
    assert not any(k == "seconds" or k.endswith("_seconds") for k in plan)
    moves = len(plan["waypoints"])
    kuka = expected[docs_gen.GOLDEN / "rs010n-manual.src"]
    assert f"; {moves} moves" in kuka and kuka.count("\n  LIN ") == moves


def test_every_dialect_has_a_sample_in_the_docs(expected: dict[Path, str]) -> None:
    md = expected[docs_gen.PROGRAMS_MD]
    moves = len(json.loads(expected[docs_gen.GOLDEN / "rs010n-manual.json"])["waypoints"])
    for fmt in FORMATS:
        block = re.search(rf"<!-- sample: {fmt} -->\n```\n(.*?)\n```\n<!-- end sample -->",
                          md, re.S)
        assert block, fmt
        sample = block.group(1)
        program = expected[docs_gen.GOLDEN / f"rs010n-manual.{docs_gen.EXT[fmt]}"]
        shown = [line for line in sample.split("\n") if line.strip() not in ("", "...")]
        assert all(line in program.split("\n") for line in shown), fmt  # an excerpt, verbatim
        assert len([s for s in shown if re.match(docs_gen.MOVE[fmt], s)]) == 2, fmt
    assert f"{moves} moves" in md


def test_an_unknown_or_missing_sample_is_refused() -> None:
    programs = {fmt: "x\n" for fmt in FORMATS}
    with pytest.raises(ValueError, match="gcode"):
        docs_gen.update_programs_md("<!-- sample: gcode -->\n<!-- end sample -->", programs)
    with pytest.raises(ValueError, match="no <!-- sample"):
        docs_gen.update_programs_md("nothing here", programs)


def test_check_mode_reports_a_stale_file(tmp_path: Path, capsys, expected) -> None:
    for rel, text in expected.items():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(text, encoding="utf-8")
    assert docs_gen.main(["--check", "--root", str(tmp_path)]) == 0
    src = tmp_path / docs_gen.GOLDEN / "rs010n-manual.src"
    src.write_text(src.read_text().replace("LIN", "PTP", 1))
    assert docs_gen.main(["--check", "--root", str(tmp_path)]) == 1
    assert "rs010n-manual.src differs" in capsys.readouterr().out
    assert docs_gen.main(["--root", str(tmp_path)]) == 0
    assert src.read_text() == expected[docs_gen.GOLDEN / "rs010n-manual.src"]
