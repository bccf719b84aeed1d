"""The move graph the solvers walk on, built once per plan from the grid's arrays."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numba
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

if TYPE_CHECKING:
    from geometry.grid import Grid

__all__ = ["MoveGraph", "move_graph", "path_length"]


@dataclass(frozen=True, eq=False)
class MoveGraph:
    """Compact neighbour lists of the free moves of a grid.

    Attributes
    ----------
    points : (N, 3) float64
        Movement point coordinates (world).
    free : (N,) bool
        True where the point is free (``obs == 1``).
    S : (N,) float64
        Safety values, equation (1).
    nbr : (N, D) int32
        0-based targets of the allowed moves of each point, in ``mov`` column order, padded
        with -1. Only moves with ``allowed`` True into a free point other than the point
        itself are kept (so a blocked point has none).
    step : (N, D) float64
        Length of each move (equation (10)); ``inf`` on padding.
    csr : scipy.sparse.csr_array, (N, N) float64
        The same moves as a weighted directed graph.
    symmetric : bool
        Every move has its reverse (true for grids from :mod:`geometry`).
    """

    points: NDArray[np.float64]
    free: NDArray[np.bool_]
    S: NDArray[np.float64]
    nbr: NDArray[np.int32]
    step: NDArray[np.float64]
    csr: sp.csr_array
    symmetric: bool

    @property
    def n_points(self) -> int:
        """Number of movement points ``N``."""
        return int(self.points.shape[0])


def move_graph(grid: Grid) -> MoveGraph:
    """Build the :class:`MoveGraph` of a grid.

    Parameters
    ----------
    grid : Grid
        Uses ``points``, ``obs``, ``mov``, ``allowed`` and ``S`` only.

    Returns
    -------
    MoveGraph
    """
    points = np.ascontiguousarray(grid.points, np.float64)
    n = points.shape[0]
    free = np.asarray(grid.obs) == 1
    mov = np.ascontiguousarray(grid.mov, np.int32)
    allowed = np.ascontiguousarray(grid.allowed, np.bool_)
    counts = _count(mov, allowed, free)
    width = max(int(counts.max(initial=0)), 1)
    indptr = np.zeros(n + 1, np.int64)
    np.cumsum(counts, out=indptr[1:])
    nbr, step, indices, data = _compact(mov, allowed, free, points, width, indptr)
    csr = sp.csr_array((data, indices, indptr), shape=(n, n))
    symmetric = bool(_symmetric(nbr, step))
    return MoveGraph(points, free, np.asarray(grid.S, np.float64), nbr, step, csr, symmetric)


@numba.njit(cache=True)
def _count(mov: NDArray[np.int32], allowed: NDArray[np.bool_],
           free: NDArray[np.bool_]) -> NDArray[np.int64]:  # pragma: no cover
    """Kept moves per row: allowed, not padding, not the point itself, both ends free."""
    n, c = mov.shape
    out = np.zeros(n, np.int64)
    for i in range(n):
        if not free[i]:
            continue
        for k in range(1, c):
            j = mov[i, k] - 1
            if j >= 0 and j != i and allowed[i, k] and free[j]:
                out[i] += 1
    return out


@numba.njit(cache=True)
def _compact(mov: NDArray[np.int32], allowed: NDArray[np.bool_], free: NDArray[np.bool_],
             points: NDArray[np.float64], width: int, indptr: NDArray[np.int64]
             ) -> tuple[NDArray[np.int32], NDArray[np.float64], NDArray[np.int32],
                        NDArray[np.float64]]:  # pragma: no cover
    """The kept moves as padded tables ``(nbr, step)`` and as CSR ``(indices, data)``."""
    n, c = mov.shape
    nbr = np.full((n, width), -1, np.int32)
    step = np.full((n, width), np.inf)
    indices = np.empty(indptr[n], np.int32)
    data = np.empty(indptr[n], np.float64)
    for i in range(n):
        if not free[i]:
            continue
        m = 0
        for k in range(1, c):
            j = mov[i, k] - 1
            if j >= 0 and j != i and allowed[i, k] and free[j]:
                d = 0.0
                for a in range(3):
                    d += (points[j, a] - points[i, a]) ** 2
                d = np.sqrt(d)
                nbr[i, m] = j
                step[i, m] = d
                indices[indptr[i] + m] = j
                data[indptr[i] + m] = d
                m += 1
    return nbr, step, indices, data


def path_length(points: NDArray[np.float64], path: NDArray[np.integer]) -> float:
    """Length of a path through movement points, equations (10)-(11).

    Parameters
    ----------
    points : (N, 3) float64
        Point coordinates.
    path : (q,) int
        0-based point indices in visiting order.

    Returns
    -------
    float
        Sum of the Euclidean distances of consecutive points (0 for ``q < 2``).
    """
    xyz = points[np.asarray(path, np.int64)]
    return float(np.linalg.norm(np.diff(xyz, axis=0), axis=1).sum())


@numba.njit(cache=True)
def _symmetric(nbr: NDArray[np.int32], step: NDArray[np.float64]) -> bool:  # pragma: no cover
    """Every move ``i -> j`` has its reverse ``j -> i`` of the same length."""
    n, w = nbr.shape
    for i in range(n):
        for k in range(w):
            j = nbr[i, k]
            if j < 0:
                break
            found = False
            for q in range(w):
                if nbr[j, q] == i:
                    found = step[j, q] == step[i, k]
                    break
                if nbr[j, q] < 0:
                    break
            if not found:
                return False
    return True
