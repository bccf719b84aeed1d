"""Where work runs: one seam, two executors. The only module that imports Dask.

* :class:`LocalExecutor` (the default): a process pool on this machine (``spawn``), nothing to
  start and nothing to configure. Its workers share the machine's disk with the caller.
* :class:`DaskExecutor`: a Dask ``distributed`` client, ``tcp://HOST:PORT`` for a running
  scheduler (``dask scheduler`` / ``dask worker`` on real machines) or ``local:N`` for a
  ``LocalCluster`` of N worker processes on loopback. Its workers share nothing but what
  travels with the tasks.

The seam (:class:`Executor`): :meth:`~Executor.submit` a typed job (a :class:`Job`: a frozen
dataclass with ``run(site, shared) -> outcome``, :mod:`.worker` holds one per kind) and get a
:class:`concurrent.futures.Future` of its typed outcome. A job runs against the executor's
:class:`Site`, what a worker offers the job: :meth:`Site.link` gives a plan its :class:`Link`
to the caller (start, progress and cancel, the final outcome). Where the workers share the
caller's disk (:class:`LocalSite`) a link writes the API's store itself; where they do not
(:class:`DaskSite`) it sends Dask events, which the executor hands to the callback given to
:meth:`~Executor.listen`, and the outcome travels back to be stored by the caller. The caller
sees only futures, outcomes and that callback: it never asks which executor it has.

A worker that dies under a task is reported as :class:`WorkerDied` (the caller decides about
retries, bounded by :data:`RETRIES`). Large inputs shared by many tasks (a scene and its
grid) are handed out once with :meth:`Executor.share` and travel once per worker, not once
per task: the local pool's workers read them from a file, Dask's from their worker memory;
either keeps them in the one worker-side cache (:class:`.cache.LRU`).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import itertools
import logging
import multiprocessing
import os
import pickle
import shutil
import tempfile
import threading
import time
import uuid
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol, TypeVar

from antpath.service.errors import UserError
from antpath.service.execution.cache import LRU

if TYPE_CHECKING:
    from antpath.service.execution.worker import PlanOutcome

log = logging.getLogger("antpath.executor")

__all__ = ["CONNECT_TIMEOUT", "RETRIES", "DaskExecutor", "DaskSite", "EventCallback",
           "Executor", "Job", "Link", "LocalExecutor", "LocalSite", "Lost", "Shared", "Site",
           "TaskCancelled", "ThreadExecutor", "WorkerDied", "local_workers", "map_tasks",
           "open_executor", "start_local_cluster"]

#: Retries of a task whose worker died under it (so at most ``RETRIES + 1`` attempts).
RETRIES = 2
#: Seconds to wait for a scheduler at start.
CONNECT_TIMEOUT = 5.0
#: Most shared values the local pool keeps as files (least recently used go first).
SHARED_FILES = 32
#: Dask event topic of the plans' links: ``{"id", "event": "started"|"progress", ...}``.
PLAN_TOPIC = "antpath-plan"

OutT_co = TypeVar("OutT_co", covariant=True)
OutT = TypeVar("OutT")


class WorkerDied(RuntimeError):
    """The worker running a task died (killed, out of memory, lost with its machine).

    ``started`` is True when the task is known to have been running on it (a Dask
    ``KilledWorker``), None when only the caller's own records can tell (the local pool:
    a task handed to a worker that died before the plan marked itself running).
    """

    def __init__(self, message: str, *, started: bool | None = None) -> None:
        super().__init__(message)
        self.started = started


class TaskCancelled(RuntimeError):
    """The task was cancelled before it ran (or lost its input with a dead worker)."""


@dataclass(frozen=True)
class Shared:
    """A handle to a value shared by many tasks (see :meth:`Executor.share`)."""

    key: str
    ref: Any  # local: the pickle file's path; Dask: the scattered future


# ----------------------------------------------------------------------------- the protocols


class Link(Protocol):
    """A plan's line to the caller, made on the worker by :meth:`Site.link`."""

    def start(self) -> bool:
        """Mark the plan running; False when it was cancelled before it started."""

    def progress(self, doc: dict[str, Any]) -> bool:
        """Report progress; True when the plan is to stop (cancelled)."""

    def finish(self, outcome: PlanOutcome) -> PlanOutcome:
        """The plan's outcome, stored here when the worker can.

        ``stored`` True; else returned whole for the caller to store.
        """


class Site(Protocol):
    """What a worker offers the jobs it runs (picklable: it travels with each task)."""

    def link(self, plan_id: str) -> Link:
        """The link of plan ``plan_id``."""


