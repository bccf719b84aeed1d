import itertools
import json

import numpy as np
import pytest

from antpath.aco.exact import best_order, held_karp, order_length, two_opt
from antpath.aco.params import PRESETS
from antpath.aco.tsp import solve_order, tsp_local_update
from tests.helpers import PAPER

CONF = json.loads((PAPER / "conformance.json").read_text())
D3 = np.array(CONF["tsp_example"]["dtsp"], float)


def brute(D, end, closed):
    k = D.shape[0]
    tail = k - 1 if end == "fixed" and not closed else None
    mid = [i for i in range(1, k) if i != tail]
    best = None
    for perm in itertools.permutations(mid):
        o = [0, *perm] + ([tail] if tail is not None else []) + ([0] if closed else [])
        c = order_length(D, o)
        if best is None or c < best[1] - 1e-12:
            best = (o, c)
    return best


def test_table3_open_and_closed():
    o, c = held_karp(D3)
    assert [i + 1 for i in o] == CONF["tsp_example"]["best_open_path_from_point_1"]["order"]
    assert c == pytest.approx(30.43, abs=1e-9)
    o, c = held_karp(D3, closed=True)
    assert [i + 1 for i in o] == CONF["tsp_example"]["best_closed_tour_from_point_1"]["order"]
    assert c == pytest.approx(51.05, abs=1e-9)


@pytest.mark.parametrize("closed", [False, True])
def test_ants_find_table3_orders(closed):
    o, c, hist = solve_order(D3, PRESETS["paper"], np.random.default_rng(1), closed=closed)
    want = 51.05 if closed else 30.43
    assert c == pytest.approx(want, abs=1e-9)
    assert hist.shape == (100,) and hist.min() == pytest.approx(want, abs=1e-9)
    assert o[0] == 0 and sorted(set(o)) == [0, 1, 2, 3]


def test_table4_tsptau_update():
    ex = CONF["tsp_pheromone_example"]
    tau = np.full((4, 4), float(ex["initial_pheromone"]))
    tsp_local_update(tau, np.array(ex["ant_path"]) - 1, ex["reduction_factor"])
    np.testing.assert_allclose(tau, np.array(ex["tsptau_after"], float), rtol=0, atol=1e-12)


@pytest.mark.parametrize("k", [2, 3, 5, 7])
@pytest.mark.parametrize("end,closed", [("free", False), ("fixed", False), ("free", True)])
def test_held_karp_matches_brute_force(k, end, closed):
    r = np.random.default_rng(k)
    xy = r.random((k, 2))
    D = np.linalg.norm(xy[:, None] - xy[None], axis=2)
    o, c = held_karp(D, end=end, closed=closed)
    bo, bc = brute(D, end, closed)
    assert c == pytest.approx(bc, rel=1e-12)
    assert order_length(D, o) == pytest.approx(c, rel=1e-12)
    if end == "fixed":
        assert o[-1] == k - 1
    if closed:
        assert o[0] == o[-1] == 0
    o2 = two_opt(D, list(bo), end=end, closed=closed)
    assert order_length(D, o2) <= bc + 1e-12


def test_two_opt_beyond_held_karp_improves_and_keeps_ends():
    r = np.random.default_rng(5)
    xy = r.random((16, 2))
    D = np.linalg.norm(xy[:, None] - xy[None], axis=2)
    o, c, exact = best_order(D, end="fixed")
    assert not exact and o[0] == 0 and o[-1] == 15 and sorted(o) == list(range(16))
    assert c <= order_length(D, list(range(16)))
