"""Exact references on the same move graph: Dijkstra legs, Held-Karp order, 2-opt."""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from antpath.aco.graph import MoveGraph
from antpath.aco.search import search_backend

__all__ = ["HELD_KARP_MAX", "CostToGo", "best_order", "cost_to_go", "held_karp",
           "order_length", "two_opt"]

#: Most waypoints Held-Karp is used for (2^14 x 14 states: milliseconds); beyond it the
#: order comes from the ant colony system of :mod:`aco.order` (or 2-opt in :func:`best_order`).
HELD_KARP_MAX = 15


class CostToGo:
    """Exact grid distance of every point to one target, and the next move towards it.

    Parameters
    ----------
    graph : MoveGraph
        The move graph.
    target : int
        0-based target point.

    Attributes
    ----------
    target : int
        The target point.
    h : (N,) float64
        Shortest move-graph distance from each point to ``target`` (``inf`` if unreachable).
    next : (N,) int32
        The next point on a shortest path towards ``target`` (-9999 where none).
    """

    def __init__(self, graph: MoveGraph, target: int) -> None:
        # Distances *to* the target are distances *from* it on the reversed graph, whose
        # predecessor of i is the successor of i on a forward shortest path. Past the dense
        # limit the implicit lattice gives the same distances (ties may pick other paths).
        h, pred = search_backend(graph).field(int(target))
        self.target = int(target)
        self.h = np.asarray(h, np.float64)
        self.next = np.asarray(pred, np.int32)

    def path_from(self, start: int) -> NDArray[np.int64] | None:
        """A shortest path ``start -> target`` (0-based indices), or ``None`` if none."""
        if not np.isfinite(self.h[start]):
            return None
        out = [int(start)]
        while out[-1] != self.target:
            out.append(int(self.next[out[-1]]))
        return np.asarray(out, np.int64)


def cost_to_go(graph: MoveGraph, target: int) -> CostToGo:
    """Run Dijkstra towards ``target``; see :class:`CostToGo`."""
    return CostToGo(graph, target)


def order_length(D: NDArray[np.floating | np.integer],
                 order: NDArray[np.integer] | list[int], *, closed: bool = False) -> float:
    """Length of a visiting order on a distance matrix: the one tour-length function.

    Parameters
    ----------
    D : (K, K) float64 or int64
        Distances between waypoints (``D[i, j]`` from ``i`` to ``j``).
    order : sequence of int
        0-based waypoints in visiting order (a closed tour may repeat its first at the end).
    closed : bool, optional
        Count the edge from the last back to the first as well (a tour given without its
        repeated start, as :func:`aco.order.local.local_search` holds it).

    Returns
    -------
    float
        ``sum(D[order[a], order[a+1]])`` (plus ``D[order[-1], order[0]]`` when ``closed``),
        summed by numpy in edge order.
    """
    o = np.asarray(order, np.int64)
    if closed and o.size:
        o = np.append(o, o[0])
    return float(D[o[:-1], o[1:]].sum())


def canonical(order: list[int], closed: bool) -> list[int]:
    """Orient a closed tour so that its second waypoint is lower than its last-but-one."""
    if closed and len(order) > 3 and order[1] > order[-2]:
        return [order[0], *order[-2:0:-1], order[0]]
    return order


@numba.njit(cache=True)
def _held_karp(D: NDArray[np.float64], mid: NDArray[np.int64], tail: int,
               closed: bool) -> tuple[float, NDArray[np.int64]]:  # pragma: no cover
    m = mid.size
    full = (1 << m) - 1
    dp = np.full((1 << m, max(m, 1)), np.inf)
    par = np.full((1 << m, max(m, 1)), -1, np.int64)
    for j in range(m):
        dp[1 << j, j] = D[0, mid[j]]
    for mask in range(1, full + 1):
        for j in range(m):
            if not (mask >> j) & 1 or dp[mask, j] == np.inf:
                continue
            for k in range(m):
                if (mask >> k) & 1:
                    continue
                nm = mask | (1 << k)
                c = dp[mask, j] + D[mid[j], mid[k]]
                if c < dp[nm, k]:
                    dp[nm, k] = c
                    par[nm, k] = j
    best, last = np.inf, -1
    for j in range(m):
        extra = 0.0
        if tail >= 0:
            extra = D[mid[j], tail]
        elif closed:
            extra = D[mid[j], 0]
        if dp[full, j] + extra < best:
            best, last = dp[full, j] + extra, j
    seq = np.empty(m, np.int64)
    mask, j = full, last
    for pos in range(m - 1, -1, -1):
        seq[pos] = mid[j]
        pj = par[mask, j]
        mask ^= 1 << j
        j = pj
    return best, seq


