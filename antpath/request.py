"""The plan request, declared once: :class:`PlanRequest` and its field table.

Every field of a plan request is declared here, once, with its type, default and the one
sentence that explains it. The API's ``PlanIn`` model (:mod:`antpath.service.server.models`),
the CLI's arguments (``antpath plan``, ``antpath sweep``) and the keywords of
:meth:`antpath.Planner.plan` are generated from :func:`request_fields`; the choices come from
:mod:`antpath.aco.problem` (``MODES``, ``ENDS``, the presets and smoothings). Nothing here is
validated against a grid: :func:`antpath.service.execution.planning.validate_request` does
that, once, into the :class:`antpath.aco.ValidatedPlan` that the solver trusts.

The fields fall in OMPL's three groups: the *problem* (targets, mode, end, closed), the
*solver* settings (preset, params, smooth, smoothing, taut_budget) and the *run* (seed; the
recording and the observer are arguments of the call, not of the request).
"""

from __future__ import annotations

import difflib
import secrets
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, fields
from typing import Any, get_args

import numpy as np

from antpath.aco.moves import MOVE_TOLERANCE_DEFAULT
from antpath.aco.params import TAUT_BUDGET_DEFAULT, TAUT_BUDGET_MAX
from antpath.aco.problem import End, Mode, Objective, Preset, Smoothing
from antpath.geometry.errors import AntpathError

__all__ = ["SEED_MAX", "PlanRequest", "RequestField", "request_fields"]

#: Seeds are ``0 .. 2**63 - 1`` (a non-negative int64: JSON, SQLite and numpy agree on it).
SEED_MAX = 2**63 - 1


def _meta(group: str, help: str, *, cli: str | None = None, low: int | None = None,
          high: int | None = None) -> dict[str, Any]:
    return {"group": group, "help": help, "cli": cli, "low": low, "high": high}


@dataclass(frozen=True)
class PlanRequest:
    """What a user asks for; the same fields on the CLI, the API and in a recording.

    ``waypoints`` are world coordinates; ``points`` 1-based point numbers (exactly one of the
    two). ``params`` uses the API's names (``lambda``, not ``lam``). See
    :func:`request_fields` for every field's meaning.
    """

    waypoints: tuple[tuple[float, float, float], ...] | None = field(
        default=None, metadata=_meta(
            "problem", "the waypoints in world coordinates [[x, y, z], ...] (numbered 1, 2, "
            "... in every table, picture and message)", cli="--waypoints"))
    points: tuple[int, ...] | None = field(
        default=None, metadata=_meta(
            "problem", "the waypoints as 1-based movement point numbers instead (as in the "
            "paper)", cli="--points"))
    mode: Mode = field(default="manual", metadata=_meta(
        "problem", "manual: visit the waypoints in the order given; auto: find the shortest "
        "order too", cli="--mode"))
    end: End = field(default="free", metadata=_meta(
        "problem", "auto mode: keep the last waypoint last (fixed) or end anywhere (free)",
        cli="--end"))
    closed: bool = field(default=False, metadata=_meta(
        "problem", "return to the first waypoint at the end", cli="--closed"))
    preset: Preset = field(default="default", metadata=_meta(
        "solver", "solver settings: paper (the paper's parameters, no smoothing), default "
        "(tuned ant colonies, smoothed path) or exact (the grid optimum by Dijkstra, no ants)",
        cli="--preset"))
    smooth: bool | None = field(default=None, metadata=_meta(
        "solver", "smooth the grid path against the real shapes (default: on, off for the "
        "paper preset)", cli="--smooth"))
    seed: int | None = field(default=None, metadata=_meta(
        "run", "random seed; the same seed gives the same path bit for bit (default: a fresh "
        "one, reported)", cli="--seed", low=0, high=SEED_MAX))
    params: Mapping[str, Any] = field(default_factory=dict, metadata=_meta(
        "solver", "solver parameters overriding the preset's (docs/algorithm.md)"))
    smoothing: Smoothing = field(default="taut", metadata=_meta(
        "solver", "how to smooth: taut (vertex shortcut, any-angle corridor, continuous "
        "tautening) or shortcut (the vertex shortcut alone)", cli="--smoothing"))
    taut_budget: int | None = field(default=None, metadata=_meta(
        "solver", f"segment tests per leg for the taut stage (default {TAUT_BUDGET_DEFAULT})",
        cli="--taut-budget", low=0, high=TAUT_BUDGET_MAX))
    move_tolerance: float | None = field(default=None, metadata=_meta(
        "solver", "the fewest moves may make the taut path this much longer, a fraction > 0 "
        f"(default {MOVE_TOLERANCE_DEFAULT:g}, half a percent)",
        cli="--move-tolerance"))
    tool_speed: float | None = field(default=None, metadata=_meta(
        "run", "the tool's path speed limit, scene units per second (> 0): with "
        "tool_acceleration, the result's timing", cli="--tool-speed"))
    tool_acceleration: float | None = field(default=None, metadata=_meta(
        "run", "the tool's acceleration limit, scene units per second squared (> 0)",
        cli="--tool-acceleration"))
    objective: Objective = field(default="length", metadata=_meta(
        "solver", "auto mode: the order that minimises the path length, or (time, a robot "
        "plan) the estimated travel time", cli="--objective"))
    trajectory: float | None = field(default=None, metadata=_meta(
        "run", "a robot plan: sample the timed joint motion every this many seconds (> 0) "
        "into the result's trajectory", cli="--trajectory"))

    @classmethod
    def from_options(cls, waypoints: Any = None, **options: Any) -> PlanRequest:
        """A request from the facade's keywords (``points=``, ``mode=``, ...).

        Raises
        ------
        AntpathError
            An unknown keyword (with the nearest known one).
        """
        known = {f.name for f in fields(cls)}
        for name in options:
            if name not in known:
                close = difflib.get_close_matches(name, sorted(known), n=1)
                hint = f"; did you mean {close[0]!r}?" if close else ""
                raise AntpathError(f"unknown plan option {name!r}{hint}", field=name)
        wp = None
        if waypoints is not None:
            arr = np.asarray(waypoints, np.float64).reshape(-1, 3)
            wp = tuple((float(x), float(y), float(z)) for x, y, z in arr)
        pts = options.pop("points", None)
        params = options.pop("params", None)
        return cls(waypoints=wp, points=None if pts is None else tuple(int(p) for p in pts),
                   params=dict(params or {}), **options)

    def with_seed(self) -> PlanRequest:
        """The same request with a concrete seed (a fresh one when none was given)."""
        if self.seed is not None:
            return self
        return PlanRequest(**{**asdict(self), "seed": secrets.randbits(63)})

    def to_doc(self) -> dict[str, Any]:
        """JSON-ready form (what recordings store and replay reads back)."""
        doc = asdict(self)
        doc["waypoints"] = None if self.waypoints is None else [list(w) for w in self.waypoints]
        doc["points"] = None if self.points is None else list(self.points)
        doc["params"] = dict(self.params)
        return doc

    @classmethod
    def from_doc(cls, doc: Mapping[str, Any]) -> PlanRequest:
        """Inverse of :meth:`to_doc` (documents of older versions: their defaults)."""
        wp = doc.get("waypoints")
        pts = doc.get("points")
        given = {f.name: doc[f.name] for f in fields(cls)
                 if f.name in doc and f.name not in ("waypoints", "points", "params")}
        # documents written before the taut stage existed were shortcut-smoothed
        given.setdefault("smoothing", "shortcut")
        return cls(waypoints=None if wp is None else tuple(
                       (float(w[0]), float(w[1]), float(w[2])) for w in wp),
                   points=None if pts is None else tuple(int(p) for p in pts),
                   params=dict(doc.get("params") or {}), **given)


