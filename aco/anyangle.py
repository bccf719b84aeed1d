"""Any-angle search on the move graph: Lazy Theta* with a grid line of sight, proven after.

Lazy Theta* (Nash, Koenig and Tovey, 2010) keeps A*'s open list over the grid's points but
lets a point's parent be any earlier point: a point reached from ``c`` is given ``c``'s parent
(and the straight distance to it) on trust, and the line of sight from that parent is checked
only when the point is expanded; a failed check falls back to the best expanded grid
neighbour (a move the grid already proved).

The line of sight during the search is the grid's own (:func:`_grid_sight`): every sample of
the segment, at most a quarter pitch apart, has the eight points around it free. That is a
conservative approximation of the exact test, cheap enough to ask at every expansion (the
exact test costs milliseconds a call on a mesh scene, and Lazy Theta* needs its answers one
wave of the search at a time). The chain found is then handed to the exact segment test in
one call; a link it rejects is forbidden and the search runs again (at most ``rounds``
times), so every link of a returned chain is a grid move or a segment the exact test proved.

The heuristic is the exact grid distance to the target (the leg's cost-to-go field, already
computed) divided by :data:`RHO`, floored by the Euclidean distance: close to admissible, yet
focused on the near-optimal grid corridors, and free to pick the one that is shortest at any
angle. The result is a second corridor for :mod:`aco.taut`, not a
proof of optimality.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import NDArray

from antpath.aco.graph import MoveGraph
from antpath.aco.search import heap_decrease, heap_pop, heap_push
from antpath.aco.smooth import SegmentFree
from antpath.geometry.lattice import LatticeSpec, index_of

__all__ = ["RHO", "AnyAngle", "any_angle"]

#: The heuristic's divisor of the grid distance. A shortest 26-connected lattice path is at
#: most ~12.8 % longer than the straight line (8.2 % in a plane), typically a few percent:
#: ``h_grid / 1.1`` overestimates the remaining any-angle length only in the worst
#: directions, and by little, while still focusing the search on the grid's corridors
#: (on the 50^3 workcell bench query ``RHO = 1`` misses the shortest corridor, 1.1 finds it).
RHO = 1.1


@dataclass(frozen=True)
class AnyAngle:
    """Result of :func:`any_angle`.

    Attributes
    ----------
    path : (v,) int64 or None
        0-based points from start to target, each link a grid move or a segment the exact
        test proved; ``None`` when none was found within the rounds.
    length : float
        Length of that polyline (``inf`` without a path).
    tests : int
        Segments handed to the exact segment test.
    rounds : int
        Searches run.
    """

    path: NDArray[np.int64] | None
    length: float
    tests: int
    rounds: int


def any_angle(graph: MoveGraph, start: int, target: int, h_grid: NDArray[np.float64],
              segment_free: SegmentFree, *, lattice: LatticeSpec, budget: int,
              rounds: int = 4, rho: float = RHO) -> AnyAngle:
    """Lazy Theta* from ``start`` to ``target`` (see the module docstring).

    Parameters
    ----------
    graph : MoveGraph
        The move graph of the grid whose frame is ``lattice``.
    start, target : int
        0-based points.
    h_grid : (N,) float64
        Exact grid distance of every point to ``target`` (``inf`` where unreachable).
    segment_free : callable
        ``(a (M, 3), b (M, 3)) -> (M,) bool``, the exact test.
    lattice : LatticeSpec
        The grid's frame (cells, workspace minimum, pitch) for the line of sight.
    budget : int
        Most exact segment tests; a chain that would exceed it is not asked.
    rounds : int, optional
        Most searches (each ends with one call to the exact test).
    rho : float, optional
        The heuristic is ``max(|p - target|, h_grid / rho)``.

    Returns
    -------
    AnyAngle
    """
    s, t = int(start), int(target)
    if s == t:
        return AnyAngle(np.array([s], np.int64), 0.0, 0, 0)
    if not np.isfinite(h_grid[s]):
        return AnyAngle(None, np.inf, 0, 0)
    nx, ny, nz = lattice.cells
    free = np.ascontiguousarray(graph.free, np.bool_)
    lo = np.array(lattice.lo, np.float64)
    pitch = np.array(lattice.pitch, np.float64)
    pts = graph.points
    forbidden = np.zeros(0, np.int64)  # keys parent * N + child the exact test rejected
    tests = 0
    for r in range(1, max(int(rounds), 1) + 1):
        chain = _lazy_theta(pts, graph.nbr, graph.step, free, np.asarray(h_grid, np.float64),
                            s, t, nx, ny, nz, lo, pitch, forbidden, float(rho))
        if chain.size == 0:
            return AnyAngle(None, np.inf, tests, r)
        a, b = chain[:-1], chain[1:]
        # links that are moves of the grid need no test
        lazy = ~_is_move(graph.nbr, a, b)
        if tests + int(lazy.sum()) > budget:
            return AnyAngle(None, np.inf, tests, r)
        ok = np.ones(a.size, bool)
        if lazy.any():
            tests += int(lazy.sum())
            ok[lazy] = np.asarray(segment_free(pts[a[lazy]], pts[b[lazy]]), bool).ravel()
        if ok.all():
            length = float(np.linalg.norm(np.diff(pts[chain], axis=0), axis=1).sum())
            return AnyAngle(chain, length, tests, r)
        bad = a[~ok].astype(np.int64) * pts.shape[0] + b[~ok]
        forbidden = np.unique(np.concatenate([forbidden, bad]))
    return AnyAngle(None, np.inf, tests, int(rounds))


def _is_move(nbr: NDArray[np.int32], a: NDArray[np.int64],
             b: NDArray[np.int64]) -> NDArray[np.bool_]:
    return np.any(nbr[a] == b[:, None], axis=1)


@numba.njit(cache=True)
def _grid_sight(p: NDArray[np.float64], q: NDArray[np.float64], free: NDArray[np.bool_],
                nx: int, ny: int, nz: int, lo: NDArray[np.float64],
                pitch: NDArray[np.float64]) -> bool:  # pragma: no cover
    """Every sample of ``p -> q`` (<= pitch/4 apart) has its eight surrounding points free."""
    d = q - p
    length = np.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
    n = int(np.ceil(length / (0.25 * min(pitch[0], pitch[1], pitch[2])))) + 1
    for k in range(n + 1):
        f = k / n
        c = np.empty(3, np.int64)
        for ax in range(3):
            c[ax] = int(np.floor((p[ax] + f * d[ax] - lo[ax]) / pitch[ax]))
        x = min(max(c[0], 0), nx - 1)
        y = min(max(c[1], 0), ny - 1)
        z = min(max(c[2], 0), nz - 1)
        if not free[index_of(x, y, z, nx, nz)]:
            return False
    return True


@numba.njit(cache=True)
def _dist(pts: NDArray[np.float64], a: int, b: int) -> float:  # pragma: no cover
    return np.sqrt((pts[a, 0] - pts[b, 0]) ** 2 + (pts[a, 1] - pts[b, 1]) ** 2 +
                   (pts[a, 2] - pts[b, 2]) ** 2)


@numba.njit(cache=True)
def _lazy_theta(pts: NDArray[np.float64], nbr: NDArray[np.int32], step: NDArray[np.float64],
                free: NDArray[np.bool_], h_grid: NDArray[np.float64], s: int, t: int,
                nx: int, ny: int, nz: int, lo: NDArray[np.float64],
                pitch: NDArray[np.float64], forbidden: NDArray[np.int64],
                rho: float) -> NDArray[np.int64]:  # pragma: no cover
    n, w = nbr.shape
    big = np.int64(n)
    g = np.full(n, np.inf)
    parent = np.full(n, -1, np.int64)
    closed = np.zeros(n, np.bool_)
    h = np.empty(n)
    for i in range(n):
        h[i] = max(_dist(pts, i, t), h_grid[i] / rho)
    # the one indexed heap of aco.search, ordered by (f, point): a point is in it once, with
    # its best f (what a heap of duplicates pops first, the stale copies skipped)
    heap = np.empty(n, np.int32)
    hk = np.empty(n)
    ht = np.empty(n)
    pos = np.full(n, -1, np.int32)
    g[s], parent[s] = 0.0, s
    size = heap_push(heap, hk, ht, pos, 0, s, h[s], float(s), True)
    while size > 0:
        v = heap_pop(heap, hk, ht, pos, size, True)
        size -= 1
        p = parent[v]
        # Lazy Theta*: prove (on the grid) the parent given on trust, else the best
        # closed neighbour
        if p != v and not _grid_sight(pts[p], pts[v], free, nx, ny, nz, lo, pitch) or \
                _forbid(forbidden, p * big + v):
            best, bp = np.inf, -1
            for k in range(w):
                u = nbr[v, k]
                if u < 0:
                    break
                if closed[u] and g[u] + step[v, k] < best:
                    best, bp = g[u] + step[v, k], u
            if bp < 0:
                continue
            g[v], parent[v] = best, bp
        closed[v] = True
        if v == t:
            break
        p = parent[v]
        for k in range(w):
            u = nbr[v, k]
            if u < 0:
                break
            if closed[u]:
                continue
            c = g[p] + _dist(pts, p, u)
            if c < g[u]:
                g[u], parent[u] = c, p
                if pos[u] >= 0:
                    heap_decrease(heap, hk, ht, pos, u, c + h[u], float(u), True)
                else:
                    size = heap_push(heap, hk, ht, pos, size, u, c + h[u], float(u),
                                     True)
    if not closed[t]:
        return np.zeros(0, np.int64)
    count = 1
    v = t
    while v != s:
        v = parent[v]
        count += 1
    out = np.empty(count, np.int64)
    v = t
    for k in range(count - 1, -1, -1):
        out[k] = v
        v = parent[v]
    return out


@numba.njit(cache=True)
def _forbid(keys: NDArray[np.int64], key: int) -> bool:  # pragma: no cover
    if keys.size == 0:
        return False
    k = np.searchsorted(keys, key)
    return bool(k < keys.size and keys[k] == key)
