"""The momentum form's regressors: Y_p π = M q̇, Y_T π = Cᵀq̇ = ∂T/∂q, Y_g π = g, exactly."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from _chains import assert_relative_close, random_state, reference_dynamics
from pinadapt import Robot
from pinadapt.model.momentum import MomentumRegressor

N_STATES = 4


def _check(robot: Robot, model: pin.Model, pi: np.ndarray, rng: np.random.Generator) -> None:
    """``robot``'s regressors times ``pi`` against ``model``'s dynamics (same kinematics)."""
    regressor = MomentumRegressor(robot.model)
    for _ in range(N_STATES):
        q, qdot, _, _ = random_state(robot, rng)
        M, C, g = reference_dynamics(model, q, qdot)
        terms = regressor(q, qdot)
        shape = (robot.nv, 10 * robot.n_bodies)
        assert terms.momentum.shape == terms.coriolis_transpose.shape == shape
        assert_relative_close(terms.momentum @ pi, M @ qdot, 1e-12)
        scale = float(np.linalg.norm(C)) * float(np.linalg.norm(qdot)) + 1e-300
        assert_relative_close(terms.coriolis_transpose @ pi, C.T @ qdot, 1e-12, scale)
        assert_relative_close(terms.gravity @ pi, g, 1e-12, float(np.linalg.norm(g)) + 1e-300)


@pytest.mark.parametrize("name", ["planar_2r", "panda", "ur5", "kinova"])
def test_regressors_match_pinocchio_on_example_arms(
    name: str, request: pytest.FixtureRequest, rng: np.random.Generator
) -> None:
    """Y_p π, Y_T π and Y_g π are M q̇, Cᵀ q̇ (computeCoriolisMatrix) and g, to round-off."""
    robot: Robot = request.getfixturevalue(name)
    _check(robot, robot.model, robot.standard_parameters().values, rng)


def test_regressors_match_pinocchio_on_random_chains(
    random_chain: Robot, rng: np.random.Generator
) -> None:
    """The same on random chains (revolute, prismatic and continuous joints, random axes)."""
    _check(random_chain, random_chain.model, random_chain.standard_parameters().values, rng)


def test_regressors_do_not_depend_on_the_parameters(
    random_chain: Robot, rng: np.random.Generator
) -> None:
    """One chain's regressors times another inertia set's π give that set's dynamics."""
    model = pin.Model(random_chain.model)
    for j in range(1, model.njoints):
        com, moments = rng.uniform(-0.2, 0.2, 3), rng.uniform(0.05, 0.3, 3)
        moments[2] = moments[0] + moments[1] - 0.01  # a realisable body
        model.inertias[j] = pin.Inertia(rng.uniform(0.1, 3.0), com, np.diag(moments))
    _check(random_chain, model, Robot(model).standard_parameters().values, rng)


def test_coriolis_transpose_is_the_gradient_of_the_kinetic_energy(
    mixed_chain: Robot, rng: np.random.Generator
) -> None:
    """Y_T π = ∂T/∂q, T = ½ q̇ᵀ M(q) q̇, against a central difference on the manifold."""
    model, data = mixed_chain.model, mixed_chain.model.createData()
    pi = mixed_chain.standard_parameters().values
    regressor, h = MomentumRegressor(model), 1e-6
    for _ in range(N_STATES):
        q, qdot, _, _ = random_state(mixed_chain, rng)

        def energy(x: np.ndarray, qdot: np.ndarray = qdot) -> float:
            return float(pin.computeKineticEnergy(model, data, x, qdot))

        steps = np.eye(model.nv)
        gradient = [
            (energy(pin.integrate(model, q, h * e)) - energy(pin.integrate(model, q, -h * e)))
            / (2.0 * h)
            for e in steps
        ]
        exact = regressor(q, qdot).coriolis_transpose @ pi
        assert_relative_close(exact, np.array(gradient), 1e-7, 1.0 + float(np.abs(exact).max()))
