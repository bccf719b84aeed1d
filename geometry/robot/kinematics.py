"""Forward and inverse kinematics of a :class:`~.model.RobotModel`, vectorised.

Forward kinematics and the numeric fallback are numpy; the closed form runs as one numba
kernel (:mod:`._ik_kernel`) over all poses, with :meth:`Kinematics._analytic` its numpy
reference (tested equal).

Units: metres and radians; every pose is a homogeneous ``(4, 4)`` matrix in the model's base
frame (its URDF root link). The TCP pose is the flange pose times the flange -> TCP
transform handed to :class:`Kinematics`.

Inverse kinematics. For an arm with a spherical wrist (the axes of joints 4-6 meet in one
point, the wrist centre) and parallel axes 2 and 3 (both KHI arms, and most industrial
6R arms), the closed form is the product-of-exponentials one (Paden-Kahan subproblems,
Murray, Li and Sastry 1994, ch. 3.3): the wrist centre fixes joint 1 (the plane of the arm:
two roots, *shoulder* front/back), then the distance from axis 2 to the wrist centre fixes
joint 3 (subproblem 3: two roots, *elbow* up/down) and joint 2 (subproblem 1); the wrist's
rotation fixes joints 4 and 5 (subproblem 2: two roots, *wrist* noflip/flip) and joint 6
(subproblem 1). That is up to 8 branches per pose. The branches are stored in 8 slots,
``slot = 4 * back + 2 * down + flip``; a branch that does not exist is NaN with the status
``unreachable``. Every joint angle is then replaced by its equivalent ``q + 2 pi k`` within
the joint's limits nearest a reference (joint 6's full +-2 pi range is used), or the branch
gets the status ``joint-limit``. Other arms get a numeric fallback (damped least squares
from 32 fixed seeds, the converged solutions sorted into the same slots by their flags),
chosen when the geometry has no spherical wrist (:attr:`Kinematics.analytic`).

Branch flags (computed from the joint angles, so both solvers and any configuration agree):

* ``front`` (shoulder): the wrist centre, seen with joint 1 at 0, lies on the side of axis 1
  towards which a positive joint-2 motion from the zero pose moves it.
* ``up`` (elbow): the elbow bends the way it does when, from the zero pose, the forearm
  alone turns to move the wrist centre to the front: for a front shoulder the elbow then
  lies above the line from shoulder to wrist centre.
* ``flip`` (wrist): ``sin(q5) < 0``.

Singularity measures (each in [0, 1] or metres; a branch is ``singular`` below the
thresholds of :class:`SingularityThresholds`): wrist ``|w4 x w6|`` (the sine of the angle
between the axes of joints 4 and 6: ``|sin q5|`` for an orthogonal wrist), elbow the sine of
the angle between upper arm (axis 2 -> axis 3) and forearm (axis 3 -> wrist centre),
shoulder the distance of the wrist centre from axis 1 in metres; numeric arms use the
smallest singular value of the geometric Jacobian.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from antpath.geometry.robot._ik_kernel import ik_spherical
from antpath.geometry.robot.model import N_JOINTS, RobotModel
from antpath.geometry.threads import threads_for

__all__ = ["IKSolutions", "Kinematics", "SingularityThresholds", "REASONS", "OK",
           "UNREACHABLE", "JOINT_LIMIT", "SINGULAR", "invert_pose", "pose_matrix"]

F64 = NDArray[np.float64]
B = NDArray[np.bool_]

OK, UNREACHABLE, JOINT_LIMIT, SINGULAR = 0, 1, 2, 3
#: Status code -> the reason's name (per branch and per pose).
REASONS = ("ok", "unreachable", "joint-limit", "singular")
N_BRANCHES = 8
_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class SingularityThresholds:
    """How far from a singularity a branch must stay to be ``ok``.

    Attributes
    ----------
    wrist : float
        Least ``|w4 x w6|`` (``|sin q5|`` on an orthogonal wrist); default ``sin 5 deg``.
    elbow : float
        Least sine of the elbow angle (the arm neither stretched nor folded); default
        ``sin 5 deg``.
    shoulder : float
        Least distance of the wrist centre from axis 1, metres; default 0.05.
    jacobian : float
        Least smallest singular value of the geometric Jacobian (metres per radian for
        the linear rows), for arms solved numerically; default 1e-3.
    """

    wrist: float = math.sin(math.radians(5.0))
    elbow: float = math.sin(math.radians(5.0))
    shoulder: float = 0.05
    jacobian: float = 1e-3


@dataclass(frozen=True, eq=False)
class IKSolutions:
    """The inverse kinematics of N poses: up to 8 branches each.

    Attributes
    ----------
    q : (N, 8, 6) float64
        Joint angles per branch slot (``slot = 4 * back + 2 * down + flip``); NaN where the
        branch does not exist.
    status : (N, 8) int8
        :data:`OK`, :data:`UNREACHABLE`, :data:`JOINT_LIMIT` or :data:`SINGULAR` per branch
        (names in :data:`REASONS`).
    flags : (N, 8, 3) bool
        ``front``, ``up``, ``flip`` of each existing branch (False where it does not exist).
    measures : (N, 8, 3) float64
        Wrist, elbow and shoulder singularity measures (numeric solver: the Jacobian's
        smallest singular value in all three).
    """

    q: F64
    status: NDArray[np.int8]
    flags: B
    measures: F64

    @property
    def valid(self) -> B:
        """(N, 8) bool: the branch exists, is within the limits and away from singularities."""
        return self.status == OK

    @property
    def pose_status(self) -> NDArray[np.int8]:
        """(N,) int8: OK when some branch is; else singular, joint-limit, then unreachable.

        A pose with a branch inside the limits but singular says ``singular``; with a branch
        that exists but only beyond the limits, ``joint-limit``; with none, ``unreachable``.
        """
        s = self.status
        out = np.full(len(s), UNREACHABLE, np.int8)
        out[(s == JOINT_LIMIT).any(axis=1)] = JOINT_LIMIT
        out[(s == SINGULAR).any(axis=1)] = SINGULAR
        out[(s == OK).any(axis=1)] = OK
        return out

    def reasons(self) -> list[str]:
        """Per pose the reason's name (``"ok"``, ``"unreachable"``, ...)."""
        return [REASONS[int(k)] for k in self.pose_status]


