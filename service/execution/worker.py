"""Code that runs in a worker process (the local pool's or a Dask worker's), never in the API.

One job per kind, each a frozen dataclass run by any executor (:mod:`.executor`) and giving
one typed outcome: :class:`BuildJob` -> :class:`BuildOutcome`, :class:`PlanJob` ->
:class:`PlanOutcome`, :class:`VerifyJob` -> :class:`VerifyOutcome`, :class:`BatchPlanJob`
-> :class:`BatchOutcome`, :class:`WarmUp` -> the worker's pid. Jobs never raise: a failure
is a problem document in the outcome, so nothing that fails to unpickle can break the pool.

A plan talks to the API through the link its executor's site gives it: on the local pool
(the workers share the API's disk) :class:`StoreLink` marks the plan running, writes its
progress (throttled), reads the cancel flag through SQLite and stores the outcome itself
(:func:`store_outcome`: the recording to ``runs/<id>.mcap`` under a temporary name and a
rename, fsynced just after, see :func:`sync_later`; then the final state); a Dask worker's
link sends events and returns the outcome with the recording's bytes, which the API stores
with the same :func:`store_outcome`.
"""

from __future__ import annotations

import contextlib
import io
import logging
import os
import queue
import threading
import time
import uuid
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import IO, Any

from antpath.aco import Observer, StageEvent
from antpath.aco.errors import Cancelled
from antpath.geometry.budget import DEFAULT_MAX_MEMORY
from antpath.geometry.grid import Grid, build_grid, save_npz
from antpath.geometry.scene import MeshSource, Scene, parse_scene
from antpath.request import PlanRequest
from antpath.service.errors import DataLost, UserError
from antpath.service.execution.cache import LRU
from antpath.service.execution.executor import Link, Site
from antpath.service.execution.planning import plan_report, solver_params
from antpath.service.server.problems import from_exception, problem
from antpath.service.storage.store import CANCEL_SHUTDOWN, TMP_PREFIX, Store, fsync_dir

log = logging.getLogger("antpath.worker")

__all__ = ["BatchOutcome", "BatchPlanJob", "BuildJob", "BuildOutcome", "PlanJob",
           "PlanOutcome", "ProgressObserver", "StoreLink", "VerifyJob", "VerifyOutcome",
           "WarmUp", "grid_counts", "mesh_loader", "run_plan_task", "scene_world",
           "store_outcome", "sync_later"]

PROGRESS_INTERVAL = 0.1  # seconds between progress writes / cancel checks in a worker


# ----------------------------------------------------------------------------- helpers


def mesh_loader(store: Store) -> Any:
    """``load_mesh`` for ``parse_scene``: meshes by id from the store, never by path."""

    def load(ob: Mapping[str, Any], field: str) -> MeshSource:
        if "mesh" in ob:
            raise UserError("server paths are not accepted; upload the mesh with POST /meshes "
                            "and name it by mesh_id", field=f"{field}.mesh")
        mid = ob.get("mesh_id")
        row = store.find_mesh(mid) if isinstance(mid, str) else None
        if row is None:
            raise UserError(f"no mesh {mid!r}; upload it with POST /meshes first",
                            field=f"{field}.mesh_id")
        try:
            data = store.mesh_path(row.id, row.format).read_bytes()
        except OSError:
            raise DataLost(f"the file of mesh {row.id} is missing from the data directory",
                           field=f"{field}.mesh_id") from None
        return MeshSource(name=row.filename, data=data, file_type=row.format)

    return load


def grid_counts(grid: Grid) -> dict[str, int]:
    """Cells, free and blocked points and edges of a grid (the API's counts)."""
    free = int(grid.obs.sum())
    return {"cells": grid.n_points, "free": free, "blocked": grid.n_points - free,
            "edges": grid.edge_count() // 2}


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, int | float | str | bool) or obj is None:
        return obj
    return float(obj)


_STORES: LRU[Store] = LRU(4)
#: A worker's scenes with their World (built once per worker and scene), by content hash.
_SCENES: LRU[tuple[Scene, Grid, Any]] = LRU(4)


def open_store(data_dir: str) -> Store:
    """The store of ``data_dir``, opened once per worker process."""
    return _STORES.get_or_make(data_dir, lambda: Store(Path(data_dir)))


def scene_world(scene: Scene, grid: Grid) -> tuple[Scene, Grid, Any]:
    """``(scene, grid, World)``, the World built once per worker and scene (by hash)."""

    def make() -> tuple[Scene, Grid, Any]:
        from antpath.geometry.collision import World

        return scene, grid, World(scene)

    return _SCENES.get_or_make(scene.content_hash, make)


