"""The compact lattice: one bit per move direction and cell instead of ``mov``/``allowed``.

For the lattice connectivities (``"26"``, ``"18"``, ``"6"``) the move table is implied by
the cell counts: direction ``k`` of a connectivity is its ``k``-th offset ``(dx, dy, dz)`` in
:func:`geometry.lattice.move_table`'s order, and column ``c >= 1`` of point ``i``'s ``mov`` row
is the ``c``-th direction whose target lies inside the grid. So a grid needs only its
occupancy (``obs``, one byte a cell) and ``moves``, a ``uint32`` per cell whose bit ``k`` is
``allowed`` of direction ``k``. Everything else (``mov``, ``allowed``, ``S``, coordinates, the
paper's numbering) is computed from them, bit for bit what the dense tables hold.

The ``"paper"`` connectivity (``9*nz`` moves a point) keeps its dense tables; the compact
ones are :data:`geometry.lattice.COMPACT_CONNECTIVITIES`. The kernels walk the lattice with
the inlined helpers of :mod:`geometry.lattice` (:func:`~geometry.lattice.cell_of`,
:func:`~geometry.lattice.neighbour`, :func:`~geometry.lattice.index_of`).
"""

from __future__ import annotations

import numba as nb
import numpy as np
from numpy.typing import NDArray

from antpath.geometry.lattice import cell_of, index_of, neighbour, offsets
from antpath.geometry.threads import threads_for

__all__ = ["dense_allowed", "directions", "edge_pairs", "lattice_safety", "mask_of_allowed",
           "mask_of_endpoints", "popcount"]


def directions(connectivity: str) -> NDArray[np.int64]:
    """The move directions of a lattice connectivity, in table order.

    Parameters
    ----------
    connectivity : {"26", "18", "6"}
        The connectivity.

    Returns
    -------
    (D, 3) int64
        Offsets ``(dx, dy, dz)``; bit ``k`` of a cell's ``moves`` is direction ``k``.
    """
    return np.asarray(offsets(connectivity), np.int64)


@nb.njit(cache=True, parallel=True)
def _mask_of_allowed(nx: int, ny: int, nz: int, offs: NDArray[np.int64],
                     allowed: NDArray[np.bool_], row0: int,
                     rows: int) -> NDArray[np.uint32]:  # pragma: no cover
    """Masks of rows ``row0 .. row0+rows`` of an ``allowed`` table of cells (nx, ny, nz)."""
    out = np.zeros(rows, np.uint32)
    for r in nb.prange(rows):
        i = row0 + r
        cx, cy, cz = cell_of(i, nx, nz)
        c = 1
        m = np.uint32(0)
        for k in range(offs.shape[0]):
            tx, ty, tz, inside = neighbour(cx, cy, cz, offs, k, nx, ny, nz)
            if inside:
                if allowed[i, c]:
                    m |= np.uint32(1) << np.uint32(k)
                c += 1
        out[r] = m
    return out


def mask_of_allowed(cells: tuple[int, int, int], connectivity: str,
                    allowed: NDArray[np.bool_], *, row0: int = 0,
                    rows: int | None = None) -> NDArray[np.uint32]:
    """Pack the ``allowed`` table of a lattice grid into move masks.

    Parameters
    ----------
    cells : tuple of int
        ``(nx, ny, nz)`` of the table's grid.
    connectivity : {"26", "18", "6"}
        The connectivity.
    allowed : (N, C) bool
        The dense table (column 0 the point itself).
    row0, rows : int, optional
        Pack only rows ``row0 .. row0 + rows`` (default all).

    Returns
    -------
    (rows,) uint32
        Bit ``k`` set where direction ``k`` is allowed.
    """
    nx, ny, nz = (int(c) for c in cells)
    rows = nx * ny * nz - row0 if rows is None else int(rows)
    with threads_for(30.0 * rows):
        return _mask_of_allowed(nx, ny, nz, directions(connectivity),
                                np.ascontiguousarray(allowed, np.bool_), int(row0), rows)


@nb.njit(cache=True, parallel=True)
def _dense_allowed(nx: int, ny: int, nz: int, offs: NDArray[np.int64],
                   moves: NDArray[np.uint32]) -> NDArray[np.bool_]:  # pragma: no cover
    n = nx * ny * nz
    out = np.zeros((n, offs.shape[0] + 1), np.bool_)
    for i in nb.prange(n):
        cx, cy, cz = cell_of(i, nx, nz)
        c = 1
        m = moves[i]
        for k in range(offs.shape[0]):
            tx, ty, tz, inside = neighbour(cx, cy, cz, offs, k, nx, ny, nz)
            if inside:
                out[i, c] = (m >> np.uint32(k)) & np.uint32(1)
                c += 1
    return out


