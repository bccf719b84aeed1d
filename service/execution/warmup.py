"""Compile and cache the numba kernels once, at install time (``make`` runs this).

A fresh process otherwise spends tens of seconds compiling on its first plan. The kernels are
cached next to their modules (numba ``cache=True``), so later processes load them in well
under a second.
"""

from __future__ import annotations

import io
import sys
import time
from typing import TextIO

import numpy as np
import trimesh

from antpath.geometry.grid import build_grid
from antpath.geometry.scene import MeshSource, parse_scene
from antpath.request import PlanRequest
from antpath.service.execution.planning import plan_report


def _mesh_source(_: object, __: str) -> MeshSource:
    buf = io.BytesIO()
    trimesh.creation.icosphere(subdivisions=1, radius=0.15).export(buf, file_type="stl")
    return MeshSource(name="warmup.stl", data=buf.getvalue(), file_type="stl")


def _warm_arm() -> None:
    """A small robot plan: the IK kernel, the link screening and the motion certificate."""
    from antpath.service.storage.robots import robot_loader

    doc = {"workspace": {"min": [-0.5, -0.45, 0.0], "max": [0.5, 0.55, 0.7]}, "pitch": 0.1,
           "tool": {"sphere": 0.02},
           "obstacles": [{"box": {"min": [-0.42, -0.2, 0.0], "max": [-0.3, 0.05, 0.3]}}],
           "robot": {"model": "khi-rs013n",
                     "base": {"position": [0.0, -0.8, 0.0], "rotation_deg": [0, 0, 90]},
                     "tcp": {"position": [0, 0, 0.15]},
                     "orientation": {"rotation_deg": [180, 0, 0], "spin": "free"}}}
    scene = parse_scene(doc, load_robot=robot_loader())
    request = PlanRequest(waypoints=((-0.2, -0.05, 0.35), (0.2, -0.05, 0.35)), seed=0,
                          params={"colonies": 3, "ants": 4})
    plan_report(scene, build_grid(scene), request)


def main(stream: TextIO | None = None) -> int:
    """Run every kernel once; one progress line per step on ``stream`` (stderr)."""
    out = stream if stream is not None else sys.stderr
    t0 = time.perf_counter()
    combos = [(tool, connectivity) for tool in ({"sphere": 0.04}, {"box": [0.04, 0.04, 0.04]})
              for connectivity in ("26", "paper")]
    steps = len(combos) + 1  # and the arm
    for step, (tool, connectivity) in enumerate(combos, 1):
        kind = next(iter(tool))
        print(f"antpath warm-up: step {step}/{steps}: {kind} tool, connectivity "
              f"{connectivity}: grid", end="", file=out, flush=True)
        t1 = time.perf_counter()
        doc = {"workspace": {"min": [0, 0, 0], "max": [1, 1, 0.6]}, "cells": [8, 8, 4],
               "tool": tool, "connectivity": connectivity,
               "obstacles": [{"mesh": "warmup.stl", "position": [0.5, 0.5, 0.3]},
                             {"box": {"min": [0.1, 0.6, 0], "max": [0.3, 0.8, 0.6]}},
                             {"sphere": {"center": [0.8, 0.2, 0.3], "radius": 0.1}},
                             {"cylinder": {"center": [0.2, 0.2, 0.3], "radius": 0.05,
                                           "height": 0.6}},
                             {"points": [3]}]}
        scene = parse_scene(doc, load_mesh=_mesh_source)
        grid = build_grid(scene)
        targets = tuple(int(i) + 1 for i in np.flatnonzero(grid.obs)[[0, -1, 5]])
        for preset in ("paper", "default"):
            for mode in ("manual", "auto"):
                # each stage names itself before it runs: no silent stretch longer than one
                print(f", {preset}/{mode}", end="", file=out, flush=True)
                request = PlanRequest(points=targets, mode=mode, preset=preset, seed=0,
                                      params={"colonies": 3, "ants": 4})
                plan_report(scene, grid, request)
        print(f" ... {time.perf_counter() - t1:.1f} s", file=out, flush=True)
    print(f"antpath warm-up: step {steps}/{steps}: the arm (RS013N): IK, link screening, "
          "plan", end="", file=out, flush=True)
    t1 = time.perf_counter()
    _warm_arm()
    print(f" ... {time.perf_counter() - t1:.1f} s", file=out, flush=True)
    print(f"antpath: numba kernels compiled and cached in {time.perf_counter() - t0:.1f} s",
          file=out, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
