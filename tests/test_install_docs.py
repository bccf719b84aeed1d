"""The docs install antpath the way it can be installed: from a clone or a built wheel.

antpath is not on the package index, so ``pip install antpath`` fails for a stranger (it
would even install someone else's package if the name were ever taken).
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def test_no_doc_installs_antpath_from_the_index() -> None:
    bad = [f"{p.relative_to(ROOT)}:{i}: {line.strip()}"
           for p in DOCS for i, line in enumerate(p.read_text().splitlines(), 1)
           if re.search(r"pip install\s+(-U\s+|--upgrade\s+)?antpath\b(?![-\w./*])", line)]
    assert bad == []


def test_the_install_pages_say_how_to_install_from_a_clone_or_a_wheel() -> None:
    for name in ("docs/python.md", "docs/scale.md", "README.md"):
        text = (ROOT / name).read_text()
        assert "python -m build" in text and "dist/antpath-" in text, name  # a wheel
        if name != "docs/scale.md":  # a cluster installs one wheel everywhere
            assert re.search(r"pip install (-c constraints\.txt )?(-e )?\.", text), name
