"""The API's job manager: grid builds and plans off the event loop, progress, cancel.

The work itself runs in :mod:`antpath.service.execution.worker` on an executor
(:mod:`antpath.service.execution.executor`): the local process pool (default) or a Dask cluster. The
store stays here, on the API host:

* on the local pool the workers open the same data directory (they share this disk): a
  plan's worker marks it running, writes its progress and its recording and its final
  state itself;
* on Dask the workers share nothing: a plan's start and progress arrive as Dask events and
  are written here; the result and the recording's bytes come back with the task and are
  stored here; a cancel sets a Dask ``Event`` the worker checks at every progress tick.

Plans are durable: a plan accepted (202) is in the store as ``queued`` before the answer,
and is submitted again when the service restarts on the same data directory
(:meth:`Jobs.resume`). A worker that dies under a plan is noticed (the pool breaks, or Dask
reports the worker killed) and the plan is retried, at most :data:`RETRIES` times counted in
the store (``plans.attempts``, restarts of a killed server included); then it fails with a
``worker-died`` problem.
"""

from __future__ import annotations

import asyncio
import concurrent.futures as cf
import contextlib
import functools
import logging
import threading
import uuid
from typing import Any

from antpath.geometry.budget import DEFAULT_MAX_MEMORY
from antpath.geometry.grid import Grid, load_npz
from antpath.geometry.scene import MeshObstacle, MeshSource, parse_scene
from antpath.request import PlanRequest
from antpath.service.artifacts.text import pitch_as_given
from antpath.service.errors import Unavailable, UserError
from antpath.service.execution.executor import (
    RETRIES,
    Executor,
    LocalExecutor,
    TaskCancelled,
    WorkerDied,
    open_executor,
)
from antpath.service.execution.planning import validate_request
from antpath.service.execution.worker import (
    PLAN_TOPIC,
    build_job,
    cancel_event_name,
    grid_counts,
    mesh_loader,
    plan_job,
    remote_build_job,
    remote_plan_job,
    verify_job,
    warm_up,
)
from antpath.service.server.models import PlanIn, SceneIn, plan_request
from antpath.service.server.problems import problem
from antpath.service.storage.robots import robot_loader
from antpath.service.storage.store import CANCEL_SHUTDOWN, PlanRow, SceneRow, Store, write_atomic

log = logging.getLogger("antpath.jobs")

__all__ = ["Jobs", "ProblemError", "grid_counts", "mesh_loader", "scene_id_of"]


def scene_id_of(content_hash: str) -> str:
    """Scenes are identified by their content: the same scene, the same id and grid."""
    return content_hash[:32]


def worker_died(attempts: int, detail: str) -> dict[str, Any]:
    return problem(500, f"the worker running the plan died ({detail}); tried {attempts} "
                        f"time(s), the most this service retries a plan",
                   slug="worker-died", title="Worker died")


def _bytes_writer(data: bytes) -> Any:
    def write(f: Any) -> None:
        f.write(data)

    return write


class _LRU:
    def __init__(self, size: int) -> None:
        from collections import OrderedDict

        self.size = size
        self.data: OrderedDict[str, Any] = OrderedDict()
        self.lock = threading.Lock()

    def get(self, key: str) -> Any:
        with self.lock:
            if key in self.data:
                self.data.move_to_end(key)
                return self.data[key]
        return None

    def put(self, key: str, value: Any) -> None:
        with self.lock:
            self.data[key] = value
            self.data.move_to_end(key)
            while len(self.data) > self.size:
                self.data.popitem(last=False)


