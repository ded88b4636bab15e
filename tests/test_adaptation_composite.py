"""The composite law: its filtered regressors against Pinocchio, its state, and V."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from _replays import physical_replay, run_watching_restarts
from pinadapt import Robot
from pinadapt.control.adaptation import Composite, LawInput
from pinadapt.control.adaptation.composite import (
    momentum_form,
    momentum_regressor,
    rest_regressor,
)
from pinadapt.control.adaptation.projection import tangent_cone_projection
from pinadapt.control.parameterization import StandardParameterization
from pinadapt.exceptions import DimensionError, InvalidValueError
from pinadapt.simulation.result import SimulationResult

pytestmark = pytest.mark.slow  # whole runs to check the laws' convergence


@pytest.mark.parametrize("name", ["planar_2r", "panda", "kinova"])
def test_filtered_regressors_match_pinocchio(name: str, request: pytest.FixtureRequest) -> None:
    """Y_p π = M(q) q̇ and Y_r π = g − Cᵀ(q, q̇) q̇ on fresh Pinocchio data (continuous too).

    Both the central-difference fallback (to 1e-6) and the exact momentum form (round-off).
    """
    robot: Robot = request.getfixturevalue("panda" if name == "panda" else name)
    param = StandardParameterization(robot)
    pi = robot.standard_parameters().values
    rng = np.random.default_rng(3)
    model, data = robot.model, robot.model.createData()
    for _ in range(3):
        q = pin.randomConfiguration(model) if robot.nq != robot.nv else rng.uniform(-2, 2, robot.nq)
        qdot = rng.normal(size=robot.nv)
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        C = pin.computeCoriolisMatrix(model, data, q, qdot)
        g = pin.computeGeneralizedGravity(model, data, q)
        Y_p = momentum_regressor(param, q, qdot)
        Y_r = rest_regressor(param, q, qdot)
        scale = 1.0 + float(np.linalg.norm(M @ qdot))
        np.testing.assert_allclose(Y_p[:, :-1] @ pi, M @ qdot, atol=1e-10 * scale)
        np.testing.assert_allclose(Y_r[:, :-1] @ pi, g - C.T @ qdot, atol=1e-6 * scale)
        assert np.all(Y_p[:, -1] == 0.0)
        assert np.all(Y_r[:, -1] == 0.0)
        exact_p, exact_r = momentum_form(param, q, qdot)  # the parameterisation's exact form
        np.testing.assert_allclose(exact_p[:, :-1] @ pi, M @ qdot, atol=1e-12 * scale)
        np.testing.assert_allclose(exact_r[:, :-1] @ pi, g - C.T @ qdot, atol=1e-12 * scale)
        assert np.all(exact_p[:, -1] == 0.0)
        assert np.all(exact_r[:, -1] == 0.0)


def _run_from_the_truth(
    truth: Robot, param: object, theta: np.ndarray, order: int = 2
) -> SimulationResult:
    """A constant-gain composite run started on the trajectory with the true estimate.

    s stays 0 (exact cancellation), so the estimate can only move through the prediction error
    Y_f θ̂ + b_f − τ_f, which must vanish.
    """
    from pinadapt import PinocchioPlant, SlotineLi, SumOfSines, simulate

    law = Composite(
        np.eye(theta.size), kappa=1.0, filter_rate=20.0, least_squares=False, filter_order=order
    )
    controller = SlotineLi(param, Lambda=5.0, K_D=20.0, law=law)  # type: ignore[arg-type]
    trajectory = SumOfSines.exciting(np.zeros(2), np.full(2, 0.5), base_frequency=1.0, seed=1)
    return simulate(
        PinocchioPlant(truth),
        controller,
        trajectory,
        theta_hat0=theta,
        t_final=0.5,
        dt=1e-3,
        qdot0=trajectory(0.0).qdot,
    )


@pytest.mark.parametrize("order", [1, 2])
def test_prediction_error_vanishes_with_the_true_parameters(planar_2r: Robot, order: int) -> None:
    """Along a closed-loop run without payload, Y_f θ = τ_f: the prediction error stays ~0."""
    pi = planar_2r.standard_parameters().values
    result = _run_from_the_truth(planar_2r, StandardParameterization(planar_2r), pi, order)
    drift = np.abs(result.theta_hat - pi).max()
    assert drift < 1e-8 * float(np.abs(pi).max())
    assert result.summary.lyapunov_max_rise is not None
    assert result.summary.lyapunov_max_rise <= 1e-9


@pytest.mark.parametrize("order", [1, 2])
def test_state_layout_and_initial_filter(planar_2r: Robot, order: int) -> None:
    """The state: K stages of filters of [Y | b] and τ, R, the monitor; W^j[Y_p](0) = Y_p.

    P(0) = Γ; the monitor starts with no restart under way and detection held 10 filter time
    constants.
    """
    param = StandardParameterization(planar_2r)
    law = Composite(2.0, least_squares=True, filter_rate=20.0, filter_order=order)
    law.bind(param)
    n, p = 2, len(param.names)
    w = n * (p + 1)
    assert law.state_size() == order * (2 * w + n) + p * p + 5
    q0, qdot0 = np.array([0.3, -0.2]), np.array([0.5, 1.0])
    z0 = law.initial_state(np.zeros(p), q0, qdot0, param)
    for stage in range(order):
        np.testing.assert_allclose(
            z0[stage * w : (stage + 1) * w].reshape(n, p + 1),
            momentum_form(param, q0, qdot0)[0],
            atol=1e-15,
        )
    assert np.all(z0[order * w : order * (2 * w + n)] == 0.0)
    np.testing.assert_array_equal(law.gain(np.zeros(p), z0), 2.0 * np.eye(p))
    fast, _, restart, hold, forgetting = z0[-5:]
    assert (fast, restart, hold) == (0.0, 0.0, 0.5 * order)  # 10 K / λ_f
    assert forgetting == pytest.approx(2.0 * (1.0 - 1.0 / 1000.0))  # k₀ = 1000 ‖Γ‖
    constant = Composite(2.0, least_squares=False, filter_order=order)
    constant.bind(param)
    assert constant.state_size() == order * (2 * w + n) + 5


def test_information_grows_along_excitation(planar_2r: Robot) -> None:
    """Ṙ = κ Y_fᵀ Y_f − λR (R = P⁻¹): without forgetting, R's rate is positive semidefinite."""
    param = StandardParameterization(planar_2r)
    law = Composite(1.0, kappa=2.0, forgetting=0.0)
    law.bind(param)
    p = len(param.names)
    q, qdot = np.array([0.4, 0.9]), np.array([1.0, -0.5])
    z = law.initial_state(np.zeros(p), q, qdot, param)
    z[: 2 * (p + 1)] = 0.0  # W[Y_p] away from W²[Y_p] = Y_p(0) so that Y_f != 0
    Y = param(q, qdot, qdot, np.zeros(2))
    inputs = LawInput(0.0, q, qdot, np.ones(2), Y, np.zeros(2), param)
    _, rate = law.rates(inputs, np.zeros(p), z)
    R_rate = law._split(rate)[3]
    assert np.linalg.eigvalsh(0.5 * (R_rate + R_rate.T)).min() >= -1e-12
    assert np.linalg.eigvalsh(0.5 * (R_rate + R_rate.T)).max() > 0.0


