"""Fuzzing the parsers for a bounded time (hypothesis, derandomized).

* ``load_mesh_bytes`` and ``parse_scene`` directly: only ``GeometryError`` may come out.
* ``POST /meshes`` and ``POST /scenes`` through TestClient: never a 5xx; every error is
  problem JSON.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from antpath.geometry.errors import GeometryError
from antpath.geometry.scene import MeshSource, Scene, load_mesh_bytes, parse_scene
from antpath.service.server.app import create_app
from tests.service import corpus

FUZZ = settings(derandomize=True, deadline=None, database=None,
                suppress_health_check=list(HealthCheck))
FAST = settings(FUZZ, max_examples=300)
API = settings(FUZZ, max_examples=60)

# ----------------------------------------------------------------------------- mesh bytes

floats32 = st.floats(width=32, allow_nan=True, allow_infinity=True)
finite_small = st.floats(-1e6, 1e6, allow_nan=False)


@st.composite
def binary_stl(draw: Any) -> bytes:
    n = draw(st.integers(0, 12))
    claimed = draw(st.one_of(st.just(n), st.integers(0, 2**32 - 1)))
    header = draw(st.one_of(st.just(b""), st.just(b"solid x"), st.binary(max_size=80)))
    tris = [draw(st.lists(st.one_of(floats32, finite_small), min_size=12, max_size=12))
            for _ in range(n)]
    body = b"".join(struct.pack("<12fH", *t, draw(st.integers(0, 65535))) for t in tris)
    cut = draw(st.integers(0, 60))
    data = header.ljust(80, b"\0")[:80] + struct.pack("<I", claimed) + body
    return data[: len(data) - cut] if draw(st.booleans()) else data


def _num_text() -> st.SearchStrategy[str]:
    return st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr),
                     st.integers(-10, 10).map(str), st.sampled_from(["nan", "inf", "-inf",
                                                                     "1e999", "x", "", "--1"]))


@st.composite
def ascii_stl(draw: Any) -> bytes:
    lines = ["solid " + draw(st.text(max_size=10))]
    for _ in range(draw(st.integers(0, 4))):
        lines.append("facet normal " + " ".join(draw(_num_text()) for _ in range(3)))
        lines.append("outer loop")
        for _ in range(draw(st.integers(0, 4))):
            lines.append("vertex " + " ".join(draw(_num_text())
                                              for _ in range(draw(st.integers(0, 4)))))
        if draw(st.booleans()):
            lines += ["endloop", "endfacet"]
    if draw(st.booleans()):
        lines.append("endsolid")
    return "\n".join(lines).encode("utf-8", "replace")


@st.composite
def obj_text(draw: Any) -> bytes:
    lines = []
    for _ in range(draw(st.integers(0, 12))):
        if draw(st.booleans()):
            lines.append("v " + " ".join(draw(_num_text())
                                         for _ in range(draw(st.integers(0, 4)))))
        else:
            idx = draw(st.lists(st.integers(-12, 12).map(str) | st.just("1/2/3") | st.just("x"),
                                max_size=5))
            lines.append("f " + " ".join(idx))
    return "\n".join(lines).encode()


@st.composite
def ply_text(draw: Any) -> bytes:
    nv, nf = draw(st.integers(0, 5)), draw(st.integers(0, 3))
    fmt = draw(st.sampled_from(["ascii", "binary_little_endian", "binary_big_endian"]))
    head = ["ply", f"format {fmt} 1.0",
            f"element vertex {draw(st.one_of(st.just(nv), st.integers(0, 10**12)))}",
            "property float x", "property float y", "property float z",
            f"element face {draw(st.one_of(st.just(nf), st.integers(0, 10**9)))}",
            "property list uchar int vertex_indices", "end_header"]
    body: list[str] = []
    if fmt == "ascii":
        body += [" ".join(draw(_num_text()) for _ in range(3)) for _ in range(nv)]
        body += [" ".join(["3"] + [str(draw(st.integers(-6, 8))) for _ in range(3)])
                 for _ in range(nf)]
        return ("\n".join(head + body) + "\n").encode()
    blob = draw(st.binary(max_size=200))
    return ("\n".join(head) + "\n").encode() + blob


mesh_bytes = st.one_of(st.binary(max_size=600), binary_stl(), ascii_stl(), obj_text(),
                       ply_text())


@FAST
@given(data=mesh_bytes, kind=st.sampled_from(["stl", "obj", "ply", "STL", "png", ""]))
def test_load_mesh_bytes_raises_only_geometry_errors(data: bytes, kind: str) -> None:
    try:
        mesh = load_mesh_bytes(data, kind, name="fuzz")
    except GeometryError as exc:
        assert str(exc)
        return
    v = np.asarray(mesh.vertices)
    f = np.asarray(mesh.faces)
    assert len(f) > 0 and np.isfinite(v).all()
    assert f.min() >= 0 and f.max() < len(v)


# ----------------------------------------------------------------------------- scenes

json_scalar = st.one_of(st.none(), st.booleans(), st.integers(-2**70, 2**70),
                        st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8))
json_any = st.recursive(json_scalar, lambda c: st.lists(c, max_size=4)
                        | st.dictionaries(st.text(max_size=6), c, max_size=4), max_leaves=12)


def maybe(value: st.SearchStrategy[Any]) -> st.SearchStrategy[Any]:
    """Mostly a plausible value, sometimes any JSON at all."""
    return st.integers(0, 9).flatmap(lambda i: value if i else json_any)


num = st.one_of(st.floats(-20, 20), st.integers(-20, 20), st.floats(allow_nan=True),
                st.sampled_from([0, -0.0, 1e-300, 1e300, 2**63, -1]))
vec3 = maybe(st.lists(num, min_size=3, max_size=3))
lo3 = maybe(st.lists(st.integers(-5, 0) | st.floats(-5, 0), min_size=3, max_size=3))
hi3 = maybe(st.lists(st.integers(1, 6) | st.floats(1, 6), min_size=3, max_size=3))
inside3 = maybe(st.lists(st.floats(-1, 5), min_size=3, max_size=3))
pos = st.floats(0, 3) | st.integers(0, 4)
mesh_ref = st.sampled_from(["good.stl", "bad.stl", "nan.stl", "missing.stl"])


def obstacle() -> st.SearchStrategy[Any]:
    return maybe(st.one_of(
        st.fixed_dictionaries({"box": maybe(st.fixed_dictionaries({"min": lo3, "max": hi3}))}),
        st.fixed_dictionaries({"sphere": maybe(st.fixed_dictionaries(
            {"center": inside3, "radius": maybe(pos)}))}),
        st.fixed_dictionaries({"cylinder": maybe(st.fixed_dictionaries(
            {"center": inside3, "radius": maybe(pos), "height": maybe(pos)},
            optional={"axis": maybe(st.sampled_from(["x", "y", "z", "w"]))}))}),
        st.fixed_dictionaries({"points": maybe(st.one_of(
            st.lists(st.integers(-2, 80), max_size=6),
            st.fixed_dictionaries({"from": maybe(st.integers(-2, 80)),
                                   "to": maybe(st.integers(-2, 80))})))}),
        st.fixed_dictionaries({"mesh": maybe(mesh_ref)}, optional={
            "scale": maybe(st.one_of(num, st.lists(num, min_size=3, max_size=3))),
            "position": inside3, "rotation_deg": vec3}),
    ))


_scene = st.fixed_dictionaries(
    {"workspace": maybe(st.fixed_dictionaries({"min": lo3, "max": hi3})),
     "cells": maybe(st.lists(st.integers(1, 6) | st.integers(-1, 6) | st.floats(0, 6),
                             min_size=3, max_size=3))},
    optional={
              "tool": maybe(st.one_of(st.fixed_dictionaries({"sphere": maybe(num)}),
                                      st.fixed_dictionaries({"box": vec3}))),
              "connectivity": maybe(st.sampled_from(["26", "18", "6", "paper", 26, "4"])),
              "obstacles": maybe(st.lists(obstacle(), max_size=4))})
_pitch = st.builds(lambda d, p: {**{k: v for k, v in d.items() if k != "cells"}, "pitch": p},
                   _scene, maybe(num))
_extra = st.builds(lambda d, k, v: {**d, k: v}, _scene, st.text(max_size=6), json_any)
scene_doc = st.integers(0, 9).flatmap(
    lambda i: _scene if i > 2 else _pitch if i == 2 else json_any if i else _extra)

MESH_FILES = {"good.stl": corpus.good_stl(), "bad.stl": b"solid nothing",
              "nan.stl": corpus.meshes()["nan.stl"][0]}


def fuzz_loader(ob: Any, field: str) -> MeshSource:
    name = ob.get("mesh")
    if name not in MESH_FILES:
        raise GeometryError(f"no mesh {name!r}")
    return MeshSource(name=name, data=MESH_FILES[name], file_type="stl")


def _finite_scene(scene: Scene) -> None:
    assert np.isfinite(scene.workspace_min).all() and np.isfinite(scene.workspace_max).all()
    assert all(c >= 1 for c in scene.cells) and scene.n_points <= 5000
    assert np.isfinite(scene.tool.size).all() and (scene.tool.size >= 0).all()
    for ob in scene.obstacles:
        mesh = getattr(ob, "mesh", None)
        if mesh is not None:
            assert np.isfinite(np.asarray(mesh.vertices)).all(), "non-finite placed mesh"


@FAST
@given(doc=scene_doc)
def test_parse_scene_raises_only_geometry_errors(doc: Any) -> None:
    try:
        scene = parse_scene(doc, load_mesh=fuzz_loader, max_cells=5000)
    except GeometryError as exc:
        assert str(exc)
        return
    _finite_scene(scene)


@pytest.mark.parametrize("scale, position", [(1e308, [1.5e308, 0, 0]),
                                             ([1, 1, 1e308], [0, 0, 1.5e308]),
                                             (1e300, [0, 0, 0])])
def test_parse_scene_refuses_meshes_placed_at_infinity(scale: Any, position: list[float]
                                                       ) -> None:
    doc = {"workspace": {"min": [0, 0, 0], "max": [4, 4, 4]}, "cells": [2, 2, 2],
           "obstacles": [{"mesh": "good.stl", "scale": scale, "position": position}]}
    try:
        scene = parse_scene(doc, load_mesh=fuzz_loader)
    except GeometryError as exc:
        assert "obstacles[0]" in (exc.field or "") or "obstacles[0]" in str(exc)
        return
    _finite_scene(scene)


# ----------------------------------------------------------------------------- the API


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    app = create_app(tmp_path_factory.mktemp("fuzz"), workers=1, max_cells=2000,
                     max_upload=256 * 1024)
    with TestClient(app, raise_server_exceptions=False) as c:
        yield c


def _no_5xx(r: Any) -> None:
    assert r.status_code < 500, (r.status_code, r.text[:400])
    if r.status_code >= 400:
        assert r.headers["content-type"].startswith("application/problem+json")
        doc = r.json()
        assert doc["status"] == r.status_code and doc["detail"]


@API
@given(data=mesh_bytes, name=st.one_of(st.sampled_from(["a.stl", "a.obj", "a.ply", "a.STL"]),
                                       st.text(max_size=20)))
def test_upload_never_5xx(client: TestClient, data: bytes, name: str) -> None:
    try:
        r = client.post("/meshes", files={"file": (name, data)})
    except (UnicodeEncodeError, ValueError):
        return                                   # the client cannot even send that name
    _no_5xx(r)


def _api_scene(doc: Any, mesh_id: str) -> Any:
    """The scene document with file names swapped for the uploaded mesh's id."""
    if isinstance(doc, dict):
        out = {}
        for k, v in doc.items():
            if k == "mesh":
                out["mesh_id"] = mesh_id if v == "good.stl" else str(v)
            else:
                out[k] = _api_scene(v, mesh_id)
        return out
    if isinstance(doc, list):
        return [_api_scene(v, mesh_id) for v in doc]
    if isinstance(doc, float) and not math.isfinite(doc):
        return str(doc)                          # JSON cannot carry it
    return doc


