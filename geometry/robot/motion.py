"""Certificates of whole arm motions: the Schwarzer-Saha-Latombe bound and bisection.

The bound (Schwarzer, Saha and Latombe, "Exact collision checking of robot paths", 2002).
Let ``R[b, j]`` bound the distance of every point of body ``b`` from the axis of joint ``j``
over all configurations. Moving joint ``j`` alone by ``dq_j`` moves every point of ``b``
along a circular arc of radius at most ``R[b, j]``, so by at most ``R[b, j] |dq_j|``; a
joint-interpolated motion ``q0 -> q1`` is, point by point, no longer than the six single-
joint motions done one after another (the displacement of a point is bounded by the path
length, and the rotations' arc lengths add). Hence every point of ``b`` moves at most

    ``D_b(q0, q1) = sum_j R[b, j] |q1_j - q0_j|``.

``R`` is computed from the geometry: for the body of joint ``j`` itself, the farthest vertex
from the axis (exact: the distance to a line is convex, so its maximum over a triangle is at
a corner); for a body further out, the distance of the next joint's origin from the axis
plus ``rho``, a bound of that body's distance from the next joint's origin, built outward
by the triangle inequality (``rho(i, b) = |origin_{i+1}| + rho(i + 1, b)``).

The certificate. If body ``b`` keeps clearance ``c_a`` at ``q(a)`` and ``c_b`` at ``q(b)``
and its points move at most ``D`` between them (split ``x`` and ``D - x`` at any instant),
its clearance over the whole interval is at least ``min(c_a, c_b, (c_a + c_b - D) / 2)``.
:func:`certify_path` bisects every interval until that exceeds the margin for every body,
so every link's whole motion is certified, not only the sampled configurations.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from antpath.geometry.robot.kinematics import UNREACHABLE, Kinematics
from antpath.geometry.robot.model import N_JOINTS, RobotModel

__all__ = ["MotionBound", "MotionCertificate", "certify_joint_motion", "certify_linear_motion",
           "certify_path", "interpolate_poses"]

F64 = NDArray[np.float64]
#: Per-body clearances of configurations: (M, 6) -> (M, n_bodies), ``inf`` for bodies not
#: checked (e.g. :meth:`antpath.geometry.robot.collision.ArmCollider.clearances`).
Clearances = Callable[[F64], F64]


def _line_distance(points: F64, axis: F64) -> F64:
    """Distances of points (M, 3) from the line through the origin along unit ``axis``."""
    return np.linalg.norm(np.cross(points, axis), axis=-1)


@dataclass(frozen=True, eq=False)
class MotionBound:
    """The Schwarzer-Saha-Latombe displacement bound of every body.

    Attributes
    ----------
    weights : (n_bodies, 6) float64
        ``R[b, j]``, metres per radian: every point of body ``b`` moves at most
        ``sum_j R[b, j] |dq_j|`` along a joint-interpolated motion.
    """

    weights: F64

    @classmethod
    def from_model(cls, model: RobotModel, *, tool_vertices: F64 | None = None) -> MotionBound:
        """The bound of a model's bodies (and a tool mesh on the flange, as body 7).

        Parameters
        ----------
        model : RobotModel
            The arm.
        tool_vertices : (V, 3) float64, optional
            The tool mesh in the flange frame.
        """
        verts = [b.vertices for b in model.bodies]
        frames = list(range(model.n_bodies))
        if tool_vertices is not None:
            verts.append(np.asarray(tool_vertices, np.float64).reshape(-1, 3))
            frames.append(model.n_bodies - 1)
        trans = model.origins[:, :3, 3]                     # joint j's origin in body j's frame
        w = np.zeros((len(verts), N_JOINTS))
        for b, (v, k) in enumerate(zip(verts, frames, strict=True)):
            if k == 0 or not len(v):
                continue
            # rho[i]: bound of the distance of body b's points from frame i's origin (i <= k)
            rho = np.zeros(k + 1)
            rho[k] = float(np.linalg.norm(v, axis=1).max())
            for i in range(k - 1, 0, -1):
                rho[i] = float(np.linalg.norm(trans[i])) + rho[i + 1]
            for j in range(k):                               # joint j turns frames j+1..6
                axis = model.axes[j]
                if j + 1 == k:
                    w[b, j] = float(_line_distance(v, axis).max())
                else:
                    w[b, j] = float(_line_distance(trans[j + 1][None], axis)[0]) + rho[j + 2]
        # a hair of slack for the rounding of the forward kinematics
        return cls(weights=w * (1 + 1e-12) + 1e-12 * (w > 0))

    def displacement(self, dq: F64) -> F64:
        """Bounds of every body's point displacement, (M, 6) joint deltas -> (M, n_bodies)."""
        return np.abs(np.asarray(dq, np.float64).reshape(-1, N_JOINTS)) @ self.weights.T


