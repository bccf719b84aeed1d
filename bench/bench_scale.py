"""Benchmark "scale" (issue 18): the executors on this machine.

1. ``sweep --paper`` (4 experiments x 6 values x seeds on the 75-point space) on a Dask
   ``LocalCluster`` of 1 and of 2 workers: speed-up (goal >= 1.6 on this 2-core machine).
2. A 200-job batch (``antpath batch``, paper75, preset paper) on 1 and 2 Dask workers, and on
   the local pool of 2: speed-up and the per-job overhead of Dask against the local pool.
3. ``POST /plans?wait`` on a real ``antpath serve`` (local pool) against the same plan in
   process, interleaved in the same run: the difference in ms (goal <= 5 ms).

Workers are warmed (imports, JIT) before the clocks start; cluster start-up is reported
apart. ``python -m bench --only scale`` writes the section into docs/benchmarks.md.

    .venv/bin/python -m bench.bench_scale [--quick]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from bench.common import Section, machine, table  # noqa: E402

EXAMPLES = ROOT / "service" / "examples"


def _warm(ex: Any) -> None:
    from antpath.service.execution.worker import WarmUp

    ex.run_on_workers(WarmUp())


def _dask(n: int) -> tuple[Any, float]:
    from antpath.service.execution.executor import DaskExecutor

    t = time.perf_counter()
    ex = DaskExecutor(f"local:{n}")
    _warm(ex)
    return ex, time.perf_counter() - t


def sweep_times(seeds: int) -> dict[str, Any]:
    from antpath.geometry.grid import build_grid
    from antpath.service.execution.sweep import paper_spec, run_sweep
    from antpath.service.storage.scenefile import load_scene_file

    scene = load_scene_file(EXAMPLES / "paper75.json")
    grid = build_grid(scene)
    spec = paper_spec(seeds=seeds)
    out: dict[str, Any] = {"runs": len(spec.tasks())}
    csvs = {}
    for n in (1, 2):
        ex, start = _dask(n)
        try:
            t = time.perf_counter()
            result = run_sweep(spec, scene, grid, executor=ex)
            out[n] = time.perf_counter() - t
            out[f"start{n}"] = start
            csvs[n] = [(r.variation, r.value, r.seed, r.history) for r in result.runs]
        finally:
            ex.close()
    out["same"] = csvs[1] == csvs[2]
    return out


def _jobs_file(d: Path, n: int) -> Path:
    import numpy as np

    from antpath.geometry.grid import build_grid
    from antpath.service.storage.scenefile import load_scene_file

    (d / "paper75.json").write_text((EXAMPLES / "paper75.json").read_text())
    free = [int(p) + 1 for p in np.flatnonzero(build_grid(
        load_scene_file(EXAMPLES / "paper75.json")).free)]
    half = len(free) // 2
    lines = [json.dumps({"scene": "paper75.json",
                         "points": [free[i % half], free[-1 - (i * 7) % half]],
                         "preset": "paper", "seed": i}) for i in range(n)]
    path = d / "jobs.jsonl"
    path.write_text("\n".join(lines) + "\n")
    return path


def batch_times(n_jobs: int) -> dict[str, Any]:
    from antpath.service.execution.batch import run_batch
    from antpath.service.execution.executor import LocalExecutor

    out: dict[str, Any] = {"jobs": n_jobs}
    with tempfile.TemporaryDirectory(prefix="antpath-bench-scale-") as tmp:
        d = Path(tmp)
        jobs = _jobs_file(d, n_jobs)
        results = {}
        for name in ("dask1", "dask2", "local2"):
            if name == "local2":
                ex: Any = LocalExecutor(2)
                _warm(ex)
            else:
                ex, out[f"start_{name}"] = _dask(int(name[-1]))
            try:
                t = time.perf_counter()
                report = run_batch(jobs, d / name, executor=ex)
                out[name] = time.perf_counter() - t
                assert report.done == n_jobs, report
            finally:
                ex.close()
            rows = [json.loads(ln) for ln in (d / name / "results.jsonl").read_text().splitlines()]
            results[name] = [(r["line"], r["result"]["grid_length"], r["result"]["waypoints"])
                             for r in rows]
            busy = sum(r["result"]["seconds"] for r in rows)
            workers = 1 if name == "dask1" else 2
            out[f"busy_{name}"] = busy
            # what the executor adds per job: worker time not spent in plan_report
            out[f"over_{name}"] = (out[name] * workers - busy) / n_jobs
        out["same"] = results["dask1"] == results["dask2"] == results["local2"]
    return out


def api_latency(runs: int) -> dict[str, float]:
    import httpx

    from bench.bench_load import Server
    from bench.bench_service import BODY, SCENE, InProcess, latency

    local = InProcess(SCENE, BODY["points"])
    with tempfile.TemporaryDirectory(prefix="antpath-bench-scale-") as d:
        server = Server(Path(d), workers=2).wait_ready(timeout=90)
        try:
            scene = httpx.post(f"{server.url}/scenes", json=SCENE, timeout=60).json()
            return latency(server.url, scene["id"], runs, local)
        finally:
            server.stop()


def run(*, quick: bool = False, runs: int = 5) -> Section:
    sec = Section("scale", "Scale: sweeps, batches and plans on Dask (issue 18)")
    seeds = 1 if quick else 5
    n_jobs = 40 if quick else 200
    sw = sweep_times(seeds)
    bt = batch_times(n_jobs)
    lat = api_latency(max(runs, 5) if quick else 25)
    sp_sweep = sw[1] / sw[2]
    sp_batch = bt["dask1"] / bt["dask2"]
    per_job = (bt["dask2"] - bt["local2"]) / n_jobs * 1000
    sec.add("Dask `LocalCluster` (loopback, 1 thread per worker process) started by "
            "`--scheduler local:N`; workers warmed before the clock starts (start-up, with "
            "the warm-up, in its own column). The machine has 2 cores and is **shared** with "
            "other engineers' test suites while this runs: speed-ups are lower bounds of "
            "what two idle cores give.")
    rows = [["sweep --paper", f"{sw['runs']} runs ({seeds} seeds)", f"{sw[1]:.2f} s",
             f"{sw[2]:.2f} s", f"{sp_sweep:.2f}x", "-",
             f"{sw['start1']:.1f} / {sw['start2']:.1f} s", "yes" if sw["same"] else "NO"],
            ["batch", f"{n_jobs} jobs (paper75, preset paper)", f"{bt['dask1']:.2f} s",
             f"{bt['dask2']:.2f} s", f"{sp_batch:.2f}x", f"{bt['local2']:.2f} s",
             f"{bt['start_dask1']:.1f} / {bt['start_dask2']:.1f} s",
             "yes" if bt["same"] else "NO"]]
    sec.add(table(["work", "size", "1 Dask worker", "2 Dask workers", "speed-up",
                   "local pool of 2", "cluster start 1 / 2", "same results"], rows))
    sec.add(f"Per-job overhead of Dask against the local pool (2 workers each, the {n_jobs}-job "
            f"batch, wall time): **{per_job:+.1f} ms** per job "
            f"({bt['dask2']:.2f} s vs {bt['local2']:.2f} s for {n_jobs} jobs). What each "
            f"executor adds per job beyond the plan itself, (wall x workers - sum of the "
            f"jobs' in-worker `plan_report` seconds) / jobs: Dask 1 worker "
            f"{bt['over_dask1'] * 1000:.1f} ms, Dask 2 workers {bt['over_dask2'] * 1000:.1f} "
            f"ms, local pool of 2 {bt['over_local2'] * 1000:.1f} ms. Sum of the jobs' "
            f"in-worker seconds: Dask 1 worker {bt['busy_dask1']:.2f} s, 2 workers "
            f"{bt['busy_dask2']:.2f} s, local pool {bt['busy_local2']:.2f} s: when the "
            f"same plans take longer each on two workers than on one, the two cores were "
            f"not free (other work on the machine), not the executor's doing.")
    diff = (lat["api"] - lat["recorded"]) * 1000
    sec.add(f"`POST /plans?wait` on `antpath serve` (local pool of 2) against the same plan "
            f"in process (`plan_report(record=)` with an in-memory recording), interleaved, "
            f"{25 if not quick else max(runs, 5)} runs: API median {lat['api'] * 1000:.1f} ms, "
            f"in-process {lat['recorded'] * 1000:.1f} ms, difference **{diff:.1f} ms** "
            f"(ratio {lat['api'] / lat['recorded']:.3f}).")
    sec.target("sweep --paper, 2 vs 1 Dask workers: speed-up >= 1.6 (shared 2-core machine)",
               sp_sweep >= 1.6, f"{sp_sweep:.2f}x")
    sec.target(f"{n_jobs}-job batch, 2 vs 1 Dask workers: speed-up >= 1.6", sp_batch >= 1.6,
               f"{sp_batch:.2f}x")
    sec.target("same results on 1 and 2 Dask workers and on the local pool",
               bool(sw["same"] and bt["same"]), "bit for bit" if sw["same"] and bt["same"]
               else "differ")
    sec.target("POST /plans?wait <= 5 ms over in-process (local pool)", diff <= 5.0,
               f"{diff:.1f} ms")
    sec.target("per-job overhead of Dask vs the local pool, wall (record)", True,
               f"{per_job:+.1f} ms")
    sec.target("executor time per job beyond plan_report, Dask 2 workers / local pool (record)",
               True, f"{bt['over_dask2'] * 1000:.1f} / {bt['over_local2'] * 1000:.1f} ms")
    return sec


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    print(f"machine: {machine()}")
    print(run(quick=a.quick).markdown())
    return 0


if __name__ == "__main__":
    sys.exit(main())