@API
@given(doc=scene_doc)
def test_create_scene_never_5xx(client: TestClient, doc: Any) -> None:
    mesh = client.post("/meshes", files={"file": ("good.stl", MESH_FILES["good.stl"])})
    assert mesh.status_code in (200, 201)
    r = client.post("/scenes", json=_api_scene(doc, mesh.json()["id"]))
    _no_5xx(r)


def test_fuzz_budget(client: TestClient) -> None:
    """The service is healthy after the fuzzing."""
    assert client.get("/healthz").json()["status"] == "ok"


# ----------------------------------------------------------------------------- recordings


@pytest.fixture(scope="module")
def recording() -> bytes:
    import io

    from antpath.geometry.grid import build_grid
    from antpath.request import PlanRequest
    from antpath.service.execution.planning import plan_report

    scene = parse_scene({**corpus.W, "obstacles": [{"box": {"min": [1.2, 1.2, 1.2],
                                                            "max": [2.8, 2.8, 2.8]}}]})
    buf = io.BytesIO()
    plan_report(scene, build_grid(scene), PlanRequest(points=(1, 64), seed=1,
                                                       params={"colonies": 2, "ants": 3}),
                record=buf)
    return buf.getvalue()


@settings(FUZZ, max_examples=200)
@given(cuts=st.lists(st.tuples(st.integers(0, 10**7), st.integers(0, 255)), min_size=1,
                     max_size=4), truncate=st.integers(0, 10**7) | st.none())
def test_read_run_raises_only_user_errors(recording: bytes, cuts: list[tuple[int, int]],
                                          truncate: int | None) -> None:
    from antpath.service.artifacts.replay import read_run
    from antpath.service.errors import UserError

    data = bytearray(recording)
    for at, value in cuts:
        data[at % len(data)] = value
    if truncate is not None:
        data = data[: truncate % len(data)]
    try:
        run = read_run(bytes(data))
    except UserError as exc:
        assert str(exc)
        return
    assert run.request["seed"] == 1 or run.request is not None
