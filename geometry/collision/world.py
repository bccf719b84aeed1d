"""The query facade: exact validity checks of the tool against the scene's original shapes.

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
triangles to the centroid of each boundary component, zero-area caps left out; the caps then
count as solid surface) and split into shells (triangles joined through shared edges). A point
is inside when a ray along +Z crosses some shell an odd number of times, or, for a
consistently oriented surface, when the signed crossings (the winding number) do not sum to 0:
inside the union of the closed parts, overlaps included (rays grazing an edge are retried
along +X, then +Y, then counted as inside). A segment between two free points that touches no
triangle cannot enter a closed surface, so segments need no inside test. The triangle bins
cover the workspace only (grown by one bin), within a memory bound. :meth:`World.certify` is
independent of the grid: python-fcl's collision test plus exact clearances of its own.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
from numpy.typing import NDArray

from antpath.geometry import inside, shapes
from antpath.geometry.collision import certify as _certify
from antpath.geometry.collision.certify import Certificate
from antpath.geometry.collision.moves import (
    MarginBands,
    ambiguous,
    banded_checks,
    fold,
    mirror,
    move_states,
    resolve_rest,
)
from antpath.geometry.collision.parts import Markers, MeshPart, Part, primitive, row_norms
from antpath.geometry.collision.primitives import CYL_BOXTOOL, CYL_BOXTOOL_EXACT
from antpath.geometry.errors import MeshError
from antpath.geometry.lattice import point_coordinates
from antpath.geometry.scene import (
    BoxObstacle,
    CylinderObstacle,
    MeshObstacle,
    PointObstacle,
    Scene,
    SphereObstacle,
)
from antpath.geometry.threads import threads_for

__all__ = ["Certificate", "World"]

F64 = NDArray[np.float64]
B = NDArray[np.bool_]


# Memory bound of all meshes' triangle bins of one World (ANTPATH_MAX_BIN_BYTES overrides).
MAX_BIN_BYTES = int(os.environ.get("ANTPATH_MAX_BIN_BYTES", str(4 * 2**30)))


def _bins_error(ob: MeshObstacle, i: int, exc: shapes.BinsTooLarge) -> MeshError:
    key = "mesh_id" if ob.mesh_id else "mesh"
    return MeshError(
        f"{ob.source.name}: indexing its {len(ob.mesh.faces)} triangles for this workspace and "
        f"tool needs at least {exc.need / 2**30:.2f} GiB, more than the {exc.limit / 2**30:.2f}"
        " GiB allowed; use a smaller workspace around the mesh, a coarser pitch or a "
        "simplified mesh", field=f"obstacles[{i}].{key}")


class World:
    """Collision queries of the scene's tool against the scene's obstacles.

    Parameters
    ----------
    scene : Scene
        A parsed scene; point obstacles become markers at their cell centres.
    max_bin_bytes : int, optional
        Memory bound of the meshes' triangle bins (default :data:`MAX_BIN_BYTES`, 4 GiB);
        a mesh that needs more is refused with a :class:`MeshError` naming it.

    Attributes
    ----------
    mesh_stats : list of dict
        Per mesh obstacle: its index, name, triangles, what loading dropped
        (``dropped_degenerate``, ``dropped_duplicate``), ``cap_triangles`` added to close
        holes (``dropped_degenerate_caps`` of them left out), ``shells``, the triangles
        binned for the workspace and the bins' bytes.
    """

    def __init__(self, scene: Scene, *, max_bin_bytes: int | None = None) -> None:
        self.scene = scene
        # queries (grid, smoothing, FCL's verdict) use the tool grown by the safety margin;
        # the certificate's clearances are the tool's own
        self.tool = scene.planning_tool
        self.real_tool = scene.tool
        self.safety_margin = float(scene.safety_margin)
        diag = float(np.linalg.norm(scene.workspace_max - scene.workspace_min))
        self.tol = 1e-9 * diag
        step = float(np.sqrt(3.0) * scene.pitch.max() * 1.001)
        kind, size = self.tool.kind, np.asarray(self.tool.size, np.float64)
        real_size = np.asarray(self.real_tool.size, np.float64)
        self.parts: list[Part] = []
        self._meshes: list[MeshPart] = []
        marker_idx: list[NDArray[np.int64]] = []
        budget = MAX_BIN_BYTES if max_bin_bytes is None else int(max_bin_bytes)
        self.mesh_stats: list[dict[str, Any]] = []
        #: (code, parameters) of the primitives' exact clearance functions (the certificate's)
        self.exact_primitives: list[tuple[int, F64]] = []
        for i, ob in enumerate(scene.obstacles):
            if isinstance(ob, MeshObstacle):
                v = np.asarray(ob.mesh.vertices, np.float64)
                f = np.asarray(ob.mesh.faces, np.int64)
                tris, shell, caps, bad_caps, oriented = inside.capped_shells(v, f)
                try:
                    mesh = MeshPart(tris, kind, size, self.tol, step, shell=shell,
                                    oriented=oriented,
                                    lo=scene.workspace_min, hi=scene.workspace_max,
                                    max_bytes=budget)
                except shapes.BinsTooLarge as exc:
                    raise _bins_error(ob, i, exc) from None
                budget -= mesh.nbytes
                self.parts.append(mesh)
                self._meshes.append(mesh)
                self.mesh_stats.append({
                    "obstacle": i, "name": ob.source.name, "triangles": int(len(f)),
                    **{k: int(n) for k, n in ob.cleaned.items()},
                    "cap_triangles": caps, "dropped_degenerate_caps": bad_caps,
                    "shells": int(shell.max()) + 1 if len(shell) else 0,
                    "oriented": oriented,
                    "binned_triangles": int(len(mesh.bins.tris)),
                    "bin_bytes": mesh.nbytes})
            elif isinstance(ob, PointObstacle):
                marker_idx.append(ob.indices)
            elif isinstance(ob, BoxObstacle | SphereObstacle | CylinderObstacle):
                prim = primitive(ob, kind, size, self.tol)
                self.parts.append(prim)
                exact = primitive(ob, kind, real_size, self.tol)
                code = CYL_BOXTOOL_EXACT if exact.code == CYL_BOXTOOL else exact.code
                self.exact_primitives.append((code, exact.prm))
        self.markers = np.zeros((0, 3))
        if marker_idx:
            idx = np.unique(np.concatenate(marker_idx))
            centres = point_coordinates(scene.workspace_min, scene.workspace_max,
                                        scene.cells)[idx]
            self.markers = centres
            self.parts.append(Markers(centres, kind, size, self.tol))

    # ------------------------------------------------------------------ fast queries

    @property
    def meshes(self) -> tuple[MeshPart, ...]:
        """The scene's mesh obstacles as prepared here, in document order.

        Each has its triangles ``tris``, bounds ``lo``, ``hi`` and ``inside(points)``.
        """
        return tuple(self._meshes)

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

    def blocked_margins(self, p: F64, *, band: float = 0.0) -> tuple[B, F64, MarginBands | None]:
        """:meth:`points_blocked` and :meth:`margins` in one pass over the parts.

        Parameters
        ----------
        p : (M, 3) float64
            Tool centres.
        band : float, optional
            When > 0, also keep every part's own margin at every point where it is at most
            ``band`` (for :meth:`move_validity` on moves no longer than ``band - 2*tol``).

        Returns
        -------
        blocked : (M,) bool
            As :meth:`points_blocked`.
        margin : (M,) float64
            As :meth:`margins` where not blocked; ``-1`` where blocked (a blocked point's
            margin is never used).
        bands : MarginBands or None
            The per-part margins within ``band`` (None when ``band`` is 0).
        """
        p = np.ascontiguousarray(p, np.float64).reshape(-1, 3)
        out = np.zeros(len(p), bool)
        m = np.full(len(p), np.inf)
        near: list[NDArray[np.int64]] = []
        vals: list[F64] = []
        # Strategy: every part sees every point (a far part's bin lookup is quick); a mesh's
        # one nearest-triangle query gives both its verdict and its margin, and its ray test
        # runs only where no earlier part blocked the point.
        for part in self.parts:
            hit, q = part.blocked_margin(p, out)
            # a point this part blocks never starts a checked move; margins above
            # min(cap, band) are left out (MarginBands.floor stands for them)
            k = fold(out, m, hit, q, band, part.cap)
            if band > 0:
                near.append(k)
                vals.append(q[k])
        m[out] = -1.0
        floor = np.array([min(part.cap, band) for part in self.parts], np.float64)
        bands = MarginBands.build(len(p), float(band), floor, near, vals) if band > 0 else None
        return out, m, bands

    def move_validity(self, points: F64, mov: NDArray[np.int32], blocked: B, margin: F64,
                      bands: MarginBands | None = None) -> tuple[NDArray[np.bool_], int, int]:
        """Collision-free flags of every move of a move table.

        Parameters
        ----------
        points : (N, 3) float64
            Movement points.
        mov : (N, C) int32
            1-based move table (self first, 0 padded), symmetric: ``j`` in row ``i`` iff
            ``i`` in row ``j``.
        blocked, margin, bands : (N,) bool, (N,) float64, MarginBands or None
            :meth:`blocked_margins` of ``points`` (``bands`` speeds up the exact stage when
            its band covers the longest move).

        Returns
        -------
        allowed : (N, C) bool
            ``allowed[i, c]``: both ends free and :meth:`segments_free` proves the swept tool
            ``points[i] -> points[mov[i, c] - 1]`` clear (checked as ``min -> max`` point
            and mirrored). Column 0 and padding False.
        pairs : int
            Undirected moves with both ends free.
        exact : int
            Of those, the ones the shared margin bound left to the exact tests.
        """
        points = np.ascontiguousarray(points, np.float64)
        mov = np.ascontiguousarray(mov, np.int32)
        free = ~np.asarray(blocked, bool)
        margin = np.ascontiguousarray(margin, np.float64)
        # Strategy: one parallel pass settles each move by the shared Lipschitz bound
        # (state 1 free, 0 not), marks the rest ambiguous (2 on the lower-numbered end, 3 on
        # its twin); only those reach the exact tests, once per undirected pair, and the
        # verdict is written to both entries by scanning the twin's row.
        with threads_for(3.0 * mov.size):
            state, longest = move_states(mov, free, margin, points, 2.0 * self.tol)
        src, col, pairs = ambiguous(state)
        if src.size:
            dst = mov[src, col].astype(np.int64) - 1
            # the banded path treats a part missing at both ends as passing its own test:
            # valid while every move is shorter than band and than twice every floor
            reach = longest + 2.0 * self.tol
            if bands is not None and reach < bands.band and (
                    bands.floor.size == 0 or reach < 2.0 * float(bands.floor.min())):
                ok = self._edges_banded(points, src, dst, bands)
            else:
                ok = self._edges_between(points, src, dst, margin[src], margin[dst])
            mirror(state, mov, src, col, ok)
        resolve_rest(state)
        return state.view(np.bool_), int(pairs), int(src.size)

    def _edges_banded(self, points: F64, src: NDArray[np.int64], dst: NDArray[np.int64],
                      bands: MarginBands) -> B:
        """Exact stage of :meth:`move_validity` with the per-part margins of ``bands``.

        A part absent from a point's band has a margin of at least ``bands.floor`` there,
        which stands in for it (conservatively); only the parts whose test then fails reach
        the exact tests. Up to that rounding the decisions equal :meth:`_edges` part by
        part.
        """
        with threads_for(100.0 * src.size):
            seg, part, qa, qb = banded_checks(src, dst, points, 2.0 * self.tol, bands.floor,
                                              bands.ptr, bands.part, bands.val)
        free = np.ones(len(src), bool)
        if seg.size == 0:
            return free
        order = np.argsort(part, kind="stable")
        bounds = np.searchsorted(part[order], np.arange(len(self.parts) + 1))
        for k, obj in enumerate(self.parts):
            sel = order[bounds[k]:bounds[k + 1]]
            if sel.size == 0:
                continue
            s = seg[sel]
            bad = obj.hits(points[src[s]], points[dst[s]], qa[sel], qb[sel])
            free[s[bad]] = False
        return free

    def _edges_between(self, points: F64, src: NDArray[np.int64], dst: NDArray[np.int64],
                       ms: F64, md: F64) -> B:
        """:meth:`_edges` for segments between free rows of ``points`` (given margins).

        Each part's margins are evaluated once per distinct point instead of once per end.
        """
        a, b = points[src], points[dst]
        length = row_norms(b - a)
        free = ~((ms > 0) & (md > 0) & (ms + md > length + 2 * self.tol))
        idx = np.flatnonzero(free)
        free[:] = True
        q = np.empty(len(points))
        for part in self.parts:
            if idx.size == 0:
                break
            used = np.unique(np.concatenate([src[idx], dst[idx]]))
            q[used] = part.margin(points[used])
            qa, qb = q[src[idx]], q[dst[idx]]
            sure = (qa > 0) & (qb > 0) & (qa + qb > length[idx] + 2 * self.tol)
            keep = ~sure
            check = idx[keep]
            if check.size:
                bad = part.hits(a[check], b[check], qa[keep], qb[keep])
                free[check[bad]] = False
                idx = idx[free[idx]]
        return free

    def _edges(self, a: F64, b: F64, ma: F64, mb: F64, free: B) -> B:
        length = row_norms(b - a)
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

    # ------------------------------------------------------------------ certification

    def certify(self, path: F64) -> Certificate:
        """Check a polyline with python-fcl against the original shapes (no grid data).

        Parameters
        ----------
        path : (K, 3) float64
            Waypoints of the tool centre.

        Returns
        -------
        Certificate
            See :func:`geometry.collision.certify.certify`.
        """
        return _certify.certify(self, path)
