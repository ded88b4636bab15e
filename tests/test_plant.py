"""Plants: the Pinocchio arm and the lesson's closed form agree; payload schedules switch."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from _chains import random_state, reference_dynamics
from pinadapt import DimensionError, InvalidValueError, PayloadEvent, Robot, lesson, point_mass
from pinadapt.control.parameterization import BaseParameterization
from pinadapt.lesson.parameterization import LessonParameterization
from pinadapt.lesson.plant import LessonPlant
from pinadapt.simulation.plant import PinocchioPlant, Plant

Torque = Callable[[float, np.ndarray, np.ndarray], np.ndarray]


def _rk4(plant: Plant, torque: Torque, t_final: float, dt: float) -> np.ndarray:
    """States [q, q̇] at every step of classical RK4 on ``plant`` under ``torque(t, q, q̇)``."""
    q, qdot = np.zeros(plant.nq), np.zeros(plant.nv)
    states = [np.concatenate([q, qdot])]
    for k in range(round(t_final / dt)):
        t = k * dt

        def f(time: float, x: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            return v, plant.acceleration(time, x, v, torque(time, x, v))

        k1q, k1v = f(t, q, qdot)
        k2q, k2v = f(t + dt / 2, q + dt / 2 * k1q, qdot + dt / 2 * k1v)
        k3q, k3v = f(t + dt / 2, q + dt / 2 * k2q, qdot + dt / 2 * k2v)
        k4q, k4v = f(t + dt, q + dt * k3q, qdot + dt * k3v)
        q = q + dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
        qdot = qdot + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        states.append(np.concatenate([q, qdot]))
    return np.array(states)


def _torque(t: float, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
    """A fixed torque law: synthetic sines plus a PD pull towards the lesson's trajectory."""
    q_d, qdot_d, _ = lesson.desired_trajectory(t)
    feed = np.array([25.0 + 8.0 * np.sin(1.3 * t), 6.0 * np.cos(0.9 * t) + 3.0])
    return feed + 60.0 * (q_d - q) + 10.0 * (qdot_d - qdot)


def test_pinocchio_and_lesson_plants_agree(planar_2r: Robot) -> None:
    """The same torque law drives the URDF arm and the closed form to the same states (1e-9)."""
    pinocchio = PinocchioPlant(planar_2r)
    closed = LessonPlant(lesson.THETA_NOMINAL, steps=())
    a = _rk4(pinocchio, _torque, 3.0, 1e-3)
    b = _rk4(closed, _torque, 3.0, 1e-3)
    assert np.ptp(a[:, 0]) > 0.5  # the arm really moves
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)


def test_open_loop_torque_agrees(planar_2r: Robot) -> None:
    """A purely time-dependent torque sequence gives the same states on both plants."""

    def torque(t: float, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        return np.array([20.0 + 5.0 * np.sin(3.0 * t), 4.0 * np.cos(2.0 * t) + 2.0])

    a = _rk4(PinocchioPlant(planar_2r), torque, 1.0, 1e-3)
    b = _rk4(LessonPlant(steps=()), torque, 1.0, 1e-3)
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)


def test_accelerations_and_mass_matrices_agree(planar_2r: Robot, rng: np.random.Generator) -> None:
    """At random states, ABA and the closed form give the same q̈ and M."""
    pinocchio = PinocchioPlant(planar_2r)
    closed = LessonPlant(steps=())
    for _ in range(20):
        q, qdot, _, tau = random_state(planar_2r, rng)
        tau = 20.0 * tau
        np.testing.assert_allclose(
            pinocchio.acceleration(0.0, q, qdot, tau),
            closed.acceleration(0.0, q, qdot, tau),
            rtol=1e-11,
            atol=1e-10,
        )
        np.testing.assert_allclose(
            pinocchio.mass_matrix(0.0, q), closed.mass_matrix(0.0, q), atol=1e-12
        )


