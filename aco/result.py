"""Results of a plan and the events an observer receives while it runs."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from antpath.aco.params import Params

__all__ = ["ColonyEvent", "LegResult", "Observer", "PlanEvent", "PlanObserver", "PlanResult",
           "StageEvent", "TspEvent"]

#: The stages of an auto plan, in the order they run.
STAGES = ("matrix", "order", "legs")


@dataclass(frozen=True)
class ColonyEvent:
    """One colony of one leg is done (also for the ``Dtsp`` legs of the auto mode).

    Attributes
    ----------
    leg : tuple of int
        ``(from, to)``, 0-based input waypoint indices.
    leg_index : int
        Running number of the leg solved in this plan (0-based).
    colony, colonies : int
        0-based colony number and the number of colonies.
    best_points : (q,) int64 or None
        The colony's best path (0-based points), ``None`` if no ant arrived.
    best_length, mean_length : float
        Its length and the mean over the ants that arrived (``inf`` when none did).
    best_so_far : float
        Best length of this leg so far.
    elapsed : float
        Seconds since the plan started.
    """

    leg: tuple[int, int]
    leg_index: int
    colony: int
    colonies: int
    best_points: NDArray[np.int64] | None
    best_length: float
    mean_length: float
    best_so_far: float
    elapsed: float


@dataclass(frozen=True)
class TspEvent:
    """One colony of the order search (auto mode) is done.

    Attributes
    ----------
    colony, colonies : int
        0-based colony number and the number of colonies.
    order : tuple of int
        The colony's best order (0-based waypoints; closed tours repeat the first).
    length : float
        Its length on ``Dtsp``.
    best_so_far : float
        Best order length so far.
    """

    colony: int
    colonies: int
    order: tuple[int, ...]
    length: float
    best_so_far: float


@dataclass(frozen=True)
class StageEvent:
    """Progress of a stage of an auto plan (``"matrix"``, ``"order"`` or ``"legs"``).

    Attributes
    ----------
    stage : str
        The stage: the leg matrix (rows done), the order (colonies done; ``total`` is the
        colony limit, the stall stop usually ends it earlier) or the legs of the tour.
    done, total : int
        Units done and in all.
    elapsed : float
        Seconds since the plan started.
    """

    stage: str
    done: int
    total: int
    elapsed: float


PlanEvent = ColonyEvent | TspEvent | StageEvent
#: Receives every event; raising :class:`aco.errors.Cancelled` aborts the plan.
PlanObserver = Callable[[PlanEvent], None]


class Observer:
    """The one protocol for a plan's events: a method per kind, dispatched on the event's type.

    An instance is a :data:`PlanObserver` (call it with any event). Subclasses override the
    methods they need; the others ignore their events. Raising
    :class:`aco.errors.Cancelled` from any of them aborts the plan.
    """

    def __call__(self, event: PlanEvent) -> None:
        """Dispatch ``event`` to :meth:`on_colony`, :meth:`on_order` or :meth:`on_stage`."""
        _DISPATCH[type(event)](self, event)

    def on_colony(self, event: ColonyEvent) -> None:
        """One colony of one leg is done."""

    def on_order(self, event: TspEvent) -> None:
        """One colony of the order search is done."""

    def on_stage(self, event: StageEvent) -> None:
        """A stage of an auto plan progressed."""


_DISPATCH: dict[type, Callable[[Observer, Any], None]] = {
    ColonyEvent: lambda o, e: o.on_colony(e), TspEvent: lambda o, e: o.on_order(e),
    StageEvent: lambda o, e: o.on_stage(e)}


@dataclass(frozen=True)
class LegResult:
    """One leg of the final path.

    Attributes
    ----------
    from_index, to_index : int
        0-based input waypoint indices of the leg's ends.
    points : (q,) int64
        The grid path (0-based movement points, start to end; the paper's ``storemat`` row).
    vertices : (v,) int64
        The point of each vertex of the smoothed leg: the grid path's own points after the
        vertex shortcut (all of ``points`` when not smoothed); after the taut stage, whose
        vertices lie off the lattice, the point whose cell holds each vertex.
    waypoints : (v, 3) float64
        The vertices' coordinates (grid points, or the taut vertices).
    length : float
        Length of the (smoothed) leg: the taut length when the taut stage ran.
    grid_length : float
        Length of the grid path, equation (11): the solver's answer.
    optimum : float
        Shortest grid path length on the same move graph (Dijkstra).
    gap : float
        ``grid_length / optimum - 1`` (0 for a leg of length 0).
    history : (colonies,) float64
        Best length per colony (the paper's ``Ddiag``; empty for the exact preset).
    taut_gain : float
        What the taut stage gained over the vertex shortcut: shortcut length minus
        ``length`` (>= 0; 0 without the taut stage).
    """

    from_index: int
    to_index: int
    points: NDArray[np.int64]
    vertices: NDArray[np.int64]
    waypoints: NDArray[np.float64]
    length: float
    grid_length: float
    optimum: float
    gap: float
    history: NDArray[np.float64]
    taut_gain: float = 0.0


@dataclass(frozen=True)
class PlanResult:
    """The planned path.

    Attributes
    ----------
    waypoints : (P, 3) float64
        Vertices of the final path (legs joined, smoothed when smoothing was on).
    points : (P,) int64
        Their 0-based movement points (after the taut stage: the point whose cell holds each
        vertex).
    order : tuple of int
        0-based input waypoints in visiting order (a closed tour repeats the first at the
        end); ``0..K-1`` in manual mode.
    length : float
        Length of the final path.
    grid_length : float
        Sum of the legs' grid path lengths.
    legs : tuple of LegResult
        In visiting order.
    tsp_history : (colonies,) float64
        Best order length per TSP colony (``tspDdiag``); empty in manual mode and for the
        exact preset.
    dtsp : (K, K) float64 or None
        The solver's leg lengths between every pair of waypoints (auto mode).
    optimal_order : tuple of int or None
        The best order on the exact leg lengths (auto mode).
    optimal_order_length : float or None
        Its length: the grid optimum of the whole auto problem when ``optimal_order_exact``.
    optimal_order_exact : bool
        Held-Karp proved ``optimal_order`` (at most ``HELD_KARP_MAX`` waypoints); else the
        ant colony system of :mod:`aco.order` found it.
    mode, end, closed, preset, params
        The request.
    smoothed : bool
        Whether the legs were smoothed.
    ant_steps : int
        Moves made by all ants of the plan.
    seconds : float
        Wall time of the plan.
    notes : tuple of str
        What the planner decided on the way (e.g. ants skipped where they cannot improve).
    stage_seconds : dict of str to float
        Wall time of each stage of an auto plan (``matrix``, ``order``, ``legs``, and
        ``smooth``: joining and smoothing the legs, the taut stage included).
    smoothing : {"none", "shortcut", "taut"}
        The smoothing the legs got: none, the vertex shortcut alone, or the taut stage.
    taut_seconds : float
        Wall time of the taut stage (0 without it).
    taut_length : float or None
        Length of the taut path before the move-reduction stage (``None`` without the
        stage); ``length / taut_length - 1`` is what the fewer moves cost.
    """

    waypoints: NDArray[np.float64]
    points: NDArray[np.int64]
    order: tuple[int, ...]
    length: float
    grid_length: float
    legs: tuple[LegResult, ...]
    tsp_history: NDArray[np.float64]
    dtsp: NDArray[np.float64] | None
    optimal_order: tuple[int, ...] | None
    optimal_order_length: float | None
    optimal_order_exact: bool
    mode: str
    end: str
    closed: bool
    preset: str
    params: Params
    smoothed: bool
    ant_steps: int
    seconds: float
    notes: tuple[str, ...] = ()
    stage_seconds: dict[str, float] = field(default_factory=dict)
    smoothing: str = "none"
    taut_seconds: float = 0.0
    taut_length: float | None = None
