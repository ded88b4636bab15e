"""Gains scaled to an arm: SPD matrices, the step-size rule, and a stable run with them."""

from __future__ import annotations

import numpy as np
import pytest

from pinadapt import InvalidValueError, Robot
from pinadapt.control.controller import SlotineLi
from pinadapt.control.gains import Gains, suggest_gains
from pinadapt.control.parameterization import BaseParameterization
from pinadapt.control.trajectory import SumOfSines
from pinadapt.simulation.experiment import exciting_amplitude, safe_posture
from pinadapt.simulation.loop import simulate
from pinadapt.simulation.plant import PinocchioPlant


def _setup(robot: Robot) -> tuple[BaseParameterization, SumOfSines]:
    trajectory = SumOfSines.exciting(
        safe_posture(robot), exciting_amplitude(robot), base_frequency=0.6, seed=0
    )
    return BaseParameterization(robot), trajectory


def _assert_spd(matrix: np.ndarray) -> None:
    np.testing.assert_array_equal(matrix, matrix.T)
    assert np.all(np.isfinite(matrix))
    assert float(np.linalg.eigvalsh(matrix)[0]) > 0.0


@pytest.fixture(scope="module")
def panda_gains(panda: Robot) -> tuple[Gains, BaseParameterization, SumOfSines]:
    """Suggested gains for the Panda along an exciting trajectory."""
    parameterization, trajectory = _setup(panda)
    return suggest_gains(panda, parameterization, trajectory, dt=1e-3), parameterization, trajectory


def test_suggested_gains_are_spd(panda: Robot, panda_gains: tuple) -> None:
    """Λ, K_D and Γ are symmetric positive definite with the right sizes; Λ = λ I."""
    gains, parameterization, _ = panda_gains
    assert gains.Lambda.shape == gains.K_D.shape == (panda.nv, panda.nv)
    assert gains.Gamma.shape == (len(parameterization.names),) * 2
    for matrix in (gains.Lambda, gains.K_D, gains.Gamma):
        _assert_spd(matrix)
    np.testing.assert_array_equal(gains.Lambda, 10.0 * np.eye(panda.nv))


def test_gains_scale_with_their_rates(panda: Robot, panda_gains: tuple) -> None:
    """Λ = λ I, Γ scales with ρ, and K_D = κ (M(q*) + δ I), δ = 0.1 max M_ii, when nothing clips."""
    gains, parameterization, trajectory = panda_gains
    faster = suggest_gains(
        panda, parameterization, trajectory, bandwidth=2.0, adaptation_rate=3.0, dt=1e-3
    )
    np.testing.assert_array_equal(faster.Lambda, 2.0 * np.eye(panda.nv))
    np.testing.assert_allclose(faster.Gamma, 3.0 / 5.0 * gains.Gamma, rtol=1e-12)  # default ρ = 5
    np.testing.assert_allclose(faster.K_D, gains.K_D, rtol=1e-12)
    M = panda.mass_matrix(panda.configuration(trajectory(0.0).q))
    delta = 0.1 * float(np.max(np.diag(M)))
    for kappa in (20.0, 80.0):  # a fine step: no mode reaches 0.5/dt, so the clip does nothing
        K_D = suggest_gains(panda, parameterization, trajectory, damping_rate=kappa, dt=1e-6).K_D
        np.testing.assert_allclose(K_D, kappa * (M + delta * np.eye(panda.nv)), rtol=1e-12)


def _modes(robot: Robot, K_D: np.ndarray, trajectory: object, times: np.ndarray) -> np.ndarray:
    """The modes of M(q)⁻¹ K_D at each posture of ``trajectory`` at ``times`` (rows)."""
    import scipy.linalg

    return np.array(
        [
            scipy.linalg.eigh(
                K_D,
                robot.mass_matrix(robot.configuration(trajectory(float(t)).q)),
                eigvals_only=True,
            )
            for t in times
        ]
    )


def test_stiffest_mode_respects_the_step(planar_2r: Robot, panda: Robot) -> None:
    """No mode of M(q)⁻¹ K_D exceeds 0.5/dt at a sampled posture, and K_D ≤ κ (M(q*) + δ I)."""
    for robot in (planar_2r, panda):
        parameterization, trajectory = _setup(robot)
        M = robot.mass_matrix(robot.configuration(trajectory(0.0).q))
        for dt in (1e-3, 1e-2):
            gains = suggest_gains(robot, parameterization, trajectory, dt=dt, samples=20)
            rates = _modes(robot, gains.K_D, trajectory, np.linspace(0.0, 10.0, 20))
            assert rates.max() <= 0.5 / dt * (1 + 1e-9)
            kappa = min(80.0, 0.5 / dt)
            unclipped = kappa * (M + 0.1 * float(np.max(np.diag(M))) * np.eye(robot.nv))
            assert np.linalg.eigvalsh(unclipped - gains.K_D)[0] >= -1e-9 * kappa


