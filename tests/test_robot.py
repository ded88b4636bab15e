"""Robot: loading examples and URDFs, names, parameters, configurations, dynamics, payloads."""

from __future__ import annotations

import re

import numpy as np
import pinocchio as pin
import pytest

from _chains import (
    CHAIN_SEEDS,
    load_example,
    random_state,
    reference_dynamics,
    write_random_chain,
)
from pinadapt import (
    EXAMPLES,
    DimensionError,
    FloatingBaseError,
    InertiaError,
    InvalidValueError,
    JointInfo,
    Robot,
    StandardParameters,
    UnknownLinkError,
    UnknownNameError,
    UnknownRobotError,
    UnsupportedJointError,
    URDFError,
    lesson,
    point_mass,
)
from pinadapt.model.robot import PARAMETER_SUFFIXES, example_robot_data_share, robots_dir

#: The lesson θ change of a 0.5 kg point mass at planar_2r's tip (robots/README.md).
TIP_MASS_DELTA_THETA = np.array([2.35682, 1.17720, 1.12500, 7.69889, 7.35750])


def example_urdf(name: str):
    """The URDF file of an example of example-robot-data."""
    return example_robot_data_share() / "example-robot-data" / "robots" / EXAMPLES[name].path


# --------------------------------------------------------------------------- examples
def test_every_example_loads(example_robot):
    """Each example is a fixed-base arm whose sizes, names and parameters are consistent."""
    robot = example_robot
    assert robot.nv == robot.n_bodies == len(robot.joint_names) == len(robot.joints)
    assert robot.nq >= robot.nv
    assert all(j.kind in {"revolute", "continuous", "prismatic"} for j in robot.joints)
    assert robot.nq == robot.nv + sum(j.kind == "continuous" for j in robot.joints)
    assert robot.standard_parameters().values.shape == (10 * robot.n_bodies,)
    assert robot.total_mass() > 0.0
    assert robot.name in repr(robot)
    np.testing.assert_allclose(robot.gravity, [0.0, 0.0, -9.81])
    assert robot.urdf is not None
    assert robot.source is not None
    assert robot.source.is_file()


def test_example_names_are_documented():
    """EXAMPLES contains the lesson arm and the arms the docs promise, with descriptions."""
    assert {"planar_2r", "panda", "ur5", "kinova"} <= set(EXAMPLES)
    assert all(example.description for example in EXAMPLES.values())


def test_panda_has_its_fingers_locked(panda):
    """Panda has nq = nv = 7: the two finger joints are locked away."""
    assert panda.nq == panda.nv == 7
    assert not any("finger" in name for name in panda.joint_names)
    assert all(j.kind == "revolute" for j in panda.joints)


def test_kinova_has_continuous_joints(kinova):
    """Kinova has nq = 9, nv = 6, three continuous joints without position limits."""
    assert (kinova.nq, kinova.nv) == (9, 6)
    continuous = [j for j in kinova.joints if j.kind == "continuous"]
    assert len(continuous) == 3
    assert all(j.lower == -np.inf and j.upper == np.inf for j in continuous)


def test_unknown_example_lists_known_names():
    """An unknown example name raises UnknownRobotError whose message lists every known name."""
    with pytest.raises(UnknownRobotError) as info:
        Robot.from_example("nonexistent_arm")
    message = str(info.value)
    assert "nonexistent_arm" in message
    for name in EXAMPLES:
        assert name in message
    assert isinstance(info.value, UnknownNameError)
    assert info.value.options == tuple(sorted(EXAMPLES))


def test_example_with_gravity():
    """from_example(gravity=...) sets the model's gravity; zero gravity gives zero g(q)."""
    robot = load_example("ur5", (0.0, 0.0, 0.0))
    np.testing.assert_array_equal(robot.gravity, np.zeros(3))
    q = robot.configuration(np.full(6, 0.3))
    np.testing.assert_array_equal(robot.gravity_torque(q), np.zeros(6))


@pytest.mark.parametrize(
    ("gravity", "error"),
    [([0.0, -9.81], DimensionError), ([0.0, np.nan, -9.81], InvalidValueError)],
)
def test_bad_gravity(gravity, error):
    """A gravity vector of the wrong size or with NaN raises a clear error."""
    with pytest.raises(error, match="gravity"):
        Robot.from_example("planar_2r", gravity=gravity)


def test_robots_dir_holds_planar_2r():
    """robots_dir() finds the shipped planar_2r.urdf in an editable install."""
    assert (robots_dir() / "planar_2r.urdf").is_file()


