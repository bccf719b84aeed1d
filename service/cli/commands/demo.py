"""``antpath demo``: the paper's experiments re-created, from the repository alone.

Runs, with fixed seeds: the Kawasaki RS010N box workspace with three obstacles and four
targets (the paper's section 3 and Figure 11; ``examples/rs010n.json``) in manual and auto
mode, a scene with real KHI CAD meshes (``examples/workcell.json``), the RS013N arm placed
before the cart with eight targets, planned for the arm too (``examples/rs013n.json``,
issue 24), and the paper's own
75-point space (``examples/paper75.json``, points 1, 50, 5, 25, preset paper; Figure 8) in
both modes. Prints a table of waypoints and lengths with the gap to the grid optimum and
writes the waypoint txt files, the MCAP recordings and the pictures into ``--out``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, TextIO

from antpath.request import PlanRequest
from antpath.service.artifacts.text import order_text
from antpath.service.cli.commands.outputs import check_folder
from antpath.service.cli.commands.plan import write_waypoints_txt
from antpath.service.storage.resources import data_dir

EXAMPLES = data_dir("examples")

#: Four targets in the RS010N workspace (cell centres), each leg blocked by one obstacle:
#: the box between 1 and 2, the cylinder between 2 and 3, the sphere between 3 and 4.
RS010N_TARGETS = ((0.425, -0.325, 0.325), (0.925, -0.325, 0.275), (0.875, 0.475, 0.375),
                  (1.225, -0.275, 0.575))
#: Three targets in the KHI work cell: either side of the cart (the leg has to go over or
#: round it), then over the RS007N base.
WORKCELL_TARGETS = ((-0.4125, 0.0125, 0.1125), (0.4125, 0.0125, 0.1125),
                    (0.3625, -0.3875, 0.2875))
#: Eight targets for the RS013N placed before the cart (``examples/rs013n.json``, the
#: paper's Figure 11 with a real arm): the cart's top corners, beyond it, beside the RS007N
#: base, in front and above; the tool points down, its spin free.
RS013N_TARGETS = ((-0.2, -0.05, 0.35), (0.2, -0.05, 0.35), (0.2, 0.25, 0.35),
                  (-0.2, 0.25, 0.35), (0.0, 0.45, 0.2), (0.4, 0.0, 0.15),
                  (-0.15, -0.35, 0.2), (0.0, 0.1, 0.55))


@dataclass(frozen=True)
class DemoRun:
    """One plan of the demo; ``key`` names its files (``{key}-waypoints.txt`` ...)."""

    key: str
    scene: str
    title: str
    request: PlanRequest
    #: length unit of the pictures (the example's own; unitless for the paper's space)
    units: str = ""

    @property
    def scene_key(self) -> str:
        """The key without its mode suffix: the prefix of the scene's pictures."""
        return self.key.rsplit("-", 1)[0]


RUNS: tuple[DemoRun, ...] = (
    DemoRun("rs010n-manual", "rs010n.json", "RS010N reach, three obstacles (paper section 3)",
            PlanRequest(waypoints=RS010N_TARGETS, mode="manual", preset="default", seed=11),
            units="m"),
    DemoRun("rs010n-auto", "rs010n.json", "RS010N reach, three obstacles (paper section 3)",
            PlanRequest(waypoints=RS010N_TARGETS, mode="auto", preset="default", seed=11),
            units="m"),
    DemoRun("workcell-manual", "workcell.json", "KHI work cell: cart and RS007N base (CAD)",
            PlanRequest(waypoints=WORKCELL_TARGETS, mode="manual", preset="default", seed=7),
            units="m"),
    DemoRun("rs013n-manual", "rs013n.json", "RS013N before the cart: the arm planned too",
            PlanRequest(waypoints=RS013N_TARGETS, mode="manual", preset="default", seed=5),
            units="m"),
    DemoRun("rs013n-auto", "rs013n.json", "RS013N before the cart: the arm planned too",
            PlanRequest(waypoints=RS013N_TARGETS, mode="auto", preset="default", seed=5),
            units="m"),
    DemoRun("paper75-manual", "paper75.json", "The paper's 75-point space (Figure 8a)",
            PlanRequest(points=(1, 50, 5, 25), mode="manual", preset="paper", seed=3)),
    DemoRun("paper75-auto", "paper75.json", "The paper's 75-point space (Figure 8b)",
            PlanRequest(points=(1, 50, 5, 25), mode="auto", preset="paper", seed=3)),
)

#: ``--quick`` (tests, a first look): few colonies and ants.
QUICK_PARAMS = {"colonies": 4, "ants": 6}


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``antpath demo`` subcommand and its options to ``sub``."""
    p = sub.add_parser("demo", help="re-create the paper's experiments: tables, pictures, "
                                    "recordings (under a minute)")
    p.add_argument("--out", default="antpath-demo",
                   help="folder for the txt files, recordings and pictures "
                        "(default ./antpath-demo)")
    p.add_argument("--quick", action="store_true",
                   help=f"a smoke run: {QUICK_PARAMS['colonies']} colonies of "
                        f"{QUICK_PARAMS['ants']} ants")
    p.add_argument("--no-plots", action="store_true", help="skip the pictures")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run the demo into ``--out``; the exit code (0)."""
    from antpath.service.execution.progress import want_progress

    check_folder(args.out, "--out")
    run_demo(Path(args.out), quick=args.quick, plots=not args.no_plots,
             progress=want_progress(args.quiet))
    return 0


