"""The typed result of one plan: :class:`PlanReport`, and its one serialisation :class:`PlanDoc`.

``PlanReport`` is the only in-process result: the CLI, the API's workers, replay, the sweep
and the facade all get one. ``to_doc()`` is its one serialisation, typed as the
:class:`PlanDoc` ``TypedDict``: the CLI prints it (``--json``), the API stores and returns it
as a plan's ``result``, the recorder writes it. The OpenAPI schema of that object
(``PlanResultOut``) is generated from :class:`PlanDoc` itself
(:mod:`antpath.service.server.models`), so the spec and the documents cannot drift apart. The
field names and numbering are a contract (docs/api.md): waypoint indices are 0-based,
movement point numbers 1-based (the paper's).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import (
    TYPE_CHECKING,
    Any,
    NotRequired,  # pydantic reads their schema (3.11)
)

import numpy as np
from numpy.typing import NDArray
from typing_extensions import TypedDict

from antpath.aco.result import PlanResult
from antpath.geometry.collision import Certificate
from antpath.request import PlanRequest

if TYPE_CHECKING:
    from antpath.geometry.robot.arm import ArmPath
    from antpath.geometry.robot.spec import RobotSpec

__all__ = ["ConfigurationDoc", "LegDoc", "PlanDoc", "PlanReport", "RobotChecksDoc",
           "RobotDoc", "TimingDoc", "TrajectoryDoc"]

LegDoc = TypedDict("LegDoc", {
    "from": int, "to": int, "length": float, "grid_length": float, "optimum": float,
    "gap": float, "taut_gain": float, "points": list[int], "history": list[float | None]})
LegDoc.__doc__ = """One leg of a plan (``antpath plan --json`` legs).

from, to
    0-based input indices of the leg's start and end.
length
    Length of the returned (smoothed) leg.
grid_length
    Length of the ants' grid path.
optimum
    The exact grid optimum of the leg (Dijkstra).
gap
    ``grid_length / optimum - 1``.
taut_gain
    What the taut stage took off the vertex-shortcut length of the leg.
points
    The grid path, 1-based movement point numbers.
