r"""Physically consistent adaptation: mirror descent with the log-det Bregman divergence.

Every adapted body :math:`i` (10 standard parameters :math:`\hat\theta_i`, pseudo-inertia
:math:`\hat J_i = J(\hat\theta_i)`, :mod:`pinadapt.model.pseudo_inertia`) enters the potential

.. math:: \psi(\hat\theta) = \frac{1}{\gamma} \sum_i -\log\det \hat J_i
   \;+\; \tfrac12\, \hat\theta^T \Gamma^{-1} \hat\theta ,

strictly convex, infinite on the boundary of the physical set :math:`\hat J_i \succ 0`. The law
is mirror descent on :math:`\psi` (P. M. Wensing and J.-J. E. Slotine, "Beyond convexity —
contraction and global convergence of gradient descent", PLOS ONE 15(8), 2020), the natural
adaptation of T. Lee, J. Kwon and F. C. Park ("A natural adaptive control law for robot
manipulators", IROS 2018) when :math:`\Gamma^{-1}` is dropped (``euclidean=False``):

.. math:: \frac{d}{dt} \nabla\psi(\hat\theta) = -Y^T s
   \iff \dot{\hat\theta} = -\Bigl(\tfrac{1}{\gamma} H(\hat\theta) + \Gamma^{-1}\Bigr)^{-1} Y^T s,
   \qquad H_{ab} = \sum_i \operatorname{tr}\bigl(\hat J_i^{-1} E_a \hat J_i^{-1} E_b\bigr),

:math:`E_a = J(e_a)`. With the Bregman divergence :math:`V_\theta = d_\psi(\theta \,\|\,
\hat\theta) = \psi(\theta) - \psi(\hat\theta) - \nabla\psi(\hat\theta)^T (\theta - \hat\theta)`,

.. math:: V_\theta = \frac{1}{\gamma} \sum_i \Bigl(\log\frac{\det \hat J_i}{\det J_i}
   + \operatorname{tr}(\hat J_i^{-1} J_i) - 4\Bigr) + \tfrac12 \tilde\theta^T \Gamma^{-1}
   \tilde\theta, \qquad \dot V_\theta = -s^T Y \tilde\theta,

so :math:`V = \tfrac12 s^T M s + V_\theta` has :math:`\dot V = -s^T K_D s \le 0` while the true
parameters are constant, and :math:`V_\theta \le V(0)` keeps every :math:`\hat J_i` away from
the boundary. :math:`\Gamma` is the gradient law's metric (its excitation-scaled gain): it sets
the *directional* rates (mass against first moment), which the log-det term alone ties to the
prior's shape (its rate on :math:`h = m c` relative to :math:`m` is :math:`\Sigma/m`); the log-det
term is the barrier. As :math:`\gamma \to \infty` the law tends to the gradient law.

**Discretisation.** The simulation integrates each body in log-Cholesky coordinates
:math:`z_i` (:math:`\hat J_i = L L^T`, :math:`L` lower triangular with diagonal
:math:`e^{z_{i,1..4}}`), the law's state, at :math:`\dot z_i` given by the chain rule
(:func:`~pinadapt.model.pseudo_inertia.log_cholesky_rate`), and sets
:math:`\hat\theta = \pi(L L^T)` after every step (:meth:`Bregman.estimate`). Every :math:`z`
is a positive definite :math:`\hat J`, so every step's estimate is a physical rigid body,
whatever the step size (up to round-off in forming :math:`L L^T`: a body would have to come
within ~1e-16 of the boundary, relative to its largest eigenvalue). The continuous law is
unchanged; RK4 in :math:`z` follows it to :math:`O(\Delta t^4)`, so the discrete :math:`V_k`
is not exactly monotone: it can rise by the local error (:math:`O(\Delta t^5)` per step),
where the dissipation :math:`s^T K_D s\,\Delta t` is smaller than that (measured: never
above 1e-9 V(0) on the 2R and Panda at 1 ms; ``benchmarks/bregman.py``). No box is needed;
with one, ż follows its projection of :math:`\dot{\hat\theta}`, but its clipping is
overridden by the chart.

With a degenerate true body (a point mass, as the command line's payloads) the divergence
:math:`d_\phi(\theta\|\hat\theta)` is infinite, so :math:`V` is (logged ``inf``, no rise
reported); the estimate still stays physical and converges in the excited directions.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from ..._validation import FloatArray, as_positive_float, as_spd_matrix
from ...exceptions import InertiaError, InvalidValueError
from ...model.pseudo_inertia import (
    cholesky_factor,
    from_log_cholesky,
    log_cholesky,
    log_cholesky_rate,
    log_det_metric,
    pseudo_inertia,
    smallest_eigenvalue,
)
from .base import AdaptationLaw, LawInput

#: A true body whose pseudo-inertia has eigenvalues below this fraction of its largest is
#: degenerate (a point mass, up to round-off), and the divergence to it infinite.
_DEGENERATE = 1e-12


class Bregman(AdaptationLaw):
    """Mirror descent on the log-det Bregman divergence of each body's pseudo-inertia.

    Needs a parameterisation whose parameters are whole bodies (its ``bodies``:
    ``--adapt standard`` or ``payload``).

    Args:
        Gamma: :math:`\\Gamma`, the quadratic part's metric (symmetric positive definite; a
            scalar or vector is expanded when bound). Ignored with ``euclidean=False``.
        gamma: :math:`\\gamma`, > 0: the weight :math:`1/\\gamma` of the log-det barrier
            (small: a strong barrier that ties the rates to the estimate's shape; large: near
            the gradient law away from the boundary). Default 1000, chosen on the Panda's
            payload run (``benchmarks/bregman.py``; 10 learns the COM too slowly there).
        euclidean: Keep the quadratic term :math:`\\tfrac12 \\theta^T\\Gamma^{-1}\\theta`
            (``False``: the plain log-det law, one scalar gain :math:`\\gamma`).
    """

    name: ClassVar[str] = "bregman"
    owns_estimate: ClassVar[bool] = True
    options: ClassVar[tuple[str, ...]] = ("Gamma", "gamma", "euclidean")

    def __init__(self, Gamma: ArrayLike, *, gamma: float = 1000.0, euclidean: bool = True) -> None:
        self._given = Gamma
        given = np.asarray(Gamma, dtype=float)
        as_spd_matrix("Gamma", given, given.shape[0] if given.ndim else 1)  # sized by bind()
        self.Gamma: FloatArray = np.zeros((0, 0))
        self.gamma = as_positive_float("gamma", gamma)
        if not isinstance(euclidean, bool):
            raise InvalidValueError("euclidean", f"must be true or false, got {euclidean!r}")
        self.euclidean = euclidean
        self.bodies: tuple[tuple[str, slice], ...] = ()
        self._cache: tuple[Any, FloatArray] | None = None

    def bind(self, parameterization: Any) -> None:
        """Check that the parameters are whole bodies; size :math:`\\Gamma`.

        Raises:
            InvalidValueError: The parameterisation has no ``bodies`` covering its parameters.
        """
        p = len(parameterization.names)
        bodies = tuple(getattr(parameterization, "bodies", None) or ())
        covered = sorted(i for _, cut in bodies for i in range(p)[cut])
        whole = all(len(range(p)[cut]) == 10 for _, cut in bodies)
        if not bodies or covered != list(range(p)) or not whole:
            raise InvalidValueError(
                "parameterization",
                f"bregman needs --adapt standard or payload (parameters that are whole bodies);"
                f" {type(parameterization).__name__} has none",
            )
        self.bodies = bodies
        self._index = np.array([range(p)[cut] for _, cut in bodies], dtype=np.intp)
        self.Gamma = as_spd_matrix("Gamma", self._given, p)
        self.Gamma_inv = np.linalg.inv(self.Gamma) if self.euclidean else np.zeros((p, p))
        self._p = p
        # Flat positions of each body's 10 x 10 block in the p x p metric (no overlaps).
        self._blocks = (self._index[:, :, None] * p + self._index[:, None, :]).ravel()

    def state_size(self) -> int:
        """10 log-Cholesky coordinates per body."""
        return 10 * len(self.bodies)

    def check_prior(self, theta_hat0: ArrayLike) -> None:
        """Refuse an estimate with a body that is not physically consistent.

        Raises:
            InertiaError: A body's pseudo-inertia is not positive definite (named).
        """
        theta = np.asarray(theta_hat0, dtype=float)
        for name, cut in self.bodies:
            lowest = float(smallest_eigenvalue(theta[cut]))
            if not lowest > 0.0:
                raise InertiaError(
                    name,
                    f"the initial estimate is not physically consistent (smallest eigenvalue of"
                    f" its pseudo-inertia {lowest:.3g} <= 0); bregman needs every body's prior"
                    " to be a rigid body",
                )

    def initial_state(
        self, theta_hat0: FloatArray, q0: FloatArray, qdot0: FloatArray, parameterization: Any
    ) -> FloatArray:
        """The log-Cholesky coordinates of :math:`\\hat\\theta(0)` (checked consistent)."""
        self.check_prior(theta_hat0)
        return np.asarray(log_cholesky(pseudo_inertia(theta_hat0[self._index])).ravel())

    def _factors(self, state: FloatArray) -> tuple[FloatArray, FloatArray]:
        """:math:`L` and :math:`L^{-1}` of every body."""
        L = cholesky_factor(state.reshape(-1, 10))
        return L, np.asarray(np.linalg.inv(L), dtype=float)

    def _metric(self, L_inverse: FloatArray) -> FloatArray:
        """:math:`\\tfrac1\\gamma H + \\Gamma^{-1}` at the state's estimate."""
        H = log_det_metric(np.swapaxes(L_inverse, -1, -2) @ L_inverse)  # of Ĵ⁻¹ = L⁻ᵀL⁻¹
        metric = self.Gamma_inv.copy()
        metric.flat[self._blocks] += H.ravel() / self.gamma
        return metric

    def _state_rate(self, state: FloatArray, update: FloatArray) -> FloatArray:
        L, L_inverse = self._factors(state)
        return np.asarray(log_cholesky_rate(L, update[self._index], L_inverse).ravel())

    def rates(
        self, inputs: LawInput, theta_hat: FloatArray, state: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """:math:`\\dot{\\hat\\theta} = -(H/\\gamma + \\Gamma^{-1})^{-1} Y^T s` and ż."""
        L, L_inverse = self._factors(state)
        update = -np.linalg.solve(self._metric(L_inverse), inputs.Y.T @ inputs.s)
        state_rate = np.asarray(log_cholesky_rate(L, update[self._index], L_inverse).ravel())
        self._cache = (update, state_rate)
        return update, state_rate

    def follow(
        self, theta_hat: FloatArray, state: FloatArray, update: FloatArray, state_rate: FloatArray
    ) -> FloatArray:
        """:math:`\\dot z` of the final update (recomputed when a modification changed it)."""
        cache = self._cache
        if cache is not None and cache[0] is update and cache[1] is state_rate:
            return state_rate
        return self._state_rate(state, update)

    def estimate(self, theta_hat: FloatArray, state: FloatArray) -> FloatArray:
        """:math:`\\hat\\theta = \\pi(L L^T)` of the log-Cholesky state."""
        out = np.empty(self._p)
        out[self._index.ravel()] = from_log_cholesky(state.reshape(-1, 10)).ravel()
        return out

    def gain(self, theta_hat: FloatArray, state: FloatArray) -> FloatArray:
        """:math:`(H/\\gamma + \\Gamma^{-1})^{-1}`, the inverse metric."""
        return np.asarray(np.linalg.inv(self._metric(self._factors(state)[1])))

    def lyapunov(self, theta_hat: FloatArray, theta_true: FloatArray, state: FloatArray) -> float:
        """:math:`d_\\psi(\\theta \\| \\hat\\theta)` (``inf`` for a degenerate true body)."""
        L, inverse_L = self._factors(state)
        J_true = pseudo_inertia(theta_true[self._index])
        eigenvalues = np.linalg.eigvalsh(J_true)
        if np.any(eigenvalues[:, 0] <= _DEGENERATE * eigenvalues[:, -1]):
            return math.inf  # a true point mass, rod or plate: d_φ is infinite
        log_det_true = np.sum(np.log(eigenvalues), axis=-1)
        K = np.swapaxes(inverse_L, -1, -2) @ inverse_L
        log_det_hat = 2.0 * np.sum(np.log(np.diagonal(L, axis1=-2, axis2=-1)), axis=-1)
        trace = np.einsum("nij,nji->n", K, J_true)
        divergence = float(np.sum(log_det_hat - log_det_true + trace - 4.0)) / self.gamma
        tilde = self.estimate(theta_hat, state) - theta_true
        return divergence + 0.5 * float(tilde @ self.Gamma_inv @ tilde)

    def symbolic(self) -> Any:
        """The compiled form (:mod:`pinadapt.control.compiled`; the engine's ``bregman.c``).

        Values: :math:`\\gamma`, :math:`\\Gamma^{-1}` (zero without the Euclidean term), the
        bodies' parameter indices and the pseudo-inertia basis with its left inverse. The
        terms of :math:`V_\\theta` that depend on the truth alone (each true body's
        :math:`J`, :math:`\\log\\det J`, whether it is degenerate) are computed here, per
        payload segment (:meth:`truth_terms`).
        """
        from ...model.pseudo_inertia import FLAT_BASIS, FLAT_INVERSE
        from ..compiled import LawForm

        values = np.concatenate(
            [
                np.array([self.gamma, 0.0, 0.0, 0.0]),
                np.asarray(self.Gamma_inv, dtype=float).ravel(),
                self._index.astype(float).ravel(),
                FLAT_BASIS.ravel(),
                FLAT_INVERSE.ravel(),
            ]
        )
        nb = len(self.bodies)
        return LawForm(
            "bregman", values, {"NBODIES": nb}, self.state_size(),
            extras=self.truth_terms, n_extras=18 * nb,
        )  # fmt: skip

    def truth_terms(self, theta_true: FloatArray) -> FloatArray:
        """Per body: :math:`J(\\theta)` (16), :math:`\\log\\det J(\\theta)`, degenerate (0/1)."""
        J_true = pseudo_inertia(np.asarray(theta_true, dtype=float)[self._index])
        eigenvalues = np.linalg.eigvalsh(J_true)
        degenerate = eigenvalues[:, 0] <= _DEGENERATE * eigenvalues[:, -1]
        with np.errstate(invalid="ignore", divide="ignore"):
            log_det = np.sum(np.log(eigenvalues), axis=-1)
        rows = [
            np.concatenate((J.ravel(), [d, float(bad)]))
            for J, d, bad in zip(J_true, log_det, degenerate, strict=True)
        ]
        return np.concatenate(rows)
