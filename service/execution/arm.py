"""The plan's arm stage: the robot follows the tool path, or the legs are planned again.

Called once by :func:`antpath.service.execution.planning.plan_report`'s ``_plan`` for a
scene with a ``robot`` (after the tool path's own certificate). The solver (``aco``) never
sees the robot: when the arm cannot follow a leg, the leg is solved again on a grid whose
free cells are the robot's movement points within a band around the leg
(:meth:`antpath.geometry.robot.arm.Arm.point_status`, evaluated only there), with a
``segment_free`` that also asks the arm along each segment (the injected callable, as for
the tool alone). Then the ladder runs again; a leg that still fails is refused with the
waypoints it joins.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from antpath import aco
from antpath.aco.problem import Problem, Settings, ValidatedPlan, validate
from antpath.aco.result import LegResult, PlanResult
from antpath.geometry.collision import Certificate, World
from antpath.geometry.compact import mask_of_endpoints
from antpath.geometry.errors import AntpathError, RobotError
from antpath.geometry.grid import Grid, make_grid
from antpath.geometry.lattice import endpoint_mask
from antpath.geometry.robot.arm import POINT_REASONS, Arm, ArmFailure, ArmPath, require_arm
from antpath.geometry.scene import Scene
from antpath.service.execution.cache import LRU

__all__ = ["BANDS", "arm_for", "check_targets", "clear_arms", "follow_or_replan", "masked_grid",
           "point_counts"]

#: Band radii (metres) around a failing leg where the robot's movement points are
#: evaluated for its new search, tried in turn.
BANDS = (0.15, 0.3)
#: Spacing of the arm checks along a segment in the replanning's segment test, in pitches.
SEGMENT_STEP = 0.5


#: The last two scenes' arms, by content hash (the service's one cache type).
_ARMS: LRU[Arm] = LRU(2)


def arm_for(scene: Scene, world: World) -> Arm:
    """The scene's :class:`Arm`, cached by the scene's content hash (the last two).

    Building one (the links' sphere cover, the obstacles' distance grids) takes seconds;
    a second plan on the same scene reuses it. The links and the tool mesh keep the scene's
    ``safety_margin``, as the tool does.
    """
    spec = scene.robot
    assert spec is not None
    return _ARMS.get_or_make(scene.content_hash,
                             lambda: Arm(spec, world, margin=scene.safety_margin))


def clear_arms() -> None:
    """Forget the cached arms (the next plan builds its arm again)."""
    _ARMS.clear()


def check_targets(arm: Arm, grid: Grid, checked: ValidatedPlan, field: str) -> None:
    """Refuse a target no IK branch serves, or a base inside an obstacle (RobotError).

    ``field`` is ``"waypoints"`` or ``"points"``: the error names ``field[i]``.
    """
    pts = (checked.exact if checked.exact is not None
           else np.asarray(grid.points, np.float64)[checked.targets])  # where the tool goes
    require_arm(arm, pts, [f"{field}[{i}]" for i in range(len(pts))])


def masked_grid(grid: Grid, keep: NDArray[np.bool_]) -> Grid:
    """The grid with only the cells ``keep`` (N,) free (moves into the others removed)."""
    obs = (np.asarray(grid.obs) == 1) & keep
    obs8 = obs.astype(np.uint8)
    if grid.moves is not None:
        moves = np.asarray(grid.moves, np.uint32) & mask_of_endpoints(grid.cells,
                                                                      grid.connectivity, obs8)
        return make_grid(grid.workspace_min, grid.workspace_max, grid.cells,
                         grid.connectivity, obs8, moves=moves,
                         content_hash=grid.content_hash + ":arm")
    table = np.asarray(grid.allowed, bool) & endpoint_mask(np.asarray(grid.mov), obs8)
    return make_grid(grid.workspace_min, grid.workspace_max, grid.cells, grid.connectivity,
                     obs8, allowed=table, content_hash=grid.content_hash + ":arm")


def point_counts(arm: Arm, grid: Grid, *, progress: Any = None,
                 chunk: int = 4096) -> dict[str, int]:
    """Every free cell's robot movement point status, counted by reason (``antpath grid``).

    ``progress(done, total)`` is called after each chunk.
    """
    free = np.flatnonzero(np.asarray(grid.obs) == 1)
    pts = np.asarray(grid.points, np.float64)
    counts = np.zeros(len(POINT_REASONS), np.int64)
    for i in range(0, len(free), chunk):
        st = arm.point_status(pts[free[i:i + chunk]])
        counts += np.bincount(st, minlength=len(POINT_REASONS))
        if progress is not None:
            progress(min(i + chunk, len(free)), len(free))
    return {name: int(c) for name, c in zip(POINT_REASONS, counts, strict=True)}


def _leg_spans(result: PlanResult) -> list[tuple[int, int]]:
    """Vertex index range [first, last] of each leg in ``result.waypoints``."""
    spans, at = [], 0
    for leg in result.legs:
        n = len(leg.waypoints)
        spans.append((at, at + n - 1))
        at += n - 1
    return spans


def _arm_segments(arm: Arm, grid: Grid, world: World
                  ) -> Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.bool_]]:
    """``segment_free`` for the replanning: the tool's test, then the arm along each."""
    step = float(np.min(grid.pitch)) * SEGMENT_STEP

    def free(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.bool_]:
        ok = np.asarray(world.segments_free(a, b), bool).ravel()
        idx = np.flatnonzero(ok)
        if not len(idx):
            return ok
        # Strategy: every segment's samples in one point_status call
        n = np.maximum(np.ceil(np.linalg.norm(b[idx] - a[idx], axis=1) / step), 1).astype(
            np.int64)
        owner = np.repeat(np.arange(len(idx)), n + 1)
        t = np.concatenate([np.linspace(0.0, 1.0, k + 1) for k in n])
        pts = a[idx][owner] + t[:, None] * (b[idx] - a[idx])[owner]
        st = arm.point_status(pts)
        bad = np.zeros(len(idx), bool)
        np.logical_or.at(bad, owner, st != 0)
        ok[idx[bad]] = False
        return ok

    return free


