"""One table of solver parameters: the library, the CLI and the API accept and refuse alike."""

from __future__ import annotations

import argparse
from dataclasses import fields

import pytest
from pydantic import ValidationError

from antpath.aco.errors import ParameterError
from antpath.aco.params import PARAMETERS, PRESETS, Params, ParamSpec, with_overrides
from antpath.service.cli.commands.plan import add_request_arguments, parse_params
from antpath.service.errors import UserError
from antpath.service.server.models import ParamsIn, params_dict


def test_every_params_field_is_in_the_table() -> None:
    assert [s.attr for s in PARAMETERS] == [f.name for f in fields(Params)]


def _bad_values(spec: ParamSpec) -> list[object]:
    if spec.kind == "bool":
        return ["yes-ish"]
    if spec.kind == "choice":
        return ["nonsense"]
    out: list[object] = []
    if spec.low is not None:
        out.append(spec.low if spec.open_low else spec.low - 1)
    if spec.high is not None:
        out.append(spec.high if spec.open_high else spec.high * 2 + 1)
    if spec.kind == "int":
        out.append(2.5)
    return out


def _cli(argv: list[str]) -> dict[str, object]:
    p = argparse.ArgumentParser()
    add_request_arguments(p)
    args = p.parse_args(argv)
    return parse_params(args.param, args)


@pytest.mark.parametrize("spec", PARAMETERS, ids=lambda s: s.name)
def test_out_of_range_is_refused_everywhere(spec: ParamSpec) -> None:
    for bad in _bad_values(spec):
        with pytest.raises(ParameterError) as lib:
            with_overrides(PRESETS["default"], {spec.name: bad})
        assert lib.value.field == spec.name
        with pytest.raises(ValidationError):
            ParamsIn.model_validate({spec.name: bad})
        with pytest.raises(UserError) as cli:
            _cli([f"{spec.flag}={bad}"])
        assert cli.value.field == spec.flag


@pytest.mark.parametrize("spec", PARAMETERS, ids=lambda s: s.name)
def test_a_valid_value_passes_everywhere_and_means_the_same(spec: ParamSpec) -> None:
    good: object = {"bool": True, "choice": spec.choices[-1] if spec.choices else None}.get(
        spec.kind, spec.low + 1 if spec.low is not None else 0.5)
    if spec.name in ("xi", "rho"):
        good = 0.5
    overrides = {spec.name: good}
    if spec.name in ("tau_min", "tau_max"):  # they come as a pair
        overrides = {"tau_min": 0.5, "tau_max": 2.0}
    lib = with_overrides(PRESETS["paper"], overrides)
    api = params_dict(ParamsIn.model_validate(overrides))
    cli = _cli([f"{PARAMETERS[[s.name for s in PARAMETERS].index(k)].flag}={v}"
                for k, v in overrides.items()])
    assert with_overrides(PRESETS["paper"], api) == lib == with_overrides(PRESETS["paper"], cli)
    assert getattr(lib, spec.attr) == good or spec.name in ("tau_min", "tau_max")


def test_exact_is_a_preset_field() -> None:
    assert PRESETS["exact"].exact and not PRESETS["default"].exact
