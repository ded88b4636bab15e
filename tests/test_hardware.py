"""Loop options on whole experiments: today's results when off, and what each option shows."""

from __future__ import annotations

import numpy as np
import pytest

from pinadapt import Robot
from pinadapt.exceptions import InvalidValueError, UnknownNameError
from pinadapt.lesson.experiment import physical_lesson_experiment
from pinadapt.simulation.experiment import arm_experiment
from pinadapt.simulation.hardware import LoopOptions, friction_arrays, with_loop

pytestmark = pytest.mark.slow  # whole runs of the sampled loop

# Results of `replay --physical` and of Panda + 1 kg (0.5 s, sum of sines, the gains of
# pinadapt.control.gains) without the loop options (Python backend), printed with repr: the
# loop options, all off, must keep them.
PHYSICAL_RMS_BEFORE = [0.07504591690843515, 0.10472169697536467]
PHYSICAL_RMS_AFTER = [0.15885252211891793, 0.06436004151294052]
PHYSICAL_THETA_FINAL = [
    1.2456969858432627,
    0.37699882591242345,
    5.179172037181215,
    0.33784827240997756,
    0.9045812953740694,
    1.0004241781822198,
]
PANDA_Q_FINAL = [
    -0.05182091193449096,
    0.07695138515507965,
    -0.34943212666402584,
    -1.528927043490239,
    -0.00928534573119156,
    2.031041387556242,
    0.14528190699802435,
]
PANDA_RMS_BEFORE = [
    0.0021224883763167578,
    0.0006037134664680859,
    0.0031166282355813216,
    0.0008337963646361344,
    0.0009727940801094331,
    0.0010204512879843813,
    0.0005214787578272173,
]


@pytest.fixture(scope="module")
def physical_sampled() -> object:
    """`replay --physical` with the controller sampled at 1/dt, otherwise ideal."""
    return with_loop(physical_lesson_experiment(), LoopOptions(control_rate=1000.0)).run()


def test_all_options_off_is_the_experiment_itself() -> None:
    """Default options return the very same experiment."""
    ex = physical_lesson_experiment()
    assert with_loop(ex, LoopOptions()) is ex


def test_options_off_give_todays_physical_replay() -> None:
    """`replay --physical` equals the pre-loop code's results to 1e-12."""
    result = with_loop(physical_lesson_experiment(), LoopOptions()).run()
    np.testing.assert_allclose(result.summary.rms_before, PHYSICAL_RMS_BEFORE, rtol=1e-12)
    np.testing.assert_allclose(result.summary.rms_after, PHYSICAL_RMS_AFTER, rtol=1e-12)
    np.testing.assert_allclose(result.theta_hat[-1], PHYSICAL_THETA_FINAL, rtol=1e-12)


