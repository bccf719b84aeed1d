"""Ant Colony Optimisation and exact solvers on a movement-point grid.

The public API: :func:`plan` (= :func:`validate` a :class:`Problem` and its
:class:`Settings` into a :class:`ValidatedPlan`, then :func:`solve` it), :data:`PRESETS`,
:class:`Params`, :class:`PlanResult`, :class:`LegResult`, the observer events
:class:`ColonyEvent` / :class:`TspEvent` / :class:`StageEvent`, and the
roulette wheel :func:`roulette_wheel` of the paper's section 2.2.5.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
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

# Imported on first use: the errors and the parameter table (what the CLI's argument parser
# and its error handling need) come without the numba kernels behind the planner.
_LAZY = {
    **dict.fromkeys(("ACOError", "AntsFailedError", "Cancelled", "NoPathError",
                     "ParameterError", "WaypointError"), "antpath.aco.errors"),
    "PRESETS": "antpath.aco.params", "Params": "antpath.aco.params",
    "plan": "antpath.aco.planner", "solve": "antpath.aco.planner",
    **dict.fromkeys(("ENDS", "MODES", "Problem", "Settings", "ValidatedPlan", "validate"),
                    "antpath.aco.problem"),
    **dict.fromkeys(("ColonyEvent", "LegResult", "Observer", "PlanEvent", "PlanObserver",
                     "PlanResult", "StageEvent", "TspEvent"), "antpath.aco.result"),
    "roulette_wheel": "antpath.aco.roulette",
}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'antpath.aco' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
