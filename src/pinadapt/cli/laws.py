"""The command line's law options: ``--law-option KEY=VALUE`` and ``KEY=VALUE`` parsing.

The law's other flags (``--law``, ``--adapt``, ``--leakage``, ``--dead-zone``) are settings of
:mod:`pinadapt.settings`; this module reads what the table cannot type: a law's own options.
"""

from __future__ import annotations

import argparse
from typing import Any

from ..exceptions import InvalidValueError
from ..settings import SETTINGS

#: The laws ``--law`` accepts (the table's choices).
LAW_NAMES: tuple[str, ...] = SETTINGS["law"].flag.choices or ()  # type: ignore[union-attr]


def add_law_option(parser: argparse.ArgumentParser) -> None:
    """Add ``--law-option KEY=VALUE`` (repeatable; TOML: a ``[law_options]`` table)."""
    parser.add_argument(
        "--law-option",
        action="append",
        metavar="KEY=VALUE",
        help="an option of the law, e.g. kappa=0.5 or least_squares=false (repeatable)",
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
