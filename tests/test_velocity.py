"""The filtered differentiator: unit DC gain, noise attenuation, Nyquist check."""

from __future__ import annotations

import numpy as np
import pytest

from pinadapt.control.velocity import VelocityFilter
from pinadapt.exceptions import InvalidValueError


@pytest.mark.parametrize("order", [1, 2])
def test_a_ramp_gives_its_slope(order: int) -> None:
    """A ramp q = v t gives an estimate that settles to v (unit DC gain of the low-pass)."""
    f = VelocityFilter(50.0, 1e-3, order=order)
    v = np.array([0.7, -2.0])
    estimates = [f(v * k * 1e-3) for k in range(400)]
    assert np.allclose(estimates[0], 0.0)
    np.testing.assert_allclose(estimates[-1], v, rtol=1e-9)


def test_noise_is_attenuated_against_raw_differences() -> None:
    """White position noise gives a far smaller velocity noise than raw differences."""
    rng = np.random.default_rng(0)
    noise = 1e-4 * rng.standard_normal((4000, 1))
    f = VelocityFilter(50.0, 1e-3)
    filtered = np.array([f(x) for x in noise])[100:]
    raw = np.diff(noise, axis=0) / 1e-3
    assert filtered.std() < 0.3 * raw.std()


def test_reset_starts_again_at_rest() -> None:
    """After reset the next reading gives zero and the history is forgotten."""
    f = VelocityFilter(20.0, 1e-3)
    f(np.zeros(1))
    f(np.ones(1))
    f.reset()
    assert f(np.array([5.0]))[0] == 0.0


@pytest.mark.parametrize("cutoff", [500.0, 800.0])
def test_cutoff_at_or_above_nyquist_is_refused(cutoff: float) -> None:
    """A cut-off at or above half the control rate is refused naming both."""
    with pytest.raises(InvalidValueError, match="Nyquist frequency 500 Hz"):
        VelocityFilter(cutoff, 1e-3)


def test_bad_order_is_refused() -> None:
    """Only orders 1 and 2 exist."""
    with pytest.raises(InvalidValueError, match="1 or 2"):
        VelocityFilter(10.0, 1e-3, order=3)
