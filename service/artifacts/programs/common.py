"""What every dialect shares: options, poses in the robot's frame, units, safe blends, names.

Pure functions, no I/O. A finished plan (the result document of ``antpath plan --json``)
becomes a :class:`Motion`: the path's vertices in the robot's base frame in millimetres,
one fixed tool orientation, and per vertex the corner blend that is safe there. Each
dialect module only formats a :class:`Motion`.

Frames. Orientations are fixed-axis X-Y-Z angles in degrees in the scene frame (``R =
Rz(rz) Ry(ry) Rx(rx)``, scipy ``from_euler("xyz", ...)``); the default ``(180, 0, 0)``
points the tool's z axis straight down. The optional base frame ``(x, y, z, rx, ry, rz)``
is the robot's pose in the scene (position in scene units, metres; angles as above);
without it the robot's base is the scene origin. A point ``p`` of the scene is
``R_b^T (p - t_b)`` in the robot's frame, an orientation ``R`` is ``R_b^T R``.

Blends. The controller rounds a corner inside the ball of the blend radius around the
corner point (that is what AS ``ACCURACY``, KRL ``$APO.CDIS``, RAPID zones and URScript
``r`` promise: the blend starts and ends within that distance of the point, and the
blended path stays between the two legs). The plan's certificate gives the clearance of
the tool at every vertex (``waypoint_clearance``, python-fcl distances against the original
shapes); moving the tool by less than that distance cannot make it touch anything. So a
blend ``r <= clearance - margin`` keeps the whole rounded corner clear, see
:func:`safe_blends`.
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # scipy is imported where a program is made, not by ``antpath --help``
    from scipy.spatial.transform import Rotation

from antpath.service.errors import UserError

#: Millimetres in one scene unit: programs use millimetres (URScript metres), the scene says
#: its units (``"m"``, ``"mm"``); a unitless plan is read as metres only when the user says so.
MM_PER = {"m": 1000.0, "mm": 1.0}
#: What a plan without units is read as by the library and the API (``antpath export``
#: refuses it without ``--units``).
LEGACY_UNITS = "m"
MM_PER_UNIT = MM_PER[LEGACY_UNITS]
#: Subtracted from every clearance before it bounds a blend (mm): covers the rounding of the
#: written coordinates (< 1e-3 mm) and python-fcl's distance tolerance.
CLEARANCE_MARGIN_MM = 0.01
#: The tool straight down: 180 degrees about the scene's X axis.
DEFAULT_ORIENTATION = (180.0, 0.0, 0.0)
DEFAULT_SPEED = 250.0          # mm/s, the usual reduced (T1) speed
DEFAULT_BLEND = 10.0           # mm, requested; capped per corner
SPEED_RANGE = (0.1, 2000.0)    # mm/s accepted for every dialect
BLEND_RANGE = (0.0, 500.0)     # mm accepted
APPROACHES = ("linear", "joint")


@dataclass(frozen=True)
class ProgramOptions:
    """What a user chooses for a program (the CLI's flags, the API's query parameters).

    ``orientation`` is fixed-axis X-Y-Z degrees in the scene frame; ``base`` is
    ``(x, y, z, rx, ry, rz)``, position in scene units (metres), angles as ``orientation``;
    ``speed`` mm/s; ``blend`` the requested corner blend in mm (capped per corner);
    ``approach`` the motion type of the first move (``"linear"`` or ``"joint"``); ``home``
    six joint angles in degrees visited first and last (a joint move), or None; ``units``
    the length unit of a plan whose scene says none (``"m"`` or ``"mm"``; None: the plan's
    own, or metres for a unitless plan; a plan with units must agree).
    """

    name: str = "antpath"
    orientation: tuple[float, float, float] = DEFAULT_ORIENTATION
    base: tuple[float, float, float, float, float, float] | None = None
    speed: float = DEFAULT_SPEED
    blend: float = DEFAULT_BLEND
    approach: str = "linear"
    home: tuple[float, ...] | None = None
    units: str | None = None

    def validated(self) -> ProgramOptions:
        """Raise :class:`UserError` naming the option unless every value is usable."""
        _finite(self.orientation, 3, "orientation")
        if self.base is not None:
            _finite(self.base, 6, "base")
        if self.home is not None:
            _finite(self.home, 6, "home")
        if not (isinstance(self.speed, int | float) and math.isfinite(self.speed)
                and SPEED_RANGE[0] <= self.speed <= SPEED_RANGE[1]):
            raise UserError(f"must be between {SPEED_RANGE[0]:g} and {SPEED_RANGE[1]:g} mm/s, "
                            f"got {self.speed!r}", field="speed")
        if not (isinstance(self.blend, int | float) and math.isfinite(self.blend)
                and BLEND_RANGE[0] <= self.blend <= BLEND_RANGE[1]):
            raise UserError(f"must be between {BLEND_RANGE[0]:g} and {BLEND_RANGE[1]:g} mm, "
                            f"got {self.blend!r}", field="blend")
        if self.approach not in APPROACHES:
            raise UserError(f"unknown approach {self.approach!r}; one of {list(APPROACHES)}",
                            field="approach")
        if not isinstance(self.name, str):
            raise UserError("must be a string", field="name")
        if self.units is not None and self.units not in MM_PER:
            raise UserError(f'must be "m" or "mm", got {self.units!r}', field="units")
        return self


def _finite(values: Sequence[float], n: int, name: str) -> None:
    if len(values) != n or not all(isinstance(v, int | float) and math.isfinite(v)
                                   for v in values):
        raise UserError(f"needs {n} finite numbers, got {list(values)!r}", field=name)


def parse_numbers(text: str, n: int, name: str) -> tuple[float, ...]:
    """``"-10,0,5"`` -> ``(-10.0, 0.0, 5.0)``; a :class:`UserError` on ``name`` otherwise."""
    what = "a finite number" if n == 1 else f"{n} comma-separated finite numbers"
    parts = [p.strip() for p in str(text).split(",")]
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise UserError(f"{text!r} is not {what}", field=name) from None
    if len(values) != n or not all(math.isfinite(v) for v in values):
        raise UserError(f"{text!r} is not {what}", field=name)
    return values


# ----------------------------------------------------------------------------- the motion


@dataclass(frozen=True)
class Move:
    """One programmed target in the robot's base frame.

    ``position`` mm; ``blend`` mm (0 = stop exactly there); ``clearance`` mm (the
    certified clearance of the tool at this vertex, None if unknown); ``target`` True for
    the plan's own waypoints (leg ends), ``kind`` ``"linear"`` or ``"joint"``; ``speed`` the
    move's own speed (mm/s) from the plan's timing, or None.
    """

    position: tuple[float, float, float]
    blend: float
    clearance: float | None
    target: bool
    kind: str = "linear"
    #: mm/s of the move arriving here when the plan's timing sets one (at most the user's
    #: speed); None: the program's speed
    speed: float | None = None
    #: a robot plan: the tool's orientation here in the robot's frame (the spin turns it
    #: about the tool's z), the arm's joints (degrees) and its branch flags (front, up, flip)
    rotation: Rotation | None = field(default=None, compare=False)
    joints: tuple[float, ...] | None = None
    config: tuple[bool, bool, bool] | None = None


@dataclass(frozen=True)
class Motion:
    """A plan ready to be written: what every dialect formats."""

    name: str
    moves: tuple[Move, ...]
    rotation: Rotation = field(compare=False)     # the tool's orientation, robot frame
    speed: float                                   # mm/s
    requested_blend: float                         # mm
    home: tuple[float, ...] | None
    source: str                                    # one line saying where the plan came from
    units: str = LEGACY_UNITS                      # the plan's length unit ("m", "mm")
    #: how the units were known: "scene" (the plan says), "option" (the user), "assumed"
    units_from: str = "scene"

    def rotation_at(self, move: Move) -> Rotation:
        """The tool's orientation at ``move`` (its own with a robot's spin, else the plan's)."""
        return self.rotation if move.rotation is None else move.rotation

    def quaternion_at(self, move: Move) -> tuple[float, float, float, float]:
        """The orientation at ``move`` as a unit quaternion ``(w, x, y, z)``, ``w >= 0``."""
        return _wxyz(self.rotation_at(move))

    @property
    def robot(self) -> bool:
        """Whether the plan is an arm's: every move has its joints and branch."""
        return bool(self.moves) and all(m.joints is not None for m in self.moves)

    @property
    def quaternion_wxyz(self) -> tuple[float, float, float, float]:
        """The orientation as a unit quaternion ``(w, x, y, z)`` with ``w >= 0``."""
        return _wxyz(self.rotation)


