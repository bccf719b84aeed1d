"""Path safety, certified: every returned path is swept against the original shapes.

Two parts:

* a property test over random scenes (primitive meshes exported to STL/OBJ/PLY bytes, random
  convex hulls, KHI meshes scaled and placed, boxes, spheres, cylinders, point obstacles; sphere
  and box tools; every connectivity; presets default and paper; smoothing on, off and the
  preset default; manual and auto mode). Each returned path is checked with python-fcl
  directly here -- our own capsule / convex-hull sweep against the triangles placed from the
  original bytes, our own generalized-winding-number inside test (overlapping shells count),
  our own point-marker test -- not with ``World.certify``. Random meshes include overlapping
  closed shells in one file (some sharing edges) and meshes with zero-area and repeated
  triangles.
* the three entry points (CLI ``antpath plan``, the API's worker, ``antpath replay --verify``)
  with a smoother whose segment check lies: each must fail loudly, naming the segment.

``ANTPATH_SAFETY_SCENES`` raises the number of random scenes (default 200).
"""

from __future__ import annotations

import io
import json
import math
import os
import re
from pathlib import Path
from typing import Any

import fcl
import numpy as np
import pytest
import trimesh
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from antpath.aco.errors import AntsFailedError, NoPathError, WaypointError
from antpath.geometry.collision import World
from antpath.geometry.grid import build_grid
from antpath.geometry.scene import MeshSource, parse_scene
from antpath.request import PlanRequest
from antpath.service.execution.planning import UnsafePathError, plan_report
from tests.helpers import KHI, plan_doc

N_SCENES = int(os.environ.get("ANTPATH_SAFETY_SCENES", "200"))
CHUNK = 20
CONNECTIVITIES = ("26", "18", "6", "paper")


# ----------------------------------------------------------------------------- meshes


def _khi_meshes() -> dict[str, bytes]:
    # the smaller KHI meshes keep the test bounded; every one is used in test_api
    names = ("RS007N_J2.stl", "WD002N_F502_LOGO_Kawasaki.stl", "RS013N_J2.stl")
    return {n: (KHI / n).read_bytes() for n in names if (KHI / n).exists()}


KHI_BYTES = _khi_meshes()


def _export(mesh: trimesh.Trimesh, kind: str) -> bytes:
    out = mesh.export(file_type=kind)
    return out if isinstance(out, bytes) else out.encode()


def _box_at(lo: np.ndarray, ext: np.ndarray) -> trimesh.Trimesh:
    b = trimesh.creation.box(extents=ext)
    b.apply_translation(lo + ext / 2)
    return b


def overlapping_shells(rng: np.random.Generator) -> trimesh.Trimesh:
    """Two or three closed shells in one mesh that overlap (CAD assemblies, convex-hull
    decompositions); sometimes boxes sharing an edge (the tray case)."""
    if rng.random() < 0.5:
        ext = rng.uniform(0.3, 1.0, 3)
        other = ext.copy()
        k = int(rng.integers(3))
        other[(k + 1) % 3] *= rng.uniform(0.2, 0.6)   # shares the edge along axis k
        other[(k + 2) % 3] *= rng.uniform(1.2, 2.0)
        parts = [_box_at(np.zeros(3), ext), _box_at(np.zeros(3), other)]
    else:
        parts = [trimesh.creation.icosphere(subdivisions=1, radius=float(rng.uniform(0.3, 0.5)))
                 for _ in range(int(rng.integers(2, 4)))]
        for m in parts:
            m.apply_translation(rng.uniform(-0.25, 0.25, 3))
    return trimesh.util.concatenate(parts)


def with_junk(m: trimesh.Trimesh, rng: np.random.Generator) -> trimesh.Trimesh:
    """A closed mesh plus zero-area triangles along its edges and repeated faces."""
    tris = np.asarray(m.triangles)
    pick = rng.choice(len(tris), size=min(4, len(tris)), replace=False)
    junk = [np.array([t[0], (t[0] + t[1]) / 2, t[1]]) for t in tris[pick]]
    junk += [tris[pick[0]][[1, 2, 0]]]
    allt = np.concatenate([tris, np.asarray(junk)])
    allt = allt[rng.permutation(len(allt))]
    return trimesh.Trimesh(allt.reshape(-1, 3), np.arange(3 * len(allt)).reshape(-1, 3),
                           process=False)


