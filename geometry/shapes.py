"""Exact triangle-mesh kernels (numba) behind :class:`geometry.collision.World`.

Everything here works on a triangle soup ``(T, 3, 3) float64`` and answers in double
precision, conservatively: "touching" includes contact within ``tol``.

* :class:`TriangleBins` registers every triangle in the uniform bins that meet its bounding
  box grown by ``reach``; a query point's bin then lists every triangle within ``reach`` of it.
* :func:`point_query` gives, per point, whether the tool touches a triangle and the distance to
  the nearest triangle (capped at the bins' reach).
* :func:`segment_hits` tests the swept tool (capsule, or box swept along the segment) against
  the triangles of the segment midpoint's bin.
* the inside test (closed shells, ray crossings) lives in :mod:`geometry.inside`.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numpy.typing import NDArray

from antpath.geometry.threads import threads_for

__all__ = ["BinsTooLarge", "TriangleBins", "point_query", "segment_hits"]


# --------------------------------------------------------------------------- scalar kernels


@nb.njit(cache=True, inline="always")
def _dot(ax: float, ay: float, az: float, bx: float, by: float, bz: float) -> float:
    return ax * bx + ay * by + az * bz


@nb.njit(cache=True)
def pt_tri_d2(p: NDArray[np.float64], t: NDArray[np.float64]) -> float:
    """Squared distance point-triangle (closest-feature regions, Ericson 5.1.5)."""
    ax, ay, az = t[0, 0], t[0, 1], t[0, 2]
    abx, aby, abz = t[1, 0] - ax, t[1, 1] - ay, t[1, 2] - az
    acx, acy, acz = t[2, 0] - ax, t[2, 1] - ay, t[2, 2] - az
    apx, apy, apz = p[0] - ax, p[1] - ay, p[2] - az
    d1 = _dot(abx, aby, abz, apx, apy, apz)
    d2 = _dot(acx, acy, acz, apx, apy, apz)
    if d1 <= 0.0 and d2 <= 0.0:
        return apx * apx + apy * apy + apz * apz
    bpx, bpy, bpz = p[0] - t[1, 0], p[1] - t[1, 1], p[2] - t[1, 2]
    d3 = _dot(abx, aby, abz, bpx, bpy, bpz)
    d4 = _dot(acx, acy, acz, bpx, bpy, bpz)
    if d3 >= 0.0 and d4 <= d3:
        return bpx * bpx + bpy * bpy + bpz * bpz
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        qx, qy, qz = apx - v * abx, apy - v * aby, apz - v * abz
        return qx * qx + qy * qy + qz * qz
    cpx, cpy, cpz = p[0] - t[2, 0], p[1] - t[2, 1], p[2] - t[2, 2]
    d5 = _dot(abx, aby, abz, cpx, cpy, cpz)
    d6 = _dot(acx, acy, acz, cpx, cpy, cpz)
    if d6 >= 0.0 and d5 <= d6:
        return cpx * cpx + cpy * cpy + cpz * cpz
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        qx, qy, qz = apx - w * acx, apy - w * acy, apz - w * acz
        return qx * qx + qy * qy + qz * qz
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        bcx, bcy, bcz = t[2, 0] - t[1, 0], t[2, 1] - t[1, 1], t[2, 2] - t[1, 2]
        qx, qy, qz = bpx - w * bcx, bpy - w * bcy, bpz - w * bcz
        return qx * qx + qy * qy + qz * qz
    denom = 1.0 / (va + vb + vc)
    v = vb * denom
    w = vc * denom
    qx = apx - abx * v - acx * w
    qy = apy - aby * v - acy * w
    qz = apz - abz * v - acz * w
    return qx * qx + qy * qy + qz * qz


@nb.njit(cache=True)
def _clamp01(x: float) -> float:
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


@nb.njit(cache=True)
def seg_seg_d2(p1x: float, p1y: float, p1z: float, q1x: float, q1y: float, q1z: float,
               p2x: float, p2y: float, p2z: float, q2x: float, q2y: float,
               q2z: float) -> float:
    """Squared distance between segments p1q1 and p2q2 (Ericson 5.1.9), scalar form."""
    d1x, d1y, d1z = q1x - p1x, q1y - p1y, q1z - p1z
    d2x, d2y, d2z = q2x - p2x, q2y - p2y, q2z - p2z
    rx, ry, rz = p1x - p2x, p1y - p2y, p1z - p2z
    a = _dot(d1x, d1y, d1z, d1x, d1y, d1z)
    e = _dot(d2x, d2y, d2z, d2x, d2y, d2z)
    f = _dot(d2x, d2y, d2z, rx, ry, rz)
    eps = 1e-300
    if a <= eps and e <= eps:
        return _dot(rx, ry, rz, rx, ry, rz)
    if a <= eps:
        s = 0.0
        t = _clamp01(f / e)
    else:
        c = _dot(d1x, d1y, d1z, rx, ry, rz)
        if e <= eps:
            t = 0.0
            s = _clamp01(-c / a)
        else:
            b = _dot(d1x, d1y, d1z, d2x, d2y, d2z)
            den = a * e - b * b
            s = _clamp01((b * f - c * e) / den) if den > 0.0 else 0.0
            t = (b * s + f) / e
            if t < 0.0:
                t = 0.0
                s = _clamp01(-c / a)
            elif t > 1.0:
                t = 1.0
                s = _clamp01((b - c) / a)
    dx = p1x + d1x * s - (p2x + d2x * t)
    dy = p1y + d1y * s - (p2y + d2y * t)
    dz = p1z + d1z * s - (p2z + d2z * t)
    return dx * dx + dy * dy + dz * dz


@nb.njit(cache=True, inline="always")
def _cross_dot(nx: float, ny: float, nz: float, ux: float, uy: float, uz: float, vx: float,
               vy: float, vz: float) -> float:
    """Triple product ``n . (u x v)``."""
    return nx * (uy * vz - uz * vy) + ny * (uz * vx - ux * vz) + nz * (ux * vy - uy * vx)


@nb.njit(cache=True)
def seg_crosses_tri(a: NDArray[np.float64], b: NDArray[np.float64],
                    t: NDArray[np.float64]) -> bool:
    """True when the segment pierces the triangle's interior (grazing cases -> edges test)."""
    e0x, e0y, e0z = t[1, 0] - t[0, 0], t[1, 1] - t[0, 1], t[1, 2] - t[0, 2]
    e2x, e2y, e2z = t[2, 0] - t[0, 0], t[2, 1] - t[0, 1], t[2, 2] - t[0, 2]
    nx = e0y * e2z - e0z * e2y
    ny = e0z * e2x - e0x * e2z
    nz = e0x * e2y - e0y * e2x
    da = _dot(nx, ny, nz, a[0] - t[0, 0], a[1] - t[0, 1], a[2] - t[0, 2])
    db = _dot(nx, ny, nz, b[0] - t[0, 0], b[1] - t[0, 1], b[2] - t[0, 2])
    if (da > 0.0 and db > 0.0) or (da < 0.0 and db < 0.0) or da == db:
        return False
    s = da / (da - db)
    xx = a[0] + (b[0] - a[0]) * s
    xy = a[1] + (b[1] - a[1]) * s
    xz = a[2] + (b[2] - a[2]) * s
    c0 = _cross_dot(nx, ny, nz, e0x, e0y, e0z, xx - t[0, 0], xy - t[0, 1], xz - t[0, 2])
    c1 = _cross_dot(nx, ny, nz, t[2, 0] - t[1, 0], t[2, 1] - t[1, 1], t[2, 2] - t[1, 2],
                    xx - t[1, 0], xy - t[1, 1], xz - t[1, 2])
    c2 = _cross_dot(nx, ny, nz, t[0, 0] - t[2, 0], t[0, 1] - t[2, 1], t[0, 2] - t[2, 2],
                    xx - t[2, 0], xy - t[2, 1], xz - t[2, 2])
    return (c0 >= 0.0 and c1 >= 0.0 and c2 >= 0.0) or (c0 <= 0.0 and c1 <= 0.0 and c2 <= 0.0)


