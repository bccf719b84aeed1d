"""Kawasaki AS (``.pg``): ``.PROGRAM``, ``SPEED .. MM/S ALWAYS``, ``ACCURACY``, ``LMOVE TRANS``.

Pose: ``TRANS(x, y, z, o, a, t)``, mm and degrees, O-A-T = Euler Z-Y-Z (``R = Rz(o) Ry(a)
Rz(t)``). Blend: ``ACCURACY d`` before each move (mm, applies to that move only); the
robot starts towards the next pose once within ``d`` of this one. AS's default and
tightest setting is 1 mm, so a corner whose safe blend is under 1 mm, and every target,
gets ``ACCURACY 1 FINE`` (full positioning). Names: a letter, then letters, digits, ``.``
or ``_``, at most 15 characters. Long tours: subprograms of at most :data:`PAGE_MOVES`
moves in the same file, called in order by the main program.
"""

from __future__ import annotations

from antpath.service.artifacts.programs.common import (
    Motion,
    Move,
    ProgramFile,
    chunks,
    euler,
    floor_to,
    fmt,
    header_lines,
    sanitise,
)

EXTENSION = "pg"
#: The language's keywords (and motion instructions): never a program name.
RESERVED = frozenset("""
LMOVE JMOVE HOME CALL SPEED ACCURACY ALWAYS FINE TRANS POINT BREAK END RETURN IF THEN ELSE
FOR TO WHILE DO GOTO SIGNAL SWAIT TWAIT PAUSE HALT STOP TOOL BASE HERE SHIFT DRAW TDRAW
JAPPRO LAPPRO JDEPART LDEPART C1MOVE C2MOVE DECOMPOSE PRINT TYPE PROMPT NULL AND OR NOT
""".split())
MAX_NAME = 15
PAGE_MOVES = 1000
MIN_ACCURACY = 1.0   # mm


def program_name(name: str, pages: int = 1) -> str:
    """The AS program name for ``name`` (room kept for the page suffix)."""
    return sanitise(name, max_len=MAX_NAME - (3 if pages > 1 else 0), extra=".", lower=True,
                    reserved=RESERVED)


def trans(motion: Motion, move: Move) -> str:
    """The move's AS ``TRANS(x,y,z,o,a,t)``: mm and Z-Y-Z Euler degrees."""
    o, a, t = euler(motion.rotation_at(move), "ZYZ")
    x, y, z = move.position
    return (f"TRANS({fmt(x, 3)},{fmt(y, 3)},{fmt(z, 3)},{fmt(o, 4)},{fmt(a, 4)},"
            f"{fmt(t, 4)})")


def accuracy(move: Move) -> tuple[str, float]:
    """The ACCURACY statement for a move and the blend it allows (mm)."""
    d = floor_to(move.blend, 0.1)
    if d < MIN_ACCURACY:
        return "ACCURACY 1 FINE", 0.0
    return f"ACCURACY {fmt(d, 1)}", d


def _move_lines(motion: Motion, idx: range) -> list[str]:
    out = []
    for i in idx:
        m = motion.moves[i]
        acc, used = accuracy(m)
        what = "target" if m.target else "corner"
        clear = "" if m.clearance is None else f", clearance {fmt(m.clearance, 2)} mm"
        verb = "JMOVE" if m.kind == "joint" else "LMOVE"
        out.append(f"  {acc}")
        if m.speed is not None and m.speed != motion.speed:  # SPEED without ALWAYS: this move
            out.append(f"  SPEED {fmt(m.speed, 1)} MM/S")
        # a robot plan's joint moves go to the planned joints (the precision point #[...]:
        # the first one puts the arm on the planned branch; LMOVEs keep it)
        where = (f"#[{','.join(fmt(v, 4) for v in m.joints)}]"
                 if m.kind == "joint" and m.joints is not None else trans(motion, m))
        out.append(f"  {verb} {where} ; {i + 1} {what}, blend {fmt(used, 1)} mm{clear}")
    return out


def render(motion: Motion) -> list[ProgramFile]:
    """The program as one ``.pg`` file."""
    pages = chunks(len(motion.moves), PAGE_MOVES)
    name = program_name(motion.name, len(pages))
    home = None
    if motion.home is not None:
        home = "  JMOVE #[" + ",".join(fmt(v, 4) for v in motion.home) + "] ; home"
    lines = [f".PROGRAM {name}()"]
    lines += [f"  ; {h}" for h in header_lines(
        motion, written=[accuracy(m)[1] for m in motion.moves])]
    lines += [f"  SPEED {fmt(motion.speed, 1)} MM/S ALWAYS", "  ACCURACY 1 ALWAYS"]
    if home:
        lines += ["  ACCURACY 1 FINE", home]
    if len(pages) == 1:
        lines += _move_lines(motion, pages[0])
    else:
        lines += [f"  CALL {name}_{k + 1}" for k in range(len(pages))]
    if home:
        lines += ["  ACCURACY 1 FINE", home]
    lines.append(".END")
    if len(pages) > 1:
        for k, idx in enumerate(pages):
            lines += [f".PROGRAM {name}_{k + 1}()",
                      f"  ; moves {idx.start + 1} to {idx.stop} of {len(motion.moves)}"]
            lines += _move_lines(motion, idx)
            lines.append(".END")
    return [ProgramFile(f"{name}.{EXTENSION}", "\n".join(lines) + "\n")]
