"""Position sensors: seeded noise and encoder quantisation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pinadapt.exceptions import InvalidValueError
from pinadapt.simulation.sensors import Sensors


def test_ideal_sensors_return_the_truth() -> None:
    """Without noise or encoder a reading is exact."""
    q = np.array([0.1, -2.3])
    sensors = Sensors()
    assert sensors.ideal
    np.testing.assert_array_equal(sensors.measure(q), q)


def test_quantisation_is_a_multiple_of_the_resolution() -> None:
    """Readings are whole counts of 2π/N, within half a count of the truth."""
    sensors = Sensors(encoder_counts=4096)
    q = np.linspace(-3, 3, 101)
    reading = sensors.measure(q)
    counts = reading / (2 * math.pi / 4096)
    np.testing.assert_allclose(counts, np.round(counts), atol=1e-9)
    assert np.max(np.abs(reading - q)) <= math.pi / 4096 + 1e-15


def test_noise_is_seeded_and_has_its_sigma() -> None:
    """The same seed gives the same noise again after reset, with the given σ."""
    sensors = Sensors(position_noise=1e-3, seed=3)
    first = sensors.measure(np.zeros(5000))
    sensors.reset()
    np.testing.assert_array_equal(sensors.measure(np.zeros(5000)), first)
    assert first.std() == pytest.approx(1e-3, rel=0.05)


@pytest.mark.parametrize(
    ("options", "match"),
    [
        ({"position_noise": -1e-4}, "must be >= 0"),
        ({"position_noise": float("inf")}, "finite"),
        ({"encoder_counts": 0}, ">= 1"),
        ({"encoder_counts": 10.5}, "whole number"),
    ],
)
def test_bad_settings_are_refused(options: dict[str, float], match: str) -> None:
    """Negative noise and non-integer or zero counts get one clear error each."""
    with pytest.raises(InvalidValueError, match=match):
        Sensors(**options)
