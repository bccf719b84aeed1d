"""The one place where a plan is wired: validate once, then grid + World + aco + certificate.

The CLI, the API workers, replay, the sweep and the facade all call :func:`plan_report`
(recorded to MCAP when given a file), so the same inputs and seed give the same path, bit
for bit, everywhere. :func:`validate_request` checks a request against a grid once, into
the :class:`antpath.aco.ValidatedPlan` that :func:`plan_report` and the solver trust.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import replace
from typing import IO, TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from antpath import aco
from antpath.aco.errors import ACOError
from antpath.aco.params import PARAMETERS, with_overrides
from antpath.aco.planner import PAPER_AUTO_MAX_WALKS, paper_auto_walks
from antpath.aco.problem import Problem, Settings, ValidatedPlan, validate
from antpath.geometry.collision import Certificate, World
from antpath.geometry.grid import Grid
from antpath.geometry.scene import Scene
from antpath.report import PlanReport
from antpath.request import PlanRequest, request_fields
from antpath.service.execution.timing import (
    Timing,
    blended,
    rest_to_rest_seconds,
    trapezoid_times,
)

if TYPE_CHECKING:
    from antpath.geometry.robot.arm import ArmPath
    from antpath.geometry.robot.kinematics import Kinematics

__all__ = ["MAX_MATRIX_WORK", "PARAM_NAMES", "Tee", "UnsafePathError", "ant_walks",
           "check_auto_work", "plan_report", "solver_params", "validate_request"]

#: The public names of the solver parameters a request may override (aco.params.PARAMETERS).
PARAM_NAMES = tuple(spec.name for spec in PARAMETERS)
#: Millimetres per scene unit of the scenes that state their units.
MM_PER_SCENE_UNIT = {"m": 1000.0, "mm": 1.0}
#: Most work of an auto plan's leg matrix: targets x free points (one Dijkstra per target;
#: 1,000 targets on a 50^3 grid are 1.25e8, about half a minute on one core).
MAX_MATRIX_WORK = 1_000_000_000


class UnsafePathError(RuntimeError):
    """A path failed certification against the original meshes: a bug, never returned."""


def solver_params(request: PlanRequest) -> aco.Params:
    """The preset's parameters with the request's overrides (validated by ``aco.Params``)."""
    base = aco.PRESETS.get(request.preset)
    if base is None:
        raise ACOError(f"unknown preset {request.preset!r}; one of {sorted(aco.PRESETS)}",
                       field="preset")
    try:
        return with_overrides(base, request.params)
    except ACOError as exc:
        raise ACOError(exc.message, field=f"params.{exc.field}") from None


def request_targets(grid: Grid, request: PlanRequest) -> np.ndarray:
    """The waypoints of a request in the form ``aco.plan`` takes."""
    if (request.waypoints is None) == (request.points is None):
        raise ACOError("give exactly one of waypoints or points", field="waypoints")
    if request.points is not None:
        pts = np.asarray(request.points, np.int64)
        bad = np.nonzero((pts < 1) | (pts > grid.n_points))[0]
        if bad.size:
            raise ACOError(f"point {int(pts[bad[0]])} is not in 1..{grid.n_points}",
                           field=f"points[{int(bad[0])}]")
        return pts - 1
    wp = np.asarray(request.waypoints, np.float64).reshape(-1, 3)
    return wp


def ant_walks(request: PlanRequest, params: aco.Params, n_targets: int) -> int:
    """How many ant walks a plan makes: colonies x ants x legs solved by ants.

    Manual mode solves the ``f - 1`` legs in order. Auto mode: the paper preset every pair
    once (``Dtsp``); otherwise only the legs of the tour, and none when the ants are seeded
    with the exact optimum (``seed_optimum``, the default), which they cannot improve.
    """
    if params.exact:
        return 0
    if request.mode == "manual":
        legs = n_targets - 1
    elif request.preset == "paper":
        legs = n_targets * (n_targets - 1) // 2
    elif params.seed_optimum:
        return 0
    else:  # unseeded ants on the legs of the tour only
        legs = n_targets - 1 if not request.closed else n_targets
    return int(params.colonies) * int(params.ants) * max(legs, 0)


def check_auto_work(grid: Grid, request: PlanRequest, params: aco.Params, k: int) -> None:
    """Refuse an auto plan past its work bounds before it runs (never silently slow).

    The leg matrix costs one Dijkstra per target (``k`` x free points, at most
    :data:`MAX_MATRIX_WORK`); the paper preset solves every pair by ants (at most
    :data:`aco.planner.PAPER_AUTO_MAX_WALKS` walks).
    """
    free = int(np.count_nonzero(np.asarray(grid.obs) == 1))
    work = k * free
    if work > MAX_MATRIX_WORK:
        raise ACOError(f"{k} targets on {free:,} free points need {work:,} units of leg-matrix "
                       f"work (targets x free points); the limit is {MAX_MATRIX_WORK:,}: use "
                       "fewer targets or a coarser grid", field="waypoints")
    if request.preset == "paper":
        walks = paper_auto_walks(k, params)
        if walks > PAPER_AUTO_MAX_WALKS:
            raise ACOError(f"the paper preset solves all {k * (k - 1) // 2:,} pairs of {k} "
                           f"targets by ants ({walks:,} ant walks, the bound is "
                           f"{PAPER_AUTO_MAX_WALKS:,}); use preset default (exact leg "
                           "matrix) or fewer targets, colonies or ants", field="preset")


def with_units(checked: ValidatedPlan, units: str) -> ValidatedPlan:
    """The plan's move-reduction settings for a scene's ``units``.

    With units, the fewest moves write no segment under 1 mm that does not end at a target
    and round the vertices they make to 1e-3 mm (what the programs write, so the certificate
    covers the coordinates as written); unitless scenes keep the solver's defaults
    (relative to the pitch, no rounding).
    """
    per = MM_PER_SCENE_UNIT.get(units)
    if per is None:
        return checked
    return replace(checked, min_move=1.0 / per, quantum=1e-3 / per)


def check_timing(request: PlanRequest) -> None:
    """Check the request's number fields (finite, ``> 0``) and the timing's pair.

    ``tool_speed`` and ``tool_acceleration`` come both or neither.
    """
    for name in (f.name for f in request_fields() if f.kind == "float"):
        value = getattr(request, name)
        if value is not None and not (isinstance(value, int | float)
                                      and not isinstance(value, bool)
                                      and math.isfinite(value) and value > 0):
            raise ACOError(f"must be a finite number > 0, got {value!r}", field=name)
    if (request.tool_speed is None) != (request.tool_acceleration is None):
        missing = "tool_acceleration" if request.tool_acceleration is None else "tool_speed"
        raise ACOError("the timing needs both tool_speed and tool_acceleration", field=missing)


def validate_request(grid: Grid, request: PlanRequest, *,
                     max_ant_walks: int | None = None) -> ValidatedPlan:
    """Check a request against a grid, once: choices, parameters, every waypoint, the work.

    ``max_ant_walks`` bounds the work of one plan (see :func:`ant_walks`); the API sets it
    so that no single request can hold a worker for hours. Auto plans are always held to
    :func:`check_auto_work`.

    Returns
    -------
    aco.ValidatedPlan
        What :func:`plan_report` and the solver trust.

    Raises
    ------
    AntpathError
        The ``aco`` or ``geometry`` error that names the field (``params.NAME`` for a
        parameter).
    """
    params = solver_params(request)
    check_timing(request)
    checked = validate(grid, Problem(request_targets(grid, request), mode=request.mode,
                                     end=request.end, closed=request.closed),
                       Settings(preset=request.preset, params=params, smooth=request.smooth,
                                smoothing=request.smoothing, taut_budget=request.taut_budget,
                                move_tolerance=request.move_tolerance))
    if checked.mode == "auto":
        check_auto_work(grid, request, params, checked.k)
    if max_ant_walks is not None:
        walks = ant_walks(request, params, checked.k)
        if walks > max_ant_walks:
            raise ACOError(f"the plan needs {walks:,} ant walks (colonies x ants x legs); the "
                           f"limit is {max_ant_walks:,}: lower colonies or ants",
                           field="params")
    return checked


def plan_report(scene: Scene, grid: Grid, request: PlanRequest, *, world: World | None = None,
                observer: aco.PlanObserver | None = None, record: IO[bytes] | None = None,
                checked: ValidatedPlan | None = None) -> PlanReport:
    """Plan, smooth against the real shapes, certify, and return the typed report.

    Parameters
    ----------
    scene, grid : the scene and its grid (``grid`` built from ``scene``).
    request : PlanRequest
        Must carry a seed (see :meth:`PlanRequest.with_seed`).
    world : World, optional
        The scene's collision world, when the caller already has one.
    observer : aco.PlanObserver, optional
        Receives the plan's events (progress bars, the API's progress).
    record : binary file, optional
        Record the run to MCAP there (docs/mcap.md); the recording is finished even when
        the plan fails (the error is on its ``/log``). The one way a plan is recorded.
    checked : aco.ValidatedPlan, optional
        ``validate_request(grid, request)``, when the caller has validated already (it is
        not validated again).

    Returns
    -------
    PlanReport
        The result, its certificate, the seed and the scene's hash; ``to_doc()`` is the
        object ``antpath plan --json`` prints and the API returns as ``result``.

    Raises
    ------
    UnsafePathError
        The path failed certification: a bug, never returned.
    """
    if request.seed is None:
        raise ValueError("plan_report needs a seeded request")
    checked = with_units(validate_request(grid, request) if checked is None else checked,
                         scene.units)
    if request.trajectory is not None and scene.robot is None:
        raise ACOError("a trajectory needs a robot (the scene's robot entry)",
                       field="trajectory")
    if request.objective == "time" and (scene.robot is None or request.mode != "auto"
                                        or request.preset == "paper"):
        raise ACOError("objective time orders the targets by the arm's travel time: it "
                       "needs a robot (the scene's robot entry), mode auto and a preset "
                       "other than paper", field="objective")
    if record is None:
        return _plan(scene, grid, request, checked, world, observer)
    from antpath.service.artifacts.recording import PlanRecorder

    with PlanRecorder(record, scene=scene, request=request, grid=grid) as recorder:
        report = _plan(scene, grid, request, checked, world, Tee(recorder, observer))
        recorder.result(report)
    return report


def _plan(scene: Scene, grid: Grid, request: PlanRequest, checked: ValidatedPlan,
          world: World | None, observer: aco.PlanObserver | None) -> PlanReport:
    assert request.seed is not None
    t0 = time.perf_counter()
    world = world if world is not None else World(scene)
    arm = None
    if scene.robot is not None:  # the arm: its targets first (bad input before any search)
        from antpath.service.execution.arm import arm_for, check_targets

        arm = arm_for(scene, world)
        check_targets(arm, grid, checked, "points" if request.points is not None
                      else "waypoints")
    order_cost = None
    if request.objective == "time" and arm is not None:
        order_cost = travel_time_estimate(scene, checked, grid, arm.kin)
    # Strategy: the arm's leg lengths, lazily. The order is solved on the tool's leg lengths
    # (lower bounds of the arm's: the arm only removes movement points); a leg the arm had
    # to plan again enters the order's matrix with its own length and the order is solved
    # again, until every leg of the chosen order is one the arm follows as planned.
    arm_lengths: dict[tuple[int, int], float] = {}
    for _ in range(MAX_ARM_REORDERS + 1):
        result = aco.solve(grid, checked, segment_free=world.segments_free,
                           rng=np.random.default_rng(request.seed), observer=observer,
                           order_cost=_with_lengths(order_cost, arm_lengths))
        cert = world.certify(result.waypoints)
        if not cert.safe:
            seg = cert.unsafe_segments[0]
            a, b = result.waypoints[seg], result.waypoints[seg + 1]
            raise UnsafePathError(f"segment {seg} from {a.tolist()} to {b.tolist()} touches "
                                  "an obstacle; this is a bug, please report it with the "
                                  "recording")
        arm_path = robot_checks = None
        if arm is None:
            break
        from antpath.service.execution.arm import follow_or_replan

        result, cert, arm_path, robot_checks = follow_or_replan(  # the arm's certificate
            arm, scene, grid, world, checked, result, cert, seed=request.seed,
            field="points" if request.points is not None else "waypoints")
        new = {(leg.from_index, leg.to_index): float(leg.optimum)
               for k, leg in enumerate(result.legs) if k in robot_checks["replanned_legs"]}
        settled = new.keys() <= arm_lengths.keys()
        if result.mode != "auto" or checked.preset == "paper" or settled:
            if arm_lengths:
                result = replace(result, notes=tuple(result.notes) + (
                    f"the order was solved again with the arm's lengths of legs "
                    f"{sorted(arm_lengths)} (0-based waypoints), which the arm had to plan "
                    "again",))
            break
        arm_lengths.update(new)
    timing = trajectory = None
    if arm is not None and arm_path is not None:  # toppra on the arm's joint path
        timing, trajectory = arm_timing(result, cert, scene, arm_path, request, arm.kin)
    elif request.tool_speed is not None and request.tool_acceleration is not None:
        timing = plan_timing(result, cert, scene, speed=request.tool_speed,
                             acceleration=request.tool_acceleration)
    return PlanReport(result=result, certificate=cert, request=request, seed=request.seed,
                      scene_hash=scene.content_hash, seconds=time.perf_counter() - t0,
                      units=scene.units, timing=timing, trajectory=trajectory,
                      robot=scene.robot, arm=arm_path,
                      robot_checks=robot_checks)


#: How often an auto-mode robot plan solves its order again with the arm's leg lengths.
MAX_ARM_REORDERS = 3


def _with_lengths(cost: Callable[[NDArray[np.float64]], NDArray[np.float64]] | None,
                  lengths: dict[tuple[int, int], float]
                  ) -> Callable[[NDArray[np.float64]], NDArray[np.float64]] | None:
    """The order's cost with some legs' lengths replaced by the arm's (both directions)."""
    if not lengths:
        return cost

    def with_arm(d: NDArray[np.float64]) -> NDArray[np.float64]:
        d = np.array(d, np.float64)
        for (i, j), length in lengths.items():
            d[i, j] = d[j, i] = max(d[i, j], length)
        return d if cost is None else cost(d)

    return with_arm


