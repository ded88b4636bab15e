r"""A loop like the robot's: the options that turn an experiment into a hardware-like run.

:class:`LoopOptions` gathers them; :func:`with_loop` applies them to an
:class:`~pinadapt.simulation.experiment.Experiment`:

- **sampled control** (``control_rate``, ``discrete_update``, ``delay``; the deployable
  :class:`~pinadapt.control.digital.DigitalController`),
- **sensors** (``position_noise``, ``encoder_counts``, ``noise_seed``; ``velocity_filter``
  and ``velocity_filter_order`` of the controller's filtered differentiator), which need a
  control rate,
- **actuators** (``torque_limits``: ``"urdf"`` for the URDF's ``effort`` limits, a number, one
  per joint, or a joint-name mapping; ``saturation_aware``;
  :mod:`pinadapt.control.actuators`),
- **the law's regressor** (``adaptation_acceleration``: the desired acceleration instead of
  the reference one, by default where the measured positions are noisy, except for the
  composite law and ``none``: :meth:`LoopOptions.law_acceleration`),
- **friction** in the plant (``friction``: ``(viscous, coulomb)`` for all joints or a mapping
  joint name → ``(viscous, coulomb)``; ``friction_smoothing``) and, with ``adapt_friction``,
  in the controller (:class:`~pinadapt.control.friction.FrictionParameterization`; the
  friction estimates start at 0, are kept >= 0 by the box, and get the gain rule of
  :func:`~pinadapt.control.gains.suggest_gains` with :math:`\rho = 1` 1/s:
  :math:`\Gamma_{jj} = 1 / \overline{(Y_f^T K_D^{-1} Y_f)_{jj}}` along the desired motion).

With every option left at its default, :func:`with_loop` returns the experiment unchanged.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from .._validation import FloatArray
from ..control.actuators import as_torque_limits, effort_limits
from ..control.adaptation import Gradient, make_law
from ..control.armature import ArmatureParameterization, armature_gains
from ..control.controller import SlotineLi
from ..control.friction import FrictionParameterization, as_friction
from ..exceptions import InvalidValueError, UnknownNameError
from .friction import FrictionPlant, check_friction_step
from .options import LoopOptions

if TYPE_CHECKING:
    from .experiment import Experiment

__all__ = ["LoopOptions", "friction_arrays", "with_loop"]


def with_loop(experiment: Experiment, options: LoopOptions) -> Experiment:
    """``experiment`` with ``options`` applied (unchanged when all are at their defaults).

    Raises:
        InvalidValueError: Torque limits from a URDF on an arm without one, bad values.
        UnknownNameError: A joint name the arm does not have.
    """
    if options.is_default() or experiment.loop == options:
        return experiment
    if experiment.loop is not None:
        raise InvalidValueError(
            "loop", "the experiment already runs in a loop of its own: apply one loop, once"
        )
    names = _joint_names(experiment)
    plant: Any = experiment.plant
    if options.friction is not None:
        viscous, coulomb = friction_arrays(options.friction, names)
        plant = FrictionPlant(plant, viscous, coulomb, smoothing=options.friction_smoothing)
        if experiment.robot is not None:
            q0 = experiment.robot.configuration(experiment.trajectory(0.0).q)
            check_friction_step(experiment.robot, q0, plant, experiment.dt)
    limits = _limits(options.torque_limits, experiment, names)
    controller, theta0, lesson_map = experiment.controller, experiment.theta_hat0, None
    extended = _extended(experiment, options)
    acceleration = _acceleration(controller, options)
    rebuild = acceleration != controller.adaptation_acceleration
    if limits is not None or extended is not None or rebuild:
        parameterization, law, theta0, lower, upper = extended or (
            controller.parameterization, controller.law, theta0, controller.lower,
            controller.upper,
        )  # fmt: skip
        aware = options.saturation_aware if limits is not None else controller.saturation_aware
        controller = SlotineLi(
            parameterization, Lambda=controller.Lambda, K_D=controller.K_D, law=law,
            lower=lower, upper=upper,
            torque_limits=limits if limits is not None else controller.torque_limits,
            saturation_aware=aware, adaptation_acceleration=acceleration,
        )  # fmt: skip
    if experiment.lesson_map is not None:  # friction and armature are not in the lesson's θ
        added = theta0.size - experiment.theta_hat0.size
        lesson_map = np.hstack(
            (experiment.lesson_map, np.zeros((experiment.lesson_map.shape[0], added)))
        )
    sampling = options.sampling()
    return dataclasses.replace(
        experiment,
        lesson_map=lesson_map,
        plant=plant,
        controller=controller,
        theta_hat0=theta0,
        sampling=sampling,
        sensors=options.sensors() if sampling is not None else None,
        loop=options,
    )


def _extended(experiment: Experiment, options: LoopOptions) -> tuple[Any, ...] | None:
    """The parameterisation, law, estimate and box with armature and friction columns added.

    ``None`` when neither is adapted. Each joint's armature and friction start from the
    experiment's ``initial`` values (an identified model's), else 0; they are kept >= 0.
    """
    if not (options.adapt_armature or options.adapt_friction):
        return None
    controller = experiment.controller
    parameterization, gains = controller.parameterization, []
    initial = experiment.initial or {}
    starts = []
    n = controller.K_D.shape[0]
    if options.adapt_armature:
        parameterization = ArmatureParameterization(parameterization)
        accelerations = _samples(experiment, "qddot")
        gains.append(armature_gains(accelerations, controller.K_D))
        starts.append(np.asarray(initial.get("armature", np.zeros(n)), dtype=float))
    if options.adapt_friction:
        parameterization = FrictionParameterization(
            parameterization, smoothing=options.friction_smoothing
        )
        gains.append(_friction_gains(experiment, parameterization))
        starts.append(np.asarray(initial.get("viscous", np.zeros(n)), dtype=float))
        starts.append(np.asarray(initial.get("coulomb", np.zeros(n)), dtype=float))
    added = np.concatenate(gains)
    old = _gain(controller, experiment.theta_hat0)
    Gamma = np.block(
        [
            [old, np.zeros((old.shape[0], added.size))],
            [np.zeros((added.size, old.shape[0])), np.diag(added)],
        ]
    )
    law = _law_with_gain(controller.law, Gamma)
    theta0 = np.concatenate((experiment.theta_hat0, *starts))
    lower = np.concatenate((controller.lower, np.zeros(added.size)))
    upper = np.concatenate((controller.upper, np.full(added.size, np.inf)))
    return parameterization, law, theta0, lower, upper


def _gain(controller: SlotineLi, theta0: FloatArray) -> FloatArray:
    """The law's gain at the start (:math:`\\Gamma`, or :math:`P(0)`)."""
    q0 = np.asarray(controller.parameterization.robot.neutral()) if hasattr(
        controller.parameterization, "robot"
    ) else np.zeros(controller.parameterization.nq)  # fmt: skip
    state = controller.initial_state(theta0, q0, np.zeros(controller.K_D.shape[0]))
    return np.asarray(controller.law.gain(theta0, state), dtype=float)


