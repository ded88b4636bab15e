"""The example arms loadable by name: pinadapt's own URDFs and example-robot-data's arms.

:data:`EXAMPLES` maps each name to its URDF and the joints locked on loading
(:meth:`pinadapt.Robot.from_example` reads it); :func:`example_source` says where that URDF
and its meshes are on this machine.
"""

from __future__ import annotations

import importlib.resources
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from ..exceptions import UnknownRobotError, URDFError


@dataclass(frozen=True)
class _Example:
    path: str  # relative to example-robot-data's robots/ folder, or "pinadapt:" for ours
    locked: tuple[str, ...]
    description: str


EXAMPLES: Mapping[str, _Example] = {
    "kinova": _Example(
        "kinova_description/robots/kinova.urdf", (), "Kinova Jaco2 6-DOF (3 continuous joints)"
    ),
    "panda": _Example(
        "panda_description/urdf/panda.urdf",
        ("panda_finger_joint1", "panda_finger_joint2"),
        "Franka Emika Panda 7-DOF, fingers locked",
    ),
    "planar_2r": _Example("pinadapt:planar_2r.urdf", (), "the lesson's planar 2R arm"),
    "so101": _Example(
        "so_arm_description/urdf/so101.urdf", ("gripper",), "SO-101 5-DOF arm, gripper locked"
    ),
    "ur10": _Example("ur_description/urdf/ur10_robot.urdf", (), "Universal Robots UR10"),
    "ur3": _Example("ur_description/urdf/ur3_robot.urdf", (), "Universal Robots UR3"),
    "ur5": _Example("ur_description/urdf/ur5_robot.urdf", (), "Universal Robots UR5"),
    "xarm7": _Example("xarm_description/urdf/xarm7.urdf", (), "UFACTORY xArm7"),
    "z1": _Example(
        "z1_description/urdf/z1.urdf", ("jointGripper",), "Unitree Z1 6-DOF, gripper locked"
    ),
}


def example_robot_data_share() -> Path:
    """The ``share`` folder of example-robot-data (``package://`` paths resolve against it).

    Raises:
        URDFError: example-robot-data is not installed.
    """
    try:
        import cmeel
    except ImportError:  # pragma: no cover - a dependency
        raise URDFError(None, "example-robot-data is not installed (no cmeel module)") from None
    share = Path(cmeel.__file__).resolve().parent.parent / "cmeel.prefix" / "share"
    if not (share / "example-robot-data" / "robots").is_dir():
        raise URDFError(share, "example-robot-data's robots/ folder is not installed there")
    return share


def robots_dir() -> Path:
    """The folder of URDFs shipped with pinadapt (``robots/``)."""
    packaged = Path(str(importlib.resources.files("pinadapt"))) / "robots"
    if packaged.is_dir():
        return packaged
    # Editable or source checkout: the repository's top-level robots/.
    return Path(__file__).resolve().parents[3] / "robots"


def example_source(name: str) -> tuple[Path, list[Path], tuple[str, ...]]:
    """The example ``name``'s URDF, its ``package://`` folders and its locked joints.

    Raises:
        UnknownRobotError: The name is not known; the message lists the known ones.
        URDFError: The example is example-robot-data's and that is not installed.
    """
    example = EXAMPLES.get(name)
    if example is None:
        raise UnknownRobotError(name, sorted(EXAMPLES))
    if example.path.startswith("pinadapt:"):
        path = robots_dir() / example.path.removeprefix("pinadapt:")
        return path, [path.parent], example.locked
    share = example_robot_data_share()
    return share / "example-robot-data" / "robots" / example.path, [share], example.locked
