"""The linearised loop's maps and gain margins, against independent forms and real runs."""

from __future__ import annotations

import numpy as np
import pytest

from pinadapt import Robot
from pinadapt.control.adaptation import NoAdaptation
from pinadapt.control.controller import SlotineLi
from pinadapt.control.digital import Sampling
from pinadapt.control.parameterization import BaseParameterization
from pinadapt.control.stability import (
    GAIN_MARGIN,
    check_loop,
    continuous_matrix,
    describe_loop,
    fastest_rate,
    gain_margin,
    spectral_radius,
    step_matrix,
)
from pinadapt.control.trajectory import ConstantPosture, SumOfSines
from pinadapt.exceptions import DivergenceError
from pinadapt.simulation.loop import RunOptions, simulate
from pinadapt.simulation.plant import PinocchioPlant
from pinadapt.simulation.sensors import Sensors

M2 = np.array([[2.0, 0.3], [0.3, 0.5]])
K2 = np.array([[40.0, 5.0], [5.0, 12.0]])
L2 = np.diag([10.0, 6.0])


def test_sampled_map_without_filter_is_the_zoh_state_feedback() -> None:
    """Measured velocity, no delay: the (e, ė) block is the ZOH double integrator under feedback."""
    h = 2e-3
    A = step_matrix(M2, K2, L2, dt=1e-3, sampling=Sampling(1.0 / h))
    n = 2
    M_inv = np.linalg.inv(M2)
    F = np.hstack((K2 @ L2, M2 @ L2 + K2))  # u = -F (e, ė)
    plant = np.block([[np.eye(n), h * np.eye(n)], [np.zeros((n, n)), np.eye(n)]])
    B = np.vstack((0.5 * h * h * M_inv, h * M_inv))
    expected = plant - B @ F
    state = np.r_[0 : 2 * n]
    np.testing.assert_allclose(A[np.ix_(state, state)], expected, rtol=1e-12, atol=1e-15)
    # the other states (previous sample, filter, held torque) do not feed back without them
    assert spectral_radius(A) == pytest.approx(spectral_radius(expected), rel=1e-9)


def test_continuous_map_is_one_rk4_step() -> None:
    """The continuous loop's map equals four RK4 stages of ẋ = A x applied to a state."""
    dt = 1e-2
    A = continuous_matrix(M2, K2, L2)
    x = np.array([0.1, -0.2, 0.3, 0.05])
    k1 = A @ x
    k2 = A @ (x + 0.5 * dt * k1)
    k3 = A @ (x + 0.5 * dt * k2)
    k4 = A @ (x + dt * k3)
    rk4 = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    np.testing.assert_allclose(step_matrix(M2, K2, L2, dt=dt) @ x, rk4, rtol=1e-13)
    # ë = M⁻¹u with u = -(M Λ + K_D) ė - K_D Λ e
    np.testing.assert_allclose(
        A[2:], -np.linalg.solve(M2, np.hstack((K2 @ L2, M2 @ L2 + K2))), rtol=1e-13
    )


def test_rk4_margin_is_its_stability_limit_on_the_real_axis() -> None:
    """One fast mode κ ≫ λ: RK4 is stable up to h·g·κ ≈ 2.785, the known real-axis limit."""
    one = np.eye(1)
    margin = gain_margin(one, 1000.0 * one, 1e-3 * one, dt=1e-3)
    assert margin == pytest.approx(2.785, rel=2e-3)


@pytest.mark.parametrize(
    "sampling",
    [
        Sampling(1000.0, velocity_filter=50.0),
        Sampling(1000.0, velocity_filter=50.0, filter_order=1),
        Sampling(500.0, delay=True),
    ],
    ids=["filter2", "filter1", "delay"],
)
def test_fastest_rate_keeps_exactly_the_margin(sampling: Sampling) -> None:
    """The fastest single-joint rate has the required gain margin, a faster one less."""
    rate = fastest_rate(10.0, dt=1e-3, sampling=sampling)
    one = np.eye(1)
    at = gain_margin(one, rate * one, 10.0 * one, dt=1e-3, sampling=sampling)
    assert at == pytest.approx(GAIN_MARGIN, rel=5e-3)
    assert gain_margin(one, 1.05 * rate * one, 10.0 * one, dt=1e-3, sampling=sampling) < at


