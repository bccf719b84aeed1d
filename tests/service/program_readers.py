"""Small independent readers of the five dialects (tests only): text -> poses and blends.

Each returns one :class:`Read` per motion to a Cartesian pose, in program order, with the
position in mm (robot base frame), the orientation as a scipy ``Rotation`` built from the
dialect's own convention, and the blend the line asks for in mm. Nothing here imports the
generators' conversions.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

NUM = r"[-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?"


@dataclass
class Read:
    position: np.ndarray       # (3,) mm
    rotation: Rotation
    blend: float               # mm
    verb: str


def kawasaki_as(text: str) -> list[Read]:
    assert text.startswith(".PROGRAM ") and text.rstrip().endswith(".END")
    assert re.search(rf"^\s*SPEED {NUM} MM/S ALWAYS$", text, re.M)
    out, acc = [], None
    for line in text.splitlines():
        line = line.split(";")[0].strip()
        m = re.fullmatch(rf"ACCURACY ({NUM})( FINE)?( ALWAYS)?", line)
        if m:
            if not m.group(3):
                acc = 0.0 if m.group(2) else float(m.group(1))
            continue
        m = re.fullmatch(r"(LMOVE|JMOVE) TRANS\(([^)]*)\)", line)
        if m:
            v = [float(s) for s in m.group(2).split(",")]
            assert len(v) == 6 and acc is not None
            out.append(Read(np.array(v[:3]), Rotation.from_euler("ZYZ", v[3:], degrees=True),
                            acc, m.group(1)))
            acc = None
    return out


def kuka_krl(text: str) -> list[Read]:
    assert text.startswith("DEF ") and text.rstrip().endswith("END")
    assert re.search(rf"^\s*\$VEL\.CP = {NUM}", text, re.M)
    out, cdis = [], None
    # a POS, or an E6POS with Status and Turn (a robot plan)
    frame = (rf"\{{X ({NUM}), Y ({NUM}), Z ({NUM}), A ({NUM}), B ({NUM}), C ({NUM})"
             r"(?:, S 'B[01]{3}', T 'B[01]{6}')?\}")
    for line in text.splitlines():
        line = line.split(";")[0].strip()
        m = re.fullmatch(rf"\$APO\.CDIS = ({NUM})", line)
        if m:
            cdis = float(m.group(1))
            continue
        m = re.fullmatch(rf"(LIN|PTP) {frame}( C_DIS)?", line)
        if m:
            v = [float(m.group(k)) for k in range(2, 8)]
            blend = 0.0
            if m.group(8):
                assert cdis is not None
                blend = cdis
            out.append(Read(np.array(v[:3]), Rotation.from_euler("ZYX", v[3:], degrees=True),
                            blend, m.group(1)))
    return out


RAPID_ZONES = {"fine": 0.0, "z0": 0.3, "z1": 1.0, "z5": 5.0, "z10": 10.0, "z15": 15.0,
               "z20": 20.0, "z30": 30.0, "z40": 40.0, "z50": 50.0, "z60": 60.0, "z80": 80.0,
               "z100": 100.0, "z150": 150.0, "z200": 200.0}


def abb_rapid(text: str) -> list[Read]:
    assert text.startswith("MODULE ") and text.rstrip().endswith("ENDMODULE")
    out = []
    target = (rf"\[\[({NUM}),({NUM}),({NUM})\],\[({NUM}),({NUM}),({NUM}),({NUM})\],"
              rf"\[-?\d+,-?\d+,-?\d+,\d+\],\[9E9,9E9,9E9,9E9,9E9,9E9\]\]")
    for line in text.splitlines():
        line = line.split("!")[0].strip()
        # the speed: a speeddata name, or a literal one (a move timed by the plan)
        m = re.fullmatch(rf"(MoveL|MoveJ) {target}, (\w+|\[{NUM},500,5000,1000\]), (\w+), "
                         r"tool0 \\WObj:=wobj0;", line)
        if m:
            p = [float(m.group(k)) for k in range(2, 5)]
            w, x, y, z = (float(m.group(k)) for k in range(5, 9))
            assert abs(w * w + x * x + y * y + z * z - 1) < 1e-6 and w >= 0
            out.append(Read(np.array(p), Rotation.from_quat([x, y, z, w]),
                            RAPID_ZONES[m.group(10)], m.group(1)))
    return out


def fanuc_tp(texts: list[str], *, decel_time: float = 1.0) -> list[Read]:
    out = []
    for text in texts:
        assert text.startswith("/PROG ") and text.rstrip().endswith("/END")
        mn = text.split("/MN\n")[1].split("/POS\n")[0].splitlines()
        assert len(mn) <= 9999
        pos: dict[int, list[float]] = {}
        for m in re.finditer(r"P\[(\d+)\]\{\n   GP1:\n\tUF : 0, UT : 1,\t\tCONFIG : '[^']*',\n"
                             rf"\tX = +({NUM})  mm,\tY = +({NUM})  mm,\tZ = +({NUM})  mm,\n"
                             rf"\tW = +({NUM}) deg,\tP = +({NUM}) deg,\tR = +({NUM}) deg\n}};",
                             text):
            pos[int(m.group(1))] = [float(m.group(k)) for k in range(2, 8)]
        for k, line in enumerate(mn):
            num, _, body = line.partition(":")
            assert int(num) == k + 1 and body.rstrip().endswith(";")
            m = re.fullmatch(r"(L|J) P\[(\d+)\] (\d+)(mm/sec|%) (FINE|CNT100) ;", body)
            if m and int(m.group(2)) in pos:
                v = pos[int(m.group(2))]
                speed = float(m.group(3))
                blend = speed * decel_time / 2 if m.group(5) == "CNT100" else 0.0
                out.append(Read(np.array(v[:3]),
                                Rotation.from_euler("xyz", v[3:], degrees=True), blend,
                                m.group(1)))
    return out


def urscript(text: str) -> list[Read]:
    assert text.startswith("def ") and text.rstrip().endswith("end")
    out = []
    for line in text.splitlines():
        line = line.split("#")[0].strip()
        m = re.fullmatch(rf"(movel|movej)\(p\[([^\]]*)\], a=({NUM}), v=({NUM}), r=({NUM})\)",
                         line)
        if m:
            v = [float(s) for s in m.group(2).split(",")]
            out.append(Read(np.array(v[:3]) * 1000.0, Rotation.from_rotvec(v[3:]),
                            float(m.group(5)) * 1000.0, m.group(1)))
    return out


def read(fmt: str, texts: list[str]) -> list[Read]:
    """All the poses of a program given as its files' texts."""
    if fmt == "fanuc-tp":
        return fanuc_tp(texts)
    assert len(texts) == 1
    return {"kawasaki-as": kawasaki_as, "kuka-krl": kuka_krl, "abb-rapid": abb_rapid,
            "urscript": urscript}[fmt](texts[0])


