"""The generated functions of the controller's parts (CasADi, one library per structure).

The desired point, the regressor products, the momentum form's regressors, the manifold error.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..._validation import FloatArray
from ...codegen.functions import dense_function


def trajectory_functions(trajectory: Any) -> tuple[Any, FloatArray]:
    """The library of ``desired(t, P) -> (q_d, qdot_d, qddot_d)`` and its values."""
    from ...codegen.functions import FunctionGroup, sources_digest

    key, values, build = trajectory.symbolic()
    values = np.asarray(values, dtype=float).ravel()
    size = values.size

    def make() -> list[Any]:
        import casadi as ca

        t, P = ca.SX.sym("t"), ca.SX.sym("P", size)
        outputs = list(build(P)(t))
        return [dense_function("pinadapt_desired", [t, P], outputs)]

    digest = sources_digest([type(trajectory)], _GENERATOR_FILES)
    group = FunctionGroup(
        "trajectory",
        (key, size, digest),
        ("desired",),
        make,
        f"the trajectory {type(trajectory).__name__}",
    )
    return group, values


def parameterization_functions(param: Any, nq: int, n: int, p: int) -> tuple[Any, FloatArray, bool]:
    """The library of the regressor products (and the manifold error), and its values.

    Also whether the parameterisation is affine (has a known torque).
    """
    from ...codegen.functions import FunctionGroup, sources_digest

    key, values, build = param.symbolic()
    values = np.asarray(values, dtype=float).ravel()
    size = values.size
    continuous = nq != n
    known = getattr(param, "known_torque", None) is not None

    def make() -> list[Any]:
        import casadi as ca

        SX = ca.SX
        P = SX.sym("P", size)
        form = build(P)
        q, qdot, v, a = SX.sym("q", nq), SX.sym("qdot", n), SX.sym("v", n), SX.sym("a", n)
        theta, g = SX.sym("theta", p), SX.sym("g", n)
        torque, known_torque, gradient = regressor_products(form, q, qdot, v, a, theta, g)
        out = [
            dense_function("pinadapt_products", [q, qdot, v, a, theta, g, P],
                [torque, known_torque, gradient])
        ]  # fmt: skip
        if continuous:
            q_d, q1 = SX.sym("q_d", n), SX.sym("q1", nq)
            out.append(dense_function("pinadapt_error", [q, q_d], [form.error(q, q_d)]))
            out.append(dense_function("pinadapt_difference", [q, q1], [form.difference(q, q1)]))
        return out

    roles = ("products", "error", "difference") if continuous else ("products",)
    digest = sources_digest([type(param)], _GENERATOR_FILES)
    group = FunctionGroup(
        "regressor", (key, size, nq, n, p, known, digest), roles, make,
        f"the regressor of {_name(param)}",
    )  # fmt: skip
    return group, values, known


def momentum_functions(param: Any, nq: int, n: int, p: int) -> Any:
    """The library of the momentum form's regressors (the composite law's filters).

    Raises:
        NotImplementedError: The parameterisation has no compiled momentum form.
    """
    from ...codegen.functions import FunctionGroup, sources_digest

    if getattr(param, "momentum_regressors", None) is None:
        raise NotImplementedError(
            f"the composite law on {type(param).__name__} (its momentum regressors by a central"
            " difference) is not compiled"
        )
    key, values, build = param.symbolic()
    size = np.asarray(values).size

    def make() -> list[Any]:
        import casadi as ca

        P = ca.SX.sym("P", size)
        form = build(P)
        momentum = getattr(form, "momentum", None)
        if momentum is None:
            raise NotImplementedError(f"{type(param).__name__} has no compiled momentum form")
        q, qdot = ca.SX.sym("q", nq), ca.SX.sym("qdot", n)
        Yp, Yr = momentum(q, qdot)
        return [dense_function("pinadapt_momentum", [q, qdot, P], [Yp.T, Yr.T])]

    digest = sources_digest([type(param)], _GENERATOR_FILES)
    return FunctionGroup(
        "momentum", (key, size, nq, n, p, digest), ("momentum",), make,
        f"the momentum regressors of {_name(param)}",
    )  # fmt: skip


def _name(param: Any) -> str:
    robot = getattr(param, "robot", None)
    return robot.name if robot is not None else type(param).__name__


def regressor_products(
    form: Any, q: Any, qdot: Any, v: Any, a: Any, theta: Any, g: Any
) -> tuple[Any, Any, Any]:
    """:math:`(Y\\theta, b, Y^T g)` of a parameterisation's form at :math:`(q, \\dot q, v, a)`.

    As the controller: :math:`y = (\\dot q - v)/2`, :math:`x = \\dot q - y` for the split
    regressor and the products; the known torque :math:`b` (zero if none) at
    :math:`(q, \\dot q, v, a)`.
    """
    import casadi as ca

    y = 0.5 * (qdot - v)
    x = qdot - y
    if getattr(form, "products", None) is None and getattr(form, "split", None) is None:
        Y = form(q, qdot, v, a)  # the regressor of (q, qdot, v, a), as the controller calls it
        torque, gradient = ca.mtimes(Y, theta), ca.mtimes(Y.T, g)
    else:
        torque, gradient = form_products(form, q, x, y, a, theta, g)
    known = getattr(form, "known_torque", None)
    b = known(q, qdot, v, a) if known is not None else ca.SX.zeros(qdot.shape[0])
    return torque, b, gradient


def form_products(form: Any, q: Any, x: Any, y: Any, a: Any, theta: Any, g: Any) -> tuple[Any, Any]:
    """:math:`(Y\\theta, Y^T g)` from whatever the form offers.

    Its ``products``, else its ``split`` regressor, else its regressor of
    :math:`(q, x + y, x - y, a)`.
    """
    import casadi as ca

    products = getattr(form, "products", None)
    if products is not None:
        out: tuple[Any, Any] = products(q, x, y, a, theta, g)
        return out
    split = getattr(form, "split", None)
    Y = split(q, x, y, a) if split is not None else form(q, x + y, x - y, a)
    return ca.mtimes(Y, theta), ca.mtimes(Y.T, g)


#: Files every generated function depends on besides its component's own.
_GENERATOR_FILES = (
    Path(__file__),
    Path(__file__).parents[2] / "model" / "symbolic.py",
    Path(__file__).parents[2] / "codegen" / "functions.py",
)
