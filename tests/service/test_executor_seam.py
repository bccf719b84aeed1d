"""The executor seam: typed jobs in, typed outcomes out; one cache; Dask behind one module."""

from __future__ import annotations

import ast
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from antpath.service.execution.cache import LRU
from antpath.service.execution.executor import (
    SHARED_FILES,
    LocalExecutor,
    Lost,
    Site,
    ThreadExecutor,
    map_tasks,
)

ROOT = Path(__file__).resolve().parents[2]


@dataclass(frozen=True)
class Scaled:
    """A job: the shared value times ``k``, with the worker's pid."""

    k: int

    def run(self, site: Site, shared: Any) -> tuple[int, int]:
        return int(shared) * self.k, os.getpid()


def test_lru_drops_the_least_recently_used() -> None:
    cache: LRU[int] = LRU(2)
    cache.put("a", 1)
    cache.put("b", 2)
    assert cache.get("a") == 1  # "a" is now the most recent
    cache.put("c", 3)
    assert cache.get("b") is None and cache.get("a") == 1 and cache.get("c") == 3
    made = []
    assert cache.get_or_make("d", lambda: made.append(1) or 4) == 4
    assert cache.get_or_make("d", lambda: made.append(1) or 5) == 4
    assert made == [1] and len(cache) == 2


def test_map_tasks_gives_each_outcome_its_index() -> None:
    ex = ThreadExecutor(2)
    try:
        shared = ex.share("seven", 7)
        out = dict(map_tasks(ex, [(shared, Scaled(k)) for k in range(10)], chunk=3))
    finally:
        ex.close()
    assert sorted(out) == list(range(10))
    assert all(not isinstance(v, Lost) and v[0] == 7 * i for i, v in out.items())


def test_local_pool_runs_jobs_in_its_processes_and_bounds_its_shared_files() -> None:
    ex = LocalExecutor(1)
    try:
        first = ex.share("v0", 3)
        value, pid = ex.submit(Scaled(2), first).result(timeout=120)
        assert value == 6 and pid != os.getpid()
        for i in range(1, SHARED_FILES + 1):
            ex.share(f"v{i}", i)
        assert ex.shared("v0") is None and not Path(first.ref).exists()
        assert ex.shared(f"v{SHARED_FILES}") is not None
        again = ex.share("v0", 5)  # shared again under the same key: a new file
        assert Path(again.ref).exists()
        last = ex.shared(f"v{SHARED_FILES}")
        assert ex.submit(Scaled(1), last).result(timeout=60)[0] == SHARED_FILES
    finally:
        ex.close()


def test_dask_is_imported_by_the_executor_module_only() -> None:
    importers = []
    for top in ("geometry", "aco", "service", "antpath"):
        for path in (ROOT / top).rglob("*.py"):
            tree = ast.parse(path.read_text(encoding="utf-8"))
            for node in ast.walk(tree):
                names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                         [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
                if any(n.split(".")[0] in ("dask", "distributed") for n in names):
                    importers.append(path.relative_to(ROOT).as_posix())
    assert sorted(set(importers)) == ["service/execution/executor.py"]
