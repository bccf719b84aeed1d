"""ACO benchmark: length, gap to the grid optimum, time, ant-steps per second, order vs
Held-Karp; the grid optimum itself (Dijkstra) against networkx's A*; waypoint scaling.

Every figure is the median over ``runs`` seeds (0, 1, ...). The anchor of a plan's time is the
``exact`` preset (Dijkstra legs + Held-Karp order) on the same grid and waypoints; the anchor of
its length is the grid optimum. Ant-steps per second: ``PlanResult.ant_steps`` (moves made by
all ants, counted by the kernel) over the whole ``aco.plan`` wall time; the kernel-only rate
(``solve_leg``'s own ``steps / seconds``, colonies only, one core) is reported separately.

Standalone: ``.venv/bin/python -m bench.bench_aco [--quick]``.
"""

from __future__ import annotations

import argparse
import sys
import time
import tracemalloc
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from antpath import aco  # noqa: E402
from antpath.aco import scenes as aco_scenes  # noqa: E402
from antpath.aco.colony import solve_leg  # noqa: E402
from antpath.aco.exact import CostToGo, order_length  # noqa: E402
from antpath.aco.graph import move_graph, path_length  # noqa: E402
from antpath.aco.params import PRESETS  # noqa: E402
from bench import scenes  # noqa: E402
from bench.common import Section, fit_exponent, fmt_s, fmt_x, median, ratio, table  # noqa: E402

_CACHE: dict[str, Any] = {}


def bench_scene(name: str) -> tuple[Any, Any, np.ndarray, str]:
    """(scene or None, grid, waypoints as 0-based indices, description); cached."""
    if name in _CACHE:
        return _CACHE[name]
    from antpath.geometry.grid import build_grid

    if name == "paper75":
        grid, wps = aco_scenes.paper75()
        out = (None, grid, wps, "the paper's 75-point space (5x5x3, paper moves), points "
               "1, 50, 5, 25")
    elif name == "paper-like":
        scene = scenes.paper_like()
        grid = build_grid(scene)
        wps = scenes.snap_free(grid.points, grid.free, scenes.paper_like_waypoints())
        out = (scene, grid, wps, "20x20x10 cells of 50 mm, 3 boxes, 4 waypoints, sphere "
               "tool r = 10 mm")
    elif name.startswith("workcell"):
        n, k = (int(x) for x in name[len("workcell"):].split("-"))
        base = f"workcell{n}"
        if base in _CACHE:
            scene, grid = _CACHE[base]
        else:
            scene = scenes.workcell(n)
            grid = build_grid(scene)
            _CACHE[base] = (scene, grid)
        wps = scenes.snap_free(grid.points, grid.free, scenes.workcell_waypoints(k))
        out = (scene, grid, wps, f"workcell {n}^3 (mixed obstacles, wall with a hole), "
               f"{k} waypoints")
    else:
        raise KeyError(name)
    _CACHE[name] = out
    return out


def _exact_d(grid: Any, wps: np.ndarray) -> np.ndarray:
    r = aco.plan(grid, wps, mode="auto", preset="exact", smooth=False,
                 rng=np.random.default_rng(0))
    return np.asarray(r.dtsp, np.float64)


def bench_plan(name: str, preset: str, mode: str, runs: int) -> dict[str, Any]:
    _, grid, wps, _ = bench_scene(name)
    aco.plan(grid, wps[:2], mode="manual", preset=preset, smooth=False,
             rng=np.random.default_rng(99))  # warm-up (numba cache, graph code paths)
    secs, gaps, worst, lengths, rates, order_ok, order_ratio = [], [], [], [], [], [], []
    opt = float("nan")
    d_exact = _exact_d(grid, wps) if mode == "auto" else None
    for seed in range(runs):
        t = time.perf_counter()
        r = aco.plan(grid, wps, mode=mode, preset=preset, smooth=False,
                     rng=np.random.default_rng(seed))
        secs.append(time.perf_counter() - t)
        g = [leg.gap for leg in r.legs]
        gaps.extend(g)
        worst.append(max(g))
        lengths.append(r.grid_length)
        rates.append(r.ant_steps / max(r.seconds, 1e-12))
        if mode == "auto" and d_exact is not None:
            mine = order_length(d_exact, list(r.order))
            best = float(r.optimal_order_length) if r.optimal_order_length is not None else mine
            order_ratio.append(mine / best if best > 0 else 1.0)
            order_ok.append(abs(mine - best) <= 1e-9 * max(best, 1.0))
            opt = best
        else:
            opt = sum(leg.optimum for leg in r.legs)
    # Anchor: the exact preset on the same input.
    ex_t = []
    for _ in range(max(3, min(runs, 5))):
        t = time.perf_counter()
        aco.plan(grid, wps, mode=mode, preset="exact", smooth=False,
                 rng=np.random.default_rng(0))
        ex_t.append(time.perf_counter() - t)
    return {"scene": name, "preset": preset, "mode": mode, "runs": runs, "k": len(wps),
            "time": median(secs), "exact_time": median(ex_t), "gap": median(gaps),
            "worst": max(worst), "length": median(lengths), "optimum": opt,
            "rate": median(rates), "order_ok": sum(order_ok) if order_ok else None,
            "order_ratio": median(order_ratio) if order_ratio else None}


