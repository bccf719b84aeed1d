"""Tours: the auto mode's order solver on TSPLIB and the whole auto plan on the workcell.

TSPLIB (bench/data/tsplib, proven optima): antpath's ant colony system (10 s a run, one core,
5 seeds) against OR-Tools routing with guided local search at the same time limit (one run:
it is deterministic), LKH-3 through `elkai` (one run of LKH, the near-optimal reference), and
the plain local search alone (2-opt + Or-opt from nearest neighbour once, and restarted from
random tours for the same 10 s). Workcell 50^3 (`bench.scenes.workcell(50)`), random free
targets: the whole auto plan (leg matrix, order, legs, smoothing, certification) with its
stages timed and its peak memory, and the tour against LKH on the same exact matrix.
Each plan runs in its own process (`python -m bench.bench_tours plan K`), so its peak RSS is
its own.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from bench.common import Section, fit_exponent, machine, table

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "bench" / "data" / "tsplib"
OPTIMA = {"eil51": 426, "berlin52": 7542, "kroA100": 21282, "d198": 15780, "lin318": 42029,
          "att532": 27686, "rat783": 8806}


# ----------------------------------------------------------------------------- solvers


def antpath_tour(M: np.ndarray, seconds: float, seed: int) -> tuple[int, float]:
    """(TSPLIB length, CPU seconds this process got) of one time-limited run."""
    from antpath.aco.order import OrderOptions, find_order
    from antpath.aco.order.tsplib import tour_length

    cpu = time.process_time()
    res = find_order(M.astype(np.float64), rng=np.random.default_rng(seed), closed=True,
                     options=OrderOptions(seconds=seconds, stall=10**9, colonies=10**9))
    return tour_length(M, res.order[:-1]), time.process_time() - cpu


def local_search_tours(M: np.ndarray, seconds: float, seed: int) -> tuple[int, int, int]:
    """(NN + 2-opt + Or-opt, best of random restarts + the same local search in ``seconds``,
    restarts)."""
    from antpath.aco.order.colony import candidates, improve_tour, nearest_neighbour
    from antpath.aco.order.tsplib import tour_length

    D = M.astype(np.float64)
    n = D.shape[0]
    cand = candidates(D, 12)
    eps = 1e-12 * float(D.max()) * n
    t = np.append(nearest_neighbour(D, 0), 0)
    improve_tour(D, cand, t, eps, True)
    nn = tour_length(M, t[:-1])
    best, runs = nn, 0
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        t = np.append(np.append(0, 1 + rng.permutation(n - 1)), 0)
        improve_tour(D, cand, t, eps, True)
        best = min(best, tour_length(M, t[:-1]))
        runs += 1
    return nn, best, runs


def ortools_tour(M: np.ndarray, seconds: float) -> tuple[int, float]:
    """(length, CPU seconds) of one OR-Tools run."""
    from ortools.constraint_solver import pywrapcp, routing_enums_pb2

    n = M.shape[0]
    manager = pywrapcp.RoutingIndexManager(n, 1, 0)
    routing = pywrapcp.RoutingModel(manager)
    rows = M.tolist()
    if hasattr(routing, "RegisterTransitMatrix"):
        cb = routing.RegisterTransitMatrix(rows)
    else:  # pragma: no cover - older OR-Tools
        cb = routing.RegisterTransitCallback(
            lambda i, j: rows[manager.IndexToNode(i)][manager.IndexToNode(j)])
    routing.SetArcCostEvaluatorOfAllVehicles(cb)
    p = pywrapcp.DefaultRoutingSearchParameters()
    p.first_solution_strategy = routing_enums_pb2.FirstSolutionStrategy.PATH_CHEAPEST_ARC
    p.local_search_metaheuristic = (
        routing_enums_pb2.LocalSearchMetaheuristic.GUIDED_LOCAL_SEARCH)
    p.time_limit.FromMilliseconds(int(seconds * 1000))
    cpu = time.process_time()
    sol = routing.SolveWithParameters(p)
    cpu = time.process_time() - cpu
    i, tour = routing.Start(0), []
    while not routing.IsEnd(i):
        tour.append(manager.IndexToNode(i))
        i = sol.Value(routing.NextVar(i))
    return int(M[tour, np.roll(tour, -1)].sum()), cpu


def lkh_tour(M: np.ndarray, runs: int = 1) -> list[int]:
    import elkai

    return [int(v) for v in elkai.DistanceMatrix(M.astype(np.int64).tolist())
            .solve_tsp(runs=runs)][:M.shape[0]]


def available(module: str) -> str | None:
    try:
        __import__(module)
    except Exception as exc:  # noqa: BLE001 - reported in the section
        return f"{type(exc).__name__}: {exc}"
    return None


# ----------------------------------------------------------------------------- TSPLIB


def tsplib_part(sec: Section, *, seconds: float, seeds: int, names: list[str]) -> None:
    from antpath.aco.order import tsplib

    no_ort, no_lkh = available("ortools"), available("elkai")
    rows, gaps, ahead, vs_ls, not_worse = [], {}, {}, {}, {}
    for name in names:
        inst = tsplib.read(DATA / f"{name}.tsp")
        M, opt = inst.matrix, OPTIMA[name]
        runs_ = [antpath_tour(M, seconds, s) for s in range(seeds)]
        ours = [r[0] for r in runs_]
        cpu = float(np.mean([r[1] for r in runs_]))
        nn, ls_best, restarts = local_search_tours(M, seconds, 0)
        ort, ort_cpu = (None, float("nan")) if no_ort else ortools_tour(M, seconds)
        t = time.perf_counter()
        lkh = None if no_lkh else tsplib.tour_length(M, lkh_tour(M))
        t_lkh = time.perf_counter() - t

        def g(v: float | None, opt: int = opt) -> str:
            return "n/a" if v is None else f"{100 * (v / opt - 1):.2f}%"

        mean = float(np.mean(ours))
        gaps[name] = 100 * (mean / opt - 1)
        ahead[name] = ort is None or mean < ort or (mean == ort == opt)
        vs_ls[name] = mean < ls_best
        not_worse[name] = mean <= ls_best
        rows.append([name, inst.dimension, opt, g(mean), g(min(ours)), g(max(ours)),
                     f"{cpu:.1f}", g(ort) + f" ({ort_cpu:.1f})",
                     g(lkh) + f" ({t_lkh:.1f} s)", g(nn), g(ls_best) + f" ({restarts})"])
        print(f"[tours] {name}: ours {g(mean)} ortools {g(ort)} lkh {g(lkh)} "
              f"ls {g(ls_best)}", flush=True)
    sec.add(f"### TSPLIB: {seconds:g} s a run, one core\n\nGap to the proven optimum. antpath: "
            f"mean (best, worst) over {seeds} seeds; OR-Tools routing, guided local search, "
            f"same limit, one run; CPU s = the CPU time the process got in the wall-clock "
            f"limit; LKH-3 (`elkai`, one run, its time); the plain local "
            f"search: NN + 2-opt + Or-opt once, and random restarts of it for the same "
            f"{seconds:g} s (restarts).\n\n" + table(
                ["instance", "n", "optimum", "antpath mean", "best", "worst",
                 "antpath CPU s", "OR-Tools GLS (CPU s)",
                 "LKH-3", "NN + LS", "LS restarts"], rows))
    if no_ort:
        sec.add(f"OR-Tools missing ({no_ort}): `pip install -c constraints.txt ortools`.")
    if no_lkh:
        sec.add(f"elkai missing ({no_lkh}): `pip install -c constraints.txt elkai`.")
    worst = max(gaps, key=lambda k: gaps[k])
    sec.target(f"TSPLIB mean gap <= 0.5 % on every instance ({seeds} seeds, {seconds:g} s)",
               all(v <= 0.5 for v in gaps.values()), f"worst {worst} {gaps[worst]:.2f}%")
    sec.target("ahead of OR-Tools GLS (same time) on every instance (or both optimal)",
               None if no_ort else all(ahead.values()),
               "behind on " + (", ".join(k for k, v in ahead.items() if not v) or "none"))
    sec.target("ants at least as good as the plain local search (restarted, same time) on "
               "every instance, better on some", all(not_worse.values()) and any(vs_ls.values()),
               "better on " + (", ".join(k for k, v in vs_ls.items() if v) or "none") +
               "; worse on " + (", ".join(k for k, v in not_worse.items() if not v) or "none"))


# ----------------------------------------------------------------------------- workcell


def plan_child(k: int) -> dict[str, Any]:
    """One auto plan of k random free targets on workcell(50); run in its own process."""
    from antpath import aco
    from antpath.aco.order import find_order
    from antpath.aco.planner import PLAN_ORDER
    from antpath.geometry.collision import World
    from antpath.geometry.grid import build_grid
    from bench.scenes import workcell

    t = time.perf_counter()
    scene = workcell(50)
    world = World(scene)
    grid = build_grid(scene, world=world)
    t_grid = time.perf_counter() - t
    # Random free targets of the largest connected part of the free space (a target in a
    # closed pocket has no path to the others: the plan would rightly refuse it).
    from scipy.sparse.csgraph import connected_components

    from antpath.aco.graph import move_graph

    g = move_graph(grid)
    _, label = connected_components(g.csr, directed=False)
    free = np.flatnonzero(g.free)
    main = np.bincount(label[free]).argmax()
    free = free[label[free] == main]
    idx = np.random.default_rng(k).choice(free, k, replace=False).astype(np.int64)
    t = time.perf_counter()
    cpu = time.process_time()
    r = aco.plan(grid, idx, mode="auto", rng=np.random.default_rng(1),
                 segment_free=world.segments_free)
    t_plan = time.perf_counter() - t
    t = time.perf_counter()
    cert = world.certify(r.waypoints)
    t_cert = time.perf_counter() - t
    cpu = time.process_time() - cpu
    D = np.asarray(r.dtsp)
    out: dict[str, Any] = {
        "k": k, "grid_seconds": t_grid, "plan_seconds": t_plan, "cert_seconds": t_cert,
        "whole_seconds": t_plan + t_cert, "whole_cpu": cpu, "stages": r.stage_seconds,
        "safe": bool(cert.safe),
        "tour": float(r.optimal_order_length), "notes": list(r.notes),
        "peak_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}
    # plain local search (NN + 2-opt + Or-opt) on the same matrix: the ants' start tour
    out["nn_ls"] = find_order(D, rng=np.random.default_rng(1), options=PLAN_ORDER).start_length
    try:
        import elkai  # noqa: F401
    except Exception as exc:  # noqa: BLE001
        out["lkh"] = None
        out["lkh_error"] = str(exc)
        return out
    # LKH on the same open-path problem: a closed tour through one extra node at distance 0
    # from target 0 and a large distance from all others.
    scale = 1e4 / float(D.max())  # LKH multiplies by its PRECISION (100): stay in int32
    n = k + 1
    A = np.full((n, n), int(round(D.max() * scale)) * (k + 1))
    A[:k, :k] = np.round(D * scale)
    A[k, k] = 0
    A[k, 0] = A[0, k] = 0
    t = time.perf_counter()
    tour = lkh_tour(A, runs=1)
    out["lkh_seconds"] = time.perf_counter() - t
    i = tour.index(k)
    cyc = tour[i + 1:] + tour[:i]
    if cyc[0] != 0:
        cyc = cyc[::-1]
    out["lkh"] = float(D[cyc[:-1], cyc[1:]].sum())
    return out


def workcell_part(sec: Section, *, ks: list[int]) -> None:
    rows, results = [], []
    for k in ks:
        t = time.perf_counter()
        p = subprocess.run([sys.executable, "-m", "bench.bench_tours", "plan", str(k)], cwd=ROOT,
                           capture_output=True, text=True, check=False, timeout=1800)
        if p.returncode != 0:
            sec.add(f"K = {k}: failed (exit {p.returncode}):\n```\n{p.stderr[-2000:]}\n```")
            continue
        r = json.loads(p.stdout.strip().splitlines()[-1])
        results.append(r)
        s = r["stages"]
        lkh = r.get("lkh")
        rows.append([k, f"{s['matrix']:.1f}", f"{s['order']:.1f}", f"{s['legs']:.2f}",
                     f"{s['smooth']:.2f}", f"{r['cert_seconds']:.2f}",
                     f"{r['whole_seconds']:.1f}", f"{r['whole_cpu']:.1f}",
                     f"{r['peak_mib']:.0f}",
                     f"{r['tour']:.4f}", "n/a" if lkh is None else f"{r['tour'] / lkh:.4f}",
                     f"{r['nn_ls'] / r['tour']:.4f}", "yes" if r["safe"] else "NO"])
        print(f"[tours] workcell K={k}: {r['whole_seconds']:.1f} s "
              f"({time.perf_counter() - t:.0f} s with the grid)", flush=True)
    sec.add("### Workcell 50^3, random free targets, default preset, auto mode\n\n"
            "Seconds per stage (leg matrix; order; legs = their shortest paths, the seeded "
            "ants skipped; smoothing; certification against the meshes), the whole plan "
            "(wall and the CPU time it got), "
            "the process's peak RSS (grid and collision world included), the tour on the "
            "exact matrix, its ratio to LKH-3 on the same matrix (open path from target 0), "
            "and the plain local search's tour (NN + 2-opt + Or-opt) over ours.\n\n" + table(
                ["K", "matrix s", "order s", "legs s", "smooth s", "certify s", "whole s",
                 "whole CPU s", "peak MiB", "tour", "tour / LKH", "NN+LS / tour",
                 "certified"], rows))
    if len(results) >= 2:
        ks_ = [r["k"] for r in results]
        growth = {st: fit_exponent(ks_, [r["stages"][st] for r in results])
                  for st in ("matrix", "order", "legs")}
        sec.add("Growth exponents with K (least squares of log seconds on log K): " +
                ", ".join(f"{st} **{v:.2f}**" for st, v in growth.items()) + ".")
    by_k = {r["k"]: r for r in results}
    ratios = [r["tour"] / r["lkh"] for r in results if r.get("lkh")]
    sec.target("workcell tours <= 1.01 x LKH on the same matrix",
               bool(ratios) and max(ratios) <= 1.01 if ratios else None,
               f"worst {max(ratios):.4f}" if ratios else "LKH missing")
    for k, limit in ((200, 20.0), (1000, 180.0)):
        if k in by_k:
            w, c = by_k[k]["whole_seconds"], by_k[k]["whole_cpu"]
            sec.target(f"whole auto plan, {k} targets <= {limit:g} s (judged on the CPU "
                       "seconds it got: the machine is shared)", c <= limit,
                       f"{c:.1f} s CPU, {w:.1f} s wall")
    if 1000 in by_k:
        m = by_k[1000]["peak_mib"]
        sec.target("peak memory, 1,000 targets <= 1.5 GB", m <= 1536, f"{m:.0f} MiB")


def run(*, quick: bool = False, runs: int = 5) -> Section:
    sec = Section("tours", "Tours: the order of many targets (auto mode)")
    load = os.getloadavg()
    sec.add(__doc__.split("\n\n", 1)[1].replace("\n", " ") +
            f"\n\nMachine: {machine()}. **Shared machine**: other jobs ran at the same time "
            f"(load average {load[0]:.1f} at the start on {os.cpu_count()} cores), so "
            "seconds here are inflated and noisy; time-limited results (TSPLIB) are worse "
            "than on an idle core.")
    if quick:
        tsplib_part(sec, seconds=2.0, seeds=2, names=["eil51", "kroA100", "lin318"])
        workcell_part(sec, ks=[100, 200])
    else:
        tsplib_part(sec, seconds=10.0, seeds=max(runs, 5), names=list(OPTIMA))
        workcell_part(sec, ks=[100, 200, 500, 1000])
    sec.add(f"Load average at the end: {os.getloadavg()[0]:.1f}.")
    return sec


def main(argv: list[str]) -> int:
    if argv[:1] == ["plan"]:
        print(json.dumps(plan_child(int(argv[1]))))
        return 0
    sec = run(quick="--quick" in argv)
    print(sec.markdown())
    for what, met, fig in sec.targets:
        print(f"target: {what}: {met} ({fig})")
    return 0


if __name__ == "__main__":
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    sys.exit(main(sys.argv[1:]))