def _wxyz(rotation: Rotation) -> tuple[float, float, float, float]:
    x, y, z, w = rotation.as_quat()
    q = np.array([w, x, y, z])
    if q[0] < 0 or (q[0] == 0 and next(v for v in q if v != 0) < 0):
        q = -q
    return (float(q[0]), float(q[1]), float(q[2]), float(q[3]))


@dataclass(frozen=True)
class ProgramFile:
    """One file of a generated program."""

    filename: str
    text: str


def rotation_xyz(angles_deg: Sequence[float]) -> Rotation:
    """Fixed-axis X-Y-Z angles in degrees (``R = Rz Ry Rx``)."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_euler("xyz", list(angles_deg), degrees=True)


def euler(rotation: Rotation, seq: str) -> tuple[float, float, float]:
    """Euler angles in degrees in scipy's ``seq`` (gimbal lock is fine: any solution)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        a, b, c = rotation.as_euler(seq, degrees=True)
    return (float(a), float(b), float(c))


def fmt(x: float, decimals: int) -> str:
    """Fixed-point text without a negative zero."""
    s = f"{x:.{decimals}f}"
    return s[1:] if s.startswith("-") and float(s) == 0.0 else s


def floor_to(x: float, step: float) -> float:
    """The largest multiple of ``step`` not above ``x`` (a blend is never rounded up)."""
    return math.floor(x / step + 1e-9) * step if x > 0 else 0.0


