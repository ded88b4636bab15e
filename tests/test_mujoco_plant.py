"""MuJoCo as the plant: the two engines agree on every arm; payloads, meshes, limits, bad input."""

from __future__ import annotations

import sys
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from _chains import random_state
from conftest import ARM3_MJCF, REPO
from pinadapt import (
    BaseParameterization,
    FloatingBaseError,
    InvalidValueError,
    MissingDependencyError,
    PayloadEvent,
    PinocchioPlant,
    Robot,
    TruthWarning,
    point_mass,
)
from pinadapt.exceptions import MJCFError
from pinadapt.simulation.mujoco_model import MujocoWarning
from pinadapt.simulation.mujoco_plant import MujocoPlant

PANDA_PLANT = REPO / "robots" / "panda_plant.xml"
DT = 1e-3


@pytest.fixture(scope="module")
def mujoco():
    """The mujoco module (tests that need it skip without it)."""
    return pytest.importorskip("mujoco")


@pytest.fixture(scope="module")
def panda_plant(mujoco) -> MujocoPlant:
    """MuJoCo's plant of robots/panda_plant.xml (armature 0.1, damping 1, other inertials)."""
    return MujocoPlant.from_file(PANDA_PLANT)


def _nle(robot: Robot, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
    return np.array(pin.nonLinearEffects(robot.model, robot.model.createData(), q, qdot))


def _assert_same_dynamics(plant: MujocoPlant, robot: Robot, rng: np.random.Generator) -> None:
    """M(q) and the bias forces of MuJoCo and Pinocchio at random states, to 1e-9."""
    for _ in range(5):
        q, qdot, _, _ = random_state(robot, rng)
        np.testing.assert_allclose(plant.mass_matrix(0.0, q), robot.mass_matrix(q), atol=1e-9)
        np.testing.assert_allclose(plant.bias(q, qdot), _nle(robot, q, qdot), atol=1e-9)


# --------------------------------------------------------------------------- agreement
def test_every_example_arm_agrees(mujoco, example_robot: Robot, rng: np.random.Generator) -> None:
    """From the same URDF (no armature), MuJoCo's M(q) and bias forces are Pinocchio's to 1e-9."""
    assert not np.any(example_robot.armature)
    plant = MujocoPlant(example_robot, meshes=False, joint_limits=False)
    _assert_same_dynamics(plant, example_robot, rng)
    np.testing.assert_array_equal(plant.damping, example_robot.damping)  # the URDF's
    if not np.any(plant.friction_loss):  # then MuJoCo's q̈ is the Pinocchio plant's
        q, qdot, _, tau = random_state(example_robot, rng)
        reference = PinocchioPlant(example_robot).acceleration(0.0, q, qdot, 10.0 * tau)
        np.testing.assert_allclose(
            plant.acceleration(0.0, q, qdot, 10.0 * tau), reference, rtol=1e-9, atol=1e-9
        )


def test_mjcf_with_armature_damping_and_a_posed_root(
    mujoco, arm3: Robot, panda_plant: MujocoPlant, rng: np.random.Generator
) -> None:
    """With armature and damping in both (MJCF), M, the bias and q̈ still agree."""
    _assert_same_dynamics(MujocoPlant(arm3), arm3, rng)  # its root body is turned: gravity too
    robot = panda_plant.robot
    np.testing.assert_array_equal(panda_plant.armature, 0.1)
    np.testing.assert_array_equal(panda_plant.damping, 1.0)
    _assert_same_dynamics(panda_plant, robot, rng)
    reference = PinocchioPlant(robot)
    free = MujocoPlant(robot, joint_limits=False)  # random states leave the joints' ranges
    for _ in range(3):
        q, qdot, _, tau = random_state(robot, rng)
        tau = 10.0 * tau
        np.testing.assert_allclose(
            free.acceleration(0.0, q, qdot, tau),
            reference.acceleration(0.0, q, qdot, tau),
            atol=1e-9,
        )
        assert panda_plant.kinetic_energy(0.0, q, qdot) == pytest.approx(
            reference.kinetic_energy(0.0, q, qdot), rel=1e-12
        )


Law = Callable[[float, np.ndarray, np.ndarray], np.ndarray]


def _pd_gravity(robot: Robot, q0: np.ndarray) -> Law:
    """PD around a slow sine plus the model's gravity: a simple closed loop."""
    data = robot.model.createData()

    def law(t: float, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        q_d = q0 + 0.3 * np.sin(np.pi * t) * np.array([1.0, 0.5, -1.0, 0.8, 1.0, -0.6, 1.0])
        gravity = pin.computeGeneralizedGravity(robot.model, data, q)
        return np.asarray(gravity + 100.0 * (q_d - q) - 10.0 * qdot)

    return law


def _rk4(plant: PinocchioPlant, t: float, q, qdot, tau) -> tuple[np.ndarray, np.ndarray]:
    """One classical RK4 step of ``plant`` under a held torque (the loop's, on the manifold)."""

    def f(time: float, x: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return v, plant.acceleration(time, x, v, tau)

    move = plant.integrate
    k1 = f(t, q, qdot)
    k2 = f(t + DT / 2, move(q, DT / 2 * k1[0]), qdot + DT / 2 * k1[1])
    k3 = f(t + DT / 2, move(q, DT / 2 * k2[0]), qdot + DT / 2 * k2[1])
    k4 = f(t + DT, move(q, DT * k3[0]), qdot + DT * k3[1])
    return (
        move(q, DT / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])),
        qdot + DT / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]),
    )