@pytest.mark.parametrize(
    ("option", "value"),
    [
        ("kappa", 0.0),
        ("filter_rate", -1.0),
        ("forgetting", -0.1),
        ("max_gain", 0.0),
        ("reset_gain", -1.0),
        ("change_threshold", -2.0),
        ("change_threshold", 1.0),
        ("filter_order", 3),
        ("filter_order", True),
    ],
)
def test_bad_options_are_refused(option: str, value: float) -> None:
    """Non-positive κ, λ_f, k₀, negative forgetting, ρ₀, a threshold in (0, 1], K ∉ {1, 2}."""
    with pytest.raises(InvalidValueError, match=rf"^'{option}' must be "):
        Composite(1.0, **{option: value})
    with pytest.raises(InvalidValueError, match=r"^'least_squares' must be true or false, got 1$"):
        Composite(1.0, least_squares=1)  # type: ignore[arg-type]


def test_box_projection_is_the_tangent_cone_projection_in_the_information_metric(
    planar_2r: Robot,
) -> None:
    """project() is the tangent-cone projection with P = R⁻¹ of the state (Γ if constant)."""
    param = StandardParameterization(planar_2r)
    p, rng = len(param.names), np.random.default_rng(5)
    at_lower, at_upper = rng.random(p) < 0.3, rng.random(p) < 0.2
    at_upper &= ~at_lower
    update = rng.normal(size=p)
    law = Composite(1.0)
    law.bind(param)
    z = law.initial_state(np.zeros(p), np.zeros(2), np.zeros(2), param)
    A = rng.normal(size=(p, p))
    R = A @ A.T + p * np.eye(p)
    law._split(z)[3][...] = R
    projected = law.project(update, at_lower, at_upper, z)
    expected = tangent_cone_projection(update, np.linalg.inv(R), at_lower, at_upper)
    np.testing.assert_allclose(projected, expected, rtol=1e-10, atol=1e-12)
    assert np.all(projected[at_lower] >= 0.0)
    assert np.all(projected[at_upper] <= 0.0)
    gains = np.linspace(1.0, 2.0, p)
    constant = Composite(gains, least_squares=False)
    constant.bind(param)
    z = constant.initial_state(np.zeros(p), np.zeros(2), np.zeros(2), param)
    np.testing.assert_allclose(
        constant.project(update, at_lower, at_upper, z),
        tangent_cone_projection(update, np.diag(gains), at_lower, at_upper),
    )