def travel_time_estimate(scene: Scene, checked: ValidatedPlan, grid: Grid,
                         kin: Kinematics):  # type: ignore[no-untyped-def]
    """``objective="time"``: (K, K) leg lengths -> estimated seconds of each leg.

    A leg's estimate is the larger of the TCP's rest-to-rest time over the leg's length
    (``robot.tcp_speed``, at the slowest joint's acceleration) and the slowest joint's
    rest-to-rest time between the targets' IK configurations (the tool in the requested
    orientation, the pair of valid branches that moves least): the arm's joints, not the
    tool's length, often decide how long a move takes.
    """
    spec = scene.robot
    assert spec is not None
    model = spec.robot_model
    vel, acc = np.asarray(model.velocity, float), np.asarray(model.acceleration, float)
    xyz = (checked.exact if checked.exact is not None
           else np.asarray(grid.points, np.float64)[checked.targets])
    k = len(xyz)
    poses = np.repeat(np.eye(4)[None], k, axis=0)
    poses[:, :3, :3] = spec.tool_rotation
    poses[:, :3, 3] = xyz
    local = np.linalg.inv(spec.base)[None] @ poses
    sol = kin.inverse(local)
    q = np.where(sol.valid[..., None], sol.q, np.nan)             # (K, 8, 6)
    if k * k * 64 > 4_000_000:  # many targets: each target's first valid branch only
        first = np.argmax(sol.valid, axis=1)
        q = q[np.arange(k), first][:, None, :]
    # Strategy: every pair of targets, every pair of branches, the slowest joint at once
    dq = np.abs(q[:, None, :, None, :] - q[None, :, None, :, :])   # (K, K, b, b, 6)
    tj = np.stack([rest_to_rest_seconds(np.nan_to_num(dq[..., j]), vel[j], acc[j])
                   for j in range(6)], axis=-1)
    tj = np.where(np.isfinite(dq).all(axis=-1, keepdims=True), tj, np.inf)
    joint_t = tj.max(axis=-1).min(axis=(2, 3))                     # (K, K)
    tcp = math.inf if spec.tcp_speed is None else float(spec.tcp_speed)
    a_min = float(np.min(acc))

    def cost(lengths: np.ndarray) -> np.ndarray:
        tool_t = rest_to_rest_seconds(np.asarray(lengths, np.float64), tcp, a_min)
        out = np.maximum(tool_t, np.where(np.isfinite(joint_t), joint_t, 0.0))
        np.fill_diagonal(out, 0.0)
        return np.where(np.isfinite(lengths), out, np.inf)

    return cost