# ----------------------------------------------------------------------------- warm-up

_WARM_SCENE = {"workspace": {"min": [0, 0, 0], "max": [4, 4, 2]}, "cells": [4, 4, 2],
               "tool": {"sphere": 0.1}, "obstacles": [{"box": {"min": [1.2, 1.2, 0],
                                                               "max": [2.8, 2.8, 2]}}]}


@dataclass(frozen=True)
class WarmUp:
    """Run a tiny recorded plan, so that imports and JIT compilation happen at start-up.

    Rather than in the first request; the outcome is the worker's pid.

    ``linger``: seconds the job stays busy in all, so that the next warm-up job starts
    another worker of a pool.
    """

    linger: float = 0.3

    def run(self, site: Site, shared: Any = None) -> int:
        """Do the job on a worker at ``site``; its typed outcome."""
        t0 = time.monotonic()
        try:
            scene = parse_scene(_WARM_SCENE)
            grid = build_grid(scene)
            for preset in ("paper", "default"):
                req = PlanRequest(points=(1, 32), preset=preset, seed=0,
                                  params={"colonies": 2, "ants": 2})
                plan_report(scene, grid, req, record=io.BytesIO())
        except Exception:  # warming is best effort
            log.exception("worker warm-up plan failed")
        time.sleep(max(0.0, self.linger - (time.monotonic() - t0)))
        return os.getpid()


# ----------------------------------------------------------------------------- scenes


@dataclass(frozen=True)
class BuildOutcome:
    """A grid build: the grid's counts, stats and ``.npz`` bytes, or a problem document."""

    counts: dict[str, int] | None = None
    stats: dict[str, Any] | None = None
    npz: bytes | None = None
    problem: dict[str, Any] | None = None

    @property
    def ok(self) -> bool:
        """True when the job ended without a problem."""
        return self.problem is None


@dataclass(frozen=True)
class BuildJob:
    """Parse a scene (its meshes given as bytes, by id) and build its grid.

    The outcome holds the grid as ``.npz`` bytes for the caller to store: the worker needs
    no data directory.
    """

    doc: dict[str, Any]
    meshes: Mapping[str, MeshSource]
    max_cells: int | None
    max_memory: int | None = DEFAULT_MAX_MEMORY

    def _load(self, ob: Mapping[str, Any], field: str) -> MeshSource:
        mid = ob.get("mesh_id")
        if not isinstance(mid, str) or mid not in self.meshes:
            raise UserError(f"no mesh {mid!r}", field=f"{field}.mesh_id")
        return self.meshes[mid]

    def run(self, site: Site, shared: Any = None) -> BuildOutcome:
        """Do the job on a worker at ``site``; its typed outcome."""
        try:
            scene = parse_scene(self.doc, load_mesh=self._load, max_cells=self.max_cells,
                                max_memory=self.max_memory)
            grid = build_grid(scene)
            buf = io.BytesIO()
            save_npz(grid, buf)
            return BuildOutcome(grid_counts(grid), _jsonable(grid.stats), buf.getvalue())
        except Exception as exc:  # reported to the caller as a problem
            doc = from_exception(exc)
            if doc["status"] >= 500:
                log.exception("grid build failed")
            return BuildOutcome(problem=doc)


@dataclass(frozen=True)
class VerifyOutcome:
    """A recording's verification report (``VerifyReport.to_doc()``), or a problem."""

    report: dict[str, Any] | None = None
    problem: dict[str, Any] | None = None


@dataclass(frozen=True)
class VerifyJob:
    """Re-run an uploaded recording from the file alone (``replay.verify_run``)."""

    data: bytes
    max_cells: int | None
    max_memory: int | None = DEFAULT_MAX_MEMORY

    def run(self, site: Site, shared: Any = None) -> VerifyOutcome:
        """Do the job on a worker at ``site``; its typed outcome."""
        from antpath.service.artifacts.replay import verify_run

        try:
            return VerifyOutcome(report=verify_run(self.data, max_cells=self.max_cells,
                                                   max_memory=self.max_memory).to_doc())
        except Exception as exc:  # reported to the caller as a problem
            doc = from_exception(exc)
            if doc["status"] >= 500:
                log.exception("replay verification failed")
            return VerifyOutcome(problem=doc)


# ----------------------------------------------------------------------------- plans


