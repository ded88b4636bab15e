"""Which columns of a log hold what: pinadapt's names, joint names, or a column map.

The names tried by default are listed in :mod:`pinadapt.identification.log`; a
:class:`ColumnMap` (a TOML file) names other columns. Messages name the missing column, the
joint it was looked for and the closest column of the file.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..exceptions import ConfigError, LogError, did_you_mean
from ..model.robot import Robot

#: Names tried for the time column.
TIME_NAMES = ("t", "time", "timestamp")
#: Seconds per unit of the time column (``time_unit`` of a column map).
TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6, "ns": 1e-9}
#: Keys of a column map.
MAP_KEYS = ("time", "time_unit", "q", "qdot", "tau")
_QUANTITIES = {"q": "positions", "qdot": "velocities", "tau": "torques"}
_PATTERNS = {"q": ("q{i}", "{joint}.q", "{joint}"), "qdot": ("qdot{i}", "{joint}.qdot")}
_PATTERNS["tau"] = ("tau{i}", "{joint}.tau")


@dataclass(frozen=True)
class ColumnMap:
    """Which columns of a log hold what, for logs whose names are not pinadapt's.

    Each of ``q``, ``qdot`` and ``tau`` is either a list of column names, one per joint in the
    robot's order, or a pattern with ``{i}`` (joint number from 1), ``{i0}`` (from 0) or
    ``{joint}`` (the joint's name), e.g. ``"dq_{i0}"``. Unset entries use the default names.
    In TOML::

        time = "timestamp"
        time_unit = "ms"
        q = "q_{i0}"
        qdot = "dq_{i0}"
        tau = ["tau_J0", "tau_J1", "tau_J2", "tau_J3", "tau_J4", "tau_J5", "tau_J6"]

    Attributes:
        time: The time column.
        time_unit: Its unit: ``s`` (default), ``ms``, ``us`` or ``ns``.
        q: Position columns.
        qdot: Velocity columns.
        tau: Torque columns.
    """

    time: str | None = None
    time_unit: str = "s"
    q: str | tuple[str, ...] | None = None
    qdot: str | tuple[str, ...] | None = None
    tau: str | tuple[str, ...] | None = None

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], source: str = "column map") -> ColumnMap:
        """A column map from a table (a TOML file's content).

        Raises:
            ConfigError: An unknown key, a value of the wrong type or an unknown time unit.
        """
        values: dict[str, Any] = {}
        for key, value in data.items():
            if key not in MAP_KEYS:
                raise ConfigError(
                    source,
                    f"unknown key '{key}'{did_you_mean(key, MAP_KEYS)}; keys are: "
                    + ", ".join(MAP_KEYS),
                )
            if key in ("time", "time_unit"):
                if not isinstance(value, str):
                    raise ConfigError(source, f"'{key}' must be a string, got {value!r}")
                values[key] = value
            elif isinstance(value, str):
                values[key] = value
            elif isinstance(value, list) and all(isinstance(v, str) for v in value):
                values[key] = tuple(value)
            else:
                raise ConfigError(
                    source, f"'{key}' must be a pattern or a list of column names, got {value!r}"
                )
        unit = values.get("time_unit", "s")
        if unit not in TIME_UNITS:
            raise ConfigError(
                source,
                f"time_unit '{unit}'{did_you_mean(unit, TIME_UNITS)} is not one of "
                + ", ".join(TIME_UNITS),
            )
        return cls(**values)

    @classmethod
    def read(cls, path: str | Path) -> ColumnMap:
        """Read a column map from a TOML file (see the class docstring).

        Raises:
            ConfigError: Unreadable file, bad TOML or bad content.
        """
        from .._files import read_toml

        return cls.from_mapping(read_toml(path), str(path))

    def columns(self, kind: str, robot: Robot) -> tuple[str, ...] | None:
        """The column names of ``kind`` (``q``, ``qdot``, ``tau``) per joint, or ``None``."""
        value = getattr(self, kind)
        if value is None:
            return None
        if isinstance(value, tuple):
            return value
        return tuple(
            value.format(i=i + 1, i0=i, joint=name) for i, name in enumerate(robot.joint_names)
        )


def column_map(columns: ColumnMap | Mapping[str, Any] | str | Path | None) -> ColumnMap:
    """``columns`` as a :class:`ColumnMap` (a map, its table or its TOML file; default none)."""
    if columns is None:
        return ColumnMap()
    if isinstance(columns, ColumnMap):
        return columns
    if isinstance(columns, Mapping):
        return ColumnMap.from_mapping(columns)
    return ColumnMap.read(columns)


def locate(
    file: Path, names: list[str], robot: Robot, mapping: ColumnMap
) -> dict[str, list[int] | None]:
    """The column index of the time and of each joint's position, velocity and torque.

    Raises:
        LogError: A column is missing, or numbered columns do not number the robot's joints.
    """
    where = {name: k for k, name in enumerate(names)}
    index: dict[str, list[int] | None] = {"time": [_time_column(file, names, where, mapping)]}
    for kind in ("q", "qdot", "tau"):
        given = mapping.columns(kind, robot)
        if given is not None:
            index[kind] = _mapped(file, names, where, robot, kind, given)
        else:
            index[kind] = _default(file, names, where, robot, kind)
    return index


def _time_column(file: Path, names: list[str], where: dict[str, int], mapping: ColumnMap) -> int:
    if mapping.time is not None:
        if mapping.time not in where:
            raise LogError(file, _missing(mapping.time, names, "the time"))
        return where[mapping.time]
    for name in TIME_NAMES:
        if name in where:
            return where[name]
    guess = next((did_you_mean(n, names) for n in TIME_NAMES if did_you_mean(n, names)), "")
    raise LogError(
        file,
        f"has no time column: expected one named {', '.join(repr(n) for n in TIME_NAMES)}{guess}"
        ' (or name it in a column map: time = "...")',
    )


def _missing(name: str, names: list[str], what: str) -> str:
    shown = ", ".join(names[:12]) + (f", ... ({len(names) - 12} more)" if len(names) > 12 else "")
    return f"no column '{name}' for {what}{did_you_mean(name, names)}; columns are: {shown}"


def _mapped(
    file: Path,
    names: list[str],
    where: dict[str, int],
    robot: Robot,
    kind: str,
    given: tuple[str, ...],
) -> list[int]:
    if len(given) != robot.nv:
        raise LogError(
            file,
            f"the column map names {len(given)} {_QUANTITIES[kind]} columns; "
            f"'{robot.name}' has {robot.nv} joints",
        )
    out = []
    for joint, name in zip(robot.joint_names, given, strict=True):
        if name not in where:
            what = f"the {_QUANTITIES[kind]} of joint '{joint}'"
            raise LogError(file, _missing(name, names, what))
        out.append(where[name])
    return out


def _default(
    file: Path, names: list[str], where: dict[str, int], robot: Robot, kind: str
) -> list[int] | None:
    found: list[int | None] = []
    for i, joint in enumerate(robot.joint_names):
        candidates = [p.format(i=i + 1, joint=joint) for p in _PATTERNS[kind]]
        found.append(next((where[c] for c in candidates if c in where), None))
    missing = [j for j, k in zip(robot.joint_names, found, strict=True) if k is None]
    numbers = sorted(
        int(m.group(1)) for m in (re.fullmatch(rf"{kind}(\d+)", n) for n in names) if m
    )
    if not missing:
        if numbers and numbers[-1] > robot.nv:
            _wrong_count(file, robot, kind, numbers)
        return [int(k) for k in found if k is not None]
    if kind == "qdot" and len(missing) == robot.nv:
        return None  # velocities are optional
    if kind == "qdot":
        raise LogError(
            file,
            f"has velocities for some joints but not for {', '.join(missing)}: give all or none",
        )
    i = robot.joint_names.index(missing[0])
    candidates = [p.format(i=i + 1, joint=missing[0]) for p in _PATTERNS[kind]]
    hint = next((did_you_mean(c, names) for c in candidates if did_you_mean(c, names)), "")
    if numbers and not hint:
        _wrong_count(file, robot, kind, numbers)
    raise LogError(
        file,
        f"has no {_QUANTITIES[kind]} for joint '{missing[0]}': expected a column "
        + " or ".join(repr(c) for c in candidates)
        + f"{hint} (or name them in a column map)",
    )


def _wrong_count(file: Path, robot: Robot, kind: str, numbers: list[int]) -> None:
    """Numbered columns (``q1..qm``) that do not number the robot's joints."""
    listed = f"{kind}{numbers[0]}..{kind}{numbers[-1]}" if len(numbers) > 1 else f"{kind}1"
    raise LogError(
        file,
        f"has {_QUANTITIES[kind]} of {len(numbers)} joints ({listed}); '{robot.name}' has "
        f"{robot.nv} joints ({', '.join(robot.joint_names)})",
    )
