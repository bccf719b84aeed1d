"""Closed shells and the inside test of triangle meshes (numba).

* :func:`close_open_boundary` / :func:`capped_shells` cap the holes of open meshes and label
  the closed shells (triangles joined through shared edges);
* :func:`inside_parity` is the per-shell even-odd (and, for consistently oriented surfaces,
  winding-number) ray test along a coordinate axis, over :func:`make_axis_bins`.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numpy.typing import NDArray

from antpath.geometry.shapes import bin_ranges, fill_bins
from antpath.geometry.threads import threads_for

__all__ = ["capped_shells", "close_open_boundary", "inside_parity", "make_axis_bins"]


def close_open_boundary(vertices: NDArray[np.float64],
                        faces: NDArray[np.int64]) -> NDArray[np.float64]:
    """Triangles that cap the holes of an open mesh (empty for a closed one).

    Parameters
    ----------
    vertices : (V, 3) float64
        Mesh vertices, duplicates merged.
    faces : (F, 3) int64
        Triangles.

    Returns
    -------
    (C, 3, 3) float64
        One triangle per edge used by an odd number of faces, joining the edge to the centroid
        of its connected component of such edges. Afterwards every edge is used an even number
        of times, so the surface bounds a well-defined even-odd inside.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    edges = np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    uniq, counts = np.unique(edges, axis=0, return_counts=True)
    odd = uniq[counts % 2 == 1]
    if odd.size == 0:
        return np.zeros((0, 3, 3))
    n = len(vertices)
    graph = coo_matrix((np.ones(len(odd)), (odd[:, 0], odd[:, 1])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    # Strategy: centroid of each component's vertices via bincount, one cap per odd edge.
    used = np.unique(odd)
    sums = np.stack([np.bincount(label[used], weights=vertices[used, k], minlength=n)
                     for k in range(3)], axis=1)
    cnt = np.bincount(label[used], minlength=n)
    centroid = sums / np.maximum(cnt, 1)[:, None]
    return np.stack([vertices[odd[:, 0]], vertices[odd[:, 1]], centroid[label[odd[:, 0]]]],
                    axis=1)


def capped_shells(vertices: NDArray[np.float64], faces: NDArray[np.int64], *,
                  rel_area: float = 1e-12) -> tuple[NDArray[np.float64], NDArray[np.int32], int,
                                                    int, bool]:
    """The mesh with its holes capped, split into closed shells, degenerate caps dropped.

    Parameters
    ----------
    vertices : (V, 3) float64
        Mesh vertices, duplicates merged.
    faces : (F, 3) int64
        Triangles (degenerate and duplicate faces already removed).
    rel_area : float, optional
        A cap triangle whose doubled area is at most ``rel_area`` times its longest edge
        squared is degenerate and dropped: its points all lie on edges of other triangles
        (its own boundary edge and the fan's spokes), so the surface is unchanged.

    Returns
    -------
    tris : (T, 3, 3) float64
        The faces, then the caps of :func:`close_open_boundary` (non-degenerate ones).
    shell : (T,) int32
        Shell label of each triangle: the connected components of "shares an edge" over the
        capped surface. Every edge's triangles share one label, so each shell is closed
        modulo 2 on its own and bounds a well-defined even-odd inside.
    caps : int
        Cap triangles kept.
    degenerate_caps : int
        Cap triangles dropped as degenerate.
    oriented : bool
        The capped surface is consistently oriented: every edge is used as often in one
        direction as in the other (caps are oriented against the face using their edge), so
        its signed ray crossings count the winding number.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    faces = np.asarray(faces, np.int64).reshape(-1, 3)
    n = len(vertices)
    stride = np.int64(2 * n + 2)        # > every vertex index, caps' centroids included
    edges = np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    ukey, inverse, counts = np.unique(edges[:, 0] * stride + edges[:, 1], return_inverse=True,
                                      return_counts=True)
    inverse = inverse.reshape(-1)
    uniq = np.stack([ukey // stride, ukey % stride], axis=1)
    odd = uniq[counts % 2 == 1]
    cap_faces = np.zeros((0, 3), np.int64)
    cap_xyz = np.zeros((0, 3))
    if odd.size:
        graph = coo_matrix((np.ones(len(odd)), (odd[:, 0], odd[:, 1])), shape=(n, n))
        _, label = connected_components(graph, directed=False)
        used = np.unique(odd)
        sums = np.stack([np.bincount(label[used], weights=vertices[used, k], minlength=n)
                         for k in range(3)], axis=1)
        cnt = np.bincount(label[used], minlength=n)
        cap_xyz = sums / np.maximum(cnt, 1)[:, None]
        # orient each cap against the net direction the faces use its edge in
        forward = (faces[:, [0, 1, 2]] < faces[:, [1, 2, 0]]).reshape(-1)
        net = np.bincount(inverse, weights=np.where(forward, 1.0, -1.0), minlength=len(uniq))
        flip = net[counts % 2 == 1] > 0
        first = np.where(flip, odd[:, 1], odd[:, 0])
        second = np.where(flip, odd[:, 0], odd[:, 1])
        cap_faces = np.stack([first, second, n + label[odd[:, 0]]], axis=1)
    allv = np.concatenate([np.asarray(vertices, np.float64), cap_xyz])
    allf = np.concatenate([faces, cap_faces])
    # shells: faces and edges as one bipartite graph, face k joined to its three edges
    e_all = np.sort(allf[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    _, e_inv = np.unique(e_all[:, 0] * stride + e_all[:, 1], return_inverse=True)
    e_inv = e_inv.reshape(-1)
    nf = len(allf)
    ne = int(e_inv.max()) + 1 if e_inv.size else 0
    rows = np.repeat(np.arange(nf), 3)
    g = coo_matrix((np.ones(3 * nf), (rows, nf + e_inv)), shape=(nf + ne, nf + ne))
    _, comp = connected_components(g, directed=False)
    shell = np.unique(comp[:nf], return_inverse=True)[1].astype(np.int32)
    fwd = (allf[:, [0, 1, 2]] < allf[:, [1, 2, 0]]).reshape(-1)
    balance = np.bincount(e_inv, weights=np.where(fwd, 1.0, -1.0), minlength=ne)
    oriented = bool(np.all(balance == 0))
    tris = allv[allf]
    keep = np.ones(nf, bool)
    if len(cap_faces):
        ct = tris[len(faces):]
        area2 = np.linalg.norm(np.cross(ct[:, 1] - ct[:, 0], ct[:, 2] - ct[:, 0]), axis=1)
        longest = np.max(np.linalg.norm(ct - np.roll(ct, 1, axis=1), axis=2), axis=1)
        keep[len(faces):] = area2 > rel_area * longest * longest
    dropped = int(nf - keep.sum())
    return (np.ascontiguousarray(tris[keep]), np.ascontiguousarray(shell[keep]),
            int(len(cap_faces)) - dropped, dropped, oriented)


# --------------------------------------------------------------------------- inside


@nb.njit(cache=True, parallel=True)
def _parity_runs(p: NDArray[np.float64], bounds: NDArray[np.int64], tris: NDArray[np.float64],
                 shell: NDArray[np.int32], u: int, v: int, w: int,
                 origin: NDArray[np.float64], size: float, dims: NDArray[np.int64],
                 start: NDArray[np.int64], items: NDArray[np.int32], eps: float,
                 known: NDArray[np.float64],
                 oriented: bool) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """The per-shell even-odd and winding ray test for points in runs sharing one ray line.

    The line's crossings are found once per run (with the shell and the orientation of
    each crossed triangle); a point is inside when some shell has an odd number of crossings
    above it, or (``oriented`` surfaces) when the signed crossings above it do not sum to 0.
    A line outside the bins crosses nothing when it lies in the binned region or outside
    every triangle's projection (``known`` = region u0, v0, u1, v1, then the surface's);
    otherwise it is ambiguous (retried, finally inside: conservative).
    """
    m = p.shape[0]
    inside = np.zeros(m, np.bool_)
    degenerate = np.zeros(m, np.bool_)
    for r in nb.prange(bounds.size - 1):
        r0, r1 = bounds[r], bounds[r + 1]
        pu, pv = p[r0, u], p[r0, v]
        ju = int(math.floor((pu - origin[0]) / size))
        jv = int(math.floor((pv - origin[1]) / size))
        if ju < 0 or jv < 0 or ju >= dims[0] or jv >= dims[1]:
            in_region = known[0] <= pu <= known[2] and known[1] <= pv <= known[3]
            in_surface = known[4] <= pu <= known[6] and known[5] <= pv <= known[7]
            if not in_region and in_surface:
                for i in range(r0, r1):
                    degenerate[i] = True
            continue
        j = ju * dims[1] + jv
        zs = np.empty(start[j + 1] - start[j])
        sh = np.empty(start[j + 1] - start[j], np.int64)
        sg = np.empty(start[j + 1] - start[j], np.int64)
        nzs = 0
        graze = False
        for k in range(start[j], start[j + 1]):
            t = tris[items[k]]
            au, av = t[0, u] - pu, t[0, v] - pv
            bu, bv = t[1, u] - pu, t[1, v] - pv
            cu, cv = t[2, u] - pu, t[2, v] - pv
            area = (bu - au) * (cv - av) - (bv - av) * (cu - au)
            if area == 0.0:
                continue
            w0 = bu * cv - bv * cu
            w1 = cu * av - cv * au
            w2 = au * bv - av * bu
            l0 = math.hypot(cu - bu, cv - bv)
            l1 = math.hypot(au - cu, av - cv)
            l2 = math.hypot(bu - au, bv - av)
            if area > 0.0:
                ok = w0 >= 0.0 and w1 >= 0.0 and w2 >= 0.0
            else:
                ok = w0 <= 0.0 and w1 <= 0.0 and w2 <= 0.0
            if not ok:
                continue
            if abs(w0) <= eps * l0 or abs(w1) <= eps * l1 or abs(w2) <= eps * l2:
                graze = True
                break
            zs[nzs] = (w0 * t[0, w] + w1 * t[1, w] + w2 * t[2, w]) / area
            sh[nzs] = shell[items[k]]
            sg[nzs] = 1 if area > 0.0 else -1
            nzs += 1
        order = np.argsort(sh[:nzs], kind="mergesort")
        zo = zs[:nzs][order]
        so = sh[:nzs][order]
        go = sg[:nzs][order]
        for i in range(r0, r1):
            if graze:
                degenerate[i] = True
                continue
            pw = p[i, w]
            crossings = 0
            winding = 0
            odd = False
            for k in range(nzs):
                if k > 0 and so[k] != so[k - 1]:
                    if crossings % 2 == 1:
                        odd = True
                    crossings = 0
                if abs(zo[k] - pw) <= eps:
                    degenerate[i] = True
                    break
                if zo[k] > pw:
                    crossings += 1
                    winding += go[k]
            inside[i] = odd or crossings % 2 == 1 or (oriented and winding != 0)
    return inside, degenerate


def _parity_grouped(p: NDArray[np.float64], tris: NDArray[np.float64],
                    shell: NDArray[np.int32], ab: _AxisBins, eps: float,
                    oriented: bool) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """Group the points by their ray line (exact u, v), run :func:`_parity_runs`."""
    order = np.lexsort((p[:, ab.v], p[:, ab.u]))
    q = np.ascontiguousarray(p[order])
    change = (q[1:, ab.u] != q[:-1, ab.u]) | (q[1:, ab.v] != q[:-1, ab.v])
    bounds = np.concatenate([[0], np.flatnonzero(change) + 1, [len(q)]]).astype(np.int64)
    with threads_for(500.0 * len(q)):
        ins, deg = _parity_runs(q, bounds, tris, shell, ab.u, ab.v, ab.w, ab.origin, ab.size,
                                ab.dims, ab.start, ab.items, eps, ab.known, oriented)
    inside = np.empty(len(p), bool)
    degenerate = np.empty(len(p), bool)
    inside[order] = ins
    degenerate[order] = deg
    return inside, degenerate


class _AxisBins:
    """2D bins of triangles projected along one axis (for the ray test).

    Only triangles whose projection meets the region ``[lo, hi]`` (projected) are binned;
    rays from points outside it are reported ambiguous.
    """

    def __init__(self, tris: NDArray[np.float64], axis: int, size: float,
                 lo: NDArray[np.float64] | None = None,
                 hi: NDArray[np.float64] | None = None) -> None:
        self.u, self.v = [k for k in range(3) if k != axis]
        self.w = axis
        uv = [self.u, self.v]
        tlo = tris.min(axis=1)[:, uv] if len(tris) else np.zeros((0, 2))
        thi = tris.max(axis=1)[:, uv] if len(tris) else np.zeros((0, 2))
        if lo is not None and hi is not None and len(tris):
            rlo = np.asarray(lo, np.float64)[uv] - size
            rhi = np.asarray(hi, np.float64)[uv] + size
            sel = np.all((thi >= rlo) & (tlo <= rhi), axis=1)
            self.index = np.flatnonzero(sel).astype(np.int32)
            flo, fhi = tlo.min(axis=0), thi.max(axis=0)
            tlo, thi = tlo[sel], thi[sel]
            glo = np.maximum(tlo.min(axis=0), rlo) if len(tlo) else rlo
            ghi = np.minimum(thi.max(axis=0), rhi) if len(thi) else rlo
        else:
            self.index = np.arange(len(tris), dtype=np.int32)
            glo = tlo.min(axis=0) if len(tlo) else np.zeros(2)
            ghi = thi.max(axis=0) if len(thi) else np.zeros(2)
            rlo, rhi = np.full(2, np.inf), np.full(2, -np.inf)    # no region: none known
            flo, fhi = glo, ghi
        self.known = np.concatenate([rlo, rhi, flo, fhi]).astype(np.float64)
        self.origin = glo
        self.size = size
        self.dims = np.maximum(np.ceil((np.maximum(ghi, glo) - glo) / size).astype(np.int64)
                               + 1, 1)
        z0 = np.zeros((len(tlo), 1))
        ranges = bin_ranges(np.hstack([tlo, z0]), np.hstack([thi, z0]),
                            np.append(self.origin, 0.0), size, np.append(self.dims, 1))
        start, items = fill_bins(ranges, np.append(self.dims, 1))
        self.start = start
        self.items = self.index[items] if len(items) else items

    @property
    def nbytes(self) -> int:
        """Bytes held by the bins."""
        return int(self.start.nbytes + self.items.nbytes + self.index.nbytes)


def inside_parity(tris: NDArray[np.float64], p: NDArray[np.float64], *,
                  axis_bins: list[_AxisBins], eps: float,
                  shell: NDArray[np.int32] | None = None,
                  oriented: bool = False) -> NDArray[np.bool_]:
    """Inside test of points against closed (mod 2) shells: inside any shell counts.

    Parameters
    ----------
    tris : (T, 3, 3) float64
        Surface; each shell's every edge is used an even number of times within the shell.
    p : (M, 3) float64
        Query points.
    axis_bins : list of _AxisBins
        Bins for rays along +Z, +X and +Y, tried in this order.
    eps : float
        A ray passing within ``eps`` of a triangle edge (or a point within ``eps`` of the
        surface) is ambiguous and retried along the next axis; ambiguous on all three axes
        counts as inside (conservative).
    shell : (T,) int32, optional
        Shell label per triangle (:func:`capped_shells`); default one shell.
    oriented : bool, optional
        The surface is consistently oriented (:func:`capped_shells`): the winding number
        (signed crossings) counts too.

    Returns
    -------
    (M,) bool
        Some shell is crossed an odd number of times, or (oriented) the winding number is
        not 0: the point is inside the union of the closed parts, where shells overlap too
        (also when overlapping shells share edges, which joins them into one shell).
    """
    if shell is None:
        shell = np.zeros(len(tris), np.int32)
    out = np.zeros(len(p), bool)
    todo = np.arange(len(p))
    for ab in axis_bins:
        if todo.size == 0:
            break
        # Strategy: points sharing a ray line (grid columns) share its crossings.
        inside, deg = _parity_grouped(np.ascontiguousarray(p[todo]), tris, shell, ab, eps,
                                      oriented)
        out[todo[~deg]] = inside[~deg]
        todo = todo[deg]
    out[todo] = True
    return out


def make_axis_bins(tris: NDArray[np.float64], size: float, *,
                   lo: NDArray[np.float64] | None = None,
                   hi: NDArray[np.float64] | None = None) -> list[_AxisBins]:
    """Ray-test bins along Z, X and Y.

    Parameters
    ----------
    tris : (T, 3, 3) float64
        The surface.
    size : float
        Bin edge length.
    lo, hi : (3,) float64, optional
        The region the query points lie in (e.g. the workspace); only triangles whose
        projection meets it are binned. Default: the whole surface.

    Returns
    -------
    list of _AxisBins
        Three bin sets, rays along +Z first.
    """
    return [_AxisBins(tris, ax, size, lo, hi) for ax in (2, 0, 1)]