class Jobs:
    """The API's side of the executor: submit, wait, cancel; scene builds with a grid cache.

    ``scheduler`` is None for the local pool of ``workers`` processes, else a Dask address
    (``tcp://HOST:PORT`` or ``local:N``), connected here (one-line error when unreachable).
    """

    def __init__(self, store: Store, *, workers: int, max_cells: int | None,
                 max_ant_walks: int | None = None,
                 max_memory: int | None = DEFAULT_MAX_MEMORY,
                 scheduler: str | None = None) -> None:
        self.store = store
        self.max_cells = max_cells
        self.max_memory = max_memory
        self.max_ant_walks = max_ant_walks
        self.executor: Executor = open_executor(scheduler, workers=workers)
        self._futures: dict[str, cf.Future[Any]] = {}
        self._builds: dict[str, cf.Future[Any]] = {}
        self._grids = _LRU(8)
        self._closing = False
        self._writer: cf.ThreadPoolExecutor | None = None
        if not self.executor.same_host:
            # Dask events arrive on the client's loop: store writes go to one thread, in order
            self._writer = cf.ThreadPoolExecutor(1, thread_name_prefix="antpath-events")
            self.executor.client.subscribe_topic(PLAN_TOPIC, self._on_event)  # type: ignore[attr-defined]

    @property
    def workers(self) -> int:
        """Workers of the executor."""
        return self.executor.workers

    # -------------------------------------------------------------- lifecycle

    def warm_up(self) -> list[int]:
        """Start every worker (imports and JIT done once, before the first request)."""
        if isinstance(self.executor, LocalExecutor):
            return self.executor.run_on_workers(warm_up, str(self.store.root))
        return self.executor.run_on_workers(warm_up, None, 0.0)

    def resume(self) -> int:
        """Submit the plans the store holds as queued (a restart's); returns how many."""
        rows = self.store.live_plans()
        for row in rows:
            if row.id not in self._futures:
                self._launch(row)
        if rows:
            log.warning("re-queued %d plan(s) accepted before the restart", len(rows))
        return len(rows)

    def shutdown(self, timeout: float = 10.0) -> None:
        """Stop the job manager and its executor.

        Running plans stop at their next colony and, like the queued ones, stay
        queued in the store for the next start; workers still busy after ``timeout``
        seconds are killed.
        """
        self._closing = True
        for plan_id, fut in list(self._futures.items()):
            with contextlib.suppress(Exception):
                self.store.request_cancel(plan_id, reason=CANCEL_SHUTDOWN)
            if not self.executor.same_host:
                self._set_cancel(plan_id)
            self.executor.cancel(fut)
        if self._futures and not self.executor.same_host:
            cf.wait(list(self._futures.values()), timeout=min(timeout, 5.0))
        self.executor.close(timeout)
        if self._writer is not None:
            self._writer.shutdown(wait=True)
        self.store.requeue_live(count=False)
        self.store.recover_files()

    # -------------------------------------------------------------- scenes

    def grid(self, content_hash: str) -> Grid:
        """The grid stored under ``content_hash``, loaded once into a small cache."""
        grid = self._grids.get(content_hash)
        if grid is None:
            with open(self.store.grid_path(content_hash), "rb") as f:
                grid = load_npz(f)
            self._grids.put(content_hash, grid)
        return grid  # type: ignore[no-any-return]

    def _submit_build(self, doc: dict[str, Any], content_hash: str,
                      mesh_ids: tuple[str, ...]) -> cf.Future[Any]:
        if self.executor.same_host:
            return self.executor.submit(build_job, str(self.store.root), doc, self.max_cells,
                                       self.max_memory)
        meshes = {}
        for mid in mesh_ids:
            row, data = self.store.mesh_bytes(mid)
            meshes[mid] = MeshSource(name=row.filename, data=data, file_type=row.format)
        return self.executor.submit(remote_build_job, doc, meshes, self.max_cells,
                                   self.max_memory)

    async def create_scene(self, body: SceneIn) -> tuple[SceneRow, bool]:
        """Validate a scene, build (or reuse) its grid, store it; (row, created)."""
        doc = body.to_doc()
        scene = await asyncio.to_thread(parse_scene, doc, load_mesh=mesh_loader(self.store),
                                        load_robot=robot_loader(store=self.store),
                                        max_cells=self.max_cells,
                                        max_memory=self.max_memory)
        sid = scene_id_of(scene.content_hash)
        old = self.store.find_scene(sid)
        if old is not None and self.store.grid_path(scene.content_hash).exists():
            return old, False
        path = self.store.grid_path(scene.content_hash)
        mesh_ids = tuple(ob.mesh_id for ob in scene.obstacles
                         if isinstance(ob, MeshObstacle) and ob.mesh_id)
        if path.exists():
            counts = grid_counts(await asyncio.to_thread(self.grid, scene.content_hash))
        else:
            fut = self._builds.get(scene.content_hash)
            if fut is None:
                fut = self._submit_build(doc, scene.content_hash, mesh_ids)
                self._builds[scene.content_hash] = fut
                fut.add_done_callback(self._build_done(scene.content_hash))
            try:
                out = await asyncio.wrap_future(fut)
            except WorkerDied:
                raise Unavailable("the worker building the grid died; nothing was stored, "
                                  "try again") from None
            if not out["ok"]:
                raise ProblemError(out["problem"])
            if "npz" in out and not path.exists():
                data = out["npz"]
                await asyncio.to_thread(write_atomic, path, _bytes_writer(data))
            counts = out["grid"]
        grid_doc = {**counts, "cells_xyz": list(scene.cells),
                    "connectivity": scene.connectivity,
                    "pitch": pitch_as_given(scene.pitch, doc),
                    "workspace": {"min": scene.workspace_min.tolist(),
                                  "max": scene.workspace_max.tolist()}}
        row = self.store.add_scene(sid, scene.content_hash, doc, grid_doc, mesh_ids)
        return row, old is None

    def _build_done(self, content_hash: str) -> Any:
        def done(_fut: cf.Future[Any]) -> None:
            self._builds.pop(content_hash, None)

        return done

    # -------------------------------------------------------------- plans

    async def submit_plan(self, body: PlanIn) -> PlanRow:  # type: ignore[valid-type]
        """Validate a plan against its scene's grid, store it queued and submit it."""
        scene_row = self.store.find_scene(body.scene_id)  # type: ignore[attr-defined]
        if scene_row is None:
            raise UserError(f"no scene {body.scene_id!r}",  # type: ignore[attr-defined]
                            field="scene_id")
        request = plan_request(body)
        grid = self._grids.get(scene_row.content_hash)
        if grid is not None and grid.n_points <= 200_000:
            validate_request(grid, request, max_ant_walks=self.max_ant_walks)  # < 1 ms
        else:
            await asyncio.to_thread(self._validate, scene_row.content_hash, request)
        plan_id = uuid.uuid4().hex
        row = self.store.add_plan(plan_id, scene_row.id, request.to_doc())
        if self._closing:
            raise Unavailable("the service is stopping; the plan is queued for its next start")
        self._launch(row, scene_row)
        return row

    def _validate(self, content_hash: str, request: PlanRequest) -> None:
        validate_request(self.grid(content_hash), request, max_ant_walks=self.max_ant_walks)

    def _scene_payload(self, scene_row: SceneRow) -> Any:
        def load() -> tuple[Any, Grid]:
            scene = parse_scene(scene_row.doc, load_mesh=mesh_loader(self.store),
                                load_robot=robot_loader(store=self.store),
                                max_cells=None, max_memory=None)
            return scene, self.grid(scene_row.content_hash)

        shared = getattr(self.executor, "_shared", {}).get(scene_row.content_hash)
        return shared or self.executor.share(scene_row.content_hash, load())

    def _launch(self, row: PlanRow, scene_row: SceneRow | None = None) -> None:
        try:
            if self.executor.same_host:
                fut = self.executor.submit(plan_job, str(self.store.root), row.id)
            else:
                scene_row = scene_row or self.store.get_scene(row.scene_id)
                fut = self.executor.submit_shared(remote_plan_job,
                                                  self._scene_payload(scene_row), row.id,
                                                  row.request)
        except Exception as exc:
            log.exception("submitting plan %s failed", row.id)
            raise Unavailable(f"the executor did not take the plan ({exc}); it stays queued "
                              "for the next start") from None
        self._futures[row.id] = fut
        fut.add_done_callback(functools.partial(self._plan_finished, row.id))

    def _plan_finished(self, plan_id: str, fut: cf.Future[Any]) -> None:
        try:
            self._finish(plan_id, fut)
        except Exception:  # a callback must never raise into the executor's thread
            log.exception("finishing plan %s failed", plan_id)
        finally:
            if self._futures.get(plan_id) is fut:
                self._futures.pop(plan_id, None)

    def _finish(self, plan_id: str, fut: cf.Future[Any]) -> None:
        if fut.cancelled():
            if not self._closing:  # (at shutdown it stays queued for the next start)
                self.store.finish_plan(plan_id, "cancelled")
            return
        exc = fut.exception()
        if isinstance(exc, TaskCancelled):
            row = self.store.find_plan(plan_id)
            if self._closing or row is None:
                return
            if row.cancel:
                self.store.finish_plan(plan_id, "cancelled")
                return
            exc = WorkerDied("the task lost its input with a dead worker")  # retried below
        if exc is not None:
            if self._closing:
                return
            log.error("worker for plan %s died: %r", plan_id, exc)
            if not isinstance(exc, WorkerDied):
                self.store.finish_plan(plan_id, "failed", error=problem(
                    500, f"the executor lost the plan ({type(exc).__name__}: {exc})",
                    slug="worker-died", title="Worker died"))
                return
            row = self.store.find_plan(plan_id)
            if row is None or row.status not in ("queued", "running"):
                return
            if row.cancel:
                self.store.finish_plan(plan_id, "cancelled")
                return
            attempts = self.store.requeue(plan_id, count=row.status == "running"
                                          or not self.executor.same_host)
            if attempts > RETRIES:
                self.store.finish_plan(plan_id, "failed", error=worker_died(attempts, str(exc)))
                return
            log.warning("retrying plan %s (attempt %d)", plan_id, attempts + 1)
            self._launch(self.store.get_plan(plan_id))
            return
        out = fut.result()
        if isinstance(out, dict):  # a Dask worker's outcome: store it here
            self._store_outcome(plan_id, out)

    def _store_outcome(self, plan_id: str, out: dict[str, Any]) -> None:
        status = out["status"]
        if status == "cancelled" and self.store.cancel_reason(plan_id) == CANCEL_SHUTDOWN:
            return  # stays queued for the next start
        data = out.get("mcap")
        if data:
            try:
                write_atomic(self.store.run_path(plan_id), _bytes_writer(data))
            except OSError as exc:
                log.exception("recording of plan %s failed", plan_id)
                if status == "done":
                    self.store.finish_plan(plan_id, "failed", error=problem(
                        500, f"the recording could not be written: {exc}",
                        slug="plan-failed", title="Plan failed"))
                    return
        if self._writer is not None:  # progress written before this final state
            with contextlib.suppress(RuntimeError):
                self._writer.submit(lambda: None).result(timeout=5)
        self.store.finish_plan(plan_id, status, result=out["result"], error=out["error"],
                               progress=out["progress"])
        self._clear_cancel(plan_id)

    # -------------------------------------------------------------- Dask events

    def _on_event(self, event: Any) -> None:
        msg = event[1] if isinstance(event, tuple | list) and len(event) == 2 else event
        if self._writer is not None and isinstance(msg, dict):
            with contextlib.suppress(RuntimeError):
                self._writer.submit(self._apply_event, msg)

    def _apply_event(self, msg: dict[str, Any]) -> None:
        try:
            plan_id = str(msg["id"])
            if msg.get("event") == "started":
                self.store.start_plan(plan_id)
            elif msg.get("event") == "progress":
                self.store.set_progress(plan_id, msg["progress"])
        except Exception:  # noqa: BLE001 - a late event for a gone plan
            log.debug("event %r not applied", msg, exc_info=True)

    def _set_cancel(self, plan_id: str) -> None:
        from distributed import Event

        with contextlib.suppress(Exception):
            Event(cancel_event_name(plan_id), client=self.executor.client).set()  # type: ignore[attr-defined]

    def _clear_cancel(self, plan_id: str) -> None:
        if self.executor.same_host:
            return
        from distributed import Event

        with contextlib.suppress(Exception):
            Event(cancel_event_name(plan_id), client=self.executor.client).clear()  # type: ignore[attr-defined]

    # -------------------------------------------------------------- API calls

    async def verify(self, data: bytes) -> dict[str, Any]:
        """Verify a recording on a worker (CPU-heavy: never on the API's threads)."""
        fut = self.executor.submit(verify_job, data, self.max_cells, self.max_memory)
        try:
            out = await asyncio.wrap_future(fut)
        except WorkerDied:
            raise Unavailable("the worker verifying the recording died; try again") from None
        if not out["ok"]:
            raise ProblemError(out["problem"])
        return out["report"]  # type: ignore[no-any-return]

    async def wait(self, plan_id: str, timeout: float) -> PlanRow:
        """The plan's row once it is final or ``timeout`` seconds have passed."""
        loop = asyncio.get_running_loop()
        end = loop.time() + timeout
        while (fut := self._futures.get(plan_id)) is not None:
            left = end - loop.time()
            if left <= 0:
                break
            # asyncio.wait does not cancel on timeout: the plan runs on
            await asyncio.wait({asyncio.wrap_future(fut)}, timeout=left)
            # the plan's done-callback ran before this waiter's: final, or retried (a new
            # future, waited for in turn)
            if not fut.done() or self._futures.get(plan_id) is fut:
                break
        return self.store.get_plan(plan_id)

    def cancel(self, plan_id: str) -> PlanRow:
        """Cancel a plan: queued ones at once, running ones at their next progress tick."""
        row = self.store.request_cancel(plan_id)
        fut = self._futures.get(plan_id)
        if self.executor.same_host:
            if fut is not None and self.executor.cancel(fut):
                self.store.finish_plan(plan_id, "cancelled")
        elif row.status in ("queued", "running", "cancelled"):
            self._set_cancel(plan_id)  # a running plan stops at its next progress tick
            if row.status == "cancelled" and fut is not None:
                self.executor.cancel(fut)  # not started: the task need not run at all
        return self.store.get_plan(plan_id)


class ProblemError(UserError):
    """A worker's problem document, raised again in the API process."""

    def __init__(self, doc: dict[str, Any]) -> None:
        super().__init__(str(doc.get("detail", "error")), field=doc.get("field"))
        self.doc = doc