# --------------------------------------------------------------------------- description
def test_standard_parameter_names(planar_2r, example_robot):
    """standard_parameters() has 10 values per body named '<link>.m' ... '<link>.Izz'."""
    for robot in (planar_2r, example_robot):
        parameters = robot.standard_parameters()
        assert isinstance(parameters, StandardParameters)
        assert len(parameters.names) == len(parameters.values) == 10 * robot.n_bodies
        for k, body in enumerate(robot.body_names):
            expected = tuple(f"{body}.{suffix}" for suffix in PARAMETER_SUFFIXES)
            assert parameters.names[10 * k : 10 * k + 10] == expected
    names = planar_2r.standard_parameters().names
    assert names[0] == "link1.m"
    assert names[9] == "link1.Izz"
    assert names[10:13] == ("link2.m", "link2.mx", "link2.my")
    assert PARAMETER_SUFFIXES == ("m", "mx", "my", "mz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")


def test_standard_parameter_values(planar_2r):
    """The 2R arm's standard parameters are m, m·c and the inertia about the joint frame."""
    pi = planar_2r.standard_parameters().as_dict()
    m1, lc1, izz1 = 1.6162408691457777, 0.7848, 0.2554605946060797
    m2, lc2, izz2 = 0.425824, 1.196935813675434, 0.08994097162312231
    assert pi["link1.m"] == pytest.approx(m1, rel=1e-15)
    assert pi["link1.mx"] == pytest.approx(m1 * lc1, rel=1e-14)
    assert pi["link1.my"] == pytest.approx(0.0, abs=1e-15)
    assert pi["link1.Izz"] == pytest.approx(izz1 + m1 * lc1**2, rel=1e-14)
    assert pi["link2.mx"] == pytest.approx(m2 * lc2, rel=1e-14)
    assert pi["link2.Izz"] == pytest.approx(izz2 + m2 * lc2**2, rel=1e-14)
    assert pi["link2.Izz"] == pytest.approx(lesson.THETA_NOMINAL[2], rel=1e-14)
    assert planar_2r.total_mass() == pytest.approx(m1 + m2, rel=1e-15)


def test_standard_parameters_match_pinocchio(kinova):
    """The values are Pinocchio's dynamic parameters of each body, in order."""
    values = kinova.standard_parameters().values
    for j in range(1, kinova.model.njoints):
        expected = kinova.model.inertias[j].toDynamicParameters()
        np.testing.assert_array_equal(values[10 * (j - 1) : 10 * j], expected)


def test_joint_info_of_planar_2r(planar_2r):
    """The 2R arm's joints are revolute with ±π limits at indices 0 and 1."""
    assert planar_2r.joints == (
        JointInfo("joint1", "revolute", -np.pi, np.pi, 0, 0),
        JointInfo("joint2", "revolute", -np.pi, np.pi, 1, 1),
    )
    assert planar_2r.joint_names == ("joint1", "joint2")
    assert planar_2r.body_names == ("link1", "link2")
    assert planar_2r.link_names == ("base", "link1", "link2", "tip")
    assert "tip" in planar_2r.frame_names


def test_prismatic_limits(mixed_chain):
    """A random chain's prismatic joint has its URDF limits of ±1 m."""
    prismatic = [j for j in mixed_chain.joints if j.kind == "prismatic"]
    assert [(j.lower, j.upper) for j in prismatic] == [(-1.0, 1.0)]


def test_random_chains_have_the_generated_joints(chain_dir):
    """Random chains load with the generated joint kinds, unaligned axes included, and all mass."""
    seen = set()
    for seed in CHAIN_SEEDS:
        path, chain = write_random_chain(chain_dir, seed)
        robot = Robot.from_urdf(path)
        assert tuple(j.kind for j in robot.joints) == chain.kinds
        assert robot.joint_names == tuple(f"joint{i}" for i in range(1, len(chain.kinds) + 1))
        assert "tip" in robot.link_names
        urdf_mass = sum(float(m) for m in re.findall(r'<mass value="([^"]+)"', chain.text))
        assert robot.total_mass() == pytest.approx(urdf_mass, rel=1e-14)
        seen.update(chain.kinds)
    assert seen == {"revolute", "prismatic", "continuous"}


# --------------------------------------------------------------------------- configurations
def test_configuration_angles_round_trip_kinova(kinova, rng):
    """configuration() and angles() are inverse on kinova (continuous joints as cos/sin)."""
    for _ in range(5):
        angles = rng.uniform(-np.pi, np.pi, kinova.nv)
        q = kinova.configuration(angles)
        assert q.shape == (9,)
        np.testing.assert_allclose(kinova.angles(q), angles, atol=1e-12)
        np.testing.assert_allclose(kinova.configuration(kinova.angles(q)), q, atol=1e-12)
        for joint in kinova.joints:
            if joint.kind == "continuous":
                theta = angles[joint.idx_v]
                pair = q[joint.idx_q : joint.idx_q + 2]
                np.testing.assert_allclose(pair, [np.cos(theta), np.sin(theta)], atol=1e-14)


