"""Forward and inverse kinematics against independent implementations and round trips."""

from __future__ import annotations

import dataclasses
import io

import numpy as np
import pybullet
import pytest
import yourdfpy

from antpath.geometry.robot.kinematics import (
    JOINT_LIMIT,
    OK,
    SINGULAR,
    UNREACHABLE,
    Kinematics,
    pose_matrix,
)
from antpath.service.storage.robots import builtin_model
from tests.geometry.robot_helpers import FOLDERS, ROBOTS, model_from_text, urdf_text

NAMES = ["khi-rs013n", "khi-rs007n"]


def _random_q(model, rng, n):
    return rng.uniform(model.lower, model.upper, (n, 6))


@pytest.mark.parametrize("name", NAMES)
def test_fk_agrees_with_yourdfpy_scene_graph(name):
    model = builtin_model(name)
    kin = Kinematics(model)
    ref = yourdfpy.URDF.load(io.BytesIO(urdf_text(name).encode()), build_scene_graph=True,
                             load_meshes=False)
    rng = np.random.default_rng(7)
    q = _random_q(model, rng, 40)
    ours = kin.forward(q)
    for i in range(len(q)):
        ref.update_cfg(dict(zip(model.joint_names, q[i], strict=True)))
        for b, link in enumerate(model.link_names):
            np.testing.assert_allclose(ours[i, b], ref.get_transform(link), atol=1e-9)


@pytest.mark.parametrize("name", NAMES)
def test_fk_agrees_with_pybullet(name):
    # pybullet reads the URDF's numbers in single precision: agreement to 1e-6 m
    model = builtin_model(name)
    kin = Kinematics(model)
    folder, urdf = FOLDERS[name]
    cid = pybullet.connect(pybullet.DIRECT)
    try:
        body = pybullet.loadURDF(str(ROBOTS.joinpath(folder).joinpath(urdf)),
                                 useFixedBase=True, physicsClientId=cid)
        rng = np.random.default_rng(8)
        q = _random_q(model, rng, 30)
        ours = kin.forward(q)
        for i in range(len(q)):
            for j in range(6):
                pybullet.resetJointState(body, j + 1, q[i, j], physicsClientId=cid)
            state = pybullet.getLinkState(body, 6, computeForwardKinematics=True,
                                          physicsClientId=cid)
            np.testing.assert_allclose(ours[i, -1, :3, 3], state[4], atol=1e-6)
            rot = np.array(pybullet.getMatrixFromQuaternion(state[5])).reshape(3, 3)
            np.testing.assert_allclose(ours[i, -1, :3, :3], rot, atol=1e-6)
    finally:
        pybullet.disconnect(cid)


