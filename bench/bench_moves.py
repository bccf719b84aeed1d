"""Moves and blends of the demo plans (issue 25): what a controller gets, before and after.

``python -m bench.bench_moves`` plans the demo's RS010N plans (manual and auto) and its work
cell plan with the demo's requests, twice in the same process: *before*, the taut path as
the taut stage leaves it (the move-reduction stage replaced by the identity), and *after*,
the planner as it is (:mod:`antpath.aco.moves`). Per plan: motion instructions (vertices),
segments under 1 mm and under 5 mm that do not end at a target, zero-length segments, the
Kawasaki AS program's corners with a written blend (AS's tightest is 1 mm) and their median,
the path length, what the fewer moves cost in length, the certified clearance beyond the
safety margin, and the planner's wall seconds.
"""

from __future__ import annotations

import contextlib
import sys
import time
from pathlib import Path
from typing import Any
from unittest import mock

import numpy as np

from bench.common import Section, machine, table

ROOT = Path(__file__).resolve().parents[1]
KEYS = ("rs010n-manual", "rs010n-auto", "workcell-manual")


def _identity(legs: Any, *args: Any, **kwargs: Any) -> list[Any]:
    from antpath.aco.moves import MovesLeg

    return [MovesLeg(np.asarray(leg, np.float64), 0) for leg in legs]


def _row(key: str, stage: str, doc: dict[str, Any], seconds: float) -> list[Any]:
    from antpath.service.artifacts.programs import ProgramOptions
    from antpath.service.artifacts.programs.common import prepare, target_mask
    from antpath.service.artifacts.programs.kawasaki_as import accuracy

    xyz = np.asarray(doc["waypoints"], np.float64)
    seg = np.linalg.norm(np.diff(xyz, axis=0), axis=1) * 1000.0
    targets = target_mask(doc, len(xyz))
    at_target = targets[:-1] | targets[1:]
    motion = prepare(doc, ProgramOptions())
    written = np.array([accuracy(m)[1] for m in motion.moves])
    big = written[written > 0]
    margin = float(doc["safety_margin"])
    beyond = (float(doc["min_clearance"]) - margin) * 1000.0
    return [key, stage, len(xyz), int(np.sum((seg < 1.0) & ~at_target)),
            int(np.sum((seg < 5.0) & ~at_target)), int(np.sum(seg == 0.0)), int(big.size),
            f"{float(np.median(big)) if big.size else 0.0:.1f}", f"{float(doc['length']):.4f}",
            f"{100 * float(doc.get('move_length_cost', 0.0)):.2f}", f"{beyond:.3f}",
            f"{seconds:.2f}"]


def rows() -> list[list[Any]]:
    import antpath
    from antpath.service.cli.commands.demo import RUNS

    out: list[list[Any]] = []
    planners: dict[str, Any] = {}
    for run in RUNS:
        if run.key not in KEYS:
            continue
        planner = planners.setdefault(run.scene, antpath.Planner(ROOT / "service" / "examples"
                                                                  / run.scene))
        req = run.request
        planner.plan(req.waypoints, mode=req.mode, preset=req.preset, seed=req.seed)  # warm
        for stage in ("before", "after"):
            patch = (mock.patch("antpath.aco.planner.fewest_moves", _identity)
                     if stage == "before" else contextlib.nullcontext())
            with patch:
                t0 = time.perf_counter()
                report = planner.plan(req.waypoints, mode=req.mode, preset=req.preset,
                                      seed=req.seed)
                seconds = time.perf_counter() - t0
            out.append(_row(run.key, stage, dict(report.to_doc()), seconds))
    return out


HEADERS = ["plan", "stage", "moves", "< 1 mm", "< 5 mm", "zero", "AS blends",
           "median blend mm", "length m", "length cost %", "clearance - margin mm",
           "seconds"]


def run(*, quick: bool = False, runs: int = 1) -> Section:
    """The ``moves`` section: the table and the issue's targets on the RS010N demo plans."""
    sec = Section("moves", "Few moves: what a controller gets (issue 25)")
    got = rows()
    sec.add("The demo's plans (`antpath demo`'s requests, the examples with `units: m` and "
            "their default 10 mm margin), planned twice in one process: *before*, the taut "
            "path as the taut stage leaves it (the move-reduction stage replaced by the "
            "identity); *after*, the planner (`antpath.aco.moves`, tolerance 0.5 %). Moves = "
            "motion instructions (vertices); `< 1 mm`, `< 5 mm`: segments that do not end at a "
            "target; AS blends: corners the Kawasaki AS program rounds (ACCURACY >= 1 mm, the "
            "safe blend beyond the margin, requested 10 mm); seconds: one plan, wall.\n\n"
            + table(HEADERS, got))
    after = [r for r in got if r[1] == "after" and str(r[0]).startswith("rs010n")]
    worst = max(int(r[2]) for r in after)
    sec.target("RS010N demo plans (manual and auto) <= 20 moves each", worst <= 20,
               ", ".join(f"{r[0]}: {r[2]}" for r in after))
    micro = sum(int(r[3]) for r in got if r[1] == "after")
    sec.target("no move under 1 mm unless it ends at a target (demo plans)", micro == 0,
               f"{micro} such segments")
    cost = max(float(r[9]) for r in got if r[1] == "after")
    sec.target("length within 0.5 % of the taut path", cost <= 0.5, f"worst {cost:.2f} %")
    return sec


def main() -> None:
    print(machine(), file=sys.stderr)
    print(table(HEADERS, rows()))


if __name__ == "__main__":
    main()
