r"""Ready-made experiments: a run on any arm, and the :class:`Experiment` they all are.

An :class:`Experiment` bundles plant, controller, trajectory, initial estimate and timing;
:meth:`Experiment.run` simulates it. The lesson's experiments (exact, and on the physical
planar 2R) live with the lesson, in :mod:`pinadapt.lesson.experiment`.

- :func:`arm_experiment`: any arm, with defaults that work: the arm's designed exciting
  trajectory (:func:`~pinadapt.excitation.design.excite`, cached per arm), gains from
  :func:`~pinadapt.control.gains.suggest_gains` scaled to its excitation, and the controller
  starting from a *wrong* prior (:data:`PRIORS`), learning the arm and a payload.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._validation import FloatArray, as_finite_float, as_nonnegative_float, as_positive_float
from ..control.adaptation.options import LawOptions
from ..control.controller import SlotineLi
from ..control.digital import Sampling
from ..control.gains import GainOptions, Gains, suggest_gains
from ..control.information import arm_reach
from ..control.known import KnownTorque
from ..control.parameterization import (
    BaseParameterization,
    UserBasisParameterization,
    make_parameterization,
)
from ..control.trajectory import SumOfSines, Trajectory
from ..exceptions import (
    ConfigError,
    DimensionError,
    InvalidValueError,
    UnknownNameError,
    did_you_mean,
)
from ..model.payload import Payload, PayloadEvent, PayloadWarning
from ..model.robot import Robot
from ..settings import default
from .hardware import with_loop
from .loop import RunOptions, SimulationResult, simulate
from .options import LoopOptions, PayloadOptions, PlantOptions, PriorOptions, TrajectoryOptions
from .plant import Plant
from .sensors import Sensors
from .true_arm import true_arm

if TYPE_CHECKING:
    from ..control.fourier import FourierTrajectory
    from ..identification.files import IdentifiedPrior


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
        gains: The suggested gains the controller uses and what their rule limited, if any.
        initial: Starting values of parameters a loop adds (``armature``, ``viscous``,
            ``coulomb`` per joint: an identified model's), if any; else they start at 0.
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
    gains: Gains | None = field(default=None, repr=False)
    initial: Mapping[str, FloatArray] | None = field(default=None, repr=False)

    def run(
        self,
        *,
        log_every: int | None = None,
        lyapunov: bool = True,
        progress: Callable[[int, int], None] | None = None,
        backend: str | None = None,
        status: Callable[[str], None] | None = None,
    ) -> SimulationResult:
        """Simulate the experiment (see :func:`~pinadapt.simulation.loop.simulate`)."""
        return simulate(
            self.plant,
            self.controller,
            self.trajectory,
            theta_hat0=self.theta_hat0,
            t_final=self.t_final,
            dt=self.dt,
            q0=self.q0,
            sampling=self.sampling,
            sensors=self.sensors,
            options=RunOptions(log_every, lyapunov, progress, backend, status),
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
    t_final: float = default("t_final"),
    dt: float = default("dt"),
    payload: PayloadOptions | Payload | PayloadEvent | float | None = None,
    trajectory: TrajectoryOptions | Trajectory | str | Path | None = None,
    prior: PriorOptions | str | None = None,
    gains: GainOptions | None = None,
    law: LawOptions | str | None = None,
    loop: LoopOptions | None = None,
    plant: PlantOptions | Robot | str | Path | None = None,
    **legacy: Any,
) -> Experiment:
    r"""Adaptive tracking on any arm, learning a payload when one is given.

    The controller adapts the base parameters from a wrong prior (:class:`PriorOptions`,
    default ``"perturbed"``: :data:`PRIORS`); the true arm carries the payload from its time on
    (default 40 % of the run). Bounds: :math:`\hat\theta_j \in \theta_{0,j} \pm
    (|\theta_{0,j}| + 0.1 \max|\theta_0| + m_p (1 + r^2))` with :math:`m_p` the payload mass
    and :math:`r` [m] the arm's reach at the neutral configuration. The desired motion is, by
    default, the arm's designed exciting trajectory (:func:`~pinadapt.excitation.design.excite` with
    a 10 s period, cached per arm: :mod:`pinadapt.excitation.cache`); the gains are
    :func:`~pinadapt.control.gains.suggest_gains`' for the loop the run uses.

    Args:
        robot: The arm.
        t_final: Duration [s].
        dt: RK4 step [s].
        payload: The payload (:class:`PayloadOptions`, a
            :class:`~pinadapt.model.payload.Payload` / ``PayloadEvent``, or a mass [kg] alone
            at the default link and time); ``None``: none.
        trajectory: The motion (:class:`TrajectoryOptions`, or its ``trajectory`` alone).
        prior: The initial estimate (:class:`PriorOptions`, or its ``prior`` alone).
        gains: The gain rule's rates (:class:`~pinadapt.control.gains.GainOptions`).
        law: The adaptation (:class:`~pinadapt.control.adaptation.options.LawOptions`, or its law's
            name alone). Laws that keep their estimate physical themselves (``bregman``) get
            no box.
        loop: A loop like the robot's (:class:`LoopOptions`): the gains are suggested for it
            and :func:`~pinadapt.simulation.hardware.with_loop` applies it.
        plant: The true arm when it is not the model (:class:`PlantOptions`, or its robot or
            file alone; :mod:`pinadapt.simulation.true_arm`); with ``engine="mujoco"`` the
            controller runs sampled (at every step unless the loop sets a control rate).
        **legacy: The keywords of earlier releases (``payload_mass``, ``bandwidth``, ...),
            each mapped to its option object with a ``DeprecationWarning``.

    Raises:
        InvalidValueError: A bad value (named); ``adapt="payload"`` without a payload.
        UnknownNameError: An unknown prior, law, link or joint (the valid ones listed).
    """
    options = _options(payload, trajectory, prior, gains, law, loop, plant, legacy)
    payload, trajectory, prior, gains, law, loop, plant = options
    t_final = check_duration(t_final)
    dt = as_positive_float("dt", dt)
    if plant.engine == "mujoco" and loop.control_rate is None:
        loop = dataclasses.replace(loop, control_rate=1.0 / dt)  # MuJoCo steps, held torque
    identified = _identified(prior, robot, law)
    law = law_for_loop(law, loop)
    mass, link = _payload_link(robot, payload, law)
    parameterization, arm_base = _parameterization(robot, law, link, identified, loop)
    nominal = parameterization.true_parameters(robot)
    event = _payload_event(robot, payload, mass, link, t_final, parameterization, nominal)
    motion = _trajectory(robot, arm_base, trajectory, seed=prior.seed)
    suggested = suggest_gains(
        robot,
        parameterization,
        motion,
        bandwidth=gains.bandwidth,
        damping_rate=gains.damping_rate,
        adaptation_rate=gains.adaptation_rate,
        duration=max(t_final, 1.0),
        dt=_gain_step(dt, legacy.get("rate_limit")),
        sampling=loop.sampling() if legacy.get("sampling") is None else legacy["sampling"],
    )
    controller, theta_hat0 = _controller(
        robot, parameterization, nominal, suggested, law, prior, mass, identified
    )
    experiment = Experiment(
        name=robot.name,
        plant=true_arm(robot, plant, [event] if event else [], dt),
        controller=controller,
        trajectory=motion,
        theta_hat0=theta_hat0,
        t_final=t_final,
        dt=dt,
        robot=robot,
        payload=event,
        adapt=law.adapt,
        gains=suggested,
        initial=_initial(identified),
    )
    return with_loop(experiment, loop)


def _payload_link(robot: Robot, payload: PayloadOptions, law: LawOptions) -> tuple[float, str]:
    """The payload's mass (0: none) and link, checked."""
    mass = 0.0 if payload.mass is None else as_nonnegative_float("payload mass", payload.mass)
    link = payload.link or robot.end_link
    if mass > 0.0:
        robot.frame_placement(link)  # fail early, listing the links
    elif law.adapt == "payload":
        raise InvalidValueError("adapt", "'payload' needs a payload (give payload_mass > 0)")
    return mass, link