def random_mesh(rng: np.random.Generator) -> tuple[str, bytes, str]:
    """(name, bytes, file type) of a random mesh file."""
    k = int(rng.integers(8))
    kind = str(rng.choice(["stl", "stl", "obj", "ply"]))
    if k == 6:
        m = overlapping_shells(rng)
    elif k == 7:
        m = with_junk(trimesh.creation.box(extents=rng.uniform(0.3, 1.0, 3)) if rng.random()
                      < 0.5 else trimesh.creation.icosphere(subdivisions=1), rng)
    elif k == 0:
        m = trimesh.creation.box(extents=rng.uniform(0.3, 1.0, 3))
    elif k == 1:
        m = trimesh.creation.icosphere(subdivisions=1, radius=float(rng.uniform(0.2, 0.6)))
    elif k == 2:
        m = trimesh.creation.cylinder(radius=float(rng.uniform(0.1, 0.4)),
                                      height=float(rng.uniform(0.3, 1.0)), sections=10)
    elif k == 3:
        m = trimesh.creation.capsule(height=float(rng.uniform(0.2, 0.8)),
                                     radius=float(rng.uniform(0.1, 0.3)), count=[6, 6])
    elif k == 4 or not KHI_BYTES:
        pts = rng.normal(size=(int(rng.integers(6, 25)), 3)) * rng.uniform(0.2, 0.6, 3)
        m = trimesh.convex.convex_hull(pts)
    else:
        name = str(rng.choice(sorted(KHI_BYTES)))
        return name, KHI_BYTES[name], "stl"
    return f"m{k}.{kind}", _export(m, kind), kind


def original_triangles(data: bytes, file_type: str) -> np.ndarray:
    """(T, 3, 3) triangles straight from the file (no merging, no cleaning)."""
    m = trimesh.load(io.BytesIO(data), file_type=file_type, force="mesh", process=False)
    return np.asarray(m.vertices, np.float64)[np.asarray(m.faces)]


def place(tris: np.ndarray, scale: Any, position: Any, rotation_deg: Any) -> np.ndarray:
    """T(position) Rz Ry Rx S(scale), built here with scipy (extrinsic x, then y, then z)."""
    s = np.broadcast_to(np.asarray(scale, np.float64), (3,))
    rot = Rotation.from_euler("xyz", rotation_deg, degrees=True).as_matrix()
    return (tris * s) @ rot.T + np.asarray(position, np.float64)


# ----------------------------------------------------------------------------- scenes