@nb.njit(cache=True)
def _capsule_hits(a: NDArray[np.float64], b: NDArray[np.float64], t: NDArray[np.float64],
                  r2: float) -> bool:
    """Segment ab within sqrt(r2) of triangle t (exact distance test)."""
    if pt_tri_d2(a, t) <= r2 or pt_tri_d2(b, t) <= r2:
        return True
    for k in range(3):
        u = (k + 1) % 3
        if seg_seg_d2(a[0], a[1], a[2], b[0], b[1], b[2], t[k, 0], t[k, 1], t[k, 2],
                      t[u, 0], t[u, 1], t[u, 2]) <= r2:
            return True
    return seg_crosses_tri(a, b, t)


@nb.njit(cache=True)
def _sat_gap(u: NDArray[np.float64], m: NDArray[np.float64], d: NDArray[np.float64],
             h: NDArray[np.float64], t: NDArray[np.float64], tol: float) -> bool:
    """True when axis ``u`` separates the swept box from the triangle by more than tol."""
    nrm = math.sqrt(np.dot(u, u))
    if nrm < 1e-30:
        return False
    c = np.dot(u, m)
    rad = h[0] * abs(u[0]) + h[1] * abs(u[1]) + h[2] * abs(u[2]) + 0.5 * abs(np.dot(u, d))
    p0, p1, p2 = np.dot(u, t[0]), np.dot(u, t[1]), np.dot(u, t[2])
    lo = min(p0, min(p1, p2))
    hi = max(p0, max(p1, p2))
    g = tol * nrm
    return lo > c + rad + g or hi < c - rad - g


