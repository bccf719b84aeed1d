"""Programs of a robot plan (issue 25): the planned branch in each dialect's words, joint
moves to the planned joints, the tool's orientation with the arm's spin."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import antpath
from antpath.geometry.robot.kinematics import Kinematics
from antpath.service.artifacts.programs import FORMATS, ProgramOptions, render
from antpath.service.artifacts.programs.common import (
    fanuc_config,
    kuka_status,
    kuka_turn,
    prepare,
    quadrant,
    rapid_confdata,
    turn,
)
from antpath.service.cli.commands.demo import RS013N_TARGETS
from tests.service.program_readers import read, read_branches


@pytest.fixture(scope="module")
def planned() -> tuple[dict, Kinematics]:
    planner = antpath.Planner(antpath.example("rs013n"))
    report = planner.plan(list(RS013N_TARGETS), mode="manual", seed=5)
    spec = planner.scene.robot
    return dict(report.to_doc()), Kinematics(spec.robot_model, tcp=spec.tcp)


def flags_of(doc: dict) -> list[tuple[bool, bool, bool]]:
    return [(c["shoulder"], c["elbow"], c["wrist"]) for c in doc["configuration"]]


@pytest.mark.parametrize("fmt", FORMATS)
def test_each_program_states_the_planned_branch(planned: tuple[dict, Kinematics],
                                                fmt: str) -> None:
    doc, kin = planned
    files = render(doc, fmt, ProgramOptions())
    branches = read_branches(fmt, [f.text for f in files])
    n = len(doc["waypoints"])
    assert len(branches) == n
    q = np.degrees(np.asarray(doc["joints"]))
    want = flags_of(doc)
    # the first move puts the arm on the planned branch: its joints or its configuration
    first = branches[0]
    if first.joints is not None:
        np.testing.assert_allclose(first.joints, q[0], atol=1e-3)
        got = tuple(bool(b) for b in kin.flags(np.radians(first.joints[None]))[0])
        assert got == want[0]
    else:
        assert first.flags == want[0]
    for i, b in enumerate(branches):
        if b.flags is not None:
            assert b.flags == want[i], (fmt, i)
        if fmt == "kuka-krl" and b.turns:
            assert all((b.turns[k] < 0) == (q[i, k] < 0) for k in range(6))
        if fmt == "abb-rapid" and b.turns:
            assert b.turns == {k: math.floor(q[i, k] / 90) for k in (0, 3, 5)}
        if fmt == "fanuc-tp" and b.turns:
            assert b.turns == {k: math.floor((q[i, k] + 180) / 360) for k in (0, 3, 5)}


def test_poses_are_the_arms_tcp_with_its_spin(planned: tuple[dict, Kinematics]) -> None:
    doc, kin = planned
    motion = prepare(doc, ProgramOptions())
    tcp = kin.tcp_pose(np.asarray(doc["joints"]))   # in the robot's base frame, metres
    for i, move in enumerate(motion.moves):
        np.testing.assert_allclose(np.asarray(move.position) / 1000.0, tcp[i, :3, 3],
                                   atol=1e-6)
        err = (Rotation.from_matrix(tcp[i, :3, :3]).inv() * motion.rotation_at(move))
        assert np.degrees(err.magnitude()) < 1e-3, i
    # and the dialects' linear moves read back to those poses
    for fmt in ("kawasaki-as", "kuka-krl", "abb-rapid", "urscript"):
        got = read(fmt, [f.text for f in render(doc, fmt, ProgramOptions())])
        linear = [r for r in got if r.verb in ("LMOVE", "LIN", "MoveL", "movel")]
        assert len(linear) >= len(motion.moves) - 1 - doc["motions"].count("joint")
        for r in linear:
            k = int(np.argmin(np.linalg.norm(tcp[:, :3, 3] * 1000.0 - r.position, axis=1)))
            assert np.linalg.norm(tcp[k, :3, 3] * 1000.0 - r.position) < 1e-3
            err = Rotation.from_matrix(tcp[k, :3, :3]).inv() * r.rotation
            assert np.degrees(err.magnitude()) < 1e-3


def test_the_configuration_words() -> None:
    assert kuka_status((True, True, False)) == 0 and kuka_status((False, False, True)) == 7
    assert kuka_turn([-1, 2, -3, 4, 5, -6]) == 0b100101
    assert quadrant(-0.1) == -1 and quadrant(90.0) == 1 and quadrant(359.0) == 3
    assert rapid_confdata([100, 0, 0, -10, 0, 190], (False, True, True)) == (1, -1, 2, 5)
    assert turn(179.9) == 0 and turn(180.0) == 1 and turn(-180.0) == 0 and turn(-181) == -1
    assert fanuc_config([0, 0, 0, 200, 0, -200], (True, False, True)) == "F D T, 0, 1, -1"
    assert fanuc_config(None, None) == "N U T, 0, 0, 0"