# ----------------------------------------------------------------------------- small helpers


def _skew(w: F64) -> F64:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def _rot(w: F64, th: F64) -> F64:
    """Rotations about the unit axis w (3,) by angles th (...) -> (..., 3, 3) (Rodrigues)."""
    k = _skew(w)
    th = np.asarray(th, np.float64)
    s = np.sin(th)[..., None, None]
    c = np.cos(th)[..., None, None]
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)


def _dot(a: F64, b: F64) -> F64:
    return np.einsum("...i,...i->...", a, b)


def _sp1(w: F64, u: F64, v: F64) -> F64:
    """Paden-Kahan subproblem 1: the angle about unit axis w taking u towards v (..., 3)."""
    up = u - _dot(u, w)[..., None] * w
    vp = v - _dot(v, w)[..., None] * w
    return np.arctan2(_dot(w, np.cross(up, vp)), _dot(up, vp))


def pose_matrix(position: F64, rotation_deg: F64) -> F64:
    """A pose from a position and fixed-axis X-Y-Z angles in degrees (``R = Rz Ry Rx``).

    Parameters
    ----------
    position : (3,) float64
        Metres.
    rotation_deg : (3,) float64
        Rotations about the fixed x, y and z axes, applied in this order (the convention of
        ``antpath export``).

    Returns
    -------
    (4, 4) float64
    """
    rx, ry, rz = np.radians(np.asarray(rotation_deg, np.float64))
    ex, ey, ez = np.eye(3)
    out = np.eye(4)
    out[:3, :3] = _rot(ez, rz) @ _rot(ey, ry) @ _rot(ex, rx)
    out[:3, 3] = position
    return out


