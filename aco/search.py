"""The shortest-path family: one indexed heap, one Dijkstra/A* engine, two neighbour sources.

Every shortest-path search of the planner runs :func:`_search` (numba): multi-source
bookkeeping is not needed (every caller searches from one point), but it stops early (once a
set of targets or one goal is settled), takes an optional admissible heuristic (A*), and
reads its moves from one of two sources:

* a CSR graph (``indptr, indices, data``, the move graph's :attr:`aco.graph.MoveGraph.csr`),
  up to :data:`geometry.lattice.DENSE_MAX_CELLS` points;
* the implicit lattice: the direction bits of a compact grid (:class:`aco.lattice.MoveBits`),
  each move's target and length computed on the fly from its :class:`LatticeSpec`
  (forward, or ``reverse`` for distances *to* a point), any size.

The heap (:func:`heap_push`, :func:`heap_decrease`, :func:`heap_pop`) is an indexed binary
heap ordered by ``(key, tie)``: the engine's tie is ``-g`` (deeper first among equal keys,
which keeps A*'s open set small); :mod:`aco.anyangle` uses the point index. With the same
moves in the same order both sources settle points in the same order, so distances are bit
for bit scipy's ``csgraph.dijkstra`` (a float Dijkstra's distances do not depend on its tie
order) and predecessors are the same on either source.

Which source a plan's searches use is decided in one place, :func:`search_backend`: given
the move graph it returns a :class:`CsrSearch` (dense) or a :class:`LatticeSearch` (past the
dense limit), both answering :meth:`~SearchBackend.rows` (the leg matrix),
:meth:`~SearchBackend.path` (one leg) and :meth:`~SearchBackend.field` (a cost-to-go field).
"""

from __future__ import annotations

import mmap
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numba
import numpy as np
from numpy.typing import NDArray

from antpath.geometry.lattice import cell_of, index_of, move_length, neighbour

if TYPE_CHECKING:
    import scipy.sparse as sp

    from antpath.aco.graph import MoveGraph
    from antpath.aco.lattice import MoveBits

__all__ = ["CsrSearch", "LatticeSearch", "SearchBackend", "heap_decrease", "heap_pop",
           "heap_push", "search_backend"]

NO_PRED = -9999  # scipy's "no predecessor"

# ------------------------------------------------------------------------------ the heap


@numba.njit(cache=True, inline="always")
def _less(hk: NDArray[np.float64], ht: NDArray[np.float64], a: int, b: int,
          tied: bool) -> bool:  # pragma: no cover
    """Heap order: smaller key, then (``tied``) smaller tie."""
    return hk[a] < hk[b] or (tied and hk[a] == hk[b] and ht[a] < ht[b])


@numba.njit(cache=True, inline="always")
def _sift_up(heap: NDArray[np.int32], hk: NDArray[np.float64], ht: NDArray[np.float64],
             pos: NDArray[np.int32], q: int, tied: bool) -> None:  # pragma: no cover
    """Move the entry at ``q`` up to its place (a hole moves up, parents move down)."""
    v, key = heap[q], hk[q]
    tie = ht[q] if tied else 0.0
    while q > 0:
        parent = (q - 1) >> 1
        if not (key < hk[parent] or (tied and key == hk[parent] and tie < ht[parent])):
            break
        heap[q], hk[q] = heap[parent], hk[parent]
        if tied:
            ht[q] = ht[parent]
        pos[heap[q]] = q
        q = parent
    heap[q], hk[q] = v, key
    if tied:
        ht[q] = tie
    pos[v] = q


@numba.njit(cache=True, inline="always")
def heap_push(heap: NDArray[np.int32], hk: NDArray[np.float64], ht: NDArray[np.float64],
              pos: NDArray[np.int32], size: int, v: int, key: float, tie: float,
              tied: bool) -> int:  # pragma: no cover
    """Insert ``v`` (not in the heap) with ``(key, tie)``; return the new size.

    ``tied`` False: the order is by key alone (``ht`` is neither read nor written), as for
    Dijkstra, whose equal keys never need a tie.
    """
    heap[size] = v
    pos[v] = size
    hk[size] = key
    if tied:
        ht[size] = tie
    _sift_up(heap, hk, ht, pos, size, tied)
    return size + 1


