"""Running one scenario: settings → experiment → run → summary and figures."""

from __future__ import annotations

import functools
import json
import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from ..exceptions import (
    ConfigError,
    DivergenceError,
    PinadaptError,
    PinadaptWarning,
    SimulationInterrupted,
)
from ..model.loading import is_example, load_robot, parse_locked, robot_spec
from ..settings import MAX_LOG_ROWS, log_every
from .options import experiment_options
from .settings import KEYS, check_settings

if TYPE_CHECKING:
    from ..model.robot import Robot
    from ..simulation.experiment import Experiment
    from ..simulation.loop import SimulationResult

#: Most logged rows by default (:data:`pinadapt.settings.MAX_LOG_ROWS`).
MAX_ROWS = MAX_LOG_ROWS

#: Scalar summary figures of a run: name → (label, unit).
FIGURES: dict[str, tuple[str, str]] = {
    "rms_before": ("RMS tracking error before payload", "rad"),
    "rms_after": ("RMS tracking error after payload", "rad"),
    "final_error": ("final tracking-error norm", "rad"),
    "peak_tau": ("peak torque", "N·m"),
    "parameter_error": ("relative parameter error", ""),
    "consistency": ("largest Lyapunov rise", "J"),
    "t_end": ("simulated time", "s"),
    "wall_time_s": ("wall time", "s"),
    "saturated_fraction": ("share of control periods saturated", ""),
    "torque_limit_ratio": ("peak torque over its limit", ""),
    "consistent_fraction": ("share of physically consistent estimates", ""),
}

Status = Literal["ok", "diverged", "error", "interrupted"]
STATUSES: tuple[str, ...] = ("ok", "diverged", "error", "interrupted")


# --------------------------------------------------------------------------- robots
def robot_of(settings: Mapping[str, Any]) -> Robot:
    """The robot of checked ``settings``: ``robot`` with ``package_dir`` and ``lock_joint``."""
    return load_robot(
        settings["robot"],
        package_dirs=settings.get("package_dir") or (),
        locked_joints=parse_locked(settings.get("lock_joint") or ()),
    )


@functools.lru_cache(maxsize=8)
def _cached_robot(key: str, stamp: int) -> Robot:
    return robot_of(json.loads(key))


def _robot(settings: Mapping[str, Any]) -> Robot:
    """:func:`robot_of`, cached per process (robots are immutable; a changed file reloads)."""
    spec = settings["robot"]
    try:
        stamp = 0 if is_example(spec) else Path(spec).stat().st_mtime_ns
    except OSError:
        stamp = -1
    keys = ("robot", "package_dir", "lock_joint")
    return _cached_robot(json.dumps({k: settings[k] for k in keys if k in settings}), stamp)