@dataclass(frozen=True)
class MotionCertificate:
    """Result of :func:`certify_path`.

    Attributes
    ----------
    certified : bool
        Every body keeps more than the margin over the whole motion.
    min_clearance : float
        A certified lower bound of every body's clearance over the whole motion (when
        certified; else over the part checked, and 0 where a sample touches).
    samples : int
        Configurations whose clearances were computed.
    failure : float or None
        Where certification failed: the motion parameter (0 at the start, 1 at the end)
        of the first sample that keeps no more than the margin, or of the first interval
        left undecided when ``max_samples`` ran out.
    failure_body : int or None
        The body that failed there.
    reason : str
        ``""`` (certified), ``"clearance"`` (a sample keeps no more than the margin) or
        ``"samples"`` (``max_samples`` ran out).
    """

    certified: bool
    min_clearance: float
    samples: int
    failure: float | None = None
    failure_body: int | None = None
    reason: str = ""


def _certify(path: Callable[[F64], F64], knots: F64, clearances: Clearances,
             bound: MotionBound, margin: float, max_samples: int,
             max_depth: int) -> MotionCertificate:
    """Bisection of the motion ``path`` (t in [0, 1] -> (M, 6)) between ``knots``."""
    t = np.asarray(knots, np.float64)
    q = path(t)
    c = clearances(q)
    samples = len(t)
    bad = c <= margin
    if bad.any():
        i, b = np.argwhere(bad)[0]
        return MotionCertificate(False, float(max(c.min(), 0.0)), samples, float(t[i]),
                                 int(b), "clearance")
    lo_t, hi_t = t[:-1], t[1:]
    lo_q, hi_q = q[:-1], q[1:]
    lo_c, hi_c = c[:-1], c[1:]
    depth = np.zeros(len(lo_t), np.int64)
    best = float(c.min())
    # Strategy: breadth first; every interval still open in a round gets its midpoint in
    # one batched clearance call, then splits in two.
    while len(lo_t):
        d = bound.displacement(hi_q - lo_q)
        low = np.minimum(np.minimum(lo_c, hi_c), (lo_c + hi_c - d) / 2)
        done = np.all(low > margin, axis=1)
        if done.any():
            best = min(best, float(low[done].min()))
        keep = ~done
        if not keep.any():
            break
        lo_t, hi_t, lo_q, hi_q = lo_t[keep], hi_t[keep], lo_q[keep], hi_q[keep]
        lo_c, hi_c, depth = lo_c[keep], hi_c[keep], depth[keep]
        if samples + len(lo_t) > max_samples or depth.max() >= max_depth:
            k = int(np.argmin(lo_t))
            return MotionCertificate(False, best, samples, float(lo_t[k]),
                                     int(np.argmin(low[keep][k])), "samples")
        mid_t = (lo_t + hi_t) / 2
        mid_q = path(mid_t)
        mid_c = clearances(mid_q)
        samples += len(mid_t)
        bad = mid_c <= margin
        if bad.any():
            rows = np.flatnonzero(bad.any(axis=1))
            k = rows[int(np.argmin(mid_t[rows]))]
            return MotionCertificate(False, float(max(mid_c.min(), 0.0)), samples,
                                     float(mid_t[k]), int(np.argmax(bad[k])), "clearance")
        lo_t, hi_t = np.concatenate([lo_t, mid_t]), np.concatenate([mid_t, hi_t])
        lo_q, hi_q = np.concatenate([lo_q, mid_q]), np.concatenate([mid_q, hi_q])
        lo_c, hi_c = np.concatenate([lo_c, mid_c]), np.concatenate([mid_c, hi_c])
        depth = np.concatenate([depth + 1, depth + 1])
    return MotionCertificate(True, best, samples)


def certify_path(qs: F64, clearances: Clearances, bound: MotionBound, *, margin: float = 0.0,
                 max_samples: int = 100_000, max_depth: int = 40) -> MotionCertificate:
    """Certify a joint-interpolated polyline through configurations.

    Parameters
    ----------
    qs : (K, 6) float64
        Configurations, K >= 2; the motion interpolates the joints linearly between
        consecutive ones (parameter ``t = k / (K - 1)`` at ``qs[k]``).
    clearances : callable
        Per-body clearances, (M, 6) -> (M, n_bodies).
    bound : MotionBound
        The bodies' displacement bound (same bodies as ``clearances``).
    margin : float, optional
        Clearance every body must keep (default 0).
    max_samples : int, optional
        Give up (``reason="samples"``) beyond this many clearance evaluations.
    max_depth : int, optional
        Give up beyond this many bisections of one knot interval.

    Returns
    -------
    MotionCertificate
    """
    qs = np.asarray(qs, np.float64).reshape(-1, N_JOINTS)
    k = len(qs) - 1
    if k < 1:
        raise ValueError("a motion needs at least two configurations")

    def path(t: F64) -> F64:
        s = np.clip(t * k, 0.0, k)
        i = np.minimum(np.floor(s).astype(np.int64), k - 1)
        f = (s - i)[:, None]
        return qs[i] + f * (qs[i + 1] - qs[i])

    return _certify(path, np.linspace(0.0, 1.0, k + 1), clearances, bound, margin,
                    max_samples, max_depth)


