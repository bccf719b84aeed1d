import numpy as np
import pytest

from antpath import aco
from antpath.aco import scenes
from antpath.aco.errors import (
    AntsFailedError,
    Cancelled,
    NoPathError,
    ParameterError,
    WaypointError,
)
from antpath.aco.exact import held_karp
from antpath.geometry.grid import grid_from_obs
from tests.aco.conftest import rng, small


def check_leg(grid, leg, start, end):
    pts = leg.points
    assert pts[0] == start and pts[-1] == end
    assert np.all(grid.obs[pts] == 1), "a leg enters a blocked point"
    assert np.unique(pts).size == pts.size, "a leg revisits a point"
    for a, b in zip(pts[:-1], pts[1:], strict=True):
        row = grid.mov[a]
        cols = np.flatnonzero(row == b + 1)
        assert cols.size and grid.allowed[a, cols].any(), f"move {a + 1}->{b + 1} not allowed"


@pytest.mark.parametrize("mode", ["manual", "auto"])
def test_paper_legs_are_valid_and_never_beat_the_optimum(like, mode):
    grid, wps = like
    r = aco.plan(grid, wps, mode=mode, preset="paper", params=small(), rng=rng(2))
    assert r.order[0] == 0 and sorted(set(r.order)) == list(range(wps.size))
    for leg in r.legs:
        check_leg(grid, leg, wps[leg.from_index], wps[leg.to_index])
        assert leg.optimum <= leg.grid_length * (1 + 1e-12)
        assert leg.gap >= 0 and leg.gap == pytest.approx(leg.grid_length / leg.optimum - 1)
        assert leg.history.shape == (20,)
        assert leg.grid_length == pytest.approx(np.min(leg.history[np.isfinite(leg.history)]))
    assert r.grid_length == pytest.approx(sum(lg.grid_length for lg in r.legs))
    assert not r.smoothed and r.length == pytest.approx(r.grid_length)
    if mode == "auto":
        assert r.dtsp is not None and np.allclose(r.dtsp, r.dtsp.T)
        assert r.optimal_order_length <= r.grid_length + 1e-9
        assert r.tsp_history.shape == (20,)


def test_determinism(like):
    grid, wps = like
    a = aco.plan(grid, wps, mode="auto", preset="paper", params=small(), rng=rng(11))
    b = aco.plan(grid, wps, mode="auto", preset="paper", params=small(), rng=rng(11))
    c = aco.plan(grid, wps, mode="auto", preset="paper", params=small(), rng=rng(12))
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.tsp_history, b.tsp_history)
    np.testing.assert_array_equal(a.dtsp, b.dtsp)
    for la, lb in zip(a.legs, b.legs, strict=True):
        np.testing.assert_array_equal(la.points, lb.points)
        np.testing.assert_array_equal(la.history, lb.history)
    assert any(not np.array_equal(la.history, lc.history)
               for la, lc in zip(a.legs, c.legs, strict=False))


def test_default_reaches_optimum_on_paper_space(p75):
    grid, wps = p75  # points 1, 50, 5, 25
    assert list(wps + 1) == [1, 50, 5, 25]
    r = aco.plan(grid, wps, preset="default", rng=rng(0))
    assert all(leg.gap == 0 for leg in r.legs)
    r = aco.plan(grid, wps, mode="auto", preset="default", rng=rng(0))
    assert all(leg.gap == 0 for leg in r.legs)
    _, hk = held_karp(r.dtsp)
    assert r.grid_length == pytest.approx(r.optimal_order_length)
    assert r.grid_length == pytest.approx(hk)


def test_default_reaches_optimum_on_walled_detour(walled):
    grid, wps = walled
    r = aco.plan(grid, wps, preset="default", rng=rng(0))
    leg = r.legs[0]
    check_leg(grid, leg, wps[0], wps[1])
    assert leg.gap == 0
    straight = np.linalg.norm(grid.points[wps[0]] - grid.points[wps[1]])
    assert leg.optimum > 1.5 * straight  # it is a real detour


def test_default_unseeded_still_optimal_on_paper_like(like):
    grid, wps = like
    r = aco.plan(grid, wps, preset="default", params={"seed_optimum": False}, rng=rng(4))
    assert np.median([leg.gap for leg in r.legs]) <= 0.005


def test_exact_preset(like):
    grid, wps = like
    r = aco.plan(grid, wps, mode="auto", preset="exact", rng=rng(0))
    assert all(leg.gap == 0 for leg in r.legs) and r.optimal_order_exact
    assert r.order == r.optimal_order and r.tsp_history.size == 0
    assert r.grid_length == pytest.approx(r.optimal_order_length)
    d = aco.plan(grid, wps, mode="auto", preset="default", rng=rng(0))
    assert d.order == r.order


def test_variants(like):
    grid, wps = like
    f = aco.plan(grid, wps, mode="auto", end="fixed", preset="exact", rng=rng(0))
    assert f.order[0] == 0 and f.order[-1] == 3
    c = aco.plan(grid, wps, mode="auto", closed=True, preset="default", rng=rng(0))
    assert c.order[0] == c.order[-1] == 0 and len(c.legs) == 4
    assert c.grid_length == pytest.approx(c.optimal_order_length)
    m = aco.plan(grid, wps, closed=True, preset="exact", rng=rng(0))
    assert m.order == (0, 1, 2, 3, 0)
    with pytest.raises(ParameterError) as e:
        aco.plan(grid, wps, closed=True, end="fixed", rng=rng(0))
    assert e.value.field == "end"


