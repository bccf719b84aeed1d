"""The closed-form inverse kinematics of :mod:`.kinematics` as one numba kernel.

Same algorithm and branch order as ``Kinematics._analytic`` (kept as the readable
reference and tested against it); this kernel runs it pose by pose in compiled code, with
the joint equivalents and the branch flags, so a pose costs about a microsecond.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numpy.typing import NDArray

F64 = NDArray[np.float64]


@nb.njit(cache=True, inline="always")
def _dot(a: F64, b: F64) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@nb.njit(cache=True, inline="always")
def _cross(a: F64, b: F64, out: F64) -> None:
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@nb.njit(cache=True, inline="always")
def _mv(a: F64, x: F64, out: F64) -> F64:
    """Matrix (3, 3) times vector: ``out = a @ x``."""
    for i in range(3):
        out[i] = a[i, 0] * x[0] + a[i, 1] * x[1] + a[i, 2] * x[2]
    return out


@nb.njit(cache=True, inline="always")
def _mtv(a: F64, x: F64, out: F64) -> F64:
    """a.T (3, 3) @ x (3,)."""
    for i in range(3):
        out[i] = a[0, i] * x[0] + a[1, i] * x[1] + a[2, i] * x[2]
    return out


@nb.njit(cache=True, inline="always")
def _mm(a: F64, b: F64, out: F64) -> F64:
    """Matrix product: ``out = a @ b`` (3, 3)."""
    for i in range(3):
        for j in range(3):
            out[i, j] = a[i, 0] * b[0, j] + a[i, 1] * b[1, j] + a[i, 2] * b[2, j]
    return out


@nb.njit(cache=True, inline="always")
def _mtm(a: F64, b: F64, out: F64) -> F64:
    """a.T (3, 3) @ b (3, 3)."""
    for i in range(3):
        for j in range(3):
            out[i, j] = a[0, i] * b[0, j] + a[1, i] * b[1, j] + a[2, i] * b[2, j]
    return out


@nb.njit(cache=True)
def _rot(w: F64, th: float, out: F64) -> None:
    """Rodrigues: rotation about unit w by th into out (3, 3)."""
    s, c = math.sin(th), math.cos(th)
    v = 1.0 - c
    x, y, z = w[0], w[1], w[2]
    out[0, 0] = c + x * x * v
    out[0, 1] = x * y * v - z * s
    out[0, 2] = x * z * v + y * s
    out[1, 0] = y * x * v + z * s
    out[1, 1] = c + y * y * v
    out[1, 2] = y * z * v - x * s
    out[2, 0] = z * x * v - y * s
    out[2, 1] = z * y * v + x * s
    out[2, 2] = c + z * z * v


@nb.njit(cache=True)
def _sp1(w: F64, u: F64, v: F64) -> float:
    """Angle about unit w taking u towards v (Paden-Kahan subproblem 1)."""
    du, dv = _dot(u, w), _dot(v, w)
    ux, uy, uz = u[0] - du * w[0], u[1] - du * w[1], u[2] - du * w[2]
    vx, vy, vz = v[0] - dv * w[0], v[1] - dv * w[1], v[2] - dv * w[2]
    cx, cy, cz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    return math.atan2(w[0] * cx + w[1] * cy + w[2] * cz, ux * vx + uy * vy + uz * vz)


@nb.njit(cache=True, inline="always")
def _sub(a: F64, b: F64, out: F64) -> F64:
    out[0] = a[0] - b[0]
    out[1] = a[1] - b[1]
    out[2] = a[2] - b[2]
    return out


@nb.njit(cache=True, parallel=True)
def ik_spherical(flange: F64, ref: F64, w: F64, p1: F64, c0f: F64, c0: F64, p2: F64,
                 p3: F64, f0: F64, up_sign: float, mr: F64, lo: F64, hi: F64,
                 ) -> tuple[F64, NDArray[np.bool_], NDArray[np.bool_], F64, NDArray[np.bool_]]:
    """All 8 branches of N flange poses (N, 4, 4); see ``Kinematics._analytic``.

    Returns ``q (N, 8, 6)`` (joint equivalents nearest ``ref`` within the limits applied),
    ``exists (N, 8)``, ``within (N, 8)`` (every angle has an equivalent within the limits),
    ``measures (N, 8, 3)`` and ``flags (N, 8, 3)``.
    """
    n = flange.shape[0]
    q = np.full((n, 8, 6), np.nan)
    exists = np.zeros((n, 8), np.bool_)
    within = np.zeros((n, 8), np.bool_)
    meas = np.zeros((n, 8, 3))
    flags = np.zeros((n, 8, 3), np.bool_)
    w1, w2, w3, w4, w5, w6 = w[0], w[1], w[2], w[3], w[4], w[5]
    a12 = _dot(w1, w2)
    w12 = np.empty(3)
    _cross(w1, w2, w12)
    d = _dot(w2, c0 - p1)
    u = c0 - p3
    vv = p2 - p3
    nu = math.sqrt(_dot(u, u))
    nv = math.sqrt(_dot(vv, vv))
    cuv = np.empty(3)
    _cross(u, vv, cuv)
    th0 = math.atan2(_dot(w3, cuv), _dot(u, vv))
    a45 = _dot(w4, w5)
    den = a45 * a45 - 1.0
    cr45 = np.empty(3)
    _cross(w4, w5, cr45)
    ncr = _dot(cr45, cr45)
    a56 = _dot(w5, w6)
    k = 0
    for i in range(3):
        if abs(w6[i]) < abs(w6[k]):
            k = i
    e = np.zeros(3)
    e[k] = 1.0
    a6 = np.empty(3)
    _cross(w6, e, a6)
    a6 /= math.sqrt(_dot(a6, a6))
    two_pi = 2.0 * math.pi
    p32 = p3 - p2
    mrt = np.ascontiguousarray(mr.T)
    for i in nb.prange(n):
        r = np.ascontiguousarray(flange[i, :3, :3])
        tmp = np.empty(3)
        t1 = np.empty(3)
        t2 = np.empty(3)
        c = _mv(r, c0f, np.empty(3)) + flange[i, :3, 3]
        v = c - p1
        _cross(v, w1, tmp)
        shoulder = math.sqrt(_dot(tmp, tmp))
        v1 = _dot(v, w1)
        aa = _dot(v, w2) - a12 * v1
        bb = _dot(v, w12)
        cc = a12 * v1
        rho = math.hypot(aa, bb)
        phi = math.atan2(bb, aa)
        ratio = (d - cc) / rho if rho > 1e-12 else 0.0
        if abs(ratio) > 1.0 + 1e-12:
            continue
        ac = math.acos(min(max(ratio, -1.0), 1.0))
        q1s = np.array([phi + ac, phi - ac])
        if rho <= 1e-12:
            q1s[0] = ref[i, 0]
            q1s[1] = ref[i, 0]
        r1 = np.empty((3, 3))
        wcs = np.empty((2, 3))
        for s in range(2):
            _rot(w1, q1s[s], r1)
            wcs[s] = p1 + _mtv(r1, v, t1)
        if _dot(_sub(wcs[0], p1, t1), f0) <= 0 and _dot(_sub(wcs[1], p1, t2), f0) > 0:
            q1s[0], q1s[1] = q1s[1], q1s[0]
            t0 = wcs[0].copy()
            wcs[0] = wcs[1]
            wcs[1] = t0
        r2 = np.empty((3, 3))
        r3 = np.empty((3, 3))
        r4 = np.empty((3, 3))
        r5 = np.empty((3, 3))
        z = np.empty(3)
        r12 = np.empty((3, 3))
        rr = np.empty((3, 3))
        g0 = np.empty((3, 3))
        g = np.empty((3, 3))
        gq = np.empty(3)
        r45 = np.empty((3, 3))
        ga6 = np.empty(3)
        b6 = np.empty(3)
        dx = np.empty(3)
        xw = np.empty(3)
        ww = np.empty(3)
        for s in range(2):
            wc = wcs[s]
            front = _dot(_sub(wc, p1, t1), f0) > 0
            dw = _sub(wc, p2, t2)
            cosd = (nu * nu + nv * nv - _dot(dw, dw)) / max(2 * nu * nv, 1e-300)
            if abs(cosd) > 1.0 + 1e-12:
                continue
            acd = math.acos(min(max(cosd, -1.0), 1.0))
            q3s = np.array([th0 - acd, th0 + acd])
            xs = np.empty((2, 3))
            sg = np.empty(2)
            for el in range(2):
                _rot(w3, q3s[el], r3)
                xs[el] = p3 + _mv(r3, u, t1)
                _cross(p32, _sub(xs[el], p3, t2), tmp)
                sg[el] = _dot(tmp, w2) * up_sign
            if sg[0] <= 0 and sg[1] > 0:
                q3s[0], q3s[1] = q3s[1], q3s[0]
                t0 = xs[0].copy()
                xs[0] = xs[1]
                xs[1] = t0
                sg[0], sg[1] = sg[1], sg[0]
            for el in range(2):
                x = xs[el]
                _sub(x, p3, dx)
                _cross(p32, dx, tmp)
                elbow = math.sqrt(_dot(tmp, tmp)) / max(nv, 1e-300) / max(
                    math.sqrt(_dot(dx, dx)), 1e-300)
                q2 = _sp1(w2, _sub(x, p2, xw), _sub(wc, p2, ww))
                _rot(w1, q1s[s], r1)
                _rot(w2, q2, r2)
                _rot(w3, q3s[el], r3)
                _mm(_mm(r1, r2, r12), r3, rr)
                _mm(_mtm(rr, r, g0), mrt, g)
                _mv(g, w6, gq)
                al = (a45 * a56 - _dot(gq, w4)) / den
                be = (a45 * _dot(gq, w4) - a56) / den
                gam2 = (1.0 - al * al - be * be - 2 * al * be * a45) / ncr
                if gam2 < -1e-9:
                    continue
                gam = math.sqrt(max(gam2, 0.0))
                _cross(w4, gq, tmp)
                wrist = math.sqrt(_dot(tmp, tmp))
                q45 = np.empty((2, 2))
                for kk in range(2):
                    sgn = 1.0 if kk == 0 else -1.0
                    for j in range(3):
                        z[j] = al * w4[j] + be * w5[j] + sgn * gam * cr45[j]
                    q45[kk, 1] = _sp1(w5, w6, z)
                    q45[kk, 0] = _sp1(w4, z, gq)
                if math.sin(q45[0, 1]) < 0 and math.sin(q45[1, 1]) >= 0:
                    q45[0, 0], q45[1, 0] = q45[1, 0], q45[0, 0]
                    q45[0, 1], q45[1, 1] = q45[1, 1], q45[0, 1]
                for kk in range(2):
                    _rot(w4, q45[kk, 0], r4)
                    _rot(w5, q45[kk, 1], r5)
                    _mtv(_mm(r4, r5, r45), _mv(g, a6, ga6), b6)
                    q6 = _sp1(w6, a6, b6)
                    b = 4 * s + 2 * el + kk
                    raw = (q1s[s], q2, q3s[el], q45[kk, 0], q45[kk, 1], q6)
                    ok = True
                    for j in range(6):
                        pick = raw[j]
                        found = False
                        cost = math.inf
                        for m in range(-2, 3):
                            cand = raw[j] + m * two_pi
                            if cand >= lo[j] - 1e-12 and cand <= hi[j] + 1e-12:
                                dist = abs(cand - ref[i, j])
                                if dist < cost:
                                    cost = dist
                                    pick = min(max(cand, lo[j]), hi[j])
                                    found = True
                        q[i, b, j] = pick
                        ok = ok and found
                    exists[i, b] = True
                    within[i, b] = ok
                    meas[i, b, 0] = wrist
                    meas[i, b, 1] = elbow
                    meas[i, b, 2] = shoulder
                    flags[i, b, 0] = front
                    flags[i, b, 1] = sg[el] > 0
                    flags[i, b, 2] = math.sin(q45[kk, 1]) < 0
    return q, exists, within, meas, flags