def test_prediction_error_vanishes_with_an_affine_parameterisation(planar_2r: Robot) -> None:
    """With a payload's parameterisation (Y θ + b), the filtered b enters as + b_f: no drift."""
    from pinadapt.control.payload_parameterization import PayloadParameterization
    from pinadapt.model.payload import Payload

    carrying = planar_2r.with_payload(
        Payload(mass=0.7, link="tip", com=np.array([0.03, 0.02, 0.0]))
    )
    param = PayloadParameterization(planar_2r, "tip")
    theta = param.true_parameters(carrying)
    result = _run_from_the_truth(carrying, param, theta)
    drift = np.abs(result.theta_hat - theta).max()
    assert drift < 1e-8 * float(np.abs(theta).max())


def _still_filters(law: Composite, param: StandardParameterization, R: np.ndarray) -> tuple:
    """A state whose filtered regressor Y_f is 0 (W[Y_p] = Y_p, W[Y_r] = 0) and whose R is R."""
    p = len(param.names)
    q, qdot = np.array([0.4, 0.9]), np.array([1.0, -0.5])
    z = law.initial_state(np.zeros(p), q, qdot, param)
    law._split(z)[3][...] = R
    Y = param(q, qdot, qdot, np.zeros(2))
    return z, LawInput(0.0, q, qdot, np.zeros(2), Y, np.zeros(2), param)


@pytest.mark.parametrize(("max_gain", "factor"), [(10.0, 1.0 - 2.0 / 10.0), (1.5, 0.0)])
def test_bounded_gain_forgetting_rate(planar_2r: Robot, max_gain: float, factor: float) -> None:
    """Ṙ = −λ₀ (1 − ‖P‖/k₀)⁺ R with ‖P‖ = 1/λ_min(R) (Slotine and Li 1991, §8.7).

    λ(t) is evaluated after each step (constrain) and held over the next: at the start from
    R(0) = Γ⁻¹, then from the R a step left.
    """
    param = StandardParameterization(planar_2r)
    p = len(param.names)
    law = Composite(1.0, kappa=3.0, forgetting=2.0, max_gain=max_gain)
    law.bind(param)
    start = law.initial_state(np.zeros(p), np.zeros(2), np.zeros(2), param)
    assert law._split(start)[4][4] == pytest.approx(2.0 * (1.0 - 1.0 / max_gain))
    rng = np.random.default_rng(2)
    Q = np.linalg.qr(rng.normal(size=(p, p)))[0]
    eigenvalues = np.linspace(0.5, 4.0, p)  # λ_min(R) = 0.5: ‖P‖ = 2
    R = Q @ np.diag(eigenvalues) @ Q.T
    z, inputs = _still_filters(law, param, R)
    z = law.constrain(np.zeros(p), z)  # the step that left R
    update, rate = law.rates(inputs, np.zeros(p), z)
    np.testing.assert_allclose(update, 0.0, atol=1e-12)  # s = 0 and Y_f = 0
    expected = -2.0 * factor * R
    np.testing.assert_allclose(law._split(rate)[3], expected, atol=1e-9)