def plan_result(doc: Any) -> Mapping[str, Any]:
    """The result document inside what a user hands in.

    Accepts ``antpath plan --json`` output, the API's plan object (``status`` and
    ``result``), a recording's ``/plan/result`` message and a ``PlanReport`` (its
    ``to_doc()``).
    """
    if not isinstance(doc, Mapping) and callable(getattr(doc, "to_doc", None)):
        doc = doc.to_doc()
    if not isinstance(doc, Mapping):
        raise UserError("is not a plan (a JSON object)", field="plan")
    if "waypoints" not in doc and ("result" in doc or "status" in doc):
        status = doc.get("status", "done")
        if status != "done" or not isinstance(doc.get("result"), Mapping):
            raise UserError(f"the plan is {status}; a program needs a finished plan",
                            field="plan")
        doc = doc["result"]
    wp = doc.get("waypoints")
    if not isinstance(wp, list) or len(wp) < 1:
        raise UserError("has no waypoints (not a finished plan)", field="plan.waypoints")
    try:
        arr = np.asarray(wp, np.float64)
    except (TypeError, ValueError):
        raise UserError("must be a list of [x, y, z]", field="plan.waypoints") from None
    if arr.ndim != 2 or arr.shape[1] != 3 or not np.all(np.isfinite(arr)):
        raise UserError("must be a list of finite [x, y, z]", field="plan.waypoints")
    return doc


