r"""The controller as C: its parts' generated functions and the hand-written engine.

The controller (:class:`~pinadapt.SlotineLi`), its adaptation law, its parameterisation, the
trajectory and, for the deployable controller, its sampling become

- **generated functions** (CasADi, :mod:`pinadapt.codegen.functions`), one library per
  structure: the desired point, the regressor products :math:`Y\hat\theta`, :math:`b` (an
  affine parameterisation's known torque) and :math:`Y^T g`, the momentum form's regressors
  for the composite law, the manifold error of continuous joints;
- **the engine** (``c/*.c`` next to this module, with :mod:`pinadapt.codegen`'s
  ``linalg.c``): the controller's equations, the laws and their modifications, the box's
  projection, the velocity filter and the deployable controller's step, all switched at run
  time by integers (:data:`INTS`) and fed the values ``P`` — so gains, bounds, limits, the
  law and its options change without compiling anything.

**The protocol.** A component is compiled when its class defines ``symbolic()``:

- trajectory, parameterisation and plant: ``symbolic() -> (key, values, build)`` with
  ``key`` a ``repr``-stable description of the code's structure, ``values`` its runtime
  numbers and ``build(P)`` the CasADi form of the component from the symbols of its values
  (see :func:`parameterization_functions` and :mod:`pinadapt.simulation.compiled`);
- a law: ``symbolic() -> LawForm``, which engine law it is and its values;
- the controller: ``symbolic() -> ControllerForm``, its switches and values.

``symbolic()`` raises ``NotImplementedError(reason)`` for a configuration it cannot express,
and a component whose numeric methods are overridden below the class that defines
``symbolic`` is not compiled (:func:`not_compiled`): its numbers could differ.
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from .._validation import FloatArray
from ..codegen.functions import dense_function

__all__ = [
    "DIGITAL_PARTS",
    "FUNCTIONS",
    "INTS",
    "CompiledDigital",
    "ControllerForm",
    "ControllerParts",
    "Engine",
    "LawForm",
    "controller_parts",
    "engine_source",
    "form_products",
    "not_compiled",
    "regressor_products",
    "work_size",
]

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
#: The C files of the engine, in the order they are joined.
ENGINE_FILES = (
    "engine.h", "gradient.c", "composite.c", "bregman.c", "projection.c", "laws.c",
    "controller.c", "digital.c", "api.c",
)  # fmt: skip

#: The engine's loops are vectorised (GCC's -O2 vectorises almost nothing); the generated
#: functions are straight-line code, for which -O2 is as fast.
ENGINE_FLAGS = ("-O3",)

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
        ints.update(_sampling_ints(sampling, values, controller))
    return ControllerParts(ints, values, groups, law, nq, n, p)


def _sampling_ints(sampling: Any, values: Values, controller: Any) -> dict[str, int]:
    """The deployable controller's switches and values: period, update, delay, filter."""
    from .velocity import VelocityFilter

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
    del controller
    return out


def trajectory_functions(trajectory: Any) -> tuple[Any, FloatArray]:
    """The library of ``desired(t, P) -> (q_d, qdot_d, qddot_d)`` and its values."""
    from ..codegen.functions import FunctionGroup, sources_digest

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
    from ..codegen.functions import FunctionGroup, sources_digest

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
    from ..codegen.functions import FunctionGroup, sources_digest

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
    Path(__file__).parents[1] / "model" / "symbolic.py",
    Path(__file__).parents[1] / "codegen" / "functions.py",
)


def engine_source(extra: Sequence[str] = ()) -> str:
    """The engine's C: ``linalg.c``, the controller's files, then ``extra`` (e.g. a loop)."""
    from .. import codegen

    parts = [
        "#include <math.h>\n#include <string.h>\n",
        "#ifndef PA_EXPORT\n#define PA_EXPORT\n#endif\n",
        codegen.source(codegen.__file__, "linalg.c"),
        *(codegen.source(__file__, name) for name in ENGINE_FILES),
        *extra,
    ]
    return "\n".join(parts)


def work_size(nq: int, n: int, p: int, nz: int) -> int:
    """The engine's scratch for these sizes (``pa_work_bound`` in ``c/engine.h``)."""
    w = n * (p + 1)
    return 12 * p * p + 12 * w + 4 * nz + 24 * (nq + n + p) + 16 * n * n + 512


class _Context(ctypes.Structure):
    _fields_ = [
        ("i", ctypes.c_longlong * len(INTS)),
        ("fn", ctypes.c_void_p * len(FUNCTIONS)),
        ("P", ctypes.c_void_p),
        ("fw", ctypes.c_void_p),
        ("fiw", ctypes.c_void_p),
        ("work", ctypes.c_void_p),
        ("work_size", ctypes.c_longlong),
        ("used", ctypes.c_longlong),
        ("prior", ctypes.c_void_p),
    ]