def run_demo(out: Path, *, quick: bool = False, plots: bool = True, progress: bool = False,
             runs: tuple[DemoRun, ...] = RUNS, stdout: TextIO | None = None
             ) -> list[dict[str, Any]]:
    """Run the demo into ``out``; return one record per run (key, result, files).

    Also writes ``out/summary.json`` with the same records.
    """
    from tqdm import tqdm

    from antpath.geometry.collision import World
    from antpath.geometry.grid import build_grid
    from antpath.service.execution.planning import plan_report
    from antpath.service.execution.progress import ProgressBar
    from antpath.service.storage.scenefile import load_scene_file

    stdout = stdout if stdout is not None else sys.stdout
    t_start = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    scenes: dict[str, tuple[Any, Any, Any, float]] = {}
    records: list[dict[str, Any]] = []
    steps = len({r.scene for r in runs}) + len(runs) + (len(runs) if plots else 0)
    outer = tqdm(total=steps, desc="demo", unit="step", disable=not progress, file=sys.stderr,
                 dynamic_ncols=True, position=0)
    try:
        for item in runs:
            if item.scene not in scenes:
                outer.set_postfix_str(f"grid {item.scene}")
                t0 = time.perf_counter()
                scene = load_scene_file(EXAMPLES / item.scene)
                world = World(scene)
                grid = build_grid(scene, world=world)
                scenes[item.scene] = (scene, grid, world, time.perf_counter() - t0)
                outer.update(1)
            scene, grid, world, grid_seconds = scenes[item.scene]
            request = item.request
            if quick:
                request = replace(request, params={**dict(request.params), **QUICK_PARAMS})
            outer.set_postfix_str(f"plan {item.key}")
            bar = ProgressBar(enabled=progress)
            mcap_path = out / f"{item.key}.mcap"
            try:
                with open(mcap_path, "wb") as f:
                    result = plan_report(scene, grid, request, record=f, observer=bar,
                                         world=world).to_doc()
            finally:
                bar.close()
            outer.update(1)
            files = [mcap_path]
            txt = out / f"{item.key}-waypoints.txt"
            write_waypoints_txt(txt, result["waypoints"])
            files.append(txt)
            if plots:
                from antpath.service.artifacts import plots as plotting

                outer.set_postfix_str(f"pictures {item.key}")
                files += plotting.plot_result(scene, grid, result, out,
                                              prefix=f"{item.scene_key}-", title=item.title,
                                              units=item.units or None, world=world)
                outer.update(1)
            records.append({"key": item.key, "scene": item.scene, "title": item.title,
                            "request": request.to_doc(), "grid_seconds": grid_seconds,
                            "cells": list(grid.cells), "free": int(grid.obs.sum()),
                            "result": result, "files": [str(p) for p in files]})
    finally:
        outer.close()
    total = time.perf_counter() - t_start
    with open(out / "summary.json", "w", encoding="utf-8") as f:
        json.dump({"seconds": total, "runs": records}, f, indent=1, allow_nan=False)
    print_table(records, stdout)
    print(f"\n{len(records)} plans in {total:.1f} s; files in {out}/", file=stdout)
    return records


def _xyz(v: Any) -> str:
    return "(" + ", ".join(f"{float(c):.4g}" for c in v) + ")"


def print_table(records: list[dict[str, Any]], stdout: TextIO) -> None:
    """The demo's table: per run its legs (targets, lengths, gap) and totals."""
    head = (f"{'run':<16} {'leg':<6} {'from':<26} {'to':<26} {'length':>8} {'grid':>8} "
            f"{'optimum':>8} {'gap':>7}")
    print("(waypoints numbered from 1 in the order given; 'point N' = movement point N)",
          file=stdout)
    print(head, file=stdout)
    print("-" * len(head), file=stdout)
    for rec in records:
        result = rec["result"]
        pts = result["waypoints"]
        legs = result["legs"]
        # Each leg's ends are the first and last vertices of its stretch of the joined path.
        xyz_of: dict[int, list[float]] = {}
        from_req = rec["request"].get("waypoints")
        if from_req:
            xyz_of = {i: w for i, w in enumerate(from_req)}
        for leg in legs:
            a, b = int(leg["from"]), int(leg["to"])
            fa = _xyz(xyz_of[a]) if a in xyz_of else f"point {leg['points'][0]}"
            fb = _xyz(xyz_of[b]) if b in xyz_of else f"point {leg['points'][-1]}"
            print(f"{rec['key']:<16} {a + 1:>2}->{b + 1:<2} {fa:<26} {fb:<26} "
                  f"{leg['length']:>8.4g} {leg['grid_length']:>8.4g} {leg['optimum']:>8.4g} "
                  f"{100 * leg['gap']:>6.2f}%", file=stdout)
        opt = sum(leg["optimum"] for leg in legs)
        gap = result["grid_length"] / opt - 1 if opt > 0 else 0.0
        extra = ""
        if result.get("mode") == "auto":
            order = order_text(result["order"], closed=bool(result.get("closed")))
            extra = f"  order {order}"
            if result.get("optimal_order_length") is not None:
                extra += f" (Held-Karp {result['optimal_order_length']:.4g})"
        info = f"{len(pts)} path vertices, {result['seconds']:.2f} s"
        print(f"{'':<16} {'total':<6} {info:<53} {result['length']:>8.4g} "
              f"{result['grid_length']:>8.4g} {opt:>8.4g} {100 * gap:>6.2f}%{extra}",
              file=stdout)