def target_mask(doc: Mapping[str, Any], n: int) -> np.ndarray:
    """True at the path vertices that are the plan's own waypoints (leg ends).

    The legs are joined in order, so leg ``l`` ends where the path's running length reaches
    the sum of the first ``l + 1`` legs' lengths (each leg's length is the sum of its own
    segments, the same segments the path is made of): the vertex whose running length is
    nearest. Documents without leg lengths: each leg ends at its last grid point, found by
    walking the path's point numbers forward.
    """
    mask = np.zeros(n, bool)
    if n:
        mask[0] = mask[-1] = True
    legs = doc.get("legs")
    if not isinstance(legs, list):
        return mask
    lengths = [leg.get("length") if isinstance(leg, Mapping) else None for leg in legs]
    if n >= 2 and lengths and all(isinstance(x, int | float) for x in lengths):
        xyz = np.asarray(doc["waypoints"], np.float64).reshape(-1, 3)
        run = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xyz, axis=0), axis=1))])
        pos = 0
        for end in np.cumsum(np.asarray(lengths, np.float64))[:-1]:
            # the first vertex at the nearest running length after the previous leg's end
            k = pos + 1 + int(np.argmin(np.abs(run[pos + 1:] - end)))
            mask[k] = True
            pos = k
        return mask
    pts = doc.get("points")
    if not isinstance(pts, list) or len(pts) != n:
        return mask
    pos = 0
    for leg in legs:
        grid = leg.get("points") if isinstance(leg, Mapping) else None
        if not grid:
            continue
        end = grid[-1]
        for k in range(pos + 1, n):
            if pts[k] == end:
                mask[k] = True
                pos = k
                break
    return mask


def safe_blends(points_mm: np.ndarray, clearance_mm: np.ndarray | None, targets: np.ndarray,
                requested: float, *, margin_mm: float = 0.0) -> np.ndarray:
    """The largest blend per vertex that keeps the rounded corner inside the clearance.

    Parameters
    ----------
    points_mm : (P, 3) float64
        The path's vertices (mm).
    clearance_mm : (P,) float64 or None
        Certified clearance of the tool at each vertex (mm); NaN or None = unknown.
    targets : (P,) bool
        Vertices where the tool must arrive exactly (blend 0): the plan's waypoints.
    requested : float
        The blend asked for (mm).
    margin_mm : float
        The plan's safety margin (mm): the rounded corner keeps it too, so only the
        clearance beyond it is spent.

    Returns
    -------
    (P,) float64
        ``min(requested, clearance - margin_mm - CLEARANCE_MARGIN_MM, half of either
        adjacent leg)``
        at interior corners, 0 at targets, at unknown clearance and at the ends. Half a
        leg: two corners' blend zones never overlap, so each corner's rounding stays in
        its own ball.
    """
    p = np.asarray(points_mm, np.float64).reshape(-1, 3)
    n = len(p)
    out = np.zeros(n)
    if n < 3 or requested <= 0:
        return out
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    clear = (np.full(n, np.nan) if clearance_mm is None
             else np.asarray(clearance_mm, np.float64).reshape(n))
    for i in range(1, n - 1):
        if targets[i] or not np.isfinite(clear[i]):
            continue
        r = min(requested, clear[i] - margin_mm - CLEARANCE_MARGIN_MM, seg[i - 1] / 2,
                seg[i] / 2)
        out[i] = max(r, 0.0)
    return out


