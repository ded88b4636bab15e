"""Loading the robot a command names: an example or a URDF, with package folders and locks."""

from __future__ import annotations

import argparse
import contextlib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ..exceptions import PinadaptError
from ..scenario.run import is_example as _is_example
from ..scenario.run import robot_spec as _robot_spec  # noqa: F401 (re-exported)


def load_robot(
    spec: str,
    *,
    package_dirs: Sequence[str | Path] = (),
    locked_joints: Mapping[str, float | None] | None = None,
) -> Any:
    """A :class:`~pinadapt.robot.Robot` from a URDF path or an example name.

    Args:
        spec: URDF path or example name.
        package_dirs: Extra folders that ``package://`` paths resolve against (tried first).
        locked_joints: Joints to lock (name to position [rad, m], ``None`` for neutral), on
            top of an example's own.

    Raises:
        UnknownRobotError: Neither an existing file nor a known example name.
    """
    from ..model.robot import Robot

    dirs = [Path(d) for d in package_dirs]
    locked = dict(locked_joints or {})
    path = Path(spec)
    if _is_example(spec):
        return Robot.from_example(spec, package_dirs=dirs, locked_joints=locked)
    if path.suffix.lower() in {".urdf", ".xml"} or path.exists():
        defaults = [path.resolve().parent, *path.resolve().parents]
        with contextlib.suppress(PinadaptError):
            defaults.append(_share())
        return Robot.from_urdf(
            path,
            package_dirs=[*dirs, *defaults] if dirs else None,
            locked_joints=_neutral_positions(locked),
        )
    return Robot.from_example(spec)  # raises, listing the known names (and the closest)


def _share() -> Path:
    from ..model.examples import example_robot_data_share

    return example_robot_data_share()


def _neutral_positions(locked: dict[str, float | None]) -> Any:
    """``locked`` as ``Robot.from_urdf`` takes it: names alone when no position is given."""
    if all(value is None for value in locked.values()):
        return list(locked)
    return locked


def robot_options(args: argparse.Namespace) -> dict[str, Any]:
    """``load_robot``'s options from ``--package-dir DIR`` and ``--lock-joint NAME[=VALUE]``."""
    from ..exceptions import InvalidValueError

    locked: dict[str, float | None] = {}
    for item in getattr(args, "lock_joint", None) or ():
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
    dirs = [Path(d) for d in getattr(args, "package_dir", None) or ()]
    for folder in dirs:
        if not folder.is_dir():
            raise InvalidValueError("--package-dir", f"'{folder}' is not a folder")
    return {"package_dirs": dirs, "locked_joints": locked}


def check_viewer(args: argparse.Namespace, robot: Any) -> None:
    """With ``--html`` or ``--view``: fail now if meshcat is missing or a mesh does not load."""
    if not (getattr(args, "html", None) or getattr(args, "view", False)):
        return
    from .. import visualization

    visualization._meshcat()  # MissingDependencyError
    visualization.visual_model(robot)  # URDFError naming the mesh (cached for later)


def robot_summary(options: Mapping[str, Any]) -> dict[str, Any]:
    """What ``view`` needs besides the robot's name to load it again (summary.json keys)."""
    return {
        "package_dirs": [str(Path(d).resolve()) for d in options.get("package_dirs", ())],
        "locked_joints": dict(options.get("locked_joints", {})),
    }
