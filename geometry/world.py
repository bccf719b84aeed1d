"""Exact validity checks of the tool against the scene's original shapes.

Design. Every obstacle becomes a *part* with three operations:

* ``margin(p)``: a 1-Lipschitz lower bound of a clearance function that is positive only where
  the tool at ``p`` is clear of the part's surface (primitives: the exact signed distance of
  the Minkowski sum obstacle + tool; meshes: nearest-triangle distance minus the tool's reach,
  capped; point markers: nearest-marker distance minus the reach).
* ``blocked(p)``: exact; the tool at ``p`` touches the part or lies inside it.
* ``hits(a, b)``: exact; the tool swept along ``a -> b`` touches the part's surface.

A segment with free ends is proven free when ``m(a) + m(b) > |b - a|`` (a 1-Lipschitz
function cannot drop to zero in between); only the rest reaches the exact tests. Primitive
margins are convex along a segment, so their exact test is a bracketed golden-section
minimisation with a Lipschitz lower bound. Meshes use double-precision triangle kernels
(:mod:`geometry.shapes`): point/segment/triangle distances for the sphere tool and a 19-axis
separating-axis test for the box (swept along the segment). Every "touch" decision includes
contact within ``tol = 1e-9 * workspace diagonal``, so answers are conservative.

Mesh insides: each mesh is closed modulo 2 first (holes of open shells are capped by a fan of
triangles to the centroid of each boundary component; the caps then count as solid surface),
and a point is inside when a ray along +Z crosses the surface an odd number of times (rays
grazing an edge are retried along +X, then +Y, then counted as inside). A segment between two
free points that touches no triangle cannot enter a closed surface, so segments need no inside
test. :meth:`World.certify` is independent of all of this: it sweeps with python-fcl.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import fcl
import numpy as np
from numpy.typing import NDArray
from scipy.spatial import ConvexHull, cKDTree

from geometry import shapes
from geometry.lattice import point_coordinates
from geometry.scene import (
    BoxObstacle,
    CylinderObstacle,
    MeshObstacle,
    PointObstacle,
    Scene,
    SphereObstacle,
)

__all__ = ["Certificate", "World"]

F64 = NDArray[np.float64]
B = NDArray[np.bool_]
_AXIS = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True, eq=False)
class Certificate:
    """Result of :meth:`World.certify`.

    Attributes
    ----------
    safe : bool
        No segment (and no waypoint) touches an obstacle.
    unsafe_segments : tuple of int
        0-based indices ``k`` of the segments ``path[k] -> path[k+1]`` that touch.
    min_clearance : float
        Smallest distance between the swept tool and any obstacle (0 when touching).
    waypoint_clearance : (K,) float64
        Distance between the tool at each waypoint and the nearest obstacle (0 when touching).
    """

    safe: bool
    unsafe_segments: tuple[int, ...]
    min_clearance: float
    waypoint_clearance: F64


class _Part(Protocol):
    def margin(self, p: F64) -> F64: ...
    def blocked(self, p: F64) -> B: ...
    def hits(self, a: F64, b: F64) -> B: ...


def _norm(x: F64) -> F64:
    return np.sqrt(np.einsum("ij,ij->i", x, x))


class _Convex:
    """A primitive whose margin g is exact, convex and 1-Lipschitz (g <= 0 iff touching)."""

    def __init__(self, g: Any, tol: float) -> None:
        self.g = g
        self.tol = tol

    def margin(self, p: F64) -> F64:
        return np.asarray(self.g(p), np.float64)

    def blocked(self, p: F64) -> B:
        return self.margin(p) <= self.tol

    def hits(self, a: F64, b: F64) -> B:
        # Strategy: vectorised golden-section search on the convex g(a + t(b-a)); the bracket
        # keeps a minimiser, and the Lipschitz bound over the final bracket proves clearance.
        d = b - a
        length = _norm(d)
        lo = np.zeros(len(a))
        hi = np.ones(len(a))
        phi = (np.sqrt(5.0) - 1) / 2
        x1 = hi - phi * (hi - lo)
        x2 = lo + phi * (hi - lo)
        f1 = self.margin(a + x1[:, None] * d)
        f2 = self.margin(a + x2[:, None] * d)
        best = np.minimum(np.minimum(f1, f2),
                          np.minimum(self.margin(a), self.margin(b)))
        for _ in range(64):
            left = f1 < f2
            hi = np.where(left, x2, hi)
            lo = np.where(left, lo, x1)
            nx1 = np.where(left, hi - phi * (hi - lo), x2)
            nx2 = np.where(left, x1, lo + phi * (hi - lo))
            nf1 = np.where(left, self.margin(a + nx1[:, None] * d), f2)
            nf2 = np.where(left, f1, self.margin(a + nx2[:, None] * d))
            x1, x2, f1, f2 = nx1, nx2, nf1, nf2
            best = np.minimum(best, np.minimum(f1, f2))
        ends = np.minimum(self.margin(a + lo[:, None] * d), self.margin(a + hi[:, None] * d))
        lower = ends - length * (hi - lo)
        return (best <= self.tol) | (lower <= self.tol)


def _box_sdf(p: F64, lo: F64, hi: F64) -> F64:
    c = (lo + hi) / 2
    q = np.abs(p - c) - (hi - lo) / 2
    return _norm(np.maximum(q, 0.0)) + np.minimum(q.max(axis=1), 0.0)


def _primitive(ob: Any, tool_kind: str, size: F64, tol: float) -> _Convex:
    if tool_kind == "sphere":
        r = float(size[0])
        if isinstance(ob, BoxObstacle):
            return _Convex(lambda p: _box_sdf(p, ob.min, ob.max) - r, tol)
        if isinstance(ob, SphereObstacle):
            return _Convex(lambda p: _norm(p - ob.center) - ob.radius - r, tol)
        k = _AXIS[ob.axis]
        rad = [i for i in range(3) if i != k]

        def cyl(p: F64) -> F64:
            q = p - ob.center
            d = np.stack([np.hypot(q[:, rad[0]], q[:, rad[1]]) - ob.radius,
                          np.abs(q[:, k]) - ob.height / 2], axis=1)
            return _norm(np.maximum(d, 0.0)) + np.minimum(d.max(axis=1), 0.0) - r
        return _Convex(cyl, tol)
    h = size
    if isinstance(ob, BoxObstacle):
        return _Convex(lambda p: _box_sdf(p, ob.min - h, ob.max + h), tol)
    if isinstance(ob, SphereObstacle):
        return _Convex(lambda p: _norm(np.maximum(np.abs(p - ob.center) - h, 0.0))
                       - ob.radius, tol)
    k = _AXIS[ob.axis]
    rad = [i for i in range(3) if i != k]

    def cylb(p: F64) -> F64:
        q = np.abs(p - ob.center)
        axial = q[:, k] - ob.height / 2 - h[k]
        radial = np.hypot(np.maximum(q[:, rad[0]] - h[rad[0]], 0.0),
                          np.maximum(q[:, rad[1]] - h[rad[1]], 0.0)) - ob.radius
        return np.maximum(axial, radial)
    return _Convex(cylb, tol)


class _Markers:
    """The paper's point obstacles: the tool may not touch these centre points."""

    def __init__(self, centres: F64, tool_kind: str, size: F64, tol: float) -> None:
        self.c = centres
        self.tree = cKDTree(centres)
        self.box = tool_kind == "box"
        self.h = size if self.box else np.zeros(3)
        self.rho = float(np.linalg.norm(size)) if self.box else float(size[0])
        self.tol = tol

    def margin(self, p: F64) -> F64:
        d, _ = self.tree.query(p)
        return np.asarray(d, np.float64) - self.rho

    def blocked(self, p: F64) -> B:
        m = self.margin(p)
        out = m <= self.tol
        if self.box and out.any():
            idx = np.flatnonzero(out)
            out[idx] = self.hits(p[idx], p[idx])
        return out

    def hits(self, a: F64, b: F64) -> B:
        # Strategy: candidate markers within reach of the segment via one ball query around
        # each midpoint, flattened, then an exact segment test per (segment, marker) pair.
        mid = (a + b) / 2
        rad = _norm(b - a) / 2 + self.rho + 2 * self.tol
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
            touch = _norm(pa + t[:, None] * d - c) <= self.rho + self.tol
        np.logical_or.at(out, seg, touch)
        return out


