"""The taut stage's parts: continuous tautening and the any-angle search."""

import math

import numpy as np
import pytest

from antpath import aco
from antpath.aco import scenes
from antpath.aco.anyangle import any_angle
from antpath.aco.exact import CostToGo
from antpath.aco.graph import move_graph
from antpath.aco.taut import polyline_length, tauten
from tests.aco.conftest import CellJudge, rng


def always(a, b):
    return np.ones(len(a), bool)


class Disk:
    """Segments in the plane z = 0 that keep a distance > r from the origin (counts tests)."""

    def __init__(self, r):
        self.r, self.tests = r, 0

    def __call__(self, a, b):
        self.tests += len(a)
        d = b - a
        t = np.clip(-np.einsum("ij,ij->i", a, d) / np.maximum(np.einsum("ij,ij->i", d, d),
                                                               1e-300), 0.0, 1.0)
        return np.linalg.norm(a + t[:, None] * d, axis=1) > self.r


def around_disk(a, b, r):
    """Shortest planar path from a to b around the disk of radius r at the origin."""
    da, db = np.linalg.norm(a), np.linalg.norm(b)
    ta, tb = math.sqrt(da**2 - r**2), math.sqrt(db**2 - r**2)
    angle = math.acos(np.dot(a, b) / (da * db)) - math.acos(r / da) - math.acos(r / db)
    return ta + tb + r * max(angle, 0.0)


def test_free_space_pulls_straight_and_keeps_the_ends():
    path = np.array([[0, 0, 0], [1, 2, 0], [2, -1, 1], [3, 3, 2], [4, 0, 0.0]])
    out = tauten([path], always, budget=500)[0]
    assert np.array_equal(out.xyz[[0, -1]], path[[0, -1]])
    assert polyline_length(out.xyz) == pytest.approx(4.0, rel=1e-9)
    assert out.verified and out.tests <= 500


def test_wraps_a_disk_within_a_thousandth_never_crossing_it():
    r = 1.0
    a, b = np.array([-3.0, -0.2, 0.0]), np.array([3.0, 0.4, 0.0])
    path = np.array([a, [-1.5, 1.5, 0.0], [1.5, 1.5, 0.0], b])  # a free detour above it
    disk = Disk(r)
    assert disk(path[:-1], path[1:]).all()
    disk.tests = 0
    out = tauten([path], disk, budget=4000)[0]
    assert out.tests <= 4000 and disk.tests == out.tests  # every test counted
    best = around_disk(a[:2], b[:2], r)
    length = polyline_length(out.xyz)
    assert best <= length <= best * 1.001
    assert disk(out.xyz[:-1], out.xyz[1:]).all()


def test_deterministic_monotone_and_budget_bounded():
    r = 1.0
    path = np.array([[-3.0, -0.2, 0.0], [-1.5, 1.5, 0.0], [1.5, 1.5, 0.0], [3.0, 0.4, 0.0]])
    runs = [tauten([path, path[::-1]], Disk(r), budget=b) for b in (0, 50, 300, 300)]
    assert np.array_equal(runs[0][0].xyz, path)  # no budget, no change
    lengths = [polyline_length(rs[0].xyz) for rs in runs]
    assert lengths[0] >= lengths[1] >= lengths[2]
    assert np.array_equal(runs[2][0].xyz, runs[3][0].xyz)  # bit for bit
    assert all(rs[0].tests <= b and rs[1].tests <= b for rs, b in zip(runs, (0, 50, 300, 300),
                                                                       strict=True))


def test_nothing_accepted_returns_the_input():
    path = np.random.default_rng(0).random((6, 3))
    out = tauten([path], lambda a, b: np.zeros(len(a), bool), budget=1000)[0]
    assert np.array_equal(out.xyz, path)


def test_any_angle_in_an_open_cube_is_one_straight_link():
    grid, wps = scenes.open_cube(12)
    graph = move_graph(grid)
    s, t = int(wps[0]), int(wps[1])
    asked = []

    def judge(a, b):
        asked.append(len(a))
        return np.ones(len(a), bool)

    r = any_angle(graph, s, t, CostToGo(graph, t).h, judge, lattice=grid.spec, budget=100)
    assert r.path is not None and r.path.tolist() == [s, t]
    assert r.length == pytest.approx(float(np.linalg.norm(grid.points[t] - grid.points[s])))
    assert r.tests == 1 and asked == [1]  # the one link, proven by the exact test


@pytest.mark.parametrize("half", [0.3, 0.6])
def test_any_angle_links_are_moves_or_proven(like, half):
    grid, wps = like
    graph = move_graph(grid)
    judge = CellJudge(grid, half)  # 0.6: stricter than the search's own line of sight
    for s, t in zip(wps[:-1], wps[1:], strict=True):
        h = CostToGo(graph, int(t)).h
        r = any_angle(graph, int(s), int(t), h, judge, lattice=grid.spec, budget=10_000,
                      rounds=6)
        if r.path is None:
            assert half > 0.3  # only a judge stricter than the grid may defeat it
            continue
        assert r.path[0] == s and r.path[-1] == t
        ok = {(x, y) for x, y, o in judge.asked if o}
        for i, j in zip(r.path[:-1], r.path[1:], strict=True):
            assert j in graph.nbr[i] or (tuple(grid.points[i]), tuple(grid.points[j])) in ok
        assert r.length <= h[s] + 1e-9  # never longer than the grid optimum


def test_plan_taut_budget_zero_is_the_shortcut(like):
    grid, wps = like
    free = np.asarray(grid.obs) == 1
    pts = np.asarray(grid.points)

    def sf(a, b):  # sampled test on the lattice's blocked cells (consistent with the grid)
        t = np.linspace(0, 1, 64)[None, :, None]
        q = a[:, None, :] + t * (b - a)[:, None, :]
        idx = grid.locate(q.reshape(-1, 3)).reshape(len(a), -1)
        return np.all(free[idx], axis=1)

    zero = aco.plan(grid, wps, preset="exact", taut_budget=0, segment_free=sf, rng=rng(0))
    sc = aco.plan(grid, wps, preset="exact", smoothing="shortcut", segment_free=sf, rng=rng(0))
    taut = aco.plan(grid, wps, preset="exact", segment_free=sf, rng=rng(0))
    assert zero.length == sc.length and all(leg.taut_gain == 0.0 for leg in zero.legs)
    assert taut.length < sc.length
    assert taut.taut_seconds > 0 and sc.taut_seconds == 0
    assert np.array_equal(taut.waypoints[0], pts[wps[0]])
    assert np.array_equal(taut.waypoints[-1], pts[wps[-1]])
