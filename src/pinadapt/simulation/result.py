"""What a closed-loop run gives: its :class:`SimulationResult` and :class:`Summary`.

:class:`RunLog` is the preallocated log that both loops (Python and compiled) fill.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._validation import FloatArray

__all__ = ["RunLog", "SimulationResult", "Summary"]


@dataclass(frozen=True)
class Summary:
    """Summary of a run.

    Attributes:
        rms_before: RMS tracking error per joint before the first event (all steps when
            there is none) [rad, m].
        rms_after: RMS per joint from the first event on, or ``None`` when no step reached
            an event (no event, or the run ends before it).
        final_error_norm: :math:`\\|e\\|` at the last step.
        theta_hat_final: Final estimate.
        theta_true_final: Final true parameters in the estimate's coordinates, or ``None``.
        peak_tau: Largest :math:`|\\tau_i|` per joint over the run [N·m, N].
        lyapunov_max_rise: Largest rise of V between consecutive logged steps while the true
            parameters are constant (``None`` where V is unknown). Should be <= 0 up to
            round-off and integration error.
        payload_time: Time of the first event [s], or ``None``.
        t_final: Last simulated time [s].
        dt: Step [s].
        steps: RK4 steps completed.
        partial: Whether the run stopped early (interrupted or diverged).
        reason: Why it stopped early, or ``None``.
        wall_time_s: Wall-clock time of the simulation [s] (without compiling the loop).
        saturated_fraction: Share of control periods (steps, in continuous time) with any
            joint's torque at its limit, or ``None`` without torque limits.
        torque_noise_rms: RMS per joint of the measurement-induced torque noise (the torque
            from the measurements less the torque from the true state, same estimate) over
            the control instants [N·m, N]; zeros for exact measurements, ``None`` in
            continuous time.
        control_period: The control period [s] in sampled mode, else ``None``.
        backend: ``"compiled"`` or ``"python"``: which loop ran.
        backend_reason: Why the Python loop ran when the compiled one was asked for
            (``backend="auto"``), else ``None``.
        compile_time_s: Wall-clock time spent generating and compiling the compiled loop
            before the simulation [s], ``None`` when nothing was compiled (the Python loop,
            or a loop from the cache).
    """

    rms_before: FloatArray
    rms_after: FloatArray | None
    final_error_norm: float
    theta_hat_final: FloatArray
    theta_true_final: FloatArray | None
    peak_tau: FloatArray
    lyapunov_max_rise: float | None
    payload_time: float | None
    t_final: float
    dt: float
    steps: int
    partial: bool = False
    reason: str | None = None
    wall_time_s: float = 0.0
    saturated_fraction: float | None = None
    torque_noise_rms: FloatArray | None = None
    control_period: float | None = None
    backend: str = "python"
    backend_reason: str | None = None
    compile_time_s: float | None = None

    def as_dict(self) -> dict[str, object]:
        """JSON-ready dictionary (arrays as lists)."""
        out: dict[str, object] = {}
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            out[name] = value.tolist() if isinstance(value, np.ndarray) else value
        return out


@dataclass(frozen=True)
class SimulationResult:
    """A logged closed-loop run.

    Arrays have one row per logged step. Joint quantities are in joint coordinates (size
    ``nv``; a continuous joint's angle in (-π, π]).

    Attributes:
        t: Time [s].
        q: Joint coordinates [rad, m].
        q_d: Desired joint coordinates.
        e: Tracking error :math:`q \\ominus q_d`.
        qdot: Joint velocity.
        theta_hat: Estimate :math:`\\hat\\theta`.
        theta_true: True parameters in :math:`\\hat\\theta`'s coordinates (NaN where unknown).
        tau: Torque.
        lyapunov: :math:`V = \\tfrac12 s^T M s + V_\\theta`, :math:`V_\\theta` the law's term
            (:math:`\\tfrac12 \\tilde\\theta^T \\Gamma^{-1} \\tilde\\theta` for the gradient
            law; NaN where the true parameters are unknown).
        parameter_names: Names of the parameters.
        event_times: Times at which the true parameters change [s].
        summary: The run's :class:`Summary`.
        q_final: The final configuration (size ``nq``).
        q_measured: Measured joint coordinates the controller saw (sampled mode with
            inexact measurements; else ``None``).
        qdot_measured: The velocity the controller used (same condition).
    """

    t: FloatArray
    q: FloatArray
    q_d: FloatArray
    e: FloatArray
    qdot: FloatArray
    theta_hat: FloatArray
    theta_true: FloatArray
    tau: FloatArray
    lyapunov: FloatArray
    parameter_names: tuple[str, ...]
    event_times: tuple[float, ...]
    summary: Summary
    q_final: FloatArray = field(default_factory=lambda: np.zeros(0))
    q_measured: FloatArray | None = None
    qdot_measured: FloatArray | None = None

    @property
    def nv(self) -> int:
        """Number of joints."""
        return int(self.q.shape[1])

    def columns(self, *, lyapunov: bool = True) -> dict[str, FloatArray]:
        """Named columns, in the lesson's names and order, then ``V``.

        ``t, q1.., qd1.., e1.., qdot1.., thetaHat1.., thetaTrue1.., tau1..``, then, when
        measurements were inexact, ``qMeasured1.., qdotMeasured1..``.
        """
        n, p = self.nv, self.theta_hat.shape[1]
        out: dict[str, FloatArray] = {"t": self.t}
        for prefix, array, size in (
            ("q", self.q, n),
            ("qd", self.q_d, n),
            ("e", self.e, n),
            ("qdot", self.qdot, n),
            ("thetaHat", self.theta_hat, p),
            ("thetaTrue", self.theta_true, p),
            ("tau", self.tau, n),
        ):
            for i in range(size):
                out[f"{prefix}{i + 1}"] = array[:, i]
        if lyapunov:
            out["V"] = self.lyapunov
        for prefix, measured in (
            ("qMeasured", self.q_measured),
            ("qdotMeasured", self.qdot_measured),
        ):
            if measured is not None:
                for i in range(n):
                    out[f"{prefix}{i + 1}"] = measured[:, i]
        return out

    def table(self, *, lyapunov: bool = True) -> tuple[list[str], FloatArray]:
        """Column names and the rows as one 2-D array."""
        columns = self.columns(lyapunov=lyapunov)
        return list(columns), np.column_stack(list(columns.values()))

    def write_csv(self, path: str | Path, *, lyapunov: bool = True) -> Path:
        """Write :meth:`columns` as a CSV (``results.csv``'s format), atomically."""
        from .._files import write_result_csv

        return write_result_csv(path, self, lyapunov=lyapunov)


class RunLog:
    """Preallocated log rows, filled by either loop (internal to :mod:`pinadapt.simulation`)."""

    def __init__(self, rows: int, n: int, p: int, *, measured: bool = False) -> None:
        self.size = 0
        self.q_measured = np.zeros((rows, n)) if measured else None
        self.qdot_measured = np.zeros((rows, n)) if measured else None
        # Uninitialised: every row below `size` is written (rows beyond it are never read),
        # so no page of a long run's log is touched before its rows are.
        self.t = np.empty(rows)
        self.q, self.q_d, self.e = np.empty((rows, n)), np.empty((rows, n)), np.empty((rows, n))
        self.qdot, self.tau = np.empty((rows, n)), np.empty((rows, n))
        self.theta_hat, self.theta_true = np.empty((rows, p)), np.empty((rows, p))
        self.lyapunov = np.empty(rows)

    def append(
        self,
        t: float,
        q: FloatArray,
        q_d: FloatArray,
        e: FloatArray,
        qdot: FloatArray,
        theta_hat: FloatArray,
        theta_true: FloatArray | None,
        tau: FloatArray,
        V: float,
    ) -> None:
        """Write the next row (``theta_true=None``: not known, NaN)."""
        i = self.size
        self.t[i] = t
        self.q[i], self.q_d[i], self.e[i], self.qdot[i] = q, q_d, e, qdot
        self.theta_hat[i], self.tau[i] = theta_hat, tau
        self.theta_true[i] = math.nan if theta_true is None else theta_true
        self.lyapunov[i] = V
        self.size += 1

    def append_measured(self, q: FloatArray, qdot: FloatArray) -> None:
        """The measurements of the row just appended."""
        self.q_measured[self.size - 1] = q  # type: ignore[index]
        self.qdot_measured[self.size - 1] = qdot  # type: ignore[index]

    def result(
        self,
        *,
        parameter_names: tuple[str, ...],
        event_times: tuple[float, ...],
        q_final: FloatArray,
        summary_args: dict[str, object],
    ) -> SimulationResult:
        """The rows written so far as a :class:`SimulationResult` (views, not copies)."""
        m = self.size
        arrays = {
            name: getattr(self, name)[:m]  # views: the log is not held twice
            for name in ("t", "q", "q_d", "e", "qdot", "theta_hat", "theta_true", "tau")
        }
        V = self.lyapunov[:m]
        truth_last = arrays["theta_true"][-1] if m else None
        summary = Summary(
            final_error_norm=float(np.linalg.norm(arrays["e"][-1])) if m else math.nan,
            theta_hat_final=arrays["theta_hat"][-1].copy() if m else np.zeros(0),
            theta_true_final=(
                truth_last.copy()
                if truth_last is not None and np.all(np.isfinite(truth_last))
                else None
            ),
            lyapunov_max_rise=max_rise(arrays["t"], V, event_times),
            t_final=float(arrays["t"][-1]) if m else 0.0,
            **summary_args,  # type: ignore[arg-type]
        )
        return SimulationResult(
            lyapunov=V,
            parameter_names=parameter_names,
            event_times=event_times,
            summary=summary,
            q_final=q_final,
            q_measured=None if self.q_measured is None else self.q_measured[:m],
            qdot_measured=None if self.qdot_measured is None else self.qdot_measured[:m],
            **arrays,
        )


def max_rise(t: FloatArray, V: FloatArray, events: tuple[float, ...]) -> float | None:
    """Largest V[i+1] - V[i] over steps that do not straddle an event."""
    if V.size < 2 or not np.all(np.isfinite(V)):
        return None
    rise = np.diff(V)
    keep = np.ones(rise.shape, dtype=bool)
    for event in events:
        # the step whose end (or last RK4 stage) reaches the event sees the jump
        keep &= ~((t[:-1] < event) & (t[1:] >= event))
    return float(np.max(rise[keep])) if keep.any() else None
