"""The visiting order of many targets: Ant Colony System with local search, Held-Karp below.

:func:`find_order` takes the K x K matrix of leg lengths and returns the best order it finds
for an open path from target 0 (ending anywhere, the paper's auto mode), an open path from 0
to the last target (``end="fixed"``), or a closed tour. Every case is solved as a closed tour:
the open ones through one extra node that is free to enter and leave only where the path may
end and start. Asymmetric matrices are handled exactly (2-opt pays for the reversed segment).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from antpath.aco.errors import ParameterError
from antpath.aco.exact import HELD_KARP_MAX, canonical, held_karp, order_length
from antpath.aco.order.colony import candidates, colony_round, improve_tour, nearest_fill

__all__ = ["OrderOptions", "OrderResult", "find_order"]

#: Called after every colony: (colony index, colony-best order, its length, best so far).
OrderCallback = Callable[[int, list[int], float, float], None]
STOPS = ("exact", "stall", "colonies", "seconds")


@dataclass(frozen=True)
class OrderOptions:
    """Settings of the order solver (keyword-only; the defaults are the tuned ones).

    Attributes
    ----------
    seconds : float or None
        Wall-clock limit of the colonies (``None``: none). The only setting that makes the
        result depend on the machine's speed; the stall and colony limits do not.
    stall : int
        Stop after this many colonies without a better tour.
    colonies : int
        Most colonies.
    ants : int
        Ants per colony.
    q0 : float
        Probability of taking the best candidate (ACS's pseudo-random proportional rule).
    beta : float
        Exponent of the heuristic ``1/d``.
    rho, xi : float
        Global and local pheromone update coefficients.
    candidates : int
        Nearest neighbours per node the ants and the local search look at.
    exact_max : int
        Held-Karp answers up to this many targets (exactly).
    """

    seconds: float | None = 10.0
    stall: int = 200
    colonies: int = 100_000
    ants: int = 10
    q0: float = 0.9
    beta: float = 2.0
    rho: float = 0.1
    xi: float = 0.1
    candidates: int = 12
    exact_max: int = HELD_KARP_MAX

    def __post_init__(self) -> None:
        """Validate; raise :class:`ParameterError` naming the first bad field."""
        if self.seconds is not None and not (isinstance(self.seconds, int | float)
                                             and not isinstance(self.seconds, bool)
                                             and 0 < float(self.seconds) < 1e9):
            raise ParameterError(f"must be a positive number of seconds, got {self.seconds!r}",
                                 field="seconds")
        for name in ("stall", "colonies", "ants", "candidates"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ParameterError(f"must be an integer >= 1, got {v!r}", field=name)
        if isinstance(self.exact_max, bool) or not isinstance(self.exact_max, int):
            raise ParameterError(f"must be an integer, got {self.exact_max!r}",
                                 field="exact_max")
        for name in ("q0", "rho", "xi"):
            v = getattr(self, name)
            if not 0.0 <= float(v) <= 1.0:
                raise ParameterError(f"must be in [0, 1], got {v!r}", field=name)
        if not 0.0 <= float(self.beta) < 100.0:
            raise ParameterError(f"must be in [0, 100), got {self.beta!r}", field="beta")


@dataclass(frozen=True)
class OrderResult:
    """The order found.

    Attributes
    ----------
    order : tuple of int
        0-based targets from 0 (a closed tour repeats 0 at the end; ``end="fixed"`` ends at
        ``K-1``).
    length : float
        Its length on the matrix.
    exact : bool
        Held-Karp proved it optimal.
    history : (c,) float64
        Best tour length of each colony (the paper's ``tspDdiag``; empty when exact).
    start_length : float
        Length of the start tour (nearest neighbour + 2-opt + Or-opt).
    colonies : int
        Colonies run.
    stop : str
        Why it stopped: ``"exact"``, ``"stall"``, ``"colonies"`` or ``"seconds"``.
    seconds : float
        Wall time.
    """

    order: tuple[int, ...]
    length: float
    exact: bool
    history: NDArray[np.float64] = field(repr=False)
    start_length: float
    colonies: int
    stop: str
    seconds: float


def _augment(D: NDArray[np.float64], end: str, closed: bool,
             sym: bool) -> tuple[NDArray[np.float64], int, float]:
    """The closed-tour matrix, its start node, and the constant every proper tour pays."""
    k = D.shape[0]
    if closed:
        return np.ascontiguousarray(D, np.float64), 0, 0.0
    big = float(np.abs(D).max()) * (k + 1) + 1.0
    A = np.full((k + 1, k + 1), big)
    A[:k, :k] = D
    A[k, k] = 0.0
    tail = k - 1 if end == "fixed" else -1
    if sym:
        A[k, 0] = A[0, k] = 0.0
        if tail >= 0:
            A[k, tail] = A[tail, k] = 0.0
        return A, k, (0.0 if tail >= 0 else big)
    A[k, 0] = 0.0
    if tail >= 0:
        A[tail, k] = 0.0
    else:
        A[:k, k] = 0.0
    return A, k, 0.0


def _start_tour(D: NDArray[np.float64], k: int, end: str, closed: bool) -> NDArray[np.int64]:
    """Nearest neighbour from 0 over the free targets, the fixed end last, the extra first.

    A proper tour of the closed-tour matrix (so the best tour so far always is one).
    """
    tail = k - 1 if end == "fixed" and not closed else -1
    sub = [i for i in range(k) if i != tail]
    t = np.empty(len(sub) + 1, np.int64)
    nearest_fill(np.ascontiguousarray(D[np.ix_(sub, sub)], np.float64), 0, t)
    path = [sub[i] for i in t[:-1]]
    if tail >= 0:
        path.append(tail)
    if closed:
        return np.asarray(path + [0], np.int64)
    return np.asarray([k, *path, k], np.int64)


def _extract(t: NDArray[np.int64], k: int, closed: bool, sym: bool) -> list[int]:
    """The order of a closed tour ``t`` (``t[0]`` the start node, ``t[-1] == t[0]``)."""
    if closed:
        return canonical([int(v) for v in t], sym)
    inner = [int(v) for v in t[1:-1]]
    if inner[0] != 0 and sym:
        inner.reverse()
    return inner


def find_order(D: NDArray[np.float64], *, rng: np.random.Generator, end: str = "free",
                closed: bool = False, options: OrderOptions | None = None,
                on_colony: OrderCallback | None = None) -> OrderResult:
    """The shortest order through all targets that the solver finds.

    Parameters
    ----------
    D : (K, K) float64
        Finite leg lengths ``D[i, j]`` from target ``i`` to ``j`` (asymmetric allowed).
    rng : numpy.random.Generator
        The only source of randomness.
    end : {"free", "fixed"}
        Open path from target 0 ending anywhere, or at target ``K-1``.
    closed : bool
        Closed tour through target 0 (``end`` must be ``"free"``).
    options : OrderOptions, optional
        Limits and ant parameters.
    on_colony : callable, optional
        Called after every colony; may raise to abort.

    Returns
    -------
    OrderResult
    """
    t0 = time.perf_counter()
    opt = options or OrderOptions()
    D = np.ascontiguousarray(D, np.float64)
    k = D.shape[0]
    if D.ndim != 2 or D.shape != (k, k) or k < 1:
        raise ParameterError(f"need a square matrix, got shape {D.shape}", field="D")
    off = D[~np.eye(k, dtype=bool)]
    if not np.all(np.isfinite(off)) or np.any(off < 0):
        raise ParameterError("leg lengths must be finite and >= 0", field="D")
    if closed and end == "fixed":
        raise ParameterError("a closed tour ends at its start; use end='free'", field="end")
    if k <= max(opt.exact_max, 3):
        order, length = held_karp(D, end=end, closed=closed)
        return OrderResult(tuple(order), order_length(D, order), True, np.zeros(0), length,
                           0, "exact", time.perf_counter() - t0)
    sym = bool(np.array_equal(D, D.T))
    A, start, offset = _augment(D, end, closed, sym)
    n = A.shape[0]
    scale = float(np.abs(D).max()) or 1.0
    eps = 1e-12 * scale * n
    cand = candidates(A, opt.candidates)
    best = _start_tour(D, k, end, closed)
    start_len = improve_tour(A, cand, best, eps, True)
    start_order = _extract(best, k, closed, sym)
    best_len = start_len
    real = start_len - offset
    tau0 = 1.0 / (n * max(real, 1e-300))
    tau = np.full((n, n), tau0)
    positive = D[D > 0]
    e0 = 1e-9 * (float(positive.mean()) if positive.size else 1.0)
    etab = (1.0 / (A + e0)) ** float(opt.beta)
    colony_best = np.empty(n + 1, np.int64)
    history: list[float] = []
    stop, since = "colonies", 0
    for c in range(opt.colonies):
        if opt.seconds is not None and time.perf_counter() - t0 >= opt.seconds:
            stop = "seconds"
            break
        cb, new_len = colony_round(A, tau, etab, cand, cand, start, opt.ants, float(opt.q0),
                                   float(opt.xi), float(opt.rho), tau0, sym, eps, offset, rng,
                                   best, best_len, colony_best)
        since = 0 if new_len < best_len else since + 1
        best_len = new_len
        history.append(cb - offset)
        if on_colony is not None:
            on_colony(c, _extract(colony_best, k, closed, sym), cb - offset, best_len - offset)
        if since >= opt.stall:
            stop = "stall"
            break
    order = _extract(best, k, closed, sym) if history else start_order
    return OrderResult(tuple(order), order_length(D, order), False,
                       np.asarray(history, np.float64), order_length(D, start_order),
                       len(history), stop, time.perf_counter() - t0)
