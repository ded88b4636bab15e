"""The one table of settings: every knob of a run, its type, default, unit, help and commands.

A setting is a keyword of the Python API (grouped into the option objects of
:func:`~pinadapt.simulation.experiment.arm_experiment`), a key of ``pinadapt run``'s TOML
config and of sweep files, and, where :attr:`Setting.commands` says so, a flag of those
commands (``t_final`` is ``--t-final``). Defaults are read through :func:`default` only, so
each lives here once (the style of python-control's ``config.defaults``). Adding a row makes
a key every command that takes its group understands, sweepable at once.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from .exceptions import ConfigError, did_you_mean

#: A TOML number (an int or a float; never a bool).
NUMBER = (int, float)

#: Logging rate of a run by default [Hz] (its plots cannot show more); see :func:`log_every`.
LOG_RATE = 200.0
#: Most log rows of a run by default; longer runs are decimated.
MAX_LOG_ROWS = 100_000

#: How each group's settings reach a run: the option object that holds them.
GROUPS = (
    "scenario",
    "robot",
    "payload",
    "trajectory",
    "prior",
    "gains",
    "law",
    "loop",
    "plant",
    "run",
    "output",
)


@dataclass(frozen=True)
class Flag:
    """How a setting reads as a command-line flag (``argparse`` arguments).

    Attributes:
        type: The value's type (``None`` for a switch).
        nargs: How many values (``None``: one).
        metavar: The values' names in the help.
        choices: The values allowed.
        repeat: The flag may be given several times (the values are collected).
    """

    type: Callable[[str], Any] | None = float
    nargs: int | None = None
    metavar: str | tuple[str, ...] | None = None
    choices: tuple[Any, ...] | None = None
    repeat: bool = False


@dataclass(frozen=True)
class Setting:
    """One setting of a run.

    Attributes:
        name: Its key (TOML, Python keyword); the flag is ``--`` + name with dashes.
        kind: Accepted TOML type(s); :data:`NUMBER` for a number.
        group: Which option object it belongs to (:data:`GROUPS`).
        default: Its default (``None``: none, or a rule decides; see ``help``).
        help: One line for ``--help`` and the documentation.
        unit: Unit for plot axes and messages ("" when none).
        label: Short name for plots (default: the name with spaces).
        commands: The commands that take it as a flag (every setting is a TOML key of
            ``run`` and of sweep files unless its group is ``output``).
        flag: How the flag parses (``None``: not a flag).
        check: Extra check of a value of the right type: what is wrong, or ``None``.
    """

    name: str
    kind: type | tuple[type, ...]
    group: str
    default: Any = None
    help: str = ""
    unit: str = ""
    label: str = ""
    commands: tuple[str, ...] = ()
    flag: Flag | None = None
    check: Callable[[Any], str | None] | None = None

    def __post_init__(self) -> None:
        if self.group not in GROUPS:
            raise ValueError(f"setting {self.name!r}: unknown group {self.group!r}")
        if not self.label:
            object.__setattr__(self, "label", self.name.replace("_", " "))

    @property
    def option(self) -> str:
        """The command-line flag, e.g. ``--t-final``."""
        return "--" + self.name.replace("_", "-")

    @property
    def goes_to(self) -> str:
        """``"robot"``, ``"run"`` (an :meth:`Experiment.run` keyword) or ``"experiment"``."""
        if self.group in ("robot", "run"):
            return self.group
        return "experiment"


def _at_least_one(value: Any) -> str | None:
    return None if value >= 1 else f"must be >= 1, got {value}"


def _three_numbers(value: Any) -> str | None:
    ok = len(value) == 3 and all(isinstance(x, NUMBER) and not isinstance(x, bool) for x in value)
    return None if ok else "must be a list of 3 numbers"


def _friction_pairs(value: Any) -> str | None:
    pairs = value.values() if isinstance(value, dict) else [value]
    for pair in pairs:
        numbers = isinstance(pair, list) and len(pair) == 2
        if not numbers or not all(isinstance(x, NUMBER) and not isinstance(x, bool) for x in pair):
            return f"needs [viscous, coulomb] pairs, got {pair!r}"
    return None


def _option_values(value: Any) -> str | None:
    for key, item in value.items():
        if isinstance(item, (dict, list)):
            return f"{key} must be a number or true/false, got {item!r}"
    return None


def _limits_word(value: Any) -> str | None:
    if isinstance(value, str) and value not in ("urdf", "none"):
        return f"must be 'urdf', 'none', a number or a table, got {value!r}"
    return None


def _prior(text: str) -> str:
    """A prior's flag value: a built-in prior or an existing file (``argparse`` type)."""
    import argparse
    from pathlib import Path

    if text in ("perturbed", "true") or Path(text).is_file():
        return text
    raise argparse.ArgumentTypeError(
        f"invalid choice: {text!r} (choose from 'perturbed', 'true' or an identified.toml file"
        f"{did_you_mean(text, ('perturbed', 'true'))})"
    )