# --------------------------------------------------------------------------- scenarios
@dataclass(frozen=True)
class Scenario:
    """Checked settings with their experiment, ready to run.

    Attributes:
        settings: The checked settings (with ``robot``).
        experiment: The experiment they build.
        run_options: Keywords of :meth:`~pinadapt.simulation.experiment.Experiment.run`.
    """

    settings: Mapping[str, Any]
    experiment: Experiment = field(repr=False)
    run_options: Mapping[str, Any]

    @classmethod
    def prepare(
        cls, settings: Mapping[str, Any], *, source: str = "scenario", cache: bool = False
    ) -> Scenario:
        """Check ``settings`` and build the experiment (robot loaded, cached if ``cache``).

        Raises:
            ConfigError: Bad settings or no ``robot``.
            PinadaptError: What :func:`~pinadapt.simulation.experiment.arm_experiment` raises.
        """
        from ..simulation.experiment import arm_experiment

        checked = check_settings(settings, source)
        if "robot" not in checked:
            raise ConfigError(source, "no robot: give robot = an example name or a URDF path")
        robot = (_robot if cache else robot_of)(checked)
        experiment = arm_experiment(robot, **experiment_options(checked))
        options = {k: v for k, v in checked.items() if KEYS[k].goes_to == "run"}
        options["log_every"] = log_every(experiment.dt, experiment.steps, options.get("log_every"))
        return cls(checked, experiment, options)

    def run(self, progress: Callable[[int, int], None] | None = None) -> SimulationResult:
        """Simulate (raises :class:`DivergenceError`, :class:`SimulationInterrupted`)."""
        return self.experiment.run(progress=progress, **self.run_options)

    def summary(
        self, result: SimulationResult, windows: Sequence[tuple[float, float]] = ()
    ) -> dict[str, Any]:
        """The ``summary.json`` content of ``result``.

        :func:`summary_dict` with the robot's loading options, the base parameters' names and
        the :func:`figures`.
        """
        settings = self.settings
        data = summary_dict(
            self.experiment, result, robot=robot_spec(settings["robot"]), windows=windows
        )
        known = data.get("physically_consistent_fraction")  # summary_dict's, not computed again
        data["figures"] = figures(result, self.experiment, consistent=known)
        data["base_parameter_names"] = list(result.parameter_names)
        data["package_dirs"] = [str(Path(d).resolve()) for d in settings.get("package_dir") or ()]
        data["locked_joints"] = parse_locked(settings.get("lock_joint") or ())
        return data


def rounded_time(value: float | None) -> float | None:
    """A time [s] without the round-off of ``k·dt`` (1.2, not 1.2000000000000002)."""
    return None if value is None else round(float(value), 9)


def summary_dict(
    setup: Any,
    result: Any,
    *,
    robot: str | None,
    windows: Sequence[tuple[float, float]] = (),
) -> dict[str, Any]:
    """A run's summary as plain data: the core of every ``summary.json``.

    ``replay``, ``run`` and kept sweep runs write it (its keys are documented in the README,
    "summary.json"); the commands add keys of their own.
    """
    from ..simulation.statistics import window_statistics

    s = result.summary
    data: dict[str, Any] = {
        "experiment": setup.name,
        "robot": robot,
        "rms_before": s.rms_before,
        "rms_after": s.rms_after,
        "final_error_norm": s.final_error_norm,
        "theta_hat_final": s.theta_hat_final,
        "theta_true_final": s.theta_true_final,
        "parameter_names": list(result.parameter_names),
        "payload_time": rounded_time(s.payload_time),
        "dt": s.dt,
        "t_final": rounded_time(s.t_final),
        "steps": s.steps,
        "peak_tau": s.peak_tau,
        "lyapunov_max_rise": s.lyapunov_max_rise,
        "partial": s.partial,
        "reason": s.reason,
        "wall_time_s": s.wall_time_s,
        "backend": s.backend,
        "backend_reason": s.backend_reason,
        "compile_time_s": s.compile_time_s,
    }
    if s.payload_time is None:  # then rms_before covers the whole run: say so
        data["rms_whole_run"] = s.rms_before
    if setup.payload is not None:
        payload = setup.payload.payload
        data["payload"] = {
            "mass": payload.mass,
            "link": payload.link,
            "com": payload.com,
            "time": rounded_time(setup.payload.time),
        }
    data["windows"] = [w.as_dict() for w in window_statistics(result, windows or None)]
    data.update(law_keys(setup))
    data.update(loop_keys(setup, result))
    if getattr(setup, "gains", None) is not None:
        data["gains"] = setup.gains.settings()
    data.update(physical_keys(setup.controller.parameterization, result))
    return data


def law_keys(setup: Any) -> dict[str, Any]:
    """``law`` (its name), ``law_settings``, ``adapt`` and ``theta_hat_initial`` of a run."""
    law = setup.controller.law
    return {
        "law": law.name,
        "law_settings": law.settings(),
        "adapt": setup.adapt,
        "theta_hat_initial": setup.theta_hat0,
    }


