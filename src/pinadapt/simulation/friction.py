r"""A plant with joint friction: viscous and smoothed Coulomb on top of any plant.

:math:`M \ddot q + C \dot q + g + \tau_f(\dot q) = \tau` with
:math:`\tau_f = F_v \dot q + F_c \tanh(\dot q / v_s)` per joint
(:func:`pinadapt.control.friction.friction_torque`, smoothing documented there).
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._validation import FloatArray, as_positive_float
from ..control.friction import (
    DEFAULT_SMOOTHING,
    FrictionParameterization,
    as_friction,
    friction_torque,
)
from ..exceptions import PinadaptWarning
from .plant import Plant

#: RK4's stability limit on the negative real axis: :math:`h |\lambda| \le 2.785`.
RK4_LIMIT = 2.785


class FrictionWarning(PinadaptWarning):
    """The plant's friction is too stiff for the integration step (the run will diverge)."""


def friction_rate(robot: Any, q: FloatArray, viscous: FloatArray) -> float:
    r"""The fastest decay rate [1/s] viscous friction gives the arm at ``q`` (a bound).

    The eigenvalues of :math:`M^{-1} F_v` are at most :math:`\lambda_{max}(M^{-1}) \max_j
    F_{v,j}` (equal for one coefficient on every joint). For the smoothed Coulomb term, whose
    slope at rest is :math:`F_c / v_s`, pass :math:`F_c / v_s` as ``viscous``.
    """
    import pinocchio as pin

    M = pin.crba(robot.model, robot.model.createData(), np.asarray(q, dtype=float))
    inverse = np.linalg.inv(0.5 * (M + M.T))
    largest = float(np.max(np.linalg.eigvalsh(0.5 * (inverse + inverse.T))))
    return largest * float(np.max(viscous))


def check_friction_step(robot: Any, q: FloatArray, plant: FrictionPlant, dt: float) -> None:
    r"""Warn (:class:`FrictionWarning`) where RK4 at ``dt`` [s] cannot integrate the friction.

    Viscous friction too stiff for the step diverges. With the smoothed Coulomb term the
    friction is stiffest at rest (slope :math:`F_v + F_c / v_s`) and saturates: too long a
    step makes a joint chatter within :math:`|\dot q| \lesssim v_s`, which on a light joint
    the closed loop can turn into a divergence (UR3, UR10 and z1 with 0.5 N·m·s/rad, 0.3 N·m
    and the default :math:`v_s` at dt = 1 ms: dt x rate 34 to 60, 12 to 22 times RK4's limit,
    diverge and run at dt = 0.1 ms; the Panda's 4.7, 1.7 times the limit, chatters but runs).
    """
    rate = friction_rate(robot, q, plant.viscous)
    if rate * dt > RK4_LIMIT:
        warnings.warn(
            f"the plant's viscous friction is too stiff for the RK4 step dt = {dt:g} s: it"
            f" damps the lightest joint at {rate:.3g} 1/s (dt x rate = {rate * dt:.3g} >"
            f" {RK4_LIMIT}), so the run will diverge; use dt <= {2.5 / rate:.2g} s, less"
            " viscous friction, or a model with its joints' armature (rotor inertia, which a"
            " URDF usually omits)",
            FrictionWarning,
            stacklevel=3,
        )
        return
    slope = friction_rate(robot, q, plant.viscous + plant.coulomb / plant.smoothing)
    if slope * dt > RK4_LIMIT:
        warnings.warn(
            f"the plant's friction is stiff at rest for the RK4 step dt = {dt:g} s: F_v + F_c /"
            f" v_s stiffens the lightest joint to {slope:.3g} 1/s (dt x rate = {slope * dt:.3g}"
            f" > {RK4_LIMIT}), so it chatters where it stops and the run can diverge; use"
            f" dt <= {2.5 / slope:.2g} s, or a wider smoothing (the setting friction_smoothing,"
            f" v_s = {plant.smoothing:g} rad/s now)",
            FrictionWarning,
            stacklevel=3,
        )