def _one_of(*valid: str) -> Callable[[Any], str | None]:
    def check(value: Any) -> str | None:
        return None if value in valid else f"must be one of {', '.join(valid)}, got {value!r}"

    return check


# Which commands take a setting as a flag: a scenario's (run, compare), its adaptation and
# loop (also replay --physical), and loading the robot (also info).
_RUN, _ALL, _LAW = ("run",), ("run", "compare"), ("run", "compare", "replay")
_ROBOT = ("run", "compare", "info", "identify")
_SWITCH = Flag(type=None)

_ROWS: tuple[Setting, ...] = (
    Setting("robot", str, "robot", None, "URDF or MJCF path, or an example name", label="robot"),
    Setting("t_final", NUMBER, "scenario", 10.0, "duration [s] (default 10)", "s", "duration",
            commands=_ALL, flag=Flag()),
    Setting("dt", NUMBER, "scenario", 1e-3, "RK4 step [s] (default 0.001)", "s", "RK4 step",
            commands=_ALL, flag=Flag()),
    Setting("package_dir", list, "robot", None, "folder that package:// mesh paths resolve"
            " against (repeatable; tried first)", commands=_ROBOT,
            flag=Flag(str, metavar="DIR", repeat=True)),
    Setting("lock_joint", list, "robot", None, "remove a joint, fixed at VALUE [rad or m] (default"
            " its neutral) (repeatable)", commands=_ROBOT,
            flag=Flag(str, metavar="NAME[=VALUE]", repeat=True)),
    Setting("payload_mass", NUMBER, "payload", None, "payload mass [kg] (default none)", "kg",
            "payload mass", commands=_ALL, flag=Flag()),
    Setting("payload_link", str, "payload", None, "link or frame carrying it (default the end of"
            " the serial chain)", label="payload link", commands=_ALL, flag=Flag(str)),
    Setting("payload_com", list, "payload", (0.0, 0.0, 0.0), "its COM [m]", "m",
            "payload centre of mass", _ALL, Flag(nargs=3, metavar=("X", "Y", "Z")), _three_numbers),
    Setting("payload_time", NUMBER, "payload", None, "attachment time [s] (default 40 % of the"
            " run)", "s", "payload time", commands=_ALL, flag=Flag()),
    Setting("trajectory", str, "trajectory", None, "trajectory TOML from 'pinadapt excite', or"
            " 'sines' (default: the arm's designed exciting trajectory, cached)", commands=_ALL,
            flag=Flag(str)),
    Setting("amplitude", NUMBER, "trajectory", 0.4, "sum of sines: largest excursion [rad, m]",
            "rad", "trajectory amplitude"),
    Setting("base_frequency", NUMBER, "trajectory", 0.6, "sum of sines: lowest frequency"
            " [rad/s]", "rad/s", "base frequency"),
    Setting("harmonics", int, "trajectory", 3, "sum of sines: sines per joint", label="harmonics"),
    Setting("prior", str, "prior", "perturbed", "initial estimate: perturbed (the URDF's masses"
            " 20-40 % off; default), true (its values), or an identified.toml from 'pinadapt"
            " identify'", label="prior", commands=_ALL, flag=Flag(_prior, metavar="PRIOR")),
    Setting("initial_scale", NUMBER, "prior", None, "θ̂(0) = this x the URDF's base parameters"
            " (default: --prior)", label="initial estimate scale", commands=_ALL, flag=Flag()),
    Setting("seed", int, "prior", 0, "seed of the prior's perturbation and the sines' phases",
            label="trajectory seed"),
    Setting("bandwidth", NUMBER, "gains", 10.0, "Λ [1/s] (default 10)", "1/s", "bandwidth Λ",
            commands=_ALL, flag=Flag()),
    Setting("damping_rate", NUMBER, "gains", 200.0, "K_D scaling [1/s] (default 200, at most what"
            " the loop carries)", "1/s", "damping rate", commands=_ALL, flag=Flag()),
    Setting("adaptation_rate", NUMBER, "gains", 5.0, "Γ scaling [1/s] (default 5)", "1/s",
            "adaptation rate Γ", commands=_ALL, flag=Flag()),
    Setting("law", str, "law", "gradient", "adaptation law (default gradient; see README)",
            label="adaptation law", commands=("run", "replay"),
            flag=Flag(str, choices=("gradient", "composite", "bregman", "none")),
            check=_one_of("gradient", "composite", "bregman", "none")),
    Setting("law_options", dict, "law", None, "the law's own options (TOML table; flag"
            " --law-option KEY=VALUE)", label="law options", check=_option_values),
    Setting("adapt", str, "law", "base", "which parameters adapt: base (default), standard (10"
            " per link), payload", label="adapted parameters", commands=_LAW,
            flag=Flag(str, choices=("base", "standard", "payload")),
            check=_one_of("base", "standard", "payload")),
    Setting("leakage", NUMBER, "law", 0.0, "σ-leakage toward θ̂(0) (default 0: none)",
            label="leakage σ", commands=_LAW, flag=Flag()),
    Setting("dead_zone", NUMBER, "law", 0.0, "no adaptation while ‖s‖ ≤ this [rad/s] (default"
            " 0)", "rad/s", "dead zone", commands=_LAW, flag=Flag()),
    Setting("control_rate", NUMBER, "loop", None, "sampled control at this rate [Hz]", "Hz",
            "control rate", commands=_LAW, flag=Flag(metavar="HZ")),
    Setting("discrete_update", str, "loop", "euler", "discrete estimate update over a period"
            " (default euler, the forward-Euler step)", label="discrete update", commands=_LAW,
            flag=Flag(str, choices=("euler", "rk4")), check=_one_of("euler", "rk4")),
    Setting("delay", bool, "loop", False, "apply each torque one period late", label="delay",
            commands=_LAW, flag=_SWITCH),
    Setting("position_noise", NUMBER, "loop", 0.0, "σ of Gaussian noise on q [rad]", "rad",
            "position noise", commands=_LAW, flag=Flag(metavar="RAD")),
    Setting("encoder_counts", int, "loop", None, "counts per revolution", label="encoder counts",
            commands=_LAW, flag=Flag(int, metavar="N")),
    Setting("noise_seed", int, "loop", 0, "seed of the position noise (default 0)",
            label="noise seed", commands=_LAW, flag=Flag(int)),
    Setting("velocity_filter", NUMBER, "loop", None, "velocity from a filtered differentiator of"
            " measured q, cut-off [Hz] (needs --control-rate)", "Hz", "velocity filter",
            commands=_LAW, flag=Flag(metavar="HZ")),
    Setting("velocity_filter_order", int, "loop", 2, "its order (default 2)",
            label="velocity filter order", commands=_LAW, flag=Flag(int, choices=(1, 2))),
    Setting("torque_limits", (str, int, float, dict), "loop", None, "saturate τ at the URDF's"
            " effort limits", "N·m", "torque limits", _LAW,
            Flag(str, choices=("urdf", "none")), _limits_word),
    Setting("saturation_aware", bool, "loop", False, "freeze adaptation on saturated joints' rows"
            " of s", label="saturation aware", commands=_LAW, flag=_SWITCH),
    Setting("adaptation_acceleration", str, "loop", None, "the acceleration in the law's"
            " regressor: the torque's reference q̈_r, or the desired q̈_d, free of the measured"
            " velocity's noise (default: desired where positions are noisy, except for the"
            " composite law and none; else reference)",
            label="adaptation acceleration", commands=_LAW,
            flag=Flag(str, choices=("reference", "desired"))),
    Setting("friction", (list, dict), "loop", None, "friction at every joint of the plant"
            " [N·m·s/rad, N·m]", label="friction", commands=_LAW,
            flag=Flag(nargs=2, metavar=("VISCOUS", "COULOMB")), check=_friction_pairs),
    Setting("friction_smoothing", NUMBER, "loop", 0.01, "v_s of the smoothed Coulomb friction"
            " tanh(q̇/v_s) [rad/s]", "rad/s", "friction smoothing"),
    Setting("adapt_friction", bool, "loop", False, "adapt the friction parameters too (needs"
            " --friction)", label="adapt friction", commands=_LAW, flag=_SWITCH),
    Setting("adapt_armature", bool, "loop", False, "adapt one rotor inertia (armature) per"
            " joint too", label="adapt armature", commands=_LAW, flag=_SWITCH),
    Setting("plant", str, "plant", None, "the true arm, a URDF or MJCF file (default: the"
            " model itself)", label="plant", commands=_ALL, flag=Flag(str, metavar="FILE")),
    Setting("engine", str, "plant", "pinocchio", "what simulates the plant: pinocchio"
            " (default) or mujoco (pip install 'pinadapt[mujoco]')", label="engine",
            commands=_ALL, flag=Flag(str, choices=("pinocchio", "mujoco")),
            check=_one_of("pinocchio", "mujoco")),
    Setting("contacts", bool, "plant", False, "MuJoCo: keep the plant file's contacts",
            label="contacts", commands=_ALL, flag=_SWITCH),
    Setting("mujoco_integrator", str, "plant", "rk4", "MuJoCo's integrator: rk4 (default) or"
            " euler", label="MuJoCo integrator", commands=_ALL,
            flag=Flag(str, choices=("rk4", "euler")), check=_one_of("rk4", "euler")),
    Setting("log_every", int, "run", None, "log every k-th step (default: about 200 Hz)", "steps",
            "log every", check=_at_least_one),
    Setting("backend", str, "run", "auto", "simulation loop: compiled C (needs a C compiler;"
            " cached), python, or auto = compiled where it covers the run (default;"
            " PINADAPT_BACKEND overrides)", label="backend", commands=_LAW,
            flag=Flag(str, choices=("auto", "compiled", "python")),
            check=_one_of("auto", "compiled", "python")),
    Setting("out", str, "output", None, "output folder", label="output folder"),
    Setting("html", str, "output", None, "also write an offline meshcat HTML animation"),
    Setting("view", bool, "output", False, "show the run in a live meshcat viewer"),
    Setting("quiet", bool, "output", False, "no progress bar, less output"),
)  # fmt: skip