@numba.njit(cache=True, inline="always")
def heap_decrease(heap: NDArray[np.int32], hk: NDArray[np.float64], ht: NDArray[np.float64],
                  pos: NDArray[np.int32], v: int, key: float, tie: float,
                  tied: bool) -> None:  # pragma: no cover
    """Lower the ``(key, tie)`` of ``v`` (in the heap at ``pos[v]``)."""
    q = pos[v]
    hk[q] = key
    if tied:
        ht[q] = tie
    _sift_up(heap, hk, ht, pos, q, tied)


@numba.njit(cache=True, inline="always")
def heap_pop(heap: NDArray[np.int32], hk: NDArray[np.float64], ht: NDArray[np.float64],
             pos: NDArray[np.int32], size: int, tied: bool) -> int:  # pragma: no cover
    """Remove the top of a heap of ``size``; return it (``pos`` of it becomes -1).

    The last entry fills the hole at the root and sinks (smaller children move up): the
    same arrangement as swapping it down.
    """
    top = heap[0]
    last = size - 1
    v, key = heap[last], hk[last]
    tie = ht[last] if tied else 0.0
    q = 0
    while True:
        a = 2 * q + 1
        if a >= last:
            break
        b = a + 1
        c = b if b < last and _less(hk, ht, b, a, tied) else a
        if not (hk[c] < key or (tied and hk[c] == key and ht[c] < tie)):
            break
        heap[q], hk[q] = heap[c], hk[c]
        if tied:
            ht[q] = ht[c]
        pos[heap[q]] = q
        q = c
    if last > 0:
        heap[q], hk[q] = v, key
        if tied:
            ht[q] = tie
        pos[v] = q
    pos[top] = -1
    return top


# ---------------------------------------------------------------------------- the engine


@numba.njit(cache=True, inline="always")
def _h(kind: int, cx: int, cy: int, cz: int, gx: int, gy: int, gz: int,
       xs: NDArray[np.float64], ys: NDArray[np.float64], zs: NDArray[np.float64],
       p: float) -> float:  # pragma: no cover
    """Admissible heuristic from cell ``(cx, cy, cz)`` to the goal cell ``(gx, gy, gz)``.

    Kind 0 none, 1 octile (cubic cells of pitch ``p``), 2 Euclid, 3 Manhattan; shrunk by
    ``1e-12`` against rounding.
    """
    if kind == 0:
        return 0.0
    shrink = 1.0 - 1e-12
    if kind == 1:
        a, b, c = abs(cx - gx), abs(cy - gy), abs(cz - gz)
        d1 = max(a, max(b, c))
        d3 = min(a, min(b, c))
        d2 = a + b + c - d1 - d3
        return p * (1.7320508075688772 * d3 + 1.4142135623730951 * (d2 - d3)
                    + (d1 - d2)) * shrink
    dx, dy, dz = xs[cx] - xs[gx], ys[cy] - ys[gy], zs[cz] - zs[gz]
    if kind == 2:
        return np.sqrt(dx * dx + dy * dy + dz * dz) * shrink
    return (abs(dx) + abs(dy) + abs(dz)) * shrink


