r"""Ready-made experiments: the lesson's, its physical counterpart, and a run on any arm.

An :class:`Experiment` bundles plant, controller, trajectory, initial estimate and timing;
:meth:`Experiment.run` simulates it.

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

- :func:`arm_experiment`: any arm, with defaults that work: an exciting sum of sines around
  the middle of the joint limits, gains from :func:`~pinadapt.gains.suggest_gains`, the
  controller starting from the URDF's nominal base parameters and learning a payload.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._validation import FloatArray, as_finite_float, as_nonnegative_float, as_positive_float
from ..control.adaptation import make_law
from ..control.controller import SlotineLi
from ..control.digital import Sampling
from ..control.gains import suggest_gains
from ..control.parameterization import make_parameterization
from ..control.trajectory import SumOfSines, Trajectory
from ..exceptions import InvalidValueError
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
    amplitude: float = 0.4,
    base_frequency: float = 0.6,
    harmonics: int = 3,
    bandwidth: float = 5.0,
    damping_rate: float = 20.0,
    adaptation_rate: float = 1.0,
    initial_scale: float = 1.0,
    seed: int = 0,
    law: str = "gradient",
    law_options: dict[str, Any] | None = None,
    adapt: str = "base",
    leakage: float = 0.0,
    dead_zone: float = 0.0,
    rate_limit: float | None = None,
) -> Experiment:
    """Adaptive tracking on any arm, learning a payload when a mass is given.

    The controller adapts the base parameters, starting from ``initial_scale`` times the
    URDF's nominal values; the true arm carries the payload from ``payload_time`` on (default
    40 % of the run). Bounds: :math:`\\hat\\theta_j \\in \\theta_{0,j} \\pm (|\\theta_{0,j}|
    + 0.1 \\max|\\theta_0| + m_p (1 + r^2))` with :math:`m_p` the payload mass and
    :math:`r` [m] the arm's reach at the neutral configuration.

    Args:
        robot: The arm.
        t_final: Duration [s].
        dt: RK4 step [s].
        payload_mass: Payload mass [kg]; ``None`` or 0 for none.
        payload_link: Link or frame carrying it; default the last link.
        payload_com: Its centre of mass in that frame [m].
        payload_time: Attachment time [s].
        amplitude: Largest excursion of each joint from the posture [rad, m].
        base_frequency: Lowest frequency of the sines [rad/s].
        harmonics: Sines per joint.
        bandwidth: :math:`\\Lambda` [1/s].
        damping_rate: :math:`K_D` scaling [1/s] (see :mod:`pinadapt.gains`).
        adaptation_rate: :math:`\\Gamma` scaling [1/s].
        initial_scale: :math:`\\hat\\theta(0) = ` scale x nominal base parameters.
        seed: Seed of the trajectory's phases.
        law: The adaptation law (see :data:`pinadapt.LAWS`); its gain defaults to the
            suggested :math:`\\Gamma`.
        law_options: The law's own options (e.g. ``{"kappa": 1.0}`` for ``composite``).
        adapt: Which parameters adapt: ``"base"``, ``"standard"`` or ``"payload"`` (only the
            payload's 10 parameters; needs a payload mass).
        leakage: :math:`\\sigma` of a leakage toward :math:`\\hat\\theta(0)` (0: none).
        dead_zone: Width of a dead zone on :math:`\\|s\\|` (0: none).
        rate_limit: Fastest mode [1/s] the suggested :math:`K_D` may give (default
            ``0.5 / dt``); a sampled loop with a velocity filter needs less
            (:meth:`~pinadapt.simulation.hardware.LoopOptions.rate_limit`).
    """
    t_final = _duration(t_final)
    dt = as_positive_float("dt", dt)
    mass = 0.0 if payload_mass is None else as_nonnegative_float("payload mass", payload_mass)
    scale = as_finite_float("initial_scale", initial_scale)
    link = payload_link or robot.body_names[-1]
    if mass > 0.0:
        robot.frame_placement(link)  # fail early, listing the links
    elif adapt == "payload":
        raise InvalidValueError("adapt", "'payload' needs a payload (give payload_mass > 0)")
    parameterization = make_parameterization(adapt, robot, payload_link=link)
    trajectory = SumOfSines.exciting(
        safe_posture(robot),
        exciting_amplitude(robot, largest=as_positive_float("amplitude", amplitude)),
        base_frequency=base_frequency,
        harmonics=harmonics,
        seed=seed,
    )
    gains = suggest_gains(
        robot,
        parameterization,
        trajectory,
        bandwidth=bandwidth,
        damping_rate=damping_rate,
        adaptation_rate=adaptation_rate,
        duration=max(t_final, 1.0),
        dt=dt if rate_limit is None else 0.5 / as_positive_float("rate_limit", rate_limit),
    )
    nominal = parameterization.true_parameters(robot)
    event = None
    if mass > 0.0:
        when = (
            0.4 * t_final if payload_time is None else as_finite_float("payload time", payload_time)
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
    reach = _reach(robot)
    width = np.abs(nominal) + 0.1 * float(np.max(np.abs(nominal))) + mass * (1.0 + reach**2)
    controller = SlotineLi(
        parameterization,
        Lambda=gains.Lambda,
        K_D=gains.K_D,
        law=make_law(
            law, Gamma=gains.Gamma, options=law_options, leakage=leakage, dead_zone=dead_zone
        ),
        lower=nominal - width,
        upper=nominal + width,
    )
    return Experiment(
        name=robot.name,
        plant=PinocchioPlant(robot, [event] if event else []),
        controller=controller,
        trajectory=trajectory,
        theta_hat0=scale * nominal,
        t_final=t_final,
        dt=dt,
        robot=robot,
        payload=event,
        adapt=adapt,
    )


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
