"""Move and edge kernels (numba) behind :meth:`World.move_validity` and the margin bands."""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np
from numpy.typing import NDArray

F64 = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class MarginBands:
    """Per point, the parts whose own margin there is at most ``band`` (CSR by point).

    Attributes
    ----------
    band : float
        The threshold.
    floor : (P,) float64
        Per part, a lower bound of its margin at the points it has no entry for
        (``min(cap, band)``: such margins are above ``band`` or at least the part's cap).
    ptr : (M+1,) int64
        Point ``i``'s entries are ``ptr[i]:ptr[i+1]``, parts ascending.
    part : (E,) int64
        Part index of each entry.
    val : (E,) float64
        That part's margin at the point.
    """

    band: float
    floor: F64
    ptr: NDArray[np.int64]
    part: NDArray[np.int64]
    val: F64

    @staticmethod
    def build(n: int, band: float, floor: F64, near: list[NDArray[np.int64]],
              vals: list[F64]) -> MarginBands:
        """Bands from per-part entries: ``near[j]`` (point indices) and ``vals[j]``."""
        idx = np.concatenate(near) if near else np.zeros(0, np.int64)
        part = np.concatenate([np.full(len(k), j, np.int64) for j, k in enumerate(near)]) \
            if near else np.zeros(0, np.int64)
        val = np.concatenate(vals) if vals else np.zeros(0)
        ptr, part, val = _csr_by_point(n, idx, part, val)
        return MarginBands(band, floor, ptr, part, val)


