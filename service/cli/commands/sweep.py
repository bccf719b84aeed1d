"""``antpath sweep``: vary solver parameters over seeded runs (the paper's Figures 12-15)."""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from antpath.request import PlanRequest
from antpath.service.cli.commands.demo import EXAMPLES
from antpath.service.cli.commands.outputs import check_folder
from antpath.service.cli.commands.plan import (
    add_request_arguments,
    add_scheduler_argument,
    blame_points,
    parse_params,
    targets_from_args,
    whole_number,
)
from antpath.service.errors import UserError
from antpath.service.execution.sweep import (
    PAPER_VALUES,
    SweepSpec,
    ValueSummary,
    paper_spec,
    parse_vary,
    run_sweep,
    runs_document,
    summarise,
    write_csv,
    write_figures,
    write_summary_csv,
)


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``antpath sweep`` subcommand and its options to ``sub``."""
    p = sub.add_parser("sweep", help="vary solver parameters over seeded runs: convergence "
                                     "figures and a CSV (paper Figures 12-15)")
    p.add_argument("scene", nargs="?", help="scene file (JSON or YAML); not with --paper")
    add_request_arguments(p)
    p.add_argument("--vary", action="append", default=[], metavar="NAME=V1,V2,...",
                   help="a parameter and its values, e.g. w1=0.25,0.5,1,2,5; a joint "
                        "variation sets several together: w1=w2=w3=0.5,1,2. Repeat for "
                        "more experiments (one at a time, the others at the base value)")
    p.add_argument("--seeds", type=whole_number(1, 100_000), default=5, metavar="N",
                   help="seeds per value (default 5)")
    p.add_argument("--workers", type=whole_number(1, 1024), default=None, metavar="N",
                   help="worker processes (default: one per CPU); results do not depend on it")
    add_scheduler_argument(p, what="run")
    p.add_argument("--json", action="store_true",
                   help='print one JSON object {"runs": [...]} (varied values, seed, length, '
                        "grid_length, gap, seconds per run, in task order) instead of the table")
    p.add_argument("--paper", action="store_true",
                   help="the paper's four experiments on its 75-point space: w3, w2, w1 and "
                        f"w1=w2=w3 over {', '.join(f'{v:g}' for v in PAPER_VALUES)}")
    p.add_argument("--out", default="antpath-sweep", help="output folder (default "
                                                          "./antpath-sweep)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(run=run)


def spec_from_args(args: argparse.Namespace) -> tuple[Path, SweepSpec]:
    """The scene file and the sweep of the parsed arguments (or of ``--paper``)."""
    base_seed = args.seed if args.seed is not None else 0
    if args.paper:
        if args.scene or args.vary or args.waypoints or args.points:
            raise UserError("--paper fixes the scene, the points and the variations",
                            field="--paper")
        spec = paper_spec(seeds=args.seeds, seed=base_seed)
        overrides = parse_params(args.param, args)
        if overrides:
            spec = SweepSpec(replace(spec.request, params={**spec.request.params, **overrides}),
                             spec.variations, spec.seeds)
        return EXAMPLES / "paper75.json", spec
    if not args.scene:
        raise UserError("give a scene file (or --paper)", field="scene")
    waypoints, points = targets_from_args(args)
    request = PlanRequest(
        waypoints=waypoints, points=points,
        mode=args.mode, end=args.end, closed=args.closed, preset=args.preset,
        smooth=args.smooth if args.smooth is not None else False, seed=base_seed,
        params=parse_params(args.param, args), smoothing=args.smoothing,
        taut_budget=args.taut_budget)
    return Path(args.scene), SweepSpec(request, tuple(parse_vary(v) for v in args.vary),
                                       args.seeds)


def run(args: argparse.Namespace) -> int:
    """Run the sweep, write its CSVs and figures, print the summary or JSON; the exit code."""
    from tqdm import tqdm

    from antpath.geometry.grid import build_grid
    from antpath.service.execution.executor import open_executor
    from antpath.service.execution.planning import validate_request
    from antpath.service.execution.progress import want_progress
    from antpath.service.storage.scenefile import load_scene_file

    scene_path, spec = spec_from_args(args)
    if args.workers is not None and args.workers < 1:
        raise UserError("need at least one worker", field="--workers")
    out = check_folder(args.out, "--out")
    scene = load_scene_file(scene_path)
    grid = build_grid(scene)
    solvers = []
    with blame_points(spec.request):
        validate_request(grid, spec.request)
        for vi, var in enumerate(spec.variations):   # every value must be a valid parameter
            for value in var.values:
                solvers.append(validate_request(grid, spec.run_request(
                    vi, value, spec.base_seed)).params)
    if solvers and all(p.seed_optimum or p.exact for p in solvers):
        print(f"antpath sweep: warning: {measures_nothing(spec.request.preset, solvers)}",
              file=sys.stderr)
    out.mkdir(parents=True, exist_ok=True)
    n = len(spec.tasks())
    executor = open_executor(args.scheduler) if args.scheduler else None
    t0 = time.perf_counter()
    try:
        with tqdm(total=n, desc="sweep", unit="run", disable=not want_progress(args.quiet),
                  file=sys.stderr, dynamic_ncols=True) as bar:
            result = run_sweep(spec, scene, grid, workers=args.workers, executor=executor,
                               on_done=lambda _: bar.update(1))
    finally:
        if executor is not None:
            executor.close()
    seconds = time.perf_counter() - t0
    files = [write_csv(result, out / "runs.csv")]
    summary = summarise(result)
    files.append(write_summary_csv(summary, out / "summary.csv"))
    files += write_figures(result, out, title="the paper's 75-point space, points 1 -> 50"
                           if args.paper else "")
    if args.json:
        print(json.dumps(runs_document(result)))
        return 0
    print_summary(summary)
    print(f"\n{n} runs in {seconds:.1f} s; wrote {', '.join(str(f) for f in files)}")
    return 0


def measures_nothing(preset: str, solvers: list[Any]) -> str:
    """Why a sweep whose every run starts from (or is) the exact optimum measures nothing."""
    why = ("skips the ants (exact)" if all(p.exact for p in solvers) else
           "seeds the ants with the exact optimum (seed_optimum)")
    return (f"preset {preset} {why}, so every run reaches the optimum whatever the varied "
            "values: the sweep measures nothing; use --preset paper (as docs/sweep.md does) "
            "or --seed-optimum false")


def _pct(x: float | None, width: int, digits: int) -> str:
    return f"{'-':>{width}}" if x is None else f"{100 * x:>{width - 1}.{digits}f}%"


def print_summary(summary: list[ValueSummary]) -> None:
    """Print the sweep's table: one row per varied value."""
    print(f"{'experiment':<12} {'value':>6} {'optimal':>8} {'failed':>6} {'gap(c1)':>8} "
          f"{'1st optimal colony':>18} {'mean gap':>9} {'worst gap':>9} {'s/run':>6}")
    for s in summary:
        first = "-" if s.median_first_optimal_colony is None else \
            f"{s.median_first_optimal_colony:.0f}"
        print(f"{s.experiment:<12} {s.value:>6g} {s.reached_optimum:>4}/{s.runs:<3} "
              f"{s.failed:>6} {_pct(s.median_first_colony_gap, 8, 1)} {first:>18} "
              f"{_pct(s.mean_final_gap, 9, 2)} {_pct(s.worst_final_gap, 9, 2)} "
              f"{s.median_seconds:>6.2f}")