def test_neutral_is_zero_angles(kinova):
    """The neutral configuration has zero joint coordinates."""
    np.testing.assert_allclose(kinova.angles(kinova.neutral()), np.zeros(6), atol=1e-15)
    np.testing.assert_allclose(kinova.neutral(), kinova.configuration(np.zeros(6)))


def test_integrate_and_difference(kinova, rng):
    """difference(q, integrate(q, dq)) returns dq."""
    q = kinova.configuration(rng.uniform(-1, 1, 6))
    dq = rng.uniform(-0.5, 0.5, 6)
    np.testing.assert_allclose(kinova.difference(q, kinova.integrate(q, dq)), dq, atol=1e-12)


def test_check_configuration_and_velocity(kinova):
    """check_configuration/check_velocity accept lists of the right size, refuse other sizes."""
    assert kinova.check_configuration("q", [0.0] * 9).shape == (9,)
    assert kinova.check_velocity("v", [0.0] * 6).shape == (6,)
    with pytest.raises(DimensionError, match="'q'"):
        kinova.check_configuration("q", np.zeros(6))
    with pytest.raises(InvalidValueError, match="'v'"):
        kinova.check_velocity("v", [np.nan] * 6)


# --------------------------------------------------------------------------- dynamics
def test_dynamics_helpers_match_pinocchio(kinova, rng):
    """mass_matrix, coriolis_matrix, gravity_torque and inverse_dynamics equal Pinocchio's."""
    data = kinova.model.createData()
    for _ in range(3):
        q, qdot, _, qddot = random_state(kinova, rng)
        M, C, g = reference_dynamics(kinova.model, q, qdot)
        np.testing.assert_allclose(kinova.mass_matrix(q), M, atol=1e-12)
        np.testing.assert_array_equal(kinova.mass_matrix(q), kinova.mass_matrix(q).T)
        np.testing.assert_allclose(kinova.coriolis_matrix(q, qdot), C, atol=1e-12)
        np.testing.assert_allclose(kinova.gravity_torque(q), g, atol=1e-12)
        tau = pin.rnea(kinova.model, data, q, qdot, qddot)
        np.testing.assert_allclose(kinova.inverse_dynamics(q, qdot, qddot), tau, atol=1e-10)
        np.testing.assert_allclose(M @ qddot + C @ qdot + g, tau, atol=1e-10)


def test_forward_dynamics_inverts_inverse_dynamics(panda, rng):
    """forward_dynamics(q, q̇, inverse_dynamics(q, q̇, q̈)) returns q̈."""
    q, qdot, _, qddot = random_state(panda, rng)
    tau = panda.inverse_dynamics(q, qdot, qddot)
    np.testing.assert_allclose(panda.forward_dynamics(q, qdot, tau), qddot, atol=1e-8)


@pytest.mark.parametrize(
    ("method", "arguments", "name"),
    [
        ("mass_matrix", [np.zeros(3)], "q"),
        ("mass_matrix", [np.zeros((2, 1))], "q"),
        ("gravity_torque", [np.zeros(1)], "q"),
        ("coriolis_matrix", [np.zeros(2), np.zeros(3)], "velocity"),
        ("inverse_dynamics", [np.zeros(2), np.zeros(2), np.zeros(1)], "velocity"),
        ("forward_dynamics", [np.zeros(2), np.zeros(3), np.zeros(2)], "velocity"),
        ("regressor", [np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(4)], "a"),
        ("regressor", [np.zeros(4), np.zeros(2), np.zeros(2), np.zeros(2)], "q"),
    ],
)
def test_wrong_sizes_raise_dimension_error(planar_2r, method, arguments, name):
    """Vectors of the wrong size raise DimensionError naming the argument and shapes."""
    with pytest.raises(DimensionError, match=re.escape(f"'{name}")):
        getattr(planar_2r, method)(*arguments)


def test_kinova_wrong_q_size(kinova):
    """On kinova, a q of size nv (angles instead of a configuration) raises DimensionError."""
    with pytest.raises(DimensionError, match=r"\(9,\)"):
        kinova.mass_matrix(np.zeros(6))