def held_karp(D: NDArray[np.float64], *, end: str = "free",
              closed: bool = False) -> tuple[list[int], float]:
    """Optimal visiting order from waypoint 0 by Held-Karp dynamic programming.

    Parameters
    ----------
    D : (K, K) float64
        Distances between waypoints (``inf`` = no path).
    end : {"free", "fixed"}
        ``"fixed"``: the order ends at waypoint ``K-1``.
    closed : bool
        Return to waypoint 0 at the end.

    Returns
    -------
    order : list of int
        0-based waypoints, starting at 0 (and ending at 0 again when ``closed``; closed
        tours are oriented so that ``order[1] < order[-2]``).
    length : float
        Its length.
    """
    k = D.shape[0]
    if k == 1:
        return ([0, 0] if closed else [0]), 0.0
    tail = k - 1 if end == "fixed" and not closed else -1
    mid = np.array([i for i in range(1, k) if i != tail], np.int64)
    if mid.size == 0:
        return [0, tail], float(D[0, tail])
    length, seq = _held_karp(np.ascontiguousarray(D, np.float64), mid, tail, closed)
    order = [0, *map(int, seq)]
    if tail >= 0:
        order.append(tail)
    if closed:
        order.append(0)
    return canonical(order, closed), float(length)


def two_opt(D: NDArray[np.float64], order: list[int], *, end: str = "free",
            closed: bool = False) -> list[int]:
    """Improve an order by 2-opt segment reversals until none helps.

    Parameters
    ----------
    D : (K, K) float64
        Distances between waypoints.
    order : list of int
        A valid order as :func:`held_karp` returns it.
    end, closed
        As for :func:`held_karp`; the first waypoint (and the fixed last one) stay put.

    Returns
    -------
    list of int
        An order at least as short, with no improving reversal.
    """
    o = list(order)
    fixed_tail = closed or end == "fixed"
    hi = len(o) - (1 if fixed_tail else 0)
    best = order_length(D, o)
    improved = True
    while improved:
        improved = False
        for i in range(1, hi - 1):
            for j in range(i + 1, hi):
                cand = o[:i] + o[i:j + 1][::-1] + o[j + 1:]
                c = order_length(D, cand)
                if c < best - 1e-12 * max(best, 1.0):
                    o, best, improved = cand, c, True
    return canonical(o, closed)


def best_order(D: NDArray[np.float64], *, end: str = "free",
               closed: bool = False) -> tuple[list[int], float, bool]:
    """The optimal order (Held-Karp up to :data:`HELD_KARP_MAX` waypoints, else 2-opt).

    Parameters
    ----------
    D : (K, K) float64
        Distances between waypoints.
    end, closed
        As for :func:`held_karp`.

    Returns
    -------
    order : list of int
        The order.
    length : float
        Its length.
    exact : bool
        True when Held-Karp produced it (provably optimal).
    """
    k = D.shape[0]
    if k <= HELD_KARP_MAX:
        order, length = held_karp(D, end=end, closed=closed)
        return order, length, True
    # Nearest neighbour from waypoint 0, then 2-opt.
    tail = k - 1 if end == "fixed" and not closed else -1
    left = [i for i in range(1, k) if i != tail]
    o = [0]
    while left:
        nxt = min(left, key=lambda j: D[o[-1], j])
        o.append(nxt)
        left.remove(nxt)
    if tail >= 0:
        o.append(tail)
    if closed:
        o.append(0)
    o = two_opt(D, o, end=end, closed=closed)
    return o, order_length(D, o), False
