"""The one small cache of the execution layer: a thread-safe least-recently-used map.

Used for what a process keeps between jobs: the values shared with a worker (a scene and
its grid, by content hash), a worker's scenes with their World, and the API's loaded grids.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable
from typing import Generic, TypeVar

__all__ = ["LRU"]

V = TypeVar("V")


class LRU(Generic[V]):
    """At most ``size`` values by key; the least recently used goes first.

    Parameters
    ----------
    size : int
        Most values kept (>= 1).
    """

    def __init__(self, size: int) -> None:
        self.size = max(1, int(size))
        self._data: OrderedDict[str, V] = OrderedDict()
        self._lock = threading.Lock()

    def __len__(self) -> int:
        with self._lock:
            return len(self._data)

    def get(self, key: str) -> V | None:
        """The value of ``key`` (now the most recent), or None."""
        with self._lock:
            if key in self._data:
                self._data.move_to_end(key)
                return self._data[key]
        return None

    def put(self, key: str, value: V) -> V:
        """Keep ``value`` under ``key`` (dropping the oldest past ``size``); returns it."""
        with self._lock:
            self._data[key] = value
            self._data.move_to_end(key)
            while len(self._data) > self.size:
                self._data.popitem(last=False)
        return value

    def get_or_make(self, key: str, make: Callable[[], V]) -> V:
        """The value of ``key``, made by ``make()`` (outside the lock) when absent."""
        value = self.get(key)
        if value is None:
            value = self.put(key, make())
        return value

    def clear(self) -> None:
        """Drop every entry."""
        with self._lock:
            self._data.clear()
