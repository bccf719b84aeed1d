"""Ant Colony System (Dorigo and Gambardella 1997) with local search, on a closed tour.

Each ant builds a tour from the fixed start node over the candidate lists with the
pseudo-random proportional rule (``q0``), lowering the pheromone of every edge it takes
(the local update); its tour then goes through 2-opt + Or-opt (:mod:`.local`); the best tour
so far deposits after every colony (the global update). The start tour is nearest neighbour
improved by the same local search, so the ants start from what the plain local search gives.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from antpath.aco.order.local import local_search_kernel, prefix_sums

__all__ = ["candidates", "nearest_neighbour"]


def candidates(D: NDArray[np.float64], size: int) -> NDArray[np.int64]:
    """The ``size`` nearest other nodes of each node, nearest first.

    Parameters
    ----------
    D : (n, n) float64
        Distances; a node's neighbours are ranked by ``min(D[i, j], D[j, i])``.
    size : int
        Candidates per node (at most ``n - 1``).

    Returns
    -------
    (n, size) int64
    """
    n = D.shape[0]
    size = max(1, min(size, n - 1))
    M = np.minimum(D, D.T).astype(np.float64, copy=True)
    np.fill_diagonal(M, np.inf)
    part = np.argpartition(M, size - 1, axis=1)[:, :size]
    rows = np.arange(n)[:, None]
    order = np.lexsort((part, M[rows, part]), axis=1)
    return np.ascontiguousarray(part[rows, order], np.int64)


@numba.njit(cache=True, nogil=True)
def nearest_fill(D: NDArray[np.float64], start: int,
                 t: NDArray[np.int64]) -> None:  # pragma: no cover
    n = D.shape[0]
    seen = np.zeros(n, np.bool_)
    t[0] = start
    seen[start] = True
    cur = start
    for s in range(1, n):
        best = -1
        bd = np.inf
        for j in range(n):
            if not seen[j] and (best < 0 or D[cur, j] < bd):
                best = j
                bd = D[cur, j]
        t[s] = best
        seen[best] = True
        cur = best
    t[n] = t[0]


def nearest_neighbour(D: NDArray[np.float64], start: int = 0) -> NDArray[np.int64]:
    """Nearest-neighbour tour from ``start``.

    Parameters
    ----------
    D : (n, n) float64
        Distances.
    start : int
        First node.

    Returns
    -------
    (n,) int64
        Every node once, ``start`` first (ties: the lowest index).
    """
    n = D.shape[0]
    t = np.empty(n + 1, np.int64)
    nearest_fill(np.ascontiguousarray(D, np.float64), int(start), t)
    return t[:n].copy()


@numba.njit(cache=True, nogil=True)
def _construct(tau: NDArray[np.float64], etab: NDArray[np.float64], cand: NDArray[np.int64],
               start: int, q0: float, xi: float, tau0: float, sym: bool,
               rng: np.random.Generator, t: NDArray[np.int64], seen: NDArray[np.bool_],
               w: NDArray[np.float64]) -> None:  # pragma: no cover
    n = tau.shape[0]
    c = cand.shape[1]
    seen[:] = False
    t[0] = start
    seen[start] = True
    cur = start
    for s in range(1, n):
        m = 0
        total = 0.0
        arg = -1
        argv = -1.0
        for k in range(c):
            j = cand[cur, k]
            if seen[j]:
                w[k] = 0.0
                continue
            v = tau[cur, j] * etab[cur, j]
            w[k] = v
            total += v
            m += 1
            if v > argv:
                argv = v
                arg = j
        if m == 0:  # every candidate taken: the best of all the others
            for j in range(n):
                if not seen[j]:
                    v = tau[cur, j] * etab[cur, j]
                    if v > argv:
                        argv = v
                        arg = j
            nxt = arg
        elif rng.random() < q0 or total <= 0.0:
            nxt = arg
        else:
            r = rng.random() * total
            nxt = -1
            acc = 0.0
            for k in range(c):
                if w[k] > 0.0:
                    acc += w[k]
                    nxt = cand[cur, k]
                    if acc >= r:
                        break
        tau[cur, nxt] = (1.0 - xi) * tau[cur, nxt] + xi * tau0
        if sym:
            tau[nxt, cur] = tau[cur, nxt]
        t[s] = nxt
        seen[nxt] = True
        cur = nxt
    t[n] = start
    tau[cur, start] = (1.0 - xi) * tau[cur, start] + xi * tau0
    if sym:
        tau[start, cur] = tau[cur, start]


@numba.njit(cache=True, nogil=True)
def colony_round(D: NDArray[np.float64], tau: NDArray[np.float64], etab: NDArray[np.float64],
                 cand: NDArray[np.int64], lcand: NDArray[np.int64], start: int, ants: int,
                 q0: float, xi: float, rho: float, tau0: float, sym: bool, eps: float,
                 offset: float, rng: np.random.Generator, best: NDArray[np.int64], best_len: float,
                 colony_best: NDArray[np.int64]) -> tuple[float, float]:  # pragma: no cover
    """One colony: ``ants`` tours, each locally optimised; then the global update.

    Returns (colony-best length, best-so-far length); ``best`` is updated in place.
    """
    n = D.shape[0]
    t = np.empty(n + 1, np.int64)
    seen = np.zeros(n, np.bool_)
    w = np.empty(cand.shape[1], np.float64)
    pos = np.empty(n, np.int64)
    F = np.empty(n + 1)
    B = np.empty(n + 1)
    queue = np.empty(n, np.int64)
    inq = np.zeros(n, np.bool_)
    buf = np.empty(4, np.int64)
    cb = np.inf
    for _a in range(ants):
        _construct(tau, etab, cand, start, q0, xi, tau0, sym, rng, t, seen, w)
        length = local_search_kernel(D, lcand, t, pos, F, B, queue, inq, buf, eps, True)
        if length < cb:
            cb = length
            colony_best[:] = t
    if cb < best_len - eps:
        best[:] = colony_best
        best_len = cb
    # global update on the best-so-far tour
    real = best_len - offset
    dep = rho / real if real > 0 else rho
    for i in range(n):
        a = best[i]
        b = best[i + 1]
        tau[a, b] = (1.0 - rho) * tau[a, b] + dep
        if sym:
            tau[b, a] = tau[a, b]
    return cb, best_len


@numba.njit(cache=True, nogil=True)
def improve_tour(D: NDArray[np.float64], lcand: NDArray[np.int64], t: NDArray[np.int64],
                 eps: float, or_opt: bool) -> float:  # pragma: no cover
    n = D.shape[0]
    pos = np.empty(n, np.int64)
    F = np.empty(n + 1)
    B = np.empty(n + 1)
    queue = np.empty(n, np.int64)
    inq = np.zeros(n, np.bool_)
    buf = np.empty(4, np.int64)
    length = local_search_kernel(D, lcand, t, pos, F, B, queue, inq, buf, eps, or_opt)
    prefix_sums(D, t, pos, F, B)
    return length
