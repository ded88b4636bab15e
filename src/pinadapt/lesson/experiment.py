r"""The lesson's experiment, exactly and on the physical planar 2R.

- :func:`lesson_experiment`: the lesson exactly (:math:`\theta`-space closed-form plant and
  regressor, its gains, bounds, :math:`\hat\theta(0)` and non-physical payload step).
- :func:`physical_lesson_experiment`: the same on ``robots/planar_2r.urdf`` through Pinocchio,
  adapting the 6 base parameters, with a physical payload (0.5 kg point mass at the tip of
  link 2 at 3 s). Its choices, derived from the lesson's values through
  :math:`\theta_L = T \theta_b`:

  * :math:`\Lambda, K_D`: the lesson's.
  * :math:`\hat\theta_b(0) = T^+ \hat\theta_L(0)` (least squares; the lesson's
    :math:`\hat\theta_2/\hat\theta_5` is not :math:`l_1/g`, so no arm matches it exactly).
  * :math:`\Gamma_b = T^+ \Gamma_L T^{+T} + 0.05 (I - T^+ T)`: the lesson's adaptation in
    the directions :math:`\theta_L` sees, a small gain on the two it does not
    (``link1.my``, ``link2.my``).
  * Bounds: the lesson's box mapped to the base parameters it determines
    (:data:`PHYSICAL_LOWER`, :data:`PHYSICAL_UPPER`), ±1 kg·m on the ``my`` terms.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import lesson
from .._validation import as_positive_float
from ..control.adaptation import make_law
from ..control.controller import SlotineLi
from ..control.parameterization import BaseParameterization, make_parameterization
from ..model.payload import PayloadEvent, point_mass
from ..model.robot import Robot
from ..simulation.experiment import Experiment, check_duration
from ..simulation.plant import PinocchioPlant
from .parameterization import LessonParameterization
from .plant import LessonPlant
from .trajectory import LessonTrajectory

#: Box of the planar 2R's base parameters for the physical replay, chosen by hand from the
#: lesson's box (with the lesson's g = 9.81): ``link1.mx + l1·link2.m`` = θ4/g, ``link1.my``
#: ±1 kg·m, ``link1.Izz + l1²·link2.m`` = θ1 − θ3 in [0.15, 7.95] kg·m² (the lesson's θ1 range
#: less a margin for θ3), ``link2.mx`` = θ5/g, ``link2.my`` ±1 kg·m, ``link2.Izz`` = θ3. The true
#: values before and after the 0.5 kg payload lie inside.
PHYSICAL_LOWER = np.array([1.0 / 9.81, -1.0, 0.15, 0.2 / 9.81, -1.0, 0.05])


PHYSICAL_UPPER = np.array([40.0 / 9.81, 1.0, 7.95, 15.0 / 9.81, 1.0, 3.0])


#: The physical payload of the replay: mass [kg] at the tip frame of link 2.
PHYSICAL_PAYLOAD_MASS = 0.5


def lesson_experiment(
    *, payload: bool = True, t_final: float = lesson.T_FINAL, dt: float = lesson.DT
) -> Experiment:
    """The lesson's experiment exactly, in :math:`\\theta`-space."""
    steps = ((lesson.PAYLOAD_TIME, lesson.THETA_STEP),) if payload else ()
    controller = SlotineLi(
        LessonParameterization(),
        Lambda=lesson.LAMBDA,
        K_D=lesson.K_D,
        Gamma=lesson.GAMMA,
        lower=lesson.THETA_MIN,
        upper=lesson.THETA_MAX,
    )
    return Experiment(
        name="lesson",
        plant=LessonPlant(lesson.THETA_NOMINAL, steps),
        controller=controller,
        trajectory=LessonTrajectory(),
        theta_hat0=lesson.THETA_HAT_0.copy(),
        t_final=check_duration(t_final),
        dt=as_positive_float("dt", dt),
        q0=lesson.Q0.copy(),
        lesson_map=np.eye(5),
        adapt="lesson",
    )


def physical_lesson_experiment(
    *,
    payload: bool = True,
    t_final: float = lesson.T_FINAL,
    dt: float = lesson.DT,
    payload_mass: float = PHYSICAL_PAYLOAD_MASS,
    law: str = "gradient",
    law_options: dict[str, Any] | None = None,
    adapt: str = "base",
    leakage: float = 0.0,
    dead_zone: float = 0.0,
) -> Experiment:
    """The lesson's experiment on ``robots/planar_2r.urdf`` with a physical payload.

    With ``adapt="standard"`` the 20 standard parameters adapt with
    :math:`\\Gamma_\\pi = K^+ \\Gamma_b K^{+T} + 0.05 (I - K^+ K)` and
    :math:`\\hat\\pi(0) = K^+ \\hat\\theta_b(0)` (no box), so that with the gradient law the
    base parameters :math:`K \\hat\\pi` move exactly as in the base run; with
    ``adapt="payload"`` only the payload's 10 parameters at the tip adapt (the arm is known).
    ``law``, ``law_options``, ``leakage`` and ``dead_zone`` are as in
    :func:`~pinadapt.arm_experiment`; the law's gain defaults to the mapped lesson's.
    """
    robot = Robot.from_example("planar_2r")
    base = BaseParameterization(robot)
    T = base.base.express(lesson.parameter_map(robot))
    T_pinv = np.linalg.pinv(T)
    Gamma = T_pinv @ lesson.GAMMA @ T_pinv.T + 0.05 * (np.eye(T.shape[1]) - T_pinv @ T)
    Gamma = 0.5 * (Gamma + Gamma.T)
    theta0 = T_pinv @ lesson.THETA_HAT_0
    lower: Any = PHYSICAL_LOWER
    upper: Any = PHYSICAL_UPPER
    lesson_map: Any = T
    parameterization = make_parameterization(adapt, robot, payload_link="tip", base=base.base)
    if adapt == "standard":
        K_pinv = np.linalg.pinv(base.base.K)
        Gamma = K_pinv @ Gamma @ K_pinv.T + 0.05 * (np.eye(K_pinv.shape[0]) - K_pinv @ base.base.K)
        Gamma = 0.5 * (Gamma + Gamma.T)
        theta0, lower, upper = K_pinv @ theta0, None, None
        lesson_map = lesson.parameter_map(robot)
    elif adapt == "payload":
        theta0 = np.asarray(parameterization.default_prior(), dtype=float)  # type: ignore[attr-defined]
        Gamma, lower, upper, lesson_map = np.eye(theta0.size), None, None, None
    controller = SlotineLi(
        parameterization,
        Lambda=lesson.LAMBDA,
        K_D=lesson.K_D,
        law=make_law(law, Gamma=Gamma, options=law_options, leakage=leakage, dead_zone=dead_zone),
        lower=lower,
        upper=upper,
    )
    check_prior = getattr(controller.law, "check_prior", None)
    if check_prior is not None:
        check_prior(theta0)  # bregman: a body of the prior that is not physical is named
    event = None
    if payload:
        event = PayloadEvent(lesson.PAYLOAD_TIME, point_mass(payload_mass, "tip"))
    return Experiment(
        name="physical",
        plant=PinocchioPlant(robot, [event] if event else []),
        controller=controller,
        trajectory=LessonTrajectory(),
        theta_hat0=theta0,
        t_final=check_duration(t_final),
        dt=as_positive_float("dt", dt),
        q0=lesson.Q0.copy(),
        robot=robot,
        payload=event,
        lesson_map=lesson_map,
        adapt=adapt,
    )