def test_lyapunov_is_half_the_information_norm(planar_2r: Robot) -> None:
    """V_θ = ½ θ̃ᵀ R θ̃ with least squares and ½ θ̃ᵀ Γ⁻¹ θ̃ with a constant gain."""
    param = StandardParameterization(planar_2r)
    p = len(param.names)
    rng = np.random.default_rng(4)
    A = rng.normal(size=(p, p))
    R = A @ A.T + np.eye(p)
    theta_hat, theta = rng.normal(size=p), rng.normal(size=p)
    tilde = theta_hat - theta
    adapted = Composite(1.0)
    adapted.bind(param)
    z, _ = _still_filters(adapted, param, R)
    assert adapted.lyapunov(theta_hat, theta, z) == pytest.approx(0.5 * tilde @ R @ tilde)
    gains = np.linspace(1.0, 3.0, p)
    constant = Composite(gains, least_squares=False)
    constant.bind(param)
    z = constant.initial_state(np.zeros(p), np.zeros(2), np.zeros(2), param)
    assert constant.lyapunov(theta_hat, theta, z) == pytest.approx(0.5 * tilde @ (tilde / gains))
    np.testing.assert_allclose(constant.gain(theta_hat, z), np.diag(gains))


def test_gain_bound_default_and_refusals(planar_2r: Robot) -> None:
    """k₀ defaults to 1000 ‖Γ‖; k₀ < ‖Γ‖ is refused with least squares only; names are exact."""
    param = StandardParameterization(planar_2r)
    p = len(param.names)
    gains = np.arange(1.0, p + 1.0)  # ‖Γ‖ = p, second largest p - 1
    law = Composite(gains)
    law.bind(param)
    assert law.max_gain == pytest.approx(1000.0 * p)
    Composite(gains, max_gain=float(p)).bind(param)  # k₀ = ‖Γ‖ is allowed
    Composite(gains, max_gain=0.5, least_squares=False).bind(param)  # k₀ unused
    with pytest.raises(
        InvalidValueError, match=rf"^'max_gain' \(0.5\) must be at least ‖Gamma‖ = {p}$"
    ):
        Composite(gains, max_gain=0.5).bind(param)
    with pytest.raises(InvalidValueError, match=r"^'Gamma' must be "):
        Composite(-gains).bind(param)
    law = Composite(1.0)
    law.bind(param)
    with pytest.raises(
        DimensionError,
        match=rf"^'composite state' must have shape \({law.state_size()},\), got \(3,\)$",
    ):
        law.gain(np.zeros(p), np.zeros(3))


def test_defaults_and_non_finite_gamma() -> None:
    """κ = 100, K = 2, λ_f = 15 K 1/s, λ₀ = 2 1/s, least squares, restarts at 20, ρ₀ = 0.

    A non-finite Γ is refused.
    """
    law = Composite(1.0)
    assert (law.kappa, law.filter_order, law.filter_rate, law.forgetting, law.least_squares) == (
        100.0,
        2,
        30.0,
        2.0,
        True,
    )
    assert Composite(1.0, filter_order=1).filter_rate == 15.0
    assert (law.change_threshold, law.reset_gain) == (20.0, 0.0)
    with pytest.raises(InvalidValueError, match=r"^'Gamma' must be finite$"):
        Composite([1.0, np.inf])


def test_filtered_regressors_of_a_parameterisation_without_a_robot(planar_2r: Robot) -> None:
    """The lesson's own regressor (no ``robot``: plain q ± h q̇) gives the same Y_p θ and Y_r θ."""
    from pinadapt import lesson
    from pinadapt.lesson.parameterization import LessonParameterization

    own, standard = LessonParameterization(), StandardParameterization(planar_2r)
    assert getattr(own, "robot", None) is None
    pi = planar_2r.standard_parameters().values
    theta = lesson.parameter_map(planar_2r) @ pi
    q, qdot = np.array([0.4, -1.1]), np.array([0.8, 1.7])
    for regressor in (momentum_regressor, rest_regressor):
        np.testing.assert_allclose(
            regressor(own, q, qdot)[:, :-1] @ theta,
            regressor(standard, q, qdot)[:, :-1] @ pi,
            rtol=1e-7,
            atol=1e-9,
        )


