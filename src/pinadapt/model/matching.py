"""Which joint of a plant is which joint of the model, and whether they share their bodies.

The controller's model and the simulated arm may come from different files (a vendor's MJCF
says ``joint1`` where the URDF says ``panda_joint1``). :func:`match_joints` pairs their joints:
by name when every model joint has a plant joint of that name, else by order when no name
matches and the counts agree (the pairing is reported on one line); anything else is refused
with both sides listed. :func:`same_bodies` says whether the paired arms have the same
kinematic tree, joint frames and axes, so that the plant's standard parameters are expressed
in the model's coordinates (its :math:`\\theta_{true}` and Lyapunov function are then known).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence

import numpy as np

from ..exceptions import InvalidValueError, PinadaptWarning
from .robot import Robot

#: Joint kinds that move the same way (a continuous joint is a revolute without limits).
_MOTION = {"revolute": "rotation", "continuous": "rotation", "prismatic": "translation"}


class JointOrderWarning(PinadaptWarning):
    """The plant's joints were paired with the model's by order (no name in common)."""


def match_joints(
    model: Robot, plant: Robot, *, notify: Callable[[str], None] | None = None
) -> tuple[int, ...]:
    """For each joint of ``model``, the index of the ``plant`` joint that is the same joint.

    Args:
        model: The controller's model.
        plant: The simulated arm.
        notify: Called with the one-line pairing when the joints are paired by order;
            default: a :class:`JointOrderWarning` with that line.

    Raises:
        InvalidValueError: Different numbers of joints (both sides listed), names that match
            only in part (the unmatched ones listed), or paired joints that move differently
            (a revolute joint paired with a prismatic one).
    """
    ours, theirs = model.joint_names, plant.joint_names
    if len(ours) != len(theirs):
        raise InvalidValueError(
            "plant",
            f"has {len(theirs)} joints ({', '.join(theirs)}); the model has {len(ours)} "
            f"({', '.join(ours)})",
        )
    common = set(ours) & set(theirs)
    if common == set(ours):
        indices = tuple(theirs.index(name) for name in ours)
    elif not common:
        indices = tuple(range(len(ours)))
        line = pairing(model, plant, indices)
        if notify is None:
            warnings.warn(line, JointOrderWarning, stacklevel=2)
        else:
            notify(line)
    else:
        missing = [name for name in ours if name not in common]
        spare = [name for name in theirs if name not in common]
        raise InvalidValueError(
            "plant",
            f"matches the model's joints by name only in part: the model's {', '.join(missing)} "
            f"have no plant joint of that name (the plant's {', '.join(spare)} are unmatched); "
            "name all joints alike, or all differently to pair them by order",
        )
    _check_motions(model, plant, indices)
    return indices


def pairing(model: Robot, plant: Robot, indices: Sequence[int]) -> str:
    """The pairing on one line: ``joints paired by order: a→x, b→y``."""
    pairs = ", ".join(
        f"{name}→{plant.joint_names[j]}" for name, j in zip(model.joint_names, indices, strict=True)
    )
    return f"joints paired by order (no name in common): {pairs}"


def _check_motions(model: Robot, plant: Robot, indices: Sequence[int]) -> None:
    for joint, j in zip(model.joints, indices, strict=True):
        other = plant.joints[j]
        if _MOTION[joint.kind] != _MOTION[other.kind]:
            raise InvalidValueError(
                "plant",
                f"joint '{other.name}' is {other.kind}; the model's '{joint.name}' is {joint.kind}",
            )


def same_bodies(
    model: Robot, plant: Robot, indices: Sequence[int] | None = None, *, tolerance: float = 1e-9
) -> bool:
    """Whether the paired arms have the same tree, joint frames, axes and gravity.

    Then the plant's standard parameters (10 per body, in its joint frames) are parameters of
    the model's bodies. ``indices``: :func:`match_joints`'s pairing (default: in order).
    """
    if model.nv != plant.nv or model.n_bodies != plant.n_bodies:
        return False
    order = list(range(model.nv)) if indices is None else list(indices)
    if sorted(order) != list(range(plant.nv)):
        return False
    a, b = model.model, plant.model
    if not np.allclose(model.gravity, plant.gravity, atol=tolerance):
        return False
    for i, j in enumerate(order, start=1):
        k = j + 1  # Pinocchio's joint index (0 is the universe)
        parent, other_parent = int(a.parents[i]), int(b.parents[k])
        if (parent == 0) != (other_parent == 0) or (
            parent and order[parent - 1] + 1 != other_parent
        ):
            return False
        if model.joints[i - 1].kind != plant.joints[j].kind:
            return False
        placement, other = a.jointPlacements[i], b.jointPlacements[k]
        if not np.allclose(placement.homogeneous, other.homogeneous, atol=tolerance):
            return False
        axis = np.array(a.joints[i].createData().S).reshape(6)
        other_axis = np.array(b.joints[k].createData().S).reshape(6)
        if not np.allclose(axis, other_axis, atol=tolerance):
            return False
    return True