# --------------------------------------------------------------------------- locked joints
def test_unknown_locked_joint_lists_joints():
    """Locking a joint that does not exist raises UnknownNameError listing the joints."""
    with pytest.raises(UnknownNameError, match="joint") as info:
        Robot.from_urdf(robots_dir() / "planar_2r.urdf", locked_joints=["elbow"])
    assert info.value.name == "elbow"
    assert "joint1" in str(info.value)
    assert "joint2" in str(info.value)
    assert str(info.value).startswith("no joint 'elbow'")


def test_lock_revolute_joint_at_a_position(planar_2r, rng):
    """Locking joint2 at 0.3 rad leaves a 1-DOF arm with the full arm's M11 and g1 at q2 = 0.3."""
    locked = Robot.from_urdf(robots_dir() / "planar_2r.urdf", locked_joints={"joint2": 0.3})
    assert (locked.nq, locked.nv) == (1, 1)
    for q1 in rng.uniform(-np.pi, np.pi, 3):
        full_q = np.array([q1, 0.3])
        np.testing.assert_allclose(
            locked.mass_matrix(np.array([q1])), planar_2r.mass_matrix(full_q)[:1, :1], atol=1e-12
        )
        np.testing.assert_allclose(
            locked.gravity_torque(np.array([q1])), planar_2r.gravity_torque(full_q)[:1], atol=1e-12
        )


def test_lock_continuous_joint_at_an_angle(kinova, rng):
    """Locking a continuous joint at an angle [rad] equals the full arm held at that angle."""
    angle = 0.7
    name = kinova.joint_names[3]  # continuous
    locked = Robot.from_urdf(example_urdf("kinova"), locked_joints={name: angle})
    assert locked.nv == 5
    for placement in locked.model.jointPlacements:
        np.testing.assert_allclose(placement.rotation @ placement.rotation.T, np.eye(3), atol=1e-12)
    angles = rng.uniform(-1, 1, 5)
    full = kinova.configuration(np.insert(angles, 3, angle))
    np.testing.assert_allclose(
        locked.gravity_torque(locked.configuration(angles)),
        np.delete(kinova.gravity_torque(full), 3),
        atol=1e-10,
    )
    # The same lock given as the (cos, sin) pair of the configuration.
    pair = Robot.from_urdf(
        example_urdf("kinova"), locked_joints={name: [np.cos(angle), np.sin(angle)]}
    )
    np.testing.assert_allclose(
        pair.gravity_torque(pair.configuration(angles)),
        locked.gravity_torque(locked.configuration(angles)),
        atol=1e-12,
    )


def test_locked_joint_wrong_size():
    """A locked position of the wrong size raises DimensionError."""
    with pytest.raises(DimensionError, match="joint2"):
        Robot.from_urdf(robots_dir() / "planar_2r.urdf", locked_joints={"joint2": [0.1, 0.2]})


# --------------------------------------------------------------------------- construction
def test_from_urdf_name_and_package_dirs():
    """from_urdf keeps the text and source, and package_dirs default to the file's folders."""
    path = robots_dir() / "planar_2r.urdf"
    robot = Robot.from_urdf(path, name="my arm")
    assert robot.name == "my arm"
    assert robot.source == path
    assert robot.urdf == path.read_text(encoding="utf-8")
    assert path.resolve().parent in robot.package_dirs


def test_robot_from_model_refuses_unsupported_joint():
    """A model with a translation joint raises UnsupportedJointError listing supported kinds."""
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelTranslation(), pin.SE3.Identity(), "slider3d")
    model.appendBodyToJoint(joint, pin.Inertia.Random(), pin.SE3.Identity())
    with pytest.raises(UnsupportedJointError, match="supported: revolute, continuous, prismatic"):
        Robot(model)


def test_robot_from_model_refuses_free_flyer():
    """A model whose root joint is a free flyer raises FloatingBaseError."""
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root")
    model.appendBodyToJoint(joint, pin.Inertia.Random(), pin.SE3.Identity())
    with pytest.raises(FloatingBaseError, match="root"):
        Robot(model)


def test_robot_from_model_without_joints():
    """A model without moving joints raises URDFError."""
    with pytest.raises(URDFError, match="no moving joint"):
        Robot(pin.Model())


def test_robot_from_model_refuses_negative_mass():
    """A body with a negative mass raises InertiaError."""
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "j")
    model.appendBodyToJoint(joint, pin.Inertia(-1.0, np.zeros(3), np.eye(3)), pin.SE3.Identity())
    with pytest.raises(InertiaError, match="negative"):
        Robot(model)


