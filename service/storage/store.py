"""The API's storage: one data directory with an SQLite index (WAL) and plain files.

Layout under ``data_dir``::

    antpath.sqlite3          index and metadata (meshes, scenes, plans)
    meshes/<sha256>.<ext>    uploaded meshes, byte for byte, stored once
    grids/<hash>.npz         grids, keyed by Scene.content_hash (the cache)
    grids/<hash>.pre.txt     the paper's pre-processor file, written on first request
    runs/<plan id>.mcap      plan recordings

Plans are durable: one accepted is ``queued`` in the index before the API answers, and a
restart queues again whatever a dead server left live (:meth:`Store.recover`).

Every file is written to a temporary name in the same directory, fsynced and renamed, so a
listed file is always complete (a plan's recording is fsynced just after its rename, off the
plan's critical path: ``service.worker.sync_later``). Several processes (the API and its
workers) open the same database; SQLite's WAL mode and a busy timeout serialise their writes.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import sqlite3
import threading
import time
import uuid
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from antpath.service.errors import Conflict, NotFound

log = logging.getLogger("antpath.store")

DB_NAME = "antpath.sqlite3"
TMP_PREFIX = ".tmp-"
FINAL_STATUSES = ("done", "failed", "cancelled")
LIVE_STATUSES = ("queued", "running")
CANCEL_USER = 1  # plans.cancel: DELETE /plans/{id}
CANCEL_SHUTDOWN = 2  # plans.cancel: the server is stopping

SERVER_RESTARTED = {"type": "/problems/server-restarted", "title": "Server restarted",
                    "status": 503, "detail": "server restarted before the plan finished"}

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meshes (
    id TEXT PRIMARY KEY,
    filename TEXT NOT NULL,
    format TEXT NOT NULL,
    size INTEGER NOT NULL,
    summary TEXT NOT NULL,
    created REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS scenes (
    id TEXT PRIMARY KEY,
    content_hash TEXT NOT NULL,
    doc TEXT NOT NULL,
    grid TEXT NOT NULL,
    created REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS scene_meshes (
    scene_id TEXT NOT NULL REFERENCES scenes(id),
    mesh_id TEXT NOT NULL,
    PRIMARY KEY (scene_id, mesh_id)
);
CREATE INDEX IF NOT EXISTS scene_meshes_mesh ON scene_meshes(mesh_id);
CREATE TABLE IF NOT EXISTS plans (
    seq INTEGER PRIMARY KEY AUTOINCREMENT,
    id TEXT NOT NULL UNIQUE,
    scene_id TEXT NOT NULL,
    status TEXT NOT NULL,
    request TEXT NOT NULL,
    progress TEXT,
    error TEXT,
    result TEXT,
    cancel INTEGER NOT NULL DEFAULT 0,
    attempts INTEGER NOT NULL DEFAULT 0,
    created REAL NOT NULL,
    started REAL,
    finished REAL
);
"""


@dataclass(frozen=True)
class MeshRow:
    """A stored mesh.

    Attributes
    ----------
    id : str
        The sha256 of the file.
    summary : dict
        ``geometry.scene.mesh_summary`` of the loaded mesh (triangles, bounds, ...).
    created : float
        Unix time of the first upload.
    """

    id: str
    filename: str
    format: str
    size: int
    summary: dict[str, Any]
    created: float


@dataclass(frozen=True)
class SceneRow:
    """A stored scene.

    Attributes
    ----------
    doc : dict
        The scene document as submitted.
    grid : dict
        The grid's counts, ``cells_xyz``, ``connectivity``, ``pitch`` and ``workspace``.
    mesh_ids : tuple of str
        The meshes the scene uses, sorted.
    """

    id: str
    content_hash: str
    doc: dict[str, Any]
    grid: dict[str, Any]
    mesh_ids: tuple[str, ...]
    created: float


@dataclass(frozen=True)
class PlanRow:
    """A stored plan: its request, status and, as it runs and ends, progress, result or error.

    Attributes
    ----------
    request : dict
        The seeded request document (``PlanRequest.to_doc``).
    progress, error, result : dict or None
        The last progress document, the problem document of a failed plan, the result
        document (``PlanDoc``) of a done one.
    cancel : bool
        Whether a cancel was requested.
    created, started, finished : float or None
        Unix times.
    """

    id: str
    scene_id: str
    status: str
    request: dict[str, Any]
    progress: dict[str, Any] | None
    error: dict[str, Any] | None
    result: dict[str, Any] | None
    cancel: bool
    created: float
    started: float | None
    finished: float | None