@numba.njit(cache=True, inline="always")
def _engine(csr: bool, tied: bool, indptr: NDArray[np.int64], indices: NDArray[np.int32],
            data: NDArray[np.float64], nx: int, ny: int, nz: int, offs: NDArray[np.int64],
            opp: NDArray[np.int64], moves: NDArray[np.uint32], obs: NDArray[np.uint8],
            xs: NDArray[np.float64], ys: NDArray[np.float64], zs: NDArray[np.float64],
            src: int, reverse: bool, targets: NDArray[np.int64], goal: int, kind: int,
            p: float, want_pred: bool, state: NDArray[np.uint8], dist: NDArray[np.float64],
            pred: NDArray[np.int32], pos: NDArray[np.int32], heap: NDArray[np.int32],
            hk: NDArray[np.float64], ht: NDArray[np.float64],
            touched: NDArray[np.int64]) -> int:  # pragma: no cover
    """Dijkstra / A* from ``src``; returns the number of touched points (the one engine).

    ``csr``: the moves are the rows of ``(indptr, indices, data)`` (the lattice arrays are
    read only by a heuristic). Else the implicit lattice of ``(nx, ny, nz)`` cells: the move
    ``u -> v`` along direction ``k`` is walked when bit ``k`` of ``moves[u]`` is set and both
    ends are free; ``reverse``: moves into ``u`` (``moves[v]`` has the opposite bit), so
    ``dist`` is the distance *to* ``src`` and ``pred`` the next point towards it. Stops when
    every point of ``targets`` (or ``goal``) is settled; an empty ``targets`` and
    ``goal < 0`` settle everything. ``state`` (0 unseen, 1 open, 2 settled, +4 a target)
    comes in zeroed; ``dist``, ``pred`` and ``pos`` are valid where ``state & 3 > 0`` only
    (so they may be uninitialised memory: pages are touched only where the search goes).
    ``touched[:count]`` lists what the caller must zero again. ``pred`` is written only when
    ``want_pred``; the heap orders by ``(key, -g)`` when ``tied`` (A*: deeper first among
    equal keys), by key alone otherwise (Dijkstra: equal keys are equal ``g``). ``csr`` and
    ``tied`` are constants of each compiled entry point (:func:`_search` picks one), so the
    branches on them fold away.
    """
    nd = offs.shape[0]
    loff = np.empty(nd, np.int64)
    for k in range(nd):
        loff[k] = index_of(offs[k, 0], offs[k, 1], offs[k, 2], nx, nz)
    left = 0
    ntouch = 0
    for t in range(targets.size):
        v = targets[t]
        if state[v] < 4:
            if state[v] == 0:
                touched[ntouch] = v
                ntouch += 1
            state[v] = 4
            left += 1
    want = targets.size
    if state[src] == 0:
        touched[ntouch] = src
        ntouch += 1
    state[src] = (state[src] & 4) | 1
    dist[src] = 0.0
    pred[src] = NO_PRED
    gx, gy, gz = 0, 0, 0
    if goal >= 0:
        gx, gy, gz = cell_of(goal, nx, nz)
    sx, sy, sz = cell_of(src, nx, nz)
    size = heap_push(heap, hk, ht, pos, 0, src,
                     _h(kind, sx, sy, sz, gx, gy, gz, xs, ys, zs, p), -0.0, tied)
    while size > 0:
        u = heap_pop(heap, hk, ht, pos, size, tied)
        size -= 1
        state[u] = (state[u] & 4) | 2
        if u == goal:
            break
        if want > 0 and state[u] & 4:
            left -= 1
            if left <= 0:
                break
        du = dist[u]
        if csr:
            for e in range(indptr[u], indptr[u + 1]):
                v = indices[e]
                sv = state[v] & 3
                if sv == 2:
                    continue
                nd_ = du + data[e]
                if sv == 0 or nd_ < dist[v]:
                    if state[v] == 0:
                        touched[ntouch] = v
                        ntouch += 1
                    dist[v] = nd_
                    if want_pred:
                        pred[v] = u
                    key = nd_
                    if kind != 0:
                        tx, ty, tz = cell_of(v, nx, nz)
                        key += _h(kind, tx, ty, tz, gx, gy, gz, xs, ys, zs, p)
                    if sv == 0:
                        size = heap_push(heap, hk, ht, pos, size, v, key, -nd_, tied)
                        state[v] = (state[v] & 4) | 1
                    else:
                        heap_decrease(heap, hk, ht, pos, v, key, -nd_, tied)
            continue
        if obs[u] != 1:
            continue
        cx, cy, cz = cell_of(u, nx, nz)
        mu = moves[u]
        for k in range(nd):
            if not reverse and not (mu >> np.uint32(k)) & np.uint32(1):
                continue
            tx, ty, tz, inside = neighbour(cx, cy, cz, offs, k, nx, ny, nz)
            if not inside:
                continue
            v = u + loff[k]
            sv = state[v] & 3
            if sv == 2 or obs[v] != 1:
                continue
            if reverse and not (moves[v] >> np.uint32(opp[k])) & np.uint32(1):
                continue
            nd_ = du + move_length(xs, ys, zs, cx, cy, cz, tx, ty, tz)
            if sv == 0 or nd_ < dist[v]:
                if state[v] == 0:
                    touched[ntouch] = v
                    ntouch += 1
                dist[v] = nd_
                if want_pred:
                    pred[v] = u
                key = nd_ + _h(kind, tx, ty, tz, gx, gy, gz, xs, ys, zs, p)
                if sv == 0:
                    size = heap_push(heap, hk, ht, pos, size, v, key, -nd_, tied)
                    state[v] = (state[v] & 4) | 1
                else:
                    heap_decrease(heap, hk, ht, pos, v, key, -nd_, tied)
    return ntouch


