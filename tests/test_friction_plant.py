"""A plant with friction: the torque it loses and the parameters it reports."""

from __future__ import annotations

import numpy as np
import pytest

from pinadapt import Robot
from pinadapt.control.friction import FrictionParameterization
from pinadapt.control.parameterization import BaseParameterization
from pinadapt.exceptions import InvalidValueError
from pinadapt.simulation.friction import FrictionPlant
from pinadapt.simulation.plant import PinocchioPlant


def test_friction_is_subtracted_from_the_torque(planar_2r: Robot) -> None:
    """The acceleration equals the frictionless plant's under τ - F_v q̇ - F_c tanh(q̇/v_s)."""
    inner = PinocchioPlant(planar_2r)
    plant = FrictionPlant(inner, [0.5, 0.2], [1.0, 0.3], smoothing=0.02)
    q, qdot, tau = np.array([0.2, 0.4]), np.array([0.3, -0.1]), np.array([2.0, 1.0])
    expected_tau = tau - (np.array([0.5, 0.2]) * qdot + [1.0, 0.3] * np.tanh(qdot / 0.02))
    np.testing.assert_allclose(
        plant.acceleration(0.0, q, qdot, tau), inner.acceleration(0.0, q, qdot, expected_tau)
    )
    assert plant.robot is planar_2r


def test_true_parameters_include_the_friction(planar_2r: Robot) -> None:
    """In a friction parameterisation the plant reports its own friction."""
    plant = FrictionPlant(PinocchioPlant(planar_2r), 0.5, 1.0)
    param = FrictionParameterization(BaseParameterization(planar_2r))
    np.testing.assert_array_equal(plant.true_parameters(0.0, param)[-4:], [0.5, 0.5, 1.0, 1.0])


def test_negative_friction_is_refused(planar_2r: Robot) -> None:
    """Friction coefficients must be >= 0."""
    with pytest.raises(InvalidValueError, match=">= 0"):
        FrictionPlant(PinocchioPlant(planar_2r), -0.1, 0.0)


def test_viscous_friction_too_stiff_for_the_step_is_warned_before_it_diverges() -> None:
    """Kinova's light wrist with 0.5 N·m·s/rad at dt = 1 ms: a warning naming a step that works."""
    import warnings

    from pinadapt import arm_experiment
    from pinadapt.exceptions import DivergenceError
    from pinadapt.simulation.friction import FrictionWarning
    from pinadapt.simulation.options import LoopOptions

    kinova = Robot.from_example("kinova")
    loop = LoopOptions(friction=(0.5, 0.0))
    with pytest.warns(FrictionWarning, match=r"dt <= 0\.00045 s"):
        stiff = arm_experiment(kinova, t_final=0.02, loop=loop)
    with pytest.raises(DivergenceError):
        stiff.run(backend="python")
    with warnings.catch_warnings():
        warnings.simplefilter("error", FrictionWarning)
        fine = arm_experiment(kinova, t_final=0.02, dt=4e-4, loop=loop)
    assert np.all(np.isfinite(fine.run(backend="python").q))


def test_coulomb_friction_stiff_at_rest_is_warned(ur5: Robot) -> None:
    """F_v + F_c/v_s on UR10's wrist at dt = 1 ms: a warning naming the step; viscous alone none."""
    import warnings

    from pinadapt import PinocchioPlant
    from pinadapt.simulation.friction import FrictionWarning, check_friction_step

    ur10 = Robot.from_example("ur10")
    q = np.zeros(ur10.nq)
    with pytest.warns(FrictionWarning, match=r"stiff at rest .* dt <= 4\.1e-05 s"):
        check_friction_step(ur10, q, FrictionPlant(PinocchioPlant(ur10), 0.5, 0.3), 1e-3)
    with warnings.catch_warnings():
        warnings.simplefilter("error", FrictionWarning)
        check_friction_step(ur10, q, FrictionPlant(PinocchioPlant(ur10), 0.5, 0.0), 1e-3)
        check_friction_step(
            ur5, np.zeros(ur5.nq), FrictionPlant(PinocchioPlant(ur5), 0.5, 0.3), 1e-3
        )