def bench_kernel(name: str, runs: int, colonies: int) -> dict[str, Any]:
    """Kernel-only throughput of the paper's parameters on the first leg of a scene.

    ``rate``: moves / wall time of the colonies (``solve_leg``'s own figures); ``rate_cpu``:
    the same moves over the thread's CPU time, the figure to read on a loaded machine.
    """
    _, grid, wps, _ = bench_scene(name)
    graph = move_graph(grid)
    params = aco.Params(colonies=colonies)
    s, t = int(wps[0]), int(wps[1])
    field = CostToGo(graph, t)
    solve_leg(graph, s, t, aco.Params(colonies=2), np.random.default_rng(99), field=field)
    rates, cpu_rates, secs = [], [], []
    for seed in range(runs):
        c0 = time.thread_time()
        run = solve_leg(graph, s, t, params, np.random.default_rng(seed), field=field)
        cpu = time.thread_time() - c0
        rates.append(run.steps / run.seconds)
        cpu_rates.append(run.steps / max(cpu, 1e-9))
        secs.append(run.seconds)
    return {"scene": name, "rate": median(rates), "rate_cpu": median(cpu_rates),
            "seconds": median(secs), "colonies": colonies, "ants": params.ants,
            "points": graph.n_points}


def bench_optimum(name: str, runs: int, astar: bool) -> dict[str, Any]:
    """Dijkstra cost-to-go (what aco uses) and, as anchor, networkx A* on the same graph."""
    _, grid, wps, _ = bench_scene(name)
    t = time.perf_counter()
    graph = move_graph(grid)
    t_graph = time.perf_counter() - t
    s, g = int(wps[0]), int(wps[1])
    times = []
    length = float("nan")
    for _ in range(runs):
        t = time.perf_counter()
        f = CostToGo(graph, g)
        path = f.path_from(s)
        times.append(time.perf_counter() - t)
        length = path_length(graph.points, path) if path is not None else float("inf")
    straight = float(np.linalg.norm(grid.points[g] - grid.points[s]))
    out = {"scene": name, "points": grid.n_points, "graph": t_graph, "dijkstra": median(times),
           "length": length, "straight": straight, "astar": float("nan"),
           "astar_length": float("nan")}
    if astar:
        import networkx as nx

        csr = graph.csr.tocoo()
        G = nx.DiGraph()
        G.add_weighted_edges_from(zip(csr.row.tolist(), csr.col.tolist(), csr.data.tolist(),
                                      strict=True))
        pts = graph.points

        def h(a: int, b: int) -> float:
            return float(np.linalg.norm(pts[a] - pts[b]))

        at = []
        for _ in range(runs):
            t = time.perf_counter()
            out["astar_length"] = nx.astar_path_length(G, s, g, heuristic=h)
            at.append(time.perf_counter() - t)
        out["astar"] = median(at)
    return out


