"""Cycle time with a robot: the time-optimal parametrization of the planned joint path (toppra).

Pure functions (no I/O). Here, not in ``geometry/robot``, because it joins two things the
geometry package does not own: the arm's kinematics (``geometry.robot``) and the plan's
motions and stops (the result of ``aco`` and the arm stage), with a third-party solver
(toppra, Pham and Pham 2018, "A new approach to time-optimal path parameterization based
on reachability analysis").

The joint path is the one the controller follows: along a ``linear`` motion the TCP's
straight line (orientation by the shortest rotation) on the planned IK branch, sampled
densely (every :data:`STEP` metres of the TCP, at least :data:`MIN_SAMPLES` a segment),
along a ``joint`` motion the straight line in joint space. The path parameter is the TCP's
arc length (a joint motion's: its chord), so a seventh path coordinate equal to it turns the
optional TCP speed cap (``robot.tcp_speed``) into one more velocity limit. The motion stops
at every vertex that is not blended (:func:`antpath.service.execution.timing.blended`);
each run between two stops is one toppra problem (cubic-spline path through the samples,
the joints' velocity and acceleration limits, at rest at both ends).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from antpath.service.execution.timing import Timing

__all__ = ["MIN_SAMPLES", "STEP", "JointPath", "RobotTiming", "joint_path", "time_optimal"]

#: TCP distance between two samples of a linear motion (metres).
STEP = 0.01
#: Fewest samples of a segment (its two ends included).
MIN_SAMPLES = 5
#: Grid points of toppra's discretization per sample of the path.
GRID_PER_SAMPLE = 2


@dataclass(frozen=True)
class JointPath:
    """The sampled joint path.

    ``s`` (M,) the TCP's arc length, ``q`` (M, 6) radians, ``vertex`` (P,) the sample of
    each vertex of the plan.
    """

    s: NDArray[np.float64]
    q: NDArray[np.float64]
    vertex: NDArray[np.int64]


@dataclass(frozen=True)
class RobotTiming:
    """toppra's timing of a path: the :class:`Timing` and the runs' trajectories."""

    timing: Timing
    #: per run between stops: (start time, toppra trajectory)
    runs: tuple[tuple[float, object], ...]

    def sample(self, dt: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``t`` (T,) and joints (T, 6) every ``dt`` seconds, the last at the cycle's end."""
        total = self.timing.cycle_time_s
        t = np.arange(0.0, total, dt)
        t = np.append(t, total) if (len(t) == 0 or t[-1] < total) else t
        q = np.zeros((len(t), 6))
        for k, (t0, traj) in enumerate(self.runs):
            t1 = self.runs[k + 1][0] if k + 1 < len(self.runs) else total
            mine = (t >= t0) & ((t < t1) | (k + 1 == len(self.runs)))
            duration = float(traj.duration)  # type: ignore[attr-defined]
            q[mine] = np.asarray(traj(np.clip(t[mine] - t0, 0.0, duration)))[:, :6]  # type: ignore[operator]
        return t, q


def _branch_slot(config: tuple[bool, bool, bool]) -> int:
    front, up, flip = config
    return 4 * (not front) + 2 * (not up) + int(flip)


def joint_path(kin: object, joints: NDArray[np.float64], configuration: list[tuple[bool, bool,
               bool]], motions: list[str], *, step: float = STEP) -> JointPath:
    """The joint path the controller follows through the plan's vertices.

    Parameters
    ----------
    kin : geometry.robot.kinematics.Kinematics
        The arm with its TCP (``tcp_pose``, ``inverse``).
    joints : (P, 6) float64
        The planned configuration at each vertex (radians).
    configuration : list of (front, up, flip)
        The branch at each vertex.
    motions : list of str
        Per segment ``"linear"`` or ``"joint"``.
    step : float
        TCP distance between samples of a linear motion (metres).

    Returns
    -------
    JointPath
    """
    from antpath.geometry.robot.motion import interpolate_poses

    q = np.asarray(joints, np.float64).reshape(-1, 6)
    poses = kin.tcp_pose(q)  # type: ignore[attr-defined]
    s_all: list[NDArray[np.float64]] = [np.zeros(1)]
    q_all: list[NDArray[np.float64]] = [q[:1]]
    vertex = [0]
    s0 = 0.0
    for i, motion in enumerate(motions):
        chord = float(np.linalg.norm(poses[i + 1, :3, 3] - poses[i, :3, 3]))
        m = max(MIN_SAMPLES, math.ceil(chord / step) + 1)
        u = np.linspace(0.0, 1.0, m)[1:]
        if motion == "joint":
            qs = q[i] + u[:, None] * (q[i + 1] - q[i])
        else:
            sol = kin.inverse(interpolate_poses(poses[i], poses[i + 1], u),  # type: ignore[attr-defined]
                              reference=q[i])
            qs = np.asarray(sol.q[:, _branch_slot(configuration[i])], np.float64)
            bad = ~np.all(np.isfinite(qs), axis=1)
            if bad.any():  # a sample off the branch (cannot be: the arm stage certified it)
                qs[bad] = q[i] + u[bad, None] * (q[i + 1] - q[i])
            qs[-1] = q[i + 1]
        # Strategy: the path parameter is the TCP's arc length (a joint motion's: its chord)
        s_all.append(s0 + u * max(chord, 1e-9))
        q_all.append(qs)
        s0 += max(chord, 1e-9)
        vertex.append(sum(len(a) for a in q_all) - 1)
    return JointPath(np.concatenate(s_all), np.vstack(q_all), np.asarray(vertex, np.int64))


