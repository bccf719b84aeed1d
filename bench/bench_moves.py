"""Moves and blends of the demo plans (issue 25): what a controller gets.

``python -m bench.bench_moves`` plans the demo's RS010N plans (manual and auto, the demo's
requests) and prints, per plan: moves (segments), segments under 1 mm and under 5 mm (not
ending at a target), zero-length segments, the Kawasaki AS program's corners with a
blend of at least 1 mm (AS's tightest) and the median written blend, the path length and
the certified clearance.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from bench.common import machine, table

ROOT = Path(__file__).resolve().parents[1]


def rows() -> list[list[object]]:
    import antpath
    from antpath.service.artifacts.programs import ProgramOptions
    from antpath.service.artifacts.programs.common import prepare
    from antpath.service.cli.commands.demo import RUNS

    out: list[list[object]] = []
    for run in RUNS:
        if not run.key.startswith("rs010n"):
            continue
        planner = antpath.Planner(ROOT / "service" / "examples" / run.scene)
        req = run.request
        report = planner.plan(req.waypoints, mode=req.mode, preset=req.preset, seed=req.seed)
        doc = report.to_doc()
        xyz = np.asarray(doc["waypoints"])
        seg = np.linalg.norm(np.diff(xyz, axis=0), axis=1) * 1000.0
        targets = {tuple(t) for t in np.asarray(req.waypoints).tolist()}
        at_target = np.array([tuple(p) in targets for p in xyz[1:].tolist()])
        motion = prepare(doc, ProgramOptions(units="m") if "units" in
                         ProgramOptions.__dataclass_fields__ else ProgramOptions())
        blends = np.array([m.blend for m in motion.moves])
        big = blends[blends >= 1.0]
        out.append([run.key, len(seg), int(np.sum((seg < 1.0) & ~at_target)),
                    int(np.sum((seg < 5.0) & ~at_target)), int(np.sum(seg == 0.0)),
                    int(big.size), float(np.median(big)) if big.size else 0.0,
                    float(doc["length"]), float(doc["min_clearance"] or 0.0) * 1000.0])
    return out


def main() -> None:
    print(machine(), file=sys.stderr)
    print(table(["plan", "moves", "< 1 mm", "< 5 mm", "zero", "AS blends >= 1 mm",
                 "median blend mm", "length m", "min clearance mm"], rows()))


if __name__ == "__main__":
    main()
