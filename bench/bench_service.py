"""Benchmark of the REST API over loopback (a real uvicorn started here).

1. Latency: POST /plans?wait on the paper's 75-point space (grid cached, manual mode, the
   paper's parameters, points 1 -> 50 as in Figure 8a) against the same plan in-process
   (plan_report(record=) with an in-memory recording; the world and grid already built). Target:
   ratio of medians <= 1.2.
2. Load: 16 concurrent clients for a bounded time, each looping POST /plans?wait (the same
   plan) with a GET of the plan in between; errors counted, throughput reported.

    .venv/bin/python -m bench.bench_service [--runs 15] [--seconds 20] [--workers 2]
"""

from __future__ import annotations

import argparse
import io
import json
import os
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import httpx

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "service" / "examples"
SCENE = json.loads((EXAMPLES / "paper75.json").read_text())
BODY: dict[str, Any] = {"points": [1, 50], "mode": "manual", "preset": "paper", "seed": 1}
#: a larger space: the RS010N-reach workcell (20 x 28 x 20 cells), corner to corner
WORKCELL = json.loads((EXAMPLES / "rs010n.json").read_text())

try:
    from bench.bench_load import Server
    from bench.common import machine
except ImportError:  # run as a script
    sys.path.insert(0, str(ROOT))
    from bench.bench_load import Server
    from bench.common import machine


class InProcess:
    """The same plan without the API: scene, world and grid built once."""

    def __init__(self, doc: dict[str, Any], points: list[int] | None = None) -> None:
        import numpy as np

        from antpath.geometry.collision import World
        from antpath.geometry.grid import build_grid
        from antpath.geometry.scene import parse_scene
        from antpath.request import PlanRequest

        self.scene = parse_scene(doc)
        self.world = World(self.scene)
        self.grid = build_grid(self.scene, world=self.world)
        if points is None:  # first and last free point
            free = np.flatnonzero(self.grid.free)
            points = [int(free[0]) + 1, int(free[-1]) + 1]
        self.body = {**BODY, "points": points}
        self.req = PlanRequest(points=tuple(points), mode="manual", preset="paper", seed=1)
        self.recorded()  # warm-up (numba)

    def recorded(self) -> float:
        from antpath.service.execution.planning import plan_report

        t = time.perf_counter()
        plan_report(self.scene, self.grid, self.req, record=io.BytesIO(), world=self.world)
        return time.perf_counter() - t

    def plain(self) -> float:
        from antpath.service.execution.planning import plan_report

        t = time.perf_counter()
        plan_report(self.scene, self.grid, self.req, world=self.world)
        return time.perf_counter() - t


def latency(base: str, scene_id: str, runs: int, local: InProcess) -> dict[str, float]:
    """Medians of API, in-process (recorded) and plan_report, interleaved run by run so that
    other load on the machine hits all three alike."""
    api, rec, plain = [], [], []
    with httpx.Client(base_url=base, timeout=120) as c:
        body = {**local.body, "scene_id": scene_id}
        for _ in range(2):
            c.post("/plans?wait=120", json=body)
        for _ in range(runs):
            t = time.perf_counter()
            r = c.post("/plans?wait=120", json=body)
            api.append(time.perf_counter() - t)
            assert r.status_code == 201 and r.json()["status"] == "done", r.text
            rec.append(local.recorded())
            plain.append(local.plain())
    return {"api": statistics.median(api), "recorded": statistics.median(rec),
            "plain": statistics.median(plain)}


