"""Plans for the arm (issue 24), checked by a second kinematics and collision checker.

pybullet (not the planner's code) reads the same URDF and the same meshes: its forward
kinematics puts the TCP on every vertex and the tool axis where asked; its closest points
between the arm (its links' convex hulls, which hold the links) plus the tool's shaft and
the obstacles find no contact along a dense replay of every motion.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from importlib import resources
from pathlib import Path

import numpy as np
import pybullet
import pytest

import antpath
from antpath.geometry.errors import AntpathError
from antpath.geometry.robot.motion import interpolate_poses
from antpath.service.cli.commands.demo import RS013N_TARGETS

EXAMPLE = antpath.example("rs013n")
URDF = resources.files("antpath.service.robots").joinpath("khi-rs013n").joinpath("rs013n.urdf")


@pytest.fixture(scope="module")
def planned():
    planner = antpath.Planner(EXAMPLE)
    report = planner.plan(list(RS013N_TARGETS), mode="manual", seed=5)
    return planner, report


class Bullet:
    """The example's obstacles, the arm and its tool shaft in a pybullet world."""

    def __init__(self, scene):
        self.cid = pybullet.connect(pybullet.DIRECT)
        spec = scene.robot
        base = spec.base
        quat = _quat(base[:3, :3])
        self.arm = pybullet.loadURDF(str(URDF), basePosition=base[:3, 3].tolist(),
                                     baseOrientation=quat, useFixedBase=True,
                                     physicsClientId=self.cid)
        self.obstacles = []
        doc = json.loads(EXAMPLE.read_text())
        for ob in doc["obstacles"]:
            if "mesh" in ob:
                shape = pybullet.createCollisionShape(
                    pybullet.GEOM_MESH, fileName=str(EXAMPLE.parent / ob["mesh"]),
                    flags=pybullet.GEOM_FORCE_CONCAVE_TRIMESH, physicsClientId=self.cid)
                rx, ry, rz = np.radians(ob.get("rotation_deg", [0, 0, 0]))
                orn = pybullet.getQuaternionFromEuler([rx, ry, rz])
                pos = ob.get("position", [0, 0, 0])
            else:
                lo, hi = np.array(ob["box"]["min"]), np.array(ob["box"]["max"])
                shape = pybullet.createCollisionShape(pybullet.GEOM_BOX,
                                                      halfExtents=((hi - lo) / 2).tolist(),
                                                      physicsClientId=self.cid)
                orn, pos = [0, 0, 0, 1], ((lo + hi) / 2).tolist()
            self.obstacles.append(pybullet.createMultiBody(0, shape, basePosition=pos,
                                                           baseOrientation=orn,
                                                           physicsClientId=self.cid))
        shaft = pybullet.createCollisionShape(pybullet.GEOM_CYLINDER, radius=0.015,
                                              height=0.12, physicsClientId=self.cid)
        self.shaft = pybullet.createMultiBody(0, shaft, physicsClientId=self.cid)
        self.tcp = spec.tcp

    def set(self, q):
        for j in range(6):
            pybullet.resetJointState(self.arm, j + 1, float(q[j]), physicsClientId=self.cid)
        st = pybullet.getLinkState(self.arm, 6, computeForwardKinematics=True,
                                   physicsClientId=self.cid)
        flange = np.eye(4)
        flange[:3, :3] = np.array(pybullet.getMatrixFromQuaternion(st[5])).reshape(3, 3)
        flange[:3, 3] = st[4]
        mid = flange @ np.array([0, 0, 0.06, 1.0])
        pybullet.resetBasePositionAndOrientation(self.shaft, mid[:3].tolist(),
                                                 st[5], physicsClientId=self.cid)
        return flange @ self.tcp

    def contacts(self):
        hits = []
        for ob in self.obstacles:
            for body in (self.arm, self.shaft):
                hits += pybullet.getClosestPoints(body, ob, 0.0, physicsClientId=self.cid)
        return hits

    def close(self):
        pybullet.disconnect(self.cid)


def _quat(r):
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(r).as_quat().tolist()


def test_plan_has_the_arm_block(planned):
    planner, report = planned
    doc = report.to_doc()
    keys = list(doc)
    arm = ["robot", "joints", "configuration", "motions", "spin_deg", "min_link_clearance",
           "robot_checks"]
    assert keys[-len(arm):] == arm
    p = len(doc["waypoints"])
    assert np.asarray(doc["joints"]).shape == (p, 6)
    assert len(doc["configuration"]) == p and len(doc["spin_deg"]) == p
    assert len(doc["motions"]) == p - 1 and set(doc["motions"]) <= {"linear", "joint"}
    assert doc["robot"]["model"] == "khi-rs013n" and len(doc["robot"]["joint_names"]) == 6
    assert doc["min_link_clearance"] > 0
    assert doc["robot_checks"]["segments"] == p - 1 and doc["robot_checks"]["samples"] > 0
    model = planner.scene.robot.robot_model
    q = np.asarray(doc["joints"])
    assert np.all(q >= model.lower) and np.all(q <= model.upper)
    # the flags are the joints' own
    from antpath.geometry.robot.kinematics import Kinematics

    flags = Kinematics(model).flags(q)
    got = np.array([[c["shoulder"], c["elbow"], c["wrist"]] for c in doc["configuration"]])
    np.testing.assert_array_equal(flags, got)