def invert_pose(t: F64) -> F64:
    """Inverse of rigid poses (..., 4, 4)."""
    t = np.asarray(t, np.float64)
    out = np.zeros_like(t)
    r = np.swapaxes(t[..., :3, :3], -1, -2)
    out[..., :3, :3] = r
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", r, t[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def _rotation_error(rt: F64, rc: F64) -> F64:
    """Axis-angle vector (..., 3) of ``rt @ rc.T`` (base frame)."""
    d = rt @ np.swapaxes(rc, -1, -2)
    v = np.stack([d[..., 2, 1] - d[..., 1, 2], d[..., 0, 2] - d[..., 2, 0],
                  d[..., 1, 0] - d[..., 0, 1]], axis=-1) / 2
    s = np.linalg.norm(v, axis=-1)
    c = (np.trace(d, axis1=-2, axis2=-1) - 1) / 2
    ang = np.arctan2(s, c)
    scale = np.where(s > 1e-12, ang / np.where(s > 1e-12, s, 1.0), 1.0)
    out = v * scale[..., None]
    # near pi the antisymmetric part vanishes: take the axis from the symmetric part
    near = c < -0.99
    if np.any(near):
        dn = d[near]
        m = (dn + np.swapaxes(dn, -1, -2)) / 2 - np.eye(3) * c[near][:, None, None]
        col = np.argmax(np.abs(np.einsum("...ii->...i", m)), axis=-1)
        axis = m[np.arange(len(m)), :, col]
        axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
        sign = np.sign(_dot(axis, v[near]))
        axis *= np.where(sign == 0, 1.0, sign)[:, None]
        out[near] = axis * ang[near][:, None]
    return out


# ----------------------------------------------------------------------------- the solver


@dataclass(frozen=True, eq=False)
class _Home:
    """The chain at the zero configuration, in the base frame (product of exponentials)."""

    w: F64          # (6, 3) joint axes
    p: F64          # (6, 3) a point on each axis (the joint frame's origin)
    m: F64          # (4, 4) flange pose
    c0: F64         # (3,) wrist centre (spherical) or the point of axis 5 nearest axis 4
    p2: F64         # (3,) the point of axis 2 in the plane through c0 normal to axis 2
    p3: F64         # (3,) the point of axis 3 in that plane
    f0: F64         # (3,) the "front" direction (normal to axis 1)
    up_sign: float  # sign of the elbow measure for "up"
    analytic: bool


def _closest_point(points: F64, dirs: F64) -> tuple[F64, float]:
    """Least-squares point of lines (points, unit dirs) and its largest distance to them."""
    a = np.zeros((3, 3))
    b = np.zeros(3)
    for p, w in zip(points, dirs, strict=True):
        proj = np.eye(3) - np.outer(w, w)
        a += proj
        b += proj @ p
    c = np.asarray(np.linalg.lstsq(a, b, rcond=None)[0], np.float64)
    res = max(float(np.linalg.norm(np.cross(c - p, w))) for p, w in zip(points, dirs,
                                                                        strict=True))
    return c, res