def test_fastest_mode_is_bounded_along_the_designed_motion(panda: Robot) -> None:
    """On the Panda's designed motion modes stay <= 0.5/dt where sampled, < 2.78/dt between."""
    from pinadapt.excitation.cache import cached_design
    from pinadapt.simulation.experiment import DESIGN_PERIOD

    parameterization = BaseParameterization(panda)
    trajectory = cached_design(panda, duration=DESIGN_PERIOD, parameterization=parameterization)
    gains = suggest_gains(panda, parameterization, trajectory, dt=1e-3)
    sampled = _modes(panda, gains.K_D, trajectory, np.linspace(0.0, 10.0, 200))
    assert sampled.max() <= 500.0 * (1 + 1e-9)
    between = _modes(panda, gains.K_D, trajectory, np.arange(0.0, 10.0, 0.01))
    assert between.max() <= 2780.0


def test_damping_is_sized_for_the_payload(planar_2r: Robot) -> None:
    """K_D = κ (M̂(q*) + δ I) with the loaded arm's M̂, clipped to 0.5/dt for the arm alone."""
    from pinadapt.model.payload import Payload

    parameterization, trajectory = _setup(planar_2r)
    payload = Payload(mass=1.0, link=planar_2r.end_link)
    q0 = planar_2r.configuration(trajectory(0.0).q)
    M, loaded = planar_2r.mass_matrix(q0), planar_2r.with_payload(payload).mass_matrix(q0)
    delta = 0.1 * float(np.max(np.diag(M)))
    fine = suggest_gains(planar_2r, parameterization, trajectory, dt=1e-6, payload=payload)
    np.testing.assert_allclose(fine.K_D, 80.0 * (loaded + delta * np.eye(2)), rtol=1e-12)
    gains = suggest_gains(planar_2r, parameterization, trajectory, dt=1e-3, payload=payload)
    rates = _modes(planar_2r, gains.K_D, trajectory, np.linspace(0.0, 10.0, 200))
    assert rates.max() <= 500.0 * (1 + 1e-9)
    alone = suggest_gains(planar_2r, parameterization, trajectory, dt=1e-3)
    assert np.linalg.eigvalsh(gains.K_D - alone.K_D)[0] > 0.0  # stiffer in every direction


def test_panda_run_with_suggested_gains_is_stable(panda: Robot, panda_gains: tuple) -> None:
    """A Panda run at dt = 1e-3 with the suggested gains stays finite and tracks."""
    gains, parameterization, trajectory = panda_gains
    controller = SlotineLi(parameterization, Lambda=gains.Lambda, K_D=gains.K_D, Gamma=gains.Gamma)
    nominal = parameterization.true_parameters(panda)
    result = simulate(
        PinocchioPlant(panda),
        controller,
        trajectory,
        theta_hat0=0.9 * nominal,
        t_final=1.0,
        dt=1e-3,
        log_every=10,
    )
    assert not result.summary.partial
    assert np.all(np.isfinite(result.q))
    assert np.all(np.isfinite(result.theta_hat))
    assert result.summary.final_error_norm < 0.05
    assert np.max(np.diff(result.lyapunov)) <= 1e-9


@pytest.mark.parametrize(
    "option",
    [
        {"bandwidth": 0.0},
        {"damping_rate": -1.0},
        {"adaptation_rate": float("nan")},
        {"duration": 0.0},
        {"dt": 0.0},
    ],
)
def test_invalid_rates_rejected(planar_2r: Robot, option: dict[str, float]) -> None:
    """Non-positive or non-finite rates, duration or step are rejected."""
    parameterization, trajectory = _setup(planar_2r)
    with pytest.raises(InvalidValueError):
        suggest_gains(planar_2r, parameterization, trajectory, **option)


def test_gamma_equalises_excited_directions(planar_2r: Robot) -> None:
    """Γ W̄_K ≈ ρ I on the well-excited directions: each converges at about ρ 1/s."""
    from pinadapt.control.gains import GAMMA_FLOOR
    from pinadapt.control.information import information, regressor_stack, sample_weights

    parameterization, trajectory = _setup(planar_2r)
    gains = suggest_gains(planar_2r, parameterization, trajectory, adaptation_rate=2.0)
    times = np.linspace(0.0, 10.0, 200)
    points = [trajectory(float(t)) for t in times]
    stack = regressor_stack(
        planar_2r,
        parameterization,
        [p.q for p in points],
        [p.qdot for p in points],
        [p.qddot for p in points],
    )
    W = information(stack, sample_weights(times), np.linalg.inv(gains.K_D)) / 10.0
    rates = np.sort(np.linalg.eigvals(gains.Gamma @ W).real)
    assert rates.max() <= 2.0 * (1 + 1e-9)
    assert rates[-2] >= 2.0 / (1 + GAMMA_FLOOR * 1e2)  # the two gravity-like ones at ~ρ
