"""Code that runs in a worker process (the local pool's or a Dask worker's), never in the API.

Worker functions never raise: they return plain dicts, so nothing that fails to unpickle can
break the pool. A plan runs through :func:`run_plan_task` whatever the executor; what
differs is the *link* to the API:

* the local pool's workers share the API's disk: :class:`StoreLink` marks the plan running,
  writes its progress (throttled) and reads the cancel flag through SQLite, records the run
  to ``runs/<id>.mcap`` (in memory, then a temporary name and a rename; fsynced just after,
  see :func:`sync_later`) and writes the final state itself (:func:`plan_job`);
* a Dask worker has no data directory: :class:`DaskLink` sends its start and progress as
  Dask events (topic :data:`PLAN_TOPIC`), reads the cancel flag from a Dask ``Event``, and
  :func:`remote_plan_job` returns the result and the recording's bytes, which the API
  stores (the store stays on the API host).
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
from pathlib import Path
from typing import IO, Any

from antpath.aco import Observer, StageEvent
from antpath.aco.errors import Cancelled
from antpath.geometry.budget import DEFAULT_MAX_MEMORY
from antpath.geometry.grid import Grid, build_grid, load_npz, save_npz
from antpath.geometry.scene import MeshSource, Scene, parse_scene
from antpath.request import PlanRequest
from antpath.service.errors import DataLost, UserError
from antpath.service.execution.planning import plan_report, solver_params
from antpath.service.server.problems import from_exception, problem
from antpath.service.storage.robots import robot_loader
from antpath.service.storage.store import (
    CANCEL_SHUTDOWN,
    TMP_PREFIX,
    Store,
    fsync_dir,
    write_atomic,
)

log = logging.getLogger("antpath.worker")

PROGRESS_INTERVAL = 0.1  # seconds between progress writes / cancel checks in a worker
PLAN_TOPIC = "antpath-plan"  # Dask event topic: {"id", "event": "started"|"progress", ...}
REQUEUE = "requeue"  # a plan stopped by the server's shutdown: queued again, not final


def cancel_event_name(plan_id: str) -> str:
    """The name of the Dask Event that carries a plan's cancel flag."""
    return f"antpath-cancel-{plan_id}"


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
    """The grid's cell, free, blocked and (undirected) edge counts."""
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


_STORES: dict[str, Store] = {}
_SCENES: dict[str, tuple[Scene, Grid, Any]] = {}
_SCENES_MAX = 4


def _store(data_dir: str) -> Store:
    if data_dir not in _STORES:
        _STORES[data_dir] = Store(Path(data_dir))
    return _STORES[data_dir]


def _remember(key: str, value: tuple[Scene, Grid, Any]) -> tuple[Scene, Grid, Any]:
    _SCENES[key] = value
    while len(_SCENES) > _SCENES_MAX:
        _SCENES.pop(next(iter(_SCENES)))
    return value


def scene_world(scene: Scene, grid: Grid) -> tuple[Scene, Grid, Any]:
    """``(scene, grid, World)``, the World built once per worker and scene (by hash)."""
    cached = _SCENES.get(scene.content_hash)
    if cached is not None:
        return cached
    from antpath.geometry.collision import World

    return _remember(scene.content_hash, (scene, grid, World(scene)))


def _stored_scene(store: Store, scene_id: str) -> tuple[Scene, Grid, Any]:
    row = store.get_scene(scene_id)
    cached = _SCENES.get(row.content_hash)
    if cached is not None:
        return cached
    scene = parse_scene(row.doc, load_mesh=mesh_loader(store),
                        load_robot=robot_loader(store=store), max_cells=None,
                        max_memory=None)
    with open(store.grid_path(row.content_hash), "rb") as f:
        grid = load_npz(f)
    return scene_world(scene, grid)


# ----------------------------------------------------------------------------- warm-up

_WARM_SCENE = {"workspace": {"min": [0, 0, 0], "max": [4, 4, 2]}, "cells": [4, 4, 2],
               "tool": {"sphere": 0.1}, "obstacles": [{"box": {"min": [1.2, 1.2, 0],
                                                               "max": [2.8, 2.8, 2]}}]}


def warm_up(data_dir: str | None = None, linger: float = 0.3) -> int:
    """Open the store and run a tiny recorded plan; the worker's process id.

    So imports and JIT compilation happen at start-up rather than in the first request.
    """
    t0 = time.monotonic()
    if data_dir is not None:
        _store(data_dir)
    try:
        scene = parse_scene(_WARM_SCENE)
        grid = build_grid(scene)
        for preset in ("paper", "default"):
            req = PlanRequest(points=(1, 32), preset=preset, seed=0,
                              params={"colonies": 2, "ants": 2})
            plan_report(scene, grid, req, record=io.BytesIO())
    except Exception:  # warming is best effort
        log.exception("worker warm-up plan failed")
    # stay busy a little, so that the next warm-up task starts another worker
    time.sleep(max(0.0, linger - (time.monotonic() - t0)))
    return os.getpid()


