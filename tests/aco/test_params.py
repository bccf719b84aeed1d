import math

import pytest

from antpath.aco.errors import ParameterError
from antpath.aco.params import PRESETS, Params, preset_params
from tests.helpers import PAPER


def test_paper_defaults():
    import json
    d = json.loads((PAPER / "conformance.json").read_text())["paper_defaults"]
    p = PRESETS["paper"]
    assert (p.tau0, p.tau_obstacle, p.colonies, p.ants) == (
        d["initial_pheromone"], d["obstacle_pheromone"], d["colonies"], d["ants_per_colony"])
    assert (p.alpha, p.beta, p.xi, p.rho, p.lam, p.K) == (
        d["alpha"], d["beta"], d["xi_local"], d["rho_global"], d["lambda"], d["K"])
    assert (p.w1, p.w2, p.w3) == (d["w1"], d["w2"], d["w3"])
    assert p.heuristic == "paper" and p.deposit == "colony" and not p.bounded


@pytest.mark.parametrize("field,value", [
    ("rho", 0.0), ("rho", 1.0), ("xi", 1.5), ("xi", -0.1), ("ants", 0), ("colonies", 0),
    ("colonies", 2.5), ("ants", True), ("alpha", math.nan), ("tau0", math.inf), ("tau0", 0.0),
    ("beta", -1.0), ("w2", math.inf), ("max_steps", 0), ("heuristic", "magic"),
    ("deposit", "all"), ("tau_max", 0.1), ("K", "200"), ("seed_optimum", 1),
])
def test_bad_values_name_the_field(field, value):
    with pytest.raises(ParameterError) as e:
        Params(**{field: value})
    assert e.value.field == field
    assert field in str(e.value)


def test_bounds_order():
    with pytest.raises(ParameterError):
        Params(tau_min=2.0, tau_max=1.0)


def test_overrides():
    p = preset_params("paper", {"colonies": 7})
    assert p.colonies == 7 and p.ants == 40
    with pytest.raises(ParameterError) as e:
        preset_params("paper", {"nope": 1})
    assert e.value.field == "nope"
    with pytest.raises(ParameterError) as e:
        preset_params("fast", None)
    assert e.value.field == "preset"
