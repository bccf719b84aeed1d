"""Bounded load test of the REST API over loopback (a real ``antpath serve`` started here).

N concurrent clients for a bounded time, each looping over a random mix of

* mesh uploads (fresh random convex hulls, so each one is stored; 1 in 8 a malformed file
  that must get a 4xx),
* scene builds (new random box/sphere scenes on a small grid, some using an uploaded mesh;
  1 in 10 a malformed scene that must get a 4xx),
* plans (``POST /plans?wait=30`` on a built scene, small colonies; 1 in 10 with a waypoint
  outside the workspace that must get a 422),
* reads (GET of the listings, a plan, its waypoints, its recording).

Counted: requests per kind, latencies, every 5xx and transport error (must be zero), every
4xx that the client did not provoke (must be zero), and the RSS of the server process tree
(the API process and its pool), sampled every 0.5 s. Memory growth is the RSS at the end
minus the RSS after the warm-up phase (the first 20 % of the run), against a stated bound.

    .venv/bin/python -m bench.bench_load [--clients 32] [--seconds 60] [--workers 2]
                                         [--rss-growth-mib 300] [--json FILE]

Exit status 1 when an error occurred or memory grew past the bound. :class:`Server` and
:func:`run_load` are also used by ``tests/service/test_faults.py``.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import httpx

ROOT = Path(__file__).resolve().parents[1]
MiB = 1024 * 1024


# ----------------------------------------------------------------------------- the server


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def tree_pids(pid: int) -> list[int]:
    """``pid`` and all its descendants (from /proc)."""
    children: dict[int, list[int]] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                stat = f.read()
        except OSError:
            continue
        ppid = int(stat[stat.rindex(")") + 2:].split()[1])
        children.setdefault(ppid, []).append(int(entry))
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        out.append(p)
        todo.extend(children.get(p, []))
    return out


def rss_bytes(pid: int) -> int:
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


class Server:
    """``antpath serve --data DIR --port P`` on 127.0.0.1 as a subprocess.

    ``extra_env`` is added to the environment (e.g. test hooks); ``stop()`` sends SIGTERM,
    ``kill()`` SIGKILL to the whole process group (the API and its pool).
    """

    def __init__(self, data: Path, *, workers: int = 2, port: int | None = None,
                 max_upload: int | None = None, extra_env: dict[str, str] | None = None,
                 log: Path | None = None) -> None:
        self.data = Path(data)
        self.port = port or free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        args = [sys.executable, "-m", "antpath.service.cli.main", "serve", "--host", "127.0.0.1",
                "--port", str(self.port), "--data", str(self.data), "--workers", str(workers),
                "--log-level", "warning"]
        if max_upload is not None:
            args += ["--max-upload", str(max_upload)]
        env = {**os.environ, "PYTHONPATH": str(ROOT), **(extra_env or {})}
        self.log_path = log
        out = open(log, "ab") if log else subprocess.DEVNULL  # noqa: SIM115
        self.proc = subprocess.Popen(args, env=env, cwd=str(ROOT), stdout=out, stderr=out,
                                     start_new_session=True)

    def wait_ready(self, timeout: float = 90.0) -> Server:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            try:
                if httpx.get(f"{self.url}/healthz", timeout=2).status_code == 200:
                    return self
            except httpx.HTTPError:
                pass
            if self.proc.poll() is not None:
                raise RuntimeError(f"the server exited with {self.proc.returncode}")
            time.sleep(0.1)
        self.kill()
        raise RuntimeError(f"the server did not start within {timeout} s")

    def pids(self) -> list[int]:
        return tree_pids(self.proc.pid) if self.proc.poll() is None else []

    def rss(self) -> int:
        return sum(rss_bytes(p) for p in self.pids())

    def kill(self) -> None:
        """SIGKILL the server and its workers at once (no clean-up runs)."""
        if self.proc.poll() is None:
            pids = self.pids()
            for p in pids:
                try:
                    os.kill(p, signal.SIGKILL)
                except ProcessLookupError:
                    pass
        self.proc.wait(10)

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(20)
            except subprocess.TimeoutExpired:
                self.kill()

    def __enter__(self) -> Server:
        return self.wait_ready()

    def __exit__(self, *exc: Any) -> None:
        self.stop()


# ----------------------------------------------------------------------------- the load


def _stl(points: Any) -> bytes:
    import numpy as np
    import trimesh

    out = trimesh.convex.convex_hull(np.asarray(points)).export(file_type="stl")
    return out if isinstance(out, bytes) else out.encode()


BAD_MESH = b"\x89PNG\r\n\x1a\n" + b"\0" * 64
BAD_SCENE = {"workspace": {"min": [0, 0, 0], "max": [4, 4, -4]}, "cells": [4, 4, 4]}


@dataclass
class Tally:
    counts: dict[str, int] = field(default_factory=dict)
    latencies: dict[str, list[float]] = field(default_factory=dict)
    provoked_4xx: int = 0
    unexpected: list[str] = field(default_factory=list)    # 5xx, transport errors, odd 4xx
    lock: threading.Lock = field(default_factory=threading.Lock)

    def add(self, kind: str, seconds: float) -> None:
        with self.lock:
            self.counts[kind] = self.counts.get(kind, 0) + 1
            self.latencies.setdefault(kind, []).append(seconds)

    def error(self, msg: str) -> None:
        with self.lock:
            if len(self.unexpected) < 200:
                self.unexpected.append(msg)


class Client(threading.Thread):
    def __init__(self, url: str, idx: int, end: float, tally: Tally, shared: dict[str, Any],
                 colonies: int) -> None:
        super().__init__(daemon=True)
        self.url, self.end, self.tally, self.shared = url, end, tally, shared
        self.rng = random.Random(1000 + idx)
        self.colonies = colonies

    def call(self, kind: str, method: str, path: str, *, expect: tuple[int, ...],
             provoked: bool = False, **kw: Any) -> httpx.Response | None:
        t = time.perf_counter()
        try:
            r = self.http.request(method, path, **kw)
        except httpx.HTTPError as exc:
            self.tally.error(f"{kind}: {type(exc).__name__}: {exc}")
            return None
        self.tally.add(kind, time.perf_counter() - t)
        if r.status_code not in expect:
            self.tally.error(f"{kind}: {method} {path} -> {r.status_code} {r.text[:200]}")
            return None
        if provoked:
            if not r.headers.get("content-type", "").startswith("application/problem+json"):
                self.tally.error(f"{kind}: a {r.status_code} without problem JSON")
            with self.tally.lock:
                self.tally.provoked_4xx += 1
        return r

    def run(self) -> None:
        with httpx.Client(base_url=self.url, timeout=120) as self.http:
            while time.monotonic() < self.end:
                k = self.rng.random()
                if k < 0.2:
                    self.upload()
                elif k < 0.35:
                    self.scene()
                elif k < 0.75:
                    self.plan()
                else:
                    self.read()

    def upload(self) -> None:
        if self.rng.random() < 0.125:
            self.call("upload-bad", "POST", "/meshes", files={"file": ("bad.stl", BAD_MESH)},
                      expect=(422,), provoked=True)
            return
        pts = [[self.rng.uniform(-1, 1) for _ in range(3)] for _ in range(12)]
        r = self.call("upload", "POST", "/meshes", files={"file": ("hull.stl", _stl(pts))},
                      expect=(200, 201))
        if r is not None:
            with self.tally.lock:
                self.shared["meshes"].append(r.json()["id"])

    def scene(self) -> None:
        if self.rng.random() < 0.1:
            self.call("scene-bad", "POST", "/scenes", json=BAD_SCENE, expect=(422,),
                      provoked=True)
            return
        c = [self.rng.uniform(1.5, 4.5) for _ in range(3)]
        obstacles: list[dict[str, Any]] = [
            {"sphere": {"center": c, "radius": self.rng.uniform(0.3, 1.2)}}]
        with self.tally.lock:
            mesh = self.rng.choice(self.shared["meshes"]) if self.shared["meshes"] else None
        if mesh and self.rng.random() < 0.5:
            obstacles.append({"mesh_id": mesh, "scale": 0.6, "position": [1.5, 4.5, 3]})
        doc = {"workspace": {"min": [0, 0, 0], "max": [6, 6, 6]}, "cells": [6, 6, 5],
               "tool": {"sphere": 0.2}, "obstacles": obstacles}
        r = self.call("scene", "POST", "/scenes", json=doc, expect=(200, 201))
        if r is not None:
            with self.tally.lock:
                self.shared["scenes"].append(r.json())

    def plan(self) -> None:
        with self.tally.lock:
            scene = self.rng.choice(self.shared["scenes"])
        n = scene["grid"]["cells"]
        if self.rng.random() < 0.1:
            self.call("plan-bad", "POST", "/plans", json={
                "scene_id": scene["id"], "waypoints": [[0.5, 0.5, 0.5], [60, 0.5, 0.5]]},
                expect=(422,), provoked=True)
            return
        body = {"scene_id": scene["id"], "points": [1, n], "seed": self.rng.randrange(2**31),
                "params": {"colonies": self.colonies, "ants": 6},
                "mode": self.rng.choice(["manual", "auto"])}
        if body["mode"] == "auto":
            body["points"] = [1, n, 1 + n // 2]
        r = self.call("plan", "POST", "/plans?wait=30", json=body, expect=(201, 202))
        if r is None:
            return
        doc = r.json()
        if doc["status"] == "failed" and doc["error"]["status"] >= 500:
            self.tally.error(f"plan failed: {doc['error']}")
        elif doc["status"] == "done":
            with self.tally.lock:
                self.shared["plans"].append(doc["id"])

    def read(self) -> None:
        with self.tally.lock:
            plan = self.rng.choice(self.shared["plans"]) if self.shared["plans"] else None
        k = self.rng.randrange(5)
        if k == 0 or plan is None:
            self.call("list", "GET", self.rng.choice(["/meshes", "/scenes", "/plans"]),
                      expect=(200,))
        elif k == 1:
            self.call("get-plan", "GET", f"/plans/{plan}", expect=(200,))
        elif k == 2:
            self.call("waypoints", "GET", f"/plans/{plan}/waypoints.csv", expect=(200,))
        elif k == 3:
            self.call("recording", "GET", f"/runs/{plan}.mcap", expect=(200,))
        else:
            self.call("missing", "GET", f"/plans/{'0' * 32}", expect=(404,), provoked=True)


@dataclass
class LoadReport:
    clients: int
    seconds: float
    counts: dict[str, int]
    p50_ms: dict[str, float]
    p95_ms: dict[str, float]
    requests: int
    throughput: float
    errors: list[str]
    provoked_4xx: int
    rss_start_mib: float
    rss_warm_mib: float
    rss_end_mib: float
    rss_peak_mib: float
    rss_growth_mib: float
    rss_timeline_mib: list[float]

    def to_doc(self) -> dict[str, Any]:
        return dict(self.__dict__)


def run_load(url: str, server: Server | None, *, clients: int, seconds: float,
             colonies: int = 4) -> LoadReport:
    """Drive ``url`` with ``clients`` threads for ``seconds``; sample ``server``'s RSS."""
    tally = Tally()
    shared: dict[str, Any] = {"meshes": [], "scenes": [], "plans": []}
    # one scene to plan on from the start
    with httpx.Client(base_url=url, timeout=120) as http:
        doc = {"workspace": {"min": [0, 0, 0], "max": [6, 6, 6]}, "cells": [6, 6, 5],
               "tool": {"sphere": 0.2}, "obstacles": [{"box": {"min": [2, 2, 0],
                                                               "max": [4, 4, 4]}}]}
        r = http.post("/scenes", json=doc)
        r.raise_for_status()
        shared["scenes"].append(r.json())
    samples: list[tuple[float, int]] = []
    stop = threading.Event()

    def sample() -> None:
        while not stop.is_set():
            if server is not None:
                samples.append((time.monotonic(), server.rss()))
            stop.wait(0.5)

    sampler = threading.Thread(target=sample, daemon=True)
    t0 = time.monotonic()
    sampler.start()
    end = t0 + seconds
    threads = [Client(url, i, end, tally, shared, colonies) for i in range(clients)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    elapsed = time.monotonic() - t0
    stop.set()
    sampler.join()
    if server is not None:
        samples.append((time.monotonic(), server.rss()))
    rss = [s for _, s in samples] or [0]
    warm = [s for t, s in samples if t - t0 >= 0.2 * seconds] or rss
    total = sum(tally.counts.values())

    def pct(v: list[float], q: float) -> float:
        v = sorted(v)
        return 1000 * v[min(len(v) - 1, int(q * len(v)))] if v else 0.0

    return LoadReport(
        clients=clients, seconds=elapsed, counts=dict(sorted(tally.counts.items())),
        p50_ms={k: round(statistics.median(v) * 1000, 1) for k, v in
                sorted(tally.latencies.items())},
        p95_ms={k: round(pct(v, 0.95), 1) for k, v in sorted(tally.latencies.items())},
        requests=total, throughput=total / elapsed, errors=tally.unexpected,
        provoked_4xx=tally.provoked_4xx, rss_start_mib=rss[0] / MiB,
        rss_warm_mib=warm[0] / MiB, rss_end_mib=rss[-1] / MiB, rss_peak_mib=max(rss) / MiB,
        rss_growth_mib=(rss[-1] - warm[0]) / MiB,
        rss_timeline_mib=[round(rss[min(len(rss) - 1, i * len(rss) // 10)] / MiB)
                          for i in range(10)] + [round(rss[-1] / MiB)])


def format_report(r: LoadReport, bound: float) -> str:
    lines = [f"{r.clients} clients for {r.seconds:.1f} s: {r.requests} requests "
             f"({r.throughput:.1f}/s), errors {len(r.errors)}, provoked 4xx {r.provoked_4xx}",
             f"RSS of the server tree: start {r.rss_start_mib:.0f} MiB, after warm-up "
             f"{r.rss_warm_mib:.0f} MiB, end {r.rss_end_mib:.0f} MiB, peak "
             f"{r.rss_peak_mib:.0f} MiB; growth {r.rss_growth_mib:+.0f} MiB "
             f"(bound {bound:.0f} MiB)",
             f"RSS every tenth of the run (MiB): {r.rss_timeline_mib}",
             "", "| request | count | p50 ms | p95 ms |", "|---|---:|---:|---:|"]
    for k, n in r.counts.items():
        lines.append(f"| {k} | {n} | {r.p50_ms[k]:.1f} | {r.p95_ms[k]:.1f} |")
    for e in r.errors[:20]:
        lines.append(f"error: {e}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--clients", type=int, default=32)
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--colonies", type=int, default=4)
    ap.add_argument("--rss-growth-mib", type=float, default=300.0,
                    help="largest accepted RSS growth after warm-up")
    ap.add_argument("--json", help="write the report here as JSON")
    args = ap.parse_args(argv)
    try:
        from bench.common import machine
    except ImportError:
        sys.path.insert(0, str(ROOT))
        from bench.common import machine
    with tempfile.TemporaryDirectory(prefix="antpath-load-") as tmp:
        with Server(Path(tmp) / "data", workers=args.workers) as server:
            report = run_load(server.url, server, clients=args.clients, seconds=args.seconds,
                              colonies=args.colonies)
    print(f"machine: {machine()}")
    print(f"command: .venv/bin/python -m bench.bench_load --clients {args.clients} "
          f"--seconds {args.seconds:g} --workers {args.workers}")
    print(format_report(report, args.rss_growth_mib))
    if args.json:
        Path(args.json).write_text(json.dumps(report.to_doc(), indent=1))
    ok = not report.errors and report.rss_growth_mib <= args.rss_growth_mib
    print("OK" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
