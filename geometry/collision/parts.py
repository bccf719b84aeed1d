"""The parts of a collision world and their protocol.

Every obstacle becomes a *part* with these operations (see :mod:`geometry.collision`):

* ``margin(p)``: a 1-Lipschitz lower bound of a clearance function that is positive only where
  the tool at ``p`` is clear of the part's surface;
* ``blocked(p)`` / ``blocked_margin(p, skip)``: exact; the tool at ``p`` touches the part or
  lies inside it (and the margin, in one pass);
* ``hits(a, b)``: exact; the tool swept along ``a -> b`` touches the part's surface;
* ``cap``: a lower bound of the margin wherever the margin is not below it.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from antpath.geometry import inside, shapes
from antpath.geometry.collision.moves import mesh_post
from antpath.geometry.collision.primitives import (
    BALL,
    BALL_BOXTOOL,
    BOX,
    CYL,
    CYL_BOXTOOL,
    prim_hits,
    prim_margin,
)
from antpath.geometry.scene import BoxObstacle, SphereObstacle
from antpath.geometry.threads import threads_for

F64 = NDArray[np.float64]
B = NDArray[np.bool_]
_AXIS = {"x": 0, "y": 1, "z": 2}


class Part(Protocol):
    """One obstacle (or group) as the World asks it: margins, blocked points, hit segments."""

    cap: float  # a lower bound of the margin wherever the margin is not below it

    def margin(self, p: F64) -> F64:
        """Clearance of the tool at each point of ``p (M, 3)`` (<= 0: touching)."""

    def blocked(self, p: F64) -> B:
        """Whether the tool at each point touches the part (within the tolerance)."""

    def blocked_margin(self, p: F64, skip: B | None = None) -> tuple[B, F64]:
        """:meth:`blocked` and :meth:`margin` at once (``skip``: points known clear)."""

    def hits(self, a: F64, b: F64, ma: F64 | None = None, mb: F64 | None = None) -> B:
        """Whether the tool swept along each segment ``a[i] -> b[i]`` touches the part."""


def row_norms(x: F64) -> F64:
    """Euclidean norm of each row of ``x (M, 3)``."""
    return np.sqrt(np.einsum("ij,ij->i", x, x))


class _Convex:
    """A primitive whose margin g is exact, convex and 1-Lipschitz (g <= 0 iff touching).

    ``code`` and ``prm`` select and parametrise the numba margin :func:`prim_g`.
    """

    def __init__(self, code: int, prm: F64, tol: float) -> None:
        self.cap = np.inf
        self.code = int(code)
        self.prm = np.ascontiguousarray(prm, np.float64)
        self.tol = tol

    def margin(self, p: F64) -> F64:
        with threads_for(10.0 * len(p)):
            return prim_margin(self.code, self.prm, np.ascontiguousarray(p, np.float64))

    def blocked(self, p: F64) -> B:
        return self.margin(p) <= self.tol

    def blocked_margin(self, p: F64, skip: B | None = None) -> tuple[B, F64]:
        m = self.margin(p)
        return m <= self.tol, m

    def hits(self, a: F64, b: F64, ma: F64 | None = None, mb: F64 | None = None) -> B:
        # Strategy: golden-section search on the convex g(a + t(b-a)) per segment (numba);
        # the bracket keeps a minimiser, and the Lipschitz bound over the final bracket
        # proves clearance.
        with threads_for(2000.0 * len(a)):
            return prim_hits(self.code, self.prm, np.ascontiguousarray(a, np.float64),
                             np.ascontiguousarray(b, np.float64), self.tol)




def primitive(ob: Any, tool_kind: str, size: F64, tol: float) -> _Convex:
    """The convex part of a box, sphere or cylinder obstacle for the given tool."""
    h = np.zeros(3) if tool_kind == "sphere" else np.asarray(size, np.float64)
    r = float(size[0]) if tool_kind == "sphere" else 0.0
    if isinstance(ob, BoxObstacle):
        lo, hi = (ob.min, ob.max) if tool_kind == "sphere" else (ob.min - h, ob.max + h)
        return _Convex(BOX, np.concatenate([lo, hi, [r]]), tol)
    if isinstance(ob, SphereObstacle):
        code = BALL if tool_kind == "sphere" else BALL_BOXTOOL
        return _Convex(code, np.concatenate([ob.center, [ob.radius, r, 0.0, 0.0], h]), tol)
    code = CYL if tool_kind == "sphere" else CYL_BOXTOOL
    return _Convex(code, np.concatenate([ob.center, [ob.radius, ob.height, r, _AXIS[ob.axis]],
                                         h]), tol)


class Markers:
    """The paper's point obstacles: the tool may not touch these centre points."""

    def __init__(self, centres: F64, tool_kind: str, size: F64, tol: float) -> None:
        self.cap = np.inf
        self.c = centres
        from scipy.spatial import cKDTree  # imported with the first point obstacles

        self.tree = cKDTree(centres)
        self.box = tool_kind == "box"
        self.h = size if self.box else np.zeros(3)
        self.rho = float(np.linalg.norm(size)) if self.box else float(size[0])
        self.tol = tol

    def margin(self, p: F64) -> F64:
        """See :class:`Part`."""
        d, _ = self.tree.query(p)
        return np.asarray(d, np.float64) - self.rho

    def blocked(self, p: F64) -> B:
        """See :class:`Part`."""
        return self.blocked_margin(p)[0]

    def blocked_margin(self, p: F64, skip: B | None = None) -> tuple[B, F64]:
        """See :class:`Part`."""
        m = self.margin(p)
        out = m <= self.tol
        if self.box and out.any():
            idx = np.flatnonzero(out)
            out[idx] = self.hits(p[idx], p[idx])
        return out, m

    def hits(self, a: F64, b: F64, ma: F64 | None = None, mb: F64 | None = None) -> B:
        """See :class:`Part`."""
        # Strategy: candidate markers within reach of the segment via one ball query around
        # each midpoint, flattened, then an exact segment test per (segment, marker) pair.
        mid = (a + b) / 2
        rad = row_norms(b - a) / 2 + self.rho + 2 * self.tol
        lists = self.tree.query_ball_point(mid, rad)
        counts = np.fromiter((len(x) for x in lists), np.int64, len(lists))
        out = np.zeros(len(a), bool)
        if counts.sum() == 0:
            return out
        seg = np.repeat(np.arange(len(a)), counts)
        mk = np.concatenate([np.asarray(x, np.int64) for x in lists if len(x)])
        pa, pb, c = a[seg], b[seg], self.c[mk]
        d = pb - pa
        if self.box:
            # slab test: segment meets the box of half-extents h (+tol) around the marker
            lo, hi = c - self.h - self.tol, c + self.h + self.tol
            with np.errstate(divide="ignore", invalid="ignore"):
                t1 = (lo - pa) / d
                t2 = (hi - pa) / d
            inside_slab = (pa >= lo) & (pa <= hi)
            tmin = np.where(d == 0, np.where(inside_slab, -np.inf, np.inf), np.minimum(t1, t2))
            tmax = np.where(d == 0, np.where(inside_slab, np.inf, -np.inf), np.maximum(t1, t2))
            enter = np.maximum(tmin.max(axis=1), 0.0)
            leave = np.minimum(tmax.min(axis=1), 1.0)
            touch = enter <= leave
        else:
            dd = np.einsum("ij,ij->i", d, d)
            t = np.clip(np.einsum("ij,ij->i", c - pa, d) / np.where(dd > 0, dd, 1.0), 0, 1)
            touch = row_norms(pa + t[:, None] * d - c) <= self.rho + self.tol
        np.logical_or.at(out, seg, touch)
        return out


