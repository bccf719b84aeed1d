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
    pts = rng.uniform(scene.workspace_min, scene.workspace_max, (80, 3))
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


def test_target_problems_say_why_in_one_line():
    def arm_for(rotation):
        scene = antpath.load_scene({
            "workspace": {"min": [-0.5, -1.5, 0.0], "max": [0.5, 0.5, 1.2]}, "pitch": 0.1,
            "tool": {"sphere": 0.02},
            "robot": {"model": "khi-rs013n", "base": {"position": [0, -0.9, 0]},
                      "tcp": {"position": [0, 0, 0.15]},
                      "orientation": {"rotation_deg": rotation, "spin": "fixed"}}})
        return Arm(scene.robot, World(scene))

    down = arm_for([180, 0, 0])
    cases = {(0.0, -0.9, 0.8): "near a singularity", (0.0, -0.9, 0.3): "too close",
             (0.0, -0.88, 1.1): "beyond its joint limits", (0.0, 0.3, 0.2): ""}
    for p, words in cases.items():
        msg = down.target_problem(np.array(p))
        assert (words in msg) if words else msg == "", (p, msg)
        assert "\n" not in msg and ("pointing down" in msg or not msg)
    up = arm_for([0, 0, 0])
    msg = up.target_problem(np.array([0.0, 0.3, 0.1]))
    assert "rotation_deg [0, 0, 0]" in msg


def test_tilt_allows_the_tool_axis_within_the_stated_angle():
    scene = antpath.load_scene({
        "workspace": {"min": [-0.6, -0.3, 0.0], "max": [0.6, 0.7, 0.7]}, "pitch": 0.1,
        "tool": {"sphere": 0.02},
        "robot": {"model": "khi-rs007n", "base": {"position": [0, -0.45, 0],
                                                   "rotation_deg": [0, 0, 90]},
                  "tcp": {"position": [0, 0, 0.1]},
                  "orientation": {"rotation_deg": [180, 0, 0], "spin": "free",
                                  "tilt_deg": 15}}})
    arm = Arm(scene.robot, World(scene))
    assert arm.n_orientations == 12 * 5
    axes = arm.rotations[:, :, 2]
    angle = np.degrees(np.arccos(np.clip(axes @ np.array([0, 0, -1.0]), -1, 1)))
    np.testing.assert_allclose(np.sort(np.unique(np.round(angle, 9))), [0.0, 15.0])
    path = np.array([[-0.2, 0.0, 0.2], [0.0, 0.1, 0.25], [0.2, 0.2, 0.2]])
    out = arm.follow(path)
    assert isinstance(out, ArmPath)
    tcp = scene.robot.base @ arm.kin.tcp_pose(out.joints)
    got = np.degrees(np.arccos(np.clip(tcp[:, :3, 2] @ np.array([0, 0, -1.0]), -1, 1)))
    np.testing.assert_allclose(got, out.tilt_deg, atol=1e-6)
    assert np.all(got <= 15.0 + 1e-6)
    np.testing.assert_allclose(tcp[:, :3, 3], path, atol=1e-9)


def test_a_joint_move_is_certified_and_refused_through_an_obstacle():
    from antpath.geometry.robot.kinematics import Kinematics, pose_matrix
    from antpath.service.storage.robots import builtin_model

    base = pose_matrix(np.array([0.0, -0.45, 0.0]), np.array([0.0, 0.0, 90.0]))
    kin = Kinematics(builtin_model("khi-rs007n"))
    q0 = np.array([0.3, 0.4, -1.2, 0.0, -0.8, 0.0])
    q1 = np.array([-0.3, 0.2, -1.5, 0.0, -0.6, 0.5])
    elbow = (base @ kin.forward(((q0 + q1) / 2)[None])[0, 3])[:3, 3]

    def arm(obstacles):
        scene = antpath.load_scene({
            "workspace": {"min": [-0.6, -0.3, 0.0], "max": [0.6, 0.7, 0.7]}, "pitch": 0.1,
            "tool": {"sphere": 0.02}, "obstacles": obstacles,
            "robot": {"model": "khi-rs007n", "base": {"position": [0, -0.45, 0],
                                                       "rotation_deg": [0, 0, 90]}}})
        return Arm(scene.robot, World(scene))

    p0 = (base @ kin.tcp_pose(q0[None])[0])[:3, 3]
    p1 = (base @ kin.tcp_pose(q1[None])[0])[:3, 3]
    eye = np.eye(3)
    free = arm([])
    cert, why = free.certify_segment(q0, q1, p0, p1, eye, eye, 0, "joint")
    assert cert.certified and why == ""
    blocked = arm([{"sphere": {"center": elbow.tolist(), "radius": 0.02}}])
    cert, why = blocked.certify_segment(q0, q1, p0, p1, eye, eye, 0, "joint")
    assert not cert.certified and why.startswith("arm-collision")