class Job(Protocol[OutT_co]):
    """A typed job: a frozen dataclass whose ``run`` gives one typed outcome.

    A job with a ``cancel_key`` (a plan's id) can be stopped while it runs through its
    link; :meth:`Executor.cancel` uses it.
    """

    def run(self, site: Site, shared: Any) -> OutT_co:
        """Run on a worker; ``shared`` is the value behind the task's :class:`Shared`."""


#: ``callback(plan_id, event, progress)`` of :meth:`Executor.listen`: ``event`` is
#: ``"started"`` or ``"progress"`` (then ``progress`` is the progress document).
EventCallback = Callable[[str, str, "dict[str, Any] | None"], None]


# ----------------------------------------------------------------------------- worker side

#: The worker-side cache of shared values (by key), filled on first use.
SHARED_VALUES: LRU[Any] = LRU(4)


def _load_pickle(path: str) -> Any:
    with open(path, "rb") as f:
        return pickle.load(f)  # noqa: S301 - our own file, written by share()


def _run_local(site: Site, job: Job[Any], key: str | None, path: str | None) -> Any:
    value = None if key is None else SHARED_VALUES.get_or_make(key,
                                                               lambda: _load_pickle(path or ""))
    return job.run(site, value)


def _run_dask(site: Site, job: Job[Any], key: str | None, value: Any) -> Any:
    shared = None if key is None else SHARED_VALUES.get_or_make(key, lambda: value)
    return job.run(site, shared)


def exit_with_parent(parent: int) -> None:
    """Pool initializer: a worker exits as soon as the process that started it is gone.

    Gone, killed with SIGKILL say: the worker does not finish its task for nobody.
    """

    def watch() -> None:
        while True:
            time.sleep(0.25)
            if os.getppid() != parent:
                os._exit(70)

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


class QuietLink:
    """A link to nobody: never cancelled, outcomes returned whole (batches, sweeps)."""

    def start(self) -> bool:
        return True

    def progress(self, doc: dict[str, Any]) -> bool:
        return False

    def finish(self, outcome: PlanOutcome) -> PlanOutcome:
        return outcome


@dataclass(frozen=True)
class LocalSite:
    """The local pool's site: the caller's data directory on the shared disk (or none)."""

    data_dir: str | None = None

    def link(self, plan_id: str) -> Link:
        """The link a plan's job reports its start, progress and outcome through."""
        if self.data_dir is None:
            return QuietLink()
        from antpath.service.execution.worker import StoreLink

        return StoreLink.open(self.data_dir, plan_id)


def cancel_event_name(plan_id: str) -> str:
    """The Dask ``Event`` a plan's link reads its cancel flag from."""
    return f"antpath-cancel-{plan_id}"


class DaskLink:
    """A Dask worker's link: events to the caller's client, the cancel flag from an Event."""

    def __init__(self, plan_id: str) -> None:
        from distributed import Event, get_worker

        self.plan_id = plan_id
        self.worker = get_worker()
        self.cancel = Event(cancel_event_name(plan_id))

    def _send(self, event: str, **extra: Any) -> None:
        self.worker.log_event(PLAN_TOPIC, {"id": self.plan_id, "event": event, **extra})

    def start(self) -> bool:
        if self.cancel.is_set():
            return False
        self._send("started")
        return True

    def progress(self, doc: dict[str, Any]) -> bool:
        self._send("progress", progress=doc)
        return bool(self.cancel.is_set())

    def finish(self, outcome: PlanOutcome) -> PlanOutcome:
        return outcome  # the caller stores it (its store is not here)


@dataclass(frozen=True)
class DaskSite:
    """A Dask worker's site: nothing shared with the caller but the Dask cluster."""

    def link(self, plan_id: str) -> Link:
        """The link a plan's job reports its start, progress and outcome through."""
        return DaskLink(plan_id)


# ----------------------------------------------------------------------------- the seam


