"""Gains scaled to an arm and its loop: SPD matrices, the rate caps, the loop check, a run."""

from __future__ import annotations

import numpy as np
import pytest

from pinadapt import InvalidValueError, Robot
from pinadapt.control.controller import SlotineLi
from pinadapt.control.digital import Sampling
from pinadapt.control.gains import Gains, GainWarning, clip_modes, suggest_gains
from pinadapt.control.parameterization import BaseParameterization
from pinadapt.control.stability import GAIN_MARGIN, fastest_rate, is_stable, postures
from pinadapt.control.trajectory import SumOfSines
from pinadapt.simulation.experiment import exciting_amplitude, safe_posture
from pinadapt.simulation.loop import RunOptions, simulate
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
    """Λ = λ I, Γ scales with ρ, and K_D is κ (M(q*) + δ I) clipped along the motion."""
    gains, parameterization, trajectory = panda_gains
    faster = suggest_gains(
        panda, parameterization, trajectory, bandwidth=2.0, adaptation_rate=3.0, dt=1e-3
    )
    np.testing.assert_array_equal(faster.Lambda, 2.0 * np.eye(panda.nv))
    np.testing.assert_allclose(faster.Gamma, 3.0 / 5.0 * gains.Gamma, rtol=1e-12)  # default ρ = 5
    np.testing.assert_allclose(faster.K_D, gains.K_D, rtol=1e-12)
    masses = postures(panda, trajectory, np.linspace(0.0, 10.0, 200))
    start = masses[0] + 0.1 * float(np.max(np.diag(masses[0]))) * np.eye(panda.nv)
    for kappa in (20.0, 200.0):
        K_D = suggest_gains(panda, parameterization, trajectory, damping_rate=kappa).K_D
        expected = kappa * start
        for M in masses:
            expected = clip_modes(expected, M, min(1.5 * kappa, 500.0))
        np.testing.assert_allclose(K_D, expected, rtol=1e-10)
    assert gains.damping_rate == 200.0  # the default, below 0.5/dt
    assert (gains.bandwidth, gains.adaptation_rate, gains.limited) == (10.0, 5.0, None)


def test_clipping_lowers_only_the_fast_modes() -> None:
    """clip_modes caps M⁻¹K's modes, keeps the slow ones and lies below K (Loewner order)."""
    rng = np.random.default_rng(3)
    A, B = rng.normal(size=(4, 4)), rng.normal(size=(4, 4))
    M, K = A @ A.T + 0.1 * np.eye(4), 50.0 * (B @ B.T + 0.1 * np.eye(4))
    clipped = clip_modes(K, M, 30.0)
    before = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)
    after = np.sort(np.linalg.eigvals(np.linalg.solve(M, clipped)).real)
    np.testing.assert_allclose(after, np.minimum(before, 30.0), rtol=1e-9)
    assert float(np.linalg.eigvalsh(K - clipped)[0]) >= -1e-9
    np.testing.assert_array_equal(clip_modes(K, M, 1e9), K)  # nothing too fast: unchanged


def test_no_mode_is_faster_than_the_rule_allows_anywhere(planar_2r: Robot, panda: Robot) -> None:
    """At every posture sampled, M(q)⁻¹ K_D's modes stay at or below min(1.5 κ, 0.5/dt)."""
    for robot in (planar_2r, panda):
        parameterization, trajectory = _setup(robot)
        for dt in (1e-3, 1e-2):
            gains = suggest_gains(robot, parameterization, trajectory, dt=dt, samples=20)
            assert gains.damping_rate == min(200.0, 0.5 / dt)
            for M in postures(robot, trajectory, np.linspace(0.0, 10.0, 20)):
                rates = np.linalg.eigvals(np.linalg.solve(M, gains.K_D)).real
                assert rates.max() <= min(1.5 * 200.0, 0.5 / dt) * (1 + 1e-9)
            if dt == 1e-2:
                assert gains.limited == (
                    "damping_rate κ lowered from 200 to 50 1/s: the RK4 step dt = 0.01 s allows"
                    " 0.5/dt"
                )


def test_a_sampled_loop_caps_the_rule_s_damping(panda: Robot, panda_gains: tuple) -> None:
    """1 kHz with a 50 Hz filter: κ = the fastest single-joint rate with margin 2, and said so."""
    _, parameterization, trajectory = panda_gains
    sampling = Sampling(1000.0, velocity_filter=50.0)
    gains = suggest_gains(panda, parameterization, trajectory, sampling=sampling)
    rate = fastest_rate(10.0, dt=1e-3, sampling=sampling)
    assert gains.damping_rate == pytest.approx(rate)
    assert 100.0 < rate < 200.0
    assert gains.limited is not None
    assert gains.limited.startswith(f"damping_rate κ lowered from 200 to {rate:.4g} 1/s: the")
    assert "1000 Hz loop with a 50 Hz order-2 velocity filter" in gains.limited
    assert gains.check is not None
    assert gains.check.margin >= GAIN_MARGIN * 0.999
    settings = gains.settings()
    assert settings["K_D"] == gains.K_D.tolist()
    assert settings["Lambda"] == gains.Lambda.tolist()
    assert settings["gain_margin"] == gains.check.margin
    assert settings["limited"] == gains.limited


def test_explicit_gains_that_fail_the_check_are_kept_with_a_warning(
    panda: Robot, panda_gains: tuple
) -> None:
    """A user's κ beyond what the loop carries is not lowered, and the warning names the margin."""
    _, parameterization, trajectory = panda_gains
    sampling = Sampling(1000.0, velocity_filter=50.0)
    with pytest.warns(
        GainWarning, match=r"^with damping_rate = 400 1/s, the 1000 Hz loop with"
    ) as w:
        gains = suggest_gains(
            panda, parameterization, trajectory, damping_rate=400.0, sampling=sampling
        )
    assert "has a gain margin of" in str(w[0].message)
    assert "(required 2)" in str(w[0].message)
    assert gains.damping_rate == 400.0
    assert gains.limited is None
    assert gains.check is not None
    assert not gains.check.passed


def test_the_check_lowers_the_rule_s_kappa_where_the_cap_is_not_enough(panda: Robot) -> None:
    """A shape whose posture modes exceed the cap: κ drops to the largest value with margin 2."""
    from pinadapt.control.gains import limit_for_loop

    motion = SumOfSines.exciting(safe_posture(panda), 0.4, seed=1)
    masses = postures(panda, motion, np.linspace(0, 10, 30))
    sampling = Sampling(1000.0, velocity_filter=50.0)
    shape = masses[0]  # M(q(0)): 10x faster modes elsewhere on the motion
    kappa, lam, text = limit_for_loop(masses, shape, 140.0, 10.0, 1e-3, sampling)
    assert kappa < 140.0
    assert lam == 10.0
    assert text == f"damping_rate κ lowered from 140 to {kappa:.4g} 1/s"
    eye = np.eye(7)
    assert is_stable(masses, kappa * shape, 10.0 * eye, dt=1e-3, sampling=sampling)
    assert not is_stable(masses, 1.01 * kappa * shape, 10.0 * eye, dt=1e-3, sampling=sampling)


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
        options=RunOptions(log_every=10),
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