def _identified(prior: PriorOptions, robot: Robot, law: LawOptions) -> IdentifiedPrior | None:
    """The identified model a prior file names (``None`` for the built-in priors).

    Raises:
        UnknownNameError: Neither a built-in prior nor an existing file.
        InvalidValueError: An identified prior for parameters other than the base ones.
    """
    chosen = prior.chosen()
    if chosen in PRIORS:
        return None
    if not Path(chosen).is_file():
        raise UnknownNameError("prior", chosen, (*PRIORS, "an identified.toml file"))
    if law.adapt != "base":
        raise InvalidValueError(
            "prior", f"an identified model starts the base parameters, not adapt={law.adapt!r}"
        )
    from ..identification.files import read_identified

    return read_identified(chosen, robot)


def _initial(identified: IdentifiedPrior | None) -> dict[str, FloatArray] | None:
    """The identified armature and friction, the start of the columns a loop adds."""
    if identified is None:
        return None
    return {
        "armature": identified.armature,
        "viscous": identified.viscous,
        "coulomb": identified.coulomb,
    }


#: The keywords of earlier releases: name → (option object, its field).
LEGACY_KEYWORDS: dict[str, tuple[str, str]] = {
    "payload_mass": ("payload", "mass"),
    "payload_link": ("payload", "link"),
    "payload_com": ("payload", "com"),
    "payload_time": ("payload", "time"),
    "amplitude": ("trajectory", "amplitude"),
    "base_frequency": ("trajectory", "base_frequency"),
    "harmonics": ("trajectory", "harmonics"),
    "initial_scale": ("prior", "initial_scale"),
    "seed": ("prior", "seed"),
    "bandwidth": ("gains", "bandwidth"),
    "damping_rate": ("gains", "damping_rate"),
    "adaptation_rate": ("gains", "adaptation_rate"),
    "law_options": ("law", "options"),
    "adapt": ("law", "adapt"),
    "leakage": ("law", "leakage"),
    "dead_zone": ("law", "dead_zone"),
    "basis": ("law", "basis"),
    "basis_names": ("law", "basis_names"),
}
#: Legacy keywords without a field: ``quiet`` (design messages go to the ``pinadapt`` logger),
#: ``rate_limit`` (a cap on the gains' fastest mode) and ``sampling`` (use ``loop``).
_LEGACY_OTHER = ("quiet", "rate_limit", "sampling")


