r"""The compiled loop's parts: the plant's generated functions, the truth block, the layout.

The controller's parts come from :func:`pinadapt.control.compiled.controller_parts` (the
trajectory, the regressor products, the momentum regressors, the engine's integers and
values); the loop adds the plant's generated functions (``accel``, ``kinetic``, and for
continuous joints ``integrate``, ``angles``, ``configuration``) from its ``symbolic()``, the
true parameters of each payload segment (for :math:`V` and the logged :math:`\theta`) and
the row's layout.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..._validation import FloatArray
from ...codegen.functions import dense_function

__all__ = ["MIN_SEGMENTS", "Layout", "pad_segments", "plant_functions", "truth_block"]

#: Fewest payload segments a compiled loop is built for (the unused ones start at +inf).
MIN_SEGMENTS = 2


def pad_segments(items: list[Any], starts: list[float]) -> tuple[list[Any], list[float]]:
    """``items`` (one per payload segment) and the later segments' ``starts`` [s], padded.

    To :data:`MIN_SEGMENTS` segments: each added one repeats the last and starts at +inf
    (a segment that never starts).
    """
    items, starts = list(items), list(starts)
    while len(items) < MIN_SEGMENTS:
        items.append(items[-1])
        starts.append(float("inf"))
    return items, starts


@dataclass(frozen=True)
class Layout:
    """Sizes of the compiled loop's vectors.

    A logged row is ``angles(q) (nv), qdot (nv), theta_hat (p), q_d (nv), e (nv), tau (nv),
    V (1)`` and, when the sampled loop measures, ``q_measured (nv), qdot_measured (nv)``.
    """

    nq: int
    nv: int
    p: int
    nz: int
    measured: bool = False

    @property
    def nrow(self) -> int:
        """Row size."""
        return 5 * self.nv + self.p + 1 + (2 * self.nv if self.measured else 0)

    def column(self, name: str) -> slice:
        """Where ``name`` sits in a row."""
        n, p = self.nv, self.p
        starts = {"angles": (0, n), "qdot": (n, n), "theta": (2 * n, p), "q_d": (2 * n + p, n)}
        starts |= {"e": (3 * n + p, n), "tau": (4 * n + p, n), "V": (5 * n + p, 1)}
        starts |= {"q_measured": (5 * n + p + 1, n), "qdot_measured": (6 * n + p + 1, n)}
        start, size = starts[name]
        return slice(start, start + size)


def plant_functions(plant: Any, nq: int, n: int, *, accel: bool = True) -> tuple[Any, FloatArray]:
    """The library of the plant's functions, and its values.

    ``accel(t, q, qdot, tau, P)`` (unless ``accel`` is false: the continuous loop's stage has
    it) and ``kinetic(t, q, v, P)``, and with continuous joints ``integrate(q, dq)``,
    ``angles(q)`` and ``configuration(angles)``.
    """
    from ...codegen.functions import FunctionGroup, sources_digest

    key, values, build = plant.symbolic()
    values = np.asarray(values, dtype=float).ravel()
    size = values.size
    continuous = nq != n

    def make() -> list[Any]:
        import casadi as ca

        SX = ca.SX
        P = SX.sym("P", size)
        form = build(P)
        t, q, qdot, tau, v = (
            SX.sym("t"),
            SX.sym("q", nq),
            SX.sym("qdot", n),
            SX.sym("tau", n),
            SX.sym("v", n),
        )
        out = [dense_function("pinadapt_kinetic", [t, q, v, P], [form.kinetic_energy(t, q, v)])]
        if accel:
            acceleration = form.acceleration(t, q, qdot, tau)
            out.insert(0, dense_function("pinadapt_accel", [t, q, qdot, tau, P], [acceleration]))
        if continuous:
            dq, angles = SX.sym("dq", n), SX.sym("angles", n)
            out += [
                dense_function("pinadapt_integrate", [q, dq], [form.integrate(q, dq)]),
                dense_function("pinadapt_angles", [q], [form.angles(q)]),
                dense_function("pinadapt_configuration", [angles], [form.configuration(angles)]),
            ]
        return out

    roles: tuple[str, ...] = ("accel",) if accel else ()
    roles += ("kinetic", "integrate", "angles", "configuration") if continuous else ("kinetic",)
    files = (Path(__file__), Path(__file__).parents[2] / "model" / "symbolic.py")
    digest = sources_digest([type(plant), *_inner_classes(plant)], files)
    robot = getattr(plant, "robot", None)
    what = (
        f"the plant of {robot.name}" if robot is not None else f"the plant {type(plant).__name__}"
    )
    return FunctionGroup("plant", (key, size, nq, n, accel, digest), roles, make, what), values


def stage_functions(
    plant: Any, controller: Any, switches: dict[str, int], nq: int, n: int, p: int
) -> Any:
    """The library of the continuous loop's stage: controller torque and plant in one call.

    ``stage(t, q, qdot, desired, theta, P_param, P_plant, Lambda, K_D, limits) -> (tau, e, s,
    s_law, Y^T s_law, qddot)``: :meth:`~pinadapt.SlotineLi.__call__`'s equations up to the
    law's input (the same as the engine's ``controller.c``), and the plant's acceleration
    under that torque, so that CasADi shares their kinematics (one :math:`\\sin`,
    :math:`\\cos` per joint and stage). The law stays the engine's.
    """
    from ...codegen.functions import FunctionGroup, sources_digest
    from ...control.compiled import regressor_products

    param = controller.parameterization
    param_key, param_values, param_build = param.symbolic()
    plant_key, plant_values, plant_build = plant.symbolic()
    sizes = (np.asarray(param_values).size, np.asarray(plant_values).size)
    full = (switches["LAMBDA_FULL"], switches["KD_FULL"])
    limited, aware = switches["LIMITED"], switches["SAT_AWARE"]
    desired_acceleration = switches["DESIRED_ACCELERATION"]
    known = getattr(param, "known_torque", None) is not None

    def make() -> list[Any]:
        import casadi as ca

        SX = ca.SX
        t, q, qdot, desired = (
            SX.sym("t"),
            SX.sym("q", nq),
            SX.sym("qdot", n),
            SX.sym("desired", 3 * n),
        )
        theta = SX.sym("theta", p)
        P_param, P_plant = SX.sym("P_param", sizes[0]), SX.sym("P_plant", sizes[1])
        gains = [
            SX.sym(name, n * n if f else n) for name, f in zip(("Lambda", "K_D"), full, strict=True)
        ]
        limits = SX.sym("limits", n)
        form, plant_form = param_build(P_param), plant_build(P_plant)

        def apply(k: int, x: Any) -> Any:
            return ca.mtimes(ca.reshape(gains[k], n, n).T, x) if full[k] else gains[k] * x

        q_d, qdot_d, qddot_d = desired[:n], desired[n : 2 * n], desired[2 * n :]
        e = form.error(q, q_d) if getattr(form, "continuous", False) else q - q_d
        qdot_r = qdot_d - apply(0, e)
        qddot_r = qddot_d - apply(0, qdot - qdot_d)
        s = qdot - qdot_r
        torque, b, gradient = regressor_products(form, q, qdot, qdot_r, qddot_r, theta, s)
        tau = torque - apply(1, s)
        if known:
            tau = tau + b
        if limited:
            tau = ca.if_else(tau < -limits, -limits, tau)
            tau = ca.if_else(tau > limits, limits, tau)
        s_law = s
        if aware:
            s_law = ca.if_else(ca.fabs(tau) >= limits, 0.0, s)
        if aware or desired_acceleration:  # the law's regressor: Y^T s_law
            law_acceleration = qddot_d if desired_acceleration else qddot_r
            gradient = regressor_products(form, q, qdot, qdot_r, law_acceleration, theta, s_law)[2]
        qddot = plant_form.acceleration(t, q, qdot, tau)
        inputs = [t, q, qdot, desired, theta, P_param, P_plant, *gains, limits]
        outputs = [tau, e, s, s_law, gradient, qddot]
        return [dense_function("pinadapt_stage", inputs, outputs)]

    files = (Path(__file__), Path(__file__).parents[2] / "model" / "symbolic.py")
    classes = [type(plant), type(param), type(controller), *_inner_classes(plant)]
    digest = sources_digest(classes, files)
    key = (
        param_key, plant_key, sizes, nq, n, p, full, limited, aware, desired_acceleration,
        known, digest,
    )  # fmt: skip
    robot = getattr(plant, "robot", None)
    what = f"the closed loop of {robot.name}" if robot is not None else "the closed loop"
    return FunctionGroup("stage", key, ("stage",), make, what)


def _inner_classes(plant: Any) -> list[type]:
    """The classes of the plants ``plant`` wraps (their sources shape its form too)."""
    out: list[type] = []
    current = getattr(plant, "__dict__", {}).get("plant")
    while current is not None:
        out.append(type(current))
        current = getattr(current, "__dict__", {}).get("plant")
    return out


def truth_block(
    plant: Any, parameterization: Any, law: Any
) -> tuple[FloatArray, list[FloatArray] | None, int]:
    """The truth block of the loop: events, each segment's truth, its law terms.

    Returns:
        The block (empty without a truth), the truths per segment (``None``: unknown), and
        the number of segments (padded to :data:`~pinadapt.simulation.compiled.MIN_SEGMENTS`).
    """
    events = sorted(float(t) for t in plant.event_times)
    if list(plant.event_times) != events:
        return np.zeros(0), None, 0  # the block assumes sorted events (the plant sorts its own)
    truths = []
    for start in (0.0, *events):
        truth = plant.true_parameters(start, parameterization)
        if truth is None:
            return np.zeros(0), None, 0
        truths.append(np.asarray(truth, dtype=float).ravel())
    truths, events = pad_segments(truths, events)
    extras = [law.extras(truth) if law.extras is not None else np.zeros(0) for truth in truths]
    block = np.concatenate((np.array(events, dtype=float), *truths, *extras))
    return block, truths, len(truths)