# ----------------------------------------------------------------------------- scenes


def build_job(data_dir: str, doc: dict[str, Any], max_cells: int | None,
              max_memory: int | None = DEFAULT_MAX_MEMORY) -> dict[str, Any]:
    """Parse the scene, build its grid and store it under its content hash (local pool)."""
    try:
        store = _store(data_dir)
        scene = parse_scene(doc, load_mesh=mesh_loader(store),
                            load_robot=robot_loader(store=store), max_cells=max_cells,
                            max_memory=max_memory)
        path = store.grid_path(scene.content_hash)
        grid = build_grid(scene)
        if not path.exists():
            write_atomic(path, lambda f: save_npz(grid, f))
        return {"ok": True, "grid": grid_counts(grid), "stats": _jsonable(grid.stats)}
    except Exception as exc:  # reported to the caller as a problem
        if from_exception(exc)["status"] >= 500:
            log.exception("grid build failed")
        return {"ok": False, "problem": from_exception(exc)}


def remote_build_job(doc: dict[str, Any], meshes: dict[str, MeshSource],
                     max_cells: int | None,
                     max_memory: int | None = DEFAULT_MAX_MEMORY) -> dict[str, Any]:
    """Build a grid on a Dask worker from the scene and its meshes' bytes.

    Returns the grid's ``.npz`` bytes (``npz``) for the API to store.
    """
    try:
        def load(ob: Mapping[str, Any], field: str) -> MeshSource:
            mid = ob.get("mesh_id")
            if not isinstance(mid, str) or mid not in meshes:
                raise UserError(f"no mesh {mid!r}", field=f"{field}.mesh_id")
            return meshes[mid]

        scene = parse_scene(doc, load_mesh=load, max_cells=max_cells, max_memory=max_memory)
        grid = build_grid(scene)
        buf = io.BytesIO()
        save_npz(grid, buf)
        return {"ok": True, "grid": grid_counts(grid), "stats": _jsonable(grid.stats),
                "npz": buf.getvalue()}
    except Exception as exc:  # reported to the caller as a problem
        if from_exception(exc)["status"] >= 500:
            log.exception("grid build failed")
        return {"ok": False, "problem": from_exception(exc)}


def verify_job(data: bytes, max_cells: int | None,
               max_memory: int | None = DEFAULT_MAX_MEMORY) -> dict[str, Any]:
    """Re-run an uploaded recording from the file alone (``service.replay.verify_run``)."""
    from antpath.service.artifacts.replay import verify_run

    try:
        return {"ok": True, "report": verify_run(data, max_cells=max_cells,
                                                  max_memory=max_memory).to_doc()}
    except Exception as exc:  # reported to the caller as a problem
        if from_exception(exc)["status"] >= 500:
            log.exception("replay verification failed")
        return {"ok": False, "problem": from_exception(exc)}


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
        """The progress document (the API's ``Progress``); ``final`` marks it complete."""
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
        """Record an auto plan's stage progress; raises Cancelled when asked to stop."""
        self.stages[event.stage] = {"stage": event.stage, "done": int(event.done),
                                    "total": int(event.total)}
        self._tick()

    def on_colony(self, event: Any) -> None:
        """Record a leg's colony; raises Cancelled when asked to stop."""
        self.legs[int(event.leg_index)] = {
            "leg_index": int(event.leg_index), "leg": [int(event.leg[0]), int(event.leg[1])],
            "done": min(int(event.colony) + 1, int(event.colonies)),
            "total": int(event.colonies)}
        self._tick()

    def on_order(self, event: Any) -> None:
        """Record a colony of the order (TSP); raises Cancelled when asked to stop."""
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


def run_plan_task(scene: Scene, grid: Grid, world: Any, request: PlanRequest, link: Any,
                  recording: IO[bytes]) -> dict[str, Any]:
    """Run one plan, recorded to ``recording``; its outcome as a plain dict.

    Keys: ``status`` (done, failed, cancelled), ``result``, ``error``, ``progress``.
    """
    try:
        params = solver_params(request)  # plan_report validates the request itself
        observer = ProgressObserver(link, expected_colonies(request, params.colonies))
    except Exception as exc:
        return {"status": "failed", "result": None, "error": from_exception(exc),
                "progress": None}
    status, result, error = "failed", None, None
    try:
        result = plan_report(scene, grid, request, record=recording, observer=observer,
                             world=world).to_doc()
        status = "done"
    except Cancelled:
        status = "cancelled"
    except Exception as exc:
        error = from_exception(exc)
        if int(error["status"]) >= 500:
            log.exception("plan failed")
            error = problem(500, f"the plan failed: {exc}", slug="plan-failed",
                            title="Plan failed")
    return {"status": status, "result": result, "error": error,
            "progress": observer.doc(final=status == "done")}


