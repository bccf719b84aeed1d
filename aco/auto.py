"""Auto mode: the order of the targets, and the legs of the tour only.

``default`` / ``exact``: the exact leg matrix (:mod:`aco.legmatrix`), the order by Held-Karp
or the ant colony system (:mod:`aco.order`), then one shortest path per leg of the tour.
``paper``: the paper's ``Dtsp`` of ant legs between every pair and its TSP colonies,
bounded by :data:`PAPER_AUTO_MAX_WALKS`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from antpath.aco.errors import NoPathError, ParameterError
from antpath.aco.graph import MoveGraph
from antpath.aco.legmatrix import LegPaths, leg_matrix
from antpath.aco.order import OrderOptions, OrderResult, find_order
from antpath.aco.params import Params
from antpath.aco.result import PlanObserver, StageEvent, TspEvent
from antpath.aco.tsp import solve_order

if TYPE_CHECKING:
    from antpath.aco.planner import Legs

__all__ = ["PAPER_AUTO_MAX_WALKS", "PLAN_ORDER", "auto_order", "paper_auto_order",
           "paper_auto_walks"]

#: Most ant walks the paper preset may spend on the legs of its ``Dtsp`` in auto mode
#: (every pair of targets by ants): beyond it the plan is refused, never silently slow.
PAPER_AUTO_MAX_WALKS = 1_000_000
#: The order solver's limits in a plan: the stall and colony limits end it on any machine
#: the same way (the wall-clock limit is a safety net).
PLAN_ORDER = OrderOptions(seconds=60.0, stall=200, colonies=5000)
SEEDED_SKIP = ("legs: the ants were skipped, seeded with the exact optimum (seed_optimum) "
               "they cannot improve it")


def paper_auto_walks(k: int, params: Params, *, symmetric: bool = True) -> int:
    """Ant walks of the paper preset's auto mode: colonies x ants x pairs of targets."""
    pairs = k * (k - 1) // 2 if symmetric else k * (k - 1)
    return int(params.colonies) * int(params.ants) * pairs


def _reference(D: NDArray[np.float64], rng: np.random.Generator, end: str, closed: bool,
               options: OrderOptions, observer: PlanObserver | None,
               t0: float) -> OrderResult:
    """The order on the exact matrix (Held-Karp when small, else ant colonies)."""

    def on_colony(c: int, o: list[int], length: float, so_far: float) -> None:
        if observer is not None:
            observer(TspEvent(c, options.colonies, tuple(o), length, so_far))
            observer(StageEvent("order", c + 1, options.colonies, time.perf_counter() - t0))

    return find_order(D, rng=rng, end=end, closed=closed, options=options,
                      on_colony=on_colony)


def _check_reachable(D: NDArray[np.float64], idx: NDArray[np.int64]) -> None:
    bad = np.argwhere(~np.isfinite(D))
    if bad.size:
        a, b = (int(v) for v in bad[0])
        raise NoPathError(f"no collision-free path from waypoint {a + 1} to waypoint {b + 1} "
                          f"(points {idx[a] + 1} -> {idx[b] + 1})", leg=(a, b))


def auto_order(graph: MoveGraph, legs: Legs, idx: NDArray[np.int64], p: Params,
               rng: np.random.Generator, observer: PlanObserver | None, end: str,
               closed: bool, options: OrderOptions, stage_seconds: dict[str, float],
               notes: list[str], cost: Callable[[NDArray[np.float64]], NDArray[np.float64]]
               | None = None) -> tuple[list[int], NDArray[np.float64],
                                       NDArray[np.float64], OrderResult]:
    """Auto mode on the exact leg matrix: matrix, order, then only the tour's legs.

    ``cost`` turns the (K, K) leg lengths into what the order minimises (the service's
    estimated travel times for ``objective="time"``); default: the lengths.
    """
    t0 = legs.t0
    t = time.perf_counter()

    def on_rows(done: int, total: int) -> None:
        if observer is not None:
            observer(StageEvent("matrix", done, total, time.perf_counter() - t0))

    D = leg_matrix(graph, idx, on_rows=on_rows)
    _check_reachable(D, idx)
    stage_seconds["matrix"] = time.perf_counter() - t
    t = time.perf_counter()
    ref = _reference(D if cost is None else np.asarray(cost(D), np.float64), rng, end, closed,
                     options, observer, t0)
    stage_seconds["order"] = time.perf_counter() - t
    notes.append(f"order: {'Held-Karp (exact)' if ref.exact else 'ant colony system'}, "
                 f"{ref.colonies} colonies, stopped by {ref.stop}")
    t = time.perf_counter()
    order = list(ref.order)
    pairs = list(zip(order[:-1], order[1:], strict=True))
    ants = not legs.exact and not p.seed_optimum
    if not legs.exact and p.seed_optimum:
        notes.append(SEEDED_SKIP)
    paths = LegPaths(graph)
    for i, (a, b) in enumerate(pairs):
        if ants:
            legs.solve(a, b)
            legs.fields.clear()  # one field per leg: never K of them at once
        else:
            path = paths.path(int(idx[a]), int(idx[b]))
            if path is None:  # pragma: no cover - the matrix said it exists
                raise NoPathError(f"no path from waypoint {a + 1} to waypoint {b + 1}", leg=(a, b))
            legs.put(a, b, path)
        if observer is not None:
            observer(StageEvent("legs", i + 1, len(pairs), time.perf_counter() - t0))
    stage_seconds["legs"] = time.perf_counter() - t
    return order, ref.history, D, ref


def paper_auto_order(graph: MoveGraph, legs: Legs, idx: NDArray[np.int64], p: Params,
                     rng: np.random.Generator, observer: PlanObserver | None, end: str,
                     closed: bool, options: OrderOptions
                     ) -> tuple[list[int], NDArray[np.float64], NDArray[np.float64],
                                OrderResult]:
    """The paper's auto mode: ``Dtsp`` from ant legs between every pair, ant order on it."""
    k = idx.size
    walks = paper_auto_walks(k, p, symmetric=graph.symmetric)
    if walks > PAPER_AUTO_MAX_WALKS:
        raise ParameterError(
            f"the paper preset solves all {k * (k - 1) // 2:,} pairs of {k} targets by ants "
            f"({walks:,} ant walks, the bound is {PAPER_AUTO_MAX_WALKS:,}); use preset "
            "default (exact leg matrix) or fewer targets, colonies or ants", field="preset")
    pairs = [(a, b) for a in range(k) for b in range(k)
             if a < b or (a > b and not graph.symmetric)]
    D = leg_matrix(graph, idx)
    _check_reachable(D, idx)
    ref = find_order(D, rng=rng.spawn(1)[0], end=end, closed=closed,
                     options=options)
    for a, b in pairs:
        legs.solve(a, b)
    dtsp = np.zeros((k, k))
    for a in range(k):
        for b in range(k):
            if a != b:
                dtsp[a, b] = legs.get(a, b)[1]

    def on_tsp(c: int, o: list[int], length: float, so_far: float) -> None:
        if observer is not None:
            observer(TspEvent(c, p.colonies, tuple(o), length, so_far))

    order, _, tsp_history = solve_order(dtsp, p, rng, end=end, closed=closed,
                                        on_colony=on_tsp)
    return order, tsp_history, dtsp, ref