def _options(
    payload: Any,
    trajectory: Any,
    prior: Any,
    gains: Any,
    law: Any,
    loop: Any,
    plant: Any,
    legacy: dict[str, Any],
) -> tuple[Any, ...]:
    """The option objects from the arguments, the shorthands and the legacy keywords."""
    unknown = sorted(set(legacy) - set(LEGACY_KEYWORDS) - set(_LEGACY_OTHER))
    if unknown:
        valid = sorted({*LEGACY_KEYWORDS, *_LEGACY_OTHER})
        raise TypeError(
            f"arm_experiment() got unexpected keyword(s) {', '.join(unknown)}"
            f"{did_you_mean(unknown[0], valid)}"
        )
    given: dict[str, Any] = {
        "payload": _payload_options(payload),
        "trajectory": trajectory
        if isinstance(trajectory, TrajectoryOptions)
        else TrajectoryOptions(trajectory=trajectory),
        "prior": prior if isinstance(prior, PriorOptions) else PriorOptions(prior=prior),
        "gains": gains if gains is not None else GainOptions(),
        "law": law if isinstance(law, LawOptions) else LawOptions(law=law or default("law")),
    }
    moved = {name: value for name, value in legacy.items() if name in LEGACY_KEYWORDS}
    if moved:
        _warn_legacy(moved)
        for name, value in moved.items():
            group, item = LEGACY_KEYWORDS[name]
            if group == "law" and item == "options":
                value = dict(value or {})
            given[group] = dataclasses.replace(given[group], **{item: value})
    return (
        given["payload"],
        given["trajectory"],
        given["prior"],
        given["gains"],
        given["law"],
        loop if loop is not None else LoopOptions(),
        plant if isinstance(plant, PlantOptions) else PlantOptions(robot=plant),
    )


def _payload_options(payload: Any) -> PayloadOptions:
    if payload is None or isinstance(payload, PayloadOptions):
        return payload or PayloadOptions()
    if isinstance(payload, (int, float)) and not isinstance(payload, bool):
        return PayloadOptions(mass=float(payload))
    if isinstance(payload, PayloadEvent):
        p = payload.payload
        return PayloadOptions(p.mass, p.link, tuple(p.com), payload.time)
    if isinstance(payload, Payload):
        return PayloadOptions(payload.mass, payload.link, tuple(payload.com))
    raise InvalidValueError(
        "payload", f"must be PayloadOptions, a Payload or a PayloadEvent, got {payload!r}"
    )