def _samples(experiment: Experiment, part: str) -> FloatArray:
    """The desired motion's ``q``, ``qdot`` or ``qddot`` at 200 times over the run."""
    times = np.linspace(0.0, max(experiment.t_final, 1.0), 200)
    return np.array([getattr(experiment.trajectory(float(t)), part) for t in times])


def friction_arrays(spec: Any, joint_names: tuple[str, ...]) -> tuple[FloatArray, FloatArray]:
    """``(viscous, coulomb)`` per joint from a pair (all joints) or a joint-name mapping.

    Raises:
        UnknownNameError: A mapping names a joint the arm does not have.
        InvalidValueError: Negative or malformed values.
    """
    n = len(joint_names)
    if isinstance(spec, Mapping):
        viscous, coulomb = np.zeros(n), np.zeros(n)
        for name, pair in spec.items():
            if name not in joint_names:
                raise UnknownNameError("joint", str(name), joint_names)
            v, c = _pair(f"friction of {name}", pair)
            viscous[joint_names.index(name)], coulomb[joint_names.index(name)] = v, c
        return viscous, coulomb
    v, c = _pair("friction", spec)
    return as_friction(np.full(n, v), n, "viscous friction"), as_friction(
        np.full(n, c), n, "Coulomb friction"
    )


def _pair(name: str, value: Any) -> tuple[float, float]:
    try:
        v, c = (float(x) for x in value)
    except (TypeError, ValueError):
        raise InvalidValueError(name, f"must be [viscous, coulomb], got {value!r}") from None
    if not (v >= 0.0 and c >= 0.0 and np.isfinite(v) and np.isfinite(c)):
        raise InvalidValueError(name, f"must be finite and >= 0, got [{v}, {c}]")
    return v, c


def _joint_names(experiment: Experiment) -> tuple[str, ...]:
    robot = experiment.robot
    if robot is not None:
        return tuple(robot.joint_names)
    return tuple(f"joint{i + 1}" for i in range(experiment.plant.nv))


def _acceleration(controller: SlotineLi, options: LoopOptions) -> str:
    """The law's acceleration in the loop: the options' choice, else the controller's own.

    The options choose where they give one or their noise asks for ``"desired"``.
    """
    resolved = options.law_acceleration(controller.law.name)
    if options.adaptation_acceleration is None and resolved == "reference":
        return str(controller.adaptation_acceleration)
    return resolved


def _limits(spec: Any, experiment: Experiment, names: tuple[str, ...]) -> FloatArray | None:
    if spec is None or (isinstance(spec, str) and spec == "none"):
        return None
    if isinstance(spec, str):
        if spec != "urdf":
            raise InvalidValueError(
                "torque limits", f"must be 'urdf', 'none' or values, got {spec!r}"
            )
        if experiment.robot is None:
            raise InvalidValueError("torque limits", "'urdf' needs an arm loaded from a URDF")
        return effort_limits(experiment.robot)
    return as_torque_limits(spec, names)


def _friction_gains(
    experiment: Experiment, parameterization: FrictionParameterization
) -> FloatArray:
    """:math:`1 / \\overline{(Y_f^T K_D^{-1} Y_f)_{jj}}` along the desired motion."""
    K_D_inv = np.diag(np.linalg.inv(experiment.controller.K_D))
    v = _samples(experiment, "qdot")
    smooth = np.tanh(v / parameterization.smoothing)
    excitation = np.concatenate(
        (np.mean(v * v, axis=0) * K_D_inv, np.mean(smooth * smooth, axis=0) * K_D_inv)
    )
    return np.asarray(1.0 / np.maximum(excitation, 1e-2 * float(np.max(excitation))))


def _law_with_gain(law: Any, Gamma: FloatArray) -> Any:
    """The same law (and modifications) with the gain ``Gamma`` for the extended parameters."""
    if type(law) is Gradient:
        return Gradient(Gamma)
    settings = law.settings()
    name = settings.pop("law")
    leakage, dead_zone = settings.pop("leakage", 0.0), settings.pop("dead_zone", 0.0)
    settings.pop("Gamma", None)
    settings.pop("max_gain", None)  # back to its default for the larger gain
    return make_law(name, Gamma=Gamma, options=settings, leakage=leakage, dead_zone=dead_zone)
