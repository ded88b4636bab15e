r"""Robust modifications usable with any law: :math:`\sigma`-leakage and a dead zone.

Both trade the exact convergence of the ideal law for boundedness under disturbances,
noise and unmodelled dynamics (P. A. Ioannou and J. Sun, *Robust Adaptive
Control*, Prentice Hall, 1996, §8.4 (leakage, σ-modification) and §8.5 (dead zone)).

- :class:`Leakage`: :math:`\dot{\hat\theta} = f(\cdot) - \sigma\, G\,(\hat\theta - \theta_0)`,
  with :math:`G` the wrapped law's gain (:math:`\Gamma`, or :math:`P(t)`): the estimate is
  pulled toward a prior :math:`\theta_0` and cannot drift, at the price of a bias of order
  :math:`\sigma`. :math:`V` is then only ultimately bounded.
- :class:`DeadZone`: :math:`\dot{\hat\theta} = 0` while :math:`\|s\| \le \delta`: noise below
  the zone does not make the estimate wander. Outside it the wrapped law runs unchanged, so
  :math:`V` never rises.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..._validation import FloatArray, as_nonnegative_float, as_vector
from .base import AdaptationLaw, LawInput


class _Modified(AdaptationLaw):
    """A law wrapped by a modification: state, gain and Lyapunov term are the inner law's."""

    def __init__(self, law: AdaptationLaw) -> None:
        if not isinstance(law, AdaptationLaw):
            raise TypeError(f"expected an AdaptationLaw, got {type(law).__name__}")
        self.law = law
        self.name = law.name  # type: ignore[misc]
        self.owns_estimate = law.owns_estimate  # type: ignore[misc]

    def bind(self, parameterization: Any) -> None:
        """Bind the inner law."""
        self.law.bind(parameterization)

    def state_size(self) -> int:
        """The inner law's."""
        return self.law.state_size()

    def initial_state(
        self, theta_hat0: FloatArray, q0: FloatArray, qdot0: FloatArray, parameterization: Any
    ) -> FloatArray:
        """The inner law's."""
        return self.law.initial_state(theta_hat0, q0, qdot0, parameterization)

    def gain(self, theta_hat: FloatArray, state: FloatArray) -> FloatArray:
        """The inner law's."""
        return self.law.gain(theta_hat, state)

    def lyapunov(self, theta_hat: FloatArray, theta_true: FloatArray, state: FloatArray) -> float:
        """The inner law's."""
        return self.law.lyapunov(theta_hat, theta_true, state)

    def project(
        self, update: FloatArray, at_lower: Any, at_upper: Any, state: FloatArray
    ) -> FloatArray:
        """The inner law's (a full-gain law projects in its own metric)."""
        return self.law.project(update, at_lower, at_upper, state)

    def period_step(
        self,
        theta_hat: FloatArray,
        state: FloatArray,
        update: FloatArray,
        state_rate: FloatArray,
        h: float,
    ) -> tuple[FloatArray, FloatArray]:
        """The inner law's (with the modified update)."""
        return self.law.period_step(theta_hat, state, update, state_rate, h)

    def constrain(self, theta_hat: FloatArray, state: FloatArray) -> FloatArray:
        """The inner law's."""
        return self.law.constrain(theta_hat, state)

    def follow(
        self, theta_hat: FloatArray, state: FloatArray, update: FloatArray, state_rate: FloatArray
    ) -> FloatArray:
        """The inner law's."""
        return self.law.follow(theta_hat, state, update, state_rate)

    def estimate(self, theta_hat: FloatArray, state: FloatArray) -> FloatArray:
        """The inner law's."""
        return self.law.estimate(theta_hat, state)

    def __getattr__(self, name: str) -> Any:  # the inner law's gains and options
        if name == "law":
            raise AttributeError(name)
        return getattr(self.law, name)


class Leakage(_Modified):
    """:math:`\\sigma`-leakage toward a prior estimate.

    Args:
        law: The law to modify.
        sigma: :math:`\\sigma` [1/s·(gain units)], >= 0.
        prior: :math:`\\theta_0`; default the run's initial estimate.
    """

    def __init__(self, law: AdaptationLaw, sigma: float, prior: ArrayLike | None = None) -> None:
        super().__init__(law)
        self.sigma = as_nonnegative_float("leakage", sigma)
        self.prior = None if prior is None else as_vector("leakage prior", prior)

    def initial_state(
        self, theta_hat0: FloatArray, q0: FloatArray, qdot0: FloatArray, parameterization: Any
    ) -> FloatArray:
        """The inner law's; the prior defaults to :math:`\\hat\\theta(0)`."""
        if self.prior is None:
            self.prior = np.array(theta_hat0, dtype=float)
        return super().initial_state(theta_hat0, q0, qdot0, parameterization)

    def rates(
        self, inputs: LawInput, theta_hat: FloatArray, state: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """The inner law's rates less :math:`\\sigma G (\\hat\\theta - \\theta_0)`."""
        update, state_rate = self.law.rates(inputs, theta_hat, state)
        if self.sigma > 0.0:
            prior = theta_hat if self.prior is None else self.prior
            update = update - self.sigma * (self.law.gain(theta_hat, state) @ (theta_hat - prior))
        return update, state_rate

    def symbolic(self) -> Any:
        """The compiled form: the inner law's, with the leakage (the engine's ``laws.c``).

        Raises:
            NotImplementedError: The inner law has no compiled form.
        """
        from ..compiled import law_form

        inner = law_form(self.law)
        prior = None if self.prior is None else np.array(self.prior, dtype=float)
        if inner.prior is not None and prior is not None and not np.array_equal(inner.prior, prior):
            raise NotImplementedError("two leakages with different priors are not compiled")
        return inner._replace(
            mods=(*inner.mods, ("leakage", np.array([self.sigma]))),
            prior=prior if prior is not None else inner.prior,
            key=(*inner.key, "leakage", prior is None),
        )

    def settings(self) -> dict[str, Any]:
        """The inner law's settings and ``leakage``."""
        return {**self.law.settings(), "leakage": self.sigma}


class DeadZone(_Modified):
    """No adaptation while :math:`\\|s\\| \\le \\delta`.

    Args:
        law: The law to modify.
        width: :math:`\\delta` [rad/s, m/s], >= 0.
    """

    def __init__(self, law: AdaptationLaw, width: float) -> None:
        super().__init__(law)
        self.width = as_nonnegative_float("dead zone", width)

    def rates(
        self, inputs: LawInput, theta_hat: FloatArray, state: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """The inner law's rates, with :math:`\\dot{\\hat\\theta} = 0` inside the zone."""
        update, state_rate = self.law.rates(inputs, theta_hat, state)
        if float(np.linalg.norm(inputs.s)) <= self.width:
            update = np.zeros(update.shape)
        return update, state_rate

    def symbolic(self) -> Any:
        """The compiled form: the inner law's, with the dead zone (the engine's ``laws.c``).

        Raises:
            NotImplementedError: The inner law has no compiled form.
        """
        from ..compiled import law_form

        inner = law_form(self.law)
        return inner._replace(
            mods=(*inner.mods, ("dead_zone", np.array([self.width]))),
            key=(*inner.key, "dead_zone"),
        )

    def settings(self) -> dict[str, Any]:
        """The inner law's settings and ``dead_zone``."""
        return {**self.law.settings(), "dead_zone": self.width}
