"""The planner's taut stage: two corridors per leg, each tautened, the shorter kept.

The grid optimum's corridor is not always the continuous optimum's, so each leg gets two
starting polylines: its vertex shortcut (:func:`aco.smooth.shortcut` of the ants' path) and
the vertex shortcut of a Lazy Theta* path (:mod:`aco.anyangle`, an any-angle search that may
leave the ants' corridor). Both are tautened (:mod:`aco.taut`) in one batched run and the
shorter result is the leg's (ties: the ants' corridor). The search steers by the leg's
cost-to-go field; the planner hands it in where it has it (manual mode) and computes it for
at most :data:`aco.planner.FIELD_LEGS` legs otherwise (the many-target auto mode finds its
legs without fields): a leg without one keeps the ants' corridor alone. The tautened ants'
corridor is never longer than its vertex shortcut, so neither is the result.

Budget of a leg (segment tests): the any-angle search's exact checks and the shortcut of its
path first (a few tests: its links are few), then, with two corridors, a quarter of the rest
to tautening each and what is left to the shorter of the two; with one corridor all of it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from antpath.aco.anyangle import any_angle
from antpath.aco.graph import MoveGraph
from antpath.aco.smooth import SegmentFree, shortcut
from antpath.aco.taut import polyline_length, tauten
from antpath.geometry.lattice import LatticeSpec

__all__ = ["TautResult", "attach_ends", "taut_legs"]


def attach_ends(xyz: NDArray[np.float64], start: NDArray[np.float64],
                end: NDArray[np.float64],
                segment_free: SegmentFree | None) -> tuple[NDArray[np.float64] | None, int]:
    """Join exact end coordinates to a leg's polyline by segments the test proves.

    Each end that differs from the polyline's own (a cell centre) either replaces it, when
    the segment from the exact end to the next vertex is free, or is put before it (the
    segment from the exact end to the centre); the first that the segment test accepts wins.
    Without a segment test the exact end is put before the centre unchecked (the caller's
    certificate decides).

    Parameters
    ----------
    xyz : (m, 3) float64
        The leg's polyline, ``m >= 1``, its ends the cell centres of the targets.
    start, end : (3,) float64
        The exact coordinates the leg must start and end at.
    segment_free : callable or None
        ``(a (M, 3), b (M, 3)) -> (M,) bool``.

    Returns
    -------
    polyline : (m', 3) float64 or None
        Starting exactly at ``start`` and ending exactly at ``end``; ``None`` when an end
        cannot be joined.
    failed : int
        ``-1`` when joined, else which end could not be (0: start, 1: end).
    """
    poly = np.asarray(xyz, np.float64).reshape(-1, 3)
    if len(poly) == 1:
        poly = np.vstack([poly, poly])
    for side, tip in ((0, np.asarray(start, np.float64)), (1, np.asarray(end, np.float64))):
        work = poly if side == 0 else poly[::-1]
        if np.array_equal(work[0], tip):
            continue
        # option A: the exact end replaces the centre; option B: it goes before the centre
        options = [np.vstack([tip, work[1:]]), np.vstack([tip, work])]
        if segment_free is None:
            work = options[1]
        else:
            ok = np.asarray(segment_free(np.vstack([tip, tip]), np.vstack([work[1], work[0]])),
                            bool)
            chosen = next((o for o, good in zip(options, ok, strict=True) if good), None)
            if chosen is None:
                return None, side
            work = chosen
        poly = work if side == 0 else work[::-1]
    return np.ascontiguousarray(poly), -1


@dataclass(frozen=True)
class TautResult:
    """The taut stage's answer for one leg.

    Attributes
    ----------
    xyz : (v, 3) float64
        Vertices of the taut leg (first and last: the leg's ends).
    gain : float
        Vertex-shortcut length minus taut length (>= 0).
    corridor : int
        0: the ants' corridor won; 1: the any-angle search's.
    tests : int
        Segment tests spent on the leg.
    """

    xyz: NDArray[np.float64]
    gain: float
    corridor: int
    tests: int


def taut_legs(graph: MoveGraph, ends: Sequence[tuple[int, int]],
              h_to: Callable[[int], NDArray[np.float64] | None],
              shortcuts: Sequence[NDArray[np.float64]], segment_free: SegmentFree, *,
              budget: int, lattice: LatticeSpec | None) -> list[TautResult]:
    """Tauten every leg in its best corridor (see the module docstring).

    Parameters
    ----------
    graph : MoveGraph
        The move graph (the any-angle search runs only on a symmetric one).
    ends : sequence of (int, int)
        0-based start and end point of each leg.
    h_to : callable
        ``h_to(point) -> (N,) float64``: exact grid distance of every point to ``point``, or
        ``None`` when the caller would rather not pay for it (one corridor for that leg).
    shortcuts : sequence of (v_l, 3) float64
        The vertex shortcut of each leg's grid path.
    segment_free : callable
        ``(a (M, 3), b (M, 3)) -> (M,) bool``.
    budget : int
        Segment tests per leg.
    lattice : LatticeSpec or None
        The grid's frame (``grid.spec``), for the any-angle search's line of sight; ``None``
        skips the search (one corridor).

    Returns
    -------
    list of TautResult
        One per leg, in order.
    """
    starts: list[NDArray[np.float64]] = []
    budgets: list[int] = []
    owner: list[int] = []
    spent = []
    for k, ((s, t), sc) in enumerate(zip(ends, shortcuts, strict=True)):
        sc = np.asarray(sc, np.float64).reshape(-1, 3)
        used = 0
        alt = None
        h = h_to(t) if len(sc) > 2 and graph.symmetric and budget > 0 and \
            lattice is not None else None
        if h is not None and lattice is not None:
            aa = any_angle(graph, s, t, h, segment_free, lattice=lattice, budget=budget // 2)
            used += aa.tests
            if aa.path is not None and len(aa.path) > 2:
                xyz = graph.points[aa.path]
                keep = shortcut([xyz], segment_free)[0]
                used += len(aa.path) * (len(aa.path) - 1) // 2 - (len(aa.path) - 1)
                alt = xyz[keep]
                if not (np.array_equal(alt[0], sc[0]) and np.array_equal(alt[-1], sc[-1])):
                    # the leg's ends are exact targets: join them to this corridor too
                    used += 4
                    alt, _ = attach_ends(alt, sc[0], sc[-1], segment_free)
                if alt is not None and len(alt) == len(sc) and np.array_equal(alt, sc):
                    alt = None
        rest = max(budget - used, 0)
        corridors = [sc] if alt is None else [sc, alt]
        for c in corridors:
            starts.append(c)
            # two corridors: a quarter of the rest each, then the rest to the shorter one
            budgets.append(rest if alt is None else rest // 4)
            owner.append(k)
        spent.append(used)
    done = tauten(starts, segment_free, budget=budgets)
    winners: list[int] = []
    for k in range(len(shortcuts)):
        mine = [i for i, o in enumerate(owner) if o == k]
        lengths = [polyline_length(done[i].xyz) for i in mine]
        winners.append(int(np.argmin(lengths)))  # first of equals: the ants' corridor
        for i in mine:
            spent[k] += done[i].tests
    # phase two: the winner of each two-corridor leg goes on with the half kept back
    again = [k for k in range(len(shortcuts)) if owner.count(k) == 2]
    more = tauten([done[owner.index(k) + winners[k]].xyz for k in again], segment_free,
                  budget=[max(budget - spent[k], 0) for k in again])
    final = {k: done[owner.index(k) + winners[k]].xyz for k in range(len(shortcuts))}
    for k, r in zip(again, more, strict=True):
        final[k] = r.xyz
        spent[k] += r.tests
    out: list[TautResult] = []
    for k, sc in enumerate(shortcuts):
        base = polyline_length(np.asarray(sc, np.float64))
        xyz = final[k]
        gain = base - polyline_length(xyz)
        best = winners[k]
        if gain < 0.0:  # cannot happen (tautening is monotone); keep the promise anyway
            xyz, gain, best = np.asarray(sc, np.float64).reshape(-1, 3), 0.0, 0
        out.append(TautResult(xyz, float(gain), best, int(spent[k])))
    return out
