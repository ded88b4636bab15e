r"""No adaptation: a fixed estimate, i.e. PD control plus model feedforward.

.. math:: \tau = Y(q, \dot q, \dot q_r, \ddot q_r)\,\hat\theta_0 - K_D s,
   \qquad \dot{\hat\theta} = 0.

The baseline every comparison needs: what the model the controller starts from achieves
without learning. With :math:`\hat\theta_0 = \theta`, :math:`V = \tfrac12 s^T M s` satisfies
:math:`\dot V = -s^T K_D s` (Slotine and Li 1987); with a wrong model the tracking error stays
bounded but does not vanish, and :math:`V` may rise (its parameter term is zero).
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from ..._validation import FloatArray
from .base import NO_STATE, AdaptationLaw, LawInput


class NoAdaptation(AdaptationLaw):
    """:math:`\\dot{\\hat\\theta} = 0` (``--law none``)."""

    name: ClassVar[str] = "none"

    def rates(
        self, inputs: LawInput, theta_hat: FloatArray, state: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """Zero."""
        return np.zeros(theta_hat.shape), NO_STATE

    def gain(self, theta_hat: FloatArray, state: FloatArray) -> FloatArray:
        """Zero: no direction is adapted."""
        return np.zeros((theta_hat.size, theta_hat.size))

    def lyapunov(self, theta_hat: FloatArray, theta_true: FloatArray, state: FloatArray) -> float:
        """Zero: the estimate does not move."""
        return 0.0

    def symbolic(self) -> Any:
        """The compiled form (:mod:`pinadapt.control.compiled`): the engine's zero update."""
        from ..compiled import LawForm

        return LawForm("none", np.zeros(0), {})
