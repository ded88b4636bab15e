"""The Slotine–Li controller: gain checks, control law, projection, clipping, manifold error."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from _chains import assert_relative_close, load_example
from pinadapt import DimensionError, InvalidValueError, Robot, lesson
from pinadapt.control.adaptation import Bregman, Composite, Gradient
from pinadapt.control.controller import ControlOutput, SlotineLi
from pinadapt.control.parameterization import BaseParameterization, StandardParameterization
from pinadapt.control.payload_parameterization import sphere
from pinadapt.control.trajectory import TrajectoryPoint
from pinadapt.lesson.parameterization import LessonParameterization


def _lesson_controller(**overrides: object) -> SlotineLi:
    gains: dict[str, object] = {
        "Lambda": lesson.LAMBDA,
        "K_D": lesson.K_D,
        "Gamma": lesson.GAMMA,
        "lower": lesson.THETA_MIN,
        "upper": lesson.THETA_MAX,
    }
    gains.update(overrides)
    return SlotineLi(LessonParameterization(), **gains)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("name", "value", "error"),
    [
        ("Lambda", [[1.0, 2.0], [2.0, 1.0]], InvalidValueError),  # indefinite
        ("Lambda", [[1.0, 0.5], [0.0, 1.0]], InvalidValueError),  # asymmetric
        ("Lambda", 0.0, InvalidValueError),  # semidefinite
        ("K_D", -1.0, InvalidValueError),
        ("K_D", [1.0, 2.0, 3.0], DimensionError),
        ("K_D", np.eye(3), DimensionError),
        ("K_D", [[1.0, np.nan], [np.nan, 1.0]], InvalidValueError),
        ("Gamma", np.eye(4), DimensionError),
        ("Gamma", [1.0, 1.0, 1.0, 1.0, np.nan], InvalidValueError),
        ("Gamma", [1.0, 1.0, 1.0, 1.0, -1e-3], InvalidValueError),
        ("Gamma", "fast", InvalidValueError),
    ],
)
def test_gains_are_validated(name: str, value: object, error: type[Exception]) -> None:
    """Non-SPD, asymmetric, wrongly sized or non-finite gains are rejected with the gain's name."""
    with pytest.raises(error) as info:
        _lesson_controller(**{name: value})
    assert info.value.name == name  # type: ignore[attr-defined]


def test_gain_forms_accepted() -> None:
    """A scalar, a diagonal vector and a full SPD matrix are all accepted as matrices."""
    full = np.array([[4.0, 1.0], [1.0, 3.0]])
    controller = _lesson_controller(Lambda=5.0, K_D=[20.0, 15.0], Gamma=np.diag([1.0] * 5) * 2)
    np.testing.assert_array_equal(controller.Lambda, 5.0 * np.eye(2))
    np.testing.assert_array_equal(controller.K_D, np.diag([20.0, 15.0]))
    np.testing.assert_array_equal(controller.Gamma, 2.0 * np.eye(5))
    np.testing.assert_allclose(controller.Gamma_inv, 0.5 * np.eye(5))
    controller = _lesson_controller(K_D=full)
    np.testing.assert_array_equal(controller.K_D, full)


@pytest.mark.parametrize(
    ("bounds", "error"),
    [
        ({"lower": np.zeros(4)}, DimensionError),
        ({"upper": [1.0, 2.0]}, DimensionError),
        ({"lower": [0.0, 0.0, np.nan, 0.0, 0.0]}, InvalidValueError),
        ({"upper": [0.0, 0.0, np.nan, 0.0, 0.0]}, InvalidValueError),
        ({"lower": lesson.THETA_MAX, "upper": lesson.THETA_MIN}, InvalidValueError),
    ],
)
def test_bounds_are_validated(bounds: dict[str, object], error: type[Exception]) -> None:
    """Bounds of the wrong size, NaN bounds, or lower > upper are rejected, naming the bound."""
    with pytest.raises(error) as info:
        _lesson_controller(**bounds)
    assert info.value.name == next(iter(bounds))  # type: ignore[attr-defined]


