"""The deployable controller's step in C (``DigitalController(backend="compiled")``)."""

from __future__ import annotations

import ctypes
from collections.abc import Callable
from typing import Any

import numpy as np

from ..._validation import FloatArray
from .engine import Engine, engine_request, load_parts
from .forms import DIGITAL_PARTS, controller_parts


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
        from ...codegen import CompileError
        from ...exceptions import BackendError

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
        from ...exceptions import PinadaptError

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
