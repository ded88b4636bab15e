"""The deployable controller step: ``DigitalController.step`` on the Panda at 1 kHz, and its parts.

What a hardware loop calls once per period: the desired point, the velocity filter,
``SlotineLi`` (regressor, law, projection) and the discrete update. Setup: the Panda of
``_setups.arm`` (43 base parameters, gradient law), readings moving slowly. Per-call
medians as in ``steps.py``. The ``panda`` case:

- ``step_us``: ``step(t, q)`` with a 50 Hz velocity filter and the Euler update;
- ``step_ideal_us``: ``step(t, q, qdot)`` with a measured velocity;
- ``step_rk4_us``: the 50 Hz filter and the RK4 update;
- ``controller_us``, ``law_us``, ``filter_us``, ``trajectory_us``: the ``SlotineLi`` call, the
  gradient law's rates alone, the velocity filter alone, the desired point alone.

    python benchmarks/digital.py [--quick] [panda]
"""

from __future__ import annotations

import sys
from typing import Any

from _harness import Target, main, per_call_us, table
from _setups import arm, step_state

import pinadapt

TARGETS = (
    Target(
        "Panda deployable controller step (1 kHz, 50 Hz filter)", "panda.step_us", "<=", 20.0, "µs"
    ),
)
LABELS = {
    "step_us": "step, 50 Hz filter, Euler",
    "step_ideal_us": "step, measured velocity, Euler",
    "step_rk4_us": "step, 50 Hz filter, RK4 update",
    "controller_us": "`SlotineLi` call (regressor + law + projection)",
    "law_us": "gradient law alone",
    "filter_us": "velocity filter alone",
    "trajectory_us": "desired point (sum of sines)",
}


def step_us(setup: Any, sampling: Any, quick: bool) -> float:
    q, qdot, _, theta = step_state(setup)
    digital = pinadapt.DigitalController(
        setup.controller, setup.trajectory, theta_hat0=theta, sampling=sampling
    )
    readings = [q + 1e-4 * k for k in range(64)]
    counter = [0]
    measured = sampling.velocity_filter is None

    def call() -> object:
        k = counter[0] = (counter[0] + 1) % 64
        return digital.step(1e-3 * k, readings[k], qdot if measured else None)

    return per_call_us(call, quick)


def panda(quick: bool) -> dict[str, Any]:
    setup = arm("panda")
    q, qdot, desired, theta = step_state(setup)
    controller = setup.controller
    law_input = controller(q, qdot, desired, theta).law_input
    velocity = pinadapt.VelocityFilter(50.0, 1e-3)
    Sampling = pinadapt.Sampling
    return {
        "step_us": step_us(setup, Sampling(1000.0, velocity_filter=50.0), quick),
        "step_ideal_us": step_us(setup, Sampling(1000.0), quick),
        "step_rk4_us": step_us(setup, Sampling(1000.0, velocity_filter=50.0, update="rk4"), quick),
        "controller_us": per_call_us(lambda: controller(q, qdot, desired, theta), quick),
        "law_us": per_call_us(lambda: controller.law_rates(law_input, theta), quick),
        "filter_us": per_call_us(lambda: velocity(q), quick),
        "trajectory_us": per_call_us(lambda: setup.trajectory(0.37), quick),
    }


CASES = {"panda": panda}


def render(cases: dict[str, Any]) -> str:
    c = cases["panda"]
    return table(["Panda, 1 kHz", "median [µs]"], [[LABELS[k], c[k]] for k in LABELS if k in c])


if __name__ == "__main__":
    sys.exit(main())
