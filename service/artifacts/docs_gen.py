"""Regenerate the robot program samples from the code: ``make docs``.

``python -m antpath.service.artifacts.docs_gen [--check] [--root DIR]`` plans the demo's
RS010N manual run (``antpath demo``'s request, seed included), and writes

* ``tests/data/programs/rs010n-manual.json``: its result document, wall-clock fields removed
  (:func:`antpath.service.artifacts.replay.strip_timings`), so the file changes only when the
  plan does;
* ``tests/data/programs/rs010n-manual.{pg,src,mod,ls,script}``: ``antpath export`` of it in
  every dialect with the default options (the golden files ``tests/service/test_programs.py``
  compares byte for byte);
* the samples in ``docs/programs.md`` between ``<!-- sample: FORMAT -->`` and
  ``<!-- end sample -->``: an excerpt of each golden program (its head, the first two moves and
  its end).

``--check`` writes nothing and exits 1 naming the files that differ from what the code writes
(``tests/service/test_programs_docs.py`` runs the same check). It works in a clone of the
repository (``--root``, default: the clone this module is in).
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = ["GOLDEN", "PLAN_NAME", "excerpt", "expected_files", "golden_plan", "main",
           "stale", "update_programs_md", "write"]

#: Where the golden files live, relative to the repository root.
GOLDEN = Path("tests") / "data" / "programs"
#: The plan they are made from: the demo run of this key.
PLAN_NAME = "rs010n-manual"
PROGRAMS_MD = Path("docs") / "programs.md"
EXT = {"kawasaki-as": "pg", "kuka-krl": "src", "abb-rapid": "mod", "fanuc-tp": "ls",
       "urscript": "script"}
#: A motion line of each dialect (the excerpt keeps the first two).
MOVE = {"kawasaki-as": r"^\s*[LJ]MOVE ", "kuka-krl": r"^\s*(LIN|PTP) ",
        "abb-rapid": r"^\s*Move[LJ] ", "fanuc-tp": r"^\s*\d+:[LJ] P\[",
        "urscript": r"^\s*move[lj]\("}
SAMPLE = re.compile(r"(<!-- sample: (?P<fmt>[\w-]+) -->\n)(?P<body>.*?)(<!-- end sample -->)",
                    re.S)


def default_root() -> Path:
    """The clone this module is in (``service/`` is one level below the root)."""
    return Path(__file__).resolve().parents[2]


def golden_plan() -> dict[str, Any]:
    """The demo's RS010N manual plan as a result document without wall-clock fields."""
    from antpath.geometry.collision import World
    from antpath.geometry.grid import build_grid
    from antpath.service.artifacts.replay import strip_timings
    from antpath.service.cli.commands.demo import EXAMPLES, RUNS
    from antpath.service.execution.planning import plan_report
    from antpath.service.storage.scenefile import load_scene_file

    (run,) = [r for r in RUNS if r.key == PLAN_NAME]
    scene = load_scene_file(EXAMPLES / run.scene)
    world = World(scene)
    doc = plan_report(scene, build_grid(scene, world=world), run.request, world=world).to_doc()
    return strip_timings(json.loads(json.dumps(doc)))  # type: ignore[no-any-return]


def excerpt(fmt: str, text: str) -> str:
    """The part of a program the docs show: its head up to the second move, ``...``, its end.

    Fanuc's ``/ATTR`` block is elided and its ``/POS`` section shown by its first position.
    """
    lines = text.rstrip("\n").split("\n")
    moves = [i for i, line in enumerate(lines) if re.match(MOVE[fmt], line)]
    if len(moves) < 3:
        return "\n".join(lines)
    indent = re.match(r"\s*", lines[moves[0]]).group(0)  # type: ignore[union-attr]
    if fmt == "fanuc-tp":
        mn, pos = lines.index("/MN"), lines.index("/POS")
        first_end = lines.index("};", pos)
        out = [lines[0], "...", *lines[mn:moves[1] + 1], f"{indent}...",
               *lines[pos:first_end + 1], "...", lines[-1]]
    else:
        out = [*lines[:moves[1] + 1], f"{indent}...", *lines[moves[-1] + 1:]]
    return "\n".join(out)


