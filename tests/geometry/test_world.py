
import fcl
import numpy as np
import pytest
import trimesh

from antpath.geometry.collision import World
from antpath.geometry.lattice import point_coordinates
from antpath.geometry.scene import MeshSource, parse_scene
from tests.helpers import KHI


def khi_loader(ob, where):
    p = KHI / ob["mesh"]
    return MeshSource(p.name, p.read_bytes(), "stl")


def grid(s):
    return point_coordinates(s.workspace_min, s.workspace_max, s.cells)


def cube(obstacles, tool, cells=(3, 3, 3)):
    return parse_scene({"workspace": {"min": [0, 0, 0], "max": list(map(float, cells))},
                        "cells": list(cells), "tool": tool, "obstacles": obstacles})


@pytest.mark.parametrize("tool,expect", [
    ({"sphere": 0.3}, 1),            # ball r .2 + .3 < 1: only the middle
    ({"sphere": 0.85}, 7),           # reaches the 6 face neighbours (distance 1 < 1.05)
    ({"box": [0.3, 0.3, 0.3]}, 1),
    ({"box": [0.85, 0.85, 0.85]}, 7),    # edge neighbour: gap .15*sqrt2 = .212 > .2
    ({"box": [0.9, 0.9, 0.9]}, 27),      # corner neighbour: gap .1*sqrt3 = .173 < .2
])
def test_middle_sphere(tool, expect):
    s = cube([{"sphere": {"center": [1.5, 1.5, 1.5], "radius": 0.2}}], tool)
    b = World(s).points_blocked(grid(s))
    assert b.sum() == expect
    assert b[13]


@pytest.mark.parametrize("tool,expect", [
    ({"sphere": 0.4}, 1), ({"sphere": 0.6}, 7), ({"box": [0.6, 0.6, 0.6]}, 27),
    ({"box": [0.6, 0.1, 0.1]}, 3)])
def test_middle_box(tool, expect):
    s = cube([{"box": {"min": [1.1, 1.1, 1.1], "max": [1.9, 1.9, 1.9]}}], tool)
    assert World(s).points_blocked(grid(s)).sum() == expect


def test_box_tool_corner_sphere():
    # corner cell centre (0.5,0.5,0.5); box .85: nearest box point (1.35,..) to (1.5,..)
    s = cube([{"sphere": {"center": [1.5, 1.5, 1.5], "radius": 0.2}}], {"box": [0.85] * 3})
    d = np.linalg.norm([0.15] * 3)
    assert d > 0.2 and not World(s).points_blocked(grid(s))[0]


def test_points_markers():
    s = cube([{"points": [14]}], {"sphere": 0.4})
    w = World(s)
    p = grid(s)
    assert w.points_blocked(p).tolist() == [i == 13 for i in range(27)]
    assert not w.segments_free(p[[12]], p[[14]])[0]       # passes through the middle centre
    assert w.segments_free(p[[0]], p[[2]])[0]


def _fcl_scene(s):
    objs = []
    for ob in s.obstacles:
        if hasattr(ob, "mesh"):
            m = fcl.BVHModel()
            m.beginModel(len(ob.mesh.vertices), len(ob.mesh.faces))
            m.addSubModel(ob.mesh.vertices, ob.mesh.faces)
            m.endModel()
            objs.append(("mesh", fcl.CollisionObject(m), ob.mesh))
        elif hasattr(ob, "radius") and hasattr(ob, "height"):
            ax = {"x": [0, np.pi / 2, 0], "y": [np.pi / 2, 0, 0], "z": [0, 0, 0]}[ob.axis]
            R = trimesh.transformations.euler_matrix(*ax)[:3, :3]
            objs.append(("p", fcl.CollisionObject(fcl.Cylinder(ob.radius, ob.height),
                                                   fcl.Transform(R, ob.center)), None))
        elif hasattr(ob, "radius"):
            objs.append(("p", fcl.CollisionObject(fcl.Sphere(ob.radius),
                                                   fcl.Transform(ob.center)), None))
        else:
            objs.append(("p", fcl.CollisionObject(fcl.Box(*(ob.max - ob.min)),
                                                   fcl.Transform((ob.min + ob.max) / 2)),
                         None))
    return objs


