"""Gautier's weighted least squares: exact on clean data, honest deviations, per-joint weights."""

from __future__ import annotations

import numpy as np

from pinadapt.identification.least_squares import weighted_least_squares

NOISE = np.array([0.01, 0.1, 1.0])


def _problem(rng: np.random.Generator, samples: int = 400) -> tuple[np.ndarray, np.ndarray]:
    """Rows of 3 joints and 5 parameters, joint 2 seeing only the last two parameters."""
    A = rng.standard_normal((samples, 3, 5))
    A[:, 2, :3] = 0.0
    return A, np.array([1.0, -2.0, 0.5, 3.0, -1.0])


def test_clean_data_is_fitted_exactly(rng: np.random.Generator) -> None:
    """Without noise the estimate is the truth."""
    A, theta = _problem(rng)
    fit = weighted_least_squares(A, A @ theta, prior=np.zeros(5), scales=np.ones(5))
    np.testing.assert_allclose(fit.theta, theta, atol=1e-12)


def test_per_joint_noise_and_deviations_are_honest(rng: np.random.Generator) -> None:
    """The weights find each joint's noise; the deviations match a Monte Carlo spread."""
    A, theta = _problem(rng)
    estimates, noises, sigmas, ordinary = [], [], [], []
    for _ in range(200):
        y = A @ theta + NOISE * rng.standard_normal((A.shape[0], 3))
        fit = weighted_least_squares(A, y, prior=np.zeros(5), scales=np.ones(5))
        estimates.append(fit.theta)
        noises.append(fit.noise)
        sigmas.append(fit.sigma)
        ordinary.append(np.linalg.lstsq(A.reshape(-1, 5), y.ravel(), rcond=None)[0])
    np.testing.assert_allclose(np.mean(noises, axis=0), NOISE, rtol=0.02)
    np.testing.assert_allclose(np.std(estimates, axis=0), np.mean(sigmas, axis=0), rtol=0.15)
    # Weighting keeps the noisy joint from spoiling what the quiet ones measure.
    assert np.all(np.std(estimates, axis=0)[3:] < 0.5 * np.std(ordinary, axis=0)[3:])


def test_an_undetermined_direction_stays_at_the_prior(rng: np.random.Generator) -> None:
    """A parameter no row involves keeps its prior value and gets an infinite deviation."""
    A, theta = _problem(rng)
    A[:, :, 4] = 0.0
    prior = np.array([0.0, 0.0, 0.0, 0.0, 7.0])
    y = A @ theta + 0.01 * rng.standard_normal((A.shape[0], 3))
    fit = weighted_least_squares(A, y, prior=prior, scales=np.ones(5))
    assert fit.theta[4] == 7.0
    assert np.isinf(fit.sigma[4])
    assert np.all(np.isfinite(fit.sigma[:4]))
    assert fit.rank == 4
    assert np.isinf(fit.condition_number)
