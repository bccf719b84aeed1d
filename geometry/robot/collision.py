"""The arm's bodies (and an optional tool mesh) against a scene's obstacles.

Two answers per configuration, both in the scene frame (the robot's base placed by a pose):

* :meth:`ArmCollider.screen`: fast and conservative. Every body is covered by spheres (every
  point of its surface lies inside one), in two levels: about ten coarse spheres per body,
  each with the fine spheres that cover its part of the surface. A sphere is clear when the
  obstacles' distance at its centre exceeds its radius plus the margin; a coarse sphere that
  is not clear is decided by its fine spheres. Distances are lower bounds of the exact
  point distances to the original shapes: primitives' exact signed distance; for meshes the
  distance to the bounding box, then a signed-distance grid with the 1-Lipschitz bound,
  then (fine spheres only) the nearest triangle and the scene's ray-parity inside test;
  point markers by a k-d tree. So ``clear`` is never True where the bodies touch an
  obstacle: screening never admits what the exact check refuses. The reported clearance is
  a lower bound (by up to a sphere's slack, about the fine spheres' radius).
* :meth:`ArmCollider.clearances`: each body's distance to the obstacles by python-fcl (the
  scene's own FCL objects, :func:`geometry.collision.certify.fcl_objects`): collision test,
  then distance, less :data:`FCL_SLACK` (python-fcl's distance may overestimate by about a
  micrometre), 0 when touching or when a body and an obstacle contain one another.

Body index ``b``: the model's bodies 0..6 (0 the base link, static), then the tool mesh (7).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import fcl
import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from antpath.geometry import inside, shapes
from antpath.geometry.collision.certify import fcl_objects
from antpath.geometry.collision.parts import primitive
from antpath.geometry.collision.primitives import prim_margin
from antpath.geometry.collision.world import World
from antpath.geometry.errors import RobotError
from antpath.geometry.robot.kinematics import IKSolutions, Kinematics, invert_pose
from antpath.geometry.scene import BoxObstacle, CylinderObstacle, SphereObstacle
from antpath.geometry.threads import threads_for

__all__ = ["ArmCollider", "FCL_SLACK", "Screen", "SphereSet", "cover_spheres"]

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]
B = NDArray[np.bool_]

#: Configurations screened per chunk (bounds the temporaries of one screening call).
_CHUNK = 1024

#: Subtracted from python-fcl's distances (its GJK tolerance overestimates by up to ~1 um).
FCL_SLACK = 1e-6


@dataclass(frozen=True, eq=False)
class SphereSet:
    """Spheres covering one surface, in two levels.

    Attributes
    ----------
    centres, radii : (S, 3), (S,) float64
        Coarse spheres.
    fine_centres, fine_radii : (K, 3), (K,) float64
        Fine spheres; those of coarse sphere ``s`` are ``ptr[s]:ptr[s + 1]``.
    ptr : (S + 1,) int64
        Offsets into the fine spheres.
    """

    centres: F64
    radii: F64
    fine_centres: F64
    fine_radii: F64
    ptr: I64


def _farthest_cover(points: F64, radius: float) -> tuple[F64, I64]:
    """Centres (a subset of the points) such that every point is within ``radius`` of one.

    Strategy: farthest-point sampling, one vectorised distance update per new centre.
    Returns the centres and each point's nearest centre.
    """
    first = int(np.argmin(np.linalg.norm(points - points.mean(axis=0), axis=1)))
    centres = [first]
    dist = np.linalg.norm(points - points[first], axis=1)
    owner = np.zeros(len(points), np.int64)
    while True:
        far = int(np.argmax(dist))
        if dist[far] <= radius:
            break
        d = np.linalg.norm(points - points[far], axis=1)
        closer = d < dist
        owner[closer] = len(centres)
        dist = np.minimum(dist, d)
        centres.append(far)
    return points[centres], owner


def cover_spheres(vertices: F64, faces: I64, *, coarse: float = 0.12, fine: float = 0.03,
                  edge: float | None = None) -> SphereSet:
    """Two levels of spheres covering every point of a triangle surface.

    Parameters
    ----------
    vertices : (V, 3) float64
        Surface vertices.
    faces : (F, 3) int64
        Triangles.
    coarse, fine : float, optional
        Target radii of the two levels (metres).
    edge : float, optional
        Triangles are subdivided until no edge is longer (default ``fine / 3``).

    Returns
    -------
    SphereSet
        Each sphere's radius is the farthest subdivided vertex it owns plus the longest
        subdivided edge: every surface point lies within its longest edge of each corner of
        its triangle, so it lies inside the sphere that owns that corner.
    """
    edge = fine / 3 if edge is None else float(edge)
    v, f = trimesh.remesh.subdivide_to_size(np.asarray(vertices, np.float64),
                                            np.asarray(faces, np.int64), max_edge=edge,
                                            max_iter=30)
    v = np.asarray(v, np.float64)
    f = np.asarray(f, np.int64)
    tri = v[f]
    slack = float(np.max(np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2)))
    used = np.unique(f)
    pts = v[used]
    cen, owner = _farthest_cover(pts, coarse)
    radii = np.array([np.linalg.norm(pts[owner == s] - cen[s], axis=1).max()
                      for s in range(len(cen))]) + slack
    fc, fr, ptr = [], [], [0]
    for s in range(len(cen)):
        own = pts[owner == s]
        c2, o2 = _farthest_cover(own, fine)
        r2 = np.array([np.linalg.norm(own[o2 == k] - c2[k], axis=1).max()
                       for k in range(len(c2))]) + slack
        fc.append(c2)
        fr.append(r2)
        ptr.append(ptr[-1] + len(c2))
    return SphereSet(centres=np.ascontiguousarray(cen), radii=radii,
                     fine_centres=np.ascontiguousarray(np.concatenate(fc)),
                     fine_radii=np.concatenate(fr), ptr=np.asarray(ptr, np.int64))


@dataclass(frozen=True, eq=False)
class Screen:
    """Result of :meth:`ArmCollider.screen`.

    Attributes
    ----------
    clear : (N,) bool
        Every body keeps more than the margin from every obstacle (conservative).
    clearance : (N,) float64
        A lower bound of the least distance between any body and any obstacle (negative
        where a sphere's centre is inside an obstacle or closer than its radius).
    body : (N,) int64
        The body where that lower bound was found.
    """

    clear: B
    clearance: F64
    body: I64


class _MeshField:
    """Distance lower bounds to one mesh obstacle, in three stages.

    1. the distance to the mesh's bounding box (a lower bound; outside it nothing is inside);
    2. a grid of the exact signed distance (negative inside, capped at ``reach``) at nodes
       ``step`` apart around the mesh: ``sd(p) >= sd(node) - |p - node|`` (the signed
       distance to a closed surface is 1-Lipschitz);
    3. the exact nearest-triangle distance (binned within ``reach``) and the ray-parity
       inside test, for the points the first two leave undecided.
    """

    def __init__(self, mesh: Any, lo: F64, hi: F64, reach: float, near: float,
                 step: float) -> None:
        self.mesh = mesh
        self.bins = shapes.TriangleBins(mesh.tris, reach=reach, size=reach / 2, lo=lo, hi=hi)
        # bins of a short reach for the fine spheres' questions (fewer triangles per bin)
        self.near = shapes.TriangleBins(mesh.tris, reach=near, size=near / 2, lo=lo, hi=hi)
        extent = float(np.max(mesh.hi - mesh.lo))
        edge = float(np.median(np.linalg.norm(mesh.tris[:, 1] - mesh.tris[:, 0], axis=1)))
        self.axis_bins = inside.make_axis_bins(mesh.tris, max(2 * edge, extent / 256, 1e-9),
                                               lo=lo, hi=hi)
        self.step = float(step)
        g_lo = np.maximum(mesh.lo - reach - step, lo)
        g_hi = np.maximum(np.minimum(mesh.hi + reach + step, hi), g_lo)
        self.g_lo = g_lo
        self.dims = np.floor((g_hi - g_lo) / step).astype(np.int64) + 1
        axes = [g_lo[i] + step * np.arange(self.dims[i]) for i in range(3)]
        nodes = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
        # the grid's nodes: exact distances, signed by the inside test
        self.grid = self._exact(nodes, np.full(len(nodes), -np.inf))

    def _exact(self, p: F64, need: F64) -> F64:
        mesh = self.mesh
        # Strategy: points whose question is within the short reach use the short bins
        dist = np.empty(len(p))
        short = need < self.near.reach
        for sel, bins in ((short, self.near), (~short, self.bins)):
            if sel.any():
                # a triangle within the least `need` settles a point at once (its distance
                # is then reported as 0, a lower bound, which fails every question)
                rho = max(float(need[sel].min()), 0.0)
                hit, d = shapes.point_query(bins, p[sel], box=False, h=np.zeros(3), rho=rho,
                                            tol=0.0)
                d[hit] = 0.0
                dist[sel] = d
        look = np.flatnonzero((dist > need) & np.all((p >= mesh.lo) & (p <= mesh.hi), axis=1))
        if look.size:
            ins = inside.inside_parity(mesh.tris, p[look], axis_bins=self.axis_bins,
                                       eps=mesh.eps, shell=mesh.shell, oriented=mesh.oriented)
            dist[look[ins]] = -dist[look[ins]]
        return dist

    def distance(self, p: F64, need: F64, exact: bool = True) -> F64:
        mesh = self.mesh
        gap = np.maximum(np.maximum(mesh.lo - p, p - mesh.hi), 0.0)
        out = np.sqrt(np.einsum("ij,ij->i", gap, gap))
        # Strategy: each stage only sees the points the cheaper one before left undecided
        todo = np.flatnonzero(out <= need)
        if not todo.size:
            return out
        q = p[todo]
        k = np.rint((q - self.g_lo) / self.step).astype(np.int64)
        ing = np.all((k >= 0) & (k < self.dims), axis=1)
        k = np.clip(k, 0, self.dims - 1)
        node = self.g_lo + k * self.step
        flat = (k[:, 0] * self.dims[1] + k[:, 1]) * self.dims[2] + k[:, 2]
        lb = np.where(ing, self.grid[flat] - np.linalg.norm(q - node, axis=1), -np.inf)
        out[todo] = lb
        rest = todo[lb <= need[todo]]
        if rest.size and exact:
            out[rest] = self._exact(p[rest], need[rest])
        return out


class _Field:
    """Lower bounds of the distance from points to the obstacles (negative inside)."""

    def __init__(self, world: World, lo: F64, hi: F64, reach: float, near: float,
                 step: float) -> None:
        scene = world.scene
        self.prims = []
        for ob in scene.obstacles:
            if isinstance(ob, BoxObstacle | SphereObstacle | CylinderObstacle):
                p = primitive(ob, "sphere", np.zeros(1), 0.0)
                self.prims.append((p.code, p.prm))
        self.meshes = [_MeshField(mesh, lo, hi, reach, near, step) for mesh in world.meshes]
        self.markers = cKDTree(world.markers) if len(world.markers) else None

    def distance(self, p: F64, need: F64, *, exact: bool = True) -> F64:
        """Distance lower bounds at points (M, 3).

        ``need`` (M,): a bound above ``need`` is all a caller asks; points are looked at
        more closely (and for mesh interiors) only where the cheaper bounds do not exceed it.
        ``exact=False`` stops at the grids (a weaker bound, possibly ``-inf``, near meshes).
        """
        p = np.ascontiguousarray(p, np.float64)
        need = np.broadcast_to(np.asarray(need, np.float64), (len(p),))
        out = np.full(len(p), np.inf)
        for code, prm in self.prims:
            with threads_for(50.0 * len(p)):
                np.minimum(out, prim_margin(code, prm, p), out=out)
        for mf in self.meshes:
            np.minimum(out, mf.distance(p, need, exact), out=out)
        if self.markers is not None:
            d, _ = self.markers.query(p)
            np.minimum(out, np.asarray(d, np.float64), out=out)
        return out


class ArmCollider:
    """Collision checks of an arm (and its tool mesh) placed in a scene.

    Parameters
    ----------
    kinematics : Kinematics
        The arm.
    world : World
        The scene's collision world (scene frame).
    base : (4, 4) float64, optional
        The robot's base frame in the scene (default identity).
    tool_mesh : tuple of ((V, 3) float64, (F, 3) int64), optional
        The tool's body in the flange frame; checked like a link (body 7).
    margin : float, optional
        Distance every body must keep (metres; default 0).
    check_base : bool, optional
        Check body 0 (the static base link) too (default True).
    coarse, fine : float, optional
        Target sphere radii of the screening (metres).
    grid_step : float, optional
        Node spacing of the mesh obstacles' signed-distance grids (metres).
    exact_near : bool, optional
        Settle fine spheres the grids leave undecided by exact triangle distances (default
        True). False refuses them instead: faster, and more conservative by at most about
        ``sqrt(3) * grid_step`` of clearance near meshes.
    """

    def __init__(self, kinematics: Kinematics, world: World, *, base: F64 | None = None,
                 tool_mesh: tuple[F64, I64] | None = None, margin: float = 0.0,
                 check_base: bool = True, coarse: float = 0.12, fine: float = 0.03,
                 grid_step: float = 0.02, exact_near: bool = True) -> None:
        self.kin = kinematics
        self.world = world
        self.base = np.eye(4) if base is None else np.asarray(base, np.float64).reshape(4, 4)
        self.margin = float(margin)
        self.exact_near = bool(exact_near)
        model = kinematics.model
        surfaces = [(b.vertices, b.faces) for b in model.bodies]
        if tool_mesh is not None:
            tv = np.asarray(tool_mesh[0], np.float64).reshape(-1, 3)
            tf = np.asarray(tool_mesh[1], np.int64).reshape(-1, 3)
            if not len(tf):
                raise RobotError("the tool mesh has no triangles", field="robot.tool_mesh")
            surfaces.append((tv, tf))
        self.n_bodies = len(surfaces)
        # the body each surface rides on: the model's own, the tool on the flange
        self.frame = np.array(list(range(model.n_bodies)) + [model.n_bodies - 1]
                              * (self.n_bodies - model.n_bodies), np.int64)
        checked = [b for b, (_, f) in enumerate(surfaces) if len(f) and (b or check_base)]
        self.checked = np.asarray(checked, np.int64)
        self.spheres = {b: cover_spheres(*surfaces[b], coarse=coarse, fine=fine)
                        for b in checked}
        self.surfaces = surfaces
        # Strategy: all coarse spheres in one array with their body, all fine ones likewise
        sb = [(b, s) for b, s in self.spheres.items()]
        self._c_body = np.concatenate([np.full(len(s.radii), b) for b, s in sb])
        self._c_cen = np.concatenate([s.centres for _, s in sb])
        self._c_rad = np.concatenate([s.radii for _, s in sb])
        offs = np.cumsum([0] + [len(s.fine_radii) for _, s in sb])
        self._f_cen = np.concatenate([s.fine_centres for _, s in sb])
        self._f_rad = np.concatenate([s.fine_radii for _, s in sb])
        self._f_body = np.concatenate([np.full(len(s.fine_radii), b) for b, s in sb])
        self._ptr = np.concatenate([s.ptr[:-1] + o for (_, s), o in zip(sb, offs[:-1], strict=True)]
                                   + [np.array([offs[-1]])])
        # a bound of every body point's distance from the base origin, for the bins' region
        extent = max(float(np.linalg.norm(v, axis=1).max()) if len(v) else 0.0
                     for v, _ in surfaces)
        arm = float(np.linalg.norm(model.origins[:, :3, 3], axis=1).sum()) + extent
        reach = float(self._c_rad.max()) + max(self.margin, 0.0) + 0.02
        self.reach = reach
        c = self.base[:3, 3]
        lo, hi = c - arm - reach, c + arm + reach
        near = float(self._f_rad.max()) + max(self.margin, 0.0) + 0.01
        self._field = _Field(world, lo, hi, reach, near, grid_step)
        self._fcl_bodies: list[fcl.CollisionObject | None] | None = None

    # ------------------------------------------------------------------ poses

    def body_poses(self, q: F64) -> F64:
        """(N, n_bodies, 4, 4) float64: every body's pose in the scene frame."""
        f = self.kin.forward(q)
        poses = self.base @ f
        return poses[:, self.frame]

    def _place(self, poses: F64, body: I64, cen: F64) -> F64:
        """Points ``cen`` (S, 3) of bodies ``body`` (S,) placed by ``poses`` -> (N, S, 3)."""
        out = np.empty((len(poses), len(body), 3))
        # Strategy: one batched matrix product per body (its points are contiguous)
        for b in np.unique(body):
            sel = np.flatnonzero(body == b)
            r = poses[:, b, :3, :3]
            out[:, sel] = np.matmul(r, cen[sel].T).transpose(0, 2, 1) + poses[:, b, None, :3, 3]
        return out

    # ------------------------------------------------------------------ screening

    def screen(self, q: F64) -> Screen:
        """Conservative clear/blocked of many configurations.

        Parameters
        ----------
        q : (N, 6) float64
            Joint angles.

        Returns
        -------
        Screen
        """
        q = np.asarray(q, np.float64).reshape(-1, 6)
        lb = self._sphere_bounds(q)
        n = len(q)
        k = np.argmin(lb, axis=1) if lb.shape[1] else np.zeros(n, np.int64)
        low = lb[np.arange(n), k] if lb.shape[1] else np.full(n, np.inf)
        return Screen(clear=low > self.margin, clearance=low,
                      body=self._c_body[k] if lb.shape[1] else np.zeros(n, np.int64))

    def body_bounds(self, q: F64) -> F64:
        """Per body a lower bound of its clearance, from the screening's spheres.

        Parameters
        ----------
        q : (N, 6) float64
            Joint angles.

        Returns
        -------
        (N, n_bodies) float64
            The least sphere bound of each body (a coarse sphere's where it keeps more than
            the margin, else its fine spheres'); ``inf`` for unchecked bodies. A valid lower
            bound of the body's exact distance to the obstacles (the motion certificate
            may use it in place of :meth:`clearances`).
        """
        q = np.asarray(q, np.float64).reshape(-1, 6)
        lb = self._sphere_bounds(q)
        out = np.full((len(q), self.n_bodies), np.inf)
        for b in self.checked.tolist():
            sel = self._c_body == b
            if sel.any():
                out[:, b] = lb[:, sel].min(axis=1)
        return out

    def _sphere_bounds(self, q: F64) -> F64:
        """(N, S) lower bounds of the coarse spheres' clearances (fine where they fail)."""
        if len(q) > _CHUNK:
            # Strategy: chunks keep the per-sphere temporaries in cache
            return np.concatenate([self._sphere_bounds(q[i:i + _CHUNK])
                                   for i in range(0, len(q), _CHUNK)])
        n = len(q)
        poses = self.body_poses(q)
        # Strategy: coarse spheres of every configuration in one distance query; only the
        # (configuration, coarse sphere) pairs that fail go on to their fine spheres, again
        # in one query.
        pc = self._place(poses, self._c_body, self._c_cen)             # (N, S, 3)
        need = np.broadcast_to(self._c_rad + self.margin, pc.shape[:2]).ravel()
        # coarse spheres near a mesh are not measured exactly: their fine spheres are
        lb = self._field.distance(pc.reshape(-1, 3), need, exact=False).reshape(n, -1) \
            - self._c_rad
        bad = np.argwhere(lb <= self.margin)
        if len(bad):
            cfg, sph = bad[:, 0], bad[:, 1]
            cnt = self._ptr[sph + 1] - self._ptr[sph]
            rows = np.repeat(cfg, cnt)
            first = np.repeat(self._ptr[sph], cnt)
            kk = first + np.arange(int(cnt.sum())) - np.repeat(np.cumsum(cnt) - cnt, cnt)
            sel = poses[rows, self._f_body[kk]]
            pts = np.einsum("mij,mj->mi", sel[:, :3, :3], self._f_cen[kk]) + sel[:, :3, 3]
            flb = self._field.distance(pts, self._f_rad[kk] + self.margin,
                                       exact=self.exact_near) - self._f_rad[kk]
            # a failing coarse sphere's bound becomes the least of its fine spheres'
            pair = np.repeat(np.arange(len(bad)), cnt)
            least = np.full(len(bad), np.inf)
            np.minimum.at(least, pair, flb)
            lb[cfg, sph] = least
        return lb

    # ------------------------------------------------------------------ exact (FCL)

    def _fcl(self) -> list[fcl.CollisionObject | None]:
        if self._fcl_bodies is None:
            objs: list[fcl.CollisionObject | None] = []
            for b, (v, f) in enumerate(self.surfaces):
                if b not in set(self.checked.tolist()):
                    objs.append(None)
                    continue
                model = fcl.BVHModel()
                model.beginModel(len(v), len(f))
                model.addSubModel(np.ascontiguousarray(v, np.float64),
                                  np.ascontiguousarray(f, np.int32))
                model.endModel()
                objs.append(fcl.CollisionObject(model))
            self._fcl_bodies = objs
            # a point of every obstacle, to find an obstacle inside a body
            pts = [mesh.tris[0, 0] for mesh in self.world.meshes]
            for ob in self.world.scene.obstacles:
                if isinstance(ob, BoxObstacle):
                    pts.append((ob.min + ob.max) / 2)
                elif isinstance(ob, SphereObstacle | CylinderObstacle):
                    pts.append(np.asarray(ob.center, np.float64))
            pts += list(self.world.markers)
            self._ob_points = np.asarray(pts, np.float64).reshape(-1, 3)
            self._body_inside = {}
            for b in self.checked.tolist():
                v, f = self.surfaces[b]
                tris, shell, _, _, oriented = inside.capped_shells(v, f)
                ext = float(np.max(v.max(axis=0) - v.min(axis=0)))
                self._body_inside[b] = (tris, inside.make_axis_bins(tris, max(ext / 64, 1e-6)),
                                        1e-10 * max(ext, 1e-9), shell, oriented)
        return self._fcl_bodies

    def clearances(self, q: F64, *, only: NDArray[np.bool_] | None = None) -> F64:
        """Each body's distance to the obstacles (python-fcl), many configurations.

        Parameters
        ----------
        q : (N, 6) float64
            Joint angles.
        only : (N, n_bodies) bool, optional
            Measure only these (configuration, body) pairs (the others are ``inf``).

        Returns
        -------
        (N, n_bodies) float64
            Least distance over the obstacles less :data:`FCL_SLACK`, 0 when touching or
            nested (a body vertex inside an obstacle mesh, or an obstacle's point inside the
            body); ``inf`` for unchecked bodies and without obstacles.
        """
        q = np.asarray(q, np.float64).reshape(-1, 6)
        bodies = self._fcl()
        obstacles = fcl_objects(self.world)
        poses = self.body_poses(q)
        out = np.full((len(q), self.n_bodies), np.inf)
        req, creq = fcl.DistanceRequest(), fcl.CollisionRequest()
        for i in range(len(q)):
            for b in self.checked.tolist():
                if only is not None and not only[i, b]:
                    continue
                obj = bodies[b]
                assert obj is not None
                t = poses[i, b]
                obj.setTransform(fcl.Transform(t[:3, :3], t[:3, 3]))
                best = np.inf
                for ob in obstacles:
                    if fcl.collide(obj, ob, creq, fcl.CollisionResult()):
                        best = 0.0
                        break
                    d = fcl.distance(obj, ob, req, fcl.DistanceResult())
                    best = min(best, max(float(d) - FCL_SLACK, 0.0))
                if best > 0.0 and self._nested(t, b):
                    best = 0.0
                out[i, b] = best
        return out

    def _nested(self, pose: F64, b: int) -> bool:
        """A body vertex lies inside an obstacle mesh, or an obstacle point inside the body."""
        v = self.surfaces[b][0]
        p0 = (pose[:3, :3] @ v[0] + pose[:3, 3])[None]
        for mesh in self.world.meshes:
            if np.all((p0 >= mesh.lo) & (p0 <= mesh.hi)) and mesh.inside(p0)[0]:
                return True
        if len(self._ob_points):
            tris, axis_bins, eps, shell, oriented = self._body_inside[b]
            local = (self._ob_points - pose[:3, 3]) @ pose[:3, :3]
            box = np.all((local >= v.min(axis=0)) & (local <= v.max(axis=0)), axis=1)
            if box.any() and inside.inside_parity(tris, local[box], axis_bins=axis_bins,
                                                  eps=eps, shell=shell,
                                                  oriented=oriented).any():
                return True
        return False

    def check(self, q: F64, *, exact: bool = True) -> tuple[B, F64]:
        """Clear flags and least clearances: screening, then python-fcl where it refuses.

        Parameters
        ----------
        q : (N, 6) float64
            Joint angles.
        exact : bool, optional
            Decide the configurations the screening refuses by :meth:`clearances`
            (default True); False returns the screening alone.

        Returns
        -------
        clear : (N,) bool
            Every checked body keeps more than the margin.
        clearance : (N,) float64
            The screening's lower bound where it admits; the exact least body clearance
            where it refused and ``exact``.
        """
        s = self.screen(q)
        clear, low = s.clear.copy(), s.clearance.copy()
        if exact and (~clear).any():
            idx = np.flatnonzero(~clear)
            c = self.clearances(np.asarray(q, np.float64).reshape(-1, 6)[idx]).min(axis=1)
            low[idx] = c
            clear[idx] = c > self.margin
        return clear, low

    def branches(self, poses: F64, *, reference: F64 | None = None) -> tuple[IKSolutions, B]:
        """The planner's question: which IK branches of many TCP poses are valid and clear.

        Parameters
        ----------
        poses : (N, 4, 4) float64
            TCP poses in the scene frame (e.g. grid cells times spins about the tool axis).
        reference : (6,) or (N, 6) float64, optional
            Joint equivalents nearest this (see :meth:`Kinematics.inverse`).

        Returns
        -------
        solutions : IKSolutions
            Every branch of every pose (in the base frame's terms).
        clear : (N, 8) bool
            The branch is ``ok`` (within the limits, away from singularities) and the
            screening finds every body clear (conservative: never True where a body touches).
        """
        poses = np.asarray(poses, np.float64).reshape(-1, 4, 4)
        # Strategy: IK of all poses in one kernel call, then one screening call over every
        # valid branch of every pose
        sol = self.kin.inverse(invert_pose(self.base) @ poses, reference=reference)
        clear = np.zeros(sol.valid.shape, bool)
        idx = np.argwhere(sol.valid)
        if len(idx):
            clear[idx[:, 0], idx[:, 1]] = self.screen(sol.q[idx[:, 0], idx[:, 1]]).clear
        return sol, clear