def test_pybullet_puts_the_tcp_on_every_vertex(planned):
    planner, report = planned
    world = Bullet(planner.scene)
    try:
        r0 = planner.scene.robot.tool_rotation
        for i, (q, p) in enumerate(zip(report.joints, report.waypoints, strict=True)):
            tcp = world.set(q)
            assert np.linalg.norm(tcp[:3, 3] - p) <= 1e-6, i
            axis = tcp[:3, 2]
            assert math.acos(min(1.0, float(axis @ r0[:, 2]))) <= 1e-6, i
            # the spin is the one reported
            a = math.radians(float(report.spin_deg[i]))
            want = r0 @ np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0],
                                  [0, 0, 1]])
            np.testing.assert_allclose(tcp[:3, :3], want, atol=1e-6)
    finally:
        world.close()


def test_dense_replay_finds_no_contact_and_no_joint_beyond_limits(planned):
    planner, report = planned
    spec = planner.scene.robot
    from antpath.geometry.robot.kinematics import Kinematics

    kin = Kinematics(spec.robot_model, tcp=spec.tcp)
    base_inv = np.linalg.inv(spec.base)
    lo, hi = spec.robot_model.lower, spec.robot_model.upper
    world = Bullet(planner.scene)
    try:
        # the checker sees contacts: the tool's shaft pushed into the cart's top
        inside = np.eye(4)
        inside[:3, :3], inside[:3, 3] = spec.tool_rotation, [0.0, 0.1, 0.2]
        deep = kin.inverse((base_inv @ inside)[None])
        assert deep.valid[0].any()
        world.set(deep.q[0][deep.valid[0]][0])
        assert world.contacts()
        q = report.joints
        for i, motion in enumerate(report.motions):
            s = np.linspace(0.0, 1.0, 12)
            if motion == "joint":
                qs = q[i] + s[:, None] * (q[i + 1] - q[i])
            else:  # the controller's linear move: IK along the line, on the branch
                t0, t1 = world.set(q[i]), world.set(q[i + 1])
                poses = interpolate_poses(base_inv @ t0, base_inv @ t1, s)
                sol = kin.inverse(poses, reference=q[i])
                qs, prev = [], q[i]
                for k in range(len(s)):
                    cand = sol.q[k][~np.isnan(sol.q[k, :, 0])]
                    cand = cand + 2 * np.pi * np.round((prev - cand) / (2 * np.pi))
                    prev = cand[np.argmin(np.abs(cand - prev).max(axis=1))]
                    qs.append(prev)
                qs = np.asarray(qs)
                assert np.abs(qs[-1] - q[i + 1]).max() < 1e-6, i  # no branch jump
            assert np.all(qs >= lo - 1e-9) and np.all(qs <= hi + 1e-9), i
            for k in range(len(qs)):
                world.set(qs[k])
                assert not world.contacts(), (i, k)
    finally:
        world.close()


def test_a_second_plan_reuses_the_arm(planned):
    planner, report = planned
    again = planner.plan(list(RS013N_TARGETS), mode="manual", seed=5)
    np.testing.assert_array_equal(again.joints, report.joints)
    np.testing.assert_array_equal(again.waypoints, report.waypoints)


def _bar_scene(tmp_path: Path, with_robot: bool = True) -> dict:
    doc = {"workspace": {"min": [-0.4, -0.2, 0.0], "max": [0.4, 0.4, 0.5]}, "pitch": 0.04,
           "tool": {"sphere": 0.02},
           "obstacles": [{"box": {"min": [-0.04, -0.2, 0.22], "max": [0.04, 0.4, 0.26]}}]}
    if with_robot:
        (tmp_path / "spindle.stl").write_bytes((EXAMPLE.parent / "meshes" / "spindle.stl")
                                               .read_bytes())
        doc["robot"] = {"model": "khi-rs013n",
                        "base": {"position": [0, -0.8, 0], "rotation_deg": [0, 0, 90]},
                        "tcp": {"position": [0, 0, 0.15]},
                        "orientation": {"rotation_deg": [180, 0, 0], "spin": "free"},
                        "tool_mesh": {"mesh": "spindle.stl"}}
    return doc


