"""Certification of a polyline against the original shapes (no grid data).

Two independent verdicts per segment: python-fcl's collision test of the swept tool, and the
exact clearance of :mod:`geometry.collision.clearance`; the reported clearances are the exact
ones (python-fcl's ``distance`` is not used: it returned denormals against zero-area
triangles and overestimates by up to about a micrometre).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from antpath.geometry.collision import clearance
from antpath.geometry.scene import BoxObstacle, CylinderObstacle, SphereObstacle

# fcl and scipy.spatial are imported where a certificate is made: building a grid needs
# neither (the start-up of ``antpath grid``).
if TYPE_CHECKING:
    import fcl

    from antpath.geometry.collision.world import World

F64 = NDArray[np.float64]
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
    safety_margin : float
        The scene's safety margin: safe means every clearance exceeds it.
    """

    safe: bool
    unsafe_segments: tuple[int, ...]
    min_clearance: float
    waypoint_clearance: F64
    safety_margin: float = 0.0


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


#: The FCL objects of each World, built on its first certificate (dropped with the World).
_FCL: weakref.WeakKeyDictionary[Any, list[Any]] = weakref.WeakKeyDictionary()


def fcl_objects(world: World) -> list[fcl.CollisionObject]:
    """The scene's obstacles as FCL objects (built once per world).

    Meshes are the loaded triangles (degenerate and duplicate faces dropped at loading) with
    their holes capped (degenerate caps dropped): FCL misjudges zero-area triangles.
    """
    import fcl

    objs = _FCL.get(world)
    if objs is None:
        objs = []
        for mesh in world.meshes:
            verts = mesh.tris.reshape(-1, 3)
            faces = np.arange(len(verts), dtype=np.int32).reshape(-1, 3)
            model = fcl.BVHModel()
            model.beginModel(len(verts), len(faces))
            model.addSubModel(verts, faces)
            model.endModel()
            objs.append(fcl.CollisionObject(model))
        for ob in world.scene.obstacles:
            if isinstance(ob, BoxObstacle):
                objs.append(fcl.CollisionObject(
                    fcl.Box(*(ob.max - ob.min)), fcl.Transform((ob.min + ob.max) / 2)))
            elif isinstance(ob, SphereObstacle):
                objs.append(fcl.CollisionObject(fcl.Sphere(max(ob.radius, 1e-12)),
                                                fcl.Transform(ob.center)))
            elif isinstance(ob, CylinderObstacle):
                objs.append(fcl.CollisionObject(fcl.Cylinder(ob.radius, ob.height),
                                                fcl.Transform(_rot_z_to(_unit(ob.axis)),
                                                              ob.center)))
        for c in world.markers:
            objs.append(fcl.CollisionObject(fcl.Sphere(1e-12), fcl.Transform(c)))
        _FCL[world] = objs
    return objs


def sweep(world: World, a: F64, b: F64) -> fcl.CollisionObject:
    """The tool swept along ``a -> b`` as one FCL object."""
    import fcl

    d = b - a
    length = float(np.linalg.norm(d))
    mid = (a + b) / 2
    if world.tool.kind == "sphere":
        r = max(float(world.tool.size[0]), 1e-12)
        if length == 0.0:
            return fcl.CollisionObject(fcl.Sphere(r), fcl.Transform(mid))
        return fcl.CollisionObject(fcl.Capsule(r, length),
                                   fcl.Transform(_rot_z_to(d / length), mid))
    h = np.maximum(np.asarray(world.tool.size, np.float64), 1e-12)
    if length == 0.0:
        return fcl.CollisionObject(fcl.Box(*(2 * h)), fcl.Transform(mid))
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1)
                        for sz in (-1, 1)]) * h
    pts = np.concatenate([corners + a - mid, corners + b - mid])
    from scipy.spatial import ConvexHull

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