class Executor:
    """What every executor offers (see the module docstring)."""

    kind = "local"
    workers = 1
    #: The site the executor's jobs run against.
    site: Site = LocalSite()

    def submit(self, job: Job[OutT], shared: Shared | None = None) -> cf.Future[OutT]:
        """Run ``job.run(site, value)`` on a worker, ``value`` the one behind ``shared``."""
        raise NotImplementedError

    def share(self, key: str, value: Any) -> Shared:
        """Hand ``value`` to the workers once under ``key`` (again: the same handle)."""
        raise NotImplementedError

    def shared(self, key: str) -> Shared | None:
        """The handle of a value already shared under ``key``, or None."""
        raise NotImplementedError

    def cancel(self, fut: cf.Future[Any]) -> bool:
        """Stop a task: one not started does not run (True).

        A started job with a ``cancel_key`` is told to stop through its link (False: it
        ends on its own).
        """
        return fut.cancel()

    def listen(self, callback: EventCallback) -> None:
        """Receive the start and progress of plans whose links cannot write the store.

        None on the local pool: its links write the caller's store themselves.
        """

    def chunk(self, calls: int) -> int:
        """How many consecutive calls of :func:`map_tasks` go to a worker at once."""
        return 1

    def worker_pids(self) -> list[int]:
        """The process ids of the live workers."""
        raise NotImplementedError

    def run_on_workers(self, job: Job[OutT]) -> list[OutT]:
        """``job`` once on every worker (warm-up)."""
        raise NotImplementedError

    def close(self, timeout: float = 10.0) -> None:
        """Stop the workers: queued jobs are cancelled, busy ones killed after ``timeout``."""
        raise NotImplementedError

    def describe(self) -> str:
        """One line for people: the kind and the workers."""
        return f"{self.kind} ({self.workers} workers)"


def _worker_main(conn: Any, parent: int) -> None:
    """A local worker process: run ``(task id, fn, args)`` messages until ``None``."""
    exit_with_parent(parent)
    conn.send(("ready", None, None))
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg is None:
            return
        tid, fn, args = msg
        try:
            out: tuple[Any, ...] = (tid, "ok", fn(*args))
        except BaseException as exc:  # noqa: BLE001 - handed to the caller
            out = (tid, "err", exc)
        try:
            conn.send(out)
        except Exception as exc:  # noqa: BLE001 - an unpicklable result or error
            conn.send((tid, "err", RuntimeError(f"the task's outcome did not pickle: {exc}")))


@dataclass
class _Slot:
    proc: Any = None
    conn: Any = None
    ready: bool = False
    task: int | None = None


