"""Fanuc TP (``.ls``): ``/PROG``, ``/MN`` with ``L P[i] ..mm/sec FINE|CNTn ;``, ``/POS``, ``/END``.

Pose: ``X, Y, Z`` mm and ``W, P, R`` degrees, fixed axes X-Y-Z (``R = Rz(R) Ry(P) Rx(W)``),
``GP1: UF : 0, UT : 1, CONFIG : 'N U T, 0, 0, 0'``. Speed: whole mm/sec, rounded down.
Blend: Fanuc's ``CNTn`` is a share of the speed kept through the point, not a distance;
the corner it rounds depends on the speed and the controller's acceleration time. The
one bound that holds is the stopping distance: the blend starts no earlier than the
deceleration would, at most ``v * T / 2`` before the point (``T`` the deceleration time).
So a corner gets ``CNT100`` only where the safe blend is at least ``v * T / 2`` with ``T =``
:data:`DECEL_TIME_S` (a conservative bound of Fanuc's linear acceleration time), and
``FINE`` elsewhere and at targets. Lower the speed to blend more corners. Names: upper
case, a letter then letters, digits, ``_``, at most 8 characters (every controller
generation). Long tours: a TP program holds at most 9999 lines (the line numbers have four
digits; RoboDK's Fanuc posts page at the same 9999), so the program is paged into several
files, each ending with a ``CALL`` of the next.
"""

from __future__ import annotations

import math

from antpath.service.artifacts.programs.common import (
    Motion,
    Move,
    ProgramFile,
    chunks,
    euler,
    fanuc_config,
    fmt,
    sanitise,
)

EXTENSION = "ls"
#: The language's keywords (and motion instructions): never a program name.
RESERVED = frozenset("""
CALL END JMP LBL IF SELECT WAIT PAUSE ABORT RUN FINE CNT UFRAME UTOOL OVERRIDE
""".split())
MAX_NAME = 8
MAX_LINES = 9999
DECEL_TIME_S = 1.0
_HEADER_LINES = 4      # two remarks, UFRAME_NUM, UTOOL_NUM


def program_name(name: str, pages: int = 1) -> str:
    """The TP program name for ``name``, upper case (room kept for a page number)."""
    digits = len(str(pages)) + 1 if pages > 1 else 0
    return sanitise(name, max_len=MAX_NAME - digits, upper=True, fallback="ANTPATH",
                    reserved=RESERVED)


def page_names(name: str, pages: int) -> list[str]:
    """The program names of the ``pages`` files: the first, then ``_2``, ``_3``, ..."""
    base = program_name(name, pages)
    return [base] + [f"{base}_{k + 1}" for k in range(1, pages)]


def cnt_distance(speed: float) -> float:
    """The farthest a ``CNT100`` corner may start from its point at ``speed`` (mm)."""
    return speed * DECEL_TIME_S / 2.0


def termination(move: Move, speed: float) -> tuple[str, float]:
    """``FINE`` or ``CNT100`` for a move and the blend distance it may use (mm)."""
    reach = cnt_distance(speed)
    if move.blend > 0 and move.blend >= reach:
        return "CNT100", reach
    return "FINE", 0.0


def position(motion: Motion, move: Move, number: int) -> str:
    """The ``P[number]`` block of a move: mm and W, P, R degrees (fixed-axis x-y-z)."""
    w, p, r = euler(motion.rotation_at(move), "xyz")
    x, y, z = move.position
    config = fanuc_config(move.joints, move.config)
    return (f"P[{number}]{{\n   GP1:\n\tUF : 0, UT : 1,\t\tCONFIG : '{config}',\n"
            f"\tX = {fmt(x, 3):>10}  mm,\tY = {fmt(y, 3):>10}  mm,\tZ = {fmt(z, 3):>10}  mm,\n"
            f"\tW = {fmt(w, 4):>10} deg,\tP = {fmt(p, 4):>10} deg,\tR = {fmt(r, 4):>10} deg\n"
            "};\n")


