"""antpath against OMPL 2.x sampling planners in the same world, for the same start and goal.

State validity: :meth:`geometry.collision.World.points_blocked` (the same exact tool-vs-shape test
the grid uses); motion validity: :meth:`World.segments_free`, exact for the swept tool (finer
than any grid pitch). Planners: RRT*, BIT*, PRM* with the path-length objective, budgets of 1 s
and 5 s (5 s only on the exact-answer scenes), seeds via ``ompl.util.RNG.setSeed``, then
``SimpleSetup.simplifySolution`` followed by ``PathSimplifier.simplifyMax`` (OMPL's strongest
simplifier: shortcuts, rope shortcuts, vertex collapse until nothing improves). Every simplified
path is certified with ``World.certify`` (FCL). antpath: ``service.planning.plan_report`` (what
``plan_report`` renders) with the default preset (taut stage, certified), the same with
``smoothing="shortcut"`` (the vertex shortcut alone), and a reference run with a taut budget
of 100,000 tests; the taut stage's own time is ``PlanResult.taut_seconds`` of the same plan.
The exact-answer scenes (``bench/exact_scenes.py``: one box, a wall with one hole, a slot)
have a known shortest path.
The runs are also written in OMPL's benchmark log format (``docs/ompl-benchmark*.log``,
loadable by ``ompl_benchmark_statistics.py`` and Planner Arena).

Standalone: ``.venv/bin/python -m bench.bench_ompl [--quick]``.
"""

from __future__ import annotations

import argparse
import datetime
import socket
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from bench.common import Section, fmt_s, fmt_x, machine, median, ratio, table  # noqa: E402
from bench.exact_scenes import EXACT_SCENES  # noqa: E402

PLANNERS = ("RRTstar", "BITstar", "PRMstar")
STATUS = ("Unknown status", "Invalid start", "Invalid goal", "Unrecognized goal type",
          "Timeout", "Approximate solution", "Exact solution", "Crash", "Abort", "Infeasible")
QUERIES = {  # scene name in bench_aco -> (from waypoint, to waypoint)
    "paper-like": (0, 3),
    "workcell50-4": (0, 1),
}


def ompl_available() -> str | None:
    try:
        import ompl  # noqa: F401
        from ompl import base, geometric, util  # noqa: F401
    except ImportError as exc:
        return str(exc)
    return None


def _setup(world: Any, lo: np.ndarray, hi: np.ndarray, a: np.ndarray, b: np.ndarray) -> Any:
    from ompl import base as ob
    from ompl import geometric as og

    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    for i in range(3):
        bounds.setLow(i, float(lo[i]))
        bounds.setHigh(i, float(hi[i]))
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)

    def valid(s: Any) -> bool:
        return not bool(world.points_blocked(np.array([[s[0], s[1], s[2]]]))[0])

    ss.setStateValidityChecker(valid)
    si = ss.getSpaceInformation()

    class Exact(ob.MotionValidator):  # type: ignore[misc]
        def checkMotion(self, s1: Any, s2: Any, *rest: Any) -> bool:
            return bool(world.segments_free(np.array([[s1[0], s1[1], s1[2]]]),
                                            np.array([[s2[0], s2[1], s2[2]]]))[0])

    mv = Exact(si)
    si.setMotionValidator(mv)
    start, goal = space.allocState(), space.allocState()
    for i in range(3):
        start[i] = float(a[i])
        goal[i] = float(b[i])
    ss.setStartAndGoalStates(start, goal)
    ss.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    return ss, si, mv, (space, start, goal)


def _path_xyz(path: Any) -> np.ndarray:
    return np.array([[path.getState(i)[j] for j in range(3)]
                     for i in range(path.getStateCount())])


def _query(name: str) -> tuple[Any, Any, np.ndarray, np.ndarray, str, float | None]:
    """(scene, grid, start, goal, description, exact shortest length or None)."""
    if name in EXACT_SCENES:
        from antpath.geometry.grid import build_grid
        from antpath.geometry.scene import parse_scene
        from bench.exact_scenes import exact_length, exact_scene

        doc, a, b = exact_scene(name)
        scene = parse_scene(doc)
        grid = build_grid(scene)
        pa, pb = (grid.points[grid.locate(p[None])[0]] for p in (a, b))
        tool = doc["tool"]
        descr = (f"exact-answer scene '{name}', {'x'.join(map(str, doc['cells']))} cells, "
                 f"tool {tool}")
        return scene, grid, pa, pb, descr, exact_length(name)
    from bench.bench_aco import bench_scene

    scene, grid, wps, descr = bench_scene(name)
    i, j = QUERIES[name]
    return scene, grid, grid.points[wps[i]], grid.points[wps[j]], descr, None