@pytest.mark.parametrize("name", NAMES)
def test_ik_round_trips_every_branch(name):
    model = builtin_model(name)
    tcp = pose_matrix(np.array([0.01, -0.02, 0.15]), np.array([0.0, 10.0, 0.0]))
    kin = Kinematics(model, tcp=tcp)
    rng = np.random.default_rng(11)
    q = _random_q(model, rng, 500)
    poses = kin.tcp_pose(q)
    sol = kin.inverse(poses, reference=q)
    exists = ~np.isnan(sol.q[..., 0])
    assert exists.sum(axis=1).min() >= 1
    back = kin.tcp_pose(np.nan_to_num(sol.q.reshape(-1, 6))).reshape(len(q), 8, 4, 4)
    err = np.abs(back - poses[:, None]).max(axis=(2, 3))
    assert err[exists].max() < 1e-9
    # the configuration the pose came from is among the branches
    gap = np.nanmin(np.abs(sol.q - q[:, None]).max(axis=2), axis=1)
    assert gap.max() < 1e-7
    # existing branches are inside the limits and carry the flags of their slot
    inside = (sol.status == OK) | (sol.status == SINGULAR)
    assert inside.any() and (sol.status == JOINT_LIMIT).any()
    assert np.all(sol.q[inside] >= model.lower - 1e-12)
    assert np.all(sol.q[inside] <= model.upper + 1e-12)
    slot = np.arange(8)
    clean = sol.status == OK
    want = np.stack([slot // 4 == 0, (slot // 2) % 2 == 0, slot % 2 == 1], axis=1)
    assert np.all(sol.flags[clean] == np.broadcast_to(want, sol.flags.shape)[clean])


def test_eight_distinct_branches_where_they_exist():
    model = builtin_model("khi-rs013n")
    kin = Kinematics(model)
    # a pose in front at mid height, tool pointing down: all 8 branches exist (some may be
    # beyond the limits, which are not applied before the check below)
    pose = pose_matrix(np.array([0.3, 0.9, 0.8]), np.array([180.0, 0.0, 0.0]))
    sol = kin.inverse(pose[None])
    q = sol.q[0]
    assert (sol.status[0] != UNREACHABLE).all()
    for a in range(8):
        for b in range(a + 1, 8):
            assert np.abs(np.angle(np.exp(1j * (q[a] - q[b])))).max() > 1e-3
    assert len({tuple(f) for f in sol.flags[0]}) == 8


def test_unreachable_pose_says_unreachable():
    kin = Kinematics(builtin_model("khi-rs007n"))
    far = pose_matrix(np.array([2.0, 0.0, 0.5]), np.array([180.0, 0.0, 0.0]))
    sol = kin.inverse(far[None])
    assert (sol.status == UNREACHABLE).all()
    assert sol.reasons() == ["unreachable"]
    assert np.isnan(sol.q).all()


def test_joint_limit_and_singular_reasons():
    model = builtin_model("khi-rs013n")
    kin = Kinematics(model)
    # joint 1's range is +-pi; every other joint at a limit-free value: a pose reached only
    # with q1 beyond +-180 deg does not exist, so test joint 2 (-105..138 deg) instead
    q = np.array([[0.3, -1.83, 0.5, 0.4, 1.0, 0.2]])
    pose = kin.tcp_pose(q)
    sol = kin.inverse(pose, reference=q)
    assert sol.pose_status[0] in (OK, JOINT_LIMIT, SINGULAR)
    narrowed = Kinematics(dataclasses.replace(model,
                                              lower=np.full(6, -0.2),
                                              upper=np.full(6, 0.2)))
    sol = narrowed.inverse(pose)
    assert sol.reasons() == ["joint-limit"]
    assert (sol.status[~np.isnan(sol.q[..., 0])] == JOINT_LIMIT).all()
    # the wrist singularity: q5 = 0 (joints 4 and 6 aligned) on the branch of qs; the
    # other branches turn the forearm elsewhere and are not singular there
    qs = np.array([[0.3, 0.4, -0.5, 0.0, 0.0, 0.0]])
    sol = kin.inverse(kin.tcp_pose(qs), reference=qs)
    own = int(np.nanargmin(np.abs(sol.q[0] - qs).max(axis=1)))
    assert sol.status[0, own] == SINGULAR
    assert sol.measures[0, own, 0] < 1e-9
    # 6 degrees away from it the branch is ok
    qs[0, 4] = np.radians(6.0)
    sol = kin.inverse(kin.tcp_pose(qs), reference=qs)
    own = int(np.nanargmin(np.abs(sol.q[0] - qs).max(axis=1)))
    assert sol.status[0, own] == OK
    # the wrist centre on axis 1 (arm upright): every branch is singular, and so the pose
    up = np.array([[0.5, 0.0, 0.0, 0.3, 0.8, 0.1]])
    sol = kin.inverse(kin.tcp_pose(up), reference=up)
    assert sol.reasons() == ["singular"]
    assert np.nanmax(sol.measures[0, :, 2]) < 1e-9


def test_joint6_uses_its_full_range_nearest_the_reference():
    model = builtin_model("khi-rs007n")
    kin = Kinematics(model)
    q = np.array([[0.2, 0.3, -0.4, 0.5, 0.6, 5.5]])   # q6 beyond pi
    pose = kin.tcp_pose(q)
    near = kin.inverse(pose, reference=q)
    assert np.isclose(np.nanmin(np.abs(near.q[0, :, 5] - 5.5)), 0.0, atol=1e-9)
    zero = kin.inverse(pose)                          # reference 0: the equivalent 5.5 - 2 pi
    assert np.isclose(np.nanmin(np.abs(zero.q[0, :, 5] - (5.5 - 2 * np.pi))), 0.0, atol=1e-9)


def test_numeric_fallback_for_an_arm_without_a_spherical_wrist():
    # move joint 6 sideways off the axis of joint 4: no spherical wrist any more
    text = urdf_text("khi-rs007n")
    old = '<origin rpy="0 1.5707963267948966 0" xyz="0.078 0 0" />'
    assert old in text
    model = model_from_text(text.replace(old, '<origin rpy="0 1.5707963267948966 0" '
                                              'xyz="0.078 0.06 0" />'))
    kin = Kinematics(model)
    assert not kin.analytic
    assert Kinematics(builtin_model("khi-rs007n")).analytic
    rng = np.random.default_rng(3)
    q = rng.uniform(model.lower * 0.8, model.upper * 0.8, (6, 6))
    poses = kin.tcp_pose(q)
    sol = kin.inverse(poses, reference=q)
    exists = ~np.isnan(sol.q[..., 0])
    assert exists.any(axis=1).all()
    back = kin.tcp_pose(np.nan_to_num(sol.q.reshape(-1, 6))).reshape(len(q), 8, 4, 4)
    assert np.abs(back - poses[:, None]).max(axis=(2, 3))[exists].max() < 1e-9
    assert (np.isnan(sol.q[~exists])).all()


def test_jacobian_matches_finite_differences():
    kin = Kinematics(builtin_model("khi-rs013n"), tcp=pose_matrix(np.array([0, 0, 0.2]),
                                                                  np.zeros(3)))
    q = np.array([[0.1, 0.4, -0.3, 0.7, 0.5, -0.2]])
    j = kin.jacobian(q)[0]
    h = 1e-6
    for k in range(6):
        dq = np.zeros((1, 6))
        dq[0, k] = h
        dp = (kin.tcp_pose(q + dq)[0, :3, 3] - kin.tcp_pose(q - dq)[0, :3, 3]) / (2 * h)
        np.testing.assert_allclose(j[:3, k], dp, atol=1e-7)


def test_pose_matrix_is_the_exports_fixed_axis_xyz_convention():
    from scipy.spatial.transform import Rotation

    angles = np.array([30.0, -20.0, 75.0])
    t = pose_matrix(np.array([0.1, 0.2, 0.3]), angles)
    np.testing.assert_allclose(t[:3, :3], Rotation.from_euler("xyz", angles,
                                                              degrees=True).as_matrix(),
                               atol=1e-15)
    down = pose_matrix(np.zeros(3), np.array([180.0, 0.0, 0.0]))
    np.testing.assert_allclose(down[:3, 2], [0.0, 0.0, -1.0], atol=1e-15)


@pytest.mark.parametrize("name", NAMES)
def test_compiled_ik_equals_the_numpy_closed_form(name):
    model = builtin_model(name)
    kin = Kinematics(model, tcp=pose_matrix(np.array([0.0, 0.05, 0.2]), np.array([0, 30, 0])))
    rng = np.random.default_rng(23)
    q = _random_q(model, rng, 300)
    poses = kin.tcp_pose(q)
    # and some poses beyond the reach
    poses[::10, :3, 3] = [5.0, 0.0, 1.0]
    fast = kin.inverse(poses, reference=q)
    ref = kin._reference_inverse(poses, reference=q)
    np.testing.assert_array_equal(fast.status, ref.status)
    # equal angles (an equivalent exactly pi from the reference either way is a tie)
    np.testing.assert_array_equal(np.isnan(fast.q), np.isnan(ref.q))
    turn = np.angle(np.exp(1j * (np.nan_to_num(fast.q) - np.nan_to_num(ref.q))))
    assert np.abs(turn).max() < 1e-9
    np.testing.assert_allclose(fast.measures[fast.status != UNREACHABLE],
                               ref.measures[ref.status != UNREACHABLE], atol=1e-9)
    ok = fast.status == OK
    np.testing.assert_array_equal(fast.flags[ok], ref.flags[ok])
    assert (fast.status[::10] == UNREACHABLE).all()
