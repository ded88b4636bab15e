r"""The lesson's reference case: a planar 2R arm in the 5-parameter form :math:`\theta`.

Chapter 25, Lesson 1 ("Adaptive Control for Robot Manipulators with Uncertain Inertia")
writes the two-link arm as

.. math::
   M = \begin{bmatrix}\theta_1 + 2\theta_2 c_2 & \theta_3 + \theta_2 c_2\\
       \theta_3 + \theta_2 c_2 & \theta_3\end{bmatrix},\quad
   C = \begin{bmatrix}-\theta_2 s_2 \dot q_2 & -\theta_2 s_2(\dot q_1 + \dot q_2)\\
       \theta_2 s_2 \dot q_1 & 0\end{bmatrix},\quad
   g = \begin{bmatrix}\theta_4 c_1 + \theta_5 c_{12}\\ \theta_5 c_{12}\end{bmatrix}.

This module holds those closed forms, the lesson's regressor, and the data of its numerical
experiment (trajectory, gains, bounds, :math:`\hat\theta(0)`, payload schedule), used by the
exact replay and by the tests. Physically, :math:`\theta_2 = m_2 l_1 l_{c2}` and
:math:`\theta_5 = m_2 l_{c2} g` are one parameter scaled twice, so :math:`\theta` is not a
base-parameter set, and the lesson's payload step is not realisable on one arm (see
``robots/README.md``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from .._validation import FloatArray
from ..exceptions import PinadaptError
from ..model.robot import Robot

#: Gravity the lesson's θ4, θ5 are scaled with [m/s²].
GRAVITY = 9.81
#: Integration step [s] and duration [s] of the experiment.
DT = 1.0e-3
T_FINAL = 8.0
#: Time at which the payload changes the true parameters [s].
PAYLOAD_TIME = 3.0

LAMBDA = np.diag([5.0, 5.0])
K_D = np.diag([20.0, 15.0])
GAMMA = np.diag([2.0, 1.0, 1.5, 0.05, 0.05])
THETA_MIN = np.array([0.20, 0.05, 0.05, 1.0, 0.20])
THETA_MAX = np.array([8.00, 3.00, 3.00, 40.0, 15.0])

#: True parameters before the payload, and the lesson's (non-physical) step at PAYLOAD_TIME.
THETA_NOMINAL = np.array([3.0, 0.8, 0.7, 19.0, 5.0])
THETA_STEP = np.array([0.8, 0.2, 0.3, 0.0, 2.0])
#: Initial estimate and initial state of the experiment.
THETA_HAT_0 = np.array([2.0, 0.5, 0.5, 12.0, 3.0])
Q0 = np.zeros(2)
QDOT0 = np.zeros(2)

PARAMETER_NAMES = ("theta1", "theta2", "theta3", "theta4", "theta5")


def desired_trajectory(
    t: float, sin: Callable[[Any], Any] = math.sin, cos: Callable[[Any], Any] = math.cos
) -> tuple[Any, Any, Any]:
    """The lesson's :math:`q_d = [0.6 \\sin 0.7t,\\ 0.5 \\cos 0.5t]` [rad] and its derivatives.

    With ``sin``/``cos`` from another library (e.g. CasADi's) it gives lists of its
    expressions instead of arrays.
    """
    s1, c1 = sin(0.7 * t), cos(0.7 * t)
    s2, c2 = sin(0.5 * t), cos(0.5 * t)
    parts = ([0.6 * s1, 0.5 * c2], [0.42 * c1, -0.25 * s2], [-0.294 * s1, -0.125 * c2])
    if sin is math.sin:
        return tuple(np.array(p) for p in parts)  # type: ignore[return-value]
    return parts


def true_parameters(t: float) -> FloatArray:
    """The lesson's true :math:`\\theta(t)`: nominal, plus the step from ``PAYLOAD_TIME`` on."""
    return THETA_NOMINAL + THETA_STEP if t >= PAYLOAD_TIME else THETA_NOMINAL.copy()


def mass_entries(q: Any, theta: Any, cos: Callable[[Any], Any] = math.cos) -> list[list[Any]]:
    """The entries of :math:`M(q)` (any scalar type: floats, CasADi expressions)."""
    c2 = cos(q[1])
    off = theta[2] + theta[1] * c2
    return [[theta[0] + 2.0 * theta[1] * c2, off], [off, theta[2]]]


def coriolis_entries(
    q: Any, qdot: Any, theta: Any, sin: Callable[[Any], Any] = math.sin
) -> list[list[Any]]:
    """The entries of :math:`C(q, \\dot q)`."""
    h = theta[1] * sin(q[1])
    return [[-h * qdot[1], -h * (qdot[0] + qdot[1])], [h * qdot[0], 0.0]]


def gravity_entries(q: Any, theta: Any, cos: Callable[[Any], Any] = math.cos) -> list[Any]:
    """The entries of :math:`g(q)` [N·m]."""
    c12 = cos(q[0] + q[1])
    return [theta[3] * cos(q[0]) + theta[4] * c12, theta[4] * c12]


def regressor_entries(
    q: Any,
    qdot: Any,
    v: Any,
    a: Any,
    sin: Callable[[Any], Any] = math.sin,
    cos: Callable[[Any], Any] = math.cos,
) -> list[list[Any]]:
    """The entries of the lesson's 2 x 5 :math:`Y`."""
    c2, s2 = cos(q[1]), sin(q[1])
    c1, c12 = cos(q[0]), cos(q[0] + q[1])
    return [
        [
            a[0],
            2.0 * c2 * a[0] + c2 * a[1] - s2 * qdot[1] * v[0] - s2 * (qdot[0] + qdot[1]) * v[1],
            a[1],
            c1,
            c12,
        ],
        [0.0, c2 * a[0] + s2 * qdot[0] * v[0], a[0] + a[1], 0.0, c12],
    ]


def mass_matrix(q: FloatArray, theta: FloatArray) -> FloatArray:
    """:math:`M(q)` of the closed form."""
    return np.array(mass_entries(q, theta))


def coriolis_matrix(q: FloatArray, qdot: FloatArray, theta: FloatArray) -> FloatArray:
    """:math:`C(q, \\dot q)` of the closed form (Christoffel-consistent)."""
    return np.array(coriolis_entries(q, qdot, theta))


def gravity_vector(q: FloatArray, theta: FloatArray) -> FloatArray:
    """:math:`g(q)` of the closed form [N·m]."""
    return np.array(gravity_entries(q, theta))


def regressor(q: FloatArray, qdot: FloatArray, v: FloatArray, a: FloatArray) -> FloatArray:
    """The lesson's 2 x 5 :math:`Y` with :math:`Y\\theta = M a + C(q, \\dot q) v + g`."""
    return np.array(regressor_entries(q, qdot, v, a))


def parameter_map(robot: Robot) -> FloatArray:
    r"""The 5 x p matrix :math:`L` with :math:`\theta = L \pi` for a planar 2R ``robot``.

    For an arm built like ``robots/planar_2r.urdf`` (two parallel revolute joints, each link
    frame's x axis along the link, the second joint at distance :math:`l_1` along the first
    link, gravity in the plane of motion):
    :math:`\theta_1 = I_{zz,1} + I_{zz,2} + m_2 l_1^2`, :math:`\theta_2 = l_1\, m x_2`,
    :math:`\theta_3 = I_{zz,2}`, :math:`\theta_4 = g (m x_1 + m_2 l_1)`,
    :math:`\theta_5 = g\, m x_2`, with inertias about the joint axes.

    Raises:
        PinadaptError: ``robot`` is not a two-joint arm.
    """
    if robot.n_bodies != 2:
        raise PinadaptError(f"the lesson's θ describes a 2-joint arm; {robot.name} has {robot.nv}")
    l1 = float(np.linalg.norm(robot.model.jointPlacements[2].translation))
    g = float(np.linalg.norm(robot.gravity))
    names = robot.parameter_names
    index = {name: i for i, name in enumerate(names)}
    body1, body2 = robot.body_names
    L = np.zeros((5, len(names)))
    L[0, index[f"{body1}.Izz"]] = 1.0
    L[0, index[f"{body2}.Izz"]] = 1.0
    L[0, index[f"{body2}.m"]] = l1**2
    L[1, index[f"{body2}.mx"]] = l1
    L[2, index[f"{body2}.Izz"]] = 1.0
    L[3, index[f"{body1}.mx"]] = g
    L[3, index[f"{body2}.m"]] = g * l1
    L[4, index[f"{body2}.mx"]] = g
    return L
