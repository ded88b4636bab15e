"""The command line's choice of adaptation law and adapted parameters (``--law``, ``--adapt``).

Shared by ``run``, ``replay --physical`` and ``compare``: flag definitions, ``KEY=VALUE``
option parsing, and the matching TOML keys (``law``, ``adapt``, ``leakage``, ``dead_zone`` and a
``[law_options]`` table).
"""

from __future__ import annotations

import argparse
from typing import Any

from ..exceptions import ConfigError, InvalidValueError

#: The laws ``--law`` accepts (kept in step with ``pinadapt.control.adaptation.LAWS``).
LAW_NAMES = ("gradient", "composite", "bregman", "none")
#: What ``--adapt`` accepts (``pinadapt.control.parameterization.ADAPT``).
ADAPT_NAMES = ("base", "standard", "payload")
#: TOML keys of a law choice, with their types.
TOML_KEYS: dict[str, type | tuple[type, ...]] = {
    "law": str,
    "adapt": str,
    "leakage": (int, float),
    "dead_zone": (int, float),
    "law_options": dict,
}


def add_law_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--law``, ``--law-option``, ``--leakage``, ``--dead-zone`` and ``--adapt``."""
    parser.add_argument(
        "--law", choices=LAW_NAMES, help="adaptation law (default gradient; see README)"
    )
    parser.add_argument(
        "--law-option",
        action="append",
        metavar="KEY=VALUE",
        help="an option of the law, e.g. kappa=0.5 or least_squares=false (repeatable)",
    )
    parser.add_argument("--leakage", type=float, help="σ-leakage toward θ̂(0) (default 0: none)")
    parser.add_argument(
        "--dead-zone", type=float, help="no adaptation while ‖s‖ ≤ this [rad/s] (default 0)"
    )
    parser.add_argument(
        "--adapt",
        choices=ADAPT_NAMES,
        help="which parameters adapt: base (default), standard (10 per link), payload",
    )


def parse_value(text: str) -> Any:
    """A ``KEY=VALUE`` value: ``true``/``false``, a number, or the text itself."""
    lowered = text.strip().lower()
    if lowered in {"true", "false"}:
        return lowered == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def parse_options(items: list[str] | None) -> dict[str, Any]:
    """``["kappa=0.5", ...]`` as a dictionary.

    Raises:
        InvalidValueError: An item without ``=``.
    """
    options: dict[str, Any] = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise InvalidValueError("--law-option", f"expects KEY=VALUE, got '{item}'")
        options[key.strip()] = parse_value(value)
    return options


def check_toml(path: str, data: dict[str, Any]) -> None:
    """Check the law keys of a TOML config (names and the options table).

    Raises:
        ConfigError: An unknown law or adapt name, or options that are not a table of values.
    """
    for key, valid in (("law", LAW_NAMES), ("adapt", ADAPT_NAMES)):
        if key in data and data[key] not in valid:
            raise ConfigError(path, f"'{key}' must be one of {', '.join(valid)}, got {data[key]!r}")
    for key, value in data.get("law_options", {}).items():
        if isinstance(value, (dict, list)):
            raise ConfigError(path, f"law_options.{key} must be a number or true/false")


def law_settings(args: argparse.Namespace, config: dict[str, Any]) -> dict[str, Any]:
    """The keyword arguments of an experiment's law choice; flags win over the config."""
    options = dict(config.get("law_options", {}))
    options.update(parse_options(getattr(args, "law_option", None)))

    def pick(name: str, default: Any) -> Any:
        value = getattr(args, name, None)
        return value if value is not None else config.get(name, default)

    return {
        "law": pick("law", "gradient"),
        "law_options": options,
        "adapt": pick("adapt", "base"),
        "leakage": pick("leakage", 0.0),
        "dead_zone": pick("dead_zone", 0.0),
    }


def summary_keys(setup: Any) -> dict[str, Any]:
    """``law`` (its name), ``law_settings``, ``adapt`` and ``theta_hat_initial`` of a run."""
    law = setup.controller.law
    return {
        "law": law.name,
        "law_settings": law.settings(),
        "adapt": setup.adapt,
        "theta_hat_initial": setup.theta_hat0,
    }
