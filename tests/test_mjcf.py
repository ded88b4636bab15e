"""MJCF arms: Robot.from_mjcf and from_file, the checks of model/mjcf.py, the root body's pose."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from pinadapt import FloatingBaseError, Robot, UnsupportedJointError, URDFError
from pinadapt.exceptions import MJCFError
from pinadapt.model.examples import example_source

#: A 3-joint arm whose fixed root body has a pose, with joint defaults from a class.
ARM_FILE = Path(__file__).parent / "data" / "arm3.xml"
ARM = ARM_FILE.read_text().replace('quat="0.9238795 0 0.3826834 0"', "{root}")
ROOT_POSES = {
    "quat": 'quat="0.9238795 0 0.3826834 0"',
    "axisangle": 'axisangle="0 0.6 0.8 0.7"',
    "euler": 'euler="0.3 -0.2 1.1"',
    "xyaxes": 'xyaxes="0 1 0 -1 0 0.2"',
    "zaxis": 'zaxis="0.2 -0.3 1"',
    "none": "",
}


def write_arm(folder: Path, root: str = ROOT_POSES["quat"], text: str = ARM) -> Path:
    """The arm's MJCF with ``root`` as the root body's orientation attribute."""
    path = folder / "arm3.xml"
    path.write_text(text.replace("{root}", root))
    return path


def body_poses(robot: Robot, q: np.ndarray) -> dict[str, pin.SE3]:
    """World placements of the robot's links and frames at ``q``."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    return {f.name: data.oMf[i] for i, f in enumerate(robot.model.frames)}


def test_from_mjcf_reads_joints_armature_damping_and_friction_loss(tmp_path):
    """Joint names, limits (radian), armature, damping and friction loss come from the file."""
    robot = Robot.from_mjcf(write_arm(tmp_path))
    assert robot.joint_names == ("j1", "j2", "j3")
    assert robot.body_names == ("link1", "link2", "link3")
    assert robot.name == "arm3"
    np.testing.assert_allclose(robot.armature, [0.1, 0.1, 0.02])
    np.testing.assert_allclose(robot.damping, [1.5, 1.5, 0.5])
    np.testing.assert_allclose(robot.friction_loss, [0.25, 0.25, 0.25])
    assert [(j.lower, j.upper) for j in robot.joints] == [(-2.0, 2.0)] * 3
    assert robot.mjcf is not None
    assert robot.urdf is None
    assert "tool" in robot.payload_frames


def test_fixed_root_body_keeps_its_pose(tmp_path):
    """The root body's pos and quat move the whole arm (Pinocchio 4.1 alone drops them)."""
    robot = Robot.from_mjcf(write_arm(tmp_path))
    (tmp_path / "flat").mkdir()
    flat_text = ARM.replace('pos="0.1 -0.2 0.3"', 'pos="0 0 0"')
    flat = Robot.from_mjcf(write_arm(tmp_path / "flat", root="", text=flat_text))
    pose = pin.SE3(pin.Quaternion(0.9238795, 0, 0.3826834, 0).normalized().matrix(),
                   np.array([0.1, -0.2, 0.3]))  # fmt: skip
    q = np.array([0.3, -0.7, 1.1])
    moved, reference = body_poses(robot, q), body_poses(flat, q)
    for name in ("base", "link1", "link2", "link3", "tool"):
        expected = pose * reference[name]
        np.testing.assert_allclose(moved[name].homogeneous, expected.homogeneous, atol=1e-7)


@pytest.mark.parametrize("spec", sorted(ROOT_POSES))
def test_root_pose_and_every_body_match_mujoco(tmp_path, spec):
    """Every body's world pose is MuJoCo's xpos/xquat after mj_forward, for each root pose form."""
    mujoco = pytest.importorskip("mujoco")
    path = write_arm(tmp_path, ROOT_POSES[spec])
    robot = Robot.from_mjcf(path)
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    q = np.array([0.4, -0.3, 0.8])
    data.qpos[:] = q
    mujoco.mj_forward(model, data)
    poses = body_poses(robot, q)
    for body in range(1, model.nbody):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body)
        rotation = np.zeros(9)
        mujoco.mju_quat2Mat(rotation, data.xquat[body])
        np.testing.assert_allclose(poses[name].translation, data.xpos[body], atol=1e-12)
        np.testing.assert_allclose(poses[name].rotation, rotation.reshape(3, 3), atol=1e-12)
    np.testing.assert_allclose(poses["tool"].translation, data.site_xpos[0], atol=1e-12)