def _antpath_runs(scene: Any, grid: Any, world: Any, a: np.ndarray, b: np.ndarray,
                  seeds: int, **opts: Any) -> list[dict[str, Any]]:
    from antpath.request import PlanRequest
    from antpath.service.execution.planning import plan_report

    req = PlanRequest(waypoints=(tuple(map(float, a)), tuple(map(float, b))), preset="default",
                      **opts)
    plan_report(scene, grid, replace(req, seed=99), world=world)  # warm-up
    out = []
    for seed in range(seeds):
        t = time.perf_counter()
        report = plan_report(scene, grid, replace(req, seed=seed), world=world)
        el = time.perf_counter() - t
        doc = report.to_doc()
        out.append({"time": el, "length": doc["length"], "grid_length": doc["grid_length"],
                    "segments": len(doc["waypoints"]) - 1, "clearance": doc["min_clearance"],
                    "gain": sum(leg["taut_gain"] for leg in doc["legs"]),
                    "taut_time": report.result.taut_seconds})
    return out


def run_query(name: str, budgets: tuple[float, ...], seeds: int) -> dict[str, Any]:
    from ompl import geometric as og
    from ompl import util as ou

    from antpath.geometry.collision import World

    scene, grid, a, b, descr, exact = _query(name)
    world = World(scene)
    straight = float(np.linalg.norm(b - a))
    ant = _antpath_runs(scene, grid, world, a, b, seeds)
    vertex = _antpath_runs(scene, grid, world, a, b, seeds, smoothing="shortcut")
    ref = _antpath_runs(scene, grid, world, a, b, 1, taut_budget=100_000)[0]
    ou.setLogLevel(ou.LOG_NONE)
    ss, si, mv, keep = _setup(world, grid.workspace_min, grid.workspace_max, a, b)
    runs: dict[tuple[str, float], list[dict[str, Any]]] = {}
    t_all = time.perf_counter()
    for budget in budgets:
        for pname in PLANNERS:
            for seed in range(seeds):
                ou.RNG.setSeed(seed + 1)
                ss.clear()
                planner = getattr(og, pname)(si)
                ss.setPlanner(planner)
                mv.resetMotionCounter()
                t = time.perf_counter()
                status = ss.solve(budget)
                el = time.perf_counter() - t
                exact_sol = bool(ss.haveExactSolutionPath())
                r: dict[str, Any] = {"time": el, "status": int(status), "solved": exact_sol,
                                     "valid_fraction": float(mv.getValidMotionFraction()),
                                     "length": float("nan"), "simplified": float("nan"),
                                     "simplify_time": float("nan"), "certified": False,
                                     "segments": 0}
                if ss.haveSolutionPath():
                    r["length"] = float(ss.getSolutionPath().length())
                    t = time.perf_counter()
                    ss.simplifySolution()
                    p = ss.getSolutionPath()
                    ss.getPathSimplifier().simplifyMax(p)
                    r["simplify_time"] = time.perf_counter() - t
                    r["simplified"] = float(p.length())
                    r["segments"] = int(p.getStateCount()) - 1
                    r["certified"] = bool(world.certify(_path_xyz(p)).safe) and exact_sol
                runs.setdefault((pname, budget), []).append(r)
    del keep
    return {"name": name, "descr": descr, "start": a.tolist(), "goal": b.tolist(),
            "straight": straight, "antpath": ant, "vertex": vertex, "reference": ref,
            "exact": exact, "ompl": runs, "budgets": budgets, "seeds": seeds,
            "wall": time.perf_counter() - t_all, "pitch": grid.pitch.tolist()}


def _solved_median(rs: list[dict[str, Any]], key: str) -> float:
    xs = [r[key] for r in rs if r["solved"] and r[key] == r[key]]
    return median(xs) if len(xs) * 2 > len(rs) else float("nan")


