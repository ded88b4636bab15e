"""Symbolic dynamics (CasADi) against Pinocchio: rnea, aba, regressor, products, energy, q."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from _chains import random_state
from pinadapt import Robot

ca = pytest.importorskip("casadi")

from pinadapt.model.symbolic import SymbolicArm  # noqa: E402

RTOL = 1e-12


def _functions(robot: Robot) -> ca.Function:
    """One CasADi function of every symbolic quantity, with inertias as an input."""
    arm = SymbolicArm(robot.model)
    q, qdot = ca.SX.sym("q", robot.nq), ca.SX.sym("qdot", robot.nv)
    v, a = ca.SX.sym("v", robot.nv), ca.SX.sym("a", robot.nv)
    pi = ca.SX.sym("pi", 10 * robot.n_bodies)
    s = ca.SX.sym("s", robot.nv)
    torque, gradient = arm.regressor_products(q, 0.5 * (qdot + v), 0.5 * (qdot - v), a, pi, s)
    outputs = [
        arm.rnea(q, qdot, a, pi),
        arm.aba(q, qdot, a, pi),
        arm.regressor(q, 0.5 * (qdot + v), 0.5 * (qdot - v), a),
        arm.kinetic_energy(q, qdot, pi),
        arm.integrate(q, qdot),
        arm.difference(q, arm.integrate(q, qdot)),
        arm.angles(arm.configuration(a)),
        torque,
        gradient,
    ]
    return ca.Function("dynamics", [q, qdot, v, a, pi, s], outputs)


def _relative(actual: object, expected: object) -> float:
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    return float(np.max(np.abs(actual - expected)) / max(1.0, float(np.max(np.abs(expected)))))


def _check(robot: Robot, rng: np.random.Generator, states: int = 4) -> None:
    model, data = robot.model, robot.model.createData()
    f = _functions(robot)
    pi = robot.standard_parameters().values
    for _ in range(states):
        q, qdot, v, a = random_state(robot, rng)
        s = rng.normal(size=robot.nv)
        out = [np.array(x) for x in f(q, qdot, v, a, pi, s)]
        out[6] = np.array(f(q, qdot, v, 3.0 * a, pi, s)[6])
        assert _relative(out[0].ravel(), pin.rnea(model, data, q, qdot, a)) < RTOL
        assert _relative(out[1].ravel(), pin.aba(model, data, q, qdot, a)) < RTOL
        assert _relative(out[2], robot.regressor(q, qdot, v, a)) < RTOL
        energy = pin.computeKineticEnergy(model, data, q, qdot)
        assert _relative(out[3].ravel(), [energy]) < RTOL
        assert _relative(out[4].ravel(), pin.integrate(model, q, qdot)) < RTOL
        assert _relative(out[5].ravel(), qdot) < RTOL
        wrapped = np.array(robot.angles(robot.configuration(3.0 * a)))
        assert _relative(out[6].ravel(), wrapped) < RTOL
        Y = robot.regressor(q, qdot, v, a)  # the O(n) products equal the matrix's
        assert _relative(out[7].ravel(), Y @ pi) < RTOL
        assert _relative(out[8].ravel(), Y.T @ s) < RTOL


def test_examples_match_pinocchio(example_robot: Robot, rng: np.random.Generator) -> None:
    """On every example arm the symbolic dynamics equal Pinocchio's to 1e-12 (relative)."""
    _check(example_robot, rng)


def test_random_chains_match_pinocchio(random_chain: Robot, rng: np.random.Generator) -> None:
    """Random chains (unaligned axes, prismatic and continuous joints) match Pinocchio too."""
    _check(random_chain, rng, states=2)


def test_payload_inertias_are_inputs(ur5: Robot, rng: np.random.Generator) -> None:
    """The inertias enter as values: a payload's parameters give the payload robot's dynamics."""
    from pinadapt import point_mass

    heavy = ur5.with_payload(point_mass(2.0, ur5.body_names[-1], (0.1, 0.0, 0.05)))
    f = _functions(ur5)
    q, qdot, v, a = random_state(ur5, rng)
    out = f(q, qdot, v, a, heavy.standard_parameters().values, np.zeros(ur5.nv))
    assert _relative(np.array(out[1]).ravel(), heavy.forward_dynamics(q, qdot, a)) < RTOL


def test_key_tells_kinematics_apart(ur5: Robot, panda: Robot) -> None:
    """The structural key differs between arms and is equal for a payload copy of one arm."""
    from pinadapt import point_mass

    key = SymbolicArm(ur5.model).key()
    assert key != SymbolicArm(panda.model).key()
    payload = ur5.with_payload(point_mass(1.0, ur5.body_names[-1]))
    assert SymbolicArm(payload.model).key() == key


def test_armature_matches_pinocchio(arm3: Robot, rng: np.random.Generator) -> None:
    """With the model's armature, symbolic rnea, aba and energy equal Pinocchio's (with it)."""
    assert np.any(arm3.armature)
    _check(arm3, rng)
    arm = SymbolicArm(arm3.model)
    q_s, v_s, tau_s, armature = (ca.SX.sym(n, arm3.nv) for n in ("q", "v", "tau", "armature"))
    aba = ca.Function(
        "aba", [q_s, v_s, tau_s, armature], [arm.aba(q_s, v_s, tau_s, None, armature)]
    )
    q, qdot, _, tau = random_state(arm3, rng)
    rigid = arm3.model.copy()
    rigid.armature[:] = 0.0
    # an armature given as a value replaces the model's (the compiled plant passes its own)
    zero = np.array(aba(q, qdot, tau, np.zeros(arm3.nv))).ravel()
    assert _relative(zero, pin.aba(rigid, rigid.createData(), q, qdot, tau)) < RTOL
    assert SymbolicArm(rigid).key() != arm.key()