def _lighter(robot: Robot, factor: float) -> Robot:
    """``robot`` with every body's mass and inertia divided by ``factor``."""
    import pinocchio as pin

    model = pin.Model(robot.model)
    for j in range(1, model.njoints):
        body = model.inertias[j]
        model.inertias[j] = pin.Inertia(body.mass / factor, body.lever, body.inertia / factor)
    return Robot(model, name=robot.name)


def _hold_run(robot: Robot, lighter: float, sampling: Sampling) -> float:
    """Largest |e| over the last 0.2 s of 1 s holding a posture on a lighter arm (inf: diverged).

    At rest without gravity, an arm ``lighter`` times lighter than its model multiplies the
    whole feedback by ``lighter``: the gain margin's factor.
    """
    posture = np.array([0.3, 1.2])
    parameterization = BaseParameterization(robot)
    M = robot.mass_matrix(posture)
    controller = SlotineLi(parameterization, Lambda=10.0, K_D=40.0 * M, law=NoAdaptation())
    try:
        result = simulate(
            PinocchioPlant(_lighter(robot, lighter)),
            controller,
            ConstantPosture(posture),
            theta_hat0=parameterization.true_parameters(robot),
            t_final=1.0,
            dt=1e-3,
            q0=posture + 1e-4,
            sampling=sampling,
            sensors=Sensors(),
            options=RunOptions(log_every=1, backend="python"),
        )
    except DivergenceError:
        return np.inf
    return float(np.max(np.abs(result.e[-200:])))


def test_the_margin_predicts_the_real_sampled_loop() -> None:
    """The linear margin is the real loop's: a 2R lighter by 0.9 of it settles, by 1.1 grows."""
    robot = Robot.from_example("planar_2r", gravity=[0.0, 0.0, 0.0])
    sampling = Sampling(1000.0, velocity_filter=50.0)
    M = robot.mass_matrix(np.array([0.3, 1.2]))
    margin = gain_margin(M, 40.0 * M, 10.0 * np.eye(2), dt=1e-3, sampling=sampling)
    assert 1.0 < margin < 10.0
    assert _hold_run(robot, 0.9 * margin, sampling) < 1e-5  # from 1e-4
    assert _hold_run(robot, 1.1 * margin, sampling) > 1e-3  # growing


def test_check_loop_finds_the_posture_and_the_joints(panda: Robot) -> None:
    """K_D = κ M(q(0)): the margin is smallest where the arm is lightest, and says where."""
    trajectory = SumOfSines.exciting(
        np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8]), 0.4, base_frequency=0.6, seed=0
    )
    M0 = panda.mass_matrix(panda.configuration(trajectory(0.0).q))
    sampling = Sampling(1000.0, velocity_filter=50.0)
    check = check_loop(
        panda, trajectory, 80.0 * M0, 10.0 * np.eye(7), dt=1e-3, sampling=sampling, samples=41
    )
    times = np.linspace(0.0, 10.0, 41)
    margins = [
        gain_margin(
            panda.mass_matrix(panda.configuration(trajectory(float(t)).q)),
            80.0 * M0,
            10.0 * np.eye(7),
            dt=1e-3,
            sampling=sampling,
        )
        for t in times
    ]
    assert check.margin == pytest.approx(min(margins), rel=2e-3)
    assert check.time in times
    assert check.joints
    assert set(check.joints) <= set(panda.joint_names)
    assert check.passed == (check.margin >= GAIN_MARGIN)
    text = check.describe()
    assert text.startswith("the 1000 Hz loop with a 50 Hz order-2 velocity filter has a gain")
    assert f"at t = {check.time:.3g} s" in text


def test_loops_are_described_in_words() -> None:
    """Continuous, sampled, filtered and delayed loops each read as they are."""
    assert describe_loop(1e-3, None) == "the continuous loop (RK4, dt = 0.001 s)"
    assert describe_loop(1e-3, Sampling(500.0)) == "the 500 Hz loop"
    assert describe_loop(
        1e-3, Sampling(1000.0, delay=True, velocity_filter=40.0, filter_order=1)
    ) == ("the 1000 Hz loop with a 40 Hz order-1 velocity filter and a one-period delay")