@numba.njit(cache=True)
def _csr_dijkstra(csr: bool, indptr: NDArray[np.int64], indices: NDArray[np.int32],
                  data: NDArray[np.float64], nx: int, ny: int, nz: int, offs: NDArray[np.int64],
                  opp: NDArray[np.int64], moves: NDArray[np.uint32], obs: NDArray[np.uint8],
                  xs: NDArray[np.float64], ys: NDArray[np.float64], zs: NDArray[np.float64],
                  src: int, reverse: bool, targets: NDArray[np.int64], goal: int, kind: int,
                  p: float, want_pred: bool, state: NDArray[np.uint8], dist: NDArray[np.float64],
                  pred: NDArray[np.int32], pos: NDArray[np.int32], heap: NDArray[np.int32],
                  hk: NDArray[np.float64], ht: NDArray[np.float64],
                  touched: NDArray[np.int64]) -> int:  # pragma: no cover
    """:func:`_engine`: Dijkstra on a CSR graph."""
    return _engine(True, False, indptr, indices, data, nx, ny, nz, offs, opp, moves, obs, xs, ys,
                   zs, src, reverse, targets, goal, 0, p, want_pred, state, dist, pred, pos,
                   heap, hk, ht, touched)


@numba.njit(cache=True)
def _csr_astar(csr: bool, indptr: NDArray[np.int64], indices: NDArray[np.int32],
               data: NDArray[np.float64], nx: int, ny: int, nz: int, offs: NDArray[np.int64],
               opp: NDArray[np.int64], moves: NDArray[np.uint32], obs: NDArray[np.uint8],
               xs: NDArray[np.float64], ys: NDArray[np.float64], zs: NDArray[np.float64],
               src: int, reverse: bool, targets: NDArray[np.int64], goal: int, kind: int,
               p: float, want_pred: bool, state: NDArray[np.uint8], dist: NDArray[np.float64],
               pred: NDArray[np.int32], pos: NDArray[np.int32], heap: NDArray[np.int32],
               hk: NDArray[np.float64], ht: NDArray[np.float64],
               touched: NDArray[np.int64]) -> int:  # pragma: no cover
    """:func:`_engine`: A* on a CSR graph."""
    return _engine(True, True, indptr, indices, data, nx, ny, nz, offs, opp, moves, obs, xs, ys, zs,
                   src, reverse, targets, goal, kind, p, want_pred, state, dist, pred, pos, heap,
                   hk, ht, touched)


@numba.njit(cache=True)
def _lattice_dijkstra(csr: bool, indptr: NDArray[np.int64], indices: NDArray[np.int32],
                      data: NDArray[np.float64], nx: int, ny: int, nz: int, offs: NDArray[np.int64],
                      opp: NDArray[np.int64], moves: NDArray[np.uint32], obs: NDArray[np.uint8],
                      xs: NDArray[np.float64], ys: NDArray[np.float64], zs: NDArray[np.float64],
                      src: int, reverse: bool, targets: NDArray[np.int64], goal: int, kind: int,
                      p: float, want_pred: bool, state: NDArray[np.uint8],
                      dist: NDArray[np.float64],
                      pred: NDArray[np.int32], pos: NDArray[np.int32], heap: NDArray[np.int32],
                      hk: NDArray[np.float64], ht: NDArray[np.float64],
                      touched: NDArray[np.int64]) -> int:  # pragma: no cover
    """:func:`_engine`: Dijkstra on the implicit lattice."""
    return _engine(False, False, indptr, indices, data, nx, ny, nz, offs, opp, moves, obs, xs, ys,
                   zs, src, reverse, targets, goal, 0, p, want_pred, state, dist, pred, pos,
                   heap, hk, ht, touched)