#: Every setting, by name.
SETTINGS: dict[str, Setting] = {row.name: row for row in _ROWS}

#: How a TOML value's expected type is named in error messages.
KIND_NAMES: dict[type | tuple[type, ...], str] = {
    str: "a string",
    int: "a whole number",
    bool: "true or false",
    list: "a list",
    dict: "a table",
}


def default(name: str) -> Any:
    """The default of setting ``name``.

    Raises:
        ConfigError: No such setting (the closest is suggested).
    """
    if name not in SETTINGS:
        raise unknown_key("settings", name, SETTINGS)
    value = SETTINGS[name].default
    return list(value) if isinstance(value, tuple) else value


def of_group(*groups: str) -> dict[str, Setting]:
    """The settings of ``groups``, in table order."""
    return {name: row for name, row in SETTINGS.items() if row.group in groups}


#: `` (did you mean 'x'?)`` for the closest of some options, or "" (one helper for all).
closest = did_you_mean


def unknown_key(source: str, key: str, valid: Mapping[str, Any] | list[str]) -> ConfigError:
    """The error for an unknown setting: the closest valid key and all of them."""
    return ConfigError(
        source, f"unknown key '{key}'{closest(key, valid)}; keys are: {', '.join(sorted(valid))}"
    )


def check_value(
    source: str, key: str, value: Any, table: Mapping[str, Setting] | None = None
) -> Any:
    """``value`` checked against setting ``key`` (numbers of number keys become floats).

    Args:
        source: Where the value came from, for messages.
        key: The setting.
        value: Its value (a TOML value).
        table: The settings allowed here (default: all of :data:`SETTINGS`).

    Raises:
        ConfigError: Unknown key, wrong type, or a value its check refuses.
    """
    table = SETTINGS if table is None else table
    spec = table.get(key)
    if spec is None:
        raise unknown_key(source, key, table)
    wrong_bool = isinstance(value, bool) != (spec.kind is bool)
    if wrong_bool or not isinstance(value, spec.kind):
        kind = KIND_NAMES.get(spec.kind, "a number")
        raise ConfigError(source, f"'{key}' must be {kind}, got {value!r}")
    if spec.check is not None and (problem := spec.check(value)) is not None:
        raise ConfigError(source, f"'{key}' {problem}")
    if spec.kind == NUMBER and isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, list):
        return [float(x) if isinstance(x, (int, float)) else x for x in value]
    return value


def check_settings(
    settings: Mapping[str, Any],
    source: str = "scenario",
    table: Mapping[str, Setting] | None = None,
) -> dict[str, Any]:
    """A checked copy of ``settings`` (see :func:`check_value`), in the order given.

    Raises:
        ConfigError: An unknown key (listing the valid ones), a wrong type or a bad value.
    """
    return {key: check_value(source, key, value, table) for key, value in settings.items()}


def log_every(dt: float, steps: int, given: int | None = None) -> int:
    """The logging stride of a run: ``given``, else about :data:`LOG_RATE` [Hz].

    At most :data:`MAX_LOG_ROWS` rows are logged; the summary's statistics use every step.
    """
    if given is not None:
        return given
    return max(1, round(1.0 / (LOG_RATE * dt)), -(-steps // MAX_LOG_ROWS))
