"""The robot model: built-in library, URDF parsing and what is refused."""

from __future__ import annotations

import numpy as np
import pytest

from antpath.geometry.errors import GeometryError, RobotError
from antpath.geometry.robot.kinematics import Kinematics
from antpath.service.storage.robots import builtin_model, load_robot, urdf_model
from tests.geometry.robot_helpers import FOLDERS, ROBOTS, files, model_from_text, urdf_text


@pytest.mark.parametrize(("name", "z"), [("khi-rs013n", 2.043), ("khi-rs007n", 1.168)])
def test_zero_configuration_puts_the_flange_straight_up(name, z):
    kin = Kinematics(builtin_model(name))
    flange = kin.forward(np.zeros((1, 6)))[0, -1]
    np.testing.assert_allclose(flange[:3, 3], [0.0, 0.0, z], atol=1e-12)
    np.testing.assert_allclose(flange[:3, :3], np.eye(3), atol=1e-12)


def test_builtin_model_has_six_joints_limits_and_meshes():
    m = builtin_model("khi-rs013n")
    assert m.joint_names == tuple(f"joint{i}" for i in range(1, 7))
    assert m.flange_link == "link6"
    np.testing.assert_allclose(m.lower[5], -2 * np.pi)
    np.testing.assert_allclose(m.upper[1], 2.4085543677521746)
    # velocity and acceleration from joint_limits.yaml, not the URDF
    np.testing.assert_allclose(m.velocity[0], 4.625)
    np.testing.assert_allclose(m.acceleration[5], 21.88323127023)
    assert len(m.bodies) == 7
    assert all(len(b.faces) > 1000 for b in m.bodies)
    # the link2 mesh is rotated by its collision origin (rpy 0 pi/2 0): it extends along the
    # upper arm, which is the link frame's +x (0.7 m to joint 3)
    v = m.bodies[2].vertices
    assert v[:, 0].max() > 0.6 and v[:, 2].max() < 0.35


def test_unknown_builtin_model_names_the_known_ones():
    with pytest.raises(RobotError, match='unknown robot model .*"khi-rs013n"'):
        builtin_model("khi-rs010n")
    with pytest.raises(RobotError, match="either"):
        load_robot()


def test_urdf_path_reads_meshes_beside_it(tmp_path):
    folder, urdf = FOLDERS["khi-rs007n"]
    (tmp_path / "meshes").mkdir()
    for f in ROBOTS.joinpath(folder).joinpath("meshes").iterdir():
        (tmp_path / "meshes" / f.name).write_bytes(f.read_bytes())
    (tmp_path / "arm.urdf").write_text(urdf_text("khi-rs007n"))
    m = urdf_model(tmp_path / "arm.urdf")
    assert m.name == "khi_rs007n"
    assert np.isnan(m.acceleration).all()  # no joint_limits.yaml beside it
    (tmp_path / "meshes" / "RS007N_J3.stl").unlink()
    with pytest.raises(RobotError, match="link 'link3': its collision mesh "
                                         "'meshes/RS007N_J3.stl' is missing"):
        urdf_model(tmp_path / "arm.urdf")


def _joint_block(text: str, name: str) -> str:
    start = text.index(f'<joint name="{name}"')
    return text[start:text.index("</joint>", start) + len("</joint>")]


def test_refuses_a_prismatic_joint():
    text = urdf_text("khi-rs007n")
    text = text.replace('<joint name="joint3" type="revolute">',
                        '<joint name="joint3" type="prismatic">')
    with pytest.raises(RobotError, match="joint 'joint3' is prismatic; only revolute"):
        model_from_text(text)


def test_refuses_five_axes():
    text = urdf_text("khi-rs007n")
    text = text.replace('<joint name="joint6" type="revolute">',
                        '<joint name="joint6" type="fixed">')
    with pytest.raises(RobotError, match="has 5 revolute joints; .* exactly 6"):
        model_from_text(text)


def test_refuses_a_branching_tree():
    text = urdf_text("khi-rs007n")
    extra = ('<link name="camera" /><joint name="cam" type="fixed"><parent link="link3" />'
             '<child link="camera" /></joint></robot>')
    text = text.replace("</robot>", extra)
    with pytest.raises(RobotError, match="not a serial chain: link 'link3' has 2 child joints"):
        model_from_text(text)


def test_refuses_a_missing_mesh_and_garbage():
    text = urdf_text("khi-rs007n").replace("meshes/RS007N_J5.stl", "meshes/nope.stl")
    with pytest.raises(RobotError, match="link 'link5': its collision mesh 'meshes/nope.stl' "
                                         "is missing"):
        model_from_text(text)
    with pytest.raises(RobotError, match="the URDF cannot be read"):
        model_from_text("<robot name='x'><link></robot")
    with pytest.raises(RobotError, match="no usable position limits"):
        model_from_text(urdf_text("khi-rs007n").replace('lower="-2.181661564992912"',
                                                        'lower="3"', 1))


def test_robot_error_is_a_geometry_error_with_one_line():
    with pytest.raises(GeometryError) as info:
        model_from_text(urdf_text("khi-rs007n").replace('type="revolute"', 'type="continuous"',
                                                        1))
    assert "\n" not in str(info.value)
    assert str(info.value).startswith("robot: joint 'joint1' is continuous")


def test_fixed_joints_are_folded_into_the_chain():
    # a tool0 frame after the flange and an extra fixed link before joint 1 change nothing
    text = urdf_text("khi-rs007n")
    text = text.replace("</robot>", '<link name="tool0" /><joint name="f" type="fixed">'
                        '<parent link="link6" /><child link="tool0" />'
                        '<origin xyz="0 0 0.1" rpy="0 0 0" /></joint></robot>')
    m = model_from_text(text)
    ref = model_from_text(urdf_text("khi-rs007n"))
    np.testing.assert_array_equal(m.origins, ref.origins)
    assert m.flange_link == "link6"
    _ = files  # the helper reads the package data