class MeshPart:
    """A triangle mesh (with its holes capped): exact kernels over binned triangles.

    ``shell`` labels each triangle's closed shell (inside = inside any shell); the bins
    cover the region ``[lo, hi]`` of the queries (the workspace), within ``max_bytes``.
    """

    def __init__(self, tris: F64, tool_kind: str, size: F64, tol: float, step: float, *,
                 shell: NDArray[np.int32] | None = None, oriented: bool = False,
                 lo: F64 | None = None,
                 hi: F64 | None = None, max_bytes: int | None = None) -> None:
        self.tris = np.ascontiguousarray(tris, np.float64)
        self.tri_lo = np.ascontiguousarray(self.tris.min(axis=1))
        self.tri_hi = np.ascontiguousarray(self.tris.max(axis=1))
        self.shell = shell if shell is not None else np.zeros(len(tris), np.int32)
        self.oriented = oriented
        self.box = tool_kind == "box"
        self.h = size.copy() if self.box else np.zeros(3)
        self.rho = float(np.linalg.norm(size)) if self.box else float(size[0])
        self.tol = tol
        self.step = step
        reach = self.rho + 0.51 * step + 2 * tol
        self.bins = shapes.TriangleBins(tris, reach=reach, size=max(reach / 2, 1e-9), lo=lo,
                                        hi=hi, max_bytes=max_bytes)
        # margins far from the mesh are the capped distance (reach or sqrt(reach**2)) - rho
        r = self.bins.reach
        self.cap = float(np.nextafter(min(r, math.sqrt(r * r)) - self.rho, -np.inf))
        self.lo = tris.reshape(-1, 3).min(axis=0)
        self.hi = tris.reshape(-1, 3).max(axis=0)
        extent = float(np.max(self.hi - self.lo))
        edge = float(np.median(np.linalg.norm(tris[:, 1] - tris[:, 0], axis=1)))
        self.axis_bins = inside.make_axis_bins(tris, max(2 * edge, extent / 256, 1e-9), lo=lo,
                                               hi=hi)
        self.eps = 1e-10 * max(extent, 1e-9)

    @property
    def nbytes(self) -> int:
        """Bytes held by the bins (3D and the three ray-test bin sets)."""
        return self.bins.nbytes + sum(ab.nbytes for ab in self.axis_bins)

    def inside(self, p: F64) -> B:
        """The points lie inside the union of the mesh's closed shells."""
        return inside.inside_parity(self.tris, p, axis_bins=self.axis_bins, eps=self.eps,
                                    shell=self.shell, oriented=self.oriented)

    def _query(self, p: F64) -> tuple[B, F64]:
        return shapes.point_query(self.bins, p, box=self.box, h=self.h, rho=self.rho,
                                  tol=self.tol)

    def margin(self, p: F64) -> F64:
        """See :class:`Part`."""
        hit, dist = self._query(p)
        return np.where(hit, -1.0, dist - self.rho)

    def blocked(self, p: F64) -> B:
        """See :class:`Part`."""
        return self.blocked_margin(p)[0]

    def blocked_margin(self, p: F64, skip: B | None = None) -> tuple[B, F64]:
        """See :class:`Part`."""
        hit, dist = self._query(p)
        if skip is None:
            skip = np.zeros(len(p), bool)
        margin, inbox = mesh_post(p, hit, dist, self.lo, self.hi, self.rho, skip)
        cand = np.flatnonzero(inbox)
        if cand.size:
            hit[cand] = self.inside(p[cand])
        return hit, margin

    def hits(self, a: F64, b: F64, ma: F64 | None = None, mb: F64 | None = None) -> B:
        """See :class:`Part`."""
        # Strategy: cut segments into pieces no longer than `step` (so one bin lists every
        # triangle a piece can touch), prove most pieces clear by the Lipschitz bound on the
        # piece ends, run the exact kernel on the rest, and OR the pieces per segment.
        # `ma`, `mb` (this part's margins at a and b, when known) spare the queries for
        # segments that are a single piece.
        length = row_norms(b - a)
        n = np.maximum(np.ceil(length / self.step).astype(np.int64), 1)
        if ma is not None and mb is not None and n.max() == 1:
            amb = ~((ma > 0) & (mb > 0) & (ma + mb > length + 2 * self.tol))
            out = np.zeros(len(a), bool)
            idx = np.flatnonzero(amb)
            if idx.size:
                out[idx] = shapes.segment_hits(self.bins, a[idx], b[idx], box=self.box,
                                               h=self.h, rho=self.rho, tol=self.tol)
            return out
        seg = np.repeat(np.arange(len(a)), n)
        k = np.arange(seg.size) - np.repeat(np.cumsum(n) - n, n)
        t0 = (k / n[seg])[:, None]
        t1 = ((k + 1) / n[seg])[:, None]
        d = (b - a)[seg]
        pa = a[seg] + t0 * d
        pb = a[seg] + t1 * d
        ma, mb = self.margin(pa), self.margin(pb)
        plen = length[seg] / n[seg]
        amb = ~((ma > 0) & (mb > 0) & (ma + mb > plen + 2 * self.tol))
        out = np.zeros(len(a), bool)
        if amb.any():
            idx = np.flatnonzero(amb)
            hit = shapes.segment_hits(self.bins, pa[idx], pb[idx], box=self.box, h=self.h,
                                      rho=self.rho, tol=self.tol)
            out[np.unique(seg[idx[hit]])] = True
        return out
