"""geometry.robot.arm: robot movement points and the ladder, on random cells and obstacles."""

from __future__ import annotations

import numpy as np
import pytest

import antpath
from antpath.geometry.collision import World
from antpath.geometry.robot.arm import ARM_COLLISION, POINT_REASONS, Arm, ArmPath
from antpath.geometry.robot.kinematics import OK, UNREACHABLE


def _scene(rng: np.random.Generator, spin: str = "free"):
    obstacles = []
    for _ in range(4):
        c = rng.uniform([-0.5, -0.2, 0.0], [0.5, 0.6, 0.6])
        if rng.random() < 0.5:
            h = rng.uniform(0.03, 0.12, 3)
            obstacles.append({"box": {"min": (c - h).tolist(), "max": (c + h).tolist()}})
        else:
            obstacles.append({"sphere": {"center": c.tolist(),
                                         "radius": float(rng.uniform(0.03, 0.1))}})
    return antpath.load_scene({
        "workspace": {"min": [-0.6, -0.3, 0.0], "max": [0.6, 0.7, 0.7]}, "pitch": 0.1,
        "tool": {"sphere": 0.02}, "obstacles": obstacles,
        "robot": {"model": "khi-rs007n", "base": {"position": [0, -0.45, 0],
                                                   "rotation_deg": [0, 0, 90]},
                  "tcp": {"position": [0, 0, 0.1]},
                  "orientation": {"rotation_deg": [180, 0, 0], "spin": spin}}})


@pytest.mark.parametrize("seed", [1, 2])
def test_movement_points_are_conservative_and_their_reasons_hold(seed):
    rng = np.random.default_rng(seed)
    scene = _scene(rng)
    world = World(scene)
    arm = Arm(scene.robot, world)
    pts = rng.uniform(scene.workspace_min, scene.workspace_max, (150, 3))
    pts = pts[~world.points_blocked(pts)]
    fast = arm.point_status(pts)
    exact = arm.point_status(pts, exact=True)
    assert set(np.unique(fast)) <= set(range(len(POINT_REASONS)))
    # screening is conservative: what it admits the exact check admits; the exact check
    # decides only the arm-collision cells differently
    assert np.all(exact[fast == OK] == OK)
    assert np.all((fast == exact) | (fast == ARM_COLLISION))
    q, status = arm._solve(pts)  # noqa: SLF001 (the test's own view of the IK)
    for i in np.flatnonzero(fast == UNREACHABLE):
        assert np.all(status[i] == UNREACHABLE)
    # an ok point has a branch python-fcl finds clear
    for i in np.flatnonzero(fast == OK)[:10]:
        cand = q[i][status[i] == OK]
        clear, _ = arm.collider.check(cand)
        assert clear.any()
    # a point refused for collision: every valid branch touches by python-fcl's distances
    for i in np.flatnonzero(exact == ARM_COLLISION)[:5]:
        cand = q[i][status[i] == OK]
        assert np.all(arm.collider.clearances(cand).min(axis=1) <= 0.0)


def test_ladder_follows_a_line_and_fk_gives_the_vertices_back():
    rng = np.random.default_rng(3)
    scene = antpath.load_scene({
        "workspace": {"min": [-0.6, -0.3, 0.0], "max": [0.6, 0.7, 0.7]}, "pitch": 0.1,
        "tool": {"sphere": 0.02},
        "robot": {"model": "khi-rs007n", "base": {"position": [0, -0.45, 0],
                                                   "rotation_deg": [0, 0, 90]},
                  "tcp": {"position": [0, 0, 0.1]},
                  "orientation": {"rotation_deg": [180, 0, 0], "spin": "fixed"}}})
    arm = Arm(scene.robot, World(scene))
    for _ in range(3):
        a, b = rng.uniform([-0.3, 0.0, 0.1], [0.3, 0.3, 0.4], (2, 3))
        path = a + np.linspace(0, 1, 5)[:, None] * (b - a)
        out = arm.follow(path)
        assert isinstance(out, ArmPath), out
        tcp = scene.robot.base @ arm.kin.tcp_pose(out.joints)
        np.testing.assert_allclose(tcp[:, :3, 3], path, atol=1e-9)
        np.testing.assert_allclose(tcp[:, :3, 2], np.tile([0, 0, -1.0], (5, 1)), atol=1e-9)
        assert out.motions == ("linear",) * 4
        # one branch along the whole line
        assert np.all(out.flags == out.flags[0])
        assert np.all(out.spin_deg == 0.0)


def test_follow_names_the_vertex_out_of_reach():
    scene = antpath.load_scene({
        "workspace": {"min": [-0.6, -0.3, 0.0], "max": [0.6, 1.7, 0.7]}, "pitch": 0.1,
        "tool": {"sphere": 0.02},
        "robot": {"model": "khi-rs007n", "base": {"position": [0, -0.45, 0]},
                  "tcp": {"position": [0, 0, 0.1]}}})
    arm = Arm(scene.robot, World(scene))
    out = arm.follow(np.array([[0.0, -0.1, 0.3], [0.0, 0.1, 0.3], [0.0, 1.6, 0.3]]))
    assert not isinstance(out, ArmPath)
    assert out.kind == "vertex" and out.segment == 2 and out.reason == "unreachable"
    assert "reach" in arm.target_problem(np.array([0.0, 1.6, 0.3]))