def update_programs_md(md: str, programs: dict[str, str]) -> str:
    """``md`` with every ``<!-- sample: FORMAT -->`` block replaced by that program's excerpt.

    Raises
    ------
    ValueError
        A sample names an unknown format, or a format has no sample block.
    """
    seen: set[str] = set()

    def sub(m: re.Match[str]) -> str:
        fmt = m.group("fmt")
        if fmt not in programs:
            raise ValueError(f"{PROGRAMS_MD}: sample of unknown format {fmt!r}")
        seen.add(fmt)
        return f"{m.group(1)}```\n{excerpt(fmt, programs[fmt])}\n```\n{m.group(4)}"

    out = SAMPLE.sub(sub, md)
    missing = sorted(set(programs) - seen)
    if missing:
        raise ValueError(f"{PROGRAMS_MD}: no <!-- sample: ... --> block for {missing}")
    return out


def expected_files(root: Path, plan: dict[str, Any] | None = None) -> dict[Path, str]:
    """Every generated file (relative to ``root``) with the text the code writes today."""
    from antpath.service.artifacts.programs import FORMATS, ProgramOptions, render

    plan = golden_plan() if plan is None else plan
    files: dict[Path, str] = {
        GOLDEN / f"{PLAN_NAME}.json": json.dumps(plan, indent=1, allow_nan=False) + "\n"}
    programs: dict[str, str] = {}
    for fmt in FORMATS:
        (program,) = render(plan, fmt, ProgramOptions(name=PLAN_NAME),
                            source=f"{PLAN_NAME}.json")
        programs[fmt] = program.text
        files[GOLDEN / f"{PLAN_NAME}.{EXT[fmt]}"] = program.text
    md = (root / PROGRAMS_MD).read_text(encoding="utf-8")
    files[PROGRAMS_MD] = update_programs_md(md, programs)
    return files


def stale(root: Path | None = None) -> list[str]:
    """The generated files under ``root`` whose committed text differs from the code's."""
    root = default_root() if root is None else root
    out = []
    for rel, text in expected_files(root).items():
        path = root / rel
        if not path.is_file() or path.read_text(encoding="utf-8") != text:
            out.append(str(rel))
    return out


def write(root: Path | None = None) -> list[str]:
    """Write every generated file under ``root``; return the ones that changed."""
    root = default_root() if root is None else root
    changed = []
    for rel, text in expected_files(root).items():
        path = root / rel
        if not path.is_file() or path.read_text(encoding="utf-8") != text:
            path.write_text(text, encoding="utf-8", newline="\n")
            changed.append(str(rel))
    return changed


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m antpath.service.artifacts.docs_gen [--check] [--root DIR]``."""
    p = argparse.ArgumentParser(prog="python -m antpath.service.artifacts.docs_gen",
                                description="regenerate the robot program goldens and the "
                                            "samples in docs/programs.md from the code")
    p.add_argument("--check", action="store_true",
                   help="write nothing; exit 1 if a committed file differs")
    p.add_argument("--root", type=Path, default=None,
                   help="the repository's root (default: the clone this module is in)")
    args = p.parse_args(argv)
    root = default_root() if args.root is None else args.root
    if not (root / PROGRAMS_MD).is_file():
        print(f"docs_gen: {root / PROGRAMS_MD} not found; run it in a clone (--root)",
              file=sys.stderr)
        return 2
    if args.check:
        bad = stale(root)
        for rel in bad:
            print(f"docs_gen: {rel} differs from what the code writes (run make docs)")
        return 1 if bad else 0
    for rel in write(root):
        print(f"docs_gen: wrote {rel}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