class LocalExecutor(Executor):
    """Worker processes on this machine (``spawn``), each fed through its own pipe.

    Lean on purpose: a task is written to an idle worker's pipe by the caller's thread and
    its outcome read by one collector thread (no pool manager or feeder thread in between,
    whose hand-offs of the GIL cost milliseconds per task). A worker that dies fails only
    the task it was running (:class:`WorkerDied`) and is started again when needed.
    """

    kind = "local"

    def __init__(self, workers: int, *, data_dir: str | Path | None = None) -> None:
        self.workers = max(1, int(workers))
        self.site = LocalSite(None if data_dir is None else str(data_dir))
        self._slots = [_Slot() for _ in range(self.workers)]
        self._lock = threading.RLock()
        self._queue: deque[int] = deque()
        self._tasks: dict[int, tuple[cf.Future[Any], Callable[..., Any], tuple[Any, ...]]] = {}
        self._ids = itertools.count()
        self._closed = False
        self._wake_r, self._wake_w = os.pipe()
        self._collector: threading.Thread | None = None
        self._dir: Path | None = None
        self._shared: dict[str, Shared] = {}

    # ---------------------------------------------------------- processes

    def _spawn(self, slot: _Slot) -> None:
        ctx = multiprocessing.get_context("spawn")
        parent, child = ctx.Pipe()
        proc = ctx.Process(target=_worker_main, args=(child, os.getpid()),
                           name="antpath-worker", daemon=True)
        proc.start()
        child.close()
        slot.proc, slot.conn, slot.ready, slot.task = proc, parent, False, None
        if self._collector is None:
            self._collector = threading.Thread(target=self._collect, daemon=True,
                                               name="antpath-local-results")
            self._collector.start()
        os.write(self._wake_w, b"x")

    def _send(self, slot: _Slot, tid: int) -> bool:
        fut, fn, args = self._tasks[tid]
        slot.task = tid
        try:
            slot.conn.send((tid, fn, args))
        except (OSError, ValueError) as exc:  # the worker is gone: the collector sees it
            log.warning("sending a task to worker %s failed: %s", slot.proc.pid, exc)
            return False
        except Exception as exc:  # noqa: BLE001 - the arguments do not pickle
            slot.task = None
            self._tasks.pop(tid, None)
            fut.set_exception(exc)
            return False
        return True

    def _dispatch(self) -> None:
        """Queued tasks to idle workers; start workers for the rest (under the lock).

        Closing: idle workers are told to exit.
        """
        if self._closed:
            for slot in self._slots:
                if slot.proc is not None and slot.task is None:
                    with contextlib.suppress(OSError, ValueError):
                        slot.conn.send(None)
            return
        for slot in self._slots:
            if not self._queue:
                return
            if slot.proc is None and not self._closed:
                self._spawn(slot)
            elif slot.ready and slot.task is None:
                while self._queue and self._queue[0] not in self._tasks:
                    self._queue.popleft()
                if self._queue:
                    self._send(slot, self._queue.popleft())

    def submit(self, job: Job[OutT], shared: Shared | None = None) -> cf.Future[OutT]:
        """Run ``job.run(site, value)`` on a worker, ``value`` the one behind ``shared``."""
        key, ref = (None, None) if shared is None else (shared.key, shared.ref)
        return self._call(_run_local, self.site, job, key, ref)

    def _call(self, fn: Callable[..., Any], *args: Any) -> cf.Future[Any]:
        fut: cf.Future[Any] = cf.Future()
        with self._lock:
            if self._closed:
                raise RuntimeError("the executor is closed")
            tid = next(self._ids)
            self._tasks[tid] = (fut, fn, args)
            fut._antpath_tid = tid  # type: ignore[attr-defined]
            self._queue.append(tid)
            self._dispatch()
        return fut

    def _collect(self) -> None:
        from multiprocessing.connection import wait

        while not self._closed or any(s.task is not None for s in self._slots):
            with self._lock:
                live = [s for s in self._slots if s.proc is not None]
            waitables: dict[Any, _Slot] = {}
            for s in live:
                waitables[s.conn] = s
                waitables[s.proc.sentinel] = s
            try:
                ready = wait([*waitables, self._wake_r], timeout=1.0)
            except OSError:
                ready = []
            for r in ready:
                if r == self._wake_r:
                    os.read(self._wake_r, 4096)
                    continue
                slot = waitables[r]
                conn: Any = slot.conn
                if r is conn:
                    try:
                        msg: Any = slot.conn.recv()
                    except (EOFError, OSError):
                        self._lost(slot)
                        continue
                    self._outcome(slot, msg)
                elif slot.proc is not None and not slot.proc.is_alive():
                    # drain what the worker sent before it died, then fail its task
                    with contextlib.suppress(EOFError, OSError):
                        while slot.conn.poll():
                            self._outcome(slot, slot.conn.recv())
                    self._lost(slot)

    def _outcome(self, slot: _Slot, msg: tuple[Any, str, Any]) -> None:
        tid, kind, value = msg
        with self._lock:
            if tid == "ready":
                slot.ready = True
            else:
                slot.task = None
            entry = self._tasks.pop(tid, None) if tid != "ready" else None
            self._dispatch()
        if entry is not None:
            fut = entry[0]
            if kind == "ok":
                fut.set_result(value)
            else:
                fut.set_exception(value)

    def _lost(self, slot: _Slot) -> None:
        with self._lock:
            if slot.proc is None:
                return
            proc, tid = slot.proc, slot.task
            with contextlib.suppress(OSError):
                slot.conn.close()
            slot.proc, slot.conn, slot.ready, slot.task = None, None, False, None
            entry = self._tasks.pop(tid, None) if tid is not None else None
            self._dispatch()
        code = proc.exitcode
        if entry is not None:
            entry[0].set_exception(WorkerDied(f"worker process {proc.pid} died "
                                              f"(exit code {code})", started=None))

    # ---------------------------------------------------------- the seam

    def cancel(self, fut: cf.Future[Any]) -> bool:
        """Stop a task; True when it will not run."""
        tid = getattr(fut, "_antpath_tid", None)
        with self._lock:
            if tid is None or tid not in self._tasks or tid not in self._queue:
                return False
            self._queue.remove(tid)
            del self._tasks[tid]
        return fut.cancel()

    def share(self, key: str, value: Any) -> Shared:
        """Hand ``value`` to the workers once under ``key`` (again: the same handle)."""
        with self._lock:
            if key in self._shared:
                return self._shared[key]
        if self._dir is None:
            self._dir = Path(tempfile.mkdtemp(prefix="antpath-shared-"))
        path = self._dir / f"{uuid.uuid4().hex}.pickle"
        with open(path, "wb") as f:
            pickle.dump(value, f, protocol=pickle.HIGHEST_PROTOCOL)
        with self._lock:
            handle = self._shared.setdefault(key, Shared(key, str(path)))
            # the files of the least recently used values go (a long-running API sees many
            # scenes); a worker keeps what it read in its cache, the caller shares again
            while len(self._shared) > SHARED_FILES:
                old = self._shared.pop(next(iter(self._shared)))
                with contextlib.suppress(OSError):
                    os.unlink(old.ref)
        if handle.ref != str(path):
            with contextlib.suppress(OSError):
                path.unlink()
        return handle

    def shared(self, key: str) -> Shared | None:
        """The handle of a value already shared under ``key``, or None."""
        with self._lock:
            handle = self._shared.pop(key, None)
            if handle is not None:
                self._shared[key] = handle  # now the most recently used
            return handle

    def worker_pids(self) -> list[int]:
        """The process ids of the live workers."""
        with self._lock:
            return [s.proc.pid for s in self._slots if s.proc is not None and s.proc.is_alive()]

    def run_on_workers(self, job: Job[OutT]) -> list[OutT]:
        """``job`` once on every worker (warm-up); their outcomes."""
        # (the pool hands each to an idle worker: a warm-up job lingers a little, so that
        # every worker gets one)
        futs = [self.submit(job) for _ in range(self.workers)]
        return [f.result() for f in futs]

    def close(self, timeout: float = 10.0) -> None:
        """Stop the workers: queued jobs are cancelled, busy ones killed after ``timeout``."""
        with self._lock:
            self._closed = True
            queued = [self._tasks.pop(t) for t in list(self._queue) if t in self._tasks]
            self._queue.clear()
            self._dispatch()
            procs = [s.proc for s in self._slots if s.proc is not None]
        for fut, _, _ in queued:
            fut.cancel()
        end = time.monotonic() + timeout
        for proc in procs:
            proc.join(max(0.0, end - time.monotonic()))
        for proc in procs:  # e.g. a long grid build: no way to stop it politely
            if proc.is_alive():
                with contextlib.suppress(Exception):
                    proc.kill()
                proc.join(5)
        os.write(self._wake_w, b"x")
        if self._collector is not None:
            self._collector.join(5)
        if self._dir is not None:
            shutil.rmtree(self._dir, ignore_errors=True)
            self._dir = None
        self._shared.clear()


