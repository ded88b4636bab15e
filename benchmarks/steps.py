"""Controller step: one ``SlotineLi`` call against the Pinocchio work it cannot avoid.

Per arm (``_setups.arm``: planar 2R, UR5, Panda with base parameters and the gradient law), at a
generic moving state near the task:

- ``controller_us``: one ``SlotineLi.__call__`` — e, ė, q̇_r, q̈_r, s, Y_b, τ = Y_b θ̂ − K_D s,
  θ̂̇ = −Γ Y_bᵀ s;
- ``regressor_us``: the parameterisation's regressor Y_b alone;
- ``floor_us``: two ``pin.computeJointTorqueRegressor`` calls, the raw work of the exact
  regressor, called directly;
- ``aba_us``: one ``pin.aba``, what the plant needs per RK4 stage.

The ``lesson`` case is the θ-space controller (``LessonParameterization``, with bounds), its
regressor, and ``LessonPlant.acceleration`` in the aba column. Per-call medians of 7 loops of
about 0.1 s after a warm-up, the garbage collector off (``--quick``: 3 loops of 0.02 s).

    python benchmarks/steps.py [--quick] [planar_2r ur5 panda lesson]
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np
from _harness import Target, main, per_call_us, table
from _setups import ARMS, arm, floor_calls, lesson_setup, step_state

TARGETS = (Target("Panda controller step", "panda.controller_us", "<=", 20.0, "µs"),)


def arm_step(name: str) -> Any:
    def measure(quick: bool) -> dict[str, Any]:
        setup = arm(name)
        q, qdot, desired, theta = step_state(setup)
        controller = setup.controller
        parameterization = controller.parameterization
        qdot_r, qddot_r = controller(q, qdot, desired, theta)[5:7]
        two, aba = floor_calls(setup.robot)
        return {
            "nv": setup.robot.nv,
            "parameters": len(parameterization.names),
            "controller_us": per_call_us(lambda: controller(q, qdot, desired, theta), quick),
            "regressor_us": per_call_us(lambda: parameterization(q, qdot, qdot_r, qddot_r), quick),
            "floor_us": per_call_us(two, quick),
            "aba_us": per_call_us(aba, quick),
        }

    return measure


def lesson_step(quick: bool) -> dict[str, Any]:
    setup = lesson_setup()
    q, qdot = np.array([0.1, 0.45]), np.array([0.3, -0.2])
    desired, theta = setup.trajectory(0.37), setup.theta_hat0.copy()
    controller = setup.controller
    qdot_r, qddot_r = controller(q, qdot, desired, theta)[5:7]
    parameterization = controller.parameterization
    tau = np.array([5.0, 2.0])
    return {
        "nv": 2,
        "parameters": len(parameterization.names),
        "controller_us": per_call_us(lambda: controller(q, qdot, desired, theta), quick),
        "regressor_us": per_call_us(lambda: parameterization(q, qdot, qdot_r, qddot_r), quick),
        "plant_us": per_call_us(lambda: setup.plant.acceleration(0.5, q, qdot, tau), quick),
    }


CASES = {**{name: arm_step(name) for name in ARMS}, "lesson": lesson_step}


def render(cases: dict[str, Any]) -> str:
    rows = []
    for name, c in cases.items():
        floor = c.get("floor_us")
        ratio = c["controller_us"] / floor if floor else "—"
        aba = c.get("aba_us", f"{c.get('plant_us', 0):.3g} (plant)")
        rows.append(
            [
                name,
                c.get("nv"),
                c.get("parameters"),
                c.get("controller_us"),
                c.get("regressor_us"),
                floor or "—",
                aba,
                ratio,
            ]
        )
    header = ["arm", "nv", "params", "controller step [µs]", "Y_b alone [µs]"]
    return table([*header, "floor 2× regressor [µs]", "pin.aba [µs]", "step / floor"], rows)


if __name__ == "__main__":
    sys.exit(main())
