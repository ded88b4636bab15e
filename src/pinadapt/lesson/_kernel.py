r"""A scalar fast path for the lesson's :math:`\theta`-space closed loop (private).

The lesson's 2-joint, 5-parameter loop is so small that NumPy's per-call overhead (about
0.5 µs per operation on 2-vectors) dominates it. This kernel evaluates exactly the same
equations as :class:`~pinadapt.controller.SlotineLi` with
:class:`~pinadapt.parameterization.LessonParameterization`,
:class:`~pinadapt.plant.LessonPlant` and :class:`~pinadapt.trajectory.LessonTrajectory`, in
plain Python floats, and the same RK4 scheme as :func:`~pinadapt.simulation.simulate`. It
agrees with the generic path to round-off (tested), and is used only when the gains are
diagonal; anything else takes the generic path.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ..control.adaptation import Gradient
from ..control.controller import SlotineLi
from .parameterization import LessonParameterization
from .plant import LessonPlant
from .trajectory import LessonTrajectory


def supports(plant: Any, controller: SlotineLi, trajectory: Any) -> bool:
    """Whether the kernel computes this loop (lesson types, diagonal gains)."""
    return (
        type(plant) is LessonPlant
        and type(controller.parameterization) is LessonParameterization
        and type(trajectory) is LessonTrajectory
        and controller._lambda_diagonal is not None
        and controller._k_d_diagonal is not None
        and type(controller.law) is Gradient
        and controller.law._minus_diagonal is not None
    )


class KernelStopError(Exception):
    """Raised inside the kernel; carries what went wrong."""

    def __init__(self, kind: str, time: float, what: str, values: list[float]) -> None:
        self.kind, self.time, self.what, self.values = kind, time, what, values


def run(
    plant: LessonPlant,
    controller: SlotineLi,
    *,
    x0: np.ndarray,
    steps: int,
    dt: float,
    log_every: int,
    lyapunov: bool,
    limit: float,
    progress: Callable[[int, int], None] | None,
    sink: Any,
) -> None:
    """Run the loop, reporting to ``sink`` (see ``simulation._KernelSink``).

    ``sink.log(row)`` gets a flat tuple per logged step (t, q, q_d, e, qdot, theta_hat,
    theta_true, tau, V), ``sink.accumulate`` the
    error and torque of every step, ``sink.state(x, done)`` the last state and the number of
    completed steps (also when the run stops early).
    """
    lam1, lam2 = (float(v) for v in controller._lambda_diagonal)  # type: ignore[union-attr]
    kd1, kd2 = (float(v) for v in controller._k_d_diagonal)  # type: ignore[union-attr]
    mg = [float(v) for v in controller.law._minus_diagonal]  # type: ignore[attr-defined]  # -Γ_jj
    lo = [float(v) for v in controller.lower]
    hi = [float(v) for v in controller.upper]
    bounded = controller._bounded
    gamma_inv = [-1.0 / v for v in mg]
    times = [time for time, _ in plant.steps]
    values = [[float(v) for v in theta] for theta in plant._values]
    sin, cos = math.sin, math.cos
    hypot = math.hypot

    first = times[0] if times else math.inf
    lo1, lo2, lo3, lo4, lo5 = lo
    hi1, hi2, hi3, hi4, hi5 = hi
    g1, g2, g3, g4, g5 = mg

    def truth(t: float) -> list[float]:
        if t < first:  # no event yet: the common case, decided by one comparison
            return values[0]
        index = 0
        for i, time in enumerate(times):
            if t >= time:
                index = i + 1
        return values[index]

    def f(
        t: float,
        q1: float,
        q2: float,
        v1: float,
        v2: float,
        t1: float,
        t2: float,
        t3: float,
        t4: float,
        t5: float,
    ) -> tuple[float, ...]:
        """Derivatives of the 9 states, then tau, e, s, q_d and cos q2 (for the log)."""
        s7, c7 = sin(0.7 * t), cos(0.7 * t)
        s5, c5 = sin(0.5 * t), cos(0.5 * t)
        qd1, qd2 = 0.6 * s7, 0.5 * c5
        vd1, vd2 = 0.42 * c7, -0.25 * s5
        e1, e2 = q1 - qd1, q2 - qd2
        r1, r2 = vd1 - lam1 * e1, vd2 - lam2 * e2
        a1, a2 = -0.294 * s7 - lam1 * (v1 - vd1), -0.125 * c5 - lam2 * (v2 - vd2)
        sa, sb = v1 - r1, v2 - r2
        c2, s2 = cos(q2), sin(q2)
        c1, c12 = cos(q1), cos(q1 + q2)
        y12 = 2.0 * c2 * a1 + c2 * a2 - s2 * v2 * r1 - s2 * (v1 + v2) * r2
        y22 = c2 * a1 + s2 * v1 * r1
        y23 = a1 + a2
        tau1 = a1 * t1 + y12 * t2 + a2 * t3 + c1 * t4 + c12 * t5 - kd1 * sa
        tau2 = y22 * t2 + y23 * t3 + c12 * t5 - kd2 * sb
        u1 = g1 * (a1 * sa)
        u2 = g2 * (y12 * sa + y22 * sb)
        u3 = g3 * (a2 * sa + y23 * sb)
        u4 = g4 * (c1 * sa)
        u5 = g5 * (c12 * sa + c12 * sb)
        if bounded:  # the lesson's projection: no update out of the box at a bound
            if (t1 <= lo1 and u1 < 0.0) or (t1 >= hi1 and u1 > 0.0):
                u1 = 0.0
            if (t2 <= lo2 and u2 < 0.0) or (t2 >= hi2 and u2 > 0.0):
                u2 = 0.0
            if (t3 <= lo3 and u3 < 0.0) or (t3 >= hi3 and u3 > 0.0):
                u3 = 0.0
            if (t4 <= lo4 and u4 < 0.0) or (t4 >= hi4 and u4 > 0.0):
                u4 = 0.0
            if (t5 <= lo5 and u5 < 0.0) or (t5 >= hi5 and u5 > 0.0):
                u5 = 0.0
        # The true closed-form plant: M qddot = tau - C qdot - g.
        T = truth(t)
        m11, m12, m22 = T[0] + 2.0 * T[1] * c2, T[2] + T[1] * c2, T[2]
        h = T[1] * s2
        b1 = tau1 - (-h * v2 * v1 - h * (v1 + v2) * v2) - (T[3] * c1 + T[4] * c12)
        b2 = tau2 - (h * v1 * v1) - T[4] * c12
        det = m11 * m22 - m12 * m12
        acc1, acc2 = (m22 * b1 - m12 * b2) / det, (m11 * b2 - m12 * b1) / det
        return (v1, v2, acc1, acc2, u1, u2, u3, u4, u5, tau1, tau2, e1, e2, sa, sb, qd1, qd2, c2)

    q1, q2, v1, v2, t1, t2, t3, t4, t5 = (float(v) for v in x0)
    h2, h6 = 0.5 * dt, dt / 6.0
    every = max(1, steps // 200)
    done = 0
    try:
        for k in range(steps + 1):
            t = k * dt
            a = f(t, q1, q2, v1, v2, t1, t2, t3, t4, t5)
            tau1, tau2, e1, e2, sa, sb, qd1, qd2, c2 = a[9:]
            if not hypot(tau1, tau2) < limit:
                raise KernelStopError("diverged", t, "tau", [tau1, tau2])
            sink.accumulate(k, t, e1, e2, tau1, tau2)
            if k % log_every == 0 or k == steps:
                T = truth(t)
                V = math.nan
                if lyapunov:
                    m11, m12, m22 = T[0] + 2.0 * T[1] * c2, T[2] + T[1] * c2, T[2]
                    V = 0.5 * (m11 * sa * sa + 2.0 * m12 * sa * sb + m22 * sb * sb) + 0.5 * (
                        gamma_inv[0] * (t1 - T[0]) ** 2
                        + gamma_inv[1] * (t2 - T[1]) ** 2
                        + gamma_inv[2] * (t3 - T[2]) ** 2
                        + gamma_inv[3] * (t4 - T[3]) ** 2
                        + gamma_inv[4] * (t5 - T[4]) ** 2
                    )
                sink.log(
                    (t, q1, q2, qd1, qd2, e1, e2, v1, v2, t1, t2, t3, t4, t5, *T, tau1, tau2, V)
                )
            if k == steps:
                break
            if progress is not None and k % every == 0:
                progress(k, steps)
            # RK4 on the 9 scalars, unrolled: loops over the state cost more than the sums.
            b = f(
                t + h2, q1 + h2 * a[0], q2 + h2 * a[1], v1 + h2 * a[2], v2 + h2 * a[3],
                t1 + h2 * a[4], t2 + h2 * a[5], t3 + h2 * a[6], t4 + h2 * a[7], t5 + h2 * a[8],
            )  # fmt: skip
            c = f(
                t + h2, q1 + h2 * b[0], q2 + h2 * b[1], v1 + h2 * b[2], v2 + h2 * b[3],
                t1 + h2 * b[4], t2 + h2 * b[5], t3 + h2 * b[6], t4 + h2 * b[7], t5 + h2 * b[8],
            )  # fmt: skip
            d = f(
                t + dt, q1 + dt * c[0], q2 + dt * c[1], v1 + dt * c[2], v2 + dt * c[3],
                t1 + dt * c[4], t2 + dt * c[5], t3 + dt * c[6], t4 + dt * c[7], t5 + dt * c[8],
            )  # fmt: skip
            q1 += h6 * (a[0] + 2.0 * b[0] + 2.0 * c[0] + d[0])
            q2 += h6 * (a[1] + 2.0 * b[1] + 2.0 * c[1] + d[1])
            v1 += h6 * (a[2] + 2.0 * b[2] + 2.0 * c[2] + d[2])
            v2 += h6 * (a[3] + 2.0 * b[3] + 2.0 * c[3] + d[3])
            t1 += h6 * (a[4] + 2.0 * b[4] + 2.0 * c[4] + d[4])
            t2 += h6 * (a[5] + 2.0 * b[5] + 2.0 * c[5] + d[5])
            t3 += h6 * (a[6] + 2.0 * b[6] + 2.0 * c[6] + d[6])
            t4 += h6 * (a[7] + 2.0 * b[7] + 2.0 * c[7] + d[7])
            t5 += h6 * (a[8] + 2.0 * b[8] + 2.0 * c[8] + d[8])
            if bounded:
                t1 = lo1 if t1 < lo1 else hi1 if t1 > hi1 else t1
                t2 = lo2 if t2 < lo2 else hi2 if t2 > hi2 else t2
                t3 = lo3 if t3 < lo3 else hi3 if t3 > hi3 else t3
                t4 = lo4 if t4 < lo4 else hi4 if t4 > hi4 else t4
                t5 = lo5 if t5 < lo5 else hi5 if t5 > hi5 else t5
            done = k + 1
            if not hypot(q1, q2, v1, v2, t1, t2, t3, t4, t5) < limit:  # NaN compares false
                for what, part in (
                    ("q", [q1, q2]),
                    ("qdot", [v1, v2]),
                    ("theta_hat", [t1, t2, t3, t4, t5]),
                ):
                    if not hypot(*part) < limit:
                        raise KernelStopError("diverged", t + dt, what, part)
    finally:
        sink.state([q1, q2, v1, v2, t1, t2, t3, t4, t5], done)
    if progress is not None:
        progress(steps, steps)