def test_infinite_and_scalar_bounds() -> None:
    """No bounds means ±inf; a scalar bound applies to every parameter; clip is then a no-op."""
    free = SlotineLi(LessonParameterization(), Lambda=1.0, K_D=1.0, Gamma=1.0)
    assert np.all(free.lower == -np.inf)
    assert np.all(free.upper == np.inf)
    theta = np.array([-1e9, 0.0, 1e9, 3.0, -3.0])
    np.testing.assert_array_equal(free.clip(theta), theta)
    half = SlotineLi(LessonParameterization(), Lambda=1.0, K_D=1.0, Gamma=1.0, lower=0.0)
    np.testing.assert_array_equal(half.lower, np.zeros(5))
    np.testing.assert_array_equal(half.clip(theta), [0.0, 0.0, 1e9, 3.0, 0.0])


def test_control_law_matches_the_formulas() -> None:
    """τ = Y θ̂ − K_D s and θ̂' = −Γ Yᵀ s with s = ė + Λ e, for diagonal and full gains."""
    rng = np.random.default_rng(5)
    full_lambda = np.array([[5.0, 1.0], [1.0, 4.0]])
    full_kd = np.array([[20.0, -3.0], [-3.0, 15.0]])
    full_gamma = np.diag([2.0, 1.0, 1.5, 0.05, 0.05]) + 0.01 * np.ones((5, 5))
    for Lambda, K_D, Gamma in (
        (lesson.LAMBDA, lesson.K_D, lesson.GAMMA),
        (full_lambda, full_kd, full_gamma),
    ):
        controller = SlotineLi(LessonParameterization(), Lambda=Lambda, K_D=K_D, Gamma=Gamma)
        q, qdot = rng.normal(size=2), rng.normal(size=2)
        desired = TrajectoryPoint(rng.normal(size=2), rng.normal(size=2), rng.normal(size=2))
        theta = lesson.THETA_HAT_0 + rng.uniform(0.0, 0.1, size=5)
        out = controller(q, qdot, desired, theta)
        assert isinstance(out, ControlOutput)
        e = q - desired.q
        edot = qdot - desired.qdot
        qdot_r = desired.qdot - Lambda @ e
        qddot_r = desired.qddot - Lambda @ edot
        s = qdot - qdot_r
        Y = lesson.regressor(q, qdot, qdot_r, qddot_r)
        np.testing.assert_allclose(out.e, e, atol=1e-15)
        np.testing.assert_allclose(out.edot, edot, atol=1e-15)
        np.testing.assert_allclose(out.s, edot + Lambda @ e, atol=1e-14)
        np.testing.assert_allclose(out.qdot_r, qdot_r, atol=1e-14)
        np.testing.assert_allclose(out.qddot_r, qddot_r, atol=1e-14)
        np.testing.assert_allclose(out.tau, Y @ theta - K_D @ s, rtol=1e-13, atol=1e-12)
        np.testing.assert_allclose(out.theta_hat_dot, -Gamma @ Y.T @ s, rtol=1e-13, atol=1e-12)


def test_the_law_can_take_the_desired_acceleration() -> None:
    """``adaptation_acceleration="desired"``: τ unchanged, θ̂' = −Γ Y(q, q̇, q̇_r, q̈_d)ᵀ s."""
    rng = np.random.default_rng(6)
    q, qdot = rng.normal(size=2), rng.normal(size=2)
    desired = TrajectoryPoint(rng.normal(size=2), rng.normal(size=2), rng.normal(size=2))
    theta = lesson.THETA_HAT_0 + rng.uniform(0.0, 0.1, size=5)
    gains = {"Lambda": lesson.LAMBDA, "K_D": lesson.K_D, "Gamma": lesson.GAMMA}
    reference = SlotineLi(LessonParameterization(), **gains)(q, qdot, desired, theta)
    controller = SlotineLi(LessonParameterization(), **gains, adaptation_acceleration="desired")
    out = controller(q, qdot, desired, theta)
    Y_d = lesson.regressor(q, qdot, out.qdot_r, desired.qddot)
    np.testing.assert_array_equal(out.tau, reference.tau)
    np.testing.assert_allclose(out.theta_hat_dot, -lesson.GAMMA @ Y_d.T @ out.s, rtol=1e-13)
    assert not np.allclose(out.theta_hat_dot, reference.theta_hat_dot)
    with pytest.raises(InvalidValueError, match="did you mean 'desired'"):
        SlotineLi(LessonParameterization(), **gains, adaptation_acceleration="desire")