def _warn_legacy(moved: dict[str, Any]) -> None:
    where = {name: "{}={}Options({}=...)".format(*_spelling(name)) for name in moved}
    hint = "; ".join(f"{name} -> {spelling}" for name, spelling in where.items())
    warnings.warn(
        f"arm_experiment's keywords {', '.join(moved)} are deprecated and will be removed in"
        f" the next release: use the option objects ({hint})",
        DeprecationWarning,
        stacklevel=4,
    )


def _spelling(name: str) -> tuple[str, str, str]:
    group, item = LEGACY_KEYWORDS[name]
    return group, {"gains": "Gain", "law": "Law"}.get(group, group.capitalize()), item


def _gain_step(dt: float, rate_limit: float | None) -> float:
    """The step the gain rule caps its rates with (a legacy ``rate_limit`` as 0.5/dt)."""
    if rate_limit is None:
        return dt
    return 0.5 / as_positive_float("rate_limit", rate_limit)


def _parameterization(
    robot: Robot,
    law: LawOptions,
    link: str,
    identified: IdentifiedPrior | None = None,
    loop: LoopOptions | None = None,
) -> tuple[Any, Any]:
    """What adapts, and the arm's base parameterisation the motion is designed in.

    An identified model's friction, armature and offset that the loop does not adapt enter
    as known torques (:class:`~pinadapt.control.known.KnownTorque`).
    """
    parameterization: Any = make_parameterization(law.adapt, robot, payload_link=link)
    if identified is not None:
        loop = loop or LoopOptions()
        parameterization = KnownTorque(
            parameterization,
            viscous=None if loop.adapt_friction else identified.viscous,
            coulomb=None if loop.adapt_friction else identified.coulomb,
            smoothing=identified.smoothing,
            armature=None if loop.adapt_armature else identified.armature,
            offset=identified.offset,
        )
        return parameterization, BaseParameterization(robot)
    if law.basis is not None:
        if not isinstance(parameterization, BaseParameterization):
            raise InvalidValueError("basis", "applies to adapt='base' only")
        parameterization = UserBasisParameterization(
            parameterization, law.basis, names=law.basis_names
        )
    if isinstance(parameterization, BaseParameterization):
        return parameterization, parameterization
    if isinstance(parameterization, UserBasisParameterization):
        return parameterization, parameterization.base
    return parameterization, BaseParameterization(robot)


def _payload_event(
    robot: Robot,
    payload: PayloadOptions,
    mass: float,
    link: str,
    t_final: float,
    parameterization: Any,
    nominal: FloatArray,
) -> PayloadEvent | None:
    """The payload's event (``None`` without a mass); warns if it changes no torque."""
    if mass <= 0.0:
        return None
    when = (
        round(0.4 * t_final, 9)  # 1.2, not 1.2000000000000002
        if payload.time is None
        else as_finite_float("payload time", payload.time)
    )
    if not 0.0 <= when <= t_final:
        raise InvalidValueError("payload time", f"must be within [0, {t_final}], got {when}")
    event = PayloadEvent(when, Payload(mass=mass, link=link, com=np.asarray(payload.com)))
    change = parameterization.true_parameters(robot.with_payload(event.payload)) - nominal
    if float(np.linalg.norm(change)) <= 1e-9 * (float(np.linalg.norm(nominal)) + mass):
        warnings.warn(
            f"the {mass:g} kg payload at '{link}' (centre of mass {list(event.payload.com)} m)"
            " changes no base parameter, so no torque: it sits on its joint's axis; give it"
            " an offset with payload_com",
            PayloadWarning,
            stacklevel=3,
        )
    return event


#: The composite law's forgetting rate [1/s] in a loop that measures noisy positions.
NOISY_FORGETTING = 0.0


def law_for_loop(law: LawOptions, loop: LoopOptions) -> LawOptions:
    """``law``, with the composite law's forgetting off where the loop's positions are noisy.

    Bounded-gain forgetting (2 1/s by default) keeps the least-squares gain open so that the
    estimate follows a change of the arm; with noise on the measured positions (position
    noise or an encoder) it follows the noise too. On the scenario matrix (1 kHz, 1e-4 rad,
    50 Hz velocity filter) it drove a wrist mode unstable on kinova, xArm7 and UR10 and left
    the parameter error above a third of the gradient law's on the Panda, UR3, UR5 and z1;
    without it every such cell ran and those four met the third. A payload is still relearnt:
    the change detection opens the gain. A ``forgetting`` the law's options give is kept.
    """
    if law.law != "composite" or not loop.measures_noise() or "forgetting" in law.options:
        return law
    return dataclasses.replace(law, options={**law.options, "forgetting": NOISY_FORGETTING})


