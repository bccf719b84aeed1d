"""Universal Robots URScript (``.script``): ``movel(p[x, y, z, rx, ry, rz], a, v, r)``.

Pose: metres and a rotation vector in radians (axis times angle). Speed ``v`` m/s,
acceleration ``a`` :data:`ACCEL` m/s^2. Blend: ``r`` metres, the blend radius around the
point (0 = stop; consecutive radii never overlap since each is at most half a leg).
Names: a letter then letters, digits, ``_``, at most 32 characters. A script is one
program compiled as a whole; no paging is needed.
"""

from __future__ import annotations

import math

from antpath.service.artifacts.programs.common import (
    Motion,
    Move,
    ProgramFile,
    floor_to,
    fmt,
    header_lines,
    sanitise,
)

EXTENSION = "script"
#: The language's keywords (and motion instructions): never a program name.
RESERVED = frozenset("""
DEF END IF ELIF ELSE WHILE FOR RETURN TRUE FALSE AND OR NOT THREAD RUN JOIN KILL HALT
GLOBAL LOCAL BREAK CONTINUE PASS MOVEL MOVEJ MOVEP MOVEC SLEEP SYNC
""".split())
MAX_NAME = 32
ACCEL = 1.2          # m/s^2, UR's default for movel
JOINT_ACCEL = 1.4    # rad/s^2
JOINT_SPEED = 1.05   # rad/s


def program_name(name: str, pages: int = 1) -> str:
    """The URScript function name for ``name``, lower case."""
    return sanitise(name, max_len=MAX_NAME, lower=True, reserved=RESERVED)


def pose(motion: Motion, move: Move) -> str:
    """The move's URScript pose ``p[x, y, z, rx, ry, rz]``: metres and a rotation vector."""
    rv = motion.rotation_at(move).as_rotvec()
    x, y, z = (v / 1000.0 for v in move.position)
    return "p[" + ", ".join(fmt(v, 7) for v in (x, y, z, *rv)) + "]"


def render(motion: Motion) -> list[ProgramFile]:
    """The program as one script (one ``def``)."""
    name = program_name(motion.name)
    v = fmt(motion.speed / 1000.0, 4)
    lines = [f"def {name}():"]
    lines += [f"  # {h}" for h in header_lines(
        motion, unit="m", written=[floor_to(m.blend, 0.01) for m in motion.moves])]
    home = None
    if motion.home is not None:
        home = ("  movej([" + ", ".join(fmt(math.radians(j), 7) for j in motion.home)
                + f"], a={JOINT_ACCEL}, v={JOINT_SPEED})  # home")
        lines.append(home)
    for i, m in enumerate(motion.moves):
        r = floor_to(m.blend, 0.01) / 1000.0
        what = "target" if m.target else "corner"
        clear = "" if m.clearance is None else f", clearance {fmt(m.clearance, 2)} mm"
        if m.kind == "joint" and m.joints is not None:  # the planned joints (radians)
            q = "[" + ", ".join(fmt(math.radians(j), 7) for j in m.joints) + "]"
            call = f"movej({q}, a={JOINT_ACCEL}, v={JOINT_SPEED}, r={fmt(r, 5)})"
        elif m.kind == "joint":
            call = f"movej({pose(motion, m)}, a={JOINT_ACCEL}, v={JOINT_SPEED}, r={fmt(r, 5)})"
        else:
            own = v if m.speed is None else fmt(m.speed / 1000.0, 4)
            call = f"movel({pose(motion, m)}, a={ACCEL}, v={own}, r={fmt(r, 5)})"
        lines.append(f"  {call}  # {i + 1} {what}, blend {fmt(r * 1000, 2)} mm{clear}")
    if home:
        lines.append(home)
    lines.append("end")
    return [ProgramFile(f"{name}.{EXTENSION}", "\n".join(lines) + "\n")]
