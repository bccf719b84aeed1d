"""The movement-point grid: occupancy ``obs``, moves ``mov``/``allowed`` and safety ``S``.

The grid is the paper's pre-processor output (section 2.1) plus one array the paper leaves
implicit: ``allowed``, whether the tool swept along a move touches nothing.
"""

from __future__ import annotations

import hashlib
import io
import json
import time
import zipfile
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from typing import IO, TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from antpath.geometry import lattice
from antpath.geometry.budget import SLAB_CELLS, format_bytes
from antpath.geometry.compact import (
    dense_allowed,
    edge_pairs,
    lattice_safety,
    mask_of_allowed,
    mask_of_endpoints,
    popcount,
)
from antpath.geometry.errors import GeometryError, GridLimitError
from antpath.geometry.lattice import (
    COMPACT_CONNECTIVITIES,
    CONNECTIVITIES,
    LatticeSpec,
    elements,
    endpoint_mask,
    move_table,
    node_coordinates,
    point_coordinates,
    safety_values,
)

if TYPE_CHECKING:
    from antpath.geometry.collision import World
    from antpath.geometry.scene import Scene

__all__ = ["Grid", "build_grid", "grid_from_obs", "load_npz", "make_grid",
           "read_pre_txt", "save_npz", "write_pre_txt"]

NPZ_FORMAT = "antpath-grid/2"
#: Formats :func:`load_npz` reads (``/1`` held the dense tables).
NPZ_FORMATS = ("antpath-grid/1", NPZ_FORMAT)