@nb.njit(cache=True)
def swept_box_hits(a: NDArray[np.float64], b: NDArray[np.float64], h: NDArray[np.float64],
                   t: NDArray[np.float64], tol: float) -> bool:
    """Box of half-extents h swept from a to b meets triangle t (separating axis test).

    The swept box is the zonotope ``box + segment``; its face normals are the coordinate axes
    and ``e_i x d``, its edges the axes and ``d``. With the triangle normal and the cross
    products of both edge sets these 19 axes decide overlap exactly.
    """
    m = 0.5 * (a + b)
    d = b - a
    e = np.eye(3)
    f0, f1, f2 = t[1] - t[0], t[2] - t[1], t[0] - t[2]
    for i in range(3):
        if _sat_gap(e[i], m, d, h, t, tol):
            return False
    if _sat_gap(np.cross(f0, f1), m, d, h, t, tol):
        return False
    for i in range(3):
        if _sat_gap(np.cross(e[i], d), m, d, h, t, tol):
            return False
        for f in (f0, f1, f2):
            if _sat_gap(np.cross(e[i], f), m, d, h, t, tol):
                return False
    for f in (f0, f1, f2):
        if _sat_gap(np.cross(d, f), m, d, h, t, tol):
            return False
    return True


# --------------------------------------------------------------------------- bins


@nb.njit(cache=True)
def bin_ranges(lo: NDArray[np.float64], hi: NDArray[np.float64], origin: NDArray[np.float64],
               size: float, dims: NDArray[np.int64]) -> NDArray[np.int64]:
    out = np.empty((lo.shape[0], 6), np.int64)
    for i in range(lo.shape[0]):
        for k in range(3):
            a = int(math.floor((lo[i, k] - origin[k]) / size))
            b = int(math.floor((hi[i, k] - origin[k]) / size))
            out[i, k] = min(max(a, 0), dims[k] - 1)
            out[i, 3 + k] = min(max(b, 0), dims[k] - 1)
    return out


@nb.njit(cache=True)
def fill_bins(ranges: NDArray[np.int64], dims: NDArray[np.int64]) -> tuple[
        NDArray[np.int64], NDArray[np.int32]]:
    nbins = dims[0] * dims[1] * dims[2]
    count = np.zeros(nbins + 1, np.int64)
    for i in range(ranges.shape[0]):
        for x in range(ranges[i, 0], ranges[i, 3] + 1):
            for y in range(ranges[i, 1], ranges[i, 4] + 1):
                for z in range(ranges[i, 2], ranges[i, 5] + 1):
                    count[1 + (x * dims[1] + y) * dims[2] + z] += 1
    start = np.cumsum(count)
    fill = start[:-1].copy()
    items = np.empty(start[-1], np.int32)
    for i in range(ranges.shape[0]):
        for x in range(ranges[i, 0], ranges[i, 3] + 1):
            for y in range(ranges[i, 1], ranges[i, 4] + 1):
                for z in range(ranges[i, 2], ranges[i, 5] + 1):
                    j = (x * dims[1] + y) * dims[2] + z
                    items[fill[j]] = i
                    fill[j] += 1
    return start, items


@nb.njit(cache=True)
def _in_box(box: NDArray[np.float64], x: float, y: float, z: float) -> bool:
    return (box[0] <= x < box[3]) and (box[1] <= y < box[4]) and (box[2] <= z < box[5])


class BinsTooLarge(Exception):
    """The triangle bins would need more memory than allowed (``need`` bytes at least)."""

    def __init__(self, need: int, limit: int) -> None:
        super().__init__(f"the triangle bins need {need} bytes, more than {limit}")
        self.need = need
        self.limit = limit


