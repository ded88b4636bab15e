"""The scenario settings: the table's keys a scenario takes (:data:`KEYS`), and scenario ids.

A scenario is a flat mapping of settings: every setting of :mod:`pinadapt.settings` but the
command line's output options, plus ``robot``. ``pinadapt run``'s TOML config, sweep files and
:func:`~pinadapt.scenario.run_scenario` read this one table, so a setting added there is a
``run`` config key and sweepable at once.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from typing import Any

from ..settings import KIND_NAMES, NUMBER, SETTINGS, Setting, closest, unknown_key
from ..settings import check_value as _check_value

__all__ = [
    "KEYS",
    "KIND_NAMES",
    "NUMBER",
    "Key",
    "check_settings",
    "check_value",
    "closest",
    "scenario_id",
    "unknown_key",
]

#: One scenario setting (a row of :data:`pinadapt.settings.SETTINGS`).
Key = Setting

#: Every scenario setting: the table without the command line's output options.
KEYS: dict[str, Setting] = {name: row for name, row in SETTINGS.items() if row.group != "output"}


def check_value(source: str, key: str, value: Any) -> Any:
    """``value`` checked against ``KEYS[key]`` (numbers of number keys become floats).

    Raises:
        ConfigError: Unknown key, wrong type, or a value its key's check refuses.
    """
    return _check_value(source, key, value, KEYS)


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