def _closed_loops(
    mujoco_plant: MujocoPlant, pinocchio_plants: Callable[[float], PinocchioPlant], seconds: float
) -> tuple[float, float]:
    """Largest |q_MuJoCo - q_Pinocchio| over the run, and the motion's range [rad]."""
    robot = mujoco_plant.robot
    q0 = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.7])
    law = _pd_gravity(robot, q0)
    qa, va, qb, vb = q0.copy(), np.zeros(7), q0.copy(), np.zeros(7)
    worst, lowest, highest = 0.0, q0.copy(), q0.copy()
    for k in range(round(seconds / DT)):
        t = k * DT
        qa, va = _rk4(pinocchio_plants(t), t, qa, va, law(t, qa, va))
        qb, vb = mujoco_plant.step(t, qb, vb, law(t, qb, vb), DT)
        worst = max(worst, float(np.max(np.abs(qa - qb))))
        lowest, highest = np.minimum(lowest, qa), np.maximum(highest, qa)
    return worst, float(np.max(highest - lowest))


@pytest.mark.parametrize("source", ["urdf", "mjcf"])
def test_two_second_closed_loop_panda_agrees(mujoco, panda: Robot, panda_plant, source) -> None:
    """PD + gravity at 1 kHz for 2 s: MuJoCo's RK4 and the Pinocchio RK4 plant agree to 1e-6 rad."""
    plant = MujocoPlant(panda) if source == "urdf" else panda_plant
    reference = PinocchioPlant(plant.robot)
    worst, motion = _closed_loops(plant, lambda t: reference, 2.0)
    assert motion > 0.3  # the arm really moves
    assert worst < 1e-6


def test_euler_is_first_order(mujoco, panda_plant: MujocoPlant) -> None:
    """MuJoCo's (semi-implicit) Euler departs from RK4 by O(dt); unknown integrators are refused."""
    euler = MujocoPlant.from_file(PANDA_PLANT, integrator="euler")
    reference = PinocchioPlant(panda_plant.robot)
    worst, _ = _closed_loops(euler, lambda t: reference, 0.5)
    assert 1e-6 < worst < 1e-2
    with pytest.raises(InvalidValueError, match="rk4, euler, implicit, implicitfast"):
        MujocoPlant.from_file(PANDA_PLANT, integrator="verlet")


