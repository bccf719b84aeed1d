"""Shortcut smoothing of grid paths, checked by a segment test handed in by the caller."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

__all__ = ["SegmentFree", "shortcut"]

#: ``segment_free(a (M, 3), b (M, 3)) -> (M,) bool``: True where the tool swept from
#: ``a[i]`` to ``b[i]`` touches nothing.
SegmentFree = Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.bool_]]


def shortcut(paths: Sequence[NDArray[np.float64]],
             segment_free: SegmentFree) -> list[NDArray[np.int64]]:
    """Greedy shortcutting: from each vertex jump to the farthest later point in sight.

    Each path keeps its first and last point, so every leg end (input waypoint) stays a
    vertex. A shortcut ``i -> j`` (``j > i + 1``) is taken only when ``segment_free`` accepts
    it; a step ``i -> i + 1`` is a move of the grid path itself (already collision-free by
    the grid's ``allowed``) and is not asked.

    Parameters
    ----------
    paths : sequence of (m_l, 3) float64
        Grid paths (point coordinates), one per leg.
    segment_free : callable
        See :data:`SegmentFree`. Called once per round with the candidate segments of every
        path still being shortened (rounds = most vertices of a smoothed path).

    Returns
    -------
    list of (v_l,) int64
        For each path the positions (into that path) of the vertices kept, increasing,
        starting with 0 and ending with ``m_l - 1``.
    """
    keep: list[list[int]] = [[0] for _ in paths]
    cur = [0] * len(paths)
    while True:
        # Strategy: gather the candidate segments (cur -> every later point but the next)
        # of all unfinished paths into one batch, ask once, then take per path the farthest
        # accepted target (or the next point).
        owners: list[int] = []
        targets: list[NDArray[np.int64]] = []
        a_parts: list[NDArray[np.float64]] = []
        b_parts: list[NDArray[np.float64]] = []
        for leg, xyz in enumerate(paths):
            m = xyz.shape[0]
            c = cur[leg]
            if c >= m - 1:
                continue
            js = np.arange(c + 2, m, dtype=np.int64)
            owners.append(leg)
            targets.append(js)
            a_parts.append(np.repeat(xyz[c:c + 1], js.size, axis=0))
            b_parts.append(xyz[js])
        if not owners:
            break
        sizes = [t.size for t in targets]
        if sum(sizes):
            ok = np.asarray(segment_free(np.concatenate(a_parts), np.concatenate(b_parts)),
                            bool).ravel()
            if ok.shape != (sum(sizes),):
                raise ValueError(f"segment_free returned shape {ok.shape}, "
                                 f"expected ({sum(sizes)},)")
        else:
            ok = np.zeros(0, bool)
        pos = 0
        for leg, js, size in zip(owners, targets, sizes, strict=True):
            hits = np.flatnonzero(ok[pos:pos + size])
            pos += size
            nxt = int(js[hits[-1]]) if hits.size else cur[leg] + 1
            keep[leg].append(nxt)
            cur[leg] = nxt
    return [np.asarray(k, np.int64) for k in keep]
