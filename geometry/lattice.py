"""The lattice: the grid's frame, its numbering and move tables, and the neighbour kernel.

"Lattice" means one thing in this package: the regular arrangement of cells of a grid, its
frame :class:`LatticeSpec` (workspace corners, cells per axis, connectivity) and what follows
from it (pitch, point numbering, move directions). Numbering follows section 2.1 of the seed
paper: X varies fastest, then Z, then Y. Cells (the paper's rectangular prisms) along each
axis are ``nx, ny, nz``; a movement point is the centre of a cell. The 0-based array index of
the point in cell ``(cx, cy, cz)`` is ``cx + nx*cz + nx*nz*cy``; users see that index plus one.

The index arithmetic inside numba kernels is written once, here: :func:`cell_of`,
:func:`index_of`, :func:`neighbour` and :func:`move_length` are ``inline="always"`` helpers
that every kernel walking the lattice (here, :mod:`geometry.compact`, :mod:`aco.lattice`,
:mod:`aco.graph`) calls, so they compile to the same code as the arithmetic written out.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numba as nb
import numpy as np
from numpy.typing import NDArray

from antpath.geometry.threads import threads_for

__all__ = [
    "COMPACT_CONNECTIVITIES",
    "CONNECTIVITIES",
    "DENSE_MAX_CELLS",
    "LatticeSpec",
    "axis_coordinates",
    "cell_of",
    "cell_indices",
    "elements",
    "endpoint_mask",
    "index_of",
    "move_length",
    "move_table",
    "neighbour",
    "node_coordinates",
    "point_coordinates",
    "point_index",
    "safety_values",
]

CONNECTIVITIES = ("26", "18", "6", "paper")
#: Connectivities whose moves are a fixed set of directions (one bit each, :mod:`.compact`).
COMPACT_CONNECTIVITIES = ("26", "18", "6")

#: The one dense limit: most cells (= movement points) for which anything with a row per
#: point and a column per move is built: the ``mov``/``allowed`` tables and the txt export
#: (:mod:`geometry.grid`), the ``nbr``/``step`` tables and the CSR graph (:mod:`aco.graph`).
#: Past it the grid keeps its bits only and every search runs on the implicit lattice; the
#: choice is :attr:`LatticeSpec.dense`, read when a search backend is picked
#: (:func:`aco.search.search_backend`).
DENSE_MAX_CELLS = 8_000_000

# In-plane (same Z) neighbours in the paper's order (section 2.1.2, Figure 5): first the
# perpendicular ones counter-clockwise starting from the one below (-Y), then the diagonals
# counter-clockwise starting from the lower right. Offsets are (dx, dy).
_PAPER_PLANE = ((0, -1), (1, 0), (0, 1), (-1, 0), (1, -1), (1, 1), (-1, 1), (-1, -1))


@nb.njit(cache=True, inline="always")
def cell_of(i: int, nx: int, nz: int) -> tuple[int, int, int]:  # pragma: no cover
    """Cell ``(cx, cy, cz)`` of the 0-based point ``i`` (numba, inlined)."""
    return i % nx, i // (nx * nz), (i // nx) % nz


@nb.njit(cache=True, inline="always")
def index_of(cx: int, cy: int, cz: int, nx: int, nz: int) -> int:  # pragma: no cover
    """0-based point of cell ``(cx, cy, cz)``: ``cx + nx*cz + nx*nz*cy`` (numba, inlined)."""
    return cx + nx * cz + nx * nz * cy


@nb.njit(cache=True, inline="always")
def neighbour(cx: int, cy: int, cz: int, offs: NDArray[np.int64], k: int, nx: int, ny: int,
              nz: int) -> tuple[int, int, int, bool]:  # pragma: no cover
    """Cell one move along direction ``k`` (row ``k`` of ``offs``) and whether it is inside.

    The neighbour enumeration of every lattice kernel is ``for k in range(D)`` over this.
    """
    tx, ty, tz = cx + offs[k, 0], cy + offs[k, 1], cz + offs[k, 2]
    return tx, ty, tz, (0 <= tx < nx and 0 <= ty < ny and 0 <= tz < nz)


@nb.njit(cache=True, inline="always")
def move_length(xs: NDArray[np.float64], ys: NDArray[np.float64], zs: NDArray[np.float64],
                cx: int, cy: int, cz: int, tx: int, ty: int,
                tz: int) -> float:  # pragma: no cover
    """Length of the move between two cell centres, ``sqrt(dx^2 + dy^2 + dz^2)`` in that order.

    ``xs, ys, zs`` are the axes' centre coordinates (:func:`axis_coordinates`); the sum's
    order is the move graph's, so every kernel gets the same bits.
    """
    d = 0.0
    d += (xs[tx] - xs[cx]) ** 2
    d += (ys[ty] - ys[cy]) ** 2
    d += (zs[tz] - zs[cz]) ** 2
    return np.sqrt(d)


@dataclass(frozen=True, eq=False)
class LatticeSpec:
    """The frame of a grid: workspace corners, cells per axis and connectivity.

    Everything a search or a line-of-sight test needs to go between point indices, cells
    and coordinates travels as one of these (``Grid.spec``), never as loose tuples.

    Parameters
    ----------
    lo, hi : (3,) float64
        Workspace corners (``lo < hi``).
    cells : tuple of int
        ``(nx, ny, nz)``, cells along X, Y and Z (each >= 1).
    connectivity : {"26", "18", "6", "paper"}
        The move neighbourhood.

    Attributes
    ----------
    lo, hi : (3,) float64
        As given (read-only copies).
    cells : tuple of int
        As given.
    connectivity : str
        As given.
    """

    lo: NDArray[np.float64]
    hi: NDArray[np.float64]
    cells: tuple[int, int, int]
    connectivity: str

    def __post_init__(self) -> None:
        """Normalise the arrays (read-only float64) and check the shape of the frame."""
        cells = tuple(int(c) for c in self.cells)
        if len(cells) != 3 or min(cells) < 1:
            raise ValueError(f"cells must be three integers >= 1, got {self.cells!r}")
        if self.connectivity not in CONNECTIVITIES:
            raise ValueError(f"unknown connectivity {self.connectivity!r}")
        for name in ("lo", "hi"):
            a = np.array(getattr(self, name), np.float64).reshape(3)
            a.flags.writeable = False
            object.__setattr__(self, name, a)
        object.__setattr__(self, "cells", cells)

    @property
    def n_points(self) -> int:
        """Number of cells (movement points) ``N = nx * ny * nz``."""
        nx, ny, nz = self.cells
        return nx * ny * nz

    @property
    def dense(self) -> bool:
        """True when the dense tables may be built (``N <=`` :data:`DENSE_MAX_CELLS`)."""
        return self.n_points <= DENSE_MAX_CELLS

    @property
    def compact(self) -> bool:
        """True when the moves are a fixed set of directions (connectivity 26, 18 or 6)."""
        return self.connectivity in COMPACT_CONNECTIVITIES

    @cached_property
    def pitch(self) -> NDArray[np.float64]:
        """``(3,) float64`` cell size, ``(hi - lo) / cells``."""
        return (self.hi - self.lo) / np.asarray(self.cells, np.float64)

    @cached_property
    def axes(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Cell-centre coordinates along X, Y and Z (:func:`axis_coordinates`)."""
        xs, ys, zs = axis_coordinates(self.lo, self.hi, self.cells)
        return xs, ys, zs

    @cached_property
    def directions(self) -> NDArray[np.int64]:
        """``(D, 3) int64`` move offsets ``(dx, dy, dz)`` in table order (bit ``k`` = row ``k``).

        Raises
        ------
        ValueError
            On the ``"paper"`` connectivity (its moves are not a fixed set of offsets).
        """
        if not self.compact:
            raise ValueError(f"connectivity {self.connectivity!r} has no fixed directions")
        return np.asarray(offsets(self.connectivity), np.int64)

    @cached_property
    def opposite(self) -> NDArray[np.int64]:
        """``(D,) int64`` index of the direction opposite to each of :attr:`directions`."""
        offs = self.directions
        return np.array([int(np.flatnonzero((offs == -o).all(axis=1))[0]) for o in offs],
                        np.int64)

    def index(self, cx: NDArray[np.int64], cy: NDArray[np.int64],
              cz: NDArray[np.int64]) -> NDArray[np.int64]:
        """0-based points of cells (see :func:`point_index`)."""
        return point_index(cx, cy, cz, self.cells)

    def locate(self, xyz: NDArray[np.float64]) -> NDArray[np.int64]:
        """0-based point of the cell containing each position.

        Parameters
        ----------
        xyz : (M, 3) float64
            World positions. A position on a shared face belongs to the higher cell, the
            workspace's upper faces to the last cell.

        Returns
        -------
        (M,) int64
            Point indices, ``-1`` for positions outside the workspace (or non-finite).
        """
        p = np.atleast_2d(np.asarray(xyz, np.float64))
        inside = np.all(np.isfinite(p), axis=1)
        inside &= np.all((p >= self.lo) & (p <= self.hi), axis=1)
        rel = np.where(inside[:, None], (p - self.lo) / self.pitch, 0.0)
        c = np.minimum(np.floor(rel).astype(np.int64), np.asarray(self.cells) - 1)
        return np.where(inside, self.index(c[:, 0], c[:, 1], c[:, 2]), -1)

    def decode(self, i: NDArray[np.integer]) -> tuple[NDArray[np.int64], ...]:
        """Cells ``(cx, cy, cz)`` of 0-based points, each ``int64`` of ``i``'s shape."""
        nx, _, nz = self.cells
        j: NDArray[np.int64] = np.asarray(i, np.int64)
        return j % nx, j // (nx * nz), (j // nx) % nz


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


