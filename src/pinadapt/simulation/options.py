"""The option objects of :func:`~pinadapt.simulation.experiment.arm_experiment`.

Each groups the settings of one concern; their defaults are the table's
(:mod:`pinadapt.settings`):

- :class:`PayloadOptions`: the payload the true arm picks up;
- :class:`TrajectoryOptions`: the desired motion;
- :class:`PriorOptions`: the initial estimate;
- :class:`~pinadapt.control.gains.GainOptions`: the gain rule's rates;
- :class:`~pinadapt.control.adaptation.options.LawOptions`: the adaptation law and what adapts;
- :class:`LoopOptions`: a loop like the robot's (sampled control, sensors, actuators,
  friction), applied by :func:`~pinadapt.simulation.hardware.with_loop`;
- :class:`PlantOptions`: the true arm, when it is not the model, and the engine that
  simulates it (:mod:`pinadapt.simulation.true_arm`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..control.controller import check_adaptation_acceleration
from ..control.digital import Sampling
from ..exceptions import InvalidValueError
from ..settings import default
from .sensors import Sensors


@dataclass(frozen=True)
class PayloadOptions:
    """A payload the true arm picks up.

    Attributes:
        mass: Mass [kg]; ``None`` or 0 for none.
        link: Link or frame carrying it (default the end of the serial chain).
        com: Its centre of mass in that frame [m].
        time: Attachment time [s] (default 40 % of the run).
    """

    mass: float | None = default("payload_mass")
    link: str | None = default("payload_link")
    com: tuple[float, float, float] | Any = tuple(default("payload_com"))
    time: float | None = default("payload_time")


@dataclass(frozen=True)
class TrajectoryOptions:
    """The desired motion.

    Attributes:
        trajectory: A :class:`~pinadapt.control.trajectory.Trajectory`, a trajectory TOML file
            (written by ``pinadapt excite``), ``"sines"``, or ``None``: the arm's designed
            exciting trajectory (cached per arm).
        amplitude: Sum of sines: largest excursion of each joint [rad, m]; giving any of
            these three selects the sum of sines.
        base_frequency: Sum of sines: lowest frequency [rad/s].
        harmonics: Sum of sines: sines per joint.
    """

    trajectory: Any = default("trajectory")
    amplitude: float | None = None
    base_frequency: float | None = None
    harmonics: int | None = None

    def sines(self) -> dict[str, Any]:
        """The sum of sines' settings that were given."""
        given = {
            "amplitude": self.amplitude,
            "base_frequency": self.base_frequency,
            "harmonics": self.harmonics,
        }
        return {k: v for k, v in given.items() if v is not None}


@dataclass(frozen=True)
class PriorOptions:
    """The initial estimate :math:`\\hat\\theta(0)`.

    Attributes:
        prior: ``"perturbed"`` (every body's masses 20–40 % off, seeded) or ``"true"``
            (see :data:`~pinadapt.simulation.experiment.PRIORS`); default ``"perturbed"``,
            or ``"true"`` when only ``initial_scale`` is given.
        initial_scale: :math:`\\hat\\theta(0)` = scale x the prior.
        seed: Seed of the perturbation (and of the sum of sines' phases).
    """

    prior: str | None = None
    initial_scale: float | None = default("initial_scale")
    seed: int = default("seed")

    def chosen(self) -> str:
        """The prior in force: given, ``"true"`` with a scale alone, else the default."""
        if self.prior is not None:
            return self.prior
        return "true" if self.initial_scale is not None else str(default("prior"))