@dataclass(frozen=True, eq=False)
class Grid:
    """A movement-point grid, all arrays in the paper's point order.

    Only the occupancy and the allowed moves are stored: for the lattice connectivities one
    ``uint32`` of direction bits per cell (:mod:`geometry.compact`); for ``"paper"`` the
    dense ``allowed`` table. ``points``, ``mov``, ``allowed`` and ``S`` are computed on first
    use (bit for bit what the dense grid stored); ``mov`` and ``allowed`` are refused past
    :data:`geometry.lattice.DENSE_MAX_CELLS` cells (``spec.dense``).

    Attributes
    ----------
    workspace_min, workspace_max : (3,) float64
        Corners of the workspace box (bounds of the tool's centre).
    cells : tuple of int
        ``(nx, ny, nz)``, cells along X, Y and Z.
    connectivity : str
        ``"26"``, ``"18"``, ``"6"`` or ``"paper"``.
    obs : (N,) uint8
        1 = free, 0 = obstacle (the paper's meaning).
    moves : (N,) uint32 or None
        Lattice connectivities: bit ``k`` set where the move along direction ``k``
        (:func:`geometry.compact.directions`) is collision-free. None for ``"paper"``.
    table : (N, C) bool or None
        ``"paper"``: the dense ``allowed`` table. None otherwise.
    content_hash : str
        sha256 hex of the inputs the grid was built from.
    stats : dict
        Counts and seconds per stage (not part of the grid's identity).
    points : (N, 3) float64
        Movement points (cell centres), computed.
    mov : (N, C) int32
        1-based point numbers: the point itself first, then its neighbours, 0 padded
        (computed).
    allowed : (N, C) bool
        The move from the row's point to the column's point is collision-free; False for
        column 0 and for padding (computed for the lattice connectivities).
    S : (N,) float64
        Safety values, equation (1) (computed).
    """

    workspace_min: NDArray[np.float64]
    workspace_max: NDArray[np.float64]
    cells: tuple[int, int, int]
    connectivity: str
    obs: NDArray[np.uint8]
    moves: NDArray[np.uint32] | None
    table: NDArray[np.bool_] | None
    content_hash: str
    stats: dict[str, Any] = field(default_factory=dict)

    @property
    def n_points(self) -> int:
        """Number of movement points ``N``."""
        return int(self.obs.shape[0])

    def __repr__(self) -> str:
        """One line: cells, free points, connectivity, pitch, workspace (no arrays)."""
        nx, ny, nz = self.cells
        free = int(np.count_nonzero(self.obs))

        def xyz(v: NDArray[np.float64]) -> str:
            return "(" + ", ".join(f"{float(c):.6g}" for c in v) + ")"

        return (f"Grid({nx} x {ny} x {nz} = {self.n_points:,} cells, {free:,} free, "
                f"connectivity {self.connectivity}, pitch "
                f"{' x '.join(f'{float(p):.6g}' for p in self.pitch)}, workspace "
                f"{xyz(self.workspace_min)}..{xyz(self.workspace_max)}, hash "
                f"{self.content_hash[:12]})")

    @property
    def compact(self) -> bool:
        """True when the moves are bit masks (a lattice connectivity)."""
        return self.moves is not None

    @cached_property
    def spec(self) -> LatticeSpec:
        """The grid's frame: corners, cells and connectivity (:class:`LatticeSpec`)."""
        return LatticeSpec(self.workspace_min, self.workspace_max, self.cells,
                           self.connectivity)

    @property
    def pitch(self) -> NDArray[np.float64]:
        """Cell size along X, Y, Z, ``(3,) float64`` (a copy of ``spec.pitch``)."""
        return self.spec.pitch.copy()

    @property
    def free(self) -> NDArray[np.bool_]:
        """``(N,) bool``, True where the point is free."""
        return self.obs.astype(bool)

    @cached_property
    def points(self) -> NDArray[np.float64]:
        """``(N, 3) float64`` cell centres (computed on first use, 24 bytes a cell)."""
        return point_coordinates(self.workspace_min, self.workspace_max, self.cells)

    def _dense(self, what: str) -> None:
        if not self.spec.dense:
            raise GridLimitError(
                f"the dense {what} table of {self.n_points} cells is not produced past "
                f"{lattice.DENSE_MAX_CELLS} cells; use grid.moves (one bit per direction)",
                field=what)

    @cached_property
    def mov(self) -> NDArray[np.int32]:
        """``(N, C) int32`` the paper's move table (computed; refused past the dense limit)."""
        self._dense("mov")
        return move_table(self.cells, self.connectivity)

    @cached_property
    def allowed(self) -> NDArray[np.bool_]:
        """``(N, C) bool`` the allowed moves in ``mov``'s layout (computed)."""
        if self.table is not None:
            return self.table
        self._dense("allowed")
        assert self.moves is not None
        return dense_allowed(self.cells, self.connectivity, self.moves)

    @cached_property
    def S(self) -> NDArray[np.float64]:  # noqa: N802 (the paper's name)
        """``(N,) float64`` safety values, equation (1) (computed on first use)."""
        if self.moves is not None:
            return lattice_safety(self.cells, self.connectivity, self.obs)
        return safety_values(self.mov, self.obs)

    def locate(self, xyz: NDArray[np.float64]) -> NDArray[np.int64]:
        """``(M,) int64`` point of the cell holding each position: :meth:`LatticeSpec.locate`."""
        return self.spec.locate(xyz)

    def edge_count(self) -> int:
        """Number of allowed directed moves (each undirected edge counts twice)."""
        if self.moves is not None:
            return popcount(self.moves)
        assert self.table is not None
        return int(self.table.sum())

    def nbytes(self) -> int:
        """Bytes held by the grid's stored and computed arrays."""
        total = 0
        for name in ("obs", "moves", "table"):
            a = getattr(self, name)
            total += a.nbytes if a is not None else 0
        for name in ("points", "mov", "allowed", "S"):
            a = self.__dict__.get(name)
            if a is not None and not (name == "allowed" and a is self.table):
                total += a.nbytes
        return total


def _cells3(cells: Any) -> tuple[int, int, int]:
    nx, ny, nz = (int(c) for c in cells)
    return nx, ny, nz


def make_grid(lo: NDArray[np.float64], hi: NDArray[np.float64], cells: Any, connectivity: str,
              obs: NDArray[np.uint8], *, moves: NDArray[np.uint32] | None = None,
              allowed: NDArray[np.bool_] | None = None, content_hash: str = "",
              stats: dict[str, Any] | None = None) -> Grid:
    """A :class:`Grid` from its occupancy and either move masks or a dense ``allowed``.

    Parameters
    ----------
    lo, hi : (3,) float64
        Workspace corners.
    cells : tuple of int
        ``(nx, ny, nz)``.
    connectivity : str
        One of :data:`geometry.lattice.CONNECTIVITIES`.
    obs : (N,) uint8
        1 = free.
    moves : (N,) uint32, optional
        Move masks (lattice connectivities).
    allowed : (N, C) bool, optional
        A dense table; packed into masks for the lattice connectivities.
    content_hash : str, optional
        The grid's identity.
    stats : dict, optional
        Counts and timings.

    Returns
    -------
    Grid
    """
    cells3 = _cells3(cells)
    obs8 = np.ascontiguousarray(obs).astype(np.uint8, copy=False)
    table = None
    if connectivity in COMPACT_CONNECTIVITIES:
        if moves is None:
            assert allowed is not None
            moves = mask_of_allowed(cells3, connectivity, allowed)
        moves = np.ascontiguousarray(moves, np.uint32)
    else:
        assert allowed is not None
        table = np.ascontiguousarray(allowed, np.bool_)
        moves = None
    return Grid(np.asarray(lo, np.float64).copy(), np.asarray(hi, np.float64).copy(), cells3,
                connectivity, obs8, moves, table, content_hash, dict(stats or {}))


