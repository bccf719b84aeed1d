"""The fast grid pipeline (numba move table, banded edge pass, safety) against references."""
import numpy as np
import pytest
import trimesh

from antpath.geometry import lattice
from antpath.geometry.collision import World
from antpath.geometry.grid import build_grid
from antpath.geometry.lattice import CONNECTIVITIES, move_table, safety_values
from antpath.geometry.scene import MeshSource, parse_scene

ICO = trimesh.exchange.stl.export_stl(trimesh.creation.icosphere(subdivisions=2))


def _reference_move_table(cells, connectivity):
    """The former numpy construction: fixed slots, then a stable compaction."""
    nx, ny, nz = cells
    cx, cy, cz = lattice.cell_indices(cells)
    n = cx.size
    cols, valid = [], []

    def add(tx, ty, tz, ok):
        ok = ok & (tx >= 0) & (tx < nx) & (ty >= 0) & (ty < ny) & (tz >= 0) & (tz < nz)
        cols.append(np.where(ok, lattice.point_index(tx, ty, tz, cells) + 1, 0))
        valid.append(ok)

    every = np.ones(n, bool)
    if connectivity == "paper":
        add(cx, cy, cz, every)
        for dx, dy in lattice._PAPER_PLANE:
            add(cx + dx, cy + dy, cz, every)
        for dx, dy in ((0, 0),) + lattice._PAPER_PLANE:
            for level in range(nz):
                add(cx + dx, cy + dy, np.full(n, level), cz != level)
    else:
        add(cx, cy, cz, every)
        for dx, dy, dz in lattice.offsets(connectivity):
            add(cx + dx, cy + dy, cz + dz, every)
    table = np.stack(cols, axis=1)
    order = np.argsort(~np.stack(valid, axis=1), axis=1, kind="stable")
    table = np.take_along_axis(table, order, axis=1)
    width = 9 * nz if connectivity == "paper" else table.shape[1]
    if table.shape[1] < width:
        table = np.pad(table, ((0, 0), (0, width - table.shape[1])))
    return np.ascontiguousarray(table[:, :width], dtype=np.int32)


@pytest.mark.parametrize("cells", [(1, 1, 1), (2, 1, 3), (4, 3, 5), (6, 6, 4), (1, 5, 1),
                                   (3, 1, 1), (5, 7, 2)])
@pytest.mark.parametrize("conn", CONNECTIVITIES)
def test_move_table_and_safety_match_reference(cells, conn):
    ref = _reference_move_table(cells, conn)
    mov = move_table(cells, conn)
    assert mov.dtype == np.int32 and mov.shape == ref.shape and np.array_equal(mov, ref)
    obs = (np.random.default_rng(len(ref)).random(len(ref)) < 0.7).astype(np.uint8)
    nb = ref[:, 1:]
    present = nb > 0
    v = present.sum(axis=1)
    u = (present & (obs[np.maximum(nb, 1) - 1] == 0)).sum(axis=1)
    expect = np.where(v > 0, (v - u) / np.maximum(v, 1), 1.0)
    assert np.array_equal(safety_values(mov, obs), expect)


def _mixed(conn, tool, cells=(7, 6, 5)):
    doc = {"workspace": {"min": [0, 0, 0], "max": [3.5, 3.0, 2.5]}, "cells": list(cells),
           "tool": tool, "connectivity": conn, "obstacles": [
               {"box": {"min": [0.4, 0.3, 0.2], "max": [1.1, 0.9, 0.8]}},
               {"sphere": {"center": [2.6, 0.8, 1.3], "radius": 0.35}},
               {"cylinder": {"center": [1.6, 2.2, 1.2], "radius": 0.2, "height": 1.6,
                             "axis": "z"}},
               {"mesh": "ico.stl", "scale": [0.5, 0.4, 0.45], "position": [2.4, 2.1, 0.9],
                "rotation_deg": [10, 20, 30]},
               {"points": [3, 100]}]}
    return parse_scene(doc, load_mesh=lambda ob, w: MeshSource("ico.stl", ICO, "stl"))


@pytest.mark.parametrize("tool", [{"sphere": 0.22}, {"box": [0.2, 0.15, 0.25]}])
@pytest.mark.parametrize("conn", CONNECTIVITIES)
def test_fast_edges_equal_segments_free(conn, tool):
    s = _mixed(conn, tool)
    w = World(s)
    g = build_grid(s, world=w)
    p = g.points
    rows, cols = np.nonzero(g.mov > 0)
    keep = cols > 0
    rows, cols = rows[keep], cols[keep]
    dst = g.mov[rows, cols].astype(np.int64) - 1
    lo, hi = np.minimum(rows, dst), np.maximum(rows, dst)
    expect = w.segments_free(p[lo], p[hi]) & g.free[rows] & g.free[dst]
    assert np.array_equal(g.allowed[rows, cols], expect)
    assert not g.allowed[:, 0].any() and not g.allowed[g.mov == 0].any()
    assert expect.any() and g.stats["exact_segments"] > 0
    if conn != "6":   # axis moves between free centres here are all clear
        assert (~expect & g.free[rows] & g.free[dst]).any()
    assert np.array_equal(g.obs, (~w.points_blocked(p)).astype(np.uint8))
    assert g.stats["exact_segments"] <= g.stats["checked_segments"]


