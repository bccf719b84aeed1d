"""TSPLIB 95 instances: a tolerant reader and the distances exactly as TSPLIB defines them.

Read: ``KEYWORD: value`` or ``KEYWORD value`` lines in any case and spacing, then
``NODE_COORD_SECTION`` (``id x y [z]``) or ``EDGE_WEIGHT_SECTION`` (numbers in any line
breaking), ``EOF`` optional. A file of bare ``id x y`` lines (no header) is read as EUC_2D.
Anything else is refused with one line naming the line it stopped at.

Distances (integers): ``nint(x) = floor(x + 0.5)``; EUC_2D/EUC_3D ``nint(euclid)``,
CEIL_2D ``ceil(euclid)``, MAN_2D ``nint(|dx| + |dy|)``, MAX_2D ``max(nint |dx|, nint |dy|)``,
ATT ``r = sqrt((dx^2 + dy^2) / 10)``, ``t = nint(r)``, ``t + 1 if t < r else t``; GEO: degrees
and minutes ``DDD.MM`` (truncated degrees, as TSPLIB's own code), ``RRR = 6378.388``,
``PI = 3.141592``, ``int(RRR * acos(((1 + q1) q2 - (1 - q1) q3) / 2) + 1)``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from antpath.aco.errors import ACOError
from antpath.aco.exact import order_length

__all__ = ["MAX_DIMENSION", "Instance", "distances", "parse", "read", "tour_length"]

#: Largest instance read (its matrix is dimension^2 integers).
MAX_DIMENSION = 5000
COORD_TYPES = ("EUC_2D", "EUC_3D", "CEIL_2D", "MAN_2D", "MAX_2D", "ATT", "GEO")
FORMATS = ("FULL_MATRIX", "UPPER_ROW", "LOWER_ROW", "UPPER_DIAG_ROW", "LOWER_DIAG_ROW",
           "UPPER_COL", "LOWER_COL", "UPPER_DIAG_COL", "LOWER_DIAG_COL")
_SKIP_SECTIONS = ("DISPLAY_DATA_SECTION", "FIXED_EDGES_SECTION", "TOUR_SECTION",
                  "DEPOT_SECTION", "DEMAND_SECTION")
_KEY = re.compile(r"^\s*([A-Za-z_]+)\s*(?::\s*(.*?)|\s+(.*?))?\s*$")


@dataclass(frozen=True)
class Instance:
    """A TSPLIB instance.

    Attributes
    ----------
    name : str
        ``NAME`` (the file's stem when missing).
    dimension : int
        Number of nodes ``n``.
    weight_type : str
        ``EDGE_WEIGHT_TYPE``.
    coords : (n, 2) or (n, 3) float64 or None
        Node coordinates in node-id order (coordinate types).
    matrix : (n, n) int64
        The integer distances TSPLIB defines.
    """

    name: str
    dimension: int
    weight_type: str
    coords: NDArray[np.float64] | None
    matrix: NDArray[np.int64]


def _nint(x: NDArray[np.float64]) -> NDArray[np.int64]:
    return np.floor(x + 0.5).astype(np.int64)


def _geo_radians(v: NDArray[np.float64]) -> NDArray[np.float64]:
    deg = np.trunc(v)
    return 3.141592 * (deg + 5.0 * (v - deg) / 3.0) / 180.0


def distances(coords: NDArray[np.float64], weight_type: str) -> NDArray[np.int64]:
    """The TSPLIB distance matrix of node coordinates.

    Parameters
    ----------
    coords : (n, 2) or (n, 3) float64
        Coordinates (GEO: latitude, longitude as ``DDD.MM``).
    weight_type : str
        One of :data:`COORD_TYPES`.

    Returns
    -------
    (n, n) int64
        Symmetric, zero diagonal.
    """
    c = np.asarray(coords, np.float64)
    if weight_type == "GEO":
        lat, lon = _geo_radians(c[:, 0]), _geo_radians(c[:, 1])
        q1 = np.cos(lon[:, None] - lon[None, :])
        q2 = np.cos(lat[:, None] - lat[None, :])
        q3 = np.cos(lat[:, None] + lat[None, :])
        arg = np.clip(0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3), -1.0, 1.0)
        d = (6378.388 * np.arccos(arg) + 1.0).astype(np.int64)
        np.fill_diagonal(d, 0)
        return d
    dim = 3 if weight_type == "EUC_3D" else 2
    diff = c[:, None, :dim] - c[None, :, :dim]
    if weight_type == "MAN_2D":
        return _nint(np.abs(diff).sum(axis=2))
    if weight_type == "MAX_2D":
        return np.maximum(_nint(np.abs(diff[..., 0])), _nint(np.abs(diff[..., 1])))
    sq = (diff ** 2).sum(axis=2)
    if weight_type == "ATT":
        r = np.sqrt(sq / 10.0)
        t = _nint(r)
        return np.where(t < r, t + 1, t)
    e = np.sqrt(sq)
    if weight_type == "CEIL_2D":
        return np.ceil(e).astype(np.int64)
    if weight_type in ("EUC_2D", "EUC_3D"):
        return _nint(e)
    raise ACOError(f"EDGE_WEIGHT_TYPE {weight_type} is not supported; one of "
                   f"{', '.join((*COORD_TYPES, 'EXPLICIT'))}", field="EDGE_WEIGHT_TYPE")


def _explicit(values: list[float], n: int, fmt: str, where: str) -> NDArray[np.int64]:
    full = {"FULL_MATRIX": n * n}
    need = full.get(fmt, n * (n - 1) // 2 if "DIAG" not in fmt else n * (n + 1) // 2)
    if len(values) != need:
        raise ACOError(f"{where}: EDGE_WEIGHT_SECTION has {len(values)} numbers, "
                       f"{fmt} of dimension {n} needs {need}", field="EDGE_WEIGHT_SECTION")
    v = np.asarray(values, np.float64)
    if not np.all(v == np.round(v)):
        raise ACOError(f"{where}: EDGE_WEIGHT_SECTION holds non-integer weights",
                       field="EDGE_WEIGHT_SECTION")
    w = v.astype(np.int64)
    if fmt == "FULL_MATRIX":
        return w.reshape(n, n)
    # Column formats list the same numbers as the mirrored row formats.
    fmt = {"UPPER_COL": "LOWER_ROW", "LOWER_COL": "UPPER_ROW",
           "UPPER_DIAG_COL": "LOWER_DIAG_ROW", "LOWER_DIAG_COL": "UPPER_DIAG_ROW"}.get(fmt, fmt)
    diag = "DIAG" in fmt
    m = np.zeros((n, n), np.int64)
    it = iter(w.tolist())
    for i in range(n):
        cols = (range(i if diag else i + 1, n) if fmt.startswith("UPPER")
                else range(0, i + 1 if diag else i))
        for j in cols:
            m[i, j] = m[j, i] = next(it)
    return m


def parse(text: str, *, name: str = "instance") -> Instance:
    """Read a TSPLIB ``.tsp`` document.

    Parameters
    ----------
    text : str
        The file's text.
    name : str
        Used in messages and as the default ``NAME``.

    Returns
    -------
    Instance

    Raises
    ------
    ACOError
        One line: what is wrong and where (``name:line``).
    """
    head: dict[str, str] = {}
    coords: dict[int, list[float]] = {}
    weights: list[float] = []
    section = ""
    seen_header = False
    for no, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        where = f"{name}:{no}"
        if not line:
            continue
        word = line.split(":")[0].split()[0].upper()
        if word == "EOF":
            break
        if word.endswith("_SECTION"):
            section = word
            seen_header = True
            if section not in ("NODE_COORD_SECTION", "EDGE_WEIGHT_SECTION",
                               *_SKIP_SECTIONS):
                raise ACOError(f"{where}: unknown section {word}", field="file")
            continue
        if section == "" or not _numeric(line):
            m = _KEY.match(line)
            if m and not _numeric(line):
                head[m.group(1).upper()] = (m.group(2) or m.group(3) or "").strip()
                seen_header = True
                section = ""
                continue
        if section == "" and not seen_header and _numeric(line):
            section = "NODE_COORD_SECTION"  # bare "id x y" lines: no header at all
        if section == "NODE_COORD_SECTION":
            parts = line.split()
            try:
                nums = [float(p) for p in parts]
            except ValueError:
                raise ACOError(f"{where}: expected 'id x y', got {line[:40]!r}",
                               field="NODE_COORD_SECTION") from None
            if len(nums) not in (3, 4) or nums[0] != int(nums[0]) or not all(
                    math.isfinite(x) for x in nums):
                raise ACOError(f"{where}: expected 'id x y' with finite numbers, got "
                               f"{line[:40]!r}", field="NODE_COORD_SECTION")
            node = int(nums[0])
            if node in coords:
                raise ACOError(f"{where}: node {node} appears twice", field="NODE_COORD_SECTION")
            coords[node] = nums[1:]
        elif section == "EDGE_WEIGHT_SECTION":
            try:
                weights.extend(float(p) for p in line.split())
            except ValueError:
                raise ACOError(f"{where}: expected numbers, got {line[:40]!r}",
                               field="EDGE_WEIGHT_SECTION") from None
        elif section in _SKIP_SECTIONS:
            continue
        else:
            raise ACOError(f"{where}: cannot read {line[:40]!r}", field="file")
    return _build(head, coords, weights, name)


def _numeric(line: str) -> bool:
    try:
        [float(p) for p in line.split()]
    except ValueError:
        return False
    return True


def _build(head: dict[str, str], coords: dict[int, list[float]], weights: list[float],
           name: str) -> Instance:
    kind = head.get("TYPE", "TSP").split()[0].upper() if head.get("TYPE") else "TSP"
    if kind == "ATSP":
        raise ACOError(f"{name}: TYPE ATSP (asymmetric) is not supported: the order solver "
                       "is for symmetric instances, TYPE TSP", field="TYPE")
    if kind != "TSP":
        raise ACOError(f"{name}: TYPE {kind} is not supported; only TYPE TSP (a symmetric "
                       "travelling-salesman instance)", field="TYPE")
    wtype = head.get("EDGE_WEIGHT_TYPE", "EUC_2D" if coords else "").upper()
    dim_text = head.get("DIMENSION")
    if dim_text is not None:
        try:
            n = int(dim_text)
        except ValueError:
            raise ACOError(f"{name}: DIMENSION {dim_text!r} is not an integer",
                           field="DIMENSION") from None
    else:
        n = len(coords)
    if not 2 <= n <= MAX_DIMENSION:
        raise ACOError(f"{name}: DIMENSION {n} is not in 2..{MAX_DIMENSION}", field="DIMENSION")
    if wtype == "EXPLICIT":
        fmt = head.get("EDGE_WEIGHT_FORMAT", "").upper()
        if fmt not in FORMATS:
            raise ACOError(f"{name}: EDGE_WEIGHT_FORMAT {fmt or '(missing)'} is not one of "
                           f"{', '.join(FORMATS)}", field="EDGE_WEIGHT_FORMAT")
        matrix = _explicit(weights, n, fmt, name)
        xy = None
        if not np.array_equal(matrix, matrix.T):
            raise ACOError(f"{name}: TYPE TSP but the weights are not symmetric",
                           field="EDGE_WEIGHT_SECTION")
    else:
        if wtype not in COORD_TYPES:
            raise ACOError(f"{name}: EDGE_WEIGHT_TYPE {wtype or '(missing)'} is not one of "
                           f"{', '.join((*COORD_TYPES, 'EXPLICIT'))}", field="EDGE_WEIGHT_TYPE")
        if len(coords) != n or sorted(coords) != list(range(1, n + 1)):
            missing = sorted(set(range(1, n + 1)) - set(coords))
            raise ACOError(f"{name}: NODE_COORD_SECTION has {len(coords)} nodes, DIMENSION is "
                           f"{n}" + (f" (node {missing[0]} missing)" if missing else
                                     " (ids must be 1..DIMENSION)"), field="NODE_COORD_SECTION")
        dims = {len(v) for v in coords.values()}
        need = 3 if wtype == "EUC_3D" else 2
        if dims != {need}:
            raise ACOError(f"{name}: {wtype} needs {need} coordinates per node",
                           field="NODE_COORD_SECTION")
        xy = np.asarray([coords[i] for i in range(1, n + 1)], np.float64)
        matrix = distances(xy, wtype)
    np.fill_diagonal(matrix, 0)
    return Instance(head.get("NAME", name).split()[0] if head.get("NAME") else name, n, wtype,
                    xy, matrix)


def read(path: str | Path) -> Instance:
    """Read a TSPLIB file (see :func:`parse`)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise ACOError(f"cannot read {p}: {exc.strerror or exc}", field="file") from None
    return parse(text, name=p.stem)


def tour_length(matrix: NDArray[np.int64], tour: NDArray[np.integer] | list[int]) -> int:
    """TSPLIB length of a closed tour: the sum of its ``n`` integer edges (0-based nodes).

    :func:`aco.exact.order_length` with ``closed=True``, as the integer TSPLIB reports.
    """
    return int(order_length(matrix, tour, closed=True))
