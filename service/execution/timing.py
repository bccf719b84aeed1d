"""Cycle time without a robot: a trapezoidal speed profile of the tool along the path.

Pure functions (numpy only). The tool moves along the path's polyline with a path speed of
at most ``speed`` and an acceleration of at most ``acceleration`` (scene units per second
and per second squared). It stops at every vertex that is not blended: the targets, the
ends, and every corner where no blend fits (:func:`blended`); between two stops it runs
one trapezoidal profile (accelerate, cruise, decelerate; a triangle when the run is too
short to reach ``speed``) over the run's whole length, taking the blended corners inside
the run at the profile's speed (the controller rounds them within their blend distance;
the rounding's own slow-down is not modelled). This is what the result's ``timing``
reports and what the programs' per-move speeds come from.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["Timing", "blended", "rest_to_rest_seconds", "trapezoid_times"]


@dataclass(frozen=True)
class Timing:
    """The timed motion of a path.

    Attributes
    ----------
    cycle_time_s : float
        Seconds from the first vertex to the last.
    segment_times_s : (P-1,) float64
        Seconds of each segment.
    stops : (S,) int64
        0-based vertices where the tool stops (the first and the last included).
    peak_speed : (P-1,) float64
        The highest speed of the run each segment belongs to (scene units per second): what
        a controller is programmed to move that segment at.
    """

    cycle_time_s: float
    segment_times_s: NDArray[np.float64]
    stops: NDArray[np.int64]
    peak_speed: NDArray[np.float64]

    def to_doc(self) -> dict[str, object]:
        """``{cycle_time_s, segment_times_s, stops}`` (the result's ``timing``)."""
        return {"cycle_time_s": float(self.cycle_time_s),
                "segment_times_s": [float(t) for t in self.segment_times_s],
                "stops": [int(s) for s in self.stops]}


def blended(xyz: NDArray[np.float64], clearance: NDArray[np.float64], targets: NDArray[np.bool_],
            *, margin: float, minimum: float) -> NDArray[np.bool_]:
    """True at the corners a controller may round: a blend of at least ``minimum`` fits.

    The safe blend of a corner is the certified clearance beyond the safety margin, at most
    half of either adjacent segment (docs/programs.md); targets, the ends and corners of
    unknown clearance are never blended.

    Parameters
    ----------
    xyz : (P, 3) float64
    clearance : (P,) float64
        Certified clearance of the tool at each vertex (NaN: unknown).
    targets : (P,) bool
    margin, minimum : float
        Scene units.
    """
    p = np.asarray(xyz, np.float64).reshape(-1, 3)
    n = len(p)
    out = np.zeros(n, bool)
    if n < 3:
        return out
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    room = np.minimum(np.asarray(clearance, np.float64)[1:-1] - margin,
                      np.minimum(seg[:-1], seg[1:]) / 2)
    out[1:-1] = np.isfinite(room) & (room >= minimum) & ~np.asarray(targets, bool)[1:-1]
    return out


def rest_to_rest_seconds(d: NDArray[np.float64], v: float, a: float) -> NDArray[np.float64]:
    """Seconds to move each distance ``d`` (>= 0) from rest to rest.

    At most speed ``v`` and acceleration ``a`` (a triangle profile where ``d`` is too short
    to reach ``v``); zero for an unbounded speed.
    """
    d = np.asarray(d, np.float64)
    if not math.isfinite(v):
        return np.zeros_like(d)
    return np.where(d >= v * v / a, d / v + v / a, 2.0 * np.sqrt(d / a))


def trapezoid_times(xyz: NDArray[np.float64], stops: NDArray[np.bool_], *, speed: float,
                    acceleration: float) -> Timing:
    """The segment times of a trapezoidal profile between consecutive stops.

    Parameters
    ----------
    xyz : (P, 3) float64
        The path's vertices.
    stops : (P,) bool
        Where the tool stops (the first and last vertex always do).
    speed, acceleration : float
        Limits, ``> 0``.

    Returns
    -------
    Timing
    """
    p = np.asarray(xyz, np.float64).reshape(-1, 3)
    n = len(p)
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    stop = np.asarray(stops, bool).copy()
    if n:
        stop[0] = stop[-1] = True
    at = np.flatnonzero(stop)
    times = np.zeros(max(n - 1, 0))
    peak = np.zeros(max(n - 1, 0))
    v, a = float(speed), float(acceleration)
    for s, e in zip(at[:-1], at[1:], strict=True):
        run = seg[s:e]
        total = float(run.sum())
        if total <= 0.0:
            continue
        # Strategy: the arrival time at every vertex of the run from the profile's inverse
        d_acc = v * v / (2 * a)
        top = v if 2 * d_acc <= total else math.sqrt(a * total)
        d_up = top * top / (2 * a)
        t_up = top / a
        t_cruise = (total - 2 * d_up) / top
        s_at = np.concatenate([[0.0], np.cumsum(run)])
        s_at[-1] = total

        def t_of(x: NDArray[np.float64], top: float = top, d_up: float = d_up,
                 t_up: float = t_up, t_cruise: float = t_cruise,
                 total: float = total) -> NDArray[np.float64]:
            up = np.sqrt(2 * np.clip(x, 0, None) / a)
            cruise = t_up + (x - d_up) / top
            rest = np.clip(total - x, 0, None)
            down = 2 * t_up + t_cruise - np.sqrt(2 * rest / a)
            return np.where(x <= d_up, up, np.where(x <= total - d_up, cruise, down))

        ts = t_of(s_at)
        times[s:e] = np.diff(ts)
        peak[s:e] = top
    return Timing(cycle_time_s=float(times.sum()), segment_times_s=times,
                  stops=at.astype(np.int64), peak_speed=peak)
