"""Link collision screening, exact clearances, the motion bound and the motion certificate."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from antpath.geometry.collision import World
from antpath.geometry.robot.collision import ArmCollider, cover_spheres
from antpath.geometry.robot.kinematics import Kinematics, pose_matrix
from antpath.geometry.robot.motion import (
    MotionBound,
    certify_joint_motion,
    certify_linear_motion,
    certify_path,
)
from antpath.geometry.scene import MeshSource, parse_scene
from antpath.service.storage.robots import builtin_model

# With all joints at 0 the RS007N stands upright; joint 2 leans it towards +y (the URDF's
# axis 2 is -x). A box at y 0.45..0.75, up to 0.75 m: the leaning arm meets it.
BOX = {"box": {"min": [-0.15, 0.45, 0.0], "max": [0.15, 0.75, 0.75]}}
UPRIGHT = np.zeros(6)
LEANING = np.array([0.0, 1.2, 0.4, 0.0, 0.0, 0.0])


def _world(obstacles, *, load_mesh=None):
    doc = {"workspace": {"min": [-1, -1, -0.2], "max": [1, 1, 1.3]}, "pitch": 0.1,
           "tool": {"sphere": 0.01}, "obstacles": obstacles}
    return World(parse_scene(doc, load_mesh=load_mesh))


@pytest.fixture(scope="module")
def kin():
    return Kinematics(builtin_model("khi-rs007n"))


@pytest.fixture(scope="module")
def boxed(kin):
    return ArmCollider(kin, _world([BOX]), check_base=False)


def test_overlap_is_refused_and_far_is_clear(kin, boxed):
    q = np.stack([UPRIGHT, LEANING])
    screen = boxed.screen(q)
    exact = boxed.clearances(q)
    assert screen.clear.tolist() == [True, False]
    assert exact[0, 1:].min() > 0.3 and exact[1].min() == 0.0
    clear, low = boxed.check(q)
    assert clear.tolist() == [True, False] and low[1] == 0.0
    # turned away by joint 1 the same posture is clear
    away = LEANING.copy()
    away[0] = np.pi
    assert boxed.check(away[None])[0].tolist() == [True]


def test_screening_never_admits_what_the_exact_check_refuses(kin, boxed):
    rng = np.random.default_rng(5)
    # postures around the box: joint 1 towards it, joints 2 and 3 leaning
    q = np.zeros((40, 6))
    q[:, 0] = rng.uniform(-0.6, 0.6, 40)
    q[:, 1] = rng.uniform(0.3, 1.6, 40)
    q[:, 2] = rng.uniform(-0.8, 0.8, 40)
    q[:, 3:] = rng.uniform(-1.5, 1.5, (40, 3))
    screen = boxed.screen(q)
    exact = boxed.clearances(q)[:, 1:].min(axis=1)
    assert (~screen.clear).any() and screen.clear.any()
    assert np.all(exact[screen.clear] > 0.0)
    # the screening's clearance is a lower bound of the exact one
    assert np.all(screen.clearance <= exact + 2e-6)
    # grids only near meshes: no more admitted than with the exact stage
    mesh = trimesh.creation.box(extents=[0.3, 0.3, 0.75])
    mesh.apply_translation([0.0, 0.6, 0.375])
    data = mesh.export(file_type="stl")
    world = _world([{"mesh": "box.stl"}],
                   load_mesh=lambda ob, field: MeshSource("box.stl", data, "stl"))
    exact_near = ArmCollider(kin, world, check_base=False)
    grid_only = ArmCollider(kin, world, check_base=False, exact_near=False)
    a, b = exact_near.screen(q).clear, grid_only.screen(q).clear
    assert not np.any(b & ~a) and a.any()
    fcl_clear = exact_near.clearances(q[a])[:, 1:].min(axis=1)
    assert (fcl_clear > 0).all()


def test_sphere_cover_contains_the_surface():
    mesh = trimesh.creation.annulus(r_min=0.05, r_max=0.12, height=0.3)
    s = cover_spheres(mesh.vertices, mesh.faces, coarse=0.1, fine=0.03)
    pts = mesh.sample(4000, seed=np.random.default_rng(2).integers(1 << 30))
    for cen, rad in ((s.centres, s.radii), (s.fine_centres, s.fine_radii)):
        d = np.linalg.norm(pts[:, None] - cen[None], axis=2) - rad
        assert d.min(axis=1).max() <= 0.0
    assert s.ptr[-1] == len(s.fine_radii)


def test_a_link_inside_a_closed_mesh_obstacle_is_refused(kin):
    # a mesh box around the whole upright arm: no surface near the links, but they are inside
    box = trimesh.creation.box(extents=[1.6, 1.6, 1.8])
    box.apply_translation([0.0, 0.0, 0.9])
    data = box.export(file_type="stl")

    def load(ob, field):
        return MeshSource("shell.stl", data, "stl")

    col = ArmCollider(kin, _world([{"mesh": "shell.stl"}], load_mesh=load), check_base=False)
    assert not col.screen(UPRIGHT[None]).clear[0]
    assert col.clearances(UPRIGHT[None])[0, 1:].min() == 0.0


def test_tool_mesh_rides_on_the_flange(kin):
    # a 0.5 m rod along the flange's z: upright it reaches 1.168 + 0.5 m, above a plate at
    # 1.5 m only with the tool
    rod = trimesh.creation.cylinder(radius=0.02, height=0.5)
    rod.apply_translation([0, 0, 0.25])
    plate = {"box": {"min": [-0.3, -0.3, 1.5], "max": [0.3, 0.3, 1.55]}}
    world = _world([plate])
    bare = ArmCollider(kin, world, check_base=False)
    tooled = ArmCollider(kin, world, check_base=False,
                         tool_mesh=(rod.vertices, rod.faces))
    assert bare.check(UPRIGHT[None])[0].tolist() == [True]
    assert tooled.check(UPRIGHT[None])[0].tolist() == [False]
    assert tooled.clearances(UPRIGHT[None])[0, 7] == 0.0


@pytest.mark.parametrize("tool", [False, True])
def test_motion_bound_bounds_every_vertex_displacement(kin, tool):
    model = kin.model
    rod = trimesh.creation.box(extents=[0.1, 0.05, 0.3])
    rod.apply_translation([0.05, 0.0, 0.2])
    bound = MotionBound.from_model(model, tool_vertices=rod.vertices if tool else None)
    verts = [b.vertices for b in model.bodies] + ([rod.vertices] if tool else [])
    frames = list(range(7)) + ([6] if tool else [])
    rng = np.random.default_rng(17)
    t = np.linspace(0.0, 1.0, 33)
    for _ in range(60):
        q0 = rng.uniform(model.lower, model.upper)
        q1 = q0 + rng.normal(0.0, 0.5, 6) * (rng.random(6) < 0.7)
        f = kin.forward(q0 + t[:, None] * (q1 - q0))
        d = bound.displacement((q1 - q0)[None])[0]
        for b, (v, k) in enumerate(zip(verts, frames, strict=True)):
            sub = v[rng.choice(len(v), size=min(len(v), 300), replace=False)]
            p = np.einsum("tij,vj->tvi", f[:, k, :3, :3], sub) + f[:, k, None, :3, 3]
            # every sampled instant against every other: the bound covers any sub-motion
            moved = np.linalg.norm(p - p[0], axis=2).max()
            assert moved <= d[b] + 1e-12
    assert bound.weights[0].max() == 0.0          # the base does not move
    assert bound.weights[1, 1:].max() == 0.0      # link 1 moves with joint 1 only


def test_joint_motion_through_the_box_is_not_certified(kin, boxed):
    bound = MotionBound.from_model(kin.model)
    # both ends clear (joint 1 turns the leaning arm through the box)
    q0 = LEANING.copy()
    q0[0] = -1.5
    q1 = LEANING.copy()
    q1[0] = 1.5
    ends = boxed.clearances(np.stack([q0, q1]))[:, 1:].min(axis=1)
    assert ends.min() > 0.0
    cert = certify_joint_motion(q0, q1, boxed.clearances, bound)
    assert not cert.certified and cert.reason == "clearance"
    assert 0.3 < cert.failure < 0.7
    # going round the other way (through q1 = pi) is certified, and the certified minimum is
    # below every clearance seen at dense samples of the motion
    q2 = q1.copy()
    q2[0] = 2 * np.pi - 1.5
    cert = certify_joint_motion(q1, q2, boxed.clearances, bound)
    assert cert.certified and cert.samples >= 2
    t = np.linspace(0.0, 1.0, 41)
    dense = boxed.clearances(q1 + t[:, None] * (q2 - q1))[:, 1:].min()
    assert 0.0 < cert.min_clearance <= dense


def test_certify_path_and_margin(kin, boxed):
    bound = MotionBound.from_model(kin.model)
    qs = np.stack([UPRIGHT, np.array([0.3, 0.2, 0.1, 0.5, 0.5, 0.5]), np.full(6, 0.1)])
    ok = certify_path(qs, boxed.clearances, bound)
    assert ok.certified
    tight = certify_path(qs, boxed.clearances, bound, margin=ok.min_clearance + 0.5)
    assert not tight.certified and tight.failure == 0.0


def test_linear_motion_certificate(kin, boxed):
    bound = MotionBound.from_model(kin.model)
    start = np.array([0.0, 0.3, -0.6, 0.2, 0.9, 0.1])
    p0 = kin.tcp_pose(start[None])[0]
    p1 = p0.copy()
    p1[:3, 3] += [0.1, -0.1, -0.1]
    cert, qs = certify_linear_motion(kin, start, p0, p1, boxed.clearances, bound)
    assert cert.certified
    np.testing.assert_allclose(qs[0], start, atol=1e-9)
    # every sample lies on the straight line
    pos = kin.tcp_pose(qs)[:, :3, 3]
    rel = pos - p0[:3, 3]
    d = (p1 - p0)[:3, 3]
    off = np.linalg.norm(np.cross(rel, d), axis=1) / np.linalg.norm(d)
    assert off.max() < 1e-9
    # straight down into a low box from above: refused
    low = ArmCollider(kin, _world([{"box": {"min": [-0.1, 0.3, 0.0], "max": [0.1, 0.5, 0.4]}}]),
                      check_base=False)
    over = pose_matrix(np.array([0.0, 0.4, 0.7]), np.array([180.0, 0.0, 0.0]))
    down = pose_matrix(np.array([0.0, 0.4, 0.35]), np.array([180.0, 0.0, 0.0]))
    sol = kin.inverse(over[None])
    start = sol.q[0, int(np.flatnonzero(sol.status[0] == 0)[0])]
    cert, _ = certify_linear_motion(kin, start, over, down, low.clearances, bound)
    assert not cert.certified and cert.reason == "clearance"


def test_branches_answers_many_scene_poses_at_once(kin):
    # the arm's base moved to (0, -0.6, 0): poses given in the scene frame
    base = pose_matrix(np.array([0.0, -0.6, 0.0]), np.zeros(3))
    col = ArmCollider(kin, _world([BOX]), base=base, check_base=False)
    cells = np.array([[0.0, 0.0, 0.3], [0.0, 0.6, 0.5], [0.0, 0.0, 5.0]])   # free, in box, far
    spins = np.radians([0.0, 90.0])
    poses = np.stack([pose_matrix(c, np.array([180.0, 0.0, np.degrees(s)]))
                      for c in cells for s in spins])
    sol, clear = col.branches(poses)
    assert clear.shape == (6, 8)
    assert clear[:2].any(axis=1).all()          # the free cell is served
    assert not clear[2:4].any()                 # the tool inside the box: no branch clear
    assert not clear[4:].any() and (sol.status[4:] == 1).all()   # out of reach
    # every branch called clear is valid and its bodies are clear by python-fcl
    idx = np.argwhere(clear)
    exact = col.clearances(sol.q[idx[:, 0], idx[:, 1]])[:, 1:].min(axis=1)
    assert (exact > 0).all()
    # the TCP of a clear branch is at the cell, in the scene frame
    tcp = base @ kin.tcp_pose(sol.q[idx[:, 0], idx[:, 1]])
    np.testing.assert_allclose(tcp[:, :3, 3], poses[idx[:, 0], :3, 3], atol=1e-9)