class ProgressObserver(Observer):
    """The worker's aco observer: progress to the API, cancel from it (through a link)."""

    def __init__(self, link: Any, expected_total: int | None) -> None:
        self.link = link
        self.legs: dict[int, dict[str, Any]] = {}
        self.tsp: dict[str, Any] | None = None
        self.stages: dict[str, dict[str, Any]] = {}
        self.expected_total = expected_total
        self._last = 0.0

    def doc(self, *, final: bool = False) -> dict[str, Any]:
        """The progress document the store keeps for the plan."""
        legs = [self.legs[k] for k in sorted(self.legs)]
        done = sum(leg["done"] for leg in legs) + (self.tsp["done"] if self.tsp else 0)
        total = self.expected_total
        if final:
            total = done
        elif total is not None:
            total = max(total, done)
        fraction = 1.0 if final else (done / total if total else None)
        if fraction is None and self.stages:  # auto mode: a third per stage
            order = ("matrix", "order", "legs")
            last = max(order.index(k) for k in self.stages)
            fraction = sum(1.0 if order.index(k) < last else v["done"] / max(v["total"], 1)
                           for k, v in self.stages.items()) / 3.0
        return {"done": done, "total": total, "fraction": fraction,
                "legs": legs, "tsp": self.tsp, "stages": list(self.stages.values())}

    def on_stage(self, event: StageEvent) -> None:
        """Record a stage's progress."""
        self.stages[event.stage] = {"stage": event.stage, "done": int(event.done),
                                    "total": int(event.total)}
        self._tick()

    def on_colony(self, event: Any) -> None:
        """Record a leg's colony."""
        self.legs[int(event.leg_index)] = {
            "leg_index": int(event.leg_index), "leg": [int(event.leg[0]), int(event.leg[1])],
            "done": min(int(event.colony) + 1, int(event.colonies)),
            "total": int(event.colonies)}
        self._tick()

    def on_order(self, event: Any) -> None:
        """Record a colony of the order search."""
        self.tsp = {"leg_index": -1, "leg": [], "done": min(int(event.colony) + 1,
                                                            int(event.colonies)),
                    "total": int(event.colonies)}
        self._tick()

    def _tick(self) -> None:
        now = time.monotonic()
        if now - self._last < PROGRESS_INTERVAL:
            return
        self._last = now
        if self.link.progress(self.doc()):
            raise Cancelled("cancelled by the user")


def expected_colonies(request: PlanRequest, colonies: int) -> int | None:
    """Colonies a plan runs in all, when known up front (manual mode)."""
    k = len(request.waypoints or request.points or ())
    if request.mode != "manual":
        return None
    return max(k - 1, 0) * colonies


@dataclass(frozen=True)
class PlanOutcome:
    """The end of one plan.

    Attributes
    ----------
    status : str
        ``done``, ``failed`` or ``cancelled``.
    result, error, progress : dict or None
        The result document (``PlanDoc``), the problem document, the final progress.
    recording : bytes or None
        The MCAP recording, while not yet stored.
    stored : bool
        True when the worker's link stored the outcome itself (the local pool's).
    """

    status: str
    result: dict[str, Any] | None = None
    error: dict[str, Any] | None = None
    progress: dict[str, Any] | None = None
    recording: bytes | None = None
    stored: bool = False


def run_plan_task(scene: Scene, grid: Grid, world: Any, request: PlanRequest, link: Link,
                  recording: IO[bytes]) -> PlanOutcome:
    """Run one plan, recorded to ``recording``; its outcome (no recording bytes in it)."""
    try:
        params = solver_params(request)  # plan_report validates the request itself
        observer = ProgressObserver(link, expected_colonies(request, params.colonies))
    except Exception as exc:
        return PlanOutcome("failed", error=from_exception(exc))
    status, result, error = "failed", None, None
    try:
        result = dict(plan_report(scene, grid, request, record=recording, observer=observer,
                                  world=world).to_doc())
        status = "done"
    except Cancelled:
        status = "cancelled"
    except Exception as exc:
        error = from_exception(exc)
        if int(error["status"]) >= 500:
            log.exception("plan failed")
            error = problem(500, f"the plan failed: {exc}", slug="plan-failed",
                            title="Plan failed")
    return PlanOutcome(status, result, error, observer.doc(final=status == "done"))


@dataclass(frozen=True)
class PlanJob:
    """Run one queued plan of the API; ``shared`` is its ``(scene, grid)`` (by hash)."""

    plan_id: str
    request: dict[str, Any]

    @property
    def cancel_key(self) -> str:
        """The key the executor's cancel signal is keyed by (the plan id)."""
        return self.plan_id

    def run(self, site: Site, shared: tuple[Scene, Grid]) -> PlanOutcome:
        """Do the job on a worker at ``site``; its typed outcome."""
        link = site.link(self.plan_id)
        try:
            if not link.start():
                return link.finish(PlanOutcome("cancelled"))
            scene, grid, world = scene_world(*shared)
            request = PlanRequest.from_doc(self.request)
        except Exception as exc:
            return link.finish(PlanOutcome("failed", error=from_exception(exc)))
        buf = io.BytesIO()  # recorded in memory, written once (as in-process)
        out = run_plan_task(scene, grid, world, request, link, buf)
        return link.finish(replace(out, recording=buf.getvalue()))