def _tool(tool, a, b):
    d = b - a
    L = np.linalg.norm(d)
    mid = (a + b) / 2
    if "sphere" in tool:
        if L == 0:
            return fcl.CollisionObject(fcl.Sphere(tool["sphere"]), fcl.Transform(mid))
        z = np.array([0, 0, 1.0])
        v = np.cross(z, d / L)
        ang = np.arccos(np.clip(np.dot(z, d / L), -1, 1))
        R = (trimesh.transformations.rotation_matrix(ang, v)[:3, :3]
             if np.linalg.norm(v) > 1e-12 else np.eye(3))
        return fcl.CollisionObject(fcl.Capsule(tool["sphere"], L), fcl.Transform(R, mid))
    h = np.array(tool["box"])
    pts = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * h
    hull = trimesh.convex.convex_hull(np.concatenate([pts + a, pts + b]))
    faces = np.hstack([np.full((len(hull.faces), 1), 3), hull.faces]).ravel()
    return fcl.CollisionObject(fcl.Convex(hull.vertices, len(hull.faces), faces))


def _collides(objs, tool_obj):
    return any(fcl.collide(tool_obj, o, fcl.CollisionRequest(), fcl.CollisionResult())
               for _, o, _ in objs)


@pytest.mark.parametrize("seed", range(6))
def test_random_scenes_agree_with_fcl(seed):
    rng = np.random.default_rng(seed)
    tool = {"sphere": float(rng.uniform(0.05, 0.4))} if seed % 2 else \
        {"box": rng.uniform(0.05, 0.4, 3).tolist()}
    obs = []
    for _ in range(3):
        c = rng.uniform(0.5, 4.5, 3).tolist()
        k = rng.integers(3)
        if k == 0:
            obs.append({"sphere": {"center": c, "radius": float(rng.uniform(0.1, 0.8))}})
        elif k == 1:
            lo = np.array(c)
            obs.append({"box": {"min": c, "max": (lo + rng.uniform(0.1, 1.2, 3)).tolist()}})
        else:
            obs.append({"cylinder": {"center": c, "radius": float(rng.uniform(0.1, 0.6)),
                                     "height": float(rng.uniform(0.2, 1.5)),
                                     "axis": "xyz"[rng.integers(3)]}})
    ico = trimesh.creation.icosphere(subdivisions=2)
    data = trimesh.exchange.stl.export_stl(ico)
    obs.append({"mesh": "ico.stl", "scale": [0.8, 0.5, 0.6], "position":
                rng.uniform(1, 4, 3).tolist(), "rotation_deg": rng.uniform(0, 90, 3).tolist()})
    s = parse_scene({"workspace": {"min": [0, 0, 0], "max": [5, 5, 5]}, "cells": [10, 10, 10],
                     "tool": tool, "obstacles": obs},
                    load_mesh=lambda ob, w: MeshSource("ico.stl", data, "stl"))
    w = World(s)
    objs = _fcl_scene(s)
    mesh = s.obstacles[-1].mesh
    p = grid(s)
    blocked = w.points_blocked(p)
    for i in rng.choice(len(p), 300, replace=False):
        hit = _collides(objs, _tool(tool, p[i], p[i]))
        inside = bool(mesh.contains(p[[i]])[0])
        if blocked[i]:
            assert hit or inside, i
        else:
            assert not hit and not inside, i
    # segments: random pairs, short and long
    a = p[rng.integers(len(p), size=400)]
    b = np.where(rng.random((400, 1)) < 0.5, a + rng.normal(0, 0.6, (400, 3)),
                 p[rng.integers(len(p), size=400)])
    free = w.segments_free(a, b)
    assert free.any() and (~free).any()
    for k in np.flatnonzero(free)[:150]:
        assert not _collides(objs, _tool(tool, a[k], b[k])), k
    n_blocked_agree = sum(_collides(objs, _tool(tool, a[k], b[k])) or blocked_any(w, a[k], b[k])
                          for k in np.flatnonzero(~free)[:60])
    assert n_blocked_agree == min(60, (~free).sum())