@pytest.mark.slow
def test_the_tool_passes_under_a_bar_the_arm_goes_over_it(tmp_path):
    # the tool alone flies straight under the bar; the arm's tool shaft and wrist would
    # sweep through it, so the leg is planned again on the robot's movement points
    targets = [(-0.3, 0.1, 0.06), (0.3, 0.1, 0.06)]
    alone = antpath.Planner(antpath.load_scene(_bar_scene(tmp_path, False))).plan(targets,
                                                                                 seed=1)
    assert len(alone.waypoints) == 2  # the straight segment is free for the tool
    scene = antpath.load_scene(_bar_scene(tmp_path), base_dir=tmp_path)
    report = antpath.Planner(scene).plan(targets, seed=1)
    assert report.robot_checks["replanned_legs"] == [0]
    mid = report.waypoints[np.abs(report.waypoints[:, 0]) < 0.05]
    assert len(mid) and np.all(mid[:, 2] > 0.26)  # over the bar
    assert report.min_link_clearance > 0


def test_unreachable_target_is_one_line_naming_the_waypoint():
    planner = antpath.Planner(_far_scene())
    with pytest.raises(AntpathError) as err:
        planner.plan([(0.0, 0.0, 0.3), (0.0, 1.5, 0.3)], seed=1)
    assert err.value.field == "waypoints[1]"
    msg = str(err.value)
    assert "\n" not in msg and "out of the RS013N's reach with the tool pointing down" in msg
    assert "reach 1.46 m" in msg


def _far_scene():
    return antpath.load_scene({
        "workspace": {"min": [-0.5, -0.5, 0.0], "max": [0.5, 1.9, 0.6]}, "pitch": 0.1,
        "tool": {"sphere": 0.02},
        "robot": {"model": "khi-rs013n", "base": {"position": [0, -0.9, 0],
                                                   "rotation_deg": [0, 0, 90]},
                  "tcp": {"position": [0, 0, 0.15]},
                  "orientation": {"rotation_deg": [180, 0, 0], "spin": "free"}}})


def test_base_inside_an_obstacle_is_refused():
    doc = {"workspace": {"min": [-0.5, -0.5, 0.0], "max": [0.5, 0.5, 0.6]}, "pitch": 0.1,
           "tool": {"sphere": 0.02},
           "obstacles": [{"box": {"min": [-0.3, -1.2, 0.0], "max": [0.3, -0.6, 0.3]}}],
           "robot": {"model": "khi-rs013n", "base": {"position": [0, -0.9, 0]},
                     "tcp": {"position": [0, 0, 0.15]}}}
    with pytest.raises(AntpathError) as err:
        antpath.Planner(antpath.load_scene(doc)).plan([(0.0, 0.0, 0.3), (0.2, 0.2, 0.3)],
                                                      seed=1)
    assert err.value.field == "robot.base" and "base link" in str(err.value)


