"""Closed-loop speed of the Python loop: simulated seconds per wall second of ``simulate``.

``pinadapt.simulate(..., backend="python")`` with its defaults (RK4 at dt = 1 ms, every step
logged, V at every logged step), the call only (the setup is built before). Cases:

- ``lesson``: the lesson's θ-space experiment, 8 s (``pinadapt replay``);
- ``pin2r``: the planar 2R through Pinocchio with 0.5 kg at the tip at 3 s, 8 s
  (``pinadapt replay --physical``);
- ``ur5``, ``panda``: the arms of ``_setups.arm`` on their sum of sines, 8 s;
- ``panda_bare``: the leanest Python RK4 loop making the same Pinocchio calls as the Panda
  case (a stage's vector algebra in one matrix-vector product, no logging, statistics or
  checks), 2 s: a floor for any loop that calls Pinocchio from NumPy.

Medians of 3 runs after a warm-up (``--quick``: one run of at most 2 s). ``cpu_s`` is this
process's CPU time over the same runs: well below the wall time means the run was starved by
other processes.

    python benchmarks/loop.py [--quick] [lesson pin2r ur5 panda panda_bare]
"""

from __future__ import annotations

import sys
import time
from typing import Any

import numpy as np
from _harness import Target, main, median_runs, table
from _setups import DT, Setup, arm, lesson_setup, pin2r_setup

TARGETS = (Target("Panda closed loop, Python (RK4, 1 kHz)", "panda.rt", ">=", 10.0, "× real time"),)


def closed_loop(make: Any, t_final: float) -> Any:
    def measure(quick: bool) -> dict[str, Any]:
        setup = make()
        seconds = min(t_final, 2.0) if quick else t_final
        setup.run(0.05)  # warm-up
        wall, cpu = median_runs(lambda: setup.run(seconds), 1 if quick else 3)
        return {
            "simulated_s": seconds,
            "wall_s": wall,
            "cpu_s": cpu,
            "rt": seconds / wall,
            "step_us": wall / round(seconds / DT) * 1e6,
        }

    return measure


def bare_loop(setup: Setup, t_final: float) -> float:
    """Wall seconds of the leanest RK4 loop making ``setup``'s Pinocchio calls (best of 3)."""
    import pinocchio as pin

    robot = setup.robot
    model, n = robot.model, robot.nv
    data, data_aba = model.createData(), model.createData()
    model_0 = pin.Model(model)
    model_0.gravity = pin.Motion.Zero()
    data_0 = model_0.createData()
    columns = np.asarray(setup.controller.parameterization.base.independent)
    lam = float(setup.controller.Lambda[0, 0])
    k_d = np.diag(setup.controller.K_D).copy()
    minus_gamma = -np.diag(setup.controller.Gamma).copy()
    eye, zero_block, zero = np.eye(n), np.zeros((n, n)), np.zeros(n)
    # [x, y, a, s] = G [q, qdot, q_d, qdot_d, qddot_d], with s = ė + Λe, y = s/2, x = q̇ - y.
    s_rows = np.hstack([lam * eye, eye, -lam * eye, -eye, zero_block])
    x_rows = np.hstack([zero_block, eye, zero_block, zero_block, zero_block]) - 0.5 * s_rows
    a_rows = np.hstack([zero_block, -lam * eye, zero_block, lam * eye, eye])
    G = np.vstack([x_rows, 0.5 * s_rows, a_rows, s_rows])
    trajectory = setup.trajectory

    def stage(t: float, state: np.ndarray) -> np.ndarray:
        q, qdot, theta = state[:n], state[n : 2 * n], state[2 * n :]
        point = trajectory(t)
        v = G @ np.concatenate((state[: 2 * n], point.q, point.qdot, point.qddot))
        x, y, a, s = v[:n], v[n : 2 * n], v[2 * n : 3 * n], v[3 * n :]
        Y = pin.computeJointTorqueRegressor(model, data, q, x, a)
        Y -= pin.computeJointTorqueRegressor(model_0, data_0, q, y, zero)
        Y = Y.take(columns, axis=1)
        tau = Y @ theta - k_d * s
        qddot = pin.aba(model, data_aba, q, qdot, tau)
        return np.concatenate((qdot, qddot, minus_gamma * (Y.T @ s)))

    start = np.concatenate((robot.configuration(trajectory(0.0).q), zero, setup.theta_hat0))

    def run() -> float:
        tic = time.perf_counter()
        state, h = start.copy(), DT
        for k in range(round(t_final / h)):
            t = k * h
            k1 = stage(t, state)
            k2 = stage(t + 0.5 * h, state + 0.5 * h * k1)
            k3 = stage(t + 0.5 * h, state + 0.5 * h * k2)
            k4 = stage(t + h, state + h * k3)
            state = state + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        return time.perf_counter() - tic

    return min(run() for _ in range(3))


def panda_bare(quick: bool) -> dict[str, Any]:
    seconds = 0.5 if quick else 2.0
    wall = bare_loop(arm("panda"), seconds)
    return {
        "simulated_s": seconds,
        "wall_s": wall,
        "rt": seconds / wall,
        "step_us": wall / round(seconds / DT) * 1e6,
    }


CASES = {
    "lesson": closed_loop(lesson_setup, 8.0),
    "pin2r": closed_loop(pin2r_setup, 8.0),
    "ur5": closed_loop(lambda: arm("ur5"), 8.0),
    "panda": closed_loop(lambda: arm("panda"), 8.0),
    "panda_bare": panda_bare,
}
LABELS = {
    "lesson": "lesson θ-space (LessonPlant)",
    "pin2r": "planar 2R through Pinocchio, payload at 3 s",
    "ur5": "UR5, sum of sines",
    "panda": "Panda, sum of sines",
    "panda_bare": "Panda, bare loop: same Pinocchio calls, no logging or checks",
}


def render(cases: dict[str, Any]) -> str:
    rows = [
        [LABELS[k], c["simulated_s"], c["wall_s"], c.get("cpu_s"), c["rt"], c["step_us"]]
        for k, c in cases.items()
    ]
    header = ["closed loop (RK4, dt = 1 ms)", "simulated [s]", "wall [s]", "CPU [s]"]
    return table([*header, "× real time", "µs per step"], rows)


if __name__ == "__main__":
    sys.exit(main())