@numba.njit(cache=True)
def _lattice_astar(csr: bool, indptr: NDArray[np.int64], indices: NDArray[np.int32],
                   data: NDArray[np.float64], nx: int, ny: int, nz: int, offs: NDArray[np.int64],
                   opp: NDArray[np.int64], moves: NDArray[np.uint32], obs: NDArray[np.uint8],
                   xs: NDArray[np.float64], ys: NDArray[np.float64], zs: NDArray[np.float64],
                   src: int, reverse: bool, targets: NDArray[np.int64], goal: int, kind: int,
                   p: float, want_pred: bool, state: NDArray[np.uint8], dist: NDArray[np.float64],
                   pred: NDArray[np.int32], pos: NDArray[np.int32], heap: NDArray[np.int32],
                   hk: NDArray[np.float64], ht: NDArray[np.float64],
                   touched: NDArray[np.int64]) -> int:  # pragma: no cover
    """:func:`_engine`: A* on the implicit lattice."""
    return _engine(False, True, indptr, indices, data, nx, ny, nz, offs, opp, moves, obs, xs, ys,
                   zs, src, reverse, targets, goal, kind, p, want_pred, state, dist, pred, pos,
                   heap, hk, ht, touched)


@numba.njit(cache=True)
def _search(csr: bool, indptr: NDArray[np.int64], indices: NDArray[np.int32],
            data: NDArray[np.float64], nx: int, ny: int, nz: int, offs: NDArray[np.int64],
            opp: NDArray[np.int64], moves: NDArray[np.uint32], obs: NDArray[np.uint8],
            xs: NDArray[np.float64], ys: NDArray[np.float64], zs: NDArray[np.float64],
            src: int, reverse: bool, targets: NDArray[np.int64], goal: int, kind: int,
            p: float, want_pred: bool, state: NDArray[np.uint8], dist: NDArray[np.float64],
            pred: NDArray[np.int32], pos: NDArray[np.int32], heap: NDArray[np.int32],
            hk: NDArray[np.float64], ht: NDArray[np.float64],
            touched: NDArray[np.int64]) -> int:  # pragma: no cover
    """:func:`_engine` through the entry point compiled for ``csr`` and ``kind > 0``."""
    if csr:
        if kind == 0:
            return _csr_dijkstra(csr, indptr, indices, data, nx, ny, nz, offs, opp, moves, obs, xs,
                                 ys, zs, src, reverse, targets, goal, kind, p, want_pred, state,
                                 dist, pred, pos, heap, hk, ht, touched)
        return _csr_astar(csr, indptr, indices, data, nx, ny, nz, offs, opp, moves, obs, xs, ys, zs,
                          src, reverse, targets, goal, kind, p, want_pred, state, dist, pred, pos,
                          heap, hk, ht, touched)
    if kind == 0:
        return _lattice_dijkstra(csr, indptr, indices, data, nx, ny, nz, offs, opp, moves, obs, xs,
                                 ys, zs, src, reverse, targets, goal, kind, p, want_pred, state,
                                 dist, pred, pos, heap, hk, ht, touched)
    return _lattice_astar(csr, indptr, indices, data, nx, ny, nz, offs, opp, moves, obs, xs, ys, zs,
                          src, reverse, targets, goal, kind, p, want_pred, state, dist, pred, pos,
                          heap, hk, ht, touched)


