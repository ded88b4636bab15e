"""Identification and Validation: named values, predictions at the log's samples, validation."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from _identification import clean_log
from pinadapt import Identification, LogError, Robot, identify
from pinadapt.identification import Log


@pytest.fixture(scope="module")
def noisy(planar_2r: Robot) -> Log:
    """A 10 s log of the 2R arm: friction, torque noise 0.05 N·m, jittered times."""
    return clean_log(
        planar_2r, 10.0, rate=1000.0, viscous=0.3, coulomb=0.2, torque_noise=0.05, jitter=0.3
    )


@pytest.fixture(scope="module")
def fit(planar_2r: Robot, noisy: Log) -> Identification:
    """Its identification with friction."""
    return identify(planar_2r, noisy, friction="both")


def test_named_values(fit: Identification) -> None:
    """Parameters and deviations are named; terms come per joint; the result is frozen."""
    assert list(fit.parameters) == list(fit.names) == list(fit.sigma)
    assert fit.parameters["joint2.viscous"] == pytest.approx(0.3, rel=0.05)
    np.testing.assert_allclose(fit.term("coulomb"), 0.2, rtol=0.05)
    np.testing.assert_array_equal(fit.term("armature"), 0.0)
    assert fit.base.size == fit.model.n_base
    with pytest.raises(dataclasses.FrozenInstanceError):
        fit.cutoff = 3.0  # type: ignore[misc]
    with pytest.raises(TypeError):
        fit.parameters["joint2.viscous"] = 0.0  # type: ignore[index]


def test_predict_gives_torques_at_the_log_samples(fit: Identification, noisy: Log) -> None:
    """The prediction has one row per sample and is within the noise of the measured torque."""
    predicted = fit.predict(noisy)
    assert predicted.shape == noisy.tau.shape
    inside = (noisy.t > 1.0) & (noisy.t < 9.0)
    error = np.sqrt(np.mean((noisy.tau[inside] - predicted[inside]) ** 2, axis=0))
    assert np.all(error < 1.2 * 0.05)


def test_validation_numbers(fit: Identification, noisy: Log, planar_2r: Robot) -> None:
    """Relative error = RMS error / measured RMS after the filter; unfiltered ≈ the noise."""
    validation = fit.validate(noisy)
    np.testing.assert_allclose(validation.relative, validation.rms / validation.measured_rms)
    np.testing.assert_allclose(validation.unfiltered_rms, 0.05, rtol=0.1)
    assert np.all(validation.rms < 0.2 * validation.unfiltered_rms)  # the filter removes noise
    assert validation.joint_names == planar_2r.joint_names
    t, measured, predicted = fit.comparison(noisy)
    assert t.size == measured.shape[0] == predicted.shape[0] == validation.samples
    assert "joint1" in validation.report()
    assert set(validation.as_dict()) >= {"rms", "relative", "unfiltered_rms", "samples"}


def test_a_log_of_other_joints_is_refused(fit: Identification, noisy: Log) -> None:
    """Validating on a log of another arm's joints is an error naming both."""
    other = dataclasses.replace(noisy, joint_names=("a", "b"))
    with pytest.raises(LogError, match="its joints \\(a, b\\) are not those of the identified"):
        fit.validate(other)
