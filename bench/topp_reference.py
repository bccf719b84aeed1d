"""An independent time-optimal parametrization: numerical integration in the phase plane.

The classic method (Bobrow, Dubowsky and Gibson 1985; Pfeiffer and Johanni 1987), written
out here so that toppra's answer (``service/execution/robot_timing.py``) is checked by a
different algorithm on the same sampled joint path: ``x = sd^2`` on the samples, bounded by
the velocity limits' curve, then a forward pass at the largest feasible acceleration and a
backward pass at the largest feasible deceleration (the joints' acceleration limits
``|q' sdd + q'' sd^2| <= a``), at rest at every stop.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def _u_bounds(dq: NDArray[np.float64], ddq: NDArray[np.float64], x: float,
              acc: NDArray[np.float64]) -> tuple[float, float]:
    """Smallest and largest path acceleration ``sdd`` at one sample, ``x = sd^2``."""
    lo, hi = -np.inf, np.inf
    for j in range(len(acc)):
        if abs(dq[j]) < 1e-12:
            continue
        a = (acc[j] - ddq[j] * x) / dq[j]
        b = (-acc[j] - ddq[j] * x) / dq[j]
        lo, hi = max(lo, min(a, b)), min(hi, max(a, b))
    return lo, hi


def cycle_time(s: NDArray[np.float64], q: NDArray[np.float64], breaks: NDArray[np.int64], *,
               velocity: NDArray[np.float64], acceleration: NDArray[np.float64],
               tcp_speed: float | None = None) -> float:
    """Seconds of the fastest motion along ``q(s)`` stopping at the samples ``breaks``.

    Parameters
    ----------
    s : (M,) float64
        The path parameter (the TCP's arc length).
    q : (M, 6) float64
        Joints at each sample.
    breaks : (S,) int64
        Samples where the motion stops (the first and last included).
    velocity, acceleration : (6,) float64
    tcp_speed : float, optional
        ``sd <= tcp_speed``.
    """
    total = 0.0
    for a, b in zip(breaks[:-1], breaks[1:], strict=True):
        ss, qq = s[a:b + 1], q[a:b + 1]
        # Strategy: the path as a cubic spline through the samples (scipy's, not-a-knot: the
        # same curve a spline path through them is), its derivatives on a fine uniform grid
        from scipy.interpolate import CubicSpline

        spline = CubicSpline(ss, qq, axis=0)
        grid = np.linspace(ss[0], ss[-1], max(8 * len(ss), 50))
        ds = grid[1] - grid[0]
        dq = spline(grid, 1)
        ddq = spline(grid, 2)
        with np.errstate(divide="ignore"):
            xmax = np.min((velocity[None, :] / np.abs(dq)) ** 2, axis=1)
        if tcp_speed is not None:
            xmax = np.minimum(xmax, tcp_speed ** 2)
        x = xmax.copy()
        x[0] = x[-1] = 0.0
        for k in range(len(x) - 1):            # forward: accelerate as hard as allowed
            _, hi = _u_bounds(dq[k], ddq[k], x[k], acceleration)
            x[k + 1] = min(x[k + 1], max(x[k] + 2 * ds * hi, 0.0))
        for k in range(len(x) - 1, 0, -1):     # backward: decelerate as hard as allowed
            lo, _ = _u_bounds(dq[k], ddq[k], x[k], acceleration)
            x[k - 1] = min(x[k - 1], max(x[k] - 2 * ds * lo, 0.0))
        v = np.sqrt(np.maximum(x, 0.0))
        total += float(np.sum(2 * ds / np.maximum(v[:-1] + v[1:], 1e-12)))
    return total
