"""Robot programs: every dialect read back by its own reader, blends, names, paging, goldens."""

from __future__ import annotations

import json
import re
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from antpath.service.artifacts.programs import FORMATS, ProgramOptions, dialect, render
from antpath.service.artifacts.programs.common import (
    CLEARANCE_MARGIN_MM,
    prepare,
    safe_blends,
    target_mask,
)
from antpath.service.errors import UserError
from tests.helpers import DATA
from tests.service.program_readers import read

GOLDEN = DATA / "programs"
PLAN = json.loads((GOLDEN / "rs010n-manual.json").read_text())
EXT = {"kawasaki-as": "pg", "kuka-krl": "src", "abb-rapid": "mod", "fanuc-tp": "ls",
       "urscript": "script"}


def angle_deg(a: Rotation, b: Rotation) -> float:
    return float(np.degrees((a.inv() * b).magnitude()))


def expected(plan: dict[str, Any], options: ProgramOptions) -> tuple[np.ndarray, Rotation]:
    """Waypoints in the robot frame (mm) and the tool orientation there, computed here."""
    wp = np.asarray(plan["waypoints"], float)
    tool = Rotation.from_euler("xyz", options.orientation, degrees=True)
    if options.base is None:
        return wp * 1000.0, tool
    b = np.asarray(options.base, float)
    rb = Rotation.from_euler("xyz", b[3:], degrees=True)
    return rb.inv().apply(wp - b[:3]) * 1000.0, rb.inv() * tool


def check_program(fmt: str, plan: dict[str, Any], options: ProgramOptions) -> list[Any]:
    files = render(plan, fmt, options)
    got = read(fmt, [f.text for f in files])
    pos, rot = expected(plan, options)
    assert len(got) == len(pos)
    for g, p in zip(got, pos, strict=True):
        assert np.linalg.norm(g.position - p) < 1e-3, (g.position, p)
        assert angle_deg(g.rotation, rot) < 1e-3
    return got


# ----------------------------------------------------------------------------- poses


@pytest.mark.parametrize("fmt", FORMATS)
def test_demo_plan_read_back_default_options(fmt: str) -> None:
    got = check_program(fmt, PLAN, ProgramOptions())
    # the default orientation points the tool straight down in the scene
    z = got[0].rotation.apply([0.0, 0.0, 1.0])
    assert np.allclose(z, [0.0, 0.0, -1.0], atol=1e-5)  # within 1e-3 degrees
    blends = np.array([g.blend for g in got])
    targets = target_mask(PLAN, len(got))
    assert targets.sum() == 4 and np.all(blends[targets] == 0.0)


@pytest.mark.parametrize("fmt", FORMATS)
def test_demo_plan_with_base_and_orientation(fmt: str) -> None:
    check_program(fmt, PLAN, ProgramOptions(orientation=(-10.0, 170.0, 33.0),
                                            base=(0.2, -0.5, 0.1, 0.0, 0.0, 90.0)))


rotations = st.tuples(*[st.floats(-1.0, 1.0, allow_nan=False)] * 4).filter(
    lambda q: 0.1 < float(np.linalg.norm(q)))


def _angles(q: tuple[float, ...]) -> tuple[float, float, float]:
    r = Rotation.from_quat(np.asarray(q) / np.linalg.norm(q))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # gimbal lock: any solution will do
        return tuple(float(a) for a in r.as_euler("xyz", degrees=True))  # type: ignore[return-value]


# Each dialect's convention over random orientations (AS Z-Y-Z, KRL Z-Y'-X'', RAPID
# quaternions w-x-y-z, Fanuc W-P-R fixed X-Y-Z, UR a rotation vector), including the gimbal
# cases (multiples of 90 degrees) and a random base frame.
special = st.sampled_from([(180.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 90.0, 0.0),
                           (90.0, -90.0, 45.0), (0.0, 180.0, 180.0), (-180.0, 0.0, 90.0)])


@pytest.mark.parametrize("fmt", FORMATS)
@settings(max_examples=60, deadline=None)
@given(q=rotations, base_q=rotations, special_ori=special, use_special=st.booleans(),
       base_xyz=st.tuples(*[st.floats(-2.0, 2.0, allow_nan=False)] * 3))
