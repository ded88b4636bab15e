r"""The information matrix of a regressor along a motion, and the scales that make it unit-free.

Along a motion :math:`(q, \dot q, \ddot q)(t)`, the (Fisher) information of the torques about
the parameters is

.. math:: W = \int_0^T Y^T(q, \dot q, \dot q, \ddot q)\, P\, Y(q, \dot q, \dot q, \ddot q)\,dt,

with an optional weight :math:`P` (the identity; :math:`K_D^{-1}` for the adaptation rates of
:mod:`pinadapt.control.gains`). It is the matrix of the persistent-excitation condition
:math:`\int_t^{t+T} Y^T Y\, d\sigma \ge \alpha I` (Slotine & Li 1991, *Applied Nonlinear
Control*, §8.7) and the one exciting trajectories condition (Swevers et al. 1997). The
integral is a sum over samples, each weighted by the time step between them (trapezoid rule).

Base parameters mix units (kg, kg·m, kg·m²), so the eigenvalues of :math:`W` are meaningless
until the parameters are scaled: each one gets a size
:math:`\sigma_j`, and :math:`S W S` (:math:`S = \mathrm{diag}(\sigma)`) is the information
per *relative* change of each parameter, in N²·m²·s.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .._validation import FloatArray
from ..exceptions import DimensionError, InvalidValueError
from ..model.robot import Robot
from .parameterization import Parameterization


def regressor_stack(
    robot: Robot,
    parameterization: Parameterization,
    q: ArrayLike,
    qdot: ArrayLike,
    qddot: ArrayLike,
) -> FloatArray:
    """:math:`Y(q_k, \\dot q_k, \\dot q_k, \\ddot q_k)` at each sample, ``samples x nv x p``.

    Args:
        robot: The arm (maps joint coordinates to configurations).
        parameterization: The regressor.
        q: Joint coordinates [rad, m], ``samples x nv``.
        qdot: Velocities [rad/s, m/s], same shape.
        qddot: Accelerations [rad/s², m/s²], same shape.
    """
    Q, V, A = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, qdot, qddot))
    if Q.shape[1] != robot.nv or Q.shape != V.shape or Q.shape != A.shape:
        raise DimensionError("q, qdot, qddot", (Q.shape[0], robot.nv), V.shape)
    if not (np.all(np.isfinite(Q)) and np.all(np.isfinite(V)) and np.all(np.isfinite(A))):
        raise InvalidValueError("motion", "must be finite")
    stack = np.empty((Q.shape[0], robot.nv, len(parameterization.names)))
    for k in range(Q.shape[0]):
        stack[k] = parameterization(robot.configuration(Q[k]), V[k], V[k], A[k])
    return stack


def sample_weights(t: ArrayLike) -> FloatArray:
    """Trapezoid weights [s] of samples at increasing times ``t``.

    :math:`\\int f\\,dt \\approx \\sum_k w_k f(t_k)`.
    """
    times = np.asarray(t, dtype=float)
    if times.ndim != 1 or times.size < 2 or np.any(np.diff(times) <= 0):
        raise InvalidValueError("t", "must be at least 2 increasing times")
    steps = np.diff(times)
    weights = np.zeros(times.size)
    weights[:-1] += 0.5 * steps
    weights[1:] += 0.5 * steps
    return weights


def information(
    stack: FloatArray, weights: FloatArray, weight: FloatArray | None = None
) -> FloatArray:
    """:math:`W = \\sum_k w_k Y_k^T P Y_k` from a regressor stack (``P`` = ``weight`` or I)."""
    root = np.sqrt(np.asarray(weights, dtype=float))[:, None, None]
    rows = (stack * root).reshape(-1, stack.shape[2])
    if weight is None:
        return rows.T @ rows
    weighted = (np.asarray(weight, dtype=float) @ stack * root).reshape(-1, stack.shape[2])
    return rows.T @ weighted


def parameter_scales(
    robot: Robot, nominal: ArrayLike, names: tuple[str, ...], *, floor: float = 0.01
) -> FloatArray:
    r"""A size :math:`\sigma_j` for each parameter, in its own unit.

    .. math:: \sigma_j = |\theta_{0,j}| + \text{floor}\cdot \max_{l:\,k_l = k_j}
       |\theta_{0,l}|,

    with :math:`\theta_0` the nominal values and :math:`k_j` = 0, 1, 2 for a mass, a first
    moment and an inertia (read from the parameter's leading term: ``m``; ``mx, my, mz``;
    ``I..``): the floor keeps parameters that are nominally zero (a centred link's first
    moment) at ``floor`` times the largest parameter of their unit. Where every parameter of
    a unit is zero, :math:`m L^{k_j}` (the arm's mass [kg] and reach [m]) stands for that
    largest one.
    """
    theta0 = np.abs(np.asarray(nominal, dtype=float))
    if theta0.shape != (len(names),):
        raise DimensionError("nominal", (len(names),), theta0.shape)
    powers = np.array([_length_power(name) for name in names])
    sizes = np.empty(theta0.size)
    for power in (0, 1, 2):
        same = powers == power
        if not np.any(same):
            continue
        largest = float(np.max(theta0[same]))
        if largest <= 0.0:
            largest = max(robot.total_mass(), 1e-6) * max(arm_reach(robot), 1e-3) ** power
        sizes[same] = theta0[same] + floor * largest
    return sizes


def arm_reach(robot: Robot) -> float:
    """Largest distance of a frame from the base at the neutral configuration [m]."""
    import pinocchio as pin

    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, robot.neutral())
    return float(max(np.linalg.norm(placement.translation) for placement in data.oMf))


def _length_power(name: str) -> int:
    """0 for a mass, 1 for a first moment, 2 for an inertia, from a parameter's leading term."""
    lead = name.split(" ")[0].lstrip("-")
    short = lead.split("·")[-1].rsplit(".", 1)[-1]
    if short.startswith("I"):
        return 2
    if short in {"mx", "my", "mz"}:
        return 1
    return 0