def write_log(q: dict[str, Any], path: Path) -> None:
    """One OMPL benchmark experiment (the text format of ompl::tools::Benchmark)."""
    import ompl

    version = getattr(ompl, "__version__", "2.0.1")
    budget = max(q["budgets"])
    lines = [f"OMPL version {version}", f"Experiment antpath_{q['name']}",
             "2 experiment properties",
             f"start STRING = {' '.join(f'{x:.6g}' for x in q['start'])}",
             f"goal STRING = {' '.join(f'{x:.6g}' for x in q['goal'])}",
             f"Running on {socket.gethostname() or 'UNKNOWN'}",
             f"Starting at {datetime.datetime.now().strftime('%Y-%m-%d %H:%M:%S')}",
             "<<<|", f"Scene {q['descr']}; state validity World.points_blocked, motion "
             "validity World.segments_free (exact); path length objective. Planner names "
             "carry their time budget; antpath_default is service.planning.plan_report "
             "(default preset, smoothed, certified; its certificate is plan_report's).", "|>>>",
             "<<<|", machine(), "|>>>",
             f"{q['seeds']} is the random seed",
             f"{budget:g} seconds per run", "8192 MB per run",
             f"{q['seeds']} runs per planner",
             f"{q['wall']:.3f} seconds spent to collect the data",
             "1 enum type", "status|" + "|".join(STATUS)]
    planners: list[tuple[str, list[dict[str, str]]]] = []
    for (pname, b), rs in q["ompl"].items():
        rows = []
        for r in rs:
            d = {"time REAL": f"{r['time']:.6f}", "status ENUM": str(r["status"]),
                 "solved BOOLEAN": str(int(r["solved"])),
                 "valid segment fraction REAL": f"{r['valid_fraction']:.6f}",
                 "correct solution BOOLEAN": str(int(r["certified"]))}
            if r["length"] == r["length"]:
                d.update({"solution length REAL": f"{r['length']:.9g}",
                          "simplified solution length REAL": f"{r['simplified']:.9g}",
                          "simplification time REAL": f"{r['simplify_time']:.6f}",
                          "simplified solution segments INTEGER": str(r["segments"])})
            rows.append(d)
        planners.append((f"geometric_{pname}_{b:g}s", rows))
    ant_rows = [{"time REAL": f"{r['time']:.6f}", "status ENUM": "6", "solved BOOLEAN": "1",
                 "correct solution BOOLEAN": "1",
                 "solution length REAL": f"{r['grid_length']:.9g}",
                 "simplified solution length REAL": f"{r['length']:.9g}",
                 "simplified solution segments INTEGER": str(r["segments"])}
                for r in q["antpath"]]
    planners.append(("antpath_default", ant_rows))
    lines.append(f"{len(planners)} planners")
    for pname, rows in planners:
        lines.append(pname)
        lines.append("0 common properties")
        props = sorted({k for r in rows for k in r})
        lines.append(f"{len(props)} properties for each run")
        lines += props
        lines.append(f"{len(rows)} runs")
        for r in rows:
            lines.append("".join(f"{r.get(k, '')}; " for k in props))
        lines.append(".")
    path.write_text("\n".join(lines) + "\n")


def check_log(path: Path) -> str:
    """Parse the log with OMPL's own reader (ompl.tools.readBenchmarkLog)."""
    try:
        import contextlib
        import io
        import sqlite3

        from ompl.tools import readBenchmarkLog

        with tempfile.TemporaryDirectory() as d:
            db = str(Path(d) / "b.db")
            with contextlib.redirect_stdout(io.StringIO()):
                readBenchmarkLog(db, [str(path)], False)
            n = sqlite3.connect(db).execute("SELECT COUNT(*) FROM runs").fetchone()[0]
        return f"parsed by ompl.tools.readBenchmarkLog: {n} runs"
    except Exception as exc:  # noqa: BLE001 - reported, never fatal
        return f"NOT parsed by ompl.tools.readBenchmarkLog: {exc!r}"


def _rows(q: dict[str, Any]) -> tuple[list[list[Any]], float]:
    """The table of one query and the best median simplified OMPL length after 5 s."""
    seeds = q["seeds"]

    def ant_row(label: str, rs: list[dict[str, Any]], *, stage: bool) -> list[Any]:
        length = median([r["length"] for r in rs])
        return [label, "-", f"{len(rs)}/{len(rs)}",
                f"{median([r['grid_length'] for r in rs]):.6g}", f"{length:.6g}",
                fmt_x(ratio(length, q["straight"])), "-",
                fmt_s(median([r["taut_time"] for r in rs])) if stage else "-",
                fmt_s(median([r["time"] for r in rs])), "-", f"{len(rs)}/{len(rs)}"]

    rows = [["straight line (lower bound)", "-", "-", "-", f"{q['straight']:.6g}", "1x", "-",
             "-", "-", "-", "-"]]
    if q["exact"] is not None:
        rows.append(["exact shortest path", "-", "-", "-", f"{q['exact']:.6g}",
                     fmt_x(ratio(q["exact"], q["straight"])), "-", "-", "-", "-", "-"])
    rows += [ant_row("antpath vertex shortcut (`smoothing=shortcut`)", q["vertex"],
                     stage=False),
             ant_row("antpath default (taut)", q["antpath"], stage=True),
             ant_row("antpath taut, budget 100000 (reference)", [q["reference"]],
                     stage=True)]
    best5 = float("nan")
    ant_t = median([r["time"] for r in q["antpath"]])
    for (pname, b), rs in q["ompl"].items():
        solved = sum(r["solved"] for r in rs)
        simp = _solved_median(rs, "simplified")
        st = median([r["simplify_time"] for r in rs if r["simplify_time"] == r[
            "simplify_time"]])
        tt = median([r["time"] + (r["simplify_time"] if r["simplify_time"] == r[
            "simplify_time"] else 0.0) for r in rs])
        rows.append([pname, f"{b:g} s", f"{solved}/{len(rs)}",
                     f"{_solved_median(rs, 'length'):.6g}", f"{simp:.6g}",
                     fmt_x(ratio(simp, q["straight"])),
                     fmt_s(median([r["time"] for r in rs])), fmt_s(st), fmt_s(tt),
                     fmt_x(ratio(tt, ant_t)),
                     f"{sum(r['certified'] for r in rs)}/{len(rs)}"])
        if b == max(q["budgets"]) and simp == simp:
            best5 = simp if best5 != best5 else min(best5, simp)
    del seeds
    return rows, best5