def axis_coordinates(lo: NDArray[np.float64], hi: NDArray[np.float64],
                     cells: tuple[int, int, int]) -> tuple[NDArray[np.float64], ...]:
    """Cell-centre coordinates along each axis (``points`` is their product).

    Parameters
    ----------
    lo, hi : (3,) float64
        Workspace corners.
    cells : tuple of int
        ``(nx, ny, nz)``.

    Returns
    -------
    xs, ys, zs : (nx,), (ny,), (nz,) float64
        ``lo[a] + (index + 0.5) * pitch[a]``; ``points[i] == (xs[cx], ys[cy], zs[cz])``
        bit for bit.
    """
    lo = np.asarray(lo, np.float64)
    pitch = (np.asarray(hi, np.float64) - lo) / np.asarray(cells, np.float64)
    return tuple(lo[a] + (np.arange(int(cells[a]), dtype=np.float64) + 0.5) * pitch[a]
                 for a in range(3))


def point_coordinates(lo: NDArray[np.float64], hi: NDArray[np.float64],
                      cells: tuple[int, int, int], *,
                      layers: tuple[int, int] | None = None) -> NDArray[np.float64]:
    """Centres of the cells (the paper's ``nodes2``), in point order.

    Parameters
    ----------
    lo, hi : (3,) float64
        Workspace corners.
    cells : tuple of int
        ``(nx, ny, nz)``.
    layers : (int, int), optional
        Only the Y layers ``y0 <= cy < y1`` (a contiguous run of points, ``nx*nz`` a
        layer), bit for bit those rows of the whole array.

    Returns
    -------
    (N, 3) float64
        The centre of gravity of each prism.
    """
    xs, ys, zs = axis_coordinates(lo, hi, cells)
    nx, ny, nz = cells
    y0, y1 = (0, ny) if layers is None else layers
    # Strategy: broadcast each axis' centres into the (ny, nz, nx) point layout (the same
    # arithmetic as lo + (index + 0.5) * pitch per element, without index arrays).
    out = np.empty((y1 - y0, nz, nx, 3))
    out[..., 0] = xs
    out[..., 1] = ys[y0:y1, None, None]
    out[..., 2] = zs[None, :, None]
    return out.reshape(-1, 3)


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


