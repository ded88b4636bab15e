"""The family of laws: registry, options, gradient = today's law, none, and V never rising."""

from __future__ import annotations

import numpy as np
import pytest

from pinadapt import Robot, SlotineLi, lesson
from pinadapt.control.adaptation import (
    LAWS,
    Composite,
    Gradient,
    LawInput,
    NoAdaptation,
    make_law,
)
from pinadapt.exceptions import DimensionError, InvalidValueError, UnknownNameError
from pinadapt.lesson.experiment import physical_lesson_experiment
from pinadapt.lesson.parameterization import LessonParameterization
from pinadapt.simulation.experiment import arm_experiment
from pinadapt.simulation.options import PriorOptions

pytestmark = pytest.mark.slow  # whole runs of each law


def test_unknown_law_lists_the_laws() -> None:
    """An unknown law name is refused with every valid name in the message."""
    with pytest.raises(UnknownNameError) as info:
        make_law("gradiant", Gamma=1.0)
    for name in LAWS:
        assert name in str(info.value)


def test_option_of_another_law_is_refused() -> None:
    """A law option that does not apply to the chosen law is refused, naming the law's own."""
    with pytest.raises(InvalidValueError, match="kappa does not apply to law 'gradient'"):
        make_law("gradient", Gamma=1.0, options={"kappa": 2.0})
    with pytest.raises(InvalidValueError, match="kappa, rho do not apply"):
        make_law("gradient", Gamma=1.0, options={"kappa": 2.0, "rho": 1.0})
    with pytest.raises(InvalidValueError, match="Gamma"):
        make_law("none", options={"Gamma": 1.0})


def test_gamma_shorthand_equals_the_gradient_law() -> None:
    """SlotineLi(Gamma=Γ) and SlotineLi(law=Gradient(Γ)) run bit-identical replays."""
    ex = physical_lesson_experiment(t_final=0.5)
    explicit = SlotineLi(
        ex.controller.parameterization,
        Lambda=ex.controller.Lambda,
        K_D=ex.controller.K_D,
        law=Gradient(ex.controller.Gamma),
        lower=ex.controller.lower,
        upper=ex.controller.upper,
    )
    a = ex.run()
    b = type(ex)(**{**ex.__dict__, "controller": explicit}).run()
    np.testing.assert_array_equal(a.theta_hat, b.theta_hat)
    np.testing.assert_array_equal(a.tau, b.tau)


def test_none_keeps_the_estimate_fixed() -> None:
    """With law 'none', θ̂ stays θ̂(0) over the whole run, payload included."""
    ex = physical_lesson_experiment(law="none", t_final=4.0)
    result = ex.run(lyapunov=False)
    np.testing.assert_array_equal(result.theta_hat, np.tile(ex.theta_hat0, (result.t.size, 1)))


def test_none_with_the_true_model_has_a_falling_v(planar_2r: Robot) -> None:
    """PD + exact feedforward: V = ½ sᵀMs never rises (Slotine and Li 1987)."""
    ex = arm_experiment(planar_2r, t_final=1.0, law="none", prior="true", trajectory="sines")
    result = ex.run()
    assert result.summary.lyapunov_max_rise is not None
    assert result.summary.lyapunov_max_rise <= 1e-9


@pytest.mark.parametrize("law", ["gradient", "composite"])
@pytest.mark.parametrize("robot", ["planar_2r", "panda"])
def test_v_never_rises_on_constant_parameters(
    law: str, robot: str, request: pytest.FixtureRequest
) -> None:
    """Every law's V (its own parameter term) never rises without payload events."""
    arm = request.getfixturevalue(robot)
    ex = arm_experiment(
        arm,
        t_final=0.3 if robot == "panda" else 1.0,
        law=law,
        trajectory="sines",
        prior=PriorOptions(initial_scale=0.7),
    )
    result = ex.run()
    rise = result.summary.lyapunov_max_rise
    assert rise is not None
    V = result.lyapunov
    assert rise <= 1e-7 * float(np.max(V))


def test_composite_is_registered_with_its_options() -> None:
    """make_law('composite', ...) builds a Composite with the given options."""
    law = make_law("composite", Gamma=1.0, options={"kappa": 3.0, "least_squares": False})
    assert isinstance(law, Composite)
    assert law.kappa == 3.0
    assert law.least_squares is False
    assert law.settings()["law"] == "composite"
    assert lesson.GAMMA.shape == (5, 5)


def test_gradient_reproduces_the_physical_replay_before_the_law_family() -> None:
    """The default law equals replay --physical as computed before laws were pluggable (1e-12)."""
    from pathlib import Path

    path = Path(__file__).parent / "data" / "physical_reference.csv"
    names = path.read_text(encoding="utf-8").splitlines()[0].split(",")
    reference = np.loadtxt(path, delimiter=",", skiprows=1)
    columns, table = physical_lesson_experiment().run().table()
    assert columns == names
    rows = table[::20]
    scale = np.maximum(np.abs(reference).max(axis=0), 1e-300)
    np.testing.assert_array_less(np.abs(rows - reference) / scale, 1e-12)