class Engine:
    """A loaded engine and one context bound to it: integers, functions, values, scratch.

    Args:
        library: The engine's library (``ctypes.CDLL``).
        ints: The integers by name (:data:`INTS`).
        functions: The loaded generated functions by role.
        values: ``P``.
        prior: The leakage's prior (kept alive here; ``None``: none).

    Raises:
        CompileError: The library's layout is not this module's.
    """

    def __init__(
        self,
        library: Any,
        ints: dict[str, int],
        functions: dict[str, Any],
        values: FloatArray,
        prior: FloatArray | None = None,
    ) -> None:
        from ..codegen import CompileError

        layout = library.pinadapt_layout
        layout.restype = ctypes.c_longlong
        layout.argtypes = [ctypes.c_int]
        expected = (ctypes.sizeof(_Context), len(INTS), len(FUNCTIONS), len(DIGITAL_PARTS))
        found = tuple(int(layout(i)) for i in range(4))
        if found != expected:
            raise CompileError(f"the engine's layout {found} is not {expected}")
        self.library = library
        self.P = np.ascontiguousarray(values, dtype=float)
        ints = {**ints, "NVALUES": self.P.size}
        fw = max((f.sizes.w for f in functions.values()), default=0)
        fiw = max((f.sizes.iw for f in functions.values()), default=0)
        if any(f.sizes.arg > 10 or f.sizes.res > 8 for f in functions.values()):
            raise CompileError("a generated function takes more arguments than the engine passes")
        self.fw, self.fiw = np.zeros(max(1, fw)), np.zeros(max(1, fiw), dtype=np.int64)
        size = work_size(ints["NQ"], ints["NV"], ints["NP"], ints["NZ"])
        self.work = np.zeros(size)
        self.prior = None if prior is None else np.ascontiguousarray(prior, dtype=float)
        ctx = _Context()
        for k, name in enumerate(INTS):
            ctx.i[k] = int(ints[name])
        for k, role in enumerate(FUNCTIONS):
            ctx.fn[k] = functions[role].address if role in functions else None
        ctx.P, ctx.fw, ctx.fiw = self.P.ctypes.data, self.fw.ctypes.data, self.fiw.ctypes.data
        ctx.work, ctx.work_size, ctx.used = self.work.ctypes.data, size, 0
        ctx.prior = None if self.prior is None else self.prior.ctypes.data
        self.ctx = ctx
        self.ints = ints

    def point_prior_at(self, array: FloatArray) -> None:
        """Keep the leakage's prior in ``array`` (the deployable controller's memory)."""
        self.ctx.prior = array.ctypes.data


def engine_request(extra: Sequence[str] = (), *, kind: str = "controller") -> Any:
    """The :class:`~pinadapt.codegen.cache.Request` of the engine (with ``extra`` C)."""
    import hashlib

    from ..codegen.cache import Request
    from ..codegen.functions import CODE_VERSION

    source = engine_source(extra)
    key = repr(("engine", CODE_VERSION, hashlib.sha256(source.encode()).hexdigest()))
    return Request(kind, key, lambda: source, f"the {kind} engine", ENGINE_FLAGS)


def load_engine(
    extra: Sequence[str] = (),
    *,
    kind: str = "controller",
    status: Callable[[str], None] | None = None,
) -> tuple[Any, float | None]:
    """The engine's library (with ``extra`` C appended), compiled on first use (cached).

    Returns:
        The library and the seconds spent compiling it (``None``: cached).
    """
    from ..codegen.cache import load_libraries

    (library,), seconds = load_libraries([engine_request(extra, kind=kind)], status=status)
    return library, seconds


def load_parts(
    groups: Sequence[Any], engine: Any, status: Callable[[str], None] | None = None
) -> tuple[dict[str, Any], Any, float | None]:
    """The generated functions of ``groups`` and the ``engine`` request's library.

    What is missing is compiled together (in parallel).

    Returns:
        The functions by role, the engine's library and the seconds spent compiling (``None``:
        all cached).
    """
    from ..codegen.cache import load_libraries
    from ..codegen.functions import group_functions, group_request

    libraries, seconds = load_libraries(
        [*(group_request(g) for g in groups), engine], status=status
    )
    functions: dict[str, Any] = {}
    for group, library in zip(groups, libraries, strict=False):
        functions.update(group_functions(group, library))
    return functions, libraries[-1], seconds


