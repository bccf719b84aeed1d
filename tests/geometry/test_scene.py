
import numpy as np
import pytest
import trimesh

from antpath.geometry.errors import GridLimitError, MeshError, SceneError
from antpath.geometry.scene import (
    BoxObstacle,
    CylinderObstacle,
    MeshObstacle,
    MeshSource,
    PointObstacle,
    SphereObstacle,
    load_mesh_bytes,
    mesh_summary,
    parse_scene,
    scene_to_doc,
)
from tests.helpers import KHI

TET = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
                      [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
TET_STL = trimesh.exchange.stl.export_stl(TET)


def loader(data=TET_STL):
    return lambda ob, where: MeshSource("tet.stl", data, "stl")


def base(**kw):
    doc = {"workspace": {"min": [0, 0, 0], "max": [3, 3, 3]}, "cells": [3, 3, 3]}
    doc.update(kw)
    return doc


def test_every_kind_parses():
    s = parse_scene(base(obstacles=[
        {"mesh": "tet.stl"}, {"mesh_id": "ab" * 32},
        {"box": {"min": [0, 0, 0], "max": [1, 1, 1]}},
        {"sphere": {"center": [1, 1, 1], "radius": 0.5}},
        {"cylinder": {"center": [1, 1, 1], "radius": 0.5, "height": 2, "axis": "x"}},
        {"points": [1, 27]}, {"points": {"from": 2, "to": 4}}]), load_mesh=loader())
    kinds = [type(o) for o in s.obstacles]
    assert kinds == [MeshObstacle, MeshObstacle, BoxObstacle, SphereObstacle,
                     CylinderObstacle, PointObstacle, PointObstacle]
    assert s.obstacles[5].indices.tolist() == [0, 26]
    assert s.obstacles[6].indices.tolist() == [1, 2, 3]
    assert s.obstacles[1].mesh_id == "ab" * 32
    assert s.tool.kind == "box" and np.allclose(s.tool.size, 0.5)
    assert s.connectivity == "26" and s.n_points == 27
    again = parse_scene(scene_to_doc(s), load_mesh=loader())
    assert again.content_hash == s.content_hash


def test_pose_semantics():
    # vertex (1,0,0) of the tet: scale 2 -> (2,0,0); Rx 90 keeps; Ry 90 -> (0,0,-2);
    # Rz 90 keeps (0,0,-2); translate (1,2,3) -> (1,2,1)
    s = parse_scene(base(obstacles=[{"mesh": "t", "scale": 2, "position": [1, 2, 3],
                                     "rotation_deg": [90, 90, 90]}]), load_mesh=loader())
    v = s.obstacles[0].mesh.vertices
    assert np.min(np.linalg.norm(v - [1, 2, 1], axis=1)) < 1e-9
    # vertex (0,1,0): scale (1,3,1) -> (0,3,0); Rx 90 -> (0,0,3); Ry 0; Rz 0
    s = parse_scene(base(obstacles=[{"mesh": "t", "scale": [1, 3, 1],
                                     "rotation_deg": [90, 0, 0]}]), load_mesh=loader())
    assert np.min(np.linalg.norm(s.obstacles[0].mesh.vertices - [0, 0, 3], axis=1)) < 1e-9
    # order check: Rz after Rx. (1,0,0): Rx 90 keeps, Rz 90 -> (0,1,0)
    s = parse_scene(base(obstacles=[{"mesh": "t", "rotation_deg": [90, 0, 90]}]),
                    load_mesh=loader())
    v = s.obstacles[0].mesh.vertices
    assert np.min(np.linalg.norm(v - [0, 1, 0], axis=1)) < 1e-9
    # (0,1,0): Rx90 -> (0,0,1), Rz keeps (0,0,1); the other order would give (-1,0,0)
    assert np.min(np.linalg.norm(v - [-1, 0, 0], axis=1)) > 0.5


def test_pitch():
    s = parse_scene({"workspace": {"min": [0, 0, 0], "max": [1, 2, 0.01]}, "pitch": 0.3})
    assert s.cells == (3, 7, 1)
    assert np.allclose(s.pitch, [1 / 3, 2 / 7, 0.01])


@pytest.mark.parametrize("doc,err,field", [
    (base(extra=1), SceneError, "extra"),
    (base(obstacles=[{"box": {"min": [0, 0, 0], "max": [1, 1, 1], "q": 1}}]), SceneError,
     "obstacles[0].box.q"),
    (base(workspace={"min": [0, 0, 0], "max": [1, 0, 1]}), SceneError, "workspace.max"),
    (base(workspace={"min": [0, 0, float("nan")], "max": [1, 1, 1]}), SceneError,
     "workspace.min[2]"),
    (base(cells=[3, 0, 3]), SceneError, "cells[1]"),
    (base(cells=[3, 2.5, 3]), SceneError, "cells[1]"),
    (base(cells=[3000, 3000, 3000]), GridLimitError, "cells"),
    (base(tool={"sphere": 2}), SceneError, "tool.sphere"),
    (base(tool={"box": [1, 2, 1]}), SceneError, "tool.box"),
    (base(tool={"sphere": -1}), SceneError, "tool.sphere"),
    (base(connectivity="8"), SceneError, "connectivity"),
    (base(obstacles=[{"sphere": {"center": [1, 1, 1], "radius": -1}}]), SceneError,
     "obstacles[0].sphere.radius"),
    (base(obstacles=[{"cylinder": {"center": [1, 1, 1], "radius": 1, "height": 1,
                                   "axis": "w"}}]), SceneError, "obstacles[0].cylinder.axis"),
    (base(obstacles=[{"cylinder": {"center": [1, 1, 1], "radius": 1, "height": -1}}]),
     SceneError, "obstacles[0].cylinder.height"),
    (base(obstacles=[{"points": [1, 28]}]), SceneError, "obstacles[0].points[1]"),
    (base(obstacles=[{"points": {"from": 0, "to": 3}}]), SceneError,
     "obstacles[0].points.from"),
    (base(obstacles=[{"box": {"min": [0, 0, 0], "max": [1, float("inf"), 1]}}]), SceneError,
     "obstacles[0].box.max[1]"),
    (base(obstacles=[{"sphere": {"center": "abc", "radius": 1}}]), SceneError,
     "obstacles[0].sphere.center"),
    (base(obstacles="x"), SceneError, "obstacles"),
    (base(obstacles=[{"mesh": "t", "scale": 0}]), SceneError, "obstacles[0].scale"),
])
def test_bad_input(doc, err, field):
    with pytest.raises(err) as info:
        parse_scene(doc, load_mesh=loader())
    assert info.value.field == field
    assert str(info.value).startswith(field)


def test_grid_limit_message():
    with pytest.raises(GridLimitError, match="1000000 cells exceeds the limit of 999"):
        parse_scene(base(cells=[100, 100, 100]), max_cells=999)


def test_deep_and_huge_input_do_not_crash():
    deep: list = [1]
    for _ in range(100_000):
        deep = [deep]
    with pytest.raises(SceneError):
        parse_scene(base(cells=deep))
    with pytest.raises(SceneError):
        parse_scene(base(obstacles=[{"points": list(range(1, 10**5))}]))


@pytest.mark.parametrize("data,msg", [
    (b"", "empty"), (b"garbage" * 3, "cannot read|no triangles"),
    (trimesh.exchange.stl.export_stl(trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [2, 0, 0]],
                                                     [[0, 1, 2]], process=False)),
     "degenerate"),
])
def test_bad_meshes(data, msg):
    with pytest.raises(MeshError, match=msg) as info:
        parse_scene(base(obstacles=[{"box": {"min": [0, 0, 0], "max": [1, 1, 1]}},
                                    {"mesh": "x.stl"}]), load_mesh=loader(data))
    assert info.value.field == "obstacles[1].mesh"