def test_perfect_tracking_gives_inverse_dynamics() -> None:
    """On the trajectory with θ̂ = θ, τ is the inverse dynamics of q_d and θ̂ does not move."""
    controller = _lesson_controller()
    desired = TrajectoryPoint(*lesson.desired_trajectory(1.3))
    theta = lesson.THETA_NOMINAL
    out = controller(desired.q, desired.qdot, desired, theta)
    q, qd, qdd = desired
    expected = (
        lesson.mass_matrix(q, theta) @ qdd
        + lesson.coriolis_matrix(q, qd, theta) @ qd
        + lesson.gravity_vector(q, theta)
    )
    np.testing.assert_allclose(out.tau, expected, rtol=1e-14, atol=1e-13)
    np.testing.assert_array_equal(out.s, np.zeros(2))
    np.testing.assert_array_equal(out.theta_hat_dot, np.zeros(5))


def test_lesson_initial_torque() -> None:
    """At t = 0 with the lesson's θ̂(0) and q(0) = 0, τ = [29.575, 42.5375] (Problem 4)."""
    controller = _lesson_controller()
    out = controller(
        np.zeros(2),
        np.zeros(2),
        TrajectoryPoint(*lesson.desired_trajectory(0.0)),
        lesson.THETA_HAT_0,
    )
    np.testing.assert_allclose(out.tau, [29.575, 42.5375], rtol=0, atol=1e-12)


def test_projection_zeroes_only_outward_updates() -> None:
    """At a bound, only the components pointing out of the box are zeroed."""
    controller = _lesson_controller()
    lo, hi = lesson.THETA_MIN, lesson.THETA_MAX
    theta = np.array([lo[0], lo[1], hi[2], hi[3], 0.5 * (lo[4] + hi[4])])
    update = np.array([-1.0, 2.0, 3.0, -4.0, -5.0])
    np.testing.assert_array_equal(controller.project(theta, update), [0.0, 2.0, 0.0, -4.0, -5.0])
    # Beyond the bounds counts as at them.
    beyond = np.array([lo[0] - 1.0, hi[1] + 1.0, 1.0, 10.0, 1.0])
    np.testing.assert_array_equal(
        controller.project(beyond, np.array([-1.0, 1.0, -1.0, 1.0, -1.0])),
        [0.0, 0.0, -1.0, 1.0, -1.0],
    )
    interior = 0.5 * (lo + hi)
    np.testing.assert_array_equal(controller.project(interior, update), update)


def test_projection_applied_in_the_control_law() -> None:
    """The controller's θ̂' is the projected raw update when θ̂ sits on a bound."""
    controller = _lesson_controller()
    free = _lesson_controller(lower=None, upper=None)
    desired = TrajectoryPoint(*lesson.desired_trajectory(0.0))
    q, qdot = np.array([0.05, -0.1]), np.array([0.3, -0.2])
    theta = lesson.THETA_MIN.copy()
    raw = free(q, qdot, desired, theta).theta_hat_dot
    projected = controller(q, qdot, desired, theta).theta_hat_dot
    assert np.any(raw < 0)
    assert np.any(raw > 0)
    np.testing.assert_array_equal(projected, np.where(raw < 0, 0.0, raw))
    np.testing.assert_array_equal(controller.project(theta, raw), projected)


def test_clip() -> None:
    """`clip` puts θ̂ into the box componentwise and leaves interior values alone."""
    controller = _lesson_controller()
    theta = np.array([-5.0, 1.0, 99.0, 20.0, 0.2])
    np.testing.assert_array_equal(controller.clip(theta), [0.2, 1.0, 3.0, 20.0, 0.2])


