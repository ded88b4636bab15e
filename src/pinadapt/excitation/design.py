r"""Exciting trajectories: Fourier coefficients that minimise the regressor's condition number.

Following Swevers, Ganseman, Tükel, De Schutter & Van Brussel (1997, IEEE T-RA 13(5)), each
joint moves along a finite Fourier series (:class:`~pinadapt.control.fourier.FourierTrajectory`)
and the coefficients minimise the condition number of the base regressor stacked along
one period, here the scale-aware one of :mod:`pinadapt.excitation.diagnostics` (so that kg, kg·m
and kg·m² parameters count alike), subject to

- starting and ending (every period) at rest: :math:`\sum_k k a_{ik} = 0`,
  :math:`\sum_k k^2 b_{ik} = 0`, eliminated exactly (:math:`a_{i1}, b_{i1}` follow from the
  others),
- position limits: the URDF's, less a margin of 5 % of the range at each end, and never farther
  than ``max_excursion`` from the middle of the range (a guard for ±2π joints),
- velocity limits: ``velocity_scale`` times the URDF's, and at most ``max_velocity``,
- optionally acceleration limits ``max_acceleration``.

The limits are linear in the coefficients, so they are linear constraints of scipy's SLSQP
(imposed at 12 samples per period of the highest harmonic); the finished trajectory is then
checked on a dense grid and, where a sample crosses a limit, that joint's oscillation is shrunk
until none does. Everything is seeded: the same arguments give the same trajectory.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._validation import FloatArray, as_positive_float
from ..control.fourier import FourierTrajectory
from ..control.information import parameter_scales, sample_weights
from ..control.parameterization import BaseParameterization
from ..exceptions import InvalidValueError, NotExcitingError, PinadaptWarning
from ..model.robot import Robot

#: Fraction of each joint's range kept free at either end.
POSITION_MARGIN = 0.05
#: Samples per period of the highest harmonic, for the objective and for the constraints.
_OBJECTIVE_SAMPLES, _CONSTRAINT_SAMPLES = 8, 12
#: Samples per period of the highest harmonic in the final limit check: between samples a
#: peak can exceed the sampled maximum by at most (2π/1000)²/2 = 2e-5 of it, below the
#: 1e-4 the repair keeps free.
_CHECK_SAMPLES = 1000
_CHECK_MARGIN = 1e-4
#: Relative eigenvalue below which a direction counts as not excited at all (rank).
_RANK_TOLERANCE = 1e-15
#: Optimisation rounds (the torque references are refreshed between them).
_ROUNDS = 3


class ExcitationWarning(PinadaptWarning):
    """The optimiser stopped before converging: the trajectory is the best feasible one found."""


# The design's knobs, one keyword each as ``pinadapt excite`` has one flag each.
def excite(
    robot: Robot,
    *,
    duration: float = 10.0,
    harmonics: int = 5,
    base_frequency: float | None = None,
    seed: int = 0,
    velocity_scale: float = 0.5,
    max_velocity: float = 1.5,
    max_acceleration: ArrayLike | None = None,
    max_excursion: float = 1.2,
    max_iterations: int = 100,
    parameterization: BaseParameterization | None = None,
) -> FourierTrajectory:
    """Design an exciting trajectory for ``robot`` (method in the module docstring).

    Args:
        robot: The arm (its nominal inertias set the parameters' scales).
        duration: Length of the motion [s]; a whole number of periods.
        harmonics: :math:`K`, at least 2 (one harmonic cannot start and end at rest).
        base_frequency: :math:`\\omega_f` [rad/s]; default one period over ``duration``.
        seed: Seed of the optimiser's starting point.
        velocity_scale: Fraction of the URDF's velocity limits the motion may use.
        max_velocity: Cap on every joint's speed [rad/s, m/s].
        max_acceleration: Optional acceleration limits [rad/s², m/s²] (scalar or per joint).
        max_excursion: Largest distance from the middle of a joint's range [rad, m].
        max_iterations: SLSQP iterations (bounds the run time).
        parameterization: The base regressor, if already built.

    Returns:
        The trajectory; ``trajectory.design`` records the settings, the condition number, and
        ``converged`` (false, with the optimiser's message, when it stopped early: the
        trajectory is then the best feasible one found, and an :class:`ExcitationWarning`
        says so).

    Raises:
        InvalidValueError: Bad settings, or limits that leave a joint no room to move.
        NotExcitingError: Too few harmonics for the number of base parameters.
    """
    span, w = _checked(duration, harmonics, base_frequency, max_iterations)
    param = parameterization if parameterization is not None else BaseParameterization(robot)
    bounds = _Limits(robot, velocity_scale, max_velocity, max_acceleration, max_excursion)
    layout = _Layout(robot.nv, harmonics, w)
    period = 2.0 * np.pi / w
    fast = _Objective(robot, param, layout, period, _OBJECTIVE_SAMPLES * harmonics)
    constraint = bounds.linear_constraint(layout, period, _CONSTRAINT_SAMPLES * harmonics)
    rng = np.random.default_rng(seed)
    x0 = layout.pack(bounds.centre, rng.standard_normal((robot.nv, 2 * (harmonics - 1))))
    x0 = bounds.repair(layout, x0, fraction=0.5)
    x, iterations, result = _optimise(fast, bounds, layout, constraint, x0, max_iterations)
    fast.refresh()
    candidates = [x, x0]
    costs = [fast(c) for c in candidates]
    best = candidates[int(np.argmin(costs))]
    condition = float(np.exp(min(costs)))
    if not np.isfinite(condition) or fast.rank(best) < len(param.names):
        raise NotExcitingError(
            f"{harmonics} harmonics excite only {fast.rank(best)} of the {len(param.names)} "
            "base parameters; use more harmonics"
        )
    converged = bool(result.success)
    offset, a, b = layout.unpack(best)
    design: dict[str, Any] = {
        "robot": robot.name,
        "joint_names": list(robot.joint_names),
        "duration": span,
        "harmonics": int(harmonics),
        "seed": int(seed),
        "condition_number": condition,
        "converged": converged,
        "message": str(result.message),
        "iterations": iterations,
        "velocity_limits": bounds.velocity.tolist(),
    }
    if not converged:
        warnings.warn(
            f"the optimiser did not converge ({result.message}); using the best feasible "
            f"trajectory found (condition number {condition:.4g}); more --iterations may help",
            ExcitationWarning,
            stacklevel=2,
        )
    return FourierTrajectory(offset, a, b, w, design=design)


def _checked(
    duration: float, harmonics: int, base_frequency: float | None, max_iterations: int
) -> tuple[float, float]:
    """The duration [s] and base frequency [rad/s], with the settings checked."""
    span = as_positive_float("duration", duration)
    if isinstance(harmonics, bool) or not isinstance(harmonics, (int, np.integer)):
        raise InvalidValueError("harmonics", f"must be a whole number, got {harmonics!r}")
    if harmonics < 2:
        raise NotExcitingError(
            f"{harmonics} harmonic(s) cannot start and end at rest and still move; use at least 2"
        )
    if isinstance(max_iterations, bool) or not isinstance(max_iterations, (int, np.integer)):
        raise InvalidValueError("max_iterations", f"must be a whole number, got {max_iterations!r}")
    if max_iterations < 1:
        raise InvalidValueError("max_iterations", f"must be >= 1, got {max_iterations}")
    w = (
        2.0 * np.pi / span
        if base_frequency is None
        else as_positive_float("base_frequency", base_frequency)
    )
    periods = span * w / (2.0 * np.pi)
    if abs(periods - round(periods)) > 1e-6 or round(periods) < 1:
        raise InvalidValueError(
            "base_frequency",
            f"must give a whole number of periods in {span:g} s (got {periods:.4g}); "
            f"use 2π·n/{span:g} rad/s, e.g. {2 * np.pi / span:.6g}",
        )
    return span, w


def _optimise(
    fast: Any, bounds: Any, layout: Any, constraint: Any, x0: FloatArray, max_iterations: int
) -> tuple[FloatArray, int, Any]:
    """SLSQP in rounds: the best point, the iterations it took and the last result.

    The torque references :math:`P` follow the motion; they are held fixed within a round (so
    the gradient is exact) and refreshed between rounds.
    """
    import scipy.optimize

    x, iterations, result = x0, 0, None
    for _ in range(_ROUNDS):
        fast.refresh()
        start = fast(x)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # singular early iterates
            result = scipy.optimize.minimize(
                fast,
                x,
                jac=fast.gradient,
                method="SLSQP",
                constraints=[constraint],
                options={"maxiter": int(max_iterations), "ftol": 1e-4},
            )
        iterations += int(result.nit)
        x = bounds.repair(layout, np.asarray(result.x, float))
        if not result.success or start - fast(x) < 1e-3:
            break
    assert result is not None
    return x, iterations, result


class _Layout:
    """The free variables: per joint the offset, then a_2..a_K and b_2..b_K."""

    def __init__(self, nv: int, harmonics: int, w: float) -> None:
        self.nv, self.K, self.w = nv, harmonics, w
        k = np.arange(2, harmonics + 1, dtype=float)
        self._k, self._k2 = k, k**2

    def pack(self, offset: FloatArray, free: FloatArray) -> FloatArray:
        return np.concatenate([offset, free.ravel()])

    def unpack(self, x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        offset = x[: self.nv]
        free = x[self.nv :].reshape(self.nv, 2 * (self.K - 1))
        a_rest, b_rest = free[:, : self.K - 1], free[:, self.K - 1 :]
        a = np.column_stack([-(a_rest @ self._k), a_rest])
        b = np.column_stack([-(b_rest @ self._k2), b_rest])
        return offset, a, b

    def basis(self, times: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Matrices :math:`B_0, B_1, B_2` (``samples x (2K-2)``) with q_i - o_i = B_0 x_i etc."""
        k = np.arange(1, self.K + 1, dtype=float)
        arg = np.outer(times, k * self.w)
        s, c = np.sin(arg), np.cos(arg)
        kw = k * self.w
        # Columns for a_2..a_K (with a_1 = -Σ k a_k) and b_2..b_K (b_1 = -Σ k² b_k).
        q_a = s[:, 1:] - s[:, :1] * self._k
        q_b = c[:, 1:] - c[:, :1] * self._k2
        v_a = (c * kw)[:, 1:] - (c * kw)[:, :1] * self._k
        v_b = -(s * kw)[:, 1:] + (s * kw)[:, :1] * self._k2
        a_a = -(s * kw**2)[:, 1:] + (s * kw**2)[:, :1] * self._k
        a_b = -(c * kw**2)[:, 1:] + (c * kw**2)[:, :1] * self._k2
        return np.hstack([q_a, q_b]), np.hstack([v_a, v_b]), np.hstack([a_a, a_b])

    def motion(self, x: FloatArray, times: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        B0, B1, B2 = self.basis(times)
        free = x[self.nv :].reshape(self.nv, -1)
        return x[: self.nv] + B0 @ free.T, B1 @ free.T, B2 @ free.T


class _Limits:
    """Position, velocity and acceleration limits per joint, and the repair that meets them."""

    def __init__(
        self,
        robot: Robot,
        velocity_scale: float,
        max_velocity: float,
        max_acceleration: ArrayLike | None,
        max_excursion: float,
    ) -> None:
        scale = as_positive_float("velocity_scale", velocity_scale)
        cap = as_positive_float("max_velocity", max_velocity)
        reach = as_positive_float("max_excursion", max_excursion)
        n = robot.nv
        self.lower, self.upper, self.centre = np.zeros(n), np.zeros(n), np.zeros(n)
        self.velocity = np.full(n, cap)
        urdf_velocity = np.asarray(robot.model.velocityLimit, dtype=float)
        for joint in robot.joints:
            i = joint.idx_v
            lo, hi = joint.lower, joint.upper
            if np.isfinite(lo) and np.isfinite(hi):
                if hi - lo <= 0:
                    raise InvalidValueError(f"joint '{joint.name}'", "has an empty position range")
                margin = POSITION_MARGIN * (hi - lo)
                self.centre[i] = 0.5 * (lo + hi)
                lo, hi = lo + margin, hi - margin
            self.lower[i] = max(lo, self.centre[i] - reach)
            self.upper[i] = min(hi, self.centre[i] + reach)
            limit = float(urdf_velocity[i])
            if not limit > 0:
                raise InvalidValueError(
                    f"joint '{joint.name}'",
                    f"has velocity limit {limit:g} in the URDF: it cannot move; fix the "
                    "<limit velocity=...> of the URDF",
                )
            if np.isfinite(limit) and limit < 1e10:
                self.velocity[i] = min(cap, scale * limit)
        self.acceleration = np.full(n, np.inf)
        if max_acceleration is not None:
            acc = np.broadcast_to(np.asarray(max_acceleration, dtype=float), (n,)).copy()
            if not np.all(acc > 0):
                raise InvalidValueError("max_acceleration", "must be > 0 for every joint")
            self.acceleration = acc

    def linear_constraint(self, layout: _Layout, period: float, samples: int) -> Any:
        """Lb <= A x <= ub at ``samples`` times of one period (positions, velocities, accel.)."""
        import scipy.optimize
        import scipy.sparse

        times = np.linspace(0.0, period, samples, endpoint=False)
        B0, B1, B2 = layout.basis(times)
        n, m = layout.nv, samples
        blocks, lows, highs = [], [], []
        eye = scipy.sparse.eye(n, format="csr")
        ones = np.ones((m, 1))
        # position: o_i + B0 x_i in [lower_i, upper_i]
        blocks.append(
            scipy.sparse.hstack([scipy.sparse.kron(eye, ones), scipy.sparse.kron(eye, B0)])
        )
        lows.append(np.repeat(self.lower, m))
        highs.append(np.repeat(self.upper, m))
        zero = scipy.sparse.csr_matrix((n * m, n))
        for basis, limit in ((B1, self.velocity), (B2, self.acceleration)):
            if np.all(np.isinf(limit)):
                continue
            blocks.append(scipy.sparse.hstack([zero, scipy.sparse.kron(eye, basis)]))
            lows.append(np.repeat(-limit, m))
            highs.append(np.repeat(limit, m))
        A = scipy.sparse.vstack(blocks).toarray()
        return scipy.optimize.LinearConstraint(A, np.concatenate(lows), np.concatenate(highs))

    def repair(self, layout: _Layout, x: FloatArray, *, fraction: float = 1.0) -> FloatArray:
        """Clip the offsets into range; shrink each joint's swing to meet every limit.

        The limits are checked on a dense grid, to ``fraction`` of them.
        """
        x = np.array(x, dtype=float)
        n = layout.nv
        x[:n] = np.clip(x[:n], self.lower, self.upper)
        times = np.linspace(0.0, 2.0 * np.pi / layout.w, _CHECK_SAMPLES * layout.K, endpoint=False)
        q, v, a = layout.motion(x, times)
        swing = q - x[:n]
        with np.errstate(divide="ignore", invalid="ignore"):
            ratios = np.vstack(
                [
                    np.max(swing, axis=0) / (self.upper - x[:n]),
                    np.max(-swing, axis=0) / (x[:n] - self.lower),
                    np.max(np.abs(v), axis=0) / self.velocity,
                    np.max(np.abs(a), axis=0) / self.acceleration,
                ]
            )
        ratios = np.nan_to_num(ratios, nan=0.0, posinf=np.inf)
        worst = np.max(ratios, axis=0) / (fraction * (1.0 - _CHECK_MARGIN))
        shrink = np.where(worst > 1.0, 1.0 / worst, 1.0)
        free = x[n:].reshape(n, -1) * shrink[:, None]
        x[n:] = free.ravel()
        return x


class _Objective:
    r""":math:`\tfrac12 \log(\lambda_{max}/\lambda_{min})` of :math:`\bar W`, and its gradient.

    The joints' torque references :math:`\bar\tau_i` are those of the starting point (fixed,
    so that the gradient is exact). The gradient is analytic:
    :math:`\partial(u^T \bar W u) = 2\sum_k w_k \tau_k^T P\, \partial\tau_k` with
    :math:`\tau_k = Y_b(q_k, \dot q_k, \ddot q_k) S u` the torques of the parameters
    :math:`S u`, whose derivatives in :math:`q, \dot q, \ddot q` are Pinocchio's RNEA
    derivatives (Carpentier & Mansard 2018) on a copy of the model carrying those parameters.
    Parameters with a non-positive mass cannot be a Pinocchio inertia, so the copy carries
    :math:`\pi + c\,\pi_0` (:math:`\pi_0` the nominal ones, :math:`c` large enough for
    positive masses) and :math:`c` times the nominal model's derivatives are subtracted.
    """

    def __init__(
        self,
        robot: Robot,
        param: BaseParameterization,
        layout: _Layout,
        period: float,
        samples: int,
    ) -> None:
        import pinocchio as pin

        self._pin = pin
        self.robot, self.layout = robot, layout
        self.model, self.data = robot.model, robot.model.createData()
        self.columns = np.asarray(param.base.independent, dtype=np.intp)
        self.theta0 = param.true_parameters(robot)
        self.scales = parameter_scales(robot, self.theta0, param.names)
        self.times = np.linspace(0.0, period, samples, endpoint=False)
        self.weights = sample_weights(np.append(self.times, period))[:-1]
        self.weights[0] *= 2.0  # periodic: the first sample stands for the last too
        self.basis = layout.basis(self.times)
        self.reference: FloatArray | None = None
        self._shifted = pin.Model(self.model)
        self._shifted_data = self._shifted.createData()
        self._nominal = np.concatenate(
            [self.model.inertias[j].toDynamicParameters() for j in range(1, self.model.njoints)]
        )
        self._cache: tuple[bytes, Any] | None = None

    def refresh(self) -> None:
        """Take the torque references from the next point evaluated."""
        self.reference, self._cache = None, None

    def _motion(self, x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        n = self.robot.nv
        free = x[n:].reshape(n, -1).T
        return x[:n] + self.basis[0] @ free, self.basis[1] @ free, self.basis[2] @ free

    def _evaluate(self, x: FloatArray) -> Any:
        key = x.tobytes()
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1]
        q, v, a = self._motion(x)
        n, m = self.robot.nv, self.times.size
        configs = [self.robot.configuration(q[k]) for k in range(m)]
        stack = np.empty((m, n, self.columns.size))
        for k in range(m):
            Y = self._pin.computeJointTorqueRegressor(self.model, self.data, configs[k], v[k], a[k])
            stack[k] = np.asarray(Y).reshape(n, -1)[:, self.columns]
        if self.reference is None:
            mean_square = self.weights @ (stack @ self.theta0) ** 2
            top = float(np.max(mean_square))
            self.reference = np.maximum(mean_square, 1e-4 * top) if top > 0 else np.ones(n)
        rows = stack * (
            np.sqrt(self.weights)[:, None, None] / np.sqrt(self.reference)[None, :, None]
        )
        rows = rows.reshape(-1, self.columns.size) * self.scales[None, :]
        values, vectors = np.linalg.eigh(rows.T @ rows)
        result = (values, vectors, stack, configs, v, a)
        self._cache = (key, result)
        return result

    def normalized(self, x: FloatArray) -> FloatArray:
        values, vectors, *_ = self._evaluate(x)
        return (vectors * values) @ vectors.T

    def __call__(self, x: FloatArray) -> float:
        values = self._evaluate(x)[0]
        low, high = float(values[0]), float(values[-1])
        if not low > 0:
            return 0.5 * float(np.log(high / 1e-300)) if high > 0 else 700.0
        return 0.5 * float(np.log(high / low))

    def gradient(self, x: FloatArray) -> FloatArray:
        values, vectors, stack, configs, v, a = self._evaluate(x)
        low, high = float(values[0]), float(values[-1])
        if not (low > 0 and high > 0):
            return np.zeros_like(x)
        assert self.reference is not None
        return 0.5 * (
            self._eigen_gradient(vectors[:, -1], stack, configs, v, a) / high
            - self._eigen_gradient(vectors[:, 0], stack, configs, v, a) / low
        )

    def _eigen_gradient(
        self,
        u: FloatArray,
        stack: FloatArray,
        configs: list[FloatArray],
        v: FloatArray,
        a: FloatArray,
    ) -> FloatArray:
        """Gradient of :math:`u^T \bar W u` (fixed u) in the free variables."""
        pin = self._pin
        assert self.reference is not None
        n, m = self.robot.nv, self.times.size
        theta = self.scales * u
        pi = np.zeros(self._nominal.size)
        pi[self.columns] = theta
        masses, nominal_masses = pi[0::10], self._nominal[0::10]
        shift = float(np.max(np.maximum(0.0, -masses + 1e-3 * nominal_masses) / nominal_masses))
        shift = max(shift, 1.0)
        shifted = pi + shift * self._nominal
        for j in range(1, self.model.njoints):
            self._shifted.inertias[j] = pin.Inertia.FromDynamicParameters(
                shifted[10 * (j - 1) : 10 * j]
            )
        torques = stack @ theta  # m x n
        weighted = (self.weights[:, None] * torques) / self.reference[None, :]
        cq, cv, ca = np.empty((m, n)), np.empty((m, n)), np.empty((m, n))
        for k in range(m):
            dq, dv, da = pin.computeRNEADerivatives(
                self._shifted, self._shifted_data, configs[k], v[k], a[k]
            )
            nq, nv_, na = pin.computeRNEADerivatives(self.model, self.data, configs[k], v[k], a[k])
            Jq, Jv = (
                np.asarray(dq) - shift * np.asarray(nq),
                np.asarray(dv) - shift * np.asarray(nv_),
            )
            Ja = np.asarray(da) - shift * np.asarray(na)
            Ja = np.triu(Ja) + np.triu(Ja, 1).T  # Pinocchio fills the upper triangle of M
            cq[k], cv[k], ca[k] = Jq.T @ weighted[k], Jv.T @ weighted[k], Ja.T @ weighted[k]
        B0, B1, B2 = self.basis
        grad_offset = 2.0 * cq.sum(axis=0)
        grad_free = 2.0 * (cq.T @ B0 + cv.T @ B1 + ca.T @ B2)  # n x (2K-2)
        return np.concatenate([grad_offset, grad_free.ravel()])

    def rank(self, x: FloatArray) -> int:
        values = self._evaluate(x)[0]
        # The base parameters' own rank test is 1e-8 on |R_ii|, i.e. 1e-16 on eigenvalues of W.
        return int(np.sum(values > _RANK_TOLERANCE * max(float(values[-1]), 1e-300)))