@nb.njit(cache=True)
def _bin_items(ranges: NDArray[np.int64]) -> int:
    total = 0
    for i in range(ranges.shape[0]):
        total += ((ranges[i, 3] - ranges[i, 0] + 1) * (ranges[i, 4] - ranges[i, 1] + 1)
                  * (ranges[i, 5] - ranges[i, 2] + 1))
    return total


# bytes per binned triangle beyond its bin entries: tris, tri_lo, tri_hi, nrm, off, ctr, rad
# and the temporary ranges
_TRI_BYTES = 72 + 24 + 24 + 24 + 8 + 24 + 8 + 48


class TriangleBins:
    """Uniform bins listing, for each bin, every triangle within ``reach`` of it.

    Parameters
    ----------
    tris : (T, 3, 3) float64
        The triangles.
    reach : float
        Registration distance; a point's bin lists every triangle within ``reach`` of the point.
    size : float
        Bin edge length (doubled, up to ``4 * reach``, while the bins exceed ``max_bytes``).
    lo, hi : (3,) float64, optional
        The region every query point lies in (e.g. the workspace). Only that region (grown
        by one bin) is binned, and only the triangles within ``reach`` of it are kept. A
        query outside the binned region but within ``reach`` of the surface's bounding box
        answers "touching" (conservative). Default: the whole surface.
    max_bytes : int, optional
        Memory bound of the bins; :class:`BinsTooLarge` when even the largest bins exceed it.
    """

    def __init__(self, tris: NDArray[np.float64], *, reach: float, size: float,
                 lo: NDArray[np.float64] | None = None, hi: NDArray[np.float64] | None = None,
                 max_bytes: int | None = None) -> None:
        tris = np.asarray(tris, np.float64).reshape(-1, 3, 3)
        self.reach = float(reach)
        tlo = tris.min(axis=1) if len(tris) else np.zeros((0, 3))
        thi = tris.max(axis=1) if len(tris) else np.zeros((0, 3))
        if len(tris):
            far_lo, far_hi = tlo.min(axis=0) - reach, thi.max(axis=0) + reach
        else:
            far_lo, far_hi = np.full(3, np.inf), np.full(3, -np.inf)
        # queries within `far` but outside the bins are unknown (answered "touching")
        self.far = np.concatenate([far_lo, far_hi])
        size = float(size)
        while True:
            if lo is not None and hi is not None:
                box_lo = np.maximum(far_lo, np.asarray(lo, np.float64) - size)
                box_hi = np.minimum(far_hi, np.asarray(hi, np.float64) + size)
                box_hi = np.maximum(box_hi, box_lo)
                keep = np.all((thi + reach >= box_lo) & (tlo - reach <= box_hi), axis=1)
            else:
                box_lo, box_hi = far_lo, far_hi
                keep = np.ones(len(tris), bool)
            if not keep.any():
                box_lo = box_hi = np.zeros(3)
            origin = box_lo
            dims = np.maximum(np.ceil((box_hi - origin) / size).astype(np.int64), 1)
            ranges = bin_ranges(tlo[keep] - reach, thi[keep] + reach, origin, size, dims)
            nbins = int(np.prod(dims.astype(np.float64)))
            need = int(4 * _bin_items(ranges) + 8 * (nbins + 1) + _TRI_BYTES * int(keep.sum()))
            if max_bytes is None or need <= max_bytes:
                break
            if 2 * size > 4 * reach:
                raise BinsTooLarge(need, int(max_bytes))
            size *= 2
        self.size = size
        self.nbytes_estimate = need
        self.tris = np.ascontiguousarray(tris[keep])
        self.tri_lo = np.ascontiguousarray(tlo[keep])
        self.tri_hi = np.ascontiguousarray(thi[keep])
        self.origin = origin
        self.dims = dims
        self.start, self.items = fill_bins(ranges, self.dims)
        del ranges
        # Unit normals and plane offsets for the plane pre-rejects (zero for degenerate
        # triangles, which then never reject). Their rounding (~1e-16 relative) is far below
        # the 2*tol slack the rejects keep.
        n = np.cross(self.tris[:, 1] - self.tris[:, 0], self.tris[:, 2] - self.tris[:, 0])
        length = np.linalg.norm(n, axis=1)
        ok = length > 1e-300
        self.nrm = np.where(ok[:, None], n / np.where(ok, length, 1.0)[:, None], 0.0)
        self.off = np.einsum("ij,ij->i", self.nrm, self.tris[:, 0])
        # bounding spheres (centroid, farthest vertex, grown by a relative 1e-12)
        self.ctr = self.tris.mean(axis=1)
        rad = np.linalg.norm(self.tris - self.ctr[:, None, :], axis=2).max(axis=1) \
            if len(self.tris) else np.zeros(0)
        self.rad = rad * (1 + 1e-12) + 1e-300

    @property
    def nbytes(self) -> int:
        """Bytes held by the bins and their per-triangle arrays."""
        return int(sum(a.nbytes for a in (self.tris, self.tri_lo, self.tri_hi, self.start,
                                          self.items, self.nrm, self.off, self.ctr,
                                          self.rad)))


