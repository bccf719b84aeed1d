"""Benchmark: occupancy + 26-neighbour edge validity on 100^3 and 50^3 (sphere tool)."""
import pathlib
import time

import numpy as np
import trimesh

from geometry.lattice import move_table, point_coordinates
from geometry.scene import MeshSource, parse_scene
from geometry.world import World

KHI = pathlib.Path("/work/shared/meshes/khi")


def loader(ob, where):
    name = ob["mesh"]
    if name.startswith("ico:"):
        m = trimesh.creation.icosphere(subdivisions=int(name[4:]))
        return MeshSource(name, trimesh.exchange.stl.export_stl(m), "stl")
    p = KHI / name
    return MeshSource(p.name, p.read_bytes(), "stl")


def scene(n):
    obs = [{"mesh": f.name, "position": [0.6 * (i % 3) - 0.6, 0.6 * ((i // 3) % 3) - 0.6, 0.0]}
           for i, f in enumerate(sorted(KHI.glob("*.stl")))]
    obs += [{"mesh": "ico:6", "scale": 0.25, "position": [0.5, 0.5, 0.7]}]   # 81920 tris
    return parse_scene({"workspace": {"min": [-1, -1, -0.2], "max": [1, 1, 1.2]},
                        "cells": [n, n, n], "tool": {"sphere": 0.02}, "obstacles": obs},
                       load_mesh=loader)


def main():
    for n in (50, 100):
        s = scene(n)
        ntri = sum(len(o.mesh.faces) for o in s.obstacles)
        t0 = time.perf_counter()
        w = World(s)
        t1 = time.perf_counter()
        pts = point_coordinates(s.workspace_min, s.workspace_max, s.cells)
        blocked = w.points_blocked(pts)
        t2 = time.perf_counter()
        mov = move_table(s.cells, "26")
        src = np.repeat(np.arange(len(pts)), mov.shape[1] - 1)
        dst = mov[:, 1:].ravel().astype(np.int64) - 1
        keep = (dst > src) & ~blocked[src] & ~blocked[np.maximum(dst, 0)]
        src, dst = src[keep], dst[keep]
        t3 = time.perf_counter()
        free = w.edges_free(pts, src, dst, blocked=blocked)
        t4 = time.perf_counter()
        vt = 0.0
        for o in s.obstacles:
            a = time.perf_counter()
            o.mesh.voxelized(float(s.pitch.max())).fill()
            vt += time.perf_counter() - a
        print(f"{n}^3: {ntri} triangles; World() {t1 - t0:.2f}s; occupancy {t2 - t1:.2f}s "
              f"({blocked.sum()} blocked); {len(src)} edges in {t4 - t3:.2f}s "
              f"({(~free).sum()} blocked); total {t2 - t1 + t4 - t3:.2f}s; "
              f"trimesh voxelized.fill {vt:.2f}s")


if __name__ == "__main__":
    main()