@dataclass(frozen=True)
class LoopOptions:
    """A loop like the robot's (see :mod:`pinadapt.simulation.hardware`).

    The defaults are the continuous loop: every option off.
    """

    control_rate: float | None = default("control_rate")
    discrete_update: str = default("discrete_update")
    delay: bool = default("delay")
    position_noise: float = default("position_noise")
    encoder_counts: int | None = default("encoder_counts")
    noise_seed: int = default("noise_seed")
    velocity_filter: float | None = default("velocity_filter")
    velocity_filter_order: int = default("velocity_filter_order")
    torque_limits: Any = default("torque_limits")
    saturation_aware: bool = default("saturation_aware")
    adaptation_acceleration: str | None = default("adaptation_acceleration")
    friction: Any = default("friction")
    friction_smoothing: float = default("friction_smoothing")
    adapt_friction: bool = default("adapt_friction")
    adapt_armature: bool = default("adapt_armature")

    def __post_init__(self) -> None:
        if self.control_rate is None:
            needs = [
                name
                for name, on in (
                    ("delay", self.delay),
                    ("position_noise", self.position_noise != 0.0),
                    ("encoder_counts", self.encoder_counts is not None),
                    ("velocity_filter", self.velocity_filter is not None),
                    ("discrete_update", self.discrete_update != "euler"),
                )
                if on
            ]
            if needs:
                verb = "needs" if len(needs) == 1 else "need"
                raise InvalidValueError(
                    "', '".join(needs), f"{verb} a control rate (control_rate / --control-rate HZ)"
                )
        no_limits = self.torque_limits is None or (
            isinstance(self.torque_limits, str) and self.torque_limits == "none"
        )
        if self.saturation_aware and no_limits:
            raise InvalidValueError("saturation_aware", "needs torque limits (torque_limits)")
        if self.adaptation_acceleration is not None:
            check_adaptation_acceleration(self.adaptation_acceleration)
        self.sensors()  # checks noise and counts
        self.sampling()  # checks rate, update, filter

    def law_acceleration(self, law: str) -> str:
        """The acceleration of ``law``'s regressor (``adaptation_acceleration``, resolved).

        As given, else ``"desired"`` where the measured positions are noisy (position noise
        or an encoder) and ``"reference"`` elsewhere. With noise, :math:`\\ddot q_r`'s
        :math:`-\\Lambda \\dot e` and :math:`s` share the measured velocity's noise, and the
        mean of their product drives the inertia estimates (:class:`~pinadapt.SlotineLi`'s
        ``adaptation_acceleration``), fastest where :math:`\\Gamma` is largest: on the
        scenario matrix (1 kHz, 1e-4 rad, 50 Hz filter, 1 kg payload) the gradient law
        diverged on kinova (at 3.8 s) and UR10 (8.6 s), whose weakly excited wrist directions
        get the largest gains; with the desired acceleration both track at 2.2 x their
        continuous loop's error, as the other arms do (within 5 % of their errors before).
        The composite law keeps the reference acceleration: its estimate follows mostly the
        prediction error, whose filtered regressor holds no acceleration, and there the
        cross term the desired one brings (:class:`~pinadapt.SlotineLi`) made xArm7's and
        kinova's after-payload errors 1.5 and 1.3 x larger (the other arms within 1 %). The
        law ``none`` adapts nothing and keeps the reference one (no second regressor).

        Args:
            law: The adaptation law's name (``AdaptationLaw.name``).

        Returns:
            ``"reference"`` or ``"desired"``.
        """
        if self.adaptation_acceleration is not None:
            return self.adaptation_acceleration
        noisy = self.measures_noise()
        return "desired" if noisy and law not in ("composite", "none") else "reference"

    def measures_noise(self) -> bool:
        """Whether the controller's positions are noisy: position noise or an encoder."""
        return self.position_noise != 0.0 or self.encoder_counts is not None

    def is_default(self) -> bool:
        """Whether every option is at its default (the continuous loop)."""
        for item in dataclasses.fields(self):
            value = getattr(self, item.name)
            if isinstance(value, np.ndarray) or value != item.default:
                return False
        return True

    def sampling(self) -> Sampling | None:
        """The controller's sampling, or ``None`` in continuous time."""
        if self.control_rate is None:
            return None
        return Sampling(
            float(self.control_rate),
            update=self.discrete_update,
            delay=self.delay,
            velocity_filter=self.velocity_filter,
            filter_order=self.velocity_filter_order,
        )

    def sensors(self) -> Sensors:
        """The position sensors."""
        return Sensors(self.position_noise, self.encoder_counts, self.noise_seed)

    def rate_limit(self, dt: float) -> float:
        """A quick bound [1/s] on the fastest closed-loop mode with this loop.

        :math:`\\min(0.5/dt,\\ 0.5 f_s,\\ 2\\pi f_c / 4)` (step, control rate :math:`f_s`,
        velocity filter cut-off :math:`f_c`); the gain rule checks the loop itself
        (:func:`~pinadapt.control.stability.fastest_rate`), which is what runs use.
        """
        limit = 0.5 / dt
        if self.control_rate is not None:
            limit = min(limit, 0.5 * float(self.control_rate))
        if self.velocity_filter is not None:
            limit = min(limit, 2.0 * np.pi * float(self.velocity_filter) / 4.0)
        return float(limit)

    def settings(self) -> dict[str, Any]:
        """Every setting, JSON-ready (for summaries)."""
        out = dataclasses.asdict(self)
        limits = out["torque_limits"]
        if isinstance(limits, np.ndarray):
            out["torque_limits"] = limits.tolist()
        return out


@dataclass(frozen=True)
class PlantOptions:
    """The true arm (see :mod:`pinadapt.simulation.true_arm`).

    Attributes:
        robot: The plant: a URDF or MJCF file or a :class:`~pinadapt.model.robot.Robot`;
            ``None``: the model itself (rigid bodies).
        engine: ``"pinocchio"`` (RK4 on ``pin.aba``) or ``"mujoco"`` (MuJoCo's own step; the
            controller then runs sampled, at the control rate or every step).
        contacts: MuJoCo: keep the file's contacts (default off).
        integrator: MuJoCo's integrator: ``"rk4"`` (default, as the Pinocchio plant) or
            ``"euler"`` (semi-implicit in the joint damping).
    """

    robot: Any = default("plant")
    engine: str = default("engine")
    contacts: bool = default("contacts")
    integrator: str = default("mujoco_integrator")