@pytest.mark.parametrize("full", [False, True], ids=["diagonal", "full"])
def test_compiled_gradient_law_equals_the_python_loop(full: bool) -> None:
    """The compiled -Γ Yᵀs and its logged V (lyapunov_rows) equal the Python loop's, either Γ."""
    pytest.importorskip("casadi")
    from pinadapt.lesson.experiment import lesson_experiment

    # the lesson's physical setup has a full Γ (K⁺ᵀ Γ_lesson K⁺), its θ-space one a diagonal Γ
    ex = physical_lesson_experiment(t_final=0.3) if full else lesson_experiment(t_final=0.3)
    Gamma = ex.controller.Gamma
    assert bool(np.any(Gamma - np.diag(np.diag(Gamma)))) is full
    compiled, python = ex.run(backend="compiled"), ex.run(backend="python")
    assert (compiled.summary.backend, python.summary.backend) == ("compiled", "python")
    for name in ("theta_hat", "tau", "lyapunov"):
        a, b = getattr(compiled, name), getattr(python, name)
        scale = float(np.max(np.abs(b)))
        assert np.max(np.abs(a - b)) <= 1e-10 * scale, name
    assert np.ptp(python.theta_hat, axis=0).max() > 0.0  # the estimate moved


def test_gradient_gamma_forms_and_their_checks() -> None:
    """A scalar Γ becomes γ I when bound, a vector its diagonal; bad sizes and signs are refused."""
    param = LessonParameterization()
    q, qdot, a = np.array([0.3, -0.2]), np.array([0.5, 0.1]), np.array([1.0, -2.0])
    Y, s = param(q, qdot, qdot, a), np.array([0.02, -0.01])
    inputs = LawInput(0.0, q, qdot, s, Y, np.zeros(2), param)
    scalar = Gradient(2.5)
    scalar.bind(param)
    np.testing.assert_array_equal(scalar.Gamma, 2.5 * np.eye(5))
    np.testing.assert_allclose(scalar.Gamma_inv, np.eye(5) / 2.5, rtol=1e-15)
    np.testing.assert_allclose(scalar.rates(inputs, np.ones(5), np.zeros(0))[0], -2.5 * Y.T @ s)
    vector = Gradient([1.0, 2.0, 3.0, 4.0, 5.0])
    vector.bind(param)
    np.testing.assert_array_equal(vector.Gamma, np.diag([1.0, 2.0, 3.0, 4.0, 5.0]))
    with pytest.raises(DimensionError, match=r"^'Gamma' must have shape \(5, 5\), got \(3, 3\)"):
        Gradient(np.eye(3)).bind(param)
    for bad in (-1.0, [1.0, -2.0]):
        with pytest.raises(InvalidValueError, match=r"^'Gamma' must be positive definite"):
            Gradient(bad)


def test_none_has_no_gain_and_no_parameter_term() -> None:
    """NoAdaptation's gain is the p x p zero matrix and its V term is 0 whatever θ̂ and θ."""
    law = NoAdaptation()
    theta_hat, theta = np.arange(1.0, 6.0), -np.ones(5)
    np.testing.assert_array_equal(law.gain(theta_hat, np.zeros(0)), np.zeros((5, 5)))
    assert law.lyapunov(theta_hat, theta, np.zeros(0)) == 0.0


@pytest.mark.parametrize("name", sorted(LAWS))
@pytest.mark.parametrize("modification", [{}, {"leakage": 0.1}, {"dead_zone": 0.01}])
def test_state_size_is_the_size_of_the_initial_state(
    planar_2r: Robot, name: str, modification: dict[str, float]
) -> None:
    """Every law (bare or modified) declares the size of the state it starts from."""
    from pinadapt.control.parameterization import StandardParameterization

    param = StandardParameterization(planar_2r)
    law = make_law(name, Gamma=1.0, **modification)  # type: ignore[arg-type]
    law.bind(param)
    theta = planar_2r.standard_parameters().values
    state = law.initial_state(theta, np.array([0.2, 0.4]), np.array([0.5, -1.0]), param)
    assert state.shape == (law.state_size(),)


def test_settings_are_json_ready_options(planar_2r: Robot) -> None:
    """settings() gives the law's name and each option's value, arrays as lists (for JSON)."""
    import json

    from pinadapt.control.parameterization import StandardParameterization

    law = Composite(np.linspace(1.0, 2.0, 20), kappa=3.0, least_squares=False)
    law.bind(StandardParameterization(planar_2r))
    settings = law.settings()
    assert settings == json.loads(json.dumps(settings))
    assert settings["law"] == "composite"
    assert settings["kappa"] == 3.0
    assert settings["least_squares"] is False
    assert settings["Gamma"] == np.diag(np.linspace(1.0, 2.0, 20)).tolist()
    assert list(settings) == ["law", *Composite.options]