# --------------------------------------------------------------------------- payloads
def test_payload_is_the_robots_with_payload(mujoco, arm3: Robot, rng) -> None:
    """After its time the body's mass, COM and inertia about it are Robot.with_payload's."""
    payload = point_mass(0.8, "tool", (0.02, -0.03, 0.05))
    plant = MujocoPlant(arm3, [PayloadEvent(0.5, payload)])
    carrying = arm3.with_payload(payload)
    _assert_same_dynamics(plant, arm3, rng)  # before (t = 0)
    q, qdot, _, _ = random_state(arm3, rng)
    np.testing.assert_allclose(plant.mass_matrix(0.7, q), carrying.mass_matrix(q), atol=1e-12)
    np.testing.assert_allclose(plant.bias(q, qdot, 0.7), _nle(carrying, q, qdot), atol=1e-12)
    body = plant.model.body("link3").id  # the tool site's body, which is joint j3's only
    inertia = pin.Inertia(
        float(plant.model.body_mass[body]),
        plant.model.body_ipos[body].copy(),
        _tensor(plant.model.body_iquat[body], plant.model.body_inertia[body]),
    )
    expected = carrying.model.inertias[3]
    np.testing.assert_allclose(
        inertia.toDynamicParameters(), expected.toDynamicParameters(), atol=1e-12
    )
    np.testing.assert_allclose(plant.mass_matrix(0.2, q), arm3.mass_matrix(q), atol=1e-12)  # back
    assert plant.event_times == (0.5,)
    assert plant.robot_at(0.7).total_mass() == pytest.approx(arm3.total_mass() + 0.8)


def _tensor(quat: np.ndarray, moments: np.ndarray) -> np.ndarray:
    rotation = pin.Quaternion(*quat).normalized().toRotationMatrix()  # (w, x, y, z)
    return rotation @ np.diag(moments) @ rotation.T


def test_closed_loop_through_a_payload_event(mujoco, panda: Robot) -> None:
    """A 1 kg payload at 0.5 s: MuJoCo equals a Pinocchio plant switched at the same step."""
    event = PayloadEvent(0.5, point_mass(1.0, "panda_hand", (0.0, 0.02, 0.1)))
    plant = MujocoPlant(panda, [event])
    before, after = PinocchioPlant(panda), PinocchioPlant(panda.with_payload(event.payload))
    worst, _ = _closed_loops(plant, lambda t: after if t >= 0.5 else before, 1.0)
    assert worst < 1e-9


# --------------------------------------------------------------------------- the file
def test_position_servos_become_motors_with_the_files_limits(mujoco, panda_plant) -> None:
    """The MJCF's position actuators are replaced: ctrl is the torque; forcerange the limits."""
    np.testing.assert_array_equal(panda_plant.torque_limits, [87.0] * 4 + [12.0] * 3)
    assert panda_plant.model.nu == 7
    q, qdot = np.zeros(7), np.zeros(7)
    tau = np.array([100.0, -90.0, 50.0, 1.0, 20.0, -30.0, 5.0])  # beyond the limits: applied
    panda_plant.acceleration(0.0, q, qdot, tau)
    np.testing.assert_allclose(panda_plant.data.qfrc_actuator, tau)
    assert panda_plant.model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert panda_plant.model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    with_contacts = MujocoPlant(panda_plant.robot, contacts=True)
    assert not with_contacts.model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT


def test_urdf_effort_limits_and_continuous_joints(mujoco, kinova: Robot, rng) -> None:
    """A URDF's effort limits; continuous joints are (cos, sin) for Pinocchio, angles for MuJoCo."""
    with pytest.warns(MujocoWarning, match="11 mesh"):  # its collision meshes are .dae
        plant = MujocoPlant(kinova, joint_limits=False)  # random states leave the ranges
    np.testing.assert_array_equal(plant.torque_limits, [40.0, 80.0, 40.0, 20.0, 20.0, 20.0])
    q, qdot, _, tau = random_state(kinova, rng)
    q_next, qdot_next = plant.step(0.0, q, qdot, tau, DT)
    assert q_next.shape == (kinova.nq,)
    expected = _rk4(PinocchioPlant(kinova), 0.0, q, qdot, tau)
    np.testing.assert_allclose(kinova.difference(expected[0], q_next), 0.0, atol=1e-12)
    np.testing.assert_allclose(qdot_next, expected[1], atol=1e-10)