def test_acceleration_solves_the_dynamics(panda: Robot, rng: np.random.Generator) -> None:
    """PinocchioPlant's q̈ satisfies M q̈ + C q̇ + g + D q̇ = τ (the URDF's damping D)."""
    plant = PinocchioPlant(panda)
    np.testing.assert_allclose(plant.damping, 0.003)  # the URDF's <dynamics damping>
    q, qdot, _, tau = random_state(panda, rng)
    qddot = plant.acceleration(0.0, q, qdot, tau)
    M, C, g = reference_dynamics(panda.model, q, qdot)
    np.testing.assert_allclose(M @ qddot + C @ qdot + g + 0.003 * qdot, tau, atol=1e-9)
    undamped = PinocchioPlant(panda, damping=0.0).acceleration(0.0, q, qdot, tau)
    np.testing.assert_allclose(M @ undamped + C @ qdot + g, tau, atol=1e-9)


def test_payload_switches_at_its_time(planar_2r: Robot) -> None:
    """Payload events take effect for t >= their time, in time order whatever the input order."""
    late = PayloadEvent(2.0, point_mass(0.3, "link2"))
    early = PayloadEvent(1.0, point_mass(0.5, "tip"))
    plant = PinocchioPlant(planar_2r, [late, early])
    assert plant.event_times == (1.0, 2.0)
    assert plant.robot_at(0.999) is planar_2r
    assert plant.robot_at(1.0) is not planar_2r
    assert plant.robot_at(1.0) is plant.robot_at(1.999)
    assert plant.robot_at(2.0) is not plant.robot_at(1.0)
    masses = [plant.robot_at(t).total_mass() for t in (0.0, 1.0, 2.0)]
    np.testing.assert_allclose(np.diff(masses), [0.5, 0.3], atol=1e-12)
    q, qdot, tau = np.array([0.2, 0.4]), np.array([0.1, -0.3]), np.array([10.0, 3.0])
    assert not np.allclose(
        plant.acceleration(0.5, q, qdot, tau), plant.acceleration(1.5, q, qdot, tau)
    )
    assert not np.allclose(plant.mass_matrix(0.5, q), plant.mass_matrix(1.5, q))
    np.testing.assert_allclose(
        plant.acceleration(1.5, q, qdot, tau), plant.robot_at(1.5).forward_dynamics(q, qdot, tau)
    )


def test_physical_payload_in_lesson_coordinates(planar_2r: Robot) -> None:
    """0.5 kg at the URDF arm's tip changes θ by [2.35682, 1.1772, 1.125, 7.69889, 7.3575]."""
    plant = PinocchioPlant(planar_2r, [PayloadEvent(3.0, point_mass(0.5, "tip"))])
    closed = LessonParameterization()
    before = plant.true_parameters(2.9, closed)
    after = plant.true_parameters(3.0, closed)
    assert before is not None
    assert after is not None
    np.testing.assert_allclose(before, lesson.THETA_NOMINAL, atol=1e-12)
    np.testing.assert_allclose(
        after - before, [2.35682, 1.17720, 1.12500, 7.69889, 7.35750], atol=1e-5
    )


def test_true_parameters_cached_or_none(panda: Robot) -> None:
    """true_parameters is cached per robot segment, and None where it cannot be expressed."""
    plant = PinocchioPlant(panda)
    base = BaseParameterization(panda)
    first = plant.true_parameters(0.0, base)
    assert first is not None
    assert plant.true_parameters(5.0, base) is first
    np.testing.assert_allclose(first, base.true_parameters(panda))
    from pinadapt.simulation.plant import TruthWarning

    with pytest.warns(TruthWarning, match="2-joint arm"):
        assert plant.true_parameters(0.0, LessonParameterization()) is None


def test_lesson_plant_schedule() -> None:
    """LessonPlant's θ(t) is nominal before the step and nominal + step from its time on."""
    plant = LessonPlant()
    assert plant.event_times == (lesson.PAYLOAD_TIME,)
    np.testing.assert_array_equal(plant.theta_at(2.999), lesson.THETA_NOMINAL)
    np.testing.assert_array_equal(plant.theta_at(3.0), lesson.THETA_NOMINAL + lesson.THETA_STEP)
    for t in (0.0, 2.5, 3.0, 7.0):
        np.testing.assert_array_equal(plant.theta_at(t), lesson.true_parameters(t))
    steps = LessonPlant([1.0, 1.0, 1.0, 1.0, 1.0], steps=((2.0, np.ones(5)), (1.0, np.ones(5))))
    assert steps.event_times == (1.0, 2.0)
    np.testing.assert_array_equal(steps.theta_at(1.5), 2.0 * np.ones(5))
    np.testing.assert_array_equal(steps.theta_at(2.5), 3.0 * np.ones(5))
    assert LessonPlant(steps=()).event_times == ()