def test_random_orientations_read_back(fmt: str, q: tuple[float, ...], base_q: tuple[float, ...],
                                       special_ori: tuple[float, float, float],
                                       use_special: bool,
                                       base_xyz: tuple[float, float, float]) -> None:
    ori = special_ori if use_special else _angles(q)
    options = ProgramOptions(orientation=ori, base=(*base_xyz, *_angles(base_q)))
    check_program(fmt, PLAN, options)


# ----------------------------------------------------------------------------- blends


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("blend", [0.0, 2.0, 10.0, 500.0])
def test_written_blends_never_exceed_the_clearance(fmt: str, blend: float) -> None:
    got = read(fmt, [f.text for f in render(PLAN, fmt, ProgramOptions(blend=blend))])
    clear = np.asarray(PLAN["waypoint_clearance"]) * 1000.0
    wp = np.asarray(PLAN["waypoints"]) * 1000.0
    seg = np.linalg.norm(np.diff(wp, axis=0), axis=1)
    for i, g in enumerate(got):
        assert 0.0 <= g.blend <= blend + 1e-9
        # (a vertex closer than the margin gets no blend at all: the taut path grazes)
        assert g.blend <= max(clear[i] - CLEARANCE_MARGIN_MM, 0.0) + 1e-9
        if 0 < i < len(got) - 1:
            assert g.blend <= min(seg[i - 1], seg[i]) / 2 + 1e-9
    if blend >= 10.0 and fmt != "fanuc-tp":
        assert any(g.blend > 0 for g in got)  # the demo has corners worth rounding


def test_fanuc_blends_only_beyond_the_stopping_distance() -> None:
    fast = read("fanuc-tp", [f.text for f in render(PLAN, "fanuc-tp", ProgramOptions())])
    assert all(g.blend == 0.0 for g in fast)  # 250 mm/s: CNT100 would need 125 mm
    # 2 mm/s: CNT100 needs 1 mm of safe blend (the taut plan grazes; its widest corner: 2.5 mm)
    slow = read("fanuc-tp", [f.text for f in render(PLAN, "fanuc-tp",
                                                    ProgramOptions(speed=2.0, blend=20.0))])
    clear = np.asarray(PLAN["waypoint_clearance"]) * 1000.0
    assert any(g.blend > 0 for g in slow)
    assert all(g.blend <= max(clear[i] - CLEARANCE_MARGIN_MM, 0.0)
               for i, g in enumerate(slow))


def _scene_world() -> Any:
    from antpath.geometry.collision import World
    from antpath.service.storage.scenefile import load_scene_file

    scene = load_scene_file(Path(__file__).resolve().parents[2] / "service" / "examples"
                            / "rs010n.json")
    assert scene.content_hash == PLAN["scene_hash"]
    return World(scene)


def test_rounded_corners_are_collision_free_against_the_shapes() -> None:
    """Certify the blended corners themselves, independently of the clearance argument."""
    world = _scene_world()
    motion = prepare(PLAN, ProgramOptions(blend=500.0))
    wp = np.asarray(PLAN["waypoints"])
    rounded = 0
    for i in range(1, len(wp) - 1):
        r = motion.moves[i].blend / 1000.0
        if r <= 0:
            continue
        rounded += 1
        a = wp[i] + (wp[i - 1] - wp[i]) / np.linalg.norm(wp[i - 1] - wp[i]) * r
        b = wp[i] + (wp[i + 1] - wp[i]) / np.linalg.norm(wp[i + 1] - wp[i]) * r
        # every point of the corner triangle (where any blend between the legs runs) ...
        u, v = np.meshgrid(np.linspace(0, 1, 25), np.linspace(0, 1, 25))
        keep = (u + v) <= 1
        tri = wp[i] + u[keep, None] * (a - wp[i]) + v[keep, None] * (b - wp[i])
        assert not world.points_blocked(tri).any()
        # ... and a parabolic blend through it, certified as a path by python-fcl
        t = np.linspace(0, 1, 40)[:, None]
        curve = (1 - t) ** 2 * a + 2 * t * (1 - t) * wp[i] + t ** 2 * b
        cert = world.certify(np.vstack([wp[i - 1], curve, wp[i + 1]]))
        assert cert.safe
    assert rounded >= 3