def test_free_and_ball_joints_are_refused(mujoco, tmp_path: Path) -> None:
    """An MJCF with a free or a ball joint is refused, naming the joint."""
    for joint, name in (
        ('<freejoint name="drift"/>', "drift"),
        ('<joint name="wrist" type="ball"/>', "wrist"),
    ):
        path = tmp_path / f"{name}.xml"
        path.write_text(ARM3_MJCF.read_text().replace('<joint name="j1"/>', joint))
        with pytest.raises(FloatingBaseError, match=f"joint '{name}' is a"):
            MujocoPlant.from_file(path)


def _mesh_arm(folder: Path) -> Path:
    """arm3 with two mesh geoms whose files do not exist."""
    text = ARM3_MJCF.read_text()
    text = text.replace(
        "<worldbody>",
        '<asset><mesh name="shell" file="missing/shell.stl"/>'
        '<mesh name="cover" file="cover.dae"/></asset><worldbody>',
    )
    text = text.replace(
        '<joint name="j1"/>',
        '<joint name="j1"/><geom type="mesh" mesh="shell"/>'
        '<geom type="mesh" mesh="cover"/><geom type="sphere" size="0.05"/>',
    )
    path = folder / "meshes.xml"
    path.write_text(text)
    return path


def test_missing_meshes_give_one_notice(mujoco, tmp_path: Path, arm3: Robot, rng) -> None:
    """Meshes MuJoCo cannot read are left out with one warning; the dynamics are unchanged."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        plant = MujocoPlant.from_file(_mesh_arm(tmp_path))
    notices = [w for w in caught if issubclass(w.category, MujocoWarning)]
    assert len(notices) == 1
    assert "2 mesh(es) MuJoCo cannot read" in str(notices[0].message)
    assert plant.dropped_meshes == ("shell", "cover")
    assert plant.model.ngeom == 1
    _assert_same_dynamics(plant, arm3, rng)


def test_unresolved_package_paths_in_a_urdf(mujoco, tmp_path: Path, planar_2r: Robot) -> None:
    """A URDF mesh under package:// that resolves nowhere, and a .dae: one notice for both."""
    text = planar_2r.urdf.replace(  # type: ignore[union-attr]
        "</link>",
        '<collision><geometry><mesh filename="package://nowhere/a.stl"/></geometry></collision>'
        '<collision><geometry><mesh filename="b.dae"/></geometry></collision></link>',
        1,
    )
    (tmp_path / "b.dae").write_text("")
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    with pytest.warns(MujocoWarning) as caught:
        plant = MujocoPlant(Robot.from_urdf(path, package_dirs=[tmp_path]))
    assert len(caught) == 1
    assert plant.dropped_meshes == ("package://nowhere/a.stl", "b.dae")


def test_mujoco_missing_names_the_extra(monkeypatch: pytest.MonkeyPatch, planar_2r) -> None:
    """Without mujoco the plant says which extra installs it."""
    monkeypatch.setitem(sys.modules, "mujoco", None)  # `import mujoco` raises ImportError
    with pytest.raises(MissingDependencyError, match=r"pip install 'pinadapt\[mujoco\]'"):
        MujocoPlant(planar_2r)


def test_a_file_mujoco_reads_otherwise_is_refused(mujoco, tmp_path: Path) -> None:
    """A body whose inertia Pinocchio takes from its geometry: MuJoCo's differs, refused."""
    text = ARM3_MJCF.read_text()
    start = text.index('<inertial pos="0.05 0 0"')
    end = text.index("/>", start) + 2
    path = tmp_path / "geometric.xml"
    path.write_text(
        text[:start] + '<geom type="box" size="0.05 0.02 0.02" mass="0.5"/>' + text[end:]
    )
    with pytest.raises(
        MJCFError,
        match=r"mass and inertia of moving bodies.*'link3'.*"
        r"from <inertial> only, never from geometry",
    ) as raised:
        MujocoPlant.from_file(path)
    assert "\n" not in str(raised.value)