def loop_keys(setup: Any, result: Any) -> dict[str, Any]:
    """``loop``, ``adaptation_acceleration``, ``saturated_fraction`` and ``torque_noise_rms``.

    ``loop`` holds every loop setting as given, ``adaptation_acceleration`` the acceleration
    the run's controller handed its law (``SlotineLi.adaptation_acceleration``; by default
    :meth:`~pinadapt.simulation.options.LoopOptions.law_acceleration`).
    """
    from ..simulation.options import LoopOptions

    options = setup.loop if setup.loop is not None else LoopOptions()
    s = result.summary
    return {
        "loop": options.settings(),
        "adaptation_acceleration": getattr(
            setup.controller, "adaptation_acceleration", "reference"
        ),
        "saturated_fraction": s.saturated_fraction,
        "torque_noise_rms": s.torque_noise_rms,
    }


def physical_keys(parameterization: Any, result: Any) -> dict[str, Any]:
    """Physical-units keys: the payload estimate and truth, the share of physical estimates.

    ``payload_estimate`` and ``payload_true`` ({mass [kg], com [m], inertia about the COM
    [kg·m²]}, in the payload frame) where a payload is adapted; ``physically_consistent_fraction``
    (logged rows at which every adapted body's pseudo-inertia is positive definite) where the
    parameters are whole bodies.
    """
    out: dict[str, Any] = {}
    bodies = getattr(parameterization, "bodies", None)
    if bodies:
        from ..model.pseudo_inertia import consistent_fraction

        out["physically_consistent_fraction"] = consistent_fraction(result.theta_hat, bodies)
    physical = getattr(parameterization, "physical", None)
    if physical is not None and result.theta_hat.shape[0]:
        out["payload_estimate"] = physical(result.theta_hat[-1]).as_dict()
        truth = result.summary.theta_true_final
        out["payload_true"] = None if truth is None else physical(truth).as_dict()
    return out


def figures(
    result: SimulationResult | None, setup: Any = None, *, consistent: float | None = None
) -> dict[str, float]:
    r"""The scalar :data:`FIGURES` of a (possibly partial) run; NaN where unknown.

    RMS figures are :math:`\sqrt{\sum_i \mathrm{rms}_i^2}` (the RMS of :math:`\|e\|`), the
    parameter error is :math:`\|\hat\theta - \theta\| / \|\theta\|` at the end, and
    ``consistency`` is the largest rise of the Lyapunov function :math:`V` while the true
    parameters are constant (<= 0 up to integration error; Slotine & Li 1987).
    ``saturated_fraction`` is the summary's share of saturated control periods. With the run's
    ``setup`` (its :class:`~pinadapt.simulation.experiment.Experiment`),
    ``torque_limit_ratio`` is :math:`\max_i \max_t |\tau_i| / \bar\tau_i` over the joints
    with a torque limit (<= 1: within the limits), and ``consistent_fraction`` the share of
    logged rows at which every adapted body's pseudo-inertia is positive definite (where the
    parameters are whole bodies; Wensing et al. 2017), or ``consistent`` where it is known.
    """
    nan = math.nan
    if result is None:
        return dict.fromkeys(FIGURES, nan)
    s = result.summary
    error = nan
    if s.theta_true_final is not None and s.theta_hat_final.size:
        truth = float(np.linalg.norm(s.theta_true_final))
        diff = float(np.linalg.norm(s.theta_hat_final - s.theta_true_final))
        error = diff / truth if truth > 0 else nan
    return {
        "rms_before": float(np.linalg.norm(s.rms_before)),
        "rms_after": nan if s.rms_after is None else float(np.linalg.norm(s.rms_after)),
        "final_error": float(s.final_error_norm),
        "peak_tau": float(np.max(s.peak_tau)) if s.peak_tau.size else nan,
        "parameter_error": error,
        "consistency": nan if s.lyapunov_max_rise is None else float(s.lyapunov_max_rise),
        "t_end": float(s.t_final),
        "wall_time_s": float(s.wall_time_s),
        "saturated_fraction": nan if s.saturated_fraction is None else s.saturated_fraction,
        **_setup_figures(result, setup, consistent),
    }


