"""Primitive kernels: exact, convex, 1-Lipschitz clearance functions of tool x primitive.

``prim_g(code, prm, x, y, z)`` is the signed clearance of the tool centred at ``(x, y, z)``
against one primitive (box, ball or cylinder, grown by a sphere or box tool); ``<= 0`` means
touching. :func:`prim_hits` minimises it along segments (golden section, with a Lipschitz
bound over the final bracket).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numpy.typing import NDArray

# primitive codes of prim_g (tool x obstacle); prm layouts in parts.primitive
BOX, BALL, CYL, BALL_BOXTOOL, CYL_BOXTOOL = 0, 1, 2, 3, 4
# the exact distance of a box tool to a cylinder (for the certificate's clearances; the grid
# uses the cheaper lower bound CYL_BOXTOOL): cylinder + box is (disk + rectangle) x interval
CYL_BOXTOOL_EXACT = 5


@nb.njit(cache=True)
def prim_g(code: int, prm: NDArray[np.float64], x: float, y: float, z: float) -> float:
    """Margin of primitive ``code`` (parameters ``prm``) at ``(x, y, z)``: <= 0 touching."""
    if code == BOX:
        # box [lo, hi] (already grown by a box tool) signed distance minus r
        qx = abs(x - (prm[0] + prm[3]) / 2) - (prm[3] - prm[0]) / 2
        qy = abs(y - (prm[1] + prm[4]) / 2) - (prm[4] - prm[1]) / 2
        qz = abs(z - (prm[2] + prm[5]) / 2) - (prm[5] - prm[2]) / 2
        ox, oy, oz = max(qx, 0.0), max(qy, 0.0), max(qz, 0.0)
        return (math.sqrt(ox * ox + oy * oy + oz * oz) + min(max(qx, max(qy, qz)), 0.0)
                - prm[6])
    if code == BALL:
        dx, dy, dz = x - prm[0], y - prm[1], z - prm[2]
        return math.sqrt(dx * dx + dy * dy + dz * dz) - prm[3] - prm[4]
    q = (x - prm[0], y - prm[1], z - prm[2])
    k = int(prm[6])
    r0, r1 = (k + 1) % 3, (k + 2) % 3
    if r0 > r1:
        r0, r1 = r1, r0
    if code == CYL:
        d0 = math.hypot(q[r0], q[r1]) - prm[3]
        d1 = abs(q[k]) - prm[4] / 2
        o0, o1 = max(d0, 0.0), max(d1, 0.0)
        return math.sqrt(o0 * o0 + o1 * o1) + min(max(d0, d1), 0.0) - prm[5]
    h = (prm[7], prm[8], prm[9])
    if code == BALL_BOXTOOL:
        ox = max(abs(q[0]) - h[0], 0.0)
        oy = max(abs(q[1]) - h[1], 0.0)
        oz = max(abs(q[2]) - h[2], 0.0)
        return math.sqrt(ox * ox + oy * oy + oz * oz) - prm[3]
    axial = abs(q[k]) - prm[4] / 2 - h[k]
    radial = math.hypot(max(abs(q[r0]) - h[r0], 0.0), max(abs(q[r1]) - h[r1], 0.0)) - prm[3]
    if code == CYL_BOXTOOL_EXACT:
        oa, orad = max(axial, 0.0), max(radial, 0.0)
        return math.sqrt(oa * oa + orad * orad) + min(max(axial, radial), 0.0)
    # CYL_BOXTOOL
    return max(axial, radial)


@nb.njit(cache=True, parallel=True)
def prim_margin(code: int, prm: NDArray[np.float64], p: NDArray[np.float64]) -> NDArray[
        np.float64]:
    """:func:`prim_g` at every row of ``p (M, 3)``; ``(M,) float64``."""
    out = np.empty(p.shape[0])
    for i in nb.prange(p.shape[0]):
        out[i] = prim_g(code, prm, p[i, 0], p[i, 1], p[i, 2])
    return out


@nb.njit(cache=True)
def _prim_at(code: int, prm: NDArray[np.float64], a: NDArray[np.float64],
             d: NDArray[np.float64], t: float) -> float:
    return prim_g(code, prm, a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2])


@nb.njit(cache=True, parallel=True)
def prim_hits(code: int, prm: NDArray[np.float64], a: NDArray[np.float64],
              b: NDArray[np.float64], tol: float) -> NDArray[np.bool_]:
    """Whether each segment ``a[i] -> b[i]`` comes within ``tol`` of the primitive."""
    m = a.shape[0]
    out = np.empty(m, np.bool_)
    phi = (math.sqrt(5.0) - 1) / 2
    for i in nb.prange(m):
        pa = a[i]
        d = b[i] - pa
        length = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        lo, hi = 0.0, 1.0
        x1 = hi - phi * (hi - lo)
        x2 = lo + phi * (hi - lo)
        f1 = _prim_at(code, prm, pa, d, x1)
        f2 = _prim_at(code, prm, pa, d, x2)
        flo = _prim_at(code, prm, pa, d, 0.0)
        fhi = prim_g(code, prm, b[i, 0], b[i, 1], b[i, 2])
        best = min(min(f1, f2), min(flo, fhi))
        for _ in range(64):
            if f1 < f2:
                hi, fhi = x2, f2
                x2, f2 = x1, f1
                x1 = hi - phi * (hi - lo)
                f1 = _prim_at(code, prm, pa, d, x1)
            else:
                lo, flo = x1, f1
                x1, f1 = x2, f2
                x2 = lo + phi * (hi - lo)
                f2 = _prim_at(code, prm, pa, d, x2)
            best = min(best, min(f1, f2))
            # early exits that cannot change the verdict: touching (best only decreases),
            # or the Lipschitz bound over the bracket (which keeps a minimiser) clears tol
            if best <= tol or min(flo, fhi) - length * (hi - lo) > tol:
                break
        ends = min(_prim_at(code, prm, pa, d, lo), _prim_at(code, prm, pa, d, hi))
        lower = ends - length * (hi - lo)
        out[i] = best <= tol or lower <= tol
    return out