def load(base: str, scene_id: str, clients: int, seconds: float) -> dict[str, Any]:
    stop = time.monotonic() + seconds
    lock = threading.Lock()
    lat: list[float] = []
    errors: list[str] = []
    requests = 0

    def client() -> None:
        nonlocal requests
        with httpx.Client(base_url=base, timeout=300) as c:
            while time.monotonic() < stop:
                t = time.perf_counter()
                try:
                    r = c.post("/plans?wait=300", json={**BODY, "scene_id": scene_id})
                    ok = r.status_code == 201 and r.json()["status"] == "done"
                    g = c.get(f"/plans/{r.json()['id']}")
                    ok = ok and g.status_code == 200
                except (httpx.HTTPError, ValueError, KeyError) as exc:
                    ok, r = False, None  # type: ignore[assignment]
                    with lock:
                        errors.append(repr(exc))
                dt = time.perf_counter() - t
                with lock:
                    requests += 2
                    if ok:
                        lat.append(dt)
                    elif r is not None:
                        errors.append(f"{r.status_code} {r.text[:200]}")

    t0 = time.perf_counter()
    threads = [threading.Thread(target=client) for _ in range(clients)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    wall = time.perf_counter() - t0
    lat.sort()
    return {"clients": clients, "seconds": wall, "plans": len(lat), "requests": requests,
            "errors": len(errors), "first_error": errors[0] if errors else None,
            "plans_per_s": len(lat) / wall, "requests_per_s": requests / wall,
            "p50": lat[len(lat) // 2] if lat else None,
            "p95": lat[int(len(lat) * 0.95)] if lat else None}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=15)
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--clients", type=int, default=16)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = ap.parse_args()

    print(f"machine: {machine()}")
    local = InProcess(SCENE, BODY["points"])
    cell = InProcess(WORKCELL)
    with tempfile.TemporaryDirectory(prefix="antpath-bench-") as d:
        server = Server(Path(d), workers=args.workers).wait_ready(timeout=60)
        try:
            base = server.url
            scene = httpx.post(f"{base}/scenes", json=SCENE, timeout=60).json()
            lat = latency(base, scene["id"], args.runs, local)
            t_api, t_rec, t_plain = lat["api"], lat["recorded"], lat["plain"]
            wc = httpx.post(f"{base}/scenes", json=WORKCELL, timeout=120).json()
            lat_wc = latency(base, wc["id"], max(5, args.runs // 3), cell)
            stats = load(base, scene["id"], args.clients, args.seconds)
        finally:
            server.stop()
    print("scene: paper75 (75 points, 5x5x3, connectivity paper), points 1 -> 50, "
          "manual, preset paper (100 colonies x 40 ants), grid cached")
    print(f"in-process plan_report (with recording): median {t_rec * 1000:.1f} ms "
          f"(plan_report without recording {t_plain * 1000:.1f} ms), {args.runs} runs, "
          "interleaved with the API runs")
    print(f"POST /plans?wait over loopback: median {t_api * 1000:.1f} ms, {args.runs} runs, "
          f"{args.workers} workers")
    print(f"ratio API / in-process: {t_api / t_rec:.3f} (target <= 1.2); vs plan_report "
          f"{t_api / t_plain:.3f}")
    print(f"workcell rs010n ({' x '.join(map(str, cell.grid.cells))} cells, points "
          f"{cell.body['points'][0]} -> {cell.body['points'][1]}, preset paper): API median "
          f"{lat_wc['api'] * 1000:.0f} ms, in-process {lat_wc['recorded'] * 1000:.0f} ms, "
          f"ratio {lat_wc['api'] / lat_wc['recorded']:.3f}")
    p50 = f"{stats['p50'] * 1000:.0f}" if stats["p50"] else "-"
    p95 = f"{stats['p95'] * 1000:.0f}" if stats["p95"] else "-"
    print(f"load: {stats['clients']} clients for {stats['seconds']:.1f} s: {stats['plans']} "
          f"plans ({stats['plans_per_s']:.2f} plans/s, {stats['requests_per_s']:.2f} req/s), "
          f"{stats['errors']} errors, plan+get latency p50 {p50} ms p95 {p95} ms")
    if stats["errors"]:
        print(f"first error: {stats['first_error']}")
    return 1 if stats["errors"] else 0


if __name__ == "__main__":
    sys.exit(main())