@numba.njit(cache=True)
def _rows(csr: bool, indptr: NDArray[np.int64], indices: NDArray[np.int32],
          data: NDArray[np.float64], nx: int, ny: int, nz: int, offs: NDArray[np.int64],
          opp: NDArray[np.int64], moves: NDArray[np.uint32], obs: NDArray[np.uint8],
          xs: NDArray[np.float64], ys: NDArray[np.float64], zs: NDArray[np.float64],
          sources: NDArray[np.int64], targets: NDArray[np.int64], r0: int, r1: int,
          mirror: bool, out: NDArray[np.float64], state: NDArray[np.uint8],
          dist: NDArray[np.float64], pred: NDArray[np.int32], pos: NDArray[np.int32],
          heap: NDArray[np.int32], hk: NDArray[np.float64], ht: NDArray[np.float64],
          touched: NDArray[np.int64]) -> None:  # pragma: no cover
    """Rows ``r0 .. r1`` of ``out``: one search from each source until its targets settle.

    ``mirror`` (a symmetric graph, ``sources`` == ``targets``): row ``a`` searches for the
    targets after ``a`` only and writes each distance at ``[a, b]`` and ``[b, a]``.
    """
    k = targets.size
    for a in range(r0, r1):
        lo = a + 1 if mirror else 0
        if lo >= k:
            continue
        count = _search(csr, indptr, indices, data, nx, ny, nz, offs, opp, moves, obs, xs,
                        ys, zs, sources[a], False, targets[lo:], -1, 0, 1.0, False, state,
                        dist, pred, pos, heap, hk, ht, touched)
        for b in range(lo, k):
            t = targets[b]
            v = dist[t] if state[t] & 3 else np.inf
            out[a, b] = v
            if mirror:
                out[b, a] = v
        for i in range(count):
            state[touched[i]] = 0


# The two entry points as Python sees them: called with the backend's graph arguments spread
# (``*self._args()``), whose count a type checker cannot see.
_SEARCH: Callable[..., int] = _search
_ROWS: Callable[..., None] = _rows

#: Arrays from this size on are mapped with transparent huge pages where the OS offers them.
_HUGE_BYTES = 4 * 2**20


def _lazy_zeros(n: int, dtype: type) -> NDArray[Any]:
    """``np.zeros(n, dtype)`` whose memory is touched (and zeroed) by the OS only on use.

    Large arrays are anonymous mappings advised ``MADV_HUGEPAGE``: a search that wanders
    over a big grid then takes one page fault per 2 MB instead of one per 4 KB (on 512^3 the
    4 KB faults alone cost more than the search).
    """
    size = int(n) * np.dtype(dtype).itemsize
    if size < _HUGE_BYTES or not hasattr(mmap, "MADV_HUGEPAGE"):
        return np.zeros(n, dtype)
    m = mmap.mmap(-1, size)
    try:
        m.madvise(mmap.MADV_HUGEPAGE)
    except OSError:  # pragma: no cover - the kernel refused the advice; still correct
        pass
    return np.frombuffer(m, dtype=dtype, count=n)


class _Work:
    """Per-search arrays of N entries, zero pages until a search touches them."""

    def __init__(self, n: int) -> None:
        self.state = _lazy_zeros(n, np.uint8)
        self.dist = _lazy_zeros(n, np.float64)
        self.pred = _lazy_zeros(n, np.int32)
        self.pos = _lazy_zeros(n, np.int32)
        self.heap = _lazy_zeros(n, np.int32)
        self.hk = _lazy_zeros(n, np.float64)
        self.ht = _lazy_zeros(n, np.float64)
        self.touched = _lazy_zeros(n, np.int64)

    def arrays(self) -> tuple[NDArray[Any], ...]:
        """The arrays in :func:`_search`'s order."""
        return (self.state, self.dist, self.pred, self.pos, self.heap, self.hk, self.ht,
                self.touched)

    def distances(self, idx: NDArray[np.int64]) -> NDArray[np.float64]:
        """``dist`` at ``idx`` (inf where never reached)."""
        return np.where(self.state[idx] & 3, self.dist[idx], np.inf)

    def reset(self, count: int) -> None:
        """Zero ``state`` where the last search (``count`` touched points) went."""
        self.state[self.touched[:count]] = 0


# -------------------------------------------------------------------------- the backends


def _check_points(name: str, a: NDArray[np.int64], n: int) -> None:
    if a.size and (a.min() < 0 or a.max() >= n):
        raise ValueError(f"{name} must be point indices in 0..{n - 1}")


