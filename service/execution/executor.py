"""Where work runs: one seam, two executors.

* :class:`LocalExecutor` (the default): a process pool on this machine (``spawn``), nothing to
  start and nothing to configure. Its workers share the machine's disk with the caller.
* :class:`DaskExecutor`: a Dask ``distributed`` client, ``tcp://HOST:PORT`` for a running
  scheduler (``dask scheduler`` / ``dask worker`` on real machines) or ``local:N`` for a
  ``LocalCluster`` of N worker processes on loopback. Its workers share nothing but what
  travels with the tasks.

Both hand out :class:`concurrent.futures.Future` objects, so callers (the API's job manager,
``sweep``, ``batch``) wait, chain and cancel in one way. A worker that dies under a task is
reported as :class:`WorkerDied` (the caller decides about retries, bounded by
:data:`RETRIES`). Large inputs shared by many tasks (a scene and its grid) are handed out
once with :meth:`Executor.share` and travel once per worker, not once per task: the local
pool's workers read them from a file, Dask's from their worker memory.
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
from collections import OrderedDict, deque
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from antpath.service.errors import UserError

log = logging.getLogger("antpath.executor")

#: Retries of a task whose worker died under it (so at most ``RETRIES + 1`` attempts).
RETRIES = 2
#: Seconds to wait for a scheduler at start.
CONNECT_TIMEOUT = 5.0


class WorkerDied(RuntimeError):
    """The worker running a task died (killed, out of memory, lost with its machine)."""


class TaskCancelled(RuntimeError):
    """The task was cancelled before it ran."""


@dataclass(frozen=True)
class Shared:
    """A handle to a value shared by many tasks (see :meth:`Executor.share`)."""

    key: str
    ref: Any  # local: the pickle file's path; Dask: the scattered future


# ----------------------------------------------------------------------------- worker side

_CACHE: OrderedDict[str, Any] = OrderedDict()
_CACHE_SIZE = 4
_CACHE_LOCK = threading.Lock()


def _cached(key: str, load: Callable[[], Any]) -> Any:
    with _CACHE_LOCK:
        if key in _CACHE:
            _CACHE.move_to_end(key)
            return _CACHE[key]
    value = load()
    with _CACHE_LOCK:
        _CACHE[key] = value
        while len(_CACHE) > _CACHE_SIZE:
            _CACHE.popitem(last=False)
    return value


def _load_pickle(path: str) -> Any:
    with open(path, "rb") as f:
        return pickle.load(f)  # noqa: S301 - our own file, written by share()


def _call_local(fn: Callable[..., Any], key: str, path: str, *args: Any) -> Any:
    return fn(_cached(key, lambda: _load_pickle(path)), *args)


def _call_dask(fn: Callable[..., Any], key: str, value: Any, *args: Any) -> Any:
    return fn(_cached(key, lambda: value), *args)


def exit_with_parent(parent: int) -> None:
    """Pool initializer: a worker exits as soon as the process that started it is gone.

    Gone, say, killed with SIGKILL: the worker does not finish its task for nobody.
    """

    def watch() -> None:
        while True:
            time.sleep(0.25)
            if os.getppid() != parent:
                os._exit(70)

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


# ----------------------------------------------------------------------------- the seam


class Executor:
    """What both executors offer."""

    kind = "local"
    #: True when the workers see this machine's disk (the API's data directory).
    same_host = True
    workers = 1

    def submit(self, fn: Callable[..., Any], *args: Any) -> cf.Future[Any]:
        """Run ``fn(*args)`` on a worker; the future of its result."""
        raise NotImplementedError

    def share(self, key: str, value: Any) -> Shared:
        """Hand ``value`` out once under ``key`` for tasks of :meth:`submit_shared`."""
        raise NotImplementedError

    def submit_shared(self, fn: Callable[..., Any], shared: Shared, *args: Any
                      ) -> cf.Future[Any]:
        """``fn(value, *args)`` on a worker, ``value`` the one behind ``shared``."""
        raise NotImplementedError

    def cancel(self, fut: cf.Future[Any]) -> bool:
        """Cancel a task that has not started; True when it will not run."""
        return fut.cancel()

    def worker_pids(self) -> list[int]:
        """The process ids of the live workers."""
        raise NotImplementedError

    def run_on_workers(self, fn: Callable[..., Any], *args: Any) -> list[Any]:
        """``fn(*args)`` once on every worker (warm-up)."""
        raise NotImplementedError

    def close(self, timeout: float = 10.0) -> None:
        """Cancel queued tasks, stop the workers (waiting up to ``timeout`` seconds)."""
        raise NotImplementedError

    def describe(self) -> str:
        """One line naming the executor and its worker count."""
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
    same_host = True

    def __init__(self, workers: int) -> None:
        self.workers = max(1, int(workers))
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

    def submit(self, fn: Callable[..., Any], *args: Any) -> cf.Future[Any]:
        """Queue ``fn(*args)`` for the next idle worker; the future of its result."""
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
                                              f"(exit code {code})"))

    # ---------------------------------------------------------- the seam

    def cancel(self, fut: cf.Future[Any]) -> bool:
        """Drop a task still queued; True when it will not run."""
        tid = getattr(fut, "_antpath_tid", None)
        with self._lock:
            if tid is None or tid not in self._tasks or tid not in self._queue:
                return False
            self._queue.remove(tid)
            del self._tasks[tid]
        return fut.cancel()

    def share(self, key: str, value: Any) -> Shared:
        """Pickle ``value`` once to a temporary file the workers read (and cache)."""
        if key not in self._shared:
            if self._dir is None:
                self._dir = Path(tempfile.mkdtemp(prefix="antpath-shared-"))
            path = self._dir / f"{uuid.uuid4().hex}.pickle"
            with open(path, "wb") as f:
                pickle.dump(value, f, protocol=pickle.HIGHEST_PROTOCOL)
            self._shared[key] = Shared(key, str(path))
        return self._shared[key]

    def submit_shared(self, fn: Callable[..., Any], shared: Shared, *args: Any
                      ) -> cf.Future[Any]:
        """``fn(value, *args)`` on a worker, which loads ``value`` from its file once."""
        return self.submit(_call_local, fn, shared.key, shared.ref, *args)

    def worker_pids(self) -> list[int]:
        """The process ids of the live worker processes."""
        with self._lock:
            return [s.proc.pid for s in self._slots if s.proc is not None and s.proc.is_alive()]

    def run_on_workers(self, fn: Callable[..., Any], *args: Any) -> list[Any]:
        """``fn(*args)`` as one task per worker slot (warm-up); their results."""
        futs = [self.submit(fn, *args) for _ in range(self.workers)]
        return [f.result() for f in futs]

    def close(self, timeout: float = 10.0) -> None:
        """Cancel queued tasks, let the workers finish, kill those still busy after ``timeout``."""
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
    same_host = False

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
        self._outer: dict[Any, cf.Future[Any]] = {}
        self._counted = (1, 0.0)
        self._work = threading.Event()
        self._closed = False
        self._collector = threading.Thread(target=self._collect, name="antpath-dask-results",
                                           daemon=True)
        self._collector.start()

    @property
    def workers(self) -> int:  # type: ignore[override]
        """Workers the scheduler knows.

        Refreshed at most once a second; the last count while the scheduler is
        unreachable, so that /healthz never waits on it.
        """
        now = time.monotonic()
        if now - self._counted[1] > 1.0 and self.client.status == "running":
            self._counted = (self._counted[0], now)
            with contextlib.suppress(Exception):
                info = self.client.scheduler_info(n_workers=-1)
                self._counted = (max(1, len(info["workers"])), now)
        return self._counted[0]

    def _bridge(self, dfut: Any) -> cf.Future[Any]:
        """A concurrent future for a Dask one.

        Results are gathered by one collector thread through ``as_completed``
        (concurrently on the client's loop, not one by one).
        """
        outer: cf.Future[Any] = cf.Future()
        outer.set_running_or_notify_cancel()
        outer._antpath_dask = dfut  # type: ignore[attr-defined]
        with self._lock:
            self._outer[dfut.key] = outer
            self._ac.add(dfut)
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
                outer = self._outer.pop(dfut.key, None)
            if outer is None:
                continue
            status = dfut.status
            if status == "finished":
                outer.set_result(res)
                continue
            exc = res[1] if isinstance(res, tuple) and len(res) == 3 else res
            if status == "cancelled" or "CancelledError" in type(exc).__name__:
                outer.set_exception(TaskCancelled("cancelled"))
            elif isinstance(exc, KilledWorker):
                outer.set_exception(WorkerDied(f"the Dask worker running the task died "
                                               f"({_one_line(exc)})"))
            elif isinstance(exc, BaseException):
                outer.set_exception(exc)
            else:
                outer.set_exception(RuntimeError(f"the Dask task ended {status}: {exc!r}"))

    def submit(self, fn: Callable[..., Any], *args: Any) -> cf.Future[Any]:
        """Submit ``fn(*args)`` to the Dask cluster; a concurrent future of its result."""
        return self._bridge(self.client.submit(fn, *args, pure=False))

    def share(self, key: str, value: Any) -> Shared:
        """Scatter ``value`` to every worker once (broadcast), kept to scatter again if lost."""
        with self._lock:
            if key not in self._shared:
                # on every worker at once (each gets it once); one dying loses no data
                fut = self.client.scatter([value], hash=False, broadcast=True)[0]
                self._shared[key] = Shared(key, fut)
                self._values[key] = value
            return self._shared[key]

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

    def submit_shared(self, fn: Callable[..., Any], shared: Shared, *args: Any
                      ) -> cf.Future[Any]:
        """``fn(value, *args)`` on a Dask worker, ``value`` the scattered one behind ``shared``."""
        return self._bridge(self.client.submit(_call_dask, fn, shared.key,
                                               self._current(shared.key), *args, pure=False))

    def cancel(self, fut: cf.Future[Any]) -> bool:
        """Ask Dask to cancel the task; always False (it may be running already)."""
        dfut = getattr(fut, "_antpath_dask", None)
        if dfut is None:
            return False
        with contextlib.suppress(Exception):
            self.client.cancel([dfut])
        return False  # it may be running already: the caller's cancel flag stops it

    def worker_pids(self) -> list[int]:
        """The process ids of the Dask workers, sorted."""
        return sorted(int(p) for p in self.client.run(os.getpid).values())

    def run_on_workers(self, fn: Callable[..., Any], *args: Any) -> list[Any]:
        """``fn(*args)`` once pinned to each worker the scheduler knows; their results."""
        addresses = list(self.client.scheduler_info(n_workers=-1)["workers"])
        futs = [self.client.submit(fn, *args, workers=[a], allow_other_workers=False,
                                   pure=False) for a in addresses]
        return list(self.client.gather(futs))

    def close(self, timeout: float = 10.0) -> None:
        """Close the client and a LocalCluster it started (each within ``timeout``)."""
        self._closed = True
        self._work.set()
        with contextlib.suppress(Exception):
            self.client.close(timeout=timeout)
        if self._cluster is not None:
            with contextlib.suppress(Exception):
                self._cluster.close(timeout=timeout)
        self._shared.clear()
        self._values.clear()

    def describe(self) -> str:
        """One line naming the scheduler (and LocalCluster) and the worker count."""
        where = self.scheduler if self._cluster is None else \
            f"{self.scheduler} (LocalCluster at {self.address})"
        return f"dask {where}, {self.workers} workers"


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


def open_executor(scheduler: str | None, *, workers: int | None = None) -> Executor:
    """The local pool (``scheduler`` None) or a Dask client; unreachable = one-line error."""
    if scheduler is None:
        return LocalExecutor(workers or os.cpu_count() or 1)
    local_workers(scheduler)  # validate before importing distributed
    return DaskExecutor(scheduler)


# ----------------------------------------------------------------------------- many tasks


@dataclass(frozen=True)
class Lost:
    """A task given up after :data:`RETRIES` retries: its workers kept dying."""

    attempts: int
    detail: str


def _chunk_shared(value: Any, fn: Callable[..., Any], arglist: list[tuple[Any, ...]]
                  ) -> list[Any]:
    return [fn(value, *a) for a in arglist]


def _chunk_plain(fn: Callable[..., Any], arglist: list[tuple[Any, ...]]) -> list[Any]:
    return [fn(*a) for a in arglist]


def map_tasks(executor: Executor, fn: Callable[..., Any],
              calls: Sequence[tuple[Shared | None, tuple[Any, ...]]], *,
              retries: int = RETRIES, window: int | None = None,
              chunk: int | None = None) -> Iterator[tuple[int, Any]]:
    """Run ``fn([shared value,] *args)`` for every ``(shared, args)`` of ``calls``.

    Yields ``(i, result)`` as tasks finish.

    Consecutive calls go to a worker ``chunk`` at a time (default: 1 on the local pool; on
    Dask up to 8, so that the scheduler's few milliseconds per task are paid once per
    chunk). A chunk whose worker died is submitted again (at most ``retries`` times), then
    its calls yield a :class:`Lost`. At most ``window`` chunks are in flight (default: 4 per
    worker), so a dying worker costs a retry of a few calls, not of all of them.
    """
    workers = executor.workers
    if chunk is None:
        chunk = 1 if executor.same_host else max(1, min(8, len(calls) // (8 * workers)))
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
        arglist = [calls[i][1] for i in groups[g]]
        if shared is not None:
            fut = executor.submit_shared(_chunk_shared, shared, fn, arglist)
        else:
            fut = executor.submit(_chunk_plain, fn, arglist)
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
