"""One scenario: settings → experiment → run → summary figures, shared by ``run`` and sweeps.

A scenario is a flat mapping of settings (the keys of ``pinadapt run``'s TOML config plus
``robot``). :data:`KEYS` is the one table of those settings: what type each takes, where it
goes (:func:`~pinadapt.simulation.experiment.arm_experiment` or
:meth:`~pinadapt.simulation.experiment.Experiment.run`), its unit and label. ``pinadapt run``
and ``pinadapt sweep`` both read it, so a key added here (one line, plus its parameter in
``arm_experiment`` or ``Experiment.run``) is a ``run`` setting and sweepable at once.

:func:`run_scenario` runs one scenario to a :class:`ScenarioResult` whose ``status`` is
``ok``, ``diverged``, ``error`` or ``interrupted``, with scalar summary :data:`FIGURES`.
"""

from __future__ import annotations

import difflib
import functools
import hashlib
import json
import math
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .exceptions import ConfigError, DivergenceError, PinadaptError, SimulationInterrupted

if TYPE_CHECKING:
    from .model.robot import Robot
    from .simulation.experiment import Experiment
    from .simulation.loop import SimulationResult

#: Logging rate of a scenario by default [Hz] (``pinadapt run``'s plots cannot show more).
LOG_RATE = 200.0
#: Most logged rows by default; longer runs are decimated.
MAX_ROWS = 100_000

NUMBER = (int, float)


@dataclass(frozen=True)
class Key:
    """One scenario setting.

    Attributes:
        kind: Accepted TOML type(s); ``(int, float)`` for a number.
        goes_to: ``"robot"``, ``"experiment"`` (an ``arm_experiment`` keyword) or ``"run"``
            (an ``Experiment.run`` keyword).
        label: Short name for plots and messages.
        unit: Unit, for plot axes ("" when none).
        check: Extra check of a value of the right type: returns what is wrong, or ``None``.
    """

    kind: type | tuple[type, ...]
    goes_to: Literal["robot", "experiment", "run"]
    label: str
    unit: str = ""
    check: Callable[[Any], str | None] | None = None


def _at_least_one(value: Any) -> str | None:
    return None if value >= 1 else f"must be >= 1, got {value}"


def _three_numbers(value: Any) -> str | None:
    ok = len(value) == 3 and all(isinstance(x, NUMBER) and not isinstance(x, bool) for x in value)
    return None if ok else "must be a list of 3 numbers"


#: Every scenario setting. Add a key here (one line) and it is a ``pinadapt run`` config key
#: and sweepable.
KEYS: dict[str, Key] = {
    "robot": Key(str, "robot", "robot"),
    "t_final": Key(NUMBER, "experiment", "duration", "s"),
    "dt": Key(NUMBER, "experiment", "RK4 step", "s"),
    "payload_mass": Key(NUMBER, "experiment", "payload mass", "kg"),
    "payload_link": Key(str, "experiment", "payload link"),
    "payload_com": Key(list, "experiment", "payload centre of mass", "m", _three_numbers),
    "payload_time": Key(NUMBER, "experiment", "payload time", "s"),
    "amplitude": Key(NUMBER, "experiment", "trajectory amplitude", "rad"),
    "base_frequency": Key(NUMBER, "experiment", "base frequency", "rad/s"),
    "harmonics": Key(int, "experiment", "harmonics"),
    "bandwidth": Key(NUMBER, "experiment", "bandwidth Λ", "1/s"),
    "damping_rate": Key(NUMBER, "experiment", "damping rate", "1/s"),
    "adaptation_rate": Key(NUMBER, "experiment", "adaptation rate Γ", "1/s"),
    "initial_scale": Key(NUMBER, "experiment", "initial estimate scale"),
    "seed": Key(int, "experiment", "trajectory seed"),
    "log_every": Key(int, "run", "log every", "steps", _at_least_one),
}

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
}

Status = Literal["ok", "diverged", "error", "interrupted"]
STATUSES: tuple[str, ...] = ("ok", "diverged", "error", "interrupted")

_KIND_NAMES: dict[type | tuple[type, ...], str] = {
    str: "a string",
    int: "a whole number",
    bool: "true or false",
    list: "a list",
}


def closest(name: str, options: list[str] | tuple[str, ...] | dict[str, Any]) -> str:
    """`` (did you mean 'x'?)`` for the closest of ``options``, or "" when none is close."""
    match = difflib.get_close_matches(name, list(options), n=1, cutoff=0.6)
    return f" (did you mean '{match[0]}'?)" if match else ""


def unknown_key(source: str, key: str, valid: list[str] | dict[str, Any]) -> ConfigError:
    """The error for an unknown setting: the closest valid key and all of them."""
    return ConfigError(
        source, f"unknown key '{key}'{closest(key, valid)}; keys are: {', '.join(sorted(valid))}"
    )


def check_value(source: str, key: str, value: Any) -> Any:
    """``value`` checked against ``KEYS[key]`` (numbers of number keys become floats).

    Raises:
        ConfigError: Unknown key, wrong type, or a value its key's check refuses.
    """
    spec = KEYS.get(key)
    if spec is None:
        raise unknown_key(source, key, KEYS)
    wrong_bool = isinstance(value, bool) != (spec.kind is bool)
    if wrong_bool or not isinstance(value, spec.kind):
        kind = _KIND_NAMES.get(spec.kind, "a number")
        raise ConfigError(source, f"'{key}' must be {kind}, got {value!r}")
    if spec.check is not None and (problem := spec.check(value)) is not None:
        raise ConfigError(source, f"'{key}' {problem}")
    if spec.kind == NUMBER and isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, list):
        return [float(x) if isinstance(x, (int, float)) else x for x in value]
    return value


