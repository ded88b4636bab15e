r"""The deployable controller: Slotine–Li at a fixed control rate, on measured positions.

:class:`DigitalController` is what a hardware loop calls once per control period :math:`h`:
``tau = controller.step(t, q_measured)``. It owns everything that has memory — the velocity
filter (:class:`~pinadapt.control.velocity.VelocityFilter`), the estimate
:math:`\hat\theta_k`, the law's internal state :math:`z_k` and, with a computation delay, the
torque computed one period earlier — and :func:`~pinadapt.simulation.loop.simulate` runs this very
object in its sampled mode, so what is simulated is what is deployed.

At sample :math:`k` (time :math:`t_k = t_0 + k h`):

1. :math:`\hat{\dot q}_k` from the filter (or a measured velocity given to :meth:`step`);
2. :math:`\tau_k = \mathrm{sat}(Y_k \hat\theta_k - K_D s_k)` (:class:`~pinadapt.SlotineLi`);
3. the estimate advances over the period with the law's inputs held (zero-order hold):

   - ``"euler"`` (default; the forward-Euler update of a sampled adaptive law):
     :math:`\hat\theta_{k+1} = \hat\theta_k + h\,\mathrm{Proj}(f(Y_k, s_k, \hat\theta_k, z_k))`
     — for the gradient law :math:`\hat\theta_{k+1} = \hat\theta_k - h \Gamma Y_k^T s_k`;
     the law's :meth:`~pinadapt.control.adaptation.base.AdaptationLaw.period_step` takes the
     step (composite least squares with the gain after it, the recursive least-squares form);
   - ``"rk4"``: classical RK4 of :math:`\dot{\hat\theta} = \mathrm{Proj}(f(Y_k, s_k,
     \hat\theta, z))`, :math:`\dot z = \dots` over :math:`[t_k, t_k + h]` (equal to Euler for
     the gradient law, whose rate does not depend on :math:`\hat\theta`; differs for laws
     with internal state such as composite least squares);

   then :math:`\hat\theta_{k+1}` is clipped to the box and the law's constraint restored;
4. without delay :math:`\tau_k` is applied over :math:`[t_k, t_{k+1})`; with ``delay`` the
   arm receives :math:`\tau_{k-1}` (:math:`\tau_{-1} = 0`), as when the computation takes a
   whole period, and the law is handed that applied torque.

The effective discrete gain is :math:`h\Gamma`: for a fixed :math:`h`, large :math:`\Gamma`
makes the update overshoot and the loop diverge although the continuous-time
:math:`\dot V \le 0` (G. C. Goodwin and K. S. Sin, *Adaptive Filtering, Prediction and
Control*, 1984, ch. 3, on the step size of discrete gradient updates;
``examples/discrete_gain.py`` shows it).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._validation import FloatArray, as_positive_float, as_vector
from ..exceptions import DimensionError, InvalidValueError, UnknownNameError
from .adaptation.base import NO_STATE
from .controller import ControlOutput, SlotineLi
from .trajectory import Trajectory
from .velocity import VelocityFilter

#: Discrete-time updates of the estimate.
UPDATES = ("euler", "rk4")


@dataclass(frozen=True)
class Sampling:
    """How the controller is sampled.

    Attributes:
        rate: Control rate [Hz], > 0.
        update: ``"euler"`` (default) or ``"rk4"`` (see the module docs).
        delay: Apply each torque one period late.
        velocity_filter: Cut-off [Hz] of the filtered differentiator, or ``None`` for a
            measured (ideal) velocity.
        filter_order: 1 or 2.
    """

    rate: float
    update: str = "euler"
    delay: bool = False
    velocity_filter: float | None = None
    filter_order: int = 2

    def __post_init__(self) -> None:
        as_positive_float("control rate", self.rate)
        if self.update not in UPDATES:
            raise InvalidValueError(
                "discrete update", f"must be one of {', '.join(UPDATES)}, got {self.update!r}"
            )
        if not isinstance(self.delay, bool):
            raise InvalidValueError("delay", f"must be true or false, got {self.delay!r}")
        if self.velocity_filter is not None:  # checks cut-off against Nyquist and the order
            VelocityFilter(self.velocity_filter, self.period, order=self.filter_order)

    @property
    def period(self) -> float:
        """Control period :math:`h = 1/\\text{rate}` [s]."""
        return 1.0 / float(self.rate)

    def settings(self) -> dict[str, Any]:
        """JSON-ready settings (for summaries)."""
        return {
            "control_rate": float(self.rate),
            "control_period": self.period,
            "discrete_update": self.update,
            "delay": self.delay,
            "velocity_filter_hz": self.velocity_filter,
            "velocity_filter_order": self.filter_order if self.velocity_filter else None,
        }


#: The backends of :class:`DigitalController`.
BACKENDS = ("python", "compiled", "auto")


class DigitalController:
    """Slotine–Li as a stateful sampled-data controller: ``step(t, q_measured) -> tau``.

    With ``backend="compiled"`` each step runs generated C (:mod:`pinadapt.control.compiled`:
    the code the compiled sampled loop runs and ``pinadapt export`` writes), with the same
    results as the Python step to round-off; its state (``theta_hat``, ``law_state``,
    ``velocity``, ``command``, ``applied``, ``sample_state``, ``sample_applied``) is read from
    the C memory, and ``last`` is ``None``.

    Args:
        controller: The controller (gains, law, box, torque limits).
        trajectory: The desired motion.
        theta_hat0: Initial estimate (clipped into the box).
        sampling: Rate, update, delay and velocity filter.
        backend: ``"python"`` (default), ``"compiled"`` (needs casadi and a C compiler; the
            first use compiles, cached), or ``"auto"``: compiled where it covers the
            controller, else Python (:attr:`backend_reason` says why).

    Raises:
        InvalidValueError: Bad sampling settings (see :class:`Sampling`).
        DimensionError: ``theta_hat0`` of the wrong size.
        UnknownNameError: An unknown backend.
        BackendError: ``backend="compiled"`` where it is not available (the message says why).
    """

    def __init__(
        self,
        controller: SlotineLi,
        trajectory: Trajectory,
        *,
        theta_hat0: ArrayLike,
        sampling: Sampling,
        backend: str = "python",
    ) -> None:
        if backend not in BACKENDS:
            raise UnknownNameError("backend", backend, BACKENDS)
        self.controller = controller
        self.trajectory = trajectory
        self.sampling = sampling
        self.period = sampling.period
        controller.law.check_period(self.period)
        self._theta0 = controller.clip(as_vector("theta_hat0", theta_hat0, controller.n_params))
        self.filter: VelocityFilter | None = None
        if sampling.velocity_filter is not None:
            robot = getattr(controller.parameterization, "robot", None)
            difference = robot.difference if robot is not None and robot.nq != robot.nv else None
            self.filter = VelocityFilter(
                sampling.velocity_filter,
                self.period,
                order=sampling.filter_order,
                difference=difference,
            )
        #: Why an ``"auto"`` controller runs Python (``None``: it runs compiled, or was asked to).
        self.backend_reason: str | None = None
        self._compiled: Any = None
        if backend != "python":
            self._compiled = self._compile(backend)
        self.backend = "python" if self._compiled is None else "compiled"
        self.reset()

    def _compile(self, backend: str) -> Any:
        """The compiled step, or ``None`` (``auto`` where it is not available)."""
        from ..exceptions import BackendError
        from .compiled import CompiledDigital

        try:
            return CompiledDigital(self.controller, self.trajectory, self.sampling, self._theta0)
        except BackendError as error:
            if backend == "compiled":
                raise
            self.backend_reason = str(error).removeprefix("the compiled backend is not available: ")
            return None

    def __getattr__(self, name: str) -> Any:  # the compiled controller's state, from C
        compiled = self.__dict__.get("_compiled")
        if compiled is None or name not in _COMPILED_STATE:
            raise AttributeError(name)
        return _COMPILED_STATE[name](self, compiled)

    def reset(self, theta_hat0: ArrayLike | None = None) -> None:
        """Back to the start: initial estimate, filters at rest, no torque computed yet."""
        if theta_hat0 is not None:
            p = self.controller.n_params
            self._theta0 = self.controller.clip(as_vector("theta_hat0", theta_hat0, p))
        if self.filter is not None:
            self.filter.reset()
        if self._compiled is not None:
            self._compiled.reset(self._theta0)
            return
        self.theta_hat: FloatArray = self._theta0.copy()
        self.law_state: FloatArray | None = None  # set from the first reading
        self.velocity: FloatArray = np.zeros(0)
        self.command: FloatArray = np.zeros(0)
        self.applied: FloatArray = np.zeros(0)
        self.last: ControlOutput | None = None
        #: The law state and the applied torque the last step used (``None``: no delay).
        self.sample_state: FloatArray = NO_STATE
        self.sample_applied: FloatArray | None = None

    def step(
        self, t: float, q_measured: FloatArray, qdot_measured: FloatArray | None = None
    ) -> Any:
        """One control period: the torque to apply from ``t`` for one period [N·m, N].

        Args:
            t: Time of the reading [s].
            q_measured: Measured configuration (size ``nq``).
            qdot_measured: Measured velocity; only without a velocity filter (then needed).

        Raises:
            InvalidValueError: A velocity is missing (no filter) or given as well as a filter.
        """
        if (self.filter is None) == (qdot_measured is None):
            self._velocity_error(qdot_measured)
        compiled = self._compiled
        if compiled is not None:
            if np.shape(q_measured) != compiled._q.shape:
                raise DimensionError("q_measured", compiled._q.shape, np.shape(q_measured))
            return compiled.step(t, q_measured, qdot_measured)
        controller = self.controller
        if self.filter is not None:
            v = self.filter(q_measured)
        else:
            assert qdot_measured is not None  # checked above
            v = qdot_measured
        theta, state = self.theta_hat, self.law_state
        if state is None:
            state = controller.initial_state(theta, q_measured, v)
        delay = self.sampling.delay
        if delay and self.applied.size == 0:
            self.applied = np.zeros(v.shape[0])
        applied_now = self.applied if delay else None
        out = controller(q_measured, v, self.trajectory(t), theta, state, t, applied_now)
        self.sample_state, self.sample_applied = state, applied_now
        h = self.period
        if self.sampling.update == "euler" or out.law_input is None:
            theta_next, state_next = controller.law.period_step(
                theta, state, out.theta_hat_dot, out.law_state_dot, h
            )
        else:
            theta_next, state_next = self._rk4(out, theta, state, h)
        if controller.bounded:  # in place (np.clip costs more on this hot path)
            np.maximum(theta_next, controller.lower, out=theta_next)
            np.minimum(theta_next, controller.upper, out=theta_next)
        if state_next.size:
            state_next = controller.law.constrain(theta_next, state_next)
        self.theta_hat, self.law_state = theta_next, state_next
        self.velocity, self.command, self.last = v, out.tau, out
        if delay:
            applied, self.applied = self.applied, out.tau
            return applied
        self.applied = out.tau
        return out.tau

    def _velocity_error(self, qdot_measured: FloatArray | None) -> None:
        """Raise: a velocity given with a filter, or missing without one."""
        if qdot_measured is not None:
            raise InvalidValueError(
                "qdot_measured", "is not used: this controller filters the measured q"
            )
        raise InvalidValueError(
            "qdot_measured", "is needed without a velocity filter (Sampling.velocity_filter)"
        )

    def _rk4(
        self, out: ControlOutput, theta: FloatArray, state: FloatArray, h: float
    ) -> tuple[FloatArray, FloatArray]:
        """RK4 of the law over one period with its inputs held."""
        rates, inputs = self.controller.law_rates, out.law_input
        k1 = (out.theta_hat_dot, out.law_state_dot)
        k2 = rates(inputs, theta + 0.5 * h * k1[0], _moved(state, 0.5 * h, k1[1]))  # type: ignore[arg-type]
        k3 = rates(inputs, theta + 0.5 * h * k2[0], _moved(state, 0.5 * h, k2[1]))  # type: ignore[arg-type]
        k4 = rates(inputs, theta + h * k3[0], _moved(state, h, k3[1]))  # type: ignore[arg-type]
        theta_next = theta + (h / 6.0) * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
        state_next = _moved(state, h / 6.0, k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
        return theta_next, state_next

    def settings(self) -> dict[str, Any]:
        """The sampling settings (for summaries)."""
        return self.sampling.settings()


def _moved(state: FloatArray, h: float, rate: FloatArray) -> FloatArray:
    return state + h * rate if state.size else NO_STATE


def _law_state(digital: DigitalController, compiled: Any) -> FloatArray | None:
    return compiled.part("z").copy() if compiled.flags[0] else None


def _applied(digital: DigitalController, compiled: Any) -> FloatArray:
    started = compiled.flags[5] or compiled.flags[2]
    return compiled.part("applied").copy() if started else np.zeros(0)


def _sample_applied(digital: DigitalController, compiled: Any) -> FloatArray | None:
    return compiled.part("sample_applied").copy() if compiled.flags[3] else None


def _started(name: str) -> Any:
    def read(digital: DigitalController, compiled: Any) -> FloatArray:
        return compiled.part(name).copy() if compiled.flags[5] else np.zeros(0)

    return read


#: How each attribute of the Python step reads from the compiled controller's memory.
_COMPILED_STATE: dict[str, Any] = {
    "theta_hat": lambda digital, compiled: compiled.part("theta").copy(),
    "law_state": _law_state,
    "velocity": _started("velocity"),
    "command": _started("command"),
    "applied": _applied,
    "sample_state": lambda d, c: c.part("sample_state").copy() if c.flags[5] else NO_STATE,
    "sample_applied": _sample_applied,
    "last": lambda digital, compiled: None,
}
