"""What a plan asks for, checked once: :class:`Problem`, :class:`Settings`, :class:`ValidatedPlan`.

OMPL's split: the *problem* (the targets and how they are visited), the *solver settings*
(preset, parameters, smoothing) and the *run* (the random generator, the observer, the
segment test), which :func:`aco.planner.solve` takes as arguments. :func:`validate` checks
a problem and its settings against a grid once and returns a :class:`ValidatedPlan`, which
:func:`aco.planner.solve` trusts (it re-checks nothing).

The choices are spelled here once: :data:`MODES`, :data:`ENDS` (and in :mod:`aco.params`
the presets and smoothings); the request of :mod:`antpath.request`, the API model and the
CLI read their Literals from these.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal, get_args

import numpy as np
from numpy.typing import NDArray

from antpath.aco.errors import ParameterError
from antpath.aco.moves import MOVE_TOLERANCE_DEFAULT
from antpath.aco.params import SMOOTH_DEFAULT, Params, check_smoothing, preset_params

if TYPE_CHECKING:
    from antpath.geometry.grid import Grid

__all__ = ["ENDS", "MODES", "PRESET_NAMES", "SMOOTHING_NAMES", "End", "Mode", "Objective", "Preset",
           "Problem", "Settings", "Smoothing", "ValidatedPlan", "validate"]

Mode = Literal["manual", "auto"]
End = Literal["free", "fixed"]
Preset = Literal["paper", "default", "exact"]
Smoothing = Literal["taut", "shortcut"]
#: What auto mode's order minimises: the path length, or (with a robot) the travel time.
Objective = Literal["length", "time"]
#: ``"manual"``: the legs in the order given; ``"auto"``: the shortest order too.
MODES: tuple[str, ...] = get_args(Mode)
#: Auto mode: the order ends anywhere (``"free"``, the paper) or at the last target.
ENDS: tuple[str, ...] = get_args(End)
PRESET_NAMES: tuple[str, ...] = get_args(Preset)
SMOOTHING_NAMES: tuple[str, ...] = get_args(Smoothing)


@dataclass(frozen=True)
class Problem:
    """The targets and how to visit them.

    Attributes
    ----------
    targets : (K, 3) float64 or (K,) int64
        World coordinates, or 0-based movement point indices.
    mode : {"manual", "auto"}
    end : {"free", "fixed"}
    closed : bool
        Return to the first target at the end.
    """

    targets: NDArray[Any]
    mode: str = "manual"
    end: str = "free"
    closed: bool = False


@dataclass(frozen=True)
class Settings:
    """How to solve: the preset, its parameters and the smoothing.

    Attributes
    ----------
    preset : {"default", "paper", "exact"}
    params : Params, Mapping or None
        A complete :class:`Params`, overrides of the preset's (public names), or ``None``.
    smooth : bool or None
        Smooth against the real shapes (``None``: the preset's default).
    smoothing : {"taut", "shortcut"}
    taut_budget : int or None
        Segment tests per leg for the taut stage (``None``: the default).
    move_tolerance : float or None
        The move-reduction stage's length tolerance over the taut path (``> 0``; ``None``:
        :data:`aco.moves.MOVE_TOLERANCE_DEFAULT`).
    min_move : float or None
        Shortest segment the stage writes that does not end at a target (scene units;
        ``None``: 2 % of the grid's smallest pitch).
    quantum : float
        The stage rounds the vertices it makes to multiples of this (``0``: not rounded).
    """

    preset: str = "default"
    params: Any = None
    smooth: bool | None = None
    smoothing: str = "taut"
    taut_budget: int | None = None
    move_tolerance: float | None = None
    min_move: float | None = None
    quantum: float = 0.0


@dataclass(frozen=True)
class ValidatedPlan:
    """A problem and its settings, checked against one grid (what the solver trusts).

    Attributes
    ----------
    targets : (K,) int64
        0-based movement points of the targets, each free, ``K >= 2``.
    mode, end : str
    closed : bool
    preset : str
    params : Params
        The preset's parameters with the overrides, validated.
    smooth : bool
        Whether the legs are smoothed (needs a segment test at solve time).
    smoothing : str
        ``"taut"`` or ``"shortcut"``.
    taut_budget : int
        Segment tests per leg for the taut stage.
    exact : (K, 3) float64 or None
        The targets' coordinates as given (``None`` for targets given as points): the path
        starts, passes and ends exactly there (joined to the grid path in their cells).
    move_tolerance, min_move, quantum : float
        The move-reduction stage after taut (:mod:`aco.moves`; see :class:`Settings`).
    """

    targets: NDArray[np.int64]
    mode: str
    end: str
    closed: bool
    preset: str
    params: Params
    smooth: bool
    smoothing: str
    taut_budget: int
    exact: NDArray[np.float64] | None = None
    move_tolerance: float = MOVE_TOLERANCE_DEFAULT
    min_move: float = 0.0
    quantum: float = 0.0

    @property
    def k(self) -> int:
        """Number of targets."""
        return int(self.targets.size)


def _choice(value: object, choices: tuple[str, ...], field: str) -> str:
    if value not in choices:
        raise ParameterError(f"must be one of {list(choices)}, got {value!r}", field=field)
    return str(value)


def validate(grid: Grid, problem: Problem, settings: Settings | None = None) -> ValidatedPlan:
    """Check a problem and its settings against a grid, once.

    Parameters
    ----------
    grid : Grid
        Uses ``points``, ``obs`` and ``locate``.
    problem : Problem
    settings : Settings, optional
        Default: :class:`Settings` ``()``.

    Returns
    -------
    ValidatedPlan

    Raises
    ------
    ParameterError
        A bad choice, parameter or option (``.field`` names it).
    WaypointError
        A target outside the workspace or in an obstacle.
    """
    from antpath.aco.planner import resolve_waypoints

    settings = Settings() if settings is None else settings
    mode = _choice(problem.mode, MODES, "mode")
    end = _choice(problem.end, ENDS, "end")
    if not isinstance(problem.closed, bool):
        raise ParameterError(f"must be a bool, got {problem.closed!r}", field="closed")
    if problem.closed and end == "fixed":
        raise ParameterError("a closed tour ends at its start; use end='free'", field="end")
    preset = _choice(settings.preset, PRESET_NAMES, "preset")
    params = preset_params(preset, settings.params)
    smoothing, budget = check_smoothing(settings.smoothing, settings.taut_budget)
    if settings.smooth is not None and not isinstance(settings.smooth, bool):
        raise ParameterError(f"must be a bool or None, got {settings.smooth!r}", field="smooth")
    smooth = SMOOTH_DEFAULT[preset] if settings.smooth is None else settings.smooth
    tol = MOVE_TOLERANCE_DEFAULT if settings.move_tolerance is None else settings.move_tolerance
    if not (isinstance(tol, int | float) and not isinstance(tol, bool) and math.isfinite(tol)
            and tol > 0):
        raise ParameterError(f"must be a number > 0, got {tol!r}", field="move_tolerance")
    pitch = float(np.min(np.asarray(grid.pitch, np.float64)))
    min_move = 0.02 * pitch if settings.min_move is None else float(settings.min_move)
    targets = resolve_waypoints(grid, problem.targets)
    given = np.asarray(problem.targets)
    exact = given.astype(np.float64).copy() if given.ndim == 2 else None
    return ValidatedPlan(targets=targets, mode=mode, end=end, closed=problem.closed,
                         preset=preset, params=params, smooth=smooth, smoothing=smoothing,
                         taut_budget=budget, exact=exact, move_tolerance=float(tol),
                         min_move=min_move, quantum=float(settings.quantum))