class StoreLink:
    """The local pool's link: the API's SQLite store on the shared disk."""

    def __init__(self, store: Store, plan_id: str) -> None:
        self.store, self.plan_id = store, plan_id

    def start(self) -> bool:
        """Mark the plan running in the store; False when it was cancelled first."""
        return self.store.start_plan(self.plan_id)

    def progress(self, doc: dict[str, Any]) -> bool:
        """Write the progress document to the store; True when a cancel is asked."""
        return self.store.set_progress(self.plan_id, doc)


def plan_job(data_dir: str, plan_id: str) -> str:
    """Run one queued plan (local pool) to its final state; returns that state."""
    store = _store(data_dir)
    link = StoreLink(store, plan_id)
    try:
        if not link.start():
            return "cancelled"
        row = store.get_plan(plan_id)
        request = PlanRequest.from_doc(row.request)
        scene, grid, world = _stored_scene(store, row.scene_id)
    except Exception as exc:
        store.finish_plan(plan_id, "failed", error=from_exception(exc))
        return "failed"
    final = store.run_path(plan_id)
    tmp = final.with_name(f"{TMP_PREFIX}{uuid.uuid4().hex}-{final.name}")
    buf = io.BytesIO()  # recorded in memory, written once (as in-process)
    out = run_plan_task(scene, grid, world, request, link, buf)
    if out["status"] == "cancelled" and store.cancel_reason(plan_id) == CANCEL_SHUTDOWN:
        return REQUEUE
    try:
        with open(tmp, "wb") as f:
            f.write(buf.getbuffer())
        os.replace(tmp, final)
    except Exception as exc:  # the recording could not be written
        log.exception("recording of plan %s failed", plan_id)
        with contextlib.suppress(OSError):
            tmp.unlink()
        if out["status"] == "done":
            out = {**out, "status": "failed", "result": None,
                   "error": problem(500, f"the recording could not be written: {exc}",
                                    slug="plan-failed", title="Plan failed")}
    store.finish_plan(plan_id, out["status"], result=out["result"], error=out["error"],
                      progress=out["progress"])
    sync_later(final)
    return str(out["status"])


_SYNC: queue.SimpleQueue[Path] = queue.SimpleQueue()
_SYNC_THREAD: threading.Thread | None = None


def sync_later(path: Path) -> None:
    """Flush a renamed file and its folder to disk (fsync) on a background thread.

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


class DaskLink:
    """A Dask worker's link: events to the API's client, the cancel flag from an Event."""

    def __init__(self, plan_id: str) -> None:
        from distributed import Event, get_worker

        self.plan_id = plan_id
        self.worker = get_worker()
        self.cancel = Event(cancel_event_name(plan_id))

    def _send(self, event: str, **extra: Any) -> None:
        self.worker.log_event(PLAN_TOPIC, {"id": self.plan_id, "event": event, **extra})

    def start(self) -> bool:
        """Tell the API the plan started; False when it was cancelled first."""
        if self.cancel.is_set():
            return False
        self._send("started")
        return True

    def progress(self, doc: dict[str, Any]) -> bool:
        """Send the progress document to the API; True when a cancel is asked."""
        self._send("progress", progress=doc)
        return bool(self.cancel.is_set())


def remote_plan_job(payload: tuple[Scene, Grid], plan_id: str,
                    request_doc: dict[str, Any]) -> dict[str, Any]:
    """Run one plan on a Dask worker; the outcome with the recording's bytes (``mcap``).

    ``payload`` (the scene and its grid) reaches each worker once, by hash.
    """
    try:
        link = DaskLink(plan_id)
        if not link.start():
            return {"status": "cancelled", "result": None, "error": None, "progress": None,
                    "mcap": None}
        scene, grid, world = scene_world(*payload)
        request = PlanRequest.from_doc(request_doc)
    except Exception as exc:
        return {"status": "failed", "result": None, "error": from_exception(exc),
                "progress": None, "mcap": None}
    buf = io.BytesIO()
    out = run_plan_task(scene, grid, world, request, link, buf)
    return {**out, "mcap": buf.getvalue()}


def plain_plan_job(payload: tuple[Scene, Grid], request_doc: dict[str, Any]) -> dict[str, Any]:
    """One plan of a batch, with no recording and no progress.

    Returns ``{"ok": true, "result": ...}`` or ``{"ok": false, "problem"}``.
    """
    try:
        scene, grid, world = scene_world(*payload)
        result = plan_report(scene, grid, PlanRequest.from_doc(request_doc),
                             world=world).to_doc()
        return {"ok": True, "result": result}
    except Exception as exc:  # reported to the caller as a problem
        doc = from_exception(exc)
        if int(doc["status"]) >= 500:
            log.exception("batch plan failed")
        return {"ok": False, "problem": doc}