history
    Best length per colony (the paper's Ddiag; null where no ant arrived).
"""


class TimingDoc(TypedDict):
    """The timed motion (``timing``): a trapezoidal profile of the tool along the path."""

    cycle_time_s: float
    """Seconds from the first vertex to the last."""
    segment_times_s: list[float]
    """Seconds of each segment of ``waypoints``."""
    stops: list[int]
    """0-based vertices where the motion stops: every vertex that is not blended."""


class TrajectoryDoc(TypedDict):
    """The timed joint motion sampled every ``--trajectory`` seconds."""

    t: list[float]
    """Seconds from the start."""
    joints: list[list[float]]
    """(T, 6) radians at each ``t``."""


class RobotDoc(TypedDict):
    """The arm a plan is for (``robot`` of a plan with a robot)."""

    model: str
    """The built-in model (``khi-rs013n``), else the URDF's robot name."""
    joint_names: list[str]
    """The six revolute joints, base to flange."""
    base: list[list[float]]
    """The base link's pose in the scene, 4x4 (metres)."""
    tcp: list[list[float]]
    """The tool centre point in the flange frame, 4x4 (metres)."""


class ConfigurationDoc(TypedDict):
    """The IK branch of a configuration (the controllers' configuration bits)."""

    shoulder: bool
    """front: the wrist centre in front of axis 1 (docs/robot.md)."""
    elbow: bool
    """up: the elbow above the shoulder-wrist line (front shoulder)."""
    wrist: bool
    """flip: sin(q5) < 0."""


class RobotChecksDoc(TypedDict):
    """What the arm's certificate checked."""

    samples: int
    """Configurations whose link clearances were computed."""
    segments: int
    """Motions certified (one per segment of the path)."""
    seconds: float
    """Wall time of the arm's search and certificates (replanning included)."""
    replanned_legs: list[int]
    """Legs (in visiting order, 0-based) planned again on the robot's movement points."""


class PlanDoc(TypedDict):
    """A finished plan: the object ``antpath plan --json`` prints and the API returns."""

    waypoints: list[list[float]]
    """Vertices of the returned path [[x, y, z], ...]."""
    points: list[int]
    """Their 1-based movement point numbers (the point whose cell holds each vertex)."""
    order: list[int]
    """0-based input waypoints in visiting order (a closed tour repeats the first)."""
    length: float
    """Length of the returned path."""
    grid_length: float
    """Length of the grid paths the ants found."""
    legs: list[LegDoc]
    """The legs in visiting order."""
    mode: str
    """manual or auto."""
    end: str
    """free or fixed."""
    closed: bool
    """Whether the path returns to its start."""
    preset: str
    """paper, default or exact."""
    smooth: bool
    """Whether the legs were smoothed against the real shapes."""
    smoothing: str
    """none, shortcut or taut: the smoothing the legs got."""
    seed: int
    """The seed the plan ran with."""
    params: dict[str, Any]
    """The solver parameters the request overrode (public names)."""
    tsp_history: NotRequired[list[float | None]]
    """Auto mode: best order length per colony of the order search."""
    optimal_order_length: NotRequired[float]
    """Auto mode: the best order's length on the leg matrix."""
    optimal_order_exact: NotRequired[bool]
    """Whether that order is proven optimal (Held-Karp)."""
    notes: NotRequired[list[str]]
    """What the solver wants a user to know (e.g. the stop that ended the order search)."""
    stage_seconds: NotRequired[dict[str, float]]
    """Auto mode: wall seconds of each stage (matrix, order, legs, smooth)."""
    min_clearance: float | None
    """Certified smallest distance between the swept tool and any obstacle."""
    safety_margin: float
    """The scene's safety margin: min_clearance exceeds it (the tool's own clearance)."""
    waypoint_clearance: list[float | None]
    """Certified clearance of the tool at each vertex."""
    scene_hash: str
    """The scene's content hash (meshes' sha256 and placement)."""
    seconds: float
    """Wall time of plan, smoothing and certification."""
    units: NotRequired[str]
    """The scene's length unit (``m`` or ``mm``) of every coordinate, length and clearance
    here; absent for a unitless scene."""
    moves: NotRequired[int]
    """Motion instructions a robot program of the plan writes: one per vertex of
    ``waypoints`` (the first moves to the start), after the move-reduction stage."""
    move_length_cost: NotRequired[float]
    """What the fewest moves cost in length: ``length / taut length - 1`` (within the
    request's ``move_tolerance``); absent without the taut stage."""
    timing: NotRequired[TimingDoc]
    """With ``tool_speed`` and ``tool_acceleration``: the cycle time, each segment's time and
    the stops (docs/programs.md, Timing); with a robot, toppra's time-optimal timing of the
    arm's joint path under its joint limits (docs/robot.md)."""
    trajectory: NotRequired[TrajectoryDoc]
    """A robot plan with ``trajectory`` DT: the timed joint motion every DT seconds."""
    recording: NotRequired[str]
    """CLI only: the recording written (``--out``/``--record``)."""
    robot: NotRequired[RobotDoc]
    """A scene with a robot: the arm (docs/robot.md)."""
    joints: NotRequired[list[list[float]]]
    """(P, 6) radians: the arm's configuration at each vertex of ``waypoints``."""
    configuration: NotRequired[list[ConfigurationDoc]]
    """Per vertex the configuration's branch flags."""
    motions: NotRequired[list[str]]
    """Per segment ``linear`` (the TCP follows the segment: LMOVE/LIN/MoveL) or ``joint``
    (joint interpolation between the two vertices' joints)."""
    spin_deg: NotRequired[list[float]]
    """Per vertex the tool's turn about its own z from the requested orientation."""
    min_link_clearance: NotRequired[float | None]
    """Certified least clearance of every link and the tool mesh over the whole motion
    (null: no obstacle)."""
    robot_checks: NotRequired[RobotChecksDoc]
    """What the arm's certificate checked."""


def _finite(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass(frozen=True)
class PlanReport:
    """One certified plan.

    Attributes
    ----------
    result : aco.PlanResult
        The solver's answer (path, legs, order, histories).
    certificate : geometry Certificate
        python-fcl's check of ``result.waypoints`` against the original shapes with the tool.
    request : PlanRequest
        What was asked, with its seed.
    seed : int
        The seed the plan ran with (``request.seed``).
    scene_hash : str
        The scene's content hash (meshes' sha256 and placement).
    seconds : float
        Wall time of plan, smoothing and certification.
    units : str
        The scene's length unit (``"m"``, ``"mm"``; ``""``: unitless).
    timing : Timing or None
        The tool's timed motion (``tool_speed``/``tool_acceleration`` requests; with a robot,
        toppra's).
    trajectory : (t (T,), joints (T, 6)) or None
        A robot plan's timed joint motion every ``request.trajectory`` seconds.
    robot : RobotSpec or None
        The scene's arm, when it has one.
    arm : ArmPath or None
        The arm's certified configurations along ``waypoints``.
    robot_checks : dict or None
        What the arm's certificate checked (:class:`RobotChecksDoc`).
    """

    result: PlanResult
    certificate: Certificate
    request: PlanRequest
    seed: int
    scene_hash: str
    seconds: float
    units: str = ""
    timing: Any = None
    trajectory: Any = None
    robot: RobotSpec | None = None
    arm: ArmPath | None = None
    robot_checks: dict[str, Any] | None = None

    @property
    def waypoints(self) -> NDArray[np.float64]:
        """(P, 3) float64: the vertices of the returned path."""
        return self.result.waypoints

    @property
    def length(self) -> float:
        """Length of the returned path."""
        return float(self.result.length)

    @property
    def order(self) -> tuple[int, ...]:
        """0-based input waypoints in visiting order."""
        return tuple(int(i) for i in self.result.order)

    @property
    def joints(self) -> NDArray[np.float64] | None:
        """(P, 6) float64 radians: the arm's configuration at each vertex (robot scenes)."""
        return None if self.arm is None else self.arm.joints

    @property
    def motions(self) -> tuple[str, ...] | None:
        """Per segment ``"linear"`` or ``"joint"`` (robot scenes)."""
        return None if self.arm is None else self.arm.motions

    @property
    def spin_deg(self) -> NDArray[np.float64] | None:
        """(P,) float64: the tool's spin at each vertex (robot scenes)."""
        return None if self.arm is None else self.arm.spin_deg

    @property
    def min_link_clearance(self) -> float | None:
        """Certified least clearance of the links and the tool mesh (robot scenes)."""
        return None if self.arm is None else float(self.arm.min_link_clearance)

    @property
    def min_clearance(self) -> float:
        """Smallest distance between the swept tool and any obstacle (certified)."""
        return float(self.certificate.min_clearance)

    def __repr__(self) -> str:
        """One line for people: order, length, gap to the grid optimum, clearance, seconds."""
        from antpath.service.artifacts.text import clearance, length, order_text

        result = self.result
        optimum = sum(float(leg.optimum) for leg in result.legs)
        gap = float(result.grid_length) / optimum - 1.0 if optimum > 0 else 0.0
        return (f"PlanReport(order {order_text(self.order, closed=bool(result.closed))}, "
                f"length {length(self.length)}, gap {100 * gap:.2f}%, min clearance "
                f"{clearance(self.min_clearance)}, {len(self.waypoints)} vertices, seed "
                f"{self.seed}, seconds {self.seconds:.2f})")

    def to_doc(self) -> PlanDoc:
        """The JSON-ready document (``antpath plan --json``, the API's ``result``)."""
        result = self.result
        legs: list[LegDoc] = [{
            "from": int(leg.from_index), "to": int(leg.to_index),
            "length": float(leg.length), "grid_length": float(leg.grid_length),
            "optimum": float(leg.optimum), "gap": float(leg.gap),
            "taut_gain": float(leg.taut_gain),
            "points": [int(p) + 1 for p in leg.points],
            "history": [_finite(h) for h in leg.history],
        } for leg in result.legs]
        doc: PlanDoc = {
            "waypoints": np.asarray(result.waypoints, np.float64).tolist(),
            "points": [int(p) + 1 for p in result.points],
            "order": [int(i) for i in result.order],
            "length": float(result.length),
            "grid_length": float(result.grid_length),
            "legs": legs,
            "mode": result.mode, "end": result.end, "closed": bool(result.closed),
            "preset": result.preset, "smooth": bool(result.smoothed),
            "smoothing": result.smoothing,
            "seed": int(self.seed),
            "params": self.request.to_doc()["params"],
            "min_clearance": _finite(self.certificate.min_clearance),
            "safety_margin": float(self.certificate.safety_margin),
            "waypoint_clearance": [_finite(c) for c in self.certificate.waypoint_clearance],
            "scene_hash": self.scene_hash,
            "seconds": float(self.seconds),
        }
        if self.units:
            doc["units"] = self.units
        doc["moves"] = len(result.waypoints)
        if result.taut_length is not None:
            doc["move_length_cost"] = (float(result.length) / result.taut_length - 1.0
                                       if result.taut_length > 0 else 0.0)
        if self.timing is not None:
            doc["timing"] = self.timing.to_doc()
        if self.trajectory is not None:
            t, q = self.trajectory
            doc["trajectory"] = {"t": [float(x) for x in t],
                                 "joints": np.asarray(q, np.float64).tolist()}
        if result.tsp_history is not None:
            doc["tsp_history"] = [_finite(h) for h in result.tsp_history]
        if result.optimal_order_length is not None:
            doc["optimal_order_length"] = float(result.optimal_order_length)
            doc["optimal_order_exact"] = bool(result.optimal_order_exact)
        if result.notes:
            doc["notes"] = list(result.notes)
        if result.stage_seconds:
            doc["stage_seconds"] = {k: float(v) for k, v in result.stage_seconds.items()}
        if self.robot is not None and self.arm is not None:
            self._arm_doc(doc)
        return doc

    def _arm_doc(self, doc: PlanDoc) -> None:
        """The arm block (``robot`` ... ``robot_checks``), at the document's very end."""
        spec, arm = self.robot, self.arm
        assert spec is not None and arm is not None
        model = spec.robot_model
        doc["robot"] = {"model": spec.model or str(model.name),
                        "joint_names": [str(j) for j in model.joint_names],
                        "base": np.asarray(spec.base, np.float64).tolist(),
                        "tcp": np.asarray(spec.tcp, np.float64).tolist()}
        doc["joints"] = np.asarray(arm.joints, np.float64).tolist()
        doc["configuration"] = [{"shoulder": bool(f[0]), "elbow": bool(f[1]),
                                 "wrist": bool(f[2])} for f in np.asarray(arm.flags)]
        doc["motions"] = [str(m) for m in arm.motions]
        doc["spin_deg"] = [float(s) for s in arm.spin_deg]
        doc["min_link_clearance"] = _finite(arm.min_link_clearance)
        checks = self.robot_checks or {}
        doc["robot_checks"] = {"samples": int(checks.get("samples", arm.samples)),
                               "segments": int(checks.get("segments", len(arm.motions))),
                               "seconds": float(checks.get("seconds", arm.seconds)),
                               "replanned_legs": [int(k) for k in
                                                  checks.get("replanned_legs", [])]}
