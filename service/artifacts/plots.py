"""The pictures: the 3D operating space (paper Figure 8), Ddiag and tspDdiag, sweep curves.

Every function takes plain data (a :class:`geometry.scene.Scene`, a
:class:`geometry.grid.Grid`, a plan's ``PlanReport.to_doc()``) and writes one PNG with the Agg
backend, so ``plan --plot``, ``replay --plot``, ``demo`` and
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
    "TOUCHING",
    "clearance_text",
    "length_text",
    "obstacle_triangles",
    "plot_convergence",
    "plot_ddiag",
    "plot_result",
    "plot_space",
    "plot_tsp",
    "result_targets",
    "scene_units",
]

#: Camera (elevation, azimuth) in degrees: the one camera of every 3D picture (``antpath plan
#: --plot``, ``antpath replay --plot``, ``antpath demo``) unless a caller asks for another.
DEFAULT_VIEW = (40.0, -75.0)
#: A clearance below one micrometre is written as this (in a unitless scene: below 1e-6).
TOUCHING = "touching (< 1 \u00b5m)"
#: Most triangles drawn per mesh; bigger meshes are decimated by vertex clustering.
MAX_MESH_FACES = 4000
#: Longest order written out in a title; longer ones show their ends.
MAX_ORDER_TEXT = 16
#: Most leg panels in Ddiag (an auto plan has up to 999 legs): those with a colony history
#: and the largest gaps.
MAX_DDIAG_PANELS = 12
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


# ----------------------------------------------------------------------------- numbers


def scene_units(scene: Any, units: str | None = None) -> str:
    """The length unit the pictures write.

    ``units`` when given, else the scene's own (``scene.units``, ``"m"`` or ``"mm"``, when
    the scene states it), else ``""`` (unitless, the paper's semantics).
    """
    if units is None:
        units = getattr(scene, "units", None) or ""
    if not isinstance(units, str):
        raise TypeError(f"units must be a string such as 'm' or 'mm', got {units!r}")
    return units


def length_text(x: Any, units: str = "") -> str:
    """A length for people: 4 decimals and the unit (``1.9256 m``; ``-`` when unknown)."""
    if x is None or not math.isfinite(float(x)):
        return "-"
    return f"{float(x):.4f}" + (f" {units}" if units else "")


def clearance_text(x: Any, units: str = "") -> str:
    """A clearance for people: :data:`TOUCHING` below a micrometre, else a short number.

    3 significant digits in millimetres for a scene in metres or millimetres (``2.5 mm``,
    ``145 mm``; metres from 1 m on), 4 significant digits in a unitless scene
    (``touching (< 1e-06)`` below 1e-6).
    """
    if x is None or not math.isfinite(float(x)):
        return "-"
    x = float(x)
    metres = {"m": 1.0, "mm": 1e-3}.get(units)
    if metres is None:
        if x < 1e-6:
            return "touching (< 1e-06)"
        return f"{x:.4g}" + (f" {units}" if units else "")
    si = x * metres
    if si < 1e-6:
        return TOUCHING
    return f"{si:.4g} m" if si >= 1.0 else f"{si * 1000.0:.3g} mm"


def _axis_label(axis: str, units: str) -> str:
    return f"{axis} ({units})" if units else axis


def _order_solved_exactly(result: Mapping[str, Any]) -> bool:
    """Auto mode whose order Held-Karp solved exactly, with no order colonies to draw."""
    return (result.get("mode") == "auto" and not result.get("tsp_history")
            and bool(result.get("optimal_order_exact")))


HELD_KARP = "order solved exactly by Held-Karp"


def _order_text(result: Mapping[str, Any]) -> str:
    order = [int(i) + 1 for i in result.get("order") or []]
    if result.get("closed") and order:
        order.append(order[0])
    if len(order) > MAX_ORDER_TEXT:  # 1,000 targets: the ends and the count
        head = "\u2192".join(str(i) for i in order[:6])
        tail = "\u2192".join(str(i) for i in order[-3:])
        return f"{head}\u2192\u2026\u2192{tail} ({len(result.get('order') or [])} stops)"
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


def tightest_point(world: Any, path: NDArray[np.float64], *, samples: int = 400,
                   refine: int = 12) -> tuple[NDArray[np.float64], float] | None:
    """Where along ``path`` the tool comes closest to an obstacle, and its clearance there.

    The path is sampled (at most ``samples`` points, evenly by length); the ``refine``
    samples with the smallest cheap clearance bound (``World.margins``) are measured exactly
    with ``World.certify`` (FCL) and the smallest wins. For the picture only: the certified
    ``min_clearance`` of the result is the number printed.
    """
    path = np.asarray(path, np.float64).reshape(-1, 3)
    if len(path) == 0:
        return None
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    total = float(seg.sum())
    if total <= 0.0 or len(path) == 1:
        pts = path[:1]
    else:
        s = np.linspace(0.0, total, samples)
        cum = np.concatenate([[0.0], np.cumsum(seg)])
        pts = np.stack([np.interp(s, cum, path[:, k]) for k in range(3)], axis=1)
        pts = np.concatenate([pts, path])
    bound = np.asarray(world.margins(pts), np.float64)
    if not np.isfinite(bound).any():
        return None  # no obstacle
    best: tuple[NDArray[np.float64], float] | None = None
    for i in np.argsort(bound, kind="stable")[:refine]:
        cert = world.certify(pts[i][None, :])
        c = float(cert.waypoint_clearance[0])
        if best is None or c < best[1]:
            best = (pts[i], c)
    return best


def _light(colour: str, amount: float) -> tuple[float, float, float, float]:
    r, g, b, _ = to_rgba(colour)
    return (1 - amount + amount * r, 1 - amount + amount * g, 1 - amount + amount * b, 1.0)


def _label_offsets(xy: NDArray[np.float64], radius: float) -> list[tuple[float, float]]:
    """Screen offsets (points) for labels at ``xy`` (display units) that do not overlap.

    Each label takes the first of eight directions (and then of the same at twice the
    distance) whose box keeps clear of every marker and every label placed before it;
    when none is clear, the one farthest from its neighbours.
    """
    base = [(1, 1), (1, -1), (-1, 1), (-1, -1), (1.4, 0), (-1.4, 0), (0, 1.4), (0, -1.4)]
    dirs = base + [(2 * a, 2 * b) for a, b in base]
    placed: list[NDArray[np.float64]] = []
    out: list[tuple[float, float]] = []
    for i, p in enumerate(xy):
        others = [m for j, m in enumerate(xy) if j != i]
        best, best_room = dirs[0], -np.inf
        for d in dirs:
            c = p + radius * np.asarray(d, np.float64)
            room = min([np.max(np.abs(c - q)) / 1.6 for q in placed] +
                       [np.max(np.abs(c - m)) / 0.9 for m in others] + [np.inf])
            if room > radius:
                best = d
                break
            if room > best_room:
                best, best_room = d, room
        placed.append(p + radius * np.asarray(best, np.float64))
        out.append((best[0] * 11.0, best[1] * 11.0))
    return out


def _target_labels(result: Mapping[str, Any], targets: list[tuple[int, NDArray[np.float64]]],
                   show_numbers: bool) -> list[tuple[int, NDArray[np.float64], str]]:
    numbers = _target_point_numbers(result)
    seen: set[int] = set()
    out = []
    for i, xyz in targets:
        if i in seen:
            continue
        seen.add(i)
        label = f"{i + 1}"
        if show_numbers and i in numbers:
            label += f" (#{numbers[i]})"
        out.append((i, xyz, label))
    return out


_LABEL_BOX = {"boxstyle": "round,pad=0.15", "fc": "white", "ec": "0.6", "lw": 0.5,
              "alpha": 0.9}
#: A thin leader from each label to its marker, so a label pushed aside still points home.
_LEADER = {"arrowstyle": "-", "color": "0.35", "lw": 0.6, "shrinkA": 0, "shrinkB": 5}


def _draw_labels(ax: Any, fig: Figure, screen: NDArray[np.float64],
                 labels: list[tuple[int, NDArray[np.float64], str]], anchor: Any,
                 fontsize: float) -> None:
    radius = fontsize * fig.dpi / 72.0 * 1.6
    for (_, xyz, text), off in zip(labels, _label_offsets(screen, radius), strict=True):
        ax.annotate(text, xy=anchor(xyz), xytext=off, textcoords="offset points",
                    ha="left" if off[0] > 0 else "right" if off[0] < 0 else "center",
                    va="bottom" if off[1] > 0 else "top" if off[1] < 0 else "center",
                    fontsize=fontsize, fontweight="bold", color="#111111", zorder=9,
                    bbox=_LABEL_BOX, arrowprops=_LEADER)


def _densify(path: NDArray[np.float64], step: float) -> tuple[NDArray[np.float64],
                                                              NDArray[np.int64]]:
    """Points along ``path`` at most ``step`` apart (vertices kept) and their segment index."""
    pts: list[NDArray[np.float64]] = []
    seg: list[NDArray[np.int64]] = []
    for k in range(len(path) - 1):
        a, b = path[k], path[k + 1]
        n = max(int(math.ceil(float(np.linalg.norm(b - a)) / step)), 1)
        t = np.linspace(0.0, 1.0, n + 1)[:-1, None]
        pts.append(a + t * (b - a))
        seg.append(np.full(n, k, np.int64))
    pts.append(path[-1:])
    seg.append(np.array([max(len(path) - 2, 0)], np.int64))
    return np.concatenate(pts), np.concatenate(seg)


def hidden_in_view(points: NDArray[np.float64], triangles: NDArray[np.float64], axes: tuple[
        int, int], depth: int, toward_viewer: float) -> NDArray[np.bool_]:
    """Which ``points`` an obstacle hides in an orthographic view.

    A point is hidden when a triangle covers it in the view's plane (``axes``) and lies
    nearer the viewer along ``depth`` (``toward_viewer`` +1: larger coordinates are nearer,
    -1: smaller are). ``points`` (M, 3), ``triangles`` (T, 3, 3); returns (M,) bool.
    """
    u, v = axes
    hidden = np.zeros(len(points), bool)
    if not len(points) or not len(triangles):
        return hidden
    p = points[:, [u, v]]
    lo, hi = p.min(axis=0), p.max(axis=0)
    t2 = triangles[:, :, [u, v]]
    keep = np.all(t2.max(axis=1) >= lo, axis=1) & np.all(t2.min(axis=1) <= hi, axis=1)
    tris = triangles[keep]
    for start in range(0, len(tris), 512):
        tri = tris[start:start + 512]
        a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
        v0 = (b - a)[:, [u, v]]
        v1 = (c - a)[:, [u, v]]
        den = v0[:, 0] * v1[:, 1] - v1[:, 0] * v0[:, 1]
        ok = np.abs(den) > 1e-15
        if not ok.any():
            continue
        a, v0, v1, den = a[ok], v0[ok], v1[ok], den[ok]
        dw0 = (b[ok] - a)[:, depth]
        dw1 = (c[ok] - a)[:, depth]
        d = p[:, None, :] - a[None, :, [u, v]]                         # (M, T, 2)
        s = (d[..., 0] * v1[None, :, 1] - v1[None, :, 0] * d[..., 1]) / den[None]
        t = (v0[None, :, 0] * d[..., 1] - d[..., 0] * v0[None, :, 1]) / den[None]
        inside = (s >= 0) & (t >= 0) & (s + t <= 1)
        w = a[None, :, depth] + s * dw0[None] + t * dw1[None]
        nearer = toward_viewer * (w - points[:, None, depth]) > 1e-9
        hidden |= np.any(inside & nearer, axis=1)
    return hidden


def _runs(mask: NDArray[np.bool_]) -> list[tuple[int, int, bool]]:
    """Maximal runs ``(start, stop, value)`` of a boolean array (stop inclusive)."""
    out = []
    start = 0
    for i in range(1, len(mask) + 1):
        if i == len(mask) or mask[i] != mask[start]:
            out.append((start, min(i, len(mask) - 1), bool(mask[start])))
            start = i
    return out


def section_segments(triangles: NDArray[np.float64], axis: int, value: float
                     ) -> NDArray[np.float64]:
    """The cut of a triangle soup with the plane ``coordinate[axis] == value``.

    ``triangles`` (T, 3, 3); returns (S, 2, 3) line segments (each crossing triangle gives
    one), the outline of the obstacles' cross-section in that plane.
    """
    if not len(triangles):
        return np.zeros((0, 2, 3))
    d = triangles[:, :, axis] - value                                   # (T, 3)
    above = d > 0
    n_above = above.sum(axis=1)
    crossing = (n_above == 1) | (n_above == 2)
    tri, d, above = triangles[crossing], d[crossing], above[crossing]
    # the lone vertex (the one on its own side of the plane) and the other two
    lone = np.where(above.sum(axis=1) == 1, np.argmax(above, axis=1), np.argmin(above, axis=1))
    rows = np.arange(len(tri))
    i1, i2 = (lone + 1) % 3, (lone + 2) % 3
    p0, p1, p2 = tri[rows, lone], tri[rows, i1], tri[rows, i2]
    d0, d1, d2 = d[rows, lone], d[rows, i1], d[rows, i2]
    a = p0 + (d0 / (d0 - d1))[:, None] * (p1 - p0)
    b = p0 + (d0 / (d0 - d2))[:, None] * (p2 - p0)
    return np.stack([a, b], axis=1)


def _dark(colour: str) -> tuple[float, float, float, float]:
    r, g, b, _ = to_rgba(colour)
    return (0.45 * r, 0.45 * g, 0.45 * b, 1.0)


def _projection(ax: Any, fig: Figure, axes: tuple[int, int], depth: int,
                toward_viewer: float, name: str,
                lo: NDArray[np.float64], hi: NDArray[np.float64],
                obstacles: list[tuple[str, NDArray[np.float64], str]],
                point_obstacles: NDArray[np.float64], wp: NDArray[np.float64],
                labels: list[tuple[int, NDArray[np.float64], str]],
                tight: tuple[NDArray[np.float64], float] | None, first: int | None,
                units: str = "") -> None:
    """One orthographic view: obstacle silhouettes (solid, light), the path, the targets."""
    from matplotlib.collections import PolyCollection

    u, v = axes
    for _kind, tri, colour in obstacles:
        poly = tri[:, :, [u, v]]
        ax.add_collection(PolyCollection(list(poly), facecolors=[_light(colour, 0.55)],
                                         edgecolors="none", zorder=1))
    if tight is not None:
        # the obstacles' cross-section in the plane through the tightest point, across the
        # view: what the path squeezes past there (a slot, a gap), which a silhouette hides
        from matplotlib.collections import LineCollection

        for _kind, tri, colour in obstacles:
            cut = section_segments(tri, depth, float(tight[0][depth]))
            if len(cut):
                ax.add_collection(LineCollection(list(cut[:, :, [u, v]]), colors=[
                    _dark(colour)], linewidths=1.1, zorder=2))
    if len(point_obstacles):
        ax.scatter(point_obstacles[:, u], point_obstacles[:, v], s=22, color="black",
                   zorder=2)
    if len(wp) > 1:
        # Occlusion, which the 3D view lacks: parts of the path behind an obstacle (seen
        # from this side) are dashed over its silhouette, the rest is drawn in front.
        step = float(np.max(hi - lo)) / 300.0
        dense, _ = _densify(wp, step)
        tris = np.concatenate([t for _, t, _ in obstacles]) if obstacles else np.zeros((0, 3, 3))
        hid = hidden_in_view(dense, tris, (u, v), depth, toward_viewer)
        for a, b, hidden in _runs(hid):
            seg = dense[a:b + 1]
            if hidden:
                ax.plot(seg[:, u], seg[:, v], color=_PATH_COLOUR, lw=1.4, ls=(0, (2.5, 1.5)),
                        alpha=0.9, zorder=2)
            else:
                ax.plot(seg[:, u], seg[:, v], color="white", lw=4.0, zorder=3,
                        solid_capstyle="round")
                ax.plot(seg[:, u], seg[:, v], color=_PATH_COLOUR, lw=1.8, zorder=4,
                        solid_capstyle="round")
    if labels:
        xyz = np.array([t[1] for t in labels])
        colours = ["#27ae60" if t[0] == first else "#1f4e99" for t in labels]
        ax.scatter(xyz[:, u], xyz[:, v], s=55, color=colours, edgecolors="white",
                   linewidths=1.0, zorder=6)
    if tight is not None:
        ax.scatter([tight[0][u]], [tight[0][v]], s=120, marker="*", color="#f1c40f",
                   edgecolors="black", linewidths=0.7, zorder=5)
    ax.set_xlim(lo[u], hi[u])
    ax.set_ylim(lo[v], hi[v])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(_axis_label("xyz"[u], units), labelpad=1)
    ax.set_ylabel(_axis_label("xyz"[v], units), labelpad=1)
    ax.tick_params(labelsize=7)
    ax.grid(alpha=0.25)
    if tight is not None:
        at = f"{float(tight[0][depth]):.4g}" + (f" {units}" if units else "")
        name += f"\ndark outline: section at {'xyz'[depth]} = {at} through \u2605"
    ax.set_title(name, fontsize=9)
    if labels:
        fig.canvas.draw_idle()
        xyz = np.array([t[1] for t in labels])
        screen = ax.transData.transform(xyz[:, [u, v]])
        _draw_labels(ax, fig, screen, labels, lambda p: (p[u], p[v]), 8)


def plot_space(scene: Any, grid: Any, result: Mapping[str, Any], path: str | Path, *,
               title: str | None = None, view: tuple[float, float] | None = None,
               world: Any = None, units: str | None = None) -> Path:
    """Draw the operating space: a 3D view with a top and a side view beside it.

    Matplotlib's 3D view has no occlusion, so a path that passes under, over or beside an
    obstacle can look as if it ran through it; the top (x-y) and side (x-z) projections
    beside it show where it really goes. Obstacles are solid silhouettes there; the target
    numbers are placed so they do not overlap; a star marks where the tool comes closest to
    an obstacle, with the certified minimum clearance in the title.

    Parameters
    ----------
    scene : geometry.scene.Scene
        The obstacles (meshes as surfaces, boxes/cylinders/spheres as surfaces, point
        obstacles as black dots as in the paper's Figure 7).
    grid : geometry.grid.Grid
        The scene's grid (point coordinates, pitch).
    result : dict
        The result document of :func:`service.planning.plan_report` (``to_doc()``).
    path : str or Path
        PNG file to write (its folder must exist).
    title : str, optional
        First title line; the mode, length and gap are added below it.
    view : (elev, azim), optional
        Camera in degrees; :data:`DEFAULT_VIEW` when omitted, so two pictures of one scene
        share the camera.
    world : geometry.collision.World, optional
        The scene's collision world (to find the tightest point); built when omitted.
    units : str, optional
        The length unit on the axes and in the numbers (``"m"``, ``"mm"``); the scene's own
        when omitted (:func:`scene_units`), none for a unitless scene.

    Returns
    -------
    Path
        The written file.
    """
    path = Path(path)
    units = scene_units(scene, units)
    lo = np.asarray(scene.workspace_min, np.float64)
    hi = np.asarray(scene.workspace_max, np.float64)
    extent = hi - lo
    fig = plt.figure(figsize=(12.6, 7.6), dpi=_DPI)
    gs = fig.add_gridspec(2, 2, width_ratios=(1.2, 1.0), left=0.0, right=0.985,
                          bottom=0.06, top=0.83, wspace=0.02, hspace=0.36)
    ax: Any = fig.add_subplot(gs[:, 0], projection="3d")
    top = fig.add_subplot(gs[0, 1])
    side = fig.add_subplot(gs[1, 1])
    ax.computed_zorder = False
    elev, azim = view if view is not None else DEFAULT_VIEW
    ax.view_init(elev=elev, azim=azim)
    light = LightSource(azdeg=azim + 120.0, altdeg=50.0)

    for edge in _box_edges(lo, hi):
        ax.plot(edge[:, 0], edge[:, 1], edge[:, 2], color="0.55", lw=0.7, zorder=1)

    # Free movement points of small grids (paper Figure 3) and point obstacles (Figure 7).
    points = np.asarray(grid.points, np.float64)
    free = np.asarray(grid.obs).astype(bool)
    handles: dict[str, Any] = {}
    show_numbers = len(points) <= SHOW_POINTS_UP_TO
    if show_numbers:
        handles["free movement points"] = ax.scatter(
            points[free, 0], points[free, 1], points[free, 2], s=7, color="0.6", alpha=0.6,
            depthshade=False, zorder=2)
    obstacles: list[tuple[str, NDArray[np.float64], str]] = []
    point_obstacles: list[NDArray[np.int64]] = []
    for ob in scene.obstacles:
        kind, tri = obstacle_triangles(ob)
        if tri is None:
            point_obstacles.append(np.asarray(ob.indices, np.int64))
            continue
        inside = np.any(np.all((tri >= lo - 1e-9) & (tri <= hi + 1e-9), axis=2), axis=1)
        tri = tri[inside]
        if not len(tri):
            continue
        colour = _OBSTACLE_COLOURS[len(obstacles) % len(_OBSTACLE_COLOURS)]
        obstacles.append((kind, tri, colour))
        handles.setdefault(kind, plt.Rectangle((0, 0), 1, 1, fc=colour, alpha=0.7))
    if obstacles:
        tris = np.concatenate([t for _, t, _ in obstacles])
        cols = np.concatenate([np.tile(to_rgba(c, 0.42), (len(t), 1)) for _, t, c in obstacles])
        ax.add_collection3d(Poly3DCollection(list(tris), facecolors=cols, shade=True,
                                             lightsource=light, linewidths=0.0, zorder=3))
    blocked_points = np.zeros((0, 3))
    if point_obstacles:
        blocked_points = points[np.unique(np.concatenate(point_obstacles))]
        handles["point obstacles"] = ax.scatter(
            blocked_points[:, 0], blocked_points[:, 1], blocked_points[:, 2], s=42,
            color="black", depthshade=False, zorder=4)

    wp = np.asarray(result.get("waypoints") or np.zeros((0, 3)), np.float64).reshape(-1, 3)
    if len(wp):
        ax.plot(wp[:, 0], wp[:, 1], wp[:, 2], color="white", lw=4.6, zorder=5,
                solid_capstyle="round")
        (line,) = ax.plot(wp[:, 0], wp[:, 1], wp[:, 2], color=_PATH_COLOUR, lw=2.4,
                          zorder=6, solid_capstyle="round")
        floor = np.full(len(wp), lo[2])
        (shadow,) = ax.plot(wp[:, 0], wp[:, 1], floor, color="0.35", lw=1.0, ls=(0, (3, 2)),
                            alpha=0.6, zorder=2)
        handles["path"] = line
        handles["path's shadow on the floor"] = shadow
        handles["path hidden behind an obstacle (side views)"] = plt.Line2D(
            [], [], color=_PATH_COLOUR, lw=1.4, ls=(0, (2.5, 1.5)))

    tight = None
    if len(wp) and obstacles + point_obstacles:
        if world is None:
            from antpath.geometry.collision import World

            world = World(scene)
        tight = tightest_point(world, wp)
    clearance = result.get("min_clearance")
    if tight is not None:
        said = clearance_text(clearance, units)
        handles[f"tightest point: {said}" if said.startswith("touching") else
                f"tightest point: clearance {said}"] = ax.scatter(
            [tight[0][0]], [tight[0][1]], [tight[0][2]], s=160, marker="*", color="#f1c40f",
            edgecolors="black", linewidths=0.7, depthshade=False, zorder=6.5)

    targets = result_targets(grid, result)
    labels = _target_labels(result, targets, show_numbers)
    first = targets[0][0] if targets else None
    for i, xyz, _ in labels:
        ax.plot([xyz[0], xyz[0]], [xyz[1], xyz[1]], [lo[2], xyz[2]], color="0.45", lw=0.8,
                ls=":", zorder=2)
        ax.scatter([xyz[0]], [xyz[1]], [xyz[2]], s=130, marker="o",
                   color="#27ae60" if i == first else "#1f4e99", edgecolors="white",
                   linewidths=1.4, depthshade=False, zorder=7)
    if labels:
        handles["start"] = plt.Line2D([], [], marker="o", ls="", color="#27ae60",
                                      markeredgecolor="white", ms=9)
        handles["waypoints, numbered from 1 (#point)" if show_numbers else
                "waypoints, numbered from 1"] = plt.Line2D(
            [], [], marker="o", ls="", color="#1f4e99", markeredgecolor="white", ms=9)

    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(tuple(float(e) for e in np.maximum(extent, 1e-9 + 0.05 * extent.max())))
    ax.set_xlabel(_axis_label("x", units))
    ax.set_ylabel(_axis_label("y", units))
    ax.set_zlabel(_axis_label("z", units))
    ax.tick_params(labelsize=8)
    if labels:
        from mpl_toolkits.mplot3d import proj3d

        fig.canvas.draw()
        xyz = np.array([t[1] for t in labels])
        x2, y2, _ = proj3d.proj_transform(xyz[:, 0], xyz[:, 1], xyz[:, 2], ax.get_proj())
        screen = ax.transData.transform(np.column_stack([x2, y2]))
        radius = 11 * fig.dpi / 72.0 * 1.6
        for (_, p, text), off in zip(labels, _label_offsets(screen, radius), strict=True):
            px, py, _ = proj3d.proj_transform(p[0], p[1], p[2], ax.get_proj())
            ax.annotate(text, xy=(px, py), xytext=off, textcoords="offset points",
                        ha="left" if off[0] > 0 else "right" if off[0] < 0 else "center",
                        va="bottom" if off[1] > 0 else "top" if off[1] < 0 else "center",
                        fontsize=11, fontweight="bold", color="#111111", zorder=9,
                        bbox=_LABEL_BOX, arrowprops=_LEADER)

    _projection(top, fig, (0, 1), 2, 1.0, "top view (x-y, looking down)", lo, hi, obstacles,
                blocked_points, wp, labels, tight, first, units)
    _projection(side, fig, (0, 2), 1, -1.0, "side view (x-z, looking along +y)", lo, hi,
                obstacles, blocked_points, wp, labels, tight, first, units)

    length, optimum = _leg_lengths_optimum(result)
    mode = result.get("mode", "manual")
    lines = [title] if title else []
    sub = f"{mode} mode"
    if mode == "auto" and result.get("order"):
        sub += f", order {_order_text(result)}"
        if _order_solved_exactly(result):
            sub += f" ({HELD_KARP})"
    sub += f" \u2014 path length {length_text(length, units)}"
    if clearance is not None:
        sub += f", min clearance: {clearance_text(clearance, units)} (\u2605)"
    grid_length = result.get("grid_length")
    if optimum and grid_length is not None:
        gap = float(grid_length) / optimum - 1.0
        gap = 0.0 if abs(gap) < 1e-9 else gap
        smoothed = abs(float(grid_length) - length) > 1e-9 * max(1.0, length)
        sub += (f"\n{'smoothed from the ' if smoothed else ''}grid path "
                f"{length_text(grid_length, units)}; grid optimum "
                f"{length_text(optimum, units)} (gap {100 * gap:.1f}%)")
    lines.append(sub)
    fig.suptitle("\n".join(lines), fontsize=11, y=0.985)
    if handles:
        ax.legend(list(handles.values()), list(handles.keys()), loc="upper left",
                  fontsize=8, framealpha=0.85)
    return _save(fig, path)


# ----------------------------------------------------------------------------- diagrams


def _history(values: Sequence[Any] | None) -> NDArray[np.float64]:
    return np.array([np.nan if v is None else float(v) for v in (values or [])], np.float64)


def _running_min(h: NDArray[np.float64]) -> NDArray[np.float64]:
    out = np.where(np.isnan(h), np.inf, h)
    out = np.minimum.accumulate(out) if len(out) else out
    return np.where(np.isinf(out), np.nan, out)


def flat_history(h: NDArray[np.float64], optimum: float | None, *,
                 optimum_name: str = "the grid optimum") -> str | None:
    """Why a convergence curve is not worth drawing, or ``None`` when it is.

    A curve is flat when every colony found the same length (within 1e-9 relative): then
    the picture is one horizontal line and the text says what happened instead.
    """
    finite = h[np.isfinite(h)]
    if len(finite) == 0 or len(finite) < len(h):
        return None
    spread = float(finite.max() - finite.min())
    if spread > 1e-9 * max(1.0, abs(float(finite[0]))):
        return None
    n = len(h)
    colonies = f"all {n} colonies" if n > 1 else "the one colony"
    if optimum is not None and math.isfinite(optimum) and \
            abs(float(finite[0]) - optimum) <= 1e-9 * max(1.0, optimum):
        return (f"Flat: the first colony already found {optimum_name} ({optimum:.4f})\n"
                f"and {colonies} found it again \u2014 nothing to converge.")
    gap = "" if optimum is None or not math.isfinite(optimum) or optimum <= 0 else \
        f",\n{100 * (float(finite[0]) / optimum - 1):.1f}% above {optimum_name} {optimum:.4f}"
    return f"Flat: {colonies} found the same length {float(finite[0]):.4f}{gap}."


def _flat_panel(ax: Any, text: str) -> None:
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, fontsize=9,
            color="0.2", wrap=True,
            bbox={"boxstyle": "round,pad=0.6", "fc": "#f4f6f7", "ec": "0.7"})
    ax.set_xticks([])
    ax.set_yticks([])


def _convergence_axes(ax: Any, h: NDArray[np.float64], optimum: float | None, *,
                      colour: str, dark: str, what: str, optimum_label: str,
                      units: str = "") -> None:
    """Colony bests (light dots) under the best so far (a bold step line) and the optimum."""
    from matplotlib.ticker import MaxNLocator

    x = np.arange(1, len(h) + 1)
    ax.plot(x, h, "-o", color=colour, lw=0.9, ms=3.2, alpha=0.55, zorder=2,
            label=f"best {what} of each colony")
    ax.step(x, _running_min(h), where="post", color=dark, lw=2.2, zorder=3,
            label="best so far")
    if optimum is not None and math.isfinite(optimum):
        ax.axhline(optimum, color="black", ls=(0, (4, 3)), lw=1.0, zorder=4,
                   label=f"{optimum_label} {length_text(optimum, units)}")
    n = max(len(h), 1)
    if n > 30:  # the early colonies, where the search moves, get the room
        from matplotlib.ticker import NullLocator

        ax.set_xscale("log")
        ticks = [t for t in (1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000)
                 if t <= n]
        ax.set_xticks(ticks, [str(t) for t in ticks])
        ax.xaxis.set_minor_locator(NullLocator())
        ax.set_xlim(0.9, n * 1.1)
        ax.set_xlabel("colony (log scale)")
    else:
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_xlim(0.5, n + 0.5)
        ax.set_xlabel("colony")
    ax.grid(alpha=0.3)


def _quiet_leg(leg: Mapping[str, Any], units: str) -> str | None:
    """One line for a leg with no curve worth drawing (no colonies, or all alike), else None."""
    h = _history(leg.get("history"))
    opt = leg.get("optimum")
    optimum = float(opt) if opt is not None and math.isfinite(float(opt)) else None
    head = f"leg {int(leg['from']) + 1} \u2192 {int(leg['to']) + 1}"
    if len(h) == 0:
        best = optimum if optimum is not None else leg.get("grid_length")
        return f"{head}: no colonies ran; the exact grid optimum {length_text(best, units)}"
    if flat_history(h, optimum) is None:
        return None
    value = float(h[0])
    n = len(h)
    every = f"every colony ({n})" if n > 1 else "the one colony"
    if optimum is not None and abs(value - optimum) <= 1e-9 * max(1.0, optimum):
        return f"{head}: grid optimum {length_text(optimum, units)}, found by {every}"
    above = "" if not optimum else f", {100 * (value / optimum - 1):.1f}% above the optimum"
    return f"{head}: {length_text(value, units)} by {every}{above}"


#: Most lines in the panel of legs without a curve (the rest are counted).
MAX_QUIET_LINES = 14


def plot_ddiag(result: Mapping[str, Any], path: str | Path, *, title: str | None = None,
               units: str = "") -> Path:
    """Ddiag (paper 2.2.9): the best grid-path length of each colony for each leg.

    One panel per leg whose colonies moved, with the colony's best (light dots), the best
    so far (bold step) and the grid optimum (dashed); the ants search the grid, so every
    number here is a grid length (the smoothed length of the final path is given apart).
    The legs with nothing to draw (no colonies ran, or every colony found the same length)
    share one panel that says so in words, one line per leg. ``units`` labels the lengths.
    """
    all_legs = list(result.get("legs") or [])
    quiet: list[str] = []
    moving: list[Mapping[str, Any]] = []
    for leg in all_legs:
        line = _quiet_leg(leg, units)
        if line is None:
            moving.append(leg)
        else:
            quiet.append(line)
    room = MAX_DDIAG_PANELS - (1 if quiet else 0)
    legs = moving
    if len(legs) > room:  # the largest gaps, in leg order
        ranked = sorted(range(len(legs)), key=lambda i: (-float(legs[i].get("gap") or 0.0), i))
        legs = [moving[i] for i in sorted(ranked[:room])]
    n = max(len(legs) + (1 if quiet else 0), 1)
    ncols = 1 if n == 1 else 2 if n <= 4 else 3
    nrows = math.ceil(n / ncols)
    if not legs:  # words only: one small panel
        lines = min(len(quiet), MAX_QUIET_LINES + 1)
        size = (7.4, 2.0 + 0.24 * lines)
    else:
        size = (4.8 * ncols, 3.2 * nrows + 0.7)
    fig, axes = plt.subplots(nrows, ncols, figsize=size, dpi=_DPI, squeeze=False)
    for k, ax in enumerate(axes.flat):
        if k < len(legs):
            leg = legs[k]
            h = _history(leg.get("history"))
            opt = leg.get("optimum")
            optimum = float(opt) if opt is not None and math.isfinite(float(opt)) else None
            grid_len = leg.get("grid_length")
            head = f"leg {int(leg['from']) + 1} \u2192 {int(leg['to']) + 1}"
            if grid_len is not None:
                gap = 100 * float(leg.get("gap", 0.0))
                head += f": best grid path {length_text(grid_len, units)} (gap {gap:.1f}%)"
            ax.set_title(head, fontsize=10)
            _convergence_axes(ax, h, optimum, colour="#5dade2", dark="#1b4f72",
                              what="grid path", optimum_label="grid optimum", units=units)
            ax.set_ylabel(_axis_label("grid path length", units))
            ax.legend(fontsize=7, loc="upper right")
        elif k == len(legs) and quiet:
            shown = quiet[:MAX_QUIET_LINES]
            if len(quiet) > len(shown):
                shown.append(f"\u2026 and {len(quiet) - len(shown)} more legs like these")
            ax.text(0.03, 0.5 if not legs else 0.96, "\n".join(shown), ha="left",
                    va="center" if not legs else "top", transform=ax.transAxes,
                    fontsize=9, color="0.15", linespacing=1.5)
            ax.set_title("nothing to converge" if not legs else
                         "legs with nothing to converge", fontsize=10)
            ax.set_xticks([])
            ax.set_yticks([])
            for spine in ax.spines.values():
                spine.set_color("0.8")
        else:
            ax.set_visible(False)
    notes = []
    if result.get("smooth") and result.get("length") is not None:
        notes.append(f"the final path, smoothed, is {length_text(result['length'], units)} "
                     "long")
    if _order_solved_exactly(result):
        notes.append(HELD_KARP)
    shown_legs = "" if len(legs) == len(moving) else \
        f"; {len(legs)} of {len(moving)} moving legs"
    fig.suptitle((title or f"Ddiag \u2014 best path length per colony "
                  f"({result.get('mode')} mode, preset {result.get('preset')}{shown_legs})")
                 + "\nlengths of grid paths (waypoints numbered from 1)"
                 + ("\n" + "; ".join(notes) if notes else ""), fontsize=10.5)
    fig.tight_layout()
    return _save(fig, Path(path))


def plot_tsp(result: Mapping[str, Any], path: str | Path, *, title: str | None = None,
             units: str = "") -> Path:
    """The paper's tspDdiag (2.2.10): the best order length of each TSP colony.

    The Held-Karp optimum (``result["optimal_order_length"]``) is the dashed line; a flat
    history (every colony found the same order length) is said in words, and so is an
    order that Held-Karp solved exactly with no colonies (``plot_result`` then writes no
    tspDdiag at all: the other pictures say it).
    """
    h = _history(result.get("tsp_history"))
    opt = result.get("optimal_order_length")
    optimum = float(opt) if opt is not None and math.isfinite(float(opt)) else None
    exact = bool(result.get("optimal_order_exact", True))
    name = "Held-Karp optimum" if exact else "best order on the exact legs"
    flat = flat_history(h, optimum, optimum_name="the Held-Karp optimal order" if exact
                        else "the best order on the exact legs") if len(h) else None
    words = len(h) == 0 or flat is not None  # nothing to draw: a small card, not a panel
    fig, ax = plt.subplots(figsize=(6.6, 2.1 if words else 4.2), dpi=_DPI)
    if len(h) == 0:
        _flat_panel(ax, f"{HELD_KARP}\n(length {length_text(optimum, units)}): no ant "
                        "colonies were needed" if exact and optimum is not None else
                    "no order colonies were recorded")
    elif flat is not None:
        _flat_panel(ax, flat)
    else:
        _convergence_axes(ax, h, optimum, colour="#bb8fce", dark="#4a235a", what="order",
                          optimum_label=name, units=units)
        finite = h[np.isfinite(h)]
        if len(h) > 100 and finite.size:  # thousands of colonies: the end of the curve
            lo, hi = float(finite.min()), float(np.quantile(finite, 0.98))
            pad = 0.05 * (hi - lo) + 1e-12
            ax.set_ylim(lo - pad, hi + pad)
        ax.ticklabel_format(axis="y", useOffset=False)
        ax.set_ylabel(_axis_label("order length (sum of Dtsp entries)", units))
        ax.legend(fontsize=8, loc="upper right")
    ax.set_title((title or "tspDdiag") + f"\norder found {_order_text(result)} "
                 "(waypoints numbered from 1)", fontsize=10.5)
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
    else:
        from matplotlib.ticker import MaxNLocator

        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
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
                view: tuple[float, float] | None = None, world: Any = None,
                units: str | None = None) -> list[Path]:
    """Write every picture of one result into ``out_dir`` and return their paths.

    ``{prefix}space-{mode}.png`` (the 3D view) and ``{prefix}ddiag-{mode}.png``, and
    ``{prefix}tspddiag.png`` when order colonies ran (an order Held-Karp solved exactly has
    no curve; the other two pictures say so). ``units`` as in :func:`plot_space`; every
    caller gets the same camera (:data:`DEFAULT_VIEW`) unless it passes ``view``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    units = scene_units(scene, units)
    mode = str(result.get("mode", "manual"))
    files = [plot_space(scene, grid, result, out / f"{prefix}space-{mode}.png", title=title,
                        view=view, world=world, units=units),
             plot_ddiag(result, out / f"{prefix}ddiag-{mode}.png",
                        title=None if title is None else f"Ddiag \u2014 {title} ({mode})",
                        units=units)]
    if result.get("tsp_history"):
        files.append(plot_tsp(result, out / f"{prefix}tspddiag.png",
                              title=None if title is None else f"tspDdiag \u2014 {title}",
                              units=units))
    return files


def _save(fig: Figure, path: Path) -> Path:
    fig.savefig(path, format="png")
    plt.close(fig)
    return path
