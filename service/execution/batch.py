"""Batches of plans: ``antpath batch JOBS.jsonl`` on the local pool or a Dask cluster.

``JOBS.jsonl`` holds one plan request per line (blank lines and ``#`` comments skipped)::

    {"scene": "cell-a.json", "points": [1, 50], "mode": "manual", "preset": "paper", "seed": 1}
    {"scene": "cell-b.yaml", "waypoints": [[0, 0, 1], [3, 2, 1]], "seed": 2, "params": {"ants": 20}}

``scene`` is a scene file relative to the JSONL file; the other fields are those of
``POST /plans`` (``waypoints`` or ``points``, ``mode``, ``end``, ``closed``, ``preset``,
``smooth``, ``seed``, ``params``); ``id`` is an optional label echoed in the result. A job
without a seed gets one derived from its line (so a rerun gives the same result). Every
line is checked before anything runs (one error line naming the line and the field).

Results go to ``DIR/results.jsonl``, one line per job **in input order**, each written as
soon as it and all the jobs before it have finished: ``{"line", "id", "key", "ok", "result"
| "problem"}``. ``key`` is a hash of the job's request: a rerun keeps the lines already
there whose key still matches their job and runs the rest (resumable).
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import IO, Any

from antpath.geometry.grid import build_grid
from antpath.request import PlanRequest
from antpath.service.errors import UserError
from antpath.service.execution.executor import Executor, LocalExecutor, Lost, map_tasks
from antpath.service.execution.planning import validate_request
from antpath.service.execution.worker import BatchOutcome, BatchPlanJob
from antpath.service.storage.scenefile import load_scene_file

__all__ = ["Job", "RESULTS", "BatchReport", "read_jobs", "run_batch"]

RESULTS = "results.jsonl"
FIELDS = ("scene", "id", "waypoints", "points", "mode", "end", "closed", "preset", "smooth",
          "seed", "params")


@dataclass(frozen=True)
class Job:
    """One line of the jobs file."""

    line: int
    label: str | None
    scene: Path
    request: PlanRequest
    key: str


def _key(scene: Path, request: PlanRequest) -> str:
    doc = {"scene": str(scene), **request.to_doc()}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:24]


def _job(doc: Any, line: int, base: Path) -> Job:
    where = f"line {line}"
    if not isinstance(doc, dict):
        raise UserError("a job is a JSON object", field=where)
    for k in doc:
        if k not in FIELDS:
            raise UserError(f"unknown field {k!r}; one of {', '.join(FIELDS)}",
                            field=f"{where}.{k}")
    if not isinstance(doc.get("scene"), str) or not doc["scene"]:
        raise UserError("needs a scene file", field=f"{where}.scene")
    if ("waypoints" in doc) == ("points" in doc):
        raise UserError("give exactly one of waypoints or points", field=f"{where}.waypoints")
    try:
        if "waypoints" in doc:
            wps = tuple((float(w[0]), float(w[1]), float(w[2])) for w in doc["waypoints"]
                        if len(w) == 3)
            if len(wps) != len(doc["waypoints"]):
                raise ValueError
        pts = tuple(int(p) for p in doc["points"]) if "points" in doc else None
    except (TypeError, ValueError, IndexError):
        name = "waypoints" if "waypoints" in doc else "points"
        raise UserError("waypoints are [x, y, z] numbers, points whole numbers",
                        field=f"{where}.{name}") from None
    seed = doc.get("seed")
    if seed is not None and (not isinstance(seed, int) or isinstance(seed, bool) or seed < 0):
        raise UserError("the seed is a whole number >= 0", field=f"{where}.seed")
    params = doc.get("params") or {}
    if not isinstance(params, dict):
        raise UserError("params is an object", field=f"{where}.params")
    for k in ("mode", "end", "preset"):
        if k in doc and not isinstance(doc[k], str):
            raise UserError(f"{k} is a string", field=f"{where}.{k}")
    request = PlanRequest(
        waypoints=wps if "waypoints" in doc else None, points=pts,
        mode=doc.get("mode", "manual"), end=doc.get("end", "free"),
        closed=bool(doc.get("closed", False)), preset=doc.get("preset", "default"),
        smooth=doc.get("smooth"), seed=seed, params=params)
    scene = (base / doc["scene"]).resolve()
    if seed is None:  # derived from the job itself: a rerun gives the same result
        text = json.dumps({"scene": str(scene), "line": line, **request.to_doc()},
                          sort_keys=True)
        request = replace(request, seed=int(hashlib.sha256(text.encode()).hexdigest()[:15],
                                            16))
    label = doc.get("id")
    return Job(line, None if label is None else str(label), scene, request,
               _key(scene, request))


def read_jobs(path: Path) -> list[Job]:
    """Parse the jobs file (one-line errors naming the line and field)."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise UserError(f"cannot read the jobs file: {exc}", field=str(path)) from None
    jobs = []
    for n, raw in enumerate(text.splitlines(), 1):
        if not raw.strip() or raw.lstrip().startswith("#"):
            continue
        try:
            doc = json.loads(raw)
        except json.JSONDecodeError as exc:
            raise UserError(f"not JSON: {exc.msg}", field=f"line {n}") from None
        jobs.append(_job(doc, n, path.parent))
    if not jobs:
        raise UserError("the jobs file has no jobs", field=str(path))
    return jobs


