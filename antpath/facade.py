"""The scripting API behind :mod:`antpath`: load a scene, hold it in a :class:`Planner`, plan.

The planner wires the same pieces as the CLI and the API (one collision world shared by the
grid, the smoothing and the certificate), so a script, ``antpath plan`` and ``POST /plans``
give the same path for the same inputs and seed, bit for bit.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from antpath.geometry.budget import DEFAULT_MAX_MEMORY
from antpath.geometry.collision import Certificate, World
from antpath.geometry.grid import Grid, build_grid
from antpath.geometry.scene import Scene, parse_scene
from antpath.report import PlanReport
from antpath.request import PlanRequest, request_fields

__all__ = ["Planner", "certify", "example", "load_scene", "plan"]



def example(name: str) -> Path:
    """The path of a built-in example scene: ``rs010n``, ``workcell``, ``rs013n``, ``paper75``.

    ``rs013n`` carries a robot: the RS013N arm before the cart (docs/robot.md).

    Examples
    --------
    >>> import antpath
    >>> antpath.example("rs010n").name
    'rs010n.json'
    """
    from antpath.service.storage.resources import data_dir

    examples = data_dir("examples")
    path = examples / f"{name}.json"
    if not path.is_file():
        known = sorted(p.stem for p in examples.glob("*.json"))
        from antpath.service.errors import UserError

        raise UserError(f"no example scene {name!r}; one of {known}", field="name")
    return path


def load_scene(source: str | Path | Mapping[str, Any], *, base_dir: str | Path | None = None,
               max_cells: int | None = None,
               max_memory: int | None = DEFAULT_MAX_MEMORY) -> Scene:
    """Read a scene file (JSON or YAML) or take a scene document; meshes are resolved.

    Parameters
    ----------
    source : str, Path or Mapping
        A scene file, or the document itself (docs/scene-format.md).
    base_dir : str or Path, optional
        Where mesh paths are resolved: default the scene file's folder, or the current
        folder for a document.
    max_cells : int, optional
        Upper limit of the grid's cells (default none).
    max_memory : int or None, optional
        Memory budget of the grid in bytes (default 8 GiB; None: none); a scene whose grid
        would need more is refused with what it would need.

    Returns
    -------
    Scene

    Examples
    --------
    >>> import antpath
    >>> scene = antpath.load_scene({"workspace": {"min": [0, 0, 0], "max": [1, 1, 1]},
    ...                             "cells": [10, 10, 10], "tool": {"sphere": 0.02},
    ...                             "obstacles": [{"box": {"min": [0.4, 0, 0],
    ...                                                    "max": [0.6, 1, 0.8]}}]})
    >>> scene.cells
    (10, 10, 10)
    """
    from antpath.service.storage.scenefile import (
        file_mesh_loader,
        load_scene_file,
        robot_loader_for,
    )

    if isinstance(source, Mapping):
        base = Path(base_dir) if base_dir is not None else Path.cwd()
        return parse_scene(source, load_mesh=file_mesh_loader(base),
                           load_robot=robot_loader_for(source, base), max_cells=max_cells,
                           max_memory=max_memory)
    if base_dir is not None:
        from antpath.service.storage.scenefile import read_document

        doc = read_document(Path(source))
        return parse_scene(doc, load_mesh=file_mesh_loader(Path(base_dir)),
                           load_robot=robot_loader_for(doc, Path(base_dir)),
                           max_cells=max_cells,
                           max_memory=max_memory)
    return load_scene_file(source, max_cells=max_cells, max_memory=max_memory)


class Planner:
    """A scene, its collision world and its grid, ready for many plans.

    Parameters
    ----------
    scene : Scene, str, Path or Mapping
        A parsed scene, or what :func:`load_scene` takes.

    Attributes
    ----------
    scene : Scene
    world : World
        The exact collision checks against the original shapes (built once).
    grid : Grid
        The movement-point grid (``obs``, the moves, ``S``), built on first use.

    Examples
    --------
    >>> import antpath
    >>> planner = antpath.Planner(antpath.example("rs010n"))
    >>> targets = [(0.425, -0.325, 0.325), (0.925, -0.325, 0.275), (0.875, 0.475, 0.375)]
    >>> a = planner.plan(targets, mode="auto", seed=7)
    >>> b = planner.plan(targets, mode="auto", seed=7)
    >>> a.to_doc()["waypoints"] == b.to_doc()["waypoints"]  # same seed, same path
    True
    >>> a.order[0]
    0
    """

    def __init__(self, scene: Scene | str | Path | Mapping[str, Any]) -> None:
        self.scene = scene if isinstance(scene, Scene) else load_scene(scene)
        self.world = World(self.scene)
        self._grid: Grid | None = None

    @property
    def grid(self) -> Grid:
        """The scene's movement-point grid (built on first use, then kept)."""
        if self._grid is None:
            self._grid = build_grid(self.scene, world=self.world)
        return self._grid

    def request(self, waypoints: ArrayLike | None = None, **options: Any) -> PlanRequest:
        """The seeded :class:`PlanRequest` of :meth:`plan`'s arguments (a fresh seed when none)."""
        return PlanRequest.from_options(waypoints, **options).with_seed()

    def plan(self, waypoints: ArrayLike | None = None, *, record: str | Path | None = None,
             observer: Any = None, **options: Any) -> PlanReport:
        """Plan the shortest certified path through the waypoints.

        Parameters
        ----------
        waypoints : (K, 3) array_like of float, optional
            World coordinates; or give ``points`` (1-based movement point numbers).
        record : str or Path, optional
            Write the run's MCAP recording there (docs/mcap.md).
        observer : callable, optional
            Receives the plan's events (``aco.ColonyEvent``, ``aco.TspEvent``, ...).
        **options
            The fields of :class:`antpath.PlanRequest` (listed below, generated from
            :func:`antpath.request.request_fields`).

        Returns
        -------
        PlanReport

        Raises
        ------
        AntpathError
            Bad input; ``field`` names the culprit (an unknown keyword too).
        """
        from antpath.service.execution.planning import plan_report, validate_request

        request = self.request(waypoints, **options)
        checked = validate_request(self.grid, request)  # before a recording file is opened
        if record is None:
            return plan_report(self.scene, self.grid, request, world=self.world,
                               observer=observer, checked=checked)
        from antpath.service.errors import UserError

        try:
            f = open(record, "wb")  # noqa: SIM115 (closed below)
        except OSError as exc:
            raise UserError(f"cannot write {str(record)!r}: {exc.strerror or exc}",
                            field="record") from None
        with f:
            return plan_report(self.scene, self.grid, request, world=self.world,
                               observer=observer, checked=checked, record=f)

    def certify(self, path: ArrayLike) -> Certificate:
        """Check a polyline of tool centres against the original shapes (python-fcl).

        Parameters
        ----------
        path : (K, 3) array_like of float

        Returns
        -------
        Certificate
            ``safe``, ``unsafe_segments``, ``min_clearance``, ``waypoint_clearance``.
        """
        return self.world.certify(np.asarray(path, np.float64).reshape(-1, 3))


