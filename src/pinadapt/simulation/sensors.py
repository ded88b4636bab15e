r"""Joint position sensors: Gaussian noise and encoder quantisation.

A reading of the joint coordinates :math:`q` is

.. math:: q_m = \rho\, \mathrm{round}\bigl((q + n)/\rho\bigr),
   \qquad n \sim \mathcal N(0, \sigma^2 I),

with the encoder resolution :math:`\rho = 2\pi / N` for :math:`N` counts per revolution
(the same number in metres for a prismatic joint), or no rounding without an encoder count.
Noise is drawn from a seeded generator (``numpy.random.default_rng(seed)``), restarted by
:meth:`Sensors.reset`, so runs repeat exactly.
"""

from __future__ import annotations

import math
import operator
from typing import Any

import numpy as np

from .._validation import FloatArray, as_nonnegative_float
from ..exceptions import InvalidValueError


class Sensors:
    """Noisy, quantised joint-position readings.

    Args:
        position_noise: :math:`\\sigma` [rad, m], >= 0.
        encoder_counts: :math:`N` counts per revolution (a whole number >= 1), or ``None``.
        seed: Seed of the noise.

    Raises:
        InvalidValueError: Negative or non-finite noise, a count that is not a whole number
            >= 1, or a seed that is not a whole number.
    """

    def __init__(
        self, position_noise: float = 0.0, encoder_counts: int | None = None, seed: int = 0
    ) -> None:
        self.position_noise = as_nonnegative_float("position noise", position_noise)
        if encoder_counts is not None:
            try:
                encoder_counts = operator.index(encoder_counts)
            except TypeError:
                raise InvalidValueError(
                    "encoder counts", f"must be a whole number, got {encoder_counts!r}"
                ) from None
            if isinstance(encoder_counts, bool) or encoder_counts < 1:
                raise InvalidValueError(
                    "encoder counts", f"must be a whole number >= 1, got {encoder_counts!r}"
                )
        self.encoder_counts = encoder_counts
        try:
            self.seed = operator.index(seed)
        except TypeError:
            raise InvalidValueError("noise seed", f"must be a whole number, got {seed!r}") from None
        self.resolution = None if encoder_counts is None else 2.0 * math.pi / encoder_counts
        self.reset()

    @property
    def ideal(self) -> bool:
        """Whether readings are exact (no noise, no quantisation)."""
        return self.position_noise == 0.0 and self.encoder_counts is None

    def reset(self) -> None:
        """Restart the noise sequence."""
        self._rng = np.random.default_rng(self.seed)

    def measure(self, q: FloatArray) -> FloatArray:
        """A reading of the joint coordinates ``q`` [rad, m]."""
        reading = np.array(q, dtype=float)
        if self.position_noise > 0.0:
            reading += self._rng.normal(0.0, self.position_noise, reading.shape)
        if self.resolution is not None:
            reading = self.resolution * np.round(reading / self.resolution)
        return reading

    def settings(self) -> dict[str, Any]:
        """JSON-ready settings (for summaries)."""
        return {
            "position_noise": self.position_noise,
            "encoder_counts": self.encoder_counts,
            "noise_seed": self.seed,
        }