#: Most samples of a trajectory (``--trajectory DT``).
MAX_TRAJECTORY_SAMPLES = 1_000_000


def arm_timing(result: aco.PlanResult, cert: Certificate, scene: Scene, arm_path: ArmPath,
               request: PlanRequest, kin: Kinematics
               ) -> tuple[Timing | None, tuple[np.ndarray, np.ndarray] | None]:
    """The arm's time-optimal timing (:mod:`.robot_timing`) and, when asked, its trajectory.

    Limits: the model's joint velocities and accelerations (KHI's ``joint_limits.yaml``), the
    TCP speed capped by ``robot.tcp_speed`` (or the request's ``tool_speed``). No timing
    when the model has no limits.
    """
    from antpath.service.execution.robot_timing import joint_path, time_optimal

    spec = scene.robot
    assert spec is not None
    model = spec.robot_model
    vel, acc = np.asarray(model.velocity, float), np.asarray(model.acceleration, float)
    if not (np.all(np.isfinite(vel)) and np.all(np.isfinite(acc))):
        return None, None
    flags = [tuple(bool(v) for v in f) for f in np.asarray(arm_path.flags)]
    path = joint_path(kin, np.asarray(arm_path.joints), flags,  # type: ignore[arg-type]
                      [str(m) for m in arm_path.motions])
    go = blended(result.waypoints, np.asarray(cert.waypoint_clearance, np.float64),
                 leg_ends(result), margin=float(scene.safety_margin), minimum=1e-3)
    cap = spec.tcp_speed if spec.tcp_speed is not None else request.tool_speed
    timed = time_optimal(path, ~go, velocity=vel, acceleration=acc, tcp_speed=cap)
    if request.trajectory is None:
        return timed.timing, None
    samples = timed.timing.cycle_time_s / request.trajectory + 1
    if samples > MAX_TRAJECTORY_SAMPLES:
        raise ACOError(f"a trajectory every {request.trajectory:g} s over the cycle of "
                       f"{timed.timing.cycle_time_s:.3f} s is {samples:,.0f} samples; the limit "
                       f"is {MAX_TRAJECTORY_SAMPLES:,}", field="trajectory")
    return timed.timing, timed.sample(request.trajectory)