class _Mesh:
    """A triangle mesh (with its holes capped): exact kernels over binned triangles."""

    def __init__(self, tris: F64, tool_kind: str, size: F64, tol: float, step: float) -> None:
        self.tris = tris
        self.box = tool_kind == "box"
        self.h = size.copy() if self.box else np.zeros(3)
        self.rho = float(np.linalg.norm(size)) if self.box else float(size[0])
        self.tol = tol
        self.step = step
        reach = self.rho + 0.51 * step + 2 * tol
        self.bins = shapes.TriangleBins(tris, reach=reach, size=max(reach / 2, 1e-9))
        self.lo = tris.reshape(-1, 3).min(axis=0)
        self.hi = tris.reshape(-1, 3).max(axis=0)
        extent = float(np.max(self.hi - self.lo))
        edge = float(np.median(np.linalg.norm(tris[:, 1] - tris[:, 0], axis=1)))
        self.axis_bins = shapes.make_axis_bins(tris, max(2 * edge, extent / 256, 1e-9))
        self.eps = 1e-10 * max(extent, 1e-9)

    def _query(self, p: F64) -> tuple[B, F64]:
        return shapes.point_query(self.bins, p, box=self.box, h=self.h, rho=self.rho,
                                  tol=self.tol)

    def margin(self, p: F64) -> F64:
        hit, dist = self._query(p)
        return np.where(hit, -1.0, dist - self.rho)

    def blocked(self, p: F64) -> B:
        hit, _ = self._query(p)
        cand = np.flatnonzero(~hit & np.all((p >= self.lo) & (p <= self.hi), axis=1))
        if cand.size:
            hit[cand] = shapes.inside_parity(self.tris, p[cand], axis_bins=self.axis_bins,
                                             eps=self.eps)
        return hit

    def hits(self, a: F64, b: F64) -> B:
        # Strategy: cut segments into pieces no longer than `step` (so one bin lists every
        # triangle a piece can touch), prove most pieces clear by the Lipschitz bound on the
        # piece ends, run the exact kernel on the rest, and OR the pieces per segment.
        length = _norm(b - a)
        n = np.maximum(np.ceil(length / self.step).astype(np.int64), 1)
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


