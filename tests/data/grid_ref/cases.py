"""The scenes and plans of the compact-grid equivalence test (issue 17).

``build(name)`` returns ``(grid, scene)`` (``scene`` None for pure lattices). The reference
digests in ``reference.json`` were produced from these by ``make_ref.py`` with the dense grid.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[3]
EXAMPLES = ROOT / "service" / "examples"


def _example(name: str) -> dict[str, Any]:
    # the references predate scene units: the examples as they were then (unitless, so no
    # default safety margin)
    doc = json.loads((EXAMPLES / f"{name}.json").read_text())
    doc.pop("units", None)
    return doc


def _variant(name: str, **changes: Any) -> dict[str, Any]:
    doc = copy.deepcopy(_example(name))
    for k, v in changes.items():
        if v is None:
            doc.pop(k, None)
        else:
            doc[k] = v
    return doc


CASES = ("rs010n", "rs010n-6", "rs010n-18-box", "rs010n-aniso-points", "workcell-example",
         "paper75", "bench-workcell-22", "walled-cube-20")


def _docs() -> dict[str, dict[str, Any]]:
    aniso = _variant("rs010n", pitch=None, cells=[17, 23, 11], connectivity="26")
    aniso["obstacles"] = aniso["obstacles"] + [{"points": [5, 6, 7, 900]},
                                               {"points": {"from": 2000, "to": 2040}}]
    return {
        "rs010n": _example("rs010n"),
        "rs010n-6": _variant("rs010n", connectivity="6"),
        "rs010n-18-box": _variant("rs010n", connectivity="18", tool={"box": [0.02, 0.03, 0.01]}),
        "rs010n-aniso-points": aniso,
        "workcell-example": _example("workcell"),
        "paper75": _example("paper75"),
    }


def build(name: str) -> tuple[Any, Any]:
    """The grid of case ``name`` built with today's code path, and its scene."""
    from antpath.geometry.grid import build_grid
    from antpath.geometry.scene import parse_scene
    from antpath.service.storage.scenefile import file_mesh_loader

    if name == "walled-cube-20":
        from antpath.aco import scenes

        return scenes.walled_cube(20)[0], None
    if name.startswith("bench-workcell-"):
        from bench import scenes as bscenes

        scene = bscenes.workcell(int(name.rsplit("-", 1)[1]))
        return build_grid(scene), scene
    scene = parse_scene(_docs()[name], load_mesh=file_mesh_loader(EXAMPLES))
    return build_grid(scene), scene


def waypoints(obs: np.ndarray, k: int) -> list[int]:
    """``k`` free points spread over the point order (deterministic)."""
    free = np.flatnonzero(np.asarray(obs) == 1)
    fr = np.linspace(0.02, 0.98, k)
    return [int(free[int(f * (free.size - 1))]) for f in fr]


def plans(name: str, obs: np.ndarray) -> list[dict[str, Any]]:
    """The plans compared for case ``name``."""
    small = {"colonies": 4, "ants": 8}
    out = [{"points": waypoints(obs, 3), "preset": "exact", "mode": "manual", "seed": 1},
           {"points": waypoints(obs, 2), "preset": "default", "params": small, "seed": 2},
           {"points": waypoints(obs, 2), "preset": "paper", "params": small, "seed": 3}]
    if name in ("rs010n", "paper75", "bench-workcell-22"):
        out.append({"points": waypoints(obs, 4), "preset": "default", "mode": "auto",
                    "params": small, "seed": 4})
    return out

