"""The paper's lattice: node, element and movement-point numbering, and the move tables.

Numbering follows section 2.1 of the seed paper: X varies fastest, then Z, then Y. Cells (the
paper's rectangular prisms) along each axis are ``nx, ny, nz``; a movement point is the centre
of a cell. The 0-based array index of the point in cell ``(cx, cy, cz)`` is
``cx + nx*cz + nx*nz*cy``; users see that index plus one.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "CONNECTIVITIES",
    "cell_indices",
    "elements",
    "move_table",
    "node_coordinates",
    "point_coordinates",
    "point_index",
    "safety_values",
]

CONNECTIVITIES = ("26", "18", "6", "paper")

# In-plane (same Z) neighbours in the paper's order (section 2.1.2, Figure 5): first the
# perpendicular ones counter-clockwise starting from the one below (-Y), then the diagonals
# counter-clockwise starting from the lower right. Offsets are (dx, dy).
_PAPER_PLANE = ((0, -1), (1, 0), (0, 1), (-1, 0), (1, -1), (1, 1), (-1, 1), (-1, -1))


def point_index(cx: NDArray[np.int64], cy: NDArray[np.int64], cz: NDArray[np.int64],
                cells: tuple[int, int, int]) -> NDArray[np.int64]:
    """0-based point index of cell indices (the paper's numbering minus one).

    Parameters
    ----------
    cx, cy, cz : array_like of int
        0-based cell indices along X, Y and Z.
    cells : tuple of int
        ``(nx, ny, nz)``, the number of cells along each axis.

    Returns
    -------
    ndarray of int64
        ``cx + nx*cz + nx*nz*cy``, broadcast over the inputs.
    """
    nx, _, nz = cells
    return np.asarray(cx, np.int64) + nx * np.asarray(cz, np.int64) + nx * nz * np.asarray(
        cy, np.int64)


def cell_indices(cells: tuple[int, int, int]) -> tuple[NDArray[np.int64], ...]:
    """Cell indices of every movement point, in the paper's point order.

    Parameters
    ----------
    cells : tuple of int
        ``(nx, ny, nz)``.

    Returns
    -------
    cx, cy, cz : ndarray of int64, each (N,)
        0-based cell indices of point ``i`` at position ``i``.
    """
    nx, ny, nz = cells
    cy, cz, cx = np.meshgrid(np.arange(ny), np.arange(nz), np.arange(nx), indexing="ij")
    return cx.ravel(), cy.ravel(), cz.ravel()


def point_coordinates(lo: NDArray[np.float64], hi: NDArray[np.float64],
                      cells: tuple[int, int, int]) -> NDArray[np.float64]:
    """Centres of the cells (the paper's ``nodes2``), in point order.

    Parameters
    ----------
    lo, hi : (3,) float64
        Workspace corners.
    cells : tuple of int
        ``(nx, ny, nz)``.

    Returns
    -------
    (N, 3) float64
        The centre of gravity of each prism.
    """
    pitch = (np.asarray(hi, np.float64) - lo) / np.asarray(cells, np.float64)
    cx, cy, cz = cell_indices(cells)
    idx = np.stack([cx, cy, cz], axis=1).astype(np.float64)
    return np.asarray(lo, np.float64) + (idx + 0.5) * pitch


def node_coordinates(lo: NDArray[np.float64], hi: NDArray[np.float64],
                     cells: tuple[int, int, int]) -> NDArray[np.float64]:
    """Coordinates of the lattice nodes (the paper's ``nodes``), in node order.

    Parameters
    ----------
    lo, hi : (3,) float64
        Workspace corners.
    cells : tuple of int
        ``(nx, ny, nz)``; there are ``nx+1`` nodes along X, and so on.

    Returns
    -------
    ((nx+1)*(ny+1)*(nz+1), 3) float64
        Node ``k`` (0-based) at row ``k``; X varies fastest, then Z, then Y.
    """
    nx, ny, nz = cells
    lo = np.asarray(lo, np.float64)
    pitch = (np.asarray(hi, np.float64) - lo) / np.asarray(cells, np.float64)
    iy, iz, ix = np.meshgrid(np.arange(ny + 1), np.arange(nz + 1), np.arange(nx + 1),
                             indexing="ij")
    idx = np.stack([ix.ravel(), iy.ravel(), iz.ravel()], axis=1).astype(np.float64)
    return lo + idx * pitch


def elements(cells: tuple[int, int, int]) -> NDArray[np.int64]:
    """The 12 edges of every prism as pairs of 1-based node numbers (the paper's ``elements``).

    Parameters
    ----------
    cells : tuple of int
        ``(nx, ny, nz)``.

    Returns
    -------
    (12*N, 2) int64
        Rows ``12*i .. 12*i+11`` belong to point ``i``, in Table 1's order: the rectangle at
        the prism's low Y clockwise from its first node, the one at high Y, then the four
        connections between them.
    """
    nx, _, nz = cells
    cx, cy, cz = cell_indices(cells)
    sx, sz = 1, nx + 1
    sy = (nx + 1) * (nz + 1)
    base = 1 + cx * sx + cz * sz + cy * sy
    a, b, c, d = base, base + sx, base + sx + sz, base + sz
    e, f, g, h = a + sy, b + sy, c + sy, d + sy
    pairs = [(a, b), (b, c), (c, d), (d, a), (e, f), (f, g), (g, h), (h, e),
             (a, e), (b, f), (c, g), (d, h)]
    out = np.stack([np.stack(p, axis=1) for p in pairs], axis=1)
    return out.reshape(-1, 2)


def _offsets(connectivity: str) -> list[tuple[int, int, int]]:
    """Lattice offsets ``(dx, dy, dz)`` of a connectivity, self excluded, in table order."""
    out = []
    for dy in (-1, 0, 1):
        for dz in (-1, 0, 1):
            for dx in (-1, 0, 1):
                n = abs(dx) + abs(dy) + abs(dz)
                if n == 0:
                    continue
                if connectivity == "6" and n > 1 or connectivity == "18" and n > 2:
                    continue
                out.append((dx, dy, dz))
    return out


def move_table(cells: tuple[int, int, int], connectivity: str) -> NDArray[np.int32]:
    """The neighbour table ``mov`` in the paper's layout.

    Parameters
    ----------
    cells : tuple of int
        ``(nx, ny, nz)``.
    connectivity : {"26", "18", "6", "paper"}
        ``"paper"`` is section 2.1.2: the point, its in-plane neighbours (Figure 5's order),
        then column by column (the point's own first) every point of that column on the other
        Z planes, lowest first; ``9*nz`` columns. The others are the usual lattice
        neighbourhoods with ``1 + 26``, ``1 + 18`` and ``1 + 6`` columns.

    Returns
    -------
    (N, C) int32
        Row ``i`` holds 1-based point numbers: ``i+1`` first, then the neighbours, padded
        with 0 at the end. Blocked points are not removed (equation (1) counts them).
    """
    if connectivity not in CONNECTIVITIES:
        raise ValueError(f"unknown connectivity {connectivity!r}")
    nx, ny, nz = cells
    cx, cy, cz = cell_indices(cells)
    n = cx.size
    cols: list[NDArray[np.int64]] = []
    valid: list[NDArray[np.bool_]] = []

    def add(tx: NDArray[np.int64], ty: NDArray[np.int64], tz: NDArray[np.int64],
            ok: NDArray[np.bool_]) -> None:
        ok = ok & (tx >= 0) & (tx < nx) & (ty >= 0) & (ty < ny) & (tz >= 0) & (tz < nz)
        cols.append(np.where(ok, point_index(tx, ty, tz, cells) + 1, 0))
        valid.append(ok)

    every = np.ones(n, bool)
    if connectivity == "paper":
        # Strategy: build the row as fixed slots (self, 8 plane, 9 columns x nz levels),
        # mark the slots that leave the grid or repeat the point's own plane, then compact.
        add(cx, cy, cz, every)
        for dx, dy in _PAPER_PLANE:
            add(cx + dx, cy + dy, cz, every)
        for dx, dy in ((0, 0),) + _PAPER_PLANE:
            for level in range(nz):
                add(cx + dx, cy + dy, np.full(n, level), cz != level)
    else:
        add(cx, cy, cz, every)
        for dx, dy, dz in _offsets(connectivity):
            add(cx + dx, cy + dy, cz + dz, every)
    table = np.stack(cols, axis=1)
    ok = np.stack(valid, axis=1)
    order = np.argsort(~ok, axis=1, kind="stable")
    table = np.take_along_axis(table, order, axis=1)
    width = 9 * nz if connectivity == "paper" else table.shape[1]
    if table.shape[1] < width:
        table = np.pad(table, ((0, 0), (0, width - table.shape[1])))
    return np.ascontiguousarray(table[:, :width], dtype=np.int32)


def safety_values(mov: NDArray[np.int32], obs: NDArray[np.uint8]) -> NDArray[np.float64]:
    """Safety value of equation (1), ``S = (v - u) / v``.

    Parameters
    ----------
    mov : (N, C) int32
        The move table (1-based, self in column 0, 0 padded).
    obs : (N,) uint8
        1 = free, 0 = obstacle.

    Returns
    -------
    (N,) float64
        ``v`` counts the point's neighbours in ``mov`` (the point itself not counted), ``u``
        how many of them are obstacles. A point without neighbours gets 1.
    """
    nb = mov[:, 1:]
    present = nb > 0
    v = present.sum(axis=1)
    blocked = present & (obs[np.maximum(nb, 1) - 1] == 0)
    u = blocked.sum(axis=1)
    return np.where(v > 0, (v - u) / np.maximum(v, 1), 1.0).astype(np.float64)