def test_world_waypoints_are_reached_exactly(like):
    grid, wps = like
    xyz = grid.points[wps] + 0.3 * grid.pitch  # inside the same cells, off their centres
    r = aco.plan(grid, xyz, preset="exact", rng=rng(0))
    np.testing.assert_array_equal(r.points[[0, -1]], wps[[0, -1]])
    assert r.waypoints[0].tobytes() == xyz[0].tobytes()
    assert r.waypoints[-1].tobytes() == xyz[-1].tobytes()
    for leg in r.legs:  # every leg starts and ends at its targets, bit for bit
        assert leg.waypoints[0].tobytes() == xyz[leg.from_index].tobytes()
        assert leg.waypoints[-1].tobytes() == xyz[leg.to_index].tobytes()
    centres = aco.plan(grid, wps, preset="exact", rng=rng(0))  # points: the cell centres
    np.testing.assert_array_equal(centres.waypoints[0], grid.points[wps[0]])


def test_waypoint_errors(like):
    grid, wps = like
    blocked = int(np.flatnonzero(grid.obs == 0)[0])
    with pytest.raises(WaypointError) as e:
        aco.plan(grid, np.array([wps[0], blocked]), rng=rng(0))
    assert e.value.index == 1 and grid.obs[e.value.nearest_free - 1] == 1
    assert str(e.value.nearest_free) in str(e.value)
    out = np.array([grid.points[wps[0]], grid.workspace_max + [10.0, 0, 0]])
    with pytest.raises(WaypointError) as e:
        aco.plan(grid, out, rng=rng(0))
    assert e.value.index == 1 and "outside" in str(e.value)
    with pytest.raises(WaypointError):
        aco.plan(grid, np.array([0, grid.n_points]), rng=rng(0))
    with pytest.raises(aco.ACOError):
        aco.plan(grid, np.array([0]), rng=rng(0))


def test_no_path_and_ants_failing():
    cells = (6, 6, 6)
    obs = np.ones(216, np.uint8)
    from antpath.geometry.lattice import cell_indices
    cx, cy, cz = cell_indices(cells)
    shell = (np.maximum(np.maximum(abs(cx - 4), abs(cy - 4)), abs(cz - 4)) == 1)
    obs[shell] = 0  # a closed box around cell (4, 4, 4)
    grid = grid_from_obs(np.zeros(3), np.full(3, 6.0), cells, "26", obs)
    inside = int(np.flatnonzero((cx == 4) & (cy == 4) & (cz == 4))[0])
    with pytest.raises(NoPathError) as e:
        aco.plan(grid, np.array([0, 1, inside]), preset="paper", rng=rng(0))
    assert e.value.leg == (1, 2)
    with pytest.raises(AntsFailedError) as e:
        aco.plan(grid, np.array([0, 100]), preset="paper", params=small(max_steps=1),
                 rng=rng(0))
    assert e.value.leg == (0, 1)


def test_observer_events_and_cancel(like):
    grid, wps = like
    events = []
    r = aco.plan(grid, wps, mode="auto", preset="paper", params=small(colonies=5, ants=5),
                 rng=rng(0), observer=events.append)
    col = [e for e in events if isinstance(e, aco.ColonyEvent)]
    tsp = [e for e in events if isinstance(e, aco.TspEvent)]
    assert len(col) == 6 * 5 and len(tsp) == 5
    assert {e.leg for e in col} == {(a, b) for a in range(4) for b in range(a + 1, 4)}
    assert all(e.best_so_far <= e.best_length for e in col)
    assert tsp[-1].best_so_far == pytest.approx(min(r.tsp_history))

    def stop(ev):
        if isinstance(ev, aco.ColonyEvent) and ev.colony == 2:
            raise Cancelled("stop")

    with pytest.raises(Cancelled):
        aco.plan(grid, wps, preset="paper", params=small(), rng=rng(0), observer=stop)


def test_params_reach_the_solver(like):
    grid, wps = like
    with pytest.raises(ParameterError) as e:
        aco.plan(grid, wps, params={"rho": 1.0}, rng=rng(0))
    assert e.value.field == "rho"
    with pytest.raises(ParameterError) as e:
        aco.plan(grid, wps, mode="sideways", rng=rng(0))
    assert e.value.field == "mode"


def test_scenes_are_sane():
    g, w = scenes.paper75()
    assert g.n_points == 75 and g.mov.shape == (75, 27)


def test_one_observer_protocol_dispatches_every_event_kind() -> None:
    """A subclass of aco.Observer gets each kind of event in its own method, nothing else."""
    from antpath.aco import Observer
    from antpath.aco.result import ColonyEvent, StageEvent, TspEvent

    seen: list[tuple[str, object]] = []

    class Spy(Observer):
        def on_colony(self, event: ColonyEvent) -> None:
            seen.append(("colony", event))

        def on_order(self, event: TspEvent) -> None:
            seen.append(("order", event))

    spy = Spy()
    c = ColonyEvent((0, 1), 0, 0, 1, None, 1.0, 1.0, 1.0, 0.0)
    t = TspEvent(0, 1, (0, 1), 1.0, 1.0)
    spy(c)
    spy(t)
    spy(StageEvent("matrix", 1, 2, 0.0))  # not overridden: ignored
    assert seen == [("colony", c), ("order", t)]


def test_a_target_no_proven_segment_joins_is_refused_naming_it(like):
    grid, wps = like
    xyz = grid.points[wps] + 0.3 * grid.pitch
    bad = xyz[2]

    def segment_free(a, b):  # every segment free except those touching target 3
        return ~(np.all(a == bad, axis=1) | np.all(b == bad, axis=1))

    with pytest.raises(WaypointError) as e:
        aco.plan(grid, xyz, preset="exact", smooth=True, segment_free=segment_free,
                 rng=rng(0))
    assert e.value.index == 2 and e.value.field == "waypoints[2]"
    assert "waypoint 3" in str(e.value) and "cannot be joined" in str(e.value)