def run(*, quick: bool = False, runs: int = 5, docs: Path | None = None) -> Section:
    sec = Section("ompl", "antpath vs OMPL 2.x (RRT*, BIT*, PRM*)")
    err = ompl_available()
    if err:
        sec.add(f"OMPL not importable ({err}); install the `bench` extra: "
                "`.venv/bin/pip install -c constraints.txt 'ompl==2.0.1'`.")
        sec.target("taut length <= 0.99 x best OMPL median (5 s), every scene", None,
                   "OMPL missing")
        return sec
    seeds = 2 if quick else runs
    names = ["paper-like", "box"] if quick else [*QUERIES, *EXACT_SCENES]
    sec.add(__doc__.split("\n\n")[1].replace("\n", " ") +
            f" Median over {seeds} seeds; OMPL lengths are medians over the runs that found an "
            "exact solution (`solved`); `certified` counts simplified paths FCL confirms "
            "collision-free. OMPL time = wall time of `solve` (the full budget for these "
            "optimizing planners) + simplification; antpath time = `plan_report` (grid "
            "already built; its pre-processing is in the table above), `taut stage` its "
            "part spent in the taut stage (any-angle search and tautening).")
    summary = []
    for name in names:
        budgets = (0.5,) if quick else ((5.0,) if name in EXACT_SCENES else (1.0, 5.0))
        t = time.perf_counter()
        q = run_query(name, budgets, seeds)
        print(f"  ompl {name}: {time.perf_counter() - t:.0f} s", flush=True)
        rows, best = _rows(q)
        where = (f"; waypoint {QUERIES[name][0] + 1} -> {QUERIES[name][1] + 1}"
                 if name in QUERIES else "")
        sec.add(f"### {name}: {q['descr']}{where}, start {np.round(q['start'], 4).tolist()}, "
                f"goal {np.round(q['goal'], 4).tolist()}\n\n" +
                table(["planner", "budget", "solved", "length (raw / grid)",
                       "simplified / smoothed", "/ straight line", "solve", "simplify or "
                       "taut stage", "total time", "time / antpath", "certified"], rows))
        taut = median([r["length"] for r in q["antpath"]])
        stage = median([r["taut_time"] for r in q["antpath"]])
        known = min([x for x in (q["exact"], q["reference"]["length"], taut, best)
                     if x is not None and x == x])
        summary.append((name, taut, best, known, stage, q["exact"],
                        median([r["length"] for r in q["vertex"]])))
        if docs is not None and name in QUERIES:
            fname = "ompl-benchmark.log" if name == "workcell50-4" or quick else \
                f"ompl-benchmark-{name}.log"
            write_log(q, docs / fname)
            sec.add(f"OMPL benchmark log: `docs/{fname}` ({check_log(docs / fname)}).")
    budget = 5.0 if not quick else 0.5
    for name, taut, best, known, stage, exact, vertex in summary:
        close = best == best and best <= known * 1.01
        if close:
            ok = taut <= known * 1.001
            what = (f"{name}: taut length within 0.1 % of the shortest known (OMPL is within "
                    "1 % of it)")
        else:
            ok = best == best and taut <= 0.99 * best
            what = f"{name}: taut length <= 0.99 x the best OMPL median ({budget:g} s)"
        sec.target(what, ok, f"taut {taut:.6g}, best OMPL {best:.6g} "
                   f"({fmt_x(ratio(taut, best))}), shortest known {known:.6g} "
                   f"(+{100 * (taut / known - 1):.3f} %), vertex shortcut {vertex:.6g}")
        sec.target(f"{name}: taut stage <= 1/20 of the planner's {budget:g} s", stage <= budget
                   / 20, f"{fmt_s(stage)} ({fmt_x(ratio(stage, budget))})")
        if exact is not None:
            sec.target(f"{name}: within 0.5 % of the exact shortest path", taut <= exact *
                       1.005, f"taut {taut:.6g}, exact {exact:.6g} "
                       f"(+{100 * (taut / exact - 1):.4f} %)")
    return sec


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--runs", type=int, default=5)
    a = ap.parse_args()
    print(run(quick=a.quick, runs=a.runs, docs=Path(tempfile.mkdtemp())).markdown())


if __name__ == "__main__":
    main()
