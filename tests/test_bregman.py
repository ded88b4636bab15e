"""The bregman law: mirror-descent identities, physical estimates at every step, refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pinadapt import DimensionError, InertiaError, InvalidValueError, Robot
from pinadapt.control.adaptation import Bregman, DeadZone, LawInput, Leakage, make_law
from pinadapt.control.adaptation.options import LawOptions
from pinadapt.control.controller import SlotineLi
from pinadapt.control.gains import suggest_gains
from pinadapt.control.parameterization import BaseParameterization, StandardParameterization
from pinadapt.control.payload_parameterization import PayloadParameterization, sphere
from pinadapt.control.trajectory import SumOfSines
from pinadapt.lesson.experiment import physical_lesson_experiment
from pinadapt.model.payload import Payload
from pinadapt.model.pseudo_inertia import PSEUDO_INERTIA_BASIS, consistent_fraction, pseudo_inertia
from pinadapt.simulation.experiment import arm_experiment, exciting_amplitude, safe_posture
from pinadapt.simulation.loop import SimulationResult, simulate
from pinadapt.simulation.options import PriorOptions
from pinadapt.simulation.plant import PinocchioPlant

_PAYLOAD = Payload(
    mass=1.0, link="panda_link8", com=np.array([0.02, 0.01, 0.05]), inertia=4e-4 * np.eye(3)
)


def _run(
    robot: Robot, param: object, truth: Robot, theta0: np.ndarray, law: object, t_final: float
) -> SimulationResult:
    trajectory = SumOfSines.exciting(
        safe_posture(robot), exciting_amplitude(robot), base_frequency=0.6, seed=0
    )
    gains = suggest_gains(robot, param, trajectory, duration=1.0, samples=10)  # type: ignore[arg-type]
    if isinstance(law, dict):
        law = make_law("bregman", Gamma=gains.Gamma, options=law)
    controller = SlotineLi(param, Lambda=gains.Lambda, K_D=gains.K_D, law=law)  # type: ignore[arg-type]
    return simulate(
        PinocchioPlant(truth), controller, trajectory, theta_hat0=theta0, t_final=t_final, dt=1e-3
    )


def _assert_physical_and_monotone(result: SimulationResult, bodies: tuple) -> None:
    assert consistent_fraction(result.theta_hat, bodies) == 1.0
    assert result.summary.lyapunov_max_rise is not None
    assert result.summary.lyapunov_max_rise <= 1e-9 * result.lyapunov[0]
    assert result.lyapunov[-1] < result.lyapunov[0]


def test_two_link_standard_run_is_physical_with_falling_v(planar_2r: Robot) -> None:
    """On the 2R adapting all 20 standard parameters, V never rises and J ≻ 0 at every step."""
    param = StandardParameterization(planar_2r)
    truth = planar_2r.standard_parameters().values
    result = _run(planar_2r, param, planar_2r, 0.6 * truth, {"gamma": 10.0}, 0.5)
    _assert_physical_and_monotone(result, param.bodies)


def test_panda_payload_run_is_physical_with_falling_v(panda: Robot) -> None:
    """On the Panda adapting a payload from a small sphere, V never rises and J ≻ 0 throughout."""
    param = PayloadParameterization(panda, "panda_link8")
    result = _run(panda, param, panda.with_payload(_PAYLOAD), sphere(0.1, 0.1), {}, 0.3)
    _assert_physical_and_monotone(result, param.bodies)
    assert result.theta_hat[-1, 0] > 0.1  # the mass is being learned


def _bound_law(panda: Robot, **options: object) -> tuple[Bregman, PayloadParameterization]:
    param = PayloadParameterization(panda, "panda_link8")
    law = Bregman(np.diag(np.linspace(0.5, 2.0, 10)), **options)  # type: ignore[arg-type]
    law.bind(param)
    return law, param


@pytest.mark.parametrize("euclidean", [True, False])
def test_rates_are_mirror_descent_in_the_chart(panda: Robot, euclidean: bool) -> None:
    """∇²ψ θ̂̇ = -Yᵀs, and ż moves π(L Lᵀ) at exactly θ̂̇ (central difference of the chart)."""
    law, param = _bound_law(panda, gamma=7.0, euclidean=euclidean)
    theta = sphere(0.3, 0.08, (0.01, 0.0, 0.02))
    z = law.initial_state(theta, np.zeros(7), np.zeros(7), param)
    rng = np.random.default_rng(0)
    Y, s = rng.normal(size=(7, 10)), rng.normal(size=7)
    inputs = LawInput(0.0, np.zeros(7), np.zeros(7), s, Y, np.zeros(7), param)
    update, z_dot = law.rates(inputs, theta, z)
    K = np.linalg.inv(pseudo_inertia(theta))
    hessian = np.einsum("ij,ajk,kl,bli->ab", K, PSEUDO_INERTIA_BASIS, K, PSEUDO_INERTIA_BASIS)
    metric = hessian / 7.0 + (np.linalg.inv(law.Gamma) if euclidean else 0.0)
    np.testing.assert_allclose(metric @ update, -Y.T @ s, rtol=1e-9, atol=1e-9)
    h = 1e-6
    numeric = (law.estimate(theta, z + h * z_dot) - law.estimate(theta, z - h * z_dot)) / (2 * h)
    np.testing.assert_allclose(numeric, update, rtol=1e-5, atol=1e-8)
    np.testing.assert_allclose(law.estimate(theta, z), theta, atol=1e-15)
    np.testing.assert_allclose(law.gain(theta, z), np.linalg.inv(metric), rtol=1e-9)


def test_lyapunov_term_is_the_bregman_divergence(panda: Robot) -> None:
    """V_θ = ψ(θ) - ψ(θ̂) - ∇ψ(θ̂)ᵀ(θ - θ̂), ψ = -log det J/γ + θᵀΓ⁻¹θ/2; infinite at a point mass."""
    law, param = _bound_law(panda, gamma=3.0)
    Gamma_inv = np.linalg.inv(law.Gamma)

    def psi(theta: np.ndarray) -> float:
        return -np.linalg.slogdet(pseudo_inertia(theta))[1] / 3.0 + 0.5 * theta @ Gamma_inv @ theta

    hat, truth = sphere(0.2, 0.1), param.true_parameters(panda.with_payload(_PAYLOAD))
    K = np.linalg.inv(pseudo_inertia(hat))
    gradient = -np.einsum("ij,aji->a", K, PSEUDO_INERTIA_BASIS) / 3.0 + Gamma_inv @ hat
    expected = psi(truth) - psi(hat) - gradient @ (truth - hat)
    z = law.initial_state(hat, np.zeros(7), np.zeros(7), param)
    assert law.lyapunov(hat, truth, z) == pytest.approx(expected, rel=1e-10)
    assert law.lyapunov(
        truth, truth, law.initial_state(truth, np.zeros(7), np.zeros(7), param)
    ) == pytest.approx(0.0, abs=1e-12)
    point = param.true_parameters(panda.with_payload(Payload(mass=1.0, link="panda_link8")))
    assert law.lyapunov(hat, point, z) == math.inf


def test_modifications_move_the_chart_too(panda: Robot) -> None:
    """Under a dead zone wider than any s the estimate stays put; leakage keeps it physical."""
    param = PayloadParameterization(panda, "panda_link8")
    truth = panda.with_payload(_PAYLOAD)
    prior = sphere(0.1, 0.1)
    gamma = np.full(10, 1.0)
    frozen = _run(panda, param, truth, prior, DeadZone(Bregman(gamma), 1e9), 0.05)
    np.testing.assert_allclose(frozen.theta_hat[-1], prior, atol=1e-15)
    leaky = _run(panda, param, truth, prior, Leakage(Bregman(gamma), 0.5), 0.05)
    assert consistent_fraction(leaky.theta_hat, param.bodies) == 1.0
    assert not np.allclose(leaky.theta_hat[-1], prior)


def test_refusals(panda: Robot) -> None:
    """Base parameters, an inconsistent prior (the link named) and wrong options are refused."""
    with pytest.raises(InvalidValueError, match="bregman needs --adapt standard or payload"):
        Bregman(1.0).bind(BaseParameterization(panda))
    law, param = _bound_law(panda)
    bad = sphere(0.1, 0.1)
    bad[0] = -0.1
    with pytest.raises(InertiaError, match="panda_link8") as caught:
        law.initial_state(bad, np.zeros(7), np.zeros(7), param)
    assert caught.value.body == "payload at panda_link8"
    standard = StandardParameterization(panda)
    law = Bregman(1.0)
    law.bind(standard)
    theta = panda.standard_parameters().values.copy()
    theta[10 * 3 + 4 : 10 * 3 + 10] = [1.0, 0.0, 1.0, 0.0, 0.0, 3.0]  # link4 violates the triangle
    with pytest.raises(InertiaError, match="panda_link4"):
        law.check_prior(theta)
    with pytest.raises(InertiaError, match="panda_link1"):  # -π is no body
        arm_experiment(
            panda,
            t_final=0.1,
            law=LawOptions(law="bregman", adapt="standard"),
            prior=PriorOptions(initial_scale=-1.0),
        )
    with pytest.raises(InertiaError, match="link1"):  # the lesson's K⁺θ̂_b(0) is not physical
        physical_lesson_experiment(law="bregman", adapt="standard")
    with pytest.raises(InvalidValueError, match="kappa"):
        make_law("bregman", Gamma=1.0, options={"kappa": 1.0})
    with pytest.raises(InvalidValueError, match="gamma"):
        Bregman(1.0, gamma=0.0)
    settings = make_law("bregman", Gamma=2.0, options={"gamma": 5.0}).settings()
    assert (settings["law"], settings["gamma"], settings["euclidean"]) == ("bregman", 5.0, True)


def _body(eigenvalues: list[float], seed: int) -> np.ndarray:
    """The standard parameters of a body whose pseudo-inertia has these eigenvalues."""
    from pinadapt.model.pseudo_inertia import standard_from_pseudo_inertia

    Q = np.linalg.qr(np.random.default_rng(seed).normal(size=(4, 4)))[0]
    return standard_from_pseudo_inertia(Q @ np.diag(eigenvalues) @ Q.T)


def test_lyapunov_over_two_bodies_and_the_degenerate_threshold(planar_2r: Robot) -> None:
    """V_θ sums each body's divergence; a body is degenerate below 1e-12 of its largest eigenvalue.

    Closed form per body: (log det Ĵ − log det J + tr(Ĵ⁻¹ J) − 4)/γ, plus ½ θ̃ᵀ Γ⁻¹ θ̃.
    """
    param = StandardParameterization(planar_2r)
    gains = np.linspace(1.0, 2.0, 20)
    law = Bregman(gains, gamma=7.0)
    law.bind(param)
    hat = np.concatenate([_body([0.3, 0.5, 0.8, 2.0], 1), _body([0.1, 0.2, 0.4, 1.5], 2)])
    state = law.initial_state(hat, np.zeros(2), np.zeros(2), param)
    # A thin body far from the threshold's scale: smallest eigenvalue 1e-10 of the largest (10).
    truth = np.concatenate([_body([1e-9, 0.1, 3.0, 10.0], 3), _body([0.2, 0.3, 0.5, 1.0], 4)])
    expected = 0.0
    for cut in (slice(0, 10), slice(10, 20)):
        J_hat, J = pseudo_inertia(hat[cut]), pseudo_inertia(truth[cut])
        expected += np.linalg.slogdet(J_hat)[1] - np.linalg.slogdet(J)[1]
        expected += np.trace(np.linalg.solve(J_hat, J)) - 4.0
    tilde = hat - truth
    expected = expected / 7.0 + 0.5 * tilde @ (tilde / gains)
    # The thin body's smallest eigenvalue, and so its log det, is known only to about
    # cond(J)·ε ≈ 1e-6 relative (it differs between LAPACK builds): 1e-6 absolute on V.
    assert law.lyapunov(hat, truth, state) == pytest.approx(expected, rel=0, abs=1e-6)
    # Smallest eigenvalue 5e-13 of the largest (10), 5e-12 of the second smallest: degenerate.
    flat = np.concatenate([_body([5e-12, 1e-1, 3.0, 10.0], 3), truth[10:]])
    assert law.lyapunov(hat, flat, state) == math.inf


def test_defaults_and_option_messages(planar_2r: Robot) -> None:
    """γ = 1000 and the Euclidean term by default; bad Γ, γ and euclidean are named exactly."""
    law = Bregman(1.0)
    assert (law.gamma, law.euclidean) == (1000.0, True)
    with pytest.raises(InvalidValueError, match=r"^'Gamma' must be "):
        Bregman(-1.0)
    with pytest.raises(InvalidValueError, match=r"^'Gamma' must be "):
        Bregman([1.0, -1.0])  # checked again when bind sizes it
    with pytest.raises(DimensionError, match=r"^'Gamma' must have shape \(20,\), got \(5,\)$"):
        Bregman(np.ones(5)).bind(StandardParameterization(planar_2r))
    with pytest.raises(InvalidValueError, match=r"^'gamma' must be "):
        Bregman(1.0, gamma=-2.0)
    with pytest.raises(InvalidValueError, match=r"^'euclidean' must be true or false, got 0$"):
        Bregman(1.0, euclidean=0)  # type: ignore[arg-type]


class _Bodies:
    """A stand-in parameterisation: ``p`` parameters and the given ``bodies``."""

    def __init__(self, p: int, bodies: tuple[tuple[str, slice], ...]) -> None:
        self.names = tuple(f"p{i}" for i in range(p))
        self.nv = 2
        self.bodies = bodies


@pytest.mark.parametrize(
    "param",
    [
        _Bodies(20, (("a", slice(0, 10)),)),  # whole bodies that do not cover every parameter
        _Bodies(10, (("a", slice(0, 5)), ("b", slice(5, 10)))),  # covering, not whole bodies
        _Bodies(10, ()),
    ],
    ids=["uncovered", "not-whole", "none"],
)
def test_parameters_must_be_whole_bodies(param: _Bodies) -> None:
    """Binding refuses parameters that are not exactly a set of whole bodies, naming the type."""
    message = (
        r"^'parameterization' bregman needs --adapt standard or payload \(parameters that are"
        r" whole bodies\); _Bodies has none$"
    )
    with pytest.raises(InvalidValueError, match=message):
        Bregman(1.0).bind(param)


def test_a_point_mass_prior_is_refused(panda: Robot) -> None:
    """A prior on the boundary (a point mass at the frame: eigenvalue exactly 0) is no body."""
    law, _ = _bound_law(panda)
    point = np.zeros(10)
    point[0] = 1.0
    message = (
        r"^inertia of 'payload at panda_link8': the initial estimate is not physically"
        r" consistent \(smallest eigenvalue of its pseudo-inertia 0 <= 0\); bregman needs every"
        r" body's prior to be a rigid body$"
    )
    with pytest.raises(InertiaError, match=message):
        law.check_prior(point)
