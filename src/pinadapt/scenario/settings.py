"""The scenario settings: one table (:data:`KEYS`), their checks, and scenario ids."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Literal

from ..exceptions import ConfigError, did_you_mean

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
    "prior": Key(str, "experiment", "prior"),
    "trajectory": Key(str, "experiment", "trajectory"),
    "law": Key(str, "experiment", "adaptation law"),
    "law_options": Key(dict, "experiment", "law options"),
    "adapt": Key(str, "experiment", "adapted parameters"),
    "leakage": Key(NUMBER, "experiment", "leakage σ"),
    "dead_zone": Key(NUMBER, "experiment", "dead zone", "rad/s"),
    "backend": Key(str, "run", "backend"),
}

#: How a TOML value's expected type is named in error messages.
KIND_NAMES: dict[type | tuple[type, ...], str] = {
    str: "a string",
    int: "a whole number",
    bool: "true or false",
    list: "a list",
    dict: "a table",
}


def closest(name: str, options: list[str] | tuple[str, ...] | dict[str, Any]) -> str:
    """`` (did you mean 'x'?)`` for the closest of ``options``, or "" when none is close.

    :func:`pinadapt.exceptions.did_you_mean`, the one rule every message uses.
    """
    return did_you_mean(name, options)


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
        kind = KIND_NAMES.get(spec.kind, "a number")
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
