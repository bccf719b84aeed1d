"""Few moves: the fewest vertices a controller needs, every segment proven, the length bounded.

The taut stage leaves a locally shortest polyline that wraps curved contacts with many short
segments and touches the (margin-grown) obstacles at its vertices, so no vertex can simply be
dropped. This stage picks, per leg, the polyline with the **fewest segments** among the
*candidates*: each interior taut vertex ``v_i`` as it is and pushed *outward* of its bend by
a few offsets ``delta`` (``v_i + delta n_i``, ``n_i`` the unit bisector pointing away from
the inside of the corner, where the obstacle the string wraps lies), the leg's two ends (the
targets) fixed. A segment between two candidates (forward along the leg, at most ``window``
vertices apart) is an edge when the segment test proves it free; the answer is the path of
fewest edges from the leg's start to its end whose length is at most ``(1 + tolerance)``
times the taut leg's (the shortest such path among those with the fewest edges), found by a
dynamic programme over the number of edges. Segments shorter than ``min_move`` are edges
only when they end at a target; zero-length ones never are.

Offset candidates are rounded to ``quantum`` (the coordinates a program writes: 1 um in
metres, 1e-3 mm) before they are tested, so what is certified is what is written. The taut
vertices themselves are never rounded (they may touch the margin), and the taut leg's own
segments are always edges, so the stage always has an answer and is never longer than
``(1 + tolerance)`` times the taut leg.

Deterministic (no randomness, ties to the lower index) and bounded: at most
``(v - 1) window (1 + len(offsets))^2`` segment tests per leg, in one call.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from antpath.aco.smooth import SegmentFree
from antpath.aco.taut import polyline_length

__all__ = ["MOVE_OFFSETS", "MOVE_TOLERANCE_DEFAULT", "MOVE_WINDOW", "MovesLeg", "fewest_moves"]

#: Default length tolerance of the stage: 0.5 % over the taut path.
MOVE_TOLERANCE_DEFAULT = 0.005
#: Outward offsets of the candidates, as fractions of the grid's smallest pitch.
MOVE_OFFSETS = (0.02, 0.05, 0.1, 0.2)
#: Farthest a segment reaches along the taut leg (in its vertices).
MOVE_WINDOW = 40


@dataclass(frozen=True)
class MovesLeg:
    """One leg after the move-reduction stage.

    Attributes
    ----------
    xyz : (m, 3) float64
        The vertices, first and last the leg's ends (unchanged).
    tests : int
        Segments handed to the segment test.
    """

    xyz: NDArray[np.float64]
    tests: int


def _outward(v: NDArray[np.float64]) -> NDArray[np.float64]:
    """(n, 3) unit vectors away from the inside of each interior vertex's bend (0 if straight).

    Strategy: the bend at a vertex uses its nearest neighbours at a nonzero distance, so
    repeated and micro vertices take the bend of the curve they lie on.
    """
    n = len(v)
    out = np.zeros_like(v)
    seg = np.linalg.norm(np.diff(v, axis=0), axis=1)
    scale = max(float(seg.sum()), 1e-300)
    for i in range(1, n - 1):
        a = i - 1
        while a > 0 and np.linalg.norm(v[i] - v[a]) <= 1e-9 * scale:
            a -= 1
        b = i + 1
        while b < n - 1 and np.linalg.norm(v[b] - v[i]) <= 1e-9 * scale:
            b += 1
        d1, d2 = v[i] - v[a], v[b] - v[i]
        l1, l2 = np.linalg.norm(d1), np.linalg.norm(d2)
        if l1 <= 1e-9 * scale or l2 <= 1e-9 * scale:
            continue
        bend = d2 / l2 - d1 / l1        # points into the corner, towards the obstacle
        lb = np.linalg.norm(bend)
        if lb > 1e-9:
            out[i] = -bend / lb
    return out


def fewest_moves(legs: Sequence[NDArray[np.float64]], segment_free: SegmentFree, *,
                 tolerance: float, offsets: Sequence[float], min_move: float,
                 quantum: float = 0.0, window: int = MOVE_WINDOW,
                 caps: Sequence[float] | None = None) -> list[MovesLeg]:
    """The fewest-segment polyline of each leg (see the module docstring).

    Parameters
    ----------
    legs : sequence of (v_l, 3) float64
        The taut legs (every segment proven free by ``segment_free``).
    segment_free : callable
        ``(a (M, 3), b (M, 3)) -> (M,) bool``.
    tolerance : float
        Largest relative length increase over the taut leg (``>= 0``).
    offsets : sequence of float
        Outward offsets of the candidates (scene units, ``> 0``).
    min_move : float
        Shortest segment that does not end at a leg's end (scene units, ``>= 0``).
    quantum : float
        Offset candidates are rounded to multiples of it (``0``: not rounded).
    window : int
        Farthest reach of a segment along the leg, in vertices.
    caps : sequence of float, optional
        A longest length per leg besides the tolerance (the planner passes the vertex
        shortcut's, so the stage never makes a leg longer than the smoothing before taut).

    Returns
    -------
    list of MovesLeg
        One per leg, in order.
    """
    offs = np.asarray([o for o in offsets if o > 0], np.float64)
    out: list[MovesLeg] = []
    for k, xyz in enumerate(legs):
        v = np.asarray(xyz, np.float64).reshape(-1, 3)
        if len(v) <= 2:
            out.append(MovesLeg(v.copy(), 0))
            continue
        budget = polyline_length(v) * (1.0 + tolerance)
        if caps is not None:
            budget = max(min(budget, float(caps[k])), polyline_length(v))
        out.append(_one_leg(v, segment_free, budget * (1.0 + 1e-12), offs, min_move, quantum,
                            max(int(window), 1)))
    return out


def _one_leg(v: NDArray[np.float64], segment_free: SegmentFree, budget: float,
             offs: NDArray[np.float64], min_move: float, quantum: float,
             window: int) -> MovesLeg:
    n = len(v)
    levels = 1 + len(offs)
    # candidates: (vertex i, level k), k = 0 the taut vertex itself; the ends only at k = 0
    normal = _outward(v)
    cand = np.repeat(v[:, None, :], levels, axis=1)
    if len(offs):
        pushed = v[1:-1, None, :] + offs[None, :, None] * normal[1:-1, None, :]
        if quantum > 0:
            pushed = np.round(pushed / quantum) * quantum
        cand[1:-1, 1:, :] = pushed
    real = np.zeros((n, levels), bool)
    real[:, 0] = True
    real[1:-1, 1:] = np.linalg.norm(normal[1:-1], axis=1)[:, None] > 0
    vi, ki = np.nonzero(real)                       # node number -> (vertex, level)
    nodes = cand[vi, ki]
    m = len(vi)
    # Strategy: every forward pair of nodes within the window, tested in one call
    src, dst = np.nonzero((vi[None, :] > vi[:, None]) & (vi[None, :] - vi[:, None] <= window))
    a, b = nodes[src], nodes[dst]
    length = np.linalg.norm(b - a, axis=1)
    touches_end = (vi[src] == 0) | (vi[dst] == n - 1)
    allowed = (length > 0) & ((length >= min_move) | touches_end)
    own = (ki[src] == 0) & (ki[dst] == 0) & (vi[dst] == vi[src] + 1)  # the taut segments
    ask = allowed & ~own
    ok = own.copy()
    tests = int(np.count_nonzero(ask))
    if tests:
        ok[ask] = np.asarray(segment_free(a[ask], b[ask]), bool)
    # the taut segments stay edges even when short or of zero length (the fallback path)
    w = np.full((m, m), np.inf)
    w[src[ok], dst[ok]] = np.where(length[ok] > 0, length[ok], 0.0)
    start = int(np.flatnonzero(vi == 0)[0])
    end = int(np.flatnonzero(vi == n - 1)[0])
    best = np.full(m, np.inf)
    best[start] = 0.0
    parents: list[NDArray[np.int64]] = []
    for _ in range(n - 1):
        # Strategy: one edge more for every node at once (min-plus product with w)
        total = best[:, None] + w
        par = np.argmin(total, axis=0)
        best = total[par, np.arange(m)]
        parents.append(par)
        if best[end] <= budget:
            break
    if not best[end] <= budget:       # cannot happen: the taut leg itself qualifies
        return MovesLeg(v.copy(), tests)
    path = [end]
    for par in reversed(parents):
        path.append(int(par[path[-1]]))
    path.reverse()
    result = nodes[path].copy()
    result[0], result[-1] = v[0], v[-1]
    result, more = _push_out(result, [int(vi[q]) for q in path], [int(ki[q]) for q in path],
                             cand, real, segment_free, budget, min_move)
    return MovesLeg(result, tests + more)


def _push_out(xyz: NDArray[np.float64], at: list[int], level: list[int],
              cand: NDArray[np.float64], real: NDArray[np.bool_], segment_free: SegmentFree,
              budget: float, min_move: float) -> tuple[NDArray[np.float64], int]:
    """Room for blends: each chosen corner pushed out as far as the budget allows.

    Each corner moves to its farthest offset candidate whose two segments are proven free,
    while the leg stays within the length budget.

    A corner's clearance beyond the margin is what a controller may spend rounding it, so
    the length the tolerance leaves is spent there, corner by corner in order.
    """
    xyz = xyz.copy()
    tests = 0
    total = polyline_length(xyz)
    for j in range(1, len(xyz) - 1):
        i, k = at[j], level[j]
        ups = [u for u in range(cand.shape[1] - 1, k, -1) if real[i, u]]
        if not ups:
            continue
        p = cand[i, ups]                                       # (u, 3) farthest first
        prev, nxt = xyz[j - 1], xyz[j + 1]
        ok = np.asarray(segment_free(np.vstack([np.repeat(prev[None], len(p), 0), p]),
                                     np.vstack([p, np.repeat(nxt[None], len(p), 0)])), bool)
        tests += 2 * len(p)
        old = float(np.linalg.norm(xyz[j] - prev) + np.linalg.norm(nxt - xyz[j]))
        for q in range(len(p)):
            a, b = float(np.linalg.norm(p[q] - prev)), float(np.linalg.norm(nxt - p[q]))
            short = (a < min_move and j - 1 > 0) or (b < min_move and j + 1 < len(xyz) - 1)
            if ok[q] and ok[len(p) + q] and not short and total - old + a + b <= budget:
                xyz[j] = p[q]
                total += a + b - old
                break
    return xyz, tests