class SearchBackend:
    """Shortest paths on one move graph; made by :func:`search_backend`.

    Attributes
    ----------
    n_points : int
        Number of points ``N``.
    dense : bool
        True for the CSR source, False for the implicit lattice.
    """

    n_points: int
    dense: bool

    def __init__(self) -> None:
        self._work: _Work | None = None

    def _args(self) -> tuple[Any, ...]:
        """:func:`_search`'s graph arguments (``csr`` .. ``zs``)."""
        raise NotImplementedError

    def _kind(self) -> int:
        """The heuristic of :meth:`path` (0: none)."""
        raise NotImplementedError

    @property
    def work(self) -> _Work:
        """The work arrays (made on first use, reused by every later search)."""
        if self._work is None:
            self._work = _Work(self.n_points)
        return self._work

    def _run(self, src: int, *, reverse: bool = False,
             targets: NDArray[np.int64] | None = None, goal: int = -1,
             kind: int = 0, pitch: float = 1.0) -> int:
        t = np.zeros(0, np.int64) if targets is None else np.ascontiguousarray(targets,
                                                                               np.int64)
        return int(_SEARCH(*self._args(), int(src), bool(reverse), t, int(goal), int(kind),
                           float(pitch), True, *self.work.arrays()))

    def rows(self, sources: NDArray[np.integer], targets: NDArray[np.integer], *,
             mirror: bool = False, out: NDArray[np.float64] | None = None,
             r0: int = 0, r1: int | None = None) -> NDArray[np.float64]:
        """Shortest distances from each source to each target (early-stopped searches).

        Parameters
        ----------
        sources : (S,) int
            0-based source points.
        targets : (K,) int
            0-based target points.
        mirror : bool, optional
            The graph is symmetric and ``sources`` equals ``targets``: search row ``a``
            for the targets after ``a`` only and fill ``[b, a]`` from ``[a, b]``.
        out : (S, K) float64, optional
            Where to write (default a new array); rows outside ``r0 .. r1`` kept.
        r0, r1 : int, optional
            Only rows ``r0 .. r1`` (default all).

        Returns
        -------
        (S, K) float64
            ``D[s, k]``: the shortest move-graph distance (``inf`` when unreachable; 0 from
            a point to itself), bit for bit ``scipy.sparse.csgraph.dijkstra``'s.
        """
        src = np.ascontiguousarray(sources, np.int64).ravel()
        tgt = np.ascontiguousarray(targets, np.int64).ravel()
        _check_points("sources", src, self.n_points)
        _check_points("targets", tgt, self.n_points)
        if out is None:
            out = np.full((src.size, tgt.size), np.inf)
        r1 = src.size if r1 is None else int(r1)
        _ROWS(*self._args(), src, tgt, int(r0), r1, bool(mirror), out, *self.work.arrays())
        return out

    def path(self, s: int, t: int) -> tuple[float, NDArray[np.int64] | None]:
        """A shortest path ``s -> t`` (A* with the backend's heuristic).

        Returns
        -------
        length : float
            Its length (``inf`` when unreachable).
        path : (q,) int64 or None
            0-based points, both ends included; None when unreachable.
        """
        n = self.n_points
        if not (0 <= s < n and 0 <= t < n):
            raise ValueError(f"points must be in 0..{n - 1}")
        work = self.work
        count = self._run(int(s), goal=int(t), kind=self._kind(), pitch=self._pitch())
        length = float(work.distances(np.array([t], np.int64))[0])
        path = None
        if np.isfinite(length):
            out = [int(t)]
            while out[-1] != s:
                out.append(int(work.pred[out[-1]]))
            path = np.asarray(out[::-1], np.int64)
        work.reset(count)
        return (length, path) if path is not None else (np.inf, None)

    def _pitch(self) -> float:
        return 1.0

    def field(self, target: int) -> tuple[NDArray[np.float64], NDArray[np.int32]]:
        """Distance of every point to ``target`` and the next point towards it.

        Returns
        -------
        h : (N,) float64
            Shortest distance to ``target`` (``inf`` where unreachable).
        next : (N,) int32
            The next point on a shortest path towards ``target`` (-9999 where none).
        """
        raise NotImplementedError