def offsets(connectivity: str) -> list[tuple[int, int, int]]:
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


@nb.njit(cache=True, parallel=True)
def _lattice_table(nx: int, ny: int, nz: int, offs: NDArray[np.int64]) -> NDArray[np.int32]:
    """Rows ``self, offs...`` (in-grid ones only, compacted), 1-based, 0 padded."""
    n = nx * ny * nz
    width = offs.shape[0] + 1
    out = np.empty((n, width), np.int32)
    for i in nb.prange(n):
        cx, cy, cz = cell_of(i, nx, nz)
        out[i, 0] = i + 1
        c = 1
        for k in range(offs.shape[0]):
            tx, ty, tz, inside = neighbour(cx, cy, cz, offs, k, nx, ny, nz)
            if inside:
                out[i, c] = index_of(tx, ty, tz, nx, nz) + 1
                c += 1
        out[i, c:] = 0
    return out


@nb.njit(cache=True)
def _paper_table(nx: int, ny: int, nz: int, plane: NDArray[np.int64]) -> NDArray[np.int32]:
    """Section 2.1.2's rows: self, in-plane neighbours, then 9 columns over the other planes."""
    n = nx * ny * nz
    out = np.empty((n, 9 * nz), np.int32)
    for i in range(n):
        cx, cy, cz = cell_of(i, nx, nz)
        out[i, 0] = i + 1
        c = 1
        for k in range(plane.shape[0]):
            tx, ty = cx + plane[k, 0], cy + plane[k, 1]
            if 0 <= tx < nx and 0 <= ty < ny:
                out[i, c] = index_of(tx, ty, cz, nx, nz) + 1
                c += 1
        for k in range(plane.shape[0] + 1):
            tx, ty = cx, cy
            if k > 0:
                tx, ty = cx + plane[k - 1, 0], cy + plane[k - 1, 1]
            if not (0 <= tx < nx and 0 <= ty < ny):
                continue
            for level in range(nz):
                if level != cz:
                    out[i, c] = index_of(tx, ty, level, nx, nz) + 1
                    c += 1
        out[i, c:] = 0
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
        neighbourhoods with ``1 + 26``, ``1 + 18`` and ``1 + 6`` columns, offsets ordered by
        ``dy``, then ``dz``, then ``dx`` (each -1, 0, 1).

    Returns
    -------
    (N, C) int32
        Row ``i`` holds 1-based point numbers: ``i+1`` first, then the neighbours, padded
        with 0 at the end. Blocked points are not removed (equation (1) counts them).
    """
    if connectivity not in CONNECTIVITIES:
        raise ValueError(f"unknown connectivity {connectivity!r}")
    nx, ny, nz = (int(c) for c in cells)
    # Strategy: one numba pass writes every row already compacted (no (N, slots) staging).
    width = 9 * nz if connectivity == "paper" else 1 + len(offsets(connectivity))
    with threads_for(2.0 * nx * ny * nz * width):
        if connectivity == "paper":
            return _paper_table(nx, ny, nz, np.asarray(_PAPER_PLANE, np.int64))
        return _lattice_table(nx, ny, nz, np.asarray(offsets(connectivity), np.int64))


@nb.njit(cache=True, parallel=True)
def _safety(mov: NDArray[np.int32], obs: NDArray[np.uint8]) -> NDArray[np.float64]:
    n, width = mov.shape
    out = np.empty(n, np.float64)
    for i in nb.prange(n):
        v = 0
        u = 0
        for c in range(1, width):
            j = mov[i, c]
            if j > 0:
                v += 1
                if obs[j - 1] == 0:
                    u += 1
        out[i] = (v - u) / v if v > 0 else 1.0
    return out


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
    with threads_for(2.0 * mov.size):
        return _safety(np.ascontiguousarray(mov, np.int32),
                       np.ascontiguousarray(obs).astype(np.uint8, copy=False))


@nb.njit(cache=True)
def _endpoint_mask(mov: NDArray[np.int32], obs: NDArray[np.uint8]) -> NDArray[np.bool_]:
    n, width = mov.shape
    out = np.empty((n, width), np.bool_)
    for i in range(n):
        out[i, 0] = False
        for c in range(1, width):
            j = mov[i, c]
            out[i, c] = obs[i] == 1 and j > 0 and obs[j - 1] == 1
    return out


def endpoint_mask(mov: NDArray[np.int32], obs: NDArray[np.uint8]) -> NDArray[np.bool_]:
    """Moves whose both ends are free.

    Parameters
    ----------
    mov : (N, C) int32
        The move table.
    obs : (N,) uint8
        1 = free, 0 = obstacle.

    Returns
    -------
    (N, C) bool
        True where the row's point and the column's point are free; column 0 and padding
        False.
    """
    return _endpoint_mask(np.ascontiguousarray(mov, np.int32),
                          np.ascontiguousarray(obs).astype(np.uint8, copy=False))