def grid_from_obs(lo: NDArray[np.float64], hi: NDArray[np.float64],
                  cells: tuple[int, int, int], connectivity: str,
                  obs: NDArray[np.uint8], *, content_hash: str = "") -> Grid:
    """A pure-lattice grid from a given occupancy.

    No geometry is involved: a move is allowed iff both of its ends are free.

    Parameters
    ----------
    lo, hi : (3,) float64
        Workspace corners.
    cells : tuple of int
        ``(nx, ny, nz)``.
    connectivity : str
        One of :data:`geometry.lattice.CONNECTIVITIES`.
    obs : (N,) uint8 or bool
        1 (True) = free, 0 = obstacle.
    content_hash : str, optional
        Identity to record; by default a hash of the arguments.

    Returns
    -------
    Grid
    """
    if connectivity not in CONNECTIVITIES:
        raise GeometryError(f"unknown connectivity {connectivity!r}", field="connectivity")
    obs8 = np.asarray(obs).astype(np.uint8)
    n = int(np.prod(np.asarray(cells, np.int64)))
    if obs8.shape != (n,):
        raise GeometryError(f"obs must have {n} entries, got {obs8.shape}", field="obs")
    if not content_hash:
        h = hashlib.sha256()
        h.update(json.dumps([list(map(float, lo)), list(map(float, hi)), list(cells),
                             connectivity]).encode())
        h.update(obs8.tobytes())
        content_hash = h.hexdigest()
    if connectivity in COMPACT_CONNECTIVITIES:
        return make_grid(lo, hi, cells, connectivity, obs8,
                         moves=mask_of_endpoints(_cells3(cells), connectivity, obs8),
                         content_hash=content_hash)
    mov = move_table(cells, connectivity)
    return make_grid(lo, hi, cells, connectivity, obs8, allowed=endpoint_mask(mov, obs8),
                     content_hash=content_hash)


#: Called after every slab: (slab index, slab count, Y layers done, Y layers in all).
SlabProgress = Callable[[int, int, int, int], None]


