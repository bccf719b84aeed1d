"""Malformed inputs, generated in code (no committed blobs).

``MESHES``: file name -> (bytes, regex the problem's ``detail`` must match). Every entry is
a mesh upload the service must refuse with a 4xx problem naming the problem.
``SCENES`` / ``PLANS``: malformed JSON documents (or raw bodies) for POST /scenes and
POST /plans, each with the field or words its problem must name.
"""

from __future__ import annotations

import struct
import zlib
from typing import Any

import trimesh


def _binary_stl(claimed: int, triangles: list[list[float]], header: bytes = b"") -> bytes:
    head = header.ljust(80, b"\0")[:80]
    body = b"".join(struct.pack("<12fH", *t, 0) for t in triangles)
    return head + struct.pack("<I", claimed) + body


TRI = [0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0]
NAN_TRI = [0, 0, 1, float("nan"), 0, 0, 1, 0, 0, 0, 1, 0]
INF_TRI = [0, 0, 1, float("inf"), 0, 0, 1, 0, 0, 0, 1, 0]
ZERO_TRI = [0, 0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]
LINE_TRI = [0, 0, 1, 0, 0, 0, 1, 1, 1, 2, 2, 2]            # collinear: zero area too


def good_stl() -> bytes:
    out = trimesh.creation.box(extents=(1, 1, 1)).export(file_type="stl")
    return out if isinstance(out, bytes) else out.encode()


def _png() -> bytes:
    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    ihdr = struct.pack(">IIBBBBB", 4, 4, 8, 2, 0, 0, 0)
    raw = b"".join(b"\0" + b"\x80\x40\x20" * 4 for _ in range(4))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw))
            + chunk(b"IEND", b""))


def meshes() -> dict[str, tuple[bytes, str]]:
    good = good_stl()
    no_tris = r"no triangles|cannot read|truncated|holds|claims"
    return {
        "truncated.stl": (good[: 84 + 50 * 5 + 17], no_tris),
        "claims_more.stl": (_binary_stl(1000, [TRI] * 3), no_tris),
        "claims_fewer.stl": (_binary_stl(1, [TRI] * 3)[:-7], no_tris),
        "header_only.stl": (_binary_stl(0, []), no_tris),
        "ascii_garbage.stl": (b"solid x\nfacet normal 0 0 1\n outer loop\n  vertex 1 2 zz\n"
                              b"  vertex\nendloop\n", no_tris),
        "ascii_binary_noise.stl": (b"solid \xff\xfe\x00\x01 garbage endsolid", no_tris),
        "ascii_unterminated.stl": (b"solid a\n" + b"facet normal 0 0 1\n" * 1000, no_tris),
        "nan.stl": (_binary_stl(1, [NAN_TRI]), r"non-finite"),
        "inf.stl": (_binary_stl(2, [TRI, INF_TRI]), r"non-finite"),
        "zero_area.stl": (_binary_stl(3, [ZERO_TRI, ZERO_TRI, LINE_TRI]), r"degenerate"),
        "empty.stl": (b"", r"empty"),
        "bomb.stl": (_binary_stl(2**32 - 1, [TRI] * 2), no_tris),
        "bomb_header_solid.stl": (_binary_stl(2**31, [TRI], header=b"solid bomb"), no_tris),
        "png.stl": (_png(), no_tris),
        "png.ply": (_png(), r"cannot read|no triangles"),
        "png.obj": (_png(), r"cannot read|no triangles"),
        "nul.stl": (b"\0" * 4096, no_tris),
        "obj_short_vertex.obj": (b"v 1 2\nv 1 2 3\nf 1 2 3 4\n", r"cannot read|no triangles"),
        "obj_bad_index.obj": (b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n",
                              r"cannot read|index|no triangles"),
        "obj_nan.obj": (b"v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", r"non-finite"),
        "obj_inf.obj": (b"v inf 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", r"non-finite"),
        "ply_huge_count.ply": (b"ply\nformat binary_little_endian 1.0\nelement vertex "
                               b"1000000000\nproperty float x\nproperty float y\n"
                               b"property float z\nend_header\n", r"cannot read|no triangles"),
        "ply_garbage_header.ply": (b"ply\nformat ascii 1.0\nelement vertex 3\nzzz\n",
                                   r"cannot read|no triangles"),
    }