def test_cli_refuses_with_one_line_and_exit_2(tmp_path):
    doc = json.loads(EXAMPLE.read_text())
    doc["robot"]["model"] = "khi-rs999"
    for ob in doc["obstacles"] + [doc["robot"]["tool_mesh"]]:
        if "mesh" in ob:
            ob["mesh"] = str(EXAMPLE.parent / ob["mesh"])
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(doc))
    out = subprocess.run([sys.executable, "-m", "antpath.service.cli.main", "plan", str(path),
                          "--waypoints", "0,0,0.3;0.1,0,0.3", "--quiet"],
                         capture_output=True, text=True, check=False)
    assert out.returncode == 2
    lines = [ln for ln in out.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "robot.model" in lines[0] and "khi-rs013n" in lines[0]


@pytest.mark.slow
def test_a_hole_only_the_tool_fits_through_fails_naming_the_leg(tmp_path):
    # a wall across the whole workspace with a hole the tool sphere passes but the tool's
    # shaft above it cannot: no plan for the arm, and the message names the leg
    wall = [{"box": {"min": [-0.02, -0.2, 0.14], "max": [0.02, 0.4, 0.5]}},
            {"box": {"min": [-0.02, -0.2, 0.0], "max": [0.02, 0.4, 0.06]}},
            {"box": {"min": [-0.02, -0.2, 0.06], "max": [0.02, 0.06, 0.14]}},
            {"box": {"min": [-0.02, 0.14, 0.06], "max": [0.02, 0.4, 0.14]}}]
    doc = _bar_scene(tmp_path)
    doc["obstacles"] = wall
    scene = antpath.load_scene(doc, base_dir=tmp_path)
    targets = [(-0.3, 0.1, 0.1), (0.3, 0.1, 0.1)]
    free = {k: v for k, v in doc.items() if k != "robot"}
    assert antpath.Planner(antpath.load_scene(free)).plan(targets, seed=1).length > 0
    with pytest.raises(AntpathError) as err:
        antpath.Planner(scene).plan(targets, seed=1)
    msg = str(err.value)
    assert err.value.field == "waypoints[0]" and "\n" not in msg
    assert "waypoints[0] -> waypoints[1]" in msg and "cannot follow this leg" in msg


def test_grid_json_counts_robot_movement_points(tmp_path, capsys):
    from antpath.service.cli.main import main

    doc = {"workspace": {"min": [-0.5, -0.5, 0.0], "max": [0.5, 1.9, 0.6]}, "pitch": 0.1,
           "tool": {"sphere": 0.02},
           "obstacles": [{"box": {"min": [-0.1, -0.1, 0.0], "max": [0.1, 0.1, 0.45]}}],
           "robot": {"model": "khi-rs013n", "base": {"position": [0, -0.9, 0],
                                                      "rotation_deg": [0, 0, 90]},
                     "tcp": {"position": [0, 0, 0.15]}}}
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(doc))
    assert main(["grid", str(path), "--json", "--quiet"]) == 0
    stats = json.loads(capsys.readouterr().out)
    counts = stats["robot_points"]["counts"]
    assert set(counts) == {"ok", "unreachable", "joint-limit", "singular", "arm-collision"}
    assert sum(counts.values()) == stats["free"]
    assert counts["ok"] > 0 and counts["unreachable"] > 0  # y up to 1.9 m: beyond the reach
    # without a robot the grid says nothing about one
    del doc["robot"]
    path.write_text(json.dumps(doc))
    assert main(["grid", str(path), "--json", "--quiet"]) == 0
    assert "robot_points" not in json.loads(capsys.readouterr().out)


def test_a_robot_plan_without_obstacles_is_valid_json():
    scene = antpath.load_scene({
        "workspace": {"min": [-0.5, -0.5, 0.0], "max": [0.5, 0.5, 0.6]}, "pitch": 0.1,
        "tool": {"sphere": 0.02},
        "robot": {"model": "khi-rs013n", "base": {"position": [0, -0.9, 0],
                                                   "rotation_deg": [0, 0, 90]},
                  "tcp": {"position": [0, 0, 0.15]}}})
    doc = antpath.Planner(scene).plan([(0.0, 0.0, 0.3), (0.2, 0.2, 0.3)], seed=1).to_doc()
    assert doc["min_link_clearance"] is None  # nothing to hit
    json.dumps(doc, allow_nan=False)


@pytest.mark.parametrize("connectivity", ["26", "paper"])
def test_masked_grid_removes_the_cells_and_their_moves(connectivity):
    from antpath.geometry.grid import build_grid
    from antpath.service.execution.arm import masked_grid

    scene = antpath.load_scene({"workspace": {"min": [0, 0, 0], "max": [1, 1, 1]},
                                "cells": [5, 5, 3], "connectivity": connectivity})
    grid = build_grid(scene)
    keep = np.ones(grid.n_points, bool)
    keep[[7, 30]] = False
    sub = masked_grid(grid, keep)
    assert np.array_equal(np.asarray(sub.obs) == 1, keep)
    mov, allowed = np.asarray(sub.mov), np.asarray(sub.allowed)
    assert not allowed[[7, 30]].any()
    assert not allowed[np.isin(mov, [8, 31])].any()  # 1-based numbers in mov
    # every other move is kept
    old = np.asarray(grid.allowed)
    other = ~np.isin(mov, [8, 31]) & ~np.isin(np.arange(grid.n_points), [7, 30])[:, None]
    assert np.array_equal(allowed[other], old[other])


@pytest.mark.slow
def test_auto_mode_orders_on_the_arms_leg_lengths(tmp_path):
    # the tool alone would go A -> B under the bar, then up to C above B; the arm must go
    # over the bar, which makes A -> B long: the order is solved again with the arm's
    # lengths of the legs it had to plan again, and A -> C -> B wins
    a, b, c = (-0.3, 0.1, 0.06), (0.3, 0.1, 0.06), (0.3, 0.1, 0.35)
    planner = antpath.Planner(antpath.load_scene(_bar_scene(tmp_path), base_dir=tmp_path))
    report = planner.plan([a, b, c], mode="auto", seed=1)
    assert report.order == (0, 2, 1)
    assert any("solved again with the arm's lengths" in n and "(0, 1)" in n
               for n in report.result.notes), report.result.notes
    as_the_tool_would = planner.plan([a, b, c], mode="manual", seed=1)
    assert as_the_tool_would.length > report.length
