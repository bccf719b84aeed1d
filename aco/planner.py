"""``aco.plan``: waypoints on a grid -> legs (ants or Dijkstra) -> order (auto) -> path."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from antpath.aco.auto import PAPER_AUTO_MAX_WALKS, PLAN_ORDER, auto_order, paper_auto_order
from antpath.aco.auto import paper_auto_walks as paper_auto_walks
from antpath.aco.colony import solve_leg
from antpath.aco.corridors import attach_ends, taut_legs
from antpath.aco.errors import ACOError, AntsFailedError, NoPathError, ParameterError, WaypointError
from antpath.aco.exact import CostToGo
from antpath.aco.graph import MoveGraph, move_graph, path_length
from antpath.aco.moves import MOVE_OFFSETS, fewest_moves
from antpath.aco.order import OrderOptions
from antpath.aco.params import Params
from antpath.aco.problem import Problem, Settings, ValidatedPlan, validate
from antpath.aco.result import (
    ColonyEvent,
    LegResult,
    PlanObserver,
    PlanResult,
)
from antpath.aco.smooth import SegmentFree, shortcut
from antpath.aco.taut import polyline_length

if TYPE_CHECKING:
    from antpath.geometry.grid import Grid

__all__ = ["PAPER_AUTO_MAX_WALKS", "PLAN_ORDER", "paper_auto_walks", "plan",
           "resolve_waypoints", "solve"]  # the auto-mode names re-exported from aco.auto

#: Most legs whose cost-to-go field the taut stage computes for its any-angle search.
FIELD_LEGS = 4


def resolve_waypoints(grid: Grid, waypoints: NDArray[Any]) -> NDArray[np.int64]:
    """Movement points of the waypoints, checked.

    Parameters
    ----------
    grid : Grid
        Uses ``points``, ``obs`` and ``locate``.
    waypoints : (K, 3) float64 or (K,) int
        World coordinates (a waypoint belongs to the point whose cell contains it) or
        0-based point indices.

    Returns
    -------
    (K,) int64
        0-based point indices.

    Raises
    ------
    WaypointError
        A waypoint outside the workspace or on an obstacle point; ``nearest_free`` is the
        1-based number of the free point closest to it.
    ACOError
        Fewer than two waypoints or a malformed array (``field="waypoints"``).
    """
    w = np.asarray(waypoints)
    points = np.asarray(grid.points, np.float64)
    n = points.shape[0]
    if w.ndim == 1 and w.dtype.kind in "iu":
        idx = w.astype(np.int64)
        bad = (idx < 0) | (idx >= n)
        xyz = points[np.clip(idx, 0, max(n - 1, 0))]
    elif w.ndim == 2 and w.shape[1] == 3 and w.dtype.kind in "iuf":
        xyz = w.astype(np.float64)
        idx = np.asarray(grid.locate(xyz), np.int64)
        bad = idx < 0
        xyz = np.where(np.isfinite(xyz), xyz, 0.0)
    else:
        raise ACOError(f"expected (K, 3) coordinates or (K,) point indices, got shape "
                       f"{w.shape} of {w.dtype}", field="waypoints")
    if idx.size < 2:
        raise ACOError(f"need at least 2 waypoints, got {idx.size}", field="waypoints")
    free = np.asarray(grid.obs) == 1
    free_idx = np.flatnonzero(free)

    def nearest(i: int) -> int | None:
        if free_idx.size == 0:
            return None
        d = np.linalg.norm(points[free_idx] - xyz[i], axis=1)
        return int(free_idx[np.argmin(d)]) + 1

    def at(k: int) -> str:  # a point for people: its number and where it is
        return f"{k} at ({', '.join(f'{float(c):.6g}' for c in points[k - 1])})"

    def hint(nf: int | None) -> str:
        if nf is None:
            return ("no point of the grid is free (every cell is blocked): check the "
                    "meshes' scale and units (a mesh in millimetres read as metres fills "
                    "the workspace)")
        return f"the nearest free point is {at(nf)}"

    for i in range(idx.size):
        if bad[i]:
            nf = nearest(i)
            raise WaypointError(f"waypoint {i + 1} is outside the workspace; {hint(nf)}",
                                index=i, nearest_free=nf)
        if not free[idx[i]]:
            nf = nearest(i)
            raise WaypointError(f"waypoint {i + 1} lies in an obstacle (point "
                                f"{at(int(idx[i]) + 1)}); {hint(nf)}", index=i,
                                nearest_free=nf)
    return idx


class Legs:
    """Per-plan state: cost-to-go fields by target point and the solved legs."""

    def __init__(self, graph: MoveGraph, idx: NDArray[np.int64], p: Params, exact: bool,
                 rng: np.random.Generator, observer: PlanObserver | None, t0: float) -> None:
        self.graph, self.idx, self.p, self.exact = graph, idx, p, exact
        self.rng, self.observer, self.t0 = rng, observer, t0
        self.fields: dict[int, CostToGo] = {}
        self.optima: dict[tuple[int, int], float] = {}
        self.solved: dict[tuple[int, int], tuple[NDArray[np.int64], float,
                                                 NDArray[np.float64]]] = {}
        self.count = 0
        self.steps = 0

    def field(self, point: int) -> CostToGo:
        if point not in self.fields:
            self.fields[point] = CostToGo(self.graph, point)
        return self.fields[point]

    def optimum(self, a: int, b: int) -> float:
        """Grid optimum of leg ``a -> b``, summed like every other path length."""
        s, t = int(self.idx[a]), int(self.idx[b])
        if (s, t) not in self.optima:
            path = self.field(t).path_from(s)
            if path is None:
                raise NoPathError(f"no collision-free path from waypoint {a + 1} to waypoint "
                                  f"{b + 1} (points {s + 1} -> {t + 1})", leg=(a, b))
            self.optima[(s, t)] = path_length(self.graph.points, path)
        return self.optima[(s, t)]

    def solve(self, a: int, b: int) -> None:
        s, t = int(self.idx[a]), int(self.idx[b])
        self.optimum(a, b)
        empty = np.zeros(0 if self.exact else self.p.colonies)
        if s == t:
            self.solved[(a, b)] = (np.array([s], np.int64), 0.0, empty)
            return
        f = self.field(t)
        if self.exact:
            path = f.path_from(s)
            assert path is not None
            self.solved[(a, b)] = (path, path_length(self.graph.points, path), empty)
            return
        leg_index, colonies = self.count, self.p.colonies
        self.count += 1
        obs = self.observer

        def on_colony(c: int, pts: NDArray[np.int64] | None, best: float, mean: float,
                      so_far: float) -> None:
            if obs is not None:
                obs(ColonyEvent((a, b), leg_index, c, colonies, pts, best, mean, so_far,
                                time.perf_counter() - self.t0))

        run = solve_leg(self.graph, s, t, self.p, self.rng, field=f, on_colony=on_colony)
        self.steps += run.steps
        if run.points is None:
            raise AntsFailedError(
                f"no ant reached waypoint {b + 1} from waypoint {a + 1} in {colonies} "
                f"colonies (a path of length {f.h[s]:.6g} exists)", leg=(a, b))
        self.solved[(a, b)] = (run.points, path_length(self.graph.points, run.points),
                               run.history)

    def put(self, a: int, b: int, path: NDArray[np.int64]) -> None:
        """Record an exact leg (its path is a shortest one)."""
        s, t = int(self.idx[a]), int(self.idx[b])
        length = path_length(self.graph.points, path)
        self.optima[(s, t)] = length
        self.solved[(a, b)] = (path, length, np.zeros(0))

    def get(self, a: int, b: int) -> tuple[NDArray[np.int64], float, NDArray[np.float64]]:
        if (a, b) in self.solved:
            return self.solved[(a, b)]
        path, length, hist = self.solved[(b, a)]
        return path[::-1].copy(), length, hist


def plan(grid: Grid, waypoints: NDArray[Any], *, mode: str = "manual", end: str = "free",
         closed: bool = False, preset: str = "default",
         params: Params | dict[str, Any] | None = None, smooth: bool | None = None,
         smoothing: str = "taut", taut_budget: int | None = None,
         segment_free: SegmentFree | None = None, rng: np.random.Generator,
         observer: PlanObserver | None = None,
         order_options: OrderOptions | None = None) -> PlanResult:
    """Plan a collision-free path through waypoints on a movement-point grid.

    Parameters
    ----------
    grid : Grid
        The grid (only ``points``, ``obs``, ``mov``, ``allowed``, ``S`` and ``locate`` are
        used).
    waypoints : (K, 3) float64 or (K,) int
        World coordinates or 0-based point indices, ``K >= 2``. The path starts and ends at
        the waypoints' points (cell centres).
    mode : {"manual", "auto"}
        ``"manual"``: legs in input order. ``"auto"``: the order is chosen over the legs
        between every pair of waypoints, starting at waypoint 0: for ``"default"`` and
        ``"exact"`` on the exact K x K leg matrix (one early-stopped Dijkstra per target),
        by Held-Karp up to :data:`aco.exact.HELD_KARP_MAX` targets and by the ant colony
        system of :mod:`aco.order` beyond, and then only the legs of the tour are solved;
        for ``"paper"`` on the paper's ``Dtsp`` of ant legs (bounded by
        :data:`PAPER_AUTO_MAX_WALKS`).
    end : {"free", "fixed"}
        Auto mode: the order ends anywhere (the paper) or at the last waypoint.
    closed : bool
        Return to waypoint 0 at the end (both modes).
    preset : {"paper", "default", "exact"}
        See :data:`aco.PRESETS`.
    params : Params or dict, optional
        Replaces (a ``Params``) or overrides (a ``dict``) the preset's parameters.
    smooth : bool, optional
        Shortcut the legs with ``segment_free``; ``None`` = the preset's default (on, off
        for ``"paper"``; skipped without a ``segment_free``).
    smoothing : {"taut", "shortcut"}
        How legs are smoothed (see :data:`aco.params.SMOOTHINGS`): ``"taut"`` tautens the
        vertex shortcut and an any-angle corridor continuously (:mod:`aco.corridors`),
        ``"shortcut"`` keeps the vertex shortcut alone.
    taut_budget : int, optional
        Segment tests per leg for the taut stage (``None``: the default,
        :data:`aco.params.TAUT_BUDGET_DEFAULT`).
    segment_free : callable, optional
        ``(a (M, 3), b (M, 3)) -> (M,) bool``, True where a straight move is collision-free.
    rng : numpy.random.Generator
        The only source of randomness (same seed, same inputs: the same result).
    observer : callable, optional
        Receives a :class:`ColonyEvent` per colony per leg, a :class:`TspEvent` per TSP
        colony and (auto mode) :class:`StageEvent` progress of the leg matrix, the order and
        the legs; raising :class:`aco.errors.Cancelled` aborts the plan.
    order_options : OrderOptions, optional
        Limits of the order solver in auto mode (default :data:`PLAN_ORDER`).

    Returns
    -------
    PlanResult

    Raises
    ------
    ParameterError
        Bad parameters or options (``.field`` names it); the paper preset in auto mode past
        :data:`PAPER_AUTO_MAX_WALKS` (``field="preset"``).
    WaypointError
        A waypoint outside the workspace or in an obstacle.
    NoPathError
        No collision-free path for a leg (``AntsFailedError``: one exists, the ants found
        none).
    """
    if smooth is True and segment_free is None:
        raise ParameterError("smoothing needs a segment_free callable", field="segment_free")
    checked = validate(grid, Problem(waypoints, mode=mode, end=end, closed=closed),
                       Settings(preset=preset, params=params, smooth=smooth,
                                smoothing=smoothing, taut_budget=taut_budget))
    return solve(grid, checked, segment_free=segment_free, rng=rng, observer=observer,
                 order_options=order_options)


def solve(grid: Grid, plan: ValidatedPlan, *, segment_free: SegmentFree | None = None,
          rng: np.random.Generator, observer: PlanObserver | None = None,
          order_options: OrderOptions | None = None,
          order_cost: Callable[[NDArray[np.float64]], NDArray[np.float64]] | None = None,
          ) -> PlanResult:
    """Solve a plan checked by :func:`aco.problem.validate` (nothing is checked again).

    Parameters
    ----------
    grid : Grid
        The grid the plan was validated on.
    plan : ValidatedPlan
    segment_free : callable, optional
        ``(a (M, 3), b (M, 3)) -> (M,) bool``; without it the legs are not smoothed.
    rng : numpy.random.Generator
        The only source of randomness.
    observer : callable, optional
        Receives the plan's events (see :func:`plan`).
    order_options : OrderOptions, optional
        Limits of the order solver in auto mode (default :data:`PLAN_ORDER`).
    order_cost : callable, optional
        Auto mode (not the paper preset): ``(K, K)`` leg lengths -> what the order
        minimises (estimated travel times); default: the lengths.

    Returns
    -------
    PlanResult
    """
    t0 = time.perf_counter()
    if not isinstance(rng, np.random.Generator):
        raise ParameterError("must be a numpy.random.Generator", field="rng")
    order_options = PLAN_ORDER if order_options is None else order_options
    if not isinstance(order_options, OrderOptions):
        raise ParameterError("must be an OrderOptions", field="order_options")
    p, mode, end, closed, preset = plan.params, plan.mode, plan.end, plan.closed, plan.preset
    do_smooth = plan.smooth and segment_free is not None
    method, budget = plan.smoothing, plan.taut_budget
    exact = p.exact
    idx = plan.targets
    k = idx.size
    graph = move_graph(grid)
    legs = Legs(graph, idx, p, exact, rng, observer, t0)
    tsp_history: NDArray[np.float64] = np.zeros(0)
    stage_seconds: dict[str, float] = {}
    notes: list[str] = []
    dtsp: NDArray[np.float64] | None = None
    opt_order: tuple[int, ...] | None = None
    opt_len: float | None = None
    opt_exact = False

    if mode == "manual":
        order = list(range(k)) + ([0] if closed else [])
        pairs = list(zip(order[:-1], order[1:], strict=True))
        for a, b in pairs:
            legs.optimum(a, b)
        for a, b in pairs:
            legs.solve(a, b)
    elif preset == "paper":
        order, tsp_history, dtsp, ref = paper_auto_order(graph, legs, idx, p, rng, observer,
                                                    end, closed, order_options)
        opt_order, opt_len, opt_exact = ref.order, ref.length, ref.exact
    else:
        order, tsp_history, dtsp, ref = auto_order(graph, legs, idx, p, rng, observer, end,
                                              closed, order_options, stage_seconds, notes,
                                              cost=order_cost)
        opt_order, opt_len, opt_exact = ref.order, ref.length, ref.exact

    smoothing_used = method if do_smooth else "none"
    t_legs = time.perf_counter()
    result = _assemble(graph, legs, order, smoothing_used, budget, segment_free, grid,
                       tsp_history, dtsp, opt_order, opt_len, opt_exact, mode, end, closed,
                       preset, p, t0, exact=plan.exact, plan=plan)
    if stage_seconds:
        stage_seconds["smooth"] = time.perf_counter() - t_legs
    return replace(result, notes=tuple(notes), stage_seconds=stage_seconds,
                   seconds=time.perf_counter() - t0)


def _assemble(graph: MoveGraph, legs: Legs, order: list[int], smoothing: str, budget: int,
              segment_free: SegmentFree | None, grid: Grid, tsp_history: NDArray[np.float64],
              dtsp: NDArray[np.float64] | None, opt_order: tuple[int, ...] | None,
              opt_len: float | None, opt_exact: bool, mode: str, end: str, closed: bool,
              preset: str, p: Params, t0: float,
              exact: NDArray[np.float64] | None = None,
              plan: ValidatedPlan | None = None) -> PlanResult:
    """Join the legs of ``order`` (smoothed when asked) into the :class:`PlanResult`.

    With ``exact`` ((K, 3) float64, the targets as given), every leg starts and ends at its
    targets' exact coordinates, joined to its grid path by proven segments (:func:`_join`).
    """
    pts = graph.points
    pairs = list(zip(order[:-1], order[1:], strict=True))
    paths = [legs.get(a, b) for a, b in pairs]
    vertices = [path for path, _, _ in paths]
    if smoothing != "none" and segment_free is not None:
        keep = shortcut([pts[path] for path, _, _ in paths], segment_free)
        vertices = [path[kk] for (path, _, _), kk in zip(paths, keep, strict=True)]
    coords = [pts[v].copy() for v in vertices]
    if exact is not None:  # the exact targets, joined to each leg's grid path in its cells
        coords = [_join(c, exact, a, b, segment_free) for c, (a, b) in zip(coords, pairs,
                                                                            strict=True)]
    gains = [0.0] * len(pairs)
    taut_length: float | None = None
    t_taut = time.perf_counter()
    if smoothing == "taut" and segment_free is not None:
        ends = [(int(path[0]), int(path[-1])) for path, _, _ in paths]
        # the any-angle search steers by the leg's cost-to-go field: free where the plan
        # already has it (manual mode), else paid for on at most FIELD_LEGS legs (a
        # Dijkstra each; the many-target auto mode finds its legs without fields)
        fresh = {t for _, t in ends if t not in legs.fields}

        def h_to(t: int) -> NDArray[np.float64] | None:
            return legs.field(t).h if t in legs.fields or len(fresh) <= FIELD_LEGS else None

        before = [polyline_length(c) for c in coords]
        taut = taut_legs(graph, ends, h_to, coords, segment_free, budget=budget,
                         lattice=grid.spec)
        coords = [r.xyz for r in taut]
        gains = [r.gain for r in taut]
        if plan is not None:  # the fewest moves within the tolerance (aco.moves)
            taut_length = float(sum(polyline_length(c) for c in coords))
            pitch = float(np.min(np.asarray(grid.pitch, np.float64)))
            fewer = fewest_moves(coords, segment_free, tolerance=plan.move_tolerance,
                                 offsets=[f * pitch for f in MOVE_OFFSETS],
                                 min_move=plan.min_move, quantum=plan.quantum, caps=before)
            coords = [r.xyz for r in fewer]
    if exact is not None or smoothing == "taut" and segment_free is not None:
        # a taut vertex (or exact target) lies off the lattice: its point is the one whose
        # cell holds it
        vertices = [_cells(grid, graph, c, v) for c, v in zip(coords, vertices, strict=True)]
    t_taut = time.perf_counter() - t_taut
    out: list[LegResult] = []
    for (a, b), (path, glen, hist), vert, xyz, gain in zip(pairs, paths, vertices, coords,
                                                            gains, strict=True):
        opt = legs.optimum(a, b)
        gap = glen / opt - 1.0 if opt > 0 else 0.0
        gap = 0.0 if abs(gap) < 1e-12 else gap  # equal lengths summed along other paths
        length = float(np.linalg.norm(np.diff(xyz, axis=0), axis=1).sum())
        out.append(LegResult(a, b, path, vert, xyz, length, glen, opt, gap, hist,
                             taut_gain=gain))
    joined = np.concatenate([vertices[0]] + [v[1:] for v in vertices[1:]]).astype(np.int64)
    joined_xyz = np.concatenate([coords[0]] + [c[1:] for c in coords[1:]])
    return PlanResult(
        waypoints=joined_xyz, points=joined, order=tuple(order),
        length=float(sum(lg.length for lg in out)),
        grid_length=float(sum(lg.grid_length for lg in out)), legs=tuple(out),
        tsp_history=tsp_history, dtsp=dtsp, optimal_order=opt_order,
        optimal_order_length=opt_len, optimal_order_exact=opt_exact, mode=mode, end=end,
        closed=closed, preset=preset, params=p, smoothed=smoothing != "none",
        ant_steps=legs.steps, seconds=time.perf_counter() - t0, smoothing=smoothing,
        taut_seconds=t_taut if smoothing == "taut" else 0.0, taut_length=taut_length)


def _join(xyz: NDArray[np.float64], exact: NDArray[np.float64], a: int, b: int,
          segment_free: SegmentFree | None) -> NDArray[np.float64]:
    """A leg's polyline from target ``a``'s exact coordinates to target ``b``'s.

    Raises
    ------
    WaypointError
        A target that no proven segment joins to its cell's grid path.
    """
    poly, failed = attach_ends(xyz, exact[a], exact[b], segment_free)
    if poly is None:
        i = a if failed == 0 else b
        at = ", ".join(f"{v:g}" for v in exact[i])
        raise WaypointError(f"waypoint {i + 1} at ({at}) cannot be joined to the grid path: "
                            "no straight move from it to its cell's centre or the next vertex "
                            "is clear of the obstacles (safety margin included); move it or "
                            "give a finer pitch", index=i)
    return poly


def _cells(grid: Grid, graph: MoveGraph, xyz: NDArray[np.float64],
           grid_vertices: NDArray[np.int64]) -> NDArray[np.int64]:
    """0-based point of the cell holding each vertex (the ends keep their own points)."""
    idx = np.asarray(grid.locate(xyz), np.int64).copy()
    out = idx < 0
    if out.any():  # on the workspace's boundary by rounding: the nearest point
        d = np.linalg.norm(graph.points[None, :, :] - xyz[out][:, None, :], axis=2)
        idx[out] = np.argmin(d, axis=1)
    idx[0], idx[-1] = grid_vertices[0], grid_vertices[-1]
    return idx