@dataclass(frozen=True)
class RequestField:
    """One field of :class:`PlanRequest`, for the generators of the API model and the CLI.

    Attributes
    ----------
    name : str
        The field (JSON key, keyword).
    group : {"problem", "solver", "run"}
    kind : {"choice", "bool", "optional-bool", "int", "float", "waypoints", "points", "params"}
        ``"float"``: an optional number ``> 0``.
    default : object
    choices : tuple of str
        For ``kind="choice"``.
    help : str
    cli : str or None
        The command-line flag.
    low, high : int or None
        Bounds of an ``int``.
    """

    name: str
    group: str
    kind: str
    default: Any
    choices: tuple[str, ...]
    help: str
    cli: str | None
    low: int | None
    high: int | None


def _kind(name: str, annotation: str) -> tuple[str, tuple[str, ...]]:
    literal = {"Mode": Mode, "End": End, "Preset": Preset, "Smoothing": Smoothing,
               "Objective": Objective}
    if annotation in literal:
        return "choice", tuple(get_args(literal[annotation]))
    if name in ("waypoints", "points", "params"):
        return name, ()
    return {"bool": "bool", "bool | None": "optional-bool",
            "int | None": "int", "float | None": "float"}[annotation], ()


def request_fields() -> tuple[RequestField, ...]:
    """Every field of :class:`PlanRequest` with its kind, default, choices and help.

    Examples
    --------
    >>> from antpath.request import request_fields
    >>> [f.name for f in request_fields() if f.group == "problem"]
    ['waypoints', 'points', 'mode', 'end', 'closed']
    >>> next(f for f in request_fields() if f.name == "mode").choices
    ('manual', 'auto')
    """
    out = []
    for f in fields(PlanRequest):
        kind, choices = _kind(f.name, str(f.type))
        default = {} if f.name == "params" else f.default
        m = f.metadata
        out.append(RequestField(f.name, m["group"], kind, default, choices, m["help"], m["cli"],
                                m["low"], m["high"]))
    return tuple(out)
