import numpy as np
import pytest

from antpath import aco
from antpath.aco.errors import ParameterError
from antpath.aco.graph import move_graph
from antpath.aco.smooth import shortcut
from tests.aco.conftest import CellJudge, rng


class Judge:
    """Rejects segments whose midpoint lies in a slab (and records every question)."""

    def __init__(self, lo, hi):
        self.lo, self.hi, self.asked = lo, hi, []
        self.calls = 0

    def __call__(self, a, b):
        self.calls += 1
        mid = (a + b) / 2
        ok = ~np.all((mid >= self.lo) & (mid <= self.hi), axis=1)
        for x, y, o in zip(a, b, ok, strict=True):
            self.asked.append((tuple(x), tuple(y), bool(o)))
        return ok


def test_waypoints_stay_vertices_and_rejected_segments_never_used(like):
    grid, wps = like
    judge = Judge(np.array([300.0, 300.0, 0.0]), np.array([700.0, 700.0, 500.0]))
    r = aco.plan(grid, wps, preset="default", smoothing="shortcut", segment_free=judge,
                 rng=rng(1))
    assert r.smoothed and r.smoothing == "shortcut"
    assert all(leg.taut_gain == 0.0 for leg in r.legs)
    verdict = {(x, y): o for x, y, o in judge.asked}
    pos = 0
    for leg in r.legs:
        assert leg.vertices[0] == leg.points[0] and leg.vertices[-1] == leg.points[-1]
        where = np.searchsorted(np.arange(leg.points.size), 0)
        assert where == 0
        idx = [int(np.flatnonzero(leg.points == v)[0]) for v in leg.vertices]
        assert idx == sorted(idx)
        for i, j, a, b in zip(idx[:-1], idx[1:], leg.waypoints[:-1], leg.waypoints[1:],
                              strict=True):
            if j > i + 1:
                assert verdict[(tuple(a), tuple(b))], "a rejected segment was used"
        assert leg.length <= leg.grid_length + 1e-9
        pos += 1
    # every input waypoint is a vertex of the final path, in order
    where = [int(np.flatnonzero(r.points == w)[0]) for w in wps]
    assert where == sorted(where)
    assert r.length < r.grid_length
    assert judge.calls <= max(len(leg.vertices) for leg in r.legs)  # batched per round


def test_taut_segments_were_all_judged_free_and_beat_the_shortcut(like):
    grid, wps = like
    judge = CellJudge(grid)
    r = aco.plan(grid, wps, preset="default", segment_free=judge, rng=rng(1))
    sc = aco.plan(grid, wps, preset="default", smoothing="shortcut", segment_free=judge,
                  rng=rng(1))
    assert r.smoothing == "taut" and r.smoothed
    free = {(x, y) for x, y, o in judge.asked if o}
    graph = move_graph(grid)
    for leg, ref in zip(r.legs, sc.legs, strict=True):
        # the ends stay, every segment was proven free, and the gain is reported honestly
        assert np.array_equal(leg.waypoints[0], grid.points[leg.points[0]])
        assert np.array_equal(leg.waypoints[-1], grid.points[leg.points[-1]])
        for a, b in zip(leg.waypoints[:-1], leg.waypoints[1:], strict=True):
            if (tuple(a), tuple(b)) in free:
                continue
            i, j = grid.locate(np.array([a, b]))  # else a move of the grid, proven by it
            assert np.array_equal(grid.points[i], a) and np.array_equal(grid.points[j], b)
            assert j in graph.nbr[i]
        assert leg.length <= ref.length + 1e-9
        # the taut stage's gain; the fewest moves then spend at most their tolerance of it
        taut = ref.length - leg.taut_gain
        assert taut - 1e-9 <= leg.length <= taut * 1.005 + 1e-9
        assert leg.grid_length == ref.grid_length
    assert r.length < sc.length - 1.0  # off the lattice's directions
    assert r.taut_length is not None and r.length <= r.taut_length * 1.005 + 1e-9
    assert np.array_equal(r.waypoints[0], grid.points[wps[0]])
    assert r.length == pytest.approx(float(np.linalg.norm(np.diff(r.waypoints, axis=0),
                                                          axis=1).sum()))


def test_free_space_collapses_to_a_straight_line():
    xyz = np.cumsum(np.ones((10, 3)), axis=0)
    keep = shortcut([xyz, xyz[:1], xyz[:2]], lambda a, b: np.ones(len(a), bool))
    assert [k.tolist() for k in keep] == [[0, 9], [0], [0, 1]]


def test_nothing_accepted_keeps_the_grid_path():
    xyz = np.random.default_rng(0).random((7, 3))
    keep = shortcut([xyz], lambda a, b: np.zeros(len(a), bool))
    assert keep[0].tolist() == list(range(7))


def test_smoothing_options(like):
    grid, wps = like
    with pytest.raises(ParameterError) as e:
        aco.plan(grid, wps, smooth=True, rng=rng(0))
    assert e.value.field == "segment_free"
    r = aco.plan(grid, wps, preset="paper", params={"colonies": 3, "ants": 3},
                 segment_free=lambda a, b: np.ones(len(a), bool), rng=rng(0))
    assert not r.smoothed  # off in the paper preset by default
    r = aco.plan(grid, wps, preset="exact", rng=rng(0))
    assert not r.smoothed and r.smoothing == "none"  # no callable: skipped
    for bad, field in ((dict(smoothing="rubber"), "smoothing"),
                       (dict(taut_budget=-1), "taut_budget"),
                       (dict(taut_budget=1.5), "taut_budget"),
                       (dict(taut_budget=10**9), "taut_budget")):
        with pytest.raises(ParameterError) as e:
            aco.plan(grid, wps, preset="exact", rng=rng(0), **bad)
        assert e.value.field == field