def test_lesson_plant_true_parameters_and_state_maps(planar_2r: Robot) -> None:
    """LessonPlant reports θ only to the lesson's parameterisation; its configuration is q."""
    plant = LessonPlant()
    np.testing.assert_array_equal(
        plant.true_parameters(4.0, LessonParameterization()),
        lesson.THETA_NOMINAL + lesson.THETA_STEP,
    )
    assert plant.true_parameters(0.0, BaseParameterization(planar_2r)) is None
    q = np.array([0.3, -4.0])
    np.testing.assert_array_equal(
        plant.integrate(q, np.array([0.1, 0.2])), q + np.array([0.1, 0.2])
    )
    np.testing.assert_array_equal(plant.angles(q), q)


def test_lesson_plant_rejects_bad_input() -> None:
    """Wrongly sized θ or steps, and non-finite step times, are rejected."""
    with pytest.raises(DimensionError):
        LessonPlant([1.0, 2.0])
    with pytest.raises(DimensionError):
        LessonPlant(steps=((1.0, [1.0, 2.0]),))
    with pytest.raises(InvalidValueError):
        LessonPlant(steps=((np.nan, np.zeros(5)),))


def test_continuous_joints_stay_on_the_circle(kinova: Robot) -> None:
    """`integrate` keeps continuous joints' (cos, sin) at unit norm; angles inverts it."""
    plant = PinocchioPlant(kinova)
    angles = np.array([3.0, 2.0, 2.5, -3.1, 3.0, 1.0])
    q = kinova.configuration(angles)
    np.testing.assert_allclose(plant.angles(q), angles, atol=1e-12)
    for _ in range(50):
        q = plant.integrate(q, np.full(kinova.nv, 0.37))
    for joint in kinova.joints:
        if joint.kind == "continuous":
            assert np.hypot(*q[joint.idx_q : joint.idx_q + 2]) == pytest.approx(1.0, abs=1e-12)
    assert isinstance(plant, Plant)
    assert isinstance(LessonPlant(), Plant)