def check_settings(settings: Mapping[str, Any], source: str = "scenario") -> dict[str, Any]:
    """A checked copy of ``settings`` (see :func:`check_value`), in the order given.

    Raises:
        ConfigError: An unknown key (listing the valid ones), a wrong type or a bad value.
    """
    return {key: check_value(source, key, value) for key, value in settings.items()}


def scenario_id(settings: Mapping[str, Any]) -> str:
    """A stable id of checked settings: 12 hex digits of the SHA-256 of their canonical JSON.

    The order of keys does not matter, nor ``1`` against ``1.0`` for a number setting.
    """
    text = json.dumps(check_settings(settings), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:12]


# --------------------------------------------------------------------------- robots
def is_example(spec: str) -> bool:
    """Whether ``spec`` names an example robot (a file of that name wins)."""
    from .model.robot import EXAMPLES

    return spec in EXAMPLES and not Path(spec).exists()


def robot_spec(spec: str) -> str:
    """What loads the robot again elsewhere: an example name or an absolute path."""
    return spec if is_example(spec) else str(Path(spec).resolve())


def load_robot(spec: str) -> Robot:
    """A :class:`~pinadapt.model.robot.Robot` from a URDF path or an example name.

    Raises:
        UnknownRobotError: Neither an existing file nor a known example name.
    """
    from .model.robot import Robot

    path = Path(spec)
    if is_example(spec):
        return Robot.from_example(spec)
    if path.suffix.lower() in {".urdf", ".xml"} or path.exists():
        return Robot.from_urdf(path)
    return Robot.from_example(spec)  # raises, listing the known names


@functools.lru_cache(maxsize=8)
def _cached_robot(spec: str, stamp: int) -> Robot:
    return load_robot(spec)


def _robot(spec: str) -> Robot:
    """:func:`load_robot`, cached per process (robots are immutable; a changed file reloads)."""
    try:
        stamp = 0 if is_example(spec) else Path(spec).stat().st_mtime_ns
    except OSError:
        stamp = -1
    return _cached_robot(spec, stamp)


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
        from .simulation.experiment import arm_experiment

        checked = check_settings(settings, source)
        if "robot" not in checked:
            raise ConfigError(source, "no robot: give robot = an example name or a URDF path")
        robot = (_robot if cache else load_robot)(checked["robot"])
        targets: dict[str, dict[str, Any]] = {"robot": {}, "experiment": {}, "run": {}}
        for key, value in checked.items():
            targets[KEYS[key].goes_to][key] = value
        experiment = arm_experiment(robot, **targets["experiment"])
        options = targets["run"]
        if "log_every" not in options:
            # About LOG_RATE (the plots cannot show more), never more than MAX_ROWS rows; the
            # summary statistics use every step regardless.
            options["log_every"] = max(
                1,
                round(1.0 / (LOG_RATE * experiment.dt)),
                math.ceil(experiment.steps / MAX_ROWS),
            )
        return cls(checked, experiment, options)

    def run(self, progress: Callable[[int, int], None] | None = None) -> SimulationResult:
        """Simulate (raises :class:`DivergenceError`, :class:`SimulationInterrupted`)."""
        return self.experiment.run(progress=progress, **self.run_options)

    def summary(self, result: SimulationResult) -> dict[str, Any]:
        """The ``summary.json`` content of ``result``, with its :func:`figures`."""
        data = summary_dict(self.experiment, result, robot=robot_spec(self.settings["robot"]))
        data["base_parameter_names"] = list(result.parameter_names)
        data["figures"] = figures(result)
        return data


def summary_dict(
    setup: Experiment, result: SimulationResult, *, robot: str | None
) -> dict[str, Any]:
    """A run's summary as plain data (``summary.json`` of ``replay`` and ``run``)."""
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
        "payload_time": s.payload_time,
        "dt": s.dt,
        "t_final": s.t_final,
        "steps": s.steps,
        "peak_tau": s.peak_tau,
        "lyapunov_max_rise": s.lyapunov_max_rise,
        "partial": s.partial,
        "reason": s.reason,
        "wall_time_s": s.wall_time_s,
    }
    if setup.payload is not None:
        payload = setup.payload.payload
        data["payload"] = {
            "mass": payload.mass,
            "link": payload.link,
            "com": payload.com,
            "time": setup.payload.time,
        }
    return data


def figures(result: SimulationResult | None) -> dict[str, float]:
    r"""The scalar :data:`FIGURES` of a (possibly partial) run; NaN where unknown.

    RMS figures are :math:`\sqrt{\sum_i \mathrm{rms}_i^2}` (the RMS of :math:`\|e\|`), the
    parameter error is :math:`\|\hat\theta - \theta\| / \|\theta\|` at the end, and
    ``consistency`` is the largest rise of the Lyapunov function :math:`V` while the true
    parameters are constant (<= 0 up to integration error; Slotine & Li 1987).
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
    }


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


def run_scenario(
    settings: Mapping[str, Any],
    *,
    progress: Callable[[int, int], None] | None = None,
    cache: bool = True,
) -> ScenarioResult:
    """Prepare and run one scenario; every outcome is a :class:`ScenarioResult`.

    Bad settings and errors while building give ``error``, a blown-up loop ``diverged`` and
    Ctrl-C ``interrupted`` (with the partial run); warnings go into the message.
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
    notes += [f"warning: {w.message}" for w in caught]
    return ScenarioResult(
        settings=dict(settings),
        status=status,
        message="; ".join(notes),
        figures=figures(result),
        result=result,
        scenario=scenario,
        error=failure,
    )
