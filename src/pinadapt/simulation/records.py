"""What a run keeps while it runs: its state vector, statistics, log, and how it diverges.

Both engines of :func:`~pinadapt.simulation.loop.simulate` (the Python loop and the compiled one,
:mod:`pinadapt.simulation.compiled`) fill the same :class:`RunRecord` and report a blow-up as
the same :class:`DivergedError`, so a run stopped anywhere leaves a consistent partial result.
"""

from __future__ import annotations

import numpy as np

from .._validation import FloatArray
from .result import RunLog

#: ``|τ|`` [N·m] or ``|q̇|`` [rad/s] beyond which a run counts as diverged.
DIVERGENCE_LIMIT = 1e8


class DivergedError(Exception):
    """A run's state or torque left :data:`DIVERGENCE_LIMIT` (or became non-finite).

    Attributes:
        time: When [s].
        what: Which part: ``"tau"``, ``"q"``, ``"qdot"``, ``"theta_hat"``, ``"state"``, or
            ``"law"`` (the compiled law's solve failed before any part left the limit).
        values: Its values then.
    """

    def __init__(self, time: float, what: str, values: FloatArray) -> None:
        super().__init__(f"{what} diverged at t = {time:g} s")
        self.time, self.what, self.values = time, what, np.asarray(values, dtype=float)


def blown(x: FloatArray, nq: int, nv: int) -> tuple[str, FloatArray]:
    """Which part of the state ``[q, qdot, theta_hat, ...]`` blew up, and its values."""
    for name, part in (("q", x[:nq]), ("qdot", x[nq : nq + nv]), ("theta_hat", x[nq + nv :])):
        if not float(part @ part) < DIVERGENCE_LIMIT**2:
            return name, part
    return "state", x


def check_torque(t: float, tau: FloatArray) -> None:
    """Raise :class:`DivergedError` when ``tau`` is beyond the limit (or not finite)."""
    if not float(tau @ tau) < DIVERGENCE_LIMIT**2:  # also catches NaN
        raise DivergedError(t, "tau", tau)


def check_state(t: float, x: FloatArray, nq: int, nv: int) -> None:
    """Raise :class:`DivergedError` naming the part of ``x`` beyond the limit (or not finite)."""
    if not float(x @ x) < DIVERGENCE_LIMIT**2:
        raise DivergedError(t, *blown(x, nq, nv))


class Statistics:
    """Statistics over every step: squared errors before/after the event, peak torques."""

    def __init__(self, n: int, event: float | None) -> None:
        self.event = event
        self.sq_before, self.sq_after = np.zeros(n), np.zeros(n)
        self.count_before = self.count_after = 0
        self.peak_tau = np.zeros(n)

    def add(self, t: float, e: FloatArray, tau: FloatArray) -> None:
        """Count one step's error ``e`` and torque ``tau`` at time ``t``."""
        if self.event is not None and t >= self.event:
            self.sq_after += e * e
            self.count_after += 1
        else:
            self.sq_before += e * e
            self.count_before += 1
        np.maximum(self.peak_tau, np.abs(tau), out=self.peak_tau)

    @property
    def count(self) -> int:
        """Steps counted."""
        return self.count_before + self.count_after


class RunRecord:
    """The mutable state of a run: state vector, step, time, log, statistics.

    Attributes:
        log: The preallocated log.
        stats: The statistics over every step.
        x: The state vector ``[q, qdot, ...]`` (the engine's layout after ``q, qdot``).
        nq: Configuration size.
        nv: Number of joints.
        step: The current step.
        time: Its time [s].
    """

    def __init__(self, log: RunLog, stats: Statistics, x: FloatArray, nq: int, nv: int) -> None:
        self.log, self.stats, self.x, self.nq, self.nv = log, stats, x, nq, nv
        self.step, self.time = 0, 0.0