@nb.njit(cache=True, parallel=True)
def _point_query(p: NDArray[np.float64], tris: NDArray[np.float64], tlo: NDArray[np.float64],
                 thi: NDArray[np.float64], origin: NDArray[np.float64], size: float,
                 dims: NDArray[np.int64], start: NDArray[np.int64], items: NDArray[np.int32],
                 reach: float, box: bool, h: NDArray[np.float64], rho: float,
                 tol: float, far: NDArray[np.float64]) -> tuple[NDArray[np.bool_],
                                                               NDArray[np.float64]]:
    m = p.shape[0]
    hit = np.zeros(m, np.bool_)
    dist = np.full(m, reach)
    touch2 = (rho + tol) ** 2
    for i in nb.prange(m):
        q = p[i]
        jx = int(math.floor((q[0] - origin[0]) / size))
        jy = int(math.floor((q[1] - origin[1]) / size))
        jz = int(math.floor((q[2] - origin[2]) / size))
        if jx < 0 or jy < 0 or jz < 0 or jx >= dims[0] or jy >= dims[1] or jz >= dims[2]:
            if _in_box(far, q[0], q[1], q[2]):
                hit[i] = True      # outside the binned region, near the surface: unknown
                dist[i] = 0.0
            continue
        j = (jx * dims[1] + jy) * dims[2] + jz
        best = reach * reach
        for k in range(start[j], start[j + 1]):
            t = items[k]
            # cheap reject: distance to the triangle's bounding box
            bd = 0.0
            for c in range(3):
                g = max(tlo[t, c] - q[c], q[c] - thi[t, c], 0.0)
                bd += g * g
            if bd >= best and bd > touch2:
                continue
            d2 = pt_tri_d2(q, tris[t])
            if d2 < best:
                best = d2
            if d2 <= touch2:
                if not box or swept_box_hits(q, q, h, tris[t], tol):
                    hit[i] = True
                    break
        dist[i] = math.sqrt(best)
    return hit, dist


def point_query(bins: TriangleBins, p: NDArray[np.float64], *, box: bool,
                h: NDArray[np.float64], rho: float,
                tol: float) -> tuple[NDArray[np.bool_], NDArray[np.float64]]:
    """Tool touching and nearest-triangle distance at points.

    Parameters
    ----------
    bins : TriangleBins
        The mesh.
    p : (M, 3) float64
        Tool centres.
    box : bool
        Box tool (``h`` half-extents) rather than a sphere of radius ``rho``.
    h : (3,) float64
        Box half-extents (ignored for the sphere).
    rho : float
        Sphere radius, or the box's half-diagonal.
    tol : float
        Contact tolerance (conservative).

    Returns
    -------
    hit : (M,) bool
        The tool touches a triangle.
    dist : (M,) float64
        Distance to the nearest triangle, capped at ``bins.reach``; for hit points an upper
        bound only.
    """
    with threads_for(100.0 * len(p)):
        return _point_query(np.ascontiguousarray(p, np.float64), bins.tris, bins.tri_lo,
                            bins.tri_hi, bins.origin, bins.size, bins.dims, bins.start,
                            bins.items, bins.reach, box, np.asarray(h, np.float64), rho, tol,
                            bins.far)


