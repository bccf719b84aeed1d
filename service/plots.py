"""The pictures: the 3D operating space (paper Figure 8), Ddiag and tspDdiag, sweep curves.

Every function takes plain data (a :class:`geometry.scene.Scene`, a
:class:`geometry.grid.Grid`, the result document of :func:`service.planning.run_plan`) and
writes one PNG with the Agg backend, so ``plan --plot``, ``replay --plot``, ``demo`` and
``sweep`` draw the same pictures from live or recorded data.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import LightSource, to_rgba  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

__all__ = [
    "DEFAULT_VIEW",
    "obstacle_triangles",
    "plot_convergence",
    "plot_ddiag",
    "plot_result",
    "plot_space",
    "plot_tsp",
    "result_targets",
]

#: Camera (elevation, azimuth) in degrees, the same for every 3D picture unless asked.
DEFAULT_VIEW = (24.0, -58.0)
#: Most triangles drawn per mesh; bigger meshes are decimated by vertex clustering.
MAX_MESH_FACES = 4000
#: Grids up to this size also show every free movement point (as in the paper's Figure 3).
SHOW_POINTS_UP_TO = 1500

_OBSTACLE_COLOURS = ("#7a9cc6", "#e0a458", "#8fbf8f", "#c78fc7", "#d98880", "#9fb7b9")
_PATH_COLOUR = "#c0392b"
_DPI = 130


# ----------------------------------------------------------------------------- geometry


def decimate(vertices: NDArray[np.float64], faces: NDArray[np.integer],
             max_faces: int = MAX_MESH_FACES) -> NDArray[np.float64]:
    """Triangles ``(F, 3, 3)`` of a mesh with at most ``max_faces`` faces.

    Vertex clustering: vertices are snapped to ever coarser cubes (their mean stands for
    the cube) until few enough non-degenerate, distinct triangles remain. Enough for a
    picture; the planner always uses the full mesh.
    """
    v = np.asarray(vertices, np.float64)
    f = np.asarray(faces, np.int64)
    if len(f) <= max_faces:
        return v[f]
    lo = v.min(axis=0)
    extent = float(np.max(v.max(axis=0) - lo)) or 1.0
    for k in (256, 160, 112, 80, 56, 40, 28, 20, 14, 10):
        cell = extent / k
        key = np.floor((v - lo) / cell).astype(np.int64)
        uniq, inv = np.unique(key, axis=0, return_inverse=True)
        inv = inv.reshape(-1)
        counts = np.bincount(inv, minlength=len(uniq)).astype(np.float64)
        centre = np.zeros((len(uniq), 3))
        for axis in range(3):
            centre[:, axis] = np.bincount(inv, weights=v[:, axis], minlength=len(uniq))
        centre /= counts[:, None]
        g = inv[f]
        keep = (g[:, 0] != g[:, 1]) & (g[:, 1] != g[:, 2]) & (g[:, 0] != g[:, 2])
        g = g[keep]
        _, first = np.unique(np.sort(g, axis=1), axis=0, return_index=True)
        g = g[np.sort(first)]
        if len(g) <= max_faces:
            return centre[g]
    step = math.ceil(len(f) / max_faces)
    return v[f[::step]]


def _box_triangles(lo: NDArray[np.float64], hi: NDArray[np.float64]) -> NDArray[np.float64]:
    import trimesh

    box = trimesh.creation.box(bounds=np.array([lo, hi], np.float64))
    return np.asarray(box.vertices)[np.asarray(box.faces)]


def _sphere_triangles(center: NDArray[np.float64], radius: float) -> NDArray[np.float64]:
    import trimesh

    ball = trimesh.creation.icosphere(subdivisions=3, radius=max(float(radius), 1e-9))
    return np.asarray(ball.vertices)[np.asarray(ball.faces)] + np.asarray(center, np.float64)


def _cylinder_triangles(center: NDArray[np.float64], radius: float, height: float,
                        axis: str) -> NDArray[np.float64]:
    import trimesh

    cyl = trimesh.creation.cylinder(radius=float(radius), height=float(height), sections=40)
    tri = np.asarray(cyl.vertices)[np.asarray(cyl.faces)]  # axis along z
    if axis == "x":
        tri = tri[..., [2, 0, 1]]
    elif axis == "y":
        tri = tri[..., [1, 2, 0]]
    return tri + np.asarray(center, np.float64)


def obstacle_triangles(obstacle: Any, *, max_faces: int = MAX_MESH_FACES
                       ) -> tuple[str, NDArray[np.float64] | None]:
    """The kind of an obstacle and its surface as triangles ``(F, 3, 3)``.

    Point obstacles have no surface (``None``); they are drawn as dots.
    """
    mesh = getattr(obstacle, "mesh", None)
    if mesh is not None:
        source = getattr(obstacle, "source", None)
        name = getattr(source, "name", None) or "mesh"
        return f"mesh {name}", decimate(np.asarray(mesh.vertices), np.asarray(mesh.faces),
                                        max_faces)
    if hasattr(obstacle, "indices"):
        return "points", None
    if hasattr(obstacle, "height"):
        return "cylinder", _cylinder_triangles(obstacle.center, obstacle.radius,
                                               obstacle.height, obstacle.axis)
    if hasattr(obstacle, "radius"):
        return "sphere", _sphere_triangles(obstacle.center, obstacle.radius)
    if hasattr(obstacle, "min") and hasattr(obstacle, "max"):
        return "box", _box_triangles(np.asarray(obstacle.min), np.asarray(obstacle.max))
    raise TypeError(f"cannot draw obstacle {type(obstacle).__name__}")


# ----------------------------------------------------------------------------- targets


def _leg_lengths_optimum(result: Mapping[str, Any]) -> tuple[float, float | None]:
    legs = result.get("legs") or []
    opt = [leg.get("optimum") for leg in legs]
    optimum = float(sum(opt)) if opt and all(o is not None for o in opt) else None
    return float(result.get("length", float("nan"))), optimum


def result_targets(grid: Any, result: Mapping[str, Any]) -> list[tuple[int, NDArray[np.float64]]]:
    """The target points of a result, in visiting order: ``(input index, xyz)`` pairs.

    Uses ``result["targets"]`` (world coordinates in input order) when present; otherwise
    each leg's first and last grid point, snapped to the nearest path waypoint within one
    cell (the path starts and ends exactly on the targets).
    """
    legs = list(result.get("legs") or [])
    path = np.asarray(result.get("waypoints") or np.zeros((0, 3)), np.float64).reshape(-1, 3)
    if "targets" in result and result["targets"] is not None:
        xyz = np.asarray(result["targets"], np.float64).reshape(-1, 3)
        order = [int(i) for i in result.get("order") or range(len(xyz))]
        return [(i, xyz[i]) for i in order if 0 <= i < len(xyz)]
    if not legs or not all(leg.get("points") for leg in legs):
        return []  # a failed run: no path to take the targets from
    pitch = float(np.max(np.asarray(grid.pitch)))

    def snap(point_number: int) -> NDArray[np.float64]:
        p = np.asarray(grid.points[int(point_number) - 1], np.float64)
        if len(path):
            d = np.linalg.norm(path - p, axis=1)
            j = int(np.argmin(d))
            if d[j] <= pitch:
                return path[j]
        return p

    out = [(int(legs[0]["from"]), snap(legs[0]["points"][0]))]
    for leg in legs:
        out.append((int(leg["to"]), snap(leg["points"][-1])))
    if result.get("closed") and len(out) > 1 and out[-1][0] == out[0][0]:
        out.pop()
    return out


def _target_point_numbers(result: Mapping[str, Any]) -> dict[int, int]:
    numbers: dict[int, int] = {}
    for leg in result.get("legs") or []:
        if not leg.get("points"):
            continue
        numbers.setdefault(int(leg["from"]), int(leg["points"][0]))
        numbers.setdefault(int(leg["to"]), int(leg["points"][-1]))
    return numbers


def _order_text(result: Mapping[str, Any]) -> str:
    order = [int(i) + 1 for i in result.get("order") or []]
    if result.get("closed") and order:
        order.append(order[0])
    return "\u2192".join(str(i) for i in order)


# ----------------------------------------------------------------------------- 3D space


def _box_edges(lo: NDArray[np.float64], hi: NDArray[np.float64]) -> list[NDArray[np.float64]]:
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])
    edges = []
    for a in range(8):
        for b in range(a + 1, 8):
            if np.count_nonzero(corners[a] != corners[b]) == 1:
                edges.append(corners[[a, b]])
    return edges


def plot_space(scene: Any, grid: Any, result: Mapping[str, Any], path: str | Path, *,
               title: str | None = None, view: tuple[float, float] | None = None) -> Path:
    """Draw the 3D operating space with obstacles, numbered targets and the path.

    Parameters
    ----------
    scene : geometry.scene.Scene
        The obstacles (meshes as surfaces, boxes/cylinders/spheres as surfaces, point
        obstacles as black dots as in the paper's Figure 7).
    grid : geometry.grid.Grid
        The scene's grid (point coordinates, pitch).
    result : dict
        The result document of :func:`service.planning.run_plan`.
    path : str or Path
        PNG file to write (its folder must exist).
    title : str, optional
        First title line; the mode, length and gap are added below it.
    view : (elev, azim), optional
        Camera in degrees; :data:`DEFAULT_VIEW` when omitted, so two pictures of one scene
        share the camera.

    Returns
    -------
    Path
        The written file.
    """
    path = Path(path)
    lo = np.asarray(scene.workspace_min, np.float64)
    hi = np.asarray(scene.workspace_max, np.float64)
    extent = hi - lo
    fig = plt.figure(figsize=(8.4, 7.4), dpi=_DPI)
    ax: Any = fig.add_subplot(projection="3d")
    ax.computed_zorder = False
    elev, azim = view if view is not None else DEFAULT_VIEW
    ax.view_init(elev=elev, azim=azim)
    light = LightSource(azdeg=azim + 120.0, altdeg=50.0)

    for edge in _box_edges(lo, hi):
        ax.plot(edge[:, 0], edge[:, 1], edge[:, 2], color="0.55", lw=0.7, zorder=1)

    # Free movement points of small grids (paper Figure 3) and point obstacles (Figure 7).
    points = np.asarray(grid.points, np.float64)
    free = np.asarray(grid.obs).astype(bool)
    if len(points) <= SHOW_POINTS_UP_TO:
        ax.scatter(points[free, 0], points[free, 1], points[free, 2], s=7, color="0.6",
                   alpha=0.6, depthshade=False, zorder=2, label="movement points")
    handles: dict[str, Any] = {}
    tri_all: list[NDArray[np.float64]] = []
    col_all: list[NDArray[np.float64]] = []
    point_obstacles: list[NDArray[np.int64]] = []
    colour_index = 0
    for ob in scene.obstacles:
        kind, tri = obstacle_triangles(ob)
        if tri is None:
            point_obstacles.append(np.asarray(ob.indices, np.int64))
            continue
        inside = np.any(np.all((tri >= lo - 1e-9) & (tri <= hi + 1e-9), axis=2), axis=1)
        tri = tri[inside]
        if not len(tri):
            continue
        colour = _OBSTACLE_COLOURS[colour_index % len(_OBSTACLE_COLOURS)]
        colour_index += 1
        tri_all.append(tri)
        col_all.append(np.tile(to_rgba(colour, 0.55), (len(tri), 1)))
        handles.setdefault(kind, plt.Rectangle((0, 0), 1, 1, fc=colour, alpha=0.7))
    if tri_all:
        tris = np.concatenate(tri_all)
        coll = Poly3DCollection(list(tris), facecolors=np.concatenate(col_all), shade=True,
                                lightsource=light, linewidths=0.0, zorder=3)
        ax.add_collection3d(coll)
    if point_obstacles:
        idx = np.unique(np.concatenate(point_obstacles))
        p = points[idx]
        handles["point obstacles"] = ax.scatter(p[:, 0], p[:, 1], p[:, 2], s=42, color="black",
                                                depthshade=False, zorder=4)

    wp = np.asarray(result.get("waypoints") or np.zeros((0, 3)), np.float64).reshape(-1, 3)
    if len(wp):
        (line,) = ax.plot(wp[:, 0], wp[:, 1], wp[:, 2], color=_PATH_COLOUR, lw=2.4,
                          zorder=6, solid_capstyle="round")
        floor = np.full(len(wp), lo[2])
        ax.plot(wp[:, 0], wp[:, 1], floor, color="0.35", lw=1.0, ls=(0, (3, 2)), alpha=0.6,
                zorder=2)
        if len(wp) <= 400:
            ax.scatter(wp[:, 0], wp[:, 1], wp[:, 2], s=9, color=_PATH_COLOUR,
                       depthshade=False, zorder=6)
        handles["path"] = line

    targets = result_targets(grid, result)
    numbers = _target_point_numbers(result)
    show_numbers = len(points) <= SHOW_POINTS_UP_TO
    seen: set[int] = set()
    offset = 0.025 * float(np.max(extent))
    for rank, (i, xyz) in enumerate(targets):
        if i in seen:
            continue
        seen.add(i)
        first = rank == 0
        ax.plot([xyz[0], xyz[0]], [xyz[1], xyz[1]], [lo[2], xyz[2]], color="0.45", lw=0.8,
                ls=":", zorder=2)
        ax.scatter([xyz[0]], [xyz[1]], [xyz[2]], s=130, marker="o",
                   color="#27ae60" if first else "#1f4e99", edgecolors="white",
                   linewidths=1.4, depthshade=False, zorder=7)
        label = f"{i + 1}"
        if show_numbers and i in numbers:
            label += f" (#{numbers[i]})"
        ax.text(xyz[0] + offset, xyz[1] + offset, xyz[2] + offset, label, fontsize=11,
                fontweight="bold", color="#111111", zorder=8,
                bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none",
                      "alpha": 0.75})
    if targets:
        handles["targets (input numbers)"] = plt.Line2D(
            [], [], marker="o", ls="", color="#1f4e99", markeredgecolor="white", ms=9)

    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(tuple(float(e) for e in np.maximum(extent, 1e-9 + 0.05 * extent.max())))
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    ax.tick_params(labelsize=8)
    length, optimum = _leg_lengths_optimum(result)
    mode = result.get("mode", "manual")
    lines = [title] if title else []
    sub = f"{mode} mode"
    if mode == "auto" and result.get("order"):
        sub += f", order {_order_text(result)}"
    sub += f" \u2014 length {length:.4g}"
    grid_length = result.get("grid_length")
    if optimum and grid_length is not None:
        gap = float(grid_length) / optimum - 1.0
        gap = 0.0 if abs(gap) < 1e-9 else gap
        smoothed = abs(float(grid_length) - length) > 1e-9 * max(1.0, length)
        sub += (f"\n{'smoothed from ' if smoothed else ''}grid path {float(grid_length):.4g}, "
                f"grid optimum {optimum:.4g} (gap {100 * gap:.1f}%)")
    lines.append(sub)
    ax.set_title("\n".join(lines), fontsize=11)
    if handles:
        ax.legend(list(handles.values()), list(handles.keys()), loc="upper left",
                  fontsize=8, framealpha=0.85)
    fig.subplots_adjust(left=0.0, right=0.97, bottom=0.03, top=0.92)
    return _save(fig, path)


# ----------------------------------------------------------------------------- diagrams


def _history(values: Sequence[Any] | None) -> NDArray[np.float64]:
    return np.array([np.nan if v is None else float(v) for v in (values or [])], np.float64)


def _running_min(h: NDArray[np.float64]) -> NDArray[np.float64]:
    out = np.where(np.isnan(h), np.inf, h)
    out = np.minimum.accumulate(out) if len(out) else out
    return np.where(np.isinf(out), np.nan, out)


def plot_ddiag(result: Mapping[str, Any], path: str | Path, *, title: str | None = None
               ) -> Path:
    """Ddiag (paper 2.2.9): the best length of each colony for each leg.

    One panel per leg with the colony's best (dots and line), the best so far (step) and
    the grid optimum (dashed).
    """
    legs = list(result.get("legs") or [])
    n = max(len(legs), 1)
    ncols = 1 if n == 1 else 2 if n <= 4 else 3
    nrows = math.ceil(n / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.6 * ncols, 3.1 * nrows + 0.6),
                             dpi=_DPI, squeeze=False)
    for k, ax in enumerate(axes.flat):
        if k >= len(legs):
            ax.set_visible(False)
            continue
        leg = legs[k]
        h = _history(leg.get("history"))
        x = np.arange(1, len(h) + 1)
        ax.plot(x, h, "-o", color="#2e86c1", lw=1.2, ms=2.5, label="best of colony")
        ax.step(x, _running_min(h), where="post", color="#1b4f72", lw=1.0, alpha=0.7,
                label="best so far")
        opt = leg.get("optimum")
        if opt is not None and math.isfinite(float(opt)):
            ax.axhline(float(opt), color="black", ls="--", lw=1.2,
                       label=f"grid optimum {float(opt):.4g}")
        ax.set_title(f"leg {int(leg['from']) + 1} \u2192 {int(leg['to']) + 1}: "
                     f"length {float(leg.get('length', np.nan)):.4g} "
                     f"(gap {100 * float(leg.get('gap', 0.0)):.1f}%)", fontsize=10)
        ax.set_xlabel("colony")
        ax.set_ylabel("path length")
        ax.grid(alpha=0.3)
        if len(h) == 0:
            ax.text(0.5, 0.5, "no colony history\n(exact solver)", ha="center",
                    va="center", transform=ax.transAxes, color="0.4")
        ax.legend(fontsize=7, loc="upper right")
    fig.suptitle(title or f"Ddiag \u2014 best path length per colony ({result.get('mode')} "
                 f"mode, preset {result.get('preset')})", fontsize=11)
    fig.tight_layout()
    return _save(fig, Path(path))


def plot_tsp(result: Mapping[str, Any], path: str | Path, *, title: str | None = None) -> Path:
    """tspDdiag (paper 2.2.10): the best order length of each TSP colony.

    The Held-Karp optimum (``result["optimal_order_length"]``) is the dashed line.
    """
    h = _history(result.get("tsp_history"))
    x = np.arange(1, len(h) + 1)
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=_DPI)
    ax.plot(x, h, "-o", color="#8e44ad", lw=1.2, ms=3, label="best order of colony")
    if len(h):
        ax.step(x, _running_min(h), where="post", color="#4a235a", lw=1.0, alpha=0.7,
                label="best so far")
    opt = result.get("optimal_order_length")
    if opt is not None and math.isfinite(float(opt)):
        ax.axhline(float(opt), color="black", ls="--", lw=1.2,
                   label=f"Held-Karp optimum {float(opt):.4g}")
    if len(h) == 0:
        ax.text(0.5, 0.5, "no TSP colonies", ha="center", va="center",
                transform=ax.transAxes, color="0.4")
    ax.set_xlabel("colony")
    ax.set_ylabel("order length (sum of Dtsp entries)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    ax.set_title(title or f"tspDdiag \u2014 order {_order_text(result)}", fontsize=11)
    fig.tight_layout()
    return _save(fig, Path(path))


def plot_convergence(curves: Mapping[str, Sequence[float]], path: str | Path, *,
                     optimum: float | None = None, title: str = "",
                     bands: Mapping[str, tuple[Sequence[float], Sequence[float]]] | None = None,
                     ylabel: str = "best path length of the colony (median over seeds)",
                     log_x: bool = True) -> Path:
    """A sweep's convergence figure (paper Figures 12-15): one curve per parameter value.

    Parameters
    ----------
    curves : mapping of label to (colonies,) lengths
        E.g. ``{"w1 = 0.5": [...], ...}``, median best length per colony.
    optimum : float, optional
        The grid optimum (dashed line).
    bands : mapping of label to (low, high), optional
        A shaded band per curve (e.g. the quartiles over seeds).
    log_x : bool
        Colonies on a log axis (the early colonies, where the curves differ, get the room).
    """
    fig, ax = plt.subplots(figsize=(7.6, 4.6), dpi=_DPI)
    cmap = plt.get_cmap("viridis")
    labels = list(curves)
    for k, label in enumerate(labels):
        y = _history(list(curves[label]))
        x = np.arange(1, len(y) + 1)
        colour = cmap(k / max(len(labels) - 1, 1) * 0.9)
        ax.plot(x, y, color=colour, lw=1.6, label=label)
        if bands and label in bands:
            low, high = bands[label]
            ax.fill_between(x, _history(list(low)), _history(list(high)), color=colour,
                            alpha=0.08, lw=0)
    if optimum is not None and math.isfinite(optimum):
        ax.axhline(optimum, color="black", ls="--", lw=1.2, label=f"grid optimum {optimum:.4g}")
    n = max((len(c) for c in curves.values()), default=0)
    if log_x and n > 12:
        ax.set_xscale("log")
        ticks = [t for t in (1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000) if t <= n]
        ax.set_xticks(ticks, [str(t) for t in ticks])
        ax.set_xlim(1, n)
    ax.set_xlabel("colony" + (" (log scale)" if log_x and n > 12 else ""))
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, ncol=2 if len(labels) > 4 else 1)
    ax.set_title(title, fontsize=11)
    fig.tight_layout()
    return _save(fig, Path(path))


# ----------------------------------------------------------------------------- all


def plot_result(scene: Any, grid: Any, result: Mapping[str, Any], out_dir: str | Path, *,
                prefix: str = "", title: str | None = None,
                view: tuple[float, float] | None = None) -> list[Path]:
    """Write every picture of one result into ``out_dir`` and return their paths.

    ``{prefix}space-{mode}.png`` (the 3D view), ``{prefix}ddiag-{mode}.png`` and, in auto mode,
    ``{prefix}tspddiag.png``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    mode = str(result.get("mode", "manual"))
    files = [plot_space(scene, grid, result, out / f"{prefix}space-{mode}.png", title=title,
                        view=view),
             plot_ddiag(result, out / f"{prefix}ddiag-{mode}.png",
                        title=None if title is None else f"Ddiag \u2014 {title} ({mode})")]
    if mode == "auto" or result.get("tsp_history"):
        files.append(plot_tsp(result, out / f"{prefix}tspddiag.png",
                              title=None if title is None else f"tspDdiag \u2014 {title}"))
    return files


def _save(fig: Figure, path: Path) -> Path:
    fig.savefig(path, format="png")
    plt.close(fig)
    return path
