"""Shortest-path benchmark: the one Dijkstra/A* engine (``aco.search``) on the CSR source and
on the implicit lattice, and the any-angle search's heap, against scipy's Dijkstra.

Cases (workcell scenes of ``bench.scenes``, targets drawn by a fixed seed among the
points reachable from the first free point): the leg matrix of K targets
(``aco.legmatrix.leg_matrix``, CSR), one leg's path (``aco.legmatrix.leg_path``), the same
rows on the implicit lattice (``aco.lattice.dijkstra_rows``), an A* grid optimum corner to
corner (``aco.lattice.grid_optimum``), a whole cost-to-go field (``aco.exact.CostToGo``)
and a Lazy Theta* search (``aco.anyangle.any_angle`` with every segment free: the search
alone). Anchor: ``scipy.sparse.csgraph.dijkstra`` from the same sources on the same CSR matrix
(``limit`` none, whole rows), timed in the same process. Times are CPU seconds of this
process (``time.process_time``: the machine is shared, CPU time is steadier than wall
time), medians of ``runs`` repeats after one untimed warm-up.

Standalone: ``.venv/bin/python -m bench.bench_search [--quick] [--runs N] [--json]``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from bench import scenes  # noqa: E402
from bench.common import Section, machine, median, ratio, table  # noqa: E402


def _cpu(fn: Callable[[], Any], runs: int) -> tuple[float, Any]:
    out = fn()  # warm-up (JIT, lazy tables)
    times = []
    for _ in range(runs):
        t = time.process_time()
        out = fn()
        times.append(time.process_time() - t)
    return median(times), out


def _any_angle(graph: Any, grid: Any, s: int, t: int, h: np.ndarray) -> Any:
    from antpath.aco.anyangle import any_angle

    def free(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.ones(len(a), bool)

    spec = getattr(grid, "spec", None)
    if spec is not None and not callable(spec):
        return any_angle(graph, s, t, h, free, lattice=spec, budget=10**6)
    return any_angle(graph, s, t, h, free, cells=grid.cells,  # (before LatticeSpec)
                     lo=np.asarray(grid.workspace_min), pitch=np.asarray(grid.pitch),
                     budget=10**6)


def measure(n: int, k: int, runs: int) -> list[dict[str, Any]]:
    """The cases on the workcell ``n``^3 with ``k`` targets; one dict per case."""
    from scipy.sparse.csgraph import dijkstra

    from antpath.aco.exact import CostToGo
    from antpath.aco.graph import move_graph
    from antpath.aco.lattice import dijkstra_rows, grid_optimum
    from antpath.aco.legmatrix import leg_matrix, leg_path
    from antpath.geometry.grid import build_grid

    grid = build_grid(scenes.workcell(n))
    graph = move_graph(grid)
    csr = graph.csr
    free = np.flatnonzero(grid.free)
    s = int(free[0])
    # the targets: points reachable from the first free point (one connected piece)
    reach = np.flatnonzero(np.isfinite(dijkstra(csr, directed=True, indices=s)))
    t = int(reach[-1])
    rng = np.random.default_rng(7)
    idx = np.sort(rng.choice(reach, size=k, replace=False)).astype(np.int64)
    name = f"workcell{n}"
    rows: list[dict[str, Any]] = []

    def case(what: str, fn: Callable[[], Any], anchor_sources: np.ndarray,
             check: Callable[[Any, np.ndarray], float]) -> None:
        sec, out = _cpu(fn, runs)
        a_sec, ref = _cpu(lambda: dijkstra(csr, directed=True, indices=anchor_sources), runs)
        rows.append({"scene": name, "points": grid.n_points, "case": what, "seconds": sec,
                     "scipy": a_sec, "ratio": ratio(sec, a_sec), "check": check(out, ref)})

    def rows_err(out: Any, ref: np.ndarray) -> float:
        return float(np.max(np.abs(np.asarray(out) - ref[:, idx])))

    case(f"leg matrix, K = {k} (CSR)", lambda: leg_matrix(graph, idx), idx, rows_err)
    case(f"rows, K = {k} (implicit lattice)", lambda: dijkstra_rows(grid, idx, idx), idx,
         rows_err)

    def path_len(p: np.ndarray) -> float:
        return float(np.linalg.norm(np.diff(grid.points[p], axis=0), axis=1).sum())

    one = np.array([s], np.int64)
    case("one leg, corner to corner (CSR)", lambda: leg_path(graph, s, t), one,
         lambda p, ref: abs(path_len(p) - float(ref[0, t])))
    case("A* optimum, corner to corner (implicit)", lambda: grid_optimum(grid, s, t), one,
         lambda o, ref: abs(float(o[0]) - float(ref[0, t])))
    case("cost-to-go field (whole grid)", lambda: CostToGo(graph, t).h,
         np.array([t], np.int64),
         lambda h, ref: float(np.max(np.abs(np.where(np.isfinite(h), h, 0)
                                            - np.where(np.isfinite(ref[0]), ref[0], 0)))))
    h = CostToGo(graph, t).h
    case("Lazy Theta*, corner to corner", lambda: _any_angle(graph, grid, s, t, h), one,
         lambda aa, ref: 0.0 if aa.path is not None else float("inf"))
    return rows


def _baseline(path: str | None) -> dict[tuple[str, str], list[dict[str, Any]]]:
    """Rows of earlier ``--json`` runs (one file or several, comma-separated), by case."""
    out: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for name in (path or "").split(","):
        if name:
            for line in Path(name).read_text().splitlines():
                r = json.loads(line)
                out.setdefault((r["scene"], r["case"]), []).append(r)
    return out


def run(quick: bool = False, runs: int = 5) -> Section:
    """The section. ``BENCH_SEARCH_BASELINE`` (``--json`` output files of another checkout,
    comma-separated) adds that checkout's figures and the ratio of the two ratios."""
    sec = Section("search", "Shortest paths (one engine: CSR and implicit lattice)")
    sizes = [(50, 20)] if quick else [(50, 40), (100, 12)]
    rows: list[dict[str, Any]] = []
    for n, k in sizes:
        rows += measure(n, k, 1 if quick else runs)
    base = _baseline(os.environ.get("BENCH_SEARCH_BASELINE"))
    sec.add(__doc__.split("\n\n")[1].replace("\n", " "))
    head = ["scene", "points", "case", "CPU", "scipy Dijkstra (anchor)", "ratio",
            "max |diff| vs scipy"]
    if base:
        head += ["baseline ratio (median of its runs)", "ratio / baseline ratio"]
    body = []
    for r in rows:
        line = [r["scene"], f"{r['points']:,}", r["case"], f"{r['seconds'] * 1e3:.1f} ms",
                f"{r['scipy'] * 1e3:.1f} ms", f"{r['ratio']:.3g}x", f"{r['check']:.3g}"]
        if base:
            b = base.get((r["scene"], r["case"]))
            br = median([x["ratio"] for x in b]) if b else float("nan")
            line += [f"{br:.3g}x ({len(b or [])} runs)", f"{ratio(r['ratio'], br):.3g}"]
        body.append(line)
    sec.add(table(head, body))
    if base:
        rr = [ratio(r["ratio"], median([x["ratio"] for x in base[(r["scene"], r["case"])]]))
              for r in rows if (r["scene"], r["case"]) in base]
        worst = max(rr, default=float("nan"))
        sec.target("search cases within noise of the baseline: ratio to scipy <= 1.1 x the "
                   "baseline's on every case", bool(rr) and worst <= 1.1,
                   f"worst {worst:.3g}, median {median(rr):.3g} over {len(rr)} cases")
        sec.add(f"Baseline: `{os.environ.get('BENCH_SEARCH_BASELINE_LABEL', 'another checkout')}`"
                ", the same script's `--json` rows; a ratio of ratios below 1 is faster than "
                "the baseline against the same anchor.")
    sec.add(f"*machine: {machine()}; medians of {1 if quick else runs} runs.*")
    return sec


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.bench_search")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--json", action="store_true", help="the rows as JSON lines")
    args = ap.parse_args(argv)
    if args.json:
        for n, k in ([(50, 20)] if args.quick else [(50, 40), (100, 12)]):
            for r in measure(n, k, 1 if args.quick else args.runs):
                print(json.dumps(r))
        return 0
    print("\n\n".join(run(args.quick, args.runs).parts))
    return 0


if __name__ == "__main__":
    sys.exit(main())
