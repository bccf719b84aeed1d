"""The memory budget of a grid: what building and planning on ``nx*ny*nz`` cells needs.

The old fixed cap (8 M cells) is replaced by an estimate in bytes checked against a budget
the user sets (``max_memory`` of :func:`geometry.scene.parse_scene`, ``--max-memory`` on the
CLI, ``create_app(max_memory=...)`` for the server).
"""

from __future__ import annotations

import re

from antpath.geometry.errors import GridLimitError
from antpath.geometry.lattice import DENSE_MAX_CELLS

__all__ = ["DEFAULT_MAX_MEMORY", "SLAB_CELLS", "check_budget", "format_bytes", "grid_memory",
           "parse_bytes"]

#: Default budget: 8 GiB.
DEFAULT_MAX_MEMORY = 8 * 2**30
#: Cells per slab of the occupancy and edge passes (whole Y layers, at least one).
SLAB_CELLS = 2_000_000
# Bytes per cell, measured on bench.scenes.workcell (docs/benchmarks.md, "fine grids"):
# the compact grid (obs + moves), the slab passes (points, margins, bands, the slab's move
# table and states), and planning (coordinates, S, pheromone + heuristic, patterns, one
# cost-to-go field; the CSR graph up to 8 M points).
_GRID = 5
_SLAB = 260
_PLAN = 130
_CSR = 650


def grid_memory(cells: tuple[int, int, int], connectivity: str, *,
                slab_cells: int = SLAB_CELLS) -> dict[str, int]:
    """Estimated bytes of a grid.

    Parameters
    ----------
    cells : tuple of int
        ``(nx, ny, nz)``.
    connectivity : str
        ``"paper"`` keeps dense tables of ``9*nz`` moves a point.
    slab_cells : int, optional
        Cells per slab of the build.

    Returns
    -------
    dict
        ``grid`` (the built grid), ``build`` (peak while building), ``plan`` (peak while
        planning on it), ``need`` (the larger of the two).
    """
    nx, ny, nz = (int(c) for c in cells)
    n = nx * ny * nz
    if connectivity == "paper":
        width = 9 * nz
        grid = n * (1 + 5 * width + 8 + 24)
        build = grid + n * (14 * width + 200)
        plan = grid + n * (12 * width + _PLAN)
    else:
        plane = nx * nz
        layers = max(1, slab_cells // max(plane, 1))
        slab = min(ny, layers + 2) * plane
        grid = n * _GRID
        build = grid + slab * _SLAB
        # up to 8 M points the planner keeps scipy's Dijkstra on a CSR graph (and its
        # transpose): 26 moves x 12 bytes, twice
        plan = grid + n * (_PLAN + (_CSR if n <= DENSE_MAX_CELLS else 0))
    return {"grid": grid, "build": build, "plan": plan, "need": max(build, plan)}


def format_bytes(n: float) -> str:
    """``n`` bytes as a short human string (``"1.5 GiB"``)."""
    for unit, size in (("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if abs(n) >= size:
            return f"{n / size:.3g} {unit}"
    return f"{int(n)} B"


_UNITS = {"": 1, "b": 1, "k": 2**10, "kb": 2**10, "kib": 2**10, "m": 2**20, "mb": 2**20,
          "mib": 2**20, "g": 2**30, "gb": 2**30, "gib": 2**30, "t": 2**40, "tb": 2**40,
          "tib": 2**40}


def parse_bytes(text: str | int, *, field: str = "max_memory") -> int:
    """Parse a size such as ``"8G"``, ``"512MiB"`` or ``1073741824`` (binary units).

    Parameters
    ----------
    text : str or int
        The size.
    field : str, optional
        Field named in the error.

    Returns
    -------
    int
        Bytes (> 0).

    Raises
    ------
    GridLimitError
        Not a positive size.
    """
    if isinstance(text, int) and not isinstance(text, bool):
        value = float(text)
    else:
        m = re.fullmatch(r"\s*([0-9]*\.?[0-9]+)\s*([A-Za-z]*)\s*", str(text))
        if m is None or m.group(2).lower() not in _UNITS:
            raise GridLimitError(f"not a size: {text!r} (e.g. 8G, 512M, 1073741824)",
                                 field=field)
        value = float(m.group(1)) * _UNITS[m.group(2).lower()]
    if not value >= 1:
        raise GridLimitError(f"must be a positive size, got {text!r}", field=field)
    return int(value)


def check_budget(cells: tuple[int, int, int], connectivity: str, max_memory: int, *,
                 field: str = "cells", use: str = "plan") -> dict[str, int]:
    """Raise when the grid would need more than ``max_memory`` bytes.

    Parameters
    ----------
    cells : tuple of int
        ``(nx, ny, nz)``.
    connectivity : str
        The connectivity.
    max_memory : int
        The budget in bytes.
    field : str, optional
        Field named in the error (``"cells"`` or ``"pitch"``).
    use : {"plan", "build"}, optional
        ``"plan"``: the grid must fit to be built and planned on; ``"build"``: to be built
        (``antpath grid``).

    Returns
    -------
    dict
        :func:`grid_memory` of the grid.

    Raises
    ------
    GridLimitError
        Over budget; the message says what the grid would need.
    """
    est = grid_memory(cells, connectivity)
    need = est["need"] if use == "plan" else est["build"]
    if need > max_memory:
        nx, ny, nz = cells
        raise GridLimitError(
            f"{nx}x{ny}x{nz} = {nx * ny * nz} cells would need about "
            f"{format_bytes(need)} ({format_bytes(est['build'])} to build, "
            f"{format_bytes(est['plan'])} to plan on), over the memory budget of "
            f"{format_bytes(max_memory)} (raise it with max_memory / --max-memory, or use "
            f"a coarser pitch)", field=field)
    return est