def robot_block(result: Mapping[str, Any], n: int) -> dict[str, Any] | None:
    """A robot plan's arm block ready for the programs (None without a usable one).

    ``base``: ``(t (3,), R)`` the robot's base in the scene; ``joints``: per vertex the
    joints in degrees; ``config``: per vertex ``(front, up, flip)``; ``motions``: per
    segment ``"linear"`` or ``"joint"``; ``spins``: per vertex the turn about the tool's z.
    """
    robot, joints = result.get("robot"), result.get("joints")
    conf, motions = result.get("configuration"), result.get("motions")
    if not (isinstance(robot, Mapping) and isinstance(joints, list) and len(joints) == n
            and isinstance(conf, list) and len(conf) == n and isinstance(motions, list)
            and len(motions) == max(n - 1, 0)):
        return None
    from scipy.spatial.transform import Rotation

    base = np.asarray(robot.get("base", np.eye(4)), np.float64).reshape(4, 4)
    q = np.degrees(np.asarray(joints, np.float64).reshape(n, -1))
    spin = result.get("spin_deg")
    spins = np.asarray(spin if isinstance(spin, list) and len(spin) == n else [0.0] * n,
                       np.float64)
    return {"base": (base[:3, 3], Rotation.from_matrix(base[:3, :3])),
            "joints": [tuple(float(v) for v in row) for row in q],
            "config": [(bool(c.get("shoulder")), bool(c.get("elbow")), bool(c.get("wrist")))
                       for c in conf],
            "motions": [str(m) for m in motions],
            "spins": [Rotation.from_euler("z", float(s), degrees=True) for s in spins]}


def plan_units(result: Mapping[str, Any], options: ProgramOptions) -> tuple[str, str]:
    """The plan's length unit and how it is known (``"scene"``, ``"option"``, ``"assumed"``).

    Raises
    ------
    UserError
        The plan's own units and ``options.units`` disagree, or the plan's are not m/mm.
    """
    own = result.get("units")
    if own is not None and own not in MM_PER:
        raise UserError(f'must be "m" or "mm", got {own!r}', field="plan.units")
    if own is not None:
        if options.units is not None and options.units != own:
            raise UserError(f"the plan's scene is in {own}; --units {options.units} "
                            "contradicts it", field="units")
        return str(own), "scene"
    if options.units is not None:
        return options.units, "option"
    return LEGACY_UNITS, "assumed"


def move_speeds(result: Mapping[str, Any], per: float, cap: float) -> list[float | None]:
    """Per vertex, the speed (mm/s) of the move arriving there from the plan's ``timing``.

    Between two stops the timing runs one trapezoidal profile; a controller is programmed
    with its cruise speed: the fastest mean speed of the run's segments, at most ``cap``
    (the user's ``--speed``) and at least the slowest speed a program accepts. None
    everywhere without a usable timing (the program's speed then).
    """
    xyz = np.asarray(result["waypoints"], np.float64).reshape(-1, 3)
    n = len(xyz)
    timing = result.get("timing")
    none: list[float | None] = [None] * n
    if not isinstance(timing, Mapping):
        return none
    times, stops = timing.get("segment_times_s"), timing.get("stops")
    if not isinstance(times, list) or len(times) != n - 1 or not isinstance(stops, list):
        return none
    seg = np.linalg.norm(np.diff(xyz, axis=0), axis=1) * per
    t = np.asarray(times, np.float64)
    mean = np.divide(seg, t, out=np.zeros_like(seg), where=t > 0)
    at = sorted({0, n - 1, *(int(s) for s in stops if 0 <= int(s) < n)})
    out = none.copy()
    for s, e in zip(at[:-1], at[1:], strict=True):
        top = float(mean[s:e].max()) if e > s else 0.0
        v = min(max(top, SPEED_RANGE[0]), cap) if top > 0 else cap
        for i in range(s + 1, e + 1):
            out[i] = v
    return out


