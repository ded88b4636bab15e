"""The joints and the bodies of a loaded model: their kinds, the checks, the locked joints.

What :class:`~pinadapt.model.robot.Robot` asks of a Pinocchio model built from a URDF or an
MJCF file: the file's format, fixed-base joints only, joints locked at given positions, the
link each joint moves, finite inertias.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..exceptions import (
    DimensionError,
    FloatingBaseError,
    InertiaError,
    UnknownNameError,
    UnsupportedJointError,
    URDFError,
)

__all__ = [
    "body_name",
    "check_body_inertia",
    "check_joints",
    "file_format",
    "joint_kind",
    "lock_joints",
    "locked_positions",
]

_REVOLUTE = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}
_CONTINUOUS = {
    "JointModelRUBX",
    "JointModelRUBY",
    "JointModelRUBZ",
    "JointModelRevoluteUnboundedUnaligned",
}
_PRISMATIC = {"JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"}
#: Joints of a floating base, by the name URDF users know them by.
_FLOATING = {
    "JointModelFreeFlyer": "floating",
    "JointModelPlanar": "planar",
    "JointModelSpherical": "spherical",
}


def joint_kind(shortname: str) -> str:
    """A Pinocchio joint's kind: revolute, continuous, prismatic or unsupported."""
    if shortname in _REVOLUTE:
        return "revolute"
    if shortname in _CONTINUOUS:
        return "continuous"
    if shortname in _PRISMATIC:
        return "prismatic"
    return "unsupported"


def check_joints(model: pin.Model, source: Path | None, kind: str = "URDF") -> None:
    """Refuse a floating base, an unsupported joint or a robot without a moving joint."""
    for j in range(1, model.njoints):
        shortname = model.joints[j].shortname()
        if shortname in _FLOATING:
            raise FloatingBaseError(
                source,
                f"joint '{model.names[j]}' is {_FLOATING[shortname]}; pinadapt supports "
                "fixed-base arms only (revolute, continuous and prismatic joints)",
                kind=kind,
            )
        if joint_kind(shortname) == "unsupported":
            raise UnsupportedJointError(
                source,
                f"joint '{model.names[j]}' has type {shortname}; supported: revolute, "
                "continuous, prismatic",
                kind=kind,
            )
    if model.njoints < 2:
        raise URDFError(source, "the robot has no moving joint", kind=kind)


def locked_positions(locked: Iterable[str] | Mapping[str, float | None]) -> dict[str, float | None]:
    """Locked joints as a mapping from name to position (``None``: neutral)."""
    return dict(locked) if isinstance(locked, Mapping) else dict.fromkeys(locked)


def file_format(file: Path) -> str:
    """``"urdf"`` or ``"mjcf"``: by suffix, and by root element for ``.xml``."""
    suffix = file.suffix.lower()
    if suffix == ".urdf":
        return "urdf"
    if suffix == ".mjcf":
        return "mjcf"
    if suffix != ".xml":
        raise URDFError(
            file, f"unknown suffix '{file.suffix}': robot files are .urdf, .xml (URDF or MJCF)"
        )
    from lxml import etree

    try:
        for _, element in etree.iterparse(str(file), events=("start",), resolve_entities=False):
            return "mjcf" if element.tag == "mujoco" else "urdf"
    except (OSError, etree.XMLSyntaxError):
        pass  # from_urdf reports it
    return "urdf"


def lock_joints(model: pin.Model, locked: Iterable[str] | Mapping[str, float | None]) -> pin.Model:
    """``model`` with the ``locked`` joints fixed (at their given positions, else neutral)."""
    positions = locked_positions(locked)
    if not positions:
        return model
    names = list(model.names[1:])
    reference = pin.neutral(model)
    ids = []
    for joint_name, position in positions.items():
        if joint_name not in names:
            raise UnknownNameError("joint", joint_name, names)
        j = model.getJointId(joint_name)
        ids.append(j)
        if position is not None:
            joint = model.joints[j]
            value = np.atleast_1d(np.asarray(position, dtype=float))
            if joint.nq == 2 and joint.nv == 1 and value.size == 1:
                # A continuous joint's angle [rad] is stored as its (cos, sin) pair.
                value = np.array([np.cos(value[0]), np.sin(value[0])])
            if value.shape != (joint.nq,):
                raise DimensionError(
                    f"position of locked joint '{joint_name}'", (joint.nq,), value.shape
                )
            reference[joint.idx_q : joint.idx_q + joint.nq] = value
    return pin.buildReducedModel(model, ids, reference)


def body_name(model: pin.Model, joint: int) -> str:
    """Name of the link a joint moves: its first body frame."""
    for frame in model.frames:
        if frame.type == pin.FrameType.BODY and frame.parentJoint == joint:
            return str(frame.name)
    return str(model.names[joint])


def check_body_inertia(body: str, inertia: pin.Inertia) -> None:
    """Refuse a body whose mass or inertia is not finite, or whose mass is negative."""
    parameters = np.asarray(inertia.toDynamicParameters())
    if not np.all(np.isfinite(parameters)):
        raise InertiaError(body, "mass or inertia is not finite")
    if inertia.mass < 0.0:
        raise InertiaError(body, f"mass is negative ({inertia.mass} kg)")