def fcl_collides(world: World, tool: fcl.CollisionObject) -> bool:
    """FCL's verdict: the swept tool touches some obstacle's surface."""
    import fcl

    return any(fcl.collide(tool, obj, fcl.CollisionRequest(), fcl.CollisionResult())
               for obj in fcl_objects(world))


def exact_clearance(world: World, a: F64, b: F64) -> float:
    """Distance between the tool swept ``a -> b`` and the obstacles' surfaces.

    Parameters
    ----------
    world : World
        The scene's world.
    a, b : (3,) float64
        Segment ends (equal for a waypoint).

    Returns
    -------
    float
        :mod:`geometry.collision.clearance`'s exact distances, least over the obstacles
        (0 when touching, ``inf`` without obstacles); mesh interiors are not looked at. The
        tool is the scene's own (not grown by the safety margin).
    """
    tool = world.real_tool
    box = tool.kind == "box"
    h = np.asarray(tool.size, np.float64) if box else np.zeros(3)
    r = 0.0 if box else float(tool.size[0])
    best = np.inf
    for mesh in world.meshes:
        best = min(best, clearance.mesh_clearance(a, b, mesh.tris, mesh.tri_lo, mesh.tri_hi,
                                                  box=box, h=h, r=r))
        if best == 0.0:
            return 0.0
    for code, prm in world.exact_primitives:
        best = min(best, clearance.primitive_clearance(code, prm, a, b))
    if len(world.markers):
        best = min(best, clearance.marker_clearance(a, b, world.markers, box=box, h=h, r=r))
    return float(best)


def certify(world: World, path: F64) -> Certificate:
    """Check a polyline against the original shapes (no grid data).

    Parameters
    ----------
    world : World
        The scene's world.
    path : (K, 3) float64
        Waypoints of the tool centre.

    Returns
    -------
    Certificate
        A segment is unsafe when python-fcl finds its swept tool (capsule for the sphere,
        convex hull of the box at both ends for the box) colliding, when its exact clearance
        (:func:`exact_clearance`) is not above the scene's safety margin, or when an end lies
        inside a mesh (inside the union of its closed shells). FCL sweeps the tool grown by
        the margin (clear means the tool keeps more than the margin: the grown box contains
        the tool's margin-neighbourhood), the exact clearance is the tool's own. Two
        independent verdicts, so one faulty kernel cannot certify a path alone. Clearances
        are the exact ones of the tool itself (0 when touching or inside).
    """
    margin = world.safety_margin
    path = np.asarray(path, np.float64).reshape(-1, 3)
    inside = np.zeros(len(path), bool)
    for mesh in world.meshes:
        box = np.all((path >= mesh.lo) & (path <= mesh.hi), axis=1)
        if box.any():
            inside[box] |= mesh.inside(path[box])
    wp = np.empty(len(path))
    bad_wp = np.zeros(len(path), bool)
    for i, p in enumerate(path):
        hit = fcl_collides(world, sweep(world, p, p))
        dist = 0.0 if inside[i] else exact_clearance(world, p, p)
        bad_wp[i] = hit or inside[i] or not dist > margin
        # FCL's "touching" is the tool's own only without a margin
        wp[i] = 0.0 if inside[i] or (hit and margin == 0.0) else dist
    unsafe = []
    min_clear = float(wp.min()) if len(wp) else np.inf
    for k in range(len(path) - 1):
        if inside[k] or inside[k + 1]:
            unsafe.append(k)
            min_clear = 0.0
            continue
        hit = fcl_collides(world, sweep(world, path[k], path[k + 1]))
        dist = exact_clearance(world, path[k], path[k + 1])
        if hit or not dist > margin:
            unsafe.append(k)
            if hit and margin == 0.0:
                dist = 0.0
        min_clear = min(min_clear, dist)
    return Certificate(safe=not unsafe and not bad_wp.any(),
                       unsafe_segments=tuple(unsafe), min_clearance=float(min_clear),
                       waypoint_clearance=wp, safety_margin=margin)
