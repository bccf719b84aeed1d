"""Start-up of the command line: ``antpath --help``, ``antpath plan --help``, an argument error
and ``antpath grid`` on a 2x2x2 scene, each a fresh process, against ``python -c "import numpy"``
measured in the same run (the anchor: the least any numpy program costs).

Targets (issue "What a new user still trips over", item 10): both helps within 3x the anchor's
wall time; the small grid within 1 s of CPU (user + system of the process).

Runs alone: ``python -m bench.bench_startup [--runs N]``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench.common import Section, fmt_s, median, ratio, table

ROOT = Path(__file__).resolve().parents[1]

#: A 2x2x2 scene with one box: the smallest grid a user builds.
TINY_SCENE = {"workspace": {"min": [0, 0, 0], "max": [1, 1, 1]}, "cells": [2, 2, 2],
              "tool": {"sphere": 0.1},
              "obstacles": [{"box": {"min": [0.1, 0.1, 0.1], "max": [0.3, 0.3, 0.3]}}]}


def _cli(*argv: str) -> list[str]:
    """The process the ``antpath`` console script runs (its entry point, nothing more)."""
    return [sys.executable, "-c",
            "import sys; from antpath.service.cli.main import main; "
            f"sys.exit(main({list(argv)!r}))"]


def measure(cmd: list[str]) -> tuple[float, float, int]:
    """Wall seconds, CPU seconds (user + system) and exit code of one fresh process."""
    t = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t
    proc.returncode = os.waitstatus_to_exitcode(status)
    return wall, usage.ru_utime + usage.ru_stime, proc.returncode


def commands(scene: Path) -> dict[str, list[str]]:
    return {
        'python -c "import numpy" (anchor)': [sys.executable, "-c", "import numpy"],
        "antpath --help": _cli("--help"),
        "antpath plan --help": _cli("plan", "--help"),
        "antpath plan SCENE --seed -1 (argument error)": _cli("plan", str(scene), "--points",
                                                              "1,2", "--seed", "-1"),
        "antpath grid SCENE (2x2x2 cells)": _cli("grid", str(scene)),
    }


def run(*, quick: bool = False, runs: int = 7) -> Section:
    """The ``startup`` section: medians of ``runs`` rounds, the commands interleaved."""
    runs = 3 if quick else max(runs, 7)
    sec = Section("startup", "Start-up of the command line")
    with tempfile.TemporaryDirectory() as tmp:
        scene = Path(tmp) / "tiny.json"
        scene.write_text(json.dumps(TINY_SCENE))
        cmds = commands(scene)
        for cmd in cmds.values():  # once each, unmeasured: the numba cache and the OS's
            measure(cmd)
        walls: dict[str, list[float]] = {k: [] for k in cmds}
        cpus: dict[str, list[float]] = {k: [] for k in cmds}
        codes: dict[str, int] = {}
        for _ in range(runs):
            for name, cmd in cmds.items():  # interleaved: every command sees the same load
                wall, cpu, code = measure(cmd)
                walls[name].append(wall)
                cpus[name].append(cpu)
                codes[name] = code
    anchor = next(iter(cmds))
    a_wall, a_cpu = median(walls[anchor]), median(cpus[anchor])
    rows = [[name, codes[name], fmt_s(median(walls[name])), fmt_s(median(cpus[name])),
             f"{ratio(median(walls[name]), a_wall):.2f}",
             f"{ratio(median(cpus[name]), a_cpu):.2f}"] for name in cmds]
    sec.add("Each command a fresh process, as the `antpath` console script runs it; the five "
            f"commands interleaved, {runs} rounds after one unmeasured round; medians. CPU = "
            "user + system time of the process (`os.wait4`). The anchor is the cost of "
            "starting Python and importing numpy, in the same run.\n\n" +
            table(["command", "exit", "wall", "CPU", "wall / anchor", "CPU / anchor"], rows))
    for name in ("antpath --help", "antpath plan --help"):
        r = ratio(median(walls[name]), a_wall)
        sec.target(f"`{name}` within 3x `python -c \"import numpy\"` (wall)", r <= 3.0,
                   f"{fmt_s(median(walls[name]))} = {r:.2f}x {fmt_s(a_wall)}")
    grid = "antpath grid SCENE (2x2x2 cells)"
    cpu = median(cpus[grid])
    sec.target("`antpath grid` on a 2x2x2 scene within 1 s of CPU", cpu <= 1.0,
               f"{cpu:.2f} s CPU ({fmt_s(median(walls[grid]))} wall)")
    return sec


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.bench_startup")
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args(argv)
    sec = run(quick=a.quick, runs=a.runs)
    print(sec.markdown())
    for what, met, fig in sec.targets:
        print(f"target: {what}: {'met' if met else 'NOT met'} ({fig})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