def _controller(  # the pieces of the controller, each built once by arm_experiment
    robot: Robot,
    parameterization: Any,
    nominal: FloatArray,
    gains: Gains,
    law: LawOptions,
    prior: PriorOptions,
    mass: float,
    identified: IdentifiedPrior | None = None,
) -> tuple[SlotineLi, FloatArray]:
    """The controller with its box, and the initial estimate."""
    reach = arm_reach(robot)
    width = np.abs(nominal) + 0.1 * float(np.max(np.abs(nominal))) + mass * (1.0 + reach**2)
    adaptation = law.make(gains.Gamma)
    scale = 1.0
    if prior.initial_scale is not None:
        scale = as_finite_float("initial_scale", prior.initial_scale)
    if law.adapt == "payload":
        theta_hat0 = np.asarray(parameterization.default_prior(), dtype=float)
    elif identified is not None:
        theta_hat0 = np.clip(scale * identified.base, nominal - width, nominal + width)
    elif prior.chosen() == "true":
        theta_hat0 = scale * nominal
    else:
        start = _in_coordinates(parameterization, perturbed_prior(robot, prior.seed))
        theta_hat0 = np.clip(scale * start, nominal - width, nominal + width)
    unboxed = adaptation.owns_estimate  # bregman keeps its estimate physical: no box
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
    return controller, theta_hat0


def _trajectory(
    robot: Robot,
    parameterization: BaseParameterization,
    options: TrajectoryOptions,
    *,
    seed: int,
) -> Trajectory:
    """The desired motion ``arm_experiment`` was asked for (see :class:`TrajectoryOptions`)."""
    trajectory, sines = options.trajectory, options.sines()
    if isinstance(trajectory, Trajectory):
        if trajectory.nv != robot.nv:
            raise DimensionError("trajectory", (robot.nv,), (trajectory.nv,))
        return trajectory
    if trajectory == "sines" or (trajectory is None and sines):
        largest = as_positive_float("amplitude", sines.get("amplitude", default("amplitude")))
        return SumOfSines.exciting(
            safe_posture(robot),
            exciting_amplitude(robot, largest=largest),
            base_frequency=sines.get("base_frequency", default("base_frequency")),
            harmonics=sines.get("harmonics", default("harmonics")),
            seed=seed,
        )
    if trajectory is None:
        from ..excitation.cache import cached_design

        return cached_design(robot, duration=DESIGN_PERIOD, parameterization=parameterization)
    loaded = read_trajectory(trajectory)
    if loaded.nv != robot.nv:
        raise ConfigError(str(trajectory), f"has {loaded.nv} joints; {robot.name} has {robot.nv}")
    return loaded


def read_trajectory(path: str | Path) -> FourierTrajectory:
    """A trajectory TOML (:meth:`FourierTrajectory.read`); a missing file near 'sines' says so.

    Raises:
        ConfigError: Unreadable file or invalid content (``sine``: did you mean 'sines'?).
    """
    from ..control.fourier import FourierTrajectory

    try:
        return FourierTrajectory.read(path)
    except ConfigError as error:
        hint = "" if Path(path).exists() else did_you_mean(str(path), ("sines",))
        if not hint:
            raise
        raise ConfigError(error.source, f"{error.reason}{hint}") from None


def _in_coordinates(parameterization: Any, pi: FloatArray) -> FloatArray:
    """Standard parameters :math:`\\pi` of the arm in ``parameterization``'s coordinates."""
    if isinstance(parameterization, BaseParameterization):
        return parameterization.base.from_standard(pi)
    if isinstance(parameterization, UserBasisParameterization):
        return np.asarray(parameterization.T @ parameterization.base.base.from_standard(pi))
    return np.asarray(pi, dtype=float)  # the standard parameterisation


def check_duration(value: float) -> float:
    """``value`` as a duration [s]: finite and positive."""
    t = as_finite_float("t_final", value)
    if t <= 0.0:
        raise InvalidValueError("t_final", f"must be > 0, got {t}")
    return t
