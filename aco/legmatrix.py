"""All leg lengths of an auto plan exactly and once: one Dijkstra per target, stopped early.

Row ``a`` of the K x K matrix is one single-source Dijkstra from target ``a`` over the move
graph, stopped as soon as every target it still needs is settled (on a symmetric graph only
the targets after ``a``: the rest of the row is the column already found). Only distances
are kept, never a predecessor array per target; :func:`leg_path` recomputes the path of a
leg that the tour uses (one more Dijkstra from its start, stopped at its end).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from antpath.aco.graph import MoveGraph
from antpath.aco.search import SearchBackend, search_backend

__all__ = ["LegPaths", "leg_matrix", "leg_path"]

#: Called after a batch of rows: (rows done, rows in all).
RowCallback = Callable[[int, int], None]


def leg_matrix(graph: MoveGraph, idx: NDArray[np.int64], *,
               on_rows: RowCallback | None = None) -> NDArray[np.float64]:
    """The exact grid distance between every ordered pair of targets.

    Parameters
    ----------
    graph : MoveGraph
        The move graph.
    idx : (K,) int64
        0-based points of the targets (repeats allowed: distance 0).
    on_rows : callable, optional
        Called as ``on_rows(done, K)`` after each batch of rows; may raise to abort.

    Returns
    -------
    (K, K) float64
        ``D[a, b]``: the shortest move-graph distance from target ``a`` to ``b`` (``inf``
        where there is no path), zero diagonal; symmetric when the graph is.
    """
    idx = np.ascontiguousarray(idx, np.int64)
    k = idx.size
    search = search_backend(graph)
    # Strategy: rows in batches of K/50 (progress in between), each row one search stopped
    # once its targets are settled. On the CSR source of a symmetric graph row a searches
    # only for the targets after a and mirrors them (half the searches); the implicit
    # lattice computes every row in full, as it always has (the two halves of a symmetric
    # matrix may differ in the last bit: a path's lengths summed from either end).
    mirror = graph.symmetric and search.dense
    out = np.zeros((k, k))
    batch = max(1, k // 50)
    for r0 in range(0, k, batch):
        r1 = min(k, r0 + batch)
        search.rows(idx, idx, mirror=mirror, out=out, r0=r0, r1=r1)
        if on_rows is not None:
            on_rows(r1, k)
    np.fill_diagonal(out, 0.0)
    return out


class LegPaths:
    """Shortest paths of single legs, sharing one set of work arrays.

    Parameters
    ----------
    graph : MoveGraph
        The move graph.

    Attributes
    ----------
    search : SearchBackend
        The graph's search backend (:func:`aco.search.search_backend`): Dijkstra on the CSR
        graph up to the dense limit, A* on the implicit lattice past it.
    """

    def __init__(self, graph: MoveGraph) -> None:
        self.graph = graph
        self.search: SearchBackend = search_backend(graph)

    def path(self, s: int, t: int) -> NDArray[np.int64] | None:
        """A shortest path ``s -> t`` (0-based points, both ends included), ``None`` if none.

        Parameters
        ----------
        s, t : int
            0-based start and end points.

        Returns
        -------
        (q,) int64 or None
        """
        if s == t:
            return np.array([s], np.int64)
        return self.search.path(int(s), int(t))[1]


def leg_path(graph: MoveGraph, s: int, t: int) -> NDArray[np.int64] | None:
    """A shortest path ``s -> t`` on the move graph (see :meth:`LegPaths.path`)."""
    return LegPaths(graph).path(s, t)
