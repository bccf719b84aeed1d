"""``antpath grid SCENE``: build the movement-point grid and print its counts.

Everything the command is asked is checked before the build: the grid's memory (the same
budget as ``antpath plan``: a grid that cannot be planned on is refused the same way), the
pre-processor txt's cell limit, and that ``--out`` / ``--txt`` can be written. A refusal
writes no file. On a terminal, a build of more than :data:`PROGRESS_CELLS` cells shows its
progress unless ``--quiet``.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from antpath.service.cli.commands.outputs import check_file, written
from antpath.service.cli.commands.plan import memory_size, whole_number
from antpath.service.errors import UserError

#: Cells from which a build takes a few seconds: a progress bar on a terminal by default.
PROGRESS_CELLS = 2_000_000
#: The pre-processor txt's limit (geometry.grid.DENSE_MAX_CELLS, checked there too).
TXT_MAX_CELLS = 8_000_000


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``antpath grid`` subcommand and its options to ``sub``."""
    p = sub.add_parser("grid", help="pre-process a scene into its grid (obs, mov, S)")
    p.add_argument("scene", help="scene file (JSON or YAML, see docs/scene-format.md)")
    p.add_argument("--out", metavar="FILE.npz", help="write the grid (numpy .npz) to this file "
                                                     "(default: no file, counts only)")
    p.add_argument("--txt", metavar="FILE.txt",
                   help="write the paper's pre-processor txt file (obs, mov, S) to this file "
                        f"(grids up to {TXT_MAX_CELLS:,} cells)")
    p.add_argument("--json", action="store_true",
                   help="print the counts and timings as one JSON object")
    p.add_argument("--progress", action="store_true",
                   help="report the build's progress on stderr (default: on a terminal, "
                        f"for grids over {PROGRESS_CELLS:,} cells)")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.add_argument("--max-cells", type=whole_number(1, 10**13), default=None,
                   metavar="N", help="refuse scenes with more grid cells than this "
                                     "(default: no cell limit, the memory budget decides)")
    p.add_argument("--max-memory", type=memory_size, default="8G", metavar="SIZE",
                   help="memory budget of the grid, to build it and to plan on it, as "
                        "antpath plan (e.g. 8G, 512M; default 8G)")
    p.set_defaults(run=run)


class _SlabBar:
    """The build's progress: a bar over the Y layers (terminal) or a line per slab."""

    def __init__(self, *, bar: bool) -> None:
        self.bar: Any = None
        self.use_bar = bar

    def __call__(self, slab: int, slabs: int, layers: int, total: int) -> None:
        if not self.use_bar:
            print(f"slab {slab + 1}/{slabs}: {layers}/{total} Y layers", file=sys.stderr,
                  flush=True)
            return
        if self.bar is None:
            from tqdm import tqdm

            self.bar = tqdm(total=total, desc="grid", unit="layer", file=sys.stderr,
                            dynamic_ncols=True)
        self.bar.update(layers - self.bar.n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def run(args: argparse.Namespace) -> int:
    """Build the scene's grid, write ``--out`` / ``--txt`` and print its counts; the exit code."""
    from antpath.geometry.grid import build_grid, save_npz, write_pre_txt
    from antpath.service.execution.progress import want_progress
    from antpath.service.storage.scenefile import load_scene_file

    out = check_file(args.out, "--out") if args.out else None
    txt = check_file(args.txt, "--txt") if args.txt else None
    scene = load_scene_file(args.scene, max_cells=args.max_cells, max_memory=args.max_memory)
    if txt is not None and scene.n_points > TXT_MAX_CELLS:
        raise UserError(f"the pre-processor txt is written for grids up to {TXT_MAX_CELLS:,} "
                        f"cells; this one has {scene.n_points:,} (write --out FILE.npz "
                        "instead)", field="--txt")
    terminal = want_progress(args.quiet)
    report: _SlabBar | None = None
    if args.progress or (terminal and scene.n_points > PROGRESS_CELLS):
        report = _SlabBar(bar=terminal)
    try:
        grid = build_grid(scene, progress=report)
    finally:
        if report is not None:
            report.close()
    if out is not None:
        with written(out, "--out", "wb") as f:
            save_npz(grid, f)
    if txt is not None:
        with written(txt, "--txt", encoding="ascii") as f:
            write_pre_txt(grid, f)
    stats = {"content_hash": grid.content_hash, "cells_xyz": list(grid.cells),
             "connectivity": grid.connectivity, **grid.stats}
    if scene.robot is not None:
        stats["robot_points"] = _robot_points(scene, grid, terminal or args.progress)
    if args.json:
        json.dump(stats, sys.stdout)
        sys.stdout.write("\n")
    else:
        s = stats["seconds"]
        print(f"cells {stats['cells']} ({' x '.join(map(str, grid.cells))}), free "
              f"{stats['free']}, blocked {stats['blocked']}, edges {stats['edges']}")
        print("seconds: " + ", ".join(f"{k} {v:.3f}" for k, v in s.items()))
        for m in stats.get("meshes", []):
            print(f"mesh {m['name']}: {m['triangles']} triangles ({m['dropped_degenerate']} "
                  f"degenerate and {m['dropped_duplicate']} repeated dropped, "
                  f"{m['cap_triangles']} added to close holes), {m['shells']} shells")
        if "robot_points" in stats and scene.robot is not None:
            rp = stats["robot_points"]
            print(f"robot movement points ({scene.robot.label}): " + ", ".join(
                f"{k} {v}" for k, v in rp["counts"].items()) + f" ({rp['seconds']:.2f} s)")
    return 0


def _robot_points(scene: Any, grid: Any, progress: bool) -> dict[str, Any]:
    """Every free cell's robot movement point status, counted by reason (with progress)."""
    import time

    from antpath.geometry.collision import World
    from antpath.service.execution.arm import arm_for, point_counts

    t0 = time.perf_counter()
    arm = arm_for(scene, World(scene))
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=int(grid.stats.get("free", 0)), desc="robot points", unit="cell",
                   file=sys.stderr, dynamic_ncols=True)

    def step(done: int, total: int) -> None:
        if bar is not None:
            bar.update(done - bar.n)

    try:
        counts = point_counts(arm, grid, progress=step)
    finally:
        if bar is not None:
            bar.close()
    return {"counts": counts, "seconds": time.perf_counter() - t0}
