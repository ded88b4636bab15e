"""The command line's robot options (``--package-dir``, ``--lock-joint``) and viewer checks."""

from __future__ import annotations

import argparse
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..model.loading import load_robot, parse_locked

__all__ = ["check_viewer", "load_robot", "robot_options", "robot_summary"]


def robot_options(args: argparse.Namespace) -> dict[str, Any]:
    """``load_robot``'s options from ``--package-dir DIR`` and ``--lock-joint NAME[=VALUE]``."""
    from ..exceptions import InvalidValueError

    locked = parse_locked(getattr(args, "lock_joint", None) or ())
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

    visualization.import_meshcat()  # MissingDependencyError
    visualization.visual_model(robot)  # URDFError naming the mesh (cached for later)


def robot_summary(options: Mapping[str, Any]) -> dict[str, Any]:
    """What ``view`` needs besides the robot's name to load it again (summary.json keys)."""
    return {
        "package_dirs": [str(Path(d).resolve()) for d in options.get("package_dirs", ())],
        "locked_joints": dict(options.get("locked_joints", {})),
    }