def bench_waypoints(n: int, ks: tuple[int, ...], runs: int) -> list[dict[str, Any]]:
    """Default preset, auto mode, on workcell n^3 with 2..12 waypoints."""
    out = []
    for k in ks:
        _, grid, wps, _ = bench_scene(f"workcell{n}-{k}")
        secs, ex = [], []
        for seed in range(runs):
            t = time.perf_counter()
            aco.plan(grid, wps, mode="auto", preset="default", smooth=False,
                     rng=np.random.default_rng(seed))
            secs.append(time.perf_counter() - t)
            t = time.perf_counter()
            aco.plan(grid, wps, mode="auto", preset="exact", smooth=False,
                     rng=np.random.default_rng(seed))
            ex.append(time.perf_counter() - t)
        tracemalloc.start()
        aco.plan(grid, wps, mode="auto", preset="default", smooth=False,
                 rng=np.random.default_rng(0))
        peak = tracemalloc.get_traced_memory()[1] / 2**20
        tracemalloc.stop()
        out.append({"k": k, "time": median(secs), "exact": median(ex), "peak": peak})
    return out


def run(*, quick: bool = False, runs: int = 5) -> tuple[Section, dict[str, Any]]:
    sec = Section("aco", "ACO: quality, time, throughput")
    big = [] if quick else ["workcell50-4", "workcell100-4"]
    names = ["paper75", "paper-like", *big] if not quick else ["paper75", "paper-like",
                                                                 "workcell20-4"]
    todo: list[tuple[str, str, str]] = []
    for nm in names:
        todo += [(nm, "default", "manual"), (nm, "default", "auto")]
    todo += [("paper75", "paper", "manual"), ("paper75", "paper", "auto"),
             ("paper-like", "paper", "manual"), ("paper-like", "paper", "auto")]
    if not quick:
        todo.append(("workcell50-2", "paper", "manual"))
    res = []
    for nm, preset, mode in todo:
        t = time.perf_counter()
        res.append(bench_plan(nm, preset, mode, runs))
        print(f"  aco {nm} {preset} {mode}: {time.perf_counter() - t:.0f} s", flush=True)
    descr = {nm: bench_scene(nm)[3] for nm in {r["scene"] for r in res}}
    sec.add("Scenes: " + "; ".join(f"`{k}`: {v}" for k, v in sorted(descr.items())) +
            f". Median over {runs} seeds. `gap` = grid length / grid optimum - 1, median over "
            "all legs of all runs; `worst` = the worst leg of any run. Time anchor: the `exact` "
            "preset (Dijkstra legs, Held-Karp order) on the same input. `order = HK`: runs whose "
            "order has Held-Karp's length on the exact leg lengths. Ant-steps/s here is "
            "`PlanResult.ant_steps` / whole plan time (Dijkstra, graph build and TSP included). "
            "No smoothing (grid paths).")
    rows = []
    for r in res:
        rows.append([r["scene"], r["preset"], r["mode"], r["k"], f"{r['length']:.5g}",
                     f"{r['optimum']:.5g}", fmt_x(ratio(r["length"], r["optimum"])),
                     f"{100 * r['gap']:.2f} %", f"{100 * r['worst']:.1f} %",
                     fmt_s(r["time"]), fmt_s(r["exact_time"]),
                     fmt_x(ratio(r["time"], r["exact_time"])),
                     f"{r['rate'] / 1e6:.2f} M" if r["rate"] > 0 else "-",
                     "-" if r["order_ok"] is None else f"{r['order_ok']}/{r['runs']}"])
    sec.add(table(["scene", "preset", "mode", "K", "length", "optimum", "length / optimum",
                   "gap (median leg)", "worst leg", "time", "exact preset", "time / exact",
                   "ant-steps/s", "order = HK"], rows))
    paper_colonies = PRESETS["paper"].colonies
    kerns = [bench_kernel("paper-like", runs, paper_colonies),
             bench_kernel("workcell20-4" if quick else "workcell50-2", min(runs, 3),
                          paper_colonies)]
    kern = kerns[0]
    sec.add("Kernel throughput (paper parameters, first leg of the scene, colonies only, one "
            "core; wall: `solve_leg`'s moves / seconds, CPU: the same moves over the thread's "
            "CPU time): " + "; ".join(
                f"`{k['scene']}` ({k['points']:,} points, {k['colonies']} colonies x "
                f"{k['ants']} ants) **{k['rate'] / 1e6:.2f} M ant-steps/s** wall, "
                f"{k['rate_cpu'] / 1e6:.2f} M/s CPU, {fmt_s(k['seconds'])} per leg"
                for k in kerns) + ".")

    def find(scene: str, preset: str, mode: str) -> dict[str, Any] | None:
        return next((r for r in res if (r["scene"], r["preset"], r["mode"]) ==
                     (scene, preset, mode)), None)

    pm, pa = find("paper-like", "paper", "manual"), find("paper-like", "paper", "auto")
    if pm:
        sec.target("paper-like, paper parameters (100 x 40), manual <= 0.5 s",
                   pm["time"] <= 0.5, fmt_s(pm["time"]))
    if pa:
        sec.target("paper-like, paper parameters, auto <= 2 s", pa["time"] <= 2.0,
                   fmt_s(pa["time"]))
    sec.target(">= 5 M ant-steps/s (kernel, paper parameters, every kernel scene)",
               all(k["rate"] >= 5e6 for k in kerns),
               ", ".join(f"{k['scene']} {k['rate'] / 1e6:.2f} M/s" for k in kerns))
    dg = [r for r in res if r["preset"] == "default"]
    gaps_all = median([r["gap"] for r in dg])
    sec.target("default preset: gap <= 0.5 % (median over legs, every bench scene)",
               all(r["gap"] <= 0.005 for r in dg),
               f"max of the per-scene medians {100 * max(r['gap'] for r in dg):.2f} %, "
               f"worst single leg {100 * max(r['worst'] for r in dg):.2f} %")
    auto_small = [r for r in res if r["mode"] == "auto" and r["k"] <= 8
                  and r["preset"] == "default"]
    sec.target("default preset, auto order = Held-Karp's on every scene with <= 8 waypoints",
               all(r["order_ok"] == r["runs"] for r in auto_small),
               ", ".join(f"{r['scene']} {r['order_ok']}/{r['runs']}" for r in auto_small))
    paper_rows = [r for r in res if r["preset"] == "paper"]
    sec.target("(for the record) paper preset gap", None if not paper_rows else True,
               ", ".join(f"{r['scene']} {r['mode']} {100 * r['gap']:.1f} %"
                         for r in paper_rows) + " (no target)")
    _ = gaps_all

    # The grid optimum itself.
    opt_names = ["paper75", "paper-like"] + (["workcell20-4"] if quick else
                                             ["workcell50-4", "workcell100-4"])
    opts = []
    for nm in opt_names:
        opts.append(bench_optimum(nm, runs, astar=not nm.startswith("workcell100")))
    sub = ["### Grid optimum (Dijkstra)",
           "One leg (waypoint 1 -> 2) per scene: `aco.exact.CostToGo` (scipy Dijkstra over the "
           "whole grid towards the target, then the path) against networkx `astar_path_length` "
           "with the Euclidean heuristic on the same move graph (graph conversion not timed). "
           "Straight line: the Euclidean lower bound."]
    rows = [[o["scene"], f"{o['points']:,}", fmt_s(o["graph"]), fmt_s(o["dijkstra"]),
             fmt_s(o["astar"]), fmt_x(ratio(o["dijkstra"], o["astar"])), f"{o['length']:.5g}",
             "-" if o["astar_length"] != o["astar_length"] else f"{o['astar_length']:.5g}",
             f"{o['straight']:.5g}", fmt_x(ratio(o["length"], o["straight"]))] for o in opts]
    sub.append(table(["scene", "points", "move graph build", "Dijkstra + path",
                      "networkx A*", "Dijkstra / A*", "optimum", "A* length",
                      "straight line", "optimum / straight"], rows))
    sec.add("\n\n".join(sub))
    extra: dict[str, Any] = {"plans": res, "kernel": kern, "kernels": kerns,
                             "optimum": opts}
    ks = (2, 4) if quick else (2, 4, 8, 12)
    extra["waypoints"] = bench_waypoints(20 if quick else 50, ks, runs)
    return sec, extra


def waypoint_rows(ws: list[dict[str, Any]]) -> tuple[list[list[Any]], dict[str, float]]:
    rows = [[w["k"], fmt_s(w["time"]), fmt_s(w["exact"]), fmt_x(ratio(w["time"], w["exact"])),
             f"{w['peak']:.1f}"] for w in ws]
    return rows, {"time": fit_exponent([w["k"] for w in ws], [w["time"] for w in ws]),
                  "exact": fit_exponent([w["k"] for w in ws], [w["exact"] for w in ws]),
                  "memory": fit_exponent([w["k"] for w in ws], [w["peak"] for w in ws])}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    sec, _ = run(quick=a.quick, runs=a.runs)
    print(sec.markdown())


if __name__ == "__main__":
    main()
