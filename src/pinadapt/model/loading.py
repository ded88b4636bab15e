"""Loading the robot a command or a scenario names: an example arm or a file, with its options.

One loader for the command line, scenarios and sweeps: a name of :data:`EXAMPLES` (a file of
that name wins), else a URDF or MJCF path. ``package://`` meshes resolve against the given
folders first, then the file's own folders and example-robot-data's share.
"""

from __future__ import annotations

import contextlib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from ..exceptions import PinadaptError

if TYPE_CHECKING:
    from .robot import Robot


def is_example(spec: str) -> bool:
    """Whether ``spec`` names an example robot (a file of that name wins)."""
    from .examples import EXAMPLES

    return spec in EXAMPLES and not Path(spec).exists()


def robot_spec(spec: str) -> str:
    """What loads the robot again elsewhere: an example name or an absolute path."""
    return spec if is_example(spec) else str(Path(spec).resolve())


def load_robot(
    spec: str,
    *,
    package_dirs: Sequence[str | Path] = (),
    locked_joints: Mapping[str, float | None] | None = None,
) -> Robot:
    """A :class:`~pinadapt.model.robot.Robot` from an example name or a file.

    Args:
        spec: Example name, or URDF / MJCF path (:meth:`Robot.from_file` tells them apart).
        package_dirs: Extra folders that ``package://`` paths resolve against (tried first).
        locked_joints: Joints to lock (name to position [rad, m], ``None`` for neutral), on
            top of an example's own.

    Raises:
        UnknownRobotError: Neither an existing file nor a known example name (the closest
            example is suggested).
    """
    from .robot import Robot

    dirs = [Path(d) for d in package_dirs]
    locked = dict(locked_joints or {})
    path = Path(spec)
    if is_example(spec):
        return Robot.from_example(spec, package_dirs=dirs, locked_joints=locked)
    if path.suffix.lower() in {".urdf", ".xml", ".mjcf"} or path.exists():
        defaults = [path.resolve().parent, *path.resolve().parents]
        with contextlib.suppress(PinadaptError):
            from .examples import example_robot_data_share

            defaults.append(example_robot_data_share())
        return Robot.from_file(
            path,
            package_dirs=[*dirs, *defaults] if dirs else None,
            locked_joints=_neutral_positions(locked),
        )
    return Robot.from_example(spec)  # raises, listing the known names (and the closest)


def _neutral_positions(locked: dict[str, float | None]) -> list[str] | dict[str, float | None]:
    """``locked`` as ``Robot.from_urdf`` takes it: names alone when no position is given."""
    if all(value is None for value in locked.values()):
        return list(locked)
    return locked


def parse_locked(items: Sequence[str]) -> dict[str, float | None]:
    """``["NAME", "NAME=VALUE", ...]`` (``--lock-joint``) as joint name → position [rad, m].

    Raises:
        InvalidValueError: An item without a name, or a position that is not a number.
    """
    from ..exceptions import InvalidValueError

    locked: dict[str, float | None] = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not name:
            raise InvalidValueError("--lock-joint", f"needs a joint name, got {item!r}")
        if not sep:
            locked[name] = None
            continue
        try:
            locked[name] = float(value)
        except ValueError:
            raise InvalidValueError(
                "--lock-joint", f"{item!r}: the position must be a number [rad or m]"
            ) from None
    return locked