def test_locked_joints_away_from_their_reference_are_refused(mujoco, panda: Robot) -> None:
    """The MuJoCo plant locks a joint at its reference position only."""
    MujocoPlant(panda)  # the fingers, locked at 0
    locked = Robot.from_example("panda", locked_joints={"panda_joint7": 0.5})
    with pytest.raises(InvalidValueError, match="'panda_joint7' at its reference position 0"):
        MujocoPlant(locked)


# --------------------------------------------------------------------------- the loop's use
def test_true_parameters_in_the_models_basis(mujoco, panda: Robot, panda_plant) -> None:
    """The plant Panda's θ_true in the URDF model's base parameters; unknown for other bodies."""
    base = BaseParameterization(panda)
    truth = panda_plant.true_parameters(0.0, base)
    np.testing.assert_allclose(truth, base.true_parameters(panda_plant.robot))
    assert not np.allclose(truth, base.true_parameters(panda), rtol=0.05)
    with pytest.warns(TruthWarning):
        assert (
            panda_plant.true_parameters(0.0, BaseParameterization(Robot.from_example("ur5")))
            is None
        )


def test_divergence_is_reported_as_nan(
    mujoco, panda_plant: MujocoPlant, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A state MuJoCo would reset comes back as NaN, for the loop's divergence check."""
    monkeypatch.chdir(tmp_path)  # MuJoCo logs its warning to MUJOCO_LOG.TXT here
    q, qdot = panda_plant.step(0.0, np.zeros(7), np.zeros(7), np.full(7, 1e14), DT)
    assert np.all(np.isnan(q))
    assert np.all(np.isnan(qdot))
    q, _ = panda_plant.step(0.0, np.zeros(7), np.zeros(7), np.zeros(7), 5e-4)  # fine again
    assert np.all(np.isfinite(q))
    assert panda_plant.model.opt.timestep == 5e-4
    assert (tmp_path / "MUJOCO_LOG.TXT").is_file()


def test_the_loop_runs_on_its_accelerations(mujoco, panda: Robot) -> None:
    """simulate() with MuJoCo's q̈ in its own RK4 (no step): the Pinocchio plant's run to 1e-9."""
    import dataclasses

    from pinadapt import PinocchioPlant, Plant, arm_experiment

    ex = arm_experiment(panda, t_final=0.3, trajectory="sines", payload=1.0)
    plant = MujocoPlant(panda, ex.plant.events, meshes=False)
    assert isinstance(plant, Plant)
    damped = PinocchioPlant(panda, ex.plant.events)  # the URDF's damping, as MuJoCo applies it
    reference = dataclasses.replace(ex, plant=damped).run()
    result = dataclasses.replace(ex, plant=plant).run(backend="auto")
    assert result.summary.backend == "python"
    assert "MujocoPlant has no compiled form" in str(result.summary.backend_reason)
    np.testing.assert_allclose(result.q, reference.q, atol=1e-9)
    np.testing.assert_allclose(result.lyapunov, reference.lyapunov, rtol=1e-9)


def test_friction_wrapper_does_not_pass_step_on(mujoco, panda_plant: MujocoPlant) -> None:
    """FrictionPlant(MujocoPlant) has no step: MuJoCo's would leave its friction out."""
    from pinadapt import FrictionPlant

    wrapped = FrictionPlant(panda_plant, 0.5, 0.2)
    assert not hasattr(wrapped, "step")
    assert wrapped.robot is panda_plant.robot  # the rest is passed on


def test_a_robot_without_its_file_is_refused(mujoco, panda: Robot) -> None:
    """MuJoCo needs the file the arm came from."""
    with pytest.raises(InvalidValueError, match="has no URDF or MJCF text"):
        MujocoPlant(Robot(panda.model))