def _done_prefix(path: Path, jobs: list[Job]) -> int:
    """How many leading result lines match their jobs; the file is cut after them."""
    if not path.exists():
        return 0
    good, keep = 0, 0
    with open(path, "rb") as f:
        for raw in f:
            if good >= len(jobs) or not raw.endswith(b"\n"):
                break
            try:
                doc = json.loads(raw)
            except ValueError:
                break
            if not isinstance(doc, dict) or doc.get("key") != jobs[good].key:
                break
            good += 1
            keep += len(raw)
    with open(path, "r+b") as f:
        f.truncate(keep)
    return good


@dataclass
class BatchReport:
    """What a batch did: jobs read, skipped (already in the results), done, failed.

    Attributes
    ----------
    jobs, skipped, done, failed : int
        Jobs in the file; of them, those already in the results file (a resumed batch),
        those that succeeded and those that failed in this run.
    results : Path
        The results file (JSON lines).
    """

    jobs: int
    skipped: int
    done: int
    failed: int
    results: Path


def _line(job: Job, out: BatchOutcome) -> dict[str, Any]:
    doc: dict[str, Any] = {"line": job.line, "id": job.label, "key": job.key, "ok": out.ok}
    if out.ok:
        doc["result"] = out.result
    else:
        doc["problem"] = out.problem
    return doc


def run_batch(jobs_file: Path, out_dir: Path, *, executor: Executor | None = None,
              workers: int | None = None,
              on_done: Callable[[int], None] | None = None) -> BatchReport:
    """Run the jobs of ``jobs_file`` not yet in ``out_dir/results.jsonl``; see the module."""
    jobs = read_jobs(jobs_file)
    scenes: dict[Path, tuple[Any, Any]] = {}
    for job in jobs:  # every job checked before any runs
        if job.scene not in scenes:
            try:
                scene = load_scene_file(job.scene)
            except UserError as exc:
                raise UserError(f"{exc}", field=f"line {job.line}.scene") from None
            scenes[job.scene] = (scene, build_grid(scene))
        try:
            validate_request(scenes[job.scene][1], job.request)
        except ValueError as exc:
            field = getattr(exc, "field", None)
            raise UserError(str(exc.args[0]) if exc.args else str(exc),
                            field=f"line {job.line}" + (f".{field}" if field else "")) \
                from None
    out_dir.mkdir(parents=True, exist_ok=True)
    results = out_dir / RESULTS
    skip = _done_prefix(results, jobs)
    todo = jobs[skip:]
    report = BatchReport(len(jobs), skip, 0, 0, results)
    if not todo:
        return report
    ex = executor if executor is not None else LocalExecutor(workers or os.cpu_count() or 1)
    try:
        shared = {path: ex.share(value[0].content_hash, value) for path, value in
                  scenes.items() if any(j.scene == path for j in todo)}
        calls = [(shared[j.scene], BatchPlanJob(j.request.to_doc())) for j in todo]
        ready: dict[int, dict[str, Any]] = {}
        nxt = 0
        with open(results, "a", encoding="utf-8") as f:
            for i, out in map_tasks(ex, calls):
                if isinstance(out, Lost):
                    out = BatchOutcome(problem={
                        "type": "/problems/worker-died", "title": "Worker died", "status": 500,
                        "detail": f"the worker running the job died {out.attempts} times "
                                  f"({out.detail}); not retried again"})
                ready[i] = _line(todo[i], out)
                if out.ok:
                    report.done += 1
                else:
                    report.failed += 1
                nxt = _flush(f, ready, nxt)
                if on_done is not None:
                    on_done(i)
    finally:
        if executor is None:
            ex.close()
    return report


def _flush(f: IO[str], ready: dict[int, dict[str, Any]], nxt: int) -> int:
    """Write the finished results that continue the file's input order."""
    wrote = False
    while nxt in ready:
        f.write(json.dumps(ready.pop(nxt), allow_nan=False) + "\n")
        nxt += 1
        wrote = True
    if wrote:
        f.flush()
        os.fsync(f.fileno())
    return nxt
