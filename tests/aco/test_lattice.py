"""Searches on the implicit lattice (aco.lattice) against scipy's Dijkstra on the CSR graph."""

import numpy as np
import pytest
from scipy.sparse.csgraph import dijkstra

import antpath.geometry.lattice as lattice_mod
from antpath.aco import scenes
from antpath.aco.exact import CostToGo
from antpath.aco.graph import move_graph, path_length
from antpath.aco.lattice import cost_to_go_field, dijkstra_rows, grid_optimum
from antpath.geometry.grid import grid_from_obs


def _grids():
    yield scenes.walled_cube(14)[0]
    yield scenes.paper_like()[0]
    rng = np.random.default_rng(7)
    cells = (9, 7, 5)
    for conn in ("26", "18", "6"):
        obs = (rng.random(np.prod(cells)) > 0.25).astype(np.uint8)
        yield grid_from_obs(np.zeros(3), np.array([0.9, 1.4, 0.35]), cells, conn, obs)


@pytest.mark.parametrize("grid", list(_grids()), ids=lambda g: f"{g.cells}-{g.connectivity}")
def test_rows_fields_and_optima_equal_scipy(grid):
    g = move_graph(grid)
    free = np.flatnonzero(grid.obs == 1)
    rng = np.random.default_rng(3)
    src = rng.choice(free, 4, replace=False)
    tgt = rng.choice(free, 6, replace=False)
    ref = dijkstra(g.csr, directed=True, indices=src)[:, tgt]
    rows = dijkstra_rows(grid, src, tgt)
    assert rows.shape == (4, 6) and rows.dtype == np.float64
    np.testing.assert_array_equal(rows.view(np.int64), ref.view(np.int64))
    np.testing.assert_array_equal(dijkstra_rows(g, src, tgt), rows)  # a MoveGraph works too
    h, nxt = cost_to_go_field(grid, int(tgt[0]))
    h_ref = dijkstra(g.csr.T.tocsr(), directed=True, indices=int(tgt[0]))
    np.testing.assert_array_equal(h.view(np.int64), h_ref.view(np.int64))
    for s in src:
        length, path = grid_optimum(grid, int(s), int(tgt[0]))
        if not np.isfinite(h_ref[s]):
            assert path is None and length == np.inf
            continue
        assert length == pytest.approx(h_ref[s], rel=1e-12)
        assert path[0] == s and path[-1] == tgt[0]
        for i, j in zip(path[:-1], path[1:], strict=True):
            assert j in g.nbr[i]
        assert path_length(g.points, path) == pytest.approx(h_ref[s], rel=1e-12)
        assert nxt[s] in g.nbr[s] or s == tgt[0]


def test_cost_to_go_past_the_csr_limit_runs_on_the_lattice(monkeypatch):
    grid, wps = scenes.walled_cube(14)
    g = move_graph(grid)
    ref = CostToGo(g, int(wps[1]))
    monkeypatch.setattr(lattice_mod, "DENSE_MAX_CELLS", 10)
    big = CostToGo(move_graph(grid), int(wps[1]))
    np.testing.assert_array_equal(big.h, ref.h)
    path = big.path_from(int(wps[0]))
    assert path is not None and path[-1] == wps[1]
    assert path_length(g.points, path) == pytest.approx(ref.h[wps[0]], rel=1e-12)


def test_unreachable_and_bad_points():
    obs = np.ones(27, np.uint8)
    obs[9:18] = 0  # the middle Y layer blocks everything
    grid = grid_from_obs(np.zeros(3), np.ones(3), (3, 3, 3), "26", obs)
    assert dijkstra_rows(grid, [0], [26, 0]).tolist() == [[np.inf, 0.0]]
    assert grid_optimum(grid, 0, 26) == (np.inf, None)
    with pytest.raises(ValueError, match="point indices"):
        dijkstra_rows(grid, [0], [27])


def test_plan_past_the_csr_limit(monkeypatch):
    """The whole planner on the implicit lattice (as on grids over 8 M points)."""
    import antpath.aco as aco

    grid, wps = scenes.walled_cube(14)
    ref = aco.plan(grid, wps[:3], preset="default", params={"colonies": 3, "ants": 6},
                   rng=np.random.default_rng(1))
    monkeypatch.setattr(lattice_mod, "DENSE_MAX_CELLS", 10)
    got = aco.plan(grid, wps[:3], preset="default", params={"colonies": 3, "ants": 6},
                   rng=np.random.default_rng(1))
    g = move_graph(grid)
    with pytest.raises(ValueError, match="not built past 10"):
        _ = g.nbr
    for a, b in zip(ref.legs, got.legs, strict=True):
        assert b.optimum == pytest.approx(a.optimum, rel=1e-12)
        assert b.grid_length >= b.optimum * (1 - 1e-12)
    ok = move_graph(grid)
    monkeypatch.setattr(lattice_mod, "DENSE_MAX_CELLS", 10**9)
    for i, j in zip(got.points[:-1], got.points[1:], strict=True):
        assert j in ok.nbr[i]


def test_huge_page_work_arrays_give_the_same_answers(monkeypatch):
    import antpath.aco.search as lat_mod

    grid, wps = scenes.walled_cube(14)
    ref = dijkstra_rows(grid, wps[:2], wps)
    monkeypatch.setattr(lat_mod, "_HUGE_BYTES", 0)  # every array through the mmap path
    w = lat_mod._Work(grid.n_points)
    assert not w.dist.flags.owndata and w.dist.flags.writeable and not w.state.any()
    np.testing.assert_array_equal(dijkstra_rows(grid, wps[:2], wps), ref)
    assert grid_optimum(grid, int(wps[0]), int(wps[1]))[0] == pytest.approx(ref[0, 1])