def test_lyapunov_function() -> None:
    """V = ½ sᵀ M s + ½ θ̃ᵀ Γ⁻¹ θ̃."""
    controller = _lesson_controller()
    s = np.array([0.3, -0.4])
    M = lesson.mass_matrix(np.array([0.1, 0.7]), lesson.THETA_NOMINAL)
    tilde = np.array([0.1, -0.2, 0.3, 1.0, -2.0])
    expected = 0.5 * s @ M @ s + 0.5 * np.sum(tilde**2 / np.diag(lesson.GAMMA))
    assert controller.lyapunov(s, M, tilde) == pytest.approx(expected, rel=1e-14)


def _continuous_joint(robot: Robot) -> int:
    return next(j.idx_v for j in robot.joints if j.kind == "continuous")


def test_error_wraps_continuous_joints(kinova: Robot) -> None:
    """error() is the shortest angle on continuous joints (+π vs −π is a small error)."""
    controller = SlotineLi(BaseParameterization(kinova), Lambda=1.0, K_D=1.0, Gamma=1.0)
    j = _continuous_joint(kinova)
    angles = np.full(kinova.nv, 1.5)
    desired = angles.copy()
    angles[j] = np.pi - 0.01
    desired[j] = -np.pi + 0.02
    e = controller.error(kinova.configuration(angles), desired)
    expected = np.zeros(kinova.nv)
    expected[j] = -0.03
    np.testing.assert_allclose(e, expected, atol=1e-12)
    # The control law uses the same error.
    out = controller(
        kinova.configuration(angles),
        np.zeros(kinova.nv),
        TrajectoryPoint(desired, np.zeros(kinova.nv), np.zeros(kinova.nv)),
        BaseParameterization(kinova).true_parameters(kinova),
    )
    np.testing.assert_allclose(out.e, expected, atol=1e-12)


def test_error_is_plain_difference_without_continuous_joints(planar_2r: Robot) -> None:
    """Without continuous joints, e = q − q_d exactly, even beyond ±π."""
    controller = SlotineLi(BaseParameterization(planar_2r), Lambda=1.0, K_D=1.0, Gamma=1.0)
    q, q_d = np.array([3.0, -3.0]), np.array([-3.0, 3.0])
    np.testing.assert_array_equal(controller.error(q, q_d), [6.0, -6.0])


# --------------------------------------------------------------------------- against Pinocchio
def _random_model(robot: Robot, rng: np.random.Generator) -> pin.Model:
    """A copy of the robot's model with random inertial parameters (mass 0.5–2 kg per body)."""
    model = pin.Model(robot.model)
    for j in range(1, model.njoints):
        mass = rng.uniform(0.5, 2.0)
        com = rng.uniform(-0.2, 0.2, size=3)
        inertia = np.diag(rng.uniform(1e-3, 1e-1, size=3))
        model.inertias[j] = pin.Inertia(mass, com, inertia)
    return model


def _inverse_dynamics(
    model: pin.Model, q: np.ndarray, qdot: np.ndarray, v: np.ndarray, a: np.ndarray
) -> np.ndarray:
    """M(q) a + C(q, q̇) v + g(q) from Pinocchio's crba, computeCoriolisMatrix and gravity."""
    data = model.createData()
    M = np.array(pin.crba(model, data, q))
    M = np.triu(M) + np.triu(M, 1).T
    C = np.array(pin.computeCoriolisMatrix(model, data, q, qdot))
    g = np.array(pin.computeGeneralizedGravity(model, data, q))
    return M @ a + C @ v + g