class CsrSearch(SearchBackend):
    """The searches on a move graph's CSR matrix (up to the dense limit).

    Parameters
    ----------
    graph : MoveGraph
        The move graph (its ``csr`` is built if not yet).
    """

    dense = True

    def __init__(self, graph: MoveGraph) -> None:
        super().__init__()
        self.graph = graph
        self.n_points = graph.n_points
        csr = graph.csr
        self.indptr = np.asarray(csr.indptr, np.int64)
        self.indices = np.asarray(csr.indices, np.int32)
        self.data = np.asarray(csr.data, np.float64)

    def _args(self) -> tuple[Any, ...]:
        z = np.zeros(1)
        return (True, self.indptr, self.indices, self.data, 1, 1, 1, np.zeros((0, 3), np.int64),
                np.zeros(0, np.int64), np.zeros(1, np.uint32), np.zeros(1, np.uint8), z, z, z)

    def _kind(self) -> int:
        return 0

    def field(self, target: int) -> tuple[NDArray[np.float64], NDArray[np.int32]]:
        """See :meth:`SearchBackend.field`; here scipy's Dijkstra on the transposed CSR.

        scipy's Fibonacci heap breaks ties between equally long paths its own way, and the
        field's ``next`` steers the ants (``seed_optimum``, the exact preset's legs): kept so
        plans stay what they were.
        """
        from scipy.sparse.csgraph import dijkstra

        csr_t: sp.csr_array = self.graph.csr.T.tocsr()
        h, pred = dijkstra(csr_t, directed=True, indices=int(target),
                           return_predecessors=True)
        return np.asarray(h, np.float64), np.asarray(pred, np.int32)


class LatticeSearch(SearchBackend):
    """The searches on the implicit lattice of a compact grid (any size, no graph stored).

    Parameters
    ----------
    bits : MoveBits
        The kept moves of the grid.
    """

    dense = False

    def __init__(self, bits: MoveBits) -> None:
        super().__init__()
        self.bits = bits
        self.n_points = bits.n_points

    def _args(self) -> tuple[Any, ...]:
        b = self.bits
        nx, ny, nz = b.cells
        z64 = np.zeros(1, np.int64)
        return (False, z64, np.zeros(1, np.int32), np.zeros(1), nx, ny, nz, b.offs, b.opp,
                b.moves, b.obs, b.xs, b.ys, b.zs)

    def _kind(self) -> int:
        """Octile on cubic 26-connected cells, weighted Manhattan on 6-connected, else Euclid."""
        p = self.bits.pitch
        cubic = bool(np.all(np.abs(p - p[0]) <= 1e-12 * p[0]))
        d = self.bits.offs.shape[0]
        if d == 6:
            return 3
        if d == 26 and cubic:
            return 1
        return 2

    def _pitch(self) -> float:
        return float(self.bits.pitch[0])

    def field(self, target: int) -> tuple[NDArray[np.float64], NDArray[np.int32]]:
        """See :meth:`SearchBackend.field` (one reverse search that settles everything)."""
        work = _Work(self.n_points)  # every point is touched: no reuse worth keeping
        _SEARCH(*self._args(), int(target), True, np.zeros(0, np.int64), -1, 0, 1.0, True,
                *work.arrays())
        seen = (work.state & 3) > 0
        h = np.where(seen, work.dist, np.inf)
        nxt = np.where(seen, work.pred, np.int32(NO_PRED)).astype(np.int32)
        return h, nxt


def search_backend(graph: MoveGraph) -> SearchBackend:
    """The search backend of a move graph: the one place the dense-or-implicit choice is made.

    Parameters
    ----------
    graph : MoveGraph
        The move graph.

    Returns
    -------
    SearchBackend
        :class:`LatticeSearch` when the graph is a compact grid past the dense limit
        (``graph.bits.spec.dense`` False: no CSR matrix is built), else :class:`CsrSearch`.
    """
    bits = graph.bits
    if bits is not None and not bits.spec.dense:
        return LatticeSearch(bits)
    return CsrSearch(graph)
