"""The choice of adaptation: the law, its options and modifications, and which parameters adapt."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from numpy.typing import ArrayLike

from ...settings import default


@dataclass(frozen=True)
class LawOptions:
    """How the estimate adapts (the ``law`` group of :mod:`pinadapt.settings`).

    Attributes:
        law: The adaptation law (:data:`~pinadapt.control.adaptation.LAWS`); its gain defaults
            to the suggested :math:`\\Gamma`.
        options: The law's own options (e.g. ``{"kappa": 1.0}`` for ``composite``).
        adapt: Which parameters adapt: ``"base"``, ``"standard"`` or ``"payload"`` (only the
            payload's 10 parameters; needs a payload).
        leakage: :math:`\\sigma` of a leakage toward :math:`\\hat\\theta(0)` (0: none).
        dead_zone: Width of a dead zone on :math:`\\|s\\|` [rad/s] (0: none).
        basis: Adapt in a user's basis of the base parameters: a matrix :math:`T`
            (:math:`\\theta_u = T \\theta_b`) or a linear function of the standard parameters
            (:class:`~pinadapt.control.parameterization.UserBasisParameterization`).
        basis_names: Names of the user's parameters (default ``a1``, ``a2``, ...).
    """

    law: str = default("law")
    options: Mapping[str, Any] = field(default_factory=dict)
    adapt: str = default("adapt")
    leakage: float = default("leakage")
    dead_zone: float = default("dead_zone")
    basis: ArrayLike | Callable[[Any], ArrayLike] | None = None
    basis_names: Sequence[str] | None = None

    def make(self, Gamma: Any) -> Any:
        """The law (an :class:`~pinadapt.control.adaptation.AdaptationLaw`) with gain ``Gamma``."""
        from . import make_law

        return make_law(
            self.law,
            Gamma=Gamma,
            options=dict(self.options),
            leakage=self.leakage,
            dead_zone=self.dead_zone,
        )
