r"""Joint velocity from measured positions: a filtered differentiator.

Raw finite differences of encoder readings amplify quantisation and noise by :math:`1/h` and
can destabilise a high-gain adaptive loop (C. E. Rohrs, L. Valavani, M. Athans and G. Stein,
"Robustness of continuous-time adaptive control algorithms in the presence of unmodeled
dynamics", IEEE Trans. Automatic Control 30(9), 1985). The estimate here is the backward
difference passed through a Butterworth low-pass of order 1 or 2 with cut-off :math:`f_c`:

.. math::
   \hat{\dot q}(z) = H_{LP}(z)\, \frac{1 - z^{-1}}{h}\, q(z),

with :math:`H_{LP}` designed by ``scipy.signal.butter`` at the sampling rate :math:`1/h`
(bilinear transform with pre-warping, so the cut-off is exact; S. Butterworth, "On the theory
of filter amplifiers", 1930). Unit DC gain: a ramp :math:`q = v t` gives :math:`\hat{\dot q}
\to v`. The cut-off must lie below the Nyquist frequency :math:`1/(2h)`. Each step is a few
vector operations (direct form II transposed), cheap enough for a 1 kHz hardware loop.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .._validation import FloatArray, as_positive_float
from ..exceptions import InvalidValueError

#: Filter orders offered.
ORDERS = (1, 2)


class VelocityFilter:
    """Filtered differentiator of joint coordinates (one filter per joint).

    Args:
        cutoff: Cut-off frequency :math:`f_c` [Hz], below the Nyquist frequency.
        period: Sampling period :math:`h` [s].
        order: 1 or 2 (Butterworth).
        difference: ``difference(q_prev, q)``, the joint displacement between two
            configurations (default ``q - q_prev``; continuous joints need the manifold one).

    Raises:
        InvalidValueError: A cut-off at or above Nyquist, or an order other than 1 or 2.
    """

    def __init__(
        self,
        cutoff: float,
        period: float,
        *,
        order: int = 2,
        difference: Callable[[FloatArray, FloatArray], FloatArray] | None = None,
    ) -> None:
        from scipy.signal import butter

        self.cutoff = as_positive_float("velocity filter cut-off", cutoff)
        self.period = as_positive_float("control period", period)
        nyquist = 0.5 / self.period
        if self.cutoff >= nyquist:
            raise InvalidValueError(
                "velocity filter cut-off",
                f"({self.cutoff:g} Hz) must be below the Nyquist frequency {nyquist:g} Hz of the"
                f" control rate {1.0 / self.period:g} Hz",
            )
        if order not in ORDERS:
            raise InvalidValueError("velocity filter order", f"must be 1 or 2, got {order!r}")
        self.order = order
        b, a = butter(order, self.cutoff, btype="low", fs=1.0 / self.period)
        b, a = np.pad(b, (0, 3 - b.size)), np.pad(a, (0, 3 - a.size))
        # Direct form II transposed on the difference quotient (q_k - q_{k-1}) / h.
        self._b = b / a[0] / self.period
        self._a = a / a[0]
        self._difference = difference
        self._previous: FloatArray | None = None
        self._z1 = self._z2 = np.zeros(0)

    @property
    def coefficients(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """``(b, a)`` of the direct form on the position difference :math:`q_k - q_{k-1}`.

        :math:`y_k = b_0 x_k + z_1`, :math:`z_1 \\leftarrow b_1 x_k - a_1 y_k + z_2`,
        :math:`z_2 \\leftarrow b_2 x_k - a_2 y_k` (``b`` includes the :math:`1/h` of the
        difference quotient; :math:`a_0 = 1`; order 1 has :math:`b_2 = a_2 = 0`).
        """
        b0, b1, b2 = (float(x) for x in self._b)
        a0, a1, a2 = (float(x) for x in self._a)
        return (b0, b1, b2), (a0, a1, a2)

    def reset(self, q: FloatArray | None = None) -> None:
        """Forget the past; the next call starts at rest (estimate 0) at its ``q``."""
        self._previous = None if q is None else np.array(q, dtype=float)
        self._z1 = self._z2 = np.zeros(0)

    def __call__(self, q: FloatArray) -> FloatArray:
        """The velocity estimate after the reading ``q`` [rad/s, m/s]."""
        previous = self._previous
        if previous is None or self._z1.size == 0:
            previous = np.array(q, dtype=float) if previous is None else previous
            size = q.shape[0] if self._difference is None else self._difference(q, q).shape[0]
            self._z1, self._z2 = np.zeros(size), np.zeros(size)
        x = q - previous if self._difference is None else self._difference(previous, q)
        self._previous = q.copy()
        b0, b1, b2 = self._b
        _, a1, a2 = self._a
        y = b0 * x + self._z1
        if self.order == 1:  # b2 = a2 = 0: one state
            self._z1 = b1 * x - a1 * y
        else:
            self._z1 = b1 * x - a1 * y + self._z2
            self._z2 = b2 * x - a2 * y
        return y

    def settings(self) -> dict[str, float | int]:
        """Cut-off [Hz] and order (for summaries)."""
        return {"velocity_filter_hz": self.cutoff, "velocity_filter_order": self.order}