def build_grid(scene: Scene, *, world: World | None = None, slab_cells: int = SLAB_CELLS,
               progress: SlabProgress | None = None) -> Grid:
    """Pre-process a scene into its movement-point grid, one slab of Y layers at a time.

    Parameters
    ----------
    scene : Scene
        The parsed scene.
    world : World, optional
        The scene's collision world, when the caller already has one.
    slab_cells : int, optional
        Cells per slab (whole Y layers, at least one): the occupancy and edge passes see
        one slab plus a layer on each side at a time, so the peak memory is the compact
        grid plus one slab's working set.
    progress : callable, optional
        Called after each slab (see ``SlabProgress``).

    Returns
    -------
    Grid
        ``stats`` holds the counts (cells, free, blocked, edges, checked_segments = undirected
        moves between free points, exact_segments = those the margin bound left to the exact
        tests, counted per slab, slabs), ``meshes`` (per mesh obstacle: triangles, the
        degenerate and duplicate ones loading dropped, cap triangles, shells, binned triangles
        and bin bytes; see :attr:`World.mesh_stats`) and the seconds of each stage (setup,
        occupancy, edges, safety, total).

    Notes
    -----
    Y is the slowest axis of the paper's numbering, so a run of Y layers is a contiguous
    run of points. Every move joins adjacent Y layers at most, so the moves of a slab's
    points are decided with the slab and its two neighbouring layers: the same tests on the
    same numbers as over the whole grid, hence the same bits.
    """
    from antpath.geometry.collision import World

    t0 = time.perf_counter()
    world = world if world is not None else World(scene)
    lo, hi, cells = scene.workspace_min, scene.workspace_max, _cells3(scene.cells)
    conn = scene.connectivity
    nx, ny, nz = cells
    plane = nx * nz
    n = plane * ny
    t1 = time.perf_counter()
    # margins of each part within the longest move (+ slack) speed up the exact edge stage
    pitch = np.asarray(scene.pitch, np.float64)
    levels = max(nz - 1, 1) if conn == "paper" else 1
    band = float(np.linalg.norm(pitch * [1.0, 1.0, levels])) * 1.01 + 4.0 * world.tol
    marks = [np.asarray(getattr(ob, "indices"), np.int64) for ob in scene.obstacles  # noqa: B009
             if getattr(ob, "indices", None) is not None]
    marked = np.unique(np.concatenate(marks)) if marks else np.zeros(0, np.int64)
    obs = np.empty(n, np.uint8)
    moves = np.empty(n, np.uint32) if conn in COMPACT_CONNECTIVITIES else None
    table = None if conn in COMPACT_CONNECTIVITIES else np.empty((n, 9 * nz), np.bool_)
    layers = max(1, int(slab_cells) // max(plane, 1))
    starts = list(range(0, ny, layers))
    t_occ = t_edges = 0.0
    exact = 0
    for s, y0 in enumerate(starts):
        y1 = min(ny, y0 + layers)
        h0, h1 = max(0, y0 - 1), min(ny, y1 + 1)
        ta = time.perf_counter()
        pts = point_coordinates(lo, hi, cells, layers=(h0, h1))
        blocked, margin, bands = world.blocked_margins(pts, band=band)
        if marked.size:
            sel = marked[(marked >= h0 * plane) & (marked < h1 * plane)]
            blocked[sel - h0 * plane] = True
        core = slice((y0 - h0) * plane, (y1 - h0) * plane)
        obs[y0 * plane:y1 * plane] = ~blocked[core]
        tb = time.perf_counter()
        local = (nx, h1 - h0, nz)
        mov = move_table(local, conn)
        # Each undirected move is checked once (lower point first) and mirrored to its twin.
        allowed, _, ex = world.move_validity(pts, mov, blocked, margin, bands)
        exact += ex
        del margin, bands, mov
        if moves is not None:
            moves[y0 * plane:y1 * plane] = mask_of_allowed(
                local, conn, allowed, row0=core.start, rows=core.stop - core.start)
        else:
            assert table is not None
            table[y0 * plane:y1 * plane] = allowed[core]
        del allowed, pts, blocked
        tc = time.perf_counter()
        t_occ += tb - ta
        t_edges += tc - tb
        if progress is not None:
            progress(s, len(starts), y1, ny)
    t3 = time.perf_counter()
    grid = make_grid(lo, hi, cells, conn, obs, moves=moves, allowed=table,
                     content_hash=scene.content_hash)
    _ = grid.S
    t4 = time.perf_counter()
    free = int(obs.sum())
    pairs = edge_pairs(cells, conn, obs) if conn in COMPACT_CONNECTIVITIES else int(
        np.count_nonzero(endpoint_mask(grid.mov, obs))) // 2
    grid.stats.update({
        "cells": n, "free": free, "blocked": n - free, "edges": grid.edge_count() // 2,
        "checked_segments": pairs, "exact_segments": exact, "slabs": len(starts),
        "meshes": [dict(m) for m in getattr(world, "mesh_stats", [])],
        "seconds": {"setup": t1 - t0, "occupancy": t_occ, "edges": t_edges,
                    "safety": t4 - t3, "total": t4 - t0},
    })
    return grid


# ----------------------------------------------------------------------------- npz


def save_npz(grid: Grid, file: IO[bytes]) -> None:
    """Write the grid as a compressed ``.npz`` to a binary file object.

    Parameters
    ----------
    grid : Grid
        The grid.
    file : binary file object
        Where to write. Format ``antpath-grid/2``: ``obs`` bit-packed (``np.packbits``),
        ``moves`` (the ``uint32`` direction masks) or, for ``"paper"``, ``table`` (the dense
        ``allowed``, bit-packed), the workspace corners and a JSON ``meta`` (format, cells,
        connectivity, hash, ``n``). Coordinates, ``mov`` and ``S`` are not stored: they are
        computed again, bit for bit.
    """
    meta = {"format": NPZ_FORMAT, "cells": list(grid.cells), "connectivity": grid.connectivity,
            "content_hash": grid.content_hash, "n": grid.n_points}
    arrays: dict[str, NDArray[Any]] = {"obs": np.packbits(grid.obs.astype(bool))}
    if grid.moves is not None:
        arrays["moves"] = grid.moves
    else:
        assert grid.table is not None
        arrays["table"] = np.packbits(grid.table)
        meta["table_shape"] = list(grid.table.shape)
    arrays.update(workspace_min=grid.workspace_min, workspace_max=grid.workspace_max,
                  meta=np.frombuffer(json.dumps(meta).encode(), np.uint8))
    np.savez_compressed(file, **arrays)  # type: ignore[arg-type]


def load_npz(file: IO[bytes]) -> Grid:
    """Read a grid written by :func:`save_npz` (format ``/2``, or the dense ``/1``).

    Parameters
    ----------
    file : binary file object
        The archive.

    Returns
    -------
    Grid
        Equal array by array to the saved one.
    """
    try:
        with np.load(file, allow_pickle=False) as z:
            meta = json.loads(bytes(z["meta"]).decode())
            fmt = meta.get("format")
            if fmt not in NPZ_FORMATS:
                raise GeometryError(f"not an antpath grid (format {fmt!r})", field="npz")
            lo = z["workspace_min"].astype(np.float64)
            hi = z["workspace_max"].astype(np.float64)
            cells, conn = _cells3(meta["cells"]), str(meta["connectivity"])
            if conn not in CONNECTIVITIES:
                raise GeometryError(f"unknown connectivity {conn!r}", field="npz")
            n = cells[0] * cells[1] * cells[2]
            moves = allowed = None
            if fmt == "antpath-grid/1":
                obs = z["obs"].astype(np.uint8)
                allowed = z["allowed"].astype(bool)
            else:
                obs = np.unpackbits(z["obs"], count=n).astype(np.uint8)
                if conn in COMPACT_CONNECTIVITIES:
                    moves = z["moves"].astype(np.uint32)
                else:
                    shape = tuple(int(v) for v in meta["table_shape"])
                    allowed = np.unpackbits(z["table"], count=int(np.prod(shape))).astype(
                        bool).reshape(shape)
    except (KeyError, ValueError, OSError, EOFError, zipfile.BadZipFile) as exc:
        if isinstance(exc, GeometryError):
            raise
        raise GeometryError(f"unreadable grid file: {exc}", field="npz") from exc
    if obs.shape != (n,) or (moves is not None and moves.shape != (n,)) or (
            allowed is not None and allowed.shape[0] != n):
        raise GeometryError(f"grid arrays do not match {n} cells", field="npz")
    return make_grid(lo, hi, cells, conn, obs, moves=moves, allowed=allowed,
                     content_hash=str(meta["content_hash"]))


# ----------------------------------------------------------------------------- txt


def _write_matrix(out: IO[str], name: str, rows: NDArray[Any], fmt: str) -> None:
    out.write(f"{name} {rows.shape[0]} {rows.shape[1]}\n")
    np.savetxt(out, rows, fmt=fmt)


def _write_numbered(out: IO[str], name: str, values: NDArray[np.float64]) -> None:
    """Write a section of numbered float rows ``i v1 v2 ...``.

    Each float in its shortest form that reads back to the same float64 (``0.3``, not
    ``0.29999999999999999``).
    """
    n, k = values.shape
    out.write(f"{name} {n} {k + 1}\n")
    for start in range(0, n, 65536):  # Python's repr is the shortest round-trip form
        rows = values[start:start + 65536].tolist()
        out.write("".join(f"{start + i + 1} {' '.join(map(repr, row))}\n"
                          for i, row in enumerate(rows)))


def write_pre_txt(grid: Grid, file: IO[str]) -> None:
    """Write the paper's pre-processor txt file (section 2.1.5).

    Parameters
    ----------
    grid : Grid
        The grid.
    file : text file object
        Where to write. Sections, each a header line ``name rows columns`` followed by the
        rows: ``nodes`` (number, x, y, z), ``elements`` (number, node, node), ``nodes2``
        (number, x, y, z), ``obs`` (number, 0/1), ``znodes`` (the node count along Z),
        ``mov``, ``S`` (number, value); then antpath's additions ``allowed`` (0/1 per
        ``mov`` entry) and ``meta`` (one JSON line: workspace, cells, connectivity, hash).
        Floats are written in their shortest form that reads back exactly (Python's
        ``repr``: ``0.3``, not ``0.29999999999999999``), so the file round-trips.

    Raises
    ------
    GridLimitError
        The grid has more than :data:`geometry.lattice.DENSE_MAX_CELLS` cells (the file
        would hold about 400 bytes a cell; nothing is written).
    """
    if not grid.spec.dense:
        raise GridLimitError(
            f"the pre-processor txt of {grid.n_points} cells (about "
            f"{format_bytes(400.0 * grid.n_points)}) is not written past {lattice.DENSE_MAX_CELLS} "
            f"cells; save the grid as .npz instead", field="txt")
    nodes = node_coordinates(grid.workspace_min, grid.workspace_max, grid.cells)
    _write_numbered(file, "nodes", np.asarray(nodes, np.float64))
    el = elements(grid.cells)
    _write_matrix(file, "elements", np.hstack([np.arange(1, el.shape[0] + 1)[:, None], el]),
                  "%d")
    pnum = np.arange(1, grid.n_points + 1)
    _write_numbered(file, "nodes2", np.asarray(grid.points, np.float64))
    _write_matrix(file, "obs", np.stack([pnum, grid.obs.astype(np.int64)], axis=1), "%d")
    file.write(f"znodes 1 1\n{grid.cells[2] + 1}\n")
    _write_matrix(file, "mov", grid.mov, "%d")
    _write_numbered(file, "S", np.asarray(grid.S, np.float64)[:, None])
    _write_matrix(file, "allowed", grid.allowed.astype(np.uint8), "%d")
    meta = {"workspace_min": grid.workspace_min.tolist(),
            "workspace_max": grid.workspace_max.tolist(), "cells": list(grid.cells),
            "connectivity": grid.connectivity, "content_hash": grid.content_hash}
    file.write("meta 1 1\n" + json.dumps(meta) + "\n")


def read_pre_txt(file: IO[str]) -> Grid:
    """Read a file written by :func:`write_pre_txt`.

    Parameters
    ----------
    file : text file object
        The txt file.

    Returns
    -------
    Grid
        Equal array by array to the written one.
    """
    sections: dict[str, list[str]] = {}
    lines = iter(file)
    for header in lines:
        if not header.strip():
            continue
        parts = header.split()
        if len(parts) != 3 or not parts[1].isdigit():
            raise GeometryError(f"malformed section header {header.strip()[:60]!r}",
                                field="pre.txt")
        name, nrows = parts[0], int(parts[1])
        body = [next(lines, "") for _ in range(nrows)]
        sections[name] = body
    missing = {"nodes2", "obs", "mov", "S", "allowed", "meta"} - sections.keys()
    if missing:
        raise GeometryError(f"missing sections {sorted(missing)}", field="pre.txt")

    def matrix(name: str, dtype: type) -> NDArray[Any]:
        rows = sections[name]
        try:
            arr: NDArray[Any] = np.loadtxt(io.StringIO("".join(rows)), dtype=dtype, ndmin=2)
        except ValueError as exc:
            raise GeometryError(f"section {name}: {exc}", field="pre.txt") from exc
        if arr.shape[0] != len(rows):
            raise GeometryError(f"section {name} is truncated", field="pre.txt")
        return arr

    try:
        meta = json.loads(sections["meta"][0])
    except ValueError as exc:
        raise GeometryError("section meta is not JSON", field="pre.txt") from exc
    cells = _cells3(meta["cells"])
    conn = str(meta["connectivity"])
    if conn not in CONNECTIVITIES:
        raise GeometryError(f"unknown connectivity {conn!r}", field="pre.txt")
    mov = matrix("mov", np.int64).astype(np.int32)
    if not np.array_equal(mov, move_table(cells, conn)):
        raise GeometryError(f"section mov is not the {conn} move table of {list(cells)} cells",
                            field="pre.txt")
    return make_grid(np.asarray(meta["workspace_min"], np.float64),
                     np.asarray(meta["workspace_max"], np.float64), cells, conn,
                     matrix("obs", np.int64)[:, 1].astype(np.uint8),
                     allowed=matrix("allowed", np.int64).astype(bool).reshape(mov.shape),
                     content_hash=str(meta["content_hash"]))