@pytest.mark.parametrize("name", ["planar_2r", "panda", "kinova"])
@pytest.mark.parametrize("full_gains", [False, True], ids=["diagonal", "full"])
def test_control_law_against_pinocchio_dynamics(name: str, full_gains: bool) -> None:
    """On BaseParameterization, τ = M q̈r + C(q, q̇) q̇r + g − K_D s and θ̂' = −Γ Y_bᵀ s.

    M, C and g come from Pinocchio's own functions on models with random inertias π; the
    estimate is θ̂ = K π. The update is checked through sᵀ Y_b K π' = sᵀ (M' q̈r + C' q̇r + g')
    for enough random models π' to span every base direction. A regressor evaluated with
    C(q, q̇r) q̇r (the velocity entering twice) fails both checks.
    """
    robot = load_example(name)
    parameterization = BaseParameterization(robot)
    base = parameterization.base
    n, r = robot.nv, base.rank
    rng = np.random.default_rng(11)
    if full_gains:
        A = rng.standard_normal((n, n))
        Lambda, K_D = 3.0 * np.eye(n) + 0.3 * (A + A.T), 10.0 * np.eye(n) + A @ A.T
        B = rng.standard_normal((r, r))
        Gamma = np.eye(r) + 0.1 * B @ B.T
    else:
        Lambda, K_D = np.diag(rng.uniform(2, 6, n)), np.diag(rng.uniform(5, 30, n))
        Gamma = np.diag(rng.uniform(0.1, 2.0, r))
    controller = SlotineLi(parameterization, Lambda=Lambda, K_D=K_D, Gamma=Gamma)
    models = [_random_model(robot, rng) for _ in range(r + 5)]
    pis = [Robot(model).standard_parameters().values for model in models]
    span = np.column_stack([base.K @ pi for pi in pis])  # r x (r + 5), full row rank
    assert np.linalg.matrix_rank(span) == r
    for _ in range(3):
        q = robot.configuration(rng.uniform(-np.pi, np.pi, n))
        qdot = rng.standard_normal(n)
        desired = TrajectoryPoint(*(rng.uniform(-np.pi, np.pi, n), *rng.standard_normal((2, n))))
        # Reference quantities computed here, from the manifold difference.
        e = np.array(pin.difference(robot.model, robot.configuration(desired.q), q))
        edot = qdot - desired.qdot
        qdot_r = desired.qdot - Lambda @ e
        qddot_r = desired.qddot - Lambda @ edot
        s = qdot - qdot_r
        np.testing.assert_allclose(controller.error(q, desired.q), e, atol=1e-12)
        for model, pi in zip(models[:2], pis[:2], strict=True):
            out = controller(q, qdot, desired, base.K @ pi)
            np.testing.assert_allclose(out.s, s, rtol=1e-12, atol=1e-12)
            expected = _inverse_dynamics(model, q, qdot, qdot_r, qddot_r) - K_D @ s
            assert_relative_close(out.tau, expected, 1e-10)
        # sᵀ Y_b θ' for each θ' = K π' gives (Y_bᵀ s)·θ'; solve for Y_bᵀ s.
        work = np.array([s @ _inverse_dynamics(m, q, qdot, qdot_r, qddot_r) for m in models])
        gradient = np.linalg.lstsq(span.T, work, rcond=None)[0]
        assert_relative_close(out.theta_hat_dot, -Gamma @ gradient, 1e-8)


def test_projection_leaves_its_input_alone_and_handles_upper_bounds_alone() -> None:
    """`project` returns a new array; a box touched only at upper bounds is projected too."""
    controller = _lesson_controller()
    hi = lesson.THETA_MAX
    theta = 0.5 * (lesson.THETA_MIN + hi)
    theta[[1, 3]] = hi[[1, 3]]
    update = np.array([1.0, 2.0, -3.0, -4.0, 5.0])
    before = update.copy()
    projected = controller.project(theta, update)
    np.testing.assert_array_equal(projected, [1.0, 0.0, -3.0, -4.0, 5.0])
    np.testing.assert_array_equal(update, before)


def test_nan_bound_message_says_how_to_leave_a_bound_open() -> None:
    """A NaN bound is refused with a message pointing to ±inf for no bound."""
    with pytest.raises(InvalidValueError) as info:
        _lesson_controller(lower=[0.0, np.nan, 0.0, 0.0, 0.0])
    assert str(info.value) == "'lower' must not be NaN (use ±inf for no bound)"


