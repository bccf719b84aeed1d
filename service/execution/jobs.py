"""The API's job manager: grid builds and plans off the event loop, progress, cancel.

The work itself runs as the typed jobs of :mod:`antpath.service.execution.worker` on an
executor (:mod:`antpath.service.execution.executor`): the local process pool (default) or a
Dask cluster, behind one seam: a job goes in, a future of its typed outcome comes out. The
store stays here, on the API host. Where a plan's start, progress and outcome are written
is the executor's site's business (on the local pool the workers write the shared store;
from Dask they arrive as events, given to :meth:`Jobs._on_event`, and as an outcome not yet
stored, stored here with the same :func:`~.worker.store_outcome`); the manager never asks
which executor it has.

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
import uuid
from typing import Any

from antpath.geometry.budget import DEFAULT_MAX_MEMORY
from antpath.geometry.grid import Grid, load_npz
from antpath.geometry.scene import MeshObstacle, MeshSource, parse_scene
from antpath.request import PlanRequest
from antpath.service.artifacts.text import pitch_as_given
from antpath.service.errors import Unavailable, UserError
from antpath.service.execution.cache import LRU
from antpath.service.execution.executor import (
    RETRIES,
    Executor,
    Shared,
    TaskCancelled,
    WorkerDied,
    open_executor,
)
from antpath.service.execution.planning import validate_request
from antpath.service.execution.worker import (
    BuildJob,
    PlanJob,
    PlanOutcome,
    VerifyJob,
    WarmUp,
    grid_counts,
    mesh_loader,
    store_outcome,
)
from antpath.service.server.models import PlanIn, SceneIn, plan_request
from antpath.service.server.problems import problem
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


class Jobs:
    """The API's side of the executor: submit, wait, cancel; scene builds with a grid cache.

    ``scheduler`` is None for the local pool of ``workers`` processes, else a Dask address
    (``tcp://HOST:PORT`` or ``local:N``), connected here (one-line error when unreachable).
    ``executor`` replaces both (an executor made by the caller, closed by :meth:`shutdown`).
    """

    def __init__(self, store: Store, *, workers: int, max_cells: int | None,
                 max_ant_walks: int | None = None,
                 max_memory: int | None = DEFAULT_MAX_MEMORY,
                 scheduler: str | None = None, executor: Executor | None = None) -> None:
        self.store = store
        self.max_cells = max_cells
        self.max_memory = max_memory
        self.max_ant_walks = max_ant_walks
        self.executor: Executor = executor if executor is not None else open_executor(
            scheduler, workers=workers, data_dir=store.root)
        self._futures: dict[str, cf.Future[PlanOutcome]] = {}
        self._builds: dict[str, cf.Future[Any]] = {}
        self._grids: LRU[Grid] = LRU(8)
        self._closing = False
        self.executor.listen(self._on_event)

    @property
    def workers(self) -> int:
        """Workers of the executor."""
        return self.executor.workers

    # -------------------------------------------------------------- lifecycle

    def warm_up(self) -> list[int]:
        """Start every worker (imports and JIT done once, before the first request)."""
        return self.executor.run_on_workers(WarmUp())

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
            self.executor.cancel(fut)
        if self._futures:
            cf.wait(list(self._futures.values()), timeout=min(timeout, 5.0))
        self.executor.close(timeout)
        self.store.requeue_live(count=False)
        self.store.recover_files()

    # -------------------------------------------------------------- scenes

    def grid(self, content_hash: str) -> Grid:
        """The grid stored under ``content_hash``, loaded once into the cache."""
        def load() -> Grid:
            with open(self.store.grid_path(content_hash), "rb") as f:
                return load_npz(f)

        return self._grids.get_or_make(content_hash, load)

    def _submit_build(self, doc: dict[str, Any], mesh_ids: tuple[str, ...]) -> cf.Future[Any]:
        meshes = {}
        for mid in mesh_ids:
            row, data = self.store.mesh_bytes(mid)
            meshes[mid] = MeshSource(name=row.filename, data=data, file_type=row.format)
        return self.executor.submit(BuildJob(doc, meshes, self.max_cells, self.max_memory))

    async def create_scene(self, body: SceneIn) -> tuple[SceneRow, bool]:
        """Validate a scene, build (or reuse) its grid, store it; (row, created)."""
        doc = body.to_doc()
        scene = await asyncio.to_thread(parse_scene, doc, load_mesh=mesh_loader(self.store),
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
                fut = self._submit_build(doc, mesh_ids)  # (no await: one build per hash)
                self._builds[scene.content_hash] = fut
                fut.add_done_callback(self._build_done(scene.content_hash))
            try:
                out = await asyncio.wrap_future(fut)
            except WorkerDied:
                raise Unavailable("the worker building the grid died; nothing was stored, "
                                  "try again") from None
            if out.problem is not None:
                raise ProblemError(out.problem)
            if out.npz is not None and not path.exists():
                await asyncio.to_thread(write_atomic, path, _bytes_writer(out.npz))
            counts = out.counts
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
        """Store a plan request, queue it on the executor and return its row."""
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
        if self.executor.shared(scene_row.content_hash) is None:
            await asyncio.to_thread(self._scene_payload, scene_row)
        self._launch(row, scene_row)
        return row

    def _validate(self, content_hash: str, request: PlanRequest) -> None:
        validate_request(self.grid(content_hash), request, max_ant_walks=self.max_ant_walks)

    def _scene_payload(self, scene_row: SceneRow) -> Shared:
        """The scene and its grid, shared with the workers once (by content hash)."""
        shared = self.executor.shared(scene_row.content_hash)
        if shared is None:
            scene = parse_scene(scene_row.doc, load_mesh=mesh_loader(self.store),
                                max_cells=None, max_memory=None)
            shared = self.executor.share(scene_row.content_hash,
                                         (scene, self.grid(scene_row.content_hash)))
        return shared

    def _launch(self, row: PlanRow, scene_row: SceneRow | None = None) -> None:
        try:
            scene_row = scene_row or self.store.get_scene(row.scene_id)
            fut = self.executor.submit(PlanJob(row.id, row.request),
                                       self._scene_payload(scene_row))
        except Exception as exc:
            log.exception("submitting plan %s failed", row.id)
            raise Unavailable(f"the executor did not take the plan ({exc}); it stays queued "
                              "for the next start") from None
        self._futures[row.id] = fut
        fut.add_done_callback(functools.partial(self._plan_finished, row.id))

    def _plan_finished(self, plan_id: str, fut: cf.Future[PlanOutcome]) -> None:
        try:
            self._finish(plan_id, fut)
        except Exception:  # a callback must never raise into the executor's thread
            log.exception("finishing plan %s failed", plan_id)
        finally:
            if self._futures.get(plan_id) is fut:
                self._futures.pop(plan_id, None)

    def _finish(self, plan_id: str, fut: cf.Future[PlanOutcome]) -> None:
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
            # retried below
            exc = WorkerDied("the task lost its input with a dead worker", started=True)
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
            # an attempt counts once the plan ran (as the store says, unless the executor
            # knows better)
            started = row.status == "running" if exc.started is None else exc.started
            attempts = self.store.requeue(plan_id, count=started)
            if attempts > RETRIES:
                self.store.finish_plan(plan_id, "failed", error=worker_died(attempts, str(exc)))
                return
            log.warning("retrying plan %s (attempt %d)", plan_id, attempts + 1)
            self._launch(self.store.get_plan(plan_id))
            return
        out = fut.result()
        if not out.stored:
            store_outcome(self.store, plan_id, out)

    def _on_event(self, plan_id: str, event: str, progress: dict[str, Any] | None) -> None:
        """A plan's start or progress that its worker could not write here itself."""
        if event == "started":
            self.store.start_plan(plan_id)
        elif event == "progress" and progress is not None:
            self.store.set_progress(plan_id, progress)

    # -------------------------------------------------------------- API calls

    async def verify(self, data: bytes) -> dict[str, Any]:
        """Verify a recording on a worker (CPU-heavy: never on the API's threads)."""
        fut = self.executor.submit(VerifyJob(data, self.max_cells, self.max_memory))
        try:
            out = await asyncio.wrap_future(fut)
        except WorkerDied:
            raise Unavailable("the worker verifying the recording died; try again") from None
        if out.problem is not None:
            raise ProblemError(out.problem)
        return out.report or {}

    async def wait(self, plan_id: str, timeout: float) -> PlanRow:
        """The plan's row once it has ended, or as it is after ``timeout`` seconds."""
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
        """Ask a plan to stop; its row as it stands."""
        row = self.store.request_cancel(plan_id)
        fut = self._futures.get(plan_id)
        # the store's flag stops a plan its worker runs against this store; the executor
        # stops the task itself (not started: it does not run) or tells its link
        if (fut is not None and row.status in ("queued", "running", "cancelled")
                and self.executor.cancel(fut)):
            self.store.finish_plan(plan_id, "cancelled")
        return self.store.get_plan(plan_id)


class ProblemError(UserError):
    """A worker's problem document, raised again in the API process."""

    def __init__(self, doc: dict[str, Any]) -> None:
        super().__init__(str(doc.get("detail", "error")), field=doc.get("field"))
        self.doc = doc