class FrictionPlant:
    """``plant`` with friction at every joint (everything else delegated to it).

    Args:
        plant: The frictionless arm.
        viscous: :math:`F_v` [N·m·s/rad, N·s/m], >= 0: one number or one per joint.
        coulomb: :math:`F_c` [N·m, N], >= 0.
        smoothing: :math:`v_s` [rad/s, m/s], > 0.
    """

    def __init__(
        self,
        plant: Plant,
        viscous: ArrayLike,
        coulomb: ArrayLike,
        *,
        smoothing: float = DEFAULT_SMOOTHING,
    ) -> None:
        self.plant = plant
        n = plant.nv
        self.viscous = as_friction(viscous, n, "viscous friction")
        self.coulomb = as_friction(coulomb, n, "Coulomb friction")
        self.smoothing = as_positive_float("friction smoothing", smoothing)

    @property
    def nq(self) -> int:
        """Configuration size."""
        return self.plant.nq

    @property
    def nv(self) -> int:
        """Number of joints."""
        return self.plant.nv

    @property
    def event_times(self) -> tuple[float, ...]:
        """The wrapped plant's."""
        return self.plant.event_times

    def friction(self, qdot: FloatArray) -> FloatArray:
        """:math:`\\tau_f(\\dot q)` [N·m, N]."""
        return friction_torque(qdot, self.viscous, self.coulomb, self.smoothing)

    def acceleration(
        self, t: float, q: FloatArray, qdot: FloatArray, tau: FloatArray
    ) -> FloatArray:
        """:math:`\\ddot q` under ``tau`` less the friction torque."""
        return self.plant.acceleration(t, q, qdot, tau - self.friction(qdot))

    def integrate(self, q: FloatArray, dq: FloatArray) -> FloatArray:
        """The wrapped plant's."""
        return self.plant.integrate(q, dq)

    def angles(self, q: FloatArray) -> FloatArray:
        """The wrapped plant's."""
        return self.plant.angles(q)

    def mass_matrix(self, t: float, q: FloatArray) -> FloatArray:
        """The wrapped plant's."""
        return self.plant.mass_matrix(t, q)

    def kinetic_energy(self, t: float, q: FloatArray, v: FloatArray) -> float:
        """The wrapped plant's."""
        return self.plant.kinetic_energy(t, q, v)

    def true_parameters(self, t: float, parameterization: Any) -> FloatArray | None:
        """The wrapped plant's, with this friction where ``parameterization`` models it.

        The viscous friction adds to the wrapped plant's joint damping (``plant.damping``).
        """
        if not isinstance(parameterization, FrictionParameterization):
            return self.plant.true_parameters(t, parameterization)
        inner = self.plant.true_parameters(t, parameterization.rigid)
        if inner is None:
            return None
        damping = np.asarray(getattr(self.plant, "damping", 0.0), dtype=float)
        return np.concatenate((inner, self.viscous + damping, self.coulomb))

    def symbolic(self) -> tuple[tuple[object, ...], FloatArray, Any]:
        """The compiled form (:mod:`pinadapt.simulation.compiled`): the wrapped plant's.

        The friction torque is taken from the torque (its coefficients and :math:`v_s` are
        values).

        Raises:
            NotImplementedError: The wrapped plant has no compiled form.
        """
        from ..control.compiled import not_compiled

        reason = not_compiled("plant", self.plant)
        if reason is not None:
            raise NotImplementedError(reason)
        key, values, build = self.plant.symbolic()  # type: ignore[attr-defined]
        size, n = np.asarray(values).size, self.nv
        extra = np.concatenate((self.viscous, self.coulomb, [self.smoothing]))

        def make(P: Any) -> Any:
            return _SymbolicFrictionPlant(
                build(P[:size]), P[size : size + n], P[size + n : size + 2 * n], P[size + 2 * n]
            )

        return (
            ("friction_plant", key),
            np.concatenate((np.asarray(values, dtype=float), extra)),
            make,
        )

    def __getattr__(self, name: str) -> Any:  # robot, robot_at, ... of the wrapped plant
        # Not the wrapped plant's own integrator (a MuJoCo plant's step): it has no friction.
        if name in ("plant", "step"):
            raise AttributeError(name)
        return getattr(self.plant, name)


class _SymbolicFrictionPlant:
    """A :class:`FrictionPlant` as CasADi expressions: the wrapped form, friction subtracted."""

    def __init__(self, inner: Any, viscous: Any, coulomb: Any, smoothing: Any) -> None:
        self.inner, self.viscous, self.coulomb, self.smoothing = inner, viscous, coulomb, smoothing
        for name in ("kinetic_energy", "integrate", "angles", "configuration"):
            if hasattr(inner, name):
                setattr(self, name, getattr(inner, name))

    def acceleration(self, t: Any, q: Any, qdot: Any, tau: Any) -> Any:
        """The wrapped plant's under :math:`\\tau - F_v \\dot q - F_c \\tanh(\\dot q / v_s)`."""
        import casadi as ca

        friction = self.viscous * qdot + self.coulomb * ca.tanh(qdot / self.smoothing)
        return self.inner.acceleration(t, q, qdot, tau - friction)
