"""Ant Colony Optimisation and exact solvers on a movement-point grid.

The public API: :func:`plan` (= :func:`validate` a :class:`Problem` and its
:class:`Settings` into a :class:`ValidatedPlan`, then :func:`solve` it), :data:`PRESETS`,
:class:`Params`, :class:`PlanResult`, :class:`LegResult`, the observer events
:class:`ColonyEvent` / :class:`TspEvent` / :class:`StageEvent`, and the
roulette wheel :func:`roulette_wheel` of the paper's section 2.2.5.
"""

from antpath.aco.errors import (
    ACOError,
    AntsFailedError,
    Cancelled,
    NoPathError,
    ParameterError,
    WaypointError,
)
from antpath.aco.params import PRESETS, Params
from antpath.aco.planner import plan, solve
from antpath.aco.problem import ENDS, MODES, Problem, Settings, ValidatedPlan, validate
from antpath.aco.result import (
    ColonyEvent,
    LegResult,
    Observer,
    PlanEvent,
    PlanObserver,
    PlanResult,
    StageEvent,
    TspEvent,
)
from antpath.aco.roulette import roulette_wheel

__all__ = [
    "ENDS",
    "MODES",
    "PRESETS",
    "ACOError",
    "AntsFailedError",
    "Cancelled",
    "ColonyEvent",
    "LegResult",
    "NoPathError",
    "Observer",
    "ParameterError",
    "Params",
    "PlanEvent",
    "PlanObserver",
    "PlanResult",
    "Problem",
    "Settings",
    "StageEvent",
    "TspEvent",
    "ValidatedPlan",
    "WaypointError",
    "plan",
    "roulette_wheel",
    "solve",
    "validate",
]