def prepare(doc: Any, options: ProgramOptions, *, source: str = "plan") -> Motion:
    """A finished plan's result and the user's options -> the :class:`Motion` to write."""
    options = options.validated()
    result = plan_result(doc)
    units, units_from = plan_units(result, options)
    per = MM_PER[units]
    scene = np.asarray(result["waypoints"], np.float64).reshape(-1, 3)
    n = len(scene)
    clearance = None
    raw = result.get("waypoint_clearance")
    if isinstance(raw, list) and len(raw) == n:
        clearance = np.array([np.nan if c is None else float(c) for c in raw]) * per
    tool = rotation_xyz(options.orientation)
    arm = robot_block(result, n)
    if options.base is None and arm is not None:  # the plan's own robot base
        base_t, base_r = arm["base"]
        local = base_r.inv().apply(scene - base_t)
        rotation = base_r.inv() * tool
    elif options.base is not None:
        b = np.asarray(options.base, np.float64)
        base_rot = rotation_xyz(b[3:].tolist())
        local = base_rot.inv().apply(scene - b[:3])
        rotation = base_rot.inv() * tool
    else:
        local, rotation = scene.copy(), tool
    mm = local * per
    targets = target_mask(result, n)
    margin = result.get("safety_margin")
    margin_mm = float(margin) * per if isinstance(margin, int | float) else 0.0
    blends = safe_blends(mm, clearance, targets, float(options.blend), margin_mm=margin_mm)
    speeds = move_speeds(result, per, float(options.speed))
    moves = []
    for i in range(n):
        kind = "joint" if i == 0 and options.approach == "joint" else "linear"
        extra: dict[str, Any] = {}
        if arm is not None:
            # into the planned branch by a joint move first; then the plan's own motions
            kind = "joint" if i == 0 or arm["motions"][i - 1] == "joint" else "linear"
            extra = {"rotation": rotation * arm["spins"][i], "joints": arm["joints"][i],
                     "config": arm["config"][i]}
        moves.append(Move(position=(float(mm[i, 0]), float(mm[i, 1]), float(mm[i, 2])),
                          blend=float(blends[i]),
                          clearance=None if clearance is None or not np.isfinite(clearance[i])
                          else float(clearance[i]),
                          target=bool(targets[i]), kind=kind, speed=speeds[i], **extra))
    return Motion(name=options.name, moves=tuple(moves), rotation=rotation,
                  speed=float(options.speed), requested_blend=float(options.blend),
                  home=None if options.home is None else tuple(float(v) for v in options.home),
                  source=source, units=units, units_from=units_from)


# ----------------------------------------------------------------------------- configuration
# The arm's branch flags (docs/robot.md: front, up, flip) and joints written in each vendor's
# configuration words. The mapping follows antpath's flag definitions: front = the wrist
# centre in front of axis 1, up = the elbow up, flip = sin(q5) < 0; the joint angles are the
# URDF's (the built-in KHI models: the controllers' own axis directions).


def kuka_status(config: tuple[bool, bool, bool]) -> int:
    """KRL ``S`` of a branch ``(front, up, flip)``.

    Bit 0 the wrist centre behind axis 1 (overhead), bit 1 the elbow down, bit 2 the wrist
    flipped (A5 negative).
    """
    front, up, flip = config
    return (0 if front else 1) | (0 if up else 2) | (4 if flip else 0)


def kuka_turn(joints_deg: Sequence[float]) -> int:
    """KRL ``T``: bit k set when axis k+1 is negative."""
    return sum(1 << k for k, q in enumerate(joints_deg) if q < 0)


def quadrant(q_deg: float) -> int:
    """RAPID's quadrant of an axis: ``floor(q / 90)``."""
    return math.floor(q_deg / 90.0)


def rapid_confdata(joints_deg: Sequence[float],
                   config: tuple[bool, bool, bool]) -> tuple[int, int, int, int]:
    """RAPID ``[cf1, cf4, cf6, cfx]`` of joints (degrees) and a branch.

    The quadrants of axes 1, 4, 6 and ``cfx`` = 4 (the wrist centre behind axis 1) + 2
    (behind the lower arm: elbow down) + 1 (axis 5 negative).
    """
    front, up, flip = config
    cfx = (0 if front else 4) + (0 if up else 2) + (1 if flip else 0)
    return (quadrant(joints_deg[0]), quadrant(joints_deg[3]), quadrant(joints_deg[5]), cfx)


def turn(q_deg: float) -> int:
    """Fanuc's turn number of an axis: 0 within [-180, 180), +-1 a turn beyond."""
    return math.floor((q_deg + 180.0) / 360.0)