def write_atomic(path: Path, write: Callable[[IO[bytes]], None]) -> None:
    """Write ``path`` through ``write(file)``: temporary name, fsync, rename, fsync dir.

    On any error the temporary file is removed and nothing appears under ``path``.
    """
    tmp = path.with_name(f"{TMP_PREFIX}{uuid.uuid4().hex}-{path.name}")
    try:
        with open(tmp, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    fsync_dir(path.parent)


def fsync_dir(directory: Path) -> None:
    """Flush a directory's entries (a rename into it) to disk."""
    fd = os.open(directory, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _loads(text: str | None) -> Any:
    return None if text is None else json.loads(text)


def _dumps(obj: Any) -> str:
    return json.dumps(obj, separators=(",", ":"), allow_nan=False)


class Store:
    """Metadata in SQLite and files in the data directory (thread-safe, multi-process)."""

    def __init__(self, data_dir: Path) -> None:
        self.root = Path(data_dir)
        self.meshes_dir = self.root / "meshes"
        self.grids_dir = self.root / "grids"
        self.runs_dir = self.root / "runs"
        for d in (self.root, self.meshes_dir, self.grids_dir, self.runs_dir):
            d.mkdir(parents=True, exist_ok=True)
        self._lock = threading.RLock()
        self._db = sqlite3.connect(self.root / DB_NAME, timeout=30.0, isolation_level=None,
                                   check_same_thread=False)
        self._db.row_factory = sqlite3.Row
        self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute("PRAGMA synchronous=NORMAL")
        self._db.execute("PRAGMA foreign_keys=ON")
        with self._lock:
            self._db.executescript(_SCHEMA)
            self._migrate()

    def close(self) -> None:
        """Close the SQLite connection."""
        with self._lock:
            self._db.close()

    @contextlib.contextmanager
    def _tx(self) -> Iterator[sqlite3.Connection]:
        with self._lock:
            self._db.execute("BEGIN IMMEDIATE")
            try:
                yield self._db
            except BaseException:
                self._db.execute("ROLLBACK")
                raise
            self._db.execute("COMMIT")

    def _query(self, sql: str, args: tuple[Any, ...] = ()) -> list[sqlite3.Row]:
        with self._lock:
            return self._db.execute(sql, args).fetchall()

    # ------------------------------------------------------------------ start-up

    def _migrate(self) -> None:
        cols = {r[1] for r in self._db.execute("PRAGMA table_info(plans)").fetchall()}
        if "attempts" not in cols:  # a data directory of an older version
            self._db.execute("ALTER TABLE plans ADD COLUMN attempts INTEGER NOT NULL "
                             "DEFAULT 0")

    def recover(self, *, max_attempts: int = 3) -> int:
        """After a restart: queue again the plans a dead server left live, drop temporary files.

        A plan that was running counts an attempt (its worker or the server died
        under it); one that reached ``max_attempts`` fails with a ``worker-died`` problem.

        Returns the number of plans queued again.
        """
        self.requeue_live(count=True)
        err = _dumps({"type": "/problems/worker-died", "title": "Worker died", "status": 500,
                      "detail": f"the plan was interrupted {max_attempts} times (its worker "
                                "or the server died under it each time); it is not retried "
                                "again"})
        with self._tx() as db:
            db.execute("UPDATE plans SET status='failed', error=?, finished=? WHERE "
                       "status='queued' AND attempts>=?", (err, time.time(), max_attempts))
            n = db.execute("SELECT COUNT(*) FROM plans WHERE status='queued'").fetchone()[0]
        self.recover_files()
        return int(n)

    def recover_files(self) -> None:
        """Drop temporary files (of writes a killed process left half done)."""
        for d in (self.meshes_dir, self.grids_dir, self.runs_dir):
            for p in d.glob(f"{TMP_PREFIX}*"):
                with contextlib.suppress(OSError):
                    p.unlink()

    def requeue_live(self, *, count: bool) -> int:
        """Every live plan back to ``queued``; returns how many.

        Progress and start are reset, the shutdown cancel flag cleared; with ``count``,
        running ones count an attempt. Plans a user cancelled become ``cancelled``.
        """
        with self._tx() as db:
            if count:
                db.execute("UPDATE plans SET attempts=attempts+1 WHERE status='running'")
            cur = db.execute("UPDATE plans SET status='queued', started=NULL, progress=NULL, "
                             "cancel=0 WHERE status IN ('queued','running') AND cancel!=?",
                             (CANCEL_USER,))
            db.execute("UPDATE plans SET status='cancelled', finished=? WHERE status IN "
                       "('queued','running') AND cancel=?", (time.time(), CANCEL_USER))
            return int(cur.rowcount)

    def requeue(self, plan_id: str, *, count: bool) -> int:
        """One live plan back to ``queued`` after its worker died; returns its attempts."""
        with self._tx() as db:
            db.execute("UPDATE plans SET status='queued', started=NULL, progress=NULL, "
                       f"attempts=attempts+{1 if count else 0} WHERE id=? AND status IN "
                       "('queued','running')", (plan_id,))
            row = db.execute("SELECT attempts FROM plans WHERE id=?", (plan_id,)).fetchone()
        return int(row[0]) if row else 0

    def live_plans(self) -> list[PlanRow]:
        """Queued and running plans, oldest first."""
        rows = self._query("SELECT * FROM plans WHERE status IN ('queued','running') "
                           "ORDER BY seq")
        return [_plan(r) for r in rows]

    # ------------------------------------------------------------------ meshes

    def _own(self, path: Path) -> Path:
        """``path``, never a link.

        A link planted in the data directory (it could point anywhere) is removed, so the
        file reads as missing and is written anew.
        """
        if path.is_symlink():
            log.warning("removing %s: a link in the data directory is never followed", path)
            with contextlib.suppress(FileNotFoundError):
                path.unlink()
        return path

    def mesh_path(self, mesh_id: str, fmt: str) -> Path:
        """The file of a mesh in the data directory (never a link)."""
        return self._own(self.meshes_dir / f"{mesh_id}.{fmt}")

    def find_mesh(self, mesh_id: str) -> MeshRow | None:
        """The mesh ``mesh_id``, or None."""
        rows = self._query("SELECT * FROM meshes WHERE id=?", (mesh_id,))
        return _mesh(rows[0]) if rows else None

    def get_mesh(self, mesh_id: str) -> MeshRow:
        """The mesh ``mesh_id``; NotFound when there is none."""
        row = self.find_mesh(mesh_id)
        if row is None:
            raise NotFound(f"no mesh {mesh_id!r}", field="mesh_id")
        return row

    def add_mesh(self, mesh_id: str, filename: str, fmt: str, data: bytes,
                 summary: dict[str, Any]) -> tuple[MeshRow, bool]:
        """Store a validated mesh once; returns the row and whether it was new."""
        old = self.find_mesh(mesh_id)
        if old is not None:
            return old, False
        path = self.mesh_path(mesh_id, fmt)
        if not path.exists():
            def write(f: IO[bytes]) -> None:
                f.write(data)

            write_atomic(path, write)
        now = time.time()
        with self._tx() as db:
            db.execute("INSERT OR IGNORE INTO meshes VALUES (?,?,?,?,?,?)",
                       (mesh_id, filename, fmt, len(data), _dumps(summary), now))
        return self.get_mesh(mesh_id), True

    def list_meshes(self, limit: int, offset: int) -> tuple[list[MeshRow], int]:
        """A page of meshes, oldest first, and the total count."""
        rows = self._query("SELECT * FROM meshes ORDER BY created, id LIMIT ? OFFSET ?",
                           (limit, offset))
        total = self._query("SELECT COUNT(*) FROM meshes")[0][0]
        return [_mesh(r) for r in rows], int(total)

    def mesh_bytes(self, mesh_id: str) -> tuple[MeshRow, bytes]:
        """The mesh's row and its file's bytes."""
        row = self.get_mesh(mesh_id)
        return row, self.mesh_path(row.id, row.format).read_bytes()

    def delete_mesh(self, mesh_id: str) -> None:
        """Delete a mesh and its file; NotFound, or Conflict while a scene uses it."""
        with self._tx() as db:
            row = db.execute("SELECT format FROM meshes WHERE id=?", (mesh_id,)).fetchone()
            if row is None:
                raise NotFound(f"no mesh {mesh_id!r}", field="mesh_id")
            users = db.execute("SELECT scene_id FROM scene_meshes WHERE mesh_id=? LIMIT 3",
                               (mesh_id,)).fetchall()
            if users:
                raise Conflict(f"mesh {mesh_id!r} is used by scene(s) "
                               f"{', '.join(u[0] for u in users)}", field="mesh_id")
            db.execute("DELETE FROM meshes WHERE id=?", (mesh_id,))
        with contextlib.suppress(OSError):
            self.mesh_path(mesh_id, row[0]).unlink()

    # ------------------------------------------------------------------ grids

    def grid_path(self, content_hash: str) -> Path:
        """The ``.npz`` grid file of a scene content hash (never a link)."""
        return self._own(self.grids_dir / f"{content_hash}.npz")

    def pre_txt_path(self, content_hash: str) -> Path:
        """The paper pre-processor file of a scene content hash (never a link)."""
        return self._own(self.grids_dir / f"{content_hash}.pre.txt")

    # ------------------------------------------------------------------ scenes

    def find_scene(self, scene_id: str) -> SceneRow | None:
        """The scene ``scene_id`` with its mesh ids, or None."""
        rows = self._query("SELECT * FROM scenes WHERE id=?", (scene_id,))
        if not rows:
            return None
        meshes = self._query("SELECT mesh_id FROM scene_meshes WHERE scene_id=? ORDER BY "
                             "mesh_id", (scene_id,))
        return _scene(rows[0], tuple(m[0] for m in meshes))

    def get_scene(self, scene_id: str) -> SceneRow:
        """The scene ``scene_id``; NotFound when there is none."""
        row = self.find_scene(scene_id)
        if row is None:
            raise NotFound(f"no scene {scene_id!r}", field="scene_id")
        return row

    def add_scene(self, scene_id: str, content_hash: str, doc: dict[str, Any],
                  grid: dict[str, Any], mesh_ids: tuple[str, ...]) -> SceneRow:
        """Store a scene once (an existing id is kept); Conflict if a mesh is gone."""
        with self._tx() as db:
            cur = db.execute("INSERT OR IGNORE INTO scenes VALUES (?,?,?,?,?)",
                             (scene_id, content_hash, _dumps(doc), _dumps(grid), time.time()))
            if cur.rowcount:
                for m in sorted(set(mesh_ids)):
                    if db.execute("SELECT 1 FROM meshes WHERE id=?", (m,)).fetchone() is None:
                        # deleted between parse and insert: nothing half-written
                        raise Conflict(f"mesh {m!r} was deleted meanwhile", field="mesh_id")
                    db.execute("INSERT OR IGNORE INTO scene_meshes VALUES (?,?)",
                               (scene_id, m))
        return self.get_scene(scene_id)

    def list_scenes(self, limit: int, offset: int) -> tuple[list[SceneRow], int]:
        """A page of scenes, oldest first, and the total count."""
        rows = self._query("SELECT id FROM scenes ORDER BY created, id LIMIT ? OFFSET ?",
                           (limit, offset))
        total = self._query("SELECT COUNT(*) FROM scenes")[0][0]
        return [self.get_scene(r[0]) for r in rows], int(total)

    # ------------------------------------------------------------------ plans

    def run_path(self, plan_id: str) -> Path:
        """The MCAP recording file of a plan (never a link)."""
        return self._own(self.runs_dir / f"{plan_id}.mcap")

    def add_plan(self, plan_id: str, scene_id: str, request: dict[str, Any]) -> PlanRow:
        """Store a new plan as queued."""
        with self._tx() as db:
            db.execute("INSERT INTO plans (id, scene_id, status, request, created) "
                       "VALUES (?,?,?,?,?)",
                       (plan_id, scene_id, "queued", _dumps(request), time.time()))
        return self.get_plan(plan_id)

    def find_plan(self, plan_id: str) -> PlanRow | None:
        """The plan ``plan_id``, or None."""
        rows = self._query("SELECT * FROM plans WHERE id=?", (plan_id,))
        return _plan(rows[0]) if rows else None

    def get_plan(self, plan_id: str) -> PlanRow:
        """The plan ``plan_id``; NotFound when there is none."""
        row = self.find_plan(plan_id)
        if row is None:
            raise NotFound(f"no plan {plan_id!r}", field="plan_id")
        return row

    def list_plans(self, limit: int, offset: int) -> tuple[list[PlanRow], int]:
        """A page of plans, newest first, and the total count."""
        rows = self._query("SELECT * FROM plans ORDER BY seq DESC LIMIT ? OFFSET ?",
                           (limit, offset))
        total = self._query("SELECT COUNT(*) FROM plans")[0][0]
        return [_plan(r) for r in rows], int(total)

    def list_runs(self, limit: int, offset: int) -> tuple[list[PlanRow], int]:
        """Finished plans that have a recording, newest first."""
        rows = self._query("SELECT * FROM plans WHERE status IN ('done','failed','cancelled') "
                           "ORDER BY seq DESC")
        recorded = [_plan(r) for r in rows if self.run_path(r["id"]).is_file()]
        return recorded[offset:offset + limit], len(recorded)

    def start_plan(self, plan_id: str) -> bool:
        """Move a plan from queued to running, unless cancelled meanwhile; True when it may run."""
        with self._tx() as db:
            cur = db.execute("UPDATE plans SET status='running', started=? WHERE id=? AND "
                             "status='queued' AND cancel=0", (time.time(), plan_id))
            if cur.rowcount:
                return True
            db.execute("UPDATE plans SET status='cancelled', finished=? WHERE id=? AND "
                       "status='queued' AND cancel=?", (time.time(), plan_id, CANCEL_USER))
            # cancel=CANCEL_SHUTDOWN: the server is stopping, the plan stays queued for the
            # next start
        return False

    def set_progress(self, plan_id: str, progress: dict[str, Any]) -> bool:
        """Record progress; returns True when a cancel was requested."""
        with self._tx() as db:
            db.execute("UPDATE plans SET progress=? WHERE id=? AND status='running'",
                       (_dumps(progress), plan_id))
            row = db.execute("SELECT cancel FROM plans WHERE id=?", (plan_id,)).fetchone()
        return bool(row and row[0])

    def cancel_requested(self, plan_id: str) -> bool:
        """True when a cancel of the plan was requested (by a user or the shutdown)."""
        rows = self._query("SELECT cancel FROM plans WHERE id=?", (plan_id,))
        return bool(rows and rows[0][0])

    def request_cancel(self, plan_id: str, *, reason: int = CANCEL_USER) -> PlanRow:
        """Flag a live plan for cancellation (its worker stops at the next colony)."""
        with self._tx() as db:
            row = db.execute("SELECT status FROM plans WHERE id=?", (plan_id,)).fetchone()
            if row is None:
                raise NotFound(f"no plan {plan_id!r}", field="plan_id")
            if row[0] == "queued" and reason == CANCEL_USER:
                # not started: final at once (a worker that picks it up skips it)
                db.execute("UPDATE plans SET cancel=?, status='cancelled', finished=? "
                           "WHERE id=?", (reason, time.time(), plan_id))
            elif row[0] in LIVE_STATUSES:
                db.execute("UPDATE plans SET cancel=? WHERE id=? AND cancel=0",
                           (reason, plan_id))
        return self.get_plan(plan_id)

    def cancel_reason(self, plan_id: str) -> int:
        """Why the plan is to stop: 0 (not), ``CANCEL_USER`` or ``CANCEL_SHUTDOWN``."""
        rows = self._query("SELECT cancel FROM plans WHERE id=?", (plan_id,))
        return int(rows[0][0]) if rows else 0

    def finish_plan(self, plan_id: str, status: str, *, result: dict[str, Any] | None = None,
                    error: dict[str, Any] | None = None,
                    progress: dict[str, Any] | None = None) -> None:
        """Record the final state of a live plan (a finished plan is never rewritten)."""
        assert status in FINAL_STATUSES
        with self._tx() as db:
            sets = "status=?, result=?, error=?, finished=?"
            args: list[Any] = [status, None if result is None else _dumps(result),
                               None if error is None else _dumps(error), time.time()]
            if progress is not None:
                sets += ", progress=?"
                args.append(_dumps(progress))
            db.execute(f"UPDATE plans SET {sets} WHERE id=? AND status IN "
                       "('queued','running')", (*args, plan_id))


def _mesh(r: sqlite3.Row) -> MeshRow:
    return MeshRow(r["id"], r["filename"], r["format"], int(r["size"]),
                   json.loads(r["summary"]), float(r["created"]))


def _scene(r: sqlite3.Row, mesh_ids: tuple[str, ...]) -> SceneRow:
    return SceneRow(r["id"], r["content_hash"], json.loads(r["doc"]), json.loads(r["grid"]),
                    mesh_ids, float(r["created"]))


def _plan(r: sqlite3.Row) -> PlanRow:
    return PlanRow(r["id"], r["scene_id"], r["status"], json.loads(r["request"]),
                   _loads(r["progress"]), _loads(r["error"]), _loads(r["result"]),
                   bool(r["cancel"]), float(r["created"]), r["started"], r["finished"])