def _replan_leg(arm: Arm, grid: Grid, world: World, checked: ValidatedPlan,
                leg: LegResult, band: float, seed: int) -> LegResult | None:
    """The leg solved again on the robot's movement points within ``band`` of it."""
    pts = np.asarray(grid.points, np.float64)
    along = pts[np.asarray(leg.points, np.int64)]
    from scipy.spatial import cKDTree

    free = np.flatnonzero(np.asarray(grid.obs) == 1)
    # Strategy: one k-d tree query of every free cell against the leg's grid path
    dist = cKDTree(along).query(pts[free], distance_upper_bound=band)[0]
    cells = free[dist <= band]
    ok = arm.point_status(pts[cells]) == 0
    keep = np.zeros(grid.n_points, bool)
    keep[cells[ok]] = True
    ends = [int(leg.points[0]), int(leg.points[-1])]
    keep[ends] = True
    sub = masked_grid(grid, keep)
    try:
        plan = validate(sub, Problem(np.asarray(ends, np.int64), mode="manual", end="fixed"),
                        Settings(preset=checked.preset, params=checked.params,
                                 smooth=checked.smooth, smoothing=checked.smoothing,
                                 taut_budget=checked.taut_budget))
        res = aco.solve(sub, plan, segment_free=_arm_segments(arm, grid, world),
                        rng=np.random.default_rng(seed))
    except AntpathError:  # no path within the band: a wider one is tried
        return None
    new = res.legs[0]
    return replace(new, from_index=leg.from_index, to_index=leg.to_index)


def _splice(result: PlanResult, legs: list[LegResult]) -> PlanResult:
    xyz = np.concatenate([legs[0].waypoints] + [lg.waypoints[1:] for lg in legs[1:]])
    pts = np.concatenate([legs[0].vertices] + [lg.vertices[1:] for lg in legs[1:]])
    return replace(result, legs=tuple(legs), waypoints=xyz, points=pts.astype(np.int64),
                   length=float(sum(lg.length for lg in legs)),
                   grid_length=float(sum(lg.grid_length for lg in legs)))


def _where(failure: ArmFailure, result: PlanResult, field: str) -> tuple[int, str]:
    """The leg of a failure and the words naming its waypoints."""
    spans = _leg_spans(result)
    v = failure.segment
    k = next((j for j, (a, b) in enumerate(spans) if a <= v < b or (
        failure.kind == "vertex" and a <= v <= b)), len(spans) - 1)
    leg = result.legs[k]
    return k, f"{field}[{leg.from_index}] -> {field}[{leg.to_index}]"


def follow_or_replan(arm: Arm, scene: Scene, grid: Grid, world: World,
                     checked: ValidatedPlan, result: PlanResult, cert: Certificate,
                     *, seed: int, field: str = "waypoints"
                     ) -> tuple[PlanResult, Certificate, ArmPath, dict[str, Any]]:
    """The arm along the plan's path; legs it cannot follow are planned again.

    Returns
    -------
    result, certificate
        The plan (with replanned legs spliced in) and the tool's certificate of it.
    ArmPath
        The arm's certified configurations.
    dict
        ``robot_checks``: samples, segments, seconds, replanned legs.

    Raises
    ------
    RobotError
        No branch of the arm follows a leg even on the robot's movement points; the message
        names the leg's waypoints and the reason, the field the leg's first waypoint.
    """
    t0 = time.perf_counter()
    samples = segments = 0
    replanned: list[int] = []
    tried: dict[int, int] = {}
    while True:
        out = arm.follow(result.waypoints)
        if isinstance(out, ArmPath):
            samples += out.samples
            segments += len(out.motions)
            if replanned and result.mode == "auto":
                result = replace(result, notes=tuple(result.notes) + (
                    f"legs {sorted(set(replanned))} (in visiting order) were planned again "
                    "for the arm",))
            checks = {"samples": int(samples), "segments": int(segments),
                      "seconds": float(time.perf_counter() - t0),
                      "replanned_legs": sorted(set(replanned))}
            return result, cert, out, checks
        k, words = _where(out, result, field)
        attempt = tried.get(k, 0)
        if attempt >= len(BANDS):
            at = np.asarray(result.waypoints[out.segment], np.float64)
            xyz = "(" + ", ".join(f"{v:.4g}" for v in at) + ")"
            what = (f"the path's vertex {out.segment} at {xyz}: {out.reason}"
                    if out.kind == "vertex"
                    else f"the path's segment {out.segment} from {xyz}: {out.reason}")
            raise RobotError(f"{words}: the {arm.spec.label} cannot follow this leg, even "
                             f"planned again on its own movement points: {what}",
                             field=f"{field}[{result.legs[k].from_index}]")
        tried[k] = attempt + 1
        new = _replan_leg(arm, grid, world, checked, result.legs[k], BANDS[attempt],
                          seed + 7919 * (k + 1) + attempt)
        if new is None:
            continue
        legs = list(result.legs)
        legs[k] = new
        result = _splice(result, legs)
        cert = world.certify(result.waypoints)
        if not cert.safe:  # the leg's segments were tested; a failure here is a bug
            from antpath.service.execution.planning import UnsafePathError

            raise UnsafePathError(f"the leg {k} planned again for the arm touches an obstacle; "
                                  "this is a bug, please report it with the recording")
        replanned.append(k)