def _standard_2r_point(planar_2r: Robot) -> tuple[StandardParameterization, tuple, TrajectoryPoint]:
    param = StandardParameterization(planar_2r)
    q, qdot = np.array([0.4, -0.7]), np.array([0.3, 0.2])
    desired = TrajectoryPoint(q + 0.01, qdot - 0.02, np.array([0.4, -0.3]))
    return param, (q, qdot), desired


@pytest.mark.parametrize("name", ["gradient", "composite"])
def test_law_rates_projects_exactly_the_outward_components(planar_2r: Robot, name: str) -> None:
    """law_rates gives the law's projection onto the tangent cone of the bounds θ̂ touches.

    Each bound case is built from the unprojected update's signs: at a lower bound a negative
    component points out and a positive one in, at an upper bound the reverse; the expected
    update is the law's own projection given the components at each bound, inside the cone
    (gradient: the outward ones zeroed), and __call__ agrees.
    """
    param, (q, qdot), desired = _standard_2r_point(planar_2r)
    p, rng = len(param.names), np.random.default_rng(2)
    law = Gradient(np.diag(rng.uniform(0.01, 0.05, p))) if name == "gradient" else None
    law = law or Composite(0.03, least_squares=True)
    theta = rng.normal(size=p)
    free = SlotineLi(param, Lambda=5.0, K_D=20.0, law=law)
    z = free.initial_state(theta, q, qdot)
    raw = free(q, qdot, desired, theta, z)
    update0 = raw.theta_hat_dot
    assert np.abs(update0).max() < 1.0  # |θ̂̇| < 1 where a mutated 0 → 1 would show
    lower, upper = theta - 1.0, theta + 1.0
    negative, positive = np.flatnonzero(update0 < 0.0), np.flatnonzero(update0 > 0.0)
    assert min(negative.size, positive.size) >= 2
    lower[negative[::2]] = theta[negative[::2]]  # blocked
    upper[negative[1::2]] = theta[negative[1::2]]  # free: moving into the box
    upper[positive[::2]] = theta[positive[::2]]  # blocked
    lower[positive[1::2]] = theta[positive[1::2]]  # free
    blocked = np.zeros(p, dtype=bool)
    blocked[negative[::2]] = blocked[positive[::2]] = True
    at_lower, at_upper = theta <= lower, theta >= upper
    boxed = SlotineLi(param, Lambda=5.0, K_D=20.0, law=law, lower=lower, upper=upper)
    update, z_rate = boxed.law_rates(raw.law_input, theta, z)  # type: ignore[arg-type]
    np.testing.assert_array_equal(update, law.project(update0, at_lower, at_upper, z))
    assert np.all(update[at_lower] >= 0.0)
    assert np.all(update[at_upper] <= 0.0)
    if name == "gradient":
        assert np.all(update[blocked] == 0.0)
        moving = np.concatenate([negative[1::2], positive[1::2]])
        np.testing.assert_array_equal(update[moving], update0[moving])
    else:
        assert not np.array_equal(update, update0)
    out = boxed(q, qdot, desired, theta, z)
    np.testing.assert_array_equal(out.theta_hat_dot, update)
    np.testing.assert_array_equal(out.law_state_dot, z_rate)
    only_lower = np.where(blocked & (update0 < 0.0), theta, -np.inf)  # no upper bound touched
    floor = SlotineLi(param, Lambda=5.0, K_D=20.0, law=law, lower=only_lower)
    expected = law.project(update0, theta <= only_lower, np.zeros(p, dtype=bool), z)
    np.testing.assert_array_equal(floor.law_rates(raw.law_input, theta, z)[0], expected)  # type: ignore[arg-type]
    np.testing.assert_array_equal(floor(q, qdot, desired, theta, z).theta_hat_dot, expected)