class _NoTruth:
    """A parameterisation without true_parameters (the base one, minus that method)."""

    def __init__(self, robot: Robot) -> None:
        from pinadapt import BaseParameterization

        self._inner = BaseParameterization(robot)
        self.names, self.nq, self.nv = self._inner.names, robot.nq, robot.nv

    def __call__(self, q: np.ndarray, qdot: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        return self._inner(q, qdot, v, a)


class _BrokenTruth(_NoTruth):
    """A parameterisation whose true_parameters raises."""

    def true_parameters(self, robot: Robot) -> np.ndarray:
        raise RuntimeError("not for this arm")


@pytest.mark.parametrize("cls", [_NoTruth, _BrokenTruth])
def test_missing_or_failing_truth_warns_and_logs_none(planar_2r: Robot, cls: type) -> None:
    """A parameterisation that cannot give θ_true warns once, naming it; θ_true and V stay NaN."""
    from pinadapt import SlotineLi, SumOfSines, simulate
    from pinadapt.simulation.plant import TruthWarning

    param = cls(planar_2r)
    controller = SlotineLi(param, Lambda=5.0, K_D=20.0, Gamma=1.0)
    trajectory = SumOfSines.exciting(np.zeros(2), np.full(2, 0.3), base_frequency=1.0)
    with pytest.warns(TruthWarning, match=cls.__name__) as caught:
        result = simulate(
            PinocchioPlant(planar_2r),
            controller,
            trajectory,
            theta_hat0=np.zeros(len(param.names)),
            t_final=0.05,
            dt=1e-3,
        )
    assert len([w for w in caught if w.category is TruthWarning]) == 1
    assert np.all(np.isnan(result.theta_true))
    assert np.all(np.isnan(result.lyapunov))
    assert result.summary.theta_true_final is None


def test_object_without_a_regressor_is_refused() -> None:
    """SlotineLi refuses an object that is not a parameterisation, listing what it lacks."""
    from pinadapt import InvalidValueError, SlotineLi

    with pytest.raises(InvalidValueError, match="__call__"):
        SlotineLi(object(), Lambda=1.0, K_D=1.0, Gamma=1.0)  # type: ignore[arg-type]


def test_pinocchio_plant_names_the_wrong_argument(planar_2r: Robot) -> None:
    """A wrongly sized q, q̇ or τ to `acceleration` raises DimensionError with its own shape."""
    plant = PinocchioPlant(planar_2r, [PayloadEvent(1.0, point_mass(1.0, "tip"))])
    good = np.zeros(2)
    for t in (0.0, 2.0):  # before and after the payload
        with pytest.raises(DimensionError) as info:
            plant.acceleration(t, np.zeros(3), good, good)
        assert (info.value.name, info.value.actual) == ("q", (3,))
        for bad in ((good, np.zeros(1)), (np.zeros(4), good)):
            with pytest.raises(DimensionError) as info:
                plant.acceleration(t, good, *bad)
            assert info.value.actual in {(1,), (4,)}


def test_pinocchio_plant_sorts_its_events(planar_2r: Robot) -> None:
    """Payload events given out of order are kept sorted by time, with their times listed."""
    late = PayloadEvent(2.0, point_mass(0.5, "tip"))
    early = PayloadEvent(1.0, point_mass(1.0, "tip"))
    plant = PinocchioPlant(planar_2r, [late, early])
    assert plant.events == (early, late)
    assert plant.event_times == (1.0, 2.0)
    assert plant.robot_at(1.5).total_mass() == pytest.approx(planar_2r.total_mass() + 1.0)


# --------------------------------------------------------------------------- armature, damping
def test_armature_and_damping_are_the_true_arm(arm3: Robot, rng: np.random.Generator) -> None:
    """q̈ solves (M + diag(a)) q̈ + C q̇ + g + D q̇ = τ; M and the energy include the armature."""
    plant = PinocchioPlant(arm3)
    np.testing.assert_allclose(plant.armature, [0.1, 0.1, 0.02])
    np.testing.assert_allclose(plant.damping, [1.5, 1.5, 0.5])
    rigid = arm3.model.copy()
    rigid.armature[:] = 0.0
    for _ in range(5):
        q, qdot, _, tau = random_state(arm3, rng)
        M, C, g = reference_dynamics(rigid, q, qdot)
        M_true = M + np.diag(arm3.armature)
        qddot = plant.acceleration(0.0, q, qdot, tau)
        np.testing.assert_allclose(M_true @ qddot + C @ qdot + g + arm3.damping * qdot, tau,
                                   atol=1e-10)  # fmt: skip
        np.testing.assert_allclose(plant.mass_matrix(0.0, q), M_true, atol=1e-12)
        energy = 0.5 * qdot @ M_true @ qdot
        assert plant.kinetic_energy(0.0, q, qdot) == pytest.approx(energy, rel=1e-12)


def test_friction_truth_is_the_plants_damping(arm3: Robot) -> None:
    """A friction parameterisation's true viscous friction is the plant's damping."""
    from pinadapt import FrictionParameterization

    param = FrictionParameterization(BaseParameterization(arm3))
    truth = PinocchioPlant(arm3).true_parameters(0.0, param)
    assert truth is not None
    np.testing.assert_allclose(truth[-6:], [1.5, 1.5, 0.5, 0.0, 0.0, 0.0])
    other = PinocchioPlant(arm3, damping=[0.0, 2.0, 0.0]).true_parameters(0.0, param)
    assert other is not None
    np.testing.assert_allclose(other[-6:-3], [0.0, 2.0, 0.0])
    with pytest.raises(InvalidValueError, match="damping"):
        PinocchioPlant(arm3, damping=-1.0)


def test_no_truth_for_a_plant_with_other_bodies(arm3: Robot, panda: Robot) -> None:
    """θ_true is unknown (None, one TruthWarning) when the plant's bodies are not the model's."""
    from pinadapt import TruthWarning

    moved = Robot.from_mjcf(_arm3_file(), locked_joints=["j3"])
    model = Robot.from_mjcf(_arm3_file(), locked_joints=["j2"])
    with pytest.warns(TruthWarning, match="bodies are not the model's"):
        truth = PinocchioPlant(moved).true_parameters(0.0, BaseParameterization(model))
    assert truth is None
    same = PinocchioPlant(arm3.with_payload(point_mass(1.0, "tool")))
    assert same.true_parameters(0.0, BaseParameterization(arm3)) is not None


def _arm3_file():
    from conftest import ARM3_MJCF

    return ARM3_MJCF