def test_nonfinite_mesh():
    v = TET.vertices.copy()
    v[0, 0] = np.nan
    data = trimesh.exchange.stl.export_stl(trimesh.Trimesh(v, TET.faces, process=False))
    with pytest.raises(MeshError, match="non-finite"):
        load_mesh_bytes(data, "stl", name="bad.stl")


def test_khi_meshes_load():
    for f in sorted(KHI.glob("*.stl")):
        m = load_mesh_bytes(f.read_bytes(), "stl", name=f.name)
        info = mesh_summary(m)
        assert info["triangles"] > 1000
        assert info["watertight"] == ("WD002N_F502_C" not in f.name)


def test_content_hash():
    doc = base(tool={"sphere": 0.2}, obstacles=[{"mesh": "t", "position": [1, 1, 1]},
                                                {"sphere": {"center": [1, 1, 1], "radius": 1}}])
    h = parse_scene(doc, load_mesh=loader()).content_hash
    assert parse_scene(doc, load_mesh=loader()).content_hash == h
    changed = [base(tool={"sphere": 0.21}, obstacles=doc["obstacles"]),
               base(tool={"sphere": 0.2}, obstacles=[{"mesh": "t", "position": [1, 1, 1.001]},
                                                     doc["obstacles"][1]]),
               base(tool={"sphere": 0.2}, connectivity="6", obstacles=doc["obstacles"])]
    for d in changed:
        assert parse_scene(d, load_mesh=loader()).content_hash != h
    other = trimesh.exchange.stl.export_stl(TET.copy().apply_scale(1.01))
    assert parse_scene(doc, load_mesh=loader(other)).content_hash != h


def _stl600() -> bytes:
    m = trimesh.creation.icosphere(subdivisions=3)        # 1280 faces; keep 600
    m.update_faces(np.arange(600))
    return trimesh.exchange.stl.export_stl(m)


def test_a_truncated_binary_stl_says_how_many_triangles_it_holds():
    data = _stl600()
    assert len(data) == 84 + 50 * 600
    with pytest.raises(MeshError) as info:
        load_mesh_bytes(data[: 84 + 50 * 237 + 13], "stl", name="cut.stl", field="file")
    msg = str(info.value)
    assert info.value.field == "file"
    assert "truncated" in msg and "237 of 600 triangles" in msg
    assert "no triangles" not in msg


def test_random_bytes_are_not_an_stl():
    rng = np.random.default_rng(4)
    for n in (40, 5000, 84 + 50 * 7):
        with pytest.raises(MeshError) as info:
            load_mesh_bytes(rng.bytes(n), "stl", name="noise.stl")
        msg = str(info.value)
        assert "not an STL file" in msg and "no triangles" not in msg, msg


def test_a_broken_ascii_stl_says_so():
    with pytest.raises(MeshError, match="cannot read the ASCII STL"):
        load_mesh_bytes(b"solid x\nfacet normal 0 0 1\n outer loop\n vertex 1 2\n", "stl",
                        name="a.stl")