def random_scene(rng: np.random.Generator) -> tuple[dict[str, Any], dict[str, tuple[bytes, str]]]:
    lo = rng.uniform(-5, 5, 3)
    ext = rng.uniform(3, 10, 3)
    while True:
        cells = rng.integers(2, 8, 3)
        if 12 <= int(np.prod(cells)) <= 160:
            break
    pitch = ext / cells
    doc: dict[str, Any] = {"workspace": {"min": lo.tolist(), "max": (lo + ext).tolist()},
                           "cells": cells.tolist(),
                           "connectivity": str(rng.choice(CONNECTIVITIES))}
    t = rng.random()
    if t < 0.45:
        doc["tool"] = {"sphere": float(rng.uniform(0.0, 0.7) * pitch.min())}
    elif t < 0.9:
        doc["tool"] = {"box": (rng.uniform(0.0, 0.7, 3) * pitch).tolist()}
    # else: the default tool (the cell's own box)
    files: dict[str, tuple[bytes, str]] = {}
    obstacles = []
    for _ in range(int(rng.integers(0, 5))):
        c = lo + rng.uniform(0.1, 0.9, 3) * ext
        k = rng.random()
        if k < 0.4:
            name, data, kind = random_mesh(rng)
            files[name] = (data, kind)
            tris = original_triangles(data, kind)
            size = float(np.max(np.ptp(tris.reshape(-1, 3), axis=0)))
            # overlapping shells large enough for free-looking pockets a faulty inside test
            # would let a path through
            big = name.startswith("m6.")
            target = float(rng.uniform(0.5, 0.9) if big else rng.uniform(0.15, 0.45)) * \
                float(ext.min())
            scale: Any = target / size
            if rng.random() < 0.3:
                scale = (scale * rng.uniform(0.5, 1.5, 3)).tolist()
            obstacles.append({"mesh": name, "scale": scale, "position": c.tolist(),
                              "rotation_deg": rng.uniform(-180, 180, 3).tolist()})
        elif k < 0.6:
            h = rng.uniform(0.0, 0.25, 3) * ext
            obstacles.append({"box": {"min": (c - h).tolist(), "max": (c + h).tolist()}})
        elif k < 0.75:
            obstacles.append({"sphere": {"center": c.tolist(),
                                         "radius": float(rng.uniform(0, 0.25) * ext.min())}})
        elif k < 0.88:
            obstacles.append({"cylinder": {"center": c.tolist(),
                                           "radius": float(rng.uniform(0, 0.2) * ext.min()),
                                           "height": float(rng.uniform(0, 0.6) * ext.max()),
                                           "axis": str(rng.choice(["x", "y", "z"]))}})
        else:
            n = int(np.prod(cells))
            pts = rng.choice(np.arange(1, n + 1), size=int(rng.integers(1, max(2, n // 8))),
                             replace=False)
            obstacles.append({"points": sorted(int(p) for p in pts)})
    doc["obstacles"] = obstacles
    if rng.random() < 0.15:
        doc["safety_margin"] = float(rng.uniform(0.0, 0.15) * pitch.min())
    return doc, files


def loader(files: dict[str, tuple[bytes, str]]) -> Any:
    def load(ob: Any, field: str) -> MeshSource:
        data, kind = files[ob["mesh"]]
        return MeshSource(name=ob["mesh"], data=data, file_type=kind)
    return load


def free_component(grid: Any, rng: np.random.Generator | None = None) -> np.ndarray:
    """0-based free points of one connected component of the move graph: the largest, or
    (with ``rng``, 3 times in 10) any with two points or more -- such as the pockets where
    shells overlap, which a faulty inside test would leave free."""
    mov = np.asarray(grid.mov, np.int64) - 1
    ok = np.asarray(grid.allowed, bool) & (mov >= 0)
    rows = np.repeat(np.arange(len(mov)), mov.shape[1])[ok.ravel()]
    cols = mov.ravel()[ok.ravel()]
    g = csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(mov), len(mov)))
    _, labels = connected_components(g, directed=False)
    free = np.flatnonzero(np.asarray(grid.free))
    if free.size == 0:
        return free
    counts = np.bincount(labels[free])
    pick = int(np.argmax(counts))
    if rng is not None and rng.random() < 0.3:
        many = np.flatnonzero(counts >= 2)
        pick = int(rng.choice(many)) if many.size else pick
    return free[labels[free] == pick]


def random_request(rng: np.random.Generator, grid: Any, comp: np.ndarray) -> PlanRequest:
    k = int(rng.integers(2, min(5, len(comp)) + 1))
    pick = rng.choice(comp, size=k, replace=False)
    mode = "auto" if rng.random() < 0.35 else "manual"
    closed = bool(mode == "auto" and rng.random() < 0.3)
    end = "free" if closed or rng.random() < 0.5 else "fixed"
    preset = "paper" if rng.random() < 0.4 else "default"
    smooth = [True, False, None][int(rng.integers(3))]
    params = {"colonies": int(rng.integers(2, 5)), "ants": int(rng.integers(3, 7))}
    if rng.random() < 0.5:
        return PlanRequest(points=tuple(int(p) + 1 for p in pick), mode=mode, end=end,
                           closed=closed, preset=preset, smooth=smooth,
                           seed=int(rng.integers(2**62)), params=params)
    # world coordinates inside the chosen cells, off their centres (reached exactly)
    pitch = np.asarray(grid.pitch)
    xyz = np.asarray(grid.points)[pick] + rng.uniform(-0.25, 0.25, (k, 3)) * pitch
    return PlanRequest(waypoints=tuple(tuple(map(float, p)) for p in xyz), mode=mode, end=end,
                       closed=closed, preset=preset, smooth=smooth,
                       seed=int(rng.integers(2**62)), params=params)


# ----------------------------------------------------------------------------- the oracle


def winding_number(tris: np.ndarray, p: np.ndarray) -> float:
    """Sum of the solid angles of the triangles seen from p over 4 pi (Van Oosterom and
    Strackee's formula)."""
    a, b, c = tris[:, 0] - p, tris[:, 1] - p, tris[:, 2] - p
    la, lb, lc = (np.linalg.norm(x, axis=1) for x in (a, b, c))
    num = np.einsum("ij,ij->i", a, np.cross(b, c))
    den = (la * lb * lc + np.einsum("ij,ij->i", a, b) * lc + np.einsum("ij,ij->i", a, c) * lb
           + np.einsum("ij,ij->i", b, c) * la)
    return float((2 * np.arctan2(num, den)).sum() / (4 * np.pi))


def closed_oriented(tris: np.ndarray) -> np.ndarray | None:
    """The triangles without repeats when they bound a closed, consistently oriented surface
    (every edge used once in each direction), else None."""
    v, inv = np.unique(np.round(tris.reshape(-1, 3), 12), axis=0, return_inverse=True)
    f = inv.reshape(-1, 3)
    _, first = np.unique(np.sort(f, axis=1), axis=0, return_index=True)
    first = np.sort(first)
    f, tris = f[first], tris[first]
    d = f[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    fwd, back = {}, {}
    for i, j in d:
        key = (min(i, j), max(i, j))
        (fwd if i < j else back)[key] = (fwd if i < j else back).get(key, 0) + 1
    if fwd.keys() != back.keys() or any(fwd[k] != back[k] for k in fwd):
        return None
    return tris


def _rot_z_to(d: np.ndarray) -> np.ndarray:
    """A rotation taking +Z onto the unit vector d (scipy's align_vectors)."""
    rot, _ = Rotation.align_vectors([d], [[0.0, 0.0, 1.0]])
    return rot.as_matrix()


class Oracle:
    """Independent collision checks of a tool path against the scene document's shapes."""

    def __init__(self, doc: dict[str, Any], files: dict[str, tuple[bytes, str]]) -> None:
        self.lo = np.asarray(doc["workspace"]["min"], np.float64)
        self.hi = np.asarray(doc["workspace"]["max"], np.float64)
        self.cells = np.asarray(doc["cells"], np.int64)
        pitch = (self.hi - self.lo) / self.cells
        tool = doc.get("tool") or {"box": (pitch / 2).tolist()}
        self.sphere = "sphere" in tool
        self.r = float(tool["sphere"]) if self.sphere else 0.0
        self.h = np.zeros(3) if self.sphere else np.asarray(tool["box"], np.float64)
        self.pad = 1e-9 * float(np.linalg.norm(self.hi - self.lo))
        self.objects: list[fcl.CollisionObject] = []
        self.solids: list[np.ndarray] = []          # triangles of closed meshes
        self.markers = np.zeros((0, 3))
        marks = []
        for ob in doc["obstacles"]:
            if "mesh" in ob:
                data, kind = files[ob["mesh"]]
                tris = place(original_triangles(data, kind), ob["scale"], ob["position"],
                             ob["rotation_deg"])
                # zero-area triangles hold no point their neighbours' edges do not (here they
                # lie on edges); FCL misjudges them, so the oracle leaves them out
                area = np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]),
                                      axis=1)
                tris = tris[area > 1e-12 * max(float(area.max()), 1e-300)]
                verts = tris.reshape(-1, 3)
                faces = np.arange(len(verts), dtype=np.int32).reshape(-1, 3)
                model = fcl.BVHModel()
                model.beginModel(len(verts), len(faces))
                model.addSubModel(verts, faces)
                model.endModel()
                self.objects.append(fcl.CollisionObject(model))
                solid = closed_oriented(tris)
                if solid is not None:
                    self.solids.append(solid)
            elif "box" in ob:
                a, b = (np.asarray(ob["box"][k], np.float64) for k in ("min", "max"))
                self.objects.append(fcl.CollisionObject(
                    fcl.Box(*np.maximum(b - a, 1e-12)), fcl.Transform((a + b) / 2)))
            elif "sphere" in ob:
                self.objects.append(fcl.CollisionObject(
                    fcl.Sphere(max(ob["sphere"]["radius"], 1e-12)),
                    fcl.Transform(np.asarray(ob["sphere"]["center"], np.float64))))
            elif "cylinder" in ob:
                cy = ob["cylinder"]
                axis = np.eye(3)[{"x": 0, "y": 1, "z": 2}[cy.get("axis", "z")]]
                self.objects.append(fcl.CollisionObject(
                    fcl.Cylinder(max(cy["radius"], 1e-12), max(cy["height"], 1e-12)),
                    fcl.Transform(_rot_z_to(axis), np.asarray(cy["center"], np.float64))))
            else:
                marks += list(ob["points"])
        if marks:
            i = np.asarray(sorted(set(marks)), np.int64) - 1
            nx, _, nz = self.cells
            cx, cz, cy = i % nx, (i // nx) % nz, i // (nx * nz)   # i = cx + nx*cz + nx*nz*cy
            self.markers = self.lo + (np.stack([cx, cy, cz], 1) + 0.5) * pitch

    def _sweep(self, a: np.ndarray, b: np.ndarray) -> tuple[fcl.CollisionObject, Any]:
        d = b - a
        length = float(np.linalg.norm(d))
        mid = (a + b) / 2
        if self.sphere:
            r = max(self.r, 1e-12)
            if length == 0:
                return fcl.CollisionObject(fcl.Sphere(r), fcl.Transform(mid)), None
            return fcl.CollisionObject(fcl.Capsule(r, length),
                                       fcl.Transform(_rot_z_to(d / length), mid)), None
        h = np.maximum(self.h, 1e-7 * float(np.min(self.hi - self.lo)))
        corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * h
        pts = np.concatenate([corners + a - mid, corners + b - mid])
        hull = ConvexHull(pts)
        # orient every face outwards (scipy's equations give outward normals)
        faces = []
        for s, eq in zip(hull.simplices, hull.equations, strict=True):
            i, j, k = (int(v) for v in s)
            if np.dot(np.cross(pts[j] - pts[i], pts[k] - pts[i]), eq[:3]) < 0:
                j, k = k, j
            faces += [3, i, j, k]
        obj = fcl.CollisionObject(fcl.Convex(pts, len(hull.simplices), np.asarray(faces)),
                                  fcl.Transform(mid))
        return obj, (hull, mid)

    def _marker_hit(self, a: np.ndarray, b: np.ndarray, hull: Any) -> bool:
        if len(self.markers) == 0:
            return False
        c = self.markers
        if self.sphere:
            d = b - a
            dd = float(d @ d)
            t = np.clip(((c - a) @ d) / dd, 0, 1) if dd > 0 else np.zeros(len(c))
            dist = np.linalg.norm(a + t[:, None] * d - c, axis=1)
            return bool(np.any(dist <= self.r + self.pad))
        if hull is None:
            return bool(np.any(np.all(np.abs(c - a) <= self.h + self.pad, axis=1)))
        hull, mid = hull
        q = c - mid
        return bool(np.any(np.all(q @ hull.equations[:, :3].T + hull.equations[:, 3]
                                  <= self.pad, axis=1)))

    def inside_solid(self, p: np.ndarray) -> bool:
        """Generalized winding number (solid angles) of each closed oriented mesh: inside
        where it is not 0 (overlapping shells count 2)."""
        return any(abs(winding_number(tris, p)) > 0.5 for tris in self.solids)

    def check(self, path: np.ndarray) -> tuple[list[int], float]:
        """(unsafe segment indices, smallest FCL distance over the path)."""
        bad: list[int] = []
        best = math.inf
        inside = [self.inside_solid(p) for p in path]
        segs = [(k, path[k], path[k + 1]) for k in range(len(path) - 1)] or \
            [(0, path[0], path[0])]
        for k, a, b in segs:
            tool, hull = self._sweep(a, b)
            hit = inside[k] or inside[min(k + 1, len(path) - 1)] or self._marker_hit(a, b, hull)
            for obj in self.objects:
                if fcl.collide(tool, obj, fcl.CollisionRequest(), fcl.CollisionResult()):
                    hit = True
                    break
                best = min(best, fcl.distance(tool, obj, fcl.DistanceRequest(),
                                              fcl.DistanceResult()))
            if hit:
                bad.append(k)
        return bad, best


def check_refused_target(exc: WaypointError, doc: dict[str, Any],
                         files: dict[str, tuple[bytes, str]], grid: Any,
                         request: PlanRequest) -> None:
    """A target refused as not joinable: the oracle agrees its move to its cell's centre is
    blocked or within the safety margin."""
    assert "cannot be joined" in str(exc) and request.waypoints is not None, str(exc)
    exact = np.asarray(request.waypoints[exc.index], np.float64)
    centre = np.asarray(grid.points)[int(grid.locate(exact[None])[0])]
    bad, best = Oracle(doc, files).check(np.array([exact, centre]))
    margin = float(doc.get("safety_margin", 0.0))
    # the planner tests the tool grown by the margin: a box's half-extents each grown by it,
    # whose corners lie sqrt(3) margins from the box (a sphere's: exactly the margin)
    if "sphere" not in (doc.get("tool") or {}):
        margin *= math.sqrt(3.0)
    assert bad or best <= margin + 1e-6 * (1 + best), f"{exc}: the oracle finds it free"


# ----------------------------------------------------------------------------- the property


def _one_scene(seed: int) -> dict[str, Any]:
    rng = np.random.default_rng([20261213, seed])
    doc, files = random_scene(rng)
    scene = parse_scene(doc, load_mesh=loader(files))
    grid = build_grid(scene)
    comp = free_component(grid, rng)
    if len(comp) < 2:
        return {"outcome": "no free pair"}
    request = random_request(rng, grid, comp)
    try:
        result = plan_doc(scene, grid, request)
    except WaypointError as exc:  # an exact target its cell's centre cannot reach
        check_refused_target(exc, doc, files, grid, request)
        return {"outcome": "refused target"}
    except (AntsFailedError, NoPathError) as exc:
        # AntsFailedError: few ants found no path (paper preset); NoPathError only when an
        # auto-mode order needs a leg the component does not have -- neither returns a path
        return {"outcome": type(exc).__name__}
    path = np.asarray(result["waypoints"], np.float64)
    where = f"seed {seed}: scene {json.dumps(doc)} request {request.to_doc()}"
    assert path.ndim == 2 and path.shape[1] == 3 and len(path) >= 2, where
    assert np.all(path >= scene.workspace_min - 1e-9) and \
        np.all(path <= scene.workspace_max + 1e-9), f"path leaves the workspace; {where}"
    bad, best = Oracle(doc, files).check(path)
    assert bad == [], f"unsafe segments {bad} of {path.tolist()}; {where}"
    assert len(result["waypoint_clearance"]) == len(path), where
    mc = result["min_clearance"]
    margin = float(doc.get("safety_margin", 0.0))
    assert result["safety_margin"] == margin, where
    assert mc is None or mc > margin, f"min_clearance {mc} within the margin {margin}; {where}"
    assert math.isinf(best) or best >= margin - 1e-6 * (1 + best), f"oracle {best}; {where}"
    if math.isinf(best):
        assert mc is None or mc > 0, where
    else:
        assert mc is not None and mc > 0, where
        # the reported clearance is FCL's too: it must agree with ours (markers aside)
        assert mc <= best + 1e-6 * (1 + best), f"min_clearance {mc} > oracle {best}; {where}"
    return {"outcome": "certified", "preset": request.preset, "mode": request.mode,
            "smooth": result["smooth"], "tool": scene.tool.kind,
            "connectivity": scene.connectivity, "margin": margin > 0,
            "meshes": sum("mesh" in o for o in doc["obstacles"]),
            "shells": sum(o.get("mesh", "").startswith("m6.") for o in doc["obstacles"]),
            "junk": sum(o.get("mesh", "").startswith("m7.") for o in doc["obstacles"]),
            "khi": sum(o.get("mesh", "") in KHI_BYTES for o in doc["obstacles"])}


_TALLY: list[dict[str, Any]] = []


@pytest.mark.parametrize("chunk", range(math.ceil(N_SCENES / CHUNK)))
def test_random_scenes_paths_are_safe(chunk: int) -> None:
    for seed in range(chunk * CHUNK, min((chunk + 1) * CHUNK, N_SCENES)):
        _TALLY.append(_one_scene(seed))


def test_random_scenes_cover_the_space() -> None:
    """The property test above really exercised every combination it claims to."""
    if len(_TALLY) < N_SCENES:
        pytest.skip("run with the property test")
    done = [t for t in _TALLY if t["outcome"] == "certified"]
    assert len(done) >= 0.8 * N_SCENES, [t["outcome"] for t in _TALLY]
    for key, values in (("preset", {"paper", "default"}), ("mode", {"manual", "auto"}),
                        ("smooth", {True, False}), ("tool", {"sphere", "box"}),
                        ("connectivity", set(CONNECTIVITIES))):
        assert {t[key] for t in done} == values, key
    assert sum(t["meshes"] > 0 for t in done) >= N_SCENES // 4
    assert sum(t["shells"] > 0 for t in done) >= N_SCENES // 40
    assert sum(t["junk"] > 0 for t in done) >= N_SCENES // 40
    assert sum(t["margin"] for t in done) >= N_SCENES // 20
    if KHI_BYTES:
        assert sum(t["khi"] > 0 for t in done) >= 5


# ----------------------------------------------------------------------------- a lying smoother

WALL = {"workspace": {"min": [0, 0, 0], "max": [10, 10, 1]}, "cells": [10, 10, 1],
        "tool": {"sphere": 0.2}, "connectivity": "26",
        "obstacles": [{"box": {"min": [4, 0, 0], "max": [6, 8, 1]}}]}
ENDS = ((1.5, 1.5, 0.5), (8.5, 1.5, 0.5))
FAST = {"colonies": 3, "ants": 5}


@pytest.fixture
def lying_smoother(monkeypatch: pytest.MonkeyPatch) -> None:
    """World.segments_free (the smoother's check) says every segment is free."""
    monkeypatch.setattr(World, "segments_free",
                        lambda self, a, b: np.ones(len(np.reshape(a, (-1, 3))), bool))


def _wall_request(seed: int = 3) -> PlanRequest:
    return PlanRequest(waypoints=ENDS, smooth=True, seed=seed, params=FAST)


def test_honest_smoother_gives_a_certified_path() -> None:
    scene = parse_scene(WALL)
    result = plan_doc(scene, build_grid(scene), _wall_request())
    assert result["min_clearance"] > 0
    assert all(c > 0 for c in result["waypoint_clearance"])
    bad, _ = Oracle(WALL, {}).check(np.asarray(result["waypoints"]))
    assert bad == []


def test_run_plan_fails_loudly_when_the_smoother_lies(lying_smoother: None) -> None:
    scene = parse_scene(WALL)
    with pytest.raises(UnsafePathError, match=r"segment \d+ from \[.*\] to \[.*\] touches"):
        plan_doc(scene, build_grid(scene), _wall_request())


def test_cli_fails_loudly_when_the_smoother_lies(lying_smoother: None, tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    from antpath.service.cli.main import main

    scene_file = tmp_path / "wall.json"
    scene_file.write_text(json.dumps(WALL))
    out = tmp_path / "out"
    wps = ";".join(",".join(map(str, w)) for w in ENDS)
    code = main(["plan", str(scene_file), "--waypoints", wps, "--smooth", "--seed", "3",
                 "--colonies", "3", "--ants", "5", "--json", "--quiet", "--out", str(out)])
    captured = capsys.readouterr()
    assert code == 3                                   # a bug: distinct from user errors (2)
    assert re.search(r"BUG: unsafe path refused: segment \d+ from", captured.err)
    assert len(captured.err.strip().splitlines()) == 1
    assert captured.out == ""                          # no result printed
    assert not (out / "waypoints.txt").exists()        # no path written
    failed = list(out.glob("*.failed.mcap"))
    assert len(failed) == 1 and not list(out.glob("*[0-9].mcap"))
    from antpath.service.artifacts.replay import read_run

    run = read_run(failed[0])
    assert run.result is None and run.status == "error"
    assert "UnsafePathError" in run.status_message and "segment" in run.status_message


def test_api_fails_loudly_when_the_smoother_lies(lying_smoother: None, tmp_path: Path,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    from fastapi.testclient import TestClient

    from antpath.service.execution import jobs
    from antpath.service.execution.executor import ThreadExecutor
    from antpath.service.server.app import create_app

    # run the pool's jobs in this process, so the monkeypatched World is the one they use
    def in_process(scheduler: object, *, workers: int, data_dir: Path) -> ThreadExecutor:
        return ThreadExecutor(2, data_dir=data_dir)

    monkeypatch.setattr(jobs, "open_executor", in_process)
    with TestClient(create_app(tmp_path, workers=1), raise_server_exceptions=False) as c:
        sid = c.post("/scenes", json=WALL).json()["id"]
        body = {"scene_id": sid, "waypoints": [list(w) for w in ENDS], "smooth": True,
                "seed": 3, "params": FAST}
        plan = c.post("/plans?wait=60", json=body).json()
        assert plan["status"] == "failed", plan
        assert plan["result"] is None
        err = plan["error"]
        assert err["status"] == 500 and err["type"] == "/problems/plan-failed"
        assert "segment" in err["detail"] and "touches an obstacle" in err["detail"]
        assert c.get(f"/plans/{plan['id']}/waypoints.txt").status_code == 409
        # the recording exists and says why, with no result in it
        from antpath.service.artifacts.replay import read_run

        run = read_run(c.get(f"/runs/{plan['id']}.mcap").content)
        assert run.result is None and "segment" in run.status_message
        # and an honest plan on the same service still works
        monkeypatch.undo()
        ok = c.post("/plans?wait=60", json=body).json()
        assert ok["status"] == "done" and ok["result"]["min_clearance"] > 0



def test_replay_verify_fails_loudly_when_the_smoother_lies(tmp_path: Path,
                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    from antpath.service.artifacts.replay import read_run, verify_run
    from antpath.service.cli.main import main

    scene = parse_scene(WALL)
    grid = build_grid(scene)
    mcap = tmp_path / "run.mcap"
    with open(mcap, "wb") as f:
        recorded = plan_report(scene, grid, _wall_request(), record=f).to_doc()
    assert read_run(mcap).result["waypoints"] == recorded["waypoints"]
    assert verify_run(mcap).identical
    monkeypatch.setattr(World, "segments_free",
                        lambda self, a, b: np.ones(len(np.reshape(a, (-1, 3))), bool))
    with pytest.raises(UnsafePathError, match=r"segment \d+"):
        verify_run(mcap)
    assert main(["replay", str(mcap), "--verify"]) == 3


def test_certify_names_the_segment_through_the_wall() -> None:
    scene = parse_scene(WALL)
    path = np.array([[1.5, 9.5, 0.5], [1.5, 1.5, 0.5], [8.5, 1.5, 0.5], [8.5, 9.5, 0.5]])
    cert = World(scene).certify(path)
    assert not cert.safe and cert.unsafe_segments == (1,)
    assert Oracle(WALL, {}).check(path)[0] == [1]



@pytest.mark.parametrize("seed", range(40))
def test_oracle_agrees_with_certify_on_random_segments(seed: int) -> None:
    """The oracle is not vacuous: on random (mostly unsafe) polylines it flags the same
    segments as World.certify (two implementations over the same FCL primitives)."""
    rng = np.random.default_rng([7, seed])
    doc, files = random_scene(rng)
    scene = parse_scene(doc, load_mesh=loader(files))
    lo, hi = scene.workspace_min, scene.workspace_max
    path = lo + rng.random((9, 3)) * (hi - lo)
    cert = World(scene).certify(path)
    bad, best = Oracle(doc, files).check(path)
    if set(bad) != set(cert.unsafe_segments):
        # a disagreement is only acceptable for a near-tangent contact
        for k in set(bad) ^ set(cert.unsafe_segments):
            sub = Oracle(doc, files)
            sub.pad *= 1e3
            assert k in sub.check(path[k:k + 2])[0] or k in cert.unsafe_segments, (
                f"segment {k}: oracle {bad}, certify {cert.unsafe_segments}; "
                f"{json.dumps(doc)} {path.tolist()}")
    if doc["obstacles"]:
        _ORACLE_HITS.append(len(bad))


_ORACLE_HITS: list[int] = []


def test_oracle_flags_something() -> None:
    if len(_ORACLE_HITS) < 20:
        pytest.skip("run with the cross-check")
    assert sum(_ORACLE_HITS) >= 40


def test_replay_verify_catches_a_tampered_recorded_path() -> None:
    """A recording whose result was edited to cross the wall: ``verify_run`` re-plans from
    the file and reports the difference (plain ``read_run`` shows what was recorded)."""
    from antpath.service.artifacts.recording import mcap_bytes
    from antpath.service.artifacts.replay import read_run, verify_run

    scene = parse_scene(WALL)
    grid = build_grid(scene)
    request = _wall_request()
    honest = plan_doc(scene, grid, request)
    tampered = dict(honest, waypoints=[list(ENDS[0]), list(ENDS[1])])
    assert not World(scene).certify(np.asarray(tampered["waypoints"])).safe
    data = mcap_bytes(scene, grid, request, tampered)
    assert read_run(data).result["waypoints"] == tampered["waypoints"]
    report = verify_run(data)
    assert not report.identical
    assert any(d.startswith("waypoints") for d in report.differences), report.differences