def leg_ends(result: aco.PlanResult) -> np.ndarray:
    """(P,) bool: True at the vertices of ``result.waypoints`` that are targets (leg ends)."""
    n = len(result.waypoints)
    mask = np.zeros(n, bool)
    if n:
        mask[0] = mask[-1] = True
    at = 0
    for leg in result.legs:
        at += max(len(leg.waypoints) - 1, 0)
        if at < n:
            mask[at] = True
    return mask


def plan_timing(result: aco.PlanResult, cert: Certificate, scene: Scene, *, speed: float,
                acceleration: float) -> Timing:
    """The tool's trapezoidal timing of a certified path (:mod:`.timing`).

    It stops at the targets and at every corner where no blend fits: with units, a blend
    of at least 1 mm (Kawasaki AS's tightest) beyond the safety margin; unitless, any.
    """
    per = MM_PER_SCENE_UNIT.get(scene.units)
    minimum = 1.0 / per if per is not None else 1e-12
    go = blended(result.waypoints, np.asarray(cert.waypoint_clearance, np.float64),
                 leg_ends(result), margin=float(scene.safety_margin), minimum=minimum)
    return trapezoid_times(result.waypoints, ~go, speed=speed, acceleration=acceleration)


class Tee:
    """An observer that forwards every event to several observers (``None`` skipped)."""

    def __init__(self, *observers: aco.PlanObserver | None) -> None:
        self.observers = [o for o in observers if o is not None]

    def __call__(self, event: aco.PlanEvent) -> None:
        """Forward ``event`` to every observer, in order."""
        for o in self.observers:
            o(event)