def meshes_needing_fixes() -> dict[str, tuple[bytes, str]]:
    """Corpus entries that crashed the service when found (kept apart to name the bug)."""
    head = (b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            b"property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
            b"end_header\n0 0 0\n1 0 0\n0 1 0\n")
    return {
        "ply_face_index_out_of_range.ply": (head + b"3 0 1 7\n", r"index|vertex|cannot read"),
        "ply_negative_face_index.ply": (head + b"3 0 1 -9\n", r"index|vertex|cannot read"),
    }


W = {"workspace": {"min": [0, 0, 0], "max": [4, 4, 4]}, "cells": [4, 4, 4]}


def deep_list(n: int) -> str:
    return "[" * n + "]" * n


def deep_object(n: int) -> str:
    return '{"a":' * n + "1" + "}" * n


#: name -> (JSON body or raw str/bytes, regex over "field: detail")
SCENES: dict[str, tuple[Any, str]] = {
    "not an object": ([1, 2, 3], r"body"),
    "a string": ('"scene"', r"body"),
    "not JSON": ("scene", r"^body: .*not valid JSON"),
    "null": (None, r"body"),
    "workspace wrong type": ({"workspace": "big", "cells": [1, 1, 1]}, r"workspace"),
    "workspace missing": ({"cells": [1, 1, 1]}, r"workspace"),
    "bad unit": ({"units": "cm", "workspace": {"min": [0, 0, 0], "max": [4, 4, 4]},
                  "cells": [1, 1, 1]}, r"units"),
    "workspace flat": ({"workspace": {"min": [0, 0, 0], "max": [4, 4, 0]}, "cells": [1, 1, 1]},
                       r"workspace\.max"),
    "workspace 2d": ({"workspace": {"min": [0, 0], "max": [4, 4]}, "cells": [1, 1, 1]},
                     r"workspace\.m"),
    "huge coordinate": ({"workspace": {"min": [0, 0, 0], "max": [1e308, 1, 1]},
                         "cells": [1, 1, 1]}, r"workspace\.max\[0\]"),
    "huge integer": ('{"workspace":{"min":[0,0,0],"max":[1' + "0" * 400 + ',1,1]},'
                     '"cells":[1,1,1]}', r"workspace|body"),
    "NaN literal": ('{"workspace":{"min":[NaN,0,0],"max":[1,1,1]},"cells":[1,1,1]}',
                    r"workspace\.min\[0\]|body"),
    "Infinity literal": ('{"workspace":{"min":[0,0,0],"max":[Infinity,1,1]},"cells":[1,1,1]}',
                         r"workspace\.max\[0\]|body"),
    "negative cells": ({**W, "cells": [-1, 2, 2]}, r"cells\[0\]"),
    "zero cells": ({**W, "cells": [2, 0, 2]}, r"cells\[1\]"),
    "fractional cells": ({**W, "cells": [1.5, 2, 2]}, r"cells\[0\]"),
    "cells as string": ({**W, "cells": "4,4,4"}, r"cells"),
    "too many cells": ({**W, "cells": [100000, 100000, 100000]}, r"cells.*limit|limit"),
    "pitch tiny": ({"workspace": W["workspace"], "pitch": 1e-9}, r"pitch"),
    "pitch negative": ({"workspace": W["workspace"], "pitch": -1}, r"pitch"),
    "cells and pitch": ({**W, "pitch": 1.0}, r"cells|pitch"),
    "unknown top field": ({**W, "colour": "red"}, r"colour"),
    "unknown tool": ({**W, "tool": {"cone": 1}}, r"tool"),
    "two tools": ({**W, "tool": {"sphere": 0.1, "box": [0.1, 0.1, 0.1]}}, r"tool"),
    "negative sphere tool": ({**W, "tool": {"sphere": -0.5}}, r"tool\.sphere"),
    "negative box tool": ({**W, "tool": {"box": [0.1, -0.1, 0.1]}}, r"tool\.box\[1\]"),
    "tool bigger than workspace": ({**W, "tool": {"sphere": 100}}, r"tool\.sphere"),
    "connectivity 7": ({**W, "connectivity": "7"}, r"connectivity"),
    "connectivity list": ({**W, "connectivity": [26]}, r"connectivity"),
    "obstacles not a list": ({**W, "obstacles": {"box": 1}}, r"obstacles"),
    "empty obstacle": ({**W, "obstacles": [{}]}, r"obstacles\[0\]"),
    "two kinds": ({**W, "obstacles": [{"box": {"min": [0, 0, 0], "max": [1, 1, 1]},
                                       "sphere": {"center": [0, 0, 0], "radius": 1}}]},
                  r"obstacles\[0\]"),
    "box inverted": ({**W, "obstacles": [{"box": {"min": [1, 1, 1], "max": [0, 2, 2]}}]},
                     r"obstacles\[0\]\.box\.max"),
    "box extra key": ({**W, "obstacles": [{"box": {"min": [0, 0, 0], "max": [1, 1, 1],
                                                   "colour": 1}}]}, r"obstacles\[0\]\.box"),
    "sphere negative radius": ({**W, "obstacles": [{"sphere": {"center": [1, 1, 1],
                                                               "radius": -2}}]},
                               r"obstacles\[0\]\.sphere\.radius"),
    "cylinder bad axis": ({**W, "obstacles": [{"cylinder": {"center": [1, 1, 1], "radius": 1,
                                                            "height": 1, "axis": "w"}}]},
                          r"obstacles\[0\]\.cylinder\.axis"),
    "points zero": ({**W, "obstacles": [{"points": [0, 3]}]}, r"obstacles\[0\]\.points\[0\]"),
    "points beyond grid": ({**W, "obstacles": [{"points": [3, 65]}]},
                           r"obstacles\[0\]\.points"),
    "points range inverted": ({**W, "obstacles": [{"points": {"from": 9, "to": 2}}]},
                              r"obstacles\[0\]\.points\.to"),
    "points huge range": ({**W, "obstacles": [{"points": {"from": 1, "to": 2**53}}]},
                          r"obstacles\[0\]\.points\.to"),
    "points empty": ({**W, "obstacles": [{"points": []}]}, r"obstacles\[0\]\.points"),
    "mesh by server path": ({**W, "obstacles": [{"mesh": "/etc/passwd"}]},
                            r"obstacles\[0\]\.mesh.*server paths"),
    "mesh by relative path": ({**W, "obstacles": [{"mesh": "../../antpath.sqlite3"}]},
                              r"obstacles\[0\]\.mesh.*server paths"),
    "mesh and mesh_id": ({**W, "obstacles": [{"mesh": "a.stl", "mesh_id": "0" * 64}]},
                         r"obstacles\[0\]"),
    "mesh_id traversal": ({**W, "obstacles": [{"mesh_id": "../../../etc/passwd"}]},
                          r"obstacles\[0\]\.mesh_id.*no mesh"),
    "mesh_id absolute": ({**W, "obstacles": [{"mesh_id": "/etc/passwd"}]},
                         r"obstacles\[0\]\.mesh_id.*no mesh"),
    "mesh_id encoded": ({**W, "obstacles": [{"mesh_id": "%2e%2e%2f%2e%2e%2fetc"}]},
                        r"obstacles\[0\]\.mesh_id.*no mesh"),
    "mesh_id unknown": ({**W, "obstacles": [{"mesh_id": "f" * 64}]},
                        r"obstacles\[0\]\.mesh_id.*no mesh"),
    "mesh_id too long": ({**W, "obstacles": [{"mesh_id": "a" * 10000}]},
                         r"obstacles\[0\]\.mesh_id"),
    "mesh scale zero": ({**W, "obstacles": [{"mesh_id": "f" * 64, "scale": 0}]},
                        r"obstacles\[0\]"),
    "too many obstacles": ({**W, "obstacles": [{"sphere": {"center": [1, 1, 1], "radius": 0}}]
                            * 1001}, r"obstacles"),
    "deeply nested list": (deep_list(100_000), r"body"),
    "deeply nested object": (deep_object(50_000), r"body"),
    "nested in a field": ('{"workspace":' + deep_object(20_000) + "}", r"workspace|body"),
    "truncated JSON": ('{"workspace": {"min": [0, 0', r"^body: .*not valid JSON"),
    "not UTF-8": (b'\xff\xfe{"workspace": 1}', r"^body: .*not valid JSON"),
    "empty body": (b"", r"body"),
}


