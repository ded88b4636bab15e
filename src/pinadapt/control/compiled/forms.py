"""What a component compiles to: the engine's integers, the laws' and controller's forms.

Also the controller's parts (see :mod:`pinadapt.control.compiled`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from ..._validation import FloatArray
from .functions import momentum_functions, parameterization_functions, trajectory_functions

#: The engine's integers, in the order of ``c/engine.h``.
INTS = (
    "NQ", "NV", "NP", "NZ", "NVALUES",
    "LAMBDA_FULL", "KD_FULL", "BOUNDED", "LIMITED", "SAT_AWARE", "KNOWN",
    "LAW", "GAMMA_FULL", "LEAST_SQUARES", "NBODIES",
    "NMODS", "MOD0", "MOD1", "MOD2", "MOD3",
    "OFF_MOD0", "OFF_MOD1", "OFF_MOD2", "OFF_MOD3",
    "OFF_TRAJ", "OFF_PARAM", "OFF_PLANT", "OFF_LAMBDA", "OFF_KD", "OFF_LOWER",
    "OFF_UPPER", "OFF_LIMITS", "OFF_LAW",
    "FILTER_ORDER", "OFF_FILTER", "UPDATE_RK4", "DELAY", "OFF_PERIOD",
    "DESIRED_ACCELERATION",
)  # fmt: skip
#: The generated functions' roles, in the order of ``c/engine.h``.
FUNCTIONS = (
    "desired", "products", "momentum", "error", "difference", "accel", "kinetic",
    "integrate", "angles", "configuration", "stage",
)  # fmt: skip
#: The engine's laws and modifications.
LAWS = {"none": 0, "gradient": 1, "composite": 2, "bregman": 3}
MODIFICATIONS = {"leakage": 1, "dead_zone": 2}
#: The parts of the deployable controller's memory (``c/digital.c``).
DIGITAL_PARTS = (
    "flags", "theta", "z", "theta0", "previous", "z1", "z2", "applied", "velocity",
    "command", "sample_state", "sample_applied", "theta_dot", "e", "s", "prior",
)  # fmt: skip

#: Numeric methods whose override below ``symbolic`` means the compiled form could differ.
NUMERIC = {
    "trajectory": ("__call__",),
    "parameterization": ("__call__", "split", "known_torque", "momentum_regressors"),
    "plant": ("acceleration", "kinetic_energy", "integrate", "angles"),
    "controller": ("__call__", "error", "clip", "_project", "law_rates"),
    "law": ("rates", "lyapunov", "constrain", "project", "gain", "follow", "estimate"),
}


class LawForm(NamedTuple):
    """An adaptation law's compiled form.

    Attributes:
        kind: The engine's law (a key of :data:`LAWS`).
        values: Its runtime values (layout in its ``c/*.c`` file).
        switches: Its integers (``GAMMA_FULL``, ``LEAST_SQUARES``, ``NBODIES``).
        state_size: Size of its state :math:`z`.
        mods: Its modifications, innermost first: ``(name, values)``.
        prior: The leakage's prior (``None``: :math:`\\hat\\theta(0)`, set at the first state).
        extras: The terms of :math:`V_\\theta` that depend on the truth only (``None``: none).
        n_extras: Their size.
        key: What else its code depends on (for caches).
    """

    kind: str
    values: FloatArray
    switches: dict[str, int]
    state_size: int = 0
    mods: tuple[tuple[str, FloatArray], ...] = ()
    prior: FloatArray | None = None
    extras: Callable[[FloatArray], FloatArray] | None = None
    n_extras: int = 0
    key: tuple[object, ...] = ()


class ControllerForm(NamedTuple):
    """The controller's compiled form: its switches and values (gains, box, limits)."""

    switches: dict[str, int]
    blocks: dict[str, FloatArray]


def not_compiled(role: str, component: Any) -> str | None:
    """Why ``component`` cannot be compiled in ``role``, or ``None`` (see the module docs)."""
    cls = type(component)
    label = f"the {role} {cls.__name__}"
    if role == "law":
        label = f"the adaptation law '{getattr(component, 'name', cls.__name__)}'"
    owner = _owner(cls, "symbolic")
    if owner is None:
        return f"{label} has no compiled form"
    for name in NUMERIC[role]:
        own = getattr(component, "__dict__", {}).get(name)
        if own is not None and not _library_method(own):
            return f"{label} has its own {name} on the instance"
        defined = _owner(cls, name)
        if defined is not None and defined is not owner and issubclass(defined, owner):
            return f"{label} overrides {name} without a compiled form"
    return None


def _library_method(value: Any) -> bool:
    """Whether an instance attribute is a bound method of pinadapt's own (wired by its class)."""
    function = getattr(value, "__func__", None)
    return function is not None and str(getattr(function, "__module__", "")).startswith("pinadapt.")


def _owner(cls: type, name: str) -> type | None:
    for klass in cls.__mro__:
        if name in klass.__dict__:
            return klass
    return None


def law_form(law: Any) -> LawForm:
    """``law.symbolic()``, checked (:func:`not_compiled`).

    Raises:
        NotImplementedError: The law has no compiled form (the message says why).
    """
    reason = not_compiled("law", law)
    if reason is not None:
        raise NotImplementedError(reason)
    form: LawForm = law.symbolic()
    return form


class Values:
    """The values ``P``, block by block, with each block's offset."""

    def __init__(self) -> None:
        self.blocks: list[FloatArray] = []
        self.offsets: dict[str, int] = {}
        self.size = 0

    def add(self, name: str, values: Any) -> int:
        """Append ``values`` as block ``name``; its offset."""
        array = np.asarray(values, dtype=float).ravel()
        self.offsets[name] = self.size
        self.blocks.append(array)
        self.size += array.size
        return self.offsets[name]

    def array(self) -> FloatArray:
        """``P``."""
        return np.concatenate(self.blocks) if self.blocks else np.zeros(0)


class ControllerParts(NamedTuple):
    """Everything the engine needs of a controller, a trajectory and (optionally) a sampling.

    Attributes:
        ints: The integers (:data:`INTS`), ``OFF_PLANT`` still 0 (the simulation sets it).
        values: The values, block by block.
        groups: The generated functions' libraries
            (:class:`~pinadapt.codegen.functions.FunctionGroup`).
        law: The law's form.
        nq: Configuration size.
        nv: Joints.
        p: Parameters.
    """

    ints: dict[str, int]
    values: Values
    groups: list[Any]
    law: LawForm
    nq: int
    nv: int
    p: int


def controller_parts(
    controller: Any, trajectory: Any, sampling: Any = None, *, products: bool = True
) -> ControllerParts:
    """The compiled form of ``controller`` following ``trajectory`` (sampled at ``sampling``).

    ``products=False`` leaves out the regressor's library (the continuous loop's stage has
    its own; the values stay).

    Raises:
        NotImplementedError: A part has no compiled form (the message says which and why).
    """
    for role, component in (
        ("trajectory", trajectory),
        ("parameterization", controller.parameterization),
        ("controller", controller),
    ):
        reason = not_compiled(role, component)
        if reason is not None:
            raise NotImplementedError(reason)
    law = law_form(controller.law)
    form: ControllerForm = controller.symbolic()
    param = controller.parameterization
    nq, n, p = int(param.nq), int(param.nv), int(controller.n_params)
    values = Values()
    ints = dict.fromkeys(INTS, 0)
    ints.update(NQ=nq, NV=n, NP=p, NZ=law.state_size, LAW=LAWS[law.kind], **law.switches)
    ints.update(form.switches)
    trajectory_group, trajectory_values = trajectory_functions(trajectory)
    ints["OFF_TRAJ"] = values.add("trajectory", trajectory_values)
    param_group, param_values, has_known = parameterization_functions(param, nq, n, p)
    ints["OFF_PARAM"] = values.add("parameterization", param_values)
    ints["KNOWN"] = int(has_known)
    groups = [trajectory_group, param_group] if products else [trajectory_group]
    if law.kind == "composite":
        groups.append(momentum_functions(param, nq, n, p))
    for name in ("lambda", "kd", "lower", "upper", "limits"):
        ints[f"OFF_{name.upper()}"] = values.add(name, form.blocks[name])
    ints["OFF_LAW"] = values.add("law", law.values)
    if len(law.mods) > 4:
        raise NotImplementedError("more than four robust modifications are not compiled")
    ints["NMODS"] = len(law.mods)
    for k, (name, mod_values) in enumerate(law.mods):
        ints[f"MOD{k}"] = MODIFICATIONS[name]
        ints[f"OFF_MOD{k}"] = values.add(f"mod{k}", mod_values)
    if sampling is not None:
        ints.update(_sampling_ints(sampling, values))
    return ControllerParts(ints, values, groups, law, nq, n, p)


def _sampling_ints(sampling: Any, values: Values) -> dict[str, int]:
    """The deployable controller's switches and values: period, update, delay, filter."""
    from ..velocity import VelocityFilter

    out = {
        "UPDATE_RK4": int(sampling.update == "rk4"),
        "DELAY": int(bool(sampling.delay)),
        "OFF_PERIOD": values.add("period", [sampling.period]),
    }
    if sampling.velocity_filter is not None:
        velocity = VelocityFilter(
            sampling.velocity_filter, sampling.period, order=sampling.filter_order
        )
        out["FILTER_ORDER"] = int(sampling.filter_order)
        out["OFF_FILTER"] = values.add("filter", [*velocity._b, *velocity._a])
    else:
        out["OFF_FILTER"] = values.add("filter", np.zeros(6))
    return out