def certify_joint_motion(q0: F64, q1: F64, clearances: Clearances, bound: MotionBound, *,
                         margin: float = 0.0, max_samples: int = 100_000) -> MotionCertificate:
    """Certify the joint-interpolated motion ``q0 -> q1`` (a joint move), (6,) each."""
    return certify_path(np.stack([np.asarray(q0, np.float64), np.asarray(q1, np.float64)]),
                        clearances, bound, margin=margin, max_samples=max_samples)


def interpolate_poses(t0: F64, t1: F64, s: F64) -> F64:
    """Poses along the straight line (position) and the shortest rotation (slerp).

    ``t0``, ``t1`` (4, 4) float64, ``s`` (M,) in [0, 1] -> (M, 4, 4) float64.
    """
    from scipy.spatial.transform import Rotation, Slerp

    rots = Rotation.from_matrix(np.stack([t0[:3, :3], t1[:3, :3]]))
    out = np.zeros((len(s), 4, 4))
    out[:, :3, :3] = Slerp([0.0, 1.0], rots)(s).as_matrix()
    out[:, :3, 3] = t0[:3, 3] + s[:, None] * (t1[:3, 3] - t0[:3, 3])
    out[:, 3, 3] = 1.0
    return out


def certify_linear_motion(kin: Kinematics, start: F64, pose0: F64, pose1: F64,
                          clearances: Clearances, bound: MotionBound, *, margin: float = 0.0,
                          chord: float = 1e-4, max_samples: int = 100_000,
                          ) -> tuple[MotionCertificate, F64]:
    """Certify a linear tool motion (the controller's LMOVE) on one IK branch.

    The TCP moves on the straight line ``pose0 -> pose1`` (orientation by the shortest
    rotation). Its IK configurations are sampled on the branch of ``start`` (each the
    solution nearest the previous one), halving the steps until the joint-linear midpoint
    of every step lies within ``chord`` metres of the IK configuration there, measured by
    the motion bound of every body; the polyline through the samples is then certified by
    :func:`certify_path` with the margin raised by that ``chord``.

    Parameters
    ----------
    kin : Kinematics
        The arm (with its TCP).
    start : (6,) float64
        The configuration at ``pose0`` (fixes the branch).
    pose0, pose1 : (4, 4) float64
        TCP poses in the base frame.
    clearances, bound, margin, max_samples
        As :func:`certify_path`.
    chord : float, optional
        Allowed deviation of the certified joint polyline from the sampled IK midpoints
        (metres of body motion; default 0.1 mm).

    Returns
    -------
    certificate : MotionCertificate
        A failure at a place where no IK branch continues says ``reason="ik"``.
    qs : (K, 6) float64
        The IK samples (the configurations a controller passes through).
    """
    start = np.asarray(start, np.float64)
    s = np.linspace(0.0, 1.0, 9)
    # Strategy: refine the whole sample set at once: IK of every midpoint in one call,
    # keep the branch by taking the solution nearest the linear midpoint.
    while True:
        poses = interpolate_poses(pose0, pose1, s)
        sol = kin.inverse(poses, reference=start)
        qs = np.empty((len(s), N_JOINTS))
        prev = start
        for i in range(len(s)):
            ok = sol.status[i] != UNREACHABLE
            if not ok.any():
                return MotionCertificate(False, 0.0, len(s), float(s[i]), None, "ik"), qs[:i]
            cand = sol.q[i][ok]
            # the branch's equivalent nearest the previous sample (joint 6's full range)
            cand = cand + 2 * np.pi * np.round((prev - cand) / (2 * np.pi))
            pick = int(np.argmin(np.abs(cand - prev).max(axis=1)))
            qs[i] = cand[pick]
            prev = qs[i]
        mids = (s[:-1] + s[1:]) / 2
        msol = kin.inverse(interpolate_poses(pose0, pose1, mids), reference=start)
        lin = (qs[:-1] + qs[1:]) / 2
        cand = msol.q + 2 * np.pi * np.round((lin[:, None] - msol.q) / (2 * np.pi))
        dev = np.nanmin(np.abs(cand - lin[:, None]).max(axis=2), axis=1)
        gap = np.nanmin(bound.displacement(np.nan_to_num(
            np.abs(cand - lin[:, None])).reshape(-1, N_JOINTS)).max(axis=1).reshape(
            len(mids), -1) + np.where(np.isnan(cand[..., 0]), np.inf, 0.0), axis=1)
        if not np.all(np.isfinite(dev)):
            i = int(np.flatnonzero(~np.isfinite(dev))[0])
            return MotionCertificate(False, 0.0, len(s), float(mids[i]), None, "ik"), qs
        if gap.max() <= chord or len(s) > max_samples:
            break
        refine = gap > chord
        s = np.sort(np.concatenate([s, mids[refine]]))
    cert = certify_path(qs, clearances, bound, margin=margin + chord, max_samples=max_samples)
    # the controller's path lies within `chord` of the certified polyline
    return replace(cert, min_clearance=cert.min_clearance - chord), qs
