r"""ABB RAPID (``.mod``): ``MODULE``, ``PROC``, ``MoveL [[x,y,z],[q1..q4],[cf..],[9E9..]]``.

Pose: a robtarget, mm and a unit quaternion ``[q1, q2, q3, q4] = [w, x, y, z]`` (``q1 >=
0``); the configuration ``[0,0,0,0]`` with ``ConfL \Off`` (the controller picks the
nearest). Speed: a predefined ``v..`` when the speed is one, else a module constant
``speeddata``. Blend: the largest predefined zone whose TCP radius fits the safe blend
(``z0`` 0.3 mm ... ``z200``), ``fine`` below 0.3 mm and at targets. Names (RAPID
identifiers): at most 32 characters, a letter then letters, digits, ``_``; the module is
``MOD_<name>``. Long tours: procedures of at most :data:`PAGE_MOVES` moves in the module.
"""

from __future__ import annotations

from antpath.service.artifacts.programs.common import (
    Motion,
    Move,
    ProgramFile,
    chunks,
    fmt,
    header_lines,
    rapid_confdata,
    sanitise,
)

EXTENSION = "mod"
#: The language's keywords (and motion instructions): never a program name.
RESERVED = frozenset("""
ALIAS AND BACKWARD CASE CONNECT CONST DEFAULT DIV DO ELSE ELSEIF ENDFOR ENDFUNC ENDIF
ENDMODULE ENDPROC ENDRECORD ENDTEST ENDTRAP ENDWHILE ERROR EXIT FALSE FOR FROM FUNC GOTO IF
INOUT LOCAL MOD MODULE NOSTEPIN NOT NOVIEW OR PERS PROC RAISE READONLY RECORD RETRY RETURN
STEP SYSMODULE TEST THEN TO TRAP TRUE TRYNEXT UNDO VAR VIEWONLY WHILE WITH XOR
MOVEL MOVEJ MOVEC MOVEABSJ CONFL CONFJ STOP WAITTIME TPWRITE
""".split())
MAX_NAME = 32 - 4          # room for the module's MOD_ prefix
PAGE_MOVES = 1000
#: Predefined zonedata: name -> pzone_tcp (mm).
ZONES = (("z0", 0.3), ("z1", 1.0), ("z5", 5.0), ("z10", 10.0), ("z15", 15.0), ("z20", 20.0),
         ("z30", 30.0), ("z40", 40.0), ("z50", 50.0), ("z60", 60.0), ("z80", 80.0),
         ("z100", 100.0), ("z150", 150.0), ("z200", 200.0))
#: Predefined speeddata (v_tcp mm/s).
SPEEDS = (5, 10, 20, 30, 40, 50, 60, 80, 100, 150, 200, 300, 400, 500, 600, 800, 1000, 1500,
          2000)


def program_name(name: str, pages: int = 1) -> str:
    """The RAPID procedure name for ``name`` (room kept for a page suffix)."""
    return sanitise(name, max_len=MAX_NAME - (4 if pages > 1 else 0), reserved=RESERVED)


def zone(blend: float) -> tuple[str, float]:
    """The zone for a safe blend (mm) and its TCP radius."""
    best = ("fine", 0.0)
    for z, r in ZONES:
        if r <= blend + 1e-9:
            best = (z, r)
    return best


def robtarget(motion: Motion, move: Move) -> str:
    """The move's RAPID robtarget: mm, the unit quaternion, configuration 0, no axes."""
    x, y, z = move.position
    q = motion.quaternion_at(move)
    conf = "0,0,0,0"
    if move.config is not None and move.joints is not None:
        conf = ",".join(str(c) for c in rapid_confdata(move.joints, move.config))
    return (f"[[{fmt(x, 3)},{fmt(y, 3)},{fmt(z, 3)}],[{','.join(fmt(v, 8) for v in q)}],"
            f"[{conf}],[9E9,9E9,9E9,9E9,9E9,9E9]]")


def _move_lines(motion: Motion, idx: range, speed: str) -> list[str]:
    out = []
    for i in idx:
        m = motion.moves[i]
        zname, used = zone(m.blend)
        what = "target" if m.target else "corner"
        clear = "" if m.clearance is None else f", clearance {fmt(m.clearance, 2)} mm"
        verb = "MoveJ" if m.kind == "joint" else "MoveL"
        own = speed if m.speed is None else f"[{fmt(m.speed, 1)},500,5000,1000]"
        if m.joints is not None and m.kind == "joint" and i > 0:  # a planned joint motion
            out.append(f"    MoveAbsJ [[{','.join(fmt(v, 4) for v in m.joints)}],"
                       f"[9E9,9E9,9E9,9E9,9E9,9E9]]\\NoEOffs, {own}, {zname}, tool0;"
                       f" ! {i + 1} {what}, blend {fmt(used, 1)} mm{clear}")
            continue
        out.append(f"    {verb} {robtarget(motion, m)}, {own}, {zname}, tool0 \\WObj:=wobj0;"
                   f" ! {i + 1} {what}, blend {fmt(used, 1)} mm{clear}")
    return out


def render(motion: Motion) -> list[ProgramFile]:
    """The program as one module file."""
    pages = chunks(len(motion.moves), PAGE_MOVES)
    name = program_name(motion.name, len(pages))
    lines = [f"MODULE MOD_{name}"]
    lines += [f"  ! {h}" for h in header_lines(
        motion, written=[zone(m.blend)[1] for m in motion.moves])]
    lines.append("  ! tool0/wobj0: replace by the tool and work object the plan was made for")
    if float(motion.speed) in SPEEDS:
        speed = f"v{int(motion.speed)}"
    else:
        speed = "v_antpath"
        lines.append(f"  CONST speeddata v_antpath := [{fmt(motion.speed, 1)},500,5000,1000];")
    home = None
    if motion.home is not None:
        home = ("    MoveAbsJ [[" + ",".join(fmt(v, 4) for v in motion.home)
                + "],[9E9,9E9,9E9,9E9,9E9,9E9]]\\NoEOffs, " + speed + ", fine, tool0; ! home")
    # a robot plan's robtargets carry the planned branch (confdata): the controller keeps it
    confs = ["    ConfJ \\On;", "    ConfL \\On;"] if motion.robot else ["    ConfL \\Off;"]
    lines += ["", f"  PROC {name}()", *confs]
    if home:
        lines.append(home)
    if len(pages) == 1:
        lines += _move_lines(motion, pages[0], speed)
    else:
        lines += [f"    {name}_{k + 1};" for k in range(len(pages))]
    if home:
        lines.append(home)
    lines.append("  ENDPROC")
    if len(pages) > 1:
        for k, idx in enumerate(pages):
            lines += ["", f"  PROC {name}_{k + 1}()",
                      f"    ! moves {idx.start + 1} to {idx.stop} of {len(motion.moves)}"]
            lines += _move_lines(motion, idx, speed)
            lines.append("  ENDPROC")
    lines.append("ENDMODULE")
    return [ProgramFile(f"{name}.{EXTENSION}", "\n".join(lines) + "\n")]