def blocked_any(w, a, b):
    return bool(w.points_blocked(np.stack([a, b])).any())


@pytest.mark.parametrize("name", sorted(p.name for p in KHI.glob("*.stl")))
def test_khi_interiors_blocked(name):
    s0 = parse_scene({"workspace": {"min": [-1, -1, -1], "max": [1, 1, 1]}, "cells": [1, 1, 1],
                      "obstacles": [{"mesh": name}]}, load_mesh=khi_loader)
    lo, hi = s0.obstacles[0].mesh.bounds
    pitch = min(0.01, float(min(hi - lo)) / 6)
    s = parse_scene({"workspace": {"min": (lo - 0.05).tolist(), "max": (hi + 0.05).tolist()},
                     "pitch": pitch, "tool": {"sphere": 0.001}, "obstacles": [{"mesh": name}]},
                    load_mesh=khi_loader)
    mesh = s.obstacles[0].mesh
    w = World(s)
    p = grid(s)
    blocked = w.points_blocked(p)
    assert blocked.any() and not blocked.all()
    # deep inside: the point is farther than 5 mm from the surface and inside by winding
    # majority of ray tests (trimesh) on watertight ones; for open shells, the cells enclosed
    # in every axis direction by the shell (a ray both ways along x, y and z hits it)
    rng = np.random.default_rng(0)
    sample = p[rng.choice(len(p), min(len(p), 3000), replace=False)]
    far = trimesh.proximity.signed_distance(mesh, sample)
    depth = min(0.005, float(min(hi - lo)) / 8)
    deep = sample[far > depth]
    assert len(deep) > 0 or "LOGO" in name   # the logo's strokes are thinner than 2 cells
    assert w.points_blocked(deep).all()
    outside = sample[far < -depth]
    if mesh.is_watertight:
        assert not w.points_blocked(outside).any()


def test_certify():
    s = cube([{"sphere": {"center": [1.5, 1.5, 1.5], "radius": 0.4}}], {"sphere": 0.2})
    w = World(s)
    c = w.certify(np.array([[0.5, 1.5, 1.5], [2.5, 1.5, 1.5]]))
    assert not c.safe and c.unsafe_segments == (0,) and c.min_clearance == 0.0
    assert np.allclose(c.waypoint_clearance, 1.0 - 0.6, atol=1e-6)
    path = np.array([[0.5, 0.5, 1.5], [2.5, 0.5, 1.5], [2.5, 2.5, 1.5]])
    c = w.certify(path)
    assert c.safe and c.unsafe_segments == ()
    assert c.min_clearance == pytest.approx(1.0 - 0.6, abs=1e-5)
    assert w.segments_free(path[:-1], path[1:]).all()
    sb = cube([{"box": {"min": [1.2, 1.2, 1.2], "max": [1.8, 1.8, 1.8]}}], {"box": [0.3] * 3})
    c = World(sb).certify(np.array([[0.5, 0.5, 0.5], [2.5, 2.5, 2.5], [2.5, 2.5, 0.5]]))
    assert c.unsafe_segments == (0,)


def test_long_segment_through_mesh_between_free_points():
    s = parse_scene({"workspace": {"min": [-0.6, -0.6, -0.2], "max": [0.6, 0.6, 1.2]},
                     "cells": [20, 20, 20], "tool": {"sphere": 0.01},
                     "obstacles": [{"mesh": "WD002N_F502_Cabinet_body.stl"}]},
                    load_mesh=khi_loader)
    w = World(s)
    a = np.array([[0.0, -0.1, -0.15], [0.5, 0.5, -0.15]])
    b = np.array([[0.0, -0.1, 1.15], [0.5, 0.5, 1.15]])
    assert w.segments_free(a, b).tolist() == [False, True]
    assert w.certify(np.stack([a[0], b[0]])).unsafe_segments == (0,)