def plan(scene: Scene | str | Path | Mapping[str, Any], waypoints: ArrayLike | None = None,
         **options: Any) -> PlanReport:
    """One call: load the scene, build its grid, plan (see :meth:`Planner.plan`).

    Examples
    --------
    >>> import antpath
    >>> report = antpath.plan(antpath.example("paper75"), points=[1, 50, 5, 25],
    ...                       mode="auto", preset="paper", seed=3)
    >>> sorted(report.order) == [0, 1, 2, 3]
    True
    """
    return Planner(scene).plan(waypoints, **options)


def certify(scene: Scene | str | Path | Mapping[str, Any], path: ArrayLike) -> Certificate:
    """Check a polyline of tool centres against a scene's original shapes.

    Examples
    --------
    >>> import antpath
    >>> cert = antpath.certify(antpath.example("rs010n"), [(0.4, -0.6, 0.9), (1.2, -0.6, 0.9)])
    >>> cert.safe
    True
    """
    return Planner(scene).certify(path)


def _option_docs() -> str:
    """The numpydoc lines of :meth:`Planner.plan`'s keywords, from the request's field table."""
    lines = []
    for f in request_fields():
        if f.name == "waypoints":
            continue
        kind = {"choice": "{" + ", ".join(f'"{c}"' for c in f.choices) + "}",
                "bool": "bool", "optional-bool": "bool, optional", "int": "int, optional",
                "float": "float, optional",
                "points": "sequence of int, optional", "params": "Mapping, optional"}[f.kind]
        lines += [f"        {f.name} : {kind}", f"            {f.help[0].upper()}{f.help[1:]}."]
    return "\n".join(lines)


Planner.plan.__doc__ = (Planner.plan.__doc__ or "").replace(
    "        Returns\n", "        Keyword options\n        ---------------\n" + _option_docs()
    + "\n\n        Returns\n", 1)