def test_blocked_margins_match_separate_queries():
    s = _mixed("26", {"sphere": 0.22})
    w = World(s)
    p = np.random.default_rng(3).uniform([-0.2, -0.2, -0.2], [3.7, 3.2, 2.7], (4000, 3))
    blocked, m, bands = w.blocked_margins(p, band=0.8)
    assert np.array_equal(blocked, w.points_blocked(p))
    assert np.array_equal(m[~blocked], w.margins(p)[~blocked])
    # every banded entry is that part's own margin
    for i in np.flatnonzero(~blocked)[:300]:
        for k in range(bands.ptr[i], bands.ptr[i + 1]):
            part = w.parts[bands.part[k]]
            assert bands.val[k] == part.margin(p[[i]])[0]
            assert bands.val[k] <= 0.8


# ---------------------------------------------------------------- primitives vs numpy


def _nrm(x):
    return np.sqrt(np.einsum("ij,ij->i", x, x))


def _box_sdf(p, lo, hi):
    q = np.abs(p - (lo + hi) / 2) - (hi - lo) / 2
    return _nrm(np.maximum(q, 0.0)) + np.minimum(q.max(axis=1), 0.0)


def _reference_g(ob, tool, size):
    """The former numpy margins of the primitives."""
    from antpath.geometry.scene import BoxObstacle, SphereObstacle
    k = "xyz".index(getattr(ob, "axis", "x"))
    rad = [i for i in range(3) if i != k]
    if tool == "sphere":
        r = size[0]
        if isinstance(ob, BoxObstacle):
            return lambda p: _box_sdf(p, ob.min, ob.max) - r
        if isinstance(ob, SphereObstacle):
            return lambda p: _nrm(p - ob.center) - ob.radius - r

        def cyl(p):
            q = p - ob.center
            d = np.stack([np.hypot(q[:, rad[0]], q[:, rad[1]]) - ob.radius,
                          np.abs(q[:, k]) - ob.height / 2], axis=1)
            return _nrm(np.maximum(d, 0.0)) + np.minimum(d.max(axis=1), 0.0) - r
        return cyl
    h = size
    if isinstance(ob, BoxObstacle):
        return lambda p: _box_sdf(p, ob.min - h, ob.max + h)
    if isinstance(ob, SphereObstacle):
        return lambda p: _nrm(np.maximum(np.abs(p - ob.center) - h, 0.0)) - ob.radius

    def cylb(p):
        q = np.abs(p - ob.center)
        axial = q[:, k] - ob.height / 2 - h[k]
        radial = np.hypot(np.maximum(q[:, rad[0]] - h[rad[0]], 0.0),
                          np.maximum(q[:, rad[1]] - h[rad[1]], 0.0)) - ob.radius
        return np.maximum(axial, radial)
    return cylb


def _reference_hits(g, a, b, tol):
    """The former vectorised golden-section test (64 steps, no early exit)."""
    d = b - a
    length = _nrm(d)
    lo, hi = np.zeros(len(a)), np.ones(len(a))
    phi = (np.sqrt(5.0) - 1) / 2
    x1, x2 = hi - phi * (hi - lo), lo + phi * (hi - lo)
    f1, f2 = g(a + x1[:, None] * d), g(a + x2[:, None] * d)
    best = np.minimum(np.minimum(f1, f2), np.minimum(g(a), g(b)))
    for _ in range(64):
        left = f1 < f2
        hi = np.where(left, x2, hi)
        lo = np.where(left, lo, x1)
        nx1 = np.where(left, hi - phi * (hi - lo), x2)
        nx2 = np.where(left, x1, lo + phi * (hi - lo))
        nf1 = np.where(left, g(a + nx1[:, None] * d), f2)
        nf2 = np.where(left, f1, g(a + nx2[:, None] * d))
        x1, x2, f1, f2 = nx1, nx2, nf1, nf2
        best = np.minimum(best, np.minimum(f1, f2))
    ends = np.minimum(g(a + lo[:, None] * d), g(a + hi[:, None] * d))
    return (best <= tol) | (ends - length * (hi - lo) <= tol)


@pytest.mark.parametrize("tool,size", [("sphere", [0.1]), ("box", [0.1, 0.2, 0.05])])
def test_numba_primitives_match_numpy_reference(tool, size):
    from antpath.geometry.collision.parts import primitive
    from antpath.geometry.scene import BoxObstacle, CylinderObstacle, SphereObstacle
    size = np.asarray(size, np.float64)
    obs = [BoxObstacle(np.array([0.1, 0.2, -0.3]), np.array([0.9, 0.5, 0.4])),
           SphereObstacle(np.array([0.3, -0.2, 0.1]), 0.35)]
    obs += [CylinderObstacle(np.array([0.1, 0.0, 0.2]), 0.3, 0.8, ax) for ax in "xyz"]
    rng = np.random.default_rng(7)
    for ob in obs:
        fast, ref = primitive(ob, tool, size, 1e-9), _reference_g(ob, tool, size)
        p = rng.uniform(-1.5, 1.5, (5000, 3))
        assert np.allclose(fast.margin(p), ref(p), rtol=0, atol=1e-14)
        a = rng.uniform(-1.5, 1.5, (5000, 3))
        b = a + rng.normal(0, 0.3, (5000, 3))
        hit = fast.hits(a, b)
        assert np.array_equal(hit, _reference_hits(ref, a, b, 1e-9))
        assert 0 < hit.sum() < len(hit)
