"""The move graph the solvers walk on, built once per plan from the grid's arrays (or bits)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numba
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from antpath.aco.lattice import MoveBits, move_bits
from antpath.geometry.lattice import cell_of, index_of, move_length

if TYPE_CHECKING:
    from antpath.geometry.grid import Grid

__all__ = ["MoveGraph", "MovePatterns", "bits_patterns", "move_graph", "path_length"]


class MoveGraph:
    """The free moves of a grid, as the solvers walk them.

    On a compact grid (connectivity 26, 18 or 6) the graph is its :class:`MoveBits`
    (one ``uint32`` of direction bits a point); ``patterns`` are derived from those bits
    directly, and ``nbr``, ``step`` and ``csr`` are built only when asked for (and refused
    past :data:`geometry.lattice.DENSE_MAX_CELLS`, ``bits.spec.dense`` False; the searches
    then run on the implicit lattice, see :func:`aco.search.search_backend`). On a
    ``"paper"`` grid ``nbr``/``step`` are built at once.

    Parameters
    ----------
    points, free, S, nbr, step, csr, symmetric
        The attributes below (``nbr``, ``step``, ``csr`` optional when ``bits`` is given:
        built from it on first use).
    bits : MoveBits, optional
        The kept moves as direction bits (compact grids).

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
    bits : MoveBits or None
        The direction bits and the grid's frame (compact grids).
    """

    def __init__(self, points: NDArray[np.float64], free: NDArray[np.bool_],
                 S: NDArray[np.float64], nbr: NDArray[np.int32] | None = None,  # noqa: N803
                 step: NDArray[np.float64] | None = None, csr: sp.csr_array | None = None,
                 symmetric: bool = True, bits: MoveBits | None = None) -> None:
        if bits is None and (nbr is None or step is None) and csr is None:
            raise ValueError("a MoveGraph needs (nbr, step), a csr or move bits")
        self.points = points
        self.free = free
        self.S = S
        self.symmetric = bool(symmetric)
        self.bits = bits
        self._nbr = nbr
        self._step = step
        self._csr = csr

    @property
    def n_points(self) -> int:
        """Number of movement points ``N``."""
        return int(self.free.shape[0])

    def _tables(self) -> tuple[NDArray[np.int32], NDArray[np.float64]]:
        if self._nbr is not None and self._step is not None:
            return self._nbr, self._step
        if self.bits is None:
            raise ValueError("this MoveGraph has no neighbour tables")
        self._refuse_past_dense("dense neighbour tables")
        self._nbr, self._step = _bits_tables(self.bits, self.patterns.off.shape[1])
        return self._nbr, self._step

    def _refuse_past_dense(self, what: str) -> None:
        if self.bits is not None and not self.bits.spec.dense:
            from antpath.geometry import lattice

            raise ValueError(f"the {what} of {self.n_points} points are not built past "
                             f"{lattice.DENSE_MAX_CELLS}; use graph.patterns or "
                             "aco.search.search_backend")

    @property
    def nbr(self) -> NDArray[np.int32]:
        """``(N, D) int32`` neighbour table (built on first use on compact grids)."""
        return self._tables()[0]

    @property
    def step(self) -> NDArray[np.float64]:
        """``(N, D) float64`` move lengths (built on first use on compact grids)."""
        return self._tables()[1]

    @property
    def csr(self) -> sp.csr_array:
        """The moves as a ``(N, N)`` CSR matrix (built on first use)."""
        if self._csr is not None:
            return self._csr
        n = self.n_points
        if self._nbr is None and self.bits is not None:
            self._refuse_past_dense("CSR graph")
            indptr, indices, data = _bits_csr(self.bits)
        else:
            nbr, step = self._tables()
            counts = (nbr >= 0).sum(axis=1)
            indptr = np.zeros(n + 1, np.int64)
            np.cumsum(counts, out=indptr[1:])
            keep = nbr >= 0
            indices, data = nbr[keep].astype(np.int32), step[keep]
        self._csr = sp.csr_array((data, indices, indptr), shape=(n, n))
        return self._csr

    @cached_property
    def patterns(self) -> MovePatterns:
        """The rows of ``(nbr, step)`` as shared move patterns (built on first use)."""
        if self._nbr is None and self.bits is not None:
            return bits_patterns(self.bits)
        return move_patterns(*self._tables())


@dataclass(frozen=True, eq=False)
class MovePatterns:
    """The move rows of a :class:`MoveGraph`, deduplicated.

    Point ``i`` has the moves ``i + off[pat[i], k]`` of lengths ``step[pat[i], k]`` for
    ``k < size[pat[i]]``, in the order of ``nbr[i]`` (bit-identical to ``nbr[i]``, ``step[i]``).

    On a lattice almost every row is one of a few dozen patterns (interior, faces, edges,
    obstacle surfaces), so the ant kernel reads a small table that stays in cache instead of
    a full row of neighbours and lengths per step.

    Attributes
    ----------
    pat : (N,) int32
        Pattern of each point.
    size : (P,) int32
        Number of moves of each pattern.
    off : (P, D) int32
        Target minus source of each move (0 on padding).
    step : (P, D) float64
        Length of each move (``inf`` on padding).
    rep : (P,) int64
        A point with that pattern.
    lengths : (L,) float64
        The distinct move lengths (``inf`` included when there is padding).
    move : (P, D, 2) int32
        ``(off, c)`` per move, ``c`` the index of its length in ``lengths``: the kernel's
        compact form (8 bytes a move; ``step[p, k] == lengths[move[p, k, 1]]``).
    """

    pat: NDArray[np.int32]
    size: NDArray[np.int32]
    off: NDArray[np.int32]
    step: NDArray[np.float64]
    rep: NDArray[np.int64]
    lengths: NDArray[np.float64]
    move: NDArray[np.int32]

    @property
    def n_patterns(self) -> int:
        """Number of distinct patterns ``P``."""
        return int(self.size.shape[0])


def move_graph(grid: Grid) -> MoveGraph:
    """Build the :class:`MoveGraph` of a grid.

    Parameters
    ----------
    grid : Grid
        Uses ``points``, ``obs``, ``S`` and ``moves`` (compact grids) or ``mov`` and
        ``allowed``.

    Returns
    -------
    MoveGraph
    """
    free = np.asarray(grid.obs) == 1
    S = np.asarray(grid.S, np.float64)
    if getattr(grid, "moves", None) is not None:
        bits = move_bits(grid)
        return MoveGraph(grid.points, free, S, symmetric=bool(_bits_symmetric(bits)),
                         bits=bits)
    points = np.ascontiguousarray(grid.points, np.float64)
    mov = np.ascontiguousarray(grid.mov, np.int32)
    allowed = np.ascontiguousarray(grid.allowed, np.bool_)
    counts = _count(mov, allowed, free)
    width = max(int(counts.max(initial=0)), 1)
    nbr, step = _compact(mov, allowed, free, points, width)
    symmetric = bool(_symmetric(nbr, step))
    return MoveGraph(points, free, S, nbr, step, None, symmetric)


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
             points: NDArray[np.float64], width: int
             ) -> tuple[NDArray[np.int32], NDArray[np.float64]]:  # pragma: no cover
    """The kept moves as padded tables ``(nbr, step)``."""
    n, c = mov.shape
    nbr = np.full((n, width), -1, np.int32)
    step = np.full((n, width), np.inf)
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
                m += 1
    return nbr, step


# ------------------------------------------------------------ compact graphs (move bits)


def _axis_classes(c: NDArray[np.float64]) -> NDArray[np.int64]:
    """Class of each index along an axis.

    Equal classes have bit-equal coordinate differences to both neighbours, so equal move
    lengths.
    """
    n = c.size
    left = np.full(n, -1, np.int64)
    right = np.full(n, -1, np.int64)
    if n > 1:
        left[1:] = (c[:-1] - c[1:]).view(np.int64)
        right[:-1] = (c[1:] - c[:-1]).view(np.int64)
    _, inv = np.unique(np.stack([left, right], 1), axis=0, return_inverse=True)
    return inv.reshape(n).astype(np.int64)


def bits_patterns(lat: MoveBits) -> MovePatterns:
    """:class:`MovePatterns` straight from the direction bits (no ``(N, D)`` table).

    A point's moves are fixed by its kept bits and by its coordinates' differences to its
    neighbours along each axis (the classes of :func:`_axis_classes`), so points with equal
    ``(bits, classes)`` share a pattern; each pattern's moves and lengths are computed at
    one representative, as the move graph computes them.
    """
    nx, ny, nz = lat.cells
    cls = [_axis_classes(a) for a in (lat.xs, lat.ys, lat.zs)]
    nd = int(lat.offs.shape[0])
    bits = [max(int(k.max(initial=0)).bit_length(), 1) for k in cls]
    if nd + sum(bits) > 63:
        raise ValueError("too many coordinate classes for a 64-bit pattern key")
    key = _pattern_keys(nx, ny, nz, lat.kept, cls[0], cls[1], cls[2], nd, bits[0], bits[1])
    _, first, inv = np.unique(key, return_index=True, return_inverse=True)
    del key
    rep = first.astype(np.int64)
    pat = inv.reshape(-1).astype(np.int32)
    del inv
    sizes = _popcounts(lat.kept[rep])
    width = max(int(sizes.max(initial=0)), 1)
    off, pstep = _pattern_rows(nx, ny, nz, lat.offs, lat.kept, lat.xs, lat.ys, lat.zs, rep,
                               width)
    lengths, lcls = np.unique(pstep, return_inverse=True)
    move = np.ascontiguousarray(np.stack([off, lcls.reshape(pstep.shape).astype(np.int32)],
                                         -1))
    return MovePatterns(pat, sizes.astype(np.int32), off, pstep, rep, lengths, move)


@numba.njit(cache=True, parallel=True)
def _pattern_keys(nx: int, ny: int, nz: int, kept: NDArray[np.uint32], cx_: NDArray[np.int64],
                  cy_: NDArray[np.int64], cz_: NDArray[np.int64], nd: int, bx: int,
                  by: int) -> NDArray[np.int64]:  # pragma: no cover
    n = nx * ny * nz
    out = np.empty(n, np.int64)
    for i in numba.prange(n):
        cx, cy, cz = cell_of(i, nx, nz)
        out[i] = (np.int64(kept[i]) | (cx_[cx] << nd) | (cy_[cy] << (nd + bx))
                  | (cz_[cz] << (nd + bx + by)))
    return out


@numba.njit(cache=True)
def _popcounts(m: NDArray[np.uint32]) -> NDArray[np.int64]:  # pragma: no cover
    out = np.zeros(m.size, np.int64)
    for i in range(m.size):
        v = m[i]
        while v:
            v &= v - np.uint32(1)
            out[i] += 1
    return out


@numba.njit(cache=True)
def _pattern_rows(nx: int, ny: int, nz: int, offs: NDArray[np.int64], kept: NDArray[np.uint32],
                  xs: NDArray[np.float64], ys: NDArray[np.float64], zs: NDArray[np.float64],
                  rep: NDArray[np.int64], width: int
                  ) -> tuple[NDArray[np.int32], NDArray[np.float64]]:  # pragma: no cover
    p = rep.size
    off = np.zeros((p, width), np.int32)
    step = np.full((p, width), np.inf)
    for r in range(p):
        i = rep[r]
        cx, cy, cz = cell_of(i, nx, nz)
        m = 0
        for k in range(offs.shape[0]):
            if (kept[i] >> np.uint32(k)) & np.uint32(1):
                tx, ty, tz = cx + offs[k, 0], cy + offs[k, 1], cz + offs[k, 2]
                off[r, m] = index_of(offs[k, 0], offs[k, 1], offs[k, 2], nx, nz)
                step[r, m] = move_length(xs, ys, zs, cx, cy, cz, tx, ty, tz)
                m += 1
    return off, step


def _bits_tables(lat: MoveBits, width: int
                    ) -> tuple[NDArray[np.int32], NDArray[np.float64]]:
    nx, ny, nz = lat.cells
    return _bits_dense(nx, ny, nz, lat.offs, lat.kept, lat.xs, lat.ys, lat.zs, width)


@numba.njit(cache=True)
def _bits_dense(nx: int, ny: int, nz: int, offs: NDArray[np.int64],
                   kept: NDArray[np.uint32], xs: NDArray[np.float64], ys: NDArray[np.float64],
                   zs: NDArray[np.float64], width: int
                   ) -> tuple[NDArray[np.int32], NDArray[np.float64]]:  # pragma: no cover
    n = nx * ny * nz
    nbr = np.full((n, width), -1, np.int32)
    step = np.full((n, width), np.inf)
    for i in range(n):
        cx, cy, cz = cell_of(i, nx, nz)
        m = 0
        for k in range(offs.shape[0]):
            if (kept[i] >> np.uint32(k)) & np.uint32(1):
                tx, ty, tz = cx + offs[k, 0], cy + offs[k, 1], cz + offs[k, 2]
                nbr[i, m] = index_of(tx, ty, tz, nx, nz)
                step[i, m] = move_length(xs, ys, zs, cx, cy, cz, tx, ty, tz)
                m += 1
    return nbr, step


def _bits_csr(lat: MoveBits) -> tuple[NDArray[np.int64], NDArray[np.int32],
                                             NDArray[np.float64]]:
    counts = _popcounts(lat.kept)
    indptr = np.zeros(lat.n_points + 1, np.int64)
    np.cumsum(counts, out=indptr[1:])
    nx, ny, nz = lat.cells
    indices, data = _bits_csr_fill(nx, ny, nz, lat.offs, lat.kept, lat.xs, lat.ys, lat.zs,
                                      indptr)
    return indptr, indices, data


@numba.njit(cache=True)
def _bits_csr_fill(nx: int, ny: int, nz: int, offs: NDArray[np.int64],
                      kept: NDArray[np.uint32], xs: NDArray[np.float64],
                      ys: NDArray[np.float64], zs: NDArray[np.float64],
                      indptr: NDArray[np.int64]
                      ) -> tuple[NDArray[np.int32], NDArray[np.float64]]:  # pragma: no cover
    n = nx * ny * nz
    indices = np.empty(indptr[n], np.int32)
    data = np.empty(indptr[n], np.float64)
    for i in range(n):
        cx, cy, cz = cell_of(i, nx, nz)
        w = indptr[i]
        for k in range(offs.shape[0]):
            if (kept[i] >> np.uint32(k)) & np.uint32(1):
                tx, ty, tz = cx + offs[k, 0], cy + offs[k, 1], cz + offs[k, 2]
                indices[w] = index_of(tx, ty, tz, nx, nz)
                data[w] = move_length(xs, ys, zs, cx, cy, cz, tx, ty, tz)
                w += 1
    return indices, data


def _bits_symmetric(lat: MoveBits) -> bool:
    nx, ny, nz = lat.cells
    return bool(_lat_sym(nx, ny, nz, lat.offs, lat.opp, lat.kept))


@numba.njit(cache=True)
def _lat_sym(nx: int, ny: int, nz: int, offs: NDArray[np.int64], opp: NDArray[np.int64],
             kept: NDArray[np.uint32]) -> bool:  # pragma: no cover
    """Every kept move has its kept reverse (lengths are equal bit for bit by symmetry)."""
    for i in range(nx * ny * nz):
        m = kept[i]
        if m == 0:
            continue
        cx, cy, cz = cell_of(i, nx, nz)
        for k in range(offs.shape[0]):
            if (m >> np.uint32(k)) & np.uint32(1):
                j = index_of(cx + offs[k, 0], cy + offs[k, 1], cz + offs[k, 2], nx, nz)
                if not (kept[j] >> np.uint32(opp[k])) & np.uint32(1):
                    return False
    return True


def move_patterns(nbr: NDArray[np.int32], step: NDArray[np.float64]) -> MovePatterns:
    """Deduplicate the rows of ``(nbr - i, step)`` exactly (see :class:`MovePatterns`)."""
    n, w = nbr.shape
    bits = step.view(np.int64)
    _, first, inv = np.unique(_row_hash(nbr, bits), return_index=True, return_inverse=True)
    rep: NDArray[np.int64] = first.astype(np.int64)
    pat: NDArray[np.int32] = inv.reshape(n).astype(np.int32)
    if not _rows_match(nbr, bits, rep, pat):  # a 64-bit hash collision: sort the rows
        key = np.concatenate([np.where(nbr >= 0, nbr - np.arange(n)[:, None], 0), bits], 1)
        _, first, inv = np.unique(key, axis=0, return_index=True, return_inverse=True)
        rep = first.astype(np.int64)
        pat = inv.reshape(n).astype(np.int32)
    rows = nbr[rep]
    size = (rows >= 0).sum(axis=1).astype(np.int32)
    off = np.where(rows >= 0, rows - rep[:, None], 0).astype(np.int32)
    pstep = np.ascontiguousarray(step[rep])
    lengths, cls = np.unique(pstep, return_inverse=True)
    move = np.ascontiguousarray(np.stack([off, cls.reshape(pstep.shape).astype(np.int32)], -1))
    return MovePatterns(pat, size, off, pstep, rep, lengths, move)


@numba.njit(cache=True)
def _row_hash(nbr: NDArray[np.int32], bits: NDArray[np.int64]
              ) -> NDArray[np.uint64]:  # pragma: no cover
    """64-bit hash of each row ``(nbr - i (0 on padding), bits of step)``."""
    n, w = nbr.shape
    out = np.empty(n, np.uint64)
    prime = np.uint64(1099511628211)
    s29 = np.uint64(29)
    for i in range(n):
        h = np.uint64(14695981039346656037)
        for k in range(w):
            j = nbr[i, k]
            h = (h ^ np.uint64(j - i if j >= 0 else 0)) * prime
            h ^= h >> s29
            h = (h ^ np.uint64(bits[i, k])) * prime
            h ^= h >> s29
        out[i] = h
    return out


@numba.njit(cache=True)
def _rows_match(nbr: NDArray[np.int32], bits: NDArray[np.int64], rep: NDArray[np.int64],
                inv: NDArray[np.int32]) -> bool:  # pragma: no cover
    """Every row equals the representative row of its hash."""
    n, w = nbr.shape
    for i in range(n):
        r = rep[inv[i]]
        for k in range(w):
            a = nbr[i, k]
            b = nbr[r, k]
            if (a >= 0) != (b >= 0) or (a >= 0 and a - i != b - r) or bits[i, k] != bits[r, k]:
                return False
    return True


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