# ----------------------------------------------------------------------------- the arm's branch


@dataclass
class Branch:
    """What a program says about the arm's configuration at one move."""

    flags: tuple[bool, bool, bool] | None   # front, up, flip (None: not stated)
    joints: np.ndarray | None               # degrees (a joint target), else None
    turns: dict[int, int]                   # per axis (0-based) a turn/quadrant/sign word


def read_branches(fmt: str, texts: list[str]) -> list[Branch]:
    """Every move's stated branch, decoding each vendor's words back to antpath's flags."""
    text = "\n".join(texts)
    out: list[Branch] = []
    if fmt == "kawasaki-as":
        for line in text.splitlines():
            line = line.split(";")[0].strip()
            m = re.fullmatch(r"JMOVE #\[([^\]]*)\]", line)
            if m:
                out.append(Branch(None, np.array([float(v) for v in m.group(1).split(",")]), {}))
            elif line.startswith("LMOVE "):
                out.append(Branch(None, None, {}))
    elif fmt == "urscript":
        for line in text.splitlines():
            m = re.match(r"\s*movej\(\[([^\]]*)\]", line)
            if m:
                q = np.degrees([float(v) for v in m.group(1).split(",")])
                out.append(Branch(None, q, {}))
            elif re.match(r"\s*movel\(", line):
                out.append(Branch(None, None, {}))
    elif fmt == "kuka-krl":
        for line in text.splitlines():
            line = line.split(";")[0].strip()
            m = re.search(r"S 'B([01]{3})', T 'B([01]{6})'", line)
            if m and re.match(r"(LIN|PTP) ", line):
                s, t = int(m.group(1), 2), int(m.group(2), 2)
                out.append(Branch((not s & 1, not s & 2, bool(s & 4)), None,
                                  {k: -1 if t >> k & 1 else 1 for k in range(6)}))
            elif re.match(r"PTP \{A1 ", line):
                q = [float(v) for v in re.findall(rf"A\d ({NUM})", line)]
                out.append(Branch(None, np.array(q), {}))
    elif fmt == "abb-rapid":
        for line in text.splitlines():
            line = line.split("!")[0].strip()
            m = re.search(r"\],\[(-?\d+),(-?\d+),(-?\d+),(\d+)\],\[9E9", line)
            if m and re.match(r"Move[LJ] ", line):
                c1, c4, c6, cx = (int(g) for g in m.groups())
                out.append(Branch((not cx & 4, not cx & 2, bool(cx & 1)), None,
                                  {0: c1, 3: c4, 5: c6}))
            elif line.startswith("MoveAbsJ "):
                q = [float(v) for v in re.search(r"\[\[([^\]]*)\]", line).group(1).split(",")]
                out.append(Branch(None, np.array(q), {}))
    elif fmt == "fanuc-tp":
        for body in re.findall(r"P\[\d+\]\{(.*?)\};", text, re.S):
            m = re.search(r"CONFIG : '([FN]) ([UD]) ([TB]), (-?\d+), (-?\d+), (-?\d+)'", body)
            if m:
                f, u, t, t1, t4, t6 = m.groups()
                out.append(Branch((t == "T", u == "U", f == "F"), None,
                                  {0: int(t1), 3: int(t4), 5: int(t6)}))
            else:
                q = [float(v) for v in re.findall(rf"J\d = +({NUM}) deg", body)]
                out.append(Branch(None, np.array(q), {}))
    return out