def test_a_law_that_owns_its_estimate_through_the_controller(planar_2r: Robot) -> None:
    """With bregman and a box, initial_state, law_rates and lyapunov are the law's own.

    law_rates and __call__ give the same θ̂̇ and ż (ż recomputed from the projected update),
    and V = ½ sᵀMs + the law's term at θ̂ and θ = θ̂ − θ̃ (which depends on θ̂ itself).
    """
    param, (q, qdot), desired = _standard_2r_point(planar_2r)
    p = len(param.names)
    theta = np.concatenate([sphere(1.0, 0.1, (0.1, 0.0, 0.0)), sphere(0.8, 0.08, (0.1, 0.0, 0.0))])
    truth = np.concatenate([sphere(1.3, 0.12), sphere(0.6, 0.1, (0.05, 0.01, 0.0))])
    law = Bregman(np.full(p, 0.5))
    law.bind(param)
    free = SlotineLi(param, Lambda=5.0, K_D=20.0, law=law)
    z = free.initial_state(theta, q, qdot)
    np.testing.assert_array_equal(z, law.initial_state(theta, q, qdot, param))
    update0 = free(q, qdot, desired, theta, z).theta_hat_dot
    k = int(np.argmax(np.abs(update0)))
    lower, upper = np.full(p, -np.inf), np.full(p, np.inf)
    (lower if update0[k] < 0.0 else upper)[k] = theta[k]
    boxed = SlotineLi(param, Lambda=5.0, K_D=20.0, law=law, lower=lower, upper=upper)
    out = boxed(q, qdot, desired, theta, z)
    assert out.theta_hat_dot[k] == 0.0
    update, z_rate = boxed.law_rates(out.law_input, theta, z)  # type: ignore[arg-type]
    np.testing.assert_array_equal(update, out.theta_hat_dot)
    np.testing.assert_allclose(z_rate, out.law_state_dot, rtol=1e-12, atol=1e-15)
    assert not np.allclose(z_rate, free(q, qdot, desired, theta, z).law_state_dot)
    s, M = np.array([0.2, -0.1]), planar_2r.mass_matrix(q)
    V = boxed.lyapunov(s, M, theta - truth, theta_hat=theta, state=z)
    expected = 0.5 * float(s @ M @ s) + law.lyapunov(theta, truth, z)
    assert np.isfinite(expected)
    assert pytest.approx(expected, rel=1e-12) == V


def test_affine_parameterisation_adds_the_known_arm(panda: Robot) -> None:
    """With the payload's parameters, τ = M q̈r + C(q, q̇) q̇r + g − K_D s of the carrying arm."""
    from pinadapt.control.payload_parameterization import PayloadParameterization
    from pinadapt.model.payload import Payload

    payload = Payload(mass=1.5, link="panda_link8", com=np.array([0.02, 0.01, 0.05]))
    carrying = panda.with_payload(payload)
    param = PayloadParameterization(panda, "panda_link8")
    controller = SlotineLi(param, Lambda=4.0, K_D=15.0, Gamma=1.0)
    rng = np.random.default_rng(4)
    q, qdot = rng.uniform(-1.0, 1.0, 7), rng.normal(size=7)
    desired = TrajectoryPoint(q + 0.05 * rng.normal(size=7), rng.normal(size=7), rng.normal(size=7))
    out = controller(q, qdot, desired, param.true_parameters(carrying))
    e = q - desired.q
    qdot_r, qddot_r = desired.qdot - 4.0 * e, desired.qddot - 4.0 * (qdot - desired.qdot)
    s = qdot - qdot_r
    model, data = carrying.model, carrying.model.createData()
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    C = pin.computeCoriolisMatrix(model, data, q, qdot)
    g = pin.computeGeneralizedGravity(model, data, q)
    np.testing.assert_allclose(out.tau, M @ qddot_r + C @ qdot_r + g - 15.0 * s, atol=1e-9)


def test_torque_limits_clip_both_signs(planar_2r: Robot) -> None:
    """With limits at half the unlimited torque's size, each joint gets ±half, sign kept."""
    param = BaseParameterization(planar_2r)
    theta = param.true_parameters(planar_2r)
    gains = {"Lambda": 5.0, "K_D": 20.0, "Gamma": 1.0}
    q, qdot = np.array([0.3, 1.2]), np.array([0.5, -0.4])
    desired = TrajectoryPoint(np.array([0.0, 2.5]), np.zeros(2), np.zeros(2))
    free = SlotineLi(param, **gains)(q, qdot, desired, theta).tau  # type: ignore[arg-type]
    assert free[0] * free[1] < 0.0  # one joint pushes each way
    limited = SlotineLi(param, torque_limits=0.5 * np.abs(free), **gains)  # type: ignore[arg-type]
    np.testing.assert_array_equal(limited(q, qdot, desired, theta).tau, 0.5 * free)


