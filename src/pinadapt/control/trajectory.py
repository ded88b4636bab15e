r"""Desired trajectories :math:`q_d(t)`, with exact first and second derivatives.

Trajectories are given in joint coordinates (size ``nv``: angles [rad] and displacements
[m]); ``Robot.configuration`` maps them to configurations, so a continuous joint's angle
becomes its (cos, sin) pair.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from .._validation import FloatArray, as_positive_float, as_vector
from ..exceptions import DimensionError, InvalidValueError


class TrajectoryPoint(NamedTuple):
    """Desired joint coordinates and their time derivatives at one instant.

    Attributes:
        q: Position [rad, m].
        qdot: Velocity [rad/s, m/s].
        qddot: Acceleration [rad/s², m/s²].
    """

    q: FloatArray
    qdot: FloatArray
    qddot: FloatArray


@runtime_checkable
class Trajectory(Protocol):
    """Anything that gives :class:`TrajectoryPoint` at a time ``t`` [s]."""

    @property
    def nv(self) -> int:
        """Number of joints."""
        ...

    def __call__(self, t: float) -> TrajectoryPoint:
        """Desired position, velocity and acceleration at ``t``."""
        ...


class ConstantPosture:
    """Hold one posture: :math:`q_d = q^*`, :math:`\\dot q_d = \\ddot q_d = 0`.

    Args:
        posture: Joint coordinates [rad, m].
    """

    def __init__(self, posture: ArrayLike) -> None:
        self.posture = as_vector("posture", posture)
        self.nv = self.posture.shape[0]
        self._zero = np.zeros(self.nv)

    def __call__(self, t: float) -> TrajectoryPoint:
        """The posture, zero velocity and acceleration."""
        return TrajectoryPoint(self.posture.copy(), self._zero.copy(), self._zero.copy())

    def symbolic(self) -> tuple[tuple[object, ...], FloatArray, Callable[[Any], Any]]:
        """The compiled form (see :mod:`pinadapt.simulation.compiled`): the posture as values."""
        n = self.nv

        def build(P: Any) -> Callable[[Any], Any]:
            import casadi as ca

            return lambda t: (P[:n], ca.SX.zeros(n), ca.SX.zeros(n))

        return ("constant_posture", n), self.posture.copy(), build


class SumOfSines:
    r"""A finite Fourier series per joint, the usual exciting trajectory of identification.

    .. math:: q_{d,i}(t) = o_i + \sum_k A_{ik} \sin(\omega_{ik} t + \phi_{ik})

    Args:
        offset: Posture :math:`o` the motion is centred on [rad, m], size ``nv``.
        amplitudes: :math:`A`, ``nv`` x ``m`` (or size ``nv`` for one harmonic) [rad, m].
        frequencies: :math:`\omega` [rad/s], same shape as ``amplitudes`` (or broadcastable).
        phases: :math:`\phi` [rad], same shape (default zero).
    """

    def __init__(
        self,
        offset: ArrayLike,
        amplitudes: ArrayLike,
        frequencies: ArrayLike,
        phases: ArrayLike | None = None,
    ) -> None:
        self.offset = as_vector("offset", offset)
        self.nv = self.offset.shape[0]
        A = _array("amplitudes", amplitudes)
        one_harmonic = A.ndim == 1
        if one_harmonic:
            A = A[:, None]
        if A.ndim != 2 or A.shape[0] != self.nv:
            raise DimensionError("amplitudes", (self.nv, -1), A.shape)
        w = _shaped("frequencies", frequencies, A.shape, one_harmonic)
        phi = _shaped("phases", 0.0 if phases is None else phases, A.shape, one_harmonic)
        for name, array in (("amplitudes", A), ("frequencies", w), ("phases", phi)):
            if not np.all(np.isfinite(array)):
                raise InvalidValueError(name, "must be finite")
        self.amplitudes, self.frequencies, self.phases = A, w, phi
        # Flattened so that one call is a few vector operations: with the selection matrix
        # S (joint i sums its own harmonics), q = o + (S·A) sin, q̇ = (S·Aω) cos, q̈ = -(S·Aω²) sin.
        n, m = A.shape
        select = np.kron(np.eye(n), np.ones((1, m)))
        self._w, self._phi = w.ravel(), phi.ravel()
        self._sin_rows = np.vstack([select * A.ravel(), -select * (A * w * w).ravel()])
        self._cos_rows = select * (A * w).ravel()

    @classmethod
    def exciting(
        cls,
        posture: ArrayLike,
        amplitude: ArrayLike,
        *,
        base_frequency: float = 0.5,
        harmonics: int = 3,
        seed: int = 0,
    ) -> SumOfSines:
        """An exciting trajectory: ``harmonics`` sines per joint around ``posture``.

        Joint ``i`` uses the frequencies :math:`\\omega_0 (1 + i/n) k`, k = 1..harmonics, with
        amplitudes ``amplitude[i] / k`` scaled so that :math:`|q_i - o_i| \\le` amplitude[i],
        and seeded random phases.

        Args:
            posture: Centre posture [rad, m].
            amplitude: Largest excursion from it per joint (scalar or size ``nv``) [rad, m].
            base_frequency: :math:`\\omega_0` [rad/s].
            harmonics: Number of sines per joint.
            seed: Seed of the phases.
        """
        centre = as_vector("posture", posture)
        n = centre.shape[0]
        reach = as_vector("amplitude", amplitude, n)
        if np.any(reach < 0):
            raise InvalidValueError("amplitude", "must be >= 0")
        w0 = as_positive_float("base_frequency", base_frequency)
        if harmonics < 1:
            raise InvalidValueError("harmonics", f"must be >= 1, got {harmonics}")
        k = np.arange(1, harmonics + 1, dtype=float)
        weights = (1.0 / k) / np.sum(1.0 / k)
        A = reach[:, None] * weights[None, :]
        w = w0 * (1.0 + np.arange(n, dtype=float)[:, None] / n) * k[None, :]
        phi = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, size=A.shape)
        return cls(centre, A, w, phi)

    def __call__(self, t: float) -> TrajectoryPoint:
        """Desired position, velocity and acceleration at ``t``."""
        arg = self._w * t + self._phi
        from_sin = self._sin_rows @ np.sin(arg)
        n = self.nv
        return TrajectoryPoint(
            self.offset + from_sin[:n], self._cos_rows @ np.cos(arg), from_sin[n:]
        )

    def symbolic(self) -> tuple[tuple[object, ...], FloatArray, Callable[[Any], Any]]:
        """The compiled form (see :mod:`pinadapt.simulation.compiled`).

        Offsets, amplitudes, frequencies and phases are runtime values; each joint sums its
        own harmonics (the same terms as :meth:`__call__`'s selection products).
        """
        n, m = self.amplitudes.shape
        A, w = self.amplitudes, self.frequencies
        values = np.concatenate(
            [self.offset, self._w, self._phi, A.ravel(), (A * w).ravel(), (-(A * w * w)).ravel()]
        )

        def build(P: Any) -> Callable[[Any], Any]:
            import casadi as ca

            def part(i: int) -> Any:
                return P[n + i * n * m : n + (i + 1) * n * m]

            freq, phase, amp, amp_w, amp_w2 = (part(i) for i in range(5))

            def desired(t: Any) -> Any:
                arg = freq * t + phase
                sin, cos = ca.sin(arg), ca.cos(arg)
                rows = [range(i * m, (i + 1) * m) for i in range(n)]
                q = [P[i] + _sum(amp[k] * sin[k] for k in rows[i]) for i in range(n)]
                qdot = [_sum(amp_w[k] * cos[k] for k in rows[i]) for i in range(n)]
                qddot = [_sum(amp_w2[k] * sin[k] for k in rows[i]) for i in range(n)]
                return ca.vertcat(*q), ca.vertcat(*qdot), ca.vertcat(*qddot)

            return desired

        return ("sum_of_sines", n, m), values, build


def _sum(terms: Any) -> Any:
    total = None
    for term in terms:
        total = term if total is None else total + term
    return total


def _array(name: str, value: ArrayLike) -> FloatArray:
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidValueError(name, "must be a rectangular array of numbers") from None


def _shaped(name: str, value: ArrayLike, shape: tuple[int, ...], one_harmonic: bool) -> FloatArray:
    """``value`` broadcast to the amplitudes' shape (a per-joint vector when they are 1-D)."""
    array = _array(name, value)
    if one_harmonic and array.ndim == 1:
        array = array[:, None]
    try:
        return np.broadcast_to(array, shape).copy()
    except ValueError:
        raise DimensionError(name, shape, array.shape) from None
