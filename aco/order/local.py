"""Local search on a tour held as an array: 2-opt and Or-opt with neighbour lists.

A tour of ``n`` nodes is ``t`` of shape ``(n + 1,)`` with ``t[n] == t[0]``; edge ``e`` is
``t[e] -> t[e + 1]``. Position 0 never moves (the fixed start). Moves are evaluated exactly on
possibly asymmetric matrices: the prefix sums ``F`` (forward) and ``B`` (backward) of the
edge lengths give the cost of walking a segment the other way in O(1). Improving moves are
looked for around the nodes of a queue (don't-look bits): a node leaves the queue when no
move around it improves, and the ends of every changed edge go back in. A tour's length is
:func:`aco.exact.order_length` with ``closed=True``.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = ["local_search"]


@numba.njit(cache=True, nogil=True)
def prefix_sums(D: NDArray[np.float64], t: NDArray[np.int64], pos: NDArray[np.int64],
                F: NDArray[np.float64], B: NDArray[np.float64]) -> None:  # pragma: no cover
    n = t.size - 1
    F[0] = 0.0
    B[0] = 0.0
    for i in range(n):
        a = t[i]
        b = t[i + 1]
        pos[a] = i
        F[i + 1] = F[i] + D[a, b]
        B[i + 1] = B[i] + D[b, a]


@numba.njit(cache=True, nogil=True)
def _push(queue: NDArray[np.int64], inq: NDArray[np.bool_], state: NDArray[np.int64],
          v: int) -> None:  # pragma: no cover
    if inq[v]:
        return
    n = queue.size
    queue[(state[0] + state[1]) % n] = v
    state[1] += 1
    inq[v] = True


@numba.njit(cache=True, nogil=True)
def _two_opt(D: NDArray[np.float64], t: NDArray[np.int64], F: NDArray[np.float64],
             B: NDArray[np.float64], i: int, j: int) -> float:  # pragma: no cover
    """Gain-negative change of replacing edges i, j (i < j) by (t_i, t_j), (t_i+1, t_j+1)."""
    a, b, c, d = t[i], t[i + 1], t[j], t[j + 1]
    return (D[a, c] + D[b, d] - D[a, b] - D[c, d]
            + (B[j] - B[i + 1]) - (F[j] - F[i + 1]))


@numba.njit(cache=True, nogil=True)
def _reverse(t: NDArray[np.int64], lo: int, hi: int) -> None:  # pragma: no cover
    while lo < hi:
        t[lo], t[hi] = t[hi], t[lo]
        lo += 1
        hi -= 1


@numba.njit(cache=True, nogil=True)
def _try_two_opt(D: NDArray[np.float64], cand: NDArray[np.int64], t: NDArray[np.int64],
                 pos: NDArray[np.int64], F: NDArray[np.float64], B: NDArray[np.float64],
                 queue: NDArray[np.int64], inq: NDArray[np.bool_], state: NDArray[np.int64],
                 a: int, eps: float) -> bool:  # pragma: no cover
    n = t.size - 1
    p = pos[a]
    for side in range(2):
        if side == 0:
            ea = p
            dab = D[a, t[p + 1]]
        else:
            ea = p - 1 if p > 0 else n - 1
            dab = D[t[ea], a]
        for k in range(cand.shape[1]):
            c = cand[a, k]
            dac = D[a, c] if side == 0 else D[c, a]
            if dac >= dab:
                break
            q = pos[c]
            if side == 0:
                ec = q
            else:
                ec = q - 1 if q > 0 else n - 1
            i = min(ea, ec)
            j = max(ea, ec)
            if j - i < 2:
                continue
            delta = _two_opt(D, t, F, B, i, j)
            if delta < -eps:
                for v in (t[i], t[i + 1], t[j], t[j + 1]):
                    _push(queue, inq, state, v)
                _reverse(t, i + 1, j)
                prefix_sums(D, t, pos, F, B)
                return True
    return False


@numba.njit(cache=True, nogil=True)
def _move_segment(t: NDArray[np.int64], buf: NDArray[np.int64], s: int, L: int, q: int,
                  rev: bool) -> None:  # pragma: no cover
    """Move ``t[s:s+L]`` (reversed when ``rev``) between ``t[q]`` and ``t[q+1]``."""
    for m in range(L):
        buf[m] = t[s + L - 1 - m] if rev else t[s + m]
    if q > s + L - 1:
        for m in range(s, q - L + 1):
            t[m] = t[m + L]
        for m in range(L):
            t[q - L + 1 + m] = buf[m]
    else:
        for m in range(s - 1, q, -1):
            t[m + L] = t[m]
        for m in range(L):
            t[q + 1 + m] = buf[m]


@numba.njit(cache=True, nogil=True)
def _try_or_opt(D: NDArray[np.float64], cand: NDArray[np.int64], t: NDArray[np.int64],
                pos: NDArray[np.int64], F: NDArray[np.float64], B: NDArray[np.float64],
                queue: NDArray[np.int64], inq: NDArray[np.bool_], state: NDArray[np.int64],
                buf: NDArray[np.int64], a: int, eps: float) -> bool:  # pragma: no cover
    n = t.size - 1
    pa = pos[a]
    for L in range(1, 4):
        for first in range(2):
            s = pa if first == 0 else pa - L + 1
            if first == 1 and L == 1:
                continue
            if s < 1 or s + L - 1 > n - 1 or L > n - 3:
                continue
            e = s + L - 1
            f, lst, pr, nx = t[s], t[e], t[s - 1], t[e + 1]
            g_rem = D[pr, f] + D[lst, nx] - D[pr, nx]
            if g_rem <= eps:
                continue
            turn = (B[e] - B[s]) - (F[e] - F[s])
            for end in range(2):
                x = f if end == 0 else lst
                for k in range(cand.shape[1]):
                    c = cand[x, k]
                    if min(D[x, c], D[c, x]) >= g_rem:
                        break
                    qc = pos[c]
                    for w in range(2):
                        q = qc if w == 0 else (qc - 1 if qc > 0 else n - 1)
                        if s - 1 <= q <= e:
                            continue
                        u, v = t[q], t[q + 1]
                        fwd = D[u, f] + D[lst, v] - D[u, v]
                        bwd = D[u, lst] + D[f, v] - D[u, v] + turn
                        rev = bwd < fwd
                        if min(fwd, bwd) - g_rem < -eps:
                            for y in (pr, nx, f, lst, u, v):
                                _push(queue, inq, state, y)
                            _move_segment(t, buf, s, L, q, rev)
                            prefix_sums(D, t, pos, F, B)
                            return True
    return False


@numba.njit(cache=True, nogil=True)
def local_search_kernel(D: NDArray[np.float64], cand: NDArray[np.int64], t: NDArray[np.int64],
                        pos: NDArray[np.int64], F: NDArray[np.float64], B: NDArray[np.float64],
                        queue: NDArray[np.int64], inq: NDArray[np.bool_], buf: NDArray[np.int64],
                        eps: float, or_opt: bool) -> float:  # pragma: no cover
    """2-opt (+ Or-opt) to a local optimum in place; return the tour's length."""
    n = t.size - 1
    state = np.zeros(2, np.int64)
    inq[:] = False
    for i in range(n):
        _push(queue, inq, state, t[i])
    prefix_sums(D, t, pos, F, B)
    if n < 4:
        return F[n]
    while state[1] > 0:
        a = queue[state[0]]
        state[0] = (state[0] + 1) % n
        state[1] -= 1
        inq[a] = False
        if _try_two_opt(D, cand, t, pos, F, B, queue, inq, state, a, eps):
            _push(queue, inq, state, a)
        elif or_opt and _try_or_opt(D, cand, t, pos, F, B, queue, inq, state, buf, a, eps):
            _push(queue, inq, state, a)
    return F[n]