@nb.njit(cache=True, parallel=True)
def _segment_hits(a: NDArray[np.float64], b: NDArray[np.float64], tris: NDArray[np.float64],
                  tlo: NDArray[np.float64], thi: NDArray[np.float64],
                  nrm: NDArray[np.float64], off: NDArray[np.float64],
                  ctr: NDArray[np.float64], rad: NDArray[np.float64],
                  origin: NDArray[np.float64], size: float, dims: NDArray[np.int64],
                  start: NDArray[np.int64], items: NDArray[np.int32], box: bool,
                  h: NDArray[np.float64], rho: float, tol: float,
                  far: NDArray[np.float64]) -> NDArray[np.bool_]:
    m = a.shape[0]
    hit = np.zeros(m, np.bool_)
    r2 = (rho + tol) ** 2
    grow = h + tol if box else np.full(3, rho + tol)
    # the tool's reach from its centre (box: half-diagonal), with slack for rounding
    sreach = (math.sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]) if box else rho) * (
        1 + 1e-12) + 3.0 * tol
    for i in nb.prange(m):
        pa = a[i]
        pb = b[i]
        jx = int(math.floor((0.5 * (pa[0] + pb[0]) - origin[0]) / size))
        jy = int(math.floor((0.5 * (pa[1] + pb[1]) - origin[1]) / size))
        jz = int(math.floor((0.5 * (pa[2] + pb[2]) - origin[2]) / size))
        if jx < 0 or jy < 0 or jz < 0 or jx >= dims[0] or jy >= dims[1] or jz >= dims[2]:
            if _in_box(far, 0.5 * (pa[0] + pb[0]), 0.5 * (pa[1] + pb[1]),
                       0.5 * (pa[2] + pb[2])):
                hit[i] = True      # outside the binned region, near the surface: unknown
            continue
        j = (jx * dims[1] + jy) * dims[2] + jz
        dx, dy, dz = pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]
        dd = dx * dx + dy * dy + dz * dz
        inv = 1.0 / dd if dd > 0.0 else 0.0
        for k in range(start[j], start[j + 1]):
            t = items[k]
            out = False
            for c in range(3):
                if (tlo[t, c] > max(pa[c], pb[c]) + grow[c]
                        or thi[t, c] < min(pa[c], pb[c]) - grow[c]):
                    out = True
                    break
            if out:
                continue
            # plane reject: both ends (so the whole swept tool) beyond the triangle's plane
            if box:
                lim = (h[0] * abs(nrm[t, 0]) + h[1] * abs(nrm[t, 1]) + h[2] * abs(nrm[t, 2])
                       + 2.0 * tol)
            else:
                lim = rho + 2.0 * tol
            da = nrm[t, 0] * pa[0] + nrm[t, 1] * pa[1] + nrm[t, 2] * pa[2] - off[t]
            db = nrm[t, 0] * pb[0] + nrm[t, 1] * pb[1] + nrm[t, 2] * pb[2] - off[t]
            if (da > lim and db > lim) or (da < -lim and db < -lim):
                continue
            # bounding-sphere reject: the segment stays farther than rad + reach from it
            cx, cy, cz = ctr[t, 0] - pa[0], ctr[t, 1] - pa[1], ctr[t, 2] - pa[2]
            tt = (cx * dx + cy * dy + cz * dz) * inv
            tt = 0.0 if tt < 0.0 else (1.0 if tt > 1.0 else tt)
            ex, ey, ez = cx - tt * dx, cy - tt * dy, cz - tt * dz
            lim2 = rad[t] + sreach
            if ex * ex + ey * ey + ez * ez > lim2 * lim2:
                continue
            if box:
                found = swept_box_hits(pa, pb, h, tris[t], tol)
            else:
                found = _capsule_hits(pa, pb, tris[t], r2)
            if found:
                hit[i] = True
                break
    return hit


def segment_hits(bins: TriangleBins, a: NDArray[np.float64], b: NDArray[np.float64], *,
                 box: bool, h: NDArray[np.float64], rho: float,
                 tol: float) -> NDArray[np.bool_]:
    """Swept tool a->b touches a triangle; exact for segments with ``|b-a|/2 + rho <= reach``.

    Parameters
    ----------
    bins : TriangleBins
        The mesh; only the bin of each segment's midpoint is searched.
    a, b : (M, 3) float64
        Segment ends.
    box : bool
        Box tool (half-extents ``h``) or sphere tool (radius ``rho``).
    h : (3,) float64
        Box half-extents.
    rho : float
        Sphere radius (or the box half-diagonal, unused for the box).
    tol : float
        Contact tolerance (conservative).

    Returns
    -------
    (M,) bool
        True where the swept tool touches a triangle.
    """
    with threads_for(5000.0 * len(a)):
        return _segment_hits(np.ascontiguousarray(a, np.float64),
                             np.ascontiguousarray(b, np.float64), bins.tris, bins.tri_lo,
                             bins.tri_hi, bins.nrm, bins.off, bins.ctr, bins.rad,
                             bins.origin, bins.size,
                             bins.dims, bins.start, bins.items, box, np.asarray(h, np.float64),
                             rho, tol, bins.far)
