"""How numbers are written for people and into text files (one place, one convention).

* Waypoint files (``waypoints.txt``, the API's ``waypoints.txt`` / ``waypoints.csv``, the
  demo's ``*-waypoints.txt``): every coordinate with :data:`COORD_DECIMALS` decimal places,
  fixed (``-0.290000000``, not ``-0.29000000000000004``): 1 nm when the scene is in metres.
  JSON (``--json``, the API's ``result``, the recordings) keeps full float64 precision.
* Text for people (tables, summaries, pictures): lengths with 4 decimals, clearances with 4
  significant digits.
* Waypoint numbers for people are 1-based (``waypoint 1`` is the first one given) and so are
  point numbers (``#37``, the paper's). JSON keeps 0-based indices into the request's list
  (``order``, ``legs[].from``/``to``, the API's progress, field paths like ``waypoints[0]``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

#: Decimal places of every coordinate in a waypoint text file.
COORD_DECIMALS = 9


def coord(x: float) -> str:
    """One coordinate as written in waypoint files."""
    text = f"{float(x):.{COORD_DECIMALS}f}"
    return "0." + "0" * COORD_DECIMALS if text == "-0." + "0" * COORD_DECIMALS else text


def waypoint_lines(waypoints: Iterable[Sequence[float]], points: Sequence[int] | None = None,
                   *, csv: bool = False) -> str:
    """``x y z`` lines (the paper's format) or CSV ``x,y,z,point`` with a header."""
    pts = list(points or [])
    lines = ["x,y,z,point"] if csv else []
    for i, w in enumerate(waypoints):
        x, y, z = (coord(v) for v in w)
        if csv:
            lines.append(f"{x},{y},{z},{pts[i] if i < len(pts) else ''}")
        else:
            lines.append(f"{x} {y} {z}")
    return "\n".join(lines) + "\n"


def length(x: float | None) -> str:
    """A path length for people (4 decimals)."""
    return "-" if x is None else f"{float(x):.4f}"


def clearance(x: float | None) -> str:
    """A clearance for people (4 significant digits)."""
    return "-" if x is None else f"{float(x):.4g}"


def waypoint_number(index: int) -> int:
    """The 1-based waypoint number people read for a 0-based index."""
    return int(index) + 1


def order_text(order: Sequence[int], *, closed: bool = False) -> str:
    """A visiting order for people: 1-based waypoint numbers joined by arrows."""
    nums = [waypoint_number(i) for i in order]
    if closed and len(nums) > 1 and nums[-1] != nums[0]:  # a closed order may end at its start
        nums.append(nums[0])
    return "->".join(str(n) for n in nums)


def pitch_as_given(pitch: Iterable[float], doc: Mapping[str, Any]) -> list[float]:
    """The cell sizes for people: the ``pitch`` the scene document gave, where the grid has it.

    The grid's pitch is ``extent / cells``, which rounds: a typed ``0.025`` comes back as
    ``0.024999999999999998`` on some axes. Where it lies within 1e-9 (relative) of the
    document's ``pitch``, the typed value is returned; elsewhere (``cells`` given, or an
    extent that is no multiple of the pitch) the computed float, which JSON writes in its
    shortest round-trip form.

    Parameters
    ----------
    pitch : (3,) sequence of float
        The grid's pitch along X, Y, Z.
    doc : mapping
        The scene document.

    Returns
    -------
    list of float
    """
    given = doc.get("pitch")
    out = [float(p) for p in pitch]
    if isinstance(given, bool) or not isinstance(given, int | float):
        return out
    typed = float(given)
    return [typed if math.isclose(p, typed, rel_tol=1e-9, abs_tol=0.0) else p for p in out]