def local_search(D: NDArray[np.float64], tour: NDArray[np.integer], cand: NDArray[np.int64],
                 *, or_opt: bool = True) -> tuple[NDArray[np.int64], float]:
    """Improve a closed tour by 2-opt and Or-opt moves until none improves.

    Parameters
    ----------
    D : (n, n) float64
        Distances, asymmetric allowed.
    tour : (n,) int
        Every node once; ``tour[0]`` stays first.
    cand : (n, c) int64
        Candidate neighbours of each node, nearest first.
    or_opt : bool
        Also move segments of 1 to 3 nodes (both orientations).

    Returns
    -------
    tour : (n,) int64
        The improved tour, starting at the same node.
    length : float
        Its length.
    """
    D = np.ascontiguousarray(D, np.float64)
    n = D.shape[0]
    t = np.empty(n + 1, np.int64)
    t[:n] = np.asarray(tour, np.int64)
    t[n] = t[0]
    ws = _workspace(n)
    length = local_search_kernel(D, cand, t, ws[0], ws[1], ws[2], ws[3], ws[4], ws[5],
                                 _eps(D), or_opt)
    return t[:n].copy(), float(length)


def _workspace(n: int) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64],
                                NDArray[np.int64], NDArray[np.bool_], NDArray[np.int64]]:
    return (np.empty(n, np.int64), np.empty(n + 1), np.empty(n + 1), np.empty(n, np.int64),
            np.zeros(n, np.bool_), np.empty(4, np.int64))


def _eps(D: NDArray[np.float64]) -> float:
    """Smallest gain a move must bring (guards against cycling on rounding noise)."""
    finite = D[np.isfinite(D)]
    scale = float(np.abs(finite).max()) if finite.size else 1.0
    return 1e-12 * max(scale, 1e-300) * max(D.shape[0], 1)