@settings(max_examples=200, deadline=None)
@given(st.integers(2, 12).flatmap(lambda n: st.tuples(
    st.lists(st.tuples(*[st.floats(-1e3, 1e3, allow_nan=False)] * 3), min_size=n, max_size=n),
    st.lists(st.one_of(st.none(), st.floats(0.0, 50.0)), min_size=n, max_size=n),
    st.lists(st.booleans(), min_size=n, max_size=n),
    st.floats(0.0, 100.0))))
def test_safe_blends_property(case: tuple[Any, ...]) -> None:
    pts, clear, targets, requested = case
    p = np.asarray(pts, float)
    c = np.array([np.nan if x is None else x for x in clear])
    t = np.asarray(targets, bool)
    r = safe_blends(p, c, t, requested)
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    assert r.shape == (len(p),) and np.all(r >= 0) and r[0] == 0 and r[-1] == 0
    for i in range(1, len(p) - 1):
        if t[i] or not np.isfinite(c[i]):
            assert r[i] == 0
        else:
            bound = min(requested, c[i] - CLEARANCE_MARGIN_MM, seg[i - 1] / 2, seg[i] / 2)
            assert r[i] == pytest.approx(max(bound, 0.0))


def test_targets_are_the_leg_ends_in_visiting_order() -> None:
    doc = {"points": [4, 8, 9, 2, 8, 6, 4], "legs": [{"points": [4, 5, 8, 9, 2]},
                                                     {"points": [2, 8, 6]},
                                                     {"points": [6, 5, 4]}]}
    assert target_mask(doc, 7).tolist() == [True, False, False, True, False, True, True]
    assert target_mask({}, 3).tolist() == [True, False, True]


def test_unknown_clearance_means_no_blend() -> None:
    plan = {k: v for k, v in PLAN.items() if k != "waypoint_clearance"}
    motion = prepare(plan, ProgramOptions(blend=50.0))
    assert all(m.blend == 0.0 and m.clearance is None for m in motion.moves)


# ----------------------------------------------------------------------------- goldens


@pytest.mark.parametrize("fmt", FORMATS)
def test_golden_programs(fmt: str) -> None:
    files = render(PLAN, fmt, ProgramOptions(name="rs010n-manual"),
                   source="rs010n-manual.json")
    assert len(files) == 1
    path = GOLDEN / f"rs010n-manual.{EXT[fmt]}"
    assert files[0].text == path.read_text(encoding="ascii"), (
        f"{path.name} differs; if the change is deliberate run `make docs` and read the diff")
    assert files[0].filename.endswith("." + EXT[fmt])


# ----------------------------------------------------------------------------- limits


def _long_plan(n: int) -> dict[str, Any]:
    rng = np.random.default_rng(5)
    wp = rng.uniform([0.3, -0.7, 0.0], [1.3, 0.7, 1.0], size=(n, 3))
    return {"waypoints": wp.tolist(), "waypoint_clearance": [0.02] * n}


@pytest.mark.parametrize("fmt", FORMATS)
def test_long_tours_are_paged_and_read_back(fmt: str) -> None:
    plan = _long_plan(12_000)
    files = render(plan, fmt, ProgramOptions(name="tour"))
    got = read(fmt, [f.text for f in files])
    pos, _ = expected(plan, ProgramOptions())
    assert len(got) == len(pos)
    assert np.max(np.linalg.norm(np.array([g.position for g in got]) - pos, axis=1)) < 1e-3
    text = files[0].text
    if fmt == "fanuc-tp":
        assert len(files) == 2 and "CALL TOUR_2 ;" in text
        assert all(len(f.text.split("/MN\n")[1].split("/POS")[0].splitlines()) <= 9999
                   for f in files)
    elif fmt == "kawasaki-as":
        assert len(re.findall(r"^\.PROGRAM ", text, re.M)) == 13
        assert "  CALL tour_12" in text
    elif fmt == "kuka-krl":
        assert len(re.findall(r"^DEF ", text, re.M)) == 13 and "  tour_12( )" in text
    elif fmt == "abb-rapid":
        assert len(re.findall(r"^  PROC ", text, re.M)) == 13 and "    tour_12;" in text
    else:
        assert len(files) == 1 and text.count("movel(") == 12_000