def test_options_off_give_todays_panda(panda: Robot) -> None:
    """Panda + 1 kg with every loop option off equals the recorded results to 1e-12."""
    ex = arm_experiment(panda, t_final=0.5, trajectory="sines", payload=1.0)
    result = with_loop(ex, LoopOptions()).run()
    np.testing.assert_allclose(result.q_final, PANDA_Q_FINAL, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(result.summary.rms_before, PANDA_RMS_BEFORE, rtol=1e-12)


def test_sampling_at_the_step_tracks_like_the_continuous_run(physical_sampled: object) -> None:
    """Control at 1/dt with torque held over each step is within 5 % after the payload."""
    rms = physical_sampled.summary.rms_after  # type: ignore[attr-defined]
    continuous = np.linalg.norm(PHYSICAL_RMS_AFTER)
    assert abs(np.linalg.norm(rms) - continuous) <= 0.05 * continuous
    assert physical_sampled.summary.control_period == 1e-3  # type: ignore[attr-defined]


def test_adapting_friction_tracks_better_on_a_plant_with_friction() -> None:
    """With friction in the plant, --adapt-friction lowers the RMS tracking error."""
    ex = physical_lesson_experiment(payload=False, t_final=4.0)
    errors = [
        np.linalg.norm(
            with_loop(ex, LoopOptions(friction=(0.5, 1.0), adapt_friction=adapt))
            .run(lyapunov=False)
            .summary.rms_before
        )
        for adapt in (False, True)
    ]
    assert errors[1] < 0.8 * errors[0]


def test_noise_filter_and_limits_stay_bounded_within_limits(panda: Robot) -> None:
    """Panda + 1 kg, 1 kHz, 1e-4 rad noise, 50 Hz filter, URDF limits: bounded, |τ| <= limits."""
    options = LoopOptions(
        control_rate=1000.0, position_noise=1e-4, velocity_filter=50.0, torque_limits="urdf"
    )
    ex = arm_experiment(panda, t_final=1.0, trajectory="sines", loop=options, payload=1.0)
    result = ex.run(lyapunov=False)
    assert np.all(np.abs(result.tau) <= [87, 87, 87, 87, 12, 12, 12])
    assert np.max(np.abs(result.e)) < 0.05
    assert result.q_measured is not None
    assert result.summary.torque_noise_rms is not None
    assert np.all(result.summary.torque_noise_rms > 0)


@pytest.mark.parametrize(
    ("options", "error", "match"),
    [
        ({"control_rate": 300.0}, InvalidValueError, r"0\.00333333333 s .* dt = 0\.001 s"),
        ({"position_noise": 1e-4}, InvalidValueError, "'position_noise' needs a control rate"),
        (
            {"delay": True, "velocity_filter": 50.0},
            InvalidValueError,
            "'delay', 'velocity_filter' need a",
        ),
        ({"control_rate": 1000.0, "position_noise": -1.0}, InvalidValueError, ">= 0"),
        ({"control_rate": 1000.0, "velocity_filter": 600.0}, InvalidValueError, "Nyquist"),
        ({"torque_limits": {"joint1": 0.0}}, InvalidValueError, "must be > 0"),
        ({"torque_limits": {"elbow": 5.0}}, UnknownNameError, "joint"),
        ({"friction": {"elbow": [0.1, 0.1]}}, UnknownNameError, "joint"),
    ],
)
def test_bad_options_get_one_clear_error(
    options: dict[str, object], error: type[Exception], match: str
) -> None:
    """Non-integer period ratios (both numbers), bad values and unknown joints are refused."""
    ex = physical_lesson_experiment(t_final=0.01)
    with pytest.raises(error, match=match):
        with_loop(ex, LoopOptions(**options)).run()  # type: ignore[arg-type]


def test_friction_by_joint_name() -> None:
    """A joint-name table sets the named joints' friction; the others have none."""
    viscous, coulomb = friction_arrays({"b": [0.2, 0.3]}, ("a", "b"))
    np.testing.assert_array_equal(viscous, [0.0, 0.2])
    np.testing.assert_array_equal(coulomb, [0.0, 0.3])


def test_limits_as_an_array_and_saturation_awareness(planar_2r: Robot) -> None:
    """Limits given as an array are accepted, are not 'default', and allow aware adaptation."""
    options = LoopOptions(torque_limits=np.array([5.0, 5.0]), saturation_aware=True)
    assert not options.is_default()
    ex = with_loop(arm_experiment(planar_2r, t_final=0.05, trajectory="sines"), options)
    np.testing.assert_array_equal(ex.controller.torque_limits, [5.0, 5.0])
    assert ex.controller.saturation_aware
    result = ex.run(lyapunov=False)
    assert np.all(np.abs(result.tau) <= 5.0)
    assert result.summary.saturated_fraction is not None


def test_saturation_aware_adaptation_winds_up_less() -> None:
    """Under tight torque limits, freezing adaptation on saturated joints keeps θ̂ nearer θ."""
    ex = physical_lesson_experiment()
    worst = []
    for aware in (False, True):
        options = LoopOptions(torque_limits=[25.0, 8.0], saturation_aware=aware)
        result = with_loop(ex, options).run(lyapunov=False)
        assert np.all(np.abs(result.tau) <= [25.0, 8.0])
        worst.append(np.max(np.linalg.norm(result.theta_hat - result.theta_true, axis=1)))
    assert worst[1] < 0.85 * worst[0]


def test_the_law_s_acceleration_follows_the_noise_and_the_law() -> None:
    """Desired where positions are noisy (not for composite), reference elsewhere, or as given."""
    noisy = LoopOptions(control_rate=1000.0, position_noise=1e-4)
    encoder = LoopOptions(control_rate=1000.0, encoder_counts=4096)
    assert noisy.law_acceleration("gradient") == encoder.law_acceleration("bregman") == "desired"
    assert noisy.law_acceleration("composite") == "reference"
    assert LoopOptions(control_rate=1000.0).law_acceleration("gradient") == "reference"
    given = LoopOptions(
        control_rate=1000.0, position_noise=1e-4, adaptation_acceleration="reference"
    )
    assert given.law_acceleration("gradient") == "reference"
    with pytest.raises(InvalidValueError, match="did you mean 'desired'"):
        LoopOptions(adaptation_acceleration="desird")


def test_a_loop_keeps_what_the_controller_had(planar_2r: Robot) -> None:
    """A noisy loop hands the law q̈_d and keeps the controller's limits and anti-windup."""
    import dataclasses

    from pinadapt.control.controller import SlotineLi

    ex = arm_experiment(planar_2r, t_final=0.2, trajectory="sines")
    c = ex.controller
    own = SlotineLi(
        c.parameterization, Lambda=c.Lambda, K_D=c.K_D, law=c.law, lower=c.lower,
        upper=c.upper, torque_limits=[5.0, 5.0], saturation_aware=True,
    )  # fmt: skip
    noisy = with_loop(
        dataclasses.replace(ex, controller=own),
        LoopOptions(control_rate=1000.0, position_noise=1e-4),
    ).controller
    assert noisy.adaptation_acceleration == "desired"
    assert noisy.saturation_aware
    np.testing.assert_array_equal(noisy.torque_limits, [5.0, 5.0])
    mine = SlotineLi(
        c.parameterization, Lambda=c.Lambda, K_D=c.K_D, law=c.law,
        adaptation_acceleration="desired",
    )  # fmt: skip
    quiet = with_loop(dataclasses.replace(ex, controller=mine), LoopOptions(control_rate=1e3))
    assert quiet.controller.adaptation_acceleration == "desired"
    told = LoopOptions(control_rate=1000.0, adaptation_acceleration="reference")
    assert (
        with_loop(dataclasses.replace(ex, controller=mine), told).controller.adaptation_acceleration
        == "reference"
    )