def dense_allowed(cells: tuple[int, int, int], connectivity: str,
                  moves: NDArray[np.uint32]) -> NDArray[np.bool_]:
    """Unpack move masks into the dense ``allowed`` table (the inverse of the packing).

    Parameters
    ----------
    cells : tuple of int
        ``(nx, ny, nz)``.
    connectivity : {"26", "18", "6"}
        The connectivity.
    moves : (N,) uint32
        Move masks.

    Returns
    -------
    (N, 1 + D) bool
        ``allowed`` aligned with :func:`geometry.lattice.move_table`.
    """
    nx, ny, nz = (int(c) for c in cells)
    with threads_for(30.0 * nx * ny * nz):
        return _dense_allowed(nx, ny, nz, directions(connectivity),
                              np.ascontiguousarray(moves, np.uint32))


@nb.njit(cache=True, parallel=True)
def _safety(nx: int, ny: int, nz: int, offs: NDArray[np.int64],
            obs: NDArray[np.uint8]) -> NDArray[np.float64]:  # pragma: no cover
    n = nx * ny * nz
    out = np.empty(n, np.float64)
    for i in nb.prange(n):
        cx, cy, cz = cell_of(i, nx, nz)
        v = 0
        u = 0
        for k in range(offs.shape[0]):
            tx, ty, tz, inside = neighbour(cx, cy, cz, offs, k, nx, ny, nz)
            if inside:
                v += 1
                if obs[index_of(tx, ty, tz, nx, nz)] == 0:
                    u += 1
        out[i] = (v - u) / v if v > 0 else 1.0
    return out


def lattice_safety(cells: tuple[int, int, int], connectivity: str,
                   obs: NDArray[np.uint8]) -> NDArray[np.float64]:
    """Equation (1) on the implicit lattice (equal to ``safety_values(move_table(...), obs)``).

    Parameters
    ----------
    cells : tuple of int
        ``(nx, ny, nz)``.
    connectivity : {"26", "18", "6"}
        The connectivity.
    obs : (N,) uint8
        1 = free.

    Returns
    -------
    (N,) float64
        ``S = (v - u) / v``.
    """
    nx, ny, nz = (int(c) for c in cells)
    with threads_for(40.0 * nx * ny * nz):
        return _safety(nx, ny, nz, directions(connectivity),
                       np.ascontiguousarray(obs, np.uint8))


@nb.njit(cache=True, parallel=True)
def _endpoints(nx: int, ny: int, nz: int, offs: NDArray[np.int64],
               obs: NDArray[np.uint8]) -> NDArray[np.uint32]:  # pragma: no cover
    n = nx * ny * nz
    out = np.zeros(n, np.uint32)
    for i in nb.prange(n):
        if obs[i] != 1:
            continue
        cx, cy, cz = cell_of(i, nx, nz)
        m = np.uint32(0)
        for k in range(offs.shape[0]):
            tx, ty, tz, inside = neighbour(cx, cy, cz, offs, k, nx, ny, nz)
            if inside:
                if obs[index_of(tx, ty, tz, nx, nz)] == 1:
                    m |= np.uint32(1) << np.uint32(k)
        out[i] = m
    return out


def mask_of_endpoints(cells: tuple[int, int, int], connectivity: str,
                      obs: NDArray[np.uint8]) -> NDArray[np.uint32]:
    """Move masks of a pure lattice: a move is allowed iff both of its ends are free.

    Parameters
    ----------
    cells : tuple of int
        ``(nx, ny, nz)``.
    connectivity : {"26", "18", "6"}
        The connectivity.
    obs : (N,) uint8
        1 = free.

    Returns
    -------
    (N,) uint32
        The masks (``endpoint_mask`` packed).
    """
    nx, ny, nz = (int(c) for c in cells)
    with threads_for(40.0 * nx * ny * nz):
        return _endpoints(nx, ny, nz, directions(connectivity),
                          np.ascontiguousarray(obs, np.uint8))


@nb.njit(cache=True)
def _popcount(moves: NDArray[np.uint32]) -> int:  # pragma: no cover
    total = 0
    for i in range(moves.size):
        m = moves[i]
        while m:
            m &= m - np.uint32(1)
            total += 1
    return total


def popcount(moves: NDArray[np.uint32]) -> int:
    """Number of set bits over all masks (the directed allowed moves)."""
    return int(_popcount(np.ascontiguousarray(moves, np.uint32)))


@nb.njit(cache=True, parallel=True)
def _edge_pairs(nx: int, ny: int, nz: int, offs: NDArray[np.int64],
                obs: NDArray[np.uint8]) -> int:  # pragma: no cover
    total = 0
    for i in nb.prange(nx * ny * nz):
        c = 0
        if obs[i] == 1:
            cx, cy, cz = cell_of(i, nx, nz)
            for k in range(offs.shape[0]):
                tx, ty, tz, inside = neighbour(cx, cy, cz, offs, k, nx, ny, nz)
                if inside:
                    if obs[index_of(tx, ty, tz, nx, nz)] == 1:
                        c += 1
        total += c
    return total // 2


def edge_pairs(cells: tuple[int, int, int], connectivity: str, obs: NDArray[np.uint8]) -> int:
    """Undirected moves whose both ends are free (the edge stage's ``checked_segments``)."""
    nx, ny, nz = (int(c) for c in cells)
    with threads_for(30.0 * nx * ny * nz):
        return int(_edge_pairs(nx, ny, nz, directions(connectivity),
                               np.ascontiguousarray(obs, np.uint8)))