# --------------------------------------------------------------------------- payloads
def test_tip_point_mass_changes_lesson_theta(planar_2r):
    """A 0.5 kg point mass at planar_2r's tip changes θ by the README's Δθ (within 1e-5)."""
    loaded = planar_2r.with_payload(point_mass(0.5, "tip"))
    theta = lesson.parameter_map(planar_2r) @ planar_2r.standard_parameters().values
    theta_loaded = lesson.parameter_map(loaded) @ loaded.standard_parameters().values
    np.testing.assert_allclose(theta_loaded - theta, TIP_MASS_DELTA_THETA, rtol=0, atol=1e-5)
    assert loaded.total_mass() == pytest.approx(planar_2r.total_mass() + 0.5)


def test_tip_point_mass_closed_form(planar_2r, rng):
    """With the tip mass, Pinocchio's M, C, g equal the closed forms at θ + Δθ."""
    loaded = planar_2r.with_payload(point_mass(0.5, "tip"))
    l1, l2, g, mp = 1.5696, 1.5, 9.81, 0.5
    delta = mp * np.array([l1**2 + l2**2, l1 * l2, l2**2, l1 * g, l2 * g])
    theta = lesson.THETA_NOMINAL + delta
    for _ in range(5):
        q, qdot, _, _ = random_state(loaded, rng)
        M, C, gq = reference_dynamics(loaded.model, q, qdot)
        np.testing.assert_allclose(M, lesson.mass_matrix(q, theta), atol=1e-10)
        np.testing.assert_allclose(C, lesson.coriolis_matrix(q, qdot, theta), atol=1e-10)
        np.testing.assert_allclose(gq, lesson.gravity_vector(q, theta), atol=1e-10)


def test_with_payload_leaves_the_original_unchanged(planar_2r, rng):
    """with_payload returns a new robot; the original's parameters and dynamics do not change."""
    before = planar_2r.standard_parameters().values.copy()
    q, qdot, v, a = random_state(planar_2r, rng)
    Y_before = planar_2r.regressor(q, qdot, v, a)
    M_before = planar_2r.mass_matrix(q)
    loaded = planar_2r.with_payload(point_mass(2.0, "link2", [0.3, 0.0, 0.0]))
    assert loaded is not planar_2r
    assert loaded.model is not planar_2r.model
    np.testing.assert_array_equal(planar_2r.standard_parameters().values, before)
    np.testing.assert_array_equal(planar_2r.regressor(q, qdot, v, a), Y_before)
    np.testing.assert_array_equal(planar_2r.mass_matrix(q), M_before)
    assert not np.allclose(loaded.mass_matrix(q), M_before)
    assert loaded.name == planar_2r.name
    assert loaded.urdf == planar_2r.urdf


def test_payload_on_fixed_joint_frame_equals_child_link(planar_2r):
    """A payload at the fixed-joint frame 'tip_joint' equals one at the 'tip' link."""
    at_joint = planar_2r.with_payload(point_mass(0.5, "tip_joint"))
    at_link = planar_2r.with_payload(point_mass(0.5, "tip"))
    np.testing.assert_allclose(
        at_joint.standard_parameters().values, at_link.standard_parameters().values, atol=1e-15
    )


def test_payload_on_the_fixed_base_is_refused(planar_2r):
    """A payload on the fixed base link raises UnknownLinkError listing the moving links."""
    with pytest.raises(UnknownLinkError, match="link1") as info:
        planar_2r.with_payload(point_mass(1.0, "base"))
    assert "base" not in info.value.options


def test_frame_placement_of_tip(planar_2r):
    """The tip frame is on joint 2, 1.5 m along link2's x axis."""
    joint, placement = planar_2r.frame_placement("tip")
    assert joint == 2
    np.testing.assert_allclose(placement.translation, [1.5, 0.0, 0.0])
    np.testing.assert_allclose(placement.rotation, np.eye(3))


def test_end_link_is_the_end_of_the_serial_chain(
    panda: Robot, ur5: Robot, planar_2r: Robot
) -> None:
    """end_link: the Panda's hand (fingers locked or free, never a finger), UR5's wrist, 2R tip."""
    from pinadapt.model.robot import example_robot_data_share

    assert panda.end_link == "panda_hand"
    assert ur5.end_link == "wrist_3_link"
    assert planar_2r.end_link == "tip"
    urdf = (
        example_robot_data_share() / "example-robot-data/robots/panda_description/urdf/panda.urdf"
    )
    free = Robot.from_urdf(urdf)  # 9 DOF: the fingers are joints
    assert free.nv == 9
    assert free.body_names[-1] == "panda_rightfinger"
    assert free.end_link == "panda_hand"