@nb.njit(cache=True)
def mesh_post(p: NDArray[np.float64], hit: NDArray[np.bool_], dist: NDArray[np.float64],
              lo: NDArray[np.float64], hi: NDArray[np.float64], rho: float,
              skip: NDArray[np.bool_]) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Margin (-1 where hit, else dist - rho) and the ray-test candidates.

    Candidates are the points not hit, not skipped and inside the mesh's bounding box.
    """
    n = p.shape[0]
    margin = np.empty(n)
    inbox = np.empty(n, np.bool_)
    for i in range(n):
        margin[i] = -1.0 if hit[i] else dist[i] - rho
        ok = not hit[i] and not skip[i]
        for c in range(3):
            ok = ok and lo[c] <= p[i, c] <= hi[c]
        inbox[i] = ok
    return margin, inbox


@nb.njit(cache=True)
def fold(out: NDArray[np.bool_], m: NDArray[np.float64], hit: NDArray[np.bool_],
         q: NDArray[np.float64], band: float, cap: float) -> NDArray[np.int64]:
    """Fold one part in: ``out |= hit``, ``m = min(m, q)``; the band entries to keep.

    Returns the points with ``q <= band``, ``q < cap`` and not hit (none when band is 0).
    """
    count = 0
    for i in range(out.size):
        out[i] = out[i] or hit[i]
        if q[i] < m[i]:
            m[i] = q[i]
        if band > 0 and q[i] <= band and q[i] < cap and not hit[i]:
            count += 1
    idx = np.empty(count, np.int64)
    k = 0
    if band > 0:
        for i in range(out.size):
            if q[i] <= band and q[i] < cap and not hit[i]:
                idx[k] = i
                k += 1
    return idx


@nb.njit(cache=True)
def _csr_by_point(n: int, idx: NDArray[np.int64], part: NDArray[np.int64],
                  val: NDArray[np.float64]) -> tuple[NDArray[np.int64], NDArray[np.int64],
                                                     NDArray[np.float64]]:
    """Counting sort of the entries by point (stable, so parts stay ascending)."""
    ptr = np.zeros(n + 1, np.int64)
    for k in range(idx.size):
        ptr[idx[k] + 1] += 1
    for i in range(n):
        ptr[i + 1] += ptr[i]
    fill = ptr[:-1].copy()
    out_part = np.empty(idx.size, np.int64)
    out_val = np.empty(idx.size)
    for k in range(idx.size):
        w = fill[idx[k]]
        out_part[w] = part[k]
        out_val[w] = val[k]
        fill[idx[k]] = w + 1
    return ptr, out_part, out_val


@nb.njit(cache=True, parallel=True)
def banded_checks(src: NDArray[np.int64], dst: NDArray[np.int64], p: NDArray[np.float64],
                  tol2: float, floor: NDArray[np.float64], ptr: NDArray[np.int64],
                  part: NDArray[np.int64], val: NDArray[np.float64]) -> tuple[
        NDArray[np.int64], NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
    """(segment, part, margin at a, margin at b) of every part whose own test fails."""
    m = src.size
    count = np.zeros(m + 1, np.int64)
    for pass_ in range(2):
        if pass_ == 1:
            total = np.cumsum(count)
            seg = np.empty(total[-1], np.int64)
            prt = np.empty(total[-1], np.int64)
            qa = np.empty(total[-1])
            qb = np.empty(total[-1])
        for k in nb.prange(m):
            i, j = src[k], dst[k]
            dx = p[j, 0] - p[i, 0]
            dy = p[j, 1] - p[i, 1]
            dz = p[j, 2] - p[i, 2]
            length = np.sqrt(dx * dx + dy * dy + dz * dz)
            u, ue = ptr[i], ptr[i + 1]
            v, ve = ptr[j], ptr[j + 1]
            w = total[k] if pass_ == 1 else 0
            c = 0
            # merge the two part-sorted lists; a part missing on one side: its floor
            while u < ue or v < ve:
                if v >= ve or (u < ue and part[u] < part[v]):
                    a_, b_, pk = val[u], floor[part[u]], part[u]
                    u += 1
                elif u >= ue or part[v] < part[u]:
                    a_, b_, pk = floor[part[v]], val[v], part[v]
                    v += 1
                else:
                    a_, b_, pk = val[u], val[v], part[u]
                    u += 1
                    v += 1
                if not (a_ > 0 and b_ > 0 and a_ + b_ > length + tol2):
                    if pass_ == 1:
                        seg[w + c] = k
                        prt[w + c] = pk
                        qa[w + c] = a_
                        qb[w + c] = b_
                    c += 1
            if pass_ == 0:
                count[k + 1] = c
    return seg, prt, qa, qb


@nb.njit(cache=True, parallel=True)
def move_states(mov: NDArray[np.int32], free: NDArray[np.bool_], m: NDArray[np.float64],
                p: NDArray[np.float64], tol2: float) -> tuple[NDArray[np.uint8], float]:
    """First pass over the move table: per move 0 (blocked), 1 (free) or 2 (to decide).

    Returns the states ``(N, C) uint8`` and the longest move.
    """
    n, width = mov.shape
    state = np.empty((n, width), np.uint8)
    longest = np.zeros(n)
    for i in nb.prange(n):
        state[i, 0] = 0
        for c in range(1, width):
            j = mov[i, c] - 1
            s = 0
            if j >= 0 and free[i] and free[j]:
                dx = p[j, 0] - p[i, 0]
                dy = p[j, 1] - p[i, 1]
                dz = p[j, 2] - p[i, 2]
                length = np.sqrt(dx * dx + dy * dy + dz * dz)
                longest[i] = max(longest[i], length)
                if m[i] > 0 and m[j] > 0 and m[i] + m[j] > length + tol2:
                    s = 1
                else:
                    s = 2 if i < j else 3
            state[i, c] = s
    return state, longest.max() if n else 0.0


@nb.njit(cache=True)
def ambiguous(state: NDArray[np.uint8]) -> tuple[NDArray[np.int64], NDArray[np.int64], int]:
    """The moves still to decide (state 2): their sources and columns, and the pair count."""
    n, width = state.shape
    count = 0
    pairs = 0
    for i in range(n):
        for c in range(1, width):
            if state[i, c] == 2:
                count += 1
            if state[i, c] != 0:
                pairs += 1
    src = np.empty(count, np.int64)
    col = np.empty(count, np.int64)
    k = 0
    for i in range(n):
        for c in range(1, width):
            if state[i, c] == 2:
                src[k] = i
                col[k] = c
                k += 1
    return src, col, pairs // 2


@nb.njit(cache=True)
def mirror(state: NDArray[np.uint8], mov: NDArray[np.int32], src: NDArray[np.int64],
           col: NDArray[np.int64], ok: NDArray[np.bool_]) -> None:
    """Write decided moves ``(src, col)`` (``ok``) and their reverse twins into ``state``."""
    width = mov.shape[1]
    for k in range(src.size):
        i = src[k]
        v = np.uint8(1) if ok[k] else np.uint8(0)
        state[i, col[k]] = v
        j = mov[i, col[k]] - 1
        for c in range(1, width):
            if mov[j, c] == i + 1:
                state[j, c] = v
                break


@nb.njit(cache=True)
def resolve_rest(state: NDArray[np.uint8]) -> None:
    """Moves never decided become not allowed (state 0)."""
    # a twin that was never mirrored (only if the table were not symmetric) stays not allowed
    n, width = state.shape
    for i in range(n):
        for c in range(width):
            if state[i, c] > 1:
                state[i, c] = 0

