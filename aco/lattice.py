"""Searches on the implicit lattice: the move bits of a compact grid, no graph stored.

A compact grid (:mod:`geometry.compact`) holds one ``uint32`` of direction bits per cell;
:class:`MoveBits` are the bits of the moves the solvers walk (allowed, both ends free) with
the grid's :class:`~geometry.lattice.LatticeSpec`. The searches here run the one engine of
:mod:`aco.search` on them (:class:`aco.search.LatticeSearch`), computing each move's target
and length on the fly, so a search costs its own bookkeeping only (distances, predecessors,
the indexed heap), no CSR matrix of the whole grid:

* :func:`dijkstra_rows`: single-source Dijkstra from each of S sources that stops once all
  K targets are settled; the ``(S, K)`` distances equal scipy's ``csgraph.dijkstra`` on the
  grid's CSR graph bit for bit (a float Dijkstra's distances do not depend on its tie
  order). This is the row builder for leg matrices of many-target tours.
* :func:`grid_optimum`: A* between two points with an admissible heuristic (octile-like on
  cubic 26-connected cells, weighted Manhattan on 6-connected ones, Euclidean otherwise).
* :func:`cost_to_go_field`: the whole distance field to one target and the next move
  towards it (what :class:`aco.exact.CostToGo` uses on grids past the dense limit).

Move lengths are ``sqrt(dx^2 + dy^2 + dz^2)`` of the cell-centre coordinate differences,
summed in that order (:func:`geometry.lattice.move_length`), exactly as the move graph
computes them.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from antpath.aco.search import LatticeSearch
from antpath.geometry.lattice import LatticeSpec, cell_of, index_of, neighbour

__all__ = ["MoveBits", "cost_to_go_field", "dijkstra_rows", "grid_optimum", "move_bits"]


@dataclass(frozen=True, eq=False)
class MoveBits:
    """The moves of a compact grid as direction bits, with the grid's frame.

    Parameters
    ----------
    spec : LatticeSpec
        The grid's frame (a compact connectivity).
    moves : (N,) uint32
        The grid's direction bits (allowed moves).
    obs : (N,) uint8
        The grid's occupancy (1 = free); a move is walked when allowed and both ends free.

    Attributes
    ----------
    spec, moves, obs
        As given.
    cells : tuple of int
        ``spec.cells``.
    offs : (D, 3) int64
        ``spec.directions``: offsets ``(dx, dy, dz)``, bit ``k`` = direction ``k``.
    opp : (D,) int64
        ``spec.opposite``: index of the opposite direction of each.
    xs, ys, zs : (nx,), (ny,), (nz,) float64
        ``spec.axes``: cell-centre coordinates along each axis.
    pitch : (3,) float64
        ``spec.pitch``.
    """

    spec: LatticeSpec
    moves: NDArray[np.uint32]
    obs: NDArray[np.uint8]

    @property
    def cells(self) -> tuple[int, int, int]:
        """``(nx, ny, nz)``."""
        return self.spec.cells

    @property
    def offs(self) -> NDArray[np.int64]:
        """``(D, 3) int64`` direction offsets."""
        return self.spec.directions

    @property
    def opp(self) -> NDArray[np.int64]:
        """``(D,) int64`` opposite directions."""
        return self.spec.opposite

    @property
    def xs(self) -> NDArray[np.float64]:
        """Cell-centre X coordinates ``(nx,) float64``."""
        return self.spec.axes[0]

    @property
    def ys(self) -> NDArray[np.float64]:
        """Cell-centre Y coordinates ``(ny,) float64``."""
        return self.spec.axes[1]

    @property
    def zs(self) -> NDArray[np.float64]:
        """Cell-centre Z coordinates ``(nz,) float64``."""
        return self.spec.axes[2]

    @property
    def pitch(self) -> NDArray[np.float64]:
        """``(3,) float64`` cell size."""
        return self.spec.pitch

    @property
    def n_points(self) -> int:
        """Number of points ``N``."""
        return int(self.moves.shape[0])

    @cached_property
    def kept(self) -> NDArray[np.uint32]:
        """``(N,) uint32`` bits of the walked moves (allowed, both ends free; built once)."""
        nx, ny, nz = self.cells
        return _keep(nx, ny, nz, self.offs, self.moves, self.obs)


def move_bits(grid: Any) -> MoveBits:
    """The :class:`MoveBits` of a compact grid.

    Parameters
    ----------
    grid : Grid
        A grid with ``moves`` (a compact connectivity).

    Returns
    -------
    MoveBits
    """
    if getattr(grid, "moves", None) is None:
        raise ValueError("lattice searches need a compact grid (connectivity 26, 18 or 6)")
    return MoveBits(grid.spec, np.ascontiguousarray(grid.moves, np.uint32),
                    np.ascontiguousarray(grid.obs, np.uint8))


def _as_bits(obj: Any) -> MoveBits:
    if isinstance(obj, MoveBits):
        return obj
    bits = getattr(obj, "bits", None)  # a MoveGraph
    if isinstance(bits, MoveBits):
        return bits
    return move_bits(obj)


@numba.njit(cache=True, parallel=True)
def _keep(nx: int, ny: int, nz: int, offs: NDArray[np.int64], moves: NDArray[np.uint32],
          obs: NDArray[np.uint8]) -> NDArray[np.uint32]:  # pragma: no cover
    """Allowed bits whose both ends are free (what the move graph keeps)."""
    n = nx * ny * nz
    out = np.zeros(n, np.uint32)
    for i in numba.prange(n):
        if obs[i] != 1 or moves[i] == 0:
            continue
        cx, cy, cz = cell_of(i, nx, nz)
        m = np.uint32(0)
        for k in range(offs.shape[0]):
            if not (moves[i] >> np.uint32(k)) & np.uint32(1):
                continue
            tx, ty, tz, inside = neighbour(cx, cy, cz, offs, k, nx, ny, nz)
            if inside:
                if obs[index_of(tx, ty, tz, nx, nz)] == 1:
                    m |= np.uint32(1) << np.uint32(k)
        out[i] = m
    return out


def dijkstra_rows(grid: Any, sources: NDArray[np.integer],
                  targets: NDArray[np.integer]) -> NDArray[np.float64]:
    """Shortest move-graph distances from each source to each target.

    Parameters
    ----------
    grid : Grid or MoveGraph
        A compact grid (connectivity 26, 18 or 6), or the move graph of one.
    sources : (S,) int
        0-based source points.
    targets : (K,) int
        0-based target points.

    Returns
    -------
    (S, K) float64
        ``D[s, k]``: the grid optimum from ``sources[s]`` to ``targets[k]`` (``inf`` when
        unreachable; 0 on itself), equal bit for bit to ``scipy.sparse.csgraph.dijkstra`` on
        the grid's move graph. Each search stops once its K targets are settled.
    """
    return LatticeSearch(_as_bits(grid)).rows(sources, targets)


def grid_optimum(grid: Any, start: int, goal: int) -> tuple[float, NDArray[np.int64] | None]:
    """A shortest grid path between two points by A* on the implicit lattice.

    Parameters
    ----------
    grid : Grid or MoveGraph
        A compact grid or its move graph.
    start, goal : int
        0-based points.

    Returns
    -------
    length : float
        The optimum (the A* distance; ``inf`` when unreachable).
    path : (q,) int64 or None
        A shortest path ``start -> goal`` (None when unreachable).

    Notes
    -----
    The heuristic is admissible and consistent (shrunk by ``1e-12`` against rounding):
    ``pitch * (sqrt(3) d3 + sqrt(2) (d2 - d3) + (d1 - d2))`` on cubic 26-connected cells
    (``d1 >= d2 >= d3`` the cell distances per axis), the weighted Manhattan distance on
    6-connected cells, the Euclidean distance otherwise. Ties in ``f`` go to the deeper
    point, which keeps the open set small on open lattices.
    """
    return LatticeSearch(_as_bits(grid)).path(int(start), int(goal))


def cost_to_go_field(grid: Any, target: int) -> tuple[NDArray[np.float64], NDArray[np.int32]]:
    """Distance of every point to ``target`` and the next point towards it.

    Parameters
    ----------
    grid : Grid or MoveGraph
        A compact grid or its move graph.
    target : int
        0-based target point.

    Returns
    -------
    h : (N,) float64
        Shortest distance to ``target`` (``inf`` where unreachable), bit for bit scipy's.
    next : (N,) int32
        The next point on a shortest path towards ``target`` (-9999 where none).
    """
    return LatticeSearch(_as_bits(grid)).field(int(target))