NAME_RULES = {  # the controllers' rules (see docs/programs.md)
    "kawasaki-as": r"[a-z][a-z0-9._]{0,14}",
    "kuka-krl": r"[A-Za-z_][A-Za-z0-9_]{0,23}",
    "abb-rapid": r"[A-Za-z][A-Za-z0-9_]{0,27}",
    "fanuc-tp": r"[A-Z][A-Z0-9_]{0,7}",
    "urscript": r"[a-z][a-z0-9_]{0,31}",
}
FIRST_NAME = {"kawasaki-as": r"^\.PROGRAM (\S+)\(\)", "kuka-krl": r"^DEF (\S+)\( \)",
              "abb-rapid": r"^  PROC (\S+)\(\)", "fanuc-tp": r"^/PROG  (\S+)",
              "urscript": r"^def (\S+)\(\):"}


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("name", ["rs010n manual", "9 lives/ü-ä", "", "---", "end", "MoveL",
                                  "call", "def",
                                  "a_very_long_program_name_for_a_small_controller_screen"])
def test_names_are_sanitised(fmt: str, name: str) -> None:
    files = render(PLAN, fmt, ProgramOptions(name=name))
    m = re.search(FIRST_NAME[fmt], files[0].text, re.M)
    assert m and re.fullmatch(NAME_RULES[fmt], m.group(1)), m
    assert files[0].filename == f"{m.group(1)}.{EXT[fmt]}"
    assert m.group(1).upper() not in dialect(fmt).RESERVED
    files[0].text.encode("ascii")


# ----------------------------------------------------------------------------- options


@pytest.mark.parametrize("fmt", FORMATS)
def test_home_and_joint_approach_are_options(fmt: str) -> None:
    plain = render(PLAN, fmt, ProgramOptions())[0].text
    home = (0.0, -90.0, 90.0, 0.0, 45.0, 0.0)
    text = render(PLAN, fmt, ProgramOptions(home=home, approach="joint"))[0].text
    assert "home" not in plain.lower().replace("#", "") or fmt == "urscript"
    got = read(fmt, [text])
    assert got[0].verb in ("JMOVE", "PTP", "MoveJ", "J", "movej")
    assert all(g.verb in ("LMOVE", "LIN", "MoveL", "L", "movel") for g in got[1:])
    token = {"kawasaki-as": "JMOVE #[", "kuka-krl": "PTP {A1 ", "abb-rapid": "MoveAbsJ [[",
             "fanuc-tp": "J1 = ", "urscript": "movej(["}[fmt]
    assert text.count(token) == 2 and token not in plain


@pytest.mark.parametrize(("options", "field"), [
    (ProgramOptions(speed=0.0), "speed"), (ProgramOptions(speed=1e6), "speed"),
    (ProgramOptions(speed=float("nan")), "speed"), (ProgramOptions(blend=-1.0), "blend"),
    (ProgramOptions(blend=1e4), "blend"), (ProgramOptions(orientation=(1.0, 2.0)), "orientation"),  # type: ignore[arg-type]
    (ProgramOptions(base=(0.0,) * 5), "base"), (ProgramOptions(approach="circle"), "approach"),
    (ProgramOptions(home=(0.0, float("inf"), 0, 0, 0, 0)), "home")])
def test_bad_options_name_their_field(options: ProgramOptions, field: str) -> None:
    with pytest.raises(UserError) as exc:
        render(PLAN, "kawasaki-as", options)
    assert exc.value.field == field


@pytest.mark.parametrize("doc", [{"status": "running", "result": None}, {}, [],
                                 {"waypoints": [[0, 0]]}, {"waypoints": "x"}])
def test_not_a_finished_plan(doc: Any) -> None:
    with pytest.raises(UserError) as exc:
        render(doc, "urscript")
    assert exc.value.field is not None and exc.value.field.startswith("plan")


def test_unknown_format() -> None:
    with pytest.raises(UserError) as exc:
        render(PLAN, "gcode")
    assert exc.value.field == "format"


def test_api_plan_object_and_reports_are_accepted() -> None:
    a = render({"status": "done", "result": PLAN}, "kuka-krl")[0].text
    assert a == render(PLAN, "kuka-krl")[0].text

    class Report:  # what antpath.plan returns, as far as render cares
        def to_doc(self) -> dict[str, Any]:
            return PLAN

    assert render(Report(), "kuka-krl")[0].text == a