@dataclass(frozen=True, eq=False)
class Kinematics:
    """Forward and inverse kinematics of one model with one TCP.

    Parameters
    ----------
    model : RobotModel
        The arm.
    tcp : (4, 4) float64, optional
        The TCP in the flange frame (default: the flange itself).
    thresholds : SingularityThresholds, optional
        Distances from singularities below which a branch is ``singular``.

    Attributes
    ----------
    analytic : bool
        The closed form applies (spherical wrist, axes 2 and 3 parallel); else the numeric
        fallback solves :meth:`inverse`.
    """

    model: RobotModel
    tcp: F64 = field(default_factory=lambda: np.eye(4))
    thresholds: SingularityThresholds = field(default_factory=SingularityThresholds)

    def __post_init__(self) -> None:
        tcp = np.ascontiguousarray(self.tcp, np.float64).reshape(4, 4)
        object.__setattr__(self, "tcp", tcp)
        object.__setattr__(self, "_tcp_inv", invert_pose(tcp))
        object.__setattr__(self, "_home", self._make_home())

    @property
    def analytic(self) -> bool:
        """The closed form solves :meth:`inverse` (spherical wrist, axes 2 and 3 parallel)."""
        return bool(self._home.analytic)  # type: ignore[attr-defined]

    # ------------------------------------------------------------------ forward

    def forward(self, q: F64) -> F64:
        """Poses of every body for many configurations.

        Parameters
        ----------
        q : (N, 6) float64
            Joint angles, radians.

        Returns
        -------
        (N, 7, 4, 4) float64
            Body 0 (the base frame, identity), then each joint's child link frame.
        """
        q = np.asarray(q, np.float64).reshape(-1, N_JOINTS)
        n = len(q)
        out = np.zeros((n, N_JOINTS + 1, 4, 4))
        out[:, :, 3, 3] = 1.0
        out[:, 0, :3, :3] = np.eye(3)
        r = np.broadcast_to(np.eye(3), (n, 3, 3))
        t = np.zeros((n, 3))
        o = self.model.origins
        # Strategy: per joint one batched (N, 3, 3) product for the rotation and one
        # matrix-vector product for the translation; the fixed origin's rotation is
        # folded into the joint's rotation (origin_R @ Rot(axis, q)).
        for j in range(N_JOINTS):
            t = t + np.einsum("nij,j->ni", r, o[j, :3, 3])
            r = r @ (o[j, :3, :3] @ _rot(self.model.axes[j], q[:, j]))
            out[:, j + 1, :3, :3] = r
            out[:, j + 1, :3, 3] = t
        return out

    def tcp_pose(self, q: F64) -> F64:
        """(N, 4, 4) float64: the TCP pose of each configuration (N, 6)."""
        return self.forward(q)[:, -1] @ self.tcp

    def jacobian(self, q: F64) -> F64:
        """Geometric Jacobian of the TCP, (N, 6, 6): rows linear (m/rad) then angular."""
        f = self.forward(q)
        pt = (f[:, -1] @ self.tcp)[:, :3, 3]
        w = np.einsum("njab,jb->nja", f[:, 1:, :3, :3], self.model.axes)
        lin = np.cross(w, pt[:, None, :] - f[:, 1:, :3, 3])
        return np.concatenate([np.swapaxes(lin, 1, 2), np.swapaxes(w, 1, 2)], axis=1)

    # ------------------------------------------------------------------ geometry at home

    def _make_home(self) -> _Home:
        f = self.forward(np.zeros((1, N_JOINTS)))[0]
        w = np.einsum("jab,jb->ja", f[1:, :3, :3], self.model.axes)
        p = f[1:, :3, 3].copy()
        scale = 1.0 + float(np.abs(p).max())
        wrist, res = _closest_point(p[3:], w[3:])
        par23 = float(np.linalg.norm(np.cross(w[1], w[2])))
        analytic = (res < 1e-9 * scale and par23 < 1e-9
                    and float(np.linalg.norm(np.cross(w[3], w[4]))) > 1e-6
                    and float(np.linalg.norm(np.cross(w[4], w[5]))) > 1e-6
                    and float(np.linalg.norm(np.cross(w[0], w[1]))) > 1e-6)
        if not analytic:
            wrist, _ = _closest_point(p[3:5], w[3:5])
        p2 = p[1] + w[1] * float(np.dot(w[1], wrist - p[1]))
        p3 = p[2] + w[2] * float(np.dot(w[2], wrist - p[2]))
        lean = np.cross(w[1], wrist - p[1])
        lean -= w[0] * float(np.dot(w[0], lean))
        if np.linalg.norm(lean) < 1e-9:
            lean = np.cross(w[0], w[1])
        f0 = lean / np.linalg.norm(lean)
        # the elbow's "up": the forearm turned to move the wrist centre to the front
        turn = float(np.dot(f0, np.cross(w[2], wrist - p3)))
        x = p3 + _rot(w[2], np.sign(turn or 1.0) * 0.3) @ (wrist - p3)
        up = float(np.dot(np.cross(p3 - p2, x - p3), w[1]))
        return _Home(w=w, p=p, m=f[-1], c0=wrist, p2=p2, p3=p3, f0=f0,
                     up_sign=1.0 if up >= 0 else -1.0, analytic=analytic)

    # ------------------------------------------------------------------ reach

    def shoulder_reach(self, poses: F64) -> tuple[F64, float]:
        """How far the wrist centre of TCP poses is from the shoulder, and the arm's reach.

        Parameters
        ----------
        poses : (N, 4, 4) float64
            TCP poses in the base frame.

        Returns
        -------
        distance : (N,) float64
            Distance of each pose's wrist centre from the shoulder (the point of axis 2,
            turned by joint 1 towards the wrist centre), metres.
        reach : float
            The most that distance can be: upper arm plus forearm (axis 2 to axis 3 to
            the wrist centre), metres (the least is their difference,
            :meth:`least_reach`).
        """
        h: _Home = self._home  # type: ignore[attr-defined]
        flange = np.asarray(poses, np.float64).reshape(-1, 4, 4) @ self._tcp_inv  # type: ignore[attr-defined]
        c0f = (invert_pose(h.m) @ np.append(h.c0, 1.0))[:3]
        wc = np.einsum("nij,j->ni", flange[:, :3, :3], c0f) + flange[:, :3, 3]
        w0, a0 = h.w[0], h.p[0]

        def cyl(x: F64) -> tuple[F64, F64]:
            r = x - a0
            z = r @ w0
            return np.linalg.norm(r - np.outer(z, w0), axis=1), z

        rw, zw = cyl(wc)
        r2, z2 = cyl(h.p2[None])
        dist = np.hypot(rw - r2[0], zw - z2[0])
        reach = float(np.linalg.norm(h.p3 - h.p2) + np.linalg.norm(h.c0 - h.p3))
        return dist, reach

    def least_reach(self) -> float:
        """The least distance of the wrist centre from the shoulder: |upper arm - forearm|."""
        h: _Home = self._home  # type: ignore[attr-defined]
        return float(abs(np.linalg.norm(h.p3 - h.p2) - np.linalg.norm(h.c0 - h.p3)))

    # ------------------------------------------------------------------ flags

    def flags(self, q: F64) -> B:
        """Branch flags ``front``, ``up``, ``flip`` of configurations (N, 6) -> (N, 3) bool."""
        q = np.asarray(q, np.float64).reshape(-1, N_JOINTS)
        h: _Home = self._home  # type: ignore[attr-defined]
        x = h.p3 + (_rot(h.w[2], q[:, 2]) @ (h.c0 - h.p3))
        s = _dot(np.cross(h.p3 - h.p2, x - h.p3), h.w[1])
        wc = h.p2 + np.einsum("nij,nj->ni", _rot(h.w[1], q[:, 1]), x - h.p2)
        front = _dot(wc - h.p[0], h.f0) > 0
        return np.stack([front, s * h.up_sign > 0, np.sin(q[:, 4]) < 0], axis=1)

    # ------------------------------------------------------------------ inverse

    def inverse(self, poses: F64, *, reference: F64 | None = None) -> IKSolutions:
        """Every IK branch of many TCP poses.

        Parameters
        ----------
        poses : (N, 4, 4) float64
            TCP poses in the base frame.
        reference : (6,) or (N, 6) float64, optional
            Each joint angle is the equivalent (``q + 2 pi k``) within the limits nearest
            this (default: zeros).

        Returns
        -------
        IKSolutions
        """
        poses = np.asarray(poses, np.float64).reshape(-1, 4, 4)
        n = len(poses)
        ref = np.zeros((n, N_JOINTS)) if reference is None else np.broadcast_to(
            np.asarray(reference, np.float64), (n, N_JOINTS))
        flange = poses @ self._tcp_inv  # type: ignore[attr-defined]
        if self.analytic:
            h: _Home = self._home  # type: ignore[attr-defined]
            c0f = (invert_pose(h.m) @ np.append(h.c0, 1.0))[:3]
            # about 10 us of serial work a pose: small batches stay on this thread
            with threads_for(1e4 * n):
                q, exists, within, meas, flags = ik_spherical(
                    np.ascontiguousarray(flange), np.ascontiguousarray(ref, np.float64), h.w,
                    h.p[0], c0f, h.c0, h.p2, h.p3, h.f0, h.up_sign,
                    np.ascontiguousarray(h.m[:3, :3]), self.model.lower, self.model.upper)
            return self._solutions(q, exists, within, meas, flags)
        q, exists, meas = self._numeric(flange, ref)
        return self._finish(q, exists, meas, ref)

    def _reference_inverse(self, poses: F64, *, reference: F64 | None = None) -> IKSolutions:
        """:meth:`inverse` by the numpy closed form (the compiled kernel's reference)."""
        poses = np.asarray(poses, np.float64).reshape(-1, 4, 4)
        ref = np.zeros((len(poses), N_JOINTS)) if reference is None else np.broadcast_to(
            np.asarray(reference, np.float64), (len(poses), N_JOINTS))
        q, exists, meas = self._analytic(poses @ self._tcp_inv, ref)  # type: ignore[attr-defined]
        return self._finish(q, exists, meas, ref)

    def _finish(self, q: F64, exists: B, meas: F64, ref: F64) -> IKSolutions:
        q, within = self._equivalents(q, ref, exists)
        flags = np.zeros(q.shape[:2] + (3,), bool)
        if exists.any():
            flags[exists] = self.flags(q[exists])
        return self._solutions(q, exists, within, meas, flags)

    def _solutions(self, q: F64, exists: B, within: B, meas: F64, flags: B) -> IKSolutions:
        status = np.full(q.shape[:2], UNREACHABLE, np.int8)
        status[exists] = JOINT_LIMIT
        th = self.thresholds
        if self.analytic:
            far = (meas[..., 0] >= th.wrist) & (meas[..., 1] >= th.elbow) & (
                meas[..., 2] >= th.shoulder)
        else:
            far = meas[..., 0] >= th.jacobian
        status[exists & within] = SINGULAR
        status[exists & within & far] = OK
        q[~exists] = np.nan
        flags[~exists] = False
        return IKSolutions(q=q, status=status, flags=flags, measures=meas)

    def _equivalents(self, q: F64, ref: F64, exists: B) -> tuple[F64, B]:
        """Each angle's equivalent within the limits nearest ``ref`` (and: all six found)."""
        lo, hi = self.model.lower, self.model.upper
        eps = 1e-12
        k = np.arange(-2, 3) * _TWO_PI
        # Strategy: five candidates per angle, the ones inside the limits (a hair of
        # rounding allowed, then clipped) scored by their distance to the reference.
        cand = np.nan_to_num(q)[..., None] + k
        inside = (cand >= lo[:, None] - eps) & (cand <= hi[:, None] + eps)
        cost = np.where(inside, np.abs(cand - ref[:, None, :, None]), np.inf)
        pick = np.argmin(cost, axis=-1)
        best = np.take_along_axis(cand, pick[..., None], axis=-1)[..., 0]
        found = np.take_along_axis(inside, pick[..., None], axis=-1)[..., 0]
        out = np.where(found, np.clip(best, lo, hi), q)
        return out, found.all(axis=-1) & exists

    def _analytic(self, flange: F64, ref: F64) -> tuple[F64, B, F64]:
        h: _Home = self._home  # type: ignore[attr-defined]
        n = len(flange)
        w1, w2, w3, w4, w5, w6 = h.w
        p1 = h.p[0]
        c0_f = invert_pose(h.m) @ np.append(h.c0, 1.0)
        c = flange[:, :3, :3] @ c0_f[:3] + flange[:, :3, 3]          # (N, 3) wrist centres
        # Strategy: each subproblem solved for all poses at once, its two roots stacked on
        # a new axis (shoulder, then elbow, then wrist), giving (N, 2, 2, 2) branches.
        v = c - p1
        a12 = float(np.dot(w1, w2))
        aa = _dot(v, w2) - a12 * _dot(v, w1)
        bb = _dot(v, np.cross(w1, w2))
        cc = a12 * _dot(v, w1)
        d = float(np.dot(w2, h.c0 - p1))
        rho = np.hypot(aa, bb)
        phi = np.arctan2(bb, aa)
        ratio = np.where(rho > 1e-12, (d - cc) / np.where(rho > 1e-12, rho, 1.0), 0.0)
        ok1 = np.abs(ratio) <= 1.0 + 1e-12
        ac = np.arccos(np.clip(ratio, -1.0, 1.0))
        q1 = np.stack([phi + ac, phi - ac], axis=1)                   # (N, 2)
        q1 = np.where(rho[:, None] > 1e-12, q1, ref[:, :1])
        r1t = np.swapaxes(_rot(w1, q1), -1, -2)
        wc = p1 + np.einsum("nsij,nj->nsi", r1t, v)                   # (N, 2, 3) with q1 = 0
        front0 = _dot(wc[:, 0] - p1, h.f0) > 0
        swap = ~front0 & (_dot(wc[:, 1] - p1, h.f0) > 0)
        q1 = np.where(swap[:, None], q1[:, ::-1], q1)
        wc = np.where(swap[:, None, None], wc[:, ::-1], wc)
        # elbow: the distance from axis 2 to the wrist centre fixes joint 3
        u = h.c0 - h.p3
        vv = h.p2 - h.p3
        nu, nv = float(np.linalg.norm(u)), float(np.linalg.norm(vv))
        delta2 = _dot(wc - h.p2, wc - h.p2)                           # (N, 2)
        th0 = math.atan2(float(np.dot(w3, np.cross(u, vv))), float(np.dot(u, vv)))
        cosd = (nu * nu + nv * nv - delta2) / max(2 * nu * nv, 1e-300)
        ok3 = np.abs(cosd) <= 1.0 + 1e-12
        acd = np.arccos(np.clip(cosd, -1.0, 1.0))
        q3 = np.stack([th0 - acd, th0 + acd], axis=2)                 # (N, 2, 2)
        x = h.p3 + np.einsum("nseij,j->nsei", _rot(w3, q3), u)        # wrist centre, q1=q2=0
        s = _dot(np.cross(h.p3 - h.p2, x - h.p3), w2) * h.up_sign
        swap3 = (s[..., 0] <= 0) & (s[..., 1] > 0)
        q3 = np.where(swap3[..., None], q3[..., ::-1], q3)
        x = np.where(swap3[..., None, None], x[..., ::-1, :], x)
        elbow = np.abs(np.linalg.norm(np.cross(h.p3 - h.p2, x - h.p3), axis=-1)) / max(
            nv, 1e-300) / np.maximum(np.linalg.norm(x - h.p3, axis=-1), 1e-300)
        wce = np.broadcast_to(wc[:, :, None, :], x.shape)
        q2 = _sp1(w2, x - h.p2, wce - h.p2)                            # (N, 2, 2)
        # wrist: the remaining rotation G = R123^T R_flange R_M^T
        r123 = _rot(w1, q1)[:, :, None] @ _rot(w2, q2) @ _rot(w3, q3)  # (N, 2, 2, 3, 3)
        g = (np.swapaxes(r123, -1, -2) @ flange[:, None, None, :3, :3]) @ h.m[:3, :3].T
        gq = np.einsum("nseij,j->nsei", g, w6)                        # G w6
        a45 = float(np.dot(w4, w5))
        den = a45 * a45 - 1.0
        al = (a45 * float(np.dot(w5, w6)) - _dot(gq, w4)) / den
        be = (a45 * _dot(gq, w4) - float(np.dot(w5, w6))) / den
        cr = np.cross(w4, w5)
        gam2 = (1.0 - al * al - be * be - 2 * al * be * a45) / float(np.dot(cr, cr))
        ok5 = gam2 >= -1e-9
        gam = np.sqrt(np.maximum(gam2, 0.0))
        z = (al[..., None, None] * w4 + be[..., None, None] * w5
             + np.stack([gam, -gam], axis=-1)[..., None] * cr)        # (N, 2, 2, 2, 3)
        q5 = _sp1(w5, np.broadcast_to(w6, z.shape), z)
        gq2 = np.broadcast_to(gq[..., None, :], z.shape)
        q4 = _sp1(w4, z, gq2)
        swap5 = (np.sin(q5[..., 0]) < 0) & (np.sin(q5[..., 1]) >= 0)
        q4 = np.where(swap5[..., None], q4[..., ::-1], q4)
        q5 = np.where(swap5[..., None], q5[..., ::-1], q5)
        e = np.eye(3)[int(np.argmin(np.abs(w6)))]
        a6 = np.cross(w6, e)
        a6 /= np.linalg.norm(a6)
        r45 = _rot(w4, q4) @ _rot(w5, q5)
        b6 = np.einsum("...ji,...jk,k->...i", r45, g[..., None, :, :], a6)
        q6 = _sp1(w6, np.broadcast_to(a6, b6.shape), b6)
        wrist = np.linalg.norm(np.cross(w4, gq), axis=-1)             # (N, 2, 2)
        shoulder = np.linalg.norm(np.cross(v, w1), axis=-1)           # (N,)
        shape = (n, 2, 2, 2)
        q = np.stack([np.broadcast_to(q1[:, :, None, None], shape),
                      np.broadcast_to(q2[..., None], shape),
                      np.broadcast_to(q3[..., None], shape), q4, q5, q6], axis=-1)
        exists = (np.broadcast_to(ok1[:, None, None, None], shape)
                  & np.broadcast_to(ok3[:, :, None, None], shape) & np.broadcast_to(ok5[..., None],
                                                                              shape))
        meas = np.stack([np.broadcast_to(wrist[..., None], shape),
                         np.broadcast_to(elbow[..., None], shape),
                         np.broadcast_to(shoulder[:, None, None, None], shape)], axis=-1)
        return (q.reshape(n, N_BRANCHES, N_JOINTS).copy(), exists.reshape(n, N_BRANCHES),
                meas.reshape(n, N_BRANCHES, 3).copy())

    def _numeric(self, flange: F64, ref: F64, *, iters: int = 80,
                 tol: float = 1e-12) -> tuple[F64, B, F64]:
        """Damped least squares from 32 fixed seeds; solutions sorted into slots by flags."""
        n = len(flange)
        lo, hi = self.model.lower, self.model.upper
        mid = (lo + hi) / 2
        grid = np.array([[a, b, c, d] for a in (-math.pi / 2, 0.0, math.pi / 2, math.pi)
                         for b in (-0.5, 0.5) for c in (-1.0, 1.0) for d in (-1.0, 1.0)])
        seeds = np.tile(mid, (len(grid), 1))
        seeds[:, 0], seeds[:, 1], seeds[:, 2], seeds[:, 4] = grid.T
        k = len(seeds)
        q = np.tile(seeds, (n, 1))                                    # (N*K, 6)
        target = np.repeat(flange @ self.tcp, k, axis=0)
        # Strategy: all poses x seeds iterate together; the damping shrinks as the error
        # does, so the last steps are Gauss-Newton (quadratic convergence to ~1e-15).
        for _ in range(iters):
            cur = self.tcp_pose(q)
            err = np.concatenate([target[:, :3, 3] - cur[:, :3, 3],
                                  _rotation_error(target[:, :3, :3], cur[:, :3, :3])], axis=1)
            size = np.linalg.norm(err, axis=1)
            if size.max() < tol:
                break
            j = self.jacobian(q)
            lam = np.minimum(size, 1e-2)[:, None, None] ** 2
            jjt = j @ np.swapaxes(j, 1, 2) + lam * np.eye(6)
            step = np.einsum("nji,nj->ni", j, np.linalg.solve(jjt, err[..., None])[..., 0])
            q = q + step
        cur = self.tcp_pose(q)
        err = np.linalg.norm(np.concatenate([
            target[:, :3, 3] - cur[:, :3, 3],
            _rotation_error(target[:, :3, :3], cur[:, :3, :3])], axis=1), axis=1)
        conv = (err < 1e-10).reshape(n, k)
        q = np.arctan2(np.sin(q), np.cos(q)).reshape(n, k, N_JOINTS)
        fl = self.flags(q.reshape(-1, N_JOINTS)).reshape(n, k, 3)
        slot = 4 * (~fl[..., 0]) + 2 * (~fl[..., 1]) + fl[..., 2]
        sv = np.linalg.svd(self.jacobian(q.reshape(-1, N_JOINTS)), compute_uv=False)
        smin = sv[:, -1].reshape(n, k)
        out = np.full((n, N_BRANCHES, N_JOINTS), np.nan)
        exists = np.zeros((n, N_BRANCHES), bool)
        meas = np.zeros((n, N_BRANCHES, 3))
        dist = np.linalg.norm(q - ref[:, None, :], axis=2)
        for b in range(N_BRANCHES):
            cand = conv & (slot == b)
            score = np.where(cand, dist, np.inf)
            pick = np.argmin(score, axis=1)
            has = cand.any(axis=1)
            rows = np.flatnonzero(has)
            out[rows, b] = q[rows, pick[rows]]
            exists[rows, b] = True
            meas[rows, b] = smin[rows, pick[rows], None]
        return out, exists, meas