def plans(scene_id: str) -> dict[str, tuple[Any, str]]:
    s = {"scene_id": scene_id}
    return {
        "no scene": ({"points": [1, 2]}, r"scene_id"),
        "unknown scene": ({"scene_id": "0" * 32, "points": [1, 2]}, r"scene_id"),
        "scene traversal": ({"scene_id": "../../etc/passwd", "points": [1, 2]}, r"scene_id"),
        "scene id too long": ({"scene_id": "a" * 1000, "points": [1, 2]}, r"scene_id"),
        "no targets": (s, r"waypoints or points"),
        "both targets": ({**s, "points": [1, 2], "waypoints": [[1, 1, 1], [2, 2, 2]]},
                         r"waypoints or points"),
        "one point": ({**s, "points": [1]}, r"points"),
        "point zero": ({**s, "points": [0, 2]}, r"points\[0\]"),
        "point beyond grid": ({**s, "points": [1, 65]}, r"points\[1\]"),
        "point huge": ({**s, "points": [1, 2**70]}, r"points\[1\]"),
        "points as string": ({**s, "points": "1,2"}, r"points"),
        "waypoint 2d": ({**s, "waypoints": [[1, 1], [2, 2]]}, r"waypoints\[0\]"),
        "waypoint outside": ({**s, "waypoints": [[0.5, 0.5, 0.5], [100, 1, 1]]},
                             r"waypoints\[1\]|waypoint 1"),
        "waypoint huge": ({**s, "waypoints": [[0.5, 0.5, 0.5], [1e300, 1, 1]]},
                          r"waypoints\[1\]\[0\]"),
        "too many waypoints": ({**s, "points": [1, 2] * 501}, r"points"),
        "bad mode": ({**s, "points": [1, 2], "mode": "fast"}, r"mode"),
        "bad end": ({**s, "points": [1, 2], "end": "never"}, r"end"),
        "bad preset": ({**s, "points": [1, 2], "preset": "turbo"}, r"preset"),
        "closed as string": ({**s, "points": [1, 2], "closed": "maybe"}, r"closed"),
        "closed as 'yes'": ({**s, "points": [1, 2], "closed": "yes"}, r"closed"),
        "smooth as 1": ({**s, "points": [1, 2], "smooth": 1}, r"smooth"),
        "smooth as 'true'": ({**s, "points": [1, 2], "smooth": "true"}, r"smooth"),
        "negative seed": ({**s, "points": [1, 2], "seed": -1}, r"seed"),
        "huge seed": ({**s, "points": [1, 2], "seed": 2**64}, r"seed"),
        "seed as float": ({**s, "points": [1, 2], "seed": 1.5}, r"seed"),
        "unknown field": ({**s, "points": [1, 2], "speed": 3}, r"speed"),
        "unknown param": ({**s, "points": [1, 2], "params": {"gamma": 1}}, r"params\.gamma"),
        "huge colonies": ({**s, "points": [1, 2], "params": {"colonies": 10**12}},
                          r"params\.colonies"),
        "negative ants": ({**s, "points": [1, 2], "params": {"ants": -4}}, r"params\.ants"),
        "fractional ants": ({**s, "points": [1, 2], "params": {"ants": 2.5}},
                            r"params\.ants"),
        "rho one": ({**s, "points": [1, 2], "params": {"rho": 1.0}}, r"params\.rho"),
        "tau0 zero": ({**s, "points": [1, 2], "params": {"tau0": 0}}, r"params\.tau0"),
        "params not an object": ({**s, "points": [1, 2], "params": [1, 2]}, r"params"),
        "deeply nested": ('{"scene_id":' + deep_list(100_000) + "}", r"body|scene_id"),
        "closed with a fixed end": ({**s, "points": [1, 2, 3], "mode": "auto",
                                     "closed": True, "end": "fixed"}, r"^end: .*closed"),
        "zero tool speed": ({**s, "points": [1, 2], "tool_speed": 0, "tool_acceleration": 1},
                            r"tool_speed"),
        "negative tool acceleration": ({**s, "points": [1, 2], "tool_speed": 1,
                                        "tool_acceleration": -2}, r"tool_acceleration"),
        "tool speed alone": ({**s, "points": [1, 2], "tool_speed": 1}, r"tool_acceleration"),
        "zero move tolerance": ({**s, "points": [1, 2], "move_tolerance": 0},
                                r"move_tolerance"),
        "tool speed as string": ({**s, "points": [1, 2], "tool_speed": "fast",
                                  "tool_acceleration": 1}, r"tool_speed"),
    }