def joints(values: tuple[float, ...], number: int) -> str:
    """The ``P[number]`` block of a joint position (J1..J6 degrees)."""
    j = [f"J{k + 1} = {fmt(v, 4):>10} deg" for k, v in enumerate(values)]
    return (f"P[{number}]{{\n   GP1:\n\tUF : 0, UT : 1,\n\t" + ",\t".join(j[:3]) + ",\n\t"
            + ",\t".join(j[3:]) + "\n};\n")


def _page(motion: Motion, name: str, idx: range, *, first: bool, last: bool,
          next_name: str | None) -> str:
    speed = max(1, math.floor(motion.speed + 1e-9))
    mn = [f"! antpath {idx.start + 1}-{idx.stop} of {len(motion.moves)}",
          f"! CNT100 if safe blend>={fmt(cnt_distance(motion.speed), 0)}mm",
          "UFRAME_NUM=0", "UTOOL_NUM=1"]
    pos: list[str] = []
    n = 0
    home = motion.home
    if home is not None and first:
        n += 1
        mn.append(f"J P[{n}] 10% FINE")
        pos.append(joints(home, n))
    for i in idx:
        m = motion.moves[i]
        n += 1
        term, _ = termination(m, motion.speed)
        if m.kind == "joint":
            mn.append(f"J P[{n}] 10% {term}")
        else:
            own = speed if m.speed is None else max(1, math.floor(m.speed + 1e-9))
            mn.append(f"L P[{n}] {own}mm/sec {term}")
        # a robot plan's joint motions (not the first: its pose carries the CONFIG) go to
        # their joints
        planned = m.joints is not None and m.kind == "joint" and i > 0
        pos.append(joints(m.joints, n) if planned and m.joints is not None
                   else position(motion, m, n))
    if home is not None and last:
        n += 1
        mn.append(f"J P[{n}] 10% FINE")
        pos.append(joints(home, n))
    if next_name is not None:
        mn.append(f"CALL {next_name}")
    head = [f"/PROG  {name}", "/ATTR", "OWNER\t\t= MNEDITOR;",
            f'COMMENT\t\t= "{"antpath"[:16]}";', "PROG_SIZE\t= 0;", "FILE_NAME\t= ;",
            "VERSION\t\t= 0;", f"LINE_COUNT\t= {len(mn)};", "MEMORY_SIZE\t= 0;",
            "PROTECT\t\t= READ_WRITE;",
            "TCD:  STACK_SIZE\t= 0,", "      TASK_PRIORITY\t= 50,", "      TIME_SLICE\t= 0,",
            "      BUSY_LAMP_OFF\t= 0,", "      ABORT_REQUEST\t= 0,",
            "      PAUSE_REQUEST\t= 0;", "DEFAULT_GROUP\t= 1,*,*,*,*;",
            "CONTROL_CODE\t= 00000000 00000000;", "/MN"]
    body = [f"{k + 1:>4}:  {line} ;" if not line.startswith(("L ", "J ")) else
            f"{k + 1:>4}:{line} ;" for k, line in enumerate(mn)]
    return "\n".join(head + body) + "\n/POS\n" + "".join(pos) + "/END\n"


def render(motion: Motion) -> list[ProgramFile]:
    """One ``.ls`` file per page of at most :data:`MAX_LINES` lines."""
    room = MAX_LINES - _HEADER_LINES - 1 - (2 if motion.home is not None else 0)
    pages = chunks(len(motion.moves), room)
    names = page_names(motion.name, len(pages))
    files = []
    for k, idx in enumerate(pages):
        text = _page(motion, names[k], idx, first=k == 0, last=k == len(pages) - 1,
                     next_name=names[k + 1] if k + 1 < len(pages) else None)
        files.append(ProgramFile(f"{names[k]}.{EXTENSION}", text))
    return files

