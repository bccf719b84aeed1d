"""The README's Python section exists and its example runs (it once vanished in a rewrap).

pytest runs the examples as a doctest (``README.md`` is in ``testpaths`` and matched by
``--doctest-glob``, as docs/python.md is); this file fails when the section, its examples or
that wiring is gone, so the doctest cannot silently collect nothing.
"""

from __future__ import annotations

import doctest
import re
import shlex
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"


def _section(text: str, title: str) -> str:
    match = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## |\Z)", text, re.M | re.S)
    assert match, f"README.md has no '## {title}' section"
    return match.group(1)


def test_readme_has_a_python_section_with_examples() -> None:
    body = _section(README.read_text(encoding="utf-8"), "Python")
    examples = doctest.DocTestParser().get_examples(body)
    sources = "".join(e.source for e in examples)
    assert len(examples) >= 5, "the README's Python section has no runnable example"
    for call in ("antpath.Planner(", ".plan(", "record=", "to_doc()"):
        assert call in sources, call
    assert "docs/python.md" in body  # the whole API is one link away
    assert "pip install" in body and "antpath is not on PyPI" in body


def test_the_readme_examples_are_collected_by_pytest() -> None:
    opts = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"]["ini_options"]
    assert "README.md" in opts["testpaths"]
    globs = [a.split("=", 1)[1] for a in shlex.split(opts["addopts"])
             if a.startswith("--doctest-glob=")]
    assert "README.md" in globs and "python.md" in globs