def test_the_law_is_handed_the_applied_torque(planar_2r: Robot) -> None:
    """With applied= (a delayed torque), the law's input and rates use it, not the command."""
    param, (q, qdot), desired = _standard_2r_point(planar_2r)
    law = Composite(0.5, least_squares=True)
    controller = SlotineLi(param, Lambda=5.0, K_D=20.0, law=law)
    theta = np.linspace(0.1, 1.0, len(param.names))
    z = controller.initial_state(theta, q, qdot)
    applied = np.array([3.0, -1.0])
    out = controller(q, qdot, desired, theta, z, t=0.5, applied=applied)
    assert out.law_input is not None
    np.testing.assert_array_equal(out.law_input.tau, applied)
    assert not np.array_equal(out.tau, applied)
    by_hand = law.rates(out.law_input._replace(tau=applied), theta, z)[1]
    np.testing.assert_array_equal(out.law_state_dot, by_hand)


@pytest.mark.parametrize("given", [{}, {"Gamma": 1.0, "law": "gradient"}], ids=["neither", "both"])
def test_exactly_one_of_gamma_and_law(given: dict[str, object]) -> None:
    """Neither or both of Gamma and law is refused with the one exact message."""
    from pinadapt.control.adaptation import make_law

    if "law" in given:
        given = {**given, "law": make_law("gradient", Gamma=1.0)}
    with pytest.raises(InvalidValueError) as info:
        SlotineLi(LessonParameterization(), Lambda=1.0, K_D=1.0, **given)  # type: ignore[arg-type]
    assert str(info.value) == (
        "'Gamma/law' give exactly one: Gamma (the gradient law) or law=<AdaptationLaw>"
    )


def test_law_must_be_an_adaptation_law() -> None:
    """Anything but an AdaptationLaw as law is refused, naming its type."""
    with pytest.raises(InvalidValueError) as info:
        SlotineLi(LessonParameterization(), Lambda=1.0, K_D=1.0, law="gradient")  # type: ignore[arg-type]
    assert str(info.value) == "'law' must be an AdaptationLaw (see pinadapt.LAWS), got str"


def test_lower_above_upper_names_only_the_crossed_indices() -> None:
    """A lower bound above its upper one is refused, naming just those indices; equal is allowed."""
    upper = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    lower = upper.copy()
    lower[[1, 3]] += 0.5  # crossed; the others are equal (a parameter held fixed)
    with pytest.raises(InvalidValueError) as info:
        _lesson_controller(lower=lower, upper=upper)
    assert str(info.value) == "'lower' exceeds 'upper' at indices [1, 3]"
    fixed = _lesson_controller(lower=upper, upper=upper)
    np.testing.assert_array_equal(fixed.clip(np.zeros(5)), upper)


def test_torque_limits_by_joint_name(panda: Robot) -> None:
    """A mapping of limits uses the arm's joint names, or joint1..n without a robot."""
    from pinadapt import UnknownNameError

    lesson_limited = _lesson_controller(torque_limits={"joint2": 5.0})
    np.testing.assert_array_equal(lesson_limited.torque_limits, [np.inf, 5.0])
    with pytest.raises(UnknownNameError, match="joint3"):
        _lesson_controller(torque_limits={"joint3": 5.0})
    param = StandardParameterization(panda)
    assert panda.joint_names[1] == "panda_joint2"  # not the default joint1..n
    arm = SlotineLi(param, Lambda=5.0, K_D=20.0, Gamma=1.0, torque_limits={"panda_joint2": 7.0})
    np.testing.assert_array_equal(arm.torque_limits, [np.inf, 7.0] + [np.inf] * 5)