class DaskExecutor(Executor):
    """A Dask ``distributed`` client: a running scheduler, or a loopback ``LocalCluster``."""

    kind = "dask"
    site: Site = DaskSite()

    def __init__(self, scheduler: str) -> None:
        from distributed import Client, as_completed

        self.scheduler = scheduler
        self._cluster: Any = None
        self._shared: dict[str, Shared] = {}
        self._values: dict[str, Any] = {}
        self._lock = threading.Lock()
        n = local_workers(scheduler)
        try:
            if n is not None:
                self._cluster = start_local_cluster(n)
                address = self._cluster.scheduler_address
            else:
                address = scheduler
            self.client = Client(address, timeout=CONNECT_TIMEOUT,
                                 set_as_default=False)
            self._ac = as_completed(loop=self.client.loop, with_results=True,
                                    raise_errors=False)
        except (OSError, TimeoutError) as exc:
            if self._cluster is not None:
                with contextlib.suppress(Exception):
                    self._cluster.close()
            raise UserError(f"cannot reach the Dask scheduler at {scheduler}: "
                            f"{_one_line(exc)}", field="--scheduler") from None
        self.address = address
        self._outer: dict[Any, tuple[cf.Future[Any], str | None]] = {}
        self._counted = (1, 0.0)
        self._work = threading.Event()
        self._closed = False
        self._cancelled: set[str] = set()
        self._listener: EventCallback | None = None
        # the plans' events arrive on the client's loop: handed on by one thread, in order
        self._events: cf.ThreadPoolExecutor | None = None
        self._collector = threading.Thread(target=self._collect, name="antpath-dask-results",
                                           daemon=True)
        self._collector.start()

    @property
    def workers(self) -> int:  # type: ignore[override]
        """Workers the scheduler knows, refreshed at most once a second.

        The last count while the scheduler is unreachable, so that /healthz never waits.
        """
        now = time.monotonic()
        if now - self._counted[1] > 1.0 and self.client.status == "running":
            self._counted = (self._counted[0], now)
            with contextlib.suppress(Exception):
                info = self.client.scheduler_info(n_workers=-1)
                self._counted = (max(1, len(info["workers"])), now)
        return self._counted[0]

    def chunk(self, calls: int) -> int:
        """How many consecutive calls of :func:`map_tasks` go to a worker at once."""
        # the scheduler's few milliseconds per task paid once per chunk
        return max(1, min(8, calls // (8 * self.workers)))

    # ---------------------------------------------------------- events

    def listen(self, callback: EventCallback) -> None:
        """Receive the start and progress events of plans through ``callback``."""
        if self._events is None:
            self._events = cf.ThreadPoolExecutor(1, thread_name_prefix="antpath-events")
            self.client.subscribe_topic(PLAN_TOPIC, self._on_event)
        self._listener = callback

    def _on_event(self, event: Any) -> None:
        msg = event[1] if isinstance(event, tuple | list) and len(event) == 2 else event
        if self._events is not None and isinstance(msg, dict):
            with contextlib.suppress(RuntimeError):
                self._events.submit(self._deliver, msg)

    def _deliver(self, msg: dict[str, Any]) -> None:
        try:
            if self._listener is not None:
                self._listener(str(msg["id"]), str(msg.get("event")), msg.get("progress"))
        except Exception:  # noqa: BLE001 - a late event for a gone plan
            log.debug("event %r not applied", msg, exc_info=True)

    def _flush_events(self) -> None:
        """Wait until the events received so far are delivered (before an outcome)."""
        if self._events is not None:
            with contextlib.suppress(RuntimeError, cf.TimeoutError):
                self._events.submit(lambda: None).result(timeout=5)

    # ---------------------------------------------------------- tasks

    def _bridge(self, dfut: Any, cancel_key: str | None) -> cf.Future[Any]:
        """A concurrent future for a Dask one.

        Results are gathered by one collector thread through ``as_completed``
        (concurrently on the client's loop, not one by one).
        """
        outer: cf.Future[Any] = cf.Future()
        outer.set_running_or_notify_cancel()
        with self._lock:
            self._outer[dfut.key] = (outer, cancel_key)
            self._ac.add(dfut)
        outer._antpath_cancel = cancel_key  # type: ignore[attr-defined]
        outer._antpath_dask = dfut  # type: ignore[attr-defined]
        self._work.set()
        return outer

    def _collect(self) -> None:
        from distributed.scheduler import KilledWorker

        while not self._closed:
            if self._ac.is_empty():
                self._work.wait(0.2)
                self._work.clear()
                continue
            try:
                dfut, res = next(self._ac)
            except StopIteration:
                continue
            except Exception:  # noqa: BLE001 - the collector must live on
                log.exception("collecting a Dask result failed")
                continue
            with self._lock:
                outer, cancel_key = self._outer.pop(dfut.key, (None, None))
            if outer is None:
                continue
            if cancel_key is not None:
                self._flush_events()  # progress delivered before the final state
                self._clear_cancel(cancel_key)
            status = dfut.status
            if status == "finished":
                outer.set_result(res)
                continue
            exc = res[1] if isinstance(res, tuple) and len(res) == 3 else res
            if status == "cancelled" or "CancelledError" in type(exc).__name__:
                outer.set_exception(TaskCancelled("cancelled"))
            elif isinstance(exc, KilledWorker):
                outer.set_exception(WorkerDied(f"the Dask worker running the task died "
                                               f"({_one_line(exc)})", started=True))
            elif isinstance(exc, BaseException):
                outer.set_exception(exc)
            else:
                outer.set_exception(RuntimeError(f"the Dask task ended {status}: {exc!r}"))

    def submit(self, job: Job[OutT], shared: Shared | None = None) -> cf.Future[OutT]:
        """Run ``job.run(site, value)`` on a worker, ``value`` the one behind ``shared``."""
        key, value = (None, None) if shared is None else (shared.key, self._current(shared.key))
        dfut = self.client.submit(_run_dask, self.site, job, key, value, pure=False)
        return self._bridge(dfut, getattr(job, "cancel_key", None))

    def share(self, key: str, value: Any) -> Shared:
        """Hand ``value`` to the workers once under ``key`` (again: the same handle)."""
        with self._lock:
            if key not in self._shared:
                # on every worker at once (each gets it once); one dying loses no data
                fut = self.client.scatter([value], hash=False, broadcast=True)[0]
                self._shared[key] = Shared(key, fut)
                self._values[key] = value
            return self._shared[key]

    def shared(self, key: str) -> Shared | None:
        """The handle of a value already shared under ``key``, or None."""
        with self._lock:
            return self._shared.get(key)

    def _current(self, key: str) -> Any:
        """The scattered future of ``key``, scattered again if its data was lost."""
        with self._lock:
            fut = self._shared[key].ref
            if fut.status != "finished" and key in self._values:
                log.warning("shared data %s was lost with its workers; sending it again", key)
                fut = self.client.scatter([self._values[key]], hash=False,
                                           broadcast=True)[0]
                self._shared[key] = Shared(key, fut)
            return fut

    def cancel(self, fut: cf.Future[Any]) -> bool:
        """Set the job's cancel Event.

        Its link sees it at start or at its next progress tick (a task not started yet
        starts, sees it and ends at once).
        """
        if fut.done():
            return False
        key = getattr(fut, "_antpath_cancel", None)
        if key is None:  # no link to tell: the task need not run (or its result is dropped)
            with contextlib.suppress(Exception):
                self.client.cancel([fut._antpath_dask])  # type: ignore[attr-defined]
            return False
        from distributed import Event

        with contextlib.suppress(Exception):
            Event(cancel_event_name(key), client=self.client).set()
            with self._lock:
                self._cancelled.add(key)
        return False

    def _clear_cancel(self, key: str) -> None:
        with self._lock:
            if key not in self._cancelled:
                return
            self._cancelled.discard(key)
        from distributed import Event

        with contextlib.suppress(Exception):
            Event(cancel_event_name(key), client=self.client).clear()

    def worker_pids(self) -> list[int]:
        """The process ids of the live workers."""
        return sorted(int(p) for p in self.client.run(os.getpid).values())

    def run_on_workers(self, job: Job[OutT]) -> list[OutT]:
        """``job`` once on every worker (warm-up); their outcomes."""
        addresses = list(self.client.scheduler_info(n_workers=-1)["workers"])
        futs = [self.client.submit(_run_dask, self.site, job, None, None, workers=[a],
                                   allow_other_workers=False, pure=False) for a in addresses]
        return list(self.client.gather(futs))

    def close(self, timeout: float = 10.0) -> None:
        """Stop the workers: queued jobs are cancelled, busy ones killed after ``timeout``."""
        self._closed = True
        self._work.set()
        with contextlib.suppress(Exception):
            self.client.close(timeout=timeout)
        if self._cluster is not None:
            with contextlib.suppress(Exception):
                self._cluster.close(timeout=timeout)
        if self._events is not None:
            self._events.shutdown(wait=True)
        self._shared.clear()
        self._values.clear()

    def describe(self) -> str:
        """One line for people: the kind and the workers."""
        where = self.scheduler if self._cluster is None else \
            f"{self.scheduler} (LocalCluster at {self.address})"
        return f"dask {where}, {self.workers} workers"


class ThreadExecutor(Executor):
    """Jobs on threads of this process: a debugging and testing aid.

    What a job does is seen in this process; the same site as the local pool's.
    """

    kind = "threads"

    def __init__(self, workers: int = 1, *, data_dir: str | Path | None = None) -> None:
        self.workers = max(1, int(workers))
        self.site = LocalSite(None if data_dir is None else str(data_dir))
        self._pool = cf.ThreadPoolExecutor(self.workers, thread_name_prefix="antpath-job")
        self._shared: dict[str, Shared] = {}

    def submit(self, job: Job[OutT], shared: Shared | None = None) -> cf.Future[OutT]:
        """Run ``job.run(site, value)`` on a worker, ``value`` the one behind ``shared``."""
        return self._pool.submit(job.run, self.site, None if shared is None else shared.ref)

    def share(self, key: str, value: Any) -> Shared:
        """Hand ``value`` to the workers once under ``key`` (again: the same handle)."""
        return self._shared.setdefault(key, Shared(key, value))

    def shared(self, key: str) -> Shared | None:
        """The handle of a value already shared under ``key``, or None."""
        return self._shared.get(key)

    def worker_pids(self) -> list[int]:
        """The process ids of the live workers."""
        return [os.getpid()]

    def run_on_workers(self, job: Job[OutT]) -> list[OutT]:
        """``job`` once on every worker (warm-up); their outcomes."""
        return [job.run(self.site, None)]

    def close(self, timeout: float = 10.0) -> None:
        """Stop the workers: queued jobs are cancelled, busy ones killed after ``timeout``."""
        self._pool.shutdown(wait=True, cancel_futures=True)
        self._shared.clear()


def start_local_cluster(n: int) -> Any:
    """A Dask ``LocalCluster`` of ``n`` single-threaded worker processes on loopback.

    No dashboard, no worker profiler. Its scheduler does not retry tasks of dead workers itself
    (``allowed-failures`` 0): the callers count and bound the retries (:data:`RETRIES`).
    """
    import dask
    from distributed import LocalCluster

    with dask.config.set({"distributed.scheduler.allowed-failures": 0,
                          # the workers' sampling profiler holds the GIL every 10 ms:
                          # Python-heavy plans ran several times slower with it
                          "distributed.worker.profile.enabled": False}):
        return LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                            host="127.0.0.1", dashboard_address=None,
                            worker_dashboard_address=None, silence_logs=logging.ERROR)


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text[:300]


def local_workers(scheduler: str) -> int | None:
    """N of ``local:N``; None for a ``tcp://`` address. Raises a one-line UserError."""
    if scheduler.startswith("local:"):
        try:
            n = int(scheduler.split(":", 1)[1])
        except ValueError:
            n = 0
        if n < 1:
            raise UserError(f"{scheduler!r}: local:N needs a whole number of workers >= 1",
                            field="--scheduler")
        return n
    if scheduler.startswith(("tcp://", "tls://")) and len(scheduler) > 6:
        return None
    raise UserError(f"{scheduler!r} is not tcp://HOST:PORT or local:N", field="--scheduler")


def open_executor(scheduler: str | None, *, workers: int | None = None,
                  data_dir: str | Path | None = None) -> Executor:
    """The local pool (``scheduler`` None) or a Dask client; unreachable = one-line error.

    ``data_dir`` is the API's data directory, which the local pool's plan links write to
    (the Dask workers do not see it).
    """
    if scheduler is None:
        return LocalExecutor(workers or os.cpu_count() or 1, data_dir=data_dir)
    local_workers(scheduler)  # validate before importing distributed
    return DaskExecutor(scheduler)


# ----------------------------------------------------------------------------- many tasks


@dataclass(frozen=True)
class Lost:
    """A task given up after :data:`RETRIES` retries: its workers kept dying."""

    attempts: int
    detail: str


@dataclass(frozen=True)
class Chunk:
    """Several jobs run one after the other on one worker (:func:`map_tasks`)."""

    jobs: tuple[Job[Any], ...]

    def run(self, site: Site, shared: Any) -> list[Any]:
        return [job.run(site, shared) for job in self.jobs]


def map_tasks(executor: Executor, calls: Sequence[tuple[Shared | None, Job[Any]]], *,
              retries: int = RETRIES, window: int | None = None,
              chunk: int | None = None) -> Iterator[tuple[int, Any]]:
    """Run every ``(shared, job)`` of ``calls``; yield ``(i, outcome)`` as jobs finish.

    Consecutive calls go to a worker ``chunk`` at a time (default
    :meth:`Executor.chunk`: 1 on the local pool; on Dask up to 8, so that the scheduler's few
    milliseconds per task are paid once per chunk). A chunk whose worker died is submitted
    again (at most ``retries`` times), then its calls yield a :class:`Lost`. At most
    ``window`` chunks are in flight (default: 4 per worker), so a dying worker costs a retry
    of a few calls, not of all of them.
    """
    workers = executor.workers
    if chunk is None:
        chunk = executor.chunk(len(calls))
    groups: list[list[int]] = []
    for i, (shared, _) in enumerate(calls):
        if groups and len(groups[-1]) < chunk and calls[groups[-1][0]][0] is shared:
            groups[-1].append(i)
        else:
            groups.append([i])
    window = window or max(2, 4 * workers)
    attempts = [0] * len(groups)
    pending = list(range(len(groups)))[::-1]
    flight: dict[cf.Future[Any], int] = {}

    def launch(g: int) -> None:
        attempts[g] += 1
        shared = calls[groups[g][0]][0]
        fut = executor.submit(Chunk(tuple(calls[i][1] for i in groups[g])), shared)
        flight[fut] = g

    try:
        while pending or flight:
            while pending and len(flight) < window:
                launch(pending.pop())
            done, _ = cf.wait(list(flight), return_when=cf.FIRST_COMPLETED)
            for fut in done:
                g = flight.pop(fut)
                exc = fut.exception()
                if isinstance(exc, WorkerDied | TaskCancelled):  # (cancelled: lost input)
                    log.warning("tasks %s: %s (attempt %d)", groups[g], exc, attempts[g])
                    if attempts[g] <= retries:
                        pending.append(g)
                    else:
                        for i in groups[g]:
                            yield i, Lost(attempts[g], str(exc))
                    continue
                if exc is not None:
                    raise exc
                for i, value in zip(groups[g], fut.result(), strict=True):
                    yield i, value
    finally:
        for fut in flight:
            executor.cancel(fut)