class CompiledDigital:
    """The deployable controller's step in C (``DigitalController(backend="compiled")``).

    The engine's ``digital.c``, the same code the compiled sampled loop and the C export run;
    its memory is one array (:data:`DIGITAL_PARTS`), read back by :meth:`part`.

    Args:
        controller: The controller.
        trajectory: The desired motion.
        sampling: Its sampling.
        theta_hat0: The initial estimate (clipped).
        status: One-line messages about compiling (default: none).

    Raises:
        BackendError: A part has no compiled form, or no C compiler (the message says why).
    """

    def __init__(
        self,
        controller: Any,
        trajectory: Any,
        sampling: Any,
        theta_hat0: FloatArray,
        status: Callable[[str], None] | None = None,
    ) -> None:
        from ..codegen import CompileError
        from ..exceptions import BackendError

        try:
            import casadi  # noqa: F401
        except ImportError:
            raise BackendError("casadi is not installed (pip install casadi)") from None
        try:
            parts = controller_parts(controller, trajectory, sampling)
            functions, library, _ = load_parts(parts.groups, engine_request(), status)
        except NotImplementedError as error:
            raise BackendError(str(error)) from None
        except CompileError as error:
            raise BackendError(str(error)) from None
        self.controller, self.parts = controller, parts
        self.engine = Engine(library, parts.ints, functions, parts.values.array())
        self._at = {name: self._offset(k) for k, name in enumerate(DIGITAL_PARTS)}
        self.memory = np.zeros(self._offset(len(DIGITAL_PARTS)))
        n, p = parts.nv, parts.p
        prior = parts.law.prior
        start = self._at["prior"]
        self._prior_pending = prior is None and any(name == "leakage" for name, _ in parts.law.mods)
        if prior is not None:
            self.memory[start : start + p] = prior
        elif self._prior_pending:
            self.memory[4] = 1.0  # the leakage's prior: the first step's estimate
        self.engine.point_prior_at(self.memory[start:])
        self._q, self._qdot, self._tau = np.zeros(parts.nq), np.zeros(n), np.zeros(n)
        self._filtered = sampling.velocity_filter is not None
        step = library.pinadapt_digital_step
        step.restype = ctypes.c_int
        P = ctypes.c_void_p
        step.argtypes = [P, ctypes.c_double, P, P, P, P]
        self._step = step
        self._ctx = ctypes.addressof(self.engine.ctx)
        self._pointers = (self.memory.ctypes.data, self._q.ctypes.data, self._qdot.ctypes.data)
        self._tau_pointer = self._tau.ctypes.data
        reset = library.pinadapt_digital_reset
        reset.argtypes = [P, P, P]
        self._reset = reset
        self.reset(theta_hat0)

    def _offset(self, which: int) -> int:
        at = self.engine.library.pinadapt_digital_at
        at.restype = ctypes.c_longlong
        at.argtypes = [ctypes.c_void_p, ctypes.c_int]
        return int(at(ctypes.byref(self.engine.ctx), which))

    def reset(self, theta_hat0: FloatArray) -> None:
        """Back to the start at ``theta_hat0`` (clipped by the caller)."""
        theta = np.ascontiguousarray(theta_hat0, dtype=float)
        self._reset(self._ctx, self.memory.ctypes.data, theta.ctypes.data)

    def step(self, t: float, q: FloatArray, qdot: FloatArray | None) -> FloatArray:
        """One control period in C: the torque to apply (a new array).

        Raises:
            InertiaError: bregman, the first estimate not physically consistent.
            PinadaptError: The step failed.
        """
        memory, q_pointer, qdot_pointer = self._pointers
        self._q[:] = q
        if qdot is not None:
            self._qdot[:] = qdot
        code = self._step(
            self._ctx, t, memory, q_pointer, None if qdot is None else qdot_pointer,
            self._tau_pointer,
        )  # fmt: skip
        if code:
            self._fail(code)
        if self._prior_pending and self.memory[4] == 0.0:
            self._prior_pending = False
            _set_prior(self.controller.law, self.part("prior").copy())
        return self._tau.copy()

    def _fail(self, code: int) -> None:
        from ..exceptions import PinadaptError

        if code == -4:  # PA_E_INERTIA: the law names the body
            self.controller.law.check_prior(self.part("theta"))
        raise PinadaptError(f"the compiled controller step failed (code {code})")

    def part(self, name: str) -> FloatArray:
        """A view of part ``name`` of the controller's memory (:data:`DIGITAL_PARTS`)."""
        k = DIGITAL_PARTS.index(name)
        start = self._at[name]
        end = self._at[DIGITAL_PARTS[k + 1]] if k + 1 < len(DIGITAL_PARTS) else self.memory.size
        return self.memory[start:end]

    @property
    def flags(self) -> FloatArray:
        """Has law state, has previous reading, has applied, has sample applied, prior pending."""
        return self.memory[:8]


def _set_prior(law: Any, prior: FloatArray) -> None:
    """Set the (first unset) leakage prior of ``law`` to :math:`\\hat\\theta(0)`.

    As its Python form sets it at the first state.
    """
    while law is not None:
        if type(law).__name__ == "Leakage" and getattr(law, "prior", 0) is None:
            law.prior = prior
            return
        law = law.__dict__.get("law")
