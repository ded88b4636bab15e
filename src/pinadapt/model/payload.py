"""Payloads: rigid bodies that are attached to a link of the arm, at once or at a given time."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from .._validation import FloatArray, as_nonnegative_float, as_vector
from ..exceptions import DimensionError, InvalidValueError, PinadaptWarning


class PayloadWarning(PinadaptWarning):
    """A payload that changes nothing the torques depend on (e.g. a point mass on a joint axis)."""


@dataclass(frozen=True)
class Payload:
    """A rigid body fixed to a link or frame of the arm.

    Attributes:
        mass: Mass [kg], >= 0.
        link: Name of the link or frame it is fixed to.
        com: Centre of mass in that frame [m].
        inertia: Inertia about the centre of mass, in that frame [kg·m²] (zero: a point mass).
    """

    mass: float
    link: str
    com: FloatArray = field(default_factory=lambda: np.zeros(3))
    inertia: FloatArray = field(default_factory=lambda: np.zeros((3, 3)))

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", as_nonnegative_float("payload mass", self.mass))
        object.__setattr__(self, "com", as_vector("payload com", self.com, 3))
        inertia = np.asarray(self.inertia, dtype=float)
        if inertia.shape != (3, 3):
            raise DimensionError("payload inertia", (3, 3), inertia.shape)
        if not np.all(np.isfinite(inertia)):
            raise InvalidValueError("payload inertia", "must be finite")
        if not np.allclose(inertia, inertia.T, atol=1e-12):
            raise InvalidValueError("payload inertia", "must be symmetric")
        if np.linalg.eigvalsh(inertia)[0] < -1e-12:
            raise InvalidValueError("payload inertia", "must be positive semidefinite")
        object.__setattr__(self, "inertia", inertia)


@dataclass(frozen=True)
class PayloadEvent:
    """A payload attached at a given time.

    The true parameters switch for every dynamics evaluation at a time ``t >= time``
    (continuous time: inside an RK4 step, a stage at or after
    ``time`` already sees the payload).

    Attributes:
        time: Attachment time [s].
        payload: The payload.
    """

    time: float
    payload: Payload

    def __post_init__(self) -> None:
        from .._validation import as_finite_float

        object.__setattr__(self, "time", as_finite_float("payload time", self.time))


def point_mass(mass: float, link: str, com: ArrayLike = (0.0, 0.0, 0.0)) -> Payload:
    """A point-mass payload of ``mass`` [kg] at ``com`` [m] in the frame of ``link``."""
    return Payload(mass=mass, link=link, com=np.asarray(com, dtype=float))
