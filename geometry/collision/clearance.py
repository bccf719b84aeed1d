"""Exact clearances of the swept tool, for the certificate (numba, double precision).

The certificate reports the distance between the tool swept along each segment and the
obstacles. It is computed here, not by python-fcl's ``distance`` (which returned denormals
such as 6.66e-321 against meshes with zero-area triangles, and overestimates by up to about a
micrometre through its GJK tolerance):

* meshes, sphere tool: the segment-triangle distance (segment ends against the triangle,
  segment against the triangle's edges, 0 when the segment pierces it) minus the radius;
* meshes, box tool: the distance between the swept box (a convex polytope) and each
  triangle: 0 when the separating-axis test finds them overlapping, else the least of its 16
  corners to the triangle, the triangle's 3 vertices to the swept box and its 32 edges to the
  triangle's 3 edges (this enumerates every closest-feature pair of two convex polytopes);
* primitives and point markers: the exact clearance function of tool x obstacle minimised
  along the segment (it is convex): golden section, reported as the Lipschitz lower bound over
  the final bracket (below the true minimum by at most ``|b - a| * 1e-16``).

Triangles are visited nearest first by a lower bound of their distance (their bounding box to
the swept tool's, their bounding sphere to the segment minus the tool's reach), and the scan
stops once that bound exceeds the best distance found.
Every value is a distance the certificate can stand behind: exact up to double rounding
(about 1e-15 of the coordinates' magnitude), never a denormal from a degenerate triangle
(such triangles give NaN in a kernel and are skipped; their points lie on their edges, which
are measured).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numpy.typing import NDArray

from antpath.geometry.collision.primitives import prim_g
from antpath.geometry.shapes import (
    pt_tri_d2,
    seg_crosses_tri,
    seg_seg_d2,
    swept_box_hits,
)

F64 = NDArray[np.float64]
_PHI = (math.sqrt(5.0) - 1) / 2
_ITERS = 90


@nb.njit(cache=True)
def _box_d(qx: float, qy: float, qz: float, h: NDArray[np.float64]) -> float:
    """Distance from a point (relative to the box centre) to the box of half-extents h."""
    ox = max(abs(qx) - h[0], 0.0)
    oy = max(abs(qy) - h[1], 0.0)
    oz = max(abs(qz) - h[2], 0.0)
    return math.sqrt(ox * ox + oy * oy + oz * oz)


@nb.njit(cache=True)
def _pt_swept_box(p: NDArray[np.float64], a: NDArray[np.float64], d: NDArray[np.float64],
                  h: NDArray[np.float64]) -> float:
    """Lower bound (tight to ~1e-16 |d|) of the distance from p to the box swept a -> a+d.

    ``f(s) = dist(p - a - s d, box)`` is convex and |d|-Lipschitz in s.
    """
    length = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    lo, hi = 0.0, 1.0
    x1 = hi - _PHI * (hi - lo)
    x2 = lo + _PHI * (hi - lo)
    f1 = _box_d(p[0] - a[0] - x1 * d[0], p[1] - a[1] - x1 * d[1], p[2] - a[2] - x1 * d[2], h)
    f2 = _box_d(p[0] - a[0] - x2 * d[0], p[1] - a[1] - x2 * d[1], p[2] - a[2] - x2 * d[2], h)
    best = min(f1, f2)
    best = min(best, _box_d(p[0] - a[0], p[1] - a[1], p[2] - a[2], h))
    best = min(best, _box_d(p[0] - a[0] - d[0], p[1] - a[1] - d[1], p[2] - a[2] - d[2], h))
    if length == 0.0:
        return best
    for _ in range(_ITERS):
        if f1 < f2:
            hi = x2
            x2, f2 = x1, f1
            x1 = hi - _PHI * (hi - lo)
            f1 = _box_d(p[0] - a[0] - x1 * d[0], p[1] - a[1] - x1 * d[1],
                        p[2] - a[2] - x1 * d[2], h)
        else:
            lo = x1
            x1, f1 = x2, f2
            x2 = lo + _PHI * (hi - lo)
            f2 = _box_d(p[0] - a[0] - x2 * d[0], p[1] - a[1] - x2 * d[1],
                        p[2] - a[2] - x2 * d[2], h)
        best = min(best, min(f1, f2))
    flo = _box_d(p[0] - a[0] - lo * d[0], p[1] - a[1] - lo * d[1], p[2] - a[2] - lo * d[2], h)
    fhi = _box_d(p[0] - a[0] - hi * d[0], p[1] - a[1] - hi * d[1], p[2] - a[2] - hi * d[2], h)
    return max(min(best, min(flo, fhi) - length * (hi - lo)), 0.0)


@nb.njit(cache=True)
def _tri_dist(a: NDArray[np.float64], b: NDArray[np.float64], t: NDArray[np.float64],
              box: bool, h: NDArray[np.float64], r: float) -> float:
    """Distance between the tool swept a -> b and triangle t (NaN parts skipped)."""
    if not box:
        if seg_crosses_tri(a, b, t):
            return 0.0
        best = math.inf
        x = pt_tri_d2(a, t)
        if x < best:
            best = x
        x = pt_tri_d2(b, t)
        if x < best:
            best = x
        for k in range(3):
            u = (k + 1) % 3
            x = seg_seg_d2(a[0], a[1], a[2], b[0], b[1], b[2], t[k, 0], t[k, 1], t[k, 2],
                           t[u, 0], t[u, 1], t[u, 2])
            if x < best:
                best = x
        return max(math.sqrt(best) - r, 0.0)
    if swept_box_hits(a, b, h, t, 0.0):
        return 0.0
    d = b - a
    best2 = math.inf
    c = np.empty(3)
    # corners of the box at both ends, to the triangle; box edges and sweep edges, to its
    # edges
    for end in range(2):
        for sx in (-1.0, 1.0):
            for sy in (-1.0, 1.0):
                for sz in (-1.0, 1.0):
                    c[0] = a[0] + end * d[0] + sx * h[0]
                    c[1] = a[1] + end * d[1] + sy * h[1]
                    c[2] = a[2] + end * d[2] + sz * h[2]
                    x = pt_tri_d2(c, t)
                    if x < best2:
                        best2 = x
                    # three box edges leaving this corner (towards +axis when s = -1)
                    for ax in range(3):
                        s = sx if ax == 0 else (sy if ax == 1 else sz)
                        if s > 0:
                            continue
                        ex, ey, ez = c[0], c[1], c[2]
                        if ax == 0:
                            ex += 2 * h[0]
                        elif ax == 1:
                            ey += 2 * h[1]
                        else:
                            ez += 2 * h[2]
                        for k in range(3):
                            u = (k + 1) % 3
                            x = seg_seg_d2(c[0], c[1], c[2], ex, ey, ez, t[k, 0], t[k, 1],
                                           t[k, 2], t[u, 0], t[u, 1], t[u, 2])
                            if x < best2:
                                best2 = x
                    if end == 0:
                        for k in range(3):
                            u = (k + 1) % 3
                            x = seg_seg_d2(c[0], c[1], c[2], c[0] + d[0], c[1] + d[1],
                                           c[2] + d[2], t[k, 0], t[k, 1], t[k, 2], t[u, 0],
                                           t[u, 1], t[u, 2])
                            if x < best2:
                                best2 = x
    best = math.sqrt(best2)
    for k in range(3):
        x = _pt_swept_box(t[k], a, d, h)
        if x < best:
            best = x
    return best


@nb.njit(cache=True)
def _mesh_clearance(a: NDArray[np.float64], b: NDArray[np.float64],
                    tris: NDArray[np.float64], tlo: NDArray[np.float64],
                    thi: NDArray[np.float64], box: bool, h: NDArray[np.float64],
                    r: float) -> float:
    """Distance between the tool swept a -> b and the nearest triangle (inf: none)."""
    n = tris.shape[0]
    g = h if box else np.full(3, r)
    slo = np.minimum(a, b) - g
    shi = np.maximum(a, b) + g
    # lower bounds per triangle: its box to the swept tool's box, and its bounding sphere
    # (box centre, half-diagonal) to the segment minus the tool's reach
    reach = math.sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]) if box else r
    d = b - a
    dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    lb = np.empty(n)
    for i in range(n):
        s = 0.0
        q = 0.0
        for c in range(3):
            gap = max(tlo[i, c] - shi[c], slo[c] - thi[i, c], 0.0)
            s += gap * gap
            half = 0.5 * (thi[i, c] - tlo[i, c])
            q += half * half
        cx = 0.5 * (tlo[i, 0] + thi[i, 0]) - a[0]
        cy = 0.5 * (tlo[i, 1] + thi[i, 1]) - a[1]
        cz = 0.5 * (tlo[i, 2] + thi[i, 2]) - a[2]
        t = (cx * d[0] + cy * d[1] + cz * d[2]) / dd if dd > 0.0 else 0.0
        t = min(max(t, 0.0), 1.0)
        ex, ey, ez = cx - t * d[0], cy - t * d[1], cz - t * d[2]
        sphere = math.sqrt(ex * ex + ey * ey + ez * ez) - math.sqrt(q) * (1 + 1e-12) - reach
        lb[i] = max(math.sqrt(s), sphere - 1e-12 * (abs(sphere) + reach + 1.0), 0.0)
    if n == 0:
        return math.inf
    # the swept tool lies inside its bounding box, so lb[i] bounds the distance below (for
    # the sphere, the tool's reach r is inside the box); one triangle first gives an upper
    # bound, then only triangles whose lower bound is below it are measured, nearest first
    i0 = int(np.argmin(lb))
    best = _tri_dist(a, b, tris[i0], box, h, r)
    if not best < math.inf:
        best = math.inf
    if best == 0.0:
        return 0.0
    cand = np.flatnonzero(lb <= best)
    order = cand[np.argsort(lb[cand])]
    for k in range(order.size):
        i = order[k]
        if lb[i] > best:
            break
        x = _tri_dist(a, b, tris[i], box, h, r)
        if x < best:
            best = x
            if best == 0.0:
                break
    return best


def mesh_clearance(a: F64, b: F64, tris: F64, tlo: F64, thi: F64, *, box: bool, h: F64,
                   r: float) -> float:
    """Distance between the tool swept ``a -> b`` and a triangle surface.

    Parameters
    ----------
    a, b : (3,) float64
        Segment ends of the tool centre.
    tris : (T, 3, 3) float64
        The triangles; ``tlo``, ``thi`` (T, 3) float64 their bounding boxes.
    box : bool
        Box tool (half-extents ``h``, (3,) float64) or sphere tool (radius ``r``).
    h : (3,) float64
        Box half-extents (ignored for the sphere).
    r : float
        Sphere radius (ignored for the box).

    Returns
    -------
    float
        0 when touching, ``inf`` without triangles.
    """
    return float(_mesh_clearance(np.ascontiguousarray(a, np.float64),
                                 np.ascontiguousarray(b, np.float64), tris, tlo, thi, box,
                                 np.asarray(h, np.float64), float(r)))


@nb.njit(cache=True)
def _prim_clear(code: int, prm: NDArray[np.float64], a: NDArray[np.float64],
                b: NDArray[np.float64]) -> float:
    d = b - a
    length = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])

    def f(s: float) -> float:
        return prim_g(code, prm, a[0] + s * d[0], a[1] + s * d[1], a[2] + s * d[2])

    lo, hi = 0.0, 1.0
    x1 = hi - _PHI * (hi - lo)
    x2 = lo + _PHI * (hi - lo)
    f1, f2 = f(x1), f(x2)
    best = min(min(f1, f2), min(f(0.0), f(1.0)))
    if length == 0.0:
        return max(best, 0.0)
    for _ in range(_ITERS):
        if f1 < f2:
            hi = x2
            x2, f2 = x1, f1
            x1 = hi - _PHI * (hi - lo)
            f1 = f(x1)
        else:
            lo = x1
            x1, f1 = x2, f2
            x2 = lo + _PHI * (hi - lo)
            f2 = f(x2)
        best = min(best, min(f1, f2))
    return max(min(best, min(f(lo), f(hi)) - length * (hi - lo)), 0.0)


def primitive_clearance(code: int, prm: F64, a: F64, b: F64) -> float:
    """Clearance of the tool swept ``a -> b`` against one primitive (0 when touching).

    Parameters
    ----------
    code : int
        Primitive code of :func:`geometry.collision.primitives.prim_g` (an exact distance
        function: :data:`~geometry.collision.primitives.CYL_BOXTOOL_EXACT`, not the lower
        bound, for a box tool against a cylinder).
    prm : (P,) float64
        Its parameters.
    a, b : (3,) float64
        Segment ends.

    Returns
    -------
    float
        A lower bound of the true clearance, tight to ``|b - a| * 1e-16``.
    """
    return float(_prim_clear(int(code), np.ascontiguousarray(prm, np.float64),
                             np.ascontiguousarray(a, np.float64),
                             np.ascontiguousarray(b, np.float64)))


@nb.njit(cache=True)
def _marker_clearance(a: NDArray[np.float64], b: NDArray[np.float64],
                      c: NDArray[np.float64], box: bool, h: NDArray[np.float64],
                      r: float) -> float:
    best = math.inf
    d = b - a
    dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    for i in range(c.shape[0]):
        if box:
            x = _pt_swept_box(c[i], a, d, h)
        else:
            s = 0.0
            if dd > 0.0:
                s = ((c[i, 0] - a[0]) * d[0] + (c[i, 1] - a[1]) * d[1]
                     + (c[i, 2] - a[2]) * d[2]) / dd
                s = min(max(s, 0.0), 1.0)
            ex = a[0] + s * d[0] - c[i, 0]
            ey = a[1] + s * d[1] - c[i, 1]
            ez = a[2] + s * d[2] - c[i, 2]
            x = max(math.sqrt(ex * ex + ey * ey + ez * ez) - r, 0.0)
        if x < best:
            best = x
    return best


def marker_clearance(a: F64, b: F64, centres: F64, *, box: bool, h: F64, r: float) -> float:
    """Distance between the tool swept ``a -> b`` and the nearest marker point.

    Parameters
    ----------
    a, b : (3,) float64
        Segment ends.
    centres : (K, 3) float64
        Marker points.
    box : bool
        Box tool (half-extents ``h``) or sphere tool (radius ``r``).
    h : (3,) float64
        Box half-extents.
    r : float
        Sphere radius.

    Returns
    -------
    float
        0 when touching, ``inf`` without markers.
    """
    return float(_marker_clearance(np.ascontiguousarray(a, np.float64),
                                   np.ascontiguousarray(b, np.float64),
                                   np.ascontiguousarray(centres, np.float64), box,
                                   np.asarray(h, np.float64), float(r)))