def store_outcome(store: Store, plan_id: str, out: PlanOutcome) -> None:
    """Store a plan's outcome: the recording (if any), then the final state.

    A plan cancelled by the server's shutdown stays queued for the next start. A recording
    that cannot be written fails a plan that was done.
    """
    if out.status == "cancelled" and store.cancel_reason(plan_id) == CANCEL_SHUTDOWN:
        return
    final = store.run_path(plan_id)
    if out.recording:
        tmp = final.with_name(f"{TMP_PREFIX}{uuid.uuid4().hex}-{final.name}")
        try:
            with open(tmp, "wb") as f:
                f.write(out.recording)
            os.replace(tmp, final)
        except Exception as exc:  # the recording could not be written
            log.exception("recording of plan %s failed", plan_id)
            with contextlib.suppress(OSError):
                tmp.unlink()
            if out.status == "done":
                out = replace(out, status="failed", result=None, error=problem(
                    500, f"the recording could not be written: {exc}",
                    slug="plan-failed", title="Plan failed"))
    store.finish_plan(plan_id, out.status, result=out.result, error=out.error,
                      progress=out.progress)
    if out.recording:
        sync_later(final)


class StoreLink:
    """The local pool's link: the API's SQLite store on the shared disk."""

    def __init__(self, store: Store, plan_id: str) -> None:
        self.store, self.plan_id = store, plan_id

    @classmethod
    def open(cls, data_dir: str, plan_id: str) -> StoreLink:
        """The link of ``plan_id`` to the store in ``data_dir``."""
        return cls(open_store(data_dir), plan_id)

    def start(self) -> bool:
        """Mark the plan running; False when it was cancelled before it started."""
        return self.store.start_plan(self.plan_id)

    def progress(self, doc: dict[str, Any]) -> bool:
        """Store a progress document; False when the plan was asked to stop."""
        return self.store.set_progress(self.plan_id, doc)

    def finish(self, outcome: PlanOutcome) -> PlanOutcome:
        """Store the plan's outcome here; the outcome without its recording bytes."""
        store_outcome(self.store, self.plan_id, outcome)
        return replace(outcome, recording=None, stored=True)


_SYNC: queue.SimpleQueue[Path] = queue.SimpleQueue()
_SYNC_THREAD: threading.Thread | None = None


def sync_later(path: Path) -> None:
    """Fsync a renamed file and its folder on a background thread of this process.

    The file is complete under its name before the plan is marked done (a process killed
    at any point leaves no partial file: the page cache survives it); the fsync against a
    power loss (8 ms here) runs after the answer, as the index's own commits do (SQLite WAL,
    ``synchronous=NORMAL``).
    """
    global _SYNC_THREAD
    if _SYNC_THREAD is None or not _SYNC_THREAD.is_alive():
        _SYNC_THREAD = threading.Thread(target=_syncer, name="antpath-fsync", daemon=True)
        _SYNC_THREAD.start()
    _SYNC.put(path)


def _syncer() -> None:
    while True:
        path = _SYNC.get()
        with contextlib.suppress(OSError):
            fd = os.open(path, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
            fsync_dir(path.parent)


@dataclass(frozen=True)
class BatchOutcome:
    """One plan of a batch: its result document, or a problem document."""

    result: dict[str, Any] | None = None
    problem: dict[str, Any] | None = None

    @property
    def ok(self) -> bool:
        """True when the job ended without a problem."""
        return self.problem is None


@dataclass(frozen=True)
class BatchPlanJob:
    """One plan of a batch (no recording, no progress); ``shared`` is ``(scene, grid)``."""

    request: dict[str, Any]

    def run(self, site: Site, shared: tuple[Scene, Grid]) -> BatchOutcome:
        """Do the job on a worker at ``site``; its typed outcome."""
        try:
            scene, grid, world = scene_world(*shared)
            result = plan_report(scene, grid, PlanRequest.from_doc(self.request),
                                 world=world).to_doc()
            return BatchOutcome(result=dict(result))
        except Exception as exc:  # reported to the caller as a problem
            doc = from_exception(exc)
            if int(doc["status"]) >= 500:
                log.exception("batch plan failed")
            return BatchOutcome(problem=doc)
