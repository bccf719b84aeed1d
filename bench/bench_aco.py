"""ACO benchmark: time, gap to the grid optimum, order vs Held-Karp, ant-steps per second.

Run: ``.venv/bin/python bench/bench_aco.py [--runs 5] [--skip-big]``. Every figure is the median
over ``--runs`` seeds (0, 1, ...). Kernel throughput counts ant moves over the time spent in
the colonies only (no Dijkstra, no graph build), on one core.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import aco  # noqa: E402
from aco import scenes  # noqa: E402
from aco.colony import solve_leg  # noqa: E402
from aco.exact import CostToGo  # noqa: E402
from aco.graph import move_graph  # noqa: E402
from aco.params import PRESETS  # noqa: E402


def med(xs: list[float]) -> float:
    return float(statistics.median(xs))


def bench_plan(name: str, grid, wps, preset: str, mode: str, runs: int) -> None:
    secs, gaps, worst, orders, lengths, opt = [], [], [], [], [], None
    for seed in range(runs):
        t = time.perf_counter()
        r = aco.plan(grid, wps, mode=mode, preset=preset, rng=np.random.default_rng(seed))
        secs.append(time.perf_counter() - t)
        g = [leg.gap for leg in r.legs]
        gaps.append(med(g))
        worst.append(max(g))
        lengths.append(r.grid_length)
        if mode == "auto":
            orders.append(abs(r.grid_length - (r.optimal_order_length or 0)) < 1e-9 * max(
                r.grid_length, 1.0) or r.order == r.optimal_order)
            opt = r.optimal_order_length
        else:
            opt = sum(leg.optimum for leg in r.legs)
    hits = sum(1 for w in worst if w < 1e-12)
    line = (f"{name:<12} {preset:<8} {mode:<6} time {med(secs):7.3f} s  gap(median leg) "
            f"{100 * med(gaps):6.2f} %  worst leg {100 * max(worst):6.2f} %  "
            f"all legs optimal {hits}/{runs}  length {med(lengths):9.2f} (opt {opt:9.2f})")
    if mode == "auto":
        line += f"  order optimal {sum(orders)}/{runs}"
    print(line, flush=True)


def bench_kernel(name: str, grid, wps, runs: int, colonies: int) -> None:
    graph = move_graph(grid)
    params = aco.Params(colonies=colonies)
    s, t = int(wps[0]), int(wps[1])
    field = CostToGo(graph, t)
    rates, gaps = [], []
    for seed in range(runs):
        run = solve_leg(graph, s, t, params, np.random.default_rng(seed), field=field)
        rates.append(run.steps / run.seconds)
        gaps.append(run.length / field.h[s] - 1)
    print(f"{name:<12} paper kernel: {med(rates) / 1e6:6.2f} M ant-steps/s (one core), "
          f"{colonies} colonies x 40 ants, gap {100 * med(gaps):.1f} %", flush=True)


def first_call() -> None:
    code = ("import time,numpy as np;t=time.perf_counter();import aco;from aco import scenes;"
            "g,w=scenes.paper_like();t1=time.perf_counter();"
            "aco.plan(g,w,mode='auto',preset='paper',rng=np.random.default_rng(0));"
            "t2=time.perf_counter();"
            "aco.plan(g,w,mode='auto',preset='paper',rng=np.random.default_rng(0));"
            "print(f'{t2-t1:.2f} {time.perf_counter()-t2:.2f}')")
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=tmp, PYTHONPATH=str(ROOT))
        for label in ("cold numba cache (compile)", "warm numba cache"):
            out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                                 text=True, check=True).stdout.split()
            print(f"first plan call, {label}: {out[0]} s (then {out[1]} s)", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--skip-big", action="store_true", help="skip the 50^3 scenes")
    a = ap.parse_args()
    first_call()
    todo = [("paper75", scenes.paper75(), ("manual", "auto")),
            ("paper-like", scenes.paper_like(), ("manual", "auto"))]
    if not a.skip_big:
        todo += [("wall50^3", scenes.walled_cube(50), ("manual",)),
                 ("open50^3", scenes.open_cube(50), ("manual",))]
    for name, (grid, wps), modes in todo:
        for preset in ("paper", "default"):
            for mode in modes:
                bench_plan(name, grid, wps, preset, mode, a.runs)
    grid, wps = scenes.paper_like()
    bench_kernel("paper-like", grid, wps, a.runs, PRESETS["paper"].colonies)
    if not a.skip_big:
        grid, wps = scenes.open_cube(50)
        bench_kernel("open50^3", grid, wps, a.runs, 20)


if __name__ == "__main__":
    main()