def fanuc_config(joints_deg: Sequence[float] | None,
                 config: tuple[bool, bool, bool] | None) -> str:
    """Fanuc ``CONFIG``: ``'F|N U|D T|B, t1, t4, t6'`` (``'N U T, 0, 0, 0'`` without a robot)."""
    if joints_deg is None or config is None:
        return "N U T, 0, 0, 0"
    front, up, flip = config
    return (f"{'F' if flip else 'N'} {'U' if up else 'D'} {'T' if front else 'B'}, "
            f"{turn(joints_deg[0])}, {turn(joints_deg[3])}, {turn(joints_deg[5])}")


# ----------------------------------------------------------------------------- names


def sanitise(name: str, *, max_len: int, extra: str = "", upper: bool = False,
             lower: bool = False, fallback: str = "antpath",
             reserved: frozenset[str] = frozenset()) -> str:
    """A name the controller accepts: ASCII letters, digits, ``_`` (and ``extra``).

    Other characters become ``_``; runs of ``_`` collapse; a leading non-letter gets the
    prefix ``p``; a keyword of the language (``reserved``, upper case) gets the suffix
    ``_prog``; cut to ``max_len``; empty -> ``fallback``.
    """
    out = _sanitise(name, max_len=max_len, extra=extra, upper=upper, lower=lower,
                    fallback=fallback)
    if out.upper() in reserved:
        out = _sanitise(out + "_prog", max_len=max_len, extra=extra, upper=upper,
                        lower=lower, fallback=fallback)
    return out


def _sanitise(name: str, *, max_len: int, extra: str, upper: bool, lower: bool,
              fallback: str) -> str:
    allowed = "A-Za-z0-9_" + re.escape(extra)
    s = re.sub(f"[^{allowed}]+", "_", str(name)).strip("_")
    s = re.sub(r"_+", "_", s)
    if not s:
        s = fallback
    if not s[0].isalpha():
        s = "p" + s
    if upper:
        s = s.upper()
    if lower:
        s = s.lower()
    return s[:max_len].rstrip("_") or fallback[:max_len]


def chunks(n: int, size: int | None) -> list[range]:
    """``range(n)`` cut into pages of at most ``size`` (one page when ``size`` is None)."""
    if size is None or n <= size:
        return [range(n)]
    return [range(i, min(i + size, n)) for i in range(0, n, size)]


def header_lines(motion: Motion, *, unit: str = "mm",
                 written: Sequence[float] | None = None) -> list[str]:
    """The comment lines every program starts with (without the comment marker).

    ``unit`` is the unit the dialect writes positions in (``"mm"``; URScript ``"m"``);
    ``written`` the blend (mm) the dialect writes at each move (its rounding, its smallest
    zone): the header counts those, the corners that really get one.
    """
    blends = [m.blend for m in motion.moves] if written is None else list(written)
    blended = sum(1 for b in blends if b > 0)
    said = {"scene": f"the plan's scene is in {motion.units}",
            "option": f"the plan has no units: read as {motion.units} (--units)",
            "assumed": f"the plan has no units: read as {motion.units}"}[motion.units_from]
    timed = [m.speed for m in motion.moves if m.speed is not None]
    speeds = ([f"per-move speeds from the plan's timing: {fmt(min(timed), 1)} to "
               f"{fmt(max(timed), 1)} mm/s (at most the speed)"] if timed else [])
    return [
        f"generated by antpath from {motion.source}",
        *speeds,
        f"{len(motion.moves)} moves, speed {fmt(motion.speed, 1)} mm/s, requested blend "
        f"{fmt(motion.requested_blend, 2)} mm (blended at {blended} corners as written)",
        "blends are capped by the certified clearance at each corner; targets stop exactly",
        f"positions: tool centre point in the robot base frame, {unit} ({said})",
    ]