def test_degrees_are_mjcf_default_angle(tmp_path):
    """Without <compiler angle>, ranges and euler angles are in degrees."""
    text = ARM.replace('<compiler angle="radian"/>', "").replace('range="-2 2"', 'range="-90 45"')
    robot = Robot.from_mjcf(write_arm(tmp_path, 'euler="0 0 90"', text))
    joint = robot.joints[0]
    assert (joint.lower, joint.upper) == pytest.approx((-np.pi / 2, np.pi / 4))
    base = body_poses(robot, np.zeros(3))["base"]
    np.testing.assert_allclose(base.rotation, pin.utils.rotate("z", np.pi / 2), atol=1e-12)


def test_locked_joints_and_payload_keep_the_source(tmp_path):
    """Locking an MJCF joint works as for URDFs; with_payload keeps the MJCF and the lock."""
    robot = Robot.from_mjcf(write_arm(tmp_path), locked_joints={"j2": 0.3}, name="mine")
    assert robot.joint_names == ("j1", "j3")
    assert robot.name == "mine"
    assert robot.locked_joints == {"j2": 0.3}
    carrying = robot.with_payload(pin_payload())
    assert carrying.mjcf == robot.mjcf
    assert carrying.locked_joints == {"j2": 0.3}
    np.testing.assert_allclose(carrying.armature, robot.armature)


def pin_payload():
    """A 1 kg point mass at the tool site."""
    from pinadapt import point_mass

    return point_mass(1.0, "tool", (0.0, 0.0, 0.05))


@pytest.mark.parametrize(
    ("joint", "error", "fragment"),
    [
        ('<freejoint name="float"/>', FloatingBaseError, "joint 'float' is a free joint"),
        ('<joint name="ball" type="ball"/>', FloatingBaseError, "joint 'ball' is a ball joint"),
        (
            '<joint name="s1" type="slide" axis="1 0 0"/><joint name="h1" axis="0 0 1"/>',
            UnsupportedJointError,
            "body 'link1' has 2 joints (s1, h1)",
        ),
    ],
)
def test_non_arm_joints_are_refused_by_name(tmp_path, joint, error, fragment):
    """Free, ball and two joints in one body are refused, naming the joints, as an MJCF error."""
    text = ARM.replace('<joint name="j1"/>', joint)
    with pytest.raises(error, match=r"^MJCF .*: ") as raised:
        Robot.from_mjcf(write_arm(tmp_path, text=text))
    assert fragment in str(raised.value)
    assert "hinge and slide joints" in str(raised.value)


@pytest.mark.parametrize(
    ("edit", "fragment"),
    [
        (("</worldbody>", '<body name="table"/></worldbody>'), "holds 2 bodies (base, table)"),
        (("<worldbody>", "<worldbody><frame>"), "<frame>"),
        (('euler="0.1 0.2 0.3"', 'axisangle="1 2 3 0.5"'), "axis of length 3.74166"),
        (('<compiler angle="radian"/>', '<compiler angle="radian" eulerseq="ZYX"/>'), "eulerseq"),
        (("<worldbody>", "<include file='defaults.xml'/><worldbody>"), "<include>"),
        (("<mujoco", "<robot"), "root element is <robot>"),
        (("</mujoco>", ""), "not well-formed"),
    ],
)
def test_files_pinocchio_would_misread_are_refused(tmp_path, edit, fragment):
    """Two root bodies, <frame>, <include>, non-unit axisangle, eulerseq, bad XML: one line."""
    old, new = edit
    text = ARM.replace(old, new)
    if new == "<worldbody><frame>":
        text = text.replace("</worldbody>", "</frame></worldbody>")
    if old == "<mujoco":
        text = text.replace("</mujoco>", "</robot>")
    with pytest.raises(MJCFError, match=r"^MJCF ") as raised:
        Robot.from_mjcf(write_arm(tmp_path, text=text))
    assert fragment in str(raised.value)


def test_missing_mjcf_is_an_mjcf_error(tmp_path):
    """A missing file is reported as an MJCF (still a URDFError for old handlers)."""
    with pytest.raises(MJCFError, match="no such file") as raised:
        Robot.from_mjcf(tmp_path / "nothing.xml")
    assert isinstance(raised.value, URDFError)


def test_from_file_dispatches_on_format(tmp_path):
    """.urdf and a <robot> .xml load as URDF, a <mujoco> .xml as MJCF; other suffixes: refused."""
    urdf, _, _ = example_source("planar_2r")
    as_xml = tmp_path / "planar.xml"
    as_xml.write_text(urdf.read_text())
    assert Robot.from_file(urdf).urdf is not None
    assert Robot.from_file(as_xml).joint_names == Robot.from_file(urdf).joint_names
    robot = Robot.from_file(write_arm(tmp_path), locked_joints=["j3"])
    assert robot.mjcf is not None
    assert robot.joint_names == ("j1", "j2")
    with pytest.raises(URDFError, match=r"unknown suffix '\.sdf'.*\.urdf"):
        Robot.from_file(tmp_path / "arm.sdf")