def _setup_figures(
    result: SimulationResult, setup: Any, consistent: float | None
) -> dict[str, float]:
    """``torque_limit_ratio`` and ``consistent_fraction`` of ``result`` (NaN where unknown)."""
    nan = math.nan
    out = {"torque_limit_ratio": nan, "consistent_fraction": nan}
    if setup is None:
        return out
    limits = setup.controller.torque_limits
    peak = result.summary.peak_tau
    if limits is not None and peak.size and np.isfinite(limits).any():
        limited = np.isfinite(limits)
        out["torque_limit_ratio"] = float(np.max(peak[limited] / limits[limited]))
    bodies = getattr(setup.controller.parameterization, "bodies", None)
    if consistent is not None:
        out["consistent_fraction"] = consistent
    elif bodies:
        from ..model.pseudo_inertia import consistent_fraction

        out["consistent_fraction"] = consistent_fraction(result.theta_hat, bodies)
    return out


@dataclass(frozen=True)
class ScenarioResult:
    """The outcome of one scenario.

    Attributes:
        settings: The settings as given.
        status: ``ok``, ``diverged``, ``error`` or ``interrupted``.
        message: Why it is not ``ok`` (and any warnings), else "".
        figures: The :data:`FIGURES` (NaN where unknown; from the partial run when it stopped).
        result: The full or partial run, if any.
        scenario: The prepared scenario, if the settings were valid.
        error: The exception that stopped it, if any.
    """

    settings: Mapping[str, Any]
    status: Status
    message: str
    figures: Mapping[str, float]
    result: SimulationResult | None = field(default=None, repr=False, compare=False)
    scenario: Scenario | None = field(default=None, repr=False, compare=False)
    error: BaseException | None = field(default=None, repr=False, compare=False)


def _own(caught: warnings.WarningMessage) -> bool:
    """Whether a caught warning is pinadapt's: a :class:`PinadaptWarning`, or from its code."""
    if issubclass(caught.category, PinadaptWarning):
        return True
    package = Path(__file__).resolve().parents[1]
    try:
        return Path(caught.filename).resolve().is_relative_to(package)
    except (OSError, ValueError):
        return False


def run_scenario(
    settings: Mapping[str, Any],
    *,
    progress: Callable[[int, int], None] | None = None,
    cache: bool = True,
) -> ScenarioResult:
    """Prepare and run one scenario; every outcome is a :class:`ScenarioResult`.

    Bad settings and errors while building give ``error``, a blown-up loop ``diverged`` and
    Ctrl-C ``interrupted`` (with the partial run). pinadapt's own warnings go into the message
    (:func:`_own`); a dependency's (e.g. a ``ResourceWarning`` of a temporary folder) is
    issued again outside, where the warning filters show or drop it as usual.
    """
    status: Status = "ok"
    result: SimulationResult | None = None
    scenario: Scenario | None = None
    failure: PinadaptError | None = None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            scenario = Scenario.prepare(settings, cache=cache)
            result = scenario.run(progress)
        except DivergenceError as error:
            status, failure, result = "diverged", error, error.partial  # type: ignore[assignment]
        except SimulationInterrupted as error:
            status, failure = "interrupted", error
            result = error.partial  # type: ignore[assignment]
        except PinadaptError as error:
            status, failure = "error", error
    notes = [str(failure)] if failure is not None else []
    notes += [f"warning: {w.message}" for w in caught if _own(w)]
    for w in caught:
        if not _own(w):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno, source=w.source)
    return ScenarioResult(
        settings=dict(settings),
        status=status,
        message="; ".join(notes),
        figures=figures(result, None if scenario is None else scenario.experiment),
        result=result,
        scenario=scenario,
        error=failure,
    )
