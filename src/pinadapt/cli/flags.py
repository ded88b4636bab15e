"""Command-line flags made from the table of settings, and the settings a command line gives.

Each setting whose :attr:`~pinadapt.settings.Setting.commands` name a command becomes its flag
(``t_final`` is ``--t-final``), with the table's type, help and choices; :func:`given`
reads them back as settings, flags winning over a TOML config.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterable, Mapping
from typing import Any

from ..settings import SETTINGS, Setting

#: Titles of the flag groups in ``--help``.
TITLES = {
    "loop": "loop (a controller like the robot's; default: ideal)",
    "robot": "robot loading",
}


def add_setting_flags(
    parser: argparse.ArgumentParser, command: str, groups: Iterable[str] | None = None
) -> None:
    """Add the flags of ``command``'s settings (of ``groups`` only, if given) to ``parser``."""
    wanted = None if groups is None else set(groups)
    sections: dict[str, Any] = {}
    for row in SETTINGS.values():
        if command not in row.commands or row.flag is None:
            continue
        if wanted is not None and row.group not in wanted:
            continue
        target = parser
        if row.group in TITLES:
            if row.group not in sections:
                sections[row.group] = parser.add_argument_group(TITLES[row.group])
            target = sections[row.group]
        target.add_argument(row.option, **_arguments(row))


def _arguments(row: Setting) -> dict[str, Any]:
    flag = row.flag
    assert flag is not None
    help_text = row.help.replace("%", "%%")
    if flag.type is None:  # a switch: None when not given, so that a config's value stands
        return {"action": "store_true", "default": None, "help": help_text}
    out: dict[str, Any] = {"type": flag.type, "help": help_text}
    if flag.repeat:
        out["action"] = "append"
    if flag.nargs is not None:
        out["nargs"] = flag.nargs
    if flag.metavar is not None:
        out["metavar"] = flag.metavar
    if flag.choices is not None:
        out["choices"] = flag.choices
    return out


def given(
    args: argparse.Namespace, config: Mapping[str, Any], names: Iterable[str]
) -> dict[str, Any]:
    """The settings ``names`` from the flags, else from ``config`` (only those given)."""
    out: dict[str, Any] = {}
    for name in names:
        value = getattr(args, name, None)
        if value is None:
            value = config.get(name)
        if value is not None:
            out[name] = list(value) if isinstance(value, tuple) else value
    return out
