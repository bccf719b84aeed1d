"""The order solver (aco.order): Held-Karp's answer on small matrices, every end case,
asymmetric matrices, determinism, the stops, and a local optimum after the local search."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from antpath.aco.errors import ParameterError
from antpath.aco.exact import held_karp, order_length
from antpath.aco.order import OrderOptions, find_order
from antpath.aco.order.colony import candidates, nearest_neighbour
from antpath.aco.order.local import local_search

ANTS = OrderOptions(exact_max=0, stall=40, seconds=None)  # always the ants, never HK


def matrix(k: int, seed: int, asym: bool) -> np.ndarray:
    r = np.random.default_rng(seed)
    xy = r.random((k, 2))
    D = np.linalg.norm(xy[:, None] - xy[None], axis=2)
    if asym:
        D = D + 0.4 * r.random((k, k))
        np.fill_diagonal(D, 0.0)
    return D


CASES = [("free", False), ("fixed", False), ("free", True)]


@pytest.mark.parametrize("k", [5, 8, 11])
@pytest.mark.parametrize("end,closed", CASES)
@pytest.mark.parametrize("asym", [False, True])
def test_ants_equal_held_karp(k, end, closed, asym):
    for seed in range(3):
        D = matrix(k, 100 * k + seed, asym)
        want_order, want = held_karp(D, end=end, closed=closed)
        res = find_order(D, rng=np.random.default_rng(seed), end=end, closed=closed,
                         options=ANTS)
        assert not res.exact and res.colonies >= ANTS.stall
        o = list(res.order)
        assert o[0] == 0
        assert sorted(set(o)) == list(range(k)) and len(o) == k + (1 if closed else 0)
        if closed:
            assert o[-1] == 0
        if end == "fixed":
            assert o[-1] == k - 1
        assert res.length == pytest.approx(order_length(D, o), rel=0, abs=0)
        assert res.length == pytest.approx(want, rel=1e-12), (want_order, o)


def test_held_karp_answers_small_problems():
    D = matrix(9, 1, False)
    res = find_order(D, rng=np.random.default_rng(0))
    assert res.exact and res.stop == "exact" and res.history.size == 0
    assert res.length == pytest.approx(held_karp(D)[1], rel=1e-15)


@pytest.mark.parametrize("end,closed", CASES)
@pytest.mark.parametrize("asym", [False, True])
def test_large_orders_keep_their_ends_and_beat_the_start_tour(end, closed, asym):
    k = 120
    D = matrix(k, 7, asym)
    res = find_order(D, rng=np.random.default_rng(3), end=end, closed=closed,
                     options=OrderOptions(seconds=None, stall=15))
    o = list(res.order)
    assert o[0] == 0 and sorted(set(o)) == list(range(k))
    assert o[-1] == (0 if closed else (k - 1 if end == "fixed" else o[-1]))
    assert res.length <= res.start_length
    assert res.history.shape == (res.colonies,) and res.stop == "stall"
    assert res.length == pytest.approx(min(res.start_length, res.history.min()), rel=1e-9)


def test_deterministic_from_the_seed():
    D = matrix(80, 2, False)
    opts = OrderOptions(seconds=None, stall=25)
    a = find_order(D, rng=np.random.default_rng(11), options=opts)
    b = find_order(D, rng=np.random.default_rng(11), options=opts)
    assert a.order == b.order and a.length == b.length
    np.testing.assert_array_equal(a.history, b.history)


def test_stops():
    D = matrix(200, 4, False)
    res = find_order(D, rng=np.random.default_rng(0), closed=True,
                     options=OrderOptions(seconds=1e-6, stall=10**6))
    assert res.stop == "seconds" and res.colonies == 0
    assert list(res.order[:1]) == [0] and sorted(res.order[:-1]) == list(range(200))
    res = find_order(D, rng=np.random.default_rng(0), closed=True,
                     options=OrderOptions(seconds=None, stall=10**6, colonies=3))
    assert res.stop == "colonies" and res.colonies == 3


def test_local_search_reaches_a_two_opt_optimum_and_never_worsens():
    D = matrix(40, 9, False)
    t0 = nearest_neighbour(D, 0)
    t, length = local_search(D, t0, candidates(D, 39))
    assert t[0] == 0 and sorted(t) == list(range(40))
    assert length == pytest.approx(order_length(D, t, closed=True), rel=1e-12)
    assert length <= order_length(D, t0, closed=True)
    n = len(t)
    for i, j in itertools.combinations(range(n), 2):  # no improving 2-opt move is left
        if j - i < 2 or (i == 0 and j == n - 1):
            continue
        a, b, c, d = t[i], t[i + 1], t[j], t[(j + 1) % n]
        assert D[a, c] + D[b, d] >= D[a, b] + D[c, d] - 1e-9


def test_asymmetric_local_search_pays_for_reversals():
    D = matrix(30, 5, True)
    t, length = local_search(D, nearest_neighbour(D, 0), candidates(D, 10))
    assert length == pytest.approx(order_length(D, t, closed=True), rel=1e-12)


def test_bad_input_is_refused():
    with pytest.raises(ParameterError) as e:
        find_order(np.full((20, 20), np.inf), rng=np.random.default_rng(0))
    assert e.value.field == "D"
    with pytest.raises(ParameterError) as e:
        OrderOptions(stall=0)
    assert e.value.field == "stall"
    with pytest.raises(ParameterError) as e:
        find_order(matrix(20, 0, False), rng=np.random.default_rng(0), end="fixed",
                   closed=True)
    assert e.value.field == "end"