def _sine_motion(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A smooth 2R motion: q, q̇, q̈ at ``t``."""
    w = np.array([1.3, 2.1])
    return 0.4 + 0.5 * np.sin(w * t), 0.5 * w * np.cos(w * t), -0.5 * w**2 * np.sin(w * t)


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("restart", [0.0, 1.0])
def test_restart_decays_the_identity_error_exactly(
    planar_2r: Robot, restart: float, order: int
) -> None:
    """The stages' identity errors obey ḋ_j = λ_f d_{j−1} − (λ_f + μ) d_j, μ = 50 λ_m r.

    So with E(t) = e^{−λ_f t − ∫μ}: d_1(t) = d_1(0) E(t), d_2(t) = (d_2(0) + λ_f t d_1(0)) E(t).

    The filters start from arbitrary values (another arm's torques), the plant's torque is
    pin.rnea of the truth along a smooth motion; with the restart under way (r(0) = 1,
    ṙ = −5 λ_m r, λ_m = λ_f / K) the old data weigh e^{−10} once it has decayed.
    """
    param = StandardParameterization(planar_2r)
    pi = planar_2r.standard_parameters().values
    model, data = planar_2r.model, planar_2r.model.createData()
    lam = 10.0
    law = Composite(1.0, filter_rate=lam, change_threshold=0.0, filter_order=order)
    law.bind(param)
    p, rng = len(pi), np.random.default_rng(11)
    q, qdot, _ = _sine_motion(0.0)
    z = law.initial_state(pi, q, qdot, param) + 0.3 * rng.normal(size=law.state_size())
    law._split(z)[3][...] = np.eye(p)  # R stays positive definite
    law._split(z)[4][...] = (0.0, 0.0, restart, 0.0, 0.0)

    def identity_errors(t: float, state: np.ndarray) -> np.ndarray:
        filt_p, filt_r, tau_f, _, _ = law._split(state)
        Y_p, _ = momentum_form(param, *_sine_motion(t)[:2])
        into = np.concatenate((Y_p[None], filt_p[:-1]))
        Y_f = lam * (into - filt_p) + filt_r  # each stage's [Y_f | b_f]
        return np.asarray(tau_f - Y_f[..., :-1] @ pi - Y_f[..., -1])

    def rate(t: float, state: np.ndarray) -> np.ndarray:
        q, qdot, qddot = _sine_motion(t)
        tau = np.array(pin.rnea(model, data, q, qdot, qddot))
        inputs = LawInput(t, q, qdot, np.zeros(2), np.zeros((2, p)), tau, param)
        return law.rates(inputs, pi, state)[1]

    d0, h, t_end = identity_errors(0.0, z), 4e-4, 0.2
    for k in range(500):  # RK4 to t = 0.2 s
        t = k * h
        k1 = rate(t, z)
        k2 = rate(t + h / 2, z + h / 2 * k1)
        k3 = rate(t + h / 2, z + h / 2 * k2)
        z = z + h / 6 * (k1 + 2 * k2 + 2 * k3 + rate(t + h, z + h * k3))
    decay = lam * t_end + restart * 10.0 * (1.0 - np.exp(-5.0 * lam / order * t_end))
    expected = d0.copy()
    if order == 2:
        expected[1] = d0[1] + lam * t_end * d0[0]
    np.testing.assert_allclose(identity_errors(t_end, z), expected * np.exp(-decay), rtol=1e-4)
    assert np.abs(d0).max() > 1.0


def test_a_restart_never_raises_v(planar_2r: Robot) -> None:
    """The covariance reset adds Γ + ρ₀I to P, so R only shrinks: V_θ never rises at a reset."""
    param = StandardParameterization(planar_2r)
    p, rng = len(param.names), np.random.default_rng(12)
    law = Composite(np.linspace(0.5, 2.0, p), reset_gain=0.1)
    law.bind(param)
    z = law.initial_state(np.zeros(p), np.zeros(2), np.zeros(2), param)
    A = rng.normal(size=(p, p))
    R = A @ A.T + 0.01 * np.eye(p)
    law._split(z)[3][...] = R
    monitor = law._split(z)[4]
    monitor[...] = (1e3, 0.0, 0.0, 0.0, 0.0)  # fast mean ≫ e^0 x 20: a change
    after = law.constrain(np.zeros(p), z.copy())
    expected = np.linalg.inv(np.linalg.inv(R) + np.diag(np.linspace(0.5, 2.0, p)) + 0.1 * np.eye(p))
    np.testing.assert_allclose(law._split(after)[3], expected, rtol=1e-8)
    assert tuple(law._split(after)[4][1:4]) == (np.log(1e3 + law._floor(np.zeros(2))), 1.0, 10 / 15)
    for tilde in rng.normal(size=(20, p)):
        assert law.lyapunov(tilde, np.zeros(p), after) <= law.lyapunov(tilde, np.zeros(p), z)
    held = z.copy()
    law._split(held)[4][3] = 0.1  # detection held: the slow mean follows, no restart
    kept = law.constrain(np.zeros(p), held)
    np.testing.assert_array_equal(law._split(kept)[3], R)
    assert law._split(kept)[4][2] == 0.0


def _parameter_error(result: SimulationResult) -> float:
    summary = result.summary
    assert summary.theta_true_final is not None
    return float(np.linalg.norm(summary.theta_hat_final - summary.theta_true_final))


def test_physical_replay_beats_gradient_after_the_payload() -> None:
    """The physical replay: ‖θ̂ − θ‖(8 s) ≤ ⅓ gradient's, ≤ ½ Γ=I gradient's; RMS ≤ ⅕.

    The law restarts once, within 20 ms of the payload at 3 s, never before (no false alarm
    on the start-up transient); after-payload RMS of the largest joint.
    """
    composite, restarts = physical_replay("composite")
    gradient, _ = physical_replay()
    identity, _ = physical_replay(gamma=1.0)
    assert len(restarts) == 1
    assert 3.0 < restarts[0] <= 3.02
    error = _parameter_error(composite)
    assert error <= _parameter_error(gradient) / 3.0
    assert error <= _parameter_error(identity) / 2.0
    rms = composite.summary.rms_after
    assert rms is not None
    assert gradient.summary.rms_after is not None
    assert float(np.max(rms)) <= float(np.max(gradient.summary.rms_after)) / 5.0
    assert error <= 0.1  # today 0.036
    assert float(np.max(rms)) <= 0.02  # today 0.0125


@pytest.mark.slow  # two 4 s Panda runs, the composite one in Python (~20 s)
def test_panda_composite_beats_gradient_after_a_payload(panda: Robot) -> None:
    """Panda, defaults, a 1 kg payload: composite's RMS after it ≤ gradient's, θ error ≤ ⅓.

    The payload arrives at 1.6 s of 4 s; the final relative parameter error is compared; the
    law restarts once, right after the event. The RMS is the norm over the joints, as the
    scenario matrix's ``composite_rms`` (the largest joint's is within 2 % of gradient's).
    """
    from pinadapt.simulation.experiment import arm_experiment

    composite, restarts = run_watching_restarts(
        arm_experiment(panda, law="composite", payload=1.0, t_final=4.0)
    )
    gradient = arm_experiment(panda, payload=1.0, t_final=4.0).run(lyapunov=False)
    assert len(restarts) == 1
    assert 1.6 < restarts[0] <= 1.62
    rms, reference = composite.summary.rms_after, gradient.summary.rms_after
    assert rms is not None
    assert reference is not None
    assert float(np.linalg.norm(rms)) <= float(np.linalg.norm(reference))
    assert float(np.max(rms)) <= 1.02 * float(np.max(reference))
    truth = composite.summary.theta_true_final
    assert truth is not None
    norm = float(np.linalg.norm(truth))
    assert _parameter_error(composite) / norm <= _parameter_error(gradient) / norm / 3.0
