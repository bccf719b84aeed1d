"""Shortcut smoothing of grid paths, checked by a segment test handed in by the caller."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

__all__ = ["SegmentFree", "shortcut"]

#: ``segment_free(a (M, 3), b (M, 3)) -> (M,) bool``: True where the tool swept from
#: ``a[i]`` to ``b[i]`` touches nothing.
SegmentFree = Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.bool_]]


def shortcut(paths: Sequence[NDArray[np.float64]], segment_free: SegmentFree, *,
             max_pairs: int = 200_000) -> list[NDArray[np.int64]]:
    """Shortest shortcutting: the shortest chain of mutually visible points of each path.

    Each path's points form a visibility DAG (``i -> j`` for ``i < j`` when the swept tool
    from point ``i`` to point ``j`` touches nothing); the kept vertices are the shortest path
    through it from the first point to the last (dynamic programming, fewer vertices on a
    tie). It is never longer than greedy farthest-visible shortcutting, which is one chain of
    the same DAG. Each path keeps its first and last point, so every leg end (input waypoint)
    stays a vertex. A step ``i -> i + 1`` is a move of the grid path itself (already
    collision-free by the grid's ``allowed``) and is not asked.

    Parameters
    ----------
    paths : sequence of (m_l, 3) float64
        Grid paths (point coordinates), one per leg.
    segment_free : callable
        See :data:`SegmentFree`. Called once, with every candidate segment of every path.
    max_pairs : int, optional
        Budget of candidate segments over all paths: pairs further apart along a path than
        ``max(2, max_pairs // total points)`` points are not considered.

    Returns
    -------
    list of (v_l,) int64
        For each path the positions (into that path) of the vertices kept, increasing,
        starting with 0 and ending with ``m_l - 1``.
    """
    sizes = [int(np.asarray(xyz).shape[0]) for xyz in paths]
    window = max(2, max_pairs // max(sum(sizes), 1))
    # Strategy: list every candidate pair (i, j), 2 <= j - i <= window, of every path,
    # ask the segment test once for all of them, then solve each path's DAG by DP.
    pairs = []
    for m in sizes:
        i, j = np.triu_indices(m, k=2)
        near = (j - i) <= window
        pairs.append((i[near].astype(np.int64), j[near].astype(np.int64)))
    total = sum(i.size for i, _ in pairs)
    ok = np.zeros(0, bool)
    if total:
        a = np.concatenate([np.asarray(xyz, np.float64)[i] for xyz, (i, _) in zip(paths, pairs,
                                                                                 strict=True)])
        b = np.concatenate([np.asarray(xyz, np.float64)[j] for xyz, (_, j) in zip(paths, pairs,
                                                                                 strict=True)])
        ok = np.asarray(segment_free(a, b), bool).ravel()
        if ok.shape != (total,):
            raise ValueError(f"segment_free returned shape {ok.shape}, expected ({total},)")
    out, pos = [], 0
    for xyz, (i, j) in zip(paths, pairs, strict=True):
        seen = ok[pos:pos + i.size]
        pos += i.size
        out.append(_shortest_chain(np.asarray(xyz, np.float64), i[seen], j[seen]))
    return out


def _shortest_chain(xyz: NDArray[np.float64], i: NDArray[np.int64],
                    j: NDArray[np.int64]) -> NDArray[np.int64]:
    """DP over the visibility DAG: consecutive steps plus the visible pairs ``(i, j)``."""
    m = xyz.shape[0]
    if m <= 1:
        return np.arange(m, dtype=np.int64)
    cost = np.full(m, np.inf)
    hops = np.zeros(m, np.int64)
    prev = np.arange(-1, m - 1, dtype=np.int64)
    cost[0] = 0.0
    order = np.argsort(j, kind="stable")
    i, j = i[order], j[order]
    start = np.searchsorted(j, np.arange(m + 1))
    for t in range(1, m):
        # candidates: the previous point (a grid move) and every visible earlier point
        src = np.concatenate([[t - 1], i[start[t]:start[t + 1]]])
        c = cost[src] + np.linalg.norm(xyz[src] - xyz[t], axis=1)
        h = hops[src] + 1
        # equal lengths up to rounding (collinear points) count as a tie: fewer vertices win
        tie = c <= c.min() * (1.0 + 1e-12) + 1e-300
        best = int(np.flatnonzero(tie)[np.argmin(h[tie])])
        cost[t], hops[t], prev[t] = c[best], h[best], src[best]
    chain = [m - 1]
    while chain[-1] != 0:
        chain.append(int(prev[chain[-1]]))
    return np.asarray(chain[::-1], np.int64)
