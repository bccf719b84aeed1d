"""KUKA KRL (``.src``): ``DEF``, ``$VEL.CP``, ``$APO.CDIS``, ``LIN {X, Y, Z, A, B, C} C_DIS``.

Pose: ``{X .., Y .., Z .., A .., B .., C ..}``, mm and degrees, A-B-C = Euler Z-Y'-X''
(``R = Rz(A) Ry(B) Rx(C)``). Speed: ``$VEL.CP`` in m/s. Blend: ``$APO.CDIS`` (mm) set
before each ``LIN .. C_DIS``; the approximation starts ``CDIS`` before the point; a move
without ``C_DIS`` stops exactly (targets, corners whose safe blend is 0). Names (KRL
Quickguide, KSS 8.x): at most 24 characters, letters, digits and ``_``, not starting with a
digit. Long tours: local subprograms of at most :data:`PAGE_MOVES` moves in the same file.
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
    kuka_status,
    kuka_turn,
    sanitise,
)

EXTENSION = "src"
#: The language's keywords (and motion instructions): never a program name.
RESERVED = frozenset("""
AND ANIN ANOUT AXIS B_AND B_EXOR B_NOT B_OR BAS BOOL BRAKE C_DIS C_ORI C_PTP C_VEL CASE
CAST_FROM CAST_TO CCLOSE CHANNEL CHAR CIRC CIRC_REL CONST CONTINUE COPEN CREAD CWRITE DECL
DEF DEFAULT DEFDAT DEFFCT DELAY DIGIN DO E6AXIS E6POS ELSE END ENDDAT ENDFCT ENDFOR ENDIF
ENDLOOP ENDSWITCH ENDWHILE ENUM EXIT EXOR EXT EXTFCT FALSE FOR FRAME GLOBAL GOTO HALT IF
IMPORT INI INT INTERRUPT IS LIN LIN_REL LOOP MAXIMUM MINIMUM NOT OR POS PRIO PTP PTP_REL
PUBLIC PULSE REAL REPEAT RESUME RETURN SEC SIGNAL STRUC SWITCH THEN TO TRIGGER TRUE UNTIL
WAIT WHEN WHILE
""".split())
MAX_NAME = 24
PAGE_MOVES = 1000


def program_name(name: str, pages: int = 1) -> str:
    """The KRL program name for ``name`` (room kept for a page suffix)."""
    return sanitise(name, max_len=MAX_NAME - (4 if pages > 1 else 0), reserved=RESERVED)


def frame(motion: Motion, move: Move) -> str:
    """The move's KRL frame ``{X, Y, Z, A, B, C}`` (mm, Z-Y-X Euler degrees).

    An E6POS with Status and Turn for a robot plan's vertex.
    """
    a, b, c = euler(motion.rotation_at(move), "ZYX")
    x, y, z = move.position
    st = ""
    if move.config is not None and move.joints is not None:
        st = (f", S 'B{kuka_status(move.config):03b}', T 'B{kuka_turn(move.joints):06b}'")
    return (f"{{X {fmt(x, 3)}, Y {fmt(y, 3)}, Z {fmt(z, 3)}, A {fmt(a, 4)}, B {fmt(b, 4)}, "
            f"C {fmt(c, 4)}{st}}}")


def axes(values: tuple[float, ...]) -> str:
    """An E6AXIS of joint angles (degrees)."""
    return "{" + ", ".join(f"A{k + 1} {fmt(v, 4)}" for k, v in enumerate(values)) + "}"


def _move_lines(motion: Motion, idx: range) -> list[str]:
    out = []
    vel: float | None = None if any(m.speed is not None for m in motion.moves) else motion.speed
    for i in idx:
        m = motion.moves[i]
        v = motion.speed if m.speed is None else m.speed
        if vel is None or v != vel:  # the timing's speed of this move (each page sets its own)
            out.append(f"  $VEL.CP = {fmt(v / 1000.0, 4)} ; m/s")
            vel = v
        d = floor_to(m.blend, 0.01)
        what = "target" if m.target else "corner"
        clear = "" if m.clearance is None else f", clearance {fmt(m.clearance, 2)} mm"
        verb = "PTP" if m.kind == "joint" else "LIN"
        # a robot plan: the first move a PTP to the E6POS with its Status and Turn (the
        # planned branch), the plan's joint motions PTPs to their joints
        where = frame(motion, m)
        if m.joints is not None and (i == 0 or m.kind == "joint"):
            verb = "PTP"
            where = frame(motion, m) if i == 0 else axes(m.joints)
        if d > 0:
            out.append(f"  $APO.CDIS = {fmt(d, 2)}")
            out.append(f"  {verb} {where} C_DIS ; {i + 1} {what}, blend "
                       f"{fmt(d, 2)} mm{clear}")
        else:
            out.append(f"  {verb} {where} ; {i + 1} {what}, blend 0.00 mm{clear}")
    return out


def render(motion: Motion) -> list[ProgramFile]:
    """The program as one ``.src`` file (main DEF first, pages as local subprograms)."""
    pages = chunks(len(motion.moves), PAGE_MOVES)
    name = program_name(motion.name, len(pages))
    home = None
    if motion.home is not None:
        home = f"  PTP {axes(motion.home)} ; home"
    lines = [f"DEF {name}( )", "  EXT BAS (BAS_COMMAND :IN, REAL :IN)"]
    lines += [f"  ; {h}" for h in header_lines(
        motion, written=[floor_to(m.blend, 0.01) for m in motion.moves])]
    lines += ["  BAS (#INITMOV, 0)",
              "  $BASE = $NULLFRAME ; the robot base frame (when $ROBROOT is $WORLD)",
              "  $TOOL = TOOL_DATA[1] ; the tool whose TCP the plan moved",
              f"  $VEL.CP = {fmt(motion.speed / 1000.0, 4)} ; m/s",
              "  $ADVANCE = 3"]
    if home:
        lines.append(home)
    if len(pages) == 1:
        lines += _move_lines(motion, pages[0])
    else:
        lines += [f"  {name}_{k + 1}( )" for k in range(len(pages))]
    if home:
        lines.append(home)
    lines.append("END")
    if len(pages) > 1:
        for k, idx in enumerate(pages):
            lines += ["", f"DEF {name}_{k + 1}( )",
                      f"  ; moves {idx.start + 1} to {idx.stop} of {len(motion.moves)}"]
            lines += _move_lines(motion, idx)
            lines.append("END")
    return [ProgramFile(f"{name}.{EXTENSION}", "\n".join(lines) + "\n")]
