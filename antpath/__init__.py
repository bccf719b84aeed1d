"""antpath: collision-aware 3D path planning for robot tools.

Meshes and exact shapes become the seed paper's movement-point grid (:mod:`antpath.geometry`),
ant colonies and exact solvers find the shortest collision-free path through waypoints
(:mod:`antpath.aco`), and :mod:`antpath.service` adds the CLI, the REST API and the MCAP
recordings. This module is the front door for scripts:

* :func:`load_scene` reads a scene file or document, meshes resolved;
* :class:`Planner` holds a scene, its collision world and its grid, and answers many
  :meth:`Planner.plan` calls (OMPL's ``SimpleSetup`` in spirit);
* :func:`plan` is the one-call form; :func:`certify` checks any polyline against the
  original shapes; a plan is recorded to MCAP with ``record=PATH``.

Every plan returns a :class:`PlanReport` (result, certificate, seed, scene hash); its
``to_doc()`` is the JSON that ``antpath plan --json`` prints. Errors for bad input are
:class:`AntpathError` (a ``ValueError`` whose ``field`` names the culprit).

Examples
--------
>>> import antpath
>>> planner = antpath.Planner(antpath.example("rs010n"))
>>> report = planner.plan([(0.425, -0.325, 0.325), (0.925, -0.325, 0.275)], seed=1)
>>> report.certificate.safe
True
>>> report.length <= report.result.legs[0].optimum  # the taut path beats the grid optimum
True
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from antpath.aco.params import PRESETS, Params
    from antpath.facade import Planner, certify, example, load_scene, plan
    from antpath.geometry.collision import Certificate
    from antpath.geometry.errors import AntpathError
    from antpath.geometry.grid import Grid, build_grid
    from antpath.geometry.scene import Scene
    from antpath.report import PlanReport
    from antpath.request import PlanRequest

__all__ = [
    "PRESETS",
    "AntpathError",
    "Certificate",
    "Grid",
    "Params",
    "PlanReport",
    "PlanRequest",
    "Planner",
    "Scene",
    "__version__",
    "build_grid",
    "certify",
    "example",
    "load_scene",
    "plan",
]

# Imported on first use, so that ``import antpath`` stays cheap and ``antpath.geometry`` can
# be imported without the solver and the service behind it.
_LAZY = {
    "PRESETS": "antpath.aco.params", "Params": "antpath.aco.params",
    "AntpathError": "antpath.geometry.errors",
    "Grid": "antpath.geometry.grid", "build_grid": "antpath.geometry.grid",
    "Scene": "antpath.geometry.scene", "Certificate": "antpath.geometry.collision",
    "PlanReport": "antpath.report", "PlanRequest": "antpath.request",
    "Planner": "antpath.facade", "certify": "antpath.facade", "example": "antpath.facade",
    "load_scene": "antpath.facade", "plan": "antpath.facade",
}


def __getattr__(name: str) -> Any:
    if name == "__version__":
        from antpath.service import __version__

        return __version__
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'antpath' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