def time_optimal(path: JointPath, stops: NDArray[np.bool_], *, velocity: NDArray[np.float64],
                 acceleration: NDArray[np.float64],
                 tcp_speed: float | None = None) -> RobotTiming:
    """The time-optimal parametrization (toppra) of each run between stops.

    Parameters
    ----------
    path : JointPath
    stops : (P,) bool
        Where the motion stops (the first and last vertex always do).
    velocity, acceleration : (6,) float64
        The joints' limits (rad/s, rad/s^2).
    tcp_speed : float, optional
        The TCP's speed cap (m/s).

    Returns
    -------
    RobotTiming
    """
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    ta.setup_logging("WARNING")
    stop = np.asarray(stops, bool).copy()
    stop[0] = stop[-1] = True
    at = np.flatnonzero(stop)
    n = len(path.vertex)
    vertex_t = np.zeros(n)
    cap = math.inf if tcp_speed is None else float(tcp_speed)
    vlim = np.vstack([-np.append(velocity, cap if math.isfinite(cap) else 1e9),
                      np.append(velocity, cap if math.isfinite(cap) else 1e9)]).T
    alim = np.vstack([-np.append(acceleration, 1e9), np.append(acceleration, 1e9)]).T
    runs: list[tuple[float, object]] = []
    clock = 0.0
    for a, b in zip(at[:-1], at[1:], strict=True):
        lo, hi = int(path.vertex[a]), int(path.vertex[b])
        ss = path.s[lo:hi + 1] - path.s[lo]
        way = np.hstack([path.q[lo:hi + 1], ss[:, None]])
        spline = ta.SplineInterpolator(ss, way)
        grid = np.linspace(0.0, float(ss[-1]), max(GRID_PER_SAMPLE * len(ss), 10))
        inst = algo.TOPPRA([constraint.JointVelocityConstraint(vlim),
                            constraint.JointAccelerationConstraint(alim)], spline,
                           gridpoints=grid, parametrizer="ParametrizeConstAccel")
        traj = inst.compute_trajectory(0.0, 0.0)
        if traj is None:
            raise RuntimeError(f"toppra found no parametrization of the motion from vertex "
                               f"{int(a)} to {int(b)}")
        sd = np.asarray(inst.problem_data.sd_vec, np.float64)
        # the time of each grid point (constant acceleration between them) -> the vertices'
        dt = 2.0 * np.diff(grid) / np.maximum(sd[:-1] + sd[1:], 1e-12)
        t_grid = np.concatenate([[0.0], np.cumsum(dt)])
        duration = float(traj.duration)
        t_grid *= duration / t_grid[-1] if t_grid[-1] > 0 else 1.0
        for v in range(int(a) + 1, int(b) + 1):
            vertex_t[v] = clock + float(np.interp(path.s[path.vertex[v]] - path.s[lo], grid,
                                                  t_grid))
        runs.append((clock, traj))
        clock += duration
    seg = np.diff(vertex_t)
    timing = Timing(cycle_time_s=float(clock), segment_times_s=seg,
                    stops=at.astype(np.int64), peak_speed=np.zeros(max(n - 1, 0)))
    return RobotTiming(timing, tuple(runs))
