"""The move graph the solvers walk on, built once per plan from the grid's arrays."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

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
    mov = np.asarray(grid.mov, np.int64)
    tgt = mov - 1
    rows = np.arange(n)[:, None]
    ok = np.asarray(grid.allowed, bool) & (mov > 0) & (tgt != rows)
    ok &= free[:, None] & free[np.maximum(tgt, 0)]
    ok[:, 0] = False
    # Strategy: move the kept columns of each row to the front (stable, so mov order stays),
    # then cut the table to the widest row.
    order = np.argsort(~ok, axis=1, kind="stable")
    ok_s = np.take_along_axis(ok, order, axis=1)
    tgt_s = np.take_along_axis(tgt, order, axis=1)
    width = max(int(ok.sum(axis=1).max(initial=0)), 1)
    ok_s, tgt_s = ok_s[:, :width], tgt_s[:, :width]
    nbr = np.where(ok_s, tgt_s, -1).astype(np.int32)
    safe_t = np.maximum(nbr, 0)
    step = np.where(ok_s, np.linalg.norm(points[safe_t] - points[:, None, :], axis=2), np.inf)
    r, c = np.nonzero(ok_s)
    csr = sp.csr_array((step[r, c], (r, nbr[r, c])), shape=(n, n))
    diff = csr - csr.T
    symmetric = bool(abs(diff).sum() == 0) if diff.nnz else True
    return MoveGraph(points, free, np.asarray(grid.S, np.float64), np.ascontiguousarray(nbr),
                     np.ascontiguousarray(step), csr, symmetric)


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