class World:
    """Collision queries of the scene's tool against the scene's obstacles.

    Parameters
    ----------
    scene : Scene
        A parsed scene; point obstacles become markers at their cell centres.
    """

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        self.tool = scene.tool
        diag = float(np.linalg.norm(scene.workspace_max - scene.workspace_min))
        self.tol = 1e-9 * diag
        step = float(np.sqrt(3.0) * scene.pitch.max() * 1.001)
        kind, size = scene.tool.kind, np.asarray(scene.tool.size, np.float64)
        self.parts: list[_Part] = []
        self._meshes: list[_Mesh] = []
        marker_idx: list[NDArray[np.int64]] = []
        for ob in scene.obstacles:
            if isinstance(ob, MeshObstacle):
                v = np.asarray(ob.mesh.vertices, np.float64)
                f = np.asarray(ob.mesh.faces, np.int64)
                tris = np.concatenate([v[f], shapes.close_open_boundary(v, f)])
                mesh = _Mesh(tris, kind, size, self.tol, step)
                self.parts.append(mesh)
                self._meshes.append(mesh)
            elif isinstance(ob, PointObstacle):
                marker_idx.append(ob.indices)
            elif isinstance(ob, BoxObstacle | SphereObstacle | CylinderObstacle):
                self.parts.append(_primitive(ob, kind, size, self.tol))
        self.markers = np.zeros((0, 3))
        if marker_idx:
            idx = np.unique(np.concatenate(marker_idx))
            centres = point_coordinates(scene.workspace_min, scene.workspace_max,
                                        scene.cells)[idx]
            self.markers = centres
            self.parts.append(_Markers(centres, kind, size, self.tol))
        self._fcl: list[fcl.CollisionObject] | None = None

    # ------------------------------------------------------------------ fast queries

    def margins(self, p: F64) -> F64:
        """1-Lipschitz lower bound of the tool's clearance; > 0 proves the tool clear.

        Parameters
        ----------
        p : (M, 3) float64
            Tool centres.

        Returns
        -------
        (M,) float64
            ``min`` over obstacles of each part's margin (``inf`` without obstacles). Mesh
            interiors are not included (see :meth:`points_blocked`).
        """
        p = np.ascontiguousarray(p, np.float64).reshape(-1, 3)
        out = np.full(len(p), np.inf)
        for part in self.parts:
            np.minimum(out, part.margin(p), out=out)
        return out

    def points_blocked(self, p: F64) -> B:
        """The tool placed at each point touches or lies inside an obstacle.

        Parameters
        ----------
        p : (M, 3) float64
            Tool centres.

        Returns
        -------
        (M,) bool
            True where blocked (contact within ``tol`` counts as touching).
        """
        p = np.ascontiguousarray(p, np.float64).reshape(-1, 3)
        out = np.zeros(len(p), bool)
        for part in self.parts:
            todo = np.flatnonzero(~out)
            if todo.size == 0:
                break
            out[todo] = part.blocked(p[todo])
        return out

    def _edges(self, a: F64, b: F64, ma: F64, mb: F64, free: B) -> B:
        length = _norm(b - a)
        # Strategy: one vectorised Lipschitz test with the combined margin settles most
        # segments; each part then runs its exact test only where its own bound fails.
        amb = free & ~((ma > 0) & (mb > 0) & (ma + mb > length + 2 * self.tol))
        idx = np.flatnonzero(amb)
        for part in self.parts:
            if idx.size == 0:
                break
            pa, pb = a[idx], b[idx]
            qa, qb = part.margin(pa), part.margin(pb)
            sure = (qa > 0) & (qb > 0) & (qa + qb > length[idx] + 2 * self.tol)
            check = idx[~sure]
            if check.size:
                bad = part.hits(a[check], b[check])
                free[check[bad]] = False
                idx = idx[free[idx]]
        return free

    def segments_free(self, a: F64, b: F64) -> B:
        """The tool swept along each straight segment ``a -> b`` touches nothing.

        Parameters
        ----------
        a, b : (M, 3) float64
            Segment ends (any length).

        Returns
        -------
        (M,) bool
            True only where the swept tool is provably clear (never free when it touches).
        """
        a = np.ascontiguousarray(a, np.float64).reshape(-1, 3)
        b = np.ascontiguousarray(b, np.float64).reshape(-1, 3)
        free = ~(self.points_blocked(a) | self.points_blocked(b))
        return self._edges(a, b, self.margins(a), self.margins(b), free)

    def edges_free(self, points: F64, src: NDArray[np.integer], dst: NDArray[np.integer], *,
                   blocked: B | None = None) -> B:
        """:meth:`segments_free` for segments between rows of ``points`` (margins shared).

        Parameters
        ----------
        points : (N, 3) float64
            Tool centres, e.g. the grid's movement points.
        src, dst : (E,) int
            0-based row indices; segment ``k`` runs ``points[src[k]] -> points[dst[k]]``.
        blocked : (N,) bool, optional
            :meth:`points_blocked` of ``points`` if already known.

        Returns
        -------
        (E,) bool
            True where the swept tool is provably clear.
        """
        points = np.ascontiguousarray(points, np.float64).reshape(-1, 3)
        if blocked is None:
            blocked = self.points_blocked(points)
        m = self.margins(points)
        free = ~(blocked[src] | blocked[dst])
        if not self.parts:
            return free
        length = _norm(points[dst] - points[src])
        amb = free & ~((m[src] > 0) & (m[dst] > 0) & (m[src] + m[dst] > length + 2 * self.tol))
        idx = np.flatnonzero(amb)
        if idx.size:
            sub = self._edges(points[src[idx]], points[dst[idx]], m[src[idx]], m[dst[idx]],
                              np.ones(idx.size, bool))
            free[idx] = sub
        return free

    # ------------------------------------------------------------------ certification

    def _fcl_objects(self) -> list[fcl.CollisionObject]:
        if self._fcl is None:
            objs = []
            for ob in self.scene.obstacles:
                if isinstance(ob, MeshObstacle):
                    v = np.asarray(ob.mesh.vertices, np.float64)
                    f = np.asarray(ob.mesh.faces, np.int64)
                    caps = shapes.close_open_boundary(v, f)
                    verts = np.concatenate([v, caps.reshape(-1, 3)])
                    faces = np.concatenate([f, len(v) + np.arange(3 * len(caps)).reshape(-1, 3)])
                    model = fcl.BVHModel()
                    model.beginModel(len(verts), len(faces))
                    model.addSubModel(verts, faces.astype(np.int32))
                    model.endModel()
                    objs.append(fcl.CollisionObject(model))
                elif isinstance(ob, BoxObstacle):
                    objs.append(fcl.CollisionObject(
                        fcl.Box(*(ob.max - ob.min)), fcl.Transform((ob.min + ob.max) / 2)))
                elif isinstance(ob, SphereObstacle):
                    objs.append(fcl.CollisionObject(fcl.Sphere(max(ob.radius, 1e-12)),
                                                    fcl.Transform(ob.center)))
                elif isinstance(ob, CylinderObstacle):
                    objs.append(fcl.CollisionObject(fcl.Cylinder(ob.radius, ob.height),
                                                    fcl.Transform(_rot_z_to(_unit(ob.axis)),
                                                                  ob.center)))
            for c in self.markers:
                objs.append(fcl.CollisionObject(fcl.Sphere(1e-12), fcl.Transform(c)))
            self._fcl = objs
        return self._fcl

    def _sweep(self, a: F64, b: F64) -> fcl.CollisionObject:
        d = b - a
        length = float(np.linalg.norm(d))
        mid = (a + b) / 2
        if self.tool.kind == "sphere":
            r = max(float(self.tool.size[0]), 1e-12)
            if length == 0.0:
                return fcl.CollisionObject(fcl.Sphere(r), fcl.Transform(mid))
            return fcl.CollisionObject(fcl.Capsule(r, length),
                                       fcl.Transform(_rot_z_to(d / length), mid))
        h = np.maximum(np.asarray(self.tool.size, np.float64), 1e-12)
        if length == 0.0:
            return fcl.CollisionObject(fcl.Box(*(2 * h)), fcl.Transform(mid))
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1)
                            for sz in (-1, 1)]) * h
        pts = np.concatenate([corners + a - mid, corners + b - mid])
        hull = ConvexHull(pts)
        verts = pts[hull.vertices]
        remap = -np.ones(len(pts), np.int64)
        remap[hull.vertices] = np.arange(len(hull.vertices))
        faces = []
        for simplex, eq in zip(hull.simplices, hull.equations, strict=True):
            i, j, k = remap[simplex]
            n = np.cross(verts[j] - verts[i], verts[k] - verts[i])
            if np.dot(n, eq[:3]) < 0:
                j, k = k, j
            faces += [3, i, j, k]
        return fcl.CollisionObject(fcl.Convex(verts, len(hull.simplices),
                                              np.asarray(faces, np.int64)),
                                   fcl.Transform(mid))

    def _clearance(self, tool: fcl.CollisionObject) -> tuple[bool, float]:
        best = np.inf
        for obj in self._fcl_objects():
            res = fcl.CollisionResult()
            if fcl.collide(tool, obj, fcl.CollisionRequest(), res):
                return True, 0.0
            dist = fcl.distance(tool, obj, fcl.DistanceRequest(), fcl.DistanceResult())
            best = min(best, max(float(dist), 0.0))
        return False, float(best)

    def certify(self, path: F64) -> Certificate:
        """Check a polyline with python-fcl against the original shapes (no grid data).

        Parameters
        ----------
        path : (K, 3) float64
            Waypoints of the tool centre.

        Returns
        -------
        Certificate
            Segments whose swept tool (capsule for the sphere, convex hull of the box at both
            ends for the box) collides, or whose ends lie inside a mesh, are unsafe; clearances
            are FCL distances (0 when touching or inside).
        """
        path = np.asarray(path, np.float64).reshape(-1, 3)
        inside = np.zeros(len(path), bool)
        for mesh in self._meshes:
            box = np.all((path >= mesh.lo) & (path <= mesh.hi), axis=1)
            if box.any():
                inside[box] |= shapes.inside_parity(mesh.tris, path[box],
                                                    axis_bins=mesh.axis_bins, eps=mesh.eps)
        wp = np.empty(len(path))
        for i, p in enumerate(path):
            hit, dist = self._clearance(self._sweep(p, p))
            wp[i] = 0.0 if hit or inside[i] else dist
        unsafe = []
        min_clear = float(wp.min()) if len(wp) else np.inf
        for k in range(len(path) - 1):
            hit, dist = self._clearance(self._sweep(path[k], path[k + 1]))
            if hit or inside[k] or inside[k + 1]:
                unsafe.append(k)
                dist = 0.0
            min_clear = min(min_clear, dist)
        return Certificate(safe=not unsafe and bool(np.all(wp > 0.0)),
                           unsafe_segments=tuple(unsafe), min_clearance=float(min_clear),
                           waypoint_clearance=wp)


def _unit(axis: str) -> F64:
    out = np.zeros(3)
    out[_AXIS[axis]] = 1.0
    return out


def _rot_z_to(d: F64) -> F64:
    """Rotation matrix taking +Z to the unit vector d."""
    z = np.array([0.0, 0.0, 1.0])
    v = np.cross(z, d)
    c = float(np.dot(z, d))
    if np.linalg.norm(v) < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + vx + vx @ vx / (1 + c)
