r"""Ready-made experiments: a run on any arm, and the :class:`Experiment` they all are.

An :class:`Experiment` bundles plant, controller, trajectory, initial estimate and timing;
:meth:`Experiment.run` simulates it. The lesson's experiments (exact, and on the physical
planar 2R) live with the lesson, in :mod:`pinadapt.lesson.experiment`.

- :func:`arm_experiment`: any arm, with defaults that work: the arm's designed exciting
  trajectory (:func:`~pinadapt.excitation.excite`, cached per arm), gains from
  :func:`~pinadapt.control.gains.suggest_gains` scaled to its excitation, and the controller
  starting from a *wrong* prior (:data:`PRIORS`), learning the arm and a payload.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._validation import FloatArray, as_finite_float, as_nonnegative_float, as_positive_float
from ..control.adaptation import make_law
from ..control.controller import SlotineLi
from ..control.digital import Sampling
from ..control.gains import suggest_gains
from ..control.parameterization import (
    BaseParameterization,
    UserBasisParameterization,
    make_parameterization,
)
from ..control.trajectory import SumOfSines, Trajectory
from ..exceptions import ConfigError, DimensionError, InvalidValueError, UnknownNameError
from ..model.payload import Payload, PayloadEvent, PayloadWarning
from ..model.robot import Robot
from .loop import SimulationResult, simulate
from .plant import PinocchioPlant, Plant
from .sensors import Sensors


@dataclass(frozen=True)
class Experiment:
    """A configured closed-loop run.

    Attributes:
        name: Short name.
        plant: The true arm.
        controller: The adaptive controller.
        trajectory: The desired motion.
        theta_hat0: Initial estimate.
        t_final: Duration [s].
        dt: RK4 step [s].
        q0: Initial configuration (``None``: on the trajectory at t = 0).
        robot: The arm (for visualisation), if any.
        payload: The payload event, if any.
        lesson_map: :math:`T` with :math:`\\theta_L = T \\hat\\theta` (lesson coordinates), if any.
        adapt: Which parameters are adapted (``"base"``, ``"standard"``, ``"payload"``, or the
            lesson's ``"lesson"``).
        sampling: Sampled control (``None``: continuous time; see
            :func:`~pinadapt.simulation.hardware.with_loop`).
        sensors: Position sensors of the sampled loop.
        loop: The loop options applied, if any.
    """

    name: str
    plant: Plant
    controller: SlotineLi
    trajectory: Trajectory
    theta_hat0: FloatArray
    t_final: float
    dt: float
    q0: FloatArray | None = None
    robot: Robot | None = None
    payload: PayloadEvent | None = None
    lesson_map: FloatArray | None = field(default=None, repr=False)
    adapt: str = "base"
    sampling: Sampling | None = None
    sensors: Sensors | None = None
    loop: Any = None

    def run(
        self,
        *,
        log_every: int | None = None,
        lyapunov: bool = True,
        progress: Callable[[int, int], None] | None = None,
        backend: str | None = None,
        status: Callable[[str], None] | None = None,
    ) -> SimulationResult:
        """Simulate the experiment (see :func:`~pinadapt.simulation.simulate`)."""
        return simulate(
            self.plant,
            self.controller,
            self.trajectory,
            theta_hat0=self.theta_hat0,
            t_final=self.t_final,
            dt=self.dt,
            q0=self.q0,
            log_every=log_every,
            lyapunov=lyapunov,
            progress=progress,
            sampling=self.sampling,
            sensors=self.sensors,
            backend=backend,
            status=status,
        )

    @property
    def steps(self) -> int:
        """Number of RK4 steps."""
        return round(self.t_final / self.dt)


#: The initial estimates :func:`arm_experiment` knows:
#:
#: - ``"perturbed"`` (default): every body's 10 standard parameters (mass, first moments,
#:   inertia about its frame) scaled by its own factor :math:`1 \pm u_b`, :math:`u_b` uniform
#:   in [0.2, 0.4] with a random sign (seeded): the nominal URDF's shapes with 20–40 % wrong
#:   masses, physically consistent and never the truth; then :math:`\hat\theta(0) = K \pi`.
#: - ``"true"``: the URDF's own values (the true arm before the payload).
PRIORS = ("perturbed", "true")

#: Length of the designed default trajectory's period [s] (it repeats in longer runs).
DESIGN_PERIOD = 10.0


def perturbed_prior(robot: Robot, seed: int = 0) -> FloatArray:
    r"""Standard parameters, every body's scaled by :math:`1 \pm U(0.2, 0.4)` (:data:`PRIORS`)."""
    rng = np.random.default_rng([seed, 2026])
    pi = robot.standard_parameters().values.copy()
    size = rng.uniform(0.2, 0.4, robot.n_bodies)
    sign = rng.choice([-1.0, 1.0], robot.n_bodies)
    return pi * np.repeat(1.0 + sign * size, 10)


def safe_posture(robot: Robot) -> FloatArray:
    """Middle of each joint's limits (zero where unlimited) [rad, m]."""
    posture = np.zeros(robot.nv)
    for joint in robot.joints:
        if np.isfinite(joint.lower) and np.isfinite(joint.upper):
            posture[joint.idx_v] = 0.5 * (joint.lower + joint.upper)
    return posture


def exciting_amplitude(robot: Robot, *, largest: float = 0.4) -> FloatArray:
    """Per-joint excursion: ``largest`` [rad or m] or a quarter of the joint's range."""
    amplitude = np.full(robot.nv, largest)
    for joint in robot.joints:
        if np.isfinite(joint.lower) and np.isfinite(joint.upper):
            span = joint.upper - joint.lower
            amplitude[joint.idx_v] = min(largest, 0.25 * span)
    return amplitude


def arm_experiment(
    robot: Robot,
    *,
    t_final: float = 10.0,
    dt: float = 1e-3,
    payload_mass: float | None = None,
    payload_link: str | None = None,
    payload_com: ArrayLike = (0.0, 0.0, 0.0),
    payload_time: float | None = None,
    amplitude: float | None = None,
    base_frequency: float | None = None,
    harmonics: int | None = None,
    bandwidth: float = 10.0,
    damping_rate: float = 80.0,
    adaptation_rate: float = 5.0,
    initial_scale: float | None = None,
    seed: int = 0,
    law: str = "gradient",
    law_options: dict[str, Any] | None = None,
    adapt: str = "base",
    leakage: float = 0.0,
    dead_zone: float = 0.0,
    basis: ArrayLike | Callable[[FloatArray], ArrayLike] | None = None,
    basis_names: Sequence[str] | None = None,
    prior: str | None = None,
    trajectory: Trajectory | str | Path | None = None,
    quiet: bool = True,
    rate_limit: float | None = None,
) -> Experiment:
    r"""Adaptive tracking on any arm, learning a payload when a mass is given.

    The controller adapts the base parameters from a wrong prior (``prior``, default
    ``"perturbed"``: :data:`PRIORS`); the true arm carries the payload from ``payload_time`` on
    (default 40 % of the run). Bounds: :math:`\hat\theta_j \in \theta_{0,j} \pm (|\theta_{0,j}|
    + 0.1 \max|\theta_0| + m_p (1 + r^2))` with :math:`m_p` the payload mass and
    :math:`r` [m] the arm's reach at the neutral configuration.

    The desired motion is, by default, the arm's designed exciting trajectory
    (:func:`~pinadapt.excitation.excite` with a 10 s period, cached per arm: see
    :mod:`pinadapt.excitation.cache`); giving ``amplitude``, ``base_frequency`` or
    ``harmonics`` selects the former sum of sines around the middle of the joint limits
    (``trajectory="sines"`` does too, with its defaults 0.4 rad, 0.6 rad/s, 3).

    Args:
        robot: The arm.
        t_final: Duration [s].
        dt: RK4 step [s].
        payload_mass: Payload mass [kg]; ``None`` or 0 for none.
        payload_link: Link or frame carrying it; default :attr:`Robot.end_link` (the end of
            the serial chain, e.g. the Panda's hand, not a finger).
        payload_com: Its centre of mass in that frame [m].
        payload_time: Attachment time [s].
        amplitude: Sum of sines: largest excursion of each joint from the posture [rad, m].
        base_frequency: Sum of sines: lowest frequency [rad/s].
        harmonics: Sum of sines: sines per joint.
        bandwidth: :math:`\Lambda` [1/s].
        damping_rate: :math:`K_D` scaling [1/s] (see :mod:`pinadapt.control.gains`).
        adaptation_rate: :math:`\Gamma` scaling [1/s].
        initial_scale: :math:`\hat\theta(0) = ` scale x the prior; when given without
            ``prior``, the prior is ``"true"`` (scale x nominal, as before priors existed).
        seed: Seed of the prior's perturbation (and of the sum of sines' phases).
        prior: ``"perturbed"`` or ``"true"`` (:data:`PRIORS`).
        trajectory: A :class:`~pinadapt.control.trajectory.Trajectory`, a trajectory TOML
            file (written by ``pinadapt excite``), ``"sines"``, or ``None`` (designed).
        quiet: Say nothing on stderr when the default trajectory must be designed.
        law: The adaptation law (see :data:`pinadapt.LAWS`); its gain defaults to the
            suggested :math:`\Gamma`.
        law_options: The law's own options (e.g. ``{"kappa": 1.0}`` for ``composite``).
        adapt: Which parameters adapt: ``"base"``, ``"standard"`` or ``"payload"`` (only the
            payload's 10 parameters; needs a payload mass; :math:`\hat\theta(0)` is the
            parameterisation's ``default_prior()``, a 0.1 kg uniform sphere of radius 0.1 m
            at the frame's origin). Laws that keep their estimate physical themselves
            (``bregman``) get no box.
        leakage: :math:`\sigma` of a leakage toward :math:`\hat\theta(0)` (0: none).
        dead_zone: Width of a dead zone on :math:`\|s\|` (0: none).
        basis: Adapt in a user's basis of the base parameters: a matrix :math:`T`
            (:math:`\theta_u = T \theta_b`) or a linear function of the standard parameters
            (see :class:`~pinadapt.control.parameterization.UserBasisParameterization`);
            :math:`\hat\theta`, :math:`\theta_{true}`, :math:`\Gamma`, the bounds and the
            plots are then in that basis.
        basis_names: Names of the user's parameters (default ``a1``, ``a2``, ...).
        rate_limit: Fastest mode [1/s] the suggested :math:`K_D` may give (default
            ``0.5 / dt``); a sampled loop with a velocity filter needs less
            (:meth:`~pinadapt.simulation.hardware.LoopOptions.rate_limit`).
    """
    t_final = _duration(t_final)
    dt = as_positive_float("dt", dt)
    mass = 0.0 if payload_mass is None else as_nonnegative_float("payload mass", payload_mass)
    scale = 1.0 if initial_scale is None else as_finite_float("initial_scale", initial_scale)
    chosen_prior = prior if prior is not None else ("true" if initial_scale is not None else None)
    chosen_prior = chosen_prior or "perturbed"
    if chosen_prior not in PRIORS:
        raise UnknownNameError("prior", chosen_prior, PRIORS)
    link = payload_link or robot.end_link
    if mass > 0.0:
        robot.frame_placement(link)  # fail early, listing the links
    elif adapt == "payload":
        raise InvalidValueError("adapt", "'payload' needs a payload (give payload_mass > 0)")
    parameterization: Any = make_parameterization(adapt, robot, payload_link=link)
    if basis is not None:
        if not isinstance(parameterization, BaseParameterization):
            raise InvalidValueError("basis", "applies to adapt='base' only")
        parameterization = UserBasisParameterization(parameterization, basis, names=basis_names)
    # The motion is designed for (and the prior perturbed in) the arm's base parameters.
    if isinstance(parameterization, BaseParameterization):
        arm_base = parameterization
    elif isinstance(parameterization, UserBasisParameterization):
        arm_base = parameterization.base
    else:
        arm_base = BaseParameterization(robot)
    nominal = parameterization.true_parameters(robot)
    event = None
    if mass > 0.0:
        when = (
            round(0.4 * t_final, 9)  # 1.2, not 1.2000000000000002
            if payload_time is None
            else as_finite_float("payload time", payload_time)
        )
        if not 0.0 <= when <= t_final:
            raise InvalidValueError("payload time", f"must be within [0, {t_final}], got {when}")
        event = PayloadEvent(when, Payload(mass=mass, link=link, com=np.asarray(payload_com)))
        change = parameterization.true_parameters(robot.with_payload(event.payload)) - nominal
        if float(np.linalg.norm(change)) <= 1e-9 * (float(np.linalg.norm(nominal)) + mass):
            warnings.warn(
                f"the {mass:g} kg payload at '{link}' (centre of mass {list(event.payload.com)} m)"
                " changes no base parameter, so no torque: it sits on its joint's axis; give it"
                " an offset with payload_com",
                PayloadWarning,
                stacklevel=2,
            )
    sines = {"amplitude": amplitude, "base_frequency": base_frequency, "harmonics": harmonics}
    motion = _trajectory(robot, arm_base, trajectory, sines, seed=seed, quiet=quiet)
    gains = suggest_gains(
        robot,
        parameterization,
        motion,
        bandwidth=bandwidth,
        damping_rate=damping_rate,
        adaptation_rate=adaptation_rate,
        duration=max(t_final, 1.0),
        dt=dt if rate_limit is None else 0.5 / as_positive_float("rate_limit", rate_limit),
        payload=None if event is None else event.payload,
    )
    reach = _reach(robot)
    width = np.abs(nominal) + 0.1 * float(np.max(np.abs(nominal))) + mass * (1.0 + reach**2)
    adaptation = make_law(
        law, Gamma=gains.Gamma, options=law_options, leakage=leakage, dead_zone=dead_zone
    )
    if adapt == "payload":
        theta_hat0 = np.asarray(parameterization.default_prior(), dtype=float)
    elif chosen_prior == "true":
        theta_hat0 = scale * nominal
    else:
        start = _in_coordinates(parameterization, perturbed_prior(robot, seed))
        theta_hat0 = np.clip(scale * start, nominal - width, nominal + width)
    # A law integrated in its own coordinates (bregman) keeps its estimate physical: no box.
    unboxed = adaptation.owns_estimate
    controller = SlotineLi(
        parameterization,
        Lambda=gains.Lambda,
        K_D=gains.K_D,
        law=adaptation,
        lower=None if unboxed else nominal - width,
        upper=None if unboxed else nominal + width,
    )
    check_prior = getattr(adaptation, "check_prior", None)
    if check_prior is not None:
        check_prior(theta_hat0)  # bregman: a body of the prior that is not physical is named
    return Experiment(
        name=robot.name,
        plant=PinocchioPlant(robot, [event] if event else []),
        controller=controller,
        trajectory=motion,
        theta_hat0=theta_hat0,
        t_final=t_final,
        dt=dt,
        robot=robot,
        payload=event,
        adapt=adapt,
    )


def _trajectory(
    robot: Robot,
    parameterization: BaseParameterization,
    trajectory: Trajectory | str | Path | None,
    sines: dict[str, Any],
    *,
    seed: int,
    quiet: bool,
) -> Trajectory:
    """The desired motion ``arm_experiment`` was asked for (see its docstring)."""
    if isinstance(trajectory, Trajectory):
        if trajectory.nv != robot.nv:
            raise DimensionError("trajectory", (robot.nv,), (trajectory.nv,))
        return trajectory
    given = {k: v for k, v in sines.items() if v is not None}
    if trajectory == "sines" or (trajectory is None and given):
        return SumOfSines.exciting(
            safe_posture(robot),
            exciting_amplitude(
                robot, largest=as_positive_float("amplitude", given.get("amplitude", 0.4))
            ),
            base_frequency=given.get("base_frequency", 0.6),
            harmonics=given.get("harmonics", 3),
            seed=seed,
        )
    if trajectory is None:
        from ..excitation.cache import cached_design

        return cached_design(
            robot, quiet=quiet, duration=DESIGN_PERIOD, parameterization=parameterization
        )
    from ..control.fourier import FourierTrajectory

    loaded = FourierTrajectory.read(trajectory)
    if loaded.nv != robot.nv:
        raise ConfigError(str(trajectory), f"has {loaded.nv} joints; {robot.name} has {robot.nv}")
    return loaded


def _in_coordinates(parameterization: Any, pi: FloatArray) -> FloatArray:
    """Standard parameters :math:`\\pi` of the arm in ``parameterization``'s coordinates."""
    if isinstance(parameterization, BaseParameterization):
        return parameterization.base.from_standard(pi)
    if isinstance(parameterization, UserBasisParameterization):
        return np.asarray(parameterization.T @ parameterization.base.base.from_standard(pi))
    return np.asarray(pi, dtype=float)  # the standard parameterisation


def _reach(robot: Robot) -> float:
    """Largest distance of a frame from the base at the neutral configuration [m]."""
    import pinocchio as pin

    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, robot.neutral())
    return float(max(np.linalg.norm(placement.translation) for placement in data.oMf))


def _duration(value: float) -> float:
    t = as_finite_float("t_final", value)
    if t <= 0.0:
        raise InvalidValueError("t_final", f"must be > 0, got {t}")
    return t
