r"""Actuator torque limits: where they come from and how the controller respects them.

The controller saturates its command elementwise,
:math:`\tau_i = \mathrm{sat}(\tau_{c,i}) = \max(-\bar\tau_i, \min(\bar\tau_i, \tau_{c,i}))`, so
the arm never receives more than :math:`\bar\tau`. Saturation breaks the exact cancellation
of the Slotine–Li proof (Slotine and Li 1987): the error dynamics become
:math:`M \dot s + C s + K_D s = Y \tilde\theta + (\tau - \tau_c)`, and plain gradient
adaptation keeps integrating :math:`-\Gamma Y^T s` while the arm cannot follow, so the
estimate winds up. The *saturation-aware* rule used here (``saturation_aware=True`` in
:class:`~pinadapt.SlotineLi`): the rows of :math:`s` of saturated joints are zeroed in the
adaptation, :math:`\dot{\hat\theta} = -\Gamma Y^T S s` with
:math:`S = \mathrm{diag}(|\tau_i| < \bar\tau_i)`, i.e. adaptation is frozen on the saturated
joints' contribution (the "conditional integration" anti-windup of integral control, applied
per joint; cf. K. J. Åström and L. Rundqwist, "Integrator windup and how to avoid it", ACC
1989). Laws always receive the applied (saturated) torque in ``LawInput.tau``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from .._validation import FloatArray
from ..exceptions import DimensionError, InvalidValueError, UnknownNameError


def effort_limits(robot: Any) -> FloatArray:
    """The URDF's ``effort`` limit of each joint [N·m, N] (``inf`` where it gives none).

    Pinocchio reads ``<limit effort=...>`` into ``model.effortLimit``; a zero, negative or
    non-finite value there means the URDF sets no limit for that joint.
    """
    limits = np.array(robot.model.effortLimit, dtype=float).copy()
    limits[~(np.isfinite(limits) & (limits > 0.0))] = np.inf
    return limits


def as_torque_limits(value: Any, joint_names: tuple[str, ...]) -> FloatArray:
    """Torque limits as one positive value per joint (``inf``: unlimited).

    Args:
        value: A number (every joint), a sequence (one per joint) or a mapping from joint
            name to limit (joints not named are unlimited).
        joint_names: The arm's joints, in order.

    Raises:
        InvalidValueError: A limit is not positive or is NaN.
        UnknownNameError: A mapping names a joint the arm does not have.
        DimensionError: A sequence of the wrong length.
    """
    n = len(joint_names)
    if isinstance(value, Mapping):
        limits = np.full(n, np.inf)
        for name, limit in value.items():
            if name not in joint_names:
                raise UnknownNameError("joint", str(name), joint_names)
            limits[joint_names.index(name)] = _limit(f"torque limit of {name}", limit)
        return limits
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        array = np.full(n, float(array))
    if array.shape != (n,):
        raise DimensionError("torque limits", (n,), array.shape)
    return np.array([_limit("torque limit", x) for x in array])


def saturated_joints(tau: FloatArray, limits: FloatArray) -> FloatArray:
    """Mask of the joints whose torque is at (or beyond) its limit."""
    return np.asarray(np.abs(tau) >= limits)


def _limit(name: str, value: Any) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InvalidValueError(name, f"must be a number, got {value!r}") from None
    if not number > 0.0:  # also NaN
        raise InvalidValueError(name, f"must be > 0 [N·m or N] (inf: none), got {number}")
    return number
